//! `comanip train`: annotate, sample, reduce and fit an intent recognizer on
//! a dataset's training interactions; write a versioned model file.

use std::path::{Path, PathBuf};

use anyhow::Context;
use experiments::run::Progress;
use recognizer::classifiers::ModelParams;
use recognizer::pipeline::{train, PipelineParams};
use recognizer::ModelFile;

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
    /// Dimensionality reduction: none, pca:K, lda, lda:K or auto (lda for
    /// feature sets 1-3, none for relative, whose 3-class scorer LDA would
    /// cut to 2 dimensions).
    #[arg(long, default_value = "auto")]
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

/// Model hyper-parameters from a TOML file, or the defaults.
fn model_params(path: Option<&Path>) -> anyhow::Result<ModelParams> {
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
    let params =
        PipelineParams::with_options(&args.feature_set, args.window, &args.reduce, &args.labels)?;
    let mp = model_params(args.params.as_deref())?;
    anyhow::ensure!(
        args.strength_horizon.is_finite() && args.strength_horizon >= 0.0,
        "--strength-horizon: {} s, expected a number of seconds >= 0",
        args.strength_horizon
    );
    // Progress on stderr (the tuning's cross-validated evaluations can take
    // minutes); stdout and the model file are unchanged.
    let progress = Progress::new("train");
    let trials = recognizer::load_dataset(&args.data)?;
    progress.say(format!(
        "{} interactions from {}",
        trials.len(),
        args.data.display()
    ));
    if args.strength_horizon > 0.0 {
        // Before the minutes of training: the same split `train` makes.
        let is_test =
            recognizer::pipeline::split_trials(&trials, params.evaluation.test_fraction, args.seed);
        let train_pos: Vec<usize> = (0..trials.len()).filter(|&i| !is_test[i]).collect();
        recognizer::strength::check_horizon_fits(
            &trials,
            &train_pos,
            args.strength_horizon,
            "training",
        )?;
    }
    let mut tuned = None;
    let stage = format!("tuning {kind}: cross-validated evaluations");
    let (mut pipe, prep) = train(&trials, &params, args.seed, |ts, rng| {
        progress.say(format!(
            "fitting {kind} on {} windows x {} features",
            ts.len(),
            ts.n_features
        ));
        let on_eval = |done, total| progress.step(&stage, done, total);
        let (model, t) = recognizer::classifiers::fit_reporting(kind, &mp, ts, rng, &on_eval)?;
        tuned = t;
        Ok(model)
    })?;
    if args.strength_horizon > 0.0 {
        let stage = format!("tuning the {kind} intent-strength recognizer");
        pipe.strength = Some(recognizer::strength::train_strength(
            &trials,
            &prep,
            &params.action_phase,
            args.strength_horizon,
            args.seed,
            |ts, rng| {
                progress.say(format!(
                    "fitting the {kind} intent-strength recognizer on {} windows",
                    ts.len()
                ));
                let on_eval = |done, total| progress.step(&stage, done, total);
                Ok(recognizer::classifiers::fit_reporting(kind, &mp, ts, rng, &on_eval)?.0)
            },
        )?);
    }
    ModelFile::new(pipe.clone(), mp)
        .save(&args.out)
        .with_context(|| format!("cannot write model {}", args.out.display()))?;
    progress.say("done");
    outln!("{}", pipe.training_summary(kind, &prep, &args.out))?;
    // Say what the model's own tuning chose, and when it kept the default.
    if let Some(t) = tuned {
        outln!("{t}")?;
    }
    Ok(())
}
