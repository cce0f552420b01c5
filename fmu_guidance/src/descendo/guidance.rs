//! One DESCENDO guidance step (the paper's Fig. 4, spec/descendo.md §1, §8, §17): frozen? → the
//! touchdown-time window → the fallback ladder (`ladder`), each rung a successive convexification
//! (`scvx`) judged (`judge`) → the accepted plan held (the look-up table the commands are
//! interpolated from, `lut`). With an engine that cannot idle, the rung also places the coast arcs
//! and ignitions (`ignition`).

use super::ignition::{Burns, IGNITION_LOGIC_THRUST_MIN, burn_schedule, with_landing_burn_from};
use super::judge::{Verdict, judge};
use super::ladder::{SOCP1_FIRST_STEPS, STEP_SOLVE_BUDGET, Seed, TouchdownWindow, climb, first_seed_that_lands, rungs};
use super::lut::Plan;
use super::model::Nav;
use super::scvx::{Report, resample, retrograde, socp1_problem, socp2_passes, solve, steering_bounds};
use super::settings::{Settings, plan_frozen};
use super::socp::{BurnSchedule, Problem, Trajectory, Vehicle};
use crate::vec3::norm;

/// Weight of the landing error in the nearest-point SOCP 1 [per km, against −z[N]]. Assumed: 100,
/// so a metre of miss outweighs 10 % of the mass (≈ 400 kg at the landing): the nearest point
/// first, then the propellant.
pub const LANDING_ERROR_WEIGHT_PER_KM: f64 = 100.0;

/// The guidance state across steps.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Descendo {
    pub plan: Option<Plan>,
    pub solves: u32,
    pub steps: u32,
    /// The burns committed so far (coast-arc planning only, see `plan_burns`).
    pub burns: Burns,
    /// The planned touchdown time's shift from Settings::t_f so far [s] (the window's raise to
    /// the earliest touchdown and the ladder's later rungs, with `Settings::adapt_t_f`).
    pub t_f_shift: f64,
    /// Steps left that leave the held-plan seed out at their own touchdown time
    /// (`ladder::SOCP1_FIRST_STEPS`).
    pub socp1_first_steps: u32,
}

impl Descendo {
    /// The settings with the planned touchdown time adapted so far (what the step plans to and
    /// what the commands' frozen-plan test uses).
    pub fn effective(&self, s: &Settings) -> Settings {
        Settings { t_f: s.t_f + self.t_f_shift, ..s.clone() }
    }

    /// One guidance step from the navigated state: frozen? → window → ladder → the plan held.
    pub fn step(&mut self, s: &Settings, nav: &Nav) -> Report {
        let mut rep = Report { status: 6, iterations: 0, solve_time: 0.0, solves: 0, accepted: false, message: String::new(), virtual_control: 0.0 };
        let s_now = self.effective(s);
        let frozen = self.plan.is_some() && plan_frozen(&s_now, nav);
        // The touchdown time (spec/descendo.md §16): never earlier than the earliest touchdown
        // the onboard model allows (a stage meeting more drag than modelled falls slower, and the
        // thrust points up: nothing brings it down sooner), later when the step fails (the
        // ladder), never past the mission's latest touchdown.
        let window = TouchdownWindow::of(s, s_now.t_f, nav, frozen);
        let mut raised = None;
        if let Some(t_f) = window.raised(s_now.t_f) {
            self.t_f_shift = t_f - s.t_f;
            let t_e = window.earliest.unwrap_or(t_f);
            raised = Some(if t_e > window.end {
                format!(" (t_f raised from {:.2} s to {:.2} s, {} s before the mission's end; the onboard model's earliest touchdown is {t_e:.2} s)", s_now.t_f, window.end, super::ladder::T_F_TERMINAL_S)
            } else {
                format!(" (t_f raised from {:.2} s to {t_e:.2} s, the earliest touchdown the onboard model allows)", s_now.t_f)
            });
        }
        self.climb(&self.effective(s), nav, &window, &mut rep);
        if let Some(why) = raised {
            rep.message.push_str(&why);
        }
        self.solves += rep.solves;
        rep
    }

