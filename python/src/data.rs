//! Studies, simulation, datasets and training: `scenarios`, `sim`,
//! `recording` and `recognizer` as `comanip simulate` / `comanip train`
//! use them.

use std::path::PathBuf;

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use recording::{GroundTruth, Recording};
use scenarios::{run_range, RunOptions, Study};

use crate::{err, guard, rust_err};

/// Prefix of a built-in study name (as a study's `base` names one).
const BUILT_IN_PREFIX: &str = "builtin:";

/// The built-in studies, `(name, text)` (the files of `scenarios/studies/`).
fn built_ins() -> Vec<(&'static str, &'static str)> {
    let mut v = vec![
        ("icmi23", scenarios::study::ICMI23_TOML),
        ("quick", scenarios::QUICK_TOML),
        ("five_goals", scenarios::FIVE_GOALS_TOML),
    ];
    v.extend(scenarios::HELD_OUT.iter().copied());
    v
}

/// The study named by `study`: `None` is the default (`icmi23`), a
/// `builtin:NAME` one of the built-in studies, anything else a TOML file;
/// `seed` overrides the study's seed (checked as `--seed` is).
pub(crate) fn load_study(study: Option<&str>, seed: Option<u64>) -> PyResult<Study> {
    let mut s = match study {
        None => Study::default_study(),
        Some(name) => match name.strip_prefix(BUILT_IN_PREFIX) {
            Some(b) => {
                let b = b.strip_suffix(".toml").unwrap_or(b);
                let all = built_ins();
                let Some((n, text)) = all.iter().find(|(n, _)| *n == b) else {
                    let names: Vec<String> =
                        all.iter().map(|(n, _)| format!("builtin:{n}")).collect();
                    return Err(err(format!(
                        "study `{name}`: no such built-in study; the built-in ones are {}",
                        names.join(", ")
                    )));
                };
                Study::from_toml(text, &format!("<built-in {n}.toml>")).map_err(|e| rust_err(&e))?
            }
            None => Study::from_file(name).map_err(|e| rust_err(&e))?,
        },
    };
    if let Some(seed) = seed {
        s.set_seed(seed)
            .map_err(|e| err(format!("seed: {}", crate::chain(&e))))?;
    }
    Ok(s)
}

/// The names of the built-in studies (`builtin:NAME`).
#[pyfunction]
fn builtin_studies() -> Vec<String> {
    built_ins()
        .iter()
        .map(|(n, _)| format!("{BUILT_IN_PREFIX}{n}"))
        .collect()
}

/// A study's summary: `name`, `origin`, `seed`, `interactions`, `goals`
/// (list of `(name, x, y)`).
#[pyfunction]
#[pyo3(signature = (study=None, seed=None))]
fn study_info<'py>(
    py: Python<'py>,
    study: Option<&str>,
    seed: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = guard("study_info", || load_study(study, seed))?;
    let d = PyDict::new(py);
    d.set_item("name", &s.name)?;
    d.set_item("origin", s.origin())?;
    d.set_item("seed", s.seed)?;
    d.set_item("interactions", s.interactions)?;
    let goals: Vec<(String, f64, f64)> = s
        .goal_list()
        .into_iter()
        .map(|g| (g.name, g.position[0], g.position[1]))
        .collect();
    d.set_item("goals", goals)?;
    Ok(d)
}

