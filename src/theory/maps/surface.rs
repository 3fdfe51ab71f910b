//! The interface surface `F_AB(phi, D_AB, alpha) = 0` in all three parameters (SSW12 Fig. 4a-d taken
//! together): the interface curves `phi_c(D_AB)` of the phi-d plane for a set of restitution values.

use super::phase::{interface_only, InterfacePoint, PairForceModel, Plane};
use crate::error::Result;

/// For each `alpha` in `alphas`, the interface of the phi-d plane on the grid `phis x ds` (points with
/// `x = phi_c`, `y = D_AB`, `fixed = alpha`), located by Brent's method to `tolerance` in phi.
///
/// # Errors
/// As [`interface_only`].
pub fn interface_surface<M: PairForceModel>(
    model: &M,
    alphas: &[f64],
    phis: &[f64],
    ds: &[f64],
    tolerance: f64,
) -> Result<Vec<(f64, Vec<InterfacePoint>)>> {
    alphas
        .iter()
        .map(|&alpha| {
            Ok((
                alpha,
                interface_only(model, Plane::PhiD, alpha, phis, ds, tolerance)?,
            ))
        })
        .collect()
}
