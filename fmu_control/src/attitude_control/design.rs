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

use super::moment_observer::OBSERVER_TAU_S;
use super::{Measurements, Settings, aero_stiffness, body_aero_moment, observer_weight, schedule, stiffness_per_axis, undeflected_fins_moment};
use nalgebra::Vector3;
use crate::allocation::{FlightCondition, authority};
use crate::onboard::{TVC_OMEGA_N, TVC_ZETA, X_FIN, X_PIVOT, X_RCS};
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

/// The flown vehicle's side of the loop: the moment it realises per moment commanded over the
/// inertia ratio (`gain`), its aerodynamic stiffness per its own J_N [1/s²], and an actuator
/// transport delay [s] on top of the master's 1.5 h.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlownLoop {
    pub gain: f64,
    pub stiffness: f64,
    pub delay: f64,
}

/// |C P (jw)| and its phase [rad] with the flown vehicle `f`: the PID and the plant (the loop
/// without the moment observer).
fn loop_response_of(w: f64, omega: f64, s: &Settings, h: f64, tvc: bool, f: &FlownLoop) -> (f64, f64) {
    let a_res = f.stiffness;
    let kd = pid_rate_gain(omega, s, h);
    let (re, im) = (omega * omega, kd * w - omega * omega * s.integral_ratio * omega / w);
    let mut mag = re.hypot(im);
    let mut phase = im.atan2(re);
    if tvc {
        let (wa, za) = (TVC_OMEGA_N, TVC_ZETA);
        mag *= wa * wa / ((wa * wa - w * w).hypot(2.0 * za * wa * w));
        phase -= (2.0 * za * wa * w).atan2(wa * wa - w * w);
    }
    phase -= w * (1.5 * h + f.delay);
    let p = -w * w - a_res;
    mag *= f.gain;
    mag /= p.abs();
    phase += if p < 0.0 { -PI } else { 0.0 };
    (mag, phase)
}

/// The PID's rate gain in units of J_N: 2ζω, plus 1.5 h ω² from the delay compensation.
fn pid_rate_gain(omega: f64, s: &Settings, h: f64) -> f64 {
    2.0 * s.damping * omega + if s.delay_compensation { 1.5 * h * omega * omega } else { 0.0 }
}

/// The factor the moment observer ([`super::moment_observer`]) puts on the loop, L = C P F.
///
/// The law also subtracts d̂ = Q(s) [(s² − a_model) θ e^{−s h/2} − u e^{−2 s h}],
/// Q = k/(1 + τ_q s) (k the observer's weight, [`super::observer_weight`]; `a_model` the onboard
/// model's stiffness): the sample's rate difference is half a step old, and the moment it takes
/// as applied is the one commanded two steps back. With the plant θ = P u the return difference
/// at the plant input is (1 − Q e^{−2sh}) (1 + L) with
///   L = [C + Q (s² − a_model) e^{−sh/2}] P / (1 − Q e^{−2sh}),
/// so F = [1 + Q (s² − a_model) e^{−sh/2} / C] / (1 − Q e^{−2sh}); the margins of L are those of
/// a gain or phase change at the plant input (1 − Q e^{−2sh} vanishes only at s = 0, the
/// observer's integral action, a pole of F).
fn observer_factor(w: f64, omega: f64, s: &Settings, h: f64, a_model: f64, weight: f64) -> nalgebra::Complex<f64> {
    type C = nalgebra::Complex<f64>;
    let jw = C::new(0.0, w);
    let delay = |t: f64| C::from_polar(1.0, -w * t);
    let pid = C::new(omega * omega, pid_rate_gain(omega, s, h) * w - omega * omega * s.integral_ratio * omega / w);
    let q = C::new(weight, 0.0) / (jw * OBSERVER_TAU_S + 1.0);
    (C::new(1.0, 0.0) + q * (jw * jw - a_model) * delay(0.5 * h) / pid) / (C::new(1.0, 0.0) - q * delay(2.0 * h))
}

