//! What the benchmarks share: the overlapping Gaussian classes of the
//! recognizer's shape, and benchmarking a fit then scoring its model.

use std::hint::black_box;

use classifiers::{Classifier, TrainSet};
use criterion::measurement::WallTime;
use criterion::BenchmarkGroup;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` samples of `d` features in 4 overlapping Gaussian classes whose means
/// differ in the first three features (the rest are noise); sample `i` has
/// class `class(i)`; groups of 20.
pub fn gaussian_classes(n: usize, d: usize, seed: u64, class: impl Fn(usize) -> usize) -> TrainSet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let means = [
        [0.0, 0.0, 0.0],
        [1.5, 0.0, 0.5],
        [0.0, 1.5, 0.5],
        [1.5, 1.5, -0.5],
    ];
    let mut x = Vec::with_capacity(n * d);
    let mut y = Vec::with_capacity(n);
    for i in 0..n {
        let c = class(i);
        for f in 0..d {
            let z: f64 = rng.sample(rand_distr::StandardNormal);
            x.push(means[c].get(f).copied().unwrap_or(0.0) + z);
        }
        y.push(c);
    }
    TrainSet::new(x, d, y, 4, (0..n).map(|i| (i / 20) as u32).collect())
        .expect("valid synthetic set")
}

/// Benchmarks `fit` as `name`, then fits once more and returns the model.
pub fn bench_fit<M>(g: &mut BenchmarkGroup<'_, WallTime>, name: &str, fit: impl Fn() -> M) -> M {
    g.bench_function(name, |b| b.iter(&fit));
    fit()
}

/// Benchmarks `model.scores` on one row at a time, cycling through `rows` (so
/// that the searches do not always take the same path).
pub fn bench_scores(
    g: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    model: &impl Classifier,
    rows: &[&[f64]],
) {
    let mut out = vec![0.0; model.n_classes()];
    let mut i = 0;
    g.bench_function(name, |b| {
        b.iter(|| {
            i = (i + 1) % rows.len();
            model.scores(black_box(rows[i]), &mut out);
            black_box(out[0])
        })
    });
}
