//! The DESCENDO guidance step (spec/descendo.md §1, §5, §8): SOCP 1 with a drag estimate, then,
//! above h_P, NP passes of SOCP 2 (drag linearised about the previous iterate), acceptance tests,
//! and the look-up table that the commands are interpolated from.

use super::ignition::{Burns, IGNITION_LOGIC_THRUST_MIN, burn_schedule, with_landing_burn_from};
use super::lut::Plan;
use super::socp::{AffineDrag, BurnSchedule, Defect, Problem, Stage, Trajectory, Vehicle, max_thrust_mass_profile};
use crate::vec3::{PointMass, lerp3, norm, rk4_step};
use super::model::{Nav, earliest_touchdown, replay, replay_plan};
use super::settings::{Settings, plan_frozen};
use crate::onboard::{self, G0};
use clarabel::solver::SolverStatus;

/// The replay tolerances grow with the time to go: the first-order-hold plan and the continuous
/// re-propagation drift apart by about 0.5 m and 0.02 m/s per second of horizon at N = 50
/// (measured on the RTLS recovery), and each later replan removes the drift.
pub const REPLAY_POSITION_PER_S: f64 = 0.5;
pub const REPLAY_VELOCITY_PER_S: f64 = 0.02;

/// Tilt bound of the seeding SOCP 1 above h_P [rad] (see `Descendo::step`).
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

/// Weight of the landing error in the nearest-point SOCP 1 [per km, against −z[N]]. Assumed: 100,
/// so a metre of miss outweighs 10 % of the mass (≈ 400 kg at the landing): the nearest point
/// first, then the propellant.
pub const LANDING_ERROR_WEIGHT_PER_KM: f64 = 100.0;

/// Most SOCP solves one guidance step makes, over all its rungs (held-plan start, SOCP 1 start,
/// the later t_f of the retries); a step that runs out keeps the held plan, and the next step,
/// one guidance period later, starts the ladder again from a newer state (spec/descendo.md §8:
/// the recovery ladder may be spread across calls). Assumed: 10, from the step-time budget of
/// DESIGN.md §9 (p99 ≤ 150 ms) at the ≈ 20 ms a solve takes in the closed loop on one core
/// (build, solve, replay): 7. Without a bound a failing step made up to 21 solves (p99 250–470 ms
/// over the recovery campaigns); with 10, a failing step spent ≈ 200 ms (p99 170–220 ms). Seven
/// is one rung's start and the other's (held plan 3, SOCP 1 4) at the step's t_f, or, after a
/// failed held-plan start (`SOCP1_FIRST_STEPS`), SOCP 1's start at t_f and the held plan's at the
/// first later t_f. Counted, not timed, so a run stays a pure function of its inputs.
pub const STEP_SOLVE_BUDGET: u32 = 7;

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
/// Over all nodes the rule
/// seldom held in the closed loop: in rtls_recovery run 3 it stopped 39 of 133 warm-started
/// steps after two passes, the others made all three (NP), the tail of the plan moving by
/// 0.1–0.8 m/s² from pass to pass while its first nodes had settled.
pub const PASS_STOP_DW_M_S2: f64 = 0.05;
pub const PASS_STOP_NU_M_S: f64 = 0.01;

/// The largest change of the thrust acceleration ‖w − w*‖ between two iterates on the same nodes
/// over those that shape the command until `horizon` (the next guidance step): the nodes up to
/// it and the one after, between which the command interpolates.
pub fn command_change(new: &Trajectory, old: &Trajectory, horizon: f64) -> f64 {
    let shaping = new.t.iter().take_while(|&&t| t <= horizon).count() + 1;
    new.w.iter().zip(&old.w).take(shaping).map(|(a, b)| norm(&[a[0] - b[0], a[1] - b[1], a[2] - b[2]])).fold(0.0, f64::max)
}

