//! Numerical building blocks: small dense solves, quadrature wrappers, root finding.

pub mod grid;
pub mod lyapunov;
pub mod quadrature;
pub mod roots;
