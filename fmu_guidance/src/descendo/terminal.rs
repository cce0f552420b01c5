//! The terminal policy of the recovery burn (spec/descendo.md §16: "the terminal phase must always
//! finish soft"): the terminal descent law the stage flies once its plan is frozen (below 20 m or
//! within 2 s of t_f), exhausted, or overrun, or without any plan once it must brake; and its
//! bounded hover, which holds the stage at a height to fly out a horizontal error while time and
//! propellant allow. Incident histories behind the values: docs/descendo_notes.md.

use super::ignition::IGNITION_LOGIC_THRUST_MIN;
use super::ladder::T_F_TERMINAL_S;
use super::lut::Plan;
use super::model::Nav;
use super::settings::Settings;
use crate::onboard;
use crate::vec3::norm;
use std::f64::consts::PI;

/// The terminal law's loops, shaped on the ≈ 4.7 s it flies from the 20 m hand-over: the
/// vertical-speed gain [1/s], four times faster than the 1 s sink envelope (`SINK_TAU_S`; the
/// plant's thrust follows its command within a communication step).
pub const TERMINAL_KVZ: f64 = 4.0;
/// The horizontal position loop's time constant τ_p [s] (v_ref = −r_h/τ_p): three time constants
/// in the descent from the hand-over.
pub const TERMINAL_POSITION_TAU_S: f64 = 1.5;
/// The factor between nested loops [-]: the horizontal velocity loop K_v = 3/τ_p, and below the
/// attitude loop that tilts the thrust for it by the same factor (`terminal_horizontal_gains`).
pub const LOOP_SEPARATION: f64 = 3.0;
/// The horizontal velocity gain K_v = LOOP_SEPARATION / τ_p [1/s].
pub const TERMINAL_KV: f64 = LOOP_SEPARATION / TERMINAL_POSITION_TAU_S;
/// The horizontal speed towards the pad allowed per metre of height [1/s]: h/5 per second, so the
/// stage arrives with its horizontal speed nulled, never traded for position near the ground.
pub const TERMINAL_VH_PER_M: f64 = 0.2;
/// The terminal law's largest tilt [rad].
pub const TERMINAL_TILT_MAX: f64 = 20.0 * PI / 180.0;
/// The largest tilt of the measured axis the terminal thrust is sized on [rad]: beyond 30°, 1/cos
/// grows fast and the stage is tumbling, not tilting.
pub const TERMINAL_SIZING_TILT_MAX: f64 = 30.0 * PI / 180.0;
/// The terminal law may command up to this factor times the plans' thrust bound (gui.thrust_max),
/// the engine permitting: the plans keep a third of the feedback's authority in reserve (a
/// fuel-optimal plan brakes at its bound in the last seconds, and a stage meeting a little less
/// deceleration than planned arrives at the hand-over faster than the bound can stop).
pub const TERMINAL_THRUST_FACTOR: f64 = 1.5;
/// The share of an authority spent on braking, the rest kept for the feedback [-]: of the
/// terminal thrust over gravity for the sink envelope's constant-deceleration part, and of the
/// hover tilt's horizontal acceleration for the hover's approach speed. A half each.
pub const BRAKING_SHARE: f64 = 0.5;
/// A stage without a plan, or falling on a stale one, hands over to the terminal law once it
/// sinks faster than this share of the law's envelope [-]: below 1, so the law, which throttles
/// down while the stage is slower than its envelope, is in charge when the envelope is reached.
pub const BRAKING_ONSET: f64 = 0.8;

/// The bounded hover: while the stage is more than HOVER_RADIUS_M off the pad [m] (half the
/// precision radius of DESIGN.md §8), the sink envelope ends HOVER_HEIGHT_M above the pad [m]
/// (where the descent's h/5 cap allows 2 m/s) instead of at the pad, so the horizontal error can
/// be flown out at up to HOVER_SPEED_M_S [m/s] (stopped within 28 m and 5.6 s at the braking
/// share of the hover tilt's acceleration). The policy is bounded in propellant: only while more
/// than HOVER_RESERVE_KG is left over the onboard dry mass [kg] (the descent from the hover height,
/// ≈ 10 s at the hover's m/Isp ≈ 16 kg/s, and 3σ of the dry mass the onboard model does not know,
/// 165 kg: a pad out of the propellant's reach is still flown towards, so the stage lands as near
/// it as it can); and in time: until HOVER_MIN_S after t_f [s] (room for 20 m at the descent's
/// 2 m/s), on to HOVER_MAX_S [s] while the stage still closes on the pad at HOVER_MOVING_M_S
/// [m/s] or more (a quarter of the speed cap: a stage the law holds off the pad, its horizontal
/// loop having no integral action, descends after HOVER_MIN_S); in closed attitude
/// (`Settings::attitude_tau` > 0), while it holds the hover height (HOVER_STOP_BAND_M,
/// HOVER_STOP_SINK_M_S), also while it moves at that speed whichever way, and while it has been
/// at rest off the pad for less than τ_p (`hover_held_off_since`), so a stage its approach
/// carried past the pad hovers on while the loop turns it back. Its turn takes it through rest:
/// the loop accelerates it back at K_v r/τ_p, under the threshold for about τ_p · HOVER_RADIUS_M
/// / r (1.3 s at 2 m); from within about 1 m it comes back slower than the threshold all the way,
/// and τ_p more of that approach brings it nearer before it descends. Tested on the
/// closing speed alone, closed-attitude stages that crossed the pad at 0.5–1 m/s ended their
/// hover as they left the radius on the far side and descended moving away, 1.5–2.8 m off at
/// touchdown (rtls_6dof_full runs 5, 11, 19, 43 and 91); on the speed alone, at their turn,
/// 1–1.8 m off; the speed test without the height test called descending stages back into the
/// hover near the ground, where the wind carried one 9.5 m off. The threshold is
/// slowed with the position loop (`hover_moving_speed`: a stage on the loop's exponential
/// approach closes at r_h/τ_p, so the threshold ends the hover at τ_p · HOVER_MOVING_M_S = 0.75 m
/// off the pad in
/// perfect attitude; unscaled it ended it 2.6 m off with the closed attitude loop's τ_p of 5.1 s,
/// and the closed-attitude RTLS campaign landed there), and never within the terminal
/// margin (`ladder::T_F_TERMINAL_S`, twice the ≈ 4 s descent from the hover height) of the
/// mission's latest touchdown. An engine that cannot hover (the ignition logic) does not; nor does
/// a stage below LANDING_UPRIGHT_HEIGHT (`command`), committed to touch down there.
pub const HOVER_RADIUS_M: f64 = 0.5;
pub const HOVER_HEIGHT_M: f64 = 10.0;
pub const HOVER_SPEED_M_S: f64 = 10.0;
pub const HOVER_RESERVE_KG: f64 = 300.0;
pub const HOVER_MIN_S: f64 = 10.0;
pub const HOVER_MAX_S: f64 = 60.0;
pub const HOVER_MOVING_M_S: f64 = 0.5;

/// Closed attitude (`Settings::attitude_tau` > 0): the hover also goes on within HOVER_RADIUS_M
/// while the stage would coast more than this [m] past where it is before the descent's velocity
/// loop stops it, v_h / K_v (`terminal_horizontal_gains`): within the radius it nulls its speed
/// before it descends (on time, `HOVER_MAX_S`). With the closed attitude loop's K_v = 0.59/s a
/// stage at the radius on the position loop's approach (0.1 m/s) coasts 0.17 m and descends, and
/// stages that reached the radius at 0.6–1.4 m/s, which descended through it and landed 1–2.7 m
/// off (rtls_6dof_recovery, a third of the precision failures), null their speed first. Perfect
/// attitude, where the descent's K_v = 2/s stops a stage at the radius within 0.2 m: as before
/// (the rows of the perfect-attitude campaigns unchanged). Assumed: half the radius.
pub const HOVER_STOP_M: f64 = 0.5 * HOVER_RADIUS_M;
/// ... only while the stage holds the hover height, within HOVER_STOP_BAND_M below it [m] and
/// sinking slower than HOVER_STOP_SINK_M_S [m/s]: it prolongs a hover, it does not call a
/// descending stage back up (assumed: 1 m and 0.2 m/s; the hover holds its height within
/// centimetres and its sink within 0.05 m/s, the descent's first 0.05 s sink faster; seen without
/// the sink test: a stage pushed sideways as it left the hover was called back at 9 m and 3 m/s
/// of sink, at the engine's full thrust).
pub const HOVER_STOP_BAND_M: f64 = 1.0;
pub const HOVER_STOP_SINK_M_S: f64 = 0.2;

/// Below this height above the pad [m] the stage is committed to touch down upright
/// (`command::burn_command` caps its tilt, which in closed attitude the terminal law's ramp does
/// instead; the terminal law does not hover).
pub const LANDING_UPRIGHT_HEIGHT: f64 = 0.5;

/// Below LANDING_UPRIGHT_HEIGHT the commanded thrust tilt is capped at this [rad], so the stage
/// touches down upright: inside the 2° criterion of DESIGN.md §8 with room for the attitude's own
/// error; higher or lower caps leave the last horizontal speed uncorrected or the tilt over the
/// criterion (docs/descendo_notes.md).
pub const LANDING_TILT_MAX: f64 = 1.5 * PI / 180.0;

