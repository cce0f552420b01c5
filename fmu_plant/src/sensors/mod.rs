//! The sensors block of the paper's Fig. 1 (issue #27; spec/plant.md §11b): what the onboard
//! guidance and controller can measure, as opposed to the plant's truth. One file per sensor:
//!
//! - [`imu`]: accelerometers and gyros in body axes (bias, scale factor, misalignment, bias
//!   drift, white noise), the Honeywell HG1700 tactical class by default;
//! - [`gnss`]: position and velocity in the RP frame at 10 Hz with latency and outages, an RTK
//!   receiver's accuracy (reference station at the recovery pad) by default, the GPS SPS
//!   Performance Standard's as the alternative class;
//! - [`radar_altimeter`]: height above the ground within its range;
//! - [`air_data`]: α, β and Mach with a base-first booster's errors, or none at all;
//! - [`noise`]: the random processes they share.
//!
//! With errors off (`sensors.errors` = 0, the default) every reading is the truth at its instant
//! (no latency, no sampling, no range limit), so the nominal flight is the error-free one. With
//! errors on, each sensor draws from its own stream of `sensors.seed` (deterministic as the
//! wind), so switching one error off leaves the others' draws unchanged.

pub mod air_data;
pub mod gnss;
pub mod imu;
pub mod noise;
pub mod radar_altimeter;

use crate::random::Rng;
use air_data::{AirData, AirDataErrors, AirDataReading};
use gnss::{Gnss, GnssErrors, GnssReading, Sample};
use imu::{Imu, ImuErrors, Triad};
use model_description::{StateError, StateReader, StateWriter};
use nalgebra::{Matrix3, Vector3};
use noise::GaussMarkov;
use radar_altimeter::{RadarAltimeter, RadarErrors, RadarReading};

/// The sensors' configuration: whether they err, the seed of their draws and each one's error
/// magnitudes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorConfig {
    pub errors: bool,
    pub seed: u64,
    pub imu: ImuErrors,
    pub gnss: GnssErrors,
    pub radar: RadarErrors,
    pub air: AirDataErrors,
}

impl SensorConfig {
    /// The default classes (imu::HG1700, gnss::RTK_PAD_REFERENCE, radar_altimeter::TERMINAL_RADAR,
    /// air_data::BASE_FIRST_AIR_DATA), errors off.
    pub const DEFAULT: SensorConfig = SensorConfig {
        errors: false,
        seed: 1,
        imu: ImuErrors::HG1700,
        gnss: gnss::RTK_PAD_REFERENCE,
        radar: radar_altimeter::TERMINAL_RADAR,
        air: air_data::BASE_FIRST_AIR_DATA,
    };
}

/// The true quantities the sensors measure, at one output instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    pub t: f64,
    /// Specific force [m/s²] and inertial angular rate [rad/s], body axes.
    pub specific_force_b: Vector3<f64>,
    pub rate_b: Vector3<f64>,
    /// Position [m] and Earth-relative velocity [m/s] in the RP frame.
    pub r_rp: Vector3<f64>,
    pub v_rp: Vector3<f64>,
    /// Height above the ground (the recovery pad's altitude) [m].
    pub height: f64,
    pub alpha: f64,
    pub beta: f64,
    pub mach: f64,
}

/// Everything the sensors output at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Readings {
    pub specific_force_b: Vector3<f64>,
    pub rate_b: Vector3<f64>,
    pub gnss: GnssReading,
    pub radar: RadarReading,
    pub air: AirDataReading,
}

impl Readings {
    /// Error-free readings: the truth.
    pub fn exact(x: &Truth) -> Readings {
        Readings {
            specific_force_b: x.specific_force_b,
            rate_b: x.rate_b,
            gnss: GnssReading { r: x.r_rp, v: x.v_rp, epoch: x.t, valid: true },
            radar: RadarReading { height: x.height, valid: true },
            air: AirDataReading { alpha: x.alpha, beta: x.beta, mach: x.mach, valid: true },
        }
    }
}

