//! Variable declarations: the single source of truth for every FMU variable.
//!
//! A variable is declared once (name, type, causality, variability, initial, start, unit, range,
//! description). Its value reference is assigned here, the adapter's get/set dispatch is driven by
//! it, and the modelDescription.xml and the HTML documentation are generated from it.
//! Illegal causality/variability/initial combinations (FMI 2.0 §2.2.7) are refused when declared.

use std::collections::HashSet;
use std::fmt;

/// FMI 2.0 causality (§2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// FMI 2.0 variability (§2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI 2.0 `initial` attribute (§2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

impl Initial {
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// The FMI base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

impl BaseType {
    pub fn as_str(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }
}

/// A typed start value.
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Start {
    pub fn base_type(&self) -> BaseType {
        match self {
            Start::Real(_) => BaseType::Real,
            Start::Integer(_) => BaseType::Integer,
            Start::Boolean(_) => BaseType::Boolean,
            Start::String(_) => BaseType::String,
        }
    }
}

impl fmt::Display for Start {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Start::Real(v) => write!(f, "{v}"),
            Start::Integer(v) => write!(f, "{v}"),
            Start::Boolean(v) => write!(f, "{v}"),
            Start::String(v) => write!(f, "\"{v}\""),
        }
    }
}

/// What a Set does with a Real value outside the declared [min, max].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutOfRange {
    /// Refuse the value: the variable keeps its previous value, the call returns fmi2Error.
    Refuse,
    /// Clamp the value into [min, max] and return fmi2Warning with a logged message.
    Saturate,
}

/// One declared variable. Built with [`Declarations`]; immutable afterwards.
#[derive(Debug, Clone)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    /// Index into the per-type value array of the [`crate::Store`].
    pub slot: usize,
    pub base_type: BaseType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub start: Option<Start>,
    pub unit: Option<String>,
    pub description: String,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub out_of_range: OutOfRange,
    /// Inputs (by name) this output depends on directly at a communication point (CS feedthrough).
    pub depends_on: Vec<String>,
    /// Not computed by any model yet: the variable holds its start value (documented as such).
    pub pending: Option<String>,
}

impl Variable {
    /// The `initial` value that applies, explicit or the default of the FMI table.
    pub fn effective_initial(&self) -> Option<Initial> {
        self.initial.or_else(|| default_initial(self.causality, self.variability))
    }

    /// May Set* change this variable before Initialization Mode (state Instantiated)?
    pub fn settable_instantiated(&self) -> bool {
        self.variability != Variability::Constant
            && (self.causality == Causality::Input
                || matches!(self.effective_initial(), Some(Initial::Exact | Initial::Approx)))
    }

    /// May Set* change this variable in Initialization Mode?
    pub fn settable_initialization(&self) -> bool {
        self.variability != Variability::Constant
            && (self.causality == Causality::Input || self.effective_initial() == Some(Initial::Exact))
    }

    /// May Set* change this variable at a communication point (stepComplete)?
    pub fn settable_step(&self) -> bool {
        self.causality == Causality::Input
            || (self.causality == Causality::Parameter && self.variability == Variability::Tunable)
    }
}

/// Why a declaration was refused.
#[derive(Debug, Clone, PartialEq)]
pub struct DeclError(pub String);

impl fmt::Display for DeclError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for DeclError {}

/// The default `initial` for a (causality, variability) pair, or None where `initial` is not
/// allowed (inputs, independent) or the pair itself is illegal. FMI 2.0 §2.2.7 table.
pub fn default_initial(c: Causality, v: Variability) -> Option<Initial> {
    use Causality as C;
    use Variability as V;
    match (c, v) {
        (C::Parameter, V::Fixed | V::Tunable) => Some(Initial::Exact),
        (C::CalculatedParameter, V::Fixed | V::Tunable) => Some(Initial::Calculated),
        (C::Output | C::Local, V::Constant) => Some(Initial::Exact),
        (C::Local, V::Fixed | V::Tunable) => Some(Initial::Calculated),
        (C::Output | C::Local, V::Discrete | V::Continuous) => Some(Initial::Calculated),
        _ => None,
    }
}

/// Is the (causality, variability) pair legal at all? FMI 2.0 §2.2.7, cases (1)–(15).
pub fn combination_legal(c: Causality, v: Variability) -> bool {
    use Causality as C;
    use Variability as V;
    matches!(
        (c, v),
        (C::Parameter, V::Fixed | V::Tunable)
            | (C::CalculatedParameter, V::Fixed | V::Tunable)
            | (C::Input, V::Discrete | V::Continuous)
            | (C::Output, V::Constant | V::Discrete | V::Continuous)
            | (C::Local, _)
            | (C::Independent, V::Continuous)
    )
}

