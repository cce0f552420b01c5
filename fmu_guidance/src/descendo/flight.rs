//! Flights of the onboard point mass (`model`) that need the vehicle of the settings: under a
//! plan's commands (the acceptance replay, the onboard flight of the unit tests and benchmarks),
//! and the earliest touchdown bound; each propagation RK4 of `crate::vec3::rk4_step`.

use super::ignition::IGNITION_LOGIC_THRUST_MIN;
use super::lut::Plan;
use super::model::{Nav, RK4_STEPS_PER_INTERVAL};
use super::settings::Settings;
use super::socp::Trajectory;
use crate::onboard::G0;
use crate::vec3::{PointMass, norm, rk4_step};

/// The earliest touchdown the onboard model allows from `nav` [s, absolute]: the stage coasts
/// (at the minimum thrust, retrograde, for an engine that idles; engine off with the ignition
/// logic) on the drag model with its estimated scale and wind — the thrust points up, nothing
/// brings it down faster than its fall — until a braking at the plan's full thrust begun at the
/// last moment stops it at the pad: v_z² / (2 a) = h with a = T_max/m − g plus the drag's
/// vertical deceleration at that moment, then t + |v_z|/a. The drag falls off as the braking
/// slows the stage, so a is a little high and the time a little early: a touchdown before it is
/// out of the stage's reach. INFINITY when the stage does not come down within 20 minutes.
/// (A bound, not a propagation to fly: semi-implicit Euler at 0.25 s, the drag's time constant
/// v/g ≥ 10 s here being long.)
pub fn earliest_touchdown(s: &Settings, nav: &Nav) -> f64 {
    let m = &s.model;
    let idle = if s.thrust_min < IGNITION_LOGIC_THRUST_MIN { s.thrust_min / nav.mass } else { 0.0 };
    let (mut r, mut v, mut t) = (nav.r, nav.v, nav.t);
    let h = 0.25;
    for _ in 0..4800 {
        let d = m.drag_acceleration(&r, &v, nav.mass);
        let a_brake = s.thrust_max / nav.mass - G0 + d[2].max(0.0);
        let sink = (-v[2]).max(0.0);
        if a_brake > 0.0 && sink * sink / (2.0 * a_brake) >= r[2].max(0.0) {
            return t + sink / a_brake;
        }
        let va = m.air_relative(&v);
        let n = norm(&va).max(1e-9);
        for i in 0..3 {
            v[i] += h * (d[i] - idle * va[i] / n - if i == 2 { G0 } else { 0.0 });
            r[i] += h * v[i];
        }
        t += h;
    }
    f64::INFINITY
}

/// Fly the guidance's onboard point mass under a plan's thrust commands and planned steering for
/// `duration` seconds: steps of 0.1 s, the commands held over each step at its middle. The model
/// of the closed-loop unit tests and of `cargo bench`.
pub fn fly_onboard(s: &Settings, plan: &Plan, nav: &mut Nav, duration: f64) {
    let h = 0.1;
    for _ in 0..(duration / h).round() as usize {
        let (thrust, dir) = plan.thrust_command(nav.t + 0.5 * h, nav.mass, s.thrust_min, s.thrust_max);
        let l = plan.lift_at(nav.t + 0.5 * h); // steering realised as planned
        let flow = -thrust / (s.isp * G0);
        let x = rk4_step(&PointMass { r: nav.r, v: nav.v, m: nav.mass }, h, |_, x| {
            let d = s.model.drag_acceleration(&x.r, &x.v, x.m);
            (std::array::from_fn(|i| thrust / x.m * dir[i] + d[i] + l[i] - if i == 2 { G0 } else { 0.0 }), flow)
        });
        (nav.r, nav.v, nav.mass) = (x.r, x.v, x.m);
        nav.t += h;
    }
}

