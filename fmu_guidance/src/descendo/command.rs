//! The recovery-burn commands (spec/descendo.md §9) between guidance steps: thrust and attitude
//! from the accepted plan at every communication step, and the landing logic around it — the
//! tracked frozen plan, the upright touchdown, the engine cut-off of an engine that cannot hover,
//! and the terminal descent once the plan is exhausted. Plain Rust; the FMI adapter only calls
//! `recovery_command`.

use super::guidance::{Nav, Settings, air_relative, plan_frozen};
use super::ignition::IGNITION_LOGIC_THRUST_MIN;
use super::lut::{Plan, allocate_thrust_and_attitude};
use super::socp::{COAST_THRUST_FACTOR, norm};
use crate::onboard;
use crate::phases::{Command, retrograde_pitch};
use std::f64::consts::PI;

/// Tracking of the frozen plan: position and velocity gains [1/s², 1/s] and the largest position
/// error it is applied at [m]. Assumed: a critically damped loop with a 0.5 s time constant, well
/// inside the ≈ 3 s the last plan is flown frozen; 10 m, since the RTLS stage is within about a
/// metre of its last plan there, while a plan held through rejections can be 100 m away (DRL,
/// t_f = 370 s), where tracking it crashes the landing (−38 m/s).
pub const FROZEN_KP: f64 = 4.0;
pub const FROZEN_KV: f64 = 4.0;
pub const FROZEN_TRACK_MAX_M: f64 = 10.0;
/// Largest tilt the tracking correction adds [rad]. Assumed: within the 2° touchdown criterion
/// (DESIGN.md §8) by itself; with 60 kN minimum thrust an uncapped correction of a 0.7 m miss
/// tilted the stage 16° at touchdown.
pub const FROZEN_TRACK_TILT_MAX: f64 = 2.0 * PI / 180.0;

/// Below this height above the pad [m] the commanded thrust tilt is capped at LANDING_TILT_MAX
/// [rad], so the stage touches down upright. Assumed, from closed-loop runs: with a 60 kN minimum
/// thrust the plan's last second tilts 2.1° to null the last 0.4 m/s of horizontal speed (the
/// 2° criterion of DESIGN.md §8 missed); a 1.5° cap over the last 0.5 m lands it at 1.5°, 0.09 m/s;
/// capping from 5 m, or at 1°, leaves horizontal speed uncorrected (0.33–0.44 m/s at touchdown).
pub const LANDING_UPRIGHT_HEIGHT: f64 = 0.5;
pub const LANDING_TILT_MAX: f64 = 1.5 * PI / 180.0;

/// Free-fall impact speed below which the engine is cut with the ignition logic [m/s]. Assumed:
/// within the 1 m/s touchdown criterion (DESIGN.md §8) with margin; a fall from 3 cm at rest.
pub const CUTOFF_IMPACT_SPEED: f64 = 0.8;

/// Terminal descent after t_f (plan exhausted): velocity and position gains [1/s], [1/s²] and the
/// largest tilt [rad]. Assumed: a critically damped ≈ 2 s loop, well inside the 1 Hz replanning.
pub const TERMINAL_KV: f64 = 1.0;
pub const TERMINAL_KP: f64 = 0.25;
pub const TERMINAL_TILT_MAX: f64 = 20.0 * PI / 180.0;
/// Terminal sink rate per metre of height [1/s] (above the v_td floor).
pub const TERMINAL_SINK_PER_M: f64 = 0.25;

