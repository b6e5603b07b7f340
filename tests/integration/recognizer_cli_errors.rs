//! Bad input to the recognizer commands gets a clear error and a non-zero
//! exit code, never a panic: missing dataset, damaged or foreign model file,
//! unknown feature set, window < 2, bad --reduce, unknown model.

fn comanip(args: &[&str]) -> (bool, String) {
    let out = super::common::comanip()
        .args(args)
        .output()
        .expect("run comanip");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    (out.status.success(), stderr)
}

fn train_args<'a>(data: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["train", "--data", data, "--model", "adaboost", "--out", out];
    v.extend_from_slice(extra);
    v
}

#[test]
fn missing_dataset_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.json");
    let (ok, err) = comanip(&train_args(
        "/nonexistent/dataset",
        out.to_str().unwrap(),
        &[],
    ));
    assert!(!ok);
    assert!(err.contains("/nonexistent/dataset"), "{err}");
    assert!(!out.exists());
}

#[test]
fn bad_training_options_are_refused_before_loading() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.json");
    let o = out.to_str().unwrap();
    for (extra, expect) in [
        (&["--feature-set", "4"][..], "feature set"),
        (&["--window", "1"][..], "window"),
        (&["--reduce", "pca:x"][..], "reduce"),
        (&["--reduce", "ica:3"][..], "reduce"),
        (&["--labels", "oracle"][..], "label"),
    ] {
        let (ok, err) = comanip(&train_args("/nonexistent/dataset", o, extra));
        assert!(!ok, "{extra:?}");
        assert!(err.contains(expect), "{extra:?}: {err}");
    }
    let (ok, err) = comanip(&["train", "--data", "x", "--model", "knn", "--out", o]);
    assert!(!ok && err.contains("unknown model"), "{err}");
}

#[test]
fn damaged_or_foreign_model_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.json");
    let ms = m.to_str().unwrap();
    std::fs::write(&m, "{\"format_version\": 1, \"comanip_ver").unwrap();
    let (ok, err) = comanip(&["evaluate", "--data", "/nonexistent", "--model", ms]);
    assert!(!ok && err.contains("damaged"), "{err}");
    std::fs::write(
        &m,
        "{\"format_version\": 7, \"comanip_version\": \"0.1.0\"}",
    )
    .unwrap();
    let (ok, err) = comanip(&["evaluate", "--data", "/nonexistent", "--model", ms]);
    assert!(!ok && err.contains("format version 7"), "{err}");
    std::fs::write(
        &m,
        "{\"format_version\": 2, \"comanip_version\": \"9.9.9\"}",
    )
    .unwrap();
    let (ok, err) = comanip(&["stream", "--model", ms]);
    assert!(!ok && err.contains("9.9.9"), "{err}");
    let (ok, err) = comanip(&["stream", "--model", "/nonexistent/model.json"]);
    assert!(!ok && err.contains("/nonexistent/model.json"), "{err}");
}
