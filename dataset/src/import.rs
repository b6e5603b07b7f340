//! Import of real recordings: one CSV per trial, or several (one per
//! sensor, `[[part]]`s of the mapping), plus a mapping file (TOML) naming
//! which column is which signal, the units and frames, the rates, the goals,
//! the beep and the per-trial metadata; resampled to the dataset rate.
//!
//! Real recordings become the same [`Recording`] + [`TrialMeta`] the
//! simulator writes, so the recognizer runs the same way on both (paper
//! section 3.1: handle force and velocity at 200 Hz from F/T sensors and
//! motion capture). `docs/importing.md` documents the mapping file, with a
//! worked example of a rig with two sensors on the object and no time
//! column.
//!
//! Per trial ([`import_trial`]; [`group_files`] finds a trial's files), five
//! steps, one function each in `steps`:
//! 1. `read`: the needed columns of each file (the `csv` crate); missing
//!    columns (all at once), text or an empty field in a number column,
//!    NaN/inf, an empty file are errors naming file, line and column;
//! 2. `time_axes`: each file's time in seconds, from its time column or
//!    (none) row `i` at `i / source_rate_hz`; it must increase strictly, and
//!    a step longer than `[time] max_gap_periods` source periods is a gap
//!    (error). The trial spans the time every file covers;
//! 3. `to_world`: signals to SI and into the world frame (z up): fixed
//!    rotations (axes or matrix, then a yaw), the tray's orientation for
//!    sensors fixed to the tray (interpolated onto the sensor's samples when
//!    the pose is another file), handles at a fixed offset on the tray;
//! 4. `resample`: when downsampling, every signal goes through the
//!    zero-phase anti-alias FIR ([`filter::AntiAlias`]); then all are
//!    linearly interpolated ([`filter::resample_linear`]) onto the uniform
//!    grid `k / rate`, `k = 0, 1, ...` up to the end;
//! 5. `velocities`: handle velocity, when the CSV has none, is derived from
//!    the resampled positions at the dataset rate by the motion-capture
//!    filter the simulator's rig uses ([`filter::mocap_velocity`], the one
//!    implementation: zero-phase 2nd-order Butterworth low-pass at 8 Hz with
//!    odd-reflection padding, then central difference).
//!
//! Then the checks of [`checks`] (warnings: a force sign against the
//! format's convention, goals on one line through the start) and the beep.
//!
//! A batch ([`import_batch`], [`import_to_dataset`]) tries every trial and
//! reports **every** bad one ([`Error::Batch`]); nothing is written when
//! any fails unless `skip_bad` is set.
//!
//! The filters are written by hand (see [`filter`]): no well-kept crate
//! offers these small zero-phase designs for `f64` series.

pub mod checks;
pub mod mapping;
/// The filters (the one implementation of the workspace, in [`recording::filter`]).
pub use recording::filter;
mod steps;
mod table;
pub mod units;

use std::path::{Path, PathBuf};

pub use filter::VelocityFilterParams;
pub use mapping::{Beep, ForceFrame, Mapping, MappingFile, QuatOrder, ResolvedMeta};

use crate::DatasetWriter;
use crate::{Error, Result};
use recording::{DatasetManifest, Outcome, Recording, TrialMeta, FORMAT_VERSION};

/// One imported trial.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedTrial {
    /// Its manifest entry.
    pub meta: TrialMeta,
    /// Its signals at the mapping's output rate.
    pub recording: Recording,
    /// The `[[extra]]` columns at the output rate, as `(name, values)`; the
    /// dataset stores them as `x_<name>`.
    pub extra: Vec<(String, Vec<f64>)>,
    /// What the checks of [`checks`] found (not errors).
    pub warnings: Vec<String>,
}

/// The files of one trial: one CSV, or one per `[[part]]` of the mapping.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TrialFiles {
    /// The file key: the CSV's stem, or with `[[part]]`s the stem without
    /// the part's suffix. `[[trial]] file` names it; it is the trial id
    /// unless `[[trial]] id` gives another.
    pub key: String,
    /// The files, in `[[part]]` order (one file without parts).
    pub files: Vec<PathBuf>,
}

