//! Rows that need the simulator's ground truth (`truth_intent*`,
//! `truth_phase*`): whether the physics agrees with what the partners are
//! said to intend.
//!
//! - An **intent change** is a sample where a partner's truth intent passes
//!   from one goal `a` to another goal `b`; a **concession** is an intent
//!   change of a hard or soft partner away from its own assigned goal. The
//!   **first concession** is the earliest of either partner.
//! - **Latency**: from an intent change until the partner's horizontal
//!   force favours the new goal, `F · u_b > F · u_a` with `u` the unit vector
//!   from its handle to the goal (recognizer's `goal_unit`), held for
//!   [`Definitions::favour_hold_s`]; looked for until the partner's next
//!   change or the end (never: infinite).
//! - **Dragged time**: after a concession (until the partner's next change),
//!   the time its power `P = F · v` (recognizer's `raw_power`, smoothed by a
//!   centred moving average of [`Definitions::power_smooth_s`]) is below
//!   `-drag_power_w`: the partner is being pulled along against its force.
//! - **Negotiation**: from the later of the beep and the first carried sample
//!   to the first concession. **Resolved in the first round**: a concession,
//!   and no 5 N stretch pulse starting more than `pulse_merge_s` after it
//!   except while both partners set the tray down at the goal (their
//!   release phase: the dyad has arrived, and a squeeze or stretch as the
//!   two stop is no second round).
//! - **Follower commitment**: from the beep to a follower's first goal intent,
//!   and how far the tray centre has moved horizontally by then.
//! - **Stand-still with a goal label**: the longest run of samples where the
//!   tray centre is still ([`Definitions::still_speed`], 3-D), some partner's
//!   intent is a goal and not both partners are in the release phase (a dyad
//!   that has arrived may stand; one partner releasing while the other still
//!   heads for a goal and nothing moves is a stall).
//! - **Reaction (truth)**: per partner, from the beep to the first sample
//!   whose intent or phase differs from the one just before the beep.

use recognizer::power::{goal_unit, proj, raw_power};
use recording::{GroundTruth, Importance, Phase, Recording, TrialMeta};

use crate::kinematics::Kinematics;
use crate::stretch::StretchMeasures;
use crate::Definitions;

/// Ground-truth measurements of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthMeasures {
    /// Time of the first concession, s.
    pub first_concession: Option<f64>,
    /// Negotiation duration (to the first concession), s.
    pub negotiation: Option<f64>,
    /// Pulses above the high threshold that start before the first
    /// concession.
    pub pulses_high_before: Option<usize>,
    /// Pulses above the low threshold that start before the first
    /// concession.
    pub pulses_low_before: Option<usize>,
    /// A concession happened and no low pulse starts more than
    /// `pulse_merge_s` after it, before both partners are setting the tray
    /// down at the goal (their release phase).
    pub first_round: bool,
    /// With a concession: no intent change of either partner starts more
    /// than `pulse_merge_s` after the first concession (the negotiation is
    /// decided once, whatever the stretch does afterwards).
    pub decided_once: Option<bool>,
    /// Latency of every intent change, s (infinite: never turned).
    pub latencies: Vec<f64>,
    /// The same on the partner's external force ([`external_force`]).
    pub latencies_external: Vec<f64>,
    /// Dragged time after every concession, s.
    pub dragged: Vec<f64>,
    /// Per follower: beep to its first goal intent, s (infinite: never).
    pub commit: Vec<f64>,
    /// Per committed follower: horizontal tray travel at commitment, m.
    pub commit_travel: Vec<f64>,
    /// Per committed follower whose tray moved: the time from the tray's
    /// first horizontal travel beyond `reaction_motion_m` since the beep to
    /// the commitment, s (negative: committed before the tray moved that
    /// far, on the felt force).
    pub commit_latency: Vec<f64>,
    /// Longest stand-still with a goal label, s.
    pub stand_still: f64,
    /// Per partner that reacts: beep to its first truth change, s.
    pub reactions: Vec<f64>,
    /// Sample of the earlier partner's first truth change after the beep.
    pub first_reaction: Option<usize>,
}

#[derive(Debug, Clone, Copy)]
struct Change {
    partner: usize,
    index: usize,
    from: usize,
    to: usize,
}

