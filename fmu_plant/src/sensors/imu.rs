//! The inertial measurement unit: an accelerometer triad (specific force) and a gyro triad
//! (inertial angular rate), both in body axes, sampled at the plant's output rate. Each triad's
//! reading of a true vector x over a sample interval h is (spec/plant.md §11b; Titterton & Weston,
//! Strapdown Inertial Navigation Technology, §8):
//!
//!   y = (I + S + M) x + b₀ + b(t) + n,
//!
//! S the diagonal scale-factor errors, M the off-diagonal misalignment (small angles), b₀ the
//! turn-on bias, b(t) the in-run bias drift (first-order Gauss–Markov), n the white noise of
//! density N (velocity or angle random walk) averaged over h. S, M and b₀ are drawn once per run.

use super::noise::{GaussMarkov, advance3, gauss_markov3, white3};
use crate::random::Rng;
use nalgebra::{Matrix3, Vector3};

use crate::vehicle::G0;

const DEG: f64 = std::f64::consts::PI / 180.0;
/// One hour [s].
const HOUR: f64 = 3600.0;

/// The error magnitudes of one triad (1σ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriadErrors {
    /// Turn-on bias [unit].
    pub bias: f64,
    /// In-run bias drift, stationary σ [unit], and its correlation time [s].
    pub bias_drift: f64,
    pub bias_tau: f64,
    /// White-noise density [unit·√s] (velocity / angle random walk).
    pub noise_density: f64,
    /// Scale-factor error [-] (1e-6 = 1 ppm).
    pub scale_factor: f64,
    /// Axis misalignment [rad] (each of the six off-diagonal terms).
    pub misalignment: f64,
}

/// A tactical-grade IMU, the Honeywell HG1700 class (spec/plant.md §11b from the manufacturer's
/// data sheet: accelerometer bias 1 mg, velocity random walk 0.065 ft/s/√h; gyro bias 1 °/h,
/// angle random walk 0.125 °/√h). Not on the sheet (assumed): scale factors 300 / 150 ppm (the
/// table's assumption), misalignment 0.5 mrad (a typical calibrated-triad figure), an in-run
/// drift of a tenth of the bias with a 600 s correlation time (the table's 300–3600 s range).
pub const HG1700_ACCEL: TriadErrors = TriadErrors {
    bias: 1e-3 * G0,
    bias_drift: 1e-4 * G0,
    bias_tau: 600.0,
    noise_density: 0.065 * 0.3048 / 60.0,
    scale_factor: 300e-6,
    misalignment: 0.5e-3,
};

/// The gyros of the HG1700 class (see [`HG1700_ACCEL`]).
pub const HG1700_GYRO: TriadErrors = TriadErrors {
    bias: 1.0 * DEG / HOUR,
    bias_drift: 0.1 * DEG / HOUR,
    bias_tau: 600.0,
    noise_density: 0.125 * DEG / 60.0,
    scale_factor: 150e-6,
    misalignment: 0.5e-3,
};

/// The error magnitudes of both triads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuErrors {
    pub accel: TriadErrors,
    pub gyro: TriadErrors,
}

impl ImuErrors {
    pub const HG1700: ImuErrors = ImuErrors { accel: HG1700_ACCEL, gyro: HG1700_GYRO };
}

/// One triad's per-run errors and its evolving state.
#[derive(Debug, Clone, PartialEq)]
pub struct Triad {
    /// I + S + M.
    pub transfer: Matrix3<f64>,
    pub bias: Vector3<f64>,
    pub drift: [GaussMarkov; 3],
    pub noise_density: f64,
    pub rng: Rng,
}

impl Triad {
    /// Draw a triad's per-run errors from its stream.
    pub fn draw(e: &TriadErrors, mut rng: Rng) -> Triad {
        let mut transfer = Matrix3::identity();
        for i in 0..3 {
            transfer[(i, i)] += e.scale_factor * rng.normal();
        }
        for i in 0..3 {
            for j in 0..3 {
                if i != j {
                    transfer[(i, j)] = e.misalignment * rng.normal();
                }
            }
        }
        let bias = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * e.bias;
        let drift = gauss_markov3(e.bias_drift, e.bias_tau, &mut rng);
        Triad { transfer, bias, drift, noise_density: e.noise_density, rng }
    }

    /// The reading of the true vector x over a sample interval of h seconds (module doc).
    pub fn measure(&mut self, x: &Vector3<f64>, h: f64) -> Vector3<f64> {
        let drift = advance3(&mut self.drift, h, &mut self.rng);
        self.transfer * x + self.bias + drift + white3(self.noise_density, h, &mut self.rng)
    }
}

/// The IMU: both triads.
#[derive(Debug, Clone, PartialEq)]
pub struct Imu {
    pub accel: Triad,
    pub gyro: Triad,
}

