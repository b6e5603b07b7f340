//! `comanip reproduce`: simulate a study, run every cell of the paper's
//! tables and figure 3, the traces of figures 2 and 5, what only the
//! simulator can measure, the robustness sweeps, and write the report and
//! the regression reference.

use crate::regression::Reference;
use crate::report::Report;
use crate::results::{CellKey, LabelUse};
use crate::run::{self, Progress};
use crate::study::{self, StudySource};
use crate::sweep::Sweep;
use crate::tables::Grid;
use crate::traces;
use crate::{Error, Result};
use classifiers::{AnyModel, ModelParams};
use rayon::prelude::*;
use recognizer::pipeline::{split_trials, Pipeline, PipelineParams, Prepared};
use std::path::PathBuf;

/// Split seeds of the transfer experiment by default.
pub const DEFAULT_TRANSFER_REPEATS: usize = 5;

/// Split seeds of the transfer experiment of a quick reproduction.
pub const QUICK_TRANSFER_REPEATS: usize = 2;

/// Options of a reproduction.
#[derive(Debug, Clone)]
pub struct ReproduceOptions {
    /// Which study.
    pub study: StudySource,
    /// Seed override (else the study's own).
    pub seed: Option<u64>,
    /// Output folder.
    pub out: PathBuf,
    /// Models, in table order.
    pub models: Vec<String>,
    /// Sweeps to run: (study parameter, values).
    pub sweeps: Vec<(String, Vec<f64>)>,
    /// Where to update the regression reference (`None`: do not).
    pub reference: Option<PathBuf>,
    /// Progress on stderr.
    pub progress: Progress,
    /// Run the transfer to the held-out layouts (`crate::transfer`).
    pub transfer: bool,
    /// Cap on the interactions of each held-out layout (`--quick`: 100).
    pub transfer_interactions: Option<usize>,
    /// Split seeds over which the transfer's gaps are averaged (at least 1;
    /// `crate::transfer`'s module doc says why one is not enough).
    pub transfer_repeats: usize,
    /// Run the closed-loop section (the robot partner, `crate::closed_loop`).
    pub closed_loop: bool,
}

impl ReproduceOptions {
    /// The paper's models, both default sweeps (gait amplitude and grasp
    /// drift scaled 0, 0.5, 1, 2, 4), reference at `<out>/reference.json`.
    #[must_use]
    pub fn new(study: StudySource, out: PathBuf) -> Self {
        let levels = vec![0.0, 0.5, 1.0, 2.0, 4.0];
        ReproduceOptions {
            study,
            seed: None,
            reference: Some(out.join("reference.json")),
            out,
            models: crate::paper::MODELS
                .iter()
                .map(|m| (*m).to_owned())
                .collect(),
            sweeps: vec![
                (study::GAIT_PARAM.to_owned(), levels.clone()),
                (study::GRASP_DRIFT_PARAM.to_owned(), levels),
            ],
            progress: Progress::new("reproduce"),
            transfer: true,
            transfer_interactions: None,
            transfer_repeats: DEFAULT_TRANSFER_REPEATS,
            closed_loop: true,
        }
    }
}

/// Tests pipelines trained at the study's default (`pipes`, one per feature
/// set) on the study's test interactions (`test`, indices in the study)
/// re-simulated with `param` at each value: same seeds, so the same dyads,
/// goal configurations and noise draws, only the parameter differs.
#[allow(clippy::too_many_arguments)]
pub fn run_sweep(
    loaded: &study::LoadedStudy,
    pipes: &[Pipeline<AnyModel>],
    test: &[usize],
    seed: u64,
    param: &str,
    values: &[f64],
    model: &str,
    progress: &Progress,
) -> Result<Sweep> {
    let trained_at = loaded.param(param)?;
    let feature_sets: Vec<u32> = pipes
        .iter()
        .map(|p| p.params.features.set.number())
        .collect();
    let mut f1 = vec![Vec::new(); feature_sets.len()];
    let mut transition = vec![Vec::new(); feature_sets.len()];
    for &v in values {
        progress.say(format!("sweep {param} = {v}: simulating"));
        let level = loaded.with_param(param, v)?;
        let lt = study::simulate_subset(&level, seed, Some(test), &progress.silenced())?;
        let scored: Vec<Result<recognizer::Metrics>> = pipes
            .par_iter()
            .map(|pipe| {
                // Every re-simulated interaction is a test interaction.
                let prep = Prepared::all_test(&lt, &pipe.params)
                    .map_err(|e| Error::stage(format!("sweep {param}={v}"), e))?;
                recognizer::eval::evaluate(pipe, &lt, &prep)
                    .map_err(|e| Error::stage(format!("sweep {param}={v}"), e))
            })
            .collect();
        for (i, m) in scored.into_iter().enumerate() {
            let m = m?;
            let cm = run::cell_metrics(&m);
            progress.say(format!(
                "sweep {param} = {v}: fs{} macro-F1 {:.4}",
                feature_sets[i], cm.macro_f1_goals
            ));
            f1[i].push(Some(cm.macro_f1_goals));
            transition[i].push(cm.transition_rate);
        }
    }
    Ok(Sweep {
        param: param.to_owned(),
        trained_at,
        values: values.to_vec(),
        model: model.to_owned(),
        feature_sets,
        f1,
        transition,
    })
}