/// The margins at a design point for communication step `h`, with the aerodynamic stiffness
/// `a_res` [1/s²] in the loop (the point's own: [`DesignPoint::aero_stiffness`]).
pub fn margins(p: &DesignPoint, s: &Settings, h: f64, a_res: f64) -> Margins {
    margins_with(p, s, h, &FlownLoop { gain: 1.0, stiffness: a_res, delay: 0.0 }).margins
}

/// How the flown vehicle departs from the one the law is scheduled on, at a design point: factors
/// on J_N, on the body's normal force and on the fins' slope, offsets of x_CG and x_CP [m], and an
/// actuator transport delay [s]. The law is taken to know none of it (its gains, allocation and
/// trim on the nominal mass properties and the onboard aerodynamics), the harder case: RlvControl
/// as connected in the examples reads x_CG, J_N and x_CP from the plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Departure {
    pub inertia: f64,
    pub cn: f64,
    pub fin: f64,
    pub x_cg: f64,
    pub x_cp: f64,
    pub delay: f64,
}

impl Departure {
    pub const NONE: Departure = Departure { inertia: 1.0, cn: 1.0, fin: 1.0, x_cg: 0.0, x_cp: 0.0, delay: 0.0 };
}

/// The dispersions' 3σ at which the margins are required (issue #28 item 4): the inertia's 5 %,
/// the axial CG's 0.05 m, spec/plant.md §11's CN and fin slope 15 % and x_CP 0.3 m, each three
/// times; the actuator delay to ACTUATOR_DELAY_MAX_S.
pub const THREE_SIGMA: Departure = Departure { inertia: 0.15, cn: 0.45, fin: 0.45, x_cg: 0.15, x_cp: 0.9, delay: ACTUATOR_DELAY_MAX_S };
/// The largest actuator transport delay the margins are required with [s]: 20 ms (assumed: a
/// servo electronics' and valve's delay, twice the 10 ms the campaigns draw at most).
pub const ACTUATOR_DELAY_MAX_S: f64 = 0.02;

/// Every corner of the ±`spread` box (the delay at 0 and at its end): 2⁶ departures.
pub fn corners(spread: &Departure) -> Vec<Departure> {
    (0..64u32)
        .map(|k| {
            let sign = |bit: u32| if k & (1 << bit) != 0 { 1.0 } else { -1.0 };
            Departure {
                inertia: 1.0 + sign(0) * spread.inertia,
                cn: 1.0 + sign(1) * spread.cn,
                fin: 1.0 + sign(2) * spread.fin,
                x_cg: sign(3) * spread.x_cg,
                x_cp: sign(4) * spread.x_cp,
                delay: if k & (1 << 5) != 0 { spread.delay } else { 0.0 },
            }
        })
        .collect()
}

/// Each dispersion alone at ±`spread` (the others nominal), every one with the delay at its end:
/// 10 departures.
pub fn single_extremes(spread: &Departure) -> Vec<Departure> {
    let mut out = Vec::new();
    for sign in [-1.0, 1.0] {
        let base = Departure { delay: spread.delay, ..Departure::NONE };
        out.push(Departure { inertia: 1.0 + sign * spread.inertia, ..base });
        out.push(Departure { cn: 1.0 + sign * spread.cn, ..base });
        out.push(Departure { fin: 1.0 + sign * spread.fin, ..base });
        out.push(Departure { x_cg: sign * spread.x_cg, ..base });
        out.push(Departure { x_cp: sign * spread.x_cp, ..base });
    }
    out
}

