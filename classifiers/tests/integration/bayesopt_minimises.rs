//! The GP expected-improvement optimiser finds known minima and beats random
//! search with the same budget.

use classifiers::bayesopt::{BayesOptParams, Dim};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn branin(x: &[f64]) -> f64 {
    let (a, b, c) = (
        1.0,
        5.1 / (4.0 * std::f64::consts::PI.powi(2)),
        5.0 / std::f64::consts::PI,
    );
    let (r, s, t) = (6.0, 10.0, 1.0 / (8.0 * std::f64::consts::PI));
    a * (x[1] - b * x[0] * x[0] + c * x[0] - r).powi(2) + s * (1.0 - t) * x[0].cos() + s
}
const BRANIN_MIN: f64 = 0.397_887;

#[test]
fn finds_one_dimensional_minimum() {
    // Minimum of (x − 0.3)² + 0.05 sin(15x) on [0, 1]: x* ≈ 0.3586 (found by grid).
    let f = |x: &[f64]| (x[0] - 0.3).powi(2) + 0.05 * (15.0 * x[0]).sin();
    let xstar = (0..=100_000)
        .map(|i| i as f64 / 100_000.0)
        .min_by(|a, b| f(&[*a]).total_cmp(&f(&[*b])))
        .unwrap();
    let opt = BayesOptParams {
        n_evals: 15,
        n_init: 4,
        ..BayesOptParams::default()
    }
    .check()
    .unwrap();
    let r = opt
        .minimize(
            &[Dim::linear(0.0, 1.0)],
            |x| Ok(f(x)),
            &mut ChaCha8Rng::seed_from_u64(1),
        )
        .unwrap();
    assert!(
        (r.best_x[0] - xstar).abs() < 0.02,
        "{} vs {xstar}",
        r.best_x[0]
    );
    assert_eq!(r.ys.len(), 15);
}

#[test]
fn beats_random_search_on_branin() {
    let space = [Dim::linear(-5.0, 10.0), Dim::linear(0.0, 15.0)];
    let opt = BayesOptParams {
        n_evals: 25,
        n_init: 5,
        ..BayesOptParams::default()
    }
    .check()
    .unwrap();
    let (mut bo, mut rs) = (0.0, 0.0);
    let seeds = 4;
    for seed in 0..seeds {
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        bo += opt
            .minimize(&space, |x| Ok(branin(x)), &mut rng)
            .unwrap()
            .best_y
            - BRANIN_MIN;
        let mut best = f64::INFINITY;
        for _ in 0..25 {
            let x = [rng.random_range(-5.0..10.0), rng.random_range(0.0..15.0)];
            best = best.min(branin(&x));
        }
        rs += best - BRANIN_MIN;
    }
    let (bo, rs) = (bo / seeds as f64, rs / seeds as f64);
    assert!(bo < rs, "mean regret BO {bo} vs random {rs}");
    assert!(bo < 0.2, "mean regret BO {bo}");
}

#[test]
fn log_axis_and_determinism() {
    // Minimum at 1e-3 on a log axis [1e-6, 1].
    let f = |x: &[f64]| (x[0].log10() + 3.0).powi(2);
    let opt = BayesOptParams {
        n_evals: 12,
        n_init: 4,
        ..BayesOptParams::default()
    }
    .check()
    .unwrap();
    let run = || {
        opt.minimize(
            &[Dim::log(1e-6, 1.0)],
            |x| Ok(f(x)),
            &mut ChaCha8Rng::seed_from_u64(2),
        )
        .unwrap()
    };
    let r = run();
    assert!((r.best_x[0].log10() + 3.0).abs() < 0.15, "{}", r.best_x[0]);
    assert!(r.xs.iter().all(|x| (1e-6..=1.0).contains(&x[0])));
    assert_eq!(r, run());
}

