//! The report: rows per block with their status, as a table or JSON, and two
//! reports side by side.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::class::{Block, ConfigClass};
use crate::measure::TrialMeasures;
use crate::rows::{catalogue, Range};
use crate::Definitions;

/// The outcome of one row.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The value is in its reference range.
    Pass,
    /// The value is outside its reference range.
    Fail,
    /// An informative row without a reference range.
    Info,
    /// The row needs ground truth and the block's trials have none.
    NeedsTruth,
    /// Nothing to measure (e.g. no conflict had a pulse).
    NoData,
}

impl Status {
    /// Short text for the table.
    #[must_use]
    pub fn text(self) -> &'static str {
        match self {
            Status::Pass => "PASS",
            Status::Fail => "FAIL",
            Status::Info => "info",
            Status::NeedsTruth => "skip",
            Status::NoData => "n/a",
        }
    }
}

/// One row of one block.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Stable identifier.
    pub id: String,
    /// Group heading.
    pub group: String,
    /// What the value is.
    pub label: String,
    /// Unit of value and range.
    pub unit: String,
    /// The value (`null`: not measured; `"inf"`: e.g. a median of latencies
    /// of partners that mostly never turned).
    #[serde(with = "json_num::opt")]
    pub value: Option<f64>,
    /// The value checked against the range, when it is not `value`.
    #[serde(with = "json_num::opt")]
    pub checked: Option<f64>,
    /// The reference range (`null`: informative row).
    pub range: Option<Range>,
    /// PASS / FAIL / info / needs truth / no data.
    pub status: Status,
    /// Trials or events measured.
    pub n: usize,
    /// Further numbers by name.
    #[serde(with = "json_num::map")]
    pub detail: BTreeMap<String, f64>,
    /// Short name of the range's source (see `docs/fidelity.md`).
    pub source: String,
    /// Why a row was skipped, if it was.
    pub note: Option<String>,
}

/// The rows of one block (a class, or every trial).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BlockReport {
    /// The block.
    pub block: Block,
    /// Its display name.
    pub name: String,
    /// Trials in the block.
    pub n_trials: usize,
    /// Of those, trials with ground truth.
    pub n_with_truth: usize,
    /// The rows, in catalogue order.
    pub rows: Vec<Row>,
}

/// The fidelity report of one dataset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// The dataset (its folder, as given).
    pub dataset: String,
    /// The manifest's `source` (`simulate` or `import`).
    pub source: String,
    /// Trials measured.
    pub n_trials: usize,
    /// Of those, trials with ground truth.
    pub n_with_truth: usize,
    /// The definitions used.
    pub definitions: Definitions,
    /// Blocks: every trial first, then each class present.
    pub blocks: Vec<BlockReport>,
}

/// JSON has no infinity: non-finite numbers are written as the strings
/// `"inf"`, `"-inf"`, `"nan"` and read back from them, so a report
/// round-trips.
mod json_num {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    #[serde(untagged)]
    enum Num {
        Finite(f64),
        Text(String),
    }

    fn to(v: f64) -> Num {
        if v.is_finite() {
            Num::Finite(v)
        } else if v.is_nan() {
            Num::Text("nan".into())
        } else if v > 0.0 {
            Num::Text("inf".into())
        } else {
            Num::Text("-inf".into())
        }
    }

    fn from<E: serde::de::Error>(n: Num) -> Result<f64, E> {
        match n {
            Num::Finite(v) => Ok(v),
            Num::Text(s) => match s.as_str() {
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                "nan" => Ok(f64::NAN),
                _ => Err(E::custom(format!(
                    "expected a number, \"inf\", \"-inf\" or \"nan\", found \"{s}\""
                ))),
            },
        }
    }

    pub mod opt {
        use super::*;

        pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
            v.map(to).serialize(s)
        }

        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
            Option::<Num>::deserialize(d)?.map(from).transpose()
        }
    }

    pub mod map {
        use super::*;
        use std::collections::BTreeMap;

        pub fn serialize<S: Serializer>(
            m: &BTreeMap<String, f64>,
            s: S,
        ) -> Result<S::Ok, S::Error> {
            m.iter()
                .map(|(k, v)| (k, to(*v)))
                .collect::<BTreeMap<_, _>>()
                .serialize(s)
        }

        pub fn deserialize<'de, D: Deserializer<'de>>(
            d: D,
        ) -> Result<BTreeMap<String, f64>, D::Error> {
            BTreeMap::<String, Num>::deserialize(d)?
                .into_iter()
                .map(|(k, v)| from(v).map(|v| (k, v)))
                .collect()
        }
    }
}

/// Counts of row statuses.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Summary {
    /// PASS rows.
    pub pass: usize,
    /// FAIL rows.
    pub fail: usize,
    /// Informative rows.
    pub info: usize,
    /// Rows skipped for lack of ground truth.
    pub needs_truth: usize,
    /// Rows with nothing to measure.
    pub no_data: usize,
}

impl Report {
    /// Builds the report from the measurements of every trial.
    #[must_use]
    pub fn build(
        dataset: &str,
        source: &str,
        trials: &[TrialMeasures],
        defs: &Definitions,
    ) -> Report {
        let specs = catalogue();
        let mut blocks = vec![Block::All];
        for c in ConfigClass::ALL {
            if trials.iter().any(|t| t.class == c) {
                blocks.push(Block::Class(c));
            }
        }
        let blocks = blocks
            .into_iter()
            .map(|block| {
                let members: Vec<&TrialMeasures> = trials
                    .iter()
                    .filter(|t| match block {
                        Block::All => true,
                        Block::Class(c) => t.class == c,
                    })
                    .collect();
                let rows = specs
                    .iter()
                    .filter_map(|spec| {
                        if let Some(k) = block.kind() {
                            if !spec.applies.in_classes() || !spec.applies.to(k) {
                                return None;
                            }
                        }
                        let applicable: Vec<&TrialMeasures> = members
                            .iter()
                            .copied()
                            .filter(|t| spec.applies.to(t.class.kind()))
                            .collect();
                        if applicable.is_empty() {
                            return None;
                        }
                        let range = (spec.range)(block.kind());
                        let mut row = Row {
                            id: spec.id.into(),
                            group: spec.group.into(),
                            label: spec.label.into(),
                            unit: spec.unit.into(),
                            value: None,
                            checked: None,
                            range,
                            status: Status::NoData,
                            n: 0,
                            detail: BTreeMap::new(),
                            source: spec.source.into(),
                            note: None,
                        };
                        let used: Vec<&TrialMeasures> = if spec.truth {
                            applicable
                                .iter()
                                .copied()
                                .filter(|t| t.truth.is_some())
                                .collect()
                        } else {
                            applicable
                        };
                        if used.is_empty() {
                            row.status = Status::NeedsTruth;
                            row.note = Some("needs ground truth: the trials have none".into());
                            return Some(row);
                        }
                        let s = (spec.compute)(&used, defs);
                        row.value = s.value;
                        row.checked = s.checked;
                        row.n = s.n;
                        row.detail = s
                            .detail
                            .iter()
                            .map(|(k, v)| ((*k).to_string(), *v))
                            .collect();
                        row.status = match (s.checked.or(s.value), range) {
                            (None, _) => Status::NoData,
                            (Some(_), None) => Status::Info,
                            (Some(v), Some(r)) if r.contains(v) => Status::Pass,
                            (Some(_), Some(_)) => Status::Fail,
                        };
                        Some(row)
                    })
                    .collect();
                BlockReport {
                    block,
                    name: block.name().into(),
                    n_trials: members.len(),
                    n_with_truth: members.iter().filter(|t| t.truth.is_some()).count(),
                    rows,
                }
            })
            .collect();
        Report {
            dataset: dataset.into(),
            source: source.into(),
            n_trials: trials.len(),
            n_with_truth: trials.iter().filter(|t| t.truth.is_some()).count(),
            definitions: defs.clone(),
            blocks,
        }
    }

