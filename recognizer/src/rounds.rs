//! Every round of force exchange of a trial, not only the first (issue 12;
//! the paper's section 5: "the current training set was based on only the
//! first round of force exchanges").
//!
//! Algorithm 1 ([`crate::action_phase`]) finds the first push-pull exchange
//! after the beep. When that exchange *stalls* — the partners push against
//! each other, the tray hardly moves, one of them concedes or pushes again
//! — the dyad negotiates a second time, and so on. A later round is found
//! the way the first one is, from where the previous one stopped:
//!
//! 1. after the previous round's end, find the next **stall** or the next
//!    **stretch pulse**, whichever comes first, away from every goal (the
//!    midpoint of the handles farther than [`RoundParams::arrival_m`] from
//!    each: stopping at a goal is an arrival, not a stall):
//!    - a stall is a run of at least [`RoundParams::stall_min_s`] during
//!      which the dyad's speed (the norm of the mean horizontal handle
//!      velocity, i.e. the tray centre's) stays below
//!      [`RoundParams::stall_speed`];
//!    - a stretch pulse is a run of samples whose stretch `s = (F2 - F1) ·
//!      a` (`a` the horizontal unit vector from handle 1 to handle 2: the
//!      internal force along the tray) departs from its median since the
//!      first round's start by more than [`RoundParams::pulse_n`] (the
//!      paper's perceivable conflict, 5 N), starting at least δT after the
//!      previous round (closer, it is the same exchange). People renegotiate
//!      while walking too: in the default study 10 of 619 trials stall for
//!      0.25 s after they start moving, while about half the conflicts have
//!      a 5 N pulse after the first concession (`comanip stats`);
//! 2. run Algorithm 1 (same signals, same parameters) on the frame that
//!    starts at the stall and lasts [`crate::action_phase::ActionPhaseParams::frame_s`]
//!    (for a pulse: the pulse's span widened by δT on each side): its first
//!    island is the next round; a pulse in which Algorithm 1 finds no
//!    dominant power peak is a round of its own span (the exchange is in
//!    the force; the power may stay flat while the tray keeps its speed);
//! 3. repeat from that round's end, at most [`RoundParams::max_rounds`] rounds.
//!
//! Each round is annotated with its dominant projected goal (the
//! re-annotation cue of [`crate::annotate`]) and, where the recording has
//! ground truth, with the partner's majority true intent over the round.
//! [`evaluate_rounds`] scores a trained recognizer per round (first against
//! later) on the voted per-sample stream against the true intent. The
//! thresholds are ours (the paper describes no later rounds); they are
//! chosen from the walking speeds of the partner model (0.6-1.0 m/s peak,
//! a stalled tray below 0.08 m/s) and not tuned on the scores.
//!
//! Written by hand: the rule set is this project's, on top of Algorithm 1.

use classifiers::Classifier;
use recording::{Label, Recording};
use serde::{Deserialize, Serialize};

use crate::action_phase::{detect, detect_indices, ActionPhase, ActionPhaseParams};
use crate::eval::{Confusion, Rate};
use crate::pipeline::Pipeline;
use crate::power::PowerSignals;
use crate::vote::vote_sequence;
use crate::{Error, Result, Trial};

/// Parameters of the later-round detection (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoundParams {
    /// Below this dyad speed the tray is stalled, m/s.
    pub stall_speed: f64,
    /// A stall lasts at least this long, s.
    pub stall_min_s: f64,
    /// A stop this close to a goal (handle midpoint) is an arrival, m.
    pub arrival_m: f64,
    /// At most this many rounds per partner (the first included).
    pub max_rounds: usize,
    /// A stretch excursion above this starts a round, N (the paper's
    /// perceivable conflict).
    pub pulse_n: f64,
}

impl Default for RoundParams {
    fn default() -> Self {
        RoundParams {
            stall_speed: 0.08,
            stall_min_s: 0.25,
            arrival_m: 0.3,
            max_rounds: 6,
            pulse_n: 5.0,
        }
    }
}

impl RoundParams {
    /// Validates the parameters.
    pub fn check(&self) -> Result<()> {
        for (name, v) in [
            ("stall_speed", self.stall_speed),
            ("stall_min_s", self.stall_min_s),
            ("arrival_m", self.arrival_m),
            ("pulse_n", self.pulse_n),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::param(name, format!("must be > 0, found {v}")));
            }
        }
        if self.max_rounds == 0 {
            return Err(Error::param("max_rounds", "must be at least 1"));
        }
        Ok(())
    }
}

