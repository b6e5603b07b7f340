//! Behaviour of the SVM-ECOC: accuracy on separable data, determinism over
//! thread counts, save/load, parameter validation, decoding invariants.

use classifiers::svm::{ecoc_decode, BinaryLoss, KernelScale, SvmModel, SvmParams, SvmTuning};
use classifiers::{AnyModel, Classifier, TrainSet};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::common::{accuracy, assert_same_scores, on_threads};
use classifiers::argmax;

/// `k` Gaussian blobs on a circle of radius `r` in 2-D plus one noise
/// feature; groups of 10 consecutive windows.
fn blobs(n: usize, k: usize, r: f64, seed: u64) -> TrainSet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut x = Vec::new();
    let mut y = Vec::new();
    for i in 0..n {
        let c = (i / 10) % k;
        let a = c as f64 * std::f64::consts::TAU / k as f64;
        let g = |rng: &mut ChaCha8Rng| {
            rng.random::<f64>() + rng.random::<f64>() + rng.random::<f64>() - 1.5
        };
        x.push(r * a.cos() + g(&mut rng));
        x.push(r * a.sin() + g(&mut rng));
        x.push(g(&mut rng));
        y.push(c);
    }
    let groups = (0..n).map(|i| (i / 10) as u32).collect();
    TrainSet::new(x, 3, y, k, groups).unwrap()
}

#[test]
fn svm_classifies_separated_blobs() {
    let train = blobs(600, 4, 3.0, 1);
    let test = blobs(400, 4, 3.0, 2);
    let m = SvmParams::fixed(KernelScale::Auto, 1.0)
        .check()
        .unwrap()
        .fit(&train, &mut ChaCha8Rng::seed_from_u64(0))
        .unwrap();
    assert_eq!(m.n_learners(), 4);
    let acc = accuracy(&m, &test);
    assert!(acc > 0.97, "accuracy {acc}");
    // Separated blobs need few support vectors.
    assert!(m.n_support() < train.len() / 2, "{} SVs", m.n_support());
}

#[test]
fn svm_overlapping_blobs_beat_chance_clearly() {
    let train = blobs(800, 3, 1.0, 3);
    let test = blobs(600, 3, 1.0, 4);
    let m = SvmParams::fixed(KernelScale::Auto, 1.0)
        .check()
        .unwrap()
        .fit(&train, &mut ChaCha8Rng::seed_from_u64(0))
        .unwrap();
    let acc = accuracy(&m, &test);
    // Bayes rate of this problem is ≈ 0.8; chance is 1/3.
    assert!(acc > 0.65 && acc < 0.95, "accuracy {acc}");
}

#[test]
fn svm_tuning_is_identical_for_one_and_two_threads() {
    let train = blobs(300, 3, 1.5, 5);
    let params = SvmParams::default()
        .tuning(SvmTuning::Grid {
            scales: vec![0.5, 1.0, 2.0],
            cs: vec![0.3, 3.0],
        })
        .check()
        .unwrap();
    let fit = |threads: usize| -> String {
        on_threads(threads, || {
            serde_json::to_string(
                &params
                    .fit(&train, &mut ChaCha8Rng::seed_from_u64(9))
                    .unwrap(),
            )
            .unwrap()
        })
    };
    assert_eq!(fit(1), fit(2));
}

#[test]
fn svm_bayes_tuning_finds_a_good_model() {
    let train = blobs(400, 3, 1.5, 6);
    let test = blobs(400, 3, 1.5, 7);
    let params = SvmParams::default()
        .tuning(SvmTuning::Bayes {
            n_evals: 6,
            scale_lo: 0.1,
            scale_hi: 10.0,
            c_lo: 0.1,
            c_hi: 100.0,
        })
        .check()
        .unwrap();
    let m = params
        .fit(&train, &mut ChaCha8Rng::seed_from_u64(3))
        .unwrap();
    let acc = accuracy(&m, &test);
    assert!(
        acc > 0.8,
        "accuracy {acc} at scale {} C {}",
        m.kernel_scale(),
        m.box_constraint()
    );
}

#[test]
fn svm_round_trip_gives_identical_predictions() {
    let train = blobs(300, 3, 1.5, 8);
    let m = SvmParams::fixed(KernelScale::Fixed(1.3), 2.0)
        .check()
        .unwrap()
        .fit(&train, &mut ChaCha8Rng::seed_from_u64(0))
        .unwrap();
    let json = serde_json::to_string(&AnyModel::Svm(m.clone())).unwrap();
    let back: AnyModel = serde_json::from_str(&json).unwrap();
    let AnyModel::Svm(ref inner) = back else {
        panic!("wrong kind")
    };
    inner.validate().unwrap();
    assert_same_scores(&m, &back, &train);
    let back2: SvmModel = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
    assert_eq!(back2, m);
}

