//! Air data: angle of attack, sideslip and Mach number as a booster's air-data system senses
//! them. On a base-first descent the probes sit in the wake of the engine and the base, so the
//! flow angles carry biases of degrees (spec/plant.md §11b); Mach from the static and total
//! pressures carries a scale error. A setting without air data at all (`air.available` false)
//! gives no reading: the guidance must then fly without a measured wind.

use crate::random::Rng;

const DEG: f64 = std::f64::consts::PI / 180.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirDataErrors {
    /// Whether the vehicle has an air-data system.
    pub available: bool,
    /// Bias of α and β [rad] (1σ, drawn per run) and their white noise [rad] (1σ per sample).
    pub angle_bias: f64,
    pub angle_noise: f64,
    /// Scale error of the Mach number [-] (1σ, per run).
    pub mach_scale: f64,
}

/// A base-first booster's air data (assumed, spec/plant.md §11b's "α/β errors of degrees"): 2°
/// bias, 0.5° noise, 3 % on Mach.
pub const BASE_FIRST_AIR_DATA: AirDataErrors = AirDataErrors { available: true, angle_bias: 2.0 * DEG, angle_noise: 0.5 * DEG, mach_scale: 0.03 };

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirDataReading {
    pub alpha: f64,
    pub beta: f64,
    pub mach: f64,
    pub valid: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct AirData {
    pub errors: AirDataErrors,
    /// The per-run biases of α and β [rad] and the Mach factor [-].
    pub bias: [f64; 2],
    pub mach_factor: f64,
    pub rng: Rng,
}

impl AirData {
    pub fn draw(errors: &AirDataErrors, mut rng: Rng) -> AirData {
        let bias = [errors.angle_bias * rng.normal(), errors.angle_bias * rng.normal()];
        let mach_factor = 1.0 + errors.mach_scale * rng.normal();
        AirData { errors: *errors, bias, mach_factor, rng }
    }

    pub fn sample(&mut self, alpha: f64, beta: f64, mach: f64) -> AirDataReading {
        // σ per sample whatever the step
        let (na, nb) = (self.errors.angle_noise * self.rng.normal(), self.errors.angle_noise * self.rng.normal());
        if !self.errors.available {
            return AirDataReading { alpha: 0.0, beta: 0.0, mach: 0.0, valid: false };
        }
        AirDataReading { alpha: alpha + self.bias[0] + na, beta: beta + self.bias[1] + nb, mach: mach * self.mach_factor, valid: true }
    }
}

#[cfg(test)]
mod tests {
    use super::super::noise::stats::mean_std;
    use super::*;

    #[test]
    fn the_flow_angles_carry_a_per_run_bias_of_their_sigma_and_no_air_data_gives_no_reading() {
        let biases: Vec<f64> = (0..4000).map(|s| AirData::draw(&BASE_FIRST_AIR_DATA, Rng::new(s)).sample(0.1, 0.0, 2.0).alpha - 0.1).collect();
        let (m, s) = mean_std(&biases);
        let expected = (2.0f64.powi(2) + 0.5f64.powi(2)).sqrt() * DEG;
        assert!(m.abs() < 0.1 * DEG && (s / expected - 1.0).abs() < 0.05, "{m} {s}");
        let none = AirDataErrors { available: false, ..BASE_FIRST_AIR_DATA };
        assert!(!AirData::draw(&none, Rng::new(1)).sample(0.1, 0.0, 2.0).valid);
    }
}
