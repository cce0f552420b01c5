//! Gravitation in ECEF (the paper's eq. 4, g_EGM; no centrifugal term, as for ECI equations of
//! motion). Default: the zonal J2–J4 closed form with WGS84 μ and a (spec/plant.md §6b);
//! option: EGM96 fully normalised spherical harmonics to degree and order 12, read from the
//! FMU's resources/egm96_degree12.gfc.

use nalgebra::Vector3;

/// WGS84 gravitational parameter μ [m³/s²].
pub const MU_WGS84: f64 = 3.986_004_418e14;
/// Zonal coefficients from EGM96 [S: EGM96.gfc; J_n = −√(2n+1)·C̄_n0]: J2, J3, J4 [-].
pub const J2: f64 = 1.082_626_683_6e-3;
pub const J3: f64 = -2.532_656_5e-6;
pub const J4: f64 = -1.619_621_6e-6;

/// Zonal J2–J4 gravitation in ECEF [m/s²]: the gradient of U = μ/r·[1 − Σ J_n (a/r)ⁿ P_n(z/r)]
/// (spec/plant.md §6b closed form), with the planet's μ and a.
pub fn zonal_j2_j4(r: &Vector3<f64>, mu: f64, a: f64, j: [f64; 3]) -> Vector3<f64> {
    let [j2, j3, j4] = j;
    let rn = r.norm();
    let s = r.z / rn;
    let (s2, s3, s4) = (s * s, s * s * s, s * s * s * s);
    let q = a / rn;
    let (p2, p3, p4) = (q * q, q * q * q, q * q * q * q);
    let k = -mu / (rn * rn * rn);
    let fxy = 1.0 + 1.5 * j2 * p2 * (1.0 - 5.0 * s2) + 2.5 * j3 * p3 * (3.0 * s - 7.0 * s3)
        - 15.0 / 8.0 * j4 * p4 * (1.0 - 14.0 * s2 + 21.0 * s4);
    let fz = 1.0 + 1.5 * j2 * p2 * (3.0 - 5.0 * s2) - 5.0 / 8.0 * j4 * p4 * (15.0 - 70.0 * s2 + 63.0 * s4);
    let gz = k * r.z * fz - mu / (rn * rn) * 2.5 * j3 * p3 * (6.0 * s2 - 7.0 * s4 - 0.6);
    Vector3::new(k * r.x * fxy, k * r.y * fxy, gz)
}

/// The benchmark's default: zonal J2–J4 with WGS84 μ and a.
pub fn default_gravity(r: &Vector3<f64>) -> Vector3<f64> {
    zonal_j2_j4(r, MU_WGS84, super::earth::WGS84_A, [J2, J3, J4])
}

/// A fully normalised (4π) spherical-harmonic field.
#[derive(Debug, Clone, PartialEq)]
pub struct SphericalHarmonics {
    pub gm: f64,
    pub radius: f64,
    pub degree: usize,
    /// c[n][m], s[n][m] for 0 ≤ m ≤ n ≤ degree.
    pub c: Vec<Vec<f64>>,
    pub s: Vec<Vec<f64>>,
}

impl SphericalHarmonics {
    /// Parse an ICGEM .gfc file up to `degree`; every coefficient to that degree must be present.
    pub fn from_gfc(text: &str, degree: usize) -> Result<Self, String> {
        let mut gm = None;
        let mut radius = None;
        let mut c = vec![vec![f64::NAN; degree + 1]; degree + 1];
        let mut s = c.clone();
        let mut in_body = false;
        for (ln, line) in text.lines().enumerate() {
            let f: Vec<&str> = line.split_whitespace().collect();
            if !in_body {
                match f.first().copied() {
                    Some("earth_gravity_constant") => gm = f.get(1).and_then(|x| x.parse::<f64>().ok()),
                    Some("radius") => radius = f.get(1).and_then(|x| x.parse::<f64>().ok()),
                    Some("end_of_head") => in_body = true,
                    _ => {}
                }
                continue;
            }
            if f.first() != Some(&"gfc") {
                continue;
            }
            let bad = || format!("gravity file line {}: malformed gfc record '{line}'", ln + 1);
            if f.len() < 5 {
                return Err(bad());
            }
            let n: usize = f[1].parse().map_err(|_| bad())?;
            let m: usize = f[2].parse().map_err(|_| bad())?;
            let (cv, sv): (f64, f64) = (f[3].parse().map_err(|_| bad())?, f[4].parse().map_err(|_| bad())?);
            if m > n || !cv.is_finite() || !sv.is_finite() {
                return Err(bad());
            }
            if n <= degree {
                c[n][m] = cv;
                s[n][m] = sv;
            }
        }
        let gm = gm.filter(|g| *g > 0.0).ok_or("gravity file: no valid earth_gravity_constant in the header")?;
        let radius = radius.filter(|r| *r > 0.0).ok_or("gravity file: no valid radius in the header")?;
        for n in 0..=degree {
            for m in 0..=n {
                if n == 1 && c[n][m].is_nan() {
                    c[n][m] = 0.0; // degree 1 vanishes in a CG-centred frame and is often omitted
                    s[n][m] = 0.0;
                }
                if c[n][m].is_nan() {
                    return Err(format!("gravity file: coefficient ({n}, {m}) missing"));
                }
            }
        }
        Ok(SphericalHarmonics { gm, radius, degree, c, s })
    }

