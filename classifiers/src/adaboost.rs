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
//!
//! For scoring, the stumps are compiled (at fit time and on load, not
//! serialised) into one step function per used feature: the feature's
//! sorted distinct thresholds and, per interval between them, the summed
//! `alpha_t h_t[leaf]` vector of that feature's stumps. A score is then one
//! binary search and `k` additions per used feature (3 after the
//! recognizer's LDA) instead of `k` multiply-adds per stump (200). Written
//! by hand: no crate compiles boosted stumps this way.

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

/// What a fit produces and a model file holds (the field names and order
/// are the model file format); [`AdaBoostModel`] adds the compiled step
/// functions, derived from it on construction and on load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct AdaBoostFit {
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

impl From<AdaBoostFit> for AdaBoostModel {
    fn from(fit: AdaBoostFit) -> Self {
        let compiled = Compiled::new(
            fit.n_classes,
            &fit.feature,
            &fit.threshold,
            &fit.alpha,
            &fit.plausibility,
        );
        AdaBoostModel { fit, compiled }
    }
}

impl From<AdaBoostModel> for AdaBoostFit {
    fn from(m: AdaBoostModel) -> Self {
        m.fit
    }
}

/// The stumps compiled into one step function per used feature (derived
/// from the stumps at fit time and on load, not serialised).
///
/// For used feature `j` (`feature[j]`), `thresholds[start[j]..start[j + 1]]`
/// are the distinct thresholds of its stumps, ascending; the number `b` of
/// them strictly below `x` selects row `start[j] + j + b` of `table`
/// (`k` values): `Σ alpha_t h_t[leaf_t(x)]` over that feature's stumps,
/// summed in boosting order. A stump sends `x` right when
/// `x > threshold`, i.e. when its threshold is among the `b` below `x`, so
/// the rows reproduce the stumps' boundaries exactly (`x` equal to a
/// threshold goes left; NaN is below no threshold and goes left, as in
/// the stumps).
#[derive(Debug, Clone, PartialEq, Default)]
struct Compiled {
    feature: Vec<u32>,
    start: Vec<u32>,
    thresholds: Vec<f64>,
    table: Vec<f64>,
}

impl Compiled {
    /// Compiles the stumps; empty when the shapes are inconsistent (then
    /// [`AdaBoostModel::validate`] fails).
    fn new(k: usize, feature: &[u32], threshold: &[f64], alpha: &[f64], h: &[f64]) -> Self {
        let t = alpha.len();
        if k == 0 || feature.len() != t || threshold.len() != t || h.len() != 2 * k * t {
            return Compiled::default();
        }
        let mut used: Vec<u32> = feature.to_vec();
        used.sort_unstable();
        used.dedup();
        let mut c = Compiled {
            start: vec![0],
            ..Compiled::default()
        };
        for &f in &used {
            let stumps: Vec<usize> = (0..t).filter(|&s| feature[s] == f).collect();
            let mut thr: Vec<f64> = stumps.iter().map(|&s| threshold[s]).collect();
            thr.sort_unstable_by(f64::total_cmp);
            // `==` merges -0 and +0 (`x > -0.0` iff `x > 0.0`); NaN stays
            // (rejected by validate).
            thr.dedup_by(|a, b| a == b);
            for b in 0..=thr.len() {
                let mut row = vec![0.0; k];
                for &s in &stumps {
                    // Right iff the stump's threshold is one of the b below x.
                    let right = b > 0 && threshold[s] <= thr[b - 1];
                    let leaf = &h[(2 * s + usize::from(right)) * k..][..k];
                    for (r, &v) in row.iter_mut().zip(leaf) {
                        *r += alpha[s] * v;
                    }
                }
                c.table.extend_from_slice(&row);
            }
            c.feature.push(f);
            c.thresholds.extend_from_slice(&thr);
            c.start.push(c.thresholds.len() as u32);
        }
        c
    }

    /// Whether the tables have the shape of `k` classes over features
    /// `< n_features`.
    fn is_consistent(&self, k: usize, n_features: usize) -> bool {
        let n = self.feature.len();
        n > 0
            && self.start.len() == n + 1
            && self.start[0] == 0
            && self.start.windows(2).all(|w| w[0] <= w[1])
            && self.start[n] as usize == self.thresholds.len()
            && self.table.len() == (self.thresholds.len() + n) * k
            && self.feature.iter().all(|&f| (f as usize) < n_features)
    }
}

