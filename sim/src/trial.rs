//! The trial runner: one rapier rig, two partners, the protocol and the
//! sensor chain.
//!
//! Per physics step (1 kHz): each partner senses its handle (position and
//! velocity at the grasp point), the tray's axis and tilt at its wrist, and
//! its own hand force; it returns a force at its handle and a wrist torque;
//! rapier advances the tray. Every channel a rig logs is fed at 1 kHz through
//! a 4th-order Butterworth anti-alias low-pass and decimated to the log rate
//! (200 Hz). Sensor noise is then added at the log rate as a real rig has it
//! (F/T white noise, tare offset and drift in the sensor frame; mocap noise;
//! IMU noise and bias), and the handle velocity is derived from the noisy
//! mocap positions by a zero-phase 2nd-order Butterworth and a central
//! difference, as an offline motion-capture pipeline does.
//!
//! The protocol: the tray rests on the table; the beep sounds at
//! `beep_time`; each partner reacts after its own delay, lifts, negotiates
//! and walks; once the tray is within `arrival_radius` of a goal, held still
//! (speed below `RigParams::rest_speed`) and a partner is releasing, the
//! recording runs `RigParams::hold_after_arrival` more seconds and ends. At
//! `max_duration` the trial ends and is flagged `timed_out`.

use agents::{Partner, Sensation, TrialContext};
use nalgebra::{UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use recording::{GroundTruth, HandleSignals, Label, Outcome, Phase, Recording, TraySignals};

use crate::filter::Butterworth;
use crate::rig::Rig;
use crate::{derive_seed, Error, TrialOutput, TrialSpec};

const GRAVITY: f64 = 9.81;
/// Logged channels: force 2x3, handle position 2x3, tray position 3,
/// orientation 4, IMU accel 3, IMU gyro 3.
const N_CH: usize = 25;

/// Raw (anti-aliased, decimated, noise-free) log of one trial.
struct RawLog {
    channels: Vec<[f64; N_CH]>,
    intent: [Vec<Label>; 2],
    phase: [Vec<Phase>; 2],
}

/// Simulates one trial. Validates the spec first; a non-finite or exploding
/// state is an [`Error::Unstable`] naming the trial and the time.
pub fn run_trial(spec: &TrialSpec) -> Result<TrialOutput, Error> {
    spec.validate()?;
    let rig_p = &spec.rig;
    let dt = rig_p.physics_dt;
    let dec = rig_p.decimation();
    let mut rig = Rig::new(rig_p, &spec.start);
    let handles = rig.handle_points();

    let ctx = TrialContext {
        goals: spec.goals.iter().map(|g| g.position).collect(),
        beep_time: spec.beep_time,
        arrival_radius: spec.arrival_radius,
        gait_scale: spec.gait_scale,
        grasp_drift_scale: spec.grasp_drift_scale,
        dt,
        handle_to_centre: rig_p.handle_offset,
        lift_cue: match spec.protocol.lift {
            crate::LiftTiming::BeforeBeep => Some(-spec.protocol.preroll),
            crate::LiftTiming::AfterBeep => None,
        },
    };
    let mut partners = Vec::with_capacity(2);
    for k in 0..2 {
        let rng = ChaCha8Rng::seed_from_u64(derive_seed(spec.seed, &format!("partner{k}")));
        let p = Partner::new(&spec.traits[k], spec.partners[k], ctx.clone(), rng).map_err(|e| {
            Error::Partner {
                trial: spec.id.clone(),
                partner: k + 1,
                error: e,
            }
        })?;
        partners.push(p);
    }
    let mut gait_rng = ChaCha8Rng::seed_from_u64(derive_seed(spec.seed, "gait"));
    if gait_rng.random::<f64>() < spec.gait_lock_probability {
        let n: f64 = StandardNormal.sample(&mut gait_rng);
        let (f, ph) = (partners[0].step_frequency(), partners[0].gait_phase());
        partners[1].lock_gait(f, ph + 0.3 * n);
    }
    let mut partners: [Partner; 2] = partners.try_into().map_err(|_| Error::InvalidSpec {
        field: "partners".into(),
        message: "expected two partners".into(),
    })?;

    // Steps before the recording starts (the pre-roll of the paper's
    // protocol: lift and hold, not logged); time 0 is the recording's start.
    let i0 = (spec.protocol.preroll_time() / dt).round() as usize;
    let n_steps = i0 + (spec.max_duration / dt).ceil() as usize;
    let cap = (n_steps - i0) / dec + 2;
    let mut log = RawLog {
        channels: Vec::with_capacity(cap),
        intent: [Vec::with_capacity(cap), Vec::with_capacity(cap)],
        phase: [Vec::with_capacity(cap), Vec::with_capacity(cap)],
    };
    let fs = 1.0 / dt;
    let aa = Butterworth::new(4, rig_p.anti_alias_cutoff_hz, fs);
    let mut filters = [aa; N_CH];
    let mut settled = false;

    let unstable = |time: f64, what: String| Error::Unstable {
        trial: spec.id.clone(),
        time,
        what,
    };
    let mut hold_start: Option<f64> = None;
    let mut ended_at_goal = false;
    let mut actions = [(Vector3::zeros(), Vector3::zeros(), Vector3::zeros()); 2];
    let mut applied = [Vector3::zeros(); 2];
    let mut state = rig.tray();
    for i in 0..n_steps {
        let time = (i as f64 - i0 as f64) * dt;
        let up = state.orientation * Vector3::z();
        for k in 0..2 {
            let local = handles[k];
            let axis = state.orientation * (handles[1 - k] - local).normalize();
            let sense = Sensation {
                time,
                handle_position: state.point(local),
                handle_velocity: state.point_velocity(local),
                tray_axis: axis,
                tray_up: up,
                tray_angular_velocity: state.angular_velocity,
            };
            let a = partners[k].step(&sense);
            let fmag = a.force.norm();
            if !(fmag.is_finite() && a.torque.iter().all(|v| v.is_finite())) {
                return Err(unstable(
                    time,
                    format!("partner {} hand force is not finite", k + 1),
                ));
            }
            if fmag > rig_p.max_force {
                return Err(unstable(
                    time,
                    format!(
                        "partner {} hand force {fmag:.3e} N exceeds {} N",
                        k + 1,
                        rig_p.max_force
                    ),
                ));
            }
            applied[k] = a.force;
            actions[k] = (a.force, sense.handle_position, a.torque);
        }
        rig.set_actions(&actions);
        rig.step();
        let next = rig.tray();
        if !next.is_finite() {
            return Err(unstable(time + dt, "tray state is not finite".into()));
        }
        let speed = next.linear_velocity.norm();
        if speed > rig_p.max_speed || next.angular_velocity.norm() > 10.0 * rig_p.max_speed {
            return Err(unstable(
                time + dt,
                format!(
                    "tray speed {speed:.3e} m/s or spin {:.3e} rad/s out of bounds",
                    next.angular_velocity.norm()
                ),
            ));
        }
        // IMU: specific force (acceleration minus gravity) and rate, body frame.
        let accel = (next.linear_velocity - state.linear_velocity) / dt;
        let inv = state.orientation.inverse();
        let f_spec = inv * (accel + Vector3::new(0.0, 0.0, GRAVITY));
        let gyro = inv * state.angular_velocity;
        let hp = [state.point(handles[0]), state.point(handles[1])];
        let q = state.orientation.quaternion();
        let ch: [f64; N_CH] = [
            applied[0].x,
            applied[0].y,
            applied[0].z,
            applied[1].x,
            applied[1].y,
            applied[1].z,
            hp[0].x,
            hp[0].y,
            hp[0].z,
            hp[1].x,
            hp[1].y,
            hp[1].z,
            state.position.x,
            state.position.y,
            state.position.z,
            q.w,
            q.i,
            q.j,
            q.k,
            f_spec.x,
            f_spec.y,
            f_spec.z,
            gyro.x,
            gyro.y,
            gyro.z,
        ];
        if !settled {
            for (f, &x) in filters.iter_mut().zip(&ch) {
                f.settle(x);
            }
            settled = true;
        }
        let mut out = [0.0; N_CH];
        for ((o, f), &x) in out.iter_mut().zip(filters.iter_mut()).zip(&ch) {
            *o = f.process(x);
        }
        if i >= i0 && (i - i0).is_multiple_of(dec) {
            log.channels.push(out);
            for (k, p) in partners.iter().enumerate() {
                log.intent[k].push(p.intent());
                log.phase[k].push(p.phase());
            }
            if let Some(t0) = hold_start {
                if time - t0 >= rig_p.hold_after_arrival {
                    ended_at_goal = true;
                    state = next;
                    break;
                }
            }
        }
        state = next;
        // Arrival: tray centre within the radius of a goal, held still, and
        // a partner releasing.
        if hold_start.is_none() {
            let releasing = partners.iter().any(|p| p.phase() == Phase::Release);
            let still = Vector3::new(state.linear_velocity.x, state.linear_velocity.y, 0.0).norm()
                < rig_p.rest_speed;
            if releasing && still && nearest_goal(spec, &state.position).is_some() {
                hold_start = Some(time);
            }
        }
    }
    let outcome = Outcome {
        // Released within a goal's radius; a timed-out trial reached none.
        reached_goal: if ended_at_goal {
            nearest_goal(spec, &state.position)
        } else {
            None
        },
        timed_out: !ended_at_goal,
        conceded_at: [
            partners[0].first_concession(),
            partners[1].first_concession(),
        ],
    };
    let (recording, truth) = finish(spec, log)?;
    Ok(TrialOutput {
        recording,
        truth,
        outcome,
    })
}

/// The goal (1-based) within the arrival radius of the tray centre.
fn nearest_goal(spec: &TrialSpec, p: &Vector3<f64>) -> Option<usize> {
    spec.goals
        .iter()
        .enumerate()
        .map(|(i, g)| (i, (g.position[0] - p.x).hypot(g.position[1] - p.y)))
        .filter(|&(_, d)| d < spec.arrival_radius)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i + 1)
}

