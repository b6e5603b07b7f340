//! With the built binary: a recording imported from CSV takes the same
//! path as the simulator's, one trial can be scored, and any recognizer's
//! predictions are scored like comanip's own.
//!
//! 1. **One mocap filter.** A simulated trial exported to CSV (time,
//!    forces, mocap positions; no velocities) and imported at the same
//!    rate gets the very velocities the simulator wrote, bit for bit: both
//!    derive them with `recording::filter::mocap_velocity`. And the
//!    simulated `t` is exactly `k / rate`.
//! 2. **One trial.** `evaluate --split none` and `features --split none`
//!    score and export that single imported trial; without `--split none`
//!    the refusal says to use it.
//! 3. **Any recognizer.** The model's own per-sample predictions, written
//!    as `trial,t,partner,label` rows at each change, scored by `comanip
//!    score` give the signal-level metrics of `comanip evaluate` exactly and
//!    its window-level F1 (window features recomputed on the stream).

use std::fmt::Write as _;
use std::path::Path;

use dataset::Dataset;

use super::common::{ok, run};

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Writes trial `i` of `ds` as a lab's CSV (no velocity columns) and the
/// mapping that imports it with the trial's own metadata.
fn export_trial(ds: &Dataset, i: usize, dir: &Path) -> (String, String) {
    let m = &ds.trials()[i];
    let (rec, _) = ds.load(i).unwrap();
    let mut csv = String::from("t,f1x,f1y,f1z,p1x,p1y,p1z,f2x,f2y,f2z,p2x,p2y,p2z\n");
    for j in 0..rec.len() {
        let _ = write!(csv, "{}", rec.time[j]);
        for h in &rec.handles {
            for v in h.force[j].iter().chain(&h.position[j]) {
                let _ = write!(csv, ",{v}");
            }
        }
        csv.push('\n');
    }
    let path = dir.join(format!("{}.csv", m.id));
    std::fs::write(&path, csv).unwrap();
    let mut toml = String::from(
        "[time]\ncolumn = \"t\"\nsource_rate_hz = 200.0\n[output]\nsample_rate_hz = 200.0\n",
    );
    for k in 1..=2 {
        let _ = write!(
            toml,
            "[[partner]]\nforce = [\"f{k}x\", \"f{k}y\", \"f{k}z\"]\nposition = [\"p{k}x\", \"p{k}y\", \"p{k}z\"]\n"
        );
    }
    for g in &m.goals {
        let _ = write!(
            toml,
            "[[goal]]\nname = \"{}\"\nposition = [{:?}, {:?}]\n",
            g.name, g.position[0], g.position[1]
        );
    }
    let partner = |k: usize| {
        let p = &m.partners[k];
        match p.goal {
            Some(g) => format!(
                "{{ importance = \"{}\", goal = \"{}\" }}",
                serde_json::to_value(p.importance)
                    .unwrap()
                    .as_str()
                    .unwrap(),
                m.goals[g - 1].name
            ),
            None => "{ importance = \"follower\" }".into(),
        }
    };
    let _ = write!(
        toml,
        "[[trial]]\nfile = \"{}\"\ndyad = \"{}\"\nbeep_time = {:?}\npartners = [{}, {}]\n",
        m.id,
        m.dyad,
        m.beep_time,
        partner(0),
        partner(1)
    );
    let mpath = dir.join("mapping.toml");
    std::fs::write(&mpath, toml).unwrap();
    (
        path.to_str().unwrap().to_string(),
        mpath.to_str().unwrap().to_string(),
    )
}

