//! Merging the finished shards of a sharded run into the outcome of a single-process run of the same
//! replicas, and where each shard stands.

use super::{
    check_result, digest_hex, units, ReplicaResult, ReplicaUnit, ShardManifest, ShardSpec,
    ShardedFolder,
};
use crate::error::{Error, Result};
use crate::io::folder::RunLock;
use crate::md::{IntervalRecord, Results, Simulation};
use crate::state_point::StatePoint;
use crate::validation::plan::{PlanPoint, ValidationPlan};
use crate::validation::run::{outcome_of, PointOutcome, StopCause, ValidationOutcome};
use crate::validation::Mode;
use std::path::{Path, PathBuf};
use std::time::Duration;
/// Where a shard stands.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ShardState {
    /// Every replica of the shard finished.
    Finished,
    /// A live process on this machine holds the shard's lock.
    Running {
        /// The process.
        pid: u32,
    },
    /// Started, not finished, not running here (interrupted, or running on another machine).
    Unfinished,
    /// No folder: never started.
    Missing,
}

/// A shard and how many of its replicas finished.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShardStatus {
    /// `K`.
    pub shard: usize,
    /// Where it stands.
    pub state: ShardState,
    /// Replicas finished.
    pub finished: usize,
    /// Replicas of the shard.
    pub replicas: usize,
}

impl std::fmt::Display for ShardStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let state = match self.state {
            ShardState::Finished => "finished".to_string(),
            ShardState::Running { pid } => format!("running (process {pid})"),
            ShardState::Unfinished => {
                "unfinished (interrupted, or running on another machine)".to_string()
            }
            ShardState::Missing => "missing (never started)".to_string(),
        };
        write!(
            f,
            "shard {}: {state}, {} of {} replicas finished",
            self.shard, self.finished, self.replicas
        )
    }
}

/// A merged sharded run.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The plan of the run folder.
    pub plan: ValidationPlan,
    /// The points with at least one finished replica, in plan order (stop cause `IntervalLimit` when every
    /// replica finished, `Interrupted` for a point merged from some of its replicas).
    pub outcome: ValidationOutcome,
    /// Every shard `1..=N`.
    pub shards: Vec<ShardStatus>,
    /// The interval log of every merged replica: `(label, replica, path in its shard)`.
    pub logs: Vec<(String, usize, PathBuf)>,
}

impl Merged {
    /// Whether every replica of the plan finished.
    pub fn complete(&self) -> bool {
        self.shards.iter().all(|s| s.state == ShardState::Finished)
    }
}

/// Merge the finished shards of the sharded run `folder` (module docs). Reads only.
///
/// # Errors
/// Not a sharded run folder, no shards, shards of two plans or of another plan than the folder's (named),
/// shards of different splits, shards run by another binary commit than this one, an unreadable or foreign
/// replica file.
pub fn merge(folder: &ShardedFolder) -> Result<Merged> {
    let plan = folder.load_plan("--merge")?;
    let dir = folder.dir();
    let manifests = folder.manifests()?;
    if manifests.is_empty() {
        return Err(Error::invalid(
            "--merge",
            format!(
                "{}: no shards to merge (no {}/shards/K/shard.json; shards are run with `validate --resume {} \
                 --shard K/N`)",
                dir.display(),
                dir.display(),
                dir.display()
            ),
        ));
    }
    let count = check_manifests(dir, &plan, &manifests)?;
    let all = units(&plan)?;
    ShardSpec { index: 1, count }.check_units(all.len(), "--merge")?;
    let points = plan.points()?;
    let finished = finished_replicas(folder, &plan, &points, &all, count)?;
    let shards = statuses(folder, &finished);
    let (outcomes, logs) = merged_points(folder, &plan, &points, &finished.found, count)?;
    let wall_seconds = outcomes.iter().map(|p| p.wall_seconds).sum();
    Ok(Merged {
        plan,
        outcome: ValidationOutcome {
            mode: Mode::Full,
            points: outcomes,
            wall_seconds,
        },
        shards,
        logs,
    })
}

/// Check that the shards' manifests belong together and to `plan`: one plan, the folder's, one split, this
/// binary's commit. Returns the number of shards `N`.
fn check_manifests(
    dir: &Path,
    plan: &ValidationPlan,
    manifests: &[ShardManifest],
) -> Result<usize> {
    let mut plans: Vec<(String, Vec<usize>)> = Vec::new();
    for m in manifests {
        match plans.iter_mut().find(|(d, _)| *d == m.plan_digest) {
            Some((_, shards)) => shards.push(m.shard),
            None => plans.push((m.plan_digest.clone(), vec![m.shard])),
        }
    }
    let list = |shards: &[usize]| {
        shards
            .iter()
            .map(usize::to_string)
            .collect::<Vec<_>>()
            .join(", ")
    };
    if plans.len() > 1 {
        let groups: Vec<String> = plans
            .iter()
            .map(|(d, s)| format!("shards {} (plan digest {d})", list(s)))
            .collect();
        return Err(Error::invalid(
            "--merge",
            format!(
                "{} holds shards of {} plans: {}; a merge combines the shards of one plan only",
                dir.display(),
                plans.len(),
                groups.join(" and ")
            ),
        ));
    }
    let want = digest_hex(plan.digest());
    if plans[0].0 != want {
        return Err(Error::invalid(
            "--merge",
            format!(
                "shards {} of {} are of another plan (plan digest {}) than the folder's plan.toml ({want})",
                list(&plans[0].1),
                dir.display(),
                plans[0].0
            ),
        ));
    }
    let count = manifests[0].shards;
    if let Some(m) = manifests.iter().find(|m| m.shards != count) {
        return Err(Error::invalid(
            "--merge",
            format!(
                "{}: shard {} is {}/{} but shard {} is {}/{count}; the shards of one folder share N",
                dir.display(),
                m.shard,
                m.shard,
                m.shards,
                manifests[0].shard,
                manifests[0].shard
            ),
        ));
    }
    if let Some(m) = manifests.iter().find(|m| m.commit != crate::BUILD_COMMIT) {
        return Err(Error::invalid(
            "--merge",
            format!(
                "shard {} of {} was run by the binary of commit {}, this binary is commit {}: merge with the \
                 binary that ran the shards (a merge only combines trajectories of one code)",
                m.shard,
                dir.display(),
                m.commit,
                crate::BUILD_COMMIT
            ),
        ));
    }
    Ok(count)
}

