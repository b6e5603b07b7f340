//! The dataset directory: `manifest.json` plus one Parquet file per trial
//! (see `docs/dataset-format.md`). Writing goes to a temporary folder that is
//! renamed into place at the end, so no partial dataset is ever left behind.
//!
//! ```text
//! DIR/
//!   manifest.json          DatasetManifest (format version, study, seed, trials)
//!   trials/<id>.parquet    one file per trial, float64 signals + uint8 truth
//! ```
//!
//! Writing: [`DatasetWriter::create`] makes a sibling folder `DIR.tmp-<pid>`;
//! [`DatasetWriter::write_trial`] writes one trial's Parquet file at once (so
//! memory stays flat however long the study; it takes `&self`, so trials can
//! be written from several threads); [`DatasetWriter::finish`] writes the
//! manifest and renames the folder to `DIR`. Dropping the writer without
//! `finish` removes the temporary folder; so does a SIGINT/SIGTERM handler
//! calling [`crate::atomic::remove_registered`], and `create` removes the
//! `DIR.tmp-<pid>` folders of processes that no longer run.
//!
//! Reading: [`Dataset::open`] reads and checks the manifest;
//! [`Dataset::load`] reads one trial back, bit-exact.
//!
//! The bytes written depend only on the data: Parquet's `created_by` string is
//! fixed, there are no timestamps, and each trial is one row group.
//!
//! The Parquet encoding is done by the `parquet` crate (`ArrowWriter`,
//! snappy); this module only maps the recording types to columns and back.

use std::collections::BTreeSet;
use std::fs;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use arrow_array::{
    Array, ArrayRef, Float64Array, LargeStringArray, RecordBatch, RecordBatchReader, StringArray,
    UInt8Array,
};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, Encoding};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use parquet::schema::types::ColumnPath;

use crate::{Error, Result};
use recording::{
    DatasetManifest, GroundTruth, HandleSignals, Importance, Label, Phase, Recording, TraySignals,
    TrialMeta, FORMAT_VERSION,
};

/// Name of the manifest file inside a dataset directory.
pub const MANIFEST_FILE: &str = "manifest.json";
/// Name of the folder holding the per-trial Parquet files.
pub const TRIALS_DIR: &str = "trials";

/// The `created_by` string written into every Parquet footer. Fixed (not the
/// crate version) so that the bytes do not change with a dependency bump.
const CREATED_BY: &str = "comanip recording dataset format 1";

/// Name of the trial-id column: every row holds the trial's id, so a glob
/// over `trials/*.parquet` keeps which trial a row came from.
pub const TRIAL_COLUMN: &str = "trial";

/// Names of the tray pose columns (motion capture), in file order: an
/// optional group (all null when the rig has no tray pose).
pub const TRAY_POSE_COLUMNS: [&str; 7] = [
    "tray_x", "tray_y", "tray_z", "tray_qw", "tray_qx", "tray_qy", "tray_qz",
];

/// Names of the tray IMU columns, in file order: an optional group (all null
/// when the rig has no IMU; needs the pose group).
pub const IMU_COLUMNS: [&str; 6] = ["imu_ax", "imu_ay", "imu_az", "imu_wx", "imu_wy", "imu_wz"];

/// Names of the tray columns, in file order: the pose group, then the IMU
/// group.
pub const TRAY_COLUMNS: [&str; 13] = [
    "tray_x", "tray_y", "tray_z", "tray_qw", "tray_qx", "tray_qy", "tray_qz", "imu_ax", "imu_ay",
    "imu_az", "imu_wx", "imu_wy", "imu_wz",
];

/// Names of the ground-truth columns (simulator only), in file order: an
/// optional group (all null without ground truth).
pub const TRUTH_COLUMNS: [&str; 4] = [
    "truth_intent1",
    "truth_phase1",
    "truth_intent2",
    "truth_phase2",
];

/// Key of the Parquet key-value metadata holding the trial's manifest entry
/// (JSON), so that one trial file describes itself.
pub const META_KEY_TRIAL: &str = "comanip.trial";
/// Key of the Parquet key-value metadata holding the dataset format version.
pub const META_KEY_FORMAT: &str = "comanip.format_version";
/// Key of the Parquet key-value metadata holding the sample rate, Hz.
pub const META_KEY_RATE: &str = "comanip.sample_rate_hz";

const AXES: [&str; 3] = ["x", "y", "z"];

/// Names of partner `k`'s (1 or 2) handle columns, in file order:
/// `f{k}_x f{k}_y f{k}_z p{k}_x p{k}_y p{k}_z v{k}_x v{k}_y v{k}_z`.
#[must_use]
pub fn handle_columns(k: usize) -> [String; 9] {
    let mut out: [String; 9] = Default::default();
    for (i, sig) in ["f", "p", "v"].iter().enumerate() {
        for (j, ax) in AXES.iter().enumerate() {
            out[3 * i + j] = format!("{sig}{k}_{ax}");
        }
    }
    out
}

/// The signal column names that carry data, in file order: `t`, partner 1's
/// and partner 2's handle columns, the tray group when `tray`, and
/// `truth_intent1 truth_phase1 truth_intent2 truth_phase2` when `truth`.
/// (A file holds every column of [`file_columns`]; the groups not carried
/// are all null.)
#[must_use]
pub fn column_names(tray: bool, truth: bool) -> Vec<String> {
    let mut v = vec!["t".to_string()];
    for k in 1..=2 {
        v.extend(handle_columns(k));
    }
    if tray {
        v.extend(TRAY_COLUMNS.iter().map(|s| s.to_string()));
    }
    if truth {
        v.extend(TRUTH_COLUMNS.iter().map(|s| s.to_string()));
    }
    v
}

/// Every column of a trial file, in file order: `trial`, `t`, the handle
/// columns of partners 1 and 2, the tray pose, the IMU and the truth
/// columns. Simulated and imported files have exactly these 37 columns with
/// the same types, so any reader can stack them.
#[must_use]
pub fn file_columns() -> Vec<String> {
    let mut v = vec![TRIAL_COLUMN.to_string()];
    v.extend(column_names(true, true));
    v
}

/// The Parquet writer properties (see `docs/dataset-format.md`): snappy;
/// float64 columns `BYTE_STREAM_SPLIT` without dictionary (noisy floats do
/// not repeat; the split groups the exponent bytes, which snappy then
/// compresses); the trial id and the truth codes dictionary-encoded
/// (`RLE_DICTIONARY`, fallback `PLAIN`: every maintained reader decodes
/// them, where `BYTE_STREAM_SPLIT` on integers needs pyarrow >= 16); chunk
/// and page statistics with the column index (query engines skip files and
/// pages by them); one row group per trial; a fixed `created_by`; the
/// trial's manifest entry as key-value metadata.
fn writer_properties(kv: Vec<KeyValue>, extra: &[String]) -> WriterProperties {
    let mut b = WriterProperties::builder()
        .set_created_by(CREATED_BY.to_string())
        .set_compression(Compression::SNAPPY)
        .set_dictionary_enabled(false)
        .set_encoding(Encoding::PLAIN)
        .set_statistics_enabled(EnabledStatistics::Page)
        .set_max_row_group_row_count(None)
        .set_key_value_metadata(Some(kv));
    for name in file_columns().into_iter().chain(extra.iter().cloned()) {
        let col = ColumnPath::from(name.as_str());
        b = if name == TRIAL_COLUMN || name.starts_with("truth_") {
            b.set_column_dictionary_enabled(col, true)
        } else {
            b.set_column_encoding(col, Encoding::BYTE_STREAM_SPLIT)
        };
    }
    b.build()
}

/// Checks that a trial id can be a file stem on every platform.
///
/// # Errors
/// What is wrong with the id.
pub fn check_trial_id(id: &str) -> std::result::Result<(), String> {
    if id.is_empty() {
        return Err("trial id is empty".into());
    }
    if id.starts_with('.') {
        return Err(format!("trial id `{id}` starts with `.`"));
    }
    if let Some(c) = id
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')))
    {
        return Err(format!(
            "trial id `{id}` contains `{c}`; allowed are ASCII letters, digits, `_`, `-`, `.`"
        ));
    }
    Ok(())
}

