//! The theory side of a validation and the report: comparisons per point with verdicts, CSV tables, figures and
//! a Markdown report with them embedded.

use super::plan::{PointKind, ReferencePair, ValidationPlan};
use super::run::{PointOutcome, ValidationOutcome};
use crate::error::{Error, Result};
use crate::md::{KickSchedule, SeriesStatistics};
use crate::plot::lines::{render, LegendPosition, Panel, Scale, Series};
use crate::state_point::StatePoint;
use crate::theory::casimir::{nonadditivity, pair_force_at, PressureTable};
use crate::theory::{DrivenFluid, GeometryRule, ModelOptions};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// SSW12's simulated per-interval sigma of F_x at phi = 0.66 (T_0/r).
pub const SSW12_SIGMA: f64 = 0.244;
/// SSW12's simulated mean force at phi = 0.66 (T_0/r).
pub const SSW12_MEAN: f64 = -0.023;
/// SSW12's simulated phi_c.
pub const SSW12_PHI_C: f64 = 0.57;
/// Agreement threshold in standard errors.
pub const AGREEMENT_SIGMAS: f64 = 2.0;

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
    let variant = |label, key, options| Variant {
        label,
        key,
        options,
    };
    let mut list = vec![
        variant("full (default)", "full", base),
        variant(
            "small-k",
            "small_k",
            ModelOptions {
                k_dependence: crate::theory::KDependence::SmallK,
                ..base
            },
        ),
        variant(
            "full + kick-T noise",
            "kick_t",
            ModelOptions {
                kick_temperature_noise: true,
                ..base
            },
        ),
    ];
    if base.geometry != GeometryRule::Axis {
        list.push(variant(
            "full, axis rule (SSW12)",
            "axis",
            ModelOptions {
                geometry: GeometryRule::Axis,
                ..base
            },
        ));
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
    /// Per theory variant of [`STRUCTURE_VARIANTS`]: `chi^2` of each structure factor over the bins with
    /// `k r < 0.3` and measured errors.
    pub variants: Vec<StructureVariantFit>,
    /// The plan's reference pair from these structure factors ([`super::from_structure`]), beside the theory
    /// (filled by [`build_report`]).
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
    /// The variant's name ([`STRUCTURE_VARIANTS`]).
    pub name: String,
    /// `chi^2` of `[S_nn/n, S_nT/T, S_TT n/T^2, S_par/T, S_perp/T]` over the bins with `k r < 0.3`.
    pub chi2: [f64; 5],
    /// The bins counted (the degrees of freedom of each `chi^2`).
    pub bins: usize,
}

/// The theory variants put against the MD structure factors: the default model and each switch that changes
/// the structure factors (docs/theory.md section 3 for the Sonine correction, the kick noise of the temperature
/// equation in section 4).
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
    ]
}

/// Names of [`structure_variants`], in order.
pub const STRUCTURE_VARIANTS: [&str; 4] =
    ["default", "kick-T noise", "Sonine", "kick-T noise + Sonine"];

/// Width of the logarithmic bins in `ln k` over which MD shells are averaged.
pub const STRUCTURE_BIN_WIDTH: f64 = 0.1;
/// Upper end of the hydrodynamic range used for the second deviation measure (1/r).
pub const HYDRODYNAMIC_K: f64 = 0.3;

/// Names of the five normalised structure factors.
pub const STRUCTURE_NAMES: [&str; 5] = ["S_nn/n", "S_nT/T", "S_TT n/T^2", "S_par/T", "S_perp/T"];

/// A triple configuration against its pairs.
#[derive(Debug, Clone, Serialize)]
pub struct TripleComparison {
    /// `triple-y` or `triple-x`.
    pub label: String,
    /// Packing fraction.
    pub phi: f64,
    /// MD force on A in the triple (x, y) with standard errors.
    pub md_full: [SeriesStatistics; 2],
    /// MD reference: vector sum of pair forces built from the MD pair run (x, y) and its standard error.
    pub md_pair_sum: [(f64, f64); 2],
    /// Theory force on A in the triple.
    pub theory_full: [f64; 2],
    /// Theory vector sum of the pair forces.
    pub theory_pair_sum: [f64; 2],
    /// Where the MD pair forces came from: `this run` or a `pair_references` folder, with the point and its
    /// intervals.
    pub pair_source: String,
    /// Plain-language reading.
    pub reading: String,
    /// Every intruder of the triple against the sum of its pair forces.
    pub intruders: Vec<IntruderAdditivity>,
    /// The MD pair runs those sums use, one per centre distance.
    pub pair_forces: Vec<PairForceUsed>,
    /// Under the `axis` geometry rule: pairs of intruders that no line along x or y cuts both of (their
    /// projections on both axes are apart), so that the rule (docs/theory.md section 6.5) gives them no force on
    /// each other. Empty under the rotation-covariant rules.
    pub theory_blind_pairs: Vec<[String; 2]>,
    /// The geometry rule of the theory's forces.
    pub geometry: GeometryRule,
}

/// The force on one intruder of a triple against the vector sum of its pair forces `F(d_ij) e_ij` (`e_ij` the
/// unit vector from partner `j` to the intruder, so a repulsion `F > 0` pushes it away).
#[derive(Debug, Clone, Serialize)]
pub struct IntruderAdditivity {
    /// Intruder name.
    pub name: String,
    /// MD force on it in the triple (x, y; T_0/r).
    pub md: [SeriesStatistics; 2],
    /// Vector sum of the MD pair forces, `(value, standard error)` per component; the error of a pair run that
    /// enters twice (two partners at one distance) counts linearly, and a partner whose separation has each
    /// component 0 or `L/2` adds nothing (its pair force vanishes by symmetry). `None` if a partner distance has
    /// no run.
    pub md_pair_sum: Option<[(f64, f64); 2]>,
    /// Partner distances without an MD pair run (r).
    pub missing_distances: Vec<f64>,
    /// Default theory at `T_s`: the force in the triple (T_0/r).
    pub theory_full: [f64; 2],
    /// Default theory at `T_s`: the vector sum of its pair forces (T_0/r).
    pub theory_pair_sum: [f64; 2],
}

impl IntruderAdditivity {
    /// MD force in the triple minus the MD pair sum, `(value, standard error)` per component.
    pub fn difference(&self) -> Option<[(f64, f64); 2]> {
        self.md_pair_sum.map(|sum| {
            [0, 1].map(|a| {
                (
                    self.md[a].mean - sum[a].0,
                    self.md[a].standard_error.hypot(sum[a].1),
                )
            })
        })
    }
}

/// An MD pair force used for a triple's pair sums.
#[derive(Debug, Clone, Serialize)]
pub struct PairForceUsed {
    /// Centre distance (r).
    pub distance: f64,
    /// `F(d)` with its standard error (T_0/r, positive: repulsion).
    pub force: (f64, f64),
    /// `this run` or the reference folder, with the point and its intervals.
    pub source: String,
}

