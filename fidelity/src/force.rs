//! Force rows: how band-limited the hands are, and what they do to the tray.
//!
//! People's hand forces are band-limited: the voluntary command cannot
//! change faster than about 5-10 Hz and the arm's impedance low-passes the
//! rest, so a handle force does not jump by newtons from one 5 ms sample to
//! the next. Three measurements over the carried samples:
//!
//! - **per-sample change**: `|ΔF_h|`, the horizontal norm of the change of a
//!   hand's force between consecutive samples (both hands, every pair of
//!   consecutive carried samples);
//! - **force rate (yank)**: `|F_h(t + w) - F_h(t - w)| / 2w` over the span
//!   [`Definitions::rate_window_s`], the sustained rate at which a hand builds
//!   force (what the issue calls force jerk: the tray's jerk is this rate over
//!   its mass);
//! - **peak horizontal tray acceleration**: from the tray IMU when the
//!   recording has one (specific force rotated to the world frame; its
//!   horizontal part is the horizontal acceleration), else from the central
//!   difference of the mean handle velocity.

use recording::Recording;
use serde::{Deserialize, Serialize};

use crate::kinematics::{dist_h, Kinematics};
use crate::Definitions;

/// Where the tray acceleration was read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AccelSource {
    /// The tray IMU.
    Imu,
    /// The derivative of the mean handle velocity.
    HandleVelocity,
}

/// Force measurements of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceMeasures {
    /// Per-sample changes measured (both hands).
    pub steps_total: usize,
    /// Of those, changes not above [`Definitions::step_limit_n`].
    pub steps_within: usize,
    /// Largest per-sample change, N.
    pub step_max: Option<f64>,
    /// 99th percentile of the force rate while carried, N/s.
    pub rate_p99: Option<f64>,
    /// Peak horizontal tray acceleration while carried, m/s².
    pub accel_peak: Option<f64>,
    /// Where the acceleration was read.
    pub accel_source: AccelSource,
}

