//! Study inclusion: a study file may start from another one,
//! `base = "icmi23.toml"`, and say only what differs.
//!
//! Rules (the study file documentation in `scenarios/studies/icmi23.toml`
//! and [`crate::study`] repeats them for users):
//!
//! - `base` is a top-level string. A plain name is a path relative to the
//!   folder of the including file; `builtin:NAME` names one of the studies
//!   embedded in the program ([`BUILT_IN`]). Text that was not read from a
//!   file (an embedded study, [`crate::Study::from_toml`]) has the built-in
//!   studies as its folder, so the embedded `quick.toml` finds the embedded
//!   `icmi23.toml` the way the file on disk finds the file beside it.
//! - The including file overrides its base key by key: tables (`[rig]`,
//!   `[traits]`, dotted keys) merge recursively; scalars, arrays and inline
//!   tables replace the base's value whole. An inline table is how a
//!   distribution is written (`{ uniform = [0.6, 1.0] }`), and a distribution
//!   is one value: `{ normal = [0.8, 0.1] }` over a base's `uniform` must not
//!   become a table with two shapes.
//! - Bases may have bases; a file that includes itself, directly or through
//!   others, is refused with the chain of files named. A base is only a
//!   layer: it is checked for syntax and then as part of the merged study,
//!   not as a study of its own (it may lack keys the including file adds).
//! - The merged study has no `base` key: it is self-contained, and that is
//!   what a dataset manifest records.
//!
//! How errors keep their place: every file is parsed with `toml`'s spanned
//! document parser (`toml::de::DeTable`) and its spans are shifted into a
//! range of one offset space of its own (file k starts where file k - 1
//! ended, plus one). The layers are merged as spanned values and the study
//! is deserialized from the merged document with `toml`'s own deserializer,
//! so an unknown key, a wrong type or a missing field is reported at an
//! offset that names its file and, inside it, the line, column and dotted
//! key, exactly as for a single file. For the range checks made after
//! deserialization, [`KeyIndex`] keeps the file and position of every key of
//! the merged document.
//!
//! Written here, not taken from a crate: `figment` merges layers of
//! configuration but reports a bad value by key and layer only (no
//! line:column) and has no inclusion named inside a file; the merge itself
//! is a short walk over `toml`'s spanned tables.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

use crate::error::{Error, Location, Result};
use crate::locate::{self, Segment};

/// The top-level key that names a base study.
pub const BASE_KEY: &str = "base";

/// Prefix of a `base` that names a built-in study rather than a file.
pub const BUILT_IN_PREFIX: &str = "builtin:";

/// The built-in studies: `(file name, text)`, the files of
/// `scenarios/studies/` embedded in the program.
pub const BUILT_IN: [(&str, &str); 9] = [
    ("icmi23.toml", crate::study::ICMI23_TOML),
    ("quick.toml", crate::QUICK_TOML),
    ("five_goals.toml", crate::FIVE_GOALS_TOML),
    ("heldout_narrow.toml", crate::HELD_OUT[0].1),
    ("heldout_wide.toml", crate::HELD_OUT[1].1),
    ("heldout_two.toml", crate::HELD_OUT[2].1),
    ("heldout_four.toml", crate::HELD_OUT[3].1),
    ("heldout_five.toml", crate::HELD_OUT[4].1),
    ("heldout_rotated.toml", crate::HELD_OUT[5].1),
];

/// The built-in study named `name` (`icmi23.toml` or `icmi23`).
#[must_use]
pub fn built_in(name: &str) -> Option<(&'static str, &'static str)> {
    BUILT_IN
        .iter()
        .find(|(file, _)| *file == name || file.strip_suffix(".toml") == Some(name))
        .copied()
}

/// Where relative `base` names of a study text resolve.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Folder {
    /// A folder on disk (the including file's).
    Disk(PathBuf),
    /// The built-in studies.
    BuiltIn,
}

