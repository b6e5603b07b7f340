//! `comanip simulate --shard I/N` and `comanip merge`: four shards run as
//! separate processes merge into a dataset equal, byte for byte (manifest and
//! every trial file), to the unsharded run; each shard is a dataset of its
//! own; bad shard specs and incomplete or mixed merges are refused with a
//! clear message and leave nothing behind.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use super::common::{comanip, failed, names, run, succeeded, QUICK};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `comanip simulate --study QUICK` with `args`, into `out`.
fn simulate_quick(args: &[&str], out: &Path) -> Output {
    let mut all = vec!["simulate", "--study", QUICK];
    all.extend(args);
    all.extend(["--out", s(out)]);
    run(&all)
}

/// Every file under `dir`, as (relative path, bytes), sorted.
fn tree(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(PathBuf, Vec<u8>)>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let bytes = std::fs::read(&p).unwrap();
                out.push((p.strip_prefix(root).unwrap().to_path_buf(), bytes));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

#[test]
fn four_shards_in_separate_processes_merge_to_the_unsharded_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let full = tmp.path().join("full");
    succeeded(&simulate_quick(&["--trials", "10", "--jobs", "2"], &full));
    // Four processes at once, as four array tasks would run.
    let study_dir = tmp.path().join("study");
    let children: Vec<_> = (0..4)
        .map(|i| {
            comanip()
                .args([
                    "simulate", "--study", QUICK, "--trials", "10", "--jobs", "1",
                ])
                .arg("--shard")
                .arg(format!("{i}/4"))
                .arg("--out")
                .arg(study_dir.join(format!("shard-{i}")))
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for (i, c) in children.into_iter().enumerate() {
        let out = succeeded(&c.wait_with_output().unwrap());
        assert!(out.contains(&format!("simulated shard {i}/4")), "{out}");
    }
    // Each shard is a dataset of its own block (10 trials in 4: 2, 3, 2, 3).
    let blocks = [0..2, 2..5, 5..7, 7..10];
    for (i, block) in blocks.iter().enumerate() {
        let dir = study_dir.join(format!("shard-{i}"));
        let ds = dataset::Dataset::open(&dir).unwrap();
        let idx: Vec<usize> = ds.trials().iter().map(|t| t.index).collect();
        assert_eq!(idx, block.clone().collect::<Vec<_>>());
        ds.load(0).unwrap();
        let info: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("shard.json")).unwrap()).unwrap();
        assert_eq!(info["shard"], i);
        assert_eq!(info["shards"], 4);
        assert_eq!(info["run_trials"], 10);
    }
    // One glob over the shard folders is the whole run's trial files.
    let full_tree = tree(&full);
    let mut globbed: Vec<(String, Vec<u8>)> = Vec::new();
    for i in 0..4 {
        let t = study_dir.join(format!("shard-{i}/trials"));
        for n in names(&t) {
            globbed.push((n.clone(), std::fs::read(t.join(&n)).unwrap()));
        }
    }
    globbed.sort();
    let full_trials: Vec<(String, Vec<u8>)> = full_tree
        .iter()
        .filter(|(p, _)| p.starts_with("trials"))
        .map(|(p, b)| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                b.clone(),
            )
        })
        .collect();
    assert_eq!(globbed.len(), 10);
    assert!(
        globbed == full_trials,
        "the shards' trial files differ from the unsharded run's"
    );

    // Merge, shards given out of order.
    let merged = tmp.path().join("merged");
    let order = [3, 1, 0, 2].map(|i| study_dir.join(format!("shard-{i}")));
    let mut args = vec!["merge", "--out", s(&merged)];
    args.extend(order.iter().map(|p| s(p)));
    let out = succeeded(&run(&args));
    assert!(out.contains("merged 4 shards (10 trials)"), "{out}");
    let merged_tree = tree(&merged);
    assert_eq!(
        merged_tree.iter().map(|f| &f.0).collect::<Vec<_>>(),
        full_tree.iter().map(|f| &f.0).collect::<Vec<_>>(),
        "the merged dataset has other files than the unsharded one"
    );
    for (m, f) in merged_tree.iter().zip(&full_tree) {
        assert!(
            m.1 == f.1,
            "{} differs between merged and unsharded",
            m.0.display()
        );
    }
    assert_eq!(names(tmp.path()), ["full", "merged", "study"]);
    // A second merge onto the dataset needs --force, and gives the same bytes.
    let again = failed(&run(&args));
    assert!(again.contains("--force"), "{again}");
    args.insert(1, "--force");
    succeeded(&run(&args));
    assert!(tree(&merged) == full_tree);
}

