//! AdaBoost.M2 scoring: 200 pseudo-loss stumps fitted on 3,000 overlapping
//! 3-D windows (4 classes, idle-heavy, the recognizer's shape after LDA);
//! class scores of one window (cycling over 64 windows so the searches do
//! not always take the same path).

use classifiers::adaboost::AdaBoostParams;
use criterion::Criterion;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::shared::bench_scores;
use crate::synthetic::{gaussian_classes, idle_heavy};

pub fn bench(c: &mut Criterion) {
    let data = gaussian_classes(3000, 3, 1, idle_heavy);
    let model = AdaBoostParams::default()
        .check()
        .unwrap()
        .fit(&data, &mut ChaCha8Rng::seed_from_u64(0))
        .unwrap();
    let rows: Vec<&[f64]> = (0..64).map(|i| data.row(i * 7)).collect();
    let mut g = c.benchmark_group("adaboost");
    let name = format!("scores_{}stumps_3x4", model.n_stumps());
    bench_scores(&mut g, &name, &model, &rows);
    g.finish();
}
