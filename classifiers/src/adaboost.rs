//! AdaBoost.M2 over decision stumps (paper section 3.2.2; Freund & Schapire,
//! "A decision-theoretic generalization of on-line learning and an
//! application to boosting", JCSS 1997, section 4.2 "pseudo-loss").
//!
//! M2 keeps a *mislabel distribution* `D(i, y)` over the pairs of a sample `i`
//! and a wrong class `y != y_i` (uniform at the start). Each round a weak
//! learner returns class plausibilities `h(x, y) ∈ [0, 1]` and is judged by
//! its pseudo-loss
//!
//! ```text
//! ε_t = ½ Σ_(i, y≠y_i) D_t(i, y) (1 − h_t(x_i, y_i) + h_t(x_i, y))
//! β_t = ε_t / (1 − ε_t)
//! D_t+1(i, y) ∝ D_t(i, y) β_t^(ν ½ (1 + h_t(x_i, y_i) − h_t(x_i, y)))
//! score(x, y) = Σ_t ν log(1/β_t) h_t(x, y)          (ν: learning rate, 1 = M2)
//! ```
//!
//! The weak learner is a decision stump (one split on one feature) whose two
//! leaves each carry a plausibility vector. Two ways to train it
//! ([`StumpCriterion`]):
//! * [`StumpCriterion::PseudoLoss`] (default): the split and the leaf
//!   plausibilities that minimise `ε_t` exactly. For a leaf `L`, `ε` is linear
//!   in `h_L(y)` with slope `Q_L(y) − W_L(y)` where `W_L(y)` is the induced
//!   weight `Σ_(i∈L, y_i=y) Σ_(y'≠y) D(i, y')` and `Q_L(y) = Σ_(i∈L) D(i, y)`,
//!   so the optimal `h_L(y)` is 1 when `W_L(y) > Q_L(y)` and 0 otherwise, and
//!   `ε_t = ½ (1 − Σ_L Σ_y max(0, W_L(y) − Q_L(y))) ≤ ½` always.
//! * [`StumpCriterion::Gini`]: the weighted CART stump of MATLAB-style M2
//!   implementations: Gini impurity on the induced sample weights
//!   `w_i = Σ_(y≠y_i) D(i, y)`, plausibility = the leaf's weighted class
//!   distribution. Its pseudo-loss is not bounded by ½; boosting stops at the
//!   first round where it reaches ½.
//!
//! Both scan the columns sorted once per fit ([`Presorted`]), `O(n d K)` per
//! round. The fitted model stores the stumps as flat arrays; its
//! [`Classifier::scores`] are the weighted plausibility sums divided by
//! `Σ_t ν log(1/β_t)` (so in `[0, 1]`), computed without allocating.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::tree::{split_threshold, Presorted};
use crate::{Classifier, Error, Result, TrainSet};

/// Smallest pseudo-loss used to compute `β` (a perfect stump would give an
/// infinite vote weight).
const MIN_PSEUDO_LOSS: f64 = 1e-10;

/// How the decision stump of each boosting round is trained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StumpCriterion {
    /// Split and 0/1 plausibilities minimising the pseudo-loss exactly.
    #[default]
    PseudoLoss,
    /// Gini impurity on the induced sample weights, plausibility = leaf class
    /// distribution.
    Gini,
}

/// Hyper-parameters of AdaBoost.M2 (paper section 3.2.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AdaBoostParams {
    /// Maximum number of boosting rounds (stumps); fewer when a round is
    /// perfect or no better than chance.
    pub n_rounds: usize,
    /// Shrinkage `ν ∈ (0, 1]` of each stump's vote weight and of the weight
    /// update (1 = plain M2).
    pub learning_rate: f64,
    /// How each stump is trained.
    pub criterion: StumpCriterion,
}

impl Default for AdaBoostParams {
    /// 200 rounds, no shrinkage, pseudo-loss stumps.
    fn default() -> Self {
        AdaBoostParams {
            n_rounds: 200,
            learning_rate: 1.0,
            criterion: StumpCriterion::PseudoLoss,
        }
    }
}

impl AdaBoostParams {
    /// Sets the number of rounds.
    #[must_use]
    pub fn n_rounds(mut self, n: usize) -> Self {
        self.n_rounds = n;
        self
    }

    /// Sets the learning rate.
    #[must_use]
    pub fn learning_rate(mut self, nu: f64) -> Self {
        self.learning_rate = nu;
        self
    }

