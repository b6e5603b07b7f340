//! Evaluation (paper section 3.3): window-level confusion matrix, precision,
//! recall and F1 per class and the macro-F1 of the goal classes on sampled
//! test windows; signal-level metrics on the voted per-sample stream.
//!
//! Signal-level definitions (the paper's, made precise):
//! * **Successful transition rate**: over test instances with an action
//!   phase and a goal label, the share where the voted prediction equals
//!   that label at some sample in `[t0, tf + transition_slack_s]`.
//! * **Transition delay**: for the successful ones, seconds from `t0` to the
//!   first such sample (mean and median reported).
//! * **Negotiated-goal prediction**: over *opposing* test instances of trials
//!   whose dyad reached a goal, the share where the voted prediction equals
//!   that final goal at some sample in `[t0, tf + negotiated_horizon_s]`.

use classifiers::Classifier;
use recording::Label;
use serde::{Deserialize, Serialize};

use crate::pipeline::{Pipeline, Prepared, Use};
use crate::vote::vote_sequence;
use crate::{Error, Result, Trial};

/// A confusion matrix: `counts[true][predicted]`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Confusion {
    /// Class labels in row/column order (`idle`, `g1`, ...).
    pub labels: Vec<String>,
    /// `counts[t][p]`: windows of true class t predicted as p.
    pub counts: Vec<Vec<u64>>,
}

/// Precision, recall and F1 of one class.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClassScores {
    /// TP / (TP + FP); 0 when nothing was predicted as the class.
    pub precision: f64,
    /// TP / (TP + FN); 0 when the class has no windows.
    pub recall: f64,
    /// Harmonic mean of precision and recall; 0 when both are 0.
    pub f1: f64,
    /// Number of windows of the class (TP + FN).
    pub support: u64,
}

impl Confusion {
    /// Counts `(true, predicted)` pairs over `n_classes` classes.
    #[must_use]
    pub fn from_pairs(truth: &[Label], pred: &[Label], n_classes: usize) -> Confusion {
        let mut counts = vec![vec![0u64; n_classes]; n_classes];
        for (t, p) in truth.iter().zip(pred) {
            counts[t.class()][p.class()] += 1;
        }
        Confusion {
            labels: Label::all(n_classes - 1).map(|l| l.to_string()).collect(),
            counts,
        }
    }

    /// Scores of class `c`.
    #[must_use]
    pub fn class_scores(&self, c: usize) -> ClassScores {
        let tp = self.counts[c][c] as f64;
        let support: u64 = self.counts[c].iter().sum();
        let predicted: u64 = self.counts.iter().map(|r| r[c]).sum();
        let precision = if predicted > 0 {
            tp / predicted as f64
        } else {
            0.0
        };
        let recall = if support > 0 {
            tp / support as f64
        } else {
            0.0
        };
        let f1 = if precision + recall > 0.0 {
            2.0 * precision * recall / (precision + recall)
        } else {
            0.0
        };
        ClassScores {
            precision,
            recall,
            f1,
            support,
        }
    }

    /// Macro-average F1 of the goal classes (all but idle).
    #[must_use]
    pub fn macro_f1_goals(&self) -> f64 {
        let n = self.counts.len();
        if n < 2 {
            return 0.0;
        }
        (1..n).map(|c| self.class_scores(c).f1).sum::<f64>() / (n - 1) as f64
    }

    /// Share of windows on the diagonal.
    #[must_use]
    pub fn accuracy(&self) -> f64 {
        let total: u64 = self.counts.iter().flatten().sum();
        let diag: u64 = (0..self.counts.len()).map(|c| self.counts[c][c]).sum();
        if total == 0 {
            0.0
        } else {
            diag as f64 / total as f64
        }
    }
}

/// A rate with its counts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rate {
    /// Successes / total (0 when total is 0).
    pub rate: f64,
    /// Successes.
    pub hits: u64,
    /// Instances evaluated.
    pub total: u64,
}