/// Closed attitude: the rate [rad/s] at which the terminal law's tilt cap falls towards
/// LANDING_TILT_MAX over the last seconds before touchdown (`landing_tilt_cap`). A step to upright
/// at LANDING_UPRIGHT_HEIGHT is closed by RlvControl's reference model at half the loop's
/// ≈ 2 rad/s bandwidth, 30 % of it in the second left to touchdown (rtls_6dof_recovery run 25:
/// 5.7° → 4.2° in 0.9 s, in a wind the stage held 6° against); a ramp, whose rate the model is
/// fed, is followed without that lag. Assumed: 4°/s, which the landing's half TVC authority
/// (≈ 11°/s² at 40 kN) reaches in 0.4 s.
pub const UPRIGHT_RAMP_RATE: f64 = 4.0 * PI / 180.0;
/// Closed attitude: the ramp is aimed to reach LANDING_TILT_MAX this many attitude-loop response
/// times (`Settings::attitude_tau`) before the predicted touchdown [-] (assumed: 2, the body
/// within e⁻² ≈ 15 % of the ramp's last step at contact). With RlvControl's 0.4 s that is 0.8 s,
/// inside the envelope's last second below LANDING_UPRIGHT_HEIGHT: the ramp is at 2.3° there and
/// goes on down (no step there in closed attitude, see `landing_tilt_cap`).
pub const UPRIGHT_RAMP_LEAD: f64 = 2.0;

/// Closed attitude: a stage below the hover height sinking no faster than this factor times the
/// gentle envelope (`descent_sink_tau`) is on it [-]. Assumed: 1.5, a capture band the vertical
/// loop's own transient (a first-order approach, K_vz = 4/s) stays inside, and far below the
/// normal envelope, which sinks LOOP_SEPARATION · K_v τ_a + 1 = 3.4 times faster at a height, so a
/// stage braking down that envelope (a plan handed over at 20 m, no hover) keeps it.
pub const GENTLE_CAPTURE: f64 = 1.5;

/// The time the closed-attitude descent from the hover keeps before the mission's latest
/// touchdown (`Settings::touchdown_latest`) [s] (`descent_sink_tau`). Assumed: 2 s, four times
/// the bound on the law's lag behind its envelope's time (0.5 s,
/// `the_gentle_descent_holds_the_thrust_near_the_weight_and_lands_at_v_td`). Measured: the
/// stages whose hover ended at its latest, 440 s, on an envelope planned to touch down at 448 s,
/// touched down by 448.34 s (the closed-attitude campaigns of docs/status.md's #28 section,
/// shipped and fresh seeds, 37 such runs).
pub const DESCENT_MARGIN_S: f64 = 2.0;

/// The time constant [s] of the sink envelope the terminal law descends on from `nav`: the
/// envelope's own τ (`Settings::sink_tau`), or, in closed attitude, for a stage below the hover
/// height (HOVER_HEIGHT_M + HOVER_STOP_BAND_M), the gentle one: τ slowed by the factor that slows
/// the horizontal loops (`terminal_horizontal_gains`: 3.4 with RlvControl's 0.4 s), or where its
/// touchdown would not keep DESCENT_MARGIN_S before the mission's latest touchdown, the slowest
/// τ between the two whose touchdown does (`envelope_time_to_go` grows with τ: the largest τ
/// with nav.t + its time to go ≤ touchdown_latest − DESCENT_MARGIN_S; along its envelope that sum
/// stays constant, so the choice does not drift on the way down); only for a stage on that
/// envelope (sinking at most GENTLE_CAPTURE times it: a stage leaving the hover at rest, or one
/// already on it).
///
/// Why: the normal envelope leaves the hover at 10 m/s (h/τ at τ = 1 s), which the engine starts
/// at idle (a free fall of 0.5 s, the attitude loop without authority and the horizontal force
/// that holds the stage in the wind gone), and brakes at up to 1.38 times the weight. The lean
/// that holds the horizontal force goes as 1/(g + a_z): through that swing it changes by a factor
/// of two and more within a second, which the attitude loop (τ_a) follows late, so the body's
/// tilt is off its command by 1–2° for two seconds, 0.3–0.6 m/s of horizontal speed the
/// horizontal loop (K_v = 0.59/s) has not taken out when the upright cap leaves it no authority
/// (rtls_6dof_full run 3, rtls_6dof_recovery run 22: 0.77 and 0.59 m/s at touchdown). On the gentle envelope the
/// deceleration is at most HOVER_HEIGHT_M/τ² = 0.87 m/s² (9 % of g), so the lean holds; the
/// descent takes 9.4 s instead of 4 s. Where the hover ends at its latest (T_F_TERMINAL_S before
/// the mission's latest touchdown) there are 8 s for the descent: τ = 2.6 s, at most 1.5 m/s² of
/// deceleration; with only the gentle τ or the normal one to choose from, such a stage descended
/// on the normal envelope (rtls_6dof_full run 35: held at rest 1.3 m off when its hover ended,
/// 0.86 m/s sideways 2 s later, 1.26 m/s at touchdown).
pub fn descent_sink_tau(s: &Settings, nav: &Nav) -> f64 {
    let h = nav.r[2].max(0.0);
    if s.attitude_tau <= 0.0 || h > HOVER_HEIGHT_M + HOVER_STOP_BAND_M {
        return s.sink_tau;
    }
    let tau_gentle = s.sink_tau * attitude_lag_slowing(s);
    let time = s.touchdown_latest - DESCENT_MARGIN_S - nav.t;
    let takes = |tau: f64| envelope_time_to_go(tau, s.v_td, h);
    let tau = if takes(tau_gentle) <= time {
        tau_gentle
    } else if takes(s.sink_tau) >= time {
        s.sink_tau
    } else {
        let (mut lo, mut hi) = (s.sink_tau, tau_gentle);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if takes(mid) <= time { lo = mid } else { hi = mid }
        }
        lo
    };
    let on_it = -nav.v[2] <= GENTLE_CAPTURE * (h / tau).max(s.v_td);
    if on_it { tau } else { s.sink_tau }
}

/// The largest tilt from the pad's vertical [rad] a burn may command at the navigated state `nav`:
/// LANDING_TILT_MAX below LANDING_UPRIGHT_HEIGHT, unbounded above it (perfect attitude, and a
/// plan being flown); under the terminal law (`terminal_law`) in closed attitude
/// (`Settings::attitude_tau` > 0) instead a ramp that falls at UPRIGHT_RAMP_RATE with the
/// time-to-go of the law's sink envelope (`envelope_time_to_go` at `descent_sink_tau`) to
/// LANDING_TILT_MAX, which it reaches UPRIGHT_RAMP_LEAD response times before touchdown, so the
/// attitude loop has the time to stand the body up (a cap that steps at LANDING_UPRIGHT_HEIGHT
/// alone leaves it a second, the body 2–4° tilted at contact in a wind it leaned into), and
/// without the step at LANDING_UPRIGHT_HEIGHT: the ramp is there at 2.3° (1 s to go), and a step
/// of the rest, 0.8° and more, is closed by RlvControl's reference model at half the loop's
/// bandwidth, ≈ 1 rad/s, not by the loop: rtls_6dof_recovery run 72, leaning 2.73° into the
/// wind, was commanded 1.5° at 0.5 m and touched down at 2.11° (44 % of the step left after
/// the second), where the ramp followed on down touches down at 1.54°.
pub fn landing_tilt_cap(s: &Settings, nav: &Nav, terminal_law: bool) -> f64 {
    let h = nav.r[2].max(0.0);
    if terminal_law && s.attitude_tau > 0.0 {
        LANDING_TILT_MAX + UPRIGHT_RAMP_RATE * (envelope_time_to_go(descent_sink_tau(s, nav), s.v_td, h) - UPRIGHT_RAMP_LEAD * s.attitude_tau).max(0.0)
    } else if h < LANDING_UPRIGHT_HEIGHT {
        LANDING_TILT_MAX
    } else {
        f64::INFINITY
    }
}

/// The time [s] the terminal law's sink envelope takes from the height `h` [m] to the pad: on its
/// exponential part (sink h/τ) down to where it meets the touchdown speed, h₁ = v_td τ, then at
/// v_td, so τ (1 + ln(h / h₁)) above h₁ and h / v_td below (the braking part higher up is left
/// out: this is for the last seconds), for the envelope's time constant `tau` [s] and touchdown
/// speed `v_td` [m/s].
pub fn envelope_time_to_go(tau: f64, v_td: f64, h: f64) -> f64 {
    let h = h.max(0.0);
    let h1 = v_td * tau;
    if h1 <= 0.0 {
        0.0
    } else if h > h1 {
        tau * (1.0 + (h / h1).ln())
    } else {
        h / v_td
    }
}

/// The horizontal speed towards the pad the hover allows at a distance `r_h` [m/s]: at most
/// HOVER_SPEED_M_S, and no more than it can brake from over `r_h` at BRAKING_SHARE of the
/// horizontal acceleration the largest tilt gives in a hover, √(2 a r_h) with
/// a = BRAKING_SHARE · g tan(TERMINAL_TILT_MAX). Held at the hover height, the stage need not
/// null its horizontal speed as near the ground.
pub fn hover_speed(r_h: f64) -> f64 {
    let a = BRAKING_SHARE * onboard::G0 * TERMINAL_TILT_MAX.tan();
    (2.0 * a * r_h.max(0.0)).sqrt().min(HOVER_SPEED_M_S)
}

/// The horizontal speed the hover allows at a distance `r_h` and height `h` [m/s]: `hover_speed`
/// at the hover height and above, the descent's h/5 from half the hover height down, blended
/// linearly between, so a stage that has sunk near the ground (climbing back to the hover height)
/// still nulls its horizontal speed there rather than trading it for position.
pub fn hover_speed_at(r_h: f64, h: f64) -> f64 {
    let band = 0.5 * HOVER_HEIGHT_M;
    let descent = TERMINAL_VH_PER_M * h;
    let f = ((h - (HOVER_HEIGHT_M - band)) / band).clamp(0.0, 1.0);
    descent + f * (hover_speed(r_h) - descent).max(0.0)
}

