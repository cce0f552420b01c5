//! # fmu_guidance: RlvGuidance
//!
//! Launch and recovery guidance of the paper: the phase sequencer, open-loop ascent and boostback
//! profiles and DESCENDO (SOCP 1, SOCP 2, the look-up table), solved online with Clarabel.
//!
//! - [`attitude_loop`]: perfect or closed attitude, seen from the measured attitude;
//! - [`onboard`]: the guidance's own models (flat RP frame, tabulated density, drag coefficient);
//! - [`navigation`]: the onboard navigation from the plant's sensors (strapdown INS, an
//!   error-state Kalman filter with GNSS and the radar altimeter, the mass estimate);
//! - [`descendo`]: the SOCPs, the successive convexification loop, acceptance, the look-up table;
//! - [`fmi`]: the FMI interface of DESIGN.md §4.

pub mod air_data;
pub mod attitude_loop;
pub mod command;
pub mod descendo;
pub mod drag_estimate;
pub mod estimation;
pub mod fmi;
pub mod navigation;
pub mod onboard;
pub mod phases;
pub mod scenario;
pub mod sensing;
pub mod unmodelled_acceleration;
pub mod vec3;

pub use fmi::RlvGuidance;
