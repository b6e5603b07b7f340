//! Finding keys in TOML text: byte offset -> line:column, dotted key ->
//! position, position -> dotted key. Uses `toml`'s spanned document parser
//! (`toml::de::DeTable`); only the walk over it is written here.

use toml::de::{DeTable, DeValue};
use toml::Spanned;

use crate::error::Location;

/// 1-based line and column (in characters) of byte `offset` in `text`
/// ([`dataset::import::mapping::line_col`], the workspace's one
/// conversion).
#[must_use]
pub fn line_col(text: &str, offset: usize) -> Location {
    let (line, column) = dataset::import::mapping::line_col(text, offset);
    Location { line, column }
}

/// One step of a dotted key path: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    /// `name`
    Key(String),
    /// `[i]`
    Index(usize),
}

/// Splits `a.b[2].c` into segments; `None` if malformed.
#[must_use]
pub fn split_path(path: &str) -> Option<Vec<Segment>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() {
            return None;
        }
        out.push(Segment::Key(name.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']')?;
            let idx = rest.get(1..close)?.parse().ok()?;
            out.push(Segment::Index(idx));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return None;
            }
        }
    }
    Some(out)
}

/// Joins segments back into `a.b[2].c`.
#[must_use]
pub fn join_path(segs: &[Segment]) -> String {
    let mut s = String::new();
    for seg in segs {
        match seg {
            Segment::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Segment::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Position of the value at `path` (or of the deepest part of the path that
/// exists) in `text`; `None` if the text does not parse or no part exists.
#[must_use]
pub fn locate(text: &str, path: &str) -> Option<Location> {
    let doc = DeTable::parse(text).ok()?;
    let segs = split_path(path)?;
    let mut best: Option<usize> = None;
    let mut table: Option<&DeTable<'_>> = Some(doc.get_ref());
    let mut array: Option<&[Spanned<DeValue<'_>>]> = None;
    for seg in &segs {
        let v: &Spanned<DeValue<'_>> = match (seg, table, array) {
            (Segment::Key(k), Some(t), _) => match t.get_key_value(k.as_str()) {
                Some((key, v)) => {
                    best = Some(key.span().start);
                    v
                }
                None => break,
            },
            (Segment::Index(i), _, Some(a)) => match a.get(*i) {
                Some(v) => {
                    best = Some(v.span().start);
                    v
                }
                None => break,
            },
            _ => break,
        };
        table = None;
        array = None;
        match v.get_ref() {
            DeValue::Table(t) => table = Some(t),
            DeValue::Array(a) => array = Some(&a[..]),
            _ => {}
        }
    }
    best.map(|o| line_col(text, o))
}

/// The dotted key whose key or value contains byte `offset`, as deep as
/// possible; `None` when the offset is outside every entry.
#[must_use]
pub fn path_at(text: &str, offset: usize) -> Option<String> {
    let (doc, _) = DeTable::parse_recoverable(text);
    let mut segs = Vec::new();
    walk_table(doc.get_ref(), offset, &mut segs);
    (!segs.is_empty()).then(|| join_path(&segs))
}

fn contains(span: std::ops::Range<usize>, offset: usize) -> bool {
    span.start <= offset && offset < span.end.max(span.start + 1)
}

fn walk_table(t: &DeTable<'_>, offset: usize, segs: &mut Vec<Segment>) {
    for (k, v) in t.iter() {
        if contains(k.span(), offset) {
            segs.push(Segment::Key(k.get_ref().to_string()));
            return;
        }
        if contains(v.span(), offset) {
            segs.push(Segment::Key(k.get_ref().to_string()));
            walk_value(v.get_ref(), offset, segs);
            return;
        }
    }
    // Header tables (`[a.b]`) may have a value span that covers only the
    // header; look inside them too.
    for (k, v) in t.iter() {
        if let DeValue::Table(inner) = v.get_ref() {
            let mut sub = vec![Segment::Key(k.get_ref().to_string())];
            walk_table(inner, offset, &mut sub);
            if sub.len() > 1 {
                segs.extend(sub);
                return;
            }
        }
    }
}

fn walk_value(v: &DeValue<'_>, offset: usize, segs: &mut Vec<Segment>) {
    match v {
        DeValue::Table(t) => walk_table(t, offset, segs),
        DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                if contains(e.span(), offset) {
                    segs.push(Segment::Index(i));
                    walk_value(e.get_ref(), offset, segs);
                    return;
                }
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "name = \"x\"\nseed = 3\n\n[timing]\nmax_duration = 20.0\nbeep_time = { uniform = [0.5, 1.5] }\n\n[traits.peak_speed]\nnormal = [0.8, 0.1]\n";

    #[test]
    fn line_col_counts_from_one() {
        assert_eq!(line_col("ab\ncd", 0), Location { line: 1, column: 1 });
        assert_eq!(line_col("ab\ncd", 4), Location { line: 2, column: 2 });
        assert_eq!(line_col("é\nx", 3), Location { line: 2, column: 1 });
        // inside a character (was a slicing panic in the mapping's copy)
        assert_eq!(line_col("aé\nx", 2), Location { line: 1, column: 2 });
        assert_eq!(line_col("ab", 99), Location { line: 1, column: 3 });
    }

    #[test]
    fn paths_split_and_join() {
        let s = split_path("noise.force_sigma[2]").unwrap();
        assert_eq!(s.len(), 3);
        assert_eq!(join_path(&s), "noise.force_sigma[2]");
        assert!(split_path("a..b").is_none());
        assert!(split_path("a[x]").is_none());
    }

    #[test]
    fn locates_keys() {
        assert_eq!(locate(DOC, "seed").unwrap().line, 2);
        assert_eq!(locate(DOC, "timing.max_duration").unwrap().line, 5);
        assert_eq!(locate(DOC, "timing.beep_time.uniform[1]").unwrap().line, 6);
        assert_eq!(locate(DOC, "traits.peak_speed.normal").unwrap().line, 9);
        // Deepest existing prefix.
        assert_eq!(locate(DOC, "timing.nothing").unwrap().line, 4);
        assert!(locate(DOC, "absent").is_none());
    }

    #[test]
    fn finds_the_key_at_an_offset() {
        let off = DOC.find("20.0").unwrap();
        assert_eq!(path_at(DOC, off).as_deref(), Some("timing.max_duration"));
        let off = DOC.find("1.5]").unwrap();
        assert_eq!(
            path_at(DOC, off).as_deref(),
            Some("timing.beep_time.uniform[1]")
        );
        let off = DOC.find("0.1]").unwrap();
        assert_eq!(
            path_at(DOC, off).as_deref(),
            Some("traits.peak_speed.normal[1]")
        );
        let off = DOC.find("seed").unwrap();
        assert_eq!(path_at(DOC, off).as_deref(), Some("seed"));
    }
}
