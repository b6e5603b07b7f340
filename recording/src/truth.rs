//! Ground truth that only a simulator can record.

use crate::Label;
use serde::{Deserialize, Serialize};

/// The protocol phase a partner is in at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Tray on the table, before the partner reacts to the beep.
    Rest,
    /// Lifting the tray off the table.
    Lift,
    /// Expressing intent and negotiating the direction of motion.
    Negotiate,
    /// Walking toward the agreed goal.
    Navigate,
    /// Arrived: stopping and putting the tray down.
    Release,
    /// Holding the lifted tray still, waiting for the beep (the paper's
    /// protocol: the lift comes before the beep; code 5, after the older
    /// codes so that they keep their values).
    Hold,
}

impl Phase {
    /// All phases in code order (`ALL[c]` has code `c`).
    pub const ALL: [Phase; 6] = [
        Phase::Rest,
        Phase::Lift,
        Phase::Negotiate,
        Phase::Navigate,
        Phase::Release,
        Phase::Hold,
    ];

    /// Stable code stored on disk: 0..=4 in protocol order, 5 for `Hold`
    /// (added later; it comes between `Lift` and `Negotiate` in time).
    #[must_use]
    pub fn code(self) -> u8 {
        match self {
            Phase::Rest => 0,
            Phase::Lift => 1,
            Phase::Negotiate => 2,
            Phase::Navigate => 3,
            Phase::Release => 4,
            Phase::Hold => 5,
        }
    }

    /// Inverse of [`Phase::code`].
    #[must_use]
    pub fn from_code(c: u8) -> Option<Phase> {
        Phase::ALL.get(c as usize).copied()
    }

    /// Lower-case name (`rest`, `lift`, ...).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Phase::Rest => "rest",
            Phase::Lift => "lift",
            Phase::Negotiate => "negotiate",
            Phase::Navigate => "navigate",
            Phase::Release => "release",
            Phase::Hold => "hold",
        }
    }
}

/// What each simulated partner really intended, sample by sample, and how the
/// trial ended. Index `k` is partner `k + 1`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    /// Current intent per partner and sample: idle, or the goal the partner is
    /// trying to reach (or, for a follower, believes the dyad is heading to).
    pub intent: [Vec<Label>; 2],
    /// Protocol phase per partner and sample.
    pub phase: [Vec<Phase>; 2],
}
