//! Writing without leaving anything half-done: the one temporary-file-then-
//! rename helper of the workspace, and the register of temporary paths that
//! an interrupted process removes on its way out.
//!
//! * [`write_atomic`] writes bytes to a temporary sibling (`.<stem>.tmp-<pid>
//!   .<ext>`, extension last because plotters picks an image format from it),
//!   flushes it to disk (`sync_all`, so a crash after the rename cannot leave
//!   an empty file under the final name) and renames it over the target; on
//!   any failure the temporary file is removed. [`write_all_atomic`] does
//!   the same for files that belong together, renaming them only once all
//!   are written. [`temp_sibling`] and
//!   [`finish_atomic`] are the two halves, for writers that need a path to
//!   write to themselves (a plotting backend).
//! * [`rename_dir_into_place`] moves a finished temporary folder over its
//!   output folder, moving an existing one aside until the new one is in
//!   place (datasets, the closed-loop output).
//! * [`TempGuard`] registers a temporary file or folder for as long as it
//!   lives; [`remove_registered`] removes every registered path. The binary's
//!   SIGINT/SIGTERM handler calls it before exiting, so an interrupted
//!   `simulate --out X` leaves no `X.tmp-<pid>` behind (destructors do not
//!   run when a signal ends a process).
//! * [`remove_stale_temp_dirs`] removes `<name>.tmp-<pid>` folders of
//!   processes that no longer run (killed with SIGKILL, or by a power cut), so
//!   they do not pile up beside an output folder.
//!
//! Written by hand: the `tempfile` crate's `persist` does the rename but
//! neither keeps the extension last nor lets a signal handler find the path.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Paths registered by live [`TempGuard`]s, with the guard's id.
static REGISTERED: Mutex<Vec<(u64, PathBuf)>> = Mutex::new(Vec::new());
/// Next [`TempGuard`] id.
static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Keeps a temporary path in the register until dropped (dropping does not
/// remove the path itself: its owner does, or renames it into place).
#[derive(Debug)]
pub struct TempGuard {
    id: u64,
}

impl TempGuard {
    /// Registers `path` for [`remove_registered`].
    #[must_use]
    pub fn new(path: &Path) -> TempGuard {
        let id = NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        lock().push((id, path.to_path_buf()));
        TempGuard { id }
    }
}

impl Drop for TempGuard {
    fn drop(&mut self) {
        lock().retain(|(id, _)| *id != self.id);
    }
}

fn lock() -> std::sync::MutexGuard<'static, Vec<(u64, PathBuf)>> {
    REGISTERED.lock().unwrap_or_else(|p| p.into_inner())
}

/// Removes every registered temporary file and folder (for a signal handler:
/// other threads may still be writing into a folder, so a removal that finds
/// new entries is retried a few times). Returns the paths that could not be
/// removed.
pub fn remove_registered() -> Vec<PathBuf> {
    remove_registered_where(|_| true)
}

/// [`remove_registered`] of the registered paths that `select` picks (the
/// unit test's own, so that it does not remove the temporary files of tests
/// running beside it in the same process).
fn remove_registered_where(select: impl Fn(&Path) -> bool) -> Vec<PathBuf> {
    let paths: Vec<PathBuf> = lock()
        .iter()
        .filter(|(_, p)| select(p))
        .map(|(_, p)| p.clone())
        .collect();
    let mut left = Vec::new();
    for p in paths {
        let mut removed = false;
        for _ in 0..50 {
            let r = if p.is_dir() {
                fs::remove_dir_all(&p)
            } else {
                fs::remove_file(&p)
            };
            match r {
                Ok(()) => {
                    removed = true;
                    break;
                }
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    removed = true;
                    break;
                }
                Err(_) => std::thread::sleep(std::time::Duration::from_millis(10)),
            }
        }
        if !removed {
            left.push(p);
        }
    }
    left
}