    /// The block of `block`, if the report has it.
    #[must_use]
    pub fn block(&self, block: Block) -> Option<&BlockReport> {
        self.blocks.iter().find(|b| b.block == block)
    }

    /// The row `id` of `block`.
    #[must_use]
    pub fn row(&self, block: Block, id: &str) -> Option<&Row> {
        self.block(block)?.rows.iter().find(|r| r.id == id)
    }

    /// Status counts over every block.
    #[must_use]
    pub fn summary(&self) -> Summary {
        let mut s = Summary::default();
        for r in self.blocks.iter().flat_map(|b| &b.rows) {
            match r.status {
                Status::Pass => s.pass += 1,
                Status::Fail => s.fail += 1,
                Status::Info => s.info += 1,
                Status::NeedsTruth => s.needs_truth += 1,
                Status::NoData => s.no_data += 1,
            }
        }
        s
    }

    fn header(&self) -> String {
        format!(
            "{} ({}, {} trials, {} with ground truth)",
            self.dataset, self.source, self.n_trials, self.n_with_truth
        )
    }

    /// The report as a text table.
    #[must_use]
    pub fn table(&self) -> String {
        let w = label_width(std::slice::from_ref(self));
        let mut out = String::new();
        let _ = writeln!(out, "fidelity report: {}", self.header());
        let _ = writeln!(
            out,
            "ranges and sources: docs/fidelity.md; skip = needs ground truth; n/a = nothing to measure"
        );
        for b in &self.blocks {
            let _ = writeln!(
                out,
                "\n== {}: {} trials ({} with ground truth) ==",
                b.name, b.n_trials, b.n_with_truth
            );
            let _ = writeln!(
                out,
                "  {:<w$} {:>12}  {:<18} {:<6} {:>5}  {:<28} detail",
                "row", "value", "range", "status", "n", "source"
            );
            let mut group = "";
            for r in &b.rows {
                if r.group != group {
                    group = &r.group;
                    let _ = writeln!(out, "  [{group}]");
                }
                let _ = writeln!(
                    out,
                    "  {:<w$} {:>12}  {:<18} {:<6} {:>5}  {:<28} {}",
                    r.label,
                    value_text(r.value, &r.unit),
                    range_text(r),
                    r.status.text(),
                    r.n,
                    r.source,
                    detail_text(r)
                );
            }
        }
        let s = self.summary();
        let _ = writeln!(out, "\n{}", summary_text(&s));
        out
    }
}

fn summary_text(s: &Summary) -> String {
    format!(
        "rows: {} PASS, {} FAIL, {} info, {} skipped (need ground truth), {} with nothing to measure",
        s.pass, s.fail, s.info, s.needs_truth, s.no_data
    )
}

fn label_width(reports: &[Report]) -> usize {
    reports
        .iter()
        .flat_map(|r| r.blocks.iter().flat_map(|b| b.rows.iter()))
        .map(|r| r.label.chars().count())
        .max()
        .unwrap_or(10)
}

fn range_text(r: &Row) -> String {
    r.range.map_or_else(|| "-".to_string(), |g| g.text(&r.unit))
}

/// A number with a precision that suits its size and unit.
fn number(v: f64, unit: &str) -> String {
    if v.is_infinite() {
        return if v > 0.0 {
            "never".into()
        } else {
            "-inf".into()
        };
    }
    if v.is_nan() {
        return "nan".into();
    }
    let a = v.abs();
    if unit == "%" {
        return if (99.0..100.0).contains(&a) {
            format!("{v:.2}")
        } else {
            format!("{v:.1}")
        };
    }
    if (v - v.round()).abs() < 1e-9 && a < 1e6 && (unit.is_empty() || unit == "trials") {
        return format!("{v:.0}");
    }
    if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else if a >= 0.1 || a == 0.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
    }
}

