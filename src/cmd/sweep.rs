//! `comanip sweep`: robustness of the recognizer to one numeric study
//! parameter (trained at the study's value, tested at each listed value).

use anyhow::Context;
use experiments::run::Progress;
use experiments::study::{self, StudySource};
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
    /// Study file (default: the built-in `scenarios/studies/icmi23.toml`).
    #[arg(long, conflicts_with = "quick")]
    study: Option<PathBuf>,
    /// Use the built-in quick study.
    #[arg(long)]
    quick: bool,
    /// Seed of the run (default: the study's).
    #[arg(long)]
    seed: Option<u64>,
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
    let src = match (args.study, args.quick) {
        (Some(p), _) => StudySource::File(p),
        (None, true) => StudySource::Quick,
        (None, false) => StudySource::Default,
    };
    let progress = Progress::new("sweep");
    let loaded = study::load(&src)?;
    let seed = args.seed.unwrap_or_else(|| loaded.seed());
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
    println!("{}", sweep.table().to_markdown(None));
    Ok(())
}
