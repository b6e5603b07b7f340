//! Helpers shared by the integration tests: spec builders and measurements
//! computed from the recorded signals.
#![allow(dead_code)]

use recording::{GoalConfig, Importance, Phase, Recording};
use sim::{run_trial, TrialOutput, TrialSpec};

pub fn hard(g: usize) -> GoalConfig {
    GoalConfig {
        importance: Importance::Hard,
        goal: Some(g),
    }
}
pub fn soft(g: usize) -> GoalConfig {
    GoalConfig {
        importance: Importance::Soft,
        goal: Some(g),
    }
}
pub fn follower() -> GoalConfig {
    GoalConfig {
        importance: Importance::Follower,
        goal: None,
    }
}

/// A spec with per-person trait spread (a small deterministic sample), so
/// the tests do not run on one average person.
pub fn spec(id: &str, partners: [GoalConfig; 2], seed: u64) -> TrialSpec {
    let mut s = TrialSpec::new(id, partners, seed);
    let j = |k: u64, span: f64| -> f64 {
        // deterministic jitter in [-span, span]
        let x = sim::derive_seed(seed, &format!("test-jitter-{k}")) as f64 / u64::MAX as f64;
        (2.0 * x - 1.0) * span
    };
    for (k, t) in s.traits.iter_mut().enumerate() {
        let o = 10 * k as u64;
        t.stiffness_along *= 1.0 + j(o, 0.25);
        t.stiffness_lateral *= 1.0 + j(o + 1, 0.25);
        t.stiffness_vertical *= 1.0 + j(o + 2, 0.25);
        t.step_frequency += j(o + 3, 0.2);
        t.peak_speed += j(o + 4, 0.15);
        t.leading_force *= 1.0 + j(o + 5, 0.3);
        t.concession_threshold *= 1.0 + j(o + 6, 0.3);
        t.reaction_time *= 1.0 + j(o + 7, 0.15);
    }
    s
}

pub fn run(s: &TrialSpec) -> TrialOutput {
    run_trial(s).unwrap_or_else(|e| panic!("{}: {e}", s.id))
}

/// Stretch force: difference of the handle forces along the tray axis
/// (partner 2 minus partner 1 along +y, positive when pulled apart).
pub fn stretch(r: &Recording) -> Vec<f64> {
    (0..r.len())
        .map(|i| r.handles[1].force[i][1] - r.handles[0].force[i][1])
        .collect()
}

pub fn median(x: &[f64]) -> f64 {
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    s[s.len() / 2]
}

/// Peak of |stretch - median stretch| while the tray is carried: from the
/// moment both handles are up (90 % of the default lift height above the
/// tray's resting height, from the recorded positions) to the end. Before that the partners
/// are still closing their grip (it builds up with the lift), and the median
/// removes the trial's grasp (squeeze) baseline.
pub fn peak_stretch(r: &Recording) -> f64 {
    let s = stretch(r);
    let up = 0.9 * agents::PartnerTraits::default().lift_height;
    // Heights above the tray resting on the table (in the default protocol
    // the recording starts with the tray already lifted).
    let rig = sim::RigParams::default();
    let z_rest = rig.table_height + 0.5 * rig.tray_size[2];
    let i0 = (0..r.len())
        .find(|&i| (0..2).all(|k| r.handles[k].position[i][2] > z_rest + up))
        .expect("the tray is lifted");
    let m = median(&s[i0..]);
    s[i0..].iter().map(|v| (v - m).abs()).fold(0.0, f64::max)
}

/// Interaction power F·v of partner k, from the recorded signals.
pub fn power(r: &Recording, k: usize) -> Vec<f64> {
    (0..r.len())
        .map(|i| {
            let f = r.handles[k].force[i];
            let v = r.handles[k].velocity[i];
            f[0] * v[0] + f[1] * v[1] + f[2] * v[2]
        })
        .collect()
}

/// Longest run (seconds) of consecutive samples with `pred`.
pub fn longest_run(x: &[f64], dt: f64, pred: impl Fn(f64) -> bool) -> f64 {
    let (mut best, mut cur) = (0usize, 0usize);
    for &v in x {
        if pred(v) {
            cur += 1;
            best = best.max(cur);
        } else {
            cur = 0;
        }
    }
    best as f64 * dt
}

/// Horizontal speed of the handle of partner k (recorded velocity).
pub fn handle_speed(r: &Recording, k: usize) -> Vec<f64> {
    r.handles[k]
        .velocity
        .iter()
        .map(|v| v[0].hypot(v[1]))
        .collect()
}

/// First sample time where partner k's truth phase is not Rest.
pub fn onset(out: &TrialOutput, k: usize) -> f64 {
    let i = out.truth.phase[k]
        .iter()
        .position(|p| *p != Phase::Rest)
        .expect("partner acts");
    out.recording.time[i]
}

/// Periodogram (Hann window, mean removed) of `x` sampled at `fs`:
/// (frequency, power) pairs up to `f_max`. A plain DFT: short inputs only.
pub fn periodogram(x: &[f64], fs: f64, f_max: f64, df: f64) -> Vec<(f64, f64)> {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> = (0..n)
        .map(|i| {
            let h = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos();
            (x[i] - mean) * h
        })
        .collect();
    let mut out = Vec::new();
    let mut f = df;
    while f <= f_max {
        let (mut re, mut im) = (0.0, 0.0);
        for (i, v) in w.iter().enumerate() {
            let ph = 2.0 * std::f64::consts::PI * f * i as f64 / fs;
            re += v * ph.cos();
            im -= v * ph.sin();
        }
        out.push((f, (re * re + im * im) / n as f64));
        f += df;
    }
    out
}
