//! # fmu_plant: RlvPlant
//!
//! The reusable-launcher first stage and its environment (the paper's §2 and Fig. 1), as plain
//! Rust models, one module per block, and a thin FMI glue file:
//!
//! - [`vehicle`]: the vehicle data (one place, with sources);
//! - [`mass_properties`]: mass, CG and inertia (eqs. 25–30);
//! - [`fmi`]: the FMI interface of DESIGN.md §4.

pub mod aerodynamics;
pub mod environment;
pub mod equations_of_motion;
pub mod fmi;
pub mod mass_properties;
pub mod propulsion;
pub mod scenario;
pub mod vehicle;
pub mod vehicle_model;

pub use fmi::RlvPlant;
