//! Each bad file gets its own error naming the file, the line and the
//! column; a batch names every bad trial.

use std::path::{Path, PathBuf};

use dataset::import::{import_batch, import_csv, Mapping};
use dataset::Error;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn mapping() -> Mapping {
    Mapping::from_file(fixture("mapping.toml")).unwrap()
}

/// Imports `name` and returns (path in the error, message).
fn error_of(name: &str) -> (PathBuf, String) {
    match import_csv(&mapping(), &fixture(name), 0) {
        Err(Error::Format { path, message }) => (path, message),
        Err(e) => panic!("{name}: expected a format error, got {e}"),
        Ok(_) => panic!("{name}: imported without error"),
    }
}

fn assert_has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "message {msg:?} lacks {p:?}");
    }
}

#[test]
fn the_good_small_fixture_imports() {
    let t = import_csv(&mapping(), &fixture("good_small.csv"), 3).unwrap();
    assert_eq!(t.recording.len(), 3);
    assert!((t.recording.beep_time - 0.004).abs() < 1e-12);
}

#[test]
fn missing_column_names_the_mapping_key_and_column() {
    let (path, msg) = error_of("missing_column.csv");
    assert_eq!(path, fixture("missing_column.csv"));
    assert_has(
        &msg,
        &["line 1", "`H2z`", "[[partner]] 2 position[2]", "header has"],
    );
}

#[test]
fn text_in_a_number_field_names_line_column_and_text() {
    let (path, msg) = error_of("text_in_number.csv");
    assert_eq!(path, fixture("text_in_number.csv"));
    assert_has(&msg, &["line 5", "column `F1y`", "column 3", "`abc`"]);
}

#[test]
fn nan_is_refused_with_line_and_column() {
    let (_, msg) = error_of("not_finite.csv");
    assert_has(&msg, &["line 6", "column `F2z`", "finite", "`NaN`"]);
}

#[test]
fn time_going_backwards_names_the_line() {
    let (_, msg) = error_of("time_backwards.csv");
    assert_has(&msg, &["line 7", "column `time_ms`", "backwards"]);
}

#[test]
fn a_gap_names_the_line_and_the_threshold() {
    let (_, msg) = error_of("gap.csv");
    assert_has(
        &msg,
        &["line 8", "column `time_ms`", "gap", "max_gap_periods = 3"],
    );
}

#[test]
fn the_gap_threshold_is_configurable() {
    let text = std::fs::read_to_string(fixture("mapping.toml"))
        .unwrap()
        .replace("max_gap_periods = 3.0", "max_gap_periods = 20.0");
    let m = Mapping::from_toml(&text, fixture("mapping.toml")).unwrap();
    let t = import_csv(&m, &fixture("gap.csv"), 0).unwrap();
    assert!(t.recording.len() >= 3);
}

#[test]
fn empty_and_header_only_files_are_refused() {
    let (path, msg) = error_of("empty.csv");
    assert_eq!(path, fixture("empty.csv"));
    assert_has(&msg, &["empty"]);
    let (_, msg) = error_of("header_only.csv");
    assert_has(&msg, &["no data rows"]);
}

#[test]
fn unknown_goal_in_trial_metadata_names_mapping_line() {
    let (path, msg) = error_of("bad_goal.csv");
    assert_eq!(path, fixture("mapping.toml"));
    let line = std::fs::read_to_string(fixture("mapping.toml"))
        .unwrap()
        .lines()
        .position(|l| l.contains("\"g7\""))
        .unwrap()
        + 1;
    assert_has(
        &msg,
        &[&format!("line {line}"), "`g7`", "bad_goal", "g1, g2, g3"],
    );
}

#[test]
fn a_batch_lists_every_bad_trial() {
    let files: Vec<PathBuf> = ["good_small.csv", "gap.csv", "text_in_number.csv"]
        .iter()
        .map(|f| fixture(f))
        .collect();
    let mut got = Vec::new();
    let report = import_batch(&mapping(), &files, |t| {
        got.push(t.meta.id);
        Ok(())
    })
    .unwrap();
    assert_eq!(got, ["good_small"]);
    assert_eq!(report.imported, ["good_small"]);
    assert_eq!(report.failures.len(), 2, "{:?}", report.failures);
    assert!(report.failures[0].contains("gap.csv") && report.failures[0].contains("line 8"));
    assert!(
        report.failures[1].contains("text_in_number.csv") && report.failures[1].contains("line 5")
    );
    // `bad_goal` has a [[trial]] entry but was not imported: a warning.
    assert!(
        report.warnings.iter().any(|w| w.contains("bad_goal")),
        "{:?}",
        report.warnings
    );
}

#[test]
fn mapping_errors_name_line_and_key() {
    let e = Mapping::from_toml("[time]\ncolumn = \"t\"\ncolum = 3\n", "m.toml").unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("m.toml") && msg.contains("line 3") && msg.contains("colum"),
        "{msg}"
    );
    let text = std::fs::read_to_string(fixture("mapping.toml")).unwrap();
    let bad = text.replace("unit = \"ms\"", "unit = \"hours\"");
    let msg = Mapping::from_toml(&bad, "m.toml").unwrap_err().to_string();
    assert!(
        msg.contains("line 5") && msg.contains("hours") && msg.contains("\"ms\""),
        "{msg}"
    );
    let bad = text.replacen(
        "[[partner]]\nforce = [\"F2x\"",
        "[[partnr]]\nforce = [\"F2x\"",
        1,
    );
    assert!(Mapping::from_toml(&bad, "m.toml")
        .unwrap_err()
        .to_string()
        .contains("partnr"));
    let bad = text.replace(
        "[beep]\ncolumn = \"beep\"",
        "[frame]\naxes = [\"x\", \"x\", \"z\"]",
    );
    let msg = Mapping::from_toml(&bad, "m.toml").unwrap_err().to_string();
    assert!(
        msg.contains("[frame] axes") && msg.contains("orthonormal"),
        "{msg}"
    );
}
