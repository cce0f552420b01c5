//! The radar altimeter of the terminal phase: height above the ground under the stage (the
//! recovery pad's altitude: flat ground around the pad), white noise of σ = max(σ₀, k·h), no
//! reading beyond its maximum range. The beam is taken as stabilised to the vertical (or the slant
//! range corrected by the attitude), so the tilt does not enter.

use crate::random::Rng;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadarErrors {
    /// Noise floor σ₀ [m] and the fraction of the height k [-] (1σ).
    pub sigma: f64,
    pub sigma_fraction: f64,
    /// Maximum range [m]: no reading above it.
    pub max_range: f64,
}

/// The terminal-phase altimeter class of spec/plant.md §11b (assumed: 0.5 m or 1 % of range 1σ,
/// range 5 km, the upper end of 3–5 km).
pub const TERMINAL_RADAR: RadarErrors = RadarErrors { sigma: 0.5, sigma_fraction: 0.01, max_range: 5_000.0 };

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadarReading {
    /// Height above the ground [m] (the last one held while not valid; 0 before the first).
    pub height: f64,
    /// Whether the ground is within range.
    pub valid: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct RadarAltimeter {
    pub errors: RadarErrors,
    pub rng: Rng,
    pub reading: RadarReading,
}

impl RadarAltimeter {
    pub fn new(errors: &RadarErrors, rng: Rng) -> RadarAltimeter {
        RadarAltimeter { errors: *errors, rng, reading: RadarReading { height: 0.0, valid: false } }
    }

    /// The reading at a true height above the ground h [m].
    pub fn sample(&mut self, h: f64) -> RadarReading {
        let e = &self.errors;
        // one draw per sample whether in range or not, so the stream does not depend on the path
        let n = self.rng.normal();
        if h > e.max_range {
            self.reading.valid = false;
        } else {
            self.reading = RadarReading { height: h + e.sigma.max(e.sigma_fraction * h.abs()) * n, valid: true };
        }
        self.reading
    }
}

#[cfg(test)]
mod tests {
    use super::super::noise::stats::mean_std;
    use super::*;

    #[test]
    fn the_noise_is_the_floor_low_down_and_a_fraction_higher_up_and_none_beyond_range() {
        let mut r = RadarAltimeter::new(&TERMINAL_RADAR, Rng::new(2));
        for (h, sigma) in [(10.0, 0.5), (2_000.0, 20.0)] {
            let xs: Vec<f64> = (0..50_000).map(|_| r.sample(h).height - h).collect();
            let (m, s) = mean_std(&xs);
            assert!(m.abs() < 0.02 * sigma && (s / sigma - 1.0).abs() < 0.02, "{h}: {m} {s}");
        }
        let held = r.sample(100.0);
        let beyond = r.sample(6_000.0);
        assert!(!beyond.valid && beyond.height == held.height);
    }
}
