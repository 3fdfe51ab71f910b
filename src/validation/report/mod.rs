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
    Variant, HYDRODYNAMIC_K, STRUCTURE_BIN_WIDTH, STRUCTURE_NAMES, STRUCTURE_VARIANTS,
};
pub use figures::structure_panels;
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
