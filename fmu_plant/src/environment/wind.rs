//! Winds (the paper's eq. 5 and spec/plant.md §6c): a deterministic mean profile plus Dryden
//! turbulence as one frozen altitude field per run (ascent and descent see the same gusts),
//! generated from a seeded, reproducible generator of our own (so the value stream never changes
//! with a dependency's version; crate::random).

pub use crate::random::Rng;

/// Mean wind profiles [spec/plant.md §6c].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeanWind {
    /// W0: no wind (the paper's nominal).
    None,
    /// W1: w_E = −6.096 + 0.003 h [m/s], NASA TM-2015-218675 check case 8.
    CheckCase8Shear,
    /// W2: "Kourou design" easterly, blowing towards the West, |w| piecewise linear in altitude.
    KourouDesign,
}

/// Dryden severity (MIL-F-8785C): W20 = 15 / 30 / 45 kt and the probability-of-exceedance rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Turbulence {
    None,
    Light,
    Moderate,
    Severe,
}

const FT: f64 = 0.3048;
const KT: f64 = 0.514_444;

/// (altitude km, |w| m/s) of the W2 profile.
const KOUROU_PROFILE: [(f64, f64); 9] =
    [(0.0, 5.0), (1.0, 10.0), (10.0, 25.0), (12.0, 30.0), (15.0, 20.0), (20.0, 10.0), (30.0, 10.0), (50.0, 20.0), (90.0, 20.0)];

/// MIL-F-8785C Fig. 7 altitudes [ft] and σ [ft/s] rows for light (1e-2), moderate (1e-3) and
/// severe (1e-5) probability of exceedance (as coded in JSBSim FGWinds.cpp).
const POE_ALT_FT: [f64; 12] = [500.0, 1750.0, 3750.0, 7500.0, 15e3, 25e3, 35e3, 45e3, 55e3, 65e3, 75e3, 80e3];
const POE_LIGHT: [f64; 12] = [6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0];
const POE_MODERATE: [f64; 12] = [8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0];
const POE_SEVERE: [f64; 12] = [15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1];

fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x <= xs[0] {
        return ys[0];
    }
    if x >= xs[xs.len() - 1] {
        return ys[ys.len() - 1];
    }
    let i = xs.partition_point(|v| *v <= x) - 1;
    ys[i] + (x - xs[i]) / (xs[i + 1] - xs[i]) * (ys[i + 1] - ys[i])
}

/// The heading the mean profiles blow towards [deg from North, towards East]: both are given as
/// a signed speed towards the West (W1: 6.096 − 0.003 h, W2: |w|). `wind.direction` rotates them
/// from this heading; its default, so a nominal run keeps the profiles exactly.
pub const MEAN_WIND_HEADING_DEG: f64 = 270.0;

/// Mean wind (north, east) [m/s] at geodetic altitude h [m], blowing-towards convention.
pub fn mean_wind(model: MeanWind, h: f64) -> (f64, f64) {
    match model {
        MeanWind::None => (0.0, 0.0),
        MeanWind::CheckCase8Shear => (0.0, -6.096 + 0.003 * h),
        MeanWind::KourouDesign => {
            let (xs, ys): (Vec<f64>, Vec<f64>) = KOUROU_PROFILE.iter().map(|(k, w)| (k * 1e3, *w)).unzip();
            (0.0, -interp(&xs, &ys, h))
        }
    }
}

/// Horizontal Dryden scale length L_u [m] and intensity σ_u [m/s] at altitude h [m] (MIL-F-8785C).
pub fn dryden_scale(t: Turbulence, h: f64) -> (f64, f64) {
    let (w20, row) = match t {
        Turbulence::None => return (533.4, 0.0),
        Turbulence::Light => (15.0 * KT, &POE_LIGHT),
        Turbulence::Moderate => (30.0 * KT, &POE_MODERATE),
        Turbulence::Severe => (45.0 * KT, &POE_SEVERE),
    };
    let hf = (h / FT).max(10.0);
    let low = |hf: f64| {
        let k = 0.177 + 0.000823 * hf;
        (hf / k.powf(1.2) * FT, 0.1 * w20 / k.powf(0.4))
    };
    let high = |hf: f64| (1750.0 * FT, interp(&POE_ALT_FT, row, hf) * FT);
    if hf <= 1000.0 {
        low(hf)
    } else if hf >= 2000.0 {
        high(hf)
    } else {
        let (a, b) = (low(1000.0), high(2000.0));
        let s = (hf - 1000.0) / 1000.0;
        (a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1))
    }
}

