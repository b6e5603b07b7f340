//! The worked example of `docs/importing.md`: a KTH-style rig (two F/T
//! sensors fixed to the object, motion capture of the object without IMU, no
//! time column, 120 Hz, one CSV per sensor) imports with a mapping that
//! states only the rate, the handle offsets, the capture frame's yaw and the
//! quaternion order. The synthetic fixture (`tests/fixtures/kth_style/`,
//! written by its `make.py`) has known signals; the imported ones must match
//! them. Also: the wrong quaternion order is refused, missing columns are
//! listed together, and the tray pose without IMU round-trips through a
//! dataset.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use dataset::import::{import_batch, import_to_dataset, ImportOptions, Mapping};
use dataset::Dataset;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/kth_style")
}

fn files() -> Vec<PathBuf> {
    ["kth01_ft1.csv", "kth01_mocap.csv", "kth01_ft2.csv"]
        .iter()
        .map(|f| dir().join(f))
        .collect()
}

fn mapping() -> Mapping {
    Mapping::from_file(dir().join("mapping.toml")).unwrap()
}

/// The fixture's object position along world x (see make.py).
fn pos_x(t: f64) -> f64 {
    0.5 * (1.0 - (PI * t / 2.0).cos())
}
fn acc_x(t: f64) -> f64 {
    0.5 * (PI / 2.0).powi(2) * (PI * t / 2.0).cos()
}

#[test]
fn the_kth_style_rig_imports_with_the_signals_it_was_made_from() {
    let mut trials = Vec::new();
    let report = import_batch(&mapping(), &files(), |t| {
        trials.push(t);
        Ok(())
    })
    .unwrap();
    assert!(report.failures.is_empty(), "{:?}", report.failures);
    assert_eq!(report.imported, ["handover_01"], "[[trial]] id renames it");
    // no goals, no beep: said, not refused
    assert!(
        report.warnings.iter().any(|w| w.contains("0 [[goal]]")),
        "{:?}",
        report.warnings
    );
    assert!(
        report.warnings.iter().any(|w| w.contains("no beep")),
        "{:?}",
        report.warnings
    );
    let t = &trials[0];
    let rec = &t.recording;
    // 241 rows at 120 Hz (ft2 has one more: the span all parts cover) is 2 s
    assert_eq!(rec.len(), 401);
    for (k, &x) in rec.time.iter().enumerate() {
        assert_eq!(x, k as f64 / 200.0, "t is exactly k / rate");
    }
    assert_eq!(t.meta.beep_time, 0.0);
    assert!(t.meta.goals.is_empty());
    assert_eq!(t.meta.dyad, "pair01");
    let tray = rec.tray.as_ref().expect("the object's pose");
    assert!(tray.imu_accel.is_empty() && tray.imu_gyro.is_empty());
    // Linear interpolation of smooth signals at 120 Hz: within 1e-3 of the
    // formulas (the curvature term is a ddx/8 dt^2 ~ 1e-5 m).
    for (i, &time) in rec.time.iter().enumerate() {
        let p = tray.position[i];
        assert!((p[0] - pos_x(time)).abs() < 1e-4, "tray x at {time}: {p:?}");
        assert!(p[1].abs() < 1e-6 && (p[2] - 0.8).abs() < 1e-6, "{p:?}");
        let q = tray.orientation[i];
        assert!((q[0].abs() - 1.0).abs() < 1e-6, "level, heading 0: {q:?}");
        for (k, (y, stretch)) in [(-0.35, -3.0), (0.35, 3.0)].into_iter().enumerate() {
            let h = &rec.handles[k];
            let f = h.force[i];
            let want = [2.1 * acc_x(time) / 2.0, stretch, 10.3];
            for a in 0..3 {
                assert!(
                    (f[a] - want[a]).abs() < 1e-3,
                    "partner {} force at {time}: {f:?} vs {want:?}",
                    k + 1
                );
            }
            let p = h.position[i];
            assert!((p[0] - pos_x(time)).abs() < 1e-4, "{p:?}");
            assert!(
                (p[1] - y).abs() < 1e-6 && (p[2] - 0.82).abs() < 1e-6,
                "{p:?}"
            );
        }
    }
    // velocity derived from the handle path: dx/dt = pi/4 sin(pi t / 2), away
    // from the filter's ends
    let v = &rec.handles[0].velocity;
    for (vi, &t) in v.iter().zip(&rec.time).take(340).skip(60) {
        let want = PI / 4.0 * (PI * t / 2.0).sin();
        assert!((vi[0] - want).abs() < 0.01, "{} vs {want}", vi[0]);
    }
    // the torques are kept
    let names: Vec<&str> = t.extra.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        ["tau1_x", "tau1_y", "tau1_z", "tau2_x", "tau2_y", "tau2_z"]
    );
    assert!(t.extra[0].1.iter().all(|&v| (v - 0.01).abs() < 1e-9));
    assert!(t.extra[5]
        .1
        .iter()
        .zip(&rec.time)
        .all(|(v, t)| (v - 0.005 * t).abs() < 1e-6));
}

