//! Fully connected ReLU network trained with L-BFGS (paper section 3.2.3).
//!
//! Shape `n0 → n1 → n2 → n_classes` with `n1 = round(a1 n0)`,
//! `n2 = round(a2 n1)`, `2/3 ≤ a1, a2 ≤ 2`, ReLU hidden layers and a softmax
//! output. Training minimises the mean cross-entropy plus `λ/2 ‖W‖²` (weights
//! only, not biases) with our L-BFGS ([`lbfgs`]) from a Glorot-uniform
//! initialisation drawn from the passed RNG. `a1`, `a2` (and optionally λ)
//! are chosen by Bayesian optimisation ([`crate::bayesopt`]) of the grouped
//! 5-fold cross-validated loss `1 − macro-F1`, as in the paper.
//!
//! # Dead networks are drawn again
//!
//! The paper's shape rule gives a narrow input narrow layers: one LDA
//! component (`reproduce`'s `lda:1` cell, a1 = 1.21 and a2 = 1.08 tuned on
//! `lda`) makes a `1 → 1 → 1 → 4` network. A ReLU unit that is negative on
//! every input passes no gradient, and with one unit per layer that kills
//! the network: its output is the same for every input and training can
//! only fit the class priors. Narrow ReLU networks die this way with high
//! probability, at the initialisation or during training (Lu, Shin, Su &
//! Karniadakis 2020, "Dying ReLU and initialization: theory and numerical
//! examples", Commun. Comput. Phys. 28). Here it happened in 2 of 6 seeds
//! of the quick study (`train --reduce lda:1` with those factors and
//! `tuning = "none"`, seeds 0-5: macro-F1 0.000, 0.591, 0.000, 0.487,
//! 0.581, 0.550), and in the published `results/` (mlp `lda:1` 0.0000: the
//! model predicted idle for every window). A fit whose start, or whose
//! result, leaves every unit of a hidden layer inactive on every training
//! sample now draws a new initialisation from the same RNG and trains again
//! (at most 64 draws, then a clear error); seeds 0 and 2 above now give
//! 0.482 and 0.611, the others the same bytes. The check stops at the first
//! sample on which both layers have an active unit, so a network of usual
//! width pays one forward pass of one sample and keeps its first draw: its
//! model files are byte-identical to before (fs1 and fs2 on the quick study
//! checked).
//!
//! The loss and gradient are evaluated on fixed chunks of 1024 samples in
//! parallel (rayon); chunk results are summed in chunk order, so the fit is
//! the same for any thread count. The chunk's matrix products are our own
//! ([`gemm`]) but compute every element with the operations, in the order,
//! of the nalgebra 0.35 products they replaced (matrixmultiply's blocks of
//! 256 along the summed dimension, fused multiply-adds exactly when its
//! kernel fuses on this CPU, nalgebra's own loop for dimensions ≤ 5): the
//! same bits, checked by a unit test against the nalgebra implementation,
//! kept in the tests. They hold a `8 × 6` tile of outputs in AVX2 registers
//! (twelve independent chains instead of matrixmultiply's eight), and the
//! per-chunk gradients, the activations (one buffer per worker thread) and
//! the transposed weights are reused across L-BFGS iterations instead of
//! allocated per call. Measured (`cargo bench -p classifiers --
//! mlp/fit_4096`: 5 L-BFGS iterations, 4,096 windows through the
//! reproduce network 192-286-356-4; five runs of each, base and new
//! binaries alternated on the contended 2-core machine): median 1.60 s
//! before (1.29–1.94), 0.99 s after (0.81–1.42), new / base per pair
//! 0.51–0.80 (median 0.68). `reproduce --quick --no-sweeps --no-transfer
//! --no-closed-loop`: the same bytes; its `mlp fs1 w60 none` cell 14.7 s →
//! 10.1 s, the run 51.0 s → 43.8 s wall.
//!
//! Because the fused or unfused multiply-add follows the CPU (as
//! matrixmultiply's did before), a fit is the same on any thread count and
//! on every machine of one CPU kind, but differs in its last bits between
//! a CPU with FMA and AVX2 (or AVX-512F) and one without: the same seed
//! trains the same MLP only across machines of one kind. (Other products
//! that reach matrixmultiply through nalgebra or ndarray elsewhere were not
//! audited for this.)
//!
//! Prediction is allocation-free: layers are computed into
//! stack buffers of [`MAX_WIDTH`] values. Offline scoring
//! ([`Classifier::scores_rows`]: test windows, replayed recordings, CV
//! folds) pushes four rows through each layer together, so that each
//! weight column is read once for the four (the 192-384-420-4 network of
//! feature set 1 without reduction has 0.6 MB of first-layer weights, more
//! than the L2 cache), in an AVX2 build of the same loops: each row's sums
//! keep their order, so the scores are the row-by-row bits. Measured
//! (`cargo bench -p classifiers -- mlp/score`, 1,000 rows through that
//! network, contended 2-core machine): 82 ms row by row, 41 ms together.

mod gemm;
mod lbfgs;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bayesopt::{self, Dim, OnEval};
use crate::cv::grouped_stratified_kfold;
use crate::{Classifier, Error, Result, TrainSet};
use gemm::Mat;

/// Largest layer width the allocation-free scorer supports.
pub const MAX_WIDTH: usize = 1024;

const CHUNK: usize = 1024;

/// How the layer factors (and λ) are tuned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MlpTuning {
    /// Use `a1`, `a2`, `lambda` as given.
    None,
    /// Bayesian optimisation of `(a1, a2)` over `[2/3, 2]²`, and of λ on a
    /// log axis `[lambda_lo, lambda_hi]` when `tune_lambda`.
    Bayes {
        /// Cross-validated evaluations.
        n_evals: usize,
        /// Also tune λ.
        tune_lambda: bool,
        /// Lower bound of λ.
        lambda_lo: f64,
        /// Upper bound of λ.
        lambda_hi: f64,
    },
}

