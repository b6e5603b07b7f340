//! Multiclass classifiers of the ICMI'23 intent recognizer (paper section
//! 3.2), behind one [`Classifier`] trait so that the recognizer's pipeline,
//! evaluation and online recognizer do not care which model they run.
//!
//! Data flow: the recognizer turns windows into a row-major feature matrix
//! ([`TrainSet`]), a `…Params` type is validated into a checked one and
//! fitted with an explicit RNG (linfa's `ParamGuard`/`Fit` style), and the
//! fitted model scores one feature row at a time without allocating:
//!
//! ```text
//! TrainSet ──► XParams::check() ──► XValidParams::fit(&TrainSet, &mut rng) ──► XModel
//! XModel::scores(&row, &mut out)  (per window, no allocation)
//! AnyModel: the serialisable union of all models, used for model files
//! ```
//!
//! Models: AdaBoost.M2 over weighted decision stumps ([`adaboost`]), SVM with
//! a Gaussian kernel and one-vs-all ECOC ([`svm`]), random forest of CART
//! trees ([`forest`]), and an L-BFGS-trained ReLU MLP whose shape is chosen by
//! Bayesian optimisation ([`mlp`], [`bayesopt`]). [`cv`] holds the grouped,
//! stratified k-fold used for every tuning (windows of one interaction never
//! straddle folds).
#![warn(missing_docs)]

pub mod adaboost;
pub mod bayesopt;
pub mod cv;
mod error;
pub mod forest;
pub mod mlp;
mod model;
pub mod svm;
mod train_set;
pub mod tree;

pub use error::{Error, Result};
pub use model::{argmax, AnyModel, Classifier, ModelKind};
pub use train_set::TrainSet;

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The hyper-parameters of every model family, one field per family; the
/// [`ModelKind`] handed to [`fit`] picks the one used. Missing fields take
/// their `Default` (the paper's choices) when deserialised.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelParams {
    /// AdaBoost.M2.
    pub adaboost: adaboost::AdaBoostParams,
    /// Random forest.
    pub forest: forest::ForestParams,
    /// SVM-ECOC (placeholder until `svm::SvmParams` lands).
    pub svm: PendingParams,
    /// MLP (placeholder until `mlp::MlpParams` lands).
    pub mlp: PendingParams,
}

/// Stand-in for the parameters of a model family not implemented yet.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PendingParams {}

/// Validates the parameters of `kind` in `params` and fits that model on
/// `data` with the caller's RNG.
pub fn fit(
    kind: ModelKind,
    params: &ModelParams,
    data: &TrainSet,
    rng: &mut ChaCha8Rng,
) -> Result<AnyModel> {
    Ok(match kind {
        ModelKind::Adaboost => AnyModel::Adaboost(params.adaboost.check()?.fit(data, rng)?),
        ModelKind::Forest => AnyModel::Forest(params.forest.check()?.fit(data, rng)?),
        ModelKind::Svm => return Err(Error::Fit("svm not implemented yet".into())),
        ModelKind::Mlp => return Err(Error::Fit("mlp not implemented yet".into())),
    })
}
