//! The moment each actuator gives about the CG (the paper's eqs. 14–24 in body axes, as the plant
//! models them) and its inverse: the deflection that gives a wanted moment, within the position
//! limits of spec/plant.md §4. Moments are (M_y, M_z), about the body y and z axes [N m].

use crate::onboard::{FIN_AREA, FIN_C, FIN_MAX, FIN_RATE_MAX, RCS_THRUST, TVC_MAX, X_FIN, X_PIVOT, X_RCS};

/// Eqs. (14), (16): the moment of the thrust `thrust` [N] deflected by (β_y, β_z), the nozzle
/// pivot x_PVP − x_CG (< 0) from the CG: M_y = (x_PVP − x_CG) T sin β_y,
/// M_z = (x_PVP − x_CG) T cos β_y sin β_z.
pub fn tvc_moment(thrust: f64, x_cg: f64, beta: [f64; 2]) -> [f64; 2] {
    let arm = X_PIVOT - x_cg;
    [arm * thrust * beta[0].sin(), arm * thrust * beta[0].cos() * beta[1].sin()]
}

/// The TVC deflections (each within ±6°) nearest to giving `m`, and the moment they give.
pub fn tvc_for(m: [f64; 2], thrust: f64, x_cg: f64) -> ([f64; 2], [f64; 2]) {
    let arm = X_PIVOT - x_cg;
    let k = arm * thrust;
    if !(k.abs() > 1e-9) {
        return ([0.0; 2], [0.0; 2]);
    }
    let lim = TVC_MAX.sin();
    let by = (m[0] / k).clamp(-lim, lim).asin();
    let bz = (m[1] / (k * by.cos())).clamp(-lim, lim).asin();
    let beta = [by, bz];
    (beta, tvc_moment(thrust, x_cg, beta))
}

/// Eqs. (18)–(22) for the pitch pair (fins 1, 2 at the same deflection b, eq. 19's α_fin = b − α)
/// and the yaw pair (fins 3, 4 at b, eq. 20's α_fin = −b − β): the moments they give at dynamic
/// pressure `q`. Pitch pair: F_z = 2 Q S C̄ sin(b − α) cos b, M_y = −(x_fin − x_CG) F_z;
/// yaw pair: F_y = 2 Q S C̄ sin(−b − β) cos b, M_z = (x_fin − x_CG) F_y.
pub fn fins_moment(b: [f64; 2], q: f64, alpha: f64, beta: f64, x_cg: f64) -> [f64; 2] {
    let k = 2.0 * q * FIN_AREA * FIN_C;
    let arm = X_FIN - x_cg;
    let fz = k * (b[0] - alpha).sin() * b[0].cos();
    let fy = k * (-b[1] - beta).sin() * b[1].cos();
    [-arm * fz, arm * fy]
}

/// The deflection in [−b_max, b_max] whose moment `f(b)` is nearest to `want`: f is a sinusoid in
/// 2b, so on the interval it is monotone or has one extremum; the candidates are the ends, the
/// extrema and the exact solutions (`exact`), and the nearest wins (the smaller deflection on a tie).
fn nearest_deflection(f: impl Fn(f64) -> f64, want: f64, candidates: &[f64]) -> f64 {
    let mut best = (f64::INFINITY, 0.0f64);
    for &b in candidates.iter().filter(|b| b.abs() <= FIN_MAX + 1e-12) {
        let b = b.clamp(-FIN_MAX, FIN_MAX);
        let err = (f(b) - want).abs();
        if err < best.0 - 1e-9 * want.abs().max(1.0) || (err <= best.0 + 1e-9 * want.abs().max(1.0) && b.abs() < best.1.abs()) {
            best = (err, b);
        }
    }
    best.1
}

/// Where the fin pairs (pitch, yaw) are after one step `h` [s] from `from` towards the
/// commands `to` [rad]: the plant's servo (spec/plant.md §4), each at most the rate limit
/// (40°/s, nominal: the flown fins' own is the moment observer's to find) times h, within ±20°.
pub fn fin_servo(from: [f64; 2], to: [f64; 2], h: f64) -> [f64; 2] {
    let step = FIN_RATE_MAX * h.max(0.0);
    [0, 1].map(|i| {
        let (b, c) = (from[i].clamp(-FIN_MAX, FIN_MAX), to[i].clamp(-FIN_MAX, FIN_MAX));
        b + (c - b).clamp(-step, step)
    })
}

