//! Equations of motion (spec/plant.md §7): translation in ECI, Hamilton quaternion kinematics
//! (scalar first, v_I = q v_B q*), Euler's equations for a diagonal inertia, and the fixed-step
//! classical RK4 that integrates them. Vehicle-agnostic: the RLV and the NASA check-case bodies
//! supply their own forces and moments.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// State vector: r_I (0..3) [m], v_I (3..6) [m/s], q_IB (6..10) [w, x, y, z], ω_B (10..13)
/// [rad/s, body rates w.r.t. ECI in body axes], m_prop (13) [kg].
pub type State = [f64; 14];

pub fn position(x: &State) -> Vector3<f64> {
    Vector3::new(x[0], x[1], x[2])
}
pub fn velocity(x: &State) -> Vector3<f64> {
    Vector3::new(x[3], x[4], x[5])
}
pub fn rates(x: &State) -> Vector3<f64> {
    Vector3::new(x[10], x[11], x[12])
}
pub fn quaternion(x: &State) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(x[6], x[7], x[8], x[9]))
}
/// Body → ECI rotation matrix C_IB of the state's quaternion.
pub fn c_ib(x: &State) -> Matrix3<f64> {
    quaternion(x).to_rotation_matrix().into_inner()
}

pub fn set_position(x: &mut State, r: &Vector3<f64>) {
    x[0..3].copy_from_slice(r.as_slice());
}
pub fn set_velocity(x: &mut State, v: &Vector3<f64>) {
    x[3..6].copy_from_slice(v.as_slice());
}
pub fn set_rates(x: &mut State, w: &Vector3<f64>) {
    x[10..13].copy_from_slice(w.as_slice());
}
/// Set q_IB from a body → ECI rotation matrix.
pub fn set_attitude(x: &mut State, c_ib: &Matrix3<f64>) {
    let q = UnitQuaternion::from_matrix(c_ib);
    let q = if q.w < 0.0 { -q.into_inner() } else { q.into_inner() };
    x[6..10].copy_from_slice(&[q.w, q.i, q.j, q.k]);
}

/// q̇ = ½ q ⊗ (0, ω_B).
pub fn quaternion_rate(x: &State) -> [f64; 4] {
    let (w, a, b, c) = (x[6], x[7], x[8], x[9]);
    let (p, q, r) = (x[10], x[11], x[12]);
    [
        0.5 * (-a * p - b * q - c * r),
        0.5 * (w * p + b * r - c * q),
        0.5 * (w * q + c * p - a * r),
        0.5 * (w * r + a * q - b * p),
    ]
}

/// Euler's equations J ω̇ = M − ω × (J ω) for J = diag(j).
pub fn euler_equations(j: &Vector3<f64>, moment: &Vector3<f64>, w: &Vector3<f64>) -> Vector3<f64> {
    let jw = j.component_mul(w);
    (moment - w.cross(&jw)).component_div(j)
}

/// Assemble a state derivative.
pub fn derivative(x: &State, accel: &Vector3<f64>, w_dot: &Vector3<f64>, m_dot: f64, rotate: bool) -> State {
    let mut d = [0.0; 14];
    d[0..3].copy_from_slice(&x[3..6]);
    d[3..6].copy_from_slice(accel.as_slice());
    if rotate {
        d[6..10].copy_from_slice(&quaternion_rate(x));
        d[10..13].copy_from_slice(w_dot.as_slice());
    }
    d[13] = m_dot;
    d
}

fn axpy(x: &State, a: f64, d: &State) -> State {
    let mut y = *x;
    for i in 0..14 {
        y[i] += a * d[i];
    }
    y
}

