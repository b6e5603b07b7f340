//! Hand: the force and torque the partner applies on the tray.
//!
//! From the hand target, the handle's position and velocity, the tray frame,
//! the decision state and the phase it computes, in this order: the
//! stiffness scale (stiffer in a hard partner's conflict, softer while
//! uncertain; [`HandState::update_stiffness`]), the anisotropic
//! spring-damper toward the target ([`HandState::spring`]), the learnt
//! vertical load support, the grasp squeeze with its drift (the one random
//! draw of a step), the push-pull pulse through the muscles' activation
//! ([`PulseState::deliver`]) and the wrist torque keeping the tray level
//! ([`wrist_torque`]). It writes [`HandState`] and [`PulseState`].

use nalgebra::{Vector2, Vector3};
use rand_chacha::ChaCha8Rng;
use recording::{Importance, Phase};

use super::decision::DecisionState;
use super::target::HandTarget;
use super::{horizontal, minjerk, Env, HandAction, Now};
use crate::noise::OrnsteinUhlenbeck;
use crate::PartnerTraits;

/// Time constant of muscle activation and deactivation for a voluntary
/// push, s (lit: activation 10-20 ms, deactivation 30-60 ms, Zajac 1989).
const MUSCLE_ACTIVATION: f64 = 0.04;

/// Largest vertical load the partner will learn to hold, N.
const MAX_LOAD: f64 = 100.0;

/// The hand's adaptive state and what it applied last.
#[derive(Debug, Clone)]
pub(super) struct HandState {
    /// Learnt vertical load support (feed-forward), N.
    pub(super) load_ff: f64,
    /// The force applied on the tray at the last step, world frame, N.
    pub(super) last_force: Vector3<f64>,
    /// Horizontal spring-damper part of the last force: what the partner
    /// feels as interaction (its own grasp, load support and pulses are
    /// intentional and known to it, so they are not "felt").
    pub(super) last_interaction: Vector2<f64>,
    /// Multiplier of the hand stiffness (follows its target over 0.2 s).
    pub(super) stiffness_scale: f64,
    /// Per-trial grasp (squeeze) offset, N.
    pub(super) grasp_offset: f64,
    /// Slow drift of the grasp force.
    pub(super) grasp_drift: OrnsteinUhlenbeck,
}

/// A push-pull pulse of a hard partner: started by the decision stage,
/// delivered by the hand.
#[derive(Debug, Clone)]
pub(super) struct PulseState {
    /// Start of the pulse under way.
    pub(super) start: Option<f64>,
    /// Earliest start of the next pulse, s.
    pub(super) next: f64,
    /// Force of the push-pull pulse as the muscles deliver it, N.
    pub(super) force: Vector2<f64>,
}

impl PulseState {
    /// No pulse.
    pub(super) fn new() -> Self {
        PulseState {
            start: None,
            next: 0.0,
            force: Vector2::zeros(),
        }
    }

    /// Push-pull pulse toward the own goal: the command, which a
    /// concession cuts off at once, and the muscle force that follows it.
    /// Returns the force delivered, horizontal.
    pub(super) fn deliver(
        &mut self,
        env: &Env,
        now: &Now,
        own_goal: Option<usize>,
        conceded_at: Option<f64>,
    ) -> Vector2<f64> {
        let t = env.t;
        let dt = now.dt;
        let time = now.time;
        let centre = now.frame.centre;
        // The command, which a concession cuts off at once ...
        let mut pulse_cmd = Vector2::zeros();
        if let (Some(t0), Some(g)) = (self.start, own_goal) {
            let x = (time - t0) / t.pulse_duration;
            if x >= 1.0 || conceded_at.is_some() {
                self.start = None;
                self.next = time + t.pulse_pause;
            } else {
                let to = env.goals.pos(g) - centre;
                if to.norm() > 1e-6 {
                    let d = to.normalize();
                    pulse_cmd = d * (t.pulse_amplitude * (std::f64::consts::PI * x).sin().powi(2));
                }
            }
        }
        // ... and the muscle force, which follows the command through its
        // activation dynamics (`MUSCLE_ACTIVATION`), so a cut-off push dies
        // out over tens of milliseconds instead of within one step.
        self.force += (pulse_cmd - self.force) * (dt / MUSCLE_ACTIVATION).min(1.0);
        self.force
    }
}

