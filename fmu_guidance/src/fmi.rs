//! The FMI glue of RlvGuidance: every input, output and parameter of DESIGN.md §4, declared once.
//! The models are the phase sequencer and DESCENDO; this file only maps values.

use crate::air_data::{self, WindEstimate};
use crate::estimation::{self, Estimates};
use crate::attitude_loop::AttitudeLoop;
use crate::descendo::command::recovery_command_in_mode;
use crate::descendo::modes::{Mode, ModeLatch};
use crate::descendo::guidance::Descendo;
use crate::descendo::ladder::SOCP1_FIRST_STEPS;
use crate::descendo::scvx::Report;
use crate::descendo::model::{Nav, OnboardModel};
use crate::descendo::settings::Settings;
use crate::descendo::terminal::hover_held_off_since;
use crate::drag_estimate::{AeroScale, LATERAL_SCALE_MAX, LATERAL_SCALE_MIN, SCALE_MAX, SCALE_MIN};
use crate::descendo::ignition::{Burns, MAX_RECOVERY_BURNS};
use crate::descendo::lut::Plan;
use crate::onboard;
use crate::phases::boostback::{Impact, Steering, correction_burn, correction_burn_due, earth_rate_in, predict_impact, steer, steered};
use crate::command::Command;
use crate::phases::{Mission, Phase, Profile, Sequencer};
use crate::scenario as sc;
use crate::air_data::AirData;
use crate::sensing::{Held, Measured, Onboard, SensorInputs, Source};
use crate::unmodelled_acceleration::{UnmodelledAcceleration, unmodelled_sample};
use fmu_plant::environment::earth::{Geodetic, PadFrame};
use model_description::adapter::ffi::Status;
use model_description::*;
use std::f64::consts::PI;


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
    pub gui_warm_start: BooleanVar,
    pub gui_wind_estimation: BooleanVar,
}

/// Air data and attitude from the plant's sensors (crate::air_data), declared after every other
/// variable so no earlier value reference moved when they came. Unconnected, they keep start
/// values that mean "no air data" (Mach 0).
#[derive(Clone)]
pub struct AirDataInputs {
    pub mach: RealVar,
    pub alpha: RealVar,
    pub beta: RealVar,
    pub roll: RealVar,
    pub pitch: RealVar,
    pub yaw: RealVar,
}

#[derive(Clone)]
pub struct Vars {
    pub inputs: Inputs,
    pub outputs: Outputs,
    pub air_data: AirDataInputs,
    pub parameters: Parameters,
    pub robustness: RobustnessParameters,
    /// `gui.mode` (issue #26; declared after every other variable).
    pub gui_mode: IntegerVar,
    /// The sensors, the navigation's source and its outputs (issue #27, crate::sensing; declared
    /// after every other variable).
    pub sensing: SensingVars,
}

/// The plant's sensor outputs as inputs (same names), `nav.source` and the navigated outputs.
#[derive(Clone)]
pub struct SensingVars {
    pub imu: [RealVar; 6],
    pub gnss: [RealVar; 7],
    pub gnss_valid: BooleanVar,
    pub radar_altitude: RealVar,
    pub radar_valid: BooleanVar,
    pub air: [RealVar; 3],
    pub air_valid: BooleanVar,
    pub nav_source: IntegerVar,
    /// nav.x … nav.vz (RP), nav.altitude, nav.mass, nav.roll, nav.pitch, nav.yaw,
    /// nav.sigma_position, nav.sigma_velocity.
    pub nav: [RealVar; 13],
    pub nav_active: IntegerVar,
    pub gnss_class: IntegerVar,
}

fn declare_sensing(d: &mut Declarations) -> Result<SensingVars, DeclError> {
    let mut i = |n: &str, unit: &str, what: &str| d.add_input(n, 0.0, unit, &format!("{what} (RlvPlant's sensor output of that name; the onboard navigation, crate::sensing)"));
    let imu = [
        i("imu.fx", "m/s2", "IMU specific force, body x")?,
        i("imu.fy", "m/s2", "IMU specific force, body y")?,
        i("imu.fz", "m/s2", "IMU specific force, body z")?,
        i("imu.p", "rad/s", "IMU angular rate about body x")?,
        i("imu.q", "rad/s", "IMU angular rate about body y")?,
        i("imu.r", "rad/s", "IMU angular rate about body z")?,
    ];
    let gnss = [
        i("gnss.x", "m", "GNSS position x, RP frame")?,
        i("gnss.y", "m", "GNSS position y, RP frame")?,
        i("gnss.z", "m", "GNSS position z, RP frame")?,
        i("gnss.vx", "m/s", "GNSS velocity x, RP frame")?,
        i("gnss.vy", "m/s", "GNSS velocity y, RP frame")?,
        i("gnss.vz", "m/s", "GNSS velocity z, RP frame")?,
        i("gnss.epoch", "s", "epoch of the GNSS fix")?,
    ];
    let radar_altitude = i("radar.altitude", "m", "radar altimeter height above the ground")?;
    let air = [i("air.alpha", "rad", "air-data angle of attack")?, i("air.beta", "rad", "air-data sideslip")?, i("air.mach", "1", "air-data Mach number")?];
    let mut flag = |n: &str, what: &str| d.boolean_var(d.real(n, Causality::Input, Variability::Discrete).start(false).describe(&format!("{what} (RlvPlant's output of that name)")));
    let gnss_valid = flag("gnss.valid", "a GNSS fix is received")?;
    let radar_valid = flag("radar.valid", "the ground is within the radar altimeter's range")?;
    let air_valid = flag("air.valid", "air data available")?;
    let nav_source = d.integer_var(d.real("nav.source", Causality::Parameter, Variability::Fixed).start(sc::NAV_SOURCE).range(-1.0, 1.0).describe("what the guidance flies on: −1 (default) = the onboard navigation when the sensor inputs are connected at the first step, else the truth; 1 = the onboard navigation from the sensor inputs (imu.*, gnss.*, radar.*, air.*) and its own mass estimate; 0 = the plant's truth inputs (rp.*, lp.*, altitude, mass, rp.f*, attitude, air data: the idealised benchmark of the paper)"))?;
    let mut o = |n: &str, unit: &str, what: &str| d.real_var(d.real(n, Causality::Output, Variability::Discrete).unit(unit).describe(&format!("{what}, as the guidance flies on it (the navigation's, or the truth inputs with nav.source 0)")));
    let nav = [
        o("nav.x", "m", "navigated position x, RP frame")?,
        o("nav.y", "m", "navigated position y, RP frame")?,
        o("nav.z", "m", "navigated position z, RP frame")?,
        o("nav.vx", "m/s", "navigated velocity x, RP frame")?,
        o("nav.vy", "m/s", "navigated velocity y, RP frame")?,
        o("nav.vz", "m/s", "navigated velocity z, RP frame")?,
        o("nav.altitude", "m", "navigated geodetic altitude")?,
        o("nav.mass", "kg", "the guidance's mass estimate")?,
        o("nav.roll", "rad", "navigated roll relative to LP (eq. 3)")?,
        o("nav.pitch", "rad", "navigated pitch relative to LP (eq. 3)")?,
        o("nav.yaw", "rad", "navigated yaw relative to LP (eq. 3)")?,
        o("nav.sigma_position", "m", "the navigation filter's 1σ position uncertainty (0 on the truth)")?,
        o("nav.sigma_velocity", "m/s", "the navigation filter's 1σ velocity uncertainty (0 on the truth)")?,
    ];
    let nav_active = d.integer_var(d.real("nav.active", Causality::Output, Variability::Discrete).describe("the source flown: 0 the truth inputs, 1 the onboard navigation (nav.source resolved)"))?;
    let gnss_class = d.integer_var(
        d.real("nav.gnss_class", Causality::Parameter, Variability::Fixed)
            .start(0)
            .range(0.0, (crate::navigation::GNSS_CLASSES.len() - 1) as f64)
            .describe("the GNSS receiver class the navigation filter models: 0 (default) an RTK receiver with its reference station at the recovery pad (1 cm + 1 ppm horizontal, 2 cm + 1 ppm vertical, 0.03 m/s: RlvPlant's default gnss.*), 1 a single-frequency receiver to the GPS SPS Performance Standard (3.7 m horizontal, 7.7 m vertical, 0.05 m/s); set it to the class RlvPlant's gnss.* describe"),
    )?;
    Ok(SensingVars { imu, gnss, gnss_valid, radar_altitude, radar_valid, air, air_valid, nav_source, nav, nav_active, gnss_class })
}

