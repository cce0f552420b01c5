//! US Standard Atmosphere 1976 (COESA) below 86 km: temperature, pressure, density, speed of sound
//! from geopotential height (the MATLAB `atmoscoesa` convention the paper's benchmark used, via
//! [2]). Layers and constants: US76 Table 4 / spec/plant.md §6a. Above 84.852 km the last layer
//! is extrapolated, as MATLAB does; density is clamped ≥ 0.

/// Standard gravity g0 [m/s²] (US76).
pub const G0: f64 = 9.80665;
/// Gas constant of air R = R*/M0 = 8314.32/28.9644 [J/(kg K)] (US76).
pub const R_AIR: f64 = 8314.32 / 28.9644;
/// Ratio of specific heats [-] (US76).
pub const GAMMA: f64 = 1.4;
/// Effective Earth radius for geopotential height r0 [m] (US76).
pub const R0: f64 = 6_356_766.0;

/// (base geopotential height [m], base temperature [K], lapse rate [K/m]) of the seven layers.
const LAYERS: [(f64, f64, f64); 7] = [
    (0.0, 288.15, -0.0065),
    (11_000.0, 216.65, 0.0),
    (20_000.0, 216.65, 0.001),
    (32_000.0, 228.65, 0.0028),
    (47_000.0, 270.65, 0.0),
    (51_000.0, 270.65, -0.0028),
    (71_000.0, 214.65, -0.002),
];
const P0: f64 = 101_325.0;

/// The atmosphere's state at one height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirState {
    /// Temperature [K].
    pub temperature: f64,
    /// Pressure [Pa].
    pub pressure: f64,
    /// Density [kg/m³].
    pub density: f64,
    /// Speed of sound [m/s].
    pub speed_of_sound: f64,
}

/// Geopotential height H = r0 z / (r0 + z) from geometric height z [m] (US76 eq. 18).
pub fn geopotential_height(z: f64) -> f64 {
    R0 * z / (R0 + z)
}

/// Base pressures of the layers, integrated hydrostatically from p0 (US76 eqs. 33a/33b).
fn base_pressures() -> [f64; 7] {
    let mut p = [P0; 7];
    for i in 1..7 {
        let (hb, tb, l) = LAYERS[i - 1];
        p[i] = layer_pressure(p[i - 1], tb, l, LAYERS[i].0 - hb);
    }
    p
}

/// Lowest temperature of the extrapolated top layer [K]: far above 86 km the −2 K/km lapse would
/// cross 0 K; holding 1 K keeps the extrapolation finite (the density there is ~1e-40 kg/m³).
const T_FLOOR: f64 = 1.0;

fn layer_pressure(pb: f64, tb: f64, lapse: f64, dh: f64) -> f64 {
    if lapse == 0.0 {
        pb * (-G0 * dh / (R_AIR * tb)).exp()
    } else {
        pb * (tb / (tb + lapse * dh).max(T_FLOOR)).powf(G0 / (R_AIR * lapse))
    }
}

/// US76 at geopotential height `h` [m]; below 0 the first layer is extrapolated.
pub fn us76_geopotential(h: f64) -> AirState {
    let pb = base_pressures();
    let i = LAYERS.iter().rposition(|l| h >= l.0).unwrap_or(0);
    let (hb, tb, l) = LAYERS[i];
    let t = (tb + l * (h - hb)).max(T_FLOOR);
    let p = layer_pressure(pb[i], tb, l, h - hb).max(0.0);
    let rho = (p / (R_AIR * t)).max(0.0);
    AirState { temperature: t, pressure: p, density: rho, speed_of_sound: (GAMMA * R_AIR * t).sqrt() }
}

