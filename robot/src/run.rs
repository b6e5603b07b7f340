//! The closed-loop study runner: every trial with each controller and with
//! the study's own second person (human-human), in parallel, then the
//! datasets, the controller logs and the report, written atomically.
//!
//! Output folder layout (`--out DIR`):
//!
//! * `DIR/<controller>/`: a dataset in the usual format (manifest plus one
//!   Parquet file per trial; partner 2 is the robot). The dataset format has
//!   no place for extra columns (and another change to it is under way), so
//!   the controller's internal state is written beside it:
//! * `DIR/<controller>-state/<trial>.csv`: one row per control step (time,
//!   phase, target, reference and lead velocity, felt force, the estimated
//!   partner force, base, wrist force, saturation, and the controller's own
//!   columns).
//! * `DIR/report.md`, `DIR/report.json`: [`crate::Report`].
//!
//! Everything is written into `DIR.tmp-<pid>` and renamed into place at the
//! end; a failing trial leaves nothing behind. Each trial is independent
//! and seeded from its spec, so the bytes do not depend on `jobs`.

use std::fs;
use std::path::{Path, PathBuf};

use dataset::DatasetWriter;
use rayon::prelude::*;
use recognizer::classifiers::AnyModel;
use recognizer::Pipeline;
use recording::DatasetManifest;
use sim::TrialSpec;

use crate::closed_loop::{measure, run_robot_trial, ControllerSpec, RobotTrial, TrialMeasures};
use crate::{Error, Report, RobotParams};

/// Options of a closed-loop run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The controllers to run.
    pub controllers: Vec<ControllerSpec>,
    /// The robot.
    pub params: RobotParams,
    /// Worker threads.
    pub jobs: usize,
    /// Replace an existing output folder that holds a `report.json`.
    pub force: bool,
}

/// A folder-safe name of a controller (`leader:wrong` -> `leader-wrong`).
#[must_use]
pub fn folder_name(controller: &str) -> String {
    controller.replace(':', "-")
}

/// Runs `specs` with every controller and human-human; writes `out` when
/// given; returns the report.
pub fn run_closed_loop(
    study: &scenarios::Study,
    specs: &[TrialSpec],
    options: &RunOptions,
    pipe: Option<&Pipeline<AnyModel>>,
    out: Option<&Path>,
) -> Result<Report, Error> {
    run_closed_loop_reporting(study, specs, options, pipe, out, &|_, _, _| {})
}

/// Called after each finished trial with the stage (`human-human`, or
/// `controller <name>`), the trials of the stage done so far and its total
/// (from any worker thread; `done` counts up to `total` within a stage).
pub type OnTrial<'a> = &'a (dyn Fn(&str, usize, usize) + Sync);

