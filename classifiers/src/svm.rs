//! Gaussian-kernel SVM, multiclass by one-vs-all ECOC with loss-based
//! decoding (paper section 3.2.1).
//!
//! Each class `k` gets a binary learner trained with class `k` as `+1` and
//! all others as `−1` (the one-vs-all code matrix `M = 2I − 1`). A window is
//! scored by every learner, `s_l(x) = Σ α_i y_i K(x_i, x) − ρ_l` with
//! `K(a, b) = exp(−‖a − b‖² / scale²)` (MATLAB's `KernelScale`), and the
//! class with the smallest aggregated binary loss
//! `L_k = Σ_l |M_kl| g(M_kl, s_l) / Σ_l |M_kl|` wins (MATLAB `fitcecoc`'s
//! loss-weighted decoding; default `g` is the hinge loss
//! `max(0, 1 − y s) / 2`). [`SvmModel::scores`] returns `−L_k`.
//!
//! The binary learners are solved by our own SMO ([`smo`]: libsvm's
//! algorithm, second-order working-set selection, LRU kernel cache,
//! shrinking). linfa-svm was measured keeping the whole kernel matrix
//! (~1.3 GB at 13,000 windows) and taking 7–70 s per binary fit, too slow
//! for cross-validated tuning. The learners run in parallel with rayon; each
//! is a deterministic function of its inputs, so the result does not depend
//! on the thread count.
//!
//! Offline scoring ([`Classifier::scores_rows`]) takes four rows per pass
//! over the packed support vectors, with the same operations per row in
//! the same order as [`Classifier::scores`] (the same bits): 1.5x faster
//! on 192 features (`svm/score` benches; see
//! `SvmModel::learner_scores_rows`). `reproduce` classifies every sample
//! of every test trial this way; before, that scoring was a fifth of a
//! full run's CPU time and four fifths of the SVM cell on unreduced
//! features.
//!
//! Kernel scale and box constraint are chosen by grouped 5-fold
//! cross-validation (windows of one interaction stay in one fold) with the
//! Bayesian optimiser of [`crate::bayesopt`] or a small grid.

mod cache;
mod smo;

use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bayesopt::{self, Dim, OnEval};
use crate::cv::grouped_stratified_kfold;
use crate::{Classifier, Error, Result, TrainSet};

/// Largest number of classes the allocation-free scorer supports.
pub const MAX_CLASSES: usize = 64;

/// Binary loss `g(y, s)` of ECOC decoding (MATLAB `fitcecoc` names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BinaryLoss {
    /// `max(0, 1 − y s) / 2` (MATLAB's default for SVM learners).
    #[default]
    Hinge,
    /// `(1 − y s) / 2`.
    Linear,
    /// `exp(−y s) / 2`.
    Exponential,
    /// `max(0, 1 − y s)² / 2` (quadratic hinge).
    Quadratic,
}

impl BinaryLoss {
    /// The loss of score `s` against code `y ∈ {−1, +1}`.
    #[must_use]
    pub fn eval(self, y: f64, s: f64) -> f64 {
        let m = y * s;
        match self {
            BinaryLoss::Hinge => (1.0 - m).max(0.0) / 2.0,
            BinaryLoss::Linear => (1.0 - m) / 2.0,
            BinaryLoss::Exponential => (-m).exp() / 2.0,
            BinaryLoss::Quadratic => {
                let h = (1.0 - m).max(0.0);
                h * h / 2.0
            }
        }
    }
}

/// Loss-weighted ECOC decoding: writes `−L_k` for each class into `out`.
///
/// `code` is the `n_classes × n_learners` code matrix, row-major, entries in
/// `{−1, 0, +1}`; `scores` the learner scores. The decoded class is the
/// arg-max of `out` (the smallest aggregated loss).
pub fn ecoc_decode(code: &[i8], scores: &[f64], loss: BinaryLoss, out: &mut [f64]) {
    let nl = scores.len();
    debug_assert_eq!(code.len(), out.len() * nl);
    for (k, o) in out.iter_mut().enumerate() {
        let row = &code[k * nl..(k + 1) * nl];
        let mut num = 0.0;
        let mut den = 0.0;
        for (&m, &s) in row.iter().zip(scores) {
            if m != 0 {
                let m = f64::from(m);
                num += loss.eval(m, s);
                den += 1.0;
            }
        }
        *o = if den > 0.0 {
            -num / den
        } else {
            f64::NEG_INFINITY
        };
    }
}

/// The Gaussian kernel's scale.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KernelScale {
    /// `sqrt(n_features · mean feature variance)` (scikit-learn's
    /// `gamma = "scale"`; 1 per feature on standardised data).
    Auto,
    /// A fixed scale `s` in `exp(−‖a − b‖² / s²)`.
    Fixed(f64),
    /// A factor times the automatic scale of the training data: a tuned
    /// scale that carries over to data of another dimension or spread.
    Relative(f64),
}

