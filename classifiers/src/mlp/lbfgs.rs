//! Compact L-BFGS (Nocedal & Wright 2006, algorithm 7.4 two-loop recursion)
//! with a strong-Wolfe line search (algorithms 3.5/3.6, cubic interpolation
//! in the zoom phase).
//!
//! Written by hand on plain `&[f64]` slices: argmin 0.11 would need its
//! math crate on ndarray (a new workspace dependency; its nalgebra backend
//! stops at nalgebra 0.34), copies parameters into its own state types each
//! iteration, and the whole method is ~250 lines here with no allocation per
//! iteration beyond the objective's own.

/// Settings of [`minimize`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct LbfgsSettings {
    /// History length.
    pub memory: usize,
    /// Iteration cap.
    pub max_iter: usize,
    /// Stop when `‖g‖_∞ ≤ gtol`.
    pub gtol: f64,
    /// Stop when `(f_k − f_{k+1}) / max(|f_k|, |f_{k+1}|, 1) ≤ ftol`
    /// (scipy's `factr · eps`).
    pub ftol: f64,
    /// Objective evaluations per line search.
    pub max_ls: usize,
}

impl Default for LbfgsSettings {
    fn default() -> Self {
        LbfgsSettings {
            memory: 10,
            max_iter: 200,
            gtol: 1e-5,
            ftol: 2.220446049250313e-9,
            max_ls: 20,
        }
    }
}

/// Why [`minimize`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stop {
    /// Gradient norm below `gtol`.
    Gradient,
    /// Relative decrease below `ftol`.
    Decrease,
    /// Iteration cap reached.
    MaxIter,
    /// The line search found no acceptable step along steepest descent.
    LineSearch,
}

/// Outcome of [`minimize`].
#[derive(Debug, Clone)]
pub(crate) struct LbfgsResult {
    /// Final objective.
    pub f: f64,
    /// Iterations taken.
    #[cfg_attr(not(test), allow(dead_code))]
    pub iterations: usize,
    /// Objective evaluations.
    #[cfg_attr(not(test), allow(dead_code))]
    pub evaluations: usize,
    /// Stop reason.
    #[cfg_attr(not(test), allow(dead_code))]
    pub stop: Stop,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(u, v)| u * v).sum()
}

