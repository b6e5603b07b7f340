//! A study with five goals runs end to end and its dataset carries the five
//! goals and labels up to g5.

use super::common::comanip;
use dataset::Dataset;

const FIVE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenarios/studies/five_goals.toml"
);

#[test]
fn five_goal_study_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("five");
    let o = comanip()
        .args([
            "simulate", "--study", FIVE, "--trials", "2", "--jobs", "2", "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ds = Dataset::open(&out).unwrap();
    assert_eq!(ds.len(), 2);
    for (i, meta) in ds.trials().iter().enumerate() {
        assert_eq!(meta.goals.len(), 5);
        let (rec, truth) = ds.load(i).unwrap();
        assert_eq!(rec.n_goals(), 5);
        assert_eq!(rec.sample_rate_hz, 200.0);
        let truth = truth.expect("simulated data has truth");
        assert!(truth.intent.iter().flatten().all(|l| l.0 <= 5));
        for p in &meta.partners {
            assert!(p.goal.is_none_or(|g| (1..=5).contains(&g)));
        }
    }
    let study = ds.manifest().study.as_deref().unwrap();
    assert!(study.contains("five_goals"), "{study}");
}
