//! The packing fraction `phi_c` where the pair force changes sign (docs/theory.md sections 7.4-7.5), by
//! bracketed root finding on `F_AB(phi)`.

use super::{pair_force, PressureTable, TableSettings};
use crate::error::Result;
use crate::geometry::Configuration;
use crate::math::roots::brent;
use crate::state_point::StatePoint;
use crate::theory::{DrivenFluid, ModelOptions};

/// The pair force `F_AB` (T_0/r; `F_AB > 0` repulsion) of a two-intruder `configuration` at packing fraction
/// `phi`, restitution `alpha` and temperature `T_0 = 1`, with the model switches `options`.
///
/// # Errors
/// An invalid state point or configuration.
pub fn pair_force_at(
    configuration: &Configuration,
    packing_fraction: f64,
    restitution: f64,
    options: &ModelOptions,
) -> Result<f64> {
    let point = StatePoint::new(packing_fraction, restitution)?;
    let fluid = DrivenFluid::new(&point, options)?;
    let table =
        PressureTable::with_settings(&fluid, configuration.box_side(), TableSettings::default())?;
    pair_force(&table, configuration)
}

/// `phi_c` in `[lower, upper]` where `F_AB(phi)` changes sign (Brent's method, absolute tolerance `tolerance` in
/// phi).
///
/// # Errors
/// No sign change in the bracket (e.g. at `alpha = 0.9`, repulsive throughout, section 7.5), or as
/// [`pair_force_at`].
pub fn sign_change_packing_fraction(
    configuration: &Configuration,
    restitution: f64,
    options: &ModelOptions,
    lower: f64,
    upper: f64,
    tolerance: f64,
) -> Result<f64> {
    let mut failure = None;
    let root = brent(
        |phi| match pair_force_at(configuration, phi, restitution, options) {
            Ok(force) => force,
            Err(e) => {
                failure.get_or_insert(e);
                f64::NAN
            }
        },
        lower,
        upper,
        tolerance,
    );
    if let Some(e) = failure {
        return Err(e);
    }
    root.map(|r| r.value)
}
