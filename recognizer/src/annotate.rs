//! Annotation (paper section 3.1.2): idle from the beep to the action phase,
//! the action phase labelled with the partner's goal, semi-automatic
//! re-annotation, and the *opposing* / *weak* flags.
//!
//! Rules (the paper gives the cues, not the thresholds; these are ours):
//!
//! * **Idle**: samples from the beep to the sample before the action phase.
//! * **Action**: the action phase `[t0, tf]` of Algorithm 1, labelled with
//!   the assigned goal.
//! * **Re-annotation** uses power and stretch-force cues. The *dominant
//!   projected goal* is the goal with the largest mean positive projected
//!   power `P_k^i` over the action phase; it is *clear* when it exceeds the
//!   runner-up by the factor [`AnnotationParams::reannotate_ratio`].
//!   - *hard*: never re-annotated (the protocol makes them push their goal).
//!   - *soft*: re-annotated to the dominant projected goal when that goal is
//!     clear, differs from the assigned one, and the stretch force
//!     `|F_1 - F_2|` stayed below [`AnnotationParams::stretch_conflict_n`]
//!     during the action phase — the partner went along with the other
//!     instead of pushing its own goal.
//!   - *follower*: no assigned goal; labelled with the dominant projected
//!     goal when it is clear, otherwise left unlabelled (out of training and
//!     of the goal metrics).
//! * **Opposing**: raw power `P_k < -opposing_power_w` (0.1 W) while the stretch force exceeds
//!   `stretch_conflict_n` (5 N, paper 3.1.1) for a contiguous run of at
//!   least `opposing_min_s`, searched over the action phase extended by
//!   `opposing_extend_s` (the drag that ends the first exchange).
//! * **Weak**: the peak raw power over the action phase is below
//!   `weak_power_w`.
//!
//! Opposing and weak instances and unlabelled followers are left out of
//! training and kept for testing. With [`LabelSource::Truth`] the windows
//! are labelled from the simulator's [`recording::GroundTruth`] at the
//! window's last sample instead (same phases, same flags; followers are then
//! labelled too), so the two labellings can be compared.

use recording::{Importance, Label};
use serde::{Deserialize, Serialize};

use crate::action_phase::{self, ActionPhase, ActionPhaseParams};
use crate::power::{stretch_magnitude, PowerSignals};
use crate::{Error, Result, Trial};

/// Where window labels come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LabelSource {
    /// The paper's annotation: action phase + assigned goal + re-annotation.
    Pipeline,
    /// The simulator's ground-truth intent at the window's last sample.
    Truth,
}

impl std::str::FromStr for LabelSource {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "pipeline" => Ok(LabelSource::Pipeline),
            "truth" => Ok(LabelSource::Truth),
            _ => Err(Error::param(
                "labels",
                format!("unknown label source `{s}`; expected `pipeline` or `truth`"),
            )),
        }
    }
}

/// Annotation thresholds (paper section 3.1.2; the paper names the cues,
/// the values are ours).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnnotationParams {
    /// Stretch force above which the dyad is in conflict, N (paper: 5 N).
    pub stretch_conflict_n: f64,
    /// Minimum contiguous duration of negative power under conflict that
    /// flags an opposing instance, s.
    pub opposing_min_s: f64,
    /// Raw power counts as negative below minus this, W (keeps sensor noise
    /// around zero power from flagging a partner standing still).
    pub opposing_power_w: f64,
    /// The opposing search extends this far past the action phase, s.
    pub opposing_extend_s: f64,
    /// Peak raw power below which an instance is weak, W.
    pub weak_power_w: f64,
    /// Factor by which the dominant projected goal must beat the runner-up
    /// to count as clear.
    pub reannotate_ratio: f64,
}

impl Default for AnnotationParams {
    fn default() -> Self {
        AnnotationParams {
            stretch_conflict_n: 5.0,
            opposing_min_s: 0.1,
            opposing_power_w: 0.1,
            opposing_extend_s: 0.5,
            weak_power_w: 0.5,
            reannotate_ratio: 1.5,
        }
    }
}

impl AnnotationParams {
    /// Validates the parameters.
    pub fn check(&self) -> Result<()> {
        for (name, v) in [
            ("stretch_conflict_n", self.stretch_conflict_n),
            ("opposing_min_s", self.opposing_min_s),
            ("opposing_power_w", self.opposing_power_w),
            ("opposing_extend_s", self.opposing_extend_s),
            ("weak_power_w", self.weak_power_w),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(Error::param(
                    name,
                    format!("must be finite and >= 0, found {v}"),
                ));
            }
        }
        if !(self.reannotate_ratio >= 1.0 && self.reannotate_ratio.is_finite()) {
            return Err(Error::param(
                "reannotate_ratio",
                format!("must be >= 1, found {}", self.reannotate_ratio),
            ));
        }
        Ok(())
    }
}

