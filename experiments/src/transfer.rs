//! The transfer experiment (issue 12): does a recognizer trained on the
//! default study recognize intent in a goal layout it has never seen?
//!
//! Trained once per classifier of [`MODELS`] on the run's study (window 60,
//! the run's seed; LDA for sets 1-3, no reduction for the layout-free set:
//! [`recognizer::reduce::ReduceSpec::default_for`]): feature sets 1-3 and the
//! layout-free set ([`recognizer::FeatureSet::Relative`]). Two classifiers,
//! because the layout-free scorer is one shared model over (window,
//! candidate) rows and its need of feature interactions differs from a
//! per-layout model's: AdaBoost's stumps add one feature at a time, the
//! forest's trees combine them (measured, session 8: relative trained on the
//! default study, four-goal layout 0.686 with AdaBoost, 0.710 with the
//! forest; feature set 2 in the layout 0.768 and 0.743). Each comparison is
//! within one classifier. Each held-out layout
//! ([`scenarios::HELD_OUT`]: other spacings, 2, 4 and 5 goals, a rotated
//! start heading) is simulated with its own seed (so its people are not the
//! training study's) and split 85/15 with the run's seed; every model is
//! scored on the held-out layout's test interactions, beside a
//! feature-set-2 and a layout-free model trained on the held-out layout's
//! own training interactions (the *in-layout* reference). A model of sets
//! 1-3 on a layout of another goal count is refused by `evaluate`, and the
//! table says so. Nothing is tuned on the held-out layouts.
//!
//! # Repeated splits
//!
//! Issue 12's bounds (relative within 0.03 of feature set 2 on the training
//! study, within 0.05 on each held-out layout) are judged on the gap's mean
//! over `repeats` split seeds (`seed`, `seed + 1`, ...; each seed draws the
//! split, the window sampling and the fit of both models of a pair, which
//! are scored on the same test interactions). One split cannot decide them:
//! measured with the CLI on the default study (forest, window 60,
//! `comanip train --seed S` then `evaluate`, seeds 2023 and 1-8), the gap
//! on the training study ranged from -0.057 to +0.017 (mean -0.019,
//! standard deviation 0.024, n = 9); AdaBoost's from -0.072 (seed 2023) to
//! -0.004 (seeds 1-5: mean -0.019, standard deviation 0.012). In
//! `reproduce` (split seeds 2023-2027, the agents of session 19) the
//! forest's are -0.038, +0.040, -0.003, +0.031, +0.016 and AdaBoost's
//! -0.056, -0.019, -0.016, -0.020, -0.002 (`results/transfer_raw.json`). A
//! single split's standard deviation is as large as the bound. The table
//! keeps the run seed's single-split columns and adds the mean gap and its
//! standard error. Only feature set 2 and the layout-free model are
//! refitted per repeat (sets 1 and 3 are not in the bounds). Single runs of
//! the full `reproduce` on a 2-core machine: the five splits took the
//! transfer section from 118 s to 218 s (session 18); annotating each
//! dataset once (`Annotated`) took it from 235 s to 195 s (session 19,
//! on the data of that session).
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

/// The paper's best classifier (the first of [`MODELS`]; the intent-strength
/// experiment uses it too).
pub const MODEL: &str = "adaboost";

/// The classifiers of the experiment, each compared with itself.
pub const MODELS: [&str; 2] = [MODEL, "forest"];

/// One layout's scores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransferRow {
    /// Classifier of every model of this row.
    pub model: String,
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
    /// Layout-free (trained on the training study) minus feature set 2
    /// trained in the layout, one per split seed of
    /// [`Transfer::split_seeds`] (the first is the run seed's [`Self::gap`]).
    pub gaps: Vec<f64>,
}

impl TransferRow {
    /// Layout-free (trained on the default study) minus feature set 2
    /// trained in the layout.
    #[must_use]
    pub fn gap(&self) -> Option<f64> {
        self.trained_on_default[3].map(|r| r - self.fs2_in_layout)
    }