/// How the kernel scale and box constraint are tuned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SvmTuning {
    /// Use `kernel_scale` and `box_constraint` as given.
    None,
    /// Bayesian optimisation of `(log scale, log C)` over the box
    /// `scale ∈ auto·[scale_lo, scale_hi]`, `C ∈ [c_lo, c_hi]`.
    Bayes {
        /// Number of cross-validated evaluations.
        n_evals: usize,
        /// Lower kernel-scale factor relative to the automatic scale.
        scale_lo: f64,
        /// Upper kernel-scale factor relative to the automatic scale.
        scale_hi: f64,
        /// Lower box constraint.
        c_lo: f64,
        /// Upper box constraint.
        c_hi: f64,
    },
    /// Every `(scale factor, C)` pair of the grid.
    Grid {
        /// Kernel-scale factors relative to the automatic scale.
        scales: Vec<f64>,
        /// Box constraints.
        cs: Vec<f64>,
    },
}

/// Hyper-parameters of the SVM-ECOC (paper section 3.2.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SvmParams {
    /// Kernel scale when not tuned (and the reference of the tuning box).
    pub kernel_scale: KernelScale,
    /// Box constraint `C` when not tuned (MATLAB default 1).
    pub box_constraint: f64,
    /// Decoding loss (hinge, MATLAB's default for SVMs).
    pub loss: BinaryLoss,
    /// Tuning of scale and `C` (default: Bayesian optimisation, 12
    /// evaluations of grouped 5-fold cross-validated `1 − macro-F1`).
    pub tuning: SvmTuning,
    /// Number of folds of the tuning cross-validation (paper: 5).
    pub folds: usize,
    /// SMO stopping tolerance (libsvm's default 1e-3).
    pub tol: f64,
    /// SMO shrinking heuristic.
    pub shrinking: bool,
    /// Kernel cache of all binary learners together, MiB.
    pub cache_mib: usize,
    /// SMO iteration cap per binary learner.
    pub max_iter: usize,
}

impl Default for SvmParams {
    fn default() -> Self {
        SvmParams {
            kernel_scale: KernelScale::Auto,
            box_constraint: 1.0,
            loss: BinaryLoss::Hinge,
            tuning: SvmTuning::Bayes {
                n_evals: 12,
                scale_lo: 0.1,
                scale_hi: 10.0,
                c_lo: 0.1,
                c_hi: 100.0,
            },
            folds: 5,
            tol: 1e-3,
            shrinking: true,
            cache_mib: 256,
            max_iter: 10_000_000,
        }
    }
}

impl SvmParams {
    /// Fixed scale and `C`, no tuning.
    #[must_use]
    pub fn fixed(kernel_scale: KernelScale, box_constraint: f64) -> Self {
        SvmParams {
            kernel_scale,
            box_constraint,
            tuning: SvmTuning::None,
            ..SvmParams::default()
        }
    }

    /// Sets the tuning.
    #[must_use]
    pub fn tuning(mut self, tuning: SvmTuning) -> Self {
        self.tuning = tuning;
        self
    }

    /// Sets the decoding loss.
    #[must_use]
    pub fn loss(mut self, loss: BinaryLoss) -> Self {
        self.loss = loss;
        self
    }

    /// Sets the SMO tolerance.
    #[must_use]
    pub fn tol(mut self, tol: f64) -> Self {
        self.tol = tol;
        self
    }

    /// Validates the parameters.
    pub fn check(&self) -> Result<SvmValidParams> {
        let pos = |name: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::InvalidParam {
                    name,
                    message: format!("must be finite and > 0, got {v}"),
                })
            }
        };
        if let KernelScale::Fixed(s) | KernelScale::Relative(s) = self.kernel_scale {
            pos("kernel_scale", s)?;
        }
        pos("box_constraint", self.box_constraint)?;
        pos("tol", self.tol)?;
        if self.max_iter == 0 {
            return Err(Error::InvalidParam {
                name: "max_iter",
                message: "must be ≥ 1".into(),
            });
        }
        match &self.tuning {
            SvmTuning::None => {}
            SvmTuning::Bayes {
                n_evals,
                scale_lo,
                scale_hi,
                c_lo,
                c_hi,
            } => {
                if *n_evals == 0 {
                    return Err(Error::InvalidParam {
                        name: "tuning.n_evals",
                        message: "must be ≥ 1".into(),
                    });
                }
                for (n, v) in [
                    ("tuning.scale_lo", *scale_lo),
                    ("tuning.scale_hi", *scale_hi),
                    ("tuning.c_lo", *c_lo),
                    ("tuning.c_hi", *c_hi),
                ] {
                    pos(n, v)?;
                }
                if scale_lo >= scale_hi || c_lo >= c_hi {
                    return Err(Error::InvalidParam {
                        name: "tuning",
                        message: "lower bounds must be below upper bounds".into(),
                    });
                }
            }
            SvmTuning::Grid { scales, cs } => {
                if scales.is_empty() || cs.is_empty() {
                    return Err(Error::InvalidParam {
                        name: "tuning",
                        message: "grid needs at least one scale and one C".into(),
                    });
                }
                for &v in scales {
                    pos("tuning.scales", v)?;
                }
                for &v in cs {
                    pos("tuning.cs", v)?;
                }
            }
        }
        if !matches!(self.tuning, SvmTuning::None) {
            crate::cv::check_tuning_folds(self.folds)?;
        }
        Ok(SvmValidParams(self.clone()))
    }
}