/// Switches of the robust-recovery mechanisms (issue #12), declared after every other variable
/// so no earlier value reference moved when they came.
#[derive(Clone)]
pub struct RobustnessParameters {
    pub gui_adapt_t_f: BooleanVar,
    pub gui_drag_estimation: BooleanVar,
    pub boostback_closed_loop: BooleanVar,
    /// The plant's specific force in RP axes (`rp.fx`, `rp.fy`, `rp.fz`, crate::drag_estimate).
    pub specific_force: [RealVar; 3],
    /// The attitude loop's response time and the first flip's direction (issue #13; declared last).
    pub gui_attitude_tau: RealVar,
    pub flip1_direction: IntegerVar,
    /// The DRL's closed-loop correction burn, the drag factor the closed-loop burns aim with and
    /// the recovery burn's steering tilt limit (issue #12; declared last).
    pub drl_correction_burn: BooleanVar,
    pub boostback_aim_drag_scale: RealVar,
    pub gui_steering_tilt_max: RealVar,
    /// The lateral-force scale estimate's switch (issue #12; declared last).
    pub gui_lift_estimation: BooleanVar,
    /// The flight-path cone's look-ahead (issue #12; declared last).
    pub gui_cone_lookahead: RealVar,
    /// The mission's latest touchdown time (issue #26; declared last).
    pub gui_touchdown_latest: RealVar,
}

/// A fixed Boolean parameter (a guidance switch).
fn flag(d: &mut Declarations, name: &str, start: bool, what: &str) -> Result<BooleanVar, DeclError> {
    d.boolean_var(d.real(name, Causality::Parameter, Variability::Fixed).start(start).describe(what))
}

fn declare_robustness(d: &mut Declarations) -> Result<RobustnessParameters, DeclError> {
    Ok(RobustnessParameters {
        gui_adapt_t_f: flag(d, "gui.adapt_t_f", sc::GUI_ADAPT_T_F, "when a guidance step fails above h_P, retry it with the planned touchdown time 5 s and then 10 s later and keep the first that succeeds (at most 30 s in all); false: t_f fixed, as the paper")?,
        gui_drag_estimation: flag(d, "gui.drag_estimation", sc::GUI_DRAG_ESTIMATION, "scale the onboard drag model by the ratio of the sensed drag (specific force inputs rp.fx/fy/fz less the thrust) to the modelled one, low-passed, where the drag is large and the thrust small, from the ballistic coast on; false: the nominal model")?,
        boostback_closed_loop: flag(d, "boostback.closed_loop", sc::BOOSTBACK_CLOSED_LOOP, "RTLS: steer the boostback (θ = 180°, yaw free, thrust horizontal) along the velocity still to be gained to put the drag-only impact point (spherical rotating Earth) on the recovery pad, throttle down and cut off when under 0.1 m/s, at most twice boostback.duration; false: the paper's fixed burn of boostback.duration at boostback.pitch/yaw")?,
        specific_force: [
            d.add_input("rp.fx", 0.0, "m/s2", "specific force along the RP x axis (accelerometer, for the drag estimate)")?,
            d.add_input("rp.fy", 0.0, "m/s2", "specific force along the RP y axis (accelerometer, for the drag estimate)")?,
            d.add_input("rp.fz", 0.0, "m/s2", "specific force along the RP z axis (accelerometer, for the drag estimate)")?,
        ],
        gui_attitude_tau: d.real_var(d.parameter("gui.attitude_tau").start(sc::GUI_ATTITUDE_TAU_S).unit("s").range(-1.0, 10.0).describe("response time of the attitude loop that realises the commands: negative (default) = worked out from the inputs: 0 while the measured attitude (inputs roll, pitch, yaw) repeats the commands (perfect attitude), 0.4 s (RlvControl's) once it departs from them (closed attitude); 0 = perfect attitude (the paper's); > 0 slows the terminal descent's horizontal loops by 1 + 3 K_V τ and sizes its thrust on the measured body axis"))?,
        flip1_direction: d.integer_var(d.real("flip1.direction", Causality::Parameter, Variability::Fixed).start(sc::FLIP1_DIRECTION).range(0.0, 2.0).describe("the flip after separation: 0 = nose up (the paper's), 1 = the way the air turns the statically unstable stage (nose down when the body axis is below the flight path at separation), 2 (default) = 1 where the attitude loop is seen closed (see gui.attitude_tau), 0 in perfect attitude"))?,
        drl_correction_burn: flag(d, "drl.correction_burn", sc::DRL_CORRECTION_BURN, "DRL: at separation predict the drag-only impact point (spherical rotating Earth); flip to θ = 0 (impact short of the pad) or 180° (beyond it), burn at boostback.thrust steered horizontally along the velocity still to be gained and cut off under 0.1 m/s (as boostback.closed_loop, at most twice boostback.duration), then turn to retrograde at flip2.rate; flown where that impact point is more than 1 km from the pad; in closed attitude (gui.attitude_tau) the burn is flown along the flow (prograde forward, retrograde back, steered at most 5° off the flow's azimuth and cut off when the velocity still to be gained along the thrust is under 0.1 m/s), its engine lit only while the measured body axis is within 10° of the burn's: at separation's 1.5 kPa the stage cannot hold the 21° of incidence of a horizontal burn; false: the paper's DRL, no burn before h_s")?,
        boostback_aim_drag_scale: d.real_var(d.parameter("boostback.aim_drag_scale").start(sc::BOOSTBACK_AIM_DRAG_SCALE).range(0.5, 2.0).describe("the factor on the onboard drag with which the closed-loop boostback and the DRL correction burn predict the impact point they cut off on: above 1 the burn aims so that a stage meeting that much more drag than modelled still reaches the pad, and one meeting less arrives long, which the recovery burn's retrograde thrust takes out (at high dynamic pressure its thrust can brake but not add range)"))?,
        gui_steering_tilt_max: d.real_var(d.parameter("gui.steering_tilt_max").start(sc::GUI_STEERING_TILT_MAX_DEG).unit("deg").range(1.0, 45.0).describe("largest tilt of the body from retrograde with which the recovery burn steers (thrust and the stage's lateral aerodynamic force together) where the dynamic pressure exceeds 1 kPa: the plans' steering bounds and the command's attitude limit"))?,
        gui_lift_estimation: flag(d, "gui.lift_estimation", sc::GUI_LIFT_ESTIMATION, "scale the onboard lateral aerodynamic force of the tilted stage (plans' steering bounds and the command's tilt) by the ratio of the sensed force across the flow (specific force inputs rp.fx/fy/fz less the thrust) to the modelled one at the measured tilt, low-passed, where the body is tilted and that force large; needs gui.wind_estimation; false: the nominal model")?,
        gui_cone_lookahead: d.real_var(d.parameter("gui.cone_lookahead").start(sc::GUI_CONE_LOOKAHEAD_S).unit("s").range(0.0, 30.0).describe("SOCP 2's flight-path cone (vertex at the pad) contains the stage's straight-line path at its current velocity over this time ahead as well as its current position, so a closing rate a gust has slowed does not make the plan infeasible at its first nodes; 0: the cone through the current position only, the paper's"))?,
        gui_touchdown_latest: d.real_var(d.parameter("gui.touchdown_latest").start(sc::GUI_TOUCHDOWN_LATEST_S).unit("s").range(0.0, 1.0e5).describe("latest touchdown time of the mission (the pad's window): the planned touchdown time stays 10 s before it (the raise to the earliest touchdown and the t_f retries included) and the terminal hover ends in time to touch down by it; the experiment's stop time plays no part"))?,
    })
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
        thrust_cmd: d.real_var(discrete(d, "thrust_cmd").unit("N").describe("commanded thrust magnitude"))?,
        roll_cmd: d.real_var(discrete(d, "roll_cmd").unit("rad").describe("roll reference φ relative to LP (eq. 3)"))?,
        pitch_cmd: d.real_var(discrete(d, "pitch_cmd").unit("rad").describe("pitch reference θ relative to LP (eq. 3)"))?,
        yaw_cmd: d.real_var(discrete(d, "yaw_cmd").unit("rad").describe("yaw reference ψ relative to LP (eq. 3)"))?,
        separation_cmd: d.boolean_var(discrete(d, "separation_cmd").describe("release the upper stages"))?,
        phase: d.integer_var(discrete(d, "phase").describe("0 ascent, 1 coast to separation, 2 flip, 3 boostback (DRL: the correction burn, drl.correction_burn), 4 second flip, 5 ballistic coast, 6 recovery burn, 7 landed"))?,
        socp_status: d.integer_var(discrete(d, "socp.status").describe("status of the last guidance step: 0 solved, 1 almost solved, 2 infeasible, 3 iteration limit, 4 numerical trouble, 5 solved but rejected by the acceptance tests (previous plan kept), 6 problem or first solve failed, 7 plan frozen near touchdown"))?,
        socp_iterations: d.integer_var(discrete(d, "socp.iterations").describe("interior-point iterations of the last guidance step, all SOCPs"))?,
        socp_solve_time: d.real_var(discrete(d, "socp.solve_time").unit("s").describe("solve time of the last guidance step, all SOCPs"))?,
        socp_solves: d.integer_var(discrete(d, "socp.solves").describe("number of SOCPs solved so far"))?,
        plan_propellant: d.real_var(discrete(d, "plan.propellant").unit("kg").describe("propellant the accepted plan uses until touchdown"))?,
        plan_touchdown_time: d.real_var(discrete(d, "plan.touchdown_time").unit("s").describe("touchdown time of the accepted plan"))?,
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
        flip2_rate: real(d, "flip2.rate", sc::FLIP2_RATE_DEG_S, "deg/s", 0.01, 100.0, "pitch rate of the flip to retrograde (after the boostback or the DRL correction burn); in closed attitude (gui.attitude_tau > 0) at least 5 deg/s, so the flip ends before the air can hold the stage off retrograde (phases::SECOND_FLIP_RATE_CLOSED_ATTITUDE)")?,
        init_phase: int(d, "init.phase", 0, 0.0, 7.0, "phase at the experiment's start time (start mid-mission)")?,
        // declared last, so the value references of the earlier variables stay as they were
        gui_warm_start: flag(d, "gui.warm_start", sc::GUI_WARM_START, "above h_P, start the SOCP 2 passes from the held plan (SOCP 1 only when there is none or they fail); false: SOCP 1 seeds every step, as the paper's Fig. 4")?,
        gui_wind_estimation: flag(d, "gui.wind_estimation", sc::GUI_WIND_ESTIMATION, "estimate the wind from the air data inputs (mach, alpha, beta and the attitude) from the ballistic coast on and fly the onboard drag model on the air-relative velocity; false: still air, as before")?,
    })
}

