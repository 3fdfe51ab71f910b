//! Triples against their pairs: the force on every intruder of a triple against the vector sum of its MD pair
//! forces, and the headline comparison of intruder A (SSW12 Fig. 3).

use crate::error::{Error, Result};
use crate::md::SeriesStatistics;
use crate::state_point::StatePoint;
use crate::theory::casimir::{nonadditivity, PressureTable};
use crate::theory::{DrivenFluid, GeometryRule};
use crate::validation::plan::{PointKind, ValidationPlan};
use crate::validation::run::PointOutcome;
use serde::Serialize;
use std::fmt::Write as _;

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

/// An MD pair force with where it came from.
pub(super) type SourcedPair<'a> = (&'a PointOutcome, String);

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
pub(super) fn same_distance(a: f64, b: f64) -> bool {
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
pub(super) fn compare_triple<'a>(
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
