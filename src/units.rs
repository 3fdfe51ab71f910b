//! The reduced unit system, in one place.
//!
//! Small-disk radius `r = 1`, small-disk mass `m = 1`, Boltzmann constant `k_B = 1`, and temperatures in units
//! of `T_0`, the mean-field steady temperature of the driven fluid (docs/theory.md section 2). Derived units:
//!
//! | quantity | unit |
//! |---|---|
//! | length | r |
//! | time | r sqrt(m/T_0) |
//! | 2D pressure (force/length) | T_0/r^2 |
//! | force | T_0/r |
//! | wavenumber | 1/r |
//! | number density | 1/r^2 |
//!
//! Sign conventions: a Cartesian force component is the force *on* the intruder along +x or +y. The scalar pair
//! force `F_AB` follows SSW12: `F_AB > 0` is repulsion, `F_AB < 0` attraction.

/// Small-disk radius in reduced units.
pub const DISK_RADIUS: f64 = 1.0;
/// Small-disk mass in reduced units.
pub const DISK_MASS: f64 = 1.0;
/// Reference temperature (the mean-field steady temperature) in reduced units.
pub const REFERENCE_TEMPERATURE: f64 = 1.0;

/// Unit label of a force component, for CSV headers and figure axes.
pub const FORCE_UNIT: &str = "T_0/r";
/// Unit label of a length.
pub const LENGTH_UNIT: &str = "r";
/// Unit label of a wavenumber.
pub const WAVENUMBER_UNIT: &str = "1/r";
