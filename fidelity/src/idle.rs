//! The idle phase, the first reaction, and the lift and walk timings.
//!
//! The paper's idle is "the period before any movement takes place", in
//! which "no participant exerts force and the object stays still", and its
//! beep "initiates participants' movement". Two spans are measured:
//!
//! - **quiet span**: from the beep to the first reaction of a partner (a
//!   ground-truth change, see `truth`). Before anyone reacts, the tray centre
//!   should move less than [`Definitions::reaction_motion_m`] from where it
//!   was at the beep and no hand's horizontal force should change by more
//!   than [`Definitions::reaction_force_n`] from its value at the beep (a
//!   steady grip is allowed). Its end comes from the truth, not from these
//!   thresholds, so the test is not circular; without truth it is skipped.
//! - **idle span**: from the beep to the start of the action phase that
//!   Algorithm 1 detects (the earlier of the two partners' `t0`,
//!   `recognizer::action_phase::detect` on `recognizer::power`): the span the
//!   recognizer trains its idle class on. A lift inside it shows as
//!   centimetres of tray motion.
//!
//! The **first reaction** from the signals alone is the first sample after
//! the beep where any hand's force (3-D: taking the weight for a lift is a
//! reaction too) departs by more than `reaction_force_n` from its value at
//! the beep, or the tray centre has moved more than `reaction_motion_m`.
//!
//! **Lift**: from the first sample where a handle has risen
//! [`Definitions::lift_start_m`] to the first carried sample. **Walk**: from
//! the first sample after the beep where the tray centre's horizontal speed
//! reaches [`Definitions::walk_speed`] to the last such sample.

use recognizer::action_phase::detect;
use recognizer::power::PowerSignals;
use recording::Recording;

use crate::kinematics::{dist3, dist_h, Kinematics};
use crate::Definitions;

/// What happens to the tray and the forces over a span that starts at the
/// beep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Idle {
    /// Length of the span, s (0 when it ends before the beep).
    pub duration: f64,
    /// Largest displacement of the tray centre from its beep position, m.
    pub motion: f64,
    /// Largest horizontal force change of a hand from its beep value, N.
    pub force_change: f64,
}

/// Idle, reaction and timing measurements of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct IdleMeasures {
    /// The idle span (beep to Algorithm 1's action phase); `None` when
    /// Algorithm 1 finds no action phase.
    pub span: Option<Idle>,
    /// Beep to the first reaction (signals), s.
    pub reaction: Option<f64>,
    /// Lift duration, s (`None`: no lift in the recording).
    pub lift_duration: Option<f64>,
    /// Beep to walk onset, s.
    pub walk_onset: Option<f64>,
    /// Walk duration, s.
    pub walk_duration: Option<f64>,
}

/// The idle measurements of a trial.
#[must_use]
pub fn measure(rec: &Recording, kin: &Kinematics, defs: &Definitions) -> IdleMeasures {
    let n = rec.len();
    let b = kin.beep;
    let power = PowerSignals::compute(rec);
    let t0 = (0..2)
        .filter_map(|k| detect(rec, &power, k, &defs.action_phase))
        .map(|ap| ap.start)
        .min();
    let span = t0.map(|s| quiet(rec, kin, s));
    let reaction = (b..n)
        .find(|&i| {
            dist3(&kin.centre[i], &kin.centre[b]) > defs.reaction_motion_m
                || rec
                    .handles
                    .iter()
                    .any(|h| dist3(&h.force[i], &h.force[b]) > defs.reaction_force_n)
        })
        .map(|i| rec.time[i] - rec.beep_time);
    let lift_duration = match (kin.lift_start, kin.carried_start) {
        (Some(l), Some(c)) if c > l => Some((c - l) as f64 * rec.dt()),
        _ => None,
    };
    let onset = (b..n).find(|&i| kin.speed_h[i] >= defs.walk_speed);
    let walk_onset = onset.map(|i| rec.time[i] - rec.beep_time);
    let walk_duration = onset.and_then(|o| {
        (o..n)
            .rev()
            .find(|&i| kin.speed_h[i] >= defs.walk_speed)
            .map(|e| rec.time[e] - rec.time[o])
    });
    IdleMeasures {
        span,
        reaction,
        lift_duration,
        walk_onset,
        walk_duration,
    }
}