/// The `initial` values allowed for a legal (causality, variability) pair; empty where the
/// attribute must be absent.
pub fn allowed_initials(c: Causality, v: Variability) -> &'static [Initial] {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    match (c, v) {
        (C::Parameter, _) => &[I::Exact],
        (C::Output | C::Local, V::Constant) => &[I::Exact],
        (C::CalculatedParameter, _) | (C::Local, V::Fixed | V::Tunable) => &[I::Approx, I::Calculated],
        (C::Output | C::Local, V::Discrete | V::Continuous) => &[I::Exact, I::Approx, I::Calculated],
        _ => &[],
    }
}

/// Check one variable against every rule of FMI 2.0 §2.2.7 that a declaration can break.
pub fn check_variable(v: &Variable) -> Result<(), DeclError> {
    let err = |m: String| Err(DeclError(format!("variable '{}': {m}", v.name)));
    if v.name.is_empty() || v.name.chars().any(|c| matches!(c, '\r' | '\n' | '\t')) {
        return err("a flat name must be non-empty and free of CR, LF and TAB".into());
    }
    if !combination_legal(v.causality, v.variability) {
        return err(format!(
            "causality={} with variability={} is not a legal FMI 2.0 combination",
            v.causality.as_str(),
            v.variability.as_str()
        ));
    }
    if v.variability == Variability::Continuous && v.base_type != BaseType::Real {
        return err(format!("a {} variable cannot be continuous", v.base_type.as_str()));
    }
    if v.causality == Causality::Independent && v.base_type != BaseType::Real {
        return err("the independent variable must be Real".into());
    }
    let allowed = allowed_initials(v.causality, v.variability);
    if let Some(i) = v.initial
        && !allowed.contains(&i)
    {
        return err(format!("initial={} is not allowed for causality={}, variability={}", i.as_str(), v.causality.as_str(), v.variability.as_str()));
    }
    let needs_start = v.causality == Causality::Input
        || matches!(v.effective_initial(), Some(Initial::Exact | Initial::Approx));
    let forbids_start =
        v.causality == Causality::Independent || v.effective_initial() == Some(Initial::Calculated);
    match (&v.start, needs_start, forbids_start) {
        (None, true, _) => return err("a start value is required (input, or initial exact/approx)".into()),
        (Some(_), _, true) => return err("a start value is forbidden (initial=calculated or independent)".into()),
        _ => {}
    }
    if let Some(s) = &v.start {
        if s.base_type() != v.base_type {
            return err(format!("start value {s} is not of type {}", v.base_type.as_str()));
        }
        if let Start::Real(x) = s {
            if !x.is_finite() {
                return err(format!("start value {x} is not finite"));
            }
            if v.min.is_some_and(|lo| *x < lo) || v.max.is_some_and(|hi| *x > hi) {
                return err(format!("start value {x} is outside [{:?}, {:?}]", v.min, v.max));
            }
        }
    }
    if (v.min.is_some() || v.max.is_some() || v.unit.is_some())
        && v.base_type != BaseType::Real
        && (v.unit.is_some() || v.base_type != BaseType::Integer)
    {
        return err("unit/min/max are declared only on Real (min/max also on Integer) variables".into());
    }
    // negated so that a NaN bound fails the check
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if let (Some(lo), Some(hi)) = (v.min, v.max)
        && !(lo <= hi)
    {
        return err(format!("min {lo} > max {hi}"));
    }
    if !v.depends_on.is_empty() && v.causality != Causality::Output {
        return err("only outputs declare direct-feedthrough dependencies".into());
    }
    Ok(())
}

/// Collects the declarations of one model, assigning value references in declaration order.
#[derive(Debug, Default)]
pub struct Declarations {
    vars: Vec<Variable>,
    names: HashSet<String>,
    counts: [usize; 4],
}

/// Typed handle to a declared Real variable (its slot in the value store).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RealVar(pub(crate) usize);
/// Typed handle to a declared Integer variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IntegerVar(pub(crate) usize);
/// Typed handle to a declared Boolean variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BooleanVar(pub(crate) usize);
/// Typed handle to a declared String variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StringVar(pub(crate) usize);

