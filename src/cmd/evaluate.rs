//! `comanip evaluate`: the paper's metrics (section 3.3) of a trained model
//! on a dataset's test interactions, as a table and optionally as JSON.

use std::path::PathBuf;

use anyhow::Context;
use recognizer::eval::evaluate;
use recognizer::pipeline::Prepared;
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
    /// Also write the metrics as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mf = ModelFile::load(&args.model)?;
    let pipe = mf.pipeline;
    let trials = recognizer::load_dataset(&args.data)?;
    let prep = Prepared::new(&trials, &pipe.params, pipe.seed)?;
    let m = evaluate(&pipe, &trials, &prep)?;
    print!("{}", m.table());
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&m)?;
        recording::atomic::write_atomic(path, json.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}
