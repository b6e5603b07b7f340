//! At rest after the lift each handle carries about half the tray's weight
//! (2.1 kg x 9.81 / 2 = 10.3 N upward), measured on the recorded forces.
use super::common::*;

#[test]
fn two_followers_holding_still_share_the_weight() {
    // Two followers lift and then stand: nobody leads, so the tray is held still.
    for seed in 0..3 {
        let mut s = spec(&format!("hold-{seed}"), [follower(), follower()], 40 + seed);
        s.max_duration = 5.0;
        // No squeeze imbalance: two followers would otherwise (rightly) follow
        // the net grasp force and drift away.
        s.grasp_drift_scale = 0.0;
        for t in s.traits.iter_mut() {
            t.grasp_offset = 0.0;
        }
        let out = run(&s);
        let r = &out.recording;
        assert!(
            out.outcome.timed_out,
            "nobody leads: the trial must time out"
        );
        let (i0, i1) = (r.index_at(3.5), r.len());
        for k in 0..2 {
            let fz: f64 =
                r.handles[k].force[i0..i1].iter().map(|f| f[2]).sum::<f64>() / (i1 - i0) as f64;
            assert!(
                (fz - 10.3).abs() < 0.8,
                "seed {seed} partner {}: mean Fz {fz:.2} N",
                k + 1
            );
            let z = r.handles[k].position[i1 - 1][2];
            assert!(
                z > s.rig.table_height + 0.08,
                "the tray is lifted (z = {z:.3})"
            );
        }
        let total: f64 = (i0..i1)
            .map(|i| r.handles[0].force[i][2] + r.handles[1].force[i][2])
            .sum::<f64>()
            / (i1 - i0) as f64;
        assert!(
            (total - 2.1 * 9.81).abs() < 0.3,
            "seed {seed}: total {total:.2} N"
        );
    }
}

#[test]
fn before_the_beep_the_table_carries_the_tray() {
    // The older protocol: the tray rests on the table until the beep.
    let mut s = spec("table", [hard(2), hard(2)], 3);
    s.protocol.lift = sim::LiftTiming::AfterBeep;
    let out = run(&s);
    let r = &out.recording;
    let i1 = r.index_at(s.beep_time);
    for k in 0..2 {
        let fz = r.handles[k].force[10..i1]
            .iter()
            .map(|f| f[2].abs())
            .fold(0.0, f64::max);
        assert!(
            fz < 0.5,
            "partner {} lifts before the beep: |Fz| {fz:.2}",
            k + 1
        );
    }
    // The IMU reads +g on z at rest.
    let tray = r.tray.as_ref().expect("simulated rig has an IMU");
    let az = tray.imu_accel[10..i1].iter().map(|a| a[2]).sum::<f64>() / (i1 - 10) as f64;
    assert!((az - 9.81).abs() < 0.1, "IMU z at rest {az:.3}");
}

#[test]
fn after_arrival_each_handle_holds_about_half() {
    for seed in 0..3 {
        let s = spec(&format!("arrive-{seed}"), [hard(2), soft(2)], 60 + seed);
        let out = run(&s);
        let r = &out.recording;
        assert_eq!(out.outcome.reached_goal, Some(2), "seed {seed}");
        let n = r.len();
        let i0 = n - (0.3 * r.sample_rate_hz) as usize;
        for k in 0..2 {
            let fz: f64 =
                r.handles[k].force[i0..].iter().map(|f| f[2]).sum::<f64>() / (n - i0) as f64;
            assert!(
                (fz - 10.3).abs() < 2.0,
                "seed {seed} partner {}: Fz {fz:.2}",
                k + 1
            );
        }
    }
}
