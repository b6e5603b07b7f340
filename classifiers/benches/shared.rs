//! What the benchmarks share: benchmarking a fit then scoring its model.
//! (The data generator, `gaussian_classes`, is shared with the integration
//! tests: `tests/integration/synthetic.rs`.)

use std::hint::black_box;

use classifiers::Classifier;
use criterion::measurement::WallTime;
use criterion::BenchmarkGroup;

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
