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
//! part of [`ModelParams`] and fits it into an [`AnyModel`]; [`tune`] runs
//! only the hyper-parameter search of the models that tune themselves (SVM,
//! MLP) and [`fit_reporting`] fits and says what the search chose
//! ([`Tuned`], including when it kept the default) and tells a callback of
//! each evaluation of the search (progress). [`tree`] holds the forest's weighted CART trees and the
//! once-per-fit column sort that AdaBoost's stumps also use.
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

/// What a model's own hyper-parameter tuning chose ([`tune`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tuned {
    /// SVM: kernel scale and `C`.
    Svm(svm::SvmChoice),
    /// MLP: layer factors and `lambda`.
    Mlp(mlp::MlpChoice),
}

impl Tuned {
    /// The untuned values were kept (no candidate scored better in
    /// cross-validation).
    #[must_use]
    pub fn kept_default(&self) -> bool {
        match self {
            Tuned::Svm(c) => c.kept_default,
            Tuned::Mlp(c) => c.kept_default,
        }
    }

    /// `params` with this choice frozen in and tuning off, so that a fit
    /// with them gives the same hyper-parameters without searching. The SVM's
    /// kernel scale is kept relative to the automatic scale of the data it was
    /// tuned on, so it carries over to data of another scale.
    #[must_use]
    pub fn freeze(&self, params: &ModelParams) -> ModelParams {
        let mut out = params.clone();
        match self {
            Tuned::Svm(c) => {
                out.svm.kernel_scale = svm::KernelScale::Relative(c.scale / c.auto_scale);
                out.svm.box_constraint = c.box_constraint;
                out.svm.tuning = svm::SvmTuning::None;
            }
            Tuned::Mlp(c) => {
                out.mlp.a1 = c.a1;
                out.mlp.a2 = c.a2;
                out.mlp.lambda = c.lambda;
                out.mlp.tuning = mlp::MlpTuning::None;
            }
        }
        out
    }
}

impl std::fmt::Display for Tuned {
    /// One line for a report, e.g. `svm: tuning kept the default (the
    /// automatic kernel scale, C = 1.0000)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Tuned::Svm(c) if c.kept_default => write!(
                f,
                "svm: tuning kept the default (kernel scale {:.4}, C = {:.4}): no candidate scored better in cross-validation",
                c.scale, c.box_constraint
            ),
            Tuned::Svm(c) => write!(
                f,
                "svm: tuning chose kernel scale {:.4} ({:.4} x the automatic scale), C = {:.4}",
                c.scale,
                c.scale / c.auto_scale,
                c.box_constraint
            ),
            Tuned::Mlp(c) if c.kept_default => write!(
                f,
                "mlp: tuning kept the default (a1 = {:.4}, a2 = {:.4}, lambda = {:.3e}): no candidate scored better in cross-validation",
                c.a1, c.a2, c.lambda
            ),
            Tuned::Mlp(c) => write!(
                f,
                "mlp: tuning chose a1 = {:.4}, a2 = {:.4}, lambda = {:.3e}",
                c.a1, c.a2, c.lambda
            ),
        }
    }
}

/// Whether `kind` tunes its own hyper-parameters with `params` (SVM and MLP
/// unless their tuning is off).
#[must_use]
pub fn tunes(kind: ModelKind, params: &ModelParams) -> bool {
    match kind {
        ModelKind::Svm => params.svm.tuning != svm::SvmTuning::None,
        ModelKind::Mlp => params.mlp.tuning != mlp::MlpTuning::None,
        ModelKind::Adaboost | ModelKind::Forest => false,
    }
}

/// Runs the hyper-parameter search that [`fit`] would run for `kind`, without
/// the final fit; `None` for a model that does not tune itself
/// ([`tunes`]). With the same `rng` state it chooses what [`fit`] fits with.
pub fn tune(
    kind: ModelKind,
    params: &ModelParams,
    data: &TrainSet,
    rng: &mut ChaCha8Rng,
) -> Result<Option<Tuned>> {
    if !tunes(kind, params) {
        return Ok(None);
    }
    Ok(match kind {
        ModelKind::Svm => Some(Tuned::Svm(params.svm.check()?.tune(
            data,
            rng,
            &|_, _| {},
        )?)),
        ModelKind::Mlp => Some(Tuned::Mlp(params.mlp.check()?.tune(
            data,
            rng,
            &|_, _| {},
        )?)),
        ModelKind::Adaboost | ModelKind::Forest => None,
    })
}

