//! The rows of the report: what each one aggregates over the trials of a
//! block, its reference range and the short name of the range's source
//! (`docs/fidelity.md` gives each source in full and the reasoning).
//!
//! Each row aggregates one measurement of [`TrialMeasures`] over the trials
//! it applies to (all trials, or only conflicts, same-goal dyads or follower
//! dyads), and — for rows that need ground truth — only over trials that
//! have it. The value printed is a median, a percentage, a percentile, a
//! maximum or a count, as the label says.

use serde::{Deserialize, Serialize};

use crate::class::ClassKind;
use crate::measure::TrialMeasures;
use crate::stats::{fraction, line_fit, median, quantile};
use crate::Definitions;

/// A reference range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Range {
    /// `value >= min`.
    AtLeast {
        /// Lower bound (included).
        min: f64,
    },
    /// `value <= max`.
    AtMost {
        /// Upper bound (included).
        max: f64,
    },
    /// `value > min`.
    Above {
        /// Lower bound (excluded).
        min: f64,
    },
    /// `value < max`.
    Below {
        /// Upper bound (excluded).
        max: f64,
    },
    /// `min <= value <= max`.
    Between {
        /// Lower bound (included).
        min: f64,
        /// Upper bound (included).
        max: f64,
    },
}

impl Range {
    /// `true` when `v` is in the range.
    #[must_use]
    pub fn contains(&self, v: f64) -> bool {
        match *self {
            Range::AtLeast { min } => v >= min,
            Range::AtMost { max } => v <= max,
            Range::Above { min } => v > min,
            Range::Below { max } => v < max,
            Range::Between { min, max } => v >= min && v <= max,
        }
    }

    /// The range as text with its unit, e.g. `>= 99.9 %`, `8 to 20 N`.
    #[must_use]
    pub fn text(&self, unit: &str) -> String {
        let u = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        let f = |v: f64| {
            let s = format!("{v}");
            s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
        };
        match *self {
            Range::AtLeast { min } => format!(">= {}{u}", f(min)),
            Range::AtMost { max } => format!("<= {}{u}", f(max)),
            Range::Above { min } => format!("> {}{u}", f(min)),
            Range::Below { max } => format!("< {}{u}", f(max)),
            Range::Between { min, max } => format!("{} to {}{u}", f(min), f(max)),
        }
    }
}

/// Which trials a row aggregates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Applies {
    /// Every trial.
    All,
    /// Trials with different goals.
    Conflict,
    /// Trials with a follower.
    Follower,
    /// Trials with different goals, pooled: a row of the `all` block only
    /// (where a class row would repeat a class's own row).
    PooledConflict,
    /// Same-goal trials, pooled: a row of the `all` block only.
    PooledSameGoal,
}

impl Applies {
    /// `true` when a trial of kind `k` contributes.
    #[must_use]
    pub fn to(self, k: ClassKind) -> bool {
        match self {
            Applies::All => true,
            Applies::Conflict => k == ClassKind::Conflict,
            Applies::Follower => k == ClassKind::Follower,
            Applies::PooledConflict => k == ClassKind::Conflict,
            Applies::PooledSameGoal => k == ClassKind::SameGoal,
        }
    }

    /// `false` for the pooled rows, which only the `all` block shows.
    #[must_use]
    pub fn in_classes(self) -> bool {
        !matches!(self, Applies::PooledConflict | Applies::PooledSameGoal)
    }
}

/// What a row computes over its trials.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Stat {
    /// The value printed (`None`: nothing to measure).
    pub value: Option<f64>,
    /// The value checked against the range when it differs from `value`
    /// (e.g. the lower end of a confidence interval).
    pub checked: Option<f64>,
    /// Trials or events the value is computed from.
    pub n: usize,
    /// Further numbers (medians, percentiles, counts), by name.
    pub detail: Vec<(&'static str, f64)>,
}

/// One row of the catalogue.
#[derive(Debug, Clone, Copy)]
pub struct RowSpec {
    /// Stable identifier (JSON key).
    pub id: &'static str,
    /// Group heading.
    pub group: &'static str,
    /// What the value is.
    pub label: &'static str,
    /// Unit of the value and range.
    pub unit: &'static str,
    /// Needs ground truth.
    pub truth: bool,
    /// Which trials contribute.
    pub applies: Applies,
    /// Reference range for a block of the given kind (`None` for the pooled
    /// block); `None` for an informative row.
    pub range: fn(Option<ClassKind>) -> Option<Range>,
    /// Short name of the range's source (full reference in
    /// `docs/fidelity.md`).
    pub source: &'static str,
    /// The aggregation.
    pub compute: fn(&[&TrialMeasures], &Definitions) -> Stat,
}

