//! The fallback ladder of a guidance step (spec/descendo.md §8, §16, §17), as data: an ordered
//! list of rungs, each a touchdown time and the seed its successive convexification starts from,
//! run under one solve budget; the first rung whose plan is accepted wins. The touchdown times
//! come from one window (`TouchdownWindow`): no earlier than the onboard model's earliest
//! touchdown, later in steps of `T_F_STEP_S` when the step's own fails, never past the mission's
//! latest touchdown. One rule demotes a rung that failed: a held-plan seed that fails is left out
//! of the next `SOCP1_FIRST_STEPS` steps at their own touchdown time.

use super::flight::earliest_touchdown;
use super::model::Nav;
use super::scvx::Report;
use super::settings::Settings;

/// Most SOCP solves one guidance step makes over all its rungs; a step that runs out keeps the
/// held plan, and the next step, one guidance period later, climbs the ladder again from a newer
/// state (spec/descendo.md §8: the recovery ladder may be spread across calls). Seven: the two
/// rungs at the step's touchdown time (a held-plan start of NP = 3 passes, a SOCP 1 start of
/// SOCP 1 and its 3 passes), or, after a demotion, the SOCP 1 start there and the held plan's at
/// the first later time. At ≈ 20 ms a solve in the closed loop on one core (build, solve,
/// replay) that is ≈ 140 ms, within DESIGN.md §9's p99 of 150 ms. Counted, not timed, so a run
/// stays a pure function of its inputs.
pub const STEP_SOLVE_BUDGET: u32 = 7;

/// The demotion of a held-plan seed that failed: this many steps leave it out at their own
/// touchdown time (a later time of the same step still tries it first). The held-plan start
/// fails in streaks of 10–25 steps where the flight has left the held plan's velocities
/// (docs/descendo_notes.md); 4, a quarter of the shorter streaks, tries it again within 4 s
/// once the flight lets it, and spares each step of a streak its three warm passes.
pub const SOCP1_FIRST_STEPS: u32 = 4;

/// The step of the touchdown-time window [s]: a failed step's first later time lies at least
/// this far past its own and past the earliest touchdown (a plan to the earliest itself is a
/// last-moment full-thrust stop), the next one this far again. 5 s, the order of the fall-time
/// error a ±30 % drag error makes from h_s and of the nominal RTLS's margin over its earliest
/// touchdown (t_f = 390 s against 383.4 s at h_s).
pub const T_F_STEP_S: f64 = 5.0;
/// Later touchdown times a failed step tries: two, so a failing step costs at most three times
/// a normal one (and stays within `STEP_SOLVE_BUDGET`).
pub const T_F_RETRIES: usize = 2;
/// The terminal margin [s]: within this time to go the touchdown time no longer moves (the
/// landing burn is under way), and it stays this far before the mission's latest touchdown
/// (`Settings::touchdown_latest`): twice the terminal descent's lag behind t_f (touchdown
/// within 5 s after it, DESIGN.md §8's mission tolerance), so the stage is down in time.
pub const T_F_TERMINAL_S: f64 = 10.0;
/// How far past the later of the scenario's t_f and the earliest touchdown the retries may reach
/// [s]: 30 s, beyond the fall-time error of a 1.5 drag factor from h_s, so repeated failures
/// cannot push the landing out of the mission's time. The earliest touchdown itself is never
/// capped by it: it is physics, and a plan to before it is infeasible.
pub const T_F_RETRY_SPAN_S: f64 = 30.0;

/// The touchdown times a step may plan to (spec/descendo.md §16).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TouchdownWindow {
    /// The earliest touchdown the onboard model allows (`model::earliest_touchdown`), where the
    /// touchdown time may still move (above h_P, outside the terminal margin, `adapt_t_f`).
    pub earliest: Option<f64>,
    /// The latest touchdown time a retry may reach.
    pub latest: f64,
    /// The latest planned touchdown time of all: the mission's latest touchdown less the terminal
    /// margin.
    pub end: f64,
}

impl TouchdownWindow {
    /// The window of a step from `nav`, for the scenario's settings `s` and the touchdown time
    /// planned so far `t_f_now` (None for the earliest touchdown when the plan is frozen).
    pub fn of(s: &Settings, t_f_now: f64, nav: &Nav, plan_frozen: bool) -> TouchdownWindow {
        let movable = s.adapt_t_f && nav.r[2] > s.h_p && t_f_now - nav.t > T_F_TERMINAL_S && !plan_frozen;
        let earliest = movable.then(|| earliest_touchdown(&Settings { t_f: t_f_now, ..s.clone() }, nav)).filter(|t_e| t_e.is_finite());
        let end = s.touchdown_latest - T_F_TERMINAL_S;
        let latest = (earliest.map_or(s.t_f, |t_e| t_e.max(s.t_f)) + T_F_RETRY_SPAN_S).min(end);
        TouchdownWindow { earliest, latest, end }
    }

