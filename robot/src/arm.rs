//! The robot partner: an admittance-controlled arm on a mobile base, as a
//! [`sim::HandDriver`].
//!
//! Two loops, as on a real pHRI robot:
//!
//! * **Outer loop** at `control_rate_hz` (200 Hz or 1 kHz): the readings of
//!   the wrist F/T sensor and of the tray's motion arrive `sensing_delay`
//!   old; the controller ([`crate::Controller`]) returns a lead velocity;
//!   the admittance `M dv/dt = F_felt - D (v - v_lead)` per horizontal
//!   axis (deadband on the felt force `F_felt = -F_wrist`) gives the
//!   end-effector reference velocity, capped at `max_speed`.
//! * **Inner servo** at the physics rate (1 kHz; joint servos run at kHz
//!   rates): the reference position integrates the reference velocity; the
//!   wrist force is `K (x_ref - x) + B (v_ref - v)` plus the feed-forward
//!   of half the tray's weight, its magnitude capped at `max_force`; the
//!   wrist torque keeps the tray level about its long axis, capped at
//!   `max_torque`. The base walks after the end-effector (first-order lag,
//!   its own speed limit) and the reference is kept within the arm's `reach`
//!   of the base.
//!
//! The robot senses only what a robot has: its own wrist force (with white
//! noise), its own end-effector pose and velocity (encoders) and, through
//! the rigid grasp and the known tray geometry, the tray's pose and motion.
//! The partner's force is *estimated* (paper section 3.1.3): Newton on the
//! tray, `F_partner = m a - F_robot - m g`, with `a` the low-passed finite
//! difference of the tray-centre velocity (the tray's rotation neglected).
//!
//! Lift: the robot lifts `lift_delay` after the lift cue of the protocol (or
//! after the beep when the lift follows it) with a minimum-jerk profile; it
//! reports [`Phase::Release`] once the tray rests within the arrival radius
//! of its controller's target (or, without a target, of any goal) after the
//! beep.

use std::collections::VecDeque;
use std::panic::{catch_unwind, AssertUnwindSafe};

use nalgebra::{Vector2, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use recording::{Label, Phase};
use sim::{HandAction, HandDriver, Sensation, TrialContext};

use crate::controller::{Command, Controller, Observation};
use crate::{Error, RobotParams};

const GRAVITY: f64 = 9.81;
/// Tray speed below which the robot counts the tray as at rest, m/s.
const REST_SPEED: f64 = 0.06;

/// One physics-step reading of the robot's sensors.
#[derive(Debug, Clone, Copy)]
struct Reading {
    time: f64,
    wrist: Vector3<f64>,
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    axis: Vector3<f64>,
    omega: Vector3<f64>,
}

/// One row of the controller log (one per control step).
#[derive(Debug, Clone, PartialEq)]
pub struct StateRow {
    /// Time, s.
    pub time: f64,
    /// The robot's phase code ([`Phase::code`]).
    pub phase: u8,
    /// Target goal (0 = none).
    pub target: usize,
    /// Reference velocity `[x, y]`, m/s.
    pub v_ref: [f64; 2],
    /// Lead velocity commanded `[x, y]`, m/s.
    pub lead: [f64; 2],
    /// Felt force after the deadband `[x, y]`, N.
    pub felt: [f64; 2],
    /// Estimated partner force `[x, y, z]`, N.
    pub partner_force: [f64; 3],
    /// Base position `[x, y]`, m.
    pub base: [f64; 2],
    /// Largest wrist force magnitude applied during the period, N.
    pub force: f64,
    /// `true` when the force limit cut the servo's force in the period.
    pub saturated: bool,
    /// The controller's own state ([`Controller::state_names`]).
    pub extra: Vec<f64>,
}

/// The robot's log of a trial: column names and rows.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ControllerLog {
    /// The controller's name.
    pub controller: String,
    /// Names of the controller's own columns.
    pub extra_names: Vec<String>,
    /// One row per control step from the start of the recording.
    pub rows: Vec<StateRow>,
}

/// The columns every controller log has, before the controller's own.
pub const LOG_COLUMNS: [&str; 16] = [
    "t",
    "phase",
    "target",
    "vref_x",
    "vref_y",
    "lead_x",
    "lead_y",
    "felt_x",
    "felt_y",
    "fest_x",
    "fest_y",
    "fest_z",
    "base_x",
    "base_y",
    "force",
    "saturated",
];