#[test]
fn the_imported_rig_round_trips_through_a_dataset_with_its_extra_columns() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("kth");
    import_to_dataset(&mapping(), &files(), &out, ImportOptions::default()).unwrap();
    let ds = Dataset::open(&out).unwrap();
    let (rec, truth) = ds.load_id("handover_01").unwrap();
    assert!(truth.is_none());
    let tray = rec.tray.unwrap();
    assert_eq!(tray.position.len(), 401);
    assert!(tray.imu_accel.is_empty());
    let extra = ds.load_extra(0).unwrap();
    assert_eq!(extra.len(), 6);
    assert_eq!(extra[0].0, "tau1_x");
    assert_eq!(extra[0].1.len(), 401);
}

/// `mapping.toml` with `from` replaced by `to`.
fn edited(from: &str, to: &str) -> Mapping {
    let text = std::fs::read_to_string(dir().join("mapping.toml")).unwrap();
    assert!(text.contains(from), "{from}");
    Mapping::from_toml(&text.replace(from, to), dir().join("mapping.toml")).unwrap()
}

fn failures(m: &Mapping, files: &[PathBuf]) -> Vec<String> {
    import_batch(m, files, |_| Ok(())).unwrap().failures
}

#[test]
fn a_quaternion_in_the_wrong_order_is_refused_by_the_level_rest_pose() {
    let m = edited(
        "orientation_order = \"xyzw\"",
        "orientation_order = \"wxyz\"",
    );
    let f = failures(&m, &files());
    assert_eq!(f.len(), 1, "{f:?}");
    assert!(
        f[0].contains("kth01_mocap.csv")
            && f[0].contains("from the world's up axis")
            && f[0].contains("orientation_order"),
        "{f:?}"
    );
}

#[test]
fn every_missing_column_is_named_at_once() {
    let m = edited("\"ft1:Fx\", \"ft1:Fy\"", "\"ft1:FX\", \"ft1:FY\"");
    let f = failures(&m, &files());
    assert!(
        f[0].contains("2 columns are missing") && f[0].contains("`FX`") && f[0].contains("`FY`"),
        "{f:?}"
    );
}

#[test]
fn a_trial_missing_a_part_is_named() {
    let f = failures(&mapping(), &files()[..2]);
    assert!(
        f[0].contains("trial `kth01`") && f[0].contains("`ft2` (kth01_ft2.csv)"),
        "{f:?}"
    );
}

#[test]
fn a_column_without_its_part_is_refused_naming_the_parts() {
    let m = edited("\"ft1:Fx\"", "\"Fx\"");
    let f = failures(&m, &files());
    assert!(
        f[0].contains("`part:column`") && f[0].contains("ft1, ft2, mocap"),
        "{f:?}"
    );
}

