//! The signals of one trial, as a rig logs them.

use serde::{Deserialize, Serialize};

/// A goal location on the floor (world frame, metres).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Goal {
    /// Display name, e.g. `g1`.
    pub name: String,
    /// Position `[x, y]` in the world frame, metres.
    pub position: [f64; 2],
}

/// The signals measured at one partner's handle, one entry per sample.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct HandleSignals {
    /// Force applied **by the partner on the tray** at the handle, world
    /// frame, newtons. At rest holding the tray, `force[2]` is about +10.3 N
    /// (half the weight of a 2.1 kg tray, upwards).
    pub force: Vec<[f64; 3]>,
    /// Handle (grasp point) position, world frame, metres, as motion capture
    /// reports it.
    pub position: Vec<[f64; 3]>,
    /// Handle velocity, world frame, m/s, as the motion-capture pipeline
    /// derives it from positions.
    pub velocity: Vec<[f64; 3]>,
}

impl HandleSignals {
    /// Number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.force.len()
    }

    /// `true` when there are no samples.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.force.is_empty()
    }
}

/// Tray pose and IMU, one entry per sample. Optional for real recordings.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TraySignals {
    /// Tray centre position, world frame, metres.
    pub position: Vec<[f64; 3]>,
    /// Tray orientation as a unit quaternion `[w, x, y, z]` (body to world).
    pub orientation: Vec<[f64; 4]>,
    /// IMU linear acceleration (specific force: includes the reaction to
    /// gravity, so +9.81 on z at rest), tray body frame, m/s². Empty (and
    /// `imu_gyro` too) when the rig tracks the tray's pose without an IMU.
    pub imu_accel: Vec<[f64; 3]>,
    /// IMU angular velocity, tray body frame, rad/s (empty without an IMU).
    pub imu_gyro: Vec<[f64; 3]>,
}

/// One trial (interaction) of a dyad, sampled at a fixed rate.
///
/// Index `k` of [`Recording::handles`] is partner `k + 1` of the paper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Recording {
    /// Trial identifier, unique within a dataset.
    pub trial_id: String,
    /// Sample rate, Hz (200 in the paper).
    pub sample_rate_hz: f64,
    /// Sample times, seconds from the start of the recording, strictly
    /// increasing with a constant step `1 / sample_rate_hz`: simulated and
    /// imported recordings hold exactly `k as f64 / sample_rate_hz`.
    pub time: Vec<f64>,
    /// Time of the start beep, seconds on the same clock as [`Recording::time`].
    pub beep_time: f64,
    /// The goals of the trial's environment, in the world frame.
    pub goals: Vec<Goal>,
    /// The two partners' handle signals.
    pub handles: [HandleSignals; 2],
    /// Tray pose and IMU, when the rig has them.
    pub tray: Option<TraySignals>,
}

impl Recording {
    /// Number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// `true` when there are no samples.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Number of goals.
    #[must_use]
    pub fn n_goals(&self) -> usize {
        self.goals.len()
    }

    /// Index of the first sample at or after `t` (clamped to `len()`).
    #[must_use]
    pub fn index_at(&self, t: f64) -> usize {
        self.time.partition_point(|&x| x < t)
    }

    /// Sample period, seconds.
    #[must_use]
    pub fn dt(&self) -> f64 {
        1.0 / self.sample_rate_hz
    }
}