/// One round of force exchange of one partner.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Round {
    /// 0 for the first round (Algorithm 1's action phase), then 1, 2, ...
    pub index: usize,
    /// The round's samples.
    pub phase: ActionPhase,
    /// Goal (1-based) of the largest positive projected power over the round.
    pub dominant_goal: Option<usize>,
    /// The partner's most frequent true intent over the round (a goal), when
    /// the recording has ground truth and the partner intends a goal.
    pub true_goal: Option<Label>,
}

/// The dyad's horizontal speed at every sample (norm of the mean of the two
/// handle velocities), m/s.
#[must_use]
pub fn dyad_speed(rec: &Recording) -> Vec<f64> {
    let (a, b) = (&rec.handles[0].velocity, &rec.handles[1].velocity);
    a.iter()
        .zip(b)
        .map(|(u, v)| (0.5 * (u[0] + v[0])).hypot(0.5 * (u[1] + v[1])))
        .collect()
}

/// Every round of partner `k` (see the [module docs](self)); empty when
/// Algorithm 1 finds no first round.
#[must_use]
pub fn detect_rounds(
    rec: &Recording,
    power: &PowerSignals,
    k: usize,
    ap: &ActionPhaseParams,
    rp: &RoundParams,
) -> Vec<ActionPhase> {
    let Some(first) = detect(rec, power, k, ap) else {
        return Vec::new();
    };
    let n = rec.len();
    let rate = rec.sample_rate_hz;
    let speed = dyad_speed(rec);
    let abs: Vec<f64> = power.raw[k].iter().map(|p| p.abs()).collect();
    let mut sigs: Vec<&[f64]> = vec![&abs];
    sigs.extend(power.projected[k].iter().map(|v| v.as_slice()));
    let need = ((rp.stall_min_s * rate).round() as usize).max(1);
    let frame = ((ap.frame_s * rate).round() as usize).max(1);
    let near_goal = |t: usize| {
        let (p, q) = (rec.handles[0].position[t], rec.handles[1].position[t]);
        let m = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
        rec.goals
            .iter()
            .any(|g| (g.position[0] - m[0]).hypot(g.position[1] - m[1]) < rp.arrival_m)
    };
    let stalled = |t: usize| speed[t] < rp.stall_speed && !near_goal(t);
    let slack = (ap.delta_t * rate).round() as usize;
    // Stretch excursion from the median since the first round's start.
    let stretch = stretch(rec);
    let excursion: Vec<f64> = {
        let mut tail: Vec<f64> = stretch[first.start.min(n)..].to_vec();
        tail.sort_by(f64::total_cmp);
        let median = tail.get(tail.len() / 2).copied().unwrap_or(0.0);
        stretch.iter().map(|s| (s - median).abs()).collect()
    };
    let pulsing = |t: usize| excursion[t] > rp.pulse_n && !near_goal(t);
    let mut out = vec![first];
    let mut from = first.end + 1;
    while out.len() < rp.max_rounds && from < n {
        // The next stall at or after `from`: its start `lo` and its end `se`
        // (the first sample that moves again, or the recording's end).
        let mut run = 0usize;
        let mut stall = None;
        for t in from..n {
            if stalled(t) {
                run += 1;
                if run >= need {
                    stall = Some(t + 1 - need);
                    break;
                }
            } else {
                run = 0;
            }
        }
        // The next pulse starting at least δT after the previous round.
        let earliest = (from + slack).min(n);
        let pulse = (earliest..n).find(|&t| pulsing(t) && (t == 0 || !pulsing(t - 1)));
        match (stall, pulse) {
            (Some(lo), p) if p.is_none_or(|p| lo <= p) => {
                let se = (lo..n).find(|&t| !stalled(t)).unwrap_or(n);
                let hi = (se + frame).min(n);
                // The round is the push that ends the stall: it must rise
                // before the dyad moves again (plus one reaction time).
                match detect_indices(&sigs, lo, hi, rate, ap) {
                    Some((s, e)) if s <= se + slack => {
                        out.push(phase(rec, s, e));
                        from = e + 1;
                    }
                    _ => from = se.max(lo + need),
                }
            }
            (_, Some(ps)) => {
                let pe = (ps..n).find(|&t| !pulsing(t)).unwrap_or(n) - 1;
                let lo = ps.saturating_sub(slack);
                let hi = (pe + slack + 1).min(n);
                let (s, e) = detect_indices(&sigs, lo, hi, rate, ap).unwrap_or((ps, pe));
                out.push(phase(rec, s, e));
                from = e.max(pe) + 1;
            }
            _ => break,
        }
    }
    out
}

