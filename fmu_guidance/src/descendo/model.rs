//! The onboard model DESCENDO plans with and its commands fly (spec/descendo.md §3, §14.4): the
//! navigated state, the point mass in the flat recovery-pad (RP) frame under constant gravity,
//! the tabulated atmosphere and drag of `crate::onboard` scaled by the in-flight estimates, the
//! assumed wind; and every propagation of that point mass (ballistic prediction, the acceptance
//! replay), each one RK4 of `crate::vec3::rk4_step`.

use super::socp::AffineDrag;
use crate::onboard::{self, G0};
use crate::scenario as sc;
use crate::vec3::{PointMass, norm, rk4_step};

/// RK4 steps per node interval of a plan's propagation on the onboard model (the acceptance
/// replay and the discretisation defects of the SOCP 2 passes, which must agree): 8, so the RK4
/// error on the ≤ 2.3 s intervals of a recovery is far below the rules' own (its step then ≤ 0.3 s
/// against the drag's ≥ 10 s time constant).
pub const RK4_STEPS_PER_INTERVAL: usize = 8;

/// Navigated state in the recovery-pad frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nav {
    pub t: f64,
    pub r: [f64; 3],
    pub v: [f64; 3],
    pub mass: f64,
}

/// The onboard model as one value: what the plans and the commands assume of the air and the
/// aerodynamics, beyond `crate::onboard`'s tables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnboardModel {
    /// Altitude of the recovery pad [m] (density is evaluated at pad_alt + r_z).
    pub pad_alt: f64,
    /// The wind the onboard drag model assumes, RP frame [m/s] (the velocity of the air): the
    /// drag acts on the air-relative velocity v − w. Zero unless estimated (crate::air_data).
    pub wind: [f64; 3],
    /// Factor on the onboard drag model: 1 unless estimated from the sensed specific force
    /// (crate::drag_estimate).
    pub drag_scale: f64,
    /// Factor on the onboard lateral aerodynamic force of the tilted stage (`lateral_force`): 1
    /// unless estimated from the sensed specific force (crate::drag_estimate).
    pub lift_scale: f64,
}

impl Default for OnboardModel {
    fn default() -> Self {
        // RTLS: the recovery pad is the launch pad
        OnboardModel { pad_alt: sc::LP_ALT_M, wind: [0.0; 3], drag_scale: 1.0, lift_scale: 1.0 }
    }
}

impl OnboardModel {
    /// The onboard drag constant c = ½ρ S C_D / m (crate::onboard) times the estimated drag
    /// scale, at the height `h` [m] for the air-relative speed [m/s].
    pub fn drag_constant(&self, h: f64, speed: f64, mass: f64) -> f64 {
        self.drag_scale * onboard::drag_constant(h, speed, mass)
    }

    /// The onboard aerodynamic force across the flow of the base-first stage tilted by `phi`
    /// [rad] from retrograde, against the tilt [N]: Q S `onboard::lateral_force_coefficient`
    /// times the estimated lateral-force scale, at the height `h` [m] for the air-relative speed
    /// [m/s].
    pub fn lateral_force(&self, h: f64, air_speed: f64, phi: f64) -> f64 {
        self.lift_scale * nominal_lateral_force(h, air_speed, phi)
    }

    /// The air-relative velocity v − w of an Earth-relative velocity in the assumed wind.
    pub fn air_relative(&self, v: &[f64; 3]) -> [f64; 3] {
        [v[0] - self.wind[0], v[1] - self.wind[1], v[2] - self.wind[2]]
    }

    /// The drag deceleration of the onboard point mass: d = −½ρ S C_D |v_a| v_a / m in the flat
    /// RP frame, with the air-relative velocity v_a = v − w.
    pub fn drag_acceleration(&self, r: &[f64; 3], v: &[f64; 3], mass: f64) -> [f64; 3] {
        let va = self.air_relative(v);
        let speed = norm(&va);
        let c = self.drag_constant(self.pad_alt + r[2], speed, mass);
        [-c * speed * va[0], -c * speed * va[1], -c * speed * va[2]]
    }

    /// Frozen drag d[k] = −κ[k] (v[k] − w) as an affine form (SOCP 1).
    pub fn frozen_drag(&self, kappa: &[f64]) -> AffineDrag {
        let mut d = AffineDrag::frozen(kappa);
        for (k, kp) in kappa.iter().enumerate() {
            for i in 0..3 {
                d.c0[k][i] = kp * self.wind[i];
            }
        }
        d
    }

    /// The onboard dynamic pressure ½ρ|v − w|² [Pa] at the RP-frame position `r` (density at
    /// the pad's altitude plus r_z) for the Earth-relative velocity `v` in the assumed wind.
    pub fn dynamic_pressure(&self, r: &[f64; 3], v: &[f64; 3]) -> f64 {
        let n = norm(&self.air_relative(v));
        0.5 * onboard::density(self.pad_alt + r[2].max(0.0)) * n * n
    }

    /// The part of a planned steering acceleration `l` across the air-relative flow of the
    /// velocity `v`: what an aerodynamic force, normal to the flow, can give of it.
    pub fn across_flow(&self, l: &[f64; 3], v: &[f64; 3]) -> [f64; 3] {
        let va = self.air_relative(v);
        let speed = norm(&va);
        if speed < 1e-6 {
            return *l;
        }
        let along = (l[0] * va[0] + l[1] * va[1] + l[2] * va[2]) / (speed * speed);
        [l[0] - along * va[0], l[1] - along * va[1], l[2] - along * va[2]]
    }

