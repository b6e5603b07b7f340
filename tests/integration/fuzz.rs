//! Fuzzing the readers of user input with mutated bytes (proptest): CSV
//! recordings through `import_csv`, a trial of several CSV files
//! (`[[part]]`s) through `import_trial`, study and mapping TOML, dataset
//! manifests through `Dataset::open` + `load`, model files through
//! `ModelFile::from_json` (byte mutations, and value mutations re-sealed
//! with a valid checksum so that they reach the checks for meaning). The
//! property: every input is accepted or refused with an error, never a
//! panic; and a byte-mutated model file is accepted only when it still
//! holds the same model (its checksum covers the payload). Outside the
//! normal suite (ignored); run with
//!
//! ```text
//! FUZZ_CASES=100000 cargo test --test integration fuzz -- --ignored --nocapture
//! ```
//!
//! Each test prints its count of cases, accepted and refused, and the seed
//! (`FUZZ_SEED`, default 2023; each format draws from its own stream of
//! it), so that a run can be repeated case for case.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// Cases per format (`FUZZ_CASES`, default 100 000).
fn cases() -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100_000)
}

/// One byte edit: replace, insert, delete, or truncate at a position.
#[derive(Debug, Clone)]
enum Edit {
    Replace(usize, u8),
    Insert(usize, u8),
    Delete(usize),
    Truncate(usize),
    /// Copies a chunk of the input over another place (a digit of a
    /// number moved, a line repeated).
    Splice(usize, usize, usize),
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    let byte = prop_oneof![
        any::<u8>(),
        prop::sample::select(b"0123456789.-+eE,;:\n\"[]{}= NaninfInf".to_vec()),
    ];
    let edit = prop_oneof![
        4 => (any::<usize>(), byte.clone()).prop_map(|(p, b)| Edit::Replace(p, b)),
        2 => (any::<usize>(), byte).prop_map(|(p, b)| Edit::Insert(p, b)),
        2 => any::<usize>().prop_map(Edit::Delete),
        1 => any::<usize>().prop_map(Edit::Truncate),
        1 => (any::<usize>(), any::<usize>(), 1usize..40).prop_map(|(a, b, n)| Edit::Splice(a, b, n)),
    ];
    prop::collection::vec(edit, 1..6)
}

fn mutate(base: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut v = base.to_vec();
    for e in edits {
        let n = v.len().max(1);
        match *e {
            Edit::Replace(p, b) if !v.is_empty() => v[p % n] = b,
            Edit::Insert(p, b) => v.insert(p % (v.len() + 1), b),
            Edit::Delete(p) if !v.is_empty() => {
                v.remove(p % n);
            }
            Edit::Truncate(p) => v.truncate(p % (v.len() + 1)),
            Edit::Splice(a, b, len) if !v.is_empty() => {
                let a = a % n;
                let chunk: Vec<u8> = v[a..(a + len).min(v.len())].to_vec();
                let b = b % n;
                for (i, c) in chunk.into_iter().enumerate() {
                    if b + i < v.len() {
                        v[b + i] = c;
                    }
                }
            }
            _ => {}
        }
    }
    v
}

/// The run's seed (`FUZZ_SEED`, default 2023).
fn seed() -> u64 {
    std::env::var("FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2023)
}

/// The 32-byte ChaCha seed of format `name`: `seed` and the name's FNV-1a
/// hash, spread by SplitMix64.
fn rng_for(seed: u64, name: &str) -> TestRng {
    let mut x = name.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    }) ^ seed;
    let mut bytes = [0u8; 32];
    for chunk in bytes.chunks_mut(8) {
        x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        chunk.copy_from_slice(&(z ^ (z >> 31)).to_le_bytes());
    }
    TestRng::from_seed(RngAlgorithm::ChaCha, &bytes)
}