    /// Sets the stump criterion.
    #[must_use]
    pub fn criterion(mut self, c: StumpCriterion) -> Self {
        self.criterion = c;
        self
    }

    /// Validates the parameters.
    pub fn check(&self) -> Result<AdaBoostValidParams> {
        if self.n_rounds == 0 {
            return Err(Error::InvalidParam {
                name: "n_rounds",
                message: "must be at least 1".into(),
            });
        }
        if !(self.learning_rate > 0.0 && self.learning_rate <= 1.0) {
            return Err(Error::InvalidParam {
                name: "learning_rate",
                message: format!("must be in (0, 1], got {}", self.learning_rate),
            });
        }
        Ok(AdaBoostValidParams(self.clone()))
    }
}

/// Checked [`AdaBoostParams`], ready to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaBoostValidParams(AdaBoostParams);

impl AdaBoostValidParams {
    /// The checked parameters.
    #[must_use]
    pub fn params(&self) -> &AdaBoostParams {
        &self.0
    }

    /// Fits AdaBoost.M2 on `data`.
    ///
    /// The fit is deterministic (the stumps scan every feature); `rng` is
    /// taken for the uniform `fit` signature and left untouched.
    pub fn fit(&self, data: &TrainSet, _rng: &mut ChaCha8Rng) -> Result<AdaBoostModel> {
        data.validate()?;
        let k = data.n_classes;
        if !(2..=64).contains(&k) {
            return Err(Error::InvalidData(format!(
                "AdaBoost.M2 needs 2..=64 classes, got {k}"
            )));
        }
        let sorted = Presorted::new(data);
        fit_m2(&self.0, data, &sorted)
    }
}

/// Fitted AdaBoost.M2: stumps as flat arrays.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdaBoostModel {
    n_classes: usize,
    n_features: usize,
    /// Feature of stump `t`.
    feature: Vec<u32>,
    /// Threshold of stump `t` (left when `x[feature] <= threshold`).
    threshold: Vec<f64>,
    /// Vote weight `ν log(1/β_t)` of stump `t`.
    alpha: Vec<f64>,
    /// Plausibilities, `[t][leaf: 0 = left, 1 = right][class]`.
    plausibility: Vec<f64>,
    /// Pseudo-loss `ε_t` of each kept stump.
    pseudo_loss: Vec<f64>,
    /// `1 / Σ_t alpha_t`.
    inv_alpha_sum: f64,
}

impl AdaBoostModel {
    /// Number of stumps kept.
    #[must_use]
    pub fn n_stumps(&self) -> usize {
        self.alpha.len()
    }

    /// Pseudo-loss `ε_t` of each kept stump, in boosting order.
    #[must_use]
    pub fn pseudo_losses(&self) -> &[f64] {
        &self.pseudo_loss
    }

    /// Vote weights `ν log(1/β_t)`, in boosting order.
    #[must_use]
    pub fn vote_weights(&self) -> &[f64] {
        &self.alpha
    }

    /// Stump `t`: `(feature, threshold, left plausibilities, right plausibilities)`.
    #[must_use]
    pub fn stump(&self, t: usize) -> (usize, f64, &[f64], &[f64]) {
        let k = self.n_classes;
        let p = &self.plausibility[t * 2 * k..(t + 1) * 2 * k];
        (
            self.feature[t] as usize,
            self.threshold[t],
            &p[..k],
            &p[k..],
        )
    }
}

impl Classifier for AdaBoostModel {
    fn n_classes(&self) -> usize {
        self.n_classes
    }

    fn n_features(&self) -> usize {
        self.n_features
    }

    fn scores(&self, x: &[f64], out: &mut [f64]) {
        let k = self.n_classes;
        debug_assert_eq!(out.len(), k);
        debug_assert_eq!(x.len(), self.n_features);
        out.fill(0.0);
        for t in 0..self.alpha.len() {
            let leaf = usize::from(x[self.feature[t] as usize] > self.threshold[t]);
            let base = (2 * t + leaf) * k;
            let a = self.alpha[t];
            for (o, &h) in out.iter_mut().zip(&self.plausibility[base..base + k]) {
                *o += a * h;
            }
        }
        for o in out.iter_mut() {
            *o *= self.inv_alpha_sum;
        }
    }
}

/// One trained stump.
struct Stump {
    feature: usize,
    threshold: f64,
    /// `[left | right]`, `2 k` values.
    h: Vec<f64>,
}