/// The braking deceleration of the terminal envelope's upper part [m/s²]: BRAKING_SHARE of what
/// the terminal thrust bound leaves over gravity at the mass `mass`.
pub fn braking_deceleration(s: &Settings, mass: f64) -> f64 {
    (BRAKING_SHARE * (TERMINAL_THRUST_FACTOR * s.thrust_max / mass - onboard::G0)).max(0.5)
}

/// Whether a stage at (h, v_z) without a plan must hand over to the terminal law: faster than
/// BRAKING_ONSET of the law's envelope (its braking and its exponential part).
pub fn must_brake(s: &Settings, nav: &Nav) -> bool {
    let envelope = (nav.r[2].max(0.0) / s.sink_tau).min(braking_envelope(s, nav)).max(s.v_td);
    -nav.v[2] > BRAKING_ONSET * envelope
}

/// Whether a stage flying a plan falls faster than BRAKING_ONSET of the terminal law's braking
/// envelope √(2 a_b h) *and* needs harder braking than its plan provides for: the plan, held
/// through rejected steps and flown open loop, would take it into the ground faster than the law
/// can stop it from the 20 m hand-over, so the law takes over now (an engine that can hover).
/// Only the braking part of the envelope, not h/τ: a plan on its nominal approach (20 m/s at the
/// 20 m hand-over, ≈ 50 m/s at 100 m against ≥ 95 m/s here) keeps flying.
///
/// The second test compares the deceleration that stops the stage over the height it has left,
/// v²/2h, with the one that stops the plan's own state at this instant: a stage on its plan
/// (a late, hard landing burn the plan brakes for, as with a 300 kN engine) keeps flying it; a
/// stage that falls faster than its plan, or as fast but below it, needs more than the plan's
/// thrust will give and is handed to the law. The margin is the onset's, squared (a deceleration
/// goes as the square of the speed): at the plan's height this is 0.8 · sink > planned sink.
pub fn overruns_braking(s: &Settings, nav: &Nav, plan: &Plan) -> bool {
    let sink = -nav.v[2];
    let (r_plan, v_plan, _) = plan.state_at(nav.t);
    sink > BRAKING_ONSET * braking_envelope(s, nav) && BRAKING_ONSET.powi(2) * stopping_deceleration(nav.r[2], sink) > stopping_deceleration(r_plan[2], -v_plan[2])
}

/// The constant deceleration [m/s²] that stops a sink of `sink` [m/s] over the height `h` [m],
/// v²/2h (zero for a climb; unbounded at or below the pad).
fn stopping_deceleration(h: f64, sink: f64) -> f64 {
    if sink <= 0.0 {
        0.0
    } else if h <= 0.0 {
        f64::INFINITY
    } else {
        sink * sink / (2.0 * h)
    }
}

/// The braking part of the terminal law's sink envelope, √(2 a_b h) [m/s] at the stage's height.
fn braking_envelope(s: &Settings, nav: &Nav) -> f64 {
    (2.0 * braking_deceleration(s, nav.mass) * nav.r[2].max(0.0)).sqrt()
}

/// The terminal law's horizontal velocity gain [1/s] and position time constant [s]: K_v and τ_p,
/// each slowed by the factor 1 + LOOP_SEPARATION · K_v τ_a for an attitude loop of response time
/// τ_a (`Settings::attitude_tau`), so the velocity loop stays LOOP_SEPARATION below the attitude
/// loop that tilts the thrust for it, and the position loop below the velocity loop (perfect
/// attitude: unchanged).
pub fn terminal_horizontal_gains(s: &Settings) -> (f64, f64) {
    let slow = attitude_lag_slowing(s);
    (TERMINAL_KV / slow, TERMINAL_POSITION_TAU_S * slow)
}

/// The factor 1 + LOOP_SEPARATION · K_v τ_a [-] by which the terminal law's loops are slowed for
/// an attitude loop of response time τ_a (`Settings::attitude_tau`; 1 in perfect attitude): the
/// horizontal loops (`terminal_horizontal_gains`) and the gentle descent (`descent_sink_tau`).
pub fn attitude_lag_slowing(s: &Settings) -> f64 {
    1.0 + LOOP_SEPARATION * TERMINAL_KV * s.attitude_tau.max(0.0)
}

/// The thrust [N] that realises the terminal law's acceleration `a` [m/s², RP frame]: m |a|, or,
/// where the body axis is measured (closed attitude), the thrust whose vertical part along that
/// axis is m a_z (the axis lags the command; sized on |a| a tilted stage would sink or climb off
/// the law's envelope), the axis taken at most TERMINAL_SIZING_TILT_MAX from the vertical.
pub fn terminal_thrust(s: &Settings, nav: &Nav, a: &[f64; 3]) -> f64 {
    match s.body_axis {
        Some(b) if s.attitude_tau > 0.0 => nav.mass * a[2] / b[2].max(TERMINAL_SIZING_TILT_MAX.cos()),
        _ => nav.mass * norm(a),
    }
}

/// The closing speed on the pad, or in closed attitude at the hover height the horizontal speed
/// [m/s], past HOVER_MIN_S at which the hover goes on:
/// HOVER_MOVING_M_S at the terminal law's own position time constant (perfect attitude, τ_p =
/// TERMINAL_POSITION_TAU_S), slowed as the loop is for a closed attitude loop (see
/// HOVER_RADIUS_M), so the hover ends at the same distance from the pad either way.
pub fn hover_moving_speed(s: &Settings) -> f64 {
    let (_, position_tau) = terminal_horizontal_gains(s);
    HOVER_MOVING_M_S * TERMINAL_POSITION_TAU_S / position_tau
}

/// Whether the terminal law hovers at HOVER_HEIGHT_M to fly out a horizontal error (the bounded
/// hover's policy, see HOVER_RADIUS_M).
pub fn terminal_hover(s: &Settings, nav: &Nav) -> bool {
    let h = nav.r[2].max(0.0);
    let HoverProgress { off, holding, speed, progressing } = hover_progress(s, nav);
    let (kv, position_tau) = terminal_horizontal_gains(s);
    let moving = holding && speed / kv > HOVER_STOP_M;
    // held off the pad at rest for less than τ_p: a stage turning back towards the pad, not one held
    let turning = holding && s.hover_held_since.is_none_or(|t0| nav.t - t0 < position_tau);
    let in_time = (nav.t < s.t_f + HOVER_MIN_S || (nav.t < s.t_f + HOVER_MAX_S && (progressing || !off || turning))) && nav.t + T_F_TERMINAL_S < s.touchdown_latest;
    s.thrust_min < IGNITION_LOGIC_THRUST_MIN && (off || moving) && in_time && h >= LANDING_UPRIGHT_HEIGHT && nav.mass - s.dry_mass > HOVER_RESERVE_KG
}

/// Where the hover stands on its way to the pad: off it (beyond HOVER_RADIUS_M), holding the
/// hover height (closed attitude: within HOVER_STOP_BAND_M below it, sinking slower than
/// HOVER_STOP_SINK_M_S), its horizontal speed [m/s], and whether it still makes its way
/// (`hover_moving_speed`: closing on the pad at it, or, holding, moving at it whichever way).
struct HoverProgress {
    off: bool,
    holding: bool,
    speed: f64,
    progressing: bool,
}

fn hover_progress(s: &Settings, nav: &Nav) -> HoverProgress {
    let holding = s.attitude_tau > 0.0 && nav.r[2] >= HOVER_HEIGHT_M - HOVER_STOP_BAND_M && -nav.v[2] < HOVER_STOP_SINK_M_S;
    // relative to the hover's aim point (the pad, or in closed attitude the rest point of the
    // upright drift's reference, `UprightDrift`); a stage descending from the hover (below its
    // band, sinking) is called back only where it is farther from the pad than that point and
    // the radius (on its way the reference leaves the rest point)
    let drift = UprightDrift::of(s, nav);
    let aimed = drift.relative(nav, None);
    let rest = drift.reference(None).0;
    let below = nav.r[2] < HOVER_HEIGHT_M - HOVER_STOP_BAND_M;
    let r_h = if drift.is_some() && below { (nav.r[0].hypot(nav.r[1]) - rest[0].hypot(rest[1])).max(0.0) } else { aimed.r[0].hypot(aimed.r[1]) };
    let nav = &aimed;
    let closing = -(nav.r[0] * nav.v[0] + nav.r[1] * nav.v[1]) / nav.r[0].hypot(nav.r[1]).max(1e-9);
    let speed = nav.v[0].hypot(nav.v[1]);
    let progressing = closing >= hover_moving_speed(s) || (holding && speed >= hover_moving_speed(s));
    HoverProgress { off: r_h > HOVER_RADIUS_M, holding, speed, progressing }
}

/// The clock of a stage held off the pad (`Settings::hover_held_since`), from the one before
/// (`since`) and the navigated state now: the time it was first seen holding the hover height
/// off the pad without making its way, kept while that lasts; None once it moves, sinks or is
/// within the radius, and always in perfect attitude (which never holds, see `hover_progress`).
pub fn hover_held_off_since(s: &Settings, nav: &Nav, since: Option<f64>) -> Option<f64> {
    let p = hover_progress(s, nav);
    (p.off && p.holding && !p.progressing).then(|| since.unwrap_or(nav.t))
}

