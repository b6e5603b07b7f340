//! Action phase detection (paper section 2.2.2, Algorithm 1).
//!
//! For one participant k, the signals `[|P_k|, P_k^1, ..., P_k^N]` are
//! examined over the negotiation time frame, which starts at the beep and
//! lasts [`ActionPhaseParams::frame_s`]. For every signal:
//!
//! 1. find all peaks (strict local maxima with a positive value; a plateau
//!    counts once, at its first sample);
//! 2. combine peaks within `delta_t`: peaks are visited from the highest down
//!    and a peak closer than `delta_t` to an already kept, higher peak is
//!    dropped (the `MinPeakDistance` rule of MATLAB's `findpeaks`, which
//!    cannot chain a run of ripples into one long group);
//! 3. remove small peaks: a peak is kept only if it is at least
//!    `min_peak_fraction` of the signal's largest kept peak **and** at least
//!    `min_peak_abs` watts;
//! 4. the first remaining peak (in time) is the dominant one; a signal
//!    without one contributes nothing;
//! 5. the rising moment is found by walking back from the peak to the first
//!    sample whose value is at or below `tau` times the peak (the
//!    intersection with the horizontal line `tau * p_dominant`); the period
//!    is `[rising moment, peak]`.
//!
//! The periods of all signals are OR-ed into a boolean vector and the first
//! boolean island (run of `true`) is the action phase `[t0, tf]`.
//!
//! Written by hand: no crate implements this paper-specific rule set.

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// Parameters of Algorithm 1 (paper section 2.2.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionPhaseParams {
    /// Fraction of the dominant peak that defines the rising moment (paper:
    /// `tau = 0.1`).
    pub tau: f64,
    /// Peaks closer than this are combined, seconds (paper: the fastest
    /// human reaction time, `delta_T = 0.25 s`).
    pub delta_t: f64,
    /// A peak smaller than this fraction of the signal's largest peak is
    /// not dominant and removed (not given in the paper; 0.5: with 0.2 the
    /// gait ripple before the main hump was taken as the first dominant
    /// peak, and the action phase ended a fraction of a second into the
    /// push; docs/calibration.md).
    pub min_peak_fraction: f64,
    /// A peak below this absolute power is removed, watts (not given in the
    /// paper; 0.3 W, a few times the sensor-noise power floor).
    pub min_peak_abs: f64,
    /// Length of the negotiation time frame after the beep, seconds (the
    /// paper's `[t_neg, t_dec]`; not given: 5 s, longer than any first push-pull
    /// exchange).
    pub frame_s: f64,
}

impl Default for ActionPhaseParams {
    fn default() -> Self {
        ActionPhaseParams {
            tau: 0.1,
            delta_t: 0.25,
            min_peak_fraction: 0.5,
            min_peak_abs: 0.3,
            frame_s: 5.0,
        }
    }
}

impl ActionPhaseParams {
    /// Validates the parameters.
    pub fn check(&self) -> Result<()> {
        if !(self.tau > 0.0 && self.tau < 1.0) {
            return Err(Error::param(
                "tau",
                format!("must be in (0, 1), found {}", self.tau),
            ));
        }
        if !(self.delta_t >= 0.0 && self.delta_t.is_finite()) {
            return Err(Error::param(
                "delta_t",
                format!("must be >= 0 s, found {}", self.delta_t),
            ));
        }
        if !(0.0..=1.0).contains(&self.min_peak_fraction) {
            return Err(Error::param(
                "min_peak_fraction",
                format!("must be in [0, 1], found {}", self.min_peak_fraction),
            ));
        }
        if !(self.min_peak_abs >= 0.0 && self.min_peak_abs.is_finite()) {
            return Err(Error::param(
                "min_peak_abs",
                format!("must be >= 0 W, found {}", self.min_peak_abs),
            ));
        }
        if !(self.frame_s > 0.0 && self.frame_s.is_finite()) {
            return Err(Error::param(
                "frame_s",
                format!("must be > 0 s, found {}", self.frame_s),
            ));
        }
        Ok(())
    }
}

/// A detected action phase, as sample indices into the recording
/// (inclusive) with the matching times.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActionPhase {
    /// First sample of the action phase.
    pub start: usize,
    /// Last sample of the action phase (inclusive).
    pub end: usize,
    /// Time of `start`, s.
    pub t0: f64,
    /// Time of `end`, s.
    pub tf: f64,
}

/// The dominant peak of one signal and its period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignalPeriod {
    /// Rising moment (sample index).
    pub start: usize,
    /// Dominant peak location (sample index).
    pub peak: usize,
    /// Dominant peak value.
    pub value: f64,
}

