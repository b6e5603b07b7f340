//! `comanip simulate`: simulate a study into a dataset directory.

use std::path::PathBuf;

use scenarios::cli::{check_jobs, check_trials, load_study};
use scenarios::{run_range, run_shard, RunOptions};

/// Arguments of `comanip simulate`.
#[derive(Debug, clap::Args)]
#[command(
    about = "Simulate a study and write a dataset directory",
    long_about = "Simulate a study and write a dataset directory (manifest.json + one \
                  Parquet file per trial, see docs/dataset-format.md).\n\n\
                  Without --study the built-in default study (scenarios/studies/icmi23.toml, \
                  the paper's: 619 interactions) is used. The same study and seed give a \
                  byte-identical dataset for any --jobs."
)]
pub struct Args {
    /// Study file (TOML); default: the built-in icmi23 study.
    #[arg(long, value_name = "FILE")]
    pub study: Option<PathBuf>,
    /// Simulate only the first N interactions of the study (the same trials
    /// as in the full run).
    #[arg(long, value_name = "N")]
    pub trials: Option<usize>,
    /// Override the study's seed (recorded in the manifest).
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Override a numeric study parameter, e.g. `--set noise.mocap_sigma=1e-4`
    /// (repeatable; an unknown name lists the valid ones).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Worker threads (default: the number of available cores; at most 4 per
    /// core, and never more than there are trials).
    #[arg(long, value_name = "J")]
    pub jobs: Option<usize>,
    /// Write only shard I of N of the run (I from 0 to N-1, as Slurm's
    /// SLURM_ARRAY_TASK_ID and Kubernetes' JOB_COMPLETION_INDEX): the same
    /// trials, seeds and bytes as in the unsharded run, plus shard.json;
    /// `comanip merge` joins the shards (deploy/README.md).
    #[arg(long, value_name = "I/N")]
    pub shard: Option<scenarios::Shard>,
    /// Replace an existing dataset at --out.
    #[arg(long)]
    pub force: bool,
    /// Output dataset directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Human-readable byte count.
fn human_bytes(b: u64) -> String {
    let units = ["B", "KiB", "MiB", "GiB"];
    let mut v = b as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{b} B")
    } else {
        format!("{v:.1} {}", units[u])
    }
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let study = load_study(args.study.as_deref(), args.seed, &args.set)?;
    check_trials(args.trials, &study)?;
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let jobs = check_jobs(args.jobs, cores)?;
    let options = RunOptions {
        jobs,
        force: args.force,
        progress: true,
    };
    let summary = match args.shard {
        Some(shard) => run_shard(&study, args.trials, shard, &args.out, &options),
        None => run_range(
            &study,
            0..args.trials.unwrap_or(study.interactions),
            &args.out,
            &options,
        ),
    }
    .map_err(|e| {
        // A failing trial: say which study (and overrides) it came from.
        if matches!(e, scenarios::Error::Trial { .. }) {
            let mut from = format!("study `{}`", study.name);
            if let Some(p) = &args.study {
                from.push_str(&format!(" ({})", p.display()));
            }
            if !args.set.is_empty() {
                from.push_str(&format!(" with --set {}", args.set.join(" --set ")));
            }
            anyhow::Error::new(e).context(from)
        } else {
            e.into()
        }
    })?;
    let of = match args.shard {
        Some(s) => format!(
            "shard {s} ({} trials, indices {}..{}) of ",
            summary.manifest.trials.len(),
            summary.manifest.trials.first().map_or(0, |t| t.index),
            summary.manifest.trials.last().map_or(0, |t| t.index + 1)
        ),
        None => format!("{} trials of ", summary.manifest.trials.len()),
    };
    outln!(
        "simulated {of}study `{}` (seed {}): {} timed out; {:.1} s wall, \
         {:.0} s simulated (real-time factor {:.0}x), {} on disk in {}",
        study.name,
        study.seed,
        summary.timed_out,
        summary.wall_time.as_secs_f64(),
        summary.simulated_seconds,
        summary.real_time_factor(),
        human_bytes(summary.bytes),
        args.out.display()
    )?;
    Ok(())
}
