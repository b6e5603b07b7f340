//! The one integration-test binary of the `sim` package: each module is one
//! behaviour of the simulated rig, proved on the recorded signals (formerly
//! one test binary each; every binary linked rapier, arrow and parquet, so one
//! binary links once). `common` holds the spec builders and measurements the
//! modules share.

mod common;
mod conceding_partner_is_dragged;
mod conflicts_stretch_the_tray;
mod dyads_reach_their_goal;
mod gait_shows_in_the_vertical_force;
mod holding_carries_half_the_weight;
mod layouts_and_failures;
mod nobody_moves_before_reacting;
mod probe;
mod same_spec_same_bytes;