fn phase(rec: &Recording, s: usize, e: usize) -> ActionPhase {
    ActionPhase {
        start: s,
        end: e,
        t0: rec.time[s],
        tf: rec.time[e],
    }
}

/// The stretch `(F2 - F1) · a` at every sample, `a` the horizontal unit
/// vector from handle 1 to handle 2 (0 where the handles coincide), N.
#[must_use]
pub fn stretch(rec: &Recording) -> Vec<f64> {
    let h = &rec.handles;
    (0..rec.len())
        .map(|t| {
            let (p, q) = (h[0].position[t], h[1].position[t]);
            let (ax, ay) = (q[0] - p[0], q[1] - p[1]);
            let d = ax.hypot(ay);
            if d < 1e-9 {
                return 0.0;
            }
            let (f1, f2) = (h[0].force[t], h[1].force[t]);
            ((f2[0] - f1[0]) * ax + (f2[1] - f1[1]) * ay) / d
        })
        .collect()
}

/// Both partners' rounds of a trial, annotated.
pub fn annotate_rounds(
    trial: &Trial,
    ap: &ActionPhaseParams,
    rp: &RoundParams,
) -> Result<[Vec<Round>; 2]> {
    ap.check()?;
    rp.check()?;
    let rec = &trial.recording;
    crate::power::validate_recording(rec)?;
    let power = PowerSignals::compute(rec);
    let mk = |k: usize| -> Vec<Round> {
        detect_rounds(rec, &power, k, ap, rp)
            .into_iter()
            .enumerate()
            .map(|(index, phase)| {
                let span = phase.start..=phase.end;
                let sums: Vec<f64> = power.projected[k]
                    .iter()
                    .map(|p| p[span.clone()].iter().map(|v| v.max(0.0)).sum())
                    .collect();
                let dominant_goal = sums
                    .iter()
                    .enumerate()
                    .filter(|(_, &v)| v > 0.0)
                    .max_by(|a, b| a.1.total_cmp(b.1))
                    .map(|(i, _)| i + 1);
                let true_goal = trial
                    .truth
                    .as_ref()
                    .and_then(|t| t.intent[k].get(span.clone()))
                    .and_then(majority_goal);
                Round {
                    index,
                    phase,
                    dominant_goal,
                    true_goal,
                }
            })
            .collect()
    };
    Ok([mk(0), mk(1)])
}

/// The most frequent goal label of a slice (idle ignored; ties to the lower
/// goal).
fn majority_goal(labels: &[Label]) -> Option<Label> {
    let mut counts = [0u32; 256];
    for l in labels.iter().filter(|l| !l.is_idle()) {
        counts[l.class()] += 1;
    }
    let (best, &n) = counts
        .iter()
        .enumerate()
        .max_by_key(|&(i, &c)| (c, std::cmp::Reverse(i)))?;
    (n > 0).then_some(Label(best as u8))
}

/// Scores of the recognizer on one kind of round (first or later).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoundScores {
    /// Rounds scored (with a true goal).
    pub n_rounds: u64,
    /// Rounds where the voted prediction equals the round's true goal at
    /// some sample of the round or within the transition slack after it.
    pub recognized: Rate,
    /// Mean delay from the round's start to the first correct sample, s.
    pub mean_delay_s: Option<f64>,
    /// Per-sample confusion over the rounds' samples: true intent at the
    /// sample against the voted prediction.
    pub confusion: Confusion,
    /// Macro-F1 of the goal classes of that confusion.
    pub macro_f1_goals: f64,
    /// Share of the rounds' samples predicted as their true intent.
    pub accuracy: f64,
}

/// The recognizer per round, first against later (see [`RoundScores`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoundMetrics {
    /// First rounds (Algorithm 1's action phase).
    pub first: RoundScores,
    /// Second and later rounds.
    pub later: RoundScores,
    /// Partners (test instances) with at least one later round.
    pub instances_with_later_rounds: u64,
    /// Test instances (2 per test trial).
    pub instances: u64,
}

