//! Controllability of the descending stage, base first (issue #28 item 3): the incidence at which
//! the fins and the cold gas can still trim the aerodynamic moment, from the plant's own
//! aerodynamics (spec/plant.md §5's tables, eq. 12) and actuators (eqs. 18–24), nominal and at
//! adverse dispersion corners. RlvPlant's documentation page carries the table
//! ([`trim_table_html`]); `cargo run --release -p fmu_plant --example base_first_trim` prints it.
//!
//! Base first the stage's net moment is the small difference of two large ones: the body's
//! (unstable: its CP 0.3–3 m above the leading base, the CG at 4.5–4.6 m) less the undeflected fins'
//! at the trailing top. Both scale with the dynamic pressure, as does the fins' authority, so
//! above a few kPa (where the cold gas's 2.6 kN m no longer counts) the incidence held depends on
//! the Mach number and the dispersions, hardly on Q. The nominal stage holds more than 30° with
//! half its fins; the dispersions of spec/plant.md §11 (C_N 15 %, fin slope 15 %, x_CP 0.3 m, 1σ) all
//! move the difference the same way at an adverse corner and shrink it to a few degrees.

use crate::aerodynamics::coefficients::Configuration;
use crate::aerodynamics::tables::AeroData;
use crate::aerodynamics::aero_state;
use crate::dispersions::Dispersions;
use crate::propulsion::{fins_wrench, rcs_wrench};
use crate::vehicle::{FIN_C_MAX, FIN_MAX};
use nalgebra::Vector3;
use std::f64::consts::PI;

/// The speed of sound the table's flight conditions are set with [m/s]: only the Mach number and
/// Q enter the coefficients and the moments, so its value is immaterial (300 m/s, about 10 km).
const SOUND_SPEED_M_S: f64 = 300.0;

/// The largest incidence the table searches [rad] (40°, beyond the recovery burn's steering).
pub const INCIDENCE_SCAN_MAX: f64 = 40.0 * PI / 180.0;

/// The incidence step of the search [rad] (0.1°).
const INCIDENCE_STEP: f64 = 0.1 * PI / 180.0;

/// A flight condition base first, in the pitch plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Condition {
    pub mach: f64,
    /// Dynamic pressure Q [Pa].
    pub q: f64,
    /// CG height from the base [m].
    pub x_cg: f64,
}

/// The pitch moment about the CG [N m] with the actuators neutral at incidence `i` [rad] from
/// base first: the body's (eq. 12, the dispersed coefficients) plus the undeflected fins' (eqs.
/// 18–22 at the dispersed slope). Positive: it raises the incidence.
pub fn net_moment(d: &AeroData, disp: &Dispersions, c: &Condition, i: f64) -> f64 {
    let speed = c.mach * SOUND_SPEED_M_S;
    let rho = 2.0 * c.q / (speed * speed);
    // the air-relative velocity base first at incidence i in the pitch plane (α = π − i)
    let alpha = PI - i;
    let s = aero_state(d, Configuration::Stage, Vector3::new(alpha.cos(), 0.0, alpha.sin()) * speed, rho, SOUND_SPEED_M_S, c.x_cg, disp);
    let fins = fins_wrench([0.0; 4], s.alpha, s.beta, c.q, c.x_cg, FIN_C_MAX * disp.fin);
    // the moment that raises i (turns the body away from the air's axis) is −M_y here: with
    // α = π − i the body's normal force acts in +z below the CG
    -(s.moment_b.y + fins.moment.y)
}

/// The pitch moment the fins (±20°, at the dispersed slope) and the cold gas can add against the
/// net moment at incidence `i` [N m, ≥ 0]: the fins' smaller increment over their undeflected
/// moment of the two full deflections, plus the thrusters' T̄ (x_thr − x_CG).
pub fn trim_authority(disp: &Dispersions, c: &Condition, i: f64) -> f64 {
    let alpha = PI - i;
    let k = FIN_C_MAX * disp.fin;
    let m = |b: f64| fins_wrench([b, b, 0.0, 0.0], alpha, 0.0, c.q, c.x_cg, k).moment.y;
    let fins = (m(FIN_MAX) - m(0.0)).abs().min((m(-FIN_MAX) - m(0.0)).abs());
    fins + rcs_wrench(1.0, 0.0, c.x_cg).moment.y.abs()
}

