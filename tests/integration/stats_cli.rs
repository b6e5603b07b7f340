//! `comanip stats` end to end: the fidelity report of a small simulated
//! study (with ground truth) and of the same study with the truth stripped
//! (as an imported real dataset would be), side by side, as JSON; bad input
//! is a clear error with a non-zero exit.

use std::path::Path;

use dataset::{Dataset, DatasetWriter};

use super::common::{comanip, run, succeeded};

/// Copies a dataset without its ground truth (`has_truth = false`).
fn strip_truth(from: &Path, to: &Path) {
    let ds = Dataset::open(from).unwrap();
    let w = DatasetWriter::create(to, false).unwrap();
    let mut manifest = ds.manifest().clone();
    for (i, meta) in manifest.trials.iter_mut().enumerate() {
        let (rec, _) = ds.load(i).unwrap();
        meta.has_truth = false;
        w.write_trial(meta, &rec, None).unwrap();
    }
    manifest.source = "import".into();
    w.finish(manifest).unwrap();
}

/// `comanip stats --data data --json json --trials trials`.
fn stats_with_outputs(data: &Path, json: &Path, trials: &Path) -> std::process::Output {
    run(&[
        "stats".as_ref(),
        "--data".as_ref(),
        data.as_os_str(),
        "--json".as_ref(),
        json.as_os_str(),
        "--trials".as_ref(),
        trials.as_os_str(),
    ])
}

/// The `--trials` table has one line per trial of the manifest, in its
/// order, and its numbers are the rows' own: the fraction of trials within
/// 60 degrees of yaw and the median peak stretch computed from it equal the
/// report's `all` rows.
fn per_trial_table_agrees_with_the_rows(csv: &Path, data: &Path, rows: &[serde_json::Value]) {
    let ds = Dataset::open(data).unwrap();
    let mut r = ::csv::Reader::from_path(csv).unwrap();
    let header = r.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let lines: Vec<::csv::StringRecord> = r.records().map(Result::unwrap).collect();
    let ids: Vec<&str> = lines.iter().map(|l| &l[col("id")]).collect();
    let want: Vec<&str> = ds.trials().iter().map(|t| t.id.as_str()).collect();
    assert_eq!(ids, want);
    let value = |id: &str| {
        rows.iter().find(|r| r["id"] == id).unwrap()["value"]
            .as_f64()
            .unwrap()
    };
    let yaw: Vec<f64> = lines
        .iter()
        .map(|l| l[col("yaw_range_deg")].parse().unwrap())
        .collect();
    let within = 100.0 * yaw.iter().filter(|&&y| y <= 60.0).count() as f64 / yaw.len() as f64;
    assert!((within - value("yaw_within_60")).abs() < 1e-9, "{within}");
    let mut peak: Vec<f64> = lines
        .iter()
        .filter_map(|l| l[col("stretch_peak_n")].parse().ok())
        .collect();
    peak.sort_by(f64::total_cmp);
    let n = peak.len();
    let median = if n % 2 == 1 {
        peak[n / 2]
    } else {
        0.5 * (peak[n / 2 - 1] + peak[n / 2])
    };
    // The table rounds to 4 decimals.
    assert!((median - value("stretch_peak")).abs() < 1e-4, "{median}");
    // Pulses are listed as many times as they are counted.
    for l in &lines {
        let n: usize = l[col("pulses_5n")].parse().unwrap();
        let listed = l[col("pulses")]
            .split(';')
            .filter(|p| !p.is_empty())
            .count();
        assert_eq!(n, listed, "{l:?}");
    }
}

#[test]
fn stats_reports_a_simulated_study_and_the_same_study_without_truth() {
    let tmp = tempfile::tempdir().unwrap();
    let sim = tmp.path().join("sim");
    let o = comanip()
        .args(["simulate", "--trials", "12", "--out"])
        .arg(&sim)
        .output()
        .unwrap();
    succeeded(&o);

    let json = tmp.path().join("report.json");
    let per_trial = tmp.path().join("trials.csv");
    let out = succeeded(&stats_with_outputs(&sim, &json, &per_trial));
    assert!(
        out.contains("== all: 12 trials (12 with ground truth) =="),
        "{out}"
    );
    for label in [
        "per-sample horizontal force change",
        "tray yaw stays within +-60 deg",
        "peak stretch excursion",
        "intent changes whose external force favours the new goal",
        "the same on the whole hand force (stretch included)",
        "peak frequency of the vertical hand force",
    ] {
        assert!(out.contains(label), "{label}:\n{out}");
    }
    assert!(out.contains("rows: ") && out.contains(" PASS, "), "{out}");
    assert!(
        !out.contains("needs ground truth: the trials have none"),
        "{out}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["n_trials"], 12);
    assert_eq!(v["n_with_truth"], 12);
    let all = &v["blocks"][0];
    assert_eq!(all["name"], "all");
    let rows = all["rows"].as_array().unwrap();
    assert!(rows.len() > 25, "{}", rows.len());
    let step = rows
        .iter()
        .find(|r| r["id"] == "force_step_within")
        .unwrap();
    let p = step["value"].as_f64().unwrap();
    assert!(p > 90.0 && p <= 100.0, "{p}");
    // Every class of the first 12 interactions has its block.
    assert!(v["blocks"].as_array().unwrap().len() > 2);
    per_trial_table_agrees_with_the_rows(&per_trial, &sim, rows);

    // The same trials without ground truth: the truth rows say so; the rest
    // is the same measurement.
    let real = tmp.path().join("real");
    strip_truth(&sim, &real);
    let json2 = tmp.path().join("real.json");
    let out = succeeded(&run(&[
        "stats".as_ref(),
        "--data".as_ref(),
        real.as_os_str(),
        "--json".as_ref(),
        json2.as_os_str(),
    ]));
    assert!(
        out.contains("(import, 12 trials, 0 with ground truth)"),
        "{out}"
    );
    assert!(
        out.contains("needs ground truth: the trials have none"),
        "{out}"
    );
    let w: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json2).unwrap()).unwrap();
    let rows2 = w["blocks"][0]["rows"].as_array().unwrap();
    let find = |rows: &Vec<serde_json::Value>, id: &str| {
        rows.iter().find(|r| r["id"] == id).cloned().unwrap()
    };
    assert_eq!(find(rows2, "concession_latency")["status"], "needs_truth");
    assert_eq!(find(rows2, "timed_out")["status"], "needs_truth");
    assert_eq!(
        find(rows2, "yaw_within_60")["value"],
        find(rows, "yaw_within_60")["value"]
    );
    assert_eq!(
        find(rows2, "gait_freq")["value"],
        find(rows, "gait_freq")["value"]
    );

    // Side by side.
    let out = succeeded(&run(&[
        "stats".as_ref(),
        "--data".as_ref(),
        sim.as_os_str(),
        "--against".as_ref(),
        real.as_os_str(),
    ]));
    assert!(
        out.contains("side by side") && out.contains("A: ") && out.contains("B: "),
        "{out}"
    );
    assert!(out.contains("A value") && out.contains("B value"), "{out}");
}

