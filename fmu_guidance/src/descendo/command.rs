//! The recovery-burn commands (spec/descendo.md §9) between guidance steps: thrust and attitude
//! from the accepted plan at every communication step, and the landing logic around it — the
//! tracked frozen plan, the upright touchdown, the engine cut-off of an engine that cannot hover,
//! and the terminal descent once the plan is exhausted. Plain Rust; the FMI adapter only calls
//! `recovery_command`.

use super::model::Nav;
use super::settings::{Settings, plan_frozen};
use super::ignition::IGNITION_LOGIC_THRUST_MIN;
use super::lut::{Plan, allocate_thrust_and_attitude};
use super::modes::Mode;
use super::socp::COAST_THRUST_FACTOR;
use crate::vec3::norm;
use crate::onboard;
use crate::command::{Command, retrograde_pitch};
use std::f64::consts::PI;

/// Tracking of the frozen plan by an engine that cannot hover (the ignition logic; one that can
/// flies the terminal descent law instead): position and velocity gains [1/s², 1/s] and the largest position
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

/// Terminal descent law (`terminal_acceleration`), flown once the plan is frozen (below 20 m or
/// within 2 s of t_f) or exhausted: vertical-speed gain [1/s], horizontal velocity gain [1/s] and
/// position time constant [s] (v_ref = −r_h/τ_p), the horizontal speed allowed per metre of height
/// [1/s] and the largest tilt [rad]. Assumed, from the ≈ 4.7 s the law flies from the 20 m
/// hand-over: the vertical loop four times faster than the 1 s envelope (the plant's thrust
/// follows its command within a communication step); the horizontal position loop τ_p = 1.5 s,
/// three time constants in that descent, around a velocity loop three times faster (K_v = 2 s⁻¹); horizontal speed towards the pad at most h/5 per second, so the stage arrives with the
/// horizontal speed nulled (never traded for position near the ground).
pub const TERMINAL_KVZ: f64 = 4.0;
pub const TERMINAL_KV: f64 = 2.0;
pub const TERMINAL_POSITION_TAU_S: f64 = 1.5;
pub const TERMINAL_VH_PER_M: f64 = 0.2;
pub const TERMINAL_TILT_MAX: f64 = 20.0 * PI / 180.0;
/// Bounded hover of the terminal descent law: while the stage is more than HOVER_RADIUS from the
/// pad, the sink envelope ends at HOVER_HEIGHT instead of the pad, so the horizontal error can be
/// flown out (at up to `hover_speed`, 10 m/s, where the descent's h/5 cap allows 2 m/s); then
/// the stage descends whatever the error. The hover lasts while the propellant left (onboard dry mass) is over
/// TERMINAL_HOVER_RESERVE_KG (a pad out of the propellant's reach is still flown towards, so the
/// stage lands as near it as it can): until TERMINAL_HOVER_MIN_S after
/// t_f, and on to TERMINAL_HOVER_MAX_S while the stage still closes on the pad at
/// TERMINAL_HOVER_CLOSING_M_S or more. Assumed: 0.5 m, half the precision radius of DESIGN.md §8;
/// 10 m, where h/5 allows 2 m/s; a reserve of 300 kg, the descent from the hover height (≈ 10 s at
/// the hover's m/Isp ≈ 16 kg/s) and 3σ of the dry mass the onboard model does not know (165 kg);
/// 10 s, the first bound (room for 20 m); 0.5 m/s, a quarter of the speed cap, so a stage the law
/// holds off the pad (its horizontal loop has no integral action: seen, rtls_full run 58 held
/// 0.7 m off at rest by a wind-estimate error until the simulation ended, no touchdown) descends
/// after 10 s, as one whose last metre closes slowly; 60 s, the longest any hover lasts; and
/// always TERMINAL_HOVER_DESCENT_S before the mission's end. Without a hover the law can fly out only ≈ h₀τ/5 = 4 m from the 20 m hand-over (seen:
/// 13 m off at the hand-over in the Kourou wind, 10.4 m at touchdown). With a fixed 10 s (its
/// first bound, room for 20 m), severe turbulence in the last kilometre left stages 30–55 m off
/// at the hover's start, closing at 1.9 m/s when the 10 s ran out and touching down 13–35 m off
/// (rtls_full 11, rtls_recovery 216, drl_recovery 85, 147, 255) with 1.3–5.7 t of propellant left.
/// An engine that cannot hover (the ignition logic) does not.
/// Nor does a stage already below LANDING_UPRIGHT_HEIGHT: there it is committed to touch down
/// (its tilt is capped at 1.5° and the h/5 cap allows it no horizontal speed, so a hover could
/// not fly out the error, only wait while the ground wind pushes it; seen in severe turbulence:
/// 0.54 m off at 5 cm, a hover at 1–15 cm for 4 s drifting to 3.7 m and 1.02 m/s).
pub const TERMINAL_HOVER_RADIUS_M: f64 = 0.5;
pub const TERMINAL_HOVER_HEIGHT_M: f64 = 10.0;
pub const TERMINAL_HOVER_RESERVE_KG: f64 = 300.0;
pub const TERMINAL_HOVER_MIN_S: f64 = 10.0;
pub const TERMINAL_HOVER_CLOSING_M_S: f64 = 0.5;
pub const TERMINAL_HOVER_MAX_S: f64 = 60.0;
/// The hover ends this long before the mission's latest touchdown (`Settings::touchdown_latest`,
/// `gui.touchdown_latest`) whatever the error, so the stage is down by then [s].
/// Assumed: 10 s, twice the descent from the hover height on the envelope (τ ln(h_hover/(v_td τ))
/// ≈ 3 s to 0.5 m, then 1 s at v_td). Seen without: rtls_recovery run 216 (C_A × ρ 1.41, t_f
/// moved to ≈ 412 s), 154 m off at the hover's start with 1.7 t left, hovered on past the
/// scenario's 450 s end and never touched down.
pub const TERMINAL_HOVER_DESCENT_S: f64 = 10.0;

