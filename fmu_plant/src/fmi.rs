//! The FMI glue of RlvPlant: every input, output and parameter of DESIGN.md §4, declared once.
//! The model is [`crate::vehicle_model::Plant`]; this file only maps values.

use crate::aerodynamics::tables::AeroData;
use crate::environment::earth::{Geodetic, PadFrame};
use crate::environment::gravity::SphericalHarmonics;
use crate::dispersions::Dispersions;
use crate::environment::wind::{MEAN_WIND_HEADING_DEG, MeanWind, Turbulence, WindField};
use crate::propulsion::actuators::SecondOrder;
use crate::scenario as sc;
use crate::sensor_variables::{self, SensorVars};
use crate::sensors::Sensors;
use crate::vehicle_model::{ActuatorCommands, AttitudeMode, Commands, DelayLine, Gravity, Initial, Observation, Plant, PlantConfig};
use model_description::adapter::ffi::Status;
use model_description::*;
use nalgebra::Vector3;


/// Inputs from the guidance (DESIGN.md §4).
#[derive(Clone)]
pub struct Inputs {
    pub thrust_cmd: RealVar,
    pub roll_cmd: RealVar,
    pub pitch_cmd: RealVar,
    pub yaw_cmd: RealVar,
    pub separation_cmd: BooleanVar,
    pub tvc_y: RealVar,
    pub tvc_z: RealVar,
    pub fins: [RealVar; 4],
    pub rcs_y: RealVar,
    pub rcs_z: RealVar,
}

/// Position and Earth-relative velocity in one pad frame (eq. 2).
#[derive(Clone)]
pub struct PadState {
    pub x: RealVar,
    pub y: RealVar,
    pub z: RealVar,
    pub vx: RealVar,
    pub vy: RealVar,
    pub vz: RealVar,
}

#[derive(Clone)]
pub struct Outputs {
    pub rp: PadState,
    pub lp: PadState,
    pub altitude: RealVar,
    pub latitude: RealVar,
    pub longitude: RealVar,
    pub mass: RealVar,
    pub propellant_mass: RealVar,
    pub thrust: RealVar,
    pub roll: RealVar,
    pub pitch: RealVar,
    pub yaw: RealVar,
    pub p: RealVar,
    pub q: RealVar,
    pub r: RealVar,
    pub mach: RealVar,
    pub dynamic_pressure: RealVar,
    pub heat_flux: RealVar,
    pub alpha: RealVar,
    pub beta: RealVar,
    pub alpha_eff: RealVar,
    pub x_cg: RealVar,
    pub x_cp: RealVar,
    pub inertia_axial: RealVar,
    pub inertia_lateral: RealVar,
    pub aero_moment: RealVar,
    pub touchdown: BooleanVar,
}

/// A pad's geodetic position and frame azimuth (deg / m in the interface, DESIGN.md §4).
#[derive(Clone)]
pub struct Pad {
    pub lat: RealVar,
    pub lon: RealVar,
    pub alt: RealVar,
    pub azimuth: RealVar,
}

#[derive(Clone)]
pub struct Parameters {
    pub mission: IntegerVar,
    pub lp: Pad,
    pub rp: Pad,
    pub h_s: RealVar,
    pub t_f: RealVar,
    pub attitude_mode: IntegerVar,
    pub engine_thrust_max: RealVar,
    pub engine_thrust_min: RealVar,
    pub engine_isp: RealVar,
    pub gravity_model: IntegerVar,
    pub wind_model: IntegerVar,
    pub wind_turbulence: IntegerVar,
    pub wind_seed: IntegerVar,
    pub sim_dt: RealVar,
    pub init_mode: IntegerVar,
    pub init_rp: PadState,
    pub init_roll: RealVar,
    pub init_pitch: RealVar,
    pub init_yaw: RealVar,
    pub init_propellant_mass: RealVar,
    pub init_separated: BooleanVar,
    pub disp: DispersionParameters,
}

/// The plant truth of dispersion campaigns (DESIGN.md §4; crate::dispersions), declared after
/// every other variable so no value reference moved when they came.
#[derive(Clone)]
pub struct DispersionParameters {
    pub thrust: RealVar,
    pub dry_mass: RealVar,
    pub ca: RealVar,
    pub cn: RealVar,
    pub x_cp: RealVar,
    pub fin: RealVar,
    pub density: RealVar,
    pub tvc_y: RealVar,
    pub tvc_z: RealVar,
    pub wind_scale: RealVar,
    pub wind_direction: RealVar,
}

#[derive(Clone)]
pub struct Vars {
    pub inputs: Inputs,
    pub outputs: Outputs,
    pub parameters: Parameters,
    pub sensors: SensorOutputs,
    /// The sensors block's parameters and outputs (issue #27, crate::sensor_variables).
    pub sensing: SensorVars,
    /// What only the closed-attitude loop feels (issue #28): declared last, so no value
    /// reference moved when they came.
    pub rigid_body: RigidBodyDispersionParameters,
    /// `init.p`, `init.q`, `init.r`: the body rates at the start (init.mode = 1, closed attitude).
    pub init_rates: [RealVar; 3],
}

