//! The paper's tables (2-5), the extra tables the simulator makes possible
//! (labels against the true intent, the naive baseline, reduction sweep),
//! the qualitative findings, and figures 3 and 4 — all built from a
//! [`ResultSet`] of plain numbers.

use crate::findings::{non_decreasing, Finding};
use crate::paper;
use crate::plot::{Confusion, Figure, Legend, Panel, Series};
use crate::results::{CellKey, LabelUse, ResultSet};
use crate::table::{Cell, Table};

/// The grid of cells a reproduction runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Models (`svm`, `adaboost`, `forest`, `mlp`).
    pub models: Vec<String>,
    /// Feature sets of table 2.
    pub feature_sets: Vec<u32>,
    /// Windows of table 4.
    pub windows: Vec<usize>,
    /// PCA component counts of figure 3.
    pub pca: Vec<usize>,
    /// LDA component counts of figure 3 below the full C-1 (`lda`).
    pub lda: Vec<usize>,
    /// Number of goals (LDA has at most N components).
    pub n_goals: usize,
}

impl Grid {
    /// The paper's grid for `models` and `n_goals` goals: feature sets 1-3,
    /// windows 20/40/60/80, PCA 2..96 components, LDA 1..N.
    #[must_use]
    pub fn paper(models: Vec<String>, n_goals: usize) -> Self {
        Grid {
            models,
            feature_sets: vec![1, 2, 3],
            windows: paper::WINDOWS.to_vec(),
            pca: vec![2, 4, 8, 16, 32, 64, 96],
            lda: (1..n_goals).collect(),
            n_goals,
        }
    }

    /// Every cell the tables and figure 3 need, without duplicates, in a
    /// stable order (the default cell of each model first).
    #[must_use]
    pub fn cells(&self) -> Vec<CellKey> {
        let mut v: Vec<CellKey> = Vec::new();
        let mut add = |k: CellKey| {
            if !v.contains(&k) {
                v.push(k);
            }
        };
        for m in &self.models {
            add(CellKey::default_for(m));
        }
        for m in &self.models {
            for &fs in &self.feature_sets {
                add(CellKey::new(m, fs, 60, "lda"));
            }
            for &w in &self.windows {
                add(CellKey::new(m, 1, w, "lda"));
            }
            add(CellKey::new(m, 1, 60, "none"));
            for &k in &self.pca {
                add(CellKey::new(m, 1, 60, &format!("pca:{k}")));
            }
            for &k in &self.lda {
                add(CellKey::new(m, 1, 60, &format!("lda:{k}")));
            }
            add(CellKey::default_for(m).labels(LabelUse::PipelineVsTruth));
            add(CellKey::default_for(m).labels(LabelUse::Truth));
        }
        v
    }
}

fn num(v: Option<f64>) -> Cell {
    v.map_or(Cell::Missing, Cell::Num)
}

/// Table 2: macro-F1 of goal classes, model × feature set (window 60, LDA).
#[must_use]
pub fn table2(rs: &ResultSet, g: &Grid) -> Table {
    let mut t = Table::new(
        "table2",
        "Table 2: macro-F1 of the goal classes per model and feature set (window 60, LDA)",
        "model",
        g.feature_sets.iter().map(|f| format!("fs{f}")).collect(),
    );
    for m in &g.models {
        t.push(
            m.as_str(),
            g.feature_sets
                .iter()
                .map(|&fs| num(rs.f1(&CellKey::new(m, fs, 60, "lda"))))
                .collect(),
        );
    }
    t
}

/// Table 3: precision, recall, F1 per class and model (feature set 1, window 60, LDA).
#[must_use]
pub fn table3(rs: &ResultSet, g: &Grid) -> Table {
    let classes: Vec<String> = std::iter::once("idle".to_owned())
        .chain((1..=g.n_goals).map(|i| format!("g{i}")))
        .collect();
    let mut cols = Vec::new();
    for c in &classes {
        for m in ["precision", "recall", "f1"] {
            cols.push(format!("{c}.{m}"));
        }
    }
    let mut t = Table::new(
        "table3",
        "Table 3: precision, recall and F1 per class (feature set 1, window 60, LDA)",
        "model",
        cols,
    );
    for m in &g.models {
        let met = rs.metrics(&CellKey::default_for(m));
        let mut cells = Vec::new();
        for c in &classes {
            let prf = met.and_then(|x| x.class(c));
            cells.push(num(prf.map(|p| p.precision)));
            cells.push(num(prf.map(|p| p.recall)));
            cells.push(num(prf.map(|p| p.f1)));
        }
        t.push(m.as_str(), cells);
    }
    t
}

