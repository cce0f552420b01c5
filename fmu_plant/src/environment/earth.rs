//! The Earth and the frames of the paper's §2.1: WGS84 ellipsoid, ECI ↔ ECEF (eq. 1), geodetic
//! coordinates, the launch-pad and recovery-pad frames (eq. 2) and the attitude angles of eq. (3).
//! Matrices `c_ab` map coordinates in frame b to frame a (rows: a's axes in b).

use nalgebra::{Matrix3, Vector3};

/// WGS84 semi-major axis a [m].
pub const WGS84_A: f64 = 6_378_137.0;
/// WGS84 flattening f [-].
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;
/// WGS84 first eccentricity squared e² = f(2 − f).
pub const WGS84_E2: f64 = WGS84_F * (2.0 - WGS84_F);
/// Earth rotation rate ω_E [rad/s] (WGS84).
pub const OMEGA_EARTH: f64 = 7.292_115e-5;

/// Geodetic position on the WGS84 ellipsoid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geodetic {
    /// Geodetic latitude [rad].
    pub lat: f64,
    /// Longitude [rad].
    pub lon: f64,
    /// Height above the ellipsoid [m].
    pub alt: f64,
}

/// Geodetic → ECEF position [m].
pub fn geodetic_to_ecef(g: Geodetic) -> Vector3<f64> {
    let (sl, cl) = g.lat.sin_cos();
    let n = WGS84_A / (1.0 - WGS84_E2 * sl * sl).sqrt();
    Vector3::new((n + g.alt) * cl * g.lon.cos(), (n + g.alt) * cl * g.lon.sin(), (n * (1.0 - WGS84_E2) + g.alt) * sl)
}

/// ECEF → geodetic (Bowring's iteration on the parametric latitude; converges to < 1e-12 rad
/// in a few passes anywhere outside the Earth's core).
pub fn ecef_to_geodetic(r: &Vector3<f64>) -> Geodetic {
    let p = (r.x * r.x + r.y * r.y).sqrt();
    let lon = r.y.atan2(r.x);
    let b = WGS84_A * (1.0 - WGS84_F);
    let ep2 = WGS84_E2 / (1.0 - WGS84_E2);
    let mut lat = r.z.atan2(p * (1.0 - WGS84_E2));
    for _ in 0..6 {
        let beta = ((1.0 - WGS84_F) * lat.sin()).atan2(lat.cos());
        let next = (r.z + ep2 * b * beta.sin().powi(3)).atan2(p - WGS84_E2 * WGS84_A * beta.cos().powi(3));
        let done = (next - lat).abs() < 1e-14;
        lat = next;
        if done {
            break;
        }
    }
    let (sl, cl) = lat.sin_cos();
    let n = WGS84_A / (1.0 - WGS84_E2 * sl * sl).sqrt();
    let alt = if cl.abs() > 1e-10 { p / cl - n } else { r.z.abs() / sl.abs() - n * (1.0 - WGS84_E2) };
    Geodetic { lat, lon, alt }
}

/// Passive (frame) rotations about x, y, z: R1, R2, R3.
pub fn r1(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c)
}
pub fn r2(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c)
}
pub fn r3(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
}

/// ECI → ECEF at time t, eq. (1), with C_EI(0) = I (the epoch is irrelevant for the benchmark).
pub fn c_ei(t: f64) -> Matrix3<f64> {
    r3(OMEGA_EARTH * t)
}

/// Earth's angular velocity Ω in ECI (and ECEF) [rad/s].
pub fn omega_vec() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, OMEGA_EARTH)
}

/// A pad frame (LP or RP): origin on the ellipsoid point, x along azimuth χ from North towards
/// East, z along the ellipsoid normal (up), y = z × x (≈ West for χ ≈ 0) [P §2.1].
#[derive(Debug, Clone, PartialEq)]
pub struct PadFrame {
    pub origin_ecef: Vector3<f64>,
    /// Rows: the pad axes in ECEF (C_LE of eq. 2).
    pub c_pe: Matrix3<f64>,
}

