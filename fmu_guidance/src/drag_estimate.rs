//! Drag scale from the sensed specific force (issue #12, spec/descendo.md §16, "unmodelled-
//! acceleration estimate"): the onboard drag model (crate::onboard, nominal CA and US76 density)
//! can be 30 % off the vehicle it flies (axial-force and density dispersions of spec/plant.md §11
//! together), and a plan built on it lands early and fast or late and far. An accelerometer
//! senses the specific force f = (thrust + aerodynamic force)/m; less the thrust acceleration
//! along the body axis, its component against the air-relative velocity is the drag the vehicle
//! meets. Its ratio to the modelled drag, low-passed, scales the onboard drag model
//! (`descendo::model::OnboardModel::drag_scale`). Only where the modelled drag is large and the
//! thrust small against it (the coast and the aerodynamic braking); during the burns the scale is
//! held. No plant truth: the plant's `rp.f*` outputs, the attitude and the navigated state.

use crate::air_data::{AirData, flow_direction_rp};
use crate::vec3::norm;
use crate::onboard;

/// Least modelled drag deceleration a sample needs [m/s²]. Assumed: 3 m/s², where the flat
/// gravity of the onboard model (≈ 0.1 m/s² from the real one with the Earth's rotation) and the
/// idle thrust's 1 % error stay under 4 % of the signal.
pub const MIN_DRAG_M_S2: f64 = 3.0;
/// Largest thrust acceleration, as a fraction of the modelled drag, a sample may carry [-].
/// Assumed: 0.25, so a 1 % thrust-magnitude error is ≤ 0.25 % of the drag.
pub const MAX_THRUST_FRACTION: f64 = 0.25;
/// Time constant of the low-pass [s]. Assumed: 3 s, longer than the 2 s wind filter (the scale is
/// measured against the wind-corrected model) and short against the ≈ 60 s of aerodynamic
/// braking from h_s.
pub const FILTER_TAU_S: f64 = 3.0;
/// Bounds of the estimate [-]. Assumed: 0.5–2, beyond any CA × density combination of the
/// campaign table (3σ of each gives 0.6–1.5), so a bad sample cannot throw the model far.
pub const SCALE_MIN: f64 = 0.5;
pub const SCALE_MAX: f64 = 2.0;

/// The body axis (RP, from the attitude in `air`, `c_lr` RP → LP) and the aerodynamic part of the
/// sensed specific force `f_rp`: less the thrust acceleration `thrust_acc` along that axis.
fn aerodynamic_specific_force(f_rp: &[f64; 3], thrust_acc: f64, air: &AirData, c_lr: &[[f64; 3]; 3]) -> ([f64; 3], [f64; 3]) {
    let axis = flow_direction_rp(&AirData { alpha: 0.0, beta: 0.0, ..*air }, c_lr);
    (axis, std::array::from_fn(|i| f_rp[i] - thrust_acc * axis[i]))
}

/// One drag-scale sample: the sensed specific force `f_rp` [m/s², RP] less the commanded thrust
/// acceleration along the body axis (from the attitude in `air`, `c_lr` RP → LP), projected on
/// the air-relative velocity's opposite, over the modelled drag deceleration `model_drag` [m/s²]
/// along the same direction (`v_air` [m/s, RP]). None where the sample carries too little drag or
/// too much thrust.
pub fn drag_scale_sample(f_rp: &[f64; 3], thrust_cmd: f64, mass: f64, air: &AirData, c_lr: &[[f64; 3]; 3], v_air: &[f64; 3], model_drag: f64) -> Option<f64> {
    let speed = norm(v_air);
    let thrust_acc = thrust_cmd / mass;
    if !(model_drag >= MIN_DRAG_M_S2) || !(thrust_acc <= MAX_THRUST_FRACTION * model_drag) || !(speed > 1.0) || !f_rp.iter().all(|x| x.is_finite()) {
        return None;
    }
    let (_, aero) = aerodynamic_specific_force(f_rp, thrust_acc, air, c_lr);
    let drag = -(0..3).map(|i| aero[i] * v_air[i]).sum::<f64>() / speed;
    Some((drag / model_drag).clamp(SCALE_MIN, SCALE_MAX))
}

