//! The structure-factor estimators checked where the answer is exact: elastic hard disks (alpha = 1, no
//! driving, no intruders) in equilibrium at temperature `T`. There, at every `k != 0` (docs/md-engine.md,
//! "Elastic check"):
//!
//! * `S_TT n/T^2 = 1` (the kinetic energy of a disk in 2D is exponentially distributed: variance `T^2`);
//! * `S_par/T = S_perp/T = 1` (equipartition, velocities uncorrelated between disks);
//!
//!   both up to the `1/N` terms of a run at fixed energy and zero momentum, which the check includes: the
//!   energy of one disk then has variance `T^2 (1 - 2/N)`, and two disks are anticorrelated by `-1/(N-1)` of
//!   the variance, which adds `(1 - s)/(N - 1)` with `s = S_nn/n` (taken as `1/f'`), so `S_TT n/T^2 =
//!   (1 - 2/N)(1 + (1 - s)/(N - 1))` and `S_par/T = S_perp/T = 1 + (1 - s)/(N - 1)` (0.2 % at N = 764);
//! * `S_nT = 0` (velocities independent of positions);
//! * `S_nn/n -> 1/f'(n)` as `k -> 0` (the compressibility of the equation of state, docs/theory.md section 2),
//!   here from a weighted fit `S_nn/n = a + b k^2` over `k r < k_max`.
//!
//! The first four test the estimator and its errors; the last also tests the equation of state the theory uses.

use crate::error::Result;
use crate::geometry::Configuration;
use crate::md::{MdSettings, Results, Simulation};
use crate::state_point::StatePoint;
use crate::theory::equation_of_state::EquationOfState;
use std::fmt::Write as _;

/// An elastic run: packing fraction, box side (in `r`), intervals of `tau` collisions per disk, samples per
/// interval, largest mode index, seed.
#[derive(Debug, Clone, PartialEq)]
pub struct ElasticSettings {
    /// Packing fraction `phi`.
    pub packing_fraction: f64,
    /// Box side `L` (units of `r`).
    pub box_side: f64,
    /// Measurement intervals.
    pub intervals: usize,
    /// Interval length in collisions per disk.
    pub tau: f64,
    /// Structure-factor samples per interval.
    pub samples: usize,
    /// Largest mode index `M` (`|m_x|, |m_y| <= M`).
    pub max_mode: usize,
    /// Random seed.
    pub seed: u64,
    /// The largest `k r` compared (the hydrodynamic range of the driven comparison, 0.3).
    pub k_max: f64,
}

impl ElasticSettings {
    /// A short check at `phi` in a box of side `box_side` with `intervals` intervals of 20 collisions per disk
    /// and 4 samples each, every mode with `k r < 0.3`, seed 1.
    pub fn new(packing_fraction: f64, box_side: f64, intervals: usize) -> Self {
        let max_mode = (0.3 * box_side / std::f64::consts::TAU).floor().max(1.0) as usize;
        ElasticSettings {
            packing_fraction,
            box_side,
            intervals,
            tau: 20.0,
            samples: 4,
            max_mode,
            seed: 1,
            k_max: 0.3,
        }
    }
}

/// One quantity of the check.
#[derive(Debug, Clone, PartialEq)]
pub struct ElasticRow {
    /// The quantity (`S_TT n/T^2`, `S_par/T`, `S_perp/T`, `S_nT/T`, `S_nn/n (k -> 0)`).
    pub quantity: &'static str,
    /// The exact value (with the `1/N` terms of the module docs).
    pub expected: f64,
    /// The MD value: the error-weighted mean over the shells, or the fitted `k -> 0` intercept.
    pub measured: f64,
    /// Its standard error.
    pub error: f64,
    /// `chi^2` of the shells against the exact value (the fit's residual for `S_nn`).
    pub chi2: f64,
    /// Degrees of freedom of `chi2`.
    pub dof: usize,
    /// Whether the MD agrees: `chi2` below `dof + 4 sqrt(2 dof)` and the mean within 3 errors.
    pub passes: bool,
}

/// The outcome of an elastic check.
#[derive(Debug, Clone)]
pub struct ElasticCheck {
    /// The settings it ran with.
    pub settings: ElasticSettings,
    /// What the run measured.
    pub results: Results,
    /// One row per quantity.
    pub rows: Vec<ElasticRow>,
}

impl ElasticCheck {
    /// Whether every row passes.
    pub fn passes(&self) -> bool {
        self.rows.iter().all(|r| r.passes)
    }

    /// The rows as a Markdown table with the run's size.
    pub fn markdown(&self) -> String {
        let s = &self.settings;
        let mut out = format!(
            "Elastic hard disks, phi = {}, L = {} r, N = {}, {} intervals of {} collisions per disk, {} samples, \
             seed {}; shells with k r < {}\n\n| quantity | exact | MD | chi^2 / dof | verdict |\n|---|---|---|---|---|\n",
            s.packing_fraction,
            s.box_side,
            self.results.disks,
            s.intervals,
            s.tau,
            self.results.structure.samples,
            s.seed,
            s.k_max
        );
        for r in &self.rows {
            let _ = writeln!(
                out,
                "| {} | {:.4} | {:.4} +- {:.4} | {:.1} / {} | {} |",
                r.quantity,
                r.expected,
                r.measured,
                r.error,
                r.chi2,
                r.dof,
                if r.passes { "agrees" } else { "DISAGREES" }
            );
        }
        out
    }
}

