//! The FMI glue of RlvPlant: every input, output and parameter of DESIGN.md §4, declared once.
//! Outputs that no model computes yet are declared `pending` and documented as such.

use crate::scenario as sc;
use model_description::*;

const NO_PHYSICS: &str = "the 6-DoF plant models land with issue #3";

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
}

#[derive(Clone)]
pub struct Vars {
    pub inputs: Inputs,
    pub outputs: Outputs,
    pub parameters: Parameters,
}

fn pad_state_outputs(d: &mut Declarations, pad: &str, frame: &str) -> Result<PadState, DeclError> {
    let mut out = |n: &str, unit: &str, what: &str| {
        d.real_var(d.output(&format!("{pad}.{n}")).unit(unit).describe(&format!("{what} in the {frame} frame (eq. 2)")).pending(NO_PHYSICS))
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
    let mut out = |n: &str, unit: &str, what: &str| d.real_var(d.output(n).unit(unit).describe(what).pending(NO_PHYSICS));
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
        touchdown: d.boolean_var(d.real("touchdown", Causality::Output, Variability::Discrete).describe("ground contact; the state freezes").pending(NO_PHYSICS))?,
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
        sim_dt: d.real_var(d.parameter("sim.dt").start(sc::SIM_DT_S).unit("s").range(1e-5, 0.1).describe("fixed RK4 integrator step (communication steps are split into steps of at most this)"))?,
        init_mode: int(d, "init.mode", 0, 0.0, 1.0, "0 = on the launch pad at the start time, 1 = the state given by init.*")?,
        init_rp: init_state(d)?,
        init_roll: d.add_parameter("init.roll", sc::ROLL_ASCENT_RAD, "rad", "initial roll relative to LP (init.mode = 1)")?,
        init_pitch: d.add_parameter("init.pitch", sc::PITCH_PAD_RAD, "rad", "initial pitch relative to LP (init.mode = 1)")?,
        init_yaw: d.add_parameter("init.yaw", 0.0, "rad", "initial yaw relative to LP (init.mode = 1)")?,
        init_propellant_mass: d.real_var(d.parameter("init.propellant_mass").start(sc::PROPELLANT_MASS_0_KG).unit("kg").range(0.0, sc::PROPELLANT_MASS_0_KG).describe("initial propellant (init.mode = 1)"))?,
        init_separated: d.boolean_var(d.real("init.separated", Causality::Parameter, Variability::Fixed).start(false).describe("upper stages already released (init.mode = 1)"))?,
    })
}

/// The RlvPlant FMU model.
pub struct RlvPlant {
    #[allow(dead_code)]
    vars: Vars,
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
            stop_time: 400.0,
            can_handle_variable_communication_step_size: true,
            log_categories: &[("logPlant", "Plant events: separation, engine cut-off and ignition, touchdown")],
            documentation: concat!(
                "<h2>What it models</h2><p>The VEGA-like first stage of the paper: TVC, fins and cold-gas thrusters, ",
                "mass/CG/inertia evolution, gravity (zonal J2–J4, EGM96 to degree 12), the US Standard Atmosphere 1976, ",
                "winds and Dryden turbulence, aerodynamic tables and Sutton–Graves heat flux, ECI equations of motion ",
                "integrated with fixed-step RK4.</p>",
                "<p><b>Status:</b> this build carries the complete FMI interface (DESIGN.md §4); the physics arrives with ",
                "issue #3. Until then every output marked <i>not computed yet</i> holds its initial value (0 or false) ",
                "and the state does not evolve.</p>",
                "<h2>Sources</h2><ul><li>P. Simplício, A. Marcos, S. Bennani, <i>A Reusable Launcher Benchmark with Advanced ",
                "Recovery Guidance</i>, CEAS EuroGNC 2019.</li><li>spec/plant.md: vehicle data ([P] paper, [OWN] assumed with ",
                "reasons, [CALC] derived).</li></ul>"
            )
            .into(),
        }
    }

    fn declare(d: &mut Declarations) -> Result<Vars, DeclError> {
        Ok(Vars { inputs: declare_inputs(d)?, outputs: declare_outputs(d)?, parameters: declare_parameters(d)? })
    }

    fn instantiate(_ctx: &InstanceContext, vars: &Vars, _log: &Logger) -> Result<Self, String> {
        Ok(RlvPlant { vars: vars.clone() })
    }

    fn exit_initialization(&mut self, _io: &mut Store, _t0: f64, _log: &Logger) -> Result<(), String> {
        Ok(())
    }

    fn do_step(&mut self, _io: &mut Store, _t: f64, _h: f64, _log: &Logger) -> StepResult {
        StepResult::Ok
    }

    fn save_state(&self, _w: &mut StateWriter) {}

    fn load_state(&mut self, _r: &mut StateReader) -> Result<(), StateError> {
        Ok(())
    }
}
