//! `comanip closed-loop` runs the study's people with the robot and writes
//! the datasets, the controller logs and the report; bad arguments get a
//! clear error, a non-zero exit and leave no output folder.

use std::path::Path;
use std::process::Output;

use super::common::comanip;

/// Runs `comanip closed-loop --trials N --controller C EXTRA --out OUT`.
fn closed_loop(trials: u32, controller: &str, extra: &[&str], out: &Path) -> Output {
    comanip()
        .args(["closed-loop", "--trials", &trials.to_string()])
        .args(["--controller", controller])
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn closed_loop_writes_datasets_logs_and_report() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("cl");
    let o = closed_loop(4, "follower,leader:wrong", &["--jobs", "2"], &out);
    let stderr = String::from_utf8_lossy(&o.stderr);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "closed-loop failed:\n{stderr}");
    assert!(stdout.contains("| leader:wrong | hard | all |"), "{stdout}");
    for sub in ["follower", "leader-wrong"] {
        assert!(out.join(sub).join("manifest.json").is_file(), "{sub}");
        let n = std::fs::read_dir(out.join(format!("{sub}-state")))
            .unwrap()
            .count();
        assert_eq!(n, 4, "{sub}");
    }
    assert!(out.join("report.md").is_file() && out.join("report.json").is_file());
    // The same output again without --force is refused.
    let o = closed_loop(4, "follower", &[], &out);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
}

#[test]
fn bad_controller_and_missing_model_are_clear_errors() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("cl");
    let o = closed_loop(2, "lead", &[], &out);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("unknown controller `lead`") && e.contains("recognizer"),
        "{e}"
    );
    let o = closed_loop(2, "recognizer", &[], &out);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--model"), "{e}");
    let o = closed_loop(2, "follower", &["--control-rate", "500"], &out);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("control_rate_hz"), "{e}");
    assert!(!out.exists());
}

#[test]
fn closed_loop_reports_progress_on_stderr() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("cl");
    let o = closed_loop(2, "follower,leader", &["--jobs", "1"], &out);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{e}");
    // stderr is a pipe here: plain lines, one per stage's end at least,
    // before the run ends (the bar is for a terminal)
    for line in [
        "2 trials x 2 controller(s) + human-human",
        "human-human: 2/2",
        "controller follower: 2/2",
        "controller leader: 2/2",
    ] {
        assert!(e.contains(line), "no `{line}` in:\n{e}");
    }
    assert!(e.lines().all(|l| l.starts_with("[closed-loop ")), "{e}");
}
