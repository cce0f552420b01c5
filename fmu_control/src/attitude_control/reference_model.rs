//! The reference model: a second-order filter between the guidance's reference axis and the law.
//! The guidance's references jump (a new DESCENDO plan every second turns the thrust direction by
//! 10–20°, the terminal descent reverses its tilt) and ramp at rates set for perfect attitude (the
//! 15°/s flip); a law that closes such steps at its full bandwidth saturates the rate-limited fins
//! (40°/s, a second from one stop to the other) and the TVC (20°/s), overshoots and rings (seen:
//! ±25° limit cycles at the landing in the Kourou wind). The model turns the reference axis into
//! one the actuators can follow: its angular acceleration is at most a fraction of what they can
//! give and its rate at most `rate_max`, and the law tracks it with its rate and acceleration fed
//! forward. Where the reference moves smoothly (the ascent's pitch programme) its rate is fed into
//! the model too, so the model follows it without lag.
//!
//! ẇ_m = ω_m² e_m + 2 ζ ω_m (w_ref − w_m),  |ẇ_m| ≤ a_lim,  |w_m| ≤ rate_max,  ḋ_m = w_m × d_m
//! with e_m the rotation from the model axis d_m to the reference axis and w_ref the reference's
//! own turn rate (zero where it jumps); all in LP axes, normal to the axis (the roll is free).

use super::pointing::{rotate, rotation_between};
use nalgebra::Vector3;

/// The model's state: its axis (unit, LP) and angular velocity (LP, normal to the axis) [rad/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceModel {
    pub axis: [f64; 3],
    pub rate: [f64; 3],
}

/// The limits and tuning of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelLimits {
    /// Natural frequency ω_m [rad/s] and damping ζ.
    pub omega: f64,
    pub zeta: f64,
    /// Largest angular acceleration [rad/s²] and rate [rad/s].
    pub acceleration: f64,
    pub rate: f64,
}

impl ReferenceModel {
    /// A model at rest on `axis`.
    pub fn at(axis: &Vector3<f64>) -> ReferenceModel {
        ReferenceModel { axis: [axis.x, axis.y, axis.z], rate: [0.0; 3] }
    }

    pub fn axis(&self) -> Vector3<f64> {
        Vector3::from(self.axis)
    }

    pub fn rate(&self) -> Vector3<f64> {
        Vector3::from(self.rate)
    }

    /// Advance by `h` towards the reference axis `target` (unit, LP) turning at `target_rate`;
    /// returns the model's angular acceleration over the step [rad/s², LP].
    pub fn step(&mut self, target: &Vector3<f64>, target_rate: &Vector3<f64>, l: &ModelLimits, h: f64) -> Vector3<f64> {
        let d = self.axis();
        let normal = |v: Vector3<f64>, d: &Vector3<f64>| v - d * d.dot(&v);
        let w = self.rate();
        let mut acc = normal(rotation_between(&d, target) * (l.omega * l.omega) + (normal(*target_rate, &d) - w) * (2.0 * l.zeta * l.omega), &d);
        if acc.norm() > l.acceleration {
            acc *= l.acceleration / acc.norm();
        }
        let mut w_next = w + acc * h;
        if w_next.norm() > l.rate {
            w_next *= l.rate / w_next.norm();
        }
        let acc = (w_next - w) / h;
        // turn the axis at the step's mean rate, then keep the rate normal to the new axis
        let d_next = rotate(&d, &((w + w_next) * (0.5 * h))).normalize();
        let w_next = normal(w_next, &d_next);
        self.axis = [d_next.x, d_next.y, d_next.z];
        self.rate = [w_next.x, w_next.y, w_next.z];
        acc
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> ModelLimits {
        ModelLimits { omega: 1.5, zeta: 0.8, acceleration: 0.5, rate: 0.35 }
    }

    #[test]
    fn a_step_is_closed_within_the_limits_without_overshoot() {
        let start = Vector3::new(1.0, 0.0, 0.0);
        let target = Vector3::new(20f64.to_radians().cos(), 0.0, 20f64.to_radians().sin());
        let mut m = ReferenceModel::at(&start);
        let (mut worst_acc, mut worst_rate, mut overshoot): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for _ in 0..1500 {
            let acc = m.step(&target, &Vector3::zeros(), &limits(), 0.01);
            worst_acc = worst_acc.max(acc.norm());
            worst_rate = worst_rate.max(m.rate().norm());
            let elevation = m.axis[2].atan2(m.axis[0]);
            overshoot = overshoot.max(elevation - 20f64.to_radians());
        }
        assert!(worst_acc <= 0.5 + 1e-9 && worst_rate <= 0.35 + 1e-9, "{worst_acc} {worst_rate}");
        // ζ = 0.8 overshoots 1.5 % linearly; the rate limit adds a little
        assert!(overshoot < 0.5f64.to_radians(), "overshoot {}°", overshoot.to_degrees());
        assert!(rotation_between(&m.axis(), &target).norm() < 1e-4);
        assert!((m.axis().norm() - 1.0).abs() < 1e-12 && m.rate().dot(&m.axis()).abs() < 1e-12);
    }

    /// A reference ramping at 1°/s with its rate fed in: the model follows it with no lag beyond
    /// the step it is given.
    #[test]
    fn a_ramp_with_its_rate_is_followed_without_lag() {
        let rate = 1f64.to_radians();
        let axis_at = |t: f64| Vector3::new((0.5 + rate * t).cos(), 0.0, (0.5 + rate * t).sin());
        let mut m = ReferenceModel::at(&axis_at(0.0));
        let w = Vector3::new(0.0, -rate, 0.0); // elevation rising turns the axis about −y
        for k in 0..2000 {
            m.step(&axis_at((k + 1) as f64 * 0.01), &w, &limits(), 0.01);
        }
        // the model one step behind the sample it was given: 0.01°
        let lag = rotation_between(&m.axis(), &axis_at(20.0)).norm();
        assert!(lag < 0.011f64.to_radians(), "lag {}°", lag.to_degrees());
    }
}