    /// The ladder at the touchdown time `s.t_f` and the later ones of `window`.
    fn climb(&mut self, s: &Settings, nav: &Nav, window: &TouchdownWindow, rep: &mut Report) {
        let t_go = s.t_f - nav.t;
        if self.plan.is_some() && plan_frozen(s, nav) {
            rep.status = 7;
            rep.message = format!("plan frozen (t_go = {t_go:.2} s, h = {:.1} m)", nav.r[2]);
            return;
        }
        if t_go < 1.0 {
            rep.message = format!("t_f = {} s leaves no horizon at t = {} s", s.t_f, nav.t);
            return;
        }
        let first = self.steps == 0;
        self.steps += 1;
        let demoted = self.socp1_first_steps > 0;
        self.socp1_first_steps = self.socp1_first_steps.saturating_sub(1);
        // Time of flight as a decision: every failure above h_P is retried later (no solution, or
        // one rejected: with the steering flown across the real flow in the replay, a plan that
        // misses there reached the pad on time only by a push along its flight path that no
        // aerodynamic force gives).
        let movable = s.adapt_t_f && nav.r[2] > s.h_p && t_go > super::ladder::T_F_TERMINAL_S;
        let retries = if movable { window.retries(s.t_f) } else { Vec::new() };
        let held_plan = s.warm_start && !first && self.plan.is_some() && nav.r[2] > s.h_p;
        let ladder = rungs(&retries, held_plan, demoted);
        match climb(&ladder, s, rep, |s, seeds, rep| self.rung(s, nav, first, seeds, rep)) {
            Ok((shift, tr)) => {
                self.t_f_shift += shift;
                self.plan = Some(Plan::from_trajectory(&tr));
            }
            Err(why) => rep.message = format!("{why}; the previous plan is kept"),
        }
    }

    /// The rungs of one touchdown time: one burn to touchdown from the first seed that lands, or
    /// coast arcs and ignitions (`plan_burns`). A held-plan seed that failed is demoted.
    fn rung(&mut self, s: &Settings, nav: &Nav, first: bool, seeds: &[Seed], rep: &mut Report) -> Result<Trajectory, String> {
        if self.plans_ignitions(s) {
            return self.plan_burns(s, nav, first, seeds, rep);
        }
        let (out, demote) = first_seed_that_lands(seeds, rep, |seed, rep| self.plan_to(s, nav, first, seed, BurnSchedule::always(s.nodes), s.thrust_min, rep).and_then(|(tr, stage, _)| self.judge(s, nav, tr, stage, rep)));
        if demote {
            self.socp1_first_steps = SOCP1_FIRST_STEPS;
        }
        out
    }

    /// Whether this step places coast arcs and ignitions (an engine that cannot idle, before its
    /// landing burn is lit): the windows come from the whole plan, not from its next seconds.
    fn plans_ignitions(&self, s: &Settings) -> bool {
        s.thrust_min >= IGNITION_LOGIC_THRUST_MIN && !self.burns.landing
    }

    /// Where the SOCP 2 passes' stopping rule looks: the command of the next guidance period with
    /// the warm start (the next step goes on from the rest of the plan), the whole plan without it
    /// and where the plan places ignitions (its far nodes decide when the engine lights).
    fn pass_horizon(&self, s: &Settings, nav: &Nav) -> f64 {
        if s.warm_start && !self.plans_ignitions(s) { nav.t + s.guidance_period } else { f64::INFINITY }
    }