/// Number of values of ascending `t` strictly below `x` (0 for NaN):
/// branchless binary search.
#[inline(always)]
fn count_below(t: &[f64], x: f64) -> usize {
    if t.is_empty() {
        return 0;
    }
    let mut base = 0;
    let mut size = t.len();
    while size > 1 {
        let half = size / 2;
        let mid = base + half;
        // `t[base] < x` holds or base == 0; the answer is in base..=base + size.
        base = if t[mid] < x { mid } else { base };
        size -= half;
    }
    base + usize::from(t[base] < x)
}

/// Fitted AdaBoost.M2: stumps as flat arrays.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "AdaBoostFit", into = "AdaBoostFit")]
pub struct AdaBoostModel {
    fit: AdaBoostFit,
    /// The stumps as per-feature step functions, for scoring.
    compiled: Compiled,
}

impl AdaBoostModel {
    /// Number of stumps kept.
    #[must_use]
    pub fn n_stumps(&self) -> usize {
        self.fit.alpha.len()
    }

    /// Pseudo-loss `ε_t` of each kept stump, in boosting order.
    #[must_use]
    pub fn pseudo_losses(&self) -> &[f64] {
        &self.fit.pseudo_loss
    }

    /// Vote weights `ν log(1/β_t)`, in boosting order.
    #[must_use]
    pub fn vote_weights(&self) -> &[f64] {
        &self.fit.alpha
    }

    /// Checks the consistency of a model read from a file (array lengths,
    /// features in range, finite positive vote weights), so that
    /// [`Classifier::scores`] cannot panic.
    pub fn validate(&self) -> Result<()> {
        let t = self.fit.alpha.len();
        let k = self.fit.n_classes;
        let bad = |m: String| Err(Error::InvalidData(format!("AdaBoost model: {m}")));
        if !(2..=64).contains(&k) || self.fit.n_features == 0 || t == 0 {
            return bad(format!(
                "{k} classes, {} features, {t} stumps (expected 2..=64, >= 1, >= 1)",
                self.fit.n_features
            ));
        }
        if self.fit.feature.len() != t
            || self.fit.threshold.len() != t
            || self.fit.pseudo_loss.len() != t
            || self.fit.plausibility.len() != 2 * k * t
        {
            return bad(format!(
                "array lengths {} features, {} thresholds, {} losses, {} plausibilities \
                 for {t} stumps x {k} classes",
                self.fit.feature.len(),
                self.fit.threshold.len(),
                self.fit.pseudo_loss.len(),
                self.fit.plausibility.len()
            ));
        }
        if let Some(f) = self
            .fit
            .feature
            .iter()
            .find(|&&f| f as usize >= self.fit.n_features)
        {
            return bad(format!(
                "stump feature {f} out of 0..{}",
                self.fit.n_features
            ));
        }
        if self.fit.threshold.iter().any(|v| v.is_nan())
            || self.fit.plausibility.iter().any(|v| !v.is_finite())
            || self.fit.alpha.iter().any(|a| !(a.is_finite() && *a > 0.0))
            || !(self.fit.inv_alpha_sum.is_finite() && self.fit.inv_alpha_sum > 0.0)
        {
            return bad("NaN threshold or non-finite plausibility / vote weight".into());
        }
        if !self.compiled.is_consistent(k, self.fit.n_features) {
            return bad("compiled step functions inconsistent with the stumps".into());
        }
        Ok(())
    }

    /// Stump `t`: `(feature, threshold, left plausibilities, right plausibilities)`.
    #[must_use]
    pub fn stump(&self, t: usize) -> (usize, f64, &[f64], &[f64]) {
        let k = self.fit.n_classes;
        let p = &self.fit.plausibility[t * 2 * k..(t + 1) * 2 * k];
        (
            self.fit.feature[t] as usize,
            self.fit.threshold[t],
            &p[..k],
            &p[k..],
        )
    }
}

