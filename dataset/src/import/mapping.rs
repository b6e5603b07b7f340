//! The mapping file (TOML): which CSV column is which signal, the units and
//! frames, the rates, the goals, the beep and the per-trial metadata. See
//! `docs/importing.md` for every key with a full example.
//!
//! The file is parsed with serde (`deny_unknown_fields` everywhere, so a typo
//! is an error naming the key and line) into [`MappingFile`], then checked
//! into a [`Mapping`] (rates positive, rotations orthonormal, goal names
//! unique, ...). Per-trial metadata is resolved per CSV file by
//! [`Mapping::trial_meta`], so a bad `[[trial]]` entry fails that trial only.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};
use serde::{Deserialize, Serialize};
use toml::Spanned;

use super::filter::VelocityFilterParams;
use super::units::{Accel, AngVel, Force, Length, Time, Unit, Velocity};
use crate::{Error, Result};
use recording::{Goal, GoalConfig, Importance};

/// `[csv]`: how the CSV files are written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CsvOptions {
    /// Field delimiter, one ASCII character (default `,`).
    pub delimiter: char,
    /// Lines starting with this ASCII character are skipped (default none).
    pub comment: Option<char>,
}

impl Default for CsvOptions {
    fn default() -> Self {
        Self {
            delimiter: ',',
            comment: None,
        }
    }
}

/// `[time]`: the time column and the source sample rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// Name of the time column. Without one, the rows are taken at the known
    /// `source_rate_hz`: the time of row `i` (from 0) is `i / source_rate_hz`.
    #[serde(default)]
    pub column: Option<String>,
    /// Unit of the time column (`s`, `ms`, `us` or seconds per unit).
    #[serde(default)]
    pub unit: Unit<Time>,
    /// Source sample rate, Hz; derived from the time column (median step)
    /// when absent. When given, the median step must agree within 5 %.
    #[serde(default)]
    pub source_rate_hz: Option<f64>,
    /// A step longer than this many source sample periods is a gap (error).
    #[serde(default = "default_max_gap")]
    pub max_gap_periods: f64,
}

fn default_max_gap() -> f64 {
    3.0
}

impl Default for TimeSpec {
    fn default() -> Self {
        Self {
            column: None,
            unit: Unit::default(),
            source_rate_hz: None,
            max_gap_periods: default_max_gap(),
        }
    }
}

/// `[[part]]`: one file of a trial recorded as several CSV files (e.g. one
/// per sensor). The file of part `P` of trial `ID` is `ID<suffix>.csv`;
/// columns of a part are named `P:column` in the mapping. Parts are joined on
/// time: each part's own time column, or (none has one) row `i` at
/// `i / source_rate_hz` of that part. The trial spans the time all parts
/// cover.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    /// The part's name, used as the prefix `name:` of its columns.
    pub name: String,
    /// The file name ending (before `.csv`) of this part, e.g. `_ft1`.
    pub suffix: String,
    /// The part's time column (default `[time] column`).
    #[serde(default)]
    pub column: Option<String>,
    /// The part's sample rate, Hz (default `[time] source_rate_hz`).
    #[serde(default)]
    pub source_rate_hz: Option<f64>,
}

/// The order of the four quaternion columns of `[tray] orientation`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QuatOrder {
    /// `w, x, y, z` (scalar first; the dataset format's order).
    #[default]
    Wxyz,
    /// `x, y, z, w` (scalar last, as ROS, Unity, scipy and many mocap
    /// exports write it).
    Xyzw,
}

/// `[[extra]]`: a further column kept in the dataset (a torque, a marker, a
/// sensor temperature): written as float64 column `x_<name>`, multiplied by
/// `scale`, resampled like every signal, never rotated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExtraSpec {
    /// Name in the dataset (ASCII letters, digits, `_`); the column is
    /// `x_<name>`.
    pub name: String,
    /// The CSV column (`part:column` with `[[part]]`s).
    pub column: String,
    /// Factor applied to the values (default 1).
    #[serde(default = "one")]
    pub scale: f64,
}

fn one() -> f64 {
    1.0
}

/// `[output]`: the dataset rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// Target sample rate, Hz (200, paper section 3.1).
    pub sample_rate_hz: f64,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            sample_rate_hz: 200.0,
        }
    }
}

