//! Power indices (paper section 2.2.1, Eq. 1 and 2).
//!
//! Raw interaction power `P_k = F_k · v_k` and the power projected on the
//! direction of goal `i`, `P_k^i = (F_k · u_k^i)(v_k · u_k^i)`, where
//! `u_k^i` is the horizontal unit vector from partner k's current grasp point
//! (handle position) to goal i.
//!
//! Both use the **horizontal** components of force and velocity (x, y; z is
//! up). The vertical force is mostly weight support (about +10.3 N per
//! handle) and the vertical velocity comes from lifting and gait bounce, so a
//! 3-D dot product would add lift and walking humps that carry no intent; the
//! paper's features (Table 1) are horizontal too.

use recording::{Goal, Recording};

use crate::{Error, Result};

/// One partner's handle at one sample: force applied by the partner on the
/// tray, handle position and handle velocity (world frame, SI units).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HandleSample {
    /// Force applied by the partner on the tray, N.
    pub force: [f64; 3],
    /// Handle (grasp point) position, m.
    pub position: [f64; 3],
    /// Handle velocity, m/s.
    pub velocity: [f64; 3],
}

/// Both handles at one sample; index k is partner k + 1.
pub type DyadSample = [HandleSample; 2];

/// The sample `i` of a recording.
#[must_use]
pub fn dyad_sample(rec: &Recording, i: usize) -> DyadSample {
    let h = |k: usize| HandleSample {
        force: rec.handles[k].force[i],
        position: rec.handles[k].position[i],
        velocity: rec.handles[k].velocity[i],
    };
    [h(0), h(1)]
}

/// Checks that a recording has consistent lengths, at least one goal, a
/// positive sample rate and finite samples.
pub fn validate_recording(rec: &Recording) -> Result<()> {
    let n = rec.time.len();
    let bad = |m: String| Err(Error::recording(&rec.trial_id, m));
    if !(rec.sample_rate_hz.is_finite() && rec.sample_rate_hz > 0.0) {
        return bad(format!(
            "sample_rate_hz must be > 0, found {}",
            rec.sample_rate_hz
        ));
    }
    if rec.goals.is_empty() {
        return bad("the recording has no goals".into());
    }
    if rec.goals.len() > 62 {
        return bad(format!(
            "at most 62 goals are supported, found {}",
            rec.goals.len()
        ));
    }
    if let Some(g) = rec
        .goals
        .iter()
        .find(|g| !g.position.iter().all(|v| v.is_finite()))
    {
        return bad(format!("goal `{}` has a non-finite position", g.name));
    }
    for (k, h) in rec.handles.iter().enumerate() {
        for (name, len) in [
            ("force", h.force.len()),
            ("position", h.position.len()),
            ("velocity", h.velocity.len()),
        ] {
            if len != n {
                return bad(format!(
                    "handle {} {name} has {len} samples, time has {n}",
                    k + 1
                ));
            }
        }
        for (name, sig) in [
            ("force", &h.force),
            ("position", &h.position),
            ("velocity", &h.velocity),
        ] {
            if let Some(i) = sig.iter().position(|v| !v.iter().all(|x| x.is_finite())) {
                return bad(format!(
                    "handle {} {name} is not finite at sample {i}",
                    k + 1
                ));
            }
        }
    }
    if !rec.beep_time.is_finite() {
        return bad("beep_time is not finite".into());
    }
    Ok(())
}

/// Goal positions `[x, y]` of a goal list.
#[must_use]
pub fn goal_positions(goals: &[Goal]) -> Vec<[f64; 2]> {
    goals.iter().map(|g| g.position).collect()
}

/// Horizontal unit vector from `from` (a handle position) to `goal`; the zero
/// vector when the handle is on the goal (closer than 1 µm).
#[inline]
#[must_use]
pub fn goal_unit(from: &[f64; 3], goal: &[f64; 2]) -> [f64; 2] {
    let dx = goal[0] - from[0];
    let dy = goal[1] - from[1];
    let n = (dx * dx + dy * dy).sqrt();
    if n < 1e-6 {
        [0.0, 0.0]
    } else {
        [dx / n, dy / n]
    }
}

/// Horizontal dot product of a 3-vector with a 2-D unit vector.
#[inline]
#[must_use]
pub fn proj(a: &[f64; 3], u: &[f64; 2]) -> f64 {
    a[0] * u[0] + a[1] * u[1]
}

/// Raw power `P_k = F_k · v_k` (Eq. 1), horizontal components, watts.
#[inline]
#[must_use]
pub fn raw_power(force: &[f64; 3], velocity: &[f64; 3]) -> f64 {
    force[0] * velocity[0] + force[1] * velocity[1]
}

