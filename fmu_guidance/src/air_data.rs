//! Wind from air data (issue #12, spec/descendo.md §16): the onboard drag model needs the
//! air-relative velocity, and the guidance knows only the navigated Earth-relative one. An air-data
//! system gives the flow direction in body axes (angle of attack α and sideslip β) and the Mach
//! number; with the body attitude they give the air-relative velocity v_a, and the wind is
//! w = v − v_a. Its magnitude comes from the navigated vertical speed, taking the wind horizontal
//! (w_z = 0, the usual air-data assumption; it needs no onboard temperature model), or from Mach
//! times the onboard speed of sound where the flow is nearly horizontal. A first-order low-pass
//! smooths the gusts. No plant truth: only the sensor outputs RlvPlant gives (DESIGN.md §4).

use crate::onboard;

/// Air data and attitude as the plant's sensors give them (`mach`, `alpha`, `beta` [rad]; `roll`,
/// `pitch`, `yaw` [rad] relative to the LP frame, eq. 3), and the 1σ error of the flow angles
/// the onboard software assumes for them (`angle_sigma` [rad]: 0 for the plant's truth outputs,
/// the air-data class's figure for the sensed ones).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirData {
    pub mach: f64,
    pub alpha: f64,
    pub beta: f64,
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    pub angle_sigma: f64,
}

/// The 1σ flow-angle error [rad] of the sensed air data: the class's per-run bias and its
/// per-sample noise together (`fmu_plant`'s BASE_FIRST_AIR_DATA, the one source of both).
pub fn sensed_angle_sigma() -> f64 {
    let c = fmu_plant::sensors::air_data::BASE_FIRST_AIR_DATA;
    c.angle_bias.hypot(c.angle_noise)
}

/// Below this Mach number the air data are not used (at rest, or the inputs not connected, when
/// they keep their start value 0) [-]. Assumed: 0.05 ≈ 17 m/s of airspeed, where the flow angles
/// are still well defined.
pub const MIN_MACH: f64 = 0.05;
/// Where the flow is closer to horizontal than this (|v̂_a,z| below it) the magnitude comes from
/// Mach and the onboard speed of sound instead of the vertical speed [-]. Assumed: 0.3 (17° above
/// the horizon), where an error in the flow angle changes v_z / v̂_z by under 4 % per degree.
pub const MIN_FLOW_VERTICAL: f64 = 0.3;
/// Time constant of the low-pass [s]. Assumed: 2 s smooths Dryden gusts (scale length ≈ 530 m
/// above 600 m, crossed in about 2 s at the descent's 250 m/s) and follows the mean profile, which
/// changes over kilometres of altitude (≥ 4 s of descent).
pub const FILTER_TAU_S: f64 = 2.0;
/// The prior 1σ of the horizontal wind per axis [m/s] against which an air-data sample is
/// weighed. Assumed: 10 m/s, the Kourou mean wind below 10 km (spec/plant.md's W2 profile: 10 m/s
/// at the ground, 30 m/s at 12 km) with the moderate Dryden gusts on it.
pub const WIND_PRIOR_SIGMA_M_S: f64 = 10.0;

/// The rows of C_BL = R1(φ) R2(−θ) R3(ψ) (eq. 3; the plant's convention): body axes in LP axes.
pub fn c_bl(roll: f64, pitch: f64, yaw: f64) -> [[f64; 3]; 3] {
    let (sf, cf) = roll.sin_cos();
    let (st, ct) = pitch.sin_cos();
    let (sp, cp) = yaw.sin_cos();
    // R2(−θ) R3(ψ)
    let a = [[ct * cp, ct * sp, st], [-sp, cp, 0.0], [-st * cp, -st * sp, ct]];
    // R1(φ) · a
    [a[0], std::array::from_fn(|j| cf * a[1][j] + sf * a[2][j]), std::array::from_fn(|j| -sf * a[1][j] + cf * a[2][j])]
}

