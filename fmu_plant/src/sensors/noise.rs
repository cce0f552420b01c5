//! The random processes of the sensor errors: white noise of a given density and the first-order
//! Gauss–Markov process (a bias that drifts with a correlation time), each drawn from a sensor's
//! own seeded stream (crate::random).

use crate::random::Rng;
use nalgebra::Vector3;

/// White noise averaged over a sample interval h [s] from its density N [unit·√s]: standard
/// deviation N/√h (an integrating sensor's output Δx/h; e.g. velocity random walk for an
/// accelerometer, angle random walk for a gyro). Zero for h ≤ 0.
pub fn white(density: f64, h: f64, rng: &mut Rng) -> f64 {
    if h <= 0.0 || density == 0.0 {
        return 0.0;
    }
    density / h.sqrt() * rng.normal()
}

/// Three independent [`white`] samples.
pub fn white3(density: f64, h: f64, rng: &mut Rng) -> Vector3<f64> {
    Vector3::new(white(density, h, rng), white(density, h, rng), white(density, h, rng))
}

/// A first-order Gauss–Markov process x' = −x/τ + w of stationary standard deviation σ and
/// correlation time τ [s], sampled exactly: x_{k+1} = φ x_k + σ √(1 − φ²) n_k, φ = e^{−h/τ}
/// (Brown & Hwang, Introduction to Random Signals, §4.2). It starts stationary (x_0 ~ N(0, σ²)),
/// so its statistics hold from the first sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussMarkov {
    pub sigma: f64,
    pub tau: f64,
    pub x: f64,
}

impl GaussMarkov {
    pub fn stationary(sigma: f64, tau: f64, rng: &mut Rng) -> GaussMarkov {
        GaussMarkov { sigma, tau, x: if sigma == 0.0 { 0.0 } else { sigma * rng.normal() } }
    }

    /// The process h seconds later.
    pub fn advance(&mut self, h: f64, rng: &mut Rng) -> f64 {
        if self.sigma == 0.0 || h <= 0.0 {
            return self.x;
        }
        let phi = (-h / self.tau.max(f64::MIN_POSITIVE)).exp();
        self.x = phi * self.x + self.sigma * (1.0 - phi * phi).sqrt() * rng.normal();
        self.x
    }
}

/// Three independent [`GaussMarkov`] processes of the same σ and τ.
pub fn gauss_markov3(sigma: f64, tau: f64, rng: &mut Rng) -> [GaussMarkov; 3] {
    [GaussMarkov::stationary(sigma, tau, rng), GaussMarkov::stationary(sigma, tau, rng), GaussMarkov::stationary(sigma, tau, rng)]
}

/// Advance three processes by h and return their values.
pub fn advance3(p: &mut [GaussMarkov; 3], h: f64, rng: &mut Rng) -> Vector3<f64> {
    Vector3::new(p[0].advance(h, rng), p[1].advance(h, rng), p[2].advance(h, rng))
}

#[cfg(test)]
pub mod stats {
    /// Mean and standard deviation of a sample.
    pub fn mean_std(xs: &[f64]) -> (f64, f64) {
        let n = xs.len() as f64;
        let m = xs.iter().sum::<f64>() / n;
        (m, (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt())
    }

    /// Sample autocorrelation at a lag of k samples (normalised by the variance).
    pub fn autocorrelation(xs: &[f64], k: usize) -> f64 {
        let (m, s) = mean_std(xs);
        let n = xs.len() - k;
        (0..n).map(|i| (xs[i] - m) * (xs[i + k] - m)).sum::<f64>() / (n as f64 * s * s)
    }
}

#[cfg(test)]
mod tests {
    use super::stats::*;
    use super::*;

    #[test]
    fn white_noise_has_the_density_over_the_root_of_the_interval() {
        let mut r = Rng::new(3);
        let xs: Vec<f64> = (0..100_000).map(|_| white(2.0, 0.04, &mut r)).collect();
        let (m, s) = mean_std(&xs);
        // σ = 2/√0.04 = 10; the sample σ of 1e5 draws is within 1 % (σ/√(2n) = 0.22 %).
        assert!(m.abs() < 0.1 && (s - 10.0).abs() < 0.1, "{m} {s}");
        assert_eq!(white(2.0, 0.0, &mut r), 0.0);
    }

    /// The analytic autocorrelation of a first-order Markov process is e^{−|Δt|/τ}.
    #[test]
    fn gauss_markov_has_its_sigma_and_correlation_time() {
        let mut r = Rng::new(11);
        let (sigma, tau, h) = (0.5, 2.0, 0.1);
        // several independent realisations, each much longer than τ
        let mut all = Vec::new();
        let mut rho = 0.0;
        for _ in 0..20 {
            let mut p = GaussMarkov::stationary(sigma, tau, &mut r);
            let xs: Vec<f64> = (0..20_000).map(|_| p.advance(h, &mut r)).collect();
            rho += autocorrelation(&xs, 20) / 20.0;
            all.extend(xs);
        }
        let (m, s) = mean_std(&all);
        assert!(m.abs() < 0.02 && (s - sigma).abs() < 0.02 * sigma, "{m} {s}");
        let expected = (-20.0 * h / tau).exp(); // e^{-1}
        assert!((rho - expected).abs() < 0.02, "{rho} vs {expected}");
    }
}
