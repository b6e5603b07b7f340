//! Shared fixtures: trial specs of the paper's layout.

use recording::{GoalConfig, Importance};
use sim::TrialSpec;

pub fn cfg(importance: Importance, goal: Option<usize>) -> GoalConfig {
    GoalConfig { importance, goal }
}

/// A trial with person 1 of class `person` toward `goal` and a study
/// partner 2 with goal `other` (the robot's own task goal).
pub fn spec(
    id: &str,
    person: Importance,
    goal: Option<usize>,
    other: usize,
    seed: u64,
) -> TrialSpec {
    let mut s = TrialSpec::new(
        id,
        [cfg(person, goal), cfg(Importance::Hard, Some(other))],
        seed,
    );
    s.max_duration = 20.0;
    s
}
