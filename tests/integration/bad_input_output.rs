//! Output folders: an unwritable one, a non-empty one without `--force`, and
//! bad run options are refused with a clear error and nothing left behind.

use std::process::{Command, Output};

use super::common::{comanip, names};

fn simulate(args: &[&std::ffi::OsStr]) -> (Output, String) {
    let o = comanip()
        .args(["simulate", "--trials", "1", "--jobs", "1"])
        .args(args)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    (o, e)
}

#[test]
fn unwritable_output_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("a-file");
    std::fs::write(&file, "not a folder").unwrap();
    let out = file.join("dataset");
    let (o, e) = simulate(&["--out".as_ref(), out.as_os_str()]);
    assert!(!o.status.success());
    assert!(e.contains("a-file"), "names the folder: {e}");
    assert_eq!(names(tmp.path()), ["a-file"]);
    // The output path is itself a file.
    let (o, e) = simulate(&["--out".as_ref(), file.as_os_str()]);
    assert!(!o.status.success());
    assert!(e.contains("a-file") && e.contains("not a folder"), "{e}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a folder");
}

#[test]
fn non_empty_output_folder_needs_force() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "mine").unwrap();
    let (o, e) = simulate(&["--out".as_ref(), out.as_os_str()]);
    assert!(!o.status.success());
    assert!(e.contains("not empty") && e.contains("--force"), "{e}");
    assert_eq!(names(&out), ["keep.txt"]);
    assert_eq!(names(tmp.path()), ["out"]);
    // --force does not delete a folder that is not a dataset.
    let (o, e) = simulate(&["--force".as_ref(), "--out".as_ref(), out.as_os_str()]);
    assert!(!o.status.success());
    assert!(e.contains("not a dataset"), "{e}");
    assert_eq!(names(&out), ["keep.txt"]);
}

#[test]
fn force_replaces_a_dataset() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let (o, e) = simulate(&["--out".as_ref(), out.as_os_str()]);
    assert!(o.status.success(), "{e}");
    let (o, e) = simulate(&["--out".as_ref(), out.as_os_str()]);
    assert!(!o.status.success() && e.contains("--force"), "{e}");
    let (o, e) = simulate(&[
        "--force".as_ref(),
        "--seed".as_ref(),
        "5".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(o.status.success(), "{e}");
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["seed"], 5);
    assert_eq!(names(tmp.path()), ["out"]);
}