/// Table 4: macro-F1 per window and model, and the transition delay per
/// window (rows `delay_s(<model>)`; the paper gives AdaBoost's only).
#[must_use]
pub fn table4(rs: &ResultSet, g: &Grid) -> Table {
    let mut t = Table::new(
        "table4",
        "Table 4: macro-F1 of the goal classes per window (feature set 1, LDA) and transition delay (s)",
        "model",
        g.windows.iter().map(|w| format!("w{w}")).collect(),
    );
    for m in &g.models {
        t.push(
            m.as_str(),
            g.windows
                .iter()
                .map(|&w| num(rs.f1(&CellKey::new(m, 1, w, "lda"))))
                .collect(),
        );
    }
    for m in &g.models {
        t.push(
            format!("delay_s({m})"),
            g.windows
                .iter()
                .map(|&w| {
                    num(rs
                        .metrics(&CellKey::new(m, 1, w, "lda"))
                        .and_then(|x| x.delay_s))
                })
                .collect(),
        );
    }
    t
}

/// Table 5: average precision of the goal classes, successful transition
/// rate and negotiated-goal prediction per model.
#[must_use]
pub fn table5(rs: &ResultSet, g: &Grid) -> Table {
    let mut t = Table::new(
        "table5",
        "Table 5: signal-level accuracy (feature set 1, window 60, LDA, voting buffer 25)",
        "metric",
        g.models.clone(),
    );
    let get = |m: &String| rs.metrics(&CellKey::default_for(m));
    t.push(
        "avg_precision_goals",
        g.models
            .iter()
            .map(|m| num(get(m).map(|x| x.avg_precision_goals())))
            .collect(),
    );
    t.push(
        "transition_rate",
        g.models
            .iter()
            .map(|m| num(get(m).and_then(|x| x.transition_rate)))
            .collect(),
    );
    t.push(
        "negotiated_goal",
        g.models
            .iter()
            .map(|m| num(get(m).and_then(|x| x.negotiated_goal)))
            .collect(),
    );
    t.push(
        "negotiated_goal_n",
        g.models
            .iter()
            .map(|m| num(get(m).map(|x| x.negotiated_n as f64)))
            .collect(),
    );
    t.digits(4)
}

/// The reduction sweep behind figure 3: macro-F1 per model for no reduction,
/// PCA with K components and LDA with K components.
#[must_use]
pub fn table_reduction(rs: &ResultSet, g: &Grid) -> Table {
    let mut cols = vec!["none".to_owned()];
    cols.extend(g.pca.iter().map(|k| format!("pca:{k}")));
    cols.extend(g.lda.iter().map(|k| format!("lda:{k}")));
    cols.push("lda".to_owned());
    let mut t = Table::new(
        "fig3_reduction",
        "Figure 3 data: macro-F1 by reduction and number of components (feature set 1, window 60)",
        "model",
        cols.clone(),
    );
    for m in &g.models {
        t.push(
            m.as_str(),
            cols.iter()
                .map(|c| num(rs.f1(&CellKey::new(m, 1, 60, c))))
                .collect(),
        );
    }
    t
}

