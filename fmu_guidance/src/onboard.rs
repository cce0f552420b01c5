//! The guidance's own onboard models (DESIGN.md §2: never the plant's truth models): a flat,
//! non-rotating recovery-pad frame with constant gravity, a tabulated standard atmosphere
//! (log-linear density), a Mach-dependent drag coefficient for base-first flight, and the stage's
//! reference area and engine Isp as the guidance designer knows them.

/// Gravity in the flat RP frame [m/s²] (z up).
pub const G0: f64 = 9.80665;

/// Onboard atmosphere: (altitude m, density kg/m³, speed of sound m/s) at 5 km spacing, from the
/// US Standard Atmosphere 1976 tables (rounded to 4 digits). Density is log-linear in between.
const ATMOSPHERE: [(f64, f64, f64); 17] = [
    (0.0, 1.225, 340.3),
    (5e3, 0.7364, 320.5),
    (10e3, 0.4135, 299.5),
    (15e3, 0.1948, 295.1),
    (20e3, 0.08891, 295.1),
    (25e3, 0.04008, 298.4),
    (30e3, 0.01841, 301.7),
    (35e3, 0.008463, 308.3),
    (40e3, 0.003996, 317.2),
    (45e3, 0.001966, 325.8),
    (50e3, 0.001027, 329.8),
    (55e3, 5.681e-4, 324.0),
    (60e3, 3.097e-4, 314.1),
    (65e3, 1.632e-4, 304.0),
    (70e3, 8.283e-5, 294.0),
    (75e3, 3.992e-5, 284.1),
    (80e3, 1.846e-5, 274.1),
];

fn bracket(h: f64) -> (usize, f64) {
    let x = (h.clamp(0.0, 80e3)) / 5e3;
    let i = (x.floor() as usize).min(ATMOSPHERE.len() - 2);
    (i, x - i as f64)
}

/// Density [kg/m³] at altitude h [m] (held below 0 m, extrapolated log-linearly above 80 km).
pub fn density(h: f64) -> f64 {
    let x = h.max(0.0) / 5e3;
    let i = (x.floor() as usize).min(ATMOSPHERE.len() - 2);
    let f = x - i as f64;
    let (a, b) = (ATMOSPHERE[i].1.ln(), ATMOSPHERE[i + 1].1.ln());
    (a + f * (b - a)).exp()
}

/// Local density scale height H = −1/(d ln ρ/dh) [m].
pub fn scale_height(h: f64) -> f64 {
    let (i, _) = bracket(h);
    5e3 / (ATMOSPHERE[i].1.ln() - ATMOSPHERE[i + 1].1.ln())
}

/// Speed of sound [m/s].
pub fn speed_of_sound(h: f64) -> f64 {
    let (i, f) = bracket(h);
    ATMOSPHERE[i].2 + f * (ATMOSPHERE[i + 1].2 - ATMOSPHERE[i].2)
}

/// Drag coefficient of the stage flying base first vs Mach (flat-faced cylinder end-on: ≈0.85
/// subsonic, rising to the pitot-pressure value ≈1.5 supersonic; Hoerner-type data).
const CD_BASE_FIRST: [(f64, f64); 9] =
    [(0.0, 0.85), (0.8, 0.95), (1.0, 1.15), (1.2, 1.32), (1.5, 1.45), (2.0, 1.52), (3.0, 1.55), (5.0, 1.50), (10.0, 1.45)];

pub fn drag_coefficient(mach: f64) -> f64 {
    interpolate(&CD_BASE_FIRST, mach)
}

/// Linear interpolation in a table of (x, y) rows with increasing x from 0, the end values held
/// beyond it (x clamped at 0 from below).
fn interpolate(t: &[(f64, f64)], x: f64) -> f64 {
    let m = x.max(0.0);
    if m >= t[t.len() - 1].0 {
        return t[t.len() - 1].1;
    }
    let i = t.partition_point(|p| p.0 <= m) - 1;
    let f = (m - t[i].0) / (t[i + 1].0 - t[i].0);
    t[i].1 + f * (t[i + 1].1 - t[i].1)
}

/// Normal-force slope of a slender body at small incidence, CN_α = 2 per radian (slender-body
/// theory), for the normal force of a stage tilted from its retrograde direction.
pub const CN_ALPHA: f64 = 2.0;

/// Viscous cross-flow of the nominal stage model, spec/plant.md §5 (stage configuration): the
/// cross-flow drag coefficient C_Dc against the cross-flow Mach number M sin α (held beyond the
/// table), the efficiency η and the planform over reference area S_p/S_ref = 3 · 11.1 / 7.07: the
/// nominal aerodynamic data the vehicle's designers publish (the plant's dispersions of them are
/// what the guidance does not know).
const CDC: [(f64, f64); 8] = [(0.0, 1.2), (0.4, 1.2), (0.8, 1.5), (1.0, 1.7), (1.5, 1.6), (2.0, 1.45), (4.0, 1.3), (10.0, 1.3)];
const CROSS_FLOW_ETA: f64 = 0.65;
const PLANFORM_RATIO: f64 = 4.71;

