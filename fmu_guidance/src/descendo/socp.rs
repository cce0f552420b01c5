//! The DESCENDO second-order cone programs built directly in Clarabel's standard form
//! min ½xᵀPx + qᵀx  s.t.  Ax + s = b, s ∈ K  (spec/descendo.md §3–§6):
//! SOCP 1 (lossless convexification, fixed t_f, frozen drag, v_z[N] relaxed) and SOCP 2
//! (successive convexification: drag linearised about the previous iterate, trust region, exact
//! v_z[N], flight-path cone, virtual control). Variables are scaled (L = 1 km, T_s = 10 s) and
//! ordered node by node, which keeps the KKT matrix banded.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use crate::vec3::norm;

/// Scaling units [spec/descendo.md §2].
pub const L: f64 = 1000.0;
pub const TS: f64 = 10.0;
pub const V: f64 = L / TS;
pub const A: f64 = V / TS;

/// The vehicle as the plan sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    /// Current (navigated) mass [kg].
    pub mass: f64,
    pub dry_mass: f64,
    pub isp: f64,
    pub thrust_min: f64,
    pub thrust_max: f64,
    /// Largest thrust tilt from vertical [rad].
    pub tilt_max: f64,
    /// Thrust-rate limit [N/s] (∞: none).
    pub thrust_rate_max: f64,
}

/// Drag acceleration at each node, affine in the node's own variables (SI units):
/// d[k] = c0[k] + Jv[k] v[k] + jz[k] z[k] + jh[k] r_z[k].
#[derive(Debug, Clone, PartialEq)]
pub struct AffineDrag {
    pub c0: Vec<[f64; 3]>,
    pub jv: Vec<[[f64; 3]; 3]>,
    pub jz: Vec<[f64; 3]>,
    pub jh: Vec<[f64; 3]>,
}

impl AffineDrag {
    pub fn none(nodes: usize) -> Self {
        AffineDrag { c0: vec![[0.0; 3]; nodes], jv: vec![[[0.0; 3]; 3]; nodes], jz: vec![[0.0; 3]; nodes], jh: vec![[0.0; 3]; nodes] }
    }
    /// The frozen-coefficient form d[k] = −κ[k] v[k] (κ in 1/s).
    pub fn frozen(kappa: &[f64]) -> Self {
        let mut d = Self::none(kappa.len());
        for (k, kp) in kappa.iter().enumerate() {
            for i in 0..3 {
                d.jv[k][i][i] = -kp;
            }
        }
        d
    }
}

/// The discretisation defect of one interval [t_k, t_k+1] (SI): what the exact integration of the
/// nonlinear onboard dynamics from node k, under the interval's first-order-hold controls, gives
/// at t_k+1 less what the SOCP's trapezoidal (velocity) and Hermite (position) rules give with the
/// same accelerations at the two nodes. Added to the dynamics rows as a constant, so a converged
/// successive convexification satisfies the exact dynamics instead of the rule's (a multiple
/// shooting defect; `descendo::guidance::discretisation_defects`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Defect {
    pub r: [f64; 3],
    pub v: [f64; 3],
}

/// SOCP 1 or SOCP 2 specifics.
#[derive(Debug, Clone, PartialEq)]
pub enum Stage {
    /// v_z[N] ∈ [−v_relax, 0]; objective −z[N] − w_vz·ṽ_z[N].
    Socp1 { v_relax: f64, w_vz: f64 },
    /// v_z[N] = −v_td; trust region about `w_ref` weighted by w_eta; virtual control weighted by
    /// w_nu; flight-path cone ‖r_h‖ ≤ tan γ_c r_z.
    /// `l_ref`: the previous iterate's steering ℓ*, inside the same trust region as w*.
    Socp2 { w_eta: f64, w_nu: f64, w_ref: Vec<[f64; 3]>, l_ref: Vec<[f64; 3]>, cone_tan: f64 },
}

/// One problem: the state now, the horizon, the vehicle, the drag model, the stage.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub r0: [f64; 3],
    pub v0: [f64; 3],
    /// Thrust acceleration commanded now, when the engine already follows a plan: w[0] stays
    /// within one interval's thrust-rate allowance of it (‖w[0] − w_now‖ ≤ ẇ_max Δt). A soft
    /// cone rather than w[0] = w_now, which a command sitting on the tilt boundary would make
    /// infeasible by round-off.
    pub w0: Option<[f64; 3]>,
    pub t0: f64,
    pub tf: f64,
    pub nodes: usize,
    pub vehicle: Vehicle,
    pub drag: AffineDrag,
    /// Mass expansion point z_e[k] = ln(m/m_now) for the thrust-bound Taylor forms.
    pub z_expansion: Vec<f64>,
    /// Touchdown vertical speed [m/s] (positive down).
    pub v_td: f64,
    /// Aerodynamic incidence limit: at node k the thrust stays within the angle whose cosine is
    /// the second element of the retrograde direction u[k] = −v*/|v*| of a reference velocity
    /// (None where the reference is too slow to define a direction). Keeps the stage flying
    /// nearly base first, where it has no lift the plan does not model.
    pub incidence: Option<(Vec<Option<[f64; 3]>>, f64)>,
    /// Aerodynamic steering: per node, the retrograde direction u[k] and the largest lateral
    /// acceleration R[k] [m/s²] that tilting the base-first stage can produce (its normal force
    /// net of the tilted thrust). Adds ℓ[k] ⊥ u[k], ‖ℓ[k]‖ ≤ R[k], to the acceleration.
    pub lift: Option<Vec<([f64; 3], f64)>>,
    /// The steering's orthogonality to the flow linearised in the velocity (empty: ℓ ⊥ u[k] as
    /// given): per node (c[k], v*[k]) with c = ℓ*/|v_a*| from the iterate the bounds were built
    /// about, so the row is ℓ·u − c·(v − v*) = 0, the first-order form of ℓ·(v − w) = 0 about
    /// (ℓ*, v*). Without it a plan can fly a velocity far from v* and keep a steering ⊥ v* that
    /// has a large component along its own velocity: a push along the flight path that no
    /// aerodynamic force gives (docs/descendo_notes.md).
    pub lift_linearisation: Vec<([f64; 3], [f64; 3])>,
    /// The nodes the engine burns at (spec/descendo.md §7): off (w = σ = 0) outside the burn
    /// windows, within the full lossless bounds inside them.
    pub burns: BurnSchedule,
    pub stage: Stage,
    /// None: the pinpoint landing, r_h[N] = 0. Some(w): the nearest-point landing of the
    /// two-problem approach (spec/descendo.md §16, Blackmore, Açıkmeşe & Scharf 2010): r_h[N] free
    /// and w·‖r_h[N]‖ [per km, in units of the objective's −z[N]] added to the objective, with w
    /// large enough that the landing error comes first and the propellant second.
    pub landing_error_weight: Option<f64>,
    /// Per interval, the discretisation defect added to its dynamics rows (empty: none, the
    /// paper's rule as it is).
    pub defects: Vec<Defect>,
}