fn declare_air_data(d: &mut Declarations) -> Result<AirDataInputs, DeclError> {
    let mut i = |n: &str, start: f64, unit: &str, what: &str| d.add_input(n, start, unit, &format!("{what} (air data and attitude sensors, for the wind estimate)"));
    Ok(AirDataInputs {
        mach: i("mach", 0.0, "1", "Mach number")?,
        alpha: i("alpha", 0.0, "rad", "angle of attack α (eq. 8)")?,
        beta: i("beta", 0.0, "rad", "sideslip β (eq. 8)")?,
        roll: i("roll", PI, "rad", "roll φ relative to LP (eq. 3)")?,
        pitch: i("pitch", PI / 2.0, "rad", "pitch θ relative to LP (eq. 3)")?,
        yaw: i("yaw", 0.0, "rad", "yaw ψ relative to LP (eq. 3)")?,
    })
}

/// The RlvGuidance FMU model: the FMI adapter's view of the sequencer and DESCENDO.
pub struct RlvGuidance {
    vars: Vars,
    settings: Settings,
    profile: Profile,
    /// RP → LP rotation for the attitude commands.
    c_lr: [[f64; 3]; 3],
    /// The Earth's rotation in RP axes (the closed-loop boostback's impact prediction).
    omega_rp: [f64; 3],
    seq: Sequencer,
    descendo: Descendo,
    command: Command,
    report: Report,
    next_solve: f64,
    /// Length of the last communication step [s] (commands are for the next interval).
    h_last: f64,
    /// `settings`, `profile` and `c_lr` match the parameters in the store. False after a restored
    /// FMU state (they are rebuilt from the restored parameters at the next step, as the plant does).
    configured: bool,
    /// The wind, drag-scale and lateral-force-scale estimates (crate::estimation).
    estimates: Estimates,
    /// Perfect or closed attitude, seen from the inputs (crate::attitude_loop).
    attitude_loop: AttitudeLoop,
    /// `gui.attitude_tau` as set (negative: automatic) and `flip1.direction` = 2 (automatic).
    attitude_tau_setting: f64,
    flip1_auto: bool,
    /// The recovery burn's command mode flown (`gui.mode`).
    mode: ModeLatch,
    /// Since when the terminal hover has held the stage off the pad at rest
    /// (`descendo::terminal::hover_held_off_since`; None while it moves, and outside the burn).
    hover_held_since: Option<f64>,
    /// What the guidance flies on (crate::sensing): `nav.source` as resolved, the onboard
    /// navigation once started, this communication point's measured state, the pad frames.
    source: Source,
    onboard: Option<Onboard>,
    measured: Measured,
    pads: (PadFrame, PadFrame),
    /// The experiment's start time: the navigation's hand-over waits for the second
    /// communication point, where the plant reports the attitude it flies (at the first, a
    /// perfect-attitude plant reports its command inputs' start values).
    start_time: f64,
    /// The outputs the plant holds over the coming interval (visible at the last communication
    /// point) and those it held over the interval that ended there (sensing::Held): the readings
    /// at a point sense `flown`, one step older than `command` (the drag, lateral-force and mass
    /// samples pair with it).
    held: Held,
    flown: Held,
}