/// The horizontal speed towards the pad the bounded hover allows at a distance `r_h` [m/s]: at
/// most TERMINAL_HOVER_SPEED_M_S, and no more than it can brake from over `r_h` at
/// TERMINAL_HOVER_BRAKING of the horizontal acceleration the largest tilt gives in a hover,
/// √(2 a r_h) with a = TERMINAL_HOVER_BRAKING · g tan(TERMINAL_TILT_MAX). Held at the hover
/// height, the stage need not null its horizontal speed as near the ground (the descent's h/5
/// per second); with h/5 alone the hover crawled at 2 m/s, and a stage 150–450 m off at its start
/// (the last kilometre's plans rejected in severe wind) was still 100–320 m off with 1–5 t of
/// propellant when the mission's time ran out (rtls_recovery 216, drl_full 52).
pub fn hover_speed(r_h: f64) -> f64 {
    let a = TERMINAL_HOVER_BRAKING * onboard::G0 * TERMINAL_TILT_MAX.tan();
    (2.0 * a * r_h.max(0.0)).sqrt().min(TERMINAL_HOVER_SPEED_M_S)
}

/// The horizontal speed the hover allows at a distance `r_h` and height `h` [m/s]: `hover_speed`
/// at the hover height and above, the descent's h/5 from TERMINAL_HOVER_SPEED_BAND_M below it
/// down, blended linearly between, so a stage that has sunk near the ground (climbing back to
/// the hover height) still nulls its horizontal speed there rather than trading it for position.
pub fn hover_speed_at(r_h: f64, h: f64) -> f64 {
    let descent = TERMINAL_VH_PER_M * h;
    let f = ((h - (TERMINAL_HOVER_HEIGHT_M - TERMINAL_HOVER_SPEED_BAND_M)) / TERMINAL_HOVER_SPEED_BAND_M).clamp(0.0, 1.0);
    descent + f * (hover_speed(r_h) - descent).max(0.0)
}

/// See `hover_speed_at`. Assumed: 5 m, half the hover height.
pub const TERMINAL_HOVER_SPEED_BAND_M: f64 = 5.0;

/// See `hover_speed`. Assumed: 10 m/s, stopped within 28 m and 5.6 s at the braking
/// acceleration, under the descent's 4 s from the hover height once the hover ends; a half of
/// the tilt's acceleration for braking, the other half for the velocity loop's corrections.
pub const TERMINAL_HOVER_SPEED_M_S: f64 = 10.0;
/// Share of the hover tilt's horizontal acceleration `hover_speed` brakes with [-] (see there).
pub const TERMINAL_HOVER_BRAKING: f64 = 0.5;

