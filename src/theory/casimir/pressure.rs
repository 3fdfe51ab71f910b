//! The pressure-fluctuation function `p_f(D)` of a free chord of length `D` (docs/theory.md sections 6.2-6.3),
//! tabulated once per state point, model and box side.
//!
//! ```text
//! p_f(D) = c  int_{2 pi/D}^{K} dk_x  h(k_x),     h(k_x) = int_{k_L}^{K} dk_y g(sqrt(k_x^2 + k_y^2)),
//! K = 2 pi / r*,  k_L = 2 pi / L,  c = 1/pi^2 (physical, section 6.3) or 1 (literal Eq. (2), section 6.2).
//! ```
//!
//! # Numerics (section 6.6, adapted)
//! * The inner integral `h` is one Gauss-Legendre panel in `ln k_y` (`transverse_nodes` nodes). In `ln k` the
//!   integrand `k_y g` of the leading `1/k^2` model is a smooth bump of width ~1, so the rule converges
//!   geometrically; the same holds for the full `g_ex`, which is smooth on the scale of `ln k`.
//! * The cumulative integral `P(u) = int_{e^u}^{K} dk_x h(k_x)` is built on a uniform grid in `u = ln k_x` from
//!   `ln k_L` to `ln K` (`intervals` cells, Gauss-Legendre with `nodes_per_interval` nodes in each cell, summed
//!   from the top so that `P(ln K) = 0` exactly).
//! * Between grid points `P` is a cubic Hermite interpolant in `u` that uses the exact slopes `dP/du = -k h(k)`;
//!   its error is fourth order in the cell width.
//! * Gauss-Legendre in `ln k` (rather than adaptive quadrature) because the integrand is smooth and positive-
//!   definite in its scale, the cost is fixed and known (a few times 10^4 evaluations of `g`), and refinement is
//!   a plain doubling of node counts: [`TableSettings::refined`]. The unit tests check that doubling every count
//!   changes `p_f` and the forces by less than [`TABLE_TOLERANCE`].
//!
//! * `g` is evaluated directly (the closed forms cost a few dozen flops): the default table needs
//!   `48 x 7 x 80 = 26 880` evaluations and takes about 1.2 ms for the full `g_ex` (criterion median,
//!   `cargo bench --bench forces`), so a pre-tabulated `g` grid would add interpolation error and save nothing.
//!
//! # Behaviour
//! * `D <= r*`: no mode fits in the chord, `p_f = 0` (the integral's range would be empty or reversed).
//! * `D >= L`: clamped to `D = L` (a chord of a validated configuration is always shorter than `L`).

use crate::error::{Error, Result};
use crate::math::quadrature::GaussLegendre;
use crate::theory::{GeometryRule, Normalisation};
use rayon::prelude::*;
use std::f64::consts::PI;

/// Relative accuracy of the tabulated `p_f` and of the forces with the default [`TableSettings`], checked by
/// refinement in the tests (doubling every node count changes the results by less than this).
pub const TABLE_TOLERANCE: f64 = 1e-6;

/// Fewest Gauss-Legendre nodes on one smooth segment of an intruder's surface.
pub const MIN_SEGMENT_NODES: usize = 12;

/// An isotropic integrand `g(|k|)` of the pressure fluctuation (dimension: temperature, i.e. energy; section 5.2).
///
/// Implemented for any `Fn(f64) -> f64 + Sync` closure, for [`PowerLawIntegrand`] and for the driven-fluid
/// integrands of the theory.
pub trait RadialIntegrand: Sync {
    /// `g(k)` at wavenumber `k > 0` (1/r).
    fn value(&self, wavenumber: f64) -> f64;
}

impl<F: Fn(f64) -> f64 + Sync> RadialIntegrand for F {
    fn value(&self, wavenumber: f64) -> f64 {
        self(wavenumber)
    }
}

/// The level-0 integrand `G2 / k^2 + g_0` (docs/theory.md section 6.4; the constant `g_0` is the equilibrium
/// plateau when it is not subtracted, else 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLawIntegrand {
    /// `G2 = lim k^2 g` (temperature / length^2).
    pub amplitude: f64,
    /// The constant part `g_0` (temperature).
    pub plateau: f64,
}

impl RadialIntegrand for PowerLawIntegrand {
    fn value(&self, wavenumber: f64) -> f64 {
        self.amplitude / (wavenumber * wavenumber) + self.plateau
    }
}