impl RlvGuidance {
    fn configure(&mut self, io: &Store) -> Result<(), String> {
        let p = &self.vars.parameters;
        let deg = |v: RealVar| io.real(v).to_radians();
        let mission = if io.integer(p.mission) == 1 { Mission::Drl } else { Mission::Rtls };
        self.profile = Profile {
            mission,
            meco: sc::MECO_TIME_S,
            separation: sc::SEPARATION_TIME_S,
            flip1_rate: deg(p.flip1_rate),
            flip2_rate: deg(p.flip2_rate),
            boostback_thrust: io.real(p.boostback_thrust),
            boostback_duration: io.real(p.boostback_duration),
            boostback_pitch: deg(p.boostback_pitch),
            boostback_yaw: deg(p.boostback_yaw),
            boostback_closed_loop: io.boolean(self.vars.robustness.boostback_closed_loop),
            h_s: io.real(p.h_s),
            flip1_with_the_air: io.integer(self.vars.robustness.flip1_direction) == 1,
            drl_correction: io.boolean(self.vars.robustness.drl_correction_burn),
            // set where the attitude loop is seen closed (apply_attitude_loop)
            closed_attitude: false,
            aim_drag_scale: io.real(self.vars.robustness.boostback_aim_drag_scale),
        };
        let (t_min, t_max) = (io.real(p.gui_thrust_min), io.real(p.gui_thrust_max));
        if t_min >= t_max {
            return Err(format!("gui.thrust_min = {t_min} N must be below gui.thrust_max = {t_max} N"));
        }
        self.settings = Settings {
            nodes: io.integer(p.gui_nodes) as usize,
            passes: io.integer(p.gui_iterations) as usize,
            passes_first: crate::descendo::settings::first_step_passes(io.integer(p.gui_iterations) as usize),
            h_p: io.real(p.gui_h_p),
            w_eta: io.real(p.gui_trust_weight),
            thrust_min: t_min,
            thrust_max: t_max,
            tilt_max: deg(p.gui_tilt_max),
            thrust_rate_max: io.real(p.gui_thrust_rate_max),
            t_f: io.real(p.t_f),
            model: OnboardModel { pad_alt: io.real(p.rp.alt), ..OnboardModel::default() },
            guidance_period: 1.0 / io.real(p.gui_rate),
            warm_start: io.boolean(p.gui_warm_start),
            adapt_t_f: io.boolean(self.vars.robustness.gui_adapt_t_f),
            steering_tilt_max: deg(self.vars.robustness.gui_steering_tilt_max),
            cone_lookahead: io.real(self.vars.robustness.gui_cone_lookahead),
            touchdown_latest: io.real(self.vars.robustness.gui_touchdown_latest),
            ..Settings::default()
        };
        self.attitude_tau_setting = io.real(self.vars.robustness.gui_attitude_tau);
        self.flip1_auto = io.integer(self.vars.robustness.flip1_direction) == 2;
        self.estimates.wind_on = io.boolean(p.gui_wind_estimation);
        self.estimates.drag_on = io.boolean(self.vars.robustness.gui_drag_estimation);
        self.estimates.lift_on = io.boolean(self.vars.robustness.gui_lift_estimation);
        self.estimates.apply(&mut self.settings.model);
        let lp = onboard::pad_axes(deg(p.lp.lat), deg(p.lp.lon), deg(p.lp.azimuth));
        let rp = onboard::pad_axes(deg(p.rp.lat), deg(p.rp.lon), deg(p.rp.azimuth));
        self.c_lr = onboard::rotation_between(&lp, &rp);
        self.pads = (pad_frame(io.real(p.rp.lat), io.real(p.rp.lon), io.real(p.rp.alt), io.real(p.rp.azimuth)), pad_frame(io.real(p.lp.lat), io.real(p.lp.lon), io.real(p.lp.alt), io.real(p.lp.azimuth)));
        self.omega_rp = earth_rate_in(&rp);
        self.apply_attitude_loop();
        self.configured = true;
        Ok(())
    }

    /// The truth inputs of this communication point (the plant's outputs of those names).
    fn truth_inputs(&self, io: &Store) -> Measured {
        let (i, a) = (&self.vars.inputs, &self.vars.air_data);
        Measured {
            r_rp: Self::vec3(io, &i.rp, 0),
            v_rp: Self::vec3(io, &i.rp, 3),
            v_lp: Self::vec3(io, &i.lp, 3),
            altitude: io.real(i.altitude),
            mass: io.real(i.mass),
            f_rp: self.vars.robustness.specific_force.map(|v| io.real(v)),
            air: AirData { mach: io.real(a.mach), alpha: io.real(a.alpha), beta: io.real(a.beta), roll: io.real(a.roll), pitch: io.real(a.pitch), yaw: io.real(a.yaw), angle_sigma: 0.0 },
        }
    }

    fn sensor_inputs(&self, io: &Store) -> SensorInputs {
        let s = &self.vars.sensing;
        let g = s.gnss.map(|v| io.real(v));
        SensorInputs {
            f_b: [io.real(s.imu[0]), io.real(s.imu[1]), io.real(s.imu[2])],
            w_b: [io.real(s.imu[3]), io.real(s.imu[4]), io.real(s.imu[5])],
            gnss_r: [g[0], g[1], g[2]],
            gnss_v: [g[3], g[4], g[5]],
            gnss_epoch: g[6],
            gnss_valid: io.boolean(s.gnss_valid),
            radar_altitude: io.real(s.radar_altitude),
            radar_valid: io.boolean(s.radar_valid),
            air: s.air.map(|v| io.real(v)),
            air_valid: io.boolean(s.air_valid),
        }
    }

    /// This communication point's measured state (crate::sensing): `nav.source` resolved at the
    /// first step (`stepping`: a doStep, where the connected inputs hold the plant's outputs), the
    /// navigation started from the hand-over or advanced by the step that ended at t.
    fn measure(&mut self, io: &Store, t: f64, stepping: bool, log: &Logger) {
        let now = self.held_now();
        self.flown = std::mem::replace(&mut self.held, now);
        let truth = self.truth_inputs(io);
        let sensors = self.sensor_inputs(io);
        if self.source == Source::Automatic && stepping {
            self.source = if sensors.connected() { Source::Sensors } else { Source::Truth };
            log.category("logGuidance", Status::Ok, &match self.source {
                Source::Sensors => format!("t = {t:.2} s: the sensor inputs are connected: flying on the onboard navigation (nav.source −1)"),
                _ => format!("t = {t:.2} s: no sensor input connected: flying on the truth inputs (nav.source −1)"),
            });
        }
        let handed_over = self.onboard.is_some() || t > self.start_time + 0.5 * self.h_last;
        if self.source == Source::Sensors && handed_over {
            match self.onboard.as_mut() {
                None => {
                    let (rp, lp) = self.pads.clone();
                    let gnss = crate::navigation::GNSS_CLASSES[(io.integer(self.vars.sensing.gnss_class).max(0) as usize).min(crate::navigation::GNSS_CLASSES.len() - 1)];
                    self.onboard = Some(Onboard::start(t, &truth, rp, lp, self.settings.model.pad_alt, self.flown.separation, gnss));
                    log.category("logGuidance", Status::Ok, &format!("t = {t:.2} s: navigation started from the hand-over at {:.1} m altitude, mass {:.0} kg", truth.altitude, truth.mass));
                }
                Some(_) => {
                    let (aero_axial, flown) = (self.aero_axial_force(), self.flown);
                    let o = self.onboard.as_mut().expect("matched above");
                    o.step(&sensors, t, self.settings.thrust_min, aero_axial, flown)
                }
            }
            let o = self.onboard.as_mut().expect("started above");
            for e in o.navigator.take_events() {
                log.category("logGuidance", Status::Warning, &e);
            }
            self.measured = o.measured(&sensors);
        } else {
            self.measured = truth;
        }
    }