/// Share of the terminal thrust authority (over gravity) the envelope's constant-deceleration part
/// uses [-]. Assumed: a half, the other half for the feedback and the horizontal correction; it
/// shapes only descents that arrive faster than √(2 a_b h) (the nominal hand-over, 20 m up at
/// ≈ 20 m/s, is on the exponential part), and the landing without a plan.
pub const BRAKING_FRACTION: f64 = 0.5;

/// The terminal descent law may command up to this factor times the plan's thrust bound
/// (gui.thrust_max), the engine permitting. Assumed: 1.5, so the plans keep a third of the
/// feedback's authority in reserve: a fuel-optimal plan brakes at its bound in the last seconds,
/// and a stage that meets a little less deceleration than planned (thrust tilted to correct the
/// cross-range, a drag or thrust error) arrives at the hand-over faster than the bound can stop
/// (seen in the Kourou wind: 20 m up at −45 m/s, touchdown at −2.3 m/s with the bound at 300 kN).
pub const TERMINAL_THRUST_FACTOR: f64 = 1.5;

/// The braking deceleration of the terminal envelope's upper part [m/s²]: BRAKING_FRACTION of
/// what the terminal thrust bound leaves over gravity at the mass `mass`.
pub fn braking_deceleration(s: &Settings, mass: f64) -> f64 {
    (BRAKING_FRACTION * (TERMINAL_THRUST_FACTOR * s.thrust_max / mass - onboard::G0)).max(0.5)
}

/// Whether a stage at (h, v_z) without a plan must hand over to the terminal law: faster than
/// BRAKING_ONSET of the law's envelope (its braking and its exponential part). Below 1, so the law, which throttles down while
/// the stage is slower than its envelope, is already in charge when the envelope is reached (with
/// the test on the envelope itself the command chattered between coast and full thrust every
/// step, half the braking, and the stage hit the ground at −5.8 m/s).
pub fn must_brake(s: &Settings, nav: &Nav) -> bool {
    let envelope = (nav.r[2].max(0.0) / s.sink_tau).min(braking_envelope(s, nav)).max(s.v_td);
    -nav.v[2] > BRAKING_ONSET * envelope
}

/// See `must_brake`. Assumed: 0.8.
pub const BRAKING_ONSET: f64 = 0.8;

/// Whether a stage flying a plan falls faster than BRAKING_ONSET of the terminal law's braking
/// envelope √(2 a_b h): the plan, held through rejected steps and flown open loop, would take it
/// into the ground faster than the law can stop it from the 20 m hand-over, so the law takes
/// over now (an engine that can hover; spec/descendo.md §16: the terminal phase must always finish
/// soft). Seen: the Kourou-wind DRL, 99 of 106 steps rejected, the stage 30 m up at −59 m/s on
/// its stale plan, the law braking from 19 m, touchdown at −3.65 m/s; 51 drl_full runs hit the
/// ground harder. Only the braking part of the envelope, not h/τ: a plan on its nominal approach
/// (20 m/s at the 20 m hand-over, ≈ 50 m/s at 100 m against ≥ 95 m/s here) keeps flying.
pub fn overruns_braking(s: &Settings, nav: &Nav) -> bool {
    -nav.v[2] > BRAKING_ONSET * braking_envelope(s, nav)
}

/// The braking part of the terminal law's sink envelope, √(2 a_b h) [m/s] at the stage's height.
fn braking_envelope(s: &Settings, nav: &Nav) -> f64 {
    (2.0 * braking_deceleration(s, nav.mass) * nav.r[2].max(0.0)).sqrt()
}

/// The terminal law's horizontal velocity gain [1/s] and position time constant [s]: K_V and τ_p,
/// each slowed by the factor 1 + 3 K_V τ_a for an attitude loop of response time τ_a
/// (`Settings::attitude_tau`), so the velocity loop stays a factor three below the attitude loop
/// that tilts the thrust for it, and the position loop below the velocity loop (perfect attitude:
/// unchanged). Seen without: a stage in closed attitude hovering 10 m up with its attitude
/// swinging ±20° at 0.5 Hz, the commanded tilt reversing every second.
pub fn terminal_horizontal_gains(s: &Settings) -> (f64, f64) {
    let slow = 1.0 + 3.0 * TERMINAL_KV * s.attitude_tau.max(0.0);
    (TERMINAL_KV / slow, TERMINAL_POSITION_TAU_S * slow)
}

