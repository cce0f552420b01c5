//! Mass, CG and inertia evolution of the stage (the paper's §2.6, eqs. 25–30): propellant as
//! end-burning cylinders at the tank bottoms, payload dropped at separation.

use crate::vehicle::{Body, DRY_STAGE, FUEL_TANK, OXIDISER_TANK, PAYLOAD, PROPELLANT_0, TANK_RADIUS, Tank};

/// Mass properties at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Total mass m [kg], eq. (25).
    pub mass: f64,
    /// CG height x_CG from the stage base [m], eq. (27).
    pub x_cg: f64,
    /// Axial moment of inertia J_A about the CG [kg m²], eq. (28).
    pub j_axial: f64,
    /// Lateral moment of inertia J_N about the CG [kg m²], eqs. (29)–(30).
    pub j_lateral: f64,
}

/// Propellant fraction η = m_prop / m_prop(0), eq. (26).
pub fn propellant_fraction(m_prop: f64) -> f64 {
    (m_prop / PROPELLANT_0).clamp(0.0, 1.0)
}

/// One tank's propellant: mass m_# = η m_#(0) and level h_# = η d_tk,#, eq. (26); its CG height
/// h_tk,# + h_#/2 and lateral inertia about its own CG m_#(3 r_tk² + h_#²)/12, eq. (29).
fn tank_slug(t: &Tank, eta: f64) -> Body {
    let m = eta * t.mass_0;
    let h = eta * t.depth;
    Body { mass: m, h_cg: t.bottom + 0.5 * h, j_axial: 0.5 * m * TANK_RADIUS * TANK_RADIUS, j_lateral: m * (3.0 * TANK_RADIUS * TANK_RADIUS + h * h) / 12.0 }
}

/// Eqs. (25)–(30) for a propellant mass `m_prop` [kg], with or without the payload.
pub fn mass_properties(m_prop: f64, with_payload: bool) -> MassProperties {
    mass_properties_with_dry_stage(m_prop, with_payload, &DRY_STAGE)
}

/// Eqs. (25)–(30) with a given dry stage (a dispersed one, crate::dispersions).
pub fn mass_properties_with_dry_stage(m_prop: f64, with_payload: bool, dry: &Body) -> MassProperties {
    let eta = propellant_fraction(m_prop);
    let none = Body { mass: 0.0, h_cg: 0.0, j_axial: 0.0, j_lateral: 0.0 };
    let bodies = [tank_slug(&FUEL_TANK, eta), tank_slug(&OXIDISER_TANK, eta), *dry, if with_payload { PAYLOAD } else { none }];
    let mass: f64 = bodies.iter().map(|b| b.mass).sum(); // eq. (25)
    let x_cg = bodies.iter().map(|b| b.mass * b.h_cg).sum::<f64>() / mass; // eq. (27)
    let j_axial = bodies.iter().map(|b| b.j_axial).sum(); // eq. (28): ½ m_prop r_tk² + J_A,dry + J_A,PL
    // eq. (30): own lateral inertias moved to the vehicle CG (parallel-axis theorem)
    let j_lateral = bodies.iter().map(|b| b.j_lateral + b.mass * (b.h_cg - x_cg).powi(2)).sum();
    MassProperties { mass, x_cg, j_axial, j_lateral }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// spec/plant.md §3: worked numbers of an independent Python prototype. The table rounds η
    /// and every column, so the propellant mass is taken from the table's total mass and each
    /// value is compared to half a unit of the table's last digit.
    #[test]
    fn worked_numbers_of_spec_plant_3() {
        let cases = [
            (1.0, true, 138_000.00, 8.6802, 138_386.0, 5_007_711.0),
            (0.5, true, 91_875.00, 8.9538, 93_183.5, 4_578_530.0),
            (0.0965, true, 54_652.13, 11.1174, 56_705.1, 3_726_630.0),
            (0.0965, false, 11_652.13, 4.5023, 12_705.1, 78_557.3),
            (0.025944, false, 5_143.30, 4.4548, 6_326.4, 50_237.2),
            (0.007, false, 3_395.75, 4.5313, 4_613.8, 42_963.0),
            (0.0, false, 2_750.00, 4.6000, 3_981.0, 40_267.0),
        ];
        for (eta, pl, m, x, ja, jn) in cases {
            // The table's η where it reproduces the table's mass, else the η the mass implies
            // (the "after the boostback" row prints a rounded η).
            let rest = DRY_STAGE.mass + if pl { PAYLOAD.mass } else { 0.0 };
            let m_prop = if (eta * PROPELLANT_0 + rest - m).abs() <= 0.005 { eta * PROPELLANT_0 } else { m - rest };
            assert!((m_prop / PROPELLANT_0 - eta).abs() < 5e-6, "table η {eta}");
            let p = mass_properties(m_prop, pl);
            let close = |a: f64, b: f64, half_ulp_of_table: f64| (a - b).abs() <= half_ulp_of_table;
            assert!(close(p.mass, m, 0.005), "m at η={eta}: {} vs {m}", p.mass);
            assert!(close(p.x_cg, x, 0.00005), "x_cg at η={eta}: {} vs {x}", p.x_cg);
            assert!(close(p.j_axial, ja, 0.05), "J_A at η={eta}: {} vs {ja}", p.j_axial);
            assert!(close(p.j_lateral, jn, if jn > 1e6 { 0.5 } else { 0.05 }), "J_N at η={eta}: {} vs {jn}", p.j_lateral);
        }
    }

    #[test]
    fn lift_off_values_exact() {
        // m(0) = 92 250 + 2 750 + 43 000; x_CG(0) = Σ m h / m, by hand.
        let p = mass_properties(PROPELLANT_0, true);
        assert_eq!(p.mass, 138_000.0);
        let x = (25_913.0 * 2.85 + 66_337.0 * 8.385 + 2_750.0 * 4.6 + 43_000.0 * 12.91) / 138_000.0;
        assert!((p.x_cg - x).abs() < 1e-12 * x);
        // eq. (28): ½·92 250·1.4² + 3 981 + 44 000 = 138 386 exactly.
        assert!((p.j_axial - 138_386.0).abs() < 1e-9 * 138_386.0);
        // eqs. (29)–(30) by hand: full tanks, levels 3.30 and 5.97 m.
        let r2 = 1.4f64 * 1.4;
        let jn = 25_913.0 * (3.0 * r2 + 3.30f64.powi(2)) / 12.0
            + 66_337.0 * (3.0 * r2 + 5.97f64.powi(2)) / 12.0
            + 40_267.0
            + 3.0e6
            + 25_913.0 * (2.85 - x).powi(2)
            + 66_337.0 * (8.385 - x).powi(2)
            + 2_750.0 * (4.6 - x).powi(2)
            + 43_000.0 * (12.91 - x).powi(2);
        assert!((p.j_lateral - jn).abs() < 1e-9 * jn, "{} vs {jn}", p.j_lateral);
        assert!((p.j_lateral - 5_007_711.0).abs() < 0.5);
    }
}
