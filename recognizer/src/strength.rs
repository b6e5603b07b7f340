//! Intent strength (issue 12; the paper's section 5: the classifier "lacks
//! the ability to evaluate the strength of intent, which is an important
//! factor in determining whether the robot should lead or follow").
//!
//! Per partner and trial the recognizer tells, from the signals of the
//! start of its action phase, whether its intent is **hard** (it must reach
//! its goal), **soft** (it prefers a goal) or absent (**follower**): the
//! importance the protocol assigned, which the simulator (and the real
//! study's protocol) records in the trial metadata. The features are taken
//! over the first `horizon_s` seconds from the action phase's start
//! ([`StrengthAccumulator`], the same code offline and online):
//!
//! | feature | meaning |
//! |---|---|
//! | `p_peak`, `p_mean`, `p_min` | raw power `F_k · v_k`, W |
//! | `f_mean`, `f_peak` | own horizontal force magnitude, N |
//! | `str_mean`, `str_peak` | stretch `|F_1 - F_2|`, N |
//! | `agree` | mean cosine between the two partners' horizontal forces (both above 1 N) |
//! | `speed_mean` | dyad speed, m/s |
//! | `neg_share` | share of samples with `P_k < -0.1 W` (resisting) |
//! | `pg_peak` | peak over goals of the projected power `P_k^i`, W |
//! | `lead` | mean of `(F_k - F_other) · v̂` (pushing ahead of the partner along the motion), N |
//!
//! (The latency from the beep is left out: the online recognizer does not
//! know when the beep sounded.) A classifier (any of the four kinds) is fitted on standardised features
//! of the training instances ([`StrengthModel`]); `evaluate` reports
//! per-class F1 and the confusion matrix on the test instances, and the
//! experiment sweeps the horizon to show how early strength is known. The
//! online recognizer starts the accumulator when a partner's voted intent
//! first leaves idle and reports the class once the horizon is full
//! ([`crate::OnlineRecognizer::strength`]). The simulator has no continuous
//! "true strength" besides this class (a hard partner's concession is slowed
//! by `hard_concession_factor`, a trait, not recorded per trial), so only
//! the class is scored.

use classifiers::{AnyModel, Classifier, TrainSet};
use rand_chacha::ChaCha8Rng;
use recording::Importance;
use serde::{Deserialize, Serialize};

use crate::action_phase::{detect, ActionPhaseParams};
use crate::eval::Confusion;
use crate::power::{goal_unit, DyadSample, PowerSignals};
use crate::reduce::Scaler;
use crate::{Error, Result, Trial};

/// The strength classes, in class order.
pub const STRENGTH_CLASSES: [&str; 3] = ["hard", "soft", "follower"];

/// Names of the strength features, in order.
pub const STRENGTH_FEATURES: [&str; 12] = [
    "p_peak",
    "p_mean",
    "p_min",
    "f_mean",
    "f_peak",
    "str_mean",
    "str_peak",
    "agree",
    "speed_mean",
    "neg_share",
    "pg_peak",
    "lead",
];

/// Class index of an importance.
#[must_use]
pub fn class_of(i: Importance) -> usize {
    match i {
        Importance::Hard => 0,
        Importance::Soft => 1,
        Importance::Follower => 2,
    }
}

/// Running statistics of one partner from its action start; allocation free.
#[derive(Debug, Clone, PartialEq)]
pub struct StrengthAccumulator {
    n: f64,
    p_peak: f64,
    p_sum: f64,
    p_min: f64,
    f_sum: f64,
    f_peak: f64,
    s_sum: f64,
    s_peak: f64,
    agree_sum: f64,
    speed_sum: f64,
    neg: f64,
    pg_peak: f64,
    lead_sum: f64,
}

impl Default for StrengthAccumulator {
    fn default() -> Self {
        Self::new()
    }
}

impl StrengthAccumulator {
    /// An empty accumulator (at an action start).
    #[must_use]
    pub fn new() -> Self {
        StrengthAccumulator {
            n: 0.0,
            p_peak: f64::NEG_INFINITY,
            p_sum: 0.0,
            p_min: f64::INFINITY,
            f_sum: 0.0,
            f_peak: 0.0,
            s_sum: 0.0,
            s_peak: 0.0,
            agree_sum: 0.0,
            speed_sum: 0.0,
            neg: 0.0,
            pg_peak: f64::NEG_INFINITY,
            lead_sum: 0.0,
        }
    }

