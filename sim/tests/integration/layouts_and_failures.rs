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
