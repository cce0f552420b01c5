//! The strapdown inertial navigation equations in the Earth-fixed frame (ECEF; Titterton &
//! Weston, Strapdown Inertial Navigation Technology, 2nd ed., §3.5; Groves, Principles of GNSS,
//! Inertial, and Multisensor Integrated Navigation Systems, 2nd ed., §5.3):
//!
//!   ṙ = v,   v̇ = C_EB f_B + g(r) − Ω × (Ω × r) − 2 Ω × v,   Ċ_EB = C_EB [ω_B ×] − [Ω ×] C_EB,
//!
//! f_B and ω_B the sensed specific force and inertial rate (less the estimated biases), g the
//! onboard gravity model (WGS84 zonal J2–J4, fmu_plant::environment: the plant's default truth;
//! against EGM96 truth it errs as a real vehicle's model does).

use fmu_plant::environment::earth::OMEGA_EARTH;
use fmu_plant::environment::gravity::default_gravity;
use nalgebra::{UnitQuaternion, Vector3};

/// The Earth's rotation vector in ECEF [rad/s].
pub fn omega_e() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, OMEGA_EARTH)
}

/// Gravity less the centrifugal acceleration of the rotating frame (the "plumb-bob" gravity).
pub fn effective_gravity(r: &Vector3<f64>) -> Vector3<f64> {
    let w = omega_e();
    default_gravity(r) - w.cross(&w.cross(r))
}

/// The navigated vehicle: position and Earth-relative velocity in ECEF [m, m/s] and the body
/// attitude C_EB.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    pub r: Vector3<f64>,
    pub v: Vector3<f64>,
    pub q_eb: UnitQuaternion<f64>,
}

impl Kinematics {
    /// Advance by dt with the (bias-corrected) readings of the interval: the rotation ω_B dt and
    /// the specific force f_B. The interval's rotation is applied first and the specific force
    /// acts in the attitude reached, as in a zero-order-hold vehicle whose attitude steps at the
    /// start of each interval (RlvPlant's perfect attitude: exact; a continuously turning body:
    /// an error of |f| |ω| dt / 2, small where the stage turns fast, for it coasts then). The
    /// frame's rotation exactly, the position by the trapezoid.
    pub fn advance(&self, f_b: &Vector3<f64>, w_b: &Vector3<f64>, dt: f64) -> Kinematics {
        let body = UnitQuaternion::from_scaled_axis(w_b * dt);
        let frame = UnitQuaternion::from_scaled_axis(-omega_e() * dt);
        let q_eb = frame * self.q_eb * body;
        let a = q_eb * f_b + effective_gravity(&self.r) - 2.0 * omega_e().cross(&self.v);
        let v = self.v + a * dt;
        Kinematics { r: self.r + (self.v + v) * (0.5 * dt), v, q_eb }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_plant::environment::earth::{Geodetic, geodetic_to_ecef};

    /// At rest on the rotating Earth an accelerometer senses −g_eff; navigated with that reading
    /// the vehicle stays put (to the integration's second order) for a minute.
    #[test]
    fn a_vehicle_at_rest_on_the_earth_stays_at_rest() {
        let r = geodetic_to_ecef(Geodetic { lat: 5.2f64.to_radians(), lon: -52.8f64.to_radians(), alt: 0.0 });
        let q = UnitQuaternion::from_scaled_axis(Vector3::new(0.1, -0.3, 0.2));
        let f_b = q.inverse() * (-effective_gravity(&r));
        let w_b = q.inverse() * omega_e(); // the body turns with the Earth
        let mut k = Kinematics { r, v: Vector3::zeros(), q_eb: q };
        for _ in 0..6000 {
            k = k.advance(&f_b, &w_b, 0.01);
        }
        assert!((k.r - r).norm() < 0.05 && k.v.norm() < 2e-3 && k.q_eb.angle_to(&q) < 1e-9, "{} {} {}", (k.r - r).norm(), k.v.norm(), k.q_eb.angle_to(&q));
    }
}
