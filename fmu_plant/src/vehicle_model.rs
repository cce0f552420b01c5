//! The RLV plant of the paper's Fig. 1 assembled from its blocks: environment, aerodynamics,
//! propulsion and actuators, mass properties and the equations of motion. Plain Rust: the FMI
//! glue (fmi.rs) maps its inputs, parameters and outputs.

use crate::aerodynamics::coefficients::Configuration;
use crate::aerodynamics::tables::AeroData;
use crate::aerodynamics::{AeroState, aero_state};
use crate::environment::atmosphere::us76;
use crate::environment::earth::{PadFrame, c_bl, c_ei, ecef_to_geodetic, omega_vec, Geodetic, angles_from_c_bl};
use crate::environment::gravity::{SphericalHarmonics, default_gravity};
use crate::environment::wind::WindField;
use crate::equations_of_motion::{self as eom, State};
use crate::dispersions::Dispersions;
use crate::mass_properties::{MassProperties, mass_properties_with_dry_stage};
use crate::propulsion::actuators::{SecondOrder, advance_fin};
use crate::sensors::Truth;
use crate::propulsion::{Wrench, engine_thrust, fins_wrench, mass_flow, rcs_wrench, tvc_wrench};
use crate::vehicle::{DRY_STAGE, FIN_C_MAX, FIN_RATE_MAX, PROPELLANT_0, TVC_RATE_MAX};
use nalgebra::{Matrix3, Vector3};

/// How the attitude evolves (DESIGN.md §4 `attitude_mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AttitudeMode {
    /// The body follows the commanded roll/pitch/yaw exactly; aero moments are compensated
    /// (the paper's results).
    Perfect,
    /// Rotational dynamics driven by TVC, fins and cold gas (Euler's equations).
    Closed,
}

/// Gravity model (eq. 4).
#[derive(Debug, Clone, PartialEq)]
pub enum Gravity {
    ZonalJ2J4,
    Harmonics(SphericalHarmonics),
}

impl Gravity {
    pub fn ecef(&self, r_e: &Vector3<f64>) -> Vector3<f64> {
        match self {
            Gravity::ZonalJ2J4 => default_gravity(r_e),
            Gravity::Harmonics(h) => h.acceleration(r_e),
        }
    }
}

/// Everything fixed for a run.
#[derive(Debug, Clone)]
pub struct PlantConfig {
    pub attitude_mode: AttitudeMode,
    pub thrust_max: f64,
    pub thrust_min: f64,
    pub isp: f64,
    pub gravity: Gravity,
    pub wind: WindField,
    /// Integrator step [s].
    pub dt: f64,
    pub lp: PadFrame,
    pub rp: PadFrame,
    /// Launch azimuth χ [rad] (eq. 5 maps N/E winds through it).
    pub lp_azimuth: f64,
    /// Height of the ground for touchdown [m] (the recovery pad's altitude).
    pub ground_alt: f64,
    pub lp_alt: f64,
    /// The flown vehicle's departures from its nominal data (nominal: none).
    pub dispersions: Dispersions,
}

impl PlantConfig {
    /// The nominal RTLS configuration of the FMU's start values (Kourou, RP = LP, engine and
    /// Isp of crate::scenario), for tools and tests that use the plant without the FMI layer.
    pub fn nominal_rtls(attitude_mode: AttitudeMode, dt: f64, wind: WindField) -> PlantConfig {
        use crate::scenario as sc;
        let site = Geodetic { lat: sc::LP_LAT_DEG.to_radians(), lon: sc::LP_LON_DEG.to_radians(), alt: sc::LP_ALT_M };
        let lp = PadFrame::new(site, sc::LP_AZIMUTH_DEG.to_radians());
        PlantConfig {
            attitude_mode,
            thrust_max: sc::ENGINE_THRUST_MAX_N,
            thrust_min: sc::ENGINE_THRUST_MIN_N,
            isp: sc::ENGINE_ISP_S,
            gravity: Gravity::ZonalJ2J4,
            wind,
            dt,
            lp: lp.clone(),
            rp: lp,
            lp_azimuth: sc::LP_AZIMUTH_DEG.to_radians(),
            ground_alt: sc::LP_ALT_M,
            lp_alt: sc::LP_ALT_M,
            dispersions: Dispersions::NOMINAL,
        }
    }

    /// Eqs. (25)–(30) for the flown (dispersed) dry stage, then the flown vehicle's CG offset
    /// and inertia factor (crate::dispersions).
    pub fn mass_properties(&self, m_prop: f64, with_payload: bool) -> MassProperties {
        self.dispersions.mass_properties(mass_properties_with_dry_stage(m_prop, with_payload, &self.dispersions.dry_stage(&DRY_STAGE)))
    }

    /// The thrust the engine delivers for a command: the limits of DESIGN.md §6, then the
    /// thrust-magnitude dispersion.
    pub fn delivered_thrust(&self, command: f64, propellant: f64) -> f64 {
        engine_thrust(command, self.thrust_min, self.thrust_max, propellant) * self.dispersions.thrust
    }
}

/// Inputs held over one communication step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Commands {
    pub thrust: f64,
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    pub separation: bool,
    pub tvc: [f64; 2],
    pub fins: [f64; 4],
    pub rcs: [f64; 2],
}

/// The closed-attitude actuators' commands: TVC (β_y, β_z), fins 1–4, cold gas (β_y, β_z).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorCommands {
    pub tvc: [f64; 2],
    pub fins: [f64; 4],
    pub rcs: [f64; 2],
}

impl ActuatorCommands {
    pub fn of(cmd: &Commands) -> ActuatorCommands {
        ActuatorCommands { tvc: cmd.tvc, fins: cmd.fins, rcs: cmd.rcs }
    }

    /// `cmd` with these actuator commands in place of its own.
    pub fn applied_to(&self, cmd: &Commands) -> Commands {
        Commands { tvc: self.tvc, fins: self.fins, rcs: self.rcs, ..*cmd }
    }

    pub fn to_array(&self) -> [f64; 8] {
        [self.tvc[0], self.tvc[1], self.fins[0], self.fins[1], self.fins[2], self.fins[3], self.rcs[0], self.rcs[1]]
    }

    pub fn from_array(a: &[f64]) -> ActuatorCommands {
        ActuatorCommands { tvc: [a[0], a[1]], fins: [a[2], a[3], a[4], a[5]], rcs: [a[6], a[7]] }
    }
}

