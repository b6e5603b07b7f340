//! Spectra of force signals: the gait peak and its second harmonic, and the
//! Welch power spectrum of the forces at rest with its log-log slope.
//!
//! The transforms are `rustfft`'s; this module only windows, pads and reads
//! the spectra. Every segment is detrended (least-squares line removed) and
//! Hann-windowed before the transform, so a slow drift or the weight offset
//! does not leak into the bands read.

use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

thread_local! {
    static PLANNER: std::cell::RefCell<FftPlanner<f64>> = std::cell::RefCell::new(FftPlanner::new());
}

fn plan(n: usize) -> Arc<dyn Fft<f64>> {
    PLANNER.with(|p| p.borrow_mut().plan_fft_forward(n))
}

/// `x` minus its least-squares line.
#[must_use]
pub fn detrend(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return vec![0.0; n];
    }
    let nf = n as f64;
    let mt = (nf - 1.0) / 2.0;
    let mx = x.iter().sum::<f64>() / nf;
    let (mut stt, mut stx) = (0.0, 0.0);
    for (i, v) in x.iter().enumerate() {
        let t = i as f64 - mt;
        stt += t * t;
        stx += t * (v - mx);
    }
    let b = stx / stt;
    x.iter()
        .enumerate()
        .map(|(i, v)| v - mx - b * (i as f64 - mt))
        .collect()
}

/// The symmetric Hann window of length `n`.
#[must_use]
pub fn hann(n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![1.0; n];
    }
    (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos())
        .collect()
}

/// One-sided amplitude spectrum of a detrended, Hann-windowed signal, zero
/// padded to `nfft` points; bin `j` is frequency `j * df`.
#[derive(Debug, Clone, PartialEq)]
pub struct AmplitudeSpectrum {
    /// Bin spacing, Hz.
    pub df: f64,
    /// Amplitude per bin (only relative levels are read).
    pub amp: Vec<f64>,
}

impl AmplitudeSpectrum {
    /// The spectrum of `x` sampled at `fs`, padded to at least `min_nfft`
    /// points (a power of two at least 4 x the signal length).
    #[must_use]
    pub fn of(x: &[f64], fs: f64, min_nfft: usize) -> AmplitudeSpectrum {
        let n = x.len();
        let nfft = (4 * n).max(min_nfft).max(2).next_power_of_two();
        let w = hann(n);
        let mut buf: Vec<Complex<f64>> = detrend(x)
            .iter()
            .zip(&w)
            .map(|(v, h)| Complex::new(v * h, 0.0))
            .collect();
        buf.resize(nfft, Complex::new(0.0, 0.0));
        plan(nfft).process(&mut buf);
        AmplitudeSpectrum {
            df: fs / nfft as f64,
            amp: buf[..nfft / 2 + 1].iter().map(|c| c.norm()).collect(),
        }
    }

    /// The largest bin in `[lo, hi]` Hz, refined by a parabola through it and
    /// its neighbours: (frequency, amplitude). `None` if the band holds no bin
    /// or only zeros.
    #[must_use]
    pub fn peak_in(&self, lo: f64, hi: f64) -> Option<(f64, f64)> {
        let a = ((lo / self.df).ceil() as usize).max(1);
        let b = ((hi / self.df).floor() as usize).min(self.amp.len().saturating_sub(2));
        if a > b {
            return None;
        }
        let j = (a..=b).max_by(|&i, &k| self.amp[i].total_cmp(&self.amp[k]))?;
        let (l, c, r) = (self.amp[j - 1], self.amp[j], self.amp[j + 1]);
        if c.is_nan() || c <= 0.0 {
            return None;
        }
        let den = l - 2.0 * c + r;
        let off = if den < 0.0 {
            (0.5 * (l - r) / den).clamp(-0.5, 0.5)
        } else {
            0.0
        };
        let peak = c - 0.25 * (l - r) * off;
        Some(((j as f64 + off) * self.df, peak.max(c)))
    }
}

/// The gait peak of a vertical hand force while walking.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitPeak {
    /// Frequency of the largest peak in the gait band, Hz.
    pub freq: f64,
    /// Level of the largest component within ±10 % of twice that frequency,
    /// relative to the peak, dB (20 log10 of the amplitude ratio).
    pub harmonic_db: f64,
}

/// The gait peak of `x` (sampled at `fs`) in `band` Hz, and its second
/// harmonic's level.
#[must_use]
pub fn gait_peak(x: &[f64], fs: f64, band: [f64; 2]) -> Option<GaitPeak> {
    if x.len() < 16 {
        return None;
    }
    let s = AmplitudeSpectrum::of(x, fs, 8192);
    let (f0, a1) = s.peak_in(band[0], band[1])?;
    if 2.2 * f0 > fs / 2.0 {
        return None;
    }
    let (_, a2) = s.peak_in(1.8 * f0, 2.2 * f0)?;
    Some(GaitPeak {
        freq: f0,
        harmonic_db: 20.0 * (a2 / a1).log10(),
    })
}