/// The replay of a held plan from the current navigated state.
pub fn replay_plan(s: &Settings, nav: &Nav, plan: &Plan) -> (f64, f64) {
    let n = plan.t.len();
    let k0 = plan.t.partition_point(|t| *t <= nav.t).saturating_sub(1).min(n - 2);
    let mut tr = Trajectory { t: vec![nav.t], r: vec![nav.r], v: vec![nav.v], mass: vec![plan.state_at(nav.t).2], w: vec![plan.w_at(nav.t)], sigma: vec![0.0], lift: vec![plan.lift_at(nav.t)], virtual_control: 0.0 };
    for k in k0 + 1..n {
        tr.t.push(plan.t[k]);
        tr.r.push(plan.r[k]);
        tr.v.push(plan.v[k]);
        tr.mass.push(plan.mass[k]);
        tr.w.push(plan.w[k]);
        tr.sigma.push(plan.sigma[k]);
        tr.lift.push(plan.lift[k]);
    }
    if tr.t.len() < 2 {
        return (f64::INFINITY, f64::INFINITY);
    }
    replay(s, nav, &tr)
}

/// Open-loop replay (spec/descendo.md §14.4): RK4 of the nonlinear onboard point mass under the
/// planned thrust T(t) = m_plan(t) w_plan(t) and the planned steering across the real flow,
/// RK4_STEPS_PER_INTERVAL steps per interval; returns (|r(t_f)|, |v(t_f) − (0, 0, −v_td)|).
pub fn replay(s: &Settings, nav: &Nav, tr: &Trajectory) -> (f64, f64) {
    let plan = Plan::from_trajectory(tr);
    let alpha = 1.0 / (s.isp * G0);
    let f = |t: f64, x: &PointMass| {
        let w = plan.w_at(t);
        let l = s.model.across_flow(&plan.lift_at(t), &x.v);
        let thrust = plan.state_at(t).2 * norm(&w);
        let d = s.model.drag_acceleration(&x.r, &x.v, x.m);
        let tm = plan.state_at(t).2 / x.m;
        ([w[0] * tm + l[0] + d[0], w[1] * tm + l[1] + d[1], w[2] * tm + l[2] + d[2] - G0], -alpha * thrust)
    };
    let steps = (tr.t.len() - 1) * RK4_STEPS_PER_INTERVAL;
    let h = (tr.t[tr.t.len() - 1] - tr.t[0]) / steps as f64;
    let mut x = PointMass { r: nav.r, v: nav.v, m: nav.mass };
    let mut t = tr.t[0];
    for _ in 0..steps {
        x = rk4_step(&x, h, |theta, x| f(t + theta * h, x));
        t += h;
    }
    (norm(&x.r), norm(&[x.v[0], x.v[1], x.v[2] + s.v_td]))
}


#[cfg(test)]
mod tests {
    use super::*;
    use crate::descendo::guidance::RTLS_AT_H_S;
    use crate::descendo::model::OnboardModel;

    /// In vacuum, without idle thrust, the earliest touchdown is the free fall to the height
    /// where full thrust stops the stage at the pad: z* = (v₀² + 2 g z₀) / (2 (a + g)) with
    /// a = T_max/m − g, reached at (√(2 a z*) − |v₀|)/g, then √(2 a z*)/a of braking (within the
    /// 0.25 s step). More drag, later.
    #[test]
    fn the_earliest_touchdown_in_vacuum_is_the_last_moment_full_thrust_stop() {
        let s = Settings { model: OnboardModel { drag_scale: 0.0, ..OnboardModel::default() }, thrust_min: 0.0, ..Settings::default() };
        let nav = Nav { t: 10.0, r: [300.0, 0.0, 5000.0], v: [-20.0, 0.0, -100.0], mass: 4000.0 };
        let a = s.thrust_max / nav.mass - G0;
        let z = (100.0f64 * 100.0 + 2.0 * G0 * 5000.0) / (2.0 * (a + G0));
        let v = (2.0 * a * z).sqrt();
        let want = 10.0 + (v - 100.0) / G0 + v / a;
        let got = earliest_touchdown(&s, &nav);
        assert!((got - want).abs() < 0.3, "{got} against {want}");
        let times: Vec<f64> = [0.8, 1.0, 1.3].iter().map(|&k| earliest_touchdown(&Settings { model: OnboardModel { drag_scale: k, ..OnboardModel::default() }, ..Settings::default() }, &RTLS_AT_H_S)).collect();
        assert!(times[0] < times[1] && times[1] < times[2], "{times:?}");
    }
}