impl Classifier for AdaBoostModel {
    fn n_classes(&self) -> usize {
        self.fit.n_classes
    }

    fn n_features(&self) -> usize {
        self.fit.n_features
    }

    /// `Σ_f table_f[bin_f(x_f)] / Σ_t alpha_t` over the compiled step
    /// functions: one binary search and `k` additions per used feature
    /// instead of `k` multiply-adds per stump. Equal to the stump-by-stump
    /// sum up to rounding (the terms are grouped per feature).
    fn scores(&self, x: &[f64], out: &mut [f64]) {
        debug_assert_eq!(out.len(), self.fit.n_classes);
        debug_assert_eq!(x.len(), self.fit.n_features);
        match self.fit.n_classes {
            2 => self.compiled_scores::<2>(x, out),
            3 => self.compiled_scores::<3>(x, out),
            4 => self.compiled_scores::<4>(x, out),
            5 => self.compiled_scores::<5>(x, out),
            6 => self.compiled_scores::<6>(x, out),
            _ => self.compiled_scores_dyn(x, out),
        }
    }
}

impl AdaBoostModel {
    /// [`Classifier::scores`] for exactly `K` classes (accumulator on the
    /// stack, loops unrolled).
    #[inline]
    fn compiled_scores<const K: usize>(&self, x: &[f64], out: &mut [f64]) {
        let c = &self.compiled;
        let mut acc = [0.0f64; K];
        for (j, (&f, w)) in c.feature.iter().zip(c.start.windows(2)).enumerate() {
            let (lo, hi) = (w[0] as usize, w[1] as usize);
            let b = count_below(&c.thresholds[lo..hi], x[f as usize]);
            let row: &[f64; K] = c.table[(lo + j + b) * K..][..K]
                .try_into()
                .expect("row of K values");
            for (a, &v) in acc.iter_mut().zip(row) {
                *a += v;
            }
        }
        for (o, a) in out[..K].iter_mut().zip(acc) {
            *o = a * self.fit.inv_alpha_sum;
        }
    }

    /// [`Classifier::scores`] for any number of classes.
    fn compiled_scores_dyn(&self, x: &[f64], out: &mut [f64]) {
        let k = self.fit.n_classes;
        let c = &self.compiled;
        out.fill(0.0);
        for (j, (&f, w)) in c.feature.iter().zip(c.start.windows(2)).enumerate() {
            let (lo, hi) = (w[0] as usize, w[1] as usize);
            let b = count_below(&c.thresholds[lo..hi], x[f as usize]);
            for (o, &v) in out.iter_mut().zip(&c.table[(lo + j + b) * k..][..k]) {
                *o += v;
            }
        }
        for o in out.iter_mut() {
            *o *= self.fit.inv_alpha_sum;
        }
    }

