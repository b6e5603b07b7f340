//! A bad study file gets one error line naming the file, the key and the
//! line, and leaves nothing behind.

use std::path::Path;
use std::process::{Command, Output};

/// A complete study file (no `base`), edited by each test.
const STUDY: &str = include_str!("../scenarios/studies/icmi23.toml");

fn run_with_study(dir: &Path, text: &str) -> (Output, String) {
    let study = dir.join("bad.toml");
    std::fs::write(&study, text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_comanip"))
        .arg("simulate")
        .arg("--study")
        .arg(&study)
        .args(["--trials", "1", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    (o, e)
}

fn assert_refused(dir: &Path, text: &str, key: &str, needle: &str) {
    let (o, e) = run_with_study(dir, text);
    assert!(!o.status.success(), "accepted: {key}");
    let line = text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    let file = dir.join("bad.toml");
    assert!(
        e.contains(&format!("{}:{line}:", file.display())),
        "error should name file and line {line}: {e}"
    );
    assert!(e.contains(key), "error should name `{key}`: {e}");
    assert!(
        e.contains("expected"),
        "error should say what was expected: {e}"
    );
    assert_eq!(e.trim().lines().count(), 1, "one line: {e}");
    let left: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, ["bad.toml"], "nothing left behind");
}

#[test]
fn unknown_key() {
    let tmp = tempfile::tempdir().unwrap();
    let text = STUDY.replacen(
        "arrival_radius = 0.15",
        "arrival_radius = 0.15\nbeep_volume = 3.0",
        1,
    );
    assert_refused(tmp.path(), &text, "beep_volume", "beep_volume");
}

#[test]
fn value_out_of_range() {
    let tmp = tempfile::tempdir().unwrap();
    let text = STUDY.replacen("distance = 2.4", "distance = -2.4", 1);
    assert_refused(tmp.path(), &text, "goals.distance", "distance = -2.4");
}

#[test]
fn wrong_type() {
    let tmp = tempfile::tempdir().unwrap();
    let text = STUDY.replacen("dyads = 24", "dyads = \"twelve\"", 1);
    assert_refused(tmp.path(), &text, "dyads", "dyads = \"twelve\"");
}

#[test]
fn unknown_set_parameter_lists_valid_names() {
    let tmp = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_comanip"))
        .args([
            "simulate",
            "--trials",
            "1",
            "--set",
            "noise.nonsense=1",
            "--out",
        ])
        .arg(tmp.path().join("out"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("noise.nonsense") && e.contains("noise.mocap_sigma"),
        "{e}"
    );
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
}