/// No t_f retry within this time to go [s]. Assumed: 10 s, the landing burn is under way.
pub const T_F_RETRY_MIN_T_GO_S: f64 = 10.0;
/// Latest t_f the retries may reach, past the later of the scenario's t_f and the earliest
/// touchdown the onboard model allows (`earliest_touchdown`) [s]. Assumed: 30 s, beyond the
/// fall-time error of a 1.5 drag factor from h_s (the campaign's latest fixed-t_f touchdowns were
/// 60 s late, on the terminal descent), so repeated failures cannot push the landing out of the
/// mission's time. The earliest touchdown itself is not capped: it is physics, and a cap below it
/// (it was once 30 s past the scenario's t_f) leaves every plan infeasible — seen from lift-off,
/// a stage meeting 1.27 times the drag with its earliest touchdown rising past 420 s as the drag
/// estimate settled, 119 of 131 steps failed or rejected, 203 m off.
pub const T_F_RETRY_SPAN_S: f64 = 30.0;
/// The planned touchdown time is never later than this before the mission's end
/// (`Settings::touchdown_latest`, the mission's latest touchdown), neither raised to the earliest
/// touchdown nor retried past it [s]: a stage still in the air when the simulation ends has not
/// landed. Assumed: 10 s, twice the terminal descent's lag behind t_f (touchdown ≤ 5 s after it,
/// the mission tests' tolerance). Past its earliest touchdown the onboard model then has no
/// pinpoint plan, and the stage lands where it can in time, not on the pad after the end. Seen:
/// rtls_recovery run 3 (C_N 1.37, drag 1.18), its replays 0.03 m off, planned to touch down at
/// 450.4 s with the scenario's stop time at 450 s: 0.6 m above the pad when the simulation ended.
pub const T_F_MISSION_END_MARGIN_S: f64 = 10.0;
/// Later touchdown times tried when a step's plan fails above h_P [s from t_f]: the first at
/// least T_F_RETRY_S[0] later (and at least the earliest touchdown + T_F_EARLIEST_SLACK_S), the
/// second T_F_RETRY_S[1] − T_F_RETRY_S[0] after the first. Assumed: 5 and 10 s, the size of the
/// fall-time errors a ±30 % drag error makes from h_s (the campaign's high-drag runs touched down
/// 10–60 s late with a fixed t_f), two at most so a failing step costs at most three times a
/// normal one.
pub const T_F_RETRY_S: [f64; 2] = [5.0, 10.0];

/// Slack over the earliest touchdown (`earliest_touchdown`) of a failed step's first later t_f [s].
/// Assumed: 5 s, the retries' own step and about the nominal RTLS's 6.6 s (t_f = 390 s against
/// 383.4 s at h_s), a plan with room for its horizontal correction and the throttle bounds.
pub const T_F_EARLIEST_SLACK_S: f64 = 5.0;

/// Taylor linearisation of the drag about a trajectory (spec/descendo.md §3), in velocity and
/// altitude. The mass dependence (J_z = −d*) is deliberately frozen at the iterate's mass: with it,
/// burning propellant without thrust (σ > |w|) lowers the mass and so raises the modelled drag
/// deceleration, which the optimiser exploits and the relaxation stops being lossless (seen on the
/// RTLS state at h_s: a 1.3 m/s² gap). Frozen, the drag follows the mass as the iterates converge.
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

/// The SOCP 1 of a first guidance call from `nav` (no plan yet): drag frozen along a ballistic
/// prediction, the max-thrust mass expansion, the relaxed seeding tilt.
pub fn seed_problem(s: &Settings, nav: &Nav) -> Problem {
    let veh = Descendo::vehicle(s, nav.mass);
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
    q.vehicle = Vehicle { thrust_min: p.vehicle.thrust_min, ..Descendo::vehicle(s, nav.mass) };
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
/// turbulence; SOCP 2 then needs virtual control (30–75 m/s seen) and is rejected step after
/// step while the held plan goes stale (rtls_recovery runs 130, 145, 173: 29 rejected steps from
/// 3.5 km down, 16–38 m off).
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

/// RK4 substeps per interval of `discretisation_defects` (as `replay`'s).
const DEFECT_SUBSTEPS: usize = 8;

/// The discretisation defects of a trajectory's intervals (`socp::Defect`): from each node's state,
/// RK4 of the nonlinear onboard point mass (`drag_acceleration` at the interpolated planned mass,
/// constant gravity) under the interval's linearly interpolated w and ℓ, as the acceptance replay
/// flies them, less the SOCP's rules with the exact accelerations at the two nodes — velocity
/// v[k+1] = v[k] + Δt/2 (a[k] + a[k+1]), position r[k+1] = r[k] + Δt/2 (v[k] + v[k+1])
/// − Δt²/12 (a[k+1] − a[k]). The rules are exact for an acceleration linear in time; the drag is
/// not (seen: on 2.3 s intervals at 15 kPa, converged plans with no virtual control whose replay
/// missed the pad by 100–400 m).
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
            let h = dt / DEFECT_SUBSTEPS as f64;
            for j in 0..DEFECT_SUBSTEPS {
                x = rk4_step(&x, h, |theta, x| (accel((j as f64 + theta) / DEFECT_SUBSTEPS as f64, &x.r, &x.v), 0.0));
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

/// What a guidance step's successive convexification starts from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Seed {
    /// A fresh SOCP 1 (the paper's Fig. 4).
    Socp1,
    /// The held plan, resampled on the new nodes (`Settings::warm_start`).
    HeldPlan,
}

/// The guidance state across steps.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Descendo {
    pub plan: Option<Plan>,
    pub solves: u32,
    pub steps: u32,
    /// The burns committed so far (coast-arc planning only, see `plan_burns`).
    pub burns: Burns,
    /// The planned touchdown time's shift from Settings::t_f so far [s] (the retries of
    /// `step_to_t_f`, with `Settings::adapt_t_f`).
    pub t_f_shift: f64,
    /// Steps left that start from SOCP 1 alone at their t_f (`SOCP1_FIRST_STEPS`).
    pub socp1_first_steps: u32,
}

