//! The one integration-test binary of the `dataset` package: each module is
//! one behaviour (formerly one test binary each; every binary linked the
//! whole dependency tree, so one binary links once).

mod dataset_round_trip;
mod import_invariants;
mod import_kth_style_rig;
mod import_names_bad_files;
mod import_resamples_known_signals;
mod import_writes_a_dataset;
