//! Stretch rows: the internal force along the handle line, and the push-pull
//! exchanges it shows.
//!
//! The stretch is `s = (F2 - F1) · a`, with `a` the horizontal unit vector
//! from handle 1 to handle 2: positive when the partners pull the handles
//! apart, negative when they push them together (the paper's `F_1 - F_2`,
//! signed along the tray). While carried, its median is the trial's steady
//! grasp (squeeze) baseline, which people hold without meaning a conflict;
//! the *excursion* `|s - median|` is what a conflict adds. A **pulse** is a
//! maximal run of carried samples after the beep with an excursion above a
//! threshold (the paper's perceivable-conflict 5 N, or 10 N), runs closer
//! than [`Definitions::pulse_merge_s`] (the paper's δT = 0.25 s) being one
//! pulse; a run that begins before a reaction to the beep is possible (the
//! hold's squeeze) is none ([`pulses`]).

use serde::{Deserialize, Serialize};

use crate::kinematics::Kinematics;
use crate::Definitions;

/// One stretch pulse.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pulse {
    /// First sample time above the threshold, s.
    pub start: f64,
    /// Last sample time above the threshold, s.
    pub end: f64,
    /// Largest excursion in the pulse, N.
    pub peak: f64,
}

impl Pulse {
    /// Duration, s (one sample period at least).
    #[must_use]
    pub fn duration(&self, dt: f64) -> f64 {
        self.end - self.start + dt
    }
}

/// Stretch measurements of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct StretchMeasures {
    /// Median stretch while carried (the grasp baseline), N.
    pub median: Option<f64>,
    /// Largest excursion from the median while carried, N.
    pub peak: Option<f64>,
    /// Pulses above [`Definitions::pulse_low_n`].
    pub low: Vec<Pulse>,
    /// Pulses above [`Definitions::pulse_high_n`].
    pub high: Vec<Pulse>,
}

/// The stretch measurements of a trial.
#[must_use]
pub fn measure(time: &[f64], kin: &Kinematics, defs: &Definitions) -> StretchMeasures {
    let carried: Vec<f64> = kin
        .stretch
        .iter()
        .zip(&kin.carried)
        .filter(|(_, &c)| c)
        .map(|(s, _)| *s)
        .collect();
    let Some(base) = crate::stats::median(&carried) else {
        return StretchMeasures {
            median: None,
            peak: None,
            low: Vec::new(),
            high: Vec::new(),
        };
    };
    let peak = carried.iter().map(|s| (s - base).abs()).fold(0.0, f64::max);
    StretchMeasures {
        median: Some(base),
        peak: Some(peak),
        low: pulses(time, kin, base, defs.pulse_low_n, defs.pulse_merge_s),
        high: pulses(time, kin, base, defs.pulse_high_n, defs.pulse_merge_s),
    }
}

/// Pulses of excursion above `thr` after the beep while carried.
///
/// A run that begins before a reaction to the beep is possible (within
/// `merge_s` of it, the paper's δT, "the fastest observed human reaction")
/// is the hold: the grip squeeze of the tray held still for the beep
/// departing from the carry's baseline (by 5.0-7.3 N in 22 of the 287
/// conflicts of the default study in session 22, t0029), not an exchange
/// of actions. It is passed over until the excursion has stayed below
/// `thr` for `merge_s` (so a squeeze that wavers about the threshold is
/// still the hold), or until it grows by `thr` beyond its level at the
/// start of the run: an exchange that builds on the squeeze (a compressive
/// conflict from a squeezed hold) starts a pulse there.
fn pulses(time: &[f64], kin: &Kinematics, base: f64, thr: f64, merge_s: f64) -> Vec<Pulse> {
    /// The hold's run: its excursion when it began, and the last sample
    /// time it was above the threshold.
    struct Hold {
        level: f64,
        last: f64,
    }
    let mut out: Vec<Pulse> = Vec::new();
    let mut cur: Option<Pulse> = None;
    let t_beep = time.get(kin.beep).copied().unwrap_or(f64::INFINITY);
    let mut hold: Option<Hold> = None;
    let mut may_hold = true;
    let samples = time
        .iter()
        .zip(kin.stretch.iter().zip(&kin.carried))
        .skip(kin.beep);
    for (&t, (&s, &carried)) in samples {
        let e = (s - base).abs();
        let above = carried && e > thr;
        if may_hold && (above || t >= t_beep + merge_s) {
            may_hold = false;
            if above && t < t_beep + merge_s {
                hold = Some(Hold { level: e, last: t });
            }
        }
        if let Some(h) = &mut hold {
            if above && e <= h.level + thr {
                h.last = t;
                continue;
            }
            if !above && t - h.last < merge_s {
                continue;
            }
            // The hold is over, or an exchange grows on it.
            hold = None;
        }
        if above {
            match &mut cur {
                Some(p) => {
                    p.end = t;
                    p.peak = p.peak.max(e);
                }
                None => {
                    cur = Some(Pulse {
                        start: t,
                        end: t,
                        peak: e,
                    });
                }
            }
        } else if let Some(p) = cur.take() {
            push_merged(&mut out, p, merge_s);
        }
    }
    if let Some(p) = cur {
        push_merged(&mut out, p, merge_s);
    }
    out
}