/// `[units]`: units of the CSV's signal columns (each a name or a factor to
/// SI). Defaults are SI.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UnitsSpec {
    /// Force columns (`N`, `kN`, `kgf`, `lbf`).
    pub force: Unit<Force>,
    /// Handle and tray position columns (`m`, `cm`, `mm`).
    pub position: Unit<Length>,
    /// Velocity columns (`m/s`, `cm/s`, `mm/s`).
    pub velocity: Unit<Velocity>,
    /// IMU acceleration columns (`m/s^2`, `g`).
    pub imu_accel: Unit<Accel>,
    /// IMU angular-velocity columns (`rad/s`, `deg/s`).
    pub imu_gyro: Unit<AngVel>,
}

/// A fixed frame change: either `axes` (each world axis x, y, z as a signed
/// source axis, e.g. `["x", "-z", "y"]`) or `rotation` (a 3×3 matrix, rows
/// world x, y, z, `world = rotation · source`, orthonormal to 1e-6), never
/// both; then a turn of `yaw_deg` about the world's z (up) axis.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameSpec {
    /// World axes as signed source axes.
    #[serde(default)]
    pub axes: Option<[String; 3]>,
    /// Rotation matrix (rows = world axes in source coordinates).
    #[serde(default)]
    pub rotation: Option<[[f64; 3]; 3]>,
    /// A turn about the world's up axis after `axes`/`rotation`, degrees,
    /// counter-clockwise seen from above (how a lab usually states the
    /// heading of its capture frame).
    #[serde(default)]
    pub yaw_deg: Option<f64>,
    /// Added to positions after rotation, metres, world frame (only in the
    /// top-level `[frame]`).
    #[serde(default)]
    pub translation: Option<[f64; 3]>,
}

/// In which frame a partner's force sensor reads.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ForceFrame {
    /// The fixed rotation (the partner's `force_frame_axes`/`rotation`, else
    /// the top-level `[frame]`) maps sensor axes to world axes.
    #[default]
    World,
    /// The sensor is fixed to the tray: the partner's fixed rotation
    /// (default identity) maps sensor axes to tray body axes, and the tray's
    /// orientation at each sample maps them to world. Needs `[tray]`.
    Tray,
}

/// `[[partner]]` (exactly two: partner 1, then partner 2): the columns of
/// one handle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartnerColumns {
    /// Force x, y, z columns (force applied by the partner on the tray).
    pub force: [String; 3],
    /// Handle position x, y, z columns (or `handle_offset`).
    #[serde(default)]
    pub position: Option<[String; 3]>,
    /// The handle's position in the tray's body frame, metres (instead of
    /// `position` columns, for a rig that tracks only the object): the
    /// handle is at `tray position + orientation · handle_offset`. Needs
    /// `[tray]`.
    #[serde(default)]
    pub handle_offset: Option<[f64; 3]>,
    /// Handle velocity x, y, z columns; derived from positions when absent.
    #[serde(default)]
    pub velocity: Option<[String; 3]>,
    /// The force sensor's frame kind.
    #[serde(default)]
    pub force_frame: ForceFrame,
    /// Fixed rotation of the force sensor (see [`ForceFrame`]); unlike
    /// `[frame]`, a reflection (det -1) is allowed, e.g. `["-x","-y","-z"]`
    /// for a sensor that reads the force of the tray on the hand.
    #[serde(default)]
    pub force_axes: Option<[String; 3]>,
    /// Same as `force_axes`, as a matrix.
    #[serde(default)]
    pub force_rotation: Option<[[f64; 3]; 3]>,
    /// A turn of the sensor about its frame's z axis, degrees, after
    /// `force_axes`/`force_rotation`.
    #[serde(default)]
    pub force_yaw_deg: Option<f64>,
}

/// `[tray]`: the tray pose (required in the table) and the IMU columns
/// (optional, both groups or neither).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrayColumns {
    /// Tray centre x, y, z.
    pub position: [String; 3],
    /// Orientation quaternion columns (body to source frame), in
    /// `orientation_order`.
    pub orientation: [String; 4],
    /// The order of the `orientation` columns (default `wxyz`).
    #[serde(default)]
    pub orientation_order: QuatOrder,
    /// IMU acceleration x, y, z (tray body frame, specific force).
    #[serde(default)]
    pub imu_accel: Option<[String; 3]>,
    /// IMU angular velocity x, y, z (tray body frame).
    #[serde(default)]
    pub imu_gyro: Option<[String; 3]>,
}