/// The boosting loop.
fn fit_m2(p: &AdaBoostParams, data: &TrainSet, sorted: &Presorted) -> Result<AdaBoostModel> {
    let n = data.len();
    let k = data.n_classes;
    let y = &data.y;
    // Mislabel distribution, n x k, zero on the true class.
    let mut dist = vec![1.0 / (n as f64 * (k - 1) as f64); n * k];
    for (i, &yi) in y.iter().enumerate() {
        dist[i * k + yi] = 0.0;
    }
    let mut contrib = vec![0.0; n * k];
    let mut scratch = StumpScratch::new(k);
    let mut leaf = vec![0u8; n];
    let mut factor = vec![0.0; 2 * k * k];

    let mut model = AdaBoostModel {
        n_classes: k,
        n_features: data.n_features,
        feature: Vec::new(),
        threshold: Vec::new(),
        alpha: Vec::new(),
        plausibility: Vec::new(),
        pseudo_loss: Vec::new(),
        inv_alpha_sum: 0.0,
    };

    for _round in 0..p.n_rounds {
        // Per-sample contribution to the leaf statistic the criterion scans.
        for i in 0..n {
            let d_i = &dist[i * k..(i + 1) * k];
            let c_i = &mut contrib[i * k..(i + 1) * k];
            let w_i: f64 = d_i.iter().sum();
            match p.criterion {
                StumpCriterion::PseudoLoss => {
                    // A(y) = W(y) − Q(y): +w_i on the true class, −D(i, y) elsewhere.
                    for (c, &d) in c_i.iter_mut().zip(d_i) {
                        *c = -d;
                    }
                    c_i[y[i]] = w_i;
                }
                StumpCriterion::Gini => {
                    c_i.fill(0.0);
                    c_i[y[i]] = w_i;
                }
            }
        }
        let stump = best_stump(p.criterion, sorted, &contrib, k, &mut scratch);

        // Leaf of each sample and the leaf statistics A_L(y) = W_L(y) − Q_L(y);
        // then ε = ½ (1 − Σ_L Σ_y h_L(y) A_L(y)) exactly (Σ D = 1).
        let mut a_stats = vec![0.0; 2 * k];
        for i in 0..n {
            let l = usize::from(data.row(i)[stump.feature] > stump.threshold);
            leaf[i] = l as u8;
            let d_i = &dist[i * k..(i + 1) * k];
            let a = &mut a_stats[l * k..(l + 1) * k];
            let mut w_i = 0.0;
            for (av, &d) in a.iter_mut().zip(d_i) {
                *av -= d;
                w_i += d;
            }
            a[y[i]] += w_i;
        }
        let gain: f64 = a_stats.iter().zip(&stump.h).map(|(a, h)| a * h).sum();
        let eps = (0.5 * (1.0 - gain)).max(0.0);
        if !eps.is_finite() {
            return Err(Error::Fit(format!(
                "non-finite pseudo-loss at round {}",
                model.alpha.len()
            )));
        }
        if eps >= 0.5 - 1e-12 {
            // No better than chance: further rounds would repeat it.
            break;
        }
        let eps_c = eps.max(MIN_PSEUDO_LOSS);
        let beta = eps_c / (1.0 - eps_c);
        let alpha = p.learning_rate * (1.0 / beta).ln();

        model.feature.push(stump.feature as u32);
        model.threshold.push(stump.threshold);
        model.alpha.push(alpha);
        model.plausibility.extend_from_slice(&stump.h);
        model.pseudo_loss.push(eps);

        if eps <= MIN_PSEUDO_LOSS {
            // Perfect on every mislabel pair: the update would leave D unchanged.
            break;
        }
        // D(i, y) *= β^(ν ½ (1 + h(i, y_i) − h(i, y))), then normalise; the
        // factor depends only on (leaf, y_i, y): a 2 x k x k table.
        for l in 0..2 {
            let h = &stump.h[l * k..(l + 1) * k];
            for c in 0..k {
                for yy in 0..k {
                    factor[(l * k + c) * k + yy] = (-alpha * 0.5 * (1.0 + h[c] - h[yy])).exp();
                }
            }
        }
        let mut total = 0.0;
        for i in 0..n {
            let f = &factor[(usize::from(leaf[i]) * k + y[i]) * k..][..k];
            for (d, &fv) in dist[i * k..(i + 1) * k].iter_mut().zip(f) {
                *d *= fv;
                total += *d;
            }
        }
        if !(total > 0.0 && total.is_finite()) {
            return Err(Error::Fit(format!(
                "mislabel distribution degenerate after round {}",
                model.alpha.len()
            )));
        }
        let inv = 1.0 / total;
        for d in &mut dist {
            *d *= inv;
        }
    }

    if model.alpha.is_empty() {
        return Err(Error::Fit(
            "no decision stump beats chance on this data (pseudo-loss >= 0.5 at round 0)".into(),
        ));
    }
    let sum: f64 = model.alpha.iter().sum();
    model.inv_alpha_sum = 1.0 / sum;
    Ok(model)
}