/// Validated [`SvmParams`], ready to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct SvmValidParams(SvmParams);

impl SvmValidParams {
    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &SvmParams {
        &self.0
    }

    /// Tunes (if asked) and fits the SVM-ECOC. The RNG drives only the
    /// tuning (fold assignment, optimiser); the SMO itself is deterministic.
    pub fn fit(&self, data: &TrainSet, rng: &mut ChaCha8Rng) -> Result<SvmModel> {
        let choice = self.tune(data, rng, &|_, _| {})?;
        self.fit_chosen(data, &choice)
    }

    /// Fits with the hyper-parameters of `choice` (no search).
    pub fn fit_chosen(&self, data: &TrainSet, choice: &SvmChoice) -> Result<SvmModel> {
        fit_ecoc(data, choice.scale, choice.box_constraint, &self.0)
    }

    /// The kernel scale and `C` that [`SvmValidParams::fit`] fits with: the
    /// tuning's choice, or the untuned values when tuning is off. Runs the
    /// cross-validated search only, not the final fit.
    /// `on_eval` is told of each cross-validated evaluation (progress; it
    /// does not change the choice).
    pub fn tune(
        &self,
        data: &TrainSet,
        rng: &mut ChaCha8Rng,
        on_eval: OnEval<'_>,
    ) -> Result<SvmChoice> {
        data.validate_classes("SVM-ECOC", MAX_CLASSES)?;
        let p = &self.0;
        let auto = auto_scale(data);
        let base = match p.kernel_scale {
            KernelScale::Auto => auto,
            KernelScale::Fixed(s) => s,
            KernelScale::Relative(f) => f * auto,
        };
        let (scale, c) = match &p.tuning {
            SvmTuning::None => (base, p.box_constraint),
            SvmTuning::Grid { scales, cs } => {
                let folds = grouped_stratified_kfold(&data.groups, &data.y, p.folds, rng)?;
                let mut best = (f64::INFINITY, base, p.box_constraint);
                let total = scales.len() * cs.len();
                let mut done = 0;
                for &sf in scales {
                    for &c in cs {
                        let err =
                            bayesopt::cv_loss(data, &folds, |t| fit_ecoc(t, base * sf, c, p))?;
                        done += 1;
                        on_eval(done, total);
                        if err < best.0 {
                            best = (err, base * sf, c);
                        }
                    }
                }
                (best.1, best.2)
            }
            SvmTuning::Bayes {
                n_evals,
                scale_lo,
                scale_hi,
                c_lo,
                c_hi,
            } => {
                let folds = grouped_stratified_kfold(&data.groups, &data.y, p.folds, rng)?;
                let space = [
                    Dim::log(base * scale_lo, base * scale_hi),
                    Dim::log(*c_lo, *c_hi),
                ];
                // The untuned model (scale `base`, C = box_constraint) is a
                // candidate: tuning never returns worse than it.
                let res = bayesopt::minimize_from_default(
                    *n_evals,
                    &space,
                    &[base, p.box_constraint],
                    |v| bayesopt::cv_loss(data, &folds, |t| fit_ecoc(t, v[0], v[1], p)),
                    on_eval,
                    rng,
                )?;
                (res.best_x[0], res.best_x[1])
            }
        };
        Ok(SvmChoice {
            scale,
            box_constraint: c,
            auto_scale: auto,
            kept_default: scale == base && c == p.box_constraint,
        })
    }
}

/// The hyper-parameters an SVM is fitted with ([`SvmValidParams::tune`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SvmChoice {
    /// Kernel scale.
    pub scale: f64,
    /// Box constraint `C`.
    pub box_constraint: f64,
    /// The automatic kernel scale of the data ([`auto_scale`]).
    pub auto_scale: f64,
    /// The untuned values (the parameters' own kernel scale and `C`) were
    /// kept: no candidate scored better in cross-validation, or no tuning.
    pub kept_default: bool,
}

