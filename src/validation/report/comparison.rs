//! The pure comparisons of one point: the MD pair force against every theory variant with a verdict, the MD
//! structure factors against the theory in log bins.

use super::AGREEMENT_SIGMAS;
use crate::error::Result;
use crate::md::SeriesStatistics;
use crate::state_point::StatePoint;
use crate::theory::casimir::pair_force_at;
use crate::theory::maps::curves::{ModelVariant, MODEL_VARIANTS};
use crate::theory::{
    DrivenFluid, EquationOfStateModel, GeometryRule, ModelOptions, TransportModel,
};
use crate::validation::plan::ValidationPlan;
use crate::validation::run::PointOutcome;
use serde::Serialize;
use std::fmt::Write as _;

/// A theory variant compared with the MD: its label in reports, its key in CSV column names, its switches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variant {
    /// Label in tables and legends.
    pub label: &'static str,
    /// Key in CSV column names (`theory_<key>_ts`).
    pub key: &'static str,
    /// The model switches.
    pub options: ModelOptions,
}

/// The theory variants compared with the MD, each `base` (the plan's model switches) with one change; when the
/// plan's geometry rule is not SSW12's `axis`, the full model under `axis` comes last, so the paper's own
/// construction is always beside the MD.
pub fn variants(base: ModelOptions) -> Vec<Variant> {
    let mut list: Vec<Variant> = MODEL_VARIANTS
        .iter()
        .map(|&v| Variant {
            label: match v {
                ModelVariant::Full => "full (default)",
                ModelVariant::SmallK => "small-k",
                ModelVariant::KickTemperatureNoise => "full + kick-T noise",
            },
            key: v.key(),
            options: v.apply(base),
        })
        .collect();
    if base.geometry != GeometryRule::Axis {
        list.push(Variant {
            label: "full, axis rule (SSW12)",
            key: "axis",
            options: ModelOptions {
                geometry: GeometryRule::Axis,
                ..base
            },
        });
    }
    list
}

/// One theory value beside the MD.
#[derive(Debug, Clone, Serialize)]
pub struct TheoryValue {
    /// Variant name.
    pub variant: String,
    /// The variant's key in CSV column names.
    pub key: String,
    /// Theory at `T_0` (T_0/r).
    pub at_t0: f64,
    /// Theory at the measured `T_s` (T_0/r).
    pub at_ts: f64,
    /// `(MD - theory at T_s) / MD standard error`.
    pub z: f64,
}

/// Pair-force comparison at one packing fraction.
#[derive(Debug, Clone, Serialize)]
pub struct PairComparison {
    /// Packing fraction.
    pub phi: f64,
    /// MD estimator of F_AB (T_0/r).
    pub md: SeriesStatistics,
    /// Per-interval sigma of F_x on A (T_0/r), as SSW12 report it.
    pub sigma_x_a: f64,
    /// `T_s/T_0`.
    pub temperature_ratio: f64,
    /// MD collision frequency over Enskog at `T_s`.
    pub frequency_ratio: f64,
    /// Theory values.
    pub theory: Vec<TheoryValue>,
    /// Verdict against the default theory (and which variant agrees if it does not).
    pub verdict: String,
    /// Intervals and stop cause.
    pub intervals: usize,
    /// Why the run stopped.
    pub stop: String,
}

/// Structure-factor comparison at one packing fraction: normalised MD and theory values on the MD shells.
#[derive(Debug, Clone, Serialize)]
pub struct StructureComparison {
    /// Packing fraction.
    pub phi: f64,
    /// `T_s/T_0` used to normalise.
    pub temperature_ratio: f64,
    /// Wavenumbers of the shells (1/r).
    pub k: Vec<f64>,
    /// MD `[S_nn/n, S_nT/T, S_TT n/T^2, S_par/T, S_perp/T]`.
    pub md: Vec<[f64; 5]>,
    /// Theory, same layout.
    pub theory: Vec<[f64; 5]>,
    /// Largest `|MD - theory| / |theory|` over `k r < 1`, per quantity (for S_nT relative to the largest |S_nT|).
    pub max_relative_deviation: [f64; 5],
    /// The same over `k r < 0.3`, where hydrodynamics can hold (`k sigma < 0.6`).
    pub max_relative_deviation_hydrodynamic: [f64; 5],
    /// Standard errors of `md`, per bin (`None`: not measured, e.g. a run recorded before errors were).
    pub md_error: Vec<[Option<f64>; 5]>,
    /// Per theory variant of [`structure_variants`]: `chi^2` of each structure factor over the bins with
    /// `k r < 0.3` and measured errors.
    pub variants: Vec<StructureVariantFit>,
    /// The plan's reference pair from these structure factors ([`crate::validation::from_structure`]), beside the theory
    /// (filled by [`build_report`](crate::validation::report::build_report)).
    pub pair_force: Option<PairFromStructure>,
}