impl Rate {
    /// `hits / total` with its counts (0 when `total` is 0).
    #[must_use]
    pub fn new(hits: u64, total: u64) -> Rate {
        Rate {
            rate: if total > 0 {
                hits as f64 / total as f64
            } else {
                0.0
            },
            hits,
            total,
        }
    }
}

/// Transition delays, seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Delay {
    /// Mean over successful transitions (0 without any).
    pub mean: f64,
    /// Median over successful transitions (0 without any).
    pub median: f64,
    /// Number of delays measured.
    pub n: u64,
}

/// Per-class scores keyed by label name.
pub type PerClass = std::collections::BTreeMap<String, ClassScores>;

/// All metrics of one evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Macro-average F1 of the goal classes on the test windows.
    pub macro_f1_goals: f64,
    /// Window accuracy.
    pub accuracy: f64,
    /// Precision, recall, F1 per label.
    pub per_class: PerClass,
    /// Confusion matrix of the test windows.
    pub confusion: Confusion,
    /// Successful transition rate (voted stream).
    pub transition_rate: Rate,
    /// Negotiated-goal prediction on opposing instances.
    pub negotiated_goal: Rate,
    /// Transition delay, s.
    pub delay_s: Delay,
    /// Number of test windows.
    pub n_test_windows: u64,
    /// Number of training windows of the model.
    pub n_train_windows: u64,
    /// Number of test interactions.
    pub n_test_trials: u64,
    /// Test instances by flag: opposing, weak, reannotated, without action
    /// phase, unlabelled.
    pub test_instances: InstanceCounts,
    /// Intent strength on the test instances, when the model has a
    /// strength recognizer.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strength: Option<crate::strength::StrengthMetrics>,
}

/// Counts of test instances by annotation outcome.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct InstanceCounts {
    /// All instances (2 per test interaction).
    pub total: u64,
    /// Without an action phase.
    pub no_action_phase: u64,
    /// Without a label (followers with no clear goal).
    pub unlabelled: u64,
    /// Flagged opposing.
    pub opposing: u64,
    /// Flagged weak.
    pub weak: u64,
    /// Re-annotated away from the assigned goal (or followers labelled).
    pub reannotated: u64,
}

/// Refuses a model of another goal count (feature sets 1-3; the
/// layout-free recognizer takes any) or sample rate than the data.
fn check_model_fits_data<M: Classifier>(
    pipe: &Pipeline<M>,
    trials: &[Trial],
    prep: &Prepared,
) -> Result<()> {
    if !pipe.is_layout_free() && prep.n_goals() != pipe.n_goals() {
        return Err(Error::ModelMismatch(format!(
            "the dataset has {} goals, the model was trained for {}; \
             evaluate it on a dataset of its own goal layout or train a model on this one",
            prep.n_goals(),
            pipe.n_goals()
        )));
    }
    if let Some(t) = trials.iter().find(|t| {
        (t.recording.sample_rate_hz - pipe.sample_rate_hz).abs() > 1e-9 * pipe.sample_rate_hz
    }) {
        return Err(Error::ModelMismatch(format!(
            "trial `{}` is sampled at {} Hz, the model was trained at {} Hz",
            t.meta.id, t.recording.sample_rate_hz, pipe.sample_rate_hz
        )));
    }
    Ok(())
}

/// Evaluates a pipeline on the test interactions of `prep`.
pub fn evaluate<M: Classifier>(
    pipe: &Pipeline<M>,
    trials: &[Trial],
    prep: &Prepared,
) -> Result<Metrics> {
    let params = &pipe.params;
    check_model_fits_data(pipe, trials, prep)?;
    let (_, ws) = prep.sample(trials, params, pipe.seed, Use::Test)?;
    evaluate_windows(pipe, trials, prep, &ws)
}

