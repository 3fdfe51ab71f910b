//! The one-dimensional curves of SSW12 (Figs. 1b, 2a-c, 3 and 4e) from the theory: the pair force `F_AB` against
//! one control parameter at a time, the triple comparisons and the chain sweep.
//!
//! Every function is pure and returns data; forces come from [`crate::theory::casimir`] (nothing is
//! re-implemented here). Sweeps over state points run in parallel (rayon), since each needs its own pressure
//! table (~1 ms); sweeps over geometry at one state point share one table.
//!
//! Units: lengths in r, temperatures in T_0, forces in T_0/r. `F_AB > 0` is repulsion (SSW12's sign).
//!
//! # Example: SSW12 Fig. 2a at three distances
//! ```
//! use grancasimir::theory::maps::curves::{force_against_distance, paper_options};
//! use grancasimir::theory::maps::models::ReferencePairModel;
//! # fn main() -> grancasimir::Result<()> {
//! let model = ReferencePairModel::reference(paper_options()); // SSW12's axis construction
//! let curve = force_against_distance(&model, 0.24, 0.8, &[30.0, 40.0, 100.0])?;
//! assert!((curve[1].1 - 0.0141).abs() < 1e-4); // docs/theory.md section 7.5
//! assert!(curve[2].1.abs() < 1e-12); // F vanishes at D_AB = L/2
//! # Ok(())
//! # }
//! ```

use super::models::ReferencePairModel;
use super::phase::PairForceModel;
use crate::error::{Error, Result};
use crate::geometry::chords::Axis;
use crate::geometry::{Configuration, Intruder};
use crate::state_point::StatePoint;
use crate::theory::casimir::{
    chain_forces, nonadditivity, pair_force, sweep_position, ChainPoint, Nonadditivity,
    PressureTable,
};
use crate::theory::{DrivenFluid, ModelOptions};
use rayon::prelude::*;

/// A labelled curve `(x, F_AB)`.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelledCurve {
    /// What distinguishes this curve (e.g. `D_AB = 40 r`).
    pub label: String,
    /// Dashed in the figure (a variant of the reference curve).
    pub variant: bool,
    /// The points `(x, F_AB)` (F in T_0/r).
    pub points: Vec<(f64, f64)>,
}

/// `n` points evenly spaced on `[a, b]` inclusive (`n >= 2`; one point `a` if `n < 2`).
pub fn linear_points(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![a];
    }
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// `F_AB(phi)` of `model` at centre distance `distance` and restitution `restitution`, one pressure table per phi
/// (in parallel). SSW12 Fig. 1b; docs/theory.md section 7.4.
///
/// # Errors
/// An invalid state point or geometry.
pub fn force_against_packing_fraction(
    model: &ReferencePairModel,
    distance: f64,
    restitution: f64,
    packing_fractions: &[f64],
) -> Result<Vec<(f64, f64)>> {
    packing_fractions
        .par_iter()
        .map(|&phi| {
            let table = model.prepare(phi, restitution)?;
            Ok((phi, model.pair_force(&table, distance)?))
        })
        .collect()
}

/// A theory variant put against the MD and drawn beside the reference curve: the model switches of a base
/// with at most one change. [`MODEL_VARIANTS`] is the one list of them (the validation report, Fig. 1b and
/// the phi_c summary all take theirs from it); each place words its labels itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelVariant {
    /// The base switches unchanged.
    Full,
    /// The leading small-k model `G2/k^2` (docs/theory.md section 6.4).
    SmallK,
    /// The kick-T noise of the temperature equation switched on (section 9, variant L1-A).
    KickTemperatureNoise,
}

/// The theory variants compared with the MD, in order (the first is the base model).
pub const MODEL_VARIANTS: [ModelVariant; 3] = [
    ModelVariant::Full,
    ModelVariant::SmallK,
    ModelVariant::KickTemperatureNoise,
];