/// US76 at geometric altitude `z` [m] (converted to geopotential height).
pub fn us76(z: f64) -> AirState {
    us76_geopotential(geopotential_height(z))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(s: AirState, t: f64, p: f64, rho: f64, a: f64, what: &str) {
        check_rel(s, t, p, rho, a, what, 1e-5)
    }

    fn check_rel(s: AirState, t: f64, p: f64, rho: f64, a: f64, what: &str, rel: f64) {
        assert!((s.temperature - t).abs() < 1e-3, "{what}: T {} vs {t}", s.temperature);
        // The references print 6 significant digits: 1e-5 relative (spec/plant.md §6a).
        assert!(((s.pressure - p) / p).abs() < rel, "{what}: p {} vs {p}", s.pressure);
        assert!(((s.density - rho) / rho).abs() < rel, "{what}: ρ {} vs {rho}", s.density);
        assert!((s.speed_of_sound - a).abs() < 1e-3, "{what}: a {} vs {a}", s.speed_of_sound);
    }

    /// spec/plant.md §6a, geometric input: PyPI `ambiance` 1.3.1 values. `ambiance` follows ICAO
    /// 1993 and uses R = 287.05287 J/(kg K) where US76 has R*/M0 = 287.05307; the 7e-7 relative
    /// difference in R accumulates through the hydrostatic integral to Σ g0ΔH/(RT)·ΔR/R ≈ 1.3e-5
    /// at 80 km (2.5e-6 below 50 km), so the top row is held to 2e-5 and the others to 1e-5.
    #[test]
    fn geometric_reference_table() {
        let table = [
            (0.0, 288.1500, 101_325.0, 1.225, 340.2940),
            (1.0, 281.6510, 89_876.3, 1.11166, 336.4346),
            (5.0, 255.6755, 54_048.3, 0.736429, 320.5454),
            (11.0, 216.7735, 22_699.9, 0.364801, 295.1536),
            (20.0, 216.6500, 5_529.29, 0.0889096, 295.0695),
            (32.0, 228.4897, 889.06, 0.0135551, 303.0249),
            (47.0, 269.6841, 115.85, 1.49651e-3, 329.2097),
            (51.0, 270.6500, 70.4578, 9.06899e-4, 329.7987),
            (71.0, 216.8459, 4.47952, 7.19646e-5, 295.2029),
            (80.0, 198.6386, 1.05246, 1.84579e-5, 282.5379),
        ];
        for (z, t, p, rho, a) in table {
            let rel = if z > 75.0 { 2e-5 } else { 1e-5 };
            check_rel(us76(z * 1e3), t, p, rho, a, &format!("z = {z} km"), rel);
        }
    }

    /// spec/plant.md §6a, geopotential input (MATLAB atmoscoesa convention).
    #[test]
    fn geopotential_reference_table() {
        let table = [
            (0.0, 288.150, 101_325.0, 1.225, 340.294),
            (1.0, 281.650, 89_874.6, 1.11164, 336.434),
            (5.0, 255.650, 54_019.9, 0.736115, 320.530),
            (11.0, 216.650, 22_632.1, 0.363918, 295.070),
            (20.0, 216.650, 5_474.89, 0.0880348, 295.070),
            (32.0, 228.650, 868.019, 0.013225, 303.131),
            (47.0, 270.650, 110.906, 1.42753e-3, 329.799),
            (51.0, 270.650, 66.9389, 8.61605e-4, 329.799),
            (71.0, 214.650, 3.95642, 6.4211e-5, 293.704),
            (80.0, 196.650, 0.88628, 1.57005e-5, 281.120),
            (84.852, 186.946, 0.373384, 6.95788e-6, 274.096),
        ];
        for (h, t, p, rho, a) in table {
            check(us76_geopotential(h * 1e3), t, p, rho, a, &format!("H = {h} km"));
        }
    }

    #[test]
    fn extrapolation_stays_finite_far_above_86_km() {
        for z in [90e3, 150e3, 300e3, 1e6, 1e8] {
            let s = us76(z);
            assert!(s.density.is_finite() && s.density >= 0.0 && s.density < 1e-5, "{z}: {s:?}");
            assert!(s.speed_of_sound.is_finite() && s.speed_of_sound > 0.0);
        }
    }

    #[test]
    fn layer_base_pressures_match_us76_table_4() {
        let p = base_pressures();
        for (i, want) in [101_325.0, 22_632.06, 5_474.89, 868.019, 110.906, 66.9389, 3.95642].iter().enumerate() {
            // The table prints 6–7 significant digits: half a unit of the last one.
            assert!(((p[i] - want) / want).abs() < 5e-6, "layer {i}: {} vs {want}", p[i]);
        }
    }
}