/// Everything the report states.
#[derive(Debug, Clone, Serialize)]
pub struct ValidationReport {
    /// Pair comparisons by phi.
    pub pairs: Vec<PairComparison>,
    /// Structure comparisons.
    pub structure: Vec<StructureComparison>,
    /// Triple comparisons.
    pub triples: Vec<TripleComparison>,
    /// MD phi_c estimate (linear interpolation of the MD means between the points where they change sign).
    pub md_phi_c: Option<f64>,
    /// The theory phi_c of the default model for the plan geometry.
    pub theory_phi_c: Option<f64>,
}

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
        for ((&k, m), e) in ks.iter().zip(&md).zip(&md_error) {
            if k >= HYDRODYNAMIC_K || e.iter().any(|e| !e.is_some_and(|e| e > 0.0)) {
                continue;
            }
            let th = theory_structure(&variant, k, t);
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

/// The Markdown table of a triple's intruders against the sums of their pair forces.
fn write_intruder_table(s: &mut String, t: &TripleComparison) {
    let vector = |v: [(f64, f64); 2]| {
        format!(
            "({:+.4} +- {:.4}, {:+.4} +- {:.4})",
            v[0].0, v[0].1, v[1].0, v[1].1
        )
    };
    let _ = writeln!(
        s,
        "\n{} at phi = {}: the force on every intruder against the vector sum of its MD pair forces (T_0/r; theory: \
         default model, `{}` geometry rule, at T_s)\n",
        t.label,
        t.phi,
        t.geometry.name()
    );
    let _ = writeln!(
        s,
        "| intruder | MD in the triple | sum of MD pair forces | difference (sigma) | theory: triple | theory: pair \
         sum |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for r in &t.intruders {
        let md = vector(r.md.map(|m| (m.mean, m.standard_error)));
        let (sum, difference) = match (r.md_pair_sum, r.difference()) {
            (Some(sum), Some(d)) => (
                vector(sum),
                format!(
                    "{} ({:.1}, {:.1})",
                    vector(d),
                    d[0].0.abs() / d[0].1,
                    d[1].0.abs() / d[1].1
                ),
            ),
            _ => {
                let missing: Vec<String> = r
                    .missing_distances
                    .iter()
                    .map(|d| format!("{d:.2}"))
                    .collect();
                (
                    format!("no pair run at distance {}", missing.join(", ")),
                    "-".to_string(),
                )
            }
        };
        let _ = writeln!(
            s,
            "| {} | {md} | {sum} | {difference} | ({:+.5}, {:+.5}) | ({:+.5}, {:+.5}) |",
            r.name, r.theory_full[0], r.theory_full[1], r.theory_pair_sum[0], r.theory_pair_sum[1]
        );
    }
    if !t.pair_forces.is_empty() {
        let used: Vec<String> = t
            .pair_forces
            .iter()
            .map(|u| {
                format!(
                    "F({:.2}) = {:+.4} +- {:.4} from {}",
                    u.distance, u.force.0, u.force.1, u.source
                )
            })
            .collect();
        let _ = writeln!(s, "\nMD pair forces used: {}.", used.join("; "));
    }
    if !t.theory_blind_pairs.is_empty() {
        let pairs: Vec<String> = t
            .theory_blind_pairs
            .iter()
            .map(|[a, b]| format!("{a}-{b}"))
            .collect();
        let _ = writeln!(
            s,
            "\nIn the theory the intruders of {} do not act on each other: its chord rule (docs/theory.md section \
             6.5) follows chords along x and y only, and no such line cuts both intruders of these pairs. The MD \
             pair sums use the pair force at their distance, whatever the direction.",
            pairs.join(", ")
        );
    }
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

/// An MD pair force with where it came from.
type SourcedPair<'a> = (&'a PointOutcome, String);

/// The MD pair force `(mean, standard error)` of a sourced pair (NaN if it has none), and the source's words.
fn sourced_force(pair: &Option<SourcedPair<'_>>, what: &str) -> ((f64, f64), String) {
    match pair {
        Some((p, source)) => (
            p.pair_force
                .map_or((f64::NAN, f64::NAN), |s| (s.mean, s.standard_error)),
            format!("{what} from {}", describe_source(p, source)),
        ),
        None => ((f64::NAN, f64::NAN), format!("{what}: none at this phi")),
    }
}

/// Where a pair force comes from: `source` (`this run` or a folder) with the point's label and intervals.
fn describe_source(point: &PointOutcome, source: &str) -> String {
    format!("{source} ({}, {} intervals)", point.label, point.intervals)
}

/// Pairs of intruders that no line along x or y cuts both of (their minimum-image projections on both axes are
/// at least the sum of the radii apart), so that the theory's chord rule gives them no force on each other.
fn theory_blind_pairs(configuration: &crate::geometry::Configuration) -> Vec<[String; 2]> {
    let list = configuration.intruders();
    let l = configuration.box_side();
    let mut blind = Vec::new();
    for (i, a) in list.iter().enumerate() {
        for b in &list[i + 1..] {
            let reach = a.radius + b.radius;
            let apart = |k: usize| {
                crate::geometry::minimum_image(a.center[k] - b.center[k], l).abs() >= reach
            };
            if apart(0) && apart(1) {
                blind.push([a.name.clone(), b.name.clone()]);
            }
        }
    }
    blind
}

/// Whether two centre distances name the same pair (equal up to rounding: a distance computed from a triple's
/// centres against a plan's `distance` key).
fn same_distance(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// Every intruder of `configuration` against the vector sum of its MD pair forces from `pair_at` (the pair run at
/// a centre distance, if any), with the default theory `theory[i]` of intruder `i` scaled to `T_s`
/// (`temperature_ratio`). Also returns the pair runs used, one per distance.
fn intruder_additivity<'a>(
    configuration: &crate::geometry::Configuration,
    triple: &PointOutcome,
    theory: &[crate::theory::casimir::Nonadditivity],
    temperature_ratio: f64,
    pair_at: &dyn Fn(f64) -> Option<SourcedPair<'a>>,
) -> (Vec<IntruderAdditivity>, Vec<PairForceUsed>) {
    let intruders = configuration.intruders();
    let l = configuration.box_side();
    let mut used: Vec<(&'a PointOutcome, PairForceUsed)> = Vec::new();
    let mut symmetric: Vec<f64> = Vec::new();
    let mut rows = Vec::with_capacity(intruders.len());
    for (i, target) in intruders.iter().enumerate() {
        // Per pair run: its force and the sum of the unit vectors it enters with.
        let mut terms: Vec<(&'a PointOutcome, (f64, f64), [f64; 2])> = Vec::new();
        let mut missing_distances = Vec::new();
        for (j, partner) in intruders.iter().enumerate() {
            if j == i {
                continue;
            }
            let dx = crate::geometry::minimum_image(target.center[0] - partner.center[0], l);
            let dy = crate::geometry::minimum_image(target.center[1] - partner.center[1], l);
            let d = dx.hypot(dy);
            let e = [dx / d, dy / d];
            // Each component of the separation 0 or L/2: mirroring the box through the intruder maps the partner
            // onto one of its own images, so the pair force vanishes by symmetry (the x triple's B-C at L/2).
            let on_mirror = |c: f64| c.abs() <= 1e-9 * l || (c.abs() - 0.5 * l).abs() <= 1e-9 * l;
            if on_mirror(dx) && on_mirror(dy) {
                if !symmetric.iter().any(|&q| same_distance(q, d)) {
                    symmetric.push(d);
                }
                continue;
            }
            let found = pair_at(d).and_then(|(p, source)| p.pair_force.map(|f| (p, f, source)));
            let Some((p, f, source)) = found else {
                missing_distances.push(d);
                continue;
            };
            if !used.iter().any(|(q, _)| std::ptr::eq(*q, p)) {
                used.push((
                    p,
                    PairForceUsed {
                        distance: d,
                        force: (f.mean, f.standard_error),
                        source: describe_source(p, &source),
                    },
                ));
            }
            match terms.iter_mut().find(|(q, _, _)| std::ptr::eq(*q, p)) {
                Some(term) => {
                    term.2[0] += e[0];
                    term.2[1] += e[1];
                }
                None => terms.push((p, (f.mean, f.standard_error), e)),
            }
        }
        let md_pair_sum = missing_distances.is_empty().then(|| {
            [0, 1].map(|a| {
                let value: f64 = terms.iter().map(|(_, f, c)| f.0 * c[a]).sum();
                let variance: f64 = terms.iter().map(|(_, f, c)| (f.1 * c[a]).powi(2)).sum();
                (value, variance.sqrt())
            })
        });
        let t = temperature_ratio;
        rows.push(IntruderAdditivity {
            name: target.name.clone(),
            md: [triple.forces[i].force_x, triple.forces[i].force_y],
            md_pair_sum,
            missing_distances,
            theory_full: [theory[i].full[0] * t, theory[i].full[1] * t],
            theory_pair_sum: [theory[i].pair_sum[0] * t, theory[i].pair_sum[1] * t],
        });
    }
    let mut pair_forces: Vec<PairForceUsed> = used.into_iter().map(|(_, u)| u).collect();
    pair_forces.extend(symmetric.into_iter().map(|distance| PairForceUsed {
        distance,
        force: (0.0, 0.0),
        source: "symmetry (each component of the separation 0 or half the box side)".to_string(),
    }));
    pair_forces.sort_by(|a, b| a.distance.total_cmp(&b.distance));
    (rows, pair_forces)
}

/// Compare a triple with its pairs, found by `pair_at` (the MD pair run at a centre distance, if any): the force
/// on A with the A-B pair and the pair of A with the third intruder (D of the y triple, C of the x triple) at its
/// distance, and every intruder with the vector sum of its pair forces.
fn compare_triple<'a>(
    plan: &ValidationPlan,
    triple: &PointOutcome,
    pair_at: &dyn Fn(f64) -> Option<SourcedPair<'a>>,
) -> Result<TripleComparison> {
    let configuration = match triple.kind {
        PointKind::TripleY | PointKind::TripleX => {
            plan.points()?.into_iter().find(|p| p.label == triple.label)
        }
        PointKind::Pair | PointKind::Bulk => None,
    }
    .ok_or_else(|| Error::invalid("plan", format!("no triple named {}", triple.label)))?
    .configuration;
    let state = StatePoint::new(triple.phi, triple.alpha)?;
    let fluid = DrivenFluid::new(&state, &plan.model_options())?;
    let table = PressureTable::new(&fluid, configuration.box_side())?;
    let theories = (0..configuration.intruders().len())
        .map(|i| nonadditivity(&table, &configuration, i))
        .collect::<Result<Vec<_>>>()?;
    let theory = &theories[0];
    let t = triple.temperature_ratio.mean;
    let y_triple = triple.kind == PointKind::TripleY;
    let ab = pair_at(plan.distance);
    let third = pair_at(plan.triple_distances[if y_triple { 0 } else { 1 }]);
    let (intruders, pair_forces) =
        intruder_additivity(&configuration, triple, &theories, t, pair_at);
    let ((f, se), ab_source) = sourced_force(&ab, "F_AB");
    let ((g, sg), third_source) = sourced_force(&third, if y_triple { "F_AD" } else { "F_AC" });
    // One source named once when the third pair is the A-B point itself (D at the A-B distance).
    let same_point = matches!((&ab, &third), (Some(a), Some(b)) if std::ptr::eq(a.0, b.0));
    let pair_source = if same_point || (third.is_none() && !y_triple) {
        ab_source
    } else {
        format!("{ab_source}; {third_source}")
    };
    // MD pair sum on A: the AB pair gives (-F_AB, 0); the AD pair (D above A) (0, -F_AD); the AC pair (C on the
    // far side of A) (+F_AC, 0) when a run at C's distance is at hand, else the x triple is compared with F_AB
    // alone, as SSW12 do.
    let (md_pair_sum, reading) = if y_triple {
        let full = [triple.forces[0].force_x, triple.forces[0].force_y];
        let dx = full[0].mean - -f;
        let dy = full[1].mean - -g;
        let sx = full[0].standard_error.hypot(se);
        let sy = full[1].standard_error.hypot(sg);
        (
            [(-f, se), (-g, sg)],
            format!(
                "F_A,BD - (F_AB + F_AD): x {:+.4} +- {:.4}, y {:+.4} +- {:.4} T_0/r ({:.1} and {:.1} sigma); theory \
                 difference at T_s ({:+.5}, {:+.5})",
                dx,
                sx,
                dy,
                sy,
                dx.abs() / sx,
                dy.abs() / sy,
                (theory.full[0] - theory.pair_sum[0]) * t,
                (theory.full[1] - theory.pair_sum[1]) * t
            ),
        )
    } else {
        let full_x = triple.forces[0].force_x;
        // Paper convention along AB: F_A,BC = -f_x(A).
        let (a, sa) = (-full_x.mean, full_x.standard_error);
        // The ratio x / y with its first-order error (independent runs).
        let ratio =
            |x: f64, sx: f64, y: f64, sy: f64| (x / y, (x / y).abs() * (sx / x).hypot(sy / y));
        let (r, sr) = ratio(a, sa, f, se);
        let (theory_a, theory_ab) = (-theory.full[0] * t, -theory.pairs[0].force[0] * t);
        let theory_sum = -theory.pair_sum[0] * t;
        let mut reading = format!(
            "F_A,BC = {a:+.4} +- {sa:.4} against F_AB = {f:+.4} +- {se:.4} T_0/r: difference {:+.4} ({:.1} sigma), \
             ratio F_A,BC / F_AB = {r:.2} +- {sr:.2}; theory at T_s F_A,BC = {theory_a:+.5} against F_AB = \
             {theory_ab:+.5} (ratio {:.2}) and F_AB - F_AC = {theory_sum:+.5} (ratio {:.2})",
            a - f,
            (a - f).abs() / sa.hypot(se),
            theory_a / theory_ab,
            theory_a / theory_sum
        );
        let md_sum_x = if third.is_some() {
            let (sum, s_sum) = (f - g, se.hypot(sg));
            let (q, sq) = ratio(a, sa, sum, s_sum);
            let _ = write!(
                reading,
                "; MD additive sum F_AB - F_AC = {sum:+.4} +- {s_sum:.4} (F_AC = {g:+.4} +- {sg:.4}): F_A,BC - \
                 (F_AB - F_AC) = {:+.4} +- {:.4} ({:.1} sigma), ratio {q:.2} +- {sq:.2}",
                a - sum,
                sa.hypot(s_sum),
                (a - sum).abs() / sa.hypot(s_sum)
            );
            (-sum, s_sum)
        } else {
            (-f, se)
        };
        ([md_sum_x, (0.0, 0.0)], reading)
    };
    Ok(TripleComparison {
        label: triple.label.clone(),
        phi: triple.phi,
        md_full: [triple.forces[0].force_x, triple.forces[0].force_y],
        md_pair_sum,
        theory_full: [theory.full[0] * t, theory.full[1] * t],
        theory_pair_sum: [theory.pair_sum[0] * t, theory.pair_sum[1] * t],
        pair_source,
        reading,
        intruders,
        pair_forces,
        geometry: plan.geometry,
        theory_blind_pairs: if plan.geometry == GeometryRule::Axis {
            theory_blind_pairs(&configuration)
        } else {
            Vec::new()
        },
    })
}

/// Build the comparisons of a finished (or partial) validation. A triple is compared with the pair point of
/// this run at its phi, else with one of `reference_pairs` (the plan's `pair_references` folders,
/// [`ValidationPlan::reference_pairs`]), and with the pair of A and the third intruder at its distance (D of the
/// y triple, C of the x triple) where one is there.
///
/// # Errors
/// An invalid state point or geometry in the plan.
pub fn build_report(
    plan: &ValidationPlan,
    outcome: &ValidationOutcome,
    reference_pairs: &[ReferencePair],
) -> Result<ValidationReport> {
    let mut pairs = Vec::new();
    let mut structure = Vec::new();
    let mut triples = Vec::new();
    for p in &outcome.points {
        if let Some(c) = compare_pair(plan, p)? {
            pairs.push(c);
        }
        if let Some(s) = compare_structure(p)? {
            structure.push(s);
        }
    }
    // The reference pair from each measured S(k), beside the theory and this run's MD pair at that phi.
    let configuration = plan.pair()?;
    for s in &mut structure {
        let options = plan.model_options();
        let (at_t0, error) = super::from_structure::pair_force_from_structure(
            s,
            &configuration,
            plan.alpha,
            &options,
        )?;
        let theory = pair_force_at(&configuration, s.phi, plan.alpha, &options)?;
        let t = s.temperature_ratio;
        s.pair_force = Some(PairFromStructure {
            from_md_structure: at_t0 * t,
            from_md_structure_error: error.map(|e| e * t),
            theory: theory * t,
            md: pairs
                .iter()
                .find(|p: &&PairComparison| (p.phi - s.phi).abs() < 1e-12)
                .map(|p| (p.md.mean, p.md.standard_error)),
        });
    }
    for p in outcome
        .points
        .iter()
        .filter(|p| matches!(p.kind, PointKind::TripleX | PointKind::TripleY))
    {
        // The pair of this packing fraction at `distance`: this run's own (at the plan's distance), else a
        // reference folder's.
        let same_phi =
            |q: &PointOutcome| q.kind == PointKind::Pair && (q.phi - p.phi).abs() < 1e-12;
        let find = |distance: f64| -> Option<SourcedPair<'_>> {
            let own = if same_distance(distance, plan.distance) {
                outcome.points.iter().find(|q| same_phi(q))
            } else {
                None
            };
            own.map(|q| (q, "this run".to_string())).or_else(|| {
                reference_pairs
                    .iter()
                    .find(|r| same_distance(r.distance, distance) && same_phi(&r.outcome))
                    .map(|r| (&r.outcome, r.folder.clone()))
            })
        };
        triples.push(compare_triple(plan, p, &find)?);
    }
    pairs.sort_by(|a, b| a.phi.total_cmp(&b.phi));
    let md_phi_c = pairs.windows(2).find_map(|w| {
        let (a, b) = (&w[0], &w[1]);
        ((a.md.mean > 0.0) != (b.md.mean > 0.0))
            .then(|| a.phi + (b.phi - a.phi) * a.md.mean / (a.md.mean - b.md.mean))
    });
    let theory_phi_c = crate::theory::casimir::sign_change_packing_fraction(
        &plan.pair()?,
        plan.alpha,
        &plan.model_options(),
        0.3,
        0.68,
        1e-5,
    )
    .ok();
    Ok(ValidationReport {
        pairs,
        structure,
        triples,
        md_phi_c,
        theory_phi_c,
    })
}

fn force_figure(plan: &ValidationPlan, report: &ValidationReport, path: &Path) -> Result<()> {
    let configuration = plan.pair()?;
    let phis: Vec<f64> = (0..=58).map(|i| 0.10 + 0.01 * i as f64).collect();
    let curves: Vec<(String, Vec<(f64, f64)>)> = variants(plan.model_options())
        .into_iter()
        .map(|v| {
            let curve = phis
                .iter()
                .filter_map(|&phi| {
                    pair_force_at(&configuration, phi, plan.alpha, &v.options)
                        .ok()
                        .map(|f| (phi, f))
                })
                .collect();
            (format!("theory: {}", v.label), curve)
        })
        .collect();
    // MD in units of T_s/r (the theory curves are at T = 1), with 2-sigma bars.
    let points: Vec<(f64, f64)> = report
        .pairs
        .iter()
        .map(|p| (p.phi, p.md.mean / p.temperature_ratio))
        .collect();
    let errors: Vec<f64> = report
        .pairs
        .iter()
        .map(|p| 2.0 * p.md.standard_error / p.temperature_ratio)
        .collect();
    let theory_limit = curves
        .iter()
        .flat_map(|(_, c)| c.iter().map(|p| p.1.abs()))
        .fold(0.0, f64::max)
        .max(1e-6);
    let panel = |title: String, zoom: bool| {
        let mut panel = Panel::new(
            title,
            "packing fraction phi",
            "F_AB (T_s/r)   (> 0 repulsion)",
        )
        .with_legend(LegendPosition::LowerLeft);
        for (i, (name, curve)) in curves.iter().enumerate() {
            let series = Series::new(name.clone(), curve.clone(), i);
            panel = panel.with_series(if i == 0 { series } else { series.dashed() });
        }
        panel = panel
            .with_series(Series::new("", vec![(0.10, 0.0), (0.68, 0.0)], 6).dashed())
            .with_series(Series::measured(
                "MD mean +- 2 sigma",
                points.clone(),
                errors.clone(),
                crate::plot::colour::MEASURED[0],
            ));
        if zoom {
            panel = panel.with_y_range(-1.6 * theory_limit, 1.6 * theory_limit);
        }
        panel
    };
    let geometry = format!(
        "L = {}, R = {}, D_AB = {}, alpha = {}",
        plan.box_side, plan.radius, plan.distance, plan.alpha
    );
    render(
        path,
        &[
            panel(format!("pair force: {geometry}"), false),
            panel("zoom on the theory range".into(), true),
        ],
        (1600, 680),
    )
}

fn structure_figure(report: &ValidationReport, path: &Path) -> Result<()> {
    let panels = structure_panels(&report.structure);
    if panels.is_empty() {
        return Ok(());
    }
    let width = 80 + 720 * panels.len() as u32;
    render(path, &panels, (width, 640))
}

/// The panels of `structure.png`: per structure point, each normalised factor as a theory line and MD markers
/// (with error bars where the run measured them).
pub fn structure_panels(structure: &[StructureComparison]) -> Vec<Panel> {
    let mut panels = Vec::new();
    for s in structure {
        let mut panel = Panel::new(
            if s.md_error.iter().flatten().any(Option::is_some) {
                format!("phi = {}: MD (+- 1 sigma) against theory (lines)", s.phi)
            } else {
                format!(
                    "phi = {}: MD (dots; recorded without errors) against theory (lines)",
                    s.phi
                )
            },
            "k r",
            "normalised structure factor",
        )
        .with_scales(Scale::Log, Scale::Log)
        .with_legend(LegendPosition::UpperRight);
        for (q, name) in STRUCTURE_NAMES.iter().enumerate() {
            let sign = if q == 1 { -1.0 } else { 1.0 };
            let label = if q == 1 {
                "-S_nT/T".to_string()
            } else {
                (*name).to_string()
            };
            let dense: Vec<(f64, f64)> =
                s.k.iter()
                    .zip(&s.theory)
                    .map(|(&k, t)| (k, sign * t[q]))
                    .collect();
            let md: Vec<(f64, f64)> =
                s.k.iter()
                    .zip(&s.md)
                    .map(|(&k, m)| (k, sign * m[q]))
                    .collect();
            let errors: Vec<Option<f64>> = (0..md.len())
                .map(|i| s.md_error.get(i).and_then(|e| e[q]))
                .collect();
            let md_series = if errors.iter().all(Option::is_some) && !errors.is_empty() {
                Series::measured(
                    format!("{label} MD"),
                    md.clone(),
                    errors.iter().map(|e| e.unwrap_or(0.0)).collect(),
                    q,
                )
            } else {
                Series::new(format!("{label} MD"), md, q).markers()
            };
            panel = panel
                .with_series(Series::new(format!("{label} theory"), dense, q))
                .with_series(md_series);
        }
        panels.push(panel);
    }
    panels
}

fn write_csv(
    path: &Path,
    header: &[String],
    columns: &[&str],
    rows: Vec<Vec<String>>,
) -> Result<()> {
    crate::io::csv_out::write_text_table(Some(path), header, columns, &rows)
}

/// Provenance recorded in every file.
#[derive(Debug, Clone, Serialize)]
pub struct Provenance {
    /// The command line.
    pub command: String,
    /// The commit of the binary that wrote the report (for a run, the one that ran it; for `--rebuild`, the
    /// rebuilding one; the run's own is in `command`).
    pub commit: String,
    /// UTC date and time.
    pub date: String,
}

/// Write `report.md`, `forces.csv`, `structure-phi*.csv`, `triples.csv`, `triple-intruders.csv`, `report.json`
/// and the figures into `dir`. Returns the files written.
///
/// # Errors
/// Unwritable files or failing figures.
pub fn write_report(
    dir: &Path,
    plan: &ValidationPlan,
    outcome: &ValidationOutcome,
    report: &ValidationReport,
    provenance: &Provenance,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut files = Vec::new();
    let header = vec![
        format!("validate ({:?} mode); recorded command: {}", outcome.mode, provenance.command),
        format!(
            "report written by grancasimir built at commit {}  date: {}",
            provenance.commit, provenance.date
        ),
        "forces in T_0/r (theory at_ts = theory at T_0 times T_s/T_0); F_AB > 0 is repulsion; errors are 1 standard error (block averaging)".to_string(),
    ];
    // Forces.
    let path = dir.join("forces.csv");
    let mut columns = vec![
        "phi",
        "intervals",
        "t_s_over_t_0",
        "frequency_over_enskog",
        "md_f_ab",
        "md_stderr",
        "md_sigma_x_a",
    ];
    let names: Vec<&str> = variants(plan.model_options())
        .iter()
        .map(|v| v.key)
        .collect();
    let theory_columns: Vec<String> = names
        .iter()
        .flat_map(|n| {
            [
                format!("theory_{n}_t0"),
                format!("theory_{n}_ts"),
                format!("z_{n}"),
            ]
        })
        .collect();
    columns.extend(theory_columns.iter().map(String::as_str));
    let rows = report
        .pairs
        .iter()
        .map(|p| {
            let mut r = vec![
                p.phi.to_string(),
                p.intervals.to_string(),
                p.temperature_ratio.to_string(),
                p.frequency_ratio.to_string(),
                p.md.mean.to_string(),
                p.md.standard_error.to_string(),
                p.sigma_x_a.to_string(),
            ];
            for t in &p.theory {
                r.extend([t.at_t0.to_string(), t.at_ts.to_string(), t.z.to_string()]);
            }
            r
        })
        .collect();
    write_csv(&path, &header, &columns, rows)?;
    files.push(path);
    for s in &report.structure {
        let path = dir.join(format!("structure-phi{}.csv", s.phi));
        let columns = [
            "k",
            "md_s_nn_over_n",
            "md_s_nt_over_t",
            "md_s_tt_n_over_t2",
            "md_s_par_over_t",
            "md_s_perp_over_t",
            "theory_s_nn_over_n",
            "theory_s_nt_over_t",
            "theory_s_tt_n_over_t2",
            "theory_s_par_over_t",
            "theory_s_perp_over_t",
            "md_s_nn_over_n_error",
            "md_s_nt_over_t_error",
            "md_s_tt_n_over_t2_error",
            "md_s_par_over_t_error",
            "md_s_perp_over_t_error",
        ];
        let rows =
            s.k.iter()
                .zip(s.md.iter().zip(&s.theory))
                .enumerate()
                .map(|(i, (k, (m, t)))| {
                    let mut r = vec![k.to_string()];
                    r.extend(m.iter().map(|v| v.to_string()));
                    r.extend(t.iter().map(|v| v.to_string()));
                    let errors = s.md_error.get(i).copied().unwrap_or([None; 5]);
                    r.extend(
                        errors
                            .iter()
                            .map(|e| e.map_or("NaN".to_string(), |e| e.to_string())),
                    );
                    r
                })
                .collect();
        let mut h = header.clone();
        h.push(format!(
            "T_s/T_0 = {} (normalisation uses T_s); theory is the default model",
            s.temperature_ratio
        ));
        write_csv(&path, &h, &columns, rows)?;
        files.push(path);
    }
    if !report.triples.is_empty() {
        let path = dir.join("triples.csv");
        let columns = [
            "label",
            "phi",
            "md_f_a_x",
            "md_f_a_x_stderr",
            "md_f_a_y",
            "md_f_a_y_stderr",
            "md_pair_sum_x",
            "md_pair_sum_x_stderr",
            "md_pair_sum_y",
            "md_pair_sum_y_stderr",
            "theory_f_a_x_ts",
            "theory_f_a_y_ts",
            "theory_pair_sum_x_ts",
            "theory_pair_sum_y_ts",
            "pair_source",
        ];
        let rows = report
            .triples
            .iter()
            .map(|t| {
                let mut r = vec![t.label.clone(), t.phi.to_string()];
                for m in &t.md_full {
                    r.extend([m.mean.to_string(), m.standard_error.to_string()]);
                }
                for (v, e) in t.md_pair_sum {
                    r.extend([v.to_string(), e.to_string()]);
                }
                r.extend(t.theory_full.iter().map(|v| v.to_string()));
                r.extend(t.theory_pair_sum.iter().map(|v| v.to_string()));
                // The source names a folder and a count; keep it one CSV field.
                r.push(t.pair_source.replace(',', ";"));
                r
            })
            .collect();
        let mut h = header.clone();
        h.push(
            "force on intruder A in the triple (x, y) and the vector sum of the MD pair forces on A (for the x triple \
             the A-B pair plus the A-C pair if a run at C's distance is given, else the A-B pair alone, as SSW12 \
             compare); theory at T_s, default model"
                .to_string(),
        );
        write_csv(&path, &h, &columns, rows)?;
        files.push(path);
        let path = dir.join("triple-intruders.csv");
        let columns = [
            "label",
            "phi",
            "intruder",
            "md_f_x",
            "md_f_x_stderr",
            "md_f_y",
            "md_f_y_stderr",
            "md_pair_sum_x",
            "md_pair_sum_x_stderr",
            "md_pair_sum_y",
            "md_pair_sum_y_stderr",
            "theory_f_x_ts",
            "theory_f_y_ts",
            "theory_pair_sum_x_ts",
            "theory_pair_sum_y_ts",
        ];
        let rows = report
            .triples
            .iter()
            .flat_map(|t| {
                t.intruders.iter().map(|r| {
                    let mut row = vec![t.label.clone(), t.phi.to_string(), r.name.clone()];
                    for m in &r.md {
                        row.extend([m.mean.to_string(), m.standard_error.to_string()]);
                    }
                    let sum = r.md_pair_sum.unwrap_or([(f64::NAN, f64::NAN); 2]);
                    for (v, e) in sum {
                        row.extend([v.to_string(), e.to_string()]);
                    }
                    row.extend(r.theory_full.iter().map(|v| v.to_string()));
                    row.extend(r.theory_pair_sum.iter().map(|v| v.to_string()));
                    row
                })
            })
            .collect();
        let mut h = header.clone();
        h.push(
            "force on every intruder of the triple (x, y) and the vector sum of its MD pair forces F(d_ij) e_ij (e_ij \
             from partner j to the intruder; NaN where a partner distance has no pair run); theory at T_s, default \
             model"
                .to_string(),
        );
        for t in &report.triples {
            for u in &t.pair_forces {
                h.push(format!(
                    "{}: F({}) = {} +- {} from {}",
                    t.label,
                    u.distance,
                    u.force.0,
                    u.force.1,
                    u.source.replace(',', ";")
                ));
            }
        }
        write_csv(&path, &h, &columns, rows)?;
        files.push(path);
    }
    let force_png = dir.join("force-vs-phi.png");
    if !report.pairs.is_empty() {
        force_figure(plan, report, &force_png)?;
        files.push(force_png.clone());
    }
    let structure_png = dir.join("structure.png");
    if !report.structure.is_empty() {
        structure_figure(report, &structure_png)?;
        files.push(structure_png.clone());
    }
    // Per point with intruders: the distribution of the per-interval forces, from the interval logs.
    let folder = super::run::RunFolder::new(dir, 0.0);
    let mut distributions = Vec::new();
    for p in &outcome.points {
        let (names, forces) = match folder.interval_forces(&p.label) {
            Ok(Some(logged)) => logged,
            Ok(None) => continue,
            Err(e) => {
                distributions.push((p.label.clone(), Err(e.to_string())));
                continue;
            }
        };
        if names.is_empty() || forces.iter().any(|f| f.len() < 2) {
            continue;
        }
        let file = format!("distribution-{}.png", p.label);
        let caption = format!("phi = {}, {} logged intervals", p.phi, forces[0].len());
        // A figure that cannot be drawn is noted in the report; it does not stop the report.
        match crate::plot::distribution::draw_force_distribution(
            &dir.join(&file),
            &names,
            &forces,
            &caption,
        ) {
            Ok(()) => {
                files.push(dir.join(&file));
                distributions.push((p.label.clone(), Ok(file)));
            }
            Err(e) => distributions.push((p.label.clone(), Err(e.to_string()))),
        }
    }
    let json = dir.join("report.json");
    let body = serde_json::json!({
        "provenance": provenance,
        "plan": plan,
        "outcome": outcome,
        "report": report,
    });
    crate::io::folder::write_result(
        &json,
        &serde_json::to_string_pretty(&body).unwrap_or_default(),
    )?;
    files.push(json);
    let md = dir.join("report.md");
    let mut text = markdown(plan, outcome, report, provenance);
    if !distributions.is_empty() {
        text.push_str(
            "\n## Per-interval force distributions\n\nHistograms of the per-interval F_x and F_y on each intruder \
             with their Gaussian fits, from the interval logs in `points/` (all replicas; an interrupted point's logs \
             may hold intervals past its last checkpoint).\n\n",
        );
        for (label, file) in &distributions {
            let _ = match file {
                Ok(file) => writeln!(text, "![{label}]({file})\n"),
                Err(e) => writeln!(text, "* {label}: not drawn ({e})\n"),
            };
        }
    }
    crate::io::folder::write_result(&md, &text)?;
    files.push(md);
    Ok(files)
}

/// The Markdown report.
pub fn markdown(
    plan: &ValidationPlan,
    outcome: &ValidationOutcome,
    report: &ValidationReport,
    provenance: &Provenance,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Validation: theory against MD ({:?} mode)\n",
        outcome.mode
    );
    let _ = writeln!(
        s,
        "Command `{}`; report written by grancasimir built at commit `{}`, {}. Wall time {:.0} s. Reference pair L = {}, R = {}, D_AB = {}, alpha = {}, \
         tau = {} collisions per disk, {} replicas per point, {} kicks at {} per disk per Enskog collision time. \
         Forces in T_0/r, F_AB > 0 repulsion, errors are one standard error (block averaging); the theory is \
         multiplied by the measured T_s/T_0 before comparing (F is proportional to T). phi is the packing \
         fraction of the free area (box minus intruders). The theory's forces on several intruders follow the \
         `{}` geometry rule (docs/theory.md section 6.5).\n",
        provenance.command,
        provenance.commit,
        provenance.date,
        outcome.wall_seconds,
        plan.box_side,
        plan.radius,
        plan.distance,
        plan.alpha,
        plan.tau,
        plan.replicas,
        match plan.schedule {
            KickSchedule::PerDisk => "paired per-disk",
            KickSchedule::Global => "global",
        },
        plan.kick_rate,
        plan.geometry.name()
    );
    // A plan of triples or structure runs only has no pair section (its triples may use reference pairs).
    if !report.pairs.is_empty() {
        let _ = writeln!(s, "## Pair force against phi\n");
        let _ = writeln!(
            s,
            "| phi | intervals | T_s/T_0 | omega/omega_E(T_s) | MD F_AB | MD sigma(F_x, A) | {} | verdict |",
            report
                .pairs
                .first()
                .map(|p| p
                    .theory
                    .iter()
                    .map(|t| t.variant.as_str())
                    .collect::<Vec<_>>()
                    .join(" | "))
                .unwrap_or_default()
        );
        let columns = 7 + report.pairs.first().map_or(0, |p| p.theory.len());
        let _ = writeln!(s, "|{}", "---|".repeat(columns));
        for p in &report.pairs {
            let theory: Vec<String> = p
                .theory
                .iter()
                .map(|t| format!("{:+.4} ({:+.1})", t.at_ts, t.z))
                .collect();
            let _ = writeln!(
                s,
                "| {} | {} | {:.4} | {:.4} | {:+.4} +- {:.4} | {:.3} | {} | {} ({}) |",
                p.phi,
                p.intervals,
                p.temperature_ratio,
                p.frequency_ratio,
                p.md.mean,
                p.md.standard_error,
                p.sigma_x_a,
                theory.join(" | "),
                p.verdict,
                p.stop
            );
        }
        let _ = writeln!(
            s,
            "\nTheory columns: value at T_s (z = (MD - theory)/stderr).\n"
        );
        let _ = writeln!(s, "![force against phi](force-vs-phi.png)\n");
        let _ = writeln!(s, "## Headline numbers against SSW12\n");
        match report.md_phi_c {
            Some(c) => {
                let _ = writeln!(
                    s,
                    "* MD phi_c estimate (sign change of the MD means, linear interpolation): {c:.3}; SSW12's simulation: \
                     ~{SSW12_PHI_C}; default theory: {}. The MD estimate is only as good as the significance of the two \
                     bracketing means (table above).",
                    report.theory_phi_c.map_or("none".into(), |v| format!("{v:.3}"))
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "* MD phi_c: the MD means do not change sign across the points; SSW12's simulation: ~{SSW12_PHI_C}; \
                     default theory: {}.",
                    report.theory_phi_c.map_or("none".into(), |v| format!("{v:.3}"))
                );
            }
        }
        if let Some(p) = report.pairs.iter().find(|p| (p.phi - 0.66).abs() < 1e-9) {
            let _ = writeln!(
                s,
                "* phi = 0.66: per-interval sigma of F_x on A = {:.3} T_0/r (SSW12: {SSW12_SIGMA}); mean F_AB = {:+.4} +- \
                 {:.4} T_0/r (SSW12: {SSW12_MEAN}; default theory at T_s {:+.4}).",
                p.sigma_x_a, p.md.mean, p.md.standard_error, p.theory[0].at_ts
            );
        }
        for p in &report.pairs {
            let _ = writeln!(
                s,
                "* phi = {}: T_s/T_0 = {:.4}, collision frequency / Enskog(T_s) = {:.4}.",
                p.phi, p.temperature_ratio, p.frequency_ratio
            );
        }
    }
    if !report.structure.is_empty() {
        let _ = writeln!(s, "\n## Structure factors\n");
        let _ = writeln!(
            s,
            "Largest relative deviation of MD from the default theory for k r < 1 (S_nT: relative to its largest \
             theory value), on the MD wavevector shells k = 2 pi |m| / L averaged in logarithmic bins (width 0.1 in ln k), normalised with the measured T_s. Above k r ~ 0.3 the hydrodynamic theory's S_nn tends to n/f' while the hard-disk S(k) already rises towards its first peak, so the k r < 0.3 row is the fair test. MD \
             values carry sampling noise (their errors, where the run measured them, are in the CSV and the figure); \
             the smallest shells are the noisiest. They come from intruder-free runs (the homogeneous driven fluid).\n"
        );
        let _ = writeln!(
            s,
            "| phi | k range | bins | {} |",
            STRUCTURE_NAMES.join(" | ")
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
        for c in &report.structure {
            for (range, k_max, dev) in [
                ("k r < 1", 1.0, &c.max_relative_deviation),
                (
                    "k r < 0.3",
                    HYDRODYNAMIC_K,
                    &c.max_relative_deviation_hydrodynamic,
                ),
            ] {
                let n = c.k.iter().filter(|&&k| k < k_max).count();
                let cells: Vec<String> = dev.iter().map(|v| format!("{v:.3}")).collect();
                let _ = writeln!(s, "| {} | {range} | {n} | {} |", c.phi, cells.join(" | "));
            }
        }
        if report
            .structure
            .iter()
            .any(|c| c.variants.iter().any(|v| v.bins > 0))
        {
            let _ = writeln!(
                s,
                "\nchi^2 of each theory variant against the MD over the bins with k r < 0.3, with the MD's \
                 standard errors (blocking over samples, docs/md-engine.md, \"Structure-factor errors\"); each \
                 chi^2 has as many degrees of freedom as bins. The last column names the variant with the lowest \
                 sum.\n"
            );
            let _ = writeln!(
                s,
                "| phi | variant | bins | {} | sum | supported |",
                STRUCTURE_NAMES.join(" | ")
            );
            let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
            for c in &report.structure {
                let total = |v: &StructureVariantFit| v.chi2.iter().sum::<f64>();
                let best = c
                    .variants
                    .iter()
                    .filter(|v| v.bins > 0)
                    .min_by(|a, b| total(a).total_cmp(&total(b)))
                    .map(|v| v.name.clone());
                for v in c.variants.iter().filter(|v| v.bins > 0) {
                    let cells: Vec<String> = v.chi2.iter().map(|x| format!("{x:.1}")).collect();
                    let _ = writeln!(
                        s,
                        "| {} | {} | {} | {} | {:.1} | {} |",
                        c.phi,
                        v.name,
                        v.bins,
                        cells.join(" | "),
                        total(v),
                        if best.as_deref() == Some(v.name.as_str()) {
                            "yes"
                        } else {
                            ""
                        }
                    );
                }
            }
        }
        if report.structure.iter().any(|c| c.pair_force.is_some()) {
            let _ = writeln!(
                s,
                "\nThe reference pair (D = {} r, L = {} r, R = {} r) from these structure factors: g(k) with the \
                 MD's S_nn and S_nT for k r <= 0.25, the theory's from 0.35, blended between (docs/md-engine.md, \
                 \"Forces from measured structure factors\"); its error from 32 draws within the MD errors. \
                 Forces in T_0/r at the measured T_s.\n",
                plan.distance, plan.box_side, plan.radius
            );
            let _ = writeln!(
                s,
                "| phi | F_AB from MD S(k) | F_AB theory | MD F_AB (this run) |\n|---|---|---|---|"
            );
            for c in &report.structure {
                if let Some(f) = &c.pair_force {
                    let _ = writeln!(
                        s,
                        "| {} | {:+.4}{} | {:+.4} | {} |",
                        c.phi,
                        f.from_md_structure,
                        f.from_md_structure_error
                            .map_or(String::new(), |e| format!(" +- {e:.4}")),
                        f.theory,
                        f.md.map_or("none".to_string(), |(m, e)| format!("{m:+.4} +- {e:.4}"))
                    );
                }
            }
        }
        let _ = writeln!(s, "\nAt the smallest shells:\n");
        let _ = writeln!(
            s,
            "| phi | k r | MD S_nn/n | theory | MD S_par/T | theory | MD S_perp/T | theory |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
        for c in &report.structure {
            for i in 0..c.k.len().min(3) {
                let _ = writeln!(
                    s,
                    "| {} | {:.4} | {:.4} | {:.4} | {:.3} | {:.3} | {:.3} | {:.3} |",
                    c.phi,
                    c.k[i],
                    c.md[i][0],
                    c.theory[i][0],
                    c.md[i][3],
                    c.theory[i][3],
                    c.md[i][4],
                    c.theory[i][4]
                );
            }
        }
        let _ = writeln!(s, "\n![structure factors](structure.png)\n");
    }
    if !report.triples.is_empty() {
        let _ = writeln!(s, "\n## Triples (SSW12 Fig. 3)\n");
        for t in &report.triples {
            let _ = writeln!(
                s,
                "* {} at phi = {}: MD f_A = ({:+.4} +- {:.4}, {:+.4} +- {:.4}); {}. MD {}.",
                t.label,
                t.phi,
                t.md_full[0].mean,
                t.md_full[0].standard_error,
                t.md_full[1].mean,
                t.md_full[1].standard_error,
                t.reading,
                t.pair_source
            );
        }
        for t in &report.triples {
            write_intruder_table(&mut s, t);
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "\n## Runs\n");
    let _ = writeln!(
        s,
        "| point | disks | intervals | collisions | wall s | stop | guard firings |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for p in &outcome.points {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.0} | {} | {} |",
            p.label, p.disks, p.intervals, p.collisions, p.wall_seconds, p.stop, p.guard_firings
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Configuration, Intruder};
    use crate::theory::casimir::Nonadditivity;
    use crate::theory::maps::curves::{triple_x_configuration, triple_y_configuration};

    /// A finished point with the given per-intruder mean forces (x, y), errors 0.001, and a pair force.
    fn point(forces: &[(&str, f64, f64)], pair_force: Option<(f64, f64)>) -> PointOutcome {
        let stats = |mean: f64, standard_error: f64| serde_json::json!({"samples": 100, "mean": mean, "standard_error": standard_error, "sigma": 0.2});
        let forces: Vec<serde_json::Value> = forces
            .iter()
            .map(|(name, x, y)| {
                serde_json::json!({"name": name, "force_x": stats(*x, 0.001), "force_y": stats(*y, 0.001)})
            })
            .collect();
        serde_json::from_value(serde_json::json!({
            "label": "p", "kind": "pair", "phi": 0.24, "alpha": 0.8, "disks": 10, "intervals": 100,
            "wall_seconds": 1.0, "collisions": 1000, "stop": "time-budget",
            "temperature_ratio": stats(1.0, 0.0), "collision_frequency": stats(1.0, 0.0),
            "enskog_collision_frequency": 1.0, "forces": forces,
            "pair_force": pair_force.map(|(m, e)| stats(m, e)), "structure": null, "guard_firings": 0,
            "seeds": [1]
        }))
        .unwrap()
    }

    fn no_theory(n: usize) -> Vec<Nonadditivity> {
        (0..n)
            .map(|_| Nonadditivity {
                target: String::new(),
                full: [0.0; 2],
                pairs: Vec::new(),
                pair_sum: [0.0; 2],
                deviation: f64::NAN,
            })
            .collect()
    }

    #[test]
    fn pair_sums_point_away_from_partners_and_count_one_run_once() {
        // The y triple: A at (85, 100), B 30 to its right, D 30 above A (B-D at 30 sqrt 2).
        let triple_y = triple_y_configuration().unwrap();
        let measured = point(
            &[("A", -0.01, -0.01), ("B", 0.03, -0.01), ("D", -0.01, 0.03)],
            None,
        );
        let near = point(&[], Some((0.02, 0.002)));
        let diagonal = point(&[], Some((0.01, 0.003)));
        let pair_at = |d: f64| -> Option<SourcedPair<'_>> {
            if same_distance(d, 30.0) {
                Some((&near, "near".to_string()))
            } else if same_distance(d, 1800f64.sqrt()) {
                Some((&diagonal, "diagonal".to_string()))
            } else {
                None
            }
        };
        let (rows, used) = intruder_additivity(&triple_y, &measured, &no_theory(3), 1.0, &pair_at);
        assert_eq!(used.len(), 2);
        assert!(same_distance(used[0].distance, 30.0) && used[0].source.starts_with("near"));
        let sum = |i: usize| rows[i].md_pair_sum.unwrap();
        // A: pushed away from B (-x) and from D (-y) by F(30); one run, two components.
        let a = sum(0);
        assert!((a[0].0 + 0.02).abs() < 1e-15 && (a[1].0 + 0.02).abs() < 1e-15);
        assert!((a[0].1 - 0.002).abs() < 1e-15 && (a[1].1 - 0.002).abs() < 1e-15);
        // B: F(30) along +x plus F(42.4) along (1, -1)/sqrt 2; errors of independent runs in quadrature.
        let (b, h) = (sum(1), 0.5f64.sqrt());
        assert!((b[0].0 - (0.02 + 0.01 * h)).abs() < 1e-15, "{b:?}");
        assert!((b[1].0 + 0.01 * h).abs() < 1e-15, "{b:?}");
        assert!((b[0].1 - 0.002f64.hypot(0.003 * h)).abs() < 1e-15);
        let difference = rows[1].difference().unwrap();
        assert!((difference[0].0 - (0.03 - b[0].0)).abs() < 1e-15);
        assert!((difference[0].1 - 0.001f64.hypot(b[0].1)).abs() < 1e-15);
        // Without the diagonal run B and D have no sum and name the missing distance; A keeps its sum.
        let only_near = |d: f64| pair_at(d).filter(|(p, _)| std::ptr::eq(*p, &near));
        let (rows, _) = intruder_additivity(&triple_y, &measured, &no_theory(3), 1.0, &only_near);
        assert!(rows[0].md_pair_sum.is_some() && rows[1].md_pair_sum.is_none());
        assert!(same_distance(rows[2].missing_distances[0], 1800f64.sqrt()));
        // The x triple: B and C are half the box apart, so their pair force vanishes by symmetry and needs no run.
        let triple_x = triple_x_configuration().unwrap();
        let far = point(&[], Some((0.005, 0.004)));
        let at = |d: f64| -> Option<SourcedPair<'_>> {
            if same_distance(d, 30.0) {
                Some((&near, "near".to_string()))
            } else {
                same_distance(d, 70.0).then(|| (&far, "far".to_string()))
            }
        };
        let (rows, used) = intruder_additivity(&triple_x, &measured, &no_theory(3), 1.0, &at);
        assert_eq!(rows[1].md_pair_sum.unwrap(), [(0.02, 0.002), (0.0, 0.0)]);
        assert_eq!(rows[2].md_pair_sum.unwrap(), [(-0.005, 0.004), (0.0, 0.0)]);
        let a = rows[0].md_pair_sum.unwrap();
        assert!((a[0].0 - (-0.02 + 0.005)).abs() < 1e-15);
        assert!(used
            .iter()
            .any(|u| same_distance(u.distance, 100.0) && u.force == (0.0, 0.0)));
        // A symmetric chain: the middle intruder meets one run from both sides; the contributions cancel
        // exactly, error included (the same estimate enters twice, so its errors add linearly).
        let chain = Configuration::new(
            200.0,
            vec![
                Intruder::new("A", 70.0, 100.0, 10.0),
                Intruder::new("B", 100.0, 100.0, 10.0),
                Intruder::new("C", 130.0, 100.0, 10.0),
            ],
            1.0,
        )
        .unwrap();
        let measured = point(&[("A", 0.0, 0.0), ("B", 0.0, 0.0), ("C", 0.0, 0.0)], None);
        let at = |d: f64| -> Option<SourcedPair<'_>> {
            (same_distance(d, 30.0) || same_distance(d, 60.0)).then(|| (&near, "near".to_string()))
        };
        let (rows, used) = intruder_additivity(&chain, &measured, &no_theory(3), 1.0, &at);
        assert_eq!(used.len(), 1, "one run, listed once");
        assert_eq!(rows[1].md_pair_sum.unwrap()[0], (0.0, 0.0));
        // A: the same run at 30 and (standing in) at 60, both pushing it to -x: twice F, twice the error.
        let a = rows[0].md_pair_sum.unwrap();
        assert!(
            (a[0].0 + 0.04).abs() < 1e-15 && (a[0].1 - 0.004).abs() < 1e-15,
            "{a:?}"
        );
    }
}