/// Hyper-parameters of the MLP (paper section 3.2.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MlpParams {
    /// First hidden layer factor, `n1 = round(a1 n0)`, in `[2/3, 2]`.
    pub a1: f64,
    /// Second hidden layer factor, `n2 = round(a2 n1)`, in `[2/3, 2]`.
    pub a2: f64,
    /// L2 penalty λ on the weights (objective: mean cross-entropy + λ/2 ‖W‖²).
    pub lambda: f64,
    /// L-BFGS iteration cap (scikit-learn's default 200).
    pub max_iter: usize,
    /// Gradient tolerance `‖g‖_∞`.
    pub gtol: f64,
    /// L-BFGS history length.
    pub memory: usize,
    /// Tuning (default: 12 Bayesian-optimisation evaluations of `a1, a2`).
    pub tuning: MlpTuning,
    /// Folds of the tuning cross-validation (paper: 5).
    pub folds: usize,
}

impl Default for MlpParams {
    fn default() -> Self {
        MlpParams {
            a1: 1.0,
            a2: 1.0,
            lambda: 1e-5,
            max_iter: 200,
            gtol: 1e-6,
            memory: 10,
            tuning: MlpTuning::Bayes {
                n_evals: 12,
                tune_lambda: false,
                lambda_lo: 1e-7,
                lambda_hi: 1e-2,
            },
            folds: 5,
        }
    }
}

impl MlpParams {
    /// Fixed shape and λ, no tuning.
    #[must_use]
    pub fn fixed(a1: f64, a2: f64, lambda: f64) -> Self {
        MlpParams {
            a1,
            a2,
            lambda,
            tuning: MlpTuning::None,
            ..MlpParams::default()
        }
    }

    /// Sets the tuning.
    #[must_use]
    pub fn tuning(mut self, tuning: MlpTuning) -> Self {
        self.tuning = tuning;
        self
    }

    /// Sets the iteration cap.
    #[must_use]
    pub fn max_iter(mut self, max_iter: usize) -> Self {
        self.max_iter = max_iter;
        self
    }

    /// Validates the parameters.
    pub fn check(&self) -> Result<MlpValidParams> {
        for (name, v) in [("a1", self.a1), ("a2", self.a2)] {
            if !(2.0 / 3.0 - 1e-12..=2.0 + 1e-12).contains(&v) {
                return Err(Error::InvalidParam {
                    name,
                    message: format!("must be in [2/3, 2] (paper 3.2.3), got {v}"),
                });
            }
        }
        if !(self.lambda.is_finite() && self.lambda >= 0.0) {
            return Err(Error::InvalidParam {
                name: "lambda",
                message: format!("must be finite and ≥ 0, got {}", self.lambda),
            });
        }
        if self.max_iter == 0 || self.memory == 0 {
            return Err(Error::InvalidParam {
                name: "max_iter",
                message: "max_iter and memory must be ≥ 1".into(),
            });
        }
        if !(self.gtol.is_finite() && self.gtol >= 0.0) {
            return Err(Error::InvalidParam {
                name: "gtol",
                message: format!("must be finite and ≥ 0, got {}", self.gtol),
            });
        }
        if let MlpTuning::Bayes {
            n_evals,
            tune_lambda,
            lambda_lo,
            lambda_hi,
        } = self.tuning
        {
            if n_evals == 0 {
                return Err(Error::InvalidParam {
                    name: "tuning.n_evals",
                    message: "must be ≥ 1".into(),
                });
            }
            if tune_lambda && !(lambda_lo > 0.0 && lambda_lo < lambda_hi && lambda_hi.is_finite()) {
                return Err(Error::InvalidParam {
                    name: "tuning.lambda_lo",
                    message: format!(
                        "need 0 < lambda_lo < lambda_hi, got {lambda_lo}, {lambda_hi}"
                    ),
                });
            }
            crate::cv::check_tuning_folds(self.folds)?;
        }
        Ok(MlpValidParams(self.clone()))
    }
}

/// Validated [`MlpParams`].
#[derive(Debug, Clone, PartialEq)]
pub struct MlpValidParams(MlpParams);

impl MlpValidParams {
    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &MlpParams {
        &self.0
    }

    /// Tunes (if asked) and fits the network.
    pub fn fit(&self, data: &TrainSet, rng: &mut ChaCha8Rng) -> Result<MlpModel> {
        let c = self.tune(data, rng, &|_, _| {})?;
        self.fit_chosen(data, &c, rng)
    }

    /// Fits with the hyper-parameters of `choice` (no search), initialised
    /// from `rng`.
    pub fn fit_chosen(
        &self,
        data: &TrainSet,
        choice: &MlpChoice,
        rng: &mut ChaCha8Rng,
    ) -> Result<MlpModel> {
        fit_net(data, choice.a1, choice.a2, choice.lambda, &self.0, rng)
    }

    /// The layer factors and `lambda` that [`MlpValidParams::fit`] fits
    /// with: the tuning's choice, or the untuned values when tuning is off.
    /// Runs the cross-validated search only, not the final fit (which
    /// [`MlpValidParams::fit`] initialises from `rng` as left by this).
    /// `on_eval` is told of each cross-validated evaluation (progress; it
    /// does not change the choice).
    pub fn tune(
        &self,
        data: &TrainSet,
        rng: &mut ChaCha8Rng,
        on_eval: OnEval<'_>,
    ) -> Result<MlpChoice> {
        data.validate_classes("MLP", MAX_WIDTH)?;
        let p = &self.0;
        let (a1, a2, lambda) = match p.tuning {
            MlpTuning::None => (p.a1, p.a2, p.lambda),
            MlpTuning::Bayes {
                n_evals,
                tune_lambda,
                lambda_lo,
                lambda_hi,
            } => {
                let folds = grouped_stratified_kfold(&data.groups, &data.y, p.folds, rng)?;
                let mut space = vec![Dim::linear(2.0 / 3.0, 2.0), Dim::linear(2.0 / 3.0, 2.0)];
                if tune_lambda {
                    space.push(Dim::log(lambda_lo, lambda_hi));
                }
                // One initialisation seed per evaluation, drawn up front.
                let seeds: Vec<u64> = (0..n_evals).map(|_| rng.random()).collect();
                let mut k = 0;
                // The untuned network (a1, a2, lambda) is a candidate:
                // tuning never returns worse than it.
                let mut default = vec![p.a1, p.a2];
                if tune_lambda {
                    default.push(p.lambda);
                }
                let res = bayesopt::minimize_from_default(
                    n_evals,
                    &space,
                    &default,
                    |v| {
                        let lambda = if tune_lambda { v[2] } else { p.lambda };
                        let seed = seeds[k.min(n_evals - 1)];
                        k += 1;
                        bayesopt::cv_loss(data, &folds, |t| {
                            use rand::SeedableRng;
                            fit_net(
                                t,
                                v[0],
                                v[1],
                                lambda,
                                p,
                                &mut ChaCha8Rng::seed_from_u64(seed),
                            )
                        })
                    },
                    on_eval,
                    rng,
                )?;
                let lambda = if tune_lambda { res.best_x[2] } else { p.lambda };
                (res.best_x[0], res.best_x[1], lambda)
            }
        };
        Ok(MlpChoice {
            a1,
            a2,
            lambda,
            kept_default: (a1, a2, lambda) == (p.a1, p.a2, p.lambda),
        })
    }
}

