//! Test fixtures: hand-made kinematic trials (not physics: a force hump
//! toward a goal and the velocity it would cause) and a nearest-centroid
//! classifier, so the pipeline can be tested without the simulator or the
//! classifiers crate's models.
#![allow(dead_code)]

use classifiers::{Classifier, TrainSet};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use recognizer::Trial;
use recording::{
    Goal, GoalConfig, GroundTruth, HandleSignals, Importance, Label, Outcome, Phase, Recording,
    TrialMeta,
};
use serde::{Deserialize, Serialize};

/// The paper's layout: 3 goals 2.4 m away, 40° apart, g2 straight ahead (+x).
pub fn goals() -> Vec<Goal> {
    goals_n(3)
}

/// `n` goals 2.4 m away, 40° apart, centred on +x.
pub fn goals_n(n: usize) -> Vec<Goal> {
    (0..n)
        .map(|i| {
            let a = (i as f64 - (n as f64 - 1.0) / 2.0) * 40f64.to_radians();
            Goal {
                name: format!("g{}", i + 1),
                position: [2.4 * a.cos(), 2.4 * a.sin()],
            }
        })
        .collect()
}

/// A trial where both partners head for `goal` (1-based) after reacting to
/// the beep at 1 s; `reaction` per partner, seconds after the beep.
pub fn synthetic_trial(index: usize, goal: usize, reaction: [f64; 2], seed: u64) -> Trial {
    synthetic_trial_in(&goals(), index, goal, reaction, seed)
}

/// [`synthetic_trial`] in the layout `gs`.
pub fn synthetic_trial_in(
    gs: &[Goal],
    index: usize,
    goal: usize,
    reaction: [f64; 2],
    seed: u64,
) -> Trial {
    let rate = 200.0;
    let n = 800;
    let gs = gs.to_vec();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, 0.05).unwrap();
    let g = gs[goal - 1].position;
    let dir = {
        let l = (g[0] * g[0] + g[1] * g[1]).sqrt();
        [g[0] / l, g[1] / l]
    };
    let beep = 1.0;
    let time: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
    let mut handles = [HandleSignals::default(), HandleSignals::default()];
    let mut intent = [Vec::new(), Vec::new()];
    let mut phase = [Vec::new(), Vec::new()];
    let offsets = [[0.25, 0.0], [-0.25, 0.0]];
    for k in 0..2 {
        let t_on = beep + reaction[k];
        let mut pos = [offsets[k][0], offsets[k][1]];
        for &t in &time {
            let s = t - t_on;
            // force hump (0.6 s wide) and the speed it builds
            let hump = if (0.0..0.6).contains(&s) {
                (std::f64::consts::PI * s / 0.6).sin().powi(2)
            } else {
                0.0
            };
            let speed = if s <= 0.0 {
                0.0
            } else if s < 0.6 {
                0.5 * (s / 0.6
                    - (2.0 * std::f64::consts::PI * s / 0.6).sin() / (2.0 * std::f64::consts::PI))
            } else {
                0.5
            };
            let fmag = 12.0 * hump + 1.0 * speed;
            let grasp = if k == 0 { -1.0 } else { 1.0 };
            let f = [
                fmag * dir[0] + grasp + noise.sample(&mut rng),
                fmag * dir[1] + noise.sample(&mut rng),
                10.3 + noise.sample(&mut rng),
            ];
            let v = [
                speed * dir[0] + 0.01 * noise.sample(&mut rng),
                speed * dir[1] + 0.01 * noise.sample(&mut rng),
                0.0,
            ];
            pos[0] += v[0] / rate;
            pos[1] += v[1] / rate;
            handles[k].force.push(f);
            handles[k].velocity.push(v);
            handles[k].position.push([pos[0], pos[1], 0.8]);
            intent[k].push(if s >= 0.0 {
                Label::goal(goal)
            } else {
                Label::IDLE
            });
            phase[k].push(if s >= 0.0 {
                Phase::Negotiate
            } else {
                Phase::Rest
            });
        }
    }
    let id = format!("t{index:04}");
    let recording = Recording {
        trial_id: id.clone(),
        sample_rate_hz: rate,
        time,
        beep_time: beep,
        goals: gs.clone(),
        handles,
        tray: None,
    };
    let meta = TrialMeta {
        id,
        index,
        dyad: format!("d{}", index % 5),
        partners: [
            GoalConfig {
                importance: Importance::Hard,
                goal: Some(goal),
            },
            GoalConfig {
                importance: Importance::Soft,
                goal: Some(goal),
            },
        ],
        beep_time: beep,
        n_samples: n,
        goals: gs,
        outcome: Outcome {
            reached_goal: Some(goal),
            ..Outcome::default()
        },
        has_truth: true,
    };
    Trial {
        meta,
        recording,
        truth: Some(GroundTruth { intent, phase }),
    }
}

/// A small study: trials cycling through the goals with varied reactions.
pub fn study(n: usize, seed: u64) -> Vec<Trial> {
    study_in(&goals(), n, seed)
}

/// [`study`] in the layout `gs`, cycling through all its goals.
pub fn study_in(gs: &[Goal], n: usize, seed: u64) -> Vec<Trial> {
    (0..n)
        .map(|i| {
            let r = [0.15 + 0.05 * (i % 4) as f64, 0.2 + 0.04 * (i % 3) as f64];
            synthetic_trial_in(gs, i, 1 + i % gs.len(), r, seed * 1000 + i as u64)
        })
        .collect()
}

/// Nearest class centroid in the reduced space (a test classifier).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NearestCentroid {
    pub centroids: Vec<Vec<f64>>,
    pub d: usize,
}

impl NearestCentroid {
    pub fn fit(ts: &TrainSet, _rng: &mut ChaCha8Rng) -> recognizer::Result<NearestCentroid> {
        let d = ts.n_features;
        let mut c = vec![vec![0.0; d]; ts.n_classes];
        let mut n = vec![0usize; ts.n_classes];
        for i in 0..ts.len() {
            n[ts.y[i]] += 1;
            for (a, b) in c[ts.y[i]].iter_mut().zip(ts.row(i)) {
                *a += b;
            }
        }
        for (ci, ni) in c.iter_mut().zip(&n) {
            if *ni == 0 {
                ci.iter_mut().for_each(|v| *v = f64::INFINITY);
            } else {
                ci.iter_mut().for_each(|v| *v /= *ni as f64);
            }
        }
        Ok(NearestCentroid { centroids: c, d })
    }
}

impl Classifier for NearestCentroid {
    fn n_classes(&self) -> usize {
        self.centroids.len()
    }
    fn n_features(&self) -> usize {
        self.d
    }
    fn scores(&self, x: &[f64], out: &mut [f64]) {
        for (o, c) in out.iter_mut().zip(&self.centroids) {
            let d2: f64 = c.iter().zip(x).map(|(a, b)| (a - b) * (a - b)).sum();
            *o = if d2.is_finite() {
                -d2
            } else {
                f64::NEG_INFINITY
            };
        }
    }
}