    /// The outputs visible now, which the plant holds over the coming interval (sensing::Held).
    fn held_now(&self) -> Held {
        Held { thrust: self.command.thrust, separation: self.command.separation, interval: self.h_last }
    }

    /// The onboard model's aerodynamic force along the thrust axis [N] at the last measured state
    /// (the start of the interval just flown): its drag, of the estimated scale in the estimated
    /// wind, on the body axis of the measured attitude.
    fn aero_axial_force(&self) -> f64 {
        let m = &self.measured;
        let drag = self.settings.model.drag_acceleration(&m.r_rp, &m.v_rp, 1.0);
        let axis = crate::air_data::flow_direction_rp(&AirData { alpha: 0.0, beta: 0.0, ..m.air }, &self.c_lr);
        (0..3).map(|i| drag[i] * axis[i]).sum()
    }

    fn vec3(io: &Store, h: &[RealVar; 6], offset: usize) -> [f64; 3] {
        [io.real(h[offset]), io.real(h[offset + 1]), io.real(h[offset + 2])]
    }

    /// Decide the command for the interval that follows the communication point `t`, after
    /// seeing from the measured attitude whether the loop that realises it is closed.
    fn decide(&mut self, io: &Store, t: f64, t_cmd: f64, stepping: bool, log: &Logger) {
        self.measure(io, t, stepping, log);
        let a = &self.vars.air_data;
        if let Some(departure) = self.attitude_loop.observe([io.real(a.roll), io.real(a.pitch), io.real(a.yaw)]) {
            log.category("logGuidance", Status::Ok, &format!("t = {t:.2} s: closed attitude loop (the measured attitude departs {:.2e}° from every recent command): the terminal descent assumes a {:.1} s attitude response{}", departure.to_degrees(), self.attitude_loop.tau(self.attitude_tau_setting), if self.flip1_auto { ", the flip after separation turns the way of the air" } else { "" }));
        }
        self.apply_attitude_loop();
        let recovery_mode = self.decide_command(io, t, t_cmd, log);
        self.attitude_loop.commanded([self.command.roll, self.command.pitch, self.command.yaw]);
        let mode = match self.seq.phase {
            Phase::RecoveryBurn => recovery_mode,
            Phase::Landed => Mode::Landed,
            _ => Mode::Inactive,
        };
        if let Some(line) = self.mode.update(mode, t) {
            log.category("logGuidance", Status::Ok, &line);
        }
    }

    /// The settings that follow from the attitude loop seen (the automatic `gui.attitude_tau` and
    /// `flip1.direction`): the one place they are resolved.
    fn apply_attitude_loop(&mut self) {
        self.settings.attitude_tau = self.attitude_loop.tau(self.attitude_tau_setting);
        if self.flip1_auto {
            self.profile.flip1_with_the_air = self.attitude_loop.closed;
        }
        self.profile.closed_attitude = self.attitude_loop.closed;
    }

    /// The command for the interval that follows the communication point `t`, and the recovery
    /// burn's command mode it flies (Inactive for the open-loop phases).
    fn decide_command(&mut self, io: &Store, t: f64, t_cmd: f64, log: &Logger) -> Mode {
        let mut events = Vec::new();
        if correction_burn_due(&self.profile, &self.seq, t_cmd) {
            self.plan_correction_burn(t, &mut events);
        }
        let m = self.measured;
        let v_lp = m.v_lp;
        let altitude = m.altitude;
        let open_loop = self.seq.update(&self.profile, t, t_cmd, v_lp, altitude, io.boolean(self.vars.inputs.touchdown), self.command.pitch, &mut events);
        for e in &events {
            log.category("logGuidance", Status::Ok, e);
        }
        let air = m.air;
        let nav = Nav { t, r: m.r_rp, v: m.v_rp, mass: m.mass };
        if estimation::scheduled(self.seq.phase) {
            self.estimates.update(&mut self.settings.model, &nav, &air, &m.f_rp, self.flown.thrust, &self.c_lr, self.h_last);
        }
        if let Some(c) = open_loop {
            let steering = if steered(&self.profile, &self.seq) {
                let (impact, mass) = self.predicted_impact(0.0);
                steer(&self.profile, &self.seq, impact, mass, &self.c_lr, v_lp, [m.air.roll, m.air.pitch, m.air.yaw])
            } else {
                Steering::NotSteered
            };
            self.command = match steering {
                Steering::NotSteered => c,
                Steering::Steered(steered) => steered,
                // cut off just now: the second flip's command
                Steering::CutOff(why) => {
                    let mut events = Vec::new();
                    self.seq.cut_boostback(&self.profile, t, v_lp, &mut events, why);
                    for e in &events {
                        log.category("logGuidance", Status::Ok, e);
                    }
                    let touchdown = io.boolean(self.vars.inputs.touchdown);
                    self.seq.update(&self.profile, t, t_cmd, v_lp, altitude, touchdown, self.command.pitch, &mut Vec::new()).unwrap_or(c)
                }
            };
            self.hover_held_since = None;
            return Mode::Inactive;
        }
        // Recovery burn: DESCENDO at gui.rate, commands from the accepted plan at every step.
        self.settings.unmodelled = [0.0; 3];
        if self.settings.attitude_tau > 0.0 {
            // the measured body axis (eq. 3's i_B in LP, C_BL's first row), in RP axes
            let b_lp = air_data::c_bl(air.roll, air.pitch, air.yaw)[0];
            let axis = onboard::apply_transposed(&self.c_lr, &b_lp);
            self.settings.body_axis = Some(axis);
            self.settings.steering_turn_max = crate::descendo::command::STEERING_TURN_RATE * self.h_last.max(0.0);
            // The terminal law's unmodelled acceleration, in closed attitude (a perfect plant's
            // thrust is along the command and its loops are stiff): sampled through the recovery
            // burn, so it has settled when the terminal law takes the stage.
            if self.seq.phase == Phase::RecoveryBurn {
                let model = self.settings.model.drag_acceleration(&nav.r, &nav.v, nav.mass);
                self.estimates.unmodelled.update(unmodelled_sample(&m.f_rp, self.flown.thrust, nav.mass, &axis, &model), self.h_last);
                self.settings.unmodelled = self.estimates.unmodelled.accel;
            }
        }
        if t >= self.next_solve - 1e-9 {
            let rate = io.real(self.vars.parameters.gui_rate);
            self.next_solve = t + 1.0 / rate;
            self.report = self.descendo.step(&self.settings, &nav);
            let status = if self.report.accepted { Status::Ok } else { Status::Warning };
            log.category("logSolver", status, &format!("t = {t:.2} s: {} ({} solves, {} iterations, {:.1} ms){}", self.report.message, self.report.solves, self.report.iterations, self.report.solve_time * 1e3, self.estimates.summary()));
        }
        // The commands act on the height above the ground (the plant's: altitude over the recovery
        // pad's), not on the flat RP frame's z, which the Earth's curvature puts 75 m above the
        // ground 31 km from the pad (a stage landing there on the terminal law would sink at v_td
        // from "z = 0"). Near the pad they agree within centimetres (8 cm at 1 km).
        let nav_cmd = Nav { r: [nav.r[0], nav.r[1], altitude - self.settings.model.pad_alt], ..nav };
        self.settings.hover_held_since = self.hover_held_since;
        let settings = self.descendo.effective(&self.settings);
        let mode;
        (self.command, mode) = recovery_command_in_mode(&settings, self.descendo.plan.as_ref(), self.descendo.burns.landing, &nav_cmd, t_cmd, v_lp, &self.c_lr, &self.command, self.mode.mode);
        self.hover_held_since = hover_held_off_since(&settings, &nav_cmd, self.hover_held_since);
        mode
    }