/// One study text of an inclusion chain.
#[derive(Debug, Clone)]
pub(crate) struct Layer {
    /// File name (or `<built-in NAME>`) for messages.
    pub origin: String,
    /// The text.
    pub text: String,
    /// Where this layer's own `base` resolves.
    folder: Folder,
    /// What identifies the file in a chain (canonical path, `builtin:NAME`);
    /// `None` for text of no file.
    id: Option<String>,
}

impl Layer {
    /// A study text read from `origin`, whose `base` resolves in `folder`.
    pub(crate) fn new(text: String, origin: String, folder: Folder, id: Option<String>) -> Layer {
        Layer {
            origin,
            text,
            folder,
            id,
        }
    }

    /// The layer of a file read from `path`.
    pub(crate) fn file(path: &Path, text: String) -> Layer {
        let folder = Folder::Disk(path.parent().map(Path::to_path_buf).unwrap_or_default());
        let id = Some(file_id(path));
        Layer::new(text, path.display().to_string(), folder, id)
    }

    fn err(&self, span: Option<Range<usize>>, message: impl Into<String>) -> Error {
        let (location, key) = match span {
            Some(s) => (
                Some(locate::line_col(&self.text, s.start)),
                locate::path_at(&self.text, s.start),
            ),
            None => (None, None),
        };
        Error::Study {
            file: self.origin.clone(),
            location,
            key,
            message: message.into(),
        }
    }

    fn base_err(&self, span: Range<usize>, message: impl Into<String>) -> Error {
        Error::Study {
            file: self.origin.clone(),
            location: Some(locate::line_col(&self.text, span.start)),
            key: Some(BASE_KEY.to_string()),
            message: message.into(),
        }
    }

    /// Parses the text (syntax only).
    fn parse(&self) -> Result<Spanned<DeTable<'_>>> {
        DeTable::parse(&self.text).map_err(|e| self.err(e.span(), clean(e.message())))
    }

    /// The `base` this layer names, with the span of its value.
    fn base(&self) -> Result<Option<(String, Range<usize>)>> {
        let doc = self.parse()?;
        let Some(v) = doc.get_ref().get(BASE_KEY) else {
            return Ok(None);
        };
        match v.get_ref() {
            DeValue::String(s) if !s.trim().is_empty() => Ok(Some((s.to_string(), v.span()))),
            other => {
                Err(self.base_err(
                    v.span(),
                    format!(
                    "expected the base study as a non-empty string (a file name relative to this \
                     file, or `{BUILT_IN_PREFIX}NAME`), found {}",
                    if other.is_str() { "an empty string" } else { other.type_str() }
                ),
                ))
            }
        }
    }

    /// Reads the layer `base` names.
    fn read_base(&self, base: &str, span: Range<usize>) -> Result<Layer> {
        let built_in_layer = |name: &str| match built_in(name) {
            Some((file, text)) => Ok(Layer::new(
                text.to_string(),
                format!("<built-in {file}>"),
                Folder::BuiltIn,
                Some(format!("{BUILT_IN_PREFIX}{file}")),
            )),
            None => Err(self.base_err(
                span.clone(),
                format!(
                    "no built-in study `{name}`; expected one of: {}",
                    built_in_names()
                ),
            )),
        };
        if let Some(name) = base.strip_prefix(BUILT_IN_PREFIX) {
            return built_in_layer(name);
        }
        match &self.folder {
            Folder::BuiltIn => built_in_layer(base),
            Folder::Disk(dir) => {
                let path = dir.join(base);
                match std::fs::read_to_string(&path) {
                    Ok(text) => Ok(Layer::file(&path, text)),
                    Err(e) => {
                        let hint = match built_in(base) {
                            Some((file, _)) => format!(
                                " (the built-in study of that name is `{BUILT_IN_PREFIX}{file}`)"
                            ),
                            None => String::new(),
                        };
                        Err(self.base_err(
                            span,
                            format!(
                                "cannot read the base study `{base}` ({}): {e}{hint}",
                                path.display()
                            ),
                        ))
                    }
                }
            }
        }
    }
}

