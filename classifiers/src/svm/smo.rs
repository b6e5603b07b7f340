//! Sequential minimal optimisation for the binary C-SVC dual with a Gaussian
//! kernel.
//!
//! Written by hand (linfa-svm keeps the whole kernel matrix and is far too
//! slow for tuning, see the crate docs). The algorithm is libsvm's `Solver`
//! (Chang & Lin 2011): second-order working-set selection (Fan, Chen & Lin
//! 2005, "WSS 2"), an LRU cache of kernel columns ([`super::cache`]) and
//! shrinking with gradient reconstruction. It solves
//!
//! ```text
//! min_α  ½ αᵀQα − eᵀα   s.t.  yᵀα = 0,  0 ≤ α_i ≤ C_i,   Q_ij = y_i y_j K(x_i, x_j)
//! ```
//!
//! and the decision function is `f(x) = Σ α_i y_i K(x_i, x) − ρ`.

// The solver walks several parallel per-sample arrays by index, as libsvm
// does; iterator chains over five slices would hide the algorithm.
#![allow(clippy::needless_range_loop)]

use super::cache::ColumnCache;

const TAU: f64 = 1e-12;
const LOWER: u8 = 0;
const UPPER: u8 = 1;
const FREE: u8 = 2;

/// Solver settings.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SmoSettings {
    /// Box constraint of the positive class.
    pub c_pos: f64,
    /// Box constraint of the negative class.
    pub c_neg: f64,
    /// Stopping tolerance on the maximal KKT violation (libsvm's `eps`).
    pub eps: f64,
    /// Use shrinking.
    pub shrinking: bool,
    /// Kernel cache budget in bytes.
    pub cache_bytes: usize,
    /// Iteration cap.
    pub max_iter: usize,
}

/// The dual solution, in the caller's sample order.
#[derive(Debug, Clone)]
pub(crate) struct SmoSolution {
    /// Dual variables.
    pub alpha: Vec<f64>,
    /// Offset: `f(x) = Σ α_i y_i K(x_i, x) − rho`.
    pub rho: f64,
    /// Dual objective at the solution.
    #[cfg_attr(not(test), allow(dead_code))]
    pub objective: f64,
    /// SMO iterations taken.
    #[cfg_attr(not(test), allow(dead_code))]
    pub iterations: usize,
}

/// Gaussian-kernel `Q` matrix with a column cache; rows are permuted along
/// with the solver's shrinking swaps.
struct RbfQ {
    x: Vec<f64>,
    d: usize,
    y: Vec<f64>,
    gamma: f64,
    qd: Vec<f64>,
}

/// `exp(x)` for `x ≤ 0` (0 below −708), relative error < 1e-14.
///
/// Range reduction `x = k ln 2 + r`, `|r| ≤ ln 2 / 2`, degree-12 Taylor
/// polynomial, `2^k` assembled from bits. Branch-free and written with
/// float/integer operations the compiler can vectorise, unlike the libm
/// call: the Gaussian kernel's `exp` dominates SMO column fills and SVM
/// scoring.
#[inline(always)]
pub(crate) fn exp_neg(x: f64) -> f64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 · 2^52: rounds to integer
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000); // fdlibm ln2_hi
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76); // fdlibm ln2_lo
    let x = x.max(-708.0);
    let t = x * std::f64::consts::LOG2_E + MAGIC;
    let k = t - MAGIC;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    // Σ r^i / i!, i = 0..=12, Horner.
    let mut p = 1.0 / 479_001_600.0;
    p = p * r + 1.0 / 39_916_800.0;
    p = p * r + 1.0 / 3_628_800.0;
    p = p * r + 1.0 / 362_880.0;
    p = p * r + 1.0 / 40_320.0;
    p = p * r + 1.0 / 5_040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    // Low mantissa bits of t hold k (two's complement): 2^k = (k + 1023) << 52.
    let scale = f64::from_bits((t.to_bits() << 52).wrapping_add(1023u64 << 52));
    p * scale
}

/// Gaussian kernel `exp(−γ‖a − b‖²)` (the reference of the column fill).
#[cfg(test)]
pub(crate) fn rbf(a: &[f64], b: &[f64], gamma: f64) -> f64 {
    let mut s = 0.0;
    for (u, v) in a.iter().zip(b) {
        let t = u - v;
        s += t * t;
    }
    exp_neg(-gamma * s)
}

