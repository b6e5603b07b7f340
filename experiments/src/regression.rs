//! The recognizer's regression reference (`results/reference.json`): per
//! study (e.g. `quick`, `icmi23`) and seed, per model, feature set, window
//! and reduction, the metrics with the keys of `comanip evaluate --json`.
//! The CI test re-runs the quick study and compares.

use crate::results::{LabelUse, ResultSet};
use crate::{io, Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Version of the reference file format.
pub const REFERENCE_VERSION: u32 = 1;

/// How far below the reference a metric may fall before the CI test fails.
pub const TOLERANCE: f64 = 0.03;

/// One cell of the reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceCell {
    /// Model name.
    pub model: String,
    /// Feature set.
    pub feature_set: u32,
    /// Window, samples.
    pub window: usize,
    /// Reduction.
    pub reduce: String,
    /// The recognizer's metrics (`comanip evaluate --json` keys).
    pub metrics: serde_json::Value,
}

/// The reference of one study run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyReference {
    /// Seed of the run.
    pub seed: u64,
    /// Number of interactions.
    pub n_trials: usize,
    /// The cells (pipeline labels only).
    pub cells: Vec<ReferenceCell>,
}

/// The whole reference file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// [`REFERENCE_VERSION`].
    pub format_version: u32,
    /// Per study name.
    pub studies: BTreeMap<String, StudyReference>,
}

impl Default for Reference {
    fn default() -> Self {
        Reference {
            format_version: REFERENCE_VERSION,
            studies: BTreeMap::new(),
        }
    }
}

impl Reference {
    /// Reads a reference file; a missing file is an error naming it.
    pub fn load(path: &Path) -> Result<Reference> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let r: Reference = serde_json::from_str(&text).map_err(|e| {
            Error::format(
                path.to_owned(),
                format!("line {}, column {}: {e}", e.line(), e.column()),
            )
        })?;
        if r.format_version != REFERENCE_VERSION {
            return Err(Error::format(
                path.to_owned(),
                format!(
                    "format_version {} is not supported (expected {REFERENCE_VERSION})",
                    r.format_version
                ),
            ));
        }
        Ok(r)
    }

    /// Reads `path` if it exists, else an empty reference.
    pub fn load_or_default(path: &Path) -> Result<Reference> {
        if path.exists() {
            Reference::load(path)
        } else {
            Ok(Reference::default())
        }
    }

    /// Replaces the section of `study` with the pipeline-label cells of `rs`.
    pub fn set_study(&mut self, study: &str, seed: u64, n_trials: usize, rs: &ResultSet) {
        let cells = rs
            .cells
            .values()
            .filter(|r| r.key.labels == LabelUse::Pipeline && r.key.model != "baseline")
            .map(|r| ReferenceCell {
                model: r.key.model.clone(),
                feature_set: r.key.feature_set,
                window: r.key.window,
                reduce: r.key.reduce.clone(),
                metrics: r.full.clone(),
            })
            .collect();
        self.studies.insert(
            study.to_owned(),
            StudyReference {
                seed,
                n_trials,
                cells,
            },
        );
    }

    /// Writes the file atomically.
    pub fn save(&self, path: &Path) -> Result<()> {
        io::write_json(path, self)
    }

    /// The cell of `study` for (model, feature set, window, reduce).
    #[must_use]
    pub fn cell(
        &self,
        study: &str,
        model: &str,
        fs: u32,
        window: usize,
        reduce: &str,
    ) -> Option<&ReferenceCell> {
        self.studies.get(study)?.cells.iter().find(|c| {
            c.model == model && c.feature_set == fs && c.window == window && c.reduce == reduce
        })
    }
}

/// A metric read from `comanip evaluate --json` output: `macro_f1_goals`
/// (a number) or `transition_rate` / `negotiated_goal` (a `{rate, hits,
/// total}` object or a bare number).
#[must_use]
pub fn metric(metrics: &serde_json::Value, key: &str) -> Option<f64> {
    let v = metrics.get(key)?;
    v.as_f64()
        .or_else(|| v.get("rate").and_then(serde_json::Value::as_f64))
}

/// One regression check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// The metric key.
    pub key: String,
    /// Reference value.
    pub reference: f64,
    /// Current value.
    pub current: f64,
    /// `current >= reference - tolerance`.
    pub ok: bool,
}

/// Compares `current` metrics with a reference cell on `keys`; a key missing
/// on either side is an error.
pub fn compare(
    reference: &ReferenceCell,
    current: &serde_json::Value,
    keys: &[&str],
    tolerance: f64,
) -> Result<Vec<Check>> {
    keys.iter()
        .map(|&k| {
            let r = metric(&reference.metrics, k)
                .ok_or_else(|| Error::Invalid(format!("reference cell has no metric `{k}`")))?;
            let c = metric(current, k)
                .ok_or_else(|| Error::Invalid(format!("current metrics have no `{k}`")))?;
            Ok(Check {
                key: k.to_owned(),
                reference: r,
                current: c,
                ok: c >= r - tolerance,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn cell(f1: f64, tr: f64) -> ReferenceCell {
        ReferenceCell {
            model: "adaboost".into(),
            feature_set: 1,
            window: 60,
            reduce: "lda".into(),
            metrics: json!({"macro_f1_goals": f1, "transition_rate": {"rate": tr, "hits": 9, "total": 10}}),
        }
    }

    #[test]
    fn compare_fails_only_beyond_the_tolerance() {
        let r = cell(0.80, 0.90);
        let ok = compare(
            &r,
            &json!({"macro_f1_goals": 0.771, "transition_rate": {"rate": 0.95}}),
            &["macro_f1_goals", "transition_rate"],
            0.03,
        )
        .unwrap();
        assert!(ok.iter().all(|c| c.ok));
        let bad = compare(
            &r,
            &json!({"macro_f1_goals": 0.769, "transition_rate": 0.90}),
            &["macro_f1_goals", "transition_rate"],
            0.03,
        )
        .unwrap();
        assert!(!bad[0].ok);
        assert!(bad[1].ok);
        assert!(compare(&r, &json!({}), &["macro_f1_goals"], 0.03).is_err());
    }

    #[test]
    fn reference_round_trips_and_refuses_other_versions() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("reference.json");
        let mut r = Reference::default();
        r.studies.insert(
            "quick".into(),
            StudyReference {
                seed: 1,
                n_trials: 60,
                cells: vec![cell(0.8, 0.9)],
            },
        );
        r.save(&p).unwrap();
        let back = Reference::load(&p).unwrap();
        assert_eq!(back, r);
        assert!(back.cell("quick", "adaboost", 1, 60, "lda").is_some());
        assert!(back.cell("quick", "svm", 1, 60, "lda").is_none());
        std::fs::write(&p, r#"{"format_version": 9, "studies": {}}"#).unwrap();
        let e = Reference::load(&p).unwrap_err().to_string();
        assert!(e.contains("format_version 9"), "{e}");
        std::fs::write(&p, "{").unwrap();
        let e = Reference::load(&p).unwrap_err().to_string();
        assert!(e.contains("reference.json") && e.contains("line 1"), "{e}");
    }
}
