//! Figures 2 and 5 on plain per-partner traces: power signals with the
//! idle and action phases shaded, and the voted real-time prediction (with
//! the simulator's true intent beside it).

use crate::plot::{
    step_points, thin, Figure, Legend, Panel, Series, Span, ACTION_COLOR, IDLE_COLOR,
};

/// What one partner of one trial looked like to the recognizer.
#[derive(Debug, Clone, PartialEq)]
pub struct PartnerTrace {
    /// Caption, e.g. `partner 1 (hard g3)`.
    pub title: String,
    /// Sample times, s.
    pub time: Vec<f64>,
    /// Raw power `P_k`, W.
    pub raw_power: Vec<f64>,
    /// Projected power `P_k^i` per goal, W.
    pub proj_power: Vec<Vec<f64>>,
    /// Voted prediction per sample (class index; `None` before a window fits).
    pub predicted: Vec<Option<u8>>,
    /// The simulator's true intent per sample (class index), when known.
    pub truth: Option<Vec<u8>>,
    /// The idle phase `[beep, t0]` of the annotation, s.
    pub idle: Option<(f64, f64)>,
    /// The detected action phase `[t0, tf]`, s.
    pub action: Option<(f64, f64)>,
    /// Beep time, s.
    pub beep: f64,
}

fn shade(mut p: Panel, tr: &PartnerTrace) -> Panel {
    for (phase, name, color) in [
        (tr.idle, "idle", IDLE_COLOR),
        (tr.action, "action phase", ACTION_COLOR),
    ] {
        if let Some((start, end)) = phase {
            p = p.span(Span {
                start,
                end,
                name: name.into(),
                color,
            });
        }
    }
    p.vline(tr.beep, "beep")
}

fn x_range(tr: &PartnerTrace) -> (f64, f64) {
    let t0 = tr.time.first().copied().unwrap_or(0.0);
    let t1 = tr.time.last().copied().unwrap_or(1.0);
    (t0, t1.max(t0 + 1e-3))
}

/// The power panel of one partner: `P_k` and each `P_k^i`, phases shaded.
#[must_use]
pub fn power_panel(tr: &PartnerTrace, caption: &str) -> Panel {
    let (x0, x1) = x_range(tr);
    let mut p = Panel::new(caption.to_owned(), "time (s)", "power (W)").x_range(x0, x1);
    let pts = |v: &[f64]| {
        thin(
            tr.time.iter().copied().zip(v.iter().copied()).collect(),
            1500,
        )
    };
    p = p.series(Series::new("P (raw)", pts(&tr.raw_power), 7));
    for (i, v) in tr.proj_power.iter().enumerate() {
        p = p.series(Series::new(format!("P^g{}", i + 1), pts(v), i));
    }
    shade(p, tr).legend(Legend::UpperRight)
}

/// The prediction panel of one partner: voted prediction (and true intent).
#[must_use]
pub fn prediction_panel(tr: &PartnerTrace, caption: &str, n_goals: usize) -> Panel {
    let (x0, x1) = x_range(tr);
    let ticks: Vec<String> = std::iter::once("idle".to_owned())
        .chain((1..=n_goals).map(|i| format!("g{i}")))
        .collect();
    let mut p = Panel::new(caption.to_owned(), "time (s)", "intent").x_range(x0, x1);
    let (t, y): (Vec<f64>, Vec<f64>) = tr
        .time
        .iter()
        .zip(&tr.predicted)
        .filter_map(|(&t, l)| l.map(|l| (t, f64::from(l))))
        .unzip();
    if let Some(truth) = &tr.truth {
        // Drawn slightly below the prediction so both stay visible.
        let y: Vec<f64> = truth.iter().map(|&l| f64::from(l) - 0.08).collect();
        p = p.series(Series::new("true intent", step_points(&tr.time, &y), 2));
    }
    p = p.series(Series::new("prediction (voted)", step_points(&t, &y), 3));
    shade(p, tr).y_ticks(ticks).legend(Legend::UpperLeft)
}

/// Figure 2: the action-phase detection on one trial's power signals.
#[must_use]
pub fn figure2(caption: &str, partners: &[PartnerTrace; 2]) -> Figure {
    let panels = partners
        .iter()
        .map(|tr| power_panel(tr, &tr.title))
        .collect();
    Figure::grid(
        format!("Figure 2: action-phase detection — {caption}"),
        1,
        2,
        panels,
    )
    .size(1300, 460)
}

/// Figure 5: for each case, the real-time prediction per partner (row 1)
/// above the power signals (row 2).
#[must_use]
pub fn figure5(cases: &[(String, [PartnerTrace; 2])], n_goals: usize) -> Figure {
    let mut panels = Vec::new();
    for (caption, tr) in cases {
        for t in tr {
            panels.push(prediction_panel(
                t,
                &format!("{caption}: {}", t.title),
                n_goals,
            ));
        }
        for t in tr {
            panels.push(power_panel(t, &format!("{}: power", t.title)));
        }
    }
    let rows = 2 * cases.len().max(1);
    Figure::grid(
        "Figure 5: real-time prediction (AdaBoost, FS1, W60, LDA, voting buffer 25)",
        rows,
        2,
        panels,
    )
    .size(1400, 330 * rows as u32 + 50)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace() -> PartnerTrace {
        let time: Vec<f64> = (0..400).map(|i| f64::from(i) * 0.005).collect();
        let hump = |c: f64| {
            time.iter()
                .map(|&t| (-(t - c).powi(2) * 20.0).exp())
                .collect::<Vec<_>>()
        };
        PartnerTrace {
            title: "partner 1 (hard g1)".into(),
            raw_power: hump(1.0),
            proj_power: vec![hump(1.0), hump(1.2), hump(1.4)],
            predicted: time
                .iter()
                .map(|&t| (t > 0.2).then_some(u8::from(t > 0.9)))
                .collect(),
            truth: Some(time.iter().map(|&t| u8::from(t > 0.8)).collect()),
            idle: Some((0.5, 0.8)),
            action: Some((0.8, 1.0)),
            beep: 0.5,
            time,
        }
    }

    #[test]
    fn trace_figures_have_the_paper_layout_and_render() {
        let f2 = figure2("trial 0", &[trace(), trace()]);
        assert_eq!(f2.panels.len(), 2);
        assert_eq!(f2.panels[0].series.len(), 4);
        assert_eq!(f2.panels[0].spans.len(), 2);
        let f5 = figure5(
            &[
                ("a".into(), [trace(), trace()]),
                ("b".into(), [trace(), trace()]),
            ],
            3,
        );
        assert_eq!((f5.rows, f5.cols, f5.panels.len()), (4, 2, 8));
        assert_eq!(f5.panels[0].y_ticks.as_ref().unwrap().len(), 4);
        let d = tempfile::tempdir().unwrap();
        crate::plot::write_figure(d.path(), "f5", &f5).unwrap();
        assert!(d.path().join("f5.png").exists());
    }
}