/// (P, q, A, b, cones) in Clarabel's form, plus the layout to read a solution back.
#[derive(Debug, Clone)]
pub struct ConeProgram {
    pub n: usize,
    pub q: Vec<f64>,
    pub a: CscMatrix<f64>,
    pub b: Vec<f64>,
    /// ("zero" | "nonneg" | "soc", dimension), in row order.
    pub cones: Vec<(&'static str, usize)>,
    pub layout: Layout,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    pub nodes: usize,
    pub per_node: usize,
    pub has_eta: bool,
    pub has_lift: bool,
    pub has_nu: bool,
    /// One more variable after all others: ρ ≥ ‖r_h[N]‖ (the nearest-point landing).
    pub has_miss: bool,
}

impl Layout {
    pub fn r(&self, k: usize, i: usize) -> usize {
        k * self.per_node + i
    }
    pub fn v(&self, k: usize, i: usize) -> usize {
        k * self.per_node + 3 + i
    }
    pub fn z(&self, k: usize) -> usize {
        k * self.per_node + 6
    }
    pub fn w(&self, k: usize, i: usize) -> usize {
        k * self.per_node + 7 + i
    }
    pub fn sigma(&self, k: usize) -> usize {
        k * self.per_node + 10
    }
    pub fn eta(&self, k: usize) -> usize {
        k * self.per_node + 11
    }
    /// Lateral aerodynamic acceleration ℓ (after η when present).
    pub fn lift(&self, k: usize, i: usize) -> usize {
        k * self.per_node + if self.has_eta { 12 } else { 11 } + i
    }
    pub fn nu(&self, k: usize, i: usize) -> usize {
        self.nodes * self.per_node + 6 * k + i
    }
    pub fn nu_abs(&self, k: usize, i: usize) -> usize {
        self.nodes * self.per_node + 6 * k + 3 + i
    }
    /// The landing-error epigraph ρ (with `has_miss`).
    pub fn miss(&self) -> usize {
        self.nodes * self.per_node + if self.has_nu { 6 * (self.nodes - 1) } else { 0 }
    }
    pub fn len(&self) -> usize {
        self.miss() + self.has_miss as usize
    }
}

/// The engine's burn windows over the nodes of a horizon (spec/descendo.md §7): the engine is off
/// between windows and burns within the lossless bounds inside them. One window from node 0 is
/// the paper's single burn; a later start is a coast then an ignition; two windows are DRL's
/// re-entry burn, cut-off and landing burn (DESIGN.md §5). The last window always ends at the
/// last node (the landing burn brakes to touchdown).
#[derive(Debug, Clone, PartialEq)]
pub struct BurnSchedule {
    on: Vec<bool>,
}

impl BurnSchedule {
    /// Burning at every node.
    pub fn always(nodes: usize) -> Self {
        BurnSchedule { on: vec![true; nodes] }
    }

    /// Off before node `ignition`, burning from it on.
    pub fn ignition_at(nodes: usize, ignition: usize) -> Self {
        BurnSchedule { on: (0..nodes).map(|k| k >= ignition).collect() }
    }

    /// Burning at the nodes of the half-open windows `starts[i]..ends[i]`; the last window is
    /// extended to the last node.
    pub fn windows(nodes: usize, windows: &[(usize, usize)]) -> Self {
        let mut on = vec![false; nodes];
        for (i, &(a, b)) in windows.iter().enumerate() {
            let b = if i + 1 == windows.len() { nodes } else { b.min(nodes) };
            on[a.min(nodes)..b].iter_mut().for_each(|x| *x = true);
        }
        BurnSchedule { on }
    }

    pub fn nodes(&self) -> usize {
        self.on.len()
    }

    pub fn is_on(&self, k: usize) -> bool {
        self.on[k]
    }

    /// The burn windows as half-open node ranges, in time order.
    pub fn burn_windows(&self) -> Vec<(usize, usize)> {
        let mut out: Vec<(usize, usize)> = Vec::new();
        for k in 0..self.on.len() {
            match (self.on[k], out.last_mut()) {
                (true, Some(w)) if w.1 == k => w.1 = k + 1,
                (true, _) => out.push((k, k + 1)),
                _ => {}
            }
        }
        out
    }

    /// Burn time at node k for the mass bounds [s]: (t⁺, t⁻). t⁺ counts every interval the
    /// trapezoidal mass update burns in (a half interval on each side of a window), the most the
    /// engine can have burnt by node k; t⁻ takes one interval less per ignition after a coast
    /// (spec/descendo.md §7's t⁺/t⁻ shift), the least.
    pub fn burn_time(&self, k: usize, dt: f64) -> (f64, f64) {
        let full = (0..k).filter(|&j| self.on[j] && self.on[j + 1]).count() as f64;
        let halves = (0..k).filter(|&j| self.on[j] != self.on[j + 1]).count() as f64;
        let ignitions = (0..k).filter(|&j| !self.on[j] && self.on[j + 1]).count() as f64;
        let t = full * dt;
        (t + halves * 0.5 * dt, (t + (halves - 2.0 * ignitions) * 0.5 * dt).max(0.0))
    }
}

/// Rows of one cone block: entries (row, col, value) with local row numbers, and b.
#[derive(Debug, Default)]
struct Block {
    entries: Vec<(usize, usize, f64)>,
    b: Vec<f64>,
}

impl Block {
    fn row(&mut self, coeffs: &[(usize, f64)], rhs: f64) {
        let r = self.b.len();
        self.entries.extend(coeffs.iter().filter(|(_, v)| *v != 0.0).map(|&(c, v)| (r, c, v)));
        self.b.push(rhs);
    }
}

/// Thrust-bound data at one burn node (spec/descendo.md §4, §7): (z_lo, z_hi, z_e, μ1, μ2), the
/// mass bounds from the schedule's burn times (`BurnSchedule::burn_time`: t⁺ for z_lo, t⁻ for
/// z_hi, which the trapezoidal mass update across a coast-to-burn node needs to stay feasible).
fn bound_terms(p: &Problem, k: usize, dt: f64) -> (f64, f64, f64, f64, f64) {
    let veh = &p.vehicle;
    let alpha = 1.0 / (veh.isp * crate::onboard::G0);
    let (rho1, rho2) = (veh.thrust_min / veh.mass, veh.thrust_max / veh.mass);
    let (t_plus, t_minus) = p.burns.burn_time(k, dt);
    let z_min = (veh.dry_mass / veh.mass).ln();
    let z_lo = (1.0 - alpha * rho2 * t_plus).max(1e-9).ln().max(z_min);
    let z_hi = (1.0 - alpha * rho1 * t_minus).max(1e-9).ln();
    let z_e = p.z_expansion[k].max(z_lo).min(z_hi.max(z_lo));
    (z_lo, z_hi, z_e, rho1 * (-z_e).exp() / A, rho2 * (-z_e).exp() / A)
}

impl Problem {
    /// Build the cone program, solve it (`solve`) and read the solution back as a trajectory,
    /// whatever the status (the caller judges it).
    pub fn solve_trajectory(&self, max_iter: u32) -> Result<(Solved, Trajectory), String> {
        let cp = self.build()?;
        let sol = solve(&cp, max_iter)?;
        let tr = Trajectory::from_solution(self, &cp.layout, &sol.x);
        Ok((sol, tr))
    }

    pub fn dt(&self) -> f64 {
        (self.tf - self.t0) / (self.nodes - 1) as f64
    }

    pub fn layout(&self) -> Layout {
        let socp2 = matches!(self.stage, Stage::Socp2 { .. });
        let lift = self.lift.is_some();
        Layout { nodes: self.nodes, per_node: 11 + socp2 as usize + 3 * lift as usize, has_eta: socp2, has_lift: lift, has_nu: socp2, has_miss: self.landing_error_weight.is_some() }
    }