/// The largest incidence [rad] up to which the net moment, of either sign (a stage over-stable
/// there must be trimmed against its restoring moment too), stays within `fraction` of the trim
/// authority at every incidence (searched in 0.1° steps up to [`INCIDENCE_SCAN_MAX`], which it
/// returns where nothing is out of reach).
pub fn holdable_incidence(d: &AeroData, disp: &Dispersions, c: &Condition, fraction: f64) -> f64 {
    let mut held = 0.0;
    let mut i = INCIDENCE_STEP;
    while i <= INCIDENCE_SCAN_MAX + 1e-12 {
        if net_moment(d, disp, c, i).abs() > fraction * trim_authority(disp, c, i) {
            return held;
        }
        held = i;
        i += INCIDENCE_STEP;
    }
    held
}

/// spec/plant.md §11's 1σ of the normal-force factor, the fin-slope factor [-] and the CP
/// offset [m] (the shipped campaign specs' `disp.cn`, `disp.fin`, `disp.x_cp`).
pub const CN_SIGMA: f64 = 0.15;
pub const FIN_SIGMA: f64 = 0.15;
pub const X_CP_SIGMA_M: f64 = 0.3;

/// The adverse corner of spec/plant.md §11's aerodynamic dispersions at `sigmas` standard
/// deviations: C_N and the fin slope apart (C_N up, the fins down) and the CP towards the base.
pub fn adverse(sigmas: f64) -> Dispersions {
    Dispersions { cn: 1.0 + CN_SIGMA * sigmas, fin: 1.0 - FIN_SIGMA * sigmas, x_cp: -X_CP_SIGMA_M * sigmas, ..Dispersions::NOMINAL }
}

/// The Mach numbers and dynamic pressures of the table: the recovery burn from h_s (Mach 2–3,
/// 10–17 kPa) to the landing burn (subsonic, a few kPa).
pub const TABLE_MACH: [f64; 4] = [0.4, 0.9, 1.5, 2.5];
pub const TABLE_Q_PA: [f64; 3] = [1.5e3, 5e3, 13e3];

