//! The successive convexification of DESCENDO (the paper's Fig. 4; spec/descendo.md §2–§5): SOCP 1
//! with the drag frozen along a prediction, SOCP 2 about a reference (drag linearised, trust
//! region, virtual control, the flight-path cone, aerodynamic steering, the discretisation
//! defects), the passes and their stopping rule. The algorithm only: which touchdown time and which
//! seed a step tries is the ladder's (`descendo::ladder`), whether to take the result the judge's
//! (`descendo::judge`).

use super::lut::Plan;
use super::model::{Nav, RK4_STEPS_PER_INTERVAL};
use super::settings::Settings;
use super::socp::{AffineDrag, BurnSchedule, Defect, Problem, Stage, Trajectory, Vehicle, max_thrust_mass_profile};
use crate::onboard::{self, G0};
use crate::vec3::{PointMass, lerp3, norm, rk4_step};
use clarabel::solver::SolverStatus;

/// Tilt bound of the seeding SOCP 1 above h_P [rad] (see `socp1_problem`).
pub const SEED_TILT_MAX: f64 = 89.0 * std::f64::consts::PI / 180.0;

/// What one guidance step did.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// 0 accepted (solved), 1 accepted (almost solved), 2 infeasible, 3 iteration or time limit,
    /// 4 numerical trouble, 5 solved but rejected by the acceptance tests, 6 setup error,
    /// 7 plan frozen near touchdown (no solve).
    pub status: i32,
    pub iterations: u32,
    pub solve_time: f64,
    pub solves: u32,
    pub accepted: bool,
    pub message: String,
    /// Σ‖ν‖ of the last solution judged [m/s] (0 when none was): a rejection with virtual
    /// control is a plan that cannot reach the pad by t_f on the model.
    pub virtual_control: f64,
}

fn status_code(s: &SolverStatus) -> i32 {
    match s {
        SolverStatus::Solved => 0,
        SolverStatus::AlmostSolved => 1,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible | SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => 2,
        SolverStatus::MaxIterations | SolverStatus::MaxTime => 3,
        _ => 4,
    }
}

/// The vehicle the problems plan for, at the current `mass`.
pub fn vehicle(s: &Settings, mass: f64) -> Vehicle {
    Vehicle { mass, dry_mass: s.dry_mass, isp: s.isp, thrust_min: s.thrust_min, thrust_max: s.thrust_max, tilt_max: s.tilt_max, thrust_rate_max: s.thrust_rate_max }
}

/// Build and solve one problem, counted in `rep`, unless `rep` has already spent `budget` solves;
/// Err((status code, why)).
pub fn solve(s: &Settings, p: &Problem, budget: u32, rep: &mut Report) -> Result<Trajectory, (i32, String)> {
    if rep.solves >= budget {
        return Err((4, format!("the step's {budget} solves are spent")));
    }
    let (sol, tr) = p.solve_trajectory(s.max_iter).map_err(|e| (6, e))?;
    rep.iterations += sol.iterations;
    rep.solve_time += sol.solve_time;
    rep.solves += 1;
    let code = status_code(&sol.status);
    if code > 1 {
        return Err((code, format!("{:?}", sol.status)));
    }
    rep.status = code;
    Ok(tr)
}

/// Up to `passes` SOCP 2 passes about `best`, each linearised about the previous one, stopped
/// by `PASS_STOP_DW_M_S2` on the command until `horizon` (`command_change`; INFINITY: the whole
/// plan). Returns the last problem and its solution. `warm`: `best` is the held plan of an
/// earlier step, so the first pass may already meet the stopping rule (against SOCP 1's solution
/// it never does).
#[allow(clippy::too_many_arguments)]
pub fn socp2_passes(s: &Settings, nav: &Nav, mut problem: Problem, mut best: Trajectory, passes: usize, warm: bool, horizon: f64, budget: u32, rep: &mut Report) -> Result<(Problem, Trajectory), String> {
    for pass in 0..passes {
        problem = socp2_about(s, nav, &problem, &best);
        match solve(s, &problem, budget, rep) {
            Ok(t) => {
                let converged = (warm || pass > 0) && command_change(&t, &best, horizon) < PASS_STOP_DW_M_S2 && t.virtual_control < PASS_STOP_NU_M_S;
                best = t;
                if converged {
                    break;
                }
            }
            Err((code, why)) => {
                rep.status = code;
                return Err(format!("SOCP 2 pass {} failed: {why}", pass + 1));
            }
        }
    }
    Ok((problem, best))
}

