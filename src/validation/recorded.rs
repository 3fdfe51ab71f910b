//! Recorded MD results read back for figures: the finished pair points and the triples' per-intruder forces of
//! `validate` folders, with where each came from. Nothing is simulated here.
//!
//! Forces are as measured, in `T_0/r` at the measured steady temperature `T_s`; [`RecordedPair::per_temperature`]
//! divides by `T_s/T_0` for a comparison with theory curves drawn at `T = T_0` (forces are proportional to the
//! temperature, docs/theory.md 6.3).

use super::geometry::{validate_folder_points, ForcePoint};
use super::plan::PointKind;
use super::{RunFolder, ValidationPlan};
use crate::error::Result;
use std::path::Path;

/// A finished pair point of a `validate` folder.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedPair {
    /// The folder, as given.
    pub source: String,
    /// The point's label, e.g. `pair-0.24`.
    pub label: String,
    /// Packing fraction.
    pub phi: f64,
    /// Restitution.
    pub alpha: f64,
    /// Centre distance D_AB (r).
    pub distance: f64,
    /// Box side L (r).
    pub box_side: f64,
    /// Intruder radius R (r).
    pub radius: f64,
    /// Measured `T_s/T_0`.
    pub temperature_ratio: f64,
    /// Intervals measured.
    pub intervals: usize,
    /// Pair force F_AB (T_0/r, `> 0` repulsion) and its standard error.
    pub force: (f64, f64),
}

impl RecordedPair {
    /// `F_AB T_0/T_s` and its error: the force per unit steady temperature, beside a theory at `T = T_0`.
    pub fn per_temperature(&self) -> (f64, f64) {
        (
            self.force.0 / self.temperature_ratio,
            self.force.1 / self.temperature_ratio,
        )
    }
}

/// The finished pair points of the `validate` folder `dir` (interrupted points are left out). A folder that does
/// not exist gives none.
///
/// # Errors
/// A folder with an unreadable plan or outcome.
pub fn recorded_pairs(dir: &Path) -> Result<Vec<RecordedPair>> {
    if !dir.join("plan.toml").exists() {
        return Ok(Vec::new());
    }
    let plan = ValidationPlan::load(&dir.join("plan.toml"))?;
    let folder = RunFolder::new(dir, plan.checkpoint_minutes);
    let mut pairs = Vec::new();
    for p in plan.points()? {
        if p.kind != PointKind::Pair {
            continue;
        }
        let Some(outcome) = folder.load_finished(&p.label)? else {
            continue;
        };
        let Some(force) = outcome.pair_force else {
            continue;
        };
        pairs.push(RecordedPair {
            source: dir.display().to_string(),
            label: p.label.clone(),
            phi: outcome.phi,
            alpha: outcome.alpha,
            distance: plan.distance,
            box_side: plan.box_side,
            radius: plan.radius,
            temperature_ratio: outcome.temperature_ratio.mean,
            intervals: outcome.intervals,
            force: (force.mean, force.standard_error),
        });
    }
    Ok(pairs)
}

/// The pair points of every folder of `dirs` that match `keep`, one per `(phi, distance)`: the one with the
/// most intervals. Also returns the folders that do not exist (for a note).
///
/// # Errors
/// An existing folder with an unreadable plan or outcome.
pub fn best_pairs(
    dirs: &[&str],
    keep: impl Fn(&RecordedPair) -> bool,
) -> Result<(Vec<RecordedPair>, Vec<String>)> {
    let mut best: Vec<RecordedPair> = Vec::new();
    let mut missing = Vec::new();
    for dir in dirs {
        let path = Path::new(dir);
        if !path.join("plan.toml").exists() {
            missing.push((*dir).to_string());
            continue;
        }
        for p in recorded_pairs(path)?.into_iter().filter(|p| keep(p)) {
            let same = |q: &RecordedPair| {
                (q.phi - p.phi).abs() < 1e-9 && (q.distance - p.distance).abs() < 1e-6
            };
            match best.iter_mut().find(|q| same(q)) {
                Some(q) if q.intervals < p.intervals => *q = p,
                Some(_) => {}
                None => best.push(p),
            }
        }
    }
    best.sort_by(|a, b| {
        a.phi
            .total_cmp(&b.phi)
            .then(a.distance.total_cmp(&b.distance))
    });
    Ok((best, missing))
}

/// The per-intruder forces of the triple point `label` (e.g. `triple-y-0.24`) of the `validate` folder `dir`,
/// finished or up to its last checkpoint; empty if the folder or the point is not there.
///
/// # Errors
/// An existing folder with an unreadable plan or outcome.
pub fn recorded_triple(dir: &Path, label: &str) -> Result<Vec<ForcePoint>> {
    if !dir.join("plan.toml").exists() {
        return Ok(Vec::new());
    }
    Ok(validate_folder_points(dir)?
        .into_iter()
        .filter(|p| p.label == label)
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_folder_gives_no_points_and_is_named() {
        let (pairs, missing) = best_pairs(&["/nonexistent/grancasimir-run"], |_| true).unwrap();
        assert!(pairs.is_empty());
        assert_eq!(missing, vec!["/nonexistent/grancasimir-run".to_string()]);
        assert!(recorded_triple(Path::new("/nonexistent"), "triple-y-0.24")
            .unwrap()
            .is_empty());
    }
}
