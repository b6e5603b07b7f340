//! Atomic file writes of the results, through the workspace's one helper
//! ([`dataset::atomic`]: temporary sibling `.<name>.tmp-<pid>.<ext>`,
//! `sync_all`, rename), with this crate's errors naming the file.

use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// The temporary sibling of `path`, keeping its extension last (plotters'
/// bitmap backend picks the image format from the extension).
#[must_use]
pub fn temp_sibling(path: &Path) -> PathBuf {
    dataset::atomic::temp_sibling(path)
}

/// Creates `dir` and its parents.
pub fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))
}

/// Writes `bytes` to `path` through a temporary sibling and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    dataset::atomic::write_atomic(path, bytes).map_err(|e| Error::io(path, e))
}

/// Flushes a finished temporary file and renames it over `path` (removing
/// it on failure).
pub fn finish_atomic(tmp: &Path, path: &Path) -> Result<()> {
    dataset::atomic::finish_atomic(tmp, path).map_err(|e| Error::io(path, e))
}

/// Serialises `value` as pretty JSON (trailing newline) to `path`, atomically.
pub fn write_json<T: serde::Serialize + ?Sized>(path: &Path, value: &T) -> Result<()> {
    let mut s = serde_json::to_string_pretty(value)
        .map_err(|e| Error::format(path.to_owned(), e.to_string()))?;
    s.push('\n');
    write_atomic(path, s.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_atomic_leaves_only_the_target() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("x.json");
        write_json(&p, &vec![1, 2, 3]).unwrap();
        let names: Vec<_> = std::fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("x.json")]);
        let back: Vec<i32> = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        assert_eq!(back, vec![1, 2, 3]);
    }

    #[test]
    fn write_into_missing_folder_names_the_file() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("no/such/dir/x.json");
        let e = write_atomic(&p, b"x").unwrap_err().to_string();
        assert!(e.contains("no/such/dir"), "{e}");
    }
}
