//! Import of real recordings: one CSV per trial plus a mapping file (TOML)
//! naming which column is which signal, the units, the sample rate, the goal
//! positions and the beep time; resampled to the dataset rate.
//!
//! Real recordings become the same [`Recording`] + [`TrialMeta`] the
//! simulator writes, so the recognizer runs the same way on both (paper
//! section 3.1: handle force and velocity at 200 Hz from F/T sensors and
//! motion capture). `docs/importing.md` documents the mapping file.
//!
//! Per CSV file ([`import_csv`]):
//! 1. the needed columns are read (the `csv` crate); a missing column, text
//!    or an empty field in a number column, NaN/inf, an empty file are
//!    errors naming file, line and column;
//! 2. time is converted to seconds from the first sample; it must increase
//!    strictly, and a step longer than `[time] max_gap_periods` source
//!    periods is a gap (error). The source rate is `[time] source_rate_hz`
//!    or the median step;
//! 3. signals are converted to SI and rotated into the world frame (z up);
//! 4. when downsampling, every signal goes through the zero-phase
//!    anti-alias FIR ([`filter::AntiAlias`]); then all are linearly
//!    interpolated ([`filter::resample_linear`]) onto the uniform grid
//!    `k / rate`, `k = 0, 1, ...` up to the last source time;
//! 5. handle velocity, when the CSV has none, is derived from the resampled
//!    positions at the dataset rate by the motion-capture filter the
//!    simulator's rig uses ([`filter::mocap_velocity`]: zero-phase 2nd-order
//!    Butterworth low-pass at 8 Hz, then central difference).
//!
//! A batch ([`import_batch`], [`import_to_dataset`]) tries every file and
//! reports **every** bad trial ([`Error::Batch`]); nothing is written when
//! any fails unless `skip_bad` is set.
//!
//! The filters are written by hand (see [`filter`]): no well-kept crate
//! offers these small zero-phase designs for `f64` series.

pub mod filter;
pub mod mapping;
mod table;
pub mod units;

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

pub use filter::VelocityFilterParams;
pub use mapping::{Beep, ForceFrame, Mapping, MappingFile, ResolvedMeta};

use crate::dataset::DatasetWriter;
use crate::{
    DatasetManifest, Error, HandleSignals, Outcome, Recording, Result, TraySignals, TrialMeta,
    FORMAT_VERSION,
};
use table::{BeepColumn, Wanted};

/// One imported trial.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedTrial {
    /// Its manifest entry.
    pub meta: TrialMeta,
    /// Its signals at the mapping's output rate.
    pub recording: Recording,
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
            format!("the file stem `{stem}` is the trial id and may not contain `{c}` (allowed: ASCII letters, digits, `_`, `-`, `.`); rename the file"),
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

fn vec3_cols(key: &str, names: &[String; 3]) -> [Wanted; 3] {
    let axes = ["x", "y", "z"];
    std::array::from_fn(|i| Wanted {
        key: format!("{key}[{i}] ({})", axes[i]),
        name: names[i].clone(),
    })
}

