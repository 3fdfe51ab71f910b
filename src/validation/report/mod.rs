//! The theory side of a validation and the report: comparisons per point with verdicts, CSV tables, figures and
//! a Markdown report with them embedded.

mod comparison;
mod figures;
mod markdown;
mod triple;
mod write;

pub use comparison::{
    compare_pair, compare_structure, compare_structure_factors, structure_variants, variants,
    PairComparison, PairFromStructure, StructureComparison, StructureVariantFit, TheoryValue,
    Variant, CROSSOVER_K, HYDRODYNAMIC_K, STRUCTURE_BIN_WIDTH, STRUCTURE_NAMES,
};
pub use figures::{crossover_panels, structure_panels, CROSSOVER_VARIANTS};
pub use markdown::markdown;
pub use triple::{IntruderAdditivity, PairForceUsed, TripleComparison};
pub use write::{write_report, Provenance};

use super::plan::{PointKind, ReferencePair, ValidationPlan};
use super::run::{PointOutcome, ValidationOutcome};
use crate::error::Result;
use crate::theory::casimir::pair_force_at;
use serde::Serialize;
use triple::{compare_triple, same_distance, SourcedPair};

/// SSW12's simulated per-interval sigma of F_x at phi = 0.66 (T_0/r).
pub const SSW12_SIGMA: f64 = 0.244;
/// SSW12's simulated mean force at phi = 0.66 (T_0/r).
pub const SSW12_MEAN: f64 = -0.023;
/// SSW12's simulated phi_c.
pub const SSW12_PHI_C: f64 = 0.57;
/// Agreement threshold in standard errors.
pub const AGREEMENT_SIGMAS: f64 = 2.0;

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