/// Runs the whole reproduction and writes the report; returns it.
pub fn reproduce(opts: &ReproduceOptions) -> Result<Report> {
    let p = &opts.progress;
    // Before minutes of work: the output folder and the reference can be
    // written (a damaged reference is refused now, not at the end).
    crate::io::probe_out_dir(&opts.out)?;
    if let Some(path) = &opts.reference {
        crate::io::probe_out_dir(parent_or_dot(path))?;
        Reference::load_or_default(path)?;
    }
    let loaded = study::load(&opts.study)?;
    let seed = opts.seed.unwrap_or_else(|| loaded.seed());
    p.say(format!(
        "study `{}`: simulating {} interactions (seed {seed})",
        loaded.name,
        loaded.n_trials()
    ));
    let trials = study::simulate(&loaded, seed, p)?;
    let n_goals = trials.first().map_or(3, |t| t.recording.n_goals());
    let base = PipelineParams::default();
    let grid = Grid::paper(opts.models.clone(), n_goals);

    // Hyper-parameters: chosen once per model, reused across cells; one
    // cache of windows and reductions for the tuning and every cell.
    let cache = run::CellCache::new(&trials, seed);
    let (mp, tuned) = run::tune_once(&cache, &base, &grid.models, &ModelParams::default(), p)?;
    let keys = grid.cells();
    p.say(format!(
        "{} cells over {} models",
        keys.len(),
        grid.models.len()
    ));
    let keep: Vec<CellKey> = [1, 2, 3]
        .iter()
        .map(|&fs| CellKey::new("adaboost", fs, 60, "lda"))
        .collect();
    let keep = if grid.models.iter().any(|m| m == "adaboost") {
        keep
    } else {
        Vec::new()
    };
    let (mut results, pipes) = run::run_cells_cached(&cache, &base, &keys, &mp, &keep, p)?;
    results.insert(run::baseline(&trials, &base, seed, false)?);
    results.insert(run::baseline(&trials, &base, seed, true)?);

    // Annotation, traces of figures 2 and 5.
    let prep = cache.prepared(&base)?;
    let agreement = run::label_agreement(&trials, prep.instances(), n_goals);
    let mut trace_figures = Vec::new();
    let ada = pipes.first();
    let test = prep.positions(true);
    let test_idx: Vec<usize> = test.iter().map(|&i| trials[i].meta.index).collect();
    let cases = run::pick_cases(&trials, prep.instances(), &test);
    if let Some((_, i)) = cases.first() {
        let tr = run::trial_traces(&trials[*i], &prep.instances()[*i], None)?;
        trace_figures.push((
            "fig2_action_phase".to_owned(),
            traces::figure2(&format!("trial {}", trials[*i].meta.id), &tr),
        ));
    }
    let mut f5 = Vec::new();
    for (caption, i) in &cases {
        let tr = run::trial_traces(&trials[*i], &prep.instances()[*i], ada)?;
        f5.push((format!("{caption} [{}]", trials[*i].meta.id), tr));
    }
    if !f5.is_empty() && ada.is_some() {
        trace_figures.push(("fig5_realtime".to_owned(), traces::figure5(&f5, n_goals)));
    }

    // Sweeps.
    let mut sweeps = Vec::new();
    if !pipes.is_empty() {
        for (param, values) in &opts.sweeps {
            sweeps.push(run_sweep(
                &loaded, &pipes, &test_idx, seed, param, values, "adaboost", p,
            )?);
        }
    }

    // Transfer to held-out layouts.
    let (transfer, transfer_models) = if opts.transfer {
        let layouts = crate::transfer::held_out(opts.transfer_interactions)?;
        let (t, models) = crate::transfer::run_transfer(
            &loaded.name,
            &trials,
            &prep,
            &layouts,
            &mp,
            seed,
            opts.transfer_repeats,
            p,
        )?;
        (Some(t), models)
    } else {
        (None, Vec::new())
    };

    // Later rounds, against the truth (AdaBoost fs1 and the layout-free model).
    let mut round_models: Vec<(String, &Pipeline<AnyModel>)> = Vec::new();
    if let Some(fs1) = pipes.first() {
        round_models.push(("adaboost fs1".to_owned(), fs1));
    }
    if let Some(rel) = transfer_models.get(3) {
        round_models.push(("adaboost relative".to_owned(), rel));
    }
    let rounds = if round_models.is_empty() {
        None
    } else {
        p.say("later rounds: scoring per round against the truth");
        Some(crate::beyond::rounds(&round_models, &trials, &test)?)
    };

    // Intent strength.
    p.say("intent strength: hard / soft / follower at every horizon");
    let strength = Some(crate::beyond::strength(
        &trials,
        &prep,
        &mp,
        crate::transfer::MODEL,
        seed,
    )?);
    // The closed loop: the robot partner with the default cell's recognizer.
    let mut extra_tables = vec![agreement];
    if let (true, Some(ada)) = (opts.closed_loop, ada) {
        let cl = crate::closed_loop::run(&loaded, seed, ada, p)?;
        extra_tables.extend(crate::closed_loop::tables(&cl));
        trace_figures.push(("closed_loop".to_owned(), crate::closed_loop::figure(&cl)));
    }

    let d = results.get(&CellKey::default_for("adaboost"));
    let notes = vec![
        format!(
            "Recognizer at the paper's defaults (`PipelineParams::default()`): 85/15 split by interaction, vote buffer {}, LDA unless stated.",
            base.evaluation.vote_buffer
        ),
        format!(
            "Hyper-parameters: each model's `ModelParams::default()` (the classifiers crate's paper choices); the SVM's and the MLP's tuning (Bayesian optimisation over grouped 5-fold cross-validation) runs once, on the default cell, and its choice is reused for every cell of every table and the sweeps: {}.",
            if tuned.is_empty() { "nothing tuned".to_owned() } else { tuned.join("; ") }
        ),
        format!(
            "Windows in the default cell: {} training, {} test.",
            d.map_or(0, |r| r.metrics.n_train_windows),
            d.map_or(0, |r| r.metrics.n_test_windows)
        ),
        format!(
            "Baseline: goal of the largest mean projected power over the window, idle below {} W.",
            run::BASELINE_FLOOR_W
        ),
        format!("Labels against truth: `{}` = trained on pipeline labels, scored on the true intent.", LabelUse::PipelineVsTruth.name()),
    ];
    let report = Report {
        study: loaded.name.clone(),
        seed,
        n_trials: trials.len(),
        command: opts.command_line(),
        notes,
        grid,
        results,
        n_features: base.features.n_features(n_goals),
        extra_tables,
        trace_figures,
        sweeps,
        transfer,
        rounds,
        strength,
    };
    p.say(format!("writing {}", opts.out.display()));
    report.write(&opts.out)?;
    if let Some(path) = &opts.reference {
        crate::io::create_dir(parent_or_dot(path))?;
        let mut r = Reference::load_or_default(path)?;
        r.set_study(&loaded.name, seed, trials.len(), &report.results);
        r.save(path)?;
    }
    Ok(report)
}

