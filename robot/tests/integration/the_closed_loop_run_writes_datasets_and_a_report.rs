//! `run_closed_loop` writes one dataset per controller (partner 2 the
//! robot), the controller logs and the report; the same run with 1 or 2
//! threads gives the same bytes; a run that fails leaves nothing behind.

use robot::controller::LeaderGoal;
use robot::run::{run_closed_loop, RunOptions};
use robot::{ControllerSpec, RobotParams};

fn opts(jobs: usize) -> RunOptions {
    RunOptions {
        controllers: vec![
            ControllerSpec::Follower,
            ControllerSpec::Leader(LeaderGoal::Person),
        ],
        params: RobotParams::default(),
        jobs,
        force: false,
    }
}

#[test]
fn datasets_logs_and_report_are_written_deterministically() {
    let study = scenarios::Study::default_study();
    let specs = study.trial_specs(Some(6));
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    let ra = run_closed_loop(&study, &specs, &opts(1), None, Some(&a)).unwrap();
    let rb = run_closed_loop(&study, &specs, &opts(2), None, Some(&b)).unwrap();
    assert_eq!(ra, rb);
    for sub in ["follower", "leader"] {
        let ds = dataset::Dataset::open(a.join(sub)).unwrap();
        assert_eq!(ds.len(), 6);
        for (i, m) in ds.trials().iter().enumerate() {
            let csv = std::fs::read_to_string(
                a.join(format!("{sub}-state")).join(format!("{}.csv", m.id)),
            )
            .unwrap();
            assert!(csv.starts_with("t,phase,target,vref_x"), "{csv:.80}");
            let pa = std::fs::read(ds.trial_path(i)).unwrap();
            let pb = std::fs::read(b.join(sub).join("trials").join(format!("{}.parquet", m.id)))
                .unwrap();
            assert_eq!(pa, pb, "{sub}/{}", m.id);
        }
    }
    let md = std::fs::read_to_string(a.join("report.md")).unwrap();
    assert!(md.contains("| follower | hard | all |"), "{md}");
    assert!(md.contains("human-human"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["trials"], 6);
    // Without a model the recognizer controller is refused, nothing written.
    let c = dir.path().join("c");
    let mut o = opts(1);
    o.controllers
        .push(ControllerSpec::parse("recognizer").unwrap());
    let e = run_closed_loop(&study, &specs, &o, None, Some(&c)).unwrap_err();
    assert!(e.to_string().contains("--model"), "{e}");
    assert!(!c.exists());
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 2, "{left:?}");
}

#[test]
fn force_replaces_an_earlier_closed_loop_output_and_nothing_else() {
    let study = scenarios::Study::default_study();
    let specs = study.trial_specs(Some(2));
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a");
    let mut o = opts(2);
    o.controllers = vec![ControllerSpec::Follower];
    run_closed_loop(&study, &specs, &o, None, Some(&a)).unwrap();
    assert!(a.join("follower").is_dir());
    // without --force an earlier output is kept
    o.controllers = vec![ControllerSpec::Leader(LeaderGoal::Person)];
    let e = run_closed_loop(&study, &specs, &o, None, Some(&a)).unwrap_err();
    assert!(e.to_string().contains("--force"), "{e}");
    assert!(a.join("follower").is_dir());
    // with it, the new output replaces the old one whole
    o.force = true;
    run_closed_loop(&study, &specs, &o, None, Some(&a)).unwrap();
    assert!(a.join("leader").is_dir() && !a.join("follower").exists());
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, ["a"], "nothing left aside");
    // a folder that is not a closed-loop output is never replaced
    let mine = dir.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "mine").unwrap();
    let e = run_closed_loop(&study, &specs, &o, None, Some(&mine)).unwrap_err();
    assert!(e.to_string().contains("report.json"), "{e}");
    assert_eq!(
        std::fs::read_to_string(mine.join("notes.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn every_finished_trial_of_every_stage_is_reported() {
    let study = scenarios::Study::default_study();
    let specs = study.trial_specs(Some(3));
    let seen = std::sync::Mutex::new(Vec::new());
    let r =
        robot::run::run_closed_loop_reporting(&study, &specs, &opts(1), None, None, &|s, d, n| {
            seen.lock().unwrap().push((s.to_owned(), d, n));
        })
        .unwrap();
    assert_eq!(
        r,
        run_closed_loop(&study, &specs, &opts(1), None, None).unwrap()
    );
    let seen = seen.into_inner().unwrap();
    let want: Vec<(String, usize, usize)> =
        ["human-human", "controller follower", "controller leader"]
            .iter()
            .flat_map(|s| (1..=3).map(move |d| ((*s).to_owned(), d, 3)))
            .collect();
    assert_eq!(seen, want, "stages in order, each counted 1..=3");
}

#[test]
fn a_bad_output_folder_is_refused_before_any_trial_runs() {
    let study = scenarios::Study::default_study();
    let specs = study.trial_specs(Some(2));
    let dir = tempfile::tempdir().unwrap();
    // A folder that holds something other than a closed-loop output.
    let a = dir.path().join("a");
    std::fs::create_dir(&a).unwrap();
    std::fs::write(a.join("notes.txt"), b"mine").unwrap();
    // A folder whose parent is a file.
    let file = dir.path().join("file");
    std::fs::write(&file, b"x").unwrap();
    for (out, force) in [
        (a.clone(), true),
        (a.clone(), false),
        (file.join("out"), false),
    ] {
        let mut o = opts(1);
        o.force = force;
        let ran = std::sync::atomic::AtomicUsize::new(0);
        let e = robot::run::run_closed_loop_reporting(
            &study,
            &specs,
            &o,
            None,
            Some(&out),
            &|_, _, _| {
                ran.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            },
        )
        .unwrap_err();
        assert_eq!(
            ran.into_inner(),
            0,
            "{}: trials ran before: {e}",
            out.display()
        );
    }
    assert_eq!(std::fs::read(a.join("notes.txt")).unwrap(), b"mine");
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 2, "{left:?}");
}
