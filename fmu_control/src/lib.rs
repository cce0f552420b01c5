//! # fmu_control: RlvControl
//!
//! The two G&C blocks of the paper's Fig. 1 that its companion work leaves out, as a third FMU
//! that flies RlvPlant's closed-attitude mode (`attitude_mode` = 1):
//!
//! - [`attitude_control`]: the moment about the body y and z axes that makes the body axis follow
//!   the guidance's attitude reference (a PID scheduled on the flight condition, with aerodynamic
//!   moment compensation, rate-limited slews and anti-windup);
//! - [`allocation`]: that moment shared among the TVC, the fins and the cold-gas thrusters,
//!   within their limits;
//! - [`onboard`]: what the controller knows of the vehicle (spec/plant.md §4, nominal);
//! - [`fmi`]: the FMI interface (DESIGN.md §4).

pub mod allocation;
pub mod attitude_control;
pub mod fmi;
pub mod onboard;

pub use fmi::RlvControl;
