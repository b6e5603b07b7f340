//! Behaviour of the L-BFGS MLP: learns a non-linear problem, is
//! deterministic for a seed and any thread count, round-trips through serde,
//! validates its parameters, and tunes its shape inside the paper's box.

use classifiers::mlp::{layer_widths, MlpModel, MlpParams, MlpTuning};
use classifiers::{AnyModel, TrainSet};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::common::{accuracy, assert_same_scores, on_threads};

/// Two concentric rings (class 0 inside, class 1 outside) and a third class
/// in one quadrant of the outer ring: not linearly separable.
fn rings(n: usize, seed: u64) -> TrainSet {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut x = Vec::new();
    let mut y = Vec::new();
    for _ in 0..n {
        let r: f64 = rng.random_range(0.0..2.0);
        let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let (u, v) = (r * a.cos(), r * a.sin());
        let c = if r < 1.0 {
            0
        } else if u > 0.0 && v > 0.0 {
            2
        } else {
            1
        };
        x.extend_from_slice(&[u, v, rng.random_range(-1.0..1.0)]);
        y.push(c);
    }
    let groups = (0..n).map(|i| (i / 8) as u32).collect();
    TrainSet::new(x, 3, y, 3, groups).unwrap()
}

#[test]
fn mlp_learns_rings() {
    let train = rings(1500, 1);
    let test = rings(1000, 2);
    let m = MlpParams::fixed(2.0, 2.0, 1e-5)
        .max_iter(300)
        .check()
        .unwrap()
        .fit(&train, &mut ChaCha8Rng::seed_from_u64(4))
        .unwrap();
    assert_eq!(m.widths(), [3, 6, 12, 3]);
    let acc = accuracy(&m, &test);
    // A linear model is near 0.6 here.
    assert!(acc > 0.9, "accuracy {acc}, train loss {}", m.train_loss());
}

#[test]
fn mlp_fit_is_identical_for_one_and_two_threads() {
    let train = rings(2500, 3); // three gradient chunks
    let p = MlpParams::fixed(1.5, 1.0, 1e-4)
        .max_iter(40)
        .check()
        .unwrap();
    let fit = |threads: usize| -> String {
        on_threads(threads, || {
            serde_json::to_string(&p.fit(&train, &mut ChaCha8Rng::seed_from_u64(5)).unwrap())
                .unwrap()
        })
    };
    let one = fit(1);
    assert_eq!(one, fit(2));
    // A different seed gives a different network.
    let other =
        serde_json::to_string(&p.fit(&train, &mut ChaCha8Rng::seed_from_u64(6)).unwrap()).unwrap();
    assert_ne!(one, other);
}

#[test]
fn mlp_round_trip_gives_identical_predictions() {
    let train = rings(400, 7);
    let m = MlpParams::fixed(1.0, 1.0, 1e-4)
        .max_iter(30)
        .check()
        .unwrap()
        .fit(&train, &mut ChaCha8Rng::seed_from_u64(0))
        .unwrap();
    let back: AnyModel =
        serde_json::from_str(&serde_json::to_string(&AnyModel::Mlp(m.clone())).unwrap()).unwrap();
    assert_same_scores(&m, &back, &train);
    let plain: MlpModel = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
    plain.validate().unwrap();
    assert_eq!(plain, m);
}

#[test]
fn mlp_tuning_stays_in_the_paper_box() {
    let train = rings(600, 8);
    let p = MlpParams::default()
        .max_iter(60)
        .tuning(MlpTuning::Bayes {
            n_evals: 6,
            tune_lambda: true,
            lambda_lo: 1e-6,
            lambda_hi: 1e-2,
        })
        .check()
        .unwrap();
    let m = p.fit(&train, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    let (a1, a2, lambda) = m.hyper();
    assert!(
        (2.0 / 3.0..=2.0).contains(&a1) && (2.0 / 3.0..=2.0).contains(&a2),
        "{a1} {a2}"
    );
    assert!((1e-6..=1e-2).contains(&lambda));
    assert_eq!(m.widths(), layer_widths(3, a1, a2, 3));
}

#[test]
fn mlp_rejects_out_of_range_parameters() {
    assert!(MlpParams::fixed(0.5, 1.0, 0.0).check().is_err());
    assert!(MlpParams::fixed(1.0, 2.5, 0.0).check().is_err());
    assert!(MlpParams::fixed(1.0, 1.0, -1.0).check().is_err());
    assert!(MlpParams::fixed(1.0, 1.0, 0.0).max_iter(0).check().is_err());
    let bad = serde_json::from_str::<MlpParams>(r#"{"a1": 1.0, "hidden": 3}"#);
    assert!(bad.unwrap_err().to_string().contains("hidden"));
}
