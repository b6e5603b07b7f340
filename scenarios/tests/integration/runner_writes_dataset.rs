//! `run_study` writes a readable dataset in study order, and a failing trial
//! aborts the run naming the trial, leaving nothing behind.

use dataset::Dataset;
use scenarios::{run_study, RunOptions, Study, QUICK_TOML};

fn options(jobs: usize) -> RunOptions {
    RunOptions {
        jobs,
        force: false,
        progress: false,
    }
}

#[test]
fn writes_trials_in_study_order() {
    let study = Study::from_toml(QUICK_TOML, "quick.toml").unwrap();
    let specs = study.trial_specs(Some(3));
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("ds");
    let summary = run_study(&study, &specs, &out, &options(2)).unwrap();
    assert_eq!(summary.manifest.trials.len(), 3);
    assert!(summary.simulated_seconds > 3.0);
    assert!(summary.bytes > 10_000);
    let ds = Dataset::open(&out).unwrap();
    let ids: Vec<&str> = ds.trials().iter().map(|t| t.id.as_str()).collect();
    assert_eq!(ids, ["t0000", "t0001", "t0002"]);
    for (i, spec) in specs.iter().enumerate() {
        let meta = &ds.trials()[i];
        assert_eq!(meta.partners, spec.partners);
        assert_eq!(meta.dyad, spec.dyad);
        assert_eq!(meta.beep_time, spec.beep_time);
        let (rec, truth) = ds.load(i).unwrap();
        assert_eq!(rec.len(), meta.n_samples);
        assert!(truth.is_some());
        assert!(rec.tray.is_some());
    }
    assert_eq!(ds.manifest().seed, Some(2023));
    let text = ds.manifest().study.clone().unwrap();
    let again = Study::from_toml(&text, "manifest").unwrap();
    assert_eq!(again.trial_specs(Some(3)), specs);
}

#[test]
fn a_failing_trial_names_itself_and_leaves_nothing() {
    let study = Study::from_toml(QUICK_TOML, "quick.toml").unwrap();
    let mut specs = study.trial_specs(Some(2));
    specs[1].max_duration = -1.0;
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("ds");
    let e = run_study(&study, &specs, &out, &options(1))
        .unwrap_err()
        .to_string();
    assert!(e.contains("t0001") && e.contains("max_duration"), "{e}");
    assert_eq!(
        std::fs::read_dir(tmp.path()).unwrap().count(),
        0,
        "no partial dataset"
    );
}