/// The plant truth of the 6-DoF loop's dispersions (crate::dispersions): inertia, CG offset,
/// fin misalignment, actuator rate limits and delay.
#[derive(Clone)]
pub struct RigidBodyDispersionParameters {
    pub inertia: RealVar,
    pub x_cg: RealVar,
    pub cg_y: RealVar,
    pub cg_z: RealVar,
    pub fins: [RealVar; 4],
    pub tvc_rate: RealVar,
    pub fin_rate: RealVar,
    pub actuator_delay: RealVar,
}

/// `init.p`, `init.q`, `init.r` [rad/s]: the body rates relative to the Earth at the start of an
/// init.mode = 1 run in closed attitude (a tumble or a slew the run starts in); declared last.
fn declare_init_rates(d: &mut Declarations) -> Result<[RealVar; 3], DeclError> {
    let rate = |d: &mut Declarations, name: &str, axis: &str| {
        d.real_var(d.parameter(name).start(0.0).unit("rad/s").range(-1.0, 1.0).describe(&format!("body rate about body {axis} at the start, relative to the Earth (init.mode = 1, closed attitude; perfect attitude follows the commands)")))
    };
    Ok([rate(d, "init.p", "x")?, rate(d, "init.q", "y")?, rate(d, "init.r", "z")?])
}

/// The `disp.*` parameters of [`RigidBodyDispersionParameters`]: start values the nominal
/// vehicle, ranges generous bounds many σ beyond issue #28's table (assumed, as for the others).
fn declare_rigid_body_dispersions(d: &mut Declarations) -> Result<RigidBodyDispersionParameters, DeclError> {
    let n = Dispersions::NOMINAL;
    let mut p = |name: &str, start: f64, unit: &str, lo: f64, hi: f64, what: &str| truth_parameter(d, name, start, unit, (lo, hi), what);
    let fin = 3.0f64.to_radians();
    Ok(RigidBodyDispersionParameters {
        inertia: p("disp.inertia", n.inertia, "1", 0.5, 2.0, "factor on both moments of inertia about the CG (after eqs. 28–30)")?,
        x_cg: p("disp.x_cg", n.cg[0], "m", -1.0, 1.0, "offset of the CG along the body axis from the mass model's (eq. 27); inertias follow disp.inertia")?,
        cg_y: p("disp.cg_y", n.cg[1], "m", -0.2, 0.2, "lateral offset of the CG along body y: every force on the axis (thrust, aerodynamics, fins, cold gas) gets its lever arm")?,
        cg_z: p("disp.cg_z", n.cg[2], "m", -0.2, 0.2, "lateral offset of the CG along body z: every force on the axis (thrust, aerodynamics, fins, cold gas) gets its lever arm")?,
        fins: [
            p("disp.fin_1", n.fins[0], "rad", -fin, fin, "misalignment of fin 1, added to its deflection (eq. 19; closed attitude)")?,
            p("disp.fin_2", n.fins[1], "rad", -fin, fin, "misalignment of fin 2, added to its deflection (eq. 19; closed attitude)")?,
            p("disp.fin_3", n.fins[2], "rad", -fin, fin, "misalignment of fin 3, added to its deflection (eq. 20; closed attitude)")?,
            p("disp.fin_4", n.fins[3], "rad", -fin, fin, "misalignment of fin 4, added to its deflection (eq. 20; closed attitude)")?,
        ],
        tvc_rate: p("disp.tvc_rate", n.tvc_rate, "1", 0.1, 2.0, "factor on the TVC rate limit (20 deg/s, spec/plant.md §4)")?,
        fin_rate: p("disp.fin_rate", n.fin_rate, "1", 0.1, 2.0, "factor on the fin rate limit (40 deg/s, spec/plant.md §4)")?,
        actuator_delay: p("disp.actuator_delay", n.actuator_delay, "s", 0.0, 0.2, "transport delay of the TVC, fin and cold-gas commands (closed attitude)")?,
    })
}

/// Inertial sensing for the guidance's disturbance estimate (issue #12), declared after every
/// other variable so no earlier value reference moved when they came.
#[derive(Clone)]
pub struct SensorOutputs {
    /// Specific force in RP axes (`rp.fx`, `rp.fy`, `rp.fz`).
    pub specific_force: [RealVar; 3],
}

fn declare_sensors(d: &mut Declarations) -> Result<SensorOutputs, DeclError> {
    let mut f = |axis: &str| {
        d.real_var(d.output(&format!("rp.f{axis}")).unit("m/s2").describe(&format!(
            "specific force along the recovery-pad frame {axis} axis: thrust and aerodynamic force over mass, the non-gravitational acceleration an accelerometer senses (0 after touchdown)"
        )))
    };
    Ok(SensorOutputs { specific_force: [f("x")?, f("y")?, f("z")?] })
}

fn pad_state_outputs(d: &mut Declarations, pad: &str, frame: &str) -> Result<PadState, DeclError> {
    let mut out = |n: &str, unit: &str, what: &str| {
        d.real_var(d.output(&format!("{pad}.{n}")).unit(unit).describe(&format!("{what} in the {frame} frame (eq. 2)")))
    };
    Ok(PadState {
        x: out("x", "m", "position x")?,
        y: out("y", "m", "position y")?,
        z: out("z", "m", "position z (up)")?,
        vx: out("vx", "m/s", "Earth-relative velocity x")?,
        vy: out("vy", "m/s", "Earth-relative velocity y")?,
        vz: out("vz", "m/s", "Earth-relative velocity z (up)")?,
    })
}

