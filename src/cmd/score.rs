//! `comanip score`: the metrics of `comanip evaluate` for predictions made
//! by any recognizer (Python, MATLAB, a neural network), read from a CSV
//! file with columns `trial,t,partner,label`: against the pipeline's labels
//! always, against the simulator's true intent too when every trial has
//! ground truth. What a row means, the checks and the scoring are
//! `recognizer::predictions` (this is its command-line glue).

use std::path::PathBuf;

use anyhow::Context;
use recognizer::annotate::LabelSource;
use recognizer::pipeline::Split;
use recognizer::predictions::{Predictions, ScoreOptions};

/// Arguments of `comanip score`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dataset directory.
    #[arg(long)]
    pub data: PathBuf,
    /// Predictions CSV: columns `trial,t,partner,label` (one row per sample
    /// or per change of label).
    #[arg(long, value_name = "FILE.csv")]
    pub predictions: PathBuf,
    /// Which trials are scored: `none` (every trial) or `seeded` (the test
    /// interactions of the seeded 85/15 split, as `train --seed` makes it).
    #[arg(long, default_value = "none", value_name = "seeded|none")]
    pub split: Split,
    /// Seed of the split and of the window sampling (as `train --seed`).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Window length in samples of the test windows (as `train --window`).
    #[arg(long, default_value_t = 60)]
    pub window: usize,
    /// Majority-voting buffer in samples applied to the predictions before
    /// the signal-level metrics (1: no voting).
    #[arg(long, default_value_t = 25)]
    pub vote_buffer: usize,
    /// Also write the metrics as JSON (`{"pipeline": ..., "truth": ...}`).
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let trials = recognizer::load_dataset(&args.data)?;
    let opts = ScoreOptions {
        split: args.split,
        seed: args.seed,
        window: args.window,
        vote_buffer: args.vote_buffer,
    };
    let predictions = Predictions::read(&args.predictions, &trials, &opts)?;
    let pipeline = predictions.score(&trials, &opts, LabelSource::Pipeline)?;
    outln!("scored against the pipeline's labels (the paper's annotation):")?;
    out!("{}", pipeline.table())?;
    let truth = if trials.iter().all(|t| t.truth.is_some()) {
        let m = predictions.score(&trials, &opts, LabelSource::Truth)?;
        outln!("\nscored against the simulator's true intent:")?;
        out!("{}", m.table())?;
        Some(m)
    } else {
        outln!("\n(no ground truth in this dataset: truth-based metrics skipped)")?;
        None
    };
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&serde_json::json!({
            "pipeline": pipeline,
            "truth": truth,
        }))?;
        dataset::atomic::write_atomic(path, json.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}
