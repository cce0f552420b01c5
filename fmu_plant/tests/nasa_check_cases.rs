//! NASA TM-2015-218675 (NESC 6-DoF check cases) on the plant's own dynamics and environment:
//! the same RK4 equations of motion, WGS84 frames, J2 gravity, US76 atmosphere and wind models as
//! RlvPlant, flown with the check-case vehicles (sphere, brick) instead of the RLV. Reference
//! values: the multi-simulation consensus at t = 30 s (spec/plant.md §10).

use fmu_plant::environment::atmosphere::us76;
use fmu_plant::environment::earth::{Geodetic, OMEGA_EARTH, c_ei, ecef_to_geodetic, geodetic_to_ecef};
use fmu_plant::environment::gravity::zonal_j2_j4;
use fmu_plant::environment::wind::{MeanWind, mean_wind};
use fmu_plant::equations_of_motion::{self as eom, State};
use nalgebra::{Matrix3, Vector3};

const FT: f64 = 0.3048;
/// NESC constants: GM = 1.407644311e16 ft³/s², J2 = 1.08262982e-3, WGS84 a.
const MU: f64 = 1.407_644_311e16 * FT * FT * FT;
const J2: f64 = 1.082_629_82e-3;
const A: f64 = 6_378_137.0;
/// Sphere: 1 slug, S = 0.1963495 ft², (I = 3.6 slug ft², irrelevant for a point mass).
const SPHERE_MASS: f64 = 14.593_902_94;
const SPHERE_AREA: f64 = 0.196_349_5 * FT * FT;

fn omega() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, OMEGA_EARTH)
}

/// North-east-down axes at a geodetic point, as rows in ECEF.
fn ned(g: &Geodetic) -> Matrix3<f64> {
    let (sl, cl) = g.lat.sin_cos();
    let (so, co) = g.lon.sin_cos();
    Matrix3::from_rows(&[
        Vector3::new(-sl * co, -sl * so, cl).transpose(),
        Vector3::new(-so, co, 0.0).transpose(),
        Vector3::new(-cl * co, -cl * so, -sl).transpose(),
    ])
}

struct Result30 {
    alt: f64,
    v_ned: Vector3<f64>,
    lat_deg: f64,
    lon_deg: f64,
    mach: f64,
}

/// Fly a point-mass sphere for 30 s from (0°, 0°, h0) with an Earth-relative NED velocity.
fn sphere(h0: f64, v0_ned: Vector3<f64>, cd: f64, wind: impl Fn(f64) -> (f64, f64)) -> Result30 {
    let g0 = Geodetic { lat: 0.0, lon: 0.0, alt: h0 };
    let r0 = geodetic_to_ecef(g0);
    let mut x: State = [0.0; 14];
    eom::set_position(&mut x, &r0);
    eom::set_velocity(&mut x, &(ned(&g0).transpose() * v0_ned + omega().cross(&r0)));
    x[6] = 1.0;
    let mut f = |t: f64, s: &State| {
        let r = eom::position(s);
        let cei = c_ei(t);
        let r_e = cei * r;
        let geo = ecef_to_geodetic(&r_e);
        let air = us76(geo.alt);
        let (wn, we) = wind(geo.alt);
        let w_e = ned(&geo).transpose() * Vector3::new(wn, we, 0.0);
        let v_air = eom::velocity(s) - omega().cross(&r) - cei.transpose() * w_e;
        let drag = -0.5 * air.density * v_air.norm() * v_air * cd * SPHERE_AREA / SPHERE_MASS;
        let g = cei.transpose() * zonal_j2_j4(&r_e, MU, A, [J2, 0.0, 0.0]);
        eom::derivative(s, &(drag + g), &Vector3::zeros(), 0.0, false)
    };
    let dt = 0.005;
    for k in 0..6000 {
        x = eom::rk4_step(&mut f, k as f64 * dt, &x, dt);
    }
    let t = 30.0;
    let cei = c_ei(t);
    let r_e = cei * eom::position(&x);
    let geo = ecef_to_geodetic(&r_e);
    let v_rel = cei * (eom::velocity(&x) - omega().cross(&eom::position(&x)));
    let (wn, we) = wind(geo.alt);
    let v_air = v_rel - ned(&geo).transpose() * Vector3::new(wn, we, 0.0);
    Result30 { alt: geo.alt, v_ned: ned(&geo) * v_rel, lat_deg: geo.lat.to_degrees(), lon_deg: geo.lon.to_degrees(), mach: v_air.norm() / us76(geo.alt).speed_of_sound }
}

fn close(what: &str, got: f64, want: f64, tol: f64) {
    eprintln!("{what:8} {got:>14.6} reference {want:>12.6}  diff {:+.2e} (tol {tol:.1e})", got - want);
    assert!((got - want).abs() <= tol, "{what}: {got} vs {want} (±{tol})");
}

#[test]
fn case_01_dragless_sphere() {
    let r = sphere(30_000.0 * FT, Vector3::zeros(), 0.0, |_| (0.0, 0.0));
    close("h", r.alt, 4754.5460, 0.0006);
    close("v_N", r.v_ned.x, 0.0, 1e-4);
    close("v_E", r.v_ned.y, 0.64039, 2e-5);
    close("v_D", r.v_ned.z, 292.6973, 2e-4);
    close("lon", r.lon_deg, 5.7455e-5, 2e-9);
}