/// Column `i` of Q, rows `0..len`, through the cache.
fn column<'a>(cache: &'a mut ColumnCache, q: &RbfQ, i: usize, len: usize) -> &'a [f64] {
    let (start, col) = cache.get(i, len);
    if start < len {
        fill_column(q, i, start, col);
    }
    col
}

/// Fills `col[start..]` with `Q_ij = y_i y_j K(x_i, x_j)`, with the AVX2
/// build of the loop when the CPU has it (the same operations in the same
/// order, no fused multiply-adds: bit-identical to the portable build).
fn fill_column(q: &RbfQ, i: usize, start: usize, col: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { fill_column_avx2(q, i, start, col) };
        return;
    }
    fill_column_portable(q, i, start, col);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn fill_column_avx2(q: &RbfQ, i: usize, start: usize, col: &mut [f64]) {
    fill_column_portable(q, i, start, col);
}

/// Blocks of 16 entries: the squared distances first (one row at a time),
/// then the `exp` of the whole block as a vector loop.
#[inline(always)]
fn fill_column_portable(q: &RbfQ, i: usize, start: usize, col: &mut [f64]) {
    const B: usize = 16;
    let d = q.d;
    let xi = &q.x[i * d..(i + 1) * d];
    let yi = q.y[i];
    let end = col.len();
    let rows = &q.x[start * d..end * d];
    let ys = &q.y[start..end];
    for ((cb, xb), yb) in col[start..]
        .chunks_mut(B)
        .zip(rows.chunks(B * d))
        .zip(ys.chunks(B))
    {
        let mut s = [0.0f64; B];
        for (sl, row) in s.iter_mut().zip(xb.chunks_exact(d)) {
            let mut acc = 0.0;
            for (u, v) in xi.iter().zip(row) {
                let t = u - v;
                acc += t * t;
            }
            *sl = acc;
        }
        let mut k = [0.0f64; B];
        for (kl, &sl) in k.iter_mut().zip(&s) {
            *kl = exp_neg(-q.gamma * sl);
        }
        for ((c, &kl), &yj) in cb.iter_mut().zip(&k).zip(yb) {
            *c = yi * yj * kl;
        }
    }
}

impl RbfQ {
    fn swap_index(&mut self, i: usize, j: usize) {
        self.y.swap(i, j);
        self.qd.swap(i, j);
        let d = self.d;
        for k in 0..d {
            self.x.swap(i * d + k, j * d + k);
        }
    }
}

struct Solver {
    q: RbfQ,
    cache: ColumnCache,
    l: usize,
    active_size: usize,
    alpha: Vec<f64>,
    status: Vec<u8>,
    g: Vec<f64>,
    g_bar: Vec<f64>,
    c: Vec<f64>,
    active_set: Vec<usize>,
    eps: f64,
    unshrink: bool,
    qi_buf: Vec<f64>,
}

/// Solves the binary problem on row-major `x` (`d` columns) with labels
/// `y ∈ {−1, +1}` (both present) and `K(a, b) = exp(−γ‖a − b‖²)`.
pub(crate) fn solve_rbf(
    x: &[f64],
    d: usize,
    y: &[f64],
    gamma: f64,
    s: &SmoSettings,
) -> SmoSolution {
    let l = y.len();
    let budget = s.cache_bytes / std::mem::size_of::<f64>();
    let q = RbfQ {
        x: x.to_vec(),
        d,
        y: y.to_vec(),
        gamma,
        qd: vec![1.0; l], // K(x, x) = 1 for the Gaussian kernel
    };
    let c: Vec<f64> = y
        .iter()
        .map(|&v| if v > 0.0 { s.c_pos } else { s.c_neg })
        .collect();
    let mut solver = Solver {
        q,
        cache: ColumnCache::new(l, budget),
        l,
        active_size: l,
        alpha: vec![0.0; l],
        status: vec![LOWER; l],
        g: vec![-1.0; l], // G = Qα + p with α = 0, p = −e
        g_bar: vec![0.0; l],
        c,
        active_set: (0..l).collect(),
        eps: s.eps,
        unshrink: false,
        qi_buf: vec![0.0; l],
    };
    let iterations = solver.run(s.shrinking, s.max_iter);
    let rho = solver.rho();
    let mut alpha = vec![0.0; l];
    let mut objective = 0.0;
    for i in 0..l {
        alpha[solver.active_set[i]] = solver.alpha[i];
        objective += solver.alpha[i] * (solver.g[i] - 1.0);
    }
    SmoSolution {
        alpha,
        rho,
        objective: objective / 2.0,
        iterations,
    }
}

