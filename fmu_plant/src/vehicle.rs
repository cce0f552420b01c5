//! Vehicle data of the VEGA-like reusable first stage: one place for every number, with its unit
//! and source. [P] the paper (table/eq.), [OWN] our assumption (spec/plant.md §4, DESIGN.md §6).
//! Heights are along the body axis from the first-stage base (0.66 m above the nozzle exit) [P Fig. 2].

/// Standard gravity for the rocket equation [m/s²]. Paper eq. (17) says ≈9.81; we use the exact
/// standard value (spec/plant.md §2).
pub const G0: f64 = 9.80665;

/// Propellant tank (end-burning cylinder of propellant at the tank bottom) [P §2.6].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tank {
    /// Initial propellant mass [kg] [P Table 1a].
    pub mass_0: f64,
    /// Tank depth d_tk [m] [P Fig. 2].
    pub depth: f64,
    /// Height of the tank bottom h_tk [m] [P Fig. 2].
    pub bottom: f64,
}

/// A rigid body's mass properties about its own CG [P Table 1b].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Mass [kg].
    pub mass: f64,
    /// CG height [m].
    pub h_cg: f64,
    /// Axial moment of inertia [kg m²].
    pub j_axial: f64,
    /// Lateral moment of inertia [kg m²].
    pub j_lateral: f64,
}

/// Fuel tank (RP-1): 25 913 kg, depth 3.30 m, bottom at 1.2 m [P Table 1a, Fig. 2].
pub const FUEL_TANK: Tank = Tank { mass_0: 25_913.0, depth: 3.30, bottom: 1.2 };
/// Oxidiser tank (LOX): 66 337 kg, depth 5.97 m, bottom at 5.4 m [P Table 1a, Fig. 2].
pub const OXIDISER_TANK: Tank = Tank { mass_0: 66_337.0, depth: 5.97, bottom: 5.4 };
/// Tank radius r_tk [m] [P §2.6].
pub const TANK_RADIUS: f64 = 1.4;
/// Dry first stage [P Table 1b].
pub const DRY_STAGE: Body = Body { mass: 2_750.0, h_cg: 4.60, j_axial: 3_981.0, j_lateral: 40_267.0 };
/// Upper stages ("payload" from the first stage's view), released at separation [P Table 1b].
pub const PAYLOAD: Body = Body { mass: 43_000.0, h_cg: 12.91, j_axial: 44_000.0, j_lateral: 3.0e6 };

/// Initial propellant load [kg] (fuel + oxidiser).
pub const PROPELLANT_0: f64 = FUEL_TANK.mass_0 + OXIDISER_TANK.mass_0;

/// Aerodynamic reference area S_ref = π·1.5² [m²] [OWN spec/plant.md §4: maximum cross-section, Ø 3 m].
pub const S_REF: f64 = std::f64::consts::PI * 1.5 * 1.5;
/// Sutton–Graves reference radius R_ref [m] [OWN spec/plant.md §4: body radius].
pub const R_REF: f64 = 1.5;
/// Sutton–Graves constant k_H [SI, W/m² with ρ in kg/m³, V in m/s, R in m] [P eq. 13].
pub const K_SUTTON_GRAVES: f64 = 1.74e-4;

/// TVC pivot position x_PVP [m] [OWN spec/plant.md §4: between nozzle exit and fuel-tank bottom].
pub const X_PIVOT: f64 = 0.8;
/// TVC deflection limit [rad] (6°) [OWN spec/plant.md §4, P80-like].
pub const TVC_MAX: f64 = 6.0 * std::f64::consts::PI / 180.0;
/// TVC rate limit [rad/s] (20°/s) [OWN spec/plant.md §4].
pub const TVC_RATE_MAX: f64 = 20.0 * std::f64::consts::PI / 180.0;
/// TVC second-order actuator natural frequency [rad/s] and damping [-] [OWN spec/plant.md §4].
pub const TVC_OMEGA_N: f64 = 30.0;
pub const TVC_ZETA: f64 = 0.7;

/// Fin normal-force slope C̄_fin [-] [P §2.4] and area of one fin S_fin [m²] [P §2.4].
pub const FIN_C_MAX: f64 = 6.0;
pub const FIN_AREA: f64 = 0.54;
/// Fin centre of pressure x_fin [m] [OWN spec/plant.md §4: geometric centre].
pub const X_FIN: f64 = 10.5;
/// Fin deflection and rate limits [rad], [rad/s] (20°, 40°/s) [OWN spec/plant.md §4].
pub const FIN_MAX: f64 = 20.0 * std::f64::consts::PI / 180.0;
pub const FIN_RATE_MAX: f64 = 40.0 * std::f64::consts::PI / 180.0;

/// Cold-gas thruster force T̄_thr [N] [P §2.5] and position x_thr [m] [OWN spec/plant.md §4].
pub const RCS_THRUST: f64 = 400.0;
pub const X_RCS: f64 = 10.9;

/// Body length of the stage (top at 11.1 m) and nozzle exit (−0.66 m) [m] [P Fig. 2].
pub const STAGE_TOP: f64 = 11.1;
pub const NOZZLE_EXIT: f64 = -0.66;