#[test]
fn case_06_sphere_with_drag() {
    let r = sphere(30_000.0 * FT, Vector3::zeros(), 0.1, |_| (0.0, 0.0));
    close("h", r.alt, 4963.50, 0.003);
    close("v_E", r.v_ned.y, 0.56172, 2e-5);
    close("v_D", r.v_ned.z, 263.3505, 5e-4);
    close("Mach", r.mach, 0.821192, 5e-6);
}

#[test]
fn case_07_steady_wind() {
    let r = sphere(30_000.0 * FT, Vector3::zeros(), 0.1, |_| (0.0, 20.0 * FT));
    close("h", r.alt, 4963.717, 0.003);
    close("v_E", r.v_ned.y, 1.43511, 2e-5);
    close("v_D", r.v_ned.z, 263.3371, 5e-4);
}

#[test]
fn case_08_wind_shear() {
    let r = sphere(30_000.0 * FT, Vector3::zeros(), 0.1, |h| mean_wind(MeanWind::CheckCase8Shear, h));
    close("h", r.alt, 4965.496, 0.003);
    close("v_E", r.v_ned.y, 2.66121, 2e-5);
    close("v_D", r.v_ned.z, 263.2540, 5e-4);
}

/// The cannonballs: simulations 4 and 5 agree with each other (the published consensus); 1–3 sit
/// 0.5–1.3 m lower in altitude. We are held to the consensus of 4 and 5 at its printed digits.
#[test]
fn case_09_eastward_cannonball() {
    let r = sphere(0.0, Vector3::new(0.0, 1000.0 * FT, -1000.0 * FT), 0.1, |_| (0.0, 0.0));
    close("h", r.alt, 3097.07, 0.01);
    close("v_E", r.v_ned.y, 186.155, 0.001);
    close("v_D", r.v_ned.z, 55.397, 0.001);
    close("lon", r.lon_deg, 0.0616478, 2e-6);
}

#[test]
fn case_10_northward_cannonball() {
    let r = sphere(0.0, Vector3::new(1000.0 * FT, 0.0, -1000.0 * FT), 0.1, |_| (0.0, 0.0));
    close("h", r.alt, 3082.99, 0.005);
    close("v_N", r.v_ned.x, 186.396, 0.001);
    close("v_E", r.v_ned.y, -0.3242, 0.0001);
    close("v_D", r.v_ned.z, 56.219, 0.001);
    close("lat", r.lat_deg, 0.0621356, 2e-6);
}

/// Brick: I = diag(0.002568217, 0.008421012, 0.009754656) kg m², ω(0) = (10, 20, 30) °/s.
fn brick(damping: bool, t_end: f64) -> Vector3<f64> {
    let j = Vector3::new(0.002_568_217, 0.008_421_012, 0.009_754_656);
    let (s, b, c) = (2.0 / 9.0 * FT * FT, 1.0 / 3.0 * FT, 2.0 / 3.0 * FT);
    let g0 = Geodetic { lat: 0.0, lon: 0.0, alt: 30_000.0 * FT };
    let r0 = geodetic_to_ecef(g0);
    let mut x: State = [0.0; 14];
    eom::set_position(&mut x, &r0);
    eom::set_velocity(&mut x, &omega().cross(&r0));
    x[6] = 1.0;
    eom::set_rates(&mut x, &Vector3::new(10.0, 20.0, 30.0).map(f64::to_radians));
    let mut f = |t: f64, st: &State| {
        let r = eom::position(st);
        let cei = c_ei(t);
        let r_e = cei * r;
        let g = cei.transpose() * zonal_j2_j4(&r_e, MU, A, [J2, 0.0, 0.0]);
        let w = eom::rates(st);
        let moment = if damping {
            // Clp = Cmq = Cnr = −1 on rates normalised by b/2V and c̄/2V; CD = 0.
            let air = us76(ecef_to_geodetic(&r_e).alt);
            let v = (eom::velocity(st) - omega().cross(&r)).norm().max(1e-3);
            let qbar = 0.5 * air.density * v * v;
            Vector3::new(-qbar * s * b * w.x * b / (2.0 * v), -qbar * s * c * w.y * c / (2.0 * v), -qbar * s * b * w.z * b / (2.0 * v))
        } else {
            Vector3::zeros()
        };
        eom::derivative(st, &g, &eom::euler_equations(&j, &moment, &w), 0.0, true)
    };
    let dt = 0.001;
    let n = (t_end / dt).round() as usize;
    for k in 0..n {
        x = eom::rk4_step(&mut f, k as f64 * dt, &x, dt);
    }
    eom::rates(&x).map(f64::to_degrees)
}

#[test]
fn case_02_tumbling_brick_without_damping() {
    let w = brick(false, 30.0);
    close("p", w.x, 12.618, 0.003);
    close("q", w.y, -17.397, 0.003);
    close("r", w.z, 31.120, 0.003);
}

#[test]
fn case_03_brick_with_aerodynamic_damping() {
    let w = brick(true, 10.0);
    close("p(10)", w.x, -0.12, 0.02);
    close("q(10)", w.y, -0.045, 0.02);
    close("r(10)", w.z, 8.42, 0.02);
    let w30 = brick(true, 30.0);
    assert!(w30.norm() < 0.05, "rates at 30 s: {w30}");
}