/// The truth measurements of a trial.
#[must_use]
pub fn measure(
    rec: &Recording,
    truth: &GroundTruth,
    meta: &TrialMeta,
    kin: &Kinematics,
    stretch: &StretchMeasures,
    defs: &Definitions,
) -> TruthMeasures {
    let n = rec.len();
    let dt = rec.dt();
    let ngoals = rec.goals.len();
    let mut changes: Vec<Change> = Vec::new();
    for k in 0..2 {
        let it = &truth.intent[k];
        for i in 1..n.min(it.len()) {
            if let (Some(a), Some(b)) = (it[i - 1].goal_index(), it[i].goal_index()) {
                if a != b && a <= ngoals && b <= ngoals {
                    changes.push(Change {
                        partner: k,
                        index: i,
                        from: a,
                        to: b,
                    });
                }
            }
        }
    }
    changes.sort_by_key(|c| c.index);
    let next_of = |c: &Change| {
        changes
            .iter()
            .find(|d| d.partner == c.partner && d.index > c.index)
            .map_or(n, |d| d.index)
    };
    let is_concession = |c: &Change| {
        let p = meta.partners[c.partner];
        matches!(p.importance, Importance::Hard | Importance::Soft) && p.goal == Some(c.from)
    };

    // Latency of every change, on the whole hand force and on its external
    // part (the internal stretch or squeeze removed).
    let hold = ((defs.favour_hold_s * rec.sample_rate_hz).ceil() as usize).max(1);
    let latency = |c: &Change, force: &dyn Fn(usize) -> [f64; 3]| {
        let h = &rec.handles[c.partner];
        let (ga, gb) = (rec.goals[c.from - 1].position, rec.goals[c.to - 1].position);
        let end = next_of(c);
        let mut run_start: Option<usize> = None;
        for i in c.index..end {
            let f = force(i);
            let p = &h.position[i];
            let favours = proj(&f, &goal_unit(p, &gb)) > proj(&f, &goal_unit(p, &ga));
            if favours {
                let s = *run_start.get_or_insert(i);
                if i + 1 - s >= hold || i + 1 == end {
                    return rec.time[s] - rec.time[c.index];
                }
            } else {
                run_start = None;
            }
        }
        f64::INFINITY
    };
    let latencies = changes
        .iter()
        .map(|c| latency(c, &|i| rec.handles[c.partner].force[i]))
        .collect();
    let latencies_external = changes
        .iter()
        .map(|c| latency(c, &|i| external_force(rec, c.partner, i)))
        .collect();

    // Dragged time after every concession.
    let half = (0.5 * defs.power_smooth_s * rec.sample_rate_hz).round() as usize;
    let dragged = changes
        .iter()
        .filter(|c| is_concession(c))
        .map(|c| {
            let h = &rec.handles[c.partner];
            let p: Vec<f64> = (0..n)
                .map(|i| raw_power(&h.force[i], &h.velocity[i]))
                .collect();
            let smooth = moving_average(&p, half);
            let end = next_of(c);
            (c.index..end)
                .filter(|&i| smooth[i] < -defs.drag_power_w)
                .count() as f64
                * dt
        })
        .collect();

    // Negotiation.
    let first_concession = changes
        .iter()
        .find(|c| is_concession(c))
        .map(|c| rec.time[c.index]);
    let start = kin.carried_start.map(|i| rec.time[i].max(rec.beep_time));
    let negotiation = match (first_concession, start) {
        (Some(fc), Some(s)) => Some((fc - s).max(0.0)),
        _ => None,
    };
    let before = |ps: &[crate::stretch::Pulse]| {
        first_concession.map(|fc| ps.iter().filter(|p| p.start < fc).count())
    };
    // A later round is a pulse before the dyad sets the tray down: a
    // stretch that starts while both partners are in their release phase at
    // the goal negotiates nothing.
    let setting_down = |t: f64| {
        let i = rec
            .time
            .partition_point(|&x| x < t)
            .min(n.saturating_sub(1));
        (0..2).all(|k| truth.phase[k].get(i) == Some(&Phase::Release))
    };
    let first_round = first_concession.is_some_and(|fc| {
        !stretch
            .low
            .iter()
            .any(|p| p.start > fc + defs.pulse_merge_s && !setting_down(p.start))
    });

    let decided_once = first_concession.map(|fc| {
        !changes
            .iter()
            .any(|c| rec.time[c.index] > fc + defs.pulse_merge_s)
    });

    // Followers.
    let b = kin.beep;
    let mut commit = Vec::new();
    let mut commit_travel = Vec::new();
    let mut commit_latency = Vec::new();
    let travel = |i: usize| {
        let (c, c0) = (kin.centre[i], kin.centre[b]);
        (c[0] - c0[0]).hypot(c[1] - c0[1])
    };
    // Only trials with a follower need the tray's first centimetre.
    let moved = meta
        .partners
        .iter()
        .any(|p| p.importance == Importance::Follower)
        .then(|| (b..n).find(|&i| travel(i) > defs.reaction_motion_m))
        .flatten();
    for k in 0..2 {
        if meta.partners[k].importance != Importance::Follower {
            continue;
        }
        match (b..n).find(|&i| !truth.intent[k][i].is_idle()) {
            Some(i) => {
                commit.push(rec.time[i] - rec.beep_time);
                commit_travel.push(travel(i));
                if let Some(m) = moved {
                    commit_latency.push(rec.time[i] - rec.time[m]);
                }
            }
            None => commit.push(f64::INFINITY),
        }
    }

    // Stand-still with a goal label.
    let labelled_still = (0..n).map(|i| {
        kin.speed_3d[i] < defs.still_speed
            && (0..2).any(|k| !truth.intent[k][i].is_idle())
            && (0..2).any(|k| truth.phase[k][i] != Phase::Release)
    });
    let stand_still =
        crate::stats::longest_run(labelled_still).map_or(0.0, |(_, len)| len as f64 * dt);

    // Reactions.
    let r = b.saturating_sub(1);
    let reacted: Vec<usize> = (0..2)
        .filter_map(|k| {
            (b..n).find(|&i| {
                truth.intent[k][i] != truth.intent[k][r] || truth.phase[k][i] != truth.phase[k][r]
            })
        })
        .collect();
    let reactions = reacted
        .iter()
        .map(|&i| rec.time[i] - rec.beep_time)
        .collect();

    TruthMeasures {
        first_concession,
        negotiation,
        pulses_high_before: before(&stretch.high),
        pulses_low_before: before(&stretch.low),
        first_round,
        decided_once,
        latencies,
        latencies_external,
        dragged,
        commit,
        commit_travel,
        commit_latency,
        stand_still,
        reactions,
        first_reaction: reacted.iter().copied().min(),
    }
}

