//! Reading and writing recordings: the dataset directory format (manifest +
//! one Parquet file per trial), the import of real recordings (CSV + a
//! mapping file in TOML), and the one temporary-file-then-rename helper of
//! the workspace ([`atomic`]).
//!
//! The plain types these read and write ([`recording::Recording`],
//! [`recording::GroundTruth`], [`recording::TrialMeta`], ...) live in the
//! `recording` crate, which has no I/O dependency: the simulator and the
//! virtual partners (`sim`, `agents`) build on them without compiling
//! Parquet, Arrow, CSV or TOML; the crates that touch files (`scenarios`,
//! `recognizer`, `fidelity`, `robot`, `experiments`, the binary) depend on
//! this one.
//!
//! Data flow:
//! ```text
//! simulator ──► (Recording, GroundTruth, TrialMeta) ──► DatasetWriter ──► DIR/
//! real CSV + mapping.toml ──► import ──► (Recording, TrialMeta) ──► DatasetWriter ──► DIR/
//! DIR/ ──► Dataset::open ──► Recording (+ Option<GroundTruth>) ──► recognizer
//! ```
//!
//! The on-disk format is documented in `docs/dataset-format.md`; its
//! reference implementation is [`directory`] (re-exported here: `Dataset`,
//! `DatasetWriter`, the column names).
#![warn(missing_docs)]

mod error;

pub mod atomic;
pub mod directory;
pub mod import;

pub use directory::*;
pub use error::{Error, Result};
