//! The integrand of the force chosen by the model switches (docs/theory.md section 9, items 1, 2 and 4), and the
//! pressure table of a [`DrivenFluid`].
//!
//! | `model`   | `subtract_equilibrium` | integrand                    |
//! |-----------|------------------------|------------------------------|
//! | `full`    | true (default)         | `g_ex(k) = g(k) - g_eq`      |
//! | `full`    | false                  | `g(k)`                       |
//! | `small-k` | true                   | `G2 / k^2`                   |
//! | `small-k` | false                  | `G2 / k^2 + g_eq`            |

use super::{PowerLawIntegrand, PressureTable, RadialIntegrand, TableSettings};
use crate::error::Result;
use crate::theory::{DrivenFluid, KDependence};

/// The integrand selected by a fluid's [`ModelOptions`](crate::theory::ModelOptions).
#[derive(Debug, Clone, Copy)]
pub enum ModelIntegrand<'a> {
    /// Level 1: the full closed-form `g` (minus `g_eq` if `subtract_equilibrium`).
    Full {
        /// The fluid.
        fluid: &'a DrivenFluid,
        /// Subtract the equilibrium plateau.
        subtract_equilibrium: bool,
    },
    /// Level 0: `G2 / k^2` (plus `g_eq` unless subtracted).
    SmallK(PowerLawIntegrand),
}

impl<'a> ModelIntegrand<'a> {
    /// The integrand for `fluid` and its options.
    pub fn new(fluid: &'a DrivenFluid) -> Self {
        let options = fluid.options();
        match options.k_dependence {
            KDependence::Full => ModelIntegrand::Full {
                fluid,
                subtract_equilibrium: options.subtract_equilibrium,
            },
            KDependence::SmallK => ModelIntegrand::SmallK(PowerLawIntegrand {
                amplitude: fluid.integrand_amplitude(),
                plateau: if options.subtract_equilibrium {
                    0.0
                } else {
                    fluid.equilibrium_plateau()
                },
            }),
        }
    }
}

impl RadialIntegrand for ModelIntegrand<'_> {
    fn value(&self, wavenumber: f64) -> f64 {
        match self {
            ModelIntegrand::Full {
                fluid,
                subtract_equilibrium: true,
            } => fluid.excess_integrand(wavenumber),
            ModelIntegrand::Full {
                fluid,
                subtract_equilibrium: false,
            } => fluid.integrand(wavenumber),
            ModelIntegrand::SmallK(power_law) => power_law.value(wavenumber),
        }
    }
}

impl PressureTable {
    /// Tabulate `p_f` for the driven fluid `fluid` (its model switches, geometry rule and cutoff `r*`) in a box of side
    /// `box_side`, with the default node counts.
    ///
    /// # Errors
    /// As [`PressureTable::from_integrand`] (e.g. `r* >= L`).
    pub fn new(fluid: &DrivenFluid, box_side: f64) -> Result<Self> {
        Self::with_settings(fluid, box_side, TableSettings::default())
    }

    /// As [`PressureTable::new`] with explicit node counts.
    ///
    /// # Errors
    /// As [`PressureTable::from_integrand`].
    pub fn with_settings(
        fluid: &DrivenFluid,
        box_side: f64,
        settings: TableSettings,
    ) -> Result<Self> {
        Self::from_integrand(
            &ModelIntegrand::new(fluid),
            fluid.cutoff_length(),
            box_side,
            fluid.options().normalisation,
            settings,
        )
        .map(|table| table.with_geometry(fluid.options().geometry))
    }
}