    /// Build the cone program.
    pub fn build(&self) -> Result<ConeProgram, String> {
        let nn = self.nodes;
        if nn < 3 || !(self.tf > self.t0) {
            return Err(format!("horizon [{}, {}] with {nn} nodes is empty", self.t0, self.tf));
        }
        if self.drag.c0.len() != nn || self.z_expansion.len() != nn {
            return Err("drag model or mass expansion does not match the node count".into());
        }
        if !self.defects.is_empty() && self.defects.len() != nn - 1 {
            return Err("discretisation defects do not match the interval count".into());
        }
        let defect = |k: usize| self.defects.get(k).copied().unwrap_or_default();
        let lay = self.layout();
        let veh = self.vehicle;
        let dt = self.dt();
        let dts = dt / TS;
        let alpha_s = V / (veh.isp * crate::onboard::G0);
        let g = [0.0, 0.0, -crate::onboard::G0 / A];
        let (mut zero, mut nonneg) = (Block::default(), Block::default());
        let mut socs: Vec<Block> = Vec::new();
        // --- initial state
        for i in 0..3 {
            zero.row(&[(lay.r(0, i), 1.0)], self.r0[i] / L);
            zero.row(&[(lay.v(0, i), 1.0)], self.v0[i] / V);
        }
        zero.row(&[(lay.z(0), 1.0)], 0.0);
        // --- dynamics (exact FOH for a linear total acceleration), spec/descendo.md §3
        let d = &self.drag;
        let jv = |k: usize, i: usize, j: usize| d.jv[k][i][j] * TS;
        let jz = |k: usize, i: usize| d.jz[k][i] / A;
        let jh = |k: usize, i: usize| d.jh[k][i] * L / A;
        let c0 = |k: usize, i: usize| d.c0[k][i] / A;
        for k in 0..nn - 1 {
            let k1 = k + 1;
            for i in 0..3 {
                // velocity: v[k+1] − v[k] − Δt/2 (a[k] + a[k+1]) − ν[k] = Δt/2 (2g + c0[k] + c0[k+1])
                let h = 0.5 * dts;
                let mut c: Vec<(usize, f64)> = vec![(lay.v(k1, i), 1.0), (lay.v(k, i), -1.0), (lay.w(k, i), -h), (lay.w(k1, i), -h)];
                for j in 0..3 {
                    c.push((lay.v(k, j), -h * jv(k, i, j)));
                    c.push((lay.v(k1, j), -h * jv(k1, i, j)));
                }
                c.extend([(lay.z(k), -h * jz(k, i)), (lay.z(k1), -h * jz(k1, i)), (lay.r(k, 2), -h * jh(k, i)), (lay.r(k1, 2), -h * jh(k1, i))]);
                if lay.has_nu {
                    c.push((lay.nu(k, i), -1.0));
                }
                if lay.has_lift {
                    c.push((lay.lift(k, i), -h));
                    c.push((lay.lift(k1, i), -h));
                }
                zero.row(&merge(c), h * (2.0 * g[i] + c0(k, i) + c0(k1, i)) + defect(k).v[i] / V);
                // position: r[k+1] − r[k] − Δt/2 (v[k] + v[k+1]) + Δt²/12 (a[k+1] − a[k]) = 0
                let q = dts * dts / 12.0;
                let mut c: Vec<(usize, f64)> = vec![(lay.r(k1, i), 1.0), (lay.r(k, i), -1.0), (lay.v(k, i), -h), (lay.v(k1, i), -h), (lay.w(k1, i), q), (lay.w(k, i), -q)];
                for j in 0..3 {
                    c.push((lay.v(k1, j), q * jv(k1, i, j)));
                    c.push((lay.v(k, j), -q * jv(k, i, j)));
                }
                c.extend([(lay.z(k1), q * jz(k1, i)), (lay.z(k), -q * jz(k, i)), (lay.r(k1, 2), q * jh(k1, i)), (lay.r(k, 2), -q * jh(k, i))]);
                if lay.has_lift {
                    c.push((lay.lift(k1, i), q));
                    c.push((lay.lift(k, i), -q));
                }
                zero.row(&merge(c), -q * (c0(k1, i) - c0(k, i)) + defect(k).r[i] / L);
            }
            // mass: z[k+1] − z[k] + α Δt/2 (σ[k] + σ[k+1]) = 0
            zero.row(&[(lay.z(k1), 1.0), (lay.z(k), -1.0), (lay.sigma(k), 0.5 * alpha_s * dts), (lay.sigma(k1), 0.5 * alpha_s * dts)], 0.0);
        }
        // --- terminal conditions
        let last = nn - 1;
        match self.landing_error_weight {
            None => {
                for i in 0..3 {
                    zero.row(&[(lay.r(last, i), 1.0)], 0.0);
                }
            }
            Some(_) => {
                // on the ground, anywhere: ρ ≥ ‖(r_x[N], r_y[N])‖
                zero.row(&[(lay.r(last, 2), 1.0)], 0.0);
                let mut c = Block::default();
                c.row(&[(lay.miss(), -1.0)], 0.0);
                c.row(&[(lay.r(last, 0), -1.0)], 0.0);
                c.row(&[(lay.r(last, 1), -1.0)], 0.0);
                socs.push(c);
            }
        }
        zero.row(&[(lay.v(last, 0), 1.0)], 0.0);
        zero.row(&[(lay.v(last, 1), 1.0)], 0.0);
        zero.row(&[(lay.w(last, 0), 1.0)], 0.0);
        zero.row(&[(lay.w(last, 1), 1.0)], 0.0);
        match &self.stage {
            Stage::Socp1 { v_relax, .. } => {
                nonneg.row(&[(lay.v(last, 2), 1.0)], 0.0);
                nonneg.row(&[(lay.v(last, 2), -1.0)], v_relax / V);
                // above the ground: r_z[k] ≥ 0 (SOCP 2's flight-path cone implies it). Without it a
                // plan with more time than it needs can fly through the ground and back.
                for k in 1..last {
                    nonneg.row(&[(lay.r(k, 2), -1.0)], 0.0);
                }
            }
            Stage::Socp2 { .. } => zero.row(&[(lay.v(last, 2), 1.0)], -self.v_td / V),
        }
        // --- thrust bounds, pointing, mass bounds per node
        let cos_tilt = veh.tilt_max.cos();
        let mut lower_cones = Vec::new();
        let burns = &self.burns;
        if burns.nodes() != nn || !burns.is_on(nn - 1) || !burns.is_on(nn - 2) {
            return Err(format!("burn schedule {:?} does not end in a landing burn of {nn} nodes", burns.burn_windows()));
        }
        for k in (0..nn).filter(|&k| !burns.is_on(k)) {
            // engine off: w = 0, σ = 0
            for i in 0..3 {
                zero.row(&[(lay.w(k, i), 1.0)], 0.0);
            }
            zero.row(&[(lay.sigma(k), 1.0)], 0.0);
        }
        for k in (0..nn).filter(|&k| burns.is_on(k)) {
            let (z_lo, z_hi, z_e, mu1, mu2) = bound_terms(self, k, dt);
            // σ ≤ μ2 (1 − (z − z_e))
            nonneg.row(&[(lay.sigma(k), 1.0), (lay.z(k), mu2)], mu2 * (1.0 + z_e));
            // thrust within the tilt cone: σ cos θ − w_z ≤ 0. Where the incidence limit holds the
            // thrust near retrograde, the cone widens to admit it (a shallow re-entry flies more
            // than θ_max from vertical, and the two bounds would otherwise leave no thrust at all).
            let widened = self.incidence.as_ref().and_then(|(dirs, cos_max)| {
                let u = dirs.get(k).copied().flatten()?;
                Some((u[2].clamp(-1.0, 1.0).acos() + cos_max.clamp(-1.0, 1.0).acos()).min(std::f64::consts::FRAC_PI_2).cos())
            });
            let cos_k = widened.map_or(cos_tilt, |c| cos_tilt.min(c));
            nonneg.row(&[(lay.sigma(k), cos_k), (lay.w(k, 2), -1.0)], 0.0);
            if k > 0 {
                nonneg.row(&[(lay.z(k), -1.0)], -z_lo);
                nonneg.row(&[(lay.z(k), 1.0)], z_hi);
            }
            if mu1 > 0.0 {
                // μ1 (1 − δ + δ²/2) ≤ σ as a SOC(3): (σ/μ1 + δ − ½, δ, σ/μ1 + δ − 3/2), δ = z − z_e
                let mut c = Block::default();
                c.row(&[(lay.sigma(k), -1.0 / mu1), (lay.z(k), -1.0)], -z_e - 0.5);
                c.row(&[(lay.z(k), -1.0)], -z_e);
                c.row(&[(lay.sigma(k), -1.0 / mu1), (lay.z(k), -1.0)], -z_e - 1.5);
                lower_cones.push(c);
            }
        }
        if lay.has_nu {
            for k in 0..nn - 1 {
                for i in 0..3 {
                    nonneg.row(&[(lay.nu(k, i), 1.0), (lay.nu_abs(k, i), -1.0)], 0.0);
                    nonneg.row(&[(lay.nu(k, i), -1.0), (lay.nu_abs(k, i), -1.0)], 0.0);
                }
            }
        }
        // --- ‖w‖ ≤ σ
        for k in (0..nn).filter(|&k| burns.is_on(k)) {
            let mut c = Block::default();
            c.row(&[(lay.sigma(k), -1.0)], 0.0);
            for i in 0..3 {
                c.row(&[(lay.w(k, i), -1.0)], 0.0);
            }
            socs.push(c);
        }
        socs.extend(lower_cones);
        // --- ‖w‖ cos α_max ≤ uᵀ w: thrust near the retrograde direction
        if let Some((dirs, cos_max)) = &self.incidence {
            for (k, u) in dirs.iter().enumerate().take(nn) {
                if let Some(u) = u {
                    let mut c = Block::default();
                    c.row(&[(lay.w(k, 0), -u[0] / cos_max), (lay.w(k, 1), -u[1] / cos_max), (lay.w(k, 2), -u[2] / cos_max)], 0.0);
                    for i in 0..3 {
                        c.row(&[(lay.w(k, i), -1.0)], 0.0);
                    }
                    socs.push(c);
                }
            }
        }
        // --- thrust rate ‖w[k+1] − w[k]‖ ≤ ẇ_max Δt, with ẇ_max = Ṫ_max / m_now
        if veh.thrust_rate_max.is_finite() {
            let wdot = veh.thrust_rate_max / veh.mass * dt / A;
            if let (Some(w0), true) = (self.w0, burns.is_on(0)) {
                let mut c = Block::default();
                c.row(&[], wdot);
                for i in 0..3 {
                    c.row(&[(lay.w(0, i), -1.0)], -w0[i] / A);
                }
                socs.push(c);
            }
            for k in (0..nn - 1).filter(|&k| burns.is_on(k) && burns.is_on(k + 1)) {
                let mut c = Block::default();
                c.row(&[], wdot);
                for i in 0..3 {
                    c.row(&[(lay.w(k + 1, i), -1.0), (lay.w(k, i), 1.0)], 0.0);
                }
                socs.push(c);
            }
        }
        if let Some(lift) = &self.lift {
            if lift.len() != nn {
                return Err("lift bounds do not match the node count".into());
            }
            for (k, (u, radius)) in lift.iter().enumerate() {
                if *radius > 0.0 {
                    // ℓ ⊥ u (linearised in v: ℓ·u − c·(v − v*) = 0) and ‖ℓ‖ ≤ R
                    match self.lift_linearisation.get(k) {
                        Some((c, v_ref)) => {
                            let mut row: Vec<(usize, f64)> = (0..3).map(|i| (lay.lift(k, i), u[i])).collect();
                            row.extend((0..3).map(|i| (lay.v(k, i), -TS * c[i])));
                            zero.row(&row, -(c[0] * v_ref[0] + c[1] * v_ref[1] + c[2] * v_ref[2]) / A);
                        }
                        None => zero.row(&[(lay.lift(k, 0), u[0]), (lay.lift(k, 1), u[1]), (lay.lift(k, 2), u[2])], 0.0),
                    }
                    let mut c = Block::default();
                    c.row(&[], radius / A);
                    for i in 0..3 {
                        c.row(&[(lay.lift(k, i), -1.0)], 0.0);
                    }
                    socs.push(c);
                } else {
                    for i in 0..3 {
                        zero.row(&[(lay.lift(k, i), 1.0)], 0.0);
                    }
                }
            }
        }
        if let Stage::Socp2 { w_ref, l_ref, cone_tan, .. } = &self.stage {
            if w_ref.len() != nn || (lay.has_lift && l_ref.len() != nn) {
                return Err("trust-region reference does not match the node count".into());
            }
            for k in 0..nn {
                // ‖(w − w*, ℓ − ℓ*)‖ ≤ η
                let mut c = Block::default();
                c.row(&[(lay.eta(k), -1.0)], 0.0);
                for i in 0..3 {
                    c.row(&[(lay.w(k, i), -1.0)], -w_ref[k][i] / A);
                }
                if lay.has_lift {
                    for i in 0..3 {
                        c.row(&[(lay.lift(k, i), -1.0)], -l_ref[k][i] / A);
                    }
                }
                socs.push(c);
            }
            for k in 0..nn {
                // ‖(r_x, r_y)‖ ≤ tan γ_c r_z
                let mut c = Block::default();
                c.row(&[(lay.r(k, 2), -cone_tan)], 0.0);
                c.row(&[(lay.r(k, 0), -1.0)], 0.0);
                c.row(&[(lay.r(k, 1), -1.0)], 0.0);
                socs.push(c);
            }
        }
        // --- objective
        let n = lay.len();
        let mut q = vec![0.0; n];
        q[lay.z(last)] = -1.0;
        if let Some(w) = self.landing_error_weight {
            q[lay.miss()] = w;
        }
        match &self.stage {
            Stage::Socp1 { w_vz, .. } => q[lay.v(last, 2)] = -w_vz,
            Stage::Socp2 { w_eta, w_nu, .. } => {
                for k in 0..nn {
                    q[lay.eta(k)] = w_eta * dts;
                }
                for k in 0..nn - 1 {
                    for i in 0..3 {
                        q[lay.nu_abs(k, i)] = *w_nu;
                    }
                }
            }
        }
        // --- assemble in cone order
        let mut cones = vec![("zero", zero.b.len()), ("nonneg", nonneg.b.len())];
        let mut blocks = vec![zero, nonneg];
        for s in socs {
            cones.push(("soc", s.b.len()));
            blocks.push(s);
        }
        let (mut ri, mut ci, mut vi, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for blk in &blocks {
            let off = b.len();
            for &(r, c, v) in &blk.entries {
                ri.push(off + r);
                ci.push(c);
                vi.push(v);
            }
            b.extend_from_slice(&blk.b);
        }
        let m = b.len();
        let a = CscMatrix::new_from_triplets(m, n, ri, ci, vi);
        if !q.iter().chain(&b).all(|x| x.is_finite()) || !a.nzval.iter().all(|x| x.is_finite()) {
            return Err("non-finite problem data (state, drag model or bounds)".into());
        }
        Ok(ConeProgram { n, q, a, b, cones, layout: lay })
    }
}

/// Sum duplicate columns of one row.
fn merge(mut c: Vec<(usize, f64)>) -> Vec<(usize, f64)> {
    c.sort_by_key(|e| e.0);
    let mut out: Vec<(usize, f64)> = Vec::with_capacity(c.len());
    for (col, v) in c {
        match out.last_mut() {
            Some(l) if l.0 == col => l.1 += v,
            _ => out.push((col, v)),
        }
    }
    out
}

/// Clarabel's outcome, mapped to what the guidance needs.
#[derive(Debug, Clone)]
pub struct Solved {
    pub status: SolverStatus,
    pub x: Vec<f64>,
    pub iterations: u32,
    pub solve_time: f64,
    pub objective: f64,
}

/// Iterative refinement of the KKT solves. Off: it costs ≈ 40 % of the solve time on these
/// problems (one refinement step costs as much as the two solves it refines), and without it the
/// N = 50 RTLS problems still reach Solved with the objective within 2e-7 (relative) of the refined
/// one (`cargo run --release -p fmu_guidance --example profile_socp`).
pub const REFINE: bool = false;

/// Solver settings (spec/descendo.md §10: 1e-6 tolerances; verbosity off; no presolve so the
/// structure is what we built; no time limit, for determinism).
pub fn solve(p: &ConeProgram, max_iter: u32) -> Result<Solved, String> {
    let cones = p.clarabel_cones();
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(max_iter)
        .tol_gap_abs(1e-6)
        .tol_gap_rel(1e-6)
        .tol_feas(1e-6)
        .presolve_enable(false)
        .iterative_refinement_enable(REFINE)
        .max_threads(1)
        .build()
        .map_err(|e| format!("solver settings: {e:?}"))?;
    let pm = CscMatrix::<f64>::zeros((p.n, p.n));
    let mut s = DefaultSolver::new(&pm, &p.q, &p.a, &p.b, &cones, settings).map_err(|e| format!("solver setup: {e:?}"))?;
    s.solve();
    Ok(Solved { status: s.solution.status, x: s.solution.x.clone(), iterations: s.solution.iterations, solve_time: s.solution.solve_time, objective: s.solution.obj_val })
}

/// Below this multiple of the minimum thrust a planned thrust is a coast: the command flies the
/// stage retrograde (or steers it) at the minimum thrust, and the lossless check ignores the node.
pub const COAST_THRUST_FACTOR: f64 = 2.0;

/// Thrust fraction of the planned maximum that marks the final landing burn, whose nodes the
/// lossless check leaves out (see `Trajectory::relaxation_gap_above_minimum`).
pub const FINAL_BURN_FRACTION: f64 = 0.05;

/// A solution in SI units, node by node.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub t: Vec<f64>,
    pub r: Vec<[f64; 3]>,
    pub v: Vec<[f64; 3]>,
    pub mass: Vec<f64>,
    pub w: Vec<[f64; 3]>,
    pub sigma: Vec<f64>,
    /// Planned lateral aerodynamic acceleration ℓ [m/s²] (zero without aerodynamic steering).
    pub lift: Vec<[f64; 3]>,
    /// Σ‖ν‖₁ [m/s] (0 for SOCP 1).
    pub virtual_control: f64,
}

impl Trajectory {
    pub fn from_solution(p: &Problem, lay: &Layout, x: &[f64]) -> Trajectory {
        let nn = p.nodes;
        let dt = p.dt();
        let node3 = |f: &dyn Fn(usize) -> usize, s: f64| (0..3).map(|i| x[f(i)] * s).collect::<Vec<_>>();
        let mut tr = Trajectory { t: vec![], r: vec![], v: vec![], mass: vec![], w: vec![], sigma: vec![], lift: vec![], virtual_control: 0.0 };
        for k in 0..nn {
            tr.t.push(p.t0 + k as f64 * dt);
            tr.r.push(node3(&|i| lay.r(k, i), L).try_into().unwrap());
            tr.v.push(node3(&|i| lay.v(k, i), V).try_into().unwrap());
            tr.mass.push(p.vehicle.mass * x[lay.z(k)].exp());
            tr.w.push(node3(&|i| lay.w(k, i), A).try_into().unwrap());
            tr.sigma.push(x[lay.sigma(k)] * A);
            tr.lift.push(if lay.has_lift { node3(&|i| lay.lift(k, i), A).try_into().unwrap() } else { [0.0; 3] });
        }
        if lay.has_nu {
            tr.virtual_control = (0..nn - 1).flat_map(|k| (0..3).map(move |i| (k, i))).map(|(k, i)| x[lay.nu(k, i)].abs() * V).sum();
        }
        tr
    }