/// `[beep]`: where the start beep is: a fixed `time` (seconds after the
/// first sample) or a `column` holding a flag (first row whose value is at
/// least `threshold`; empty fields count as 0) or a text `marker` (first row
/// whose field equals it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeepSpec {
    /// Fixed beep time, seconds after the first sample.
    #[serde(default)]
    pub time: Option<f64>,
    /// Column holding the beep flag or marker.
    #[serde(default)]
    pub column: Option<String>,
    /// Flag threshold (default 0.5).
    #[serde(default)]
    pub threshold: Option<f64>,
    /// Text marker (instead of a numeric flag).
    #[serde(default)]
    pub marker: Option<String>,
}

/// `[[goal]]`: one goal of the environment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSpec {
    /// Name used in the trial metadata, e.g. `g1`. Goal `i` (1-based) is the
    /// i-th `[[goal]]`.
    pub name: String,
    /// `[x, y]`, metres, world frame.
    pub position: [f64; 2],
}

/// A partner's goal configuration in the trial metadata.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartnerMeta {
    /// `hard`, `soft` or `follower`.
    pub importance: Importance,
    /// Goal name (required for hard/soft, absent for a follower).
    #[serde(default)]
    pub goal: Option<Spanned<String>>,
}

/// `[defaults]`: metadata for trials without their own value.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialDefaults {
    /// Dyad identifier.
    #[serde(default)]
    pub dyad: Option<String>,
    /// Both partners' goal configurations.
    #[serde(default)]
    pub partners: Option<[PartnerMeta; 2]>,
    /// Name of the goal reached.
    #[serde(default)]
    pub reached_goal: Option<Spanned<String>>,
}

/// `[[trial]]`: metadata of the trial whose CSV file has stem `file`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialEntry {
    /// CSV file stem (file name without `.csv`), also the trial id.
    pub file: Spanned<String>,
    /// The trial id in the dataset (default: the file stem, or with
    /// `[[part]]`s the stem without the part's suffix).
    #[serde(default)]
    pub id: Option<String>,
    /// Interaction index in the study (default: position in the import).
    #[serde(default)]
    pub index: Option<usize>,
    /// Dyad identifier.
    #[serde(default)]
    pub dyad: Option<String>,
    /// Both partners' goal configurations.
    #[serde(default)]
    pub partners: Option<[PartnerMeta; 2]>,
    /// Name of the goal reached.
    #[serde(default)]
    pub reached_goal: Option<Spanned<String>>,
    /// The trial hit the study's time limit.
    #[serde(default)]
    pub timed_out: bool,
    /// Beep time for this trial, seconds after its first sample (overrides
    /// `[beep]`).
    #[serde(default)]
    pub beep_time: Option<f64>,
}

/// The mapping file as written (after parsing, before checking).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MappingFile {
    /// `[csv]`.
    #[serde(default)]
    pub csv: CsvOptions,
    /// `[time]`.
    #[serde(default)]
    pub time: TimeSpec,
    /// `[[part]]`: the files of one trial (none: one CSV per trial).
    #[serde(default)]
    pub part: Vec<PartSpec>,
    /// `[output]`.
    #[serde(default)]
    pub output: OutputSpec,
    /// `[units]`.
    #[serde(default)]
    pub units: UnitsSpec,
    /// `[frame]`: source (motion capture) frame to world, z up.
    #[serde(default)]
    pub frame: FrameSpec,
    /// `[[partner]]`, exactly two.
    pub partner: Vec<PartnerColumns>,
    /// `[tray]`.
    #[serde(default)]
    pub tray: Option<TrayColumns>,
    /// `[velocity_filter]`: used when velocities are derived from positions.
    #[serde(default)]
    pub velocity_filter: VelocityFilterParams,
    /// `[beep]`.
    #[serde(default)]
    pub beep: Option<BeepSpec>,
    /// `[[goal]]` (none for a recording without goals: a handover, free
    /// carrying).
    #[serde(default)]
    pub goal: Vec<GoalSpec>,
    /// `[[extra]]`: further columns kept as `x_<name>`.
    #[serde(default)]
    pub extra: Vec<ExtraSpec>,
    /// `[defaults]`.
    #[serde(default)]
    pub defaults: TrialDefaults,
    /// `[[trial]]`.
    #[serde(default)]
    pub trial: Vec<TrialEntry>,
}

/// The beep source, checked.
#[derive(Debug, Clone, PartialEq)]
pub enum Beep {
    /// No `[beep]`: a trial's `beep_time`, else none (the beep is taken at
    /// the first sample, with a warning).
    PerTrial,
    /// A fixed time, seconds after the first sample.
    Fixed(f64),
    /// First row whose value in `column` is at least `threshold`.
    Flag {
        /// Column name.
        column: String,
        /// Threshold.
        threshold: f64,
    },
    /// First row whose field in `column` equals `marker`.
    Marker {
        /// Column name.
        column: String,
        /// Marker text.
        marker: String,
    },
}

