//! `cargo run --release -p fmu_guidance --example dump_socp -- DIR [N] [rtls|drl]`: write the SOCP 1
//! and the first SOCP 2 of DESCENDO for the RTLS (default) or DRL state at h_s (N nodes, default the
//! FMU's 50; DRL with its scenario's 600 kN and t_f = 384 s) as Clarabel
//! standard-form data (JSON, CSC arrays), each with Clarabel-rs's solution and its setup + solve
//! time, so another solver can be run on identical problem data (tests/test_descendo_cross_solver.py,
//! examples/bench_descendo_cvxpy.py). SOCP 1 also carries its physical data (state, horizon,
//! vehicle, frozen drag, mass expansion, weights) for a model written independently of ours; SOCP 2 its
//! linearised drag, trust-region reference, steering, incidence and cone data.

use fmu_guidance::descendo::guidance::{DRL_AT_H_S, DRL_T_F_S, DRL_THRUST_MAX_N, RTLS_AT_H_S};
use fmu_guidance::descendo::scvx::{seed_problem, socp2_about};
use fmu_guidance::descendo::settings::Settings;
use fmu_guidance::descendo::ignition::{MAX_RECOVERY_BURNS, burn_schedule};
use fmu_guidance::descendo::socp::{Problem, Stage, Trajectory, Vehicle, solve};

/// The minimum thrust of the coast-arc problem [N] (DESIGN.md §6: a realistic 60 kN).
const COAST_ARC_THRUST_MIN_N: f64 = 60e3;
use fmu_guidance::onboard::{self, G0};
use std::path::PathBuf;
use std::time::Instant;

/// A problem's physical data in SI units: state, horizon, vehicle, mass expansion, and the drag
/// as the affine form d[k] = c0[k] + Jv[k] v[k] + jz[k] z[k] + jh[k] r_z[k]; for SOCP 1 also κ[k]
/// (d[k] = −κ[k] v[k]) and its weights; for SOCP 2 the trust-region reference, the steering and
/// incidence data, the flight-path cone and its weights.
fn physics_json(p: &Problem) -> String {
    let list = |v: &[f64]| v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(",");
    let vecs = |v: &[[f64; 3]]| v.iter().map(|x| format!("[{}]", list(x))).collect::<Vec<_>>().join(",");
    let mats = |v: &[[[f64; 3]; 3]]| v.iter().map(|m| format!("[{}]", vecs(m))).collect::<Vec<_>>().join(",");
    let kappa: Vec<f64> = p.drag.jv.iter().map(|j| -j[0][0]).collect();
    let veh = &p.vehicle;
    let stage = match &p.stage {
        Stage::Socp1 { v_relax, w_vz } => format!("\"stage\":\"socp1\",\"kappa\":[{}],\"v_relax\":{v_relax:e},\"w_vz\":{w_vz:e}", list(&kappa)),
        Stage::Socp2 { w_eta, w_nu, w_ref, l_ref, cone_tan } => {
            let lift = p.lift.as_ref().map(|l| l.iter().map(|(u, r)| format!("[{},{r:e}]", format!("[{}]", list(u)))).collect::<Vec<_>>().join(",")).unwrap_or_default();
            let (inc, cos_max) = p.incidence.as_ref().map(|(d, c)| (d.iter().map(|u| u.map(|u| format!("[{}]", list(&u))).unwrap_or("null".into())).collect::<Vec<_>>().join(","), *c)).unwrap_or_default();
            format!(
                "\"stage\":\"socp2\",\"w_eta\":{w_eta:e},\"w_nu\":{w_nu:e},\"w_ref\":[{}],\"l_ref\":[{}],\"cone_tan\":{cone_tan:e},\"lift\":[{lift}],\"incidence\":[{inc}],\"incidence_cos\":{cos_max:e},\"v_td\":{:e}",
                vecs(w_ref),
                vecs(l_ref),
                p.v_td
            )
        }
    };
    format!(
        "{{\"r0\":[{}],\"v0\":[{}],\"t0\":{:e},\"tf\":{:e},\"nodes\":{},\"mass\":{:e},\"dry_mass\":{:e},\"isp\":{:e},\"g0\":{:e},\
         \"thrust_min\":{:e},\"thrust_max\":{:e},\"tilt_max\":{:e},\"thrust_rate_max\":{:e},\"z_expansion\":[{}],\
         \"drag\":{{\"c0\":[{}],\"jv\":[{}],\"jz\":[{}],\"jh\":[{}]}},\"burns\":[{}],{stage}}}",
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
        list(&p.z_expansion),
        vecs(&p.drag.c0),
        mats(&p.drag.jv),
        vecs(&p.drag.jz),
        vecs(&p.drag.jh),
        (0..p.nodes).map(|k| if p.burns.is_on(k) { "true" } else { "false" }).collect::<Vec<_>>().join(",")
    )
}

