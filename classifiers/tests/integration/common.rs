//! Helpers shared by the modules of this test binary: every model's tests
//! check the same three things the same way (accuracy on held-out data, a
//! fit that does not depend on the rayon thread count, a serde round trip
//! that keeps every score), so each check is written once here.

use classifiers::{Classifier, TrainSet};

/// The fraction of `d`'s samples that `m` classifies right.
pub fn accuracy(m: &dyn Classifier, d: &TrainSet) -> f64 {
    (0..d.len())
        .filter(|&i| m.predict(d.row(i)) == d.y[i])
        .count() as f64
        / d.len() as f64
}

/// `f` run on a fresh rayon pool of `threads` threads (the determinism
/// tests run one fit on one thread and on two, and compare).
pub fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// Asserts that `a` and `b` give the very same class scores (bit for bit)
/// on every row of `d`: a model and its serde round trip.
pub fn assert_same_scores(a: &dyn Classifier, b: &dyn Classifier, d: &TrainSet) {
    let (mut sa, mut sb) = (vec![0.0; a.n_classes()], vec![0.0; b.n_classes()]);
    for i in 0..d.len() {
        a.scores(d.row(i), &mut sa);
        b.scores(d.row(i), &mut sb);
        assert_eq!(sa, sb, "row {i}");
    }
}
