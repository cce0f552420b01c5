//! What the guidance measures (issue #27): each communication point's navigated state, from one
//! of two sources,
//!
//! - the plant's truth outputs (`rp.*`, `lp.*`, `altitude`, `mass`, `rp.f*`, the attitude and the
//!   air data): the idealised benchmark, and the flight of a guidance whose sensor inputs are not
//!   connected;
//! - the onboard navigation (crate::navigation) from the plant's sensors (`imu.*`, `gnss.*`,
//!   `radar.*`, `air.*`) and the mass estimate from the guidance's own thrust commands.
//!
//! `nav.source` −1 (the default) chooses by what is connected: the sensors once the IMU reads
//! anything or a GNSS fix is valid at the first step (an unconnected input keeps its start value
//! 0 / false). The navigation starts from a hand-over at that instant (the plant's state there,
//! as the pad's survey and the erected vehicle's alignment, or the previous flight phase's
//! navigation, would hand it over; the filter's initial σ says how well), and from then on never
//! reads the truth again, but for the attitude loop's perfect/closed detection
//! (crate::attitude_loop), which concerns the plant's configuration, not the flight.

use crate::air_data::AirData;
use crate::navigation::mass::MassEstimate;
use crate::navigation::{Navigator, Readings, class_model};
use fmu_plant::sensors::gnss::GnssErrors;
use crate::scenario as sc;
use fmu_plant::environment::earth::{PadFrame, angles_from_c_bl};
use nalgebra::{Matrix3, Vector3};

/// Where the measured state comes from (`nav.source`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// −1: decide at the first step from what is connected.
    Automatic,
    /// 0: the plant's truth outputs.
    Truth,
    /// 1: the onboard navigation from the sensors.
    Sensors,
}

impl Source {
    pub fn from_code(c: i32) -> Source {
        match c {
            0 => Source::Truth,
            1 => Source::Sensors,
            _ => Source::Automatic,
        }
    }
    pub fn code(self) -> i32 {
        match self {
            Source::Automatic => -1,
            Source::Truth => 0,
            Source::Sensors => 1,
        }
    }
}

/// The sensor inputs of one communication point (the plant's `imu.*`, `gnss.*`, `radar.*`,
/// `air.*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorInputs {
    pub f_b: [f64; 3],
    pub w_b: [f64; 3],
    pub gnss_r: [f64; 3],
    pub gnss_v: [f64; 3],
    pub gnss_epoch: f64,
    pub gnss_valid: bool,
    pub radar_altitude: f64,
    pub radar_valid: bool,
    pub air: [f64; 3],
    pub air_valid: bool,
}

impl SensorInputs {
    /// Whether anything is connected: an unconnected input keeps its start value (0, false).
    pub fn connected(&self) -> bool {
        self.gnss_valid || self.f_b.iter().chain(self.w_b.iter()).any(|x| *x != 0.0)
    }

    pub fn readings(&self, t: f64) -> Readings {
        Readings {
            t,
            f_b: Vector3::from(self.f_b),
            w_b: Vector3::from(self.w_b),
            gnss: self.gnss_valid.then_some((self.gnss_epoch, Vector3::from(self.gnss_r), Vector3::from(self.gnss_v))),
            radar: self.radar_valid.then_some(self.radar_altitude),
        }
    }
}

/// The state the guidance flies on at one communication point (from the truth inputs, or the
/// navigation's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    pub r_rp: [f64; 3],
    pub v_rp: [f64; 3],
    pub v_lp: [f64; 3],
    pub altitude: f64,
    pub mass: f64,
    /// Specific force in RP axes [m/s²] (the drag and lateral-force estimates).
    pub f_rp: [f64; 3],
    /// The air data (Mach 0 when there are none: no wind sample is taken) and the attitude.
    pub air: AirData,
}