/// The pad parameters, shared by name with RlvGuidance (build_fmu checks they agree).
fn pad_parameters(d: &mut Declarations, pad: &str, what: &str) -> Result<Pad, DeclError> {
    Ok(Pad {
        lat: d.real_var(d.parameter(&format!("{pad}.lat")).start(sc::LP_LAT_DEG).unit("deg").range(-90.0, 90.0).describe(&format!("{what}: geodetic latitude (WGS84)")))?,
        lon: d.real_var(d.parameter(&format!("{pad}.lon")).start(sc::LP_LON_DEG).unit("deg").range(-180.0, 360.0).describe(&format!("{what}: longitude")))?,
        alt: d.real_var(d.parameter(&format!("{pad}.alt")).start(sc::LP_ALT_M).unit("m").range(-500.0, 10_000.0).describe(&format!("{what}: altitude above the ellipsoid")))?,
        azimuth: d.real_var(d.parameter(&format!("{pad}.azimuth")).start(sc::LP_AZIMUTH_DEG).unit("deg").range(-360.0, 360.0).describe(&format!("{what}: azimuth of the frame x axis, from North towards East")))?,
    })
}

fn declare_inputs(d: &mut Declarations) -> Result<Inputs, DeclError> {
    let deg = std::f64::consts::PI / 180.0;
    let fin = |d: &mut Declarations, i: usize| {
        d.real_var(d.input(&format!("fin_{i}")).start(0.0).unit("rad").range(-20.0 * deg, 20.0 * deg).describe(&format!("fin {i} deflection (closed attitude mode; eqs. 18–22)")))
    };
    Ok(Inputs {
        thrust_cmd: d.real_var(d.input("thrust_cmd").start(0.0).unit("N").range(0.0, sc::ENGINE_THRUST_MAX_N).describe("commanded thrust magnitude T_ref"))?,
        roll_cmd: d.real_var(d.input("roll_cmd").start(sc::ROLL_ASCENT_RAD).unit("rad").describe("roll reference φ relative to the LP frame (eq. 3)"))?,
        pitch_cmd: d.real_var(d.input("pitch_cmd").start(sc::PITCH_PAD_RAD).unit("rad").describe("pitch reference θ, elevation of the body axis above the LP horizon (eq. 3)"))?,
        yaw_cmd: d.real_var(d.input("yaw_cmd").start(0.0).unit("rad").describe("yaw reference ψ, out of the pitch plane (eq. 3)"))?,
        separation_cmd: d.boolean_var(d.real("separation_cmd", Causality::Input, Variability::Discrete).start(false).describe("true: upper stages released (payload mass and aero dropped)"))?,
        tvc_y: d.real_var(d.input("tvc_y").start(0.0).unit("rad").range(-6.0 * deg, 6.0 * deg).describe("TVC deflection about body y (closed attitude mode; eqs. 14–16)"))?,
        tvc_z: d.real_var(d.input("tvc_z").start(0.0).unit("rad").range(-6.0 * deg, 6.0 * deg).describe("TVC deflection about body z (closed attitude mode; eqs. 14–16)"))?,
        fins: [fin(d, 1)?, fin(d, 2)?, fin(d, 3)?, fin(d, 4)?],
        rcs_y: d.real_var(d.input("rcs_y").start(0.0).unit("1").range(-1.0, 1.0).describe("cold-gas thruster command about body y, −1..1 (eqs. 23–24)"))?,
        rcs_z: d.real_var(d.input("rcs_z").start(0.0).unit("1").range(-1.0, 1.0).describe("cold-gas thruster command about body z, −1..1 (eqs. 23–24)"))?,
    })
}

fn declare_outputs(d: &mut Declarations) -> Result<Outputs, DeclError> {
    let rp = pad_state_outputs(d, "rp", "recovery-pad")?;
    let lp = pad_state_outputs(d, "lp", "launch-pad")?;
    let mut out = |n: &str, unit: &str, what: &str| d.real_var(d.output(n).unit(unit).describe(what));
    Ok(Outputs {
        rp,
        lp,
        altitude: out("altitude", "m", "geodetic altitude (WGS84)")?,
        latitude: out("latitude", "rad", "geodetic latitude")?,
        longitude: out("longitude", "rad", "longitude")?,
        mass: out("mass", "kg", "total mass (eqs. 25–26)")?,
        propellant_mass: out("propellant_mass", "kg", "propellant left")?,
        thrust: out("thrust", "N", "thrust delivered by the engine (after limits)")?,
        roll: out("roll", "rad", "roll φ relative to LP (eq. 3)")?,
        pitch: out("pitch", "rad", "pitch θ relative to LP (eq. 3)")?,
        yaw: out("yaw", "rad", "yaw ψ relative to LP (eq. 3)")?,
        p: out("p", "rad/s", "body roll rate")?,
        q: out("q", "rad/s", "body pitch rate")?,
        r: out("r", "rad/s", "body yaw rate")?,
        mach: out("mach", "1", "Mach number")?,
        dynamic_pressure: out("dynamic_pressure", "Pa", "dynamic pressure Q (eq. 6)")?,
        heat_flux: out("heat_flux", "W/m2", "Sutton–Graves stagnation heat flux (eq. 13)")?,
        alpha: out("alpha", "rad", "angle of attack α (eq. 8)")?,
        beta: out("beta", "rad", "sideslip β (eq. 8)")?,
        alpha_eff: out("alpha_eff", "rad", "total angle of attack α_eff")?,
        x_cg: out("x_cg", "m", "CG position from the stage base (eq. 27)")?,
        x_cp: out("x_cp", "m", "CP position from the stage base")?,
        inertia_axial: out("inertia_axial", "kg.m2", "axial moment of inertia J_A (eq. 28)")?,
        inertia_lateral: out("inertia_lateral", "kg.m2", "lateral moment of inertia J_N (eqs. 29–30)")?,
        aero_moment: out("aero_moment", "N.m", "magnitude of the aerodynamic moment about the CG (eq. 12)")?,
        touchdown: d.boolean_var(d.real("touchdown", Causality::Output, Variability::Discrete).describe("ground contact; the state freezes"))?,
    })
}

