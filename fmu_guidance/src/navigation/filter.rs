//! The error-state Kalman filter that blends the strapdown solution with the GNSS fixes and the
//! radar altimeter (Groves 2013, §14.2 and §16.3; Sola, "Quaternion kinematics for the
//! error-state Kalman filter", 2017, §7). Eighteen error states, ECEF:
//!
//!   δr, δv, φ (attitude, C_EB = (I + [φ×]) Ĉ_EB), δb_a, δb_g (accelerometer and gyro biases),
//!   δb_n (the GNSS position error, a first-order Markov process of the receiver's σ and τ),
//!
//! propagated with Φ = I + F dt + (F dt)²/2 of
//!
//!   δṙ = δv,  δv̇ = Γ δr − 2[Ω×] δv − [f_E×] φ − Ĉ δb_a,  φ̇ = −[Ω×] φ − Ĉ δb_g,
//!   δḃ_a = −δb_a/τ_a,  δḃ_g = −δb_g/τ_g,  δḃ_n = −δb_n/τ_n,
//!
//! Γ the gravity gradient (μ/r³)(3 r̂ r̂ᵀ − I) with the centrifugal −[Ω×]². Updates in Joseph
//! form, each gated by its innovation's χ² (a fix that disagrees beyond the gate is refused).

use super::strapdown::{Kinematics, omega_e};
use fmu_plant::environment::gravity::MU_WGS84;
use nalgebra::{Matrix3, SMatrix, SVector, UnitQuaternion, Vector3};

pub const N: usize = 18;
pub type Covariance = SMatrix<f64, N, N>;
pub type ErrorState = SVector<f64, N>;
const R: usize = 0;
const V: usize = 3;
const PHI: usize = 6;
const BA: usize = 9;
const BG: usize = 12;
const BN: usize = 15;

/// What the filter assumes of its sensors (1σ): the data-sheet figures of the vehicle's own
/// hardware class, which it knows; the plant's sensors may err differently.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorModel {
    /// Accelerometer white-noise density [m/s/√s], bias [m/s²] and its correlation time [s].
    pub accel_noise: f64,
    pub accel_bias: f64,
    pub accel_bias_tau: f64,
    /// Gyro white-noise density [rad/√s], bias [rad/s], correlation time [s].
    pub gyro_noise: f64,
    pub gyro_bias: f64,
    pub gyro_bias_tau: f64,
    /// GNSS position error per horizontal axis and vertical at the reference station [m], its
    /// growth with the baseline [m/m], its correlation time [s]; the velocity error [m/s].
    pub gnss_horizontal: f64,
    pub gnss_vertical: f64,
    pub gnss_ppm: f64,
    pub gnss_tau: f64,
    pub gnss_velocity: f64,
    /// Radar altimeter noise floor [m] and fraction of the height [-].
    pub radar_sigma: f64,
    pub radar_fraction: f64,
}

/// The χ² gate of a GNSS fix (position and velocity) at 99.9 % for six degrees of freedom.
pub const GATE_CHI2_6DOF: f64 = 22.46;
/// The χ² gate of a scalar update at 99.9 % (10.83).
pub const GATE_CHI2_1DOF: f64 = 10.83;

/// The white part of a GNSS position fix's error (1σ) [m]: the receiver's error is the Markov
/// state δb_n; these 5 mm keep the innovation covariance regular (half the RTK class's floor,
/// a fifth of the Markov part's σ at the baselines flown).
pub const GNSS_POSITION_WHITE_M: f64 = 0.005;

/// Why an update was refused.
#[derive(Debug, Clone, PartialEq)]
pub enum Refusal {
    NotFinite,
    Gate { chi2: f64, limit: f64 },
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The navigation filter: the strapdown solution, the bias estimates and the error covariance.
#[derive(Debug, Clone, PartialEq)]
pub struct Filter {
    pub k: Kinematics,
    pub b_a: Vector3<f64>,
    pub b_g: Vector3<f64>,
    /// The estimated GNSS position error (ECEF) [m].
    pub b_n: Vector3<f64>,
    pub p: Covariance,
    pub model: SensorModel,
    /// The local level's up (ECEF) at the pad, for the GNSS error's vertical axis.
    pub up: Vector3<f64>,
    /// The GNSS reference station (ECEF) [m]: the recovery pad, the baseline's other end.
    pub station: Vector3<f64>,
}

impl Filter {
    /// A filter at the given kinematics with the initial σ of position, velocity and attitude.
    pub fn new(k: Kinematics, model: SensorModel, up: Vector3<f64>, station: Vector3<f64>, sigma_r: f64, sigma_v: f64, sigma_att: f64) -> Filter {
        let mut p = Covariance::zeros();
        for i in 0..3 {
            p[(R + i, R + i)] = sigma_r * sigma_r;
            p[(V + i, V + i)] = sigma_v * sigma_v;
            p[(PHI + i, PHI + i)] = sigma_att * sigma_att;
            p[(BA + i, BA + i)] = model.accel_bias.powi(2);
            p[(BG + i, BG + i)] = model.gyro_bias.powi(2);
        }
        let gn = gnss_error_covariance(&model, &up, (k.r - station).norm());
        p.fixed_view_mut::<3, 3>(BN, BN).copy_from(&gn);
        Filter { k, b_a: Vector3::zeros(), b_g: Vector3::zeros(), b_n: Vector3::zeros(), p, model, up, station }
    }