    /// Gravitation in ECEF [m/s²] (eq. 4's g_EGM), from the gradient of
    /// U = GM/r Σ (R/r)ⁿ P̄_nm(sin φ)(C̄_nm cos mλ + S̄_nm sin mλ), φ geocentric latitude.
    pub fn acceleration(&self, r: &Vector3<f64>) -> Vector3<f64> {
        let nmax = self.degree;
        let rn = r.norm();
        let p = (r.x * r.x + r.y * r.y).sqrt();
        let (sphi, cphi) = (r.z / rn, p / rn);
        let lam = r.y.atan2(r.x);
        // Fully normalised associated Legendre functions P̄[n][m](sin φ), m ≤ n + 1.
        let mut pb = vec![vec![0.0; nmax + 2]; nmax + 2];
        pb[0][0] = 1.0;
        for m in 1..=nmax + 1 {
            let k = if m == 1 { 3.0f64.sqrt() } else { ((2 * m + 1) as f64 / (2 * m) as f64).sqrt() };
            pb[m][m] = k * cphi * pb[m - 1][m - 1];
        }
        for m in 0..=nmax {
            if m < nmax + 1 {
                pb[m + 1][m] = ((2 * m + 3) as f64).sqrt() * sphi * pb[m][m];
            }
            for n in m + 2..=nmax + 1 {
                let (nf, mf) = (n as f64, m as f64);
                let a = ((2.0 * nf - 1.0) * (2.0 * nf + 1.0) / ((nf - mf) * (nf + mf))).sqrt();
                let b = ((2.0 * nf + 1.0) * (nf + mf - 1.0) * (nf - mf - 1.0) / ((nf - mf) * (nf + mf) * (2.0 * nf - 3.0))).sqrt();
                pb[n][m] = a * sphi * pb[n - 1][m] - b * pb[n - 2][m];
            }
        }
        let (mut du_dr, mut du_dphi, mut du_dlam) = (0.0, 0.0, 0.0);
        let q = self.radius / rn;
        let mut qn = 1.0;
        for n in 0..=nmax {
            if n > 0 {
                qn *= q;
            }
            for m in 0..=n {
                let (sm, cm) = (m as f64 * lam).sin_cos();
                let trig = self.c[n][m] * cm + self.s[n][m] * sm;
                let dtrig = m as f64 * (-self.c[n][m] * sm + self.s[n][m] * cm);
                let k = if m == 0 { 0.5 } else { 1.0 };
                let dp = (k * ((n - m) * (n + m + 1)) as f64).sqrt() * pb[n][m + 1] - m as f64 * sphi / cphi * pb[n][m];
                du_dr -= (n + 1) as f64 * qn * pb[n][m] * trig;
                du_dphi += qn * dp * trig;
                du_dlam += qn * pb[n][m] * dtrig;
            }
        }
        let g0 = self.gm / rn;
        let (gr, gn, ge) = (g0 * du_dr / rn, g0 * du_dphi / rn, g0 * du_dlam / (rn * cphi));
        let (sl, cl) = lam.sin_cos();
        let e_r = Vector3::new(cphi * cl, cphi * sl, sphi);
        let e_n = Vector3::new(-sphi * cl, -sphi * sl, cphi);
        let e_e = Vector3::new(-sl, cl, 0.0);
        e_r * gr + e_n * gn + e_e * ge
    }
}

#[cfg(test)]
mod tests {
    use super::super::earth::{Geodetic, OMEGA_EARTH, PadFrame, WGS84_A, geodetic_to_ecef, omega_vec};
    use super::*;

    fn at(lat: f64, lon: f64, alt: f64) -> Vector3<f64> {
        geodetic_to_ecef(Geodetic { lat: lat.to_radians(), lon: lon.to_radians(), alt })
    }