/// Node counts of the tabulation. The defaults meet [`TABLE_TOLERANCE`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TableSettings {
    /// Cells of the grid in `ln k_x` between `ln k_L` and `ln K`.
    pub intervals: usize,
    /// Gauss-Legendre nodes in each cell.
    pub nodes_per_interval: usize,
    /// Gauss-Legendre nodes of the inner `k_y` integral (one panel in `ln k_y`).
    pub transverse_nodes: usize,
    /// Gauss-Legendre nodes in the angle `theta` (`s = c + h sin theta`) on the whole surface of an intruder when
    /// no breakpoint splits it; a segment covering a fraction `f` of the diameter gets the smallest of
    /// `surface_nodes / 4`, `/ 3`, `/ 2`, `/ 1` (at least [`MIN_SEGMENT_NODES`]) that is `>= f surface_nodes`.
    pub surface_nodes: usize,
}

impl Default for TableSettings {
    fn default() -> Self {
        TableSettings {
            intervals: 48,
            nodes_per_interval: 6,
            transverse_nodes: 80,
            surface_nodes: 48,
        }
    }
}

impl TableSettings {
    /// Every node count doubled (for convergence checks).
    pub fn refined(&self) -> Self {
        TableSettings {
            intervals: 2 * self.intervals,
            nodes_per_interval: 2 * self.nodes_per_interval,
            transverse_nodes: 2 * self.transverse_nodes,
            surface_nodes: 2 * self.surface_nodes,
        }
    }
}

/// `p_f(D)` tabulated for one integrand, cutoff and box side (docs/theory.md section 6.3). Build it with
/// [`PressureTable::from_integrand`] (or `PressureTable::new` from a driven fluid), then ask for forces with
/// [`PressureTable::forces`](crate::theory::casimir::PressureTable::forces).
#[derive(Debug, Clone, PartialEq)]
pub struct PressureTable {
    box_side: f64,
    cutoff_length: f64,
    normalisation: Normalisation,
    geometry: GeometryRule,
    prefactor: f64,
    settings: TableSettings,
    log_k_min: f64,
    log_k_max: f64,
    step: f64,
    /// `P(u_i)` without the prefactor (temperature / length^2).
    values: Vec<f64>,
    /// `dP/du` at `u_i`.
    slopes: Vec<f64>,
    /// Surface rules in `theta` on `[-pi/2, pi/2]`, `(sin theta, w cos theta)` per node, of increasing order
    /// (see the forces module): `surface_nodes / 4`, `/ 3`, `/ 2` and `/ 1`, at least [`MIN_SEGMENT_NODES`] each.
    pub(super) surface_rules: Vec<Vec<(f64, f64)>>,
    /// The same kind of rules for the covariant geometry rules, down to a few nodes for narrow angular pieces:
    /// orders `surface_nodes / 8, / 6, / 4, / 3, / 2, / 1` (at least 3 each).
    pub(super) covariant_rules: Vec<Vec<(f64, f64)>>,
}

