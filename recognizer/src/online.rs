//! The online recognizer: one sample of both handles in, each partner's
//! voted intent out, as a robot's control loop would run it.
//!
//! Per partner it keeps a [`WindowStream`] (ring buffer plus sliding
//! min/max/mean/std, see [`crate::window`]): a sample costs O(signals) for
//! the window statistics instead of O(window x signals), plus the scaler,
//! the reducer (a matrix-vector product), the classifier and the
//! [`crate::vote::Voter`]. Nothing allocates after [`OnlineRecognizer::new`].
//!
//! # Same answers as offline
//!
//! The offline feature extraction ([`crate::features::features_at`], used
//! for training and evaluation, and [`crate::Pipeline::predict_stream`])
//! runs the very same [`WindowStream`] code over the same rows, so online
//! and offline features are identical bit for bit, not merely close; scaler,
//! reducer, classifier and voter are shared too, so the raw and voted labels
//! are identical. `tests/integration/online_matches_offline.rs` checks both, sample by
//! sample: every feature's bits against a fresh `features_at` replay, raw
//! and voted labels against `predict_stream` + `vote_sequence`. (Chosen
//! over "features to a tolerance, labels exactly": equal arithmetic makes
//! equal labels a guarantee instead of a likely outcome, and recomputing
//! mean/std exactly from the ring each sample would be O(W S) again.) The
//! sliding sums differ from a from-scratch batch computation
//! ([`crate::features::window_features`]) only by rounding between anchor
//! windows, and not at all at anchors (unit tests in [`crate::window`]).
//!
//! # Latency
//!
//! `cargo bench -p recognizer --bench online -- --warm-up-time 1
//! --measurement-time 3` (AdaBoost, feature set 1, window 60, LDA, both
//! partners per push; 2 shared cores under load): median 11.65 µs per push
//! with the former batch window statistics, 3.10 µs with [`WindowStream`]
//! (window statistics 0.34 µs per partner amortised; AdaBoost class scores
//! alone 0.79 µs per partner, scaler + LDA about 0.33 µs). Once every `W`
//! samples the anchor recomputation costs about one batch window per
//! partner (≤ 7.4 µs measured cache-cold). Details:
//! `benches/README.md`.

use classifiers::Classifier;
use recording::{Goal, Label};

use crate::features::base_signals;
use crate::pipeline::{Pipeline, PredictScratch};
use crate::power::DyadSample;
use crate::strength::{StrengthAccumulator, STRENGTH_CLASSES};
use crate::vote::Voter;
use crate::window::WindowStream;
use crate::{Error, Result};

struct PartnerState {
    stream: WindowStream,
    feat: Vec<f64>,
    voter: Voter,
    last_raw: Option<Label>,
    /// Intent strength: statistics since the voted intent first left idle.
    acc: Option<StrengthAccumulator>,
    strength: Option<usize>,
}

/// Streaming intent recognizer over a trained [`Pipeline`].
pub struct OnlineRecognizer<'a, M> {
    pipe: &'a Pipeline<M>,
    goals: Vec<[f64; 2]>,
    partners: [PartnerState; 2],
    /// Samples of the strength horizon (0 without a strength model).
    strength_n: usize,
    row: Vec<f64>,
    pscratch: PredictScratch,
}

