//! Phase-diagram slices of the sign of the pair force (SSW12 Fig. 4a-d): `F_AB` on a grid in a plane of
//! `(phi, D_AB, alpha)` with the third parameter fixed, and the interface `F_AB = 0` located by bracketed root
//! finding (Brent) between grid nodes of opposite sign, not read off the grid.
//!
//! The force model is abstract ([`PairForceModel`]) so that the expensive per-state-point work (the fluid and its
//! pressure table) is done once per `(phi, alpha)` and reused for every `D_AB`.

use crate::error::{Error, Result};
use crate::math::roots::brent;
use rayon::prelude::*;

/// A pair-force model: per-state-point preparation, then the force at any centre distance.
pub trait PairForceModel: Sync {
    /// What is prepared once per `(phi, alpha)`.
    type State: Send + Sync;
    /// Prepare the state point.
    ///
    /// # Errors
    /// An invalid state point.
    fn prepare(&self, packing_fraction: f64, restitution: f64) -> Result<Self::State>;
    /// The pair force `F_AB` (T_0/r, `> 0` repulsion) at centre distance `distance` (r).
    ///
    /// # Errors
    /// An invalid geometry.
    fn pair_force(&self, state: &Self::State, distance: f64) -> Result<f64>;
}

/// The plane of a slice: `x-y` parameters, the third fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Plane {
    /// x = phi, y = D_AB; alpha fixed.
    PhiD,
    /// x = phi, y = alpha; D_AB fixed.
    PhiAlpha,
    /// x = D_AB, y = alpha; phi fixed.
    DAlpha,
}

/// The three control parameters, as named in CSV columns and on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parameter {
    /// Packing fraction `phi`.
    Phi,
    /// Centre distance `D_AB` (r).
    D,
    /// Restitution `alpha`.
    Alpha,
}

impl Parameter {
    /// Column / key name: `phi`, `d`, `alpha`.
    pub fn key(self) -> &'static str {
        match self {
            Parameter::Phi => "phi",
            Parameter::D => "d",
            Parameter::Alpha => "alpha",
        }
    }
    /// Axis label with units.
    pub fn label(self) -> &'static str {
        match self {
            Parameter::Phi => "packing fraction phi",
            Parameter::D => "centre distance D_AB / r",
            Parameter::Alpha => "restitution alpha",
        }
    }
}

impl Plane {
    /// The (x, y, fixed) parameters of this plane.
    pub fn parameters(self) -> (Parameter, Parameter, Parameter) {
        match self {
            Plane::PhiD => (Parameter::Phi, Parameter::D, Parameter::Alpha),
            Plane::PhiAlpha => (Parameter::Phi, Parameter::Alpha, Parameter::D),
            Plane::DAlpha => (Parameter::D, Parameter::Alpha, Parameter::Phi),
        }
    }
    /// The control parameters `(phi, d, alpha)` of the point `(x, y)` of this plane with the third at `fixed`.
    pub fn compose(self, x: f64, y: f64, fixed: f64) -> (f64, f64, f64) {
        point(self, x, y, fixed)
    }
    /// Name as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Plane::PhiD => "phi-d",
            Plane::PhiAlpha => "phi-alpha",
            Plane::DAlpha => "d-alpha",
        }
    }
}

/// A point of the interface `F_AB = 0`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct InterfacePoint {
    /// x coordinate (the root).
    pub x: f64,
    /// y coordinate (the row).
    pub y: f64,
    /// The value of the fixed parameter.
    pub fixed: f64,
    /// Index of the root within its row (0 for the first sign change along x).
    pub branch: usize,
}

/// A computed slice.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseSlice {
    /// The plane.
    pub plane: Plane,
    /// The value of the fixed parameter.
    pub fixed: f64,
    /// Grid along x.
    pub xs: Vec<f64>,
    /// Grid along y.
    pub ys: Vec<f64>,
    /// `forces[iy][ix]` = F_AB at `(xs[ix], ys[iy])` (T_0/r).
    pub forces: Vec<Vec<f64>>,
    /// Interface points, row by row.
    pub interface: Vec<InterfacePoint>,
}

fn point(plane: Plane, x: f64, y: f64, fixed: f64) -> (f64, f64, f64) {
    // Returns (phi, d, alpha).
    match plane {
        Plane::PhiD => (x, y, fixed),
        Plane::PhiAlpha => (x, fixed, y),
        Plane::DAlpha => (fixed, x, y),
    }
}