    /// Coast arcs and ignitions (spec/descendo.md §7) for an engine whose minimum thrust cannot
    /// act as a coast: a relaxed stage (minimum thrust 0, from the first of `seeds` that lands)
    /// places the burns; its windows with T > ½ T_min, as many as the engine may still light
    /// (`ignition::burn_schedule`), become the lossless stage's schedule, engine off outside them
    /// and within [T_min, T_max] inside. An ignition is committed once it falls within the next
    /// guidance period; once the engine is in the plan's last window, it burns to touchdown.
    fn plan_burns(&mut self, s: &Settings, nav: &Nav, first: bool, seeds: &[Seed], rep: &mut Report) -> Result<Trajectory, String> {
        // the engine burns now when a committed burn is under way in the held plan
        let burning_now = self.burns.lit > 0 && self.plan.as_ref().is_some_and(|p| nav.mass * norm(&p.w_at(nav.t)) > 0.5 * s.thrust_min);
        let (relaxed, demote) = first_seed_that_lands(seeds, rep, |seed, rep| self.plan_to(s, nav, first, seed, BurnSchedule::always(s.nodes), 0.0, rep));
        if demote {
            self.socp1_first_steps = SOCP1_FIRST_STEPS;
        }
        let (relaxed, _, relaxed_problem) = relaxed.map_err(|e| format!("relaxed stage: {e}"))?;
        let mut burns = burn_schedule(&relaxed, s.thrust_min, self.burns.windows_left(burning_now), burning_now);
        let lossless = if nav.r[2] > s.h_p {
            // 2–4 SOCP 2 passes about the relaxed solution, engine off outside the windows
            let p = Problem { burns: burns.clone(), vehicle: Vehicle { thrust_min: s.thrust_min, ..relaxed_problem.vehicle }, ..relaxed_problem };
            socp2_passes(s, nav, p, relaxed, s.passes.clamp(2, 4), false, self.pass_horizon(s, nav), STEP_SOLVE_BUDGET, rep).map(|(_, tr)| (tr, "SOCP 2"))
        } else {
            // Below h_P (SOCP 1 only, a fraction of a second per node): the relaxed burn seldom
            // starts exactly on a node, and an engine that cannot throttle below T_min has a
            // narrow window of feasible ignition nodes; try the neighbours of the landing burn's
            // start, nearest first, then burning from now.
            let detected = burns.burn_windows().last().map_or(0, |w| w.0) as i64;
            let mut out = Err(String::new());
            let mut tried = Vec::new();
            for k in [detected, detected - 1, detected + 1, detected - 2, detected + 2, 0] {
                if k < 0 || k > s.nodes as i64 - 2 || tried.contains(&k) {
                    continue;
                }
                tried.push(k);
                let candidate = with_landing_burn_from(&burns, k as usize);
                out = self.plan_to(s, nav, false, Seed::Socp1, candidate.clone(), s.thrust_min, rep).map(|(tr, stage, _)| (tr, stage));
                burns = candidate;
                if out.is_ok() {
                    break;
                }
            }
            out
        };
        let windows = burns.burn_windows();
        let (tr, stage) = lossless.map_err(|e| format!("lossless stage (burns at nodes {windows:?}): {e}"))?;
        let tr = self.judge(s, nav, tr, stage, rep)?;
        let span = |w: &(usize, usize)| format!("{:.2}–{:.2} s", tr.t[w.0], tr.t[w.1 - 1]);
        rep.message = format!("{} — burns {}", rep.message, windows.iter().map(span).collect::<Vec<_>>().join(", "));
        if let Some(t_ig) = self.burns.commit(&burns, &tr.t, nav.t, s.guidance_period, burning_now) {
            rep.message.push_str(&format!(" (ignition at {t_ig:.2} s committed)"));
        }
        if self.burns.landing {
            rep.message.push_str(" (landing burn)");
        }
        Ok(tr)
    }