/// Point 1 of the import issue, the other half: parts that each log their
/// own time stamps (here milliseconds since their logger started, at 250 Hz
/// and 100 Hz, starting 0, 40 and 100 ms apart) are joined on time, not on
/// row: the trial starts where every part has started and ends where the
/// first part ends, and each signal at output time t is its source's value
/// at that time. The signals are linear in the shared clock, so linear
/// interpolation reproduces them exactly and a join on rows (off by 40 or
/// 100 ms) would miss by 0.2 N or more.
#[test]
fn parts_with_their_own_time_columns_are_joined_on_time() {
    use std::fmt::Write as _;
    let tmp = tempfile::tempdir().unwrap();
    // (part, start ms, rate Hz, rows)
    let clocks = [
        ("ft1", 1000.0, 250.0, 501),
        ("ft2", 1040.0, 250.0, 501),
        ("mocap", 1100.0, 100.0, 181),
    ];
    let fx = |t: f64| 2.0 + 3.0 * t;
    let fy2 = |t: f64| 5.0 * t;
    let x = |t: f64| 0.2 + 0.1 * t;
    for (part, start, rate, rows) in clocks {
        let mut s = String::new();
        match part {
            "mocap" => s.push_str("time_ms,x,y,z,qw,qx,qy,qz\n"),
            _ => s.push_str("time_ms,Fx,Fy,Fz\n"),
        }
        for i in 0..rows {
            let ms: f64 = start + i as f64 * 1000.0 / rate;
            let t = ms / 1000.0;
            match part {
                "mocap" => writeln!(s, "{ms},{},0,0.8,1,0,0,0", x(t)),
                "ft1" => writeln!(s, "{ms},{},-3,10.3", fx(t)),
                _ => writeln!(s, "{ms},{},{},10.3", -fx(t), fy2(t)),
            }
            .unwrap();
        }
        std::fs::write(tmp.path().join(format!("run7_{part}.csv")), s).unwrap();
    }
    let text = r#"
[time]
unit = "ms"
[[part]]
name = "ft1"
suffix = "_ft1"
column = "time_ms"
[[part]]
name = "ft2"
suffix = "_ft2"
column = "time_ms"
[[part]]
name = "mocap"
suffix = "_mocap"
column = "time_ms"
source_rate_hz = 100.0
[tray]
position = ["mocap:x", "mocap:y", "mocap:z"]
orientation = ["mocap:qw", "mocap:qx", "mocap:qy", "mocap:qz"]
[[partner]]
force = ["ft1:Fx", "ft1:Fy", "ft1:Fz"]
force_frame = "tray"
handle_offset = [0.0, -0.3, 0.0]
[[partner]]
force = ["ft2:Fx", "ft2:Fy", "ft2:Fz"]
force_frame = "tray"
handle_offset = [0.0, 0.3, 0.0]
[defaults]
dyad = "pair07"
"#;
    let m = Mapping::from_toml(text, tmp.path().join("clocks.toml")).unwrap();
    let files: Vec<PathBuf> = ["ft1", "ft2", "mocap"]
        .iter()
        .map(|p| tmp.path().join(format!("run7_{p}.csv")))
        .collect();
    let mut trials = Vec::new();
    let report = import_batch(&m, &files, |t| {
        trials.push(t);
        Ok(())
    })
    .unwrap();
    assert!(report.failures.is_empty(), "{:?}", report.failures);
    let rec = &trials[0].recording;
    // The shared span: from 1.1 s (mocap's first frame) to 2.9 s (its last),
    // 1.8 s at 200 Hz, both ends included.
    assert_eq!(rec.len(), 361);
    for (i, &t) in rec.time.iter().enumerate() {
        let abs = 1.1 + t;
        let f1 = rec.handles[0].force[i];
        let f2 = rec.handles[1].force[i];
        assert!((f1[0] - fx(abs)).abs() < 1e-6, "ft1 Fx at {t}: {f1:?}");
        assert!((f2[0] + fx(abs)).abs() < 1e-6, "ft2 Fx at {t}: {f2:?}");
        assert!((f2[1] - fy2(abs)).abs() < 1e-6, "ft2 Fy at {t}: {f2:?}");
        let p = rec.handles[0].position[i];
        assert!(
            (p[0] - x(abs)).abs() < 1e-6 && (p[1] + 0.3).abs() < 1e-9,
            "handle 1 at {t}: {p:?}"
        );
    }
}