/// One participant of one interaction, annotated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Instance {
    /// Partner index, 0-based (partner k + 1 of the paper).
    pub partner: usize,
    /// Importance of the assigned goal.
    pub importance: Importance,
    /// Assigned goal (1-based), `None` for a follower.
    pub assigned: Option<usize>,
    /// First sample of the negotiation frame (the beep).
    pub beep: usize,
    /// The action phase, when Algorithm 1 found one.
    pub action: Option<ActionPhase>,
    /// The action phase's label (a goal), `None` when unlabelled.
    pub label: Option<Label>,
    /// The label differs from the assigned goal (or the partner is a
    /// follower labelled from its power).
    pub reannotated: bool,
    /// Opposing instance (negative power under conflict).
    pub opposing: bool,
    /// Weak instance (peak power below the floor).
    pub weak: bool,
    /// Peak raw power over the action phase, W (0 without an action phase).
    pub peak_power: f64,
    /// The goal with the largest mean positive projected power over the
    /// action phase, 1-based.
    pub dominant_goal: Option<usize>,
}

impl Instance {
    /// The idle segment `[beep, t0 - 1]` as inclusive sample indices, when
    /// non-empty.
    #[must_use]
    pub fn idle(&self) -> Option<(usize, usize)> {
        let a = self.action?;
        (a.start > self.beep).then(|| (self.beep, a.start - 1))
    }
}

/// Annotates both participants of a trial.
pub fn annotate(
    trial: &Trial,
    ap: &ActionPhaseParams,
    params: &AnnotationParams,
) -> Result<[Instance; 2]> {
    let rec = &trial.recording;
    let power = PowerSignals::compute(rec);
    let stretch = stretch_magnitude(rec);
    let beep = rec.index_at(rec.beep_time);
    let mk = |k: usize| -> Result<Instance> {
        let cfg = trial.meta.partners[k];
        if let Some(g) = cfg.goal {
            if g == 0 || g > rec.n_goals() {
                return Err(Error::recording(
                    &rec.trial_id,
                    format!(
                        "partner {} is assigned goal {g}, the recording has {} goals",
                        k + 1,
                        rec.n_goals()
                    ),
                ));
            }
        }
        let mut inst = Instance {
            partner: k,
            importance: cfg.importance,
            assigned: if cfg.importance == Importance::Follower {
                None
            } else {
                cfg.goal
            },
            beep,
            action: None,
            label: None,
            reannotated: false,
            opposing: false,
            weak: false,
            peak_power: 0.0,
            dominant_goal: None,
        };
        let Some(a) = action_phase::detect(rec, &power, k, ap) else {
            return Ok(inst);
        };
        inst.action = Some(a);
        let raw = &power.raw[k];
        let span = a.start..=a.end;
        inst.peak_power = raw[span.clone()]
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        inst.weak = inst.peak_power < params.weak_power_w;
        // Dominant projected goal.
        let means: Vec<f64> = power.projected[k]
            .iter()
            .map(|p| p[span.clone()].iter().map(|v| v.max(0.0)).sum::<f64>())
            .collect();
        let mut order: Vec<usize> = (0..means.len()).collect();
        order.sort_by(|&a, &b| means[b].total_cmp(&means[a]));
        let best = order[0];
        let clear = means[best] > 0.0
            && (order.len() < 2 || means[best] >= params.reannotate_ratio * means[order[1]]);
        inst.dominant_goal = (means[best] > 0.0).then_some(best + 1);
        let max_stretch = stretch[span.clone()].iter().copied().fold(0.0, f64::max);
        inst.label = match (cfg.importance, inst.assigned) {
            (Importance::Hard, Some(g)) => Some(Label::goal(g)),
            (Importance::Soft, Some(g)) => {
                if clear && best + 1 != g && max_stretch < params.stretch_conflict_n {
                    inst.reannotated = true;
                    Some(Label::goal(best + 1))
                } else {
                    Some(Label::goal(g))
                }
            }
            _ => {
                if clear {
                    inst.reannotated = true;
                    Some(Label::goal(best + 1))
                } else {
                    None
                }
            }
        };
        // Opposing: negative power under conflict, sustained.
        let hi = rec
            .index_at(a.tf + params.opposing_extend_s)
            .min(rec.len().saturating_sub(1))
            .max(a.end);
        let need = (params.opposing_min_s * rec.sample_rate_hz)
            .round()
            .max(1.0) as usize;
        let mut run = 0usize;
        for t in a.start..=hi {
            if raw[t] < -params.opposing_power_w && stretch[t] > params.stretch_conflict_n {
                run += 1;
                if run >= need {
                    inst.opposing = true;
                    break;
                }
            } else {
                run = 0;
            }
        }
        Ok(inst)
    };
    Ok([mk(0)?, mk(1)?])
}

/// The label of the window ending at sample `end` drawn from `segment` of an
/// instance: the segment's label for [`LabelSource::Pipeline`], the
/// ground-truth intent at `end` for [`LabelSource::Truth`].
pub fn window_label(
    trial: &Trial,
    inst: &Instance,
    segment_label: Label,
    end: usize,
    source: LabelSource,
) -> Result<Label> {
    match source {
        LabelSource::Pipeline => Ok(segment_label),
        LabelSource::Truth => {
            let truth = trial.truth.as_ref().ok_or_else(|| {
                Error::recording(
                    &trial.meta.id,
                    "--labels truth needs ground truth, and this trial has none",
                )
            })?;
            truth.intent[inst.partner].get(end).copied().ok_or_else(|| {
                Error::recording(
                    &trial.meta.id,
                    format!(
                        "ground truth of partner {} has {} samples, the recording {}",
                        inst.partner + 1,
                        truth.intent[inst.partner].len(),
                        trial.recording.len()
                    ),
                )
            })
        }
    }
}