/// The SOCP 1 of a landing at `s.t_f` from `nav` with the engine burning on the windows of
/// `burns` and the given minimum thrust: drag frozen along the `held` plan (or a ballistic
/// prediction without one), the mass expansion of the held plan (or of full thrust).
pub fn socp1_problem(s: &Settings, nav: &Nav, held: Option<&Plan>, burns: BurnSchedule, thrust_min: f64) -> Problem {
    let (nodes, tf) = (s.nodes, s.t_f);
    let veh = Vehicle { thrust_min, ..vehicle(s, nav.mass) };
    let dt = (tf - nav.t) / (nodes - 1) as f64;
    let times: Vec<f64> = (0..nodes).map(|k| nav.t + k as f64 * dt).collect();
    let (kappa, z_e, w0) = match held {
        Some(p) => (
            kappa_from_plan(s, p, &times),
            times.iter().map(|&t| (p.state_at(t).2 / nav.mass).ln().min(0.0)).collect(),
            Some(p.w_at(nav.t)),
        ),
        None => (s.model.ballistic(nav, &times).0, max_thrust_mass_profile(&veh, nodes, dt), None),
    };
    // Above h_P, SOCP 1 only seeds the successive convexification, and its frozen drag (from a
    // drag-only ballistic prediction, or from the last plan, which the real flight has left)
    // is a poor model of the braking trajectory: it gets a relaxed tilt bound, and SOCP 2
    // enforces the real one. Below h_P SOCP 1 is the plan and carries every bound.
    let seed_vehicle = Vehicle { tilt_max: s.tilt_max.max(SEED_TILT_MAX), ..veh };
    let seeding = nav.r[2] > s.h_p;
    Problem {
        r0: nav.r,
        v0: nav.v,
        w0,
        t0: nav.t,
        tf,
        nodes,
        vehicle: if seeding { seed_vehicle } else { veh },
        drag: s.model.frozen_drag(&kappa),
        z_expansion: z_e,
        v_td: s.v_td,
        // The incidence limit needs the reference velocity of the landing trajectory itself;
        // a ballistic or stale one is not (its final nodes are far from vertical): SOCP 2 only.
        incidence: None,
        lift: None,
        burns,
        stage: Stage::Socp1 { v_relax: s.v_relax, w_vz: s.w_vz },
        landing_error_weight: None,
        defects: Vec::new(),
        lift_linearisation: Vec::new(),
    }
}

/// Stopping rule of the SOCP 2 passes (spec/descendo.md §5, its thresholds): a pass ends the
/// successive convexification when the thrust acceleration it plans has moved less than
/// PASS_STOP_DW_M_S2 [m/s²] from the previous iterate and its virtual control Σ|ν| is under
/// PASS_STOP_NU_M_S [m/s] — measured, with the warm start (`Settings::warm_start`), on the
/// command of the next guidance period only (`command_change`), not over all nodes as in §5. The
/// rest of the plan is planned again at the next step, starting from this one, so its
/// convergence is spread across the steps as a real-time iteration's (Diehl, Bock & Schlöder
/// 2005); without the warm start the next step starts afresh from SOCP 1, and where coast arcs
/// and ignitions are planned the windows come from the whole plan: there the rule is §5's. The
/// acceptance tests still judge the whole plan (its replay with the nonlinear drag must land).
/// Over all nodes the rule seldom holds in the closed loop: the tail of the plan moves by
/// 0.1–0.8 m/s² from pass to pass while its first nodes have settled.
pub const PASS_STOP_DW_M_S2: f64 = 0.05;
pub const PASS_STOP_NU_M_S: f64 = 0.01;

/// The largest change of the thrust acceleration ‖w − w*‖ between two iterates on the same nodes
/// over those that shape the command until `horizon` (the next guidance step): the nodes up to
/// it and the one after, between which the command interpolates.
pub fn command_change(new: &Trajectory, old: &Trajectory, horizon: f64) -> f64 {
    let shaping = new.t.iter().take_while(|&&t| t <= horizon).count() + 1;
    new.w.iter().zip(&old.w).take(shaping).map(|(a, b)| norm(&[a[0] - b[0], a[1] - b[1], a[2] - b[2]])).fold(0.0, f64::max)
}

