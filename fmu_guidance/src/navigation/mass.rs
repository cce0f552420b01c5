//! The onboard mass estimate (spec/plant.md §11b: there is no mass sensor): a three-state Kalman
//! filter of the mass m, the engine's thrust scale s (delivered over commanded thrust) and its
//! flow factor k (the onboard Isp over the engine's own: the flow per delivered newton).
//! Prediction: the commanded propellant flow at the onboard Isp, ṁ = −k s T_cmd / (Isp g₀) (eq. 17
//! with the guidance's own command and engine data, never the plant's true mass). Measurement:
//! the accelerometers' axial specific force where the engine burns, f_x = (s T_cmd + A_x) / m, with
//! A_x the onboard model's aerodynamic axial force. On the pad the loaded stage's mass is known
//! (the hand-over), so the first seconds of the ascent give the thrust scale; from then on f_x
//! gives the mass, and the mass's drift against the flow the filter predicts gives k. The flow
//! integration alone drifts by the thrust and Isp tolerances times the propellant burnt (the
//! Isp's 0.5 % of the ascent's 83 t alone is 415 kg at 1σ); a mass from f_x with the nominal
//! thrust errs by the thrust's 1 % of the stack (600 kg at separation).

use super::filter::GATE_CHI2_1DOF;
use fmu_plant::propulsion::mass_flow;
use nalgebra::{Matrix3, Vector3};

/// The engine's thrust and Isp tolerances (1σ) the onboard software assumes [-]: those the plant
/// disperses (spec/plant.md §11: thrust 1 %, Isp 1.41 s of 282 s). Both are biases of the flown
/// engine, the filter's states s and k, not noise: an Isp error modelled as noise correlated
/// over seconds let the mass's 1σ grow as √(τ t) instead of t (132 kg at MECO against the
/// bias's 415 kg), and the boostback's samples, a tonne off on a 2.5σ Isp, were gated out.
pub const THRUST_SIGMA: f64 = 0.01;
pub const ISP_SIGMA: f64 = 1.41 / 282.0;
/// The drag model's 1σ error on the aerodynamic axial force [-] (spec/plant.md §11: C_A 15 %).
pub const AERO_SIGMA: f64 = 0.15;
/// Largest share of the modelled aerodynamic axial force in the thrust for a sample [-], base
/// first (the force along the thrust) and nose first (against it). Assumed: 2 % base first, where
/// the model's 15 % stays within 0.3 % of the sample (the boostback; not the re-entry and
/// landing burns, where the drag is a fifth of the thrust or more); 0.1 % nose first, where the
/// onboard model (the base-first stage's C_A ≈ 1, against the nose's 0.3) is no model at all (the
/// ascent's first three seconds, which give the thrust scale against the known lift-off mass).
pub const AERO_SHARE_MAX: f64 = 0.02;
pub const NOSE_FIRST_AERO_SHARE_MAX: f64 = 0.001;
/// Least sensed axial specific force for a sample [m/s²] (an engine at idle is no measurement).
pub const MIN_F: f64 = 2.0;
/// The accelerometer's error on a sample [m/s²]: the HG1700 class's turn-on bias (one source:
/// fmu_plant's class constant, as the navigation filter's model).
pub const ACCEL_SIGMA: f64 = fmu_plant::sensors::imu::HG1700_ACCEL.bias;
/// The correlation time of a sample's error [s]: the accelerometer bias and the drag model's
/// error change over a second or more, so samples closer together than that are not independent;
/// each sample's variance is scaled by this over its interval, which makes the information per
/// second, and the estimate, independent of the communication step. Assumed: 1 s.
pub const SAMPLE_CORRELATION_S: f64 = 1.0;


#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassEstimate {
    pub mass: f64,
    /// The thrust scale s [-].
    pub scale: f64,
    /// The flow factor k [-]: the onboard Isp over the engine's.
    pub flow: f64,
    /// The covariance of (m, s, k).
    pub p: Matrix3<f64>,
    /// The lowest mass the estimate may reach (the dry stage) [kg].
    pub floor: f64,
}

