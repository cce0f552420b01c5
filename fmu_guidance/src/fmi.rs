//! The FMI glue of RlvGuidance: every input, output and parameter of DESIGN.md §4, declared once.
//! Outputs that no model computes yet are declared `pending` and documented as such.

use crate::scenario as sc;
use model_description::*;

const NO_GUIDANCE: &str = "the guidance core lands with issue #4";

/// Plant outputs the guidance reads (same names as the plant's outputs).
#[derive(Clone)]
pub struct Inputs {
    pub rp: [RealVar; 6],
    pub lp: [RealVar; 6],
    pub mass: RealVar,
    pub altitude: RealVar,
    pub touchdown: BooleanVar,
}

#[derive(Clone)]
pub struct Outputs {
    pub thrust_cmd: RealVar,
    pub roll_cmd: RealVar,
    pub pitch_cmd: RealVar,
    pub yaw_cmd: RealVar,
    pub separation_cmd: BooleanVar,
    pub phase: IntegerVar,
    pub socp_status: IntegerVar,
    pub socp_iterations: IntegerVar,
    pub socp_solve_time: RealVar,
    pub socp_solves: IntegerVar,
    pub plan_propellant: RealVar,
    pub plan_touchdown_time: RealVar,
}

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
    pub gui_rate: RealVar,
    pub gui_nodes: IntegerVar,
    pub gui_iterations: IntegerVar,
    pub gui_h_p: RealVar,
    pub gui_trust_weight: RealVar,
    pub gui_thrust_min: RealVar,
    pub gui_thrust_max: RealVar,
    pub gui_tilt_max: RealVar,
    pub gui_thrust_rate_max: RealVar,
    pub boostback_thrust: RealVar,
    pub boostback_duration: RealVar,
    pub boostback_pitch: RealVar,
    pub boostback_yaw: RealVar,
    pub flip1_rate: RealVar,
    pub flip2_rate: RealVar,
    pub init_phase: IntegerVar,
}

#[derive(Clone)]
pub struct Vars {
    pub inputs: Inputs,
    pub outputs: Outputs,
    pub parameters: Parameters,
}

const STATE_NAMES: [(&str, &str, &str); 6] = [
    ("x", "m", "position x"),
    ("y", "m", "position y"),
    ("z", "m", "position z (up)"),
    ("vx", "m/s", "Earth-relative velocity x"),
    ("vy", "m/s", "Earth-relative velocity y"),
    ("vz", "m/s", "Earth-relative velocity z (up)"),
];

fn pad_state_inputs(d: &mut Declarations, pad: &str, frame: &str) -> Result<[RealVar; 6], DeclError> {
    let mut v = Vec::with_capacity(6);
    for (n, unit, what) in STATE_NAMES {
        v.push(d.add_input(&format!("{pad}.{n}"), 0.0, unit, &format!("{what} in the {frame} frame (from the plant)"))?);
    }
    Ok(v.try_into().unwrap())
}

/// The pad parameters, shared by name with RlvPlant (build_fmu checks they agree).
fn pad_parameters(d: &mut Declarations, pad: &str, what: &str) -> Result<Pad, DeclError> {
    Ok(Pad {
        lat: d.real_var(d.parameter(&format!("{pad}.lat")).start(sc::LP_LAT_DEG).unit("deg").range(-90.0, 90.0).describe(&format!("{what}: geodetic latitude (WGS84)")))?,
        lon: d.real_var(d.parameter(&format!("{pad}.lon")).start(sc::LP_LON_DEG).unit("deg").range(-180.0, 360.0).describe(&format!("{what}: longitude")))?,
        alt: d.real_var(d.parameter(&format!("{pad}.alt")).start(sc::LP_ALT_M).unit("m").range(-500.0, 10_000.0).describe(&format!("{what}: altitude above the ellipsoid")))?,
        azimuth: d.real_var(d.parameter(&format!("{pad}.azimuth")).start(sc::LP_AZIMUTH_DEG).unit("deg").range(-360.0, 360.0).describe(&format!("{what}: azimuth of the frame x axis, from North towards East")))?,
    })
}

fn declare_inputs(d: &mut Declarations) -> Result<Inputs, DeclError> {
    Ok(Inputs {
        rp: pad_state_inputs(d, "rp", "recovery-pad")?,
        lp: pad_state_inputs(d, "lp", "launch-pad")?,
        mass: d.add_input("mass", 138_000.0, "kg", "vehicle mass (navigated)")?,
        altitude: d.add_input("altitude", 0.0, "m", "geodetic altitude")?,
        touchdown: d.boolean_var(d.real("touchdown", Causality::Input, Variability::Discrete).start(false).describe("ground contact reported by the plant"))?,
    })
}

