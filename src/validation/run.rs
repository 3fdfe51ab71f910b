//! Running the MD side of a plan: replicas in parallel, adaptive stopping, per-point outcomes.

use super::plan::{Mode, PlanPoint, PointKind, ValidationPlan};
use crate::error::{Error, Result};
use crate::md::{
    ForceStatistics, IntervalRecord, MdSettings, Results, SeriesStatistics, Simulation, StopReason,
    StopRule, StructureFactors,
};
use crate::state_point::StatePoint;
use rayon::prelude::*;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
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
    /// The run was interrupted: what was measured up to its last checkpoint (a partial outcome).
    Interrupted,
}

impl std::fmt::Display for StopCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StopCause::SignResolved => "sign resolved at 3 sigma",
            StopCause::TargetError => "target error reached",
            StopCause::TimeBudget => "time budget",
            StopCause::IntervalLimit => "interval count reached",
            StopCause::Interrupted => "interrupted (partial, up to the last checkpoint)",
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

/// The per-interval pair estimator `F_AB = (f_B - f_A) . e_AB / 2` of a pair point's records (T_0/r).
fn pair_series(records: &[IntervalRecord], point: &PlanPoint) -> Vec<f64> {
    let intruders = point.configuration.intruders();
    let l = point.configuration.box_side();
    let dx = crate::geometry::minimum_image(intruders[1].center[0] - intruders[0].center[0], l);
    let dy = crate::geometry::minimum_image(intruders[1].center[1] - intruders[0].center[1], l);
    let d = dx.hypot(dy);
    let e = [dx / d, dy / d];
    records
        .iter()
        .map(|r| {
            0.5 * ((r.force[1][0] - r.force[0][0]) * e[0] + (r.force[1][1] - r.force[0][1]) * e[1])
        })
        .collect()
}

/// The watched quantity of a point (the pair estimator, `f_x` on A for a triple, none for an intruder-free run),
/// per replica from its records and combined in replica order.
fn target_statistics_of(
    records: &[&[IntervalRecord]],
    point: &PlanPoint,
) -> Option<SeriesStatistics> {
    let parts: Vec<SeriesStatistics> = records
        .iter()
        .map(|r| match point.kind {
            PointKind::Pair => Some(SeriesStatistics::of(&pair_series(r, point))),
            PointKind::TripleX | PointKind::TripleY => Some(SeriesStatistics::of(
                &r.iter().map(|r| r.force[0][0]).collect::<Vec<_>>(),
            )),
            PointKind::Bulk => None,
        })
        .collect::<Option<_>>()?;
    Some(SeriesStatistics::combine(&parts))
}

fn target_statistics(sims: &[Simulation], point: &PlanPoint) -> Option<SeriesStatistics> {
    let records: Vec<&[IntervalRecord]> = sims.iter().map(Simulation::records).collect();
    target_statistics_of(&records, point)
}

/// The files of a validation run folder `DIR`, so that an interrupted run loses nothing it measured and can be
/// continued (`grancasimir validate --resume DIR`):
/// * `DIR/points/<label>.json`: the outcome of a finished point;
/// * `DIR/points/<label>/replica-<k>.csv`: one row per interval of replica `k` ([`IntervalRecord::csv_row`]),
///   flushed after every chunk of intervals, kept when the point finishes;
/// * `DIR/points/<label>/replica-<k>.json`: the replica's complete simulation state (an MD checkpoint, at an
///   interval boundary), and `DIR/points/<label>/partial.json`: the point's outcome so far, both written every
///   `checkpoint_minutes` while the point runs and removed when it finishes.
///
/// A resumed point continues every replica from its checkpoint: in full mode it then gives bitwise the same
/// records as an uninterrupted run (rows of the CSV written after the last checkpoint are simulated again).
#[derive(Debug, Clone)]
pub struct RunFolder {
    dir: PathBuf,
    period: Duration,
}

