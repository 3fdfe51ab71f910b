//! Forces from measured structure factors: the mode-coupling integrand `g(k) = f' S_nT + (1/2) T f'' S_nn`
//! (docs/theory.md section 5.2) with the MD's `S_nn` and `S_nT` in place of the theory's, through the same pressure
//! table, geometry rule and cutoff. Set beside the MD force and the theory, it splits the force error in two: the
//! hydrodynamic error (theory S against MD S) and the mode-coupling / geometry error (forces from MD S against MD
//! forces).
//!
//! The construction (docs/md-engine.md, "Forces from measured structure factors"):
//! * the MD values are the log-binned `S_nn/n` and `S_nT/T` of a [`StructureComparison`], interpolated linearly in
//!   `ln k` between bin centres and held at the first bin below it;
//! * they are used for `k r <= 0.25`, the theory's closed forms for `k r >= 0.35`, blended linearly between (the
//!   hydrodynamic range of the comparison is `k r < 0.3`; beyond it the hard-disk `S(k)` rises towards its first
//!   peak, which the local-equilibrium plateau `g_eq` of the theory does not know);
//! * the vertex `f'`, `(1/2) T f''` and the plateau `g_eq` are the theory's, at its temperature `T_0`, so the
//!   force is in `T_0/r` at `T_0` and is scaled by the measured `T_s/T_0` like every theory value;
//! * its error: the force recomputed for 32 draws of the binned values within their standard errors (Gaussian,
//!   independent bins, a fixed seed), the standard deviation of those forces.

use super::report::StructureComparison;
use crate::error::Result;
use crate::geometry::Configuration;
use crate::state_point::StatePoint;
use crate::theory::casimir::{
    pair_force, ModelIntegrand, PressureTable, RadialIntegrand, TableSettings,
};
use crate::theory::{DrivenFluid, ModelOptions};
use rand::rngs::Xoshiro256PlusPlus;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// Below this `k r` only the MD structure factors enter.
pub const MD_UP_TO: f64 = 0.25;
/// Above this `k r` only the theory's enter.
pub const THEORY_FROM: f64 = 0.35;
/// Draws of the binned values for the error.
pub const ERROR_DRAWS: usize = 32;

/// `g(k)` from binned MD `S_nn/n`, `S_nT/T` below [`THEORY_FROM`], the theory's above.
struct MeasuredIntegrand<'a> {
    fluid: &'a DrivenFluid,
    /// `ln k` of the bins (ascending) and the bins' `[S_nn/n, S_nT/T]`.
    log_k: Vec<f64>,
    values: Vec<[f64; 2]>,
    /// `f'`, `(1/2) T_0 f''`, `n`, `T_0`, and the plateau subtracted (`g_eq` or 0).
    vertex: [f64; 4],
    plateau: f64,
}

impl MeasuredIntegrand<'_> {
    fn measured(&self, k: f64) -> f64 {
        let x = k.ln();
        let i = self.log_k.partition_point(|&l| l <= x);
        let [s_nn, s_nt] = if i == 0 {
            self.values[0]
        } else if i == self.log_k.len() {
            self.values[i - 1]
        } else {
            let w = (x - self.log_k[i - 1]) / (self.log_k[i] - self.log_k[i - 1]);
            let (a, b) = (self.values[i - 1], self.values[i]);
            [a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1])]
        };
        let [f1, half_t_f2, n, t0] = self.vertex;
        f1 * s_nt * t0 + half_t_f2 * s_nn * n - self.plateau
    }
}

impl RadialIntegrand for MeasuredIntegrand<'_> {
    fn value(&self, k: f64) -> f64 {
        let r = self.fluid.state_point().disk_radius();
        // The theory's own integrand, as its pressure table uses it (model level, plateau subtracted or not).
        let theory = || ModelIntegrand::new(self.fluid).value(k);
        let kr = k * r;
        if kr >= THEORY_FROM {
            theory()
        } else if kr <= MD_UP_TO {
            self.measured(k)
        } else {
            let w = (THEORY_FROM - kr) / (THEORY_FROM - MD_UP_TO);
            w * self.measured(k) + (1.0 - w) * theory()
        }
    }
}

