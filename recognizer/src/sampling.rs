//! Neighborhood sampling (paper section 3.1.4).
//!
//! Window end positions are drawn per instance in two stages: uniformly over
//! each segment (idle, action phase), then from a half-normal distribution
//! anchored at the idle→action transition `t0` — concentrated at the end of
//! the idle segment (mass at its right end, tail to the left) and at the
//! start of the action phase (mass at its left end, tail to the right), the
//! paper's "skewed to transition moments". A half-normal draw falling
//! outside its segment is redrawn (up to 32 times, then dropped). A window
//! must fit in the recording (`end >= window`), otherwise it is dropped.
//!
//! Each window covers samples `end - window + 1 ..= end` (plus one earlier
//! sample for the derivative): it only looks back, as the online recognizer
//! does.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use recording::Label;
use serde::{Deserialize, Serialize};

use crate::annotate::Instance;
use crate::{Error, Result};

/// Window counts per instance and the skew width (paper 3.1.4: uniform plus
/// half-normal; counts chosen so that the paper's 619 interactions give
/// about 13,000 windows: 2 x 619 x (2 + 2 + 4 + 3) = 13,618 before
/// exclusions).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplingParams {
    /// Uniform windows over the idle segment.
    pub idle_uniform: usize,
    /// Half-normal windows at the end of the idle segment.
    pub idle_skewed: usize,
    /// Uniform windows over the action phase.
    pub action_uniform: usize,
    /// Half-normal windows at the start of the action phase.
    pub action_skewed: usize,
    /// Scale of the half-normal distribution, s.
    pub skew_sigma_s: f64,
}

impl Default for SamplingParams {
    fn default() -> Self {
        SamplingParams {
            idle_uniform: 2,
            idle_skewed: 2,
            action_uniform: 4,
            action_skewed: 3,
            skew_sigma_s: 0.15,
        }
    }
}

impl SamplingParams {
    /// Validates the parameters.
    pub fn check(&self) -> Result<()> {
        if !(self.skew_sigma_s > 0.0 && self.skew_sigma_s.is_finite()) {
            return Err(Error::param(
                "skew_sigma_s",
                format!("must be > 0, found {}", self.skew_sigma_s),
            ));
        }
        if self.idle_uniform + self.idle_skewed + self.action_uniform + self.action_skewed == 0 {
            return Err(Error::param("sampling", "all window counts are zero"));
        }
        Ok(())
    }
}

/// One sampled window: its last sample and the label of the segment it was
/// drawn from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WindowPos {
    /// Last sample of the window (inclusive).
    pub end: usize,
    /// Label of the segment (idle, or the instance's goal label).
    pub segment_label: Label,
}

/// Samples window positions for one instance. `action_label` is the label
/// of its action phase (the instance's label, or for ground-truth labelling
/// any goal placeholder). Returns nothing when the instance has no action
/// phase.
pub fn sample_instance(
    inst: &Instance,
    action_label: Label,
    window: usize,
    rate_hz: f64,
    params: &SamplingParams,
    rng: &mut ChaCha8Rng,
) -> Vec<WindowPos> {
    let mut out = Vec::new();
    let Some(a) = inst.action else {
        return out;
    };
    let sigma = params.skew_sigma_s * rate_hz;
    let half = Normal::new(0.0, sigma).expect("sigma > 0 is checked");
    let push = |end: usize, l: Label, out: &mut Vec<WindowPos>| {
        if end >= window {
            out.push(WindowPos {
                end,
                segment_label: l,
            });
        }
    };
    let skewed = |lo: usize, hi: usize, from_right: bool, rng: &mut ChaCha8Rng| -> Option<usize> {
        for _ in 0..32 {
            let d = half.sample(rng).abs().round() as usize;
            if d <= hi - lo {
                return Some(if from_right { hi - d } else { lo + d });
            }
        }
        None
    };
    if let Some((lo, hi)) = inst.idle() {
        for _ in 0..params.idle_uniform {
            let e = rng.random_range(lo..=hi);
            push(e, Label::IDLE, &mut out);
        }
        for _ in 0..params.idle_skewed {
            if let Some(e) = skewed(lo, hi, true, rng) {
                push(e, Label::IDLE, &mut out);
            }
        }
    }
    for _ in 0..params.action_uniform {
        let e = rng.random_range(a.start..=a.end);
        push(e, action_label, &mut out);
    }
    for _ in 0..params.action_skewed {
        if let Some(e) = skewed(a.start, a.end, false, rng) {
            push(e, action_label, &mut out);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::action_phase::ActionPhase;
    use rand::SeedableRng;
    use recording::Importance;

    fn inst() -> Instance {
        Instance {
            partner: 0,
            importance: Importance::Hard,
            assigned: Some(2),
            beep: 200,
            action: Some(ActionPhase {
                start: 400,
                end: 600,
                t0: 2.0,
                tf: 3.0,
            }),
            label: Some(Label(2)),
            reannotated: false,
            opposing: false,
            weak: false,
            peak_power: 5.0,
            dominant_goal: Some(2),
        }
    }

    #[test]
    fn windows_fall_in_their_segments_and_skew_to_the_transition() {
        let p = SamplingParams {
            idle_uniform: 0,
            idle_skewed: 2000,
            action_uniform: 0,
            action_skewed: 2000,
            skew_sigma_s: 0.1,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let w = sample_instance(&inst(), Label(2), 60, 200.0, &p, &mut rng);
        let idle: Vec<_> = w
            .iter()
            .filter(|x| x.segment_label == Label::IDLE)
            .collect();
        let act: Vec<_> = w.iter().filter(|x| x.segment_label == Label(2)).collect();
        assert!(idle.len() > 1900 && act.len() > 1900);
        assert!(idle.iter().all(|x| (200..400).contains(&x.end)));
        assert!(act.iter().all(|x| (400..=600).contains(&x.end)));
        // Half-normal with sigma 20 samples: mean distance 20*sqrt(2/pi) = 16.
        let md = act.iter().map(|x| (x.end - 400) as f64).sum::<f64>() / act.len() as f64;
        assert!((md - 16.0).abs() < 1.5, "mean distance {md}");
        let mi = idle.iter().map(|x| (399 - x.end) as f64).sum::<f64>() / idle.len() as f64;
        assert!((mi - 16.0).abs() < 1.5, "mean distance {mi}");
    }

    #[test]
    fn sampling_is_seeded() {
        let p = SamplingParams::default();
        let draw = |seed| {
            sample_instance(
                &inst(),
                Label(2),
                60,
                200.0,
                &p,
                &mut ChaCha8Rng::seed_from_u64(seed),
            )
        };
        let a = draw(5);
        assert_eq!(a, draw(5));
        assert_ne!(a, draw(6), "another seed draws other windows");
        assert_eq!(a.len(), 11);
    }
}