    /// Mean and standard error of [`Self::gaps`] (`None` without gaps; the
    /// error is 0 for one).
    #[must_use]
    pub fn mean_gap(&self) -> Option<(f64, f64)> {
        let n = self.gaps.len();
        if n == 0 {
            return None;
        }
        let mean = self.gaps.iter().sum::<f64>() / n as f64;
        let se = if n > 1 {
            let var = self.gaps.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            (var / n as f64).sqrt()
        } else {
            0.0
        };
        Some((mean, se))
    }
}

/// The whole experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Transfer {
    /// The training study.
    pub trained_on: String,
    /// Its seed (the run's).
    pub seed: u64,
    /// Split seeds of the repeated gaps (`seed`, `seed + 1`, ...).
    pub split_seeds: Vec<u64>,
    /// The classifiers ([`MODELS`]).
    pub models: Vec<String>,
    /// Per classifier: the training study itself (its own test split),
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
    p.reduce = recognizer::reduce::ReduceSpec::default_for(p.features.set);
    Ok(p)
}

/// One dataset of the transfer, annotated once: every fit and score on it
/// splits these annotations with its own seed ([`Prepared::resplit`])
/// instead of annotating the trials again (the annotation depends on
/// neither the feature set nor the seed; with 5 split seeds the transfer
/// annotated each dataset 40 to 50 times).
struct Annotated<'a> {
    trials: &'a [Trial],
    prep: Prepared,
}

impl<'a> Annotated<'a> {
    fn new(trials: &'a [Trial], seed: u64) -> Result<Self> {
        let prep = Prepared::new(trials, &PipelineParams::default(), seed)
            .map_err(|e| Error::stage("transfer: annotate", e))?;
        Ok(Annotated { trials, prep })
    }

    /// `trials` with annotations made elsewhere (`prepared`, with the
    /// default parameters), split at `seed`.
    fn from_prepared(trials: &'a [Trial], prepared: &Prepared, seed: u64) -> Result<Self> {
        let prep = prepared
            .resplit(trials, &PipelineParams::default(), seed)
            .map_err(|e| Error::stage("transfer: split", e))?;
        Ok(Annotated { trials, prep })
    }

    /// The split of split seed `seed`, for a recognizer with `params`.
    fn split(&self, params: &PipelineParams, seed: u64) -> Result<Prepared> {
        self.prep
            .resplit(self.trials, params, seed)
            .map_err(|e| Error::stage("transfer: split", e))
    }
}

/// Trains one recognizer (classifier `model`, window 60, the set's default
/// reduction) on `data`'s training interactions of split seed `seed`.
fn train_one(
    data: &Annotated<'_>,
    model: &str,
    recognizer: &str,
    mp: &ModelParams,
    seed: u64,
) -> Result<Pipeline<AnyModel>> {
    let stage = format!("transfer: train {model} {recognizer}");
    let params = params_of(recognizer)?;
    let kind = run::model_kind(model)?;
    let prep = data.split(&params, seed)?;
    recognizer::pipeline::train_prepared(data.trials, &prep, &params, |ts, rng| {
        classifiers::fit(kind, mp, ts, rng)
            .map_err(|e| recognizer::Error::NotEnoughData(format!("fitting {kind}: {e}")))
    })
    .map_err(|e| Error::stage(&stage, e))
}

/// Macro-F1 of `pipe` on the test interactions of `data` (split with
/// `pipe`'s seed); `Err(message)` when `evaluate` refuses the model.
fn score(
    pipe: &Pipeline<AnyModel>,
    data: &Annotated<'_>,
) -> Result<std::result::Result<f64, String>> {
    let prep = data.split(&pipe.params, pipe.seed)?;
    match evaluate(pipe, data.trials, &prep) {
        Ok(m) => Ok(Ok(m.macro_f1_goals)),
        Err(e @ recognizer::Error::ModelMismatch(_)) => Ok(Err(e.to_string())),
        Err(e) => Err(Error::stage("transfer: evaluate", e)),
    }
}

