//! Navigation (issue #27 item 2): the state the guidance and the controller fly on, built onboard
//! from the plant's sensors (fmu_plant::sensors) instead of the plant's truth.
//!
//! - [`strapdown`]: the inertial navigation equations in ECEF;
//! - [`filter`]: the 18-state error-state Kalman filter blending them with the GNSS fixes (their
//!   latency compensated) and the radar altimeter, each update gated;
//! - [`mass`]: the mass estimate from the commanded flow.
//!
//! [`Navigator`] wraps them with the sensors' interface: one call per communication step with
//! that step's readings, a [`Solution`] in the pad frames out. Bad readings (not finite, a frozen
//! fix, an innovation beyond its gate, no fix during an outage, the ground beyond the
//! altimeter's range) are refused or bridged on the IMU, and each refusal is reported once per
//! episode through [`Navigator::take_events`] for the FMU log.

pub mod filter;
pub mod mass;
pub mod state;
pub mod strapdown;

use fmu_plant::sensors::gnss::GnssErrors;
use filter::{Filter, Refusal, SensorModel};
use fmu_plant::environment::earth::{PadFrame, ecef_to_geodetic};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use std::collections::VecDeque;
use strapdown::Kinematics;

/// The GNSS receiver classes the filter can model (`nav.gnss_class`): 0 an RTK receiver with its
/// reference station at the recovery pad (RlvPlant's default), 1 GPS SPS.
pub const GNSS_CLASSES: [&GnssErrors; 2] = [&fmu_plant::sensors::gnss::RTK_PAD_REFERENCE, &fmu_plant::sensors::gnss::GPS_SPS];

/// The filter's knowledge of its sensors: the data sheets of the vehicle's classes, the ones the
/// plant's sensors default to (fmu_plant::sensors: the Honeywell HG1700 IMU, the terminal radar
/// altimeter; one source for the figures) and the receiver class `gnss` (GNSS_CLASSES). The
/// filter models each bias as one Markov process of the turn-on bias and the drift together.
pub fn class_model(gnss: &GnssErrors) -> SensorModel {
    use fmu_plant::sensors::{imu::{HG1700_ACCEL, HG1700_GYRO}, radar_altimeter::TERMINAL_RADAR};
    SensorModel {
        accel_noise: HG1700_ACCEL.noise_density,
        accel_bias: HG1700_ACCEL.bias.hypot(HG1700_ACCEL.bias_drift),
        accel_bias_tau: HG1700_ACCEL.bias_tau,
        gyro_noise: HG1700_GYRO.noise_density,
        gyro_bias: HG1700_GYRO.bias.hypot(HG1700_GYRO.bias_drift),
        gyro_bias_tau: HG1700_GYRO.bias_tau,
        gnss_horizontal: gnss.sigma_horizontal,
        gnss_vertical: gnss.sigma_vertical,
        gnss_ppm: gnss.ppm,
        gnss_tau: gnss.position_tau,
        gnss_velocity: gnss.sigma_velocity,
        radar_sigma: TERMINAL_RADAR.sigma,
        radar_fraction: TERMINAL_RADAR.sigma_fraction,
    }
}

/// The initial uncertainty of a navigation start (1σ): the hand-over of position, velocity and
/// attitude from the pad's or the previous flight phase's solution (assumed: 5 m, a margin over
/// a single-frequency receiver's metres that the first fixes shrink to the class's σ; a
/// decimetre per second; a milliradian of transfer alignment).
pub const START_SIGMA_POSITION_M: f64 = 5.0;
pub const START_SIGMA_VELOCITY_M_S: f64 = 0.1;
pub const START_SIGMA_ATTITUDE_RAD: f64 = 1e-3;

/// A fix that repeats the previous one's every value exactly is a frozen receiver output (a
/// moving vehicle never gives two identical fixes): refused after this many in a row.
pub const FROZEN_FIXES: usize = 3;

/// GNSS fixes refused by the gate in a row after which the navigation takes the fix as its
/// position and velocity again (1 s at 10 Hz): a solution the receiver contradicts that long has
/// diverged (an IMU fault, a manoeuvre beyond the model), and without the reset the gate would
/// refuse every later fix too.
pub const RESET_AFTER_REFUSALS: usize = 10;
/// The velocity σ after such a reset, in units of the receiver's velocity σ: the fix carried to
/// now by a solution that has just been found wrong is trusted a decade less than a fix.
pub const RESET_VELOCITY_SIGMA_FACTOR: f64 = 10.0;

/// One step's sensor readings (the plant's `imu.*`, `gnss.*`, `radar.*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Readings {
    pub t: f64,
    /// Specific force [m/s²] and inertial rate [rad/s], body axes.
    pub f_b: Vector3<f64>,
    pub w_b: Vector3<f64>,
    /// A GNSS fix (epoch [s], RP-frame position and velocity), when one is valid.
    pub gnss: Option<(f64, Vector3<f64>, Vector3<f64>)>,
    /// The radar altimeter's height above the ground, when valid.
    pub radar: Option<f64>,
}