/// Rotates `v` by the unit quaternion `q = [w, x, y, z]` (normalised here).
fn rotate(q: &[f64; 4], v: &[f64; 3]) -> [f64; 3] {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    let (w, x, y, z) = if n > 0.0 {
        (q[0] / n, q[1] / n, q[2] / n, q[3] / n)
    } else {
        (1.0, 0.0, 0.0, 0.0)
    };
    // v' = v + 2w (u x v) + 2 u x (u x v)
    let u = [x, y, z];
    let c1 = cross(&u, v);
    let c2 = cross(&u, &c1);
    [
        v[0] + 2.0 * (w * c1[0] + c2[0]),
        v[1] + 2.0 * (w * c1[1] + c2[1]),
        v[2] + 2.0 * (w * c1[2] + c2[2]),
    ]
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The force measurements of a trial.
#[must_use]
pub fn measure(rec: &Recording, kin: &Kinematics, defs: &Definitions) -> ForceMeasures {
    let n = rec.len();
    let c = &kin.carried;
    let mut steps_total = 0;
    let mut steps_within = 0;
    let mut step_max: Option<f64> = None;
    for i in 1..n {
        if !(c[i] && c[i - 1]) {
            continue;
        }
        for h in &rec.handles {
            let d = dist_h(&h.force[i], &h.force[i - 1]);
            steps_total += 1;
            if d <= defs.step_limit_n {
                steps_within += 1;
            }
            step_max = Some(step_max.map_or(d, |m| m.max(d)));
        }
    }
    let w = ((0.5 * defs.rate_window_s * rec.sample_rate_hz).round() as usize).max(1);
    let span = 2.0 * w as f64 / rec.sample_rate_hz;
    let mut rates = Vec::new();
    for i in w..n.saturating_sub(w) {
        if c[i - w] && c[i + w] {
            for h in &rec.handles {
                rates.push(dist_h(&h.force[i + w], &h.force[i - w]) / span);
            }
        }
    }
    let (accel, accel_source) = match &rec.tray {
        Some(t) if t.imu_accel.len() == n && t.orientation.len() == n => (
            (0..n)
                .map(|i| {
                    let a = rotate(&t.orientation[i], &t.imu_accel[i]);
                    a[0].hypot(a[1])
                })
                .collect::<Vec<f64>>(),
            AccelSource::Imu,
        ),
        _ => {
            let [h1, h2] = &rec.handles;
            let v = |i: usize, j: usize| 0.5 * (h1.velocity[i][j] + h2.velocity[i][j]);
            let a = (0..n)
                .map(|i| {
                    if i == 0 || i + 1 >= n {
                        return 0.0;
                    }
                    let ax = (v(i + 1, 0) - v(i - 1, 0)) * 0.5 * rec.sample_rate_hz;
                    let ay = (v(i + 1, 1) - v(i - 1, 1)) * 0.5 * rec.sample_rate_hz;
                    ax.hypot(ay)
                })
                .collect();
            (a, AccelSource::HandleVelocity)
        }
    };
    let accel_peak = (0..n)
        .filter(|&i| c[i])
        .map(|i| accel[i])
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
    ForceMeasures {
        steps_total,
        steps_within,
        step_max,
        rate_p99: crate::stats::quantile(&rates, 0.99),
        accel_peak,
        accel_source,
    }
}

/// Yaw of the tray: largest departure from its first sample, degrees, and
/// peak yaw rate (central difference of the handle-line yaw over
/// [`Definitions::rate_window_s`]), rad/s.
#[must_use]
pub fn yaw(rec: &Recording, kin: &Kinematics, defs: &Definitions) -> (f64, f64) {
    let y0 = kin.yaw.first().copied().unwrap_or(0.0);
    let range = kin
        .yaw
        .iter()
        .map(|y| (y - y0).abs())
        .fold(0.0, f64::max)
        .to_degrees();
    let w = ((0.5 * defs.rate_window_s * rec.sample_rate_hz).round() as usize).max(1);
    let span = 2.0 * w as f64 / rec.sample_rate_hz;
    let n = kin.yaw.len();
    let rate = (w..n.saturating_sub(w))
        .map(|i| ((kin.yaw[i + w] - kin.yaw[i - w]) / span).abs())
        .fold(0.0, f64::max);
    (range, rate)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::{Carry, Push};

    fn run(c: &Carry) -> (ForceMeasures, f64, f64) {
        let rec = c.recording();
        let d = Definitions::default();
        let k = Kinematics::of(&rec, &d);
        let (yr, yw) = yaw(&rec, &k, &d);
        (measure(&rec, &k, &d), yr, yw)
    }

    #[test]
    fn a_smooth_carry_has_no_force_step() {
        let (f, _, _) = run(&Carry::default());
        assert!(f.steps_total > 1000);
        assert_eq!(f.steps_within, f.steps_total);
        assert!(f.step_max.unwrap() < 0.5, "{f:?}");
        assert!(f.rate_p99.unwrap() < 100.0, "{f:?}");
        assert!(f.accel_peak.unwrap() < 1.5, "{f:?}");
    }

    #[test]
    fn a_force_step_is_caught() {
        // The first partner pushes 3 N along x from 4 s to 9 s, built up over
        // `ramp_s` (0: a step).
        let push_3n = |ramp_s: f64| {
            run(&Carry {
                pushes: vec![Push {
                    partner: 0,
                    from: 4.0,
                    to: 9.0,
                    force: [3.0, 0.0],
                    ramp_s,
                }],
                ..Carry::default()
            })
            .0
        };
        let f = push_3n(0.0);
        let m = f.step_max.unwrap();
        assert!((m - 3.0).abs() < 0.3, "{m}");
        assert_eq!(f.steps_total - f.steps_within, 1, "one sample over 1.5 N");
        // The same 3 N built up over 0.2 s stays under the limit.
        let f = push_3n(0.2);
        assert!(f.step_max.unwrap() < 0.5, "{f:?}");
    }

    #[test]
    fn imu_and_handle_velocity_give_the_same_acceleration() {
        let base = Carry {
            noise_n: 0.0,
            hold_n: 0.0,
            ..Carry::default()
        };
        let (a, _, _) = run(&base);
        let (b, _, _) = run(&Carry {
            with_tray: true,
            yaw_turn_deg: 30.0,
            ..base.clone()
        });
        assert_eq!(a.accel_source, AccelSource::HandleVelocity);
        assert_eq!(b.accel_source, AccelSource::Imu);
        // Minimum jerk over 2.4 m in 4.8 s: peak 5.77 d / T^2 = 0.60 m/s^2.
        let expect = 5.7735 * 2.4 / 4.8f64.powi(2);
        for v in [a.accel_peak.unwrap(), b.accel_peak.unwrap()] {
            assert!((v - expect).abs() < 0.02, "{v} vs {expect}");
        }
    }

    #[test]
    fn a_spinning_tray_is_caught() {
        let (_, range, rate) = run(&Carry::default());
        assert!(range < 1.0 && rate < 0.05, "{range} {rate}");
        let (_, range, rate) = run(&Carry {
            yaw_turn_deg: 170.0,
            ..Carry::default()
        });
        assert!((range - 170.0).abs() < 0.5, "{range}");
        // Minimum jerk: peak rate 1.875 x turn / T.
        let expect = 1.875 * 170f64.to_radians() / 4.8;
        assert!((rate - expect).abs() < 0.01, "{rate} vs {expect}");
    }
}
