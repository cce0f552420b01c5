//! Closed-loop boostback (issue #12, spec/descendo.md §16 "Boostback"): the burn is steered and
//! cut off on the predicted impact point, as flown operationally, instead of the paper's fixed
//! 30 s at θ = 180°, ψ = 0 (kept as the default, `boostback.closed_loop` = false). An open-loop
//! burn turns a 1 % thrust error or the ascent's wind drift into kilometres at h_s; here the
//! thrust, horizontal, points along the velocity still to be gained to put the drag-only impact
//! point on the recovery pad, throttles down as that velocity shrinks, and is cut once it is
//! below BOOSTBACK_DV_DONE_M_S.
//!
//! The impact prediction flies the onboard point mass (crate::onboard drag, still air) in the
//! rotating RP frame over a spherical Earth: gravity μ/|R|² towards the Earth's centre, Coriolis
//! and centrifugal accelerations. The flight from boostback to the ground lasts ≈ 250 s over
//! tens of kilometres, where the flat-Earth constant-gravity model of DESCENDO would be
//! kilometres off (Coriolis alone ≈ 0.1 m/s², gravity 3 % weaker at 100 km).

use super::{Mission, Phase, Profile, Sequencer};
use crate::air_data::c_bl;
use crate::command::Command;
use crate::onboard;
use crate::vec3::{PointMass, cross, norm, rk4_step};
use std::f64::consts::PI;

/// Earth model of the prediction. Assumed: a sphere of the WGS84 equatorial radius [m], the
/// WGS84 gravitational parameter [m³/s²] and rotation rate [rad/s] (the plant uses J2–J4 or
/// EGM96 on the ellipsoid; over this flight the difference is well under the 100 m the cut-off
/// resolves).
pub const EARTH_RADIUS_M: f64 = 6_378_137.0;
pub const EARTH_MU: f64 = 3.986_004_418e14;
pub const EARTH_RATE: f64 = 7.292_115e-5;
/// Integration step of the prediction [s]. Assumed: 0.5 s (RK4), as the ballistic prediction of
/// DESCENDO; the prediction stops after PREDICTION_MAX_S.
pub const PREDICTION_STEP_S: f64 = 0.5;
pub const PREDICTION_MAX_S: f64 = 1_000.0;
/// The burn is cut once the velocity still to be gained is below this [m/s]. Assumed: 0.1 m/s,
/// ≈ 25 m of impact point over the ≈ 250 s fall.
pub const BOOSTBACK_DV_DONE_M_S: f64 = 0.1;
/// The DRL correction burn is flown only where the drag-only impact point at separation is
/// farther than this from the pad [m]; nearer, the recovery burn flies the error out. Assumed:
/// 1 km, 3σ of the recovery campaigns' h_s position dispersion (330 m per axis), which the recovery
/// burn lands at 100 % (drl_recovery); the open-loop ascent's 1 % thrust error (1σ) alone moves the
/// impact point 10–30 km, far outside it. Within it the burn brings nothing the recovery burn
/// cannot do, and in closed attitude, begun while the stage still turns from the flip after
/// separation, it costs far more than it corrects (the nominal DRL's 0.6 km became a 36 s burn).
pub const CORRECTION_BURN_DEADBAND_M: f64 = 1_000.0;
/// Throttle-down time constant [s]: thrust T_bb · min(1, |Δv| / (a_bb τ)). Assumed: 0.5 s, fifty
/// communication steps, so the last metres per second are not overshot by one step at full
/// thrust (≈ 0.5 m/s, 100 m of impact point).
pub const BOOSTBACK_THROTTLE_TAU_S: f64 = 0.5;
/// The closed-loop burn is cut after this many times the paper's duration whatever the impact
/// point (a propellant guard). Assumed: 2.
pub const BOOSTBACK_MAX_DURATION_FACTOR: f64 = 2.0;

