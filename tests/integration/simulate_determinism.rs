//! `comanip simulate` is deterministic: the same seed gives byte-identical
//! datasets with 1 or 2 threads, and `--trials N` gives the first N trials of
//! the longer run, byte for byte.

use super::common::{comanip, QUICK};
use std::path::Path;

fn simulate(out: &Path, trials: usize, jobs: usize) {
    let o = comanip()
        .args(["simulate", "--study", QUICK, "--trials"])
        .arg(trials.to_string())
        .arg("--jobs")
        .arg(jobs.to_string())
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains(&format!("simulated {trials} trials")),
        "{stdout}"
    );
    assert!(
        stdout.contains("real-time factor") && stdout.contains("on disk"),
        "{stdout}"
    );
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = vec![(
        "manifest.json".to_string(),
        std::fs::read(dir.join("manifest.json")).unwrap(),
    )];
    let mut names: Vec<_> = std::fs::read_dir(dir.join("trials"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    for n in names {
        let bytes = std::fs::read(dir.join("trials").join(&n)).unwrap();
        out.push((n, bytes));
    }
    out
}

#[test]
fn same_seed_same_bytes_for_any_thread_count_and_subset() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        tmp.path().join("a"),
        tmp.path().join("b"),
        tmp.path().join("c"),
    );
    simulate(&a, 4, 1);
    simulate(&b, 4, 2);
    simulate(&c, 2, 2);
    let (fa, fb, fc) = (files(&a), files(&b), files(&c));
    assert_eq!(fa.len(), 5);
    for (x, y) in fa.iter().zip(&fb) {
        assert_eq!(x.0, y.0);
        assert!(x.1 == y.1, "{} differs between --jobs 1 and --jobs 2", x.0);
    }
    // The first two trials of the 4-trial run, byte for byte.
    assert_eq!(fc.len(), 3);
    for (x, y) in fc[1..].iter().zip(&fa[1..3]) {
        assert_eq!(x.0, y.0);
        assert!(
            x.1 == y.1,
            "{} differs between --trials 2 and --trials 4",
            x.0
        );
    }
    let ma: serde_json::Value = serde_json::from_slice(&fa[0].1).unwrap();
    let mc: serde_json::Value = serde_json::from_slice(&fc[0].1).unwrap();
    assert_eq!(ma["trials"][0], mc["trials"][0]);
    assert_eq!(ma["trials"][1], mc["trials"][1]);
    assert_eq!(ma["seed"], 2023);
    assert_eq!(ma["format_version"], 1);
    assert_eq!(ma["source"], "simulate");
    // Nothing but the datasets is left in the folder.
    let mut left: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    left.sort();
    assert_eq!(left, ["a", "b", "c"]);
}
