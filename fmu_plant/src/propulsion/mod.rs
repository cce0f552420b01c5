//! Propulsion and actuators (the paper's §2.3–§2.5): main engine with TVC (eqs. 14–17), fins
//! (eqs. 18–22), cold-gas thrusters (eqs. 23–24), and the actuator dynamics of spec/plant.md §4.

pub mod actuators;

use crate::vehicle::{FIN_AREA, G0, RCS_THRUST, X_FIN, X_PIVOT, X_RCS};
use nalgebra::Vector3;

/// A force and its moment about the CG, both in body axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    pub force: Vector3<f64>,
    pub moment: Vector3<f64>,
}

impl std::ops::Add for Wrench {
    type Output = Wrench;
    fn add(self, o: Wrench) -> Wrench {
        Wrench { force: self.force + o.force, moment: self.moment + o.moment }
    }
}

/// The main engine's delivered thrust for a command: off (0) for a command ≤ 0 or no propellant,
/// else the command clamped into [T_min, T_max] (DESIGN.md §6: re-ignitable, throttleable).
pub fn engine_thrust(command: f64, t_min: f64, t_max: f64, propellant: f64) -> f64 {
    if !(command > 0.0) || propellant <= 0.0 { 0.0 } else { command.clamp(t_min, t_max) }
}

/// Eq. (17): propellant mass flow ṁ = −T/(Isp g0) [kg/s].
pub fn mass_flow(thrust: f64, isp: f64) -> f64 {
    -thrust / (isp * G0)
}

/// Eqs. (14) and (16): TVC force and moment about the CG for deflections (β_y, β_z).
pub fn tvc_wrench(thrust: f64, beta_y: f64, beta_z: f64, x_cg: f64) -> Wrench {
    let (sy, cy) = beta_y.sin_cos();
    let (sz, cz) = beta_z.sin_cos();
    let force = thrust * Vector3::new(cy * cz, cy * sz, -sy); // eq. (14)
    let moment = Vector3::new(X_PIVOT - x_cg, 0.0, 0.0).cross(&force); // eq. (16)
    Wrench { force, moment }
}

/// Eqs. (18)–(22): the four fins' force and moment. Pitch pair 1, 2 in the x–z plane, yaw pair
/// 3, 4 in the x–y plane; C_fin = C̄_fin sin α_fin, with the slope `c_fin` (nominal
/// [`crate::vehicle::FIN_C_MAX`]).
pub fn fins_wrench(deflections: [f64; 4], alpha: f64, beta: f64, q: f64, x_cg: f64, c_fin: f64) -> Wrench {
    let mut force = Vector3::zeros();
    for (i, &b) in deflections.iter().enumerate() {
        let (sb, cb) = b.sin_cos();
        force += if i < 2 {
            let a_fin = b - alpha; // eq. (19)
            q * FIN_AREA * c_fin * a_fin.sin() * Vector3::new(-sb, 0.0, cb)
        } else {
            let a_fin = -b - beta; // eq. (20)
            q * FIN_AREA * c_fin * a_fin.sin() * Vector3::new(sb, cb, 0.0)
        };
    }
    // eq. (22) with every fin's CP at x_fin on the axis (their radial offsets cancel in pairs).
    Wrench { force, moment: Vector3::new(X_FIN - x_cg, 0.0, 0.0).cross(&force) }
}

/// Eqs. (23)–(24): cold-gas thrusters with normalised commands (β_y, β_z) ∈ [−1, 1].
pub fn rcs_wrench(beta_y: f64, beta_z: f64, x_cg: f64) -> Wrench {
    let force = RCS_THRUST * Vector3::new(0.0, -beta_z, beta_y); // eq. (23): T̄(β_y k_B − β_z j_B)
    Wrench { force, moment: Vector3::new(X_RCS - x_cg, 0.0, 0.0).cross(&force) } // eq. (24)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::FIN_C_MAX;

    #[test]
    fn tvc_pitch_deflection_gives_the_moment_of_a_lever() {
        let w = tvc_wrench(1e6, 0.01, 0.0, 4.8);
        // A nose-down (positive β_y) nozzle push −z at the pivot 4 m behind the CG.
        let lever = X_PIVOT - 4.8;
        assert!((w.moment.y - (-lever) * (-1e6 * 0.01f64.sin())).abs() < 1e-6 * 1e4);
        assert!((w.force.norm() - 1e6).abs() < 1e-6);
    }

    #[test]
    fn engine_limits_and_rocket_equation() {
        assert_eq!(engine_thrust(-5.0, 1e5, 3e6, 10.0), 0.0);
        assert_eq!(engine_thrust(5.0, 1e5, 3e6, 10.0), 1e5);
        assert_eq!(engine_thrust(5e6, 1e5, 3e6, 10.0), 3e6);
        assert_eq!(engine_thrust(1e6, 0.0, 3e6, 0.0), 0.0);
        assert!((mass_flow(2.095e6, 282.0) + 757.55).abs() < 0.1); // spec/plant.md §2: ≈757.7 kg/s
    }

    #[test]
    fn fins_and_rcs_directions() {
        // zero incidence, fin 1 deflected +0.1 rad at Q = 1 kPa: normal force along +z mostly
        let w = fins_wrench([0.1, 0.0, 0.0, 0.0], 0.0, 0.0, 1e3, 4.5, FIN_C_MAX);
        assert!(w.force.z > 0.0 && w.force.x < 0.0);
        let r = rcs_wrench(1.0, 0.0, 4.5);
        assert_eq!(r.force, Vector3::new(0.0, 0.0, 400.0));
        assert!((r.moment.y + 400.0 * (X_RCS - 4.5)).abs() < 1e-9);
    }
}
