//! `cargo run --release -p fmu_guidance --example profile_socp`: Clarabel settings against each
//! other on the SOCP 1 and first SOCP 2 of the RTLS state at h_s (N = 50): setup and solve time
//! (best of 5), iterations, status, objective and z[N]. The evidence for `socp::REFINE`.

use clarabel::algebra::CscMatrix;
use clarabel::solver::*;
use fmu_guidance::descendo::guidance::RTLS_AT_H_S;
use fmu_guidance::descendo::scvx::{seed_problem, socp2_about};
use fmu_guidance::descendo::settings::Settings;
use fmu_guidance::descendo::socp::{ConeProgram, Trajectory, solve};
use std::time::Instant;

fn run(cp: &ConeProgram, tag: &str, f: impl Fn(DefaultSettingsBuilder<f64>) -> DefaultSettingsBuilder<f64>) {
    let cones = cp.clarabel_cones();
    let solver = || {
        let mut b = DefaultSettingsBuilder::default();
        b.verbose(false).max_iter(100).tol_gap_abs(1e-6).tol_gap_rel(1e-6).tol_feas(1e-6).presolve_enable(false).max_threads(1);
        let pm = CscMatrix::<f64>::zeros((cp.n, cp.n));
        DefaultSolver::new(&pm, &cp.q, &cp.a, &cp.b, &cones, f(b).build().unwrap()).unwrap()
    };
    let mut best = (1e9, 1e9, 0);
    for _ in 0..5 {
        let t0 = Instant::now();
        let mut s = solver();
        let t1 = Instant::now();
        s.solve();
        let t2 = Instant::now();
        let su = (t1 - t0).as_secs_f64() * 1e3; let so = (t2 - t1).as_secs_f64() * 1e3;
        if su + so < best.0 + best.1 { best = (su, so, s.solution.iterations); }
    }
    let mut s = solver();
    s.solve();
    println!("{tag:34} setup {:6.2} ms solve {:6.2} ms  it {}  {:?} obj {:.9} zN {:.9}", best.0, best.1, best.2, s.solution.status, s.solution.obj_val, s.solution.x[cp.layout.z(cp.layout.nodes-1)]);
}

fn main() {
    let s = Settings::default();
    let nav = RTLS_AT_H_S;
    let p1 = seed_problem(&s, &nav);
    let cp1 = p1.build().unwrap();
    let sol1 = solve(&cp1, 100).unwrap();
    let tr = Trajectory::from_solution(&p1, &cp1.layout, &sol1.x);
    let p2 = socp2_about(&s, &nav, &p1, &tr);
    let cp2 = p2.build().unwrap();
    for (name, cp) in [("socp1", &cp1), ("socp2", &cp2)] {
        println!("{name}: n {} m {} nnz {} cones {}", cp.n, cp.b.len(), cp.a.nzval.len(), cp.cones.len());
        run(cp, "refinement on (Clarabel default)", |b| { let mut b = b; b.iterative_refinement_enable(true); b });
        run(cp, "refinement off (ours)", |b| { let mut b = b; b.iterative_refinement_enable(false); b });
        run(cp, "no equil", |b| { let mut b = b; b.equilibrate_enable(false); b });
        run(cp, "refine reltol 1e-10", |b| { let mut b = b; b.iterative_refinement_reltol(1e-10); b });
        run(cp, "refine reltol 1e-8", |b| { let mut b = b; b.iterative_refinement_reltol(1e-8).iterative_refinement_abstol(1e-10); b });
        run(cp, "refine max 2", |b| { let mut b = b; b.iterative_refinement_max_iter(2); b });
        run(cp, "refine max 1", |b| { let mut b = b; b.iterative_refinement_max_iter(1); b });
    }
}