/// The sensors with their per-run errors and their state.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensors {
    pub errors: bool,
    pub imu: Imu,
    pub gnss: Gnss,
    pub radar: RadarAltimeter,
    pub air: AirData,
    /// Time of the last sample [s] (the IMU's sample interval runs from it).
    pub last_t: Option<f64>,
}

/// The stream of sensor k of a seed: one per sensor (0 accelerometers, 1 gyros, 2 GNSS, 3 radar,
/// 4 air data).
fn stream(seed: u64, k: u64) -> Rng {
    Rng::new(seed.wrapping_mul(8).wrapping_add(k))
}

impl Sensors {
    /// Draw a run's sensor errors.
    pub fn new(c: &SensorConfig) -> Sensors {
        Sensors {
            errors: c.errors,
            imu: Imu::draw(&c.imu, stream(c.seed, 0), stream(c.seed, 1)),
            gnss: Gnss::draw(&c.gnss, stream(c.seed, 2)),
            radar: RadarAltimeter::new(&c.radar, stream(c.seed, 3)),
            air: AirData::draw(&c.air, stream(c.seed, 4)),
            last_t: None,
        }
    }

    /// The readings at one output instant (called once per communication point, in time order).
    pub fn sample(&mut self, x: &Truth) -> Readings {
        let h = self.last_t.map_or(0.0, |t0| (x.t - t0).max(0.0));
        self.last_t = Some(x.t);
        if !self.errors {
            return Readings::exact(x);
        }
        let (f, w) = self.imu.measure(&x.specific_force_b, &x.rate_b, h);
        Readings { specific_force_b: f, rate_b: w, gnss: self.gnss.sample(x.t, &x.r_rp, &x.v_rp), radar: self.radar.sample(x.height), air: self.air.sample(x.alpha, x.beta, x.mach) }
    }

    /// The run's drawn constant errors, for the log.
    pub fn summary(&self) -> String {
        let (a, g) = (&self.imu.accel, &self.imu.gyro);
        format!(
            "accelerometer bias ({:.2e}, {:.2e}, {:.2e}) m/s2, gyro bias ({:.2e}, {:.2e}, {:.2e}) rad/s, GNSS position error ({:.2}, {:.2}, {:.2}) m, air-data α/β bias ({:.2}, {:.2}) deg, Mach factor {:.4}",
            a.bias.x, a.bias.y, a.bias.z, g.bias.x, g.bias.y, g.bias.z,
            self.gnss.position_error[0].x, self.gnss.position_error[1].x, self.gnss.position_error[2].x,
            self.air.bias[0].to_degrees(), self.air.bias[1].to_degrees(), self.air.mach_factor
        )
    }

    /// Append the sensors' state to an FMU state.
    pub fn save(&self, w: &mut StateWriter) {
        w.bool(self.errors);
        w.bool(self.last_t.is_some());
        w.f64(self.last_t.unwrap_or(0.0));
        for t in [&self.imu.accel, &self.imu.gyro] {
            w.f64s(t.transfer.as_slice());
            w.f64s(t.bias.as_slice());
            save_processes(w, &t.drift);
            w.f64(t.noise_density);
            save_rng(w, &t.rng);
        }
        let g = &self.gnss;
        let e = &g.errors;
        w.f64s(&[e.sigma_horizontal, e.sigma_vertical, e.ppm, e.position_tau, e.sigma_velocity, e.rate, e.latency, e.outage_start, e.outage_duration]);
        save_processes(w, &g.position_error);
        save_rng(w, &g.rng);
        w.u32(g.history.len() as u32);
        for s in &g.history {
            w.f64s(&[s.t, s.r.x, s.r.y, s.r.z, s.v.x, s.v.y, s.v.z]);
        }
        w.bool(g.last_epoch.is_some());
        w.u64(g.last_epoch.unwrap_or(0) as u64);
        let f = &g.reading;
        w.f64s(&[f.r.x, f.r.y, f.r.z, f.v.x, f.v.y, f.v.z, f.epoch]);
        w.bool(f.valid);
        let r = &self.radar;
        w.f64s(&[r.errors.sigma, r.errors.sigma_fraction, r.errors.max_range, r.reading.height]);
        w.bool(r.reading.valid);
        save_rng(w, &r.rng);
        let a = &self.air;
        w.bool(a.errors.available);
        w.f64s(&[a.errors.angle_bias, a.errors.angle_noise, a.errors.mach_scale, a.bias[0], a.bias[1], a.mach_factor]);
        save_rng(w, &a.rng);
    }