#[test]
fn bad_settings_and_errors_are_reported() {
    assert!(BayesOptParams {
        n_init: 0,
        ..BayesOptParams::default()
    }
    .check()
    .is_err());
    assert!(BayesOptParams {
        n_init: 30,
        n_evals: 10,
        ..BayesOptParams::default()
    }
    .check()
    .is_err());
    let opt = BayesOptParams::default().check().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    assert!(opt
        .minimize(&[Dim::log(0.0, 1.0)], |_| Ok(0.0), &mut rng)
        .is_err());
    assert!(opt
        .minimize(&[Dim::linear(0.0, 1.0)], |_| Ok(f64::NAN), &mut rng)
        .is_err());
    let e = opt
        .minimize(
            &[Dim::linear(0.0, 1.0)],
            |_| Err(classifiers::Error::Fit("boom".into())),
            &mut rng,
        )
        .unwrap_err();
    assert!(e.to_string().contains("boom"));
}

#[test]
fn a_start_point_is_evaluated_first_and_never_beaten_by_a_worse_one() {
    let opt = BayesOptParams {
        n_evals: 10,
        n_init: 4,
        ..BayesOptParams::default()
    }
    .check()
    .unwrap();
    let space = [Dim::log(0.1, 10.0), Dim::linear(0.0, 1.0)];
    let start = [1.0, 0.25];
    // Flat objective: nothing is better, the start point itself comes back.
    let r = opt
        .minimize_from(
            &space,
            Some(&start),
            |_| Ok(0.3),
            &mut ChaCha8Rng::seed_from_u64(5),
        )
        .unwrap();
    assert_eq!(r.xs[0], start);
    assert_eq!(r.best_x, start);
    assert!(r.kept_start());
    // Bumpy objectives with the start near but not at the minimum.
    for seed in 0..6 {
        let f = |x: &[f64]| {
            (x[0].ln() - 0.2).powi(2)
                + (x[1] - 0.3).powi(2)
                + 0.1 * (7.0 * x[0] + seed as f64).sin()
        };
        let r = opt
            .minimize_from(
                &space,
                Some(&start),
                |x| Ok(f(x)),
                &mut ChaCha8Rng::seed_from_u64(seed),
            )
            .unwrap();
        assert_eq!(r.start_y, Some(f(&start)));
        assert!(
            r.best_y <= f(&start),
            "seed {seed}: {} > {}",
            r.best_y,
            f(&start)
        );
        assert_eq!(r.kept_start(), r.best_x == start);
    }
    // A start outside the box is refused.
    assert!(opt
        .minimize_from(
            &space,
            Some(&[20.0, 0.5]),
            |_| Ok(0.0),
            &mut ChaCha8Rng::seed_from_u64(1)
        )
        .is_err());
}

/// The search both tunings run (`minimize_from_default`): the default is
/// its first point when inside the box and not one of them otherwise; each
/// evaluation is told, and it is what `minimize_from` with the same budget
/// and design finds.
#[test]
fn the_tunings_search_starts_from_an_inside_default_and_tells_each_evaluation() {
    use classifiers::bayesopt::minimize_from_default;
    let space = [Dim::linear(-5.0, 10.0), Dim::linear(0.0, 15.0)];
    for (default, inside) in [([2.0, 3.0], true), ([20.0, 3.0], false)] {
        let seen = std::cell::RefCell::new(Vec::new());
        let r = minimize_from_default(
            7,
            &space,
            &default,
            |x| Ok(branin(x)),
            &|done, total| seen.borrow_mut().push((done, total)),
            &mut ChaCha8Rng::seed_from_u64(4),
        )
        .unwrap();
        assert_eq!(
            seen.into_inner(),
            (1..=7).map(|k| (k, 7)).collect::<Vec<_>>()
        );
        assert_eq!(r.ys.len(), 7);
        assert_eq!(r.xs[0] == default, inside, "{:?}", r.xs[0]);
        assert_eq!(r.start_y.is_some(), inside);
        let direct = BayesOptParams {
            n_evals: 7,
            n_init: 5,
            ..BayesOptParams::default()
        }
        .check()
        .unwrap()
        .minimize_from(
            &space,
            inside.then_some(&default[..]),
            |x| Ok(branin(x)),
            &mut ChaCha8Rng::seed_from_u64(4),
        )
        .unwrap();
        assert_eq!(r, direct);
    }
}