    /// The scores summed stump by stump in boosting order (the definition;
    /// the reference the compiled scorer is tested against).
    #[cfg(test)]
    fn reference_scores(&self, x: &[f64], out: &mut [f64]) {
        let k = self.fit.n_classes;
        out.fill(0.0);
        for t in 0..self.fit.alpha.len() {
            let leaf = usize::from(x[self.fit.feature[t] as usize] > self.fit.threshold[t]);
            let base = (2 * t + leaf) * k;
            let a = self.fit.alpha[t];
            for (o, &h) in out.iter_mut().zip(&self.fit.plausibility[base..base + k]) {
                *o += a * h;
            }
        }
        for o in out.iter_mut() {
            *o *= self.fit.inv_alpha_sum;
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

    let mut fit = AdaBoostFit {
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
                fit.alpha.len()
            )));
        }
        if eps >= 0.5 - 1e-12 {
            // No better than chance: further rounds would repeat it.
            break;
        }
        let eps_c = eps.max(MIN_PSEUDO_LOSS);
        let beta = eps_c / (1.0 - eps_c);
        let alpha = p.learning_rate * (1.0 / beta).ln();

        fit.feature.push(stump.feature as u32);
        fit.threshold.push(stump.threshold);
        fit.alpha.push(alpha);
        fit.plausibility.extend_from_slice(&stump.h);
        fit.pseudo_loss.push(eps);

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
                fit.alpha.len()
            )));
        }
        let inv = 1.0 / total;
        for d in &mut dist {
            *d *= inv;
        }
    }

    if fit.alpha.is_empty() {
        return Err(Error::Fit(
            "no decision stump beats chance on this data (pseudo-loss >= 0.5 at round 0)".into(),
        ));
    }
    let sum: f64 = fit.alpha.iter().sum();
    fit.inv_alpha_sum = 1.0 / sum;
    Ok(AdaBoostModel::from(fit))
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

    /// Stump-by-stump reference vs compiled scores on `x`: relative 1e-12
    /// and the same argmax.
    fn assert_matches_reference(m: &AdaBoostModel, x: &[f64]) {
        let k = m.n_classes();
        let (mut a, mut b) = (vec![0.0; k], vec![0.0; k]);
        m.scores(x, &mut a);
        m.reference_scores(x, &mut b);
        for (&u, &v) in a.iter().zip(&b) {
            assert!(
                (u - v).abs() <= 1e-12 * v.abs().max(u.abs()),
                "x {x:?}: compiled {a:?} reference {b:?}"
            );
        }
        assert_eq!(
            crate::model::argmax(&a),
            crate::model::argmax(&b),
            "x {x:?}: {a:?} vs {b:?}"
        );
    }

    /// Inputs for `m`: random rows, plus every threshold exactly, one ulp
    /// either side, ±0, ±inf and NaN in each feature.
    fn probe_inputs(m: &AdaBoostModel, rng: &mut ChaCha8Rng) -> Vec<Vec<f64>> {
        use rand::Rng;
        let d = m.n_features();
        let mut out = Vec::new();
        let thr: Vec<f64> = (0..m.n_stumps()).map(|t| m.stump(t).1).collect();
        for _ in 0..300 {
            out.push((0..d).map(|_| rng.random_range(-4.0..4.0)).collect());
        }
        let special = [
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MAX,
        ];
        for &t in thr.iter().chain(&special) {
            for v in [t, t.next_up(), t.next_down()] {
                for f in 0..d {
                    let mut x: Vec<f64> = (0..d).map(|_| rng.random_range(-4.0..4.0)).collect();
                    x[f] = v;
                    out.push(x.clone());
                    // The other features at a random threshold too.
                    for (g, xg) in x.iter_mut().enumerate() {
                        if g != f {
                            *xg = thr[rng.random_range(0..thr.len())];
                        }
                    }
                    out.push(x);
                }
            }
        }
        out
    }

    /// `n` rows of `d` features, `k` overlapping classes; integer-rounded
    /// values so that many rows sit exactly on shared thresholds' neighbours.
    fn cloud_set(n: usize, d: usize, k: usize, coarse: bool, seed: u64) -> TrainSet {
        use rand::Rng;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut x = Vec::with_capacity(n * d);
        let mut y = Vec::with_capacity(n);
        for i in 0..n {
            let c = i % k;
            for j in 0..d {
                let centre = ((c * (j + 1)) % k) as f64;
                let v: f64 = centre + rng.random_range(-1.5..1.5);
                x.push(if coarse { (v * 4.0).round() / 4.0 } else { v });
            }
            y.push(c);
        }
        set(x, d, y, k)
    }

    #[test]
    fn compiled_scores_equal_the_stumpwise_reference() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for (n, d, k, coarse) in [
            (600, 3, 4, false),
            (600, 3, 4, true),
            (400, 2, 2, true),
            (500, 4, 3, false),
            (700, 3, 7, true),
        ] {
            let data = cloud_set(n, d, k, coarse, n as u64 + k as u64);
            for crit in [StumpCriterion::PseudoLoss, StumpCriterion::Gini] {
                let m = AdaBoostParams::default()
                    .criterion(crit)
                    .check()
                    .unwrap()
                    .fit(&data, &mut ChaCha8Rng::seed_from_u64(0))
                    .unwrap();
                for i in 0..data.len() {
                    assert_matches_reference(&m, data.row(i));
                }
                for x in probe_inputs(&m, &mut rng) {
                    assert_matches_reference(&m, &x);
                }
            }
        }
    }

    #[test]
    fn no_split_stump_sends_only_plus_infinity_right() {
        // Threshold f64::MAX on feature 0: x > MAX only for +inf.
        let data = set(vec![1.0; 4], 1, vec![0, 0, 0, 1], 2);
        let mut m = AdaBoostParams::default()
            .check()
            .unwrap()
            .fit(&data, &mut ChaCha8Rng::seed_from_u64(0))
            .unwrap();
        // Give the right leaf other plausibilities so the side shows.
        m.fit.plausibility = vec![1.0, 0.0, 0.0, 1.0];
        m.compiled = Compiled::new(
            2,
            &m.fit.feature,
            &m.fit.threshold,
            &m.fit.alpha,
            &m.fit.plausibility,
        );
        for (v, class) in [
            (f64::MAX, 0),
            (f64::INFINITY, 1),
            (f64::NAN, 0),
            (f64::NEG_INFINITY, 0),
        ] {
            assert_eq!(m.predict(&[v]), class, "{v}");
            assert_matches_reference(&m, &[v]);
        }
    }

    #[test]
    fn count_below_is_a_strict_lower_bound() {
        let t = [-3.0, -1.0, 0.0, 0.5, 2.0, 7.0, f64::MAX];
        for n in 0..=t.len() {
            let t = &t[..n];
            for x in [
                -5.0,
                -3.0,
                -2.0,
                -0.0,
                0.0,
                0.25,
                0.5,
                7.0,
                8.0,
                f64::MAX,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NAN,
            ] {
                assert_eq!(
                    count_below(t, x),
                    t.iter().filter(|&&v| v < x).count(),
                    "{t:?} {x}"
                );
            }
        }
    }

    #[test]
    fn old_model_files_load_and_write_back_unchanged() {
        // The model file format from before the compiled step functions:
        // two stumps on feature 1, one on feature 0, one tie at 0.5.
        let json = concat!(
            r#"{"n_classes":2,"n_features":2,"feature":[1,0,1],"#,
            r#""threshold":[0.5,-1.0,0.5],"alpha":[2.0,1.0,0.5],"#,
            r#""plausibility":[1.0,0.0,0.0,1.0,0.0,1.0,1.0,0.0,0.25,0.75,0.5,0.5],"#,
            r#""pseudo_loss":[0.1,0.2,0.3],"inv_alpha_sum":0.2857142857142857}"#
        );
        let m: AdaBoostModel = serde_json::from_str(json).unwrap();
        m.validate().unwrap();
        assert_eq!(serde_json::to_string(&m).unwrap(), json);
        // Feature 1 has one distinct threshold (two intervals), feature 0 one.
        assert_eq!(m.compiled.feature, vec![0, 1]);
        assert_eq!(m.compiled.thresholds, vec![-1.0, 0.5]);
        for x in [
            [-2.0, 0.5],
            [-1.0, 0.6],
            [0.0, 0.5],
            [0.0, -7.0],
            [f64::NAN, 1.0],
        ] {
            assert_matches_reference(&m, &x);
        }
        let mut s = [0.0; 2];
        m.scores(&[-1.0, 0.5], &mut s);
        // Left everywhere: 2 (1, 0) + 1 (0, 1) + 0.5 (0.25, 0.75), / 3.5.
        assert!((s[0] - 2.125 / 3.5).abs() < 1e-15 && (s[1] - 1.375 / 3.5).abs() < 1e-15);
        let back: AdaBoostModel =
            serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn validate_rejects_missing_step_functions() {
        let data = cloud_set(200, 2, 3, false, 1);
        let mut m = AdaBoostParams::default()
            .n_rounds(10)
            .check()
            .unwrap()
            .fit(&data, &mut ChaCha8Rng::seed_from_u64(0))
            .unwrap();
        m.validate().unwrap();
        m.compiled = Compiled::default();
        assert!(m.validate().is_err());
        // Inconsistent stump arrays compile to nothing instead of panicking.
        assert_eq!(
            Compiled::new(
                3,
                &m.fit.feature[1..],
                &m.fit.threshold,
                &m.fit.alpha,
                &m.fit.plausibility
            ),
            Compiled::default()
        );
    }
}