/// The temporary sibling of `path`: `.<stem>.tmp-<pid>.<ext>` in the same
/// folder (same file system, so the rename is atomic).
#[must_use]
pub fn temp_sibling(path: &Path) -> PathBuf {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    dir.join(format!(".{stem}.tmp-{}{ext}", std::process::id()))
}

/// Flushes the finished temporary file `tmp` to disk and renames it over
/// `path`; on failure `tmp` is removed.
pub fn finish_atomic(tmp: &Path, path: &Path) -> std::io::Result<()> {
    let r = fs::File::open(tmp)
        .and_then(|f| f.sync_all())
        .and_then(|()| fs::rename(tmp, path));
    if r.is_err() {
        let _ = fs::remove_file(tmp);
    }
    r
}

/// Writes `bytes` to `path` through a temporary sibling, `sync_all` and a
/// rename: a reader sees the old file or the whole new one, never a part.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temp_sibling(path);
    let _guard = TempGuard::new(&tmp);
    write_synced(&tmp, bytes)
        .and_then(|()| fs::rename(&tmp, path))
        .inspect_err(|_| {
            let _ = fs::remove_file(&tmp);
        })
}

/// [`write_atomic`] for several files that belong together (a report and
/// its table): every file is written to its temporary sibling first and
/// renamed into place only once all are written, so a failure to write any
/// of them (a missing folder, a full disk, a folder where a file should go,
/// refused before anything is written) leaves none of them, nor a
/// temporary file. Only a rename refused after an earlier one succeeded
/// (a permission changed in between) can leave the earlier files in place.
/// Errors name the file concerned.
pub fn write_all_atomic(files: &[(&Path, &[u8])]) -> crate::Result<()> {
    use crate::Error;
    for (path, _) in files {
        if path.is_dir() {
            let e = std::io::Error::new(std::io::ErrorKind::IsADirectory, "it is a folder");
            return Err(Error::io(path, e));
        }
    }
    let tmps: Vec<PathBuf> = files.iter().map(|(p, _)| temp_sibling(p)).collect();
    let _guards: Vec<TempGuard> = tmps.iter().map(|t| TempGuard::new(t)).collect();
    let remove_all = || {
        for t in &tmps {
            let _ = fs::remove_file(t);
        }
    };
    for ((path, bytes), tmp) in files.iter().zip(&tmps) {
        write_synced(tmp, bytes).map_err(|e| {
            remove_all();
            Error::io(*path, e)
        })?;
    }
    for ((path, _), tmp) in files.iter().zip(&tmps) {
        fs::rename(tmp, path).map_err(|e| {
            remove_all();
            Error::io(*path, e)
        })?;
    }
    Ok(())
}

/// Creates `path` with `bytes` and flushes it to disk (`sync_all`).
fn write_synced(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = fs::File::create(path)?;
    f.write_all(bytes)?;
    f.sync_all()
}

/// Moves the finished temporary folder `tmp` to `dir`: the workspace's one
/// folder temp-then-rename (datasets, the closed-loop output). An empty
/// `dir` is removed first. A non-empty one is replaced only if `replace(dir)`
/// says so (the caller's `--force` and its check that `dir` holds one of its
/// own outputs); it is then moved aside to `<tmp>.old` and removed only once
/// the new folder is in place, so a failed rename puts it back and a reader
/// never finds `dir` half-written. Otherwise `dir` is refused as a folder
/// that appeared while writing. Errors name the folder concerned.
pub fn rename_dir_into_place(
    tmp: &Path,
    dir: &Path,
    replace: impl FnOnce(&Path) -> bool,
) -> crate::Result<()> {
    use crate::Error;
    let mut old = None;
    if dir.exists() {
        let empty = fs::read_dir(dir)
            .map_err(|e| Error::io(dir, e))?
            .next()
            .is_none();
        if empty {
            fs::remove_dir(dir).map_err(|e| Error::io(dir, e))?;
        } else if replace(dir) {
            let mut aside = tmp.to_path_buf().into_os_string();
            aside.push(".old");
            let aside = PathBuf::from(aside);
            fs::rename(dir, &aside).map_err(|e| Error::io(dir, e))?;
            old = Some(aside);
        } else {
            return Err(Error::format(
                dir,
                "output folder appeared while writing and is not empty",
            ));
        }
    }
    if let Err(e) = fs::rename(tmp, dir) {
        if let Some(aside) = &old {
            let _ = fs::rename(aside, dir);
        }
        return Err(Error::io(dir, e));
    }
    if let Some(aside) = old {
        fs::remove_dir_all(&aside).map_err(|e| Error::io(&aside, e))?;
    }
    Ok(())
}

