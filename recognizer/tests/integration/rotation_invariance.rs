//! Feature sets 2 and 3 are frame invariant: rotating the whole recording
//! (forces, positions, velocities) and the goals about the vertical axis
//! leaves them unchanged; set 1 is not invariant.

use crate::common;

use proptest::prelude::*;
use recognizer::features::{features_at, signal_matrix, FeatureParams, FeatureSet};
use recognizer::window::WindowStream;
use recording::Recording;

fn rotate(rec: &Recording, a: f64, c: [f64; 2]) -> Recording {
    let (s, co) = a.sin_cos();
    let rv = |v: [f64; 3]| [co * v[0] - s * v[1], s * v[0] + co * v[1], v[2]];
    let rp = |v: [f64; 3]| {
        let x = v[0] - c[0];
        let y = v[1] - c[1];
        [co * x - s * y + c[0], s * x + co * y + c[1], v[2]]
    };
    let mut r = rec.clone();
    for h in &mut r.handles {
        h.force.iter_mut().for_each(|f| *f = rv(*f));
        h.velocity.iter_mut().for_each(|f| *f = rv(*f));
        h.position.iter_mut().for_each(|f| *f = rp(*f));
    }
    for g in &mut r.goals {
        let p = rp([g.position[0], g.position[1], 0.0]);
        g.position = [p[0], p[1]];
    }
    r
}

fn features(rec: &Recording, set: FeatureSet, k: usize, end: usize) -> Vec<f64> {
    let p = FeatureParams { set, window: 40 };
    let s = set.n_signals(rec.n_goals());
    let m = signal_matrix(rec, k, set);
    let mut out = vec![0.0; p.n_features(rec.n_goals())];
    let mut stream = WindowStream::new(s, 40, rec.sample_rate_hz).unwrap();
    features_at(&m, end, &mut stream, &mut out).unwrap();
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    #[test]
    fn sets_2_and_3_are_invariant_under_vertical_rotation(
        angle in -3.1f64..3.1, cx in -2.0f64..2.0, cy in -2.0f64..2.0,
        goal in 1usize..=3, k in 0usize..2, end in 60usize..790, seed in 0u64..500,
    ) {
        let t = common::synthetic_trial(0, goal, [0.2, 0.25], seed);
        let r = rotate(&t.recording, angle, [cx, cy]);
        for set in [FeatureSet::Two, FeatureSet::Three] {
            let a = features(&t.recording, set, k, end);
            let b = features(&r, set, k, end);
            for (i, (x, y)) in a.iter().zip(&b).enumerate() {
                // derivatives scale values by 200: tolerance relative to magnitude
                prop_assert!((x - y).abs() <= 1e-8 * (1.0 + x.abs()), "set {set} feature {i}: {x} vs {y}");
            }
        }
    }
}

#[test]
fn set_1_depends_on_the_frame() {
    let t = common::synthetic_trial(0, 3, [0.2, 0.25], 1);
    let r = rotate(&t.recording, 1.0, [0.0, 0.0]);
    let a = features(&t.recording, FeatureSet::One, 0, 400);
    let b = features(&r, FeatureSet::One, 0, 400);
    assert!(a.iter().zip(&b).any(|(x, y)| (x - y).abs() > 1e-3));
}