/// The trial id of a CSV path: its file stem, which must be a valid dataset
/// trial id (ASCII letters, digits, `_`, `-`, `.`; not starting with `.`,
/// as `dataset` requires).
fn stem_of(path: &Path) -> Result<String> {
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .filter(|s| !s.is_empty())
        .ok_or_else(|| {
            Error::format(
                path,
                "cannot take a trial id from this file name (no UTF-8 stem)",
            )
        })?;
    let bad = stem
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')));
    if let Some(c) = bad {
        return Err(Error::format(
            path,
            format!("the file stem `{stem}` is the trial id and may not contain `{c}` (allowed: ASCII letters, digits, `_`, `-`, `.`); rename the file, or give the trial an `id` in its [[trial]] entry"),
        ));
    }
    if stem.starts_with('.') {
        return Err(Error::format(
            path,
            format!("the file stem `{stem}` (the trial id) may not start with `.`"),
        ));
    }
    Ok(stem.to_string())
}

/// Groups the CSV files `paths` into trials: one file per trial, or with
/// `[[part]]`s the files `KEY<suffix>.csv` of every part. Returns the trials
/// in the order their first file appears, and one line per file that fits
/// no trial (a name that is not an id, a suffix of no part, a part given
/// twice, a trial missing a part).
#[must_use]
pub fn group_files(mapping: &Mapping, paths: &[PathBuf]) -> (Vec<TrialFiles>, Vec<String>) {
    let parts = &mapping.file.part;
    let mut trials: Vec<TrialFiles> = Vec::new();
    let mut failures = Vec::new();
    for path in paths {
        let stem = match stem_of(path) {
            Ok(s) => s,
            Err(e) => {
                failures.push(e.to_string());
                continue;
            }
        };
        if parts.is_empty() {
            if let Some(first) = trials.iter().find(|t| t.key == stem) {
                failures.push(format!(
                    "{}: trial id `{stem}` (the file stem) is already used by {}",
                    path.display(),
                    first.files[0].display()
                ));
                continue;
            }
            trials.push(TrialFiles {
                key: stem,
                files: vec![path.clone()],
            });
            continue;
        }
        let Some((p, key)) = parts.iter().enumerate().find_map(|(i, p)| {
            stem.strip_suffix(p.suffix.as_str())
                .filter(|k| !k.is_empty())
                .map(|k| (i, k.to_string()))
        }) else {
            let s: Vec<String> = parts
                .iter()
                .map(|p| format!("`{}` ({})", p.suffix, p.name))
                .collect();
            failures.push(format!(
                "{}: the file name ends in none of the [[part]] suffixes {}",
                path.display(),
                s.join(", ")
            ));
            continue;
        };
        let at = match trials.iter().position(|t| t.key == key) {
            Some(i) => i,
            None => {
                trials.push(TrialFiles {
                    key: key.clone(),
                    files: vec![PathBuf::new(); parts.len()],
                });
                trials.len() - 1
            }
        };
        let slot = &mut trials[at].files[p];
        if slot.as_os_str().is_empty() {
            *slot = path.clone();
        } else {
            failures.push(format!(
                "{}: trial `{key}` already has its part `{}` from {}",
                path.display(),
                parts[p].name,
                slot.display()
            ));
        }
    }
    trials.retain(|t| {
        let missing: Vec<String> = t
            .files
            .iter()
            .zip(parts)
            .filter(|(f, _)| f.as_os_str().is_empty())
            .map(|(_, p)| format!("`{}` ({}{}.csv)", p.name, t.key, p.suffix))
            .collect();
        if missing.is_empty() {
            return true;
        }
        failures.push(format!(
            "trial `{}`: missing part(s) {} (given: {})",
            t.key,
            missing.join(", "),
            t.files
                .iter()
                .filter(|f| !f.as_os_str().is_empty())
                .map(|f| f.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
        false
    });
    (trials, failures)
}

/// Reads one CSV file into a trial (a mapping without `[[part]]`s). `index`
/// is the trial's interaction index unless its `[[trial]]` entry gives one.
///
/// # Errors
/// [`Error::Format`] naming the CSV file (or the mapping file, for its
/// metadata), the line and the column; [`Error::Io`] if it cannot be read.
pub fn import_csv(mapping: &Mapping, path: &Path, index: usize) -> Result<ImportedTrial> {
    if !mapping.file.part.is_empty() {
        return Err(Error::format(
            &mapping.path,
            "this mapping has [[part]]s: a trial is several files; import them together \
             (`comanip import` groups them by name)",
        ));
    }
    let files = TrialFiles {
        key: stem_of(path)?,
        files: vec![path.to_path_buf()],
    };
    import_trial(mapping, &files, index)
}

/// Imports one trial from its files, in the five steps of the
/// [module docs](self) ([`steps`]), then checks it ([`checks`]).
///
/// # Errors
/// As [`import_csv`].
pub fn import_trial(mapping: &Mapping, files: &TrialFiles, index: usize) -> Result<ImportedTrial> {
    let meta = mapping
        .trial_meta(&files.key)
        .map_err(|m| Error::format(&mapping.path, m))?;
    let id = meta.id.clone().unwrap_or_else(|| files.key.clone());
    let first = &files.files[0];
    let plan = steps::Plan::new(mapping, &meta)?;
    let tables = steps::read(mapping, &files.files, &plan)?;
    let (clocks, t_end) = steps::time_axes(mapping, &files.files, &plan, &tables)?;
    let (chans, slots) = steps::to_world(mapping, &files.files, &plan, &tables, &clocks)?;
    let (grid, out) = steps::resample(mapping, first, &clocks, &chans, t_end)?;
    let (handles, tray) = steps::velocities(mapping, &grid, &out, &slots);
    let mut warnings = Vec::new();

    // -- beep
    let beep_time = match (meta.beep_time, &mapping.beep) {
        (Some(b), _) => b,
        (None, Beep::Fixed(b)) => *b,
        (None, Beep::Flag { .. } | Beep::Marker { .. }) => {
            let (p, _) = plan.beep.as_ref().expect("planned with the beep");
            let row = tables[*p]
                .beep_row
                .expect("read() fails when the beep column has no beep");
            let b = clocks[*p].t[row];
            if b < 0.0 {
                return Err(Error::format(
                    &files.files[*p],
                    format!(
                        "line {}: the beep is {:.3} s before the trial starts (every part has started)",
                        tables[*p].lines[row],
                        -b
                    ),
                ));
            }
            b
        }
        (None, Beep::PerTrial) => {
            warnings.push(format!(
                "trial `{id}`: no beep ([beep] table or `beep_time`): the beep is taken at the \
                 first sample (beep_time = 0)"
            ));
            0.0
        }
    };
    if beep_time > t_end {
        return Err(Error::format(
            first,
            format!("the beep time {beep_time} s is after the end of the recording ({t_end:.3} s after its first sample)"),
        ));
    }
    warnings.extend(checks::force_sign(&id, &handles));
    warnings.extend(checks::opposite_goals(&id, &mapping.goals, &handles));

    let n_out = grid.len();
    let extra = mapping
        .file
        .extra
        .iter()
        .zip(&slots.extra)
        .map(|(x, &c)| (x.name.clone(), out[c].clone()))
        .collect();
    let recording = Recording {
        trial_id: id.clone(),
        sample_rate_hz: mapping.file.output.sample_rate_hz,
        time: grid,
        beep_time,
        goals: mapping.goals.clone(),
        handles,
        tray,
    };
    let meta = TrialMeta {
        id,
        index: meta.index.unwrap_or(index),
        dyad: meta.dyad,
        partners: meta.partners,
        beep_time,
        n_samples: n_out,
        goals: mapping.goals.clone(),
        outcome: Outcome {
            reached_goal: meta.reached_goal,
            timed_out: meta.timed_out,
            conceded_at: [None, None],
        },
        has_truth: false,
    };
    Ok(ImportedTrial {
        meta,
        recording,
        extra,
        warnings,
    })
}

/// What a batch import did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BatchReport {
    /// Ids of the trials imported, in input order.
    pub imported: Vec<String>,
    /// One line per bad trial (file and error).
    pub failures: Vec<String>,
    /// Things worth knowing that are not errors (e.g. `[[trial]]` entries
    /// matching no CSV file).
    pub warnings: Vec<String>,
}

/// Imports every file of `paths` (index = position in `paths`), handing each
/// good trial to `sink` as soon as it is read (so memory stays flat), and
/// collecting one line per bad file. Two files with the same stem are an
/// error for the second.
///
/// # Errors
/// Only the errors of `sink` stop the batch; bad files are listed in the
/// report.
pub fn import_batch<F>(mapping: &Mapping, paths: &[PathBuf], mut sink: F) -> Result<BatchReport>
where
    F: FnMut(ImportedTrial) -> Result<()>,
{
    let mut report = BatchReport::default();
    if mapping.goals.len() < 2 {
        report.warnings.push(format!(
            "{}: {} [[goal]] table(s): the recognizer needs at least two goals to tell apart \
             (`plot-trial` works without; `stats` needs goals too)",
            mapping.path.display(),
            mapping.goals.len()
        ));
    }
    let (trials, failures) = group_files(mapping, paths);
    report.failures = failures;
    for (i, files) in trials.iter().enumerate() {
        // The interaction index: the file's position on the command line
        // (one file per trial), or the trial's position (several parts).
        let index = if mapping.file.part.is_empty() {
            paths.iter().position(|p| *p == files.files[0]).unwrap_or(i)
        } else {
            i
        };
        match import_trial(mapping, files, index) {
            Ok(trial) => {
                report.imported.push(trial.meta.id.clone());
                report.warnings.extend(trial.warnings.iter().cloned());
                sink(trial)?;
            }
            Err(e) => {
                let line = match &e {
                    Error::Format { path: p, .. } if !files.files.contains(p) => {
                        format!("{} (trial {}): {e}", files.files[0].display(), index)
                    }
                    _ => e.to_string(),
                };
                report.failures.push(line);
            }
        }
    }
    let keys: Vec<&str> = trials.iter().map(|t| t.key.as_str()).collect();
    for s in mapping.unused_trial_entries(&keys) {
        report.warnings.push(format!(
            "{}: [[trial]] file = `{s}` matches none of the trials imported",
            mapping.path.display()
        ));
    }
    Ok(report)
}

/// The CSV files of `dir` (extension `csv`, any case), sorted by name.
///
/// # Errors
/// [`Error::Io`] if the folder cannot be read; [`Error::Format`] if it holds
/// no CSV file.
pub fn csv_files_in(dir: &Path) -> Result<Vec<PathBuf>> {
    let rd = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut files = Vec::new();
    for entry in rd {
        let entry = entry.map_err(|e| Error::io(dir, e))?;
        let p = entry.path();
        if p.is_file()
            && p.extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
        {
            files.push(p);
        }
    }
    files.sort();
    if files.is_empty() {
        return Err(Error::format(dir, "no .csv file in this folder"));
    }
    Ok(files)
}

/// Options of [`import_to_dataset`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ImportOptions {
    /// Replace an existing dataset directory.
    pub force: bool,
    /// Import the good files and list the bad ones, instead of writing
    /// nothing when any file is bad.
    pub skip_bad: bool,
}

/// What [`import_to_dataset`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportSummary {
    /// The manifest written.
    pub manifest: DatasetManifest,
    /// Imported ids, bad files (only with `skip_bad`), warnings.
    pub report: BatchReport,
}