/// The flown vehicle's side of the loop at `p` under `d`: the actuator that carries the moment
/// (the largest authority) realises (arm at the flown CG)/(arm at the nominal) of the moment
/// commanded, times the fin-slope factor for the fins, over the inertia factor; the stiffness is
/// the dispersed vehicle's, CN scaling the body's part and the fin slope the fins', about the
/// flown CG and CP, per the flown J_N.
pub fn flown_loop(p: &DesignPoint, d: &Departure) -> FlownLoop {
    let a = authority(&p.flight);
    let (x_cg, flown_cg) = (p.flight.x_cg, p.flight.x_cg + d.x_cg);
    let ratio = |x: f64| (x - flown_cg).abs() / (x - x_cg).abs().max(1e-9);
    let realised = if a.tvc > a.fins && a.tvc > a.rcs {
        ratio(X_PIVOT)
    } else if a.fins > a.rcs {
        d.fin * ratio(X_FIN)
    } else {
        ratio(X_RCS)
    };
    let m = Measurements { flight: FlightCondition { x_cg: flown_cg, ..p.flight }, x_cp: p.x_cp + d.x_cp, j_lateral: p.j_lateral * d.inertia, ..p.measurements() };
    let (body, fins) = (stiffness_per_axis(&m, body_aero_moment), stiffness_per_axis(&m, undeflected_fins_moment));
    let stiffness = (d.cn * body[0] + d.fin * fins[0]).max(d.cn * body[1] + d.fin * fins[1]);
    FlownLoop { gain: realised / d.inertia, stiffness, delay: d.delay }
}