/// The stiffness multiplier the partner tends to: 1 at rest, the conflict
/// scale in a hard partner's conflict, the uncertainty scale while its path
/// is uncertain (a follower until confident of a goal, a soft partner while
/// negotiating).
fn stiffness_target(
    t: &PartnerTraits,
    importance: Importance,
    acting: bool,
    d: &DecisionState,
    phase: Phase,
) -> f64 {
    let uncertain = match importance {
        Importance::Follower => !(d.inferred.is_some() && d.confident_timer > 0.3),
        Importance::Soft => phase == Phase::Negotiate,
        Importance::Hard => false,
    };
    if !acting {
        1.0
    } else if d.in_conflict {
        t.conflict_stiffness_scale
    } else if uncertain {
        t.uncertainty_stiffness_scale
    } else {
        1.0
    }
}

/// Wrist: keep the tray level about its long axis (`axis3`, the tray axis
/// as sensed), against the tilt of its up axis and its roll rate.
fn wrist_torque(
    t: &PartnerTraits,
    axis3: Vector3<f64>,
    tray_up: Vector3<f64>,
    tray_angular_velocity: Vector3<f64>,
    acting: bool,
) -> Vector3<f64> {
    let axis = axis3.normalize();
    let tilt = tray_up.cross(&Vector3::z());
    let tq =
        t.wrist_stiffness * tilt.dot(&axis) - t.wrist_damping * tray_angular_velocity.dot(&axis);
    if acting {
        axis * tq
    } else {
        Vector3::zeros()
    }
}

impl HandState {
    /// At the start of a trial, with the per-trial grasp offset and drift.
    pub(super) fn new(grasp_offset: f64, grasp_drift: OrnsteinUhlenbeck) -> Self {
        HandState {
            load_ff: 0.0,
            last_force: Vector3::zeros(),
            last_interaction: Vector2::zeros(),
            stiffness_scale: 1.0,
            grasp_offset,
            grasp_drift,
        }
    }

    /// The stiffness stage: the scale follows its target over 0.2 s.
    pub(super) fn update_stiffness(
        &mut self,
        env: &Env,
        now: &Now,
        d: &DecisionState,
        phase: Phase,
    ) {
        let scale_target = stiffness_target(env.t, env.importance, now.acting, d, phase);
        self.stiffness_scale += (scale_target - self.stiffness_scale) * (now.dt / 0.2);
    }

    /// The spring-damper `K (h* - h) + B (dh* - dh)`, `B = c K`, with `K`
    /// anisotropic in the tray frame and scaled by the stiffness scale.
    pub(super) fn spring(&self, t: &PartnerTraits, now: &Now, target: &HandTarget) -> Vector3<f64> {
        let (u, w) = (now.frame.u, now.frame.w);
        let s_k = self.stiffness_scale;
        let err = target.pos - now.s.handle_position;
        let derr = target.vel - now.s.handle_velocity;
        let u3 = Vector3::new(u.x, u.y, 0.0);
        let w3 = Vector3::new(w.x, w.y, 0.0);
        let z3 = Vector3::z();
        let k_along = s_k * t.stiffness_along;
        let k_lat = s_k * t.stiffness_lateral;
        let k_vert = s_k * t.stiffness_vertical;
        let c = t.damping_ratio_time;
        let spring = |e: Vector3<f64>, de: Vector3<f64>| -> Vector3<f64> {
            u3 * (k_along * (u3.dot(&e) + c * u3.dot(&de)))
                + w3 * (k_lat * (w3.dot(&e) + c * w3.dot(&de)))
                + z3 * (k_vert * (e.z + c * de.z))
        };
        spring(err, derr)
    }
}