/// Runs `check` on `cases()` mutations of `base`; counts accepted inputs.
fn fuzz(name: &str, base: &[u8], check: impl Fn(&[u8]) -> bool) {
    let n = cases();
    let seed = seed();
    let (ok, total) = (AtomicU64::new(0), AtomicU64::new(0));
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: n,
            failure_persistence: None,
            ..Config::default()
        },
        rng_for(seed, name),
    );
    runner
        .run(&edits(), |e| {
            let input = mutate(base, &e);
            total.fetch_add(1, Ordering::Relaxed);
            if check(&input) {
                ok.fetch_add(1, Ordering::Relaxed);
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    eprintln!(
        "fuzz {name} (FUZZ_SEED={seed}): {} cases without a panic ({} accepted, {} refused)",
        total.load(Ordering::Relaxed),
        ok.load(Ordering::Relaxed),
        total.load(Ordering::Relaxed) - ok.load(Ordering::Relaxed)
    );
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
#[ignore = "fuzzing run: FUZZ_CASES=100000 cargo test --test integration fuzz -- --ignored"]
fn fuzz_csv_import() {
    use dataset::import::{import_csv, Mapping};
    let fixtures = root().join("dataset/tests/fixtures");
    let mapping = Mapping::from_file(fixtures.join("mapping.toml")).unwrap();
    let base = std::fs::read(fixtures.join("good_small.csv")).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("good_small.csv");
    fuzz("csv", &base, |input| {
        std::fs::write(&path, input).unwrap();
        import_csv(&mapping, &path, 0).is_ok()
    });
}

/// A trial of several files (`[[part]]`s: the KTH-style rig of
/// `docs/importing.md`, no time column, 120 Hz): each part's CSV mutated
/// with the other two intact, then the mapping's text mutated with the
/// files intact.
#[test]
#[ignore = "fuzzing run: FUZZ_CASES=100000 cargo test --test integration fuzz -- --ignored"]
fn fuzz_multi_file_import() {
    use dataset::import::{import_trial, Mapping, TrialFiles};
    let src = root().join("dataset/tests/fixtures/kth_style");
    let mapping_path = src.join("mapping.toml");
    let mapping = Mapping::from_file(&mapping_path).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let parts = ["ft1", "ft2", "mocap"];
    let files = TrialFiles {
        key: "kth01".into(),
        files: parts
            .iter()
            .map(|p| tmp.path().join(format!("kth01_{p}.csv")))
            .collect(),
    };
    let originals: Vec<Vec<u8>> = parts
        .iter()
        .map(|p| std::fs::read(src.join(format!("kth01_{p}.csv"))).unwrap())
        .collect();
    let restore = || {
        for (f, bytes) in files.files.iter().zip(&originals) {
            std::fs::write(f, bytes).unwrap();
        }
    };
    restore();
    assert!(
        import_trial(&mapping, &files, 0).is_ok(),
        "the fixture imports"
    );
    for (i, part) in parts.iter().enumerate() {
        fuzz(&format!("{part} part csv"), &originals[i], |input| {
            std::fs::write(&files.files[i], input).unwrap();
            import_trial(&mapping, &files, 0).is_ok()
        });
        restore();
    }
    let text = std::fs::read(&mapping_path).unwrap();
    fuzz("[[part]] mapping toml", &text, |input| {
        let text = String::from_utf8_lossy(input);
        match Mapping::from_toml(&text, "fuzz.toml") {
            Ok(m) => import_trial(&m, &files, 0).is_ok(),
            Err(e) => {
                let _ = e.to_string();
                false
            }
        }
    });
}

#[test]
#[ignore = "fuzzing run: FUZZ_CASES=100000 cargo test --test integration fuzz -- --ignored"]
fn fuzz_study_and_mapping_toml() {
    let study = std::fs::read(root().join("scenarios/studies/quick.toml")).unwrap();
    fuzz("study toml", &study, |input| {
        let text = String::from_utf8_lossy(input);
        match scenarios::Study::from_toml(&text, "fuzz.toml") {
            Ok(s) => {
                let _ = s.trial_specs(Some(1));
                let _ = s.to_toml();
                true
            }
            Err(e) => {
                let _ = e.to_string();
                false
            }
        }
    });
    let fixtures = root().join("dataset/tests/fixtures");
    let mapping = std::fs::read(fixtures.join("mapping.toml")).unwrap();
    fuzz("mapping toml", &mapping, |input| {
        let text = String::from_utf8_lossy(input);
        dataset::import::Mapping::from_toml(&text, "fuzz.toml").is_ok()
    });
}

/// The first `n` trials of the quick study, simulated into `dir`.
fn small_dataset(dir: &Path, n: usize) {
    let study = scenarios::Study::from_toml(
        &std::fs::read_to_string(root().join("scenarios/studies/quick.toml")).unwrap(),
        "quick.toml",
    )
    .unwrap();
    let specs = study.trial_specs(Some(n));
    let options = scenarios::RunOptions {
        jobs: 1,
        force: false,
        progress: false,
    };
    scenarios::run_study(&study, &specs, dir, &options).unwrap();
}

#[test]
#[ignore = "fuzzing run: FUZZ_CASES=100000 cargo test --test integration fuzz -- --ignored"]
fn fuzz_dataset_manifest() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("ds");
    small_dataset(&dir, 2);
    let mpath = dir.join("manifest.json");
    let base = std::fs::read(&mpath).unwrap();
    fuzz("manifest", &base, |input| {
        std::fs::write(&mpath, input).unwrap();
        match dataset::Dataset::open(&dir) {
            Ok(ds) => (0..ds.len()).all(|i| ds.load(i).is_ok()),
            Err(_) => false,
        }
    });
}

#[test]
#[ignore = "fuzzing run: FUZZ_CASES=100000 cargo test --test integration fuzz -- --ignored"]
fn fuzz_model_file() {
    use recognizer::pipeline::{train, PipelineParams};
    use recognizer::{ModelFile, Trial};
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("ds");
    small_dataset(&dir, 12);
    let ds = dataset::Dataset::open(&dir).unwrap();
    let trials: Vec<Trial> = (0..ds.len())
        .map(|i| {
            let (recording, truth) = ds.load(i).unwrap();
            Trial {
                meta: ds.trials()[i].clone(),
                recording,
                truth,
            }
        })
        .collect();
    let mp = recognizer::classifiers::ModelParams {
        adaboost: recognizer::classifiers::adaboost::AdaBoostParams::default().n_rounds(5),
        ..Default::default()
    };
    let (pipe, _) = train(&trials, &PipelineParams::default(), 1, |ts, rng| {
        Ok(recognizer::classifiers::fit(
            recognizer::classifiers::ModelKind::Adaboost,
            &mp,
            ts,
            rng,
        )?)
    })
    .unwrap();
    let path = tmp.path().join("m.json");
    ModelFile::new(pipe, mp).save(&path).unwrap();
    let base = std::fs::read(&path).unwrap();
    let check = |text: &str| match ModelFile::from_json(text, &path) {
        Ok(m) => m.pipeline.predict_stream(&trials[0].recording).is_ok(),
        Err(_) => false,
    };
    // A byte mutation the checksum lets through must leave the model as it
    // was (white space, a number spelled another way): accepted means the
    // same payload, never a changed model.
    let original = serde_json::to_value(ModelFile::load(&path).unwrap()).unwrap();
    fuzz("model bytes", &base, |input| {
        let Ok(m) = ModelFile::from_json(&String::from_utf8_lossy(input), &path) else {
            return false;
        };
        assert!(
            serde_json::to_value(&m).unwrap() == original,
            "a mutated model file was accepted with another payload"
        );
        m.pipeline.predict_stream(&trials[0].recording).is_ok()
    });
    // Mutations of the payload with a valid checksum: the checks for meaning.
    fuzz("model sealed", &base, |input| {
        let Ok(mut v) = serde_json::from_slice::<serde_json::Value>(input) else {
            return false;
        };
        ModelFile::seal(&mut v).unwrap();
        check(&v.to_string())
    });
}
