//! Sliding-window statistics of a stream of base-signal rows: the features
//! of paper Table 1 (min, max, mean, std of every signal and of its first
//! derivative over the last `W` samples) updated in O(signals) per sample.
//!
//! Written by hand: no well-kept crate does sliding min/max/mean/std over
//! many channels at once without allocating per sample.
//!
//! # Scheme
//!
//! The stream is cut into *blocks* of `W` samples aligned with its first
//! full window: window ends `e = W, 2W, 3W, …` are *anchors*. At an anchor
//! the window is exactly one block, and [`WindowStream`] recomputes
//! everything from its ring buffer in one pass:
//!
//! * mean and standard deviation with the same shifted-sum arithmetic as the
//!   batch [`crate::features::window_features`] (so at anchors the two agree
//!   bit for bit, which a unit test checks);
//! * suffix minima and maxima of the block (van Herk / Gil-Werman).
//!
//! Between anchors (`W - 1` samples) each new row
//!
//! * updates mean and the sum of squared deviations `M2` by the sliding
//!   Welford step (`δ = x_new - x_old`, `mean += δ / W`,
//!   `M2 += δ ((x_new - mean_new) + (x_old - mean_old))`);
//! * updates running prefix minima/maxima of the current block; the window
//!   minimum is `min(suffix_min[window start], prefix_min)` (the window is
//!   the tail of the previous block plus the head of the current one).
//!
//! (The unit tests bound the difference to a from-scratch batch window by
//! `1e-12` times the window's magnitude; min and max are exact.)
//!
//! All of it is branch free over the channels (vectorisable), so a sample
//! costs O(signals); once per `W` samples the anchor pass costs O(W
//! signals). Rounding error of the sliding sums is bounded because it never
//! lives longer than `W - 1` steps; a window whose channel is constant
//! (min = max) reports std 0 and mean = min exactly.
//!
//! # Online equals offline
//!
//! The state after an anchor depends only on the `W + 1` rows that end
//! there, so the features of the window ending at `e` are a deterministic
//! function of rows `a - W ..= e`, `a` the last anchor `≤ e`. The offline
//! path ([`crate::features::features_at`]) replays exactly those rows
//! through the same type, the online recognizer pushes them one by one:
//! same operations in the same order, hence the same bits.

use crate::{Error, Result};