/// `F_AB` at one `(phi, d, alpha)`.
fn force_at<M: PairForceModel>(model: &M, phi: f64, d: f64, alpha: f64) -> Result<f64> {
    let state = model.prepare(phi, alpha)?;
    model.pair_force(&state, d)
}

/// Evaluate `F_AB` on the grid `xs x ys` of `plane` with the third parameter at `fixed`, in parallel, sharing the
/// per-state-point preparation where the plane allows. `progress(n)` reports finished grid nodes.
///
/// # Errors
/// The first invalid state point or geometry met.
pub fn force_grid<M: PairForceModel>(
    model: &M,
    plane: Plane,
    fixed: f64,
    xs: &[f64],
    ys: &[f64],
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Vec<f64>>> {
    match plane {
        Plane::PhiD => {
            // One state per column (phi); all d in it.
            let columns: Vec<Vec<f64>> = xs
                .par_iter()
                .map(|&phi| {
                    let state = model.prepare(phi, fixed)?;
                    let column = ys
                        .iter()
                        .map(|&d| model.pair_force(&state, d))
                        .collect::<Result<Vec<f64>>>();
                    progress(ys.len() as u64);
                    column
                })
                .collect::<Result<_>>()?;
            Ok((0..ys.len())
                .map(|iy| columns.iter().map(|c| c[iy]).collect())
                .collect())
        }
        Plane::PhiAlpha => ys
            .par_iter()
            .map(|&alpha| {
                xs.iter()
                    .map(|&phi| {
                        let f = force_at(model, phi, fixed, alpha);
                        progress(1);
                        f
                    })
                    .collect::<Result<Vec<f64>>>()
            })
            .collect(),
        Plane::DAlpha => ys
            .par_iter()
            .map(|&alpha| {
                let state = model.prepare(fixed, alpha)?;
                let row = xs
                    .iter()
                    .map(|&d| model.pair_force(&state, d))
                    .collect::<Result<Vec<f64>>>();
                progress(xs.len() as u64);
                row
            })
            .collect(),
    }
}

/// Grid values with `|F| <= ZERO_FLOOR * max |F|` are treated as zero (rounding noise) by [`locate_interface`].
pub const ZERO_FLOOR: f64 = 1e-9;

/// The magnitude below which a grid value counts as zero: [`ZERO_FLOOR`] times the largest finite |F_AB| of the
/// grid (F_AB vanishes by symmetry at D_AB = L/2, where the computed value is rounding noise of either sign).
pub fn rounding_floor(forces: &[Vec<f64>]) -> f64 {
    ZERO_FLOOR
        * forces
            .iter()
            .flatten()
            .filter(|f| f.is_finite())
            .fold(0.0_f64, |m, f| m.max(f.abs()))
}

/// Locate the interface: in every grid row, each pair of neighbouring nodes with opposite signs of `F_AB`
/// brackets a root in x, refined by Brent's method to `tolerance` (in x units).
///
/// # Errors
/// A failed root search (non-finite force inside a bracket).
pub fn locate_interface<M: PairForceModel>(
    model: &M,
    plane: Plane,
    fixed: f64,
    xs: &[f64],
    ys: &[f64],
    forces: &[Vec<f64>],
    tolerance: f64,
) -> Result<Vec<InterfacePoint>> {
    let floor = rounding_floor(forces);
    let rows: Vec<Vec<InterfacePoint>> = ys
        .par_iter()
        .zip(forces.par_iter())
        .map(|(&y, row)| -> Result<Vec<InterfacePoint>> {
            let mut found = Vec::new();
            // For phi-d and d-alpha rows, the state is shared along the row when x is not phi.
            let shared = match plane {
                Plane::DAlpha => Some(model.prepare(fixed, y)?),
                _ => None,
            };
            for ix in 0..xs.len().saturating_sub(1) {
                let (a, b) = (row[ix], row[ix + 1]);
                // Values within the rounding floor count as zero and bracket nothing: F_AB vanishes by symmetry at
                // D_AB = L/2, where the computed value is rounding noise of either sign.
                if !(a.is_finite() && b.is_finite())
                    || a.abs() <= floor
                    || b.abs() <= floor
                    || (a > 0.0) == (b > 0.0)
                {
                    continue;
                }
                let mut failure: Option<Error> = None;
                let root = brent(
                    |x| {
                        let (phi, d, alpha) = point(plane, x, y, fixed);
                        let value = match &shared {
                            Some(state) => model.pair_force(state, d),
                            None => force_at(model, phi, d, alpha),
                        };
                        value.unwrap_or_else(|e| {
                            failure.get_or_insert(e);
                            f64::NAN
                        })
                    },
                    xs[ix],
                    xs[ix + 1],
                    tolerance,
                );
                if let Some(e) = failure {
                    return Err(e);
                }
                found.push(InterfacePoint {
                    x: root?.value,
                    y,
                    fixed,
                    branch: found.len(),
                });
            }
            Ok(found)
        })
        .collect::<Result<_>>()?;
    Ok(rows.into_iter().flatten().collect())
}

/// Grid and interface of one slice.
///
/// # Errors
/// As [`force_grid`] and [`locate_interface`].
pub fn phase_slice<M: PairForceModel>(
    model: &M,
    plane: Plane,
    fixed: f64,
    xs: Vec<f64>,
    ys: Vec<f64>,
    tolerance: f64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<PhaseSlice> {
    let forces = force_grid(model, plane, fixed, &xs, &ys, progress)?;
    let interface = locate_interface(model, plane, fixed, &xs, &ys, &forces, tolerance)?;
    Ok(PhaseSlice {
        plane,
        fixed,
        xs,
        ys,
        forces,
        interface,
    })
}

/// The interface alone for another value of the fixed parameter (for dashed curves and the interface surface):
/// the grid is evaluated at the same nodes but not returned.
///
/// # Errors
/// As [`phase_slice`].
pub fn interface_only<M: PairForceModel>(
    model: &M,
    plane: Plane,
    fixed: f64,
    xs: &[f64],
    ys: &[f64],
    tolerance: f64,
) -> Result<Vec<InterfacePoint>> {
    let forces = force_grid(model, plane, fixed, xs, ys, &|_| {})?;
    locate_interface(model, plane, fixed, xs, ys, &forces, tolerance)
}

/// Interface points as polylines per branch (a NaN point separates branches), for drawing.
pub fn interface_polyline(points: &[InterfacePoint]) -> Vec<(f64, f64)> {
    let branches = points.iter().map(|p| p.branch).max().map_or(0, |b| b + 1);
    let mut out = Vec::new();
    for b in 0..branches {
        out.extend(points.iter().filter(|p| p.branch == b).map(|p| (p.x, p.y)));
        out.push((f64::NAN, f64::NAN));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A toy model: F = (phi_c(d, alpha) - phi) with phi_c = 0.4 + 0.002 d + 0.1 (alpha - 0.8).
    struct Toy;
    impl PairForceModel for Toy {
        type State = (f64, f64);
        fn prepare(&self, phi: f64, alpha: f64) -> Result<(f64, f64)> {
            Ok((phi, alpha))
        }
        fn pair_force(&self, s: &(f64, f64), d: f64) -> Result<f64> {
            Ok(0.4 + 0.002 * d + 0.1 * (s.1 - 0.8) - s.0)
        }
    }

    #[test]
    fn interface_is_refined_beyond_the_grid() {
        let xs: Vec<f64> = (0..=10).map(|i| 0.3 + 0.04 * i as f64).collect();
        let ys: Vec<f64> = (0..=5).map(|i| 0.6 + 0.07 * i as f64).collect();
        let slice =
            phase_slice(&Toy, Plane::PhiAlpha, 30.0, xs, ys.clone(), 1e-10, &|_| {}).unwrap();
        assert_eq!(slice.interface.len(), ys.len());
        for p in &slice.interface {
            let exact = 0.4 + 0.06 + 0.1 * (p.y - 0.8);
            assert!((p.x - exact).abs() < 1e-9, "{p:?}");
        }
        assert!(slice.forces[0][0] > 0.0);
    }

    #[test]
    fn all_planes_agree_on_the_same_model() {
        let ds: Vec<f64> = (0..=8).map(|i| 20.0 + 10.0 * i as f64).collect();
        let phis: Vec<f64> = (0..=10).map(|i| 0.3 + 0.04 * i as f64).collect();
        let s = phase_slice(&Toy, Plane::PhiD, 0.8, phis, ds, 1e-10, &|_| {}).unwrap();
        for p in &s.interface {
            assert!((p.x - (0.4 + 0.002 * p.y)).abs() < 1e-9);
        }
        let alphas: Vec<f64> = (0..=4).map(|i| 0.6 + 0.1 * i as f64).collect();
        let ds: Vec<f64> = (0..=40).map(|i| 2.5 * i as f64).collect();
        let s = phase_slice(&Toy, Plane::DAlpha, 0.5, ds, alphas, 1e-10, &|_| {}).unwrap();
        for p in &s.interface {
            assert!((0.4 + 0.002 * p.x + 0.1 * (p.y - 0.8) - 0.5).abs() < 1e-9);
        }
    }
}
