//! `cargo run --release -p fmu_guidance --example dump_socp -- DIR`: write the SOCP 1 and the first
//! SOCP 2 of DESCENDO for the RTLS state at h_s as Clarabel standard-form data (JSON, CSC arrays),
//! each with Clarabel-rs's solution, so another solver can be run on identical problem data
//! (tests/test_descendo_cross_solver.py).

use fmu_guidance::descendo::guidance::{Descendo, RTLS_AT_H_S, SEED_TILT_MAX, Settings, ballistic, linearised_drag, retrograde, steering_bounds};
use fmu_guidance::descendo::socp::{AffineDrag, Problem, Stage, Trajectory, Vehicle, max_thrust_mass_profile, solve};
use std::path::PathBuf;

fn main() -> Result<(), String> {
    let dir = PathBuf::from(std::env::args().nth(1).ok_or("usage: dump_socp DIR")?);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let s = Settings::default();
    let nav = RTLS_AT_H_S;
    let veh = Descendo::vehicle(&s, nav.mass);
    let n = s.nodes;
    let dt = (s.t_f - nav.t) / (n - 1) as f64;
    let times: Vec<f64> = (0..n).map(|k| nav.t + k as f64 * dt).collect();
    let mut p = Problem {
        r0: nav.r,
        v0: nav.v,
        w0: None,
        t0: nav.t,
        tf: s.t_f,
        nodes: n,
        vehicle: Vehicle { tilt_max: SEED_TILT_MAX, ..veh },
        drag: AffineDrag::frozen(&ballistic(&s, &nav, &times).0),
        z_expansion: max_thrust_mass_profile(&veh, n, dt),
        v_td: s.v_td,
        incidence: None,
        lift: None,
        stage: Stage::Socp1 { v_relax: s.v_relax, w_vz: s.w_vz },
    };
    let mut write = |name: &str, p: &Problem| -> Result<Trajectory, String> {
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
    let first = write("socp1", &p)?;
    p.vehicle = veh;
    p.drag = linearised_drag(&s, &first);
    p.z_expansion = first.mass.iter().map(|m| (m / nav.mass).ln()).collect();
    let gamma = (nav.r[0].hypot(nav.r[1]) / nav.r[2]).atan().max(s.gamma_min);
    p.incidence = Some((retrograde(&s, &first.r, &first.v), s.incidence_max.cos()));
    p.lift = Some(steering_bounds(&s, &first, &first.v));
    p.stage = Stage::Socp2 { w_eta: s.w_eta, w_nu: s.w_nu, w_ref: first.w.clone(), l_ref: first.lift.clone(), cone_tan: gamma.tan() };
    write("socp2", &p)?;
    Ok(())
}
