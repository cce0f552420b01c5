//! The onboard mass estimate (spec/plant.md §11b: there is no mass sensor): the mass at the start
//! less the integrated commanded propellant flow at the onboard Isp, ṁ = −T_cmd / (Isp g₀)
//! (eq. 17 with the guidance's own command and its engine data, never the plant's true mass),
//! pulled towards the mass the accelerometers give where the thrust dominates, m = (T_cmd +
//! A_x) / f_x. The flow integration alone drifts by the thrust and Isp errors times the propellant
//! burnt (1.4 % of the ascent's 82 t: over a tonne at the landing); the thrust-to-acceleration
//! mass errs by the thrust's own error (1 % of the stage, ≈ 50 kg at the landing) whatever was
//! burnt before.

use fmu_plant::propulsion::mass_flow;

/// Time constant of the pull towards the thrust-to-acceleration mass [s]. Assumed: 10 s, long
/// against the engine's response to a throttle step and the gusts' drag (both well under a
/// second), short against the minutes over which the flow integration drifts.
pub const THRUST_MASS_TAU_S: f64 = 10.0;
/// Largest share of the modelled aerodynamic axial force in the thrust for a thrust-to-
/// acceleration sample [-]. Assumed: 1 %: the onboard drag model is the base-first descent's
/// (15 % 1σ of C_A there, and no model of the nose-first ascent, where it is several times the
/// nose's drag), so only where the air's share is this small is the model's error under the
/// thrust's own 1 % (the ascent's first seconds and its last 15 s, the boostback; not the
/// landing burn, where the drag is a fifth of the thrust or more).
pub const THRUST_MASS_AERO_SHARE_MAX: f64 = 0.01;
/// Least sensed axial specific force for a sample [m/s²] (an engine at idle is no measurement).
pub const THRUST_MASS_MIN_F: f64 = 2.0;

/// The mass [kg] the thrust `thrust` [N] and the modelled aerodynamic force along the thrust axis
/// `aero_axial` [N] give with the sensed axial specific force `f_axial` [m/s²]: (T + A_x) / f_x,
/// where the thrust dominates; None elsewhere.
pub fn thrust_to_acceleration_mass(thrust: f64, aero_axial: f64, f_axial: f64) -> Option<f64> {
    let usable = thrust > 0.0 && aero_axial.abs() <= THRUST_MASS_AERO_SHARE_MAX * thrust && f_axial >= THRUST_MASS_MIN_F;
    usable.then(|| (thrust + aero_axial) / f_axial)
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassEstimate {
    pub mass: f64,
    /// The lowest mass the estimate may reach (the dry stage) [kg].
    pub floor: f64,
}

impl MassEstimate {
    /// The estimate after dt seconds at the commanded thrust [N], Isp [s].
    pub fn burn(&mut self, thrust_cmd: f64, isp: f64, dt: f64) {
        if thrust_cmd > 0.0 && dt > 0.0 && isp > 0.0 {
            self.mass = (self.mass + mass_flow(thrust_cmd, isp) * dt).max(self.floor);
        }
    }

    /// Over dt seconds, the pull towards a thrust-to-acceleration mass sample (time constant
    /// THRUST_MASS_TAU_S).
    pub fn correct(&mut self, sample: Option<f64>, dt: f64) {
        if let Some(m) = sample.filter(|m| m.is_finite() && dt > 0.0) {
            let k = (dt / THRUST_MASS_TAU_S).min(1.0);
            self.mass = (self.mass + k * (m - self.mass)).max(self.floor);
        }
    }

    /// The payload released at separation [kg].
    pub fn release(&mut self, payload: f64) {
        self.mass = (self.mass - payload).max(self.floor);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 600 kN for 30 s at Isp 280 s: 6555.3 kg (eq. 17 by hand: 600e3·30/(280·9.80665)).
    #[test]
    fn the_boostback_burns_its_propellant_at_the_onboard_isp() {
        let mut m = MassEstimate { mass: 20_000.0, floor: 2_750.0 };
        for _ in 0..3000 {
            m.burn(600e3, 280.0, 0.01);
        }
        assert!((20_000.0 - m.mass - 6_555.3).abs() < 0.1, "{}", m.mass);
        m.burn(1e9, 280.0, 1.0);
        assert_eq!(m.mass, 2_750.0);
    }

    /// A stage 600 kg heavier than the flow integration believes (a tonne burnt 1.4 % off), at
    /// 300 kN: the pull brings the estimate within 1 % in 10 τ; an idling engine or an air load
    /// beyond 1 % of the thrust gives no sample.
    #[test]
    fn the_thrust_to_acceleration_mass_corrects_a_drifted_estimate() {
        let truth = 5_000.0;
        let mut m = MassEstimate { mass: 4_400.0, floor: 2_750.0 };
        let f = (300e3 + 2e3) / truth;
        for _ in 0..10_000 {
            m.correct(thrust_to_acceleration_mass(300e3, 2e3, f), 0.01);
        }
        assert!((m.mass - truth).abs() < 0.01 * truth, "{}", m.mass);
        assert_eq!(thrust_to_acceleration_mass(300e3, 5e3, f), None);
        assert_eq!(thrust_to_acceleration_mass(3e3, 0.0, 0.6), None);
    }
}
