//! The moment disturbance observer: what the onboard model misses of the moment acting on the
//! stage, measured from the body's angular acceleration, so the law can cancel it.
//!
//! Base first, the stage's net aerodynamic stiffness is the small difference of two large ones:
//! the body's (unstable, its CP between the leading base and the CG) less the undeflected fins'
//! at the trailing top. At h_s (25 km, Mach 2.9, 17 kPa) a dispersed stage (C_N × 1.14, fin slope
//! × 0.80, x_CP 0.42 m towards the base) has ≈ 22 s⁻² per J_N where the onboard model predicts
//! ≈ 1.4: a law at ω = 3 rad/s (ω² = 9) cannot hold it, and the stage departed within a second
//! of the hand-over, its moment demand ramping from 10 to 140 kN m against 90 to 330 kN m of air
//! (rtls_6dof_recovery run 10). The observer measures the whole moment instead of trusting the
//! model:
//!
//!   d = J_N (ω_k − ω_{k−1}) / h − M_applied − ½ (A_{k−1} + A_k)
//!
//! per lateral axis (body y, z), with ω the measured body rates, A the onboard aerodynamic moment
//! at the measured attitude and M_applied the moment the allocation gave for the interval
//! [t_{k−1}, t_k] (commanded at t_{k−2}: the master's Jacobi exchange holds a command computed at
//! t over [t + h, t + 2h], as the law's delay compensation assumes). d is low-passed with
//! [`OBSERVER_TAU_S`] and the law subtracts the estimate from its moment (the classic
//! disturbance-observer structure: below 1/τ the loop sees the nominal model, whatever the air,
//! the fins' slope, the inertia or a TVC misalignment really are). The estimate is bounded by the
//! actuators' authority: there is nothing to gain from asking for more than they can give.
//!
//! The gyroscopic term (J_A − J_N) p r is left out (the stage rolls at under 1°/s).

/// Time constant of the observer's low-pass [s]. Assumed: 0.1 s (10 rad/s), twice the fastest
/// aerodynamic divergence the dispersions give base first (√22 s⁻² ≈ 4.7 rad/s) and a factor
/// 3–4 below what the loop's delays allow (the 15 ms exchange, up to 10 ms of actuator delay and
/// the 30 rad/s nozzle cost 35° of phase at 10 rad/s). The gyros' angle random walk
/// (0.125 °/√h) differentiated at 100 Hz and filtered over 0.1 s is ≈ 0.01 rad/s² (0.5 kN m on
/// the empty stage).
pub const OBSERVER_TAU_S: f64 = 0.1;

/// The observer's memory between steps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MomentObserver {
    /// Measured body rates about y and z at the previous step [rad/s].
    pub rates: [f64; 2],
    /// The onboard aerodynamic moment at the previous step's measured attitude [N m].
    pub aero: [f64; 2],
    /// The moments the allocation gave at the last two steps, the newest first [N m].
    pub applied: [[f64; 2]; 2],
    /// The estimate of the moment the model misses (body y, z) [N m].
    pub estimate: [f64; 2],
    /// Steps seen since the start, up to 2: a sample needs two steps of history.
    pub steps: u32,
}

impl MomentObserver {
    /// Take the sample of this step from the measured `rates` and the onboard aerodynamic moment
    /// `aero` at this step (inertia `j` [kg m²], step `h` [s]) and low-pass it into the estimate,
    /// bounded by `bound` [N m] per axis. Returns the estimate the law uses this step.
    pub fn update(&mut self, rates: [f64; 2], aero: [f64; 2], j: f64, h: f64, bound: f64) -> [f64; 2] {
        if self.steps >= 2 && h > 0.0 {
            let gain = h / (OBSERVER_TAU_S + h);
            for i in 0..2 {
                let sample = j * (rates[i] - self.rates[i]) / h - self.applied[1][i] - 0.5 * (self.aero[i] + aero[i]);
                let next = self.estimate[i] + gain * (sample - self.estimate[i]);
                self.estimate[i] = if next.is_finite() { next.clamp(-bound.max(0.0), bound.max(0.0)) } else { self.estimate[i] };
            }
        }
        self.rates = rates;
        self.aero = aero;
        self.estimate
    }

    /// Remember the moment the allocation gave at this step.
    pub fn applied(&mut self, moment: [f64; 2]) {
        self.applied = [moment, self.applied[0]];
        self.steps = (self.steps + 1).min(2);
    }

    /// Every number of the memory is finite.
    pub fn is_finite(&self) -> bool {
        self.rates.iter().chain(&self.aero).chain(self.applied.iter().flatten()).chain(&self.estimate).all(|x| x.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rigid body J θ̈ = M_applied + D under a constant unknown D, the applied moment two steps
    /// late as the exchange holds it: the estimate converges to D as the low-pass says,
    /// 1 − (τ/(τ+h))^n of it after n samples.
    #[test]
    fn the_estimate_is_the_unmodelled_moment_low_passed() {
        let (j, h, d) = (5e4, 0.01, 30e3);
        let mut o = MomentObserver::default();
        let mut rate = 0.0;
        let mut commands = [0.0f64; 3];
        let mut last = [0.0; 2];
        for k in 0..60 {
            // the command of step k − 2 acted over the last interval
            if k > 0 {
                rate += h * (commands[(k + 1) % 3] + d) / j;
            }
            last = o.update([0.0, rate], [0.0; 2], j, h, 1e6);
            let cmd = -0.5 * last[1] + 1e3 * (k as f64).sin();
            commands[k % 3] = cmd;
            o.applied([0.0, cmd]);
        }
        // 60 steps, the first two without a sample: 58 samples
        let want = d * (1.0 - (OBSERVER_TAU_S / (OBSERVER_TAU_S + h)).powi(58));
        assert!((last[1] - want).abs() < 1e-6 * d, "{} against {want}", last[1]);
        assert_eq!(last[0], 0.0);
    }

    /// The estimate stays within the bound, and a non-finite sample leaves it as it was.
    #[test]
    fn the_estimate_is_bounded_and_ignores_non_finite_samples() {
        let mut o = MomentObserver { steps: 2, ..Default::default() };
        let e = o.update([0.0, 10.0], [0.0; 2], 5e4, 0.01, 1e4);
        assert_eq!(e, [0.0, 1e4]);
        let e = o.update([0.0, f64::NAN], [0.0; 2], 5e4, 0.01, 1e4);
        assert_eq!(e, [0.0, 1e4]);
    }
}
