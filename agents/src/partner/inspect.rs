//! Inspection: what a partner has in mind at a step, for tracing a trial.
//!
//! The recording and its truth say what the partner did (its forces, its
//! intent, its phase); this says why: the disagreement integral against
//! its threshold, the effort that drives it, the timers of urgency and
//! stall, the weights of walking toward the own goal and assisting the
//! inferred one, the push-pull pulse and the stiffness. `comanip trace`
//! writes it beside a trial of a dataset. Reading it changes nothing:
//! [`Partner::inspect`] takes `&self`.

use recording::Importance;

use super::decision::STALL_SPEED;
use super::Partner;

/// A partner's inner state after a step (see [`PartnerState::fields`] for
/// the units).
#[derive(Debug, Clone, PartialEq)]
pub struct PartnerState {
    /// The goal the partner holds as its own, 1-based (none for a
    /// follower); kept after a concession.
    pub own_goal: Option<usize>,
    /// The partner has given up the goal it held and follows.
    pub conceded: bool,
    /// How many times it gave up a goal it held.
    pub concessions: u32,
    /// The goal it infers the dyad heads for, 1-based.
    pub inferred: Option<usize>,
    /// The opposing effort of its last percept, N (at the step of a
    /// concession, as the partner feels it after giving in).
    pub effort: f64,
    /// The disagreement integral, N s.
    pub disagreement: f64,
    /// The concession threshold the integral is compared with, N s.
    pub threshold: f64,
    /// Time the tray has not come toward the own goal (urgency), s.
    pub stuck_timer: f64,
    /// Time in a stall, s, against the partner's patience.
    pub stall_timer: f64,
    /// The partner's tolerance of a stall, s.
    pub patience: f64,
    /// Weight of walking toward the own goal, 0..1.
    pub a_own: f64,
    /// Weight of assisting toward the inferred goal, 0..1.
    pub a_inf: f64,
    /// A hard partner that feels opposition (it stiffens and pulses).
    pub in_conflict: bool,
    /// The partner takes the dyad to agree on the way.
    pub agreeing: bool,
    /// The other's push against the own way beyond the grip balance, N
    /// (what ends an agreement above the opposition deadband; 0 unless the
    /// partner holds its own goal).
    pub push: f64,
    /// Time the inferred goal has stood, s.
    pub confident_timer: f64,
    /// A push-pull pulse is commanded.
    pub pulsing: bool,
    /// Horizontal force of the pulse as the muscles deliver it, N.
    pub pulse_force: f64,
    /// Multiplier of the hand stiffness.
    pub stiffness_scale: f64,
    /// The interaction force the partner feels (its spring-damper force,
    /// reversed), world frame x and y, N.
    pub felt: [f64; 2],
    /// Velocity of the partner's body (where its hand target walks), world
    /// frame x and y, m/s.
    pub body_velocity: [f64; 2],
    /// The handle velocity the partner's decisions saw (its percept, a
    /// reaction delay old), world frame x and y, m/s.
    pub seen_velocity: [f64; 2],
    /// Angle between that velocity and the way from the perceived tray
    /// centre to the goal the partner walks toward, degrees (none without
    /// such a goal or below the stall speed, 0.05 m/s): the agreement needs
    /// it within about 14 degrees.
    pub walk_error_deg: Option<f64>,
}

impl PartnerState {
    /// Column names with their units, in the order of [`PartnerState::fields`].
    pub const COLUMNS: [&'static str; 26] = [
        "own_goal",
        "conceded",
        "concessions",
        "inferred",
        "effort_n",
        "disagreement_ns",
        "threshold_ns",
        "stuck_s",
        "stall_s",
        "patience_s",
        "a_own",
        "a_inf",
        "in_conflict",
        "agreeing",
        "push_n",
        "confident_s",
        "pulsing",
        "pulse_force_n",
        "stiffness_scale",
        "felt_x_n",
        "felt_y_n",
        "body_vx_m_s",
        "body_vy_m_s",
        "seen_vx_m_s",
        "seen_vy_m_s",
        "walk_error_deg",
    ];

    /// The values of [`PartnerState::COLUMNS`] (flags as 0 or 1; a goal
    /// that is not there as `None`).
    #[must_use]
    pub fn fields(&self) -> [Option<f64>; 26] {
        let flag = |b: bool| Some(if b { 1.0 } else { 0.0 });
        let goal = |g: Option<usize>| g.map(|g| g as f64);
        [
            goal(self.own_goal),
            flag(self.conceded),
            Some(f64::from(self.concessions)),
            goal(self.inferred),
            Some(self.effort),
            Some(self.disagreement),
            Some(self.threshold),
            Some(self.stuck_timer),
            Some(self.stall_timer),
            Some(self.patience),
            Some(self.a_own),
            Some(self.a_inf),
            flag(self.in_conflict),
            flag(self.agreeing),
            Some(self.push),
            Some(self.confident_timer),
            flag(self.pulsing),
            Some(self.pulse_force),
            Some(self.stiffness_scale),
            Some(self.felt[0]),
            Some(self.felt[1]),
            Some(self.body_velocity[0]),
            Some(self.body_velocity[1]),
            Some(self.seen_velocity[0]),
            Some(self.seen_velocity[1]),
            self.walk_error_deg,
        ]
    }
}