#[inline(always)]
fn fmin(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

#[inline(always)]
fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// Sliding-window features of a stream of base-signal rows (see the module
/// doc). Buffers are allocated once in [`WindowStream::new`]; pushing and
/// reading features never allocate.
#[derive(Debug, Clone)]
pub struct WindowStream {
    s: usize,
    w: usize,
    rate_hz: f64,
    inv_n: f64,
    /// Rows pushed since the last reset.
    count: usize,
    /// The last pushed base row (for the derivative).
    last_x: Vec<f64>,
    /// Slot `t % W`: channels `[x_t (S) | d_t (S)]` of row `t`.
    ring: Vec<f64>,
    /// Suffix minima/maxima of the last completed block, by slot.
    suf_min: Vec<f64>,
    suf_max: Vec<f64>,
    /// Prefix minima/maxima of the current block (empty at an anchor).
    pre_min: Vec<f64>,
    pre_max: Vec<f64>,
    mean: Vec<f64>,
    m2: Vec<f64>,
    /// Scratch: the channels of the newest row.
    new: Vec<f64>,
    /// Scratch: min, max, mean, std per channel.
    stats: Vec<f64>,
}

impl WindowStream {
    /// A stream of rows of `n_signals` base signals, windows of `window`
    /// samples, derivatives scaled by `rate_hz`.
    pub fn new(n_signals: usize, window: usize, rate_hz: f64) -> Result<Self> {
        if n_signals == 0 {
            return Err(Error::param("n_signals", "must be at least 1"));
        }
        if !(2..=100_000).contains(&window) {
            return Err(Error::param(
                "window",
                format!("must be 2..=100000 samples, found {window}"),
            ));
        }
        if !(rate_hz > 0.0 && rate_hz.is_finite()) {
            return Err(Error::param(
                "rate_hz",
                format!("must be > 0, found {rate_hz}"),
            ));
        }
        let c = 2 * n_signals;
        Ok(WindowStream {
            s: n_signals,
            w: window,
            rate_hz,
            inv_n: 1.0 / window as f64,
            count: 0,
            last_x: vec![0.0; n_signals],
            ring: vec![0.0; window * c],
            suf_min: vec![0.0; window * c],
            suf_max: vec![0.0; window * c],
            pre_min: vec![f64::INFINITY; c],
            pre_max: vec![f64::NEG_INFINITY; c],
            mean: vec![0.0; c],
            m2: vec![0.0; c],
            new: vec![0.0; c],
            stats: vec![0.0; 4 * c],
        })
    }

    /// Number of base signals per row.
    #[must_use]
    pub fn n_signals(&self) -> usize {
        self.s
    }

    /// Window length in samples.
    #[must_use]
    pub fn window(&self) -> usize {
        self.w
    }

    /// Rows pushed since the last reset.
    #[must_use]
    pub fn len(&self) -> usize {
        self.count
    }

    /// True before the first push.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// True once a whole window (and the row before it) has been pushed.
    #[must_use]
    pub fn is_full(&self) -> bool {
        self.count > self.w
    }

    /// Forgets all rows.
    pub fn reset(&mut self) {
        self.count = 0;
    }

    /// Pushes one base row (`n_signals` values); returns [`Self::is_full`].
    pub fn push(&mut self, x: &[f64]) -> bool {
        let (s, w) = (self.s, self.w);
        let c = 2 * s;
        assert_eq!(x.len(), s, "row length");
        let t = self.count;
        self.count += 1;
        let (nx, nd) = self.new.split_at_mut(s);
        nx.copy_from_slice(x);
        if t == 0 {
            nd.fill(0.0); // row 0 is never inside a window
        } else {
            for ((d, &xv), &lv) in nd.iter_mut().zip(x).zip(&self.last_x) {
                *d = (xv - lv) * self.rate_hz;
            }
        }
        self.last_x.copy_from_slice(x);
        let slot = t % w;
        let ring = &mut self.ring[slot * c..(slot + 1) * c];
        if t < w {
            ring.copy_from_slice(&self.new);
            return false;
        }
        if slot == 0 {
            ring.copy_from_slice(&self.new);
            self.anchor();
            return true;
        }
        // Sliding step: `ring` holds row t - W, which leaves the window.
        let inv_n = self.inv_n;
        for (((((o, &xn), mean), m2), pmin), pmax) in ring
            .iter_mut()
            .zip(&self.new)
            .zip(&mut self.mean)
            .zip(&mut self.m2)
            .zip(&mut self.pre_min)
            .zip(&mut self.pre_max)
        {
            let xo = *o;
            let delta = xn - xo;
            let mn = *mean + delta * inv_n;
            *m2 += delta * ((xn - mn) + (xo - *mean));
            *mean = mn;
            *pmin = fmin(xn, *pmin);
            *pmax = fmax(xn, *pmax);
            *o = xn;
        }
        true
    }

    /// Exact recomputation over the ring, which holds exactly one block.
    fn anchor(&mut self) {
        let (s, w) = (self.s, self.w);
        let c = 2 * s;
        let n = w as f64;
        // Time order of the block: slots 1, 2, …, W - 1, 0.
        let row = |i: usize| (i % w) * c;
        // Shifted sums, as in `window_features` (shift = first value).
        let first = row(1);
        let (sm, sq) = (&mut self.pre_min, &mut self.pre_max); // reused as sums
        sm.fill(0.0);
        sq.fill(0.0);
        for i in 2..=w {
            let r = row(i);
            shifted_sums(&self.ring[r..r + c], &self.ring[first..first + c], sm, sq);
        }
        for ((((mean, m2), &a), &b), &sh) in self
            .mean
            .iter_mut()
            .zip(&mut self.m2)
            .zip(sm.iter())
            .zip(sq.iter())
            .zip(&self.ring[first..first + c])
        {
            let m = a / n;
            *mean = sh + m;
            *m2 = b - a * m;
        }
        // Suffix minima/maxima, newest to oldest.
        let last = row(w);
        self.suf_min[last..last + c].copy_from_slice(&self.ring[last..last + c]);
        self.suf_max[last..last + c].copy_from_slice(&self.ring[last..last + c]);
        for i in (1..w).rev() {
            let (r, nr) = (row(i), row(i + 1));
            let v = &self.ring[r..r + c];
            let (dmin, nmin) = two_rows(&mut self.suf_min, r, nr, c);
            for ((d, &n), &x) in dmin.iter_mut().zip(nmin).zip(v) {
                *d = fmin(x, n);
            }
            let (dmax, nmax) = two_rows(&mut self.suf_max, r, nr, c);
            for ((d, &n), &x) in dmax.iter_mut().zip(nmax).zip(v) {
                *d = fmax(x, n);
            }
        }
        self.pre_min.fill(f64::INFINITY);
        self.pre_max.fill(f64::NEG_INFINITY);
    }

    /// Writes the `8 * n_signals` features of the current window into
    /// `out`, in [`crate::FeatureParams::feature_names`] order; `None`
    /// (and `out` untouched) until [`Self::is_full`].
    pub fn features(&mut self, out: &mut [f64]) -> Option<()> {
        if !self.is_full() {
            return None;
        }
        let s = self.s;
        let c = 2 * s;
        assert_eq!(out.len(), 8 * s, "feature row length");
        let start = (self.count % self.w) * c; // slot of the oldest row
        let inv_dof = 1.0 / (self.w as f64 - 1.0);
        // Channel-major pass (vectorisable: the square roots and divisions
        // dominate), then interleave into feature order.
        let (fmn, rest) = self.stats.split_at_mut(c);
        let (fmx, rest) = rest.split_at_mut(c);
        let (fme, fsd) = rest.split_at_mut(c);
        channel_stats(
            [
                &self.suf_min[start..start + c],
                &self.suf_max[start..start + c],
            ],
            [&self.pre_min, &self.pre_max],
            [&self.mean, &self.m2],
            inv_dof,
            fmn,
            fmx,
            fme,
            fsd,
        );
        for (j, o) in out.chunks_exact_mut(8).enumerate() {
            let (a, b) = (j, s + j); // d0 and d1 channels of signal j
            o.copy_from_slice(&[
                fmn[a], fmx[a], fme[a], fsd[a], fmn[b], fmx[b], fme[b], fsd[b],
            ]);
        }
        Some(())
    }
}

/// `sm += v - sh`, `sq += (v - sh)²` (a function of its own so that the
/// outputs are known not to alias the inputs: it vectorises).
fn shifted_sums(v: &[f64], sh: &[f64], sm: &mut [f64], sq: &mut [f64]) {
    for (((&v, &sh), a), b) in v.iter().zip(sh).zip(sm.iter_mut()).zip(sq.iter_mut()) {
        let d = v - sh;
        *a += d;
        *b += d * d;
    }
}

/// Rows `r` (mutable) and `nr` (`r != nr`) of width `c` of one buffer.
fn two_rows(buf: &mut [f64], r: usize, nr: usize, c: usize) -> (&mut [f64], &[f64]) {
    if r < nr {
        let (lo, hi) = buf.split_at_mut(nr);
        (&mut lo[r..r + c], &hi[..c])
    } else {
        let (lo, hi) = buf.split_at_mut(r);
        (&mut hi[..c], &lo[nr..nr + c])
    }
}

/// Per channel: window min, max, mean, std. A separate function so that
/// the output slices are known not to alias the inputs (then it
/// vectorises; in `features` they all hang off `self`).
#[allow(clippy::too_many_arguments)]
#[inline]
fn channel_stats(
    [smin, smax]: [&[f64]; 2],
    [pmin, pmax]: [&[f64]; 2],
    [mean, m2]: [&[f64]; 2],
    inv_dof: f64,
    fmn: &mut [f64],
    fmx: &mut [f64],
    fme: &mut [f64],
    fsd: &mut [f64],
) {
    let c = fmn.len();
    let (smin, smax, pmin, pmax) = (&smin[..c], &smax[..c], &pmin[..c], &pmax[..c]);
    let (mean, m2) = (&mean[..c], &m2[..c]);
    let (fmx, fme, fsd) = (&mut fmx[..c], &mut fme[..c], &mut fsd[..c]);
    let stat = |mn: f64, mx: f64, mean: f64, m2: f64| {
        let constant = mn == mx;
        let sd = fmax(m2 * inv_dof, 0.0).sqrt();
        (
            if constant { mn } else { mean },
            if constant { 0.0 } else { sd },
        )
    };
    for (((((((((omn, omx), ome), osd), a), b), pa), pb), me), q) in fmn
        .iter_mut()
        .zip(fmx.iter_mut())
        .zip(fme.iter_mut())
        .zip(fsd.iter_mut())
        .zip(smin)
        .zip(smax)
        .zip(pmin)
        .zip(pmax)
        .zip(mean)
        .zip(m2)
    {
        let mn = fmin(*a, *pa);
        let mx = fmax(*b, *pb);
        let (e, d) = stat(mn, mx, *me, *q);
        *omn = mn;
        *omx = mx;
        *ome = e;
        *osd = d;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::features::{window_features, WindowScratch};

    fn signal(t: usize, j: usize) -> f64 {
        let t = t as f64;
        match j {
            0 => (t * 0.37).sin() * 3.0 + 100.0,
            1 => (t * 0.05).cos() * 1e-3,
            2 => {
                if t < 130.0 {
                    t * 0.5
                } else {
                    2.0
                }
            }
            _ => ((t * 1.7).sin() * 1e4).fract(),
        }
    }

    fn rows(n: usize, s: usize) -> Vec<f64> {
        (0..n)
            .flat_map(|t| (0..s).map(move |j| signal(t, j)))
            .collect()
    }

    #[test]
    fn matches_batch_bitwise_at_anchors_and_closely_between() {
        let s = 4;
        for w in [2, 3, 7, 60] {
            let m = rows(400, s);
            let mut st = WindowStream::new(s, w, 200.0).unwrap();
            let mut scratch = WindowScratch::new(s);
            let (mut a, mut b) = (vec![0.0; 8 * s], vec![0.0; 8 * s]);
            for e in 0..400 {
                let full = st.push(&m[e * s..(e + 1) * s]);
                assert_eq!(full, e >= w);
                if !full {
                    assert!(st.features(&mut a).is_none());
                    continue;
                }
                st.features(&mut a).unwrap();
                window_features(&m[(e - w) * s..(e + 1) * s], s, 200.0, &mut scratch, &mut b);
                for (f, (x, y)) in a.iter().zip(&b).enumerate() {
                    if e % w == 0 {
                        assert_eq!(x, y, "w {w} e {e} feature {f}: anchor must be exact");
                    } else {
                        // min/max are exact everywhere; sums to rounding
                        let j = f / 8;
                        let scale = (0..=w)
                            .map(|t| m[(e - t) * s + j].abs())
                            .fold(1.0, f64::max)
                            * if f % 8 >= 4 { 400.0 } else { 1.0 };
                        let tol = if f % 4 < 2 { 0.0 } else { 1e-12 * scale };
                        assert!(
                            (x - y).abs() <= tol,
                            "w {w} e {e} feature {f}: {x} vs {y} (tol {tol})"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn constant_stretch_after_motion_has_zero_std() {
        let s = 4;
        let w = 60;
        let m = rows(400, s);
        let mut st = WindowStream::new(s, w, 200.0).unwrap();
        let mut out = vec![0.0; 8 * s];
        for e in 0..400 {
            st.push(&m[e * s..(e + 1) * s]);
            if e >= 131 + w {
                st.features(&mut out).unwrap();
                // signal 2 is constant 2.0 from t = 130 on
                assert_eq!(&out[16..24], &[2.0, 2.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
            }
        }
    }

    #[test]
    fn reset_restarts_and_bad_params_are_refused() {
        let s = 4;
        let m = rows(100, s);
        let mut st = WindowStream::new(s, 5, 200.0).unwrap();
        let mut a = vec![0.0; 8 * s];
        let mut b = vec![0.0; 8 * s];
        for e in 0..50 {
            st.push(&m[e * s..(e + 1) * s]);
        }
        st.features(&mut a).unwrap();
        st.reset();
        assert!(!st.is_full());
        for e in 0..50 {
            st.push(&m[e * s..(e + 1) * s]);
        }
        st.features(&mut b).unwrap();
        assert_eq!(a, b);
        assert!(WindowStream::new(s, 1, 200.0).is_err());
        assert!(WindowStream::new(0, 5, 200.0).is_err());
        assert!(WindowStream::new(s, 5, 0.0).is_err());
    }
}
