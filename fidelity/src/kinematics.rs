//! Derived signals of one trial that every row reads: when the tray is
//! carried, where it is and how fast it moves, its yaw, and the stretch.
//!
//! Everything is computed from the handle signals alone (force, position and
//! velocity of both handles), which every dataset has, real or simulated;
//! only the tray acceleration prefers the tray IMU when the recording has
//! one. The tray centre is taken as the midpoint of the two grasp points (a
//! rigid tray held at its two handles), its velocity as the mean of the
//! handle velocities, and its yaw as the direction of the handle line.

use recording::Recording;

use crate::Definitions;

/// The derived signals of one trial, one entry per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Kinematics {
    /// Both handles are up (see [`Definitions::carried_fraction`]).
    pub carried: Vec<bool>,
    /// First carried sample.
    pub carried_start: Option<usize>,
    /// First sample where a handle has risen by
    /// [`Definitions::lift_start_m`]; `None` when the recording starts with
    /// the tray already up.
    pub lift_start: Option<usize>,
    /// Handle midpoint (tray centre), m.
    pub centre: Vec<[f64; 3]>,
    /// Horizontal speed of the tray centre, m/s.
    pub speed_h: Vec<f64>,
    /// 3-D speed of the tray centre, m/s.
    pub speed_3d: Vec<f64>,
    /// Unit horizontal vector from handle 1 to handle 2 (the tray axis).
    pub axis: Vec<[f64; 2]>,
    /// Yaw of the handle line, unwrapped, rad.
    pub yaw: Vec<f64>,
    /// Stretch: `(F2 - F1) · axis`, N; positive when the partners pull the
    /// handles apart, negative when they push them together.
    pub stretch: Vec<f64>,
    /// First sample at or after the beep.
    pub beep: usize,
}

impl Kinematics {
    /// The derived signals of `rec`.
    #[must_use]
    pub fn of(rec: &Recording, defs: &Definitions) -> Kinematics {
        let n = rec.len();
        let [h1, h2] = &rec.handles;
        let centre = midpoints(&h1.position[..n], &h2.position[..n]);
        let vel = midpoints(&h1.velocity[..n], &h2.velocity[..n]);
        let speed_h = vel.iter().map(|v| v[0].hypot(v[1])).collect();
        let speed_3d = vel.iter().map(norm3).collect();
        let mut axis = Vec::with_capacity(n);
        let mut yaw = Vec::with_capacity(n);
        let mut last = [0.0, 1.0];
        for i in 0..n {
            let (a, b) = (h1.position[i], h2.position[i]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len = dx.hypot(dy);
            // Handles on top of each other (cannot happen with a rigid tray):
            // keep the last direction.
            if len > 1e-6 {
                last = [dx / len, dy / len];
            }
            axis.push(last);
            let y = last[1].atan2(last[0]);
            yaw.push(match yaw.last() {
                Some(&p) => p + wrap(y - p),
                None => y,
            });
        }
        let stretch = (0..n)
            .map(|i| {
                let (f1, f2) = (h1.force[i], h2.force[i]);
                (f2[0] - f1[0]) * axis[i][0] + (f2[1] - f1[1]) * axis[i][1]
            })
            .collect();
        let (carried, lift_start) = carried_mask(rec, defs);
        let carried_start = carried.iter().position(|&c| c);
        Kinematics {
            carried,
            carried_start,
            lift_start,
            centre,
            speed_h,
            speed_3d,
            axis,
            yaw,
            stretch,
            beep: rec.index_at(rec.beep_time).min(n.saturating_sub(1)),
        }
    }

    /// Number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.carried.len()
    }

    /// `true` for a recording without samples.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.carried.is_empty()
    }
}

/// The midpoint of each pair of 3-vectors (of the handles: the tray
/// centre, or with velocities its velocity).
fn midpoints(a: &[[f64; 3]], b: &[[f64; 3]]) -> Vec<[f64; 3]> {
    a.iter()
        .zip(b)
        .map(|(a, b)| {
            [
                0.5 * (a[0] + b[0]),
                0.5 * (a[1] + b[1]),
                0.5 * (a[2] + b[2]),
            ]
        })
        .collect()
}

/// Euclidean norm of a 3-vector.
#[must_use]
pub fn norm3(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Distance between two points.
#[must_use]
pub fn dist3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    norm3(&[a[0] - b[0], a[1] - b[1], a[2] - b[2]])
}

