//! DESCENDO's settings (RlvGuidance's start values, `crate::scenario`) and the plan-freeze rule.

use super::model::{Nav, OnboardModel};
use crate::scenario as sc;

/// Terminal sink-rate envelope of the terminal descent law: the descent is no faster than
/// v_td + h/τ (spec/descendo.md §16). τ [s]. Assumed: 1 s, an exponential approach whose
/// deceleration v/τ stays within the plan's thrust (20 m/s² at 20 m/s, against 64 m/s² of
/// T_max,plan/m at the RTLS touchdown mass) and whose last 20 m take ≈ 4 s, fed back, in place of
/// the frozen plan's open-loop last-second full-thrust stop, where a 1 % thrust error alone is
/// ≈ 1 m/s at touchdown. (Tried as a constraint of the plans too, at the nodes: with Δt ≈ 1.6 s
/// against τ = 1 s the first-order hold cannot follow the exponential, the replays drifted 30 m
/// off and from h ≈ 8 km every plan was rejected.)
pub const SINK_TAU_S: f64 = 1.0;

/// SOCP 2 passes on the first guidance step: at least five, since the first step has no previous
/// plan to linearise the drag about (spec/descendo.md §5).
pub fn first_step_passes(passes: usize) -> usize {
    passes.max(5)
}

/// spec/descendo.md §8: the plan is frozen (no more solves) once t_go < 2 s or h < FROZEN_HEIGHT_M,
/// where re-solving with Δt → 0 is ill-conditioned.
pub fn plan_frozen(s: &Settings, nav: &Nav) -> bool {
    s.t_f - nav.t < 2.0 || nav.r[2] < FROZEN_HEIGHT_M
}

/// The height above the pad below which the plan is frozen [m] (spec/descendo.md §8).
pub const FROZEN_HEIGHT_M: f64 = 20.0;

