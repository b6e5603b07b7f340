//! A study: the description of a set of simulated interactions, read from a
//! TOML file, validated, and turned into one [`sim::TrialSpec`] per
//! interaction.
//!
//! A study file has these parts (all keys are checked: an unknown key is an
//! error; see `scenarios/studies/icmi23.toml` for a commented example):
//!
//! | key | meaning |
//! |---|---|
//! | `base` | optional: a study file this one starts from (see below) |
//! | `name`, `description` | labels |
//! | `seed` | the study seed (0 ..= 2^63 - 1); every random draw derives from it |
//! | `interactions` | number of interactions (trials) |
//! | `dyads` | number of dyads; interactions are spread over them in blocks, a person's traits are fixed across its dyad's trials |
//! | `[start]` `position`, `heading_deg` | optional: where the tray starts (m, world frame; default the origin) and which way the dyad faces (degrees from +x, positive to the left; default 0; within ±80°, see [`sim::MAX_HEADING_DEG`]) |
//! | `[goals]` `distance`, `angles_deg` | goal layout: goals on a circle of `distance` around the start, angle 0 along the start heading, positive to the left, any direction (-180 ..= 180: goals behind the dyad make it turn) |
//! | `[goals]` `positions` | or: goal positions in world coordinates, `[[x, y], ...]`, m |
//! | `[goals]` `file` | or: a layout file (a room's goals): TOML with `positions = [[x, y], ...]` (and optional `name`, `description`), path relative to the study file's folder; read when the study is loaded, so the merged study (a manifest's) holds the positions |
//! | `[timing]` `beep_time` (distribution), `max_duration`, `arrival_radius` | protocol timing |
//! | `[protocol]` `lift` (`"before_beep"`, the paper's and the default, or `"after_beep"`), `preroll` | when the tray is lifted: see [`sim::Protocol`] |
//! | `[configurations]` | weight of each goal-configuration class (see [`ConfigClass`]) |
//! | `[variability]` `gait_scale`, `grasp_drift_scale`, `gait_lock_probability` | study-wide multipliers of gait and grasp-drift artifacts |
//! | `[rig]` | [`sim::RigParams`] fields (tray, rates, ...) |
//! | `[noise]` | [`sim::SensorNoise`] fields |
//! | `[traits]` | per-person trait distributions, one per [`agents::PartnerTraits`] field; unlisted traits keep their default |
//!
//! Distributions are written as described in [`crate::dist`].
//!
//! Inclusion: `base = "icmi23.toml"` (a path relative to the including
//! file's folder) or `base = "builtin:icmi23"` (a built-in study: `icmi23`,
//! `quick`, `five_goals`) makes the file a set of overrides of its base: its
//! keys replace the base's key by key, tables merge, and a scalar, array or
//! inline table (a distribution) replaces the base's value whole. Bases may
//! chain; a cycle is refused naming the files; an error in a base names the
//! base's file, line and key. Text that is not a file ([`Study::from_toml`],
//! e.g. the embedded `quick.toml`) resolves `base` among the built-in
//! studies. The study [`Study::to_toml`] writes (the manifest's) is the
//! merged one, with no `base`. The machinery is in `include.rs`.
//!
//! Randomness: the traits of person `k` of dyad `d` come from a `ChaCha8Rng`
//! seeded by `derive_seed(seed, "dyad{d}/person{k}/traits")`; the
//! configuration and beep time of trial `i` from `derive_seed(seed,
//! "trial{i}/setup")`; the simulator gets `derive_seed(seed, "trial{i}/sim")`.
//! So the first N trials of a study are the same whatever N, and whatever
//! the thread count.

use std::collections::BTreeMap;
use std::path::Path;

use rand::distr::weighted::WeightedIndex;
use rand::distr::Distribution as _;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use recording::{GoalConfig, Importance};
use serde::{Deserialize, Serialize};

use crate::dist::Dist;
use crate::error::{Error, Result};
use crate::include::{self, Folder, KeyIndex, Layer};
use crate::locate::{self, Segment};

/// The default study (the paper's), embedded.
pub const ICMI23_TOML: &str = include_str!("../studies/icmi23.toml");

/// Largest seed a study accepts (TOML integers are signed 64-bit).
pub const MAX_SEED: u64 = i64::MAX as u64;

