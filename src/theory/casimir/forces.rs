//! Forces on the intruders of a configuration from the tabulated `p_f` (docs/theory.md sections 6.3 and 6.5), by
//! the table's [`GeometryRule`]: `normal` and `frames` in the [`covariant`](super::covariant) module, `axis` here.
//!
//! The `axis` rule, for intruder `i` and the axis `x` (likewise `y` with vertical chords):
//! ```text
//! F_x = int_{-R}^{R} ds [ p_f(D_backward(s)) - p_f(D_forward(s)) ]
//! ```
//! The fluid in the chord behind the intruder pushes it forward and vice versa. For the reference pair the force
//! on A (left) is `f_x = -F_AB` with `F_AB = int dy [p_f(D_in) - p_f(D_out)]` (section 6.3; `F_AB > 0` is
//! repulsion), and [`pair_force`] returns `F_AB = -(f_A . e_AB)`.
//!
//! # Quadrature over the surface
//! The offset range `(-R, R)` is split at the [`breakpoints`] where the set
//! of obstacles changes; on each segment `[a, b]` the substitution `s = c + h sin theta` (`c = (a+b)/2`,
//! `h = (b-a)/2`) turns the square-root behaviour of the chords at both ends into a smooth function of `theta`,
//! integrated by Gauss-Legendre with [`TableSettings::surface_nodes`](super::TableSettings) nodes on an undivided
//! surface (48 by default) and proportionally fewer (at least 12) on shorter segments; a segment with no obstacle
//! (both chords run to the own image) contributes exactly zero and is skipped. Measured against 256 nodes:
//! relative error below 1e-8 for the reference pair and for a scattered four-intruder configuration (tested).

use super::PressureTable;
use crate::error::{Error, Result};
use crate::geometry::chords::{breakpoints, Axis};
use crate::geometry::{minimum_image, Configuration};
use crate::theory::GeometryRule;
use rayon::prelude::*;

/// The force on one intruder (Cartesian components along `+x` and `+y`, in T_0/r).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct IntruderForce {
    /// The intruder's name.
    pub name: String,
    /// Its centre (length).
    pub center: [f64; 2],
    /// Its radius (length).
    pub radius: f64,
    /// `(F_x, F_y)` on the intruder (T_0/r).
    pub force: [f64; 2],
}

impl IntruderForce {
    /// `|F|` (T_0/r).
    pub fn magnitude(&self) -> f64 {
        self.force[0].hypot(self.force[1])
    }
    /// Direction of the force, `atan2(F_y, F_x)` in degrees, in `[-180, 180]` (0 for a zero force).
    pub fn angle_degrees(&self) -> f64 {
        self.force[1].atan2(self.force[0]).to_degrees()
    }
}

impl PressureTable {
    /// The force on every intruder of `configuration`, in input order (docs/theory.md section 6.5).
    ///
    /// # Errors
    /// A configuration whose box side differs from the table's (`p_f` depends on `L` through `k_L = 2 pi/L`).
    pub fn forces(&self, configuration: &Configuration) -> Result<Vec<IntruderForce>> {
        self.check_box(configuration)?;
        // The covariant rules' intruders in parallel (rayon) from four on: each is independent, the order of the
        // result is kept (the axis rule is fast enough that threads cost more than they save).
        let n = configuration.intruders().len();
        let force = |i: usize| self.force_unchecked(configuration, i);
        let forces: Vec<[f64; 2]> = if n >= 4 && self.geometry() != GeometryRule::Axis {
            (0..n).into_par_iter().map(force).collect()
        } else {
            (0..n).map(force).collect()
        };
        Ok((0..n)
            .map(|i| {
                let intruder = &configuration.intruders()[i];
                IntruderForce {
                    name: intruder.name.clone(),
                    center: intruder.center,
                    radius: intruder.radius,
                    force: forces[i],
                }
            })
            .collect())
    }

    /// The force `(F_x, F_y)` on the intruder `index` only (T_0/r).
    ///
    /// # Errors
    /// As [`PressureTable::forces`], or an index out of range.
    pub fn force_on(&self, configuration: &Configuration, index: usize) -> Result<[f64; 2]> {
        self.check_box(configuration)?;
        if index >= configuration.intruders().len() {
            return Err(Error::out_of_range(
                "intruder index",
                index as f64,
                format!("0 <= index < {}", configuration.intruders().len()),
            ));
        }
        Ok(self.force_unchecked(configuration, index))
    }

