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
//! [`fit`] is the one entry point by [`ModelKind`]: it validates that model's
//! part of [`ModelParams`] and fits it into an [`AnyModel`]. [`tree`] holds
//! the weighted CART trees (and the once-per-fit column sort) shared by
//! AdaBoost and the forest.
//!
//! ```
//! use classifiers::{fit, AnyModel, Classifier, ModelKind, ModelParams, TrainSet};
//! use rand::SeedableRng;
//!
//! // 4 samples x 1 feature, 2 classes, 2 interactions.
//! let data = TrainSet::new(vec![0.0, 1.0, 2.0, 3.0], 1, vec![0, 0, 1, 1], 2, vec![0, 0, 1, 1])?;
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
//! let model = fit(ModelKind::Adaboost, &ModelParams::default(), &data, &mut rng)?;
//! let mut scores = [0.0; 2];
//! model.scores(&[2.5], &mut scores); // per class, no allocation
//! assert_eq!(model.predict(&[2.5]), 1);
//! // Model files: serde, then `validate()` after reading.
//! let back: AnyModel = serde_json::from_str(&serde_json::to_string(&model).unwrap()).unwrap();
//! back.validate()?;
//! # Ok::<(), classifiers::Error>(())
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
    /// SVM-ECOC.
    pub svm: svm::SvmParams,
    /// MLP.
    pub mlp: mlp::MlpParams,
}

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
        ModelKind::Svm => AnyModel::Svm(params.svm.check()?.fit(data, rng)?),
        ModelKind::Mlp => AnyModel::Mlp(params.mlp.check()?.fit(data, rng)?),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn model_params_fill_defaults_and_reject_unknown_keys() {
        let p: ModelParams =
            serde_json::from_str(r#"{"adaboost": {"n_rounds": 50}, "forest": {"n_trees": 7}}"#)
                .unwrap();
        assert_eq!(p.adaboost.n_rounds, 50);
        assert_eq!(p.adaboost.learning_rate, 1.0);
        assert_eq!(p.forest.n_trees, 7);
        assert_eq!(p.forest, forest::ForestParams::default().n_trees(7));
        let err = serde_json::from_str::<ModelParams>(r#"{"adaboost": {"rounds": 5}}"#)
            .unwrap_err()
            .to_string();
        assert!(err.contains("rounds"), "{err}");
        let back: ModelParams = serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
        assert_eq!(back, p);
    }

    #[test]
    fn fit_dispatches_and_any_model_round_trips() {
        let x: Vec<f64> = (0..40)
            .map(|i| f64::from(i % 10) + 0.01 * f64::from(i / 20))
            .collect();
        let y: Vec<usize> = (0..40).map(|i| usize::from(i % 10 >= 5)).collect();
        let data = TrainSet::new(x, 1, y, 2, (0..40).map(|i| i / 4).collect()).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for kind in [ModelKind::Adaboost, ModelKind::Forest] {
            let m = fit(kind, &ModelParams::default(), &data, &mut rng).unwrap();
            assert_eq!(m.kind(), kind);
            assert_eq!((m.n_classes(), m.n_features()), (2, 1));
            m.validate().unwrap();
            let json = serde_json::to_string(&m).unwrap();
            let back: AnyModel = serde_json::from_str(&json).unwrap();
            back.validate().unwrap();
            // A corrupted file: a node pointing backwards / a stump feature out of range.
            let broken = json
                .replacen("\"feature\":[0]", "\"feature\":[7]", 1)
                .replacen("\"feature\":0,", "\"feature\":7,", 1);
            assert_ne!(broken, json);
            let broken: AnyModel = serde_json::from_str(&broken).unwrap();
            assert!(broken.validate().is_err(), "{kind}");
            let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
            for i in 0..data.len() {
                m.scores(data.row(i), &mut a);
                back.scores(data.row(i), &mut b);
                assert_eq!(a, b, "{kind}");
                assert_eq!(m.predict(data.row(i)), data.y[i], "{kind}");
            }
        }
        let bad = ModelParams {
            adaboost: adaboost::AdaBoostParams::default().n_rounds(0),
            ..ModelParams::default()
        };
        assert!(matches!(
            fit(ModelKind::Adaboost, &bad, &data, &mut rng),
            Err(Error::InvalidParam {
                name: "n_rounds",
                ..
            })
        ));
    }
}