    /// One rung's successive convexification: SOCP 1, then above h_P the SOCP 2 passes, for a
    /// landing at t_f, with the engine burning on the windows of `burns` and the given minimum
    /// thrust; with `Seed::HeldPlan`, the SOCP 2 passes about the held plan instead of SOCP 1.
    /// SOCP 1's own fallbacks: above h_P, where it is infeasible (frozen drag, no steering) and
    /// SOCP 2 may not be, the held plan seeds the passes; below h_P, where SOCP 1 is the plan and
    /// the pad is out of reach, the nearest reachable point (the two-problem approach,
    /// spec/descendo.md §16), a soft landing plan the next steps may bring nearer. Err: why no
    /// solution.
    #[allow(clippy::too_many_arguments)]
    fn plan_to(&self, s: &Settings, nav: &Nav, first: bool, seed: Seed, burns: BurnSchedule, thrust_min: f64, rep: &mut Report) -> Result<(Trajectory, &'static str, Problem), String> {
        let mut problem = socp1_problem(s, nav, self.plan.as_ref(), burns, thrust_min);
        let seeding = nav.r[2] > s.h_p;
        let horizon = self.pass_horizon(s, nav);
        let times: Vec<f64> = (0..s.nodes).map(|k| nav.t + k as f64 * problem.dt()).collect();
        if seed == Seed::HeldPlan {
            let held = self.plan.as_ref().ok_or("no held plan to start from")?;
            let start = resample(held, nav, &times);
            return socp2_passes(s, nav, problem, start, s.passes, true, horizon, STEP_SOLVE_BUDGET, rep).map(|(p, tr)| (tr, "SOCP 2", p));
        }
        // Below h_P SOCP 1 is the plan: it gets SOCP 2's incidence limit and aerodynamic steering,
        // about the held plan (it is flown from there, and its slow last nodes fall under
        // incidence_min_q and are free), so that it asks only for what the command can realise
        // (the body within steering_tilt_max of retrograde above incidence_min_q). An engine that
        // cannot hover keeps the unconstrained SOCP 1.
        if let (false, Some(held), true) = (seeding, &self.plan, thrust_min < IGNITION_LOGIC_THRUST_MIN) {
            let reference = resample(held, nav, &times);
            problem.incidence = Some((retrograde(s, &reference.r, &reference.v), s.incidence_max.cos()));
            problem.lift = Some(steering_bounds(s, &reference, &reference.v));
        }
        let mut best = match (solve(s, &problem, STEP_SOLVE_BUDGET, rep), &self.plan) {
            (Ok(t), _) => t,
            (Err(_), Some(held)) if seeding => resample(held, nav, &times),
            // (an engine that cannot hover searches its ignition nodes instead, `plan_burns`)
            (Err((code, why)), _) if !seeding && thrust_min < IGNITION_LOGIC_THRUST_MIN && matches!(code, 2..=4) => {
                let nearest = Problem { landing_error_weight: Some(LANDING_ERROR_WEIGHT_PER_KM), ..problem.clone() };
                match solve(s, &nearest, STEP_SOLVE_BUDGET, rep) {
                    Ok(t) => {
                        problem = nearest;
                        t
                    }
                    Err((code2, why2)) => {
                        rep.status = code2;
                        return Err(format!("SOCP 1 failed: {why}; to the nearest point: {why2}"));
                    }
                }
            }
            (Err((code, why)), _) => {
                rep.status = code;
                return Err(format!("SOCP 1 failed: {why}"));
            }
        };
        let mut stage = if problem.landing_error_weight.is_some() { "SOCP 1 to the nearest reachable point" } else { "SOCP 1" };
        if seeding {
            let passes = if first { s.passes_first } else { s.passes };
            (problem, best) = socp2_passes(s, nav, problem, best, passes, false, horizon, STEP_SOLVE_BUDGET, rep)?;
            stage = "SOCP 2";
        }
        Ok((best, stage, problem))
    }

    /// The judge's verdict on a rung's solution (`judge::judge`, against the held plan), in the
    /// step's report. Err: why rejected.
    fn judge(&self, s: &Settings, nav: &Nav, best: Trajectory, stage: &str, rep: &mut Report) -> Result<Trajectory, String> {
        rep.virtual_control = best.virtual_control;
        let j = judge(s, nav, &best, self.plan.as_ref());
        match j.verdict {
            Verdict::Reject(r) => {
                rep.status = 5;
                Err(format!("{stage} solution rejected: {r}"))
            }
            Verdict::Accept => {
                rep.accepted = true;
                rep.message = format!(
                    "{stage} accepted: {:.1} kg of propellant to touchdown at {:.1} s, replay miss {:.2} m / {:.2} m/s, gap {:.1e}",
                    best.propellant(),
                    best.t.last().copied().unwrap_or(nav.t),
                    j.miss,
                    j.verr,
                    j.gap
                );
                Ok(best)
            }
        }
    }
}

