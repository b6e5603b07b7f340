//! `comanip import`: real recordings (one CSV per trial + a mapping TOML) into
//! a dataset directory, through `dataset::import` (see `docs/importing.md`).

use std::path::PathBuf;

use anyhow::Context as _;
use dataset::import::{self, ImportOptions, Mapping};

/// Arguments of `comanip import`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The mapping file (TOML): which column is which signal, units, frames,
    /// rates, goals, beep and per-trial metadata (see docs/importing.md).
    #[arg(long, value_name = "FILE.toml")]
    pub mapping: PathBuf,
    /// Output dataset directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replace an existing dataset directory.
    #[arg(long)]
    pub force: bool,
    /// Import the good files and list the bad ones (default: write nothing
    /// when any file is bad).
    #[arg(long)]
    pub skip_bad: bool,
    /// Import every `*.csv` file of this folder, sorted by name.
    #[arg(long, value_name = "DIR", conflicts_with = "csv")]
    pub csv_dir: Option<PathBuf>,
    /// The CSV files: one per trial (the file stem is the trial id), or with
    /// `[[part]]`s one per part (`<trial><suffix>.csv`).
    #[arg(value_name = "CSV", required_unless_present = "csv_dir")]
    pub csv: Vec<PathBuf>,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let start = std::time::Instant::now();
    let mapping = Mapping::from_file(&args.mapping)?;
    let files = match &args.csv_dir {
        Some(dir) => import::csv_files_in(dir)?,
        None => args.csv.clone(),
    };
    let summary = import::import_to_dataset(
        &mapping,
        &files,
        &args.out,
        ImportOptions {
            force: args.force,
            skip_bad: args.skip_bad,
        },
    )
    .with_context(|| format!("importing into {}", args.out.display()))?;
    for w in &summary.report.warnings {
        eprintln!("warning: {w}");
    }
    if !summary.report.failures.is_empty() {
        eprintln!(
            "skipped {} bad file(s) (--skip-bad):",
            summary.report.failures.len()
        );
        for f in &summary.report.failures {
            eprintln!("  {f}");
        }
    }
    let samples: usize = summary.manifest.trials.iter().map(|t| t.n_samples).sum();
    // trials = the groups of files (one file each, or one per [[part]])
    let (groups, ungrouped) = import::group_files(&mapping, &files);
    outln!(
        "imported {} of {} trials ({} samples at {} Hz) into {} in {:.2} s",
        summary.manifest.trials.len(),
        groups.len() + ungrouped.len(),
        samples,
        summary.manifest.sample_rate_hz,
        args.out.display(),
        start.elapsed().as_secs_f64()
    )?;
    Ok(())
}