/// Minimises `f` from `x` (overwritten with the result); `f(x, g)` returns
/// the objective and writes the gradient into `g`.
pub(crate) fn minimize<F>(mut f: F, x: &mut [f64], s: &LbfgsSettings) -> LbfgsResult
where
    F: FnMut(&[f64], &mut [f64]) -> f64,
{
    let n = x.len();
    let m = s.memory.max(1);
    let mut g = vec![0.0; n];
    let mut fx = f(x, &mut g);
    let mut evaluations = 1;
    let mut sk = vec![vec![0.0; n]; m];
    let mut yk = vec![vec![0.0; n]; m];
    let mut rho = vec![0.0; m];
    let mut alpha_buf = vec![0.0; m];
    let (mut head, mut len) = (0usize, 0usize);
    let mut p = vec![0.0; n];
    let mut x_new = vec![0.0; n];
    let mut g_new = vec![0.0; n];
    let mut iterations = 0;
    let stop = loop {
        if g.iter().fold(0.0f64, |a, v| a.max(v.abs())) <= s.gtol {
            break Stop::Gradient;
        }
        if iterations >= s.max_iter {
            break Stop::MaxIter;
        }
        // Two-loop recursion: p = −H g.
        p.iter_mut().zip(&g).for_each(|(p, g)| *p = -g);
        for k in 0..len {
            let i = (head + m - 1 - k) % m;
            let a = rho[i] * dot(&sk[i], &p);
            alpha_buf[i] = a;
            p.iter_mut().zip(&yk[i]).for_each(|(p, y)| *p -= a * y);
        }
        if len > 0 {
            let i = (head + m - 1) % m;
            let gamma = dot(&sk[i], &yk[i]) / dot(&yk[i], &yk[i]);
            p.iter_mut().for_each(|p| *p *= gamma);
        }
        for k in (0..len).rev() {
            let i = (head + m - 1 - k) % m;
            let b = rho[i] * dot(&yk[i], &p);
            let a = alpha_buf[i];
            p.iter_mut()
                .zip(&sk[i])
                .for_each(|(p, s)| *p += (a - b) * s);
        }
        let mut dphi0 = dot(&g, &p);
        if dphi0 >= 0.0 {
            // Not a descent direction (numerical trouble): restart.
            len = 0;
            p.iter_mut().zip(&g).for_each(|(p, g)| *p = -g);
            dphi0 = dot(&g, &p);
        }
        let a0 = if len == 0 {
            (1.0 / dot(&g, &g).sqrt()).min(1.0)
        } else {
            1.0
        };
        let ls = line_search(
            &mut f, x, fx, dphi0, &p, a0, s.max_ls, &mut x_new, &mut g_new,
        );
        evaluations += ls.evals;
        let Some(f_new) = ls.f else {
            if len > 0 {
                len = 0; // forget the curvature pairs, retry steepest descent
                continue;
            }
            break Stop::LineSearch;
        };
        iterations += 1;
        // Curvature pair.
        let i = head;
        for k in 0..n {
            sk[i][k] = x_new[k] - x[k];
            yk[i][k] = g_new[k] - g[k];
        }
        let sy = dot(&sk[i], &yk[i]);
        if sy > 1e-10 * dot(&yk[i], &yk[i]) {
            rho[i] = 1.0 / sy;
            head = (head + 1) % m;
            len = (len + 1).min(m);
        }
        x.copy_from_slice(&x_new);
        g.copy_from_slice(&g_new);
        let decrease = (fx - f_new) / fx.abs().max(f_new.abs()).max(1.0);
        fx = f_new;
        if decrease <= s.ftol {
            break Stop::Decrease;
        }
    };
    LbfgsResult {
        f: fx,
        iterations,
        evaluations,
        stop,
    }
}

struct LineSearch {
    /// Objective at the accepted point (stored in `x_new`, `g_new`).
    f: Option<f64>,
    evals: usize,
}

/// Minimiser of the cubic interpolating `(a, fa, da)` and `(b, fb, db)`,
/// `None` when it does not exist.
fn cubic_min(a: f64, fa: f64, da: f64, b: f64, fb: f64, db: f64) -> Option<f64> {
    let d1 = da + db - 3.0 * (fa - fb) / (a - b);
    let disc = d1 * d1 - da * db;
    if disc < 0.0 {
        return None;
    }
    let d2 = (b - a).signum() * disc.sqrt();
    let t = b - (b - a) * (db + d2 - d1) / (db - da + 2.0 * d2);
    t.is_finite().then_some(t)
}