fn vals(ts: &[&TrialMeasures], f: impl Fn(&TrialMeasures) -> Option<f64>) -> Vec<f64> {
    ts.iter().filter_map(|t| f(t)).collect()
}

fn flat(ts: &[&TrialMeasures], f: impl Fn(&TrialMeasures) -> Vec<f64>) -> Vec<f64> {
    ts.iter().flat_map(|t| f(t)).collect()
}

/// `value` computed from the values `v`, with the `detail` that exist.
fn summary(v: &[f64], value: Option<f64>, detail: &[(&'static str, Option<f64>)]) -> Stat {
    Stat {
        value,
        checked: None,
        n: v.len(),
        detail: opt_detail(detail),
    }
}

/// Median with p90 and max in the detail.
/// The median over trials of the peak stretch excursion (the class row and
/// the two pooled rows).
fn stretch_peak(ts: &[&TrialMeasures], _: &Definitions) -> Stat {
    median_stat(&vals(ts, |t| t.stretch.peak))
}

fn median_stat(v: &[f64]) -> Stat {
    summary(
        v,
        median(v),
        &[("p90", quantile(v, 0.9)), ("max", quantile(v, 1.0))],
    )
}

/// Median with p10 and p90 in the detail.
fn spread_stat(v: &[f64]) -> Stat {
    summary(
        v,
        median(v),
        &[("p10", quantile(v, 0.1)), ("p90", quantile(v, 0.9))],
    )
}

/// The 5th percentile, with the minimum and the median in the detail.
fn p5_stat(v: &[f64]) -> Stat {
    summary(
        v,
        quantile(v, 0.05),
        &[("min", quantile(v, 0.0)), ("median", median(v))],
    )
}

/// Share of latencies within 0.5 s, with their median, p90 and the count
/// that never came.
fn latency_stat(v: &[f64]) -> Stat {
    let mut s = percent_stat(v, |x| x <= 0.5);
    s.detail = opt_detail(&[
        ("median_s", median(v)),
        ("p90_s", quantile(v, 0.9)),
        (
            "never",
            Some(v.iter().filter(|x| x.is_infinite()).count() as f64),
        ),
    ]);
    s
}

/// Percentage of `v` for which `pred` holds.
fn percent_stat(v: &[f64], pred: impl Fn(f64) -> bool) -> Stat {
    summary(v, fraction(v, pred).map(|f| 100.0 * f), &[])
}

/// The percentage of `true` among `flags`, with their count of `true` as
/// the detail `count` when it is named.
fn share(flags: impl IntoIterator<Item = bool>, count: Option<&'static str>) -> Stat {
    let v: Vec<f64> = flags.into_iter().map(|x| f64::from(u8::from(x))).collect();
    let mut s = percent_stat(&v, |x| x > 0.5);
    if let Some(name) = count {
        s.detail.push((name, v.iter().sum()));
    }
    s
}

fn opt_detail(d: &[(&'static str, Option<f64>)]) -> Vec<(&'static str, f64)> {
    d.iter().filter_map(|(k, v)| v.map(|v| (*k, v))).collect()
}

fn info(_: Option<ClassKind>) -> Option<Range> {
    None
}

fn cm(m: f64) -> f64 {
    100.0 * m
}

fn truth_of(t: &TrialMeasures) -> &crate::truth::TruthMeasures {
    t.truth.as_ref().expect("truth rows get trials with truth")
}

/// The catalogue, in report order.
#[must_use]
pub fn catalogue() -> Vec<RowSpec> {
    vec![
        // ---- force ----
        RowSpec {
            id: "force_step_within",
            group: "force",
            label: "carried samples with a per-sample horizontal force change <= 1.5 N",
            unit: "%",
            truth: false,
            applies: Applies::All,
            range: |_| Some(Range::AtLeast { min: 99.9 }),
            source: "bound; Brooks 1990",
            compute: |ts, _| {
                let total: usize = ts.iter().map(|t| t.force.steps_total).sum();
                let within: usize = ts.iter().map(|t| t.force.steps_within).sum();
                Stat {
                    value: (total > 0).then(|| 100.0 * within as f64 / total as f64),
                    checked: None,
                    n: ts.iter().filter(|t| t.force.steps_total > 0).count(),
                    detail: vec![
                        ("samples", total as f64),
                        ("samples_over", (total - within) as f64),
                    ],
                }
            },
        },
        RowSpec {
            id: "force_step_max",
            group: "force",
            label: "largest per-sample horizontal force change (max over trials)",
            unit: "N",
            truth: false,
            applies: Applies::All,
            range: |_| Some(Range::AtMost { max: 4.0 }),
            source: "bound; Brooks 1990",
            compute: |ts, _| {
                let v = vals(ts, |t| t.force.step_max);
                summary(
                    &v,
                    quantile(&v, 1.0),
                    &[
                        ("median", median(&v)),
                        ("p90", quantile(&v, 0.9)),
                        (
                            "trials_over_1.5",
                            fraction(&v, |x| x > 1.5).map(|f| f * v.len() as f64),
                        ),
                    ],
                )
            },
        },
        RowSpec {
            id: "force_rate_p99",
            group: "force",
            label: "force rate over 50 ms while carried, p99 (median of trials)",
            unit: "N/s",
            truth: false,
            applies: Applies::All,
            range: |_| Some(Range::AtMost { max: 300.0 }),
            source: "est: step bound as a rate",
            compute: |ts, _| median_stat(&vals(ts, |t| t.force.rate_p99)),
        },
        RowSpec {
            id: "tray_accel_peak",
            group: "force",
            label: "peak horizontal tray acceleration while carried (median of trials)",
            unit: "m/s^2",
            truth: false,
            applies: Applies::All,
            range: |_| Some(Range::AtMost { max: 3.0 }),
            source: "est: min-jerk + gait",
            compute: |ts, _| {
                let mut s = median_stat(&vals(ts, |t| t.force.accel_peak));
                let imu = ts
                    .iter()
                    .filter(|t| t.force.accel_source == crate::force::AccelSource::Imu)
                    .count();
                s.detail.push(("from_imu", imu as f64));
                s
            },
        },
        // ---- yaw ----
        RowSpec {
            id: "yaw_within_60",
            group: "yaw",
            label: "trials whose tray yaw stays within +-60 deg of its start",
            unit: "%",
            truth: false,
            applies: Applies::All,
            range: |_| Some(Range::AtLeast { min: 95.0 }),
            source: "bound",
            compute: |ts, _| {
                let v: Vec<f64> = ts.iter().map(|t| t.yaw_range_deg).collect();
                let mut s = percent_stat(&v, |x| x <= 60.0);
                s.detail = opt_detail(&[
                    ("median_deg", median(&v)),
                    ("p90_deg", quantile(&v, 0.9)),
                    ("max_deg", quantile(&v, 1.0)),
                ]);
                s
            },
        },
        RowSpec {
            id: "yaw_rate_peak",
            group: "yaw",
            label: "peak yaw rate (median of trials)",
            unit: "rad/s",
            truth: false,
            applies: Applies::All,
            range: |_| Some(Range::AtMost { max: 1.5 }),
            source: "est: dyad turn >= 1 s",
            compute: |ts, _| median_stat(&vals(ts, |t| Some(t.yaw_rate))),
        },
        // ---- stretch ----
        RowSpec {
            id: "stretch_median",
            group: "stretch",
            label: "stretch baseline (median while carried; median of trials)",
            unit: "N",
            truth: false,
            applies: Applies::All,
            range: info,
            source: "info",
            compute: |ts, _| spread_stat(&vals(ts, |t| t.stretch.median)),
        },
        RowSpec {
            id: "stretch_peak",
            group: "stretch",
            label: "peak stretch excursion while carried (median of trials)",
            unit: "N",
            truth: false,
            applies: Applies::All,
            range: |k| match k {
                Some(ClassKind::Conflict) => Some(Range::Between {
                    min: 8.0,
                    max: 20.0,
                }),
                Some(ClassKind::SameGoal) => Some(Range::Below { max: 5.0 }),
                _ => None,
            },
            source: "paper (>5 N); bound",
            compute: stretch_peak,
        },
        // The issue's own criteria are on the pooled classes: every
        // different-goal conflict, every same-goal dyad.
        RowSpec {
            id: "stretch_peak_conflicts",
            group: "stretch",
            label: "peak stretch excursion, all different-goal conflicts (median)",
            unit: "N",
            truth: false,
            applies: Applies::PooledConflict,
            range: |_| {
                Some(Range::Between {
                    min: 8.0,
                    max: 20.0,
                })
            },
            source: "paper (>5 N); bound",
            compute: stretch_peak,
        },
        RowSpec {
            id: "stretch_peak_same_goal",
            group: "stretch",
            label: "peak stretch excursion, all same-goal dyads (median)",
            unit: "N",
            truth: false,
            applies: Applies::PooledSameGoal,
            range: |_| Some(Range::Below { max: 5.0 }),
            source: "paper (>5 N); bound",
            compute: stretch_peak,
        },
        // ---- negotiation, from the signals ----
        RowSpec {
            id: "conflict_perceivable",
            group: "negotiation (signals)",
            label: "conflicts with a stretch pulse above 5 N",
            unit: "%",
            truth: false,
            applies: Applies::Conflict,
            range: info,
            source: "info (paper: decisive > 5 N)",
            compute: |ts, _| {
                let v: Vec<f64> = ts.iter().map(|t| t.stretch.low.len() as f64).collect();
                percent_stat(&v, |x| x >= 1.0)
            },
        },
        RowSpec {
            id: "exchange_duration",
            group: "negotiation (signals)",
            label: "first push-pull exchange (5 N pulse) duration (median)",
            unit: "s",
            truth: false,
            applies: Applies::Conflict,
            range: |_| Some(Range::Between { min: 0.5, max: 2.0 }),
            source: "paper (brief); bound",
            compute: |ts, _| {
                median_stat(&vals(ts, |t| {
                    t.stretch.low.first().map(|p| p.duration(t.dt))
                }))
            },
        },
        RowSpec {
            id: "exchanges_per_conflict",
            group: "negotiation (signals)",
            label: "5 N pulses per conflict with one (median)",
            unit: "",
            truth: false,
            applies: Applies::Conflict,
            range: info,
            source: "info",
            compute: |ts, _| {
                let v = vals(ts, |t| {
                    (!t.stretch.low.is_empty()).then_some(t.stretch.low.len() as f64)
                });
                let hi = vals(ts, |t| {
                    (!t.stretch.low.is_empty()).then_some(t.stretch.high.len() as f64)
                });
                let mut s = median_stat(&v);
                s.detail.extend(opt_detail(&[("median_10n", median(&hi))]));
                s
            },
        },
        RowSpec {
            id: "single_exchange",
            group: "negotiation (signals)",
            label: "conflicts with a pulse that have a single 5 N exchange",
            unit: "%",
            truth: false,
            applies: Applies::Conflict,
            range: |_| Some(Range::AtLeast { min: 70.0 }),
            source: "paper (first exchange)",
            compute: |ts, _| {
                let v = vals(ts, |t| {
                    (!t.stretch.low.is_empty()).then_some(t.stretch.low.len() as f64)
                });
                percent_stat(&v, |x| x <= 1.0)
            },
        },
        // ---- negotiation, with the truth ----
        RowSpec {
            id: "negotiation_duration",
            group: "negotiation (truth)",
            label: "negotiation: lift or beep to the first concession (median)",
            unit: "s",
            truth: true,
            applies: Applies::Conflict,
            range: |_| Some(Range::Between { min: 0.5, max: 2.0 }),
            source: "paper (brief); bound",
            compute: |ts, _| {
                let mut s = median_stat(&vals(ts, |t| truth_of(t).negotiation));
                let none = ts
                    .iter()
                    .filter(|t| truth_of(t).first_concession.is_none())
                    .count();
                s.detail.push(("no_concession", none as f64));
                s
            },
        },
        RowSpec {
            id: "pulses_before_concession",
            group: "negotiation (truth)",
            label: "pulses above 10 N before the first concession (median)",
            unit: "",
            truth: true,
            applies: Applies::Conflict,
            range: |_| Some(Range::AtMost { max: 1.0 }),
            source: "paper (first exchange)",
            compute: |ts, _| {
                let v = vals(ts, |t| truth_of(t).pulses_high_before.map(|c| c as f64));
                let lo = vals(ts, |t| truth_of(t).pulses_low_before.map(|c| c as f64));
                let mut s = median_stat(&v);
                s.detail.extend(opt_detail(&[("median_5n", median(&lo))]));
                s
            },
        },
        RowSpec {
            id: "first_round",
            group: "negotiation (truth)",
            label: "conflicts resolved in the first round",
            unit: "%",
            truth: true,
            applies: Applies::Conflict,
            range: |_| Some(Range::AtLeast { min: 70.0 }),
            source: "paper; bound",
            compute: |ts, _| share(ts.iter().map(|t| truth_of(t).first_round), None),
        },
        RowSpec {
            id: "decided_once",
            group: "negotiation (truth)",
            label: "conflicts decided once (no intent change after the first concession)",
            unit: "%",
            truth: true,
            applies: Applies::Conflict,
            range: info,
            source: "info (truth only; cf. first round)",
            compute: |ts, _| share(ts.iter().filter_map(|t| truth_of(t).decided_once), None),
        },
        // ---- partners, with the truth ----
        RowSpec {
            id: "concession_latency",
            group: "intent and force (truth)",
            label: "intent changes whose external force favours the new goal within 0.5 s",
            unit: "%",
            truth: true,
            applies: Applies::All,
            range: |_| Some(Range::AtLeast { min: 90.0 }),
            source: "bound; Crago 1976",
            compute: |ts, _| latency_stat(&flat(ts, |t| truth_of(t).latencies_external.clone())),
        },
        RowSpec {
            id: "concession_latency_raw",
            group: "intent and force (truth)",
            label: "the same on the whole hand force (stretch included)",
            unit: "%",
            truth: true,
            applies: Applies::All,
            range: info,
            source: "info: the internal force is shared",
            compute: |ts, _| latency_stat(&flat(ts, |t| truth_of(t).latencies.clone())),
        },
        RowSpec {
            id: "dragged_time",
            group: "intent and force (truth)",
            label: "time dragged (power < -0.5 W) after a concession (median)",
            unit: "s",
            truth: true,
            applies: Applies::All,
            range: |_| Some(Range::AtMost { max: 1.0 }),
            source: "est; paper (opposing)",
            compute: |ts, _| median_stat(&flat(ts, |t| truth_of(t).dragged.clone())),
        },
        RowSpec {
            id: "follower_commit",
            group: "intent and force (truth)",
            label: "follower commitment: beep to its first goal intent (median)",
            unit: "s",
            truth: true,
            applies: Applies::Follower,
            range: info,
            source: "info",
            compute: |ts, _| {
                let v = flat(ts, |t| truth_of(t).commit.clone());
                let mut s = median_stat(&v);
                s.detail
                    .push(("never", v.iter().filter(|x| x.is_infinite()).count() as f64));
                s
            },
        },
        RowSpec {
            id: "follower_travel",
            group: "intent and force (truth)",
            label: "tray travel before the follower commits (median)",
            unit: "cm",
            truth: true,
            applies: Applies::Follower,
            range: info,
            source: "info: the leader's start times the latency",
            compute: |ts, _| {
                median_stat(&flat(ts, |t| {
                    truth_of(t).commit_travel.iter().map(|&m| cm(m)).collect()
                }))
            },
        },
        RowSpec {
            id: "follower_latency",
            group: "intent and force (truth)",
            label: "follower commitment after the tray first moves 1 cm (median)",
            unit: "s",
            truth: true,
            applies: Applies::Follower,
            range: |_| {
                Some(Range::Between {
                    min: 0.15,
                    max: 0.7,
                })
            },
            source: "Crago 1976; Hick 1952",
            compute: |ts, _| median_stat(&flat(ts, |t| truth_of(t).commit_latency.clone())),
        },
        RowSpec {
            id: "stand_still",
            group: "intent and force (truth)",
            label: "trials standing still for more than 1 s with a goal label",
            unit: "trials",
            truth: true,
            applies: Applies::All,
            range: |_| Some(Range::AtMost { max: 0.0 }),
            source: "bound",
            compute: |ts, _| {
                let v: Vec<f64> = ts.iter().map(|t| truth_of(t).stand_still).collect();
                summary(
                    &v,
                    Some(v.iter().filter(|&&x| x > 1.0).count() as f64),
                    &[("p95_s", quantile(&v, 0.95)), ("max_s", quantile(&v, 1.0))],
                )
            },
        },
        RowSpec {
            id: "timed_out",
            group: "intent and force (truth)",
            label: "timed-out trials (manifest outcome)",
            unit: "%",
            truth: true,
            applies: Applies::All,
            range: |_| Some(Range::AtMost { max: 2.0 }),
            source: "bound",
            compute: |ts, _| share(ts.iter().map(|t| t.timed_out), Some("trials")),
        },
        RowSpec {
            id: "third_goal",
            group: "intent and force (truth)",
            label: "conflicts set down at a goal neither partner held",
            unit: "%",
            truth: true,
            applies: Applies::Conflict,
            range: info,
            source: "info: a compromise or a wrong adoption (manifest outcome)",
            compute: |ts, _| {
                share(
                    ts.iter().filter_map(|t| t.ended_at_third_goal()),
                    Some("trials"),
                )
            },
        },
        RowSpec {
            id: "hard_reached",
            group: "intent and force (truth)",
            label: "hard partners whose goal was reached",
            unit: "%",
            truth: true,
            applies: Applies::Conflict,
            range: info,
            source: "info: the protocol's hard goal must be reached (at most half of hard-hard)",
            compute: |ts, _| share(ts.iter().flat_map(|t| t.hard_reached()), None),
        },
        // ---- idle ----
        RowSpec {
            id: "idle_quiet",
            group: "idle and timing",
            label: "beep to first reaction (truth): tray < 1 cm and force change <= 2 N",
            unit: "%",
            truth: true,
            applies: Applies::All,
            range: |_| Some(Range::AtLeast { min: 95.0 }),
            source: "paper (idle); bound",
            compute: |ts, d| {
                let q: Vec<_> = ts.iter().filter_map(|t| t.quiet).collect();
                let mut s = share(
                    q.iter().map(|q| {
                        q.motion < d.reaction_motion_m && q.force_change <= d.reaction_force_n
                    }),
                    None,
                );
                let motion: Vec<f64> = q.iter().map(|q| cm(q.motion)).collect();
                let force: Vec<f64> = q.iter().map(|q| q.force_change).collect();
                s.detail = opt_detail(&[
                    ("median_motion_cm", median(&motion)),
                    ("median_force_change_n", median(&force)),
                    ("p90_force_change_n", quantile(&force, 0.9)),
                ]);
                s
            },
        },
        RowSpec {
            id: "idle_span_motion",
            group: "idle and timing",
            label: "tray motion from the beep to the action phase (median)",
            unit: "cm",
            truth: false,
            applies: Applies::All,
            range: |_| Some(Range::AtMost { max: 2.0 }),
            source: "paper (idle); est",
            compute: |ts, _| {
                let v = vals(ts, |t| t.idle.span.map(|s| cm(s.motion)));
                let dur = vals(ts, |t| t.idle.span.map(|s| s.duration));
                let mut s = median_stat(&v);
                s.detail.extend(opt_detail(&[
                    ("median_duration_s", median(&dur)),
                    ("no_action_phase", Some((ts.len() - v.len()) as f64)),
                ]));
                s
            },
        },
        RowSpec {
            id: "reaction_signals",
            group: "idle and timing",
            label: "beep to the first reaction in the signals, p5",
            unit: "s",
            truth: false,
            applies: Applies::All,
            range: |_| Some(Range::AtLeast { min: 0.15 }),
            source: "Crago 1976; paper",
            compute: |ts, _| p5_stat(&vals(ts, |t| t.idle.reaction)),
        },
        RowSpec {
            id: "reaction_truth",
            group: "idle and timing",
            label: "beep to each partner's first truth change, p5",
            unit: "s",
            truth: true,
            applies: Applies::All,
            range: |_| Some(Range::AtLeast { min: 0.15 }),
            source: "Crago 1976; paper",
            compute: |ts, _| p5_stat(&flat(ts, |t| truth_of(t).reactions.clone())),
        },
        RowSpec {
            id: "lift_duration",
            group: "idle and timing",
            label: "lift duration (median)",
            unit: "s",
            truth: false,
            applies: Applies::All,
            range: info,
            source: "info",
            compute: |ts, _| median_stat(&vals(ts, |t| t.idle.lift_duration)),
        },
        RowSpec {
            id: "walk_onset",
            group: "idle and timing",
            label: "beep to walk onset, tray >= 0.2 m/s (median)",
            unit: "s",
            truth: false,
            applies: Applies::All,
            range: info,
            source: "info",
            compute: |ts, _| median_stat(&vals(ts, |t| t.idle.walk_onset)),
        },
        RowSpec {
            id: "walk_duration",
            group: "idle and timing",
            label: "walk duration (median)",
            unit: "s",
            truth: false,
            applies: Applies::All,
            range: info,
            source: "info",
            compute: |ts, _| median_stat(&vals(ts, |t| t.idle.walk_duration)),
        },
        // ---- gait and noise ----
        RowSpec {
            id: "gait_freq",
            group: "gait and noise",
            label: "peak frequency of the vertical hand force while walking (median)",
            unit: "Hz",
            truth: false,
            applies: Applies::All,
            range: |_| {
                Some(Range::Between {
                    min: 0.9,
                    max: 1.65,
                })
            },
            source: "bound; Murakami & Otaka 2017",
            compute: |ts, _| spread_stat(&flat(ts, |t| t.gait.iter().map(|g| g.freq).collect())),
        },
        RowSpec {
            id: "gait_slope",
            group: "gait and noise",
            label: "gait frequency against walking speed: slope (CI low end checked)",
            unit: "Hz/(m/s)",
            truth: false,
            applies: Applies::All,
            range: |_| Some(Range::Above { min: 0.0 }),
            source: "Sekiya & Nagasaki 1998",
            compute: |ts, _| {
                let g: Vec<_> = ts.iter().flat_map(|t| t.gait.iter()).collect();
                let x: Vec<f64> = g.iter().map(|g| g.speed).collect();
                let y: Vec<f64> = g.iter().map(|g| g.freq).collect();
                match line_fit(&x, &y) {
                    Some(f) => Stat {
                        value: Some(f.slope),
                        checked: Some(f.slope - 1.96 * f.slope_se),
                        n: f.n,
                        detail: opt_detail(&[
                            ("ci_low", Some(f.slope - 1.96 * f.slope_se)),
                            ("ci_high", Some(f.slope + 1.96 * f.slope_se)),
                            ("speed_min", quantile(&x, 0.0)),
                            ("speed_max", quantile(&x, 1.0)),
                        ]),
                    },
                    None => Stat {
                        n: g.len(),
                        ..Stat::default()
                    },
                }
            },
        },
        RowSpec {
            id: "gait_harmonic",
            group: "gait and noise",
            label: "2nd harmonic of the vertical hand force vs its peak (median)",
            unit: "dB",
            truth: false,
            applies: Applies::All,
            range: |_| {
                Some(Range::Between {
                    min: -20.0,
                    max: -6.0,
                })
            },
            source: "Bachmann & Ammann 1987",
            compute: |ts, _| {
                spread_stat(&flat(ts, |t| {
                    t.gait.iter().map(|g| g.harmonic_db).collect()
                }))
            },
        },
        RowSpec {
            id: "rest_noise_beta",
            group: "gait and noise",
            label: "force noise of a held, still tray: spectral exponent beta (median)",
            unit: "",
            truth: false,
            applies: Applies::All,
            range: |_| Some(Range::AtLeast { min: 0.5 }),
            source: "Slifkin & Newell 1999; est",
            compute: |ts, _| {
                let b = vals(ts, |t| t.rest.map(|r| r.shape.beta));
                let fl = vals(ts, |t| t.rest.map(|r| r.shape.flatness));
                let span = vals(ts, |t| t.rest.map(|r| r.span_s));
                summary(
                    &b,
                    median(&b),
                    &[
                        ("p10", quantile(&b, 0.1)),
                        ("median_flatness", median(&fl)),
                        ("median_span_s", median(&span)),
                    ],
                )
            },
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_check_and_print() {
        let r = Range::Between {
            min: 8.0,
            max: 20.0,
        };
        assert!(r.contains(8.0) && r.contains(20.0) && !r.contains(7.9));
        assert_eq!(r.text("N"), "8 to 20 N");
        assert!(!Range::Below { max: 5.0 }.contains(5.0));
        assert!(!Range::Above { min: 0.0 }.contains(0.0));
        assert_eq!(Range::AtLeast { min: 99.9 }.text("%"), ">= 99.9 %");
        assert_eq!(Range::AtMost { max: 1.0 }.text(""), "<= 1");
    }

    #[test]
    fn row_ids_are_unique() {
        let c = catalogue();
        let mut ids: Vec<&str> = c.iter().map(|r| r.id).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), c.len());
    }
}