/// Goal layout, in one of three forms: `angles_deg` at `distance` from the
/// start (relative to the start heading), `positions` in world coordinates,
/// or a layout `file` of positions. In a study with a `base`, write
/// `goals = { positions = [...] }` inline to replace the base's angles (an
/// inline table replaces the base's table whole; a `[goals]` table merges
/// with it, and angles plus positions are refused).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalLayout {
    /// Distance of every goal of `angles_deg` from the tray's start
    /// position, m (paper: 2.4).
    #[serde(default = "default_distance")]
    pub distance: f64,
    /// Goal directions, degrees; 0 is straight ahead (the start heading),
    /// positive to the left (paper: -40, 0, 40; goal `g_i` is the i-th angle).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub angles_deg: Vec<f64>,
    /// Goal positions, world frame, m (instead of `angles_deg`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub positions: Vec<[f64; 2]>,
    /// A layout file of positions (instead of `angles_deg`), relative to
    /// the folder of the study file that names it. Replaced by its positions
    /// when the study is loaded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
}

fn default_distance() -> f64 {
    2.4
}

/// A layout file: the goal positions of a room.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct LayoutFile {
    #[serde(default)]
    #[allow(dead_code)]
    name: String,
    #[serde(default)]
    #[allow(dead_code)]
    description: String,
    positions: Vec<[f64; 2]>,
}

/// Protocol timing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Time of the start beep after the recording starts, s (per trial).
    pub beep_time: Dist,
    /// Time limit of a trial, s; a trial reaching it is kept and flagged.
    pub max_duration: f64,
    /// Distance of the tray centre from a goal that counts as arrived, m.
    pub arrival_radius: f64,
}

/// Study-wide multipliers of the confounding artifacts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variability {
    /// Multiplier of every person's gait amplitudes (1 = as the traits say).
    pub gait_scale: f64,
    /// Multiplier of every person's grasp-force drift and offset spread.
    pub grasp_drift_scale: f64,
    /// Probability that the partners' gaits lock in a trial (lit: 40-70 %).
    pub gait_lock_probability: f64,
}

/// A class of goal configurations of the two partners. Which partner gets
/// which role is drawn at random; goals are drawn uniformly (a different
/// goal for the second partner in the `DifferentGoals` classes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigClass {
    /// Both partners have the same goal, with these importances.
    SameGoal(Importance, Importance),
    /// The partners have different goals, with these importances.
    DifferentGoals(Importance, Importance),
    /// One partner has a goal with this importance, the other follows.
    WithFollower(Importance),
}

/// Weight of each configuration class (any non-negative numbers; they are
/// normalised). The paper's study mixed all of them (section 3.1.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigurationWeights {
    /// Same goal, both hard.
    #[serde(default)]
    pub same_goal_hard_hard: f64,
    /// Same goal, one hard, one soft.
    #[serde(default)]
    pub same_goal_hard_soft: f64,
    /// Same goal, both soft.
    #[serde(default)]
    pub same_goal_soft_soft: f64,
    /// Different goals, both hard (long conflicts, may time out).
    #[serde(default)]
    pub different_goals_hard_hard: f64,
    /// Different goals, one hard, one soft (the soft one should concede).
    #[serde(default)]
    pub different_goals_hard_soft: f64,
    /// Different goals, both soft.
    #[serde(default)]
    pub different_goals_soft_soft: f64,
    /// One hard partner, one follower.
    #[serde(default)]
    pub hard_follower: f64,
    /// One soft partner, one follower.
    #[serde(default)]
    pub soft_follower: f64,
}

impl ConfigurationWeights {
    /// `(key, weight, class)` of every class, in file order.
    #[must_use]
    pub fn classes(&self) -> [(&'static str, f64, ConfigClass); 8] {
        use ConfigClass::*;
        use Importance::*;
        [
            (
                "same_goal_hard_hard",
                self.same_goal_hard_hard,
                SameGoal(Hard, Hard),
            ),
            (
                "same_goal_hard_soft",
                self.same_goal_hard_soft,
                SameGoal(Hard, Soft),
            ),
            (
                "same_goal_soft_soft",
                self.same_goal_soft_soft,
                SameGoal(Soft, Soft),
            ),
            (
                "different_goals_hard_hard",
                self.different_goals_hard_hard,
                DifferentGoals(Hard, Hard),
            ),
            (
                "different_goals_hard_soft",
                self.different_goals_hard_soft,
                DifferentGoals(Hard, Soft),
            ),
            (
                "different_goals_soft_soft",
                self.different_goals_soft_soft,
                DifferentGoals(Soft, Soft),
            ),
            ("hard_follower", self.hard_follower, WithFollower(Hard)),
            ("soft_follower", self.soft_follower, WithFollower(Soft)),
        ]
    }
}

/// A study, as read from a study file. See the [module docs](self).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// Short name (used in messages).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The study seed.
    pub seed: u64,
    /// Number of interactions (trials).
    pub interactions: usize,
    /// Number of dyads.
    pub dyads: usize,
    /// Where the tray starts and which way the dyad faces (default: the
    /// origin, facing +x).
    #[serde(default, skip_serializing_if = "sim::StartPose::is_default")]
    pub start: sim::StartPose,
    /// Goal layout.
    pub goals: GoalLayout,
    /// Protocol timing.
    pub timing: Timing,
    /// The protocol (default: the paper's, lift before the beep).
    #[serde(default)]
    pub protocol: sim::Protocol,
    /// Configuration mix.
    pub configurations: ConfigurationWeights,
    /// Artifact multipliers.
    pub variability: Variability,
    /// The rig (defaults: [`sim::RigParams::default`]).
    #[serde(default)]
    pub rig: sim::RigParams,
    /// Sensor noise (defaults: [`sim::SensorNoise::default`]).
    #[serde(default)]
    pub noise: sim::SensorNoise,
    /// Per-person trait distributions by [`agents::PartnerTraits`] field name.
    #[serde(default)]
    pub traits: BTreeMap<String, Dist>,
    /// Where the study came from (file name), for messages.
    #[serde(skip)]
    origin: String,
    /// Where each key was read (file and line), to locate keys in messages.
    #[serde(skip)]
    keys: KeyIndex,
    /// The layout file the goal positions were read from, for messages.
    #[serde(skip)]
    layout_file: Option<String>,
}

