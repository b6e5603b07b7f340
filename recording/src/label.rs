//! The intent label: idle or goal i (1-based), as in the paper's action set
//! A = {idle, g1, ..., gN}.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// An intent class: `Label(0)` is idle, `Label(i)` for `i >= 1` is goal `g_i`.
///
/// The class index used by classifiers is `label.0 as usize` (idle = 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Label(pub u8);

impl Label {
    /// The idle class.
    pub const IDLE: Label = Label(0);

    /// Goal `g_i` with `i` 1-based.
    #[must_use]
    pub fn goal(i: usize) -> Label {
        Label(u8::try_from(i).expect("goal index fits in u8"))
    }

    /// `true` for the idle class.
    #[must_use]
    pub fn is_idle(self) -> bool {
        self.0 == 0
    }

    /// The 1-based goal index, or `None` for idle.
    #[must_use]
    pub fn goal_index(self) -> Option<usize> {
        (self.0 > 0).then_some(self.0 as usize)
    }

    /// The class index for a classifier (idle = 0, g_i = i).
    #[must_use]
    pub fn class(self) -> usize {
        self.0 as usize
    }

    /// All labels for `n_goals` goals: idle, g1, ..., gN.
    pub fn all(n_goals: usize) -> impl Iterator<Item = Label> {
        (0..=n_goals).map(|i| Label(i as u8))
    }
}

impl fmt::Display for Label {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0 == 0 {
            f.write_str("idle")
        } else {
            write!(f, "g{}", self.0)
        }
    }
}

impl FromStr for Label {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = s.trim();
        if s.eq_ignore_ascii_case("idle") {
            return Ok(Label::IDLE);
        }
        let rest = s
            .strip_prefix('g')
            .or_else(|| s.strip_prefix('G'))
            .ok_or_else(|| format!("expected `idle` or `g<N>`, found `{s}`"))?;
        match rest.parse::<u8>() {
            Ok(i) if i >= 1 => Ok(Label(i)),
            _ => Err(format!(
                "expected `idle` or `g<N>` with N >= 1, found `{s}`"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_and_parse_round_trip() {
        for l in Label::all(5) {
            assert_eq!(l.to_string().parse::<Label>().unwrap(), l);
        }
        assert_eq!(Label(0).to_string(), "idle");
        assert_eq!(Label(3).to_string(), "g3");
        assert!("g0".parse::<Label>().is_err());
        assert!("x1".parse::<Label>().is_err());
    }
}
