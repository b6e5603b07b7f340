//! The runner: experiment cells on simulated trials through the recognizer's
//! library API (no shelling out), the traces of figures 2 and 5, the label
//! agreement with the true intent and the naive baseline. (The sweeps and
//! the order of a whole reproduction are in [`crate::reproduce`].)
//!
//! Hyper-parameters are chosen once per model (on the model's default cell,
//! feature set 1 / window 60 / LDA, where the classifiers crate offers
//! tuning) and reused for every other cell of the tables, so a full run fits
//! in minutes on two cores.

use crate::results::{CellKey, CellMetrics, CellResult, ClassPrf, LabelUse, ResultSet};
use crate::table::{Cell, Table};
use crate::traces::PartnerTrace;
use crate::{Error, Result};
use classifiers::{AnyModel, ModelKind, ModelParams};

use recognizer::annotate::{Instance, LabelSource};
use recognizer::eval::{evaluate, evaluate_windows, Metrics};
use recognizer::features::FeatureSet;
use recognizer::pipeline::{
    sample_windows, train, Pipeline, PipelineParams, Prepared, Reduced, Use, WindowSet,
};
use recognizer::power::PowerSignals;
use recognizer::reduce::ReduceSpec;
use recognizer::vote::vote_sequence;
use recognizer::Trial;
use recording::{Importance, Label};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Progress on stderr: lines (`[reproduce 12.3 s] ...`, the time since the
/// printer was made), and, when stderr is a terminal, a progress bar with an
/// ETA (indicatif) for the counted stages (simulating, cells) below them.
/// When stderr is not a terminal (a log, a pipe, CI) only the lines are
/// written, exactly as without a bar. Silent when `quiet`.
#[derive(Debug, Clone)]
pub struct Progress {
    /// Prefix of every line.
    pub prefix: String,
    /// Print nothing.
    pub quiet: bool,
    start: std::time::Instant,
    /// The bar of the stage being counted (`Some` only on a terminal; the
    /// inner `None` between stages), shared by the copies of this printer.
    bar: Option<std::sync::Arc<std::sync::Mutex<Option<indicatif::ProgressBar>>>>,
}

impl Progress {
    /// A progress printer with this prefix; its clock starts now. Draws bars
    /// when stderr is a terminal.
    #[must_use]
    pub fn new(prefix: &str) -> Self {
        use std::io::IsTerminal;
        Self::with_bars(prefix, std::io::stderr().is_terminal())
    }

    /// A progress printer that draws bars on stderr or not, whatever stderr is.
    #[must_use]
    pub fn with_bars(prefix: &str, bars: bool) -> Self {
        Progress {
            prefix: prefix.to_owned(),
            quiet: false,
            start: std::time::Instant::now(),
            bar: bars.then(Default::default),
        }
    }

    /// The same printer, silenced (same clock).
    #[must_use]
    pub fn silenced(&self) -> Self {
        Progress {
            quiet: true,
            ..self.clone()
        }
    }

    /// Seconds since the printer was made.
    #[must_use]
    pub fn elapsed_s(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// Prints one line (above the bar, if one is drawn).
    pub fn say(&self, msg: impl AsRef<str>) {
        if self.quiet {
            return;
        }
        let line = format!(
            "[{} {:.1} s] {}",
            self.prefix,
            self.elapsed_s(),
            msg.as_ref()
        );
        let bar = self
            .bar
            .as_ref()
            .map(|b| b.lock().unwrap_or_else(|e| e.into_inner()));
        match bar.as_deref() {
            Some(Some(b)) => b.println(line),
            _ => eprintln!("{line}"),
        }
    }

    /// `done` of `total` items of `stage` are finished: moves the stage's
    /// bar (made at the first call of a stage, cleared when `done` reaches
    /// `total`). Nothing without bars or when quiet: the callers' lines say
    /// the same.
    pub fn count(&self, stage: &str, done: usize, total: usize) {
        let Some(slot) = self.bar.as_ref().filter(|_| !self.quiet) else {
            return;
        };
        let mut slot = slot.lock().unwrap_or_else(|e| e.into_inner());
        let fresh = slot
            .as_ref()
            .is_none_or(|b| b.length() != Some(total as u64) || b.message() != stage);
        if fresh {
            if let Some(old) = slot.take() {
                old.finish_and_clear();
            }
            let b = indicatif::ProgressBar::new(total as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{prefix} {msg} [{bar:40}] {pos}/{len}, {elapsed} elapsed, eta {eta}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            b.set_prefix(format!("[{}]", self.prefix));
            b.set_message(stage.to_owned());
            *slot = Some(b);
        }
        if let Some(b) = slot.as_ref() {
            b.set_position(done as u64);
        }
        if done >= total {
            if let Some(b) = slot.take() {
                b.finish_and_clear();
            }
        }
    }

    /// `done` of `total` items of `stage` are finished: [`Progress::count`]
    /// (the bar, on a terminal) and a line `stage: done/total` at every
    /// tenth and at the end (what a log or a pipe gets). For callers that
    /// report through a callback (`robot::run::run_closed_loop_reporting`).
    pub fn step(&self, stage: &str, done: usize, total: usize) {
        self.count(stage, done, total);
        if done.is_multiple_of((total / 10).max(1)) || done == total {
            self.say(format!("{stage}: {done}/{total}"));
        }
    }

    /// Whether a bar is being drawn now (for tests).
    #[must_use]
    pub fn bar_shown(&self) -> bool {
        self.bar
            .as_ref()
            .is_some_and(|b| b.lock().unwrap_or_else(|e| e.into_inner()).is_some())
    }
}

/// Converts the recognizer's metrics into the tables' [`CellMetrics`].
#[must_use]
pub fn cell_metrics(m: &Metrics) -> CellMetrics {
    let labels = m.confusion.labels.clone();
    let per_class = labels
        .iter()
        .map(|l| {
            let c = &m.per_class[l];
            ClassPrf {
                precision: c.precision,
                recall: c.recall,
                f1: c.f1,
                support: c.support,
            }
        })
        .collect();
    CellMetrics {
        macro_f1_goals: m.macro_f1_goals,
        labels,
        per_class,
        confusion: m.confusion.counts.clone(),
        transition_rate: (m.transition_rate.total > 0).then_some(m.transition_rate.rate),
        negotiated_goal: (m.negotiated_goal.total > 0).then_some(m.negotiated_goal.rate),
        negotiated_n: m.negotiated_goal.total,
        delay_s: (m.delay_s.n > 0).then_some(m.delay_s.mean),
        n_train_windows: m.n_train_windows,
        n_test_windows: m.n_test_windows,
    }
}

/// The recognizer's parameters for a cell (over `base`).
pub fn cell_params(base: &PipelineParams, key: &CellKey) -> Result<PipelineParams> {
    let mut p = *base;
    p.features.set =
        FeatureSet::from_number(key.feature_set).map_err(|e| Error::stage(key.describe(), e))?;
    p.features.window = key.window;
    p.reduce = key
        .reduce
        .parse::<ReduceSpec>()
        .map_err(|e| Error::stage(key.describe(), e))?;
    p.labels = match key.labels {
        LabelUse::Truth => LabelSource::Truth,
        _ => LabelSource::Pipeline,
    };
    Ok(p)
}

/// Parses a model name.
pub fn model_kind(name: &str) -> Result<ModelKind> {
    name.parse::<ModelKind>().map_err(Error::Invalid)
}

fn fit_with(
    kind: ModelKind,
    mp: &ModelParams,
) -> impl FnOnce(&classifiers::TrainSet, &mut rand_chacha::ChaCha8Rng) -> recognizer::Result<AnyModel> + '_
{
    move |ts, rng| {
        classifiers::fit(kind, mp, ts, rng)
            .map_err(|e| recognizer::Error::NotEnoughData(format!("fitting {kind}: {e}")))
    }
}

/// Trains and evaluates one cell; returns the result and the fitted pipeline.
pub fn run_cell(
    trials: &[Trial],
    base: &PipelineParams,
    key: &CellKey,
    mp: &ModelParams,
    seed: u64,
) -> Result<(CellResult, Pipeline<AnyModel>)> {
    let stage = key.describe();
    let kind = model_kind(&key.model)?;
    let params = cell_params(base, key)?;
    let (pipe, prep) =
        train(trials, &params, seed, fit_with(kind, mp)).map_err(|e| Error::stage(&stage, e))?;
    let metrics = match key.labels {
        LabelUse::Pipeline | LabelUse::Truth => evaluate(&pipe, trials, &prep),
        LabelUse::PipelineVsTruth => {
            // Same model, test windows and targets labelled from the truth.
            let mut scored = pipe.clone();
            scored.params.labels = LabelSource::Truth;
            let prep_t =
                Prepared::new(trials, &scored.params, seed).map_err(|e| Error::stage(&stage, e))?;
            evaluate(&scored, trials, &prep_t)
        }
    }
    .map_err(|e| Error::stage(&stage, e))?;
    Ok((cell_result(key, &metrics)?, pipe))
}

/// A cell's result from its metrics (the table figures and the full JSON).
fn cell_result(key: &CellKey, metrics: &Metrics) -> Result<CellResult> {
    let full = serde_json::to_value(metrics).map_err(|e| Error::stage(key.describe(), e))?;
    Ok(CellResult {
        key: key.clone(),
        metrics: cell_metrics(metrics),
        full,
    })
}

/// A value computed once and shared: the first caller computes it, the
/// others wait for it (errors are kept as their message).
type Shared<T> =
    std::sync::Arc<std::sync::OnceLock<std::result::Result<std::sync::Arc<T>, String>>>;

/// A map from key to [`Shared`] value.
struct Memo<T> {
    map: std::sync::Mutex<std::collections::HashMap<String, Shared<T>>>,
}

impl<T> Memo<T> {
    fn new() -> Self {
        Memo {
            map: std::sync::Mutex::new(std::collections::HashMap::new()),
        }
    }

    fn get(
        &self,
        key: String,
        f: impl FnOnce() -> recognizer::Result<T>,
    ) -> std::result::Result<std::sync::Arc<T>, String> {
        let slot = {
            let mut m = self.map.lock().unwrap_or_else(|e| e.into_inner());
            m.entry(key).or_default().clone()
        };
        slot.get_or_init(|| f().map(std::sync::Arc::new).map_err(|e| e.to_string()))
            .clone()
    }
}

/// The work that cells share, each piece computed once: the split and
/// annotation (per label source), the training and test windows (per
/// feature set, window and label source) and the scaler + reduction of the
/// training windows (per those and the reduction). A cell then only fits
/// its model and scores it. Every piece is what [`run_cell`] computes for
/// itself, from the same inputs and seeds, so the results are the same bytes
/// (`cached_cells_equal_uncached_ones`).
pub struct CellCache<'a> {
    trials: &'a [Trial],
    seed: u64,
    preps: Memo<Prepared>,
    train_windows: Memo<WindowSet>,
    test_windows: Memo<WindowSet>,
    reduced: Memo<Reduced>,
}

impl<'a> CellCache<'a> {
    /// An empty cache over `trials` with the run's `seed`.
    #[must_use]
    pub fn new(trials: &'a [Trial], seed: u64) -> Self {
        CellCache {
            trials,
            seed,
            preps: Memo::new(),
            train_windows: Memo::new(),
            test_windows: Memo::new(),
            reduced: Memo::new(),
        }
    }

    fn prep(
        &self,
        params: &PipelineParams,
    ) -> std::result::Result<std::sync::Arc<Prepared>, String> {
        self.preps.get(format!("{:?}", params.labels), || {
            Prepared::new(self.trials, params, self.seed)
        })
    }

    /// The split and annotation of the cache's trials for `params`' label
    /// source, made once and shared with every cell (and with the
    /// sections of a reproduction that need the same split).
    pub fn prepared(&self, params: &PipelineParams) -> Result<std::sync::Arc<Prepared>> {
        self.prep(params).map_err(|m| Error::stage("annotate", m))
    }

    fn windows(
        &self,
        params: &PipelineParams,
        prep: &Prepared,
        usage: Use,
    ) -> std::result::Result<std::sync::Arc<WindowSet>, String> {
        let key = format!(
            "{:?}/{}/{:?}",
            params.features.set, params.features.window, params.labels
        );
        let memo = match usage {
            Use::Train => &self.train_windows,
            Use::Test => &self.test_windows,
        };
        memo.get(key, || {
            let which = prep.positions(usage == Use::Test);
            sample_windows(
                self.trials,
                prep.instances(),
                &which,
                params,
                self.seed,
                usage,
            )
        })
    }

    /// The cell's parameters, its reduced training windows (shared with
    /// every cell of the same feature set, window, labels and reduction) and
    /// the first training recording (goals, sample rate).
    fn reduced(
        &self,
        base: &PipelineParams,
        key: &CellKey,
    ) -> Result<(
        PipelineParams,
        std::sync::Arc<Reduced>,
        &'a recording::Recording,
    )> {
        let stage = key.describe();
        let params = cell_params(base, key)?;
        let err = |m: String| Error::stage(&stage, m);
        let rec = |e: recognizer::Error| Error::stage(&stage, e);
        params.check().map_err(rec)?;
        let trials = self.trials;
        let prep = self.prep(&params).map_err(err)?;
        let train_pos = prep
            .checked_positions(trials, &params, Use::Train)
            .map_err(rec)?;
        let ws = self.windows(&params, &prep, Use::Train).map_err(err)?;
        let first = &trials[train_pos[0]].recording;
        let rkey = format!(
            "{:?}/{}/{:?}/{}",
            params.features.set, params.features.window, params.labels, params.reduce
        );
        let reduced = self
            .reduced
            .get(rkey, || Reduced::fit(&ws, first.goals.len(), &params))
            .map_err(err)?;
        Ok((params, reduced, first))
    }

    /// Runs the hyper-parameter search of `kind` on the cell's reduced
    /// training windows with the cell's fitting RNG: what fitting the cell
    /// with `mp` would choose ([`classifiers::tune`]), without the final fit.
    pub fn tune_cell(
        &self,
        base: &PipelineParams,
        key: &CellKey,
        mp: &ModelParams,
    ) -> Result<Option<classifiers::Tuned>> {
        use rand_chacha::rand_core::SeedableRng;
        let kind = model_kind(&key.model)?;
        let (_, reduced, _) = self.reduced(base, key)?;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(recognizer::derive_seed(
            self.seed,
            0,
            recognizer::Purpose::Fit,
        ));
        classifiers::tune(kind, mp, reduced.train_set(), &mut rng)
            .map_err(|e| Error::stage(key.describe(), format!("fitting {kind}: {e}")))
    }

    /// Trains and evaluates one cell, sharing the work other cells did.
    pub fn run_cell(
        &self,
        base: &PipelineParams,
        key: &CellKey,
        mp: &ModelParams,
    ) -> Result<(CellResult, Pipeline<AnyModel>)> {
        let stage = key.describe();
        let kind = model_kind(&key.model)?;
        let err = |m: String| Error::stage(&stage, m);
        let rec = |e: recognizer::Error| Error::stage(&stage, e);
        let trials = self.trials;
        let (params, reduced, first) = self.reduced(base, key)?;
        let pipe = reduced
            .fit_model(
                first.goals.clone(),
                first.sample_rate_hz,
                &params,
                self.seed,
                fit_with(kind, mp),
            )
            .map_err(rec)?;
        let score = |scored: &Pipeline<AnyModel>| -> Result<Metrics> {
            let prep = self.prep(&scored.params).map_err(err)?;
            // The window must fit a test trial; the memo samples them.
            prep.checked_positions(trials, &scored.params, Use::Test)
                .map_err(rec)?;
            let ws = self
                .windows(&scored.params, &prep, Use::Test)
                .map_err(err)?;
            evaluate_windows(scored, trials, &prep, &ws).map_err(rec)
        };
        let metrics = match key.labels {
            LabelUse::Pipeline | LabelUse::Truth => score(&pipe)?,
            LabelUse::PipelineVsTruth => {
                let mut scored = pipe.clone();
                scored.params.labels = LabelSource::Truth;
                score(&scored)?
            }
        };
        Ok((cell_result(key, &metrics)?, pipe))
    }
}

/// Hyper-parameters chosen once per model: the models that tune themselves
/// (SVM: kernel scale and `C`; MLP: layer factors and λ, by Bayesian
/// optimisation over grouped 5-fold cross-validation) are tuned on the
/// training windows of their default cell (feature set 1, window 60, LDA),
/// and the choice is frozen for every other cell. The kernel scale is kept
/// relative to the automatic scale of the data, so it carries over to cells
/// with another reduction. Returns the frozen parameters and one line per
/// tuned model for the report.
///
/// Only the search runs here ([`CellCache::tune_cell`]): the default cell's
/// model is fitted once, with the frozen choice, when the cell itself runs
/// from the same `cache` (which also shares its windows and reduction), so
/// no model is fitted twice.
pub fn tune_once(
    cache: &CellCache<'_>,
    base: &PipelineParams,
    models: &[String],
    mp: &ModelParams,
    progress: &Progress,
) -> Result<(ModelParams, Vec<String>)> {
    let mut out = mp.clone();
    let mut notes = Vec::new();
    for m in models {
        let kind = model_kind(m)?;
        if !classifiers::tunes(kind, mp) {
            continue;
        }
        let key = CellKey::default_for(m);
        let stage = format!("tune {}", key.describe());
        progress.say(format!("{stage}: tuning hyper-parameters once"));
        let Some(tuned) = cache.tune_cell(base, &key, mp)? else {
            return Err(Error::Invalid(format!("{stage}: no model was tuned")));
        };
        out = tuned.freeze(&out);
        match tuned {
            classifiers::Tuned::Svm(c) => {
                let (a, b) = (c.scale / c.auto_scale, c.box_constraint);
                // The tuning starts from the default and never returns a
                // worse point: the same numbers back mean nothing scored
                // better in cross-validation.
                let kept = a == 1.0
                    && b == mp.svm.box_constraint
                    && mp.svm.kernel_scale == classifiers::svm::KernelScale::Auto;
                let what = if kept {
                    format!("the automatic kernel scale, C = {b:.4}")
                } else {
                    format!("kernel scale {a:.4} x the automatic scale, C = {b:.4}")
                };
                notes.push(tuning_note("svm", kept, &what, &key.describe()));
            }
            classifiers::Tuned::Mlp(c) => {
                let (a, b, c) = (c.a1, c.a2, c.lambda);
                let kept = (a, b, c) == (mp.mlp.a1, mp.mlp.a2, mp.mlp.lambda);
                let what = format!("a1 = {a:.4}, a2 = {b:.4}, lambda = {c:.3e}");
                notes.push(tuning_note("mlp", kept, &what, &key.describe()));
            }
        }
        progress.say(notes.last().cloned().unwrap_or_default());
    }
    Ok((out, notes))
}

/// The note on one model's tuning on `cell`: `what` it kept (the default,
/// when no candidate scored better) or what it tuned to.
fn tuning_note(model: &str, kept: bool, what: &str, cell: &str) -> String {
    if kept {
        format!(
            "{model}: tuning kept the default ({what}): \
             no candidate scored better in cross-validation on {cell}"
        )
    } else {
        format!("{model}: {what} (tuned once on {cell})")
    }
}

/// A rough relative cost of a cell, for scheduling only (longest first):
/// fitted on the wall times of the default study's cells. Never affects a
/// result.
fn estimated_cost(base: &PipelineParams, k: &CellKey, n_goals: usize) -> f64 {
    // A cell whose key does not parse fails in `run_cell` with its error.
    let Ok(p) = cell_params(base, k) else {
        return 0.0;
    };
    let d = match p.reduce {
        ReduceSpec::None => p.features.n_features(n_goals),
        ReduceSpec::Pca(n) => n,
        ReduceSpec::Lda(n) => n.unwrap_or(n_goals),
    } as f64;
    match k.model.as_str() {
        "mlp" => 1.0 + d * d / 270.0,
        "svm" => 8.0 + d / 4.0,
        "forest" => 3.0 + d / 25.0,
        _ => 1.0 + d / 60.0,
    }
}

/// Runs many cells in parallel (rayon); results in input order, so the
/// output does not depend on the thread count.
pub fn run_cells(
    trials: &[Trial],
    base: &PipelineParams,
    keys: &[CellKey],
    mp: &ModelParams,
    seed: u64,
    progress: &Progress,
) -> Result<ResultSet> {
    run_cells_keep(trials, base, keys, mp, seed, &[], progress).map(|(rs, _)| rs)
}

/// [`run_cells`], also returning the fitted pipelines of the cells in `keep`
/// (in `keep` order), so that figures and sweeps reuse them.
pub fn run_cells_keep(
    trials: &[Trial],
    base: &PipelineParams,
    keys: &[CellKey],
    mp: &ModelParams,
    seed: u64,
    keep: &[CellKey],
    progress: &Progress,
) -> Result<(ResultSet, Vec<Pipeline<AnyModel>>)> {
    run_cells_cached(
        &CellCache::new(trials, seed),
        base,
        keys,
        mp,
        keep,
        progress,
    )
}

/// [`run_cells_keep`] on a given cache (the one [`tune_once`] used, so the
/// default cells reuse its windows and reduction).
pub fn run_cells_cached(
    cache: &CellCache<'_>,
    base: &PipelineParams,
    keys: &[CellKey],
    mp: &ModelParams,
    keep: &[CellKey],
    progress: &Progress,
) -> Result<(ResultSet, Vec<Pipeline<AnyModel>>)> {
    let trials = cache.trials;
    let done = AtomicUsize::new(0);
    let n = keys.len();
    // Longest cells first, handed out one at a time from a shared queue, so
    // that no core idles on a long cell started last. The order of execution
    // does not touch the results: each cell is seeded on its own and results
    // are stored at their input position.
    let mut order: Vec<usize> = (0..n).collect();
    let n_goals = trials.first().map_or(0, |t| t.recording.n_goals());
    let cost: Vec<f64> = keys
        .iter()
        .map(|k| estimated_cost(base, k, n_goals))
        .collect();
    order.sort_by(|&a, &b| cost[b].total_cmp(&cost[a]));
    let next = AtomicUsize::new(0);
    type Slot = Option<Result<(CellResult, Option<Pipeline<AnyModel>>)>>;
    let slots: Vec<std::sync::Mutex<Slot>> = (0..n).map(|_| std::sync::Mutex::new(None)).collect();
    rayon::scope(|s| {
        for _ in 0..rayon::current_num_threads().min(n) {
            s.spawn(|_| loop {
                let j = next.fetch_add(1, Ordering::Relaxed);
                let Some(&c) = order.get(j) else { break };
                let k = &keys[c];
                let t0 = std::time::Instant::now();
                let r = cache.run_cell(base, k, mp);
                let i = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress.count("cells", i, n);
                match &r {
                    Ok((r, _)) => progress.say(format!(
                        "{i}/{n} {}: macro-F1 {:.4} ({:.1} s)",
                        k.describe(),
                        r.metrics.macro_f1_goals,
                        t0.elapsed().as_secs_f64()
                    )),
                    Err(e) => progress.say(format!("{i}/{n} {}: FAILED {e}", k.describe())),
                }
                let r = r.map(|(r, p)| (r, keep.contains(k).then_some(p)));
                *slots[c].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
            });
        }
    });
    let out: Vec<Result<(CellResult, Option<Pipeline<AnyModel>>)>> = slots
        .into_iter()
        .map(|m| {
            m.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .unwrap_or_else(|| Err(Error::Invalid("a cell was not run".into())))
        })
        .collect();
    let mut rs = ResultSet::default();
    let mut kept: Vec<(CellKey, Pipeline<AnyModel>)> = Vec::new();
    for r in out {
        let (r, p) = r?;
        if let Some(p) = p {
            kept.push((r.key.clone(), p));
        }
        rs.insert(r);
    }
    let mut pipes = Vec::new();
    for k in keep {
        let i = kept
            .iter()
            .position(|(kk, _)| kk == k)
            .ok_or_else(|| Error::Invalid(format!("cell {} was not run", k.describe())))?;
        pipes.push(kept.swap_remove(i).1);
    }
    Ok((rs, pipes))
}

/// Agreement of the pipeline's annotation with the simulator's true intent,
/// per class, over every annotated sample (idle from the beep to the action
/// phase, the label over the action phase): samples, share of them whose
/// true intent is the same class (precision of the labels) and share of the
/// truly-that-class samples in those spans that the labels got (recall).
#[must_use]
pub fn label_agreement(trials: &[Trial], instances: &[[Instance; 2]], n_goals: usize) -> Table {
    let nc = n_goals + 1;
    let mut conf = vec![vec![0u64; nc]; nc]; // [pipeline label][true intent]
    for (t, inst) in trials.iter().zip(instances) {
        let Some(truth) = &t.truth else { continue };
        for i in inst {
            let (Some(a), Some(l)) = (i.action, i.label) else {
                continue;
            };
            let intent = &truth.intent[i.partner];
            let mut add = |lo: usize, hi: usize, lab: Label| {
                for v in intent.iter().take(hi).skip(lo) {
                    let tc = v.class().min(nc - 1);
                    conf[lab.class().min(nc - 1)][tc] += 1;
                }
            };
            if let Some((lo, hi)) = i.idle() {
                add(lo, hi, Label::IDLE);
            }
            add(a.start, a.end + 1, l);
        }
    }
    let mut t = Table::new(
        "label_agreement",
        "Pipeline annotation against the simulator's true intent (all interactions, annotated samples)",
        "class",
        vec!["samples".into(), "agrees_with_truth".into(), "truth_recall".into()],
    );
    for (c, row) in conf.iter().enumerate() {
        let labelled: u64 = row.iter().sum();
        let truly: u64 = (0..nc).map(|r| conf[r][c]).sum();
        let ratio = |a: u64, b: u64| {
            if b > 0 {
                Cell::Num(a as f64 / b as f64)
            } else {
                Cell::Missing
            }
        };
        t.push(
            Label(c as u8).to_string(),
            vec![
                Cell::Count(labelled),
                ratio(row[c], labelled),
                ratio(row[c], truly),
            ],
        );
    }
    t
}

/// The naive baseline's power floor, W: below it a window is called idle.
pub const BASELINE_FLOOR_W: f64 = 0.1;

/// The naive baseline (the paper's "in a noise-free environment" rule): the
/// goal whose projected power has the largest mean over the window, or idle
/// when no mean exceeds [`BASELINE_FLOOR_W`]. Scored on the same test
/// windows as the trained models (feature set 1, window 60), against the
/// pipeline labels or (with `truth`) the true intent.
pub fn baseline(
    trials: &[Trial],
    base: &PipelineParams,
    seed: u64,
    truth: bool,
) -> Result<CellResult> {
    let key = CellKey::new("baseline", 1, 60, "none").labels(if truth {
        LabelUse::PipelineVsTruth
    } else {
        LabelUse::Pipeline
    });
    let stage = key.describe();
    let mut params = *base;
    params.features.set = FeatureSet::from_number(1).map_err(|e| Error::stage(&stage, e))?;
    params.features.window = 60;
    params.labels = if truth {
        LabelSource::Truth
    } else {
        LabelSource::Pipeline
    };
    let prep = Prepared::new(trials, &params, seed).map_err(|e| Error::stage(&stage, e))?;
    let test = prep.positions(true);
    let ws = sample_windows(trials, prep.instances(), &test, &params, seed, Use::Test)
        .map_err(|e| Error::stage(&stage, e))?;
    let nc = prep.n_goals() + 1;
    let mut conf = vec![vec![0u64; nc]; nc];
    let powers: Vec<Option<PowerSignals>> = (0..trials.len())
        .map(|i| {
            test.contains(&i)
                .then(|| PowerSignals::compute(&trials[i].recording))
        })
        .collect();
    let w = params.features.window;
    for i in 0..ws.len() {
        let ti = ws.trial[i] as usize;
        let k = ws.partner[i] as usize;
        let end = ws.end[i];
        let p = powers[ti].as_ref().expect("test trial power computed");
        let lo = (end + 1).saturating_sub(w);
        let mut best = (0usize, BASELINE_FLOOR_W);
        for (g, sig) in p.projected[k].iter().enumerate() {
            let m = sig[lo..=end].iter().sum::<f64>() / (end + 1 - lo) as f64;
            if m > best.1 {
                best = (g + 1, m);
            }
        }
        conf[ws.y[i].class().min(nc - 1)][best.0] += 1;
    }
    let labels = (0..nc).map(|c| Label(c as u8).to_string()).collect();
    let metrics = CellMetrics::from_confusion(labels, conf);
    let full = serde_json::to_value(&metrics).map_err(|e| Error::stage(&stage, e))?;
    Ok(CellResult { key, metrics, full })
}

fn describe_partner(t: &Trial, k: usize) -> String {
    let c = t.meta.partners[k];
    match (c.importance, c.goal) {
        (Importance::Follower, _) => format!("partner {} (follower)", k + 1),
        (Importance::Hard, Some(g)) => format!("partner {} (H{g})", k + 1),
        (Importance::Soft, Some(g)) => format!("partner {} (S{g})", k + 1),
        (_, None) => format!("partner {}", k + 1),
    }
}

/// The traces of one trial for figures 2 and 5.
pub fn trial_traces(
    trial: &Trial,
    inst: &[Instance; 2],
    pipe: Option<&Pipeline<AnyModel>>,
) -> Result<[PartnerTrace; 2]> {
    let rec = &trial.recording;
    let power = PowerSignals::compute(rec);
    let raw = match pipe {
        Some(p) => Some(
            p.predict_stream(rec)
                .map_err(|e| Error::stage(format!("predict {}", trial.meta.id), e))?,
        ),
        None => None,
    };
    let mk = |k: usize| {
        let i = &inst[k];
        let predicted = match (&raw, pipe) {
            (Some(r), Some(p)) => {
                let voted = vote_sequence(&r[k], p.params.evaluation.vote_buffer, p.n_classes());
                voted
                    .iter()
                    .zip(&r[k])
                    .map(|(v, raw)| raw.map(|_| v.0))
                    .collect()
            }
            _ => vec![None; rec.len()],
        };
        PartnerTrace {
            title: describe_partner(trial, k),
            time: rec.time.clone(),
            raw_power: power.raw[k].clone(),
            proj_power: power.projected[k].clone(),
            predicted,
            truth: trial
                .truth
                .as_ref()
                .map(|t| t.intent[k].iter().map(|l| l.0).collect()),
            idle: i
                .idle()
                .map(|(a, b)| (rec.time[a], rec.time[b.min(rec.len() - 1)])),
            action: i.action.map(|a| (a.t0, a.tf)),
            beep: rec.beep_time,
        }
    };
    Ok([mk(0), mk(1)])
}

/// Picks the trials of figure 5 among `candidates` (test trials): a
/// non-conflicting one (same goal, or a follower), a conflicting one (goals
/// differ and one partner is flagged opposing, else any with different
/// goals), and an indecisive one (both soft or followers). Returns
/// `(caption, trial index)`.
#[must_use]
pub fn pick_cases(
    trials: &[Trial],
    instances: &[[Instance; 2]],
    candidates: &[usize],
) -> Vec<(String, usize)> {
    let goals = |i: usize| trials[i].meta.partners.map(|c| c.goal);
    let imp = |i: usize| trials[i].meta.partners.map(|c| c.importance);
    let has_actions = |i: usize| instances[i].iter().all(|x| x.action.is_some());
    let reached = |i: usize| {
        trials[i]
            .meta
            .outcome
            .reached_goal
            .map_or("none".into(), |g| format!("g{g}"))
    };
    let mut out = Vec::new();
    let find = |pred: &dyn Fn(usize) -> bool| {
        candidates
            .iter()
            .copied()
            .find(|&i| has_actions(i) && pred(i))
    };
    if let Some(i) = find(&|i| {
        let g = goals(i);
        g[0].is_some() && g[0] == g[1]
    }) {
        out.push((format!("(a) non-conflicting, reached {}", reached(i)), i));
    }
    let conflict = find(&|i| {
        let g = goals(i);
        g[0].is_some() && g[1].is_some() && g[0] != g[1] && instances[i].iter().any(|x| x.opposing)
    })
    .or_else(|| {
        find(&|i| {
            let g = goals(i);
            g[0].is_some() && g[1].is_some() && g[0] != g[1]
        })
    });
    if let Some(i) = conflict {
        out.push((format!("(b) conflicting, reached {}", reached(i)), i));
    }
    if let Some(i) = find(&|i| {
        imp(i)
            .iter()
            .all(|m| matches!(m, Importance::Soft | Importance::Follower))
            && !out.iter().any(|(_, j)| *j == i)
    }) {
        out.push((format!("(c) indecisive, reached {}", reached(i)), i));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bar lives from a stage's first count to its last; without bars
    /// (stderr not a terminal) or when quiet there is never one.
    #[test]
    fn a_stage_bar_is_made_and_cleared() {
        let p = Progress::with_bars("test", true);
        assert!(!p.bar_shown());
        p.count("cells", 1, 3);
        assert!(p.bar_shown());
        p.say("a line above the bar");
        p.count("cells", 2, 3);
        assert!(p.bar_shown());
        p.count("cells", 3, 3);
        assert!(!p.bar_shown());
        p.count("simulating", 1, 2);
        assert!(p.bar_shown());
        p.count("cells", 1, 4);
        assert!(p.bar_shown(), "a new stage replaces the bar");
        p.count("cells", 4, 4);
        assert!(!p.bar_shown());
        for q in [Progress::with_bars("test", false), p.silenced()] {
            q.count("cells", 1, 3);
            assert!(!q.bar_shown());
        }
    }
}
