//! `cargo run --release -p fmu_guidance --example dump_socp -- DIR [N]`: write the SOCP 1 and the
//! first SOCP 2 of DESCENDO for the RTLS state at h_s (N nodes, default the FMU's 50) as Clarabel
//! standard-form data (JSON, CSC arrays), each with Clarabel-rs's solution and its setup + solve
//! time, so another solver can be run on identical problem data (tests/test_descendo_cross_solver.py,
//! examples/bench_descendo_cvxpy.py). SOCP 1 also carries its physical data (state, horizon,
//! vehicle, frozen drag, mass expansion, weights) for a model written independently of ours.

use fmu_guidance::descendo::guidance::{RTLS_AT_H_S, Settings, seed_problem, socp2_about};
use fmu_guidance::descendo::socp::{Problem, Stage, Trajectory, solve};
use fmu_guidance::onboard::G0;
use std::path::PathBuf;
use std::time::Instant;

/// SOCP 1's physical data in SI units (the frozen drag as κ[k]: d[k] = −κ[k] v[k]).
fn physics_json(p: &Problem) -> String {
    let list = |v: &[f64]| v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(",");
    let kappa: Vec<f64> = p.drag.jv.iter().map(|j| -j[0][0]).collect();
    let (v_relax, w_vz) = match p.stage {
        Stage::Socp1 { v_relax, w_vz } => (v_relax, w_vz),
        _ => (f64::NAN, f64::NAN),
    };
    let veh = &p.vehicle;
    format!(
        "{{\"r0\":[{}],\"v0\":[{}],\"t0\":{:e},\"tf\":{:e},\"nodes\":{},\"mass\":{:e},\"dry_mass\":{:e},\"isp\":{:e},\"g0\":{:e},\
         \"thrust_min\":{:e},\"thrust_max\":{:e},\"tilt_max\":{:e},\"thrust_rate_max\":{:e},\"kappa\":[{}],\"z_expansion\":[{}],\
         \"v_relax\":{:e},\"w_vz\":{:e},\"velocity_unit\":{:e}}}",
        list(&p.r0),
        list(&p.v0),
        p.t0,
        p.tf,
        p.nodes,
        veh.mass,
        veh.dry_mass,
        veh.isp,
        G0,
        veh.thrust_min,
        veh.thrust_max,
        veh.tilt_max,
        veh.thrust_rate_max,
        list(&kappa),
        list(&p.z_expansion),
        v_relax,
        w_vz,
        fmu_guidance::descendo::socp::V
    )
}

fn main() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().ok_or("usage: dump_socp DIR [N]")?);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let mut s = Settings::default();
    if let Some(n) = args.next() {
        s.nodes = n.parse().map_err(|e| format!("N: {e}"))?;
    }
    let nav = RTLS_AT_H_S;
    let write = |name: &str, p: &Problem| -> Result<Trajectory, String> {
        let cp = p.build()?;
        let (mut best, mut sol) = (f64::INFINITY, None);
        for _ in 0..5 {
            let t0 = Instant::now();
            let cp = p.build()?;
            let out = solve(&cp, s.max_iter)?;
            best = best.min(t0.elapsed().as_secs_f64());
            sol = Some(out);
        }
        let sol = sol.unwrap();
        let tr = Trajectory::from_solution(p, &cp.layout, &sol.x);
        let x = sol.x.iter().map(|v| format!("{v:e}")).collect::<Vec<_>>().join(",");
        let physics = if matches!(p.stage, Stage::Socp1 { .. }) { physics_json(p) } else { "null".into() };
        let text = format!(
            "{{\"problem\":{},\"physics\":{physics},\"clarabel_rs\":{{\"status\":\"{:?}\",\"objective\":{:e},\"iterations\":{},\"propellant\":{:e},\"build_setup_solve_s\":{best:e},\"x\":[{x}]}},\"z_final_index\":{}}}",
            cp.to_json(),
            sol.status,
            sol.objective,
            sol.iterations,
            tr.propellant(),
            cp.layout.z(p.nodes - 1)
        );
        std::fs::write(dir.join(format!("{name}.json")), text).map_err(|e| e.to_string())?;
        println!(
            "{name}: N = {}, n = {}, m = {}, {:?} in {} iterations, objective {:.8}, propellant {:.3} kg, {:.2} ms build + setup + solve",
            p.nodes,
            cp.n,
            cp.b.len(),
            sol.status,
            sol.iterations,
            sol.objective,
            tr.propellant(),
            best * 1e3
        );
        Ok(tr)
    };
    let p1 = seed_problem(&s, &nav);
    let first = write("socp1", &p1)?;
    write("socp2", &socp2_about(&s, &nav, &p1, &first))?;
    Ok(())
}