    /// The touchdown time a step plans to first: the one planned so far, raised to the earliest
    /// touchdown (no later than `end`); None when it is not raised.
    pub fn raised(&self, t_f_now: f64) -> Option<f64> {
        self.earliest.map(|t_e| t_e.min(self.end)).filter(|&t| t > t_f_now)
    }

    /// The later touchdown times a failed step tries, as shifts from its own `t_f` [s]: the first
    /// at least `T_F_STEP_S` past it and past the earliest touchdown, each next one `T_F_STEP_S`
    /// further, none past `latest`.
    pub fn retries(&self, t_f: f64) -> Vec<f64> {
        let wanted = self.earliest.map_or(T_F_STEP_S, |t_e| (t_e + T_F_STEP_S - t_f).max(T_F_STEP_S));
        let first = wanted.min((self.latest - t_f).max(T_F_STEP_S));
        (0..T_F_RETRIES).map(|k| first + k as f64 * T_F_STEP_S).filter(|d| t_f + d <= self.latest + 1e-9).collect()
    }
}

/// What a rung's successive convexification starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seed {
    /// The held plan, resampled on the new nodes (`Settings::warm_start`): the previous step's
    /// converged SOCP 2 solution, one or two passes from convergence.
    HeldPlan,
    /// A fresh SOCP 1 (the paper's Fig. 4).
    Socp1,
}

impl Seed {
    fn name(self) -> &'static str {
        match self {
            Seed::HeldPlan => "the held plan",
            Seed::Socp1 => "SOCP 1",
        }
    }
}

/// One rung: the touchdown time, as a shift from the step's own [s], and the seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rung {
    pub t_f_shift: f64,
    pub seed: Seed,
}

/// The ladder of a step: at its own touchdown time and then at each later one (`retries`), the
/// held plan first where it may seed (`held_plan`) and is not demoted at the step's own time
/// (`demoted`), then SOCP 1.
pub fn rungs(retries: &[f64], held_plan: bool, demoted: bool) -> Vec<Rung> {
    std::iter::once(0.0)
        .chain(retries.iter().copied())
        .enumerate()
        .flat_map(|(i, t_f_shift)| {
            let held = held_plan && !(i == 0 && demoted);
            held.then_some(Rung { t_f_shift, seed: Seed::HeldPlan }).into_iter().chain(std::iter::once(Rung { t_f_shift, seed: Seed::Socp1 }))
        })
        .collect()
}

/// Whether a failure at the step's own touchdown time, of the report's `status`, is retried at
/// the later times of the window: the solver's (2–4: no plan reaches the pad in the time, which
/// more time may mend) always; the judge's (5: a plan whose replay misses, or that needs virtual
/// control) in perfect attitude only. A setup error (6) never: a later time does not mend a
/// malformed problem.
///
/// Why not the judge's in closed attitude (`Settings::attitude_tau` > 0): there a retry's
/// later touchdown time is flown as a wait, the stage braking on the engine at altitude at low
/// dynamic pressure and in the wind, where the plans' replays drift fastest; the retried plan
/// replays well for a few steps, is rejected again and retried again, and each retry's 5 s stays.
/// rtls_6dof_full run 51 (wind 14 m/s): ten retries from h_s, 54 s of burning above 1 km, t_f
/// moved from 390 s to the mission's end at 440 s, and the stage reached the terminal law 30 m up
/// and 22 m off with no time left to hover: 19 m off at touchdown. Its on-time neighbours in the
/// campaign were retried 0 times. Without the retry the held plan is flown through the rejection
/// and the next step plans again to the same time: run 51 touched down at 419 s, 0.13 m off. In
/// perfect attitude a retried rejection mends the plans of a stage meeting more drag than
/// modelled that weave sideways to reach the pad at t_f (200–400 m off in replay, 20 m at
/// t_f + 5 s; docs/descendo_notes.md).
pub fn retried_later(s: &Settings, status: i32) -> bool {
    match status {
        2..=4 => true,
        5 => s.attitude_tau <= 0.0,
        _ => false,
    }
}