/// One classical RK4 step of dx/dt = f(t, x); the quaternion is renormalised afterwards.
pub fn rk4_step(f: &mut impl FnMut(f64, &State) -> State, t: f64, x: &State, dt: f64) -> State {
    let k1 = f(t, x);
    let k2 = f(t + 0.5 * dt, &axpy(x, 0.5 * dt, &k1));
    let k3 = f(t + 0.5 * dt, &axpy(x, 0.5 * dt, &k2));
    let k4 = f(t + dt, &axpy(x, dt, &k3));
    let mut y = *x;
    for i in 0..14 {
        y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    let n = (y[6] * y[6] + y[7] * y[7] + y[8] * y[8] + y[9] * y[9]).sqrt();
    if n > 0.0 {
        y[6..10].iter_mut().for_each(|v| *v /= n);
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kepler(x: &State) -> State {
        let r = position(x);
        let a = -3.986004418e14 * r / r.norm().powi(3);
        derivative(x, &a, &Vector3::zeros(), 0.0, true)
    }

    /// RK4 is fourth order: halving the step divides the error by ≈ 16 (orbit vs a 1/16 step).
    #[test]
    fn rk4_convergence_order() {
        let mut x0 = [0.0; 14];
        set_position(&mut x0, &Vector3::new(7.0e6, 0.0, 0.0));
        set_velocity(&mut x0, &Vector3::new(0.0, 7.2e3, 1.0e3));
        x0[6] = 1.0;
        let run = |dt: f64| {
            let mut x = x0;
            let n = (600.0 / dt).round() as usize;
            for k in 0..n {
                x = rk4_step(&mut |_, s| kepler(s), k as f64 * dt, &x, dt);
            }
            position(&x)
        };
        let reference = run(0.625);
        let e1 = (run(20.0) - reference).norm();
        let e2 = (run(10.0) - reference).norm();
        let ratio = e1 / e2;
        assert!((ratio - 16.0).abs() < 1.5, "error ratio {ratio} ({e1}, {e2})");
    }

    /// Unpowered point mass in vacuum around a spherical Earth: orbital energy and angular
    /// momentum are conserved by the integrator (dt = 1 s over a quarter orbit).
    #[test]
    fn orbital_energy_and_momentum_conservation() {
        let mu = 3.986004418e14;
        let mut x = [0.0; 14];
        set_position(&mut x, &Vector3::new(6.6e6, 0.0, 1.0e6));
        set_velocity(&mut x, &Vector3::new(0.0, 7.0e3, 2.0e3));
        x[6] = 1.0;
        let e = |x: &State| 0.5 * velocity(x).norm_squared() - mu / position(x).norm();
        let h = |x: &State| position(x).cross(&velocity(x));
        let (e0, h0) = (e(&x), h(&x));
        for k in 0..1500 {
            x = rk4_step(&mut |_, s| kepler(s), k as f64, &x, 1.0);
        }
        assert!(((e(&x) - e0) / e0).abs() < 1e-9, "energy drift {}", (e(&x) - e0) / e0);
        assert!((h(&x) - h0).norm() / h0.norm() < 1e-12);
    }

    /// Torque-free rigid body in vacuum: kinetic energy and |H| are conserved.
    #[test]
    fn energy_and_angular_momentum_conservation() {
        let j = Vector3::new(3981.0, 40_267.0, 41_000.0);
        let mut x = [0.0; 14];
        x[6] = 1.0;
        set_rates(&mut x, &Vector3::new(0.3, 0.05, -0.02));
        let energy = |x: &State| 0.5 * rates(x).component_mul(&j).dot(&rates(x));
        let h_inertial = |x: &State| c_ib(x) * rates(x).component_mul(&j);
        let (e0, h0) = (energy(&x), h_inertial(&x));
        let mut f = |_: f64, s: &State| derivative(s, &Vector3::zeros(), &euler_equations(&j, &Vector3::zeros(), &rates(s)), 0.0, true);
        for k in 0..60_000 {
            x = rk4_step(&mut f, k as f64 * 0.002, &x, 0.002);
        }
        assert!(((energy(&x) - e0) / e0).abs() < 1e-9, "energy drift");
        assert!((h_inertial(&x) - h0).norm() / h0.norm() < 1e-8, "angular momentum drift");
    }
}