impl Solver {
    fn update_status(&mut self, i: usize) {
        self.status[i] = if self.alpha[i] >= self.c[i] {
            UPPER
        } else if self.alpha[i] <= 0.0 {
            LOWER
        } else {
            FREE
        };
    }

    fn run(&mut self, shrinking: bool, max_iter: usize) -> usize {
        let l = self.l;
        let mut iter = 0usize;
        let mut counter = l.min(1000) + 1;
        while iter < max_iter {
            counter -= 1;
            if counter == 0 {
                counter = l.min(1000);
                if shrinking {
                    self.do_shrinking();
                }
            }
            let (i, j) = match self.select_working_set() {
                Some(ij) => ij,
                None => {
                    // Optimal on the active set: check the whole problem.
                    self.reconstruct_gradient();
                    self.active_size = l;
                    match self.select_working_set() {
                        Some(ij) => {
                            counter = 1; // shrink at next iteration
                            ij
                        }
                        None => break,
                    }
                }
            };
            iter += 1;
            self.step(i, j);
        }
        if self.active_size < l {
            self.reconstruct_gradient();
            self.active_size = l;
        }
        iter
    }

    fn step(&mut self, i: usize, j: usize) {
        let n = self.active_size;
        {
            let qi = column(&mut self.cache, &self.q, i, n);
            self.qi_buf[..n].copy_from_slice(qi);
        }
        let (ci, cj) = (self.c[i], self.c[j]);
        let (old_ai, old_aj) = (self.alpha[i], self.alpha[j]);
        let qd_i = self.q.qd[i];
        let qd_j = self.q.qd[j];
        let qij = self.qi_buf[j];
        let (mut ai, mut aj) = (old_ai, old_aj);
        if self.q.y[i] != self.q.y[j] {
            let mut quad = qd_i + qd_j + 2.0 * qij;
            if quad <= 0.0 {
                quad = TAU;
            }
            let delta = (-self.g[i] - self.g[j]) / quad;
            let diff = ai - aj;
            ai += delta;
            aj += delta;
            if diff > 0.0 {
                if aj < 0.0 {
                    aj = 0.0;
                    ai = diff;
                }
            } else if ai < 0.0 {
                ai = 0.0;
                aj = -diff;
            }
            if diff > ci - cj {
                if ai > ci {
                    ai = ci;
                    aj = ci - diff;
                }
            } else if aj > cj {
                aj = cj;
                ai = cj + diff;
            }
        } else {
            let mut quad = qd_i + qd_j - 2.0 * qij;
            if quad <= 0.0 {
                quad = TAU;
            }
            let delta = (self.g[i] - self.g[j]) / quad;
            let sum = ai + aj;
            ai -= delta;
            aj += delta;
            if sum > ci {
                if ai > ci {
                    ai = ci;
                    aj = sum - ci;
                }
            } else if aj < 0.0 {
                aj = 0.0;
                ai = sum;
            }
            if sum > cj {
                if aj > cj {
                    aj = cj;
                    ai = sum - cj;
                }
            } else if ai < 0.0 {
                ai = 0.0;
                aj = sum;
            }
        }
        self.alpha[i] = ai;
        self.alpha[j] = aj;
        let (dai, daj) = (ai - old_ai, aj - old_aj);
        {
            let qj = column(&mut self.cache, &self.q, j, n);
            let qi = &self.qi_buf[..n];
            for ((g, &a), &b) in self.g[..n].iter_mut().zip(qi).zip(qj) {
                *g += a * dai + b * daj;
            }
        }
        let ui = self.status[i] == UPPER;
        let uj = self.status[j] == UPPER;
        self.update_status(i);
        self.update_status(j);
        let l = self.l;
        if ui != (self.status[i] == UPPER) {
            let sign = if ui { -ci } else { ci };
            let qi = column(&mut self.cache, &self.q, i, l);
            for (gb, &v) in self.g_bar.iter_mut().zip(qi) {
                *gb += sign * v;
            }
        }
        if uj != (self.status[j] == UPPER) {
            let sign = if uj { -cj } else { cj };
            let qj = column(&mut self.cache, &self.q, j, l);
            for (gb, &v) in self.g_bar.iter_mut().zip(qj) {
                *gb += sign * v;
            }
        }
    }

