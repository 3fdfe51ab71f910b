//! Force fields on a test intruder (SSW12 Fig. 5): the force on the test intruder at each point of a grid
//! around a fixed configuration, overdamped trajectories along the field, the equilibrium points and their
//! kind, and the subdomains where the test intruder is attracted towards the nearest fixed intruder.
//!
//! The field is given as a function `force(x) -> Option<[f64; 2]>` that returns `None` inside excluded zones, so
//! that this module knows nothing of how the force is computed.

use crate::geometry::minimum_image;
use crate::math::contour::zero_contour;
use crate::math::fixed_points::{find_equilibria, Equilibrium, EquilibriumKind};
use crate::math::ode::{integrate_planar_until, OdeSettings, Path};
use rayon::prelude::*;

/// A trajectory ends, captured, once it comes within this fraction of the grid spacing of a stable equilibrium
/// (well below a pixel of the figure).
pub const CAPTURE_OF_SPACING: f64 = 0.05;

/// A rectangular sampling grid.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldGrid {
    /// Grid lines along x (length, r).
    pub xs: Vec<f64>,
    /// Grid lines along y (length, r).
    pub ys: Vec<f64>,
}

impl FieldGrid {
    /// `nx x ny` nodes spanning `[x0, x1] x [y0, y1]` inclusive.
    pub fn uniform(x_range: (f64, f64), y_range: (f64, f64), nx: usize, ny: usize) -> Self {
        let line = |(a, b): (f64, f64), n: usize| -> Vec<f64> {
            if n <= 1 {
                vec![0.5 * (a + b)]
            } else {
                (0..n)
                    .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
                    .collect()
            }
        };
        FieldGrid {
            xs: line(x_range, nx),
            ys: line(y_range, ny),
        }
    }
}

/// One trajectory of the test intruder.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Where it started.
    pub start: [f64; 2],
    /// The integrated path.
    pub path: Path,
}

/// A computed force field.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldMap {
    /// The grid.
    pub grid: FieldGrid,
    /// `forces[iy][ix]`: force on the test intruder at `(xs[ix], ys[iy])` (T_0/r); `None` where excluded.
    pub forces: Vec<Vec<Option<[f64; 2]>>>,
    /// `attraction[iy][ix]`: the force component towards the nearest fixed intruder (T_0/r; > 0 attracted).
    pub attraction: Vec<Vec<Option<f64>>>,
    /// Zero contour of `attraction`: the outline of the attractive subdomains.
    pub attractive_outline: Vec<[(f64, f64); 2]>,
    /// Fraction of the non-excluded grid nodes where the test intruder is attracted.
    pub attractive_fraction: f64,
    /// Fraction of the non-excluded grid nodes where the force is exactly zero (force-free plateaus: with the
    /// chord rule of docs/theory.md 6.5 no fixed intruder shares a horizontal or vertical line with the test
    /// intruder there, so both chords of every surface point run to its own image).
    pub force_free_fraction: f64,
    /// Equilibrium points of the overdamped motion, with their kind.
    pub equilibria: Vec<Equilibrium>,
    /// Trajectories.
    pub trajectories: Vec<Trajectory>,
}

/// Bins of [`FieldMap::angle_histogram`] (30 degrees each).
pub const ANGLE_BINS: usize = 12;

/// A node counts as force-free in [`FieldMap::near_zero_fraction`] when `|F|` is below this fraction of the
/// median `|F|` over the non-excluded nodes.
pub const NEAR_ZERO_OF_MEDIAN: f64 = 1e-3;

impl FieldMap {
    fn magnitudes(&self) -> Vec<f64> {
        self.forces
            .iter()
            .flatten()
            .flatten()
            .map(|f| f[0].hypot(f[1]))
            .collect()
    }

    /// Fraction of the non-excluded nodes where `|F|` is below [`NEAR_ZERO_OF_MEDIAN`] times the median `|F|`:
    /// near zero only at isolated points (symmetry points, equilibria) for a rotation-covariant rule, on whole
    /// areas for the `axis` rule (docs/theory.md section 6.5). 0 for a field without nodes.
    pub fn near_zero_fraction(&self) -> f64 {
        let mut m = self.magnitudes();
        if m.is_empty() {
            return 0.0;
        }
        m.sort_by(f64::total_cmp);
        let median = m[m.len() / 2];
        m.iter()
            .filter(|&&v| v < NEAR_ZERO_OF_MEDIAN * median)
            .count() as f64
            / m.len() as f64
    }