#[test]
fn bad_input_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("nowhere");
    let o = run(&["stats".as_ref(), "--data".as_ref(), missing.as_os_str()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("nowhere") && err.contains("no such dataset folder"),
        "{err}"
    );
    assert!(o.stdout.is_empty());

    let notds = tmp.path().join("notds");
    std::fs::create_dir(&notds).unwrap();
    let o = run(&["stats".as_ref(), "--data".as_ref(), notds.as_os_str()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("manifest.json"), "{err}");

    // A good dataset against a bad one: refused, nothing printed or written.
    let sim = tmp.path().join("sim");
    succeeded(
        &comanip()
            .args(["simulate", "--trials", "1", "--jobs", "1", "--out"])
            .arg(&sim)
            .output()
            .unwrap(),
    );
    let json = tmp.path().join("r.json");
    let o = run(&[
        "stats".as_ref(),
        "--data".as_ref(),
        sim.as_os_str(),
        "--against".as_ref(),
        missing.as_os_str(),
        "--json".as_ref(),
        json.as_os_str(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("nowhere"));
    assert!(!json.exists());

    // A per-trial table into a folder that does not exist: refused, and
    // the JSON report asked for beside it is not written either.
    let table = missing.join("trials.csv");
    let o = stats_with_outputs(&sim, &json, &table);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("trials.csv"), "{err}");
    assert!(o.stdout.is_empty());
    assert!(!json.exists());
    let left: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(left.is_empty(), "{left:?}");

    // A per-trial table onto a folder: refused before the JSON is written.
    let o = stats_with_outputs(&sim, &json, tmp.path());
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("it is a folder"), "{err}");
    assert!(!json.exists());
}

/// The default study's first 40 trials pass the fidelity rows that the
/// reworked partners meet (issue 9). The rows it does not meet yet are left
/// out on purpose and listed here with their values on these trials, so a
/// change that meets one can add it: single 5 N exchange 32 % (>= 70 %),
/// beep to first concession 2.5 s (0.5-2 s), first-round resolution 45 %
/// (>= 70 %), force favouring the new goal within 0.5 s 32 % (>= 90 %),
/// follower travel before commitment 10.6 cm (<= 5 cm), truth reaction p5
/// 0.148 s (a lognormal draw clamped at 0.08 s).
#[test]
fn the_default_study_passes_the_fidelity_rows_it_meets() {
    let tmp = tempfile::tempdir().unwrap();
    let sim = tmp.path().join("sim");
    succeeded(
        &comanip()
            .args(["simulate", "--trials", "40", "--out"])
            .arg(&sim)
            .output()
            .unwrap(),
    );
    let json = tmp.path().join("report.json");
    succeeded(&run(&[
        "stats".as_ref(),
        "--data".as_ref(),
        sim.as_os_str(),
        "--json".as_ref(),
        json.as_os_str(),
    ]));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let all = &report["blocks"][0];
    assert_eq!(all["block"], "all", "{all}");
    let must_pass = [
        "force_step_within",
        "force_step_max",
        "tray_accel_peak",
        "yaw_within_60",
        "exchange_duration",
        "pulses_before_concession",
        "dragged_time",
        "stand_still",
        "timed_out",
        "idle_quiet",
        "idle_span_motion",
        "reaction_signals",
        "gait_freq",
        "gait_slope",
        "gait_harmonic",
        "rest_noise_beta",
    ];
    let rows = all["rows"].as_array().unwrap();
    for id in must_pass {
        let row = rows
            .iter()
            .find(|r| r["id"] == id)
            .unwrap_or_else(|| panic!("no row {id}"));
        assert_eq!(row["status"], "pass", "row {id}: {row}");
    }
}