/// What the paper could not measure: F1 and delay against the simulator's
/// true intent.
#[must_use]
pub fn table_truth(rs: &ResultSet, g: &Grid) -> Table {
    let cols = vec![
        "f1_pipeline".to_owned(),
        "f1_pipeline_vs_truth".to_owned(),
        "f1_truth".to_owned(),
        "delay_pipeline_s".to_owned(),
        "delay_vs_truth_s".to_owned(),
        "delay_truth_s".to_owned(),
        "transition_vs_truth".to_owned(),
    ];
    let mut t = Table::new(
        "truth",
        "Against the true intent (feature set 1, window 60, LDA): trained on pipeline labels and scored on them (as the paper), trained on pipeline labels and scored on the true intent, trained and scored on the true intent",
        "model",
        cols,
    );
    for m in &g.models {
        let k = CellKey::default_for(m);
        let p = rs.metrics(&k);
        let pt = rs.metrics(&k.clone().labels(LabelUse::PipelineVsTruth));
        let tt = rs.metrics(&k.clone().labels(LabelUse::Truth));
        t.push(
            m.as_str(),
            vec![
                num(p.map(|x| x.macro_f1_goals)),
                num(pt.map(|x| x.macro_f1_goals)),
                num(tt.map(|x| x.macro_f1_goals)),
                num(p.and_then(|x| x.delay_s)),
                num(pt.and_then(|x| x.delay_s)),
                num(tt.and_then(|x| x.delay_s)),
                num(pt.and_then(|x| x.transition_rate)),
            ],
        );
    }
    t
}

/// The naive baseline (argmax of projected power) beside the trained models,
/// on the same test windows: macro-F1 against the pipeline labels and
/// against the true intent, and per-goal F1.
#[must_use]
pub fn table_baseline(rs: &ResultSet, g: &Grid) -> Table {
    let mut cols = vec!["f1_pipeline".to_owned(), "f1_vs_truth".to_owned()];
    cols.extend((1..=g.n_goals).map(|i| format!("g{i}.f1")));
    let mut t = Table::new(
        "baseline",
        "Naive baseline (goal of the largest mean projected power in the window; idle below a power floor) against the trained models (feature set 1, window 60, LDA)",
        "model",
        cols,
    );
    let mut rows: Vec<String> = vec!["baseline".into()];
    rows.extend(g.models.iter().cloned());
    for m in &rows {
        let reduce = if m == "baseline" { "none" } else { "lda" };
        let k = CellKey::new(m, 1, 60, reduce);
        let p = rs.metrics(&k);
        let pt = rs.metrics(&k.clone().labels(LabelUse::PipelineVsTruth));
        let mut cells = vec![
            num(p.map(|x| x.macro_f1_goals)),
            num(pt.map(|x| x.macro_f1_goals)),
        ];
        for i in 1..=g.n_goals {
            cells.push(num(p.and_then(|x| x.class(&format!("g{i}")).map(|c| c.f1))));
        }
        t.push(m.as_str(), cells);
    }
    t
}

/// Figure 3: F1 against the number of components for none, PCA and LDA, per model.
#[must_use]
pub fn figure3(rs: &ResultSet, g: &Grid, n_features: usize) -> Figure {
    let mut panels = Vec::new();
    let xmax = g.pca.iter().copied().max().unwrap_or(1).max(n_features) as f64;
    for m in &g.models {
        let f = |c: &str| rs.f1(&CellKey::new(m, 1, 60, c));
        let pca: Vec<(f64, f64)> = g
            .pca
            .iter()
            .filter_map(|&k| f(&format!("pca:{k}")).map(|v| (k as f64, v)))
            .collect();
        let mut lda: Vec<(f64, f64)> = g
            .lda
            .iter()
            .filter_map(|&k| f(&format!("lda:{k}")).map(|v| (k as f64, v)))
            .collect();
        if let Some(v) = f("lda") {
            lda.push((g.n_goals as f64, v));
        }
        let mut p = Panel::new(m.clone(), "number of components", "macro-F1 (goals)")
            .series(Series::new("PCA", pca, 0).with_markers())
            .series(Series::new("LDA", lda, 2).with_markers())
            .legend(Legend::LowerRight);
        if let Some(v) = f("none") {
            p = p.series(
                Series::new(
                    format!("none ({n_features} features)"),
                    vec![(1.0, v), (xmax, v)],
                    3,
                )
                .with_markers(),
            );
        }
        panels.push(p.x_range(0.0, xmax + 4.0));
    }
    let cols = panels.len().clamp(1, 2);
    let rows = panels.len().div_ceil(cols).max(1);
    Figure::grid(
        "Figure 3: dimensionality reduction (feature set 1, window 60)",
        rows,
        cols,
        panels,
    )
}

