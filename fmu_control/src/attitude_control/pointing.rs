//! The attitude the guidance asks for and how far the body is from it. The guidance's references
//! are the angles of eq. (3) relative to the launch-pad frame (spec/plant.md §7:
//! C_BL = R1(φ) R2(−θ) R3(ψ), body axis i_B,L = (cos θ cos ψ, cos θ sin ψ, sin θ)). The stage has
//! no roll actuator (TVC, fins and cold gas all act about the body y and z axes, eqs. 16, 22, 24),
//! so the controller points the body axis and leaves the roll free: the error is the rotation,
//! about an axis normal to i_B, that takes i_B onto the reference axis.

use nalgebra::{Matrix3, Vector3};

fn r1(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c)
}

fn r2(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c)
}

fn r3(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Eq. (3): the LP-to-body rotation C_BL = R1(φ) R2(−θ) R3(ψ) (passive rotations).
pub fn c_bl(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    r1(roll) * r2(-pitch) * r3(yaw)
}

/// The body axis i_B in LP axes for pitch θ and yaw ψ (the first row of C_BL).
pub fn body_axis(pitch: f64, yaw: f64) -> Vector3<f64> {
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Vector3::new(cp * cy, cp * sy, sp)
}

/// The pointing error in body axes: the rotation vector (0, e_y, e_z), normal to i_B, of angle
/// ∠(i_B, d) that turns i_B onto the unit direction `d_b` (given in body axes). i_B × d = (0, −d_z,
/// d_y): a reference above the axis (d_z > 0) asks for a negative rotation about y.
pub fn pointing_error(d_b: &Vector3<f64>) -> Vector3<f64> {
    rotation_between(&Vector3::x(), d_b)
}

/// The angular velocity [rad/s] that turns the direction `d0` into `d1` in `h` seconds along the
/// great circle: [`rotation_between`] over `h`.
pub fn turn_rate(d0: &Vector3<f64>, d1: &Vector3<f64>, h: f64) -> Vector3<f64> {
    if !(h > 0.0) {
        return Vector3::zeros();
    }
    turned_in(d0, d1, h)
}

/// The rotation vector (normal to both) that turns the unit vector `a` onto `b`.
pub fn rotation_between(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    turned_in(a, b, 1.0)
}

/// (a × b) ∠(a, b) / (|a × b| h); for opposite vectors a half turn about a normal of `a`.
fn turned_in(a: &Vector3<f64>, b: &Vector3<f64>, h: f64) -> Vector3<f64> {
    let c = a.cross(b);
    let s = c.norm();
    let angle = s.atan2(a.dot(b));
    if s < 1e-12 {
        if a.dot(b) > 0.0 {
            return Vector3::zeros();
        }
        let n = if a.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        return a.cross(&n).normalize() * (angle / h);
    }
    c * (angle / (s * h))
}

/// Rodrigues: the vector `v` turned by the rotation vector `w`.
pub fn rotate(v: &Vector3<f64>, w: &Vector3<f64>) -> Vector3<f64> {
    let angle = w.norm();
    if angle < 1e-15 {
        return *v;
    }
    let k = w / angle;
    v * angle.cos() + k.cross(v) * angle.sin() + k * k.dot(v) * (1.0 - angle.cos())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn eq_3_at_lift_off() {
        // spec/plant.md §7: at (π, π/2, 0), C_BL = [[0,0,1],[0,−1,0],[1,0,0]]
        let c = c_bl(PI, FRAC_PI_2, 0.0);
        let want = Matrix3::new(0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0);
        assert!((c - want).norm() < 1e-12);
        assert!((c.row(0).transpose() - body_axis(FRAC_PI_2, 0.0)).norm() < 1e-12);
    }

    /// Rotating i_B by the error vector (Rodrigues) lands on the reference, at any roll.
    #[test]
    fn the_error_rotation_takes_the_axis_onto_the_reference() {
        for &(roll, pitch, yaw, pr, yr) in &[(PI, 1.2, 0.0, 1.25, 0.02), (0.3, 0.5, -0.2, 2.9, 0.1), (2.0, -0.4, 0.3, -0.4, 0.3), (1.0, 0.7, 0.1, 2.5, -0.6)] {
            let c = c_bl(roll, pitch, yaw);
            let d_b = c * body_axis(pr, yr);
            let e = pointing_error(&d_b);
            assert!(e.x == 0.0);
            let angle = e.norm();
            let k = if angle > 0.0 { e / angle } else { Vector3::zeros() };
            let x = Vector3::x();
            // active rotation of x about k by `angle`
            let rotated = x * angle.cos() + k.cross(&x) * angle.sin() + k * k.dot(&x) * (1.0 - angle.cos());
            assert!((rotated - d_b).norm() < 1e-12, "{rotated} vs {d_b}");
            let (a, b) = (body_axis(pitch, yaw), body_axis(pr, yr));
            let between = a.cross(&b).norm().atan2(a.dot(&b));
            assert!((angle - between).abs() < 1e-9, "{angle} vs {between}");
        }
        // a small reference offset above the axis at roll 0, pitch 0: the body turns about −y
        let e = pointing_error(&(c_bl(0.0, 0.0, 0.0) * body_axis(0.01, 0.0)));
        assert!((e.y + 0.01).abs() < 1e-12 && e.z.abs() < 1e-12);
    }

    #[test]
    fn turn_rate_of_a_pitch_ramp() {
        let (d0, d1) = (body_axis(0.5, 0.0), body_axis(0.5 + 0.15 * 0.01, 0.0));
        let w = turn_rate(&d0, &d1, 0.01);
        // θ rising turns i_B,L about −j_L (i_L × k_L = −j_L) at θ̇
        assert!((w - Vector3::new(0.0, -0.15, 0.0)).norm() < 1e-9, "{w}");
    }

    #[test]
    fn rotation_helpers() {
        let a = Vector3::new(1.0, 0.0, 0.0);
        let b = Vector3::new(0.0, 1.0, 0.0);
        let r = rotation_between(&a, &b);
        assert!((rotate(&a, &r) - b).norm() < 1e-12);
        let opposite = rotation_between(&a, &(-a));
        assert!((opposite.norm() - std::f64::consts::PI).abs() < 1e-12 && (rotate(&a, &opposite) + a).norm() < 1e-9);
    }
}
