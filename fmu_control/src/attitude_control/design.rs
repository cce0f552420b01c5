//! The design figures of the attitude law: at scheduling points taken from the nominal RTLS
//! flight, the scheduled bandwidth and the loop's gain and phase margins, computed from the
//! linearised rigid body of one lateral axis.
//!
//! Loop broken at the plant input, in units of J_N (the law scales every gain by J_N):
//!   L(s) = C(s) A(s) e^{−s τ} / (s² − a_res)
//! - C(s) = ω² (1 + ω_i / s) + (2ζω + 1.5 h ω²) s: the PID of [`super::Controller`] in its linear
//!   range, the delay compensation adding 1.5 h ω² of rate gain;
//! - A(s) = ω_a² / (s² + 2 ζ_a ω_a s + ω_a²): the TVC actuator (spec/plant.md §4) where the TVC
//!   carries the moment, 1 where the fins or cold gas do (rate-limited servos, no linear lag);
//! - τ = 1.5 h: the master's Jacobi exchange (one step) and the zero-order hold (half a step);
//! - a_res: the aerodynamic stiffness per J_N about the trim ([`DesignPoint::aero_stiffness`];
//!   positive is unstable). The trim feed-forward does not cancel it: statically unstable in
//!   ascent (+2.4 s⁻² at max Q) and base first as well (+12.6 s⁻² at the DRL's 58 kPa, where
//!   the scheduled bandwidth rises to √(2 a)).

use super::{Measurements, Settings, aero_stiffness, schedule};
use nalgebra::Vector3;
use crate::allocation::{FlightCondition, authority};
use crate::onboard::{TVC_OMEGA_N, TVC_ZETA};
use std::f64::consts::PI;

/// A point of the flight at which the law is designed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignPoint {
    pub name: &'static str,
    pub flight: FlightCondition,
    pub j_lateral: f64,
    /// Centre of pressure from the stage base [m].
    pub x_cp: f64,
}

impl DesignPoint {
    /// The point as the controller measures it (level attitude; only the flight condition matters).
    pub fn measurements(&self) -> Measurements {
        Measurements { roll: 0.0, pitch: 0.0, yaw: 0.0, rates: Vector3::zeros(), flight: self.flight, j_lateral: self.j_lateral, x_cp: self.x_cp, attitude_age: 0.0 }
    }

    /// The aerodynamic stiffness per J_N [1/s²] here ([`aero_stiffness`]; positive: unstable).
    pub fn aero_stiffness(&self) -> f64 {
        aero_stiffness(&self.measurements())
    }
}

/// The scheduling points, read off the nominal RTLS and DRL in perfect attitude (`make run`'s
/// histories: thrust, Q, x_CG, x_CP, J_N, α at these times).
pub fn scheduling_points() -> Vec<DesignPoint> {
    let fc = |q: f64, thrust: f64, x_cg: f64, alpha_deg: f64| FlightCondition { q, thrust, x_cg, alpha: alpha_deg.to_radians(), beta: 0.0 };
    let p = |name, flight, j_lateral, x_cp| DesignPoint { name, flight, j_lateral, x_cp };
    vec![
        p("lift-off (t = 1 s)", fc(30.0, 2.19e6, 8.68, 0.0), 5.01e6, 20.3),
        p("ascent, max Q (t = 50 s)", fc(64.9e3, 2.43e6, 8.93, 0.1), 4.59e6, 20.24),
        p("ascent, end (t = 100 s)", fc(3.5e3, 1.40e6, 10.6, -4.2), 3.9e6, 18.74),
        p("flip 1 (t = 115 s)", fc(1145.0, 0.0, 4.50, 42.0), 7.85e4, 7.30),
        p("boostback (t = 125 s)", fc(478.0, 600e3, 4.49, 160.5), 7.63e4, 2.74),
        p("second flip (t = 200 s)", fc(35.0, 0.0, 4.45, 111.0), 5.02e4, 4.88),
        p("ballistic coast (t = 260 s)", fc(3.25e3, 0.0, 4.45, 179.8), 5.02e4, 0.33),
        p("recovery, idle (t = 300 s)", fc(10.7e3, 7e3, 4.46, 174.4), 4.99e4, 1.22),
        p("landing burn (t = 389 s)", fc(700.0, 150e3, 4.47, 179.5), 4.85e4, 0.31),
        p("DRL recovery, max Q (t = 292 s)", fc(58.1e3, 3.2e3, 4.50, -178.7), 7.85e4, 0.54),
        p("DRL landing burn (t = 370 s)", fc(9.8e3, 84.6e3, 4.47, 173.5), 7.07e4, 1.25),
    ]
}

