//! A human-like synthetic study passes the rows it is built to pass, and
//! each defect a row exists for makes that row fail: force steps, a spinning
//! tray, a pure sinusoidal gait, cadence falling with speed, long
//! negotiations, forces that do not follow the intent.

use fidelity::synthetic::{Carry, Push};
use fidelity::{analyze, Block, ConfigClass, Definitions, Report, Status};

use crate::common::{pull_apart, study, write};

fn report_of(carries: &[Carry]) -> Report {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("d");
    write(&d, carries, true);
    analyze(&d, &Definitions::default()).unwrap()
}

fn status(r: &Report, block: Block, id: &str) -> Status {
    r.row(block, id)
        .unwrap_or_else(|| panic!("no row {id} in {block:?}"))
        .status
}

const CONFLICT: Block = Block::Class(ConfigClass::DifferentHardSoft);

#[test]
fn a_humanlike_synthetic_study_passes_its_rows() {
    let r = report_of(&study(6));
    for id in [
        "force_step_within",
        "force_step_max",
        "force_rate_p99",
        "tray_accel_peak",
        "yaw_within_60",
        "yaw_rate_peak",
        "concession_latency",
        "dragged_time",
        "follower_latency",
        "stand_still",
        "timed_out",
        "idle_quiet",
        "reaction_truth",
        "gait_freq",
        "gait_slope",
        "gait_harmonic",
        "rest_noise_beta",
    ] {
        assert_eq!(
            status(&r, Block::All, id),
            Status::Pass,
            "{id}\n{}",
            r.table()
        );
    }
    for id in [
        "stretch_peak",
        "exchange_duration",
        "single_exchange",
        "negotiation_duration",
        "pulses_before_concession",
        "first_round",
    ] {
        assert_eq!(
            status(&r, CONFLICT, id),
            Status::Pass,
            "{id}\n{}",
            r.table()
        );
    }
    assert_eq!(
        status(&r, Block::Class(ConfigClass::SameHardHard), "stretch_peak"),
        Status::Pass
    );
    // The pooled stretch rows: in the `all` block only, over the conflicts
    // and over the same-goal dyads.
    for id in ["stretch_peak_conflicts", "stretch_peak_same_goal"] {
        assert_eq!(
            status(&r, Block::All, id),
            Status::Pass,
            "{id}\n{}",
            r.table()
        );
        assert!(r.row(CONFLICT, id).is_none(), "{id} in a class block");
    }
    let pooled = r.row(Block::All, "stretch_peak_conflicts").unwrap();
    let class = r.row(CONFLICT, "stretch_peak").unwrap();
    assert!(pooled.n >= class.n && pooled.n < r.row(Block::All, "stretch_peak").unwrap().n);
}

#[test]
fn force_steps_fail_the_band_limit_rows() {
    let mut carries = study(4);
    for c in &mut carries {
        // A sawtooth of one-sample steps of 3 N, as in the issue.
        for j in 0..6 {
            let t = 3.0 + 0.3 * f64::from(j);
            c.pushes.push(Push {
                partner: 0,
                from: t,
                to: t + 0.15,
                force: [3.0, 0.0],
                ramp_s: 0.0,
            });
        }
    }
    let r = report_of(&carries);
    assert_eq!(status(&r, Block::All, "force_step_within"), Status::Fail);
    let max = r.row(Block::All, "force_step_max").unwrap();
    assert_eq!(max.status, Status::Pass, "3 N steps are under 4 N");
    assert!((max.value.unwrap() - 3.0).abs() < 0.3);
}

#[test]
fn a_spinning_tray_fails_the_yaw_rows() {
    let mut carries = study(4);
    for c in carries.iter_mut().step_by(2) {
        c.yaw_turn_deg = 160.0;
        c.walk_s = 1.5;
    }
    let r = report_of(&carries);
    assert_eq!(status(&r, Block::All, "yaw_within_60"), Status::Fail);
    let row = r.row(Block::All, "yaw_within_60").unwrap();
    assert!((row.value.unwrap() - 50.0).abs() < 1e-9, "{row:?}");
    assert_eq!(status(&r, Block::All, "yaw_rate_peak"), Status::Fail);
}

#[test]
fn a_sinusoidal_gait_that_ignores_speed_fails_the_gait_rows() {
    let mut carries = study(6);
    let n = carries.len() as f64;
    for (i, c) in carries.iter_mut().enumerate() {
        c.gait_h2 = 0.0;
        c.hold_n = 0.0;
        // Cadence falls as speed rises (walk_s shrinks along the study).
        c.step_hz = 1.5 - 0.3 * i as f64 / n;
    }
    let r = report_of(&carries);
    assert_eq!(status(&r, Block::All, "gait_harmonic"), Status::Fail);
    assert_eq!(status(&r, Block::All, "gait_slope"), Status::Fail);
    assert_eq!(status(&r, Block::All, "gait_freq"), Status::Pass);
    // Without the hold fluctuation the rest noise is the white sensor noise.
    assert_eq!(status(&r, Block::All, "rest_noise_beta"), Status::Fail);
}