impl PadFrame {
    pub fn new(site: Geodetic, azimuth: f64) -> PadFrame {
        let (sl, cl) = site.lat.sin_cos();
        let (so, co) = site.lon.sin_cos();
        let north = Vector3::new(-sl * co, -sl * so, cl);
        let east = Vector3::new(-so, co, 0.0);
        let up = Vector3::new(cl * co, cl * so, sl);
        let i = north * azimuth.cos() + east * azimuth.sin();
        let j = up.cross(&i);
        let c_pe = Matrix3::from_rows(&[i.transpose(), j.transpose(), up.transpose()]);
        PadFrame { origin_ecef: geodetic_to_ecef(site), c_pe }
    }

    /// Eq. (2): position and Earth-relative velocity in the pad frame from ECI states at t.
    pub fn from_eci(&self, t: f64, r_i: &Vector3<f64>, v_i: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let cei = c_ei(t);
        let r_e = cei * r_i;
        let v_rel_i = v_i - omega_vec().cross(r_i);
        (self.c_pe * (r_e - self.origin_ecef), self.c_pe * (cei * v_rel_i))
    }

    /// The inverse of eq. (2): ECI position and inertial velocity from pad-frame ones at t.
    pub fn to_eci(&self, t: f64, r_p: &Vector3<f64>, v_p: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let cie = c_ei(t).transpose();
        let r_i = cie * (self.c_pe.transpose() * r_p + self.origin_ecef);
        let v_i = cie * (self.c_pe.transpose() * v_p) + omega_vec().cross(&r_i);
        (r_i, v_i)
    }
}

/// Eq. (3) convention: body-from-pad rotation C_BL = R1(φ)·R2(−θ)·R3(ψ), so that
/// i_B in the pad frame is (cos θ cos ψ, cos θ sin ψ, sin θ).
pub fn c_bl(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    r1(roll) * r2(-pitch) * r3(yaw)
}

/// The angles of eq. (3) from C_BL, with ψ ∈ [−π/2, π/2] and θ ∈ (−π, π] (θ = π: pointing
/// backwards along −i_L, as in the boostback).
pub fn angles_from_c_bl(c: &Matrix3<f64>) -> (f64, f64, f64) {
    let (x, y, z) = (c[(0, 0)], c[(0, 1)], c[(0, 2)]);
    let yaw = if x.abs() < 1e-12 { 0.0 } else { (y / x).atan() };
    let ch = x.signum() * (x * x + y * y).sqrt();
    let ch = if x.abs() < 1e-12 { (x * x + y * y).sqrt() } else { ch };
    let pitch = z.atan2(ch);
    let rest = c * (r2(-pitch) * r3(yaw)).transpose(); // = R1(φ)
    let roll = rest[(1, 2)].atan2(rest[(1, 1)]);
    (roll, pitch, yaw)
}