/// The largest aerodynamic stiffness per realised control gain [1/s²] of a vehicle within the
/// ±`spread` box at the flight condition of `m`: the most unstable the flown loop can be, as the
/// loop sees it (the loop goes unstable where the law's ω² times the realised gain falls below
/// the stiffness). Over the 32 corners of the rigid-body and aerodynamic spread: the delay has no
/// stiffness, and [`corners`] k and k + 32 differ only in it.
pub fn dispersed_stiffness(m: &Measurements, spread: &Departure) -> f64 {
    let p = DesignPoint { name: "", flight: m.flight, j_lateral: m.j_lateral, x_cp: m.x_cp };
    corners(spread)[..32]
        .iter()
        .map(|d| {
            let f = flown_loop(&p, d);
            f.stiffness / f.gain.max(1e-9)
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Margins of one loop with the flown vehicle departing by `d`: as [`Margins`], with the lower
/// gain margin (the gain factor below 1, in dB, at which a loop around an unstable stiffness goes
/// unstable: ∞ where there is none) and the delay margin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustMargins {
    pub margins: Margins,
    pub gain_margin_low_db: f64,
    pub delay_margin_s: f64,
}

/// The margins at `p` for communication step `h` with the flown vehicle departing by `d`.
pub fn dispersed_margins(p: &DesignPoint, s: &Settings, h: f64, d: &Departure) -> RobustMargins {
    margins_with(p, s, h, &flown_loop(p, d))
}

/// The margins at `p` for communication step `h` with the flown vehicle's side of the loop `f`,
/// from |L| and ∠L on one logarithmic grid of 10⁻³–10³ rad/s: the highest gain crossover and its
/// phase margin, the first phase crossover above it (the upper gain margin) and the highest below
/// it where |L| > 1 (the lower), and the delay margin.
pub fn margins_with(p: &DesignPoint, s: &Settings, h: f64, f: &FlownLoop) -> RobustMargins {
    let g = schedule(s, &p.measurements());
    let a = authority(&p.flight);
    let tvc = a.tvc > a.fins;
    let n = 20_000;
    let ws: Vec<f64> = (0..=n).map(|i| 10f64.powf(-3.0 + 6.0 * i as f64 / n as f64)).collect();
    let mut resp: Vec<(f64, f64)> = ws.iter().map(|&w| loop_response_of(w, g.omega, s, h, tvc, f)).collect();
    if s.moment_observer {
        // F is continuous on the grid (its only pole is at s = 0): its phase unwrapped from the
        // lowest frequency up
        let (a_model, weight) = (p.aero_stiffness(), observer_weight(&p.flight));
        let mut last: Option<f64> = None;
        for (r, &w) in resp.iter_mut().zip(&ws) {
            let factor = observer_factor(w, g.omega, s, h, a_model, weight);
            let mut phase = factor.arg();
            if let Some(l) = last {
                phase += 2.0 * PI * ((l - phase) / (2.0 * PI)).round();
            }
            last = Some(phase);
            *r = (r.0 * factor.norm(), r.1 + phase);
        }
    }
    let below = |i: usize| resp[i].1 + PI < 0.0;
    let (mut crossover, mut pm) = (f64::NAN, f64::NAN);
    let mut top = ws.len();
    for i in (1..ws.len()).rev() {
        if resp[i - 1].0 >= 1.0 && resp[i].0 < 1.0 {
            (crossover, pm, top) = (ws[i], (resp[i].1 + PI).to_degrees(), i);
            break;
        }
    }
    let gm = (1..ws.len()).find(|&i| ws[i] > crossover && !below(i - 1) && below(i)).map_or(f64::INFINITY, |i| -20.0 * resp[i].0.log10());
    let low = (1..top).rev().find(|&i| below(i - 1) != below(i) && resp[i - 1].0 > 1.0).map_or(f64::INFINITY, |i| 20.0 * resp[i - 1].0.log10());
    let margins = Margins { omega: g.omega, crossover, phase_margin_deg: pm, gain_margin_db: gm, tvc_loop: tvc };
    RobustMargins { margins, gain_margin_low_db: low, delay_margin_s: pm.to_radians() / crossover }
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

/// The dispersed margins table's column headings.
const DISPERSED_COLUMNS: [&str; 8] = ["point", "nominal PM [°] / GM [dB]", "worst PM [°]", "at", "worst GM up [dB]", "worst GM down [dB]", "worst delay margin [ms]", "meets 30° / 6 dB"];

/// A departure, briefly: "J +15 %, CN −45 %, fin +45 %, x_CG −0.15 m, x_CP +0.9 m, delay 20 ms",
/// its nominal parts left out.
fn departure_name(d: &Departure) -> String {
    let mut parts = Vec::new();
    let pct = |x: f64| format!("{:+.0} %", (x - 1.0) * 100.0);
    if d.inertia != 1.0 {
        parts.push(format!("J {}", pct(d.inertia)));
    }
    if d.cn != 1.0 {
        parts.push(format!("CN {}", pct(d.cn)));
    }
    if d.fin != 1.0 {
        parts.push(format!("fin {}", pct(d.fin)));
    }
    if d.x_cg != 0.0 {
        parts.push(format!("x_CG {:+.2} m", d.x_cg));
    }
    if d.x_cp != 0.0 {
        parts.push(format!("x_CP {:+.1} m", d.x_cp));
    }
    if d.delay != 0.0 {
        parts.push(format!("delay {:.0} ms", d.delay * 1e3));
    }
    if parts.is_empty() { "nominal".into() } else { parts.join(", ") }
}

/// The floor the margins are required to keep (issue #28 item 4): phase ≥ 30°, gain ≥ 6 dB
/// either way.
pub const PHASE_MARGIN_FLOOR_DEG: f64 = 30.0;
pub const GAIN_MARGIN_FLOOR_DB: f64 = 6.0;

/// The worst margins at `p` over `departures`: (least phase margin and its departure, least
/// upper gain margin, least lower gain margin, least delay margin).
pub fn worst_margins_over(p: &DesignPoint, s: &Settings, h: f64, departures: &[Departure]) -> (f64, Departure, f64, f64, f64) {
    let mut w = (f64::INFINITY, Departure::NONE, f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let low = |x: f64| if x.is_nan() { f64::NEG_INFINITY } else { x };
    for d in departures {
        let m = dispersed_margins(p, s, h, d);
        if low(m.margins.phase_margin_deg) < w.0 {
            (w.0, w.1) = (low(m.margins.phase_margin_deg), *d);
        }
        w.2 = w.2.min(low(m.margins.gain_margin_db));
        w.3 = w.3.min(low(m.gain_margin_low_db));
        w.4 = w.4.min(low(m.delay_margin_s));
    }
    w
}

/// The dispersed margins' rows: per scheduling point the nominal margins and the worst over
/// `departures`.
fn dispersed_rows(s: &Settings, h: f64, departures: &[Departure]) -> Vec<[String; 8]> {
    scheduling_points()
        .iter()
        .map(|p| {
            let nominal = margins(p, s, h, p.aero_stiffness());
            let (pm, at, up, down, delay) = worst_margins_over(p, s, h, departures);
            let meets = pm >= PHASE_MARGIN_FLOOR_DEG && up >= GAIN_MARGIN_FLOOR_DB && down >= GAIN_MARGIN_FLOOR_DB;
            [
                p.name.to_string(),
                format!("{:.1} / {:.1}", nominal.phase_margin_deg, nominal.gain_margin_db),
                format!("{:.1}", pm),
                departure_name(&at),
                format!("{:.1}", up),
                format!("{:.1}", down),
                if delay.is_finite() { format!("{:.0}", delay * 1e3) } else { "–".into() },
                (if meets { "yes" } else { "no" }).to_string(),
            ]
        })
        .collect()
}

/// The two dispersed cases the tables show: each dispersion alone at ±3σ with the delay at its
/// end, and every corner of ±3σ together.
fn dispersed_cases() -> [(String, Vec<Departure>); 2] {
    let t = THREE_SIGMA;
    let what = format!("J ±{:.0} %, CN ±{:.0} %, fin slope ±{:.0} %, x_CG ±{} m, x_CP ±{} m", t.inertia * 100.0, t.cn * 100.0, t.fin * 100.0, t.x_cg, t.x_cp);
    [
        (format!("each dispersion alone at ±3σ ({what}), with an actuator delay of {:.0} ms", t.delay * 1e3), single_extremes(&t)),
        (format!("all 64 corners of ±3σ together ({what}; delay 0 or {:.0} ms)", t.delay * 1e3), corners(&t)),
    ]
}

/// The margins at the dispersed extremes as text (`cargo run --release -p fmu_control --example
/// control_design`).
pub fn dispersed_table(s: &Settings, h: f64) -> String {
    let mut out = String::new();
    for (what, departures) in dispersed_cases() {
        out.push_str(&format!("margins with {what}; h = {h} s\n"));
        out.push_str(&format!("| {} |\n|{}\n", DISPERSED_COLUMNS.join(" | "), "---|".repeat(DISPERSED_COLUMNS.len())));
        for row in dispersed_rows(s, h, &departures) {
            out.push_str(&format!("| {} |\n", row.join(" | ")));
        }
        out.push('\n');
    }
    out
}

/// The margins at the dispersed extremes as HTML, for the FMU's documentation page.
pub fn dispersed_table_html(s: &Settings, h: f64) -> String {
    let mut out = String::new();
    for (what, departures) in dispersed_cases() {
        out.push_str(&format!("<p>Margins with {what}, h = {h} s:</p>\n<table border=\"1\" cellpadding=\"3\">\n<tr><th>{}</th></tr>\n", DISPERSED_COLUMNS.join("</th><th>")));
        for row in dispersed_rows(s, h, &departures) {
            out.push_str(&format!("<tr><td>{}</td></tr>\n", row.join("</td><td>")));
        }
        out.push_str("</table>\n");
    }
    out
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

    /// The lower gain margin against Routh's criterion: the PID (no delay, no actuator lag) on
    /// θ̈ = a θ + k u has the characteristic polynomial s³ + k K_d s² + (k K_p − a) s + k K_i,
    /// stable iff k > (a + K_i/K_d)/K_p (K_p = ω², K_i = ω² ω_i, K_d = 2ζω); so the gain may fall
    /// by 20 log10(K_p / (a + K_i/K_d)) dB. And a gain factor g in the loop moves the crossover as
    /// the loop's |L| = 1 says: the phase margin of the loop with g is the nominal loop's at
    /// stiffness a evaluated with its gain g.
    #[test]
    fn the_lower_gain_margin_is_rouths_bound() {
        // the PID's own loop (the observer's is checked against a simulation below)
        let s = Settings { delay_compensation: false, moment_observer: false, ..Settings::default() };
        let p = DesignPoint { name: "t", flight: FlightCondition { q: 0.0, thrust: 0.0, x_cg: 4.5, alpha: 0.0, beta: 0.0 }, j_lateral: 1e9, x_cp: 4.5 };
        let w = schedule(&s, &p.measurements()).omega;
        let (kp, ki, kd) = (w * w, w * w * s.integral_ratio * w, 2.0 * s.damping * w);
        for a in [0.2 * w * w, 0.5 * w * w] {
            let m = margins_with(&p, &s, 0.0, &FlownLoop { gain: 1.0, stiffness: a, delay: 0.0 });
            let want = 20.0 * (kp / (a + ki / kd)).log10();
            assert!((m.gain_margin_low_db - want).abs() < 0.02, "a = {a}: {} dB against {want} dB", m.gain_margin_low_db);
        }
        // a stable, stiff plant has no lower bound on the gain
        let stiff = margins_with(&p, &s, 0.0, &FlownLoop { gain: 1.0, stiffness: -0.5 * w * w, delay: 0.0 });
        assert!(stiff.gain_margin_low_db.is_infinite());
        // the delay margin is the phase margin over the crossover
        let d = margins_with(&p, &s, 0.01, &FlownLoop { gain: 1.0, stiffness: 0.0, delay: 0.0 });
        assert!((d.delay_margin_s - d.margins.phase_margin_deg.to_radians() / d.margins.crossover).abs() < 1e-12);
    }

    /// Issue #28 item 4, the margins table's worst case against the stated floor: with each
    /// dispersion alone at ±3σ and the 20 ms actuator delay, phase ≥ 30° and gain ≥ 6 dB either
    /// way at every scheduling point but the DRL's max Q. There the fins carry the moment against a
    /// base-first stiffness that is mostly the fins' own, so their slope scales the loop's gain and
    /// its stiffness together: no bandwidth of the law reaches the floor (swept here from 1 to
    /// 12 rad/s, the lower gain margin never above 3.5 dB with 30° of phase), a limit of the
    /// vehicle's fins and not of the schedule (RlvControl's page).
    #[test]
    fn the_margins_meet_the_floor_at_the_dispersed_extremes() {
        let s = Settings::default();
        let singles = single_extremes(&THREE_SIGMA);
        for p in scheduling_points() {
            let (pm, at, up, down, _) = worst_margins_over(&p, &s, 0.01, &singles);
            let meets = pm >= PHASE_MARGIN_FLOOR_DEG && up >= GAIN_MARGIN_FLOOR_DB && down >= GAIN_MARGIN_FLOOR_DB;
            if p.name.starts_with("DRL recovery, max Q") {
                assert!(!meets, "{}: the floor is met (PM {pm:.1}°, GM {up:.1} / {down:.1} dB): the test's exception is out of date", p.name);
                for i in 0..=44 {
                    let w = 1.0 + 0.25 * i as f64;
                    let forced = Settings { bandwidth_min: w, bandwidth_max: w.max(s.bandwidth_max), ..s };
                    let (pm, _, up, down, _) = worst_margins_over(&p, &forced, 0.01, &singles);
                    assert!(!(pm >= PHASE_MARGIN_FLOOR_DEG && up >= GAIN_MARGIN_FLOOR_DB && down >= GAIN_MARGIN_FLOOR_DB), "{}: ω = {w} rad/s meets the floor (PM {pm:.1}°, GM {up:.1} / {down:.1} dB)", p.name);
                }
            } else {
                assert!(meets, "{}: PM {pm:.1}° (at {}), GM up {up:.1} dB, down {down:.1} dB", p.name, departure_name(&at));
            }
        }
    }

    /// Where the TVC carries the moment the bandwidth's floor is Routh's for a lower gain margin
    /// of 6 dB over the most unstable vehicle within 3σ: the PID alone (no delay, no actuator
    /// lag, no observer) at that floor loses stability at half its gain on that vehicle.
    #[test]
    fn the_tvc_floor_gives_the_lower_gain_margin_over_the_dispersed_stiffness() {
        let s = Settings { delay_compensation: false, moment_observer: false, bandwidth_max: 20.0, ..Settings::default() };
        let points = scheduling_points();
        let p = points.iter().find(|p| p.name.starts_with("ascent, max Q")).unwrap();
        let a = dispersed_stiffness(&p.measurements(), &THREE_SIGMA);
        assert!(a > 1.5 * p.aero_stiffness(), "dispersed {a} against nominal {}", p.aero_stiffness());
        let w = schedule(&s, &p.measurements()).omega;
        assert!((w - super::super::tvc_stiffness_floor(&s, &p.measurements())).abs() < 1e-12);
        let (kp, ki, kd) = (w * w, w * w * s.integral_ratio * w, 2.0 * s.damping * w);
        let routh = 20.0 * (kp / (a + ki / kd)).log10();
        assert!((routh - GAIN_MARGIN_FLOOR_DB).abs() < 1e-9, "Routh's margin {routh} dB");
        // the same vehicle through the frequency response (the TVC's lag takes a little)
        let m = margins_with(p, &Settings { bandwidth_min: w, ..s }, 0.0, &FlownLoop { gain: 1.0, stiffness: a, delay: 0.0 });
        assert!((m.gain_margin_low_db - GAIN_MARGIN_FLOOR_DB).abs() < 0.3, "{} dB", m.gain_margin_low_db);
    }

    /// A departure moves the loop as its physics says: J +15 % alone divides the realised
    /// acceleration (gain 1/1.15) and the stiffness per J_N; the fins' slope −45 % alone, at a
    /// point the fins carry, takes 45 % of the realised moment; the nominal departure is the
    /// nominal loop.
    #[test]
    fn a_departure_scales_the_flown_loop() {
        let points = scheduling_points();
        let drl = points.iter().find(|p| p.name.starts_with("DRL recovery")).unwrap();
        let nominal = flown_loop(drl, &Departure::NONE);
        assert!((nominal.gain - 1.0).abs() < 1e-12 && (nominal.stiffness - drl.aero_stiffness()).abs() < 1e-9 * drl.aero_stiffness().abs());
        let heavy = flown_loop(drl, &Departure { inertia: 1.15, ..Departure::NONE });
        assert!((heavy.gain - 1.0 / 1.15).abs() < 1e-12 && (heavy.stiffness - nominal.stiffness / 1.15).abs() < 1e-9 * nominal.stiffness.abs());
        let weak = flown_loop(drl, &Departure { fin: 0.55, ..Departure::NONE });
        assert!((weak.gain - 0.55).abs() < 1e-12, "{weak:?}");
        let (m, n) = (dispersed_margins(drl, &Settings::default(), 0.01, &Departure::NONE).margins, margins(drl, &Settings::default(), 0.01, drl.aero_stiffness()));
        assert!((m.phase_margin_deg - n.phase_margin_deg).abs() < 1e-6 && (m.gain_margin_db - n.gain_margin_db).abs() < 1e-6, "{m:?} {n:?}");
        assert_eq!(corners(&THREE_SIGMA).len(), 64);
    }

    /// The margin computation against a case solvable by hand: a pure double integrator under
    /// PD (no integral, no delay, no actuator), L = (ω² + 2ζω s)/s², crosses |L| = 1 at
    /// w_c² = 2ζ²ω² + ω² √(4ζ⁴ + 1) with phase −π + atan(2ζ w_c / ω).
    #[test]
    fn margins_of_a_pd_double_integrator() {
        let s = Settings { integral_ratio: 0.0, delay_compensation: false, moment_observer: false, ..Settings::default() };
        let p = DesignPoint { name: "t", flight: FlightCondition { q: 0.0, thrust: 0.0, x_cg: 4.5, alpha: 0.0, beta: 0.0 }, j_lateral: 1e9, x_cp: 4.5 };
        let m = margins(&p, &s, 0.0, 0.0);
        let (w, z) = (s.bandwidth_min, s.damping);
        let wc = (2.0 * z * z * w * w + w * w * (4.0 * z.powi(4) + 1.0).sqrt()).sqrt();
        assert!((m.crossover - wc).abs() < 2e-3 * wc, "{} vs {wc}", m.crossover);
        assert!((m.phase_margin_deg - (2.0 * z * wc / w).atan().to_degrees()).abs() < 0.1);
        assert!(m.gain_margin_db.is_infinite());
    }
}
