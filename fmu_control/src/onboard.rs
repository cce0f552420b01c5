//! What the controller knows of the vehicle: the actuator geometry and limits of spec/plant.md §4
//! (the plant's nominal data, as a control designer has them; build_fmu's tests check that they
//! agree with RlvPlant's), and an onboard normal-force model for the aerodynamic moment.
//! Everything here is nominal: the flown vehicle's dispersions (`disp.*`) are unknown to the
//! controller and left to its feedback.

use std::f64::consts::{FRAC_PI_2, PI};

/// TVC pivot height above the stage base x_PVP [m] (spec/plant.md §4).
pub const X_PIVOT: f64 = 0.8;
/// TVC deflection limit per axis [rad] (6°, spec/plant.md §4).
pub const TVC_MAX: f64 = 6.0 * PI / 180.0;
/// TVC rate limit [rad/s] (20°/s, spec/plant.md §4).
pub const TVC_RATE_MAX: f64 = 20.0 * PI / 180.0;
/// TVC second-order actuator: natural frequency [rad/s] and damping [-] (spec/plant.md §4).
pub const TVC_OMEGA_N: f64 = 30.0;
pub const TVC_ZETA: f64 = 0.7;

/// Fin normal-force slope C̄_fin [-] and area of one fin [m²] (the paper's §2.4, spec/plant.md §4).
pub const FIN_C: f64 = 6.0;
pub const FIN_AREA: f64 = 0.54;
/// Fin centre of pressure x_fin [m] (spec/plant.md §4).
pub const X_FIN: f64 = 10.5;
/// Fin deflection and rate limits [rad], [rad/s] (20°, 40°/s, spec/plant.md §4).
pub const FIN_MAX: f64 = 20.0 * PI / 180.0;
pub const FIN_RATE_MAX: f64 = 40.0 * PI / 180.0;

/// Cold-gas thruster force [N] (the paper's §2.5) and height [m] (spec/plant.md §4).
pub const RCS_THRUST: f64 = 400.0;
pub const X_RCS: f64 = 10.9;

/// Aerodynamic reference area S_ref [m²] (spec/plant.md §4: π·1.5²).
pub const S_REF: f64 = PI * 1.5 * 1.5;

/// The onboard normal-force coefficient at total incidence `alpha_eff` ∈ [0, π]: the slender-body
/// potential term of spec/plant.md §5, CN = |sin 2α′ cos(α′/2)| with α′ the incidence from the
/// leading end (α_eff nose first, π − α_eff base first). It is exact in slope at small incidence
/// (dCN/dα′ = 2) and leaves out the viscous cross-flow term (≈ 30 % more at 10°), which the
/// controller's integral action absorbs with the other model errors.
pub fn normal_force_coefficient(alpha_eff: f64) -> f64 {
    let a = alpha_eff.clamp(0.0, PI);
    let lead = if a <= FRAC_PI_2 { a } else { PI - a };
    ((2.0 * lead).sin() * (0.5 * lead).cos()).abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_force_has_the_slender_body_slope_at_both_ends() {
        for a in [1e-4, PI - 1e-4] {
            let lead = if a < 1.0 { a } else { PI - a };
            assert!((normal_force_coefficient(a) / lead - 2.0).abs() < 1e-6);
        }
        // the potential term vanishes broadside (the viscous term, left out, carries it there)
        assert!(normal_force_coefficient(FRAC_PI_2).abs() < 1e-12);
    }
}