/// The RTLS state at h_s (t = 276 s) of the plant's open-loop reference run (spec/plant.md §8),
/// in the RP frame: the recovery state the guidance tests and benchmarks start from.
pub const RTLS_AT_H_S: Nav = Nav { t: 276.0, r: [9779.81, 1234.97, 25012.21], v: [-514.976, 0.977, -688.883], mass: 5135.25 };

/// The DRL state at the switch to the recovery phase (283.94 s) of the closed-loop nominal DRL
/// (examples/scenarios/drl.json, flown by examples/run_mission.py), in its RP frame 340 km
/// downrange: a shallow, fast re-entry with 1.8 times the RTLS mass, planned with
/// [`DRL_THRUST_MAX_N`] and t_f = [`DRL_T_F_S`] as the scenario sets them.
pub const DRL_AT_H_S: Nav = Nav { t: 283.94, r: [-20196.52, 965.04, 24954.75], v: [1197.561, -2.581, -762.699], mass: 11644.08 };
/// gui.thrust_max and t_f of examples/scenarios/drl.json [N], [s].
pub const DRL_THRUST_MAX_N: f64 = 600e3;
pub const DRL_T_F_S: f64 = 384.0;


#[cfg(test)]
mod tests {
    use super::*;
    use crate::descendo::ladder::{T_F_RETRY_SPAN_S, T_F_TERMINAL_S};
    use crate::descendo::flight::earliest_touchdown;

    pub fn rtls_at_h_s() -> Nav {
        RTLS_AT_H_S
    }

    #[test]
    fn first_guidance_step_from_h_s_is_accepted_and_lossless() {
        let s = Settings::default();
        let mut g = Descendo::default();
        let rep = g.step(&s, &rtls_at_h_s());
        eprintln!("{rep:?}");
        assert!(rep.accepted, "{}", rep.message);
        let plan = g.plan.as_ref().unwrap();
        // Independent estimate: the first SOCP 2 pass on this state, written again in cvxpy and
        // solved by ECOS and clarabel-python (examples/descendo_cvxpy.py `socp2_model`,
        // tests/test_descendo_cross_solver.py), needs 491.46 kg. The accepted plan is two more
        // passes on, each re-linearising the drag; they move the optimum by well under 2 %
        // (measured 490.8 kg, −0.13 %).
        const CVXPY_SOCP2_FIRST_PASS_KG: f64 = 491.46;
        assert!((plan.propellant() / CVXPY_SOCP2_FIRST_PASS_KG - 1.0).abs() < 0.02, "{} kg", plan.propellant());
        assert_eq!(plan.touchdown_time(), 390.0);
    }

    /// A touchdown time the stage cannot make from h_s (the drag-only fall from there takes
    /// ≈ 100 s and the landing burn more): with t_f fixed the step fails; adapted, t_f is raised
    /// to the earliest touchdown at least (and retried later if that fails), and the plan lands
    /// at the t_f it succeeded with.
    #[test]
    fn a_step_that_fails_is_retried_with_a_later_touchdown_time() {
        let early = Settings { t_f: 378.0, ..Settings::default() };
        let mut fixed = Descendo::default();
        let rep = fixed.step(&Settings { adapt_t_f: false, ..early.clone() }, &rtls_at_h_s());
        assert!(!rep.accepted, "{}", rep.message);
        let mut g = Descendo::default();
        let rep = g.step(&early, &rtls_at_h_s());
        eprintln!("{}", rep.message);
        assert!(rep.accepted, "{}", rep.message);
        let t_e = earliest_touchdown(&early, &rtls_at_h_s());
        assert!(t_e > early.t_f && g.t_f_shift >= t_e - early.t_f - 1e-9 && g.t_f_shift <= t_e - early.t_f + T_F_RETRY_SPAN_S, "{} (earliest {t_e})", g.t_f_shift);
        assert_eq!(g.plan.as_ref().unwrap().touchdown_time(), early.t_f + g.t_f_shift);
        assert_eq!(g.effective(&early).t_f, early.t_f + g.t_f_shift);
    }