/// Tray motion and horizontal force change from the beep up to (not
/// including) sample `end`.
#[must_use]
pub fn quiet(rec: &Recording, kin: &Kinematics, end: usize) -> Idle {
    let b = kin.beep;
    let window = b..end.clamp(b, rec.len());
    let motion = window
        .clone()
        .map(|i| dist3(&kin.centre[i], &kin.centre[b]))
        .fold(0.0, f64::max);
    let force_change = window
        .flat_map(|i| {
            rec.handles
                .iter()
                .map(move |h| dist_h(&h.force[i], &h.force[b]))
        })
        .fold(0.0, f64::max);
    let t_end = rec
        .time
        .get(end)
        .copied()
        .unwrap_or(rec.time[rec.len() - 1]);
    Idle {
        duration: (t_end - rec.beep_time).max(0.0),
        motion,
        force_change,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::{Carry, Push};

    fn run(c: &Carry) -> IdleMeasures {
        let rec = c.recording();
        let d = Definitions::default();
        measure(&rec, &Kinematics::of(&rec, &d), &d)
    }

    /// A push toward the goal (straight ahead) building up before the walk.
    fn lead(from: f64) -> Vec<Push> {
        vec![Push {
            partner: 0,
            from,
            to: 9.0,
            force: [6.0, 0.0],
            ramp_s: 0.4,
        }]
    }

    #[test]
    fn a_held_tray_is_quiet_until_the_reaction() {
        // Held before the beep (1.5 s); partner 1 reacts at 1.75 s (truth);
        // the push comes with the walk at 2.2 s.
        let c = Carry {
            pushes: lead(2.2),
            ..Carry::default()
        };
        let rec = c.recording();
        let d = Definitions::default();
        let k = Kinematics::of(&rec, &d);
        let m = measure(&rec, &k, &d);
        let q = quiet(&rec, &k, rec.index_at(1.75));
        assert!((q.duration - 0.25).abs() < 0.006, "{q:?}");
        assert!(q.motion < 0.001 && q.force_change < 0.5, "{q:?}");
        // Algorithm 1's rising moment comes ~0.4 s into the minimum-jerk
        // walk, about a centimetre along.
        let span = m.span.unwrap();
        assert!(span.duration > 0.8 && span.duration < 1.5, "{m:?}");
        assert!(span.motion > 0.003 && span.motion < 0.03, "{m:?}");
        // The push crosses 2 N 0.16 s after it starts (raised cosine).
        let r = m.reaction.unwrap();
        assert!((r - 0.857).abs() < 0.03, "{m:?}");
        // From 1 cm up (0.211 of the minimum-jerk lift) to 90 % (0.755).
        assert!(
            (m.lift_duration.unwrap() - (0.755 - 0.211) * 0.8).abs() < 0.01,
            "{m:?}"
        );
        assert!(
            m.walk_onset.unwrap() > 0.7 && m.walk_duration.unwrap() > 3.0,
            "{m:?}"
        );
    }

    #[test]
    fn a_lift_after_the_beep_is_inside_the_idle_span() {
        // Today's protocol: the beep comes first, then the lift.
        let m = run(&Carry {
            beep: 0.2,
            lift_at: 0.5,
            walk_at: 2.5,
            intents: [vec![(0.45, 2)], vec![(0.5, 2)]],
            pushes: lead(2.5),
            ..Carry::default()
        });
        let span = m.span.unwrap();
        assert!(span.motion > 0.1, "the lift is inside the idle span: {m:?}");
        // The hands take the weight at the lift: the reaction is at 0.3 s.
        assert!((m.reaction.unwrap() - 0.3).abs() < 0.01, "{m:?}");
    }
}