    /// max_k (σ − ‖w‖) [m/s²]: ≈ 0 when the relaxation is lossless.
    pub fn relaxation_gap(&self) -> f64 {
        self.w.iter().zip(&self.sigma).map(|(w, s)| s - norm(w)).fold(0.0, f64::max)
    }

    /// The relaxation gap over the nodes whose σ is clearly above the minimum thrust
    /// (σ m > `COAST_THRUST_FACTOR` T_min, the guidance's coast threshold), before the final
    /// landing burn. At the minimum the plan may ask for less thrust than the
    /// engine gives (‖w‖ < σ = T_min/m); the command is then the minimum thrust, which the plan's
    /// mass budget (σ) already pays for. In the final burn (the trailing nodes with thrust above
    /// `FINAL_BURN_FRACTION` of `thrust_max`, and the node that ramps into it) a thrust-limited
    /// plan can show σ > ‖w‖: it lightens itself to reach the terminal state at the thrust limit;
    /// the command m_nav‖w‖ still delivers the planned acceleration, the engine being rated far
    /// above the planned limit (DESIGN.md §6: 3 MN against 300 kN).
    pub fn relaxation_gap_above_minimum(&self, thrust_min: f64, thrust_max: f64) -> f64 {
        let mut n = self.w.len();
        while n > 0 && self.sigma[n - 1] * self.mass[n - 1] >= FINAL_BURN_FRACTION * thrust_max {
            n -= 1;
        }
        let n = n.saturating_sub(1);
        self.w[..n]
            .iter()
            .zip(&self.sigma)
            .zip(&self.mass)
            .filter(|((_, s), m)| **s * **m > COAST_THRUST_FACTOR * thrust_min)
            .map(|((w, s), _)| s - norm(w))
            .fold(0.0, f64::max)
    }

