//! Fit and one-row predict times of AdaBoost.M2 and the random forest on a
//! synthetic set the size of the paper's (≈13,000 windows, 4 classes).
//!
//! `cargo bench -p classifiers --bench fit`

use std::hint::black_box;
use std::time::Duration;

use classifiers::adaboost::AdaBoostParams;
use classifiers::forest::ForestParams;
use classifiers::{Classifier, TrainSet};
use criterion::{criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` samples, `d` features, 4 overlapping Gaussian classes whose means
/// differ in the first three features (the rest are noise), groups of 20.
fn synthetic(n: usize, d: usize, seed: u64) -> TrainSet {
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
        let c = i % 4;
        for f in 0..d {
            let z: f64 = rng.sample(rand_distr::StandardNormal);
            x.push(means[c].get(f).copied().unwrap_or(0.0) + z);
        }
        y.push(c);
    }
    let groups = (0..n as u32).map(|i| i / 20).collect();
    TrainSet::new(x, d, y, 4, groups).expect("valid synthetic set")
}

fn adaboost(c: &mut Criterion) {
    let data = synthetic(13_000, 3, 1);
    let params = AdaBoostParams::default().check().unwrap();
    let mut g = c.benchmark_group("adaboost");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("fit_13000x3_200_rounds", |b| {
        b.iter(|| {
            params
                .fit(black_box(&data), &mut ChaCha8Rng::seed_from_u64(0))
                .unwrap()
        })
    });
    let model = params
        .fit(&data, &mut ChaCha8Rng::seed_from_u64(0))
        .unwrap();
    let mut out = [0.0; 4];
    let mut i = 0;
    g.sample_size(100).measurement_time(Duration::from_secs(3));
    g.bench_function("scores_one_row", |b| {
        b.iter(|| {
            i = (i + 1) % data.len();
            model.scores(black_box(data.row(i)), &mut out);
            black_box(out[0])
        })
    });
    g.finish();
}

fn forest(c: &mut Criterion) {
    let mut g = c.benchmark_group("forest");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    for d in [3, 10] {
        let data = synthetic(13_000, d, 2);
        let params = ForestParams::default().check().unwrap();
        g.bench_function(format!("fit_13000x{d}_100_trees"), |b| {
            b.iter(|| {
                params
                    .fit(black_box(&data), &mut ChaCha8Rng::seed_from_u64(0))
                    .unwrap()
            })
        });
        if d == 10 {
            let model = params
                .fit(&data, &mut ChaCha8Rng::seed_from_u64(0))
                .unwrap();
            let mut out = [0.0; 4];
            let mut i = 0;
            g.sample_size(100).measurement_time(Duration::from_secs(3));
            g.bench_function("scores_one_row_100_trees", |b| {
                b.iter(|| {
                    i = (i + 1) % data.len();
                    model.scores(black_box(data.row(i)), &mut out);
                    black_box(out[0])
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, adaboost, forest);
criterion_main!(benches);
