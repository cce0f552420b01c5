//! Drag scale from the sensed specific force (issue #12, spec/descendo.md §16, "unmodelled-
//! acceleration estimate"): the onboard drag model (crate::onboard, nominal CA and US76 density)
//! can be 30 % off the vehicle it flies (axial-force and density dispersions of spec/plant.md §11
//! together), and a plan built on it lands early and fast or late and far. An accelerometer
//! senses the specific force f = (thrust + aerodynamic force)/m; less the thrust acceleration
//! along the body axis, its component against the air-relative velocity is the drag the vehicle
//! meets. Its ratio to the modelled drag, low-passed, scales the onboard drag model
//! (`descendo::guidance::Settings::drag_scale`). Only where the modelled drag is large and the
//! thrust small against it (the coast and the aerodynamic braking); during the burns the scale is
//! held. No plant truth: the plant's `rp.f*` outputs, the attitude and the navigated state.

use crate::air_data::{AirData, flow_direction_rp};
use crate::descendo::socp::norm;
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
    let axis = flow_direction_rp(&AirData { alpha: 0.0, beta: 0.0, ..*air }, c_lr);
    let aero: [f64; 3] = std::array::from_fn(|i| f_rp[i] - thrust_acc * axis[i]);
    let drag = -(0..3).map(|i| aero[i] * v_air[i]).sum::<f64>() / speed;
    Some((drag / model_drag).clamp(SCALE_MIN, SCALE_MAX))
}

/// The modelled drag deceleration [m/s²] at height `altitude` for the air-relative speed and the
/// mass (crate::onboard, scale 1).
pub fn model_drag(altitude: f64, air_speed: f64, mass: f64) -> f64 {
    onboard::drag_constant(altitude, air_speed, mass) * air_speed * air_speed
}

/// The low-passed drag scale (1 until the first sample).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DragScale {
    pub scale: f64,
    pub initialised: bool,
}

impl Default for DragScale {
    fn default() -> Self {
        DragScale { scale: 1.0, initialised: false }
    }
}

impl DragScale {
    /// Take one sample over a step of `h` seconds (none holds the estimate). The filter starts
    /// from the model's own 1, its prior: a first sample taken as the estimate carries the gust
    /// of its instant (seen: 1.40 where the filtered value settled at 1.19).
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
        (AirData { mach: 0.9, alpha: PI, beta: 0.0, roll: PI, pitch: PI / 2.0, yaw: 0.0 }, [0.0, 0.0, -300.0])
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
    fn the_filter_follows_a_step_with_its_time_constant() {
        let mut d = DragScale::default();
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