fn declare_parameters(d: &mut Declarations) -> Result<Parameters, DeclError> {
    let int = |d: &mut Declarations, n: &str, start: i32, lo: f64, hi: f64, what: &str| {
        d.integer_var(d.real(n, Causality::Parameter, Variability::Fixed).start(start).range(lo, hi).describe(what))
    };
    let init_state = |d: &mut Declarations| -> Result<PadState, DeclError> {
        let mut p = |n: &str, unit: &str, what: &str| d.add_parameter(&format!("init.rp.{n}"), 0.0, unit, &format!("initial {what} in the RP frame, Earth-relative (init.mode = 1)"));
        Ok(PadState {
            x: p("x", "m", "position x")?,
            y: p("y", "m", "position y")?,
            z: p("z", "m", "position z")?,
            vx: p("vx", "m/s", "velocity x")?,
            vy: p("vy", "m/s", "velocity y")?,
            vz: p("vz", "m/s", "velocity z")?,
        })
    };
    Ok(Parameters {
        mission: int(d, "mission", 0, 0.0, 1.0, "0 = return to launch site (RTLS), 1 = downrange landing (DRL)")?,
        lp: pad_parameters(d, "lp", "launch pad")?,
        rp: pad_parameters(d, "rp", "recovery pad (RTLS default: the launch pad)")?,
        h_s: d.real_var(d.parameter("h_s").start(sc::H_S_M).unit("m").range(1_000.0, 80_000.0).describe("altitude where recovery guidance starts"))?,
        t_f: d.real_var(d.parameter("t_f").start(sc::T_F_S).unit("s").range(0.0, 2_000.0).describe("planned touchdown time"))?,
        attitude_mode: int(d, "attitude_mode", 0, 0.0, 1.0, "0 = perfect attitude (follows roll/pitch/yaw_cmd; the paper's results), 1 = closed (rotational dynamics driven by TVC, fins, RCS)")?,
        engine_thrust_max: d.real_var(d.parameter("engine.thrust_max").start(sc::ENGINE_THRUST_MAX_N).unit("N").range(1.0, 1e8).describe("engine maximum thrust"))?,
        engine_thrust_min: d.real_var(d.parameter("engine.thrust_min").start(sc::ENGINE_THRUST_MIN_N).unit("N").range(0.0, 1e8).describe("engine minimum thrust when lit (0: ideal deep throttle)"))?,
        engine_isp: d.real_var(d.parameter("engine.isp").start(sc::ENGINE_ISP_S).unit("s").range(1.0, 1000.0).describe("specific impulse (eq. 17)"))?,
        gravity_model: int(d, "gravity.model", 0, 0.0, 1.0, "0 = zonal J2–J4, 1 = EGM96 spherical harmonics to degree 12 (eq. 4)")?,
        wind_model: int(d, "wind.model", 0, 0.0, 2.0, "mean wind: 0 none, 1 NASA check-case-8 linear shear, 2 Kourou design profile")?,
        wind_turbulence: int(d, "wind.turbulence", 0, 0.0, 3.0, "Dryden turbulence: 0 none, 1 light, 2 moderate, 3 severe")?,
        wind_seed: int(d, "wind.seed", 1, 0.0, 2_147_483_647.0, "seed of the reproducible turbulence generator")?,
        sim_dt: d.real_var(d.parameter("sim.dt").start(sc::SIM_DT_S).unit("s").range(1e-5, 0.1).describe("fixed RK4 integrator step (communication steps are split into steps of at most this); in closed attitude (attitude_mode 1) at most 0.002 s whatever is set, spec/plant.md §7's 500 Hz with the actuator dynamics"))?,
        init_mode: int(d, "init.mode", 0, 0.0, 1.0, "0 = on the launch pad at the start time, 1 = the state given by init.*")?,
        init_rp: init_state(d)?,
        init_roll: d.add_parameter("init.roll", sc::ROLL_ASCENT_RAD, "rad", "initial roll relative to LP (init.mode = 1)")?,
        init_pitch: d.add_parameter("init.pitch", sc::PITCH_PAD_RAD, "rad", "initial pitch relative to LP (init.mode = 1)")?,
        init_yaw: d.add_parameter("init.yaw", 0.0, "rad", "initial yaw relative to LP (init.mode = 1)")?,
        init_propellant_mass: d.real_var(d.parameter("init.propellant_mass").start(sc::PROPELLANT_MASS_0_KG).unit("kg").range(0.0, sc::PROPELLANT_MASS_0_KG).describe("initial propellant (init.mode = 1)"))?,
        init_separated: d.boolean_var(d.real("init.separated", Causality::Parameter, Variability::Fixed).start(false).describe("upper stages already released (init.mode = 1)"))?,
        disp: declare_dispersions(d)?,
    })
}

