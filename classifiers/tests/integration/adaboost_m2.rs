//! AdaBoost.M2 behaviour: separable 3-class data is learned exactly, every
//! kept stump beats chance in pseudo-loss, noisy data generalises, a fit is
//! deterministic and survives a serde round trip.

use classifiers::adaboost::{AdaBoostModel, AdaBoostParams, StumpCriterion};
use classifiers::{Classifier, TrainSet};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::common::assert_same_scores;
use super::synthetic::{gaussian_classes, idle_heavy};

/// Three classes separable by thresholds on different features:
/// class 1 has `x0 > 1`, class 2 has `x1 > 1`, class 0 neither; `x2` is noise.
fn threshold_set(n: usize, seed: u64) -> TrainSet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut x = Vec::new();
    let mut y = Vec::new();
    for i in 0..n {
        let c = i % 3;
        let (a, b) = match c {
            0 => (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)),
            1 => (rng.random_range(1.2..2.0), rng.random_range(0.0..1.0)),
            _ => (rng.random_range(0.0..1.0), rng.random_range(1.2..2.0)),
        };
        x.extend([a, b, rng.random_range(-1.0..1.0)]);
        y.push(c);
    }
    TrainSet::new(x, 3, y, 3, (0..n as u32).collect()).unwrap()
}

/// Four classes in the plane with overlapping Gaussian clouds.
fn noisy_set(n: usize, seed: u64) -> TrainSet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let centres = [(0.0, 0.0), (2.0, 0.0), (0.0, 2.0), (2.0, 2.0)];
    let mut x = Vec::new();
    let mut y = Vec::new();
    for i in 0..n {
        let c = i % 4;
        let g: f64 = rng.sample(rand_distr::StandardNormal);
        let h: f64 = rng.sample(rand_distr::StandardNormal);
        x.extend([centres[c].0 + 0.7 * g, centres[c].1 + 0.7 * h]);
        y.push(c);
    }
    TrainSet::new(x, 2, y, 4, (0..n as u32).collect()).unwrap()
}

fn fit(p: &AdaBoostParams, data: &TrainSet) -> AdaBoostModel {
    p.check()
        .unwrap()
        .fit(data, &mut ChaCha8Rng::seed_from_u64(1))
        .unwrap()
}

fn error_rate(m: &impl Classifier, data: &TrainSet) -> f64 {
    let wrong = (0..data.len())
        .filter(|&i| m.predict(data.row(i)) != data.y[i])
        .count();
    wrong as f64 / data.len() as f64
}

#[test]
fn threshold_classes_reach_zero_training_error() {
    let data = threshold_set(300, 7);
    for crit in [StumpCriterion::PseudoLoss, StumpCriterion::Gini] {
        let m = fit(
            &AdaBoostParams::default().n_rounds(50).criterion(crit),
            &data,
        );
        assert_eq!(error_rate(&m, &data), 0.0, "{crit:?}");
        // The noise feature is never worth a split.
        for t in 0..m.n_stumps() {
            assert_ne!(
                m.stump(t).0,
                2,
                "{crit:?} stump {t} split the noise feature"
            );
        }
    }
}

#[test]
fn every_kept_stump_beats_chance_in_pseudo_loss() {
    let data = noisy_set(400, 3);
    for crit in [StumpCriterion::PseudoLoss, StumpCriterion::Gini] {
        let m = fit(
            &AdaBoostParams::default().n_rounds(100).criterion(crit),
            &data,
        );
        assert!(m.n_stumps() > 1, "{crit:?}");
        for (t, &e) in m.pseudo_losses().iter().enumerate() {
            assert!(e < 0.5, "{crit:?} round {t}: pseudo-loss {e}");
        }
        for &a in m.vote_weights() {
            assert!(a > 0.0 && a.is_finite());
        }
    }
}

#[test]
fn three_blocks_on_one_feature_need_two_boundaries() {
    // Classes 0 | 1 | 2 along x0: one stump cannot separate all three.
    let x: Vec<f64> = (0..90).map(f64::from).collect();
    let y: Vec<usize> = (0..90).map(|i| i / 30).collect();
    let data = TrainSet::new(x, 1, y, 3, vec![0; 90]).unwrap();
    let one = fit(&AdaBoostParams::default().n_rounds(1), &data);
    assert!(error_rate(&one, &data) > 0.2);
    let many = fit(&AdaBoostParams::default().n_rounds(20), &data);
    assert_eq!(error_rate(&many, &data), 0.0);
    let thresholds: Vec<f64> = (0..many.n_stumps()).map(|t| many.stump(t).1).collect();
    assert!(thresholds.contains(&29.5), "{thresholds:?}");
    assert!(thresholds.contains(&59.5), "{thresholds:?}");
}

#[test]
fn noisy_classes_generalise_and_scores_are_normalised() {
    let train = noisy_set(800, 11);
    let test = noisy_set(800, 12);
    let m = fit(&AdaBoostParams::default(), &train);
    // Bayes error of these clouds is about 15 %; chance is 75 %.
    let e = error_rate(&m, &test);
    assert!(e < 0.25, "held-out error {e}");
    let mut s = [0.0; 4];
    for i in 0..test.len() {
        m.scores(test.row(i), &mut s);
        for &v in &s {
            assert!((-1e-12..=1.0 + 1e-12).contains(&v), "{s:?}");
        }
    }
}

