//! `cargo run --release -p fmu_guidance --example dump_socp -- DIR`: write the SOCP 1 and the first
//! SOCP 2 of DESCENDO for the RTLS state at h_s as Clarabel standard-form data (JSON, CSC arrays),
//! each with Clarabel-rs's solution, so another solver can be run on identical problem data
//! (tests/test_descendo_cross_solver.py).

use fmu_guidance::descendo::guidance::{RTLS_AT_H_S, Settings, seed_problem, socp2_about};
use fmu_guidance::descendo::socp::{Problem, Trajectory, solve};
use std::path::PathBuf;

fn main() -> Result<(), String> {
    let dir = PathBuf::from(std::env::args().nth(1).ok_or("usage: dump_socp DIR")?);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let s = Settings::default();
    let nav = RTLS_AT_H_S;
    let write = |name: &str, p: &Problem| -> Result<Trajectory, String> {
        let cp = p.build()?;
        let sol = solve(&cp, s.max_iter)?;
        let tr = Trajectory::from_solution(p, &cp.layout, &sol.x);
        let x = sol.x.iter().map(|v| format!("{v:e}")).collect::<Vec<_>>().join(",");
        let text = format!(
            "{{\"problem\":{},\"clarabel_rs\":{{\"status\":\"{:?}\",\"objective\":{:e},\"iterations\":{},\"propellant\":{:e},\"x\":[{x}]}},\"z_final_index\":{}}}",
            cp.to_json(),
            sol.status,
            sol.objective,
            sol.iterations,
            tr.propellant(),
            cp.layout.z(p.nodes - 1)
        );
        std::fs::write(dir.join(format!("{name}.json")), text).map_err(|e| e.to_string())?;
        println!("{name}: n = {}, m = {}, {:?} in {} iterations, objective {:.8}, propellant {:.3} kg", cp.n, cp.b.len(), sol.status, sol.iterations, sol.objective, tr.propellant());
        Ok(tr)
    };
    let p1 = seed_problem(&s, &nav);
    let first = write("socp1", &p1)?;
    write("socp2", &socp2_about(&s, &nav, &p1, &first))?;
    Ok(())
}