impl ModelVariant {
    /// Key in CSV column names (`theory_<key>_ts`).
    pub fn key(self) -> &'static str {
        match self {
            ModelVariant::Full => "full",
            ModelVariant::SmallK => "small_k",
            ModelVariant::KickTemperatureNoise => "kick_t",
        }
    }

    /// The switches of this variant of `base`.
    pub fn apply(self, base: ModelOptions) -> ModelOptions {
        match self {
            ModelVariant::Full => base,
            ModelVariant::SmallK => ModelOptions {
                k_dependence: crate::theory::KDependence::SmallK,
                ..base
            },
            ModelVariant::KickTemperatureNoise => ModelOptions {
                kick_temperature_noise: true,
                ..base
            },
        }
    }
}

/// The model of SSW12's own figures: the default switches with the `axis` geometry rule, the paper's chord
/// construction (docs/theory.md section 6.5), with which every reference value of section 7 was computed.
pub fn paper_options() -> ModelOptions {
    ModelOptions {
        geometry: crate::theory::GeometryRule::Axis,
        ..ModelOptions::default()
    }
}

/// The curves of SSW12 Fig. 1b: the reference pair (`L = 200`, `R = 10`, `D_AB = 30`, `alpha = 0.8`, default
/// model) against phi, and dashed variants with `D_AB = 40, 50`, `alpha = 0.7, 0.9`, the leading small-k model
/// (section 6.4), the kick-T noise switched on (section 9, variant L1-A) and the rotation-covariant geometry
/// rules `normal` and `frames` (section 6.5). The reference curve (SSW12's axis construction) comes first.
///
/// # Errors
/// As [`force_against_packing_fraction`].
pub fn figure_1b_curves(packing_fractions: &[f64]) -> Result<Vec<LabelledCurve>> {
    let default = paper_options();
    let rule = |geometry| ModelOptions {
        geometry,
        ..default
    };
    let small_k = ModelVariant::SmallK.apply(default);
    let kick = ModelVariant::KickTemperatureNoise.apply(default);
    let cases: [(&str, ModelOptions, f64, f64, bool); 9] = [
        (
            "reference: D_AB = 30 r, alpha = 0.8",
            default,
            30.0,
            0.8,
            false,
        ),
        ("D_AB = 40 r", default, 40.0, 0.8, true),
        ("D_AB = 50 r", default, 50.0, 0.8, true),
        ("alpha = 0.7", default, 30.0, 0.7, true),
        ("alpha = 0.9", default, 30.0, 0.9, true),
        ("small-k model G2/k^2", small_k, 30.0, 0.8, true),
        ("with kick-T noise", kick, 30.0, 0.8, true),
        (
            "normal geometry rule",
            rule(crate::theory::GeometryRule::Normal),
            30.0,
            0.8,
            true,
        ),
        (
            "frames geometry rule",
            rule(crate::theory::GeometryRule::Frames),
            30.0,
            0.8,
            true,
        ),
    ];
    cases
        .iter()
        .map(|&(label, options, distance, alpha, variant)| {
            let model = ReferencePairModel::reference(options);
            Ok(LabelledCurve {
                label: label.to_string(),
                variant,
                points: force_against_packing_fraction(&model, distance, alpha, packing_fractions)?,
            })
        })
        .collect()
}

/// `F_AB(D_AB)` at one state point (one pressure table). SSW12 Fig. 2a; docs/theory.md section 7.5 (falls to 0
/// at `D_AB = L/2`).
///
/// # Errors
/// An invalid state point, or a distance that makes the pair invalid (overlap, gap below `2r`).
pub fn force_against_distance(
    model: &ReferencePairModel,
    packing_fraction: f64,
    restitution: f64,
    distances: &[f64],
) -> Result<Vec<(f64, f64)>> {
    let table = model.prepare(packing_fraction, restitution)?;
    distances
        .par_iter()
        .map(|&d| Ok((d, model.pair_force(&table, d)?)))
        .collect()
}