/// The hyper-parameters a network is fitted with ([`MlpValidParams::tune`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MlpChoice {
    /// First hidden layer width factor.
    pub a1: f64,
    /// Second hidden layer width factor.
    pub a2: f64,
    /// L2 penalty.
    pub lambda: f64,
    /// The untuned values were kept: no candidate scored better in
    /// cross-validation, or no tuning.
    pub kept_default: bool,
}

/// Layer widths `[n0, n1, n2, nc]` of the paper's shape rule.
#[must_use]
pub fn layer_widths(n0: usize, a1: f64, a2: f64, n_classes: usize) -> [usize; 4] {
    let n1 = ((a1 * n0 as f64).round() as usize).max(1);
    let n2 = ((a2 * n1 as f64).round() as usize).max(1);
    [n0, n1, n2, n_classes]
}

/// Offsets of `W1, b1, W2, b2, W3, b3` in the flat parameter vector
/// (weights column-major, `W_l` is `n_l × n_{l−1}`), and the total length.
fn offsets(w: &[usize; 4]) -> ([usize; 6], usize) {
    let mut o = [0; 6];
    let mut at = 0;
    for l in 0..3 {
        o[2 * l] = at;
        at += w[l + 1] * w[l];
        o[2 * l + 1] = at;
        at += w[l + 1];
    }
    (o, at)
}

/// Buffers of [`loss_grad`] kept across the L-BFGS iterations of a fit.
#[derive(Debug, Default)]
struct LossScratch {
    /// Each chunk's summed gradient (every element is rewritten per call).
    grads: Vec<Vec<f64>>,
    /// `W2ᵀ` and `W3ᵀ`, column-major: the backward pass's `A` operands.
    wt2: Vec<f64>,
    wt3: Vec<f64>,
}

thread_local! {
    /// One worker's activations and deltas of a chunk (reused across
    /// chunks and calls).
    static CHUNK_BUF: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// `dst` (`cols × rows`, column-major) `= srcᵀ` for a column-major
/// `rows × cols` `src`.
fn transpose_into(src: &[f64], rows: usize, cols: usize, dst: &mut Vec<f64>) {
    dst.clear();
    dst.resize(rows * cols, 0.0);
    for (j, col) in src.chunks_exact(rows).enumerate() {
        for (i, &v) in col.iter().enumerate() {
            dst[j + i * cols] = v;
        }
    }
}

/// The objective on a training set: mean cross-entropy + λ/2 ‖W‖², with its
/// gradient written into `grad`.
fn loss_grad(
    data: &TrainSet,
    w: &[usize; 4],
    lambda: f64,
    theta: &[f64],
    grad: &mut [f64],
    scratch: &mut LossScratch,
) -> f64 {
    let kernel = gemm::Kernel::detect();
    loss_grad_with(data, w, lambda, theta, grad, scratch, kernel)
}

/// [`loss_grad`] with the products' kernel given (tests: the portable one).
fn loss_grad_with(
    data: &TrainSet,
    w: &[usize; 4],
    lambda: f64,
    theta: &[f64],
    grad: &mut [f64],
    scratch: &mut LossScratch,
    kernel: gemm::Kernel,
) -> f64 {
    let n = data.len();
    let n0 = w[0];
    let (o, len) = offsets(w);
    scratch.grads.resize_with(n.div_ceil(CHUNK), Vec::new);
    transpose_into(&theta[o[2]..o[3]], w[2], w[1], &mut scratch.wt2);
    transpose_into(&theta[o[4]..o[5]], w[3], w[2], &mut scratch.wt3);
    let wt = (&scratch.wt2[..], &scratch.wt3[..]);
    let losses: Vec<f64> = scratch
        .grads
        .par_iter_mut()
        .enumerate()
        .map(|(c, g)| {
            let start = c * CHUNK;
            let m = CHUNK.min(n - start);
            let xc = &data.x[start * n0..(start + m) * n0];
            let yc = &data.y[start..start + m];
            g.resize(len, 0.0);
            let net = Net {
                w,
                o: &o,
                theta,
                wt,
                kernel,
            };
            CHUNK_BUF.with(|buf| match buf.try_borrow_mut() {
                Ok(mut buf) => net.chunk_loss_grad(xc, yc, g, &mut buf),
                Err(_) => net.chunk_loss_grad(xc, yc, g, &mut Vec::new()),
            })
        })
        .collect();
    let chunks = losses
        .into_iter()
        .zip(scratch.grads.iter().map(Vec::as_slice));
    sum_chunks(chunks, n, &o, lambda, theta, grad)
}

/// The mean loss and gradient over `n` samples from the chunks' sums (in
/// chunk order), plus the L2 penalty `λ/2 · |W|²` on the three weight
/// matrices (not the biases). Shared with the test's nalgebra reference, so
/// that the two passes differ only in their products.
fn sum_chunks<'g>(
    chunks: impl Iterator<Item = (f64, &'g [f64])>,
    n: usize,
    o: &[usize; 6],
    lambda: f64,
    theta: &[f64],
    grad: &mut [f64],
) -> f64 {
    grad.iter_mut().for_each(|g| *g = 0.0);
    let mut loss = 0.0;
    for (l, g) in chunks {
        loss += l;
        grad.iter_mut().zip(g).for_each(|(a, b)| *a += b);
    }
    let inv = 1.0 / n as f64;
    loss *= inv;
    grad.iter_mut().for_each(|g| *g *= inv);
    for l in 0..3 {
        let (a, b) = (o[2 * l], o[2 * l + 1]);
        for (g, &t) in grad[a..b].iter_mut().zip(&theta[a..b]) {
            loss += 0.5 * lambda * t * t;
            *g += lambda * t;
        }
    }
    loss
}

/// The network's parameters as the training pass reads them.
struct Net<'a> {
    w: &'a [usize; 4],
    o: &'a [usize; 6],
    theta: &'a [f64],
    /// `W2ᵀ`, `W3ᵀ` column-major.
    wt: (&'a [f64], &'a [f64]),
    kernel: gemm::Kernel,
}

