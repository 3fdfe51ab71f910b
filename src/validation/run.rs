//! Running the MD side of a plan: replicas in parallel, adaptive stopping, per-point outcomes.

use super::plan::{Mode, PlanPoint, PointKind, ValidationPlan};
use crate::error::{Error, Result};
use crate::md::{
    ForceStatistics, IntervalRecord, MdSettings, Results, SeriesStatistics, Simulation,
    StructureFactors,
};
use crate::state_point::StatePoint;
use crate::study::replica::{load_checkpoint, log_columns, ReplicaHooks, ReplicaSet, StopRule};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The first lines of a `validate` replica's interval log: seed, disk count, units, then the columns.
pub fn validate_log_header(sim: &Simulation) -> String {
    format!(
        "# grancasimir validate, seed {}, N = {}; forces on the intruders in T_0/r\n{}\n",
        sim.seed(),
        sim.engine().disk_count(),
        log_columns(sim)
    )
}

pub use crate::study::replica::StopCause;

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
            crate::io::fs::remove_file(&p)?;
        }
        Ok(())
    }

    /// The checkpoint paths of the replicas of point `label`.
    fn replica_checkpoints(&self, label: &str, replicas: usize) -> Vec<PathBuf> {
        (0..replicas)
            .map(|k| self.replica_checkpoint(label, k))
            .collect()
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
        let paths = self.replica_checkpoints(label, seeds.len());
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
            sims.push(load_checkpoint(path, seed, digest)?);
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

    /// The per-interval forces logged for point `label`, all replicas in order: the intruder names and, per
    /// intruder, the `[F_x, F_y]` series (T_0/r). `None` if the point has no interval logs.
    ///
    /// # Errors
    /// A log that cannot be read or parsed.
    pub fn interval_forces(&self, label: &str) -> Result<Option<IntervalForces>> {
        let dir = self.point_dir(label);
        let mut logs: Vec<(usize, PathBuf)> = match crate::io::fs::read_dir(&dir) {
            Ok(entries) => entries
                .into_iter()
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

    /// The interval CSVs of the replicas of point `label` (its folder created).
    fn log_paths(&self, label: &str, replicas: usize) -> Result<Vec<PathBuf>> {
        let dir = self.point_dir(label);
        crate::io::fs::create_dir_all(&dir)?;
        Ok((0..replicas)
            .map(|k| dir.join(format!("replica-{k}.csv")))
            .collect())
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
    let (mut set, fresh) = match resumed {
        Some((sims, before)) => (ReplicaSet::new(sims).with_time_before(before), false),
        None => {
            let sims: Vec<Simulation> = seeds
                .iter()
                .map(|&s| Simulation::new(&state, &point.configuration, &settings, s))
                .collect::<Result<_>>()?;
            (ReplicaSet::new(sims), true)
        }
    };
    set = set.with_chunk(5);
    if fresh {
        set.warm_up(false)?;
    }
    if let Some(f) = folder {
        let period = f.period;
        set = set
            .with_checkpoints(f.replica_checkpoints(&point.label, seeds.len()), period)
            .with_logs(
                &f.log_paths(&point.label, seeds.len())?,
                validate_log_header,
            )?;
    }
    let rule = match mode {
        Mode::Quick => StopRule {
            max_intervals: usize::MAX,
            min_intervals: plan.min_intervals,
            resolve_sign_at: Some(3.0),
            target_error: (plan.target_error > 0.0).then_some(plan.target_error),
            time_budget: Some(budget),
        },
        Mode::Full => StopRule::intervals(plan.intervals_per_replica()),
    };
    let mut hooks = PointHooks {
        plan,
        point,
        seeds: &seeds,
        folder,
        progress,
        rule: &rule,
        mode,
    };
    let stop = set.run(&rule, &mut hooks)?;
    outcome(plan, point, set.sims(), &seeds, stop, set.elapsed())
}

/// What a validation point adds to the replica runner: its partial outcome beside the checkpoints, its
/// progress, and its watched quantity (the pair force, `f_x` on A for a triple).
struct PointHooks<'a> {
    plan: &'a ValidationPlan,
    point: &'a PlanPoint,
    seeds: &'a [u64],
    folder: Option<&'a RunFolder>,
    progress: &'a (dyn Fn(f64) + Sync),
    rule: &'a StopRule,
    mode: Mode,
}

impl ReplicaHooks for PointHooks<'_> {
    fn round(&mut self, set: &ReplicaSet, _ran: u64) -> Result<()> {
        let fraction = match (self.mode, self.rule.time_budget) {
            (Mode::Quick, Some(budget)) => {
                (set.elapsed().as_secs_f64() / budget.as_secs_f64()).min(1.0)
            }
            _ => set.done() as f64 / self.rule.max_intervals as f64,
        };
        (self.progress)(fraction);
        Ok(())
    }

    fn checkpointed(&mut self, set: &ReplicaSet) -> Result<()> {
        let Some(f) = self.folder else {
            return Ok(());
        };
        let partial = outcome(
            self.plan,
            self.point,
            set.sims(),
            self.seeds,
            StopCause::Interrupted,
            set.elapsed(),
        )?;
        crate::io::checkpoint::save_json(&f.partial_path(&self.point.label), &partial)
    }

    fn watched(&self, set: &ReplicaSet) -> Vec<SeriesStatistics> {
        target_statistics(set.sims(), self.point)
            .into_iter()
            .collect()
    }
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
        let _ = crate::io::fs::remove_dir_all(&dir);
        let folder = RunFolder::new(&dir, 0.0);
        assert!(folder.interval_forces("p").unwrap().is_none());
        let point = folder.point_dir("p");
        crate::io::fs::create_dir_all(&point).unwrap();
        let header = "interval,F_x_A,F_y_A,F_x_B,F_y_B,T_s_over_T_0";
        crate::io::fs::write(
            &point.join("replica-1.csv"),
            format!("# second\n{header}\n0,5,6,7,8,1\n"),
        )
        .unwrap();
        crate::io::fs::write(
            &point.join("replica-0.csv"),
            format!("# first\n{header}\n0,1,2,3,4,1\n1,-1,-2,-3,-4,1\n"),
        )
        .unwrap();
        let (names, forces) = folder.interval_forces("p").unwrap().unwrap();
        assert_eq!(names, ["A", "B"]);
        assert_eq!(forces[0], [[1.0, 2.0], [-1.0, -2.0], [5.0, 6.0]]);
        assert_eq!(forces[1], [[3.0, 4.0], [-3.0, -4.0], [7.0, 8.0]]);
        crate::io::fs::write(
            &point.join("replica-2.csv"),
            format!("{header}\n0,x,2,3,4,1\n"),
        )
        .unwrap();
        let e = folder.interval_forces("p").unwrap_err().to_string();
        assert!(
            e.contains("replica-2.csv") && e.contains("bad force"),
            "{e}"
        );
        let _ = crate::io::fs::remove_dir_all(&dir);
    }
}
