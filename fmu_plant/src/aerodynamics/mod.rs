//! Aerodynamics (the paper's §2.2): air-relative velocity, dynamic pressure, angles (eqs. 6–8),
//! force and moment from the body-axis coefficients (eqs. 9–12), Sutton–Graves heat flux (eq. 13).

pub mod coefficients;
pub mod tables;

use crate::dispersions::Dispersions;
use crate::vehicle::{K_SUTTON_GRAVES, R_REF, S_REF};
use coefficients::{Coefficients, Configuration, coefficients};
use nalgebra::Vector3;
use tables::AeroData;

/// Air data and the aerodynamic force and moment at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroState {
    /// Air-relative velocity in body axes [m/s], eq. (7).
    pub v_air_b: Vector3<f64>,
    pub speed: f64,
    pub mach: f64,
    /// Dynamic pressure Q [Pa], eq. (6).
    pub q: f64,
    /// α = atan2(v_z, v_x), β = asin(v_y/|v|) [rad], eq. (8); α_eff = acos(v̂·i_B) ∈ [0, π].
    pub alpha: f64,
    pub beta: f64,
    pub alpha_eff: f64,
    pub coeffs: Coefficients,
    /// Aerodynamic force in body axes [N] (eqs. 9/11 in body-axis form).
    pub force_b: Vector3<f64>,
    /// Aerodynamic moment about the CG in body axes [N m], eq. (12).
    pub moment_b: Vector3<f64>,
    /// Stagnation heat flux [W/m²], eq. (13).
    pub heat_flux: f64,
}

/// Eqs. (6)–(13) for an air-relative body velocity, density, speed of sound and CG height, with
/// the coefficients dispersed by `disp` (CA, CN factors and the x_CP offset; identity when nominal).
pub fn aero_state(d: &AeroData, config: Configuration, v_air_b: Vector3<f64>, rho: f64, a_sound: f64, x_cg: f64, disp: &Dispersions) -> AeroState {
    let speed = v_air_b.norm();
    let mach = speed / a_sound;
    let q = 0.5 * rho * speed * speed; // eq. (6)
    let (alpha, beta, alpha_eff, e_c) = if speed > 1e-9 {
        let vh = v_air_b / speed;
        let cross = Vector3::new(0.0, vh.y, vh.z);
        let n = cross.norm();
        let e_c = if n > 1e-12 { cross / n } else { Vector3::zeros() };
        (v_air_b.z.atan2(v_air_b.x), (v_air_b.y / speed).clamp(-1.0, 1.0).asin(), vh.x.clamp(-1.0, 1.0).acos(), e_c)
    } else {
        (0.0, 0.0, 0.0, Vector3::zeros())
    };
    let coeffs = disp.coefficients(coefficients(d, config, alpha_eff, mach));
    // Axial force −Q S CA i_B; normal force −Q S CN ê_c against the cross-flow (spec/plant.md §5).
    let force_b = Vector3::new(-q * S_REF * coeffs.ca, 0.0, 0.0) - e_c * (q * S_REF * coeffs.cn);
    // eq. (12): M = (x_CP − x_CG) i_B × F
    let moment_b = Vector3::new(coeffs.x_cp - x_cg, 0.0, 0.0).cross(&force_b);
    let heat_flux = sutton_graves(rho, speed);
    AeroState { v_air_b, speed, mach, q, alpha, beta, alpha_eff, coeffs, force_b, moment_b, heat_flux }
}

/// Sutton–Graves stagnation-point heat flux Q_H = k_H √(ρ/R_ref) V³ [W/m²], eq. (13).
pub fn sutton_graves(rho: f64, speed: f64) -> f64 {
    K_SUTTON_GRAVES * (rho.max(0.0) / R_REF).sqrt() * speed.powi(3)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_opposes_the_air_flow_and_matches_drag_lift() {
        let d = AeroData::shipped();
        // base first, 10° off the axis in the x–z plane: α_eff = 170°
        let a = 170f64.to_radians();
        let v = Vector3::new(a.cos(), 0.0, a.sin()) * 900.0;
        let s = aero_state(&d, Configuration::Stage, v, 0.05, 300.0, 4.5, &Dispersions::NOMINAL);
        assert!((s.alpha_eff - a).abs() < 1e-12 && (s.mach - 3.0).abs() < 1e-12);
        assert!(s.force_b.dot(&v) < 0.0, "aero force must do negative work");
        let (cd, cl) = s.coeffs.drag_lift(s.alpha_eff);
        let drag = -s.force_b.dot(&(v / v.norm()));
        assert!((drag - s.q * S_REF * cd).abs() < 1e-6 * drag);
        let lift_dir = Vector3::new(-a.sin(), 0.0, a.cos()); // ⊥ v in the x–z plane, toward +z at α=0
        let lift = s.force_b.dot(&lift_dir);
        assert!((lift.abs() - s.q * S_REF * cl.abs()).abs() < 1e-6 * drag);
        // Base first, x_CP < x_CG puts the CP ahead of the CG along the flight direction: the
        // moment turns the body further from α_eff = 180° (α = 170° here; a positive pitch
        // would raise α towards 180°). Statically unstable, as the paper says [P §4].
        assert!(s.moment_b.y < 0.0, "{}", s.moment_b);
        assert!(s.moment_b.x.abs() < 1e-9 && s.moment_b.z.abs() < 1e-9);
    }

    #[test]
    fn heat_flux_formula() {
        // k_H √(ρ/R) V³ at ρ = 1e-3, V = 2000: 1.74e-4 · √(1e-3/1.5) · 8e9
        let want = 1.74e-4 * (1e-3f64 / 1.5).sqrt() * 8e9;
        assert!((sutton_graves(1e-3, 2000.0) - want).abs() < 1e-9 * want);
    }
}
