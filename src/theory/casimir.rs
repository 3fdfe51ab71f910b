//! Fluctuation-induced (Casimir-like) forces on any configuration of intruders: SSW12 Eq. (2) in the
//! normalisations of docs/theory.md sections 6.2-6.3, extended to several intruders by the chord rule of
//! section 6.5.
//!
//! * [`PressureTable`]: `p_f(D)`, the pressure-fluctuation function of a free chord, tabulated once per state
//!   point, model and box side ([`pressure`]).
//! * [`PressureTable::forces`]: the Cartesian force on every intruder ([`forces`]); [`pair_force`] the scalar pair
//!   force `F_AB` of SSW12 (`F_AB > 0` is repulsion).
//! * [`sign_change_packing_fraction`]: `phi_c` of a pair ([`transition`]).
//! * [`nonadditivity()`]: the force on a target against the sum of its pair forces, sweeps and chains.
//!
//! Units: forces in T_0/r, pressures in T_0/r^2, lengths in r.
//!
//! # Sign conventions
//! [`IntruderForce::force`] holds the Cartesian components of the force **on** the intruder along `+x` and `+y`.
//! The scalar pair force `F_AB = -(f_A . e_AB)` (`e_AB` the unit vector from A to B) follows SSW12: `F_AB > 0` is
//! repulsion, `F_AB < 0` attraction.
//!
//! # Example: the reference pair of SSW12
//! ```
//! use grancasimir::theory::casimir::{pair_force, PressureTable};
//! use grancasimir::theory::{DrivenFluid, GeometryRule, ModelOptions};
//! use grancasimir::{Configuration, Intruder, StatePoint};
//!
//! # fn main() -> grancasimir::Result<()> {
//! let point = StatePoint::new(0.66, 0.8)?; // phi, alpha; T_0 = 1
//! let fluid = DrivenFluid::new(&point, &ModelOptions::default())?;
//! let config = Configuration::new(
//!     200.0, // box side L
//!     vec![Intruder::new("A", 85.0, 100.0, 10.0), Intruder::new("B", 115.0, 100.0, 10.0)],
//!     point.disk_radius(),
//! )?;
//! let table = PressureTable::new(&fluid, config.box_side())?; // p_f(D), once per state point and L
//! let forces = table.forces(&config)?; // the default geometry rule, `normal` (docs/theory.md section 6.5)
//! assert!((forces[0].force[0] - 0.0168).abs() < 1e-4); // A is pulled towards B (+x) ...
//! assert!((pair_force(&table, &config)? + 0.0168).abs() < 1e-4); // ... so F_AB < 0: attraction
//! // SSW12's own chord construction (the `axis` rule) gives the paper's reference value:
//! let axis = table.with_geometry(GeometryRule::Axis);
//! assert!((pair_force(&axis, &config)? + 0.0385).abs() < 1e-4);
//! # Ok(())
//! # }
//! ```

pub mod covariant;
pub mod forces;
pub mod model;
pub mod nonadditivity;
pub mod pressure;
pub mod transition;

pub use forces::{pair_force, IntruderForce};
pub use model::ModelIntegrand;
pub use nonadditivity::{
    chain, chain_forces, nonadditivity, sub_configuration, sweep_position, ChainPoint,
    Nonadditivity, PairContribution,
};
pub use pressure::{
    PowerLawIntegrand, PressureTable, RadialIntegrand, TableSettings, TABLE_TOLERANCE,
};
pub use transition::{pair_force_at, sign_change_packing_fraction};