impl Net<'_> {
    /// `W_l` as a matrix.
    fn wm(&self, l: usize) -> Mat<'_> {
        let (o, w) = (self.o, self.w);
        Mat::col_major(&self.theta[o[2 * l]..o[2 * l + 1]], w[l + 1], w[l])
    }

    /// `b_l`.
    fn bias(&self, l: usize) -> &[f64] {
        let (o, w) = (self.o, self.w);
        &self.theta[o[2 * l + 1]..o[2 * l + 1] + w[l + 1]]
    }

    /// `z = W_l input + b_l` (the product, then the bias added).
    fn affine(&self, l: usize, input: Mat<'_>, z: &mut [f64]) {
        gemm::matmul(self.wm(l), input, z, self.kernel);
        let b = self.bias(l);
        for col in z.chunks_exact_mut(b.len()) {
            col.iter_mut().zip(b).for_each(|(v, &b)| *v += b);
        }
    }

    /// Layer `l`'s gradient from its output delta (`r × m`) and its input
    /// (`input.rows × m`): `ΔW = delta inputᵀ`, `Δb` = the row sums of
    /// `delta` (columns added in order from zero).
    fn put(&self, l: usize, delta: &[f64], input: Mat<'_>, g: &mut [f64]) {
        let (o, w) = (self.o, self.w);
        let r = w[l + 1];
        let m = input.cols;
        let d = Mat::col_major(delta, r, m);
        gemm::matmul(d, input.t(), &mut g[o[2 * l]..o[2 * l + 1]], self.kernel);
        let gb = &mut g[o[2 * l + 1]..o[2 * l + 1] + r];
        gb.iter_mut().for_each(|v| *v = 0.0);
        for col in delta.chunks_exact(r) {
            gb.iter_mut().zip(col).for_each(|(a, &b)| *a += b);
        }
    }

    /// Summed (not averaged) cross-entropy of one chunk (`x` row-major, a
    /// row per sample) and its gradient, written into all of `g`; `buf`
    /// holds the activations and deltas. The same operations as nalgebra's
    /// products and element-wise steps ([`gemm`]), so the same bits.
    fn chunk_loss_grad(&self, x: &[f64], y: &[usize], g: &mut [f64], buf: &mut Vec<f64>) -> f64 {
        let w = self.w;
        let (n0, n1, n2, nc) = (w[0], w[1], w[2], w[3]);
        let m = y.len();
        buf.resize((2 * (n1 + n2) + nc) * m, 0.0);
        let (a1, rest) = buf.split_at_mut(n1 * m);
        let (a2, rest) = rest.split_at_mut(n2 * m);
        let (d3, rest) = rest.split_at_mut(nc * m);
        let (d2, d1) = rest.split_at_mut(n2 * m);
        let d1 = &mut d1[..n1 * m];
        let x = Mat::col_major(x, n0, m);
        self.affine(0, x, a1);
        a1.iter_mut().for_each(|v| *v = v.max(0.0));
        self.affine(1, Mat::col_major(a1, n1, m), a2);
        a2.iter_mut().for_each(|v| *v = v.max(0.0));
        self.affine(2, Mat::col_major(a2, n2, m), d3);
        // Softmax, loss, and output delta P − Y in place.
        let mut loss = 0.0;
        for (col, &yi) in d3.chunks_exact_mut(nc).zip(y) {
            loss += softmax_delta(col, yi);
        }
        let a2m = Mat::col_major(a2, n2, m);
        self.put(2, d3, a2m, g);
        let d3m = Mat::col_major(d3, nc, m);
        gemm::matmul(Mat::col_major(self.wt.1, n2, nc), d3m, d2, self.kernel);
        relu_mask(d2, a2);
        let a1m = Mat::col_major(a1, n1, m);
        self.put(1, d2, a1m, g);
        let d2m = Mat::col_major(d2, n2, m);
        gemm::matmul(Mat::col_major(self.wt.0, n1, n2), d2m, d1, self.kernel);
        relu_mask(d1, a1);
        self.put(0, d1, x, g);
        loss
    }
}

/// Zeroes the deltas of units whose activation was clipped by the ReLU.
fn relu_mask(d: &mut [f64], a: &[f64]) {
    // A select rather than a branch (it vectorises); the same values.
    d.iter_mut()
        .zip(a)
        .for_each(|(d, &a)| *d = if a <= 0.0 { 0.0 } else { *d });
}

/// Most initialisations a fit draws before it gives up on a network whose
/// every draw leaves a hidden layer dead (module docs).
const MAX_INIT_DRAWS: usize = 64;

/// Glorot-uniform weights and biases (as scikit-learn initialises both),
/// drawn from `rng` into `theta`.
fn init_glorot(theta: &mut [f64], w: &[usize; 4], o: &[usize; 6], rng: &mut ChaCha8Rng) {
    for l in 0..3 {
        let bound = (6.0 / (w[l] + w[l + 1]) as f64).sqrt();
        for t in &mut theta[o[2 * l]..o[2 * l + 1] + w[l + 1]] {
            *t = rng.random_range(-bound..bound);
        }
    }
}