/// The automatic kernel scale of `data` ([`KernelScale::Auto`]):
/// `sqrt(n_features · mean column variance)`, 1 for constant data.
#[must_use]
pub fn auto_scale(data: &TrainSet) -> f64 {
    let d = data.n_features;
    let n = data.len() as f64;
    let mut var_sum = 0.0;
    for j in 0..d {
        let mean = (0..data.len()).map(|i| data.x[i * d + j]).sum::<f64>() / n;
        var_sum += (0..data.len())
            .map(|i| (data.x[i * d + j] - mean).powi(2))
            .sum::<f64>()
            / n;
    }
    let s = var_sum.sqrt();
    if s > 0.0 && s.is_finite() {
        s
    } else {
        1.0
    }
}

/// One binary learner before packing: its dual coefficients `α_i y_i` by
/// training row and its offset.
struct Binary {
    coef: Vec<f64>,
    rho: f64,
}

fn fit_ecoc(data: &TrainSet, scale: f64, c: f64, p: &SvmParams) -> Result<SvmModel> {
    let k = data.n_classes;
    let d = data.n_features;
    let gamma = 1.0 / (scale * scale);
    let cache_bytes = (p.cache_mib << 20) / k.clamp(1, rayon::current_num_threads().max(1));
    let settings = smo::SmoSettings {
        c_pos: c,
        c_neg: c,
        eps: p.tol,
        shrinking: p.shrinking,
        cache_bytes,
        max_iter: p.max_iter,
    };
    let learners: Vec<Binary> = (0..k)
        .into_par_iter()
        .map(|class| {
            let y: Vec<f64> = data
                .y
                .iter()
                .map(|&c| if c == class { 1.0 } else { -1.0 })
                .collect();
            let n_pos = y.iter().filter(|&&v| v > 0.0).count();
            if n_pos == 0 || n_pos == y.len() {
                // A class absent (or alone) in this training set: constant
                // learner at the margin.
                let s = if n_pos == 0 { -1.0 } else { 1.0 };
                return Binary {
                    coef: vec![0.0; y.len()],
                    rho: -s,
                };
            }
            let sol = smo::solve_rbf(&data.x, d, &y, gamma, &settings);
            Binary {
                coef: sol.alpha.iter().zip(&y).map(|(a, y)| a * y).collect(),
                rho: sol.rho,
            }
        })
        .collect();
    // Union of support vectors, coefficients flat (row = SV, column = learner).
    let mut sv = Vec::new();
    let mut coef = Vec::new();
    for i in 0..data.len() {
        if learners.iter().any(|b| b.coef[i] != 0.0) {
            sv.extend_from_slice(data.row(i));
            coef.extend(learners.iter().map(|b| b.coef[i]));
        }
    }
    let mut code = vec![-1i8; k * k];
    for i in 0..k {
        code[i * k + i] = 1;
    }
    Ok(SvmModel::from(SvmFit {
        n_classes: k,
        n_features: d,
        kernel_scale: scale,
        box_constraint: c,
        gamma,
        loss: p.loss,
        sv,
        coef,
        rho: learners.iter().map(|b| b.rho).collect(),
        code,
    }))
}

/// Support vectors per block of the packed scoring layout (16: four
/// independent AVX2 `exp` chains per block).
const BLOCK: usize = 16;

/// Rows scored together by [`Classifier::scores_rows`]: a block of 16
/// support vectors of 192 features (24 KiB) and four rows (6 KiB) fit the
/// L1 cache together, and four rows x 8 lanes keep 8 accumulators in AVX2
/// registers (6 rows spilled and were slower).
const ROWS: usize = 4;

/// Lanes of a block whose distances [`SvmModel::kernel_sums_rows`] sums at
/// once for all [`ROWS`] rows.
const HALF: usize = 8;

/// The support vectors and coefficients re-laid for scoring: blocks of
/// [`BLOCK`] support vectors, within a block feature-major
/// (`d × BLOCK`, one feature of the block contiguous) and
/// learner-major (`n_learners × BLOCK`), so that the distance, the `exp`
/// and the coefficient sums all run as vector loops over the block with one kernel
/// evaluation per support vector shared by every learner. The last block is
/// padded with zero vectors of coefficient 0. Derived from `sv` and `coef`
/// (not serialised).
#[derive(Debug, Clone, PartialEq, Default)]
struct Packed {
    sv: Vec<f64>,
    coef: Vec<f64>,
}

impl Packed {
    /// Packs row-major `sv` (`d` columns) and `coef` (`nl` columns); empty
    /// when the shapes are inconsistent (then [`SvmModel::validate`] fails).
    fn new(sv: &[f64], coef: &[f64], d: usize, nl: usize) -> Self {
        if d == 0 || nl == 0 || !sv.len().is_multiple_of(d) || coef.len() != sv.len() / d * nl {
            return Packed::default();
        }
        let n = sv.len() / d;
        let nb = n.div_ceil(BLOCK);
        let mut psv = vec![0.0; nb * d * BLOCK];
        let mut pcoef = vec![0.0; nb * nl * BLOCK];
        for i in 0..n {
            let (b, lane) = (i / BLOCK, i % BLOCK);
            for j in 0..d {
                psv[(b * d + j) * BLOCK + lane] = sv[i * d + j];
            }
            for l in 0..nl {
                pcoef[(b * nl + l) * BLOCK + lane] = coef[i * nl + l];
            }
        }
        Packed {
            sv: psv,
            coef: pcoef,
        }
    }
}

