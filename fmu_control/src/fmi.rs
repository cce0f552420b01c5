//! The FMI glue of RlvControl: every input, output and parameter declared once (DESIGN.md §4,
//! RlvControl's part). The models are [`crate::attitude_control`] and [`crate::allocation`]; this
//! file only maps values.

use crate::allocation::{Allocation, FlightCondition};
use crate::attitude_control::moment_observer::MomentObserver;
use crate::attitude_control::{self as law, Controller, Measurements, Reference, Settings};
use crate::onboard::{FIN_MAX, TVC_MAX};
use model_description::adapter::ffi::Status;
use model_description::*;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// The guidance's outputs the controller reads (same names).
#[derive(Clone)]
pub struct GuidanceInputs {
    pub roll_cmd: RealVar,
    pub pitch_cmd: RealVar,
    pub yaw_cmd: RealVar,
    pub thrust_cmd: RealVar,
    pub phase: IntegerVar,
}

/// The plant's outputs the controller reads (same names): attitude, rates, flight condition.
#[derive(Clone)]
pub struct PlantInputs {
    pub roll: RealVar,
    pub pitch: RealVar,
    pub yaw: RealVar,
    pub p: RealVar,
    pub q: RealVar,
    pub r: RealVar,
    pub dynamic_pressure: RealVar,
    pub mach: RealVar,
    pub thrust: RealVar,
    pub mass: RealVar,
    pub x_cg: RealVar,
    pub x_cp: RealVar,
    pub inertia_axial: RealVar,
    pub inertia_lateral: RealVar,
    pub alpha: RealVar,
    pub beta: RealVar,
    pub touchdown: BooleanVar,
}

/// The sensed inputs (issue #27): the guidance's navigated attitude and whether it flies on its
/// navigation, the plant's gyros and air data (same names as those FMUs' outputs), and
/// `ctl.nav_source`, which of these or the plant's truth the law flies on.
#[derive(Clone)]
pub struct SensedInputs {
    pub nav_attitude: [RealVar; 3],
    pub nav_active: IntegerVar,
    pub imu_rates: [RealVar; 3],
    pub air_angles: [RealVar; 2],
    pub air_valid: BooleanVar,
    pub nav_source: IntegerVar,
}

/// The plant's actuator inputs (same names) and the controller's diagnostics.
#[derive(Clone)]
pub struct Outputs {
    pub tvc: [RealVar; 2],
    pub fins: [RealVar; 4],
    pub rcs: [RealVar; 2],
    pub error: RealVar,
    pub error_yz: [RealVar; 2],
    pub moment_cmd: [RealVar; 2],
    pub moment_alloc: [RealVar; 2],
    pub sat_tvc: BooleanVar,
    pub sat_fins: BooleanVar,
    pub sat_rcs: BooleanVar,
    pub bandwidth: RealVar,
}

#[derive(Clone)]
pub struct Parameters {
    pub bandwidth_max: RealVar,
    pub bandwidth_min: RealVar,
    pub damping: RealVar,
    pub linear_range: RealVar,
    pub integral_ratio: RealVar,
    pub rate_max: RealVar,
    pub aero_compensation: RealVar,
    pub delay_compensation: BooleanVar,
}

#[derive(Clone)]
pub struct Vars {
    pub guidance: GuidanceInputs,
    pub plant: PlantInputs,
    pub outputs: Outputs,
    pub parameters: Parameters,
    pub sensed: SensedInputs,
    /// `ctl.moment_observer`, declared after every other variable (no value reference moves).
    pub moment_observer: BooleanVar,
    /// `ctl.incidence_protection`, declared after `ctl.moment_observer` (no value reference moves).
    pub incidence_protection: BooleanVar,
}

/// Start values of the plant inputs: the vehicle on the launch pad (RlvPlant's outputs at t = 0
/// of the nominal RTLS), so the three FMUs connected with no parameter set start consistent.
const PAD_MASS_KG: f64 = 138_000.0;
const PAD_X_CG_M: f64 = 8.68;
const PAD_X_CP_M: f64 = 20.3;
const PAD_J_AXIAL: f64 = 1.0e5;
const PAD_J_LATERAL: f64 = 5.01e6;

/// The domain of the plant inputs the law multiplies into a moment: magnitudes the benchmark's
/// flights stay far inside (rates below 1 rad/s, Q below 62 kPa, thrust below 2.3 MN, lever arms
/// within the 30 m stage, J_N below 1e7 kg m²), each bound a hundred times or more beyond, so
/// any flight of any dispersed vehicle of this class is inside and every product the law forms
/// stays finite. An input beyond it is refused at the step (fmi2Discard, named in the log, the
/// outputs and the controller's memory held). Angles need no bound (they enter through their
/// sines and cosines).
const INPUT_DOMAIN: [(&str, f64, &str); 11] = [
    ("p", 100.0, "rad/s"),
    ("q", 100.0, "rad/s"),
    ("r", 100.0, "rad/s"),
    ("imu.p", 100.0, "rad/s"),
    ("imu.q", 100.0, "rad/s"),
    ("imu.r", 100.0, "rad/s"),
    ("dynamic_pressure", 1e7, "Pa"),
    ("thrust", 1e9, "N"),
    ("x_cg", 1e3, "m"),
    ("x_cp", 1e3, "m"),
    ("inertia_lateral", 1e12, "kg.m2"),
];