#[test]
fn bad_run_options() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = comanip()
        .args(["simulate", "--trials", "100000", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--trials") && e.contains("619"), "{e}");
    let o = comanip()
        .args(["simulate", "--trials", "1", "--jobs", "0", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--jobs"));
    let o = comanip()
        .args(["simulate", "--study", "/nonexistent/x.toml", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/x.toml"));
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
}

/// Runs `comanip args`, killing it and failing the test after `limit`.
fn run_with_deadline(args: &[&std::ffi::OsStr], limit: std::time::Duration) -> Output {
    let mut child = comanip()
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("comanip {args:?} still running after {limit:?}");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

#[test]
fn a_hundred_thousand_jobs_are_refused_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = run_with_deadline(
        &[
            "simulate".as_ref(),
            "--trials".as_ref(),
            "2".as_ref(),
            "--jobs".as_ref(),
            "100000".as_ref(),
            "--out".as_ref(),
            out.as_os_str(),
        ],
        std::time::Duration::from_secs(60),
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{e}");
    assert!(
        e.contains("--jobs 100000") && e.contains("at most") && !e.contains("panicked"),
        "{e}"
    );
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
}

/// Starts `simulate --out <tmp>/out`, sends `signal` once the first trial is
/// on disk, and checks that the process ends and leaves nothing behind.
fn interrupted_run_leaves_nothing(signal: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut child = comanip()
        .args(["simulate", "--trials", "60", "--jobs", "1", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let trials = tmp
        .path()
        .join(format!("out.tmp-{}", child.id()))
        .join("trials");
    let start = std::time::Instant::now();
    while std::fs::read_dir(&trials).map_or(0, |d| d.count()) == 0 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "ended before the signal"
        );
        assert!(start.elapsed().as_secs() < 120, "no trial written in 120 s");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let killed = Command::new("kill")
        .args(["-s", signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{e}");
    assert!(e.contains("interrupted"), "{e}");
    assert_eq!(names(tmp.path()), Vec::<String>::new(), "{e}");
}

#[test]
fn sigint_removes_the_temporary_dataset() {
    interrupted_run_leaves_nothing("INT");
}

#[test]
fn sigterm_removes_the_temporary_dataset() {
    interrupted_run_leaves_nothing("TERM");
}

#[test]
fn a_later_run_removes_the_temporary_folder_of_a_killed_one() {
    let tmp = tempfile::tempdir().unwrap();
    // What `kill -9` leaves: the folder of a process that no longer runs
    // (no pid is above the kernel's pid_max, at most 2^22).
    let stale = tmp.path().join("out.tmp-999999999");
    std::fs::create_dir_all(stale.join("trials")).unwrap();
    std::fs::write(stale.join("trials/t0000.parquet"), b"partial").unwrap();
    let out = tmp.path().join("out");
    let (o, e) = simulate(&["--out".as_ref(), out.as_os_str()]);
    assert!(o.status.success(), "{e}");
    assert_eq!(names(tmp.path()), ["out"]);
}

#[test]
fn reproduce_and_sweep_refuse_an_unwritable_out_before_any_work() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("a-file");
    std::fs::write(&file, "not a folder").unwrap();
    let under_file = file.join("results");
    let fresh = tmp.path().join("new/results");
    let proc_x = std::path::Path::new("/proc/x");
    let reproduce = |out: &std::path::Path| with_out(&["reproduce", "--quick"], out);
    let sweep = |out: &std::path::Path| {
        with_out(
            &[
                "sweep",
                "--quick",
                "--param",
                "variability.gait_scale",
                "--values",
                "0,1",
            ],
            out,
        )
    };
    // the output folder would do, the reference's folder would not: the
    // folders made while checking are removed again
    let mut bad_reference = reproduce(&fresh);
    bad_reference.extend(["--reference".into(), "/proc/x/reference.json".into()]);
    let cases: Vec<(Vec<std::ffi::OsString>, &std::path::Path)> = vec![
        (reproduce(&under_file), &under_file),
        (reproduce(&file), &file),
        (reproduce(proc_x), proc_x),
        (bad_reference, proc_x),
        (sweep(&under_file), &under_file),
        (sweep(proc_x), proc_x),
    ];
    refuse_before_any_work(tmp.path(), &file, cases);
}

#[test]
fn closed_loop_refuses_an_unwritable_out_before_any_simulation() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("a-file");
    std::fs::write(&file, "not a folder").unwrap();
    let under_file = file.join("cl");
    let proc_x = std::path::Path::new("/proc/x");
    // 150 trials on one worker: the human-human trials that ran before the
    // output folder was looked at took far longer than the 3 s allowed
    let closed_loop = |out: &std::path::Path| {
        with_out(
            &[
                "closed-loop",
                "--controller",
                "follower",
                "--trials",
                "150",
                "--jobs",
                "1",
            ],
            out,
        )
    };
    let mut forced = closed_loop(&under_file);
    forced.push("--force".into());
    let cases: Vec<(Vec<std::ffi::OsString>, &std::path::Path)> = vec![
        (closed_loop(&under_file), &under_file),
        (closed_loop(&file), &file),
        (closed_loop(proc_x), proc_x),
        (forced, &under_file),
    ];
    refuse_before_any_work(tmp.path(), &file, cases);
}

/// The command line `args` followed by `--out OUT`.
fn with_out(args: &[&str], out: &std::path::Path) -> Vec<std::ffi::OsString> {
    args.iter()
        .map(Into::into)
        .chain(["--out".into(), out.into()])
        .collect()
}

/// Runs each of `cases` (a command line, the path its error must name) in
/// `tmp`, which holds only the regular file `file`: each must fail within
/// 3 s, name the path as the output folder, and leave `tmp` as it was.
fn refuse_before_any_work(
    tmp: &std::path::Path,
    file: &std::path::Path,
    cases: Vec<(Vec<std::ffi::OsString>, &std::path::Path)>,
) {
    for (args, named) in cases {
        let start = std::time::Instant::now();
        let o = comanip().current_dir(tmp).args(&args).output().unwrap();
        let took = start.elapsed();
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(
            took < std::time::Duration::from_secs(3),
            "{args:?} took {took:?} before failing: {e}"
        );
        assert!(
            e.contains(&*named.to_string_lossy()) && e.contains("output folder"),
            "{args:?} names {}: {e}",
            named.display()
        );
        assert!(!e.contains("panicked"), "{e}");
        assert_eq!(names(tmp), ["a-file"], "{args:?} left something");
        assert_eq!(std::fs::read_to_string(file).unwrap(), "not a folder");
    }
}
