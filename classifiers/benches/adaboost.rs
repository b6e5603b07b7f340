//! AdaBoost.M2 scoring: 200 pseudo-loss stumps fitted on 3,000 overlapping
//! 3-D windows (4 classes, the recognizer's shape after LDA); class scores of
//! one window (cycling over 64 windows so the searches do not always take
//! the same path).

use classifiers::adaboost::AdaBoostParams;
use classifiers::{Classifier, TrainSet};
use criterion::{criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn windows(n: usize, seed: u64) -> TrainSet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let means = [
        [0.0, 0.0, 0.0],
        [1.5, 0.0, 0.5],
        [0.0, 1.5, 0.5],
        [1.5, 1.5, -0.5],
    ];
    let mut x = Vec::with_capacity(3 * n);
    let mut y = Vec::with_capacity(n);
    for i in 0..n {
        let c = if i % 5 < 2 { 0 } else { i % 4 };
        for m in means[c] {
            let z: f64 = rng.sample(rand_distr::StandardNormal);
            x.push(m + z);
        }
        y.push(c);
    }
    TrainSet::new(x, 3, y, 4, (0..n).map(|i| (i / 20) as u32).collect()).unwrap()
}

fn bench(c: &mut Criterion) {
    let data = windows(3000, 1);
    let model = AdaBoostParams::default()
        .check()
        .unwrap()
        .fit(&data, &mut ChaCha8Rng::seed_from_u64(0))
        .unwrap();
    let rows: Vec<Vec<f64>> = (0..64).map(|i| data.row(i * 7).to_vec()).collect();
    let mut g = c.benchmark_group("adaboost");
    let mut out = [0.0; 4];
    let mut i = 0;
    g.bench_function(format!("scores_{}stumps_3x4", model.n_stumps()), |b| {
        b.iter(|| {
            i = (i + 1) % rows.len();
            model.scores(black_box(&rows[i]), &mut out);
            black_box(out[0])
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
