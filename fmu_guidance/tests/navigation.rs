//! The onboard navigation against a known trajectory: RlvPlant's own 6-DoF model (fmu_plant)
//! flies a powered descent and its sensors (fmu_plant::sensors, errors on at their class
//! figures) feed the navigation filter; the navigation error is judged against the truth and the
//! filter's own covariance (Bar-Shalom, Li, Kirubarajan, Estimation with Applications to
//! Tracking and Navigation, §5.4: the normalised estimation error squared).

use fmu_guidance::navigation::{Navigator, Readings, class_model};
use fmu_plant::aerodynamics::tables::AeroData;
use fmu_plant::environment::earth::c_bl;
use fmu_plant::environment::wind::{MeanWind, Turbulence, WindField};
use fmu_plant::random::Rng;
use fmu_plant::sensors::gnss::{GPS_SPS, GnssErrors, RTK_PAD_REFERENCE};
use fmu_plant::sensors::{SensorConfig, Sensors};
use fmu_plant::vehicle_model::{AttitudeMode, Commands, Initial, Plant, PlantConfig};
use nalgebra::{Matrix3, Vector3};

struct Run {
    /// (t, navigation error in RP [m], its 1σ trace, the position covariance's NEES)
    samples: Vec<(f64, Vector3<f64>, f64, f64)>,
    nav: Navigator,
}

/// Fly `seconds` from 8 km up, falling at 250 m/s, base first with 150 kN, sensors of `seed`, the
/// filter modelling the receiver class the sensors have.
fn fly(seed: u64, seconds: f64, sensors: SensorConfig, tamper: impl Fn(f64, &mut Readings)) -> Run {
    fly_modelling(seed, seconds, sensors, &sensors.gnss, tamper)
}

/// As `fly`, the filter modelling the receiver class `gnss_model`.
fn fly_modelling(seed: u64, seconds: f64, sensors: SensorConfig, gnss_model: &GnssErrors, tamper: impl Fn(f64, &mut Readings)) -> Run {
    let start_error = if sensors.errors { 1.0 } else { 0.0 };
    let cfg = PlantConfig::nominal_rtls(AttitudeMode::Perfect, 0.01, WindField::new(MeanWind::None, Turbulence::None, 1));
    let aero = AeroData::shipped();
    let (pitch, roll) = (80f64.to_radians(), 0.0);
    let init = Initial::State { r_rp: Vector3::new(2_000.0, 100.0, 8_000.0), v_rp: Vector3::new(-60.0, 0.0, -250.0), roll, pitch, yaw: 0.0, propellant: 4_000.0, separated: true };
    let mut plant = Plant::new(&cfg, init, 0.0).unwrap();
    let cmd = Commands { thrust: 150e3, roll, pitch, separation: true, ..Default::default() };
    let mut s = Sensors::new(&SensorConfig { seed, ..sensors });
    let o = plant.observe(&cfg, &aero, &cmd);
    // the hand-over: the truth perturbed by the start's own σ (5 m, 0.1 m/s, 1 mrad; exact with
    // error-free sensors)
    let mut rng = Rng::new(1000 + seed);
    let mut n3 = |s: f64| Vector3::new(rng.normal(), rng.normal(), rng.normal()) * (s * start_error);
    let c_lr = cfg.lp.c_pe * cfg.rp.c_pe.transpose();
    let c_rb = c_lr.transpose() * c_bl(roll, pitch, 0.0).transpose();
    let tilt = nalgebra::Rotation3::from_scaled_axis(n3(1e-3)).into_inner();
    let mut nav = Navigator::start(0.0, &(o.r_rp + n3(5.0)), &(o.v_rp + n3(0.1)), &(tilt * c_rb), cfg.rp.clone(), cfg.lp.clone(), cfg.ground_alt, class_model(gnss_model));
    s.sample(&o.sensor_truth(0.0, cfg.ground_alt));
    let mut samples = Vec::new();
    let h = 0.01;
    for k in 0..(seconds / h).round() as usize {
        let t = k as f64 * h;
        plant.step(&cfg, &aero, &cmd, t, h).unwrap();
        let o = plant.observe(&cfg, &aero, &cmd);
        let r = s.sample(&o.sensor_truth(t + h, cfg.ground_alt));
        let mut x = Readings { t: t + h, f_b: r.specific_force_b, w_b: r.rate_b, gnss: r.gnss.valid.then_some((r.gnss.epoch, r.gnss.r, r.gnss.v)), radar: r.radar.valid.then_some(r.radar.height) };
        tamper(t + h, &mut x);
        nav.step(&x);
        let sol = nav.solution();
        let e = sol.r_rp - o.r_rp;
        let p_rp = cfg.rp.c_pe * nav.filter.position_covariance() * cfg.rp.c_pe.transpose();
        let nees = (e.transpose() * p_rp.try_inverse().unwrap_or(Matrix3::identity()) * e)[(0, 0)];
        samples.push((t + h, e, sol.sigma.0, nees));
    }
    Run { samples, nav }
}

fn on() -> SensorConfig {
    SensorConfig { errors: true, ..SensorConfig::DEFAULT }
}