/// The actuator commands on their way through a transport delay (`disp.actuator_delay`): the
/// commands received, with their times, and the one in effect.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DelayLine {
    pub pending: std::collections::VecDeque<(f64, ActuatorCommands)>,
    pub in_effect: ActuatorCommands,
}

impl DelayLine {
    /// The most commands a line holds: a delay spans at most this many communication steps
    /// (0.2 s, `disp.actuator_delay`'s upper end, at a 0.1 ms step); a restored state longer than
    /// this is refused.
    pub const CAPACITY: usize = 2_000;

    /// Receive `cmd` at time `t` (a later command at the same time replaces it).
    pub fn receive(&mut self, t: f64, cmd: ActuatorCommands) {
        if self.pending.back().is_some_and(|(tb, _)| *tb >= t) {
            self.pending.pop_back();
        }
        if self.pending.len() >= Self::CAPACITY {
            // the oldest takes effect early rather than the line growing without bound
            self.in_effect = self.pending.pop_front().map_or(self.in_effect, |(_, c)| c);
        }
        self.pending.push_back((t, cmd));
    }

    /// The command in effect at time `t` for a transport delay `delay`: the latest received at
    /// or before t − delay (before any, the actuators' rest command, zero).
    pub fn at(&mut self, t: f64, delay: f64) -> ActuatorCommands {
        while self.pending.front().is_some_and(|(tr, _)| *tr + delay <= t + 1e-9) {
            self.in_effect = self.pending.pop_front().unwrap().1;
        }
        self.in_effect
    }
}

/// Where the run starts (DESIGN.md §4 `init.mode`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Initial {
    OnPad,
    /// RP-frame Earth-relative position/velocity, LP attitude angles, propellant, separated.
    State { r_rp: Vector3<f64>, v_rp: Vector3<f64>, roll: f64, pitch: f64, yaw: f64, propellant: f64, separated: bool },
}

/// Everything the outputs need, evaluated at the current state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    pub r_rp: Vector3<f64>,
    pub v_rp: Vector3<f64>,
    pub r_lp: Vector3<f64>,
    pub v_lp: Vector3<f64>,
    pub geodetic: Geodetic,
    pub mass: MassProperties,
    pub propellant: f64,
    pub thrust: f64,
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    pub rates: Vector3<f64>,
    pub aero: AeroState,
    /// Specific force (thrust and aerodynamic force over mass, what an accelerometer senses) in
    /// RP axes [m/s²]; zero after touchdown (the state is frozen there).
    pub specific_force_rp: Vector3<f64>,
    /// Specific force an accelerometer senses, body axes [m/s²]: in flight its mean over the
    /// last step (Plant::mean_specific_force); held on the pad or after touchdown, the ground's
    /// support, a − g with a the Earth's centripetal acceleration of the resting body (≈ 9.78
    /// m/s² up at Kourou).
    pub sensed_specific_force_b: Vector3<f64>,
    /// Inertial angular rate a gyro senses, body axes [rad/s]: in perfect attitude the commanded
    /// rotation of the last step (`rates` keeps the frame's alone), in closed attitude `rates`.
    pub sensed_rates_b: Vector3<f64>,
    pub touchdown: bool,
}

impl Observation {
    /// What the sensors measure at time t (crate::sensors), with the ground at `ground_alt`.
    pub fn sensor_truth(&self, t: f64, ground_alt: f64) -> Truth {
        Truth {
            t,
            specific_force_b: self.sensed_specific_force_b,
            rate_b: self.sensed_rates_b,
            r_rp: self.r_rp,
            v_rp: self.v_rp,
            height: self.geodetic.alt - ground_alt,
            alpha: self.aero.alpha,
            beta: self.aero.beta,
            mach: self.aero.mach,
        }
    }
}

/// The plant's evolving state.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    pub x: State,
    pub t: f64,
    pub separated: bool,
    pub on_pad: bool,
    pub airborne: bool,
    /// ECEF position and Earth-relative ECEF velocity frozen at ground contact.
    pub touchdown: Option<(Vector3<f64>, Vector3<f64>, f64)>,
    pub tvc: [SecondOrder; 2],
    pub fins: [f64; 4],
    /// Body rates reported in perfect-attitude mode (`p`, `q`, `r`: the frame's rotation over a
    /// step, the commanded attitude held).
    pub perfect_rates: Vector3<f64>,
    /// The rates a gyro senses: the rotation from the attitude held before the step to the one
    /// after it, over the step (perfect attitude: from the previous command's attitude to this
    /// one's; closed: the body's own motion, an integrating gyro's Δθ/h).
    pub sensed_rates: Vector3<f64>,
    /// The specific force averaged over the last step, body axes [m/s²] (what an integrating
    /// accelerometer outputs: Δv/h; the trapezoid over the integrator's steps); None when the
    /// step held the vehicle on the ground (the support is then sensed, `observe`).
    pub mean_specific_force: Option<Vector3<f64>>,
    pub last_thrust: f64,
    /// The actuator commands through their transport delay (used when `disp.actuator_delay` > 0).
    pub delay_line: DelayLine,
}

/// The body rate [rad/s] of the rotation from C_BI `c_start` to `c_end` over h seconds. In body
/// axes D = C_BI(t+h) C_IB(t) ≈ I − [ω h]×; its antisymmetric part gives sin θ · axis exactly
/// (accurate for the 1e-7 rad steps of the Earth's rotation, where an acos of the trace would lose
/// four digits); rotations beyond 30° (a commanded attitude that jumps) from the rotation's axis
/// and angle.
fn rotation_rate(c_start: &Matrix3<f64>, c_end: &Matrix3<f64>, h: f64) -> Vector3<f64> {
    let d = (c_end * c_start.transpose()).transpose();
    let v = Vector3::new(d[(2, 1)] - d[(1, 2)], d[(0, 2)] - d[(2, 0)], d[(1, 0)] - d[(0, 1)]) * 0.5;
    let n = v.norm();
    if n > 0.5 || d.trace() < 1.0 {
        return nalgebra::Rotation3::from_matrix_unchecked(d).scaled_axis() / h;
    }
    let angle_over_sin = if n > 1e-12 { n.min(1.0).asin() / n } else { 1.0 };
    v * angle_over_sin / h
}

/// Forces and moment at one instant, for the derivative and the outputs.
struct Evaluated {
    accel: Vector3<f64>,
    moment: Vector3<f64>,
    m_dot: f64,
    aero: AeroState,
    mass: MassProperties,
    thrust: f64,
    c_bi: Matrix3<f64>,
    geodetic: Geodetic,
    /// Non-gravitational force over mass in body axes [m/s²].
    specific_force_b: Vector3<f64>,
}

