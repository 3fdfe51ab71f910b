//! The only modules besides `plot` that touch files: TOML configurations, CSV output, checkpoints.

pub mod atomic;
pub mod checkpoint;
pub mod config;
pub mod csv_out;
pub mod folder;
pub mod xyz;