fn built_in_names() -> String {
    BUILT_IN
        .iter()
        .map(|(f, _)| format!("`{BUILT_IN_PREFIX}{f}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn file_id(path: &Path) -> String {
    std::fs::canonicalize(path)
        .unwrap_or_else(|_| path.to_path_buf())
        .display()
        .to_string()
}

fn clean(message: &str) -> String {
    message.trim().replace('\n', " ")
}

/// Follows the `base` keys from `top`: the layers, the including file first
/// and the deepest base last.
pub(crate) fn chain(top: Layer) -> Result<Vec<Layer>> {
    let mut layers = vec![top];
    loop {
        let last = layers.last().expect("the chain starts with the top layer");
        let Some((base, span)) = last.base()? else {
            return Ok(layers);
        };
        let next = last.read_base(&base, span.clone())?;
        if let Some(i) = layers
            .iter()
            .position(|l| l.id.is_some() && l.id == next.id)
        {
            let names: Vec<&str> = layers[i..]
                .iter()
                .map(|l| l.origin.as_str())
                .chain([next.origin.as_str()])
                .collect();
            return Err(last.base_err(
                span,
                format!(
                    "the base studies make a cycle: {} (a study cannot include itself)",
                    names.join(" -> ")
                ),
            ));
        }
        layers.push(next);
    }
}

/// Where each layer's text lies in the shared offset space.
struct Offsets {
    starts: Vec<usize>,
}

impl Offsets {
    fn new(layers: &[Layer]) -> Offsets {
        let mut starts = Vec::with_capacity(layers.len());
        let mut at = 0;
        for l in layers {
            starts.push(at);
            at += l.text.len() + 1;
        }
        Offsets { starts }
    }

    /// `(layer, offset in its text)` of a shared offset.
    fn split(&self, offset: usize) -> (usize, usize) {
        let k = self
            .starts
            .partition_point(|&s| s <= offset)
            .saturating_sub(1);
        (k, offset - self.starts[k])
    }
}

fn shift_value(v: &mut Spanned<DeValue<'_>>, by: usize) {
    let span = v.span();
    let inner = std::mem::replace(v.get_mut(), DeValue::Boolean(false));
    *v = Spanned::new(span.start + by..span.end + by, inner);
    match v.get_mut() {
        DeValue::Table(t) => shift_table(t, by),
        DeValue::Array(a) => {
            for e in a.iter_mut() {
                shift_value(e, by);
            }
        }
        _ => {}
    }
}

fn shift_table(t: &mut DeTable<'_>, by: usize) {
    let old = std::mem::take(t);
    for (k, mut v) in old {
        let ks = k.span();
        shift_value(&mut v, by);
        t.insert(Spanned::new(ks.start + by..ks.end + by, k.into_inner()), v);
    }
}

/// A table that merges key by key: written as `[header]` or with dotted keys,
/// not inline (`{ ... }`).
fn merges(v: &Spanned<DeValue<'_>>, byte_at: &dyn Fn(usize) -> Option<u8>) -> bool {
    matches!(v.get_ref(), DeValue::Table(_)) && byte_at(v.span().start) != Some(b'{')
}

/// Merges `over` into `base`: `over`'s keys win; tables that both have merge.
fn merge_table<'a>(
    base: &mut DeTable<'a>,
    over: DeTable<'a>,
    byte_at: &dyn Fn(usize) -> Option<u8>,
) {
    for (k, v) in over {
        let merged = match base.remove(k.get_ref().as_ref()) {
            Some(mut b) if merges(&b, byte_at) && merges(&v, byte_at) => {
                let span = v.span();
                if let (DeValue::Table(bt), DeValue::Table(ot)) = (b.get_mut(), v.into_inner()) {
                    merge_table(bt, ot, byte_at);
                }
                // The merged table sits where the including file names it.
                Spanned::new(span, b.into_inner())
            }
            _ => v,
        };
        base.insert(k, merged);
    }
}

/// The file and position of every key (and array element) of a merged
/// study, by dotted key; for messages about values checked after
/// deserialization.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct KeyIndex {
    files: Vec<String>,
    at: BTreeMap<String, (usize, Location)>,
}