/// Centred moving average over `2 half + 1` samples (shorter at the ends).
#[must_use]
pub fn moving_average(x: &[f64], half: usize) -> Vec<f64> {
    let n = x.len();
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    for v in x {
        prefix.push(prefix.last().copied().unwrap_or(0.0) + v);
    }
    (0..n)
        .map(|i| {
            let lo = i.saturating_sub(half);
            let hi = (i + half + 1).min(n);
            (prefix[hi] - prefix[lo]) / (hi - lo) as f64
        })
        .collect()
}

/// Partner `k`'s hand force at sample `i` without the internal force of the
/// grasp pair: the stretch or squeeze that the two hands exert against each
/// other along the line between the handles. Along that line the two hand
/// forces balance up to the tray's mass times its acceleration, so each
/// partner's axial force there is set by both partners (whatever the one
/// does, it feels the other's pull); what is left is what the partner does
/// to move the tray (the internal/external decomposition of a two-point
/// grasp, Yoshikawa & Nagai 1991). With `e_k` the unit vector from handle
/// `k` toward the other and `s = (F_k e_k + F_o e_o) / 2` the squeeze, the
/// external part is `F_k - s e_k` (horizontal; the vertical is kept).
#[must_use]
pub fn external_force(rec: &Recording, k: usize, i: usize) -> [f64; 3] {
    let o = 1 - k;
    let (fk, fo) = (rec.handles[k].force[i], rec.handles[o].force[i]);
    let (pk, po) = (rec.handles[k].position[i], rec.handles[o].position[i]);
    let (dx, dy) = (po[0] - pk[0], po[1] - pk[1]);
    let n = (dx * dx + dy * dy).sqrt();
    if n < 1e-9 {
        return fk;
    }
    let e = [dx / n, dy / n];
    // e_o = -e_k.
    let squeeze = 0.5 * ((fk[0] * e[0] + fk[1] * e[1]) - (fo[0] * e[0] + fo[1] * e[1]));
    [fk[0] - squeeze * e[0], fk[1] - squeeze * e[1], fk[2]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::{Carry, Push};
    use recording::GoalConfig;

    fn run(c: &Carry) -> TruthMeasures {
        let rec = c.recording();
        let d = Definitions::default();
        let k = Kinematics::of(&rec, &d);
        let s = crate::stretch::measure(&rec.time, &k, &d);
        measure(&rec, &c.truth(), &c.meta(true), &k, &s, &d)
    }

    /// Partner 1 (hard g3) against partner 2 (soft g1), who concedes at
    /// `concede` and turns its force toward g3 after `turn` more seconds;
    /// until then it pulls back against the walk toward g3 (a force that
    /// favours g1 over g3).
    fn conflict(concede: f64, turn: f64) -> Carry {
        let g3 = crate::synthetic::icmi_goals()[2].position;
        let n = g3[0].hypot(g3[1]);
        let u3 = [g3[0] / n, g3[1] / n];
        Carry {
            heading_deg: 40.0,
            partners: [
                GoalConfig {
                    importance: Importance::Hard,
                    goal: Some(3),
                },
                GoalConfig {
                    importance: Importance::Soft,
                    goal: Some(1),
                },
            ],
            intents: [vec![(1.75, 3)], vec![(1.8, 1), (concede, 3)]],
            pushes: vec![
                Push {
                    partner: 0,
                    from: 1.9,
                    to: 9.0,
                    force: [4.0 * u3[0], 4.0 * u3[1]],
                    ramp_s: 0.2,
                },
                Push {
                    partner: 1,
                    from: 1.9,
                    to: concede + turn,
                    force: [-4.0 * u3[0], -4.0 * u3[1]],
                    ramp_s: 0.05,
                },
                Push {
                    partner: 1,
                    from: concede + turn,
                    to: 9.0,
                    force: [4.0 * u3[0], 4.0 * u3[1]],
                    ramp_s: 0.05,
                },
            ],
            ..Carry::default()
        }
    }

    #[test]
    fn the_external_force_drops_the_stretch_and_keeps_what_moves_the_tray() {
        let mut rec = conflict(2.6, 0.3).recording();
        let i = rec.len() / 2;
        rec.handles[0].position[i] = [1.0, -0.33, 0.9];
        rec.handles[1].position[i] = [1.0, 0.33, 0.9];
        // Both pull outward along the handle line with 6 N (a stretch) and
        // push forward with 2 and 1 N: only the forward pushes are left.
        rec.handles[0].force[i] = [2.0, -6.0, 10.0];
        rec.handles[1].force[i] = [1.0, 6.0, 10.0];
        assert_eq!(external_force(&rec, 0, i), [2.0, 0.0, 10.0]);
        assert_eq!(external_force(&rec, 1, i), [1.0, 0.0, 10.0]);
        // Both push toward +y with 3 N on top of a 2 N squeeze: the squeeze
        // goes, the common push that moves the tray stays with each.
        rec.handles[0].force[i] = [0.0, 5.0, 10.0];
        rec.handles[1].force[i] = [0.0, 1.0, 10.0];
        assert_eq!(external_force(&rec, 0, i), [0.0, 3.0, 10.0]);
        assert_eq!(external_force(&rec, 1, i), [0.0, 3.0, 10.0]);
    }

    #[test]
    fn a_second_change_after_the_first_concession_is_a_second_decision() {
        // One concession: decided once.
        assert_eq!(run(&conflict(2.6, 0.3)).decided_once, Some(true));
        // The conceder changes its mind 1 s later (back to g1): two decisions.
        let mut c = conflict(2.6, 0.3);
        c.intents[1].push((3.6, 1));
        assert_eq!(run(&c).decided_once, Some(false));
        // A change within the merge time of the concession is part of it.
        let mut c = conflict(2.6, 0.3);
        c.intents[1].push((2.7, 2));
        assert_eq!(run(&c).decided_once, Some(true));
    }

    #[test]
    fn a_stretch_while_both_set_the_tray_down_is_no_later_round() {
        // After the concession at 2.6 s the two pull apart with 10 N in all
        // from 6 to 6.6 s: a later round.
        let mut c = conflict(2.6, 0.3);
        for (partner, sign) in [(0, -1.0), (1, 1.0)] {
            c.pushes.push(Push {
                partner,
                from: 6.0,
                to: 6.6,
                force: [0.0, sign * 5.0],
                ramp_s: 0.15,
            });
        }
        let rec = c.recording();
        let d = Definitions::default();
        let k = Kinematics::of(&rec, &d);
        let s = crate::stretch::measure(&rec.time, &k, &d);
        assert!(s.low.iter().any(|p| p.start > 5.9), "{:?}", s.low);
        let mut truth = c.truth();
        let first_round =
            |truth: &GroundTruth| measure(&rec, truth, &c.meta(true), &k, &s, &d).first_round;
        assert!(!first_round(&truth));
        // Only one of them setting the tray down: still a round.
        let window = rec.index_at(5.5)..rec.len();
        for i in window.clone() {
            truth.phase[1][i] = Phase::Release;
        }
        assert!(!first_round(&truth));
        // Both at the goal setting it down: nothing left to negotiate.
        for i in window {
            truth.phase[0][i] = Phase::Release;
        }
        assert!(first_round(&truth));
        // Without the late stretch the conflict was resolved in one round.
        assert!(run(&conflict(2.6, 0.3)).first_round);
    }

    #[test]
    fn latency_measures_when_the_force_turns() {
        let m = run(&conflict(2.6, 0.3));
        assert_eq!(m.latencies.len(), 1, "{m:?}");
        assert!((m.latencies[0] - 0.3).abs() < 0.04, "{m:?}");
        assert!((m.first_concession.unwrap() - 2.6).abs() < 0.006, "{m:?}");
        // Negotiation from the beep (the tray is up before it) to 2.6 s.
        assert!((m.negotiation.unwrap() - 1.1).abs() < 0.011, "{m:?}");
        let m = run(&conflict(2.6, 10.0));
        assert_eq!(m.latencies, vec![f64::INFINITY]);
    }

    #[test]
    fn a_partner_pushing_its_old_goal_while_walking_is_dragged() {
        // Conceded at 2.6 s but keeps resisting until 5 s, while the tray
        // walks toward g3 (the heading): negative power.
        let m = run(&conflict(2.6, 2.4));
        assert_eq!(m.dragged.len(), 1);
        assert!(m.dragged[0] > 1.5, "{m:?}");
        let m = run(&conflict(2.6, 0.1));
        assert!(m.dragged[0] < 0.3, "{m:?}");
    }

    #[test]
    fn a_still_tray_with_goal_labels_is_counted() {
        // Walk starts 3.05 s after the first intent (1.75 s); the tray
        // passes 2 cm/s 0.11 s into the walk: 3.16 s of stand-still.
        let c = Carry {
            walk_at: 4.8,
            walk_s: 3.5,
            ..Carry::default()
        };
        let m = run(&c);
        assert!((m.stand_still - 3.16).abs() < 0.05, "{m:?}");
        // One partner already releasing while the other heads for its goal
        // and nothing moves: still a stall. Both releasing: arrived.
        let rec = c.recording();
        let d = Definitions::default();
        let k = Kinematics::of(&rec, &d);
        let s = crate::stretch::measure(&rec.time, &k, &d);
        let still = rec.index_at(2.0)..rec.index_at(4.5);
        let mut truth = c.truth();
        for i in still.clone() {
            truth.phase[1][i] = Phase::Release;
        }
        let m = measure(&rec, &truth, &c.meta(true), &k, &s, &d);
        assert!((m.stand_still - 3.16).abs() < 0.05, "{m:?}");
        for i in still {
            truth.phase[0][i] = Phase::Release;
        }
        let m = measure(&rec, &truth, &c.meta(true), &k, &s, &d);
        assert!(m.stand_still < 0.5, "{m:?}");
        // Default: intents at 1.75 s, walk from 2.2 s: 0.63 s.
        let m = run(&Carry::default());
        assert!((m.stand_still - 0.63).abs() < 0.05, "{m:?}");
        assert_eq!(m.reactions.len(), 2);
        assert!((m.reactions[0] - 0.25).abs() < 0.01, "{m:?}");
    }

    #[test]
    fn follower_commitment_and_travel() {
        let c = Carry {
            partners: [
                GoalConfig {
                    importance: Importance::Hard,
                    goal: Some(2),
                },
                GoalConfig {
                    importance: Importance::Follower,
                    goal: None,
                },
            ],
            intents: [vec![(1.75, 2)], vec![(3.2, 2)]],
            ..Carry::default()
        };
        let m = run(&c);
        assert_eq!(m.commit.len(), 1);
        assert!((m.commit[0] - 1.7).abs() < 0.01, "{m:?}");
        // One second into a 4.8 s minimum-jerk walk of 2.4 m.
        let s: f64 = 1.0 / 4.8;
        let expect = 2.4 * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5));
        assert!((m.commit_travel[0] - expect).abs() < 0.01, "{m:?}");
        // The tray passes 1 cm of travel at the root of 2.4 minjerk(s) =
        // 0.01 (bisection); the follower commits 1 s into the walk.
        let minjerk = |s: f64| 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if 2.4 * minjerk(mid) > 0.01 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let expect = 1.0 - 4.8 * hi;
        assert_eq!(m.commit_latency.len(), 1);
        assert!(
            (m.commit_latency[0] - expect).abs() < 0.01,
            "{m:?} vs {expect}"
        );
    }

    #[test]
    fn moving_average_is_centred() {
        let x = [0.0, 0.0, 3.0, 0.0, 0.0];
        assert_eq!(moving_average(&x, 1), vec![0.0, 1.0, 1.0, 1.0, 0.0]);
    }
}
