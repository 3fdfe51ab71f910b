//! Numerical building blocks: small dense solves, quadrature wrappers, root finding.

pub mod fixed_points;
pub mod ode;
