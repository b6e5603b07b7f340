//! Train + evaluate in one call, for the `reproduce` and `sweep` commands:
//! (model kind, feature set, window, reduction) on a loaded set of trials
//! gives a serialisable [`Metrics`] without shelling out.

use classifiers::{AnyModel, ModelKind, ModelParams, TrainSet};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::eval::{evaluate, Metrics};
use crate::features::FeatureSet;
use crate::pipeline::{train, Pipeline, PipelineParams};
use crate::reduce::ReduceSpec;
use crate::{Result, Trial};

/// Fits a classifier of `kind` on a training set with the classifiers
/// crate's default hyper-parameters (the paper's choices).
pub fn fit_model(kind: ModelKind, ts: &TrainSet, rng: &mut ChaCha8Rng) -> Result<AnyModel> {
    fit_model_with(kind, &ModelParams::default(), ts, rng)
}

/// Fits a classifier of `kind` with explicit hyper-parameters.
pub fn fit_model_with(
    kind: ModelKind,
    params: &ModelParams,
    ts: &TrainSet,
    rng: &mut ChaCha8Rng,
) -> Result<AnyModel> {
    Ok(classifiers::fit(kind, params, ts, rng)?)
}

/// One experiment: what to vary over the paper's defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExperimentConfig {
    /// Model family.
    pub model: ModelKind,
    /// Feature set.
    pub feature_set: FeatureSet,
    /// Window length, samples.
    pub window: usize,
    /// Reduction.
    pub reduce: ReduceSpec,
    /// Seed of split, sampling and fitting.
    pub seed: u64,
}

/// An experiment's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExperimentResult {
    /// What was run.
    pub config: ExperimentConfig,
    /// The metrics on the test interactions.
    pub metrics: Metrics,
}

/// Trains on the training interactions and evaluates on the test ones with
/// `base` parameters overridden by `cfg`.
pub fn run_experiment(
    trials: &[Trial],
    base: &PipelineParams,
    cfg: &ExperimentConfig,
) -> Result<ExperimentResult> {
    run_experiment_with(trials, base, cfg, |ts, rng| fit_model(cfg.model, ts, rng)).map(|(r, _)| r)
}

/// [`run_experiment`] with a custom fitting function; also returns the
/// fitted pipeline.
pub fn run_experiment_with<M, F>(
    trials: &[Trial],
    base: &PipelineParams,
    cfg: &ExperimentConfig,
    fit: F,
) -> Result<(ExperimentResult, Pipeline<M>)>
where
    M: classifiers::Classifier,
    F: FnOnce(&TrainSet, &mut ChaCha8Rng) -> Result<M>,
{
    let mut params = *base;
    params.features.set = cfg.feature_set;
    params.features.window = cfg.window;
    params.reduce = cfg.reduce;
    let (pipe, prep) = train(trials, &params, cfg.seed, fit)?;
    let metrics = evaluate(&pipe, trials, &prep)?;
    Ok((
        ExperimentResult {
            config: *cfg,
            metrics,
        },
        pipe,
    ))
}