/// A checked mapping, ready to import CSV files.
#[derive(Debug, Clone)]
pub struct Mapping {
    /// The file it came from (for messages).
    pub path: PathBuf,
    /// The mapping text exactly as read (stored in the dataset manifest).
    pub text: String,
    /// The parsed file.
    pub file: MappingFile,
    /// `[frame]` rotation, source to world.
    pub frame_rotation: Rotation3<f64>,
    /// `[frame]` translation, metres.
    pub frame_translation: [f64; 3],
    /// Per partner: fixed force rotation (possibly improper).
    pub force_rotation: [Matrix3<f64>; 2],
    /// The goals, in order (goal `i` is `goals[i - 1]`).
    pub goals: Vec<Goal>,
    /// The beep source.
    pub beep: Beep,
    trial_by_stem: HashMap<String, usize>,
}

/// 1-based (line, column in characters) of byte `offset` in `text`; an
/// offset inside a character counts as that character, one past the end as
/// the end. The one conversion of the workspace (the study files'
/// locations use it too).
#[must_use]
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut at = offset.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

fn parse_axes(axes: &[String; 3], key: &str) -> std::result::Result<Matrix3<f64>, String> {
    let mut m = Matrix3::zeros();
    for (row, a) in axes.iter().enumerate() {
        let s = a.trim();
        let (sign, name) = match s.strip_prefix('-') {
            Some(r) => (-1.0, r),
            None => (1.0, s.strip_prefix('+').unwrap_or(s)),
        };
        let col = match name {
            "x" | "X" => 0,
            "y" | "Y" => 1,
            "z" | "Z" => 2,
            _ => {
                return Err(format!(
                    "{key}[{row}] = `{a}`: expected a signed source axis: x, y, z, -x, -y or -z"
                ))
            }
        };
        m[(row, col)] = sign;
    }
    Ok(m)
}

fn frame_matrix(
    axes: Option<&[String; 3]>,
    rotation: Option<&[[f64; 3]; 3]>,
    key_axes: &str,
    key_rot: &str,
    allow_reflection: bool,
) -> std::result::Result<Option<Matrix3<f64>>, String> {
    let m = match (axes, rotation) {
        (Some(_), Some(_)) => return Err(format!("give `{key_axes}` or `{key_rot}`, not both")),
        (Some(a), None) => parse_axes(a, key_axes)?,
        (None, Some(r)) => Matrix3::from_fn(|i, j| r[i][j]),
        (None, None) => return Ok(None),
    };
    let key = if axes.is_some() { key_axes } else { key_rot };
    if m.iter().any(|v| !v.is_finite()) {
        return Err(format!("`{key}` has a non-finite entry"));
    }
    let err = (m * m.transpose() - Matrix3::identity()).abs().max();
    if err > 1e-6 {
        return Err(format!(
            "`{key}` is not orthonormal (|R Rᵀ - I| = {err:.2e}; the rows must be unit vectors at right angles)"
        ));
    }
    let det = m.determinant();
    if det < 0.0 && !allow_reflection {
        return Err(format!(
            "`{key}` is a reflection (determinant -1), not a rotation: swap the sign of one axis"
        ));
    }
    Ok(Some(m))
}

/// A turn of `yaw_deg` degrees about z (identity when absent).
fn yaw_matrix(yaw_deg: Option<f64>, key: &str) -> std::result::Result<Matrix3<f64>, String> {
    match yaw_deg {
        None => Ok(Matrix3::identity()),
        Some(y) if y.is_finite() => {
            Ok(*Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), y.to_radians()).matrix())
        }
        Some(y) => Err(format!(
            "`{key}` = {y}: expected a finite number of degrees"
        )),
    }
}