    /// The sensors of a saved FMU state, every value checked.
    pub fn load(r: &mut StateReader) -> Result<Sensors, StateError> {
        let errors = r.bool()?;
        let last_t = if r.bool()? { Some(finite(r.f64()?)?) } else { r.f64()?; None };
        let mut triads = Vec::new();
        for _ in 0..2 {
            let transfer = Matrix3::from_column_slice(&finites(r.f64s_exact(9)?)?);
            let bias = Vector3::from_column_slice(&finites(r.f64s_exact(3)?)?);
            let drift = load_processes(r)?;
            let noise_density = finite(r.f64()?)?;
            triads.push(Triad { transfer, bias, drift, noise_density, rng: load_rng(r)? });
        }
        let gyro = triads.pop().unwrap();
        let accel = triads.pop().unwrap();
        let e = finites(r.f64s_exact(9)?)?;
        let errors_g = GnssErrors { sigma_horizontal: e[0], sigma_vertical: e[1], ppm: e[2], position_tau: e[3], sigma_velocity: e[4], rate: e[5], latency: e[6], outage_start: e[7], outage_duration: e[8] };
        let position_error = load_processes(r)?;
        let rng = load_rng(r)?;
        let n = r.u32()? as usize;
        if n > MAX_GNSS_HISTORY {
            return Err(StateError(format!("RlvPlant state: {n} GNSS history samples (at most {MAX_GNSS_HISTORY})")));
        }
        let mut history = std::collections::VecDeque::with_capacity(n);
        for _ in 0..n {
            let s = finites(r.f64s_exact(7)?)?;
            history.push_back(Sample { t: s[0], r: Vector3::new(s[1], s[2], s[3]), v: Vector3::new(s[4], s[5], s[6]) });
        }
        let has_epoch = r.bool()?;
        let k = r.u64()? as i64;
        let f = r.f64s_exact(7)?;
        if f[..6].iter().any(|x| !x.is_finite()) || f[6].is_nan() || f[6] == f64::INFINITY {
            return Err(StateError("RlvPlant state: the GNSS fix holds non-finite values".into()));
        }
        let reading = GnssReading { r: Vector3::new(f[0], f[1], f[2]), v: Vector3::new(f[3], f[4], f[5]), epoch: f[6], valid: r.bool()? };
        let gnss = Gnss { errors: errors_g, position_error, rng, history, last_epoch: has_epoch.then_some(k), reading };
        let d = finites(r.f64s_exact(4)?)?;
        let radar = RadarAltimeter { errors: RadarErrors { sigma: d[0], sigma_fraction: d[1], max_range: d[2] }, reading: RadarReading { height: d[3], valid: r.bool()? }, rng: load_rng(r)? };
        let available = r.bool()?;
        let a = finites(r.f64s_exact(6)?)?;
        let air = AirData { errors: AirDataErrors { available, angle_bias: a[0], angle_noise: a[1], mach_scale: a[2] }, bias: [a[3], a[4]], mach_factor: a[5], rng: load_rng(r)? };
        Ok(Sensors { errors, imu: Imu { accel, gyro }, gnss, radar, air, last_t })
    }
}

/// A bound on the GNSS latency buffer in a state (a latency of 1 s at 1 kHz output): more is
/// not a state this FMU wrote.
const MAX_GNSS_HISTORY: usize = 100_000;

fn save_rng(w: &mut StateWriter, r: &Rng) {
    for x in r.state() {
        w.u64(x);
    }
}