/// One parameter of the plant's truth for dispersion campaigns, described as such.
fn truth_parameter(d: &mut Declarations, name: &str, start: f64, unit: &str, (lo, hi): (f64, f64), what: &str) -> Result<RealVar, DeclError> {
    d.real_var(d.parameter(name).start(start).unit(unit).range(lo, hi).describe(&format!("{what} (plant truth for dispersion campaigns; the guidance and the controller never see it)")))
}

/// The `disp.*`, `wind.scale` and `wind.direction` parameters: start values the nominal vehicle
/// ([`Dispersions::NOMINAL`], [`MEAN_WIND_HEADING_DEG`]); ranges generous bounds, many σ beyond
/// spec/plant.md §11 (assumed: wide enough for any study, narrow enough to refuse a typo).
fn declare_dispersions(d: &mut Declarations) -> Result<DispersionParameters, DeclError> {
    let n = Dispersions::NOMINAL;
    let mut p = |name: &str, start: f64, unit: &str, lo: f64, hi: f64, what: &str| truth_parameter(d, name, start, unit, (lo, hi), what);
    let tvc = 3.0f64.to_radians();
    Ok(DispersionParameters {
        thrust: p("disp.thrust", n.thrust, "1", 0.5, 1.5, "factor on the delivered thrust magnitude (mass flow follows at the same Isp, eq. 17)")?,
        dry_mass: p("disp.dry_mass", n.dry_mass, "kg", -1_000.0, 1_000.0, "offset of the dry stage mass (CG height kept, inertias scaled with the mass; eqs. 25–30 follow)")?,
        ca: p("disp.ca", n.ca, "1", 0.0, 3.0, "factor on the axial-force coefficient CA, every configuration")?,
        cn: p("disp.cn", n.cn, "1", 0.0, 3.0, "factor on the normal-force coefficient CN, every configuration")?,
        x_cp: p("disp.x_cp", n.x_cp, "m", -3.0, 3.0, "offset of the centre of pressure x_CP")?,
        fin: p("disp.fin", n.fin, "1", 0.0, 3.0, "factor on the fin normal-force slope C̄_fin (eqs. 18–22)")?,
        density: p("disp.density", n.density, "1", 0.5, 2.0, "factor on the US76 density (temperature and speed of sound unchanged)")?,
        tvc_y: p("disp.tvc_y", n.tvc[0], "rad", -tvc, tvc, "TVC misalignment about body y, added to the nozzle deflection (eqs. 14–16)")?,
        tvc_z: p("disp.tvc_z", n.tvc[1], "rad", -tvc, tvc, "TVC misalignment about body z, added to the nozzle deflection (eqs. 14–16)")?,
        wind_scale: p("wind.scale", 1.0, "1", 0.0, 5.0, "factor on the mean wind profile of wind.model (turbulence unchanged)")?,
        wind_direction: p("wind.direction", MEAN_WIND_HEADING_DEG, "deg", -360.0, 720.0, "heading the mean wind blows towards, from North towards East (270: the profiles as published, towards the West)")?,
    })
}

/// The RlvPlant FMU model: the FMI adapter's view of [`Plant`].
pub struct RlvPlant {
    vars: Vars,
    aero: AeroData,
    egm96: SphericalHarmonics,
    /// Built from the parameters at exit_initialization (rebuilt after an FMU-state restore).
    cfg: Option<PlantConfig>,
    plant: Option<Plant>,
    /// The sensors with their per-run errors (drawn at exit_initialization).
    sensors: Option<Sensors>,
    thrust_warned: bool,
}

const EGM96_FILE: &str = "egm96_degree12.gfc";

fn pad(io: &Store, p: &Pad) -> Result<(PadFrame, f64, f64), String> {
    let site = Geodetic { lat: io.real(p.lat).to_radians(), lon: io.real(p.lon).to_radians(), alt: io.real(p.alt) };
    Ok((PadFrame::new(site, io.real(p.azimuth).to_radians()), io.real(p.azimuth).to_radians(), site.alt))
}