impl Plant {
    pub fn new(cfg: &PlantConfig, init: Initial, t0: f64) -> Result<Plant, String> {
        let mut x = [0.0; 14];
        let (separated, on_pad, airborne, roll, pitch, yaw, frame, r, v, m) = match init {
            Initial::OnPad => (false, true, false, std::f64::consts::PI, std::f64::consts::FRAC_PI_2, 0.0, &cfg.lp, Vector3::zeros(), Vector3::zeros(), PROPELLANT_0),
            Initial::State { r_rp, v_rp, roll, pitch, yaw, propellant, separated } => (separated, false, true, roll, pitch, yaw, &cfg.rp, r_rp, v_rp, propellant),
        };
        let (r_i, v_i) = frame.to_eci(t0, &r, &v);
        eom::set_position(&mut x, &r_i);
        eom::set_velocity(&mut x, &v_i);
        x[13] = m.clamp(0.0, PROPELLANT_0);
        let c_bi = c_bl(roll, pitch, yaw) * cfg.lp.c_pe * c_ei(t0);
        eom::set_attitude(&mut x, &c_bi.transpose());
        // Start rotating with the Earth: ω_B = C_BI Ω (spec/plant.md §7).
        eom::set_rates(&mut x, &(c_bi * omega_vec()));
        let p = Plant { x, t: t0, separated, on_pad, airborne, touchdown: None, tvc: [SecondOrder::default(); 2], fins: [0.0; 4], perfect_rates: c_bi * omega_vec(), sensed_rates: c_bi * omega_vec(), mean_specific_force: None, last_thrust: 0.0, delay_line: DelayLine::default() };
        if !x.iter().all(|v| v.is_finite()) {
            return Err("initial state is not finite".into());
        }
        Ok(p)
    }

    /// The stage turning at `w` [rad/s, body axes] relative to the Earth at the start (closed
    /// attitude; `init.p`, `init.q`, `init.r`): added to the Earth's rotation it starts with. In
    /// perfect attitude the rates follow the commands and this changes nothing.
    pub fn with_body_rates(mut self, cfg: &PlantConfig, w: Vector3<f64>) -> Plant {
        if cfg.attitude_mode == AttitudeMode::Closed && w != Vector3::zeros() {
            let rates = eom::rates(&self.x) + w;
            eom::set_rates(&mut self.x, &rates);
            self.sensed_rates = rates;
        }
        self
    }

    fn body_to_eci(&self, cfg: &PlantConfig, t: f64, x: &State, cmd: &Commands) -> Matrix3<f64> {
        match cfg.attitude_mode {
            AttitudeMode::Perfect => (c_bl(cmd.roll, cmd.pitch, cmd.yaw) * cfg.lp.c_pe * c_ei(t)).transpose(),
            AttitudeMode::Closed => eom::c_ib(x),
        }
    }

    /// Forces, moments and air data at (t, x): eqs. (4)–(24).
    fn evaluate(&self, cfg: &PlantConfig, aero: &AeroData, t: f64, x: &State, cmd: &Commands) -> Evaluated {
        let r_i = eom::position(x);
        let v_i = eom::velocity(x);
        let cei = c_ei(t);
        let r_e = cei * r_i;
        let geo = ecef_to_geodetic(&r_e);
        let air = us76(geo.alt);
        let rho = air.density * cfg.dispersions.density;
        let c_ib = self.body_to_eci(cfg, t, x, cmd);
        let c_bi = c_ib.transpose();
        let mass = cfg.mass_properties(x[13], !self.separated);
        // eq. (5): (north, east) wind through the LP azimuth into LP axes, then ECEF.
        let (wn, we) = cfg.wind.at(geo.alt);
        let chi = cfg.lp_azimuth;
        let w_lp = Vector3::new(chi.cos() * wn + chi.sin() * we, chi.sin() * wn - chi.cos() * we, 0.0);
        let w_e = cfg.lp.c_pe.transpose() * w_lp;
        // eq. (7): v_air,B = C_BI [v_I − Ω × r_I − C_IE w_E]
        let v_air_b = c_bi * (v_i - omega_vec().cross(&r_i) - cei.transpose() * w_e);
        let config = if self.separated { Configuration::Stage } else { Configuration::Full };
        let a = aero_state(aero, config, v_air_b, rho, air.speed_of_sound, mass.x_cg, &cfg.dispersions);
        let thrust = cfg.delivered_thrust(cmd.thrust, x[13]);
        let closed = cfg.attitude_mode == AttitudeMode::Closed;
        let (tvc_y, tvc_z) = if closed { (self.tvc[0].position, self.tvc[1].position) } else { (0.0, 0.0) };
        let d = &cfg.dispersions;
        let (tvc_y, tvc_z) = (tvc_y + d.tvc[0], tvc_z + d.tvc[1]);
        let mut w = tvc_wrench(thrust, tvc_y, tvc_z, mass.x_cg) + Wrench { force: a.force_b, moment: a.moment_b };
        if closed {
            let fins = std::array::from_fn(|i| self.fins[i] + d.fins[i]);
            w = w + fins_wrench(fins, a.alpha, a.beta, a.q, mass.x_cg, FIN_C_MAX * d.fin) + rcs_wrench(cmd.rcs[0], cmd.rcs[1], mass.x_cg);
        }
        // every force above acts on the body axis: the lateral CG offset's lever arm
        w.moment = d.moment_about_offset_cg(w.moment, &w.force);
        let g_i = cei.transpose() * cfg.gravity.ecef(&r_e); // eq. (4)
        let accel = c_ib * w.force / mass.mass + g_i;
        Evaluated { accel, moment: w.moment, m_dot: mass_flow(thrust, cfg.isp), aero: a, mass, thrust, c_bi, geodetic: geo, specific_force_b: w.force / mass.mass }
    }

    fn derivative(&self, cfg: &PlantConfig, aero: &AeroData, t: f64, x: &State, cmd: &Commands) -> State {
        let e = self.evaluate(cfg, aero, t, x, cmd);
        let closed = cfg.attitude_mode == AttitudeMode::Closed;
        let w_dot = if closed {
            let j = Vector3::new(e.mass.j_axial, e.mass.j_lateral, e.mass.j_lateral);
            eom::euler_equations(&j, &e.moment, &eom::rates(x))
        } else {
            Vector3::zeros()
        };
        let m_dot = if x[13] > 0.0 { e.m_dot } else { 0.0 };
        eom::derivative(x, &e.accel, &w_dot, m_dot, closed)
    }