impl ControllerLog {
    /// The log as CSV text (header line, one line per control step).
    #[must_use]
    pub fn to_csv(&self) -> String {
        let mut s = LOG_COLUMNS.join(",");
        for n in &self.extra_names {
            s.push(',');
            s.push_str(n);
        }
        s.push('\n');
        for r in &self.rows {
            s.push_str(&format!(
                "{:.4},{},{},{:.5},{:.5},{:.5},{:.5},{:.4},{:.4},{:.4},{:.4},{:.4},{:.5},{:.5},{:.4},{}",
                r.time,
                r.phase,
                r.target,
                r.v_ref[0],
                r.v_ref[1],
                r.lead[0],
                r.lead[1],
                r.felt[0],
                r.felt[1],
                r.partner_force[0],
                r.partner_force[1],
                r.partner_force[2],
                r.base[0],
                r.base[1],
                r.force,
                u8::from(r.saturated)
            ));
            for v in &r.extra {
                s.push_str(&format!(",{v:.5}"));
            }
            s.push('\n');
        }
        s
    }
}

/// The robot partner at one handle. Build with [`Robot::new`]; the trial
/// calls it once per physics step through [`HandDriver`].
pub struct Robot<'c> {
    p: RobotParams,
    ctx: TrialContext,
    controller: Box<dyn Controller + 'c>,
    name: String,
    period: usize,
    delay: usize,
    steps: usize,
    readings: VecDeque<Reading>,
    rng: ChaCha8Rng,
    started: bool,
    z0: f64,
    x_ref: Vector3<f64>,
    v_ref: Vector2<f64>,
    base: Vector2<f64>,
    lift_start: f64,
    last_force: Vector3<f64>,
    cmd: Command,
    felt: Vector2<f64>,
    prev_centre_v: Option<Vector3<f64>>,
    accel: Vector3<f64>,
    partner_force: Vector3<f64>,
    phase: Phase,
    period_force: f64,
    period_saturated: bool,
    max_force_applied: f64,
    max_ref_speed: f64,
    log: ControllerLog,
    scratch: Vec<f64>,
}