/// The command for the interval whose middle is `t_cmd`, from the navigated state `nav` (RP frame,
/// at the communication point), the accepted plan, whether the landing burn is committed (coast-arc
/// planning, `ignition::Burns::landing`), the LP-frame velocity (for the retrograde attitude), the
/// RP → LP rotation and the previous command (whose attitude is held where the thrust direction
/// leaves it undefined).
#[allow(clippy::too_many_arguments)]
pub fn recovery_command(s: &Settings, plan: Option<&Plan>, landing_burn: bool, nav: &Nav, t_cmd: f64, v_lp: [f64; 3], c_lr: &[[f64; 3]; 3], previous: &Command) -> Command {
    // Aerodynamics act on the air-relative velocity (the assumed wind, Settings::wind): the
    // retrograde attitude of a coast and the normal force of a tilted stage.
    let w_lp = onboard::apply(c_lr, &s.wind);
    let v_lp = [v_lp[0] - w_lp[0], v_lp[1] - w_lp[1], v_lp[2] - w_lp[2]];
    let v_air = air_relative(s, &nav.v);
    // Engine cut-off with the ignition logic (an engine that may not throttle below the stage's
    // weight): once a free fall from here meets the ground at ≤ CUTOFF_IMPACT_SPEED, the engine
    // is shut down, as a landing-leg contact switch would (at its minimum thrust the stage would
    // otherwise climb away from a burn that stops it just above the pad). The impact speed of the
    // fall stays the same as it falls, so the command holds.
    let ignition_logic = s.thrust_min >= IGNITION_LOGIC_THRUST_MIN;
    let impact_speed = (nav.v[2] * nav.v[2] + 2.0 * onboard::G0 * nav.r[2].max(0.0)).sqrt();
    if ignition_logic && landing_burn && impact_speed <= CUTOFF_IMPACT_SPEED {
        return Command { thrust: 0.0, ..*previous };
    }
    match plan {
        Some(plan) if t_cmd > plan.touchdown_time() => {
            // The plan is exhausted without touchdown: terminal descent at v_td with the
            // horizontal position and velocity nulled (a PD law on the onboard model).
            // Sink rate: v_td near the ground, faster above (h/4 per second).
            let sink = s.v_td.max(TERMINAL_SINK_PER_M * nav.r[2].max(0.0));
            let (kv, kp) = (TERMINAL_KV, TERMINAL_KP);
            let a: [f64; 3] = [-kp * nav.r[0] - kv * nav.v[0], -kp * nav.r[1] - kv * nav.v[1], onboard::G0 + kv * (-sink - nav.v[2])];
            let horizontal = a[0].hypot(a[1]).min(a[2].max(0.0) * TERMINAL_TILT_MAX.tan());
            let scale = if a[0].hypot(a[1]) > 0.0 { horizontal / a[0].hypot(a[1]) } else { 0.0 };
            let a = [a[0] * scale, a[1] * scale, a[2].max(0.0)];
            let thrust = (nav.mass * norm(&a)).clamp(s.thrust_min, s.thrust_max);
            burn_command(c_lr, previous, thrust, a, nav.r[2])
        }
        Some(plan) => {
            let (thrust, dir_rp) = plan.thrust_command(t_cmd, nav.mass, s.thrust_min, s.thrust_max);
            // Coast-arc planning (spec/descendo.md §7): where the plan has the engine off, it is
            // off (below half the minimum thrust; the default 3 kN minimum idles instead).
            let engine_off = ignition_logic && nav.mass * norm(&plan.w_at(t_cmd)) < 0.5 * s.thrust_min;
            let thrust = if engine_off { 0.0 } else { thrust };
            let lift = plan.lift_at(t_cmd);
            let steering = norm(&lift) > 1e-3;
            // A coast: the engine off (coast-arc planning), or idling near the minimum thrust;
            // with the ignition logic, the minimum thrust is a burn.
            let coast = if ignition_logic { engine_off } else { thrust < COAST_THRUST_FACTOR * s.thrust_min };
            if coast && !steering {
                // Near-minimum thrust is a coast (DESIGN.md §6): fly retrograde (α_eff = 180°)
                // as in the ballistic phase, where the stage has no lift the plan does not model.
                return Command { thrust, roll: PI, pitch: retrograde_pitch(v_lp, previous.pitch), yaw: 0.0, separation: true };
            }
            // Realise the planned force with thrust plus the normal force of the tilted stage
            // (the plan models drag only).
            let h = s.pad_alt + nav.r[2].max(0.0);
            let speed = norm(&v_air);
            let k = 0.5 * onboard::density(h) * speed * speed * onboard::S_REF * onboard::CN_ALPHA;
            // F = m (w + ℓ): the planned thrust plus the planned aerodynamic steering; in the
            // frozen last seconds, plus a PD correction towards the plan's state (no replan
            // corrects the open-loop drift there any more), when the stage is still near that plan
            // (a stale plan is flown open loop, and the terminal descent after t_f finishes the
            // landing).
            let mut track = [0.0; 3];
            if plan_frozen(s, nav) {
                let (r_p, v_p, _) = plan.state_at(nav.t);
                let dr: [f64; 3] = std::array::from_fn(|i| r_p[i] - nav.r[i]);
                if norm(&dr) <= FROZEN_TRACK_MAX_M {
                    track = std::array::from_fn(|i| FROZEN_KP * dr[i] + FROZEN_KV * (v_p[i] - nav.v[i]));
                }
            }
            // Its horizontal part tilts the force by at most FROZEN_TRACK_TILT_MAX (near the
            // ground, and where the engine cannot throttle below the force asked for, a position
            // correction would otherwise tilt the stage for touchdown).
            let up = thrust * dir_rp[2] + nav.mass * (lift[2] + track[2]);
            let side = track[0].hypot(track[1]);
            let side_max = FROZEN_TRACK_TILT_MAX.tan() * up.max(0.0) / nav.mass;
            if side > side_max {
                track = [track[0] * side_max / side, track[1] * side_max / side, track[2]];
            }
            let force: [f64; 3] = std::array::from_fn(|i| thrust * dir_rp[i] + nav.mass * (lift[i] + track[i]));
            let (thrust, dir_rp) = allocate_thrust_and_attitude(force, v_air, k, s.steering_tilt_max);
            let thrust = if engine_off { 0.0 } else { thrust.clamp(s.thrust_min, s.thrust_max) };
            burn_command(c_lr, previous, thrust, dir_rp, nav.r[2])
        }
        // No accepted plan yet: coast retrograde with the engine off.
        None => Command { thrust: 0.0, pitch: retrograde_pitch(v_lp, previous.pitch), ..*previous },
    }
}

