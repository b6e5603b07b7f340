//! Robustness sweeps on plain data: macro-F1 per feature set as one study
//! parameter is scaled, the recognizer trained at the study's default and
//! tested at each level. The runners that fill a [`Sweep`] live in
//! [`crate::reproduce`] (`run_sweep` for `reproduce`'s sweeps,
//! `sweep_study` for `comanip sweep`); this module builds its table and
//! figure and parses the values of `--values`.

use crate::plot::{Figure, Legend, Panel, Series};
use crate::table::{Cell, Table};
use serde::{Deserialize, Serialize};

/// The result of one sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    /// The study parameter (`Study::set_param` name).
    pub param: String,
    /// The parameter's value in the training study.
    pub trained_at: f64,
    /// The tested values.
    pub values: Vec<f64>,
    /// The model swept.
    pub model: String,
    /// Feature sets.
    pub feature_sets: Vec<u32>,
    /// Macro-F1 of the goal classes, `[feature set][value]`.
    pub f1: Vec<Vec<Option<f64>>>,
    /// Successful transition rate, `[feature set][value]`.
    pub transition: Vec<Vec<Option<f64>>>,
}

impl Sweep {
    /// File stem: `sweep_<param with dots as underscores>`.
    #[must_use]
    pub fn stem(&self) -> String {
        format!("sweep_{}", self.param.replace(['.', '-', ' '], "_"))
    }

    /// The table: rows `fs<k>` (F1) and `fs<k>.transition`, columns the values.
    #[must_use]
    pub fn table(&self) -> Table {
        let cols: Vec<String> = self.values.iter().map(|v| format!("{v}")).collect();
        let mut t = Table::new(
            self.stem(),
            format!(
                "Robustness: {} macro-F1 (goals) and transition rate per feature set, trained at {} = {}, tested at each value",
                self.model, self.param, self.trained_at
            ),
            "feature set",
            cols,
        );
        for (suffix, per_set) in [("", &self.f1), (".transition", &self.transition)] {
            for (fs, row) in self.feature_sets.iter().zip(per_set) {
                t.push(
                    format!("fs{fs}{suffix}"),
                    row.iter()
                        .map(|v| v.map_or(Cell::Missing, Cell::Num))
                        .collect(),
                );
            }
        }
        t
    }

    /// The figure: macro-F1 against the parameter value, one line per feature set.
    #[must_use]
    pub fn figure(&self) -> Figure {
        let mut p = Panel::new(
            format!(
                "{} trained at {} = {}",
                self.model, self.param, self.trained_at
            ),
            self.param.clone(),
            "macro-F1 (goals)",
        )
        .legend(Legend::LowerLeft);
        let mut pt = Panel::new("successful transition rate", self.param.clone(), "rate")
            .legend(Legend::LowerLeft);
        for (i, fs) in self.feature_sets.iter().enumerate() {
            let pts = |v: &[Option<f64>]| -> Vec<(f64, f64)> {
                self.values
                    .iter()
                    .zip(v)
                    .filter_map(|(&x, y)| y.map(|y| (x, y)))
                    .collect()
            };
            p = p.series(Series::new(format!("fs{fs}"), pts(&self.f1[i]), i).with_markers());
            pt = pt
                .series(Series::new(format!("fs{fs}"), pts(&self.transition[i]), i).with_markers());
        }
        p = p.vline(self.trained_at, "trained at");
        pt = pt.vline(self.trained_at, "trained at");
        Figure::grid(
            format!("Robustness sweep: {}", self.param),
            1,
            2,
            vec![p, pt],
        )
        .size(1300, 470)
    }
}

/// Parses a value list `0,0.5,1,2` (clear error on a bad or empty list).
pub fn parse_values(s: &str) -> crate::Result<Vec<f64>> {
    let v: Vec<f64> = s
        .split(',')
        .map(str::trim)
        .filter(|x| !x.is_empty())
        .map(|x| {
            x.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    crate::Error::Invalid(format!("--values: `{x}` is not a finite number"))
                })
        })
        .collect::<crate::Result<_>>()?;
    if v.is_empty() {
        return Err(crate::Error::Invalid(
            "--values: expected a comma-separated list of numbers".into(),
        ));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_parse_or_fail_clearly() {
        assert_eq!(
            parse_values("0, 0.5,1,2,4").unwrap(),
            vec![0.0, 0.5, 1.0, 2.0, 4.0]
        );
        assert!(parse_values("")
            .unwrap_err()
            .to_string()
            .contains("comma-separated"));
        assert!(parse_values("1,x").unwrap_err().to_string().contains("`x`"));
        assert!(parse_values("inf").is_err());
    }

    #[test]
    fn sweep_table_and_figure() {
        let s = Sweep {
            param: "gait.scale".into(),
            trained_at: 1.0,
            values: vec![0.0, 1.0, 2.0],
            model: "adaboost".into(),
            feature_sets: vec![1, 2],
            f1: vec![
                vec![Some(0.8), Some(0.78), None],
                vec![Some(0.7), Some(0.69), Some(0.6)],
            ],
            transition: vec![vec![Some(0.9); 3], vec![Some(0.8); 3]],
        };
        assert_eq!(s.stem(), "sweep_gait_scale");
        let t = s.table();
        assert_eq!(t.value("fs1", "1"), Some(0.78));
        assert_eq!(t.value("fs1", "2"), None);
        assert_eq!(t.value("fs2.transition", "0"), Some(0.8));
        let f = s.figure();
        assert_eq!(f.panels[0].series[0].points.len(), 2);
    }
}