impl RunFolder {
    /// The folder `dir`, checkpointing every `checkpoint_minutes` (0: after every chunk of intervals).
    pub fn new(dir: impl Into<PathBuf>, checkpoint_minutes: f64) -> Self {
        RunFolder {
            dir: dir.into(),
            // Any number: NaN and negative mean "every chunk", beyond `Duration` "never".
            period: Duration::try_from_secs_f64(checkpoint_minutes.max(0.0) * 60.0)
                .unwrap_or(Duration::MAX),
        }
    }

    /// Where the outcome of the finished point `label` is kept.
    pub fn finished_path(&self, label: &str) -> PathBuf {
        self.dir.join("points").join(format!("{label}.json"))
    }

    /// The folder of the running point `label` (interval CSVs, checkpoints, partial outcome).
    pub fn point_dir(&self, label: &str) -> PathBuf {
        self.dir.join("points").join(label)
    }

    fn replica_checkpoint(&self, label: &str, k: usize) -> PathBuf {
        self.point_dir(label).join(format!("replica-{k}.json"))
    }

    fn partial_path(&self, label: &str) -> PathBuf {
        self.point_dir(label).join("partial.json")
    }

    /// The outcome of point `label` if it finished.
    ///
    /// # Errors
    /// [`Error::Checkpoint`] if the file exists but cannot be read.
    pub fn load_finished(&self, label: &str) -> Result<Option<PointOutcome>> {
        let path = self.finished_path(label);
        if !path.exists() {
            return Ok(None);
        }
        crate::io::checkpoint::load_json(&path).map(Some)
    }

    /// The partial outcome of point `label` (up to its last checkpoint) if it was interrupted.
    ///
    /// # Errors
    /// [`Error::Checkpoint`] if the file exists but cannot be read.
    pub fn load_partial(&self, label: &str) -> Result<Option<PointOutcome>> {
        let path = self.partial_path(label);
        if !path.exists() {
            return Ok(None);
        }
        crate::io::checkpoint::load_json(&path).map(Some)
    }

    /// Save a finished point (atomically) and remove its checkpoints and partial outcome (the interval CSVs
    /// stay).
    ///
    /// # Errors
    /// [`Error::Io`] or [`Error::Checkpoint`] if a file cannot be written or removed.
    pub fn save_finished(&self, outcome: &PointOutcome) -> Result<()> {
        crate::io::checkpoint::save_json(&self.finished_path(&outcome.label), outcome)?;
        let mut stale = vec![self.partial_path(&outcome.label)];
        stale.extend((0..outcome.seeds.len()).map(|k| self.replica_checkpoint(&outcome.label, k)));
        for p in stale {
            if p.exists() {
                std::fs::remove_file(&p).map_err(|e| Error::io(&p, e))?;
            }
        }
        Ok(())
    }

    /// Checkpoint every replica of point `label` and its partial outcome.
    fn save_progress(
        &self,
        label: &str,
        sims: &[Simulation],
        partial: &PointOutcome,
    ) -> Result<()> {
        for (k, sim) in sims.iter().enumerate() {
            sim.save_checkpoint(&self.replica_checkpoint(label, k))?;
        }
        crate::io::checkpoint::save_json(&self.partial_path(label), partial)
    }

