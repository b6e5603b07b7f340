//! Grouped stratified k-fold: folds partition the samples, never split a
//! group, keep class ratios, are reproducible from the seed; the
//! cross-validation helper scores real models.

use classifiers::cv::{cross_val_score, grouped_stratified_kfold};
use classifiers::{ModelKind, ModelParams, TrainSet};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashSet;

fn check_partition(groups: &[u32], y: &[usize], k: usize, folds: &[(Vec<usize>, Vec<usize>)]) {
    assert_eq!(folds.len(), k);
    let n = y.len();
    let mut seen = vec![0; n];
    for (train, val) in folds {
        assert!(!val.is_empty(), "empty validation fold");
        assert_eq!(train.len() + val.len(), n);
        assert!(val.windows(2).all(|w| w[0] < w[1]));
        assert!(train.windows(2).all(|w| w[0] < w[1]));
        let v: HashSet<usize> = val.iter().copied().collect();
        assert!(train.iter().all(|i| !v.contains(i)));
        for &i in val {
            seen[i] += 1;
        }
    }
    assert!(seen.iter().all(|&s| s == 1), "every sample validated once");
    // No group in two validation folds.
    let mut fold_of = std::collections::HashMap::new();
    for (f, (_, val)) in folds.iter().enumerate() {
        for &i in val {
            let prev = *fold_of.entry(groups[i]).or_insert(f);
            assert_eq!(prev, f, "group {} in folds {prev} and {f}", groups[i]);
        }
    }
}

/// 100 interactions of 20..60 windows; each interaction is mostly idle (0)
/// plus one goal class (1..=3), like the recognizer's data.
fn interactions(seed: u64) -> (Vec<u32>, Vec<usize>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut g, mut y) = (Vec::new(), Vec::new());
    for group in 0..100u32 {
        let goal = rng.random_range(1..=3);
        for _ in 0..rng.random_range(20..60) {
            g.push(group);
            y.push(if rng.random::<f64>() < 0.4 { 0 } else { goal });
        }
    }
    (g, y)
}

#[test]
fn folds_keep_groups_whole_and_class_ratios_close() {
    for seed in 0..6 {
        let (groups, y) = interactions(seed);
        let k = 5;
        let folds =
            grouped_stratified_kfold(&groups, &y, k, &mut ChaCha8Rng::seed_from_u64(seed + 100))
                .unwrap();
        check_partition(&groups, &y, k, &folds);
        let n = y.len() as f64;
        for c in 0..4 {
            let overall = y.iter().filter(|&&v| v == c).count() as f64 / n;
            for (f, (_, val)) in folds.iter().enumerate() {
                let share = val.iter().filter(|&&i| y[i] == c).count() as f64 / val.len() as f64;
                assert!(
                    (share - overall).abs() < 0.03,
                    "fold {f} class {c}: {share:.3} vs overall {overall:.3}"
                );
            }
        }
        // Folds are of similar size.
        let sizes: Vec<usize> = folds.iter().map(|(_, v)| v.len()).collect();
        let (lo, hi) = (*sizes.iter().min().unwrap(), *sizes.iter().max().unwrap());
        assert!((hi - lo) as f64 / n < 0.05, "{sizes:?}");
    }
}

#[test]
fn stratifies_better_than_unstratified_group_assignment() {
    // A round-robin of groups (grouped, not stratified) as the baseline.
    let (groups, y) = interactions(3);
    let k = 5;
    let spread = |assign: &dyn Fn(u32) -> usize| -> f64 {
        let mut worst: f64 = 0.0;
        for c in 0..4 {
            let overall = y.iter().filter(|&&v| v == c).count() as f64 / y.len() as f64;
            for f in 0..k {
                let idx: Vec<usize> = (0..y.len()).filter(|&i| assign(groups[i]) == f).collect();
                let share = idx.iter().filter(|&&i| y[i] == c).count() as f64 / idx.len() as f64;
                worst = worst.max((share - overall).abs());
            }
        }
        worst
    };
    let folds =
        grouped_stratified_kfold(&groups, &y, k, &mut ChaCha8Rng::seed_from_u64(4)).unwrap();
    let mut fold_of = std::collections::HashMap::new();
    for (f, (_, val)) in folds.iter().enumerate() {
        for &i in val {
            fold_of.insert(groups[i], f);
        }
    }
    let ours = spread(&|g| fold_of[&g]);
    let naive = spread(&|g| g as usize % k);
    assert!(ours < naive, "stratified {ours:.3}, round-robin {naive:.3}");
}

#[test]
fn folds_are_reproducible_from_the_seed() {
    let (groups, y) = interactions(5);
    let a = grouped_stratified_kfold(&groups, &y, 5, &mut ChaCha8Rng::seed_from_u64(9)).unwrap();
    let b = grouped_stratified_kfold(&groups, &y, 5, &mut ChaCha8Rng::seed_from_u64(9)).unwrap();
    let c = grouped_stratified_kfold(&groups, &y, 5, &mut ChaCha8Rng::seed_from_u64(10)).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn bad_requests_are_errors() {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    assert!(grouped_stratified_kfold(&[0, 1, 2], &[0, 1, 0], 1, &mut rng).is_err());
    assert!(grouped_stratified_kfold(&[0, 0, 1], &[0, 1, 0], 3, &mut rng).is_err());
    assert!(grouped_stratified_kfold(&[0, 1], &[0, 1, 0], 2, &mut rng).is_err());
}

#[test]
fn cross_val_score_rates_real_models() {
    // Two informative features, 4 classes, 40 groups.
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let centres = [(0.0, 0.0), (2.0, 0.0), (0.0, 2.0), (2.0, 2.0)];
    let (mut x, mut y, mut g) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..800 {
        let c = i % 4;
        let a: f64 = rng.sample(rand_distr::StandardNormal);
        let b: f64 = rng.sample(rand_distr::StandardNormal);
        x.extend([centres[c].0 + 0.6 * a, centres[c].1 + 0.6 * b]);
        y.push(c);
        g.push((i / 20) as u32);
    }
    let data = TrainSet::new(x, 2, y, 4, g).unwrap();
    let params = ModelParams::default();
    for kind in [ModelKind::Adaboost, ModelKind::Forest] {
        let s =
            cross_val_score(kind, &params, &data, 5, &mut ChaCha8Rng::seed_from_u64(7)).unwrap();
        assert_eq!(s.fold_macro_f1.len(), 5);
        assert!(
            s.mean_macro_f1 > 0.75 && s.mean_macro_f1 < 1.0,
            "{kind}: {s:?}"
        );
        assert!((s.loss() - (1.0 - s.mean_macro_f1)).abs() < 1e-15);
        let again =
            cross_val_score(kind, &params, &data, 5, &mut ChaCha8Rng::seed_from_u64(7)).unwrap();
        assert_eq!(s, again);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn any_grouping_gives_a_grouped_partition(
        labels in proptest::collection::vec((0u32..30, 0usize..4), 10..300),
        k in 2usize..6,
        seed in any::<u64>(),
    ) {
        let groups: Vec<u32> = labels.iter().map(|l| l.0).collect();
        let y: Vec<usize> = labels.iter().map(|l| l.1).collect();
        let distinct: HashSet<u32> = groups.iter().copied().collect();
        let r = grouped_stratified_kfold(&groups, &y, k, &mut ChaCha8Rng::seed_from_u64(seed));
        if distinct.len() < k {
            prop_assert!(r.is_err());
        } else {
            check_partition(&groups, &y, k, &r.unwrap());
        }
    }
}
