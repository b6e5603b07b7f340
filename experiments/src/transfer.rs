//! The transfer experiment (issue 12): does a recognizer trained on the
//! default study recognize intent in a goal layout it has never seen?
//!
//! Trained once on the run's study (AdaBoost, window 60, LDA, the run's
//! seed): feature sets 1-3 and the layout-free set
//! ([`recognizer::FeatureSet::Relative`]). Each held-out layout
//! ([`scenarios::HELD_OUT`]: other spacings, 2, 4 and 5 goals, a rotated
//! start heading) is simulated with its own seed (so its people are not the
//! training study's) and split 85/15 with the run's seed; every model is
//! scored on the held-out layout's test interactions, beside a
//! feature-set-2 and a layout-free model trained on the held-out layout's
//! own training interactions (the *in-layout* reference). A model of sets
//! 1-3 on a layout of another goal count is refused by `evaluate`, and the
//! table says so. Nothing is tuned on the held-out layouts.
//!
//! The figure is written with [`crate::plot`]; the table with
//! [`crate::table`].

use crate::plot::{Figure, Legend, Panel, Series};
use crate::run::{self, Progress};
use crate::study::{self, LoadedStudy};
use crate::table::{Cell, Table};
use crate::{Error, Result};
use classifiers::{AnyModel, ModelParams};
use recognizer::eval::evaluate;
use recognizer::pipeline::{Pipeline, PipelineParams, Prepared};
use recognizer::Trial;
use serde::{Deserialize, Serialize};

/// The recognizers compared, in column order: the paper's sets 1-3 and the
/// layout-free one.
pub const RECOGNIZERS: [&str; 4] = ["fs1", "fs2", "fs3", "relative"];

/// The classifier of the experiment (the paper's best, window 60, LDA).
pub const MODEL: &str = "adaboost";

/// One layout's scores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransferRow {
    /// Layout (study) name.
    pub layout: String,
    /// Its description.
    pub description: String,
    /// Number of goals.
    pub n_goals: usize,
    /// Interactions simulated.
    pub n_trials: usize,
    /// Seed the layout was simulated with.
    pub seed: u64,
    /// Test interactions scored.
    pub n_test_trials: u64,
    /// Macro-F1 of the goal classes of each [`RECOGNIZERS`] model trained on
    /// the training study, `None` when `evaluate` refuses it (another goal
    /// count).
    pub trained_on_default: Vec<Option<f64>>,
    /// Why a model was refused, per [`RECOGNIZERS`] entry (empty when scored).
    pub refused: Vec<String>,
    /// Macro-F1 of a feature-set-2 model trained on this layout itself.
    pub fs2_in_layout: f64,
    /// Macro-F1 of a layout-free model trained on this layout itself.
    pub relative_in_layout: f64,
}

impl TransferRow {
    /// Layout-free (trained on the default study) minus feature set 2
    /// trained in the layout.
    #[must_use]
    pub fn gap(&self) -> Option<f64> {
        self.trained_on_default[3].map(|r| r - self.fs2_in_layout)
    }
}

/// The whole experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Transfer {
    /// The training study.
    pub trained_on: String,
    /// Its seed (the run's).
    pub seed: u64,
    /// The classifier.
    pub model: String,
    /// The first row is the training study itself (its own test split),
    /// then one row per held-out layout.
    pub rows: Vec<TransferRow>,
}

/// The held-out layouts, loaded; `interactions` caps each one's size (for
/// `reproduce --quick`).
pub fn held_out(interactions: Option<usize>) -> Result<Vec<LoadedStudy>> {
    scenarios::HELD_OUT
        .iter()
        .map(|(name, text)| {
            let mut s = scenarios::Study::from_toml(text, &format!("<built-in {name}.toml>"))
                .map_err(|e| Error::Invalid(e.to_string()))?;
            if let Some(n) = interactions {
                let n = n.min(s.interactions).max(s.dyads);
                s.set_param("interactions", n as f64)
                    .map_err(|e| Error::Invalid(e.to_string()))?;
            }
            Ok(LoadedStudy {
                name: (*name).to_owned(),
                study: s,
            })
        })
        .collect()
}

fn params_of(recognizer: &str) -> Result<PipelineParams> {
    let mut p = PipelineParams::default();
    p.features.set = recognizer
        .trim_start_matches("fs")
        .parse()
        .map_err(|e| Error::stage(format!("transfer {recognizer}"), e))?;
    Ok(p)
}

