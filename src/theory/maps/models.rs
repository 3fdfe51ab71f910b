//! Concrete force models for the maps: the pair force of the reference geometry as a [`PairForceModel`], and the
//! force on a test intruder placed among fixed intruders.

use super::phase::PairForceModel;
use crate::error::Result;
use crate::geometry::{minimum_image, Configuration, Intruder};
use crate::state_point::StatePoint;
use crate::theory::casimir::{pair_force, PressureTable, TableSettings};
use crate::theory::{DrivenFluid, ModelOptions};

/// The pair of SSW12's reference geometry (two intruders of radius `radius` on `y = L/2`, symmetric about the
/// box centre) at temperature `T_0 = 1`, with the model switches `options`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferencePairModel {
    /// Box side `L` (r).
    pub box_side: f64,
    /// Intruder radius `R` (r).
    pub radius: f64,
    /// Theory switches.
    pub options: ModelOptions,
    /// Quadrature node counts of the pressure table.
    pub settings: TableSettings,
}

impl ReferencePairModel {
    /// SSW12's reference box and intruders (`L = 200`, `R = 10`) with the given switches.
    pub fn reference(options: ModelOptions) -> Self {
        ReferencePairModel {
            box_side: 200.0,
            radius: 10.0,
            options,
            settings: TableSettings::default(),
        }
    }
}

impl PairForceModel for ReferencePairModel {
    type State = PressureTable;

    fn prepare(&self, packing_fraction: f64, restitution: f64) -> Result<PressureTable> {
        let point = StatePoint::new(packing_fraction, restitution)?;
        let fluid = DrivenFluid::new(&point, &self.options)?;
        PressureTable::with_settings(&fluid, self.box_side, self.settings)
    }

    fn pair_force(&self, table: &PressureTable, distance: f64) -> Result<f64> {
        let configuration = Configuration::reference_pair(self.box_side, self.radius, distance)?;
        pair_force(table, &configuration)
    }
}

/// The force on a test intruder of radius `radius` placed at a point among the fixed intruders of `fixed`.
///
/// Points where the test intruder would overlap a fixed one, or come closer (centre to centre) than
/// `exclusion_factor * (R_fixed + R_test)` to it, are excluded (the depletion regime below `3R` for
/// `exclusion_factor = 1.5`, which the theory does not describe).
#[derive(Debug, Clone)]
pub struct TestIntruderField<'a> {
    table: &'a PressureTable,
    fixed: &'a Configuration,
    radius: f64,
    exclusion_factor: f64,
}

impl<'a> TestIntruderField<'a> {
    /// A field for `fixed` with pressure table `table` (which must be for the same box side).
    pub fn new(
        table: &'a PressureTable,
        fixed: &'a Configuration,
        radius: f64,
        exclusion_factor: f64,
    ) -> Self {
        TestIntruderField {
            table,
            fixed,
            radius,
            exclusion_factor,
        }
    }

    /// Test-intruder radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The exclusion radius around fixed intruder `i` (centre distance below which points are excluded).
    pub fn exclusion_radius(&self, i: usize) -> f64 {
        self.exclusion_factor * (self.fixed.intruders()[i].radius + self.radius)
    }

    /// Whether the point is excluded.
    pub fn is_excluded(&self, position: [f64; 2]) -> bool {
        self.excluding(position).is_some()
    }

