//! The robot never applies more than its force limit nor commands more than
//! its speed limit, in every control step, even in a conflict against a hard
//! person (where the servo would want more) and with tight limits.

use recording::Importance;
use robot::controller::LeaderGoal;
use robot::{run_robot_trial, ControllerSpec, RobotParams};

use crate::common::spec;

/// Runs the limit cases with the default limits, tight speed limits and a
/// tight force limit, asserting the limits at every control step; returns
/// whether any step's force saturated and whether any reference speed
/// reached its limit.
fn run_limit_cases() -> (bool, bool) {
    let tight = RobotParams {
        max_force: 16.0,
        max_speed: 0.35,
        lead_speed: 0.3,
        ..RobotParams::default()
    };
    // The lowest force limit a robot may have (1.5 x half the tray's
    // weight, 15.45 N) with the default speeds: the conflict against a hard
    // person needs more (16.1 N at the default limits).
    let weak = RobotParams {
        max_force: 15.5,
        ..RobotParams::default()
    };
    let cases = [
        // A hard person toward g1, the robot leading to the wrong goal.
        (
            spec("lim-conflict", Importance::Hard, Some(1), 3, 11),
            ControllerSpec::Leader(LeaderGoal::Wrong),
        ),
        // A follower person dragged along by the robot.
        (
            spec("lim-follow", Importance::Follower, None, 2, 12),
            ControllerSpec::Leader(LeaderGoal::Own),
        ),
        // A hard person pushing a pure-admittance robot.
        (
            spec("lim-admit", Importance::Hard, Some(3), 3, 13),
            ControllerSpec::Follower,
        ),
    ];
    let mut saturated_somewhere = false;
    let mut speed_reached = false;
    for (s, cs) in &cases {
        for p in [RobotParams::default(), tight.clone(), weak.clone()] {
            let t = run_robot_trial(s, &p, cs, None).unwrap();
            assert!(
                t.max_force <= p.max_force * (1.0 + 1e-12),
                "{} {}: {} N > {} N",
                s.id,
                cs.name(),
                t.max_force,
                p.max_force
            );
            assert!(
                t.max_reference_speed <= p.max_speed * (1.0 + 1e-12),
                "{}: {} m/s",
                s.id,
                t.max_reference_speed
            );
            speed_reached |= t.max_reference_speed >= p.max_speed * (1.0 - 1e-9);
            for r in &t.log.rows {
                assert!(
                    r.force <= p.max_force * (1.0 + 1e-12),
                    "t={} {}",
                    r.time,
                    r.force
                );
                assert!(r.v_ref[0].hypot(r.v_ref[1]) <= p.max_speed * (1.0 + 1e-12));
                saturated_somewhere |= r.saturated;
            }
            // The logged robot force (sensor noise aside) stays within the
            // limit too: the dataset shows what the robot did.
            let f = &t.output.recording.handles[1].force;
            let peak = f
                .iter()
                .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
                .fold(0.0, f64::max);
            assert!(peak <= p.max_force + 3.0, "{}: logged {peak} N", s.id);
        }
    }
    (saturated_somewhere, speed_reached)
}

#[test]
fn force_and_speed_limits_hold_in_a_conflict_and_in_free_carrying() {
    run_limit_cases();
}

#[test]
fn the_tight_limits_are_reached() {
    // Both clamps are exercised: some step's force saturates and some
    // reference speed reaches its limit.
    let (force, speed) = run_limit_cases();
    assert!(force, "no control step saturated its force");
    assert!(speed, "no reference speed reached its limit");
}

/// At either control rate the robot's log runs at that rate and a dyad
/// reaches its goal. The robot leads to the person's goal (the oracle
/// leader): a pure-admittance robot (`follower`) is too heavy for a person
/// to walk to a goal within the time limit (`results/README.md`: success 0
/// of 251 hard people on the default study), so it cannot show that the
/// loop carries the tray at both rates.
#[test]
fn both_control_rates_run() {
    let s = spec("rate", Importance::Hard, Some(2), 2, 21);
    for rate in [200.0, 1000.0] {
        let p = RobotParams {
            control_rate_hz: rate,
            ..RobotParams::default()
        };
        let t = run_robot_trial(&s, &p, &ControllerSpec::Leader(LeaderGoal::Person), None).unwrap();
        let dt = t.log.rows[1].time - t.log.rows[0].time;
        assert!((dt - 1.0 / rate).abs() < 1e-9, "{rate}: {dt}");
        assert_eq!(t.output.outcome.reached_goal, Some(2), "{rate} Hz");
    }
}
