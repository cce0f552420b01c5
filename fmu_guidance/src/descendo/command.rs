//! The recovery-burn commands (spec/descendo.md §9) between guidance steps: thrust and attitude
//! from the accepted plan at every communication step, and the landing logic around it — the
//! tracked frozen plan, the upright touchdown, the engine cut-off of an engine that cannot hover,
//! and the terminal descent once the plan is exhausted. Plain Rust; the FMI adapter only calls
//! `recovery_command`.

use super::model::Nav;
use super::settings::{FROZEN_HEIGHT_M, Settings, plan_frozen};
use super::ignition::IGNITION_LOGIC_THRUST_MIN;
use super::lut::{Plan, allocate_thrust_and_attitude};
use super::modes::Mode;
use super::socp::COAST_THRUST_FACTOR;
use super::terminal::{TERMINAL_THRUST_FACTOR, landing_tilt_cap, longest_time_to_go, must_brake, stopping_time, zem_zev_acceleration, overruns_braking, terminal_acceleration, terminal_hover, terminal_thrust};
use crate::vec3::norm;
use crate::onboard;
use crate::command::{Command, retrograde_pitch};
use crate::air_data::c_bl;
use std::f64::consts::{FRAC_PI_2, PI};

/// The fastest the steering command turns in closed attitude where the air makes the attitude an
/// aerodynamic matter (above `incidence_min_q`) [rad/s]: the closed-attitude second flip's rate
/// (`phases::SECOND_FLIP_RATE_CLOSED_ATTITUDE`), a slew the stage flies on its cold gas and fins.
pub const STEERING_TURN_RATE: f64 = crate::phases::SECOND_FLIP_RATE_CLOSED_ATTITUDE;

/// Tracking of the frozen plan (the last seconds, no more solves): a critically damped PD loop
/// of this time constant [s] (gains 1/τ² and 2/τ), well inside the ≈ 3 s the last plan is flown
/// frozen; applied within FROZEN_TRACK_MAX_M of the plan [m] (the RTLS stage is within about a
/// metre of its last plan there, while a plan held through rejections can be 100 m away, where
/// tracking it crashes the landing), its horizontal part tilting the force by at most
/// FROZEN_TRACK_TILT_MAX [rad], within the 2° touchdown criterion of DESIGN.md §8 by itself.
pub const FROZEN_TAU_S: f64 = 0.5;
pub const FROZEN_TRACK_MAX_M: f64 = 10.0;
pub const FROZEN_TRACK_TILT_MAX: f64 = 2.0 * PI / 180.0;
/// The shortest time-to-go the vertical feedback of an engine that cannot hover is computed with
/// [s] (its gains go as 1/t_go²): assumed 0.1 s, five communication steps of 0.02 s.
pub const ZEM_ZEV_T_GO_MIN_S: f64 = 0.1;

/// Free-fall impact speed below which the engine is cut with the ignition logic [m/s]. Assumed:
/// within the 1 m/s touchdown criterion (DESIGN.md §8) with margin; a fall from 3 cm at rest.
pub const CUTOFF_IMPACT_SPEED: f64 = 0.8;

/// The command for the interval whose middle is `t_cmd`, from the navigated state `nav` (RP frame,
/// at the communication point), the accepted plan, whether the landing burn is committed (coast-arc
/// planning, `ignition::Burns::landing`), the LP-frame velocity (for the retrograde attitude), the
/// RP → LP rotation and the previous command (whose attitude is held where the thrust direction
/// leaves it undefined).
#[allow(clippy::too_many_arguments)]
pub fn recovery_command(s: &Settings, plan: Option<&Plan>, landing_burn: bool, nav: &Nav, t_cmd: f64, v_lp: [f64; 3], c_lr: &[[f64; 3]; 3], previous: &Command) -> Command {
    recovery_command_in_mode(s, plan, landing_burn, nav, t_cmd, v_lp, c_lr, previous, Mode::Inactive).0
}

/// The free-fall impact speed [m/s] of a stage whose engine is cut `lead` seconds from now [s]
/// (the next communication point, where a command decided now takes effect; the command is for
/// the middle of its hold, t_cmd = t + 1.5 h), the thrust `thrust` [N] held until then, upright:
/// the stage's state there carried by the energy of the fall, √(v² + 2 g z). Judged at the
/// decision's own instant instead, the cut came a step late, later the longer the communication
/// step (the 60 kN DRL met the ground 0.1 m/s faster at 0.01 s than at 0.02 s, DESIGN.md §7's
/// tolerance).
pub fn cut_impact_speed(nav: &Nav, thrust: f64, lead: f64) -> f64 {
    let (z, v) = vertical_state_ahead(nav, thrust, lead);
    (v * v + 2.0 * onboard::G0 * z).sqrt()
}