/// Climb the ladder: the rungs at each touchdown time in turn, `fly` flying the seeds of one
/// time (`first_seed_that_lands`), until one lands. A failure at the step's own time that is not
/// `retried_later` ends the climb. What is reported is the accepted rung's outcome, or the step's own
/// time's failure; the solves of every rung count in `rep` (the one budget). Ok: the touchdown
/// shift that landed and its result.
pub fn climb<T>(rungs: &[Rung], s: &Settings, rep: &mut Report, mut fly: impl FnMut(&Settings, &[Seed], &mut Report) -> Result<T, String>) -> Result<(f64, T), String> {
    let mut own_failure = None;
    let mut i = 0;
    while i < rungs.len() {
        let shift = rungs[i].t_f_shift;
        let seeds: Vec<Seed> = rungs[i..].iter().take_while(|r| r.t_f_shift == shift).map(|r| r.seed).collect();
        i += seeds.len();
        if own_failure.is_none() {
            match fly(s, &seeds, rep) {
                Ok(t) => return Ok((0.0, t)),
                Err(why) if retried_later(s, rep.status) => own_failure = Some(why),
                Err(why) => return Err(why),
            }
            continue;
        }
        let later = Settings { t_f: s.t_f + shift, ..s.clone() };
        let mut rep_later = rep.clone();
        match fly(&later, &seeds, &mut rep_later) {
            Ok(t) => {
                rep_later.message.push_str(&format!(" (at t_f {:.2} s, {shift:+.1} s: the plan to {:.2} s failed)", later.t_f, s.t_f));
                *rep = rep_later;
                return Ok((shift, t));
            }
            Err(_) => (rep.solves, rep.iterations, rep.solve_time) = (rep_later.solves, rep_later.iterations, rep_later.solve_time),
        }
    }
    Err(own_failure.unwrap_or_else(|| "no rung to try".into()))
}