/// Checks what a manifest entry says on its own: a goal layout, goals of the
/// partners that exist and fit their role, a reached goal that exists, a beep
/// time that is a time. The error is the field below `trials[i].` (e.g.
/// `partners[1].goal`) and what is wrong with it.
fn check_trial_meta(t: &TrialMeta) -> std::result::Result<(), (String, String)> {
    let bad = |field: String, message: String| Err((field, message));
    let n = t.goals.len();
    for (j, g) in t.goals.iter().enumerate() {
        if !g.position.iter().all(|v| v.is_finite()) {
            return bad(
                format!("goals[{j}].position"),
                format!("expected finite metres, found {:?}", g.position),
            );
        }
    }
    for (k, p) in t.partners.iter().enumerate() {
        let field = format!("partners[{k}].goal");
        match (p.importance, p.goal) {
            (Importance::Follower, Some(g)) => {
                return bad(
                    field,
                    format!(
                        "a follower has no goal of its own, found goal {g} \
                         (give it `null`, or make the partner hard or soft)"
                    ),
                );
            }
            (Importance::Follower, None) => {}
            (imp, None) => {
                let imp = if imp == Importance::Hard {
                    "hard"
                } else {
                    "soft"
                };
                return bad(
                    field,
                    format!("a {imp} partner needs a goal (1 to {n}), found none"),
                );
            }
            (_, Some(g)) if n == 0 => {
                return bad(
                    field,
                    format!("goal {g}, but the trial lists no goals (`goals` is empty)"),
                );
            }
            (_, Some(g)) if g == 0 || g > n => {
                return bad(
                    field,
                    format!("goal {g}, expected 1 to {n} (the trial's goals)"),
                );
            }
            _ => {}
        }
    }
    if let Some(g) = t.outcome.reached_goal {
        if g == 0 || g > n {
            return bad(
                "outcome.reached_goal".into(),
                format!("goal {g}, expected 1 to {n} (the trial's goals) or null"),
            );
        }
    }
    if !(t.beep_time.is_finite() && t.beep_time >= 0.0) {
        return bad(
            "beep_time".into(),
            format!(
                "expected seconds >= 0 on the recording clock, found {}",
                t.beep_time
            ),
        );
    }
    for (k, c) in t.outcome.conceded_at.iter().enumerate() {
        if let Some(c) = c.filter(|c| !c.is_finite()) {
            return bad(
                format!("outcome.conceded_at[{k}]"),
                format!("expected seconds, found {c}"),
            );
        }
    }
    Ok(())
}

/// Checks that every per-sample vector of a trial has the recording's length.
fn check_lengths(rec: &Recording, truth: Option<&GroundTruth>) -> std::result::Result<(), String> {
    let n = rec.len();
    let mut bad = Vec::new();
    let mut check = |name: String, len: usize| {
        if len != n {
            bad.push(format!("{name} has {len}"));
        }
    };
    for (k, h) in rec.handles.iter().enumerate() {
        check(format!("handles[{k}].force"), h.force.len());
        check(format!("handles[{k}].position"), h.position.len());
        check(format!("handles[{k}].velocity"), h.velocity.len());
    }
    if let Some(tr) = &rec.tray {
        check("tray.position".into(), tr.position.len());
        check("tray.orientation".into(), tr.orientation.len());
        // A rig without an IMU leaves both IMU series empty.
        if !(tr.imu_accel.is_empty() && tr.imu_gyro.is_empty()) {
            check("tray.imu_accel".into(), tr.imu_accel.len());
            check("tray.imu_gyro".into(), tr.imu_gyro.len());
        }
    }
    if let Some(t) = truth {
        for k in 0..2 {
            check(format!("truth.intent[{k}]"), t.intent[k].len());
            check(format!("truth.phase[{k}]"), t.phase[k].len());
        }
    }
    if bad.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "signals of unequal length: time has {n} samples but {}",
            bad.join(", ")
        ))
    }
}

fn f64_col<const N: usize>(rows: &[[f64; N]], i: usize) -> ArrayRef {
    Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r[i])))
}

/// The Arrow schema of every trial file ([`file_columns`]): `trial` (utf8),
/// `t` and the handle columns (float64) never null; the tray pose, IMU
/// (float64) and truth (uint8) groups nullable, all null when not carried.
#[must_use]
pub fn file_schema() -> Schema {
    let fields: Vec<Field> = file_columns()
        .iter()
        .map(|n| {
            if n == TRIAL_COLUMN {
                Field::new(n, DataType::Utf8, false)
            } else if n.starts_with("truth_") {
                Field::new(n, DataType::UInt8, true)
            } else {
                let optional = n.starts_with("tray_") || n.starts_with("imu_");
                Field::new(n, DataType::Float64, optional)
            }
        })
        .collect();
    Schema::new(fields)
}

/// Builds the Arrow record batch of one trial (columns as [`file_columns`]).
fn to_batch(
    rec: &Recording,
    truth: Option<&GroundTruth>,
) -> std::result::Result<RecordBatch, String> {
    let n = rec.len();
    let null_f64 = || -> ArrayRef { Arc::new(Float64Array::new_null(n)) };
    let mut cols: Vec<ArrayRef> = Vec::with_capacity(37);
    cols.push(Arc::new(StringArray::from_iter_values(
        std::iter::repeat_n(rec.trial_id.as_str(), n),
    )));
    cols.push(Arc::new(Float64Array::from(rec.time.clone())));
    for h in &rec.handles {
        for sig in [&h.force, &h.position, &h.velocity] {
            for i in 0..3 {
                cols.push(f64_col(&sig[..], i));
            }
        }
    }
    match &rec.tray {
        Some(tr) => {
            for i in 0..3 {
                cols.push(f64_col(&tr.position[..], i));
            }
            for i in 0..4 {
                cols.push(f64_col(&tr.orientation[..], i));
            }
        }
        None => cols.extend((0..TRAY_POSE_COLUMNS.len()).map(|_| null_f64())),
    }
    match &rec.tray {
        Some(tr) if !tr.imu_accel.is_empty() => {
            for i in 0..3 {
                cols.push(f64_col(&tr.imu_accel[..], i));
            }
            for i in 0..3 {
                cols.push(f64_col(&tr.imu_gyro[..], i));
            }
        }
        _ => cols.extend((0..IMU_COLUMNS.len()).map(|_| null_f64())),
    }
    match truth {
        Some(t) => {
            for k in 0..2 {
                cols.push(Arc::new(UInt8Array::from_iter_values(
                    t.intent[k].iter().map(|l| l.0),
                )));
                cols.push(Arc::new(UInt8Array::from_iter_values(
                    t.phase[k].iter().map(|p| p.code()),
                )));
            }
        }
        None => cols.extend(
            (0..TRUTH_COLUMNS.len()).map(|_| -> ArrayRef { Arc::new(UInt8Array::new_null(n)) }),
        ),
    }
    RecordBatch::try_new(Arc::new(file_schema()), cols).map_err(|e| e.to_string())
}

/// Prefix of the extra columns (`[[extra]]` of an import).
pub const EXTRA_PREFIX: &str = "x_";

/// `batch` with the `extra` series appended as float64 columns `x_<name>`.
fn with_extra(
    batch: RecordBatch,
    extra: &[(String, Vec<f64>)],
) -> std::result::Result<RecordBatch, String> {
    let schema = batch.schema();
    let mut fields: Vec<Field> = schema.fields().iter().map(|f| f.as_ref().clone()).collect();
    let mut cols = batch.columns().to_vec();
    for (name, values) in extra {
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(format!(
                "extra column name `{name}`: expected ASCII letters, digits and `_`"
            ));
        }
        let col = format!("{EXTRA_PREFIX}{name}");
        if fields.iter().any(|f| f.name() == &col) {
            return Err(format!("extra column `{col}` given twice"));
        }
        if values.len() != batch.num_rows() {
            return Err(format!(
                "extra column `{col}` has {} values, the recording {} samples",
                values.len(),
                batch.num_rows()
            ));
        }
        fields.push(Field::new(&col, DataType::Float64, false));
        cols.push(Arc::new(Float64Array::from(values.clone())));
    }
    RecordBatch::try_new(Arc::new(Schema::new(fields)), cols).map_err(|e| e.to_string())
}

/// Refuses a batch with a non-finite float: a NaN or infinite sample is a
/// fault upstream (a diverged simulation, a broken import), never data.
fn check_finite(batch: &RecordBatch) -> std::result::Result<(), String> {
    for (field, col) in batch.schema().fields().iter().zip(batch.columns()) {
        let Some(a) = col.as_any().downcast_ref::<Float64Array>() else {
            continue;
        };
        if a.null_count() > 0 {
            continue; // a group not carried: all null
        }
        if let Some(r) = a.values().iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "column `{}`: row {r} is {} (every sample must be a finite number)",
                field.name(),
                a.value(r)
            ));
        }
    }
    Ok(())
}

/// Writes a dataset directory. See the [module docs](self).
///
/// `write_trial` takes `&self`: the writer is `Sync`, so a parallel runner
/// can write each trial from the thread that simulated it.
#[derive(Debug)]
pub struct DatasetWriter {
    dir: PathBuf,
    tmp: PathBuf,
    force: bool,
    written: Mutex<BTreeSet<String>>,
    finished: bool,
    /// Registers `tmp` for removal on SIGINT/SIGTERM.
    _guard: crate::atomic::TempGuard,
}

