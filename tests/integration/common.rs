//! Helpers shared by the modules of this test binary: running the built
//! `comanip`, reading what it printed, listing a folder. Each module used to
//! carry its own copy of these (a `comanip()` here, an `ok()` or `names()`
//! there, with small differences in what they asserted); one copy keeps the
//! checks alike, e.g. that a successful run's stderr is shown when it fails.

use std::ffi::OsStr;
use std::io::Write as _;
use std::path::Path;
use std::process::{Command, Output, Stdio};

/// The quick study (150 interactions), as the binary's tests run it.
pub const QUICK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/studies/quick.toml");

/// The folder of the shipped studies, with a trailing `/`.
pub const STUDIES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/studies/");

/// A `comanip` command: the binary built for this test run.
pub fn comanip() -> Command {
    Command::new(env!("CARGO_BIN_EXE_comanip"))
}

/// Runs `comanip ARGS` to the end and returns what it did.
pub fn run<S: AsRef<OsStr>>(args: &[S]) -> Output {
    comanip().args(args).output().expect("run comanip")
}

/// Runs `comanip ARGS`, asserts that it succeeded (showing its stderr when
/// not) and returns its stdout.
pub fn ok<S: AsRef<OsStr> + std::fmt::Debug>(args: &[S]) -> String {
    let o = run(args);
    assert!(
        o.status.success(),
        "comanip {args:?} failed:\n{}",
        stderr(&o)
    );
    stdout(&o)
}

/// The stdout of a run that must have succeeded (its stderr is shown when it
/// did not).
pub fn succeeded(o: &Output) -> String {
    assert!(o.status.success(), "comanip failed:\n{}", stderr(o));
    stdout(o)
}

/// The stderr of a run that must have failed.
pub fn failed(o: &Output) -> String {
    assert!(!o.status.success(), "expected a failure, got success");
    stderr(o)
}

/// A run's stdout as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A run's stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `cmd` with `input` written to its stdin (then closed) and returns
/// what it did; stdout and stderr are captured.
pub fn with_stdin(cmd: &mut Command, input: &str) -> Output {
    let mut child = cmd
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run comanip");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

/// The names of the entries of `dir`, sorted.
pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

/// Simulates `trials` trials of the default study on one thread into `out`
/// and asserts that it worked.
pub fn simulate_default(trials: usize, out: &Path) {
    let o = comanip()
        .args([
            "simulate",
            "--trials",
            &trials.to_string(),
            "--jobs",
            "1",
            "--out",
        ])
        .arg(out)
        .output()
        .unwrap();
    succeeded(&o);
}