/// The navigated state in the frames the guidance uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution {
    pub r_rp: Vector3<f64>,
    pub v_rp: Vector3<f64>,
    pub r_lp: Vector3<f64>,
    pub v_lp: Vector3<f64>,
    /// Geodetic altitude [m].
    pub altitude: f64,
    /// Body → RP rotation, and the specific force in RP axes [m/s²].
    pub c_rb: Matrix3<f64>,
    pub f_rp: Vector3<f64>,
    /// 1σ position, velocity and attitude [m, m/s, rad].
    pub sigma: (f64, f64, f64),
}

/// The navigation of one flight.
#[derive(Debug, Clone, PartialEq)]
pub struct Navigator {
    pub filter: Filter,
    pub rp: PadFrame,
    pub lp: PadFrame,
    pub ground_alt: f64,
    pub t: f64,
    /// The solution of the last second (for the GNSS latency), oldest first.
    pub history: VecDeque<(f64, Kinematics)>,
    pub last_fix: Option<(f64, Vector3<f64>, Vector3<f64>)>,
    pub repeats: usize,
    /// GNSS fixes refused by the gate in a row.
    pub refused_in_row: usize,
    pub last_f_b: Vector3<f64>,
    /// Updates used and refused so far: (GNSS used, GNSS refused, radar used, radar refused).
    pub counts: [u32; 4],
    /// The episode being reported (one message per episode of refusals or outage).
    pub gnss_episode: Option<String>,
    pub radar_episode: Option<String>,
    pub events: Vec<String>,
}

const HISTORY_S: f64 = 1.0;

impl Navigator {
    /// Start at time t0 from an RP-frame state and a body → RP attitude (the hand-over).
    #[allow(clippy::too_many_arguments)]
    pub fn start(t0: f64, r_rp: &Vector3<f64>, v_rp: &Vector3<f64>, c_rb: &Matrix3<f64>, rp: PadFrame, lp: PadFrame, ground_alt: f64, model: SensorModel) -> Navigator {
        let c_ep = rp.c_pe.transpose();
        let k = Kinematics { r: rp.origin_ecef + c_ep * r_rp, v: c_ep * v_rp, q_eb: UnitQuaternion::from_matrix(&(c_ep * c_rb)) };
        let up = rp.c_pe.row(2).transpose();
        let filter = Filter::new(k, model, up, rp.origin_ecef, START_SIGMA_POSITION_M, START_SIGMA_VELOCITY_M_S, START_SIGMA_ATTITUDE_RAD);
        Navigator { filter, rp, lp, ground_alt, t: t0, history: VecDeque::from([(t0, k)]), last_fix: None, repeats: 0, refused_in_row: 0, last_f_b: Vector3::zeros(), counts: [0; 4], gnss_episode: None, radar_episode: None, events: Vec::new() }
    }

    /// One communication step: the IMU over (t_prev, t], then the fixes.
    pub fn step(&mut self, x: &Readings) {
        let imu_ok = x.f_b.iter().chain(x.w_b.iter()).all(|v| v.is_finite());
        let f_b = if imu_ok { x.f_b } else { self.last_f_b };
        if !imu_ok {
            self.events.push(format!("navigation: IMU reading not finite at t = {:.2} s; the last specific force held, the rate taken as the Earth's", x.t));
        }
        let w_b = if imu_ok { x.w_b } else { self.filter.k.q_eb.inverse() * strapdown::omega_e() + self.filter.b_g };
        self.last_f_b = f_b;
        self.filter.propagate(&f_b, &w_b, x.t - self.t);
        self.t = x.t;
        self.history.push_back((x.t, self.filter.k));
        while self.history.len() > 2 && self.history[0].0 < x.t - HISTORY_S {
            self.history.pop_front();
        }
        self.gnss(x);
        self.radar(x);
    }