#[test]
fn long_negotiations_and_forces_that_ignore_the_intent_fail() {
    let mut carries = study(4);
    for c in carries.iter_mut().filter(|c| c.id.starts_with("conf")) {
        // Three 15 N exchanges a second apart before the concession, which
        // now comes at 5.5 s; the force never turns toward the new goal.
        c.pushes.clear();
        for j in 0..3 {
            let t = 2.0 + 1.2 * f64::from(j);
            c.pushes.extend(pull_apart(t, t + 0.6, 7.5, 0.2));
        }
        c.intents[1] = vec![(1.8, 1), (5.5, 3)];
        c.pushes.push(Push {
            partner: 1,
            from: 5.5,
            to: 12.0,
            force: [-3.0, -3.0],
            ramp_s: 0.2,
        });
        c.walk_at = 5.8;
        c.duration = c.walk_at + c.walk_s + 1.0;
    }
    let r = report_of(&carries);
    for id in [
        "single_exchange",
        "negotiation_duration",
        "pulses_before_concession",
    ] {
        assert_eq!(
            status(&r, CONFLICT, id),
            Status::Fail,
            "{id}\n{}",
            r.table()
        );
    }
    assert_eq!(status(&r, Block::All, "concession_latency"), Status::Fail);
    // Every conflict's partner never turned: the median latency is infinite,
    // and the JSON report still reads back.
    let lat = r.row(CONFLICT, "concession_latency").unwrap();
    assert_eq!(lat.detail["median_s"], f64::INFINITY);
    let text = serde_json::to_string(&r).unwrap();
    assert!(text.contains("\"median_s\":\"inf\""), "{text}");
    let back: Report = serde_json::from_str(&text).unwrap();
    assert_eq!(back.row(CONFLICT, "concession_latency"), Some(lat));
    // The tray stood still with goal labels for seconds.
    assert_eq!(status(&r, Block::All, "stand_still"), Status::Fail);
}

#[test]
fn a_follower_committing_before_the_motion_or_long_after_it_fails_the_latency_row() {
    let follower_block = Block::Class(ConfigClass::HardFollower);
    let with_commit = |at: fn(&Carry) -> f64| {
        let mut carries = study(4);
        for c in carries.iter_mut().filter(|c| c.id.starts_with("foll")) {
            c.intents[1] = vec![(at(c), 2)];
        }
        report_of(&carries)
    };
    // At the beep, before anything moved: no reaction to a motion.
    let early = with_commit(|c| c.beep + 0.05);
    // Two seconds into the walk: far slower than a choice reaction.
    let late = with_commit(|c| c.walk_at + 2.0);
    for (r, what) in [(&early, "early"), (&late, "late")] {
        assert_eq!(
            status(r, follower_block, "follower_latency"),
            Status::Fail,
            "{what}\n{}",
            r.table()
        );
    }
    let early_latency = early.row(follower_block, "follower_latency").unwrap();
    assert!(early_latency.value.unwrap() < 0.0, "{early_latency:?}");
}

#[test]
fn the_outcome_rows_count_third_goals_and_hard_partners_that_lost() {
    // The conflicts are hard g3 against soft g1; of four, one is set down
    // at g3, one at g1 (the hard partner lost), one at g2 (neither's goal)
    // and one times out.
    let mut carries = study(4);
    let outcomes = [Some(3), Some(1), Some(2), None];
    for (c, reached) in carries
        .iter_mut()
        .filter(|c| c.id.starts_with("conf"))
        .zip(outcomes)
    {
        c.reached_goal = reached;
        c.timed_out = reached.is_none();
    }
    let r = report_of(&carries);
    let third = r.row(CONFLICT, "third_goal").unwrap();
    assert_eq!(third.status, Status::Info);
    // Of the three set down at a goal, one at a third.
    assert_eq!(third.n, 3);
    assert!(
        (third.value.unwrap() - 100.0 / 3.0).abs() < 1e-9,
        "{third:?}"
    );
    // Of four hard partners, one reached its goal (a time-out reaches none).
    let hard = r.row(CONFLICT, "hard_reached").unwrap();
    assert_eq!(hard.n, 4);
    assert!((hard.value.unwrap() - 25.0).abs() < 1e-9, "{hard:?}");
    // Same-goal trials are not conflicts: the "all" block counts the same.
    assert_eq!(r.row(Block::All, "third_goal").unwrap().n, 3);
}
