//! A batch import writes a dataset that loads back through `Dataset::open`
//! with the same values; a batch with bad files writes nothing and lists
//! every bad file, unless `skip_bad`.

use std::path::{Path, PathBuf};

use dataset::import::{import_csv, import_to_dataset, ImportOptions, Mapping};
use dataset::Dataset;
use dataset::Error;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// A longer good trial: the small fixture's pattern over 600 rows at 1 kHz.
fn long_trial(dir: &Path, name: &str, phase: f64) -> PathBuf {
    let mut s = String::from("time_ms,F1x,F1y,F1z,H1x,H1y,H1z,F2x,F2y,F2z,H2x,H2y,H2z,beep\n");
    for i in 0..600 {
        let t = i as f64 / 1000.0;
        let w = (2.0 * std::f64::consts::PI * 3.0 * t + phase).sin();
        s.push_str(&format!(
            "{},{:.4},-0.5,10.3,{:.4},-300,800,{:.4},0.5,10.3,{:.4},300,800,{}\n",
            500 + i,
            4.0 * w,
            100.0 + 400.0 * t,
            -4.0 * w,
            100.0 + 400.0 * t,
            u8::from(i >= 150)
        ));
    }
    let p = dir.join(name);
    std::fs::write(&p, s).unwrap();
    p
}

#[test]
fn imported_dataset_loads_back_with_the_same_values() {
    let dir = tempfile::tempdir().unwrap();
    let mapping = Mapping::from_file(fixture("mapping.toml")).unwrap();
    let files = vec![
        long_trial(dir.path(), "d01_t000.csv", 0.0),
        long_trial(dir.path(), "d01_t001.csv", 1.0),
    ];
    let out = dir.path().join("data");
    let summary = import_to_dataset(&mapping, &files, &out, ImportOptions::default()).unwrap();
    assert_eq!(summary.manifest.trials.len(), 2);
    assert!(summary.report.failures.is_empty());

    let ds = Dataset::open(&out).unwrap();
    let m = ds.manifest();
    assert_eq!(m.source, "import");
    assert_eq!(m.study.as_deref(), Some(mapping.text.as_str()));
    assert_eq!(m.sample_rate_hz, 200.0);
    assert_eq!(m.seed, None);
    for (i, f) in files.iter().enumerate() {
        let direct = import_csv(&mapping, f, i).unwrap();
        assert_eq!(ds.trials()[i], direct.meta);
        let (rec, truth) = ds.load(i).unwrap();
        assert!(truth.is_none());
        assert_eq!(
            rec, direct.recording,
            "trial {i} differs after the round trip"
        );
        assert_eq!(rec.len(), 120);
        assert!((rec.beep_time - 0.15).abs() < 1e-12);
    }
}

#[test]
fn bad_files_write_nothing_and_are_all_listed() {
    let dir = tempfile::tempdir().unwrap();
    let mapping = Mapping::from_file(fixture("mapping.toml")).unwrap();
    let files = vec![
        long_trial(dir.path(), "good.csv", 0.0),
        fixture("not_finite.csv"),
        fixture("missing_column.csv"),
    ];
    let out = dir.path().join("data");
    match import_to_dataset(&mapping, &files, &out, ImportOptions::default()) {
        Err(Error::Batch { total, failures }) => {
            assert_eq!(total, 3);
            assert_eq!(failures.len(), 2, "{failures:?}");
            assert!(failures[0].contains("not_finite.csv") && failures[0].contains("line 6"));
            assert!(failures[1].contains("missing_column.csv") && failures[1].contains("`H2z`"));
        }
        other => panic!("expected a batch error, got {other:?}"),
    }
    assert!(!out.exists(), "nothing may be written");
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("data"))
        .collect();
    assert!(
        leftovers.is_empty(),
        "temporary folders left: {leftovers:?}"
    );

    // --skip-bad: the good one is written, the bad ones listed.
    let opts = ImportOptions {
        skip_bad: true,
        ..ImportOptions::default()
    };
    let s = import_to_dataset(&mapping, &files, &out, opts).unwrap();
    assert_eq!(s.report.imported, ["good"]);
    assert_eq!(s.report.failures.len(), 2);
    let ds = Dataset::open(&out).unwrap();
    assert_eq!(ds.len(), 1);
    assert_eq!(ds.trials()[0].id, "good");

    // an existing dataset is kept without --force
    let e = import_to_dataset(&mapping, &files[..1], &out, ImportOptions::default()).unwrap_err();
    assert!(e.to_string().contains(&out.display().to_string()), "{e}");
}

#[test]
fn duplicate_stems_and_unusable_names_are_bad_trials() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("again");
    std::fs::create_dir(&sub).unwrap();
    let mapping = Mapping::from_file(fixture("mapping.toml")).unwrap();
    let files = vec![
        long_trial(dir.path(), "t1.csv", 0.0),
        long_trial(&sub, "t1.csv", 0.5),
        long_trial(dir.path(), "bad name.csv", 0.0),
    ];
    match import_to_dataset(
        &mapping,
        &files,
        &dir.path().join("o"),
        ImportOptions::default(),
    ) {
        Err(Error::Batch { failures, .. }) => {
            assert_eq!(failures.len(), 2, "{failures:?}");
            assert!(failures[0].contains("already used"));
            assert!(failures[1].contains("bad name") && failures[1].contains("rename"));
        }
        other => panic!("{other:?}"),
    }
}