/// [`evaluate`] on test windows already sampled (by
/// [`sample_windows`](crate::pipeline::sample_windows) with the pipeline's
/// parameters and seed, [`Use::Test`], over the test trials of `prep`):
/// `reproduce` samples them once for every model of a feature set and
/// window.
pub fn evaluate_windows<M: Classifier>(
    pipe: &Pipeline<M>,
    trials: &[Trial],
    prep: &Prepared,
    ws: &crate::pipeline::WindowSet,
) -> Result<Metrics> {
    check_model_fits_data(pipe, trials, prep)?;
    let params = &pipe.params;
    let test = prep.positions(true);
    let want = params.features.n_features(prep.n_goals());
    if ws.n_features != want {
        return Err(Error::ModelMismatch(format!(
            "test windows have {} features, the model takes {want}",
            ws.n_features,
        )));
    }
    if ws.is_empty() {
        return Err(Error::NotEnoughData(format!(
            "no test windows were sampled from the {} test trials (window {} samples)",
            test.len(),
            params.features.window
        )));
    }
    let pred = pipe.predict_windows(ws);
    let mut metrics = score_predictions(
        trials,
        prep,
        params,
        pipe.n_outputs(prep.n_goals()),
        ws,
        &pred,
        |rec| pipe.predict_stream(rec),
        pipe.n_train_windows as u64,
    )?;
    metrics.strength = match &pipe.strength {
        Some(st) => Some(crate::strength::evaluate_strength(
            st,
            trials,
            prep,
            &params.action_phase,
        )?),
        None => None,
    };
    Ok(metrics)
}

/// The metrics of predictions made by anything (comanip's models, or a
/// lab's own recognizer through `comanip score`): `window_pred[i]` is the
/// prediction for window `i` of `ws` (the test windows
/// [`sample_windows`](crate::pipeline::sample_windows) draws with `params`
/// over the test trials of `prep`), `stream(rec)` the
/// raw per-sample predictions of both partners on a test trial (`None`
/// before the first prediction), voted with `params.evaluation.vote_buffer`
/// exactly as [`evaluate`] does. `n_classes` is 1 + the goal count.
#[allow(clippy::too_many_arguments)]
pub fn score_predictions<F>(
    trials: &[Trial],
    prep: &Prepared,
    params: &crate::PipelineParams,
    nc: usize,
    ws: &crate::pipeline::WindowSet,
    window_pred: &[Label],
    stream: F,
    n_train_windows: u64,
) -> Result<Metrics>
where
    F: Fn(&recording::Recording) -> Result<[Vec<Option<Label>>; 2]>,
{
    let test = prep.positions(true);
    if window_pred.len() != ws.len() {
        return Err(Error::NotEnoughData(format!(
            "{} window predictions for {} test windows",
            window_pred.len(),
            ws.len()
        )));
    }
    if let Some(l) = window_pred.iter().chain(&ws.y).find(|l| l.class() >= nc) {
        return Err(Error::ModelMismatch(format!(
            "label {l} is beyond the {} goals of the data",
            nc - 1
        )));
    }
    let pred = window_pred;
    let confusion = Confusion::from_pairs(&ws.y, pred, nc);
    let per_class: PerClass = (0..nc)
        .map(|c| (Label(c as u8).to_string(), confusion.class_scores(c)))
        .collect();

    // Signal level.
    let ep = params.evaluation;
    let mut counts = InstanceCounts::default();
    let mut trans = (0u64, 0u64);
    let mut nego = (0u64, 0u64);
    let mut delays: Vec<f64> = Vec::new();
    for &ti in &test {
        let trial = &trials[ti];
        let rec = &trial.recording;
        let raw = stream(rec)?;
        if raw.iter().any(|r| r.len() != rec.len()) {
            return Err(Error::recording(
                &trial.meta.id,
                format!(
                    "predictions of {} and {} samples for a recording of {}",
                    raw[0].len(),
                    raw[1].len(),
                    rec.len()
                ),
            ));
        }
        for inst in &prep.instances()[ti] {
            counts.total += 1;
            counts.opposing += u64::from(inst.opposing);
            counts.weak += u64::from(inst.weak);
            counts.reannotated += u64::from(inst.reannotated);
            let Some(a) = inst.action else {
                counts.no_action_phase += 1;
                continue;
            };
            let voted = vote_sequence(&raw[inst.partner], ep.vote_buffer, nc);
            let target = match params.labels {
                crate::annotate::LabelSource::Pipeline => inst.label,
                crate::annotate::LabelSource::Truth => trial
                    .truth
                    .as_ref()
                    .and_then(|t| majority_goal(&t.intent[inst.partner][a.start..=a.end])),
            };
            match target {
                Some(g) if !g.is_idle() => {
                    trans.1 += 1;
                    let hi = rec
                        .index_at(a.tf + ep.transition_slack_s)
                        .min(rec.len() - 1);
                    if let Some(t) = (a.start..=hi).find(|&t| voted[t] == g) {
                        trans.0 += 1;
                        delays.push(rec.time[t] - a.t0);
                    }
                }
                _ => counts.unlabelled += 1,
            }
            if inst.opposing {
                if let Some(fg) = trial.meta.outcome.reached_goal {
                    nego.1 += 1;
                    let hi = rec
                        .index_at(a.tf + ep.negotiated_horizon_s)
                        .min(rec.len() - 1);
                    if (a.start..=hi).any(|t| voted[t] == Label::goal(fg)) {
                        nego.0 += 1;
                    }
                }
            }
        }
    }
    delays.sort_by(f64::total_cmp);
    let delay_s = Delay {
        mean: if delays.is_empty() {
            0.0
        } else {
            delays.iter().sum::<f64>() / delays.len() as f64
        },
        median: if delays.is_empty() {
            0.0
        } else {
            delays[delays.len() / 2]
        },
        n: delays.len() as u64,
    };
    Ok(Metrics {
        macro_f1_goals: confusion.macro_f1_goals(),
        accuracy: confusion.accuracy(),
        per_class,
        confusion,
        transition_rate: Rate::new(trans.0, trans.1),
        negotiated_goal: Rate::new(nego.0, nego.1),
        delay_s,
        n_test_windows: ws.len() as u64,
        n_train_windows,
        n_test_trials: test.len() as u64,
        test_instances: counts,
        strength: None,
    })
}