/// The reference-pair force from measured structure factors, beside the theory's and the MD's (T_0/r, at the
/// measured `T_s`).
#[derive(Debug, Clone, Serialize)]
pub struct PairFromStructure {
    /// From the MD `S_nn`, `S_nT` (the plan's model otherwise).
    pub from_md_structure: f64,
    /// Its standard error from the MD errors (`None`: the bins carry none).
    pub from_md_structure_error: Option<f64>,
    /// The plan's model with its own structure factors.
    pub theory: f64,
    /// The MD pair force of this run at the same phi, `(mean, standard error)`, if it has one.
    pub md: Option<(f64, f64)>,
}

/// One theory variant against the MD structure factors of a point.
#[derive(Debug, Clone, Serialize)]
pub struct StructureVariantFit {
    /// The variant's name ([`structure_variants`]).
    pub name: String,
    /// `chi^2` of `[S_nn/n, S_nT/T, S_TT n/T^2, S_par/T, S_perp/T]` over the bins with `k r < 0.3`.
    pub chi2: [f64; 5],
    /// The bins counted (the degrees of freedom of each `chi^2`).
    pub bins: usize,
    /// `chi^2` of `S_nT/T` over the bins with `0.3 <= k r < 1` ([`CROSSOVER_K`]), where the structure factors
    /// cross over to their large-k limit: local equilibrium `S_nT = 0`, or the plateau the density-gradient
    /// heat flux gives (docs/theory.md section 3.4).
    pub crossover_nt_chi2: f64,
    /// The bins counted in `crossover_nt_chi2`.
    pub crossover_bins: usize,
    /// The variant's `S_nT/T` at every bin of [`StructureComparison::k`] (for the crossover figure).
    pub s_nt: Vec<f64>,
}

/// The theory variants put against the MD structure factors: the default model and each switch that changes
/// the structure factors (docs/theory.md section 3 for the Sonine correction, the kick noise of the temperature
/// equation in section 4, the equation of state of section 2.1, the driven inelastic transport of section 3.4,
/// with and without its density-gradient heat flux mu).
pub fn structure_variants() -> Vec<(&'static str, ModelOptions)> {
    vec![
        ("default", ModelOptions::default()),
        (
            "kick-T noise",
            ModelOptions {
                kick_temperature_noise: true,
                ..ModelOptions::default()
            },
        ),
        (
            "Sonine",
            ModelOptions {
                sonine_correction: true,
                ..ModelOptions::default()
            },
        ),
        (
            "kick-T noise + Sonine",
            ModelOptions {
                kick_temperature_noise: true,
                sonine_correction: true,
                ..ModelOptions::default()
            },
        ),
        (
            "Luding EOS",
            ModelOptions {
                equation_of_state: EquationOfStateModel::Luding,
                ..ModelOptions::default()
            },
        ),
        (
            "kick-T noise + Luding EOS",
            ModelOptions {
                kick_temperature_noise: true,
                equation_of_state: EquationOfStateModel::Luding,
                ..ModelOptions::default()
            },
        ),
        (
            "driven transport",
            ModelOptions {
                transport: TransportModel::GarzoChamorroVegaReyes,
                ..ModelOptions::default()
            },
        ),
        (
            "kick-T noise + driven transport",
            ModelOptions {
                kick_temperature_noise: true,
                transport: TransportModel::GarzoChamorroVegaReyes,
                ..ModelOptions::default()
            },
        ),
        (
            "driven transport + mu",
            ModelOptions {
                transport: TransportModel::GarzoChamorroVegaReyes,
                density_heat_flux: true,
                ..ModelOptions::default()
            },
        ),
        (
            "kick-T noise + driven transport + mu",
            ModelOptions {
                kick_temperature_noise: true,
                transport: TransportModel::GarzoChamorroVegaReyes,
                density_heat_flux: true,
                ..ModelOptions::default()
            },
        ),
    ]
}

/// Width of the logarithmic bins in `ln k` over which MD shells are averaged.
pub const STRUCTURE_BIN_WIDTH: f64 = 0.1;
/// Upper end of the hydrodynamic range used for the second deviation measure (1/r).
pub const HYDRODYNAMIC_K: f64 = 0.3;
/// Upper end of the crossover range `HYDRODYNAMIC_K <= k r < CROSSOVER_K` of the large-k check (1/r).
pub const CROSSOVER_K: f64 = 1.0;