impl DatasetWriter {
    /// Starts writing the dataset directory `dir`.
    ///
    /// Refuses an existing `dir` that is not empty unless `force`; with
    /// `force`, an existing `dir` is replaced at [`finish`](Self::finish)
    /// only if it is empty or looks like a dataset (holds a `manifest.json`),
    /// so a mistyped `--out` cannot wipe an unrelated folder. The parent
    /// folder is created if needed. Writing happens in `DIR.tmp-<pid>`.
    pub fn create(dir: impl AsRef<Path>, force: bool) -> Result<Self> {
        let dir = dir.as_ref().to_path_buf();
        let name = dir
            .file_name()
            .ok_or_else(|| Error::format(&dir, "not a usable dataset folder name"))?
            .to_owned();
        match fs::metadata(&dir) {
            Ok(md) if !md.is_dir() => {
                return Err(Error::format(&dir, "exists and is not a folder"));
            }
            Ok(_) => {
                let mut entries = fs::read_dir(&dir).map_err(|e| Error::io(&dir, e))?;
                if entries.next().is_some() {
                    if !force {
                        return Err(Error::format(
                            &dir,
                            "output folder exists and is not empty (use --force to replace it)",
                        ));
                    }
                    if !dir.join(MANIFEST_FILE).is_file() {
                        return Err(Error::format(
                            &dir,
                            format!(
                                "output folder is not empty and holds no {MANIFEST_FILE}: \
                                 refusing to replace a folder that is not a dataset, even with --force"
                            ),
                        ));
                    }
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(Error::io(&dir, e)),
        }
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        fs::create_dir_all(&parent).map_err(|e| Error::io(&parent, e))?;
        // Folders of runs that were killed (SIGKILL, power cut) go now.
        crate::atomic::remove_stale_temp_dirs(&parent, &name.to_string_lossy());
        let mut tmp_name = name;
        tmp_name.push(format!(".tmp-{}", std::process::id()));
        let tmp = parent.join(tmp_name);
        let guard = crate::atomic::TempGuard::new(&tmp);
        if tmp.exists() {
            fs::remove_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))?;
        }
        fs::create_dir(&tmp).map_err(|e| Error::io(&tmp, e))?;
        let trials = tmp.join(TRIALS_DIR);
        if let Err(e) = fs::create_dir(&trials) {
            let _ = fs::remove_dir_all(&tmp);
            return Err(Error::io(&trials, e));
        }
        Ok(DatasetWriter {
            dir,
            tmp,
            force,
            written: Mutex::new(BTreeSet::new()),
            finished: false,
            _guard: guard,
        })
    }

    /// The final dataset directory.
    #[must_use]
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The temporary folder being written.
    #[must_use]
    pub fn temp_dir(&self) -> &Path {
        &self.tmp
    }

    /// Writes one trial's Parquet file `trials/<meta.id>.parquet` now.
    ///
    /// Checks that `meta` agrees with the data (`id` equals
    /// `recording.trial_id` and is a valid file stem, `n_samples` equals the
    /// recording's length, `has_truth` equals `truth.is_some()`, every signal
    /// has that length, every sample is finite, the id was not written
    /// before); any disagreement is an [`Error::Format`] naming the trial.
    pub fn write_trial(
        &self,
        meta: &TrialMeta,
        recording: &Recording,
        truth: Option<&GroundTruth>,
    ) -> Result<()> {
        self.write_trial_with_extra(meta, recording, truth, &[])
    }

    /// [`write_trial`](Self::write_trial) with further float64 columns
    /// after the standard ones: `(name, values)` is written as column
    /// `x_<name>` (a torque, a marker: what the rig logs beyond the
    /// format). Names are ASCII letters, digits and `_`, unique; each series
    /// has the recording's length and finite values. Read them back with
    /// [`Dataset::load_extra`].
    pub fn write_trial_with_extra(
        &self,
        meta: &TrialMeta,
        recording: &Recording,
        truth: Option<&GroundTruth>,
        extra: &[(String, Vec<f64>)],
    ) -> Result<()> {
        let path = self
            .tmp
            .join(TRIALS_DIR)
            .join(format!("{}.parquet", meta.id));
        let fail = |m: String| Error::format(&path, format!("trial `{}`: {m}", meta.id));
        check_trial_id(&meta.id).map_err(&fail)?;
        if meta.id != recording.trial_id {
            return Err(fail(format!(
                "metadata id differs from the recording's trial_id `{}`",
                recording.trial_id
            )));
        }
        if meta.n_samples != recording.len() {
            return Err(fail(format!(
                "metadata n_samples = {} but the recording has {} samples",
                meta.n_samples,
                recording.len()
            )));
        }
        if meta.has_truth != truth.is_some() {
            return Err(fail(format!(
                "metadata has_truth = {} but ground truth was {}given",
                meta.has_truth,
                if truth.is_some() { "" } else { "not " }
            )));
        }
        check_lengths(recording, truth).map_err(&fail)?;
        check_trial_meta(meta).map_err(|(field, m)| fail(format!("metadata `{field}`: {m}")))?;
        if let Some(&last) = recording.time.last().filter(|&&l| meta.beep_time > l) {
            return Err(fail(format!(
                "metadata beep_time = {} s is after the end of the recording ({last} s)",
                meta.beep_time
            )));
        }
        {
            let mut w = self.written.lock().unwrap_or_else(|p| p.into_inner());
            if !w.insert(meta.id.clone()) {
                return Err(fail("written twice (trial ids must be unique)".into()));
            }
        }
        let mut batch = to_batch(recording, truth).map_err(&fail)?;
        if !extra.is_empty() {
            batch = with_extra(batch, extra).map_err(&fail)?;
        }
        check_finite(&batch).map_err(&fail)?;
        let meta_json = serde_json::to_string(meta)
            .map_err(|e| fail(format!("cannot serialise the trial metadata: {e}")))?;
        let kv = vec![
            KeyValue::new(META_KEY_FORMAT.to_string(), FORMAT_VERSION.to_string()),
            KeyValue::new(
                META_KEY_RATE.to_string(),
                format!("{:?}", recording.sample_rate_hz),
            ),
            KeyValue::new(META_KEY_TRIAL.to_string(), meta_json),
        ];
        let file = fs::File::create(&path).map_err(|e| Error::io(&path, e))?;
        let pq = |e: parquet::errors::ParquetError| fail(format!("writing Parquet: {e}"));
        let extra_cols: Vec<String> = extra
            .iter()
            .map(|(n, _)| format!("{EXTRA_PREFIX}{n}"))
            .collect();
        let mut writer = ArrowWriter::try_new(
            BufWriter::new(file),
            batch.schema(),
            Some(writer_properties(kv, &extra_cols)),
        )
        .map_err(pq)?;
        writer.write(&batch).map_err(pq)?;
        writer.close().map_err(pq)?;
        Ok(())
    }

    /// Copies `src`, the finished sample file of trial `id` in another
    /// dataset, into this one as `trials/<id>.parquet`, byte for byte (the
    /// shard merge: the bytes stay exactly those the simulator wrote, whatever
    /// the format's columns or encodings). Checks the id as
    /// [`write_trial`](Self::write_trial) does; the file's content is the
    /// caller's to have checked (e.g. by [`Dataset::open`] of its dataset).
    pub fn copy_trial(&self, id: &str, src: &Path) -> Result<()> {
        let path = self.tmp.join(TRIALS_DIR).join(format!("{id}.parquet"));
        check_trial_id(id).map_err(|m| Error::format(src, m))?;
        {
            let mut w = self.written.lock().unwrap_or_else(|p| p.into_inner());
            if !w.insert(id.to_string()) {
                return Err(Error::format(
                    src,
                    format!("trial `{id}` written twice (trial ids must be unique)"),
                ));
            }
        }
        fs::copy(src, &path).map_err(|e| Error::io(src, e))?;
        Ok(())
    }

    /// Writes `manifest` as `manifest.json` and moves the dataset into place.
    ///
    /// The manifest's trials must be exactly the trials written (in the order
    /// the caller wants, normally study order); `format_version` is set to
    /// [`FORMAT_VERSION`].
    pub fn finish(mut self, mut manifest: DatasetManifest) -> Result<DatasetManifest> {
        manifest.format_version = FORMAT_VERSION;
        let mpath = self.tmp.join(MANIFEST_FILE);
        {
            let written = self.written.lock().unwrap_or_else(|p| p.into_inner());
            let mut listed = BTreeSet::new();
            for t in &manifest.trials {
                if !listed.insert(t.id.as_str()) {
                    return Err(Error::format(
                        &mpath,
                        format!("trial `{}` listed twice", t.id),
                    ));
                }
                if !written.contains(&t.id) {
                    return Err(Error::format(
                        &mpath,
                        format!("trial `{}` listed but never written", t.id),
                    ));
                }
            }
            if let Some(extra) = written.iter().find(|id| !listed.contains(id.as_str())) {
                return Err(Error::format(
                    &mpath,
                    format!("trial `{extra}` written but not listed in the manifest"),
                ));
            }
        }
        let mut text = serde_json::to_string_pretty(&manifest)
            .map_err(|e| Error::format(&mpath, format!("cannot serialise manifest: {e}")))?;
        text.push('\n');
        fs::File::create(&mpath)
            .and_then(|mut f| {
                std::io::Write::write_all(&mut f, text.as_bytes())?;
                f.sync_all()
            })
            .map_err(|e| Error::io(&mpath, e))?;

        // Move into place; an existing dataset is replaced only with --force.
        let force = self.force;
        crate::atomic::rename_dir_into_place(&self.tmp, &self.dir, |d| {
            force && d.join(MANIFEST_FILE).is_file()
        })?;
        self.finished = true;
        Ok(manifest)
    }
}