/// The unit air-relative velocity in RP axes from α, β and the attitude (`c_lr`: RP → LP).
pub fn flow_direction_rp(a: &AirData, c_lr: &[[f64; 3]; 3]) -> [f64; 3] {
    // eq. (8) inverted: v̂_b = (cos α cos β, sin β, sin α cos β)
    let vb = [a.alpha.cos() * a.beta.cos(), a.beta.sin(), a.alpha.sin() * a.beta.cos()];
    let v_lp = onboard::apply_transposed(&c_bl(a.roll, a.pitch, a.yaw), &vb);
    onboard::apply_transposed(c_lr, &v_lp)
}

/// One wind sample [m/s, RP frame, horizontal] from the navigated velocity `v_rp`, air data, the
/// RP → LP rotation and the height of the pad plus the stage's height above it (for the speed of
/// sound); None where the air data do not define it.
pub fn wind_sample(v_rp: &[f64; 3], a: &AirData, c_lr: &[[f64; 3]; 3], altitude: f64) -> Option<[f64; 3]> {
    if !(a.mach > MIN_MACH) || ![a.alpha, a.beta, a.roll, a.pitch, a.yaw].iter().all(|x| x.is_finite()) {
        return None;
    }
    let u = flow_direction_rp(a, c_lr);
    let speed = if u[2].abs() >= MIN_FLOW_VERTICAL { v_rp[2] / u[2] } else { a.mach * onboard::speed_of_sound(altitude) };
    if !(speed > 0.0) {
        return None;
    }
    let k = sample_weight(speed, a.angle_sigma);
    Some([k * (v_rp[0] - speed * u[0]), k * (v_rp[1] - speed * u[1]), 0.0])
}

/// The weight of an air-data wind sample, k = σ_w² / (σ_w² + (V σ_a)²): the minimum-variance
/// blend of the sample with the prior of zero wind (WIND_PRIOR_SIGMA_M_S), an error σ_a [rad] of
/// the flow angles being worth V σ_a [m/s] of wind across a flow of V [m/s]. A flow-angle bias
/// of degrees at hundreds of m/s is tens of m/s of false wind, more than the wind itself: its
/// sample is shrunk towards no wind (no air data: no wind estimate, the landing still flown);
/// exact air data (σ_a = 0) have weight 1.
pub fn sample_weight(air_speed: f64, angle_sigma: f64) -> f64 {
    let prior = WIND_PRIOR_SIGMA_M_S * WIND_PRIOR_SIGMA_M_S;
    let e = air_speed * angle_sigma;
    prior / (prior + e * e)
}

/// The low-passed wind estimate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WindEstimate {
    pub wind: [f64; 3],
    pub initialised: bool,
}

