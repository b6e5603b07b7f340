//! The parallel study runner: simulates trial specs on a local rayon pool
//! and writes each trial to the dataset as soon as it is done, then the
//! manifest in study order.
//!
//! Each trial is independent (its own rapier world, its own seeded RNGs), so
//! the dataset bytes do not depend on the number of threads. Any error
//! (a trial whose simulation fails, a write error) aborts the run and leaves
//! no dataset behind: the temporary folder is removed.

use std::borrow::Cow;
use std::io::IsTerminal;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use dataset::{size_on_disk, DatasetWriter};
use rayon::prelude::*;
use recording::{DatasetManifest, TrialMeta};

use crate::error::{Error, Result};
use crate::study::Study;

/// Options of a study run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Worker threads (>= 1; no more than there are trials are started).
    pub jobs: usize,
    /// Replace an existing dataset at the output folder.
    pub force: bool,
    /// Show a progress bar (only drawn when stderr is a terminal).
    pub progress: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            jobs: std::thread::available_parallelism().map_or(1, usize::from),
            force: false,
            progress: true,
        }
    }
}

/// What a run did.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// The manifest written.
    pub manifest: DatasetManifest,
    /// Number of trials that hit the time limit.
    pub timed_out: usize,
    /// Total simulated (recorded) time, s.
    pub simulated_seconds: f64,
    /// Wall-clock time of the run.
    pub wall_time: Duration,
    /// Size of the dataset on disk, bytes.
    pub bytes: u64,
}

impl RunSummary {
    /// Simulated seconds per wall-clock second.
    #[must_use]
    pub fn real_time_factor(&self) -> f64 {
        self.simulated_seconds / self.wall_time.as_secs_f64().max(1e-9)
    }
}

/// Simulates `specs` (normally `study.trial_specs(..)`) and writes the
/// dataset to `out_dir`. `study` supplies the manifest's study text, seed and
/// sample rate.
pub fn run_study(
    study: &Study,
    specs: &[sim::TrialSpec],
    out_dir: &Path,
    options: &RunOptions,
) -> Result<RunSummary> {
    run_specs(
        study,
        specs.len(),
        |i| Ok(Cow::Borrowed(&specs[i])),
        out_dir,
        options,
        None,
    )
}

/// Simulates the study's trials with indices in `range` into `out_dir`,
/// as [`run_study`] of `study.trial_specs_in(range)` (the same bytes), but
/// each spec is made when a worker takes its trial and dropped with it, so
/// memory does not grow with a list of specs (`comanip simulate`).
pub fn run_range(
    study: &Study,
    range: std::ops::Range<usize>,
    out_dir: &Path,
    options: &RunOptions,
) -> Result<RunSummary> {
    run_range_shard(study, range, out_dir, options, None)
}

/// [`run_range`], and with `shard` its `shard.json` written into the dataset.
pub(crate) fn run_range_shard(
    study: &Study,
    range: std::ops::Range<usize>,
    out_dir: &Path,
    options: &RunOptions,
    shard: Option<&crate::shard::ShardInfo>,
) -> Result<RunSummary> {
    let range = range.start.min(study.interactions)..range.end.min(study.interactions);
    let start = range.start;
    let spec = |j: usize| {
        study
            .trial_spec(start + j)
            .map(Cow::Owned)
            .ok_or_else(|| Error::Options(format!("trial index {} is not in the study", start + j)))
    };
    run_specs(study, range.len(), spec, out_dir, options, shard)
}

/// The runner: `n` trials, trial `i` of the run (in study order) made by
/// `spec(i)`; with `shard`, its `shard.json` is written into the dataset
/// before it is moved into place (see [`crate::shard`]).
fn run_specs<'s, F>(
    study: &Study,
    n: usize,
    spec: F,
    out_dir: &Path,
    options: &RunOptions,
    shard: Option<&crate::shard::ShardInfo>,
) -> Result<RunSummary>
where
    F: Fn(usize) -> Result<Cow<'s, sim::TrialSpec>> + Sync,
{
    let start = Instant::now();
    if options.jobs == 0 {
        return Err(Error::Options("--jobs must be at least 1".into()));
    }
    let study_text = study.to_toml()?;
    let writer = DatasetWriter::create(out_dir, options.force)?;
    // No more workers than trials: an idle worker is only a stack.
    let jobs = options.jobs.min(n.max(1));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| Error::Threads {
            jobs,
            message: e.to_string(),
        })?;
    let bar = (options.progress && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(n as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} simulating [{bar:40}] {pos}/{len} trials, {elapsed} elapsed, eta {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        b
    });
    // On a failure, trials after the first failing one (in study order) are
    // skipped and those before it still run, so the error reported is the
    // first in study order for any number of workers.
    let first_failure = AtomicUsize::new(usize::MAX);
    let results: Vec<Option<Result<TrialMeta>>> = pool.install(|| {
        (0..n)
            .into_par_iter()
            .map(|i| {
                if i > first_failure.load(Ordering::Relaxed) {
                    return None;
                }
                let r = (|| -> Result<TrialMeta> {
                    let spec = spec(i)?;
                    let spec = spec.as_ref();
                    let out = sim::run_trial(spec).map_err(|error| Error::Trial {
                        trial: spec.id.clone(),
                        error,
                    })?;
                    let meta = out.meta(spec);
                    writer.write_trial(&meta, &out.recording, Some(&out.truth))?;
                    if let Some(b) = &bar {
                        b.inc(1);
                    }
                    Ok(meta)
                })();
                if r.is_err() {
                    first_failure.fetch_min(i, Ordering::Relaxed);
                }
                Some(r)
            })
            .collect()
    });
    let metas: Vec<TrialMeta> = results.into_iter().flatten().collect::<Result<_>>()?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let sample_rate_hz = study.rig.log_rate_hz;
    let simulated_seconds = metas.iter().map(|m| m.n_samples as f64).sum::<f64>() / sample_rate_hz;
    let timed_out = metas.iter().filter(|m| m.outcome.timed_out).count();
    if let Some(info) = shard {
        info.write_into(writer.temp_dir())?;
    }
    let manifest = writer.finish(DatasetManifest {
        format_version: recording::FORMAT_VERSION,
        comanip_version: env!("CARGO_PKG_VERSION").to_string(),
        source: "simulate".into(),
        seed: Some(study.seed),
        study: Some(study_text),
        sample_rate_hz,
        trials: metas,
    })?;
    let bytes = size_on_disk(out_dir)?;
    Ok(RunSummary {
        manifest,
        timed_out,
        simulated_seconds,
        wall_time: start.elapsed(),
        bytes,
    })
}
