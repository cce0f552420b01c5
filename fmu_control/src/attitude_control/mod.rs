//! Attitude control (the paper's Fig. 1 block): the moment about the body y and z axes that makes
//! the body axis follow the guidance's attitude reference.
//!
//! Per lateral axis the rigid body is J_N θ̈ = M (eq. 5's Euler equations with J = diag(J_A, J_N,
//! J_N); the gyroscopic term ω × Jω is negligible at the stage's roll rates). The law is a PID
//! on the pointing error e with
//! - **aerodynamic trim feed-forward**: the aerodynamic moment the onboard normal-force model
//!   ([`crate::onboard::normal_force_coefficient`], eq. 12, and the undeflected fins) predicts at
//!   the *reference* attitude (the measured air direction turned into the reference body frame,
//!   at the measured Q, x_CP and x_CG) is cancelled, so the actuators hold the trim the guidance
//!   asks for without waiting for the integral. The aerodynamic stiffness about that trim stays in
//!   the loop: cancelling the moment at the *measured* attitude instead would ask the rate-limited
//!   fins (40°/s) to follow every change of incidence against the stage's own stiffness, which at
//!   the DRL's 57 kPa is ≈ 50 s⁻² per J_N (seen: a limit cycle of 50°). Statically unstable in
//!   ascent (x_CP 11 m ahead of the CG at max Q, ≈ 2.3 s⁻²) the loop keeps its margins with the
//!   whole stiffness in it ([`design`]). Outside the linear range (the flips) the reference is no
//!   trim to hold and the feed-forward fades out;
//! - **gain scheduling** on the control authority: the bandwidth ω = √(a_max / e_lin), clamped to
//!   [ω_min, ω_max], where a_max is the angular acceleration all actuators together can give at
//!   this flight condition ([`crate::allocation::authority`]: thrust, dynamic pressure, x_CG,
//!   J_N) and e_lin the error at which the law reaches it: the loop stays linear up to e_lin and
//!   is as fast as the actuators allow; over an unstable aerodynamic stiffness at least the
//!   bandwidth that keeps the loop stable with margin ([`schedule`], [`tvc_stiffness_floor`]);
//! - **a reference model** ([`reference_model`]) between the guidance's reference and the law: a
//!   second-order filter at half the bandwidth, its acceleration within half the authority and
//!   its rate within `rate_max`, the reference's own rate fed in (no lag on a smooth programme);
//!   the law tracks it with its rate and acceleration fed forward;
//! - **rate-limited slews**: the rate asked on top of the reference rate is at most
//!   √(a_max |e|) (a braking curve at half the authority) and `rate_max`, so a large error (the
//!   flips) is closed at a rate the actuators can stop;
//! - **integral action with anti-windup**: conditional integration, only while |e| is within the
//!   integral band (0.2 e_lin) and the allocation gave the whole commanded moment, except that an
//!   error of the integral's opposite sign always unwinds it; the integral term is bounded by half
//!   the linear range;
//! - **delay compensation**: the master's Jacobi exchange applies a command computed from the
//!   attitude at t over [t + h, t + 2h]; the error is predicted 1.5 h ahead from the rates;
//! - **incidence protection** ([`trim_limit`]): base first the reference is turned back towards
//!   the air's axis to the incidence whose measured trim takes half the authority, so a stage
//!   whose fins cannot hold the guidance's steering tilt is not flown past them.
//!
//! [`design`] computes the bandwidths and the loop margins at the scheduling points.

pub mod design;
pub mod moment_observer;
pub mod pointing;
pub mod reference_model;
pub mod trim_limit;

use crate::allocation::actuators::fins_moment;
use crate::allocation::{Allocation, FlightCondition, allocate_from, authority};
use crate::onboard::{S_REF, normal_force_coefficient};
use nalgebra::Vector3;
use moment_observer::MomentObserver;
use pointing::{body_axis, c_bl, pointing_error, rotate, turn_rate};
use reference_model::{ModelLimits, ReferenceModel};
use trim_limit::{TrimStiffness, holdable_reference};

/// Largest closed-loop bandwidth ω_max [rad/s] (assumed: a decade below the TVC actuator's
/// 30 rad/s and a factor 20 below the 100 Hz control rate, so the delay costs ≈ 15° of phase).
pub const BANDWIDTH_MAX: f64 = 3.0;
/// Smallest bandwidth ω_min [rad/s] (assumed: the cold gas alone at J_N = 5×10⁴ kg m² gives
/// 0.05 rad/s², ≈ 0.75 rad/s at e_lin; below 0.3 rad/s a wind gust outruns the loop).
pub const BANDWIDTH_MIN: f64 = 0.3;
/// The bandwidth's floor over an unstable aerodynamic stiffness a: ω² ≥ 2 a [-] (assumed: the
/// loop's stiffness twice the air's, so a 50 % error in the onboard model leaves it stable).
pub const STIFFNESS_MARGIN: f64 = 2.0;
/// The bandwidth the stiffness floor may reach [rad/s] (assumed: 8 rad/s, a factor 4 below
/// the TVC actuator and still 12° of phase lost to the 15 ms delay).
pub const BANDWIDTH_CEILING: f64 = 8.0;
/// Damping ratio ζ [-] (assumed: 0.8, little overshoot with phase margin to spare).
pub const DAMPING: f64 = 0.8;
/// Linear range e_lin [rad] (assumed: 5°, the largest error the guidance's smooth references
/// produce outside the flips).
pub const LINEAR_RANGE: f64 = 5.0 * std::f64::consts::PI / 180.0;
/// Integral corner as a fraction of the bandwidth, ω_i = 0.2 ω [-] (assumed: the PID's zero a
/// factor five below the crossover costs ≈ 10° of phase margin).
pub const INTEGRAL_RATIO: f64 = 0.2;
/// The reference model's bandwidth as a fraction of the loop's, ω_m = 0.5 ω [-] (assumed: a
/// prefilter an octave below the loop it feeds).
pub const MODEL_BANDWIDTH_RATIO: f64 = 0.5;
/// The reference model's angular acceleration at most this fraction of what the actuators can
/// give, 0.5 [-] (assumed: the other half for the disturbances, the aerodynamic stiffness, and
/// the fins' and the nozzle's travel at their rate limits).
pub const MODEL_ACCELERATION_FRACTION: f64 = 0.5;
/// Beyond this pointing error from the guidance's reference the law tracks the reference
/// itself, not the model, 30° [rad] (assumed: above the 10–20° steps of DESCENDO's plans and the
/// terminal descent's tilt reversals, which the model smooths; below the flips' errors).
pub const MODEL_BYPASS_ERROR: f64 = 30.0 * std::f64::consts::PI / 180.0;
/// The integral acts while the error is within this fraction of the linear range, 0.2 (1°)
/// [-] (assumed: it is there for the steady moments, a TVC misalignment, the aerodynamic model's
/// error, not for the transients of a new reference, where it would wind up and overshoot).
pub const INTEGRAL_BAND: f64 = 0.2;
/// Largest slew rate added to the reference rate [rad/s] (assumed: 20°/s, above the guidance's
/// 15°/s flip).
pub const RATE_MAX: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// The law's tuning (the `ctl.*` parameters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    pub bandwidth_max: f64,
    pub bandwidth_min: f64,
    pub damping: f64,
    pub linear_range: f64,
    pub integral_ratio: f64,
    pub rate_max: f64,
    /// Factor on the aerodynamic trim feed-forward (1: full, 0: none).
    pub aero_compensation: f64,
    /// Predict the error 1.5 communication steps ahead.
    pub delay_compensation: bool,
    /// Cancel the moment the onboard model misses, measured by the [`moment_observer`].
    pub moment_observer: bool,
    /// Turn the reference back to the incidence the actuators can trim ([`trim_limit`]).
    pub incidence_protection: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            bandwidth_max: BANDWIDTH_MAX,
            bandwidth_min: BANDWIDTH_MIN,
            damping: DAMPING,
            linear_range: LINEAR_RANGE,
            integral_ratio: INTEGRAL_RATIO,
            rate_max: RATE_MAX,
            aero_compensation: 1.0,
            delay_compensation: true,
            moment_observer: true,
            incidence_protection: true,
        }
    }
}