impl WindEstimate {
    /// Take one sample over a step of `h` seconds (the first sample initialises the estimate; none
    /// keeps it).
    pub fn update(&mut self, sample: Option<[f64; 3]>, h: f64) {
        let Some(w) = sample else { return };
        if !self.initialised {
            (self.wind, self.initialised) = (w, true);
            return;
        }
        let k = (h / FILTER_TAU_S).clamp(0.0, 1.0);
        for i in 0..3 {
            self.wind[i] += k * (w[i] - self.wind[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plant's α, β and Mach for an air-relative velocity in LP axes (eqs. 7–8), computed
    /// here from the rotation matrices written out independently.
    fn sensed(v_air_lp: [f64; 3], roll: f64, pitch: f64, yaw: f64, sound: f64) -> AirData {
        let r1 = |a: f64| [[1.0, 0.0, 0.0], [0.0, a.cos(), a.sin()], [0.0, -a.sin(), a.cos()]];
        let r2 = |a: f64| [[a.cos(), 0.0, -a.sin()], [0.0, 1.0, 0.0], [a.sin(), 0.0, a.cos()]];
        let r3 = |a: f64| [[a.cos(), a.sin(), 0.0], [-a.sin(), a.cos(), 0.0], [0.0, 0.0, 1.0]];
        let mul = |a: [[f64; 3]; 3], b: [[f64; 3]; 3]| -> [[f64; 3]; 3] { std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum())) };
        let c = mul(r1(roll), mul(r2(-pitch), r3(yaw)));
        let vb: [f64; 3] = std::array::from_fn(|i| (0..3).map(|j| c[i][j] * v_air_lp[j]).sum());
        let n = (vb[0] * vb[0] + vb[1] * vb[1] + vb[2] * vb[2]).sqrt();
        AirData { mach: n / sound, alpha: vb[2].atan2(vb[0]), beta: (vb[1] / n).asin(), roll, pitch, yaw, angle_sigma: 0.0 }
    }

    #[test]
    fn c_bl_first_row_is_the_body_axis_of_eq_3() {
        let c = c_bl(0.3, 1.1, -0.2);
        let want = [1.1f64.cos() * (-0.2f64).cos(), 1.1f64.cos() * (-0.2f64).sin(), 1.1f64.sin()];
        for i in 0..3 {
            assert!((c[0][i] - want[i]).abs() < 1e-15);
        }
    }

    #[test]
    fn the_wind_is_recovered_from_alpha_beta_and_the_attitude() {
        let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let sound = onboard::speed_of_sound(3000.0);
        // descending base first at 120 m/s, tilted, in a 12 m/s wind towards the north-west
        let (v, w) = ([8.0, -3.0, -120.0], [-8.5, 8.5, 0.0]);
        let va = [v[0] - w[0], v[1] - w[1], v[2] - w[2]];
        let a = sensed(va, 3.0, -1.4, 0.2, sound);
        let got = wind_sample(&v, &a, &id, 3000.0).unwrap();
        assert!((got[0] - w[0]).abs() < 1e-9 && (got[1] - w[1]).abs() < 1e-9 && got[2] == 0.0, "{got:?}");
        // RP axes rotated from LP (a downrange pad): the same wind, in RP axes
        let ang = 3f64.to_radians();
        let c_lr = [[ang.cos(), 0.0, ang.sin()], [0.0, 1.0, 0.0], [-ang.sin(), 0.0, ang.cos()]];
        let to_lp = |x: [f64; 3]| -> [f64; 3] { std::array::from_fn(|i| (0..3).map(|j| c_lr[i][j] * x[j]).sum()) };
        let a = sensed(to_lp(va), 3.0, -1.4, 0.2, sound);
        let got = wind_sample(&v, &a, &c_lr, 3000.0).unwrap();
        assert!((got[0] - w[0]).abs() < 1e-9 && (got[1] - w[1]).abs() < 1e-9, "{got:?}");
        // a nearly horizontal flow: the magnitude from Mach instead
        let (v, w) = ([200.0, 10.0, -20.0], [5.0, -15.0, 0.0]);
        let va = [v[0] - w[0], v[1] - w[1], v[2] - w[2]];
        let got = wind_sample(&v, &sensed(va, 0.0, 0.1, 0.0, sound), &id, 3000.0).unwrap();
        assert!((got[0] - w[0]).abs() < 1e-9 && (got[1] - w[1]).abs() < 1e-9, "{got:?}");
        // no air data: nothing
        assert_eq!(wind_sample(&v, &AirData { mach: 0.0, alpha: 0.0, beta: 0.0, roll: 0.0, pitch: 0.0, yaw: 0.0, angle_sigma: 0.0 }, &id, 0.0), None);
    }

    #[test]
    fn the_low_pass_settles_on_a_steady_wind_with_its_time_constant() {
        let mut e = WindEstimate::default();
        e.update(Some([10.0, 0.0, 0.0]), 0.01);
        assert_eq!(e.wind, [10.0, 0.0, 0.0]);
        for _ in 0..200 {
            e.update(Some([0.0, 4.0, 0.0]), 0.01);
        }
        // after 2 s = one time constant: e^-1 of the step left
        assert!((e.wind[0] - 10.0 * (-1.0f64).exp()).abs() < 0.02 && (e.wind[1] - 4.0 * (1.0 - (-1.0f64).exp())).abs() < 0.01, "{:?}", e.wind);
        e.update(None, 0.01);
        assert!(e.initialised);
    }
}
