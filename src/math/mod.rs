//! Numerical building blocks: small dense solves, quadrature wrappers, root finding.
pub mod quadrature;