/// [`score`] of a model that must be accepted (trained on `data`'s own
/// layout, or layout-free).
fn score_accepted(pipe: &Pipeline<AnyModel>, data: &Annotated<'_>) -> Result<f64> {
    score(pipe, data)?.map_err(|m| Error::stage("transfer", m))
}

/// Layout-free minus feature set 2, both scored on `data`.
fn gap_on(rel: &Pipeline<AnyModel>, fs2: &Pipeline<AnyModel>, data: &Annotated<'_>) -> Result<f64> {
    Ok(score_accepted(rel, data)? - score_accepted(fs2, data)?)
}

/// Feature set 2 and the layout-free model trained on `trials` with split
/// seed `s`, and the gap between them on `trials`' own test interactions.
fn repeat_on_training_study(
    data: &Annotated<'_>,
    model: &str,
    mp: &ModelParams,
    s: u64,
) -> Result<(Pipeline<AnyModel>, f64)> {
    let fs2 = train_one(data, model, "fs2", mp, s)?;
    let rel = train_one(data, model, "relative", mp, s)?;
    let gap = gap_on(&rel, &fs2, data)?;
    Ok((rel, gap))
}

/// Runs the experiment: `trials` are the training study's (already
/// simulated), `prepared` their annotation with the default parameters
/// (the cells', reused instead of annotated again; other trials or
/// settings are refused by [`Prepared::resplit`]); the gaps are measured
/// over `repeats` split seeds (at least one; see the module doc). Returns
/// the experiment and the models of [`RECOGNIZERS`] trained on `trials`
/// with the first classifier of [`MODELS`] and the run seed.
#[allow(clippy::too_many_arguments)]
pub fn run_transfer(
    train_name: &str,
    trials: &[Trial],
    prepared: &Prepared,
    layouts: &[LoadedStudy],
    mp: &ModelParams,
    seed: u64,
    repeats: usize,
    progress: &Progress,
) -> Result<(Transfer, Vec<Pipeline<AnyModel>>)> {
    if repeats == 0 {
        return Err(Error::Invalid(
            "the transfer needs at least one split (repeats = 0)".into(),
        ));
    }
    let split_seeds: Vec<u64> = (0..repeats as u64).map(|j| seed.wrapping_add(j)).collect();
    let mut trained: Vec<Vec<Pipeline<AnyModel>>> = Vec::new();
    // Per classifier: the layout-free model of every later split seed, and
    // the training study's own gaps (the run seed's first).
    let mut later: Vec<Vec<Pipeline<AnyModel>>> = Vec::new();
    let mut own_gaps: Vec<Vec<f64>> = Vec::new();
    let own_data = Annotated::from_prepared(trials, prepared, seed)?;
    for model in MODELS {
        progress.say(format!(
            "transfer: training {model} fs1-3 and relative on `{train_name}`"
        ));
        trained.push(
            RECOGNIZERS
                .iter()
                .map(|r| train_one(&own_data, model, r, mp, seed))
                .collect::<Result<_>>()?,
        );
        let mut rels = Vec::new();
        let mut gaps = Vec::new();
        for &s in &split_seeds[1..] {
            progress.say(format!(
                "transfer: training {model} fs2 and relative on `{train_name}`, split seed {s}"
            ));
            let (rel, gap) = repeat_on_training_study(&own_data, model, mp, s)?;
            rels.push(rel);
            gaps.push(gap);
        }
        later.push(rels);
        own_gaps.push(gaps);
    }
    let own = |model: &str,
               models: &[Pipeline<AnyModel>],
               name: &str,
               description: &str,
               data: &Annotated<'_>,
               layout_seed: u64,
               in_layout: [f64; 2],
               later_gaps: &[f64]|
     -> Result<TransferRow> {
        let mut trained_on_default = Vec::new();
        let mut refused = Vec::new();
        for m in models {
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
        // No gaps when the layout-free model was refused (it never is).
        let gaps = trained_on_default[3]
            .map(|r| {
                std::iter::once(r - in_layout[0])
                    .chain(later_gaps.iter().copied())
                    .collect()
            })
            .unwrap_or_default();
        Ok(TransferRow {
            model: model.to_owned(),
            layout: name.to_owned(),
            description: description.to_owned(),
            n_goals: data.trials.first().map_or(0, |t| t.recording.n_goals()),
            n_trials: data.trials.len(),
            seed: layout_seed,
            n_test_trials: data.prep.n_test() as u64,
            trained_on_default,
            refused,
            fs2_in_layout: in_layout[0],
            relative_in_layout: in_layout[1],
            gaps,
        })
    };
    // Rows per classifier, in [`MODELS`] order, each starting with the
    // training study itself (its in-layout models are the trained ones).
    let mut per_model: Vec<Vec<TransferRow>> = Vec::new();
    for ((model, models), gaps) in MODELS.iter().zip(&trained).zip(&own_gaps) {
        let in_default = [
            score_accepted(&models[1], &own_data)?,
            score_accepted(&models[3], &own_data)?,
        ];
        per_model.push(vec![own(
            model,
            models,
            train_name,
            "the training study (its own test interactions)",
            &own_data,
            seed,
            in_default,
            gaps,
        )?]);
    }
    for layout in layouts {
        progress.say(format!(
            "transfer: simulating `{}` ({} interactions, seed {})",
            layout.name,
            layout.n_trials(),
            layout.seed()
        ));
        let simulated = study::simulate(layout, layout.seed(), &progress.silenced())?;
        let data = Annotated::new(&simulated, seed)?;
        for (((model, models), rels), rows) in
            MODELS.iter().zip(&trained).zip(&later).zip(&mut per_model)
        {
            let fs2 = train_one(&data, model, "fs2", mp, seed)?;
            let rel = train_one(&data, model, "relative", mp, seed)?;
            let in_layout = [score_accepted(&fs2, &data)?, score_accepted(&rel, &data)?];
            let mut later_gaps = Vec::new();
            for (rel_s, &s) in rels.iter().zip(&split_seeds[1..]) {
                let fs2_s = train_one(&data, model, "fs2", mp, s)?;
                later_gaps.push(gap_on(rel_s, &fs2_s, &data)?);
            }
            let row = own(
                model,
                models,
                &layout.name,
                &layout.study.description,
                &data,
                layout.seed(),
                in_layout,
                &later_gaps,
            )?;
            progress.say(format!(
                "transfer: `{}` ({model}): relative {} (fs2 in layout {:.4}); gap over {} splits {}",
                row.layout,
                row.trained_on_default[3].map_or("refused".to_owned(), |v| format!("{v:.4}")),
                row.fs2_in_layout,
                row.gaps.len(),
                row.mean_gap()
                    .map_or("–".to_owned(), |(m, se)| format!("{m:+.4} ± {se:.4}"))
            ));
            rows.push(row);
        }
    }
    let first = trained.into_iter().next().unwrap_or_default();
    Ok((
        Transfer {
            trained_on: train_name.to_owned(),
            seed,
            split_seeds,
            models: MODELS.iter().map(|m| (*m).to_owned()).collect(),
            rows: per_model.into_iter().flatten().collect(),
        },
        first,
    ))
}

impl Transfer {
    /// The table: one row per (layout, classifier); macro-F1 of the goal
    /// classes.
    #[must_use]
    pub fn table(&self) -> Table {
        let mut cols: Vec<String> = vec!["model".into(), "goals".into()];
        cols.extend(
            RECOGNIZERS
                .iter()
                .map(|r| format!("{r} trained on {}", self.trained_on)),
        );
        cols.push("fs2 in layout".into());
        cols.push("relative in layout".into());
        cols.push("relative - fs2 in layout".into());
        cols.push(format!("mean of {} splits", self.split_seeds.len()));
        cols.push("s.e.".into());
        let mut t = Table::new(
            "transfer",
            format!(
                "Transfer to held-out layouts: macro-F1 of the goal classes ({}, window 60, LDA for sets 1-3, no reduction for relative; trained on `{}`, seed {})",
                self.models.join(" and "),
                self.trained_on,
                self.seed
            ),
            "layout",
            cols,
        );
        for r in &self.rows {
            let mut cells = vec![Cell::Text(r.model.clone()), Cell::from(r.n_goals)];
            for v in &r.trained_on_default {
                cells.push(v.map_or_else(|| Cell::Text("refused".into()), Cell::Num));
            }
            cells.push(Cell::Num(r.fs2_in_layout));
            cells.push(Cell::Num(r.relative_in_layout));
            cells.push(r.gap().into());
            let mean = r.mean_gap();
            cells.push(mean.map(|m| m.0).into());
            cells.push(mean.map(|m| m.1).into());
            t.push(format!("{} {}", r.layout, r.model), cells);
        }
        t
    }

    /// The rows of one classifier, in layout order.
    fn rows_of<'a>(&'a self, model: &'a str) -> impl Iterator<Item = &'a TransferRow> + 'a {
        self.rows.iter().filter(move |r| r.model == model)
    }

    /// Issue 12's bounds, per classifier: the layout-free model trained on
    /// the training study within 0.03 of feature set 2 on that study and
    /// within 0.05 of feature set 2 trained in each held-out layout, on the
    /// mean gap over the split seeds (`mean = true`) or the run seed's
    /// split alone. `(model, worst held-out gap, own-study gap, met)`.
    #[must_use]
    pub fn bounds(&self, mean: bool) -> Vec<(String, f64, f64, bool)> {
        let gap = |r: &TransferRow| {
            if mean {
                r.mean_gap().map(|m| m.0)
            } else {
                r.gap()
            }
        };
        self.models
            .iter()
            .map(|m| {
                let mut rows = self.rows_of(m);
                let own = rows.next().and_then(gap).unwrap_or(f64::NAN);
                let worst = rows.filter_map(gap).fold(f64::INFINITY, f64::min);
                let met = own >= -0.03 && worst >= -0.05;
                (m.clone(), worst, own, met)
            })
            .collect()
    }

    /// The figure: macro-F1 per layout (x = layout number in table order),
    /// one panel per classifier.
    #[must_use]
    pub fn figure(&self) -> Figure {
        let panels: Vec<Panel> = self
            .models
            .iter()
            .map(|m| {
                let rows: Vec<&TransferRow> = self.rows_of(m).collect();
                let names: Vec<String> = rows
                    .iter()
                    .enumerate()
                    .map(|(i, r)| format!("{i} {}", r.layout))
                    .collect();
                let mut p = Panel::new(
                    format!("{m}, trained on {}", self.trained_on),
                    format!("layout: {}", names.join(", ")),
                    "macro-F1 (goals)",
                )
                .legend(Legend::LowerLeft)
                .y_range(0.0, 1.0);
                for (c, name) in RECOGNIZERS.iter().enumerate() {
                    // A refused model is a gap in its line.
                    let pts: Vec<(f64, f64)> = rows
                        .iter()
                        .enumerate()
                        .map(|(i, r)| (i as f64, r.trained_on_default[c].unwrap_or(f64::NAN)))
                        .collect();
                    p = p.series(
                        Series::new(format!("{name} trained on {}", self.trained_on), pts, c)
                            .with_markers(),
                    );
                }
                let pts: Vec<(f64, f64)> = rows
                    .iter()
                    .enumerate()
                    .map(|(i, r)| (i as f64, r.fs2_in_layout))
                    .collect();
                p.series(Series::new("fs2 trained in the layout", pts, 4).with_markers())
            })
            .collect();
        let n = panels.len().max(1);
        Figure::grid(
            "Transfer of the recognizer to held-out goal layouts",
            n,
            1,
            panels,
        )
        .size(1100, 420 * n as u32)
    }

    /// The Markdown section of `results/README.md`.
    #[must_use]
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        s.push_str(&self.table().to_markdown(None));
        s.push('\n');
        let seeds = match self.split_seeds.as_slice() {
            [] => String::new(),
            [one] => format!("split seed {one}"),
            [first, .., last] => format!("split seeds {first}-{last}"),
        };
        for ((m, worst, own, met), (_, worst1, own1, met1)) in
            self.bounds(true).into_iter().zip(self.bounds(false))
        {
            s.push_str(&format!(
                "- {m}: relative trained on `{}` minus fs2 trained in the layout, mean over {} ({seeds}): {own:+.3} on `{}` itself (bound -0.03), worst held-out layout {worst:+.3} (bound -0.05): {}. The run seed's split alone: {own1:+.3} and {worst1:+.3}: {}\n",
                self.trained_on,
                self.split_seeds.len(),
                self.trained_on,
                if met { "met" } else { "not met" },
                if met1 { "met" } else { "not met" }
            ));
        }
        let mut seen = std::collections::BTreeSet::new();
        for r in &self.rows {
            if !seen.insert(r.layout.clone()) {
                continue;
            }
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

    fn row(name: &str, rel: Option<f64>, fs2: f64, later: &[f64]) -> TransferRow {
        TransferRow {
            model: MODEL.into(),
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
            gaps: rel
                .map(|r| r - fs2)
                .into_iter()
                .chain(later.iter().copied())
                .collect(),
        }
    }

    #[test]
    fn table_marks_refused_models_and_the_gap() {
        let t = Transfer {
            trained_on: "icmi23".into(),
            seed: 3,
            split_seeds: vec![3, 4, 5],
            models: vec![MODEL.into()],
            rows: vec![
                row("a", Some(0.72), 0.75, &[-0.01, -0.02]),
                row("b", None, 0.7, &[]),
                row("c", Some(0.6), 0.66, &[0.0, 0.0]),
            ],
        };
        let tab = t.table();
        assert_eq!(
            tab.get("a adaboost", "fs2 trained on icmi23"),
            Some(&Cell::Text("refused".into()))
        );
        let gap = tab.value("a adaboost", "relative - fs2 in layout").unwrap();
        assert!((gap + 0.03).abs() < 1e-12, "{gap}");
        assert_eq!(
            tab.get("b adaboost", "relative - fs2 in layout"),
            Some(&Cell::Missing)
        );
        // Every layout has a point; a refused model's is a gap (NaN).
        let rel = &t.figure().panels[0].series[3].points;
        assert_eq!(rel.len(), 3);
        assert!(
            (rel[0].1 - 0.72).abs() < 1e-12 && rel[1].1.is_nan() && (rel[2].1 - 0.6).abs() < 1e-12
        );
        // The run seed's split: own study -0.03 (at the bound), worst
        // held-out -0.06 (past it).
        let b = t.bounds(false);
        assert_eq!(b.len(), 1);
        assert!((b[0].1 + 0.06).abs() < 1e-12 && (b[0].2 + 0.03).abs() < 1e-12);
        assert!(!b[0].3, "{b:?}");
        // Over three splits: own (-0.03 - 0.01 - 0.02) / 3 = -0.02, worst
        // -0.02 (`b` has no gap): both met.
        let m = t.bounds(true);
        assert!(
            (m[0].1 + 0.02).abs() < 1e-12 && (m[0].2 + 0.02).abs() < 1e-12,
            "{m:?}"
        );
        assert!(m[0].3, "{m:?}");
        let (mean, se) = t.rows[0].mean_gap().unwrap();
        assert!((mean + 0.02).abs() < 1e-12 && (se - 0.01 / 3f64.sqrt()).abs() < 1e-12);
        assert_eq!(t.rows[1].mean_gap(), None);
        assert_eq!(
            tab.get("b adaboost", "mean of 3 splits"),
            Some(&Cell::Missing)
        );
        let md = t.markdown();
        assert!(md.contains("split seeds 3-5"), "{md}");
        assert!(
            md.contains(": met. The run seed's split alone: -0.030 and -0.060: not met"),
            "{md}"
        );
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