    /// The replicas of an interrupted point `label` and the wall time it had run (s), if every replica left a
    /// checkpoint; `None` if none did (the point starts afresh).
    ///
    /// # Errors
    /// [`Error::Checkpoint`] for an unreadable or invalid checkpoint, a checkpoint of another seed, or some
    /// replicas checkpointed and others not.
    fn load_progress(
        &self,
        label: &str,
        seeds: &[u64],
        digests: &[u64],
    ) -> Result<Option<(Vec<Simulation>, f64)>> {
        let paths: Vec<PathBuf> = (0..seeds.len())
            .map(|k| self.replica_checkpoint(label, k))
            .collect();
        let present = paths.iter().filter(|p| p.exists()).count();
        if present == 0 {
            return Ok(None);
        }
        if present < paths.len() {
            return Err(Error::Checkpoint {
                path: self.point_dir(label),
                message: format!(
                    "{present} of {} replica checkpoints present; remove the folder to restart the point",
                    paths.len()
                ),
            });
        }
        let mut sims = Vec::with_capacity(paths.len());
        for ((path, &seed), &digest) in paths.iter().zip(seeds).zip(digests) {
            let sim = Simulation::load_checkpoint_expecting(path, digest)?;
            if sim.seed() != seed {
                return Err(Error::Checkpoint {
                    path: path.clone(),
                    message: format!(
                        "checkpoint of seed {}, but the plan gives this replica seed {seed}",
                        sim.seed()
                    ),
                });
            }
            sims.push(sim);
        }
        let seconds = self
            .load_partial(label)?
            .map(|p| p.wall_seconds)
            .unwrap_or(0.0);
        if !(0.0..=crate::md::MINUTES_PER_YEAR * 60.0).contains(&seconds) {
            return Err(Error::Checkpoint {
                path: self.partial_path(label),
                message: format!("wall_seconds = {seconds} is not between 0 and a year"),
            });
        }
        Ok(Some((sims, seconds)))
    }

    /// Open the interval CSV of every replica of `label`, rewritten from the records the replicas hold.
    /// The per-interval forces logged for point `label`, all replicas in order: the intruder names and, per
    /// intruder, the `[F_x, F_y]` series (T_0/r). `None` if the point has no interval logs.
    ///
    /// # Errors
    /// A log that cannot be read or parsed.
    pub fn interval_forces(&self, label: &str) -> Result<Option<IntervalForces>> {
        let dir = self.point_dir(label);
        let mut logs: Vec<(usize, PathBuf)> = match std::fs::read_dir(&dir) {
            Ok(entries) => entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter_map(|path| {
                    let name = path.file_name()?.to_str()?;
                    let k = name.strip_prefix("replica-")?.strip_suffix(".csv")?;
                    Some((k.parse().ok()?, path.clone()))
                })
                .collect(),
            Err(_) => return Ok(None),
        };
        if logs.is_empty() {
            return Ok(None);
        }
        logs.sort();
        let mut names: Vec<String> = Vec::new();
        let mut forces: Vec<Vec<[f64; 2]>> = Vec::new();
        for (_, path) in logs {
            let mut reader = csv::ReaderBuilder::new()
                .comment(Some(b'#'))
                .from_path(&path)
                .map_err(|e| data_error(&path, e.to_string()))?;
            let header = reader
                .headers()
                .map_err(|e| data_error(&path, e.to_string()))?
                .clone();
            let columns: Vec<(String, usize, usize)> = header
                .iter()
                .enumerate()
                .filter_map(|(i, h)| {
                    // A column `F_x_<name>` whose pair `F_y_<name>` is also there (the record's own naming).
                    let name = h.strip_prefix("F_x_")?;
                    let [_, y] = IntervalRecord::force_columns(name);
                    let j = header.iter().position(|g| g == y)?;
                    Some((name.to_string(), i, j))
                })
                .collect();
            let these: Vec<String> = columns.iter().map(|c| c.0.clone()).collect();
            if names.is_empty() {
                names = these;
                forces = vec![Vec::new(); names.len()];
            } else if these != names {
                return Err(data_error(
                    &path,
                    format!("intruders {these:?} differ from the other replicas' {names:?}"),
                ));
            }
            for row in reader.records() {
                let row = row.map_err(|e| data_error(&path, e.to_string()))?;
                for (k, (_, i, j)) in columns.iter().enumerate() {
                    let value = |c: usize| -> Result<f64> {
                        row.get(c)
                            .and_then(|v| v.parse::<f64>().ok())
                            .ok_or_else(|| data_error(&path, format!("bad force in row {row:?}")))
                    };
                    forces[k].push([value(*i)?, value(*j)?]);
                }
            }
        }
        Ok(Some((names, forces)))
    }