/// After a step whose held-plan start failed, this many steps start from SOCP 1 at their t_f, the
/// held plan not tried there (the retries at a later t_f still start from it), before the held
/// plan is tried first again. The held-plan
/// start fails in streaks: in six rtls_recovery runs of severe wind and high drag, 10–25 steps in
/// a row whose warm-started passes need virtual control and a relaxation gap (4–10 m/s²) about
/// the held plan's velocities, while SOCP 1's solution, planned from the stage's state, seeds
/// passes that land; each such step spent its three warm passes before the four of the SOCP 1
/// start (7 solves, 150–300 ms, the steps over the p99 budget). Assumed: 4, a quarter of the
/// shorter streaks, so the held plan is tried again within 4 s once the flight lets it.
pub const SOCP1_FIRST_STEPS: u32 = 4;

impl Descendo {
    pub fn vehicle(s: &Settings, mass: f64) -> Vehicle {
        Vehicle { mass, dry_mass: s.dry_mass, isp: s.isp, thrust_min: s.thrust_min, thrust_max: s.thrust_max, tilt_max: s.tilt_max, thrust_rate_max: s.thrust_rate_max }
    }

    /// The settings with the planned touchdown time adapted so far (what the step plans to and
    /// what the commands' frozen-plan test uses).
    pub fn effective(&self, s: &Settings) -> Settings {
        Settings { t_f: s.t_f + self.t_f_shift, ..s.clone() }
    }

    /// One guidance step from the navigated state (spec/descendo.md §1): a plan to t_f (raised to
    /// the earliest touchdown the onboard model allows, and moved later when the step fails,
    /// `step_to_t_f`), taken when it passes the acceptance tests.
    pub fn step(&mut self, s: &Settings, nav: &Nav) -> Report {
        let mut rep = Report { status: 6, iterations: 0, solve_time: 0.0, solves: 0, accepted: false, message: String::new(), virtual_control: 0.0 };
        // The time of flight chosen (spec/descendo.md §16): never earlier than the earliest
        // touchdown the onboard model allows (a stage meeting more drag than modelled falls
        // slower, and at t_f = 390 s the RTLS from h_s is out of reach from 1.15 × the drag:
        // `earliest_touchdown`, 391.2 s), and later when a step fails (`step_to_t_f`), up to
        // T_F_RETRY_SPAN_S past the later of the two; neither later than T_F_MISSION_END_MARGIN_S
        // before the mission's end.
        let s_now = self.effective(s);
        let t_go = s_now.t_f - nav.t;
        let earliest = (s.adapt_t_f && nav.r[2] > s.h_p && t_go > T_F_RETRY_MIN_T_GO_S && !(self.plan.is_some() && plan_frozen(&s_now, nav))).then(|| earliest_touchdown(&s_now, nav)).filter(|t_e| t_e.is_finite());
        let t_f_end = s.touchdown_latest - T_F_MISSION_END_MARGIN_S;
        let t_f_latest = (earliest.map_or(s.t_f, |t_e| t_e.max(s.t_f)) + T_F_RETRY_SPAN_S).min(t_f_end);
        let mut raised = None;
        if let Some(t_e) = earliest.filter(|t_e| t_e.min(t_f_end) > s_now.t_f) {
            self.t_f_shift = t_e.min(t_f_end) - s.t_f;
            raised = Some(if t_e > t_f_end {
                format!(" (t_f raised from {:.2} s to {t_f_end:.2} s, {T_F_MISSION_END_MARGIN_S} s before the mission's end; the onboard model's earliest touchdown is {t_e:.2} s)", s_now.t_f)
            } else {
                format!(" (t_f raised from {:.2} s to {t_e:.2} s, the earliest touchdown the onboard model allows)", s_now.t_f)
            });
        }
        self.step_to_t_f(&self.effective(s), nav, t_f_latest, earliest, &mut rep);
        if let Some(why) = raised {
            rep.message.push_str(&why);
        }
        rep
    }

