//! `cargo bench -p fmu_guidance`: DESCENDO solve times on one core (spec/descendo.md §11).
//! For N = 25, 50, 100: SOCP 1 and SOCP 2 (setup + solve, best of 5) with iterations, and the full
//! guidance step (SOCP 1 + NP × SOCP 2, acceptance included), median and max over the guidance
//! steps of a recovery flown from h_s on the guidance's onboard point mass.

use fmu_guidance::descendo::guidance::{Descendo, RTLS_AT_H_S};
use fmu_guidance::descendo::scvx::{seed_problem, socp2_about};
use fmu_guidance::descendo::flight::fly_onboard;
use fmu_guidance::descendo::settings::Settings;
use fmu_guidance::descendo::socp::{Trajectory, solve};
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
        let p1 = seed_problem(&s, &nav);
        let (t1, (cp1, sol1)) = best_of(5, || {
            let cp = p1.build().unwrap();
            let sol = solve(&cp, s.max_iter).unwrap();
            (cp, sol)
        });
        let tr = Trajectory::from_solution(&p1, &cp1.layout, &sol1.x);
        let p2 = socp2_about(&s, &nav, &p1, &tr);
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
            fly_onboard(&s, &plan, &mut nav, 1.0);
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