fn push_merged(out: &mut Vec<Pulse>, p: Pulse, merge_s: f64) {
    match out.last_mut() {
        Some(last) if p.start - last.end < merge_s => {
            last.end = p.end;
            last.peak = last.peak.max(p.peak);
        }
        _ => out.push(p),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::{Carry, Push};

    /// Both partners pull apart with `n` newtons in total over [from, to).
    fn pull(from: f64, to: f64, n: f64) -> [Push; 2] {
        let half = |partner: usize, s: f64| Push {
            partner,
            from,
            to,
            force: [0.0, s * 0.5 * n],
            ramp_s: 0.15,
        };
        [half(0, -1.0), half(1, 1.0)]
    }

    fn measure_carry(c: &Carry) -> StretchMeasures {
        let rec = c.recording();
        let d = Definitions::default();
        measure(&rec.time, &Kinematics::of(&rec, &d), &d)
    }

    #[test]
    fn a_steady_squeeze_is_the_baseline_not_a_conflict() {
        let m = measure_carry(&Carry {
            squeeze: 3.0,
            ..Carry::default()
        });
        // Each hand pushes 3 N toward the other: stretch -6 N.
        assert!((m.median.unwrap() + 6.0).abs() < 0.3, "{m:?}");
        assert!(m.peak.unwrap() < 2.5, "{m:?}");
        assert!(m.low.is_empty());
    }

    #[test]
    fn pulses_are_counted_and_merged_within_delta_t() {
        let mut pushes = Vec::new();
        pushes.extend(pull(2.5, 3.3, 12.0));
        // 0.1 s later: the same exchange (merged).
        pushes.extend(pull(3.3, 3.9, 7.0));
        // A second round a second later, weaker than 10 N.
        pushes.extend(pull(5.0, 5.6, 8.0));
        let m = measure_carry(&Carry {
            pushes,
            ..Carry::default()
        });
        assert_eq!(m.low.len(), 2, "{:?}", m.low);
        assert_eq!(m.high.len(), 1, "{:?}", m.high);
        assert!((m.low[0].peak - 12.0).abs() < 1.0, "{:?}", m.low);
        assert!(m.low[0].start > 2.5 && m.low[0].end < 3.9);
        // Apart: the median stays near the squeeze baseline (-2 N).
        assert!(m.median.unwrap() < 0.0);
        assert!(m.peak.unwrap() > 11.0);
    }

    #[test]
    fn a_squeeze_held_through_the_beep_is_no_pulse() {
        // Each hand squeezes 3 N more than in the carry until 0.4 s after
        // the beep (stretch 6 N below the carry's baseline): under way at
        // the beep, it is the hold, not an exchange.
        let squeeze = |from: f64, to: f64| {
            [(0, 1.0), (1, -1.0)].map(|(partner, sign)| Push {
                partner,
                from,
                to,
                force: [0.0, sign * 3.0],
                ramp_s: 0.05,
            })
        };
        let c = Carry {
            pushes: squeeze(1.0, 1.9).to_vec(),
            ..Carry::default()
        };
        let m = measure_carry(&c);
        assert!(m.peak.unwrap() > 5.5, "{m:?}");
        assert!(m.low.is_empty(), "{:?}", m.low);
        // Begun just after the beep (before anyone could react to it), it
        // is the hold too; so is one that wavers about the threshold as it
        // ends (off for 0.1 s, then on again for 0.2 s).
        for pushes in [
            squeeze(1.55, 1.9).to_vec(),
            [squeeze(1.0, 1.9), squeeze(2.0, 2.2)].concat(),
        ] {
            let m = measure_carry(&Carry {
                pushes,
                ..Carry::default()
            });
            assert!(m.low.is_empty(), "{:?}", m.low);
        }
        // The same squeeze begun 0.3 s after the beep is a pulse.
        let c = Carry {
            pushes: squeeze(1.8, 2.4).to_vec(),
            ..Carry::default()
        };
        let m = measure_carry(&c);
        assert_eq!(m.low.len(), 1, "{:?}", m.low);
        assert!(m.low[0].start > 1.8, "{:?}", m.low);
        // A compressive exchange that builds on the hold's squeeze (8 N
        // more per hand from 2.4 s) is a pulse, from where it has grown
        // 5 N beyond the squeeze.
        let mut pushes = squeeze(1.0, 3.4).to_vec();
        pushes.extend(squeeze(2.4, 3.4).map(|p| Push {
            force: [0.0, p.force[1] * 8.0 / 3.0],
            ramp_s: 0.3,
            ..p
        }));
        let m = measure_carry(&Carry {
            pushes,
            ..Carry::default()
        });
        assert_eq!(m.low.len(), 1, "{:?}", m.low);
        assert!(m.low[0].start > 2.4 && m.low[0].start < 2.7, "{:?}", m.low);
        assert!(m.low[0].peak > 20.0, "{:?}", m.low);
    }

    #[test]
    fn pulses_before_the_beep_do_not_count() {
        let c = Carry {
            beep: 4.0,
            pushes: pull(2.0, 3.0, 12.0).to_vec(),
            ..Carry::default()
        };
        assert!(measure_carry(&c).low.is_empty());
    }
}
