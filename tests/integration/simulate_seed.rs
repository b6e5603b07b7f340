//! `--seed` overrides the study seed and is recorded in the manifest; the
//! study text the manifest records reproduces the dataset.

use super::common::{comanip, QUICK};
use std::path::Path;

fn simulate(study: &Path, extra: &[&str], out: &Path) {
    let o = comanip()
        .arg("simulate")
        .arg("--study")
        .arg(study)
        .args(["--trials", "1", "--jobs", "1"])
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn seed_override_is_recorded_and_the_recorded_study_reproduces() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        tmp.path().join("a"),
        tmp.path().join("b"),
        tmp.path().join("c"),
    );
    simulate(Path::new(QUICK), &[], &a);
    simulate(
        Path::new(QUICK),
        &["--seed", "77", "--set", "noise.mocap_sigma=1e-4"],
        &b,
    );
    let ma: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("manifest.json")).unwrap()).unwrap();
    let mb: serde_json::Value =
        serde_json::from_slice(&std::fs::read(b.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(ma["seed"], 2023);
    assert_eq!(mb["seed"], 77);
    let pa = std::fs::read(a.join("trials/t0000.parquet")).unwrap();
    let pb = std::fs::read(b.join("trials/t0000.parquet")).unwrap();
    assert_ne!(pa, pb, "another seed gives another trial");

    // The manifest's study text, used as a study file, gives the same bytes.
    let study_b = tmp.path().join("study_b.toml");
    std::fs::write(&study_b, mb["study"].as_str().unwrap()).unwrap();
    assert!(mb["study"]
        .as_str()
        .unwrap()
        .contains("mocap_sigma = 0.0001"));
    simulate(&study_b, &[], &c);
    let pc = std::fs::read(c.join("trials/t0000.parquet")).unwrap();
    assert!(pb == pc, "the recorded study reproduces the trial");
    assert_eq!(
        std::fs::read(b.join("manifest.json")).unwrap(),
        std::fs::read(c.join("manifest.json")).unwrap()
    );
}