    /// WSS 2 of Fan, Chen & Lin (2005); `None` when the KKT violation is
    /// below `eps`.
    fn select_working_set(&mut self) -> Option<(usize, usize)> {
        let n = self.active_size;
        let mut gmax = f64::NEG_INFINITY;
        let mut gmax2 = f64::NEG_INFINITY;
        let mut gmax_idx = usize::MAX;
        let mut gmin_idx = usize::MAX;
        let mut obj_diff_min = f64::INFINITY;
        for t in 0..n {
            if self.q.y[t] > 0.0 {
                if self.status[t] != UPPER && -self.g[t] >= gmax {
                    gmax = -self.g[t];
                    gmax_idx = t;
                }
            } else if self.status[t] != LOWER && self.g[t] >= gmax {
                gmax = self.g[t];
                gmax_idx = t;
            }
        }
        if gmax_idx == usize::MAX {
            return None;
        }
        let i = gmax_idx;
        let yi = self.q.y[i];
        let qd_i = self.q.qd[i];
        let qi = column(&mut self.cache, &self.q, i, n);
        for j in 0..n {
            let gj = self.g[j];
            if self.q.y[j] > 0.0 {
                if self.status[j] != LOWER {
                    let grad_diff = gmax + gj;
                    if gj >= gmax2 {
                        gmax2 = gj;
                    }
                    if grad_diff > 0.0 {
                        let quad = qd_i + self.q.qd[j] - 2.0 * yi * qi[j];
                        let obj = -(grad_diff * grad_diff) / if quad > 0.0 { quad } else { TAU };
                        if obj <= obj_diff_min {
                            gmin_idx = j;
                            obj_diff_min = obj;
                        }
                    }
                }
            } else if self.status[j] != UPPER {
                let grad_diff = gmax - gj;
                if -gj >= gmax2 {
                    gmax2 = -gj;
                }
                if grad_diff > 0.0 {
                    let quad = qd_i + self.q.qd[j] + 2.0 * yi * qi[j];
                    let obj = -(grad_diff * grad_diff) / if quad > 0.0 { quad } else { TAU };
                    if obj <= obj_diff_min {
                        gmin_idx = j;
                        obj_diff_min = obj;
                    }
                }
            }
        }
        if gmax + gmax2 < self.eps || gmin_idx == usize::MAX {
            None
        } else {
            Some((i, gmin_idx))
        }
    }

    fn be_shrunk(&self, i: usize, gmax1: f64, gmax2: f64) -> bool {
        let pos = self.q.y[i] > 0.0;
        match self.status[i] {
            UPPER => {
                if pos {
                    -self.g[i] > gmax1
                } else {
                    -self.g[i] > gmax2
                }
            }
            LOWER => {
                if pos {
                    self.g[i] > gmax2
                } else {
                    self.g[i] > gmax1
                }
            }
            _ => false,
        }
    }

    fn do_shrinking(&mut self) {
        let mut gmax1 = f64::NEG_INFINITY; // max −y_i G_i over I_up
        let mut gmax2 = f64::NEG_INFINITY; // max  y_i G_i over I_low
        for i in 0..self.active_size {
            let g = self.g[i];
            if self.q.y[i] > 0.0 {
                if self.status[i] != UPPER {
                    gmax1 = gmax1.max(-g);
                }
                if self.status[i] != LOWER {
                    gmax2 = gmax2.max(g);
                }
            } else {
                if self.status[i] != UPPER {
                    gmax2 = gmax2.max(-g);
                }
                if self.status[i] != LOWER {
                    gmax1 = gmax1.max(g);
                }
            }
        }
        if !self.unshrink && gmax1 + gmax2 <= self.eps * 10.0 {
            self.unshrink = true;
            self.reconstruct_gradient();
            self.active_size = self.l;
        }
        let mut i = 0;
        while i < self.active_size {
            if self.be_shrunk(i, gmax1, gmax2) {
                self.active_size -= 1;
                while self.active_size > i {
                    if !self.be_shrunk(self.active_size, gmax1, gmax2) {
                        self.swap_index(i, self.active_size);
                        break;
                    }
                    self.active_size -= 1;
                }
            }
            i += 1;
        }
    }

