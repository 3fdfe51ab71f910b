//! The semi-analytic theory: pure functions of a state point (docs/theory.md sections 2-9).
//! Knows nothing of the MD engine.

pub mod casimir;
pub mod equation_of_state;
pub mod fluid;
pub mod hydrodynamics;
pub mod maps;
pub mod options;
pub mod transport;

pub use fluid::{
    critical_packing_fraction, DrivenFluid, StateTable, StructureFactors, TransportScaling,
};
pub use options::{
    GeometryRule, KDependence, MeanFreePath, ModelOptions, Normalisation, TransportModel,
};
pub use transport::{ElasticEnskog, Transport, TransportCoefficients};
