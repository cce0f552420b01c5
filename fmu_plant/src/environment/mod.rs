//! Environment models (the paper's §2.1): Earth and frames, atmosphere, gravity, winds.
pub mod atmosphere;
pub mod earth;
pub mod gravity;
pub mod wind;