/// Reused buffers of the stump search.
struct StumpScratch {
    total: Vec<f64>,
    left: Vec<f64>,
}

impl StumpScratch {
    fn new(k: usize) -> Self {
        StumpScratch {
            total: vec![0.0; k],
            left: vec![0.0; k],
        }
    }
}

/// Score of a split (larger is better) from the left and total leaf statistics.
#[inline]
fn split_score(criterion: StumpCriterion, left: &[f64], total: &[f64]) -> f64 {
    match criterion {
        // Σ_L Σ_y max(0, A_L(y)) = 1 − 2ε.
        StumpCriterion::PseudoLoss => left
            .iter()
            .zip(total)
            .map(|(&l, &t)| l.max(0.0) + (t - l).max(0.0))
            .sum(),
        // Σ_y L_y² / W_L + Σ_y R_y² / W_R (maximising it minimises weighted Gini).
        StumpCriterion::Gini => {
            let (mut wl, mut wr, mut sl, mut sr) = (0.0, 0.0, 0.0, 0.0);
            for (&l, &t) in left.iter().zip(total) {
                let r = t - l;
                wl += l;
                wr += r;
                sl += l * l;
                sr += r * r;
            }
            let a = if wl > 0.0 { sl / wl } else { 0.0 };
            let b = if wr > 0.0 { sr / wr } else { 0.0 };
            a + b
        }
    }
}

/// Plausibilities of a leaf with statistic `a`.
fn leaf_plausibility(criterion: StumpCriterion, a: &[f64], out: &mut [f64]) {
    match criterion {
        StumpCriterion::PseudoLoss => {
            for (o, &v) in out.iter_mut().zip(a) {
                *o = if v > 0.0 { 1.0 } else { 0.0 };
            }
        }
        StumpCriterion::Gini => {
            let w: f64 = a.iter().sum();
            if w > 0.0 {
                for (o, &v) in out.iter_mut().zip(a) {
                    *o = v / w;
                }
            } else {
                out.fill(1.0 / a.len() as f64);
            }
        }
    }
}

