//! `cargo run --release -p fmu_guidance --example ignition_study [thrust_min_N] [t_f_s]`: the
//! closed-loop DRL state at h_s (283.93 s, 11.6 t) with a 60 kN minimum thrust (DESIGN.md §6): the
//! relaxed stage's thrust per node, its burn windows, and the lossless stage (6 SOCP 2 passes) for
//! each candidate burn schedule: virtual control, propellant and the replay through the onboard
//! model. The evidence for `descendo::ignition::burn_schedule` (spec §7's single ignition at the
//! last window needs > 100 m/s of virtual control here; the two windows need none).

use fmu_guidance::descendo::scvx::{seed_problem, socp2_about};
use fmu_guidance::descendo::flight::replay;
use fmu_guidance::descendo::model::{Nav, OnboardModel};
use fmu_guidance::descendo::settings::Settings;
use fmu_guidance::descendo::ignition::{burn_schedule, relaxed_burn_windows};
use fmu_guidance::descendo::socp::{BurnSchedule, Problem, Trajectory, Vehicle};
use fmu_guidance::vec3::norm;

fn solved(p: &Problem) -> Result<Trajectory, String> {
    let (sol, tr) = p.solve_trajectory(100)?;
    match sol.status {
        clarabel::solver::SolverStatus::Solved | clarabel::solver::SolverStatus::AlmostSolved => Ok(tr),
        other => Err(format!("{other:?}")),
    }
}

fn passes(s: &Settings, nav: &Nav, mut p: Problem, mut best: Trajectory, n: usize) -> Result<(Problem, Trajectory), String> {
    for _ in 0..n {
        p = socp2_about(s, nav, &p, &best);
        best = solved(&p)?;
    }
    Ok((p, best))
}

fn main() {
    let arg = |i: usize, default: f64| std::env::args().nth(i).map_or(default, |a| a.parse().expect("a number"));
    let (thrust_min, t_f) = (arg(1, 60e3), arg(2, 384.0));
    // examples/scenarios/drl.json's guidance settings; the relaxed stage plans with no minimum
    let relaxed_settings = Settings { t_f, thrust_max: 600e3, thrust_min: 0.0, model: OnboardModel { pad_alt: 0.0, ..OnboardModel::default() }, ..Settings::default() };
    let s = Settings { thrust_min, ..relaxed_settings.clone() };
    let nav = Nav { t: 283.93, r: [-20208.50, 965.06, 24962.38], v: [1197.873, -2.581, -762.801], mass: 11644.08 };
    let p1 = seed_problem(&relaxed_settings, &nav);
    let first = solved(&p1).expect("relaxed SOCP 1");
    let (p2, relaxed) = passes(&relaxed_settings, &nav, p1, first, 8).expect("relaxed SOCP 2");
    let (miss, verr) = replay(&relaxed_settings, &nav, &relaxed);
    println!("relaxed stage: {:.1} kg, Σ|ν| {:.3} m/s, replay {miss:.1} m / {verr:.2} m/s; thrust [kN] per node:", relaxed.propellant(), relaxed.virtual_control);
    for (k, t) in relaxed.t.iter().enumerate() {
        print!("{t:6.1}:{:4.0}{}", norm(&relaxed.w[k]) * relaxed.mass[k] / 1e3, if k % 10 == 9 { "\n" } else { " " });
    }
    let windows = relaxed_burn_windows(&relaxed, thrust_min);
    println!("\nburn windows above ½ T_min: {windows:?}");
    let nodes = relaxed.t.len();
    let candidates = [
        ("single ignition at the last window (spec §7)", BurnSchedule::ignition_at(nodes, windows.last().map_or(0, |w| w.0))),
        ("single ignition at the first window", BurnSchedule::ignition_at(nodes, windows.first().map_or(0, |w| w.0))),
        ("burn_schedule, two burns left", burn_schedule(&relaxed, thrust_min, 2, false)),
    ];
    for (name, burns) in candidates {
        print!("{name} {:?}: ", burns.burn_windows());
        let p = Problem { burns, vehicle: Vehicle { thrust_min, ..p2.vehicle }, ..p2.clone() };
        match passes(&s, &nav, p, relaxed.clone(), 6) {
            Ok((_, tr)) => {
                let (miss, verr) = replay(&s, &nav, &tr);
                println!("{:.1} kg, Σ|ν| {:.3} m/s, replay {miss:.1} m / {verr:.2} m/s", tr.propellant(), tr.virtual_control);
            }
            Err(e) => println!("failed: {e}"),
        }
    }
}