impl Drop for DatasetWriter {
    fn drop(&mut self) {
        if !self.finished {
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

/// Total size in bytes of the files under `dir` (recursively).
pub fn size_on_disk(dir: impl AsRef<Path>) -> Result<u64> {
    let dir = dir.as_ref();
    let mut total = 0;
    for entry in fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let entry = entry.map_err(|e| Error::io(dir, e))?;
        let md = entry.metadata().map_err(|e| Error::io(entry.path(), e))?;
        if md.is_dir() {
            total += size_on_disk(entry.path())?;
        } else {
            total += md.len();
        }
    }
    Ok(total)
}

/// An open dataset directory. See the [module docs](self).
#[derive(Debug, Clone)]
pub struct Dataset {
    dir: PathBuf,
    manifest: DatasetManifest,
}

/// Line and column (1-based) of a `serde_json` error, for messages.
fn json_error(path: &Path, e: &serde_json::Error) -> Error {
    Error::format(
        path,
        format!("line {}, column {}: {e}", e.line(), e.column()),
    )
}

impl Dataset {
    /// Opens the dataset directory `dir`: reads and checks `manifest.json`
    /// (format version, unique trial ids, goal count per trial) and that
    /// each trial's Parquet file exists.
    pub fn open(dir: impl AsRef<Path>) -> Result<Self> {
        let dir = dir.as_ref().to_path_buf();
        match fs::metadata(&dir) {
            Ok(md) if md.is_dir() => {}
            Ok(_) => return Err(Error::format(&dir, "not a dataset folder (it is a file)")),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(Error::format(&dir, "no such dataset folder"));
            }
            Err(e) => return Err(Error::io(&dir, e)),
        }
        let mpath = dir.join(MANIFEST_FILE);
        let text = match fs::read_to_string(&mpath) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(Error::format(
                    &mpath,
                    "missing: not a dataset folder (expected manifest.json and trials/)",
                ));
            }
            Err(e) => return Err(Error::io(&mpath, e)),
        };
        // Check the version before the full parse, so that a future format
        // gets a version message rather than a field error.
        let value: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| json_error(&mpath, &e))?;
        match value
            .get("format_version")
            .and_then(serde_json::Value::as_u64)
        {
            Some(v) if v == u64::from(FORMAT_VERSION) => {}
            Some(v) => {
                return Err(Error::format(
                    &mpath,
                    format!(
                        "field `format_version`: dataset format version {v} is not supported \
                         (this comanip reads version {FORMAT_VERSION})"
                    ),
                ));
            }
            None => {
                return Err(Error::format(
                    &mpath,
                    "field `format_version`: missing or not an unsigned integer",
                ));
            }
        }
        let manifest: DatasetManifest =
            serde_json::from_str(&text).map_err(|e| json_error(&mpath, &e))?;
        if !(manifest.sample_rate_hz.is_finite() && manifest.sample_rate_hz > 0.0) {
            return Err(Error::format(
                &mpath,
                format!(
                    "field `sample_rate_hz`: expected a positive number, found {}",
                    manifest.sample_rate_hz
                ),
            ));
        }
        let mut ids = BTreeSet::new();
        for (i, t) in manifest.trials.iter().enumerate() {
            check_trial_id(&t.id)
                .map_err(|m| Error::format(&mpath, format!("field `trials[{i}].id`: {m}")))?;
            if !ids.insert(t.id.as_str()) {
                return Err(Error::format(
                    &mpath,
                    format!("field `trials[{i}].id`: trial `{}` listed twice", t.id),
                ));
            }
            check_trial_meta(t).map_err(|(field, m)| {
                Error::format(&mpath, format!("field `trials[{i}].{field}`: {m}"))
            })?;
            let file = dir.join(TRIALS_DIR).join(format!("{}.parquet", t.id));
            if !file.is_file() {
                return Err(Error::format(
                    &file,
                    format!("missing sample file of trial `{}`", t.id),
                ));
            }
        }
        Ok(Dataset { dir, manifest })
    }

    /// The dataset directory.
    #[must_use]
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The manifest.
    #[must_use]
    pub fn manifest(&self) -> &DatasetManifest {
        &self.manifest
    }

    /// The trials, in study order.
    #[must_use]
    pub fn trials(&self) -> &[TrialMeta] {
        &self.manifest.trials
    }

    /// Number of trials.
    #[must_use]
    pub fn len(&self) -> usize {
        self.manifest.trials.len()
    }

    /// `true` when the dataset has no trials.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.manifest.trials.is_empty()
    }

    /// Position of the trial with id `id` in [`trials`](Self::trials).
    #[must_use]
    pub fn index_of(&self, id: &str) -> Option<usize> {
        self.manifest.trials.iter().position(|t| t.id == id)
    }

    /// Path of trial `index`'s Parquet file.
    ///
    /// # Panics
    /// If `index >= self.len()`.
    #[must_use]
    pub fn trial_path(&self, index: usize) -> PathBuf {
        self.dir
            .join(TRIALS_DIR)
            .join(format!("{}.parquet", self.manifest.trials[index].id))
    }

    /// Loads the trial with id `id`; an unknown id is an error listing a few
    /// of the known ones.
    pub fn load_id(&self, id: &str) -> Result<(Recording, Option<GroundTruth>)> {
        match self.index_of(id) {
            Some(i) => self.load(i),
            None => {
                let known: Vec<&str> = self
                    .manifest
                    .trials
                    .iter()
                    .take(5)
                    .map(|t| t.id.as_str())
                    .collect();
                let more = if self.len() > known.len() {
                    ", ..."
                } else {
                    ""
                };
                Err(Error::format(
                    self.dir.join(MANIFEST_FILE),
                    format!(
                        "no trial with id `{id}` ({} trials: {}{more})",
                        self.len(),
                        known.join(", ")
                    ),
                ))
            }
        }
    }

    /// The manifest entry of trial `index`, or an error naming the manifest.
    fn trial_meta(&self, index: usize) -> Result<&TrialMeta> {
        self.manifest.trials.get(index).ok_or_else(|| {
            Error::format(
                self.dir.join(MANIFEST_FILE),
                format!("trial index {index} out of range ({} trials)", self.len()),
            )
        })
    }

    /// The extra columns (`x_<name>`, float64) of trial `index`, as
    /// `(name, values)` in file order; none for a file without them.
    pub fn load_extra(&self, index: usize) -> Result<Vec<(String, Vec<f64>)>> {
        let meta = self.trial_meta(index)?;
        let path = self.trial_path(index);
        let batch = read_batch(&path, meta.n_samples)?;
        let cols = Columns {
            path: &path,
            batch: &batch,
        };
        let mut out = Vec::new();
        for f in batch.schema().fields() {
            if let Some(name) = f.name().strip_prefix(EXTRA_PREFIX) {
                out.push((name.to_string(), cols.f64(f.name())?.to_vec()));
            }
        }
        Ok(out)
    }

    /// Loads trial `index` (position in [`trials`](Self::trials)): its
    /// recording and, when the file has them, the ground-truth columns.
    ///
    /// Errors name the file and the column: unreadable Parquet, a missing
    /// column, a column of the wrong type or with nulls, a row count that
    /// differs from the manifest, times that do not increase, truth codes
    /// out of range.
    pub fn load(&self, index: usize) -> Result<(Recording, Option<GroundTruth>)> {
        let meta = self.trial_meta(index)?;
        let path = self.trial_path(index);
        let manifest = ManifestField {
            path: &self.dir.join(MANIFEST_FILE),
            index,
        };
        read_trial(&path, meta, self.manifest.sample_rate_hz, &manifest)
    }
}

/// Where a trial's manifest entry is, for errors that blame the manifest.
struct ManifestField<'a> {
    path: &'a Path,
    index: usize,
}

impl ManifestField<'_> {
    /// An error on field `trials[index].<field>` of the manifest.
    fn error(&self, field: &str, message: impl std::fmt::Display) -> Error {
        Error::format(
            self.path,
            format!("field `trials[{}].{field}`: {message}", self.index),
        )
    }
}

/// Column access on a decoded batch, with errors naming file and column.
struct Columns<'a> {
    path: &'a Path,
    batch: &'a RecordBatch,
}