/// Tunable settings; the defaults are RlvGuidance's start values (`scenario`).
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    pub nodes: usize,
    /// SOCP 2 passes per guidance step (NP) and on the first step.
    pub passes: usize,
    pub passes_first: usize,
    /// Below this altitude SOCP 2 is skipped [m].
    pub h_p: f64,
    pub w_eta: f64,
    pub w_nu: f64,
    pub w_vz: f64,
    /// SOCP 1 relaxation of the final vertical speed [m/s].
    pub v_relax: f64,
    /// Planned touchdown speed [m/s].
    pub v_td: f64,
    /// Floor of the flight-path cone half-angle [rad].
    pub gamma_min: f64,
    /// The flight-path cone also contains the stage's straight-line path over this time ahead
    /// [s] (`flight_path_cone_angle`; `gui.cone_lookahead`); 0: through the current position
    /// only, the paper's cone.
    pub cone_lookahead: f64,
    pub max_iter: u32,
    pub dry_mass: f64,
    pub isp: f64,
    pub thrust_min: f64,
    pub thrust_max: f64,
    pub tilt_max: f64,
    pub thrust_rate_max: f64,
    /// Planned touchdown time t_f [s, absolute].
    pub t_f: f64,
    /// The onboard model the plans and the commands fly: pad altitude, wind, drag and
    /// lateral-force scales (`model::OnboardModel`).
    pub model: OnboardModel,
    /// Acceptance: Σ‖ν‖ [m/s], relaxation gap [m/s²], replay miss [m] and speed error [m/s].
    pub nu_tol: f64,
    pub gap_tol: f64,
    pub replay_position_tol: f64,
    pub replay_velocity_tol: f64,
    /// Largest angle between thrust and the retrograde direction [rad] (see `Problem::incidence`),
    /// applied where the reference dynamic pressure exceeds `incidence_min_q` [Pa].
    pub incidence_max: f64,
    pub incidence_min_q: f64,
    /// Largest body tilt from retrograde used for aerodynamic steering [rad].
    pub steering_tilt_max: f64,
    /// Guidance period 1/f_gui [s] (an ignition within it is committed).
    pub guidance_period: f64,
    /// Above h_P, start the SOCP 2 passes from the held plan instead of from SOCP 1.
    pub warm_start: bool,
    /// Retry a failed step with a later t_f (`Descendo::step_to_t_f`).
    pub adapt_t_f: bool,
    /// Time constant of the terminal descent's sink-rate envelope v_td + h/τ [s]
    /// (`terminal::terminal_acceleration`).
    pub sink_tau: f64,
    /// Response time of the attitude loop that realises the commands [s] (`gui.attitude_tau`):
    /// 0 for perfect attitude (the paper's), the closed-attitude controller's ≈ 1/ω otherwise.
    pub attitude_tau: f64,
    /// The body axis as measured (RP frame, unit), where the attitude is not perfect
    /// (attitude_tau > 0): the direction the thrust actually has.
    pub body_axis: Option<[f64; 3]>,
    /// The largest turn of the steering command from the previous command [rad] (closed attitude:
    /// `STEERING_TURN_RATE` over the communication step; infinite in perfect attitude).
    pub steering_turn_max: f64,
    /// The acceleration the onboard model leaves out [m/s², RP] (crate::unmodelled_acceleration),
    /// which the terminal law compensates in its horizontal channel: the estimate in closed
    /// attitude, zero in perfect attitude (whose stiffer loops leave a few decimetres of it).
    pub unmodelled: [f64; 3],
    /// Since when [s, absolute] the terminal hover has held the stage off the pad without it
    /// moving (`terminal::hover_held_off_since`), kept across steps by the FMU; None while it moves.
    pub hover_held_since: Option<f64>,
    /// Correct the SOCP 2 passes' discretisation by the defects of the nonlinear dynamics along
    /// the iterate (`discretisation_defects`); false: the paper's trapezoidal rule alone.
    pub defect_correction: bool,
    /// The latest time the stage may touch down [s, absolute] (`gui.touchdown_latest`): a mission
    /// parameter, the pad's window, never the experiment's stop time. The planned touchdown time
    /// stays `ladder::T_F_TERMINAL_S` before it and the terminal hover ends in time for it
    /// (`terminal::terminal_acceleration`).
    pub touchdown_latest: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            nodes: sc::GUI_NODES as usize,
            passes: sc::GUI_ITERATIONS as usize,
            passes_first: first_step_passes(sc::GUI_ITERATIONS as usize),
            h_p: sc::GUI_H_P_M,
            w_eta: sc::GUI_TRUST_WEIGHT,
            w_nu: 100.0,
            w_vz: 10.0,
            v_relax: 10.0,
            v_td: 0.5,
            gamma_min: 5f64.to_radians(),
            cone_lookahead: sc::GUI_CONE_LOOKAHEAD_S,
            max_iter: 100,
            dry_mass: sc::DRY_MASS_KG,
            isp: sc::ISP_S,
            thrust_min: sc::GUI_THRUST_MIN_N,
            thrust_max: sc::GUI_THRUST_MAX_N,
            tilt_max: sc::GUI_TILT_MAX_DEG.to_radians(),
            thrust_rate_max: sc::GUI_THRUST_RATE_MAX_N_S,
            t_f: sc::T_F_S,
            model: OnboardModel::default(),
            nu_tol: 0.05,
            gap_tol: 0.01,
            replay_position_tol: 10.0,
            replay_velocity_tol: 1.0,
            incidence_max: 2f64.to_radians(),
            incidence_min_q: 1e3,
            steering_tilt_max: sc::GUI_STEERING_TILT_MAX_DEG.to_radians(),
            guidance_period: 1.0 / sc::GUI_RATE_HZ,
            warm_start: sc::GUI_WARM_START,
            adapt_t_f: sc::GUI_ADAPT_T_F,
            sink_tau: SINK_TAU_S,
            attitude_tau: 0.0,
            body_axis: None,
            steering_turn_max: f64::INFINITY,
            unmodelled: [0.0; 3],
            hover_held_since: None,
            defect_correction: sc::GUI_DEFECT_CORRECTION,
            touchdown_latest: sc::GUI_TOUCHDOWN_LATEST_S,
        }
    }
}

