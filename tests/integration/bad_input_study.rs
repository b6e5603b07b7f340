//! A bad study file gets one error line naming the file, the key and the
//! line, and leaves nothing behind.

use super::common::comanip;
use std::path::Path;
use std::process::Output;

/// A complete study file (no `base`), edited by each test.
const STUDY: &str = include_str!("../../scenarios/studies/icmi23.toml");

fn run_with_study(dir: &Path, text: &str) -> (Output, String) {
    let study = dir.join("bad.toml");
    std::fs::write(&study, text).unwrap();
    let o = comanip()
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
fn unknown_set_parameter_names_the_nearest_valid_ones_on_short_lines() {
    let tmp = tempfile::tempdir().unwrap();
    for (typo, nearest) in [
        ("noise.mocap_sigm", "`noise.mocap_sigma`"),
        ("traits.stifness_vertical", "`traits.stiffness_vertical`"),
        ("rig.physics_td", "`rig.physics_dt`"),
    ] {
        let o = comanip()
            .args(["simulate", "--trials", "1", "--set"])
            .arg(format!("{typo}=1"))
            .arg("--out")
            .arg(tmp.path().join("out"))
            .output()
            .unwrap();
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(typo) && e.contains(nearest), "{e}");
        assert!(e.contains("sections") && e.contains("traits"), "{e}");
        // was every valid name on one 2.8 kB line
        assert!(e.lines().all(|l| l.len() <= 240), "{e}");
    }
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
}

#[test]
fn a_physics_blow_up_is_one_sentence_naming_the_first_trial_and_the_override() {
    let tmp = tempfile::tempdir().unwrap();
    for run in 0..3 {
        let o = comanip()
            .args([
                "simulate",
                "--trials",
                "4",
                "--jobs",
                "2",
                "--set",
                "traits.stiffness_vertical=5e7",
                "--out",
            ])
            .arg(tmp.path().join("out"))
            .output()
            .unwrap();
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        // every trial blows up: the first in study order is reported
        assert_eq!(e.matches("t0000").count(), 1, "run {run}: {e}");
        assert_eq!(e.matches("became unstable").count(), 1, "run {run}: {e}");
        assert!(
            e.contains("study `icmi23`") && e.contains("--set traits.stiffness_vertical=5e7"),
            "run {run}: {e}"
        );
        assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
    }
}

#[test]
fn an_operating_system_error_is_printed_once() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("missing");
    let m = missing.join("model.json");
    let toml = missing.join("study.toml");
    let cases: [Vec<&std::ffi::OsStr>; 3] = [
        vec![
            "evaluate".as_ref(),
            "--data".as_ref(),
            tmp.path().as_os_str(),
            "--model".as_ref(),
            m.as_os_str(),
        ],
        vec![
            "simulate".as_ref(),
            "--study".as_ref(),
            toml.as_os_str(),
            "--out".as_ref(),
            missing.as_os_str(),
        ],
        vec![
            "simulate".as_ref(),
            "--trials".as_ref(),
            "1".as_ref(),
            "--out".as_ref(),
            "/dev/null/x".as_ref(),
        ],
    ];
    for args in cases {
        let o = comanip().args(&args).output().unwrap();
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(e.matches("(os error").count(), 1, "{args:?}: {e}");
    }
}

/// `simulate` and `closed-loop` read the study and its options with one
/// piece of code (`scenarios::cli`): the same bad `--study`, `--seed`,
/// `--trials` or `--jobs` gets the same message from both, each naming the
/// option, and neither writes anything.
#[test]
fn simulate_and_closed_loop_refuse_bad_study_options_alike() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.toml");
    let missing = missing.to_str().unwrap();
    let cases: [(&[&str], &str); 5] = [
        (&["--study", missing, "--trials", "1"], "cannot read "),
        (
            &["--seed", "18446744073709551615", "--trials", "1"],
            "--seed: seed ",
        ),
        (&["--trials", "0"], "--trials 0: expected 1 ..= 619"),
        (
            &["--trials", "1", "--jobs", "0"],
            "--jobs 0: expected at least 1",
        ),
        (
            &["--trials", "1", "--jobs", "100000"],
            "--jobs 100000: expected at most",
        ),
    ];
    for (args, says) in cases {
        let run = |head: &[&str]| {
            let o = comanip()
                .current_dir(dir.path())
                .args(head)
                .args(args)
                .args(["--out", "out"])
                .output()
                .unwrap();
            assert!(!o.status.success(), "{head:?} {args:?} succeeded");
            String::from_utf8_lossy(&o.stderr).into_owned()
        };
        let simulate = run(&["simulate"]);
        let closed_loop = run(&["closed-loop", "--controller", "follower"]);
        assert!(simulate.contains(says), "{args:?}: {simulate}");
        assert_eq!(simulate, closed_loop, "{args:?}");
        assert_eq!(simulate.lines().count(), 1, "{simulate}");
        assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none());
    }
}
