//! What a plan costs: the core-hours each pair point needs to resolve the theory's pair force at 3 standard
//! errors, from the error and speed of a recorded run of the same system where there is one (a finished pair
//! point of a validation folder under `data/validation/`), from a stated rough model otherwise.
//!
//! # Model
//! A block standard error `s` measured over `C` disk-disk collisions (all replicas) scales as `1/sqrt(C)` for
//! the same system, whatever the interval length `tau` (block averaging makes `tau` a bookkeeping choice), so
//! resolving a force `F` at `z` standard errors needs `C_z = C (z s / F)^2` collisions. The speed is
//! collisions per core-second of the recorded run, `C / (wall time x replicas)` (its replicas ran in parallel,
//! one core each). Each replica also pays its warm-up, about 140 collisions per disk (docs/md-engine.md,
//! "Initial state and warm-up"). `F` is the theory's pair force under the plan's geometry rule at the recorded
//! steady temperature (`F(T_0) T_s/T_0`).
//!
//! Rough model, where no recorded run matches: uncorrelated intervals with a per-interval standard deviation
//! of `F_AB` of [`ROUGH_SIGMA`] (the reference pair at phi = 0.66, data/validation/quick), and
//! [`ROUGH_SPEED`] collisions per core-second.

use super::plan::{PointKind, ValidationPlan};
use super::run::{PointOutcome, RunFolder};
use crate::error::Result;
use crate::theory::casimir::pair_force_at;
use std::path::{Path, PathBuf};

/// Standard errors the estimate resolves the force at.
pub const SIGMAS: f64 = 3.0;
/// Rough model: per-interval standard deviation of `F_AB` (T_0/r).
pub const ROUGH_SIGMA: f64 = 2.6;
/// Rough model: disk-disk collisions per core-second.
pub const ROUGH_SPEED: f64 = 1.0e6;
/// Warm-up collisions per disk per replica (the default warm-up and about two settling steps).
pub const WARMUP_PER_DISK: f64 = 140.0;

/// Where the numbers of an estimate come from.
#[derive(Debug, Clone, PartialEq)]
pub enum CostSource {
    /// A finished pair point of a recorded validation folder.
    Recorded {
        /// The folder.
        folder: PathBuf,
        /// Its intervals, all replicas.
        intervals: usize,
        /// Its standard error of `F_AB` (T_0/r).
        standard_error: f64,
    },
    /// The rough model of the module docs.
    RoughModel,
}

/// The cost estimate of one point of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PointCost {
    /// The point's label.
    pub label: String,
    /// Packing fraction.
    pub phi: f64,
    /// Number of disks.
    pub disks: usize,
    /// For a pair: the theory's `F_AB` at the steady temperature (T_0/r).
    pub force: Option<f64>,
    /// Disk-disk collisions per core-second.
    pub speed: f64,
    /// For a pair: intervals (of the plan's `tau`, all replicas) to resolve `force` at [`SIGMAS`].
    pub intervals_needed: Option<f64>,
    /// For a pair: core-hours for that; otherwise the core-hours of the plan's full-mode run of the point.
    pub core_hours: f64,
    /// Core-hours of the plan's full-mode run of the point (`full_intervals`).
    pub planned_core_hours: f64,
    /// Where the error and the speed come from.
    pub source: CostSource,
}

/// Points recorded under `root` (folders with a `plan.toml` and finished `points/<label>.json`; pairs with a
/// pair-force error), with the plan each was run with.
fn recorded_points(root: &Path) -> Vec<(PathBuf, ValidationPlan, PointOutcome)> {
    let mut folders = Vec::new();
    let mut stack = vec![(root.to_path_buf(), 0)];
    while let Some((dir, depth)) = stack.pop() {
        let Ok(entries) = crate::io::fs::read_dir(&dir) else {
            continue;
        };
        for path in entries {
            if path.is_dir() {
                if path.join("plan.toml").is_file() && path.join("points").is_dir() {
                    folders.push(path.clone());
                }
                if depth < 2 {
                    stack.push((path, depth + 1));
                }
            }
        }
    }
    folders.sort();
    let mut out = Vec::new();
    for folder in folders {
        let Ok(plan) = ValidationPlan::load(&folder.join("plan.toml")) else {
            continue;
        };
        let run = RunFolder::new(&folder, 0.0);
        let Ok(points) = plan.points() else {
            continue;
        };
        for p in &points {
            if let Ok(Some(o)) = run.load_finished(&p.label) {
                let error_known = p.kind != PointKind::Pair
                    || o.pair_force
                        .is_some_and(|f| f.samples > 1 && f.standard_error > 0.0);
                if error_known && o.wall_seconds > 0.0 && o.collisions > 0 {
                    out.push((folder.clone(), plan.clone(), o));
                }
            }
        }
    }
    out
}

/// Whether a recorded plan ran the same system as `plan` for a point of `kind` (geometry, restitution, driving,
/// `tau`; the intruders only where the point has them).
fn same_system(a: &ValidationPlan, b: &ValidationPlan, kind: PointKind) -> bool {
    let intruders = match kind {
        PointKind::Bulk => true,
        PointKind::Pair => a.radius == b.radius && a.distance == b.distance,
        PointKind::TripleX | PointKind::TripleY => {
            a.radius == b.radius
                && a.distance == b.distance
                && a.triple_distances == b.triple_distances
        }
    };
    intruders
        && a.alpha == b.alpha
        && a.box_side == b.box_side
        && a.tau == b.tau
        && a.kick_rate == b.kick_rate
        && a.schedule == b.schedule
}