/// Over 20 draws the filter is consistent: the mean NEES of the position after 30 s lies within
/// the 95 % band of a χ²(60)/20 widened for the model's differences (the plant's turn-on biases are
/// constants, the filter models them as 600 s Markov processes): [1, 6] around 3; every error
/// within the GNSS class's metres.
#[test]
fn the_navigation_error_is_of_the_size_its_covariance_says() {
    let runs: Vec<Run> = (0..20).map(|seed| fly(seed, 30.0, on(), |_, _| {})).collect();
    let mean_nees = runs.iter().map(|r| r.samples.last().unwrap().3).sum::<f64>() / runs.len() as f64;
    eprintln!("mean NEES after 30 s over 20 draws: {mean_nees:.2}");
    assert!((1.0..6.0).contains(&mean_nees), "mean NEES {mean_nees}");
    for r in &runs {
        let (_, e, sigma, _) = r.samples.last().unwrap();
        assert!(e.norm() < 4.0 * sigma && e.norm() < 30.0, "error {e} σ {sigma}");
        assert!(r.nav.counts[0] > 250, "GNSS fixes used: {:?}", r.nav.counts);
    }
}

/// The receiver class the filter models is the one it must be told (`nav.gnss_class`): with a
/// GPS SPS receiver (metres, 60 s correlated) the filter modelling SPS is consistent (mean NEES
/// in the band of the RTK case above); the filter modelling the default RTK class against those
/// fixes trusts them a hundredfold too much, and its NEES is far outside.
#[test]
fn the_filter_is_consistent_with_the_receiver_class_it_models() {
    let sps = SensorConfig { gnss: GPS_SPS, ..on() };
    let mean_nees = |model: &GnssErrors| (0..20).map(|seed| fly_modelling(seed, 30.0, sps, model, |_, _| {}).samples.last().unwrap().3).sum::<f64>() / 20.0;
    let (right, wrong) = (mean_nees(&GPS_SPS), mean_nees(&RTK_PAD_REFERENCE));
    eprintln!("mean NEES after 30 s over 20 draws of a GPS SPS receiver: modelled as SPS {right:.2}, as RTK {wrong:.1}");
    assert!((1.0..6.0).contains(&right), "modelled as SPS: mean NEES {right}");
    assert!(wrong > 30.0, "modelled as RTK: mean NEES {wrong}");
}

/// Error-free sensors and an exact hand-over: the navigation follows the truth to the
/// integration's accuracy (the strapdown equations at 100 Hz against the plant's RK4).
#[test]
fn with_error_free_sensors_the_navigation_keeps_to_the_truth() {
    let r = fly(1, 30.0, SensorConfig::DEFAULT, |_, _| {});
    let worst = r.samples.iter().map(|s| s.1.norm()).fold(0.0, f64::max);
    assert!(worst < 0.05, "worst {worst} m");
}

/// A 10 s GNSS outage is bridged on the IMU: the error stays within its grown covariance and the
/// fixes are taken again after it; the log says so once each way.
#[test]
fn a_gnss_outage_is_bridged_on_the_imu() {
    let r = fly(3, 30.0, on(), |t, x| {
        if (10.0..20.0).contains(&t) {
            x.gnss = None;
        }
    });
    let at = |t: f64| r.samples.iter().find(|s| s.0 >= t - 1e-9).unwrap();
    let (_, e, sigma, _) = at(19.99);
    assert!(e.norm() < 4.0 * sigma && e.norm() < 30.0, "after the outage: {e} σ {sigma}");
    assert!(at(19.99).2 > at(9.99).2, "σ grows without fixes");
    let mut nav = r.nav;
    let events = nav.take_events();
    assert!(events.iter().any(|m| m.contains("no GNSS fix")) && events.iter().any(|m| m.contains("used again")), "{events:?}");
}

/// Bad readings are refused or bridged, never propagated: a NaN IMU sample, a NaN fix, a frozen
/// receiver and a wild fix 500 m off.
#[test]
fn bad_readings_are_refused_and_logged() {
    let r = fly(4, 20.0, on(), |t, x| {
        if (5.0..5.05).contains(&t) {
            x.f_b.x = f64::NAN;
        }
        if (8.0..8.5).contains(&t) {
            if let Some(g) = x.gnss.as_mut() {
                g.1.x = f64::NAN;
            }
        }
        if (11.0..13.0).contains(&t) {
            x.gnss = Some((11.0, Vector3::new(1.0, 2.0, 3.0), Vector3::zeros()));
        }
        if (15.0..15.5).contains(&t) {
            if let Some(g) = x.gnss.as_mut() {
                g.1.x += 500.0;
            }
        }
    });
    let (_, e, sigma, _) = r.samples.last().unwrap();
    assert!(e.iter().all(|v| v.is_finite()) && e.norm() < 4.0 * sigma && e.norm() < 30.0, "{e} {sigma}");
    let mut nav = r.nav;
    let events = nav.take_events().join("\n");
    for what in ["IMU reading not finite", "not finite", "beyond the gate"] {
        assert!(events.contains(what), "{what} not logged:\n{events}");
    }
}

/// An accelerometer fault (3 m/s² on body x for 5 s, the IMU still "valid") drives the solution
/// away until the gate refuses every fix; after ten refusals in a row the navigation takes the
/// receiver's fix again, and ends within its covariance.
#[test]
fn a_diverged_solution_is_reset_to_the_receiver() {
    let r = fly(5, 30.0, on(), |t, x| {
        if (5.0..10.0).contains(&t) {
            x.f_b.x += 3.0;
        }
    });
    let (_, e, sigma, _) = r.samples.last().unwrap();
    assert!(e.norm() < 4.0 * sigma && e.norm() < 30.0, "{e} {sigma}");
    let mut nav = r.nav;
    let events = nav.take_events().join("\n");
    assert!(events.contains("reset to the fix"), "{events}");
}