/// The height above the pad [m, ≥ 0] and the vertical speed [m/s] of the stage `lead` seconds from
/// now [s], the thrust `thrust` [N] held until then, upright: where a command decided now takes
/// effect.
pub fn vertical_state_ahead(nav: &Nav, thrust: f64, lead: f64) -> (f64, f64) {
    let a = if nav.mass > 0.0 { thrust / nav.mass - onboard::G0 } else { -onboard::G0 };
    let lead = lead.max(0.0);
    let z = (nav.r[2] + nav.v[2] * lead + 0.5 * a * lead * lead).max(0.0);
    (z, nav.v[2] + a * lead)
}

/// [`recovery_command`] and the command mode it flies (descendo::modes, `gui.mode`), given the
/// mode flown so far `held`: the terminal modes and the engine cut are latched (`Mode::latches`),
/// so once the terminal law has taken the stage it keeps it to touchdown, and a cut engine stays
/// cut.
#[allow(clippy::too_many_arguments)]
pub fn recovery_command_in_mode(s: &Settings, plan: Option<&Plan>, landing_burn: bool, nav: &Nav, t_cmd: f64, v_lp: [f64; 3], c_lr: &[[f64; 3]; 3], previous: &Command, held: Mode) -> (Command, Mode) {
    // Aerodynamics act on the air-relative velocity (the assumed wind, OnboardModel::wind): the
    // retrograde attitude of a coast and the normal force of a tilted stage.
    let w_lp = onboard::apply(c_lr, &s.model.wind);
    let v_lp = [v_lp[0] - w_lp[0], v_lp[1] - w_lp[1], v_lp[2] - w_lp[2]];
    let v_air = s.model.air_relative(&nav.v);
    // Engine cut-off with the ignition logic (an engine that may not throttle below the stage's
    // weight): once a free fall from here meets the ground at ≤ CUTOFF_IMPACT_SPEED, the engine
    // is shut down, as a landing-leg contact switch would (at its minimum thrust the stage would
    // otherwise climb away from a burn that stops it just above the pad). The impact speed of the
    // fall stays the same as it falls, so the command holds. It is judged where the cut takes
    // effect: the command decided now is held from the next communication point on, until which
    // the previous one burns (`cut_impact_speed`).
    let ignition_logic = s.thrust_min >= IGNITION_LOGIC_THRUST_MIN;
    let impact_speed = cut_impact_speed(nav, previous.thrust, (t_cmd - nav.t) / 1.5);
    if held == Mode::EngineCut || (ignition_logic && landing_burn && impact_speed <= CUTOFF_IMPACT_SPEED) {
        return (Command { thrust: 0.0, ..*previous }, Mode::EngineCut);
    }
    match plan {
        // The plan frozen (an engine that can hover) or exhausted without touchdown: the terminal
        // descent law, the stage's state fed back (no replan corrects the open-loop drift here).
        Some(plan) if held.latches() || t_cmd > plan.touchdown_time() || (!ignition_logic && (plan_frozen(s, nav) || overruns_braking(s, nav, plan))) => {
            let a = terminal_acceleration(s, nav);
            let mode = if terminal_hover(s, nav) { Mode::TerminalHover } else { Mode::TerminalDescent };
            // A stage slower than the law's envelope (a plan exhausted high up): no thrust wanted,
            // so it coasts retrograde, base first, until the envelope reaches it (without an
            // attitude to realise, the thrust direction would be undefined).
            if a[2] <= 0.0 && !ignition_logic {
                return (coast_command(s, c_lr, previous, s.thrust_min, v_lp, s.model.dynamic_pressure(&nav.r, &nav.v)), mode);
            }
            let wanted = terminal_thrust(s, nav, &a);
            // An engine that cannot throttle below the law's thrust would climb away: it is cut
            // (the plan is exhausted at the pad).
            if ignition_logic && wanted < s.thrust_min {
                return (Command { thrust: 0.0, ..*previous }, Mode::EngineCut);
            }
            let thrust = wanted.clamp(s.thrust_min, TERMINAL_THRUST_FACTOR * s.thrust_max);
            (burn_command(c_lr, previous, thrust, a, landing_tilt_cap(s, nav, true)), mode)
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
            let q = s.model.dynamic_pressure(&nav.r, &nav.v);
            if coast && !steering {
                // Near-minimum thrust is a coast (DESIGN.md §6): fly retrograde (α_eff = 180°)
                // as in the ballistic phase, where the stage has no lift the plan does not model.
                return (coast_command(s, c_lr, previous, thrust, v_lp, q), Mode::PlanCoast);
            }
            // Realise the planned force with thrust plus the aerodynamic force of the tilted
            // stage (the plan models drag only).
            let (h, air_speed) = (s.model.pad_alt + nav.r[2].max(0.0), norm(&v_air));
            let lateral = |phi: f64| s.model.lateral_force(h, air_speed, phi);
            // The body stays within steering_tilt_max of retrograde only where the dynamic
            // pressure makes that an aerodynamic-load limit (above incidence_min_q, as the plans'
            // steering bounds): a slow stage whose air-relative velocity a gust tilts must not be
            // tilted with it.
            let tilt_limit = if q > s.incidence_min_q { s.steering_tilt_max } else { std::f64::consts::FRAC_PI_2 };
            // F = m (w + ℓ): the planned thrust plus the planned aerodynamic steering; in the
            // frozen last seconds, plus a PD correction towards the plan's state (no replan
            // corrects the open-loop drift there any more), when the stage is still near that plan
            // (a stale plan is flown open loop, and the terminal descent after t_f finishes the
            // landing).
            let mut track = [0.0; 3];
            let frozen = plan_frozen(s, nav);
            if frozen {
                let (r_p, v_p, _) = plan.state_at(nav.t);
                let dr: [f64; 3] = std::array::from_fn(|i| r_p[i] - nav.r[i]);
                if norm(&dr) <= FROZEN_TRACK_MAX_M {
                    let (kp, kv) = (1.0 / (FROZEN_TAU_S * FROZEN_TAU_S), 2.0 / FROZEN_TAU_S);
                    track = std::array::from_fn(|i| kp * dr[i] + kv * (v_p[i] - nav.v[i]));
                }
            }
            if ignition_logic && frozen && nav.r[2] < FROZEN_HEIGHT_M {
                // An engine that cannot hover, below the freeze height: the vertical force is the
                // feedback that brings the stage to the pad sinking at v_td at the plan's
                // touchdown time (`terminal::zem_zev_acceleration`), from the state where the
                // command takes effect, not the PD towards the plan's state; the horizontal
                // force stays the plan's and its tracking. Tracking the plan's state, a stage that
                // decelerated a little harder than planned (its mass estimate 7 kg, 0.15 %, high)
                // stopped 8 cm above the pad on the last, hardest braking, and the fall from there
                // met the ground at 1.2 m/s. The time-to-go is the plan's, held between the
                // constant-acceleration reach of the pad (`terminal::stopping_time`) and the
                // longest whose path ends braking at the engine's least acceleration
                // (`terminal::longest_time_to_go`): the plan's own time can be one the state no
                // longer fits (the 50-node 60 kN RTLS: 2.2 s from 20 m at 36 m/s, where the
                // constant deceleration takes 1.1 s), and a fixed-time path given it either dips
                // below the pad or asks, at its end, for less thrust than the engine's least,
                // which stops the stage above the pad. The engine cut follows from
                // `cut_impact_speed`.
                let lead = (t_cmd - nav.t) / 1.5;
                let (z, v_z) = vertical_state_ahead(nav, previous.thrust, lead);
                let d = s.model.drag_acceleration(&nav.r, &nav.v, nav.mass);
                let longest = longest_time_to_go(z, v_z, s.v_td, s.thrust_min / nav.mass - onboard::G0 + d[2]);
                let reach = stopping_time(z, v_z, s.v_td).min(longest);
                let t_go = (plan.touchdown_time() - nav.t - lead).min(longest).max(reach).max(ZEM_ZEV_T_GO_MIN_S);
                // never a thrust pointing down: at most the engine's least (the cut decides the rest)
                let up = (onboard::G0 + zem_zev_acceleration(z, v_z, t_go, -s.v_td) - d[2]).max(0.0);
                track[2] = up - thrust * dir_rp[2] / nav.mass - lift[2];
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
            let (thrust, dir_rp) = allocate_thrust_and_attitude(force, v_air, lateral, tilt_limit);
            let dir_rp = if q > s.incidence_min_q { turn_limited(c_lr, previous, dir_rp, s.steering_turn_max) } else { dir_rp };
            let thrust = if engine_off { 0.0 } else { thrust.clamp(s.thrust_min, s.thrust_max) };
            (burn_command(c_lr, previous, thrust, dir_rp, landing_tilt_cap(s, nav, false)), if frozen { Mode::FrozenTrack } else { Mode::FollowPlan })
        }
        // No accepted plan (the pad out of reach of every plan so far): coast retrograde with the
        // engine off until the stage must brake, then land where it can on the terminal descent
        // law, steering towards the pad within its tilt limit (never a crash for want of a plan).
        None if !ignition_logic && (held.latches() || must_brake(s, nav)) => {
            let a = terminal_acceleration(s, nav);
            let thrust = terminal_thrust(s, nav, &a).clamp(s.thrust_min, TERMINAL_THRUST_FACTOR * s.thrust_max);
            (burn_command(c_lr, previous, thrust, a, landing_tilt_cap(s, nav, true)), Mode::PlanFreeBraking)
        }
        None => (Command { thrust: 0.0, ..coast_command(s, c_lr, previous, 0.0, v_lp, s.model.dynamic_pressure(&nav.r, &nav.v)) }, Mode::PlanFreeCoast),
    }
}


/// A coast at the thrust `thrust`: retrograde (α_eff = 180°, from the LP-frame air-relative
/// velocity `v_lp`) where the dynamic pressure `q` [Pa] makes the attitude an aerodynamic matter
/// (above `incidence_min_q`, as the plans' incidence limit), upright (base down, along the pad's
/// vertical) where it does not: the retrograde direction of a slow stage is the wind's or a
/// gust's, any direction at all while it hovers.
fn coast_command(s: &Settings, c_lr: &[[f64; 3]; 3], previous: &Command, thrust: f64, v_lp: [f64; 3], q: f64) -> Command {
    if q > s.incidence_min_q {
        Command { thrust, roll: PI, pitch: retrograde_pitch(v_lp, previous.pitch), yaw: 0.0, separation: true }
    } else {
        burn_command(c_lr, previous, thrust, [0.0, 0.0, 1.0], f64::INFINITY)
    }
}

/// `dir` (RP frame) turned from the previous command's body axis by at most `turn_max` [rad].
fn turn_limited(c_lr: &[[f64; 3]; 3], previous: &Command, dir: [f64; 3], turn_max: f64) -> [f64; 3] {
    if !turn_max.is_finite() {
        return dir;
    }
    let n = norm(&dir);
    if n <= 0.0 {
        return dir;
    }
    // the previous command's body axis (eq. 3's i_B, LP) in RP axes
    let a = onboard::apply_transposed(c_lr, &c_bl(previous.roll, previous.pitch, previous.yaw)[0]);
    let b = [dir[0] / n, dir[1] / n, dir[2] / n];
    let c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]).clamp(-1.0, 1.0);
    let angle = c.acos();
    if angle <= turn_max || angle < 1e-9 {
        return dir;
    }
    // slerp from a towards b by turn_max
    let o: [f64; 3] = std::array::from_fn(|i| b[i] - c * a[i]);
    let on = norm(&o);
    if on < 1e-12 {
        return dir;
    }
    let (ct, st) = (turn_max.cos(), turn_max.sin());
    std::array::from_fn(|i| n * (ct * a[i] + st * o[i] / on))
}

