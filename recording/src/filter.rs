//! The signal processing of the importer and of the simulator's
//! motion-capture model, written by hand (no well-kept Rust crate offers
//! zero-phase filtering of short `f64` series with these exact, documented
//! designs; each piece is a few lines and unit-tested here). This is the one
//! implementation of the mocap velocity filter in the workspace: `sim`'s
//! sensor chain calls [`mocap_velocity`] on its noisy logged positions and
//! the import calls it on resampled positions, so both paths give the same
//! velocity for the same positions (tested in `sim`).
//!
//! - [`Butterworth2`]: a 2nd-order Butterworth low-pass (bilinear transform
//!   with pre-warping), run causally ([`Butterworth2::filter`]) or forward and
//!   backward ([`Butterworth2::filtfilt`], zero phase, squared magnitude).
//! - [`central_difference`]: the derivative of a series on its own (possibly
//!   jittered) time stamps.
//! - [`mocap_velocity`]: the motion-capture velocity model — positions
//!   low-passed by [`Butterworth2`] at [`VelocityFilterParams::cutoff_hz`],
//!   then differentiated by central difference.
//! - [`AntiAlias`]: a linear-phase windowed-sinc FIR (Blackman window) used
//!   before downsampling, applied centred (zero phase).
//! - [`resample_linear`]: linear interpolation onto a uniform grid.

use serde::{Deserialize, Serialize};

/// The motion-capture velocity filter: positions are low-passed by a
/// 2nd-order Butterworth filter with cutoff `cutoff_hz`, then differentiated
/// by central difference (the usual biomechanics pipeline, Winter 2009,
/// "Biomechanics and Motor Control of Human Movement", ch. 3; paper section
/// 3.1 logs velocity from motion capture). `zero_phase = true` runs the
/// low-pass forward and backward (no lag; what an offline pipeline does);
/// `false` runs it causally, as an online pipeline must.
///
/// The default (8 Hz, zero phase) is the simulator's motion-capture model
/// (`sim::SensorNoise::velocity_cutoff_hz`, applied at the log rate): the
/// simulator calls [`mocap_velocity`] with these parameters, so imported and
/// simulated velocities go through the same filter, padding included.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VelocityFilterParams {
    /// Cutoff frequency of the position low-pass, Hz.
    pub cutoff_hz: f64,
    /// Run the low-pass forward and backward (zero phase) instead of causally.
    pub zero_phase: bool,
}

impl Default for VelocityFilterParams {
    fn default() -> Self {
        Self {
            cutoff_hz: 8.0,
            zero_phase: true,
        }
    }
}

/// A 2nd-order Butterworth low-pass section in transposed direct form II.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Butterworth2 {
    b: [f64; 3],
    a: [f64; 2],
    /// Samples of end extension for [`Butterworth2::filtfilt`]: three time
    /// constants of the cutoff, `3 fs / fc`.
    pad: usize,
}