/// Whether process `pid` runs. Where that cannot be told (no `/proc`), every
/// process counts as running, so nothing of a live run is ever removed.
fn process_runs(pid: u32) -> bool {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return true;
    }
    proc.join(pid.to_string()).exists()
}

/// Removes the folders `<name>.tmp-<pid>` in `parent` whose process no
/// longer runs; returns the ones removed. A `<name>.tmp-<pid>.old` folder is
/// kept: it is the previous dataset that `--force` was replacing when the run
/// died, possibly its only copy.
pub fn remove_stale_temp_dirs(parent: &Path, name: &str) -> Vec<PathBuf> {
    let Ok(entries) = fs::read_dir(parent) else {
        return Vec::new();
    };
    let prefix = format!("{name}.tmp-");
    let own = std::process::id();
    let mut removed = Vec::new();
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(rest) = file_name.to_str().and_then(|n| n.strip_prefix(&prefix)) else {
            continue;
        };
        let Ok(pid) = rest.parse::<u32>() else {
            continue;
        };
        if pid == own || process_runs(pid) || !entry.path().is_dir() {
            continue;
        }
        if fs::remove_dir_all(entry.path()).is_ok() {
            removed.push(entry.path());
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn files_that_belong_together_are_written_all_or_none() {
        let d = tempfile::tempdir().unwrap();
        let (a, b) = (d.path().join("a.json"), d.path().join("b.csv"));
        write_all_atomic(&[(&a, b"1"), (&b, b"2")]).unwrap();
        assert_eq!(fs::read_to_string(&a).unwrap(), "1");
        assert_eq!(names(d.path()), ["a.json", "b.csv"]);
        // The second into a missing folder, or onto a folder: neither is
        // written, the first keeps its old content, no temporary is left.
        let missing = d.path().join("nowhere").join("c.csv");
        let e = write_all_atomic(&[(&a, b"3"), (&missing, b"4")]).unwrap_err();
        assert!(e.to_string().contains("c.csv"), "{e}");
        let e = write_all_atomic(&[(&a, b"3"), (d.path(), b"4")]).unwrap_err();
        assert!(e.to_string().contains("it is a folder"), "{e}");
        assert_eq!(fs::read_to_string(&a).unwrap(), "1");
        assert_eq!(names(d.path()), ["a.json", "b.csv"]);
    }

    #[test]
    fn a_folder_is_renamed_into_place_replacing_only_with_consent() {
        let d = tempfile::tempdir().unwrap();
        let (tmp, dir) = (d.path().join("out.tmp-1"), d.path().join("out"));
        let fill = |p: &Path, what: &str| {
            fs::create_dir_all(p).unwrap();
            fs::write(p.join("f"), what).unwrap();
        };
        // an empty folder in the way is replaced
        fs::create_dir(&dir).unwrap();
        fill(&tmp, "new");
        rename_dir_into_place(&tmp, &dir, |_| false).unwrap();
        assert_eq!(fs::read_to_string(dir.join("f")).unwrap(), "new");
        // a full one only with consent, and then nothing is left aside
        fill(&tmp, "newer");
        let e = rename_dir_into_place(&tmp, &dir, |_| false).unwrap_err();
        assert!(e.to_string().contains("not empty"), "{e}");
        assert_eq!(fs::read_to_string(dir.join("f")).unwrap(), "new");
        rename_dir_into_place(&tmp, &dir, |p| p == dir).unwrap();
        assert_eq!(fs::read_to_string(dir.join("f")).unwrap(), "newer");
        assert_eq!(names(d.path()), ["out"]);
    }

    #[test]
    fn a_failed_folder_rename_puts_the_old_folder_back() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("out");
        fs::create_dir(&dir).unwrap();
        fs::write(dir.join("f"), "old").unwrap();
        // the temporary folder is missing: the rename fails
        let e = rename_dir_into_place(&d.path().join("gone.tmp-1"), &dir, |_| true).unwrap_err();
        assert!(e.to_string().contains("out"), "{e}");
        assert_eq!(fs::read_to_string(dir.join("f")).unwrap(), "old");
        assert_eq!(names(d.path()), ["out"]);
    }

    #[test]
    fn temp_sibling_keeps_extension_and_folder() {
        let t = temp_sibling(Path::new("/a/b/fig3.png"));
        assert_eq!(t.parent().unwrap(), Path::new("/a/b"));
        assert_eq!(t.extension().unwrap(), "png");
        let n = t.file_name().unwrap().to_string_lossy().into_owned();
        assert_eq!(n, format!(".fig3.tmp-{}.png", std::process::id()));
        assert_eq!(
            temp_sibling(Path::new("m.json")).parent().unwrap(),
            Path::new(".")
        );
    }

    #[test]
    fn write_atomic_leaves_only_the_target_and_replaces_it_whole() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("x.json");
        write_atomic(&p, b"[1]").unwrap();
        write_atomic(&p, b"[1, 2]").unwrap();
        assert_eq!(names(d.path()), ["x.json"]);
        assert_eq!(fs::read(&p).unwrap(), b"[1, 2]");
        let e = write_atomic(&d.path().join("no/such/x.json"), b"x").unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::NotFound);
        assert_eq!(names(d.path()), ["x.json"]);
    }

    #[test]
    fn registered_paths_are_removed_and_dropped_guards_forgotten() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("out.tmp-1");
        fs::create_dir_all(dir.join("trials")).unwrap();
        fs::write(dir.join("trials/a.parquet"), b"x").unwrap();
        let file = d.path().join(".m.tmp-1.json");
        fs::write(&file, b"x").unwrap();
        let kept = d.path().join("kept");
        fs::write(&kept, b"x").unwrap();
        let g1 = TempGuard::new(&dir);
        let g2 = TempGuard::new(&file);
        drop(TempGuard::new(&kept));
        // Only this test's paths: the whole register would include the
        // temporary files of tests writing beside it in this process.
        assert!(remove_registered_where(|p| p.starts_with(d.path())).is_empty());
        assert_eq!(names(d.path()), ["kept"]);
        drop((g1, g2));
        assert!(lock().iter().all(|(_, p)| !p.starts_with(d.path())));
    }

    #[test]
    fn stale_temp_dirs_of_dead_processes_are_removed() {
        let d = tempfile::tempdir().unwrap();
        // No process has a pid above the kernel's pid_max (at most 2^22).
        let dead = 999_999_999u32;
        for n in [
            format!("ds.tmp-{dead}"),
            format!("ds.tmp-{dead}.old"),
            "ds.tmp-1".to_string(), // init runs
            format!("ds.tmp-{}", std::process::id()),
            format!("other.tmp-{dead}"),
            "ds.tmp-x".to_string(),
        ] {
            fs::create_dir(d.path().join(n)).unwrap();
        }
        let removed = remove_stale_temp_dirs(d.path(), "ds");
        assert_eq!(removed, [d.path().join(format!("ds.tmp-{dead}"))]);
        let mut expect = vec![
            format!("ds.tmp-{dead}.old"),
            "ds.tmp-1".to_string(),
            format!("ds.tmp-{}", std::process::id()),
            "ds.tmp-x".to_string(),
            format!("other.tmp-{dead}"),
        ];
        expect.sort();
        assert_eq!(names(d.path()), expect);
    }
}