    /// The force on intruder `index` by the table's geometry rule (index and box already checked).
    fn force_unchecked(&self, configuration: &Configuration, index: usize) -> [f64; 2] {
        match self.geometry() {
            GeometryRule::Axis => [
                self.axis_force(configuration, index, Axis::X),
                self.axis_force(configuration, index, Axis::Y),
            ],
            GeometryRule::Normal => self.normal_force(configuration, index),
            GeometryRule::Frames => self.frames_force(configuration, index),
        }
    }

    fn check_box(&self, configuration: &Configuration) -> Result<()> {
        let (l_table, l_config) = (self.box_side(), configuration.box_side());
        if (l_table - l_config).abs() > 1e-12 * l_table {
            return Err(Error::invalid(
                "box_side",
                format!(
                    "the pressure table was built for L = {l_table} but the configuration has L = {l_config}; \
                     build a table for this box"
                ),
            ));
        }
        Ok(())
    }

    /// `int ds [p_f(D_backward) - p_f(D_forward)]` over the intruder's projection, split at breakpoints.
    ///
    /// Within a segment the set of obstacles cutting the line is fixed, so they are collected once per segment
    /// and the chords follow from constant centre separations (the same rule as
    /// [`chords`](crate::geometry::chords::chords), which the tests compare against).
    fn axis_force(&self, configuration: &Configuration, index: usize, axis: Axis) -> f64 {
        let intruders = configuration.intruders();
        let me = &intruders[index];
        let radius = me.radius;
        let box_side = configuration.box_side();
        let (along, across) = (axis.along(), axis.across());
        let mut edges = Vec::with_capacity(4);
        edges.push(-radius);
        edges.extend(breakpoints(configuration, index, axis));
        edges.push(radius);
        // (transverse centre offset t_j, R_j^2, separation ahead Delta_j in [0, L)) of the obstacles of a segment.
        let mut obstacles: Vec<(f64, f64, f64)> = Vec::with_capacity(intruders.len());
        let mut total = 0.0;
        for segment in edges.windows(2) {
            let centre = 0.5 * (segment[0] + segment[1]);
            let half = 0.5 * (segment[1] - segment[0]);
            obstacles.clear();
            for (j, other) in intruders.iter().enumerate() {
                if j == index {
                    continue;
                }
                let offset = minimum_image(other.center[across] - me.center[across], box_side);
                if (centre - offset).abs() < other.radius {
                    let ahead = (other.center[along] - me.center[along]).rem_euclid(box_side);
                    obstacles.push((offset, other.radius * other.radius, ahead));
                }
            }
            if obstacles.is_empty() {
                // Both chords run to the own image: equal at every node, so the segment adds exactly zero.
                continue;
            }
            let needed = self.settings().surface_nodes as f64 * half / radius;
            let rule = self
                .surface_rules
                .iter()
                .find(|r| r.len() as f64 >= needed)
                .unwrap_or(&self.surface_rules[3]);
            let mut sum = 0.0;
            for &(sine, weight) in rule {
                let s = centre + half * sine;
                let own = (radius * radius - s * s).max(0.0).sqrt();
                let mut forward = box_side - 2.0 * own;
                let mut backward = forward;
                for &(offset, radius_squared, ahead) in &obstacles {
                    let d = s - offset;
                    let other = (radius_squared - d * d).max(0.0).sqrt();
                    forward = forward.min(ahead - other - own);
                    backward = backward.min(box_side - ahead - other - own);
                }
                sum += weight * (self.pressure(backward) - self.pressure(forward));
            }
            total += half * sum;
        }
        total
    }
}

/// The pair force in SSW12's convention for a two-intruder configuration: `F_AB = -(f_A . e_AB)`, with `e_AB` the
/// unit vector from A (the first intruder) to B along the minimum image. `F_AB > 0` is repulsion (section 6.3).
///
/// # Errors
/// A configuration without exactly two intruders, or as [`PressureTable::forces`].
pub fn pair_force(table: &PressureTable, configuration: &Configuration) -> Result<f64> {
    let intruders = configuration.intruders();
    if intruders.len() != 2 {
        return Err(Error::invalid(
            "configuration",
            format!(
                "the pair force F_AB needs exactly two intruders, this configuration has {}",
                intruders.len()
            ),
        ));
    }
    let force = table.force_on(configuration, 0)?;
    let direction = separation(configuration, 0, 1);
    Ok(-(force[0] * direction[0] + force[1] * direction[1]))
}