    /// The drag-only impact point of the navigated state (RP frame), aimed with
    /// `boostback.aim_drag_scale`, for the measured mass less `released` [kg] (the upper stages
    /// the navigation still counts); and that mass.
    fn predicted_impact(&self, released: f64) -> (Option<Impact>, f64) {
        let (r, v) = (self.measured.r_rp, self.measured.v_rp);
        let mass = (self.measured.mass - released).max(sc::DRY_MASS_KG);
        (predict_impact(r, v, mass, self.omega_rp, self.settings.model.pad_alt, self.profile.aim_drag_scale), mass)
    }

    /// DRL with `drl.correction_burn`, at separation: decide the correction burn (phases::
    /// boostback::correction_burn) from the predicted impact (logged). In closed attitude the
    /// burn's engine waits for the attitude it is steered at (boostback::wait_for_attitude).
    fn plan_correction_burn(&mut self, t: f64, log: &mut Vec<String>) {
        // the navigation reports the stack's mass until the plant has released the upper stages
        let released = match &self.onboard {
            // the estimate releases the upper stages at the separation command
            Some(o) if o.released => 0.0,
            _ if self.onboard.is_none() && t >= self.profile.separation => 0.0,
            _ => sc::UPPER_STAGES_MASS_KG,
        };
        let (impact, mass) = self.predicted_impact(released);
        let line;
        (self.seq.correction, line) = correction_burn(impact, self.profile.boostback_thrust, mass, &self.c_lr, self.measured.v_lp, self.profile.closed_attitude);
        log.push(line);
    }

    fn write_outputs(&self, io: &mut Store) {
        let o = &self.vars.outputs;
        io.set_real(o.thrust_cmd, self.command.thrust);
        io.set_real(o.roll_cmd, self.command.roll);
        io.set_real(o.pitch_cmd, self.command.pitch);
        io.set_real(o.yaw_cmd, self.command.yaw);
        io.set_boolean(o.separation_cmd, self.command.separation);
        io.set_integer(o.phase, self.seq.phase as i32);
        io.set_integer(o.socp_status, self.report.status);
        io.set_integer(o.socp_iterations, self.report.iterations as i32);
        io.set_real(o.socp_solve_time, self.report.solve_time);
        io.set_integer(o.socp_solves, self.descendo.solves as i32);
        let (prop, td) = self.descendo.plan.as_ref().map(|p| (p.propellant(), p.touchdown_time())).unwrap_or((0.0, 0.0));
        io.set_real(o.plan_propellant, prop);
        io.set_real(o.plan_touchdown_time, td);
        io.set_integer(self.vars.gui_mode, self.mode.mode.code());
        let m = &self.measured;
        let sigma = self.onboard.as_ref().filter(|_| self.source == Source::Sensors).map_or((0.0, 0.0, 0.0), |o| o.navigator.filter.sigmas());
        let nav = [m.r_rp[0], m.r_rp[1], m.r_rp[2], m.v_rp[0], m.v_rp[1], m.v_rp[2], m.altitude, m.mass, m.air.roll, m.air.pitch, m.air.yaw, sigma.0, sigma.1];
        for (v, x) in self.vars.sensing.nav.iter().zip(nav) {
            io.set_real(*v, x);
        }
        io.set_integer(self.vars.sensing.nav_active, (self.source == Source::Sensors && self.onboard.is_some()) as i32);
    }
}

/// A pad frame from its parameters (deg, m).
fn pad_frame(lat_deg: f64, lon_deg: f64, alt: f64, azimuth_deg: f64) -> PadFrame {
    PadFrame::new(Geodetic { lat: lat_deg.to_radians(), lon: lon_deg.to_radians(), alt }, azimuth_deg.to_radians())
}