/// The guidance's attitude reference (eq. 3 angles relative to LP) [rad].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    /// A slew the guidance commands as such (its flips, `phase` 2 and 4): tracked directly, not
    /// through the reference model.
    pub slew: bool,
}

/// What the controller measures (plant outputs of the same names).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurements {
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    /// Body rates (p, q, r) [rad/s].
    pub rates: Vector3<f64>,
    pub flight: FlightCondition,
    /// Lateral moment of inertia J_N [kg m²].
    pub j_lateral: f64,
    /// Centre of pressure from the stage base [m].
    pub x_cp: f64,
    /// How much older the attitude angles are than the rates [s]: 0 for the plant's outputs of
    /// one instant; a communication step for a navigation solution that another FMU computed at
    /// the previous point (the delay compensation predicts over it too).
    pub attitude_age: f64,
}

/// The air-relative velocity's direction in body axes at α, β (eq. 8): (cos β cos α, sin β,
/// cos β sin α).
pub fn air_direction(alpha: f64, beta: f64) -> Vector3<f64> {
    Vector3::new(beta.cos() * alpha.cos(), beta.sin(), beta.cos() * alpha.sin())
}

/// The air direction (α, β of eq. 8) seen from the reference attitude: the measured air velocity
/// direction in body axes, (cos β cos α, sin β, cos β sin α), turned by the inverse of the pointing
/// error rotation `e` (the minimal rotation from the body to the reference axis; the roll is kept).
pub fn air_angles_at(alpha: f64, beta: f64, e: &Vector3<f64>) -> (f64, f64) {
    let v = air_direction(alpha, beta);
    // passive: the vector's components in the frame turned by e
    let v = rotate(&v, &(-e));
    (v.z.atan2(v.x), v.y.clamp(-1.0, 1.0).asin())
}

/// The aerodynamic moment (M_y, M_z) [N m] at Q, α, β with the actuators neutral: the body's,
/// eq. (12) with the onboard normal force, plus the undeflected fins' at their incidence
/// (eqs. 18–22 at b = 0). The body's cross-flow direction ê_c is the body-frame air velocity's
/// (v̂_y, v̂_z) = (sin β, cos β sin α) normalised; the normal force −Q S CN ê_c acts at x_CP:
/// M = (x_CP − x_CG) i_B × F.
pub fn aero_moment(m: &Measurements) -> [f64; 2] {
    let (body, fins) = (body_aero_moment(m), undeflected_fins_moment(m));
    [body[0] + fins[0], body[1] + fins[1]]
}

/// The body's part of [`aero_moment`]: eq. (12) with the onboard normal force [N m].
pub fn body_aero_moment(m: &Measurements) -> [f64; 2] {
    let f = &m.flight;
    let (vy, vz) = (f.beta.sin(), f.beta.cos() * f.alpha.sin());
    let n = vy.hypot(vz);
    if !(f.q > 0.0) || n < 1e-12 {
        return [0.0; 2];
    }
    let alpha_eff = (f.alpha.cos() * f.beta.cos()).clamp(-1.0, 1.0).acos();
    let force = f.q * S_REF * normal_force_coefficient(alpha_eff);
    let arm = m.x_cp - f.x_cg;
    [arm * force * vz / n, -arm * force * vy / n]
}

/// The undeflected fins' part of [`aero_moment`]: eqs. (18)–(22) at b = 0 [N m].
pub fn undeflected_fins_moment(m: &Measurements) -> [f64; 2] {
    let f = &m.flight;
    if !(f.q > 0.0) {
        return [0.0; 2];
    }
    fins_moment([0.0; 2], f.q, f.alpha, f.beta, f.x_cg)
}

/// The share of the moment observer's estimate the law cancels: the fins' and the cold gas's
/// share of the authority, 1 − TVC / total [-]. Where the TVC carries the moment the thrust's
/// moment is known (thrust, lever arm, nozzle angle; a misalignment is the integral's) and the
/// nozzle's 30 rad/s lag, which the observer does not model, would cost the loop half its phase
/// margin at the observer's 10 rad/s (design: 51° → 25° in the landing burn); where the fins do,
/// their slope and the air they act against are the uncertain part. Smooth through the recovery
/// burn's ignition, when the TVC takes over from the fins.
pub fn observer_weight(f: &FlightCondition) -> f64 {
    let a = authority(f);
    let total = a.total();
    if total > 0.0 { 1.0 - a.tvc / total } else { 0.0 }
}

