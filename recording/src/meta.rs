//! Per-trial and per-dataset metadata, stored in the dataset manifest.

use serde::{Deserialize, Serialize};

use crate::{Goal, Recording};

/// Version of the dataset directory format written by this crate. A reader
/// refuses a manifest with another major version.
pub const FORMAT_VERSION: u32 = 1;

/// How important a partner's private goal is (paper, section 3.1.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Importance {
    /// Must reach the goal and convince the partner if necessary.
    Hard,
    /// Tries the goal but may concede and follow the partner.
    Soft,
    /// No goal of its own: follows the partner's direction.
    Follower,
}

/// A partner's private goal configuration, given before the trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct GoalConfig {
    /// Hard, soft or follower.
    pub importance: Importance,
    /// The assigned goal, 1-based; `None` for a follower.
    pub goal: Option<usize>,
}

impl GoalConfig {
    /// A hard partner toward goal `goal` (1-based).
    #[must_use]
    pub const fn hard(goal: usize) -> GoalConfig {
        GoalConfig {
            importance: Importance::Hard,
            goal: Some(goal),
        }
    }

    /// A soft partner toward goal `goal` (1-based).
    #[must_use]
    pub const fn soft(goal: usize) -> GoalConfig {
        GoalConfig {
            importance: Importance::Soft,
            goal: Some(goal),
        }
    }

    /// A follower (no goal of its own).
    #[must_use]
    pub const fn follower() -> GoalConfig {
        GoalConfig {
            importance: Importance::Follower,
            goal: None,
        }
    }
}

/// How a trial ended. Filled by the simulator; for imported real data only
/// the fields the study logged (often `reached_goal`) are set.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The goal (1-based) within whose radius the tray was released, if any.
    pub reached_goal: Option<usize>,
    /// The trial hit its time limit before arrival (kept, and flagged).
    pub timed_out: bool,
    /// Per partner: the time (s, recording clock) at which it conceded its own
    /// goal and adopted the partner's, if it did. Simulator ground truth.
    pub conceded_at: [Option<f64>; 2],
}

/// Metadata of one trial, one entry of the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialMeta {
    /// Trial identifier, unique within the dataset (also the sample file's
    /// stem).
    pub id: String,
    /// Index of the trial in its study (interaction number), from 0.
    pub index: usize,
    /// Dyad identifier (trials of the same pair of people share it).
    pub dyad: String,
    /// Both partners' goal configurations; index k is partner k + 1.
    pub partners: [GoalConfig; 2],
    /// Beep time, seconds on the recording clock.
    pub beep_time: f64,
    /// Number of samples in the trial's sample file.
    pub n_samples: usize,
    /// The goals of the trial's environment.
    pub goals: Vec<Goal>,
    /// How the trial ended.
    pub outcome: Outcome,
    /// Whether the sample file carries simulator ground-truth columns.
    pub has_truth: bool,
}

impl TrialMeta {
    /// The metadata of trial `index` of dyad `dyad` recorded as `rec`: the
    /// id, beep time, sample count and goals are the recording's (the reader
    /// refuses a manifest that disagrees with its trial file); the outcome is
    /// unknown and there is no ground truth (set `outcome` and `has_truth`
    /// when there is).
    #[must_use]
    pub fn for_recording(
        rec: &Recording,
        index: usize,
        dyad: impl Into<String>,
        partners: [GoalConfig; 2],
    ) -> TrialMeta {
        TrialMeta {
            id: rec.trial_id.clone(),
            index,
            dyad: dyad.into(),
            partners,
            beep_time: rec.beep_time,
            n_samples: rec.len(),
            goals: rec.goals.clone(),
            outcome: Outcome::default(),
            has_truth: false,
        }
    }
}

/// The manifest of a dataset directory (`manifest.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatasetManifest {
    /// [`FORMAT_VERSION`] of the writer.
    pub format_version: u32,
    /// Version of comanip that wrote the dataset.
    pub comanip_version: String,
    /// What produced the data: `simulate` or `import`.
    pub source: String,
    /// The seed of the study run (simulated data), recorded for
    /// reproducibility.
    pub seed: Option<u64>,
    /// The study file exactly as used (TOML text), for simulated data; the
    /// mapping file for imported data.
    pub study: Option<String>,
    /// Sample rate of every trial, Hz.
    pub sample_rate_hz: f64,
    /// The trials, in study order.
    pub trials: Vec<TrialMeta>,
}