/// Builder for one declaration; `finish` (through the typed `*_var` helpers) validates it.
#[derive(Debug, Clone)]
pub struct VarBuilder {
    var: Variable,
}

impl VarBuilder {
    fn new(name: &str, base_type: BaseType, causality: Causality, variability: Variability) -> Self {
        VarBuilder {
            var: Variable {
                name: name.to_string(),
                value_reference: 0,
                slot: 0,
                base_type,
                causality,
                variability,
                initial: None,
                start: None,
                unit: None,
                description: String::new(),
                min: None,
                max: None,
                out_of_range: if causality == Causality::Input { OutOfRange::Saturate } else { OutOfRange::Refuse },
                depends_on: Vec::new(),
                pending: None,
            },
        }
    }
    pub fn unit(mut self, unit: &str) -> Self {
        self.var.unit = Some(unit.to_string());
        self
    }
    pub fn describe(mut self, text: &str) -> Self {
        self.var.description = text.to_string();
        self
    }
    pub fn start(mut self, s: impl Into<Start>) -> Self {
        self.var.start = Some(s.into());
        self
    }
    pub fn initial(mut self, i: Initial) -> Self {
        self.var.initial = Some(i);
        self
    }
    pub fn variability(mut self, v: Variability) -> Self {
        self.var.variability = v;
        self
    }
    pub fn min(mut self, lo: f64) -> Self {
        self.var.min = Some(lo);
        self
    }
    pub fn max(mut self, hi: f64) -> Self {
        self.var.max = Some(hi);
        self
    }
    pub fn range(self, lo: f64, hi: f64) -> Self {
        self.min(lo).max(hi)
    }
    pub fn on_out_of_range(mut self, policy: OutOfRange) -> Self {
        self.var.out_of_range = policy;
        self
    }
    pub fn depends_on(mut self, inputs: &[&str]) -> Self {
        self.var.depends_on = inputs.iter().map(|s| s.to_string()).collect();
        self
    }
    /// Mark the variable as not computed by any model yet (it holds its start value).
    pub fn pending(mut self, why: &str) -> Self {
        self.var.pending = Some(why.to_string());
        self
    }
}

impl From<f64> for Start {
    fn from(v: f64) -> Self {
        Start::Real(v)
    }
}
impl From<i32> for Start {
    fn from(v: i32) -> Self {
        Start::Integer(v)
    }
}
impl From<bool> for Start {
    fn from(v: bool) -> Self {
        Start::Boolean(v)
    }
}
impl From<&str> for Start {
    fn from(v: &str) -> Self {
        Start::String(v.to_string())
    }
}

impl Declarations {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn variables(&self) -> &[Variable] {
        &self.vars
    }

    pub fn into_variables(self) -> Vec<Variable> {
        self.vars
    }

    /// Start a Real parameter (fixed, initial exact; give it a start).
    pub fn parameter(&self, name: &str) -> VarBuilder {
        VarBuilder::new(name, BaseType::Real, Causality::Parameter, Variability::Fixed)
    }
    /// Start a Real input (continuous; give it a start).
    pub fn input(&self, name: &str) -> VarBuilder {
        VarBuilder::new(name, BaseType::Real, Causality::Input, Variability::Continuous)
    }
    /// Start a Real output (continuous, initial calculated).
    pub fn output(&self, name: &str) -> VarBuilder {
        VarBuilder::new(name, BaseType::Real, Causality::Output, Variability::Continuous)
    }
    /// Start a Real calculated parameter.
    pub fn calculated_parameter(&self, name: &str) -> VarBuilder {
        VarBuilder::new(name, BaseType::Real, Causality::CalculatedParameter, Variability::Fixed)
    }
    /// Start a Real variable of any causality/variability.
    pub fn real(&self, name: &str, c: Causality, v: Variability) -> VarBuilder {
        VarBuilder::new(name, BaseType::Real, c, v)
    }

    fn push(&mut self, mut b: VarBuilder, t: BaseType) -> Result<usize, DeclError> {
        b.var.base_type = t;
        if !self.names.insert(b.var.name.clone()) {
            return Err(DeclError(format!("variable '{}' is declared twice", b.var.name)));
        }
        check_variable(&b.var).inspect_err(|_| {
            self.names.remove(&b.var.name);
        })?;
        for d in &b.var.depends_on {
            let ok = self.vars.iter().any(|v| &v.name == d && v.causality == Causality::Input);
            if !ok {
                self.names.remove(&b.var.name);
                return Err(DeclError(format!(
                    "output '{}' depends on '{d}', which is not an input declared before it",
                    b.var.name
                )));
            }
        }
        let ti = t as usize;
        let slot = self.counts[ti];
        self.counts[ti] += 1;
        b.var.slot = slot;
        // Value references are unique across all types: vr = 1 + declaration index.
        b.var.value_reference = self.vars.len() as u32 + 1;
        self.vars.push(b.var);
        Ok(slot)
    }