impl Butterworth2 {
    /// Designs the low-pass for cutoff `fc` (Hz, -3 dB) at sample rate `fs`
    /// (Hz) by the bilinear transform with the cutoff pre-warped.
    ///
    /// Returns `None` unless `0 < fc < fs / 2`.
    #[must_use]
    pub fn lowpass(fc: f64, fs: f64) -> Option<Self> {
        if !(fc > 0.0 && fs > 0.0 && fc < 0.5 * fs && fc.is_finite() && fs.is_finite()) {
            return None;
        }
        let k = (std::f64::consts::PI * fc / fs).tan();
        let k2 = k * k;
        let s2 = std::f64::consts::SQRT_2;
        let norm = 1.0 / (1.0 + s2 * k + k2);
        let b0 = k2 * norm;
        Some(Self {
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k2 - 1.0) * norm, (1.0 - s2 * k + k2) * norm],
            pad: (3.0 * fs / fc).ceil() as usize,
        })
    }

    /// Gain at frequency `f` (Hz) for sample rate `fs`, one pass.
    #[must_use]
    pub fn gain(&self, f: f64, fs: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * f / fs;
        let (c1, s1) = (w.cos(), -w.sin());
        let (c2, s2) = ((2.0 * w).cos(), -(2.0 * w).sin());
        let num = (
            self.b[0] + self.b[1] * c1 + self.b[2] * c2,
            self.b[1] * s1 + self.b[2] * s2,
        );
        let den = (
            1.0 + self.a[0] * c1 + self.a[1] * c2,
            self.a[0] * s1 + self.a[1] * s2,
        );
        (num.0.hypot(num.1)) / (den.0.hypot(den.1))
    }

    /// Filters `x` causally in place, the state initialised to the steady
    /// state of a constant input `x[0]` (no start-up transient on a signal
    /// that starts at rest).
    pub fn filter(&self, x: &mut [f64]) {
        let Some(&x0) = x.first() else { return };
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        let mut s2 = (b2 - a2) * x0;
        let mut s1 = (b1 - a1) * x0 + s2;
        for v in x.iter_mut() {
            let xi = *v;
            let y = b0 * xi + s1;
            s1 = b1 * xi - a1 * y + s2;
            s2 = b2 * xi - a2 * y;
            *v = y;
        }
    }

    /// Filters `x` forward then backward (zero phase; the magnitude response
    /// is squared, -6 dB at the cutoff). The ends are extended by odd
    /// reflection over `3 fs / fc` samples (at most the series' length - 1;
    /// as `scipy.signal.filtfilt` does) so a ramp passes without end
    /// transients.
    pub fn filtfilt(&self, x: &mut [f64]) {
        let n = x.len();
        if n == 0 {
            return;
        }
        let pad = self.pad.min(n - 1);
        let mut ext = Vec::with_capacity(n + 2 * pad);
        let (first, last) = (x[0], x[n - 1]);
        ext.extend((1..=pad).rev().map(|i| 2.0 * first - x[i]));
        ext.extend_from_slice(x);
        ext.extend((1..=pad).map(|i| 2.0 * last - x[n - 1 - i]));
        self.filter(&mut ext);
        ext.reverse();
        self.filter(&mut ext);
        ext.reverse();
        x.copy_from_slice(&ext[pad..pad + n]);
    }
}

/// The derivative of `x` on time stamps `t` (same length, strictly
/// increasing): central difference `(x[i+1] - x[i-1]) / (t[i+1] - t[i-1])`
/// inside, one-sided differences at the two ends. Fewer than two samples give
/// zeros.
#[must_use]
pub fn central_difference(t: &[f64], x: &[f64]) -> Vec<f64> {
    let n = x.len().min(t.len());
    if n < 2 {
        return vec![0.0; n];
    }
    let mut d = Vec::with_capacity(n);
    d.push((x[1] - x[0]) / (t[1] - t[0]));
    for i in 1..n - 1 {
        d.push((x[i + 1] - x[i - 1]) / (t[i + 1] - t[i - 1]));
    }
    d.push((x[n - 1] - x[n - 2]) / (t[n - 1] - t[n - 2]));
    d
}

/// Velocity of a position series as the motion-capture pipeline derives it
/// (see [`VelocityFilterParams`]): `fs` is the nominal sample rate of `t`.
/// When the cutoff is at or above `fs / 2` the positions are differentiated
/// without low-pass.
#[must_use]
pub fn mocap_velocity(t: &[f64], x: &[f64], fs: f64, params: &VelocityFilterParams) -> Vec<f64> {
    let mut p = x.to_vec();
    if let Some(lp) = Butterworth2::lowpass(params.cutoff_hz, fs) {
        if params.zero_phase {
            lp.filtfilt(&mut p);
        } else {
            lp.filter(&mut p);
        }
    }
    central_difference(t, &p)
}

/// Anti-alias low-pass applied before downsampling from `fs_in` to `fs_out`:
/// a windowed-sinc FIR (Blackman window) with its -6 dB cutoff at
/// `0.4 fs_out`, passband to `0.3 fs_out` (ripple < 0.01 dB), stopband from
/// `0.5 fs_out`, the output Nyquist frequency (attenuation > 70 dB). The
/// number of taps is `5.5 fs_in / (0.2 fs_out)` rounded up to an odd number
/// (139 taps for 1 kHz -> 200 Hz). It is applied centred, so it has zero
/// phase (no delay); the ends are extended by odd reflection so a ramp or an
/// offset passes unchanged. Taps are normalised to a DC gain of exactly 1.
#[derive(Debug, Clone, PartialEq)]
pub struct AntiAlias {
    taps: Vec<f64>,
}

