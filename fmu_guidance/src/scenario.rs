//! Scenario and guidance defaults of RlvGuidance: the nominal RTLS mission (DESIGN.md §4–§6,
//! spec/descendo.md §10). Each value has its unit and source; these are the FMU's start values.

/// Launch pad geodetic latitude [deg] (Kourou). spec/plant.md §6b/§7.
pub const LP_LAT_DEG: f64 = 5.2;
/// Launch pad longitude [deg]. spec/plant.md §6b/§7.
pub const LP_LON_DEG: f64 = -52.8;
/// Launch pad altitude [m]. spec/plant.md §6b.
pub const LP_ALT_M: f64 = 0.0;
/// Launch azimuth χ [deg]. Paper §2.1.
pub const LP_AZIMUTH_DEG: f64 = -0.02;
/// Recovery guidance start altitude h_s [m]. Paper §3.
pub const H_S_M: f64 = 25_000.0;
/// Planned touchdown time t_f [s]. DESIGN.md §6.
pub const T_F_S: f64 = 390.0;
/// Latest touchdown time of the mission [s] (`gui.touchdown_latest`, descendo::guidance::
/// Settings::touchdown_latest): the planned touchdown time stays 10 s before it (neither the raise
/// to the earliest touchdown nor the t_f retries pass it) and the terminal hover ends in time to be
/// down by it. A mission parameter (the pad's window), never the experiment's stop time, which no
/// vehicle knows (issue #26). Assumed: 450 s, the RTLS t_f of 390 s plus a minute, the time the
/// shipped scenarios end; for the DRL (t_f 384 s) it leaves a minute too.
pub const GUI_TOUCHDOWN_LATEST_S: f64 = 450.0;
/// Guidance rate [Hz]. spec/descendo.md §10 (1 Hz).
pub const GUI_RATE_HZ: f64 = 1.0;
/// Discretisation nodes N. spec/descendo.md §10.
pub const GUI_NODES: i32 = 50;
/// SOCP 2 passes NP. spec/descendo.md §10.
pub const GUI_ITERATIONS: i32 = 3;
/// Altitude below which SOCP 2 is skipped, h_P [m]. spec/descendo.md §10.
pub const GUI_H_P_M: f64 = 500.0;
/// Trust-region weight w_eta (scaled). spec/descendo.md §10.
pub const GUI_TRUST_WEIGHT: f64 = 1.0;
/// Start the SOCP 2 passes of a guidance step from the held plan (assumed: the paper's Fig. 4
/// seeds them with SOCP 1 at every step; the held plan is the previous step's converged
/// solution, which halves the SOCPs per step and lands closer to t_f — issue #4's notes).
pub const GUI_WARM_START: bool = true;
/// Estimate the wind from the air data and fly the onboard drag model in it (crate::air_data).
/// Default on: the recovery is flown in the wind it meets, not in still air (issue #12).
pub const GUI_WIND_ESTIMATION: bool = true;
/// Raise t_f to the earliest touchdown the onboard model allows, and retry a guidance step that
/// fails above h_P with t_f later, keeping the first that succeeds (descendo::ladder's
/// TouchdownWindow: steps of T_F_STEP_S, at most T_F_RETRY_SPAN_S past the later of the two). Default on: a
/// fixed absolute t_f does not survive a drag dispersion of ±30 % (issue #12); off, t_f is the
/// paper's constant.
pub const GUI_ADAPT_T_F: bool = true;
/// Scale the onboard drag model by the drag sensed through the specific force
/// (crate::drag_estimate; needs the wind estimate, the drag acts on the air-relative velocity).
/// Default on (the robust configuration, issue #26): a C_A or density error of 15 % (1σ, spec/plant.md
/// §11) moves the stage's arrival by kilometres, which no plan flown with the nominal drag makes
/// up; on the nominal RTLS the estimate settles at 0.99 (the onboard C_D table against the
/// plant's C_A tables). The paper's model: `examples/scenarios/rtls_paper.json` sets it false.
pub const GUI_DRAG_ESTIMATION: bool = true;
/// Estimate the lateral aerodynamic force's scale from the sensed specific force
/// (`gui.lift_estimation`, crate::drag_estimate::lateral_scale_sample). Default on (issue #26): with
/// the plant's normal force dispersed by 15 % (1σ) the onboard model's can be a third off, and the
/// plans and the command then steer with the force the stage has. The paper's model: false.
pub const GUI_LIFT_ESTIMATION: bool = true;
/// Response time of the attitude loop the commands go through [s] (`gui.attitude_tau`). Default
/// −1, automatic (issue #26): 0 (perfect attitude, the paper's assumption and the plant's
/// attitude_mode 0) while the measured attitude repeats the commands, and
/// crate::attitude_loop::CLOSED_LOOP_TAU_S = 0.4 s once it departs from them (the plant's closed
/// attitude with RlvControl, whose bandwidth is 2–3 rad/s at the landing): the terminal law's
/// horizontal loops are then slowed below the attitude loop's, and its thrust is sized on the
/// measured body axis (descendo::command, issue #13). A value ≥ 0 is used as it is.
pub const GUI_ATTITUDE_TAU_S: f64 = -1.0;
/// Planned thrust bounds [N]. DESIGN.md §6.
pub const GUI_THRUST_MIN_N: f64 = 3.0e3;
pub const GUI_THRUST_MAX_N: f64 = 3.0e5;
/// Thrust tilt from vertical [deg]. DESIGN.md §6.
pub const GUI_TILT_MAX_DEG: f64 = 45.0;
/// Largest body tilt from retrograde the recovery burn steers with where the dynamic pressure
/// exceeds 1 kPa [deg] (descendo::settings::Settings::steering_tilt_max). Assumed: 15° (issue #26);
/// the stage's aerodynamic model covers 0–180° and its lateral force rises steeply with the tilt
/// (1.7× from 10° to 15°, the cross-flow), so this is a design choice, not a validity limit: 10°
/// (the nominal missions' first tuning, `rtls_paper.json`) leaves the stage short of lateral
/// authority where the dispersed plant gives 15 % (1σ) less normal force than modelled.
pub const GUI_STEERING_TILT_MAX_DEG: f64 = 15.0;
/// Correct the SOCP 2 passes' discretisation with the nonlinear dynamics' defects along the
/// iterate (`gui.defect_correction`, descendo::guidance::discretisation_defects).
pub const GUI_DEFECT_CORRECTION: bool = true;
/// Look-ahead of SOCP 2's flight-path cone [s] (`gui.cone_lookahead`,
/// descendo::guidance::flight_path_cone_angle): the cone contains the stage's straight-line path
/// over this time as well as its position. Default 5 s (issue #12, the default since issue #26; 0 is
/// the paper's cone through the current position, `rtls_paper.json`): about the time the recovery burn's
/// lateral authority (a few m/s² of aerodynamic steering at 4 kPa) needs to take out the
/// closing-rate deficit a severe gust leaves (5–15 m/s): on the eight failures of 300
/// rtls_recovery runs, 5 s landed five, 10 s four, no cone at all three.
pub const GUI_CONE_LOOKAHEAD_S: f64 = 5.0;
/// Thrust-rate limit [N/s]: assumed 0.5 T_max,plan per second (spec/descendo.md §10, Ṫ_max ≈ 0.5 T_max/s).
pub const GUI_THRUST_RATE_MAX_N_S: f64 = 1.5e5;
/// Dry mass of the recovered stage as the plan knows it [kg]: the dry stage of paper Tab. 1b
/// (spec/plant.md §2, 2 750 kg), the propellant floor of SOCP 1/2 (z ≥ ln(m_dry/m)).
pub const DRY_MASS_KG: f64 = 2_750.0;
/// Mass released at separation as the guidance knows it [kg]: the upper stages and payload of
/// paper Tab. 1 (DESIGN.md §5, 43 t; the plant's vehicle::PAYLOAD). The DRL correction burn
/// predicts the impact point at separation with the stage's mass (measured mass less this) while
/// the navigation still reports the stack's.
pub const UPPER_STAGES_MASS_KG: f64 = 43_000.0;
/// Specific impulse as the plan knows it [s]. DESIGN.md §6 (282 s at every altitude).
pub const ISP_S: f64 = 282.0;
/// Boostback burn: 600 kN for 30 s at θ = 180°, ψ = 0. Paper §2 / spec/plant.md §8.
pub const BOOSTBACK_THRUST_N: f64 = 600e3;
pub const BOOSTBACK_DURATION_S: f64 = 30.0;
pub const BOOSTBACK_PITCH_DEG: f64 = 180.0;
pub const BOOSTBACK_YAW_DEG: f64 = 0.0;
/// Closed-loop boostback (phases::boostback). Default on (issue #26): the paper's fixed 30 s burn
/// (`rtls_paper.json`) lets the ascent's dispersions through to h_s (a 1 % thrust error alone moves
/// the impact point by kilometres) and, in closed attitude, the burn starts while the stage still
/// settles from the flip.
pub const BOOSTBACK_CLOSED_LOOP: bool = true;
/// Flip rates [deg/s]. spec/plant.md §7 ([OWN]: 15 and 2 deg/s).
pub const FLIP1_RATE_DEG_S: f64 = 15.0;
pub const FLIP2_RATE_DEG_S: f64 = 2.0;
/// The flip after separation: 0 nose up (the paper's), 1 the way the air turns the stage
/// (phases::Profile::flip1_with_the_air, issue #13), 2 automatic (default, issue #26): the way of
/// the air where the attitude loop is seen closed (crate::attitude_loop; after separation the
/// statically unstable stage turns nose down as the air drives it, fins good for ≈ 10° of
/// incidence at 1.5 kPa against its aerodynamic moment), nose up in perfect attitude, where the air
/// turns nothing.
pub const FLIP1_DIRECTION: i32 = 2;
/// The DRL's closed-loop correction burn after separation (phases::boostback). Default on (issue
/// #26): the open-loop ascent's 1 % thrust error alone moves the DRL impact point 10–30 km, beyond
/// what the recovery burn can fly out; the paper's DRL has no burn before h_s (false).
pub const DRL_CORRECTION_BURN: bool = true;
/// The drag factor the closed-loop boostback and correction burn aim with
/// (phases::Profile::aim_drag_scale). Default 1.3 (issue #12, the default since issue #26): the
/// recovery burn can brake a long arrival but not stretch a short one, so the cut-off is aimed for
/// 2σ more drag than modelled (C_A 15 % and density ±15 %, spec/plant.md §11); 1 aims with the
/// nominal model (`rtls_paper.json`).
pub const BOOSTBACK_AIM_DRAG_SCALE: f64 = 1.3;
/// `nav.source` (sensing.rs): −1 (default, issue #27), the onboard navigation when the plant's
/// sensor inputs are connected at the first step, else the truth (a guidance loaded alone, or by
/// a user's master that wires only the truth, flies as before). With the sensors at their
/// defaults (`sensors.errors` 0: every reading the truth at its instant) the navigation follows the
/// truth within centimetres and the mass estimate within tens of kilograms; 0 flies the truth
/// (`rtls_paper.json`: the paper's benchmark has no sensor or navigation model).
pub const NAV_SOURCE: i32 = -1;
/// MECO and separation times [s]. spec/plant.md §8.
pub const MECO_TIME_S: f64 = 110.0;
pub const SEPARATION_TIME_S: f64 = 112.0;