/// Where and when the drag-only ballistic flight from a state meets the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impact {
    /// Horizontal RP coordinates of the impact [m].
    pub point: [f64; 2],
    /// Time to the impact [s].
    pub fall_time: f64,
}

/// The Earth's rotation vector in a pad frame's axes (`axes`: rows the pad axes in ECEF,
/// crate::onboard::pad_axes).
pub fn earth_rate_in(axes: &[[f64; 3]; 3]) -> [f64; 3] {
    onboard::apply(axes, &[0.0, 0.0, EARTH_RATE])
}

/// The drag-only impact point from (r, v) in the RP frame (`omega`: the Earth's rate in RP axes,
/// `pad_alt`: the pad's altitude, `drag_scale`: the factor on the onboard drag the prediction
/// assumes); None if the flight does not come down within PREDICTION_MAX_S or the state is not
/// finite.
pub fn predict_impact(r: [f64; 3], v: [f64; 3], mass: f64, omega: [f64; 3], pad_alt: f64, drag_scale: f64) -> Option<Impact> {
    if !r.iter().chain(&v).all(|x| x.is_finite()) || !(mass > 0.0) {
        return None;
    }
    let centre = [0.0, 0.0, -(EARTH_RADIUS_M + pad_alt)];
    let from_centre = |r: &[f64; 3]| [r[0] - centre[0], r[1] - centre[1], r[2] - centre[2]];
    let height = |r: &[f64; 3]| norm(&from_centre(r)) - EARTH_RADIUS_M - pad_alt;
    let acc = |r: &[f64; 3], v: &[f64; 3]| -> [f64; 3] {
        let d = from_centre(r);
        let (dist, speed) = (norm(&d), norm(v));
        let c = drag_scale * onboard::drag_constant(pad_alt + (dist - EARTH_RADIUS_M - pad_alt).max(0.0), speed, mass);
        let cor = cross(&omega, v);
        let cen = cross(&omega, &cross(&omega, &d));
        std::array::from_fn(|i| -EARTH_MU * d[i] / (dist * dist * dist) - c * speed * v[i] - 2.0 * cor[i] - cen[i])
    };
    let (mut r, mut v, mut t) = (r, v, 0.0);
    let h = PREDICTION_STEP_S;
    while t < PREDICTION_MAX_S {
        let z0 = height(&r);
        let r0 = r;
        let x = rk4_step(&PointMass { r, v, m: mass }, h, |_, x| (acc(&x.r, &x.v), 0.0));
        (r, v) = (x.r, x.v);
        t += h;
        let z1 = height(&r);
        if z1 <= 0.0 && z0 > 0.0 {
            let f = z0 / (z0 - z1);
            return Some(Impact { point: [r0[0] + f * (r[0] - r0[0]), r0[1] + f * (r[1] - r0[1])], fall_time: t - h + f * h });
        }
    }
    None
}

/// The closed-loop boostback command from the predicted impact: the velocity still to be gained
/// Δv = −(impact − pad)/t_fall (the drag-free sensitivity of the impact point to the horizontal
/// velocity; drag makes the real one smaller, so the loop closes on it from below), the thrust
/// horizontal along Δv (RP axes), its magnitude T_bb · min(1, |Δv| / (a_bb τ)) with
/// a_bb = T_bb/m. Returns (thrust [N], horizontal unit direction in RP axes), or None when
/// |Δv| < BOOSTBACK_DV_DONE_M_S: cut off.
pub fn boostback_thrust(impact: &Impact, thrust_max: f64, mass: f64) -> Option<(f64, [f64; 3])> {
    let t = impact.fall_time.max(1.0);
    let dv = [-impact.point[0] / t, -impact.point[1] / t];
    let n = dv[0].hypot(dv[1]);
    if !(n >= BOOSTBACK_DV_DONE_M_S) {
        return None;
    }
    Some((throttled(n, thrust_max, mass), [dv[0] / n, dv[1] / n, 0.0]))
}