/// Grid spacing of the frozen gust field [m] and its top [m].
pub const GUST_DH: f64 = 5.0;
pub const GUST_TOP: f64 = 90_000.0;

/// Mean wind plus one frozen Dryden gust field per run, (north, east) [m/s] vs altitude.
#[derive(Debug, Clone, PartialEq)]
pub struct WindField {
    pub mean: MeanWind,
    pub turbulence: Turbulence,
    pub seed: u64,
    /// Factor on the mean profile [-] (`wind.scale`).
    pub mean_scale: f64,
    /// Rotation of the mean profile from [`MEAN_WIND_HEADING_DEG`], clockwise seen from above
    /// (North towards East) [rad]: `wind.direction` − 270°.
    pub mean_rotation: f64,
    gust_n: Vec<f64>,
    gust_e: Vec<f64>,
}

impl WindField {
    pub fn new(mean: MeanWind, turbulence: Turbulence, seed: u64) -> WindField {
        let (mut gust_n, mut gust_e) = (Vec::new(), Vec::new());
        if turbulence != Turbulence::None {
            let n = (GUST_TOP / GUST_DH) as usize + 1;
            // One independent stream per component (seed·4 + {0: N, 1: E}).
            let mut rn = Rng::new(seed.wrapping_mul(4));
            let mut re = Rng::new(seed.wrapping_mul(4).wrapping_add(1));
            let (mut xn, mut xe) = (rn.normal(), re.normal());
            for k in 0..n {
                let h = k as f64 * GUST_DH;
                let (l, sigma) = dryden_scale(turbulence, h);
                // Spatial first-order Markov (exact OU) form: x ← a x + √(1 − a²) n, a = e^(−Δh/L).
                if k > 0 {
                    let a = (-GUST_DH / l).exp();
                    let b = (1.0 - a * a).sqrt();
                    xn = a * xn + b * rn.normal();
                    xe = a * xe + b * re.normal();
                }
                gust_n.push(sigma * xn);
                gust_e.push(sigma * xe);
            }
        }
        WindField { mean, turbulence, seed, mean_scale: 1.0, mean_rotation: 0.0, gust_n, gust_e }
    }

    /// The same field with its mean profile scaled by `scale` and blowing towards `heading_deg`
    /// (from North towards East) instead of [`MEAN_WIND_HEADING_DEG`]; the gusts are unchanged.
    pub fn with_mean_scaled_towards(mut self, scale: f64, heading_deg: f64) -> WindField {
        self.mean_scale = scale;
        self.mean_rotation = (heading_deg - MEAN_WIND_HEADING_DEG).to_radians();
        self
    }

    /// The mean wind (north, east) at altitude h [m], scaled and rotated: a heading ψ + δ for a
    /// profile blowing towards ψ (n' = n cos δ − e sin δ, e' = n sin δ + e cos δ).
    pub fn mean_at(&self, h: f64) -> (f64, f64) {
        let (n, e) = mean_wind(self.mean, h);
        let (s, c) = self.mean_rotation.sin_cos();
        (self.mean_scale * (n * c - e * s), self.mean_scale * (n * s + e * c))
    }