/// Scores `pipe` per round on the trials at positions `which` (they need
/// ground truth) against the true intent: the voted per-sample prediction
/// (the pipeline's vote buffer) over every detected round.
pub fn evaluate_rounds<M: Classifier>(
    pipe: &Pipeline<M>,
    trials: &[Trial],
    which: &[usize],
    ap: &ActionPhaseParams,
    rp: &RoundParams,
) -> Result<RoundMetrics> {
    let n_goals = which
        .first()
        .map(|&i| trials[i].recording.n_goals())
        .ok_or_else(|| Error::NotEnoughData("no trials to score rounds on".into()))?;
    let nc = pipe.n_outputs(n_goals);
    let slack = pipe.params.evaluation.transition_slack_s;
    #[derive(Default)]
    struct Acc {
        truth: Vec<Label>,
        pred: Vec<Label>,
        hits: u64,
        total: u64,
        delays: Vec<f64>,
    }
    let mut acc = [Acc::default(), Acc::default()];
    let (mut with_later, mut instances) = (0u64, 0u64);
    for &ti in which {
        let trial = &trials[ti];
        let truth = trial
            .truth
            .as_ref()
            .ok_or_else(|| Error::recording(&trial.meta.id, "scoring rounds needs ground truth"))?;
        if trial.recording.n_goals() != n_goals {
            return Err(Error::recording(
                &trial.meta.id,
                format!(
                    "has {} goals, the first trial has {n_goals}",
                    trial.recording.n_goals()
                ),
            ));
        }
        let rec = &trial.recording;
        let raw = pipe.predict_stream(rec)?;
        let rounds = annotate_rounds(trial, ap, rp)?;
        for k in 0..2 {
            instances += 1;
            with_later += u64::from(rounds[k].len() > 1);
            let voted = vote_sequence(&raw[k], pipe.params.evaluation.vote_buffer, nc);
            for r in &rounds[k] {
                let Some(goal) = r.true_goal else { continue };
                let a = &mut acc[usize::from(r.index > 0)];
                a.total += 1;
                let span = r.phase.start..=r.phase.end;
                a.truth.extend_from_slice(&truth.intent[k][span.clone()]);
                a.pred.extend_from_slice(&voted[span]);
                let hi = rec.index_at(r.phase.tf + slack).min(rec.len() - 1);
                if let Some(t) = (r.phase.start..=hi).find(|&t| voted[t] == goal) {
                    a.hits += 1;
                    a.delays.push(rec.time[t] - r.phase.t0);
                }
            }
        }
    }
    let score = |a: &Acc| {
        let confusion = Confusion::from_pairs(&a.truth, &a.pred, nc);
        RoundScores {
            n_rounds: a.total,
            recognized: Rate::new(a.hits, a.total),
            mean_delay_s: (!a.delays.is_empty())
                .then(|| a.delays.iter().sum::<f64>() / a.delays.len() as f64),
            macro_f1_goals: confusion.macro_f1_goals(),
            accuracy: confusion.accuracy(),
            confusion,
        }
    };
    Ok(RoundMetrics {
        first: score(&acc[0]),
        later: score(&acc[1]),
        instances_with_later_rounds: with_later,
        instances,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use recording::{Goal, HandleSignals};

    /// A recording where both partners push toward +x twice: a hump at
    /// 1.5 s that stalls (the tray barely moves), then, after the first
    /// negotiation frame, a second hump at 7 s that carries the tray off.
    fn two_rounds() -> Recording {
        let rate = 200.0;
        let n = 2000;
        let time: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
        let hump = |t: f64, c: f64| (-((t - c) / 0.15).powi(2) / 2.0).exp();
        let mut h = [HandleSignals::default(), HandleSignals::default()];
        for (k, hk) in h.iter_mut().enumerate() {
            let mut x = 0.0;
            for &t in &time {
                // Pushes: force along +x; the first stalls (the partner
                // barely moves: 0.05 m/s), the second carries (0.5 m/s).
                let f = 10.0 * (hump(t, 1.5) + hump(t, 7.0));
                let v = 0.05 * hump(t, 1.5) + if t < 7.0 { 0.5 * hump(t, 7.0) } else { 0.5 };
                x += v / rate;
                hk.force.push([f, 0.0, 10.0]);
                hk.velocity.push([v, 0.0, 0.0]);
                hk.position.push([x, if k == 0 { -0.3 } else { 0.3 }, 0.8]);
            }
        }
        Recording {
            trial_id: "t".into(),
            sample_rate_hz: rate,
            time,
            beep_time: 1.0,
            goals: vec![Goal {
                name: "g1".into(),
                position: [10.0, 0.0],
            }],
            handles: h,
            tray: None,
        }
    }

    #[test]
    fn a_stalled_first_round_is_followed_by_a_second() {
        let rec = two_rounds();
        let power = PowerSignals::compute(&rec);
        let ap = ActionPhaseParams::default();
        let r = detect_rounds(&rec, &power, 0, &ap, &RoundParams::default());
        assert_eq!(r.len(), 2, "{r:?}");
        assert!(
            r[0].t0 > 1.0 && r[0].t0 < 1.5 && r[0].tf <= 1.6,
            "{:?}",
            r[0]
        );
        assert!(
            r[1].t0 > 6.5 && r[1].t0 < 7.0 && r[1].tf <= 7.3,
            "{:?}",
            r[1]
        );
        // With a single round allowed only the first is returned.
        let one = RoundParams {
            max_rounds: 1,
            ..RoundParams::default()
        };
        assert_eq!(detect_rounds(&rec, &power, 0, &ap, &one).len(), 1);
        // A stall must last: with 6 s required there is none.
        let long = RoundParams {
            stall_min_s: 6.0,
            ..RoundParams::default()
        };
        assert_eq!(detect_rounds(&rec, &power, 0, &ap, &long).len(), 1);
    }

    /// The dyad starts with a push at 1.5 s and walks on at 0.5 m/s; at
    /// 5 s the partners pull the handles apart by 8 N (a stretch pulse)
    /// without the tray slowing down.
    fn walking_with_a_pulse(pulse: f64) -> Recording {
        let mut rec = two_rounds();
        let rate = rec.sample_rate_hz;
        let hump = |t: f64, c: f64| (-((t - c) / 0.15).powi(2) / 2.0).exp();
        for (k, hk) in rec.handles.iter_mut().enumerate() {
            let mut x = 0.0;
            let sign = if k == 0 { -1.0 } else { 1.0 };
            for (i, &t) in rec.time.iter().enumerate() {
                let v = if t < 1.5 { 0.5 * hump(t, 1.5) } else { 0.5 };
                x += v / rate;
                let f = 10.0 * hump(t, 1.5) + if t > 1.5 { 2.0 } else { 0.0 };
                hk.force[i] = [f, sign * 0.5 * pulse * hump(t, 5.0), 10.0];
                hk.velocity[i] = [v, 0.0, 0.0];
                hk.position[i][0] = x;
            }
        }
        rec
    }

    #[test]
    fn a_stretch_pulse_while_walking_is_a_round() {
        let ap = ActionPhaseParams::default();
        let rp = RoundParams::default();
        let rec = walking_with_a_pulse(8.0);
        let s = stretch(&rec);
        let peak = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!(
            (peak - 8.0).abs() < 0.01,
            "pulling apart is positive: {peak}"
        );
        let power = PowerSignals::compute(&rec);
        let r = detect_rounds(&rec, &power, 0, &ap, &rp);
        assert_eq!(r.len(), 2, "{r:?}");
        assert!(r[0].tf < 2.0, "{:?}", r[0]);
        assert!(
            r[1].t0 > 4.5 && r[1].t0 < 5.0 && r[1].tf > 5.0,
            "{:?}",
            r[1]
        );
        // Below the perceivable 5 N it is no round; nor is the same pulse
        // with a higher threshold.
        let weak = walking_with_a_pulse(4.0);
        let power = PowerSignals::compute(&weak);
        assert_eq!(detect_rounds(&weak, &power, 0, &ap, &rp).len(), 1);
        let strict = RoundParams { pulse_n: 9.0, ..rp };
        let power = PowerSignals::compute(&rec);
        assert_eq!(detect_rounds(&rec, &power, 0, &ap, &strict).len(), 1);
    }

    #[test]
    fn bad_round_params_are_refused() {
        let p = RoundParams {
            stall_min_s: 0.0,
            ..RoundParams::default()
        };
        assert!(p.check().is_err());
        let p = RoundParams {
            max_rounds: 0,
            ..RoundParams::default()
        };
        assert!(p.check().is_err());
        let p = RoundParams {
            pulse_n: f64::NAN,
            ..RoundParams::default()
        };
        assert!(p.check().is_err());
    }

    #[test]
    fn majority_goal_ignores_idle_and_breaks_ties_low() {
        assert_eq!(
            majority_goal(&[Label(0), Label(2), Label(2), Label(1)]),
            Some(Label(2))
        );
        assert_eq!(majority_goal(&[Label(3), Label(1)]), Some(Label(1)));
        assert_eq!(majority_goal(&[Label(0)]), None);
    }
}
