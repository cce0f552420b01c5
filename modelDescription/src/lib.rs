//! # model_description
//!
//! The FMI 2.0 Co-Simulation foundation of the benchmark. It knows nothing about rockets.
//!
//! - [`variables`]: declare each variable once; legality rules of FMI 2.0 §2.2.7.
//! - [`description`]: ModelStructure derived, units, categories, GUID fingerprint, the XML text.
//! - [`schema`]: modelDescription.xml as typed Rust (serde + quick-xml, write and read).
//! - [`store`]: the per-instance value store models read and write through typed handles.
//! - [`adapter`]: the [`adapter::Model`] trait and the generic FMI 2.0 CS state machine / C ABI.
//! - [`export_fmi2!`]: the 34 exported symbols, generated in the cdylib that names the model.
//! - [`docs`]: documentation/index.html from the declarations.

pub mod adapter;
pub mod description;
pub mod docs;
mod export;
pub mod schema;
pub mod store;
pub mod units;
pub mod variables;

pub use adapter::{Described, Experiment, InstanceContext, Logger, Model, StateError, StateReader, StateWriter, StepResult, describe};
pub use description::{Description, ModelInfo};
pub use store::Store;
pub use variables::{
    BaseType, BooleanVar, Causality, DeclError, Declarations, Initial, IntegerVar, OutOfRange, RealVar, Start, StringVar,
    Variability, Variable,
};
