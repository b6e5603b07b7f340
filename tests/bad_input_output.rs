//! Output folders: an unwritable one, a non-empty one without `--force`, and
//! bad run options are refused with a clear error and nothing left behind.

use std::process::{Command, Output};

fn simulate(args: &[&std::ffi::OsStr]) -> (Output, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_comanip"))
        .args(["simulate", "--trials", "1", "--jobs", "1"])
        .args(args)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    (o, e)
}

fn names(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

#[test]
fn unwritable_output_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("a-file");
    std::fs::write(&file, "not a folder").unwrap();
    let out = file.join("dataset");
    let (o, e) = simulate(&["--out".as_ref(), out.as_os_str()]);
    assert!(!o.status.success());
    assert!(e.contains("a-file"), "names the folder: {e}");
    assert_eq!(names(tmp.path()), ["a-file"]);
    // The output path is itself a file.
    let (o, e) = simulate(&["--out".as_ref(), file.as_os_str()]);
    assert!(!o.status.success());
    assert!(e.contains("a-file") && e.contains("not a folder"), "{e}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a folder");
}

#[test]
fn non_empty_output_folder_needs_force() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "mine").unwrap();
    let (o, e) = simulate(&["--out".as_ref(), out.as_os_str()]);
    assert!(!o.status.success());
    assert!(e.contains("not empty") && e.contains("--force"), "{e}");
    assert_eq!(names(&out), ["keep.txt"]);
    assert_eq!(names(tmp.path()), ["out"]);
    // --force does not delete a folder that is not a dataset.
    let (o, e) = simulate(&["--force".as_ref(), "--out".as_ref(), out.as_os_str()]);
    assert!(!o.status.success());
    assert!(e.contains("not a dataset"), "{e}");
    assert_eq!(names(&out), ["keep.txt"]);
}

#[test]
fn force_replaces_a_dataset() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let (o, e) = simulate(&["--out".as_ref(), out.as_os_str()]);
    assert!(o.status.success(), "{e}");
    let (o, e) = simulate(&["--out".as_ref(), out.as_os_str()]);
    assert!(!o.status.success() && e.contains("--force"), "{e}");
    let (o, e) = simulate(&[
        "--force".as_ref(),
        "--seed".as_ref(),
        "5".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(o.status.success(), "{e}");
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["seed"], 5);
    assert_eq!(names(tmp.path()), ["out"]);
}

#[test]
fn bad_run_options() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_comanip"))
        .args(["simulate", "--trials", "100000", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--trials") && e.contains("619"), "{e}");
    let o = Command::new(env!("CARGO_BIN_EXE_comanip"))
        .args(["simulate", "--trials", "1", "--jobs", "0", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--jobs"));
    let o = Command::new(env!("CARGO_BIN_EXE_comanip"))
        .args(["simulate", "--study", "/nonexistent/x.toml", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/x.toml"));
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
}
