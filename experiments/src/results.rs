//! The results of a set of experiment cells on plain data: what was run
//! ([`CellKey`]) and the metrics that the tables and figures need
//! ([`CellMetrics`], a subset of the recognizer's `Metrics` that keeps the
//! writers independent of the recognizer's types).

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Which labels a cell trains on and which it is scored against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LabelUse {
    /// Trained and scored on the pipeline's annotation (the paper's setting).
    Pipeline,
    /// Trained on the pipeline's annotation, scored against the simulator's true intent.
    PipelineVsTruth,
    /// Trained and scored on the simulator's true intent.
    Truth,
}

impl LabelUse {
    /// Short name used in tables.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            LabelUse::Pipeline => "pipeline",
            LabelUse::PipelineVsTruth => "pipeline_vs_truth",
            LabelUse::Truth => "truth",
        }
    }
}

/// One experiment cell.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct CellKey {
    /// Model name (`adaboost`, `svm`, `forest`, `mlp`, `baseline`).
    pub model: String,
    /// Feature set 1, 2 or 3.
    pub feature_set: u32,
    /// Window length, samples.
    pub window: usize,
    /// Reduction as on the command line (`none`, `pca:K`, `lda`, `lda:K`).
    pub reduce: String,
    /// Label use.
    pub labels: LabelUse,
}

impl CellKey {
    /// A cell with pipeline labels.
    #[must_use]
    pub fn new(model: &str, feature_set: u32, window: usize, reduce: &str) -> Self {
        CellKey {
            model: model.to_owned(),
            feature_set,
            window,
            reduce: reduce.to_owned(),
            labels: LabelUse::Pipeline,
        }
    }

    /// The same cell with another label use.
    #[must_use]
    pub fn labels(mut self, l: LabelUse) -> Self {
        self.labels = l;
        self
    }

    /// The paper's default cell for `model`: feature set 1, window 60, LDA.
    #[must_use]
    pub fn default_for(model: &str) -> Self {
        CellKey::new(model, 1, 60, "lda")
    }

    /// `adaboost fs1 w60 lda` (and the label use when not the pipeline's).
    #[must_use]
    pub fn describe(&self) -> String {
        let mut s = format!(
            "{} fs{} w{} {}",
            self.model, self.feature_set, self.window, self.reduce
        );
        if self.labels != LabelUse::Pipeline {
            s.push_str(&format!(" labels={}", self.labels.name()));
        }
        s
    }
}

/// Precision, recall, F1 and support of one class.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClassPrf {
    /// Precision.
    pub precision: f64,
    /// Recall.
    pub recall: f64,
    /// F1 score.
    pub f1: f64,
    /// Number of true windows of the class.
    pub support: u64,
}

/// The metrics of one cell that tables and figures use.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellMetrics {
    /// Macro-F1 of the goal classes.
    pub macro_f1_goals: f64,
    /// Class labels in matrix order (`idle`, `g1`, ...).
    pub labels: Vec<String>,
    /// Per class, in [`CellMetrics::labels`] order.
    pub per_class: Vec<ClassPrf>,
    /// Confusion counts, rows true, columns predicted.
    pub confusion: Vec<Vec<u64>>,
    /// Successful transition rate (`None` when not measured, e.g. baseline).
    pub transition_rate: Option<f64>,
    /// Negotiated-goal prediction rate on opposing instances.
    pub negotiated_goal: Option<f64>,
    /// Number of opposing instances the negotiated-goal rate was measured on.
    pub negotiated_n: u64,
    /// Mean transition delay, s.
    pub delay_s: Option<f64>,
    /// Training windows.
    pub n_train_windows: u64,
    /// Test windows.
    pub n_test_windows: u64,
}

impl CellMetrics {
    /// Scores of the class labelled `label`.
    #[must_use]
    pub fn class(&self, label: &str) -> Option<&ClassPrf> {
        self.labels
            .iter()
            .position(|l| l == label)
            .map(|i| &self.per_class[i])
    }

    /// Mean precision of the goal classes (the paper's table 5, row 1).
    #[must_use]
    pub fn avg_precision_goals(&self) -> f64 {
        let goals: Vec<f64> = self
            .labels
            .iter()
            .zip(&self.per_class)
            .filter(|(l, _)| l.as_str() != "idle")
            .map(|(_, c)| c.precision)
            .collect();
        if goals.is_empty() {
            0.0
        } else {
            goals.iter().sum::<f64>() / goals.len() as f64
        }
    }

