//! CI regression test of the recognizer: runs the quick study with the seed
//! recorded in `results/reference.json` and fails when AdaBoost's macro-F1
//! of the goal classes (feature set 1, window 60, LDA) or its successful
//! transition rate falls more than `experiments::regression::TOLERANCE`
//! (0.03) below the reference.
//!
//! The reference is written by `comanip reproduce --quick --out <dir>
//! --reference results/reference.json`. `COMANIP_REFERENCE` points the test
//! at another reference file (used once to prove the test can fail).

use experiments::regression::{compare, Reference, TOLERANCE};
use experiments::results::CellKey;
use experiments::run::{run_cell, Progress};
use experiments::study::{load, simulate, StudySource};
use std::path::PathBuf;

#[test]
fn adaboost_macro_f1_and_transition_rate_do_not_regress() {
    let path = std::env::var_os("COMANIP_REFERENCE").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("results/reference.json"),
        PathBuf::from,
    );
    let reference = Reference::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let quick = reference
        .studies
        .get("quick")
        .unwrap_or_else(|| panic!("{}: no `quick` study section", path.display()));
    let cell = reference
        .cell("quick", "adaboost", 1, 60, "lda")
        .unwrap_or_else(|| panic!("{}: no quick adaboost fs1 w60 lda cell", path.display()));

    let loaded = load(&StudySource::Quick).unwrap();
    let quiet = Progress::new("regression").silenced();
    let trials = simulate(&loaded, quick.seed, &quiet).unwrap();
    assert_eq!(trials.len(), quick.n_trials, "the quick study changed size");
    let (result, _) = run_cell(
        &trials,
        &recognizer::PipelineParams::default(),
        &CellKey::default_for("adaboost"),
        &experiments::ModelParams::default(),
        quick.seed,
    )
    .unwrap();
    let checks = compare(
        cell,
        &result.full,
        &["macro_f1_goals", "transition_rate"],
        TOLERANCE,
    )
    .unwrap();
    for c in &checks {
        eprintln!(
            "{}: reference {:.4}, now {:.4} ({})",
            c.key,
            c.reference,
            c.current,
            if c.ok { "ok" } else { "REGRESSED" }
        );
    }
    let bad: Vec<_> = checks.iter().filter(|c| !c.ok).collect();
    assert!(
        bad.is_empty(),
        "recognizer regressed by more than {TOLERANCE} against {}: {bad:?}",
        path.display()
    );
}