    fn open_logs(&self, label: &str, sims: &[Simulation]) -> Result<Vec<IntervalLog>> {
        let dir = self.point_dir(label);
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        sims.iter()
            .enumerate()
            .map(|(k, sim)| IntervalLog::create(&dir.join(format!("replica-{k}.csv")), sim))
            .collect()
    }
}

fn data_error(path: &Path, message: impl Into<String>) -> Error {
    Error::DataFile {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Intruder names and, per intruder, the per-interval `[F_x, F_y]` series (T_0/r).
pub type IntervalForces = (Vec<String>, Vec<Vec<[f64; 2]>>);

/// The per-interval CSV of one replica, appended as intervals are measured.
pub(super) struct IntervalLog {
    path: PathBuf,
    file: std::io::BufWriter<std::fs::File>,
    written: usize,
}

impl IntervalLog {
    pub(super) fn create(path: &Path, sim: &Simulation) -> Result<Self> {
        let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
        let mut log = IntervalLog {
            path: path.to_path_buf(),
            file: std::io::BufWriter::new(file),
            written: 0,
        };
        let header = format!(
            "# grancasimir validate, seed {}, N = {}; forces on the intruders in T_0/r\n{}\n",
            sim.seed(),
            sim.engine().disk_count(),
            IntervalRecord::csv_header(sim.intruder_names())
        );
        log.file
            .write_all(header.as_bytes())
            .map_err(|e| Error::io(path, e))?;
        log.append(sim)?;
        Ok(log)
    }

    /// Write the records not yet written, and flush.
    pub(super) fn append(&mut self, sim: &Simulation) -> Result<()> {
        for r in &sim.records()[self.written..] {
            writeln!(self.file, "{}", r.csv_row()).map_err(|e| Error::io(&self.path, e))?;
        }
        self.written = sim.records().len();
        self.file.flush().map_err(|e| Error::io(&self.path, e))
    }
}

/// Run one point: `replicas` simulations in parallel, in chunks of intervals, until the stop rule fires.
///
/// Quick mode stops at the point's time `budget`, or earlier once at least `min_intervals` per replica resolve the
/// sign of the target at 3 sigma (or reach `target_error`). Full mode runs `full_intervals` intervals.
///
/// With a `folder`, the replicas continue from the point's checkpoints if it was interrupted, every interval is
/// logged to CSV as it is measured, and the replicas and the partial outcome are checkpointed every
/// `checkpoint_minutes` ([`RunFolder`]); the time already run counts against the quick-mode budget.
///
/// # Errors
/// An invalid state point, an impossible initial placement, an unreadable checkpoint, or a file that cannot be
/// written.
pub fn run_point(
    plan: &ValidationPlan,
    point: &PlanPoint,
    index: usize,
    mode: Mode,
    budget: Duration,
    progress: &(dyn Fn(f64) + Sync),
    folder: Option<&RunFolder>,
) -> Result<PointOutcome> {
    let started = Instant::now();
    let state = StatePoint::new(point.phi, plan.alpha)?;
    let settings = plan.md_settings(point.structure);
    let seeds: Vec<u64> = (0..plan.replicas)
        .map(|i| plan.replica_seed(index, i))
        .collect();
    let digests: Vec<u64> = seeds
        .iter()
        .map(|&s| Simulation::settings_digest_of(&state, &point.configuration, &settings, s))
        .collect();
    let resumed = match folder {
        Some(f) => f.load_progress(&point.label, &seeds, &digests)?,
        None => None,
    };
    let (mut sims, before) = match resumed {
        Some(found) => found,
        None => {
            let mut sims: Vec<Simulation> = seeds
                .iter()
                .map(|&s| Simulation::new(&state, &point.configuration, &settings, s))
                .collect::<Result<_>>()?;
            sims.par_iter_mut().for_each(|s| {
                s.warm_up();
            });
            (sims, 0.0)
        }
    };
    let elapsed = || Duration::from_secs_f64(before) + started.elapsed();
    let mut logs = match folder {
        Some(f) => Some(f.open_logs(&point.label, &sims)?),
        None => None,
    };
    let mut last_save = Instant::now();
    let per_replica_limit = match mode {
        Mode::Quick => usize::MAX,
        Mode::Full => plan.intervals_per_replica(),
    };
    let chunk = 5usize;
    let stop = loop {
        // Replicas resumed from checkpoints written one after another may hold different counts.
        let done = sims.iter().map(|s| s.records().len()).min().unwrap_or(0);
        if done >= per_replica_limit {
            break StopCause::IntervalLimit;
        }
        sims.par_iter_mut().for_each(|s| {
            let n = chunk.min(per_replica_limit.saturating_sub(s.records().len()));
            for _ in 0..n {
                s.run_interval();
            }
        });
        if let Some(logs) = logs.as_mut() {
            for (log, sim) in logs.iter_mut().zip(&sims) {
                log.append(sim)?;
            }
        }
        if let Some(f) = folder {
            if last_save.elapsed() >= f.period {
                let partial = outcome(
                    plan,
                    point,
                    &sims,
                    &seeds,
                    StopCause::Interrupted,
                    elapsed(),
                )?;
                f.save_progress(&point.label, &sims, &partial)?;
                last_save = Instant::now();
            }
        }
        let done = sims.iter().map(|s| s.records().len()).min().unwrap_or(0);
        match mode {
            Mode::Quick => {
                let elapsed = elapsed();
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
    outcome(plan, point, &sims, &seeds, stop, elapsed())
}

/// The outcome of a point from its replicas.
fn outcome(
    plan: &ValidationPlan,
    point: &PlanPoint,
    sims: &[Simulation],
    seeds: &[u64],
    stop: StopCause,
    elapsed: Duration,
) -> Result<PointOutcome> {
    let results: Vec<Results> = sims.iter().map(Simulation::results).collect();
    let records: Vec<&[IntervalRecord]> = sims.iter().map(Simulation::records).collect();
    outcome_of(plan, point, &results, &records, seeds, stop, elapsed)
}

/// The outcome of a point from each replica's results and interval records, combined in the order given (replica
/// order): the one place where replicas are combined, so that a point merged from shards
/// ([`super::shard`]) has bitwise the statistics of a single-process run of the same replicas.
///
/// # Errors
/// No replicas, or replicas with different intruders.
pub(super) fn outcome_of(
    plan: &ValidationPlan,
    point: &PlanPoint,
    results: &[Results],
    records: &[&[IntervalRecord]],
    seeds: &[u64],
    stop: StopCause,
    elapsed: Duration,
) -> Result<PointOutcome> {
    let combined = Results::combine(results)?;
    let pair_force = if point.kind == PointKind::Pair {
        target_statistics_of(records, point)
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
        wall_seconds: elapsed.as_secs_f64(),
        collisions: combined.collisions,
        stop,
        temperature_ratio: combined.temperature_ratio,
        collision_frequency: combined.collision_frequency,
        enskog_collision_frequency: combined.enskog_collision_frequency,
        forces: combined.forces.clone(),
        pair_force,
        structure: point.structure.then(|| combined.structure.clone()),
        guard_firings: combined.guard_firings,
        seeds: seeds.to_vec(),
    })
}

/// Check every point of a plan before anything is written: its state point, and that its disks can be placed
/// (one replica set up and dropped).
///
/// # Errors
/// The first point that cannot run, named by its label.
pub fn preflight(plan: &ValidationPlan) -> Result<()> {
    plan.validate()?;
    for p in plan.points()? {
        let label = |e: Error| Error::invalid(format!("point {}", p.label), e.to_string());
        let state = StatePoint::new(p.phi, plan.alpha).map_err(label)?;
        Simulation::new(
            &state,
            &p.configuration,
            &plan.md_settings(p.structure),
            plan.seed,
        )
        .map_err(label)?;
    }
    Ok(())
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
            ..plan.md_settings(false)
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

/// Run every point of the plan. With a `folder` ([`RunFolder`]), each point is saved when it finishes, points
/// found finished there are taken as they are, and an interrupted point continues from its checkpoints: an
/// interrupted validation keeps what it measured and `grancasimir validate --resume DIR` continues it.
///
/// # Errors
/// The first failing point, or a file that cannot be read or written.
pub fn run_plan(
    plan: &ValidationPlan,
    mode: Mode,
    progress: Progress<'_>,
    folder: Option<&RunFolder>,
) -> Result<ValidationOutcome> {
    plan.validate()?;
    let started = Instant::now();
    let points = plan.points()?;
    let total_weight: f64 = points.iter().map(|p| p.weight).sum();
    // Validated: 0 < quick_minutes <= a year.
    let total = Duration::try_from_secs_f64(plan.quick_minutes * 60.0).unwrap_or(Duration::MAX);
    let mut outcomes = Vec::new();
    let mut done_weight = 0.0;
    for (i, p) in points.iter().enumerate() {
        let share = match mode {
            Mode::Quick => p.weight / total_weight,
            Mode::Full => 1.0 / points.len() as f64,
        };
        let finished = match folder {
            Some(f) => f.load_finished(&p.label)?,
            None => None,
        };
        let outcome = match finished {
            Some(o) => o,
            None => {
                let budget = total.mul_f64(p.weight / total_weight);
                let base = done_weight;
                let label = p.label.clone();
                let o = run_point(
                    plan,
                    p,
                    i,
                    mode,
                    budget,
                    &|f| progress(base + share * f, &label),
                    folder,
                )?;
                if let Some(f) = folder {
                    f.save_finished(&o)?;
                }
                o
            }
        };
        done_weight += share;
        progress(done_weight, &p.label);
        outcomes.push(outcome);
    }
    Ok(ValidationOutcome {
        mode,
        points: outcomes,
        wall_seconds: started.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interval_logs_are_read_back_per_intruder_and_a_bad_row_is_named() {
        let dir = std::env::temp_dir().join(format!("gc-logs-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let folder = RunFolder::new(&dir, 0.0);
        assert!(folder.interval_forces("p").unwrap().is_none());
        let point = folder.point_dir("p");
        std::fs::create_dir_all(&point).unwrap();
        let header = "interval,F_x_A,F_y_A,F_x_B,F_y_B,T_s_over_T_0";
        std::fs::write(
            point.join("replica-1.csv"),
            format!("# second\n{header}\n0,5,6,7,8,1\n"),
        )
        .unwrap();
        std::fs::write(
            point.join("replica-0.csv"),
            format!("# first\n{header}\n0,1,2,3,4,1\n1,-1,-2,-3,-4,1\n"),
        )
        .unwrap();
        let (names, forces) = folder.interval_forces("p").unwrap().unwrap();
        assert_eq!(names, ["A", "B"]);
        assert_eq!(forces[0], [[1.0, 2.0], [-1.0, -2.0], [5.0, 6.0]]);
        assert_eq!(forces[1], [[3.0, 4.0], [-3.0, -4.0], [7.0, 8.0]]);
        std::fs::write(
            point.join("replica-2.csv"),
            format!("{header}\n0,x,2,3,4,1\n"),
        )
        .unwrap();
        let e = folder.interval_forces("p").unwrap_err().to_string();
        assert!(
            e.contains("replica-2.csv") && e.contains("bad force"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