    /// Metrics from a confusion matrix alone (rows true, columns
    /// predicted; class 0 is idle); used for the baseline.
    #[must_use]
    pub fn from_confusion(labels: Vec<String>, confusion: Vec<Vec<u64>>) -> Self {
        // Per-class arithmetic is the recognizer's, so the baseline is scored
        // exactly like the models.
        let conf = recognizer::eval::Confusion {
            labels: labels.clone(),
            counts: confusion.clone(),
        };
        let per_class: Vec<ClassPrf> = (0..labels.len())
            .map(|c| {
                let s = conf.class_scores(c);
                ClassPrf {
                    precision: s.precision,
                    recall: s.recall,
                    f1: s.f1,
                    support: s.support,
                }
            })
            .collect();
        let goal_f1: Vec<f64> = per_class.iter().skip(1).map(|c| c.f1).collect();
        let macro_f1_goals = if goal_f1.is_empty() {
            0.0
        } else {
            goal_f1.iter().sum::<f64>() / goal_f1.len() as f64
        };
        let total: u64 = confusion.iter().flatten().sum();
        CellMetrics {
            macro_f1_goals,
            labels,
            per_class,
            confusion,
            transition_rate: None,
            negotiated_goal: None,
            negotiated_n: 0,
            delay_s: None,
            n_train_windows: 0,
            n_test_windows: total,
        }
    }
}

/// One cell's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellResult {
    /// What was run.
    pub key: CellKey,
    /// What came out.
    pub metrics: CellMetrics,
    /// The recognizer's full metrics as JSON (the keys of `comanip evaluate --json`).
    pub full: serde_json::Value,
}

/// All results of a run, looked up by cell.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ResultSet {
    /// Results by cell.
    pub cells: BTreeMap<String, CellResult>,
}

impl ResultSet {
    /// Stores a result (replacing one for the same cell).
    pub fn insert(&mut self, r: CellResult) {
        self.cells.insert(r.key.describe(), r);
    }

    /// The result of a cell.
    #[must_use]
    pub fn get(&self, key: &CellKey) -> Option<&CellResult> {
        self.cells.get(&key.describe())
    }

    /// The metrics of a cell.
    #[must_use]
    pub fn metrics(&self, key: &CellKey) -> Option<&CellMetrics> {
        self.get(key).map(|r| &r.metrics)
    }

    /// Macro-F1 of a cell.
    #[must_use]
    pub fn f1(&self, key: &CellKey) -> Option<f64> {
        self.metrics(key).map(|m| m.macro_f1_goals)
    }

    /// The distinct models present, in the paper's order then others.
    #[must_use]
    pub fn models(&self) -> Vec<String> {
        let mut seen: Vec<String> = Vec::new();
        for m in crate::paper::MODELS {
            if self.cells.values().any(|r| r.key.model == m) {
                seen.push(m.to_owned());
            }
        }
        for r in self.cells.values() {
            if !seen.contains(&r.key.model) && r.key.model != "baseline" {
                seen.push(r.key.model.clone());
            }
        }
        seen
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_from_confusion_match_a_hand_count() {
        // idle: 8 right, 2 called g1; g1: 3 right, 1 g2; g2: 2 right, 2 g1.
        let m = CellMetrics::from_confusion(
            vec!["idle".into(), "g1".into(), "g2".into()],
            vec![vec![8, 2, 0], vec![0, 3, 1], vec![0, 2, 2]],
        );
        let g1 = m.class("g1").unwrap();
        assert!((g1.precision - 3.0 / 7.0).abs() < 1e-12);
        assert!((g1.recall - 0.75).abs() < 1e-12);
        let g2 = m.class("g2").unwrap();
        assert!((g2.precision - 2.0 / 3.0).abs() < 1e-12);
        assert!((g2.recall - 0.5).abs() < 1e-12);
        let f = |p: f64, r: f64| 2.0 * p * r / (p + r);
        let want = (f(3.0 / 7.0, 0.75) + f(2.0 / 3.0, 0.5)) / 2.0;
        assert!((m.macro_f1_goals - want).abs() < 1e-12);
        assert!((m.avg_precision_goals() - (3.0 / 7.0 + 2.0 / 3.0) / 2.0).abs() < 1e-12);
        assert_eq!(m.n_test_windows, 18);
    }

    #[test]
    fn result_set_looks_up_by_cell() {
        let mut rs = ResultSet::default();
        let m = CellMetrics::from_confusion(
            vec!["idle".into(), "g1".into()],
            vec![vec![1, 0], vec![0, 1]],
        );
        rs.insert(CellResult {
            key: CellKey::default_for("adaboost"),
            metrics: m,
            full: serde_json::Value::Null,
        });
        assert_eq!(rs.f1(&CellKey::default_for("adaboost")), Some(1.0));
        assert_eq!(rs.f1(&CellKey::default_for("svm")), None);
        assert_eq!(
            rs.f1(&CellKey::default_for("adaboost").labels(LabelUse::Truth)),
            None
        );
        assert_eq!(rs.models(), vec!["adaboost".to_owned()]);
    }
}