/// The finished replicas found in the shards, by point and replica, and per shard how many finished and how many
/// it was assigned (indexed by `K`, from 1).
struct Finished {
    found: Vec<Vec<Option<ReplicaResult>>>,
    finished: Vec<usize>,
    assigned: Vec<usize>,
}

/// Read every finished replica of the plan's units from its shard, checked against the plan.
fn finished_replicas(
    folder: &ShardedFolder,
    plan: &ValidationPlan,
    points: &[PlanPoint],
    all: &[ReplicaUnit],
    count: usize,
) -> Result<Finished> {
    let mut found: Vec<Vec<Option<ReplicaResult>>> = vec![vec![None; plan.replicas]; points.len()];
    let mut finished = vec![0usize; count + 1];
    let mut assigned = vec![0usize; count + 1];
    for (u, unit) in all.iter().enumerate() {
        let k = ShardSpec::of_unit(u, count);
        assigned[k] += 1;
        let path = folder.replica_path(k, &unit.label, unit.replica, ".done.json");
        if !path.exists() {
            continue;
        }
        let point = &points[unit.point_index];
        let seed = plan.replica_seed(unit.point_index, unit.replica);
        let state = StatePoint::new(point.phi, plan.alpha)?;
        let digest = Simulation::settings_digest_of(
            &state,
            &point.configuration,
            &plan.md_settings(point.structure),
            seed,
        );
        let r: ReplicaResult = crate::io::checkpoint::load_json(&path)?;
        check_result(&path, &r, &unit.label, unit.replica, seed, digest)?;
        if r.records.len() != plan.intervals_per_replica() {
            return Err(Error::Checkpoint {
                path,
                message: format!(
                    "{} intervals, the plan gives each replica {}",
                    r.records.len(),
                    plan.intervals_per_replica()
                ),
            });
        }
        finished[k] += 1;
        found[unit.point_index][unit.replica] = Some(r);
    }
    Ok(Finished {
        found,
        finished,
        assigned,
    })
}

/// Where every shard `1..=N` stands.
fn statuses(folder: &ShardedFolder, f: &Finished) -> Vec<ShardStatus> {
    let (finished, assigned) = (&f.finished, &f.assigned);
    let count = finished.len() - 1;
    (1..=count)
        .map(|k| {
            let sdir = folder.shard_dir(k);
            let state = if finished[k] == assigned[k] {
                ShardState::Finished
            } else if !sdir.exists() {
                ShardState::Missing
            } else {
                match RunLock::check_free(&sdir) {
                    Err(Error::Locked { pid, .. }) => ShardState::Running { pid },
                    _ => ShardState::Unfinished,
                }
            };
            ShardStatus {
                shard: k,
                state,
                finished: finished[k],
                replicas: assigned[k],
            }
        })
        .collect()
}

/// The outcome of every point with at least one finished replica (its replicas combined in replica order), and
/// the interval log of every merged replica.
#[allow(clippy::type_complexity)]
fn merged_points(
    folder: &ShardedFolder,
    plan: &ValidationPlan,
    points: &[PlanPoint],
    found: &[Vec<Option<ReplicaResult>>],
    count: usize,
) -> Result<(Vec<PointOutcome>, Vec<(String, usize, PathBuf)>)> {
    let mut outcomes: Vec<PointOutcome> = Vec::new();
    let mut logs = Vec::new();
    for (j, point) in points.iter().enumerate() {
        let present: Vec<&ReplicaResult> = found[j].iter().flatten().collect();
        if present.is_empty() {
            continue;
        }
        let results: Vec<Results> = present.iter().map(|r| r.results.clone()).collect();
        let records: Vec<&[IntervalRecord]> =
            present.iter().map(|r| r.records.as_slice()).collect();
        let seeds: Vec<u64> = present.iter().map(|r| r.seed).collect();
        let stop = if present.len() == plan.replicas {
            StopCause::IntervalLimit
        } else {
            StopCause::Interrupted
        };
        let wall = present.iter().map(|r| r.wall_seconds).fold(0.0, f64::max);
        outcomes.push(outcome_of(
            plan,
            point,
            &results,
            &records,
            &seeds,
            stop,
            Duration::try_from_secs_f64(wall).unwrap_or_default(),
        )?);
        for r in present {
            let u = j * plan.replicas + r.replica;
            logs.push((
                point.label.clone(),
                r.replica,
                folder.replica_log(ShardSpec::of_unit(u, count), &point.label, r.replica),
            ));
        }
    }
    Ok((outcomes, logs))
}