    fn egm96() -> SphericalHarmonics {
        let text = include_str!("../../resources/egm96_degree12.gfc");
        SphericalHarmonics::from_gfc(text, 12).unwrap()
    }

    /// spec/plant.md §6b reference values (independent Python evaluator).
    #[test]
    fn zonal_reference_values() {
        let cases = [
            ((5.2, -52.8, 0.0), [J2, J3, J4], Vector3::new(-5.909499, 7.785478, -0.886483)),
            ((5.2, -52.8, 0.0), [J2, 0.0, 0.0], Vector3::new(-5.909493, 7.785470, -0.886436)),
            ((5.2, -52.8, 0.0), [0.0, 0.0, 0.0], Vector3::new(-5.900299, 7.773357, -0.882196)),
            ((5.2, -52.8, 50e3), [J2, J3, J4], Vector3::new(-5.817780, 7.664642, -0.872725)),
            ((5.8, -52.8, 70e3), [J2, J3, J4], Vector3::new(-5.775922, 7.609497, -0.967067)),
            ((0.0, 0.0, 0.0), [J2, J3, J4], Vector3::new(-9.814227, 0.0, -0.000037)),
            ((45.0, 0.0, 0.0), [J2, J3, J4], Vector3::new(-6.958074, 0.0, -6.934002)),
        ];
        for ((lat, lon, alt), j, want) in cases {
            let g = zonal_j2_j4(&at(lat, lon, alt), MU_WGS84, WGS84_A, j);
            assert!((g - want).abs().max() < 1.5e-6, "({lat}, {lon}, {alt}) {j:?}: {g} vs {want}");
        }
    }

    /// Gravitation + centrifugal ≈ Somigliana normal gravity (boule 0.6.0 WGS84), to within the
    /// difference between EGM96's and the normal field's zonal terms (spec/plant.md §6b: ≤ 2.4e-4).
    #[test]
    fn normal_gravity_of_the_ellipsoid() {
        for (lat, alt, want) in [(0.0, 0.0, 9.78032534), (5.2, 0.0, 9.78074946), (5.2, 10e3, 9.74994434), (5.2, 50e3, 9.62815876),
                                 (5.2, 72e3, 9.56214072), (45.0, 0.0, 9.80619777), (89.999, 0.0, 9.83218494)] {
            let r = at(lat, 10.0, alt);
            let w = omega_vec();
            let g = default_gravity(&r) - w.cross(&w.cross(&r));
            assert!((g.norm() - want).abs() < 2.4e-4, "lat {lat} alt {alt}: {} vs {want}", g.norm());
        }
        let _ = OMEGA_EARTH;
    }

    #[test]
    fn egm96_zonal_part_equals_the_closed_form() {
        let mut h = egm96();
        for n in 0..=12 {
            for m in 1..=n {
                h.c[n][m] = 0.0;
                h.s[n][m] = 0.0;
            }
        }
        for n in 5..=12 {
            h.c[n][0] = 0.0;
        }
        let j: Vec<f64> = (2..=4).map(|n| -((2 * n + 1) as f64).sqrt() * h.c[n][0]).collect();
        for (lat, lon, alt) in [(5.2, -52.8, 0.0), (45.0, 30.0, 20e3), (-60.0, 100.0, 70e3)] {
            let r = at(lat, lon, alt);
            let a = h.acceleration(&r);
            let b = zonal_j2_j4(&r, h.gm, h.radius, [j[0], j[1], j[2]]);
            assert!((a - b).norm() < 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn egm96_degree12_magnitude_and_north_at_kourou() {
        let r = at(5.2, -52.8, 0.0);
        let g = egm96().acceleration(&r);
        // spec/plant.md §6b: 12×12 |g| = 9.814038, north component 0.002933.
        assert!((g.norm() - 9.814038).abs() < 2e-6, "{}", g.norm());
        let lp = PadFrame::new(Geodetic { lat: 5.2f64.to_radians(), lon: (-52.8f64).to_radians(), alt: 0.0 }, 0.0);
        let north = (lp.c_pe * g).x;
        assert!((north - 0.002933).abs() < 2e-6, "{north}");
    }

    #[test]
    fn malformed_gravity_files_are_refused() {
        assert!(SphericalHarmonics::from_gfc("end_of_head\ngfc 2 0 x 0", 2).is_err());
        assert!(SphericalHarmonics::from_gfc("radius 1\nend_of_head\ngfc 0 0 1 0", 2).is_err());
        let text = include_str!("../../resources/egm96_degree12.gfc");
        assert!(SphericalHarmonics::from_gfc(text, 13).is_err(), "degree 13 is not in the file");
    }
}