/// The plans' linear model of the aerodynamic force across the flow, per unit sin φ of tilt from
/// retrograde, K [N]: the secant of `lateral_force` at the steering tilt limit, so the plans'
/// steering bounds are exact there (the tangent at 0, Q S (CN_α − CA), understates the force at
/// 10° 1.5× subsonic and 2.4× at Mach 3, the viscous cross-flow; Q S CN_α, the model before,
/// overstated it 1.2× and 1.8×). At the height `h` [m] for the air-relative speed [m/s].
pub fn lift_force_slope(s: &Settings, h: f64, air_speed: f64) -> f64 {
    let tilt = s.steering_tilt_max.clamp(1e-3, std::f64::consts::FRAC_PI_2);
    s.model.lateral_force(h, air_speed, tilt) / tilt.sin()
}

/// Unit retrograde directions of a reference trajectory, where its dynamic pressure exceeds
/// `q_min` [Pa] (None elsewhere: there the lift of an inclined stage is small).
pub fn retrograde(s: &Settings, rs: &[[f64; 3]], vs: &[[f64; 3]]) -> Vec<Option<[f64; 3]>> {
    rs.iter()
        .zip(vs)
        .map(|(r, v)| {
            let q = s.model.dynamic_pressure(r, v);
            let v = s.model.air_relative(v);
            let n = norm(&v);
            (n > 5.0 && q > s.incidence_min_q).then(|| [-v[0] / n, -v[1] / n, -v[2] / n])
        })
        .collect()
}

/// Taylor linearisation of the drag about a trajectory (spec/descendo.md §3), in velocity and
/// altitude. The mass dependence (J_z = −d*) is deliberately frozen at the iterate's mass: with it,
/// burning propellant without thrust (σ > |w|) lowers the mass and so raises the modelled drag
/// deceleration, which the optimiser exploits and the relaxation stops being lossless (a 1.3 m/s²
/// gap from the RTLS state at h_s). Frozen, the drag follows the mass as the iterates converge.
pub fn linearised_drag(s: &Settings, tr: &Trajectory) -> AffineDrag {
    let n = tr.t.len();
    let mut d = AffineDrag::none(n);
    for k in 0..n {
        // about the air-relative velocity v_a* = v* − w (the wind is a constant of the model)
        let (r, v) = (tr.r[k], tr.v[k]);
        let va = s.model.air_relative(&v);
        let speed = norm(&va).max(1e-3);
        let c = s.model.drag_constant(s.model.pad_alt + r[2], speed, tr.mass[k]);
        let dstar = [-c * speed * va[0], -c * speed * va[1], -c * speed * va[2]];
        let big_h = onboard::scale_height(s.model.pad_alt + r[2].max(0.0));
        for i in 0..3 {
            for j in 0..3 {
                d.jv[k][i][j] = -c * (if i == j { speed } else { 0.0 } + va[i] * va[j] / speed);
            }
            d.jh[k][i] = -dstar[i] / big_h;
            let jvv: f64 = (0..3).map(|j| d.jv[k][i][j] * v[j]).sum();
            d.c0[k][i] = dstar[i] - jvv - d.jh[k][i] * r[2];
        }
    }
    d
}

/// Aerodynamic steering bounds along an iterate (see `Problem::lift`): where the dynamic pressure
/// exceeds `incidence_min_q`, tilting the body by up to `steering_tilt_max` from retrograde gives a
/// lateral acceleration (σ* − K / m*) sin φ (thrust tilted with the body, the aerodynamic force
/// across the flow K sin φ against the tilt, `lift_force_slope`), so
/// R = |σ* − K / m*| sin φ_max; elsewhere R = 0.
pub fn steering_bounds(s: &Settings, tr: &Trajectory, v_ref: &[[f64; 3]]) -> Vec<([f64; 3], f64)> {
    (0..tr.t.len())
        .map(|k| {
            let v = s.model.air_relative(&v_ref[k]);
            let speed = norm(&v);
            let h = s.model.pad_alt + tr.r[k][2].max(0.0);
            let q = s.model.dynamic_pressure(&tr.r[k], &v_ref[k]);
            if speed < 5.0 || q <= s.incidence_min_q {
                return ([0.0, 0.0, 1.0], 0.0);
            }
            let u = [-v[0] / speed, -v[1] / speed, -v[2] / speed];
            let k_over_m = lift_force_slope(s, h, speed) / tr.mass[k];
            (u, (tr.sigma[k] - k_over_m).abs() * s.steering_tilt_max.sin())
        })
        .collect()
}