/// A Real input another FMU's output of the same name feeds.
fn input_from(d: &mut Declarations, source: &str, name: &str, start: f64, unit: &str, what: &str) -> Result<RealVar, DeclError> {
    d.add_input(name, start, unit, &format!("{what} (from the {source})"))
}

fn declare_guidance(d: &mut Declarations) -> Result<GuidanceInputs, DeclError> {
    let mut i = |n: &str, start: f64, unit: &str, what: &str| input_from(d, "guidance", n, start, unit, what);
    Ok(GuidanceInputs {
        roll_cmd: i("roll_cmd", PI, "rad", "roll reference φ relative to LP (eq. 3; the stage has no roll actuator, so it is not tracked)")?,
        pitch_cmd: i("pitch_cmd", PI / 2.0, "rad", "pitch reference θ relative to LP (eq. 3)")?,
        yaw_cmd: i("yaw_cmd", 0.0, "rad", "yaw reference ψ relative to LP (eq. 3)")?,
        thrust_cmd: i("thrust_cmd", 0.0, "N", "commanded thrust (not used by the law: the allocation works with the delivered thrust, input thrust)")?,
        phase: d.integer_var(d.real("phase", Causality::Input, Variability::Discrete).start(0).describe("mission phase (from the guidance): 2 and 4 (the flips) are tracked without the reference model, 7 = landed sets every actuator to neutral"))?,
    })
}

fn declare_plant(d: &mut Declarations) -> Result<PlantInputs, DeclError> {
    let mut i = |n: &str, start: f64, unit: &str, what: &str| input_from(d, "plant", n, start, unit, what);
    Ok(PlantInputs {
        roll: i("roll", PI, "rad", "roll φ relative to LP (eq. 3)")?,
        pitch: i("pitch", PI / 2.0, "rad", "pitch θ relative to LP (eq. 3)")?,
        yaw: i("yaw", 0.0, "rad", "yaw ψ relative to LP (eq. 3)")?,
        p: i("p", 0.0, "rad/s", "body roll rate")?,
        q: i("q", 0.0, "rad/s", "body pitch rate")?,
        r: i("r", 0.0, "rad/s", "body yaw rate")?,
        dynamic_pressure: i("dynamic_pressure", 0.0, "Pa", "dynamic pressure Q (fin authority, aerodynamic moment)")?,
        mach: i("mach", 0.0, "1", "Mach number")?,
        thrust: i("thrust", 0.0, "N", "thrust delivered by the engine (TVC authority)")?,
        mass: i("mass", PAD_MASS_KG, "kg", "total mass")?,
        x_cg: i("x_cg", PAD_X_CG_M, "m", "CG height from the stage base (actuator lever arms)")?,
        x_cp: i("x_cp", PAD_X_CP_M, "m", "CP height from the stage base (aerodynamic moment)")?,
        inertia_axial: i("inertia_axial", PAD_J_AXIAL, "kg.m2", "axial moment of inertia J_A")?,
        inertia_lateral: i("inertia_lateral", PAD_J_LATERAL, "kg.m2", "lateral moment of inertia J_N (the gains scale with it)")?,
        alpha: i("alpha", 0.0, "rad", "angle of attack α (eq. 8; fin incidence, aerodynamic moment)")?,
        beta: i("beta", 0.0, "rad", "sideslip β (eq. 8)")?,
        touchdown: d.boolean_var(d.real("touchdown", Causality::Input, Variability::Discrete).start(false).describe("ground contact (from the plant): every actuator to neutral"))?,
    })
}

/// Declared after every other variable, so no earlier value reference moved.
fn declare_sensed(d: &mut Declarations) -> Result<SensedInputs, DeclError> {
    let nav = |d: &mut Declarations, n: &str, start: f64, what: &str| input_from(d, "guidance", n, start, "rad", &format!("{what}, navigated (the guidance's onboard navigation)"));
    let nav_attitude = [nav(d, "nav.roll", PI, "roll φ relative to LP")?, nav(d, "nav.pitch", PI / 2.0, "pitch θ relative to LP")?, nav(d, "nav.yaw", 0.0, "yaw ψ relative to LP")?];
    let nav_active = d.integer_var(d.real("nav.active", Causality::Input, Variability::Discrete).start(0).describe("1 when the guidance flies on its onboard navigation, so its nav.* are a navigation solution (from the guidance)"))?;
    let imu = |d: &mut Declarations, n: &str, what: &str| input_from(d, "plant", n, 0.0, "rad/s", &format!("{what}, sensed by the IMU's gyros"));
    let imu_rates = [imu(d, "imu.p", "body roll rate")?, imu(d, "imu.q", "body pitch rate")?, imu(d, "imu.r", "body yaw rate")?];
    let air_angles = [
        input_from(d, "plant", "air.alpha", 0.0, "rad", "angle of attack α, sensed by the air-data system")?,
        input_from(d, "plant", "air.beta", 0.0, "rad", "sideslip β, sensed by the air-data system")?,
    ];
    let air_valid = d.boolean_var(d.real("air.valid", Causality::Input, Variability::Discrete).start(false).describe("the air-data reading is valid (from the plant; false: no air data, the law sees zero incidence)"))?;
    let nav_source = d.integer_var(
        d.real("ctl.nav_source", Causality::Parameter, Variability::Fixed)
            .start(NAV_SOURCE)
            .range(-1.0, 1.0)
            .describe("what the law flies on: −1 (default) = the sensed inputs (nav.roll/pitch/yaw from the guidance, imu.p/q/r, air.alpha/beta) at every step the guidance reports nav.active = 1, else the plant's truth; 1 = the sensed inputs always; 0 = the plant's truth (roll, pitch, yaw, p, q, r, alpha, beta). The flight condition and mass properties (dynamic_pressure, thrust, x_cg, x_cp, inertia_lateral) come from the plant either way"),
    )?;
    Ok(SensedInputs { nav_attitude, nav_active, imu_rates, air_angles, air_valid, nav_source })
}

