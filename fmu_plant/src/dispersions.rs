//! Plant truth for dispersion campaigns (DESIGN.md §4, spec/plant.md §11): the factors and offsets
//! by which the flown vehicle differs from its nominal data. The guidance never sees them. Every
//! nominal value is the identity of its operation (factor 1, offset 0), so a nominal run is
//! bit-identical to one without dispersions.

use crate::aerodynamics::coefficients::Coefficients;
use crate::mass_properties::MassProperties;
use crate::vehicle::Body;
use nalgebra::Vector3;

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
    /// Factor on both moments of inertia about the CG [-] (`disp.inertia`): the mass model's
    /// distribution error, applied after eqs. (28)–(30).
    pub inertia: f64,
    /// Offset of the CG from the mass model's [m] (`disp.x_cg` along the axis, `disp.cg_y`,
    /// `disp.cg_z` lateral, body axes): a mass placed off its drawing. Every force acting on the
    /// axis (thrust at the pivot, aerodynamics, fins, cold gas) then has the lever arm to the
    /// offset CG (eqs. 16, 22, 24); the inertias about the CG are left to `inertia`.
    pub cg: [f64; 3],
    /// Misalignment of fins 1–4 [rad] (`disp.fin_1` … `disp.fin_4`): added to each fin's
    /// deflection in eqs. (19)–(20), closed attitude.
    pub fins: [f64; 4],
    /// Factors on the TVC and fin rate limits of spec/plant.md §4 [-] (`disp.tvc_rate`,
    /// `disp.fin_rate`).
    pub tvc_rate: f64,
    pub fin_rate: f64,
    /// Transport delay of the actuator commands [s] (`disp.actuator_delay`): TVC, fins and cold
    /// gas act on the command of `actuator_delay` seconds before (electronics and valve delay).
    pub actuator_delay: f64,
}

impl Dispersions {
    /// The nominal vehicle.
    pub const NOMINAL: Dispersions = Dispersions {
        thrust: 1.0,
        dry_mass: 0.0,
        ca: 1.0,
        cn: 1.0,
        x_cp: 0.0,
        fin: 1.0,
        density: 1.0,
        tvc: [0.0, 0.0],
        inertia: 1.0,
        cg: [0.0; 3],
        fins: [0.0; 4],
        tvc_rate: 1.0,
        fin_rate: 1.0,
        actuator_delay: 0.0,
    };

    /// The dry stage of [P Table 1b] with the mass offset: mass m + Δm at the same CG height,
    /// inertias scaled by (m + Δm)/m.
    pub fn dry_stage(&self, nominal: &Body) -> Body {
        let mass = nominal.mass + self.dry_mass;
        let k = mass / nominal.mass;
        Body { mass, h_cg: nominal.h_cg, j_axial: nominal.j_axial * k, j_lateral: nominal.j_lateral * k }
    }

    /// The flown vehicle's mass properties from its mass model's (eqs. 25–30): the axial CG
    /// offset added, both inertias scaled. The lateral CG offset is `lateral_cg`.
    pub fn mass_properties(&self, model: MassProperties) -> MassProperties {
        MassProperties { mass: model.mass, x_cg: model.x_cg + self.cg[0], j_axial: model.j_axial * self.inertia, j_lateral: model.j_lateral * self.inertia }
    }

    /// The moment about the offset CG of forces acting on the body axis, from their moment
    /// about the axis point at the CG's height: M + (r_axis − r_CG) × F, with r_axis − r_CG =
    /// (0, −y_CG, −z_CG).
    pub fn moment_about_offset_cg(&self, moment_on_axis: Vector3<f64>, force: &Vector3<f64>) -> Vector3<f64> {
        moment_on_axis + Vector3::new(0.0, -self.cg[1], -self.cg[2]).cross(force)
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

    #[test]
    fn a_lateral_cg_offset_gives_the_thrust_a_lever_arm() {
        // 1 MN along the axis with the CG 0.05 m off towards +z: the thrust line is at
        // r = (0, 0, −0.05) m from the CG, M = r × F = (0, (−0.05)·T − 0, 0) = (0, −0.05 T, 0).
        let d = Dispersions { cg: [0.0, 0.0, 0.05], ..Dispersions::NOMINAL };
        let m = d.moment_about_offset_cg(Vector3::zeros(), &Vector3::new(1e6, 0.0, 0.0));
        assert_eq!(m, Vector3::new(0.0, -5e4, 0.0));
        // a force through the axis at the CG's height and along y with the CG offset in y: no moment
        let d = Dispersions { cg: [0.0, 0.05, 0.0], ..Dispersions::NOMINAL };
        assert_eq!(d.moment_about_offset_cg(Vector3::zeros(), &Vector3::new(0.0, 1e3, 0.0)), Vector3::zeros());
    }

    #[test]
    fn the_nominal_leaves_the_mass_model_exactly_and_a_dispersion_moves_cg_and_inertia() {
        let model = crate::mass_properties::mass_properties(5_000.0, false);
        assert_eq!(Dispersions::NOMINAL.mass_properties(model), model);
        let d = Dispersions { inertia: 1.05, cg: [-0.05, 0.0, 0.0], ..Dispersions::NOMINAL };
        let m = d.mass_properties(model);
        assert_eq!(m.mass, model.mass);
        assert_eq!(m.x_cg, model.x_cg - 0.05);
        assert_eq!(m.j_lateral, model.j_lateral * 1.05);
        assert_eq!(m.j_axial, model.j_axial * 1.05);
    }
}
