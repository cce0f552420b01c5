//! The GNSS receiver: position and Earth-relative velocity fixes in the recovery-pad frame at its
//! update rate, each published a latency after the epoch it is valid for, with no fix inside an
//! outage window. The position error is a first-order Gauss–Markov process per axis (the slowly
//! varying ephemeris, clock and atmospheric errors of a single-frequency SPS receiver, or what is
//! left of them after a differential correction), its σ a floor plus a part proportional to the
//! distance from the reference station at the recovery pad (the "1 cm + 1 ppm" of an RTK data
//! sheet); the velocity error white (Doppler). The receiver's ECEF fix is expressed in the RP frame, the
//! pad's local level: "horizontal" and "vertical" are the pad's (within 3° of the local ones at
//! the DRL's 340 km).

use super::noise::{GaussMarkov, advance3, gauss_markov3};
use crate::random::Rng;
use nalgebra::Vector3;
use std::collections::VecDeque;

/// The receiver's error magnitudes (1σ) and timing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GnssErrors {
    /// Position error per horizontal axis and vertical [m] at the reference station, its growth
    /// with the distance from it (the baseline) [m/m], its correlation time [s]: 1σ per axis
    /// σ₀ + ppm · |r_RP|.
    pub sigma_horizontal: f64,
    pub sigma_vertical: f64,
    pub ppm: f64,
    pub position_tau: f64,
    /// Velocity error per axis [m/s].
    pub sigma_velocity: f64,
    /// Fixes per second [Hz] and the delay from a fix's epoch to its output [s].
    pub rate: f64,
    pub latency: f64,
    /// An outage: no fix for epochs in [start, start + duration) [s] (duration 0: none).
    pub outage_start: f64,
    pub outage_duration: f64,
}

/// A single-frequency receiver to the GPS SPS Performance Standard (5th ed., 2020, §3.8: global
/// average position accuracy ≤ 9 m horizontal, ≤ 15 m vertical, 95 %): 1σ = 9 m / 2.45 = 3.7 m per
/// horizontal axis (2-D radius at 95 %) and 15 m / 1.96 = 7.7 m vertical. Assumed, receiver class
/// (spec/plant.md §11b): 0.05 m/s velocity, a 60 s correlation time of the position error, 10 Hz
/// fixes, 100 ms latency; no outage.
pub const GPS_SPS: GnssErrors = GnssErrors {
    sigma_horizontal: 9.0 / 2.45,
    sigma_vertical: 15.0 / 1.96,
    ppm: 0.0,
    position_tau: 60.0,
    sigma_velocity: 0.05,
    rate: 10.0,
    latency: 0.1,
    outage_start: 0.0,
    outage_duration: 0.0,
};

/// A dual-frequency RTK receiver whose reference station stands at the recovery pad (the
/// default: DESIGN.md §8's 1 m landing needs a differential fix; the SPS's metres are the miss
/// by themselves). Position 1 cm + 1 ppm per horizontal axis and 2 cm + 1 ppm vertical, 1σ (a
/// fixed-ambiguity RTK solution as receiver data sheets give it, e.g. the NovAtel OEM7 family's
/// "RTK 1 cm + 1 ppm RMS", the vertical taken twice the horizontal as the satellite geometry
/// makes it); velocity 0.03 m/s (the same data sheets); the timing of GPS_SPS (10 Hz, 100 ms);
/// assumed: the 60 s correlation time of the residual (multipath and the tropospheric
/// difference over the baseline).
pub const RTK_PAD_REFERENCE: GnssErrors = GnssErrors {
    sigma_horizontal: 0.01,
    sigma_vertical: 0.02,
    ppm: 1e-6,
    position_tau: 60.0,
    sigma_velocity: 0.03,
    rate: 10.0,
    latency: 0.1,
    outage_start: 0.0,
    outage_duration: 0.0,
};

/// The receiver's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GnssReading {
    pub r: Vector3<f64>,
    pub v: Vector3<f64>,
    /// The epoch the fix is valid for [s].
    pub epoch: f64,
    /// Whether a fix is being received (false before the first fix and inside an outage; the
    /// last fix is held then).
    pub valid: bool,
}

/// A truth sample kept for the latency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub r: Vector3<f64>,
    pub v: Vector3<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Gnss {
    pub errors: GnssErrors,
    pub position_error: [GaussMarkov; 3],
    pub rng: Rng,
    /// Truth samples of the last latency + one epoch, oldest first.
    pub history: VecDeque<Sample>,
    /// Index of the last epoch fixed (t = k / rate), if any.
    pub last_epoch: Option<i64>,
    pub reading: GnssReading,
}

