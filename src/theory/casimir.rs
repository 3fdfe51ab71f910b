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