/// Checks `[time]` and the `[[part]]`s: every part has a time axis (a
/// column or a rate), all parts are joined the same way (all on a time
/// column, or all on row index and rate), names and suffixes are unique.
fn check_parts(file: &MappingFile) -> std::result::Result<(), String> {
    let t = &file.time;
    if file.part.is_empty() {
        if t.column.is_none() && t.source_rate_hz.is_none() {
            return Err(
                "[time]: give `column` (the time column) or, for rows at a known rate, \
                 `source_rate_hz` (row i is at i / source_rate_hz)"
                    .into(),
            );
        }
        return Ok(());
    }
    let mut with_column = 0;
    for (i, p) in file.part.iter().enumerate() {
        let key = format!("[[part]] {} (`{}`)", i + 1, p.name);
        if p.name.is_empty() || p.name.contains(':') {
            return Err(format!("{key}: name must be non-empty and without `:`"));
        }
        if p.suffix.is_empty() {
            return Err(format!(
                "{key}: suffix is empty (the file of part P of trial ID is ID<suffix>.csv)"
            ));
        }
        for q in &file.part[..i] {
            if q.name == p.name {
                return Err(format!("{key}: name `{}` is used twice", p.name));
            }
            if q.suffix == p.suffix
                || q.suffix.ends_with(&p.suffix)
                || p.suffix.ends_with(&q.suffix)
            {
                return Err(format!(
                    "{key}: suffix `{}` cannot be told from part `{}`'s `{}`",
                    p.suffix, q.name, q.suffix
                ));
            }
        }
        if p.column.as_ref().is_some_and(|c| c.trim().is_empty()) {
            return Err(format!("{key}: column is empty"));
        }
        if let Some(r) = p.source_rate_hz {
            if !(r.is_finite() && r > 0.0) {
                return Err(format!(
                    "{key}: source_rate_hz = {r}: expected a positive number of Hz"
                ));
            }
        }
        let column = p.column.is_some() || t.column.is_some();
        if !column && p.source_rate_hz.or(t.source_rate_hz).is_none() {
            return Err(format!(
                "{key}: no time axis: give `column` or `source_rate_hz` (here or in [time])"
            ));
        }
        with_column += usize::from(column);
    }
    if with_column != 0 && with_column != file.part.len() {
        return Err(
            "[[part]]: some parts have a time column and some do not; parts are joined on time \
             (all with a time column on one clock) or on row index (all at known rates)"
                .into(),
        );
    }
    Ok(())
}

impl Mapping {
    /// The time column and rate of part `part` (`None`: the single file of
    /// a mapping without `[[part]]`s).
    #[must_use]
    pub fn part_time(&self, part: Option<usize>) -> (Option<&str>, Option<f64>) {
        let t = &self.file.time;
        match part.and_then(|i| self.file.part.get(i)) {
            None => (t.column.as_deref(), t.source_rate_hz),
            Some(p) => (
                p.column.as_deref().or(t.column.as_deref()),
                p.source_rate_hz.or(t.source_rate_hz),
            ),
        }
    }