/// Gain and phase margins of one loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margins {
    /// Scheduled bandwidth ω [rad/s].
    pub omega: f64,
    /// Gain crossover [rad/s].
    pub crossover: f64,
    /// Phase margin [deg].
    pub phase_margin_deg: f64,
    /// Gain margin [dB] at the first phase crossover above the gain crossover (∞: none).
    pub gain_margin_db: f64,
    /// Whether the TVC actuator's lag is in the loop.
    pub tvc_loop: bool,
}

/// |L(jw)| and its (continuous) phase [rad].
fn loop_response(w: f64, omega: f64, s: &Settings, h: f64, tvc: bool, a_res: f64) -> (f64, f64) {
    let kd = 2.0 * s.damping * omega + if s.delay_compensation { 1.5 * h * omega * omega } else { 0.0 };
    let (re, im) = (omega * omega, kd * w - omega * omega * s.integral_ratio * omega / w);
    let mut mag = re.hypot(im);
    let mut phase = im.atan2(re);
    if tvc {
        let (wa, za) = (TVC_OMEGA_N, TVC_ZETA);
        mag *= wa * wa / ((wa * wa - w * w).hypot(2.0 * za * wa * w));
        phase -= (2.0 * za * wa * w).atan2(wa * wa - w * w);
    }
    phase -= w * 1.5 * h;
    let p = -w * w - a_res;
    mag /= p.abs();
    phase += if p < 0.0 { -PI } else { 0.0 };
    (mag, phase)
}

/// The margins at a design point for communication step `h`, with the aerodynamic stiffness
/// `a_res` [1/s²] in the loop (the point's own: [`DesignPoint::aero_stiffness`]).
pub fn margins(p: &DesignPoint, s: &Settings, h: f64, a_res: f64) -> Margins {
    let g = schedule(s, &p.measurements());
    let a = authority(&p.flight);
    let tvc = a.tvc > a.fins;
    let n = 20_000;
    let ws: Vec<f64> = (0..=n).map(|i| 10f64.powf(-3.0 + 6.0 * i as f64 / n as f64)).collect();
    let resp: Vec<(f64, f64)> = ws.iter().map(|&w| loop_response(w, g.omega, s, h, tvc, a_res)).collect();
    // the highest gain crossover
    let mut crossover = f64::NAN;
    let mut pm = f64::NAN;
    for i in (1..ws.len()).rev() {
        if resp[i - 1].0 >= 1.0 && resp[i].0 < 1.0 {
            crossover = ws[i];
            pm = (resp[i].1 + PI).to_degrees();
            break;
        }
    }
    let mut gm = f64::INFINITY;
    for i in 1..ws.len() {
        if ws[i] > crossover && (resp[i - 1].1 + PI) > 0.0 && (resp[i].1 + PI) <= 0.0 {
            gm = -20.0 * resp[i].0.log10();
            break;
        }
    }
    Margins { omega: g.omega, crossover, phase_margin_deg: pm, gain_margin_db: gm, tvc_loop: tvc }
}

/// The design table's column headings.
const DESIGN_COLUMNS: [&str; 8] = ["point", "a_max [rad/s²]", "aero stiffness a [1/s²]", "ω [rad/s]", "loop", "crossover [rad/s]", "PM [°]", "GM [dB]"];

/// The design table's rows, one per scheduling point, formatted (the text and HTML tables).
fn design_rows(s: &Settings, h: f64) -> Vec<[String; 8]> {
    scheduling_points()
        .iter()
        .map(|p| {
            let m = margins(p, s, h, p.aero_stiffness());
            let g = schedule(s, &p.measurements());
            [
                p.name.to_string(),
                format!("{:.3}", g.a_max),
                format!("{:+.2}", p.aero_stiffness()),
                format!("{:.2}", m.omega),
                (if m.tvc_loop { "TVC" } else { "fins/cold gas" }).to_string(),
                format!("{:.2}", m.crossover),
                format!("{:.1}", m.phase_margin_deg),
                format!("{:.1}", m.gain_margin_db),
            ]
        })
        .collect()
}

