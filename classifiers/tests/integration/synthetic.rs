//! The synthetic data set of the recognizer's shape, one copy for two
//! targets: this test binary (`mod synthetic`) and the benchmarks
//! (`benches/main.rs` includes this file by `#[path]`), so that what the
//! AdaBoost test measures its accuracy on is the very set the benchmark
//! times (a bench and a test target share no crate but the library).

use classifiers::TrainSet;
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

/// The class of window `i` in an idle-heavy set like the recognizer's
/// windows: 40 % class 0 (idle), the rest spread over the goals.
#[must_use]
pub fn idle_heavy(i: usize) -> usize {
    if i % 5 < 2 {
        0
    } else {
        i % 4
    }
}