/// The most frequent goal label in a slice (ignoring idle), if any.
fn majority_goal(labels: &[Label]) -> Option<Label> {
    let mut counts = [0u32; 64];
    for l in labels {
        if !l.is_idle() {
            counts[l.class().min(63)] += 1;
        }
    }
    let (best, n) = counts
        .iter()
        .enumerate()
        .max_by_key(|&(i, &c)| (c, std::cmp::Reverse(i)))?;
    (*n > 0).then_some(Label(best as u8))
}

impl Metrics {
    /// A human-readable table of the metrics.
    #[must_use]
    pub fn table(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "test interactions: {}   test windows: {}   training windows: {}",
            self.n_test_trials, self.n_test_windows, self.n_train_windows
        );
        s.push('\n');
        write_class_table(&mut s, 8, &self.confusion, &self.per_class);
        let _ = writeln!(
            s,
            "\nmacro-F1 (goals): {:.4}   accuracy: {:.4}",
            self.macro_f1_goals, self.accuracy
        );
        s.push('\n');
        write_confusion(&mut s, 8, &self.confusion);
        let _ = writeln!(
            s,
            "\nsuccessful transition rate: {:.4} ({}/{})",
            self.transition_rate.rate, self.transition_rate.hits, self.transition_rate.total
        );
        let _ = writeln!(
            s,
            "negotiated-goal prediction (opposing): {:.4} ({}/{})",
            self.negotiated_goal.rate, self.negotiated_goal.hits, self.negotiated_goal.total
        );
        let _ = writeln!(
            s,
            "transition delay: mean {:.3} s, median {:.3} s (n = {})",
            self.delay_s.mean, self.delay_s.median, self.delay_s.n
        );
        let c = &self.test_instances;
        let _ = writeln!(
            s,
            "test instances: {} (no action phase {}, unlabelled {}, opposing {}, weak {}, re-annotated {})",
            c.total, c.no_action_phase, c.unlabelled, c.opposing, c.weak, c.reannotated
        );
        if let Some(st) = &self.strength {
            let _ = writeln!(
                s,
                "\nintent strength (first {:.2} s of the action phase, {} test instances): macro-F1 {:.4}",
                st.horizon_s, st.n, st.macro_f1
            );
            write_class_table(&mut s, 9, &st.confusion, &st.per_class);
            write_confusion(&mut s, 9, &st.confusion);
        }
        s
    }
}

