//! The classifiers' benchmarks, one binary (as for the tests: every bench
//! binary links the crate and criterion once): fit and scoring times of
//! AdaBoost.M2, the random forest, the MLP and the SVM-ECOC on synthetic sets
//! the recognizer's shape. `shared` holds the fit-then-score pattern the
//! modules share; `synthetic`, the data generator, is the integration
//! tests' file (one copy for both targets).
//!
//! `cargo bench -p classifiers` (all), or one group by criterion's filter:
//! `cargo bench -p classifiers -- forest`.

mod adaboost;
mod fit;
mod mlp;
mod shared;
mod svm;
#[path = "../tests/integration/synthetic.rs"]
mod synthetic;

criterion::criterion_group!(
    benches,
    adaboost::bench,
    fit::adaboost,
    fit::forest,
    mlp::bench,
    svm::bench
);
criterion::criterion_main!(benches);
