//! A 1 kHz recording in millimetres with known signals imports to 200 Hz with
//! the right values: a sine keeps its amplitude and phase, a component above
//! the output Nyquist frequency is removed (not aliased), the velocity derived
//! from a linear ramp equals its slope, units/frames are applied, and the beep
//! flag gives the beep time.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;

use dataset::import::{import_csv, Mapping};

const FS: f64 = 1000.0;
const DUR: f64 = 4.0;
const T0_MS: f64 = 123_456.0;

fn f1x(t: f64) -> f64 {
    1.0 + 5.0 * (2.0 * PI * 2.0 * t + 0.3).sin()
}
fn f2z(t: f64) -> f64 {
    10.3 + 2.0 * (2.0 * PI * 1.0 * t).sin()
}
/// A tone the 200 Hz output cannot carry (150 Hz > 100 Hz Nyquist); sampled
/// at 200 Hz without anti-alias it would alias to 50 Hz at full amplitude.
fn tone(t: f64) -> f64 {
    3.0 * (2.0 * PI * 150.0 * t).sin()
}
/// Handle 1 x: a ramp, mm.
fn h1x_mm(t: f64) -> f64 {
    100.0 + 250.0 * t
}
/// Handle 2 z: a slow sine, mm.
fn h2z_mm(t: f64) -> f64 {
    800.0 + 30.0 * (2.0 * PI * 0.5 * t).sin()
}

fn write_csv(path: &Path) {
    let mut s = String::from("time_ms,F1x,F1y,F1z,H1x,H1y,H1z,F2x,F2y,F2z,H2x,H2y,H2z,beep\n");
    let n = (DUR * FS) as usize;
    for i in 0..=n {
        let t = i as f64 / FS;
        writeln!(
            s,
            "{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{}",
            T0_MS + i as f64,
            f1x(t),
            -0.5,
            10.3,
            h1x_mm(t),
            -300.0,
            800.0,
            -2.0,
            0.5,
            f2z(t) + tone(t),
            100.0,
            300.0,
            h2z_mm(t),
            u8::from(t >= 1.25)
        )
        .unwrap();
    }
    std::fs::write(path, s).unwrap();
}

fn fixture_mapping() -> Mapping {
    Mapping::from_file(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/mapping.toml"))
        .unwrap()
}

#[test]
fn sine_ramp_and_tone_come_out_right_at_200_hz() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("known_signal.csv");
    write_csv(&csv);
    let trial = import_csv(&fixture_mapping(), &csv, 7).unwrap();
    let rec = &trial.recording;

    assert_eq!(rec.sample_rate_hz, 200.0);
    assert_eq!(rec.len(), 801, "4 s at 200 Hz, both ends included");
    for (k, &t) in rec.time.iter().enumerate() {
        assert_eq!(t, k as f64 / 200.0);
    }
    assert_eq!(rec.trial_id, "known_signal");
    assert_eq!(trial.meta.id, "known_signal");
    assert_eq!(trial.meta.index, 7);
    assert_eq!(trial.meta.n_samples, 801);
    assert_eq!(trial.meta.dyad, "d01");
    assert!(!trial.meta.has_truth);
    assert!(
        (rec.beep_time - 1.25).abs() < 1e-9,
        "beep {}",
        rec.beep_time
    );
    assert_eq!(trial.meta.beep_time, rec.beep_time);
    assert_eq!(rec.goals.len(), 3);

    let h1 = &rec.handles[0];
    let h2 = &rec.handles[1];
    // Sine amplitude and phase: project on sin and cos at 2 Hz over a whole
    // number of periods (3 s = 6 periods, 600 samples).
    let (mut s, mut c) = (0.0, 0.0);
    let interior = 100..700;
    let m = interior.len() as f64;
    for i in interior.clone() {
        let t = rec.time[i];
        let w = 2.0 * PI * 2.0 * t;
        s += (h1.force[i][0] - 1.0) * w.sin();
        c += (h1.force[i][0] - 1.0) * w.cos();
    }
    let (a, b) = (2.0 * s / m, 2.0 * c / m);
    let amp = a.hypot(b);
    let phase = b.atan2(a);
    assert!((amp - 5.0).abs() < 0.01, "amplitude {amp}");
    assert!(
        (phase - 0.3).abs() < 2e-3,
        "phase {phase} rad (0.3 expected; no filter delay)"
    );
    // Sample by sample, everywhere including the ends.
    for i in 0..rec.len() {
        let t = rec.time[i];
        assert!(
            (h1.force[i][0] - f1x(t)).abs() < 0.02,
            "F1x at {t}: {}",
            h1.force[i][0]
        );
        assert!((h1.force[i][2] - 10.3).abs() < 1e-9);
        // 150 Hz tone removed: partner 2's z force is the 1 Hz sine alone.
        assert!(
            (h2.force[i][2] - f2z(t)).abs() < 0.02,
            "F2z at {t}: {} vs {}",
            h2.force[i][2],
            f2z(t)
        );
    }
    // mm -> m, and the ramp's derived velocity is its slope (0.25 m/s).
    for i in 0..rec.len() {
        let t = rec.time[i];
        assert!((h1.position[i][0] - h1x_mm(t) * 1e-3).abs() < 1e-6);
        assert!((h1.position[i][1] + 0.3).abs() < 1e-9);
        assert!(
            (h1.velocity[i][0] - 0.25).abs() < 1e-6,
            "v1x at {t}: {}",
            h1.velocity[i][0]
        );
        assert!(h1.velocity[i][1].abs() < 1e-9 && h1.velocity[i][2].abs() < 1e-9);
    }
    // The slow sine's velocity: derivative 30 mm * 2π * 0.5 Hz cos(...),
    // through the 8 Hz zero-phase low-pass (gain ≈ 1 at 0.5 Hz).
    for i in 20..rec.len() - 20 {
        let t = rec.time[i];
        let expect = 0.030 * 2.0 * PI * 0.5 * (2.0 * PI * 0.5 * t).cos();
        let err = (h2.velocity[i][2] - expect).abs();
        assert!(err < 5e-4, "v2z at {t}: {} vs {expect}", h2.velocity[i][2]);
    }
}