    /// Samples pushed so far.
    #[must_use]
    pub fn len(&self) -> usize {
        self.n as usize
    }

    /// `true` before the first sample.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.n == 0.0
    }

    /// Adds one sample of partner `k`.
    pub fn push(&mut self, k: usize, s: &DyadSample, goals: &[[f64; 2]]) {
        let (me, other) = (&s[k], &s[1 - k]);
        let f = [me.force[0], me.force[1]];
        let fo = [other.force[0], other.force[1]];
        let v = [me.velocity[0], me.velocity[1]];
        let p = f[0] * v[0] + f[1] * v[1];
        let fm = f[0].hypot(f[1]);
        let fom = fo[0].hypot(fo[1]);
        let st = (f[0] - fo[0]).hypot(f[1] - fo[1]);
        let vd = [
            0.5 * (me.velocity[0] + other.velocity[0]),
            0.5 * (me.velocity[1] + other.velocity[1]),
        ];
        let sp = vd[0].hypot(vd[1]);
        self.n += 1.0;
        self.p_peak = self.p_peak.max(p);
        self.p_min = self.p_min.min(p);
        self.p_sum += p;
        self.f_sum += fm;
        self.f_peak = self.f_peak.max(fm);
        self.s_sum += st;
        self.s_peak = self.s_peak.max(st);
        if fm > 1.0 && fom > 1.0 {
            self.agree_sum += (f[0] * fo[0] + f[1] * fo[1]) / (fm * fom);
        }
        self.speed_sum += sp;
        if p < -0.1 {
            self.neg += 1.0;
        }
        for g in goals {
            let u = goal_unit(&me.position, g);
            let pg = (f[0] * u[0] + f[1] * u[1]) * (v[0] * u[0] + v[1] * u[1]);
            self.pg_peak = self.pg_peak.max(pg);
        }
        if sp > 1e-3 {
            let d = [vd[0] / sp, vd[1] / sp];
            self.lead_sum += (f[0] - fo[0]) * d[0] + (f[1] - fo[1]) * d[1];
        }
    }

    /// The features, in [`STRENGTH_FEATURES`] order (zeros before the first
    /// sample).
    #[must_use]
    pub fn features(&self) -> [f64; 12] {
        if self.n == 0.0 {
            return [0.0; 12];
        }
        let n = self.n;
        [
            self.p_peak,
            self.p_sum / n,
            self.p_min,
            self.f_sum / n,
            self.f_peak,
            self.s_sum / n,
            self.s_peak,
            self.agree_sum / n,
            self.speed_sum / n,
            self.neg / n,
            if self.pg_peak.is_finite() {
                self.pg_peak
            } else {
                0.0
            },
            self.lead_sum / n,
        ]
    }
}

/// The strength features of partner `k` of a trial over `horizon_s` from
/// its first action phase's start (`None` without an action phase).
#[must_use]
pub fn instance_features(
    trial: &Trial,
    power: &PowerSignals,
    k: usize,
    ap: &ActionPhaseParams,
    horizon_s: f64,
) -> Option<[f64; 12]> {
    let rec = &trial.recording;
    let a = detect(rec, power, k, ap)?;
    let goals = crate::power::goal_positions(&rec.goals);
    let n = ((horizon_s * rec.sample_rate_hz).round() as usize).max(1);
    let mut acc = StrengthAccumulator::new();
    for t in a.start..(a.start + n).min(rec.len()) {
        acc.push(k, &crate::power::dyad_sample(rec, t), &goals);
    }
    Some(acc.features())
}

/// A fitted strength recognizer: scaler, classifier and horizon.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StrengthModel {
    /// Seconds from the action start the features cover.
    pub horizon_s: f64,
    /// Standardisation of the training features.
    pub scaler: Scaler,
    /// The classifier over [`STRENGTH_CLASSES`].
    pub model: AnyModel,
    /// Training instances.
    pub n_train: usize,
}

/// Instances (trial position, partner) with their features and true class.
pub type StrengthSet = Vec<(usize, usize, [f64; 12], usize)>;