/// The closed-loop burns' throttle for `dv` [m/s] still to be gained: T_bb · min(1, Δv / (a_bb τ)),
/// a_bb = T_bb/m [N].
fn throttled(dv: f64, thrust_max: f64, mass: f64) -> f64 {
    thrust_max * (dv / (thrust_max / mass * BOOSTBACK_THROTTLE_TAU_S)).min(1.0)
}

/// The yaw ψ that puts the body axis of a stage at θ = 0 or 180° (horizontal) along a horizontal
/// LP-frame direction d: the body axis is (cos θ cos ψ, cos θ sin ψ, sin θ) (eq. 3), so
/// (cos ψ, sin ψ, 0) at θ = 0 and (−cos ψ, −sin ψ, 0) at θ = 180°.
pub fn yaw_along(d_lp: &[f64; 3], pitch: f64) -> f64 {
    if pitch.cos() < 0.0 { (-d_lp[1]).atan2(-d_lp[0]) } else { d_lp[1].atan2(d_lp[0]) }
}


/// The largest yaw off the flow's azimuth a burn flown along the flow steers at [rad]. Assumed:
/// 5°, half the ≈ 10° of incidence the fins and cold gas hold the nose-first stage at
/// separation's 1.5 kPa (Profile::flip1_with_the_air): the stage steered there stays
/// controllable while the engine is unlit, and within BURN_POINTING_TOLERANCE_RAD, where it is
/// lit. The cross-range error beyond what 5° of thrust removes is the recovery burn's.
pub const ALONG_THE_FLOW_MAX_STEERING_RAD: f64 = 5.0 * PI / 180.0;

/// A burn flown along the flow at `pitch` (prograde or retrograde, Sequencer::burn_pitch):
/// the yaw is the LP velocity's azimuth (`v_lp`) turned towards the velocity still to be gained
/// Δv (boostback_thrust's, of the predicted `impact`) by at most ALONG_THE_FLOW_MAX_STEERING_RAD,
/// and the thrust T_bb · min(1, g / (a_bb τ)) on g = Δv · ĥ, the part of Δv along the thrust's
/// horizontal direction ĥ: what thrust there still gains. Returns (thrust [N], yaw [rad]), or
/// None (cut off) once g < BOOSTBACK_DV_DONE_M_S. Where Δv lies along the flow this is
/// boostback_thrust's law; where part of it lies across, the burn ends when thrusting on would
/// only overshoot along the flow.
pub fn thrust_along_the_flow(impact: &Impact, thrust_max: f64, mass: f64, c_lr: &[[f64; 3]; 3], v_lp: [f64; 3], pitch: f64) -> Option<(f64, f64)> {
    let t = impact.fall_time.max(1.0);
    let dv_lp = onboard::apply(c_lr, &[-impact.point[0] / t, -impact.point[1] / t, 0.0]);
    let flow = v_lp[1].atan2(v_lp[0]);
    let wanted = (dv_lp[1].hypot(dv_lp[0]) > 0.0).then(|| yaw_along(&dv_lp, pitch)).unwrap_or(flow);
    let off = (wanted - flow + PI).rem_euclid(2.0 * PI) - PI;
    let yaw = flow + off.clamp(-ALONG_THE_FLOW_MAX_STEERING_RAD, ALONG_THE_FLOW_MAX_STEERING_RAD);
    // the thrust's horizontal direction: the body axis (cos θ cos ψ, cos θ sin ψ, sin θ)
    let sign = pitch.cos().signum();
    let h = [sign * yaw.cos(), sign * yaw.sin()];
    let g = dv_lp[0] * h[0] + dv_lp[1] * h[1];
    if !(g >= BOOSTBACK_DV_DONE_M_S) {
        return None;
    }
    Some((throttled(g, thrust_max, mass), yaw))
}