/// [`run_closed_loop`], telling `on_trial` of every finished trial (for a
/// progress bar: the stages run one after the other, human-human first,
/// then the controllers in order). The output does not depend on it.
pub fn run_closed_loop_reporting(
    study: &scenarios::Study,
    specs: &[TrialSpec],
    options: &RunOptions,
    pipe: Option<&Pipeline<AnyModel>>,
    out: Option<&Path>,
    on_trial: OnTrial<'_>,
) -> Result<Report, Error> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let n = specs.len();
    let tick = |stage: &str, done: &AtomicUsize| {
        on_trial(stage, done.fetch_add(1, Ordering::Relaxed) + 1, n);
    };
    options.params.validate(study.rig.physics_dt)?;
    if options.controllers.iter().any(ControllerSpec::needs_model) && pipe.is_none() {
        return Err(Error::Param {
            field: "model".into(),
            message: "the recognizer controller needs a model file (--model)".into(),
        });
    }
    if let Some(p) = pipe {
        if p.n_goals() != study.goals.angles_deg.len() {
            return Err(Error::Param {
                field: "model".into(),
                message: format!(
                    "the model was trained for {} goals, the study `{}` has {}",
                    p.n_goals(),
                    study.name,
                    study.goals.angles_deg.len()
                ),
            });
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()
        .map_err(|e| Error::Param {
            field: "jobs".into(),
            message: e.to_string(),
        })?;
    // The output folder is checked (and its temporary sibling made) before
    // any trial runs: a bad `out` fails at once, not after the human-human
    // dyads. A failure from here on removes the temporary folder (below).
    let tmp = out.map(|o| prepare_out(o, options.force)).transpose()?;
    let _guard = tmp.as_ref().map(|t| dataset::atomic::TempGuard::new(t));
    let hold = study.rig.hold_after_arrival;
    let done = AtomicUsize::new(0);
    let result = (|| -> Result<Report, Error> {
        let human: Vec<TrialMeasures> = pool.install(|| {
            specs
                .par_iter()
                .map(|s| -> Result<TrialMeasures, Error> {
                    let o = sim::run_trial(s)?;
                    let m = measure(&o.meta(s), &s.partners, &o.recording, &o.truth, hold);
                    tick("human-human", &done);
                    m
                })
                .collect::<Result<_, _>>()
        })?;
        let mut robot = Vec::new();
        let mut limits = Vec::new();
        for cs in &options.controllers {
            let name = cs.name();
            let stage = format!("controller {name}");
            let done = AtomicUsize::new(0);
            let trials: Vec<RobotTrial> = pool.install(|| {
                specs
                    .par_iter()
                    .map(|s| {
                        let t = run_robot_trial(s, &options.params, cs, pipe);
                        tick(&stage, &done);
                        t
                    })
                    .collect::<Result<_, _>>()
            })?;
            let ms = specs
                .iter()
                .zip(&trials)
                .map(|(s, t)| {
                    measure(
                        &t.meta,
                        &s.partners,
                        &t.output.recording,
                        &t.output.truth,
                        hold,
                    )
                })
                .collect::<Result<Vec<_>, _>>()?;
            let fmax = trials.iter().map(|t| t.max_force).fold(0.0, f64::max);
            let vmax = trials
                .iter()
                .map(|t| t.max_reference_speed)
                .fold(0.0, f64::max);
            limits.push((name.clone(), fmax, vmax));
            if let Some(t) = &tmp {
                write_controller(study, t, &name, &trials)?;
            }
            robot.push((name, ms));
        }
        let report = Report::build(&study.name, study.seed, &human, &robot, limits);
        if let Some(t) = &tmp {
            let json = serde_json::to_string_pretty(&report).map_err(|e| Error::Io {
                path: t.join("report.json"),
                message: e.to_string(),
            })?;
            write(&t.join("report.json"), json.as_bytes())?;
            write(&t.join("report.md"), report.markdown().as_bytes())?;
        }
        Ok(report)
    })();
    match (result, tmp, out) {
        (Ok(r), Some(t), Some(o)) => {
            // `prepare_out` checked that a non-empty `o` is a closed-loop
            // output and that --force is given.
            let force = options.force;
            dataset::atomic::rename_dir_into_place(&t, o, |d| {
                force && d.join("report.json").is_file()
            })
            .inspect_err(|_| {
                let _ = fs::remove_dir_all(&t);
            })?;
            Ok(r)
        }
        (Err(e), Some(t), _) => {
            let _ = fs::remove_dir_all(&t);
            Err(e)
        }
        (r, _, _) => r,
    }
}

fn io(p: &Path, e: &std::io::Error) -> Error {
    Error::Io {
        path: p.to_path_buf(),
        message: e.to_string(),
    }
}

fn write(p: &Path, bytes: &[u8]) -> Result<(), Error> {
    fs::write(p, bytes).map_err(|e| io(p, &e))
}

/// Checks the output folder and creates its temporary sibling.
fn prepare_out(out: &Path, force: bool) -> Result<PathBuf, Error> {
    if out.exists() {
        let empty = fs::read_dir(out).map_err(|e| io(out, &e))?.next().is_none();
        if !empty && !force {
            return Err(Error::Io {
                path: out.to_path_buf(),
                message: "output folder exists and is not empty (use --force to replace it)".into(),
            });
        }
        if !empty && !out.join("report.json").is_file() {
            return Err(Error::Io {
                path: out.to_path_buf(),
                message: "output folder exists, is not empty and holds no report.json: \
                          refusing to replace it"
                    .into(),
            });
        }
    }
    let name = out
        .file_name()
        .ok_or_else(|| Error::Io {
            path: out.to_path_buf(),
            message: "not a usable folder name".into(),
        })?
        .to_string_lossy()
        .into_owned();
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&parent).map_err(|e| io(&parent, &e))?;
    dataset::atomic::remove_stale_temp_dirs(&parent, &name);
    let tmp = parent.join(format!("{name}.tmp-{}", std::process::id()));
    if tmp.exists() {
        fs::remove_dir_all(&tmp).map_err(|e| io(&tmp, &e))?;
    }
    fs::create_dir(&tmp).map_err(|e| io(&tmp, &e))?;
    Ok(tmp)
}

fn write_controller(
    study: &scenarios::Study,
    tmp: &Path,
    name: &str,
    trials: &[RobotTrial],
) -> Result<(), Error> {
    let folder = folder_name(name);
    let writer = DatasetWriter::create(tmp.join(&folder), false)?;
    let state = tmp.join(format!("{folder}-state"));
    fs::create_dir(&state).map_err(|e| io(&state, &e))?;
    for t in trials {
        writer.write_trial(&t.meta, &t.output.recording, Some(&t.output.truth))?;
        write(
            &state.join(format!("{}.csv", t.meta.id)),
            t.log.to_csv().as_bytes(),
        )?;
    }
    writer.finish(DatasetManifest {
        format_version: recording::FORMAT_VERSION,
        comanip_version: env!("CARGO_PKG_VERSION").to_string(),
        source: format!("closed-loop robot, controller {name}"),
        seed: Some(study.seed),
        study: Some(study.to_toml().map_err(|e| Error::Param {
            field: "study".into(),
            message: e.to_string(),
        })?),
        sample_rate_hz: study.rig.log_rate_hz,
        trials: trials.iter().map(|t| t.meta.clone()).collect(),
    })?;
    Ok(())
}
