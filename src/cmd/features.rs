//! `comanip features`: the sampled feature windows of a dataset as CSV
//! (`trial,participant,split,label,<feature names...>`).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context;
use recognizer::pipeline::{sample_windows, Prepared, Split, Use};
use recognizer::PipelineParams;

/// Arguments of `comanip features`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dataset directory.
    #[arg(long)]
    pub data: PathBuf,
    /// Feature set: 1, 2, 3 (the paper's) or relative (layout free: one
    /// block of features per candidate goal).
    #[arg(long, default_value = "1")]
    pub feature_set: String,
    /// Window length in samples.
    #[arg(long, default_value_t = 60)]
    pub window: usize,
    /// Label source: pipeline or truth.
    #[arg(long, default_value = "pipeline")]
    pub labels: String,
    /// Seed of the split and the sampling.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// `seeded` (85/15 split by interaction, rows marked train or test) or
    /// `none` (every trial is a test trial: one recording can be exported).
    #[arg(long, default_value = "seeded", value_name = "seeded|none")]
    pub split: Split,
    /// CSV file to write.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let params =
        PipelineParams::with_options(&args.feature_set, args.window, "none", &args.labels)?;
    let trials = recognizer::load_dataset(&args.data)?;
    let prep = Prepared::with_split(&trials, &params, args.seed, args.split)?;
    let names = params.features.feature_names(prep.n_goals());
    let mut s = String::from("trial,participant,split,label");
    for n in &names {
        s.push(',');
        s.push_str(n);
    }
    s.push('\n');
    let mut n_rows = 0;
    for (test, usage, split) in [(false, Use::Train, "train"), (true, Use::Test, "test")] {
        let pos = prep.positions(test);
        if pos.is_empty() {
            continue; // --split none: no training trials
        }
        let ws = sample_windows(&trials, prep.instances(), &pos, &params, args.seed, usage)?;
        for i in 0..ws.len() {
            let t = &trials[ws.trial[i] as usize];
            let _ = write!(s, "{},{},{split},{}", t.meta.id, ws.partner[i] + 1, ws.y[i]);
            for v in ws.row(i) {
                let _ = write!(s, ",{v}");
            }
            s.push('\n');
        }
        n_rows += ws.len();
    }
    dataset::atomic::write_atomic(&args.out, s.as_bytes())
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    outln!(
        "wrote {n_rows} windows x {} features to {}",
        names.len(),
        args.out.display()
    )?;
    Ok(())
}