impl<'c> Robot<'c> {
    /// A robot with `params` driven by `controller`, for a trial of
    /// context `ctx`; `seed` seeds its F/T sensor noise.
    pub fn new(
        params: RobotParams,
        ctx: TrialContext,
        controller: Box<dyn Controller + 'c>,
        seed: u64,
    ) -> Result<Robot<'c>, Error> {
        params.validate(ctx.dt)?;
        let lift_start = ctx.lift_cue.unwrap_or(ctx.beep_time) + params.lift_delay;
        let name = format!("robot controller `{}`", controller.name());
        // The controller's own columns must not repeat a column of the log
        // (nor each other): a CSV reader would rename or drop one.
        let own = controller.state_names();
        for (i, n) in own.iter().enumerate() {
            if LOG_COLUMNS.contains(n) || own[..i].contains(n) {
                return Err(Error::Param {
                    field: format!("controller.{}.state_names", controller.name()),
                    message: format!(
                        "state column `{n}` is already a column of the controller log ({}, then the controller's own: {})",
                        LOG_COLUMNS.join(", "),
                        own.join(", ")
                    ),
                });
            }
        }
        let log = ControllerLog {
            controller: controller.name(),
            extra_names: controller
                .state_names()
                .into_iter()
                .map(String::from)
                .collect(),
            rows: Vec::new(),
        };
        Ok(Robot {
            period: params.period_steps(ctx.dt),
            delay: params.delay_steps(ctx.dt),
            p: params,
            ctx,
            controller,
            name,
            steps: 0,
            readings: VecDeque::new(),
            rng: ChaCha8Rng::seed_from_u64(seed),
            started: false,
            z0: 0.0,
            x_ref: Vector3::zeros(),
            v_ref: Vector2::zeros(),
            base: Vector2::zeros(),
            lift_start,
            last_force: Vector3::zeros(),
            cmd: Command::FOLLOW,
            felt: Vector2::zeros(),
            prev_centre_v: None,
            accel: Vector3::zeros(),
            partner_force: Vector3::zeros(),
            phase: Phase::Rest,
            period_force: 0.0,
            period_saturated: false,
            max_force_applied: 0.0,
            max_ref_speed: 0.0,
            log,
            scratch: Vec::new(),
        })
    }

    /// The largest wrist force magnitude applied so far, N.
    #[must_use]
    pub fn max_force_applied(&self) -> f64 {
        self.max_force_applied
    }

    /// The largest reference speed commanded so far, m/s.
    #[must_use]
    pub fn max_reference_speed(&self) -> f64 {
        self.max_ref_speed
    }

    /// The log of the controller's state, one row per control step.
    #[must_use]
    pub fn log(&self) -> &ControllerLog {
        &self.log
    }

    /// Takes the log out of the robot.
    pub fn take_log(&mut self) -> ControllerLog {
        std::mem::take(&mut self.log)
    }

    /// The goal the controller leads to.
    #[must_use]
    pub fn target(&self) -> Option<usize> {
        self.controller.target()
    }

    fn lift_fraction(&self, t: f64) -> f64 {
        let x = ((t - self.lift_start) / self.p.lift_duration).clamp(0.0, 1.0);
        x * x * x * (10.0 - 15.0 * x + 6.0 * x * x)
    }

    /// The outer loop: estimation, controller, admittance, phase.
    fn control(&mut self, r: &Reading, now: f64) -> Result<(), String> {
        let dt_c = self.ctx.dt * self.period as f64;
        let h = self.ctx.handle_to_centre;
        // Tray centre and the other handle from the rigid geometry.
        let to_centre = r.axis * h;
        let centre = r.position + to_centre;
        let centre_v = r.velocity + r.omega.cross(&to_centre);
        let other = r.position + r.axis * (2.0 * h);
        let other_v = r.velocity + r.omega.cross(&(r.axis * (2.0 * h)));
        if let Some(prev) = self.prev_centre_v {
            let a_raw = (centre_v - prev) / dt_c;
            let alpha = 1.0 - (-2.0 * std::f64::consts::PI * self.p.accel_cutoff_hz * dt_c).exp();
            self.accel += (a_raw - self.accel) * alpha;
        }
        self.prev_centre_v = Some(centre_v);
        let carrying = r.time >= self.lift_start + self.p.lift_duration;
        let m = self.p.tray_mass;
        self.partner_force = if carrying {
            m * (self.accel + Vector3::new(0.0, 0.0, GRAVITY)) - r.wrist
        } else {
            Vector3::zeros()
        };
        let obs = Observation {
            time: r.time,
            wrist_force: r.wrist.into(),
            handle_position: r.position.into(),
            handle_velocity: r.velocity.into(),
            tray_position: centre.into(),
            tray_velocity: centre_v.into(),
            tray_acceleration: self.accel.into(),
            partner_position: other.into(),
            partner_velocity: other_v.into(),
            partner_force: self.partner_force.into(),
            carrying,
        };
        let controller = &mut self.controller;
        let cmd = catch_unwind(AssertUnwindSafe(|| controller.step(&obs))).map_err(|e| {
            let what = e
                .downcast_ref::<&str>()
                .map(|s| (*s).to_string())
                .or_else(|| e.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a non-string payload".into());
            format!("panicked: {what}")
        })?;
        if !cmd.lead.iter().all(|v| v.is_finite()) {
            return Err(format!(
                "returned a non-finite lead velocity {:?}",
                cmd.lead
            ));
        }
        let mut lead = Vector2::from(cmd.lead);
        if lead.norm() > self.p.lead_speed {
            lead *= self.p.lead_speed / lead.norm();
        }
        self.cmd = Command {
            lead: [lead.x, lead.y],
        };
        // Admittance, per horizontal axis.
        let felt = -Vector2::new(r.wrist.x, r.wrist.y);
        let fmag = felt.norm();
        self.felt = if fmag > self.p.force_deadband {
            felt * ((fmag - self.p.force_deadband) / fmag)
        } else {
            Vector2::zeros()
        };
        let engaged = now >= self.lift_start;
        if engaged {
            for a in 0..2 {
                let acc = (self.felt[a] - self.p.virtual_damping[a] * (self.v_ref[a] - lead[a]))
                    / self.p.virtual_mass[a];
                self.v_ref[a] += acc * dt_c;
            }
            let s = self.v_ref.norm();
            if s > self.p.max_speed {
                self.v_ref *= self.p.max_speed / s;
            }
        } else {
            self.v_ref = Vector2::zeros();
        }
        self.max_ref_speed = self.max_ref_speed.max(self.v_ref.norm());
        // Phase.
        self.phase = if self.phase == Phase::Release {
            Phase::Release
        } else if !engaged {
            Phase::Rest
        } else if !carrying {
            Phase::Lift
        } else if r.time < self.ctx.beep_time {
            Phase::Hold
        } else {
            let speed = Vector2::new(centre_v.x, centre_v.y).norm();
            let near =
                |g: &[f64; 2]| (g[0] - centre.x).hypot(g[1] - centre.y) < self.ctx.arrival_radius;
            let at_goal = match self.controller.target() {
                Some(g) => self.ctx.goals.get(g - 1).is_some_and(near),
                None => self.ctx.goals.iter().any(near),
            };
            if at_goal && speed < REST_SPEED && r.time > self.ctx.beep_time + 0.5 {
                Phase::Release
            } else if speed > 0.1 {
                Phase::Navigate
            } else {
                Phase::Negotiate
            }
        };
        if now >= 0.0 {
            self.scratch.clear();
            self.controller.state(&mut self.scratch);
            self.log.rows.push(StateRow {
                time: now,
                phase: self.phase.code(),
                target: self.controller.target().unwrap_or(0),
                v_ref: [self.v_ref.x, self.v_ref.y],
                lead: self.cmd.lead,
                felt: [self.felt.x, self.felt.y],
                partner_force: self.partner_force.into(),
                base: [self.base.x, self.base.y],
                force: self.period_force,
                saturated: self.period_saturated,
                extra: self.scratch.clone(),
            });
        }
        self.period_force = 0.0;
        self.period_saturated = false;
        Ok(())
    }
}