/// The cost of every point of `plan` (module docs), with recorded runs looked up under `recorded_root`
/// (normally `data/validation`; a missing folder means the rough model everywhere).
///
/// # Errors
/// An invalid plan geometry or a theory evaluation that fails.
pub fn estimate_costs(plan: &ValidationPlan, recorded_root: &Path) -> Result<Vec<PointCost>> {
    let recorded = recorded_points(recorded_root);
    let configuration = plan.pair();
    let mut costs = Vec::new();
    for p in plan.points()? {
        let disks = (p.phi * p.configuration.free_area() / std::f64::consts::PI).round() as usize;
        let per_interval = plan.tau * disks as f64 / 2.0;
        let warmup = plan.replicas as f64 * WARMUP_PER_DISK * disks as f64 / 2.0;
        let planned = plan.intervals_per_replica() as f64 * plan.replicas as f64 * per_interval;
        let best = recorded
            .iter()
            .filter(|(_, rp, o)| {
                o.kind == p.kind && same_system(rp, plan, p.kind) && (o.phi - p.phi).abs() < 1e-12
            })
            .max_by_key(|(_, _, o)| o.collisions);
        let (speed, source, temperature, variance_per_collision) = match best {
            Some((folder, _, o)) => {
                let se = o.pair_force.map_or(0.0, |f| f.standard_error);
                let speed = o.collisions as f64 / (o.wall_seconds * o.seeds.len().max(1) as f64);
                (
                    speed,
                    CostSource::Recorded {
                        folder: folder.clone(),
                        intervals: o.intervals,
                        standard_error: se,
                    },
                    o.temperature_ratio.mean,
                    se * se * o.collisions as f64,
                )
            }
            None => (
                ROUGH_SPEED,
                CostSource::RoughModel,
                1.0,
                ROUGH_SIGMA * ROUGH_SIGMA * per_interval,
            ),
        };
        let (force, intervals_needed, core_hours) = match (&configuration, p.kind) {
            (Ok(pair), PointKind::Pair) => {
                let f =
                    pair_force_at(pair, p.phi, plan.alpha, &plan.model_options())? * temperature;
                let collisions = variance_per_collision * (SIGMAS / f).powi(2);
                (
                    Some(f),
                    Some(collisions / per_interval),
                    (collisions + warmup) / speed / 3600.0,
                )
            }
            _ => (None, None, (planned + warmup) / speed / 3600.0),
        };
        costs.push(PointCost {
            label: p.label.clone(),
            phi: p.phi,
            disks,
            force,
            speed,
            intervals_needed,
            core_hours,
            planned_core_hours: (planned + warmup) / speed / 3600.0,
            source,
        });
    }
    Ok(costs)
}

/// The estimate as a Markdown table with a line on where its numbers come from.
pub fn cost_table(plan: &ValidationPlan, costs: &[PointCost]) -> String {
    use std::fmt::Write as _;
    let mut s = format!(
        "Estimated cost to resolve the theory's F_AB ({:?} geometry rule, at the recorded T_s) at {SIGMAS} \
         standard errors, per point:\n\n| point | N | theory F_AB (T_0/r) | intervals needed (tau = {}) | \
         core-hours to 3 sigma | core-hours of this plan ({} intervals) | collisions per core-s | from |\n\
         |---|---|---|---|---|---|---|---|\n",
        plan.geometry,
        plan.tau,
        plan.intervals_per_replica() * plan.replicas,
    );
    for c in costs {
        let from = match &c.source {
            CostSource::Recorded {
                folder,
                intervals,
                standard_error,
            } if c.force.is_some() => format!(
                "measured: {} ({intervals} intervals, F_AB error {standard_error:.4})",
                folder.display()
            ),
            CostSource::Recorded {
                folder, intervals, ..
            } => format!("speed measured: {} ({intervals} intervals)", folder.display()),
            CostSource::RoughModel => format!(
                "rough model (sigma per interval {ROUGH_SIGMA} T_0/r, uncorrelated; {ROUGH_SPEED:.0e} collisions per \
                 core-s)"
            ),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.3e} | {:.3e} | {from} |",
            c.label,
            c.disks,
            c.force.map_or("-".into(), |f| format!("{f:+.5}")),
            c.intervals_needed
                .map_or("-".into(), |n| format!("{n:.3e}")),
            if c.force.is_some() {
                format!("{:.3e}", c.core_hours)
            } else {
                "- (no F_AB)".into()
            },
            c.planned_core_hours,
            c.speed,
        );
    }
    let total: f64 = costs
        .iter()
        .filter(|c| c.force.is_some())
        .map(|c| c.core_hours)
        .sum();
    let planned: f64 = costs.iter().map(|c| c.planned_core_hours).sum();
    let _ = writeln!(
        s,
        "\nIn all: {total:.3e} core-hours to resolve every pair point at {SIGMAS} sigma; this plan's full run: \
         {planned:.3e} core-hours. Errors scale as 1/sqrt(collisions) from the measured block error; a point near \
         the theory's sign change (F_AB near 0) needs without bound. (grancasimir::validation::estimate)"
    );
    s
}