impl KeyIndex {
    fn build(root: &DeTable<'_>, layers: &[Layer], offsets: &Offsets) -> KeyIndex {
        let mut index = KeyIndex {
            files: layers.iter().map(|l| l.origin.clone()).collect(),
            at: BTreeMap::new(),
        };
        let mut path = Vec::new();
        index.walk_table(root, layers, offsets, &mut path);
        index
    }

    fn record(&mut self, path: &[Segment], offset: usize, layers: &[Layer], offsets: &Offsets) {
        let (k, local) = offsets.split(offset);
        let loc = locate::line_col(&layers[k].text, local);
        self.at.insert(locate::join_path(path), (k, loc));
    }

    fn walk_table(
        &mut self,
        t: &DeTable<'_>,
        layers: &[Layer],
        offsets: &Offsets,
        path: &mut Vec<Segment>,
    ) {
        for (k, v) in t.iter() {
            path.push(Segment::Key(k.get_ref().to_string()));
            self.record(path, k.span().start, layers, offsets);
            self.walk_value(v.get_ref(), layers, offsets, path);
            path.pop();
        }
    }

    fn walk_value(
        &mut self,
        v: &DeValue<'_>,
        layers: &[Layer],
        offsets: &Offsets,
        path: &mut Vec<Segment>,
    ) {
        match v {
            DeValue::Table(t) => self.walk_table(t, layers, offsets, path),
            DeValue::Array(a) => {
                for (i, e) in a.iter().enumerate() {
                    path.push(Segment::Index(i));
                    self.record(path, e.span().start, layers, offsets);
                    self.walk_value(e.get_ref(), layers, offsets, path);
                    path.pop();
                }
            }
            _ => {}
        }
    }

    /// The file and position of the value at `key`, or of the deepest part
    /// of it that exists (as [`locate::locate`] does in one file).
    pub(crate) fn find(&self, key: &str) -> Option<(&str, Location)> {
        let segs = locate::split_path(key)?;
        (1..=segs.len()).rev().find_map(|n| {
            self.at
                .get(&locate::join_path(&segs[..n]))
                .map(|&(k, loc)| (self.files[k].as_str(), loc))
        })
    }
}