/// The thrust [N] that realises the terminal law's acceleration `a` [m/s², RP frame]: m |a|, or,
/// where the body axis is measured (closed attitude), the thrust whose vertical part along that
/// axis is m a_z (the axis lags the command; sized on |a| a tilted stage would sink or climb off
/// the law's envelope: seen hovering with 20° of tilt error), the axis taken at most 30° from the
/// vertical for the sizing.
pub fn terminal_thrust(s: &Settings, nav: &Nav, a: &[f64; 3]) -> f64 {
    match s.body_axis {
        Some(b) if s.attitude_tau > 0.0 => nav.mass * a[2] / b[2].max(TERMINAL_SIZING_TILT_MAX.cos()),
        _ => nav.mass * norm(a),
    }
}

/// The largest tilt of the measured axis the terminal thrust is sized on [rad] (assumed: 30°,
/// beyond which 1/cos grows fast and the stage is tumbling, not tilting).
pub const TERMINAL_SIZING_TILT_MAX: f64 = 30.0 * PI / 180.0;

/// Whether the terminal descent law hovers at its height (TERMINAL_HOVER_HEIGHT_M) to fly out a
/// horizontal error: an engine that can hover, more than TERMINAL_HOVER_RADIUS_M off, above the
/// upright height, with more than TERMINAL_HOVER_RESERVE_KG of propellant, within the hover's time
/// (to t_f + TERMINAL_HOVER_MIN_S, on to t_f + TERMINAL_HOVER_MAX_S while closing on the pad at
/// TERMINAL_HOVER_CLOSING_M_S or more, and TERMINAL_HOVER_DESCENT_S before the latest touchdown).
pub fn terminal_hover(s: &Settings, nav: &Nav) -> bool {
    let h = nav.r[2].max(0.0);
    let r_h = nav.r[0].hypot(nav.r[1]);
    let closing = -(nav.r[0] * nav.v[0] + nav.r[1] * nav.v[1]) / r_h.max(1e-9);
    let in_time = (nav.t < s.t_f + TERMINAL_HOVER_MIN_S || (nav.t < s.t_f + TERMINAL_HOVER_MAX_S && closing >= TERMINAL_HOVER_CLOSING_M_S)) && nav.t + TERMINAL_HOVER_DESCENT_S < s.touchdown_latest;
    s.thrust_min < IGNITION_LOGIC_THRUST_MIN && r_h > TERMINAL_HOVER_RADIUS_M && in_time && h >= LANDING_UPRIGHT_HEIGHT && nav.mass - s.dry_mass > TERMINAL_HOVER_RESERVE_KG
}

/// The thrust acceleration [m/s², RP frame] of the terminal descent law: the vertical speed on
/// the envelope −max(v_td, h/τ) (or, during the bounded hover, −max(0, (h − h_hover)/τ)) (with its own deceleration −v_z/τ fed forward), the horizontal
/// velocity towards −r_h/τ_p capped at TERMINAL_VH_PER_M · h, gravity and the onboard
/// drag compensated, the tilt at most TERMINAL_TILT_MAX.
pub fn terminal_acceleration(s: &Settings, nav: &Nav) -> [f64; 3] {
    let h = nav.r[2].max(0.0);
    let r_h = nav.r[0].hypot(nav.r[1]);
    let hover = terminal_hover(s, nav);
    // the envelope's floor: the pad, or the hover height while the error is flown out
    let (floor, v_floor) = if hover { (TERMINAL_HOVER_HEIGHT_M, 0.0) } else { (0.0, s.v_td) };
    let above = (h - floor).max(0.0);
    // the envelope: the exponential approach above/τ near the floor, a constant braking
    // deceleration √(2 a_b above) higher up (where above/τ would ask for more than the engine has)
    let a_b = braking_deceleration(s, nav.mass);
    let (exponential, braking) = (above / s.sink_tau, (2.0 * a_b * above).sqrt());
    let sink = exponential.min(braking).max(v_floor);
    let feed_forward = if sink <= v_floor { 0.0 } else if exponential <= braking { -nav.v[2] / s.sink_tau } else { a_b * (-nav.v[2]).max(0.0) / sink };
    let a_z = feed_forward + TERMINAL_KVZ * (-sink - nav.v[2]);
    let v_ref_max = if hover { hover_speed_at(r_h, h) } else { TERMINAL_VH_PER_M * h };
    let (kv, position_tau) = terminal_horizontal_gains(s);
    let v_ref_scale = if r_h / position_tau > v_ref_max { v_ref_max / (r_h / position_tau) } else { 1.0 };
    let v_ref: [f64; 2] = std::array::from_fn(|i| -nav.r[i] / position_tau * v_ref_scale);
    let d = s.model.drag_acceleration(&nav.r, &nav.v, nav.mass);
    let a: [f64; 3] = [kv * (v_ref[0] - nav.v[0]) - d[0], kv * (v_ref[1] - nav.v[1]) - d[1], (onboard::G0 + a_z - d[2]).max(0.0)];
    let side = a[0].hypot(a[1]);
    let side_max = a[2] * TERMINAL_TILT_MAX.tan();
    let k = if side > side_max { side_max / side } else { 1.0 };
    [a[0] * k, a[1] * k, a[2]]
}