/// `ctl.nav_source`'s default: the navigation where the guidance flies on it (issue #27).
pub const NAV_SOURCE: i32 = -1;

fn declare_outputs(d: &mut Declarations) -> Result<Outputs, DeclError> {
    let out = |d: &mut Declarations, n: &str, unit: &str, lim: f64, what: &str| {
        d.real_var(d.real(n, Causality::Output, Variability::Discrete).unit(unit).range(-lim, lim).describe(what))
    };
    let diag = |d: &mut Declarations, n: &str, unit: &str, what: &str| d.real_var(d.real(n, Causality::Output, Variability::Discrete).unit(unit).describe(what));
    let flag = |d: &mut Declarations, n: &str, what: &str| d.boolean_var(d.real(n, Causality::Output, Variability::Discrete).describe(what));
    Ok(Outputs {
        tvc: [
            out(d, "tvc_y", "rad", TVC_MAX, "TVC deflection command about body y (to the plant; eqs. 14–16)")?,
            out(d, "tvc_z", "rad", TVC_MAX, "TVC deflection command about body z (to the plant; eqs. 14–16)")?,
        ],
        fins: [
            out(d, "fin_1", "rad", FIN_MAX, "fin 1 deflection command (pitch pair; to the plant; eqs. 18–22)")?,
            out(d, "fin_2", "rad", FIN_MAX, "fin 2 deflection command (pitch pair; to the plant; eqs. 18–22)")?,
            out(d, "fin_3", "rad", FIN_MAX, "fin 3 deflection command (yaw pair; to the plant; eqs. 18–22)")?,
            out(d, "fin_4", "rad", FIN_MAX, "fin 4 deflection command (yaw pair; to the plant; eqs. 18–22)")?,
        ],
        rcs: [
            out(d, "rcs_y", "1", 1.0, "cold-gas thruster command about body y, −1..1 (to the plant; eqs. 23–24)")?,
            out(d, "rcs_z", "1", 1.0, "cold-gas thruster command about body z, −1..1 (to the plant; eqs. 23–24)")?,
        ],
        error: diag(d, "att.error", "rad", "pointing error: angle between the body axis and the reference axis")?,
        error_yz: [
            diag(d, "att.error_y", "rad", "pointing error, rotation about body y")?,
            diag(d, "att.error_z", "rad", "pointing error, rotation about body z")?,
        ],
        moment_cmd: [
            diag(d, "moment.cmd_y", "N.m", "moment commanded about body y")?,
            diag(d, "moment.cmd_z", "N.m", "moment commanded about body z")?,
        ],
        moment_alloc: [
            diag(d, "moment.alloc_y", "N.m", "moment the actuator commands give about body y (short of the command when saturated)")?,
            diag(d, "moment.alloc_z", "N.m", "moment the actuator commands give about body z")?,
        ],
        sat_tvc: flag(d, "sat.tvc", "a TVC command is at its ±6° limit")?,
        sat_fins: flag(d, "sat.fins", "a fin command is at its ±20° limit")?,
        sat_rcs: flag(d, "sat.rcs", "a cold-gas command is at ±1")?,
        bandwidth: diag(d, "law.bandwidth", "rad/s", "the scheduled closed-loop bandwidth ω")?,
    })
}

fn declare_parameters(d: &mut Declarations) -> Result<Parameters, DeclError> {
    let s = Settings::default();
    let real = |d: &mut Declarations, n: &str, start: f64, unit: &str, lo: f64, hi: f64, what: &str| d.real_var(d.parameter(n).start(start).unit(unit).range(lo, hi).describe(what));
    Ok(Parameters {
        bandwidth_max: real(d, "ctl.bandwidth_max", s.bandwidth_max, "rad/s", 0.01, 30.0, "largest scheduled bandwidth ω")?,
        bandwidth_min: real(d, "ctl.bandwidth_min", s.bandwidth_min, "rad/s", 0.01, 30.0, "smallest scheduled bandwidth ω")?,
        damping: real(d, "ctl.damping", s.damping, "1", 0.1, 3.0, "damping ratio ζ of the closed loop")?,
        linear_range: real(d, "ctl.linear_range", s.linear_range.to_degrees(), "deg", 0.1, 90.0, "pointing error at which the law asks for the whole authority (ω = √(a_max / e_lin)); the integral acts below it")?,
        integral_ratio: real(d, "ctl.integral_ratio", s.integral_ratio, "1", 0.0, 1.0, "integral corner ω_i as a fraction of ω (0: PD)")?,
        rate_max: real(d, "ctl.rate_max", s.rate_max.to_degrees(), "deg/s", 0.1, 180.0, "largest slew rate on top of the reference rate")?,
        aero_compensation: real(d, "ctl.aero_compensation", s.aero_compensation, "1", 0.0, 2.0, "factor on the compensation of the onboard-modelled aerodynamic moment (0: none)")?,
        delay_compensation: d.boolean_var(d.real("ctl.delay_compensation", Causality::Parameter, Variability::Fixed).start(s.delay_compensation).describe("act on the error predicted 1.5 communication steps ahead (the master's one-step exchange delay and the hold)"))?,
    })
}