    /// One IMU interval: the strapdown equations with the bias-corrected readings, and the
    /// covariance through Φ with the process noise of the sensor model.
    pub fn propagate(&mut self, f_b_measured: &Vector3<f64>, w_b_measured: &Vector3<f64>, dt: f64) {
        if dt <= 0.0 {
            return;
        }
        let f_b = f_b_measured - self.b_a;
        let w_b = w_b_measured - self.b_g;
        let c = self.k.q_eb.to_rotation_matrix().into_inner();
        let f_e = c * f_b;
        let r = self.k.r;
        let rn = r.norm();
        let u = r / rn;
        let w = skew(&omega_e());
        let gradient = (3.0 * u * u.transpose() - Matrix3::identity()) * (MU_WGS84 / rn.powi(3)) - w * w;
        let m = &self.model;
        let mut f = Covariance::zeros();
        f.fixed_view_mut::<3, 3>(R, V).copy_from(&Matrix3::identity());
        f.fixed_view_mut::<3, 3>(V, R).copy_from(&gradient);
        f.fixed_view_mut::<3, 3>(V, V).copy_from(&(-2.0 * w));
        f.fixed_view_mut::<3, 3>(V, PHI).copy_from(&(-skew(&f_e)));
        f.fixed_view_mut::<3, 3>(V, BA).copy_from(&(-c));
        f.fixed_view_mut::<3, 3>(PHI, PHI).copy_from(&(-w));
        f.fixed_view_mut::<3, 3>(PHI, BG).copy_from(&(-c));
        for i in 0..3 {
            f[(BA + i, BA + i)] = -1.0 / m.accel_bias_tau;
            f[(BG + i, BG + i)] = -1.0 / m.gyro_bias_tau;
            f[(BN + i, BN + i)] = -1.0 / m.gnss_tau;
        }
        let fd = f * dt;
        let phi = Covariance::identity() + fd + fd * fd * 0.5;
        let mut q = Covariance::zeros();
        for i in 0..3 {
            q[(V + i, V + i)] = m.accel_noise.powi(2) * dt;
            q[(PHI + i, PHI + i)] = m.gyro_noise.powi(2) * dt;
            q[(BA + i, BA + i)] = 2.0 * m.accel_bias.powi(2) / m.accel_bias_tau * dt;
            q[(BG + i, BG + i)] = 2.0 * m.gyro_bias.powi(2) / m.gyro_bias_tau * dt;
        }
        let gn = gnss_error_covariance(m, &self.up, (self.k.r - self.station).norm()) * (2.0 / m.gnss_tau * dt);
        q.fixed_view_mut::<3, 3>(BN, BN).copy_from(&gn);
        self.p = phi * self.p * phi.transpose() + q;
        self.p = (self.p + self.p.transpose()) * 0.5;
        self.k = self.k.advance(&f_b, &w_b, dt);
        self.b_n *= (-dt / m.gnss_tau).exp();
    }

    /// A GNSS fix (ECEF position and velocity) compared with the navigated state `at_epoch`
    /// (the solution at the fix's epoch: the receiver's latency), applied now.
    pub fn gnss_update(&mut self, r_fix: &Vector3<f64>, v_fix: &Vector3<f64>, at_epoch: &Kinematics) -> Result<f64, Refusal> {
        if !(r_fix.iter().chain(v_fix.iter()).all(|x| x.is_finite())) {
            return Err(Refusal::NotFinite);
        }
        let mut h = SMatrix::<f64, 6, N>::zeros();
        h.fixed_view_mut::<3, 3>(0, R).copy_from(&Matrix3::identity());
        h.fixed_view_mut::<3, 3>(0, BN).copy_from(&Matrix3::identity());
        h.fixed_view_mut::<3, 3>(3, V).copy_from(&Matrix3::identity());
        let dr = r_fix - (at_epoch.r + self.b_n);
        let dv = v_fix - at_epoch.v;
        let y = SVector::<f64, 6>::new(dr.x, dr.y, dr.z, dv.x, dv.y, dv.z);
        let mut rm = SMatrix::<f64, 6, 6>::zeros();
        for i in 0..3 {
            rm[(i, i)] = GNSS_POSITION_WHITE_M.powi(2);
            rm[(3 + i, 3 + i)] = self.model.gnss_velocity.powi(2);
        }
        self.update(&h, &y, &rm, GATE_CHI2_6DOF)
    }

