//! Plant truth for dispersion campaigns (DESIGN.md §4, spec/plant.md §11): the factors and offsets
//! by which the flown vehicle differs from its nominal data. The guidance never sees them. Every
//! nominal value is the identity of its operation (factor 1, offset 0), so a nominal run is
//! bit-identical to one without dispersions.

use crate::aerodynamics::coefficients::Coefficients;
use crate::vehicle::Body;

/// The plant's dispersion parameters (`disp.*` in the FMI interface).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dispersions {
    /// Factor on the delivered thrust magnitude [-] (`disp.thrust`); at the same Isp the mass
    /// flow follows (eq. 17), as for a real thrust bias.
    pub thrust: f64,
    /// Offset of the dry stage mass [kg] (`disp.dry_mass`); CG height kept, inertias scaled with
    /// the mass (assumed: the added mass is spread like the dry structure), eqs. (25)–(30) follow.
    pub dry_mass: f64,
    /// Factor on the axial-force coefficient CA, every configuration [-] (`disp.ca`).
    pub ca: f64,
    /// Factor on the normal-force coefficient CN, every configuration [-] (`disp.cn`).
    pub cn: f64,
    /// Offset of the centre of pressure x_CP [m] (`disp.x_cp`).
    pub x_cp: f64,
    /// Factor on the fin normal-force slope C̄_fin [-] (`disp.fin`).
    pub fin: f64,
    /// Factor on the US76 density [-] (`disp.density`; temperature and speed of sound unchanged).
    pub density: f64,
    /// TVC misalignment about body y and z [rad] (`disp.tvc_y`, `disp.tvc_z`): added to the
    /// nozzle deflections of eqs. (14)–(16) in both attitude modes.
    pub tvc: [f64; 2],
}

impl Dispersions {
    /// The nominal vehicle.
    pub const NOMINAL: Dispersions = Dispersions { thrust: 1.0, dry_mass: 0.0, ca: 1.0, cn: 1.0, x_cp: 0.0, fin: 1.0, density: 1.0, tvc: [0.0, 0.0] };

    /// The dry stage of [P Table 1b] with the mass offset: mass m + Δm at the same CG height,
    /// inertias scaled by (m + Δm)/m.
    pub fn dry_stage(&self, nominal: &Body) -> Body {
        let mass = nominal.mass + self.dry_mass;
        let k = mass / nominal.mass;
        Body { mass, h_cg: nominal.h_cg, j_axial: nominal.j_axial * k, j_lateral: nominal.j_lateral * k }
    }

    /// Body-axis coefficients of spec/plant.md §5 as flown: CA·k_CA, CN·k_CN, x_CP + Δx_CP.
    pub fn coefficients(&self, c: Coefficients) -> Coefficients {
        Coefficients { ca: c.ca * self.ca, cn: c.cn * self.cn, x_cp: c.x_cp + self.x_cp }
    }
}

impl Default for Dispersions {
    fn default() -> Self {
        Dispersions::NOMINAL
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::DRY_STAGE;

    #[test]
    fn nominal_dry_stage_is_the_table_value_exactly() {
        assert_eq!(Dispersions::NOMINAL.dry_stage(&DRY_STAGE), DRY_STAGE);
    }

    #[test]
    fn dry_mass_offset_scales_the_inertias_and_keeps_the_cg() {
        let d = Dispersions { dry_mass: 275.0, ..Dispersions::NOMINAL };
        let b = d.dry_stage(&DRY_STAGE);
        assert_eq!(b.mass, 3_025.0);
        assert_eq!(b.h_cg, DRY_STAGE.h_cg);
        assert!((b.j_lateral - 1.1 * DRY_STAGE.j_lateral).abs() < 1e-9 * b.j_lateral);
        assert!((b.j_axial - 1.1 * DRY_STAGE.j_axial).abs() < 1e-9 * b.j_axial);
    }
}
