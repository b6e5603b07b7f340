//! Goal-configuration classes: the groups a fidelity report is split into.
//!
//! A trial's class comes from its manifest entry's two
//! [`GoalConfig`](recording::GoalConfig)s only (never from the simulator), so
//! imported real recordings are classed the same way: same goal or different
//! goals, and the pair of importances (hard-hard, hard-soft, soft-soft), or a
//! follower beside a hard or a soft partner. The order of the partners does
//! not matter. A pair that fits none of these (two followers) is `other`.

use recording::{GoalConfig, Importance};
use serde::{Deserialize, Serialize};

/// The configuration class of a trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConfigClass {
    /// Both hard, same goal.
    SameHardHard,
    /// One hard, one soft, same goal.
    SameHardSoft,
    /// Both soft, same goal.
    SameSoftSoft,
    /// Both hard, different goals (a conflict).
    DifferentHardHard,
    /// One hard, one soft, different goals.
    DifferentHardSoft,
    /// Both soft, different goals.
    DifferentSoftSoft,
    /// A follower beside a hard partner.
    HardFollower,
    /// A follower beside a soft partner.
    SoftFollower,
    /// Any other pair (two followers).
    Other,
}

impl ConfigClass {
    /// Every class, in report order.
    pub const ALL: [ConfigClass; 9] = [
        ConfigClass::SameHardHard,
        ConfigClass::SameHardSoft,
        ConfigClass::SameSoftSoft,
        ConfigClass::DifferentHardHard,
        ConfigClass::DifferentHardSoft,
        ConfigClass::DifferentSoftSoft,
        ConfigClass::HardFollower,
        ConfigClass::SoftFollower,
        ConfigClass::Other,
    ];

    /// The class of a pair of goal configurations.
    #[must_use]
    pub fn of(partners: &[GoalConfig; 2]) -> ConfigClass {
        use Importance::{Follower, Hard, Soft};
        let (a, b) = (partners[0], partners[1]);
        match (a.importance, b.importance) {
            (Follower, Follower) => ConfigClass::Other,
            (Hard, Follower) | (Follower, Hard) => ConfigClass::HardFollower,
            (Soft, Follower) | (Follower, Soft) => ConfigClass::SoftFollower,
            (x, y) => {
                let same = a.goal == b.goal;
                match (same, x, y) {
                    (true, Hard, Hard) => ConfigClass::SameHardHard,
                    (true, Soft, Soft) => ConfigClass::SameSoftSoft,
                    (true, _, _) => ConfigClass::SameHardSoft,
                    (false, Hard, Hard) => ConfigClass::DifferentHardHard,
                    (false, Soft, Soft) => ConfigClass::DifferentSoftSoft,
                    (false, _, _) => ConfigClass::DifferentHardSoft,
                }
            }
        }
    }

    /// Short name, e.g. `different goals, hard-soft`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ConfigClass::SameHardHard => "same goal, hard-hard",
            ConfigClass::SameHardSoft => "same goal, hard-soft",
            ConfigClass::SameSoftSoft => "same goal, soft-soft",
            ConfigClass::DifferentHardHard => "different goals, hard-hard",
            ConfigClass::DifferentHardSoft => "different goals, hard-soft",
            ConfigClass::DifferentSoftSoft => "different goals, soft-soft",
            ConfigClass::HardFollower => "hard-follower",
            ConfigClass::SoftFollower => "soft-follower",
            ConfigClass::Other => "other (two followers)",
        }
    }

    /// The kind of interaction the class is.
    #[must_use]
    pub fn kind(self) -> ClassKind {
        match self {
            ConfigClass::SameHardHard | ConfigClass::SameHardSoft | ConfigClass::SameSoftSoft => {
                ClassKind::SameGoal
            }
            ConfigClass::DifferentHardHard
            | ConfigClass::DifferentHardSoft
            | ConfigClass::DifferentSoftSoft => ClassKind::Conflict,
            ConfigClass::HardFollower | ConfigClass::SoftFollower => ClassKind::Follower,
            ConfigClass::Other => ClassKind::Other,
        }
    }
}

/// What kind of interaction a class is; some rows apply to one kind only
/// (negotiation rows to conflicts, follower rows to follower classes) or have
/// a range that depends on it (peak stretch).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClassKind {
    /// Both partners have the same goal.
    SameGoal,
    /// The partners have different goals.
    Conflict,
    /// One partner is a follower.
    Follower,
    /// Anything else.
    Other,
}

/// A block of a report: one configuration class, or every trial pooled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Block {
    /// Every trial of the dataset.
    All,
    /// The trials of one class.
    Class(ConfigClass),
}

impl Block {
    /// Display name (`all` or the class name).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Block::All => "all",
            Block::Class(c) => c.name(),
        }
    }

    /// The kind of the block's trials (`None` for the pooled block).
    #[must_use]
    pub fn kind(self) -> Option<ClassKind> {
        match self {
            Block::All => None,
            Block::Class(c) => Some(c.kind()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(i: Importance, g: Option<usize>) -> GoalConfig {
        GoalConfig {
            importance: i,
            goal: g,
        }
    }

    #[test]
    fn classes_follow_the_configurations_in_either_order() {
        use ConfigClass::*;
        use Importance::{Follower, Hard, Soft};
        for (a, b, class) in [
            ((Hard, Some(1)), (Hard, Some(1)), SameHardHard),
            ((Soft, Some(2)), (Hard, Some(2)), SameHardSoft),
            ((Hard, Some(2)), (Soft, Some(2)), SameHardSoft),
            ((Soft, Some(3)), (Soft, Some(3)), SameSoftSoft),
            ((Hard, Some(1)), (Hard, Some(3)), DifferentHardHard),
            ((Soft, Some(1)), (Hard, Some(3)), DifferentHardSoft),
            ((Soft, Some(1)), (Soft, Some(2)), DifferentSoftSoft),
            ((Follower, None), (Hard, Some(2)), HardFollower),
            ((Soft, Some(2)), (Follower, None), SoftFollower),
            ((Follower, None), (Follower, None), Other),
        ] {
            let pair = [cfg(a.0, a.1), cfg(b.0, b.1)];
            assert_eq!(ConfigClass::of(&pair), class, "{pair:?}");
        }
        assert_eq!(ConfigClass::DifferentSoftSoft.kind(), ClassKind::Conflict);
    }
}
