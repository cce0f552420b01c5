//! The plant truth of dispersion campaigns (crate::dispersions, DESIGN.md §4): each parameter
//! changes the physics the way its definition says, checked against the nominal plant at the same
//! state (ratios of forces, the rocket equation, the parallel-axis theorem, rotation of the wind).

use fmu_plant::aerodynamics::tables::AeroData;
use fmu_plant::dispersions::Dispersions;
use fmu_plant::environment::wind::{MEAN_WIND_HEADING_DEG, MeanWind, Turbulence, WindField};
use fmu_plant::equations_of_motion as eom;
use fmu_plant::vehicle::DRY_STAGE;
use fmu_plant::vehicle_model::{AttitudeMode, Commands, Initial, Observation, Plant, PlantConfig};
use nalgebra::Vector3;

fn config(mode: AttitudeMode, d: Dispersions, wind: WindField) -> PlantConfig {
    let mut c = PlantConfig::nominal_rtls(mode, 0.01, wind);
    c.dispersions = d;
    c
}

fn calm() -> WindField {
    WindField::new(MeanWind::None, Turbulence::None, 1)
}

/// A separated stage at (x, 0, z) [m] moving at (vx, 0, vz) [m/s] in the RP frame, pitched `pitch_deg`.
fn stage(cfg: &PlantConfig, r: Vector3<f64>, v: Vector3<f64>, pitch_deg: f64, propellant: f64) -> Plant {
    let init = Initial::State { r_rp: r, v_rp: v, roll: 0.0, pitch: pitch_deg.to_radians(), yaw: 0.0, propellant, separated: true };
    Plant::new(cfg, init, 0.0).unwrap()
}