/// The strength features and classes of the trials at `which`.
pub fn strength_set(
    trials: &[Trial],
    which: &[usize],
    ap: &ActionPhaseParams,
    horizon_s: f64,
) -> Result<StrengthSet> {
    if !(horizon_s > 0.0 && horizon_s.is_finite()) {
        return Err(Error::param(
            "strength horizon",
            format!("must be > 0 s, found {horizon_s}"),
        ));
    }
    let mut out = Vec::new();
    for &ti in which {
        let t = &trials[ti];
        let power = PowerSignals::compute(&t.recording);
        for k in 0..2 {
            if let Some(f) = instance_features(t, &power, k, ap, horizon_s) {
                out.push((ti, k, f, class_of(t.meta.partners[k].importance)));
            }
        }
    }
    Ok(out)
}

impl StrengthModel {
    /// Fits on a strength set with `fit` (any classifier kind).
    pub fn fit<F>(set: &StrengthSet, horizon_s: f64, rng: &mut ChaCha8Rng, fit: F) -> Result<Self>
    where
        F: FnOnce(&TrainSet, &mut ChaCha8Rng) -> Result<AnyModel>,
    {
        if set.is_empty() {
            return Err(Error::NotEnoughData(
                "no instance with an action phase to learn intent strength from".into(),
            ));
        }
        let d = STRENGTH_FEATURES.len();
        let x: Vec<f64> = set.iter().flat_map(|s| s.2).collect();
        let scaler = Scaler::fit(&x, d);
        let mut xs = vec![0.0; x.len()];
        for (a, b) in x.chunks_exact(d).zip(xs.chunks_exact_mut(d)) {
            scaler.apply(a, b);
        }
        let y: Vec<usize> = set.iter().map(|s| s.3).collect();
        let groups: Vec<u32> = set.iter().map(|s| s.0 as u32).collect();
        let ts = TrainSet::new(xs, d, y, STRENGTH_CLASSES.len(), groups)?;
        let model = fit(&ts, rng)?;
        Ok(StrengthModel {
            horizon_s,
            scaler,
            model,
            n_train: set.len(),
        })
    }

    /// The class of one instance's features.
    #[must_use]
    pub fn classify(&self, features: &[f64; 12]) -> usize {
        let mut xs = [0.0; 12];
        self.scaler.apply(features, &mut xs);
        let mut sc = [0.0; 3];
        self.model.scores(&xs, &mut sc);
        classifiers::argmax(&sc)
    }

    /// Checks shapes (for model files).
    pub fn check(&self) -> std::result::Result<(), String> {
        self.scaler.check(STRENGTH_FEATURES.len())?;
        if self.model.n_features() != STRENGTH_FEATURES.len() || self.model.n_classes() != 3 {
            return Err(format!(
                "strength model takes {} features and {} classes, expected {} and 3",
                self.model.n_features(),
                self.model.n_classes(),
                STRENGTH_FEATURES.len()
            ));
        }
        if !(self.horizon_s > 0.0 && self.horizon_s.is_finite()) {
            return Err(format!("strength horizon {} s", self.horizon_s));
        }
        Ok(())
    }

    /// Confusion of the model on a strength set (rows true, columns
    /// predicted, [`STRENGTH_CLASSES`] order).
    #[must_use]
    pub fn confusion(&self, set: &StrengthSet) -> Confusion {
        let mut counts = vec![vec![0u64; 3]; 3];
        for s in set {
            counts[s.3][self.classify(&s.2)] += 1;
        }
        Confusion {
            labels: STRENGTH_CLASSES.iter().map(|s| (*s).to_owned()).collect(),
            counts,
        }
    }
}

/// Fits a strength model on the training instances of `prep` (seeded from
/// `seed`, [`crate::Purpose::Strength`]).
pub fn train_strength<F>(
    trials: &[Trial],
    prep: &crate::pipeline::Prepared,
    ap: &ActionPhaseParams,
    horizon_s: f64,
    seed: u64,
    fit: F,
) -> Result<StrengthModel>
where
    F: FnOnce(&TrainSet, &mut ChaCha8Rng) -> Result<AnyModel>,
{
    use rand::SeedableRng;
    let train = prep.positions(false);
    check_horizon_fits(trials, &train, horizon_s, "training")?;
    let set = strength_set(trials, &train, ap, horizon_s)?;
    let mut rng = ChaCha8Rng::seed_from_u64(crate::derive_seed(seed, 0, crate::Purpose::Strength));
    StrengthModel::fit(&set, horizon_s, &mut rng, fit)
}