/// The acceleration [m/s²] along one axis that brings a stage at `x` [m] moving at `v` [m/s] to
/// 0 in `t_go` [s], moving at `v_final` [m/s] there: the zero-effort-miss / zero-effort-velocity
/// feedback a = 6 ZEM/t_go² − 2 ZEV/t_go, ZEM = −x − v t_go, ZEV = v_final − v (the energy-
/// optimal law for a fixed final time; Guo, Hawkins & Wie 2011). On a constant-acceleration path
/// to the target it is that acceleration; a stage above its path is asked for less.
pub fn zem_zev_acceleration(x: f64, v: f64, t_go: f64, v_final: f64) -> f64 {
    let zem = -x - v * t_go;
    let zev = v_final - v;
    6.0 * zem / (t_go * t_go) - 2.0 * zev / t_go
}

/// The time [s] a constant acceleration takes to bring a stage at the height `z` [m], vertical
/// speed `v_z` [m/s], to the pad sinking at `v_aim` [m/s]: 2 z / (sink + v_aim), a deceleration
/// for a stage sinking faster than `v_aim`, a gentle push down for one slower (zero at or below
/// the pad, or for a stage climbing at `v_aim` or faster). With it as t_go the ZEM/ZEV feedback is
/// that acceleration, and never takes the stage below the pad on the way (a t_go beyond 1.5 times
/// it would).
pub fn stopping_time(z: f64, v_z: f64, v_aim: f64) -> f64 {
    let closing = -v_z + v_aim;
    if closing <= 0.0 || z <= 0.0 { 0.0 } else { 2.0 * z / closing }
}

/// The longest time-to-go [s] the ZEM/ZEV feedback may be given from the height `z` [m] and
/// vertical speed `v_z` [m/s] to the pad at the sink `v_aim` [m/s] for an engine whose least
/// upward acceleration over gravity is `a_min` [m/s²]: the fixed-time path's acceleration is
/// linear in time and ends at a₁ = 6 z/T² − (2 s + 4 v_aim)/T (s = −v_z), which falls as T grows;
/// a₁ ≥ max(a_min, 0) gives T ≤ 12 z / (b + √(b² + 24 z a)), b = 2 s + 4 v_aim. With a = 0 this is
/// the bound past which the path dips below the pad before its end (1.5 times the constant-
/// acceleration time at v_aim = 0); an engine that cannot throttle below its weight (a_min > 0)
/// must end braking at a_min at least, or it stops above the pad.
pub fn longest_time_to_go(z: f64, v_z: f64, v_aim: f64, a_min: f64) -> f64 {
    let b = 2.0 * (-v_z) + 4.0 * v_aim;
    let a = a_min.max(0.0);
    let d = b + (b * b + 24.0 * z.max(0.0) * a).sqrt();
    if d > 0.0 { 12.0 * z.max(0.0) / d } else { 0.0 }
}

/// Closed attitude (`Settings::attitude_tau` > 0): the horizontal speed the upright touchdown
/// costs, and the reference path that leaves none of it at touchdown.
///
/// Why: a stage held over the pad against the air leans into it, by atan(A/g) for the horizontal
/// push A [m/s²] of the air on it (the onboard drag and the unmodelled acceleration the law
/// compensates, `Settings::unmodelled`). The landing's tilt cap (`landing_tilt_cap`) stands it
/// up over the last seconds, and from where the cap passes the lean down to contact the thrust
/// no longer holds the push: the shortfall s = A − g tan(cap) accelerates the stage downwind, by
/// S = ∫ s dt at contact. Measured in the closed-attitude campaigns' severe turbulence (level 3)
/// near the ground: a push of 1.9 m/s² (a 12° lean) left 2.5 m/s at contact (rtls_6dof_recovery
/// seed 20280103 run 48; 10 of the 21 failures of the last stop's 1200 runs were this, every one
/// at turbulence level 3). The cap the body flies is the command's τ_a late (the attitude loop's
/// response time): s(t_go) = A − g tan(cap(t_go + τ_a)), which for run 48 predicts 2.9 m/s.
///
/// The reference the law flies instead of the pad: at rest, R* + S* (T_c − T*) + S* T_a / 2
/// downwind; from T_c + T_a to go it accelerates upwind at S*/T_a; from T_c (where the command's
/// cap comes down to the tilt that acceleration needs, τ_a earlier still, so the body has
/// followed) it moves upwind at S*; from T* (where the body's cap passes the lean) the push it
/// can no longer hold takes it to the pad at rest: v(t_go) = −S(t_go), r(t_go) = R(t_go) =
/// ∫₀^t_go S (downwind), S(t_go) = ∫₀^t_go s. T_a: the larger of the horizontal velocity loop's
/// time 1/K_v (`terminal_horizontal_gains`) and what BRAKING_SHARE of the tilt authority the
/// push leaves, g tan(TERMINAL_TILT_MAX) − A, gives. The hover holds the stage at the
/// reference's rest point (`hover_progress`), so its descent starts there. Recomputed every step
/// from the current push: a push that grows nearer the ground is taken out only in part. Nothing
/// where the lean stays under the cap at contact (LANDING_TILT_MAX), where the push leaves no
/// authority, and in perfect attitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UprightDrift {
    /// The push's direction (RP horizontal, unit) and size A [m/s²].
    pub dir: [f64; 2],
    pub push: f64,
    /// The attitude loop's response time τ_a [s] (`Settings::attitude_tau`).
    pub tau_a: f64,
    /// T* [s to go], S* [m/s], R* [m], T_a [s], and T_c [s to go], where the acceleration upwind
    /// ends.
    pub t_star: f64,
    pub s_star: f64,
    pub r_star: f64,
    pub t_a: f64,
    pub t_c: f64,
}

/// Integration steps of the drift's S and R over [0, T*] [-] (the trapezoidal rule; the
/// integrand is piecewise linear in tan, so 40 steps are within 0.1 %).
const DRIFT_STEPS: usize = 40;

impl UprightDrift {
    /// The drift of the stage at `nav` (None: no drift to aim off for).
    pub fn of(s: &Settings, nav: &Nav) -> Option<UprightDrift> {
        if !(s.attitude_tau > 0.0) {
            return None;
        }
        let d = s.model.drag_acceleration(&nav.r, &nav.v, nav.mass);
        let p = [d[0] + s.unmodelled[0], d[1] + s.unmodelled[1]];
        let push = p[0].hypot(p[1]);
        let lean = (push / onboard::G0).atan();
        let room = onboard::G0 * TERMINAL_TILT_MAX.tan() - push;
        if !(push.is_finite() && lean > LANDING_TILT_MAX && room > 0.0) {
            return None;
        }
        // the body's cap passes the lean T* before contact: the command's cap does τ_a earlier
        let body_cap_at = |tilt: f64| ((tilt - LANDING_TILT_MAX) / UPRIGHT_RAMP_RATE + (UPRIGHT_RAMP_LEAD - 1.0) * s.attitude_tau).max(0.0);
        let t_star = body_cap_at(lean);
        let mut drift = UprightDrift { dir: [p[0] / push, p[1] / push], push, tau_a: s.attitude_tau, t_star, s_star: 0.0, r_star: 0.0, t_a: 0.0, t_c: t_star };
        let (s_star, r_star) = drift.integrals(t_star);
        let (kv, _) = terminal_horizontal_gains(s);
        drift.s_star = s_star;
        drift.r_star = r_star;
        drift.t_a = (1.0 / kv).max(s_star / (BRAKING_SHARE * room));
        // the acceleration upwind tilts the body beyond the lean, by what S*/T_a asks: it ends
        // where the command's cap (τ_a before the body's) comes down to that tilt, τ_a earlier
        // still, so the body has followed
        drift.t_c = (body_cap_at(((push + s_star / drift.t_a) / onboard::G0).atan()) + 2.0 * s.attitude_tau).max(t_star);
        Some(drift)
    }

    /// The shortfall s [m/s²] at `t_go` [s]: the push less what the body's cap holds.
    fn shortfall(&self, t_go: f64) -> f64 {
        let cap = LANDING_TILT_MAX + UPRIGHT_RAMP_RATE * (t_go + self.tau_a - UPRIGHT_RAMP_LEAD * self.tau_a).max(0.0);
        (self.push - onboard::G0 * cap.min(TERMINAL_TILT_MAX).tan()).max(0.0)
    }

    /// S(t) = ∫₀^t s and R(t) = ∫₀^t S for t ≤ T*.
    fn integrals(&self, t: f64) -> (f64, f64) {
        let t = t.clamp(0.0, self.t_star);
        let dt = t / DRIFT_STEPS as f64;
        let (mut v, mut r, mut s_prev) = (0.0, 0.0, self.shortfall(0.0));
        for k in 1..=DRIFT_STEPS {
            let s_k = self.shortfall(k as f64 * dt);
            let v_next = v + 0.5 * (s_prev + s_k) * dt;
            r += 0.5 * (v + v_next) * dt;
            v = v_next;
            s_prev = s_k;
        }
        (v, r)
    }

    /// The reference at `t_go` (None: at rest, the hover), along the push's direction: position
    /// [m, downwind], velocity [m/s] and acceleration [m/s²] (positive downwind).
    fn along(&self, t_go: Option<f64>) -> (f64, f64, f64) {
        let cruise_end = self.r_star + self.s_star * (self.t_c - self.t_star);
        let rest = cruise_end + 0.5 * self.s_star * self.t_a;
        match t_go {
            Some(t) if t <= self.t_star => {
                let (v, r) = self.integrals(t);
                (r, -v, self.shortfall(t))
            }
            Some(t) if t <= self.t_c => (self.r_star + self.s_star * (t - self.t_star), -self.s_star, 0.0),
            Some(t) if t < self.t_c + self.t_a => {
                let tau = t - self.t_c;
                (cruise_end + self.s_star * tau - 0.5 * self.s_star * tau * tau / self.t_a, -self.s_star * (1.0 - tau / self.t_a), -self.s_star / self.t_a)
            }
            _ => (rest, 0.0, 0.0),
        }
    }
}

