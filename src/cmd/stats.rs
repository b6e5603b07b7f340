//! `comanip stats`: the fidelity report of a dataset (the `fidelity` crate):
//! per configuration class, how human the partners' forces, motion, timing
//! and gait are, each row beside its reference range (`docs/fidelity.md`).

use std::io::Write;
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
    dir: &PathBuf,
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
    // The outputs go into place before the table is printed: an output that
    // cannot be written is an error with nothing printed.
    write_all_or_none(&files)?;
    out!("{table}")?;
    Ok(())
}

/// Writes each `(path, bytes)` to its temporary sibling and renames them
/// into place only once all are written: a failure to write (a missing
/// folder, a full disk, a folder where a file should go) leaves none of the
/// outputs behind, nor a temporary file. Only a rename refused after an
/// earlier one succeeded (a permission changed in between) can leave the
/// earlier output in place.
fn write_all_or_none(files: &[(&Path, &[u8])]) -> anyhow::Result<()> {
    use dataset::atomic::{finish_atomic, temp_sibling, TempGuard};
    // The renames below can still fail one by one; a folder in the way is
    // the failure a user meets, so it is refused before anything is written.
    for (path, _) in files {
        if path.is_dir() {
            anyhow::bail!("cannot write {}: it is a folder", path.display());
        }
    }
    let mut staged = Vec::with_capacity(files.len());
    let mut guards = Vec::with_capacity(files.len());
    let mut result = Ok(());
    for (path, bytes) in files {
        let tmp = temp_sibling(path);
        guards.push(TempGuard::new(&tmp));
        let written = std::fs::File::create(&tmp).and_then(|mut f| f.write_all(bytes));
        staged.push(tmp.clone());
        if let Err(e) = written {
            result = Err(e).with_context(|| format!("cannot write {}", path.display()));
            break;
        }
    }
    if result.is_ok() {
        for ((path, _), tmp) in files.iter().zip(&staged) {
            finish_atomic(tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
        }
        return Ok(());
    }
    for tmp in &staged {
        let _ = std::fs::remove_file(tmp);
    }
    result
}
