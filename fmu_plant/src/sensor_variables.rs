//! The FMI variables of the sensors block (issue #27, crate::sensors): its parameters and its
//! outputs, declared once, read into a [`SensorConfig`] and written from [`Readings`]. Declared
//! after every other variable of RlvPlant, so no earlier value reference moved when they came.
//!
//! Names: the plant's existing outputs (`rp.*`, `mass`, `alpha`, `p`, …) are the truth, for
//! judging, reports and plots; `imu.*`, `gnss.*`, `radar.*` and `air.*` are what the sensors
//! read, for a guidance and a controller to fly on.

use crate::sensors::air_data::AirDataErrors;
use crate::sensors::gnss::GnssErrors;
use crate::sensors::imu::{ImuErrors, TriadErrors};
use crate::sensors::radar_altimeter::RadarErrors;
use crate::sensors::{Readings, SensorConfig};
use model_description::*;

#[derive(Clone)]
pub struct TriadParameters {
    pub bias: RealVar,
    pub bias_drift: RealVar,
    pub bias_tau: RealVar,
    pub noise: RealVar,
    pub scale_factor: RealVar,
    pub misalignment: RealVar,
}

#[derive(Clone)]
pub struct SensorParameters {
    pub errors: IntegerVar,
    pub seed: IntegerVar,
    pub accel: TriadParameters,
    pub gyro: TriadParameters,
    pub gnss: [RealVar; 9],
    pub radar: [RealVar; 3],
    pub air_available: BooleanVar,
    pub air: [RealVar; 3],
}

#[derive(Clone)]
pub struct SensorOutputs {
    pub imu_f: [RealVar; 3],
    pub imu_w: [RealVar; 3],
    pub gnss_r: [RealVar; 3],
    pub gnss_v: [RealVar; 3],
    pub gnss_epoch: RealVar,
    pub gnss_valid: BooleanVar,
    pub radar_altitude: RealVar,
    pub radar_valid: BooleanVar,
    pub air: [RealVar; 3],
    pub air_valid: BooleanVar,
}

#[derive(Clone)]
pub struct SensorVars {
    pub parameters: SensorParameters,
    pub outputs: SensorOutputs,
}

const D: SensorConfig = SensorConfig::DEFAULT;
const SENSOR_ERROR: &str = "sensor error, 1σ (plant truth; applies with sensors.errors = 1)";

fn triad(d: &mut Declarations, name: &str, e: &TriadErrors, unit: &str, noise_unit: &str, class: &str) -> Result<TriadParameters, DeclError> {
    let mut p = |n: &str, start: f64, unit: &str, lo: f64, hi: f64, what: &str| {
        let b = d.parameter(&format!("imu.{name}_{n}")).start(start).range(lo, hi).describe(&format!("{what}; default: {class} ({SENSOR_ERROR})"));
        d.real_var(if unit.is_empty() { b } else { b.unit(unit) })
    };
    let walk = if name == "accel" { "velocity random walk" } else { "angle random walk" };
    Ok(TriadParameters {
        bias: p("bias", e.bias, unit, 0.0, 1.0, "turn-on bias per axis, drawn per run")?,
        bias_drift: p("bias_drift", e.bias_drift, unit, 0.0, 1.0, "in-run bias drift per axis, stationary σ of a first-order Gauss–Markov process")?,
        bias_tau: p("bias_tau", e.bias_tau, "s", 1.0, 1e6, "correlation time of the in-run bias drift (assumed)")?,
        noise: p("noise", e.noise_density, "", 0.0, 1.0, &format!("white-noise density [{noise_unit}] per axis ({walk})"))?,
        scale_factor: p("scale_factor", e.scale_factor, "1", 0.0, 0.1, "scale-factor error per axis, drawn per run")?,
        misalignment: p("misalignment", e.misalignment, "rad", 0.0, 0.1, "misalignment of each axis towards each other axis, drawn per run")?,
    })
}

