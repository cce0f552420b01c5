//! Incidence protection: the guidance's reference limited to an incidence whose aerodynamic trim
//! the actuators can hold with margin (an "alpha limiter", as a fly-by-wire aircraft has).
//!
//! Base first the stage is statically unstable (its body's CP between the leading base and the
//! CG): every degree of incidence the guidance asks for, to steer with the body's lift, is a
//! moment the actuators hold for as long as the tilt lasts. At idle thrust (the recovery burn's
//! 3 kN coasts) the TVC gives nothing and the fins, at a few kPa, hold a dispersed stage (fin slope
//! 0.6–0.7, C_N 1.2–1.5, the CP towards the base) only a few degrees off the flow. The guidance
//! does not know the fins: its plans tilt the body by up to 15° (`gui.steering_tilt_max`). Asked
//! for more than the fins can hold, the law saturates, the stage diverges towards broadside, and
//! the forces of a stage 30–70° off the flow are none the guidance models (seen: rtls_6dof_full
//! runs 15 and 97, 30–70° off their reference for a minute at 1.5–4 kPa and 3 kN, the plans'
//! drag and lift estimates thrown to their bounds, touchdowns 156 m and 241 m off the pad at
//! 448 s; drl_6dof_recovery run 25, fins at 13° of 20° holding the guidance's incidence at 15 kPa,
//! a reversal running them to their stops and the stage departing).
//!
//! The onboard model cannot tell: base first the stage's moment is the small difference of the
//! body's and the undeflected fins' (crate::onboard), and the dispersions move it by a factor of
//! five (run 97 at 13°: 6.5 kN m onboard, 35 kN m real). So the trim is measured: the moment the
//! law holds against the air, the onboard aerodynamic moment plus what the moment observer finds
//! it misses (|A + d|, in the allocation's units: a fin weaker than its nominal slope shows as a
//! larger moment asked of nominal fins), per unit dynamic pressure and sine of the incidence, the
//! stage's *trim stiffness* K [m³] ([`TrimStiffness`]), low-passed (faster up than down,
//! [`STIFFNESS_TAU_UP_S`], [`STIFFNESS_TAU_DOWN_S`]), wherever the stage flies base first at
//! least [`STIFFNESS_MIN_INCIDENCE`] off the air's axis in at least [`STIFFNESS_MIN_Q`].
//!
//! The law then tracks the guidance's reference turned back towards the air's axis as far as it
//! must for the trim there, K Q sin i, to take no more than [`TRIM_AUTHORITY_FRACTION`] of what
//! all actuators can give ([`crate::allocation::authority`], the TVC at the thrust delivered),
//! never below [`INCIDENCE_FLOOR`] (where the stiffness is still measured), in at least
//! [`STIFFNESS_MIN_Q`] and for a reference within [`REFERENCE_MAX_INCIDENCE`] of the air's axis
//! (further off it is a slew, or the air-relative velocity is no axis: the hover in a ground
//! wind, where a limit towards the air's "axis" would lay the stage down). The guidance's
//! reference stays the measure of the pointing error it is told; its plans see the lift the stage
//! really gets (the lateral-force estimate is measured at the real tilt) and re-plan with it.
//! Where the air is thin (the cold gas carries the moment) or the thrust high (the TVC does), the
//! limit lies beyond any incidence the guidance asks for and changes nothing; nose first (the
//! ascent, a thrusting vehicle on its TVC) it is not applied, and the flips (slews through the
//! air's axis by design) start the measurement afresh.

use super::{Measurements, air_direction};
use super::pointing::{rotate, rotation_between};
use crate::allocation::authority;
use nalgebra::{Matrix3, Vector3};

/// The share of the actuators' authority the aerodynamic trim of the reference may take [-].
/// Assumed: 0.5, the other half for the turns (the reference model's acceleration takes at most
/// half the authority as well, `MODEL_ACCELERATION_FRACTION`), the gusts of a Dryden level-3
/// turbulence, and the fins' travel at their 40°/s rate.
pub const TRIM_AUTHORITY_FRACTION: f64 = 0.5;

