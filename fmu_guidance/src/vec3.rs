//! Three-vector helpers and the one explicit integrator of every onboard propagation (the
//! ballistic prediction, the boostback's impact prediction, the discretisation defects and the
//! acceptance replay of DESCENDO).

/// ‖v‖.
pub fn norm(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// a + h b.
pub fn add(a: &[f64; 3], b: &[f64; 3], h: f64) -> [f64; 3] {
    [a[0] + h * b[0], a[1] + h * b[1], a[2] + h * b[2]]
}

/// a × b.
pub fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// a + f (b − a).
pub fn lerp3(a: &[f64; 3], b: &[f64; 3], f: f64) -> [f64; 3] {
    [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])]
}

/// A point mass's state: position, velocity [SI], mass [kg].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMass {
    pub r: [f64; 3],
    pub v: [f64; 3],
    pub m: f64,
}

/// One classical Runge–Kutta step (RK4) of length `h` of ṙ = v, v̇ = a, ṁ = ṁ from `x`, where
/// `f(θ, x)` gives (a, ṁ) at the fraction θ ∈ {0, ½, 1} of the step (the caller maps θ to its own
/// time or interpolation parameter, so its inputs are evaluated where it defines them).
pub fn rk4_step(x: &PointMass, h: f64, f: impl Fn(f64, &PointMass) -> ([f64; 3], f64)) -> PointMass {
    let (a1, m1) = f(0.0, x);
    let x2 = PointMass { r: add(&x.r, &x.v, 0.5 * h), v: add(&x.v, &a1, 0.5 * h), m: x.m + 0.5 * h * m1 };
    let (a2, m2) = f(0.5, &x2);
    let x3 = PointMass { r: add(&x.r, &x2.v, 0.5 * h), v: add(&x.v, &a2, 0.5 * h), m: x.m + 0.5 * h * m2 };
    let (a3, m3) = f(0.5, &x3);
    let x4 = PointMass { r: add(&x.r, &x3.v, h), v: add(&x.v, &a3, h), m: x.m + h * m3 };
    let (a4, m4) = f(1.0, &x4);
    PointMass {
        r: std::array::from_fn(|i| x.r[i] + h / 6.0 * (x.v[i] + 2.0 * x2.v[i] + 2.0 * x3.v[i] + x4.v[i])),
        v: std::array::from_fn(|i| x.v[i] + h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i])),
        m: x.m + h / 6.0 * (m1 + 2.0 * m2 + 2.0 * m3 + m4),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_is_exact_for_a_cubic_position() {
        // a(θ) = 6 c t: r(t) = c t³, exact for RK4 (fourth order), and ṁ constant
        let c = 0.7;
        let h = 0.5;
        let x = PointMass { r: [0.0; 3], v: [0.0; 3], m: 10.0 };
        let y = rk4_step(&x, h, |theta, _| ([6.0 * c * theta * h, 0.0, -9.81], -2.0));
        assert!((y.r[0] - c * h * h * h).abs() < 1e-12, "{y:?}");
        assert!((y.v[0] - 3.0 * c * h * h).abs() < 1e-12);
        assert!((y.r[2] + 0.5 * 9.81 * h * h).abs() < 1e-12);
        assert!((y.m - 9.0).abs() < 1e-12);
    }

    #[test]
    fn rk4_decays_as_the_exponential_to_fifth_order() {
        // v̇ = −k v: one step is the exponential's Taylor series to h⁴
        let (k, h) = (0.3, 0.2);
        let x = PointMass { r: [0.0; 3], v: [1.0, 0.0, 0.0], m: 1.0 };
        let y = rk4_step(&x, h, |_, s| ([-k * s.v[0], 0.0, 0.0], 0.0));
        let kh: f64 = k * h;
        let series = 1.0 - kh + kh * kh / 2.0 - kh.powi(3) / 6.0 + kh.powi(4) / 24.0;
        assert!((y.v[0] - series).abs() < 1e-15, "{} {}", y.v[0], series);
        assert!((y.v[0] - (-kh).exp()).abs() < kh.powi(5));
    }
}