pub fn declare(d: &mut Declarations) -> Result<SensorVars, DeclError> {
    let int = |d: &mut Declarations, n: &str, start: i32, hi: f64, what: &str| d.integer_var(d.real(n, Causality::Parameter, Variability::Fixed).start(start).range(0.0, hi).describe(what));
    let errors = int(d, "sensors.errors", D.errors as i32, 1.0, "0 = error-free sensors (every reading the truth at its instant: the nominal), 1 = the sensors err with the magnitudes of imu.*, gnss.*, radar.*, air.* (plant truth, like disp.*)")?;
    let seed = int(d, "sensors.seed", D.seed as i32, 2_147_483_647.0, "seed of the sensor errors' draws (one stream per sensor, reproducible as wind.seed)")?;
    let accel = triad(d, "accel", &D.imu.accel, "m/s2", "m/s/√s", "Honeywell HG1700 tactical grade")?;
    let gyro = triad(d, "gyro", &D.imu.gyro, "rad/s", "rad/√s", "Honeywell HG1700 tactical grade")?;
    let g = &D.gnss;
    let rtk = "RTK receiver, reference station at the recovery pad (receiver data sheets: 1 cm + 1 ppm)";
    let mut p = |n: &str, start: f64, unit: &str, lo: f64, hi: f64, what: &str| d.real_var(d.parameter(n).start(start).unit(unit).range(lo, hi).describe(what));
    let gnss = [
        p("gnss.sigma_horizontal", g.sigma_horizontal, "m", 0.0, 1000.0, &format!("GNSS position error per horizontal axis at the reference station (Gauss–Markov); default: {rtk} (GPS SPS: 3.67 m, 9 m 95 % / 2.45; {SENSOR_ERROR})"))?,
        p("gnss.sigma_vertical", g.sigma_vertical, "m", 0.0, 1000.0, &format!("GNSS vertical position error at the reference station (Gauss–Markov); default: {rtk}, twice the horizontal (GPS SPS: 7.65 m, 15 m 95 % / 1.96; {SENSOR_ERROR})"))?,
        p("gnss.ppm", g.ppm, "1", 0.0, 1e-3, &format!("growth of the GNSS position error σ with the distance from the reference station at the recovery pad, σ = σ₀ + ppm·|r_RP|; default: {rtk}, 1e-6 (GPS SPS: 0)"))?,
        p("gnss.tau", g.position_tau, "s", 1.0, 1e6, "correlation time of the GNSS position error (assumed receiver class)")?,
        p("gnss.sigma_velocity", g.sigma_velocity, "m/s", 0.0, 100.0, &format!("GNSS velocity error per axis, white; default: {rtk}, 0.03 m/s ({SENSOR_ERROR})"))?,
        p("gnss.rate", g.rate, "1/s", 0.01, 10.0, "GNSS fixes per second (assumed receiver class)")?,
        p("gnss.latency", g.latency, "s", 0.0, 2.0, "delay from a GNSS fix's epoch to its output (assumed receiver class)")?,
        p("gnss.outage_start", g.outage_start, "s", -1e6, 1e6, "start of a GNSS outage: no fix for epochs in [start, start + duration)")?,
        p("gnss.outage_duration", g.outage_duration, "s", 0.0, 1e6, "duration of the GNSS outage (0: none)")?,
    ];
    let r = &D.radar;
    let radar = [
        p("radar.sigma", r.sigma, "m", 0.0, 100.0, &format!("radar altimeter noise floor σ₀, white (assumed terminal-phase class; {SENSOR_ERROR})"))?,
        p("radar.sigma_fraction", r.sigma_fraction, "1", 0.0, 0.5, &format!("radar altimeter noise as a fraction of the height; σ = max(σ₀, k·h) (assumed; {SENSOR_ERROR})"))?,
        p("radar.max_range", r.max_range, "m", 0.0, 1e5, "radar altimeter maximum range: no reading above it (radar.valid false)")?,
    ];
    let a = &D.air;
    let air = [
        p("air.angle_bias", a.angle_bias, "rad", 0.0, 0.5, &format!("air-data bias of α and β, drawn per run (assumed base-first booster: 2°; {SENSOR_ERROR})"))?,
        p("air.angle_noise", a.angle_noise, "rad", 0.0, 0.5, &format!("air-data white noise of α and β per sample (assumed: 0.5°; {SENSOR_ERROR})"))?,
        p("air.mach_scale", a.mach_scale, "1", 0.0, 0.5, &format!("air-data scale error of the Mach number, drawn per run (assumed: 3 %; {SENSOR_ERROR})"))?,
    ];
    let air_available = d.boolean_var(d.real("air.available", Causality::Parameter, Variability::Fixed).start(a.available).describe("the vehicle has an air-data system (false: air.valid is false and air.* read 0, with sensors.errors = 1)"))?;
    let parameters = SensorParameters { errors, seed, accel, gyro, gnss, radar, air_available, air };

    let mut out = |n: &str, unit: &str, what: &str| d.real_var(d.output(n).unit(unit).describe(what));
    let imu_f = [out("imu.fx", "m/s2", "sensed specific force, body x (the thrust axis)")?, out("imu.fy", "m/s2", "sensed specific force, body y")?, out("imu.fz", "m/s2", "sensed specific force, body z")?];
    let imu_w = [out("imu.p", "rad/s", "sensed inertial angular rate about body x")?, out("imu.q", "rad/s", "sensed inertial angular rate about body y")?, out("imu.r", "rad/s", "sensed inertial angular rate about body z")?];
    let gnss_r = [out("gnss.x", "m", "GNSS position x in the recovery-pad frame")?, out("gnss.y", "m", "GNSS position y in the recovery-pad frame")?, out("gnss.z", "m", "GNSS position z (up) in the recovery-pad frame")?];
    let gnss_v = [out("gnss.vx", "m/s", "GNSS Earth-relative velocity x, RP frame")?, out("gnss.vy", "m/s", "GNSS Earth-relative velocity y, RP frame")?, out("gnss.vz", "m/s", "GNSS Earth-relative velocity z (up), RP frame")?];
    let gnss_epoch = out("gnss.epoch", "s", "time the GNSS fix is valid for (a latency before it is output)")?;
    let radar_altitude = out("radar.altitude", "m", "radar altimeter: height above the ground (the recovery pad's altitude); the last reading held while radar.valid is false")?;
    let air = [out("air.alpha", "rad", "air data: angle of attack")?, out("air.beta", "rad", "air data: sideslip")?, out("air.mach", "1", "air data: Mach number")?];
    let boolean = |d: &mut Declarations, n: &str, what: &str| d.boolean_var(d.real(n, Causality::Output, Variability::Discrete).describe(what));
    let gnss_valid = boolean(d, "gnss.valid", "a GNSS fix is being received (false before the first fix and inside an outage: the last fix held)")?;
    let radar_valid = boolean(d, "radar.valid", "the ground is within the radar altimeter's range")?;
    let air_valid = boolean(d, "air.valid", "air data available")?;
    Ok(SensorVars { parameters, outputs: SensorOutputs { imu_f, imu_w, gnss_r, gnss_v, gnss_epoch, gnss_valid, radar_altitude, radar_valid, air, air_valid } })
}