/// The drift reference of an optional drift (zero without one).
pub trait DriftReference {
    /// Position, velocity and acceleration [RP horizontal] of the reference at `t_go`.
    fn reference(&self, t_go: Option<f64>) -> ([f64; 2], [f64; 2], [f64; 2]);
    /// `nav` relative to the reference at `t_go`: position and velocity less the reference's.
    fn relative(&self, nav: &Nav, t_go: Option<f64>) -> Nav;
}

impl DriftReference for Option<UprightDrift> {
    fn reference(&self, t_go: Option<f64>) -> ([f64; 2], [f64; 2], [f64; 2]) {
        match self {
            Some(d) => {
                let (r, v, a) = d.along(t_go);
                ([r * d.dir[0], r * d.dir[1]], [v * d.dir[0], v * d.dir[1]], [a * d.dir[0], a * d.dir[1]])
            }
            None => ([0.0; 2], [0.0; 2], [0.0; 2]),
        }
    }

    fn relative(&self, nav: &Nav, t_go: Option<f64>) -> Nav {
        let (r, v, _) = self.reference(t_go);
        Nav { r: [nav.r[0] - r[0], nav.r[1] - r[1], nav.r[2]], v: [nav.v[0] - v[0], nav.v[1] - v[1], nav.v[2]], ..*nav }
    }
}