/// Reads one CSV file into a trial. `index` is the trial's interaction index
/// unless its `[[trial]]` entry gives one.
///
/// # Errors
/// [`Error::Format`] naming the CSV file (or the mapping file, for its
/// metadata), the line and the column; [`Error::Io`] if it cannot be read.
pub fn import_csv(mapping: &Mapping, path: &Path, index: usize) -> Result<ImportedTrial> {
    let stem = stem_of(path)?;
    let meta = mapping
        .trial_meta(&stem)
        .map_err(|m| Error::format(&mapping.path, m))?;
    let f = &mapping.file;

    // -- the columns to read
    let mut wanted = vec![Wanted {
        key: "[time] column".into(),
        name: f.time.column.clone(),
    }];
    let mut vel_col = [None; 2];
    let mut base = [0usize; 2];
    for (k, p) in f.partner.iter().enumerate() {
        base[k] = wanted.len();
        wanted.extend(vec3_cols(&format!("[[partner]] {} force", k + 1), &p.force));
        wanted.extend(vec3_cols(
            &format!("[[partner]] {} position", k + 1),
            &p.position,
        ));
        if let Some(v) = &p.velocity {
            vel_col[k] = Some(wanted.len());
            wanted.extend(vec3_cols(&format!("[[partner]] {} velocity", k + 1), v));
        }
    }
    let tray_base = f.tray.as_ref().map(|t| {
        let b = wanted.len();
        wanted.extend(vec3_cols("[tray] position", &t.position));
        let q = ["w", "x", "y", "z"];
        wanted.extend((0..4).map(|i| Wanted {
            key: format!("[tray] orientation[{i}] ({})", q[i]),
            name: t.orientation[i].clone(),
        }));
        wanted.extend(vec3_cols("[tray] imu_accel", &t.imu_accel));
        wanted.extend(vec3_cols("[tray] imu_gyro", &t.imu_gyro));
        b
    });
    let beep_col = match (&mapping.beep, meta.beep_time) {
        (_, Some(_)) | (Beep::Fixed(_) | Beep::PerTrial, None) => None,
        (Beep::Flag { column, threshold }, None) => Some(BeepColumn::Flag {
            name: column.clone(),
            threshold: *threshold,
        }),
        (Beep::Marker { column, marker }, None) => Some(BeepColumn::Marker {
            name: column.clone(),
            marker: marker.clone(),
        }),
    };
    if meta.beep_time.is_none() && mapping.beep == Beep::PerTrial {
        return Err(Error::format(
            &mapping.path,
            format!("trial `{stem}` has no beep time: give `beep_time` in its [[trial]] entry, or a [beep] table"),
        ));
    }

    let table = table::read(
        path,
        f.csv.delimiter as u8,
        f.csv.comment.map(|c| c as u8),
        &wanted,
        beep_col.as_ref(),
    )?;
    let n = table.lines.len();
    if n < 3 {
        return Err(Error::format(
            path,
            format!(
                "only {n} data row(s) (to line {}); a trial needs at least 3",
                table.lines[n - 1]
            ),
        ));
    }

    // -- time
    let tf = f.time.unit.factor();
    let t0 = table.cols[0][0];
    let t: Vec<f64> = table.cols[0].iter().map(|&v| (v - t0) * tf).collect();
    let tcol = &f.time.column;
    for i in 1..n {
        if t[i] <= t[i - 1] {
            let what = if t[i] == t[i - 1] {
                "repeats"
            } else {
                "goes backwards"
            };
            return Err(Error::format(
                path,
                format!(
                    "line {}, column `{tcol}`: time {what} ({} at line {} then {} here)",
                    table.lines[i],
                    table.cols[0][i - 1],
                    table.lines[i - 1],
                    table.cols[0][i]
                ),
            ));
        }
    }
    let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let median = steps[steps.len() / 2];
    let period = match f.time.source_rate_hz {
        Some(fs) => {
            let p = 1.0 / fs;
            if ((median - p) / p).abs() > 0.05 {
                return Err(Error::format(
                    path,
                    format!(
                        "column `{tcol}`: the median time step is {median:.6} s ({:.3} Hz) but [time] source_rate_hz = {fs}",
                        1.0 / median
                    ),
                ));
            }
            p
        }
        None => median,
    };
    let fs_src = 1.0 / period;
    let max_gap = f.time.max_gap_periods;
    for i in 1..n {
        let dt = t[i] - t[i - 1];
        if dt > max_gap * period {
            return Err(Error::format(
                path,
                format!(
                    "line {}, column `{tcol}`: gap of {dt:.6} s after line {} ({:.1} sample periods of {period:.6} s; [time] max_gap_periods = {max_gap})",
                    table.lines[i],
                    table.lines[i - 1],
                    dt / period
                ),
            ));
        }
    }

    // -- signals to SI, world frame
    let col3 = |b: usize, factor: f64| -> Vec<Vector3<f64>> {
        (0..n)
            .map(|i| {
                Vector3::new(table.cols[b][i], table.cols[b + 1][i], table.cols[b + 2][i]) * factor
            })
            .collect()
    };
    let frame = mapping.frame_rotation;
    let trans = Vector3::from(mapping.frame_translation);
    let tray_q: Option<Vec<UnitQuaternion<f64>>> = match tray_base {
        Some(b) => {
            let qf = mapping.frame_quaternion();
            let mut out: Vec<UnitQuaternion<f64>> = Vec::with_capacity(n);
            for i in 0..n {
                let c = b + 3;
                let raw = nalgebra::Quaternion::new(
                    table.cols[c][i],
                    table.cols[c + 1][i],
                    table.cols[c + 2][i],
                    table.cols[c + 3][i],
                );
                let norm = raw.norm();
                if (norm - 1.0).abs() > 0.05 {
                    return Err(Error::format(
                        path,
                        format!(
                            "line {}, columns {} ([tray] orientation): quaternion has length {norm:.4}; expected a unit quaternion w, x, y, z",
                            table.lines[i],
                            f.tray.as_ref().map_or(String::new(), |t| t.orientation.join(", "))
                        ),
                    ));
                }
                let mut q = qf * UnitQuaternion::from_quaternion(raw);
                if let Some(prev) = out.last() {
                    if q.coords.dot(&prev.coords) < 0.0 {
                        q = UnitQuaternion::new_unchecked(-q.into_inner());
                    }
                }
                out.push(q);
            }
            Some(out)
        }
        None => None,
    };
    // All channels at the source rate; `slot` remembers where each group is.
    let mut chans: Vec<Vec<f64>> = Vec::new();
    let push3 = |chans: &mut Vec<Vec<f64>>, series: &[Vector3<f64>]| -> usize {
        let at = chans.len();
        for a in 0..3 {
            chans.push(series.iter().map(|v| v[a]).collect());
        }
        at
    };
    let mut slots = [[0usize; 3]; 2]; // force, position, velocity (usize::MAX: derive)
    for k in 0..2 {
        let p = &f.partner[k];
        let rf: Matrix3<f64> = mapping.force_rotation[k];
        let force: Vec<Vector3<f64>> = col3(base[k], f.units.force.factor())
            .into_iter()
            .enumerate()
            .map(|(i, v)| {
                let v = rf * v;
                match (&p.force_frame, &tray_q) {
                    (ForceFrame::Tray, Some(q)) => q[i] * v,
                    _ => v,
                }
            })
            .collect();
        let pos: Vec<Vector3<f64>> = col3(base[k] + 3, f.units.position.factor())
            .into_iter()
            .map(|v| frame * v + trans)
            .collect();
        slots[k][0] = push3(&mut chans, &force);
        slots[k][1] = push3(&mut chans, &pos);
        slots[k][2] = match vel_col[k] {
            Some(b) => {
                let vel: Vec<Vector3<f64>> = col3(b, f.units.velocity.factor())
                    .into_iter()
                    .map(|v| frame * v)
                    .collect();
                push3(&mut chans, &vel)
            }
            None => usize::MAX,
        };
    }
    let mut tray_slot = None;
    if let (Some(b), Some(q)) = (tray_base, &tray_q) {
        let pos: Vec<Vector3<f64>> = col3(b, f.units.position.factor())
            .into_iter()
            .map(|v| frame * v + trans)
            .collect();
        let at = push3(&mut chans, &pos);
        // nalgebra stores quaternion coords as [i, j, k, w]; we keep w, x, y, z
        for c in [3usize, 0, 1, 2] {
            chans.push(q.iter().map(|q| q.coords[c]).collect());
        }
        push3(&mut chans, &col3(b + 7, f.units.imu_accel.factor()));
        push3(&mut chans, &col3(b + 10, f.units.imu_gyro.factor()));
        tray_slot = Some(at);
    }

    // -- anti-alias and resample
    let fs_out = f.output.sample_rate_hz;
    if let Some(aa) = filter::AntiAlias::new(fs_src, fs_out * (1.0 + 1e-9)) {
        for c in &mut chans {
            *c = aa.apply(c);
        }
    }
    let t_last = t[n - 1];
    let n_out = (t_last * fs_out + 1e-9).floor() as usize + 1;
    if n_out < 3 {
        return Err(Error::format(
            path,
            format!(
                "column `{tcol}`: the recording lasts {t_last} s, less than 3 output samples at {fs_out} Hz"
            ),
        ));
    }
    let grid: Vec<f64> = (0..n_out).map(|k| k as f64 / fs_out).collect();
    let out: Vec<Vec<f64>> = chans
        .iter()
        .map(|c| filter::resample_linear(&t, c, &grid))
        .collect();
    let v3 = |c: usize| -> Vec<[f64; 3]> {
        (0..n_out)
            .map(|i| [out[c][i], out[c + 1][i], out[c + 2][i]])
            .collect()
    };
    let mk_handle = |k: usize| {
        let [fs, ps, vs] = slots[k];
        let velocity = if vs == usize::MAX {
            // the motion-capture velocity model, at the dataset rate as the
            // simulator's rig derives it
            let comps: Vec<Vec<f64>> = (0..3)
                .map(|a| filter::mocap_velocity(&grid, &out[ps + a], fs_out, &f.velocity_filter))
                .collect();
            (0..n_out)
                .map(|i| [comps[0][i], comps[1][i], comps[2][i]])
                .collect()
        } else {
            v3(vs)
        };
        HandleSignals {
            force: v3(fs),
            position: v3(ps),
            velocity,
        }
    };
    let tray = tray_slot.map(|at| {
        let orientation = (0..n_out)
            .map(|i| {
                let q = [
                    out[at + 3][i],
                    out[at + 4][i],
                    out[at + 5][i],
                    out[at + 6][i],
                ];
                let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
                q.map(|v| v / norm)
            })
            .collect();
        TraySignals {
            position: v3(at),
            orientation,
            imu_accel: v3(at + 7),
            imu_gyro: v3(at + 10),
        }
    });

    // -- beep
    let beep_time = match (meta.beep_time, &mapping.beep) {
        (Some(b), _) => b,
        (None, Beep::Fixed(b)) => *b,
        (None, Beep::Flag { .. } | Beep::Marker { .. }) => {
            let row = table
                .beep_row
                .expect("read() fails when the beep column has no beep");
            t[row]
        }
        (None, Beep::PerTrial) => unreachable!("checked above"),
    };
    if beep_time > t_last {
        return Err(Error::format(
            path,
            format!("the beep time {beep_time} s is after the end of the recording ({t_last:.3} s after its first sample)"),
        ));
    }

    let handles = [mk_handle(0), mk_handle(1)];
    let recording = Recording {
        trial_id: stem.clone(),
        sample_rate_hz: fs_out,
        time: grid,
        beep_time,
        goals: mapping.goals.clone(),
        handles,
        tray,
    };
    let meta = TrialMeta {
        id: stem,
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
    Ok(ImportedTrial { meta, recording })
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
    let mut seen: Vec<(String, &Path)> = Vec::new();
    for (index, path) in paths.iter().enumerate() {
        let stem = match stem_of(path) {
            Ok(s) => s,
            Err(e) => {
                report.failures.push(e.to_string());
                continue;
            }
        };
        if let Some((_, first)) = seen.iter().find(|(s, _)| *s == stem) {
            report.failures.push(format!(
                "{}: trial id `{stem}` (the file stem) is already used by {}",
                path.display(),
                first.display()
            ));
            continue;
        }
        seen.push((stem, path));
        match import_csv(mapping, path, index) {
            Ok(trial) => {
                report.imported.push(trial.meta.id.clone());
                sink(trial)?;
            }
            Err(e) => {
                let line = match &e {
                    Error::Format { path: p, .. } if p != path => {
                        format!("{} (trial {}): {e}", path.display(), index)
                    }
                    _ => e.to_string(),
                };
                report.failures.push(line);
            }
        }
    }
    let stems: Vec<&str> = seen.iter().map(|(s, _)| s.as_str()).collect();
    for s in mapping.unused_trial_entries(&stems) {
        report.warnings.push(format!(
            "{}: [[trial]] file = `{s}` matches none of the CSV files imported",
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
        writer.write_trial(&t.meta, &t.recording, None)?;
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