    pub fn propellant(&self) -> f64 {
        self.mass[0] - self.mass[self.mass.len() - 1]
    }
}

impl ConeProgram {
    /// The cones in Clarabel's types, in row order.
    pub fn clarabel_cones(&self) -> Vec<SupportedConeT<f64>> {
        self.cones
            .iter()
            .map(|&(k, d)| match k {
                "zero" => SupportedConeT::ZeroConeT(d),
                "nonneg" => SupportedConeT::NonnegativeConeT(d),
                _ => SupportedConeT::SecondOrderConeT(d),
            })
            .collect()
    }

    /// The problem data as JSON (CSC arrays), for solving the same problem with other solvers.
    pub fn to_json(&self) -> String {
        let list = |v: &[f64]| v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(",");
        let ilist = |v: &[usize]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",");
        let cones = self.cones.iter().map(|(k, d)| format!("[\"{k}\",{d}]")).collect::<Vec<_>>().join(",");
        format!(
            "{{\"n\":{},\"m\":{},\"q\":[{}],\"b\":[{}],\"A\":{{\"colptr\":[{}],\"rowval\":[{}],\"nzval\":[{}]}},\"cones\":[{}]}}",
            self.n,
            self.b.len(),
            list(&self.q),
            list(&self.b),
            ilist(&self.a.colptr),
            ilist(&self.a.rowval),
            list(&self.a.nzval),
            cones
        )
    }
}