    /// Height above the ground used for touchdown [m].
    fn height(&self, cfg: &PlantConfig, t: f64, x: &State) -> f64 {
        ecef_to_geodetic(&(c_ei(t) * eom::position(x))).alt - cfg.ground_alt
    }

    /// Hold the vehicle on the pad: fixed in ECEF, moving with the Earth.
    fn hold_on_pad(&mut self, cfg: &PlantConfig, t: f64) {
        let (r, v) = cfg.lp.to_eci(t, &Vector3::zeros(), &Vector3::zeros());
        eom::set_position(&mut self.x, &r);
        eom::set_velocity(&mut self.x, &v);
    }

    /// Advance from t to t + h with `cmd` held, in integrator steps of at most cfg.dt.
    /// Returns Err when the state becomes non-finite (the state is then left unchanged).
    pub fn step(&mut self, cfg: &PlantConfig, aero: &AeroData, cmd: &Commands, t: f64, h: f64) -> Result<(), String> {
        if self.touchdown.is_some() {
            self.t = t + h;
            self.last_thrust = 0.0;
            return Ok(());
        }
        if cmd.separation && !self.separated {
            self.separated = true; // payload mass and full-vehicle aero dropped (eq. 25)
        }
        let saved = self.clone();
        let delay = cfg.dispersions.actuator_delay;
        if delay > 0.0 {
            self.delay_line.receive(t, ActuatorCommands::of(cmd));
        }
        let cmd_received = *cmd;
        let n = ((h / cfg.dt) - 1e-9).ceil().max(1.0) as usize;
        let dt = h / n as f64;
        let c_start = self.body_to_eci(cfg, t, &self.x, cmd).transpose();
        // The attitude held until now (perfect attitude: the previous command's): the rotation
        // from it over the step is what a gyro senses (`sensed_rates`).
        let c_held = eom::c_ib(&self.x).transpose();
        // the specific force integrated over the step (None once the ground held the vehicle)
        let mut sensed: Option<(Vector3<f64>, f64)> = Some((Vector3::zeros(), 0.0));
        let mut f_carried: Option<Vector3<f64>> = None;
        let (tvc_rate, fin_rate) = (TVC_RATE_MAX * cfg.dispersions.tvc_rate, FIN_RATE_MAX * cfg.dispersions.fin_rate);
        for k in 0..n {
            let tk = t + k as f64 * dt;
            // the commands the actuators act on: those received, or through the delay line
            let applied = if delay > 0.0 { self.delay_line.at(tk, delay).applied_to(&cmd_received) } else { cmd_received };
            let cmd = &applied;
            if cfg.attitude_mode == AttitudeMode::Closed {
                self.tvc[0].advance(cmd.tvc[0], dt, tvc_rate);
                self.tvc[1].advance(cmd.tvc[1], dt, tvc_rate);
                for i in 0..4 {
                    self.fins[i] = advance_fin(self.fins[i], cmd.fins[i], dt, fin_rate);
                }
            }
            if self.on_pad {
                let e = self.evaluate(cfg, aero, tk, &self.x, cmd);
                let up = cfg.lp.c_pe.row(2).transpose();
                let a_rel_up = (c_ei(tk) * (e.accel - omega_vec().cross(&omega_vec().cross(&eom::position(&self.x))))).dot(&up);
                if a_rel_up <= 0.0 {
                    sensed = None;
                    // Not yet lifting off: propellant burns, the vehicle stays on the pad.
                    self.x[13] = (self.x[13] + e.m_dot * dt).max(0.0);
                    self.hold_on_pad(cfg, tk + dt);
                    continue;
                }
                self.on_pad = false;
            }
            let prev = self.x;
            let f_start = match f_carried.take() {
                Some(f) => f,
                None => self.evaluate(cfg, aero, tk, &prev, cmd).specific_force_b,
            };
            let mut f = |tt: f64, s: &State| self.derivative(cfg, aero, tt, s, cmd);
            let mut next = eom::rk4_step(&mut f, tk, &prev, dt);
            next[13] = next[13].max(0.0);
            if !next.iter().all(|v| v.is_finite()) {
                *self = saved;
                return Err(format!("the state became non-finite at t = {tk:.6} s"));
            }
            let h1 = self.height(cfg, tk + dt, &next);
            if !self.airborne && h1 > 1.0 {
                self.airborne = true;
            }
            if self.airborne && h1 <= 0.0 {
                // Ground contact inside this integrator step: interpolate to the crossing.
                let h0 = self.height(cfg, tk, &prev).max(0.0);
                let f = if h0 - h1 > 0.0 { h0 / (h0 - h1) } else { 1.0 };
                let mut c = prev;
                for i in 0..14 {
                    c[i] = prev[i] + f * (next[i] - prev[i]);
                }
                let tc = tk + f * dt;
                let cei = c_ei(tc);
                let r_e = cei * eom::position(&c);
                let v_rel_e = cei * (eom::velocity(&c) - omega_vec().cross(&eom::position(&c)));
                self.x = c;
                self.touchdown = Some((r_e, v_rel_e, tc));
                break;
            }
            let f_end = self.evaluate(cfg, aero, tk + dt, &next, cmd).specific_force_b;
            sensed = sensed.map(|(sum, time)| (sum + (f_start + f_end) * (0.5 * dt), time + dt));
            f_carried = Some(f_end);
            self.x = next;
        }
        self.mean_specific_force = sensed.filter(|(_, time)| *time > 0.0 && !self.on_pad).map(|(sum, time)| sum / time);
        if cfg.attitude_mode == AttitudeMode::Perfect {
            // Keep the quaternion on the commanded attitude; report the rates of that motion.
            let c_end = self.body_to_eci(cfg, t + h, &self.x, cmd).transpose();
            self.perfect_rates = rotation_rate(&c_start, &c_end, h);
            self.sensed_rates = rotation_rate(&c_held, &c_end, h);
            eom::set_attitude(&mut self.x, &c_end.transpose());
            eom::set_rates(&mut self.x, &self.perfect_rates);
        } else {
            // The gyros' rotation increment over the time flown (to the ground contact, if
            // there was one): an integrating gyro's Δθ/h, exact for any rotation about a fixed
            // axis, as the accelerometers' Δv/h.
            let flown = self.touchdown.map_or(h, |(_, _, tc)| tc - t);
            if flown > 0.0 {
                self.sensed_rates = rotation_rate(&c_held, &eom::c_ib(&self.x).transpose(), flown);
            }
        }
        self.last_thrust = cfg.delivered_thrust(cmd.thrust, self.x[13]);
        self.t = t + h;
        Ok(())
    }