/// Least incidence from the air's axis at which the trim stiffness is sampled [rad]. Assumed: 2°,
/// where the trim of the weakest stage of the campaigns (≈ 1 kN m per degree at 3 kPa) is four
/// times the observer's noise (≈ 0.5 kN m, moment_observer::OBSERVER_TAU_S).
pub const STIFFNESS_MIN_INCIDENCE: f64 = 2.0 * std::f64::consts::PI / 180.0;

/// The limit never turns the reference closer to the air's axis than this [rad]. Assumed: 3°,
/// above [`STIFFNESS_MIN_INCIDENCE`], so a stage held at its limit keeps measuring its stiffness
/// (a stale, too high estimate cannot hold the reference where it is never corrected).
pub const INCIDENCE_FLOOR: f64 = 3.0 * std::f64::consts::PI / 180.0;

/// Least dynamic pressure at which the trim stiffness is sampled [Pa]. Assumed: 1 kPa, the
/// guidance's own threshold of an aerodynamic attitude (`incidence_min_q`); below it the cold gas
/// carries the stage and the trim is within the observer's noise.
pub const STIFFNESS_MIN_Q: f64 = 1e3;

/// The largest incidence of the guidance's reference from the air's axis the limit applies to
/// [rad]. Assumed: 45°, three times the recovery burn's steering tilt (15°): a reference further
/// off is no steering tilt but a slew or a stage whose air-relative velocity is no axis at all
/// (the hover in a ground wind, the air across the upright stage), left as it is.
pub const REFERENCE_MAX_INCIDENCE: f64 = 45.0 * std::f64::consts::PI / 180.0;

/// Time constants of the stiffness's low-pass [s], rising and falling. Assumed: 0.3 s up, three
/// times the observer's (its gust-by-gust noise averaged) and short against the 1–2 s a stage
/// flown past its fins' limit takes to depart; 3 s down, so the estimate does not fall while the
/// stage swings through the incidences where the trim per sin i drops (beyond 20°, the fins'
/// effectiveness going with cos α and the body's cross-flow), where a limit relaxing with it
/// would let the swing grow.
pub const STIFFNESS_TAU_UP_S: f64 = 0.3;
pub const STIFFNESS_TAU_DOWN_S: f64 = 3.0;

/// The incidence of the body from the air's axis [rad] and whether the stage flies base first
/// (the air arriving at the base: the body-frame air velocity of eq. 8 along −x).
pub fn incidence(m: &Measurements) -> (f64, bool) {
    let x = air_direction(m.flight.alpha, m.flight.beta).x;
    (x.abs().clamp(0.0, 1.0).acos(), x < 0.0)
}

/// The stage's measured trim stiffness (the controller's memory; 0 until the first sample).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrimStiffness {
    /// K [m³]: the aerodynamic moment held per unit Q and sin i.
    pub per_q: f64,
}

impl TrimStiffness {
    /// One step's sample, from the onboard aerodynamic moment at the measured attitude `aero_now`
    /// and the moment observer's estimate of what it misses `missed` [N m], over `h` [s]:
    /// |A + d| / (Q sin i) base first beyond STIFFNESS_MIN_INCIDENCE in STIFFNESS_MIN_Q, the
    /// first one taken as it is (the observer has been running: it is no cold start).
    pub fn update(&mut self, m: &Measurements, aero_now: [f64; 2], missed: [f64; 2], h: f64) {
        let (i, base_first) = incidence(m);
        if !base_first || !(i >= STIFFNESS_MIN_INCIDENCE) || !(m.flight.q >= STIFFNESS_MIN_Q) || !(h > 0.0) {
            return;
        }
        let per = m.flight.q * i.sin();
        let sample = (aero_now[0] + missed[0]).hypot(aero_now[1] + missed[1]) / per;
        if !sample.is_finite() {
            return;
        }
        if !(self.per_q > 0.0) {
            self.per_q = sample;
            return;
        }
        let tau = if sample > self.per_q { STIFFNESS_TAU_UP_S } else { STIFFNESS_TAU_DOWN_S };
        self.per_q += (1.0 - (-h / tau).exp()) * (sample - self.per_q);
    }

    /// A stiffness the law can use (and a state may carry): finite and not negative.
    pub fn is_valid(&self) -> bool {
        self.per_q.is_finite() && self.per_q >= 0.0
    }

