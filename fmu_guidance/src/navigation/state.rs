//! The navigation in an FMU state: every value of the filter, the solution's history and the
//! refusal episodes, written in order and checked on reading (a restored state continues the
//! same navigation).

use super::Navigator;
use super::filter::{Covariance, Filter, N, SensorModel};
use super::strapdown::Kinematics;
use fmu_plant::environment::earth::PadFrame;
use model_description::{StateError, StateReader, StateWriter};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use std::collections::VecDeque;

/// The most history entries a state may hold (1 s at 10 kHz): more is not a state we wrote.
const MAX_HISTORY: usize = 10_000;

fn bad(what: &str) -> StateError {
    StateError(format!("RlvGuidance state: the navigation's {what} is not valid"))
}

fn finite(v: Vec<f64>, what: &str) -> Result<Vec<f64>, StateError> {
    if v.iter().all(|x| x.is_finite()) { Ok(v) } else { Err(bad(what)) }
}

fn write_kinematics(w: &mut StateWriter, k: &Kinematics) {
    let q = k.q_eb.quaternion();
    w.f64s(&[k.r.x, k.r.y, k.r.z, k.v.x, k.v.y, k.v.z, q.w, q.i, q.j, q.k]);
}

fn read_kinematics(r: &mut StateReader) -> Result<Kinematics, StateError> {
    let v = finite(r.f64s_exact(10)?, "solution")?;
    let q = Quaternion::new(v[6], v[7], v[8], v[9]);
    if (q.norm() - 1.0).abs() > 1e-6 {
        return Err(bad("attitude quaternion"));
    }
    Ok(Kinematics { r: Vector3::new(v[0], v[1], v[2]), v: Vector3::new(v[3], v[4], v[5]), q_eb: UnitQuaternion::from_quaternion(q) })
}

fn write_pad(w: &mut StateWriter, p: &PadFrame) {
    w.f64s(p.origin_ecef.as_slice());
    w.f64s(p.c_pe.as_slice());
}

fn read_pad(r: &mut StateReader) -> Result<PadFrame, StateError> {
    let o = finite(r.f64s_exact(3)?, "pad origin")?;
    let c = finite(r.f64s_exact(9)?, "pad axes")?;
    Ok(PadFrame { origin_ecef: Vector3::new(o[0], o[1], o[2]), c_pe: Matrix3::from_column_slice(&c) })
}

fn write_text(w: &mut StateWriter, s: &Option<String>) {
    w.bool(s.is_some());
    w.str(s.as_deref().unwrap_or(""));
}

fn read_text(r: &mut StateReader) -> Result<Option<String>, StateError> {
    let some = r.bool()?;
    let s = r.str()?;
    Ok(some.then_some(s))
}

impl Navigator {
    pub fn save(&self, w: &mut StateWriter) {
        let f = &self.filter;
        write_kinematics(w, &f.k);
        w.f64s(&[f.b_a.x, f.b_a.y, f.b_a.z, f.b_g.x, f.b_g.y, f.b_g.z, f.b_n.x, f.b_n.y, f.b_n.z]);
        w.f64s(f.p.as_slice());
        let m = &f.model;
        w.f64s(&[m.accel_noise, m.accel_bias, m.accel_bias_tau, m.gyro_noise, m.gyro_bias, m.gyro_bias_tau, m.gnss_horizontal, m.gnss_vertical, m.gnss_ppm, m.gnss_tau, m.gnss_velocity, m.radar_sigma, m.radar_fraction]);
        w.f64s(f.up.as_slice());
        w.f64s(f.station.as_slice());
        write_pad(w, &self.rp);
        write_pad(w, &self.lp);
        w.f64s(&[self.ground_alt, self.t]);
        w.u32(self.history.len() as u32);
        for (t, k) in &self.history {
            w.f64(*t);
            write_kinematics(w, k);
        }
        w.bool(self.last_fix.is_some());
        let (e, r, v) = self.last_fix.unwrap_or((0.0, Vector3::zeros(), Vector3::zeros()));
        w.f64s(&[e, r.x, r.y, r.z, v.x, v.y, v.z]);
        w.u32(self.repeats as u32);
        w.u32(self.refused_in_row as u32);
        w.f64s(self.last_f_b.as_slice());
        for c in self.counts {
            w.u32(c);
        }
        write_text(w, &self.gnss_episode);
        write_text(w, &self.radar_episode);
        w.u32(self.events.len() as u32);
        for e in &self.events {
            w.str(e);
        }
    }

    pub fn load(r: &mut StateReader) -> Result<Navigator, StateError> {
        let k = read_kinematics(r)?;
        let b = finite(r.f64s_exact(9)?, "biases")?;
        let p = Covariance::from_column_slice(&finite(r.f64s_exact(N * N)?, "covariance")?);
        if (0..N).any(|i| p[(i, i)] < 0.0) {
            return Err(bad("covariance"));
        }
        let m = finite(r.f64s_exact(13)?, "sensor model")?;
        let model = SensorModel { accel_noise: m[0], accel_bias: m[1], accel_bias_tau: m[2], gyro_noise: m[3], gyro_bias: m[4], gyro_bias_tau: m[5], gnss_horizontal: m[6], gnss_vertical: m[7], gnss_ppm: m[8], gnss_tau: m[9], gnss_velocity: m[10], radar_sigma: m[11], radar_fraction: m[12] };
        if model.accel_bias_tau <= 0.0 || model.gyro_bias_tau <= 0.0 || model.gnss_tau <= 0.0 {
            return Err(bad("sensor model"));
        }
        let up = finite(r.f64s_exact(3)?, "vertical")?;
        let station = finite(r.f64s_exact(3)?, "GNSS reference station")?;
        let filter = Filter { k, b_a: Vector3::new(b[0], b[1], b[2]), b_g: Vector3::new(b[3], b[4], b[5]), b_n: Vector3::new(b[6], b[7], b[8]), p, model, up: Vector3::new(up[0], up[1], up[2]), station: Vector3::new(station[0], station[1], station[2]) };
        let (rp, lp) = (read_pad(r)?, read_pad(r)?);
        let gt = finite(r.f64s_exact(2)?, "time")?;
        let n = r.u32()? as usize;
        if n > MAX_HISTORY {
            return Err(bad("history length"));
        }
        let mut history = VecDeque::with_capacity(n);
        for _ in 0..n {
            let t = r.f64()?;
            if !t.is_finite() {
                return Err(bad("history time"));
            }
            history.push_back((t, read_kinematics(r)?));
        }
        let has_fix = r.bool()?;
        let f = finite(r.f64s_exact(7)?, "last GNSS fix")?;
        let last_fix = has_fix.then(|| (f[0], Vector3::new(f[1], f[2], f[3]), Vector3::new(f[4], f[5], f[6])));
        let repeats = r.u32()? as usize;
        let refused_in_row = r.u32()? as usize;
        let lf = finite(r.f64s_exact(3)?, "specific force")?;
        let counts = [r.u32()?, r.u32()?, r.u32()?, r.u32()?];
        let gnss_episode = read_text(r)?;
        let radar_episode = read_text(r)?;
        let ne = r.u32()? as usize;
        if ne > 1000 {
            return Err(bad("event list"));
        }
        let events = (0..ne).map(|_| r.str()).collect::<Result<Vec<_>, _>>()?;
        Ok(Navigator { filter, rp, lp, ground_alt: gt[0], t: gt[1], history, last_fix, repeats, refused_in_row, last_f_b: Vector3::new(lf[0], lf[1], lf[2]), counts, gnss_episode, radar_episode, events })
    }
}
