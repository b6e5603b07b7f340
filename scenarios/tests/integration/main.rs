//! The one integration-test binary of the `scenarios` package: each module is
//! one behaviour of the study files and the study runner (formerly one test
//! binary each; every binary linked rapier, arrow and parquet, so one binary
//! links once).

mod bad_study_files;
mod runner_writes_dataset;
mod study_files;
