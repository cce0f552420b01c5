//! The online look-up table (spec/descendo.md §9): the accepted plan's node times, thrust
//! acceleration w (RP frame), planned mass and state, interpolated linearly (consistent with the
//! first-order-hold controls of the SOCPs). Commands are T = m_nav · |w(t)| and the direction of w.

use super::socp::{Trajectory, norm};

#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub t: Vec<f64>,
    pub w: Vec<[f64; 3]>,
    pub r: Vec<[f64; 3]>,
    pub v: Vec<[f64; 3]>,
    pub mass: Vec<f64>,
}

fn lerp3(a: &[f64; 3], b: &[f64; 3], f: f64) -> [f64; 3] {
    [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])]
}

impl Plan {
    pub fn from_trajectory(tr: &Trajectory) -> Plan {
        Plan { t: tr.t.clone(), w: tr.w.clone(), r: tr.r.clone(), v: tr.v.clone(), mass: tr.mass.clone() }
    }

    /// (segment, fraction) for time t, held at the ends.
    fn locate(&self, t: f64) -> (usize, f64) {
        let n = self.t.len();
        if t <= self.t[0] {
            return (0, 0.0);
        }
        if t >= self.t[n - 1] {
            return (n - 2, 1.0);
        }
        let i = self.t.partition_point(|x| *x <= t).clamp(1, n - 1) - 1;
        (i, (t - self.t[i]) / (self.t[i + 1] - self.t[i]))
    }

    pub fn w_at(&self, t: f64) -> [f64; 3] {
        let (i, f) = self.locate(t);
        lerp3(&self.w[i], &self.w[i + 1], f)
    }

    /// Planned (r, v, m) at t.
    pub fn state_at(&self, t: f64) -> ([f64; 3], [f64; 3], f64) {
        let (i, f) = self.locate(t);
        (lerp3(&self.r[i], &self.r[i + 1], f), lerp3(&self.v[i], &self.v[i + 1], f), self.mass[i] + f * (self.mass[i + 1] - self.mass[i]))
    }

    pub fn propellant(&self) -> f64 {
        self.mass[0] - self.mass[self.mass.len() - 1]
    }

    pub fn touchdown_time(&self) -> f64 {
        self.t[self.t.len() - 1]
    }

    /// Thrust command at t for the navigated mass: (|T| [N], unit direction in the RP frame).
    pub fn thrust_command(&self, t: f64, mass: f64, t_min: f64, t_max: f64) -> (f64, [f64; 3]) {
        let w = self.w_at(t);
        let n = norm(&w);
        let dir = if n > 1e-9 { [w[0] / n, w[1] / n, w[2] / n] } else { [0.0, 0.0, 1.0] };
        ((mass * n).clamp(t_min, t_max), dir)
    }
}