/// Re-express a trajectory's drag as frozen κ at new node times (for SOCP 1 after a first plan).
fn kappa_from_plan(s: &Settings, plan: &Plan, times: &[f64]) -> Vec<f64> {
    times
        .iter()
        .map(|&t| {
            let (r, v, m) = plan.state_at(t);
            let speed = norm(&s.model.air_relative(&v));
            s.model.drag_constant(s.model.pad_alt + r[2].max(0.0), speed, m) * speed
        })
        .collect()
}

/// The SOCP 1 of a first guidance call from `nav` (no plan yet): drag frozen along a ballistic
/// prediction, the max-thrust mass expansion, the relaxed seeding tilt.
pub fn seed_problem(s: &Settings, nav: &Nav) -> Problem {
    let veh = vehicle(s, nav.mass);
    let dt = (s.t_f - nav.t) / (s.nodes - 1) as f64;
    let times: Vec<f64> = (0..s.nodes).map(|k| nav.t + k as f64 * dt).collect();
    Problem {
        r0: nav.r,
        v0: nav.v,
        w0: None,
        t0: nav.t,
        tf: s.t_f,
        nodes: s.nodes,
        vehicle: Vehicle { tilt_max: s.tilt_max.max(SEED_TILT_MAX), ..veh },
        drag: s.model.frozen_drag(&s.model.ballistic(nav, &times).0),
        z_expansion: max_thrust_mass_profile(&veh, s.nodes, dt),
        v_td: s.v_td,
        incidence: None,
        lift: None,
        burns: BurnSchedule::always(s.nodes),
        stage: Stage::Socp1 { v_relax: s.v_relax, w_vz: s.w_vz },
        landing_error_weight: None,
        defects: Vec::new(),
        lift_linearisation: Vec::new(),
    }
}

/// One SOCP 2 pass about the iterate `best`, from the problem `p` (state, horizon, drag seed).
pub fn socp2_about(s: &Settings, nav: &Nav, p: &Problem, best: &Trajectory) -> Problem {
    let mut q = p.clone();
    // the real tilt bound (SOCP 1 may have seeded with a relaxed one); the stage's minimum thrust
    q.vehicle = Vehicle { thrust_min: p.vehicle.thrust_min, ..vehicle(s, nav.mass) };
    q.drag = linearised_drag(s, best);
    q.z_expansion = best.mass.iter().map(|m| (m / nav.mass).ln()).collect();
    let mut v_now = best.v.clone();
    v_now[0] = nav.v;
    q.incidence = Some((retrograde(s, &best.r, &v_now), s.incidence_max.cos()));
    q.lift = Some(steering_bounds(s, best, &v_now));
    q.lift_linearisation = lift_linearisation(s, best, &v_now);
    q.defects = if s.defect_correction { discretisation_defects(s, best) } else { Vec::new() };
    let gamma = flight_path_cone_angle(s, nav);
    q.stage = Stage::Socp2 { w_eta: s.w_eta, w_nu: s.w_nu, w_ref: best.w.clone(), l_ref: best.lift.clone(), cone_tan: gamma.tan() };
    q
}

/// Samples of the look-ahead path `flight_path_cone_angle` takes the cone's angle over.
const CONE_LOOKAHEAD_SAMPLES: usize = 20;

