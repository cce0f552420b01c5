//! DESCENDO (the paper's Fig. 4 and §3.3; spec/descendo.md): online two-stage successive
//! convexification SOCP landing guidance.
pub mod command;
pub mod flight;
pub mod guidance;
pub mod ignition;
pub mod judge;
pub mod ladder;
pub mod lut;
pub mod model;
pub mod modes;
pub mod scvx;
pub mod settings;
pub mod socp;
pub mod terminal;
