//! The semi-analytic theory: pure functions of a state point (docs/theory.md sections 2-9).
//! Knows nothing of the MD engine.

pub mod casimir;
pub mod options;

pub use options::{KDependence, MeanFreePath, ModelOptions, Normalisation, TransportModel};