/// The RlvControl FMU model.
pub struct RlvControl {
    vars: Vars,
    settings: Settings,
    controller: Controller,
    last: Option<law::Output>,
    configured: bool,
    /// The source flown at the last step (logged when it changes).
    flying_sensed: Option<bool>,
}

impl RlvControl {
    /// The default communication step [s] (the design table is computed for it).
    fn info_step() -> f64 {
        0.01
    }

    fn configure(&mut self, io: &Store) -> Result<(), String> {
        let p = &self.vars.parameters;
        let s = Settings {
            bandwidth_max: io.real(p.bandwidth_max),
            bandwidth_min: io.real(p.bandwidth_min),
            damping: io.real(p.damping),
            linear_range: io.real(p.linear_range).to_radians(),
            integral_ratio: io.real(p.integral_ratio),
            rate_max: io.real(p.rate_max).to_radians(),
            aero_compensation: io.real(p.aero_compensation),
            delay_compensation: io.boolean(p.delay_compensation),
            moment_observer: io.boolean(self.vars.moment_observer),
            incidence_protection: io.boolean(self.vars.incidence_protection),
        };
        if s.bandwidth_min > s.bandwidth_max {
            return Err(format!("ctl.bandwidth_min = {} rad/s must not exceed ctl.bandwidth_max = {} rad/s", s.bandwidth_min, s.bandwidth_max));
        }
        self.settings = s;
        self.configured = true;
        Ok(())
    }

    fn reference(&self, io: &Store) -> Reference {
        let g = &self.vars.guidance;
        let phase = io.integer(g.phase);
        Reference { roll: io.real(g.roll_cmd), pitch: io.real(g.pitch_cmd), yaw: io.real(g.yaw_cmd), slew: phase == 2 || phase == 4 }
    }

    /// Whether the law flies on the sensed inputs at this step (`ctl.nav_source`).
    fn sensed(&self, io: &Store) -> bool {
        let s = &self.vars.sensed;
        match io.integer(s.nav_source) {
            0 => false,
            1 => true,
            _ => io.integer(s.nav_active) == 1,
        }
    }

    /// The inputs the law reads, by name: the guidance's attitude references and the attitude,
    /// rates and incidence of the source flown (`sensed`), the plant's flight condition and mass
    /// properties. Without valid air data the sensed incidence is zero and not read.
    fn law_inputs(&self, io: &Store, sensed: bool) -> Vec<(&'static str, RealVar)> {
        let (p, g, s) = (&self.vars.plant, &self.vars.guidance, &self.vars.sensed);
        let mut v: Vec<(&'static str, RealVar)> = if sensed {
            let mut v = vec![("nav.roll", s.nav_attitude[0]), ("nav.pitch", s.nav_attitude[1]), ("nav.yaw", s.nav_attitude[2]), ("imu.p", s.imu_rates[0]), ("imu.q", s.imu_rates[1]), ("imu.r", s.imu_rates[2])];
            if io.boolean(s.air_valid) {
                v.extend([("air.alpha", s.air_angles[0]), ("air.beta", s.air_angles[1])]);
            }
            v
        } else {
            vec![("roll", p.roll), ("pitch", p.pitch), ("yaw", p.yaw), ("p", p.p), ("q", p.q), ("r", p.r), ("alpha", p.alpha), ("beta", p.beta)]
        };
        v.extend([
            ("dynamic_pressure", p.dynamic_pressure), ("thrust", p.thrust), ("x_cg", p.x_cg), ("x_cp", p.x_cp), ("inertia_lateral", p.inertia_lateral),
            ("roll_cmd", g.roll_cmd), ("pitch_cmd", g.pitch_cmd), ("yaw_cmd", g.yaw_cmd),
        ]);
        v
    }