impl RlvPlant {
    fn config(&self, io: &Store) -> Result<PlantConfig, String> {
        let p = &self.vars.parameters;
        let rb = &self.vars.rigid_body;
        let (lp, lp_az, lp_alt) = pad(io, &p.lp)?;
        let (rp, _, rp_alt) = pad(io, &p.rp)?;
        let (t_min, t_max) = (io.real(p.engine_thrust_min), io.real(p.engine_thrust_max));
        if t_min > t_max {
            return Err(format!("engine.thrust_min = {t_min} N exceeds engine.thrust_max = {t_max} N"));
        }
        let mean = match io.integer(p.wind_model) {
            1 => MeanWind::CheckCase8Shear,
            2 => MeanWind::KourouDesign,
            _ => MeanWind::None,
        };
        let turbulence = match io.integer(p.wind_turbulence) {
            1 => Turbulence::Light,
            2 => Turbulence::Moderate,
            3 => Turbulence::Severe,
            _ => Turbulence::None,
        };
        let attitude_mode = if io.integer(p.attitude_mode) == 1 { AttitudeMode::Closed } else { AttitudeMode::Perfect };
        Ok(PlantConfig {
            attitude_mode,
            thrust_max: t_max,
            thrust_min: t_min,
            isp: io.real(p.engine_isp),
            gravity: if io.integer(p.gravity_model) == 1 { Gravity::Harmonics(self.egm96.clone()) } else { Gravity::ZonalJ2J4 },
            wind: WindField::new(mean, turbulence, io.integer(p.wind_seed) as u64).with_mean_scaled_towards(io.real(p.disp.wind_scale), io.real(p.disp.wind_direction)),
            dt: if attitude_mode == AttitudeMode::Closed { io.real(p.sim_dt).min(sc::SIM_DT_CLOSED_MAX_S) } else { io.real(p.sim_dt) },
            lp,
            rp,
            lp_azimuth: lp_az,
            ground_alt: rp_alt,
            lp_alt,
            dispersions: Dispersions {
                thrust: io.real(p.disp.thrust),
                dry_mass: io.real(p.disp.dry_mass),
                ca: io.real(p.disp.ca),
                cn: io.real(p.disp.cn),
                x_cp: io.real(p.disp.x_cp),
                fin: io.real(p.disp.fin),
                density: io.real(p.disp.density),
                tvc: [io.real(p.disp.tvc_y), io.real(p.disp.tvc_z)],
                inertia: io.real(rb.inertia),
                cg: [io.real(rb.x_cg), io.real(rb.cg_y), io.real(rb.cg_z)],
                fins: [io.real(rb.fins[0]), io.real(rb.fins[1]), io.real(rb.fins[2]), io.real(rb.fins[3])],
                tvc_rate: io.real(rb.tvc_rate),
                fin_rate: io.real(rb.fin_rate),
                actuator_delay: io.real(rb.actuator_delay),
            },
        })
    }

    fn commands(&self, io: &Store) -> Commands {
        let i = &self.vars.inputs;
        Commands {
            thrust: io.real(i.thrust_cmd),
            roll: io.real(i.roll_cmd),
            pitch: io.real(i.pitch_cmd),
            yaw: io.real(i.yaw_cmd),
            separation: io.boolean(i.separation_cmd),
            tvc: [io.real(i.tvc_y), io.real(i.tvc_z)],
            fins: [io.real(i.fins[0]), io.real(i.fins[1]), io.real(i.fins[2]), io.real(i.fins[3])],
            rcs: [io.real(i.rcs_y), io.real(i.rcs_z)],
        }
    }

    fn write_outputs(&self, io: &mut Store, o: &Observation) {
        let out = &self.vars.outputs;
        for (pad, r, v) in [(&out.rp, o.r_rp, o.v_rp), (&out.lp, o.r_lp, o.v_lp)] {
            for (h, x) in [(pad.x, r.x), (pad.y, r.y), (pad.z, r.z), (pad.vx, v.x), (pad.vy, v.y), (pad.vz, v.z)] {
                io.set_real(h, x);
            }
        }
        let a = &o.aero;
        for (h, x) in [
            (out.altitude, o.geodetic.alt),
            (out.latitude, o.geodetic.lat),
            (out.longitude, o.geodetic.lon),
            (out.mass, o.mass.mass),
            (out.propellant_mass, o.propellant),
            (out.thrust, o.thrust),
            (out.roll, o.roll),
            (out.pitch, o.pitch),
            (out.yaw, o.yaw),
            (out.p, o.rates.x),
            (out.q, o.rates.y),
            (out.r, o.rates.z),
            (out.mach, a.mach),
            (out.dynamic_pressure, a.q),
            (out.heat_flux, a.heat_flux),
            (out.alpha, a.alpha),
            (out.beta, a.beta),
            (out.alpha_eff, a.alpha_eff),
            (out.x_cg, o.mass.x_cg),
            (out.x_cp, a.coeffs.x_cp),
            (out.inertia_axial, o.mass.j_axial),
            (out.inertia_lateral, o.mass.j_lateral),
            (out.aero_moment, a.moment_b.norm()),
        ] {
            io.set_real(h, x);
        }
        io.set_boolean(out.touchdown, o.touchdown);
        for (h, x) in self.vars.sensors.specific_force.iter().zip(o.specific_force_rp.iter()) {
            io.set_real(*h, *x);
        }
    }
}