    /// Outputs at the current state (t = self.t) for the commands just applied.
    pub fn observe(&self, cfg: &PlantConfig, aero: &AeroData, cmd: &Commands) -> Observation {
        let delayed = if cfg.dispersions.actuator_delay > 0.0 { self.delay_line.in_effect.applied_to(cmd) } else { *cmd };
        let cmd = &delayed;
        let t = self.t;
        let mut x = self.x;
        if let Some((r_e, v_e, _)) = self.touchdown {
            let cie = c_ei(t).transpose();
            let r_i = cie * r_e;
            eom::set_position(&mut x, &r_i);
            eom::set_velocity(&mut x, &(cie * v_e + omega_vec().cross(&r_i)));
        }
        let e = self.evaluate(cfg, aero, t, &x, cmd);
        let (r_rp, v_rp) = cfg.rp.from_eci(t, &eom::position(&x), &eom::velocity(&x));
        let (r_lp, v_lp) = cfg.lp.from_eci(t, &eom::position(&x), &eom::velocity(&x));
        let (roll, pitch, yaw) = match cfg.attitude_mode {
            AttitudeMode::Perfect => (cmd.roll, cmd.pitch, cmd.yaw),
            AttitudeMode::Closed => angles_from_c_bl(&(e.c_bi * c_ei(t).transpose() * cfg.lp.c_pe.transpose())),
        };
        let rates = match cfg.attitude_mode {
            AttitudeMode::Perfect => self.perfect_rates,
            AttitudeMode::Closed => eom::rates(&x),
        };
        let supported = self.on_pad || self.touchdown.is_some();
        let sensed_specific_force_b = if supported {
            let r_i = eom::position(&x);
            let g_i = c_ei(t).transpose() * cfg.gravity.ecef(&(c_ei(t) * r_i));
            e.c_bi * (omega_vec().cross(&omega_vec().cross(&r_i)) - g_i)
        } else {
            self.mean_specific_force.unwrap_or(e.specific_force_b)
        };
        Observation {
            r_rp,
            v_rp,
            r_lp,
            v_lp,
            geodetic: e.geodetic,
            mass: e.mass,
            propellant: x[13],
            thrust: if self.touchdown.is_some() { 0.0 } else { e.thrust },
            roll,
            pitch,
            yaw,
            rates,
            aero: e.aero,
            specific_force_rp: if self.touchdown.is_some() { Vector3::zeros() } else { cfg.rp.c_pe * c_ei(t) * e.c_bi.transpose() * e.specific_force_b },
            sensed_specific_force_b,
            sensed_rates_b: self.sensed_rates,
            touchdown: self.touchdown.is_some(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::earth::omega_vec;
    use crate::environment::wind::{MeanWind, Turbulence};

    fn config(mode: AttitudeMode, dt: f64) -> PlantConfig {
        PlantConfig::nominal_rtls(mode, dt, WindField::new(MeanWind::None, Turbulence::None, 1))
    }

    fn pad_cmd(thrust: f64) -> Commands {
        Commands { thrust, roll: std::f64::consts::PI, pitch: std::f64::consts::FRAC_PI_2, ..Default::default() }
    }

    #[test]
    fn waits_on_the_pad_without_thrust_and_lifts_off_with_it() {
        let cfg = config(AttitudeMode::Perfect, 0.01);
        let aero = AeroData::shipped();
        let mut p = Plant::new(&cfg, Initial::OnPad, 0.0).unwrap();
        for k in 0..100 {
            p.step(&cfg, &aero, &pad_cmd(0.0), k as f64 * 0.01, 0.01).unwrap();
        }
        let o = p.observe(&cfg, &aero, &pad_cmd(0.0));
        assert!(o.r_lp.norm() < 1e-6 && o.v_lp.norm() < 1e-9 && p.on_pad && o.mass.mass == 138_000.0);
        // Perfect attitude held fixed on the rotating Earth: body rates = C_BI Ω.
        let c_bi = c_bl(std::f64::consts::PI, std::f64::consts::FRAC_PI_2, 0.0) * cfg.lp.c_pe * c_ei(1.0);
        assert!((o.rates - c_bi * omega_vec()).norm() < 1e-12, "{}", o.rates);
        // Held on the pad an accelerometer senses the support: WGS84 normal gravity (Somigliana,
        // NIMA TR8350.2 eq. 4-1) at the pad's latitude, up along the body x axis (pitch 90°).
        let s2 = crate::scenario::LP_LAT_DEG.to_radians().sin().powi(2);
        let gamma = 9.780_325_335_9 * (1.0 + 0.001_931_852_652_41 * s2) / (1.0 - 0.006_694_379_990_13 * s2).sqrt();
        let f = o.sensed_specific_force_b;
        assert!((f.x - gamma).abs() < 2e-3 && f.y.abs() < 1e-3 && f.z.abs() < 1e-3, "{f} vs {gamma}");
        // 1 MN < weight: still waiting, burning propellant.
        p.step(&cfg, &aero, &pad_cmd(1e6), 1.0, 0.01).unwrap();
        assert!(p.on_pad && p.x[13] < 92_250.0);
        for k in 0..100 {
            p.step(&cfg, &aero, &pad_cmd(2.184e6), 1.01 + k as f64 * 0.01, 0.01).unwrap();
        }
        let o = p.observe(&cfg, &aero, &pad_cmd(2.184e6));
        // T/W = 1.61: ≈ 0.61 g upwards, ≈ 3 m after 1 s
        assert!(!p.on_pad && o.r_lp.z > 2.5 && o.r_lp.z < 3.5, "{}", o.r_lp.z);
    }

    /// In perfect attitude a gyro senses the commanded motion: a pitch ramp of
    /// −2°/s (the second flip's) about body y reads q = +2°/s less the Earth's share (eq. 3:
    /// θ is the elevation of the body axis; C_BL = R1(φ)R2(−θ)R3(ψ), so θ̇ < 0 is +q at φ = 0),
    /// within the Earth rate.
    #[test]
    fn in_perfect_attitude_a_gyro_senses_the_commanded_rotation() {
        let cfg = config(AttitudeMode::Perfect, 0.01);
        let aero = AeroData::shipped();
        let init = Initial::State { r_rp: Vector3::new(0.0, 0.0, 60_000.0), v_rp: Vector3::new(-500.0, 0.0, 300.0), roll: 0.0, pitch: 1.0, yaw: 0.0, propellant: 5_000.0, separated: true };
        let mut p = Plant::new(&cfg, init, 0.0).unwrap();
        let rate = -2f64.to_radians();
        for k in 0..100 {
            let t = k as f64 * 0.01;
            let cmd = Commands { pitch: 1.0 + rate * (t + 0.01), separation: true, ..Default::default() };
            p.step(&cfg, &aero, &cmd, t, 0.01).unwrap();
        }
        let o = p.observe(&cfg, &aero, &Commands { pitch: 1.0 + rate, separation: true, ..Default::default() });
        let w = o.sensed_rates_b;
        assert!((w.y + rate).abs() < 1e-4 && w.x.abs() < 1e-4 && w.z.abs() < 1e-4, "{w}");
    }

    /// The separated stage at rest in vacuum, 300 km up, pitch 1 rad, 2000 kg of propellant.
    fn vacuum_stage() -> Initial {
        Initial::State { r_rp: Vector3::new(0.0, 0.0, 300e3), v_rp: Vector3::zeros(), roll: 0.0, pitch: 1.0, yaw: 0.0, propellant: 2000.0, separated: true }
    }

    /// That stage in closed attitude (1 ms integrator steps) after 0.5 s under `cmd`: the TVC
    /// actuator settled on its command.
    fn settled_under_tvc(cmd: &Commands) -> (PlantConfig, AeroData, Plant) {
        let cfg = config(AttitudeMode::Closed, 0.001);
        let aero = AeroData::shipped();
        let mut p = Plant::new(&cfg, vacuum_stage(), 0.0).unwrap();
        for k in 0..50 {
            p.step(&cfg, &aero, cmd, k as f64 * 0.01, 0.01).unwrap();
        }
        (cfg, aero, p)
    }

    /// In closed attitude a gyro senses the body's rotation over the step (an integrating
    /// gyro's Δθ/h), not the rate at its end: under the TVC's constant pitching moment in vacuum
    /// the body accelerates about y alone, so Δθ/h is the mean of the step's start and end rates
    /// (uniform acceleration), and the end rate differs from it by half a step's gain.
    #[test]
    fn in_closed_attitude_a_gyro_senses_the_rotation_over_the_step() {
        let cmd = Commands { thrust: 300e3, tvc: [0.02, 0.0], ..Default::default() };
        let (cfg, aero, mut p) = settled_under_tvc(&cmd);
        let (q0, t0) = (p.x[11], p.t);
        p.step(&cfg, &aero, &cmd, t0, 0.1).unwrap();
        let q1 = p.x[11];
        let sensed = p.observe(&cfg, &aero, &cmd).sensed_rates_b;
        let earth = 7.292_115e-5; // the Earth's rate, within which the inertial and relative rates differ
        assert!((q1 - q0).abs() > 1e-3, "the body must accelerate: {q0} → {q1}");
        assert!((sensed.y - 0.5 * (q0 + q1)).abs() < 1e-3 * (q1 - q0).abs() + earth, "{} against {}", sensed.y, 0.5 * (q0 + q1));
        assert!(sensed.x.abs() < earth && sensed.z.abs() < earth, "{sensed}");
    }

    #[test]
    fn closed_attitude_torque_free_in_vacuum_conserves_rotational_energy() {
        let cfg = config(AttitudeMode::Closed, 0.002);
        let aero = AeroData::shipped();
        let init = Initial::State { r_rp: Vector3::new(0.0, 0.0, 300e3), v_rp: Vector3::zeros(), roll: 0.0, pitch: 1.0, yaw: 0.0, propellant: 1000.0, separated: true };
        let mut p = Plant::new(&cfg, init, 0.0).unwrap();
        eom::set_rates(&mut p.x, &Vector3::new(0.2, 0.05, -0.03));
        let mp = crate::mass_properties::mass_properties(1000.0, false);
        let j = Vector3::new(mp.j_axial, mp.j_lateral, mp.j_lateral);
        let energy = |x: &State| 0.5 * eom::rates(x).component_mul(&j).dot(&eom::rates(x));
        let e0 = energy(&p.x);
        let cmd = Commands::default();
        for k in 0..1000 {
            p.step(&cfg, &aero, &cmd, k as f64 * 0.02, 0.02).unwrap();
        }
        assert!(((energy(&p.x) - e0) / e0).abs() < 1e-9);
        // axisymmetric body: the axial rate is constant
        assert!((p.x[10] - 0.2).abs() < 1e-9);
    }

    #[test]
    fn closed_attitude_tvc_gives_the_lever_arm_acceleration() {
        let cmd = Commands { thrust: 300e3, tvc: [0.02, 0.0], ..Default::default() };
        // Let the actuator settle (0.5 s), then measure the pitch acceleration over 0.1 s.
        let (cfg, aero, mut p) = settled_under_tvc(&cmd);
        let w0 = Plant::new(&cfg, vacuum_stage(), 0.0).map(|p| eom::rates(&p.x)).unwrap();
        let (q0, t0) = (p.x[11], p.t);
        let mp = crate::mass_properties::mass_properties(p.x[13], false);
        for k in 0..10 {
            p.step(&cfg, &aero, &cmd, t0 + k as f64 * 0.01, 0.01).unwrap();
        }
        let mp1 = crate::mass_properties::mass_properties(p.x[13], false);
        // Nozzle deflected +β_y pushes the tail towards −z_B, the pivot lies `lever` behind the
        // CG: M_y = −T sin β_y · lever (eqs. 14, 16).
        let lever = 0.5 * (mp.x_cg + mp1.x_cg) - crate::vehicle::X_PIVOT;
        let want = -300e3 * 0.02f64.sin() * lever / (0.5 * (mp.j_lateral + mp1.j_lateral));
        let got = (p.x[11] - q0) / 0.1;
        assert!(((got - want) / want).abs() < 0.01, "q̇ = {got}, lever arm gives {want}");
        assert!(w0.norm() < 1e-3);
    }

    /// The stage of `vacuum_stage` in closed attitude, 1 ms integrator steps, with `d`.
    fn dispersed(d: Dispersions) -> (PlantConfig, AeroData, Plant) {
        let cfg = PlantConfig { dispersions: d, ..config(AttitudeMode::Closed, 0.001) };
        let p = Plant::new(&cfg, vacuum_stage(), 0.0).unwrap();
        (cfg, AeroData::shipped(), p)
    }

    /// A transport delay shifts the actuators' response in time and changes nothing else: the
    /// nozzle of a stage with 50 ms of delay stays put for 50 ms, then moves as the undelayed
    /// one did 50 ms before (the delay a whole number of communication and integrator steps).
    #[test]
    fn an_actuator_delay_shifts_the_tvc_response_by_the_delay() {
        let (cfg0, aero, mut p0) = dispersed(Dispersions::NOMINAL);
        let (cfg1, _, mut p1) = dispersed(Dispersions { actuator_delay: 0.05, ..Dispersions::NOMINAL });
        let cmd = Commands { thrust: 300e3, tvc: [0.02, -0.01], fins: [0.1, 0.0, 0.0, 0.0], ..Default::default() };
        let mut undelayed = Vec::new();
        for k in 0..30 {
            let t = k as f64 * 0.01;
            p0.step(&cfg0, &aero, &cmd, t, 0.01).unwrap();
            p1.step(&cfg1, &aero, &cmd, t, 0.01).unwrap();
            undelayed.push((p0.tvc[0].position, p0.tvc[1].position, p0.fins[0]));
            if k < 5 {
                assert_eq!((p1.tvc[0].position, p1.tvc[1].position, p1.fins[0]), (0.0, 0.0, 0.0), "moved at t = {}", t + 0.01);
            } else {
                let (y, z, f) = undelayed[k - 5];
                assert!((p1.tvc[0].position - y).abs() < 1e-12 && (p1.tvc[1].position - z).abs() < 1e-12 && (p1.fins[0] - f).abs() < 1e-12, "k = {k}");
            }
        }
        assert!(p0.tvc[0].position > 0.015, "the undelayed nozzle must have moved: {}", p0.tvc[0].position);
    }

    /// A lateral CG offset gives the undeflected thrust a lever arm: with the CG 5 cm off
    /// towards body +z, T along the axis pitches the body at q̇ = −z_CG T / J_N (r × F with the
    /// thrust line 5 cm on −z of the CG), the sign and size of the hand computation.
    #[test]
    fn a_lateral_cg_offset_pitches_the_stage_under_straight_thrust() {
        let (cfg, aero, mut p) = dispersed(Dispersions { cg: [0.0, 0.0, 0.05], ..Dispersions::NOMINAL });
        let cmd = Commands { thrust: 300e3, ..Default::default() };
        let w0 = eom::rates(&p.x);
        let mp = cfg.mass_properties(p.x[13], false);
        for k in 0..10 {
            p.step(&cfg, &aero, &cmd, k as f64 * 0.01, 0.01).unwrap();
        }
        let mp1 = cfg.mass_properties(p.x[13], false);
        let want = -0.05 * 300e3 / (0.5 * (mp.j_lateral + mp1.j_lateral));
        let got = (p.x[11] - w0.y) / 0.1;
        assert!(((got - want) / want).abs() < 0.01, "q̇ = {got}, hand {want}");
        assert!((p.x[12] - w0.z).abs() < 1e-6, "no yaw: {}", p.x[12] - w0.z);
    }

    /// The axial CG offset moves the TVC's lever arm and the inertia factor divides the
    /// angular acceleration: q̇ ∝ (x_CG + Δx − x_PVP) / (k_J J_N), against the nominal stage.
    #[test]
    fn the_cg_offset_and_inertia_factor_scale_the_tvc_pitch_acceleration() {
        let pitch_accel = |d: Dispersions| {
            let cmd = Commands { thrust: 300e3, tvc: [0.02, 0.0], ..Default::default() };
            let (cfg, aero, mut p) = dispersed(d);
            for k in 0..50 {
                p.step(&cfg, &aero, &cmd, k as f64 * 0.01, 0.01).unwrap();
            }
            let (q0, t0) = (p.x[11], p.t);
            let mp = cfg.mass_properties(p.x[13], false);
            for k in 0..10 {
                p.step(&cfg, &aero, &cmd, t0 + k as f64 * 0.01, 0.01).unwrap();
            }
            ((p.x[11] - q0) / 0.1, mp)
        };
        let (nominal, m0) = pitch_accel(Dispersions::NOMINAL);
        let (moved, m1) = pitch_accel(Dispersions { cg: [-0.3, 0.0, 0.0], inertia: 1.2, ..Dispersions::NOMINAL });
        assert!((m1.x_cg - (m0.x_cg - 0.3)).abs() < 1e-9 && (m1.j_lateral - 1.2 * m0.j_lateral).abs() < 1e-6 * m0.j_lateral);
        let lever = |x: f64| x - crate::vehicle::X_PIVOT;
        let want = nominal * lever(m1.x_cg) / lever(m0.x_cg) / 1.2;
        assert!(((moved - want) / want).abs() < 0.01, "q̇ = {moved}, scaled nominal {want}");
    }

    /// A fin misalignment is a deflection the fin holds with no command: in the air it turns
    /// the stage as the same commanded deflection does.
    #[test]
    fn a_fin_misalignment_acts_as_a_held_deflection() {
        let init = Initial::State { r_rp: Vector3::new(0.0, 0.0, 5_000.0), v_rp: Vector3::new(0.0, 0.0, -250.0), roll: 0.0, pitch: -std::f64::consts::FRAC_PI_2, yaw: 0.0, propellant: 2000.0, separated: true };
        let aero = AeroData::shipped();
        let run = |d: Dispersions, fins: [f64; 4]| {
            let cfg = PlantConfig { dispersions: d, ..config(AttitudeMode::Closed, 0.001) };
            let mut p = Plant::new(&cfg, init, 0.0).unwrap();
            // the commanded fin starts where the misaligned one is (no servo travel to compare)
            p.fins = fins;
            let cmd = Commands { fins, separation: true, ..Default::default() };
            for k in 0..20 {
                p.step(&cfg, &aero, &cmd, k as f64 * 0.01, 0.01).unwrap();
            }
            eom::rates(&p.x)
        };
        let a = 2f64.to_radians();
        let held = run(Dispersions { fins: [a, 0.0, 0.0, 0.0], ..Dispersions::NOMINAL }, [0.0; 4]);
        let commanded = run(Dispersions::NOMINAL, [a, 0.0, 0.0, 0.0]);
        let straight = run(Dispersions::NOMINAL, [0.0; 4]);
        assert!((held - straight).norm() > 1e-3, "the misaligned fin must turn the stage: {}", held - straight);
        assert!((held - commanded).norm() < 1e-12, "{held} against {commanded}");
    }

    /// Initial body rates: a closed-attitude stage started at q = 0.1 rad/s in vacuum turns at it
    /// (plus the Earth's share), and its gyro reads it from the first instant; in perfect
    /// attitude the rates stay the commanded frame's.
    #[test]
    fn initial_body_rates_start_the_closed_attitude_stage_turning() {
        let aero = AeroData::shipped();
        let cfg = config(AttitudeMode::Closed, 0.002);
        let p0 = Plant::new(&cfg, vacuum_stage(), 0.0).unwrap();
        let p = Plant::new(&cfg, vacuum_stage(), 0.0).unwrap().with_body_rates(&cfg, Vector3::new(0.0, 0.1, 0.0));
        assert!((eom::rates(&p.x) - eom::rates(&p0.x) - Vector3::new(0.0, 0.1, 0.0)).norm() < 1e-15);
        assert!((p.observe(&cfg, &aero, &Commands::default()).sensed_rates_b.y - eom::rates(&p.x).y).abs() < 1e-15);
        let perfect = config(AttitudeMode::Perfect, 0.01);
        let q = Plant::new(&perfect, vacuum_stage(), 0.0).unwrap();
        assert_eq!(q.clone().with_body_rates(&perfect, Vector3::new(0.0, 0.1, 0.0)).x, q.x);
    }

    #[test]
    fn a_non_finite_state_is_reported_not_propagated() {
        let cfg = config(AttitudeMode::Perfect, 0.01);
        let aero = AeroData::shipped();
        let init = Initial::State { r_rp: Vector3::new(0.0, 0.0, 5000.0), v_rp: Vector3::new(0.0, 0.0, -100.0), roll: 0.0, pitch: 1.5, yaw: 0.0, propellant: 1000.0, separated: true };
        let mut p = Plant::new(&cfg, init, 0.0).unwrap();
        p.x[4] = f64::NAN;
        let e = p.step(&cfg, &aero, &Commands::default(), 0.0, 0.01).unwrap_err();
        assert!(e.contains("non-finite"), "{e}");
    }

    #[test]
    fn touchdown_freezes_the_state_at_ground_contact() {
        let cfg = config(AttitudeMode::Perfect, 0.01);
        let aero = AeroData::shipped();
        let init = Initial::State { r_rp: Vector3::new(0.0, 0.0, 20.0), v_rp: Vector3::new(0.0, 0.0, -10.0), roll: 0.0, pitch: std::f64::consts::FRAC_PI_2, yaw: 0.0, propellant: 500.0, separated: true };
        let mut p = Plant::new(&cfg, init, 0.0).unwrap();
        let mut t = 0.0;
        while p.touchdown.is_none() && t < 10.0 {
            p.step(&cfg, &aero, &Commands::default(), t, 0.01).unwrap();
            t += 0.01;
        }
        let o = p.observe(&cfg, &aero, &Commands::default());
        // From 20 m at −10 m/s: without drag contact at (−10 + √(100 + 2·9.78·20))/9.78 = 1.244 s
        // at −22.2 m/s; the base-first drag (≤ 0.5 m/s² here) delays it by a few hundredths.
        let (_, _, tc) = p.touchdown.unwrap();
        assert!(tc > 1.244 && tc < 1.30, "{tc}");
        assert!(o.r_rp.z.abs() < 0.01, "contact located inside the step: z = {}", o.r_rp.z);
        assert!(o.v_rp.z < -20.0 && o.v_rp.z > -22.2, "{}", o.v_rp.z);
        for k in 0..100 {
            p.step(&cfg, &aero, &Commands::default(), t + k as f64 * 0.01, 0.01).unwrap();
        }
        let o2 = p.observe(&cfg, &aero, &Commands::default());
        assert!((o2.r_rp - o.r_rp).norm() < 1e-6 && (o2.v_rp - o.v_rp).norm() < 1e-9 && o2.touchdown);
    }

    /// The specific-force output against two independent references: in vacuum (300 km) under
    /// thrust, T/m along the commanded body axis (pitch 60° in the pad's x–z plane); in the air,
    /// the RP-frame acceleration measured by differencing the velocity output over 0.1 s less a
    /// gravity that this test takes as the flat 9.80 m/s² (plus Coriolis and centrifugal terms
    /// of ≈ 0.1 m/s², inside the tolerance).
    #[test]
    fn specific_force_is_what_an_accelerometer_senses() {
        let cfg = config(AttitudeMode::Perfect, 0.01);
        let aero = AeroData::shipped();
        let pitch = 60f64.to_radians();
        let vac = Initial::State { r_rp: Vector3::new(0.0, 0.0, 300e3), v_rp: Vector3::zeros(), roll: 0.0, pitch, yaw: 0.0, propellant: 2000.0, separated: true };
        let p = Plant::new(&cfg, vac, 0.0).unwrap();
        let cmd = Commands { thrust: 300e3, roll: 0.0, pitch, yaw: 0.0, ..Default::default() };
        let o = p.observe(&cfg, &aero, &cmd);
        let want = Vector3::new(pitch.cos(), 0.0, pitch.sin()) * 300e3 / o.mass.mass;
        assert!((o.specific_force_rp - want).norm() < 1e-3 * want.norm(), "{:?} against {want:?}", o.specific_force_rp);
        // falling base first through the air at 10 km, engine off: drag only, upwards
        let air = Initial::State { r_rp: Vector3::new(0.0, 0.0, 10e3), v_rp: Vector3::new(0.0, 0.0, -300.0), roll: 0.0, pitch: std::f64::consts::FRAC_PI_2, yaw: 0.0, propellant: 2000.0, separated: true };
        let mut p = Plant::new(&cfg, air, 0.0).unwrap();
        let cmd = Commands { roll: 0.0, pitch: std::f64::consts::FRAC_PI_2, ..Default::default() };
        let o0 = p.observe(&cfg, &aero, &cmd);
        for k in 0..10 {
            p.step(&cfg, &aero, &cmd, k as f64 * 0.01, 0.01).unwrap();
        }
        let o1 = p.observe(&cfg, &aero, &cmd);
        let measured = (o1.v_rp - o0.v_rp) / 0.1 + Vector3::new(0.0, 0.0, 9.80);
        let sensed = 0.5 * (o0.specific_force_rp + o1.specific_force_rp);
        assert!(sensed.z > 5.0, "{sensed:?}");
        assert!((sensed - measured).norm() < 0.2, "sensed {sensed:?}, from the velocity {measured:?}");
    }
}
