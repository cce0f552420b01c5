//! # fmu_plant: RlvPlant
//!
//! The reusable-launcher first stage and its environment (the paper's §2 and Fig. 1). The physics
//! modules (frames, environment, aerodynamics, propulsion and actuators, mass properties, equations
//! of motion) arrive with issue #3; this crate already carries the complete FMI interface of
//! DESIGN.md §4 so packaging, documentation and interface tests are real.

pub mod fmi;
pub mod scenario;

pub use fmi::RlvPlant;