/// Projected power `P_k^i = (F_k · u)(v_k · u)` (Eq. 2) with `u` the unit
/// vector toward the goal, watts.
#[inline]
#[must_use]
pub fn projected_power(force: &[f64; 3], velocity: &[f64; 3], u: &[f64; 2]) -> f64 {
    proj(force, u) * proj(velocity, u)
}

/// The power indices of a whole recording, per partner.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerSignals {
    /// `raw[k][t]` = `P_k(t)`.
    pub raw: [Vec<f64>; 2],
    /// `projected[k][i][t]` = `P_k^{i+1}(t)`.
    pub projected: [Vec<Vec<f64>>; 2],
}

impl PowerSignals {
    /// Computes raw and projected power for both partners and all goals of
    /// the recording.
    #[must_use]
    pub fn compute(rec: &Recording) -> PowerSignals {
        let goals = goal_positions(&rec.goals);
        let n = rec.len();
        let per = |k: usize| {
            let h = &rec.handles[k];
            let raw: Vec<f64> = (0..n)
                .map(|t| raw_power(&h.force[t], &h.velocity[t]))
                .collect();
            let projected: Vec<Vec<f64>> = goals
                .iter()
                .map(|g| {
                    (0..n)
                        .map(|t| {
                            let u = goal_unit(&h.position[t], g);
                            projected_power(&h.force[t], &h.velocity[t], &u)
                        })
                        .collect()
                })
                .collect();
            (raw, projected)
        };
        let (r0, p0) = per(0);
        let (r1, p1) = per(1);
        PowerSignals {
            raw: [r0, r1],
            projected: [p0, p1],
        }
    }
}

/// Horizontal stretch force `F_str = F_1 - F_2` magnitude at every sample, N.
#[must_use]
pub fn stretch_magnitude(rec: &Recording) -> Vec<f64> {
    let (a, b) = (&rec.handles[0].force, &rec.handles[1].force);
    a.iter()
        .zip(b)
        .map(|(f1, f2)| ((f1[0] - f2[0]).powi(2) + (f1[1] - f2[1]).powi(2)).sqrt())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_power_is_horizontal_dot_product() {
        let f = [3.0, -2.0, 10.3];
        let v = [0.5, 0.25, 0.2];
        assert!((raw_power(&f, &v) - (1.5 - 0.5)).abs() < 1e-12);
    }

    #[test]
    fn projected_power_on_known_vectors() {
        // Handle at the origin, goal straight ahead along +x.
        let u = goal_unit(&[0.0, 0.0, 0.8], &[2.4, 0.0]);
        assert_eq!(u, [1.0, 0.0]);
        // Force 10 N at 45°, velocity 0.5 m/s along x.
        let f = [10.0 / 2f64.sqrt(), 10.0 / 2f64.sqrt(), 0.0];
        let v = [0.5, 0.0, 0.0];
        let p = projected_power(&f, &v, &u);
        assert!((p - 10.0 / 2f64.sqrt() * 0.5).abs() < 1e-12);
        // Goal at +90°: the force has a component, the velocity none.
        let u2 = goal_unit(&[0.0, 0.0, 0.0], &[0.0, 3.0]);
        assert!(projected_power(&f, &v, &u2).abs() < 1e-12);
        // Pulling backwards while moving forwards: negative projected power.
        let p3 = projected_power(&[-5.0, 0.0, 0.0], &v, &u);
        assert!((p3 + 2.5).abs() < 1e-12);
    }

    #[test]
    fn projection_equals_cosine_form_of_eq2() {
        // Eq. 2: |F||v| cos(F, g) cos(v, g).
        let f = [4.0, 3.0, 0.0];
        let v = [0.0, 2.0, 0.0];
        let from = [1.0, 1.0, 0.0];
        let goal = [1.0 + 3.0, 1.0 + 4.0];
        let u = goal_unit(&from, &goal);
        let cf = (4.0 * 3.0 + 3.0 * 4.0) / (5.0 * 5.0);
        let cv = (2.0 * 4.0) / (2.0 * 5.0);
        let expect = 5.0 * 2.0 * cf * cv;
        assert!((projected_power(&f, &v, &u) - expect).abs() < 1e-12);
    }

    #[test]
    fn unit_vector_on_the_goal_is_zero() {
        assert_eq!(goal_unit(&[1.0, 2.0, 0.0], &[1.0, 2.0]), [0.0, 0.0]);
    }
}