    /// The first fixed intruder whose exclusion zone holds the point, with the centre distance (periodic
    /// minimum image), if any.
    pub fn excluding(&self, position: [f64; 2]) -> Option<(usize, f64)> {
        let l = self.fixed.box_side();
        self.fixed
            .intruders()
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let dx = minimum_image(position[0] - c.center[0], l);
                let dy = minimum_image(position[1] - c.center[1], l);
                (i, dx.hypot(dy))
            })
            .find(|&(i, d)| d < self.exclusion_radius(i))
    }

    /// Why the field has no value at `position` (the reason [`TestIntruderField::force`] gives `None`), or `None`
    /// where it has one: the exclusion zone of a fixed intruder, a test intruder that cannot be placed there, or
    /// a failed force computation.
    pub fn undefined_at(&self, position: [f64; 2]) -> Option<String> {
        let why = self.evaluate(position).err()?;
        Some(match why {
            Undefined::Excluded(i, d) => {
                let c = &self.fixed.intruders()[i];
                format!(
                    "it lies in the excluded zone of intruder {} at ({}, {}): centre distance {d:.4} < {} (R_{} + \
                     R_test) = {} (the short-range zone the theory does not describe; --exclusion-factor sets it)",
                    c.name,
                    c.center[0],
                    c.center[1],
                    self.exclusion_factor,
                    c.name,
                    self.exclusion_radius(i)
                )
            }
            Undefined::NotFinite => "it is not finite".into(),
            Undefined::Placement(e) => format!("the test intruder cannot be placed there: {e}"),
            Undefined::Force(e) => format!("the force there cannot be computed: {e}"),
        })
    }

    /// Force on the test intruder at `position` (T_0/r), or `None` if the point is excluded or the configuration
    /// with the test intruder is invalid there.
    pub fn force(&self, position: [f64; 2]) -> Option<[f64; 2]> {
        self.evaluate(position).ok()
    }

    /// The force at `position`, or why there is none (the one path of [`TestIntruderField::force`] and
    /// [`TestIntruderField::undefined_at`]).
    fn evaluate(&self, position: [f64; 2]) -> std::result::Result<[f64; 2], Undefined> {
        if let Some((i, d)) = self.excluding(position) {
            return Err(Undefined::Excluded(i, d));
        }
        if !(position[0].is_finite() && position[1].is_finite()) {
            return Err(Undefined::NotFinite);
        }
        let l = self.fixed.box_side();
        let wrapped = [position[0].rem_euclid(l), position[1].rem_euclid(l)];
        let mut intruders = self.fixed.intruders().to_vec();
        intruders.push(Intruder::new("test", wrapped[0], wrapped[1], self.radius));
        let configuration = Configuration::new(l, intruders, 1.0).map_err(Undefined::Placement)?;
        self.table
            .force_on(&configuration, configuration.intruders().len() - 1)
            .map_err(Undefined::Force)
    }
}

/// Why the field of a test intruder has no value at a point.
enum Undefined {
    /// In the exclusion zone of fixed intruder `.0`, at centre distance `.1`.
    Excluded(usize, f64),
    /// A coordinate is not finite.
    NotFinite,
    /// The configuration with the test intruder there is invalid.
    Placement(crate::error::Error),
    /// The force computation failed.
    Force(crate::error::Error),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::theory::GeometryRule;

    /// The reference values of these tests are those of SSW12's own (axis) construction.
    fn axis() -> ModelOptions {
        ModelOptions {
            geometry: GeometryRule::Axis,
            ..Default::default()
        }
    }

    #[test]
    fn reference_pair_model_gives_the_reference_force() {
        let model = ReferencePairModel::reference(axis());
        let table = model.prepare(0.66, 0.8).unwrap();
        let f = model.pair_force(&table, 30.0).unwrap();
        assert!((f / -0.0385 - 1.0).abs() < 1e-3, "{f}");
    }

    #[test]
    fn test_intruder_next_to_one_fixed_intruder_feels_the_pair_force() {
        let point = StatePoint::new(0.24, 0.8).unwrap();
        let fluid = DrivenFluid::new(&point, &axis()).unwrap();
        let table = PressureTable::new(&fluid, 200.0).unwrap();
        let fixed =
            Configuration::new(200.0, vec![Intruder::new("A", 85.0, 100.0, 10.0)], 1.0).unwrap();
        let field = TestIntruderField::new(&table, &fixed, 10.0, 1.5);
        // Test intruder at distance 30 to the right of A: repelled (F_AB = +0.0170 at phi = 0.24), i.e. +x.
        let f = field.force([115.0, 100.0]).unwrap();
        assert!(
            (f[0] / 0.01695 - 1.0).abs() < 1e-3 && f[1].abs() < 1e-12,
            "{f:?}"
        );
        assert!(
            field.force([100.0, 100.0]).is_none(),
            "15 r from A is inside 3R"
        );
    }
}