fn cross_flow_drag_coefficient(mach_c: f64) -> f64 {
    interpolate(&CDC, mach_c)
}

/// The aerodynamic force across the flow of the stage flying base first with its body tilted by
/// φ ∈ [0, π/2] from retrograde, per Q S, against the tilt (spec/plant.md §5's nominal stage model:
/// the normal force CN = |sin 2φ cos(φ/2)| + η C_Dc(M sin φ) (S_p/S) sin² φ against the
/// cross-flow, the axial force CA cos² φ along the body, towards the tilt, projected across the
/// flow): CN cos φ − CA cos² φ sin φ, with CA the base-first drag coefficient. Its slope at φ = 0
/// is CN_α − CA (spec/plant.md §5's CL = CN cos α − CA sin α at the retrograde attitude).
pub fn lateral_force_coefficient(phi: f64, mach: f64) -> f64 {
    let phi = phi.clamp(0.0, std::f64::consts::FRAC_PI_2);
    let (s, c) = phi.sin_cos();
    let cn_potential = ((2.0 * phi).sin() * (0.5 * phi).cos()).abs() * CN_ALPHA / 2.0;
    let cn = cn_potential + CROSS_FLOW_ETA * cross_flow_drag_coefficient(mach * s) * PLANFORM_RATIO * s * s;
    cn * c - drag_coefficient(mach) * c * c * s
}

/// Reference area of the stage [m²] (Ø 3 m).
pub const S_REF: f64 = std::f64::consts::PI * 1.5 * 1.5;

/// Drag acceleration magnitude coefficient c = ½ ρ S C_D / m [1/m], so that d = −c |v| v.
pub fn drag_constant(h: f64, speed: f64, mass: f64) -> f64 {
    0.5 * density(h) * S_REF * drag_coefficient(speed / speed_of_sound(h)) / mass
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn density_table_is_log_linear_and_continuous() {
        assert!((density(25e3) - 0.04008).abs() < 1e-9);
        let mid = density(27.5e3);
        assert!((mid - (0.04008f64 * 0.01841).sqrt()).abs() < 1e-9);
        assert!((scale_height(27e3) - 5e3 / (0.04008f64 / 0.01841).ln()).abs() < 1e-9);
        assert!(density(-10.0) == 1.225 && density(90e3) < density(80e3));
    }

    #[test]
    fn the_lateral_force_has_the_tangent_cn_alpha_less_ca_and_the_cross_flow_beyond() {
        // spec/plant.md §5, stage base first: CA_aft 0.85 at rest, 1.55 at Mach 3
        for (mach, ca) in [(0.0, 0.85), (3.0, 1.55)] {
            let phi = 1e-5;
            assert!((lateral_force_coefficient(phi, mach) / phi - (CN_ALPHA - ca)).abs() < 1e-4, "Mach {mach}");
        }
        // at 10°, Mach 0.5 (C_Dc(0.087) = 1.2, CA 0.9125 interpolated):
        // CN = sin 20° cos 5° + 0.65 · 1.2 · 4.71 sin² 10°
        let phi = 10f64.to_radians();
        let cn = (2.0 * phi).sin() * (0.5 * phi).cos() + 0.65 * 1.2 * 4.71 * phi.sin().powi(2);
        let want = cn * phi.cos() - drag_coefficient(0.5) * phi.cos().powi(2) * phi.sin();
        assert!((lateral_force_coefficient(phi, 0.5) - want).abs() < 1e-12);
    }

    #[test]
    fn drag_coefficient_table() {
        assert_eq!(drag_coefficient(0.0), 0.85);
        assert!((drag_coefficient(2.5) - 1.535).abs() < 1e-12);
        assert_eq!(drag_coefficient(20.0), 1.45);
    }
}

/// A pad frame's axes in ECEF (rows: x along the azimuth from North towards East, z along the
/// WGS84 ellipsoid normal, y = z × x), from the pad's geodetic latitude, longitude and azimuth
/// [rad]. The guidance needs it only to turn RP-frame thrust directions into the LP-referenced
/// attitude angles the plant takes (DESIGN.md §4).
pub fn pad_axes(lat: f64, lon: f64, azimuth: f64) -> [[f64; 3]; 3] {
    let (sl, cl) = lat.sin_cos();
    let (so, co) = lon.sin_cos();
    let north = [-sl * co, -sl * so, cl];
    let east = [-so, co, 0.0];
    let up = [cl * co, cl * so, sl];
    let x: [f64; 3] = std::array::from_fn(|i| north[i] * azimuth.cos() + east[i] * azimuth.sin());
    let y = [up[1] * x[2] - up[2] * x[1], up[2] * x[0] - up[0] * x[2], up[0] * x[1] - up[1] * x[0]];
    [x, y, up]
}

/// Coordinates in frame b → frame a for two pad frames (C_ab = C_aE · C_bEᵀ).
pub fn rotation_between(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[j][k]).sum()))
}

pub fn apply(c: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|j| c[i][j] * v[j]).sum())
}

/// Cᵀ v: the inverse of [`apply`] for a rotation C.
pub fn apply_transposed(c: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|j| c[j][i] * v[j]).sum())
}