/// What the closed-loop boostback (or the DRL correction burn) commands at a communication point.
#[derive(Debug, Clone, PartialEq)]
pub enum Steering {
    /// Not a closed-loop burn: the sequencer's command stands.
    NotSteered,
    Steered(Command),
    /// Cut off at this point, and why: the second flip begins.
    CutOff(String),
}

/// Whether this is a closed-loop burn: the boostback with `boostback.closed_loop`, or the DRL's
/// correction burn (the impact prediction `steer` needs is made only then).
pub fn steered(p: &Profile, seq: &Sequencer) -> bool {
    seq.phase == Phase::Boostback && (p.boostback_closed_loop || (p.mission == Mission::Drl && seq.correction.is_some()))
}

/// In the boostback with `boostback.closed_loop`, or the DRL's correction burn: the command
/// steered along the velocity still to be gained (`boostback_thrust`) for the predicted `impact`
/// of the stage of `mass` [kg] (`c_lr` RP → LP), or the cut-off. The correction burn along the
/// flow (`v_lp`, the LP velocity) is steered by thrust_along_the_flow; in closed attitude either
/// burn waits for its attitude (`measured`: roll, pitch, yaw; wait_for_attitude).
pub fn steer(p: &Profile, seq: &Sequencer, impact: Option<Impact>, mass: f64, c_lr: &[[f64; 3]; 3], v_lp: [f64; 3], measured: [f64; 3]) -> Steering {
    if !steered(p, seq) {
        return Steering::NotSteered;
    }
    let pitch = seq.burn_pitch(p, v_lp);
    let burn = if p.mission == Mission::Drl { "correction burn" } else { "boostback" };
    let along_the_flow = p.closed_attitude && p.mission == Mission::Drl;
    let thrust_and_yaw = impact.and_then(|imp| {
        if along_the_flow {
            thrust_along_the_flow(&imp, p.boostback_thrust, mass, c_lr, v_lp, pitch)
        } else {
            boostback_thrust(&imp, p.boostback_thrust, mass).map(|(thrust, dir_rp)| (thrust, yaw_along(&onboard::apply(c_lr, &dir_rp), pitch)))
        }
    });
    match thrust_and_yaw {
        Some((thrust, yaw)) => {
            let command = Command { thrust, roll: PI, pitch, yaw, separation: true };
            Steering::Steered(if p.closed_attitude { wait_for_attitude(command, measured) } else { command })
        }
        None => Steering::CutOff(match impact {
            Some(imp) => format!("{burn} cut-off: drag-only impact point ({:.0}, {:.0}) m from the pad, {:.1} s of fall", imp.point[0], imp.point[1], imp.fall_time),
            None => format!("{burn} cut-off: no impact predicted"),
        }),
    }
}

/// In closed attitude (Profile::closed_attitude) a steered burn waits for the attitude it
/// is steered at: the engine is lit only while the measured body axis is within this angle of
/// the commanded one [rad]. Assumed: 10°, twice ALONG_THE_FLOW_MAX_STEERING_RAD, so the steering
/// alone never holds the engine off; thrust that far off its direction loses 1.5 % of its Δv
/// (1 − cos 10°), and the cross part (17 %) is steered out at the next points. The flips before
/// the burns end on commands (a rate ramp the body follows with a lag): lit while the stage still
/// turns tens of degrees off, a burn buys impact error instead of removing it (the nominal DRL's
/// 0.6 km became a 36 s burn, CORRECTION_BURN_DEADBAND_M; the RTLS boostback lit 42° off its
/// attitude pushed the stage down, burned 0.8 t more and cut off 11 km lower, rtls_6dof_full
/// run 11: no touchdown).
pub const BURN_POINTING_TOLERANCE_RAD: f64 = 10.0 * PI / 180.0;

/// The angle between the body axes of two attitudes (roll, pitch, yaw) [rad] (eq. 3's i_B).
pub fn axis_angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    let (x, y) = (c_bl(a[0], a[1], a[2])[0], c_bl(b[0], b[1], b[2])[0]);
    let c = (0..3).map(|i| x[i] * y[i]).sum::<f64>();
    let s = norm(&cross(&x, &y));
    s.atan2(c)
}

