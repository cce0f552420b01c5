//! Damped harmonic oscillator, the adapter's end-to-end test model:
//!   ẍ = −ω² (x − u) − 2 ζ ω ẋ,   x(t0) = x0, ẋ(t0) = v0,
//! integrated with RK4 on internal sub-steps of at most `max_dt`, so any communication step works.
//! For u = const and ζ < 1 the analytic solution is
//!   x(t) = u + e^{−ζωτ} [ (x0−u) cos ω_d τ + (v0 + ζω (x0−u))/ω_d sin ω_d τ ],  τ = t − t0,  ω_d = ω√(1−ζ²).
//! Two test hooks (tunable Booleans) inject a NaN or a panic into the next step, so tests can
//! check that the adapter turns them into fmi2Discard / fmi2Fatal without crashing the host.

use model_description::*;

#[derive(Clone)]
pub struct Vars {
    omega: RealVar,
    zeta: RealVar,
    x0: RealVar,
    v0: RealVar,
    max_dt: RealVar,
    gain: RealVar,
    label: StringVar,
    inject_nan: BooleanVar,
    inject_panic: BooleanVar,
    u: RealVar,
    x: RealVar,
    v: RealVar,
    y_ft: RealVar,
    steps: IntegerVar,
    at_rest: BooleanVar,
    label_out: StringVar,
    resource_text: StringVar,
}

pub struct Oscillator {
    vars: Vars,
    /// First line of resources/probe.txt, or "" when the resources folder was not found.
    resource_text: String,
    x: f64,
    v: f64,
    omega: f64,
    zeta: f64,
    max_dt: f64,
    steps: i32,
    /// exit_initialization has run (ω, ζ and the step bound come from the parameters then).
    initialised: bool,
}

impl Oscillator {
    fn rhs(&self, x: f64, v: f64, u: f64) -> (f64, f64) {
        (v, -self.omega * self.omega * (x - u) - 2.0 * self.zeta * self.omega * v)
    }

    fn write_outputs(&self, io: &mut Store) {
        io.set_real(self.vars.x, self.x);
        io.set_real(self.vars.v, self.v);
        io.set_integer(self.vars.steps, self.steps);
        io.set_boolean(self.vars.at_rest, self.x.abs() < 1e-6 && self.v.abs() < 1e-6);
        let l = io.string(self.vars.label).to_string();
        io.set_string(self.vars.label_out, &l);
        io.set_string(self.vars.resource_text, &self.resource_text);
        self.calculate_feedthrough(io);
    }

    fn calculate_feedthrough(&self, io: &mut Store) {
        let y = io.real(self.vars.gain) * io.real(self.vars.u);
        io.set_real(self.vars.y_ft, y);
    }
}

