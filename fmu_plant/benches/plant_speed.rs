//! `cargo bench -p fmu_plant`: integrator steps per second and real-time factor of the plant in
//! perfect attitude mode (100 Hz, the paper's runs) and closed attitude mode (500 Hz, TVC, fins
//! and cold gas active), on the plant's Rust API (no FMI overhead; see examples/ for fmpy).

use fmu_plant::aerodynamics::tables::AeroData;
use fmu_plant::environment::wind::{MeanWind, Turbulence, WindField};
use fmu_plant::vehicle_model::{AttitudeMode, Commands, Initial, Plant, PlantConfig};
use nalgebra::Vector3;
use std::time::Instant;

fn config(mode: AttitudeMode, dt: f64, turbulence: Turbulence) -> PlantConfig {
    PlantConfig::nominal_rtls(mode, dt, WindField::new(MeanWind::KourouDesign, turbulence, 7))
}

fn run(label: &str, cfg: &PlantConfig, init: Initial, seconds: f64, cmd: impl Fn(f64) -> Commands) {
    let aero = AeroData::shipped();
    let h = 0.01;
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let mut p = Plant::new(cfg, init, 0.0).unwrap();
        let t0 = Instant::now();
        let n = (seconds / h) as usize;
        for k in 0..n {
            let t = k as f64 * h;
            p.step(cfg, &aero, &cmd(t), t, h).unwrap();
            std::hint::black_box(p.observe(cfg, &aero, &cmd(t)));
        }
        best = best.min(t0.elapsed().as_secs_f64());
    }
    let steps = seconds / cfg.dt;
    println!(
        "{label:<44} {:>9.0} integrator steps/s   real-time factor {:>7.0}×   ({seconds} s simulated in {:.1} ms, best of 5)",
        steps / best,
        seconds / best,
        best * 1e3
    );
}

fn main() {
    let ascent = |t: f64| Commands {
        thrust: if t < 110.0 { 2.3e6 } else { 0.0 },
        roll: std::f64::consts::PI,
        pitch: (90.0 - 0.6 * t.min(110.0)).to_radians(),
        separation: t >= 112.0,
        ..Default::default()
    };
    run("perfect attitude, 100 Hz, 400 s flight", &config(AttitudeMode::Perfect, 0.01, Turbulence::None), Initial::OnPad, 400.0, ascent);
    run("perfect attitude, 100 Hz, moderate Dryden", &config(AttitudeMode::Perfect, 0.01, Turbulence::Moderate), Initial::OnPad, 400.0, ascent);
    let descent = Initial::State {
        r_rp: Vector3::new(9_780.0, 1_230.0, 25_000.0),
        v_rp: Vector3::new(-515.0, 0.0, -688.9),
        roll: 0.0,
        pitch: 53.2f64.to_radians(),
        yaw: 0.0,
        propellant: 2_385.0,
        separated: true,
    };
    let active = |t: f64| Commands {
        thrust: 2e5,
        tvc: [0.01 * (0.5 * t).sin(), 0.005],
        fins: [0.05, -0.05, 0.02, -0.02],
        rcs: [0.3, -0.2],
        ..Default::default()
    };
    run("closed attitude, 500 Hz, 60 s descent", &config(AttitudeMode::Closed, 0.002, Turbulence::Moderate), descent, 60.0, active);
}
