//! The pre-programmed ascent (spec/plant.md §8, [OWN] calibrated to the paper's §9 targets):
//! piecewise-linear thrust and pitch tables, ψ = 0, φ = π.

/// Thrust knots: t [s] → T [N].
pub const THRUST: [(f64, f64); 5] = [(0.0, 2184e3), (27.5, 2716e3), (55.0, 2365e3), (82.5, 1551e3), (110.0, 1317e3)];

/// Pitch knots: t [s] → θ [deg] (implementation-independent table of spec/plant.md §8).
pub const PITCH_DEG: [(f64, f64); 34] = [
    (0.0, 90.0), (2.2, 90.0), (12.2, 80.25), (15.0, 77.628), (16.0, 76.623), (17.0, 75.625), (18.0, 74.636),
    (19.0, 73.656), (20.0, 72.689), (22.5, 70.33), (25.0, 68.064), (27.5, 65.901), (30.0, 63.841), (35.0, 59.979),
    (40.0, 56.402), (45.0, 53.079), (50.0, 49.994), (55.0, 47.134), (60.0, 44.484), (65.0, 42.019), (70.0, 39.714),
    (72.5, 38.071), (75.0, 36.424), (77.5, 34.776), (80.0, 33.13), (82.5, 31.486), (85.0, 29.844), (87.5, 28.204),
    (90.0, 26.567), (92.5, 25.47), (95.0, 24.402), (100.0, 22.345), (105.0, 20.39), (110.0, 18.531),
];

/// Linear interpolation in a knot table, end values held.
pub fn interpolate(table: &[(f64, f64)], t: f64) -> f64 {
    if t <= table[0].0 {
        return table[0].1;
    }
    let n = table.len();
    if t >= table[n - 1].0 {
        return table[n - 1].1;
    }
    let i = table.partition_point(|p| p.0 <= t) - 1;
    let f = (t - table[i].0) / (table[i + 1].0 - table[i].0);
    table[i].1 + f * (table[i + 1].1 - table[i].1)
}

pub fn thrust(t: f64) -> f64 {
    interpolate(&THRUST, t)
}

pub fn pitch(t: f64) -> f64 {
    interpolate(&PITCH_DEG, t).to_radians()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn impulse_of_the_thrust_table_is_the_ascent_impulse() {
        // spec/plant.md §8: ∫T dt = 1.0001 × the impulse that burns 90.35 % of 92 250 kg at
        // Isp 282 s (0.9035 · 92 250 · 282 · 9.80665 = 230.496 MN s).
        let i: f64 = THRUST.windows(2).map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0)).sum();
        let burn: f64 = 0.9035 * 92_250.0 * 282.0 * 9.80665;
        assert!((burn / 1e6 - 230.496).abs() < 0.001);
        assert!((i / burn - 1.0001).abs() < 0.00005, "{}", i / burn);
        assert_eq!(pitch(110.0), 18.531f64.to_radians());
        assert_eq!(thrust(-1.0), 2184e3);
    }
}