/// `F_AB(T_0)`: the reference pair at temperatures `temperatures` (units of the reference T_0), via
/// [`StatePoint::with_temperature`]. SSW12 Fig. 2b; `F` is proportional to `T_0` (docs/theory.md section 6.3).
///
/// # Errors
/// An invalid state point (e.g. a non-positive temperature) or geometry.
pub fn force_against_temperature(
    model: &ReferencePairModel,
    packing_fraction: f64,
    restitution: f64,
    distance: f64,
    temperatures: &[f64],
) -> Result<Vec<(f64, f64)>> {
    let configuration = Configuration::reference_pair(model.box_side, model.radius, distance)?;
    temperatures
        .par_iter()
        .map(|&t| {
            let point = StatePoint::new(packing_fraction, restitution)?.with_temperature(t)?;
            let fluid = DrivenFluid::new(&point, &model.options)?;
            let table = PressureTable::with_settings(&fluid, model.box_side, model.settings)?;
            Ok((t, pair_force(&table, &configuration)?))
        })
        .collect()
}

/// The least-squares fit `F = a ln L + b` (SSW12's `h(L)`, Fig. 2c).
#[derive(Debug, Clone, PartialEq)]
pub struct LogarithmicFit {
    /// The points `(L, F_AB)` (L in r, F in T_0/r).
    pub points: Vec<(f64, f64)>,
    /// Slope `a` (T_0/r per unit of ln L).
    pub slope: f64,
    /// Intercept `b` (T_0/r; `ln L` with L in r).
    pub intercept: f64,
    /// Root-mean-square residual (T_0/r).
    pub rms_residual: f64,
}

impl LogarithmicFit {
    /// `a ln L + b`.
    pub fn value(&self, box_side: f64) -> f64 {
        self.slope * box_side.ln() + self.intercept
    }
}