fn load_rng(r: &mut StateReader) -> Result<Rng, StateError> {
    let s = [r.u64()?, r.u64()?, r.u64()?, r.u64()?];
    Rng::from_state(s).ok_or_else(|| StateError("RlvPlant state: a sensor's random stream is all zero".into()))
}

fn save_processes(w: &mut StateWriter, p: &[GaussMarkov; 3]) {
    for g in p {
        w.f64s(&[g.sigma, g.tau, g.x]);
    }
}

fn load_processes(r: &mut StateReader) -> Result<[GaussMarkov; 3], StateError> {
    let mut out = [GaussMarkov { sigma: 0.0, tau: 1.0, x: 0.0 }; 3];
    for g in out.iter_mut() {
        let v = finites(r.f64s_exact(3)?)?;
        *g = GaussMarkov { sigma: v[0], tau: v[1], x: v[2] };
    }
    Ok(out)
}

fn finite(x: f64) -> Result<f64, StateError> {
    if x.is_finite() { Ok(x) } else { Err(StateError("RlvPlant state: a sensor value is not finite".into())) }
}

fn finites(v: Vec<f64>) -> Result<Vec<f64>, StateError> {
    if v.iter().all(|x| x.is_finite()) { Ok(v) } else { Err(StateError("RlvPlant state: a sensor value is not finite".into())) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth(t: f64) -> Truth {
        Truth { t, specific_force_b: Vector3::new(20.0, 0.1, -0.2), rate_b: Vector3::new(0.0, 0.01, 0.0), r_rp: Vector3::new(1000.0 - 50.0 * t, 0.0, 3000.0 - 80.0 * t), v_rp: Vector3::new(-50.0, 0.0, -80.0), height: 3000.0 - 80.0 * t, alpha: 0.05, beta: 0.0, mach: 0.6 }
    }

    fn fly(c: &SensorConfig, n: usize) -> Vec<Readings> {
        let mut s = Sensors::new(c);
        (0..n).map(|k| s.sample(&truth(k as f64 * 0.01))).collect()
    }

    #[test]
    fn with_errors_off_the_readings_are_the_truth() {
        for (k, r) in fly(&SensorConfig::DEFAULT, 50).iter().enumerate() {
            assert_eq!(*r, Readings::exact(&truth(k as f64 * 0.01)));
        }
    }

    #[test]
    fn a_seed_gives_one_draw_and_another_seed_another() {
        let on = SensorConfig { errors: true, ..SensorConfig::DEFAULT };
        assert_eq!(fly(&on, 300), fly(&on, 300));
        assert_ne!(fly(&on, 300), fly(&SensorConfig { seed: 2, ..on }, 300));
    }

    /// Switching the air data off leaves every other sensor's draws as they were (own streams).
    #[test]
    fn each_sensor_draws_from_its_own_stream() {
        let on = SensorConfig { errors: true, ..SensorConfig::DEFAULT };
        let off = SensorConfig { air: AirDataErrors { available: false, ..on.air }, ..on };
        for (a, b) in fly(&on, 200).iter().zip(fly(&off, 200)) {
            assert_eq!((a.specific_force_b, a.rate_b, a.gnss, a.radar), (b.specific_force_b, b.rate_b, b.gnss, b.radar));
        }
    }

    #[test]
    fn a_saved_state_restores_and_continues_identically() {
        let on = SensorConfig { errors: true, ..SensorConfig::DEFAULT };
        let mut s = Sensors::new(&on);
        for k in 0..123 {
            s.sample(&truth(k as f64 * 0.01));
        }
        let mut w = StateWriter::new();
        s.save(&mut w);
        let bytes = w.into_payload();
        let mut copy = Sensors::load(&mut StateReader::new(&bytes)).unwrap();
        assert_eq!(copy, s);
        for k in 123..300 {
            assert_eq!(copy.sample(&truth(k as f64 * 0.01)), s.sample(&truth(k as f64 * 0.01)));
        }
    }
}
