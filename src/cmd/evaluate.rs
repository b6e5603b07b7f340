//! `comanip evaluate`: the paper's metrics (section 3.3) of a trained model
//! on a dataset's test interactions (`--split none`: on every interaction),
//! as a table and optionally as JSON.

use std::path::PathBuf;

use anyhow::Context;
use recognizer::eval::evaluate;
use recognizer::pipeline::{Prepared, Split};
use recognizer::ModelFile;

/// Arguments of `comanip evaluate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dataset directory.
    #[arg(long)]
    pub data: PathBuf,
    /// Model file written by `comanip train`.
    #[arg(long)]
    pub model: PathBuf,
    /// Which trials are scored: `seeded` (the test interactions of the
    /// model's own 85/15 split, for the dataset it was trained on) or
    /// `none` (every trial, e.g. one imported recording the model never
    /// saw).
    #[arg(long, default_value = "seeded", value_name = "seeded|none")]
    pub split: Split,
    /// Also write the metrics as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mf = ModelFile::load(&args.model)?;
    let pipe = mf.pipeline;
    let trials = recognizer::load_dataset(&args.data)?;
    let prep = Prepared::with_split(&trials, &pipe.params, pipe.seed, args.split)?;
    let m = evaluate(&pipe, &trials, &prep)?;
    out!("{}", m.table())?;
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&m)?;
        dataset::atomic::write_atomic(path, json.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}
