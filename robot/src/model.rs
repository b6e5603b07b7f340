//! A recognizer for the `recognizer` controller trained in-process on
//! human-human trials (what `comanip train` does from a dataset folder),
//! for `comanip reproduce`, the tests and the bench.

use rayon::prelude::*;
use recognizer::classifiers::{AnyModel, ModelKind, ModelParams};
use recognizer::pipeline::{train, PipelineParams};
use recognizer::{Pipeline, Trial};
use sim::TrialSpec;

use crate::Error;

/// Simulates the human-human trials `specs` and trains the paper's best
/// configuration on them (AdaBoost, feature set 1, window 60, LDA; the
/// pipeline's labels; the split and fitting seeded by `seed`).
pub fn train_on_human_trials(specs: &[TrialSpec], seed: u64) -> Result<Pipeline<AnyModel>, Error> {
    let trials: Vec<Trial> = specs
        .par_iter()
        .map(|s| -> Result<Trial, Error> {
            let o = sim::run_trial(s)?;
            let meta = o.meta(s);
            let mut recording = o.recording;
            recording.tray = None;
            Ok(Trial {
                meta,
                recording,
                truth: Some(o.truth),
            })
        })
        .collect::<Result<_, _>>()?;
    let params = PipelineParams::default();
    let mp = ModelParams::default();
    let (pipe, _) = train(&trials, &params, seed, |ts, rng| {
        Ok(recognizer::classifiers::fit(
            ModelKind::Adaboost,
            &mp,
            ts,
            rng,
        )?)
    })
    .map_err(|e| Error::Param {
        field: "model".into(),
        message: format!("training the recognizer: {e}"),
    })?;
    Ok(pipe)
}