impl AntiAlias {
    /// Designs the filter; `None` unless `fs_in > fs_out > 0` (no filter is
    /// needed when not downsampling).
    #[must_use]
    pub fn new(fs_in: f64, fs_out: f64) -> Option<Self> {
        if !(fs_out > 0.0 && fs_in > fs_out && fs_in.is_finite()) {
            return None;
        }
        let fc = 0.4 * fs_out / fs_in; // cycles per input sample
                                       // rounded up to an odd number of taps
        let n = (5.5 * fs_in / (0.2 * fs_out)).ceil() as usize | 1;
        let m = (n - 1) as f64;
        let half = (n / 2) as f64;
        let mut taps: Vec<f64> = (0..n)
            .map(|i| {
                let k = i as f64 - half;
                let sinc = if k == 0.0 {
                    2.0 * fc
                } else {
                    (2.0 * std::f64::consts::PI * fc * k).sin() / (std::f64::consts::PI * k)
                };
                let w = 0.42 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / m).cos()
                    + 0.08 * (4.0 * std::f64::consts::PI * i as f64 / m).cos();
                sinc * w
            })
            .collect();
        let sum: f64 = taps.iter().sum();
        for t in &mut taps {
            *t /= sum;
        }
        Some(Self { taps })
    }

    /// Number of taps (odd).
    #[must_use]
    pub fn len(&self) -> usize {
        self.taps.len()
    }

    /// Always `false`: a designed filter has taps.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.taps.is_empty()
    }

    /// Gain at `f` Hz for input rate `fs_in` (the filter is symmetric, so its
    /// zero-phase response is real).
    #[must_use]
    pub fn gain(&self, f: f64, fs_in: f64) -> f64 {
        let half = (self.taps.len() / 2) as f64;
        let w = 2.0 * std::f64::consts::PI * f / fs_in;
        self.taps
            .iter()
            .enumerate()
            .map(|(i, &h)| h * (w * (i as f64 - half)).cos())
            .sum::<f64>()
            .abs()
    }

    /// Filters `x` (zero phase, same length).
    #[must_use]
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        let n = x.len();
        if n == 0 {
            return Vec::new();
        }
        let half = self.taps.len() / 2;
        let (first, last) = (x[0], x[n - 1]);
        // Point reflection about the first and last samples, repeated as
        // often as needed (series shorter than the filter): a line stays a
        // line, so offsets and ramps pass exactly.
        let at = |j: isize| -> f64 {
            if n == 1 {
                return first;
            }
            let (mut j, mut sign, mut add) = (j, 1.0, 0.0);
            let end = n as isize - 1;
            loop {
                if j < 0 {
                    add += sign * 2.0 * first;
                    sign = -sign;
                    j = -j;
                } else if j > end {
                    add += sign * 2.0 * last;
                    sign = -sign;
                    j = 2 * end - j;
                } else {
                    return add + sign * x[j as usize];
                }
            }
        };
        (0..n)
            .map(|i| {
                let base = i as isize - half as isize;
                if base >= 0 && (base as usize) + self.taps.len() <= n {
                    let s = &x[base as usize..base as usize + self.taps.len()];
                    self.taps.iter().zip(s).map(|(h, v)| h * v).sum()
                } else {
                    self.taps
                        .iter()
                        .enumerate()
                        .map(|(k, h)| h * at(base + k as isize))
                        .sum()
                }
            })
            .collect()
    }
}

