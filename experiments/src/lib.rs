//! Experiments: the ICMI'23 paper's tables and figures reproduced on a
//! simulated study, robustness sweeps over study parameters, and the
//! recognizer's regression reference.
//!
//! Data flow:
//! ```text
//! Study (scenarios) ──► simulate in memory (sim::run_trial, rayon) ──► Vec<(Recording, GroundTruth, TrialMeta)>
//!        │
//!        ▼  recognizer's train + evaluate per cell (model × feature set × window × reduction)
//! metrics (serde) ──► table::Table (markdown / CSV / JSON beside paper::… constants)
//!                 ──► plot::… (PNG + SVG, plotters)
//!                 ──► findings::Finding (holds / does not hold)
//! ```
//!
//! The writers ([`table`], [`plot`]) work on plain data and know nothing of
//! recordings ([`trial_plot`], the figure of one recorded trial, draws with
//! their palette and font); [`reproduce`] and [`sweep`] wire them to the simulator and
//! the recognizer. Every file is written to a temporary sibling first and
//! renamed into place ([`io`]).
#![warn(missing_docs)]

pub mod beyond;
pub mod closed_loop;
mod error;
pub mod findings;
pub mod io;
pub mod paper;
pub mod plot;
pub mod regression;
pub mod report;
pub mod reproduce;
pub mod results;
pub mod run;
pub mod study;
pub mod sweep;
pub mod table;
pub mod tables;
pub mod traces;
pub mod transfer;
pub mod trial_plot;

pub use classifiers::{ModelKind, ModelParams};
pub use error::{Error, Result};