/// Names of the [`agents::PartnerTraits`] fields, with their default values.
fn trait_defaults() -> serde_json::Map<String, serde_json::Value> {
    match serde_json::to_value(agents::PartnerTraits::default()) {
        Ok(serde_json::Value::Object(m)) => m,
        _ => serde_json::Map::new(),
    }
}

impl Study {
    /// The default study: `scenarios/studies/icmi23.toml`, embedded.
    ///
    /// # Panics
    /// Never in a tested build: the embedded file is checked by the tests.
    #[must_use]
    pub fn default_study() -> Study {
        Study::from_toml(ICMI23_TOML, "<built-in icmi23.toml>")
            .expect("the embedded icmi23.toml is valid")
    }

    /// Reads and validates a study file; a `base` it names is read relative
    /// to the file's folder (or is a built-in study, `builtin:NAME`).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Study> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        Study::load(Layer::file(path, text))
    }

    /// Parses and validates study text; `origin` names it in messages. The
    /// text has no folder: a `base` it names is a built-in study
    /// (`base = "icmi23.toml"` is the embedded `icmi23.toml`).
    pub fn from_toml(text: &str, origin: &str) -> Result<Study> {
        Study::load(Layer::new(
            text.to_string(),
            origin.to_string(),
            Folder::BuiltIn,
            None,
        ))
    }

    /// Follows the `base` chain from `top`, merges it and validates the study.
    fn load(top: Layer) -> Result<Study> {
        let origin = top.origin.clone();
        let layers = include::chain(top)?;
        let (mut study, keys): (Study, KeyIndex) = include::resolve(&layers)?;
        study.origin = origin;
        study.keys = keys;
        study.read_layout_file()?;
        study.validate()?;
        Ok(study)
    }

    /// Replaces `goals.file` by the positions it lists (see [`GoalLayout`]).
    fn read_layout_file(&mut self) -> Result<()> {
        let Some(name) = self.goals.file.clone() else {
            return Ok(());
        };
        let defining = self
            .keys
            .find("goals.file")
            .map_or_else(|| self.origin.clone(), |(f, _)| f.to_string());
        if !Path::new(&defining).is_file() {
            return Err(self.err(
                "goals.file",
                format!("`{name}`: a layout file can only be named in a study read from a file"),
            ));
        }
        if !self.goals.angles_deg.is_empty() || !self.goals.positions.is_empty() {
            return Err(self.err(
                "goals.file",
                "give the goals one way: `angles_deg`, `positions` or `file` (in a study with a \
                 base, write `goals = { file = \"...\" }` inline to replace the base's goals)",
            ));
        }
        let path = Path::new(&defining)
            .parent()
            .unwrap_or_else(|| Path::new(""))
            .join(&name);
        let text = std::fs::read_to_string(&path).map_err(|e| Error::Io {
            path: path.clone(),
            source: e,
        })?;
        let lf: LayoutFile = toml::from_str(&text).map_err(|e| Error::Study {
            file: path.display().to_string(),
            location: e.span().map(|s| locate::line_col(&text, s.start)),
            key: None,
            message: format!(
                "not a layout file ({}); expected `positions = [[x, y], ...]` in metres",
                e.message()
            ),
        })?;
        self.goals.positions = lf.positions;
        self.goals.file = None;
        self.layout_file = Some(path.display().to_string());
        Ok(())
    }

    /// The goals of every trial, world frame: `angles_deg` at `distance`
    /// around the start (relative to its heading), or `positions`.
    #[must_use]
    pub fn goal_list(&self) -> Vec<recording::Goal> {
        let pts: Vec<[f64; 2]> = if self.goals.positions.is_empty() {
            self.goals
                .angles_deg
                .iter()
                .map(|&a| self.start.ahead(self.goals.distance, a))
                .collect()
        } else {
            self.goals.positions.clone()
        };
        pts.into_iter()
            .enumerate()
            .map(|(i, position)| recording::Goal {
                name: format!("g{}", i + 1),
                position,
            })
            .collect()
    }

    /// Number of goals.
    #[must_use]
    pub fn n_goals(&self) -> usize {
        if self.goals.positions.is_empty() {
            self.goals.angles_deg.len()
        } else {
            self.goals.positions.len()
        }
    }

    /// Where the study came from.
    #[must_use]
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// The study as TOML (after any overrides); [`Study::from_toml`] reads
    /// it back to an equal study. This is what a dataset manifest records.
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::Study {
            file: self.origin.clone(),
            location: None,
            key: None,
            message: format!("cannot write the study as TOML: {e}"),
        })
    }

    /// An error about `key`, placed in the file (of an inclusion chain)
    /// that gave the key its value.
    fn err(&self, key: &str, message: impl Into<String>) -> Error {
        let (file, location) = match self.keys.find(key) {
            Some((file, at)) => (file.to_string(), Some(at)),
            None => (self.origin.clone(), None),
        };
        Error::Study {
            file,
            location,
            key: Some(key.to_string()),
            message: message.into(),
        }
    }

    /// Checks every value against its range; the error names the key, its
    /// line in the file and what was expected.
    pub fn validate(&self) -> Result<()> {
        let range = |key: &str, v: f64, lo: f64, hi: f64, what: &str| -> Result<()> {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(self.err(key, format!("{v} is out of range: expected {what}")))
            }
        };
        if self.name.trim().is_empty() {
            return Err(self.err("name", "expected a non-empty name"));
        }
        if self.seed > MAX_SEED {
            return Err(self.err(
                "seed",
                format!("{} is out of range: expected 0 ..= {MAX_SEED}", self.seed),
            ));
        }
        if !(1..=100_000).contains(&self.interactions) {
            return Err(self.err(
                "interactions",
                format!(
                    "{} is out of range: expected 1 ..= 100000",
                    self.interactions
                ),
            ));
        }
        if self.dyads == 0 || self.dyads > self.interactions {
            return Err(self.err(
                "dyads",
                format!(
                    "{} is out of range: expected 1 ..= interactions ({})",
                    self.dyads, self.interactions
                ),
            ));
        }
        self.check_goals()?;
        self.check_dist(
            "timing.beep_time",
            &self.timing.beep_time,
            0.0,
            10.0,
            "within 0 ..= 10 s",
        )?;
        let beep_max = self.timing.beep_time.support().1;
        if !(self.timing.max_duration.is_finite()
            && self.timing.max_duration >= beep_max + 2.0
            && self.timing.max_duration <= 600.0)
        {
            return Err(self.err(
                "timing.max_duration",
                format!(
                    "{} is out of range: expected at least 2 s after the latest beep ({beep_max} s) and at most 600 s",
                    self.timing.max_duration
                ),
            ));
        }
        range(
            "timing.arrival_radius",
            self.timing.arrival_radius,
            0.01,
            1.0,
            "0.01 ..= 1 m",
        )?;
        let classes = self.configurations.classes();
        for (k, w, _) in &classes {
            range(
                &format!("configurations.{k}"),
                *w,
                0.0,
                1e6,
                "a weight >= 0",
            )?;
        }
        if classes.iter().map(|c| c.1).sum::<f64>() <= 0.0 {
            return Err(self.err("configurations", "expected at least one weight > 0"));
        }
        range(
            "variability.gait_scale",
            self.variability.gait_scale,
            0.0,
            5.0,
            "0 ..= 5",
        )?;
        range(
            "variability.grasp_drift_scale",
            self.variability.grasp_drift_scale,
            0.0,
            5.0,
            "0 ..= 5",
        )?;
        range(
            "variability.gait_lock_probability",
            self.variability.gait_lock_probability,
            0.0,
            1.0,
            "a probability 0 ..= 1",
        )?;
        self.rig.validate().map_err(|e| self.sim_err("rig", e))?;
        self.noise
            .validate(self.rig.log_rate_hz)
            .map_err(|e| self.sim_err("noise", e))?;
        self.check_traits()?;
        // Finally the simulator's own check of a trial built from the study.
        if let Some(spec) = self.trial_specs(Some(1)).into_iter().next() {
            spec.validate().map_err(|e| self.sim_err("", e))?;
        }
        Ok(())
    }

    /// The goal layout's checks (see [`GoalLayout`]).
    fn check_goals(&self) -> Result<()> {
        let g = &self.goals;
        let from = self
            .layout_file
            .as_ref()
            .map(|f| format!(" (read from the layout file {f})"))
            .unwrap_or_default();
        match (g.angles_deg.is_empty(), g.positions.is_empty()) {
            (false, false) => {
                return Err(self.err(
                    "goals",
                    "give the goals one way: `angles_deg` (with `distance`), `positions` or \
                     `file`, not both angles and positions (in a study with a base, write \
                     `goals = { positions = [...] }` inline to replace the base's goals)",
                ))
            }
            (true, true) => {
                return Err(self.err(
                    "goals",
                    "no goals: expected `angles_deg` (with `distance`), `positions` or `file`",
                ))
            }
            _ => {}
        }
        let n = self.n_goals();
        let (key, what) = if g.positions.is_empty() {
            ("goals.angles_deg", "angles")
        } else {
            ("goals.positions", "positions")
        };
        if !(2..=20).contains(&n) {
            return Err(self.err(key, format!("{n} goals{from}: expected 2 ..= 20 {what}")));
        }
        if g.positions.is_empty() {
            if !(g.distance.is_finite() && (0.3..=20.0).contains(&g.distance)) {
                return Err(self.err(
                    "goals.distance",
                    format!("{} is out of range: expected 0.3 ..= 20 m", g.distance),
                ));
            }
            for (i, &a) in g.angles_deg.iter().enumerate() {
                if !(a.is_finite() && (-180.0..=180.0).contains(&a)) {
                    return Err(self.err(
                        &format!("goals.angles_deg[{i}]"),
                        format!(
                            "{a} is out of range: expected -180 ..= 180 degrees from the start \
                             heading (0 ahead, positive to the left, ±180 behind)"
                        ),
                    ));
                }
            }
            for i in 0..n {
                for j in 0..i {
                    let d = (g.angles_deg[i] - g.angles_deg[j]).rem_euclid(360.0);
                    if d.min(360.0 - d) < 5.0 {
                        return Err(self.err(
                            "goals.angles_deg",
                            format!(
                                "goals at {} and {} degrees are closer than 5 degrees",
                                g.angles_deg[j], g.angles_deg[i]
                            ),
                        ));
                    }
                }
            }
        } else {
            let s0 = self.start.position;
            for (i, p) in g.positions.iter().enumerate() {
                let d = (p[0] - s0[0]).hypot(p[1] - s0[1]);
                if !(d.is_finite() && (0.3..=20.0).contains(&d)) {
                    return Err(self.err(
                        &format!("goals.positions[{i}]"),
                        format!(
                            "{p:?}{from} is {d:.3} m from the start {s0:?}: expected 0.3 ..= 20 m"
                        ),
                    ));
                }
                for (j, q) in g.positions[..i].iter().enumerate() {
                    let dq = (p[0] - q[0]).hypot(p[1] - q[1]);
                    if dq < 2.0 * self.timing.arrival_radius {
                        return Err(self.err(
                            &format!("goals.positions[{i}]"),
                            format!(
                                "{p:?}{from} is {dq:.3} m from goal {} {q:?}: goals must be at \
                                 least twice the arrival radius ({} m) apart",
                                j + 1,
                                2.0 * self.timing.arrival_radius
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    fn sim_err(&self, table: &str, e: sim::Error) -> Error {
        match e {
            sim::Error::InvalidSpec { field, message } => {
                let key = if table.is_empty() || field.starts_with(&format!("{table}.")) {
                    field
                } else {
                    format!("{table}.{field}")
                };
                self.err(&key, message)
            }
            e @ sim::Error::Partner { .. } => self.err("traits", e.to_string()),
            other => self.err(
                if table.is_empty() { "rig" } else { table },
                other.to_string(),
            ),
        }
    }

    fn check_dist(&self, key: &str, d: &Dist, lo: f64, hi: f64, what: &str) -> Result<()> {
        d.check().map_err(|m| self.err(key, m))?;
        let (a, b) = d.support();
        if a < lo || b > hi {
            return Err(self.err(
                key,
                format!("{d} reaches [{a:.4}, {b:.4}]: expected values {what} (add min/max to bound it)"),
            ));
        }
        Ok(())
    }

    fn check_traits(&self) -> Result<()> {
        let defaults = trait_defaults();
        for (name, d) in &self.traits {
            let key = format!("traits.{name}");
            if !defaults.contains_key(name) {
                let valid: Vec<&str> = defaults.keys().map(String::as_str).collect();
                return Err(self.err(
                    &key,
                    format!(
                        "unknown trait `{name}`; expected one of: {}",
                        valid.join(", ")
                    ),
                ));
            }
            d.check().map_err(|m| self.err(&key, m))?;
            let (lo, hi) = d.support();
            for v in [lo, d.center(), hi] {
                let mut m = defaults.clone();
                m.insert(name.clone(), serde_json::json!(v));
                let t: agents::PartnerTraits = serde_json::from_value(serde_json::Value::Object(m))
                    .map_err(|e| self.err(&key, e.to_string()))?;
                t.validate().map_err(|e| {
                    self.err(
                        &key,
                        format!("{d} can draw {v:.4}, which the partner model refuses: {e} (add min/max to bound it)"),
                    )
                })?;
            }
        }
        Ok(())
    }

    /// Width of the zero-padded trial number in ids.
    fn id_width(&self) -> usize {
        (self.interactions.saturating_sub(1))
            .to_string()
            .len()
            .max(4)
    }

    /// Id of trial `index`: `t0000`, `t0001`, ...
    #[must_use]
    pub fn trial_id(&self, index: usize) -> String {
        format!("t{index:0w$}", w = self.id_width())
    }

    /// Dyad (0-based) of trial `index`: interactions in consecutive blocks.
    #[must_use]
    pub fn dyad_of(&self, index: usize) -> usize {
        index * self.dyads / self.interactions
    }

    fn dyad_id(&self, d: usize) -> String {
        let w = (self.dyads.saturating_sub(1)).to_string().len().max(2);
        format!("d{d:0w$}")
    }

    /// The traits of person `k` (0 or 1) of dyad `d`.
    #[must_use]
    pub fn person_traits(&self, d: usize, k: usize) -> agents::PartnerTraits {
        let mut rng = ChaCha8Rng::seed_from_u64(sim::derive_seed(
            self.seed,
            &format!("dyad{d}/person{k}/traits"),
        ));
        let mut m = trait_defaults();
        for (name, dist) in &self.traits {
            m.insert(name.clone(), serde_json::json!(dist.sample(&mut rng)));
        }
        serde_json::from_value(serde_json::Value::Object(m)).unwrap_or_default()
    }

    /// Draws the goal configurations of trial `index`.
    fn configuration<R: Rng>(&self, rng: &mut R) -> [GoalConfig; 2] {
        let classes = self.configurations.classes();
        let class = match WeightedIndex::new(classes.iter().map(|c| c.1)) {
            Ok(w) => classes[w.sample(rng)].2,
            Err(_) => classes[0].2,
        };
        let n = self.n_goals();
        let g = rng.random_range(1..=n);
        let other = {
            let o = rng.random_range(1..n);
            if o >= g {
                o + 1
            } else {
                o
            }
        };
        let cfg = |importance, goal| GoalConfig {
            importance,
            goal: Some(goal),
        };
        let pair = match class {
            ConfigClass::SameGoal(a, b) => [cfg(a, g), cfg(b, g)],
            ConfigClass::DifferentGoals(a, b) => [cfg(a, g), cfg(b, other)],
            ConfigClass::WithFollower(a) => [
                cfg(a, g),
                GoalConfig {
                    importance: Importance::Follower,
                    goal: None,
                },
            ],
        };
        if rng.random_bool(0.5) {
            [pair[1], pair[0]]
        } else {
            pair
        }
    }

    /// The specs of the first `n` interactions (all when `None`; `n` is
    /// capped at [`Study::interactions`]). Trial `i` is the same whatever `n`.
    #[must_use]
    pub fn trial_specs(&self, n: Option<usize>) -> Vec<sim::TrialSpec> {
        let n = n.unwrap_or(self.interactions).min(self.interactions);
        self.trial_specs_in(0..n)
    }

    /// The spec of trial `index` alone, exactly as
    /// [`trial_specs`](Self::trial_specs) makes it (a run that makes each
    /// spec when a worker takes the trial holds no list of specs).
    #[must_use]
    pub fn trial_spec(&self, index: usize) -> Option<sim::TrialSpec> {
        self.trial_specs_in(index..index + 1).pop()
    }

    /// The specs of the interactions whose indices lie in `range` (capped at
    /// [`Study::interactions`]): element `j` is trial `range.start + j`,
    /// exactly as [`trial_specs`](Self::trial_specs) makes it (one shard of a
    /// run builds only its own specs).
    #[must_use]
    pub fn trial_specs_in(&self, range: std::ops::Range<usize>) -> Vec<sim::TrialSpec> {
        let range = range.start.min(self.interactions)..range.end.min(self.interactions);
        let goals = self.goal_list();
        let mut people: BTreeMap<usize, [agents::PartnerTraits; 2]> = BTreeMap::new();
        range
            .map(|i| {
                let d = self.dyad_of(i);
                let traits = people
                    .entry(d)
                    .or_insert_with(|| [self.person_traits(d, 0), self.person_traits(d, 1)])
                    .clone();
                let mut rng = ChaCha8Rng::seed_from_u64(sim::derive_seed(
                    self.seed,
                    &format!("trial{i}/setup"),
                ));
                let partners = self.configuration(&mut rng);
                let beep_time = self.timing.beep_time.sample(&mut rng);
                sim::TrialSpec {
                    id: self.trial_id(i),
                    index: i,
                    dyad: self.dyad_id(d),
                    goals: goals.clone(),
                    partners,
                    traits,
                    rig: self.rig.clone(),
                    noise: self.noise.clone(),
                    beep_time,
                    max_duration: self.timing.max_duration,
                    arrival_radius: self.timing.arrival_radius,
                    gait_scale: self.variability.gait_scale,
                    grasp_drift_scale: self.variability.grasp_drift_scale,
                    gait_lock_probability: self.variability.gait_lock_probability,
                    protocol: self.protocol,
                    start: self.start,
                    seed: sim::derive_seed(self.seed, &format!("trial{i}/sim")),
                }
            })
            .collect()
    }

    /// Sets the study seed (as `--seed` does), checked.
    pub fn set_seed(&mut self, seed: u64) -> Result<()> {
        if seed > MAX_SEED {
            return Err(Error::Options(format!(
                "seed {seed} is out of range: expected 0 ..= {MAX_SEED}"
            )));
        }
        self.seed = seed;
        Ok(())
    }

    /// Every name [`Study::set_param`] accepts, sorted.
    #[must_use]
    pub fn param_names(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Ok(v) = toml::Value::try_from(self) {
            collect_numeric(&v, &mut Vec::new(), &mut out);
        }
        for name in trait_defaults().keys() {
            out.push(format!("traits.{name}"));
        }
        out.retain(|n| n != "seed");
        out.push("timing.beep_time".into());
        out.sort();
        out.dedup();
        out
    }

    /// The error for a name that is not a numeric study parameter.
    fn unknown_param(&self, name: &str) -> Error {
        Error::UnknownParam {
            name: name.to_string(),
            valid: self.param_names(),
        }
    }

    /// The segments of a study parameter's dotted name ([`Study::param`],
    /// [`Study::set_param`]), or the unknown-parameter error.
    fn param_path(&self, name: &str) -> Result<Vec<Segment>> {
        let segs = locate::split_path(name).ok_or_else(|| self.unknown_param(name))?;
        if name != "timing.beep_time" && !self.param_names().iter().any(|n| n == name) {
            return Err(self.unknown_param(name));
        }
        Ok(segs)
    }

    /// The value of a numeric study parameter, by the dotted name that
    /// [`Study::set_param`] accepts (the one path syntax of study
    /// parameters, [`locate::split_path`]): `noise.mocap_sigma`,
    /// `noise.force_sigma[2]`, `noise.force_sigma` (an array whose elements
    /// are all equal), `traits.peak_speed` (the partner model's default when
    /// the study does not set it), `traits.peak_speed.normal[1]`, ... A
    /// distribution (a trait or `timing.beep_time`) gives its centre
    /// ([`Dist::center`]), the value a sweep's "trained at" marks. An unknown
    /// name is the same error as for `set_param`.
    pub fn param(&self, name: &str) -> Result<f64> {
        let segs = self.param_path(name)?;
        let unknown = || self.unknown_param(name);
        let not_one =
            |what: String| self.err(name, format!("{what}: expected a parameter with one value"));
        if let [Segment::Key(t), Segment::Key(f)] = &segs[..] {
            if t == "traits" {
                if let Some(d) = self.traits.get(f) {
                    return Ok(d.center());
                }
                if let Some(v) = trait_defaults().get(f).and_then(serde_json::Value::as_f64) {
                    return Ok(v);
                }
            }
        }
        let mut root = toml::Value::try_from(self).map_err(|e| self.err(name, e.to_string()))?;
        // The same walk as `set_param`'s (over a copy of the study).
        let slot = &*walk_mut(&mut root, &segs).ok_or_else(unknown)?;
        let number = |v: &toml::Value| match v {
            toml::Value::Float(f) => Some(*f),
            toml::Value::Integer(i) => Some(*i as f64),
            _ => None,
        };
        match slot {
            toml::Value::Array(a) => {
                let values: Vec<f64> = a.iter().filter_map(number).collect();
                match values.first() {
                    Some(&v0) if values.len() == a.len() && values.iter().all(|&v| v == v0) => {
                        Ok(v0)
                    }
                    _ => Err(not_one(format!(
                        "an array of different values; name one element, e.g. `{name}[0]`"
                    ))),
                }
            }
            toml::Value::Table(_) => slot
                .clone()
                .try_into::<Dist>()
                .map(|d| d.center())
                .map_err(|_| not_one("a table".to_owned())),
            v => number(v).ok_or_else(|| not_one(format!("a {}", v.type_str()))),
        }
    }

    /// Overrides a numeric study parameter by dotted name, for sweeps:
    /// `noise.mocap_sigma`, `timing.max_duration`, `noise.force_sigma`
    /// (an array name sets every element), `noise.force_sigma[2]`,
    /// `traits.peak_speed` (makes the trait a constant),
    /// `traits.peak_speed.normal[1]`, `interactions`, ... The study is
    /// validated afterwards; an unknown name is an error listing the valid
    /// ones. (The seed is set with [`Study::set_seed`].)
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<()> {
        let segs = self.param_path(name)?;
        let unknown = || self.unknown_param(name);
        let mut root = toml::Value::try_from(&*self).map_err(|e| self.err(name, e.to_string()))?;
        let is_trait = matches!(&segs[..], [Segment::Key(t), Segment::Key(f)] if t == "traits" && trait_defaults().contains_key(f));
        if is_trait {
            if let (toml::Value::Table(r), Segment::Key(f)) = (&mut root, &segs[1]) {
                let t = r
                    .entry("traits")
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                if let toml::Value::Table(t) = t {
                    t.insert(f.clone(), toml::Value::Float(value));
                }
            }
        } else {
            let slot = walk_mut(&mut root, &segs).ok_or_else(unknown)?;
            set_numeric(slot, value).map_err(|m| Error::Study {
                file: self.origin.clone(),
                location: None,
                key: Some(name.to_string()),
                message: m,
            })?;
        }
        let mut study: Study = root.try_into().map_err(|e: toml::de::Error| Error::Study {
            file: self.origin.clone(),
            location: None,
            key: Some(name.to_string()),
            message: e.message().to_string(),
        })?;
        study.origin = format!("{} (with {name} = {value})", self.origin);
        study.keys = KeyIndex::default();
        study.validate()?;
        *self = study;
        Ok(())
    }
}

fn collect_numeric(v: &toml::Value, path: &mut Vec<Segment>, out: &mut Vec<String>) {
    match v {
        toml::Value::Integer(_) | toml::Value::Float(_) => out.push(locate::join_path(path)),
        toml::Value::Array(a) => {
            if !a.is_empty()
                && a.iter()
                    .all(|x| matches!(x, toml::Value::Integer(_) | toml::Value::Float(_)))
            {
                out.push(locate::join_path(path));
            }
            for (i, x) in a.iter().enumerate() {
                path.push(Segment::Index(i));
                collect_numeric(x, path, out);
                path.pop();
            }
        }
        toml::Value::Table(t) => {
            for (k, x) in t {
                path.push(Segment::Key(k.clone()));
                collect_numeric(x, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

fn walk_mut<'a>(v: &'a mut toml::Value, segs: &[Segment]) -> Option<&'a mut toml::Value> {
    let mut cur = v;
    for s in segs {
        cur = match (s, cur) {
            (Segment::Key(k), toml::Value::Table(t)) => t.get_mut(k)?,
            (Segment::Index(i), toml::Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

fn set_numeric(slot: &mut toml::Value, value: f64) -> std::result::Result<(), String> {
    match slot {
        toml::Value::Float(f) => *f = value,
        toml::Value::Integer(i) => {
            if value.fract() != 0.0 || value < 0.0 || value > i64::MAX as f64 {
                return Err(format!("{value}: expected a whole number >= 0"));
            }
            *i = value as i64;
        }
        toml::Value::Array(a)
            if a.iter()
                .all(|x| matches!(x, toml::Value::Integer(_) | toml::Value::Float(_))) =>
        {
            for x in a {
                set_numeric(x, value)?;
            }
        }
        toml::Value::Table(_) => {
            // A distribution given as a table: make it a constant.
            *slot = toml::Value::Float(value);
        }
        other => {
            return Err(format!(
                "not a numeric parameter (it is a {})",
                other.type_str()
            ))
        }
    }
    Ok(())
}