impl Model for Oscillator {
    type Vars = Vars;

    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "Oscillator",
            model_name: "Oscillator",
            description: "Damped harmonic oscillator (adapter test model)",
            author: "RLV benchmark team",
            version: env!("CARGO_PKG_VERSION"),
            step_size: 0.01,
            start_time: 0.0,
            stop_time: 10.0,
            can_handle_variable_communication_step_size: true,
            log_categories: &[],
            documentation: || "<h2>Model</h2><p>ẍ = −ω²(x − u) − 2ζωẋ, RK4 on sub-steps ≤ max_dt. \
                Analytic solution for constant u and ζ &lt; 1: x(t) = u + e^{−ζωτ}[(x0−u) cos ω_dτ + \
                (v0 + ζω(x0−u))/ω_d sin ω_dτ]. Test hooks: <code>test.inject_nan</code>, \
                <code>test.inject_panic</code>.</p>"
                .into(),
        }
    }

    fn declare(d: &mut Declarations) -> Result<Vars, DeclError> {
        let tunable = Variability::Tunable;
        Ok(Vars {
            omega: d.real_var(d.parameter("omega").start(2.0).unit("rad/s").min(1e-6).describe("natural frequency ω"))?,
            zeta: d.real_var(d.parameter("zeta").start(0.1).unit("1").range(0.0, 0.999).describe("damping ratio ζ"))?,
            x0: d.add_parameter("x0", 1.0, "m", "initial position")?,
            v0: d.add_parameter("v0", 0.0, "m/s", "initial velocity")?,
            max_dt: d.real_var(d.parameter("max_dt").start(1e-3).unit("s").range(1e-6, 1.0).describe("largest internal RK4 step"))?,
            gain: d.real_var(d.parameter("gain").variability(tunable).start(3.0).describe("feedthrough gain of y_ft = gain·u"))?,
            label: d.string_var(d.parameter("label").start("osc").describe("free text copied to label_out"))?,
            inject_nan: d.boolean_var(d.parameter("test.inject_nan").variability(tunable).start(false).describe("test hook: next step produces NaN"))?,
            inject_panic: d.boolean_var(d.parameter("test.inject_panic").variability(tunable).start(false).describe("test hook: next step panics"))?,
            u: d.real_var(d.input("u").start(0.0).unit("m").range(-100.0, 100.0).describe("equilibrium position (input)"))?,
            x: d.add_output("x", "m", "position")?,
            v: d.add_output("v", "m/s", "velocity")?,
            y_ft: d.real_var(d.output("y_ft").unit("m").depends_on(&["u"]).describe("gain·u, direct feedthrough"))?,
            steps: d.integer_var(d.output("steps").describe("internal RK4 steps taken"))?,
            at_rest: d.boolean_var(d.output("at_rest").describe("|x|, |v| < 1e-6"))?,
            label_out: d.string_var(d.real("label_out", Causality::Output, Variability::Discrete).describe("copy of label"))?,
            resource_text: d.string_var(d.real("resource_text", Causality::Output, Variability::Discrete).describe("first line of resources/probe.txt (\"\" if not found): shows where the adapter located resources/"))?,
        })
    }

    fn instantiate(ctx: &InstanceContext, vars: &Vars, _log: &Logger) -> Result<Self, String> {
        let resource_text = ctx
            .resource_dir
            .as_ref()
            .and_then(|d| std::fs::read_to_string(d.join("probe.txt")).ok())
            .map(|s| s.lines().next().unwrap_or("").to_string())
            .unwrap_or_default();
        Ok(Oscillator { vars: vars.clone(), resource_text, x: 0.0, v: 0.0, omega: 0.0, zeta: 0.0, max_dt: 1e-3, steps: 0, initialised: false })
    }

    fn exit_initialization(&mut self, io: &mut Store, _experiment: &Experiment, _log: &Logger) -> Result<(), String> {
        self.omega = io.real(self.vars.omega);
        self.zeta = io.real(self.vars.zeta);
        self.max_dt = io.real(self.vars.max_dt);
        self.x = io.real(self.vars.x0);
        self.v = io.real(self.vars.v0);
        self.steps = 0;
        self.initialised = true;
        self.write_outputs(io);
        Ok(())
    }

    fn do_step(&mut self, io: &mut Store, t: f64, h: f64, _log: &Logger) -> StepResult {
        if io.boolean(self.vars.inject_panic) {
            panic!("test hook test.inject_panic");
        }
        let u = io.real(self.vars.u);
        // The fewest sub-steps of at most max_dt; the 1e-9 guard keeps 0.01/0.001 at 10, not 11.
        let n = (h / self.max_dt - 1e-9).ceil().max(1.0) as usize;
        let dt = h / n as f64;
        for _ in 0..n {
            let (x, v) = (self.x, self.v);
            let (k1x, k1v) = self.rhs(x, v, u);
            let (k2x, k2v) = self.rhs(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v, u);
            let (k3x, k3v) = self.rhs(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v, u);
            let (k4x, k4v) = self.rhs(x + dt * k3x, v + dt * k3v, u);
            self.x = x + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            self.v = v + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            self.steps = self.steps.saturating_add(1);
        }
        if io.boolean(self.vars.inject_nan) {
            self.x = f64::NAN;
        }
        self.write_outputs(io);
        if !self.x.is_finite() || !self.v.is_finite() {
            return StepResult::Discard { message: format!("state became non-finite after t = {t}"), last_successful_time: t };
        }
        StepResult::Ok
    }

    fn calculate_values(&mut self, io: &mut Store, _log: &Logger) {
        self.calculate_feedthrough(io);
    }

    fn save_state(&self, w: &mut StateWriter) {
        for x in [self.x, self.v, self.omega, self.zeta, self.max_dt] {
            w.f64(x);
        }
        w.i32(self.steps);
        w.bool(self.initialised);
    }

    fn load_state(&mut self, r: &mut StateReader) -> Result<(), StateError> {
        let vals: Vec<f64> = (0..5).map(|_| r.f64()).collect::<Result<_, _>>()?;
        let steps = r.i32()?;
        let initialised = r.bool()?;
        // Before exit_initialization the parameters are not read yet (ω = 0): such a state is valid
        // and restores as it was taken (FMI 2.0 §2.1.8: any state the FMU returned may be set).
        let parameters_ok = if initialised { vals[2] > 0.0 && vals[4] > 0.0 } else { vals[4] > 0.0 };
        if !parameters_ok || steps < 0 {
            return Err(StateError("oscillator state has invalid parameters".into()));
        }
        (self.x, self.v, self.omega, self.zeta, self.max_dt, self.steps) = (vals[0], vals[1], vals[2], vals[3], vals[4], steps);
        self.initialised = initialised;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_matches_analytic_solution() {
        let d = describe::<Oscillator>().unwrap();
        let mut io = adapter::start_store(&d);
        let log = Logger::silent(&d.description.categories);
        let ctx = InstanceContext { instance_name: "t".into(), resource_dir: None, visible: false };
        let mut m = Oscillator::instantiate(&ctx, &d.vars, &log).unwrap();
        m.exit_initialization(&mut io, &Experiment { start_time: 0.0, stop_time: None }, &log).unwrap();
        let mut t = 0.0;
        for _ in 0..500 {
            assert_eq!(m.do_step(&mut io, t, 0.01, &log), StepResult::Ok);
            t += 0.01;
        }
        let (w, z) = (2.0f64, 0.1f64);
        let wd = w * (1.0 - z * z).sqrt();
        let exact = (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin());
        assert!((io.real(d.vars.x) - exact).abs() < 1e-9, "{} vs {exact}", io.real(d.vars.x));
    }
}