/// The command for a thrust along `dir` (RP frame, any length), its tilt from the pad's vertical
/// capped at `tilt_cap` [rad] (`landing_tilt_cap`): LP-referenced pitch and yaw (the previous yaw
/// held when the thrust is vertical).
fn burn_command(c_lr: &[[f64; 3]; 3], previous: &Command, thrust: f64, dir: [f64; 3], tilt_cap: f64) -> Command {
    let side = dir[0].hypot(dir[1]);
    let side_max = tilt_cap.tan() * dir[2].max(0.0);
    let dir = if tilt_cap < FRAC_PI_2 && side > side_max { [dir[0] * side_max / side, dir[1] * side_max / side, dir[2]] } else { dir };
    let d = onboard::apply(c_lr, &dir);
    let horizontal = d[0].hypot(d[1]);
    let yaw = if horizontal > 1e-6 { d[1].atan2(d[0]) } else { previous.yaw };
    Command { thrust, roll: PI, pitch: d[2].atan2(horizontal), yaw, separation: true }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cut judged where it takes effect: 0.02 s ahead at twice the weight's thrust (a net
    /// +g), a stage 0.1 m up sinking at 1 m/s is at −0.80387 m/s and 0.081961 m there (by hand:
    /// v = −1 + g·0.02, z = 0.1 − 0.02 + g·0.02²/2), and falls to the ground at
    /// √(0.80387² + 2g·0.081961) = 1.50124 m/s; judged now it would be √(1 + 2g·0.1) = 1.72085 m/s.
    #[test]
    fn the_cut_is_judged_where_it_takes_effect() {
        let g = onboard::G0;
        let nav = Nav { t: 0.0, r: [0.0, 0.0, 0.1], v: [0.0, 0.0, -1.0], mass: 1000.0 };
        assert!((cut_impact_speed(&nav, 2.0 * 1000.0 * g, 0.02) - 1.50124).abs() < 1e-5);
        assert!((cut_impact_speed(&nav, 2.0 * 1000.0 * g, 0.0) - 1.72085).abs() < 1e-5);
        // a lead past the ground contact: the fall's energy from the ground up, not a negative height
        assert!(cut_impact_speed(&Nav { r: [0.0, 0.0, 0.001], ..nav }, 0.0, 0.1) >= 1.0);
    }
    use crate::descendo::socp::Trajectory;
    use crate::descendo::modes::Mode;
    use crate::descendo::terminal::{LANDING_TILT_MAX, TERMINAL_KVZ};

    const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    const PREVIOUS: Command = Command { thrust: 50e3, roll: PI, pitch: PI / 2.0, yaw: 0.0, separation: true };

    /// The steering turn limit: from the vertical (the previous command pitched 90°) a command
    /// 20° off is turned by 1° only, in the plane of the two, its length kept; within the limit
    /// the command is unchanged; an infinite limit (perfect attitude) never changes it.
    #[test]
    fn the_steering_command_turns_no_further_than_the_limit_from_the_previous_command() {
        let t = 20f64.to_radians();
        let dir = [2.0 * t.sin(), 0.0, 2.0 * t.cos()];
        let limited = turn_limited(&IDENTITY, &PREVIOUS, dir, 1f64.to_radians());
        let one = 1f64.to_radians();
        for (a, b) in limited.iter().zip([2.0 * one.sin(), 0.0, 2.0 * one.cos()]) {
            assert!((a - b).abs() < 1e-12, "{limited:?}");
        }
        assert_eq!(turn_limited(&IDENTITY, &PREVIOUS, dir, 25f64.to_radians()), dir);
        assert_eq!(turn_limited(&IDENTITY, &PREVIOUS, dir, f64::INFINITY), dir);
    }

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

    /// In the recovery burn's command: a plan asking for its thrust 20° off the vertical the
    /// previous command held, at 150 m/s base first 3 km up (≈ 10 kPa), is turned only by the
    /// closed-attitude limit (1° here); at 20 m/s (under 1 kPa, cold gas and TVC turn the stage
    /// there, not the air's moment) and in perfect attitude (no limit) it is flown as planned.
    #[test]
    fn above_1_kpa_the_closed_attitude_steering_command_turns_at_the_stages_rate() {
        let t = 20f64.to_radians();
        let p = plan(100.0, 200.0, [15.0 * t.sin(), 0.0, 15.0 * t.cos()], 3000.0, 5000.0);
        let at = |vz: f64| Nav { t: 110.0, r: [0.0, 0.0, 3000.0], v: [0.0, 0.0, vz], mass: 5000.0 };
        let previous = Command { thrust: 75e3, ..PREVIOUS };
        let closed = Settings { attitude_tau: 0.4, steering_turn_max: 1f64.to_radians(), ..Settings::default() };
        let fly = |s: &Settings, vz: f64| tilt_from_vertical(&recovery_command(s, Some(&p), false, &at(vz), 110.05, [0.0, 0.0, vz], &IDENTITY, &previous));
        assert!(closed.model.dynamic_pressure(&[0.0, 0.0, 3000.0], &[0.0, 0.0, -150.0]) > 5e3);
        assert!((fly(&closed, -150.0) - 1f64.to_radians()).abs() < 1e-9, "{}", fly(&closed, -150.0).to_degrees());
        assert!(fly(&Settings { steering_turn_max: f64::INFINITY, ..closed.clone() }, -150.0) > 5f64.to_radians());
        assert!(closed.model.dynamic_pressure(&[0.0, 0.0, 3000.0], &[0.0, 0.0, -20.0]) < 1e3);
        let unlimited = fly(&Settings { steering_turn_max: f64::INFINITY, ..closed.clone() }, -20.0);
        assert!(unlimited > 19f64.to_radians() && fly(&closed, -20.0) == unlimited, "{}", fly(&closed, -20.0).to_degrees());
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
        // the terminal descent nulling 1 m/s of horizontal speed: 2 m up (on the envelope, 2 m/s
        // down) it tilts by atan(K_v · 1 / (g + 2/τ)) ≈ 4.8°; 0.3 m up, capped at LANDING_TILT_MAX
        let p = plan(100.0, 110.0, [0.0, 0.0, 9.81], 0.0, 4600.0);
        let at = |h: f64| {
            let nav = Nav { t: 101.0, r: [0.0, 0.0, h], v: [-1.0, 0.0, -(h / s.sink_tau).max(s.v_td)], mass: 4600.0 };
            recovery_command(&s, Some(&p), false, &nav, 101.005, [0.0; 3], &IDENTITY, &PREVIOUS)
        };
        let (high, low) = (at(2.0), at(0.3));
        assert!(tilt_from_vertical(&high) > 4.0f64.to_radians(), "{}", tilt_from_vertical(&high).to_degrees());
        assert!((tilt_from_vertical(&low) - LANDING_TILT_MAX).abs() < 1e-9, "{}", tilt_from_vertical(&low).to_degrees());
    }

    /// Closed attitude, the terminal descent leaning into a steady push (g tan 10° = 1.73 m/s²,
    /// the unmodelled estimate; on the envelope the lean is atan(1.73 / (g + sink/τ))): 5 m up
    /// (3.3 s from touchdown on the envelope) perfect attitude commands the lean, 6.7°; closed
    /// attitude leans further, under the ramp's 11.5°, the upright drift's reference
    /// (`terminal::UprightDrift`) taking it upwind there; 1.1 m up (1.79 s) the ramp caps its 9.0° at 1.5° + 4°/s · 0.99 s = 5.45°; 0.6 m
    /// up (1.18 s), at 3.0°; below 0.5 m at LANDING_TILT_MAX. Perfect attitude leans in full down
    /// to 0.5 m. (The mission's latest touchdown 3 s on, which with its 2 s margin leaves the
    /// descent less time than even the normal envelope takes, so it flies that one,
    /// `terminal::descent_sink_tau`; with the time for it, a stage 0.6 m up sinking at v_td is on
    /// the gentle envelope, 1.2 s from touchdown, and the ramp is at 3.1°.)
    #[test]
    fn in_closed_attitude_the_lean_is_taken_out_on_a_ramp_before_touchdown() {
        let push = onboard::G0 * 10f64.to_radians().tan();
        let closed = Settings { attitude_tau: 0.4, unmodelled: [push, 0.0, 0.0], touchdown_latest: 118.0, ..Settings::default() };
        let perfect = Settings { attitude_tau: 0.0, ..closed.clone() };
        let p = plan(100.0, 110.0, [0.0, 0.0, 9.81], 0.0, 4600.0);
        let tilt = |s: &Settings, h: f64| {
            let nav = Nav { t: 115.0, r: [0.0, 0.0, h], v: [0.0, 0.0, -(h / s.sink_tau).max(s.v_td)], mass: 4600.0 };
            tilt_from_vertical(&recovery_command(s, Some(&p), false, &nav, 115.005, [0.0; 3], &IDENTITY, &PREVIOUS)).to_degrees()
        };
        let ramp = |h: f64| 1.5 + 4.0 * (1.0 + (2.0 * h).ln() - 0.8);
        assert!(tilt(&perfect, 5.0) > 6.5 && tilt(&closed, 5.0) > tilt(&perfect, 5.0) + 1.0 && tilt(&closed, 5.0) < ramp(5.0), "{} {}", tilt(&closed, 5.0), tilt(&perfect, 5.0));
        assert!((tilt(&closed, 1.1) - ramp(1.1)).abs() < 1e-9, "{} {}", tilt(&closed, 1.1), ramp(1.1));
        assert!((tilt(&closed, 0.6) - ramp(0.6)).abs() < 1e-9, "{} {}", tilt(&closed, 0.6), ramp(0.6));
        assert!((tilt(&closed, 0.4) - 1.5).abs() < 1e-9);
        assert!(tilt(&perfect, 0.6) > 9.0 && (tilt(&perfect, 0.4) - 1.5).abs() < 1e-9);
        let gentle = Settings { touchdown_latest: Settings::default().touchdown_latest, ..closed.clone() };
        let nav = Nav { t: 115.0, r: [0.0, 0.0, 0.6], v: [0.0, 0.0, -gentle.v_td], mass: 4600.0 };
        let c = recovery_command(&gentle, Some(&p), false, &nav, 115.005, [0.0; 3], &IDENTITY, &PREVIOUS);
        assert!((tilt_from_vertical(&c).to_degrees() - 3.1).abs() < 1e-9, "{}", tilt_from_vertical(&c).to_degrees());
    }

    #[test]
    fn after_t_f_the_terminal_descent_sinks_on_the_envelope() {
        let s = Settings::default();
        let p = plan(100.0, 110.0, [0.0, 0.0, 9.81], 0.0, 4600.0);
        // 10 m up after t_f, sinking at the envelope's h/τ = 10 m/s above the pad: the envelope's
        // own deceleration v/τ = 10 m/s² is flown, with gravity and the drag compensated
        let nav = Nav { t: 111.0, r: [0.0, 0.0, 10.0], v: [0.0, 0.0, -10.0], mass: 4600.0 };
        let c = recovery_command(&s, Some(&p), false, &nav, 111.005, [0.0; 3], &IDENTITY, &PREVIOUS);
        let d = s.model.drag_acceleration(&nav.r, &nav.v, nav.mass);
        let expected = 4600.0 * (onboard::G0 + 10.0 - d[2]);
        assert!((c.thrust - expected).abs() < 1e-6, "{} against {expected}", c.thrust);
        assert!(tilt_from_vertical(&c).abs() < 1e-12);
        // faster than the envelope: more thrust, by the vertical gain
        let fast = Nav { v: [0.0, 0.0, -12.0], ..nav };
        let c_fast = recovery_command(&s, Some(&p), false, &fast, 111.005, [0.0; 3], &IDENTITY, &PREVIOUS);
        let d = s.model.drag_acceleration(&fast.r, &fast.v, fast.mass);
        let expected = 4600.0 * (onboard::G0 + 12.0 + TERMINAL_KVZ * 2.0 - d[2]);
        assert!((c_fast.thrust - expected).abs() < 1e-6, "{} against {expected}", c_fast.thrust);
    }

    #[test]
    fn a_stage_overrunning_the_braking_envelope_on_its_plan_is_braked_by_the_law() {
        // a held plan idling the engine 30 m up while the stage falls at 59 m/s (the braking
        // envelope there: √(2 a_b 30) ≈ 52 m/s at 8800 kg and 600 kN): the law brakes at full
        // authority; at 25 m/s it keeps to the plan
        let s = Settings { thrust_max: 600e3, ..Settings::default() };
        let idle = s.thrust_min / 8800.0;
        let p = plan(100.0, 130.0, [0.0, 0.0, idle], 30.0, 8800.0);
        let fast = Nav { t: 110.0, r: [0.0, 0.0, 30.0], v: [0.0, 0.0, -59.0], mass: 8800.0 };
        assert!(overruns_braking(&s, &fast, &p));
        let c = recovery_command(&s, Some(&p), false, &fast, 110.005, fast.v, &IDENTITY, &PREVIOUS);
        assert!(c.thrust > 8800.0 * onboard::G0 * 2.0, "{}", c.thrust);
        let slow = Nav { v: [0.0, 0.0, -25.0], ..fast };
        assert!(!overruns_braking(&s, &slow, &p));
        let c = recovery_command(&s, Some(&p), false, &slow, 110.005, slow.v, &IDENTITY, &PREVIOUS);
        assert!((c.thrust - s.thrust_min).abs() < 1.0, "{}", c.thrust);
    }

    /// The overrun test judges the stage against its plan's own state: a stage falling at 83 m/s
    /// 200 m up on a plan that sinks as fast at the same height keeps the plan (a late, hard
    /// landing burn); the same stage 110 m below that plan (the plan's braking then too late for
    /// it) is handed to the law, as is one falling faster than the plan at its height.
    #[test]
    fn a_stage_below_its_plan_is_judged_by_the_braking_it_needs() {
        let s = Settings { thrust_max: 100e3, ..Settings::default() };
        let sinking = |h: f64, vz: f64| {
            let t: Vec<f64> = vec![100.0, 101.0, 102.0];
            let r: Vec<[f64; 3]> = t.iter().map(|&tk| [0.0, 0.0, h + vz * (tk - 101.0)]).collect();
            Plan::from_trajectory(&Trajectory { t, r, v: vec![[0.0, 0.0, vz]; 3], mass: vec![8800.0; 3], w: vec![[0.0; 3]; 3], sigma: vec![0.0; 3], lift: vec![[0.0; 3]; 3], virtual_control: 0.0 })
        };
        let stage = |h: f64, vz: f64| Nav { t: 101.0, r: [0.0, 0.0, h], v: [0.0, 0.0, vz], mass: 8800.0 };
        let on_plan = sinking(200.0, -83.0);
        // beyond 0.8 of the envelope at 200 m (√(2 a_b 200) ≈ 38 m/s at 100 kN)
        assert!(-stage(200.0, -83.0).v[2] > super::super::terminal::BRAKING_ONSET * (2.0 * super::super::terminal::braking_deceleration(&s, 8800.0) * 200.0).sqrt());
        assert!(!overruns_braking(&s, &stage(200.0, -83.0), &on_plan));
        assert!(overruns_braking(&s, &stage(90.0, -83.0), &on_plan));
        assert!(overruns_braking(&s, &stage(200.0, -110.0), &on_plan));
        // a stage above its plan needs less braking than the plan gives
        assert!(!overruns_braking(&s, &stage(230.0, -83.0), &on_plan));
    }

    /// The terminal modes latch: the stage of the test above, slowed to 25 m/s after the law
    /// took it over, stays on the law (it commands the envelope's thrust, not the plan's idle), and
    /// reports the terminal mode; a stage that never entered it keeps to the plan. A cut engine
    /// stays cut.
    #[test]
    fn the_terminal_law_keeps_the_stage_it_has_taken_and_a_cut_engine_stays_cut() {
        let s = Settings { thrust_max: 600e3, ..Settings::default() };
        let p = plan(100.0, 130.0, [0.0, 0.0, s.thrust_min / 8800.0], 30.0, 8800.0);
        let slow = Nav { t: 110.0, r: [0.0, 0.0, 30.0], v: [0.0, 0.0, -25.0], mass: 8800.0 };
        let fly = |held| recovery_command_in_mode(&s, Some(&p), false, &slow, 110.005, slow.v, &IDENTITY, &PREVIOUS, held);
        let (c, mode) = fly(Mode::FollowPlan);
        assert!((c.thrust - s.thrust_min).abs() < 1.0 && mode == Mode::PlanCoast, "{} {mode:?}", c.thrust);
        for held in [Mode::TerminalDescent, Mode::TerminalHover] {
            let (c, mode) = fly(held);
            assert!(matches!(mode, Mode::TerminalDescent | Mode::TerminalHover), "{mode:?}");
            assert!(c.thrust > 2.0 * s.thrust_min, "{}", c.thrust);
        }
        let (c, mode) = fly(Mode::EngineCut);
        assert_eq!((c.thrust, mode), (0.0, Mode::EngineCut));
    }

    #[test]
    fn a_slow_coast_is_flown_upright_a_fast_one_retrograde() {
        // the plan idling (minimum thrust, no steering) with the stage nearly hovering 220 m up,
        // drifting up and sideways at a few m/s: upright, not along the drift's opposite
        let s = Settings::default();
        let idle = s.thrust_min / 3500.0;
        let p = plan(100.0, 130.0, [0.0, 0.0, idle], 220.0, 3500.0);
        let v = [3.0, 4.0, 2.0];
        let nav = Nav { t: 105.0, r: [0.0, 0.0, 220.0], v, mass: 3500.0 };
        let c = recovery_command(&s, Some(&p), false, &nav, 105.005, v, &IDENTITY, &PREVIOUS);
        assert!((c.pitch - PI / 2.0).abs() < 1e-9, "pitch {}", c.pitch.to_degrees());
        // 5 km up, falling at 300 m/s along −x and −z (q ≈ 40 kPa, well inside the braking
        // envelope): retrograde, base first along −v
        let v = [-300.0, 0.0, -300.0];
        let c = recovery_command(&s, Some(&p), false, &Nav { v, r: [0.0, 0.0, 5000.0], ..nav }, 105.005, v, &IDENTITY, &PREVIOUS);
        // (the body axis at 45° elevation towards +x)
        assert!((c.pitch - PI / 4.0).abs() < 1e-9, "pitch {}", c.pitch.to_degrees());
    }

    #[test]
    fn a_stage_slower_than_the_envelope_after_its_plan_coasts_retrograde() {
        // the plan exhausted 1.7 km up, falling at 50 m/s (the envelope allows far more): the
        // law asks for no thrust, so the stage idles base first along its velocity, not broadside
        let s = Settings::default();
        let p = plan(100.0, 110.0, [0.0, 0.0, 9.81], 0.0, 3900.0);
        let nav = Nav { t: 111.0, r: [1200.0, 0.0, 1700.0], v: [0.0, 0.0, -50.0], mass: 3900.0 };
        let c = recovery_command(&s, Some(&p), false, &nav, 111.005, [0.0, 0.0, -50.0], &IDENTITY, &PREVIOUS);
        assert_eq!(c.thrust, s.thrust_min);
        assert!((c.pitch - PI / 2.0).abs() < 1e-9, "pitch {}", c.pitch.to_degrees());
    }
}
