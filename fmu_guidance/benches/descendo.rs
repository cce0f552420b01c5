//! `cargo bench -p fmu_guidance`: DESCENDO solve times on one core (spec/descendo.md §11).
//! For N = 25, 50, 100: SOCP 1 and SOCP 2 (setup + solve, best of 5) with iterations, and the full
//! guidance step (SOCP 1 + NP × SOCP 2, acceptance included), median and max over the guidance
//! steps of a recovery flown from h_s on the guidance's onboard point mass.

use fmu_guidance::descendo::guidance::{Descendo, RTLS_AT_H_S, SEED_TILT_MAX, Settings, ballistic, drag_acceleration, linearised_drag, retrograde, steering_bounds};
use fmu_guidance::descendo::socp::{AffineDrag, Problem, Stage, Trajectory, Vehicle, max_thrust_mass_profile, solve};
use fmu_guidance::onboard::G0;
use std::time::Instant;

fn best_of<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..runs {
        let t0 = Instant::now();
        let r = f();
        best = best.min(t0.elapsed().as_secs_f64());
        out = Some(r);
    }
    (best, out.unwrap())
}

fn main() {
    println!("DESCENDO on the RTLS state at h_s (25 km, 860 m/s), t_f = 390 s, one core:");
    for nodes in [25usize, 50, 100] {
        let s = Settings { nodes, ..Settings::default() };
        let nav = RTLS_AT_H_S;
        let veh = Descendo::vehicle(&s, nav.mass);
        let dt = (s.t_f - nav.t) / (nodes - 1) as f64;
        let times: Vec<f64> = (0..nodes).map(|k| nav.t + k as f64 * dt).collect();
        let p1 = Problem {
            r0: nav.r,
            v0: nav.v,
            w0: None,
            t0: nav.t,
            tf: s.t_f,
            nodes,
            vehicle: Vehicle { tilt_max: SEED_TILT_MAX, ..veh },
            drag: AffineDrag::frozen(&ballistic(&s, &nav, &times).0),
            z_expansion: max_thrust_mass_profile(&veh, nodes, dt),
            v_td: s.v_td,
            incidence: None,
            lift: None,
            stage: Stage::Socp1 { v_relax: s.v_relax, w_vz: s.w_vz },
        };
        let (t1, (cp1, sol1)) = best_of(5, || {
            let cp = p1.build().unwrap();
            let sol = solve(&cp, s.max_iter).unwrap();
            (cp, sol)
        });
        let tr = Trajectory::from_solution(&p1, &cp1.layout, &sol1.x);
        let mut p2 = p1.clone();
        p2.vehicle = veh;
        p2.drag = linearised_drag(&s, &tr);
        p2.z_expansion = tr.mass.iter().map(|m| (m / nav.mass).ln()).collect();
        p2.incidence = Some((retrograde(&s, &tr.r, &tr.v), s.incidence_max.cos()));
        p2.lift = Some(steering_bounds(&s, &tr, &tr.v));
        p2.stage = Stage::Socp2 { w_eta: s.w_eta, w_nu: s.w_nu, w_ref: tr.w.clone(), l_ref: tr.lift.clone(), cone_tan: (nav.r[0].hypot(nav.r[1]) / nav.r[2]).atan().max(s.gamma_min).tan() };
        let (t2, (cp2, sol2)) = best_of(5, || {
            let cp = p2.build().unwrap();
            let sol = solve(&cp, s.max_iter).unwrap();
            (cp, sol)
        });
        println!(
            "  N = {nodes:3}: SOCP 1 n = {:4}, m = {:4}: {:6.2} ms, {:2} iterations ({:?});  SOCP 2 n = {:4}, m = {:4}: {:6.2} ms, {:2} iterations ({:?})",
            cp1.n, cp1.b.len(), t1 * 1e3, sol1.iterations, sol1.status, cp2.n, cp2.b.len(), t2 * 1e3, sol2.iterations, sol2.status
        );
        // Full guidance steps along a recovery on the onboard model, commands held 1 s.
        let mut g = Descendo::default();
        let mut nav = RTLS_AT_H_S;
        let mut steps = Vec::new();
        for _ in 0..30 {
            let t0 = Instant::now();
            let rep = g.step(&s, &nav);
            steps.push((t0.elapsed().as_secs_f64(), rep.solves, rep.accepted));
            let Some(plan) = g.plan.clone() else { break };
            for _ in 0..10 {
                let (thrust, dir) = plan.thrust_command(nav.t + 0.05, nav.mass, s.thrust_min, s.thrust_max);
                let d = drag_acceleration(&s, &nav.r, &nav.v, nav.mass);
                let a: [f64; 3] = std::array::from_fn(|i| thrust / nav.mass * dir[i] + d[i] - if i == 2 { G0 } else { 0.0 });
                for i in 0..3 {
                    nav.r[i] += 0.1 * nav.v[i] + 0.005 * a[i];
                    nav.v[i] += 0.1 * a[i];
                }
                nav.mass -= thrust / (s.isp * G0) * 0.1;
                nav.t += 0.1;
            }
        }
        let mut times: Vec<f64> = steps.iter().map(|s| s.0).collect();
        times.sort_by(f64::total_cmp);
        let accepted = steps.iter().filter(|s| s.2).count();
        println!(
            "           full guidance step over {} steps: median {:6.1} ms, max {:6.1} ms ({} SOCPs per step after the first, {accepted} accepted)",
            times.len(),
            times[times.len() / 2] * 1e3,
            times[times.len() - 1] * 1e3,
            steps.get(1).map(|s| s.1).unwrap_or(0)
        );
    }
}