    /// A radar-altimeter height above the ground h (the ground at geodetic altitude `ground_alt`).
    pub fn radar_update(&mut self, height: f64, ground_alt: f64) -> Result<f64, Refusal> {
        if !height.is_finite() {
            return Err(Refusal::NotFinite);
        }
        let g = fmu_plant::environment::earth::ecef_to_geodetic(&self.k.r);
        let (sl, cl) = g.lat.sin_cos();
        let normal = Vector3::new(cl * g.lon.cos(), cl * g.lon.sin(), sl);
        let mut h = SMatrix::<f64, 1, N>::zeros();
        h.fixed_view_mut::<1, 3>(0, R).copy_from(&normal.transpose());
        let predicted = g.alt - ground_alt;
        let sigma = self.model.radar_sigma.max(self.model.radar_fraction * predicted.abs());
        let y = SVector::<f64, 1>::new(height - predicted);
        let rm = SMatrix::<f64, 1, 1>::new(sigma * sigma);
        self.update(&h, &y, &rm, GATE_CHI2_1DOF)
    }

    /// The Kalman update of the error state and its injection into the solution (Joseph form).
    /// Returns the innovation's χ²; refuses (changing nothing) beyond the gate.
    fn update<const M: usize>(&mut self, h: &SMatrix<f64, M, N>, y: &SVector<f64, M>, rm: &SMatrix<f64, M, M>, gate: f64) -> Result<f64, Refusal> {
        let s = h * self.p * h.transpose() + rm;
        let Some(s_inv) = s.try_inverse() else {
            return Err(Refusal::NotFinite);
        };
        let chi2 = (y.transpose() * s_inv * y)[(0, 0)];
        if !chi2.is_finite() {
            return Err(Refusal::NotFinite);
        }
        if chi2 > gate {
            return Err(Refusal::Gate { chi2, limit: gate });
        }
        let k = self.p * h.transpose() * s_inv;
        let dx: ErrorState = k * y;
        let ikh = Covariance::identity() - k * h;
        self.p = ikh * self.p * ikh.transpose() + k * rm * k.transpose();
        self.p = (self.p + self.p.transpose()) * 0.5;
        self.inject(&dx);
        Ok(chi2)
    }

    fn inject(&mut self, dx: &ErrorState) {
        let v3 = |i: usize| Vector3::new(dx[i], dx[i + 1], dx[i + 2]);
        self.k.r += v3(R);
        self.k.v += v3(V);
        self.k.q_eb = UnitQuaternion::from_scaled_axis(v3(PHI)) * self.k.q_eb;
        self.b_a += v3(BA);
        self.b_g += v3(BG);
        self.b_n += v3(BN);
    }

    /// Re-initialise position and velocity (ECEF) with the given 1σ, their correlations with
    /// the other states dropped: the filter's way back after it has refused the fixes for long
    /// (Navigator's reset).
    pub fn reset_position_velocity(&mut self, r: &Vector3<f64>, v: &Vector3<f64>, sigma_r: f64, sigma_v: f64) {
        self.k.r = *r;
        self.k.v = *v;
        for i in 0..6 {
            for j in 0..N {
                self.p[(i, j)] = 0.0;
                self.p[(j, i)] = 0.0;
            }
        }
        for i in 0..3 {
            self.p[(R + i, R + i)] = sigma_r * sigma_r;
            self.p[(V + i, V + i)] = sigma_v * sigma_v;
        }
    }

    /// 1σ of the position, velocity and attitude errors [m, m/s, rad] (root of each block's trace).
    pub fn sigmas(&self) -> (f64, f64, f64) {
        let tr = |i: usize| (self.p[(i, i)] + self.p[(i + 1, i + 1)] + self.p[(i + 2, i + 2)]).sqrt();
        (tr(R), tr(V), tr(PHI))
    }

    /// The position block of the covariance.
    pub fn position_covariance(&self) -> Matrix3<f64> {
        self.p.fixed_view::<3, 3>(R, R).into_owned()
    }
}

/// The GNSS position error's covariance in ECEF at a baseline of `baseline` [m] from the
/// reference station: σ_h² across the local level, σ_v² along `up`, each σ = σ₀ + ppm · baseline.
/// (The Markov process's σ then changes along the flight; its process noise 2σ²/τ at the current
/// baseline follows it within a correlation time.)
fn gnss_error_covariance(m: &SensorModel, up: &Vector3<f64>, baseline: f64) -> Matrix3<f64> {
    let uu = up * up.transpose();
    let grow = m.gnss_ppm * baseline;
    (Matrix3::identity() - uu) * (m.gnss_horizontal + grow).powi(2) + uu * (m.gnss_vertical + grow).powi(2)
}