/// The half-angle γ_c of SOCP 2's flight-path cone ‖r_h[k]‖ ≤ tan γ_c r_z[k] (vertex at the pad,
/// axis vertical). spec/descendo.md §4: γ_c = max(atan(‖r_h‖/h), γ_min), the current position on
/// the cone's surface. With `cone_lookahead` τ_c > 0 the cone also contains the straight line the
/// stage flies at its current velocity over the next τ_c seconds (only while that line stays
/// above half the current height): γ_c = max over τ ∈ [0, τ_c] of atan(‖r_h + v_h τ‖ / (h + v_z τ)).
/// Why: the first nodes of a plan (Δt ≈ 0.7 s late in the burn) cannot turn the stage's closing
/// rate — the thrust is held within 2° of retrograde above 1 kPa and the steering gives a few
/// m/s² — so a cone through the current position is violated at once whenever the closing rate
/// lags the cone's shrink rate tan γ_c |v_z|, which a gust does every few seconds in severe
/// turbulence; SOCP 2 then needs virtual control and is rejected step after step while the
/// held plan goes stale (docs/descendo_notes.md).
pub fn flight_path_cone_angle(s: &Settings, nav: &Nav) -> f64 {
    let h = nav.r[2].max(1.0);
    let through_now = (nav.r[0].hypot(nav.r[1]) / h).atan().max(s.gamma_min);
    if s.cone_lookahead <= 0.0 || nav.v[2] >= 0.0 {
        return through_now;
    }
    // no further than the line's fall to half the current height
    let horizon = s.cone_lookahead.min(0.5 * h / -nav.v[2]);
    (1..=CONE_LOOKAHEAD_SAMPLES)
        .map(|i| horizon * i as f64 / CONE_LOOKAHEAD_SAMPLES as f64)
        .map(|tau| (nav.r[0] + nav.v[0] * tau).hypot(nav.r[1] + nav.v[1] * tau) / (h + nav.v[2] * tau))
        .map(f64::atan)
        .fold(through_now, f64::max)
}

/// The first-order form of the steering's orthogonality to the flow about an iterate
/// (`socp::Problem::lift_linearisation`): per node, (ℓ*/|v_a*|, v*), with v_a* = v* − w the
/// air-relative velocity (floored at 5 m/s, below which `steering_bounds` gives no steering).
pub fn lift_linearisation(s: &Settings, tr: &Trajectory, v_ref: &[[f64; 3]]) -> Vec<([f64; 3], [f64; 3])> {
    (0..tr.t.len())
        .map(|k| {
            let speed = norm(&s.model.air_relative(&v_ref[k])).max(5.0);
            (tr.lift[k].map(|x| x / speed), v_ref[k])
        })
        .collect()
}

/// The discretisation defects of a trajectory's intervals (`socp::Defect`): from each node's state,
/// RK4 of the nonlinear onboard point mass (`drag_acceleration` at the interpolated planned mass,
/// constant gravity) under the interval's linearly interpolated w and ℓ, as the acceptance replay
/// flies them, less the SOCP's rules with the exact accelerations at the two nodes — velocity
/// v[k+1] = v[k] + Δt/2 (a[k] + a[k+1]), position r[k+1] = r[k] + Δt/2 (v[k] + v[k+1])
/// − Δt²/12 (a[k+1] − a[k]). The rules are exact for an acceleration linear in time; the drag is
/// not (on 2.3 s intervals at 15 kPa a converged plan with no virtual control can replay
/// 100–400 m off the pad).
pub fn discretisation_defects(s: &Settings, tr: &Trajectory) -> Vec<Defect> {
    (0..tr.t.len().saturating_sub(1))
        .map(|k| {
            let dt = tr.t[k + 1] - tr.t[k];
            let accel = |f: f64, r: &[f64; 3], v: &[f64; 3]| {
                let (w, l) = (lerp3(&tr.w[k], &tr.w[k + 1], f), lerp3(&tr.lift[k], &tr.lift[k + 1], f));
                let d = s.model.drag_acceleration(r, v, tr.mass[k] + f * (tr.mass[k + 1] - tr.mass[k]));
                [w[0] + l[0] + d[0], w[1] + l[1] + d[1], w[2] + l[2] + d[2] - G0]
            };
            let mut x = PointMass { r: tr.r[k], v: tr.v[k], m: tr.mass[k] };
            let h = dt / RK4_STEPS_PER_INTERVAL as f64;
            for j in 0..RK4_STEPS_PER_INTERVAL {
                x = rk4_step(&x, h, |theta, x| (accel((j as f64 + theta) / RK4_STEPS_PER_INTERVAL as f64, &x.r, &x.v), 0.0));
            }
            let (r, v) = (x.r, x.v);
            let (a0, a1) = (accel(0.0, &tr.r[k], &tr.v[k]), accel(1.0, &tr.r[k + 1], &tr.v[k + 1]));
            Defect {
                r: std::array::from_fn(|i| r[i] - (tr.r[k][i] + 0.5 * dt * (tr.v[k][i] + tr.v[k + 1][i]) - dt * dt / 12.0 * (a1[i] - a0[i]))),
                v: std::array::from_fn(|i| v[i] - (tr.v[k][i] + 0.5 * dt * (a0[i] + a1[i]))),
            }
        })
        .collect()
}