#[test]
fn bad_shard_specs_and_incomplete_or_mixed_merges_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("x");
    // The refusal of shard `spec` of a run of 3 trials.
    let refused = |spec: &str| failed(&simulate_quick(&["--trials", "3", "--shard", spec], &out));
    for (spec, expect) in [
        (
            "4/4",
            "there is no shard 4 of 4: shards are numbered from 0 to 3",
        ),
        ("1/0", "N = 0"),
        ("two/4", "I `two` is not a whole number"),
        ("1", "expected I/N"),
    ] {
        let e = refused(spec);
        assert!(e.contains("--shard") && e.contains(expect), "{spec}: {e}");
    }
    let e = refused("0/5");
    assert!(e.contains("5 shards for a run of 3 trials"), "{e}");
    assert!(!out.exists());

    // Two runs of 2 trials in 2 shards, with different seeds.
    let shard = |seed: &str, i: usize| {
        let dir = tmp.path().join(format!("s{seed}-{i}"));
        let spec = format!("{i}/2");
        let args = [
            "--trials", "2", "--seed", seed, "--jobs", "1", "--shard", &spec,
        ];
        succeeded(&simulate_quick(&args, &dir));
        dir
    };
    let (a0, a1, b1) = (shard("1", 0), shard("1", 1), shard("2", 1));
    let merge = |dirs: &[&Path]| {
        let mut args = vec!["merge", "--out", s(&out)];
        args.extend(dirs.iter().map(|d| s(d)));
        failed(&run(&args))
    };
    let e = merge(&[&a0]);
    assert!(e.contains("1 of 2 shards given; missing shard 1"), "{e}");
    let e = merge(&[&a0, &a0, &a1]);
    assert!(e.contains("shard 0/2 given twice"), "{e}");
    let e = merge(&[&a0, &b1]);
    assert!(e.contains("field `seed` is `2`, but `1`"), "{e}");
    // A manifest edited by hand (re-indented) cannot be merged byte-exactly.
    let edited = tmp.path().join("edited");
    std::fs::create_dir_all(edited.join("trials")).unwrap();
    for n in names(&a1.join("trials")) {
        std::fs::copy(a1.join("trials").join(&n), edited.join("trials").join(&n)).unwrap();
    }
    std::fs::copy(a1.join("shard.json"), edited.join("shard.json")).unwrap();
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a1.join("manifest.json")).unwrap()).unwrap();
    std::fs::write(
        edited.join("manifest.json"),
        serde_json::to_string(&m).unwrap(),
    )
    .unwrap();
    let e = merge(&[&a0, &edited]);
    assert!(e.contains("not as comanip writes a manifest"), "{e}");
    // A plain dataset is not a shard.
    std::fs::remove_file(edited.join("shard.json")).unwrap();
    let e = merge(&[&a0, &edited]);
    assert!(
        e.contains("shard.json: missing") && e.contains("is not a shard"),
        "{e}"
    );
    // The output may not be one of the shards.
    let e = failed(&run(&["merge", "--force", "--out", s(&a0), s(&a0), s(&a1)]));
    assert!(e.contains("must lie outside every shard folder"), "{e}");
    let e = failed(&run(&["merge", "--out", s(&out)]));
    assert!(e.contains("SHARD"), "{e}");
    assert!(!out.exists(), "a refused merge left {}", out.display());
    assert!(
        names(tmp.path()).iter().all(|n| !n.contains(".tmp-")),
        "{:?}",
        names(tmp.path())
    );
}

/// `deploy/run-shard.sh` as each engine starts it: shard 0 as a Slurm array
/// task (SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT), shard 1 as a
/// Kubernetes Indexed Job pod (JOB_COMPLETION_INDEX, SHARDS); a requeued task
/// leaves its complete shard alone; `deploy/slurm/merge.sbatch` merges them
/// into the unsharded run's bytes.
#[test]
fn the_cluster_scripts_take_the_shard_from_each_engines_variables() {
    let tmp = tempfile::tempdir().unwrap();
    let root = env!("CARGO_MANIFEST_DIR");
    let shards = tmp.path().join("shards");
    let script = |engine: &[(&str, &str)], script: &str| {
        let mut c = Command::new("bash");
        c.arg(format!("{root}/deploy/{script}"));
        for (k, _) in std::env::vars() {
            if k.starts_with("SLURM_") || k == "JOB_COMPLETION_INDEX" || k == "SHARDS" {
                c.env_remove(k);
            }
        }
        c.env("COMANIP", env!("CARGO_BIN_EXE_comanip"))
            .env("OUT", &shards)
            .env("STUDY", QUICK)
            .env("TRIALS", "4")
            .env("JOBS", "1")
            .envs(engine.iter().copied());
        c.output().unwrap()
    };
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "0"),
        ("SLURM_ARRAY_TASK_COUNT", "2"),
    ];
    let out = succeeded(&script(&slurm, "run-shard.sh"));
    assert!(out.contains("simulated shard 0/2"), "{out}");
    let k8s = [("JOB_COMPLETION_INDEX", "1"), ("SHARDS", "2")];
    let out = succeeded(&script(&k8s, "run-shard.sh"));
    assert!(out.contains("simulated shard 1/2"), "{out}");
    let again = succeeded(&script(&slurm, "run-shard.sh"));
    assert!(again.contains("already complete"), "{again}");
    let e = script(&[], "run-shard.sh");
    assert!(!e.status.success());
    assert!(String::from_utf8_lossy(&e.stderr).contains("no shard index"));

    let merged = tmp.path().join("merged");
    let o = Command::new("bash")
        .arg(format!("{root}/deploy/slurm/merge.sbatch"))
        .env("COMANIP", env!("CARGO_BIN_EXE_comanip"))
        .env("OUT", &shards)
        .env("DATASET", &merged)
        .output()
        .unwrap();
    assert!(succeeded(&o).contains("merged 2 shards (4 trials)"));
    let full = tmp.path().join("full");
    succeeded(&simulate_quick(&["--trials", "4"], &full));
    assert!(tree(&merged) == tree(&full), "merged != unsharded");
}