impl Columns<'_> {
    fn get(&self, name: &str, expected: &DataType) -> Result<&ArrayRef> {
        let i = self.batch.schema().index_of(name).map_err(|_| {
            Error::format(self.path, format!("missing column `{name}` ({expected})"))
        })?;
        let col = self.batch.column(i);
        if col.data_type() != expected {
            return Err(Error::format(
                self.path,
                format!(
                    "column `{name}`: expected {expected}, found {}",
                    col.data_type()
                ),
            ));
        }
        if col.null_count() > 0 {
            let row = (0..col.len()).find(|&r| col.is_null(r)).unwrap_or(0);
            return Err(Error::format(
                self.path,
                format!("column `{name}`: null value at row {row} (nulls are not allowed)"),
            ));
        }
        Ok(col)
    }

    /// A float64 column, every value finite.
    fn f64(&self, name: &str) -> Result<&[f64]> {
        let c = self.get(name, &DataType::Float64)?;
        let a = c
            .as_any()
            .downcast_ref::<Float64Array>()
            .ok_or_else(|| Error::format(self.path, format!("column `{name}`: not float64")))?;
        let v = &a.values()[..];
        if let Some(r) = v.iter().position(|x| !x.is_finite()) {
            return Err(Error::format(
                self.path,
                format!(
                    "column `{name}`: row {r} is {} (every sample must be a finite number)",
                    v[r]
                ),
            ));
        }
        Ok(v)
    }

    /// Whether an optional group of columns is carried: `Ok(true)` when
    /// every column is there without a null, `Ok(false)` when every column
    /// is missing or all null (not recorded), an error naming the column
    /// that breaks the rule otherwise (`what` names the group).
    fn group(&self, names: &[&str], what: &str) -> Result<bool> {
        let state = |n: &str| -> Option<(usize, usize)> {
            let i = self.batch.schema().index_of(n).ok()?;
            let c = self.batch.column(i);
            Some((c.null_count(), c.len()))
        };
        let absent = |n: &&str| match state(n) {
            None => true,
            // an empty file has no row to carry the group
            Some((nulls, len)) => nulls == len,
        };
        if names.iter().all(absent) {
            return Ok(false);
        }
        for &n in names {
            match state(n) {
                None => {
                    return Err(Error::format(
                        self.path,
                        format!(
                            "missing column `{n}` (float64) while other {what} columns hold data \
                             (the group is all there or all null)"
                        ),
                    ))
                }
                Some((nulls, len)) if nulls > 0 => {
                    let c = self
                        .batch
                        .column(self.batch.schema().index_of(n).unwrap_or(0));
                    let row = (0..len).find(|&r| c.is_null(r)).unwrap_or(0);
                    return Err(Error::format(
                        self.path,
                        format!(
                            "column `{n}`: null value at row {row} while the {what} columns hold data \
                             (a group is all null when not recorded, never partly)"
                        ),
                    ));
                }
                Some(_) => {}
            }
        }
        Ok(true)
    }

    /// Checks the optional `trial` column: when present (files written
    /// before it was added lack it), every row holds `id`.
    fn check_trial_column(&self, id: &str) -> Result<()> {
        let Ok(i) = self.batch.schema().index_of(TRIAL_COLUMN) else {
            return Ok(());
        };
        let col = self.batch.column(i);
        let values: Box<dyn Iterator<Item = Option<&str>>> =
            if let Some(a) = col.as_any().downcast_ref::<StringArray>() {
                Box::new(a.iter())
            } else if let Some(a) = col.as_any().downcast_ref::<LargeStringArray>() {
                Box::new(a.iter())
            } else {
                return Err(Error::format(
                    self.path,
                    format!(
                        "column `{TRIAL_COLUMN}`: expected utf8 (the trial id), found {}",
                        col.data_type()
                    ),
                ));
            };
        for (r, v) in values.enumerate() {
            if v != Some(id) {
                return Err(Error::format(
                    self.path,
                    format!(
                        "column `{TRIAL_COLUMN}`: row {r} holds {}, expected the trial id `{id}` \
                         (from the manifest)",
                        v.map_or("null".to_string(), |v| format!("`{v}`"))
                    ),
                ));
            }
        }
        Ok(())
    }

    fn u8(&self, name: &str) -> Result<&[u8]> {
        let c = self.get(name, &DataType::UInt8)?;
        let a = c
            .as_any()
            .downcast_ref::<UInt8Array>()
            .ok_or_else(|| Error::format(self.path, format!("column `{name}`: not uint8")))?;
        Ok(&a.values()[..])
    }

    fn vec3(&self, names: [&str; 3]) -> Result<Vec<[f64; 3]>> {
        let [a, b, c] = [
            self.f64(names[0])?,
            self.f64(names[1])?,
            self.f64(names[2])?,
        ];
        Ok((0..a.len()).map(|i| [a[i], b[i], c[i]]).collect())
    }
}

/// Relative disagreement between the manifest's `sample_rate_hz` and the
/// mean sample spacing of `t` that is refused. Written files are on a uniform
/// grid (`i / rate`, exact to rounding), so 1 % is far above rounding and
/// far below any real mix-up (200 Hz labelled 100 Hz, ms read as s).
const RATE_TOLERANCE: f64 = 0.01;

/// Checks the time column against the manifest: the mean spacing matches
/// `sample_rate_hz`, the beep time lies within the recording.
fn check_time_against_meta(
    time: &[f64],
    meta: &TrialMeta,
    sample_rate_hz: f64,
    path: &Path,
    manifest: &ManifestField<'_>,
) -> Result<()> {
    let (Some(&first), Some(&last)) = (time.first(), time.last()) else {
        return Ok(());
    };
    if time.len() >= 2 {
        let rate = (time.len() - 1) as f64 / (last - first);
        if (rate - sample_rate_hz).abs() > RATE_TOLERANCE * sample_rate_hz {
            return Err(Error::format(
                manifest.path,
                format!(
                    "field `sample_rate_hz`: {sample_rate_hz} Hz, but column `t` of {} \
                     holds {} samples over {:.6} s ({rate:.3} Hz)",
                    path.display(),
                    time.len(),
                    last - first
                ),
            ));
        }
    }
    if meta.beep_time > last {
        return Err(manifest.error(
            "beep_time",
            format!(
                "{} s is after the end of the recording (column `t` of {} ends at {last} s)",
                meta.beep_time,
                path.display()
            ),
        ));
    }
    Ok(())
}

/// Reads one trial file written by [`DatasetWriter::write_trial`].
fn read_trial(
    path: &Path,
    meta: &TrialMeta,
    sample_rate_hz: f64,
    manifest: &ManifestField<'_>,
) -> Result<(Recording, Option<GroundTruth>)> {
    let batch = read_batch(path, meta.n_samples)?;
    finish_read(path, meta, sample_rate_hz, manifest, &batch)
}

/// Reads the one batch of a trial file that should hold `n_samples` rows;
/// checks the row count and that column names are unique.
fn read_batch(path: &Path, n_samples: usize) -> Result<RecordBatch> {
    let file = fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let damaged = |e: parquet::errors::ParquetError| {
        Error::format(path, format!("damaged or not a Parquet file: {e}"))
    };
    // One batch of up to n_samples + 1 rows: a file with more rows than the
    // manifest says shows up as a row-count mismatch, never as a second batch.
    let mut reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(damaged)?
        .with_batch_size(n_samples + 1)
        .build()
        .map_err(damaged)?;
    let schema = reader.schema();
    let batch = match reader.next() {
        None => RecordBatch::new_empty(schema),
        Some(b) => b.map_err(|e| Error::format(path, format!("damaged Parquet data: {e}")))?,
    };
    if batch.num_rows() != n_samples {
        let mut rows = batch.num_rows();
        for b in reader {
            rows += b.map(|b| b.num_rows()).unwrap_or(0);
        }
        return Err(Error::format(
            path,
            format!(
                "has {rows} rows but the manifest says n_samples = {}",
                n_samples
            ),
        ));
    }
    {
        let schema = batch.schema();
        let mut seen = BTreeSet::new();
        if let Some(f) = schema.fields().iter().find(|f| !seen.insert(f.name())) {
            return Err(Error::format(
                path,
                format!(
                    "column `{}` appears twice (column names must be unique)",
                    f.name()
                ),
            ));
        }
    }
    Ok(batch)
}

/// The signals of a trial from its batch, checked against the manifest.
fn finish_read(
    path: &Path,
    meta: &TrialMeta,
    sample_rate_hz: f64,
    manifest: &ManifestField<'_>,
    batch: &RecordBatch,
) -> Result<(Recording, Option<GroundTruth>)> {
    let cols = Columns { path, batch };

    let time = cols.f64("t")?.to_vec();
    if let Some(i) = time
        .windows(2)
        .position(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(Error::format(
            path,
            format!(
                "column `t`: times must increase strictly, but row {} has {} after {}",
                i + 1,
                time[i + 1],
                time[i]
            ),
        ));
    }
    check_time_against_meta(&time, meta, sample_rate_hz, path, manifest)?;
    let mut handles: [HandleSignals; 2] = Default::default();
    for (k, h) in handles.iter_mut().enumerate() {
        let n = handle_columns(k + 1);
        let s: Vec<&str> = n.iter().map(String::as_str).collect();
        h.force = cols.vec3([s[0], s[1], s[2]])?;
        h.position = cols.vec3([s[3], s[4], s[5]])?;
        h.velocity = cols.vec3([s[6], s[7], s[8]])?;
    }
    cols.check_trial_column(&meta.id)?;
    let tray = if cols.group(&TRAY_POSE_COLUMNS, "tray pose")? {
        let t = TRAY_POSE_COLUMNS;
        let (qw, qx, qy, qz) = (
            cols.f64(t[3])?,
            cols.f64(t[4])?,
            cols.f64(t[5])?,
            cols.f64(t[6])?,
        );
        let imu = cols.group(&IMU_COLUMNS, "IMU")?;
        let i = IMU_COLUMNS;
        Some(TraySignals {
            position: cols.vec3([t[0], t[1], t[2]])?,
            orientation: (0..qw.len())
                .map(|i| [qw[i], qx[i], qy[i], qz[i]])
                .collect(),
            imu_accel: if imu {
                cols.vec3([i[0], i[1], i[2]])?
            } else {
                Vec::new()
            },
            imu_gyro: if imu {
                cols.vec3([i[3], i[4], i[5]])?
            } else {
                Vec::new()
            },
        })
    } else {
        if cols.group(&IMU_COLUMNS, "IMU")? {
            return Err(Error::format(
                path,
                "the IMU columns hold data but the tray pose columns (tray_x ... tray_qz) do not; \
                 the IMU group needs the pose group",
            ));
        }
        None
    };
    let truth = if meta.has_truth {
        let n_goals = meta.goals.len();
        let mut intent: [Vec<Label>; 2] = Default::default();
        let mut phase: [Vec<Phase>; 2] = Default::default();
        for k in 0..2 {
            let iname = format!("truth_intent{}", k + 1);
            let codes = cols.u8(&iname)?;
            if let Some(r) = codes.iter().position(|&c| c as usize > n_goals) {
                // The codes were written against the layout the trial was
                // simulated in: a goal beyond the manifest's list means the
                // list is short, not that the file is damaged.
                return Err(manifest.error(
                    "goals",
                    format!(
                        "lists {n_goals} goals, but column `{iname}` of {} names goal {} \
                         at row {r} (a shortened goal list, or a damaged truth column)",
                        path.display(),
                        codes[r]
                    ),
                ));
            }
            intent[k] = codes.iter().map(|&c| Label(c)).collect();
            let pname = format!("truth_phase{}", k + 1);
            let codes = cols.u8(&pname)?;
            let mut ph = Vec::with_capacity(codes.len());
            for (r, &c) in codes.iter().enumerate() {
                ph.push(Phase::from_code(c).ok_or_else(|| {
                    Error::format(
                        path,
                        format!("column `{pname}`: row {r} has code {c}, expected 0 to 4"),
                    )
                })?);
            }
            phase[k] = ph;
        }
        Some(GroundTruth { intent, phase })
    } else {
        None
    };
    let rec = Recording {
        trial_id: meta.id.clone(),
        sample_rate_hz,
        time,
        beep_time: meta.beep_time,
        goals: meta.goals.clone(),
        handles,
        tray,
    };
    Ok((rec, truth))
}

