//! Cheap checks of an imported trial that catch the usual mapping mistakes
//! without refusing the data: each returns warnings (printed by `comanip
//! import`, kept in [`super::BatchReport::warnings`]).

use recording::{Goal, HandleSignals};

/// Median of `x` (NaN-free), 0 for an empty slice.
fn median(mut x: Vec<f64>) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

/// The format's sign convention: forces are those applied **by** the
/// partners **on** the tray, so while the tray is carried each `f_z` is
/// about `+m g / 2`. A sensor that reads the tray's force on the hand gives
/// the opposite sign: a median vertical force below -1 N over the trial
/// points to it.
#[must_use]
pub fn force_sign(id: &str, handles: &[HandleSignals; 2]) -> Vec<String> {
    let mut w = Vec::new();
    for (k, h) in handles.iter().enumerate() {
        let m = median(h.force.iter().map(|f| f[2]).collect());
        if m < -1.0 {
            w.push(format!(
                "trial `{id}`: partner {}'s vertical force has a median of {m:.2} N, but forces \
                 are those applied by the partner on the tray (f_z ≈ +m g / 2 while holding it); \
                 if the sensor reads the tray's force on the hand, set \
                 force_axes = [\"-x\", \"-y\", \"-z\"] for this [[partner]]",
                k + 1
            ));
        }
    }
    w
}

/// Goals that lie on one line through the start, on opposite sides: the
/// projected power `(F·u)(v·u)` is the same for a direction `u` and `-u`,
/// so the power features cannot tell such goals apart. The start is the
/// midpoint of the two handles at the first sample.
#[must_use]
pub fn opposite_goals(id: &str, goals: &[Goal], handles: &[HandleSignals; 2]) -> Vec<String> {
    let (Some(a), Some(b)) = (handles[0].position.first(), handles[1].position.first()) else {
        return Vec::new();
    };
    let start = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
    let dirs: Vec<Option<[f64; 2]>> = goals
        .iter()
        .map(|g| {
            let d = [g.position[0] - start[0], g.position[1] - start[1]];
            let n = d[0].hypot(d[1]);
            (n > 1e-3).then(|| [d[0] / n, d[1] / n])
        })
        .collect();
    let mut w = Vec::new();
    for i in 0..goals.len() {
        for j in i + 1..goals.len() {
            if let (Some(u), Some(v)) = (dirs[i], dirs[j]) {
                let cos = u[0] * v[0] + u[1] * v[1];
                if cos < -(5.0f64.to_radians().cos()) {
                    w.push(format!(
                        "trial `{id}`: goals `{}` and `{}` lie on one line through the start \
                         ({:.0}° apart), on opposite sides: the projected power (F·u)(v·u) is \
                         the same for u and -u, so the recognizer's power features cannot tell \
                         them apart",
                        goals[i].name,
                        goals[j].name,
                        cos.clamp(-1.0, 1.0).acos().to_degrees()
                    ));
                }
            }
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    fn handles(fz: f64) -> [HandleSignals; 2] {
        let h = |y: f64| HandleSignals {
            force: vec![[0.0, 0.0, fz]; 5],
            position: vec![[0.0, y, 0.8]; 5],
            velocity: vec![[0.0; 3]; 5],
        };
        [h(-0.3), h(0.3)]
    }

    fn goal(name: &str, x: f64, y: f64) -> Goal {
        Goal {
            name: name.into(),
            position: [x, y],
        }
    }

    #[test]
    fn a_reversed_sensor_is_flagged_and_the_convention_is_not() {
        assert!(force_sign("a", &handles(10.3)).is_empty());
        let w = force_sign("a", &handles(-10.3));
        assert_eq!(w.len(), 2);
        assert!(
            w[0].contains("partner 1") && w[0].contains("-10.30 N"),
            "{w:?}"
        );
    }

    #[test]
    fn opposite_goals_are_flagged_and_a_fan_is_not() {
        let fan = [
            goal("g1", 1.8, -1.5),
            goal("g2", 2.4, 0.0),
            goal("g3", 1.8, 1.5),
        ];
        assert!(opposite_goals("a", &fan, &handles(10.0)).is_empty());
        let line = [goal("front", 2.0, 0.0), goal("back", -2.0, 0.01)];
        let w = opposite_goals("a", &line, &handles(10.0));
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("`front` and `back`"), "{w:?}");
    }
}