/// Least modelled lateral (across-flow) acceleration a lateral-scale sample needs [m/s²].
/// Assumed: 1 m/s², a 5° tilt at 6 kPa, where the thrust's 0.1° misalignment (0.1 m/s² at full
/// thrust) stays a tenth of the signal.
pub const MIN_LATERAL_M_S2: f64 = 1.0;
/// Least tilt of the body from retrograde for a lateral sample [rad] (1°): below it the tilt's
/// direction is the air data's noise.
pub const MIN_TILT: f64 = 1.0 * std::f64::consts::PI / 180.0;
/// Bounds of the lateral-force scale [-]. Assumed: 0.3–2, beyond the campaign's normal-force
/// dispersion (CN 15 % 1σ) and the mismatch case (CN 0.5).
pub const LATERAL_SCALE_MIN: f64 = 0.3;
pub const LATERAL_SCALE_MAX: f64 = 2.0;

/// One lateral-force-scale sample: the sensed specific force `f_rp` less the commanded thrust
/// acceleration along the body axis (as `drag_scale_sample`), its part across the air-relative
/// flow and against the body's tilt from retrograde, over the modelled lateral acceleration
/// `model_lateral(φ)` [m/s²] at the measured tilt φ (the body axis from the attitude in `air`
/// against −v̂_air). None where the body is hardly tilted, the model gives too little lateral
/// force, or the thrust's own lateral part exceeds it.
pub fn lateral_scale_sample(f_rp: &[f64; 3], thrust_cmd: f64, mass: f64, air: &AirData, c_lr: &[[f64; 3]; 3], v_air: &[f64; 3], model_lateral: impl Fn(f64) -> f64) -> Option<f64> {
    let speed = norm(v_air);
    if !(speed > 1.0) || !(mass > 0.0) || !f_rp.iter().all(|x| x.is_finite()) {
        return None;
    }
    let thrust_acc = thrust_cmd / mass;
    let (axis, aero) = aerodynamic_specific_force(f_rp, thrust_acc, air, c_lr);
    let u = [-v_air[0] / speed, -v_air[1] / speed, -v_air[2] / speed];
    let d = axis[0] * u[0] + axis[1] * u[1] + axis[2] * u[2];
    let tilt = [axis[0] - d * u[0], axis[1] - d * u[1], axis[2] - d * u[2]];
    let tn = norm(&tilt);
    let phi = d.clamp(-1.0, 1.0).acos();
    if !(tn >= MIN_TILT.sin()) || !(d > 0.0) {
        return None;
    }
    let model = model_lateral(phi);
    if !(model >= MIN_LATERAL_M_S2) || !(thrust_acc * tn <= model) {
        return None;
    }
    let against_tilt = -(0..3).map(|i| aero[i] * tilt[i]).sum::<f64>() / tn;
    Some((against_tilt / model).clamp(LATERAL_SCALE_MIN, LATERAL_SCALE_MAX))
}

/// The modelled drag deceleration [m/s²] at height `altitude` for the air-relative speed and the
/// mass (crate::onboard, scale 1).
pub fn model_drag(altitude: f64, air_speed: f64, mass: f64) -> f64 {
    onboard::drag_constant(altitude, air_speed, mass) * air_speed * air_speed
}

/// A low-passed scale on an onboard aerodynamic model, the drag's or the lateral force's (1 until
/// the first sample).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroScale {
    pub scale: f64,
    pub initialised: bool,
}

impl Default for AeroScale {
    fn default() -> Self {
        AeroScale { scale: 1.0, initialised: false }
    }
}