impl<'a, M: Classifier> OnlineRecognizer<'a, M> {
    /// A recognizer for an environment with `goals` (the same count as the
    /// pipeline was trained for, positions may differ; any count from 1 to
    /// 62 for the layout-free recognizer). Samples must come at the training
    /// sample rate ([`Pipeline::sample_rate_hz`]).
    pub fn new(pipe: &'a Pipeline<M>, goals: &[Goal]) -> Result<Self> {
        let rate_hz = pipe.sample_rate_hz;
        if pipe.is_layout_free() && !(1..=62).contains(&goals.len()) {
            return Err(Error::param(
                "goals",
                format!("{} goals given, expected 1 ..= 62", goals.len()),
            ));
        }
        if !pipe.is_layout_free() && goals.len() != pipe.n_goals() {
            return Err(Error::param(
                "goals",
                format!(
                    "{} goals given, the model was trained for {}",
                    goals.len(),
                    pipe.n_goals()
                ),
            ));
        }
        if !(rate_hz > 0.0 && rate_hz.is_finite()) {
            return Err(Error::param(
                "rate_hz",
                format!("must be > 0, found {rate_hz}"),
            ));
        }
        pipe.check_consistency()
            .map_err(|m| Error::param("model", m))?;
        let fp = pipe.params.features;
        let s = fp.set.n_signals(goals.len());
        let nc = pipe.n_outputs(goals.len());
        let mk = || -> Result<PartnerState> {
            Ok(PartnerState {
                stream: WindowStream::new(s, fp.window, rate_hz)?,
                feat: vec![0.0; fp.n_features(goals.len())],
                voter: Voter::new(pipe.params.evaluation.vote_buffer, nc),
                last_raw: None,
                acc: None,
                strength: None,
            })
        };
        Ok(OnlineRecognizer {
            pipe,
            goals: goals.iter().map(|g| g.position).collect(),
            partners: [mk()?, mk()?],
            strength_n: pipe
                .strength
                .as_ref()
                .map_or(0, |st| ((st.horizon_s * rate_hz).round() as usize).max(1)),
            row: vec![0.0; s],
            pscratch: pipe.scratch(),
        })
    }

    /// Pushes one sample of both handles; returns each partner's voted
    /// intent (idle until the first window is full).
    pub fn push(&mut self, sample: &DyadSample) -> [Label; 2] {
        let set = self.pipe.params.features.set;
        let mut out = [Label::IDLE; 2];
        for (k, st) in self.partners.iter_mut().enumerate() {
            base_signals(set, k, sample, &self.goals, &mut self.row);
            if st.stream.push(&self.row) {
                st.stream.features(&mut st.feat);
                let l = self.pipe.classify(&st.feat, &mut self.pscratch);
                st.last_raw = Some(l);
                out[k] = st.voter.push(l);
            } else {
                out[k] = st.voter.current();
            }
            // Intent strength: from the first non-idle voted intent, over
            // the model's horizon, then fixed until `reset`.
            if let Some(model) = &self.pipe.strength {
                if st.acc.is_none() && st.strength.is_none() && !out[k].is_idle() {
                    st.acc = Some(StrengthAccumulator::new());
                }
                if let Some(acc) = &mut st.acc {
                    acc.push(k, sample, &self.goals);
                    if acc.len() >= self.strength_n {
                        st.strength = Some(model.classify(&acc.features()));
                        st.acc = None;
                    }
                }
            }
        }
        out
    }

    /// Each partner's intent strength (`hard`, `soft` or `follower`), once
    /// known: the model's horizon after its voted intent first left idle
    /// (see [`crate::strength`]). `None` before, or without a strength
    /// model. Offline scoring starts the horizon at Algorithm 1's action
    /// start instead, which the voted intent reaches a transition delay
    /// later.
    #[must_use]
    pub fn strength(&self) -> [Option<&'static str>; 2] {
        let f = |st: &PartnerState| st.strength.map(|c| STRENGTH_CLASSES[c]);
        [f(&self.partners[0]), f(&self.partners[1])]
    }

    /// Partner `k`'s features of the current window (`None` until the
    /// first window is full), in [`crate::FeatureParams::feature_names`]
    /// order.
    #[must_use]
    pub fn features(&self, k: usize) -> Option<&[f64]> {
        let st = &self.partners[k];
        st.stream.is_full().then_some(&st.feat[..])
    }

    /// The last raw (un-voted) prediction per partner.
    #[must_use]
    pub fn last_raw(&self) -> [Option<Label>; 2] {
        [self.partners[0].last_raw, self.partners[1].last_raw]
    }

    /// Forgets all history (new trial).
    pub fn reset(&mut self) {
        let nc = self.pipe.n_outputs(self.goals.len());
        for st in &mut self.partners {
            st.voter = Voter::new(self.pipe.params.evaluation.vote_buffer, nc);
            st.last_raw = None;
            st.stream.reset();
            st.acc = None;
            st.strength = None;
        }
    }
}