    /// Forget the measurement (a flip: the stage's next flight condition is another).
    pub fn reset(&mut self) {
        self.per_q = 0.0;
    }

    /// The largest incidence [rad] whose trim K Q sin i takes TRIM_AUTHORITY_FRACTION of the
    /// authority at `m`, at least INCIDENCE_FLOOR; None where no incidence's does (no stiffness
    /// measured, no air, or the authority beyond the trim at any incidence).
    pub fn holdable_incidence(&self, m: &Measurements) -> Option<f64> {
        let trim_per_sin = self.per_q * m.flight.q;
        if !(trim_per_sin > 0.0) {
            return None;
        }
        let sin_max = TRIM_AUTHORITY_FRACTION * authority(&m.flight).total() / trim_per_sin;
        (sin_max < 1.0).then(|| sin_max.asin().max(INCIDENCE_FLOOR))
    }
}

/// The reference axis (LP, unit) the law tracks: the guidance's `d_l` (LP), turned back towards
/// the air's axis (base first, the body against the air-relative velocity) to the incidence
/// `TrimStiffness::holdable_incidence`, in the plane of the two; `c` the measured C_BL. `d_l`
/// itself within that incidence, where there is none, below STIFFNESS_MIN_Q (the air no
/// aerodynamic matter, the guidance's own tilt limit off there too), or where the reference is
/// more than REFERENCE_MAX_INCIDENCE off the air's axis base first.
pub fn holdable_reference(m: &Measurements, c: &Matrix3<f64>, d_l: &Vector3<f64>, stiffness: &TrimStiffness) -> Vector3<f64> {
    if !(m.flight.q >= STIFFNESS_MIN_Q) {
        return *d_l;
    }
    let Some(i_max) = stiffness.holdable_incidence(m) else { return *d_l };
    // the body axis base first: against the air velocity (eq. 8's direction, in LP)
    let axis = -(c.transpose() * air_direction(m.flight.alpha, m.flight.beta));
    let turn = rotation_between(&axis, d_l);
    let i_ref = turn.norm();
    if !(i_ref > i_max) || i_ref > REFERENCE_MAX_INCIDENCE {
        return *d_l;
    }
    rotate(&axis, &(turn * (i_max / i_ref))).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::allocation::FlightCondition;
    use crate::attitude_control::aero_moment;
    use crate::attitude_control::pointing::{body_axis, c_bl};
    use std::f64::consts::PI;

    /// Base first, falling vertically (the air from below), the body at `pitch` (90°: along the
    /// flow, α = π): α and β from the air velocity (0, 0, −1) LP in body axes (eq. 8); the CP
    /// 0.3 m above the base, the CG at 4.5 m.
    fn falling_at(pitch: f64, q: f64, thrust: f64) -> Measurements {
        let v_b = c_bl(PI, pitch, 0.0) * Vector3::new(0.0, 0.0, -1.0);
        Measurements {
            roll: PI,
            pitch,
            yaw: 0.0,
            rates: Vector3::zeros(),
            flight: FlightCondition { q, thrust, x_cg: 4.5, alpha: v_b.z.atan2(v_b.x), beta: v_b.y.asin() },
            j_lateral: 5e4,
            x_cp: 0.3,
            attitude_age: 0.0,
        }
    }

    fn tilt(d: &Vector3<f64>) -> f64 {
        d.z.clamp(-1.0, 1.0).acos()
    }

    /// The stiffness is |A + d| / (Q sin i): the first sample as it is, then low-passed, slower
    /// down than up; nothing is sampled near the air's axis, in thin air, or nose first.
    #[test]
    fn the_trim_stiffness_is_the_moment_held_per_q_and_sine_of_incidence() {
        let m = falling_at(85f64.to_radians(), 3e3, 3e3);
        let (i, base_first) = incidence(&m);
        assert!((i - 5f64.to_radians()).abs() < 1e-9 && base_first);
        let a = aero_moment(&m);
        let onboard = a[0].hypot(a[1]) / (3e3 * i.sin());
        let times = |f: f64| [(f - 1.0) * a[0], (f - 1.0) * a[1]];
        let mut k = TrimStiffness::default();
        // the observer finds three times the onboard moment missing: the real trim is 4 |A|
        k.update(&m, a, times(4.0), 0.01);
        assert!((k.per_q - 4.0 * onboard).abs() < 1e-9 * onboard);
        for _ in 0..100 {
            k.update(&m, a, times(2.0), 0.01);
        }
        let down = 4.0 * onboard + (2.0 - 4.0) * onboard * (1.0 - (-1.0 / STIFFNESS_TAU_DOWN_S).exp());
        assert!((k.per_q - down).abs() < 1e-9 * onboard, "{} against {down}", k.per_q);
        for _ in 0..100 {
            k.update(&m, a, times(8.0), 0.01);
        }
        let up = down + (8.0 * onboard - down) * (1.0 - (-1.0 / STIFFNESS_TAU_UP_S).exp());
        assert!((k.per_q - up).abs() < 1e-9 * onboard, "{} against {up}", k.per_q);
        for m in [falling_at(89f64.to_radians(), 3e3, 3e3), falling_at(85f64.to_radians(), 500.0, 3e3), falling_at(-85f64.to_radians(), 3e3, 3e3)] {
            let mut k = TrimStiffness::default();
            k.update(&m, a, a, 0.01);
            assert_eq!(k.per_q, 0.0, "{:?}", incidence(&m));
        }
        k.reset();
        assert_eq!(k, TrimStiffness::default());
    }

    /// At idle thrust at 3 kPa, a stage whose trim stiffness is four times the onboard model's
    /// cannot hold the guidance's 15°: the reference is turned back, in its own plane, to the
    /// incidence whose trim K Q sin i is half the authority. The onboard stage itself holds it,
    /// as does the stage with the TVC at 300 kN; without air nothing changes.
    #[test]
    fn a_tilt_the_fins_cannot_hold_is_turned_back_to_the_one_they_can() {
        let m = falling_at(85f64.to_radians(), 3e3, 3e3);
        let c = c_bl(m.roll, m.pitch, m.yaw);
        let total = authority(&m.flight).total();
        let a = aero_moment(&m);
        let onboard = a[0].hypot(a[1]) / (3e3 * 5f64.to_radians().sin());
        let weak = TrimStiffness { per_q: 4.0 * onboard };
        let d = body_axis(75f64.to_radians(), 0.3);
        let held = holdable_reference(&m, &c, &d, &weak);
        let i = tilt(&held);
        assert!((weak.per_q * 3e3 * i.sin() - TRIM_AUTHORITY_FRACTION * total).abs() < 1e-9 * total, "{}°", i.to_degrees());
        assert!(i > INCIDENCE_FLOOR && i < 15f64.to_radians(), "{}", i.to_degrees());
        assert!((held.y.atan2(held.x) - 0.3).abs() < 1e-9, "{held}");
        assert_eq!(holdable_reference(&m, &c, &d, &TrimStiffness { per_q: onboard }), d);
        assert_eq!(holdable_reference(&m, &c, &d, &TrimStiffness::default()), d);
        let m = falling_at(85f64.to_radians(), 3e3, 300e3);
        assert_eq!(holdable_reference(&m, &c, &d, &weak), d);
        let m = falling_at(85f64.to_radians(), 0.0, 3e3);
        assert_eq!(holdable_reference(&m, &c, &d, &weak), d);
        // thin air (under 1 kPa), or a reference more than 45° off the air's axis (the air across
        // a hovering stage): unchanged
        let m = falling_at(85f64.to_radians(), 900.0, 3e3);
        assert_eq!(holdable_reference(&m, &c, &d, &TrimStiffness { per_q: 100.0 * onboard }), d);
        let m = falling_at(85f64.to_radians(), 3e3, 3e3);
        let across = body_axis(40f64.to_radians(), 0.3);
        assert_eq!(holdable_reference(&m, &c, &across, &weak), across);
        // a stiffness that would leave under the floor: the floor
        let m = falling_at(85f64.to_radians(), 3e3, 3e3);
        let i = tilt(&holdable_reference(&m, &c, &d, &TrimStiffness { per_q: 100.0 * onboard }));
        assert!((i - INCIDENCE_FLOOR).abs() < 1e-9, "{}", i.to_degrees());
    }
}