impl Partner {
    /// The partner's inner state after its last step.
    #[must_use]
    pub fn inspect(&self) -> PartnerState {
        let d = &self.decision;
        let importance = self.config.importance;
        let threshold = match importance {
            Importance::Follower => 0.0,
            _ => d.bound(&self.t, importance).0,
        };
        let felt = -self.hand.last_interaction;
        let goals = super::Goals(&self.ctx.goals);
        let (effort, push, seen_velocity, walk_error_deg) = match d.seen {
            Some(seen) => {
                let error = d
                    .walking_goal()
                    .filter(|_| seen.velocity.norm() > STALL_SPEED)
                    .map(|g| {
                        goals
                            .cosine_to(g, seen.velocity, seen.centre)
                            .clamp(-1.0, 1.0)
                            .acos()
                            .to_degrees()
                    });
                (
                    d.effort(goals, &seen),
                    d.push(goals, &seen),
                    [seen.velocity.x, seen.velocity.y],
                    error,
                )
            }
            None => (0.0, 0.0, [0.0; 2], None),
        };
        PartnerState {
            own_goal: d.own_goal.map(|g| g + 1),
            conceded: d.conceded_at.is_some(),
            concessions: d.concessions,
            inferred: d.inferred.map(|g| g + 1),
            effort,
            disagreement: d.disagreement,
            threshold,
            stuck_timer: d.stuck_timer,
            stall_timer: d.stall_timer,
            patience: d.patience,
            a_own: d.a_own,
            a_inf: d.a_inf,
            in_conflict: d.in_conflict,
            agreeing: d.agreeing,
            push,
            confident_timer: d.confident_timer,
            pulsing: self.pulse.start.is_some(),
            pulse_force: self.pulse.force.norm(),
            stiffness_scale: self.hand.stiffness_scale,
            felt: [felt.x, felt.y],
            body_velocity: [self.body.body_vel.x, self.body.body_vel.y],
            seen_velocity,
            walk_error_deg,
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use recording::{GoalConfig, Importance};

    use super::super::testkit;
    use super::*;
    use crate::PartnerTraits;

    fn partner(importance: Importance, goal: Option<usize>) -> Partner {
        Partner::new(
            &PartnerTraits::default(),
            GoalConfig { importance, goal },
            testkit::ctx(),
            ChaCha8Rng::seed_from_u64(5),
        )
        .expect("valid partner")
    }

    #[test]
    fn a_fresh_partner_holds_its_goal_with_a_calm_integral() {
        let p = partner(Importance::Hard, Some(2));
        let s = p.inspect();
        assert_eq!(s.own_goal, Some(2));
        assert!(!s.conceded && s.concessions == 0 && s.inferred.is_none());
        assert_eq!(s.disagreement, 0.0);
        // The hard threshold: the trait's, times the hard factor.
        let t = PartnerTraits::default();
        let want = t.concession_threshold * t.hard_concession_factor;
        assert!(
            (s.threshold - want).abs() < 1e-12,
            "{} vs {want}",
            s.threshold
        );
        assert_eq!(s.fields().len(), PartnerState::COLUMNS.len());
        // A follower has no goal and no threshold.
        let f = partner(Importance::Follower, None).inspect();
        assert_eq!(f.own_goal, None);
        assert_eq!(f.threshold, 0.0);
        assert_eq!(f.fields()[0], None);
    }

    #[test]
    fn the_state_is_the_stages_state_in_the_trace_units() {
        // After a lift and some steps the inspected values are the stages'
        // own: goals 1-based, the felt force the reversed spring-damper
        // force, the threshold doubled by an earlier concession.
        let mut p = partner(Importance::Soft, Some(1));
        let h = Vector3::new(-0.2, 0.0, 0.75);
        for i in 0..1500 {
            p.step(&testkit::sensation(
                f64::from(i) * 1e-3,
                h,
                Vector3::zeros(),
            ));
        }
        p.decision.inferred = Some(2);
        p.decision.concessions = 1;
        let s = p.inspect();
        assert_eq!((s.own_goal, s.inferred), (Some(1), Some(3)));
        let felt = -p.hand.last_interaction;
        assert!(felt.norm() > 0.0, "the hand holds the tray");
        assert_eq!(s.felt, [felt.x, felt.y]);
        assert_eq!(s.stiffness_scale, p.hand.stiffness_scale);
        let t = PartnerTraits::default();
        assert!((s.threshold - 2.0 * t.concession_threshold).abs() < 1e-12);
        // The handle stands still: no walking direction to judge.
        assert_eq!(s.seen_velocity, [0.0, 0.0]);
        assert_eq!(s.walk_error_deg, None);
    }
}
