//! The paper's published numbers (ICMI'23, section 4, tables 2-5), typed in
//! as reference constants, and the tables built from them.
//!
//! The paper reports SVM, AdaBoost and NN (= our MLP); it reports no random
//! forest numbers, so forest rows have no reference.

use crate::table::{Cell, Table};

/// Model row labels as used in every table (the paper's order, plus forest).
pub const MODELS: [&str; 4] = ["svm", "adaboost", "forest", "mlp"];

/// The paper's models (forest has no published numbers).
pub const PAPER_MODELS: [&str; 3] = ["svm", "adaboost", "mlp"];

/// Table 2: macro-F1 of the goal classes, per model, feature sets 1, 2, 3
/// (window 60, LDA).
pub const TABLE2: [(&str, [f64; 3]); 3] = [
    ("svm", [0.7552, 0.7292, 0.6583]),
    ("adaboost", [0.7660, 0.7482, 0.7279]),
    ("mlp", [0.7591, 0.7331, 0.7038]),
];

/// Table 3: per model, precision, recall and F1 for idle, g1, g2, g3
/// (feature set 1, window 60).
pub const TABLE3: [(&str, [[f64; 4]; 3]); 3] = [
    (
        "svm",
        [
            [0.9892, 0.8502, 0.6046, 0.8227],
            [0.9828, 0.7517, 0.7008, 0.8146],
            [0.9860, 0.7979, 0.6491, 0.8186],
        ],
    ),
    (
        "adaboost",
        [
            [0.9663, 0.8489, 0.6516, 0.8134],
            [0.9850, 0.7815, 0.7083, 0.7976],
            [0.9756, 0.8138, 0.6788, 0.8054],
        ],
    ),
    (
        "mlp",
        [
            [0.9807, 0.8363, 0.6122, 0.8377],
            [0.9828, 0.7782, 0.7235, 0.7805],
            [0.9818, 0.8062, 0.6632, 0.8081],
        ],
    ),
];

/// The window sizes of table 4 (samples at 200 Hz).
pub const WINDOWS: [usize; 4] = [20, 40, 60, 80];

/// Table 4: macro-F1 of the goal classes per window 20/40/60/80 (feature set 1).
pub const TABLE4: [(&str, [f64; 4]); 3] = [
    ("svm", [0.6985, 0.7383, 0.7552, 0.7525]),
    ("adaboost", [0.7054, 0.7380, 0.7660, 0.7796]),
    ("mlp", [0.6959, 0.7343, 0.7591, 0.7504]),
];

/// Table 4, last row: AdaBoost's transition delay (s) per window.
pub const TABLE4_DELAY_ADABOOST: [f64; 4] = [0.231, 0.246, 0.265, 0.350];

/// Table 5: average precision of goal classes, successful transition rate,
/// negotiated-goal prediction, per model.
pub const TABLE5: [(&str, [f64; 3]); 3] = [
    ("svm", [0.7591, 0.9361, 0.9630]),
    ("adaboost", [0.7713, 0.9361, 0.9630]),
    ("mlp", [0.7621, 0.9535, 1.0000]),
];

/// Row labels of table 5.
pub const TABLE5_METRICS: [&str; 3] = ["avg_precision_goals", "transition_rate", "negotiated_goal"];

/// Column headers of table 2.
#[must_use]
pub fn table2_columns() -> Vec<String> {
    vec!["fs1".into(), "fs2".into(), "fs3".into()]
}

/// Column headers of table 4.
#[must_use]
pub fn table4_columns() -> Vec<String> {
    WINDOWS.iter().map(|w| format!("w{w}")).collect()
}

/// Column headers of table 3 (class × metric).
#[must_use]
pub fn table3_columns() -> Vec<String> {
    let mut v = Vec::new();
    for class in ["idle", "g1", "g2", "g3"] {
        for m in ["precision", "recall", "f1"] {
            v.push(format!("{class}.{m}"));
        }
    }
    v
}

/// Table 2 as a [`Table`].
#[must_use]
pub fn table2() -> Table {
    let mut t = Table::new("table2", "Paper table 2", "model", table2_columns());
    for (m, v) in TABLE2 {
        t.push(m, v.iter().map(|&x| Cell::Num(x)).collect());
    }
    t
}

/// Table 3 as a [`Table`] (rows: model, columns: `class.metric`).
#[must_use]
pub fn table3() -> Table {
    let mut t = Table::new("table3", "Paper table 3", "model", table3_columns());
    for (m, prf) in TABLE3 {
        let mut cells = Vec::new();
        for class in 0..4 {
            for metric in &prf {
                cells.push(Cell::Num(metric[class]));
            }
        }
        t.push(m, cells);
    }
    t
}

/// Table 4 as a [`Table`], with the AdaBoost delay row labelled `delay_s(adaboost)`.
#[must_use]
pub fn table4() -> Table {
    let mut t = Table::new("table4", "Paper table 4", "model", table4_columns());
    for (m, v) in TABLE4 {
        t.push(m, v.iter().map(|&x| Cell::Num(x)).collect());
    }
    t.push(
        "delay_s(adaboost)",
        TABLE4_DELAY_ADABOOST
            .iter()
            .map(|&x| Cell::Num(x))
            .collect(),
    );
    t
}

/// Table 5 as a [`Table`] (rows: metric, columns: model).
#[must_use]
pub fn table5() -> Table {
    let mut t = Table::new(
        "table5",
        "Paper table 5",
        "metric",
        PAPER_MODELS.iter().map(|m| (*m).to_owned()).collect(),
    );
    for (i, name) in TABLE5_METRICS.iter().enumerate() {
        t.push(*name, TABLE5.iter().map(|(_, v)| Cell::Num(v[i])).collect());
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_tables_are_consistent_with_each_other() {
        // Table 2 column fs1 and table 4 column w60 are the same experiment.
        for (m, v) in TABLE2 {
            assert_eq!(table4().value(m, "w60"), Some(v[0]));
        }
        // Table 3: F1 is the harmonic mean of P and R (to the 4th digit).
        for (_, prf) in TABLE3 {
            for ((&p, &r), &f) in prf[0].iter().zip(&prf[1]).zip(&prf[2]) {
                assert!((2.0 * p * r / (p + r) - f).abs() < 2e-3);
            }
        }
        // Table 2 fs1 is the mean F1 of the goal classes of table 3.
        for ((_, v), (_, prf)) in TABLE2.iter().zip(TABLE3.iter()) {
            let macro_f1 = (prf[2][1] + prf[2][2] + prf[2][3]) / 3.0;
            assert!((macro_f1 - v[0]).abs() < 1e-3, "{macro_f1} vs {}", v[0]);
        }
        assert_eq!(table3().value("adaboost", "g2.f1"), Some(0.6788));
        assert_eq!(table5().value("negotiated_goal", "mlp"), Some(1.0));
    }
}