/// The seeds of one touchdown time in order, `attempt` flying each, until one succeeds; Err names
/// every seed's reason. Also returns whether a held-plan seed failed (the demotion rule).
pub fn first_seed_that_lands<T>(seeds: &[Seed], rep: &mut Report, mut attempt: impl FnMut(Seed, &mut Report) -> Result<T, String>) -> (Result<T, String>, bool) {
    let mut failed: Vec<(Seed, String)> = Vec::new();
    for &seed in seeds {
        match attempt(seed, rep) {
            Ok(t) => {
                if !failed.is_empty() {
                    let why: Vec<String> = failed.iter().map(|(f, w)| format!("from {}: {w}", f.name())).collect();
                    rep.message.push_str(&format!(" (from {}; {})", seed.name(), why.join("; ")));
                }
                return (Ok(t), failed.iter().any(|(f, _)| *f == Seed::HeldPlan));
            }
            Err(why) => failed.push((seed, why)),
        }
    }
    let demote = failed.iter().any(|(f, _)| *f == Seed::HeldPlan);
    let why = if failed.len() == 1 { failed.remove(0).1 } else { failed.iter().map(|(f, w)| format!("from {}: {w}", f.name())).collect::<Vec<_>>().join("; ") };
    (Err(why), demote)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report() -> Report {
        Report { status: 6, iterations: 0, solve_time: 0.0, solves: 0, accepted: false, message: String::new(), virtual_control: 0.0 }
    }

    #[test]
    fn the_rungs_are_each_touchdown_time_held_plan_first_unless_demoted() {
        let h = |t_f_shift| Rung { t_f_shift, seed: Seed::HeldPlan };
        let c = |t_f_shift| Rung { t_f_shift, seed: Seed::Socp1 };
        assert_eq!(rungs(&[5.0, 10.0], true, false), vec![h(0.0), c(0.0), h(5.0), c(5.0), h(10.0), c(10.0)]);
        // demoted: not at the step's own time, still at the later ones
        assert_eq!(rungs(&[5.0, 10.0], true, true), vec![c(0.0), h(5.0), c(5.0), h(10.0), c(10.0)]);
        assert_eq!(rungs(&[], false, false), vec![c(0.0)]);
    }

    #[test]
    fn the_first_seed_that_lands_wins_and_a_failed_held_plan_is_demoted() {
        let mut rep = report();
        let (out, demote) = first_seed_that_lands(&[Seed::HeldPlan, Seed::Socp1], &mut rep, |seed, _| if seed == Seed::Socp1 { Ok(seed) } else { Err("stale".to_string()) });
        assert_eq!(out, Ok(Seed::Socp1));
        assert!(demote);
        assert!(rep.message.contains("from SOCP 1; from the held plan: stale"), "{}", rep.message);
        let mut tried = Vec::new();
        let (out, demote) = first_seed_that_lands(&[Seed::HeldPlan, Seed::Socp1], &mut report(), |seed, _| {
            tried.push(seed);
            Ok::<_, String>(seed)
        });
        assert_eq!((out, demote), (Ok(Seed::HeldPlan), false));
        assert_eq!(tried, vec![Seed::HeldPlan]);
        let (out, demote) = first_seed_that_lands::<()>(&[Seed::HeldPlan, Seed::Socp1], &mut report(), |seed, _| Err(format!("{seed:?} fails")));
        assert_eq!(out, Err("from the held plan: HeldPlan fails; from SOCP 1: Socp1 fails".to_string()));
        assert!(demote);
    }

    /// The climb goes on to the later times after a solver or judge failure at the step's own,
    /// reports the accepted time's outcome with the solves of every rung counted, and stops at a
    /// setup error.
    #[test]
    fn the_climb_counts_every_rungs_solves_and_stops_at_a_setup_error() {
        let s = Settings::default();
        let ladder = rungs(&[5.0, 10.0], false, false);
        let mut rep = report();
        let mut times = Vec::new();
        let out = climb(&ladder, &s, &mut rep, |s, _, rep| stand_in(s, rep, &mut times, 399.0, 2, 3));
        assert_eq!(out, Ok((10.0, 400.0)));
        assert_eq!(times, vec![390.0, 395.0, 400.0]);
        assert_eq!(rep.solves, 9);
        assert_eq!(rep.status, 0);
        let mut rep = report();
        let out = climb::<()>(&ladder, &s, &mut rep, |_, _, rep| {
            rep.solves += 1;
            rep.status = 6;
            Err("malformed".into())
        });
        assert_eq!(out, Err("malformed".into()));
        assert_eq!(rep.solves, 1);
        // every time failing: the step's own failure is reported, the solves of all counted
        let mut rep = report();
        let out = climb(&ladder, &s, &mut rep, |s, _, rep| stand_in(s, rep, &mut Vec::new(), f64::INFINITY, 5, 2));
        assert_eq!(out, Err("status 5 at 390".into()));
        assert_eq!((rep.solves, rep.status), (6, 5));
    }

    /// A rung flown on a stand-in for the solver and the judge: `solves` solves, the touchdown
    /// time recorded in `times`, a plan (status 0) at a time past `lands_after` [s], else a
    /// failure of `status`.
    fn stand_in(s: &Settings, rep: &mut Report, times: &mut Vec<f64>, lands_after: f64, status: i32, solves: u32) -> Result<f64, String> {
        times.push(s.t_f);
        rep.solves += solves;
        if s.t_f > lands_after {
            rep.status = 0;
            Ok(s.t_f)
        } else {
            rep.status = status;
            Err(format!("status {status} at {}", s.t_f))
        }
    }

    /// Closed attitude: a plan the judge rejects at the step's own time is not retried later (the
    /// held plan is kept, no later time tried, no solve spent on one); a failure to find a plan
    /// is, as in perfect attitude, where a rejection is retried too.
    #[test]
    fn in_closed_attitude_a_rejected_plan_is_not_retried_later() {
        let closed = Settings { attitude_tau: 0.4, ..Settings::default() };
        let ladder = rungs(&[5.0, 10.0], false, false);
        for (s, status, retried) in [(&closed, 5, false), (&closed, 2, true), (&closed, 4, true), (&Settings::default(), 5, true), (&closed, 6, false)] {
            let (mut rep, mut times) = (report(), Vec::new());
            let out = climb(&ladder, s, &mut rep, |s, _, rep| stand_in(s, rep, &mut times, 391.0, status, 1));
            assert_eq!(retried_later(s, status), retried, "status {status}");
            if retried {
                assert_eq!((out, times), (Ok((5.0, 395.0)), vec![390.0, 395.0]), "status {status}");
            } else {
                assert_eq!((out, times, rep.solves, rep.status), (Err(format!("status {status} at 390")), vec![390.0], 1, status));
            }
        }
    }

    /// The window: the retries step T_F_STEP_S from the later of t_f and the earliest touchdown
    /// (with the step's slack), no further than `latest`; the raise is capped at `end`.
    #[test]
    fn the_touchdown_window_steps_from_the_earliest_touchdown_within_the_missions_time() {
        let w = TouchdownWindow { earliest: Some(393.0), latest: 423.0, end: 440.0 };
        assert_eq!(w.raised(390.0), Some(393.0));
        assert_eq!(w.raised(395.0), None);
        assert_eq!(w.retries(393.0), vec![5.0, 10.0]);
        let w = TouchdownWindow { earliest: Some(400.0), latest: 420.0, end: 440.0 };
        assert_eq!(w.retries(390.0), vec![15.0, 20.0]);
        let w = TouchdownWindow { earliest: Some(400.0), latest: 408.0, end: 408.0 };
        assert_eq!(w.raised(390.0), Some(400.0));
        assert_eq!(w.retries(400.0), vec![5.0]);
        let w = TouchdownWindow { earliest: Some(400.0), latest: 403.0, end: 403.0 };
        assert_eq!(w.retries(400.0), vec![] as Vec<f64>);
        let w = TouchdownWindow { earliest: Some(450.0), latest: 440.0, end: 440.0 };
        assert_eq!(w.raised(390.0), Some(440.0));
    }
}