fn declare_outputs(d: &mut Declarations) -> Result<Outputs, DeclError> {
    let discrete = |d: &Declarations, n: &str| d.real(n, Causality::Output, Variability::Discrete);
    Ok(Outputs {
        thrust_cmd: d.real_var(discrete(d, "thrust_cmd").unit("N").describe("commanded thrust magnitude").pending(NO_GUIDANCE))?,
        roll_cmd: d.real_var(discrete(d, "roll_cmd").unit("rad").describe("roll reference φ relative to LP (eq. 3)").pending(NO_GUIDANCE))?,
        pitch_cmd: d.real_var(discrete(d, "pitch_cmd").unit("rad").describe("pitch reference θ relative to LP (eq. 3)").pending(NO_GUIDANCE))?,
        yaw_cmd: d.real_var(discrete(d, "yaw_cmd").unit("rad").describe("yaw reference ψ relative to LP (eq. 3)").pending(NO_GUIDANCE))?,
        separation_cmd: d.boolean_var(discrete(d, "separation_cmd").describe("release the upper stages").pending(NO_GUIDANCE))?,
        phase: d.integer_var(discrete(d, "phase").describe("0 ascent, 1 coast to separation, 2 flip, 3 boostback, 4 second flip, 5 ballistic coast, 6 recovery burn, 7 landed").pending(NO_GUIDANCE))?,
        socp_status: d.integer_var(discrete(d, "socp.status").describe("status of the last guidance solve (0 = solved)").pending(NO_GUIDANCE))?,
        socp_iterations: d.integer_var(discrete(d, "socp.iterations").describe("interior-point iterations of the last guidance step, all SOCPs").pending(NO_GUIDANCE))?,
        socp_solve_time: d.real_var(discrete(d, "socp.solve_time").unit("s").describe("solve time of the last guidance step, all SOCPs").pending(NO_GUIDANCE))?,
        socp_solves: d.integer_var(discrete(d, "socp.solves").describe("number of SOCPs solved so far").pending(NO_GUIDANCE))?,
        plan_propellant: d.real_var(discrete(d, "plan.propellant").unit("kg").describe("propellant the accepted plan uses until touchdown").pending(NO_GUIDANCE))?,
        plan_touchdown_time: d.real_var(discrete(d, "plan.touchdown_time").unit("s").describe("touchdown time of the accepted plan").pending(NO_GUIDANCE))?,
    })
}