/// Imports the CSV files `paths` into the dataset directory `out` through
/// [`DatasetWriter`] (`source = "import"`, `study` = the mapping's text, no
/// ground truth). Trials are written as they are read, into the writer's
/// temporary folder, which is renamed into place only at the end.
///
/// # Errors
/// [`Error::Batch`] listing every bad file when any is bad (and nothing is
/// written) unless `skip_bad`; with `skip_bad`, only when no file is good.
/// The writer's errors (output folder not empty without `force`, not
/// writable).
pub fn import_to_dataset(
    mapping: &Mapping,
    paths: &[PathBuf],
    out: &Path,
    options: ImportOptions,
) -> Result<ImportSummary> {
    if paths.is_empty() {
        return Err(Error::format(out, "no CSV file to import"));
    }
    let writer = DatasetWriter::create(out, options.force)?;
    let mut trials = Vec::with_capacity(paths.len());
    let report = import_batch(mapping, paths, |t| {
        writer.write_trial_with_extra(&t.meta, &t.recording, None, &t.extra)?;
        trials.push(t.meta);
        Ok(())
    })?;
    if (!report.failures.is_empty() && !options.skip_bad) || trials.is_empty() {
        drop(writer); // removes the temporary folder: nothing is written
        return Err(Error::Batch {
            total: paths.len(),
            failures: report.failures,
        });
    }
    let manifest = writer.finish(DatasetManifest {
        format_version: FORMAT_VERSION,
        comanip_version: env!("CARGO_PKG_VERSION").to_string(),
        source: "import".to_string(),
        seed: None,
        study: Some(mapping.text.clone()),
        sample_rate_hz: mapping.file.output.sample_rate_hz,
        trials,
    })?;
    Ok(ImportSummary { manifest, report })
}
