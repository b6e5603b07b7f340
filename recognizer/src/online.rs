//! The online recognizer: one sample of both handles in, each partner's
//! voted intent out, as a robot's control loop would run it.
//!
//! Per partner it keeps a *mirrored* ring buffer of the last `W + 1`
//! base-signal rows (each row is written twice, at `p` and `p + W + 1`, so
//! the latest `W + 1` rows are always one contiguous slice) and hands that
//! slice to [`crate::features::window_features`], the same function the
//! offline path uses; then scaler, reducer (a matrix-vector product),
//! classifier and [`crate::vote::Voter`]. Nothing allocates after
//! [`OnlineRecognizer::new`].

use classifiers::Classifier;
use recording::{Goal, Label};

use crate::features::{base_signals, window_features, WindowScratch};
use crate::pipeline::{Pipeline, PredictScratch};
use crate::power::DyadSample;
use crate::vote::Voter;
use crate::{Error, Result};

struct PartnerState {
    ring: Vec<f64>,
    voter: Voter,
    last_raw: Option<Label>,
}

/// Streaming intent recognizer over a trained [`Pipeline`].
pub struct OnlineRecognizer<'a, M> {
    pipe: &'a Pipeline<M>,
    goals: Vec<[f64; 2]>,
    s: usize,
    cap: usize,
    pos: usize,
    filled: usize,
    rate_hz: f64,
    partners: [PartnerState; 2],
    row: Vec<f64>,
    feat: Vec<f64>,
    wscratch: WindowScratch,
    pscratch: PredictScratch,
}

impl<'a, M: Classifier> OnlineRecognizer<'a, M> {
    /// A recognizer for an environment with `goals` (the same count as the
    /// pipeline was trained for; positions may differ). Samples must come at
    /// the training sample rate ([`Pipeline::sample_rate_hz`]).
    pub fn new(pipe: &'a Pipeline<M>, goals: &[Goal]) -> Result<Self> {
        let rate_hz = pipe.sample_rate_hz;
        if goals.len() != pipe.n_goals() {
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
        let cap = fp.window + 1;
        let nc = pipe.n_classes();
        let mk = || PartnerState {
            ring: vec![0.0; 2 * cap * s],
            voter: Voter::new(pipe.params.evaluation.vote_buffer, nc),
            last_raw: None,
        };
        Ok(OnlineRecognizer {
            pipe,
            goals: goals.iter().map(|g| g.position).collect(),
            s,
            cap,
            pos: 0,
            filled: 0,
            rate_hz,
            partners: [mk(), mk()],
            row: vec![0.0; s],
            feat: vec![0.0; fp.n_features(goals.len())],
            wscratch: WindowScratch::new(s),
            pscratch: pipe.scratch(),
        })
    }

    /// Pushes one sample of both handles; returns each partner's voted
    /// intent (idle until the first window is full).
    pub fn push(&mut self, sample: &DyadSample) -> [Label; 2] {
        let (s, cap) = (self.s, self.cap);
        let set = self.pipe.params.features.set;
        let p = self.pos;
        self.filled = (self.filled + 1).min(cap);
        let full = self.filled == cap;
        let mut out = [Label::IDLE; 2];
        for (k, st) in self.partners.iter_mut().enumerate() {
            base_signals(set, k, sample, &self.goals, &mut self.row);
            st.ring[p * s..(p + 1) * s].copy_from_slice(&self.row);
            st.ring[(p + cap) * s..(p + cap + 1) * s].copy_from_slice(&self.row);
            if full {
                let start = p + 1;
                let rows = &st.ring[start * s..(start + cap) * s];
                window_features(rows, s, self.rate_hz, &mut self.wscratch, &mut self.feat);
                let l = self.pipe.classify(&self.feat, &mut self.pscratch);
                st.last_raw = Some(l);
                out[k] = st.voter.push(l);
            } else {
                out[k] = st.voter.current();
            }
        }
        self.pos = (p + 1) % cap;
        out
    }

    /// The last raw (un-voted) prediction per partner.
    #[must_use]
    pub fn last_raw(&self) -> [Option<Label>; 2] {
        [self.partners[0].last_raw, self.partners[1].last_raw]
    }

    /// Forgets all history (new trial).
    pub fn reset(&mut self) {
        self.pos = 0;
        self.filled = 0;
        let nc = self.pipe.n_classes();
        for st in &mut self.partners {
            st.voter = Voter::new(self.pipe.params.evaluation.vote_buffer, nc);
            st.last_raw = None;
        }
    }
}