    /// The step for the touchdown time `s.t_f` (retried up to `t_f_latest`, no earlier than
    /// `earliest` + T_F_EARLIEST_SLACK_S).
    fn step_to_t_f(&mut self, s: &Settings, nav: &Nav, t_f_latest: f64, earliest: Option<f64>, rep: &mut Report) {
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
        let socp1_first = self.socp1_first_steps > 0;
        self.socp1_first_steps = self.socp1_first_steps.saturating_sub(1);
        let mut outcome = self.plan_or_burns(s, nav, first, socp1_first, rep);
        // Time of flight as a decision (spec/descendo.md §16): when a step fails above h_P, a
        // later touchdown may be what the flight needs (a stage that meets more drag than the
        // model, or starts slower, cannot be brought down sooner: the thrust points up). Up to two
        // later t_f are tried (bounded SOCPs per step); the first that succeeds stays.
        // Every failure is retried: no solution (infeasible or numerical trouble), or one rejected
        // (virtual control, or a replay that misses). A rejection without virtual control was once
        // left alone as a model error, not time; but with the steering flown across the real flow
        // in the replay (`across_flow`), what misses there is a plan that reached the pad on time
        // only by a push along its flight path no aerodynamic force gives (seen: a stage with 20 %
        // more drag than modelled, its plans to t_f weaving sideways, 200–400 m off in replay; at
        // t_f + 5 s, 20 m).
        if outcome.is_err() && matches!(rep.status, 2..=5) && s.adapt_t_f && nav.r[2] > s.h_p && t_go > T_F_RETRY_MIN_T_GO_S {
            // the first retry no earlier than the earliest touchdown with some slack: a plan to
            // the earliest itself is a last-moment full-thrust stop
            // (at most the room left to t_f_latest, unless that is under T_F_RETRY_S[0]: no retry)
            let wanted = earliest.map_or(T_F_RETRY_S[0], |t_e| (t_e + T_F_EARLIEST_SLACK_S - s.t_f).max(T_F_RETRY_S[0]));
            let first_later = wanted.min((t_f_latest - s.t_f).max(T_F_RETRY_S[0]));
            let retries = [first_later, first_later + T_F_RETRY_S[1] - T_F_RETRY_S[0]];
            for later in retries.into_iter().filter(|d| s.t_f + d <= t_f_latest + 1e-9) {
                let s_later = Settings { t_f: s.t_f + later, ..s.clone() };
                let mut rep_later = rep.clone();
                if let Ok(tr) = self.plan_or_burns(&s_later, nav, first, false, &mut rep_later) {
                    self.t_f_shift += later;
                    rep_later.message.push_str(&format!(" (at t_f {:.2} s, {later:+.1} s: the plan to {:.2} s failed)", s_later.t_f, s.t_f));
                    *rep = rep_later;
                    outcome = Ok(tr);
                    break;
                }
                (rep.solves, rep.iterations, rep.solve_time) = (rep_later.solves, rep_later.iterations, rep_later.solve_time);
            }
        }
        match outcome {
            Ok(tr) => self.plan = Some(Plan::from_trajectory(&tr)),
            Err(why) => rep.message = format!("{why}; the previous plan is kept"),
        }
    }

    /// A plan for this step: one burn to touchdown, or coast arcs and ignitions (`plan_burns`).
    /// `socp1_first`: start from SOCP 1 alone, not from the held plan (`SOCP1_FIRST_STEPS`).
    fn plan_or_burns(&mut self, s: &Settings, nav: &Nav, first: bool, socp1_first: bool, rep: &mut Report) -> Result<Trajectory, String> {
        if self.plans_ignitions(s) { self.plan_burns(s, nav, first, socp1_first, rep) } else { self.plan_and_judge(s, nav, first, socp1_first, rep) }
    }

    /// Whether this step places coast arcs and ignitions (an engine that cannot idle, before its
    /// landing burn is lit): the windows come from the whole plan, not from its next seconds.
    fn plans_ignitions(&self, s: &Settings) -> bool {
        s.thrust_min >= IGNITION_LOGIC_THRUST_MIN && !self.burns.landing
    }

    /// Whether this step's successive convexification may start from the held plan.
    fn warm_startable(&self, s: &Settings, nav: &Nav, first: bool) -> bool {
        s.warm_start && !first && self.plan.is_some() && nav.r[2] > s.h_p
    }

    /// Run `attempt` seeded from the held plan where `warm_startable` allows, and seeded by SOCP 1
    /// where it does not or when that attempt fails (Err names both reasons); with `socp1_first`,
    /// seeded by SOCP 1 only. The held plan is the previous step's converged SOCP 2 solution, one
    /// or two passes from convergence, where SOCP 1's frozen drag and relaxed tilt put its solution
    /// ≈ 60 m/s² away from it (`cargo bench`). A held-plan start that fails makes the next
    /// SOCP1_FIRST_STEPS steps start from SOCP 1.
    fn held_plan_then_socp1<T>(&mut self, s: &Settings, nav: &Nav, first: bool, socp1_first: bool, rep: &mut Report, attempt: impl Fn(&mut Self, Seed, &mut Report) -> Result<T, String>) -> Result<T, String> {
        if socp1_first || !self.warm_startable(s, nav, first) {
            return attempt(self, Seed::Socp1, rep);
        }
        attempt(self, Seed::HeldPlan, rep).or_else(|warm_why| {
            self.socp1_first_steps = SOCP1_FIRST_STEPS;
            let out = attempt(self, Seed::Socp1, rep).map_err(|why| format!("from the held plan: {warm_why}; from SOCP 1: {why}"));
            if out.is_ok() {
                rep.message.push_str(&format!(" (from SOCP 1; from the held plan: {warm_why})"));
            }
            out
        })
    }

