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

/// Checks, before any work, that `dir` can be an output folder: creates it
/// and its missing parents as the final write will ([`create_dir`]), writes
/// a file in it through a temporary sibling and a rename as every result
/// file will ([`write_atomic`]), and removes that file and the folders it
/// created, so a run that fails later leaves nothing behind. The error names
/// `dir` (a regular file in its path, `/proc/x`, a read-only file system).
pub fn probe_out_dir(dir: &Path) -> Result<()> {
    let refuse =
        |e: std::io::Error| Error::format(dir, format!("cannot be used as the output folder: {e}"));
    if dir.exists() && !dir.is_dir() {
        return Err(Error::format(
            dir,
            "cannot be used as the output folder: it exists and is not a folder",
        ));
    }
    // The folders the probe creates, deepest first.
    let mut created: Vec<&Path> = Vec::new();
    let mut d = Some(dir);
    while let Some(p) = d.filter(|p| !p.as_os_str().is_empty() && !p.exists()) {
        created.push(p);
        d = p.parent();
    }
    let probed = std::fs::create_dir_all(dir).map_err(refuse).and_then(|()| {
        let file = dir.join(format!(".write-probe-{}", std::process::id()));
        dataset::atomic::write_atomic(&file, b"")
            .and_then(|()| std::fs::remove_file(&file))
            .map_err(refuse)
    });
    for p in created {
        let _ = std::fs::remove_dir(p);
    }
    probed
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
    fn probing_an_output_folder_leaves_nothing_behind() {
        let d = tempfile::tempdir().unwrap();
        // a usable folder: accepted, and the folders made for the probe go
        probe_out_dir(&d.path().join("a/b/c")).unwrap();
        assert!(std::fs::read_dir(d.path()).unwrap().next().is_none());
        // an existing folder keeps its content and gains nothing
        std::fs::write(d.path().join("kept"), b"x").unwrap();
        probe_out_dir(d.path()).unwrap();
        let names: Vec<_> = std::fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("kept")]);
        // a regular file as the folder or in its path: refused, named
        for bad in [d.path().join("kept"), d.path().join("kept/out")] {
            let e = probe_out_dir(&bad).unwrap_err().to_string();
            assert!(
                e.contains(&*bad.to_string_lossy()) && e.contains("output folder"),
                "{e}"
            );
        }
    }

    #[test]
    fn write_into_missing_folder_names_the_file() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("no/such/dir/x.json");
        let e = write_atomic(&p, b"x").unwrap_err().to_string();
        assert!(e.contains("no/such/dir"), "{e}");
    }
}