/// Simulates the first `trials` interactions of `study` (all when `None`)
/// into the dataset directory `out`, as `comanip simulate` does; returns the
/// run summary. Releases the GIL while the trials run (on `jobs` threads,
/// default: the available cores).
#[pyfunction]
#[pyo3(signature = (out, study=None, trials=None, seed=None, jobs=None, force=false))]
fn simulate<'py>(
    py: Python<'py>,
    out: PathBuf,
    study: Option<&str>,
    trials: Option<usize>,
    seed: Option<u64>,
    jobs: Option<usize>,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let s = guard("simulate", || load_study(study, seed))?;
    if let Some(n) = trials {
        if n == 0 || n > s.interactions {
            return Err(err(format!(
                "trials={n}: expected 1 ..= {} (the study `{}` has {} interactions)",
                s.interactions, s.name, s.interactions
            )));
        }
    }
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let jobs = match jobs {
        None => cores,
        Some(0) => return Err(err("jobs=0: expected at least 1 worker thread")),
        Some(j) if j > 4 * cores => {
            return Err(err(format!(
                "jobs={j}: expected at most {} worker threads (4 per available core)",
                4 * cores
            )))
        }
        Some(j) => j,
    };
    let options = RunOptions {
        jobs,
        force,
        progress: false,
    };
    let n = trials.unwrap_or(s.interactions);
    let summary = py
        .detach(|| {
            guard("simulate", || {
                run_range(&s, 0..n, &out, &options)
                    .map_err(|e| e.to_string())
                    .map_err(err)
            })
        })
        .map_err(|e| {
            // Say which study a failing trial came from, as the binary does.
            Python::attach(|py| {
                err(format!(
                    "study `{}` ({}): {}",
                    s.name,
                    s.origin(),
                    e.value(py)
                ))
            })
        })?;
    let d = PyDict::new(py);
    d.set_item("study", &s.name)?;
    d.set_item("seed", s.seed)?;
    d.set_item("trials", summary.manifest.trials.len())?;
    d.set_item("timed_out", summary.timed_out)?;
    d.set_item("simulated_seconds", summary.simulated_seconds)?;
    d.set_item("wall_seconds", summary.wall_time.as_secs_f64())?;
    d.set_item("bytes", summary.bytes)?;
    d.set_item("out", out)?;
    Ok(d)
}

/// One trial's signal columns, named and ordered as in a dataset file
/// (`dataset::column_names(true, true)`).
fn columns(rec: &Recording, truth: &GroundTruth) -> Vec<(String, Column)> {
    let n = rec.len();
    let mut cols: Vec<(String, Column)> = vec![("t".into(), Column::F(rec.time.clone()))];
    for k in 0..2 {
        let names = dataset::handle_columns(k + 1);
        let h = &rec.handles[k];
        for (i, name) in names.iter().enumerate() {
            let sig = match i / 3 {
                0 => &h.force,
                1 => &h.position,
                _ => &h.velocity,
            };
            cols.push((
                name.clone(),
                Column::F(sig.iter().map(|v| v[i % 3]).collect()),
            ));
        }
    }
    let tray = rec.tray.as_ref();
    for (i, name) in dataset::TRAY_COLUMNS.iter().enumerate() {
        let v: Vec<f64> = match tray {
            None => vec![f64::NAN; n],
            Some(t) => match i {
                0..=2 => t.position.iter().map(|p| p[i]).collect(),
                3..=6 => t.orientation.iter().map(|q| q[i - 3]).collect(),
                7..=9 => t.imu_accel.iter().map(|a| a[i - 7]).collect(),
                _ => t.imu_gyro.iter().map(|g| g[i - 10]).collect(),
            },
        };
        cols.push(((*name).into(), Column::F(v)));
    }
    for k in 0..2 {
        cols.push((
            format!("truth_intent{}", k + 1),
            Column::U(truth.intent[k].iter().map(|l| l.0).collect()),
        ));
        cols.push((
            format!("truth_phase{}", k + 1),
            Column::U(truth.phase[k].iter().map(|p| p.code()).collect()),
        ));
    }
    cols
}

/// A column's values.
enum Column {
    F(Vec<f64>),
    U(Vec<u8>),
}

/// Simulates trial `index` of `study` (with `seed`) in memory, exactly as a
/// dataset run simulates it; returns `(columns, meta_json)`: a dict of
/// numpy arrays named as the dataset file's columns (without `trial`) and
/// the trial's manifest entry as JSON text.
#[pyfunction]
#[pyo3(signature = (study=None, index=0, seed=None))]
fn simulate_trial<'py>(
    py: Python<'py>,
    study: Option<&str>,
    index: usize,
    seed: Option<u64>,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    let s = guard("simulate_trial", || load_study(study, seed))?;
    let Some(spec) = s.trial_spec(index) else {
        return Err(err(format!(
            "index={index}: expected 0 ..= {} (the study `{}` has {} interactions)",
            s.interactions.saturating_sub(1),
            s.name,
            s.interactions
        )));
    };
    let out = py.detach(|| {
        guard("simulate_trial", || {
            sim::run_trial(&spec).map_err(|e| rust_err(&e))
        })
    })?;
    let meta = serde_json::to_string(&out.meta(&spec)).map_err(|e| rust_err(&e))?;
    let d = PyDict::new(py);
    for (name, c) in columns(&out.recording, &out.truth) {
        match c {
            Column::F(v) => d.set_item(name, v.into_pyarray(py))?,
            Column::U(v) => d.set_item(name, v.into_pyarray(py))?,
        }
    }
    Ok((d, meta))
}

