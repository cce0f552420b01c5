//! The online look-up table (spec/descendo.md §9): the accepted plan's node times, thrust
//! acceleration w (RP frame), planned mass and state, interpolated linearly (consistent with the
//! first-order-hold controls of the SOCPs). Commands are T = m_nav · |w(t)| and the direction of w.

use super::socp::Trajectory;
use crate::vec3::{lerp3, norm};

#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub t: Vec<f64>,
    pub w: Vec<[f64; 3]>,
    pub r: Vec<[f64; 3]>,
    pub v: Vec<[f64; 3]>,
    pub mass: Vec<f64>,
    /// σ[k], the thrust-acceleration slack (the plan's mass budget) [m/s²].
    pub sigma: Vec<f64>,
    /// ℓ[k], the planned lateral aerodynamic acceleration (RP frame) [m/s²].
    pub lift: Vec<[f64; 3]>,
}

impl Plan {
    pub fn from_trajectory(tr: &Trajectory) -> Plan {
        Plan { t: tr.t.clone(), w: tr.w.clone(), r: tr.r.clone(), v: tr.v.clone(), mass: tr.mass.clone(), sigma: tr.sigma.clone(), lift: tr.lift.clone() }
    }

    /// (segment, fraction) for time t, held at the ends.
    fn locate(&self, t: f64) -> (usize, f64) {
        let n = self.t.len();
        if t <= self.t[0] {
            return (0, 0.0);
        }
        if t >= self.t[n - 1] {
            return (n - 2, 1.0);
        }
        let i = self.t.partition_point(|x| *x <= t).clamp(1, n - 1) - 1;
        (i, (t - self.t[i]) / (self.t[i + 1] - self.t[i]))
    }

    pub fn w_at(&self, t: f64) -> [f64; 3] {
        let (i, f) = self.locate(t);
        lerp3(&self.w[i], &self.w[i + 1], f)
    }

    pub fn lift_at(&self, t: f64) -> [f64; 3] {
        let (i, f) = self.locate(t);
        lerp3(&self.lift[i], &self.lift[i + 1], f)
    }

    /// Planned (r, v, m) at t.
    pub fn state_at(&self, t: f64) -> ([f64; 3], [f64; 3], f64) {
        let (i, f) = self.locate(t);
        (lerp3(&self.r[i], &self.r[i + 1], f), lerp3(&self.v[i], &self.v[i + 1], f), self.mass[i] + f * (self.mass[i + 1] - self.mass[i]))
    }

    pub fn propellant(&self) -> f64 {
        self.mass[0] - self.mass[self.mass.len() - 1]
    }

    pub fn touchdown_time(&self) -> f64 {
        self.t[self.t.len() - 1]
    }

    /// Thrust command at t for the navigated mass: (|T| [N], unit direction in the RP frame).
    pub fn thrust_command(&self, t: f64, mass: f64, t_min: f64, t_max: f64) -> (f64, [f64; 3]) {
        let w = self.w_at(t);
        let n = norm(&w);
        let dir = if n > 1e-9 { [w[0] / n, w[1] / n, w[2] / n] } else { [0.0, 0.0, 1.0] };
        ((mass * n).clamp(t_min, t_max), dir)
    }
}

/// Body attitude and thrust that realise a planned force on a stage flying nearly base first
/// (the plan models drag, not the force across the flow of a tilted body). With u = −v̂ the
/// retrograde direction, a body tilted by φ towards e ⊥ u with thrust T produces
/// T cos φ u + (T sin φ − L(φ)) e, where `lateral(φ)` = L(φ) ≥ 0 [N] is the aerodynamic force
/// across the flow, against the tilt (the normal force less the tilted axial force,
/// `onboard::lateral_force_coefficient` times Q S). Solving for the planned force F gives
/// T cos φ = F·u and g(φ) = (F·u) tan φ − L(φ) = ±|F⊥|: the smallest tilt with |g| = |F⊥|, towards
/// e where g > 0 (the thrust steers) and away from it where g < 0 (at high dynamic pressure the
/// air steers). Within `tilt_limit`; a force beyond reach gets the tilt of the largest |g|.
/// Returns (thrust [N], unit body/thrust direction).
pub fn allocate_thrust_and_attitude(force: [f64; 3], v: [f64; 3], lateral: impl Fn(f64) -> f64, tilt_limit: f64) -> (f64, [f64; 3]) {
    let f_norm = norm(&force);
    let speed = norm(&v);
    let straight = |f: [f64; 3]| if f_norm > 0.0 { (f_norm, [f[0] / f_norm, f[1] / f_norm, f[2] / f_norm]) } else { (0.0, [0.0, 0.0, 1.0]) };
    if speed < 5.0 {
        return straight(force);
    }
    let u = [-v[0] / speed, -v[1] / speed, -v[2] / speed];
    let along = force[0] * u[0] + force[1] * u[1] + force[2] * u[2];
    let perp = [force[0] - along * u[0], force[1] - along * u[1], force[2] - along * u[2]];
    // The body never turns more than the tilt limit from retrograde: a force with little or no
    // component along u is met with the least thrust along the tilted body (1e-3 of |F|).
    let a_par = along.max(1e-3 * f_norm);
    let a_perp = norm(&perp);
    if a_perp < 1e-9 {
        return (a_par, u);
    }
    let e = [perp[0] / a_perp, perp[1] / a_perp, perp[2] / a_perp];
    let g = |phi: f64| a_par * phi.tan() - lateral(phi);
    // scan for the first tilt that reaches |F⊥| (g(0) = 0), then bisect within the bracket
    let limit = tilt_limit.clamp(0.0, 1.5);
    let steps = ((limit / ALLOCATION_SCAN_STEP).ceil() as usize).max(1);
    let (mut lo, mut best) = (0.0f64, (0.0f64, 0.0f64));
    let mut hi = None;
    for i in 1..=steps {
        let phi = limit * i as f64 / steps as f64;
        let gi = g(phi);
        if gi.abs() > best.1.abs() {
            best = (phi, gi);
        }
        if gi.abs() >= a_perp {
            hi = Some(phi);
            break;
        }
        lo = phi;
    }
    let (phi, side) = match hi {
        Some(mut hi) => {
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                if g(mid).abs() >= a_perp { hi = mid } else { lo = mid }
            }
            (hi, g(hi).signum())
        }
        None => (best.0, if best.1 == 0.0 { 1.0 } else { best.1.signum() }),
    };
    let (sp, cp) = phi.sin_cos();
    let b = [cp * u[0] + side * sp * e[0], cp * u[1] + side * sp * e[1], cp * u[2] + side * sp * e[2]];
    (a_par / cp, b)
}