fn idle_report() -> Report {
    Report { status: -1, iterations: 0, solve_time: 0.0, solves: 0, accepted: false, message: "not run yet".into(), virtual_control: 0.0 }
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
            stop_time: 450.0,
            can_handle_variable_communication_step_size: true,
            log_categories: &[
                ("logGuidance", "Phase changes and guidance events"),
                ("logSolver", "DESCENDO solves: status, iterations, rejected solutions and why"),
            ],
            documentation: || include_str!("../doc/guidance.html").into(),
        }
    }

    fn declare(d: &mut Declarations) -> Result<Vars, DeclError> {
        Ok(Vars { inputs: declare_inputs(d)?, outputs: declare_outputs(d)?, parameters: declare_parameters(d)?, air_data: declare_air_data(d)?, robustness: declare_robustness(d)?, gui_mode: d.integer_var(d.real("gui.mode", Causality::Output, Variability::Discrete).describe(&Mode::description()))?, sensing: declare_sensing(d)? })
    }

    fn instantiate(_ctx: &InstanceContext, vars: &Vars, _log: &Logger) -> Result<Self, String> {
        let seq = Sequencer::new(Phase::Ascent, 0.0);
        Ok(RlvGuidance {
            vars: vars.clone(),
            settings: Settings::default(),
            profile: Profile { mission: Mission::Rtls, meco: 110.0, separation: 112.0, flip1_rate: 0.0, flip2_rate: 0.0, boostback_thrust: 0.0, boostback_duration: 0.0, boostback_pitch: 0.0, boostback_yaw: 0.0, boostback_closed_loop: false, h_s: 0.0, flip1_with_the_air: false, drl_correction: false, closed_attitude: false, aim_drag_scale: 1.0 },
            c_lr: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            seq,
            descendo: Descendo::default(),
            command: Command { thrust: 0.0, roll: PI, pitch: PI / 2.0, yaw: 0.0, separation: false },
            report: idle_report(),
            next_solve: f64::NEG_INFINITY,
            h_last: 0.01,
            configured: false,
            estimates: Estimates { wind_on: sc::GUI_WIND_ESTIMATION, drag_on: sc::GUI_DRAG_ESTIMATION, lift_on: sc::GUI_LIFT_ESTIMATION, ..Estimates::default() },
            omega_rp: [0.0; 3],
            attitude_loop: AttitudeLoop::default(),
            attitude_tau_setting: sc::GUI_ATTITUDE_TAU_S,
            flip1_auto: sc::FLIP1_DIRECTION == 2,
            mode: ModeLatch::default(),
            hover_held_since: None,
            source: Source::Automatic,
            held: Held::default(),
            flown: Held::default(),
            onboard: None,
            measured: Measured { r_rp: [0.0; 3], v_rp: [0.0; 3], v_lp: [0.0; 3], altitude: 0.0, mass: 0.0, f_rp: [0.0; 3], air: AirData { mach: 0.0, alpha: 0.0, beta: 0.0, roll: PI, pitch: PI / 2.0, yaw: 0.0, angle_sigma: 0.0 } },
            start_time: 0.0,
            pads: (pad_frame(sc::LP_LAT_DEG, sc::LP_LON_DEG, sc::LP_ALT_M, sc::LP_AZIMUTH_DEG), pad_frame(sc::LP_LAT_DEG, sc::LP_LON_DEG, sc::LP_ALT_M, sc::LP_AZIMUTH_DEG)),
        })
    }

    fn exit_initialization(&mut self, io: &mut Store, experiment: &Experiment, log: &Logger) -> Result<(), String> {
        let t0 = experiment.start_time;
        self.attitude_loop = AttitudeLoop::default();
        self.mode = ModeLatch { mode: Mode::Inactive, since: t0 };
        self.hover_held_since = None;
        self.configure(io)?;
        let phase = Phase::from_code(io.integer(self.vars.parameters.init_phase)).ok_or("init.phase must be 0..7")?;
        self.seq = Sequencer::new(phase, t0);
        self.descendo = Descendo::default();
        self.estimates.wind = WindEstimate::default();
        self.estimates.unmodelled = UnmodelledAcceleration::default();
        self.settings.model.wind = self.estimates.wind.wind;
        self.report = idle_report();
        self.next_solve = f64::NEG_INFINITY;
        self.command = Command { thrust: 0.0, roll: PI, pitch: if phase == Phase::Ascent { PI / 2.0 } else { self.seq.flip_from }, yaw: 0.0, separation: phase > Phase::CoastToSeparation };
        self.h_last = Self::info().step_size;
        self.source = Source::from_code(io.integer(self.vars.sensing.nav_source));
        self.onboard = None;
        self.start_time = t0;
        self.decide(io, t0, t0 + 0.5 * self.h_last, false, log);
        self.write_outputs(io);
        Ok(())
    }

    fn do_step(&mut self, io: &mut Store, t: f64, h: f64, log: &Logger) -> StepResult {
        if !self.configured {
            if let Err(e) = self.configure(io) {
                return StepResult::Error(format!("restored parameters are inconsistent: {e}"));
            }
        }
        self.h_last = h;
        // The outputs after this step are held over [t + h, t + 2h]: decide for its middle.
        self.decide(io, t, t + 1.5 * h, true, log);
        if !(self.command.thrust.is_finite() && self.command.pitch.is_finite() && self.command.yaw.is_finite()) {
            return StepResult::Discard { message: format!("guidance produced a non-finite command at t = {t}"), last_successful_time: t };
        }
        self.write_outputs(io);
        StepResult::Ok
    }

    fn save_state(&self, w: &mut StateWriter) {
        w.i32(self.seq.phase as i32);
        w.f64s(&[self.seq.phase_start, self.seq.flip_from, self.command.thrust, self.command.roll, self.command.pitch, self.command.yaw, self.next_solve, self.h_last]);
        w.bool(self.command.separation);
        w.i32(self.report.status);
        w.u32(self.report.iterations);
        w.f64(self.report.solve_time);
        w.u32(self.descendo.solves);
        w.u32(self.descendo.steps);
        w.bool(self.descendo.burns.landing);
        w.u32(self.descendo.burns.lit);
        w.bool(self.descendo.plan.is_some());
        if let Some(p) = &self.descendo.plan {
            w.f64s(&p.t);
            w.f64s(&p.mass);
            w.f64s(&p.sigma);
            for v in [&p.w, &p.r, &p.v, &p.lift] {
                w.f64s(&v.iter().flatten().copied().collect::<Vec<_>>());
            }
        }
        w.f64s(&self.estimates.wind.wind);
        w.bool(self.estimates.wind.initialised);
        w.f64(self.descendo.t_f_shift);
        w.f64(self.estimates.drag.scale);
        w.bool(self.estimates.drag.initialised);
        w.f64(self.seq.flip_sign);
        w.bool(self.seq.correction.is_some());
        w.f64(self.seq.correction.unwrap_or(0.0));
        w.f64(self.estimates.lift.scale);
        w.bool(self.estimates.lift.initialised);
        w.u32(self.descendo.socp1_first_steps);
        w.bool(self.attitude_loop.closed);
        w.u32(self.attitude_loop.points);
        w.f64s(&self.attitude_loop.recent.iter().flatten().copied().collect::<Vec<_>>());
        w.i32(self.mode.mode.code());
        w.f64(self.mode.since);
        w.i32(self.source.code());
        w.f64(self.start_time);
        for c in [self.held, self.flown] {
            w.f64s(&[c.thrust, c.interval]);
            w.bool(c.separation);
        }
        w.bool(self.onboard.is_some());
        if let Some(o) = &self.onboard {
            o.navigator.save(w);
            let (m, p) = (&o.mass, &o.mass.p);
            w.f64s(&[m.mass, m.scale, m.flow, m.floor, p[(0, 0)], p[(0, 1)], p[(0, 2)], p[(1, 1)], p[(1, 2)], p[(2, 2)]]);
            w.bool(o.released);
        }
        w.f64s(&self.estimates.unmodelled.accel);
        w.bool(self.estimates.unmodelled.initialised);
        w.bool(self.hover_held_since.is_some());
        w.f64(self.hover_held_since.unwrap_or(0.0));
    }

    fn load_state(&mut self, r: &mut StateReader) -> Result<(), StateError> {
        let phase = Phase::from_code(r.i32()?).ok_or_else(|| StateError("invalid guidance phase in state".into()))?;
        let f = r.f64s_exact(8)?;
        let separation = r.bool()?;
        let status = r.i32()?;
        let iterations = r.u32()?;
        let solve_time = r.f64()?;
        let (solves, steps) = (r.u32()?, r.u32()?);
        let burns = Burns { landing: r.bool()?, lit: r.u32()? };
        if burns.lit > MAX_RECOVERY_BURNS {
            return Err(StateError(format!("{} recovery burns in state, at most {MAX_RECOVERY_BURNS}", burns.lit)));
        }
        let plan = if r.bool()? {
            let n = r.u64()? as usize;
            let mut t = Vec::with_capacity(n);
            for _ in 0..n {
                t.push(r.f64()?);
            }
            let mass = r.f64s_exact(n)?;
            let sigma = r.f64s_exact(n)?;
            let mut tri = || -> Result<Vec<[f64; 3]>, StateError> { Ok(r.f64s_exact(3 * n)?.chunks(3).map(|c| [c[0], c[1], c[2]]).collect()) };
            let (w, rr, v) = (tri()?, tri()?, tri()?);
            if n < 2 || t.windows(2).any(|p| !(p[1] > p[0])) {
                return Err(StateError("guidance plan times in state are not increasing".into()));
            }
            let lift = tri()?;
            Some(Plan { t, w, r: rr, v, mass, sigma, lift })
        } else {
            None
        };
        let wind = r.f64s_exact(3)?;
        let wind_initialised = r.bool()?;
        let t_f_shift = r.f64()?;
        let drag_scale = r.f64()?;
        let drag_initialised = r.bool()?;
        let flip_sign = r.f64()?;
        if flip_sign != 1.0 && flip_sign != -1.0 {
            return Err(StateError(format!("flip direction {flip_sign} in state is not ±1")));
        }
        let (has_correction, correction_pitch) = (r.bool()?, r.f64()?);
        let (lift_scale, lift_initialised) = (r.f64()?, r.bool()?);
        let socp1_first_steps = r.u32()?;
        let (loop_closed, loop_points) = (r.bool()?, r.u32()?);
        let recent = r.u64()? as usize;
        if recent % 3 != 0 || recent > 3 * crate::attitude_loop::HISTORY {
            return Err(StateError(format!("{recent} recent attitude-command values in state, a multiple of 3 up to {}", 3 * crate::attitude_loop::HISTORY)));
        }
        let recent = (0..recent).map(|_| r.f64()).collect::<Result<Vec<f64>, StateError>>()?;
        if !recent.iter().all(|x| x.is_finite()) {
            return Err(StateError("recent attitude commands in state are not finite".into()));
        }
        let mode = Mode::from_code(r.i32()?).ok_or_else(|| StateError("invalid gui.mode in state".into()))?;
        let mode_since = r.f64()?;
        let source = Source::from_code(r.i32()?);
        let start_time = r.f64()?;
        if !start_time.is_finite() {
            return Err(StateError("start time in state is not finite".into()));
        }
        let mut held = [Held::default(); 2];
        for c in held.iter_mut() {
            let f = r.f64s_exact(2)?;
            if !(f[0] >= 0.0 && f[0].is_finite() && f[1] >= 0.0 && f[1].is_finite()) {
                return Err(StateError(format!("held command in state ({} N over {} s) is not a thrust over an interval", f[0], f[1])));
            }
            *c = Held { thrust: f[0], interval: f[1], separation: r.bool()? };
        }
        let onboard = if r.bool()? {
            let navigator = crate::navigation::Navigator::load(r)?;
            use crate::navigation::mass::{FACTOR_MAX, FACTOR_MIN, MassEstimate};
            let m = r.f64s_exact(10)?;
            let p = nalgebra::Matrix3::new(m[4], m[5], m[6], m[5], m[7], m[8], m[6], m[8], m[9]);
            let factors = (FACTOR_MIN..=FACTOR_MAX).contains(&m[1]) && (FACTOR_MIN..=FACTOR_MAX).contains(&m[2]);
            if !m.iter().all(|x| x.is_finite()) || m[0] < 0.0 || m[3] < 0.0 || !factors || p[(0, 0)] < 0.0 || p[(1, 1)] < 0.0 || p[(2, 2)] < 0.0 {
                return Err(StateError("mass estimate in state is not a mass, a thrust scale, a flow factor and their covariance".into()));
            }
            Some(Onboard { navigator, mass: MassEstimate { mass: m[0], scale: m[1], flow: m[2], floor: m[3], p }, released: r.bool()? })
        } else {
            None
        };
        let unmodelled = r.f64s_exact(3)?;
        let unmodelled = UnmodelledAcceleration { accel: [unmodelled[0], unmodelled[1], unmodelled[2]], initialised: r.bool()? };
        if !unmodelled.is_valid() {
            return Err(StateError(format!("unmodelled-acceleration estimate {:?} m/s² in state is not finite or beyond its bound", unmodelled.accel)));
        }
        let (held_off, held_since) = (r.bool()?, r.f64()?);
        if !held_since.is_finite() {
            return Err(StateError(format!("hover held-off time {held_since} in state is not finite")));
        }
        if !mode_since.is_finite() {
            return Err(StateError(format!("mode entry time {mode_since} in state is not finite")));
        }
        if socp1_first_steps > SOCP1_FIRST_STEPS {
            return Err(StateError(format!("{socp1_first_steps} SOCP 1-first steps in state, at most {SOCP1_FIRST_STEPS}")));
        }
        if !(LATERAL_SCALE_MIN..=LATERAL_SCALE_MAX).contains(&lift_scale) {
            return Err(StateError(format!("lateral-force scale {lift_scale} in state is outside [{LATERAL_SCALE_MIN}, {LATERAL_SCALE_MAX}]")));
        }
        if correction_pitch != 0.0 && correction_pitch != PI {
            return Err(StateError(format!("correction-burn pitch {correction_pitch} rad in state is neither 0 nor π")));
        }
        if !(SCALE_MIN..=SCALE_MAX).contains(&drag_scale) && drag_scale != 1.0 {
            return Err(StateError(format!("drag scale {drag_scale} in state is outside [{SCALE_MIN}, {SCALE_MAX}]")));
        }
        if !(t_f_shift.abs() <= 2_000.0) {
            return Err(StateError(format!("touchdown-time shift {t_f_shift} s in state is not a time")));
        }
        if !f[..6].iter().chain([f[7], solve_time].iter()).chain(wind.iter()).all(|x| x.is_finite()) {
            return Err(StateError("non-finite guidance state".into()));
        }
        self.estimates.wind = WindEstimate { wind: [wind[0], wind[1], wind[2]], initialised: wind_initialised };
        self.seq = Sequencer { phase, phase_start: f[0], flip_from: f[1], flip_sign, correction: has_correction.then_some(correction_pitch) };
        self.command = Command { thrust: f[2], roll: f[3], pitch: f[4], yaw: f[5], separation };
        self.next_solve = f[6];
        self.h_last = f[7];
        self.report = Report { status, iterations, solve_time, solves: 0, accepted: status <= 1, message: String::new(), virtual_control: 0.0 };
        self.descendo = Descendo { plan, solves, steps, burns, t_f_shift, socp1_first_steps };
        self.estimates.drag = AeroScale { scale: drag_scale, initialised: drag_initialised };
        self.estimates.lift = AeroScale { scale: lift_scale, initialised: lift_initialised };
        self.estimates.unmodelled = unmodelled;
        self.mode = ModeLatch { mode, since: mode_since };
        self.hover_held_since = held_off.then_some(held_since);
        self.source = source;
        self.onboard = onboard;
        self.start_time = start_time;
        [self.held, self.flown] = held;
        self.attitude_loop = AttitudeLoop { recent: recent.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(), points: loop_points, closed: loop_closed };
        self.configured = false;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::adapter::{describe, start_store};

    fn initialised(stop_time: Option<f64>) -> (RlvGuidance, Store, Logger) {
        let d = describe::<RlvGuidance>().unwrap();
        let mut io = start_store(&d);
        let log = Logger::silent(&[]);
        let ctx = InstanceContext { instance_name: "g".into(), resource_dir: None, visible: false };
        let mut m = RlvGuidance::instantiate(&ctx, &d.vars, &log).unwrap();
        m.exit_initialization(&mut io, &Experiment { start_time: 0.0, stop_time }, &log).unwrap();
        (m, io, log)
    }

    /// No behaviour depends on the experiment's stop time (issue #26): the latest touchdown is the
    /// mission parameter `gui.touchdown_latest`, the same whatever stop time the importer sets.
    #[test]
    fn the_latest_touchdown_is_a_parameter_not_the_stop_time() {
        for stop in [None, Some(400.0), Some(2000.0)] {
            assert_eq!(initialised(stop).0.settings.touchdown_latest, sc::GUI_TOUCHDOWN_LATEST_S);
        }
    }

    fn saved(m: &RlvGuidance) -> Vec<u8> {
        let mut w = StateWriter::new();
        m.save_state(&mut w);
        w.into_payload()
    }

    /// The hover's held-off clock is part of the state: a state with it set restores it, one
    /// without it restores None, and a clock that is not a time is refused.
    #[test]
    fn the_hover_clock_round_trips_and_a_bad_one_is_refused() {
        let (mut m, _, _) = initialised(None);
        for clock in [Some(412.5), None] {
            m.hover_held_since = clock;
            let blob = saved(&m);
            let (mut other, _, _) = initialised(None);
            other.hover_held_since = Some(1.0);
            other.load_state(&mut StateReader::new(&blob)).unwrap();
            assert_eq!(other.hover_held_since, clock);
            assert_eq!(saved(&other), blob);
        }
        m.hover_held_since = Some(f64::NAN);
        let (mut other, _, _) = initialised(None);
        assert!(other.load_state(&mut StateReader::new(&saved(&m))).unwrap_err().0.contains("held-off"));
    }
}