/// The onboard navigation of one flight and its mass estimate.
/// The hand-over mass's 1σ [kg]: the loaded stage on the pad, or a previous phase's estimate.
/// Assumed: 165 kg, the plant's dry-mass dispersion (spec/plant.md §11: 2 % of the 2750 kg dry stage) at 3σ.
pub const HAND_OVER_MASS_SIGMA_KG: f64 = 165.0;

#[derive(Debug, Clone, PartialEq)]
pub struct Onboard {
    pub navigator: Navigator,
    pub mass: MassEstimate,
    /// The upper stages released from the estimate (at the separation command).
    pub released: bool,
}

/// Commands as the plant holds them over one communication interval. A co-simulation master
/// hands the outputs visible at a communication point to the plant there, and the plant holds
/// them over its step (FMI 2.0 §4.2.2; the guidance writes at t the command for [t + h, t + 2h]),
/// so the readings at t sense the command written a step earlier than the one the guidance
/// holds now: the mass burnt and the thrust the accelerometers measure go with that one.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Held {
    /// Commanded thrust [N].
    pub thrust: f64,
    pub separation: bool,
    /// The interval's length [s].
    pub interval: f64,
}

impl Onboard {
    /// Start at time t from the hand-over of the truth inputs there (`x`, the truth's Measured),
    /// the filter modelling the receiver class `gnss`.
    pub fn start(t: f64, x: &Measured, rp: PadFrame, lp: PadFrame, ground_alt: f64, separated: bool, gnss: &GnssErrors) -> Onboard {
        let c_bl = fmu_plant::environment::earth::c_bl(x.air.roll, x.air.pitch, x.air.yaw);
        let c_rl = rp.c_pe * lp.c_pe.transpose();
        let c_rb = c_rl * c_bl.transpose();
        let navigator = Navigator::start(t, &Vector3::from(x.r_rp), &Vector3::from(x.v_rp), &c_rb, rp, lp, ground_alt, class_model(gnss));
        Onboard { navigator, mass: MassEstimate::start(x.mass, HAND_OVER_MASS_SIGMA_KG, sc::DRY_MASS_KG), released: separated }
    }

    /// One communication step: the readings at t, the mass burnt over the interval that ended
    /// there at the thrust the plant held over it (`flown`, the engine's minimum `thrust_min`
    /// applying, at the onboard Isp) and pulled towards the mass its sensed axial specific force
    /// gives (`aero_axial` [N]: the onboard model's aerodynamic force along the thrust axis over
    /// the interval), the upper stages released at the separation command held.
    pub fn step(&mut self, x: &SensorInputs, t: f64, thrust_min: f64, aero_axial: f64, flown: Held) {
        self.navigator.step(&x.readings(t));
        let Held { thrust: thrust_cmd, separation, interval } = flown;
        if thrust_cmd > 0.0 {
            let thrust = thrust_cmd.max(thrust_min);
            self.mass.burn(thrust, sc::ISP_S, interval);
            self.mass.correct(thrust, aero_axial, x.f_b[0], interval);
        }
        if separation && !self.released {
            self.mass.release(sc::UPPER_STAGES_MASS_KG);
            self.released = true;
        }
    }

    /// The measured state: the navigation's, with the air data when valid.
    pub fn measured(&self, x: &SensorInputs) -> Measured {
        let s = self.navigator.solution();
        let c_rl = self.navigator.rp.c_pe * self.navigator.lp.c_pe.transpose();
        let c_bl: Matrix3<f64> = (c_rl.transpose() * s.c_rb).transpose();
        let (roll, pitch, yaw) = angles_from_c_bl(&c_bl);
        let (mach, alpha, beta) = if x.air_valid { (x.air[2], x.air[0], x.air[1]) } else { (0.0, 0.0, 0.0) };
        Measured {
            r_rp: s.r_rp.into(),
            v_rp: s.v_rp.into(),
            v_lp: s.v_lp.into(),
            altitude: s.altitude,
            mass: self.mass.mass,
            f_rp: s.f_rp.into(),
            air: AirData { mach, alpha, beta, roll, pitch, yaw, angle_sigma: crate::air_data::sensed_angle_sigma() },
        }
    }
}
