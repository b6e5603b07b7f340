//! `comanip train`: annotate, sample, reduce and fit an intent recognizer on
//! a dataset's training interactions; write a versioned model file.

use std::path::{Path, PathBuf};

use anyhow::Context;
use rayon::prelude::*;
use recognizer::classifiers::ModelParams;
use recognizer::pipeline::{train, PipelineParams};
use recognizer::reduce::ReduceSpec;
use recognizer::{FeatureSet, ModelFile, Trial};

/// Arguments of `comanip train`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dataset directory (manifest.json + one Parquet file per trial).
    #[arg(long)]
    pub data: PathBuf,
    /// Model family: adaboost, svm, forest or mlp.
    #[arg(long)]
    pub model: recognizer::classifiers::ModelKind,
    /// Feature set: 1, 2 or 3 of the paper's Table 1, or relative (layout
    /// free: the model scores each candidate goal with the same features, so
    /// it runs on any number and placement of goals).
    #[arg(long, default_value = "1")]
    pub feature_set: String,
    /// Window length in samples (paper: 20, 40, 60, 80).
    #[arg(long, default_value_t = 60)]
    pub window: usize,
    /// Dimensionality reduction: none, pca:K, lda or lda:K.
    #[arg(long, default_value = "lda")]
    pub reduce: String,
    /// Label source: pipeline (the paper's annotation) or truth (simulator
    /// ground truth).
    #[arg(long, default_value = "pipeline")]
    pub labels: String,
    /// Seed of the split, the sampling and the fitting.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Hyper-parameters of the models (TOML with sections `[adaboost]`,
    /// `[svm]`, `[forest]`, `[mlp]`; unlisted keys keep their defaults, e.g.
    /// `[svm] tuning = "none"` to skip the cross-validated tuning). Default:
    /// the paper's choices.
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Seconds from the action start over which the intent-strength
    /// recognizer (hard / soft / follower, same model family) reads the
    /// signals; 0 trains none.
    #[arg(long, default_value_t = 0.5)]
    pub strength_horizon: f64,
    /// Model file to write (JSON).
    #[arg(long)]
    pub out: PathBuf,
}

/// Loads every trial of a dataset directory (tray signals dropped: the
/// recognizer does not use them).
pub fn load_trials(dir: &Path) -> anyhow::Result<Vec<Trial>> {
    let ds = recording::dataset::Dataset::open(dir)
        .with_context(|| format!("cannot open dataset {}", dir.display()))?;
    let metas = ds.trials().to_vec();
    anyhow::ensure!(!metas.is_empty(), "dataset {} has no trials", dir.display());
    metas
        .par_iter()
        .enumerate()
        .map(|(i, m)| {
            let (mut recording, truth) = ds
                .load(i)
                .with_context(|| format!("cannot load trial `{}` of {}", m.id, dir.display()))?;
            recording.tray = None;
            Ok(Trial {
                meta: m.clone(),
                recording,
                truth,
            })
        })
        .collect()
}

/// Pipeline parameters from the common command-line options.
pub fn params_from(
    feature_set: &str,
    window: usize,
    reduce: &str,
    labels: &str,
) -> anyhow::Result<PipelineParams> {
    let mut p = PipelineParams::default();
    p.features.set = feature_set.parse::<FeatureSet>()?;
    p.features.window = window;
    p.reduce = reduce.parse::<ReduceSpec>()?;
    p.labels = labels.parse()?;
    p.check()?;
    Ok(p)
}

/// Model hyper-parameters from a TOML file, or the defaults.
pub fn model_params(path: Option<&Path>) -> anyhow::Result<ModelParams> {
    let Some(path) = path else {
        return Ok(ModelParams::default());
    };
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read model parameters {}", path.display()))?;
    toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let kind = args.model;
    let params = params_from(&args.feature_set, args.window, &args.reduce, &args.labels)?;
    let mp = model_params(args.params.as_deref())?;
    let trials = load_trials(&args.data)?;
    let (mut pipe, prep) = train(&trials, &params, args.seed, |ts, rng| {
        Ok(recognizer::classifiers::fit(kind, &mp, ts, rng)?)
    })?;
    anyhow::ensure!(
        args.strength_horizon.is_finite() && args.strength_horizon >= 0.0,
        "--strength-horizon: {} s, expected a number of seconds >= 0",
        args.strength_horizon
    );
    if args.strength_horizon > 0.0 {
        pipe.strength = Some(recognizer::strength::train_strength(
            &trials,
            &prep,
            &params.action_phase,
            args.strength_horizon,
            args.seed,
            |ts, rng| Ok(recognizer::classifiers::fit(kind, &mp, ts, rng)?),
        )?);
    }
    let n_test = prep.is_test.iter().filter(|&&t| t).count();
    ModelFile::new(pipe.clone(), mp)
        .save(&args.out)
        .with_context(|| format!("cannot write model {}", args.out.display()))?;
    println!(
        "trained {kind} on {} training interactions ({} held out), {} windows, {} features -> {} ({}); wrote {}",
        trials.len() - n_test,
        n_test,
        pipe.n_train_windows,
        pipe.feature_names.len(),
        pipe.reducer.out_dim(),
        params.reduce,
        args.out.display()
    );
    Ok(())
}