impl PressureTable {
    /// Tabulate `p_f` for `integrand`, cutoff `r* = cutoff_length` and box side `L = box_side` (lengths in r), with
    /// the default geometry rule ([`PressureTable::with_geometry`] sets another).
    ///
    /// # Errors
    /// A non-positive or non-finite length, `r* >= L`, node counts of zero, or a non-finite integrand value.
    pub fn from_integrand(
        integrand: &dyn RadialIntegrand,
        cutoff_length: f64,
        box_side: f64,
        normalisation: Normalisation,
        settings: TableSettings,
    ) -> Result<Self> {
        if !(box_side.is_finite() && box_side > 0.0 && box_side <= MAX_BOX_SIDE) {
            return Err(Error::out_of_range(
                "box_side",
                box_side,
                format!("0 < box_side <= {MAX_BOX_SIDE:e} r (the pressure table's smallest k is 2 pi / L)"),
            ));
        }
        if !(cutoff_length.is_finite() && cutoff_length > 0.0 && cutoff_length < box_side) {
            return Err(Error::out_of_range(
                "cutoff_length",
                cutoff_length,
                format!("0 < r* < box_side = {box_side}"),
            ));
        }
        for (name, count) in [
            ("intervals", settings.intervals),
            ("nodes_per_interval", settings.nodes_per_interval),
            ("transverse_nodes", settings.transverse_nodes),
            ("surface_nodes", settings.surface_nodes),
        ] {
            if count == 0 {
                return Err(Error::out_of_range(name, 0.0, format!("{name} >= 1")));
            }
        }
        let k_max = 2.0 * PI / cutoff_length;
        let k_min = 2.0 * PI / box_side;
        let (log_k_min, log_k_max) = (k_min.ln(), k_max.ln());
        let step = (log_k_max - log_k_min) / settings.intervals as f64;
        let transverse = GaussLegendre::cached(settings.transverse_nodes)?;
        let cell_rule = GaussLegendre::cached(settings.nodes_per_interval)?;
        // Inner integral h(k_x) = int_{k_L}^{K} dk_y g(|k|), in u_y = ln k_y (section 6.6).
        let inner = |k_x: f64| -> f64 {
            transverse
                .scaled(log_k_min, log_k_max)
                .map(|(u, w)| {
                    let k_y = u.exp();
                    w * k_y * integrand.value(k_x.hypot(k_y))
                })
                .sum::<f64>()
        };
        let u_at = |i: usize| log_k_min + step * i as f64;
        // Per cell: int_{u_i}^{u_{i+1}} du k_x h(k_x); per node: dP/du = -k_x h(k_x). Parallel, ordered.
        let cells: Vec<f64> = (0..settings.intervals)
            .into_par_iter()
            .map(|i| {
                cell_rule.integrate(u_at(i), u_at(i + 1), |u| {
                    let k = u.exp();
                    k * inner(k)
                })
            })
            .collect();
        let slopes: Vec<f64> = (0..=settings.intervals)
            .into_par_iter()
            .map(|i| {
                let k = u_at(i).exp();
                -k * inner(k)
            })
            .collect();
        let mut values = vec![0.0; settings.intervals + 1];
        for i in (0..settings.intervals).rev() {
            values[i] = values[i + 1] + cells[i];
        }
        if let Some(bad) = values.iter().chain(&slopes).find(|v| !v.is_finite()) {
            return Err(Error::numerical(
                "pressure table p_f(D)",
                format!(
                    "the integrand g(k) gave a non-finite value ({bad}) in k = [{k_min}, {k_max}]"
                ),
            ));
        }
        let prefactor = match normalisation {
            Normalisation::Physical => 1.0 / (PI * PI),
            Normalisation::Literal => 1.0,
        };
        let n = settings.surface_nodes;
        let surface_rules = sine_rules(
            [n.div_ceil(4), n.div_ceil(3), n.div_ceil(2), n]
                .map(|order| order.max(MIN_SEGMENT_NODES.min(n))),
        )?;
        let covariant_rules = sine_rules([8, 6, 4, 3, 2, 1].map(|d| n.div_ceil(d).max(3)))?;
        Ok(PressureTable {
            surface_rules,
            covariant_rules,
            box_side,
            cutoff_length,
            normalisation,
            geometry: GeometryRule::default(),
            prefactor,
            settings,
            log_k_min,
            log_k_max,
            step,
            values,
            slopes,
        })
    }

    /// Box side `L` the table was built for (length).
    pub fn box_side(&self) -> f64 {
        self.box_side
    }
    /// Cutoff length `r*` (length).
    pub fn cutoff_length(&self) -> f64 {
        self.cutoff_length
    }
    /// Normalisation of Eq. (2).
    pub fn normalisation(&self) -> Normalisation {
        self.normalisation
    }
    /// Node counts.
    pub fn settings(&self) -> TableSettings {
        self.settings
    }
    /// The geometry rule by which [`PressureTable::forces`](crate::theory::casimir::PressureTable::forces) turns
    /// `p_f` into forces (docs/theory.md section 6.5).
    pub fn geometry(&self) -> GeometryRule {
        self.geometry
    }
    /// The same table with another geometry rule (the tabulated `p_f` does not depend on it).
    pub fn with_geometry(mut self, geometry: GeometryRule) -> Self {
        self.geometry = geometry;
        self
    }

    /// `p_f(D)` for a free chord of length `D` (2D pressure, T_0/r^2; docs/theory.md section 6.3): 0 for
    /// `D <= r*`, clamped at `D = L` above.
    pub fn pressure(&self, chord: f64) -> f64 {
        if chord <= self.cutoff_length {
            return 0.0;
        }
        let u = (2.0 * PI / chord)
            .ln()
            .clamp(self.log_k_min, self.log_k_max);
        let position = (u - self.log_k_min) / self.step;
        let last = self.values.len() - 2;
        let i = (position.floor() as usize).min(last);
        let t = position - i as f64;
        // Cubic Hermite basis on [u_i, u_{i+1}], slopes scaled by the cell width.
        let t2 = t * t;
        let t3 = t2 * t;
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        let p = h00 * self.values[i]
            + h10 * self.step * self.slopes[i]
            + h01 * self.values[i + 1]
            + h11 * self.step * self.slopes[i + 1];
        self.prefactor * p
    }
}

/// Largest box side the pressure table accepts (r): beyond it the smallest wavenumber `2 pi / L` of the integrals
/// leaves the range where the integrand is evaluated reliably (`L = 1e308` gave NaN).
pub const MAX_BOX_SIDE: f64 = 1e6;