    pub fn real_var(&mut self, b: VarBuilder) -> Result<RealVar, DeclError> {
        self.push(b, BaseType::Real).map(RealVar)
    }
    pub fn integer_var(&mut self, mut b: VarBuilder) -> Result<IntegerVar, DeclError> {
        b.var.base_type = BaseType::Integer;
        if b.var.variability == Variability::Continuous {
            b.var.variability = if matches!(b.var.causality, Causality::Parameter | Causality::CalculatedParameter) {
                Variability::Fixed
            } else {
                Variability::Discrete
            };
        }
        self.push(b, BaseType::Integer).map(IntegerVar)
    }
    pub fn boolean_var(&mut self, mut b: VarBuilder) -> Result<BooleanVar, DeclError> {
        b.var.base_type = BaseType::Boolean;
        if b.var.variability == Variability::Continuous {
            b.var.variability = if matches!(b.var.causality, Causality::Parameter | Causality::CalculatedParameter) {
                Variability::Fixed
            } else {
                Variability::Discrete
            };
        }
        self.push(b, BaseType::Boolean).map(BooleanVar)
    }
    pub fn string_var(&mut self, mut b: VarBuilder) -> Result<StringVar, DeclError> {
        b.var.base_type = BaseType::String;
        if b.var.variability == Variability::Continuous {
            b.var.variability = Variability::Fixed;
        }
        self.push(b, BaseType::String).map(StringVar)
    }

