//! Integration tests of the fidelity report: synthetic studies written as
//! real dataset folders (recording's `DatasetWriter`), read back and
//! reported on. One binary, modules by behaviour.

mod common;
mod datasets;
mod rows_catch_what_they_must;