    fn swap_index(&mut self, i: usize, j: usize) {
        self.cache.swap_index(i, j);
        self.q.swap_index(i, j);
        self.alpha.swap(i, j);
        self.status.swap(i, j);
        self.g.swap(i, j);
        self.g_bar.swap(i, j);
        self.c.swap(i, j);
        self.active_set.swap(i, j);
    }

    fn reconstruct_gradient(&mut self) {
        let (n, l) = (self.active_size, self.l);
        if n == l {
            return;
        }
        for j in n..l {
            self.g[j] = self.g_bar[j] - 1.0;
        }
        let nr_free = (0..n).filter(|&j| self.status[j] == FREE).count();
        if nr_free * l > 2 * n * (l - n) {
            for i in n..l {
                let qi = column(&mut self.cache, &self.q, i, n);
                let mut acc = 0.0;
                for j in 0..n {
                    if self.status[j] == FREE {
                        acc += self.alpha[j] * qi[j];
                    }
                }
                self.g[i] += acc;
            }
        } else {
            for i in 0..n {
                if self.status[i] == FREE {
                    let ai = self.alpha[i];
                    let qi = column(&mut self.cache, &self.q, i, l);
                    for j in n..l {
                        self.g[j] += ai * qi[j];
                    }
                }
            }
        }
    }

