//! Scenario defaults of the plant: the nominal RTLS mission (DESIGN.md §4–§6). Each value has its
//! unit and source. These are the FMU's start values, so the nominal flies with nothing set.

/// Launch pad: Guiana Space Centre (ELA), geodetic latitude [deg]. spec/plant.md §6b/§7 (Kourou).
pub const LP_LAT_DEG: f64 = 5.2;
/// Launch pad longitude [deg]. spec/plant.md §6b/§7.
pub const LP_LON_DEG: f64 = -52.8;
/// Launch pad altitude above the WGS84 ellipsoid [m]. spec/plant.md §6b.
pub const LP_ALT_M: f64 = 0.0;
/// Launch azimuth χ of the LP x axis from North towards East [deg]. Paper §2.1 (χ = −0.02°).
pub const LP_AZIMUTH_DEG: f64 = -0.02;
/// Recovery altitude h_s where DESCENDO takes over [m]. Paper §3.
pub const H_S_M: f64 = 25_000.0;
/// Planned touchdown time t_f [s]. DESIGN.md §6 (390 s; the paper's 380 s needs a last-second burn).
pub const T_F_S: f64 = 390.0;
/// Engine maximum thrust [N]. DESIGN.md §6 / spec/plant.md §4.
pub const ENGINE_THRUST_MAX_N: f64 = 3.0e6;
/// Engine minimum thrust when lit [N]. DESIGN.md §6 (0: ideal deep throttle).
pub const ENGINE_THRUST_MIN_N: f64 = 0.0;
/// Specific impulse, used at every altitude [s]. Paper Table 1a, eq. (17).
pub const ENGINE_ISP_S: f64 = 282.0;
/// Integrator step [s]. spec/plant.md §7 (100 Hz in perfect-attitude mode).
pub const SIM_DT_S: f64 = 0.01;
/// Largest integrator step in closed attitude [s]: spec/plant.md §7 asks ≥ 500 Hz with the
/// actuator dynamics (the TVC's second-order servo, the attitude loop's 2–3 rad/s), so `sim.dt` is
/// capped at this there and a user who only switches `attitude_mode` to 1 gets it (issue #26).
pub const SIM_DT_CLOSED_MAX_S: f64 = 0.002;
/// Initial propellant load [kg]. spec/plant.md §2 (25 913 + 66 337).
pub const PROPELLANT_MASS_0_KG: f64 = 92_250.0;
/// Ascent roll reference φ [rad]. spec/plant.md §8 (φ_ref = π).
pub const ROLL_ASCENT_RAD: f64 = std::f64::consts::PI;
/// Pitch on the pad [rad] (vertical). spec/plant.md §8.
pub const PITCH_PAD_RAD: f64 = std::f64::consts::FRAC_PI_2;