/// The scheduled gains at one flight condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Bandwidth ω [rad/s].
    pub omega: f64,
    /// Angular acceleration all actuators can give [rad/s²].
    pub a_max: f64,
}

/// The aerodynamic stiffness per J_N [1/s²] about the current attitude, the larger of the two
/// lateral axes (positive: statically unstable): the change of the onboard aerodynamic moment
/// ([`aero_moment`]) about body y (z) when the body turns by ±δ about y (z), by central differences.
/// Base first the stage body is unstable too (its CP 0.3–1.5 m above the leading base, the CG
/// at 4.5 m); the undeflected fins at the trailing top give back part of it.
pub fn aero_stiffness(m: &Measurements) -> f64 {
    let per_axis = stiffness_per_axis(m, aero_moment);
    per_axis[0].max(per_axis[1])
}

/// The stiffness per J_N [1/s²] about body y and z of a moment `moment` of the attitude (as
/// [`aero_stiffness`] for the whole aerodynamic moment), by central differences.
pub fn stiffness_per_axis(m: &Measurements, moment: impl Fn(&Measurements) -> [f64; 2]) -> [f64; 2] {
    let d = 1e-4;
    let mut out = [0.0; 2];
    for axis in [1, 2] {
        let turned = |sign: f64| {
            let mut e = Vector3::zeros();
            e[axis] = sign * d;
            let (alpha, beta) = air_angles_at(m.flight.alpha, m.flight.beta, &e);
            moment(&Measurements { flight: FlightCondition { alpha, beta, ..m.flight }, ..*m })[axis - 1]
        };
        out[axis - 1] = (turned(1.0) - turned(-1.0)) / (2.0 * d) / m.j_lateral.max(1.0);
    }
    out
}

/// The bandwidth floor [rad/s] where the TVC carries the moment (the ascent's max Q): the lower
/// gain margin of the floor ([`design::GAIN_MARGIN_FLOOR_DB`], a factor G) over the most unstable
/// vehicle within 3σ ([`design::dispersed_stiffness`]). By Routh's criterion the PID on
/// θ̈ = a θ + k u loses stability where k falls below (a + K_i/K_d)/K_p, K_p = ω²,
/// K_i/K_d = ω² ω_i/(2ζω) ([`design`]'s `the_lower_gain_margin_is_rouths_bound`), so a margin G
/// needs ω² ≥ G a / (1 − G ω_i/(2ζω)). The fins' loops keep [`STIFFNESS_MARGIN`] on the onboard
/// stiffness: the fin slope scales their gain and their stiffness together, and no bandwidth
/// buys them the margin (the design example's sweep). Where the settings leave (almost) no such
/// ω, 1 − G ω_i/(2ζω) ≤ 0.1 (an integral corner near the bandwidth, settable through
/// `ctl.integral_ratio` and `ctl.damping`; the defaults give 0.75), the bound runs away to over
/// ten times G a and the floor is [`STIFFNESS_MARGIN`]'s.
pub fn tvc_stiffness_floor(s: &Settings, m: &Measurements) -> f64 {
    let a = design::dispersed_stiffness(m, &design::THREE_SIGMA).max(0.0);
    let g = 10f64.powf(design::GAIN_MARGIN_FLOOR_DB / 20.0);
    let room = 1.0 - g * s.integral_ratio / (2.0 * s.damping);
    if room > 0.1 { (g * a / room).sqrt() } else { (STIFFNESS_MARGIN * a).sqrt() }
}

/// The bandwidth: ω = √(a_max / e_lin) clamped to [ω_min, ω_max], and at least
/// √(STIFFNESS_MARGIN · a_aero) where the air makes the stage statically unstable (a_aero > 0,
/// [`aero_stiffness`]), up to [`BANDWIDTH_CEILING`]: a PD loop on J θ̈ = J a θ + M needs ω² > a to
/// be stable at all. Where the TVC carries the moment, at least [`tvc_stiffness_floor`] (the 3σ
/// vehicle's) instead, up to ω_max.
pub fn schedule(s: &Settings, m: &Measurements) -> Gains {
    let a = authority(&m.flight);
    let a_max = a.total() / m.j_lateral.max(1.0);
    let by_authority = (a_max / s.linear_range).sqrt().clamp(s.bandwidth_min, s.bandwidth_max);
    let floor = if a.tvc > a.fins && a.tvc > a.rcs { tvc_stiffness_floor(s, m).min(s.bandwidth_max) } else { (STIFFNESS_MARGIN * aero_stiffness(m).max(0.0)).sqrt() };
    let omega = by_authority.max(floor.min(BANDWIDTH_CEILING));
    Gains { omega, a_max }
}

/// One step's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Output {
    pub allocation: Allocation,
    /// Pointing error (0, e_y, e_z) from the body to the guidance's reference axis, body axes
    /// [rad] (the law tracks the reference model; this is what the guidance sees).
    pub error: Vector3<f64>,
    /// Commanded moment (M_y, M_z) [N m].
    pub moment: [f64; 2],
    pub gains: Gains,
}

/// The controller's memory between steps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controller {
    /// Integral of the pointing error (body y, z) [rad s].
    pub integral: [f64; 2],
    /// The reference body axis (LP) of the previous step, for the reference rate.
    pub previous_reference: Option<[f64; 3]>,
    /// The reference model the law tracks ([`reference_model`]); None until the first step.
    pub model: Option<ReferenceModel>,
    /// The moment disturbance observer's memory ([`moment_observer`]).
    pub observer: MomentObserver,
    /// Where the fin pairs (pitch, yaw) are by the allocation's servo model
    /// ([`crate::allocation::actuators::fin_servo`]) [rad]; neutral at the start, where RlvPlant's
    /// fins start.
    pub fins: [f64; 2],
    /// The stage's measured trim stiffness, for the incidence protection ([`trim_limit`]).
    pub trim: TrimStiffness,
}