/// Merges the layers (the including file first) and deserializes the
/// result; errors name the file, line, column and dotted key of the
/// offending text, in whichever layer it is.
pub(crate) fn resolve<T: DeserializeOwned>(layers: &[Layer]) -> Result<(T, KeyIndex)> {
    let offsets = Offsets::new(layers);
    let byte_at = |offset: usize| {
        let (k, local) = offsets.split(offset);
        layers[k].text.as_bytes().get(local).copied()
    };
    let mut root: Option<Spanned<DeTable<'_>>> = None;
    for (k, layer) in layers.iter().enumerate().rev() {
        let doc = layer.parse()?;
        let span = doc.span();
        let mut table = doc.into_inner();
        table.remove(BASE_KEY);
        let by = offsets.starts[k];
        shift_table(&mut table, by);
        let span = span.start + by..span.end + by;
        root = Some(match root {
            None => Spanned::new(span, table),
            Some(base) => {
                let mut merged = base.into_inner();
                merge_table(&mut merged, table, &byte_at);
                Spanned::new(span, merged)
            }
        });
    }
    let root = root.expect("a chain has at least one layer");
    let index = KeyIndex::build(root.get_ref(), layers, &offsets);
    let value = T::deserialize(toml::de::Deserializer::from(root)).map_err(|e| {
        let message = clean(e.message());
        match e.span() {
            Some(s) => {
                let (k, local) = offsets.split(s.start);
                layers[k].err(Some(local..local), message)
            }
            None => layers[0].err(None, message),
        }
    })?;
    Ok((value, index))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layer(text: &str, origin: &str) -> Layer {
        Layer::new(text.into(), origin.into(), Folder::BuiltIn, None)
    }

    fn merged(layers: &[Layer]) -> toml::Table {
        resolve::<toml::Table>(layers).unwrap().0
    }

    #[test]
    fn including_keys_win_and_tables_merge() {
        let top = layer(
            "a = 2\n[t]\nx = 10\nlist = [3]\n[t.deep]\nq = 1\n",
            "top.toml",
        );
        let base = layer(
            "a = 1\nb = 1\n[t]\nx = 1\ny = 1\nlist = [1, 2]\n[t.deep]\np = 1\n",
            "base.toml",
        );
        let m = merged(&[top, base]);
        let want: toml::Table = toml::from_str(
            "a = 2\nb = 1\n[t]\nx = 10\ny = 1\nlist = [3]\n[t.deep]\np = 1\nq = 1\n",
        )
        .unwrap();
        assert_eq!(m, want);
    }

    #[test]
    fn an_inline_table_replaces_whole_and_a_scalar_replaces_a_table() {
        let top = layer("d = { normal = [0.8, 0.1] }\ne = 3.0\n", "top.toml");
        let base = layer(
            "d = { uniform = [0.6, 1.0], max = 1.0 }\n[e]\nuniform = [1.0, 2.0]\n",
            "base.toml",
        );
        let m = merged(&[top, base]);
        let want: toml::Table = toml::from_str("d = { normal = [0.8, 0.1] }\ne = 3.0\n").unwrap();
        assert_eq!(m, want);
    }

    #[test]
    fn dotted_keys_merge_into_a_header_table() {
        let top = layer("t.x = 5\n", "top.toml");
        let base = layer("[t]\nx = 1\ny = 2\n", "base.toml");
        let m = merged(&[top, base]);
        let want: toml::Table = toml::from_str("[t]\nx = 5\ny = 2\n").unwrap();
        assert_eq!(m, want);
    }

    #[test]
    fn the_base_key_is_dropped() {
        let top = layer("base = \"b.toml\"\na = 1\n", "top.toml");
        let m = merged(&[top]);
        assert!(!m.contains_key(BASE_KEY));
    }

    #[test]
    fn index_names_the_file_that_gave_each_key() {
        let top = layer("[t]\nx = 10\n", "top.toml");
        let base = layer("z = 0\n[t]\nx = 1\ny = 1\nlist = [1, 2]\n", "base.toml");
        let (_, index) = resolve::<toml::Table>(&[top, base]).unwrap();
        let at = |k: &str| index.find(k).map(|(f, l)| (f.to_string(), l.line));
        assert_eq!(at("t.x"), Some(("top.toml".into(), 2)));
        assert_eq!(at("t.y"), Some(("base.toml".into(), 4)));
        assert_eq!(at("t.list[1]"), Some(("base.toml".into(), 5)));
        assert_eq!(at("z"), Some(("base.toml".into(), 1)));
        // The deepest part that exists.
        assert_eq!(at("t.nothing"), Some(("top.toml".into(), 1)));
        assert_eq!(at("absent"), None);
    }

    #[test]
    fn a_wrong_type_in_the_base_is_placed_in_the_base() {
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct S {
            a: f64,
            b: f64,
        }
        let top = layer("a = 1.0\n", "top.toml");
        let base = layer("# comment\nb = \"x\"\n", "base.toml");
        let e = resolve::<S>(&[top, base]).unwrap_err().to_string();
        assert!(e.starts_with("base.toml:2:5: `b`: "), "{e}");
    }

    #[test]
    fn offsets_split_back_to_the_layer() {
        let o = Offsets {
            starts: vec![0, 10, 25],
        };
        assert_eq!(o.split(0), (0, 0));
        assert_eq!(o.split(9), (0, 9));
        assert_eq!(o.split(10), (1, 0));
        assert_eq!(o.split(30), (2, 5));
    }

    #[test]
    fn built_in_names_with_or_without_extension() {
        assert_eq!(built_in("icmi23").map(|b| b.0), Some("icmi23.toml"));
        assert_eq!(built_in("quick.toml").map(|b| b.0), Some("quick.toml"));
        assert!(built_in("nothing").is_none());
    }
}
