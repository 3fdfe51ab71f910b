//! Numerical building blocks: small dense solves, quadrature wrappers, root finding.

pub mod contour;
pub mod fixed_points;
pub mod grid;
pub mod lyapunov;
pub mod ode;
pub mod quadrature;
pub mod roots;