    /// The measurements of the source flown, or the names of the inputs that are not finite or
    /// out of the law's domain (see [`INPUT_DOMAIN`]). `h`: the coming step, the age of a
    /// navigated attitude (computed by the guidance at the previous communication point).
    fn measurements(&self, io: &Store, sensed: bool, h: f64) -> Result<Measurements, String> {
        let p = &self.vars.plant;
        let named = self.law_inputs(io, sensed);
        let bad: Vec<&str> = named.iter().filter(|(_, v)| !io.real(*v).is_finite()).map(|(n, _)| *n).collect();
        if !bad.is_empty() {
            return Err(format!("non-finite inputs: {}", bad.join(", ")));
        }
        if !(io.real(p.inertia_lateral) > 0.0) {
            return Err(format!("inertia_lateral = {} kg m² must be positive", io.real(p.inertia_lateral)));
        }
        let beyond: Vec<String> = named
            .iter()
            .filter_map(|(n, v)| INPUT_DOMAIN.iter().find(|(d, _, _)| d == n).map(|&(_, bound, unit)| (*n, io.real(*v), bound, unit)))
            .filter(|&(_, x, bound, _)| x.abs() > bound)
            .map(|(n, x, bound, unit)| format!("{n} = {x:e} {unit} (|{n}| ≤ {bound:e})"))
            .collect();
        if !beyond.is_empty() {
            return Err(format!("inputs beyond the law's domain: {}", beyond.join(", ")));
        }
        let value = |name: &str| named.iter().find(|(n, _)| *n == name).map_or(0.0, |(_, v)| io.real(*v));
        let (att, rates, air, age) = if sensed {
            (["nav.roll", "nav.pitch", "nav.yaw"], ["imu.p", "imu.q", "imu.r"], ["air.alpha", "air.beta"], h)
        } else {
            (["roll", "pitch", "yaw"], ["p", "q", "r"], ["alpha", "beta"], 0.0)
        };
        Ok(Measurements {
            roll: value(att[0]),
            pitch: value(att[1]),
            yaw: value(att[2]),
            rates: Vector3::new(value(rates[0]), value(rates[1]), value(rates[2])),
            flight: FlightCondition { q: io.real(p.dynamic_pressure), thrust: io.real(p.thrust), x_cg: io.real(p.x_cg), alpha: value(air[0]), beta: value(air[1]) },
            j_lateral: io.real(p.inertia_lateral),
            x_cp: io.real(p.x_cp),
            attitude_age: age,
        })
    }

    fn landed(&self, io: &Store) -> bool {
        io.boolean(self.vars.plant.touchdown) || io.integer(self.vars.guidance.phase) == 7
    }

    fn write_outputs(&self, io: &mut Store) {
        let o = &self.vars.outputs;
        let out = self.last.unwrap_or(law::Output { allocation: Allocation::default(), error: Vector3::zeros(), moment: [0.0; 2], gains: law::Gains { omega: 0.0, a_max: 0.0 } });
        let c = &out.allocation.commands;
        for i in 0..2 {
            io.set_real(o.tvc[i], c.tvc[i]);
            io.set_real(o.rcs[i], c.rcs[i]);
            io.set_real(o.moment_cmd[i], out.moment[i]);
            io.set_real(o.moment_alloc[i], out.allocation.moment[i]);
        }
        for i in 0..4 {
            io.set_real(o.fins[i], c.fins[i]);
        }
        io.set_real(o.error, out.error.norm());
        io.set_real(o.error_yz[0], out.error.y);
        io.set_real(o.error_yz[1], out.error.z);
        io.set_boolean(o.sat_tvc, out.allocation.saturated_tvc);
        io.set_boolean(o.sat_fins, out.allocation.saturated_fins);
        io.set_boolean(o.sat_rcs, out.allocation.saturated_rcs);
        io.set_real(o.bandwidth, out.gains.omega);
    }
}

/// Whether a step's output and the controller's memory after it are what `load_state` accepts:
/// finite, the commands within the actuator limits (so every state the FMU returns restores).
fn usable(out: &law::Output, next: &Controller) -> bool {
    let c = &out.allocation.commands;
    let within = c.tvc.iter().all(|b| b.abs() <= TVC_MAX) && c.fins.iter().all(|b| b.abs() <= FIN_MAX) && c.rcs.iter().all(|b| b.abs() <= 1.0);
    let finite = out.moment.iter().chain(out.allocation.moment.iter()).chain(out.error.iter()).chain([out.gains.omega, out.gains.a_max].iter()).all(|x| x.is_finite());
    let memory = next.integral.iter().chain(next.previous_reference.iter().flatten()).all(|x| x.is_finite())
        && next.model.is_none_or(|r| r.axis.iter().chain(r.rate.iter()).all(|x| x.is_finite()))
        && next.observer.is_finite()
        && next.trim.is_valid();
    within && finite && memory
}

