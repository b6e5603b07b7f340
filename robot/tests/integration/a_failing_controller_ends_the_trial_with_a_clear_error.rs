//! A controller that returns NaN or panics ends the trial with an error that
//! names the controller and the time; no dataset is written. A controller
//! whose log columns clash with the log's is refused before it runs.

use recording::Importance;
use robot::closed_loop::run_with_controller;
use robot::controller::{Command, Controller, Observation};
use robot::{ControllerSpec, RobotParams};

use crate::common::spec;

struct Faulty {
    at: f64,
    panic: bool,
}

impl Controller for Faulty {
    fn name(&self) -> String {
        if self.panic { "panicky" } else { "nan-maker" }.into()
    }
    fn step(&mut self, obs: &Observation) -> Command {
        if obs.time >= self.at {
            if self.panic {
                panic!("controller bug at {}", obs.time);
            }
            return Command {
                lead: [f64::NAN, 0.0],
            };
        }
        Command::FOLLOW
    }
    fn target(&self) -> Option<usize> {
        None
    }
}

#[test]
fn nan_and_panic_name_the_controller_and_the_time() {
    let s = spec("faulty", Importance::Hard, Some(2), 2, 61);
    for panic in [false, true] {
        let c = Box::new(Faulty { at: 1.5, panic });
        let Err(e) = run_with_controller(&s, &RobotParams::default(), c, &ControllerSpec::Follower)
        else {
            panic!("the trial must fail");
        };
        let msg = e.to_string();
        let name = if panic { "panicky" } else { "nan-maker" };
        assert!(msg.contains(name), "{msg}");
        assert!(msg.contains("t = 1.5"), "{msg}");
        assert!(msg.contains("trial `faulty`"), "{msg}");
        if panic {
            assert!(msg.contains("panicked: controller bug"), "{msg}");
        } else {
            assert!(msg.contains("non-finite"), "{msg}");
        }
        match e {
            robot::Error::Sim(sim::Error::Driver { partner, .. }) => assert_eq!(partner, 2),
            other => panic!("unexpected error {other:?}"),
        }
    }
}

/// A controller whose own log columns repeat the log's (`lead_x`) or each
/// other is refused before the trial runs, naming the controller and the
/// column.
struct Clashing(Vec<&'static str>);

impl Controller for Clashing {
    fn name(&self) -> String {
        "clashing".into()
    }
    fn step(&mut self, _obs: &Observation) -> Command {
        Command::FOLLOW
    }
    fn target(&self) -> Option<usize> {
        None
    }
    fn state_names(&self) -> Vec<&'static str> {
        self.0.clone()
    }
    fn state(&self, out: &mut Vec<f64>) {
        out.extend(self.0.iter().map(|_| 0.0));
    }
}

#[test]
fn a_controller_state_column_that_repeats_a_log_column_is_refused() {
    let s = spec("clash", Importance::Hard, Some(2), 2, 62);
    for (names, clash) in [
        (vec!["lead_x", "mine"], "lead_x"),
        (vec!["mine", "other", "mine"], "mine"),
    ] {
        let c = Box::new(Clashing(names));
        let Err(e) = run_with_controller(&s, &RobotParams::default(), c, &ControllerSpec::Follower)
        else {
            panic!("the trial must be refused");
        };
        let msg = e.to_string();
        assert!(msg.contains("controller.clashing.state_names"), "{msg}");
        assert!(msg.contains(&format!("`{clash}`")), "{msg}");
    }
    // Distinct names run.
    let c = Box::new(Clashing(vec!["mine", "other"]));
    let t = run_with_controller(&s, &RobotParams::default(), c, &ControllerSpec::Follower).unwrap();
    assert_eq!(t.log.extra_names, ["mine", "other"]);
}