/// Least-squares fit of `y = a ln x + b` to `points` (at least two distinct `x > 0`).
///
/// # Errors
/// Fewer than two points, a non-positive x, or all x equal.
pub fn fit_logarithm(points: &[(f64, f64)]) -> Result<LogarithmicFit> {
    if points.len() < 2 || points.iter().any(|&(x, _)| x.is_nan() || x <= 0.0) {
        return Err(Error::invalid(
            "fit points",
            "a fit a ln L + b needs at least two points with L > 0",
        ));
    }
    let n = points.len() as f64;
    let mean_u = points.iter().map(|p| p.0.ln()).sum::<f64>() / n;
    let mean_y = points.iter().map(|p| p.1).sum::<f64>() / n;
    let (mut suu, mut suy) = (0.0, 0.0);
    for &(x, y) in points {
        let du = x.ln() - mean_u;
        suu += du * du;
        suy += du * (y - mean_y);
    }
    if suu == 0.0 {
        return Err(Error::invalid(
            "fit points",
            "all box sides are equal: the slope of a ln L + b is undetermined",
        ));
    }
    let slope = suy / suu;
    let intercept = mean_y - slope * mean_u;
    let rms_residual = (points
        .iter()
        .map(|&(x, y)| (y - slope * x.ln() - intercept).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    Ok(LogarithmicFit {
        points: points.to_vec(),
        slope,
        intercept,
        rms_residual,
    })
}

/// `F_AB(L)` for the pair at distance `distance` in boxes of side `box_sides` (one table per L, in parallel) and
/// the fit `a ln L + b`. SSW12 Fig. 2c; docs/theory.md section 7.5 (`a ~ 0.011` at phi = 0.24).
///
/// # Errors
/// An invalid state point or geometry, or as [`fit_logarithm`].
pub fn force_against_box_side(
    model: &ReferencePairModel,
    packing_fraction: f64,
    restitution: f64,
    distance: f64,
    box_sides: &[f64],
) -> Result<LogarithmicFit> {
    let points: Vec<(f64, f64)> = box_sides
        .par_iter()
        .map(|&l| {
            let sized = ReferencePairModel {
                box_side: l,
                ..*model
            };
            let table = sized.prepare(packing_fraction, restitution)?;
            Ok((l, sized.pair_force(&table, distance)?))
        })
        .collect::<Result<_>>()?;
    fit_logarithm(&points)
}

/// SSW12's triple with D on the y axis (data/configs/triple-y.toml): the reference pair A (85, 100), B (115, 100)
/// plus D at (85, 130), `R = 10`, `L = 200`.
///
/// # Errors
/// Never for these fixed positions (kept as `Result` for the validated constructor).
pub fn triple_y_configuration() -> Result<Configuration> {
    Configuration::new(
        200.0,
        vec![
            Intruder::new("A", 85.0, 100.0, 10.0),
            Intruder::new("B", 115.0, 100.0, 10.0),
            Intruder::new("D", 85.0, 130.0, 10.0),
        ],
        1.0,
    )
}

/// SSW12's triple with C on the x axis (data/configs/triple-x.toml): A (85, 100), B (115, 100), C at
/// `D_AC = 70 r` to the left of A, (15, 100); `R = 10`, `L = 200`.
///
/// # Errors
/// Never for these fixed positions.
pub fn triple_x_configuration() -> Result<Configuration> {
    Configuration::new(
        200.0,
        vec![
            Intruder::new("A", 85.0, 100.0, 10.0),
            Intruder::new("B", 115.0, 100.0, 10.0),
            Intruder::new("C", 15.0, 100.0, 10.0),
        ],
        1.0,
    )
}

/// The triple comparisons of SSW12 Fig. 3 at one state point.
#[derive(Debug, Clone, PartialEq)]
pub struct TripleComparison {
    /// Triple on the y axis: force on A with B and D against the vector sum `F_AB + F_AD` (Fig. 3a).
    pub triple_y: Nonadditivity,
    /// Triple on the x axis (`D_AC = 70`): force on A with B and C against `F_AB` and `F_AB + F_AC` (Fig. 3b).
    pub triple_x: Nonadditivity,
    /// The sweep of C along x (Fig. 3c): `(D_AC, report)` with `x_C = x_A - D_AC`.
    pub sweep: Vec<(f64, Nonadditivity)>,
}

/// The triple comparisons at `packing_fraction`, `restitution` with the switches `options` (one table), sweeping
/// C over the distances `ac_distances` to the left of A (each must leave a gap of at least `2r` to A and to B's
/// periodic image, i.e. `30 <= D_AC <= 140`). SSW12 Fig. 3; docs/theory.md sections 6.5 and 8.
///
/// # Errors
/// An invalid state point or a sweep distance that makes the configuration invalid.
pub fn triple_comparison(
    packing_fraction: f64,
    restitution: f64,
    options: &ModelOptions,
    ac_distances: &[f64],
) -> Result<TripleComparison> {
    let point = StatePoint::new(packing_fraction, restitution)?;
    let fluid = DrivenFluid::new(&point, options)?;
    let table = PressureTable::new(&fluid, 200.0)?;
    let y = triple_y_configuration()?;
    let x = triple_x_configuration()?;
    let x_a = x.intruders()[0].center[0];
    let positions: Vec<f64> = ac_distances.iter().map(|d| x_a - d).collect();
    let sweep = sweep_position(&table, &x, 0, 2, Axis::X, &positions, point.disk_radius())?
        .into_iter()
        .zip(ac_distances)
        .map(|((_, report), &d)| (d, report))
        .collect();
    Ok(TripleComparison {
        triple_y: nonadditivity(&table, &y, 0)?,
        triple_x: nonadditivity(&table, &x, 0)?,
        sweep,
    })
}

/// The chain sweep of SSW12 Fig. 4e in a box of side `box_side`: chains of 2..=`max_count` intruders (`R = 10`,
/// centre spacing 30) on `y = L/2`, the force on the end intruder A against its pairwise sum
/// ([`chain_forces`]).
///
/// # Errors
/// An invalid state point or a chain that does not fit in the box.
pub fn chain_curve(
    packing_fraction: f64,
    restitution: f64,
    options: &ModelOptions,
    box_side: f64,
    max_count: usize,
) -> Result<Vec<ChainPoint>> {
    let point = StatePoint::new(packing_fraction, restitution)?;
    let fluid = DrivenFluid::new(&point, options)?;
    let table = PressureTable::new(&fluid, box_side)?;
    chain_forces(&table, max_count, 30.0, 10.0, point.disk_radius())
}

/// The square of four fixed intruders of data/configs/square.toml (the default configuration of the force fields
/// and of our Table 1): `R = 10` on the corners of a square of side 60 centred in the box, `(70|130, 70|130)`,
/// `L = 200`. SSW12 do not give their square (docs/theory.md section 8); this side is our choice.
///
/// # Errors
/// Never for these fixed positions.
pub fn square_configuration() -> Result<Configuration> {
    Configuration::new(
        200.0,
        vec![
            Intruder::new("A", 70.0, 70.0, 10.0),
            Intruder::new("B", 130.0, 70.0, 10.0),
            Intruder::new("C", 130.0, 130.0, 10.0),
            Intruder::new("D", 70.0, 130.0, 10.0),
        ],
        1.0,
    )
}

/// The force on a test intruder at one point (the form of SSW12 Table 1).
#[derive(Debug, Clone, PartialEq)]
pub struct TestPointForce {
    /// Label of the point (A-D).
    pub label: String,
    /// Position (r).
    pub position: [f64; 2],
    /// `(F_x, F_y)` on the test intruder (T_0/r); `None` inside the excluded zone.
    pub force: Option<[f64; 2]>,
}

impl TestPointForce {
    /// `|F|` (T_0/r), NaN if excluded.
    pub fn magnitude(&self) -> f64 {
        self.force.map_or(f64::NAN, |f| f[0].hypot(f[1]))
    }
    /// `atan2(F_y, F_x)` in degrees in `(-180, 180]`, NaN if excluded.
    pub fn angle_degrees(&self) -> f64 {
        self.force
            .map_or(f64::NAN, |f| f[1].atan2(f[0]).to_degrees())
    }
}

/// The force on a test intruder of radius `test_radius` at each of `points` among the fixed intruders of
/// `fixed` at one state point (one table), with the exclusion zone `exclusion_factor (R_fixed + R_test)` of
/// [`TestIntruderField`](super::models::TestIntruderField).
///
/// # Errors
/// An invalid state point or a box too small for the cutoff.
pub fn test_point_forces(
    fixed: &Configuration,
    packing_fraction: f64,
    restitution: f64,
    options: &ModelOptions,
    test_radius: f64,
    exclusion_factor: f64,
    points: &[(String, [f64; 2])],
) -> Result<Vec<TestPointForce>> {
    let point = StatePoint::new(packing_fraction, restitution)?;
    let fluid = DrivenFluid::new(&point, options)?;
    let table = PressureTable::new(&fluid, fixed.box_side())?;
    let field = super::models::TestIntruderField::new(&table, fixed, test_radius, exclusion_factor);
    Ok(points
        .iter()
        .map(|(label, position)| TestPointForce {
            label: label.clone(),
            position: *position,
            force: field.force(*position),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact arithmetic up to rounding of a few dozen operations.
    const ROUNDING: f64 = 1e-12;

    #[test]
    fn logarithmic_fit_recovers_an_exact_logarithm() {
        let points: Vec<(f64, f64)> = [100.0, 200.0, 400.0, 800.0]
            .iter()
            .map(|&l: &f64| (l, 0.011 * l.ln() - 0.04))
            .collect();
        let fit = fit_logarithm(&points).unwrap();
        assert!((fit.slope - 0.011).abs() < ROUNDING);
        assert!((fit.intercept + 0.04).abs() < ROUNDING);
        assert!(fit.rms_residual < ROUNDING);
        assert!(fit_logarithm(&points[..1]).is_err());
        assert!(fit_logarithm(&[(100.0, 1.0), (100.0, 2.0)]).is_err());
    }

    #[test]
    fn linear_points_are_inclusive() {
        assert_eq!(linear_points(0.0, 1.0, 3), vec![0.0, 0.5, 1.0]);
        assert_eq!(linear_points(2.0, 1.0, 1), vec![2.0]);
    }
}