    // Short forms for the common cases.
    pub fn add_parameter(&mut self, name: &str, start: f64, unit: &str, text: &str) -> Result<RealVar, DeclError> {
        let b = self.parameter(name).start(start).describe(text);
        self.real_var(if unit.is_empty() { b } else { b.unit(unit) })
    }
    pub fn add_input(&mut self, name: &str, start: f64, unit: &str, text: &str) -> Result<RealVar, DeclError> {
        let b = self.input(name).start(start).describe(text);
        self.real_var(if unit.is_empty() { b } else { b.unit(unit) })
    }
    pub fn add_output(&mut self, name: &str, unit: &str, text: &str) -> Result<RealVar, DeclError> {
        let b = self.output(name).describe(text);
        self.real_var(if unit.is_empty() { b } else { b.unit(unit) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legal_table_matches_fmi2_cases() {
        use Causality as C;
        use Variability as V;
        // The 15 legal cases of FMI 2.0 §2.2.7, counted independently of the implementation.
        let mut n = 0;
        for c in [C::Parameter, C::CalculatedParameter, C::Input, C::Output, C::Local, C::Independent] {
            for v in [V::Constant, V::Fixed, V::Tunable, V::Discrete, V::Continuous] {
                if combination_legal(c, v) {
                    n += 1;
                }
            }
        }
        assert_eq!(n, 15);
        assert!(!combination_legal(C::Parameter, V::Continuous));
        assert!(!combination_legal(C::Input, V::Fixed));
        assert!(!combination_legal(C::Independent, V::Discrete));
    }

    /// FMI 2.0 §2.2.7, both tables written out entry by entry (not derived from the code): for each
    /// variability (row) and causality (column), legal or not, and for the legal cases the
    /// default `initial` and the allowed set (empty: the attribute must be absent).
    #[test]
    fn causality_variability_initial_tables_of_fmi2_entry_by_entry() {
        use Causality as C;
        use Initial as I;
        use Variability as V;
        // (variability, causality, case number or None for illegal, default initial, allowed initials)
        type Row = (V, C, Option<u8>, Option<I>, &'static [I]);
        let none: &[I] = &[];
        let table: [Row; 30] = [
            (V::Constant, C::Parameter, None, None, none),
            (V::Constant, C::CalculatedParameter, None, None, none),
            (V::Constant, C::Input, None, None, none),
            (V::Constant, C::Output, Some(1), Some(I::Exact), &[I::Exact]),
            (V::Constant, C::Local, Some(2), Some(I::Exact), &[I::Exact]),
            (V::Constant, C::Independent, None, None, none),
            (V::Fixed, C::Parameter, Some(3), Some(I::Exact), &[I::Exact]),
            (V::Fixed, C::CalculatedParameter, Some(4), Some(I::Calculated), &[I::Approx, I::Calculated]),
            (V::Fixed, C::Input, None, None, none),
            (V::Fixed, C::Output, None, None, none),
            (V::Fixed, C::Local, Some(5), Some(I::Calculated), &[I::Approx, I::Calculated]),
            (V::Fixed, C::Independent, None, None, none),
            (V::Tunable, C::Parameter, Some(6), Some(I::Exact), &[I::Exact]),
            (V::Tunable, C::CalculatedParameter, Some(7), Some(I::Calculated), &[I::Approx, I::Calculated]),
            (V::Tunable, C::Input, None, None, none),
            (V::Tunable, C::Output, None, None, none),
            (V::Tunable, C::Local, Some(8), Some(I::Calculated), &[I::Approx, I::Calculated]),
            (V::Tunable, C::Independent, None, None, none),
            (V::Discrete, C::Parameter, None, None, none),
            (V::Discrete, C::CalculatedParameter, None, None, none),
            (V::Discrete, C::Input, Some(9), None, none),
            (V::Discrete, C::Output, Some(10), Some(I::Calculated), &[I::Exact, I::Approx, I::Calculated]),
            (V::Discrete, C::Local, Some(11), Some(I::Calculated), &[I::Exact, I::Approx, I::Calculated]),
            (V::Discrete, C::Independent, None, None, none),
            (V::Continuous, C::Parameter, None, None, none),
            (V::Continuous, C::CalculatedParameter, None, None, none),
            (V::Continuous, C::Input, Some(12), None, none),
            (V::Continuous, C::Output, Some(13), Some(I::Calculated), &[I::Exact, I::Approx, I::Calculated]),
            (V::Continuous, C::Local, Some(14), Some(I::Calculated), &[I::Exact, I::Approx, I::Calculated]),
            (V::Continuous, C::Independent, Some(15), None, none),
        ];
        let mut cases: Vec<u8> = table.iter().filter_map(|r| r.2).collect();
        cases.sort();
        assert_eq!(cases, (1..=15).collect::<Vec<u8>>(), "each of the standard's 15 cases once");
        for (v, c, case, default, allowed) in table {
            let at = format!("{c:?} × {v:?}");
            assert_eq!(combination_legal(c, v), case.is_some(), "legality of {at}");
            assert_eq!(default_initial(c, v), default, "default initial of {at}");
            if case.is_none() {
                continue; // allowed_initials speaks of legal pairs only; an illegal one is refused before
            }
            let mut got = allowed_initials(c, v).to_vec();
            let mut want = allowed.to_vec();
            got.sort_by_key(|i| format!("{i:?}"));
            want.sort_by_key(|i| format!("{i:?}"));
            assert_eq!(got, want, "allowed initials of {at}");
        }
    }

    #[test]
    fn refuses_illegal_declarations() {
        let mut d = Declarations::new();
        assert!(d.real_var(d.real("p", Causality::Parameter, Variability::Continuous).start(1.0)).is_err());
        assert!(d.real_var(d.parameter("q")).is_err(), "parameter without start");
        assert!(d.real_var(d.output("y").start(1.0)).is_err(), "start on calculated output");
        assert!(d.real_var(d.parameter("r").start(1.0).initial(Initial::Calculated)).is_err());
        assert!(d.real_var(d.input("u")).is_err(), "input without start");
        assert!(d.real_var(d.parameter("s").start(5.0).range(0.0, 1.0)).is_err(), "start out of range");
        d.add_input("u", 0.0, "", "").unwrap();
        assert!(d.add_input("u", 0.0, "", "").is_err(), "duplicate name");
        assert!(d.real_var(d.output("y").depends_on(&["nope"])).is_err());
        assert!(d.real_var(d.output("y").depends_on(&["u"])).is_ok());
    }

    #[test]
    fn value_references_are_unique_and_slots_per_type() {
        let mut d = Declarations::new();
        let a = d.add_parameter("a", 1.0, "", "").unwrap();
        let i = d.integer_var(d.parameter("i").start(2)).unwrap();
        let b = d.add_output("b", "", "").unwrap();
        assert_eq!((a.0, i.0, b.0), (0, 0, 1));
        let vrs: Vec<u32> = d.variables().iter().map(|v| v.value_reference).collect();
        assert_eq!(vrs, vec![1, 2, 3]);
        assert_eq!(d.variables()[1].variability, Variability::Fixed);
    }
}