fn main() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().ok_or("usage: dump_socp DIR [N]")?);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    // The independent models (tests/test_descendo_cross_solver.py) write the paper's configuration
    // (examples/scenarios/rtls_paper.json): 10° of steering tilt, the cone through the current
    // position; the defaults' 15° and 5 s look-ahead are the same formulas at other values.
    let mut s = Settings { steering_tilt_max: 10f64.to_radians(), cone_lookahead: 0.0, ..Settings::default() };
    if let Some(n) = args.next() {
        s.nodes = n.parse().map_err(|e| format!("N: {e}"))?;
    }
    let nav = match args.next().as_deref() {
        None | Some("rtls") => RTLS_AT_H_S,
        Some("drl") => {
            (s.thrust_max, s.t_f) = (DRL_THRUST_MAX_N, DRL_T_F_S);
            DRL_AT_H_S
        }
        Some(other) => return Err(format!("unknown state {other}: rtls or drl")),
    };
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
        let physics = physics_json(p);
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
    // The independent models write the paper's trapezoidal rule: SOCP 2 without the
    // discretisation defects (their rows are checked in SI by socp's unit tests).
    let paper = Settings { defect_correction: false, ..s.clone() };
    write("socp2", &socp2_about(&paper, &nav, &p1, &first))?;
    std::fs::write(dir.join("reference.json"), reference_json(&s, &nav, &first)).map_err(|e| e.to_string())?;
    // A coast-arc problem (spec/descendo.md §7): the lossless SOCP 1 with a 60 kN minimum thrust on
    // the burn schedule that the relaxed SOCP 1 solution's windows give (engine off outside them).
    let relaxed = Settings { thrust_min: 0.0, ..s.clone() };
    let pr = seed_problem(&relaxed, &nav);
    let (_, relaxed_tr) = pr.solve_trajectory(s.max_iter)?;
    let burns = burn_schedule(&relaxed_tr, COAST_ARC_THRUST_MIN_N, MAX_RECOVERY_BURNS, false);
    let coast = Problem { burns, vehicle: Vehicle { thrust_min: COAST_ARC_THRUST_MIN_N, ..pr.vehicle }, ..pr };
    write("socp1_burns", &coast)?;
    Ok(())
}

/// The SOCP 1 solution SOCP 2 is linearised about, with the navigated velocity and the onboard
/// atmosphere and drag coefficient at each of its nodes (the guidance's own tables, which a
/// second implementation of the linearisation takes as given), so the SOCP 2 data can be
/// recomputed from spec/descendo.md §3 and §5 elsewhere (tests/test_descendo_cross_solver.py).
fn reference_json(s: &Settings, nav: &fmu_guidance::descendo::model::Nav, tr: &Trajectory) -> String {
    let list = |v: &[f64]| v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(",");
    let vecs = |v: &[[f64; 3]]| v.iter().map(|x| format!("[{}]", list(x))).collect::<Vec<_>>().join(",");
    let h: Vec<f64> = tr.r.iter().map(|r| s.model.pad_alt + r[2]).collect();
    let speed: Vec<f64> = tr.v.iter().map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()).collect();
    let rho: Vec<f64> = h.iter().map(|&h| onboard::density(h)).collect();
    let rho_steer: Vec<f64> = h.iter().map(|&h| onboard::density(h.max(s.model.pad_alt))).collect();
    let big_h: Vec<f64> = h.iter().map(|&h| onboard::scale_height(h.max(0.0))).collect();
    let cd: Vec<f64> = h.iter().zip(&speed).map(|(&h, &v)| onboard::drag_coefficient(v.max(1e-3) / onboard::speed_of_sound(h))).collect();
    // the steering bounds' lift slope CN_α − CA is taken at the velocity SOCP 2 steers about: the
    // navigated one at node 0, the reference's after it
    let mach_steer: Vec<f64> = h
        .iter()
        .zip(&speed)
        .enumerate()
        .map(|(k, (&h, &v))| {
            let v = if k == 0 { (nav.v[0] * nav.v[0] + nav.v[1] * nav.v[1] + nav.v[2] * nav.v[2]).sqrt() } else { v };
            v.max(1e-3) / onboard::speed_of_sound(h.max(s.model.pad_alt))
        })
        .collect();
    let cd_steer: Vec<f64> = mach_steer.iter().map(|&m| onboard::drag_coefficient(m)).collect();
    format!(
        "{{\"t\":[{}],\"r\":[{}],\"v\":[{}],\"mass\":[{}],\"sigma\":[{}],\"w\":[{}],\"lift\":[{}],\"nav_v\":[{}],\"rho\":[{}],\"rho_steering\":[{}],\"scale_height\":[{}],\"cd\":[{}],\"cd_steering\":[{}],\"mach_steering\":[{}]}}",
        list(&tr.t),
        vecs(&tr.r),
        vecs(&tr.v),
        list(&tr.mass),
        list(&tr.sigma),
        vecs(&tr.w),
        vecs(&tr.lift),
        list(&nav.v),
        list(&rho),
        list(&rho_steer),
        list(&big_h),
        list(&cd),
        list(&cd_steer),
        list(&mach_steer)
    )
}