impl Gnss {
    pub fn draw(errors: &GnssErrors, mut rng: Rng) -> Gnss {
        let mut position_error = gauss_markov3(errors.sigma_horizontal, errors.position_tau, &mut rng);
        position_error[2] = GaussMarkov::stationary(errors.sigma_vertical, errors.position_tau, &mut rng);
        let reading = GnssReading { r: Vector3::zeros(), v: Vector3::zeros(), epoch: f64::NEG_INFINITY, valid: false };
        Gnss { errors: *errors, position_error, rng, history: VecDeque::new(), last_epoch: None, reading }
    }

    fn in_outage(&self, t: f64) -> bool {
        let e = &self.errors;
        e.outage_duration > 0.0 && t >= e.outage_start && t < e.outage_start + e.outage_duration
    }

    /// The receiver at time t with the true state there: the newest epoch whose latency has
    /// passed, if new, becomes the fix (the truth at the epoch, interpolated, plus the errors).
    pub fn sample(&mut self, t: f64, r: &Vector3<f64>, v: &Vector3<f64>) -> GnssReading {
        self.history.push_back(Sample { t, r: *r, v: *v });
        let rate = self.errors.rate.max(f64::MIN_POSITIVE);
        let k = ((t - self.errors.latency) * rate + 1e-9).floor() as i64;
        let epoch = k as f64 / rate;
        // keep the samples that bracket this and later epochs
        while self.history.len() > 2 && self.history[1].t <= epoch {
            self.history.pop_front();
        }
        if self.last_epoch.is_some_and(|last| k <= last) {
            self.reading.valid = !self.in_outage(epoch) && self.reading.valid;
            return self.reading;
        }
        let Some(truth) = interpolate(&self.history, epoch) else {
            return self.reading; // the epoch precedes the first sample (the run's start)
        };
        let h = self.last_epoch.map_or(0.0, |last| (k - last) as f64 / rate);
        self.last_epoch = Some(k);
        let dr = baseline_scaled(&advance3(&mut self.position_error, h, &mut self.rng), &self.errors, truth.r.norm());
        let dv = Vector3::new(self.rng.normal(), self.rng.normal(), self.rng.normal()) * self.errors.sigma_velocity;
        if self.in_outage(epoch) {
            self.reading.valid = false;
        } else {
            self.reading = GnssReading { r: truth.r + dr, v: truth.v + dv, epoch, valid: true };
        }
        self.reading
    }
}

/// The position error at a baseline of `baseline` [m] from the reference station: the
/// Gauss–Markov processes (of σ₀ per axis) scaled to σ₀ + ppm · baseline (an axis without a floor
/// σ₀ has no error).
fn baseline_scaled(dr: &Vector3<f64>, e: &GnssErrors, baseline: f64) -> Vector3<f64> {
    let scale = |sigma: f64| if sigma > 0.0 { 1.0 + e.ppm * baseline / sigma } else { 0.0 };
    let (h, v) = (scale(e.sigma_horizontal), scale(e.sigma_vertical));
    Vector3::new(dr.x * h, dr.y * h, dr.z * v)
}

/// The truth at time t, linear between the samples that bracket it (None before the first).
fn interpolate(h: &VecDeque<Sample>, t: f64) -> Option<Sample> {
    let first = h.front()?;
    if t < first.t - 1e-9 {
        return None;
    }
    let i = h.iter().position(|s| s.t >= t - 1e-12).unwrap_or(h.len() - 1);
    if i == 0 {
        return Some(h[0]);
    }
    let (a, b) = (h[i - 1], h[i]);
    let s = if b.t > a.t { ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0) } else { 1.0 };
    Some(Sample { t, r: a.r + (b.r - a.r) * s, v: a.v + (b.v - a.v) * s })
}

#[cfg(test)]
mod tests {
    use super::super::noise::stats::{autocorrelation, mean_std};
    use super::*;

    fn exact(rate: f64, latency: f64) -> GnssErrors {
        GnssErrors { sigma_horizontal: 0.0, sigma_vertical: 0.0, sigma_velocity: 0.0, rate, latency, ..RTK_PAD_REFERENCE }
    }

