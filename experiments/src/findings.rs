//! Qualitative findings of the paper, each checked on our numbers and
//! reported as holds / does not hold with the figure or table that shows it.

use serde::{Deserialize, Serialize};

/// One qualitative claim and its verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Finding {
    /// The claim, e.g. `AdaBoost FS1 W60 LDA macro-F1 within [0.72, 0.82]`.
    pub claim: String,
    /// Whether it holds on our data.
    pub holds: bool,
    /// The numbers behind the verdict (and, when it fails, why).
    pub evidence: String,
    /// Where to look (`table2`, `fig3_reduction.png`, ...).
    pub figure: String,
}

impl Finding {
    /// A finding.
    #[must_use]
    pub fn new(
        claim: impl Into<String>,
        holds: bool,
        evidence: impl Into<String>,
        figure: impl Into<String>,
    ) -> Self {
        Finding {
            claim: claim.into(),
            holds,
            evidence: evidence.into(),
            figure: figure.into(),
        }
    }

    /// Markdown list of findings.
    #[must_use]
    pub fn to_markdown(findings: &[Finding]) -> String {
        let mut s = String::from("| claim | verdict | evidence | see |\n|---|---|---|---|\n");
        for f in findings {
            s.push_str(&format!(
                "| {} | {} | {} | {} |\n",
                f.claim,
                if f.holds {
                    "**holds**"
                } else {
                    "**does not hold**"
                },
                f.evidence.replace('|', "\\|"),
                f.figure
            ));
        }
        s
    }
}

/// `true` when `v` is non-decreasing (each step up or within `tol` down).
#[must_use]
pub fn non_decreasing(v: &[f64], tol: f64) -> bool {
    v.windows(2).all(|w| w[1] + tol >= w[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monotonicity_with_tolerance() {
        assert!(non_decreasing(&[0.1, 0.2, 0.2], 0.0));
        assert!(!non_decreasing(&[0.3, 0.2], 0.05));
    }

    #[test]
    fn markdown_names_verdicts() {
        let md = Finding::to_markdown(&[
            Finding::new("a", true, "x", "t2"),
            Finding::new("b", false, "y|z", "t3"),
        ]);
        assert!(md.contains("| a | **holds** | x | t2 |"));
        assert!(md.contains("**does not hold** | y\\|z"));
    }
}