/// The command for a thrust along `dir` (RP frame, any length) at height `h` above the pad:
/// LP-referenced pitch and yaw (the previous yaw held when the thrust is vertical). Below
/// LANDING_UPRIGHT_HEIGHT the tilt from the pad's vertical is capped at LANDING_TILT_MAX, so the
/// stage touches down upright.
fn burn_command(c_lr: &[[f64; 3]; 3], previous: &Command, thrust: f64, dir: [f64; 3], h: f64) -> Command {
    let side = dir[0].hypot(dir[1]);
    let side_max = LANDING_TILT_MAX.tan() * dir[2].max(0.0);
    let dir = if h < LANDING_UPRIGHT_HEIGHT && side > side_max { [dir[0] * side_max / side, dir[1] * side_max / side, dir[2]] } else { dir };
    let d = onboard::apply(c_lr, &dir);
    let horizontal = d[0].hypot(d[1]);
    let yaw = if horizontal > 1e-6 { d[1].atan2(d[0]) } else { previous.yaw };
    Command { thrust, roll: PI, pitch: d[2].atan2(horizontal), yaw, separation: true }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::descendo::socp::Trajectory;

    const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    const PREVIOUS: Command = Command { thrust: 50e3, roll: PI, pitch: PI / 2.0, yaw: 0.0, separation: true };

    /// A plan from `t0` to `tf` holding the thrust acceleration `w` at every node, with its state
    /// at rest at the height `h` (enough for the command logic, which reads w, ℓ and the state).
    fn plan(t0: f64, tf: f64, w: [f64; 3], h: f64, mass: f64) -> Plan {
        let n = 5;
        let t: Vec<f64> = (0..n).map(|k| t0 + (tf - t0) * k as f64 / (n - 1) as f64).collect();
        Plan::from_trajectory(&Trajectory { t, r: vec![[0.0, 0.0, h]; n], v: vec![[0.0; 3]; n], mass: vec![mass; n], w: vec![w; n], sigma: vec![norm(&w); n], lift: vec![[0.0; 3]; n], virtual_control: 0.0 })
    }

    fn tilt_from_vertical(c: &Command) -> f64 {
        PI / 2.0 - c.pitch // LP = RP here: pitch is the elevation of the thrust axis
    }

    #[test]
    fn an_engine_that_cannot_hover_is_cut_just_above_the_pad() {
        let s = Settings { thrust_min: 60e3, ..Settings::default() };
        let p = plan(100.0, 110.0, [0.0, 0.0, 13.0], 0.0, 4600.0);
        let at = |h: f64, vz: f64| Nav { t: 105.0, r: [0.0, 0.0, h], v: [0.0, 0.0, vz], mass: 4600.0 };
        // 1 cm at rest: a free fall meets the pad at 0.44 m/s, within the 0.8 m/s cut-off
        assert_eq!(recovery_command(&s, Some(&p), true, &at(0.01, 0.0), 105.005, [0.0; 3], &IDENTITY, &PREVIOUS).thrust, 0.0);
        // 1 m at rest (4.4 m/s) or the landing burn not yet committed: the engine burns at or above its minimum
        assert!(recovery_command(&s, Some(&p), true, &at(1.0, 0.0), 105.005, [0.0; 3], &IDENTITY, &PREVIOUS).thrust >= 60e3);
        assert!(recovery_command(&s, Some(&p), false, &at(0.01, 0.0), 105.005, [0.0; 3], &IDENTITY, &PREVIOUS).thrust >= 60e3);
        // an engine that can idle (the 3 kN default) is never cut
        let idle = Settings::default();
        assert!(recovery_command(&idle, Some(&p), true, &at(0.01, 0.0), 105.005, [0.0; 3], &IDENTITY, &PREVIOUS).thrust > 0.0);
    }

    #[test]
    fn the_last_half_metre_is_flown_upright() {
        let s = Settings::default();
        // a plan thrusting 5° off vertical, the stage slow (no aerodynamic allocation)
        let w = [9.81 * 5f64.to_radians().tan(), 0.0, 9.81];
        // (the stage on the plan's state, so the frozen-plan tracking adds nothing)
        let at = |h: f64| {
            let nav = Nav { t: 101.0, r: [0.0, 0.0, h], v: [0.0; 3], mass: 4600.0 };
            recovery_command(&s, Some(&plan(100.0, 110.0, w, h, 4600.0)), false, &nav, 101.005, [0.0; 3], &IDENTITY, &PREVIOUS)
        };
        let (high, low) = (at(2.0), at(0.3));
        assert!((tilt_from_vertical(&high) - 5f64.to_radians()).abs() < 1e-9, "{}", tilt_from_vertical(&high).to_degrees());
        assert!((tilt_from_vertical(&low) - LANDING_TILT_MAX).abs() < 1e-9, "{}", tilt_from_vertical(&low).to_degrees());
    }

    #[test]
    fn after_t_f_the_terminal_descent_sinks_towards_the_pad() {
        let s = Settings::default();
        let p = plan(100.0, 110.0, [0.0, 0.0, 9.81], 0.0, 4600.0);
        // 10 m up at rest after t_f: sink at h/4 = 2.5 m/s, so less thrust than the weight
        let nav = Nav { t: 111.0, r: [0.0, 0.0, 10.0], v: [0.0; 3], mass: 4600.0 };
        let c = recovery_command(&s, Some(&p), false, &nav, 111.005, [0.0; 3], &IDENTITY, &PREVIOUS);
        let expected = 4600.0 * (onboard::G0 - TERMINAL_KV * 2.5);
        assert!((c.thrust - expected).abs() < 1e-6, "{} against {expected}", c.thrust);
        assert!(tilt_from_vertical(&c).abs() < 1e-12);
    }
}