    fn rho(&self) -> f64 {
        let mut nr_free = 0usize;
        let mut ub = f64::INFINITY;
        let mut lb = f64::NEG_INFINITY;
        let mut sum_free = 0.0;
        for i in 0..self.active_size {
            let yg = self.q.y[i] * self.g[i];
            let pos = self.q.y[i] > 0.0;
            match self.status[i] {
                UPPER => {
                    if pos {
                        lb = lb.max(yg);
                    } else {
                        ub = ub.min(yg);
                    }
                }
                LOWER => {
                    if pos {
                        ub = ub.min(yg);
                    } else {
                        lb = lb.max(yg);
                    }
                }
                _ => {
                    nr_free += 1;
                    sum_free += yg;
                }
            }
        }
        if nr_free > 0 {
            sum_free / nr_free as f64
        } else {
            (ub + lb) / 2.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blocked (and AVX2) column fill gives exactly `y_i y_j K(x_i, x_j)`
    /// entry by entry, for any start and a length that is not a multiple of
    /// the block.
    #[test]
    fn column_fill_equals_entrywise_kernel() {
        let (l, d) = (53, 3);
        let x: Vec<f64> = (0..l * d)
            .map(|v| ((v * 37 % 101) as f64) / 25.0 - 2.0)
            .collect();
        let y: Vec<f64> = (0..l)
            .map(|i| if i % 3 == 0 { 1.0 } else { -1.0 })
            .collect();
        let q = RbfQ {
            x: x.clone(),
            d,
            y: y.clone(),
            gamma: 0.7,
            qd: vec![1.0; l],
        };
        for (i, start, len) in [(0, 0, l), (5, 17, l), (52, 3, 40), (9, 0, 1)] {
            let mut col = vec![f64::NAN; len];
            col[..start.min(len)].fill(0.0);
            fill_column(&q, i, start, &mut col);
            for j in start..len {
                let want = y[i] * y[j] * rbf(&x[i * d..(i + 1) * d], &x[j * d..(j + 1) * d], 0.7);
                assert_eq!(col[j].to_bits(), want.to_bits(), "i {i} j {j}");
            }
        }
    }

    #[test]
    fn exp_neg_matches_std() {
        let mut worst = 0.0f64;
        for i in 0..200_000 {
            let x = -(i as f64) * 708.0 / 200_000.0;
            let (a, b) = (exp_neg(x), x.exp());
            worst = worst.max((a - b).abs() / b);
        }
        assert!(worst < 1e-14, "worst relative error {worst}");
        assert_eq!(exp_neg(0.0), 1.0);
        assert!(exp_neg(-1e6) < 1e-300 && exp_neg(-1e6) >= 0.0);
    }

    fn settings(c: f64) -> SmoSettings {
        SmoSettings {
            c_pos: c,
            c_neg: c,
            eps: 1e-6,
            shrinking: true,
            cache_bytes: 1 << 20,
            max_iter: 100_000,
        }
    }

    /// Two points x = ±1 (1-D), y = ±1, K(x,z) = exp(−γ(x−z)²). By symmetry
    /// α₁ = α₂ = α, ρ = 0; the dual ½·α²·2(1 − k) − 2α with k = e^{−4γ}
    /// gives α = 1/(1 − k) when that is ≤ C, else α = C.
    #[test]
    fn two_points_match_hand_solution() {
        let x = [1.0, -1.0];
        let y = [1.0, -1.0];
        for &(gamma, c) in &[(0.5, 10.0), (0.1, 10.0), (0.1, 1.0)] {
            let sol = solve_rbf(&x, 1, &y, gamma, &settings(c));
            let k = (-4.0f64 * gamma).exp();
            let a = (1.0 / (1.0 - k)).min(c);
            assert!((sol.alpha[0] - a).abs() < 1e-6, "{:?} vs {a}", sol.alpha);
            assert!((sol.alpha[1] - a).abs() < 1e-6);
            assert!(sol.rho.abs() < 1e-9);
            // Unbounded: both points on the margin, f(x_i) = y_i.
            if a < c {
                let f0 = a * (1.0 - k) - sol.rho;
                assert!((f0 - 1.0).abs() < 1e-6);
            }
        }
    }

    /// Overlapping 2-D blobs: the solution must satisfy the KKT conditions
    /// (free α on the margin, bounded ones on the right side), `yᵀα = 0`,
    /// and shrinking, a tiny cache or none must not change it.
    #[test]
    fn kkt_conditions_hold_and_shrinking_is_exact() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let n = 300;
        let mut x = Vec::new();
        let mut y = Vec::new();
        for i in 0..n {
            let c = if i % 2 == 0 { 1.0 } else { -1.0 };
            x.push(c * 0.7 + rng.random::<f64>() * 2.0 - 1.0);
            x.push(rng.random::<f64>() * 2.0 - 1.0);
            y.push(c);
        }
        let (gamma, c) = (0.8, 2.0);
        let mut s = settings(c);
        s.eps = 1e-5;
        let sol = solve_rbf(&x, 2, &y, gamma, &s);
        assert!(sol.iterations > 0);
        let f = |k: usize| -> f64 {
            (0..n)
                .map(|i| {
                    sol.alpha[i] * y[i] * rbf(&x[2 * i..2 * i + 2], &x[2 * k..2 * k + 2], gamma)
                })
                .sum::<f64>()
                - sol.rho
        };
        let sum: f64 = sol.alpha.iter().zip(&y).map(|(a, y)| a * y).sum();
        assert!(sum.abs() < 1e-9);
        let mut n_free = 0;
        for k in 0..n {
            let a = sol.alpha[k];
            assert!((-1e-12..=c + 1e-12).contains(&a));
            let m = y[k] * f(k);
            if a > 1e-8 && a < c - 1e-8 {
                n_free += 1;
                assert!((m - 1.0).abs() < 1e-3, "free α {a} with margin {m}");
            } else if a <= 1e-8 {
                assert!(m > 1.0 - 1e-3, "α = 0 with margin {m}");
            } else {
                assert!(m < 1.0 + 1e-3, "α = C with margin {m}");
            }
        }
        assert!(n_free > 0);
        // Objective recomputed from scratch.
        let mut obj = 0.0;
        for i in 0..n {
            for j in 0..n {
                obj += 0.5
                    * sol.alpha[i]
                    * sol.alpha[j]
                    * y[i]
                    * y[j]
                    * rbf(&x[2 * i..2 * i + 2], &x[2 * j..2 * j + 2], gamma);
            }
            obj -= sol.alpha[i];
        }
        assert!((obj - sol.objective).abs() < 1e-6 * obj.abs().max(1.0));
        for (shrinking, cache) in [(false, 1 << 20), (true, 0)] {
            s.shrinking = shrinking;
            s.cache_bytes = cache;
            let other = solve_rbf(&x, 2, &y, gamma, &s);
            assert!((other.objective - sol.objective).abs() < 1e-6 * obj.abs().max(1.0));
            assert!((other.rho - sol.rho).abs() < 1e-3);
        }
    }
}
