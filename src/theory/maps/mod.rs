//! Maps over parameters and positions: phase-diagram slices of the sign of the pair force and force fields on a
//! test intruder (SSW12 Figs. 4-5).

pub mod field;
pub mod models;
pub mod phase;
pub mod surface;