/// Trains one recognizer (AdaBoost, window 60, LDA) on `trials`.
pub fn train_one(
    trials: &[Trial],
    recognizer: &str,
    mp: &ModelParams,
    seed: u64,
) -> Result<Pipeline<AnyModel>> {
    let stage = format!("transfer: train {MODEL} {recognizer}");
    let params = params_of(recognizer)?;
    let kind = run::model_kind(MODEL)?;
    let (pipe, _) = recognizer::pipeline::train(trials, &params, seed, |ts, rng| {
        classifiers::fit(kind, mp, ts, rng)
            .map_err(|e| recognizer::Error::NotEnoughData(format!("fitting {kind}: {e}")))
    })
    .map_err(|e| Error::stage(&stage, e))?;
    Ok(pipe)
}

/// Macro-F1 of `pipe` on the test interactions of `trials` (split with
/// `pipe`'s seed); `Err(message)` when `evaluate` refuses the model.
fn score(pipe: &Pipeline<AnyModel>, trials: &[Trial]) -> Result<std::result::Result<f64, String>> {
    let prep = Prepared::new(trials, &pipe.params, pipe.seed)
        .map_err(|e| Error::stage("transfer: annotate", e))?;
    match evaluate(pipe, trials, &prep) {
        Ok(m) => Ok(Ok(m.macro_f1_goals)),
        Err(e @ recognizer::Error::ModelMismatch(_)) => Ok(Err(e.to_string())),
        Err(e) => Err(Error::stage("transfer: evaluate", e)),
    }
}

fn n_test(trials: &[Trial], seed: u64) -> u64 {
    let p = PipelineParams::default();
    recognizer::pipeline::split_trials(trials, p.evaluation.test_fraction, seed)
        .iter()
        .filter(|&&t| t)
        .count() as u64
}

/// Runs the experiment: `trials` are the training study's (already
/// simulated). Returns the experiment and the models of [`RECOGNIZERS`]
/// trained on `trials`.
pub fn run_transfer(
    train_name: &str,
    trials: &[Trial],
    layouts: &[LoadedStudy],
    mp: &ModelParams,
    seed: u64,
    progress: &Progress,
) -> Result<(Transfer, Vec<Pipeline<AnyModel>>)> {
    progress.say(format!(
        "transfer: training {MODEL} fs1-3 and relative on `{train_name}`"
    ));
    let models: Vec<Pipeline<AnyModel>> = RECOGNIZERS
        .iter()
        .map(|r| train_one(trials, r, mp, seed))
        .collect::<Result<_>>()?;
    let mut rows = Vec::new();
    let own = |name: &str,
               description: &str,
               data: &[Trial],
               layout_seed: u64,
               in_layout: [f64; 2]|
     -> Result<TransferRow> {
        let mut trained_on_default = Vec::new();
        let mut refused = Vec::new();
        for m in &models {
            match score(m, data)? {
                Ok(f1) => {
                    trained_on_default.push(Some(f1));
                    refused.push(String::new());
                }
                Err(why) => {
                    trained_on_default.push(None);
                    refused.push(why);
                }
            }
        }
        Ok(TransferRow {
            layout: name.to_owned(),
            description: description.to_owned(),
            n_goals: data.first().map_or(0, |t| t.recording.n_goals()),
            n_trials: data.len(),
            seed: layout_seed,
            n_test_trials: n_test(data, seed),
            trained_on_default,
            refused,
            fs2_in_layout: in_layout[0],
            relative_in_layout: in_layout[1],
        })
    };
    // The training study itself: its in-layout models are the trained ones.
    let in_default = [
        score(&models[1], trials)?.map_err(|m| Error::stage("transfer", m))?,
        score(&models[3], trials)?.map_err(|m| Error::stage("transfer", m))?,
    ];
    rows.push(own(
        train_name,
        "the training study (its own test interactions)",
        trials,
        seed,
        in_default,
    )?);
    for layout in layouts {
        progress.say(format!(
            "transfer: simulating `{}` ({} interactions, seed {})",
            layout.name,
            layout.n_trials(),
            layout.seed()
        ));
        let data = study::simulate(layout, layout.seed(), &progress.silenced())?;
        let fs2 = train_one(&data, "fs2", mp, seed)?;
        let rel = train_one(&data, "relative", mp, seed)?;
        let in_layout = [
            score(&fs2, &data)?.map_err(|m| Error::stage("transfer", m))?,
            score(&rel, &data)?.map_err(|m| Error::stage("transfer", m))?,
        ];
        let row = own(
            &layout.name,
            &layout.study.description,
            &data,
            layout.seed(),
            in_layout,
        )?;
        progress.say(format!(
            "transfer: `{}`: relative {} (fs2 in layout {:.4})",
            row.layout,
            row.trained_on_default[3].map_or("refused".to_owned(), |v| format!("{v:.4}")),
            row.fs2_in_layout
        ));
        rows.push(row);
    }
    Ok((
        Transfer {
            trained_on: train_name.to_owned(),
            seed,
            model: MODEL.to_owned(),
            rows,
        },
        models,
    ))
}