/// `true` when, with parameters `theta`, every unit of the first or of the
/// second hidden layer is clipped by its ReLU on every training sample:
/// the network's output is then the same for every input and no gradient
/// reaches any weight below the output layer, so training can only fit the
/// class priors. Stops at the first sample on which both layers have an
/// active unit (the first, for any network of usual width).
fn dead_hidden_layer(theta: &[f64], w: &[usize; 4], o: &[usize; 6], data: &TrainSet) -> bool {
    let mut h1 = vec![0.0; w[1]];
    let mut h2 = vec![0.0; w[2]];
    let (mut alive1, mut alive2) = (false, false);
    for i in 0..data.len() {
        layer(
            &theta[o[0]..o[1]],
            &theta[o[1]..o[1] + w[1]],
            data.row(i),
            &mut h1,
        );
        h1.iter_mut().for_each(|v| *v = v.max(0.0));
        alive1 |= h1.iter().any(|&v| v > 0.0);
        layer(&theta[o[2]..o[3]], &theta[o[3]..o[3] + w[2]], &h1, &mut h2);
        alive2 |= h2.iter().any(|&v| v > 0.0);
        if alive1 && alive2 {
            return false;
        }
    }
    true
}

/// Trains the network of widths `w` from the parameters in `theta` (in
/// place) with L-BFGS; returns the final objective.
fn train_from(
    theta: &mut [f64],
    data: &TrainSet,
    w: &[usize; 4],
    lambda: f64,
    p: &MlpParams,
    scratch: &mut LossScratch,
) -> Result<f64> {
    let settings = lbfgs::LbfgsSettings {
        memory: p.memory,
        max_iter: p.max_iter,
        gtol: p.gtol,
        ..lbfgs::LbfgsSettings::default()
    };
    let res = lbfgs::minimize(
        |t, g| loss_grad(data, w, lambda, t, g, scratch),
        theta,
        &settings,
    );
    if !res.f.is_finite() || theta.iter().any(|v| !v.is_finite()) {
        return Err(Error::Fit(format!(
            "MLP training diverged (loss {})",
            res.f
        )));
    }
    Ok(res.f)
}

fn fit_net(
    data: &TrainSet,
    a1: f64,
    a2: f64,
    lambda: f64,
    p: &MlpParams,
    rng: &mut ChaCha8Rng,
) -> Result<MlpModel> {
    let w = layer_widths(data.n_features, a1, a2, data.n_classes);
    if w.iter().any(|&v| v > MAX_WIDTH) {
        return Err(Error::InvalidData(format!(
            "layer widths {w:?} exceed the supported maximum {MAX_WIDTH}"
        )));
    }
    let (o, len) = offsets(&w);
    let mut theta = vec![0.0; len];
    let mut scratch = LossScratch::default();
    // A start, or a fit, that leaves a hidden layer dead is drawn again
    // (module docs): the first draw stands for any network of usual width.
    let mut draws = 0;
    let loss = loop {
        init_glorot(&mut theta, &w, &o, rng);
        draws += 1;
        if !dead_hidden_layer(&theta, &w, &o, data) {
            let loss = train_from(&mut theta, data, &w, lambda, p, &mut scratch)?;
            if !dead_hidden_layer(&theta, &w, &o, data) {
                break loss;
            }
        }
        if draws == MAX_INIT_DRAWS {
            return Err(Error::Fit(format!(
                "MLP {w:?}: each of {MAX_INIT_DRAWS} initialisations started or ended \
                 with a hidden layer inactive on every training sample (the network \
                 is too narrow for these features)"
            )));
        }
    };
    Ok(MlpModel {
        widths: w,
        a1,
        a2,
        lambda,
        train_loss: loss,
        theta,
    })
}

/// Fitted MLP: widths and the flat parameter vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MlpModel {
    widths: [usize; 4],
    a1: f64,
    a2: f64,
    lambda: f64,
    train_loss: f64,
    /// `W1, b1, W2, b2, W3, b3`, weights column-major.
    theta: Vec<f64>,
}

impl MlpModel {
    /// Layer widths `[n0, n1, n2, n_classes]`.
    #[must_use]
    pub fn widths(&self) -> [usize; 4] {
        self.widths
    }

    /// The layer factors and λ used (tuned or given).
    #[must_use]
    pub fn hyper(&self) -> (f64, f64, f64) {
        (self.a1, self.a2, self.lambda)
    }

    /// Final training objective.
    #[must_use]
    pub fn train_loss(&self) -> f64 {
        self.train_loss
    }

    /// Validates a deserialised model's shapes.
    pub fn validate(&self) -> Result<()> {
        let ok = self.widths.iter().all(|&v| (1..=MAX_WIDTH).contains(&v))
            && self.widths[3] >= 2
            && offsets(&self.widths).1 == self.theta.len()
            && self.theta.iter().all(|v| v.is_finite());
        if ok {
            Ok(())
        } else {
            Err(Error::InvalidData("inconsistent MLP model shapes".into()))
        }
    }
}

/// `out = W in + b` for a column-major `W` (`out.len() × in.len()`).
#[inline]
fn layer(wt: &[f64], b: &[f64], input: &[f64], out: &mut [f64]) {
    out.copy_from_slice(b);
    let r = out.len();
    for (col, &v) in wt.chunks_exact(r).zip(input) {
        for (o, &c) in out.iter_mut().zip(col) {
            *o += c * v;
        }
    }
}

/// Rows pushed through a layer together by [`Classifier::scores_rows`]:
/// each weight column is read once for all of them (a 384-wide column is
/// 3 KiB; four rows of 420 outputs, 13 KiB, stay in the L1 cache with it).
const ROWS: usize = 4;

/// [`layer`] for `input.len() / n_in` rows at once (row-major `input` and
/// `out`): per row and output the same sum in the same order (the bias,
/// then the inputs in order), each weight column shared by the rows.
#[inline(always)]
fn layer_rows(wt: &[f64], b: &[f64], n_in: usize, input: &[f64], out: &mut [f64]) {
    let r = b.len();
    for o in out.chunks_exact_mut(r) {
        o.copy_from_slice(b);
    }
    for (j, col) in wt.chunks_exact(r).enumerate() {
        for (row, o) in input.chunks_exact(n_in).zip(out.chunks_exact_mut(r)) {
            let v = row[j];
            for (o, &c) in o.iter_mut().zip(col) {
                *o += c * v;
            }
        }
    }
}

