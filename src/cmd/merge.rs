//! `comanip merge`: join the shards of a sharded `simulate` run into one
//! dataset, equal byte for byte to the unsharded run (`scenarios::shard`).

use std::path::PathBuf;

/// Arguments of `comanip merge`.
#[derive(Debug, clap::Args)]
#[command(
    about = "Merge the shards of a `simulate --shard I/N` run into one dataset",
    long_about = "Merge the shards of a `simulate --shard I/N` run into one dataset, equal byte \
                  for byte to the same run without --shard (trial files are copied, the \
                  manifest is rebuilt from the shards' own text).\n\n\
                  Every shard of the run must be given, once, in any order (e.g. `S/shard-*`); \
                  shards of different runs (study, seed, --set, --trials, N) are refused. See \
                  deploy/README.md for running the shards as a Slurm array job or a Kubernetes \
                  Indexed Job."
)]
pub struct Args {
    /// Output dataset directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replace an existing dataset at --out.
    #[arg(long)]
    pub force: bool,
    /// The shard folders (each written by `comanip simulate --shard I/N`).
    #[arg(value_name = "SHARD", required = true)]
    pub shards: Vec<PathBuf>,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let summary = scenarios::merge_shards(&args.shards, &args.out, args.force)?;
    outln!(
        "merged {} shards ({} trials) into {} ({} bytes)",
        summary.shards,
        summary.manifest.trials.len(),
        args.out.display(),
        summary.bytes
    )?;
    Ok(())
}
