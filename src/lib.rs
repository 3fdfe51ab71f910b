//! # grancasimir
//!
//! Fluctuation-induced (Casimir-like) forces between immobile intruders immersed in a randomly driven granular
//! fluid of inelastic hard disks, after Shaebani, Sarabadani & Wolf, PRL 108, 198001 (2012) (SSW12).
//!
//! ## Unit system
//! Reduced units ([`units`]): small-disk radius `r = 1`, mass `m = 1`, `k_B = 1`, temperatures in units of the
//! mean-field steady temperature `T_0`. Forces are in `T_0/r`, 2D pressures in `T_0/r^2`, wavenumbers in `1/r`.
//!
//! ## Sign conventions
//! A Cartesian force component is the force on an intruder along `+x` or `+y`. The scalar pair force `F_AB`
//! follows SSW12: `F_AB > 0` is repulsion.
//!
//! ## Notation
//! | symbol | name in code | meaning |
//! |---|---|---|
//! | phi | `packing_fraction` | area fraction of the small disks |
//! | alpha | `restitution` | normal restitution coefficient |
//! | n | `number_density` | small disks per unit area |
//! | chi | `contact_value` | pair correlation at contact (Henderson) |
//! | xi | `driving_strength` | white-noise strength of the driving |
//! | T_0 | `mean_field_temperature` | steady temperature from the Enskog energy balance |
//! | L, R | `box_side`, `radius` | periodic box side, intruder radius |
//!
//! ## Modules
//! * [`state_point`]: validated parameters and the mean-field energy balance.
//! * [`geometry`]: periodic box and intruders, shared by theory and MD.
//! * [`theory`]: equation of state, Enskog transport, fluctuating hydrodynamics, structure factors, forces.
//! * [`md`]: the event-driven MD engine (independent of [`theory`]).
//! * [`math`]: small dense solves, quadrature, root finding.
//! * [`io`], [`plot`]: files and figures.
//! * [`study`]: the studies (phase slices, force fields, sweeps, `reproduce`): validated settings, computation,
//!   typed results and their files, between the library and the command line.
//! * [`cli`]: the command line: clap definitions, printing, one study call per command.

/// The git commit this build was made from (short hash; "unknown" when built outside a git checkout).
pub const BUILD_COMMIT: &str = env!("GRANCASIMIR_COMMIT");

pub mod cli;
pub mod config;
pub mod error;
pub mod geometry;
pub mod io;
pub mod math;
pub mod md;
pub mod plot;
pub mod state_point;
pub mod study;
pub mod theory;
pub mod units;

pub use error::{Error, Result};
pub use geometry::{Configuration, Intruder};
pub use state_point::StatePoint;
pub mod validation;