fn value_text(v: Option<f64>, unit: &str) -> String {
    match v {
        None => "-".into(),
        Some(v) if unit.is_empty() || v.is_infinite() => number(v, unit),
        Some(v) => format!("{} {unit}", number(v, unit)),
    }
}

fn detail_text(r: &Row) -> String {
    let mut parts: Vec<String> = Vec::new();
    if let Some(c) = r.checked {
        parts.push(format!("checked {}", number(c, &r.unit)));
    }
    for (k, v) in &r.detail {
        if r.checked.is_some() && k == "ci_low" {
            continue;
        }
        parts.push(format!("{k} {}", number(*v, "")));
    }
    if let Some(n) = &r.note {
        parts.push(n.clone());
    }
    parts.join(", ")
}

/// Two reports side by side, block by block and row by row (`a` the data,
/// `b` the dataset it is held against).
#[must_use]
pub fn side_by_side(a: &Report, b: &Report) -> String {
    let w = label_width(&[a.clone(), b.clone()]);
    let mut out = String::new();
    let _ = writeln!(out, "fidelity report, side by side");
    let _ = writeln!(out, "  A: {}", a.header());
    let _ = writeln!(out, "  B: {}", b.header());
    let _ = writeln!(
        out,
        "ranges and sources: docs/fidelity.md; skip = needs ground truth; n/a = nothing to measure"
    );
    let mut blocks: Vec<Block> = a.blocks.iter().map(|x| x.block).collect();
    for x in &b.blocks {
        if !blocks.contains(&x.block) {
            blocks.push(x.block);
        }
    }
    blocks.sort();
    for block in blocks {
        let (ba, bb) = (a.block(block), b.block(block));
        let count = |x: Option<&BlockReport>| x.map_or(0, |x| x.n_trials);
        let _ = writeln!(
            out,
            "\n== {}: A {} trials, B {} trials ==",
            block.name(),
            count(ba),
            count(bb)
        );
        let _ = writeln!(
            out,
            "  {:<w$}  {:<18} | {:>12} {:<6} | {:>12} {:<6} | source",
            "row", "range", "A value", "A", "B value", "B"
        );
        let mut ids: Vec<&Row> = ba.map(|x| x.rows.iter().collect()).unwrap_or_default();
        for r in bb.iter().flat_map(|x| x.rows.iter()) {
            if !ids.iter().any(|q| q.id == r.id) {
                ids.push(r);
            }
        }
        let order: Vec<&str> = catalogue().iter().map(|s| s.id).collect();
        ids.sort_by_key(|r| order.iter().position(|&o| o == r.id));
        let mut group = "";
        for r in ids {
            if r.group != group {
                group = &r.group;
                let _ = writeln!(out, "  [{group}]");
            }
            let cell = |x: Option<&BlockReport>| match x
                .and_then(|x| x.rows.iter().find(|q| q.id == r.id))
            {
                Some(q) => (value_text(q.value, &q.unit), q.status.text()),
                None => ("-".to_string(), ""),
            };
            let (va, sa) = cell(ba);
            let (vb, sb) = cell(bb);
            let _ = writeln!(
                out,
                "  {:<w$}  {:<18} | {:>12} {:<6} | {:>12} {:<6} | {}",
                r.label,
                range_text(r),
                va,
                sa,
                vb,
                sb,
                r.source
            );
        }
    }
    let _ = writeln!(out, "\nA {}", summary_text(&a.summary()));
    let _ = writeln!(out, "B {}", summary_text(&b.summary()));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_printed_to_their_size() {
        assert_eq!(number(99.95, "%"), "99.95");
        assert_eq!(number(45.0, "%"), "45.0");
        assert_eq!(number(3.0, ""), "3");
        assert_eq!(number(3.25, "N"), "3.25");
        assert_eq!(number(37.21, "N"), "37.2");
        assert_eq!(number(0.012, "s"), "0.012");
        assert_eq!(number(f64::INFINITY, "s"), "never");
        assert_eq!(value_text(Some(1.5), "N"), "1.50 N");
        assert_eq!(value_text(None, "N"), "-");
    }
}