#[test]
fn frames_units_and_given_velocities_are_applied() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("framed.csv");
    // source frame: x forward, y up, z right; world = [x, -z, y]
    let mut s = String::from("t,fa,fb,fc,pa,pb,pc,va,vb,vc,ga,gb,gc,qa,qb,qc\n");
    for i in 0..=100 {
        let t = i as f64 * 0.005;
        writeln!(
            s,
            "{t},1,2,3,{},{},{},10,20,30,1,2,3,4,5,6",
            1.0 + t,
            2.0,
            3.0
        )
        .unwrap();
    }
    std::fs::write(&csv, s).unwrap();
    let mapping = Mapping::from_toml(
        r#"
[time]
column = "t"
[units]
force = "lbf"
position = "cm"
velocity = "mm/s"
[frame]
axes = ["x", "-z", "y"]
translation = [0.5, 0.0, 0.0]
[[partner]]
force = ["fa", "fb", "fc"]
position = ["pa", "pb", "pc"]
velocity = ["va", "vb", "vc"]
[[partner]]
force = ["ga", "gb", "gc"]
position = ["qa", "qb", "qc"]
force_axes = ["-x", "-y", "-z"]
[beep]
time = 0.1
[[goal]]
name = "left"
position = [2.0, 1.0]
[[goal]]
name = "right"
position = [2.0, -1.0]
[defaults]
dyad = "dx"
partners = [{ importance = "soft", goal = "left" }, { importance = "hard", goal = "right" }]
reached_goal = "right"
"#,
        "inline.toml",
    )
    .unwrap();
    let trial = import_csv(&mapping, &csv, 0).unwrap();
    let rec = &trial.recording;
    assert_eq!(rec.len(), 101, "200 Hz in, 200 Hz out, same grid");
    let lbf = 4.448_221_615_260_5;
    let h1 = &rec.handles[0];
    let h2 = &rec.handles[1];
    for i in 0..rec.len() {
        let t = rec.time[i];
        // partner 1 force in the [frame]: world = (a, -c, b)
        let f = h1.force[i];
        assert!(
            (f[0] - lbf).abs() < 1e-9
                && (f[1] + 3.0 * lbf).abs() < 1e-9
                && (f[2] - 2.0 * lbf).abs() < 1e-9
        );
        let p = h1.position[i];
        assert!((p[0] - (0.5 + 0.01 * (1.0 + t))).abs() < 1e-9, "{p:?}");
        assert!(
            (p[1] + 0.03).abs() < 1e-9 && (p[2] - 0.02).abs() < 1e-9,
            "{p:?}"
        );
        let v = h1.velocity[i];
        assert!(
            (v[0] - 0.01).abs() < 1e-12
                && (v[1] + 0.03).abs() < 1e-12
                && (v[2] - 0.02).abs() < 1e-12
        );
        // partner 2's own sensor frame: negated
        let g = h2.force[i];
        assert!(
            (g[0] + lbf).abs() < 1e-9
                && (g[1] + 2.0 * lbf).abs() < 1e-9
                && (g[2] + 3.0 * lbf).abs() < 1e-9
        );
        // derived velocity of a constant position is zero
        assert!(h2.velocity[i].iter().all(|v| v.abs() < 1e-9));
    }
    assert_eq!(rec.beep_time, 0.1);
    assert_eq!(trial.meta.partners[0].goal, Some(1));
    assert_eq!(trial.meta.partners[1].goal, Some(2));
    assert_eq!(trial.meta.outcome.reached_goal, Some(2));
}
