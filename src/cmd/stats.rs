//! `comanip stats`: the fidelity report of a dataset (the `fidelity` crate):
//! per configuration class, how human the partners' forces, motion, timing
//! and gait are, each row beside its reference range (`docs/fidelity.md`).

use std::path::PathBuf;

use anyhow::Context;
use fidelity::{analyze, side_by_side, Definitions};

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
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let defs = Definitions::default();
    let report = |dir: &PathBuf| {
        analyze(dir, &defs).with_context(|| format!("cannot report on dataset {}", dir.display()))
    };
    let a = report(&args.data)?;
    let b = args.against.as_ref().map(report).transpose()?;
    let json = match &b {
        None => {
            out!("{}", a.table())?;
            serde_json::to_string_pretty(&a)?
        }
        Some(b) => {
            out!("{}", side_by_side(&a, b))?;
            serde_json::to_string_pretty(&serde_json::json!({ "data": a, "against": b }))?
        }
    };
    if let Some(path) = &args.json {
        dataset::atomic::write_atomic(path, format!("{json}\n").as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}
