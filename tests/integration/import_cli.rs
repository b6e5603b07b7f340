//! `comanip import` on the dataset crate's fixtures (`dataset/tests/fixtures`):
//! a good batch becomes a dataset that loads back; a batch with two bad files
//! names both, exits non-zero and writes nothing; `--skip-bad` imports the
//! good ones.

use std::ffi::OsStr;
use std::path::{Path, PathBuf};

use super::common::{failed, succeeded};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("dataset/tests/fixtures")
}

fn comanip(args: &[&OsStr]) -> std::process::Output {
    super::common::comanip()
        .arg("import")
        .args(args)
        .output()
        .expect("run comanip")
}

fn os<S: AsRef<OsStr> + ?Sized>(s: &S) -> &OsStr {
    s.as_ref()
}

#[test]
fn import_writes_a_dataset_that_loads_back() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("real");
    let mapping = fixtures().join("mapping.toml");
    let good = fixtures().join("good_small.csv");
    let base = [
        os("--mapping"),
        mapping.as_os_str(),
        os("--out"),
        out.as_os_str(),
        good.as_os_str(),
    ];
    let o = comanip(&base);
    let stdout = succeeded(&o);
    assert!(stdout.contains("imported 1 of 1 trials"), "{stdout}");
    let ds = dataset::Dataset::open(&out).unwrap();
    assert_eq!(ds.len(), 1);
    assert_eq!(ds.manifest().source, "import");
    let (rec, truth) = ds.load_id("good_small").unwrap();
    assert!(truth.is_none());
    // 12 rows at 1 kHz -> 3 samples at 200 Hz; F1z is a constant 10.3 N,
    // H1y a constant -300 mm.
    assert_eq!(rec.len(), 3);
    assert!(rec.handles[0]
        .force
        .iter()
        .all(|f| (f[2] - 10.3).abs() < 1e-9));
    assert!(rec.handles[0]
        .position
        .iter()
        .all(|p| (p[1] + 0.3).abs() < 1e-9));
    // again without --force: refused, dataset kept
    let o = comanip(&base);
    failed(&o);
    assert!(dataset::Dataset::open(&out).is_ok());
    // with --force: replaced
    let mut forced = base.to_vec();
    forced.push(os("--force"));
    let o = comanip(&forced);
    succeeded(&o);
}

#[test]
fn two_bad_files_are_both_named_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("real");
    let mapping = fixtures().join("mapping.toml");
    let files = [
        fixtures().join("good_small.csv"),
        fixtures().join("gap.csv"),
        fixtures().join("bad_goal.csv"),
    ];
    let mut args = vec![
        os("--mapping"),
        mapping.as_os_str(),
        os("--out"),
        out.as_os_str(),
    ];
    args.extend(files.iter().map(|f| f.as_os_str()));
    let o = comanip(&args);
    let err = failed(&o);
    assert!(err.contains("2 of 3 trials could not be imported"), "{err}");
    assert!(err.contains("gap.csv") && err.contains("line 8"), "{err}");
    assert!(
        err.contains("bad_goal") && err.contains("`g7`") && err.contains("mapping.toml"),
        "{err}"
    );
    assert!(!out.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "no temporary folder left"
    );

    args.push(os("--skip-bad"));
    let o = comanip(&args);
    succeeded(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("skipped 2 bad file(s)") && err.contains("gap.csv"),
        "{err}"
    );
    assert_eq!(dataset::Dataset::open(&out).unwrap().len(), 1);
}

#[test]
fn csv_dir_imports_every_csv_in_name_order() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("csv");
    std::fs::create_dir(&src).unwrap();
    for name in ["b.csv", "a.csv"] {
        std::fs::copy(fixtures().join("good_small.csv"), src.join(name)).unwrap();
    }
    std::fs::write(src.join("notes.txt"), "not a trial").unwrap();
    let out = dir.path().join("real");
    let mapping = fixtures().join("mapping.toml");
    let o = comanip(&[
        os("--mapping"),
        mapping.as_os_str(),
        os("--out"),
        out.as_os_str(),
        os("--csv-dir"),
        src.as_os_str(),
    ]);
    succeeded(&o);
    let ds = dataset::Dataset::open(&out).unwrap();
    let ids: Vec<(&str, usize)> = ds
        .trials()
        .iter()
        .map(|t| (t.id.as_str(), t.index))
        .collect();
    assert_eq!(ids, [("a", 0), ("b", 1)]);
}

#[test]
fn a_bad_mapping_is_named_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let mapping = dir.path().join("m.toml");
    std::fs::write(&mapping, "[time]\ncolumn = \"t\"\nunit = \"fortnights\"\n").unwrap();
    let good = fixtures().join("good_small.csv");
    let out = dir.path().join("o");
    let o = comanip(&[
        os("--mapping"),
        mapping.as_os_str(),
        os("--out"),
        out.as_os_str(),
        good.as_os_str(),
    ]);
    let err = failed(&o);
    assert!(
        err.contains("m.toml") && err.contains("line 3") && err.contains("fortnights"),
        "{err}"
    );
    assert!(!out.exists());
}