#[cfg(test)]
mod tests {
    use super::*;
    use recording::{Goal, GoalConfig, Outcome};

    fn goals() -> Vec<Goal> {
        (1..=3)
            .map(|i| Goal {
                name: format!("g{i}"),
                position: [2.4 * (i as f64 - 2.0).sin(), 2.4],
            })
            .collect()
    }

    /// A recording with awkward values (negative zero, subnormals, huge and
    /// tiny magnitudes) to prove the round trip is bit-exact.
    pub(crate) fn sample(id: &str, n: usize, tray: bool) -> (Recording, GroundTruth) {
        let odd = [-0.0, f64::MIN_POSITIVE / 3.0, 1e300, -1e-300, 0.1 + 0.2];
        let v = |i: usize, c: usize| -> f64 {
            if i % 17 == c {
                odd[(i + c) % odd.len()]
            } else {
                ((i * 31 + c * 7) as f64 * 0.013).sin() * (c as f64 + 1.0)
            }
        };
        let v3 = |c: usize| {
            (0..n)
                .map(|i| [v(i, c), v(i, c + 1), v(i, c + 2)])
                .collect::<Vec<_>>()
        };
        let handles = [0, 1].map(|k| HandleSignals {
            force: v3(10 * k),
            position: v3(10 * k + 3),
            velocity: v3(10 * k + 6),
        });
        let tray = tray.then(|| TraySignals {
            position: v3(20),
            orientation: (0..n)
                .map(|i| [1.0, v(i, 1) * 1e-3, 0.0, v(i, 2) * 1e-3])
                .collect(),
            imu_accel: v3(23),
            imu_gyro: v3(26),
        });
        let rec = Recording {
            trial_id: id.to_string(),
            sample_rate_hz: 200.0,
            time: (0..n).map(|i| i as f64 / 200.0).collect(),
            // after the end of a short recording the beep would be refused
            beep_time: 0.5f64.min(n.saturating_sub(1) as f64 / 200.0),
            goals: goals(),
            handles,
            tray,
        };
        let truth = GroundTruth {
            intent: [0, 1].map(|k| (0..n).map(|i| Label(((i / 50 + k) % 4) as u8)).collect()),
            phase: [0, 1].map(|k| (0..n).map(|i| Phase::ALL[(i / 40 + k) % 5]).collect()),
        };
        (rec, truth)
    }

    /// The partners of the test trials: a hard partner toward g1 and a
    /// follower.
    pub(crate) const PARTNERS: [GoalConfig; 2] = [GoalConfig::hard(1), GoalConfig::follower()];

    pub(crate) fn meta_for(rec: &Recording, index: usize, has_truth: bool) -> TrialMeta {
        TrialMeta {
            outcome: Outcome {
                reached_goal: Some(1),
                timed_out: false,
                conceded_at: [None, Some(1.25)],
            },
            has_truth,
            ..TrialMeta::for_recording(rec, index, "d00", PARTNERS)
        }
    }

    fn manifest(trials: Vec<TrialMeta>) -> DatasetManifest {
        DatasetManifest {
            format_version: 0,
            comanip_version: "test".into(),
            source: "simulate".into(),
            seed: Some(7),
            study: Some("seed = 7\n".into()),
            sample_rate_hz: 200.0,
            trials,
        }
    }

    fn write(dir: &Path, items: &[(Recording, Option<GroundTruth>)]) -> DatasetManifest {
        let w = DatasetWriter::create(dir, false).unwrap();
        let mut metas = Vec::new();
        for (i, (r, t)) in items.iter().enumerate() {
            let m = meta_for(r, i, t.is_some());
            w.write_trial(&m, r, t.as_ref()).unwrap();
            metas.push(m);
        }
        w.finish(manifest(metas)).unwrap()
    }

    fn bits3(v: &[[f64; 3]]) -> Vec<[u64; 3]> {
        v.iter().map(|a| a.map(f64::to_bits)).collect()
    }