    /// A step counts one of the demoted steps off (`ladder::SOCP1_FIRST_STEPS`; the rule itself in
    /// the ladder's unit tests).
    #[test]
    fn a_step_counts_one_demoted_step_off() {
        let s = Settings::default();
        let nav = rtls_at_h_s();
        let mut g = Descendo::default();
        assert!(g.step(&s, &nav).accepted);
        g.socp1_first_steps = SOCP1_FIRST_STEPS;
        g.step(&s, &nav);
        assert_eq!(g.socp1_first_steps, SOCP1_FIRST_STEPS - 1);
    }

    /// The planned touchdown time stays T_F_TERMINAL_S before the mission's end: t_f =
    /// 378 s from h_s (the earliest touchdown 383.2 s) with the mission ending at 390 s is raised
    /// to 380 s, not beyond, and a retry does not pass it either.
    #[test]
    fn the_touchdown_time_stays_before_the_missions_end() {
        let s = Settings { t_f: 378.0, touchdown_latest: 390.0, ..Settings::default() };
        let t_e = earliest_touchdown(&s, &rtls_at_h_s());
        assert!(t_e > s.touchdown_latest - T_F_TERMINAL_S, "{t_e}");
        let mut g = Descendo::default();
        let rep = g.step(&s, &rtls_at_h_s());
        assert!((g.effective(&s).t_f - (s.touchdown_latest - T_F_TERMINAL_S)).abs() < 1e-9, "{}: {}", g.effective(&s).t_f, rep.message);
        assert!(rep.message.contains("before the mission's end"), "{}", rep.message);
    }

    /// The earliest touchdown is a floor however far past the scenario's t_f it lies (a stage
    /// meeting much more drag than modelled): t_f = 340 s, 43 s before the nominal RTLS h_s
    /// state's earliest touchdown, is raised to it and the step plans, where a raise capped at
    /// the retries' span past t_f left every plan infeasible.
    #[test]
    fn the_earliest_touchdown_is_not_capped_by_the_retry_span() {
        let s = Settings { t_f: 340.0, ..Settings::default() };
        let t_e = earliest_touchdown(&s, &rtls_at_h_s());
        assert!(t_e > s.t_f + T_F_RETRY_SPAN_S, "{t_e}");
        let mut g = Descendo::default();
        let rep = g.step(&s, &rtls_at_h_s());
        assert!(rep.accepted, "{}", rep.message);
        let t_f = g.plan.as_ref().unwrap().touchdown_time();
        assert!(t_f >= t_e - 1e-9 && t_f <= t_e + T_F_RETRY_SPAN_S, "{t_f} against the earliest {t_e}");
    }
}

#[cfg(test)]
mod closed_loop_tests {
    use super::*;
    use crate::descendo::judge::{REPLAY_POSITION_PER_S, REPLAY_VELOCITY_PER_S};
    use crate::descendo::flight::{fly_onboard, replay_plan};

