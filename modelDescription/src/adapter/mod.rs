//! The generic FMI 2.0 Co-Simulation adapter: a model implements [`Model`] (plain Rust, no raw
//! pointers); [`crate::export_fmi2!`] generates the 34 C symbols in the model's cdylib, each a
//! thin call into [`abi`], which owns pointer checks, the state machine, logging and panics.

pub mod abi;
pub mod ffi;
pub mod logger;
pub mod panics;
pub mod state_bytes;
pub mod uri;

use crate::description::{Description, ModelInfo};
use crate::store::Store;
use crate::variables::{BaseType, Causality, DeclError, Declarations};
pub use logger::Logger;
pub use state_bytes::{StateError, StateReader, StateWriter};
use std::path::PathBuf;

/// What the model learns at instantiation.
#[derive(Debug, Clone)]
pub struct InstanceContext {
    pub instance_name: String,
    /// The FMU's resources/ directory: from fmuResourceLocation, else located from the library.
    pub resource_dir: Option<PathBuf>,
    pub visible: bool,
}

/// The experiment the importer set up (fmi2SetupExperiment): the start time and, where the
/// importer defines it, the stop time (a model may plan for it: the guidance ends its terminal
/// hover in time to touch down before it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    pub start_time: f64,
    pub stop_time: Option<f64>,
}

/// Outcome of one model step.
#[derive(Debug, Clone, PartialEq)]
pub enum StepResult {
    Ok,
    /// The step completed, but something is worth a warning (logged under logStatusWarning).
    Warning(String),
    /// The step could not be completed (e.g. the state became non-finite); the FMU goes to
    /// stepFailed. `last_successful_time` is the time up to which the results are valid.
    Discard { message: String, last_successful_time: f64 },
    /// The instance cannot continue.
    Error(String),
}

/// A model behind the adapter. Everything here is plain Rust; the adapter enforces the FMI state
/// machine, so a model only sees calls that are legal.
pub trait Model: Sized + 'static {
    /// Typed handles to the declared variables.
    type Vars: Clone + Send + Sync + 'static;

    /// Static facts: identifier, name, default experiment, log categories, documentation.
    fn info() -> ModelInfo;

    /// Declare every variable once. Value references, XML, docs and dispatch derive from this.
    fn declare(d: &mut Declarations) -> Result<Self::Vars, DeclError>;

    /// Create the model (read resources here; an error makes fmi2Instantiate return NULL).
    fn instantiate(ctx: &InstanceContext, vars: &Self::Vars, log: &Logger) -> Result<Self, String>;

    /// fmi2ExitInitializationMode: take parameters and inputs from `io`, compute initial outputs
    /// at `experiment.start_time`.
    fn exit_initialization(&mut self, io: &mut Store, experiment: &Experiment, log: &Logger) -> Result<(), String>;

    /// Advance from `t` to exactly `t + h` with the inputs in `io`; write outputs to `io`.
    fn do_step(&mut self, io: &mut Store, t: f64, h: f64, log: &Logger) -> StepResult;

    /// Recompute outputs with direct feedthrough after inputs were set (lazy, before a Get).
    fn calculate_values(&mut self, _io: &mut Store, _log: &Logger) {}

    /// The model has reached its end (fmi2Terminated status).
    fn terminated(&self) -> bool {
        false
    }

    /// Write every piece of internal state (not the store: the adapter saves that).
    fn save_state(&self, w: &mut StateWriter);

    /// Restore what `save_state` wrote; validate and refuse bad values.
    fn load_state(&mut self, r: &mut StateReader) -> Result<(), StateError>;
}

/// A model's validated description together with its variable handles.
pub struct Described<M: Model> {
    pub description: Description,
    pub vars: M::Vars,
    /// Slots of Real outputs, checked for finiteness after every step.
    pub(crate) output_real_slots: Vec<usize>,
}

/// Declare and describe a model (what build_fmu writes and what the binary checks against).
pub fn describe<M: Model>() -> Result<Described<M>, String> {
    let mut d = Declarations::new();
    let vars = M::declare(&mut d).map_err(|e| format!("{}: {e}", M::info().model_identifier))?;
    let description = Description::new(M::info(), d.into_variables())?;
    let output_real_slots = description
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.base_type == BaseType::Real)
        .map(|v| v.slot)
        .collect();
    Ok(Described { description, vars, output_real_slots })
}

/// Convenience for tests and tools: the store at start values.
pub fn start_store<M: Model>(d: &Described<M>) -> Store {
    Store::from_starts(&d.description.variables, d.description.slot_counts)
}