/// Names of the five normalised structure factors.
pub const STRUCTURE_NAMES: [&str; 5] = ["S_nn/n", "S_nT/T", "S_TT n/T^2", "S_par/T", "S_perp/T"];

fn theory_structure(fluid: &DrivenFluid, k: f64, temperature: f64) -> [f64; 5] {
    let s = fluid.structure_factors(k);
    let n = fluid.state_point().number_density();
    // The theory is evaluated at T_0 = 1; S_nn is T-independent and the others scale with T as their units say.
    let t0 = fluid.temperature();
    let scale = temperature / t0;
    [
        s.s_nn / n,
        s.s_nt * scale / temperature,
        s.s_tt * scale * scale * n / (temperature * temperature),
        s.s_par * scale / temperature,
        s.s_perp * scale / temperature,
    ]
}

/// Compare the MD structure factors of a point with the theory at its `(phi, alpha)` and measured `T_s`.
///
/// # Errors
/// An invalid state point.
pub fn compare_structure(point: &PointOutcome) -> Result<Option<StructureComparison>> {
    let Some(s) = &point.structure else {
        return Ok(None);
    };
    compare_structure_factors(point.phi, point.alpha, point.temperature_ratio.mean, s).map(Some)
}

/// Compare measured structure factors `s` (an MD run at `(phi, alpha)` with steady temperature ratio
/// `temperature_ratio` = `T_s/T_0`) with the theory, in log bins (see [`compare_structure`]).
///
/// # Errors
/// An invalid state point.
pub fn compare_structure_factors(
    phi: f64,
    alpha: f64,
    temperature_ratio: f64,
    s: &crate::md::StructureFactors,
) -> Result<StructureComparison> {
    let state = StatePoint::new(phi, alpha)?;
    let fluid = DrivenFluid::new(&state, &ModelOptions::default())?;
    let t = temperature_ratio;
    let n = state.number_density();
    // Average the shells in logarithmic bins of width 0.1 in ln k (single shells hold few wavevectors and are
    // noisy); the theory is evaluated at each bin's mean k.
    let mut bins: Vec<(f64, [f64; 5], usize)> = Vec::new();
    // Per bin: the summed squared errors of its shells (None once a shell has none).
    let mut bin_errors: Vec<[Option<f64>; 5]> = Vec::new();
    let mut current_bin = i64::MIN;
    // The normalisations of [S_nn, S_nT, S_TT, S_par, S_perp] (their errors scale alike).
    let scales = [1.0 / n, 1.0 / t, n / (t * t), 1.0 / t, 1.0 / t];
    for (i, &k) in s.k.iter().enumerate() {
        let b = (k.ln() / STRUCTURE_BIN_WIDTH).floor() as i64;
        let values = [
            s.density_density[i] / n,
            s.density_temperature[i] / t,
            s.temperature_temperature[i] * n / (t * t),
            s.longitudinal[i] / t,
            s.transverse[i] / t,
        ];
        if b != current_bin || bins.is_empty() {
            bins.push((0.0, [0.0; 5], 0));
            bin_errors.push([Some(0.0); 5]);
            current_bin = b;
        }
        if let Some(e) = bin_errors.last_mut() {
            for q in 0..5 {
                let shell = s.errors.get(i).and_then(|e| e[q]);
                e[q] = e[q]
                    .zip(shell)
                    .map(|(sum, x)| sum + (x * scales[q]).powi(2));
            }
        }
        // Invariant: `bins` is not empty (a bin is pushed above when it is).
        let last = bins.last_mut().expect("pushed");
        last.0 += k;
        for q in 0..5 {
            last.1[q] += values[q];
        }
        last.2 += 1;
    }
    let mut md = Vec::new();
    let mut theory = Vec::new();
    let mut ks = Vec::new();
    let mut md_error = Vec::new();
    for ((ksum, vsum, count), errors) in bins.into_iter().zip(bin_errors) {
        let c = count as f64;
        let k = ksum / c;
        ks.push(k);
        md.push(vsum.map(|v| v / c));
        md_error.push(errors.map(|e| e.map(|e| e.sqrt() / c)));
        theory.push(theory_structure(&fluid, k, t));
    }
    let mut variants = Vec::new();
    for (name, options) in structure_variants() {
        let variant = DrivenFluid::new(&state, &options)?;
        let mut chi2 = [0.0; 5];
        let mut counted = 0;
        let mut crossover_nt_chi2 = 0.0;
        let mut crossover_bins = 0;
        let values: Vec<[f64; 5]> = ks
            .iter()
            .map(|&k| theory_structure(&variant, k, t))
            .collect();
        for (((&k, m), e), th) in ks.iter().zip(&md).zip(&md_error).zip(&values) {
            if k >= CROSSOVER_K || e.iter().any(|e| !e.is_some_and(|e| e > 0.0)) {
                continue;
            }
            if k >= HYDRODYNAMIC_K {
                crossover_bins += 1;
                crossover_nt_chi2 += ((m[1] - th[1]) / e[1].unwrap_or(f64::NAN)).powi(2);
                continue;
            }
            counted += 1;
            for q in 0..5 {
                let error = e[q].unwrap_or(f64::NAN);
                chi2[q] += ((m[q] - th[q]) / error).powi(2);
            }
        }
        variants.push(StructureVariantFit {
            name: name.to_string(),
            chi2,
            bins: counted,
            crossover_nt_chi2,
            crossover_bins,
            s_nt: values.iter().map(|v| v[1]).collect(),
        });
    }
    let deviation = |k_max: f64| {
        let mut max_rel = [0.0f64; 5];
        let snt_scale = theory
            .iter()
            .map(|v| v[1].abs())
            .fold(0.0, f64::max)
            .max(1e-300);
        for ((k, m), th) in ks.iter().zip(&md).zip(&theory) {
            if *k >= k_max {
                continue;
            }
            for q in 0..5 {
                let denominator = if q == 1 {
                    snt_scale
                } else {
                    th[q].abs().max(1e-300)
                };
                max_rel[q] = max_rel[q].max((m[q] - th[q]).abs() / denominator);
            }
        }
        max_rel
    };
    let max_rel = deviation(1.0);
    let hydrodynamic = deviation(HYDRODYNAMIC_K);
    Ok(StructureComparison {
        phi,
        temperature_ratio: t,
        k: ks,
        md,
        theory,
        max_relative_deviation: max_rel,
        max_relative_deviation_hydrodynamic: hydrodynamic,
        md_error,
        variants,
        pair_force: None,
    })
}