/// Adds sensor noise at the log rate, derives velocities and builds the
/// recording and the ground truth.
fn finish(spec: &TrialSpec, log: RawLog) -> Result<(Recording, GroundTruth), Error> {
    let n = log.channels.len();
    let rate = spec.rig.log_rate_hz;
    let ldt = 1.0 / rate;
    let nz = &spec.noise;
    let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(spec.seed, "noise"));
    let mut normal = move || -> f64 { StandardNormal.sample(&mut rng) };
    // t_k = k / rate exactly (not k * (1 / rate), which is off by an ulp or
    // two), as the import writes it: a join on `t` needs no rounding.
    let time: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();

    // F/T sensors: tare residual and drift rate per axis (sensor = tray frame).
    let mut tare = [[0.0; 3]; 2];
    let mut drift = [[0.0; 3]; 2];
    for k in 0..2 {
        for a in 0..3 {
            tare[k][a] = nz.force_tare_sigma * normal();
            drift[k][a] = nz.force_drift_rate_sigma * normal();
        }
    }
    let accel_bias: [f64; 3] = std::array::from_fn(|_| nz.imu_accel_bias_sigma * normal());
    let gyro_bias: [f64; 3] = std::array::from_fn(|_| nz.imu_gyro_bias_sigma * normal());

    let mut handles: [HandleSignals; 2] = Default::default();
    let mut tray = TraySignals::default();
    for h in handles.iter_mut() {
        h.force.reserve(n);
        h.position.reserve(n);
    }
    let mut pos_ch: [Vec<f64>; 6] = Default::default(); // noisy mocap positions
    for (i, c) in log.channels.iter().enumerate() {
        let t = time[i];
        let q =
            UnitQuaternion::new_normalize(nalgebra::Quaternion::new(c[15], c[16], c[17], c[18]));
        for k in 0..2 {
            let f = Vector3::new(c[3 * k], c[3 * k + 1], c[3 * k + 2]);
            let e = Vector3::from_fn(|a, _| {
                nz.force_sigma[a] * normal() + tare[k][a] + drift[k][a] * t
            });
            let fw = f + q * e;
            handles[k].force.push([fw.x, fw.y, fw.z]);
            let mut p = [0.0; 3];
            for a in 0..3 {
                p[a] = c[6 + 3 * k + a] + nz.mocap_sigma * normal();
                pos_ch[3 * k + a].push(p[a]);
            }
            handles[k].position.push(p);
        }
        tray.position.push(std::array::from_fn(|a| {
            c[12 + a] + nz.mocap_sigma * normal()
        }));
        let qc = q.quaternion();
        tray.orientation.push([qc.w, qc.i, qc.j, qc.k]);
        tray.imu_accel.push(std::array::from_fn(|a| {
            c[19 + a] + accel_bias[a] + nz.imu_accel_sigma * normal()
        }));
        tray.imu_gyro.push(std::array::from_fn(|a| {
            c[22 + a] + gyro_bias[a] + nz.imu_gyro_sigma * normal()
        }));
    }
    // Velocity as the mocap pipeline derives it.
    // Velocity as the mocap pipeline derives it: the one implementation of
    // the workspace (`recording::filter::mocap_velocity`, which the import
    // uses too): zero-phase 2nd-order Butterworth with odd-reflection
    // padding, then central difference on the time stamps.
    let vf = recording::filter::VelocityFilterParams {
        cutoff_hz: nz.velocity_cutoff_hz,
        zero_phase: true,
    };
    let vel_ch: Vec<Vec<f64>> = pos_ch
        .iter()
        .map(|ch| recording::filter::mocap_velocity(&time, ch, rate, &vf))
        .collect();
    for k in 0..2 {
        handles[k].velocity = (0..n)
            .map(|i| [vel_ch[3 * k][i], vel_ch[3 * k + 1][i], vel_ch[3 * k + 2][i]])
            .collect();
    }
    let finite = handles.iter().all(|h| {
        h.force
            .iter()
            .chain(&h.position)
            .chain(&h.velocity)
            .all(|v| v.iter().all(|x| x.is_finite()))
    });
    if !finite {
        return Err(Error::Unstable {
            trial: spec.id.clone(),
            time: n as f64 * ldt,
            what: "non-finite logged signal".into(),
        });
    }
    let recording = Recording {
        trial_id: spec.id.clone(),
        sample_rate_hz: rate,
        time,
        beep_time: spec.beep_time,
        goals: spec.goals.clone(),
        handles,
        tray: Some(tray),
    };
    let truth = GroundTruth {
        intent: log.intent,
        phase: log.phase,
    };
    Ok((recording, truth))
}
