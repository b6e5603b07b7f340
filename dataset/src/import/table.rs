//! Reading the needed columns of one CSV file (the `csv` crate), with every
//! problem reported by file, line and column.

use std::path::Path;

use crate::{Error, Result};

/// A column the mapping needs: the mapping key that names it (for messages)
/// and the header name.
#[derive(Debug, Clone)]
pub(crate) struct Wanted {
    pub key: String,
    pub name: String,
}

/// How the beep column is read.
#[derive(Debug, Clone)]
pub(crate) enum BeepColumn {
    Flag { name: String, threshold: f64 },
    Marker { name: String, marker: String },
}

/// The numeric columns (in the order asked), the line of each row, and the
/// row of the beep if a beep column was asked for.
#[derive(Debug)]
pub(crate) struct Table {
    pub lines: Vec<u64>,
    pub cols: Vec<Vec<f64>>,
    pub beep_row: Option<usize>,
}

fn header_index(path: &Path, header: &csv::StringRecord, key: &str, name: &str) -> Result<usize> {
    let hits: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| *h == name)
        .map(|(i, _)| i)
        .collect();
    match hits.as_slice() {
        [i] => Ok(*i),
        [] => {
            let have: Vec<&str> = header.iter().collect();
            Err(Error::format(
                path,
                format!(
                    "line 1 (header): no column `{name}`, which mapping key `{key}` names; the header has: {}",
                    have.join(", ")
                ),
            ))
        }
        many => Err(Error::format(
            path,
            format!(
                "line 1 (header): column `{name}` (mapping key `{key}`) appears {} times (columns {}); names must be unique",
                many.len(),
                many.iter().map(|i| (i + 1).to_string()).collect::<Vec<_>>().join(", ")
            ),
        )),
    }
}

fn csv_error(path: &Path, e: &csv::Error) -> Error {
    let line = e.position().map(|p| p.line());
    let msg = match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => format!("row has {len} fields but the header has {expected_len}"),
        csv::ErrorKind::Utf8 { err, .. } => format!("not valid UTF-8 text ({err})"),
        csv::ErrorKind::Io(io) => io.to_string(),
        _ => e.to_string(),
    };
    match line {
        Some(l) => Error::format(path, format!("line {l}: {msg}")),
        None => Error::format(path, msg),
    }
}

/// Reads `path`, keeping the `wanted` columns (parsed as finite numbers) and
/// locating the beep.
pub(crate) fn read(
    path: &Path,
    delimiter: u8,
    comment: Option<u8>,
    wanted: &[Wanted],
    beep: Option<&BeepColumn>,
) -> Result<Table> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut rdr = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .comment(comment)
        .trim(csv::Trim::All)
        .has_headers(true)
        .from_reader(std::io::BufReader::new(file));
    let header = rdr.headers().map_err(|e| csv_error(path, &e))?.clone();
    if header.is_empty() || (header.len() == 1 && header[0].is_empty()) {
        return Err(Error::format(
            path,
            "file is empty: expected a header line naming the columns, then data rows",
        ));
    }
    // Every missing column at once (a rig's export usually misses several).
    let mut idx = Vec::with_capacity(wanted.len());
    let mut missing: Vec<String> = Vec::new();
    for w in wanted {
        match header_index(path, &header, &w.key, &w.name) {
            Ok(i) => idx.push(i),
            Err(_) if !header.iter().any(|h| h == w.name) => {
                missing.push(format!("`{}` (mapping key `{}`)", w.name, w.key));
            }
            Err(e) => return Err(e),
        }
    }
    if !missing.is_empty() {
        let have: Vec<&str> = header.iter().collect();
        return Err(Error::format(
            path,
            format!(
                "line 1 (header): {} missing: {}; the header has: {}",
                if missing.len() == 1 {
                    "1 column is".to_string()
                } else {
                    format!("{} columns are", missing.len())
                },
                missing.join(", "),
                have.join(", ")
            ),
        ));
    }
    let beep_idx = match beep {
        Some(BeepColumn::Flag { name, .. } | BeepColumn::Marker { name, .. }) => {
            Some(header_index(path, &header, "[beep] column", name)?)
        }
        None => None,
    };
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); wanted.len()];
    let mut lines = Vec::new();
    let mut beep_row = None;
    let mut rec = csv::StringRecord::new();
    loop {
        match rdr.read_record(&mut rec) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(csv_error(path, &e)),
        }
        let line = rec.position().map_or(0, csv::Position::line);
        for ((&i, w), col) in idx.iter().zip(wanted).zip(cols.iter_mut()) {
            let text = rec.get(i).unwrap_or("");
            let v = parse_number(text).map_err(|what| {
                Error::format(
                    path,
                    format!(
                        "line {line}, column `{}` (column {}, mapping key `{}`): {what}",
                        w.name,
                        i + 1,
                        w.key
                    ),
                )
            })?;
            col.push(v);
        }
        if let (Some(bi), Some(b), None) = (beep_idx, beep, beep_row) {
            let text = rec.get(bi).unwrap_or("");
            let hit = match b {
                BeepColumn::Marker { marker, .. } => text == marker,
                BeepColumn::Flag { threshold, name } => {
                    let v = if text.is_empty() {
                        0.0
                    } else {
                        parse_number(text).map_err(|what| {
                            Error::format(
                                path,
                                format!("line {line}, column `{name}` (column {}, mapping key `[beep] column`): {what}", bi + 1),
                            )
                        })?
                    };
                    v >= *threshold
                }
            };
            if hit {
                beep_row = Some(lines.len());
            }
        }
        lines.push(line);
    }
    if lines.is_empty() {
        return Err(Error::format(
            path,
            "line 1: the file has a header but no data rows",
        ));
    }
    if let (Some(b), None) = (beep, beep_row) {
        let msg = match b {
            BeepColumn::Flag { name, threshold } => {
                format!("column `{name}` ([beep] column): no row has a beep flag >= {threshold}")
            }
            BeepColumn::Marker { name, marker } => {
                format!("column `{name}` ([beep] column): no row holds the marker `{marker}`")
            }
        };
        return Err(Error::format(path, msg));
    }
    Ok(Table {
        lines,
        cols,
        beep_row,
    })
}

/// Parses a finite number; the error says what was found.
fn parse_number(text: &str) -> std::result::Result<f64, String> {
    if text.is_empty() {
        return Err("expected a number, found an empty field".into());
    }
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("expected a finite number, found `{text}`")),
        Err(_) => Err(format!("expected a number, found `{text}`")),
    }
}