/// A steered burn's command with the engine held off while the measured attitude (`measured`:
/// roll, pitch, yaw) is more than BURN_POINTING_TOLERANCE_RAD from the commanded one: the
/// attitude command stands, so the loop turns the stage there first. Unchanged within it, and
/// for a measured attitude that is not finite (the step that uses it reports it).
pub fn wait_for_attitude(cmd: Command, measured: [f64; 3]) -> Command {
    if axis_angle([cmd.roll, cmd.pitch, cmd.yaw], measured) > BURN_POINTING_TOLERANCE_RAD { Command { thrust: 0.0, ..cmd } } else { cmd }
}

/// Whether the DRL correction burn is decided at this communication point: `drl.correction_burn`
/// on, at separation (`t_cmd`, the command's time), before the flip.
pub fn correction_burn_due(p: &Profile, seq: &Sequencer, t_cmd: f64) -> bool {
    p.mission == Mission::Drl && p.drl_correction && seq.phase == Phase::CoastToSeparation && t_cmd >= p.separation
}

/// The DRL correction burn's pitch from the predicted `impact` of the stage of `mass` [kg]: 0
/// (thrust forward: the drag-only impact falls short of the pad) or π (back: beyond it), or none
/// within `CORRECTION_BURN_DEADBAND_M` or with no velocity to gain; `c_lr` RP → LP, `v_lp` the LP
/// velocity, `along_the_flow`: the burn is flown along the flow (Sequencer::burn_pitch). With the
/// log line that says which and why.
pub fn correction_burn(impact: Option<Impact>, thrust: f64, mass: f64, c_lr: &[[f64; 3]; 3], v_lp: [f64; 3], along_the_flow: bool) -> (Option<f64>, String) {
    let beyond_deadband = |imp: &Impact| imp.point[0].hypot(imp.point[1]) > CORRECTION_BURN_DEADBAND_M;
    let pitch = impact.filter(beyond_deadband).and_then(|imp| boostback_thrust(&imp, thrust, mass).map(|(_, d)| (imp, d))).map(|(imp, dir_rp)| {
        let d_lp = onboard::apply(c_lr, &dir_rp);
        let forward = d_lp[0] * v_lp[0] + d_lp[1] * v_lp[1] > 0.0;
        let line = format!(
            "correction burn planned: drag-only impact point ({:.0}, {:.0}) m from the pad, {:.1} s of fall; the burn {}",
            imp.point[0],
            imp.point[1],
            imp.fall_time,
            match (forward, along_the_flow) {
                (true, false) => "forward (θ = 0°)",
                (false, false) => "back (θ = 180°)",
                (true, true) => "forward, prograde (along the flow: closed attitude)",
                (false, true) => "back, retrograde (along the flow: closed attitude)",
            }
        );
        (if forward { 0.0 } else { PI }, line)
    });
    match pitch {
        Some((pitch, line)) => (Some(pitch), line),
        None => {
            let why = match impact {
                Some(imp) => format!("the drag-only impact point is ({:.0}, {:.0}) m from the pad, within the {CORRECTION_BURN_DEADBAND_M} m the recovery burn flies out", imp.point[0], imp.point[1]),
                None => "no impact predicted".to_string(),
            };
            (None, format!("no correction burn: {why}"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    /// Drag-free references (a point mass so heavy that c = ½ρSC_D/m vanishes): on a
    /// non-rotating Earth a drop from rest at 50 km takes √(2h/ḡ) with the mean gravity of the
    /// drop (within 0.5 %), a 100 m/s horizontal speed lands 100 m/s × t_fall downrange (1 %),
    /// and on the rotating Earth the fall from rest is deflected east by ⅓ ω ḡ t³ (5 %).
    #[test]
    fn impact_prediction_against_a_drag_free_fall() {
        let heavy = 1e12;
        let h0 = 50_000.0;
        let drop = predict_impact([0.0, 0.0, h0], [0.0; 3], heavy, [0.0; 3], 0.0, 1.0).unwrap();
        // constant-gravity estimate with the mean of g over the drop, g(r) = μ/r²
        let g = |h: f64| EARTH_MU / (EARTH_RADIUS_M + h).powi(2);
        let g_mean = 0.5 * (g(0.0) + g(h0));
        let t_ref = (2.0 * h0 / g_mean).sqrt();
        assert!((drop.fall_time / t_ref - 1.0).abs() < 5e-3, "{} s against {t_ref} s", drop.fall_time);
        assert!(drop.point[0].abs() < 1e-6 && drop.point[1].abs() < 1e-6);
        let moving = predict_impact([0.0, 0.0, h0], [100.0, 0.0, 0.0], heavy, [0.0; 3], 0.0, 1.0).unwrap();
        assert!((moving.point[0] / (100.0 * moving.fall_time) - 1.0).abs() < 0.01, "{:?}", moving);
        // at the equator with x pointing north the Earth's rate is along +x, and y = z × x
        // points west: the eastward deflection is −y
        let omega = [EARTH_RATE, 0.0, 0.0];
        let spun = predict_impact([0.0, 0.0, h0], [0.0; 3], heavy, omega, 0.0, 1.0).unwrap();
        let east = EARTH_RATE * g_mean * spun.fall_time.powi(3) / 3.0;
        assert!((-spun.point[1] / east - 1.0).abs() < 0.05, "{:?} against {east} m east", spun.point);
    }

    #[test]
    fn boostback_thrust_points_at_the_velocity_still_to_be_gained() {
        // impact 5 km beyond the pad and 1 km to the side, 200 s of fall: Δv = (−25, −5) m/s
        let impact = Impact { point: [5000.0, 1000.0], fall_time: 200.0 };
        let (t, d) = boostback_thrust(&impact, 600e3, 12e3).unwrap();
        assert_eq!(t, 600e3);
        let n = 25f64.hypot(5.0);
        assert!((d[0] + 25.0 / n).abs() < 1e-12 && (d[1] + 5.0 / n).abs() < 1e-12);
        // 1 m/s to go: throttled to |Δv| / (a τ) of full thrust
        let (t, _) = boostback_thrust(&Impact { point: [200.0, 0.0], fall_time: 200.0 }, 600e3, 12e3).unwrap();
        assert!((t - 600e3 * 1.0 / (50.0 * BOOSTBACK_THROTTLE_TAU_S)).abs() < 1e-6, "{t}");
        assert_eq!(boostback_thrust(&Impact { point: [10.0, 0.0], fall_time: 200.0 }, 600e3, 12e3), None);
        // the yaw of θ = 180° along LP −x is 0, along −y a quarter turn; of θ = 0 along +y too
        use std::f64::consts::{FRAC_PI_2, PI};
        assert!(yaw_along(&[-1.0, 0.0, 0.0], PI).abs() < 1e-12);
        assert!((yaw_along(&[0.0, -1.0, 0.0], PI) - FRAC_PI_2).abs() < 1e-12);
        assert!(yaw_along(&[1.0, 0.0, 0.0], 0.0).abs() < 1e-12);
        assert!((yaw_along(&[0.0, 1.0, 0.0], 0.0) - FRAC_PI_2).abs() < 1e-12);
    }

    /// The burn along the flow, with the RP and LP axes the same: a Δv along the flow is flown
    /// at the flow's azimuth with boostback_thrust's magnitude; one 30° across it is steered 5°
    /// off and throttled on its part along the thrust's horizontal direction, cos 25° of it; a
    /// Δv the thrust cannot gain (beyond a right angle of the thrust) is a cut-off; retrograde,
    /// the thrust's horizontal direction is against the flow.
    #[test]
    fn a_burn_along_the_flow_is_steered_within_5_degrees_and_cut_when_nothing_is_gained() {
        let eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let gamma = 21f64.to_radians();
        let v = [1500.0 * gamma.cos(), 0.0, 1500.0 * gamma.sin()];
        let (m, t_max) = (12e3, 600e3);
        // 16 km short, 200 s of fall: Δv = +80 m/s along x, the flow's direction
        let short = Impact { point: [-16_000.0, 0.0], fall_time: 200.0 };
        let (thrust, yaw) = thrust_along_the_flow(&short, t_max, m, &eye, v, gamma).unwrap();
        assert_eq!((thrust, yaw), (boostback_thrust(&short, t_max, m).unwrap().0, 0.0));
        // Δv 30° across: yaw +5°, g = 0.3 m/s · cos 25° of thrust-throttle range
        let g_total = 0.3;
        let across = Impact { point: [-g_total * 200.0 * 30f64.to_radians().cos(), -g_total * 200.0 * 30f64.to_radians().sin()], fall_time: 200.0 };
        let (thrust, yaw) = thrust_along_the_flow(&across, t_max, m, &eye, v, gamma).unwrap();
        assert!((yaw - 5f64.to_radians()).abs() < 1e-12, "{}", yaw.to_degrees());
        let g = g_total * 25f64.to_radians().cos();
        assert!((thrust - t_max * g / (t_max / m * BOOSTBACK_THROTTLE_TAU_S)).abs() < 1e-6, "{thrust}");
        // beyond the pad (Δv against the flow) a prograde burn gains nothing: cut off
        let long = Impact { point: [16_000.0, 0.0], fall_time: 200.0 };
        assert_eq!(thrust_along_the_flow(&long, t_max, m, &eye, v, gamma), None);
        // Δv 100° off the flow: steered 5° towards it, still 95° from the thrust: nothing gained
        let aside = Impact { point: [16_000.0 * 100f64.to_radians().cos() * -1.0, -16_000.0 * 100f64.to_radians().sin()], fall_time: 200.0 };
        assert_eq!(thrust_along_the_flow(&aside, t_max, m, &eye, v, gamma), None);
        // retrograde (θ = 180° + γ): the thrust points back, so the long impact is flown, at
        // the flow's azimuth
        let retro = PI + gamma;
        let (thrust, yaw) = thrust_along_the_flow(&long, t_max, m, &eye, v, retro).unwrap();
        assert_eq!(thrust, t_max);
        assert!(yaw.abs() < 1e-12, "{yaw}");
        assert_eq!(thrust_along_the_flow(&short, t_max, m, &eye, v, retro), None);
    }

    /// The angle between two attitudes' body axes, against hand numbers; the engine waits while
    /// it is beyond 10°, and a roll (about the axis) does not count.
    #[test]
    fn the_engine_waits_for_the_burn_attitude() {
        assert!((axis_angle([PI, 0.0, 0.0], [0.0, 0.3, 0.0]) - 0.3).abs() < 1e-12);
        assert!((axis_angle([0.0, 0.0, 0.0], [1.0, 0.0, 0.2]) - 0.2).abs() < 1e-12);
        // θ = 60°, ψ = 90° against θ = 0, ψ = 0: cos = cos 60° cos 90° = 0
        assert!((axis_angle([0.0, 60f64.to_radians(), FRAC_PI_2], [0.0; 3]) - FRAC_PI_2).abs() < 1e-12);
        let cmd = Command { thrust: 600e3, roll: PI, pitch: 0.4, yaw: 0.1, separation: true };
        let within = wait_for_attitude(cmd, [0.0, 0.4 + 9.9f64.to_radians(), 0.1]);
        assert_eq!(within, cmd);
        let beyond = wait_for_attitude(cmd, [0.0, 0.4 + 10.1f64.to_radians(), 0.1]);
        assert_eq!(beyond, Command { thrust: 0.0, ..cmd });
    }
}