    /// Reads and checks the mapping file at `path`.
    ///
    /// # Errors
    /// [`Error::Io`] if it cannot be read, [`Error::Format`] naming the line
    /// and key of the first problem.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_toml(&text, path)
    }

    /// Parses and checks mapping `text`; `path` names it in messages.
    ///
    /// # Errors
    /// [`Error::Format`] naming `path`, the line and the key.
    pub fn from_toml(text: &str, path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let file: MappingFile = toml::from_str(text).map_err(|e| {
            let msg = e.message().trim().to_string();
            match e.span() {
                Some(span) => {
                    let (l, c) = line_col(text, span.start);
                    Error::format(path, format!("line {l}, column {c}: {msg}"))
                }
                None => Error::format(path, msg),
            }
        })?;
        Self::check(file, text, path)
    }

    fn check(file: MappingFile, text: &str, path: &Path) -> Result<Self> {
        let bad = |m: String| Error::format(path, m);
        let at = |span: std::ops::Range<usize>, m: String| {
            let (l, _) = line_col(text, span.start);
            Error::format(path, format!("line {l}: {m}"))
        };
        if file.csv.delimiter as u32 > 127 {
            return Err(bad(format!(
                "[csv] delimiter `{}` is not an ASCII character",
                file.csv.delimiter
            )));
        }
        if file.csv.comment.is_some_and(|c| c as u32 > 127) {
            return Err(bad("[csv] comment must be an ASCII character".into()));
        }
        if file
            .time
            .column
            .as_ref()
            .is_some_and(|c| c.trim().is_empty())
        {
            return Err(bad("[time] column is empty".into()));
        }
        if let Some(r) = file.time.source_rate_hz {
            if !(r.is_finite() && r > 0.0) {
                return Err(bad(format!(
                    "[time] source_rate_hz = {r}: expected a positive number of Hz"
                )));
            }
        }
        if !(file.time.max_gap_periods.is_finite() && file.time.max_gap_periods > 1.0) {
            return Err(bad(format!(
                "[time] max_gap_periods = {}: expected a number of sample periods > 1",
                file.time.max_gap_periods
            )));
        }
        check_parts(&file).map_err(bad)?;
        let fs = file.output.sample_rate_hz;
        if !(fs.is_finite() && fs > 0.0) {
            return Err(bad(format!(
                "[output] sample_rate_hz = {fs}: expected a positive number of Hz"
            )));
        }
        let vf = &file.velocity_filter;
        if !(vf.cutoff_hz.is_finite() && vf.cutoff_hz > 0.0) {
            return Err(bad(format!(
                "[velocity_filter] cutoff_hz = {}: expected a positive number of Hz",
                vf.cutoff_hz
            )));
        }
        if file.partner.len() != 2 {
            return Err(bad(format!(
                "expected exactly two [[partner]] tables (partner 1, then partner 2), found {}",
                file.partner.len()
            )));
        }
        let frame = frame_matrix(
            file.frame.axes.as_ref(),
            file.frame.rotation.as_ref(),
            "[frame] axes",
            "[frame] rotation",
            false,
        )
        .map_err(bad)?
        .unwrap_or_else(Matrix3::identity);
        let frame = yaw_matrix(file.frame.yaw_deg, "[frame] yaw_deg").map_err(bad)? * frame;
        let frame_rotation = Rotation3::from_matrix_unchecked(frame);
        let frame_translation = file.frame.translation.unwrap_or([0.0; 3]);
        if frame_translation.iter().any(|v| !v.is_finite()) {
            return Err(bad("[frame] translation has a non-finite entry".into()));
        }
        let mut force_rotation = [Matrix3::identity(); 2];
        for (k, p) in file.partner.iter().enumerate() {
            let fixed = frame_matrix(
                p.force_axes.as_ref(),
                p.force_rotation.as_ref(),
                &format!("[[partner]] {} force_axes", k + 1),
                &format!("[[partner]] {} force_rotation", k + 1),
                true,
            )
            .map_err(bad)?;
            let yaw = yaw_matrix(
                p.force_yaw_deg,
                &format!("[[partner]] {} force_yaw_deg", k + 1),
            )
            .map_err(bad)?;
            force_rotation[k] = match (fixed, p.force_frame) {
                (Some(m), _) => yaw * m,
                (None, ForceFrame::World) if p.force_yaw_deg.is_some() => yaw * frame,
                (None, ForceFrame::World) => frame,
                (None, ForceFrame::Tray) => yaw,
            };
            match (&p.position, p.handle_offset) {
                (Some(_), Some(_)) => {
                    return Err(bad(format!(
                        "[[partner]] {}: give `position` columns or a `handle_offset`, not both",
                        k + 1
                    )))
                }
                (None, None) => {
                    return Err(bad(format!(
                        "[[partner]] {}: missing `position` (the handle's x, y, z columns); \
                         a rig that tracks only the tray gives `handle_offset = [x, y, z]` \
                         (metres, tray body frame) instead",
                        k + 1
                    )))
                }
                (None, Some(o)) => {
                    if o.iter().any(|v| !v.is_finite()) {
                        return Err(bad(format!(
                            "[[partner]] {} handle_offset has a non-finite entry",
                            k + 1
                        )));
                    }
                    if file.tray.is_none() {
                        return Err(bad(format!(
                            "[[partner]] {} handle_offset needs the tray pose: add a [tray] table \
                             with `position` and `orientation`",
                            k + 1
                        )));
                    }
                }
                (Some(_), None) => {}
            }
            if p.force_frame == ForceFrame::Tray && file.tray.is_none() {
                return Err(bad(format!(
                    "[[partner]] {} force_frame = \"tray\" needs the tray orientation: add a [tray] table",
                    k + 1
                )));
            }
        }
        if let Some(t) = &file.tray {
            if t.imu_accel.is_some() != t.imu_gyro.is_some() {
                return Err(bad(
                    "[tray]: give both `imu_accel` and `imu_gyro`, or neither (a rig without an IMU)"
                        .into(),
                ));
            }
        }
        let mut extra_names: Vec<&str> = Vec::new();
        for (i, x) in file.extra.iter().enumerate() {
            if x.name.is_empty()
                || !x
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_')
            {
                return Err(bad(format!(
                    "[[extra]] {}: name `{}`: expected ASCII letters, digits and `_` (the column is x_<name>)",
                    i + 1,
                    x.name
                )));
            }
            if extra_names.contains(&x.name.as_str()) {
                return Err(bad(format!(
                    "[[extra]] {}: name `{}` is used twice",
                    i + 1,
                    x.name
                )));
            }
            extra_names.push(&x.name);
            if !x.scale.is_finite() {
                return Err(bad(format!(
                    "[[extra]] `{}`: scale = {} is not finite",
                    x.name, x.scale
                )));
            }
        }
        let mut goals = Vec::with_capacity(file.goal.len());
        for (i, g) in file.goal.iter().enumerate() {
            if g.name.trim().is_empty() {
                return Err(bad(format!("[[goal]] {}: name is empty", i + 1)));
            }
            if goals.iter().any(|o: &Goal| o.name == g.name) {
                return Err(bad(format!(
                    "[[goal]] {}: name `{}` is used twice",
                    i + 1,
                    g.name
                )));
            }
            if g.position.iter().any(|v| !v.is_finite()) {
                return Err(bad(format!(
                    "[[goal]] `{}`: position is not finite",
                    g.name
                )));
            }
            goals.push(Goal {
                name: g.name.clone(),
                position: g.position,
            });
        }
        let beep = match &file.beep {
            None => Beep::PerTrial,
            Some(b) => match (b.time, &b.column) {
                (Some(_), Some(_)) => {
                    return Err(bad("[beep]: give `time` or `column`, not both".into()))
                }
                (None, None) => {
                    return Err(bad("[beep]: give `time` (seconds) or `column`".into()))
                }
                (Some(t), None) => {
                    if b.threshold.is_some() || b.marker.is_some() {
                        return Err(bad(
                            "[beep]: `threshold` and `marker` go with `column`, not `time`".into(),
                        ));
                    }
                    if !(t.is_finite() && t >= 0.0) {
                        return Err(bad(format!("[beep] time = {t}: expected seconds >= 0")));
                    }
                    Beep::Fixed(t)
                }
                (None, Some(c)) => {
                    match (&b.marker, b.threshold) {
                        (Some(_), Some(_)) => return Err(bad(
                            "[beep]: give `threshold` (numeric flag) or `marker` (text), not both"
                                .into(),
                        )),
                        (Some(m), None) => Beep::Marker {
                            column: c.clone(),
                            marker: m.trim().to_string(),
                        },
                        (None, th) => {
                            let threshold = th.unwrap_or(0.5);
                            if !threshold.is_finite() {
                                return Err(bad("[beep] threshold is not finite".into()));
                            }
                            Beep::Flag {
                                column: c.clone(),
                                threshold,
                            }
                        }
                    }
                }
            },
        };
        let mut trial_by_stem = HashMap::new();
        for (i, t) in file.trial.iter().enumerate() {
            if let Some(prev) = trial_by_stem.insert(t.file.get_ref().clone(), i) {
                let (l0, _) = line_col(text, file.trial[prev].file.span().start);
                return Err(at(
                    t.file.span(),
                    format!(
                        "[[trial]] file = `{}` is listed twice (first at line {l0})",
                        t.file.get_ref()
                    ),
                ));
            }
            if let Some(b) = t.beep_time {
                if !(b.is_finite() && b >= 0.0) {
                    return Err(at(
                        t.file.span(),
                        format!(
                            "[[trial]] `{}`: beep_time = {b}: expected seconds >= 0",
                            t.file.get_ref()
                        ),
                    ));
                }
            }
        }
        Ok(Self {
            path: path.to_path_buf(),
            text: text.to_string(),
            frame_rotation,
            frame_translation,
            force_rotation,
            goals,
            beep,
            trial_by_stem,
            file,
        })
    }

    /// The tray orientation of the `[frame]` rotation, as a quaternion.
    #[must_use]
    pub fn frame_quaternion(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_rotation_matrix(&self.frame_rotation)
    }

    /// The `[[trial]]` entry for CSV stem `stem`, if any.
    #[must_use]
    pub fn trial_entry(&self, stem: &str) -> Option<&TrialEntry> {
        self.trial_by_stem.get(stem).map(|&i| &self.file.trial[i])
    }

    /// `[[trial]]` stems not in `stems` (typos or trials not imported).
    #[must_use]
    pub fn unused_trial_entries<'a>(&'a self, stems: &[&str]) -> Vec<&'a str> {
        self.file
            .trial
            .iter()
            .map(|t| t.file.get_ref().as_str())
            .filter(|s| !stems.contains(s))
            .collect()
    }

    fn goal_index(
        &self,
        name: &Spanned<String>,
        what: &str,
        stem: &str,
    ) -> std::result::Result<usize, String> {
        match self.goals.iter().position(|g| &g.name == name.get_ref()) {
            Some(i) => Ok(i + 1),
            None => {
                let (l, c) = line_col(&self.text, name.span().start);
                let names: Vec<&str> = self.goals.iter().map(|g| g.name.as_str()).collect();
                Err(format!(
                    "line {l}, column {c}: trial `{stem}`: {what} names unknown goal `{}`; the [[goal]] names are {}",
                    name.get_ref(),
                    names.join(", ")
                ))
            }
        }
    }

    /// Resolves the metadata of trial `stem`: its `[[trial]]` entry, else
    /// `[defaults]`, field by field.
    ///
    /// # Errors
    /// A message (without the mapping's path) naming the line and key: no dyad or partner
    /// configuration, an unknown goal name, a hard/soft partner without a
    /// goal or a follower with one.
    pub fn trial_meta(&self, stem: &str) -> std::result::Result<ResolvedMeta, String> {
        let entry = self.trial_entry(stem);
        let d = &self.file.defaults;
        if let Some(id) = entry.and_then(|e| e.id.as_deref()) {
            crate::check_trial_id(id).map_err(|m| format!("[[trial]] file = `{stem}`: id: {m}"))?;
        }
        let dyad = entry
            .and_then(|e| e.dyad.clone())
            .or_else(|| d.dyad.clone())
            .ok_or_else(|| {
                format!("trial `{stem}` has no dyad: give `dyad` in its [[trial]] entry or in [defaults]")
            })?;
        let followers = [
            PartnerMeta {
                importance: Importance::Follower,
                goal: None,
            },
            PartnerMeta {
                importance: Importance::Follower,
                goal: None,
            },
        ];
        let partners_src = match entry
            .and_then(|e| e.partners.as_ref())
            .or(d.partners.as_ref())
        {
            Some(p) => p,
            // without goals nobody can have one: both follow
            None if self.goals.is_empty() => &followers,
            None => {
                return Err(format!(
                    "trial `{stem}` has no partner goal configuration: give `partners` in its [[trial]] entry or in [defaults]"
                ))
            }
        };
        let mut partners = [GoalConfig {
            importance: Importance::Follower,
            goal: None,
        }; 2];
        for (k, p) in partners_src.iter().enumerate() {
            let what = format!("partners[{k}].goal");
            let goal = match (&p.goal, p.importance) {
                (Some(g), Importance::Follower) => {
                    let (l, _) = line_col(&self.text, g.span().start);
                    return Err(format!(
                        "line {l}: trial `{stem}`: partner {} is a follower and has no goal of its own; remove `goal`",
                        k + 1
                    ));
                }
                (Some(g), _) => Some(self.goal_index(g, &what, stem)?),
                (None, Importance::Follower) => None,
                (None, imp) => {
                    return Err(format!(
                        "trial `{stem}`: partner {} is {} and needs a `goal`",
                        k + 1,
                        match imp {
                            Importance::Hard => "hard",
                            _ => "soft",
                        }
                    ))
                }
            };
            partners[k] = GoalConfig {
                importance: p.importance,
                goal,
            };
        }
        let reached_goal = match entry
            .and_then(|e| e.reached_goal.as_ref())
            .or(d.reached_goal.as_ref())
        {
            Some(g) => Some(self.goal_index(g, "reached_goal", stem)?),
            None => None,
        };
        Ok(ResolvedMeta {
            id: entry.and_then(|e| e.id.clone()),
            index: entry.and_then(|e| e.index),
            dyad,
            partners,
            reached_goal,
            timed_out: entry.is_some_and(|e| e.timed_out),
            beep_time: entry.and_then(|e| e.beep_time),
        })
    }
}

/// The metadata of one trial as the mapping gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedMeta {
    /// `[[trial]] id`, if given (else the file key is the id).
    pub id: Option<String>,
    /// `[[trial]] index`, if given.
    pub index: Option<usize>,
    /// Dyad identifier.
    pub dyad: String,
    /// Goal configurations.
    pub partners: [GoalConfig; 2],
    /// Reached goal, 1-based.
    pub reached_goal: Option<usize>,
    /// Timed out.
    pub timed_out: bool,
    /// Per-trial beep override, seconds after the first sample.
    pub beep_time: Option<f64>,
}
