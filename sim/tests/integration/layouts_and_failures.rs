//! Goal count and layout are parameters; bad specs and exploding states are
//! named errors, never NaNs or panics.
use super::common::*;
use sim::Error;

#[test]
fn five_goals_run_and_are_reached() {
    let mut s = spec("five", [hard(4), soft(4)], 800);
    s.goals = sim::goals_at(2.4, &[-60.0, -30.0, 0.0, 30.0, 60.0]);
    let out = run(&s);
    assert_eq!(out.recording.n_goals(), 5);
    assert_eq!(out.outcome.reached_goal, Some(4));
    assert!(out.truth.intent[0]
        .iter()
        .any(|l| l.goal_index() == Some(4)));
}

#[test]
fn two_goals_at_other_angles_run() {
    let mut s = spec("two", [hard(1), soft(2)], 801);
    s.goals = sim::goals_at(3.0, &[-25.0, 25.0]);
    let out = run(&s);
    assert_eq!(out.recording.n_goals(), 2);
    assert_eq!(out.outcome.reached_goal, Some(1));
}

#[test]
fn absurd_stiffness_is_a_named_instability() {
    let mut s = spec("boom", [hard(2), hard(2)], 802);
    s.traits[0].stiffness_vertical = 5.0e7;
    match sim::run_trial(&s) {
        Err(Error::Unstable { trial, time, what }) => {
            assert_eq!(trial, "boom");
            assert!(
                time.is_finite() && time >= -s.protocol.preroll_time() && time < s.max_duration,
                "{time}"
            );
            assert!(!what.is_empty());
        }
        other => panic!("expected an instability error, got {other:?}"),
    }
}

#[test]
fn bad_specs_name_the_field() {
    let mut s = spec("bad", [hard(4), soft(1)], 803);
    let e = sim::run_trial(&s).unwrap_err().to_string();
    assert!(e.contains("partners[0].goal"), "{e}");
    s.partners = [follower(), hard(1)];
    s.partners[0].goal = Some(1);
    let e = sim::run_trial(&s).unwrap_err().to_string();
    assert!(e.contains("partners[0].goal"), "{e}");
    s.partners = [hard(1), hard(1)];
    s.rig.log_rate_hz = 300.0;
    let e = sim::run_trial(&s).unwrap_err().to_string();
    assert!(e.contains("rig.log_rate_hz"), "{e}");
    s.rig.log_rate_hz = 200.0;
    s.traits[1].peak_speed = f64::NAN;
    let e = sim::run_trial(&s).unwrap_err().to_string();
    assert!(e.contains("peak_speed") && e.contains("partner 2"), "{e}");
}

#[test]
fn no_nan_in_any_output() {
    let out = run(&spec("finite", [hard(1), hard(3)], 804));
    let r = &out.recording;
    for h in &r.handles {
        for v in h.force.iter().chain(&h.position).chain(&h.velocity) {
            assert!(v.iter().all(|x| x.is_finite()));
        }
    }
    assert_eq!(out.truth.intent[0].len(), r.len());
    assert_eq!(out.truth.phase[1].len(), r.len());
}

/// The paper's layout turned with the start: same people, same seed, the
/// start pose and the goals rotated by `heading` about `start`.
fn turned(
    id: &str,
    partners: [recording::GoalConfig; 2],
    seed: u64,
    heading: f64,
) -> sim::TrialSpec {
    let mut s = spec(id, partners, seed);
    s.start = sim::StartPose {
        position: [0.7, -0.4],
        heading_deg: heading,
    };
    s.goals = goals_around(&s.start, &[-40.0, 0.0, 40.0]);
    s
}

/// Goals `g1`, `g2`, ... 2.4 m from `start`, at `angles` (degrees) off its
/// heading.
fn goals_around(start: &sim::StartPose, angles: &[f64]) -> Vec<recording::Goal> {
    angles
        .iter()
        .enumerate()
        .map(|(i, &a)| recording::Goal {
            name: format!("g{}", i + 1),
            position: start.ahead(2.4, a),
        })
        .collect()
}