    /// Fly the onboard point mass from h_s under DESCENDO at 1 Hz (commands and planned
    /// steering held 0.1 s, RK4): on its own model the guidance never fails
    /// to solve, and the plan it holds at every step still lands from the flown state.
    #[test]
    fn repeated_guidance_steps_keep_a_landing_plan() {
        let s = Settings::default();
        let mut g = Descendo::default();
        let mut nav = tests::rtls_at_h_s();
        let mut accepted = 0;
        let mut worst: (f64, f64) = (0.0, 0.0);
        for _ in 0..40 {
            let rep = g.step(&s, &nav);
            assert!(matches!(rep.status, 0 | 1 | 5), "t = {}: {} {}", nav.t, rep.status, rep.message);
            accepted += rep.accepted as usize;
            let plan = g.plan.clone().expect("a plan");
            let (miss, verr) = replay_plan(&s, &nav, &plan);
            // within the replay tolerances of a fresh solution at this time to go
            let t_go = g.effective(&s).t_f - nav.t;
            assert!(miss <= s.replay_position_tol.max(REPLAY_POSITION_PER_S * t_go), "t = {}: held plan misses by {miss} m", nav.t);
            assert!(verr <= s.replay_velocity_tol.max(REPLAY_VELOCITY_PER_S * t_go), "t = {}: held plan lands at {verr} m/s off", nav.t);
            worst = (worst.0.max(miss), worst.1.max(verr));
            fly_onboard(&s, &plan, &mut nav, 1.0);
        }
        eprintln!("{accepted} of 40 accepted; worst held-plan replay {:.1} m / {:.2} m/s", worst.0, worst.1);
        // On its own model every step should be accepted (measured: 40 of 40; worst replay 4.1 m,
        // 0.52 m/s); two rejections are allowed for rounding near the acceptance thresholds.
        assert!(accepted >= 38, "{accepted} of 40 steps accepted");
    }

    /// The successive convexification started from the held plan (`Settings::warm_start`)
    /// against the paper's Fig. 4 (SOCP 1 seeds every step): the same recovery flown on the
    /// onboard model from h_s to t_f under each. The warm start needs under 70 % of the SOCPs,
    /// burns no more propellant (within 1 %), has at least 90 % of its steps accepted, and is
    /// within 2 m of the pad at its t_f. (Measured: 119 against 485 SOCPs — 234 with the passes
    /// stopped on all nodes, `PASS_STOP_DW_M_S2` — 494.8 against 547.3 kg, 109 of 114 and 94 of
    /// 115 steps accepted, 1.1 m and 9.6 m above the pad at t_f: SOCP 1's seed, ≈ 60 m/s² from
    /// the converged plan, leaves three passes short of convergence and the SOCP-1-seeded steps
    /// fail more often. With a budget of 10 solves a step, `STEP_SOLVE_BUDGET`, their retries
    /// moved its t_f 10 s later: 455 SOCPs, 762.7 kg, 119 of 124 accepted, 1.2 m.)
    #[test]
    fn warm_start_flies_the_recovery_on_fewer_socps_and_no_more_propellant() {
        let fly = |s: &Settings| {
            let mut g = Descendo::default();
            let mut nav = tests::rtls_at_h_s();
            let (mut steps, mut socps, mut accepted) = (0, 0, 0);
            // to the touchdown time the guidance plans to (adapted when a step fails)
            while nav.t < g.effective(s).t_f - 0.05 {
                let rep = g.step(s, &nav);
                steps += 1;
                socps += rep.solves;
                accepted += rep.accepted as usize;
                let plan = g.plan.clone().expect("a plan");
                let dt = 1.0f64.min(g.effective(s).t_f - nav.t);
                fly_onboard(s, &plan, &mut nav, dt);
            }
            eprintln!("warm {}: {steps} steps, {socps} SOCPs, {accepted} accepted; at t_f {:.2} s (shifted {:+.1} s): r = {:?} m, v = {:?} m/s, propellant {:.1} kg", s.warm_start, nav.t, g.t_f_shift, nav.r, nav.v, RTLS_AT_H_S.mass - nav.mass);
            (socps, RTLS_AT_H_S.mass - nav.mass, nav, accepted as f64 / steps as f64)
        };
        let warm = Settings::default();
        assert!(warm.warm_start);
        let (socps_w, prop_w, end_w, accepted_w) = fly(&warm);
        let (socps_c, prop_c, _, _) = fly(&Settings { warm_start: false, ..warm.clone() });
        assert!((socps_w as f64) < 0.7 * socps_c as f64, "{socps_w} against {socps_c} SOCPs");
        assert!(prop_w <= 1.01 * prop_c, "{prop_w:.1} against {prop_c:.1} kg");
        assert!(accepted_w >= 0.9, "{:.0} % of the steps accepted", accepted_w * 100.0);
        assert!(norm(&end_w.r) < 2.0, "{:?} m from the pad at t_f", end_w.r);
    }
}