/// The design table as text (`cargo run -p fmu_control --example control_design`).
pub fn design_table(s: &Settings, h: f64) -> String {
    let mut out = format!("communication step h = {h} s, delay 1.5 h; ζ = {}, ω_i = {} ω, e_lin = {:.1}°\n", s.damping, s.integral_ratio, s.linear_range.to_degrees());
    out.push_str(&format!("| {} |\n|{}\n", DESIGN_COLUMNS.join(" | "), "---|".repeat(DESIGN_COLUMNS.len())));
    for row in design_rows(s, h) {
        out.push_str(&format!("| {} |\n", row.join(" | ")));
    }
    out
}

/// The design table as HTML, for the FMU's documentation page.
pub fn design_table_html(s: &Settings, h: f64) -> String {
    let mut out = format!("<table border=\"1\" cellpadding=\"3\">\n<tr><th>{}</th></tr>\n", DESIGN_COLUMNS.join("</th><th>"));
    for row in design_rows(s, h) {
        out.push_str(&format!("<tr><td>{}</td></tr>\n", row.join("</td><td>")));
    }
    out.push_str("</table>");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The design requirement: at every scheduling point, with its aerodynamic stiffness in the
    /// loop, phase margin ≥ 35° and gain margin ≥ 6 dB at the 100 Hz communication step, and
    /// still stable with margin (20°, 3 dB) at 50 Hz.
    #[test]
    fn margins_at_every_scheduling_point() {
        let s = Settings::default();
        for p in scheduling_points() {
            let m = margins(&p, &s, 0.01, p.aero_stiffness());
            assert!(m.phase_margin_deg >= 35.0 && m.gain_margin_db >= 6.0, "{}: {m:?}", p.name);
            let slow = margins(&p, &s, 0.02, p.aero_stiffness());
            assert!(slow.phase_margin_deg > 20.0 && slow.gain_margin_db > 3.0, "{} at 50 Hz: {slow:?}", p.name);
        }
    }

    /// Robustness to the aerodynamic model: the stiffness 50 % above the onboard model's (the
    /// viscous cross-flow it leaves out, the cn dispersion of spec/plant.md §11) keeps 30° at
    /// every point.
    #[test]
    fn margins_hold_with_the_stiffness_half_again_as_large() {
        let s = Settings::default();
        for p in scheduling_points() {
            let m = margins(&p, &s, 0.01, 1.5 * p.aero_stiffness());
            assert!(m.phase_margin_deg > 30.0 && m.gain_margin_db > 4.0, "{}: {m:?}", p.name);
        }
    }

    /// The margin computation against a case solvable by hand: a pure double integrator under
    /// PD (no integral, no delay, no actuator), L = (ω² + 2ζω s)/s², crosses |L| = 1 at
    /// w_c² = 2ζ²ω² + ω² √(4ζ⁴ + 1) with phase −π + atan(2ζ w_c / ω).
    #[test]
    fn margins_of_a_pd_double_integrator() {
        let s = Settings { integral_ratio: 0.0, delay_compensation: false, ..Settings::default() };
        let p = DesignPoint { name: "t", flight: FlightCondition { q: 0.0, thrust: 0.0, x_cg: 4.5, alpha: 0.0, beta: 0.0 }, j_lateral: 1e9, x_cp: 4.5 };
        let m = margins(&p, &s, 0.0, 0.0);
        let (w, z) = (s.bandwidth_min, s.damping);
        let wc = (2.0 * z * z * w * w + w * w * (4.0 * z.powi(4) + 1.0).sqrt()).sqrt();
        assert!((m.crossover - wc).abs() < 2e-3 * wc, "{} vs {wc}", m.crossover);
        assert!((m.phase_margin_deg - (2.0 * z * wc / w).atan().to_degrees()).abs() < 0.1);
        assert!(m.gain_margin_db.is_infinite());
    }
}
