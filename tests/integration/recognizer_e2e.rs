//! End to end with the built binary: simulate a small study, train AdaBoost
//! (feature set 1, window 60, LDA), evaluate on the held-out interactions,
//! and export features. AdaBoost must beat chance (1/3 for three goals) by a
//! wide margin.

use super::common::{comanip, ok as run, stderr, with_stdin};

#[test]
fn simulate_train_evaluate_beats_chance() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let model = dir.path().join("model.json");
    let json = dir.path().join("metrics.json");
    let csv = dir.path().join("features.csv");
    let (d, m, j, c) = (
        data.to_str().unwrap(),
        model.to_str().unwrap(),
        json.to_str().unwrap(),
        csv.to_str().unwrap(),
    );
    run(&["simulate", "--trials", "120", "--seed", "3", "--out", d]);
    let trained = run(&[
        "train", "--data", d, "--model", "adaboost", "--seed", "1", "--out", m,
    ]);
    assert!(
        !trained.contains("tuning"),
        "AdaBoost does not tune: {trained}"
    );
    let table = run(&["evaluate", "--data", d, "--model", m, "--json", j]);
    assert!(table.contains("macro-F1"), "{table}");
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let f1 = metrics["macro_f1_goals"].as_f64().unwrap();
    assert!(
        f1 > 0.55,
        "macro-F1 of the goals {f1} is not far above chance (0.33)\n{table}"
    );
    for key in [
        "per_class",
        "confusion",
        "transition_rate",
        "negotiated_goal",
        "delay_s",
    ] {
        assert!(metrics.get(key).is_some(), "missing key {key}");
    }
    // Idle is one of four classes; its F1 on the default study is ~0.79
    // (docs/calibration.md: the lift and grip build-up fall in the idle
    // phase).
    assert!(
        metrics["per_class"]["idle"]["f1"].as_f64().unwrap() > 0.6,
        "{table}"
    );

    // The same model refuses a 5-goal layout's data and bad streams.
    let stream = |goals: Option<&str>, input: &str| {
        let mut cmd = comanip();
        cmd.args(["stream", "--model", m]);
        if let Some(g) = goals {
            cmd.args(["--goals", g]);
        }
        let o = with_stdin(&mut cmd, input);
        (o.status.success(), stderr(&o))
    };
    let header = dataset::column_names(false, false).join(",");
    let row = |t: f64| {
        let mut v = vec![t.to_string()];
        v.extend(std::iter::repeat_n("0.5".to_string(), 18));
        v.join(",")
    };
    let input = format!("{header}\n{}\n{}\n{}\n", row(0.0), row(0.005), row(0.001));
    let (ok, err) = stream(None, &input);
    assert!(
        !ok && err.contains("line 4") && err.contains("increase"),
        "{err}"
    );
    let (ok, err) = stream(Some("1,2;NaN,0;1,-2"), &input);
    assert!(
        !ok && err.contains("--goals") && err.contains("finite"),
        "{err}"
    );

    run(&["features", "--data", d, "--window", "40", "--out", c]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("trial,participant,split,label,fs1.v_x.d0.min"),
        "{header}"
    );
    assert_eq!(header.split(',').count(), 4 + 192);
    let rows: Vec<&str> = lines.collect();
    assert!(rows.iter().any(|r| r.split(',').nth(2) == Some("test")));
    assert!(rows.iter().any(|r| r.split(',').nth(3) == Some("idle")));

    // `train` says what the SVM's tuning chose, and when it kept the default:
    // a search whose candidates are the default and a far too narrow kernel.
    for (scales, says) in [
        ("[1.0]", "svm: tuning kept the default"),
        ("[0.01]", "svm: tuning chose kernel scale"),
    ] {
        let params = dir.path().join("svm.toml");
        std::fs::write(
            &params,
            format!("[svm]\ntuning = {{ grid = {{ scales = {scales}, cs = [1.0] }} }}\n"),
        )
        .unwrap();
        let svm = dir.path().join("svm.json");
        let out = run(&[
            "train",
            "--data",
            d,
            "--model",
            "svm",
            "--params",
            params.to_str().unwrap(),
            "--out",
            svm.to_str().unwrap(),
        ]);
        assert!(out.contains(says), "{scales}: {out}");
    }
}
