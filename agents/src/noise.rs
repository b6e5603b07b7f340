//! Random processes of a partner: the Ornstein-Uhlenbeck grasp drift and the
//! lognormal reaction time. Written by hand (a few lines each, exact
//! discretisations); `rand_distr` provides the normal/lognormal draws.

use rand::Rng;
use rand_distr::{Distribution, LogNormal, StandardNormal};

/// An Ornstein-Uhlenbeck process with stationary sigma `sigma` and time
/// constant `tau`, advanced with the exact discretisation
/// `x' = x e^{-dt/tau} + sigma sqrt(1 - e^{-2 dt/tau}) n`, `n ~ N(0, 1)`.
#[derive(Debug, Clone)]
pub struct OrnsteinUhlenbeck {
    x: f64,
    decay: f64,
    kick: f64,
}

impl OrnsteinUhlenbeck {
    /// A process sampled every `dt` seconds, started from its stationary law.
    pub fn new<R: Rng + ?Sized>(sigma: f64, tau: f64, dt: f64, rng: &mut R) -> Self {
        let decay = (-dt / tau).exp();
        let kick = sigma * (1.0 - decay * decay).max(0.0).sqrt();
        let n: f64 = StandardNormal.sample(rng);
        OrnsteinUhlenbeck {
            x: sigma * n,
            decay,
            kick,
        }
    }

    /// The current value.
    #[must_use]
    pub fn value(&self) -> f64 {
        self.x
    }

    /// Advances by one `dt` and returns the new value.
    pub fn step<R: Rng + ?Sized>(&mut self, rng: &mut R) -> f64 {
        let n: f64 = StandardNormal.sample(rng);
        self.x = self.x * self.decay + self.kick * n;
        self.x
    }
}

/// Draws a reaction time from a lognormal with the given arithmetic `mean`
/// and log-space sigma: `mu = ln(mean) - sigma^2 / 2`.
pub fn reaction_time<R: Rng + ?Sized>(mean: f64, log_sigma: f64, rng: &mut R) -> f64 {
    if log_sigma <= 0.0 {
        return mean;
    }
    let mu = mean.ln() - 0.5 * log_sigma * log_sigma;
    LogNormal::new(mu, log_sigma)
        .map(|d| d.sample(rng))
        .unwrap_or(mean)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn ou_has_its_stationary_sigma_and_correlation_time() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (sigma, tau, dt) = (0.8, 3.0, 0.01);
        let mut ou = OrnsteinUhlenbeck::new(sigma, tau, dt, &mut rng);
        let n = 400_000; // 4000 s = 1333 time constants
        let lag = (tau / dt) as usize;
        let mut xs = Vec::with_capacity(n);
        for _ in 0..n {
            xs.push(ou.step(&mut rng));
        }
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!((var.sqrt() - sigma).abs() < 0.06, "sigma {}", var.sqrt());
        assert!(mean.abs() < 0.1, "mean {mean}");
        // Autocorrelation at lag tau is e^-1.
        let c = xs
            .windows(lag + 1)
            .map(|w| (w[0] - mean) * (w[lag] - mean))
            .sum::<f64>()
            / (n - lag) as f64
            / var;
        assert!((c - (-1.0f64).exp()).abs() < 0.06, "rho(tau) {c}");
    }

    #[test]
    fn lognormal_reaction_time_has_its_mean_and_spread() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let n = 50_000;
        let xs: Vec<f64> = (0..n)
            .map(|_| reaction_time(0.25, 0.25, &mut rng))
            .collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        assert!((mean - 0.25).abs() < 0.004, "mean {mean}");
        let mut s = xs.clone();
        s.sort_by(f64::total_cmp);
        let (p5, p95) = (s[n / 20], s[n - n / 20]);
        assert!(p5 > 0.14 && p95 < 0.40, "5-95 % range {p5}..{p95}");
        assert!(xs.iter().all(|&x| x > 0.0));
    }
}
