//! Acceptance of a DESCENDO solution (spec/descendo.md §8): a verdict, accept or reject with its
//! reason, from the acceptance tolerances of `Settings` and the replay of the plan on the onboard
//! model (`model::replay`).

use super::ignition::IGNITION_LOGIC_THRUST_MIN;
use super::lut::Plan;
use super::flight::{replay, replay_plan};
use super::model::Nav;
use super::settings::Settings;
use super::socp::Trajectory;

/// The replay tolerances grow with the time to go: the first-order-hold plan and the continuous
/// re-propagation drift apart by about 0.5 m and 0.02 m/s per second of horizon at N = 50
/// (measured on the RTLS recovery), and each later replan removes the drift.
pub const REPLAY_POSITION_PER_S: f64 = 0.5;
pub const REPLAY_VELOCITY_PER_S: f64 = 0.02;

/// A judge's verdict on a solution.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    Accept,
    /// Rejected, and why.
    Reject(String),
}

/// The verdict with the measures it was drawn from.
#[derive(Debug, Clone, PartialEq)]
pub struct Judgement {
    pub verdict: Verdict,
    /// The relaxation gap max(σ − |w|) above the minimum thrust [m/s²].
    pub gap: f64,
    /// The replay's miss at t_f [m] and its touchdown-velocity error [m/s].
    pub miss: f64,
    pub verr: f64,
}

/// Hard tests: lossless relaxation (for an engine that cannot idle) and a final mass above the
/// dry mass. Soft: negligible virtual control, a small relaxation gap and a replay that reaches
/// the pad; a solution that misses them is still accepted when its replay beats the `held`
/// plan's replay from the same state (a stale plan only gets worse as the flight leaves it), or,
/// with no plan held, lands nearer than the drag-only ballistic impact.
pub fn judge(s: &Settings, nav: &Nav, best: &Trajectory, held: Option<&Plan>) -> Judgement {
    let t_go = best.t.last().copied().unwrap_or(nav.t) - nav.t;
    let gap = best.relaxation_gap_above_minimum(s.thrust_min, s.thrust_max);
    let (miss, verr) = replay(s, nav, best);
    // A relaxation that is not lossless (σ > |w|) books more propellant than the thrust |w|
    // burns; the replay flies |w|, so it tells whether the plan still lands. For an engine that
    // can idle (the 3 kN default) that is what counts, and a gap is a soft criterion like the
    // virtual control. An engine that cannot throttle below T_min cannot fly a |w| under it:
    // there the gap stays a hard test.
    let gap_hard = s.thrust_min >= IGNITION_LOGIC_THRUST_MIN;
    let within = best.virtual_control <= s.nu_tol
        && gap <= s.gap_tol
        && miss <= s.replay_position_tol.max(REPLAY_POSITION_PER_S * t_go)
        && verr <= s.replay_velocity_tol.max(REPLAY_VELOCITY_PER_S * t_go);
    let held = held.map(|p| replay_plan(s, nav, p));
    // Without a held plan the alternative is the plan-free landing near the ballistic impact
    // point: a plan that lands nearer (in its replay) is taken, and the later steps, from a state
    // nearer the pad, may reach it.
    let coast_miss = if held.is_none() { s.model.ballistic_miss(nav) } else { f64::INFINITY };
    let better_than_held = match held {
        Some((m0, v0)) => miss + 10.0 * verr < m0 + 10.0 * v0,
        None => miss + 10.0 * verr < coast_miss,
    };
    let verdict = if gap_hard && gap > s.gap_tol {
        Verdict::Reject(format!("relaxation not lossless: max(σ − |w|) = {gap:.4} m/s²"))
    } else if best.mass.last().copied().unwrap_or(0.0) < s.dry_mass - 1e-6 {
        Verdict::Reject("plan ends below the dry mass".into())
    } else if !within && !better_than_held {
        Verdict::Reject(format!(
            "virtual control Σ|ν| = {:.3} m/s, max(σ − |w|) = {gap:.4} m/s², replay miss {miss:.2} m / {verr:.2} m/s, not better than the held plan{}",
            best.virtual_control,
            held.map(|(a, b)| format!(" ({a:.1} m / {b:.2} m/s)")).unwrap_or_else(|| format!(" (none held; the ballistic impact {coast_miss:.0} m off)"))
        ))
    } else {
        Verdict::Accept
    };
    Judgement { verdict, gap, miss, verr }
}