/// Welch power spectral density, averaged over segments of `seg` samples
/// (50 % overlap, each detrended and Hann-windowed) and over the channels:
/// (bin spacing Hz, one-sided PSD per bin in units² / Hz). `None` when no
/// channel is at least one segment long.
#[must_use]
pub fn welch_psd(channels: &[&[f64]], fs: f64, seg: usize) -> Option<(f64, Vec<f64>)> {
    if seg < 8 {
        return None;
    }
    let w = hann(seg);
    let u: f64 = w.iter().map(|v| v * v).sum();
    let fft = plan(seg);
    let mut acc = vec![0.0; seg / 2 + 1];
    let mut count = 0usize;
    let mut buf = vec![Complex::new(0.0, 0.0); seg];
    for ch in channels {
        let mut start = 0;
        while start + seg <= ch.len() {
            let d = detrend(&ch[start..start + seg]);
            for (b, (v, h)) in buf.iter_mut().zip(d.iter().zip(&w)) {
                *b = Complex::new(v * h, 0.0);
            }
            fft.process(&mut buf);
            for (j, a) in acc.iter_mut().enumerate() {
                let p = buf[j].norm_sqr() / (fs * u);
                *a += if j == 0 || 2 * j == seg { p } else { 2.0 * p };
            }
            count += 1;
            start += seg / 2;
        }
    }
    if count == 0 {
        return None;
    }
    for a in &mut acc {
        *a /= count as f64;
    }
    Some((fs / seg as f64, acc))
}

/// The shape of a power spectrum over a band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectralShape {
    /// Spectral exponent β of `PSD ∝ f^-β` (least squares on log-log
    /// axes): 0 for white noise, 2 for a random walk.
    pub beta: f64,
    /// Spectral flatness (geometric over arithmetic mean of the PSD): 1 for
    /// a perfectly flat spectrum, towards 0 for a coloured one.
    pub flatness: f64,
}

/// The [`SpectralShape`] of `psd` (bin spacing `df`) over `band` Hz; `None`
/// with fewer than 4 positive bins in the band.
#[must_use]
pub fn spectral_shape(psd: &[f64], df: f64, band: [f64; 2]) -> Option<SpectralShape> {
    let bins: Vec<(f64, f64)> = psd
        .iter()
        .enumerate()
        .map(|(j, &p)| (j as f64 * df, p))
        .filter(|&(f, p)| f >= band[0] && f <= band[1] && p > 0.0)
        .collect();
    if bins.len() < 4 {
        return None;
    }
    let lx: Vec<f64> = bins.iter().map(|b| b.0.log10()).collect();
    let ly: Vec<f64> = bins.iter().map(|b| b.1.log10()).collect();
    let fit = crate::stats::line_fit(&lx, &ly)?;
    let n = bins.len() as f64;
    let geo = (bins.iter().map(|b| b.1.ln()).sum::<f64>() / n).exp();
    let ari = bins.iter().map(|b| b.1).sum::<f64>() / n;
    Some(SpectralShape {
        beta: -fit.slope,
        flatness: geo / ari,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};

    const FS: f64 = 200.0;

    fn sine(n: usize, f: f64, a: f64, phase: f64) -> Vec<f64> {
        (0..n)
            .map(|i| a * (2.0 * std::f64::consts::PI * f * i as f64 / FS + phase).sin())
            .collect()
    }

    #[test]
    fn gait_peak_finds_the_frequency_and_a_known_harmonic() {
        // 4 s at 1.85 Hz with a second harmonic at a quarter of the
        // fundamental (-12 dB), plus an offset and a ramp that the detrend
        // removes.
        let n = 800;
        let a = sine(n, 1.85, 1.0, 0.0);
        let b = sine(n, 3.7, 0.25, 0.7);
        let x: Vec<f64> = (0..n)
            .map(|i| 10.3 + 0.001 * i as f64 + a[i] + b[i])
            .collect();
        let g = gait_peak(&x, FS, [1.2, 3.0]).unwrap();
        assert!((g.freq - 1.85).abs() < 0.02, "{g:?}");
        assert!((g.harmonic_db + 12.04).abs() < 1.0, "{g:?}");
        // A pure sinusoid has no second harmonic to speak of.
        let g = gait_peak(&a, FS, [1.2, 3.0]).unwrap();
        assert!(g.harmonic_db < -40.0, "{g:?}");
    }

    #[test]
    fn white_noise_is_flat_and_a_random_walk_is_not() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let nd = Normal::new(0.0, 0.02).unwrap();
        let white: Vec<f64> = (0..2000).map(|_| nd.sample(&mut rng)).collect();
        let (df, psd) = welch_psd(&[&white], FS, 128).unwrap();
        let s = spectral_shape(&psd, df, [1.5, 40.0]).unwrap();
        assert!(s.beta.abs() < 0.3 && s.flatness > 0.8, "{s:?}");
        // PSD level of white noise: sigma^2 / (fs / 2) one-sided.
        let level = psd[5..40].iter().sum::<f64>() / 35.0;
        assert!((level / (0.0004 / 100.0) - 1.0).abs() < 0.2, "{level}");
        let mut walk = vec![0.0; 2000];
        for i in 1..walk.len() {
            walk[i] = walk[i - 1] + white[i];
        }
        let (df, psd) = welch_psd(&[&walk], FS, 128).unwrap();
        let s = spectral_shape(&psd, df, [1.5, 40.0]).unwrap();
        assert!(s.beta > 1.5 && s.flatness < 0.5, "{s:?}");
    }

    #[test]
    fn short_inputs_give_nothing() {
        assert!(welch_psd(&[&[0.0; 100]], FS, 128).is_none());
        assert!(gait_peak(&[1.0; 10], FS, [1.2, 3.0]).is_none());
    }
}