/// All strict local maxima with a positive value in `p[lo..hi]`, as absolute
/// indices. A plateau counts once, at its first sample; the frame ends are
/// not peaks.
#[must_use]
pub fn find_peaks(p: &[f64], lo: usize, hi: usize) -> Vec<usize> {
    let mut peaks = Vec::new();
    let hi = hi.min(p.len());
    if hi < lo + 3 {
        return peaks;
    }
    let mut i = lo + 1;
    while i + 1 < hi {
        if p[i] > p[i - 1] && p[i] > 0.0 {
            // walk over a plateau
            let mut j = i;
            while j + 1 < hi && p[j + 1] == p[i] {
                j += 1;
            }
            if j + 1 < hi && p[j + 1] < p[i] {
                peaks.push(i);
            }
            i = j + 1;
        } else {
            i += 1;
        }
    }
    peaks
}

/// Combines peaks within `min_dist` samples: highest first, a peak closer
/// than `min_dist` to a kept one is dropped. Returns the kept peaks in time
/// order.
#[must_use]
pub fn merge_peaks(p: &[f64], peaks: &[usize], min_dist: usize) -> Vec<usize> {
    let mut order: Vec<usize> = peaks.to_vec();
    order.sort_by(|&a, &b| p[b].total_cmp(&p[a]).then(a.cmp(&b)));
    let mut kept: Vec<usize> = Vec::new();
    for i in order {
        if kept.iter().all(|&k| k.abs_diff(i) >= min_dist.max(1)) {
            kept.push(i);
        }
    }
    kept.sort_unstable();
    kept
}

/// The dominant peak and its period for one signal over `[lo, hi)`, or
/// `None` when no peak survives.
#[must_use]
pub fn signal_period(
    p: &[f64],
    lo: usize,
    hi: usize,
    rate_hz: f64,
    params: &ActionPhaseParams,
) -> Option<SignalPeriod> {
    let raw = find_peaks(p, lo, hi);
    let min_dist = (params.delta_t * rate_hz).round() as usize;
    let merged = merge_peaks(p, &raw, min_dist);
    let largest = merged
        .iter()
        .map(|&i| p[i])
        .fold(f64::NEG_INFINITY, f64::max);
    let floor = (params.min_peak_fraction * largest).max(params.min_peak_abs);
    let peak = *merged.iter().find(|&&i| p[i] >= floor)?;
    let value = p[peak];
    let line = params.tau * value;
    let mut start = peak;
    while start > lo && p[start] > line {
        start -= 1;
    }
    Some(SignalPeriod { start, peak, value })
}

/// Algorithm 1 on a set of signals of one participant (`signals[j][t]`,
/// sample index t): periods of all signals over the frame `[lo, hi)`, OR-ed,
/// first island. Returns `None` when no signal has a dominant peak.
#[must_use]
pub fn detect_indices(
    signals: &[&[f64]],
    lo: usize,
    hi: usize,
    rate_hz: f64,
    params: &ActionPhaseParams,
) -> Option<(usize, usize)> {
    let len = hi.saturating_sub(lo);
    if len == 0 {
        return None;
    }
    let mut mask = vec![false; len];
    let mut any = false;
    for s in signals {
        if let Some(per) = signal_period(s, lo, hi, rate_hz, params) {
            any = true;
            for m in &mut mask[per.start - lo..=per.peak - lo] {
                *m = true;
            }
        }
    }
    if !any {
        return None;
    }
    let first = mask.iter().position(|&m| m)?;
    let run = mask[first..].iter().take_while(|&&m| m).count();
    Some((lo + first, lo + first + run - 1))
}