    /// One RK4 step of length h of the drag-only ballistic point mass (flat gravity).
    fn ballistic_step(&self, r: &mut [f64; 3], v: &mut [f64; 3], mass: f64, h: f64) {
        let x = rk4_step(&PointMass { r: *r, v: *v, m: mass }, h, |_, x| {
            let d = self.drag_acceleration(&x.r, &x.v, mass);
            ([d[0], d[1], d[2] - G0], 0.0)
        });
        (*r, *v) = (x.r, x.v);
    }

    /// Drag-only ballistic prediction at the node times: κ = c|v| (held after the predicted
    /// impact) and the predicted velocities.
    pub fn ballistic(&self, nav: &Nav, times: &[f64]) -> (Vec<f64>, Vec<[f64; 3]>) {
        let (mut r, mut v) = (nav.r, nav.v);
        let mut t = nav.t;
        let mut kappa = Vec::with_capacity(times.len());
        let mut vel = Vec::with_capacity(times.len());
        let mut last = 0.0;
        for &tk in times {
            while t < tk - 1e-9 {
                let h = (tk - t).min(0.5);
                self.ballistic_step(&mut r, &mut v, nav.mass, h);
                t += h;
            }
            if r[2] > 0.0 {
                let speed = norm(&self.air_relative(&v));
                last = self.drag_constant(self.pad_alt + r[2], speed, nav.mass) * speed;
            }
            kappa.push(last);
            vel.push(v);
        }
        (kappa, vel)
    }

    /// Horizontal distance from the pad of the drag-only ballistic impact (r_z = 0) from `nav`
    /// [m]: where the stage lands without a plan (it coasts until the terminal law brakes it,
    /// `terminal::must_brake`, and that law can move it only a little). Infinite when it does not
    /// come down within 600 s.
    pub fn ballistic_miss(&self, nav: &Nav) -> f64 {
        let (mut r, mut v) = (nav.r, nav.v);
        let h = 0.5;
        for _ in 0..1200 {
            let (r0, z0) = (r, r[2]);
            if z0 <= 0.0 {
                return r[0].hypot(r[1]);
            }
            self.ballistic_step(&mut r, &mut v, nav.mass, h);
            if r[2] <= 0.0 {
                let f = z0 / (z0 - r[2]);
                return (r0[0] + f * (r[0] - r0[0])).hypot(r0[1] + f * (r[1] - r0[1]));
            }
        }
        f64::INFINITY
    }
}

/// `OnboardModel::lateral_force` of the nominal model (scale 1).
pub fn nominal_lateral_force(h: f64, air_speed: f64, phi: f64) -> f64 {
    let q = 0.5 * onboard::density(h) * air_speed * air_speed;
    q * onboard::S_REF * onboard::lateral_force_coefficient(phi, air_speed / onboard::speed_of_sound(h))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::descendo::settings::Settings;

    /// What an aerodynamic force can give of a planned steering: its part across the air-relative
    /// flow (here with a 10 m/s wind along x).
    #[test]
    fn across_flow_keeps_only_the_steering_normal_to_the_air_relative_velocity() {
        let s = Settings { model: OnboardModel { wind: [10.0, 0.0, 0.0], ..OnboardModel::default() }, ..Settings::default() };
        let v = [10.0, 0.0, -100.0]; // air-relative: straight down
        let l = s.model.across_flow(&[3.0, -2.0, 1.5], &v);
        assert!((l[0] - 3.0).abs() < 1e-12 && (l[1] + 2.0).abs() < 1e-12 && l[2].abs() < 1e-12, "{l:?}");
        let v = [-60.0, 0.0, -80.0];
        let va = s.model.air_relative(&v);
        let l = s.model.across_flow(&[1.0, 2.0, 3.0], &v);
        assert!((l[0] * va[0] + l[1] * va[1] + l[2] * va[2]).abs() < 1e-9 && (l[1] - 2.0).abs() < 1e-12, "{l:?}");
    }

    #[test]
    fn the_ballistic_miss_in_vacuum_is_the_parabola_s() {
        // no drag (scale 0): the fall from z0 at v_z meets the ground after (v_z + √(v_z² + 2 g z0))/g
        let s = Settings { model: OnboardModel { drag_scale: 0.0, ..OnboardModel::default() }, ..Settings::default() };
        let nav = Nav { t: 0.0, r: [1000.0, -200.0, 5000.0], v: [-30.0, 4.0, -100.0], mass: 4000.0 };
        let t = (-100.0 + (100.0f64 * 100.0 + 2.0 * G0 * 5000.0).sqrt()) / G0;
        let want = (1000.0 - 30.0 * t).hypot(-200.0 + 4.0 * t);
        // (RK4 is exact for the parabola; the impact is interpolated linearly within its 0.5 s
        // step, ≈ g h²/8 = 0.3 m of height there, a few centimetres along the ground)
        assert!((s.model.ballistic_miss(&nav) - want).abs() < 0.1, "{} against {want}", s.model.ballistic_miss(&nav));
    }
}