/// What a fit produces and a model file holds (the field names and order
/// are the model file format); [`SvmModel`] adds the packed scoring layout,
/// derived from it on construction and on load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct SvmFit {
    n_classes: usize,
    n_features: usize,
    kernel_scale: f64,
    box_constraint: f64,
    gamma: f64,
    loss: BinaryLoss,
    /// Support vectors (union over learners), row-major `n_sv × n_features`.
    sv: Vec<f64>,
    /// `α_i y_i` per support vector and learner, row-major `n_sv × n_learners`.
    coef: Vec<f64>,
    /// Offsets `ρ_l`.
    rho: Vec<f64>,
    /// Code matrix, row-major `n_classes × n_learners`.
    code: Vec<i8>,
}

/// Fitted SVM-ECOC: support vectors and coefficients stored flat.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "SvmFit", into = "SvmFit")]
pub struct SvmModel {
    fit: SvmFit,
    /// `fit.sv` and `fit.coef` in the scoring layout.
    packed: Packed,
}

impl From<SvmFit> for SvmModel {
    fn from(fit: SvmFit) -> Self {
        let packed = Packed::new(&fit.sv, &fit.coef, fit.n_features, fit.rho.len());
        SvmModel { fit, packed }
    }
}

impl From<SvmModel> for SvmFit {
    fn from(m: SvmModel) -> Self {
        m.fit
    }
}

impl SvmModel {
    /// Kernel scale used (tuned or given).
    #[must_use]
    pub fn kernel_scale(&self) -> f64 {
        self.fit.kernel_scale
    }

    /// Box constraint used (tuned or given).
    #[must_use]
    pub fn box_constraint(&self) -> f64 {
        self.fit.box_constraint
    }

    /// Number of distinct support vectors over all learners.
    #[must_use]
    pub fn n_support(&self) -> usize {
        self.fit.sv.len() / self.fit.n_features.max(1)
    }

    /// Number of binary learners.
    #[must_use]
    pub fn n_learners(&self) -> usize {
        self.fit.rho.len()
    }

    /// Writes the raw learner scores `s_l(x)` into `out` (`n_learners` long).
    ///
    /// One kernel value per support vector of the union, shared by all
    /// learners; allocation-free.
    pub fn learner_scores(&self, x: &[f64], out: &mut [f64]) {
        if self.fit.rho.len() <= 8 {
            self.learner_scores_with::<8>(x, out);
        } else {
            self.learner_scores_with::<MAX_CLASSES>(x, out);
        }
    }

    /// [`Self::learner_scores`] with per-learner lane accumulators for up
    /// to `L` learners on the stack (small `L`: less to zero per call).
    /// Runs the AVX2 build of the same loop when the CPU has it: no fused
    /// multiply-adds are formed (Rust does not contract `a * b + c`), so
    /// both builds give bit-identical scores.
    #[inline]
    fn learner_scores_with<const L: usize>(&self, x: &[f64], out: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { self.kernel_sums_avx2::<L>(x, out) };
            return;
        }
        self.kernel_sums::<L>(x, out);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn kernel_sums_avx2<const L: usize>(&self, x: &[f64], out: &mut [f64]) {
        self.kernel_sums::<L>(x, out);
    }

    #[inline(always)]
    fn kernel_sums<const L: usize>(&self, x: &[f64], out: &mut [f64]) {
        let nl = self.fit.rho.len();
        let d = self.fit.n_features;
        let mut acc = [[0.0f64; BLOCK]; L];
        let acc = &mut acc[..nl];
        let x = &x[..d];
        for (svs, coefs) in self
            .packed
            .sv
            .chunks_exact(d * BLOCK)
            .zip(self.packed.coef.chunks_exact(nl * BLOCK))
        {
            let mut s = [0.0f64; BLOCK];
            for (col, &xj) in svs.chunks_exact(BLOCK).zip(x) {
                for (sl, &v) in s.iter_mut().zip(col) {
                    let t = v - xj;
                    *sl += t * t;
                }
            }
            add_block(self.fit.gamma, &s, coefs, acc);
        }
        learner_sums(acc, &self.fit.rho, out);
    }