    #[test]
    fn round_trip_is_bit_exact() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("ds");
        let (r1, t1) = sample("t0001", 1234, true);
        let (r2, _) = sample("t0002", 300, false);
        let m = write(&dir, &[(r1.clone(), Some(t1.clone())), (r2.clone(), None)]);
        assert_eq!(m.format_version, FORMAT_VERSION);
        let ds = Dataset::open(&dir).unwrap();
        assert_eq!(ds.manifest(), &m);
        assert_eq!(ds.trials().len(), 2);
        let (b1, bt1) = ds.load(0).unwrap();
        let (b2, bt2) = ds.load_id("t0002").unwrap();
        assert_eq!(bt1.as_ref(), Some(&t1));
        assert!(bt2.is_none());
        for (a, b) in [(&r1, &b1), (&r2, &b2)] {
            assert_eq!(
                a.time.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                b.time.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
            );
            for k in 0..2 {
                assert_eq!(bits3(&a.handles[k].force), bits3(&b.handles[k].force));
                assert_eq!(bits3(&a.handles[k].position), bits3(&b.handles[k].position));
                assert_eq!(bits3(&a.handles[k].velocity), bits3(&b.handles[k].velocity));
            }
            assert_eq!(a.tray.is_some(), b.tray.is_some());
            if let (Some(x), Some(y)) = (&a.tray, &b.tray) {
                assert_eq!(bits3(&x.imu_accel), bits3(&y.imu_accel));
                assert_eq!(bits3(&x.imu_gyro), bits3(&y.imu_gyro));
                assert_eq!(bits3(&x.position), bits3(&y.position));
                let q = |v: &[[f64; 4]]| v.iter().map(|a| a.map(f64::to_bits)).collect::<Vec<_>>();
                assert_eq!(q(&x.orientation), q(&y.orientation));
            }
            assert_eq!(a.trial_id, b.trial_id);
            assert_eq!(a.beep_time.to_bits(), b.beep_time.to_bits());
            assert_eq!(a.goals, b.goals);
        }
        // Negative zero survived as negative zero.
        assert!(b1.handles[0]
            .force
            .iter()
            .any(|f| f[0] == 0.0 && f[0].is_sign_negative()));
        assert!(!tmp
            .path()
            .join(format!("ds.tmp-{}", std::process::id()))
            .exists());
    }

    #[test]
    fn same_input_gives_same_bytes() {
        let tmp = tempfile::tempdir().unwrap();
        let (r, t) = sample("a", 500, true);
        for d in ["x", "y"] {
            write(&tmp.path().join(d), &[(r.clone(), Some(t.clone()))]);
        }
        for f in ["manifest.json", "trials/a.parquet"] {
            let a = fs::read(tmp.path().join("x").join(f)).unwrap();
            let b = fs::read(tmp.path().join("y").join(f)).unwrap();
            assert_eq!(a, b, "{f} differs");
        }
    }

    #[test]
    fn empty_recording_round_trips() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("ds");
        // (an empty file carries no optional group: no tray)
        let (r, t) = sample("e", 0, false);
        write(&dir, &[(r.clone(), Some(t.clone()))]);
        let (b, bt) = Dataset::open(&dir).unwrap().load(0).unwrap();
        assert_eq!(b, r);
        assert_eq!(bt, Some(t));
    }

    #[test]
    fn non_empty_dir_refused_without_force_and_non_dataset_even_with_force() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("ds");
        fs::create_dir(&dir).unwrap();
        fs::write(dir.join("notes.txt"), "keep me").unwrap();
        let e = DatasetWriter::create(&dir, false).unwrap_err().to_string();
        assert!(e.contains("not empty") && e.contains("--force"), "{e}");
        let e = DatasetWriter::create(&dir, true).unwrap_err().to_string();
        assert!(e.contains("not a dataset"), "{e}");
        assert_eq!(fs::read_dir(tmp.path()).unwrap().count(), 1);
        assert!(dir.join("notes.txt").exists());
    }

    #[test]
    fn force_replaces_an_existing_dataset() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("ds");
        let (r, t) = sample("old", 10, true);
        write(&dir, &[(r, Some(t))]);
        let w = DatasetWriter::create(&dir, true).unwrap();
        let (r, _) = sample("new", 20, false);
        let m = meta_for(&r, 0, false);
        w.write_trial(&m, &r, None).unwrap();
        w.finish(manifest(vec![m])).unwrap();
        let ds = Dataset::open(&dir).unwrap();
        assert_eq!(ds.trials()[0].id, "new");
        assert!(!dir.join("trials/old.parquet").exists());
        assert_eq!(fs::read_dir(tmp.path()).unwrap().count(), 1);
    }

    #[test]
    fn drop_without_finish_leaves_nothing() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("ds");
        {
            let w = DatasetWriter::create(&dir, false).unwrap();
            let (r, t) = sample("a", 10, true);
            w.write_trial(&meta_for(&r, 0, true), &r, Some(&t)).unwrap();
            assert!(w.temp_dir().exists());
        }
        assert_eq!(fs::read_dir(tmp.path()).unwrap().count(), 0);
    }

    #[test]
    fn inconsistent_trials_are_refused() {
        let tmp = tempfile::tempdir().unwrap();
        let w = DatasetWriter::create(tmp.path().join("ds"), false).unwrap();
        let (mut r, t) = sample("a", 10, true);
        let mut m = meta_for(&r, 0, true);
        m.n_samples = 9;
        assert!(w
            .write_trial(&m, &r, Some(&t))
            .unwrap_err()
            .to_string()
            .contains("n_samples"));
        let m = meta_for(&r, 0, true);
        assert!(w
            .write_trial(&m, &r, None)
            .unwrap_err()
            .to_string()
            .contains("has_truth"));
        r.handles[1].velocity.pop();
        let e = w.write_trial(&m, &r, Some(&t)).unwrap_err().to_string();
        assert!(e.contains("handles[1].velocity has 9"), "{e}");
        let (mut r, t) = sample("a/b", 10, true);
        r.trial_id = "a/b".into();
        let e = w
            .write_trial(&meta_for(&r, 0, true), &r, Some(&t))
            .unwrap_err()
            .to_string();
        assert!(e.contains("contains `/`"), "{e}");
        let (r, t) = sample("ok", 10, true);
        w.write_trial(&meta_for(&r, 0, true), &r, Some(&t)).unwrap();
        let e = w
            .write_trial(&meta_for(&r, 0, true), &r, Some(&t))
            .unwrap_err()
            .to_string();
        assert!(e.contains("twice"), "{e}");
        let e = w.finish(manifest(vec![])).unwrap_err().to_string();
        assert!(e.contains("`ok` written but not listed"), "{e}");
    }

    #[test]
    fn unwritable_parent_is_a_clear_error() {
        let tmp = tempfile::tempdir().unwrap();
        let file = tmp.path().join("plain-file");
        fs::write(&file, "x").unwrap();
        let e = DatasetWriter::create(file.join("ds"), false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("plain-file"), "{e}");
        let e = DatasetWriter::create(&file, false).unwrap_err().to_string();
        assert!(e.contains("not a folder"), "{e}");
    }

    fn one_trial_dataset(tmp: &Path) -> PathBuf {
        let dir = tmp.join("ds");
        let (r, t) = sample("t1", 100, true);
        write(&dir, &[(r, Some(t))]);
        dir
    }

    #[test]
    fn open_errors_name_the_problem() {
        let tmp = tempfile::tempdir().unwrap();
        let e = Dataset::open(tmp.path().join("nope"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("nope") && e.contains("no such dataset folder"),
            "{e}"
        );
        let e = Dataset::open(tmp.path()).unwrap_err().to_string();
        assert!(e.contains("manifest.json") && e.contains("missing"), "{e}");

        let dir = one_trial_dataset(tmp.path());
        let mpath = dir.join(MANIFEST_FILE);
        let good = fs::read_to_string(&mpath).unwrap();
        fs::write(
            &mpath,
            good.replace("\"format_version\": 1", "\"format_version\": 99"),
        )
        .unwrap();
        let e = Dataset::open(&dir).unwrap_err().to_string();
        assert!(e.contains("format_version") && e.contains("99"), "{e}");
        fs::write(&mpath, &good[..good.len() / 2]).unwrap();
        let e = Dataset::open(&dir).unwrap_err().to_string();
        assert!(e.contains("manifest.json") && e.contains("line"), "{e}");
        fs::write(&mpath, &good).unwrap();
        fs::remove_file(dir.join("trials/t1.parquet")).unwrap();
        let e = Dataset::open(&dir).unwrap_err().to_string();
        assert!(e.contains("t1.parquet") && e.contains("missing"), "{e}");
    }

    #[test]
    fn damaged_parquet_is_refused() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = one_trial_dataset(tmp.path());
        let p = dir.join("trials/t1.parquet");
        let bytes = fs::read(&p).unwrap();
        // Truncated file: footer gone.
        fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
        let ds = Dataset::open(&dir).unwrap();
        let e = ds.load(0).unwrap_err().to_string();
        assert!(e.contains("t1.parquet") && e.contains("Parquet"), "{e}");
        // Not Parquet at all.
        fs::write(&p, b"hello").unwrap();
        let e = ds.load(0).unwrap_err().to_string();
        assert!(e.contains("t1.parquet"), "{e}");
        // Unknown trial.
        let e = ds.load_id("zz").unwrap_err().to_string();
        assert!(
            e.contains("no trial with id `zz`") && e.contains("t1"),
            "{e}"
        );
        assert!(ds.load(5).is_err());
    }

    fn rewrite_with(dir: &Path, f: impl FnOnce(RecordBatch) -> RecordBatch) {
        let p = dir.join("trials/t1.parquet");
        let ds = Dataset::open(dir).unwrap();
        let (r, t) = ds.load(0).unwrap();
        let batch = f(to_batch(&r, t.as_ref()).unwrap());
        let mut w =
            ArrowWriter::try_new(fs::File::create(&p).unwrap(), batch.schema(), None).unwrap();
        w.write(&batch).unwrap();
        w.close().unwrap();
    }

    /// Rewrites trial `t1` of `dir` with column `name` replaced by what `f`
    /// makes of the batch and the old column.
    fn replace_column(dir: &Path, name: &str, f: impl FnOnce(&RecordBatch, &ArrayRef) -> ArrayRef) {
        rewrite_with(dir, |b| {
            let i = b.schema().index_of(name).unwrap();
            let mut cols = b.columns().to_vec();
            cols[i] = f(&b, &cols[i]);
            RecordBatch::try_new(b.schema(), cols).unwrap()
        });
    }

    #[test]
    fn missing_or_bad_columns_are_named() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = one_trial_dataset(tmp.path());
        let drop_col = |name: &'static str| {
            move |b: RecordBatch| {
                let i = b.schema().index_of(name).unwrap();
                let keep: Vec<usize> = (0..b.num_columns()).filter(|&j| j != i).collect();
                b.project(&keep).unwrap()
            }
        };
        rewrite_with(&dir, drop_col("v2_y"));
        let e = open_and_load_error(&dir);
        assert!(
            e.contains("t1.parquet") && e.contains("missing column `v2_y`"),
            "{e}"
        );

        let dir2 = one_trial_dataset(&tmp.path().join("b"));
        rewrite_with(&dir2, drop_col("imu_wz"));
        let e = open_and_load_error(&dir2);
        assert!(e.contains("missing column `imu_wz`"), "{e}");

        let dir3 = one_trial_dataset(&tmp.path().join("c"));
        replace_column(&dir3, "truth_intent2", |b, _| {
            Arc::new(UInt8Array::from(vec![9u8; b.num_rows()]))
        });
        let e = open_and_load_error(&dir3);
        assert!(
            e.contains("trials[0].goals") && e.contains("truth_intent2") && e.contains("goal 9"),
            "{e}"
        );
    }

    /// Rewrites the manifest of `dir` through `f` on its JSON value.
    fn edit_manifest(dir: &Path, f: impl FnOnce(&mut serde_json::Value)) {
        let mpath = dir.join(MANIFEST_FILE);
        let mut v: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(&mpath).unwrap()).unwrap();
        f(&mut v);
        fs::write(&mpath, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    }

    /// The error of opening and loading `dir`'s only trial.
    fn open_and_load_error(dir: &Path) -> String {
        match Dataset::open(dir) {
            Err(e) => e.to_string(),
            Ok(ds) => ds.load(0).map(|_| ()).unwrap_err().to_string(),
        }
    }

    #[test]
    fn manifest_fields_that_contradict_the_trial_are_refused() {
        use serde_json::json;
        type Edit = fn(&mut serde_json::Value);
        let cases: [(&str, Edit, &str); 9] = [
            (
                "trials[0].outcome.reached_goal",
                |v| v["trials"][0]["outcome"]["reached_goal"] = json!(7),
                "goal 7",
            ),
            (
                "trials[0].beep_time",
                |v| v["trials"][0]["beep_time"] = json!(-0.5),
                "-0.5",
            ),
            (
                "trials[0].beep_time",
                |v| v["trials"][0]["beep_time"] = json!(1000.0),
                "after the end",
            ),
            (
                "trials[0].partners[1].goal",
                |v| v["trials"][0]["partners"][1] = json!({"importance": "follower", "goal": 2}),
                "follower",
            ),
            (
                "trials[0].partners[0].goal",
                |v| v["trials"][0]["partners"][0] = json!({"importance": "hard", "goal": null}),
                "hard partner needs a goal",
            ),
            (
                "trials[0].partners[0].goal",
                |v| v["trials"][0]["partners"][0] = json!({"importance": "soft", "goal": 4}),
                "goal 4",
            ),
            (
                "sample_rate_hz",
                |v| v["sample_rate_hz"] = json!(100.0),
                "200.000 Hz",
            ),
            (
                "trials[0].partners[0].goal",
                |v| v["trials"][0]["goals"] = json!([]),
                "lists no goals",
            ),
            (
                "trials[0].goals",
                |v| v["trials"][0]["goals"].as_array_mut().unwrap().truncate(1),
                "lists 1 goals",
            ),
        ];
        for (i, (field, edit, what)) in cases.into_iter().enumerate() {
            let tmp = tempfile::tempdir().unwrap();
            let dir = one_trial_dataset(tmp.path());
            assert!(Dataset::open(&dir).unwrap().load(0).is_ok());
            edit_manifest(&dir, edit);
            let e = open_and_load_error(&dir);
            assert!(
                e.contains("manifest.json")
                    && e.contains(&format!("field `{field}`"))
                    && e.contains(what),
                "case {i}: {e}"
            );
        }
    }

    #[test]
    fn a_non_finite_sample_in_any_column_is_refused() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = one_trial_dataset(tmp.path());
        let names = column_names(true, true);
        for (j, name) in names
            .iter()
            .enumerate()
            .filter(|(_, n)| !n.starts_with("truth"))
        {
            let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][j % 3];
            let row = 7 + j;
            replace_column(&dir, name, |_, col| {
                let mut v = col
                    .as_any()
                    .downcast_ref::<Float64Array>()
                    .unwrap()
                    .values()
                    .to_vec();
                v[row] = bad;
                Arc::new(Float64Array::from(v))
            });
            let e = open_and_load_error(&dir);
            // `t` with a NaN is caught by the order check first.
            assert!(
                e.contains(&format!("column `{name}`")) && e.contains(&format!("row {row}")),
                "{name}: {e}"
            );
            fs::remove_dir_all(&dir).unwrap();
            one_trial_dataset(tmp.path());
        }
        // and the writer never writes one
        let (mut r, t) = sample("t2", 50, true);
        r.tray.as_mut().unwrap().imu_accel[3][2] = f64::NAN;
        let w = DatasetWriter::create(tmp.path().join("w"), false).unwrap();
        let e = w
            .write_trial(&meta_for(&r, 0, true), &r, Some(&t))
            .unwrap_err()
            .to_string();
        assert!(e.contains("column `imu_az`: row 3 is NaN"), "{e}");
    }

    #[test]
    fn a_duplicated_column_name_is_refused() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = one_trial_dataset(tmp.path());
        rewrite_with(&dir, |b| {
            let schema = b.schema();
            let mut fields: Vec<Field> =
                schema.fields().iter().map(|f| f.as_ref().clone()).collect();
            let mut cols = b.columns().to_vec();
            fields.push(fields[5].clone());
            cols.push(cols[5].clone());
            RecordBatch::try_new(Arc::new(Schema::new(fields)), cols).unwrap()
        });
        let e = open_and_load_error(&dir);
        assert!(e.contains("column `p1_x` appears twice"), "{e}");
    }

    #[test]
    fn column_names_match_the_documented_layout() {
        let all = column_names(true, true);
        assert_eq!(all.len(), 1 + 18 + 13 + 4);
        assert_eq!(&all[..4], ["t", "f1_x", "f1_y", "f1_z"]);
        assert_eq!(all[10], "f2_x");
        assert_eq!(all.last().unwrap(), "truth_phase2");
        let (r, t) = sample("a", 3, true);
        let b = to_batch(&r, Some(&t)).unwrap();
        let names: Vec<String> = b
            .schema()
            .fields()
            .iter()
            .map(|f| f.name().clone())
            .collect();
        assert_eq!(names, file_columns());
        assert_eq!(names.len(), 37);
        assert_eq!(&names[..2], ["trial", "t"]);
    }

    /// Reads the Parquet footer of trial `id` of `dir`.
    fn footer(dir: &Path, id: &str) -> Arc<parquet::file::metadata::ParquetMetaData> {
        let f = fs::File::open(dir.join(format!("trials/{id}.parquet"))).unwrap();
        ParquetRecordBatchReaderBuilder::try_new(f)
            .unwrap()
            .metadata()
            .clone()
    }

    #[test]
    fn every_file_has_the_same_schema_whatever_it_carries() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("ds");
        let (r1, t1) = sample("full", 50, true);
        let (r2, _) = sample("bare", 40, false);
        let (mut r3, _) = sample("pose", 30, true);
        let tr = r3.tray.as_mut().unwrap();
        tr.imu_accel.clear();
        tr.imu_gyro.clear();
        write(
            &dir,
            &[
                (r1.clone(), Some(t1)),
                (r2.clone(), None),
                (r3.clone(), None),
            ],
        );
        let schemas: Vec<_> = ["full", "bare", "pose"]
            .iter()
            .map(|id| {
                let f = fs::File::open(dir.join(format!("trials/{id}.parquet"))).unwrap();
                ParquetRecordBatchReaderBuilder::try_new(f)
                    .unwrap()
                    .schema()
                    .fields()
                    .iter()
                    .map(|f| (f.name().clone(), f.data_type().clone(), f.is_nullable()))
                    .collect::<Vec<_>>()
            })
            .collect();
        assert_eq!(schemas[0], schemas[1]);
        assert_eq!(schemas[0], schemas[2]);
        let ds = Dataset::open(&dir).unwrap();
        let (b2, _) = ds.load(1).unwrap();
        assert!(b2.tray.is_none());
        let (b3, _) = ds.load(2).unwrap();
        let tr = b3.tray.unwrap();
        assert!(tr.imu_accel.is_empty() && tr.imu_gyro.is_empty());
        assert_eq!(tr.position, r3.tray.as_ref().unwrap().position);
    }

    #[test]
    fn files_carry_the_trial_id_metadata_statistics_and_portable_encodings() {
        use parquet::basic::Encoding as E;
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("ds");
        let (r, t) = sample("t1", 120, true);
        write(&dir, &[(r.clone(), Some(t))]);
        let md = footer(&dir, "t1");
        let kv = md.file_metadata().key_value_metadata().unwrap();
        let get = |k: &str| {
            kv.iter()
                .find(|e| e.key == k)
                .and_then(|e| e.value.clone())
                .unwrap()
        };
        assert_eq!(get(META_KEY_FORMAT), "1");
        assert_eq!(get(META_KEY_RATE), "200.0");
        let m: TrialMeta = serde_json::from_str(&get(META_KEY_TRIAL)).unwrap();
        assert_eq!(m, meta_for(&r, 0, true));
        let rg = md.row_group(0);
        assert_eq!(md.num_row_groups(), 1);
        for c in rg.columns() {
            let name = c.column_path().string();
            let st = c
                .statistics()
                .unwrap_or_else(|| panic!("{name}: no statistics"));
            assert!(st.min_bytes_opt().is_some(), "{name}: no min");
            assert!(c.column_index_offset().is_some(), "{name}: no column index");
            let enc: Vec<E> = c.encodings().collect();
            if name == "trial" || name.starts_with("truth_") {
                assert!(enc.contains(&E::RLE_DICTIONARY), "{name}: {enc:?}");
                assert!(!enc.contains(&E::BYTE_STREAM_SPLIT), "{name}: {enc:?}");
            } else {
                assert!(enc.contains(&E::BYTE_STREAM_SPLIT), "{name}: {enc:?}");
            }
        }
        // the trial column must match the manifest
        replace_column(&dir, "trial", |b, _| {
            let mut ids = vec!["t1"; b.num_rows()];
            ids[5] = "t8";
            Arc::new(StringArray::from(ids))
        });
        let e = open_and_load_error(&dir);
        assert!(e.contains("column `trial`: row 5 holds `t8`"), "{e}");
    }

    #[test]
    fn a_partly_null_group_is_refused() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = one_trial_dataset(tmp.path());
        replace_column(&dir, "imu_ay", |b, _| {
            let v: Vec<Option<f64>> = (0..b.num_rows()).map(|r| (r != 3).then_some(1.0)).collect();
            Arc::new(Float64Array::from(v))
        });
        let e = open_and_load_error(&dir);
        assert!(e.contains("column `imu_ay`: null value at row 3"), "{e}");
    }
}