/// The command for the interval whose middle is `t_cmd`, from the navigated state `nav` (RP frame,
/// at the communication point), the accepted plan, whether the landing burn is committed (coast-arc
/// planning, `ignition::Burns::landing`), the LP-frame velocity (for the retrograde attitude), the
/// RP → LP rotation and the previous command (whose attitude is held where the thrust direction
/// leaves it undefined).
#[allow(clippy::too_many_arguments)]
pub fn recovery_command(s: &Settings, plan: Option<&Plan>, landing_burn: bool, nav: &Nav, t_cmd: f64, v_lp: [f64; 3], c_lr: &[[f64; 3]; 3], previous: &Command) -> Command {
    recovery_command_in_mode(s, plan, landing_burn, nav, t_cmd, v_lp, c_lr, previous).0
}

/// [`recovery_command`] and the command mode it flies (descendo::modes, `gui.mode`).
#[allow(clippy::too_many_arguments)]
pub fn recovery_command_in_mode(s: &Settings, plan: Option<&Plan>, landing_burn: bool, nav: &Nav, t_cmd: f64, v_lp: [f64; 3], c_lr: &[[f64; 3]; 3], previous: &Command) -> (Command, Mode) {
    // Aerodynamics act on the air-relative velocity (the assumed wind, OnboardModel::wind): the
    // retrograde attitude of a coast and the normal force of a tilted stage.
    let w_lp = onboard::apply(c_lr, &s.model.wind);
    let v_lp = [v_lp[0] - w_lp[0], v_lp[1] - w_lp[1], v_lp[2] - w_lp[2]];
    let v_air = s.model.air_relative(&nav.v);
    // Engine cut-off with the ignition logic (an engine that may not throttle below the stage's
    // weight): once a free fall from here meets the ground at ≤ CUTOFF_IMPACT_SPEED, the engine
    // is shut down, as a landing-leg contact switch would (at its minimum thrust the stage would
    // otherwise climb away from a burn that stops it just above the pad). The impact speed of the
    // fall stays the same as it falls, so the command holds.
    let ignition_logic = s.thrust_min >= IGNITION_LOGIC_THRUST_MIN;
    let impact_speed = (nav.v[2] * nav.v[2] + 2.0 * onboard::G0 * nav.r[2].max(0.0)).sqrt();
    if ignition_logic && landing_burn && impact_speed <= CUTOFF_IMPACT_SPEED {
        return (Command { thrust: 0.0, ..*previous }, Mode::EngineCut);
    }
    match plan {
        // The plan frozen (an engine that can hover) or exhausted without touchdown: the terminal
        // descent law, the stage's state fed back (no replan corrects the open-loop drift here).
        Some(plan) if t_cmd > plan.touchdown_time() || (!ignition_logic && (plan_frozen(s, nav) || overruns_braking(s, nav))) => {
            let a = terminal_acceleration(s, nav);
            let mode = if terminal_hover(s, nav) { Mode::TerminalHover } else { Mode::TerminalDescent };
            // A stage slower than the law's envelope (a plan exhausted high up): no thrust wanted,
            // so it coasts retrograde, base first, until the envelope reaches it (without an
            // attitude to realise, the thrust direction would be undefined; seen: pitch 0, the
            // stage falling broadside from 1.7 km).
            if a[2] <= 0.0 && !ignition_logic {
                return (coast_command(s, c_lr, previous, s.thrust_min, v_lp, s.model.dynamic_pressure(&nav.r, &nav.v)), mode);
            }
            let wanted = terminal_thrust(s, nav, &a);
            // An engine that cannot throttle below the law's thrust would climb away: it is cut
            // (the plan is exhausted at the pad; seen: a 60 kN stage stopped 4 cm above the pad,
            // at t_f, and climbed back on its minimum thrust).
            if ignition_logic && wanted < s.thrust_min {
                return (Command { thrust: 0.0, ..*previous }, Mode::EngineCut);
            }
            let thrust = wanted.clamp(s.thrust_min, TERMINAL_THRUST_FACTOR * s.thrust_max);
            (burn_command(c_lr, previous, thrust, a, nav.r[2]), mode)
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
            // tilted with it (seen: 9° of tilt at 14 m/s in severe turbulence, 2 m/s at touchdown).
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
            let (thrust, dir_rp) = allocate_thrust_and_attitude(force, v_air, lateral, tilt_limit);
            let thrust = if engine_off { 0.0 } else { thrust.clamp(s.thrust_min, s.thrust_max) };
            (burn_command(c_lr, previous, thrust, dir_rp, nav.r[2]), if frozen { Mode::FrozenTrack } else { Mode::FollowPlan })
        }
        // No accepted plan (the pad out of reach of every plan so far): coast retrograde with the
        // engine off until the stage must brake, then land where it can on the terminal descent
        // law, steering towards the pad within its tilt limit (never a crash for want of a plan).
        None if !ignition_logic && must_brake(s, nav) => {
            let a = terminal_acceleration(s, nav);
            let thrust = terminal_thrust(s, nav, &a).clamp(s.thrust_min, TERMINAL_THRUST_FACTOR * s.thrust_max);
            (burn_command(c_lr, previous, thrust, a, nav.r[2]), Mode::PlanFreeBraking)
        }
        None => (Command { thrust: 0.0, ..coast_command(s, c_lr, previous, 0.0, v_lp, s.model.dynamic_pressure(&nav.r, &nav.v)) }, Mode::PlanFreeCoast),
    }
}