#[test]
fn a_rotated_start_turns_the_whole_trial() {
    let straight = run(&spec("straight", [hard(3), soft(3)], 810));
    let out = run(&turned("turned", [hard(3), soft(3)], 810, 60.0));
    assert_eq!(out.outcome.reached_goal, Some(3));
    assert_eq!(straight.outcome.reached_goal, Some(3));
    // The tray starts at the start position, long axis across the heading:
    // partner 1's handle is on the right of the heading.
    let (p0, p1) = (
        out.recording.handles[0].position[0],
        out.recording.handles[1].position[0],
    );
    let mid = [0.5 * (p0[0] + p1[0]), 0.5 * (p0[1] + p1[1])];
    assert!(
        (mid[0] - 0.7).abs() < 0.01 && (mid[1] + 0.4).abs() < 0.01,
        "{mid:?}"
    );
    let h = 60f64.to_radians();
    let right = [h.sin(), -h.cos()];
    let side = (p0[0] - mid[0]) * right[0] + (p0[1] - mid[1]) * right[1];
    assert!(side > 0.3, "partner 1 is {side} m to the right");
    // Rotating the start and the goals together gives the same trial up to
    // the float rounding of the rotated physics: the same goal, a similar
    // duration and the same path relative to the start.
    let (a, b) = (straight.recording.len() as f64, out.recording.len() as f64);
    assert!((a - b).abs() / a < 0.1, "durations {a} and {b} samples");
    let end = |o: &sim::TrialOutput| {
        let r = &o.recording;
        let n = r.len() - 1;
        let (p, q) = (r.handles[0].position[n], r.handles[1].position[n]);
        [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])]
    };
    let e = end(&out);
    let rel = [e[0] - 0.7, e[1] + 0.4];
    let back = [
        rel[0] * h.cos() + rel[1] * h.sin(),
        -rel[0] * h.sin() + rel[1] * h.cos(),
    ];
    let es = end(&straight);
    assert!(
        (back[0] - es[0]).hypot(back[1] - es[1]) < 0.25,
        "end {back:?} (turned back) against {es:?}"
    );
}

#[test]
fn goals_behind_the_dyad_are_reached_after_a_turn() {
    let mut s = turned("behind", [hard(2), follower()], 811, 30.0);
    // g1 to the right, g2 behind, g3 to the left of the start heading.
    s.goals = goals_around(&s.start, &[-90.0, 180.0, 90.0]);
    s.max_duration = 30.0;
    let out = run(&s);
    assert_eq!(out.outcome.reached_goal, Some(2), "{:?}", out.outcome);
}

#[test]
fn a_start_heading_beyond_the_partner_model_is_refused() {
    let mut s = spec("far", [hard(2), soft(2)], 812);
    s.start.heading_deg = 120.0;
    let e = sim::run_trial(&s).unwrap_err().to_string();
    assert!(e.contains("start.heading_deg") && e.contains("80"), "{e}");
}

/// The text a chain printer (`anyhow`'s `{:#}`, which `comanip` uses) shows:
/// the error's own text, then each `source()` in turn, joined by ": ".
fn chain_text(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        text.push_str(": ");
        text.push_str(&c.to_string());
        cause = c.source();
    }
    text
}

#[test]
fn a_partner_error_prints_its_cause_once() {
    // Refused by the spec check and, past it, by the partner's constructor:
    // both paths build `Error::Partner`.
    let mut s = spec("once", [hard(1), soft(2)], 804);
    s.traits[1].peak_speed = -1.0;
    let e = sim::run_trial(&s).unwrap_err();
    assert!(matches!(e, Error::Partner { partner: 2, .. }), "{e:?}");
    let text = chain_text(&e);
    assert_eq!(
        text.matches("partner trait `peak_speed` = -1").count(),
        1,
        "{text}"
    );
    assert_eq!(text.matches("trial `once`").count(), 1, "{text}");
}
