//! A reader that goes away (`comanip stats ... | head -1`) ends the command
//! quietly with success, as `main` documents: the report's printing returns
//! the broken pipe instead of panicking in `println!` (found by the guide's
//! test, where `comanip score ... | head` panicked).

use super::common::comanip;
use std::io::Read;
use std::process::Stdio;

#[test]
fn a_closed_stdout_is_not_a_panic() {
    let tmp = tempfile::tempdir().unwrap();
    let sim = tmp.path().join("sim");
    let o = comanip()
        .args(["simulate", "--trials", "3", "--out"])
        .arg(&sim)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut child = comanip()
        .args(["stats", "--data"])
        .arg(&sim)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The reader goes away before the report is written (stats reads and
    // measures every trial first).
    drop(child.stdout.take());
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(!err.contains("panicked"), "{err}");
    assert!(status.success(), "{status}: {err}");
}