    /// A plan for a burn from now to t_f, judged; a rejected warm-started solution is retried from
    /// SOCP 1.
    fn plan_and_judge(&mut self, s: &Settings, nav: &Nav, first: bool, socp1_first: bool, rep: &mut Report) -> Result<Trajectory, String> {
        self.held_plan_then_socp1(s, nav, first, socp1_first, rep, |g, seed, rep| g.plan_to(s, nav, first, seed, BurnSchedule::always(s.nodes), s.thrust_min, rep).and_then(|(tr, stage, _)| g.judge(s, nav, tr, stage, rep)))
    }

    /// Coast arcs and ignitions (spec/descendo.md §7) for an engine whose minimum thrust cannot
    /// act as a coast: a relaxed stage (minimum thrust 0) places the burns; its windows with
    /// T > ½ T_min, as many as the engine may still light (`ignition::burn_schedule`), become the
    /// lossless stage's schedule, engine off outside them and within [T_min, T_max] inside. An
    /// ignition is committed once it falls within the next guidance period; once the engine is in
    /// the plan's last window, it burns to touchdown.
    fn plan_burns(&mut self, s: &Settings, nav: &Nav, first: bool, socp1_first: bool, rep: &mut Report) -> Result<Trajectory, String> {
        // the engine burns now when a committed burn is under way in the held plan
        let burning_now = self.burns.lit > 0 && self.plan.as_ref().is_some_and(|p| nav.mass * norm(&p.w_at(nav.t)) > 0.5 * s.thrust_min);
        let relaxed = self.held_plan_then_socp1(s, nav, first, socp1_first, rep, |g, seed, rep| g.plan_to(s, nav, first, seed, BurnSchedule::always(s.nodes), 0.0, rep));
        let (relaxed, _, relaxed_problem) = relaxed.map_err(|e| format!("relaxed stage: {e}"))?;
        let mut burns = burn_schedule(&relaxed, s.thrust_min, self.burns.windows_left(burning_now), burning_now);
        let lossless = if nav.r[2] > s.h_p {
            // 2–4 SOCP 2 passes about the relaxed solution, engine off outside the windows
            let p = Problem { burns: burns.clone(), vehicle: Vehicle { thrust_min: s.thrust_min, ..relaxed_problem.vehicle }, ..relaxed_problem };
            self.socp2_passes(s, nav, p, relaxed, s.passes.clamp(2, 4), false, rep).map(|(_, tr)| (tr, "SOCP 2"))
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

    /// Build and solve one problem; Err((status code, why)).
    fn solve_one(&mut self, s: &Settings, p: &Problem, rep: &mut Report) -> Result<Trajectory, (i32, String)> {
        if rep.solves >= STEP_SOLVE_BUDGET {
            return Err((4, format!("the step's {STEP_SOLVE_BUDGET} solves are spent")));
        }
        let (sol, tr) = p.solve_trajectory(s.max_iter).map_err(|e| (6, e))?;
        rep.iterations += sol.iterations;
        rep.solve_time += sol.solve_time;
        rep.solves += 1;
        self.solves += 1;
        let code = status_code(&sol.status);
        if code > 1 {
            return Err((code, format!("{:?}", sol.status)));
        }
        rep.status = code;
        Ok(tr)
    }

    /// Up to `passes` SOCP 2 passes about `best`, each linearised about the previous one, stopped
    /// by `PASS_STOP_DW_M_S2` on the command of the next guidance period (`command_change`).
    /// Returns the last problem and its solution. `warm`: `best` is the held plan of an earlier
    /// step, so the first pass may already meet the stopping rule (against SOCP 1's solution it
    /// never does).
    fn socp2_passes(&mut self, s: &Settings, nav: &Nav, mut problem: Problem, mut best: Trajectory, passes: usize, warm: bool, rep: &mut Report) -> Result<(Problem, Trajectory), String> {
        // the whole plan without the warm start (the next step does not go on from it) and where
        // it places ignitions (its far nodes decide when the engine lights)
        let horizon = if s.warm_start && !self.plans_ignitions(s) { nav.t + s.guidance_period } else { f64::INFINITY };
        for pass in 0..passes {
            problem = socp2_about(s, nav, &problem, &best);
            match self.solve_one(s, &problem, rep) {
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
    /// `burns` and the given minimum thrust: drag frozen along the held plan (or a ballistic
    /// prediction without one), the mass expansion of the held plan (or of full thrust).
    fn socp1_problem(&self, s: &Settings, nav: &Nav, burns: BurnSchedule, thrust_min: f64) -> Problem {
        let (nodes, tf) = (s.nodes, s.t_f);
        let veh = Vehicle { thrust_min, ..Self::vehicle(s, nav.mass) };
        let dt = (tf - nav.t) / (nodes - 1) as f64;
        let times: Vec<f64> = (0..nodes).map(|k| nav.t + k as f64 * dt).collect();
        let (kappa, z_e, w0) = match &self.plan {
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

    /// SOCP 1, then above h_P the SOCP 2 passes, for a landing at t_f, with the engine burning on
    /// the windows of `burns` and the given minimum thrust; with `Seed::HeldPlan`, the SOCP 2
    /// passes about the held plan instead of SOCP 1. Err: why no solution.
    fn plan_to(&mut self, s: &Settings, nav: &Nav, first: bool, seed: Seed, burns: BurnSchedule, thrust_min: f64, rep: &mut Report) -> Result<(Trajectory, &'static str, Problem), String> {
        let mut problem = self.socp1_problem(s, nav, burns, thrust_min);
        let seeding = nav.r[2] > s.h_p;
        let times: Vec<f64> = (0..s.nodes).map(|k| nav.t + k as f64 * problem.dt()).collect();
        if seed == Seed::HeldPlan {
            let held = self.plan.as_ref().ok_or("no held plan to start from")?;
            let start = resample(held, nav, &times);
            return self.socp2_passes(s, nav, problem, start, s.passes, true, rep).map(|(p, tr)| (tr, "SOCP 2", p));
        }
        // Below h_P SOCP 1 is the plan: it gets SOCP 2's incidence limit and aerodynamic steering,
        // about the held plan (it is flown from there, and its slow last nodes fall under
        // incidence_min_q and are free), so that it asks only for what the command can realise
        // (the body within steering_tilt_max of retrograde above incidence_min_q; seen: a SOCP 1
        // plan tilted 45° at 6 kPa, the command capped at 10°, and the pad out of reach a second
        // later by 55 m). An engine that cannot hover keeps the unconstrained SOCP 1.
        if let (false, Some(held), true) = (seeding, &self.plan, thrust_min < IGNITION_LOGIC_THRUST_MIN) {
            let reference = resample(held, nav, &times);
            problem.incidence = Some((retrograde(s, &reference.r, &reference.v), s.incidence_max.cos()));
            problem.lift = Some(steering_bounds(s, &reference, &reference.v));
        }
        let mut best = match (self.solve_one(s, &problem, rep), &self.plan) {
            (Ok(t), _) => t,
            // SOCP 1 (frozen drag, no steering) can be infeasible where SOCP 2 is not: seed the
            // successive convexification from the held plan instead, above h_P.
            (Err(_), Some(held)) if seeding => resample(held, nav, &times),
            // Below h_P, where SOCP 1 is the plan: when the pad is out of reach, the nearest
            // reachable point (the two-problem approach, spec/descendo.md §16), so the stage still
            // has a soft landing plan that the next steps may bring nearer, instead of a held plan
            // flown open loop as it goes stale (seen: a 46 m miss after six infeasible steps). An
            // engine that cannot hover searches its ignition nodes instead (`plan_burns`).
            (Err((code, why)), _) if !seeding && thrust_min < IGNITION_LOGIC_THRUST_MIN && matches!(code, 2..=4) => {
                let nearest = Problem { landing_error_weight: Some(LANDING_ERROR_WEIGHT_PER_KM), ..problem.clone() };
                match self.solve_one(s, &nearest, rep) {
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
            (problem, best) = self.socp2_passes(s, nav, problem, best, passes, false, rep)?;
            stage = "SOCP 2";
        }
        Ok((best, stage, problem))
    }

    /// Acceptance (spec/descendo.md §8). Hard: lossless relaxation and a final mass above the
    /// dry mass. Soft: negligible virtual control and a replay that reaches the pad; a solution
    /// that misses them is still taken when its replay beats the held plan's replay from the
    /// same state (a stale plan only gets worse as the flight leaves it). Err: why rejected.
    fn judge(&self, s: &Settings, nav: &Nav, best: Trajectory, stage: &str, rep: &mut Report) -> Result<Trajectory, String> {
        let t_go = best.t.last().copied().unwrap_or(nav.t) - nav.t;
        let gap = best.relaxation_gap_above_minimum(s.thrust_min, s.thrust_max);
        let (miss, verr) = replay(s, nav, &best);
        rep.virtual_control = best.virtual_control;
        // A relaxation that is not lossless (σ > |w|) books more propellant than the thrust |w|
        // burns; the replay flies |w|, so it tells whether the plan still lands. For an engine
        // that can idle (the 3 kN default) that is what counts, and a gap is a soft criterion like
        // the virtual control (seen: eight steps in a row rejected for gaps of 0.015–1.8 m/s²,
        // 2–0.5 km up, the held plan flown open loop, 40 m off at the hand-over). An engine that
        // cannot throttle below T_min cannot fly a |w| under it: there the gap stays a hard test.
        let gap_hard = s.thrust_min >= IGNITION_LOGIC_THRUST_MIN;
        let within = best.virtual_control <= s.nu_tol
            && gap <= s.gap_tol
            && miss <= s.replay_position_tol.max(REPLAY_POSITION_PER_S * t_go)
            && verr <= s.replay_velocity_tol.max(REPLAY_VELOCITY_PER_S * t_go);
        let held = self.plan.as_ref().map(|p| replay_plan(s, nav, p));
        // Without a held plan the alternative is the plan-free landing near the ballistic impact
        // point: a plan that lands nearer (in its replay) is taken, and the later steps, from a
        // state nearer the pad, may reach it (seen: a first plan needing 19 m/s of virtual control
        // rejected, every later one too, and a soft landing 3.7 km off).
        let coast_miss = if held.is_none() { s.model.ballistic_miss(nav) } else { f64::INFINITY };
        let better_than_held = match held {
            Some((m0, v0)) => miss + 10.0 * verr < m0 + 10.0 * v0,
            None => miss + 10.0 * verr < coast_miss,
        };
        let reason = if gap_hard && gap > s.gap_tol {
            Some(format!("relaxation not lossless: max(σ − |w|) = {gap:.4} m/s²"))
        } else if best.mass.last().copied().unwrap_or(0.0) < s.dry_mass - 1e-6 {
            Some("plan ends below the dry mass".into())
        } else if !within && !better_than_held {
            Some(format!(
                "virtual control Σ|ν| = {:.3} m/s, max(σ − |w|) = {gap:.4} m/s², replay miss {miss:.2} m / {verr:.2} m/s, not better than the held plan{}",
                best.virtual_control,
                held.map(|(a, b)| format!(" ({a:.1} m / {b:.2} m/s)")).unwrap_or_else(|| format!(" (none held; the ballistic impact {coast_miss:.0} m off)"))
            ))
        } else {
            None
        };
        match reason {
            Some(r) => {
                rep.status = 5;
                Err(format!("{stage} solution rejected: {r}"))
            }
            None => {
                rep.accepted = true;
                rep.message = format!(
                    "{stage} accepted: {:.1} kg of propellant to touchdown at {:.1} s, replay miss {miss:.2} m / {verr:.2} m/s, gap {gap:.1e}",
                    best.propellant(),
                    best.t.last().copied().unwrap_or(nav.t)
                );
                Ok(best)
            }
        }
    }
}

/// A held plan at new node times, starting from the navigated state (a seed for SOCP 2).
fn resample(plan: &Plan, nav: &Nav, times: &[f64]) -> Trajectory {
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

    pub fn rtls_at_h_s() -> Nav {
        RTLS_AT_H_S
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

    /// What an aerodynamic force can give of a planned steering: its part across the air-relative
    /// flow (here with a 10 m/s wind along x).
    #[test]
    fn across_flow_keeps_only_the_steering_normal_to_the_air_relative_velocity() {
        let s = Settings { model: OnboardModel { wind: [10.0, 0.0, 0.0], ..OnboardModel::default() }, ..Settings::default() };
        let v = [10.0, 0.0, -100.0]; // air-relative: straight down
        let l = s.model.across_flow(&[3.0, -2.0, 1.5], &v);
        assert!((l[0] - 3.0).abs() < 1e-12 && (l[1] + 2.0).abs() < 1e-12 && l[2].abs() < 1e-12, "{l:?}");
        let v = [-60.0, 0.0, -80.0];
        let va = s.model.air_relative(&v);
        let l = s.model.across_flow(&[1.0, 2.0, 3.0], &v);
        assert!((l[0] * va[0] + l[1] * va[1] + l[2] * va[2]).abs() < 1e-9 && (l[1] - 2.0).abs() < 1e-12, "{l:?}");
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

    #[test]
    fn the_ballistic_miss_in_vacuum_is_the_parabola_s() {
        // no drag (scale 0): the fall from z0 at v_z meets the ground after (v_z + √(v_z² + 2 g z0))/g
        let s = Settings { model: OnboardModel { drag_scale: 0.0, ..OnboardModel::default() }, ..Settings::default() };
        let nav = Nav { t: 0.0, r: [1000.0, -200.0, 5000.0], v: [-30.0, 4.0, -100.0], mass: 4000.0 };
        let t = (-100.0 + (100.0f64 * 100.0 + 2.0 * G0 * 5000.0).sqrt()) / G0;
        let want = (1000.0 - 30.0 * t).hypot(-200.0 + 4.0 * t);
        // (RK4 is exact for the parabola; the impact is interpolated linearly within its 0.5 s
        // step, ≈ g h²/8 = 0.3 m of height there, a few centimetres along the ground)
        assert!((s.model.ballistic_miss(&nav) - want).abs() < 0.1, "{} against {want}", s.model.ballistic_miss(&nav));
    }

    /// In vacuum, without idle thrust, the earliest touchdown is the free fall to the height
    /// where full thrust stops the stage at the pad: z* = (v₀² + 2 g z₀) / (2 (a + g)) with
    /// a = T_max/m − g, reached at (√(2 a z*) − |v₀|)/g, then √(2 a z*)/a of braking (within the
    /// 0.25 s step). More drag, later.
    #[test]
    fn the_earliest_touchdown_in_vacuum_is_the_last_moment_full_thrust_stop() {
        let s = Settings { model: OnboardModel { drag_scale: 0.0, ..OnboardModel::default() }, thrust_min: 0.0, ..Settings::default() };
        let nav = Nav { t: 10.0, r: [300.0, 0.0, 5000.0], v: [-20.0, 0.0, -100.0], mass: 4000.0 };
        let a = s.thrust_max / nav.mass - G0;
        let z = (100.0f64 * 100.0 + 2.0 * G0 * 5000.0) / (2.0 * (a + G0));
        let v = (2.0 * a * z).sqrt();
        let want = 10.0 + (v - 100.0) / G0 + v / a;
        let got = earliest_touchdown(&s, &nav);
        assert!((got - want).abs() < 0.3, "{got} against {want}");
        let times: Vec<f64> = [0.8, 1.0, 1.3].iter().map(|&k| earliest_touchdown(&Settings { model: OnboardModel { drag_scale: k, ..OnboardModel::default() }, ..Settings::default() }, &RTLS_AT_H_S)).collect();
        assert!(times[0] < times[1] && times[1] < times[2], "{times:?}");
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

    /// A held-plan start that fails makes the next SOCP1_FIRST_STEPS steps start from SOCP 1,
    /// without the held plan at their t_f.
    #[test]
    fn a_failed_held_plan_start_puts_socp1_first_for_the_next_steps() {
        let s = Settings::default();
        let nav = rtls_at_h_s();
        let mut g = Descendo::default();
        assert!(g.step(&s, &nav).accepted);
        let tried = std::cell::RefCell::new(Vec::new());
        let mut rep = Report { status: 6, iterations: 0, solve_time: 0.0, solves: 0, accepted: false, message: String::new(), virtual_control: 0.0 };
        let only = |ok: Seed| {
            let tried = &tried;
            move |_: &mut Descendo, seed: Seed, _: &mut Report| -> Result<(), String> {
                tried.borrow_mut().push(seed);
                if seed == ok { Ok(()) } else { Err(format!("{seed:?} fails")) }
            }
        };
        // held plan first: it fails, SOCP 1 lands, the next steps put SOCP 1 first
        assert!(g.held_plan_then_socp1(&s, &nav, false, false, &mut rep, only(Seed::Socp1)).is_ok());
        assert_eq!(*tried.borrow(), vec![Seed::HeldPlan, Seed::Socp1]);
        assert_eq!(g.socp1_first_steps, SOCP1_FIRST_STEPS);
        // SOCP 1 first: the held plan is not tried, whether SOCP 1 lands or not
        for ok in [Seed::Socp1, Seed::HeldPlan] {
            tried.borrow_mut().clear();
            assert_eq!(g.held_plan_then_socp1(&s, &nav, false, true, &mut rep, only(ok)).is_ok(), ok == Seed::Socp1);
            assert_eq!(*tried.borrow(), vec![Seed::Socp1]);
        }
        // a step counts one of the SOCP 1-first steps off
        g.socp1_first_steps = SOCP1_FIRST_STEPS;
        g.step(&s, &nav);
        assert_eq!(g.socp1_first_steps, SOCP1_FIRST_STEPS - 1);
    }

    /// The planned touchdown time stays T_F_MISSION_END_MARGIN_S before the mission's end: t_f =
    /// 378 s from h_s (the earliest touchdown 383.2 s) with the mission ending at 390 s is raised
    /// to 380 s, not beyond, and a retry does not pass it either.
    #[test]
    fn the_touchdown_time_stays_before_the_missions_end() {
        let s = Settings { t_f: 378.0, touchdown_latest: 390.0, ..Settings::default() };
        let t_e = earliest_touchdown(&s, &rtls_at_h_s());
        assert!(t_e > s.touchdown_latest - T_F_MISSION_END_MARGIN_S, "{t_e}");
        let mut g = Descendo::default();
        let rep = g.step(&s, &rtls_at_h_s());
        assert!((g.effective(&s).t_f - (s.touchdown_latest - T_F_MISSION_END_MARGIN_S)).abs() < 1e-9, "{}: {}", g.effective(&s).t_f, rep.message);
        assert!(rep.message.contains("before the mission's end"), "{}", rep.message);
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
    use crate::descendo::model::fly_onboard;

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