/// Gauss-Legendre rules of the given orders on `theta` in `[-pi/2, pi/2]`, as `(sin theta, w cos theta)` per node:
/// the substitution `s = c + h sin theta` of a segment `[c - h, c + h]` (surface offsets or angles).
fn sine_rules<const N: usize>(orders: [usize; N]) -> Result<Vec<Vec<(f64, f64)>>> {
    orders
        .iter()
        .map(|&order| {
            Ok(GaussLegendre::cached(order)?
                .scaled(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2)
                .map(|(theta, w)| (theta.sin(), w * theta.cos()))
                .collect())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `h(k_x)` of `g = 1/k^2` in closed form: `[atan(K/k_x) - atan(k_L/k_x)] / k_x`.
    fn inverse_square_inner(k_x: f64, k_min: f64, k_max: f64) -> f64 {
        ((k_max / k_x).atan() - (k_min / k_x).atan()) / k_x
    }

    #[test]
    fn inverse_square_table_matches_an_independent_quadrature() {
        let g = PowerLawIntegrand {
            amplitude: 1.0,
            plateau: 0.0,
        };
        let table = PressureTable::from_integrand(
            &g,
            2.0,
            200.0,
            Normalisation::Literal,
            TableSettings::default(),
        )
        .unwrap();
        let (k_min, k_max) = (2.0 * PI / 200.0, PI);
        for chord in [2.5, 7.3, 10.0, 30.0, 99.0, 170.0, 199.0] {
            let reference = crate::math::quadrature::integrate_adaptive(
                |k| inverse_square_inner(k, k_min, k_max),
                2.0 * PI / chord,
                k_max,
                1e-12,
                "test",
            )
            .unwrap();
            let value = table.pressure(chord);
            assert!(
                (value / reference - 1.0).abs() < TABLE_TOLERANCE,
                "{chord}: {value} vs {reference}"
            );
        }
        assert_eq!(table.pressure(1.5), 0.0);
        assert_eq!(table.pressure(2.0), 0.0);
    }

    #[test]
    fn constant_integrand_is_a_rectangle_and_literal_is_pi_squared_physical() {
        let g = PowerLawIntegrand {
            amplitude: 0.0,
            plateau: 0.7,
        };
        let build =
            |n| PressureTable::from_integrand(&g, 2.0, 200.0, n, TableSettings::default()).unwrap();
        let (literal, physical) = (
            build(Normalisation::Literal),
            build(Normalisation::Physical),
        );
        let (k_min, k_max) = (2.0 * PI / 200.0, PI);
        for chord in [3.0, 40.0, 150.0] {
            let exact = 0.7 * (k_max - 2.0 * PI / chord) * (k_max - k_min);
            assert!((literal.pressure(chord) / exact - 1.0).abs() < TABLE_TOLERANCE);
            assert!((literal.pressure(chord) / physical.pressure(chord) - PI * PI).abs() < 1e-12);
        }
    }

    #[test]
    fn refinement_changes_less_than_the_tolerance() {
        // A rough stand-in for g_ex: 1/k^2 with a sign-changing bump.
        let g = |k: f64| {
            1.0 / (k * k) - 3.0 * (-(k - 0.3).powi(2) / 0.02).exp() + 0.05 * (4.0 * k).sin()
        };
        let coarse = PressureTable::from_integrand(
            &g,
            2.0,
            200.0,
            Normalisation::Physical,
            TableSettings::default(),
        )
        .unwrap();
        let fine = PressureTable::from_integrand(
            &g,
            2.0,
            200.0,
            Normalisation::Physical,
            TableSettings::default().refined(),
        )
        .unwrap();
        let scale = fine.pressure(199.0).abs();
        for chord in [2.2, 5.0, 12.0, 33.0, 80.0, 160.0, 199.0] {
            let (a, b) = (coarse.pressure(chord), fine.pressure(chord));
            assert!(
                (a - b).abs() < TABLE_TOLERANCE * scale,
                "{chord}: {a} vs {b}"
            );
        }
    }

    #[test]
    fn rejects_bad_lengths_and_non_finite_integrands() {
        let g = |k: f64| 1.0 / k;
        let s = TableSettings::default();
        assert!(PressureTable::from_integrand(&g, 2.0, -1.0, Normalisation::Physical, s).is_err());
        let e = PressureTable::from_integrand(&g, 300.0, 200.0, Normalisation::Physical, s)
            .unwrap_err()
            .to_string();
        assert!(e.contains("cutoff_length"), "{e}");
        let nan = |_: f64| f64::NAN;
        let e = PressureTable::from_integrand(&nan, 2.0, 200.0, Normalisation::Physical, s)
            .unwrap_err()
            .to_string();
        assert!(e.contains("non-finite"), "{e}");
    }
}
