//! How human are the partners of a dataset? The fidelity report behind
//! `comanip stats`.
//!
//! The simulated study is only worth something if its virtual partners move
//! and push the way people do. This crate measures a dataset — simulated or
//! imported from a real rig, it reads only the dataset format — and sets
//! each measurement beside the range people show, with the source of that
//! range (`docs/fidelity.md`). The rows cover band-limited hand forces, tray
//! yaw, internal (stretch) force and push-pull exchanges, the agreement
//! between the simulator's ground truth and the physics, the idle phase and
//! reaction times, and the gait and noise spectra. Rows that need ground
//! truth are skipped, and say so, on data without it.
//!
//! ```text
//! Dataset ─► per trial (rayon): measure::measure_trial
//!              kinematics ─► force, stretch, idle, gait [+ truth]
//!         ─► Report::build: per block (all trials, each configuration class)
//!              rows::catalogue ─► value, range, PASS / FAIL / info / skip
//!         ─► Report::table | report::side_by_side | serde JSON
//! ```
//!
//! The crate depends on `recording` (the dataset format) and on
//! `recognizer` (its power indices and Algorithm 1, which define the
//! paper's idle span) only; never on the simulator or the agents, so the
//! same report runs on real recordings. Spectra use `rustfft`; everything
//! else (the measurements) is this crate's, since no crate computes them.
//!
//! Speed: the default study (619 trials, 200 Hz, ~10 s each) is measured in
//! a few seconds on two cores; most of it is Parquet decoding.
#![warn(missing_docs)]

pub mod class;
mod defs;
mod error;
pub mod force;
pub mod gait;
pub mod idle;
pub mod kinematics;
pub mod measure;
pub mod per_trial;
pub mod report;
pub mod rows;
pub mod spectrum;
pub mod stats;
pub mod stretch;
pub mod synthetic;
pub mod truth;

use std::path::Path;

use dataset::Dataset;
use rayon::prelude::*;

pub use class::{Block, ClassKind, ConfigClass};
pub use defs::Definitions;
pub use error::{Error, Result};
pub use measure::{measure_trial, TrialMeasures};
pub use report::{side_by_side, Report, Row, Status, Summary};

/// Measures every trial of an open dataset, in the manifest's order (in
/// parallel; the result does not depend on the thread count).
///
/// # Errors
///
/// Invalid definitions, an empty dataset, a trial that cannot be loaded or
/// measured.
pub fn measure_dataset(ds: &Dataset, defs: &Definitions) -> Result<Vec<TrialMeasures>> {
    defs.check()?;
    if ds.is_empty() {
        return Err(Error::Empty(ds.dir().display().to_string()));
    }
    ds.trials()
        .par_iter()
        .enumerate()
        .map(|(i, meta)| {
            let (rec, truth) = ds.load(i)?;
            measure_trial(meta, &rec, truth.as_ref().filter(|_| meta.has_truth), defs)
        })
        .collect()
}

/// The report of an open dataset's trials from their measurements
/// ([`measure_dataset`]).
#[must_use]
pub fn report_of(ds: &Dataset, measures: &[TrialMeasures], defs: &Definitions) -> Report {
    let name = ds.dir().display().to_string();
    Report::build(&name, &ds.manifest().source, measures, defs)
}

/// Measures every trial of an open dataset (in parallel; the result does not
/// depend on the thread count) and builds its report.
///
/// # Errors
///
/// As [`measure_dataset`].
pub fn analyze_dataset(ds: &Dataset, defs: &Definitions) -> Result<Report> {
    let measures = measure_dataset(ds, defs)?;
    Ok(report_of(ds, &measures, defs))
}

/// Opens the dataset folder `dir` and builds its report.
pub fn analyze(dir: impl AsRef<Path>, defs: &Definitions) -> Result<Report> {
    let ds = Dataset::open(dir.as_ref())?;
    analyze_dataset(&ds, defs)
}