impl MlpModel {
    /// The forward pass of [`ROWS`] rows or fewer, `h1`, `h2` their hidden
    /// layers: [`MlpModel::forward`] row by row, bit for bit.
    #[inline(always)]
    fn forward_rows(&self, x: &[f64], h1: &mut [f64], h2: &mut [f64], out: &mut [f64]) {
        let w = &self.widths;
        let (o, _) = offsets(w);
        let t = &self.theta;
        let n = x.len() / w[0];
        let (h1, h2) = (&mut h1[..n * w[1]], &mut h2[..n * w[2]]);
        layer_rows(&t[o[0]..o[1]], &t[o[1]..o[1] + w[1]], w[0], x, h1);
        h1.iter_mut().for_each(|v| *v = v.max(0.0));
        layer_rows(&t[o[2]..o[3]], &t[o[3]..o[3] + w[2]], w[1], h1, h2);
        h2.iter_mut().for_each(|v| *v = v.max(0.0));
        layer_rows(&t[o[4]..o[5]], &t[o[5]..o[5] + w[3]], w[2], h2, out);
        out.chunks_exact_mut(w[3]).for_each(softmax);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn forward_rows_avx2(&self, x: &[f64], h1: &mut [f64], h2: &mut [f64], out: &mut [f64]) {
        self.forward_rows(x, h1, h2, out);
    }
}

impl Classifier for MlpModel {
    fn n_classes(&self) -> usize {
        self.widths[3]
    }
    fn n_features(&self) -> usize {
        self.widths[0]
    }

    /// [`ROWS`] rows at a time through each layer, with the AVX2 build of
    /// the loops when the CPU has it (no fused multiply-adds are formed:
    /// the same bits as the portable build and as [`Classifier::scores`]).
    fn scores_rows(&self, x: &[f64], out: &mut [f64]) {
        let w = self.widths;
        let mut h1 = vec![0.0; ROWS * w[1]];
        let mut h2 = vec![0.0; ROWS * w[2]];
        #[cfg(target_arch = "x86_64")]
        let avx2 = std::arch::is_x86_feature_detected!("avx2");
        for (xq, oq) in x.chunks(ROWS * w[0]).zip(out.chunks_mut(ROWS * w[3])) {
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: the CPU supports AVX2, checked above.
                unsafe { self.forward_rows_avx2(xq, &mut h1, &mut h2, oq) };
                continue;
            }
            self.forward_rows(xq, &mut h1, &mut h2, oq);
        }
    }

    /// Softmax class probabilities.
    fn scores(&self, x: &[f64], out: &mut [f64]) {
        // Small networks (the paper's, after LDA) use small stack buffers:
        // zeroing two MAX_WIDTH arrays would cost more than the network.
        if self.widths[1].max(self.widths[2]) <= 64 {
            self.forward::<64>(x, out);
        } else {
            self.forward::<MAX_WIDTH>(x, out);
        }
    }
}

impl MlpModel {
    fn forward<const W: usize>(&self, x: &[f64], out: &mut [f64]) {
        let w = &self.widths;
        let (o, _) = offsets(w);
        let t = &self.theta;
        let mut h1 = [0.0f64; W];
        let mut h2 = [0.0f64; W];
        let h1 = &mut h1[..w[1]];
        let h2 = &mut h2[..w[2]];
        layer(&t[o[0]..o[1]], &t[o[1]..o[1] + w[1]], x, h1);
        h1.iter_mut().for_each(|v| *v = v.max(0.0));
        layer(&t[o[2]..o[3]], &t[o[3]..o[3] + w[2]], h1, h2);
        h2.iter_mut().for_each(|v| *v = v.max(0.0));
        layer(&t[o[4]..o[5]], &t[o[5]..o[5] + w[3]], h2, out);
        softmax(out);
    }
}

/// One sample's output layer in training: the scores `col` as class
/// probabilities `P`, then `P − Y` (the output delta) in place; returns the
/// sample's cross-entropy `−ln P[yi]` (floored at 1e-300 before the log).
#[inline(always)]
fn softmax_delta(col: &mut [f64], yi: usize) -> f64 {
    softmax(col);
    let loss = -col[yi].max(1e-300).ln();
    col[yi] -= 1.0;
    loss
}