impl Model for RlvControl {
    type Vars = Vars;

    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "RlvControl",
            model_name: "RlvControl",
            description: "Attitude control and control allocation (TVC, fins, cold-gas thrusters) of a reusable launcher first stage: flies the RlvPlant's closed-attitude mode on RlvGuidance's attitude references",
            author: "RLV benchmark team",
            version: env!("CARGO_PKG_VERSION"),
            step_size: Self::info_step(),
            start_time: 0.0,
            stop_time: 450.0,
            can_handle_variable_communication_step_size: true,
            log_categories: &[("logControl", "Saturation onsets and ends, phase changes, bad inputs")],
            documentation: || {
                include_str!("../doc/control.html")
                    .replace("<!-- design table: written by fmu_control::attitude_control::design::design_table_html -->", &law::design::design_table_html(&Settings::default(), RlvControl::info_step()))
                    .replace("<!-- dispersed margins: written by fmu_control::attitude_control::design::dispersed_table_html -->", &law::design::dispersed_table_html(&Settings::default(), RlvControl::info_step()))
            },
        }
    }

    fn declare(d: &mut Declarations) -> Result<Vars, DeclError> {
        Ok(Vars {
            guidance: declare_guidance(d)?,
            plant: declare_plant(d)?,
            outputs: declare_outputs(d)?,
            parameters: declare_parameters(d)?,
            sensed: declare_sensed(d)?,
            moment_observer: d.boolean_var(d.real("ctl.moment_observer", Causality::Parameter, Variability::Fixed).start(Settings::default().moment_observer).describe("cancel the moment the onboard model misses, measured from the body's angular acceleration (a disturbance observer low-passed over 0.1 s, bounded by the actuators' authority): the stage's real aerodynamic stiffness, fin slope, inertia and misalignments, not the onboard model's; false: the law on the onboard model alone"))?,
            incidence_protection: d.boolean_var(d.real("ctl.incidence_protection", Causality::Parameter, Variability::Fixed).start(Settings::default().incidence_protection).describe("base first, turn the reference back towards the air's axis to the incidence whose trim takes half the actuators' authority, the trim measured in flight (the moment held per unit Q and sine of incidence, the onboard model plus the moment observer's estimate): a stage whose fins cannot hold the guidance's steering tilt is not flown past them; false: the guidance's reference as it is"))?,
        })
    }

    fn instantiate(_ctx: &InstanceContext, vars: &Vars, _log: &Logger) -> Result<Self, String> {
        Ok(RlvControl { vars: vars.clone(), settings: Settings::default(), controller: Controller::default(), last: None, configured: false, flying_sensed: None })
    }

    fn exit_initialization(&mut self, io: &mut Store, _experiment: &Experiment, _log: &Logger) -> Result<(), String> {
        self.configure(io)?;
        self.controller = Controller::default();
        self.last = None;
        // The reference model starts on the reference the first step sees: an importer may set
        // the inputs from the other FMUs' outputs during initialization, before those are
        // computed (libcosim did: a zero pitch reference at exit, the model starting horizontal).
        self.write_outputs(io);
        Ok(())
    }

    fn do_step(&mut self, io: &mut Store, t: f64, h: f64, log: &Logger) -> StepResult {
        if !self.configured {
            if let Err(e) = self.configure(io) {
                return StepResult::Error(format!("restored parameters are inconsistent: {e}"));
            }
        }
        if self.landed(io) {
            if self.last.is_some() {
                log.category("logControl", Status::Ok, &format!("t = {t:.2} s: landed, actuators to neutral"));
            }
            self.controller = Controller::default();
            self.last = None;
            self.write_outputs(io);
            return StepResult::Ok;
        }
        let sensed = self.sensed(io);
        if self.flying_sensed != Some(sensed) {
            log.category("logControl", Status::Ok, &if sensed {
                format!("t = {t:.2} s: flying on the sensed inputs (nav.roll/pitch/yaw from the guidance's navigation, imu.p/q/r, air.alpha/beta)")
            } else {
                format!("t = {t:.2} s: flying on the plant's truth inputs (roll, pitch, yaw, p, q, r, alpha, beta)")
            });
            self.flying_sensed = Some(sensed);
        }
        let m = match self.measurements(io, sensed, h) {
            Ok(m) => m,
            Err(e) => return StepResult::Discard { message: format!("t = {t}: {e}; commands held"), last_successful_time: t },
        };
        let before = self.last.map(|o| (o.allocation.saturated_tvc, o.allocation.saturated_fins, o.allocation.saturated_rcs));
        // The step runs on a copy of the controller's memory, kept only if its output is usable:
        // a discarded step leaves the outputs and the state as they were.
        let mut next = self.controller;
        let reference = self.reference(io);
        let out = next.step(&self.settings, &reference, &m, h);
        if !usable(&out, &next) {
            let inputs: Vec<String> = self.law_inputs(io, sensed).iter().map(|(n, v)| format!("{n} = {:e}", io.real(*v))).collect();
            return StepResult::Discard {
                message: format!("t = {t}: the control law produced a non-finite or out-of-range output from the inputs {}; commands held", inputs.join(", ")),
                last_successful_time: t,
            };
        }
        let now = (out.allocation.saturated_tvc, out.allocation.saturated_fins, out.allocation.saturated_rcs);
        if before.is_some_and(|b| b != now) {
            log.category("logControl", Status::Ok, &format!("t = {t:.2} s: saturated TVC {}, fins {}, cold gas {} (error {:.2}°)", now.0, now.1, now.2, out.error.norm().to_degrees()));
        }
        self.controller = next;
        self.last = Some(out);
        self.write_outputs(io);
        StepResult::Ok
    }

    fn save_state(&self, w: &mut StateWriter) {
        w.f64s(&self.controller.integral);
        w.bool(self.controller.previous_reference.is_some());
        w.f64s(&self.controller.previous_reference.unwrap_or([0.0; 3]));
        w.bool(self.controller.model.is_some());
        let model = self.controller.model.unwrap_or(law::reference_model::ReferenceModel { axis: [1.0, 0.0, 0.0], rate: [0.0; 3] });
        w.f64s(&model.axis);
        w.f64s(&model.rate);
        w.bool(self.last.is_some());
        if let Some(o) = &self.last {
            let a = &o.allocation;
            w.f64s(&[a.commands.tvc[0], a.commands.tvc[1], a.commands.fins[0], a.commands.fins[1], a.commands.fins[2], a.commands.fins[3], a.commands.rcs[0], a.commands.rcs[1]]);
            w.f64s(&[a.moment[0], a.moment[1], o.error.y, o.error.z, o.moment[0], o.moment[1], o.gains.omega, o.gains.a_max]);
            w.bool(a.saturated_tvc);
            w.bool(a.saturated_fins);
            w.bool(a.saturated_rcs);
        }
        let o = &self.controller.observer;
        w.f64s(&[o.rates[0], o.rates[1], o.aero[0], o.aero[1], o.applied[0][0], o.applied[0][1], o.applied[1][0], o.applied[1][1], o.estimate[0], o.estimate[1], o.steps as f64]);
        w.f64s(&self.controller.fins);
        w.f64s(&[self.controller.trim.per_q]);
    }

    fn load_state(&mut self, r: &mut StateReader) -> Result<(), StateError> {
        let integral = r.f64s_exact(2)?;
        let has_ref = r.bool()?;
        let reference = r.f64s_exact(3)?;
        let has_model = r.bool()?;
        let (model_axis, model_rate) = (r.f64s_exact(3)?, r.f64s_exact(3)?);
        if !model_axis.iter().chain(model_rate.iter()).all(|v| v.is_finite()) || (model_axis.iter().map(|v| v * v).sum::<f64>().sqrt() - 1.0).abs() > 1e-6 {
            return Err(StateError("the reference model in state is not finite or its axis not a unit vector".into()));
        }
        let last = if r.bool()? {
            let c = r.f64s_exact(8)?;
            let x = r.f64s_exact(8)?;
            let (st, sf, sr) = (r.bool()?, r.bool()?, r.bool()?);
            let within = c[..2].iter().all(|b| b.abs() <= TVC_MAX) && c[2..6].iter().all(|b| b.abs() <= FIN_MAX) && c[6..].iter().all(|b| b.abs() <= 1.0);
            if !within || !x.iter().all(|v| v.is_finite()) {
                return Err(StateError("actuator commands in state are out of range or not finite".into()));
            }
            let commands = crate::allocation::ActuatorCommands { tvc: [c[0], c[1]], fins: [c[2], c[3], c[4], c[5]], rcs: [c[6], c[7]] };
            Some(law::Output {
                allocation: Allocation { commands, moment: [x[0], x[1]], fin_positions: [0.0; 2], saturated_tvc: st, saturated_fins: sf, saturated_rcs: sr },
                error: Vector3::new(0.0, x[2], x[3]),
                moment: [x[4], x[5]],
                gains: law::Gains { omega: x[6], a_max: x[7] },
            })
        } else {
            None
        };
        if !integral.iter().chain(reference.iter()).all(|v| v.is_finite()) {
            return Err(StateError("non-finite controller state".into()));
        }
        if has_ref && (reference.iter().map(|v| v * v).sum::<f64>().sqrt() - 1.0).abs() > 1e-6 {
            return Err(StateError("the reference axis in state is not a unit vector".into()));
        }
        let o = r.f64s_exact(11)?;
        if !o.iter().all(|v| v.is_finite()) || ![0.0, 1.0, 2.0].contains(&o[10]) {
            return Err(StateError("the moment observer in state is not finite or its step count not 0, 1 or 2".into()));
        }
        let observer = MomentObserver { rates: [o[0], o[1]], aero: [o[2], o[3]], applied: [[o[4], o[5]], [o[6], o[7]]], estimate: [o[8], o[9]], steps: o[10] as u32 };
        let fins = r.f64s_exact(2)?;
        if !fins.iter().all(|b| b.abs() <= FIN_MAX) {
            return Err(StateError("the fin positions in state are beyond ±20° or not finite".into()));
        }
        let trim = law::trim_limit::TrimStiffness { per_q: r.f64s_exact(1)?[0] };
        if !trim.is_valid() {
            return Err(StateError("the trim stiffness in state is negative or not finite".into()));
        }
        let model = has_model.then(|| law::reference_model::ReferenceModel { axis: [model_axis[0], model_axis[1], model_axis[2]], rate: [model_rate[0], model_rate[1], model_rate[2]] });
        self.controller = Controller { integral: [integral[0], integral[1]], previous_reference: has_ref.then(|| [reference[0], reference[1], reference[2]]), model, observer, fins: [fins[0], fins[1]], trim };
        self.last = last.map(|mut o| {
            o.allocation.fin_positions = self.controller.fins;
            o
        });
        self.configured = false;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::adapter::{describe, start_store};

    fn instance() -> (RlvControl, Store, Logger) {
        let d = describe::<RlvControl>().unwrap();
        let io = start_store(&d);
        let log = Logger::silent(&[]);
        let ctx = InstanceContext { instance_name: "c".into(), resource_dir: None, visible: false };
        let mut m = RlvControl::instantiate(&ctx, &d.vars, &log).unwrap();
        let mut io = io;
        m.exit_initialization(&mut io, &Experiment { start_time: 0.0, stop_time: None }, &log).unwrap();
        (m, io, log)
    }

    /// At the start values (the vehicle on the pad, the reference its attitude) nothing moves.
    #[test]
    fn start_values_command_nothing() {
        let (mut m, mut io, log) = instance();
        assert_eq!(m.do_step(&mut io, 0.0, 0.01, &log), StepResult::Ok);
        let o = &m.vars.outputs;
        for v in o.tvc.iter().chain(o.fins.iter()).chain(o.rcs.iter()) {
            assert!(io.real(*v).abs() < 1e-9);
        }
    }

    /// A boostback-like condition, the reference 2° above the body in pitch (roll π): the nozzle
    /// deflects to give the moment about the body y axis that turns the axis towards it.
    #[test]
    fn a_pitch_error_deflects_the_nozzle_towards_the_reference() {
        let (mut m, mut io, log) = instance();
        let (p, g) = (m.vars.plant.clone(), m.vars.guidance.clone());
        for (v, x) in [(p.thrust, 600e3), (p.x_cg, 4.49), (p.inertia_lateral, 7.6e4), (p.pitch, 1.2), (p.dynamic_pressure, 0.0), (g.pitch_cmd, 1.2 + 2f64.to_radians())] {
            io.set_real(v, x);
        }
        assert_eq!(m.do_step(&mut io, 0.0, 0.01, &log), StepResult::Ok);
        let e = io.real(m.vars.outputs.error_yz[0]);
        let my = io.real(m.vars.outputs.moment_cmd[0]);
        // the moment about y has the sign of the error about y (the rotation that closes it)
        assert!(e.abs() > 1.9f64.to_radians() && my * e > 0.0, "error {e}, moment {my}");
        let beta = io.real(m.vars.outputs.tvc[0]);
        let got = crate::allocation::actuators::tvc_moment(600e3, 4.49, [beta, 0.0])[0];
        assert!((got - io.real(m.vars.outputs.moment_alloc[0])).abs() < 1e-6 * got.abs().max(1.0) && got * my > 0.0);
    }

    #[test]
    fn landed_sets_every_actuator_neutral() {
        let (mut m, mut io, log) = instance();
        let (p, g) = (m.vars.plant.clone(), m.vars.guidance.clone());
        io.set_real(p.thrust, 600e3);
        io.set_real(g.pitch_cmd, 1.0);
        assert_eq!(m.do_step(&mut io, 0.0, 0.01, &log), StepResult::Ok);
        assert!(io.real(m.vars.outputs.tvc[0]).abs() > 0.0);
        io.set_integer(g.phase, 7);
        assert_eq!(m.do_step(&mut io, 0.01, 0.01, &log), StepResult::Ok);
        assert_eq!(io.real(m.vars.outputs.tvc[0]), 0.0);
        assert_eq!(m.controller, Controller::default());
    }

    #[test]
    fn an_impossible_inertia_discards_the_step_and_says_why() {
        let (mut m, mut io, log) = instance();
        io.set_real(m.vars.plant.inertia_lateral, -1.0);
        match m.do_step(&mut io, 0.0, 0.01, &log) {
            StepResult::Discard { message, .. } => assert!(message.contains("inertia_lateral"), "{message}"),
            other => panic!("{other:?}"),
        }
    }

    fn saved(m: &RlvControl) -> Vec<u8> {
        let mut w = StateWriter::new();
        m.save_state(&mut w);
        w.into_payload()
    }

    #[test]
    fn state_round_trips_and_bad_states_are_refused() {
        let (mut m, mut io, log) = instance();
        io.set_real(m.vars.plant.thrust, 600e3);
        io.set_real(m.vars.guidance.pitch_cmd, 1.0);
        for k in 0..50 {
            assert_eq!(m.do_step(&mut io, k as f64 * 0.01, 0.01, &log), StepResult::Ok);
        }
        let blob = saved(&m);
        let (mut other, _, _) = instance();
        other.load_state(&mut StateReader::new(&blob)).unwrap();
        assert_eq!(other.controller, m.controller);
        assert_eq!(saved(&other), blob);
        // a reference axis that is not a unit vector, an integral that is not finite
        let mut bad = RlvControl { controller: Controller { previous_reference: Some([2.0, 0.0, 0.0]), ..m.controller }, last: m.last, ..instance().0 };
        assert!(other.load_state(&mut StateReader::new(&saved(&bad))).is_err());
        bad.controller = Controller { integral: [f64::NAN, 0.0], ..m.controller };
        assert!(other.load_state(&mut StateReader::new(&saved(&bad))).is_err());
        // an actuator command beyond its limit
        let mut out = m.last.unwrap();
        out.allocation.commands.tvc[0] = 0.2;
        bad = RlvControl { controller: m.controller, last: Some(out), ..instance().0 };
        assert!(other.load_state(&mut StateReader::new(&saved(&bad))).is_err());
        assert!(other.load_state(&mut StateReader::new(&blob[..blob.len() - 3])).is_err());
    }
}
