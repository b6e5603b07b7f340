//! `comanip train` says on stderr how far the hyper-parameter tuning has got
//! (the SVM's and the MLP's cross-validated Bayesian optimisation can take
//! minutes); stdout and the model file are what they were without it.

use super::common::{comanip, simulate_default, stderr, succeeded};

#[test]
fn train_reports_tuning_progress_on_stderr_and_writes_the_same_model() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    simulate_default(30, &data);
    // a short search: four evaluations for the goal recognizer and four for
    // the intent-strength recognizer
    let params = dir.path().join("svm.toml");
    std::fs::write(
        &params,
        "[svm]\ntuning = { bayes = { n_evals = 4, scale_lo = 0.25, scale_hi = 4.0, \
         c_lo = 0.1, c_hi = 100.0 } }\n",
    )
    .unwrap();
    let model = dir.path().join("model.json");
    let train = || {
        let o = comanip()
            .args(["train", "--model", "svm", "--seed", "2", "--data"])
            .arg(&data)
            .arg("--params")
            .arg(&params)
            .arg("--out")
            .arg(&model)
            .output()
            .unwrap();
        let out = succeeded(&o);
        (out, stderr(&o), std::fs::read(&model).unwrap())
    };
    let (out, err, bytes) = train();
    for line in [
        "[train ",
        "] 30 interactions from ",
        "] fitting svm on ",
        "] tuning svm: cross-validated evaluations: 1/4",
        "] tuning svm: cross-validated evaluations: 4/4",
        "] fitting the svm intent-strength recognizer on ",
        "] tuning the svm intent-strength recognizer: 4/4",
        "] done",
    ] {
        assert!(err.contains(line), "no `{line}` on stderr:\n{err}");
    }
    // stdout is the summary alone, as before
    assert!(!out.contains("[train"), "{out}");
    assert!(out.starts_with("trained svm on "), "{out}");
    assert!(out.contains("svm: tuning "), "{out}");
    // the same run again: the same stdout and the same model bytes (the
    // progress callback takes nothing from the search's random numbers)
    let (out2, _, bytes2) = train();
    assert_eq!(out, out2);
    assert!(bytes == bytes2, "the model file changed between two runs");
}