/// The folder of `path` (`.` for a bare file name).
fn parent_or_dot(path: &std::path::Path) -> &std::path::Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => std::path::Path::new("."),
    }
}

impl ReproduceOptions {
    /// The command line that gives this run.
    #[must_use]
    pub fn command_line(&self) -> String {
        let mut s = "comanip reproduce".to_owned();
        match &self.study {
            StudySource::Quick => s.push_str(" --quick"),
            StudySource::Default => {}
            StudySource::File(f) => s.push_str(&format!(" --study {}", f.display())),
        }
        if let Some(seed) = self.seed {
            s.push_str(&format!(" --seed {seed}"));
        }
        s
    }
}

/// `comanip sweep`: simulates the study at its default, trains `model` on
/// feature sets 1-3 (window 60, LDA) and tests each at every value of `param`.
pub fn sweep_study(
    loaded: &study::LoadedStudy,
    seed: u64,
    param: &str,
    values: &[f64],
    model: &str,
    progress: &Progress,
) -> Result<Sweep> {
    // Check the name before spending minutes on simulation.
    loaded.with_param(param, loaded.param(param)?)?;
    progress.say(format!(
        "study `{}`: simulating {} interactions (seed {seed})",
        loaded.name,
        loaded.n_trials()
    ));
    let trials = study::simulate(loaded, seed, progress)?;
    let keys: Vec<CellKey> = [1, 2, 3]
        .iter()
        .map(|&fs| CellKey::new(model, fs, 60, "lda"))
        .collect();
    let cache = run::CellCache::new(&trials, seed);
    let (mp, _) = run::tune_once(
        &cache,
        &PipelineParams::default(),
        &[model.to_owned()],
        &ModelParams::default(),
        progress,
    )?;
    let (_, pipes) = run::run_cells_cached(
        &cache,
        &PipelineParams::default(),
        &keys,
        &mp,
        &keys,
        progress,
    )?;
    let is_test = split_trials(
        &trials,
        PipelineParams::default().evaluation.test_fraction,
        seed,
    );
    let test: Vec<usize> = (0..trials.len())
        .filter(|&i| is_test[i])
        .map(|i| trials[i].meta.index)
        .collect();
    run_sweep(loaded, &pipes, &test, seed, param, values, model, progress)
}
