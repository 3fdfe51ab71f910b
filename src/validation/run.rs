//! Running the MD side of a plan: replicas in parallel, adaptive stopping, per-point outcomes.

use super::plan::{Mode, PlanPoint, PointKind, ValidationPlan};
use crate::error::Result;
use crate::md::{
    ForceStatistics, MdSettings, Results, SeriesStatistics, Simulation, StopReason, StopRule,
    StructureFactors,
};
use crate::state_point::StatePoint;
use rayon::prelude::*;
use serde::Serialize;
use std::time::{Duration, Instant};

/// Why a point's simulation stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopCause {
    /// The sign of the target force was resolved at 3 standard errors.
    SignResolved,
    /// The target standard error was reached.
    TargetError,
    /// The point's share of the time budget ran out.
    TimeBudget,
    /// The interval count of the plan was reached.
    IntervalLimit,
}

impl std::fmt::Display for StopCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StopCause::SignResolved => "sign resolved at 3 sigma",
            StopCause::TargetError => "target error reached",
            StopCause::TimeBudget => "time budget",
            StopCause::IntervalLimit => "interval count reached",
        })
    }
}

/// The MD measurements of one point (replicas combined).
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct PointOutcome {
    /// Plan label.
    pub label: String,
    /// Configuration kind.
    pub kind: PointKind,
    /// Packing fraction (of the free area).
    pub phi: f64,
    /// Restitution.
    pub alpha: f64,
    /// Number of small disks.
    pub disks: usize,
    /// Intervals measured, all replicas.
    pub intervals: usize,
    /// Wall time of the point (s).
    pub wall_seconds: f64,
    /// Disk-disk collisions measured (after warm-up), all replicas.
    pub collisions: u64,
    /// Why it stopped.
    pub stop: StopCause,
    /// Per-interval `T_s/T_0`.
    pub temperature_ratio: SeriesStatistics,
    /// Per-interval collision frequency per disk (1/time).
    pub collision_frequency: SeriesStatistics,
    /// Enskog collision frequency at `T_0` (1/time).
    pub enskog_collision_frequency: f64,
    /// Force components on each intruder (T_0/r).
    pub forces: Vec<ForceStatistics>,
    /// For a pair: the estimator `F_AB = (f_B - f_A) . e_AB / 2` (T_0/r, > 0 repulsion).
    pub pair_force: Option<SeriesStatistics>,
    /// Structure factors (if sampled).
    pub structure: Option<StructureFactors>,
    /// Collapse-guard firings.
    pub guard_firings: u64,
    /// Seeds of the replicas.
    pub seeds: Vec<u64>,
}

impl PointOutcome {
    /// The quantity whose sign the adaptive rule resolves: the pair force for pairs, `f_x` on A for triples,
    /// none for intruder-free runs.
    pub fn target(&self) -> Option<SeriesStatistics> {
        self.pair_force
            .or_else(|| self.forces.first().map(|f| f.force_x))
    }
}

/// All outcomes of a plan.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct ValidationOutcome {
    /// Mode run.
    pub mode: Mode,
    /// The points, in plan order.
    pub points: Vec<PointOutcome>,
    /// Total wall time (s).
    pub wall_seconds: f64,
}

/// Progress report: fraction of the whole plan done (0..1) and a short message.
pub type Progress<'a> = &'a (dyn Fn(f64, &str) + Sync);

fn pair_series(sim: &Simulation, point: &PlanPoint) -> Vec<f64> {
    let intruders = point.configuration.intruders();
    let l = point.configuration.box_side();
    let dx = crate::geometry::minimum_image(intruders[1].center[0] - intruders[0].center[0], l);
    let dy = crate::geometry::minimum_image(intruders[1].center[1] - intruders[0].center[1], l);
    let d = dx.hypot(dy);
    let e = [dx / d, dy / d];
    sim.records()
        .iter()
        .map(|r| {
            0.5 * ((r.force[1][0] - r.force[0][0]) * e[0] + (r.force[1][1] - r.force[0][1]) * e[1])
        })
        .collect()
}

fn target_statistics(sims: &[Simulation], point: &PlanPoint) -> Option<SeriesStatistics> {
    let parts: Vec<SeriesStatistics> = sims
        .iter()
        .map(|s| match point.kind {
            PointKind::Pair => Some(SeriesStatistics::of(&pair_series(s, point))),
            PointKind::TripleX | PointKind::TripleY => Some(SeriesStatistics::of(
                &s.records()
                    .iter()
                    .map(|r| r.force[0][0])
                    .collect::<Vec<_>>(),
            )),
            PointKind::Bulk => None,
        })
        .collect::<Option<_>>()?;
    Some(SeriesStatistics::combine(&parts))
}