/// A coast at the thrust `thrust`: retrograde (α_eff = 180°, from the LP-frame air-relative
/// velocity `v_lp`) where the dynamic pressure `q` [Pa] makes the attitude an aerodynamic matter
/// (above `incidence_min_q`, as the plans' incidence limit), upright (base down, along the pad's
/// vertical) where it does not: the retrograde direction of a slow stage is the wind's or a
/// gust's, any direction at all while it hovers (seen: 220 m up at 5 m/s, the body commanded
/// from 82° to −5° of pitch and back within a second, pushing it 8 m/s sideways).
fn coast_command(s: &Settings, c_lr: &[[f64; 3]; 3], previous: &Command, thrust: f64, v_lp: [f64; 3], q: f64) -> Command {
    if q > s.incidence_min_q {
        Command { thrust, roll: PI, pitch: retrograde_pitch(v_lp, previous.pitch), yaw: 0.0, separation: true }
    } else {
        burn_command(c_lr, previous, thrust, [0.0, 0.0, 1.0], f64::INFINITY)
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
        assert!(overruns_braking(&s, &fast));
        let c = recovery_command(&s, Some(&p), false, &fast, 110.005, fast.v, &IDENTITY, &PREVIOUS);
        assert!(c.thrust > 8800.0 * onboard::G0 * 2.0, "{}", c.thrust);
        let slow = Nav { v: [0.0, 0.0, -25.0], ..fast };
        assert!(!overruns_braking(&s, &slow));
        let c = recovery_command(&s, Some(&p), false, &slow, 110.005, slow.v, &IDENTITY, &PREVIOUS);
        assert!((c.thrust - s.thrust_min).abs() < 1.0, "{}", c.thrust);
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

    /// Far from the pad the law holds at the hover height until TERMINAL_HOVER_MIN_S after t_f
    /// (on to TERMINAL_HOVER_MAX_S while it closes on the pad), or until the propellant would not
    /// cover the error and the reserve, or TERMINAL_HOVER_DESCENT_S before the mission's end,
    /// then descends: 10 m up
    /// and 5 m off, at rest, it asks for the weight (plus the horizontal push) before the deadline
    /// and for less than the weight after it; on the pad's axis it descends.
    #[test]
    fn the_terminal_descent_hovers_a_bounded_time_to_fly_out_the_error() {
        let s = Settings::default();
        let at = |x: f64, t: f64| terminal_acceleration(&s, &Nav { t, r: [x, 0.0, TERMINAL_HOVER_HEIGHT_M], v: [0.0; 3], mass: 4600.0 });
        let hover = at(5.0, s.t_f + 1.0);
        assert!((hover[2] - onboard::G0).abs() < 1e-9, "{hover:?}");
        assert!(hover[0] < 0.0, "{hover:?}");
        let late = at(5.0, s.t_f + TERMINAL_HOVER_MAX_S + 0.1);
        assert!(late[2] < onboard::G0 - 1.0, "{late:?}");
        let centred = at(0.1, s.t_f + 1.0);
        assert!(centred[2] < onboard::G0 - 1.0, "{centred:?}");
        // 40 m off, 30 s into the hover and closing at 1.9 m/s: it goes on while the propellant
        // left is over the reserve (4600 kg: 1850 kg left; and 200 m off with 450 kg, which does
        // not fly out the error, 100 s at the hover's 16 kg/s: it still flies towards the pad),
        // not when the stage is nearly dry (3000 kg: 250 kg left), nor when it no longer closes
        // on the pad
        let far = |x: f64, mass: f64, vx: f64| terminal_acceleration(&s, &Nav { t: s.t_f + 30.0, r: [x, 0.0, TERMINAL_HOVER_HEIGHT_M], v: [vx, 0.0, 0.0], mass });
        assert!((far(40.0, 4600.0, -1.9)[2] - onboard::G0).abs() < 1e-9, "{:?}", far(40.0, 4600.0, -1.9));
        assert!((far(200.0, 3200.0, -1.9)[2] - onboard::G0).abs() < 1e-9, "{:?}", far(200.0, 3200.0, -1.9));
        assert!(far(40.0, 3000.0, -1.9)[2] < onboard::G0 - 1.0, "{:?}", far(40.0, 3000.0, -1.9));
        assert!(far(40.0, 4600.0, -0.2)[2] < onboard::G0 - 1.0, "{:?}", far(40.0, 4600.0, -0.2));
        // closing on the pad at 5 m/s, hovering: 200 m off it speeds up (the hover's 10 m/s, not
        // the descent's h/5 = 2 m/s), 5 m off it brakes (√(2 a r) = 4.2 m/s)
        let closing = |x: f64| terminal_acceleration(&s, &Nav { t: s.t_f + 1.0, r: [x, 0.0, TERMINAL_HOVER_HEIGHT_M], v: [-5.0, 0.0, 0.0], mass: 4600.0 });
        assert!(closing(200.0)[0] < -1.0 && closing(5.0)[0] > 0.5, "{:?} {:?}", closing(200.0), closing(5.0));
        assert!((hover_speed(200.0) - TERMINAL_HOVER_SPEED_M_S).abs() < 1e-12 && (hover_speed(5.0) - (2.0 * 0.5 * onboard::G0 * TERMINAL_TILT_MAX.tan() * 5.0).sqrt()).abs() < 1e-12);
        // the hover's speed at its height, the descent's h/5 near the ground
        assert!((hover_speed_at(200.0, TERMINAL_HOVER_HEIGHT_M) - TERMINAL_HOVER_SPEED_M_S).abs() < 1e-12 && (hover_speed_at(200.0, 2.0) - TERMINAL_VH_PER_M * 2.0).abs() < 1e-12);
        // the latest touchdown 15 s after t_f: the same stage hovers 1 s after t_f, not 6 s after
        // (TERMINAL_HOVER_DESCENT_S before the end), even within the first 10 s
        let ending = Settings { touchdown_latest: s.t_f + 15.0, ..Settings::default() };
        let at_end = |t: f64| terminal_acceleration(&ending, &Nav { t, r: [5.0, 0.0, TERMINAL_HOVER_HEIGHT_M], v: [0.0; 3], mass: 4600.0 });
        assert!((at_end(s.t_f + 1.0)[2] - onboard::G0).abs() < 1e-9, "{:?}", at_end(s.t_f + 1.0));
        assert!(at_end(s.t_f + 6.0)[2] < onboard::G0 - 1.0, "{:?}", at_end(s.t_f + 6.0));
    }

    /// Below the upright height the stage is committed to touch down: 0.6 m off the pad's axis
    /// and 5 cm up, at rest, before the hover deadline, the law asks for less than the weight (it
    /// sinks at v_td), where 1 m up it hovers.
    #[test]
    fn below_the_upright_height_the_terminal_descent_does_not_hover() {
        let s = Settings::default();
        let at = |h: f64| terminal_acceleration(&s, &Nav { t: s.t_f + 1.0, r: [0.6, 0.0, h], v: [0.0; 3], mass: 4600.0 });
        let low = at(0.05);
        let d = s.model.drag_acceleration(&[0.6, 0.0, 0.05], &[0.0; 3], 4600.0);
        assert!((low[2] - (onboard::G0 - TERMINAL_KVZ * s.v_td - d[2])).abs() < 1e-9, "{low:?}");
        let high = at(1.0);
        assert!((high[2] - onboard::G0).abs() < 1e-6, "{high:?}");
    }

    /// Near the ground the horizontal speed is nulled, not traded for position: 2 m up and 20 m
    /// from the pad, the law asks for at most 0.2 h = 0.4 m/s towards the pad (0.8 m/s² with
    /// K_v = 2/s), where 40 m up and 5 m off it asks for the uncapped r_h/τ_p = 3.3 m/s.
    #[test]
    fn the_terminal_descent_does_not_trade_height_for_position() {
        let s = Settings::default();
        // on the envelope (v_z = −h/τ), no horizontal speed
        let at = |x: f64, h: f64| terminal_acceleration(&s, &Nav { t: 0.0, r: [x, 0.0, h], v: [0.0, 0.0, -h / s.sink_tau], mass: 4600.0 });
        let (low, high) = (at(20.0, 2.0), at(5.0, 40.0));
        assert!((low[0] + TERMINAL_KV * TERMINAL_VH_PER_M * 2.0).abs() < 1e-9, "{low:?}");
        assert!((high[0] + TERMINAL_KV * 5.0 / TERMINAL_POSITION_TAU_S).abs() < 1e-9, "{high:?}");
    }

    /// In closed attitude (τ_a = 0.4 s) the horizontal loops are slowed by 1 + 3 K_V τ_a = 3.4:
    /// 40 m up and 5 m off at rest the law asks for K_V/3.4 · 5 m/(3.4 τ_p); perfect attitude is
    /// unchanged.
    #[test]
    fn an_attitude_lag_slows_the_terminal_horizontal_loops() {
        let perfect = Settings::default();
        assert_eq!(terminal_horizontal_gains(&perfect), (TERMINAL_KV, TERMINAL_POSITION_TAU_S));
        let s = Settings { attitude_tau: 0.4, ..Settings::default() };
        let slow = 1.0 + 3.0 * TERMINAL_KV * 0.4;
        let (kv, tau) = terminal_horizontal_gains(&s);
        assert!((kv - TERMINAL_KV / slow).abs() < 1e-12 && (tau - TERMINAL_POSITION_TAU_S * slow).abs() < 1e-12);
        let a = terminal_acceleration(&s, &Nav { t: 0.0, r: [5.0, 0.0, 40.0], v: [0.0, 0.0, -40.0 / s.sink_tau], mass: 4600.0 });
        assert!((a[0] + kv * 5.0 / tau).abs() < 1e-9, "{a:?}");
    }

    /// The terminal thrust on a measured axis tilted 20° from the vertical: m a_z / cos 20°, so
    /// the vertical part is the law's; past 30° it is sized at 30°; without an axis m |a|.
    #[test]
    fn the_terminal_thrust_is_sized_on_the_measured_axis() {
        let nav = Nav { t: 0.0, r: [0.0, 0.0, 10.0], v: [0.0; 3], mass: 4600.0 };
        let a = [1.0, 0.0, 9.0];
        let t = 20f64.to_radians();
        let s = Settings { attitude_tau: 0.4, body_axis: Some([t.sin(), 0.0, t.cos()]), ..Settings::default() };
        assert!((terminal_thrust(&s, &nav, &a) - 4600.0 * 9.0 / t.cos()).abs() < 1e-6);
        let t = 50f64.to_radians();
        let s = Settings { body_axis: Some([t.sin(), 0.0, t.cos()]), ..s };
        assert!((terminal_thrust(&s, &nav, &a) - 4600.0 * 9.0 / TERMINAL_SIZING_TILT_MAX.cos()).abs() < 1e-6);
        let perfect = Settings { attitude_tau: 0.0, ..s };
        assert!((terminal_thrust(&perfect, &nav, &a) - 4600.0 * norm(&a)).abs() < 1e-9);
    }
}