/// Horizontal norm of the difference of two forces.
#[must_use]
pub fn dist_h(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// An angle wrapped into (-π, π].
#[must_use]
pub fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut r = a.rem_euclid(t);
    if r > std::f64::consts::PI {
        r -= t;
    }
    r
}

/// The carried mask and the lift start.
///
/// Per handle: `z0` its first height, `top` its highest; the carrying level is
/// the median height of the samples above the half-way mark `z0 + (top -
/// z0) / 2` (robust to the gait bounce and to the put-down), and the handle is
/// up at or above `z0 + carried_fraction * (level - z0)`. A handle that never
/// rises `min_lift_m` was up from the start (the recording begins with the
/// tray held): it counts as up while not `min_lift_m` below its start.
fn carried_mask(rec: &Recording, defs: &Definitions) -> (Vec<bool>, Option<usize>) {
    let n = rec.len();
    let mut up = vec![true; n];
    let mut lift_start: Option<usize> = None;
    for h in &rec.handles {
        let z: Vec<f64> = h.position.iter().map(|p| p[2]).collect();
        let Some(&z0) = z.first() else {
            return (Vec::new(), None);
        };
        let top = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if top - z0 < defs.min_lift_m {
            for (u, &v) in up.iter_mut().zip(&z) {
                *u &= v > z0 - defs.min_lift_m;
            }
            continue;
        }
        let half = z0 + 0.5 * (top - z0);
        let above: Vec<f64> = z.iter().copied().filter(|&v| v >= half).collect();
        let level = crate::stats::median(&above).unwrap_or(top);
        let thr = z0 + defs.carried_fraction * (level - z0);
        for (u, &v) in up.iter_mut().zip(&z) {
            *u &= v >= thr;
        }
        if let Some(i) = z.iter().position(|&v| v > z0 + defs.lift_start_m) {
            lift_start = Some(lift_start.map_or(i, |l| l.min(i)));
        }
    }
    (up, lift_start)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::Carry;

    #[test]
    fn a_lifted_tray_is_carried_between_lift_and_put_down() {
        let c = Carry::default();
        let rec = c.recording();
        let k = Kinematics::of(&rec, &Definitions::default());
        let t_up = rec.time[k.carried_start.unwrap()];
        // The minimum-jerk lift passes 90 % of its height at 0.755 of its
        // duration (10 s^3 - 15 s^4 + 6 s^5 = 0.9).
        let expect = c.lift_at + 0.755 * c.lift_s;
        assert!((t_up - expect).abs() < 0.015, "{t_up} vs {expect}");
        assert!(rec.time[k.lift_start.unwrap()] < t_up);
        assert!(!k.carried[0]);
        assert!(k.carried[rec.index_at(c.walk_at + 1.0)]);
    }

    #[test]
    fn stretch_is_positive_when_pulled_apart_whatever_the_yaw() {
        // Partner 1 at -y pulls toward -y, partner 2 at +y toward +y: apart.
        let c = Carry {
            squeeze: -4.0,
            ..Carry::default()
        };
        let rec = c.recording();
        let k = Kinematics::of(&rec, &Definitions::default());
        let i = rec.index_at(c.walk_at - 0.2);
        assert!((k.stretch[i] - 8.0).abs() < 0.3, "{}", k.stretch[i]);
        // The same tray turned by 180 degrees: still apart.
        let spun = Carry {
            squeeze: -4.0,
            yaw_turn_deg: 180.0,
            ..Carry::default()
        };
        let rec = spun.recording();
        let k = Kinematics::of(&rec, &Definitions::default());
        let j = rec.len() - 10;
        assert!((k.stretch[j] - 8.0).abs() < 0.5, "{}", k.stretch[j]);
        assert!((k.yaw[j] - k.yaw[0]).abs() > 3.0, "yaw unwrapped");
    }

    #[test]
    fn wrap_stays_in_range() {
        for a in [-7.0, -3.2, 0.0, 3.2, 7.0, 100.0] {
            let w = wrap(a);
            assert!(w > -std::f64::consts::PI && w <= std::f64::consts::PI);
            let turns = (a - w) / std::f64::consts::TAU;
            assert!((turns - turns.round()).abs() < 1e-9, "{a} -> {w}");
        }
    }
}