    /// (north, east) wind at altitude h [m].
    pub fn at(&self, h: f64) -> (f64, f64) {
        let (mut n, mut e) = self.mean_at(h);
        if !self.gust_n.is_empty() && h.is_finite() {
            let x = (h.max(0.0) / GUST_DH).min((self.gust_n.len() - 1) as f64);
            let i = (x.floor() as usize).min(self.gust_n.len() - 2);
            let f = x - i as f64;
            n += self.gust_n[i] + f * (self.gust_n[i + 1] - self.gust_n[i]);
            e += self.gust_e[i] + f * (self.gust_e[i + 1] - self.gust_e[i]);
        }
        (n, e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_lengths_of_spec_plant_6c() {
        // At 10 m: L_u = 67.4 m, σ_u/σ_w = 1.889; at 100 m: 262.8 m and 1.380.
        for (h, l, ratio) in [(10.0, 67.4, 1.889), (100.0, 262.8, 1.380)] {
            let (lu, su) = dryden_scale(Turbulence::Moderate, h);
            let sw = 0.1 * 30.0 * KT;
            assert!((lu - l).abs() < 0.1, "L_u({h}) = {lu}");
            assert!((su / sw - ratio).abs() < 0.001, "σ ratio({h}) = {}", su / sw);
        }
        assert_eq!(dryden_scale(Turbulence::Severe, 30_000.0).0, 1750.0 * FT);
    }

    #[test]
    fn gust_field_is_reproducible_and_has_the_design_intensity() {
        let a = WindField::new(MeanWind::None, Turbulence::Moderate, 1);
        let b = WindField::new(MeanWind::None, Turbulence::Moderate, 1);
        assert_eq!(a, b);
        assert_ne!(a, WindField::new(MeanWind::None, Turbulence::Moderate, 2));
        // Normalised field: std of gust/σ(h) over 1–20 km ≈ 1 (±15 % at ~30 correlation lengths… use all).
        let (mut s2, mut n) = (0.0, 0);
        for k in (200..4000).step_by(1) {
            let h = k as f64 * GUST_DH;
            let (_, sigma) = dryden_scale(Turbulence::Moderate, h);
            if sigma > 0.5 {
                let (gn, ge) = a.at(h);
                s2 += (gn / sigma).powi(2) + (ge / sigma).powi(2);
                n += 2;
            }
        }
        let std = (s2 / n as f64).sqrt();
        assert!((std - 1.0).abs() < 0.15, "normalised std {std}");
    }

    #[test]
    fn wind_scale_and_direction_rotate_the_mean_profile() {
        let base = WindField::new(MeanWind::KourouDesign, Turbulence::None, 1);
        // Defaults keep the profile exactly (bit for bit).
        let same = base.clone().with_mean_scaled_towards(1.0, MEAN_WIND_HEADING_DEG);
        for h in [0.0, 5_000.0, 12_000.0, 40_000.0] {
            assert_eq!(same.at(h), base.at(h));
        }
        // 30 m/s at 12 km towards the West; towards the North-East at half scale: 15 m/s at 45°.
        let ne = base.clone().with_mean_scaled_towards(0.5, 45.0);
        let (n, e) = ne.at(12_000.0);
        assert!((n - 15.0 * 45f64.to_radians().cos()).abs() < 1e-12 && (e - 15.0 * 45f64.to_radians().sin()).abs() < 1e-12, "{n} {e}");
        // Towards the East: the opposite of the native profile; scale 0: no mean wind.
        let (n, e) = base.clone().with_mean_scaled_towards(1.0, 90.0).at(11_000.0);
        assert!(n.abs() < 1e-12 && (e - 27.5).abs() < 1e-12);
        assert_eq!(base.clone().with_mean_scaled_towards(0.0, 10.0).at(11_000.0), (0.0, 0.0));
        // The gusts are not rotated or scaled: a turbulent field differs from its mean by the same gust.
        let t = WindField::new(MeanWind::KourouDesign, Turbulence::Moderate, 7);
        let t2 = t.clone().with_mean_scaled_towards(2.0, 0.0);
        let g = |w: &WindField, h: f64| (w.at(h).0 - w.mean_at(h).0, w.at(h).1 - w.mean_at(h).1);
        let (a, b) = (g(&t, 3_000.0), g(&t2, 3_000.0));
        assert!((a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12 && a.0.abs() > 1e-3, "{a:?} {b:?}");
        // Kourou at 3 km: 10 + 15·2/9 m/s, here doubled and towards the North.
        let (n, e) = t2.mean_at(3_000.0);
        assert!((n - 2.0 * (10.0 + 15.0 * 2.0 / 9.0)).abs() < 1e-9 && e.abs() < 1e-12, "{n} {e}");
    }

    #[test]
    fn mean_profiles() {
        assert_eq!(mean_wind(MeanWind::CheckCase8Shear, 2032.0), (0.0, 0.0));
        assert_eq!(mean_wind(MeanWind::KourouDesign, 12_000.0), (0.0, -30.0));
        assert_eq!(mean_wind(MeanWind::KourouDesign, 11_000.0), (0.0, -27.5));
    }
}