    fn gnss(&mut self, x: &Readings) {
        let Some(fix) = x.gnss else {
            self.report_gnss(x.t, "no GNSS fix (outage or not yet acquired): bridging on the IMU".into());
            return;
        };
        let (epoch, r, v) = fix;
        if self.last_fix.is_some_and(|l| l.0 == epoch) {
            return; // the same fix held by the receiver: nothing new
        }
        if self.last_fix.is_some_and(|l| l.1 == r && l.2 == v) {
            self.repeats += 1;
        } else {
            self.repeats = 0;
        }
        self.last_fix = Some(fix);
        if self.repeats >= FROZEN_FIXES {
            self.counts[1] += 1;
            self.report_gnss(x.t, format!("GNSS fix frozen ({} identical fixes): refused, bridging on the IMU", self.repeats + 1));
            return;
        }
        let Some(at_epoch) = self.solution_at(epoch) else {
            self.counts[1] += 1;
            self.report_gnss(x.t, format!("GNSS fix of epoch {epoch:.2} s outside the navigation's last {HISTORY_S} s: refused"));
            return;
        };
        let c_ep = self.rp.c_pe.transpose();
        match self.filter.gnss_update(&(self.rp.origin_ecef + c_ep * r), &(c_ep * v), &at_epoch) {
            Ok(_) => {
                self.counts[0] += 1;
                self.refused_in_row = 0;
                if let Some(what) = self.gnss_episode.take() {
                    self.events.push(format!("navigation: GNSS fixes used again at t = {:.2} s (after: {what})", x.t));
                }
            }
            Err(e) => {
                self.counts[1] += 1;
                self.refused_in_row += 1;
                if self.refused_in_row >= RESET_AFTER_REFUSALS {
                    // the fix carried to now by the solution's own motion since its epoch
                    let (r_now, v_now) = (self.rp.origin_ecef + c_ep * r + (self.filter.k.r - at_epoch.r), c_ep * v + (self.filter.k.v - at_epoch.v));
                    let m = self.filter.model;
                    self.filter.reset_position_velocity(&r_now, &v_now, m.gnss_horizontal.max(m.gnss_vertical), RESET_VELOCITY_SIGMA_FACTOR * m.gnss_velocity);
                    self.events.push(format!("navigation: {} GNSS fixes refused in a row: position and velocity reset to the fix at t = {:.2} s", self.refused_in_row, x.t));
                    self.refused_in_row = 0;
                    self.gnss_episode = None;
                } else {
                    self.report_gnss(x.t, format!("GNSS fix refused ({})", describe(&e)));
                }
            }
        }
    }

    fn radar(&mut self, x: &Readings) {
        let Some(h) = x.radar else {
            return;
        };
        match self.filter.radar_update(h, self.ground_alt) {
            Ok(_) => {
                self.counts[2] += 1;
                if let Some(what) = self.radar_episode.take() {
                    self.events.push(format!("navigation: radar altimeter used again at t = {:.2} s (after: {what})", x.t));
                }
            }
            Err(e) => {
                self.counts[3] += 1;
                let what = format!("radar altitude refused ({})", describe(&e));
                if self.radar_episode.is_none() {
                    self.events.push(format!("navigation: {what} at t = {:.2} s", x.t));
                    self.radar_episode = Some(what);
                }
            }
        }
    }

    fn report_gnss(&mut self, t: f64, what: String) {
        if self.gnss_episode.is_none() {
            self.events.push(format!("navigation: {what} at t = {t:.2} s"));
            self.gnss_episode = Some(what);
        }
    }

    /// The solution at a past time (linear between the stored ones; None outside them).
    fn solution_at(&self, t: f64) -> Option<Kinematics> {
        let first = self.history.front()?;
        if t < first.0 - 1e-9 || t > self.t + 1e-9 {
            return None;
        }
        let i = self.history.iter().position(|(ti, _)| *ti >= t - 1e-12).unwrap_or(self.history.len() - 1);
        if i == 0 {
            return Some(self.history[0].1);
        }
        let ((ta, a), (tb, b)) = (self.history[i - 1], self.history[i]);
        let s = if tb > ta { ((t - ta) / (tb - ta)).clamp(0.0, 1.0) } else { 1.0 };
        Some(Kinematics { r: a.r + (b.r - a.r) * s, v: a.v + (b.v - a.v) * s, q_eb: a.q_eb.nlerp(&b.q_eb, s) })
    }

    /// The messages for the FMU log since the last call.
    pub fn take_events(&mut self) -> Vec<String> {
        std::mem::take(&mut self.events)
    }

    /// The navigated state in the pad frames.
    pub fn solution(&self) -> Solution {
        let k = &self.filter.k;
        let c_eb = k.q_eb.to_rotation_matrix().into_inner();
        let f_b = self.last_f_b - self.filter.b_a;
        Solution {
            r_rp: self.rp.c_pe * (k.r - self.rp.origin_ecef),
            v_rp: self.rp.c_pe * k.v,
            r_lp: self.lp.c_pe * (k.r - self.lp.origin_ecef),
            v_lp: self.lp.c_pe * k.v,
            altitude: ecef_to_geodetic(&k.r).alt,
            c_rb: self.rp.c_pe * c_eb,
            f_rp: self.rp.c_pe * (c_eb * f_b),
            sigma: self.filter.sigmas(),
        }
    }
}

fn describe(e: &Refusal) -> String {
    match e {
        Refusal::NotFinite => "not finite".into(),
        Refusal::Gate { chi2, limit } => format!("innovation χ² {chi2:.1} beyond the gate {limit:.1}"),
    }
}