impl AeroScale {
    /// Take one sample over a step of `h` seconds (none holds the estimate). The filter starts
    /// from the model's own 1, its prior: a first sample taken as the estimate carries the gust
    /// of its instant.
    pub fn update(&mut self, sample: Option<f64>, h: f64) {
        let Some(k) = sample else { return };
        self.initialised = true;
        let a = 1.0 - (-h / FILTER_TAU_S).exp();
        self.scale += a * (k - self.scale);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

    /// Base first, falling vertically at 300 m/s: body axis up (pitch 90°), air from below.
    fn falling() -> (AirData, [f64; 3]) {
        (AirData { mach: 0.9, alpha: PI, beta: 0.0, roll: PI, pitch: PI / 2.0, yaw: 0.0, angle_sigma: 0.0 }, [0.0, 0.0, -300.0])
    }

    #[test]
    fn a_sample_is_the_sensed_drag_over_the_modelled_one() {
        let (air, v) = falling();
        // 12 m/s² of drag sensed (upwards) where the model gives 10: scale 1.2
        assert!((drag_scale_sample(&[0.0, 0.0, 12.0], 0.0, 5000.0, &air, &IDENTITY, &v, 10.0).unwrap() - 1.2).abs() < 1e-12);
        // with 1 m/s² of idle thrust along the (upward) body axis: the same drag
        assert!((drag_scale_sample(&[0.0, 0.0, 13.0], 5000.0, 5000.0, &air, &IDENTITY, &v, 10.0).unwrap() - 1.2).abs() < 1e-12);
        // a lateral (normal) force does not count as drag
        assert!((drag_scale_sample(&[4.0, 0.0, 12.0], 0.0, 5000.0, &air, &IDENTITY, &v, 10.0).unwrap() - 1.2).abs() < 1e-12);
        // too little drag, too much thrust: no sample
        assert_eq!(drag_scale_sample(&[0.0, 0.0, 2.0], 0.0, 5000.0, &air, &IDENTITY, &v, 2.0), None);
        assert_eq!(drag_scale_sample(&[0.0, 0.0, 40.0], 150e3, 5000.0, &air, &IDENTITY, &v, 10.0), None);
        // clamped
        assert_eq!(drag_scale_sample(&[0.0, 0.0, 50.0], 0.0, 5000.0, &air, &IDENTITY, &v, 10.0), Some(SCALE_MAX));
    }

    #[test]
    fn a_lateral_sample_is_the_sensed_force_across_the_flow_over_the_modelled_one() {
        // falling vertically at 100 m/s, the body tilted 10° from retrograde (vertical) towards +x:
        // pitch 80°, the nose leaning towards +x
        let phi = 10f64.to_radians();
        let air = AirData { mach: 0.3, alpha: PI, beta: 0.0, roll: PI, pitch: PI / 2.0 - phi, yaw: 0.0, angle_sigma: 0.0 };
        let v = [0.0, 0.0, -100.0];
        let model = |p: f64| 4.0 * p.sin() / phi.sin(); // 4 m/s² at the 10° tilt
        // 3 m/s² sensed towards −x (against the tilt), no thrust: 0.75 of the model
        let k = lateral_scale_sample(&[-3.0, 0.0, 9.0], 0.0, 5000.0, &air, &IDENTITY, &v, model).unwrap();
        assert!((k - 0.75).abs() < 1e-9, "{k}");
        // 1 m/s² of thrust along the tilted axis adds its own lateral part, which is not aerodynamic
        let t = 5000.0;
        let f = [-3.0 + phi.sin(), 0.0, 9.0 + phi.cos()];
        assert!((lateral_scale_sample(&f, t, 5000.0, &air, &IDENTITY, &v, model).unwrap() - 0.75).abs() < 1e-9);
        // upright (no tilt) or too little modelled force: no sample
        let upright = AirData { pitch: PI / 2.0, ..air };
        assert_eq!(lateral_scale_sample(&[-3.0, 0.0, 9.0], 0.0, 5000.0, &upright, &IDENTITY, &v, model), None);
        assert_eq!(lateral_scale_sample(&[-0.3, 0.0, 9.0], 0.0, 5000.0, &air, &IDENTITY, &v, |p: f64| 0.4 * p.sin() / phi.sin()), None);
    }

    #[test]
    fn the_filter_follows_a_step_with_its_time_constant() {
        let mut d = AeroScale::default();
        d.update(None, 0.01);
        assert_eq!(d.scale, 1.0);
        assert!(!d.initialised);
        for _ in 0..300 {
            d.update(Some(1.3), 0.01);
        }
        // after one time constant: 1 − e⁻¹ of the step
        assert!((d.scale - (1.0 + 0.3 * (1.0 - (-1.0f64).exp()))).abs() < 1e-3, "{}", d.scale);
    }
}
