//! Invariants of the importer over generated inputs: any CSV content gives a
//! result or an error, never a panic; any rate and clock jitter give the
//! uniform output grid, with constants passed exactly and ramps within the
//! jitter's reach.

use std::fmt::Write as _;
use std::path::Path;

use dataset::import::{import_csv, Mapping};
use proptest::prelude::*;

const MAPPING: &str = r#"
[time]
column = "t"
max_gap_periods = 3.0
[[partner]]
force = ["a", "b", "c"]
position = ["a", "b", "c"]
[[partner]]
force = ["c", "b", "a"]
position = ["c", "b", "a"]
[beep]
time = 0.0
[[goal]]
name = "g1"
position = [1.0, 0.0]
[[goal]]
name = "g2"
position = [0.0, 1.0]
[defaults]
dyad = "d"
partners = [{ importance = "follower" }, { importance = "follower" }]
"#;

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn arbitrary_content_never_panics(
        rows in proptest::collection::vec(
            proptest::collection::vec(
                prop_oneof![
                    Just(String::new()),
                    Just("NaN".to_string()),
                    Just("-inf".to_string()),
                    "[0-9]{1,3}(\\.[0-9]{0,3})?",
                    "[a-z ,\"]{0,4}",
                ],
                0..6,
            ),
            0..30,
        ),
    ) {
        let dir = tempfile::tempdir().unwrap();
        let mut s = String::from("t,a,b,c\n");
        for r in &rows {
            s.push_str(&r.join(","));
            s.push('\n');
        }
        let p = write(dir.path(), "fuzz.csv", &s);
        let m = Mapping::from_toml(MAPPING, "m.toml").unwrap();
        let _ = import_csv(&m, &p, 0);
    }

    #[test]
    fn any_rate_and_jitter_give_the_uniform_grid(
        fs in 50.0f64..2000.0,
        jitter in 0.0f64..0.3,
        n in 5usize..400,
        c in -50.0f64..50.0,
        seed in 0u64..1000,
    ) {
        let dir = tempfile::tempdir().unwrap();
        let mut s = String::from("t,a,b,c\n");
        let mut x = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let slope = 0.7;
        for i in 0..n {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let u = (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let t = (i as f64 + if i == 0 { 0.0 } else { jitter * u }) / fs;
            writeln!(s, "{t:.9},{c},{},{}", slope * t, 1.0).unwrap();
        }
        let p = write(dir.path(), "jit.csv", &s);
        let m = Mapping::from_toml(MAPPING, "m.toml").unwrap();
        match import_csv(&m, &p, 0) {
            Ok(tr) => {
                let r = &tr.recording;
                prop_assert!(r.len() >= 3);
                for (k, &t) in r.time.iter().enumerate() {
                    prop_assert_eq!(t, k as f64 / 200.0);
                }
                let t_last = (n as f64 - 1.0 + 0.5) / fs;
                prop_assert!(*r.time.last().unwrap() <= t_last);
                for i in 0..r.len() {
                    prop_assert!((r.handles[0].force[i][0] - c).abs() < 1e-9);
                    prop_assert!((r.handles[1].force[i][0] - 1.0).abs() < 1e-9);
                    // a ramp moves by at most slope * jitter / fs off its line
                    let e = (r.handles[0].force[i][1] - slope * r.time[i]).abs();
                    prop_assert!(e <= 1.5 * slope * jitter / fs + 1e-6, "ramp error {} at {}", e, r.time[i]);
                    prop_assert!(r.handles[0].velocity[i].iter().all(|v| v.is_finite()));
                }
            }
            Err(e) => {
                // only a too-short recording may fail here
                prop_assert!(e.to_string().contains("output samples"), "{}", e);
            }
        }
    }
}