/// Tilt step of the scan in `allocate_thrust_and_attitude` [rad] (0.5°; bisection refines it).
const ALLOCATION_SCAN_STEP: f64 = 0.5 * std::f64::consts::PI / 180.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_air_the_body_points_along_the_force() {
        let (t, b) = allocate_thrust_and_attitude([3.0, 0.0, 4.0], [0.0, 0.0, -1.0], |_| 0.0, 0.5);
        assert!((t - 5.0).abs() < 1e-12 && (b[0] - 0.6).abs() < 1e-12 && (b[2] - 0.8).abs() < 1e-12);
    }

    #[test]
    fn thrust_plus_normal_force_reproduces_the_planned_force() {
        let v = [-300.0, 0.0, -400.0];
        let force = [60e3, 8e3, 90e3];
        for k in [0.0, 50e3, 200e3, 400e3] {
            let (t, b) = allocate_thrust_and_attitude(force, v, |phi: f64| k * phi.sin(), 0.5);
            let s = norm(&v);
            let u = [-v[0] / s, -v[1] / s, -v[2] / s];
            let d = b[0] * u[0] + b[1] * u[1] + b[2] * u[2];
            // normal force −K (b − (b·u) u) for the small-angle model
            let got: Vec<f64> = (0..3).map(|i| t * b[i] - k * (b[i] - d * u[i])).collect();
            let err = ((got[0] - force[0]).powi(2) + (got[1] - force[1]).powi(2) + (got[2] - force[2]).powi(2)).sqrt();
            assert!(err < 1e-3 * norm(&force) + 0.05 * norm(&force) * (1.0 - d.acos().cos()), "K = {k}: {got:?}");
        }
    }

    #[test]
    fn a_nonlinear_lateral_force_is_met_at_the_tilt_that_gives_the_planned_force() {
        // the stage's own lateral force law (onboard::lateral_force_coefficient, Mach 0.4) at
        // 6 kPa, so the air steers (K sin φ > T sin φ) and the cross-flow makes it nonlinear
        let qs = 6e3 * crate::onboard::S_REF;
        let lateral = |phi: f64| qs * crate::onboard::lateral_force_coefficient(phi, 0.4);
        let v = [-20.0, 0.0, -150.0];
        let s = norm(&v);
        let u = [-v[0] / s, -v[1] / s, -v[2] / s];
        for side in [8e3, 20e3, 30e3] {
            let force = [u[0] * 5e3 + side * u[2], 0.0, u[2] * 5e3 - side * u[0]];
            let (t, b) = allocate_thrust_and_attitude(force, v, lateral, 20f64.to_radians());
            let d = b[0] * u[0] + b[1] * u[1] + b[2] * u[2];
            let phi = d.clamp(-1.0, 1.0).acos();
            let tilt = [b[0] - d * u[0], b[1] - d * u[1], b[2] - d * u[2]];
            let tn = norm(&tilt);
            let got: Vec<f64> = (0..3).map(|i| t * b[i] - lateral(phi) * tilt[i] / tn).collect();
            let err = ((got[0] - force[0]).powi(2) + (got[1] - force[1]).powi(2) + (got[2] - force[2]).powi(2)).sqrt();
            if side < 25e3 {
                assert!(err < 1e-6 * norm(&force), "{side} N: {got:?} against {force:?}");
            } else {
                // beyond the 29 kN the 20° limit gives: the limit, the most it can
                assert!((phi.to_degrees() - 20.0).abs() < 1e-9 && norm(&tilt) > 0.0, "{side} N: tilt {}°", phi.to_degrees());
            }
            // the air steers: the body tilts away from the wanted side
            assert!(tilt[0] * force[0] < 0.0 || force[0].abs() < 1.0, "{tilt:?}");
        }
    }
}
