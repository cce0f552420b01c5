//! Body-axis force coefficients and centre of pressure, spec/plant.md §5: axial CA and normal CN
//! (slender-body potential term plus viscous cross-flow, Jorgensen / Allen–Perkins) as functions
//! of the total angle of attack α_eff ∈ [0, π] and Mach; the drag/lift equivalents of eq. (9).

use super::tables::AeroData;
use std::f64::consts::{FRAC_PI_2, PI};

/// Which body flies: the full vehicle before separation, the stage alone after.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Configuration {
    Full,
    Stage,
}

/// Coefficients at one (α_eff, M).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// Axial-force coefficient along −i_B (negative: pushes towards +i_B).
    pub ca: f64,
    /// Normal-force coefficient against the cross-flow (≥ 0).
    pub cn: f64,
    /// Centre of pressure from the stage base [m].
    pub x_cp: f64,
}

impl Coefficients {
    /// Drag and lift in the velocity frame (eq. 9 form): CD = CA cos α + CN sin α,
    /// CL = CN cos α − CA sin α.
    pub fn drag_lift(&self, alpha_eff: f64) -> (f64, f64) {
        let (s, c) = alpha_eff.sin_cos();
        (self.ca * c + self.cn * s, self.cn * c - self.ca * s)
    }
}

/// CA, CN and x_CP for a configuration at total incidence `alpha_eff` [rad] and Mach `mach`.
pub fn coefficients(d: &AeroData, config: Configuration, alpha_eff: f64, mach: f64) -> Coefficients {
    let a = alpha_eff.clamp(0.0, PI);
    match config {
        Configuration::Full => {
            // Tables computed to the incidence limit [P: 10°]; the angle is clamped beyond it.
            let a = a.min(d.full.max_incidence);
            let (s, c) = a.sin_cos();
            let ca = d.ca_full.eval(mach) * c * c.abs();
            let cn_pot = ((2.0 * a).sin() * (0.5 * a).cos()).abs();
            let cn_visc = d.full.eta * d.cdc.eval(mach * s) * d.full.planform_ratio * s * s;
            combine(ca, cn_pot, cn_visc, d.full.x_potential, d.full.x_planform)
        }
        Configuration::Stage => {
            let (s, c) = a.sin_cos();
            // Incidence from the leading end: top first below 90°, base first above.
            let (lead, ca, x_pot) = if a <= FRAC_PI_2 {
                (a, d.ca_stage.eval(mach) * c * c, d.stage.x_potential_top_first)
            } else {
                (PI - a, -d.ca_stage.eval(mach) * c * c, d.stage.x_potential_base_first)
            };
            let cn_pot = ((2.0 * lead).sin() * (0.5 * lead).cos()).abs();
            let cn_visc = d.stage.eta * d.cdc.eval(mach * s) * d.stage.planform_ratio * s * s;
            combine(ca, cn_pot, cn_visc, x_pot, d.stage.x_planform)
        }
    }
}

fn combine(ca: f64, cn_pot: f64, cn_visc: f64, x_pot: f64, x_visc: f64) -> Coefficients {
    let cn = cn_pot + cn_visc;
    let x_cp = if cn > 1e-12 { (cn_pot * x_pot + cn_visc * x_visc) / cn } else { x_pot };
    Coefficients { ca, cn, x_cp }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// spec/plant.md §5 sample values (CD / CL / x_CP), from the independent prototype; they
    /// print 3–4 significant digits, so each is held to half a unit of its last digit.
    #[test]
    #[allow(clippy::approx_constant)] // 0.318 is a table value of spec/plant.md §5, not 1/π
    fn sample_values_of_spec_plant_5() {
        let d = AeroData::shipped();
        let cases = [
            (Configuration::Full, 0.5, 0.0, 0.300, 0.0, 20.30),
            (Configuration::Full, 0.5, 5.0, 0.318, 0.214, 18.53),
            (Configuration::Full, 0.5, 10.0, 0.392, 0.550, 17.52),
            (Configuration::Full, 3.0, 0.0, 0.360, 0.0, 20.30),
            (Configuration::Full, 3.0, 5.0, 0.377, 0.209, 18.53),
            (Configuration::Full, 3.0, 10.0, 0.453, 0.560, 17.41),
            (Configuration::Stage, 3.0, 180.0, 1.550, 0.0, 0.30),
            (Configuration::Stage, 3.0, 170.0, 1.560, -0.192, 1.66),
            (Configuration::Stage, 3.0, 150.0, 2.037, -1.204, 3.42),
            (Configuration::Stage, 3.0, 90.0, 4.210, 0.0, 5.55),
            (Configuration::Stage, 3.0, 0.0, 1.550, 0.0, 10.80),
            (Configuration::Stage, 0.5, 180.0, 0.892, 0.0, 0.30),
            (Configuration::Stage, 0.5, 160.0, 1.103, -0.729, 2.42),
            (Configuration::Stage, 0.5, 90.0, 3.904, 0.0, 5.55),
        ];
        for (cfg, m, a, cd, cl, xcp) in cases {
            let ar = (a as f64).to_radians();
            let k = coefficients(&d, cfg, ar, m);
            let (kd, kl) = k.drag_lift(ar);
            assert!((kd - cd).abs() <= 0.0005 + 1e-12, "{cfg:?} M{m} α{a}: CD {kd} vs {cd}");
            assert!((kl - cl).abs() <= 0.0005 + 1e-12, "{cfg:?} M{m} α{a}: CL {kl} vs {cl}");
            assert!((k.x_cp - xcp).abs() <= 0.005 + 1e-12, "{cfg:?} M{m} α{a}: x_cp {} vs {xcp}", k.x_cp);
        }
    }

    #[test]
    fn centre_of_pressure_leads_the_cg_in_both_directions() {
        // "the RLV is inherently unstable ... CP located in front of the CG during ascent and
        // behind it during descent" [P §4]: x_CP > x_CG (8.7–11.1 m) going up nose first,
        // x_CP < x_CG (≈4.5 m) going down base first at α′ < 30° (spec/plant.md §5).
        let d = AeroData::shipped();
        for a in [0.5f64, 2.0, 4.0] {
            assert!(coefficients(&d, Configuration::Full, a.to_radians(), 2.0).x_cp > 11.2);
        }
        for a in [150.0f64, 170.0, 179.0] {
            assert!(coefficients(&d, Configuration::Stage, a.to_radians(), 2.0).x_cp < 4.4);
        }
    }
}
