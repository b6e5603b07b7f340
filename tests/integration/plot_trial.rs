//! `plot-trial` draws a trial of a simulated dataset as PNG and SVG.

use super::common::{comanip, simulate_default, succeeded};

#[test]
fn plots_png_and_svg() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("d");
    simulate_default(1, &data);
    for (name, trial) in [("p.png", "t0000"), ("p.svg", "#0")] {
        let out = tmp.path().join(name);
        let o = comanip()
            .args(["plot-trial", "--data"])
            .arg(&data)
            .args(["--trial", trial, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        succeeded(&o);
        let bytes = std::fs::read(&out).unwrap();
        if name.ends_with(".png") {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
            assert!(
                bytes.len() > 50_000,
                "a real plot, not a blank image: {} bytes",
                bytes.len()
            );
        } else {
            let s = String::from_utf8(bytes).unwrap();
            assert!(
                s.contains("<svg") && s.contains("partner 2") && s.contains("polyline"),
                "svg"
            );
            // The top view under the time series, with the goals and start.
            for text in ["top view", "tray centre", "start", "g1", "g3", "tray yaw"] {
                assert!(s.contains(text), "svg lacks `{text}`");
            }
        }
    }
    let mut left: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    left.sort();
    assert_eq!(left, ["d", "p.png", "p.svg"], "no temporary files left");
}
