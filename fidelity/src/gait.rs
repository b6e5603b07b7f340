//! Gait and rest-noise rows: what the walking does to the vertical hand
//! force, and how the forces fluctuate when nothing moves.
//!
//! **Walking span**: the longest run of carried samples with the tray
//! centre's horizontal speed at or above [`Definitions::walk_speed`]; spans
//! shorter than [`Definitions::min_walk_s`] are skipped (the spectrum would
//! not resolve the step frequency). For each hand the vertical force over the
//! span is detrended, Hann-windowed and transformed (`spectrum::gait_peak`):
//! the largest peak in [`Definitions::gait_band_hz`] is the step frequency,
//! and the largest component within ±10 % of twice that frequency gives the
//! second-harmonic level. The walking speed of the trial is the mean
//! horizontal speed over the span.
//!
//! **Rest span**: the longest run of carried samples with both handles'
//! speed (3-D) below [`Definitions::rest_speed`] (the tray held still: before
//! the beep, at a stop, after arrival); at least one Welch segment
//! ([`Definitions::rest_segment_s`]) long. Its six force channels give a
//! Welch spectrum whose log-log slope over [`Definitions::rest_band_hz`] is
//! the spectral exponent β.

use recording::Recording;

use crate::kinematics::{norm3, Kinematics};
use crate::spectrum::{gait_peak, spectral_shape, welch_psd, SpectralShape};
use crate::Definitions;

/// The gait of one hand in one trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitMeasure {
    /// Partner index, 0 or 1.
    pub partner: usize,
    /// Step frequency (peak of the vertical force), Hz.
    pub freq: f64,
    /// Second harmonic relative to the fundamental, dB.
    pub harmonic_db: f64,
    /// Mean horizontal walking speed over the span, m/s.
    pub speed: f64,
    /// Length of the walking span, s.
    pub span_s: f64,
}

/// The rest-noise shape of one trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestNoise {
    /// Spectral shape over the band.
    pub shape: SpectralShape,
    /// Length of the rest span, s.
    pub span_s: f64,
}

/// The gait of both hands (empty without a long enough walking span).
#[must_use]
pub fn gait(rec: &Recording, kin: &Kinematics, defs: &Definitions) -> Vec<GaitMeasure> {
    let walking = (0..kin.len()).map(|i| kin.carried[i] && kin.speed_h[i] >= defs.walk_speed);
    let Some((s, len)) = crate::stats::longest_run(walking) else {
        return Vec::new();
    };
    let span_s = len as f64 * rec.dt();
    if span_s < defs.min_walk_s {
        return Vec::new();
    }
    let speed = kin.speed_h[s..s + len].iter().sum::<f64>() / len as f64;
    (0..2)
        .filter_map(|k| {
            let fz: Vec<f64> = rec.handles[k].force[s..s + len]
                .iter()
                .map(|f| f[2])
                .collect();
            gait_peak(&fz, rec.sample_rate_hz, defs.gait_band_hz).map(|g| GaitMeasure {
                partner: k,
                freq: g.freq,
                harmonic_db: g.harmonic_db,
                speed,
                span_s,
            })
        })
        .collect()
}

/// The rest-noise shape (`None` without a long enough rest span).
#[must_use]
pub fn rest_noise(rec: &Recording, kin: &Kinematics, defs: &Definitions) -> Option<RestNoise> {
    let [h1, h2] = &rec.handles;
    let rest = (0..kin.len()).map(|i| {
        kin.carried[i]
            && norm3(&h1.velocity[i]) < defs.rest_speed
            && norm3(&h2.velocity[i]) < defs.rest_speed
    });
    let (s, len) = crate::stats::longest_run(rest)?;
    let seg = (defs.rest_segment_s * rec.sample_rate_hz).round() as usize;
    if len < seg {
        return None;
    }
    let channels: Vec<Vec<f64>> = rec
        .handles
        .iter()
        .flat_map(|h| (0..3).map(move |j| h.force[s..s + len].iter().map(|f| f[j]).collect()))
        .collect();
    let refs: Vec<&[f64]> = channels.iter().map(Vec::as_slice).collect();
    let (df, psd) = welch_psd(&refs, rec.sample_rate_hz, seg)?;
    let band = [
        defs.rest_band_hz[0],
        defs.rest_band_hz[1].min(0.4 * rec.sample_rate_hz),
    ];
    Some(RestNoise {
        shape: spectral_shape(&psd, df, band)?,
        span_s: len as f64 * rec.dt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::Carry;

    fn run(c: &Carry) -> (Vec<GaitMeasure>, Option<RestNoise>) {
        let rec = c.recording();
        let d = Definitions::default();
        let k = Kinematics::of(&rec, &d);
        (gait(&rec, &k, &d), rest_noise(&rec, &k, &d))
    }

    #[test]
    fn the_step_frequency_and_harmonic_are_read_from_the_vertical_force() {
        let (g, _) = run(&Carry {
            step_hz: 1.9,
            gait_h2: 0.3,
            ..Carry::default()
        });
        assert_eq!(g.len(), 2);
        for m in &g {
            assert!((m.freq - 1.9).abs() < 0.05, "{m:?}");
            // 0.3 -> -10.5 dB; the walking-speed envelope smears it a little.
            assert!((m.harmonic_db + 10.5).abs() < 2.0, "{m:?}");
            assert!(m.speed > 0.4 && m.speed < 0.8, "{m:?}");
        }
    }

    #[test]
    fn a_pure_sinusoidal_gait_is_too_clean() {
        // Below the -20 dB floor of the reference range, even with the hold
        // fluctuation adding its own power near twice the step frequency.
        let c = Carry {
            gait_h2: 0.0,
            ..Carry::default()
        };
        let (g, _) = run(&c);
        assert_eq!(g.len(), 2);
        assert!(g.iter().all(|m| m.harmonic_db < -20.0), "{g:?}");
        let (g, _) = run(&Carry { hold_n: 0.0, ..c });
        assert!(g.iter().all(|m| m.harmonic_db < -35.0), "{g:?}");
    }

    #[test]
    fn white_rest_noise_is_flat_and_a_held_tray_is_not() {
        let (_, r) = run(&Carry {
            hold_n: 0.0,
            ..Carry::default()
        });
        let r = r.unwrap();
        assert!(r.shape.beta.abs() < 0.3, "{r:?}");
        let (_, r) = run(&Carry::default());
        let r = r.unwrap();
        assert!(r.shape.beta > 1.0, "{r:?}");
    }

    #[test]
    fn a_short_walk_gives_no_gait() {
        let (g, _) = run(&Carry {
            walk_s: 1.5,
            distance: 0.3,
            ..Carry::default()
        });
        assert!(g.is_empty());
    }
}