impl Imu {
    pub fn draw(e: &ImuErrors, accel_stream: Rng, gyro_stream: Rng) -> Imu {
        Imu { accel: Triad::draw(&e.accel, accel_stream), gyro: Triad::draw(&e.gyro, gyro_stream) }
    }

    /// (specific force [m/s²], angular rate [rad/s]) as sensed, body axes.
    pub fn measure(&mut self, specific_force_b: &Vector3<f64>, rate_b: &Vector3<f64>, h: f64) -> (Vector3<f64>, Vector3<f64>) {
        (self.accel.measure(specific_force_b, h), self.gyro.measure(rate_b, h))
    }
}

#[cfg(test)]
mod tests {
    use super::super::noise::stats::mean_std;
    use super::*;

    /// A static accelerometer (1 g along x): over many runs, the reading's run-to-run spread is
    /// the turn-on bias and scale factor combined, and within a run the sample-to-sample noise is
    /// N/√h; against the data-sheet figures, not the code's own numbers.
    #[test]
    fn a_static_accelerometer_reads_one_g_with_the_hg1700_errors() {
        let h = 0.01;
        let truth = Vector3::new(G0, 0.0, 0.0);
        let mut run_means = Vec::new();
        let mut noise = Vec::new();
        for seed in 0..400u64 {
            let mut t = Triad::draw(&HG1700_ACCEL, Rng::new(seed));
            let ys: Vec<f64> = (0..400).map(|_| t.measure(&truth, h).x).collect();
            run_means.push(mean_std(&ys).0);
            noise.extend(ys.windows(2).map(|w| (w[1] - w[0]) / 2f64.sqrt()));
        }
        let (m, s) = mean_std(&run_means);
        // bias 1 mg ⊕ drift 0.1 mg ⊕ scale 300 ppm · 1 g: √(1 + 0.01 + 0.09) mg = 1.049 mg
        let expected = 1e-3 * G0 * (1.0f64 + 0.01 + 0.09).sqrt();
        assert!((m - G0).abs() < 3.0 * expected / 20.0, "mean {m}");
        assert!((s / expected - 1.0).abs() < 0.12, "run-to-run σ {s} vs {expected}");
        // 0.065 ft/s/√h = 3.30e-4 m/s/√s → σ = 3.30e-3 m/s² at 100 Hz
        let (_, sn) = mean_std(&noise);
        assert!((sn / 3.302e-3 - 1.0).abs() < 0.02, "noise σ {sn}");
    }

    /// A gyro on a constant-rate table: the mean error is its bias, and the angle error grows as a
    /// random walk of 0.125 °/√h (the data sheet's figure).
    #[test]
    fn a_gyro_at_constant_rate_walks_its_angle_at_the_hg1700_figure() {
        let h = 0.01;
        let e = TriadErrors { bias: 0.0, bias_drift: 0.0, scale_factor: 0.0, misalignment: 0.0, ..HG1700_GYRO };
        let rate = Vector3::new(0.0, 0.2, 0.0);
        let mut finals = Vec::new();
        for seed in 0..300u64 {
            let mut t = Triad::draw(&e, Rng::new(seed));
            let angle_error: f64 = (0..6000).map(|_| (t.measure(&rate, h).y - 0.2) * h).sum();
            finals.push(angle_error);
        }
        let (_, s) = mean_std(&finals);
        // after 60 s: 0.125 °/√h · √(60 s / 3600 s/h) = 0.01614°
        let expected = 0.125 * DEG * (60.0f64 / 3600.0).sqrt();
        assert!((s / expected - 1.0).abs() < 0.1, "{} vs {}", s / DEG, expected / DEG);
    }

    #[test]
    fn an_error_free_triad_reads_the_truth_and_a_seed_gives_one_stream() {
        let zero = TriadErrors { bias: 0.0, bias_drift: 0.0, bias_tau: 600.0, noise_density: 0.0, scale_factor: 0.0, misalignment: 0.0 };
        let x = Vector3::new(1.5, -2.0, 9.0);
        assert_eq!(Triad::draw(&zero, Rng::new(5)).measure(&x, 0.01), x);
        let a: Vec<_> = { let mut t = Triad::draw(&HG1700_ACCEL, Rng::new(5)); (0..5).map(|_| t.measure(&x, 0.01)).collect() };
        let b: Vec<_> = { let mut t = Triad::draw(&HG1700_ACCEL, Rng::new(5)); (0..5).map(|_| t.measure(&x, 0.01)).collect() };
        let c: Vec<_> = { let mut t = Triad::draw(&HG1700_ACCEL, Rng::new(6)); (0..5).map(|_| t.measure(&x, 0.01)).collect() };
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
