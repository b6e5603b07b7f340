//! The robot crate's integration tests, one module per behaviour.

mod a_failing_controller_ends_the_trial_with_a_clear_error;
mod common;
mod robot_stays_within_its_limits;
mod the_closed_loop_run_writes_datasets_and_a_report;
mod the_robot_carries_with_each_controller;