fn declare_parameters(d: &mut Declarations) -> Result<Parameters, DeclError> {
    let int = |d: &mut Declarations, n: &str, start: i32, lo: f64, hi: f64, what: &str| {
        d.integer_var(d.real(n, Causality::Parameter, Variability::Fixed).start(start).range(lo, hi).describe(what))
    };
    let real = |d: &mut Declarations, n: &str, start: f64, unit: &str, lo: f64, hi: f64, what: &str| {
        d.real_var(d.parameter(n).start(start).unit(unit).range(lo, hi).describe(what))
    };
    Ok(Parameters {
        mission: int(d, "mission", 0, 0.0, 1.0, "0 = return to launch site (RTLS), 1 = downrange landing (DRL)")?,
        lp: pad_parameters(d, "lp", "launch pad")?,
        rp: pad_parameters(d, "rp", "recovery pad (RTLS default: the launch pad)")?,
        h_s: real(d, "h_s", sc::H_S_M, "m", 1_000.0, 80_000.0, "altitude where recovery guidance starts")?,
        t_f: real(d, "t_f", sc::T_F_S, "s", 0.0, 2_000.0, "planned touchdown time")?,
        gui_rate: real(d, "gui.rate", sc::GUI_RATE_HZ, "1/s", 0.01, 100.0, "DESCENDO guidance rate")?,
        gui_nodes: int(d, "gui.nodes", sc::GUI_NODES, 5.0, 400.0, "discretisation nodes N (eq. 31)")?,
        gui_iterations: int(d, "gui.iterations", sc::GUI_ITERATIONS, 0.0, 20.0, "SOCP 2 passes NP per guidance step")?,
        gui_h_p: real(d, "gui.h_p", sc::GUI_H_P_M, "m", 0.0, 80_000.0, "altitude below which SOCP 2 is skipped")?,
        gui_trust_weight: real(d, "gui.trust_weight", sc::GUI_TRUST_WEIGHT, "1", 0.0, 1e6, "trust-region weight w_eta (eq. 33, scaled)")?,
        gui_thrust_min: real(d, "gui.thrust_min", sc::GUI_THRUST_MIN_N, "N", 0.0, 1e8, "lowest planned thrust")?,
        gui_thrust_max: real(d, "gui.thrust_max", sc::GUI_THRUST_MAX_N, "N", 1.0, 1e8, "highest planned thrust")?,
        gui_tilt_max: real(d, "gui.tilt_max", sc::GUI_TILT_MAX_DEG, "deg", 0.0, 90.0, "largest thrust tilt from vertical")?,
        gui_thrust_rate_max: real(d, "gui.thrust_rate_max", sc::GUI_THRUST_RATE_MAX_N_S, "N/s", 1.0, 1e9, "thrust-rate limit of the plan")?,
        boostback_thrust: real(d, "boostback.thrust", sc::BOOSTBACK_THRUST_N, "N", 0.0, 1e8, "boostback thrust (RTLS)")?,
        boostback_duration: real(d, "boostback.duration", sc::BOOSTBACK_DURATION_S, "s", 0.0, 600.0, "boostback duration (RTLS)")?,
        boostback_pitch: real(d, "boostback.pitch", sc::BOOSTBACK_PITCH_DEG, "deg", -360.0, 360.0, "boostback pitch θ relative to LP")?,
        boostback_yaw: real(d, "boostback.yaw", sc::BOOSTBACK_YAW_DEG, "deg", -360.0, 360.0, "boostback yaw ψ relative to LP")?,
        flip1_rate: real(d, "flip1.rate", sc::FLIP1_RATE_DEG_S, "deg/s", 0.01, 100.0, "pitch rate of the flip after separation")?,
        flip2_rate: real(d, "flip2.rate", sc::FLIP2_RATE_DEG_S, "deg/s", 0.01, 100.0, "pitch rate of the flip to retrograde")?,
        init_phase: int(d, "init.phase", 0, 0.0, 7.0, "phase at the experiment's start time (start mid-mission)")?,
    })
}

/// The RlvGuidance FMU model.
pub struct RlvGuidance {
    #[allow(dead_code)]
    vars: Vars,
}

impl Model for RlvGuidance {
    type Vars = Vars;

    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "RlvGuidance",
            model_name: "RlvGuidance",
            description: "Launch and recovery guidance of a reusable launcher first stage with DESCENDO successive-convexification landing guidance (Simplicio, Marcos, Bennani 2019)",
            author: "RLV benchmark team",
            version: env!("CARGO_PKG_VERSION"),
            step_size: 0.01,
            start_time: 0.0,
            stop_time: 400.0,
            can_handle_variable_communication_step_size: true,
            log_categories: &[
                ("logGuidance", "Phase changes and guidance events"),
                ("logSolver", "DESCENDO solves: status, iterations, rejected solutions and why"),
            ],
            documentation: concat!(
                "<h2>What it models</h2><p>The phase sequencer of the paper (ascent tables, MECO, separation, flips, ",
                "boostback, ballistic coast, recovery burn, landed) and DESCENDO: SOCP 1 (lossless convexification) and ",
                "SOCP 2 (successive convexification with a trust region), solved online with Clarabel, whose accepted ",
                "solution becomes the look-up table the commands are interpolated from.</p>",
                "<p><b>Status:</b> this build carries the complete FMI interface (DESIGN.md §4); the guidance arrives with ",
                "issue #4. Until then every output marked <i>not computed yet</i> holds its initial value (0 or false).</p>",
                "<h2>Sources</h2><ul><li>P. Simplício, A. Marcos, S. Bennani, <i>A Reusable Launcher Benchmark with Advanced ",
                "Recovery Guidance</i>, CEAS EuroGNC 2019.</li><li>spec/descendo.md.</li></ul>"
            )
            .into(),
        }
    }

    fn declare(d: &mut Declarations) -> Result<Vars, DeclError> {
        Ok(Vars { inputs: declare_inputs(d)?, outputs: declare_outputs(d)?, parameters: declare_parameters(d)? })
    }

    fn instantiate(_ctx: &InstanceContext, vars: &Vars, _log: &Logger) -> Result<Self, String> {
        Ok(RlvGuidance { vars: vars.clone() })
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
