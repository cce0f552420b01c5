//! # fmu_plant: RlvPlant
//!
//! The reusable-launcher first stage and its environment (the paper's §2 and Fig. 1), as plain
//! Rust models, one module per block, and a thin FMI glue file:
//!
//! - [`vehicle`]: the vehicle data (one place, with sources);
//! - [`mass_properties`]: mass, CG and inertia (eqs. 25–30);
//! - [`dispersions`]: the plant truth of dispersion campaigns (factors and offsets on the data);
//! - [`fmi`]: the FMI interface of DESIGN.md §4.

pub mod aerodynamics;
pub mod controllability;
pub mod dispersions;
pub mod environment;
pub mod equations_of_motion;
pub mod fmi;
pub mod mass_properties;
pub mod propulsion;
pub mod random;
pub mod scenario;
pub mod sensor_variables;
pub mod sensors;
pub mod vehicle;
pub mod vehicle_model;

pub use fmi::RlvPlant;
