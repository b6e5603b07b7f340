//! Random forest behaviour: it learns XOR-like data a stump cannot, its
//! out-of-bag error tracks the held-out error, and a fit is the same for any
//! number of rayon threads and survives a serde round trip.

use classifiers::forest::{ForestModel, ForestParams};
use classifiers::tree::TreeParams;
use classifiers::{Classifier, TrainSet};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::common::{assert_same_scores, on_threads};

/// Class = quadrant parity of (x0, x1) with `flip` label noise; x2, x3 noise.
fn xor_set(n: usize, flip: f64, seed: u64) -> TrainSet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut x = Vec::new();
    let mut y = Vec::new();
    for _ in 0..n {
        let a: f64 = rng.random_range(-1.0..1.0);
        let b: f64 = rng.random_range(-1.0..1.0);
        let mut c = usize::from((a > 0.0) != (b > 0.0));
        if rng.random::<f64>() < flip {
            c = 1 - c;
        }
        x.extend([
            a,
            b,
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ]);
        y.push(c);
    }
    TrainSet::new(x, 4, y, 2, (0..n as u32).collect()).unwrap()
}

fn error_rate(m: &impl Classifier, data: &TrainSet) -> f64 {
    let wrong = (0..data.len())
        .filter(|&i| m.predict(data.row(i)) != data.y[i])
        .count();
    wrong as f64 / data.len() as f64
}

fn fit(p: &ForestParams, data: &TrainSet, seed: u64) -> ForestModel {
    p.check()
        .unwrap()
        .fit(data, &mut ChaCha8Rng::seed_from_u64(seed))
        .unwrap()
}

#[test]
fn forest_learns_xor_that_a_stump_cannot() {
    let train = xor_set(1000, 0.0, 1);
    let test = xor_set(1000, 0.0, 2);
    let stump = TreeParams::stump()
        .check()
        .unwrap()
        .fit(&train, &mut ChaCha8Rng::seed_from_u64(0))
        .unwrap();
    let forest = fit(&ForestParams::default().n_trees(50), &train, 3);
    let (es, ef) = (error_rate(&stump, &test), error_rate(&forest, &test));
    assert!(es > 0.3, "stump error {es}");
    assert!(ef < 0.06, "forest error {ef}");
}

#[test]
fn oob_error_tracks_held_out_error() {
    let train = xor_set(1500, 0.1, 4);
    let test = xor_set(3000, 0.1, 5);
    let forest = fit(&ForestParams::default().n_trees(60), &train, 6);
    let oob = forest.oob_error().unwrap();
    let held = error_rate(&forest, &test);
    assert!(forest.oob_coverage() > 0.99);
    assert!((oob - held).abs() < 0.04, "oob {oob}, held-out {held}");
    // 10 % label noise bounds the error from below.
    assert!(held > 0.08, "held-out {held}");
}

#[test]
fn scores_are_vote_fractions() {
    let train = xor_set(300, 0.1, 7);
    let forest = fit(&ForestParams::default().n_trees(25), &train, 8);
    let mut s = [0.0; 2];
    for i in 0..train.len() {
        forest.scores(train.row(i), &mut s);
        assert!((s[0] + s[1] - 1.0).abs() < 1e-12);
        let votes = s[0] * 25.0;
        assert!((votes - votes.round()).abs() < 1e-9);
    }
}

/// The forest's scores (trees walked 8 at a time in lockstep) are exactly
/// the per-tree leaf-class votes counted one tree at a time, for a tree
/// count that is not a multiple of 8.
#[test]
fn scores_equal_tree_by_tree_votes() {
    let train = xor_set(300, 0.2, 11);
    let forest = fit(&ForestParams::default().n_trees(21), &train, 12);
    let mut s = [0.0; 2];
    for i in 0..train.len() {
        let x = train.row(i);
        forest.scores(x, &mut s);
        let mut want = [0.0; 2];
        for t in forest.trees() {
            want[t.leaf_class(x)] += 1.0;
        }
        let inv = 1.0 / 21.0;
        assert_eq!(s, [want[0] * inv, want[1] * inv], "row {i}");
    }
}

#[test]
fn without_bootstrap_there_is_no_oob_error() {
    let train = xor_set(200, 0.0, 9);
    let forest = fit(
        &ForestParams::default().n_trees(5).bootstrap(false),
        &train,
        1,
    );
    assert_eq!(forest.oob_error(), None);
}

#[test]
fn same_seed_same_forest_for_one_or_two_threads() {
    let train = xor_set(800, 0.1, 10);
    let p = ForestParams::default().n_trees(16);
    let run = |threads: usize| on_threads(threads, || fit(&p, &train, 42));
    let one = run(1);
    let two = run(2);
    assert_eq!(one, two);
    let other = fit(&p, &train, 43);
    assert_ne!(one, other, "a different seed must give a different forest");
}

#[test]
fn serde_round_trip_gives_identical_predictions() {
    let train = xor_set(400, 0.1, 11);
    let forest = fit(&ForestParams::default().n_trees(10), &train, 12);
    let back: ForestModel = serde_json::from_str(&serde_json::to_string(&forest).unwrap()).unwrap();
    assert_eq!(back, forest);
    assert_same_scores(&forest, &back, &train);
}

#[test]
fn bad_params_are_errors() {
    assert!(ForestParams::default().n_trees(0).check().is_err());
    assert!(ForestParams {
        min_samples_leaf: 0,
        ..Default::default()
    }
    .check()
    .is_err());
}