/// Run one point: `replicas` simulations in parallel, in chunks of intervals, until the stop rule fires.
///
/// Quick mode stops at the point's time `budget`, or earlier once at least `min_intervals` per replica resolve the
/// sign of the target at 3 sigma (or reach `target_error`). Full mode runs `full_intervals` intervals.
///
/// # Errors
/// An invalid state point or an impossible initial placement.
pub fn run_point(
    plan: &ValidationPlan,
    point: &PlanPoint,
    index: usize,
    mode: Mode,
    budget: Duration,
    progress: &(dyn Fn(f64) + Sync),
) -> Result<PointOutcome> {
    let started = Instant::now();
    let state = StatePoint::new(point.phi, plan.alpha)?;
    let settings = MdSettings {
        tau: plan.tau,
        samples: if point.structure { 4 } else { 0 },
        max_mode: plan.max_mode,
        ..MdSettings::default()
    };
    let seeds: Vec<u64> = (0..plan.replicas as u64)
        .map(|i| plan.seed + 1000 * index as u64 + i)
        .collect();
    let mut sims: Vec<Simulation> = seeds
        .iter()
        .map(|&s| Simulation::new(&state, &point.configuration, &settings, s))
        .collect::<Result<_>>()?;
    sims.par_iter_mut().for_each(|s| {
        s.warm_up();
    });
    let per_replica_limit = match mode {
        Mode::Quick => usize::MAX,
        Mode::Full => plan.full_intervals.div_ceil(plan.replicas),
    };
    let chunk = 5usize;
    let stop = loop {
        let done = sims[0].records().len();
        if done >= per_replica_limit {
            break StopCause::IntervalLimit;
        }
        let n = chunk.min(per_replica_limit - done);
        sims.par_iter_mut().for_each(|s| {
            for _ in 0..n {
                s.run_interval();
            }
        });
        let done = sims[0].records().len();
        let elapsed = started.elapsed();
        match mode {
            Mode::Quick => {
                progress((elapsed.as_secs_f64() / budget.as_secs_f64()).min(1.0));
                let watched: Vec<SeriesStatistics> = if done >= plan.min_intervals {
                    target_statistics(&sims, point).into_iter().collect()
                } else {
                    Vec::new()
                };
                let rule = StopRule {
                    min_intervals: plan.min_intervals,
                    max_intervals: usize::MAX,
                    resolve_sign_at: Some(3.0),
                    target_error: (plan.target_error > 0.0).then_some(plan.target_error),
                    time_budget: Some(budget),
                };
                match rule.decide(&watched, elapsed) {
                    Some(StopReason::SignResolved) => break StopCause::SignResolved,
                    Some(StopReason::TargetError) => break StopCause::TargetError,
                    Some(StopReason::TimeBudget) => break StopCause::TimeBudget,
                    Some(StopReason::MaxIntervals) | None => {}
                }
            }
            Mode::Full => progress(done as f64 / per_replica_limit as f64),
        }
    };
    let results: Vec<Results> = sims.iter().map(Simulation::results).collect();
    let combined = Results::combine(&results)?;
    let pair_force = if point.kind == PointKind::Pair {
        target_statistics(&sims, point)
    } else {
        None
    };
    Ok(PointOutcome {
        label: point.label.clone(),
        kind: point.kind,
        phi: point.phi,
        alpha: plan.alpha,
        disks: combined.disks,
        intervals: combined.intervals,
        wall_seconds: started.elapsed().as_secs_f64(),
        collisions: combined.collisions,
        stop,
        temperature_ratio: combined.temperature_ratio,
        collision_frequency: combined.collision_frequency,
        enskog_collision_frequency: combined.enskog_collision_frequency,
        forces: combined.forces.clone(),
        pair_force,
        structure: point.structure.then(|| combined.structure.clone()),
        guard_firings: combined.guard_firings,
        seeds,
    })
}

/// Estimate the wall time of a full-mode plan from a short calibration run at each distinct packing fraction
/// (20 collisions per disk): returns seconds.
///
/// # Errors
/// As [`run_point`].
pub fn estimate_full_seconds(plan: &ValidationPlan) -> Result<f64> {
    let points = plan.points()?;
    let parallel = plan.replicas.min(rayon::current_num_threads()).max(1) as f64;
    let mut seconds = 0.0;
    for p in &points {
        let state = StatePoint::new(p.phi, plan.alpha)?;
        let settings = MdSettings {
            warmup: 20.0,
            ..MdSettings::default()
        };
        let mut sim = Simulation::new(&state, &p.configuration, &settings, plan.seed)?;
        let t = Instant::now();
        sim.warm_up();
        let collisions = sim.engine().counters().disk_collisions as f64;
        let rate = collisions / t.elapsed().as_secs_f64().max(1e-9);
        let per_interval = plan.tau * sim.engine().disk_count() as f64 / 2.0;
        let replica_intervals = plan.full_intervals.div_ceil(plan.replicas) as f64;
        // Replicas beyond the core count run one after another.
        let waves = (plan.replicas as f64 / parallel).ceil();
        seconds += waves * replica_intervals * per_interval / rate;
    }
    Ok(seconds)
}

/// Run every point of the plan. `on_point` is called after each point (e.g. to save it), so an interrupted
/// validation keeps what it measured.
///
/// # Errors
/// The first failing point, or an error from `on_point`.
pub fn run_plan(
    plan: &ValidationPlan,
    mode: Mode,
    progress: Progress<'_>,
    on_point: &mut dyn FnMut(&PointOutcome) -> Result<()>,
) -> Result<ValidationOutcome> {
    plan.validate()?;
    let started = Instant::now();
    let points = plan.points()?;
    let total_weight: f64 = points.iter().map(|p| p.weight).sum();
    let total = Duration::from_secs_f64(plan.quick_minutes * 60.0);
    let mut outcomes = Vec::new();
    let mut done_weight = 0.0;
    for (i, p) in points.iter().enumerate() {
        let share = match mode {
            Mode::Quick => p.weight / total_weight,
            Mode::Full => 1.0 / points.len() as f64,
        };
        let budget = total.mul_f64(p.weight / total_weight);
        let base = done_weight;
        let label = p.label.clone();
        let outcome = run_point(plan, p, i, mode, budget, &|f| {
            progress(base + share * f, &label)
        })?;
        done_weight += share;
        progress(done_weight, &p.label);
        on_point(&outcome)?;
        outcomes.push(outcome);
    }
    Ok(ValidationOutcome {
        mode,
        points: outcomes,
        wall_seconds: started.elapsed().as_secs_f64(),
    })
}
