//! The one integration-test binary of the `recognizer` package: each module is
//! one behaviour (formerly one test binary each; every binary linked the
//! whole dependency tree, so one binary links once).

mod common;
mod layout_free_model_transfers;
mod online_matches_offline;
mod pipeline_learns_synthetic_goals;
mod rotation_invariance;