/// Angles b (reduced to (−π/2, π/2]) where sin(2b + c) = s, and where its slope vanishes.
fn sinusoid_points(s: f64, c: f64) -> Vec<f64> {
    use std::f64::consts::{FRAC_PI_2, PI};
    let reduce = |b: f64| {
        let r = (b + FRAC_PI_2).rem_euclid(PI) - FRAC_PI_2;
        if r <= -FRAC_PI_2 { r + PI } else { r }
    };
    let mut out = vec![-FIN_MAX, FIN_MAX, reduce((FRAC_PI_2 - c) / 2.0), reduce((-FRAC_PI_2 - c) / 2.0)];
    if s.abs() <= 1.0 {
        let a = s.asin();
        out.push(reduce((a - c) / 2.0));
        out.push(reduce((PI - a - c) / 2.0));
    }
    out
}

/// The fin deflections (pitch pair, yaw pair; each within ±20°) whose moment *increment* over the
/// undeflected fins is nearest to `m`, and that increment. The undeflected fins' moment at
/// incidence (eq. 19–20 with b = 0) is aerodynamic stability, accounted with the body's moment
/// ([`crate::attitude_control::aero_moment`]). With sin(b − α) cos b = ½[sin(2b − α) − sin α], the
/// pitch pair's total moment M_y asks sin(2b − α) = −2 M_y / (k l) + sin α, k = 2 Q S C̄,
/// l = x_fin − x_CG; the yaw pair's sin(−b − β) cos b = −½[sin(2b + β) + sin β] asks
/// sin(2b + β) = −2 M_z / (k l) − sin β.
pub fn fins_for(m: [f64; 2], q: f64, alpha: f64, beta: f64, x_cg: f64) -> ([f64; 2], [f64; 2]) {
    let k = 2.0 * q * FIN_AREA * FIN_C;
    let arm = X_FIN - x_cg;
    if !(k * arm.abs() > 1e-9) {
        return ([0.0; 2], [0.0; 2]);
    }
    let kl = k * arm;
    let neutral = fins_moment([0.0; 2], q, alpha, beta, x_cg);
    let want = [m[0] + neutral[0], m[1] + neutral[1]];
    let pitch = |b: f64| fins_moment([b, 0.0], q, alpha, beta, x_cg)[0];
    let yaw = |b: f64| fins_moment([0.0, b], q, alpha, beta, x_cg)[1];
    let bp = nearest_deflection(pitch, want[0], &sinusoid_points(-2.0 * want[0] / kl + alpha.sin(), -alpha));
    let by = nearest_deflection(yaw, want[1], &sinusoid_points(-2.0 * want[1] / kl - beta.sin(), beta));
    let b = [bp, by];
    (b, fins_moment_increment(b, q, alpha, beta, x_cg))
}

/// The fin pairs' moment at deflections `b` over the undeflected fins' (eqs. 18–22; the part
/// the allocation gives, the rest being aerodynamic stability) [N m].
pub fn fins_moment_increment(b: [f64; 2], q: f64, alpha: f64, beta: f64, x_cg: f64) -> [f64; 2] {
    let (at, neutral) = (fins_moment(b, q, alpha, beta, x_cg), fins_moment([0.0; 2], q, alpha, beta, x_cg));
    [at[0] - neutral[0], at[1] - neutral[1]]
}

/// Eqs. (23)–(24): cold-gas thrusters with commands (β_y, β_z) ∈ [−1, 1], force T̄(0, −β_z, β_y)
/// at x_thr: M_y = −(x_thr − x_CG) T̄ β_y, M_z = −(x_thr − x_CG) T̄ β_z.
pub fn rcs_moment(beta: [f64; 2], x_cg: f64) -> [f64; 2] {
    let k = -(X_RCS - x_cg) * RCS_THRUST;
    [k * beta[0], k * beta[1]]
}