#[test]
fn more_rounds_do_not_hurt_training_error_much() {
    let data = noisy_set(600, 5);
    let e10 = error_rate(&fit(&AdaBoostParams::default().n_rounds(10), &data), &data);
    let e200 = error_rate(&fit(&AdaBoostParams::default().n_rounds(200), &data), &data);
    assert!(e200 <= e10 + 0.01, "10 rounds {e10}, 200 rounds {e200}");
}

#[test]
fn learning_rate_shrinks_vote_weights() {
    let data = noisy_set(300, 2);
    let full = fit(&AdaBoostParams::default().n_rounds(1), &data);
    let half = fit(
        &AdaBoostParams::default().n_rounds(1).learning_rate(0.5),
        &data,
    );
    assert!((half.vote_weights()[0] - 0.5 * full.vote_weights()[0]).abs() < 1e-12);
}

#[test]
fn fit_is_deterministic_and_round_trips_through_serde() {
    let data = noisy_set(400, 9);
    let a = fit(&AdaBoostParams::default(), &data);
    let b = fit(&AdaBoostParams::default(), &data);
    assert_eq!(a, b);
    let json = serde_json::to_string(&a).unwrap();
    let back: AdaBoostModel = serde_json::from_str(&json).unwrap();
    assert_same_scores(&a, &back, &data);
}

/// Four overlapping classes in 3-D, idle-heavy like the recognizer's windows
/// (40 % class 0): the benchmark's set (its groups do not matter, AdaBoost
/// does not cross-validate).
fn windows_like(n: usize, seed: u64) -> TrainSet {
    gaussian_classes(n, 3, seed, idle_heavy)
}

#[test]
fn pseudo_loss_stumps_beat_gini_stumps_at_equal_rounds() {
    // Why PseudoLoss is the default: on 6,000 such windows it reached held-out
    // macro-F1 0.586 after 200 rounds against 0.325 for Gini stumps.
    let train = windows_like(2000, 1);
    let test = windows_like(2000, 2);
    let f1 = |crit| {
        let m = fit(
            &AdaBoostParams::default().n_rounds(100).criterion(crit),
            &train,
        );
        let pred: Vec<usize> = (0..test.len()).map(|i| m.predict(test.row(i))).collect();
        classifiers::cv::macro_f1(&test.y, &pred, 4)
    };
    let (pl, gini) = (f1(StumpCriterion::PseudoLoss), f1(StumpCriterion::Gini));
    assert!(pl > gini + 0.1, "pseudo-loss {pl:.3}, gini {gini:.3}");
    assert!(pl > 0.5, "pseudo-loss {pl:.3}");
}

/// The class scores by definition, stump by stump through the public
/// accessors: `Σ_t alpha_t h_t[leaf] / Σ_t alpha_t`.
fn stumpwise_scores(m: &AdaBoostModel, x: &[f64]) -> Vec<f64> {
    let alpha = m.vote_weights();
    let mut out = vec![0.0; m.n_classes()];
    for (t, &a) in alpha.iter().enumerate() {
        let (f, thr, l, r) = m.stump(t);
        let h = if x[f] > thr { r } else { l };
        for (o, &v) in out.iter_mut().zip(h) {
            *o += a * v;
        }
    }
    let inv = 1.0 / alpha.iter().sum::<f64>();
    out.iter().map(|o| o * inv).collect()
}

#[test]
fn scores_and_predictions_match_the_stumpwise_definition_on_every_test_set() {
    let three_blocks = TrainSet::new(
        (0..90).map(f64::from).collect(),
        1,
        (0..90).map(|i| i / 30).collect(),
        3,
        vec![0; 90],
    )
    .unwrap();
    let sets = [
        threshold_set(300, 7),
        noisy_set(800, 11),
        noisy_set(800, 12),
        windows_like(2000, 1),
        windows_like(2000, 2),
        three_blocks,
    ];
    for crit in [StumpCriterion::PseudoLoss, StumpCriterion::Gini] {
        for (j, data) in sets.iter().enumerate() {
            let m = fit(&AdaBoostParams::default().criterion(crit), data);
            let mut s = vec![0.0; m.n_classes()];
            // Every training row, and every row moved onto each threshold.
            let mut rows: Vec<Vec<f64>> = (0..data.len()).map(|i| data.row(i).to_vec()).collect();
            for t in 0..m.n_stumps() {
                let (f, thr, _, _) = m.stump(t);
                let mut x = data.row(t % data.len()).to_vec();
                x[f] = thr;
                rows.push(x);
            }
            for x in &rows {
                m.scores(x, &mut s);
                let r = stumpwise_scores(&m, x);
                for (&a, &b) in s.iter().zip(&r) {
                    assert!(
                        (a - b).abs() <= 1e-12 * a.abs().max(b.abs()),
                        "{crit:?} set {j} x {x:?}: {s:?} vs {r:?}"
                    );
                }
                assert_eq!(
                    m.predict(x),
                    classifiers::argmax(&r),
                    "{crit:?} set {j} x {x:?}: {s:?} vs {r:?}"
                );
            }
        }
    }
}