/// Figure 4: normalised confusion matrices of the default cell per model.
#[must_use]
pub fn figure4(rs: &ResultSet, g: &Grid) -> Vec<Confusion> {
    g.models
        .iter()
        .filter_map(|m| {
            rs.metrics(&CellKey::default_for(m)).map(|x| Confusion {
                title: m.clone(),
                labels: x.labels.clone(),
                counts: x
                    .confusion
                    .iter()
                    .map(|r| r.iter().map(|&v| v as f64).collect())
                    .collect(),
            })
        })
        .collect()
}

fn fmt(v: Option<f64>) -> String {
    v.map_or("–".into(), |x| format!("{x:.4}"))
}

/// The paper's qualitative findings, checked on our numbers.
#[must_use]
pub fn findings(rs: &ResultSet, g: &Grid) -> Vec<Finding> {
    let mut out = Vec::new();
    // 1. AdaBoost's default cell in [0.72, 0.82].
    let ada = rs.f1(&CellKey::default_for("adaboost"));
    out.push(Finding::new(
        "AdaBoost FS1 W60 LDA macro-F1 within [0.72, 0.82] (paper 0.766)",
        ada.is_some_and(|v| (0.72..=0.82).contains(&v)),
        match ada {
            Some(v) if v > 0.82 => format!("{v:.4}: above the band, the synthetic intent is easier to read than the humans' (see calibration.md)"),
            Some(v) if v < 0.72 => format!("{v:.4}: below the band (see table3 for the weak class)"),
            Some(v) => format!("{v:.4}"),
            None => "not measured".into(),
        },
        "table2",
    ));
    // 2. FS1 >= FS2 >= FS3 per model.
    out.push(every_model(
        g,
        "FS1 ≥ FS2 ≥ FS3 for every model",
        "table2",
        |m| {
            let v: Vec<Option<f64>> = [1, 2, 3]
                .iter()
                .map(|&fs| rs.f1(&CellKey::new(m, fs, 60, "lda")))
                .collect();
            let vals: Vec<f64> = v.iter().flatten().copied().collect();
            let holds = vals.len() == 3 && vals.windows(2).all(|w| w[0] >= w[1]);
            let ev = format!(
                "{m}: {} / {} / {}{}",
                fmt(v[0]),
                fmt(v[1]),
                fmt(v[2]),
                cross(holds)
            );
            Some((holds, ev))
        },
    ));
    // 3. F1 rises from window 20 to 60.
    out.push(every_model(
        g,
        "macro-F1 rises from window 20 to 60 (every model)",
        "table4",
        |m| {
            let v: Vec<Option<f64>> = [20, 40, 60]
                .iter()
                .map(|&w| rs.f1(&CellKey::new(m, 1, w, "lda")))
                .collect();
            let vals: Vec<f64> = v.iter().flatten().copied().collect();
            let holds = vals.len() == 3 && non_decreasing(&vals, 0.0) && vals[2] > vals[0];
            let ev = format!(
                "{m}: {} → {} → {}{}",
                fmt(v[0]),
                fmt(v[1]),
                fmt(v[2]),
                cross(holds)
            );
            Some((holds, ev))
        },
    ));
    // 4. Delay grows with the window (AdaBoost).
    let d: Vec<Option<f64>> = g
        .windows
        .iter()
        .map(|&w| {
            rs.metrics(&CellKey::new("adaboost", 1, w, "lda"))
                .and_then(|x| x.delay_s)
        })
        .collect();
    let dv: Vec<f64> = d.iter().flatten().copied().collect();
    out.push(Finding::new(
        "AdaBoost's transition delay grows with the window",
        dv.len() == g.windows.len()
            && dv.len() >= 2
            && non_decreasing(&dv, 0.0)
            && dv[dv.len() - 1] > dv[0],
        d.iter().map(|x| fmt(*x)).collect::<Vec<_>>().join(" → ") + " s",
        "table4",
    ));
    // 5. g2 is the hardest goal class.
    out.push(every_model(
        g,
        "g2 is the hardest goal class (lowest F1, every model)",
        "table3, fig4_confusion.png",
        |m| {
            let x = rs.metrics(&CellKey::default_for(m))?;
            let goals: Vec<(String, f64)> = x
                .labels
                .iter()
                .zip(&x.per_class)
                .filter(|(l, _)| l.as_str() != "idle")
                .map(|(l, c)| (l.clone(), c.f1))
                .collect();
            let hardest = goals
                .iter()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(l, _)| l.clone())
                .unwrap_or_default();
            let holds = hardest == "g2";
            let ev = format!(
                "{m}: {}{}",
                goals
                    .iter()
                    .map(|(l, f)| format!("{l} {f:.3}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                if holds {
                    String::new()
                } else {
                    format!(" (hardest {hardest})")
                }
            );
            Some((holds, ev))
        },
    ));
    // 6. Idle F1 > 0.95.
    out.push(every_model(
        g,
        "idle F1 > 0.95 (every model)",
        "table3",
        |m| {
            let f = rs
                .metrics(&CellKey::default_for(m))
                .and_then(|x| x.class("idle").map(|c| c.f1));
            Some((f.is_some_and(|v| v > 0.95), format!("{m}: {}", fmt(f))))
        },
    ));
    // 7. LDA >= PCA >= none.
    out.push(every_model(
        g,
        "LDA ≥ PCA ≥ no reduction (best over components, every model)",
        "fig3_reduction.png",
        |m| {
            let best = |cols: Vec<String>| {
                cols.iter()
                    .filter_map(|c| rs.f1(&CellKey::new(m, 1, 60, c)))
                    .fold(None, |a: Option<f64>, v| Some(a.map_or(v, |a| a.max(v))))
            };
            let mut lda_cols: Vec<String> = g.lda.iter().map(|k| format!("lda:{k}")).collect();
            lda_cols.push("lda".into());
            let lda = best(lda_cols);
            let pca = best(g.pca.iter().map(|k| format!("pca:{k}")).collect());
            let none = rs.f1(&CellKey::new(m, 1, 60, "none"));
            let holds = matches!((lda, pca, none), (Some(l), Some(p), Some(n)) if l >= p && p >= n);
            let ev = format!(
                "{m}: best LDA {} / best PCA {} / none {}{}",
                fmt(lda),
                fmt(pca),
                fmt(none),
                cross(holds)
            );
            Some((holds, ev))
        },
    ));
    out
}