    /// Directions of the force over the non-excluded nodes with `|F| > 0`: counts in [`ANGLE_BINS`] bins of 30
    /// degrees, bin `k` holding `atan2(F_y, F_x)` in `[-180 + 30 k, -150 + 30 k)` degrees.
    pub fn angle_histogram(&self) -> [usize; ANGLE_BINS] {
        let mut bins = [0; ANGLE_BINS];
        for f in self.forces.iter().flatten().flatten() {
            if f[0] == 0.0 && f[1] == 0.0 {
                continue;
            }
            let degrees = f[1].atan2(f[0]).to_degrees();
            let k = (((degrees + 180.0) / 30.0).floor() as usize).min(ANGLE_BINS - 1);
            bins[k] += 1;
        }
        bins
    }
}

/// Start points on a regular `count x count` grid over `window = [x0, x1, y0, y1]` (cell centres), keeping those
/// where `allowed` holds (outside the excluded zones).
pub fn grid_starts(
    window: [f64; 4],
    count: usize,
    allowed: impl Fn([f64; 2]) -> bool,
) -> Vec<[f64; 2]> {
    let mut starts = Vec::with_capacity(count * count);
    for iy in 0..count {
        for ix in 0..count {
            let p = [
                window[0] + (window[1] - window[0]) * (ix as f64 + 0.5) / count as f64,
                window[2] + (window[3] - window[2]) * (iy as f64 + 0.5) / count as f64,
            ];
            if allowed(p) {
                starts.push(p);
            }
        }
    }
    starts
}

/// The force on the test intruder at a named point (the form of SSW12 Table 1).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PointForce {
    /// Point name (A, B, ...).
    pub name: String,
    /// x (r).
    pub x: f64,
    /// y (r).
    pub y: f64,
    /// Force component along +x (T_0/r; NaN if the point is excluded).
    pub f_x: f64,
    /// Force component along +y (T_0/r; NaN if the point is excluded).
    pub f_y: f64,
    /// |F| (T_0/r; NaN if excluded).
    pub f_abs: f64,
    /// Angle of F from +x, counter-clockwise, in degrees in (-180, 180] (NaN if excluded).
    pub angle_deg: f64,
}

impl PointForce {
    /// From a force (`None`: excluded, all force columns NaN).
    pub fn new(name: impl Into<String>, position: [f64; 2], force: Option<[f64; 2]>) -> Self {
        let f = force.unwrap_or([f64::NAN, f64::NAN]);
        PointForce {
            name: name.into(),
            x: position[0],
            y: position[1],
            f_x: f[0],
            f_y: f[1],
            f_abs: f[0].hypot(f[1]),
            angle_deg: f[1].atan2(f[0]).to_degrees(),
        }
    }
}

/// Start points evenly spaced on a circle.
pub fn ring_starts(centre: [f64; 2], radius: f64, count: usize) -> Vec<[f64; 2]> {
    (0..count)
        .map(|i| {
            let a = std::f64::consts::TAU * (i as f64 + 0.5) / count as f64;
            [centre[0] + radius * a.cos(), centre[1] + radius * a.sin()]
        })
        .collect()
}

/// The force component at `x` towards the nearest of `centres` (periodic box of side `box_side`).
pub fn attraction_towards_nearest(
    x: [f64; 2],
    force: [f64; 2],
    centres: &[[f64; 2]],
    box_side: f64,
) -> Option<f64> {
    let nearest = centres
        .iter()
        .map(|c| {
            let d = [
                minimum_image(c[0] - x[0], box_side),
                minimum_image(c[1] - x[1], box_side),
            ];
            (d[0].hypot(d[1]), d)
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))?;
    if nearest.0 == 0.0 {
        return None;
    }
    Some((force[0] * nearest.1[0] + force[1] * nearest.1[1]) / nearest.0)
}