/// The hand stage of one step (after [`HandState::update_stiffness`]): the
/// action on the tray toward `target`.
pub(super) fn act(
    hand: &mut HandState,
    pulse: &mut PulseState,
    rng: &mut ChaCha8Rng,
    env: &Env,
    now: &Now,
    d: &DecisionState,
    target: &HandTarget,
) -> HandAction {
    let t = env.t;
    let dt = now.dt;
    let u = now.frame.u;
    let u3 = Vector3::new(u.x, u.y, 0.0);
    let z3 = Vector3::z();
    let mut force = hand.spring(t, now, target);
    hand.last_interaction = horizontal(force);

    // Load learning (vertical feed-forward), only once acting.
    if now.acting {
        hand.load_ff =
            (hand.load_ff + force.z * (dt / t.load_adaptation_time)).clamp(-MAX_LOAD, MAX_LOAD);
    }
    force.z += hand.load_ff;

    // Grasp: builds up during the lift.
    let drift = hand.grasp_drift.step(rng);
    if now.acting {
        let grip = minjerk(now.since / t.lift_duration) * (hand.grasp_offset + drift);
        force += u3 * grip + z3 * (t.grasp_crosstalk * grip);
    }

    let pulse_force = pulse.deliver(env, now, d.own_goal, d.conceded_at);
    force += Vector3::new(pulse_force.x, pulse_force.y, 0.0);

    let s = now.s;
    let torque = wrist_torque(
        t,
        s.tray_axis,
        s.tray_up,
        s.tray_angular_velocity,
        now.acting,
    );

    hand.last_force = force;
    HandAction { force, torque }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;

    use super::super::testkit;
    use super::*;

    fn steady_hand(rng: &mut ChaCha8Rng) -> HandState {
        // No grasp squeeze and no drift: only the spring and the load.
        HandState::new(0.0, OrnsteinUhlenbeck::new(0.0, 3.0, 0.001, rng))
    }

    #[test]
    fn stiffness_scale_rises_in_conflict_and_falls_while_uncertain() {
        let t = PartnerTraits::default();
        let ctx = testkit::ctx();
        let timing = testkit::timing();
        let s = testkit::sensation(2.0, Vector3::new(0.0, -0.33, 0.9), Vector3::zeros());
        let now = testkit::now(&timing, &ctx, &s);
        let scale_after = |importance, d: &DecisionState, phase, secs: f64| {
            let env = testkit::env(&t, &ctx, importance, &timing);
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            let mut hand = steady_hand(&mut rng);
            for _ in 0..(secs / ctx.dt).round() as usize {
                hand.update_stiffness(&env, &now, d, phase);
            }
            hand.stiffness_scale
        };
        let mut hard = DecisionState::new(Some(0), false, 1.0);
        hard.in_conflict = true;
        // First order with 0.2 s: e^-1 of the way left after 0.2 s.
        let s1 = scale_after(Importance::Hard, &hard, Phase::Negotiate, 0.2);
        let expect =
            t.conflict_stiffness_scale - (t.conflict_stiffness_scale - 1.0) * (-1.0f64).exp();
        assert!((s1 - expect).abs() < 1e-3, "{s1} vs {expect}");
        let s2 = scale_after(Importance::Hard, &hard, Phase::Negotiate, 2.0);
        assert!((s2 - t.conflict_stiffness_scale).abs() < 1e-4, "{s2}");
        // A soft partner negotiating is uncertain: softer.
        let soft = DecisionState::new(Some(0), false, 1.0);
        let s3 = scale_after(Importance::Soft, &soft, Phase::Negotiate, 2.0);
        assert!((s3 - t.uncertainty_stiffness_scale).abs() < 1e-4, "{s3}");
        assert_eq!(
            scale_after(Importance::Soft, &soft, Phase::Navigate, 2.0),
            1.0
        );
        // A follower until it is confident of a goal.
        let mut follower = DecisionState::new(None, true, 1.0);
        let s4 = scale_after(Importance::Follower, &follower, Phase::Navigate, 2.0);
        assert!((s4 - t.uncertainty_stiffness_scale).abs() < 1e-4, "{s4}");
        follower.inferred = Some(1);
        follower.confident_timer = 0.5;
        assert_eq!(
            scale_after(Importance::Follower, &follower, Phase::Navigate, 2.0),
            1.0
        );
    }

    #[test]
    fn load_learning_converges_to_the_held_weight() {
        // The handle on a 1.05 kg point mass under gravity, moved only
        // vertically by the hand's force: the learnt load takes over the
        // weight from the spring, and the hand ends at its target.
        let t = PartnerTraits::default();
        let ctx = testkit::ctx();
        let timing = testkit::timing();
        let env = testkit::env(&t, &ctx, Importance::Soft, &timing);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut hand = steady_hand(&mut rng);
        let mut pulse = PulseState::new();
        let d = DecisionState::new(Some(1), false, 1.0);
        let (m, g) = (1.05, 9.81);
        let target = HandTarget {
            pos: Vector3::new(0.0, -0.33, 0.9),
            vel: Vector3::zeros(),
        };
        let (mut z, mut vz) = (0.9, 0.0);
        for i in 0..10_000 {
            let time = 2.0 + i as f64 * ctx.dt;
            let s = testkit::sensation(
                time,
                Vector3::new(0.0, -0.33, z),
                Vector3::new(0.0, 0.0, vz),
            );
            let now = testkit::now(&timing, &ctx, &s);
            let a = act(&mut hand, &mut pulse, &mut rng, &env, &now, &d, &target);
            vz += (a.force.z - m * g) / m * ctx.dt;
            z += vz * ctx.dt;
        }
        assert!(
            (hand.load_ff - m * g).abs() < 0.05,
            "learnt {} N",
            hand.load_ff
        );
        assert!((z - 0.9).abs() < 2e-4, "hand {z}");
        assert!((hand.last_force.z - m * g).abs() < 0.05);
    }

    #[test]
    fn pulse_force_follows_the_command_with_the_activation_lag() {
        let t = PartnerTraits::default();
        let ctx = testkit::ctx();
        let timing = testkit::timing();
        let env = testkit::env(&t, &ctx, Importance::Hard, &timing);
        let mut pulse = PulseState::new();
        // A pulse toward g2 (+x) under way, around its peak (x = 0.46-0.54).
        let t0 = 2.0 - 0.46 * t.pulse_duration;
        pulse.start = Some(t0);
        let steps = (MUSCLE_ACTIVATION / ctx.dt).round() as usize;
        let mut f = Vector2::zeros();
        for i in 0..steps {
            let time = 2.0 + i as f64 * ctx.dt;
            let s = testkit::sensation(time, Vector3::new(0.0, -0.33, 0.9), Vector3::zeros());
            let now = testkit::now(&timing, &ctx, &s);
            f = pulse.deliver(&env, &now, Some(1), None);
        }
        // One activation time constant: about 1 - 1/e of the command (which
        // stays within 2 % of the amplitude over these 40 ms).
        let frac = f.x / t.pulse_amplitude;
        assert!(frac > 0.62 && frac < 0.64, "{frac}");
        assert!(f.y.abs() < 1e-12);
        // A concession cuts the command off at once; the force dies out
        // with the same lag, and the next pulse waits for the pause.
        let time = 2.0 + steps as f64 * ctx.dt;
        let s = testkit::sensation(time, Vector3::new(0.0, -0.33, 0.9), Vector3::zeros());
        let now = testkit::now(&timing, &ctx, &s);
        let peak = f.x;
        let mut g = pulse.deliver(&env, &now, Some(1), Some(time));
        assert_eq!(pulse.start, None);
        assert!((pulse.next - (time + t.pulse_pause)).abs() < 1e-12);
        for _ in 1..steps {
            g = pulse.deliver(&env, &now, Some(1), Some(time));
        }
        // First order, discretised: (1 - dt / MUSCLE_ACTIVATION)^steps
        // (close to e^-1).
        let left = g.x / peak;
        let expect = (1.0 - ctx.dt / MUSCLE_ACTIVATION).powi(steps as i32);
        assert!((left - expect).abs() < 1e-12, "{left} vs {expect}");
    }

    #[test]
    fn wrist_torque_levels_a_rolled_tray_only_once_acting() {
        let t = PartnerTraits::default();
        // The tray rolled about its axis (+y) by 0.1 rad: up tilts toward +x.
        let up = Vector3::new(0.1f64.sin(), 0.0, 0.1f64.cos());
        let tq = wrist_torque(&t, Vector3::y(), up, Vector3::zeros(), true);
        // A restoring torque about -y, the wrist stiffness times the tilt.
        assert!(
            (tq.y + t.wrist_stiffness * 0.1f64.sin()).abs() < 1e-12,
            "{tq}"
        );
        assert_eq!(
            wrist_torque(&t, Vector3::y(), up, Vector3::zeros(), false),
            Vector3::zeros()
        );
        // Damping against the roll rate.
        let tq = wrist_torque(
            &t,
            Vector3::y(),
            Vector3::z(),
            Vector3::new(0.0, 2.0, 0.0),
            true,
        );
        assert!((tq.y + 2.0 * t.wrist_damping).abs() < 1e-12, "{tq}");
    }
}