impl Model for RlvPlant {
    type Vars = Vars;

    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "RlvPlant",
            model_name: "RlvPlant",
            description: "Reusable VTVL launcher first stage: nonlinear 6-DoF flight mechanics and environment (Simplicio, Marcos, Bennani 2019)",
            author: "RLV benchmark team",
            version: env!("CARGO_PKG_VERSION"),
            step_size: 0.01,
            start_time: 0.0,
            stop_time: 450.0,
            can_handle_variable_communication_step_size: true,
            log_categories: &[("logPlant", "Plant events: separation, lift-off, touchdown")],
            documentation: || include_str!("../doc/plant.html").replace("<!-- controllability table: written by fmu_plant::controllability::trim_table_html -->", &crate::controllability::trim_table_html(&crate::aerodynamics::tables::AeroData::shipped())),
        }
    }

    fn declare(d: &mut Declarations) -> Result<Vars, DeclError> {
        Ok(Vars { inputs: declare_inputs(d)?, outputs: declare_outputs(d)?, parameters: declare_parameters(d)?, sensors: declare_sensors(d)?, sensing: sensor_variables::declare(d)?, rigid_body: declare_rigid_body_dispersions(d)?, init_rates: declare_init_rates(d)? })
    }

    fn instantiate(ctx: &InstanceContext, vars: &Vars, _log: &Logger) -> Result<Self, String> {
        let dir = ctx.resource_dir.as_ref().ok_or("RlvPlant needs its resources/ folder (aerodynamic tables, EGM96 coefficients) and none was found")?;
        let aero = AeroData::load(dir)?;
        let text = std::fs::read_to_string(dir.join(EGM96_FILE)).map_err(|e| format!("cannot read {}: {e}", dir.join(EGM96_FILE).display()))?;
        let egm96 = SphericalHarmonics::from_gfc(&text, 12)?;
        Ok(RlvPlant { vars: vars.clone(), aero, egm96, cfg: None, plant: None, sensors: None, thrust_warned: false })
    }

    fn exit_initialization(&mut self, io: &mut Store, experiment: &Experiment, log: &Logger) -> Result<(), String> {
        let t0 = experiment.start_time;
        let cfg = self.config(io)?;
        let p = &self.vars.parameters;
        let init = if io.integer(p.init_mode) == 1 {
            Initial::State {
                r_rp: Vector3::new(io.real(p.init_rp.x), io.real(p.init_rp.y), io.real(p.init_rp.z)),
                v_rp: Vector3::new(io.real(p.init_rp.vx), io.real(p.init_rp.vy), io.real(p.init_rp.vz)),
                roll: io.real(p.init_roll),
                pitch: io.real(p.init_pitch),
                yaw: io.real(p.init_yaw),
                propellant: io.real(p.init_propellant_mass),
                separated: io.boolean(p.init_separated),
            }
        } else {
            Initial::OnPad
        };
        let w0 = if io.integer(p.init_mode) == 1 { Vector3::new(io.real(self.vars.init_rates[0]), io.real(self.vars.init_rates[1]), io.real(self.vars.init_rates[2])) } else { Vector3::zeros() };
        let plant = Plant::new(&cfg, init, t0)?.with_body_rates(&cfg, w0);
        let o = plant.observe(&cfg, &self.aero, &self.commands(io));
        self.write_outputs(io, &o);
        let sensor_config = sensor_variables::config(io, &self.vars.sensing.parameters);
        let mut sensors = Sensors::new(&sensor_config);
        sensor_variables::write(io, &self.vars.sensing.outputs, &sensors.sample(&o.sensor_truth(t0, cfg.ground_alt)));
        log.category("logPlant", Status::Ok, &format!("initialised at t = {t0} s: {init:?}"));
        if sensor_config.errors {
            log.category("logPlant", Status::Ok, &format!("sensor errors drawn from sensors.seed = {}: {}", sensor_config.seed, sensors.summary()));
        }
        self.sensors = Some(sensors);
        self.cfg = Some(cfg);
        self.plant = Some(plant);
        Ok(())
    }

    fn do_step(&mut self, io: &mut Store, t: f64, h: f64, log: &Logger) -> StepResult {
        if self.cfg.is_none() {
            match self.config(io) {
                Ok(c) => self.cfg = Some(c),
                Err(e) => return StepResult::Error(e),
            }
        }
        let cmd = self.commands(io);
        let (Some(cfg), Some(plant)) = (self.cfg.as_ref(), self.plant.as_mut()) else {
            return StepResult::Error("the plant was not initialised".into());
        };
        let before = (plant.separated, plant.on_pad, plant.touchdown.is_some());
        let propellant_before = plant.x[13];
        if let Err(e) = plant.step(cfg, &self.aero, &cmd, t, h) {
            return StepResult::Discard { message: e, last_successful_time: t };
        }
        let o = plant.observe(cfg, &self.aero, &cmd);
        let after = (plant.separated, plant.on_pad, plant.touchdown.is_some());
        if after.0 && !before.0 {
            log.category("logPlant", Status::Ok, &format!("separation at t = {t} s: payload of {} kg released", crate::vehicle::PAYLOAD.mass));
        }
        if before.1 && !after.1 {
            log.category("logPlant", Status::Ok, &format!("lift-off at t = {t} s"));
        }
        if propellant_before > 0.0 && plant.x[13] <= 0.0 && cmd.thrust > 0.0 {
            // logged as a warning: the engine stops although thrust is commanded
            log.category("logPlant", Status::Warning, &format!("flame-out at t = {:.2} s: the engine ran dry with thrust_cmd = {:.0} N", t + h, cmd.thrust));
        }
        if after.2 && !before.2 {
            let tc = plant.touchdown.map(|x| x.2).unwrap_or(t);
            log.category("logPlant", Status::Ok, &format!("touchdown at t = {tc:.3} s: rp = ({:.2}, {:.2}) m, v = ({:.2}, {:.2}, {:.2}) m/s", o.r_rp.x, o.r_rp.y, o.v_rp.x, o.v_rp.y, o.v_rp.z));
        }
        let over = cmd.thrust > cfg.thrust_max;
        let warn = over && !self.thrust_warned;
        self.thrust_warned = over;
        self.write_outputs(io, &o);
        if let Some(sensors) = self.sensors.as_mut() {
            sensor_variables::write(io, &self.vars.sensing.outputs, &sensors.sample(&o.sensor_truth(t + h, cfg.ground_alt)));
        }
        if warn {
            return StepResult::Warning(format!("thrust_cmd = {} N exceeds engine.thrust_max = {} N; saturated", cmd.thrust, cfg.thrust_max));
        }
        StepResult::Ok
    }

    fn terminated(&self) -> bool {
        self.plant.as_ref().is_some_and(|p| p.touchdown.is_some())
    }

    fn save_state(&self, w: &mut StateWriter) {
        w.bool(self.plant.is_some());
        if let Some(p) = &self.plant {
            w.f64s(&p.x);
            w.f64(p.t);
            for b in [p.separated, p.on_pad, p.airborne, self.thrust_warned] {
                w.bool(b);
            }
            w.bool(p.touchdown.is_some());
            let (r, v, tc) = p.touchdown.unwrap_or((Vector3::zeros(), Vector3::zeros(), 0.0));
            w.f64s(&[r.x, r.y, r.z, v.x, v.y, v.z, tc]);
            w.f64s(&[p.tvc[0].position, p.tvc[0].rate, p.tvc[1].position, p.tvc[1].rate]);
            w.f64s(&p.fins);
            w.f64s(p.perfect_rates.as_slice());
            w.f64s(p.sensed_rates.as_slice());
            w.bool(p.mean_specific_force.is_some());
            w.f64s(p.mean_specific_force.unwrap_or_default().as_slice());
            w.f64(p.last_thrust);
            w.f64s(&p.delay_line.in_effect.to_array());
            w.u32(p.delay_line.pending.len() as u32);
            for (tr, c) in &p.delay_line.pending {
                w.f64(*tr);
                w.f64s(&c.to_array());
            }
        }
        w.bool(self.sensors.is_some());
        if let Some(s) = &self.sensors {
            s.save(w);
        }
    }

    fn load_state(&mut self, r: &mut StateReader) -> Result<(), StateError> {
        if !r.bool()? {
            self.sensors = if r.bool()? { Some(Sensors::load(r)?) } else { None };
            self.plant = None;
            self.cfg = None;
            return Ok(());
        }
        let x: [f64; 14] = r.f64s_exact(14)?.try_into().unwrap();
        let t = r.f64()?;
        let (separated, on_pad, airborne, warned) = (r.bool()?, r.bool()?, r.bool()?, r.bool()?);
        let has_td = r.bool()?;
        let td = r.f64s_exact(7)?;
        let act = r.f64s_exact(4)?;
        let fins = r.f64s_exact(4)?;
        let rates = r.f64s_exact(3)?;
        let sensed_rates = r.f64s_exact(3)?;
        let has_mean_force = r.bool()?;
        let mean_force = r.f64s_exact(3)?;
        let last_thrust = r.f64()?;
        let in_effect = r.f64s_exact(8)?;
        let pending_len = r.u32()? as usize;
        if pending_len > DelayLine::CAPACITY {
            return Err(StateError(format!("RlvPlant state: {pending_len} delayed actuator commands, more than a delay line holds ({})", DelayLine::CAPACITY)));
        }
        let mut pending = std::collections::VecDeque::with_capacity(pending_len);
        for _ in 0..pending_len {
            let tr = r.f64()?;
            let c = r.f64s_exact(8)?;
            if !tr.is_finite() || !c.iter().all(|v| v.is_finite()) {
                return Err(StateError("RlvPlant state: a delayed actuator command is not finite".into()));
            }
            pending.push_back((tr, ActuatorCommands::from_array(&c)));
        }
        if !in_effect.iter().all(|v| v.is_finite()) {
            return Err(StateError("RlvPlant state: the actuator command in effect is not finite".into()));
        }
        let sensors = if r.bool()? { Some(Sensors::load(r)?) } else { None };
        if !x.iter().chain(&td).chain(&act).chain(&fins).chain(&rates).chain(&sensed_rates).chain(&mean_force).chain([t, last_thrust].iter()).all(|v| v.is_finite()) {
            return Err(StateError("RlvPlant state holds non-finite values".into()));
        }
        if !(0.0..=crate::vehicle::PROPELLANT_0).contains(&x[13]) {
            return Err(StateError(format!("RlvPlant state: propellant {} kg out of range", x[13])));
        }
        self.plant = Some(Plant {
            x,
            t,
            separated,
            on_pad,
            airborne,
            touchdown: has_td.then(|| (Vector3::new(td[0], td[1], td[2]), Vector3::new(td[3], td[4], td[5]), td[6])),
            tvc: [SecondOrder { position: act[0], rate: act[1] }, SecondOrder { position: act[2], rate: act[3] }],
            fins: fins.try_into().unwrap(),
            perfect_rates: Vector3::new(rates[0], rates[1], rates[2]),
            sensed_rates: Vector3::new(sensed_rates[0], sensed_rates[1], sensed_rates[2]),
            mean_specific_force: has_mean_force.then(|| Vector3::new(mean_force[0], mean_force[1], mean_force[2])),
            last_thrust,
            delay_line: DelayLine { pending, in_effect: ActuatorCommands::from_array(&in_effect) },
        });
        self.sensors = sensors;
        self.thrust_warned = warned;
        self.cfg = None; // rebuilt from the (restored) parameters at the next step
        Ok(())
    }
}
