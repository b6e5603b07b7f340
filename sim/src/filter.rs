//! Digital filters of the rig's signal chain, written by hand (a biquad
//! cascade is a dozen lines; no well-kept crate offers a no-allocation
//! Butterworth designer that fits better):
//!
//! * [`Butterworth`]: an even-order Butterworth low-pass as a cascade of
//!   biquads designed by the bilinear transform (RBJ cookbook form, one Q per
//!   pole pair). Used causally as the anti-alias filter before decimation to
//!   the log rate (1 kHz physics -> 200 Hz log).
//!
//! The motion-capture velocity filter (zero-phase Butterworth on positions,
//! then central difference) is not here: the simulator and the import share
//! the one implementation, `recording::filter::mocap_velocity`.
//!
//! All filters are linear and time-invariant: no clipping, no hidden
//! nonlinearity.

use std::f64::consts::PI;

/// One second-order section, direct form II transposed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    z: [f64; 2],
}

impl Biquad {
    /// Low-pass section with cut-off `fc` at sample rate `fs` and quality `q`.
    #[must_use]
    pub fn lowpass(fc: f64, fs: f64, q: f64) -> Self {
        let w0 = 2.0 * PI * fc / fs;
        let (s, c) = w0.sin_cos();
        let alpha = s / (2.0 * q);
        let a0 = 1.0 + alpha;
        let b1 = (1.0 - c) / a0;
        Biquad {
            b: [0.5 * b1, b1, 0.5 * b1],
            a: [-2.0 * c / a0, (1.0 - alpha) / a0],
            z: [0.0; 2],
        }
    }

    /// Sets the state to the steady state of a constant input `x`.
    pub fn settle(&mut self, x: f64) {
        // Steady state: y = x (DC gain 1); z1 = b1 x - a1 y + z2; z2 = b2 x - a2 y.
        let y = x;
        self.z[1] = self.b[2] * x - self.a[1] * y;
        self.z[0] = self.b[1] * x - self.a[0] * y + self.z[1];
    }

    /// Filters one sample.
    #[inline]
    pub fn process(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.z[0];
        self.z[0] = self.b[1] * x - self.a[0] * y + self.z[1];
        self.z[1] = self.b[2] * x - self.a[1] * y;
        y
    }

    /// Magnitude of the frequency response at `f` (sample rate `fs`).
    #[must_use]
    pub fn gain(&self, f: f64, fs: f64) -> f64 {
        let w = 2.0 * PI * f / fs;
        let (z1r, z1i) = ((-w).cos(), (-w).sin());
        let (z2r, z2i) = ((-2.0 * w).cos(), (-2.0 * w).sin());
        let nr = self.b[0] + self.b[1] * z1r + self.b[2] * z2r;
        let ni = self.b[1] * z1i + self.b[2] * z2i;
        let dr = 1.0 + self.a[0] * z1r + self.a[1] * z2r;
        let di = self.a[0] * z1i + self.a[1] * z2i;
        ((nr * nr + ni * ni) / (dr * dr + di * di)).sqrt()
    }
}

/// Even-order Butterworth low-pass (order 2 or 4), a cascade of biquads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Butterworth {
    sections: [Biquad; 2],
    n: usize,
}

impl Butterworth {
    /// A Butterworth low-pass of `order` (2 or 4) with cut-off `fc` at `fs`.
    #[must_use]
    pub fn new(order: usize, fc: f64, fs: f64) -> Self {
        let n = (order / 2).clamp(1, 2);
        let order = 2 * n;
        let mut sections = [Biquad::lowpass(fc, fs, std::f64::consts::FRAC_1_SQRT_2); 2];
        for (k, s) in sections.iter_mut().enumerate().take(n) {
            let theta = PI * (2 * k + 1) as f64 / (2 * order) as f64;
            *s = Biquad::lowpass(fc, fs, 1.0 / (2.0 * theta.cos()));
        }
        Butterworth { sections, n }
    }

    /// Sets the state to the steady state of a constant input `x`.
    pub fn settle(&mut self, x: f64) {
        for s in self.sections.iter_mut().take(self.n) {
            s.settle(x);
        }
    }

    /// Filters one sample.
    #[inline]
    pub fn process(&mut self, x: f64) -> f64 {
        let mut y = x;
        for s in self.sections.iter_mut().take(self.n) {
            y = s.process(y);
        }
        y
    }

    /// Magnitude of the frequency response at `f`.
    #[must_use]
    pub fn gain(&self, f: f64, fs: f64) -> f64 {
        self.sections
            .iter()
            .take(self.n)
            .map(|s| s.gain(f, fs))
            .product()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine_gain(filter: &Butterworth, f: f64, fs: f64) -> f64 {
        let mut flt = *filter;
        let n = (fs * 4.0) as usize;
        let mut peak: f64 = 0.0;
        for i in 0..n {
            let y = flt.process((2.0 * PI * f * i as f64 / fs).sin());
            if i > n / 2 {
                peak = peak.max(y.abs());
            }
        }
        peak
    }

    #[test]
    fn anti_alias_filter_has_unit_dc_gain() {
        let mut f = Butterworth::new(4, 60.0, 1000.0);
        let mut y = 0.0;
        for _ in 0..2000 {
            y = f.process(3.7);
        }
        assert!((y - 3.7).abs() < 1e-9, "{y}");
        assert!((f.gain(0.0, 1000.0) - 1.0).abs() < 1e-12);
        let mut g = Butterworth::new(4, 60.0, 1000.0);
        g.settle(2.0);
        assert!((g.process(2.0) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn anti_alias_filter_attenuates_above_the_log_nyquist() {
        let f = Butterworth::new(4, 60.0, 1000.0);
        // -3 dB at the cut-off.
        assert!((f.gain(60.0, 1000.0) - std::f64::consts::FRAC_1_SQRT_2).abs() < 0.01);
        // Passband: the gait and negotiation band is untouched.
        assert!(f.gain(10.0, 1000.0) > 0.999);
        // Above 100 Hz (Nyquist of the 200 Hz log): at least -13 dB, and
        // what would alias onto the band below 20 Hz (180-220 Hz) at least -40 dB.
        for hz in [100.0, 150.0, 180.0, 220.0, 300.0, 450.0] {
            let g = f.gain(hz, 1000.0);
            let measured = sine_gain(&f, hz, 1000.0);
            assert!((g - measured).abs() < 0.02, "{hz} Hz: {g} vs {measured}");
            assert!(g < 0.22, "{hz} Hz gain {g}");
            if hz >= 180.0 {
                assert!(g < 0.01, "{hz} Hz gain {g}");
            }
        }
    }
}
