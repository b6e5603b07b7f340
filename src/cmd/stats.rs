//! `comanip stats`: the fidelity report of a dataset (the `fidelity` crate):
//! per configuration class, how human the partners' forces, motion, timing
//! and gait are, each row beside its reference range (`docs/fidelity.md`).

use std::path::{Path, PathBuf};

use anyhow::Context;
use dataset::Dataset;
use fidelity::{measure_dataset, report_of, side_by_side, Definitions, Report, TrialMeasures};

/// Arguments of `comanip stats`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dataset directory (simulated or imported).
    #[arg(long)]
    pub data: PathBuf,
    /// Also write the full report as JSON to this file (with --against: both
    /// reports, as `{"data": ..., "against": ...}`).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// A second dataset to print side by side (e.g. a lab's recordings
    /// against the simulator's).
    #[arg(long)]
    pub against: Option<PathBuf>,
    /// Also write the measurements behind the rows, one CSV line per trial
    /// of --data (`fidelity::per_trial::COLUMNS`): which trials make a row
    /// fail.
    #[arg(long)]
    pub trials: Option<PathBuf>,
}

/// The dataset at `dir`, its trials' measurements and its report.
fn measure(
    dir: &Path,
    defs: &Definitions,
) -> anyhow::Result<(Dataset, Vec<TrialMeasures>, Report)> {
    let go = || -> fidelity::Result<_> {
        let ds = Dataset::open(dir)?;
        let m = measure_dataset(&ds, defs)?;
        let r = report_of(&ds, &m, defs);
        Ok((ds, m, r))
    };
    go().with_context(|| format!("cannot report on dataset {}", dir.display()))
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let defs = Definitions::default();
    let (ds, measures, a) = measure(&args.data, &defs)?;
    let b = args
        .against
        .as_ref()
        .map(|dir| measure(dir, &defs).map(|m| m.2))
        .transpose()?;
    let trials = args
        .trials
        .as_ref()
        .map(|_| fidelity::per_trial::csv(ds.trials(), &measures))
        .transpose()
        .context("cannot tabulate the trials")?;
    let (table, json) = match &b {
        None => (a.table(), serde_json::to_string_pretty(&a)?),
        Some(b) => (
            side_by_side(&a, b),
            serde_json::to_string_pretty(&serde_json::json!({ "data": a, "against": b }))?,
        ),
    };
    let json = format!("{json}\n");
    let mut files: Vec<(&Path, &[u8])> = Vec::new();
    if let Some(path) = &args.json {
        files.push((path, json.as_bytes()));
    }
    if let (Some(path), Some(bytes)) = (&args.trials, &trials) {
        files.push((path, bytes));
    }
    // The outputs go into place, all or none, before the table is printed:
    // an output that cannot be written is an error with nothing printed.
    dataset::atomic::write_all_atomic(&files).context("cannot write the report")?;
    out!("{table}")?;
    Ok(())
}
