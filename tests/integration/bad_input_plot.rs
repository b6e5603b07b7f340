//! `plot-trial` refuses a missing dataset, an unknown trial id and a bad
//! output name with a clear error, and writes nothing.

use super::common::{comanip, simulate_default, stderr};

fn plot(data: &std::path::Path, trial: &str, out: &std::path::Path) -> (bool, String) {
    let o = comanip()
        .args(["plot-trial", "--data"])
        .arg(data)
        .args(["--trial", trial, "--out"])
        .arg(out)
        .output()
        .unwrap();
    (o.status.success(), stderr(&o))
}

#[test]
fn missing_dataset() {
    let tmp = tempfile::tempdir().unwrap();
    let (ok, e) = plot(&tmp.path().join("nope"), "t0000", &tmp.path().join("p.png"));
    assert!(!ok);
    assert!(e.contains("nope") && e.contains("no such dataset"), "{e}");
    // A folder that is not a dataset.
    let (ok, e) = plot(tmp.path(), "t0000", &tmp.path().join("p.png"));
    assert!(!ok);
    assert!(e.contains("manifest.json"), "{e}");
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
}

#[test]
fn unknown_trial_and_bad_output() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("d");
    simulate_default(1, &data);
    let (ok, e) = plot(&data, "t9999", &tmp.path().join("p.png"));
    assert!(!ok);
    assert!(
        e.contains("t9999") && e.contains("t0000"),
        "names the id and the known ones: {e}"
    );
    let (ok, e) = plot(&data, "#3", &tmp.path().join("p.png"));
    assert!(!ok && e.contains("#3"), "{e}");
    let (ok, e) = plot(&data, "t0000", &tmp.path().join("p.jpg"));
    assert!(!ok && e.contains(".png or .svg"), "{e}");
    let (ok, e) = plot(&data, "t0000", &tmp.path().join("no/such/dir/p.png"));
    assert!(!ok && e.contains("does not exist"), "{e}");
    let left: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, ["d"]);
}
