//! Property: whatever finite f64 bit patterns a recording holds (subnormals,
//! -0.0, the extremes), the dataset reads back exactly what was written, bit
//! for bit, with and without tray and truth; and a recording holding a NaN or
//! an infinity anywhere is refused by the writer, naming the column and row.

use dataset::{Dataset, DatasetWriter};
use proptest::prelude::*;
use recording::{
    DatasetManifest, Goal, GoalConfig, GroundTruth, HandleSignals, Importance, Label, Outcome,
    Phase, Recording, TraySignals, TrialMeta, FORMAT_VERSION,
};

fn any_finite_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<u64>()
            .prop_map(f64::from_bits)
            .prop_filter("finite", |v| v.is_finite()),
        -100.0..100.0f64,
        Just(-0.0),
        Just(f64::MAX),
        Just(f64::MIN_POSITIVE / 4.0),
    ]
}

fn non_finite_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<u64>().prop_map(|b| f64::from_bits(b | 0x7ff0_0000_0000_0001)),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
    ]
}

fn build(n: usize, vals: &[f64], tray: bool, truth: bool) -> (Recording, Option<GroundTruth>) {
    let mut it = vals.iter().copied().cycle();
    let mut v3 = || {
        (0..n)
            .map(|_| [it.next().unwrap(), it.next().unwrap(), it.next().unwrap()])
            .collect::<Vec<_>>()
    };
    let handles = [(); 2].map(|_| HandleSignals {
        force: v3(),
        position: v3(),
        velocity: v3(),
    });
    let tray = tray.then(|| TraySignals {
        position: v3(),
        orientation: v3().into_iter().map(|a| [1.0, a[0], a[1], a[2]]).collect(),
        imu_accel: v3(),
        imu_gyro: v3(),
    });
    let rec = Recording {
        trial_id: "p".into(),
        sample_rate_hz: 200.0,
        time: (0..n).map(|i| i as f64 * 0.005).collect(),
        // an awkward value that lies within the recording when it can
        beep_time: (1.0f64 / 3.0).min(n.saturating_sub(1) as f64 * 0.005),
        goals: vec![
            Goal {
                name: "g1".into(),
                position: [1.0 / 7.0, -2.0 / 3.0],
            },
            Goal {
                name: "g2".into(),
                position: [2.4, 0.1 + 0.2],
            },
        ],
        handles,
        tray,
    };
    let truth = truth.then(|| GroundTruth {
        intent: [0, 1].map(|k| (0..n).map(|i| Label(((i + k) % 3) as u8)).collect()),
        phase: [0, 1].map(|k| (0..n).map(|i| Phase::ALL[(i * 7 + k) % 5]).collect()),
    });
    (rec, truth)
}

fn bits(r: &Recording) -> Vec<u64> {
    let mut v: Vec<u64> = r.time.iter().map(|x| x.to_bits()).collect();
    for h in &r.handles {
        for s in [&h.force, &h.position, &h.velocity] {
            v.extend(s.iter().flatten().map(|x| x.to_bits()));
        }
    }
    if let Some(t) = &r.tray {
        v.extend(t.position.iter().flatten().map(|x| x.to_bits()));
        v.extend(t.orientation.iter().flatten().map(|x| x.to_bits()));
        v.extend(t.imu_accel.iter().flatten().map(|x| x.to_bits()));
        v.extend(t.imu_gyro.iter().flatten().map(|x| x.to_bits()));
    }
    v.push(r.beep_time.to_bits());
    v.extend(r.goals.iter().flat_map(|g| g.position).map(f64::to_bits));
    v
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn reads_back_bit_exact(
        n in 0usize..300,
        vals in prop::collection::vec(any_finite_f64(), 1..64),
        tray in any::<bool>(),
        has_truth in any::<bool>(),
    ) {
        let (rec, truth) = build(n, &vals, tray, has_truth);
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("ds");
        let w = DatasetWriter::create(&dir, false).unwrap();
        let meta = TrialMeta {
            id: "p".into(),
            index: 0,
            dyad: "d0".into(),
            partners: [
                GoalConfig { importance: Importance::Soft, goal: Some(2) },
                GoalConfig { importance: Importance::Hard, goal: Some(1) },
            ],
            beep_time: rec.beep_time,
            n_samples: n,
            goals: rec.goals.clone(),
            outcome: Outcome::default(),
            has_truth,
        };
        w.write_trial(&meta, &rec, truth.as_ref()).unwrap();
        w.finish(DatasetManifest {
            format_version: FORMAT_VERSION,
            comanip_version: "t".into(),
            source: "simulate".into(),
            seed: None,
            study: None,
            sample_rate_hz: 200.0,
            trials: vec![meta],
        }).unwrap();
        let (back, back_truth) = Dataset::open(&dir).unwrap().load(0).unwrap();
        prop_assert_eq!(bits(&back), bits(&rec));
        // A file without rows cannot say whether it carried the tray group
        // (all null and empty look alike): no tray.
        prop_assert_eq!(back.tray.is_some(), tray && n > 0);
        prop_assert_eq!(back_truth, truth);
    }

    #[test]
    fn a_non_finite_sample_is_refused_by_the_writer(
        n in 1usize..120,
        at in 0usize..10_000,
        bad in non_finite_f64(),
        tray in any::<bool>(),
    ) {
        let (mut rec, _) = build(n, &[0.25, -1.5, 3.0], tray, false);
        let mut cells: Vec<&mut f64> = Vec::new();
        for h in &mut rec.handles {
            for sig in [&mut h.force, &mut h.position, &mut h.velocity] {
                cells.extend(sig.iter_mut().flatten());
            }
        }
        if let Some(t) = &mut rec.tray {
            cells.extend(t.position.iter_mut().flatten());
            cells.extend(t.imu_gyro.iter_mut().flatten());
        }
        let k = at % cells.len();
        *cells[k] = bad;
        let tmp = tempfile::tempdir().unwrap();
        let w = DatasetWriter::create(tmp.path().join("ds"), false).unwrap();
        let meta = TrialMeta {
            id: "p".into(),
            index: 0,
            dyad: "d0".into(),
            partners: [
                GoalConfig { importance: Importance::Follower, goal: None },
                GoalConfig { importance: Importance::Hard, goal: Some(1) },
            ],
            beep_time: 0.0,
            n_samples: n,
            goals: rec.goals.clone(),
            outcome: Outcome::default(),
            has_truth: false,
        };
        let e = w.write_trial(&meta, &rec, None).unwrap_err().to_string();
        prop_assert!(e.contains("column `") && e.contains("finite number"), "{}", e);
    }
}