#[allow(clippy::too_many_arguments)]
fn line_search<F>(
    f: &mut F,
    x: &[f64],
    f0: f64,
    dphi0: f64,
    p: &[f64],
    a0: f64,
    max_evals: usize,
    x_new: &mut [f64],
    g_new: &mut [f64],
) -> LineSearch
where
    F: FnMut(&[f64], &mut [f64]) -> f64,
{
    const C1: f64 = 1e-4;
    const C2: f64 = 0.9;
    let mut evals = 0;
    let mut phi = |a: f64, x_new: &mut [f64], g_new: &mut [f64], evals: &mut usize| -> (f64, f64) {
        for ((xn, &xi), &pi) in x_new.iter_mut().zip(x).zip(p) {
            *xn = xi + a * pi;
        }
        *evals += 1;
        let fa = f(x_new, g_new);
        (fa, dot(g_new, p))
    };
    // Best Armijo point seen, as a fallback when the curvature condition
    // cannot be met within the budget.
    let (mut a_prev, mut f_prev, mut d_prev) = (0.0, f0, dphi0);
    let mut a = a0;
    let mut bracket = None;
    while evals < max_evals {
        let (fa, da) = phi(a, x_new, g_new, &mut evals);
        if !fa.is_finite() || fa > f0 + C1 * a * dphi0 || (evals > 1 && fa >= f_prev) {
            bracket = Some((a_prev, f_prev, d_prev, a, fa, da));
            break;
        }
        if da.abs() <= -C2 * dphi0 {
            return LineSearch { f: Some(fa), evals };
        }
        if da >= 0.0 {
            bracket = Some((a, fa, da, a_prev, f_prev, d_prev));
            break;
        }
        a_prev = a;
        f_prev = fa;
        d_prev = da;
        a *= 4.0;
    }
    let Some((mut lo, mut flo, mut dlo, mut hi, mut fhi, mut dhi)) = bracket else {
        // Budget spent while still descending: the last point is acceptable.
        return LineSearch {
            f: Some(f_prev),
            evals,
        };
    };
    while evals < max_evals {
        let (l, h) = (lo.min(hi), lo.max(hi));
        let w = h - l;
        let mut a = if fhi.is_finite() {
            cubic_min(lo, flo, dlo, hi, fhi, dhi).unwrap_or(0.5 * (lo + hi))
        } else {
            0.5 * (lo + hi)
        };
        if !(a > l + 0.1 * w && a < h - 0.1 * w) {
            a = 0.5 * (lo + hi);
        }
        let (fa, da) = phi(a, x_new, g_new, &mut evals);
        if !fa.is_finite() || fa > f0 + C1 * a * dphi0 || fa >= flo {
            hi = a;
            fhi = fa;
            dhi = da;
        } else {
            if da.abs() <= -C2 * dphi0 {
                return LineSearch { f: Some(fa), evals };
            }
            if da * (hi - lo) >= 0.0 {
                hi = lo;
                fhi = flo;
                dhi = dlo;
            }
            lo = a;
            flo = fa;
            dlo = da;
        }
        if w < 1e-16 * h.max(1.0) {
            break;
        }
    }
    // Accept the best sufficient-decrease point if there is one.
    if lo > 0.0 && flo < f0 {
        let (fa, _) = phi(lo, x_new, g_new, &mut evals);
        return LineSearch { f: Some(fa), evals };
    }
    LineSearch { f: None, evals }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rosenbrock(x: &[f64], g: &mut [f64]) -> f64 {
        let n = x.len();
        let mut f = 0.0;
        g.iter_mut().for_each(|g| *g = 0.0);
        for i in 0..n - 1 {
            let a = x[i + 1] - x[i] * x[i];
            let b = 1.0 - x[i];
            f += 100.0 * a * a + b * b;
            g[i] += -400.0 * a * x[i] - 2.0 * b;
            g[i + 1] += 200.0 * a;
        }
        f
    }

    #[test]
    fn minimises_rosenbrock() {
        let mut x = vec![-1.2, 1.0, -1.2, 1.0, 0.5];
        let s = LbfgsSettings {
            max_iter: 500,
            gtol: 1e-8,
            ftol: 0.0,
            ..LbfgsSettings::default()
        };
        let r = minimize(rosenbrock, &mut x, &s);
        assert!(r.f < 1e-12, "{r:?}");
        assert_eq!(r.stop, Stop::Gradient);
        for v in &x {
            assert!((v - 1.0).abs() < 1e-5, "{x:?}");
        }
        assert!(r.iterations < 200 && r.evaluations < 400, "{r:?}");
    }

    #[test]
    fn quadratic_in_few_iterations() {
        // f = Σ i x_i², minimum 0 at the origin.
        let mut x = vec![1.0; 8];
        let r = minimize(
            |x, g| {
                let mut f = 0.0;
                for (i, (x, g)) in x.iter().zip(g.iter_mut()).enumerate() {
                    let c = (i + 1) as f64;
                    f += c * x * x;
                    *g = 2.0 * c * x;
                }
                f
            },
            &mut x,
            &LbfgsSettings::default(),
        );
        assert!(r.f < 1e-10, "{r:?}");
        assert!(r.iterations <= 30, "{r:?}");
    }
}
