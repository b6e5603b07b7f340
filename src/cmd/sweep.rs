//! `comanip sweep`: robustness of the recognizer to one numeric study
//! parameter (trained at the study's value, tested at each listed value).

use anyhow::Context;
use experiments::run::Progress;
use experiments::study;
use std::path::PathBuf;

/// Arguments of `comanip sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dotted name of a numeric study parameter (e.g. `variability.gait_scale`).
    #[arg(long)]
    param: String,
    /// Comma-separated values to test at (e.g. `0,0.5,1,2,4`).
    #[arg(long)]
    values: String,
    #[command(flatten)]
    pub study: super::StudyArgs,
    /// Model.
    #[arg(long, default_value = "adaboost")]
    model: experiments::ModelKind,
    /// Output folder (table as CSV/JSON/Markdown, figure as PNG/SVG).
    #[arg(long, default_value = "results")]
    out: PathBuf,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let values = experiments::sweep::parse_values(&args.values)?;
    // Before minutes of simulation: the output folder can be written.
    experiments::io::probe_out_dir(&args.out)?;
    let progress = Progress::new("sweep");
    let loaded = study::load(&args.study.source())?;
    let seed = args.study.seed.unwrap_or_else(|| loaded.seed());
    let sweep = experiments::reproduce::sweep_study(
        &loaded,
        seed,
        &args.param,
        &values,
        args.model.name(),
        &progress,
    )?;
    experiments::report::write_sweep(&args.out, &sweep)
        .with_context(|| format!("writing into {}", args.out.display()))?;
    outln!("{}", sweep.table().to_markdown(None))?;
    Ok(())
}