/// Evaluate the field on `grid` (in parallel), locate and classify its zeros, outline the attractive
/// subdomains and integrate the trajectories from `starts`. `progress(n)` is called as grid rows finish.
///
/// Equilibria are zeros of `force` found by Newton iteration seeded from grid cells where both components change
/// sign, accepted when `|F| <= equilibrium_tolerance`.
pub fn compute_field<F>(
    force: &F,
    centres: &[[f64; 2]],
    box_side: f64,
    grid: FieldGrid,
    starts: &[[f64; 2]],
    ode: &OdeSettings,
    equilibrium_tolerance: f64,
    progress: &(dyn Fn(u64) + Sync),
) -> FieldMap
where
    F: Fn([f64; 2]) -> Option<[f64; 2]> + Sync,
{
    let forces: Vec<Vec<Option<[f64; 2]>>> = grid
        .ys
        .par_iter()
        .map(|&y| {
            let row = grid.xs.iter().map(|&x| force([x, y])).collect();
            progress(1);
            row
        })
        .collect();
    let attraction: Vec<Vec<Option<f64>>> = grid
        .ys
        .iter()
        .zip(&forces)
        .map(|(&y, row)| {
            grid.xs
                .iter()
                .zip(row)
                .map(|(&x, f)| {
                    f.filter(|f| f[0] != 0.0 || f[1] != 0.0)
                        .and_then(|f| attraction_towards_nearest([x, y], f, centres, box_side))
                })
                .collect()
        })
        .collect();
    let total = forces.iter().flatten().filter(|f| f.is_some()).count();
    let force_free = forces
        .iter()
        .flatten()
        .flatten()
        .filter(|f| f[0] == 0.0 && f[1] == 0.0)
        .count();
    let attracted = attraction
        .iter()
        .flatten()
        .flatten()
        .filter(|v| **v > 0.0)
        .count();
    let attractive_outline = zero_contour(&grid.xs, &grid.ys, &attraction);
    let spacing = if grid.xs.len() > 1 {
        grid.xs[1] - grid.xs[0]
    } else {
        1.0
    };
    // Zeros on a force-free plateau (identically zero Jacobian) are not isolated equilibria: drop them.
    let equilibria: Vec<Equilibrium> = find_equilibria(
        force,
        &grid.xs,
        &grid.ys,
        &forces,
        equilibrium_tolerance,
        0.5 * spacing,
    )
    .into_iter()
    .filter(|e| e.jacobian.iter().flatten().any(|v| *v != 0.0))
    .collect();
    // A path that comes within a small fraction of the grid spacing of a stable equilibrium has reached it.
    let capture = CAPTURE_OF_SPACING * spacing;
    let stable: Vec<[f64; 2]> = equilibria
        .iter()
        .filter(|e| e.kind == EquilibriumKind::Stable)
        .map(|e| e.position)
        .collect();
    let trajectories = starts
        .par_iter()
        .map(|&s| Trajectory {
            start: s,
            path: integrate_planar_until(force, s, ode, |x| {
                stable
                    .iter()
                    .any(|e| (x[0] - e[0]).hypot(x[1] - e[1]) < capture)
            }),
        })
        .collect();
    FieldMap {
        grid,
        forces,
        attraction,
        attractive_outline,
        attractive_fraction: if total > 0 {
            attracted as f64 / total as f64
        } else {
            0.0
        },
        force_free_fraction: if total > 0 {
            force_free as f64 / total as f64
        } else {
            0.0
        },
        equilibria,
        trajectories,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_central_attractor_has_one_stable_point_and_converging_paths() {
        // A linear field with a stable zero at (70, 50), excluded within 5 of a "fixed intruder" at (30, 50).
        let f = |p: [f64; 2]| {
            if (p[0] - 30.0).hypot(p[1] - 50.0) < 5.0 {
                None
            } else {
                Some([-(p[0] - 70.0) * 1e-3, -(p[1] - 50.0) * 1e-3])
            }
        };
        let grid = FieldGrid::uniform((0.0, 100.0), (0.0, 100.0), 41, 41);
        let ode = OdeSettings {
            max_length: 400.0,
            ..Default::default()
        };
        let map = compute_field(
            &f,
            &[[30.0, 50.0]],
            200.0,
            grid,
            &ring_starts([70.0, 50.0], 20.0, 6),
            &ode,
            1e-9,
            &|_| {},
        );
        assert_eq!(map.equilibria.len(), 1, "{:?}", map.equilibria);
        assert_eq!(map.equilibria[0].kind, EquilibriumKind::Stable);
        assert!((map.equilibria[0].position[0] - 70.0).abs() < 1e-6);
        for t in &map.trajectories {
            let end = t.path.points.last().unwrap();
            assert!(
                (end[0] - 70.0).hypot(end[1] - 50.0) < 0.1,
                "{end:?} {:?}",
                t.path.stop
            );
        }
        assert!(
            map.forces[20][12].is_none(),
            "the node at (30, 50) is excluded"
        );
        assert!(map.attractive_fraction > 0.0 && map.attractive_fraction < 1.0);
        assert!(!map.attractive_outline.is_empty());
    }
}