    /// [`Self::learner_scores`] of [`ROWS`] rows at once (`xs`: `ROWS`
    /// rows of `n_features`, `out`: `ROWS` rows of `n_learners`), bit for
    /// bit the same per row: each block of support vectors is read once for
    /// all the rows, and the distance sums of the rows run as independent
    /// accumulator chains. Measured (`cargo bench -p classifiers --
    /// svm/score`, 1,000 rows of 192 features, 2,991 support vectors, a
    /// contended 2-core machine): 103 ms row by row, 69 ms together; the
    /// block sharing alone (rows one after another within a block) gave
    /// 101 -> 93 ms: one row was bound by the latency of its 4 chains of
    /// additions, not by memory.
    fn learner_scores_rows(&self, xs: &[f64], out: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe {
                if self.fit.rho.len() <= 8 {
                    self.kernel_sums_rows_avx2::<8>(xs, out);
                } else {
                    self.kernel_sums_rows_avx2::<MAX_CLASSES>(xs, out);
                }
            }
            return;
        }
        if self.fit.rho.len() <= 8 {
            self.kernel_sums_rows::<8>(xs, out);
        } else {
            self.kernel_sums_rows::<MAX_CLASSES>(xs, out);
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn kernel_sums_rows_avx2<const L: usize>(&self, xs: &[f64], out: &mut [f64]) {
        self.kernel_sums_rows::<L>(xs, out);
    }

    /// [`Self::kernel_sums`] for [`ROWS`] rows: per row and support vector
    /// the same distance sum (features in order), the same `exp` and the
    /// same coefficient sums (blocks in order, lanes summed last).
    #[inline(always)]
    fn kernel_sums_rows<const L: usize>(&self, xs: &[f64], out: &mut [f64]) {
        let nl = self.fit.rho.len();
        let d = self.fit.n_features;
        let mut acc = [[[0.0f64; BLOCK]; L]; ROWS];
        let xs = &xs[..ROWS * d];
        for (svs, coefs) in self
            .packed
            .sv
            .chunks_exact(d * BLOCK)
            .zip(self.packed.coef.chunks_exact(nl * BLOCK))
        {
            // Distances of the block to every row, half a block (8 lanes)
            // at a time: 8 lanes x ROWS rows are 8 independent AVX2
            // accumulator chains (one row alone has 4, and waited on the
            // latency of its additions); each row's sum still runs over the
            // features in order.
            let mut dist = [[0.0f64; BLOCK]; ROWS];
            for h in 0..BLOCK / HALF {
                let mut s = [[0.0f64; HALF]; ROWS];
                for (j, col) in svs.chunks_exact(BLOCK).enumerate() {
                    let col = &col[h * HALF..(h + 1) * HALF];
                    for (sq, x) in s.iter_mut().zip(xs.chunks_exact(d)) {
                        let xj = x[j];
                        for (sl, &v) in sq.iter_mut().zip(col) {
                            let t = v - xj;
                            *sl += t * t;
                        }
                    }
                }
                for (dq, sq) in dist.iter_mut().zip(&s) {
                    dq[h * HALF..(h + 1) * HALF].copy_from_slice(sq);
                }
            }
            for (accq, s) in acc.iter_mut().zip(&dist) {
                add_block(self.fit.gamma, s, coefs, &mut accq[..nl]);
            }
        }
        for (accq, o) in acc.iter().zip(out.chunks_exact_mut(nl)) {
            learner_sums(accq, &self.fit.rho, o);
        }
    }

    /// Validates a deserialised model's shapes.
    pub fn validate(&self) -> Result<()> {
        let nl = self.fit.rho.len();
        let ok = self.fit.n_features > 0
            && (2..=MAX_CLASSES).contains(&self.fit.n_classes)
            && nl <= MAX_CLASSES
            && self.fit.sv.len().is_multiple_of(self.fit.n_features)
            && self.fit.coef.len() == self.n_support() * nl
            && self.packed.sv.len()
                == self.n_support().div_ceil(BLOCK) * BLOCK * self.fit.n_features
            && self.packed.coef.len() == self.n_support().div_ceil(BLOCK) * BLOCK * nl
            && self.fit.code.len() == self.fit.n_classes * nl
            && self.fit.code.iter().all(|c| (-1..=1).contains(c))
            && self.fit.gamma.is_finite()
            && self.fit.gamma > 0.0
            && self
                .fit
                .sv
                .iter()
                .chain(&self.fit.coef)
                .chain(&self.fit.rho)
                .all(|v| v.is_finite());
        if ok {
            Ok(())
        } else {
            Err(Error::InvalidData("inconsistent SVM model shapes".into()))
        }
    }
}

/// One block of support vectors into the learners' lane accumulators:
/// `k = exp(−γ d²)` of each lane's squared distance `dist`, then each
/// learner's lanes `acc[l] += coef · k` (`coefs`: the block's coefficients,
/// [`BLOCK`] per learner). The one step of [`SvmModel::kernel_sums`] and
/// [`SvmModel::kernel_sums_rows`].
#[inline(always)]
fn add_block(gamma: f64, dist: &[f64; BLOCK], coefs: &[f64], acc: &mut [[f64; BLOCK]]) {
    let mut k = [0.0f64; BLOCK];
    for (kl, &sl) in k.iter_mut().zip(dist) {
        *kl = smo::exp_neg(-gamma * sl);
    }
    for (a, c) in acc.iter_mut().zip(coefs.chunks_exact(BLOCK)) {
        for ((al, &cl), &kl) in a.iter_mut().zip(c).zip(&k) {
            *al += cl * kl;
        }
    }
}

/// Each learner's score from its lane accumulators: the lanes summed in
/// order, minus `ρ_l`.
#[inline(always)]
fn learner_sums(acc: &[[f64; BLOCK]], rho: &[f64], out: &mut [f64]) {
    for ((o, a), r) in out.iter_mut().zip(acc).zip(rho) {
        *o = a.iter().sum::<f64>() - r;
    }
}

impl Classifier for SvmModel {
    fn n_classes(&self) -> usize {
        self.fit.n_classes
    }
    fn n_features(&self) -> usize {
        self.fit.n_features
    }
    fn scores(&self, x: &[f64], out: &mut [f64]) {
        let mut buf = [0.0f64; MAX_CLASSES];
        let s = &mut buf[..self.fit.rho.len()];
        self.learner_scores(x, s);
        ecoc_decode(&self.fit.code, s, self.fit.loss, out);
    }