pub fn deg(x: f64) -> f64 {
    x.to_radians()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kourou() -> Geodetic {
        Geodetic { lat: deg(5.2), lon: deg(-52.8), alt: 0.0 }
    }

    #[test]
    fn kourou_position_and_lp_axes_match_spec_plant_7() {
        let r = geodetic_to_ecef(kourou());
        assert!((r - Vector3::new(3_840_450.930, -5_059_607.250, 574_213.001)).norm() < 1e-3, "{r}");
        let lp = PadFrame::new(kourou(), deg(-0.02));
        let rows = [
            [-0.05507442, 0.07198051, 0.99588434],
            [-0.79651074, -0.60462428, -0.00034763],
            [0.60211083, -0.79325172, 0.09063258],
        ];
        for (i, row) in rows.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                assert!((lp.c_pe[(i, j)] - v).abs() < 1e-8, "C_LE[{i}][{j}] = {} vs {v}", lp.c_pe[(i, j)]);
            }
        }
        // v_I(0) = Ω × r = (368.9524, 280.0501, 0), |v| = 463.200
        let v = omega_vec().cross(&r);
        assert!((v - Vector3::new(368.9524, 280.0501, 0.0)).norm() < 1e-4 && (v.norm() - 463.200).abs() < 1e-3);
    }

    #[test]
    fn geodetic_round_trip() {
        for (lat, lon, alt) in [(5.2, -52.8, 0.0), (45.0, 10.0, 70_000.0), (-89.9, 170.0, 1000.0), (0.0, 0.0, -100.0)] {
            let g = Geodetic { lat: deg(lat), lon: deg(lon), alt };
            let b = ecef_to_geodetic(&geodetic_to_ecef(g));
            assert!((b.lat - g.lat).abs() < 1e-12 && (b.lon - g.lon).abs() < 1e-12 && (b.alt - g.alt).abs() < 1e-6, "{b:?}");
        }
    }

    #[test]
    fn eq3_at_liftoff_and_body_attitude_of_spec_plant_7() {
        let c = c_bl(std::f64::consts::PI, std::f64::consts::FRAC_PI_2, 0.0);
        let want = Matrix3::new(0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0);
        assert!((c - want).abs().max() < 1e-15);
        // C_BI(0) = C_BL · C_LE · C_EI(0)
        let lp = PadFrame::new(kourou(), deg(-0.02));
        let cbi = c * lp.c_pe * c_ei(0.0);
        let rows = [
            [0.60211083, -0.79325172, 0.09063258],
            [0.79651074, 0.60462428, 0.00034763],
            [-0.05507442, 0.07198051, 0.99588434],
        ];
        for (i, row) in rows.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                assert!((cbi[(i, j)] - v).abs() < 1e-8);
            }
        }
        // ω_B(0) = C_BI Ω = (6.609032e-6, 2.53495e-8, 7.262103e-5)
        let w = cbi * omega_vec();
        assert!((w - Vector3::new(6.609032e-6, 2.53495e-8, 7.262103e-5)).norm() < 1e-11, "{w}");
    }

    #[test]
    #[allow(clippy::approx_constant)] // 3.14159: just short of π on purpose (roll and pitch near the wrap)
    fn angles_round_trip_including_the_boostback_attitude() {
        for (r, p, y) in [(3.14159, 1.5, 0.0), (3.0, 3.14159, 0.0), (0.3, -0.4, 0.2), (3.0, 0.5, -0.7), (1.0, 2.5, 0.3)] {
            let (r2_, p2, y2) = angles_from_c_bl(&c_bl(r, p, y));
            assert!((c_bl(r2_, p2, y2) - c_bl(r, p, y)).abs().max() < 1e-12);
            assert!((p2 - p).abs() < 1e-9 && (y2 - y).abs() < 1e-9, "({r},{p},{y}) -> ({r2_},{p2},{y2})");
        }
    }

    #[test]
    fn pad_frame_round_trip_and_origin_at_rest() {
        let lp = PadFrame::new(kourou(), deg(-0.02));
        let (r, v) = lp.to_eci(100.0, &Vector3::new(100.0, -20.0, 5000.0), &Vector3::new(-3.0, 1.0, -50.0));
        let (rp, vp) = lp.from_eci(100.0, &r, &v);
        assert!((rp - Vector3::new(100.0, -20.0, 5000.0)).norm() < 1e-6 && (vp - Vector3::new(-3.0, 1.0, -50.0)).norm() < 1e-9);
        let (r0, v0) = lp.to_eci(0.0, &Vector3::zeros(), &Vector3::zeros());
        assert!((r0 - geodetic_to_ecef(kourou())).norm() < 1e-6 && (v0 - omega_vec().cross(&r0)).norm() < 1e-9);
    }
}