impl Transfer {
    /// The table: one row per layout; macro-F1 of the goal classes.
    #[must_use]
    pub fn table(&self) -> Table {
        let mut cols: Vec<String> = vec!["goals".into()];
        cols.extend(
            RECOGNIZERS
                .iter()
                .map(|r| format!("{r} trained on {}", self.trained_on)),
        );
        cols.push("fs2 in layout".into());
        cols.push("relative in layout".into());
        cols.push("relative - fs2 in layout".into());
        let mut t = Table::new(
            "transfer",
            format!(
                "Transfer to held-out layouts: macro-F1 of the goal classes ({MODEL}, window 60, LDA; trained on `{}`, seed {})",
                self.trained_on, self.seed
            ),
            "layout",
            cols,
        );
        for r in &self.rows {
            let mut cells = vec![Cell::Num(r.n_goals as f64)];
            for v in &r.trained_on_default {
                cells.push(v.map_or_else(|| Cell::Text("refused".into()), Cell::Num));
            }
            cells.push(Cell::Num(r.fs2_in_layout));
            cells.push(Cell::Num(r.relative_in_layout));
            cells.push(r.gap().into());
            t.push(r.layout.clone(), cells);
        }
        t
    }

    /// The figure: macro-F1 per layout (x = layout number in table order).
    #[must_use]
    pub fn figure(&self) -> Figure {
        let names: Vec<String> = self
            .rows
            .iter()
            .enumerate()
            .map(|(i, r)| format!("{i} {}", r.layout))
            .collect();
        let mut p = Panel::new(
            format!("trained on {}", self.trained_on),
            format!("layout: {}", names.join(", ")),
            "macro-F1 (goals)",
        )
        .legend(Legend::LowerLeft)
        .y_range(0.0, 1.0);
        for (c, name) in RECOGNIZERS.iter().enumerate() {
            let pts: Vec<(f64, f64)> = self
                .rows
                .iter()
                .enumerate()
                .filter_map(|(i, r)| r.trained_on_default[c].map(|v| (i as f64, v)))
                .collect();
            p = p.series(
                Series::new(format!("{name} trained on {}", self.trained_on), pts, c)
                    .with_markers(),
            );
        }
        let pts: Vec<(f64, f64)> = self
            .rows
            .iter()
            .enumerate()
            .map(|(i, r)| (i as f64, r.fs2_in_layout))
            .collect();
        p = p.series(Series::new("fs2 trained in the layout", pts, 4).with_markers());
        Figure::grid(
            "Transfer of the recognizer to held-out goal layouts",
            1,
            1,
            vec![p],
        )
        .size(1100, 520)
    }

    /// The Markdown section of `results/README.md`.
    #[must_use]
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        s.push_str(&self.table().to_markdown(None));
        s.push('\n');
        for r in &self.rows {
            s.push_str(&format!(
                "- `{}`: {} ({} interactions, seed {}, {} test interactions)\n",
                r.layout, r.description, r.n_trials, r.seed, r.n_test_trials
            ));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(name: &str, rel: Option<f64>, fs2: f64) -> TransferRow {
        TransferRow {
            layout: name.into(),
            description: String::new(),
            n_goals: 3,
            n_trials: 10,
            seed: 1,
            n_test_trials: 2,
            trained_on_default: vec![Some(0.7), None, Some(0.6), rel],
            refused: vec![String::new(), "no".into(), String::new(), String::new()],
            fs2_in_layout: fs2,
            relative_in_layout: 0.7,
        }
    }

    #[test]
    fn table_marks_refused_models_and_the_gap() {
        let t = Transfer {
            trained_on: "icmi23".into(),
            seed: 3,
            model: MODEL.into(),
            rows: vec![row("a", Some(0.72), 0.75), row("b", None, 0.7)],
        };
        let tab = t.table();
        assert_eq!(
            tab.get("a", "fs2 trained on icmi23"),
            Some(&Cell::Text("refused".into()))
        );
        let gap = tab.value("a", "relative - fs2 in layout").unwrap();
        assert!((gap + 0.03).abs() < 1e-12, "{gap}");
        assert_eq!(
            tab.get("b", "relative - fs2 in layout"),
            Some(&Cell::Missing)
        );
        assert_eq!(t.figure().panels[0].series[3].points.len(), 1);
    }

    #[test]
    fn held_out_layouts_load_and_cap() {
        let all = held_out(Some(40)).unwrap();
        assert_eq!(all.len(), scenarios::HELD_OUT.len());
        assert!(all.iter().all(|l| l.n_trials() == 40));
        let counts: Vec<usize> = all
            .iter()
            .map(|l| l.study.trial_specs(Some(1))[0].goals.len())
            .collect();
        for n in [2, 3, 4, 5] {
            assert!(counts.contains(&n), "{counts:?}");
        }
    }
}