/// The structure factors an `md` run measured (`folder/summary.json`), binned and normalised as `validate` bins
/// them ([`super::report::compare_structure_factors`]), with the run's `phi`, `alpha` and `T_s/T_0`.
///
/// # Errors
/// A folder without a readable `summary.json`, or a run that sampled no structure factors.
pub fn structure_of_run(folder: &std::path::Path) -> Result<(StructureComparison, f64)> {
    #[derive(serde::Deserialize)]
    struct Summary {
        results: crate::md::Results,
    }
    let path = folder.join("summary.json");
    if !path.is_file() {
        return Err(crate::error::Error::invalid(
            "--structure",
            format!(
                "{} is not a finished md run: it has no summary.json (an md run writes it when its last interval \
                 is done; an interrupted run finishes with `md --resume`)",
                folder.display()
            ),
        ));
    }
    let summary: Summary = crate::io::checkpoint::load_json(&path)?;
    let r = summary.results;
    if r.structure.k.is_empty() || r.structure.samples == 0 {
        return Err(crate::error::Error::invalid(
            "structure",
            format!(
                "{}: the run sampled no structure factors (its `samples` was 0)",
                path.display()
            ),
        ));
    }
    let comparison = super::report::compare_structure_factors(
        r.packing_fraction,
        r.restitution,
        r.temperature_ratio.mean,
        &r.structure,
    )?;
    Ok((comparison, r.restitution))
}

/// The pair force (T_0/r, at `T_0`) on `configuration` from the MD structure factors of `structure` (a point at
/// `alpha = restitution`) under `options`, and its standard error from [`ERROR_DRAWS`] draws within the MD
/// errors (`None` where the MD bins carry no errors).
///
/// # Errors
/// An invalid state point, a structure comparison without bins, or a failing pressure table.
pub fn pair_force_from_structure(
    structure: &StructureComparison,
    configuration: &Configuration,
    restitution: f64,
    options: &ModelOptions,
) -> Result<(f64, Option<f64>)> {
    let (value, draws) = with_draws(structure, restitution, options, configuration, &|table| {
        pair_force(table, configuration)
    })?;
    Ok((value, draws.map(|d| spread(&d))))
}

/// Forces from measured structure factors, with their errors from the draws.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredForces {
    /// `(F_x, F_y)` on every intruder (T_0/r, at `T_0`).
    pub forces: Vec<[f64; 2]>,
    /// Their standard errors (`None`: the MD bins carry no errors).
    pub errors: Option<Vec<[f64; 2]>>,
    /// For two intruders, SSW12's pair force `F_AB` and its standard error.
    pub pair: Option<(f64, Option<f64>)>,
}

/// The force `(F_x, F_y)` (T_0/r, at `T_0`) on every intruder of `configuration` from the MD structure factors
/// of `structure`, and for a pair `F_AB`, with standard errors from [`ERROR_DRAWS`] draws (`None` without MD
/// errors); each pressure table serves the forces and the pair force alike.
///
/// # Errors
/// As [`pair_force_from_structure`].
pub fn forces_from_structure(
    structure: &StructureComparison,
    configuration: &Configuration,
    restitution: f64,
    options: &ModelOptions,
) -> Result<MeasuredForces> {
    let two = configuration.intruders().len() == 2;
    let measure = |table: &PressureTable| -> Result<(Vec<[f64; 2]>, Option<f64>)> {
        let forces = table
            .forces(configuration)?
            .iter()
            .map(|f| f.force)
            .collect();
        let pair = if two {
            Some(pair_force(table, configuration)?)
        } else {
            None
        };
        Ok((forces, pair))
    };
    let ((forces, pair), draws) =
        with_draws(structure, restitution, options, configuration, &measure)?;
    let errors = draws.as_ref().map(|draws| {
        (0..forces.len())
            .map(|i| {
                std::array::from_fn(|c| {
                    spread(&draws.iter().map(|d| d.0[i][c]).collect::<Vec<f64>>())
                })
            })
            .collect()
    });
    let pair = pair.map(|p| {
        let error = draws
            .as_ref()
            .map(|draws| spread(&draws.iter().filter_map(|d| d.1).collect::<Vec<f64>>()));
        (p, error)
    });
    Ok(MeasuredForces {
        forces,
        errors,
        pair,
    })
}