/// The lossless mass expansion of Açıkmeşe & Ploen: z_e[k] = ln(1 − α ρ2 t_k), the mass of a
/// full-thrust burn from now (clamped to the dry mass by the bounds).
pub fn max_thrust_mass_profile(veh: &Vehicle, nodes: usize, dt: f64) -> Vec<f64> {
    let alpha = 1.0 / (veh.isp * crate::onboard::G0);
    let z_min = (veh.dry_mass / veh.mass).ln();
    (0..nodes).map(|k| (1.0 - alpha * veh.thrust_max / veh.mass * k as f64 * dt).max(1e-9).ln().max(z_min)).collect()
}

/// Golden-section search of a unimodal cost on [lo, hi] after a coarse scan that steps over an
/// infeasible wall (None); returns (argmin, min).
pub fn minimise_scalar(f: &mut impl FnMut(f64) -> Option<f64>, lo: f64, hi: f64, scan: usize, tol: f64) -> Option<(f64, f64)> {
    let xs: Vec<f64> = (0..=scan).map(|i| lo + (hi - lo) * i as f64 / scan as f64).collect();
    let vals: Vec<Option<f64>> = xs.iter().map(|&x| f(x)).collect();
    let (ib, _) = vals.iter().enumerate().filter_map(|(i, v)| v.map(|v| (i, v))).min_by(|a, b| a.1.total_cmp(&b.1))?;
    let (mut a, mut b) = (xs[ib.saturating_sub(1)], xs[(ib + 1).min(scan)]);
    let gr = (5f64.sqrt() - 1.0) / 2.0;
    let inf = |v: Option<f64>| v.unwrap_or(f64::INFINITY);
    let (mut c, mut d) = (b - gr * (b - a), a + gr * (b - a));
    let (mut fc, mut fd) = (inf(f(c)), inf(f(d)));
    while b - a > tol {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - gr * (b - a);
            fc = inf(f(c));
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + gr * (b - a);
            fd = inf(f(d));
        }
    }
    let x = 0.5 * (a + b);
    f(x).map(|v| (x, v)).or(Some((xs[ib], vals[ib].unwrap())))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A drag-free SOCP 1 from (r0, v0) at t = 0 to the pad at `tf`, burning from now, with the
    /// max-thrust mass expansion; the tests change what they need with struct-update syntax.
    fn drag_free(veh: Vehicle, r0: [f64; 3], v0: [f64; 3], tf: f64, nodes: usize, stage: Stage) -> Problem {
        let dt = tf / (nodes - 1) as f64;
        Problem {
            r0,
            v0,
            w0: None,
            t0: 0.0,
            tf,
            nodes,
            vehicle: veh,
            drag: AffineDrag::none(nodes),
            z_expansion: max_thrust_mass_profile(&veh, nodes, dt),
            v_td: 0.0,
            incidence: None,
            lift: None,
            burns: BurnSchedule::always(nodes),
            stage,
            landing_error_weight: None,
            defects: Vec::new(),
            lift_linearisation: Vec::new(),
        }
    }

    /// The vertical landing of the ignition tests (T ∈ [60, 150] kN, 5 t, no drag): 3 km at
    /// −100 m/s with 25 s to go, on 50 nodes.
    fn vertical_landing() -> (Vehicle, Problem) {
        let veh = Vehicle { mass: 5000.0, dry_mass: 2750.0, isp: 282.0, thrust_min: 60e3, thrust_max: 150e3, tilt_max: 0.3, thrust_rate_max: f64::INFINITY };
        (veh, drag_free(veh, [0.0, 0.0, 3000.0], [0.0, 0.0, -100.0], 25.0, 50, Stage::Socp1 { v_relax: 0.0, w_vz: 10.0 }))
    }

    fn solved(p: &Problem) -> (SolverStatus, Trajectory) {
        let (sol, tr) = p.solve_trajectory(100).unwrap();
        (sol.status, tr)
    }

    /// spec/descendo.md §14.2: the 1-D fuel-optimal landing (no drag, constant g, T ∈ [300, 900]
    /// kN, Isp 300 s, 28 t from 3000 m at −250 m/s, t_f free). The analytic optimum is one
    /// min→max switch at 7.313 s, t_f = 16.951 s, 3693.93 kg of propellant.
    fn one_d(tf: f64, nodes: usize) -> Option<Trajectory> {
        let veh = Vehicle { mass: 28_000.0, dry_mass: 10_000.0, isp: 300.0, thrust_min: 300e3, thrust_max: 900e3, tilt_max: 0.0, thrust_rate_max: f64::INFINITY };
        let p = drag_free(veh, [0.0, 0.0, 3000.0], [0.0, 0.0, -250.0], tf, nodes, Stage::Socp1 { v_relax: 0.0, w_vz: 0.0 });
        let (s, tr) = p.solve_trajectory(100).ok()?;
        matches!(s.status, SolverStatus::Solved | SolverStatus::AlmostSolved).then_some(tr)
    }

    /// The defect and steering-linearisation rows in their scaled units: a solution satisfies
    /// v[k+1] − v[k] − Δt/2 (a[k] + a[k+1]) = δv, the Hermite position rule + δr, and
    /// ℓ·u − c·(v − v*) = 0, in SI.
    #[test]
    fn defects_and_the_linearised_steering_enter_the_rows_in_si() {
        let (_, base) = vertical_landing();
        let base = Problem { vehicle: Vehicle { thrust_min: 0.0, ..base.vehicle }, ..base };
        let n = base.nodes;
        let (dv, dr) = ([0.05, -0.02, 0.02], [0.01, 0.03, -0.02]);
        let u = [0.0, 0.0, 1.0];
        let c = [0.004, -0.002, 0.0];
        let v_ref = [[3.0, -1.0, -90.0]; 50];
        let p = Problem {
            defects: vec![Defect { r: dr, v: dv }; n - 1],
            lift: Some(vec![(u, 2.0); n]),
            lift_linearisation: (0..n).map(|k| (c, v_ref[k])).collect(),
            ..base
        };
        let (status, tr) = solved(&p);
        assert_eq!(status, SolverStatus::Solved);
        let dt = p.dt();
        let g = [0.0, 0.0, -crate::onboard::G0];
        for k in 0..n - 1 {
            let a = |j: usize| -> [f64; 3] { std::array::from_fn(|i| tr.w[j][i] + tr.lift[j][i] + g[i]) };
            let (a0, a1) = (a(k), a(k + 1));
            for i in 0..3 {
                let v_rule = tr.v[k][i] + 0.5 * dt * (a0[i] + a1[i]);
                let r_rule = tr.r[k][i] + 0.5 * dt * (tr.v[k][i] + tr.v[k + 1][i]) - dt * dt / 12.0 * (a1[i] - a0[i]);
                assert!((tr.v[k + 1][i] - v_rule - dv[i]).abs() < 1e-6, "node {k} axis {i}: v defect {}", tr.v[k + 1][i] - v_rule);
                assert!((tr.r[k + 1][i] - r_rule - dr[i]).abs() < 1e-6, "node {k} axis {i}: r defect {}", tr.r[k + 1][i] - r_rule);
            }
        }
        for k in 0..n {
            let l = &tr.lift[k];
            let row = l[0] * u[0] + l[1] * u[1] + l[2] * u[2] - (0..3).map(|i| c[i] * (tr.v[k][i] - v_ref[k][i])).sum::<f64>();
            assert!(row.abs() < 1e-6, "node {k}: ℓ·u − c·(v − v*) = {row}");
        }
    }

    /// The two-problem approach's first problem: 5 km off with 25 s to go the pad is out of the
    /// vertical landing's reach (pinpoint infeasible); the nearest-point problem lands softly on
    /// the ground at the point nearest the pad, which is minimal: a pinpoint landing there is
    /// feasible, 2 % nearer it is not.
    #[test]
    fn out_of_reach_the_nearest_point_landing_is_soft_and_minimal() {
        let (_, base) = vertical_landing();
        let base = Problem { vehicle: Vehicle { thrust_min: 0.0, ..base.vehicle }, ..base };
        let far = Problem { r0: [5000.0, 0.0, 3000.0], ..base.clone() };
        assert!(matches!(solved(&far).0, SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible));
        let (status, tr) = solved(&Problem { landing_error_weight: Some(100.0), ..far.clone() });
        assert_eq!(status, SolverStatus::Solved);
        let last = tr.r.len() - 1;
        let (x, y) = (tr.r[last][0], tr.r[last][1]);
        eprintln!("nearest point ({x:.1}, {y:.1}) m, {:.1} kg", tr.propellant());
        assert!(x > 0.0 && x < 5000.0 && y.abs() < 1e-3 && tr.r[last][2].abs() < 1e-3, "({x}, {y}, {})", tr.r[last][2]);
        assert!(tr.v[last][0].abs() < 1e-3 && tr.v[last][1].abs() < 1e-3 && tr.v[last][2] <= 1e-6, "{:?}", tr.v[last]);
        // the same landing as a pinpoint problem with the pad moved there, and 2 % nearer
        let moved = |f: f64| Problem { r0: [5000.0 - f * x, 0.0, 3000.0], ..base.clone() };
        assert!(matches!(solved(&moved(1.0)).0, SolverStatus::Solved | SolverStatus::AlmostSolved));
        assert!(matches!(solved(&moved(0.98)).0, SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible));
        // a reachable pad: the nearest point is the pad
        let (_, near) = solved(&Problem { landing_error_weight: Some(100.0), r0: [300.0, 0.0, 3000.0], ..base.clone() });
        assert!(near.r[last][0].hypot(near.r[last][1]) < 0.01, "{:?}", near.r[last]);
    }

    #[test]
    fn one_dimensional_fuel_optimal_landing_matches_the_analytic_optimum() {
        for nodes in [50, 100] {
            let mut f = |tf: f64| one_d(tf, nodes).map(|t| t.propellant());
            let (tf, fuel) = minimise_scalar(&mut f, 14.0, 24.0, 20, 0.005).unwrap();
            eprintln!("N = {nodes}: t_f = {tf:.3} s, propellant {fuel:.2} kg (analytic 16.951 s, 3693.93 kg)");
            assert!(((fuel - 3693.93) / 3693.93).abs() < 1e-3, "N = {nodes}: propellant {fuel} kg vs 3693.93");
            assert!((tf - 16.951).abs() < 0.1, "N = {nodes}: t_f {tf} vs 16.951");
            let tr = one_d(tf, nodes).unwrap();
            // lossless: σ = ‖w‖ on every node, and the thrust stays within its bounds
            assert!(tr.relaxation_gap() < 1e-4, "gap {}", tr.relaxation_gap());
            for (w, m) in tr.w.iter().zip(&tr.mass) {
                let t = norm(w) * m;
                assert!(t > 300e3 * 0.99 && t < 900e3 * 1.001, "thrust {t}");
            }
            let last = tr.r.len() - 1;
            // within the solver's feasibility tolerance, 1e-6 in scaled units (L = 1 km, V = 100 m/s)
            assert!(norm(&tr.r[last]) < 1e-6 * L && norm(&tr.v[last]) < 1e-6 * V, "terminal {:e} m, {:e} m/s", norm(&tr.r[last]), norm(&tr.v[last]));
        }
    }

    /// spec/descendo.md §7 on a vertical landing with a deep-throttle-free engine (T ∈ [60, 150]
    /// kN, 5 t, no drag): 3 km at −100 m/s with 25 s to go (the earliest landing, coast then full
    /// thrust, is at ≈ 22.5 s) cannot burn all the way (at ≥ 60 kN the stage stops within 2.3 km),
    /// so the relaxed stage (T_min = 0) places the burn, the
    /// ignition node follows from it, and the lossless stage coasts engine-off before it and
    /// burns within the bounds after it, to the pad.
    #[test]
    fn coast_then_ignition_lands_within_the_thrust_bounds() {
        let (veh, base) = vertical_landing();
        let nodes = base.nodes;
        let problem = |vehicle: Vehicle, ignition: usize, z_expansion: Option<Vec<f64>>| Problem {
            vehicle,
            burns: BurnSchedule::ignition_at(nodes, ignition),
            z_expansion: z_expansion.unwrap_or(base.z_expansion.clone()),
            ..base.clone()
        };
        // burning from now at ≥ 60 kN is infeasible
        let (status, _) = solved(&problem(veh, 0, None));
        assert!(!matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved), "{status:?}");
        let relaxed_vehicle = Vehicle { thrust_min: 0.0, ..veh };
        let (status, relaxed) = solved(&problem(relaxed_vehicle, 0, None));
        assert_eq!(status, SolverStatus::Solved);
        let k_ig = crate::descendo::ignition::ignition_node(&relaxed, veh.thrust_min);
        assert!(k_ig > 10 && k_ig < nodes - 3, "ignition node {k_ig}");
        let z_e = relaxed.mass.iter().map(|m| (m / veh.mass).ln()).collect();
        let (status, tr) = solved(&problem(veh, k_ig, Some(z_e)));
        assert_eq!(status, SolverStatus::Solved);
        for k in 0..nodes {
            let thrust = norm(&tr.w[k]) * tr.mass[k];
            if k < k_ig {
                assert!(thrust < 1.0 && tr.sigma[k].abs() < 1e-6, "node {k}: {thrust} N before ignition");
            } else {
                assert!(thrust > 0.99 * veh.thrust_min && thrust < 1.001 * veh.thrust_max, "node {k}: {thrust} N");
                assert!(tr.sigma[k] - norm(&tr.w[k]) < 1e-3, "node {k}: not lossless");
            }
        }
        let last = nodes - 1;
        // SOCP 1 with v_relax = 0: at rest on the pad
        assert!(norm(&tr.r[last]) < 1e-6 * L && norm(&tr.v[last]) < 1e-6 * V);
        // the lossless burn costs at least the relaxed one, and not much more (one node of timing)
        assert!(tr.propellant() >= relaxed.propellant() - 0.5 && tr.propellant() < 1.1 * relaxed.propellant());
    }

    /// The burn times of the mass bounds (spec/descendo.md §7's t⁺/t⁻) for a re-entry burn on
    /// nodes 0–2, a coast, and a landing burn from node 6 (Δt = 1 s): t⁺ counts the full
    /// intervals plus a half at each window edge, t⁻ one interval less per ignition after a coast.
    #[test]
    fn burn_times_count_half_intervals_at_the_window_edges() {
        let b = BurnSchedule::windows(10, &[(0, 3), (6, 10)]);
        assert_eq!(b.burn_windows(), vec![(0, 3), (6, 10)]);
        assert_eq!(b.burn_time(2, 1.0), (2.0, 2.0));
        assert_eq!(b.burn_time(6, 1.0), (3.0, 2.0)); // 2 full + 2 halves; one ignition
        assert_eq!(b.burn_time(9, 1.0), (6.0, 5.0));
        // the single ignition of spec §7: t⁺ = t + Δt/2, t⁻ = t − Δt/2 from the ignition node
        let one = BurnSchedule::ignition_at(10, 4);
        assert_eq!(one.burn_time(4, 1.0), (0.5, 0.0));
        assert_eq!(one.burn_time(7, 1.0), (3.5, 2.5));
        assert_eq!(BurnSchedule::always(10).burn_time(7, 1.0), (7.0, 7.0));
    }

    /// Two burns (DRL's re-entry burn, cut-off and landing burn, DESIGN.md §5) on the vertical
    /// landing of `coast_then_ignition_lands_within_the_thrust_bounds`: a 1.8 s burn from now, a
    /// coast, then the landing burn from the relaxed stage's ignition node. The lossless stage
    /// keeps the engine off between the windows and within [T_min, T_max] inside them, lands at
    /// rest, and the trapezoidal mass update across both window edges stays within the bounds.
    #[test]
    fn reentry_burn_cut_off_and_landing_burn_stay_within_the_thrust_bounds() {
        let (veh, base) = vertical_landing();
        let nodes = base.nodes;
        let (status, relaxed) = solved(&Problem { vehicle: Vehicle { thrust_min: 0.0, ..veh }, ..base.clone() });
        assert_eq!(status, SolverStatus::Solved);
        let k_ig = crate::descendo::ignition::ignition_node(&relaxed, veh.thrust_min);
        let burns = BurnSchedule::windows(nodes, &[(0, 4), (k_ig, nodes)]);
        let z_e = relaxed.mass.iter().map(|m| (m / veh.mass).ln()).collect();
        let (status, tr) = solved(&Problem { burns: burns.clone(), z_expansion: z_e, ..base.clone() });
        assert_eq!(status, SolverStatus::Solved, "windows {:?}", burns.burn_windows());
        for k in 0..nodes {
            let thrust = norm(&tr.w[k]) * tr.mass[k];
            if burns.is_on(k) {
                assert!(thrust > 0.99 * veh.thrust_min && thrust < 1.001 * veh.thrust_max, "node {k}: {thrust} N");
                assert!(tr.sigma[k] - norm(&tr.w[k]) < 1e-3, "node {k}: not lossless");
            } else {
                assert!(thrust < 1.0 && tr.sigma[k].abs() < 1e-6, "node {k}: {thrust} N in the coast");
                if !burns.is_on(k - 1) {
                    assert!((tr.mass[k] - tr.mass[k - 1]).abs() < 1e-3, "node {k}: mass changes in the coast");
                }
            }
        }
        let last = nodes - 1;
        assert!(norm(&tr.r[last]) < 1e-6 * L && norm(&tr.v[last]) < 1e-6 * V);
        // the first burn is not free: it costs at least its t⁺ (3.5 intervals, 1.8 s) at the
        // minimum thrust
        let first_burn = veh.mass - tr.mass[4];
        let t_burn = burns.burn_time(4, base.dt()).0;
        assert!(first_burn >= 60e3 * t_burn / (veh.isp * crate::onboard::G0) * 0.99, "{first_burn} kg in {t_burn} s");
    }

    /// A shallow re-entry: the retrograde direction is 62° from vertical, beyond the 45° tilt bound.
    /// Where the incidence limit holds the thrust within 2° of retrograde, the tilt cone widens to
    /// admit it (with both bounds as given no thrust would satisfy them, and the lossless lower
    /// bound forbids zero thrust): the problem solves and the first thrust is within 2° of u.
    #[test]
    fn incidence_limit_beyond_the_tilt_bound_is_feasible() {
        let veh = Vehicle { mass: 5000.0, dry_mass: 2750.0, isp: 282.0, thrust_min: 3e3, thrust_max: 150e3, tilt_max: 45f64.to_radians(), thrust_rate_max: f64::INFINITY };
        let nodes = 30;
        let (r0, v0) = ([-2000.0, 0.0, 3000.0], [150.0, 0.0, -80.0]);
        let speed = norm(&v0);
        let u = [-v0[0] / speed, -v0[1] / speed, -v0[2] / speed];
        let mut dirs = vec![None; nodes];
        dirs[0] = Some(u);
        let p = Problem {
            incidence: Some((dirs, 2f64.to_radians().cos())),
            ..drag_free(veh, r0, v0, 40.0, nodes, Stage::Socp1 { v_relax: 0.0, w_vz: 10.0 })
        };
        assert!(u[2].acos().to_degrees() > 60.0);
        let (status, tr) = solved(&p);
        assert_eq!(status, SolverStatus::Solved);
        let w = tr.w[0];
        let angle = ((w[0] * u[0] + w[1] * u[1] + w[2] * u[2]) / norm(&w)).clamp(-1.0, 1.0).acos().to_degrees();
        assert!(angle <= 2.0 + 1e-3, "first thrust {angle}° from retrograde");
    }

    /// SOCP 1 keeps the stage above the ground (r_z ≥ 0 at every node). A stage at 5 m falling
    /// at 30 m/s with 20 s to go cannot stop above the ground (at 600 kN on 10.7 t it needs
    /// 9.8 m): SOCP 1 is infeasible, where without the bound its plan dips below the pad and climbs
    /// back (a closed-loop DRL plan went 87 m under it). From 20 m the same stage gets a plan that
    /// stays above the ground.
    #[test]
    fn socp1_plans_stay_above_the_ground() {
        let veh = Vehicle { mass: 10_700.0, dry_mass: 2750.0, isp: 282.0, thrust_min: 60e3, thrust_max: 600e3, tilt_max: 0.7, thrust_rate_max: f64::INFINITY };
        let from = |h: f64| {
            solved(&Problem { drag: AffineDrag::frozen(&[0.04; 50]), ..drag_free(veh, [0.0, 0.0, h], [0.0, 0.0, -30.0], 20.0, 50, Stage::Socp1 { v_relax: 10.0, w_vz: 10.0 }) })
        };
        let (status, _) = from(5.0);
        assert!(matches!(status, SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible), "{status:?}");
        let (status, tr) = from(20.0);
        assert!(matches!(status, SolverStatus::Solved), "{status:?}");
        let lowest = tr.r[1..tr.r.len() - 1].iter().map(|r| r[2]).fold(f64::INFINITY, f64::min);
        assert!(lowest > -1e-3, "{lowest} m");     // the solver's feasibility tolerance (1e-6 km)
    }

    #[test]
    fn infeasible_problem_is_reported() {
        // 1000 m/s down at 500 m: no thrust can stop it.
        let veh = Vehicle { mass: 5000.0, dry_mass: 2750.0, isp: 282.0, thrust_min: 3e3, thrust_max: 300e3, tilt_max: 0.7, thrust_rate_max: f64::INFINITY };
        let p = Problem {
            z_expansion: vec![0.0; 20],
            v_td: 0.5,
            ..drag_free(veh, [0.0, 0.0, 500.0], [0.0, 0.0, -1000.0], 5.0, 20, Stage::Socp1 { v_relax: 10.0, w_vz: 10.0 })
        };
        let s = solve(&p.build().unwrap(), 100).unwrap();
        assert!(!matches!(s.status, SolverStatus::Solved | SolverStatus::AlmostSolved), "{:?}", s.status);
    }
}