/// A `claim` (shown in `figure`) checked on each model of `g`: `check` gives
/// whether it holds for the model and the model's evidence, or `None` when
/// the model was not measured (the claim then fails, with no evidence). It
/// holds when it holds for every model.
fn every_model(
    g: &Grid,
    claim: &str,
    figure: &str,
    check: impl Fn(&str) -> Option<(bool, String)>,
) -> Finding {
    let mut ok = true;
    let mut ev = Vec::new();
    for m in &g.models {
        match check(m) {
            Some((holds, line)) => {
                ok &= holds;
                ev.push(line);
            }
            None => ok = false,
        }
    }
    Finding::new(claim, ok, ev.join("; "), figure)
}

/// The mark after a model's evidence when the claim fails for it.
fn cross(holds: bool) -> &'static str {
    if holds {
        ""
    } else {
        " ✗"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::{CellMetrics, CellResult};

    fn metrics(f1_goal: [f64; 3], delay: f64) -> CellMetrics {
        // Build a confusion whose goal recalls give roughly the wanted F1s
        // (exactness is not needed: the tests compare orderings).
        let conf = |f: f64| (f * 100.0).round() as u64;
        let c = vec![
            vec![99, 1, 0, 0],
            vec![0, conf(f1_goal[0]), 100 - conf(f1_goal[0]), 0],
            vec![0, 0, conf(f1_goal[1]), 100 - conf(f1_goal[1])],
            vec![0, 100 - conf(f1_goal[2]), 0, conf(f1_goal[2])],
        ];
        let mut m = CellMetrics::from_confusion(
            vec!["idle".into(), "g1".into(), "g2".into(), "g3".into()],
            c,
        );
        m.delay_s = Some(delay);
        m.transition_rate = Some(0.9);
        m.negotiated_goal = Some(0.8);
        m
    }

    fn filled(g: &Grid, boost: impl Fn(&CellKey) -> f64) -> ResultSet {
        let mut rs = ResultSet::default();
        for k in g.cells() {
            let b = boost(&k);
            let delay = 0.2 + k.window as f64 / 1000.0;
            rs.insert(CellResult {
                metrics: metrics([0.8 + b, 0.6 + b, 0.8 + b], delay),
                key: k,
                full: serde_json::Value::Null,
            });
        }
        rs
    }

    fn grid() -> Grid {
        Grid::paper(vec!["svm".into(), "adaboost".into()], 3)
    }

    #[test]
    fn grid_has_no_duplicate_cells_and_default_first() {
        let g = grid();
        let cells = g.cells();
        assert_eq!(cells[0], CellKey::default_for("svm"));
        let mut d = cells.clone();
        d.sort();
        d.dedup();
        assert_eq!(d.len(), cells.len());
        // 3 fs + 3 more windows + none + 7 pca + 2 lda + 2 truth = 18 per model.
        assert_eq!(cells.len(), 2 * 18);
    }

    #[test]
    fn tables_read_the_right_cells() {
        let g = grid();
        let rs = filled(&g, |k| if k.feature_set == 2 { -0.1 } else { 0.0 });
        let t2 = table2(&rs, &g);
        let fs1 = t2.value("adaboost", "fs1").unwrap();
        let fs2 = t2.value("adaboost", "fs2").unwrap();
        assert!(fs1 > fs2);
        assert_eq!(t2.value("adaboost", "fs3"), Some(fs1));
        let t3 = table3(&rs, &g);
        assert!(t3.value("svm", "g2.f1").unwrap() < t3.value("svm", "g1.f1").unwrap());
        let t4 = table4(&rs, &g);
        assert!((t4.value("delay_s(adaboost)", "w80").unwrap() - 0.28).abs() < 1e-12);
        let t5 = table5(&rs, &g);
        assert_eq!(t5.value("transition_rate", "svm"), Some(0.9));
        let tr = table_reduction(&rs, &g);
        assert!(tr.value("svm", "pca:8").is_some());
        assert!(tr.value("svm", "lda:2").is_some());
        let tt = table_truth(&rs, &g);
        assert!(tt.value("adaboost", "f1_truth").is_some());
        // Baseline absent: its row is empty, not an error.
        let tb = table_baseline(&rs, &g);
        assert_eq!(tb.value("baseline", "f1_pipeline"), None);
        assert_eq!(figure4(&rs, &g).len(), 2);
        assert_eq!(figure3(&rs, &g, 192).panels.len(), 2);
    }

    #[test]
    fn findings_detect_holding_and_failing_claims() {
        let g = grid();
        // Feature set 3 better than 2: the ordering claim must fail; g2 is
        // the weakest class in every cell: that claim must hold.
        let rs = filled(&g, |k| match k.feature_set {
            2 => -0.1,
            3 => -0.05,
            _ => 0.0,
        });
        let f = findings(&rs, &g);
        let by = |s: &str| f.iter().find(|x| x.claim.starts_with(s)).unwrap().holds;
        assert!(!by("FS1 ≥ FS2 ≥ FS3"));
        assert!(by("g2 is the hardest"));
        assert!(by("idle F1 > 0.95"));
        assert!(by("AdaBoost's transition delay grows"));
        // Equal F1 across windows: "rises" must not hold.
        assert!(!by("macro-F1 rises"));
        let rs = filled(&g, |k| match k.feature_set {
            2 => -0.05,
            3 => -0.1,
            _ => 0.0,
        });
        assert!(
            findings(&rs, &g)
                .iter()
                .find(|x| x.claim.starts_with("FS1"))
                .unwrap()
                .holds
        );
    }
}