/// Writes the per-class table of [`Metrics::table`] (precision, recall, F1,
/// support; one row per class of `confusion`), the class column `w` wide.
/// The window-level and the intent-strength tables share it.
fn write_class_table(s: &mut String, w: usize, confusion: &Confusion, per_class: &PerClass) {
    use std::fmt::Write;
    let _ = writeln!(
        s,
        "{:<w$} {:>9} {:>9} {:>9} {:>8}",
        "class", "precision", "recall", "f1", "support"
    );
    for l in &confusion.labels {
        let c = &per_class[l];
        let _ = writeln!(
            s,
            "{:<w$} {:>9.4} {:>9.4} {:>9.4} {:>8}",
            l, c.precision, c.recall, c.f1, c.support
        );
    }
}

/// Writes a confusion matrix (rows: true, columns: predicted), the label
/// column `w` wide and each count column `w - 1` wide plus a space.
fn write_confusion(s: &mut String, w: usize, confusion: &Confusion) {
    use std::fmt::Write;
    let cw = w - 1;
    let _ = write!(s, "confusion (rows: true, columns: predicted)\n{:<w$}", "");
    for l in &confusion.labels {
        let _ = write!(s, " {l:>cw$}");
    }
    let _ = writeln!(s);
    for (l, row) in confusion.labels.iter().zip(&confusion.counts) {
        let _ = write!(s, "{l:<w$}");
        for c in row {
            let _ = write!(s, " {c:>cw$}");
        }
        let _ = writeln!(s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn confusion_and_f1_against_a_hand_count() {
        // classes: idle, g1, g2
        let t = [0, 0, 0, 1, 1, 1, 1, 2, 2, 2].map(|c| Label(c as u8));
        let p = [0, 0, 1, 1, 1, 2, 1, 2, 2, 1].map(|c| Label(c as u8));
        let c = Confusion::from_pairs(&t, &p, 3);
        assert_eq!(c.counts, vec![vec![2, 1, 0], vec![0, 3, 1], vec![0, 1, 2]]);
        assert_eq!(c.labels, vec!["idle", "g1", "g2"]);
        // g1: TP 3, FP 2 (one idle, one g2), FN 1 -> P 0.6, R 0.75, F1 2/3
        let g1 = c.class_scores(1);
        assert!((g1.precision - 0.6).abs() < 1e-12);
        assert!((g1.recall - 0.75).abs() < 1e-12);
        assert!((g1.f1 - 2.0 * 0.6 * 0.75 / 1.35).abs() < 1e-12);
        assert_eq!(g1.support, 4);
        // g2: TP 2, FP 1, FN 1 -> P = R = F1 = 2/3
        let g2 = c.class_scores(2);
        assert!((g2.f1 - 2.0 / 3.0).abs() < 1e-12);
        // idle: TP 2, FP 0, FN 1 -> P 1, R 2/3
        let id = c.class_scores(0);
        assert_eq!(id.precision, 1.0);
        assert!((c.macro_f1_goals() - (g1.f1 + g2.f1) / 2.0).abs() < 1e-12);
        assert!((c.accuracy() - 0.7).abs() < 1e-12);
    }

    #[test]
    fn empty_classes_score_zero() {
        let c = Confusion::from_pairs(&[Label(0)], &[Label(0)], 3);
        assert_eq!(c.class_scores(2).f1, 0.0);
        assert_eq!(c.class_scores(0).f1, 1.0);
    }

    #[test]
    fn majority_goal_ignores_idle() {
        let l = [0, 0, 0, 2, 2, 1].map(Label);
        assert_eq!(majority_goal(&l), Some(Label(2)));
        assert_eq!(majority_goal(&[Label(0)]), None);
    }
}