/// The standard deviation of `values`.
fn spread(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    (values.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// `measure(table)` for the pressure table of the central MD values, and for each of [`ERROR_DRAWS`] draws
/// within the MD errors (`None` without errors).
fn with_draws<T>(
    structure: &StructureComparison,
    restitution: f64,
    options: &ModelOptions,
    configuration: &Configuration,
    measure: &dyn Fn(&PressureTable) -> Result<T>,
) -> Result<(T, Option<Vec<T>>)> {
    let point = StatePoint::new(structure.phi, restitution)?;
    let fluid = DrivenFluid::new(&point, options)?;
    if structure.k.is_empty() {
        return Err(crate::error::Error::invalid(
            "structure",
            "the structure comparison has no bins",
        ));
    }
    let eos = fluid.equation_of_state();
    let t0 = fluid.temperature();
    let vertex = [
        eos.first_derivative,
        0.5 * t0 * eos.second_derivative,
        eos.number_density,
        t0,
    ];
    let plateau = if options.subtract_equilibrium {
        fluid.equilibrium_plateau()
    } else {
        0.0
    };
    let log_k: Vec<f64> = structure.k.iter().map(|k| k.ln()).collect();
    let evaluate = |values: Vec<[f64; 2]>| -> Result<T> {
        let integrand = MeasuredIntegrand {
            fluid: &fluid,
            log_k: log_k.clone(),
            values,
            vertex,
            plateau,
        };
        let table = PressureTable::from_integrand(
            &integrand,
            fluid.cutoff_length(),
            configuration.box_side(),
            options.normalisation,
            TableSettings::default(),
        )?
        .with_geometry(options.geometry);
        measure(&table)
    };
    let central: Vec<[f64; 2]> = structure.md.iter().map(|m| [m[0], m[1]]).collect();
    let value = evaluate(central.clone())?;
    let errors: Option<Vec<[f64; 2]>> = structure
        .md_error
        .iter()
        .map(|e| Some([e[0]?, e[1]?]))
        .collect();
    let Some(errors) = errors.filter(|e| e.len() == central.len()) else {
        return Ok((value, None));
    };
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(20_121_980);
    let mut draws = Vec::with_capacity(ERROR_DRAWS);
    for _ in 0..ERROR_DRAWS {
        let values = central
            .iter()
            .zip(&errors)
            .map(|(c, e)| {
                let (a, b): (f64, f64) = (
                    StandardNormal.sample(&mut rng),
                    StandardNormal.sample(&mut rng),
                );
                [c[0] + e[0] * a, c[1] + e[1] * b]
            })
            .collect();
        draws.push(evaluate(values)?);
    }
    Ok((value, Some(draws)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::theory::casimir::pair_force_at;

    /// The theory's own structure factors, binned as the MD's are, give back the theory's force.
    #[test]
    fn the_theory_structure_factors_give_back_the_theory_force() {
        let options = ModelOptions::default();
        let configuration = Configuration::reference_pair(200.0, 10.0, 30.0).unwrap();
        for phi in [0.24, 0.66] {
            let point = StatePoint::new(phi, 0.8).unwrap();
            let fluid = DrivenFluid::new(&point, &options).unwrap();
            let n = point.number_density();
            let t = fluid.temperature();
            let k: Vec<f64> = (0..36)
                .map(|i| std::f64::consts::TAU / 200.0 * (0.1 * i as f64).exp())
                .collect();
            let md: Vec<[f64; 5]> = k
                .iter()
                .map(|&k| {
                    let s = fluid.structure_factors(k);
                    [s.s_nn / n, s.s_nt / t, 0.0, 0.0, 0.0]
                })
                .collect();
            let structure = StructureComparison {
                phi,
                temperature_ratio: 1.0,
                k: k.clone(),
                theory: md.clone(),
                md_error: vec![[Some(0.0); 5]; k.len()],
                md,
                max_relative_deviation: [0.0; 5],
                max_relative_deviation_hydrodynamic: [0.0; 5],
                variants: Vec::new(),
                pair_force: None,
            };
            let (from_md, error) =
                pair_force_from_structure(&structure, &configuration, 0.8, &options).unwrap();
            let theory = pair_force_at(&configuration, phi, 0.8, &options).unwrap();
            assert!(
                (from_md / theory - 1.0).abs() < 0.01,
                "phi {phi}: {from_md} vs {theory}"
            );
            // Zero errors give a zero spread.
            assert!(error.is_some_and(|e| e.abs() < 1e-12), "{error:?}");
        }
    }
}