/// The best stump over all features; the no-split stump (both leaves equal)
/// is the baseline every split must beat.
fn best_stump(
    criterion: StumpCriterion,
    sorted: &Presorted,
    contrib: &[f64],
    k: usize,
    s: &mut StumpScratch,
) -> Stump {
    let n = sorted.n_samples();
    s.total.fill(0.0);
    for c in contrib.chunks_exact(k) {
        for (t, &v) in s.total.iter_mut().zip(c) {
            *t += v;
        }
    }
    // Baseline: every sample left, right leaf empty.
    let mut best_score = split_score(criterion, &s.total, &s.total);
    let mut best: Option<(usize, usize)> = None; // (feature, last left position)
    for f in 0..sorted.n_features() {
        let order = sorted.order(f);
        let vals = sorted.values(f);
        s.left.fill(0.0);
        for pos in 0..n - 1 {
            let i = order[pos] as usize;
            for (l, &v) in s.left.iter_mut().zip(&contrib[i * k..(i + 1) * k]) {
                *l += v;
            }
            if vals[pos] < vals[pos + 1] {
                let sc = split_score(criterion, &s.left, &s.total);
                if sc > best_score * (1.0 + 1e-12) + 1e-300 {
                    best_score = sc;
                    best = Some((f, pos));
                }
            }
        }
    }
    let mut h = vec![0.0; 2 * k];
    match best {
        None => {
            leaf_plausibility(criterion, &s.total, &mut h[..k]);
            let (l, r) = h.split_at_mut(k);
            r.copy_from_slice(l);
            Stump {
                feature: 0,
                threshold: f64::MAX,
                h,
            }
        }
        Some((f, pos)) => {
            let order = sorted.order(f);
            let vals = sorted.values(f);
            s.left.fill(0.0);
            for &i in &order[..=pos] {
                let i = i as usize;
                for (l, &v) in s.left.iter_mut().zip(&contrib[i * k..(i + 1) * k]) {
                    *l += v;
                }
            }
            let right: Vec<f64> = s.total.iter().zip(&s.left).map(|(t, l)| t - l).collect();
            leaf_plausibility(criterion, &s.left, &mut h[..k]);
            leaf_plausibility(criterion, &right, &mut h[k..]);
            Stump {
                feature: f,
                threshold: split_threshold(vals[pos], vals[pos + 1]),
                h,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn set(x: Vec<f64>, d: usize, y: Vec<usize>, k: usize) -> TrainSet {
        let n = y.len();
        TrainSet::new(x, d, y, k, (0..n as u32).collect()).unwrap()
    }

    #[test]
    fn params_are_checked() {
        assert!(AdaBoostParams::default().n_rounds(0).check().is_err());
        assert!(AdaBoostParams::default()
            .learning_rate(0.0)
            .check()
            .is_err());
        assert!(AdaBoostParams::default()
            .learning_rate(1.5)
            .check()
            .is_err());
        assert!(AdaBoostParams::default()
            .learning_rate(f64::NAN)
            .check()
            .is_err());
        assert!(AdaBoostParams::default().check().is_ok());
    }

    #[test]
    fn first_stump_splits_at_the_class_boundary() {
        // 1-D, two classes: 0 below 2.5, 1 above.
        let data = set(
            vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
            1,
            vec![0, 0, 0, 1, 1, 1],
            2,
        );
        let m = AdaBoostParams::default()
            .n_rounds(5)
            .check()
            .unwrap()
            .fit(&data, &mut ChaCha8Rng::seed_from_u64(0))
            .unwrap();
        let (f, t, l, r) = m.stump(0);
        assert_eq!(f, 0);
        assert!((t - 2.5).abs() < 1e-12);
        assert_eq!(l, &[1.0, 0.0]);
        assert_eq!(r, &[0.0, 1.0]);
        // Perfect stump: boosting stops after it.
        assert_eq!(m.n_stumps(), 1);
        assert!(m.pseudo_losses()[0] <= MIN_PSEUDO_LOSS);
    }

    #[test]
    fn first_pseudo_loss_matches_the_definition() {
        // Overlapping 3-class data; first round has the uniform D.
        let x: Vec<f64> = (0..60)
            .map(|i| f64::from((i * 37) % 61) + f64::from(i % 3) * 9.0)
            .collect();
        let y: Vec<usize> = (0..60).map(|i| i % 3).collect();
        let data = set(x, 1, y.clone(), 3);
        for crit in [StumpCriterion::PseudoLoss, StumpCriterion::Gini] {
            let m = AdaBoostParams::default()
                .n_rounds(1)
                .criterion(crit)
                .check()
                .unwrap()
                .fit(&data, &mut ChaCha8Rng::seed_from_u64(0))
                .unwrap();
            let (f, t, l, r) = m.stump(0);
            let d = 1.0 / (60.0 * 2.0);
            let mut eps = 0.0;
            for i in 0..60 {
                let h = if data.row(i)[f] <= t { l } else { r };
                for c in 0..3 {
                    if c != y[i] {
                        eps += 0.5 * d * (1.0 - h[y[i]] + h[c]);
                    }
                }
            }
            assert!((m.pseudo_losses()[0] - eps).abs() < 1e-12, "{crit:?}");
            assert!(eps < 0.5);
        }
    }

    #[test]
    fn constant_features_are_an_error() {
        let data = set(vec![1.0; 4], 1, vec![0, 1, 0, 1], 2);
        let err = AdaBoostParams::default()
            .check()
            .unwrap()
            .fit(&data, &mut ChaCha8Rng::seed_from_u64(0))
            .unwrap_err();
        assert!(matches!(err, Error::Fit(_)), "{err}");
    }

    #[test]
    fn no_split_stump_learns_priors_and_serialises() {
        // Constant feature, imbalanced classes: the best stump is the prior.
        let data = set(vec![1.0; 4], 1, vec![0, 0, 0, 1], 2);
        let m = AdaBoostParams::default()
            .check()
            .unwrap()
            .fit(&data, &mut ChaCha8Rng::seed_from_u64(0))
            .unwrap();
        let (_, t, l, r) = m.stump(0);
        assert_eq!(t, f64::MAX);
        assert_eq!(l, &[1.0, 0.0]);
        assert_eq!(l, r);
        assert_eq!(m.predict(&[1.0]), 0);
        let back: AdaBoostModel =
            serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
        assert_eq!(back, m);
    }
}