impl HandDriver for Robot<'_> {
    fn name(&self) -> String {
        self.name.clone()
    }

    fn act(&mut self, s: &Sensation) -> Result<HandAction, String> {
        let dt = self.ctx.dt;
        if !self.started {
            self.started = true;
            self.z0 = s.handle_position.z;
            self.x_ref = s.handle_position;
            self.base = Vector2::new(s.handle_position.x, s.handle_position.y);
        }
        // Sensors: the wrist F/T reads the force applied at the last step.
        let noise = Vector3::from_fn(|_, _| {
            let n: f64 = StandardNormal.sample(&mut self.rng);
            self.p.ft_noise_sigma * n
        });
        let reading = Reading {
            time: s.time,
            wrist: self.last_force + noise,
            position: s.handle_position,
            velocity: s.handle_velocity,
            axis: s.tray_axis,
            omega: s.tray_angular_velocity,
        };
        self.readings.push_back(reading);
        while self.readings.len() > self.delay + 1 {
            self.readings.pop_front();
        }
        let delayed = self.readings[0];
        if self.steps.is_multiple_of(self.period) {
            self.control(&delayed, s.time)?;
        }
        self.steps += 1;
        // Inner servo.
        let engaged = s.time >= self.lift_start;
        if !engaged {
            self.last_force = Vector3::zeros();
            return Ok(HandAction {
                force: Vector3::zeros(),
                torque: Vector3::zeros(),
            });
        }
        let lift = self.lift_fraction(s.time);
        self.x_ref.x += self.v_ref.x * dt;
        self.x_ref.y += self.v_ref.y * dt;
        self.x_ref.z = self.z0 + self.p.lift_height * lift;
        // The base walks after the end-effector; the reference stays within reach.
        let xr = Vector2::new(self.x_ref.x, self.x_ref.y);
        let mut vb = (xr - self.base) / self.p.base_lag;
        if vb.norm() > self.p.base_max_speed {
            vb *= self.p.base_max_speed / vb.norm();
        }
        self.base += vb * dt;
        let off = xr - self.base;
        if off.norm() > self.p.reach {
            let c = self.base + off * (self.p.reach / off.norm());
            self.x_ref.x = c.x;
            self.x_ref.y = c.y;
        }
        let v_ref = Vector3::new(self.v_ref.x, self.v_ref.y, 0.0);
        let ramp = ((s.time - self.lift_start) / (0.3 * self.p.lift_duration)).clamp(0.0, 1.0);
        let weight = 0.5 * self.p.tray_mass * GRAVITY * ramp;
        let mut force = self.p.servo_stiffness * (self.x_ref - s.handle_position)
            + self.p.servo_damping * (v_ref - s.handle_velocity)
            + Vector3::new(0.0, 0.0, weight);
        let f = force.norm();
        if f > self.p.max_force {
            force *= self.p.max_force / f;
            self.period_saturated = true;
        }
        let axis = s.tray_axis.normalize();
        let tilt = s.tray_up.cross(&Vector3::z());
        let mut tq = self.p.wrist_stiffness * tilt.dot(&axis)
            - self.p.wrist_damping * s.tray_angular_velocity.dot(&axis);
        tq = tq.clamp(-self.p.max_torque, self.p.max_torque);
        let fm = force.norm();
        self.period_force = self.period_force.max(fm);
        self.max_force_applied = self.max_force_applied.max(fm);
        self.last_force = force;
        Ok(HandAction {
            force,
            torque: axis * tq,
        })
    }

    fn intent(&self) -> Label {
        match self.controller.target() {
            Some(g) if self.phase != Phase::Rest => Label::goal(g),
            _ => Label::IDLE,
        }
    }

    fn phase(&self) -> Phase {
        self.phase
    }
}