/// Run the elastic check.
///
/// # Errors
/// Invalid settings (a packing fraction past close packing, a box too small for one disk, ...).
pub fn run_elastic(settings: &ElasticSettings) -> Result<ElasticCheck> {
    let point = StatePoint::new(settings.packing_fraction, 1.0)?.with_temperature(1.0)?;
    let configuration = Configuration::new(settings.box_side, Vec::new(), point.disk_radius())?;
    let md = MdSettings {
        intervals: settings.intervals,
        tau: settings.tau,
        warmup: 50.0,
        samples: settings.samples,
        max_mode: settings.max_mode,
        seed: settings.seed,
        ..MdSettings::default()
    };
    md.validate()?;
    let mut sim = Simulation::new(&point, &configuration, &md, settings.seed)?;
    sim.warm_up();
    sim.run_intervals(settings.intervals, |_| {});
    let results = sim.results();
    let rows = compare(&results, settings.k_max, point.disk_radius());
    Ok(ElasticCheck {
        settings: settings.clone(),
        results,
        rows,
    })
}

/// The rows of the check from a run's results (shells with `k r < k_max` and finite errors).
pub fn compare(results: &Results, k_max: f64, disk_radius: f64) -> Vec<ElasticRow> {
    let s = &results.structure;
    let n = results.disks as f64 / (results.box_side * results.box_side);
    let t = results.temperature_ratio.mean * results.mean_field_temperature;
    let eos = EquationOfState::new(results.packing_fraction, disk_radius);
    // (k, value, error) of one quantity over the shells in range.
    let shells = |c: usize, scale: f64| -> Vec<(f64, f64, f64)> {
        let values = [
            &s.density_density,
            &s.density_temperature,
            &s.temperature_temperature,
            &s.longitudinal,
            &s.transverse,
        ][c];
        (0..s.k.len())
            .filter(|&i| s.k[i] * disk_radius < k_max)
            .filter_map(|i| {
                let e = s.errors.get(i).and_then(|e| e[c])?;
                (e > 0.0).then_some((s.k[i] * disk_radius, values[i] * scale, e * scale))
            })
            .collect()
    };
    let disks = results.disks as f64;
    let pairs = (1.0 - 1.0 / eos.first_derivative) / (disks - 1.0);
    let mut rows = Vec::new();
    for (quantity, c, scale, expected) in [
        (
            "S_TT n/T^2",
            2,
            n / (t * t),
            (1.0 - 2.0 / disks) * (1.0 + pairs),
        ),
        ("S_par/T", 3, 1.0 / t, 1.0 + pairs),
        ("S_perp/T", 4, 1.0 / t, 1.0 + pairs),
        ("S_nT/T", 1, 1.0 / t, 0.0),
    ] {
        rows.push(constant_row(quantity, &shells(c, scale), expected));
    }
    rows.push(intercept_row(
        &shells(0, 1.0 / n),
        1.0 / eos.first_derivative,
    ));
    rows
}

/// Compare shells with a constant: the error-weighted mean and the `chi^2` of the shells about `expected`.
fn constant_row(quantity: &'static str, shells: &[(f64, f64, f64)], expected: f64) -> ElasticRow {
    let weight: f64 = shells.iter().map(|s| 1.0 / (s.2 * s.2)).sum();
    let measured = shells.iter().map(|s| s.1 / (s.2 * s.2)).sum::<f64>() / weight;
    let error = weight.sqrt().recip();
    let chi2: f64 = shells
        .iter()
        .map(|s| ((s.1 - expected) / s.2).powi(2))
        .sum();
    let dof = shells.len();
    ElasticRow {
        quantity,
        expected,
        measured,
        error,
        chi2,
        dof,
        passes: verdict(chi2, dof) && (measured - expected).abs() <= 3.0 * error,
    }
}

/// Fit `S_nn/n = a + b (k r)^2` (weighted least squares) and compare the intercept `a` with `1/f'`.
fn intercept_row(shells: &[(f64, f64, f64)], expected: f64) -> ElasticRow {
    // Normal equations for (a, b) with x = (k r)^2.
    let (mut s0, mut s1, mut s2, mut sy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(k, y, e) in shells {
        let (w, x) = (1.0 / (e * e), k * k);
        s0 += w;
        s1 += w * x;
        s2 += w * x * x;
        sy += w * y;
        sxy += w * x * y;
    }
    let det = s0 * s2 - s1 * s1;
    let (a, b, var_a) = if shells.len() >= 3 && det > 0.0 {
        (
            (s2 * sy - s1 * sxy) / det,
            (s0 * sxy - s1 * sy) / det,
            s2 / det,
        )
    } else {
        (f64::NAN, f64::NAN, f64::NAN)
    };
    let chi2: f64 = shells
        .iter()
        .map(|&(k, y, e)| ((y - a - b * k * k) / e).powi(2))
        .sum();
    let dof = shells.len().saturating_sub(2);
    let error = var_a.sqrt();
    ElasticRow {
        quantity: "S_nn/n (k -> 0)",
        expected,
        measured: a,
        error,
        chi2,
        dof,
        passes: verdict(chi2, dof) && (a - expected).abs() <= 3.0 * error,
    }
}

/// `chi^2` within 4 standard deviations of its expectation (`dof + 4 sqrt(2 dof)`), with at least one degree of
/// freedom.
fn verdict(chi2: f64, dof: usize) -> bool {
    dof >= 1 && chi2.is_finite() && chi2 <= dof as f64 + 4.0 * (2.0 * dof as f64).sqrt()
}