/// The thrust acceleration [m/s², RP frame] of the terminal descent law: the vertical speed on
/// the envelope −max(v_td, h/τ) (or, during the bounded hover, −max(0, (h − h_hover)/τ)), with its
/// own deceleration −v_z/τ fed forward; the horizontal velocity towards −r_h/τ_p capped at
/// TERMINAL_VH_PER_M · h (the hover's speed while it hovers); gravity and the onboard drag
/// compensated, and horizontally the estimated unmodelled acceleration (`Settings::unmodelled`:
/// closed attitude); the tilt at most TERMINAL_TILT_MAX.
pub fn terminal_acceleration(s: &Settings, nav: &Nav) -> [f64; 3] {
    let h = nav.r[2].max(0.0);
    let hover = terminal_hover(s, nav);
    // closed attitude: the horizontal loops fly the state relative to the upright drift's
    // reference (`UprightDrift`), its acceleration fed forward; the drag and the unmodelled
    // acceleration are those of the state itself
    let drift = UprightDrift::of(s, nav);
    let t_go = (!hover).then(|| envelope_time_to_go(descent_sink_tau(s, nav), s.v_td, h));
    let (aimed, a_ref) = (drift.relative(nav, t_go), drift.reference(t_go).2);
    let (d, u) = (s.model.drag_acceleration(&nav.r, &nav.v, nav.mass), s.unmodelled);
    let nav = &aimed;
    let r_h = nav.r[0].hypot(nav.r[1]);
    // the envelope's floor: the pad, or the hover height while the error is flown out
    let (floor, v_floor) = if hover { (HOVER_HEIGHT_M, 0.0) } else { (0.0, s.v_td) };
    let above = (h - floor).max(0.0);
    // the envelope: the exponential approach above/τ near the floor, a constant braking
    // deceleration √(2 a_b above) higher up (where above/τ would ask for more than the engine has)
    let a_b = braking_deceleration(s, nav.mass);
    // (the hover's floor is approached on the envelope's own τ; the descent to the pad, in closed
    // attitude, on the gentle one where there is the time for it)
    let tau = if hover { s.sink_tau } else { descent_sink_tau(s, nav) };
    let (exponential, braking) = (above / tau, (2.0 * a_b * above).sqrt());
    let sink = exponential.min(braking).max(v_floor);
    let feed_forward = if sink <= v_floor { 0.0 } else if exponential <= braking { -nav.v[2] / tau } else { a_b * (-nav.v[2]).max(0.0) / sink };
    let a_z = feed_forward + TERMINAL_KVZ * (-sink - nav.v[2]);
    let v_ref_max = if hover { hover_speed_at(r_h, h) } else { TERMINAL_VH_PER_M * h };
    let (kv, position_tau) = terminal_horizontal_gains(s);
    let v_ref_scale = if r_h / position_tau > v_ref_max { v_ref_max / (r_h / position_tau) } else { 1.0 };
    let v_ref: [f64; 2] = std::array::from_fn(|i| -nav.r[i] / position_tau * v_ref_scale);
    let a: [f64; 3] = [kv * (v_ref[0] - nav.v[0]) + a_ref[0] - d[0] - u[0], kv * (v_ref[1] - nav.v[1]) + a_ref[1] - d[1] - u[1], (onboard::G0 + a_z - d[2]).max(0.0)];
    let side = a[0].hypot(a[1]);
    let side_max = a[2] * TERMINAL_TILT_MAX.tan();
    let k = if side > side_max { side_max / side } else { 1.0 };
    [a[0] * k, a[1] * k, a[2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The upright drift (closed attitude), checked against a point mass flown by hand: a stage at
    /// rest 10 m above the pad in a 1.9 m/s² push (an 11° lean, still air in the onboard model)
    /// has a drift, none in perfect attitude nor in a push the touchdown cap holds (0.2 m/s²,
    /// 1.2°); its reference is continuous (position and velocity) at T* and T* + T_a and ends at
    /// the pad at rest; and a point mass that follows it to T* and then feels only the shortfall
    /// of the body's cap (integrated by hand in 0.1 ms steps) arrives at the pad within 1 cm and
    /// 1 mm/s.
    #[test]
    fn the_upright_drift_reference_ends_at_the_pad_at_rest() {
        let closed = Settings { attitude_tau: 0.4, unmodelled: [-1.9, 0.0, 0.0], ..Settings::default() };
        let nav = Nav { t: 400.0, r: [0.0, 0.0, HOVER_HEIGHT_M], v: [0.0; 3], mass: 4000.0 };
        assert!(UprightDrift::of(&Settings { attitude_tau: 0.0, ..closed.clone() }, &nav).is_none());
        assert!(UprightDrift::of(&Settings { unmodelled: [-0.2, 0.0, 0.0], ..closed.clone() }, &nav).is_none());
        let d = UprightDrift::of(&closed, &nav).expect("a drift");
        assert!((d.dir[0] + 1.0).abs() < 1e-12 && (d.push - 1.9).abs() < 1e-12);
        // T*: the body's cap (the command's τ_a late) passes the lean
        let lean = (1.9f64 / onboard::G0).atan();
        assert!((LANDING_TILT_MAX + UPRIGHT_RAMP_RATE * (d.t_star + 0.4 - UPRIGHT_RAMP_LEAD * 0.4) - lean).abs() < 1e-12);
        let drift = Some(d);
        let at = |t: Option<f64>| drift.reference(t);
        assert!(d.t_c > d.t_star);
        for t in [d.t_star, d.t_c, d.t_c + d.t_a] {
            let (a, b) = (at(Some(t - 1e-7)), at(Some(t + 1e-7)));
            assert!((a.0[0] - b.0[0]).abs() < 1e-5 && (a.1[0] - b.1[0]).abs() < 1e-5, "at {t}: {a:?} {b:?}");
        }
        assert_eq!(at(Some(d.t_c + d.t_a + 1.0)), at(None));
        assert!(at(None).0[0] < -1.0 && at(None).1 == [0.0; 2], "the rest point downwind: {:?}", at(None));
        let end = at(Some(0.0));
        assert!(end.0[0].abs() < 1e-12 && end.1[0].abs() < 1e-12);
        // the point mass: from the reference's state at T*, only the shortfall of the body's cap
        let (_, v_star, _) = at(Some(d.t_star));
        let (mut x, mut v, mut t) = (at(Some(d.t_star)).0[0], v_star[0], d.t_star);
        let dt = 1e-4;
        while t > 0.0 {
            let cap = LANDING_TILT_MAX + UPRIGHT_RAMP_RATE * (t + 0.4 - UPRIGHT_RAMP_LEAD * 0.4).max(0.0);
            let push = -1.9 + onboard::G0 * cap.tan(); // the air's push less what the body holds
            v += push * dt;
            x += v * dt;
            t -= dt;
        }
        assert!(x.abs() < 0.01 && v.abs() < 0.001, "at contact {x} m, {v} m/s");
        // it is the speed the upright stand-up costs: several m/s here
        assert!(v_star[0] > 2.0, "{v_star:?}");
    }

    /// The law flies the drift's reference (closed attitude): at the hover height over the pad in
    /// a 1.9 m/s² push it hovers and asks for less than the push's hold, moving downwind towards
    /// the reference's rest point; there, sinking on the gentle envelope, it asks for the hold
    /// alone (the reference at rest 9.4 s from touchdown); in perfect attitude the same stage over the
    /// pad, within the radius and sinking on its envelope, is held there by the hold alone.
    #[test]
    fn the_terminal_law_holds_the_stage_at_the_drifts_rest_point() {
        let closed = Settings { attitude_tau: 0.4, unmodelled: [-1.9, 0.0, 0.0], ..Settings::default() };
        let at = |s: &Settings, x: f64| Nav { t: s.t_f + 1.0, r: [x, 0.0, HOVER_HEIGHT_M], v: [0.0; 3], mass: 4000.0 };
        let rest = UprightDrift::of(&closed, &at(&closed, 0.0)).reference(None).0;
        assert!(rest[0] < -1.0 && rest[1] == 0.0, "{rest:?}");
        assert!(terminal_hover(&closed, &at(&closed, 0.0)));
        let over_pad = terminal_acceleration(&closed, &at(&closed, 0.0));
        assert!(over_pad[0] < 1.9 - 0.05, "{over_pad:?}");
        // at the rest point, sinking on the gentle envelope: no hover, the hold alone
        let gentle = closed.sink_tau * attitude_lag_slowing(&closed);
        let on_envelope = Nav { v: [0.0, 0.0, -HOVER_HEIGHT_M / gentle], ..at(&closed, rest[0]) };
        assert!((descent_sink_tau(&closed, &on_envelope) - gentle).abs() < 1e-12);
        assert!(!terminal_hover(&closed, &on_envelope));
        let there = terminal_acceleration(&closed, &on_envelope);
        assert!((there[0] - 1.9).abs() < 1e-9 && there[1].abs() < 1e-12, "{there:?}");
        let perfect = Settings { attitude_tau: 0.0, ..closed.clone() };
        let perfect_on_envelope = Nav { v: [0.0, 0.0, -HOVER_HEIGHT_M / perfect.sink_tau], ..at(&perfect, 0.0) };
        assert!((terminal_acceleration(&perfect, &perfect_on_envelope)[0] - 1.9).abs() < 1e-9);
    }

    /// Far from the pad the law holds at the hover height until HOVER_MIN_S after t_f
    /// (on to HOVER_MAX_S while it still moves), or until the propellant would not
    /// cover the error and the reserve, or T_F_TERMINAL_S before the mission's end,
    /// then descends: 10 m up
    /// and 5 m off, at rest, it asks for the weight (plus the horizontal push) before the deadline
    /// and for less than the weight after it; on the pad's axis it descends.
    #[test]
    fn the_terminal_descent_hovers_a_bounded_time_to_fly_out_the_error() {
        let s = Settings::default();
        let at = |x: f64, t: f64| terminal_acceleration(&s, &Nav { t, r: [x, 0.0, HOVER_HEIGHT_M], v: [0.0; 3], mass: 4600.0 });
        let hover = at(5.0, s.t_f + 1.0);
        assert!((hover[2] - onboard::G0).abs() < 1e-9, "{hover:?}");
        assert!(hover[0] < 0.0, "{hover:?}");
        let late = at(5.0, s.t_f + HOVER_MAX_S + 0.1);
        assert!(late[2] < onboard::G0 - 1.0, "{late:?}");
        let centred = at(0.1, s.t_f + 1.0);
        assert!(centred[2] < onboard::G0 - 1.0, "{centred:?}");
        // 40 m off, 30 s into the hover and closing at 1.9 m/s: it goes on while the propellant
        // left is over the reserve (4600 kg: 1850 kg left; and 200 m off with 450 kg, which does
        // not fly out the error, 100 s at the hover's 16 kg/s: it still flies towards the pad),
        // not when the stage is nearly dry (3000 kg: 250 kg left), nor when it has nearly
        // stopped there
        let far = |x: f64, mass: f64, vx: f64| terminal_acceleration(&s, &Nav { t: s.t_f + 30.0, r: [x, 0.0, HOVER_HEIGHT_M], v: [vx, 0.0, 0.0], mass });
        assert!((far(40.0, 4600.0, -1.9)[2] - onboard::G0).abs() < 1e-9, "{:?}", far(40.0, 4600.0, -1.9));
        assert!((far(200.0, 3200.0, -1.9)[2] - onboard::G0).abs() < 1e-9, "{:?}", far(200.0, 3200.0, -1.9));
        assert!(far(40.0, 3000.0, -1.9)[2] < onboard::G0 - 1.0, "{:?}", far(40.0, 3000.0, -1.9));
        assert!(far(40.0, 4600.0, -0.2)[2] < onboard::G0 - 1.0, "{:?}", far(40.0, 4600.0, -0.2));
        // closing on the pad at 5 m/s, hovering: 200 m off it speeds up (the hover's 10 m/s, not
        // the descent's h/5 = 2 m/s), 5 m off it brakes (√(2 a r) = 4.2 m/s)
        let closing = |x: f64| terminal_acceleration(&s, &Nav { t: s.t_f + 1.0, r: [x, 0.0, HOVER_HEIGHT_M], v: [-5.0, 0.0, 0.0], mass: 4600.0 });
        assert!(closing(200.0)[0] < -1.0 && closing(5.0)[0] > 0.5, "{:?} {:?}", closing(200.0), closing(5.0));
        assert!((hover_speed(200.0) - HOVER_SPEED_M_S).abs() < 1e-12 && (hover_speed(5.0) - (2.0 * 0.5 * onboard::G0 * TERMINAL_TILT_MAX.tan() * 5.0).sqrt()).abs() < 1e-12);
        // the hover's speed at its height, the descent's h/5 near the ground
        assert!((hover_speed_at(200.0, HOVER_HEIGHT_M) - HOVER_SPEED_M_S).abs() < 1e-12 && (hover_speed_at(200.0, 2.0) - TERMINAL_VH_PER_M * 2.0).abs() < 1e-12);
        // the latest touchdown 15 s after t_f: the same stage hovers 1 s after t_f, not 6 s after
        // (T_F_TERMINAL_S before the end), even within the first 10 s
        let ending = Settings { touchdown_latest: s.t_f + 15.0, ..Settings::default() };
        let at_end = |t: f64| terminal_acceleration(&ending, &Nav { t, r: [5.0, 0.0, HOVER_HEIGHT_M], v: [0.0; 3], mass: 4600.0 });
        assert!((at_end(s.t_f + 1.0)[2] - onboard::G0).abs() < 1e-9, "{:?}", at_end(s.t_f + 1.0));
        assert!(at_end(s.t_f + 6.0)[2] < onboard::G0 - 1.0, "{:?}", at_end(s.t_f + 6.0));
    }

    /// Past HOVER_MIN_S the hover goes on while the stage closes on the pad at HOVER_MOVING_M_S
    /// scaled with the position loop: in perfect attitude 0.5 m/s (τ_p = 1.5 s); in closed attitude
    /// (τ_p = 1.5 (1 + 3 · 2 · 0.4) = 5.1 s) 0.5 · 1.5/5.1 = 0.147 m/s, so a stage 2 m off closing at
    /// 0.2 m/s still hovers there, at 0.1 m/s, held so for more than τ_p, it descends.
    #[test]
    fn past_its_minimum_the_hover_goes_on_while_the_stage_moves_at_its_loops_pace() {
        let closed = Settings { attitude_tau: 0.4, ..Settings::default() };
        let (_, tau_p) = terminal_horizontal_gains(&closed);
        assert!((tau_p - 5.1).abs() < 1e-12, "{tau_p}");
        let t = closed.t_f + HOVER_MIN_S + 5.0;
        // the same stage, held off the pad at rest (hover_held_off_since) for 6 s, more than τ_p
        let held = Settings { hover_held_since: Some(t - 6.0), ..closed.clone() };
        let hovers = |s: &Settings, x: f64, vx: f64| terminal_hover(s, &Nav { t, r: [x, 0.0, HOVER_HEIGHT_M], v: [vx, 0.0, 0.0], mass: 4600.0 });
        assert!((hover_moving_speed(&closed) - 0.5 * 1.5 / 5.1).abs() < 1e-12);
        assert!(hovers(&held, 2.0, -0.2) && !hovers(&held, 2.0, -0.1));
        // closed attitude, at the hover height, whichever way it moves: a stage its approach
        // carried 0.6 m past the pad, moving away at 0.9 m/s, hovers on while the loop turns it
        // back (rtls_6dof_full run 11 descended there and touched down 2.8 m off); one 2 m off
        // drifting away at 0.1 m/s, held there, descends; one moving across at 0.2 m/s hovers on;
        // sinking at 1 m/s, carried past, it is not called back; perfect attitude: as before
        assert!(hovers(&held, 0.6, 0.9) && !hovers(&held, 2.0, 0.1));
        let across = |s: &Settings, vy: f64| terminal_hover(s, &Nav { t, r: [2.0, 0.0, HOVER_HEIGHT_M], v: [0.0, vy, 0.0], mass: 4600.0 });
        assert!(across(&held, 0.2) && !across(&held, 0.1));
        let sinking = terminal_hover(&closed, &Nav { t, r: [0.6, 0.0, HOVER_HEIGHT_M], v: [0.9, 0.0, -1.0], mass: 4600.0 });
        assert!(!sinking && !hovers(&Settings::default(), 0.6, 0.9) && !across(&Settings::default(), 0.6));
        // perfect attitude: the threshold as it was, exactly, whatever the clock says
        let perfect = Settings::default();
        assert_eq!(hover_moving_speed(&perfect), HOVER_MOVING_M_S);
        assert!(hovers(&perfect, 2.0, -0.55) && !hovers(&perfect, 2.0, -0.45));
        assert!(!hovers(&Settings { hover_held_since: None, ..perfect.clone() }, 2.0, -0.45));
        // within the radius, in closed attitude, it hovers on only while it would coast more than
        // HOVER_STOP_M before the descent's velocity loop stops it (K_v = 0.588/s): 0.3 m/s coasts
        // 0.51 m and hovers, 0.1 m/s coasts 0.17 m and descends; perfect attitude never hovers there
        assert!(hovers(&closed, 0.4, -0.3) && !hovers(&closed, 0.4, -0.1));
        assert!(!hovers(&perfect, 0.4, -0.3) && !hovers(&perfect, 0.4, -1.0));
    }

    /// A stage turning back towards the pad passes through rest: at its turn the loop accelerates
    /// it at K_v r/τ_p, so its speed stays under the threshold 0.75/τ_p for about 2 · 0.75/(K_v r)
    /// = τ_p · HOVER_RADIUS_M / r (K_v = 3/τ_p), under τ_p. So the hover
    /// goes on while the stage has been at rest off the pad for less than τ_p (5.1 s in closed
    /// attitude), and the clock (`hover_held_off_since`) starts when it is first seen so, is
    /// kept while it lasts and is dropped once the stage moves, sinks, or is within the radius;
    /// perfect attitude never starts it.
    #[test]
    fn a_stage_at_rest_off_the_pad_is_held_only_after_tau_p() {
        let closed = Settings { attitude_tau: 0.4, ..Settings::default() };
        let t = closed.t_f + HOVER_MIN_S + 5.0;
        let at = |x: f64, vx: f64, vz: f64| Nav { t, r: [x, 0.0, HOVER_HEIGHT_M], v: [vx, 0.0, vz], mass: 4600.0 };
        let since = |s: Option<f64>| Settings { hover_held_since: s, ..closed.clone() };
        for (clock, hovers) in [(None, true), (Some(t - 1.0), true), (Some(t - 5.0), true), (Some(t - 5.2), false)] {
            assert_eq!(terminal_hover(&since(clock), &at(1.8, 0.05, 0.0)), hovers, "{clock:?}");
        }
        assert_eq!(hover_held_off_since(&closed, &at(1.8, 0.05, 0.0), None), Some(t));
        assert_eq!(hover_held_off_since(&closed, &at(1.8, 0.05, 0.0), Some(t - 3.0)), Some(t - 3.0));
        assert_eq!(hover_held_off_since(&closed, &at(1.8, 0.3, 0.0), Some(t - 3.0)), None);
        assert_eq!(hover_held_off_since(&closed, &at(1.8, 0.05, -1.0), Some(t - 3.0)), None);
        assert_eq!(hover_held_off_since(&closed, &at(0.3, 0.05, 0.0), Some(t - 3.0)), None);
        assert_eq!(hover_held_off_since(&Settings::default(), &at(1.8, 0.05, 0.0), None), None);
        // the turn's time under the threshold, integrated: a stage 1.5 or 2 m past the pad moving
        // away at the threshold, accelerated back at K_v (r/τ_p − v) as its distance r follows, is
        // under it for 1.8 s and 1.3 s, within 10 % of τ_p · HOVER_RADIUS_M / r and well inside τ_p;
        // from 1 m it comes back slower than the threshold all the way (the clock then ends the
        // hover τ_p later, nearer the pad)
        let (kv, tau_p) = terminal_horizontal_gains(&closed);
        let c = hover_moving_speed(&closed);
        let under = |r0: f64| {
            let (mut v, mut r, mut t, dt) = (-c, r0, 0.0, 1e-4);
            while v < c && t < 30.0 {
                v += kv * (r / tau_p - v) * dt;
                r -= v * dt;
                t += dt;
            }
            t
        };
        for r0 in [1.5, 2.0] {
            let estimate = tau_p * HOVER_RADIUS_M / r0;
            assert!((under(r0) - estimate).abs() < 0.1 * estimate && under(r0) < 0.4 * tau_p, "{r0} m: {} s", under(r0));
        }
        assert!(under(1.0) >= 30.0);
    }

    /// The speed test prolongs a hover, it does not call a descending stage back: at the hover
    /// height sinking at 0.1 m/s the closed-attitude stage moving at 0.3 m/s within the radius
    /// hovers on; sinking at 1 m/s there, or 1.5 m below the hover height, it descends.
    #[test]
    fn within_the_radius_only_a_holding_stage_hovers_on_for_its_speed() {
        let closed = Settings { attitude_tau: 0.4, ..Settings::default() };
        let at = |h: f64, vz: f64| terminal_hover(&closed, &Nav { t: closed.t_f + 1.0, r: [0.4, 0.0, h], v: [-0.3, 0.0, vz], mass: 4600.0 });
        assert!(at(HOVER_HEIGHT_M, -0.1));
        assert!(!at(HOVER_HEIGHT_M, -1.0));
        assert!(!at(HOVER_HEIGHT_M - 1.5, -0.1));
    }

    /// The envelope's time-to-go against the envelope flown: dh/dt = −max(v_td, h/τ) integrated
    /// from 10 m (RK4-free: 10⁻⁵ s Euler steps) reaches the pad in τ (1 + ln(10 / (v_td τ))) =
    /// 3.996 s; from 0.3 m, below h₁ = 0.5 m, in 0.3/v_td = 0.6 s.
    #[test]
    fn the_envelopes_time_to_go_is_the_time_the_envelope_takes() {
        let s = Settings::default();
        let flown = |h0: f64| {
            let (mut h, mut t, dt) = (h0, 0.0, 1e-5);
            while h > 0.0 {
                h -= (h / s.sink_tau).max(s.v_td) * dt;
                t += dt;
            }
            t
        };
        for h0 in [10.0, 2.0, 0.3] {
            assert!((envelope_time_to_go(s.sink_tau, s.v_td, h0) - flown(h0)).abs() < 1e-3, "{h0}: {} {}", envelope_time_to_go(s.sink_tau, s.v_td, h0), flown(h0));
        }
        assert!((envelope_time_to_go(s.sink_tau, s.v_td, 10.0) - (1.0 + 20f64.ln())).abs() < 1e-12);
    }

    /// Which envelope the descent flies: in closed attitude a stage at rest at the hover height
    /// with the time for it the gentle one, τ slowed by 1 + 3 · 2/s · 0.4 s = 3.4; perfect
    /// attitude, a stage braking down the normal envelope (8 m/s at 8 m: over 1.5 times the gentle
    /// envelope's 2.35 m/s) and one above the hover height the normal τ. With less time than the
    /// gentle descent's 9.43 s from 10 m before the mission's latest touchdown less
    /// DESCENT_MARGIN_S, the slowest τ that touches down in the time: 8 s where the hover ends at
    /// its latest, τ = 2.6 s; the normal τ where even its 4.0 s do not fit. A stage on its way
    /// down the envelope keeps its τ.
    #[test]
    fn a_closed_attitude_stage_leaves_the_hover_on_the_slowest_envelope_there_is_time_for() {
        let perfect = Settings::default();
        let closed = Settings { attitude_tau: 0.4, ..Settings::default() };
        let early = closed.t_f + 20.0;
        let at = |t: f64, h: f64, vz: f64| Nav { t, r: [0.1, 0.0, h], v: [0.0, 0.0, vz], mass: 4000.0 };
        let takes = |tau: f64, h: f64| envelope_time_to_go(tau, closed.v_td, h);
        let gentle = descent_sink_tau(&closed, &at(early, HOVER_HEIGHT_M, 0.0));
        assert!((gentle - 3.4 * closed.sink_tau).abs() < 1e-12, "{gentle}");
        assert!((takes(gentle, HOVER_HEIGHT_M) - 9.43).abs() < 0.01);
        assert_eq!(descent_sink_tau(&perfect, &at(early, HOVER_HEIGHT_M, 0.0)), perfect.sink_tau);
        assert_eq!(descent_sink_tau(&closed, &at(early, 8.0, -8.0)), closed.sink_tau);
        assert_eq!(descent_sink_tau(&closed, &at(early, 8.0, -3.0)), gentle);
        assert_eq!(descent_sink_tau(&closed, &at(early, 20.0, 0.0)), closed.sink_tau);
        // the last instant with the time for the gentle descent, and just after it
        let end = closed.touchdown_latest - DESCENT_MARGIN_S;
        let last_gentle = end - takes(gentle, HOVER_HEIGHT_M);
        assert_eq!(descent_sink_tau(&closed, &at(last_gentle - 0.01, HOVER_HEIGHT_M, 0.0)), gentle);
        let after = descent_sink_tau(&closed, &at(last_gentle + 0.5, HOVER_HEIGHT_M, 0.0));
        assert!(after < gentle && after > 3.0 && (last_gentle + 0.5 + takes(after, HOVER_HEIGHT_M) - end).abs() < 1e-6, "{after}");
        // the hover ended at its latest: 8 s
        let deadline = closed.touchdown_latest - T_F_TERMINAL_S;
        let fitted = descent_sink_tau(&closed, &at(deadline, HOVER_HEIGHT_M, 0.0));
        assert!((fitted - 2.6).abs() < 0.05 && (takes(fitted, HOVER_HEIGHT_M) - 8.0).abs() < 1e-6, "{fitted}");
        // not even the normal descent's time left
        assert_eq!(descent_sink_tau(&closed, &at(end - 3.9, HOVER_HEIGHT_M, 0.0)), closed.sink_tau);
        // and keeps it on the way down: 4 m up on the envelope, as much later as it takes
        for (t0, tau) in [(early, gentle), (deadline, fitted)] {
            let on_the_way = t0 + takes(tau, HOVER_HEIGHT_M) - takes(tau, 4.0);
            let kept = descent_sink_tau(&closed, &at(on_the_way, 4.0, -4.0 / tau));
            assert!((kept - tau).abs() < 1e-6, "{kept} against {tau}");
        }
    }

    /// The descent from rest at the hover height, flown by a point mass on the law's vertical
    /// acceleration (the thrust cannot pull down): in perfect attitude it starts at idle for
    /// 0.5 s and brakes at up to 1.38 times the weight; in closed attitude it is at idle for under 0.1 s,
    /// its thrust stays within 1.1 times the weight, and it reaches the pad at v_td in the gentle
    /// envelope's time (9.4 s, to within the capture's 0.5 s), the same 0.5 m/s as the normal one.
    #[test]
    fn the_gentle_descent_holds_the_thrust_near_the_weight_and_lands_at_v_td() {
        let fly = |s: &Settings| {
            let (mut nav, dt) = (Nav { t: s.t_f + 2.0 * HOVER_MIN_S, r: [0.0, 0.0, HOVER_HEIGHT_M], v: [0.0; 3], mass: 4000.0 }, 1e-3);
            let (mut idle, mut most, t0) = (0.0, 0.0f64, nav.t);
            while nav.r[2] > 0.0 {
                let a = terminal_acceleration(s, &nav);
                let d = s.model.drag_acceleration(&nav.r, &nav.v, nav.mass);
                if a[2] <= 1e-9 {
                    idle += dt;
                }
                most = most.max(a[2]);
                nav.v[2] += (a[2] - onboard::G0 + d[2]) * dt;
                nav.r[2] += nav.v[2] * dt;
                nav.t += dt;
            }
            (idle, most / onboard::G0, nav.t - t0, -nav.v[2])
        };
        let perfect = Settings::default();
        let closed = Settings { attitude_tau: 0.4, ..Settings::default() };
        let (idle, most, took, sink) = fly(&perfect);
        assert!(idle > 0.4 && most > 1.3, "perfect: idle {idle} s, {most} g");
        assert!((sink - perfect.v_td).abs() < 0.05, "perfect: {sink} m/s after {took} s");
        let (idle, most, took, sink) = fly(&closed);
        assert!(idle < 0.1 && most < 1.1, "closed: idle {idle} s, {most} g");
        assert!((sink - closed.v_td).abs() < 0.05, "closed: {sink} m/s");
        let planned = envelope_time_to_go(descent_sink_tau(&closed, &Nav { t: closed.t_f, r: [0.0, 0.0, HOVER_HEIGHT_M], v: [0.0; 3], mass: 4000.0 }), closed.v_td, HOVER_HEIGHT_M);
        assert!((took - planned).abs() < 0.5, "closed: {took} s against {planned} s");
    }

    /// The upright cap: perfect attitude the step at LANDING_UPRIGHT_HEIGHT, whatever the height
    /// above it; closed attitude under the terminal law a ramp at UPRIGHT_RAMP_RATE aimed at
    /// LANDING_TILT_MAX UPRIGHT_RAMP_LEAD response times (0.8 s) before the envelope's touchdown:
    /// 1.113 m up is 1 + ln(2.226) = 1.8 s out, 1.5° + 4°/s · (1.8 − 0.8) s = 5.5°; 1.26 m up
    /// (1.924 s), 6.0°; 0.5 m up (1 s), 2.3°, and no step below it: 0.45 m up (0.9 s), 1.9°, and
    /// LANDING_TILT_MAX from 0.4 m (0.8 s) down; perfect attitude and a plan being flown keep the
    /// step.
    #[test]
    fn in_closed_attitude_the_tilt_cap_ramps_down_before_touchdown() {
        let perfect = Settings::default();
        let closed = Settings { attitude_tau: 0.4, ..Settings::default() };
        let at = |h: f64| Nav { t: 0.0, r: [0.0, 0.0, h], v: [0.0, 0.0, -h], mass: 4600.0 };
        assert_eq!(landing_tilt_cap(&perfect, &at(0.4), true), LANDING_TILT_MAX);
        assert_eq!(landing_tilt_cap(&closed, &at(0.4), true), LANDING_TILT_MAX);
        assert_eq!(landing_tilt_cap(&perfect, &at(0.6), true), f64::INFINITY);
        assert_eq!(landing_tilt_cap(&perfect, &at(1.26), true), f64::INFINITY);
        assert_eq!(landing_tilt_cap(&closed, &at(1.113), false), f64::INFINITY);
        let h18 = 0.5 * 0.8f64.exp();
        assert!((landing_tilt_cap(&closed, &at(h18), true).to_degrees() - 5.5).abs() < 1e-9);
        assert!((landing_tilt_cap(&closed, &at(1.26), true).to_degrees() - (1.5 + 4.0 * (1.0 + 2.52f64.ln() - 0.8))).abs() < 1e-9);
        assert!((landing_tilt_cap(&closed, &at(0.5), true).to_degrees() - 2.3).abs() < 1e-9);
        // on the v_td part of the envelope below 0.5 m: h / v_td to go
        let slow = |h: f64| Nav { t: 0.0, r: [0.0, 0.0, h], v: [0.0, 0.0, -closed.v_td], mass: 4600.0 };
        assert!((landing_tilt_cap(&closed, &slow(0.45), true).to_degrees() - 1.9).abs() < 1e-9);
        assert_eq!(landing_tilt_cap(&closed, &slow(0.3), true), LANDING_TILT_MAX);
        assert_eq!(landing_tilt_cap(&perfect, &slow(0.45), true), LANDING_TILT_MAX);
        assert_eq!(landing_tilt_cap(&closed, &slow(0.45), false), LANDING_TILT_MAX);
    }

    /// A steady push δ the model leaves out holds the closed-attitude hover off the pad by
    /// δ τ_p / K_v (the horizontal loops have no integral action): 0.3 m/s² along x, the
    /// horizontal acceleration lagging its command by the attitude loop's 0.4 s, the hover (held
    /// at its height) settles 0.3 · 5.1 / 0.588 = 2.60 m off and never reaches the hover radius;
    /// with the estimate compensated (`Settings::unmodelled`) it flies into the radius, where the
    /// descent takes the stage down.
    #[test]
    fn a_compensated_unmodelled_push_no_longer_holds_the_hover_off_the_pad() {
        let delta = 0.3;
        // (where it rests after 120 s, or the time it reaches the hover radius) and the gains
        let fly = |u: f64| {
            let s = Settings { attitude_tau: 0.4, unmodelled: [u, 0.0, 0.0], ..Settings::default() };
            let (mut x, mut v, mut a): (f64, f64, f64) = (8.0, 0.0, 0.0);
            let h = 0.01;
            for k in 0..(120.0 / h) as usize {
                if x.abs() <= HOVER_RADIUS_M {
                    return (None, Some(k as f64 * h));
                }
                let cmd = terminal_acceleration(&s, &Nav { t: s.t_f + 1.0, r: [x, 0.0, HOVER_HEIGHT_M], v: [v, 0.0, 0.0], mass: 3_900.0 })[0];
                a += (cmd - a) * h / 0.4;
                v += (a + delta) * h;
                x += v * h;
            }
            (Some(x), None)
        };
        let (kv, tau_p) = terminal_horizontal_gains(&Settings { attitude_tau: 0.4, ..Settings::default() });
        let (held, _) = fly(0.0);
        let held = held.expect("the uncompensated hover must not reach the radius");
        assert!((held - delta * tau_p / kv).abs() < 0.02, "{held} against {}", delta * tau_p / kv);
        let (_, reached) = fly(delta);
        assert!(reached.is_some_and(|t| t < 20.0), "{reached:?}");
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

    /// The ZEM/ZEV feedback against constant-deceleration kinematics: a stage 9 m up sinking at
    /// 8.5 m/s meets the pad at 0.5 m/s in 2 s at exactly 4 m/s² up (9 − 8.5·2 + 4·2²/2 = 0,
    /// −8.5 + 4·2 = −0.5); the same stage 8 cm higher is asked for less, 8 cm lower for more, and
    /// flown with it from 8 cm high meets the pad at the aim speed.
    #[test]
    fn the_zem_zev_feedback_flies_a_constant_deceleration_path_and_corrects_off_it() {
        let on = zem_zev_acceleration(9.0, -8.5, 2.0, -0.5);
        assert!((on - 4.0).abs() < 1e-12, "{on}");
        let (high, low) = (zem_zev_acceleration(9.08, -8.5, 2.0, -0.5), zem_zev_acceleration(8.92, -8.5, 2.0, -0.5));
        assert!(high < on && low > on, "{high} {low}");
        // flown with it to the end (0.01 s steps), from 8 cm above the path
        let (mut z, mut v, mut t): (f64, f64, f64) = (9.08, -8.5, 0.0);
        while t < 2.0 - 1e-9 {
            let a = zem_zev_acceleration(z, v, (2.0 - t).max(0.01), -0.5);
            z += v * 0.01 + 0.5 * a * 1e-4;
            v += a * 0.01;
            t += 0.01;
        }
        assert!(z.abs() < 1e-3 && (v + 0.5).abs() < 0.02, "{z} {v}");
        // the longest time-to-go: at v_aim = 0 and no least acceleration 1.5 times the constant
        // deceleration's 2 z/s; and a path given it ends at the least acceleration asked
        assert!((longest_time_to_go(9.0, -8.5, 0.0, 0.0) - 1.5 * 2.0 * 9.0 / 8.5).abs() < 1e-12);
        let t = longest_time_to_go(9.0, -8.5, 0.5, 3.0);
        let (zem, zev) = (-9.0 + 8.5 * t, -0.5 + 8.5);
        let a1 = -6.0 * zem / (t * t) + 4.0 * zev / t;
        assert!((a1 - 3.0).abs() < 1e-9, "{a1}");
        // the stopping time of that path is its 2 s; a stage slower than the aim 12 cm up is
        // pushed down over 0.25 s; a climbing one has none
        assert!((stopping_time(9.0, -8.5, 0.5) - 2.0).abs() < 1e-12 && (stopping_time(0.12, -0.46, 0.5) - 0.25).abs() < 1e-12 && stopping_time(9.0, 0.6, 0.5) == 0.0);
    }
}