/// Linear interpolation of the series `(t, x)` (`t` strictly increasing) at
/// the sorted times `grid`, all within `[t[0], t[last]]`.
#[must_use]
pub fn resample_linear(t: &[f64], x: &[f64], grid: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(grid.len());
    let mut j = 0usize;
    let n = t.len().min(x.len());
    for &g in grid {
        while j + 2 < n && t[j + 1] <= g {
            j += 1;
        }
        if n == 1 {
            out.push(x[0]);
            continue;
        }
        let (t0, t1) = (t[j], t[j + 1]);
        let u = ((g - t0) / (t1 - t0)).clamp(0.0, 1.0);
        out.push(x[j] + u * (x[j + 1] - x[j]));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn sine(fs: f64, n: usize, f: f64, a: f64, phase: f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
        let x = t
            .iter()
            .map(|&t| a * (2.0 * PI * f * t + phase).sin())
            .collect();
        (t, x)
    }

    #[test]
    fn butterworth_dc_gain_one_and_minus_3db_at_cutoff() {
        let lp = Butterworth2::lowpass(10.0, 1000.0).unwrap();
        assert!((lp.gain(0.0, 1000.0) - 1.0).abs() < 1e-12);
        assert!((lp.gain(10.0, 1000.0) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9);
        assert!(lp.gain(100.0, 1000.0) < 0.011);
        let mut x = vec![3.5; 100];
        lp.filter(&mut x);
        assert!(x.iter().all(|v| (v - 3.5).abs() < 1e-12));
        assert!(Butterworth2::lowpass(600.0, 1000.0).is_none());
    }

    #[test]
    fn filtfilt_has_no_lag_on_a_slow_sine() {
        let lp = Butterworth2::lowpass(20.0, 1000.0).unwrap();
        let (_, x) = sine(1000.0, 4000, 1.0, 1.0, 0.3);
        let mut y = x.clone();
        lp.filtfilt(&mut y);
        let err = x[200..3800]
            .iter()
            .zip(&y[200..3800])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-3, "max err {err}");
    }

    #[test]
    fn velocity_of_a_ramp_is_its_slope() {
        let t: Vec<f64> = (0..500).map(|i| i as f64 / 200.0).collect();
        let x: Vec<f64> = t.iter().map(|t| 0.3 + 0.7 * t).collect();
        for zero_phase in [true, false] {
            let p = VelocityFilterParams {
                cutoff_hz: 10.0,
                zero_phase,
            };
            let v = mocap_velocity(&t, &x, 200.0, &p);
            // the causal pass starts at the steady state of a constant, so it
            // needs a few time constants to settle on the ramp
            let from = if zero_phase { 1 } else { 100 };
            for vi in &v[from..499] {
                assert!((vi - 0.7).abs() < 1e-5, "{vi} zero_phase={zero_phase}");
            }
        }
    }

    #[test]
    fn anti_alias_passes_band_and_stops_above_output_nyquist() {
        let aa = AntiAlias::new(1000.0, 200.0).unwrap();
        assert_eq!(aa.len(), 139);
        assert!((aa.gain(0.0, 1000.0) - 1.0).abs() < 1e-12);
        assert!((aa.gain(20.0, 1000.0) - 1.0).abs() < 1e-3);
        assert!((aa.gain(60.0, 1000.0) - 1.0).abs() < 2e-3);
        for f in [100.0, 120.0, 200.0, 350.0, 499.0] {
            assert!(
                aa.gain(f, 1000.0) < 3.2e-4,
                "gain at {f} Hz = {}",
                aa.gain(f, 1000.0)
            );
        }
        assert!(AntiAlias::new(200.0, 200.0).is_none());
    }

    #[test]
    fn anti_alias_keeps_ramps_and_offsets_at_the_ends() {
        let aa = AntiAlias::new(1000.0, 200.0).unwrap();
        let x: Vec<f64> = (0..300).map(|i| 2.0 + 0.01 * i as f64).collect();
        let y = aa.apply(&x);
        for (a, b) in x.iter().zip(&y) {
            assert!((a - b).abs() < 1e-9);
        }
        // shorter than the filter
        let x: Vec<f64> = (0..20).map(|i| -1.0 + 0.5 * i as f64).collect();
        let y = aa.apply(&x);
        for (a, b) in x.iter().zip(&y) {
            assert!((a - b).abs() < 1e-9);
        }
    }

    #[test]
    fn linear_resampling_is_exact_on_lines_and_identity_on_the_same_grid() {
        let t: Vec<f64> = (0..11).map(|i| i as f64 * 0.1).collect();
        let x: Vec<f64> = t.iter().map(|t| 1.0 - 2.0 * t).collect();
        let g: Vec<f64> = (0..21).map(|i| i as f64 * 0.05).collect();
        let y = resample_linear(&t, &x, &g);
        for (gi, yi) in g.iter().zip(&y) {
            assert!((yi - (1.0 - 2.0 * gi)).abs() < 1e-12);
        }
        assert_eq!(resample_linear(&t, &x, &t), x);
    }
}