/// The action phase of participant `k` (0-based) of a recording, from its
/// power signals.
#[must_use]
pub fn detect(
    rec: &recording::Recording,
    power: &crate::power::PowerSignals,
    k: usize,
    params: &ActionPhaseParams,
) -> Option<ActionPhase> {
    let lo = rec.index_at(rec.beep_time);
    let hi = rec.index_at(rec.beep_time + params.frame_s).max(lo);
    let abs: Vec<f64> = power.raw[k].iter().map(|p| p.abs()).collect();
    let mut sigs: Vec<&[f64]> = vec![&abs];
    sigs.extend(power.projected[k].iter().map(|v| v.as_slice()));
    let (s, e) = detect_indices(&sigs, lo, hi, rec.sample_rate_hz, params)?;
    Some(ActionPhase {
        start: s,
        end: e,
        t0: rec.time[s],
        tf: rec.time[e],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A Gaussian hump of height `a` centred at sample `c` with width `w`.
    fn hump(n: usize, a: f64, c: f64, w: f64) -> Vec<f64> {
        (0..n)
            .map(|i| a * (-((i as f64 - c) / w).powi(2) / 2.0).exp())
            .collect()
    }

    #[test]
    fn known_hump_gives_known_peak_and_rising_moment() {
        let p = hump(400, 8.0, 200.0, 20.0);
        let params = ActionPhaseParams::default();
        let per = signal_period(&p, 0, 400, 200.0, &params).unwrap();
        assert_eq!(per.peak, 200);
        assert!((per.value - 8.0).abs() < 1e-12);
        // exp(-x²/2) = 0.1  ->  x = sqrt(2 ln 10) = 2.1460 widths = 42.92 samples
        let expect = 200.0 - 20.0 * (2.0 * 10f64.ln()).sqrt();
        assert!(
            (per.start as f64 - expect).abs() <= 1.0,
            "start {} expected {expect}",
            per.start
        );
        assert!(p[per.start] <= 0.8 && p[per.start + 1] > 0.8);
    }

    #[test]
    fn peaks_within_delta_t_are_merged() {
        // Two humps 0.15 s apart (30 samples at 200 Hz): one peak survives,
        // the higher one.
        let a = hump(400, 5.0, 150.0, 8.0);
        let b = hump(400, 6.0, 180.0, 8.0);
        let p: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x.max(*y)).collect();
        let raw = find_peaks(&p, 0, 400);
        assert_eq!(raw, vec![150, 180]);
        assert_eq!(merge_peaks(&p, &raw, 50), vec![180]);
        // 0.5 s apart: both survive.
        let c = hump(400, 6.0, 250.0, 8.0);
        let q: Vec<f64> = a.iter().zip(&c).map(|(x, y)| x.max(*y)).collect();
        assert_eq!(merge_peaks(&q, &find_peaks(&q, 0, 400), 50), vec![150, 250]);
    }

    #[test]
    fn small_peaks_are_removed_and_first_dominant_peak_wins() {
        // A tiny early bump (5 % of the later hump), then a big hump, then
        // a second big hump later: the first big hump is dominant.
        let n = 1000;
        let tiny = hump(n, 0.5, 100.0, 5.0);
        let big = hump(n, 10.0, 400.0, 20.0);
        let later = hump(n, 12.0, 800.0, 20.0);
        let p: Vec<f64> = (0..n).map(|i| tiny[i] + big[i] + later[i]).collect();
        let per = signal_period(&p, 0, n, 200.0, &ActionPhaseParams::default()).unwrap();
        assert_eq!(per.peak, 400);
    }

    #[test]
    fn absolute_floor_removes_noise_only_signals() {
        let p = hump(400, 0.1, 200.0, 20.0);
        assert!(signal_period(&p, 0, 400, 200.0, &ActionPhaseParams::default()).is_none());
        assert!(detect_indices(&[&p], 0, 400, 200.0, &ActionPhaseParams::default()).is_none());
    }

    #[test]
    fn periods_are_ored_and_first_island_returned() {
        let n = 1000;
        // Signal A: hump at 300 (period ~ [257, 300]); signal B: hump at 320
        // with width 30 (period ~ [256, 320]) -> island [256, 320].
        // Signal C: hump at 800 -> a later island that must be ignored.
        let a = hump(n, 5.0, 300.0, 20.0);
        let b = hump(n, 4.0, 320.0, 30.0);
        let c = hump(n, 4.0, 800.0, 10.0);
        let (s, e) =
            detect_indices(&[&a, &b, &c], 0, n, 200.0, &ActionPhaseParams::default()).unwrap();
        let per_b = signal_period(&b, 0, n, 200.0, &ActionPhaseParams::default()).unwrap();
        let per_a = signal_period(&a, 0, n, 200.0, &ActionPhaseParams::default()).unwrap();
        assert_eq!(s, per_a.start.min(per_b.start));
        assert_eq!(e, 320);
    }

    #[test]
    fn frame_limits_the_search() {
        let p = hump(1000, 5.0, 300.0, 20.0);
        // Frame starting after the hump's rise: walk-back stops at the frame.
        let per = signal_period(&p, 280, 1000, 200.0, &ActionPhaseParams::default()).unwrap();
        assert_eq!(per.start, 280);
        assert!(signal_period(&p, 400, 1000, 200.0, &ActionPhaseParams::default()).is_none());
    }

    #[test]
    fn bad_params_are_refused() {
        let p = ActionPhaseParams {
            tau: 1.5,
            ..ActionPhaseParams::default()
        };
        assert!(p.check().is_err());
        let p = ActionPhaseParams {
            frame_s: 0.0,
            ..ActionPhaseParams::default()
        };
        assert!(p.check().is_err());
    }
}
