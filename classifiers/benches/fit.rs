//! Fit and one-row scoring times of AdaBoost.M2 and the random forest on a
//! synthetic set the size of the paper's (≈13,000 windows, 4 classes).

use std::hint::black_box;
use std::time::Duration;

use classifiers::adaboost::AdaBoostParams;
use classifiers::forest::ForestParams;
use criterion::Criterion;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::shared::{bench_fit, bench_scores};
use crate::synthetic::gaussian_classes;

pub fn adaboost(c: &mut Criterion) {
    let data = gaussian_classes(13_000, 3, 1, |i| i % 4);
    let params = AdaBoostParams::default().check().unwrap();
    let mut g = c.benchmark_group("adaboost");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    let model = bench_fit(&mut g, "fit_13000x3_200_rounds", || {
        params
            .fit(black_box(&data), &mut ChaCha8Rng::seed_from_u64(0))
            .unwrap()
    });
    g.sample_size(100).measurement_time(Duration::from_secs(3));
    let rows: Vec<&[f64]> = (0..data.len()).map(|i| data.row(i)).collect();
    bench_scores(&mut g, "scores_one_row", &model, &rows);
    g.finish();
}

pub fn forest(c: &mut Criterion) {
    let mut g = c.benchmark_group("forest");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    for d in [3, 10] {
        let data = gaussian_classes(13_000, d, 2, |i| i % 4);
        let params = ForestParams::default().check().unwrap();
        let model = bench_fit(&mut g, &format!("fit_13000x{d}_100_trees"), || {
            params
                .fit(black_box(&data), &mut ChaCha8Rng::seed_from_u64(0))
                .unwrap()
        });
        if d == 10 {
            g.sample_size(100).measurement_time(Duration::from_secs(3));
            let rows: Vec<&[f64]> = (0..data.len()).map(|i| data.row(i)).collect();
            bench_scores(&mut g, "scores_one_row_100_trees", &model, &rows);
        }
    }
    g.finish();
}