    /// A stage moving at a constant 100 m/s along x, sampled at 100 Hz: the 10 Hz receiver with
    /// 100 ms latency publishes, at 1.234 s, the fix of the 1.1 s epoch.
    #[test]
    fn a_fix_is_the_truth_of_its_epoch_published_a_latency_later() {
        let mut g = Gnss::draw(&exact(10.0, 0.1), Rng::new(1));
        let mut last = None;
        for k in 0..=123 {
            let t = k as f64 * 0.01 + 0.004;
            last = Some(g.sample(t, &Vector3::new(100.0 * t, 0.0, 5.0), &Vector3::new(100.0, 0.0, 0.0)));
        }
        let f = last.unwrap();
        assert!(f.valid && (f.epoch - 1.1).abs() < 1e-9, "{f:?}");
        assert!((f.r.x - 110.0).abs() < 1e-9 && f.r.z == 5.0 && f.v.x == 100.0, "{f:?}");
    }

    #[test]
    fn no_fix_inside_an_outage_and_the_last_one_held() {
        let e = GnssErrors { outage_start: 2.0, outage_duration: 1.0, ..exact(10.0, 0.0) };
        let mut g = Gnss::draw(&e, Rng::new(1));
        let mut seen = Vec::new();
        for k in 0..400 {
            let t = k as f64 * 0.01;
            seen.push((t, g.sample(t, &Vector3::new(t, 0.0, 0.0), &Vector3::zeros())));
        }
        for (t, f) in &seen {
            if *t >= 2.0 && *t < 3.0 {
                assert!(!f.valid && (f.epoch - 1.9).abs() < 1e-9, "{t} {f:?}");
            }
            if *t >= 3.0 {
                assert!(f.valid && (*t - f.epoch) < 0.1 + 1e-9, "{t} {f:?}");
            }
        }
    }

    /// The position error's σ per axis and its correlation time, against GPS SPS's figures.
    #[test]
    fn the_position_error_has_the_sps_sigma_and_its_correlation_time() {
        let mut xs = Vec::new();
        let mut zs = Vec::new();
        let mut rho = 0.0;
        let runs = 40;
        for seed in 0..runs {
            let mut g = Gnss::draw(&GPS_SPS, Rng::new(seed));
            let (mut ex, mut ez) = (Vec::new(), Vec::new());
            for k in 0..36_000 {
                let t = k as f64 * 0.1; // one sample per epoch, one hour
                let f = g.sample(t, &Vector3::zeros(), &Vector3::zeros());
                if f.valid {
                    ex.push(f.r.x);
                    ez.push(f.r.z);
                }
            }
            rho += autocorrelation(&ex, 600) / runs as f64; // a lag of 60 s = τ
            xs.extend(ex);
            zs.extend(ez);
        }
        let (_, sx) = mean_std(&xs);
        let (_, sz) = mean_std(&zs);
        assert!((sx / 3.673 - 1.0).abs() < 0.1 && (sz / 7.653 - 1.0).abs() < 0.1, "{sx} {sz}");
        // e^{-1} = 0.37 (a record of 60 τ: the sample mean's bias on it is ≈ 2τ/T = 3 %)
        assert!((rho - (-1.0f64).exp()).abs() < 0.05, "{rho}");
    }

    /// The RTK class's σ grows with the baseline: 1 cm + 1 ppm per horizontal axis and 2 cm +
    /// 1 ppm vertical, at the reference station and 20 km from it (a stage held there).
    #[test]
    fn the_rtk_error_is_a_floor_plus_a_part_proportional_to_the_baseline() {
        for (baseline, want_h, want_v) in [(0.0, 0.01, 0.02), (20e3, 0.03, 0.04)] {
            let (mut xs, mut zs) = (Vec::new(), Vec::new());
            for seed in 0..40 {
                let mut g = Gnss::draw(&RTK_PAD_REFERENCE, Rng::new(seed));
                let at = Vector3::new(baseline, 0.0, 0.0);
                for k in 0..6_000 {
                    let f = g.sample(k as f64 * 0.1, &at, &Vector3::zeros());
                    if f.valid {
                        xs.push(f.r.x - baseline);
                        zs.push(f.r.z);
                    }
                }
            }
            let ((_, sx), (_, sz)) = (mean_std(&xs), mean_std(&zs));
            assert!((sx / want_h - 1.0).abs() < 0.1 && (sz / want_v - 1.0).abs() < 0.1, "{baseline} m: {sx} {sz}");
        }
    }
}