/// Checks that a strength horizon of `horizon_s` seconds is a positive,
/// finite number of seconds no longer than the longest of the trials at
/// positions `which` (`role` names them in the error: "training", "test").
/// The horizon counts from the action start, inside a trial: a longer one
/// reads every trial to its end and would otherwise be reported as if it
/// were its stated length ("first 1000000000.00 s of the action phase").
pub fn check_horizon_fits(
    trials: &[Trial],
    which: &[usize],
    horizon_s: f64,
    role: &str,
) -> Result<()> {
    if !(horizon_s > 0.0 && horizon_s.is_finite()) {
        return Err(Error::param(
            "strength horizon",
            format!("must be > 0 s, found {horizon_s}"),
        ));
    }
    let longest = which
        .iter()
        .map(|&i| &trials[i].recording)
        .map(|r| r.len() as f64 / r.sample_rate_hz)
        .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.max(d))));
    match longest {
        Some(longest) if horizon_s > longest => Err(Error::param(
            "strength horizon",
            format!(
                "{horizon_s:.2} s is longer than every {role} trial (the longest lasts {longest:.2} s)"
            ),
        )),
        _ => Ok(()),
    }
}

/// The strength recognizer's scores on test instances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StrengthMetrics {
    /// Seconds of action phase the features cover.
    pub horizon_s: f64,
    /// Confusion (rows true, columns predicted: hard, soft, follower).
    pub confusion: Confusion,
    /// Precision, recall, F1 per class.
    pub per_class: crate::eval::PerClass,
    /// Macro-F1 over the three classes.
    pub macro_f1: f64,
    /// Test instances scored (with an action phase).
    pub n: u64,
}

/// Scores a strength model on the test instances of `prep`.
pub fn evaluate_strength(
    model: &StrengthModel,
    trials: &[Trial],
    prep: &crate::pipeline::Prepared,
    ap: &ActionPhaseParams,
) -> Result<StrengthMetrics> {
    let test = prep.positions(true);
    check_horizon_fits(trials, &test, model.horizon_s, "test")?;
    let set = strength_set(trials, &test, ap, model.horizon_s)?;
    let confusion = model.confusion(&set);
    let per_class = STRENGTH_CLASSES
        .iter()
        .enumerate()
        .map(|(i, n)| ((*n).to_owned(), confusion.class_scores(i)))
        .collect();
    Ok(StrengthMetrics {
        horizon_s: model.horizon_s,
        macro_f1: macro_f1(&confusion),
        per_class,
        confusion,
        n: set.len() as u64,
    })
}

/// Macro-F1 over all three strength classes of a confusion.
#[must_use]
pub fn macro_f1(c: &Confusion) -> f64 {
    (0..c.counts.len())
        .map(|i| c.class_scores(i).f1)
        .sum::<f64>()
        / c.counts.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::power::HandleSample;

    fn sample(f0: [f64; 2], f1: [f64; 2], v: [f64; 2]) -> DyadSample {
        let h = |f: [f64; 2], y: f64| HandleSample {
            force: [f[0], f[1], 10.0],
            position: [0.0, y, 0.8],
            velocity: [v[0], v[1], 0.0],
        };
        [h(f0, -0.3), h(f1, 0.3)]
    }

    #[test]
    fn accumulator_features_on_known_samples() {
        let goals = [[2.0, -0.3]];
        let mut a = StrengthAccumulator::new();
        a.push(0, &sample([4.0, 0.0], [2.0, 0.0], [0.5, 0.0]), &goals);
        a.push(0, &sample([-2.0, 0.0], [2.0, 0.0], [0.5, 0.0]), &goals);
        let f = a.features();
        assert_eq!(f[0], 2.0); // p peak 4 x 0.5
        assert_eq!(f[1], 0.5); // (2 - 1) / 2
        assert_eq!(f[2], -1.0);
        assert_eq!(f[3], 3.0); // (4 + 2) / 2
        assert_eq!(f[4], 4.0);
        assert_eq!(f[5], 3.0); // stretch 2 then 4
        assert_eq!(f[6], 4.0);
        assert_eq!(f[7], 0.0); // cos +1 then -1
        assert_eq!(f[8], 0.5);
        assert_eq!(f[9], 0.5);
        assert!((f[10] - 2.0).abs() < 1e-12); // goal straight ahead along +x
        assert_eq!(f[11], -1.0); // (2 + -4) / 2
        assert_eq!(StrengthAccumulator::new().features(), [0.0; 12]);
    }
}