#[test]
fn svm_rejects_bad_parameters_and_data() {
    assert!(SvmParams::fixed(KernelScale::Fixed(0.0), 1.0)
        .check()
        .is_err());
    assert!(SvmParams::fixed(KernelScale::Auto, -1.0).check().is_err());
    assert!(SvmParams::default()
        .tuning(SvmTuning::Grid {
            scales: vec![],
            cs: vec![1.0]
        })
        .check()
        .is_err());
    let one_class = TrainSet::new(vec![0.0, 1.0], 1, vec![0, 0], 1, vec![0, 1]).unwrap();
    let p = SvmParams::fixed(KernelScale::Auto, 1.0).check().unwrap();
    assert!(p
        .fit(&one_class, &mut ChaCha8Rng::seed_from_u64(0))
        .is_err());
    // Fewer groups than folds: a clear error, no panic.
    let few = TrainSet::new(
        vec![0.0, 1.0, 2.0, 3.0],
        1,
        vec![0, 1, 0, 1],
        2,
        vec![0, 0, 1, 1],
    )
    .unwrap();
    let err = SvmParams::default()
        .check()
        .unwrap()
        .fit(&few, &mut ChaCha8Rng::seed_from_u64(0))
        .unwrap_err();
    assert!(err.to_string().contains("folds"), "{err}");
}

#[test]
fn svm_class_missing_from_training_still_predicts() {
    // Class 2 declared but absent: its learner is constant and never wins.
    let mut d = blobs(200, 2, 3.0, 9);
    d.n_classes = 3;
    let m = SvmParams::fixed(KernelScale::Auto, 1.0)
        .check()
        .unwrap()
        .fit(&d, &mut ChaCha8Rng::seed_from_u64(0))
        .unwrap();
    for i in 0..d.len() {
        assert_ne!(m.predict(d.row(i)), 2);
    }
}

proptest! {
    /// One-vs-all with the linear loss decodes to the arg-max learner score
    /// (`L_k = (K + Σ s − 2 s_k) / 2K`).
    #[test]
    fn one_vs_all_linear_decoding_is_argmax(scores in prop::collection::vec(-5.0f64..5.0, 2..10)) {
        let k = scores.len();
        let mut code = vec![-1i8; k * k];
        for i in 0..k { code[i * k + i] = 1; }
        let mut out = vec![0.0; k];
        ecoc_decode(&code, &scores, BinaryLoss::Linear, &mut out);
        let best = argmax(&scores);
        prop_assert_eq!(argmax(&out), best);
    }

    /// Hinge decoding agrees with the arg-max while all scores lie in [−1, 1].
    #[test]
    fn one_vs_all_hinge_decoding_in_margin_is_argmax(scores in prop::collection::vec(-1.0f64..1.0, 2..10)) {
        let k = scores.len();
        let mut code = vec![-1i8; k * k];
        for i in 0..k { code[i * k + i] = 1; }
        let mut out = vec![0.0; k];
        ecoc_decode(&code, &scores, BinaryLoss::Hinge, &mut out);
        prop_assert_eq!(argmax(&out), argmax(&scores));
    }
}

#[test]
fn svm_and_mlp_fit_through_model_params() {
    use classifiers::{fit, ModelKind, ModelParams};
    let train = blobs(200, 2, 3.0, 10);
    let p: ModelParams = serde_json::from_str(
        r#"{"svm": {"box_constraint": 2.0, "tuning": "none", "kernel_scale": {"fixed": 1.5}},
            "mlp": {"a1": 2.0, "max_iter": 50, "tuning": "none"}}"#,
    )
    .unwrap();
    assert_eq!(p.svm.kernel_scale, KernelScale::Fixed(1.5));
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    for kind in [ModelKind::Svm, ModelKind::Mlp] {
        let m = fit(kind, &p, &train, &mut rng).unwrap();
        assert_eq!(m.kind(), kind);
        m.validate().unwrap();
        assert!(accuracy(&m, &train) > 0.95, "{kind}");
    }
    let bad: ModelParams = serde_json::from_str(r#"{"svm": {"box_constraint": 0.0}}"#).unwrap();
    assert!(fit(ModelKind::Svm, &bad, &train, &mut rng).is_err());
}

#[test]
fn svm_tuning_never_scores_below_the_untuned_default_in_cross_validation() {
    use classifiers::bayesopt::cv_loss;
    use classifiers::cv::grouped_stratified_kfold;
    // Small, overlapping data: cross-validation is noisy, the setting where
    // tuning without the default as a candidate could return a worse point.
    for seed in 0..4u64 {
        let train = blobs(120, 3, 1.2, 40 + seed);
        let tuned = SvmParams::default()
            .tuning(SvmTuning::Bayes {
                n_evals: 4,
                scale_lo: 0.1,
                scale_hi: 10.0,
                c_lo: 0.1,
                c_hi: 100.0,
            })
            .check()
            .unwrap()
            .fit(&train, &mut ChaCha8Rng::seed_from_u64(seed))
            .unwrap();
        // the same folds the tuning drew first from its RNG
        let folds = grouped_stratified_kfold(
            &train.groups,
            &train.y,
            5,
            &mut ChaCha8Rng::seed_from_u64(seed),
        )
        .unwrap();
        let loss = |scale: KernelScale, c: f64| {
            let p = SvmParams::fixed(scale, c).check().unwrap();
            cv_loss(&train, &folds, |t| {
                p.fit(t, &mut ChaCha8Rng::seed_from_u64(0))
            })
            .unwrap()
        };
        // the untuned model: the automatic scale of the whole training set
        let default = loss(
            KernelScale::Fixed(classifiers::svm::auto_scale(&train)),
            1.0,
        );
        let chosen = loss(
            KernelScale::Fixed(tuned.kernel_scale()),
            tuned.box_constraint(),
        );
        assert!(
            chosen <= default,
            "seed {seed}: tuned CV loss {chosen} > default {default} (scale {}, C {})",
            tuned.kernel_scale(),
            tuned.box_constraint()
        );
    }
}