/// The bounds of the thrust scale and the flow factor [-]: a factor beyond them is no engine of
/// this class (ten and more σ of either tolerance); they keep a diverged estimate finite.
pub const FACTOR_MIN: f64 = 0.5;
pub const FACTOR_MAX: f64 = 2.0;

impl MassEstimate {
    /// A filter at the hand-over mass `mass` [kg] of 1σ `sigma` [kg], the nominal engine.
    pub fn start(mass: f64, sigma: f64, floor: f64) -> MassEstimate {
        let p = Matrix3::from_diagonal(&Vector3::new(sigma * sigma, THRUST_SIGMA * THRUST_SIGMA, ISP_SIGMA * ISP_SIGMA));
        MassEstimate { mass, scale: 1.0, flow: 1.0, p, floor }
    }

    /// The mass estimate's 1σ [kg].
    pub fn sigma(&self) -> f64 {
        self.p[(0, 0)].max(0.0).sqrt()
    }

    /// The prediction over dt seconds at the commanded thrust [N] and onboard Isp [s]:
    /// m ← m + k s ṁ dt, F = ∂(m, s, k)⁺/∂(m, s, k) = [[1, k ṁ dt, s ṁ dt], [0, 1, 0], [0, 0, 1]].
    pub fn burn(&mut self, thrust_cmd: f64, isp: f64, dt: f64) {
        if !(thrust_cmd > 0.0 && dt > 0.0 && isp > 0.0) {
            return;
        }
        let nominal = mass_flow(thrust_cmd, isp) * dt; // < 0
        self.mass = (self.mass + self.flow * self.scale * nominal).max(self.floor);
        let f = Matrix3::new(1.0, self.flow * nominal, self.scale * nominal, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        self.p = f * self.p * f.transpose();
    }

    /// A sample of the sensed axial specific force `f_axial` [m/s²] at the commanded thrust
    /// `thrust` [N] with the modelled aerodynamic axial force `aero_axial` [N]: the Kalman update
    /// where the engine burns and the air's share is small, gated as the navigation's scalar
    /// updates (χ² 99.9 %, `filter::GATE_CHI2_1DOF`: beyond it is a transient the model does not
    /// know, the stage still on the pad, a throttle step's lag). Whether it was taken.
    pub fn correct(&mut self, thrust: f64, aero_axial: f64, f_axial: f64, dt: f64) -> bool {
        let share = if aero_axial >= 0.0 { AERO_SHARE_MAX } else { NOSE_FIRST_AERO_SHARE_MAX };
        if !(thrust > 0.0 && f_axial >= MIN_F && aero_axial.abs() <= share * thrust && f_axial.is_finite() && dt > 0.0) {
            return false;
        }
        // The force balance m f = s T + A_x, linear in the states given the measured f (so a
        // tonne's error is taken back in one sample, not a linearisation's residual left with a
        // collapsed covariance): h(x) = m f − s T − A_x = 0, H = [f, −T, 0], the measurement's
        // error m σ_f.
        let (m, s) = (self.mass, self.scale);
        let y = s * thrust + aero_axial - m * f_axial;
        let h = Vector3::new(f_axial, -thrust, 0.0);
        let ph = self.p * h;
        let hph = h.dot(&ph);
        let r_sample = m * m * (ACCEL_SIGMA.powi(2) + (AERO_SIGMA * aero_axial / m).powi(2));
        // the gate on the sample's own error; the update with it spread over its correlation time
        if y * y > GATE_CHI2_1DOF * (hph + r_sample) {
            return false;
        }
        let innovation_var = hph + r_sample * (SAMPLE_CORRELATION_S / dt).max(1.0);
        let k = ph / innovation_var;
        self.mass = (m + k[0] * y).max(self.floor);
        self.scale = (s + k[1] * y).clamp(FACTOR_MIN, FACTOR_MAX);
        self.flow = (self.flow + k[2] * y).clamp(FACTOR_MIN, FACTOR_MAX);
        self.p -= k * ph.transpose();
        self.p = 0.5 * (self.p + self.p.transpose());
        true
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
        let mut m = MassEstimate::start(20_000.0, 0.0, 2_750.0);
        for _ in 0..3000 {
            m.burn(600e3, 280.0, 0.01);
        }
        assert!((20_000.0 - m.mass - 6_555.3).abs() < 0.1, "{}", m.mass);
        m.burn(1e9, 280.0, 1.0);
        assert_eq!(m.mass, 2_750.0);
    }

    /// An Isp 1.2 % high (2.5σ, rtls_full run 74's 285.46 s), the thrust 0.2 % high: the ascent
    /// flown nose first without mass samples past its first seconds (the air's share over 0.1 %),
    /// the flow integration at the onboard 282 s a tonne light at MECO; the boostback's samples
    /// (base first, no air) take the mass back within 0.5 % and learn the flow factor. Modelled
    /// as noise, the Isp error left the filter sure within 132 kg and the samples gated out.
    #[test]
    fn an_isp_error_is_learnt_in_the_boostback_after_an_ascent_without_samples() {
        let (s_true, isp_true, isp) = (1.0024, 285.46, 282.0);
        let mut truth = 138_000.0;
        let mut m = MassEstimate::start(truth, 165.0, 2_750.0);
        let fly = |m: &mut MassEstimate, truth: &mut f64, thrust: f64, steps: usize, sampled: bool| {
            for _ in 0..steps {
                let f = s_true * thrust / *truth;
                m.burn(thrust, isp, 0.01);
                if sampled {
                    m.correct(thrust, 0.0, f, 0.01);
                }
                *truth += mass_flow(s_true * thrust, isp_true) * 0.01;
            }
        };
        fly(&mut m, &mut truth, 2.2e6, 300, true); // the first 3 s: the thrust scale
        fly(&mut m, &mut truth, 2.2e6, 10_700, false); // the ascent to MECO
        let at_meco = m.mass - truth;
        assert!(at_meco < -900.0, "the flow integration is {at_meco} kg off at MECO");
        assert!(at_meco.abs() < 3.0 * m.sigma(), "the filter knows it: within its 3σ of {} kg", 3.0 * m.sigma());
        m.release(43_000.0);
        truth -= 43_000.0;
        fly(&mut m, &mut truth, 600e3, 1_000, true); // 10 s of boostback
        assert!((m.mass - truth).abs() < 0.005 * truth, "{} against {truth}", m.mass);
        assert!((m.flow - isp / isp_true).abs() < 0.004, "flow factor {} against {}", m.flow, isp / isp_true);
    }

    /// An engine 1.5 % stronger than commanded and an Isp 0.5 % low, flown as an ascent: a known
    /// stage at lift-off (σ 165 kg of 138 t) and 80 s at 2 MN. The flow integration alone would be
    /// 2 % of the 57 t burnt off (over a tonne); the filter learns the thrust scale and keeps the
    /// mass within 0.3 % (the truth's own flow from the true thrust and Isp); the stage still on
    /// the pad (the ground carrying it: f = g) is refused.
    #[test]
    fn the_thrust_scale_is_learnt_and_the_mass_follows_the_truth() {
        let (s_true, isp_true, isp) = (1.015, 282.0 * 0.995, 282.0);
        let mut truth = 138_000.0;
        let mut m = MassEstimate::start(truth, 165.0, 2_750.0);
        assert!(!m.correct(2.0e6, 0.0, 9.80665, 0.01));
        for _ in 0..8000 {
            let thrust = 2.0e6;
            let f = s_true * thrust / truth;
            m.burn(thrust, isp, 0.01);
            m.correct(thrust, 0.0, f, 0.01);
            truth += mass_flow(s_true * thrust, isp_true) * 0.01;
        }
        assert!((m.scale - s_true).abs() < 0.003, "{m:?}");
        assert!((m.mass - truth).abs() < 0.003 * truth, "{} against {truth}", m.mass);
        // no sample with the air beyond 2 % of the thrust (0.1 % on the nose), or an idling engine
        assert!(!m.correct(300e3, 10e3, 60.0, 0.01) && !m.correct(300e3, -1e3, 60.0, 0.01) && !m.correct(3e3, 0.0, 0.6, 0.01));
    }
}