/// The thruster commands (each within ±1) nearest to giving `m`, and the moment they give.
pub fn rcs_for(m: [f64; 2], x_cg: f64) -> ([f64; 2], [f64; 2]) {
    let k = -(X_RCS - x_cg) * RCS_THRUST;
    let beta = [(m[0] / k).clamp(-1.0, 1.0), (m[1] / k).clamp(-1.0, 1.0)];
    (beta, rcs_moment(beta, x_cg))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 2], b: [f64; 2], tol: f64) -> bool {
        (a[0] - b[0]).abs() <= tol && (a[1] - b[1]).abs() <= tol
    }

    /// An independent check of the lever: a nozzle deflected +β_y pushes the tail towards −z_B,
    /// which pitches the nose about +y by T sin β · (x_CG − x_PVP) — with the sign of eq. (16)'s
    /// cross product, M_y = −T sin β (x_CG − x_PVP).
    #[test]
    fn tvc_inverse_is_exact_inside_the_limits_and_saturates_outside() {
        let (t, x_cg) = (600e3, 4.5);
        let m = tvc_moment(t, x_cg, [0.01, 0.0]);
        assert!((m[0] + t * 0.01f64.sin() * (x_cg - X_PIVOT)).abs() < 1e-6);
        let want = [-50e3, 30e3];
        let (beta, got) = tvc_for(want, t, x_cg);
        assert!(close(got, want, 1e-6), "{got:?}");
        assert!(close(tvc_moment(t, x_cg, beta), want, 1e-6));
        let (beta, got) = tvc_for([1e9, -1e9], t, x_cg);
        assert!((beta[0].abs() - TVC_MAX).abs() < 1e-12 && (beta[1].abs() - TVC_MAX).abs() < 1e-12);
        assert!(got[0] > 0.0 && got[1] < 0.0);
        assert_eq!(tvc_for([1e3, 1e3], 0.0, x_cg), ([0.0; 2], [0.0; 2]));
    }

    /// Fins inverted (moment increments) against a brute-force search over the deflection range, nose first (α ≈ 0),
    /// base first (α ≈ π, where the effectiveness changes sign) and broadside.
    #[test]
    fn fins_inverse_is_the_best_deflection_in_range() {
        let (q, x_cg) = (8e3, 4.5);
        for &(alpha, beta) in &[(0.02, -0.01), (3.0, 0.05), (-3.05, -0.03), (1.5, 0.2), (0.0, 0.0)] {
            for &want in &[[0.0, 0.0], [20e3, -15e3], [-300e3, 300e3], [5e3, 1e3]] {
                let (b, got) = fins_for(want, q, alpha, beta, x_cg);
                assert!(b[0].abs() <= FIN_MAX + 1e-12 && b[1].abs() <= FIN_MAX + 1e-12);
                let neutral = fins_moment([0.0; 2], q, alpha, beta, x_cg);
                let total = fins_moment(b, q, alpha, beta, x_cg);
                assert!(close([total[0] - neutral[0], total[1] - neutral[1]], got, 1e-6));
                for axis in 0..2 {
                    let mut best = f64::INFINITY;
                    for i in 0..=4000 {
                        let x = -FIN_MAX + 2.0 * FIN_MAX * i as f64 / 4000.0;
                        let bb = if axis == 0 { [x, 0.0] } else { [0.0, x] };
                        best = best.min((fins_moment(bb, q, alpha, beta, x_cg)[axis] - neutral[axis] - want[axis]).abs());
                    }
                    assert!((got[axis] - want[axis]).abs() <= best + 1.0, "α {alpha} axis {axis} want {want:?}: {got:?}, brute force {best}");
                }
            }
        }
    }

    /// The servo model against RlvPlant's own fin servo (`advance_fin`, restated: a move towards the
    /// command of at most the rate limit times the step, the command within ±20°), over a step
    /// split in ten, and at its limits.
    #[test]
    fn the_fin_servo_moves_at_the_rate_limit_towards_the_command() {
        let h = 0.01;
        let step = 40f64.to_radians() * h;
        assert_eq!(fin_servo([0.0, 0.1], [1.0, 0.1], h), [step, 0.1]);
        assert_eq!(fin_servo([0.0, 0.0], [0.5 * step, -0.3 * step], h), [0.5 * step, -0.3 * step]);
        let near_stop = FIN_MAX - 0.5 * step;
        assert_eq!(fin_servo([near_stop, -near_stop], [1.0, -1.0], h), [FIN_MAX, -FIN_MAX]);
        // ten sub-steps of the plant's servo land where one step of the model does
        let (mut b, to) = (-0.2f64, 0.3f64);
        for _ in 0..10 {
            b += (to.clamp(-FIN_MAX, FIN_MAX) - b).clamp(-step / 10.0, step / 10.0);
        }
        assert!((fin_servo([-0.2, 0.0], [to, 0.0], h)[0] - b).abs() < 1e-15);
    }

    #[test]
    fn fin_effectiveness_reverses_base_first() {
        // the same deflection, nose first and base first: opposite pitch moments (eq. 19)
        let nose = fins_moment([0.1, 0.0], 5e3, 0.0, 0.0, 4.5);
        let base = fins_moment([0.1, 0.0], 5e3, std::f64::consts::PI, 0.0, 4.5);
        assert!(nose[0] < 0.0 && base[0] > 0.0 && (nose[0] + base[0]).abs() < 1e-6);
    }

    #[test]
    fn rcs_gives_the_moment_of_eq_24() {
        let (beta, got) = rcs_for([-1000.0, 500.0], 4.5);
        assert!(close(got, [-1000.0, 500.0], 1e-9) && close(rcs_moment(beta, 4.5), got, 1e-9));
        let (beta, _) = rcs_for([1e6, 1e6], 4.5);
        assert_eq!(beta, [-1.0, -1.0]);
        assert!((rcs_moment([1.0, 0.0], 4.5)[0] + RCS_THRUST * (X_RCS - 4.5)).abs() < 1e-9);
    }
}