/// Unit vector from intruder `from` to intruder `to` along the minimum image.
pub(crate) fn separation(configuration: &Configuration, from: usize, to: usize) -> [f64; 2] {
    let (a, b) = (
        configuration.intruders()[from].center,
        configuration.intruders()[to].center,
    );
    let box_side = configuration.box_side();
    let d = [
        minimum_image(b[0] - a[0], box_side),
        minimum_image(b[1] - a[1], box_side),
    ];
    let norm = d[0].hypot(d[1]);
    [d[0] / norm, d[1] / norm]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::chords::chords;
    use crate::geometry::Intruder;
    use crate::math::quadrature::GaussLegendre;
    use crate::theory::casimir::{PowerLawIntegrand, TableSettings, TABLE_TOLERANCE};
    use crate::theory::Normalisation;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// theory.md 6.4 gives I_geo to 5 significant digits: half a unit of the last digit.
    const GEOMETRY_DIGITS: f64 = 0.0005;

    // These tests check the axis rule (the covariant rules: tests/it/geometry.rs).

    /// Level-0 geometry integral `I_geo = -pi^2 F_AB / G2` with `G2 = 1`, `r* = 2` (theory.md 6.4).
    fn geometry_integral(box_side: f64, distance: f64, settings: TableSettings) -> f64 {
        let g = PowerLawIntegrand {
            amplitude: 1.0,
            plateau: 0.0,
        };
        let table =
            PressureTable::from_integrand(&g, 2.0, box_side, Normalisation::Physical, settings)
                .unwrap()
                .with_geometry(GeometryRule::Axis);
        let config = Configuration::reference_pair(box_side, 10.0, distance).unwrap();
        -PI * PI * pair_force(&table, &config).unwrap()
    }

    #[test]
    fn geometry_integral_reference_values() {
        for (box_side, distance, expected) in [
            (200.0, 30.0, 60.158),
            (200.0, 40.0, 43.729),
            (400.0, 30.0, 83.514),
        ] {
            let value = geometry_integral(box_side, distance, TableSettings::default());
            assert!(
                (value - expected).abs() < GEOMETRY_DIGITS,
                "L = {box_side}, D = {distance}: {value} vs {expected}"
            );
        }
    }

    #[test]
    fn geometry_integral_converged_under_refinement() {
        let coarse = geometry_integral(200.0, 30.0, TableSettings::default());
        let fine = geometry_integral(200.0, 30.0, TableSettings::default().refined());
        assert!(
            (coarse / fine - 1.0).abs() < TABLE_TOLERANCE,
            "{coarse} vs {fine}"
        );
    }

    fn table() -> PressureTable {
        // g = -1/k^2 + small bump: repulsive like phi = 0.24, with some k structure.
        let g = |k: f64| -1.0 / (k * k) + 0.5 * (-(k - 0.5).powi(2) / 0.05).exp();
        PressureTable::from_integrand(
            &g,
            2.0,
            200.0,
            Normalisation::Physical,
            TableSettings::default(),
        )
        .unwrap()
        .with_geometry(GeometryRule::Axis)
    }

    #[test]
    fn symmetric_pair_equal_and_opposite_and_zero_at_half_box() {
        let t = table();
        let c = Configuration::reference_pair(200.0, 10.0, 30.0).unwrap();
        let f = t.forces(&c).unwrap();
        assert!((f[0].force[0] + f[1].force[0]).abs() < 1e-12 * f[0].magnitude());
        assert!(f[0].force[1].abs() < 1e-12 && f[1].force[1].abs() < 1e-12);
        let half = Configuration::reference_pair(200.0, 10.0, 100.0).unwrap();
        assert!(pair_force(&t, &half).unwrap().abs() < 1e-12);
        assert!(pair_force(&t, &c).unwrap() > 0.0, "g < 0 is repulsive");
    }

    #[test]
    fn single_intruder_feels_nothing_and_box_mismatch_is_an_error() {
        let t = table();
        let c =
            Configuration::new(200.0, vec![Intruder::new("A", 37.0, 150.0, 10.0)], 1.0).unwrap();
        let f = t.forces(&c).unwrap();
        assert!(f[0].magnitude() < 1e-12);
        let other = Configuration::reference_pair(300.0, 10.0, 30.0).unwrap();
        assert!(t
            .forces(&other)
            .unwrap_err()
            .to_string()
            .contains("box_side"));
        assert!(pair_force(&t, &c).is_err());
    }

    #[test]
    fn rotated_pair_gives_the_same_pair_force() {
        let t = table();
        let along_x = Configuration::reference_pair(200.0, 10.0, 30.0).unwrap();
        let along_y = Configuration::new(
            200.0,
            vec![
                Intruder::new("A", 100.0, 85.0, 10.0),
                Intruder::new("B", 100.0, 115.0, 10.0),
            ],
            1.0,
        )
        .unwrap();
        let (fx, fy) = (
            pair_force(&t, &along_x).unwrap(),
            pair_force(&t, &along_y).unwrap(),
        );
        assert!((fx - fy).abs() < 1e-12 * fx.abs());
        let f = t.forces(&along_y).unwrap();
        assert!(f[0].force[0].abs() < 1e-12 && f[0].force[1] < 0.0);
        assert!((f[0].angle_degrees() + 90.0).abs() < 1e-9);
    }

    /// The force integral with the pure chord function of the geometry module, as a slow reference.
    fn reference_axis_force(t: &PressureTable, c: &Configuration, index: usize, axis: Axis) -> f64 {
        let radius = c.intruders()[index].radius;
        let mut edges = vec![-radius];
        edges.extend(breakpoints(c, index, axis));
        edges.push(radius);
        let mut total = 0.0;
        for seg in edges.windows(2) {
            let (centre, half) = (0.5 * (seg[0] + seg[1]), 0.5 * (seg[1] - seg[0]));
            let needed = t.settings().surface_nodes as f64 * half / radius;
            let order = t
                .surface_rules
                .iter()
                .map(|r| r.len())
                .find(|&n| n as f64 >= needed)
                .unwrap();
            let rule = GaussLegendre::new(order).unwrap();
            for (theta, w) in rule.scaled(-FRAC_PI_2, FRAC_PI_2) {
                let p = chords(c, index, axis, centre + half * theta.sin()).unwrap();
                total += w * half * theta.cos() * (t.pressure(p.backward) - t.pressure(p.forward));
            }
        }
        total
    }

    #[test]
    fn fast_segment_path_matches_the_chord_function() {
        let t = table();
        let c = Configuration::new(
            200.0,
            vec![
                Intruder::new("A", 60.0, 90.0, 10.0),
                Intruder::new("B", 95.0, 104.0, 10.0),
                Intruder::new("C", 72.0, 131.0, 8.0),
                Intruder::new("D", 180.0, 10.0, 12.0),
                Intruder::new("E", 5.0, 195.0, 9.0),
            ],
            1.0,
        )
        .unwrap();
        let forces = t.forces(&c).unwrap();
        for (i, f) in forces.iter().enumerate() {
            for axis in [Axis::X, Axis::Y] {
                let slow = reference_axis_force(&t, &c, i, axis);
                let fast = f.force[axis.along()];
                assert!((slow - fast).abs() < 1e-13, "{i} {axis:?}: {slow} {fast}");
            }
        }
    }

    #[test]
    fn offset_pair_converges_with_breakpoints() {
        // B partly cuts A's horizontal lines: the split at the tangent keeps the quadrature accurate.
        let g = |k: f64| -1.0 / (k * k);
        let build = |s| {
            PressureTable::from_integrand(&g, 2.0, 200.0, Normalisation::Physical, s)
                .unwrap()
                .with_geometry(GeometryRule::Axis)
        };
        let c = Configuration::new(
            200.0,
            vec![
                Intruder::new("A", 100.0, 100.0, 10.0),
                Intruder::new("B", 135.0, 113.0, 10.0),
            ],
            1.0,
        )
        .unwrap();
        let coarse = build(TableSettings::default()).force_on(&c, 0).unwrap();
        let fine = build(TableSettings::default().refined())
            .force_on(&c, 0)
            .unwrap();
        let scale = fine[0].hypot(fine[1]);
        for axis in 0..2 {
            assert!(
                (coarse[axis] - fine[axis]).abs() < TABLE_TOLERANCE * scale,
                "{coarse:?} {fine:?}"
            );
        }
    }
}
