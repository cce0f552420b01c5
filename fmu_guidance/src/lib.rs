//! # fmu_guidance: RlvGuidance
//!
//! Launch and recovery guidance of the paper: the phase sequencer, open-loop ascent and boostback
//! profiles and DESCENDO (SOCP 1, SOCP 2, the look-up table), solved online with Clarabel. The
//! guidance core arrives with issue #4; this crate already carries the complete FMI interface of
//! DESIGN.md §4 so packaging, documentation and interface tests are real.

pub mod fmi;
pub mod scenario;

pub use fmi::RlvGuidance;