/// The scores `out` as class probabilities, in place: `exp(v − max)`, each
/// divided by their sum (added in order).
#[inline(always)]
fn softmax(out: &mut [f64]) {
    let mx = out.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b));
    let mut s = 0.0;
    for v in out.iter_mut() {
        *v = (*v - mx).exp();
        s += *v;
    }
    out.iter_mut().for_each(|v| *v /= s);
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn toy(n: usize, seed: u64) -> TrainSet {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut x = Vec::new();
        let mut y = Vec::new();
        for i in 0..n {
            let c = i % 3;
            let ang = c as f64 * 2.1;
            x.push(ang.cos() + 0.6 * rng.random::<f64>() - 0.3);
            x.push(ang.sin() + 0.6 * rng.random::<f64>() - 0.3);
            x.push(rng.random::<f64>());
            y.push(c);
        }
        TrainSet::new(x, 3, y, 3, (0..n as u32).collect()).unwrap()
    }

    /// The training pass as it was before [`gemm`]: nalgebra's products
    /// (matrixmultiply inside), kept as the reference of the same-bits test.
    mod reference {
        use super::super::*;
        use nalgebra::{DMatrix, DMatrixView, DVectorView};

        pub fn loss_grad(
            data: &TrainSet,
            w: &[usize; 4],
            lambda: f64,
            theta: &[f64],
            grad: &mut [f64],
        ) -> f64 {
            let n = data.len();
            let n0 = w[0];
            let (o, len) = offsets(w);
            let parts: Vec<(f64, Vec<f64>)> = (0..n.div_ceil(CHUNK))
                .into_par_iter()
                .map(|c| {
                    let start = c * CHUNK;
                    let m = CHUNK.min(n - start);
                    let xc = DMatrixView::from_slice(&data.x[start * n0..(start + m) * n0], n0, m);
                    let yc = &data.y[start..start + m];
                    let mut g = vec![0.0; len];
                    let loss = chunk_loss_grad(xc, yc, w, &o, theta, &mut g);
                    (loss, g)
                })
                .collect();
            let chunks = parts.iter().map(|(l, g)| (*l, g.as_slice()));
            sum_chunks(chunks, n, &o, lambda, theta, grad)
        }

        fn chunk_loss_grad(
            x: DMatrixView<'_, f64>,
            y: &[usize],
            w: &[usize; 4],
            o: &[usize; 6],
            theta: &[f64],
            g: &mut [f64],
        ) -> f64 {
            let wv =
                |l: usize| DMatrixView::from_slice(&theta[o[2 * l]..o[2 * l + 1]], w[l + 1], w[l]);
            let bv = |l: usize| {
                DVectorView::from_slice(&theta[o[2 * l + 1]..o[2 * l + 1] + w[l + 1]], w[l + 1])
            };
            let affine = |l: usize, input: &DMatrix<f64>| -> DMatrix<f64> {
                let mut z = wv(l) * input;
                let b = bv(l);
                for mut col in z.column_iter_mut() {
                    col += &b;
                }
                z
            };
            let x = x.into_owned();
            let mut a1 = affine(0, &x);
            a1.apply(|v| *v = v.max(0.0));
            let mut a2 = affine(1, &a1);
            a2.apply(|v| *v = v.max(0.0));
            let mut d3 = affine(2, &a2);
            let mut loss = 0.0;
            for (col, &yi) in d3.as_mut_slice().chunks_exact_mut(w[3]).zip(y) {
                loss += softmax_delta(col, yi);
            }
            let mut put = |l: usize, delta: &DMatrix<f64>, input: &DMatrix<f64>| {
                let gw = delta * input.transpose();
                g[o[2 * l]..o[2 * l + 1]].copy_from_slice(gw.as_slice());
                let gb = delta.column_sum();
                g[o[2 * l + 1]..o[2 * l + 1] + w[l + 1]].copy_from_slice(gb.as_slice());
            };
            put(2, &d3, &a2);
            let mut d2 = wv(2).transpose() * &d3;
            d2.zip_apply(&a2, |d, a| {
                if a <= 0.0 {
                    *d = 0.0;
                }
            });
            put(1, &d2, &a1);
            let mut d1 = wv(1).transpose() * &d2;
            d1.zip_apply(&a1, |d, a| {
                if a <= 0.0 {
                    *d = 0.0;
                }
            });
            put(0, &d1, &x);
            loss
        }
    }

    /// Random features (`n × n0`, roughly centred, some ReLUs clipped) and
    /// labels for the same-bits tests.
    fn random_set(n: usize, n0: usize, nc: usize, seed: u64) -> TrainSet {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let x = (0..n * n0).map(|_| rng.random_range(-1.5..1.5)).collect();
        let y = (0..n).map(|i| i % nc).collect();
        TrainSet::new(x, n0, y, nc, (0..n as u32).collect()).unwrap()
    }

    /// The loss and gradient equal the nalgebra implementation's bit for
    /// bit: the reproduce network (192-286-356-4; first layer K = 192 in
    /// one block, the second's 286 and the deltas' 356 and 1024 in blocks
    /// of 256, tile edges in every dimension) with a last chunk of 3 rows
    /// (nalgebra's small-matrix path everywhere); more than five classes
    /// (the output layer's products blocked too) with last chunks of 6 and
    /// 5 rows; a tiny network. Both the detected and the portable kernel,
    /// and a scratch reused across calls and shapes.
    #[test]
    fn loss_grad_equals_nalgebra_bit_for_bit() {
        let cases = [
            (2 * 1024 + 3, [192, 286, 356, 4]),
            (1024 + 6, [10, 13, 300, 7]),
            (1029, [9, 20, 7, 6]),
            (700, [3, 6, 9, 3]),
        ];
        let detected = gemm::Kernel::detect();
        let mut kernels = vec![detected];
        if detected == gemm::Kernel::Avx2Fma {
            kernels.push(gemm::Kernel::Portable { fused: true });
        }
        let mut scratch = LossScratch::default();
        for (k, &(n, w)) in cases.iter().enumerate() {
            let data = random_set(n, w[0], w[3], 20 + k as u64);
            let (_, len) = offsets(&w);
            let mut rng = ChaCha8Rng::seed_from_u64(30 + k as u64);
            let theta: Vec<f64> = (0..len).map(|_| rng.random_range(-0.3..0.3)).collect();
            let mut want = vec![0.0; len];
            let fw = reference::loss_grad(&data, &w, 1e-3, &theta, &mut want);
            for &kernel in &kernels {
                for _ in 0..2 {
                    let mut got = vec![f64::NAN; len];
                    let f = loss_grad_with(&data, &w, 1e-3, &theta, &mut got, &mut scratch, kernel);
                    assert_eq!(f.to_bits(), fw.to_bits(), "loss, {w:?}, {kernel:?}");
                    let bad = got
                        .iter()
                        .zip(&want)
                        .position(|(a, b)| a.to_bits() != b.to_bits());
                    assert_eq!(bad, None, "gradient, {w:?}, {kernel:?}");
                }
            }
            if k == 0 {
                // The test tells the orders apart: the other multiply-add
                // (fused for unfused) changes bits of the gradient.
                let other = match detected {
                    gemm::Kernel::Avx2Fma => gemm::Kernel::Portable { fused: false },
                    gemm::Kernel::Portable { fused } => gemm::Kernel::Portable { fused: !fused },
                };
                let mut got = vec![0.0; len];
                loss_grad_with(&data, &w, 1e-3, &theta, &mut got, &mut scratch, other);
                assert!(got
                    .iter()
                    .zip(&want)
                    .any(|(a, b)| a.to_bits() != b.to_bits()));
            }
        }
    }

    /// The analytic gradient matches central finite differences (away from
    /// ReLU kinks, which random weights almost surely avoid).
    #[test]
    fn gradient_matches_finite_differences() {
        let data = toy(2500, 3); // > 2 chunks
        let w = layer_widths(3, 2.0, 1.5, 3);
        let (_, len) = offsets(&w);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let theta: Vec<f64> = (0..len).map(|_| rng.random_range(-1.0..1.0)).collect();
        let lambda = 1e-2;
        let mut g = vec![0.0; len];
        let mut ls = LossScratch::default();
        loss_grad(&data, &w, lambda, &theta, &mut g, &mut ls);
        let mut scratch = vec![0.0; len];
        let h = 1e-6;
        let mut worst = 0.0f64;
        for k in 0..len {
            let mut tp = theta.clone();
            tp[k] += h;
            let fp = loss_grad(&data, &w, lambda, &tp, &mut scratch, &mut ls);
            tp[k] -= 2.0 * h;
            let fm = loss_grad(&data, &w, lambda, &tp, &mut scratch, &mut ls);
            let fd = (fp - fm) / (2.0 * h);
            worst = worst.max((fd - g[k]).abs() / (1e-4 + g[k].abs()));
        }
        assert!(worst < 1e-4, "worst relative gradient error {worst}");
    }

    /// Rows scored together (AVX2 build) and one by one (portable build)
    /// agree bit for bit, also for a row count that is not a multiple of
    /// [`ROWS`] and widths over the small-network buffers.
    #[test]
    fn scores_rows_equal_row_by_row_scores() {
        let data = toy(301, 7);
        for (a1, a2) in [(1.5, 1.0), (2.0, 2.0)] {
            let mut m = MlpValidParams(MlpParams::fixed(a1, a2, 1e-4).max_iter(20))
                .fit(&data, &mut ChaCha8Rng::seed_from_u64(2))
                .unwrap();
            if a1 == 2.0 {
                // Wider than 64: the MAX_WIDTH buffers of `scores`.
                let w = layer_widths(3, 2.0, 2.0, 3);
                let w = [w[0], 40, 70, w[3]];
                let (_, len) = offsets(&w);
                let mut rng = ChaCha8Rng::seed_from_u64(4);
                m.widths = w;
                m.theta = (0..len).map(|_| rng.random_range(-1.0..1.0)).collect();
            }
            let n = data.len();
            let mut rows = vec![0.0; n * 3];
            m.scores_rows(&data.x, &mut rows);
            let mut one = [0.0; 3];
            for i in 0..n {
                m.scores(data.row(i), &mut one);
                let want = one.map(f64::to_bits);
                let got: Vec<u64> = rows[i * 3..i * 3 + 3].iter().map(|v| v.to_bits()).collect();
                assert_eq!(got, want, "row {i}");
            }
        }
    }

    /// One feature through a `1-1-1` network (the reproduce's `lda:1` cell:
    /// `round(1.21 x 1) = 1` unit per hidden layer). With a seed whose first
    /// Glorot draw leaves a layer dead on every sample, and with one whose
    /// first fit ends with a dead layer, the fit draws again and learns the
    /// classes instead of their priors (before: one class predicted for
    /// every input, macro-F1 0).
    #[test]
    fn a_dead_start_or_fit_is_drawn_again() {
        let n = 300;
        let x: Vec<f64> = (0..n)
            .map(|i| (i % 3) as f64 - 1.0 + 0.01 * (i % 7) as f64)
            .collect();
        let y: Vec<usize> = (0..n).map(|i| i % 3).collect();
        let data = TrainSet::new(x, 1, y, 3, (0..n as u32).collect()).unwrap();
        let (a1, a2, lambda) = (1.2, 1.0, 1e-5);
        let w = layer_widths(1, a1, a2, 3);
        assert_eq!(w, [1, 1, 1, 3]);
        let (o, len) = offsets(&w);
        let params = MlpParams::fixed(a1, a2, lambda);
        // The first attempt alone: (dead at the start, dead after the fit).
        let first = |seed: u64| {
            let mut theta = vec![0.0; len];
            init_glorot(&mut theta, &w, &o, &mut ChaCha8Rng::seed_from_u64(seed));
            if dead_hidden_layer(&theta, &w, &o, &data) {
                return (true, true);
            }
            train_from(
                &mut theta,
                &data,
                &w,
                lambda,
                &params,
                &mut LossScratch::default(),
            )
            .unwrap();
            (false, dead_hidden_layer(&theta, &w, &o, &data))
        };
        let outcomes: Vec<(u64, (bool, bool))> = (0..60u64).map(|s| (s, first(s))).collect();
        let dead_start = outcomes.iter().find(|o| o.1 .0).expect("a dead start").0;
        let dead_fit = outcomes
            .iter()
            .find(|o| !o.1 .0 && o.1 .1)
            .expect("a fit that dies")
            .0;
        for seed in [dead_start, dead_fit] {
            let m = MlpValidParams(params.clone())
                .fit(&data, &mut ChaCha8Rng::seed_from_u64(seed))
                .unwrap();
            assert!(!dead_hidden_layer(&m.theta, &w, &o, &data), "seed {seed}");
            let mut out = [0.0; 3];
            let predicted: std::collections::BTreeSet<usize> = (0..n)
                .map(|i| {
                    m.scores(data.row(i), &mut out);
                    crate::argmax(&out)
                })
                .collect();
            assert!(
                predicted.len() > 1,
                "seed {seed}: one class for every input"
            );
        }
    }

    #[test]
    fn scores_match_batch_forward_pass() {
        let data = toy(300, 5);
        let m = MlpValidParams(MlpParams::fixed(1.5, 1.0, 1e-4).max_iter(50))
            .fit(&data, &mut ChaCha8Rng::seed_from_u64(1))
            .unwrap();
        let mut out = [0.0; 3];
        m.scores(data.row(0), &mut out);
        assert!((out.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        // The loss from per-row scores equals the batch objective's data term.
        let mut ce = 0.0;
        for i in 0..data.len() {
            m.scores(data.row(i), &mut out);
            ce -= out[data.y[i]].ln();
        }
        ce /= data.len() as f64;
        let mut g = vec![0.0; m.theta.len()];
        let full = loss_grad(
            &data,
            &m.widths,
            0.0,
            &m.theta,
            &mut g,
            &mut LossScratch::default(),
        );
        assert!((ce - full).abs() < 1e-9, "{ce} vs {full}");
    }
}