fn verdict(md: &SeriesStatistics, theory: &[TheoryValue]) -> String {
    let significance = if md.standard_error > 0.0 {
        md.mean.abs() / md.standard_error
    } else {
        0.0
    };
    let default = &theory[0];
    let mut text = if default.z.abs() <= AGREEMENT_SIGMAS {
        format!(
            "agrees with the default theory within {AGREEMENT_SIGMAS} sigma (z = {:+.2})",
            default.z
        )
    } else {
        let agreeing: Vec<&str> = theory
            .iter()
            .skip(1)
            .filter(|t| t.z.abs() <= AGREEMENT_SIGMAS)
            .map(|t| t.variant.as_str())
            .collect();
        let others = if agreeing.is_empty() {
            "no variant agrees".to_string()
        } else {
            format!(
                "{} agrees within {AGREEMENT_SIGMAS} sigma",
                agreeing.join(", ")
            )
        };
        format!(
            "differs from the default theory by {:+.2} sigma; {others}",
            default.z
        )
    };
    let _ = write!(
        text,
        "; MD sign {} at {:.1} sigma",
        if significance >= 3.0 {
            "resolved"
        } else {
            "not resolved"
        },
        significance
    );
    text
}

/// Compare the MD pair force of a point with every theory variant.
///
/// # Errors
/// An invalid state point or geometry.
pub fn compare_pair(plan: &ValidationPlan, point: &PointOutcome) -> Result<Option<PairComparison>> {
    let Some(md) = point.pair_force else {
        return Ok(None);
    };
    let configuration = plan.pair()?;
    let t = point.temperature_ratio.mean;
    let mut theory = Vec::new();
    for v in variants(plan.model_options()) {
        let at_t0 = pair_force_at(&configuration, point.phi, point.alpha, &v.options)?;
        let at_ts = at_t0 * t;
        let z = if md.standard_error > 0.0 {
            (md.mean - at_ts) / md.standard_error
        } else {
            f64::NAN
        };
        theory.push(TheoryValue {
            variant: v.label.to_string(),
            key: v.key.to_string(),
            at_t0,
            at_ts,
            z,
        });
    }
    let omega_ts = point.enskog_collision_frequency * t.sqrt();
    Ok(Some(PairComparison {
        phi: point.phi,
        md,
        sigma_x_a: point.forces[0].force_x.sigma,
        temperature_ratio: t,
        frequency_ratio: point.collision_frequency.mean / omega_ts,
        verdict: verdict(&md, &theory),
        theory,
        intervals: point.intervals,
        stop: point.stop.to_string(),
    }))
}