/// The table's dispersion columns: nominal and the adverse corners at 1σ, 2σ and 3σ.
pub fn corners() -> [(&'static str, Dispersions); 4] {
    [("nominal", Dispersions::NOMINAL), ("1σ", adverse(1.0)), ("2σ", adverse(2.0)), ("3σ", adverse(3.0))]
}

/// One row of the table: a flight condition and, per column of [`corners`], the incidence held
/// with the whole and with half the trim authority [rad].
#[derive(Debug, Clone, PartialEq)]
pub struct TrimRow {
    pub mach: f64,
    pub q: f64,
    pub held: Vec<(f64, f64)>,
}

/// The table at the descent's CG (the dry stage's, spec/plant.md §3): every Mach number of
/// [`TABLE_MACH`] at every Q of [`TABLE_Q_PA`].
pub fn trim_table(d: &AeroData) -> Vec<TrimRow> {
    let x_cg = crate::vehicle::DRY_STAGE.h_cg;
    let mut rows = Vec::new();
    for mach in TABLE_MACH {
        for q in TABLE_Q_PA {
            let c = Condition { mach, q, x_cg };
            let held = corners().iter().map(|(_, disp)| (holdable_incidence(d, disp, &c, 1.0), holdable_incidence(d, disp, &c, 0.5))).collect();
            rows.push(TrimRow { mach, q, held });
        }
    }
    rows
}

/// An incidence of the table [°, one decimal], "> 40" where the search found nothing out of reach.
pub fn shown(i: f64) -> String {
    if i >= INCIDENCE_SCAN_MAX - 1e-9 { format!("> {:.0}", INCIDENCE_SCAN_MAX.to_degrees()) } else { format!("{:.1}", i.to_degrees()) }
}

/// RlvPlant's documentation table ([`trim_table`] in HTML).
pub fn trim_table_html(d: &AeroData) -> String {
    let mut out = String::from("<table>\n<tr><th>Mach</th><th>Q [kPa]</th>");
    for (name, _) in corners() {
        out.push_str(&format!("<th>{name}: whole / half [°]</th>"));
    }
    out.push_str("</tr>\n");
    for row in trim_table(d) {
        out.push_str(&format!("<tr><td>{}</td><td>{}</td>", row.mach, row.q / 1e3));
        for (whole, half) in &row.held {
            out.push_str(&format!("<td>{} / {}</td>", shown(*whole).replace('>', "&gt;"), shown(*half).replace('>', "&gt;")));
        }
        out.push_str("</tr>\n");
    }
    out.push_str(&format!("</table>\n<p>(x_CG = {} m; the adverse corners: C_N × (1 + {CN_SIGMA} k), fin slope × (1 − {FIN_SIGMA} k), x_CP − {X_CP_SIGMA_M} k m at k σ.)</p>\n", crate::vehicle::DRY_STAGE.h_cg));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::{FIN_AREA, RCS_THRUST, S_REF, X_FIN, X_RCS};

    fn data() -> AeroData {
        AeroData::shipped()
    }

    #[test]
    fn the_net_moment_is_the_body_less_the_fins_written_out() {
        // at 2° subsonic the body's normal force is the tables' CN at the tables' x_CP and the
        // fins' eq. 19 force 2 Q S C̄ sin i at x_fin; written out independently of aero_state
        let (d, c, i) = (data(), Condition { mach: 0.4, q: 5e3, x_cg: 4.5 }, 2f64.to_radians());
        let coeffs = crate::aerodynamics::coefficients::coefficients(&d, Configuration::Stage, PI - i, 0.4);
        let body = c.q * S_REF * coeffs.cn * (c.x_cg - coeffs.x_cp);
        let fins = 2.0 * c.q * FIN_AREA * FIN_C_MAX * i.sin() * (X_FIN - c.x_cg);
        let want = body - fins;
        let got = net_moment(&d, &Dispersions::NOMINAL, &c, i);
        assert!((got - want).abs() < 1e-6 * body.abs(), "{got} against {want}");
        // the authority: the fin pair's increment at ±20° and the cold gas's lever
        let auth = trim_authority(&Dispersions::NOMINAL, &c, i);
        let fin_pair = |b: f64| 2.0 * c.q * FIN_AREA * FIN_C_MAX * (b - (PI - i)).sin() * b.cos() * (X_FIN - c.x_cg);
        let want = (fin_pair(FIN_MAX) - fin_pair(0.0)).abs().min((fin_pair(-FIN_MAX) - fin_pair(0.0)).abs()) + RCS_THRUST * (X_RCS - c.x_cg);
        assert!((auth - want).abs() < 1e-6 * want, "{auth} against {want}");
    }

    #[test]
    fn the_adverse_corners_shrink_what_is_held_and_the_nominal_stage_holds_tens_of_degrees() {
        let d = data();
        for mach in TABLE_MACH {
            let c = Condition { mach, q: 5e3, x_cg: 4.6 };
            let held: Vec<f64> = [0.0, 1.0, 2.0, 3.0].iter().map(|&k| holdable_incidence(&d, &adverse(k), &c, 0.5)).collect();
            assert!(held.windows(2).all(|w| w[1] <= w[0]), "Mach {mach}: {held:?}");
            assert!(held[0] > 20f64.to_radians() && held[3] < 10f64.to_radians(), "Mach {mach}: {held:?}");
            // half the authority holds less than the whole
            assert!(holdable_incidence(&d, &adverse(2.0), &c, 0.5) < holdable_incidence(&d, &adverse(2.0), &c, 1.0));
            // each of the corner's dispersions alone turns the stage harder away from base first
            // at a small incidence: more normal force on the body, less slope on the fins, the
            // CP towards the base (a longer unstable arm)
            let small = 2f64.to_radians();
            let nominal = net_moment(&d, &Dispersions::NOMINAL, &c, small);
            let corner = adverse(1.0);
            for alone in [Dispersions { cn: corner.cn, ..Dispersions::NOMINAL }, Dispersions { fin: corner.fin, ..Dispersions::NOMINAL }, Dispersions { x_cp: corner.x_cp, ..Dispersions::NOMINAL }] {
                assert!(net_moment(&d, &alone, &c, small) > nominal, "Mach {mach}: {alone:?}");
            }
        }
    }

    #[test]
    fn above_a_few_kilopascals_what_is_held_hardly_depends_on_the_dynamic_pressure() {
        // the body's moment, the fins' and their authority all scale with Q; only the cold gas
        // does not
        let d = data();
        for mach in TABLE_MACH {
            let at = |q: f64| holdable_incidence(&d, &adverse(2.0), &Condition { mach, q, x_cg: 4.6 }, 0.5);
            assert!((at(5e3) - at(13e3)).abs() < 1f64.to_radians(), "Mach {mach}: {} against {}", at(5e3).to_degrees(), at(13e3).to_degrees());
            assert!(at(1.5e3) >= at(13e3));
        }
    }
}
