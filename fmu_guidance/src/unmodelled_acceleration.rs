//! The unmodelled-acceleration estimate of spec/descendo.md §16 ("a disturbance observer; it needs
//! no plant truth"), for the terminal law in closed attitude: the sensed specific force less what
//! the onboard model explains of it, the thrust acceleration along the measured body axis and the
//! modelled aerodynamic acceleration, low-passed.
//!
//! Why closed attitude needs it: the terminal law's horizontal loops have no integral action, so
//! a steady acceleration δ the model leaves out (the cross-flow force of an upright stage in the
//! wind, which the onboard drag model, axial, underestimates; the nozzle's trim deflection against
//! an aerodynamic moment or a CG offset, which tilts the thrust off the body axis) holds the stage
//! off the pad by δ τ_p / K_v. With perfect attitude's gains (τ_p = 1.5 s, K_v = 2/s) that is
//! 0.75 s² · δ, a few decimetres; with the gains slowed for a closed attitude loop (τ_p = 5.1 s,
//! K_v = 0.59/s, `descendo::terminal::terminal_horizontal_gains`) it is 8.7 s² · δ, and the
//! closed-attitude RTLS campaign landed 1.5–7 m off at rest over the ground. The thrust along the
//! *measured* axis is taken out, so the attitude loop's own tracking lag is not part of δ (the
//! loops handle it); the nozzle's deflection is, as the guidance does not see it.

use crate::vec3::norm;

/// Time constant of the low-pass [s]. Assumed: 2 s, the wind filter's (`air_data`), a few
/// guidance periods as spec/descendo.md §16 asks, and slower than the attitude loop (≈ 0.4 s)
/// whose transients (the nozzle's swing while the body turns) the sample also carries.
pub const FILTER_TAU_S: f64 = 2.0;
/// Largest horizontal estimate [m/s²]. Assumed: 2 m/s², over the 1.2 m/s² of a 15 m/s wind's
/// cross-flow force on the hovering stage (C_N ≈ 1.2 broadside, S_ref 7.07 m², 3.9 t), far below
/// the terminal law's 20° tilt (3.6 m/s²): a wrong sample cannot take the law's authority.
pub const MAX_HORIZONTAL_M_S2: f64 = 2.0;

/// One sample [m/s², RP]: the sensed specific force `f_rp` less the thrust acceleration of the
/// thrust flown `thrust` [N] at the mass `mass` [kg] along the measured body axis `axis_rp` (unit,
/// RP) and the modelled aerodynamic acceleration `model_rp`. None for a non-finite input.
pub fn unmodelled_sample(f_rp: &[f64; 3], thrust: f64, mass: f64, axis_rp: &[f64; 3], model_rp: &[f64; 3]) -> Option<[f64; 3]> {
    let a = thrust / mass;
    let s: [f64; 3] = std::array::from_fn(|i| f_rp[i] - a * axis_rp[i] - model_rp[i]);
    (mass > 0.0 && s.iter().all(|x| x.is_finite())).then_some(s)
}

/// The low-passed estimate (zero, the model's own prior, until the first sample).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UnmodelledAcceleration {
    pub accel: [f64; 3],
    pub initialised: bool,
}

impl UnmodelledAcceleration {
    /// Take one sample over a step of `h` seconds (none holds the estimate); the horizontal part
    /// bounded by MAX_HORIZONTAL_M_S2.
    pub fn update(&mut self, sample: Option<[f64; 3]>, h: f64) {
        let Some(s) = sample else { return };
        self.initialised = true;
        let k = 1.0 - (-h.max(0.0) / FILTER_TAU_S).exp();
        for i in 0..3 {
            self.accel[i] += k * (s[i] - self.accel[i]);
        }
        let side = norm(&[self.accel[0], self.accel[1], 0.0]);
        if side > MAX_HORIZONTAL_M_S2 {
            self.accel[0] *= MAX_HORIZONTAL_M_S2 / side;
            self.accel[1] *= MAX_HORIZONTAL_M_S2 / side;
        }
    }

    /// Whether a restored estimate is one this filter can hold.
    pub fn is_valid(&self) -> bool {
        self.accel.iter().all(|x| x.is_finite()) && norm(&[self.accel[0], self.accel[1], 0.0]) <= MAX_HORIZONTAL_M_S2 * (1.0 + 1e-12)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hovering upright (axis up) at 34 kN and 3 900 kg with a 0.3 m/s² push along x the model
    /// does not know: the sample is that push; the filter reaches 1 − e⁻¹ of it in one time
    /// constant and all of it in ten; a model that explains everything leaves zero.
    #[test]
    fn the_sample_is_what_the_model_leaves_out_and_the_filter_settles_on_it() {
        let (thrust, mass) = (34e3, 3_900.0);
        let up = [0.0, 0.0, 1.0];
        let model = [0.05, 0.0, 0.0];
        let f = [0.35, 0.0, thrust / mass];
        let s = unmodelled_sample(&f, thrust, mass, &up, &model).unwrap();
        assert!((s[0] - 0.3).abs() < 1e-12 && s[1].abs() < 1e-12 && s[2].abs() < 1e-9, "{s:?}");
        let mut e = UnmodelledAcceleration::default();
        let h = 0.01;
        for _ in 0..(FILTER_TAU_S / h).round() as usize {
            e.update(Some(s), h);
        }
        assert!((e.accel[0] - 0.3 * (1.0 - (-1.0f64).exp())).abs() < 1e-9, "{:?}", e.accel);
        for _ in 0..(9.0 * FILTER_TAU_S / h).round() as usize {
            e.update(Some(s), h);
        }
        assert!((e.accel[0] - 0.3).abs() < 0.3 * 1e-4, "{:?}", e.accel);
        let exact = unmodelled_sample(&[0.05, 0.0, thrust / mass], thrust, mass, &up, &model).unwrap();
        assert!(exact.iter().all(|x| x.abs() < 1e-12), "{exact:?}");
        // a tilted axis: the thrust's horizontal part is explained, not a disturbance
        let t = 3f64.to_radians();
        let axis = [t.sin(), 0.0, t.cos()];
        let tilted = unmodelled_sample(&[thrust / mass * t.sin(), 0.0, thrust / mass * t.cos()], thrust, mass, &axis, &[0.0; 3]).unwrap();
        assert!(tilted.iter().all(|x| x.abs() < 1e-12), "{tilted:?}");
        assert_eq!(unmodelled_sample(&[f64::NAN, 0.0, 0.0], thrust, mass, &up, &model), None);
    }

    #[test]
    fn the_horizontal_estimate_is_bounded() {
        let mut e = UnmodelledAcceleration::default();
        for _ in 0..10_000 {
            e.update(Some([30.0, 40.0, 7.0]), 0.01);
        }
        assert!((e.accel[0].hypot(e.accel[1]) - MAX_HORIZONTAL_M_S2).abs() < 1e-9 && (e.accel[0] / e.accel[1] - 0.75).abs() < 1e-9, "{:?}", e.accel);
        assert!((e.accel[2] - 7.0).abs() < 1e-6 && e.is_valid());
        assert!(!UnmodelledAcceleration { accel: [3.0, 0.0, 0.0], initialised: true }.is_valid());
    }
}