/// A descending stage base first at ≈ 24° total incidence, 10 km up, where CA and CN both act.
fn descending(d: Dispersions) -> (Observation, PlantConfig) {
    let cfg = config(AttitudeMode::Perfect, d, calm());
    let p = stage(&cfg, Vector3::new(1000.0, 0.0, 10_000.0), Vector3::new(-200.0, 0.0, -300.0), 80.0, 2000.0);
    let cmd = Commands { pitch: 80f64.to_radians(), ..Default::default() };
    (p.observe(&cfg, &AeroData::shipped(), &cmd), cfg)
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[test]
fn density_factor_scales_drag_and_dynamic_pressure_not_mach() {
    let (nom, _) = descending(Dispersions::NOMINAL);
    let (d, _) = descending(Dispersions { density: 1.1, ..Dispersions::NOMINAL });
    let v_hat = nom.aero.v_air_b / nom.aero.speed;
    let drag = |o: &Observation| -o.aero.force_b.dot(&v_hat);
    assert!(drag(&nom) > 0.0);
    assert!(rel(drag(&d), 1.1 * drag(&nom)) < 1e-12, "10 % more drag");
    assert!(rel(d.aero.q, 1.1 * nom.aero.q) < 1e-12);
    assert_eq!(d.aero.mach, nom.aero.mach);
    // Sutton–Graves: heat flux ∝ √ρ
    assert!(rel(d.aero.heat_flux, 1.1f64.sqrt() * nom.aero.heat_flux) < 1e-12);
}

#[test]
fn ca_and_cn_factors_scale_the_axial_and_normal_forces() {
    let (nom, _) = descending(Dispersions::NOMINAL);
    let (d, _) = descending(Dispersions { ca: 1.15, cn: 0.8, ..Dispersions::NOMINAL });
    assert!(nom.aero.alpha_eff.to_degrees() > 150.0 && nom.aero.alpha_eff.to_degrees() < 160.0, "{}", nom.aero.alpha_eff.to_degrees());
    let normal = |o: &Observation| Vector3::new(0.0, o.aero.force_b.y, o.aero.force_b.z);
    assert!(normal(&nom).norm() > 1e3);
    assert!(rel(d.aero.force_b.x, 1.15 * nom.aero.force_b.x) < 1e-12);
    assert!((normal(&d) - 0.8 * normal(&nom)).norm() < 1e-12 * normal(&nom).norm());
}

#[test]
fn centre_of_pressure_offset_moves_the_moment_arm() {
    let (nom, _) = descending(Dispersions::NOMINAL);
    let (d, _) = descending(Dispersions { x_cp: 0.3, ..Dispersions::NOMINAL });
    assert_eq!(d.aero.coeffs.x_cp, nom.aero.coeffs.x_cp + 0.3);
    assert_eq!(d.aero.force_b, nom.aero.force_b);
    // eq. (12): M = (x_CP − x_CG) i_B × F
    let arm = nom.aero.coeffs.x_cp - nom.mass.x_cg;
    assert!(rel(d.aero.moment_b.y, nom.aero.moment_b.y * (arm + 0.3) / arm) < 1e-12);
}

#[test]
fn dry_mass_offset_follows_through_eqs_25_to_30() {
    let (nom, _) = descending(Dispersions::NOMINAL);
    let dm = 55.0;
    let (d, _) = descending(Dispersions { dry_mass: dm, ..Dispersions::NOMINAL });
    let (m, x) = (nom.mass.mass, nom.mass.x_cg);
    assert_eq!(d.mass.mass, m + dm);
    let x_new = (m * x + dm * DRY_STAGE.h_cg) / (m + dm); // eq. (27)
    assert!((d.mass.x_cg - x_new).abs() < 1e-12);
    // Parallel-axis theorem about the new CG, plus the added mass's own inertia (scaled like the dry stage's).
    let j = nom.mass.j_lateral + m * (x - x_new).powi(2) + dm * (DRY_STAGE.h_cg - x_new).powi(2) + DRY_STAGE.j_lateral * dm / DRY_STAGE.mass;
    assert!(rel(d.mass.j_lateral, j) < 1e-12, "{} vs {j}", d.mass.j_lateral);
    assert!(rel(d.mass.j_axial, nom.mass.j_axial + DRY_STAGE.j_axial * dm / DRY_STAGE.mass) < 1e-12);
}

/// One 0.01 s step in vacuum (300 km), upright, from rest in the RP frame: velocity and propellant change.
fn vacuum_step(d: Dispersions, thrust: f64) -> (Vector3<f64>, f64, f64) {
    let cfg = config(AttitudeMode::Perfect, d, calm());
    let mut p = stage(&cfg, Vector3::new(0.0, 0.0, 300e3), Vector3::zeros(), 90.0, 2000.0);
    let aero = AeroData::shipped();
    let cmd = Commands { thrust, pitch: std::f64::consts::FRAC_PI_2, ..Default::default() };
    let v0 = eom::velocity(&p.x);
    p.step(&cfg, &aero, &cmd, 0.0, 0.01).unwrap();
    (eom::velocity(&p.x) - v0, 2000.0 - p.x[13], p.observe(&cfg, &aero, &cmd).thrust)
}

#[test]
fn thrust_factor_scales_the_thrust_acceleration_and_the_mass_flow() {
    let (free, _, _) = vacuum_step(Dispersions::NOMINAL, 0.0);
    let (nom, used_nom, t_nom) = vacuum_step(Dispersions::NOMINAL, 300e3);
    let (d, used, t) = vacuum_step(Dispersions { thrust: 1.02, ..Dispersions::NOMINAL }, 300e3);
    assert_eq!(t_nom, 300e3);
    assert!(rel(t, 1.02 * 300e3) < 1e-15);
    // Δv from thrust alone (gravity removed): ∝ T/m, m within 0.02 % over the step.
    assert!(rel((d - free).norm(), 1.02 * (nom - free).norm()) < 1e-4);
    // eq. (17) at the same Isp: 2 % more propellant flow, exactly (constant ṁ over the step).
    assert!(rel(used, 1.02 * used_nom) < 1e-9, "{used} {used_nom}");
}

#[test]
fn tvc_misalignment_tilts_the_thrust_by_its_angle() {
    let (free, _, _) = vacuum_step(Dispersions::NOMINAL, 0.0);
    let (nom, _, _) = vacuum_step(Dispersions::NOMINAL, 300e3);
    let (d, _, _) = vacuum_step(Dispersions { tvc: [0.01, 0.0], ..Dispersions::NOMINAL }, 300e3);
    let (a, b) = (nom - free, d - free);
    let angle = (a.dot(&b) / (a.norm() * b.norm())).clamp(-1.0, 1.0).acos();
    assert!((angle - 0.01).abs() < 1e-5, "thrust tilted {angle} rad");
    assert!(rel(b.norm(), a.norm()) < 1e-6, "magnitude unchanged");
    let (dz, _, _) = vacuum_step(Dispersions { tvc: [0.0, -0.02], ..Dispersions::NOMINAL }, 300e3);
    let c = dz - free;
    let angle = (a.dot(&c) / (a.norm() * c.norm())).clamp(-1.0, 1.0).acos();
    assert!((angle - 0.02).abs() < 1e-5, "thrust tilted {angle} rad");
    // the two axes tilt the thrust in perpendicular planes
    let (pb, pc) = (b - a * (b.dot(&a) / a.norm_squared()), c - a * (c.dot(&a) / a.norm_squared()));
    assert!(pb.dot(&pc).abs() < 1e-6 * pb.norm() * pc.norm());
}

#[test]
fn fin_factor_scales_the_fin_moment() {
    // Closed attitude, fins 1 and 2 held at 5°, 8 km up at 250 m/s: pitch acceleration from the fins.
    let pitch_accel = |k_fin: f64, fin: f64| {
        let cfg = config(AttitudeMode::Closed, Dispersions { fin: k_fin, ..Dispersions::NOMINAL }, calm());
        let mut p = stage(&cfg, Vector3::new(0.0, 0.0, 8000.0), Vector3::new(0.0, 0.0, -250.0), 90.0, 2000.0);
        let f = fin.to_radians();
        p.fins = [f, f, 0.0, 0.0];
        let cmd = Commands { fins: [f, f, 0.0, 0.0], ..Default::default() };
        let w0 = eom::rates(&p.x);
        p.step(&cfg, &AeroData::shipped(), &cmd, 0.0, 0.01).unwrap();
        (eom::rates(&p.x) - w0) / 0.01
    };
    let none = pitch_accel(1.0, 0.0);
    let nom = pitch_accel(1.0, 5.0) - none;
    let d = pitch_accel(1.15, 5.0) - none;
    assert!(nom.norm() > 1e-3, "{nom}");
    assert!(rel(d.norm(), 1.15 * nom.norm()) < 1e-3, "{} vs {}", d.norm(), nom.norm());
}

#[test]
fn wind_scale_and_direction_change_the_air_relative_velocity() {
    // At rest 12 km up, upright: the air flows at minus the wind, 30 m/s of the Kourou profile.
    let air = |w: WindField| {
        let cfg = config(AttitudeMode::Perfect, Dispersions::NOMINAL, w);
        let p = stage(&cfg, Vector3::new(0.0, 0.0, 12_000.0), Vector3::zeros(), 90.0, 2000.0);
        let cmd = Commands { pitch: std::f64::consts::FRAC_PI_2, ..Default::default() };
        p.observe(&cfg, &AeroData::shipped(), &cmd).aero.v_air_b
    };
    let k = || WindField::new(MeanWind::KourouDesign, Turbulence::None, 1);
    let native = air(k());
    assert_eq!(native, air(k().with_mean_scaled_towards(1.0, MEAN_WIND_HEADING_DEG)));
    // the pad rotates with the Earth: the stage at rest in it sees only the wind (to ~1e-6 m/s from frame rounding)
    assert!((native.norm() - 30.0).abs() < 1e-3, "{native}");
    let north = air(k().with_mean_scaled_towards(1.0, 0.0));
    assert!((north.norm() - 30.0).abs() < 1e-3);
    // upright: the body x axis is vertical, so the lateral flow turns by the 90° of heading
    let (a, b) = (Vector3::new(0.0, native.y, native.z), Vector3::new(0.0, north.y, north.z));
    assert!((a.dot(&b) / (a.norm() * b.norm())).abs() < 1e-4);
    assert!((air(k().with_mean_scaled_towards(0.5, 120.0)).norm() - 15.0).abs() < 1e-3);
}