#[test]
fn imported_and_simulated_share_the_filter_one_trial_is_scored_and_any_recognizer_too() {
    let tmp = tempfile::tempdir().unwrap();
    let p = |s: &str| tmp.path().join(s).to_str().unwrap().to_string();
    let (data, model) = (p("data"), p("model.json"));
    ok(&["simulate", "--trials", "60", "--seed", "5", "--out", &data]);
    let ds = Dataset::open(&data).unwrap();
    for i in 0..ds.len() {
        let (rec, _) = ds.load(i).unwrap();
        for (k, &t) in rec.time.iter().enumerate() {
            assert_eq!(t, k as f64 / 200.0, "simulated t is exactly k / rate");
        }
    }

    // 1. the same positions give the same velocities through the import
    let pick = (0..ds.len())
        .find(|&i| ds.trials()[i].partners.iter().all(|p| p.goal.is_some()))
        .unwrap();
    let csv_dir = tmp.path().join("csv");
    std::fs::create_dir(&csv_dir).unwrap();
    let (csv, mapping) = export_trial(&ds, pick, &csv_dir);
    let real = p("real");
    ok(&["import", "--mapping", &mapping, "--out", &real, &csv]);
    let imported = Dataset::open(&real).unwrap();
    assert_eq!(imported.len(), 1);
    let (a, _) = ds.load(pick).unwrap();
    let (b, _) = imported.load(0).unwrap();
    assert_eq!(a.time, b.time);
    for k in 0..2 {
        assert_eq!(a.handles[k].position, b.handles[k].position);
        assert_eq!(
            a.handles[k].velocity,
            b.handles[k].velocity,
            "partner {}: the import's mocap velocity differs from the simulator's",
            k + 1
        );
    }

    // 2. one trial: refused with the way out, then scored and exported
    ok(&[
        "train", "--data", &data, "--model", "adaboost", "--seed", "1", "--out", &model,
    ]);
    let o = run(&["evaluate", "--data", &real, "--model", &model]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--split none"), "{err}");
    let table = ok(&[
        "evaluate", "--data", &real, "--model", &model, "--split", "none",
    ]);
    assert!(table.contains("test interactions: 1"), "{table}");
    let feats = p("one.csv");
    ok(&[
        "features", "--data", &real, "--split", "none", "--out", &feats,
    ]);
    let text = std::fs::read_to_string(&feats).unwrap();
    assert!(text.lines().count() > 1, "{text}");
    assert!(text
        .lines()
        .skip(1)
        .all(|l| l.split(',').nth(2) == Some("test")));

    // 3. the model's own predictions through `score` = `evaluate`
    let mf = recognizer::ModelFile::load(Path::new(&model)).unwrap();
    let mut preds = String::from("trial,t,partner,label\n");
    for i in 0..ds.len() {
        let (rec, _) = ds.load(i).unwrap();
        let raw = mf.pipeline.predict_stream(&rec).unwrap();
        for (k, stream) in raw.iter().enumerate() {
            let mut last = None;
            for (j, l) in stream.iter().enumerate() {
                if let Some(l) = l.filter(|l| Some(*l) != last) {
                    let _ = writeln!(preds, "{},{},{},{l}", rec.trial_id, rec.time[j], k + 1);
                    last = Some(l);
                }
            }
        }
    }
    let pfile = p("preds.csv");
    std::fs::write(&pfile, preds).unwrap();
    let (ej, sj) = (p("eval.json"), p("score.json"));
    ok(&[
        "evaluate", "--data", &data, "--model", &model, "--json", &ej,
    ]);
    let out = ok(&[
        "score",
        "--data",
        &data,
        "--predictions",
        &pfile,
        "--split",
        "seeded",
        "--seed",
        "1",
        "--json",
        &sj,
    ]);
    assert!(out.contains("true intent"), "{out}");
    let (e, s) = (json(Path::new(&ej)), json(Path::new(&sj)));
    let s = &s["pipeline"];
    for key in [
        "transition_rate",
        "negotiated_goal",
        "delay_s",
        "test_instances",
    ] {
        assert_eq!(e[key], s[key], "{key}");
    }
    assert_eq!(e["n_test_windows"], s["n_test_windows"]);
    let (fe, fs) = (
        e["macro_f1_goals"].as_f64().unwrap(),
        s["macro_f1_goals"].as_f64().unwrap(),
    );
    assert!(
        (fe - fs).abs() < 0.01,
        "window F1: evaluate {fe}, score {fs}"
    );

    // a bad predictions file is named with its line
    std::fs::write(&pfile, "trial,t,partner,label\nnope,0.0,1,g1\n").unwrap();
    let o = run(&["score", "--data", &data, "--predictions", &pfile]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("line 2") && err.contains("no trial `nope`"),
        "{err}"
    );
}