impl Controller {
    /// The moment and actuator commands for the interval after this communication point; `h` the
    /// communication step [s].
    pub fn step(&mut self, s: &Settings, r: &Reference, m: &Measurements, h: f64) -> Output {
        let c = c_bl(m.roll, m.pitch, m.yaw);
        let d_guidance = body_axis(r.pitch, r.yaw);
        let guidance_error = pointing_error(&(c * d_guidance));
        // the reference within the incidence the actuators can trim (trim_limit), except in the
        // flips, which are slews through the air's axis by design
        if r.slew {
            self.trim.reset();
        }
        let d_l = if r.slew || !s.incidence_protection { d_guidance } else { holdable_reference(m, &c, &d_guidance, &self.trim) };
        let e = pointing_error(&(c * d_l));
        // Reference rate from the change of the reference axis; a jump (a phase change, a new
        // plan) faster than rate_max is a step, not a rate.
        let w_ref_l = match self.previous_reference {
            Some(p) => turn_rate(&Vector3::from(p), &d_l, h),
            None => Vector3::zeros(),
        };
        let w_ref_l = if w_ref_l.norm() > s.rate_max { Vector3::zeros() } else { w_ref_l };
        self.previous_reference = Some([d_l.x, d_l.y, d_l.z]);
        let g = schedule(s, m);
        let (w, zeta) = (g.omega, s.damping);
        // the reference model: the axis the law tracks, its rate and acceleration fed forward
        let mut model = self.model.unwrap_or_else(|| ReferenceModel::at(&d_l));
        // In the flips, and wherever the body is far from the guidance's reference (the tumble
        // after separation, the boostback's ignition), the law tracks the reference itself: the
        // model is for the steps and reversals of a reference the body is following, and a model
        // that waited for a tumbling body would let it tumble (seen: 114° off into the boostback).
        // So does a model left far behind a jump of the reference itself (the guidance's first
        // output before its first step, a placeholder 57° from the attitude at the DRL's h_s, from
        // which the model would have turned the law against the air for 0.1 s at 46 kPa).
        let model_behind = model.axis().dot(&d_l).clamp(-1.0, 1.0).acos() > MODEL_BYPASS_ERROR;
        if r.slew || e.norm() > MODEL_BYPASS_ERROR || model_behind {
            model = ReferenceModel { axis: [d_l.x, d_l.y, d_l.z], rate: [w_ref_l.x, w_ref_l.y, w_ref_l.z] };
        }
        let limits = ModelLimits { omega: MODEL_BANDWIDTH_RATIO * w, zeta, acceleration: MODEL_ACCELERATION_FRACTION * g.a_max, rate: s.rate_max };
        let acc_l = model.step(&d_l, &w_ref_l, &limits, h);
        self.model = Some(model);
        let e = pointing_error(&(c * model.axis()));
        let w_ref = c * model.rate();
        let acc_ref = c * acc_l;
        let rate_err = Vector3::new(0.0, w_ref.y - m.rates.y, w_ref.z - m.rates.z);
        let e_pred = if s.delay_compensation { e + rate_err * (1.5 * h + m.attitude_age) } else { e };
        // outer loop: the rate to close the error, bounded by the braking curve and rate_max
        let mut v = e_pred * (w / (2.0 * zeta));
        let v_max = (g.a_max * e_pred.norm()).sqrt().min(s.rate_max);
        if v.norm() > v_max {
            v *= v_max / v.norm();
        }
        let j = m.j_lateral;
        let k_i = j * w * w * s.integral_ratio * w;
        // trim feed-forward: the aerodynamic moment at the reference attitude, full within the
        // linear range, none beyond twice it
        let fade = (2.0 - e.norm() / s.linear_range).clamp(0.0, 1.0);
        let (alpha_ref, beta_ref) = air_angles_at(m.flight.alpha, m.flight.beta, &e);
        let at_ref = Measurements { flight: FlightCondition { alpha: alpha_ref, beta: beta_ref, ..m.flight }, ..*m };
        let aero = aero_moment(&at_ref).map(|x| x * fade);
        // what the onboard model misses of the moment, measured (moment_observer)
        let aero_now = aero_moment(m);
        let missed = self.observer.update([m.rates.y, m.rates.z], aero_now, j, h, g.a_max * j);
        self.trim.update(m, aero_now, missed, h);
        let observed = if s.moment_observer { missed.map(|x| x * observer_weight(&m.flight)) } else { [0.0; 2] };
        let moment = [
            j * (2.0 * zeta * w * (rate_err.y + v.y) + acc_ref.y) + k_i * self.integral[0] - s.aero_compensation * aero[0] - observed[0],
            j * (2.0 * zeta * w * (rate_err.z + v.z) + acc_ref.z) + k_i * self.integral[1] - s.aero_compensation * aero[1] - observed[1],
        ];
        // the fins' moment counted where they get to in the step: counted at their commands, the
        // moment the rate limit held them short of was taken by the observer for a disturbance
        // and asked for again, a loop that winds up through the rate limit (seen: DRL recovery
        // runs at 16 kPa, fin slope 0.7, the fins swung ±20° at 5 rad/s, 100°/s asked of 40°/s,
        // the stage departing 60° off its reference)
        let allocation = allocate_from(moment, &m.flight, self.fins, h);
        self.fins = allocation.fin_positions;
        self.observer.applied(allocation.moment);
        // conditional integration (anti-windup), the integral term within half the linear range;
        // an integral the error would unwind (the error of the other sign) always unwinds:
        // frozen outside the band, an integral wound by a moment since gone held the body off its
        // reference by more than the band for good (seen: 1.3° through the DRL's terminal hover,
        // the moment commanded ≈ 0, the stage pushed 2.5 m off the pad)
        let integrating = e.norm() < INTEGRAL_BAND * s.linear_range && !allocation.short_of(moment);
        // no integral action (ratio 0, either sign of zero): the integral stays at zero
        let corner = s.integral_ratio * w;
        let bound = if corner > 0.0 { 0.5 * s.linear_range / corner } else { 0.0 };
        for (i, ei) in [e.y, e.z].into_iter().enumerate() {
            if integrating || ei * self.integral[i] < 0.0 {
                self.integral[i] = (self.integral[i] + ei * h).clamp(-bound, bound);
            }
        }
        Output { allocation, error: guidance_error, moment, gains: g }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn meas(pitch: f64, q: f64, thrust: f64) -> Measurements {
        Measurements { roll: PI, pitch, yaw: 0.0, rates: Vector3::zeros(), flight: FlightCondition { q, thrust, x_cg: 4.45, alpha: PI, beta: 0.0 }, j_lateral: 5e4, x_cp: 1.0, attitude_age: 0.0 }
    }

    /// eq. (12) against a hand computation: nose first at α = 2° (air from below the axis, v_z > 0),
    /// the normal force pushes −z at x_CP ahead of the CG and pitches the nose further up (+M_y).
    #[test]
    fn aero_moment_is_eq_12_with_the_slender_body_slope() {
        let a = 2f64.to_radians();
        let m = Measurements { flight: FlightCondition { q: 50e3, thrust: 2e6, x_cg: 9.0, alpha: a, beta: 0.0 }, x_cp: 20.3, ..meas(1.0, 0.0, 0.0) };
        // the undeflected fins at α: F_z = 2 Q S_fin C̄ sin(−α), 1.5 m ahead of the CG
        let fins = -(10.5 - 9.0) * 2.0 * 50e3 * 0.54 * 6.0 * (-a).sin();
        let want = (20.3 - 9.0) * 50e3 * S_REF * normal_force_coefficient(a) + fins;
        let got = aero_moment(&m);
        assert!((got[0] - want).abs() < 1e-6 * want && got[1].abs() < 1e-9, "{got:?}");
        assert!((normal_force_coefficient(a) - 2.0 * a).abs() < 2e-3 * a);
    }

    /// The air direction seen from the reference: the body level (roll, pitch, yaw 0), the air
    /// arriving 10° above its axis (α = 10°), the reference 3° nose-up: from the reference the air
    /// arrives 7° above the axis. Out of the plane, a 2° yaw reference turns β by 2°.
    #[test]
    fn air_angles_at_the_reference_attitude() {
        let c = c_bl(0.0, 0.0, 0.0);
        let e = pointing_error(&(c * body_axis(3f64.to_radians(), 0.0)));
        let (a, b) = air_angles_at(10f64.to_radians(), 0.0, &e);
        assert!((a.to_degrees() - 7.0).abs() < 1e-9 && b.abs() < 1e-12, "{} {}", a.to_degrees(), b.to_degrees());
        let e = pointing_error(&(c * body_axis(0.0, 2f64.to_radians())));
        let (a, b) = air_angles_at(0.0, 0.0, &e);
        assert!(a.abs() < 1e-12 && (b.abs().to_degrees() - 2.0).abs() < 1e-9, "{} {}", a, b.to_degrees());
        assert_eq!(air_angles_at(0.3, -0.2, &Vector3::zeros()), (0.3, -0.2));
    }

    #[test]
    fn schedule_follows_the_authority_within_its_clamps() {
        let s = Settings::default();
        let at = |flight: FlightCondition, j_lateral: f64, x_cp: f64| Measurements { flight, j_lateral, x_cp, ..meas(1.0, 0.0, 0.0) };
        // boostback: 600 kN of TVC on 3.65 m saturates at ω_max
        assert_eq!(schedule(&s, &at(FlightCondition { q: 30.0, thrust: 600e3, x_cg: 4.45, alpha: 2.5, beta: 0.0 }, 7e4, 3.0)).omega, BANDWIDTH_MAX);
        // second flip: cold gas only, √(2.58e3/5e4/e_lin)
        let g = schedule(&s, &at(FlightCondition { q: 0.0, thrust: 0.0, x_cg: 4.45, alpha: 1.0, beta: 0.0 }, 5e4, 4.0));
        assert!((g.omega - (400.0 * 6.45 / 5e4 / LINEAR_RANGE).sqrt()).abs() < 1e-9, "{g:?}");
        // the DRL's recovery at 58 kPa, base first: statically unstable, the floor √(2 a) lifts ω
        let m = at(FlightCondition { q: 58.1e3, thrust: 3.2e3, x_cg: 4.5, alpha: (-178.7f64).to_radians(), beta: 0.0 }, 7.85e4, 0.54);
        let a = aero_stiffness(&m);
        assert!(a > 5.0, "{a}");
        assert!((schedule(&s, &m).omega - (2.0 * a).sqrt().min(BANDWIDTH_CEILING)).abs() < 1e-9);
    }

    /// The stiffness against a hand computation nose first at small incidence: Q S CN_α (x_CP − x_CG)
    /// / J_N with CN_α = 2 for the body, plus the undeflected fins' 2 Q S_fin C̄ (x_fin − x_CG) / J_N.
    #[test]
    fn stiffness_of_the_ascent_at_max_q() {
        let m = Measurements { flight: FlightCondition { q: 64.9e3, thrust: 2.43e6, x_cg: 8.93, alpha: 0.001, beta: 0.0 }, j_lateral: 4.59e6, x_cp: 20.24, ..meas(1.0, 0.0, 0.0) };
        let body = 64.9e3 * S_REF * 2.0 * (20.24 - 8.93) / 4.59e6;
        let fins = 2.0 * 64.9e3 * 0.54 * 6.0 * (10.5 - 8.93) / 4.59e6;
        assert!((aero_stiffness(&m) - (body + fins)).abs() < 0.01 * body, "{} vs {}", aero_stiffness(&m), body + fins);
    }

    /// The rigid body J q̇ = M about y_B over one step `h`: the rate, and the body axis it turns
    /// (a body rate q about y_B turns i_B about y_B).
    fn turn_about_y(m: &mut Measurements, moment: f64, j: f64, h: f64) {
        m.rates.y += moment / j * h;
        let c = c_bl(m.roll, m.pitch, m.yaw);
        let axis_l = c.transpose() * Vector3::new(0.0, 1.0, 0.0);
        let i_b = c.transpose() * Vector3::x();
        let turned = i_b + axis_l.cross(&i_b) * (m.rates.y * h);
        m.pitch = (turned / turned.norm()).z.asin();
    }

    /// The rigid body J θ̈ = M about one axis under the law and the allocation, from a 3° error:
    /// with the master's one-step delay it settles with < 10 % overshoot, and the integral holds a
    /// constant disturbance moment (a 0.1° TVC misalignment) to zero error.
    #[test]
    fn closes_a_step_and_rejects_a_constant_disturbance() {
        let s = Settings::default();
        let mut ctl = Controller::default();
        let r = Reference { roll: PI, pitch: 80f64.to_radians(), yaw: 0.0, slew: false };
        let (j, h) = (5e4, 0.01);
        let mut m = meas(83f64.to_radians(), 0.0, 300e3);
        let mut theta_rate = 0.0;
        let disturbance = 300e3 * 0.1f64.to_radians().sin() * (4.45 - 0.8);
        let mut overshoot: f64 = 0.0;
        let mut applied = 0.0;
        for k in 0..3000 {
            let o = ctl.step(&s, &r, &m, h);
            // the plant: J q̇ = M_y, the moment held over the step after the one it was computed
            // for (the master's exchange delay)
            let my = applied + if k > 1000 { disturbance } else { 0.0 };
            applied = o.allocation.moment[0];
            turn_about_y(&mut m, my, j, h);
            theta_rate = m.rates.y;
            let err = m.pitch - r.pitch;
            if k > 200 && k < 1000 {
                overshoot = overshoot.max(-err);
            }
        }
        assert!((m.pitch - r.pitch).abs() < 1e-4, "residual error {}°", (m.pitch - r.pitch).to_degrees());
        assert!(theta_rate.abs() < 1e-4);
        assert!(overshoot < 0.3f64.to_radians(), "overshoot {}°", overshoot.to_degrees());
    }

    /// A disturbance the integral has learnt (a trim moment that built up over 15 s to 15 kN m, a
    /// 0.8° TVC misalignment, the error kept within the integral band) and then loses at once
    /// (the moment flown out of): the wound integral pushes the body off its reference by ≈ 1.9°,
    /// beyond the band; there it must still unwind, and the body return to the reference (frozen
    /// outside the band, it held the error for good).
    #[test]
    fn an_integral_whose_disturbance_is_gone_unwinds_from_outside_the_band() {
        // the integral's unwinding is the subject: with the moment observer on, the observer
        // learns the disturbance in 0.1 s instead of the integral, and the case does not arise
        let s = Settings { moment_observer: false, ..Settings::default() };
        let mut ctl = Controller::default();
        let r = Reference { roll: PI, pitch: 80f64.to_radians(), yaw: 0.0, slew: false };
        let (j, h) = (5e4, 0.01);
        let mut m = meas(80f64.to_radians(), 0.0, 300e3);
        let disturbance = 300e3 * 0.8f64.to_radians().sin() * (4.45 - 0.8);
        let mut applied = 0.0;
        let mut worst_after: f64 = 0.0;
        for k in 0..6000 {
            let o = ctl.step(&s, &r, &m, h);
            let my = applied + if k < 2000 { disturbance * (k as f64 / 1500.0).min(1.0) } else { 0.0 };
            applied = o.allocation.moment[0];
            turn_about_y(&mut m, my, j, h);
            if k > 2000 {
                worst_after = worst_after.max((m.pitch - r.pitch).abs());
            }
        }
        assert!(worst_after > INTEGRAL_BAND * s.linear_range, "the case must leave the band: {}°", worst_after.to_degrees());
        assert!((m.pitch - r.pitch).abs() < 0.01f64.to_radians(), "residual error {}°", (m.pitch - r.pitch).to_degrees());
    }

    /// A stage with a destabilising moment the onboard model does not know (proportional to the
    /// error, as the dispersed air's stiffness, 2 s⁻² per J_N), on the cold gas alone (in vacuum:
    /// the observer's weight 1, ω = 0.76 rad/s, ω² = 0.58 < 2), under the two-step exchange delay
    /// (the command computed at t acts over [t + h, t + 2h]): from a 0.3° error the law alone is
    /// carried off (a PD needs ω² > a) and held off only by the thrusters' limit; with the moment
    /// observer, which measures the moment from the body's angular acceleration, it returns to
    /// the reference.
    #[test]
    fn the_moment_observer_holds_a_stage_stiffer_than_the_loop() {
        let (j, h, a) = (5e4, 0.01, 2.0);
        let r = Reference { roll: PI, pitch: 0.0, yaw: 0.0, slew: false };
        let start = meas(0.3f64.to_radians(), 0.0, 0.0);
        // the sign of a moment that raises the pitch here (roll π)
        let mut probe = start;
        turn_about_y(&mut probe, 1e3, j, h);
        turn_about_y(&mut probe, 0.0, j, h);
        let up = (probe.pitch - start.pitch).signum();
        for observer in [true, false] {
            let s = Settings { moment_observer: observer, ..Settings::default() };
            assert!(schedule(&s, &start).omega.powi(2) < a);
            let mut ctl = Controller::default();
            let mut m = start;
            let mut queue = [0.0; 2];
            let mut worst: f64 = 0.0;
            for _ in 0..3000 {
                let o = ctl.step(&s, &r, &m, h);
                let air = up * j * a * (m.pitch - r.pitch);
                turn_about_y(&mut m, queue[1] + air, j, h);
                queue = [o.allocation.moment[0], queue[0]];
                worst = worst.max((m.pitch - r.pitch).abs());
            }
            let error = (m.pitch - r.pitch).abs().to_degrees();
            if observer {
                assert!(worst < 0.5f64.to_radians() && error < 0.01, "worst {}°, residual {error}°", worst.to_degrees());
            } else {
                assert!(error > 1.0, "the law alone held it: worst {}°, residual {error}°", worst.to_degrees());
            }
        }
    }

    /// The observer's loop analysis ([`design::margins_with`]) against a second solver, the law
    /// itself: on the cold gas alone (the observer's weight 1) a stage with an unknown stiffness
    /// of 1.5 ω² (the model's: none), its realised moment a factor k of the commanded, flown by
    /// Controller::step under the two-step exchange delay from a 0.01° error (the cold gas far
    /// from its limit: linear). The analysis's lower gain margin says from which k down the loop
    /// is unstable: 20 % above that k the error dies out within 60 s, 20 % below it grows.
    #[test]
    fn the_lower_gain_margin_with_the_observer_is_the_flown_laws() {
        let s = Settings::default();
        let (j, h) = (5e4, 0.01);
        let r = Reference { roll: PI, pitch: 0.0, yaw: 0.0, slew: false };
        let start = meas(0.01f64.to_radians(), 0.0, 0.0);
        let p = design::DesignPoint { name: "t", flight: start.flight, j_lateral: j, x_cp: start.x_cp };
        assert_eq!(observer_weight(&p.flight), 1.0);
        let a = 1.5 * schedule(&s, &start).omega.powi(2);
        let margin = design::margins_with(&p, &s, h, &design::FlownLoop { gain: 1.0, stiffness: a, delay: 0.0 });
        let k_low = 10f64.powf(-margin.gain_margin_low_db / 20.0);
        assert!(k_low > 0.05 && k_low < 1.0, "{margin:?}");
        let mut probe = start;
        turn_about_y(&mut probe, 1.0, j, h);
        turn_about_y(&mut probe, 0.0, j, h);
        let up = (probe.pitch - start.pitch).signum();
        let flown = |k: f64| -> f64 {
            let mut ctl = Controller::default();
            let (mut m, mut queue) = (start, [0.0; 2]);
            for _ in 0..6000 {
                let o = ctl.step(&s, &r, &m, h);
                let air = up * j * a * (m.pitch - r.pitch);
                turn_about_y(&mut m, k * queue[1] + air, j, h);
                queue = [o.allocation.moment[0], queue[0]];
            }
            (m.pitch - r.pitch).abs()
        };
        let e0 = 0.01f64.to_radians();
        assert!(flown(1.2 * k_low) < 0.1 * e0, "k_low {k_low}: stable above the margin? {}", flown(1.2 * k_low) / e0);
        assert!(flown(0.8 * k_low) > 10.0 * e0, "k_low {k_low}: unstable below it? {}", flown(0.8 * k_low) / e0);
    }

    /// A fin-flown stage base first in the pitch plane, the air's direction fixed in space: its
    /// body moment `cn` times the onboard one, its fins of `fin_slope` times the allocation's slope
    /// moving at `fin_rate` [rad/s] towards the command of the step before (the exchange delay),
    /// TVC and cold gas as commanded, plus `gust(t)` [N m]. `reference(t)` is the guidance's,
    /// and `observe(t, controller, measurements, plant fin)` sees each step after the body turned.
    struct FinStage {
        fin_slope: f64,
        cn: f64,
        fin_rate: f64,
    }

    #[allow(clippy::too_many_arguments)]
    fn fly_fin_stage(s: &Settings, start: &Measurements, stage: &FinStage, steps: usize, h: f64, reference: impl Fn(f64) -> Reference, gust: impl Fn(f64) -> f64, mut observe: impl FnMut(f64, &Controller, &Measurements, f64)) {
        use crate::allocation::actuators::{rcs_moment, tvc_moment};
        let c0 = c_bl(start.roll, start.pitch, start.yaw);
        let mut m = *start;
        let mut ctl = Controller::default();
        let (mut fin, mut held) = (0.0f64, crate::allocation::ActuatorCommands::default());
        for k in 0..steps {
            let t = k as f64 * h;
            // the air seen from the body as it turns: the air direction fixed in space
            let now_l = c_bl(m.roll, m.pitch, m.yaw).transpose() * Vector3::x();
            let (alpha, beta) = air_angles_at(start.flight.alpha, start.flight.beta, &pointing_error(&(c0 * now_l)));
            m.flight.alpha = alpha;
            m.flight.beta = beta;
            let o = ctl.step(s, &reference(t), &m, h);
            // the plant: the command of the step before, the fins at their rate limit
            fin += (held.fins[0] - fin).clamp(-stage.fin_rate * h, stage.fin_rate * h);
            let f = &m.flight;
            let air = stage.cn * body_aero_moment(&m)[0] + stage.fin_slope * fins_moment([fin, 0.0], f.q, f.alpha, f.beta, f.x_cg)[0];
            let actuators = tvc_moment(f.thrust, f.x_cg, held.tvc)[0] + rcs_moment(held.rcs, f.x_cg)[0];
            held = o.allocation.commands;
            let j = m.j_lateral;
            turn_about_y(&mut m, air + actuators + gust(t), j, h);
            observe(t, &ctl, &m, fin);
        }
    }

    /// Base first in the DRL's descent (16 kPa, α −175°, x_CG 4.46 m, x_CP 0.83 m, J_N 7.85×10⁴
    /// kg m², the engine at its 3 kN idle: the fins carry the moment), a stage whose fins have 0.7
    /// of the slope the allocation assumes and the air 1.16 of the onboard normal force, its fins
    /// moving at 0.95 of the 40°/s rate limit towards the command of the step before (the
    /// exchange delay), hit by a gust of 30, 50 or 70 kN m for 0.3 s. The allocation counts the
    /// fins' moment where its servo model puts them after the step, so the moment observer counts
    /// what they give: the model within 2° of the slower fin (5 % of a full sweep of its 40°),
    /// the body never more than 2.6° off (measured: 0.8, 1.0, 2.2°), never back past its
    /// reference by more than 1° (0.31, 0.54, 0.23°), and within 0.5° of it 5 s after the gust.
    /// (Counted at their commands, the observer took the rate-limited fins' shortfall for a
    /// disturbance and asked for it again: at 50 kN m the command swung from −20° to +12° against
    /// fins still at −13°, and the body swung 2.1° past its reference and 3.4° off; DRL recovery
    /// run 25, at 16 kPa with fins of 0.69, swung its fins ±20° at ≈ 5 rad/s and departed 60°.)
    #[test]
    fn a_fin_flown_stage_with_weak_fins_rides_out_a_gust_within_the_fins_rate() {
        use crate::onboard::FIN_RATE_MAX;
        let s = Settings::default();
        let stage = FinStage { fin_slope: 0.7, cn: 1.16, fin_rate: 0.95 * FIN_RATE_MAX };
        let start = Measurements { flight: FlightCondition { q: 16e3, thrust: 3e3, x_cg: 4.46, alpha: (-175f64).to_radians(), beta: 0.0 }, j_lateral: 7.85e4, x_cp: 0.83, ..meas(1.3, 0.0, 3e3) };
        let r = Reference { roll: start.roll, pitch: start.pitch, yaw: start.yaw, slew: false };
        for gust_moment in [30e3, 50e3, 70e3] {
            let (mut worst, mut worst_late, mut back, mut lag) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            let gust = |t: f64| if (5.0..5.3).contains(&t) { gust_moment } else { 0.0 };
            fly_fin_stage(&s, &start, &stage, 3000, 0.01, |_| r, gust, |t, ctl, m, fin| {
                // the servo model's fin (where this step's command is counted) against the plant's
                lag = lag.max((ctl.fins[0] - fin).abs());
                let err = (m.pitch - r.pitch).abs();
                worst = worst.max(err);
                if t > 5.0 {
                    // the gust pushes the pitch up: back past the reference is below it
                    back = back.max(r.pitch - m.pitch);
                }
                if t > 10.3 {
                    worst_late = worst_late.max(err);
                }
            });
            let g = gust_moment / 1e3;
            assert!(lag < 2f64.to_radians(), "{g} kN m: the servo model {}° from the fin", lag.to_degrees());
            assert!(worst < 2.6f64.to_radians(), "{g} kN m: worst {}°", worst.to_degrees());
            assert!(back < 1f64.to_radians(), "{g} kN m: {}° back past the reference", back.to_degrees());
            assert!(worst_late < 0.5f64.to_radians(), "{g} kN m: 5 s after the gust {}°", worst_late.to_degrees());
        }
    }

    /// Incidence protection (trim_limit): base first at 3 kPa on idle thrust (3 kN), a stage with
    /// fins of 0.6 of the slope the allocation assumes (the onboard model's trim at 15° is within
    /// the fins' authority, the real one is not) is asked for an incidence ramping at 3°/s to 15°
    /// off the air's axis (the guidance's steering). The law measures the stage's trim stiffness
    /// on the way, turns its reference back to the incidence the fins hold with half their
    /// authority, and holds it: the body never beyond 15°, the limit under 15°, and the body within
    /// 1° of it over the last 10 s (measured: at most 8.1°, settled at 7.2° with the fins at
    /// 11.3°). Tracking the guidance's reference instead (`incidence_protection` off), the fins
    /// saturate at 8° and the stage departs (measured: 82°; asserted beyond 40°).
    #[test]
    fn a_weak_fin_stage_asked_for_more_incidence_than_it_can_trim_holds_what_it_can() {
        use crate::onboard::FIN_RATE_MAX;
        let stage = FinStage { fin_slope: 0.6, cn: 1.0, fin_rate: FIN_RATE_MAX };
        // falling vertically, the body along the air's axis: pitch 90°, α = π
        let start = Measurements { flight: FlightCondition { q: 3e3, thrust: 3e3, x_cg: 4.46, alpha: PI, beta: 0.0 }, j_lateral: 7.85e4, x_cp: 0.3, ..meas(PI / 2.0, 0.0, 3e3) };
        // the guidance's tilt from the air's axis ramping at 3°/s to 15° (its plans' steering)
        let reference = |t: f64| Reference { roll: start.roll, pitch: PI / 2.0 - (3f64.to_radians() * t).min(15f64.to_radians()), yaw: 0.0, slew: false };
        // 40 s of flight: the largest incidence, the limit at the end, the incidences of the last 10 s
        let fly = |s: &Settings| {
            let (mut worst, mut last, mut limit) = (0.0f64, Vec::new(), None);
            fly_fin_stage(s, &start, &stage, 4000, 0.01, reference, |_| 0.0, |t, ctl, m, _| {
                let incidence = PI / 2.0 - m.pitch;
                worst = worst.max(incidence.abs());
                if t >= 30.0 - 1e-9 {
                    last.push(incidence);
                }
                limit = ctl.trim.holdable_incidence(m);
            });
            (worst, limit, last)
        };
        let (worst, limit, last) = fly(&Settings::default());
        let limit = limit.expect("a stiffness measured");
        let spread = last.iter().map(|i| (i - limit).abs()).fold(0.0, f64::max);
        assert!(worst < 15f64.to_radians(), "the body {}° off the air's axis", worst.to_degrees());
        assert!(limit < 15f64.to_radians(), "limit {}°", limit.to_degrees());
        assert!(spread < 1f64.to_radians(), "{}° from the limit's {}° in the last 10 s", spread.to_degrees(), limit.to_degrees());
        // the protection off: the same stage departs
        let (worst, ..) = fly(&Settings { incidence_protection: false, ..Settings::default() });
        assert!(worst > 40f64.to_radians(), "without the protection {}°", worst.to_degrees());
    }

    /// The guidance's output before its first step is a placeholder (at the DRL's h_s 57° from
    /// the attitude); at the next step its reference is the attitude itself. The law's reference
    /// model, started on the placeholder, is re-seated on the reference it is left far behind:
    /// the second step, the body at rest on its reference, asks for no moment (the model kept
    /// would have turned the body towards the placeholder for 0.1 s).
    #[test]
    fn a_reference_model_left_far_behind_a_jump_is_reseated() {
        let s = Settings::default();
        let m = meas(1.0, 0.0, 0.0);
        let mut ctl = Controller::default();
        ctl.step(&s, &Reference { roll: PI, pitch: 1.0 - 57f64.to_radians(), yaw: 0.0, slew: false }, &m, 0.01);
        let o = ctl.step(&s, &Reference { roll: PI, pitch: 1.0, yaw: 0.0, slew: false }, &m, 0.01);
        assert!(o.moment[0].hypot(o.moment[1]) < 1.0, "{:?}", o.moment);
        // a step within MODEL_BYPASS_ERROR is still smoothed: the model lags it
        let mut ctl = Controller::default();
        ctl.step(&s, &Reference { roll: PI, pitch: 1.0 - 20f64.to_radians(), yaw: 0.0, slew: false }, &meas(1.0 - 20f64.to_radians(), 0.0, 0.0), 0.01);
        let o = ctl.step(&s, &Reference { roll: PI, pitch: 1.0, yaw: 0.0, slew: false }, &meas(1.0 - 20f64.to_radians(), 0.0, 0.0), 0.01);
        // (its acceleration at half the cold gas's authority, 400 N on 6.45 m, fed forward)
        assert!(o.error.norm() > 19f64.to_radians() && o.moment[0].hypot(o.moment[1]) < 0.6 * 400.0 * 6.45, "{:?}", o.moment);
    }
}