/// The sensors' configuration from the parameters.
pub fn config(io: &Store, p: &SensorParameters) -> SensorConfig {
    let triad = |t: &TriadParameters| TriadErrors {
        bias: io.real(t.bias),
        bias_drift: io.real(t.bias_drift),
        bias_tau: io.real(t.bias_tau),
        noise_density: io.real(t.noise),
        scale_factor: io.real(t.scale_factor),
        misalignment: io.real(t.misalignment),
    };
    let g = p.gnss.map(|v| io.real(v));
    let r = p.radar.map(|v| io.real(v));
    let a = p.air.map(|v| io.real(v));
    SensorConfig {
        errors: io.integer(p.errors) == 1,
        seed: io.integer(p.seed).max(0) as u64,
        imu: ImuErrors { accel: triad(&p.accel), gyro: triad(&p.gyro) },
        gnss: GnssErrors { sigma_horizontal: g[0], sigma_vertical: g[1], ppm: g[2], position_tau: g[3], sigma_velocity: g[4], rate: g[5], latency: g[6], outage_start: g[7], outage_duration: g[8] },
        radar: RadarErrors { sigma: r[0], sigma_fraction: r[1], max_range: r[2] },
        air: AirDataErrors { available: io.boolean(p.air_available), angle_bias: a[0], angle_noise: a[1], mach_scale: a[2] },
    }
}

/// Write the readings to the outputs.
pub fn write(io: &mut Store, o: &SensorOutputs, r: &Readings) {
    for i in 0..3 {
        io.set_real(o.imu_f[i], r.specific_force_b[i]);
        io.set_real(o.imu_w[i], r.rate_b[i]);
        io.set_real(o.gnss_r[i], r.gnss.r[i]);
        io.set_real(o.gnss_v[i], r.gnss.v[i]);
    }
    // before the first fix the epoch is −∞: output it as the fix that is not there, 0
    io.set_real(o.gnss_epoch, if r.gnss.epoch.is_finite() { r.gnss.epoch } else { 0.0 });
    io.set_boolean(o.gnss_valid, r.gnss.valid);
    io.set_real(o.radar_altitude, r.radar.height);
    io.set_boolean(o.radar_valid, r.radar.valid);
    for (h, x) in o.air.iter().zip([r.air.alpha, r.air.beta, r.air.mach]) {
        io.set_real(*h, x);
    }
    io.set_boolean(o.air_valid, r.air.valid);
}