/// [`fit`], also returning what the tuning chose (`None` for a model that
/// does not tune itself): the same model, from one search. `on_eval` is told
/// of each cross-validated evaluation of the tuning (never for a model that
/// does not tune itself), for a progress line while the search runs; it
/// changes neither the model nor the choice.
pub fn fit_reporting(
    kind: ModelKind,
    params: &ModelParams,
    data: &TrainSet,
    rng: &mut ChaCha8Rng,
    on_eval: bayesopt::OnEval<'_>,
) -> Result<(AnyModel, Option<Tuned>)> {
    match kind {
        ModelKind::Svm if tunes(kind, params) => {
            let p = params.svm.check()?;
            let c = p.tune(data, rng, on_eval)?;
            Ok((AnyModel::Svm(p.fit_chosen(data, &c)?), Some(Tuned::Svm(c))))
        }
        ModelKind::Mlp if tunes(kind, params) => {
            let p = params.mlp.check()?;
            let c = p.tune(data, rng, on_eval)?;
            Ok((
                AnyModel::Mlp(p.fit_chosen(data, &c, rng)?),
                Some(Tuned::Mlp(c)),
            ))
        }
        _ => Ok((fit(kind, params, data, rng)?, None)),
    }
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

    /// Two noisy 2-feature classes of 10 groups, for the tuning tests.
    fn noisy() -> TrainSet {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let n = 80;
        let y: Vec<usize> = (0..n).map(|i| i % 2).collect();
        let x: Vec<f64> = (0..n)
            .flat_map(|i| {
                let c = y[i] as f64;
                [
                    c + rand::Rng::random_range(&mut rng, -0.9..0.9),
                    rand::Rng::random_range(&mut rng, -1.0..1.0),
                ]
            })
            .collect();
        TrainSet::new(x, 2, y, 2, (0..n).map(|i| (i / 8) as u32).collect()).unwrap()
    }

    /// Short searches: 6 Bayesian evaluations for the SVM, 4 for the MLP.
    fn short_searches() -> ModelParams {
        let mut p = ModelParams::default();
        p.svm.tuning = svm::SvmTuning::Bayes {
            n_evals: 6,
            scale_lo: 0.1,
            scale_hi: 10.0,
            c_lo: 0.01,
            c_hi: 100.0,
        };
        p.mlp.tuning = mlp::MlpTuning::Bayes {
            n_evals: 4,
            tune_lambda: false,
            lambda_lo: 1e-6,
            lambda_hi: 1e-1,
        };
        p
    }

    /// `fit_reporting` with seed 3 and a callback that ignores the progress.
    fn fit_quietly(kind: ModelKind, p: &ModelParams, data: &TrainSet) -> (AnyModel, Option<Tuned>) {
        fit_reporting(kind, p, data, &mut ChaCha8Rng::seed_from_u64(3), &|_, _| {}).unwrap()
    }

    /// `fit_reporting` is `fit` (same model from the same RNG), and `tune`
    /// chooses what it reports, without fitting.
    #[test]
    fn tuning_reports_what_the_fit_used() {
        let data = noisy();
        let p = short_searches();
        for kind in [ModelKind::Svm, ModelKind::Mlp] {
            let json = |m: &AnyModel| serde_json::to_string(m).unwrap();
            let plain = fit(kind, &p, &data, &mut ChaCha8Rng::seed_from_u64(3)).unwrap();
            let (reported, tuned) = fit_quietly(kind, &p, &data);
            assert_eq!(json(&plain), json(&reported), "{kind}");
            let tuned = tuned.unwrap();
            let searched = tune(kind, &p, &data, &mut ChaCha8Rng::seed_from_u64(3))
                .unwrap()
                .unwrap();
            assert_eq!(tuned, searched, "{kind}");
            match (&reported, tuned) {
                (AnyModel::Svm(m), Tuned::Svm(c)) => {
                    assert_eq!(
                        (m.kernel_scale(), m.box_constraint()),
                        (c.scale, c.box_constraint)
                    );
                }
                (AnyModel::Mlp(m), Tuned::Mlp(c)) => assert_eq!(m.hyper(), (c.a1, c.a2, c.lambda)),
                other => panic!("{other:?}"),
            }
            // Frozen, the choice needs no search.
            let frozen = tuned.freeze(&p);
            assert!(!tunes(kind, &frozen), "{kind}");
            assert_eq!(
                tune(kind, &frozen, &data, &mut ChaCha8Rng::seed_from_u64(3)).unwrap(),
                None
            );
        }
        assert_eq!(
            tune(
                ModelKind::Adaboost,
                &p,
                &data,
                &mut ChaCha8Rng::seed_from_u64(3)
            )
            .unwrap(),
            None
        );
    }

    /// The observed fit tells of every evaluation of the search, in order,
    /// and fits the same model as the silent one (the callback changes
    /// nothing); a model that does not tune itself tells of none.
    #[test]
    fn observed_tuning_counts_each_evaluation_and_fits_the_same_model() {
        let data = noisy();
        let mut p = short_searches();
        let json = |m: &AnyModel| serde_json::to_string(m).unwrap();
        for (kind, n) in [
            (ModelKind::Svm, 6),
            (ModelKind::Mlp, 4),
            (ModelKind::Adaboost, 0),
        ] {
            let seen = std::sync::Mutex::new(Vec::new());
            let (observed, tuned) = fit_reporting(
                kind,
                &p,
                &data,
                &mut ChaCha8Rng::seed_from_u64(3),
                &|done, total| seen.lock().unwrap().push((done, total)),
            )
            .unwrap();
            let (silent, silent_tuned) = fit_quietly(kind, &p, &data);
            assert_eq!(json(&observed), json(&silent), "{kind}");
            assert_eq!(tuned, silent_tuned, "{kind}");
            let expected: Vec<(usize, usize)> = (1..=n).map(|k| (k, n)).collect();
            assert_eq!(seen.into_inner().unwrap(), expected, "{kind}");
        }
        // a grid search counts its candidates
        p.svm.tuning = svm::SvmTuning::Grid {
            scales: vec![0.5, 1.0],
            cs: vec![1.0, 10.0, 100.0],
        };
        let seen = std::sync::Mutex::new(Vec::new());
        fit_reporting(
            ModelKind::Svm,
            &p,
            &data,
            &mut ChaCha8Rng::seed_from_u64(3),
            &|done, total| seen.lock().unwrap().push((done, total)),
        )
        .unwrap();
        let expected: Vec<(usize, usize)> = (1..=6).map(|k| (k, 6)).collect();
        assert_eq!(seen.into_inner().unwrap(), expected);
    }

    /// A search whose only candidate is the default keeps it, and says so.
    #[test]
    fn tuning_that_changes_nothing_says_so() {
        let data = noisy();
        let mut p = ModelParams::default();
        p.svm.tuning = svm::SvmTuning::Grid {
            scales: vec![1.0],
            cs: vec![p.svm.box_constraint],
        };
        let t = tune(ModelKind::Svm, &p, &data, &mut ChaCha8Rng::seed_from_u64(3))
            .unwrap()
            .unwrap();
        assert!(t.kept_default(), "{t:?}");
        assert!(t.to_string().contains("tuning kept the default"), "{t}");
        p.svm.tuning = svm::SvmTuning::Grid {
            scales: vec![0.05],
            cs: vec![p.svm.box_constraint],
        };
        let t = tune(ModelKind::Svm, &p, &data, &mut ChaCha8Rng::seed_from_u64(3))
            .unwrap()
            .unwrap();
        assert!(!t.kept_default(), "{t:?}");
        assert!(t.to_string().contains("tuning chose kernel scale"), "{t}");
    }
}