    /// [`ROWS`] rows at a time through the shared-block scorer (the
    /// remainder row by row); the same bits as [`Classifier::scores`].
    fn scores_rows(&self, x: &[f64], out: &mut [f64]) {
        let (d, k, nl) = (self.fit.n_features, self.fit.n_classes, self.fit.rho.len());
        let mut buf = [0.0f64; ROWS * MAX_CLASSES];
        let s = &mut buf[..ROWS * nl];
        let mut rows = x.chunks_exact(ROWS * d);
        let mut outs = out.chunks_exact_mut(ROWS * k);
        for (xq, oq) in rows.by_ref().zip(outs.by_ref()) {
            self.learner_scores_rows(xq, s);
            for (sr, or) in s.chunks_exact(nl).zip(oq.chunks_exact_mut(k)) {
                ecoc_decode(&self.fit.code, sr, self.fit.loss, or);
            }
        }
        for (row, o) in rows
            .remainder()
            .chunks_exact(d)
            .zip(outs.into_remainder().chunks_exact_mut(k))
        {
            self.scores(row, o);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fitted model on 4 overlapping classes (many support vectors, not
    /// a multiple of the block size).
    fn overlapping_model(n: usize) -> (SvmModel, TrainSet) {
        use rand::{Rng, SeedableRng};
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut x = Vec::new();
        let mut y = Vec::new();
        for i in 0..n {
            let c = i % 4;
            let a = c as f64 * std::f64::consts::FRAC_PI_2;
            x.push(a.cos() + rng.random_range(-1.5..1.5));
            x.push(a.sin() + rng.random_range(-1.5..1.5));
            x.push(rng.random_range(-1.0..1.0));
            y.push(c);
        }
        let data = TrainSet::new(x, 3, y, 4, (0..n).map(|i| (i / 10) as u32).collect()).unwrap();
        let m = SvmParams::fixed(KernelScale::Auto, 1.0)
            .check()
            .unwrap()
            .fit(&data, &mut ChaCha8Rng::seed_from_u64(0))
            .unwrap();
        (m, data)
    }

    /// The shared-kernel, packed scorer gives each binary learner's own
    /// decision function `Σ_i α_i y_i K(x_i, x) − ρ_l`, computed here one
    /// learner at a time over the row-major support vectors with `f64::exp`.
    #[test]
    fn shared_packed_scores_equal_per_learner_sums() {
        let (m, data) = overlapping_model(300);
        let (d, nl) = (m.fit.n_features, m.n_learners());
        assert!(m.n_support() % BLOCK != 0 && m.n_support() > 2 * BLOCK);
        let mut got = vec![0.0; nl];
        for i in 0..data.len() {
            let x = data.row(i);
            m.learner_scores(x, &mut got);
            for (l, &g) in got.iter().enumerate() {
                let mut want = -m.fit.rho[l];
                for (sv, c) in m.fit.sv.chunks_exact(d).zip(m.fit.coef.chunks_exact(nl)) {
                    let d2: f64 = sv.iter().zip(x).map(|(a, b)| (a - b) * (a - b)).sum();
                    want += c[l] * (-m.fit.gamma * d2).exp();
                }
                assert!(
                    (g - want).abs() < 1e-10,
                    "row {i} learner {l}: {g} vs {want}"
                );
            }
        }
    }

    /// The AVX2 build and the portable build of the scorer agree exactly.
    #[test]
    fn avx2_and_portable_scores_are_identical() {
        let (m, data) = overlapping_model(200);
        let nl = m.n_learners();
        let (mut a, mut b) = (vec![0.0; nl], vec![0.0; nl]);
        for i in 0..data.len() {
            m.kernel_sums::<8>(data.row(i), &mut a);
            m.learner_scores(data.row(i), &mut b);
            assert_eq!(a, b, "row {i}");
        }
    }

    /// Scoring rows together gives each row's own scores bit for bit, for a
    /// row count that is not a multiple of [`ROWS`], with few learners (the
    /// small-stack path) and many.
    #[test]
    fn scores_rows_equal_row_by_row_scores() {
        use rand::SeedableRng;
        let (m, data) = overlapping_model(203);
        let k = m.n_classes();
        let n = data.len();
        let mut rows = vec![0.0; n * k];
        m.scores_rows(&data.x, &mut rows);
        let mut one = vec![0.0; k];
        for i in 0..n {
            m.scores(data.row(i), &mut one);
            let want: Vec<u64> = one.iter().map(|v| v.to_bits()).collect();
            let got: Vec<u64> = rows[i * k..(i + 1) * k]
                .iter()
                .map(|v| v.to_bits())
                .collect();
            assert_eq!(got, want, "row {i}");
        }
        // More than 8 learners: 12 classes.
        let y: Vec<usize> = (0..n).map(|i| i % 12).collect();
        let many = TrainSet::new(data.x.clone(), 3, y, 12, data.groups.clone()).unwrap();
        let m = SvmParams::fixed(KernelScale::Auto, 1.0)
            .check()
            .unwrap()
            .fit(&many, &mut ChaCha8Rng::seed_from_u64(0))
            .unwrap();
        let mut rows = vec![0.0; n * 12];
        m.scores_rows(&many.x, &mut rows);
        let mut one = vec![0.0; 12];
        for i in 0..n {
            m.scores(many.row(i), &mut one);
            assert_eq!(&rows[i * 12..(i + 1) * 12], &one[..], "row {i}");
        }
    }

    /// Packing pads the last block with coefficient-0 vectors and keeps
    /// every support vector's features and coefficients.
    #[test]
    fn packing_layout() {
        let (d, nl) = (2, 3);
        let n = BLOCK + 3;
        let sv: Vec<f64> = (0..n * d).map(|v| v as f64).collect();
        let coef: Vec<f64> = (0..n * nl).map(|v| 1000.0 + v as f64).collect();
        let p = Packed::new(&sv, &coef, d, nl);
        assert_eq!(p.sv.len(), 2 * BLOCK * d);
        assert_eq!(p.coef.len(), 2 * BLOCK * nl);
        for i in 0..n {
            let (b, lane) = (i / BLOCK, i % BLOCK);
            for j in 0..d {
                assert_eq!(p.sv[(b * d + j) * BLOCK + lane], sv[i * d + j]);
            }
            for l in 0..nl {
                assert_eq!(p.coef[(b * nl + l) * BLOCK + lane], coef[i * nl + l]);
            }
        }
        for l in 0..nl {
            assert!(p.coef[(nl + l) * BLOCK + 3..(nl + l + 1) * BLOCK]
                .iter()
                .all(|&c| c == 0.0));
        }
        assert_eq!(Packed::new(&sv[1..], &coef, d, nl), Packed::default());
    }

    /// Hand-worked decoding: 3 classes, one-vs-all, scores (0.5, −2, 0.8).
    /// Hinge losses per class k: ([1 − s_k]_+ + Σ_{l≠k} [1 + s_l]_+) / 2 / 3.
    /// k=0: (0.5 + 0 + 1.8)/6, k=1: (3 + 1.5 + 1.8)/6, k=2: (0.2 + 1.5 + 0)/6
    /// → class 2 wins; linear loss gives (1 − s_k + Σ(1 + s_l))/6 with the
    /// same order here.
    #[test]
    fn ecoc_decoding_by_hand() {
        let code = [1i8, -1, -1, -1, 1, -1, -1, -1, 1];
        let s = [0.5, -2.0, 0.8];
        let mut out = [0.0; 3];
        ecoc_decode(&code, &s, BinaryLoss::Hinge, &mut out);
        let want = [-(2.3 / 6.0), -(6.3 / 6.0), -(1.7 / 6.0)];
        for (o, w) in out.iter().zip(want) {
            assert!((o - w).abs() < 1e-12, "{out:?}");
        }
        assert_eq!(crate::model::argmax(&out), 2);
        // A ternary code: class 0 ignores learner 2.
        let code = [1i8, -1, 0, -1, 1, -1, -1, -1, 1];
        ecoc_decode(&code, &s, BinaryLoss::Linear, &mut out);
        let l0 = ((1.0 - 0.5) + (1.0 - 2.0)) / 2.0 / 2.0;
        assert!((out[0] + l0).abs() < 1e-12, "{out:?}");
    }
}
