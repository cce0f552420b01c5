//! Actuator dynamics for the closed attitude mode (spec/plant.md §4): TVC as a second-order
//! system (ω_n, ζ) with position and rate limits; fins as rate-limited first-order servos.
//! Each actuator advances explicitly at the integrator step (held inside the RK4 stages).

use crate::vehicle::{FIN_MAX, TVC_MAX, TVC_OMEGA_N, TVC_ZETA};

/// A second-order, rate- and position-limited actuator.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SecondOrder {
    pub position: f64,
    pub rate: f64,
}

impl SecondOrder {
    /// Advance by `dt` towards `command` (semi-implicit Euler, stable for ω_n dt < 2), the rate
    /// limited to `rate_max` (nominal [`crate::vehicle::TVC_RATE_MAX`]).
    pub fn advance(&mut self, command: f64, dt: f64, rate_max: f64) {
        let cmd = command.clamp(-TVC_MAX, TVC_MAX);
        let acc = TVC_OMEGA_N * TVC_OMEGA_N * (cmd - self.position) - 2.0 * TVC_ZETA * TVC_OMEGA_N * self.rate;
        self.rate = (self.rate + acc * dt).clamp(-rate_max, rate_max);
        self.position = (self.position + self.rate * dt).clamp(-TVC_MAX, TVC_MAX);
        if self.position.abs() >= TVC_MAX {
            self.rate = 0.0;
        }
    }
}

/// A fin servo: moves towards its command at most at the rate limit `rate_max` (nominal
/// [`crate::vehicle::FIN_RATE_MAX`]).
pub fn advance_fin(position: f64, command: f64, dt: f64, rate_max: f64) -> f64 {
    let cmd = command.clamp(-FIN_MAX, FIN_MAX);
    position + (cmd - position).clamp(-rate_max * dt, rate_max * dt)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::{FIN_RATE_MAX, TVC_RATE_MAX};

    #[test]
    fn tvc_settles_on_its_command_and_respects_limits() {
        let mut a = SecondOrder::default();
        let mut max_rate: f64 = 0.0;
        for _ in 0..2000 {
            a.advance(0.05, 0.001, TVC_RATE_MAX);
            max_rate = max_rate.max(a.rate.abs());
        }
        assert!((a.position - 0.05).abs() < 1e-6);
        assert!(max_rate <= TVC_RATE_MAX + 1e-12);
        for _ in 0..5000 {
            a.advance(1.0, 0.001, TVC_RATE_MAX);
        }
        assert!((a.position - TVC_MAX).abs() < 1e-12);
        // a dispersed rate limit binds at its own value
        let mut b = SecondOrder::default();
        let mut fastest: f64 = 0.0;
        for _ in 0..200 {
            b.advance(TVC_MAX, 0.001, 0.5 * TVC_RATE_MAX);
            fastest = fastest.max(b.rate.abs());
        }
        assert!((fastest - 0.5 * TVC_RATE_MAX).abs() < 1e-12, "{fastest}");
    }

    #[test]
    fn fin_rate_limit() {
        let p = advance_fin(0.0, 0.3, 0.1, FIN_RATE_MAX);
        assert!((p - FIN_RATE_MAX * 0.1).abs() < 1e-15);
        assert_eq!(advance_fin(0.1, 0.1, 0.1, FIN_RATE_MAX), 0.1);
        // a dispersed (halved) rate limit moves half as far
        assert!((advance_fin(0.0, 0.3, 0.1, 0.5 * FIN_RATE_MAX) - 0.5 * FIN_RATE_MAX * 0.1).abs() < 1e-15);
    }
}
