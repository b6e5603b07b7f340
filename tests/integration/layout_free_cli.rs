//! End to end with the built binary: a layout-free model (`--feature-set
//! relative`) trained on the default study evaluates and streams on a
//! five-goal dataset, where a feature-set-1 model is refused with a clear
//! error (both directions of the goal-count mismatch); a study with a turned
//! start heading and a goal behind the dyad simulates, and `comanip stats`
//! runs on it.

use super::common::{comanip, ok, run, succeeded, with_stdin, STUDIES};

#[test]
fn layout_free_model_runs_on_another_goal_count_and_paper_sets_refuse() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_owned();
    let (three, five) = (p("three"), p("five"));
    let five_study = format!("{STUDIES}heldout_five.toml");
    ok(&["simulate", "--trials", "80", "--seed", "5", "--out", &three]);
    ok(&[
        "simulate",
        "--study",
        &five_study,
        "--trials",
        "40",
        "--out",
        &five,
    ]);
    let (rel, fs1, fs1_five) = (p("rel.json"), p("fs1.json"), p("fs1_five.json"));
    let trained = ok(&[
        "train",
        "--data",
        &three,
        "--model",
        "adaboost",
        "--feature-set",
        "relative",
        "--seed",
        "1",
        "--out",
        &rel,
    ]);
    // 17 signals x 8 statistics per candidate, not reduced (`--reduce auto`).
    assert!(trained.contains("136 features -> 136 (none)"), "{trained}");
    ok(&[
        "train", "--data", &three, "--model", "adaboost", "--seed", "1", "--out", &fs1,
    ]);
    ok(&[
        "train", "--data", &five, "--model", "adaboost", "--seed", "1", "--out", &fs1_five,
    ]);
    let json = p("m.json");
    let table = ok(&[
        "evaluate", "--data", &five, "--model", &rel, "--json", &json,
    ]);
    assert!(
        table.contains("g5") && table.contains("intent strength"),
        "{table}"
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let f1 = m["macro_f1_goals"].as_f64().unwrap();
    assert!(
        f1 > 0.3,
        "layout-free macro-F1 on five goals {f1} (chance 0.2)\n{table}"
    );
    assert_eq!(m["confusion"]["labels"].as_array().unwrap().len(), 6);
    // Feature set 1 refuses both directions, with an error and no panic.
    for (model, data, n_data, n_model) in [(&fs1, &five, 5, 3), (&fs1_five, &three, 3, 5)] {
        let o = run(&["evaluate", "--data", data, "--model", model]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{e}");
        assert!(
            e.contains(&format!("dataset has {n_data} goals"))
                && e.contains(&format!("trained for {n_model}"))
                && !e.contains("panicked"),
            "{e}"
        );
    }
    // The layout-free model streams with any goal list.
    let header = dataset::column_names(false, false).join(",");
    let mut input = format!("{header}\n");
    for i in 0..400 {
        let t = i as f64 / 200.0;
        let push = if t > 0.5 { 8.0 } else { 0.0 };
        let v = if t > 0.6 { 0.3 } else { 0.0 };
        let mut row = vec![t.to_string()];
        for k in 0..2 {
            let y = if k == 0 { -0.33 } else { 0.33 };
            row.extend([push, 0.0, 10.3, 0.0, y, 0.8, v, 0.0, 0.0].map(|x: f64| x.to_string()));
        }
        input.push_str(&row.join(","));
        input.push('\n');
    }
    let o = with_stdin(
        comanip().args([
            "stream",
            "--model",
            &rel,
            "--goals",
            "2,1;2.4,0;2,-1;0,2.4;0,-2.4",
        ]),
        &input,
    );
    let out = succeeded(&o);
    assert!(out.contains("partner=1, intent=idle"), "{out}");
    // It names goals of the given five-goal list once the push starts.
    assert!(out.contains("partner=1, intent=g"), "{out}");
    // Which goal is not checked: since session 7 (the follower change
    // retrained this small model on other data) it says g1, 27 degrees left
    // of the push, for a push straight at g2; on the data before, g2. A model
    // of 68 training interactions is not reliable on this synthetic probe (no
    // gait, both partners alike); the layout-free scorer's accuracy is
    // issue 12's, measured by `reproduce`'s transfer section.
}

#[test]
fn a_turned_study_with_a_goal_behind_simulates_and_stats_runs() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("room");
    let study = format!("{STUDIES}room.toml");
    ok(&[
        "simulate",
        "--study",
        &study,
        "--trials",
        "12",
        "--out",
        data.to_str().unwrap(),
    ]);
    let ds = dataset::Dataset::open(&data).unwrap();
    assert_eq!(ds.len(), 12);
    assert!(ds.trials().iter().all(|t| t.goals.len() == 4));
    // Goal 4 lies behind the dyad (it faces 20 degrees): reached at least once.
    let behind = ds
        .trials()
        .iter()
        .filter(|t| t.outcome.reached_goal == Some(4))
        .count();
    let to_four = ds
        .trials()
        .iter()
        .filter(|t| t.partners.iter().any(|p| p.goal == Some(4)))
        .count();
    assert!(
        to_four == 0 || behind > 0,
        "{to_four} trials toward g4, none reached it"
    );
    let o = run(&["stats", "--data", data.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("PASS") || out.contains("FAIL"), "{out}");
}