/// A held plan at new node times, starting from the navigated state (a seed for SOCP 2).
pub fn resample(plan: &Plan, nav: &Nav, times: &[f64]) -> Trajectory {
    let mut tr = Trajectory { t: vec![], r: vec![], v: vec![], mass: vec![], w: vec![], sigma: vec![], lift: vec![], virtual_control: 0.0 };
    for (k, &t) in times.iter().enumerate() {
        let (r, v, m) = plan.state_at(t);
        let (r, v) = if k == 0 { (nav.r, nav.v) } else { (r, v) };
        let w = plan.w_at(t);
        tr.t.push(t);
        tr.r.push(r);
        tr.v.push(v);
        tr.mass.push(m * nav.mass / plan.state_at(times[0]).2);
        tr.sigma.push(norm(&w));
        tr.w.push(w);
        tr.lift.push(plan.lift_at(t));
    }
    tr
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::descendo::model::OnboardModel;

    /// The one solve budget: a solve past it is refused without building the problem (status 4,
    /// the report unchanged), one within it counted.
    #[test]
    fn a_solve_past_the_budget_is_refused_and_one_within_it_counted() {
        let s = Settings::default();
        let nav = crate::descendo::guidance::RTLS_AT_H_S;
        let p = seed_problem(&s, &nav);
        let mut rep = Report { status: 6, iterations: 0, solve_time: 0.0, solves: 3, accepted: false, message: String::new(), virtual_control: 0.0 };
        let before = rep.clone();
        assert_eq!(solve(&s, &p, 3, &mut rep).map(|_| ()), Err((4, "the step's 3 solves are spent".to_string())));
        assert_eq!(rep, before);
        assert!(solve(&s, &p, 4, &mut rep).is_ok());
        assert_eq!((rep.solves, rep.status), (4, 0));
        assert!(rep.iterations > 0);
    }


    /// A trajectory integrated finely under w and ℓ linear in time, from the terminal-coast state
    /// of a recovery (7 km, 150 m/s, drag ≈ g).
    fn integrated(s: &Settings, dt: f64, nodes: usize) -> Trajectory {
        let mut tr = Trajectory { t: vec![], r: vec![], v: vec![], mass: vec![], w: vec![], sigma: vec![], lift: vec![], virtual_control: 0.0 };
        let (mut r, mut v) = ([1000.0, 300.0, 7000.0], [-28.0, 30.0, -152.0]);
        let ctl = |t: f64| ([0.08 + 0.01 * t, 0.13, 0.43 + 0.02 * t], [-2.6, 5.7 - 0.1 * t, -1.4]);
        for k in 0..nodes {
            let t = k as f64 * dt;
            let (w, l) = ctl(t);
            tr.t.push(t);
            tr.r.push(r);
            tr.v.push(v);
            tr.mass.push(5000.0);
            tr.w.push(w);
            tr.sigma.push(norm(&w));
            tr.lift.push(l);
            let sub = 4000;
            for j in 0..sub {
                let h = dt / sub as f64;
                let (w, l) = ctl(t + (j as f64 + 0.5) * h);
                let d = s.model.drag_acceleration(&r, &v, 5000.0);
                let a: [f64; 3] = std::array::from_fn(|i| w[i] + l[i] + d[i] - if i == 2 { G0 } else { 0.0 });
                for i in 0..3 {
                    r[i] += h * v[i] + 0.5 * h * h * a[i];
                    v[i] += h * a[i];
                }
            }
        }
        tr
    }

    /// The defects measure the SOCP rules' error against the nonlinear dynamics: none for an
    /// acceleration linear in time (no drag), small for a finely integrated trajectory with drag
    /// (the rules' own error on 2.25 s intervals), and the position rule's velocity term is there.
    /// The flight-path cone through the current position (spec/descendo.md §4) and, with a
    /// look-ahead, through the straight-line path too: 3 km up and 500 m off, sinking at 100 m/s
    /// while closing at only 10 m/s, the path 5 s on is 450 m off at 2.5 km, atan(0.18) = 10.2°
    /// against 9.5° now; a stage closing faster than the cone shrinks keeps the cone through its
    /// position, and one overhead the floor γ_min.
    #[test]
    fn the_flight_path_cone_contains_the_path_the_stage_cannot_turn_within_the_look_ahead() {
        let s = Settings { cone_lookahead: 5.0, ..Settings::default() };
        let nav = Nav { t: 0.0, r: [500.0, 0.0, 3000.0], v: [-10.0, 0.0, -100.0], mass: 4500.0 };
        let paper = Settings { cone_lookahead: 0.0, ..s.clone() };
        assert!((flight_path_cone_angle(&paper, &nav) - (500.0f64 / 3000.0).atan()).abs() < 1e-12);
        assert!((flight_path_cone_angle(&s, &nav) - (450.0f64 / 2500.0).atan()).abs() < 1e-12);
        let closing = Nav { v: [-30.0, 0.0, -100.0], ..nav };
        assert!((flight_path_cone_angle(&s, &closing) - (500.0f64 / 3000.0).atan()).abs() < 1e-12);
        let overhead = Nav { r: [0.0, 0.0, 3000.0], v: [0.0, 0.0, -100.0], ..nav };
        assert!((flight_path_cone_angle(&s, &overhead) - s.gamma_min).abs() < 1e-12);
        // the look-ahead stops where the line has fallen to half the height: 200 m up at 100 m/s, 1 s
        let low = Nav { r: [100.0, 0.0, 200.0], v: [0.0, 0.0, -100.0], ..nav };
        assert!((flight_path_cone_angle(&s, &low) - (100.0f64 / 100.0).atan()).abs() < 1e-12);
    }

    #[test]
    fn discretisation_defects_are_the_rules_error_against_the_nonlinear_dynamics() {
        let no_drag = Settings { model: OnboardModel { drag_scale: 0.0, ..OnboardModel::default() }, ..Settings::default() };
        let tr = integrated(&no_drag, 2.25, 12);
        let max = |d: &[Defect]| d.iter().map(|d| norm(&d.v).max(norm(&d.r))).fold(0.0, f64::max);
        assert!(max(&discretisation_defects(&no_drag, &tr)) < 1e-6, "{:?}", discretisation_defects(&no_drag, &tr));
        let s = Settings::default();
        let mut tr = integrated(&s, 2.25, 12);
        let d = discretisation_defects(&s, &tr);
        assert!(max(&d) < 0.05, "{d:?}");
        // the position rule's velocity term: 1 m/s more at node 6 is Δt/2 more position by the rule
        tr.v[6][1] += 1.0;
        let moved = discretisation_defects(&s, &tr);
        // (less Δt²/12 of the drag the faster node adds: ≈ 0.04 m)
        assert!((moved[5].r[1] - d[5].r[1] + 1.125).abs() < 0.06, "{:?} against {:?}", moved[5], d[5]);
    }

    /// The passes' stopping rule looks at the nodes up to the next guidance step and the one
    /// after (the command interpolates between them), not beyond.
    #[test]
    fn the_command_change_covers_the_nodes_of_the_next_guidance_period() {
        let t = vec![100.0, 100.5, 101.0, 101.5, 102.0];
        let tr = |w: Vec<[f64; 3]>| Trajectory { t: t.clone(), r: vec![[0.0; 3]; 5], v: vec![[0.0; 3]; 5], mass: vec![1.0; 5], sigma: w.iter().map(norm).collect(), w, lift: vec![[0.0; 3]; 5], virtual_control: 0.0 };
        let base = tr(vec![[0.0, 0.0, 10.0]; 5]);
        let moved = |k: usize| {
            let mut w = vec![[0.0, 0.0, 10.0]; 5];
            w[k] = [0.3, 0.0, 10.4];
            tr(w)
        };
        // horizon 101 s: nodes 0–2 and node 3, the one after
        for k in 0..4 {
            assert!((command_change(&moved(k), &base, 101.0) - 0.5).abs() < 1e-12, "node {k}");
        }
        assert_eq!(command_change(&moved(4), &base, 101.0), 0.0);
        assert_eq!(command_change(&moved(3), &base, 100.2), 0.0);
    }
}
