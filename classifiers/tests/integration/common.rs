//! Helpers shared by the modules of this test binary.

use classifiers::{Classifier, TrainSet};

/// The fraction of `d`'s samples that `m` classifies right.
pub fn accuracy(m: &dyn Classifier, d: &TrainSet) -> f64 {
    (0..d.len())
        .filter(|&i| m.predict(d.row(i)) == d.y[i])
        .count() as f64
        / d.len() as f64
}