/// Opens the dataset at `dir` with the Rust reader (which checks the
/// manifest against the trial files) and returns its manifest as JSON text.
#[pyfunction]
fn read_manifest(py: Python<'_>, dir: PathBuf) -> PyResult<String> {
    py.detach(|| {
        guard("read_manifest", || {
            let ds = dataset::Dataset::open(&dir).map_err(|e| rust_err(&e))?;
            serde_json::to_string(ds.manifest()).map_err(|e| rust_err(&e))
        })
    })
}

/// Loads one trial of the dataset at `dir` with the Rust reader: its columns
/// (as `simulate_trial` returns them; truth columns only when the dataset
/// has ground truth).
#[pyfunction]
fn load_trial<'py>(py: Python<'py>, dir: PathBuf, trial: &str) -> PyResult<Bound<'py, PyDict>> {
    let (rec, truth) = py.detach(|| {
        guard("load_trial", || {
            let ds = dataset::Dataset::open(&dir).map_err(|e| rust_err(&e))?;
            ds.load_id(trial).map_err(|e| rust_err(&e))
        })
    })?;
    let n = rec.len();
    let truth_or_empty = truth.clone().unwrap_or(GroundTruth {
        intent: [
            vec![recording::Label::IDLE; n],
            vec![recording::Label::IDLE; n],
        ],
        phase: [
            vec![recording::Phase::Rest; n],
            vec![recording::Phase::Rest; n],
        ],
    });
    let d = PyDict::new(py);
    for (name, c) in columns(&rec, &truth_or_empty) {
        match c {
            Column::F(v) => d.set_item(name, v.into_pyarray(py))?,
            Column::U(v) if truth.is_some() => d.set_item(name, v.into_pyarray(py))?,
            Column::U(_) => {}
        }
    }
    Ok(d)
}

/// Trains an intent recognizer on the dataset `data` and writes the model
/// file `out`, as `comanip train` does; returns a one-line summary.
#[pyfunction]
#[pyo3(signature = (data, out, model="adaboost", feature_set="1", window=60, reduce="auto", labels="pipeline", seed=0, strength_horizon=0.0))]
#[allow(clippy::too_many_arguments)]
fn train_model(
    py: Python<'_>,
    data: PathBuf,
    out: PathBuf,
    model: &str,
    feature_set: &str,
    window: usize,
    reduce: &str,
    labels: &str,
    seed: u64,
    strength_horizon: f64,
) -> PyResult<String> {
    use recognizer::classifiers::{ModelKind, ModelParams};
    let kind: ModelKind = model
        .parse()
        .map_err(|e: String| err(format!("model=`{model}`: {e}")))?;
    if !(strength_horizon.is_finite() && strength_horizon >= 0.0) {
        return Err(err(format!(
            "strength_horizon={strength_horizon}: expected a number of seconds >= 0"
        )));
    }
    let params = recognizer::PipelineParams::with_options(feature_set, window, reduce, labels)
        .map_err(|e| rust_err(&e))?;
    py.detach(|| {
        guard("train_model", || {
            let mp = ModelParams::default();
            let trials = recognizer::load_dataset(&data).map_err(|e| rust_err(&e))?;
            let (mut pipe, prep) =
                recognizer::pipeline::train(&trials, &params, seed, |ts, rng| {
                    Ok(recognizer::classifiers::fit(kind, &mp, ts, rng)?)
                })
                .map_err(|e| rust_err(&e))?;
            if strength_horizon > 0.0 {
                pipe.strength = Some(
                    recognizer::strength::train_strength(
                        &trials,
                        &prep,
                        &params.action_phase,
                        strength_horizon,
                        seed,
                        |ts, rng| Ok(recognizer::classifiers::fit(kind, &mp, ts, rng)?),
                    )
                    .map_err(|e| rust_err(&e))?,
                );
            }
            recognizer::ModelFile::new(pipe.clone(), mp)
                .save(&out)
                .map_err(|e| {
                    err(format!(
                        "cannot write model {}: {}",
                        out.display(),
                        crate::chain(&e)
                    ))
                })?;
            Ok(pipe.training_summary(kind, &prep, &out))
        })
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(builtin_studies, m)?)?;
    m.add_function(wrap_pyfunction!(study_info, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_trial, m)?)?;
    m.add_function(wrap_pyfunction!(read_manifest, m)?)?;
    m.add_function(wrap_pyfunction!(load_trial, m)?)?;
    m.add_function(wrap_pyfunction!(train_model, m)?)?;
    Ok(())
}
