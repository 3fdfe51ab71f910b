//! Sharded validation runs: a full-mode plan split by replica over independent processes (the tasks of a Slurm
//! job array, a shell loop, any scheduler), and the merge of the finished shards into the outcome a
//! single-process run of the same replicas gives, with bitwise the same statistics.
//!
//! * **Units.** The work of a plan is its replicas: replica `i` of point `j` ([`ValidationPlan::points`] order),
//!   seed `seed + 1000 j + i` as in a single-process run ([`ValidationPlan::replica_seed`]), so that which shard
//!   runs a replica never changes its trajectory. The units are numbered point by point, replica by replica;
//!   shard `K` of `N` (numbered from 1, as the tasks of `sbatch --array=1-N`) runs the units `u` with
//!   `u mod N = K - 1`.
//! * **Mode.** Only full mode splits: quick mode stops a point on the combined error of all its replicas and on
//!   the wall clock, which couples the replicas. Every replica runs `full_intervals / replicas` intervals
//!   (rounded up), as in a single-process full run.
//! * **Folders.** The sharded run folder `DIR` holds `plan.toml`, `mode` and a marker of command
//!   `validate-sharded`; shard `K` writes only into `DIR/shards/K/`: `shard.json` ([`ShardManifest`]: `K`, `N`,
//!   the plan's digest, the binary's commit), and per replica `points/<label>/replica-<i>.csv` (the interval
//!   log), `replica-<i>.json` (its checkpoint while it runs) and `replica-<i>.done.json` ([`ReplicaResult`], when
//!   it finished). A shard is locked while it runs and continues from its checkpoints (bitwise the same records).
//! * **Merge** ([`merge`]). Reads every finished replica and combines each point's replicas in replica order
//!   with the single-process code ([`super::run`]'s `outcome_of`), whichever shard ran them; it refuses shards of
//!   another plan or another binary commit, says which shards are missing, running or unfinished, and never
//!   writes into `DIR/shards/`.

use super::plan::{PlanPoint, ValidationPlan};
use super::run::{outcome_of, IntervalLog, PointOutcome, StopCause, ValidationOutcome};
use super::Mode;
use crate::error::{Error, Result};
use crate::io::folder::{read_marker, Marker, RunLock, MARKER};
use crate::md::{IntervalRecord, Results, Simulation};
use crate::state_point::StatePoint;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The marker command of a sharded run folder `DIR`.
pub const SHARDED_COMMAND: &str = "validate-sharded";
/// The marker command of a shard folder `DIR/shards/K`.
pub const SHARD_COMMAND: &str = "validate-shard";
/// The format tag of [`ShardManifest`].
pub const MANIFEST_FORMAT: &str = "grancasimir-shard-1";

/// Shard `index` of `count`, numbered from 1 (`--shard K/N`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShardSpec {
    /// `K`, from 1 to `count`.
    pub index: usize,
    /// `N`, the number of shards.
    pub count: usize,
}

impl ShardSpec {
    /// Parse `K/N` (the value of `--shard`), with `1 <= K <= N`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `--shard`, the value and the valid range.
    pub fn parse(text: &str) -> Result<Self> {
        let bad = |why: String| {
            Error::invalid(
                "--shard",
                format!(
                    "{text:?}: {why}; expected K/N with 1 <= K <= N (shards are numbered from 1, as the tasks \
                     $SLURM_ARRAY_TASK_ID of a job array --array=1-N)"
                ),
            )
        };
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| bad("not of the form K/N".into()))?;
        let number = |s: &str, what: &str| -> Result<usize> {
            s.trim()
                .parse::<usize>()
                .map_err(|_| bad(format!("{what} = {s:?} is not a whole number")))
        };
        let (index, count) = (number(k, "K")?, number(n, "N")?);
        if count == 0 {
            return Err(bad("N = 0 shards".into()));
        }
        if index == 0 || index > count {
            return Err(bad(format!("K = {index} is outside 1..={count}")));
        }
        Ok(ShardSpec { index, count })
    }

    /// Check `N` against the replicas of the plan in all (`units`): at most one shard per replica.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `flag` (`--shard` or `--shards`).
    pub fn check_units(&self, units: usize, flag: &str) -> Result<()> {
        if self.count > units {
            return Err(Error::invalid(
                flag,
                format!(
                    "{} shards, but the plan has {units} replicas in all (points x replicas), the unit a shard \
                     runs: expected 1 <= N <= {units}",
                    self.count
                ),
            ));
        }
        Ok(())
    }

    /// Whether unit number `unit` belongs to this shard.
    pub fn owns(&self, unit: usize) -> bool {
        unit % self.count == self.index - 1
    }

    /// The shard (from 1) of unit number `unit` among `count` shards.
    pub fn of_unit(unit: usize, count: usize) -> usize {
        unit % count + 1
    }
}

/// One replica of one point of a plan: the unit of work of a shard.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReplicaUnit {
    /// Position of the point in [`ValidationPlan::points`].
    pub point_index: usize,
    /// Replica number within the point, from 0.
    pub replica: usize,
    /// The point's label.
    pub label: String,
}

/// Every replica of the plan, point by point, replica by replica (the unit numbering of the module docs).
///
/// # Errors
/// An invalid plan geometry.
pub fn units(plan: &ValidationPlan) -> Result<Vec<ReplicaUnit>> {
    Ok(plan
        .points()?
        .iter()
        .enumerate()
        .flat_map(|(j, p)| {
            (0..plan.replicas).map(move |i| ReplicaUnit {
                point_index: j,
                replica: i,
                label: p.label.clone(),
            })
        })
        .collect())
}

/// `DIR/shards/K/shard.json`: which split, which plan and which binary a shard belongs to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardManifest {
    /// [`MANIFEST_FORMAT`].
    pub format: String,
    /// `K`.
    pub shard: usize,
    /// `N`.
    pub shards: usize,
    /// Digest of the plan ([`ValidationPlan::digest`], hex).
    pub plan_digest: String,
    /// Commit of the binary that runs the shard ([`crate::BUILD_COMMIT`]).
    pub commit: String,
    /// The shard's replicas as `(label, replica)`.
    pub replicas: Vec<(String, usize)>,
}

/// A finished replica: its results and interval records, exactly (JSON with exact float round trip).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ReplicaResult {
    /// The point's label.
    pub label: String,
    /// Replica number within the point.
    pub replica: usize,
    /// Its seed.
    pub seed: u64,
    /// Its settings digest ([`Simulation::settings_digest_of`], hex).
    pub settings_digest: String,
    /// Commit of the binary that ran it.
    pub commit: String,
    /// Wall time the replica ran, over all its resumes (s).
    pub wall_seconds: f64,
    /// Statistics of its intervals ([`Simulation::results`]).
    pub results: Results,
    /// Its intervals.
    pub records: Vec<IntervalRecord>,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct ReplicaProgress {
    wall_seconds: f64,
}

/// The folders of a sharded run `DIR` (module docs).
#[derive(Debug, Clone)]
pub struct ShardedFolder {
    dir: PathBuf,
}

fn digest_hex(d: u64) -> String {
    format!("{d:016x}")
}

impl ShardedFolder {
    /// The sharded run folder `dir`.
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        ShardedFolder { dir: dir.into() }
    }

    /// `DIR`.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// `DIR/shards/K`.
    pub fn shard_dir(&self, shard: usize) -> PathBuf {
        self.dir.join("shards").join(shard.to_string())
    }

    fn replica_path(&self, shard: usize, label: &str, replica: usize, suffix: &str) -> PathBuf {
        self.shard_dir(shard)
            .join("points")
            .join(label)
            .join(format!("replica-{replica}{suffix}"))
    }

    /// The interval log of a replica in its shard.
    pub fn replica_log(&self, shard: usize, label: &str, replica: usize) -> PathBuf {
        self.replica_path(shard, label, replica, ".csv")
    }

    /// Set up `DIR` for `plan`, or check that it was set up for it: a new folder gets `plan.toml`, `mode` and
    /// its marker (written last, so that a folder with a marker is complete); an existing one must be a sharded
    /// run folder of the same plan.
    ///
    /// # Errors
    /// [`Error::ForeignFolder`] for a folder grancasimir did not write; [`Error::InvalidParameter`] naming `--out`
    /// for a run folder of another kind, `--plan` for a folder of another plan; [`Error::Io`].
    pub fn prepare(&self, plan: &ValidationPlan) -> Result<()> {
        let dir = &self.dir;
        let parent = crate::io::atomic::parent_of(dir);
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        match std::fs::create_dir(dir) {
            Ok(()) => {
                crate::io::folder::write_result(&dir.join("plan.toml"), &plan.to_toml())?;
                crate::io::folder::write_result(&dir.join("mode"), "full\n")?;
                let marker = Marker {
                    command: SHARDED_COMMAND.into(),
                    version: env!("CARGO_PKG_VERSION").into(),
                    settings_digest: Some(digest_hex(plan.digest())),
                    replaces: None,
                };
                crate::io::checkpoint::save_json(&dir.join(MARKER), &marker)?;
                return Ok(());
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => return Err(Error::io(dir, e)),
        }
        // Another shard may be setting the folder up this very moment: give it a few seconds.
        let mut marker = read_marker(dir)?;
        for _ in 0..50 {
            if marker.is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(100));
            marker = read_marker(dir)?;
        }
        let Some(marker) = marker else {
            return Err(Error::ForeignFolder {
                path: dir.clone(),
                reason: format!("it has no {MARKER} marker, so grancasimir did not write it"),
            });
        };
        if marker.command != SHARDED_COMMAND {
            return Err(Error::invalid(
                "--out",
                format!(
                    "{} is a run folder of `{}`, not a sharded validation (`validate --shard` or --slurm); choose \
                     another --out",
                    dir.display(),
                    marker.command
                ),
            ));
        }
        let want = digest_hex(plan.digest());
        if marker.settings_digest.as_deref() != Some(want.as_str()) {
            return Err(Error::invalid(
                "--plan",
                format!(
                    "{} holds a sharded run of another plan (plan digest {}, this plan {want}); shards of one \
                     folder must share their plan: choose another --out",
                    dir.display(),
                    marker.settings_digest.as_deref().unwrap_or("none")
                ),
            ));
        }
        Ok(())
    }

    /// The plan of an existing sharded run folder, checked against the digest its marker recorded.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `flag` for a folder that is not a sharded run folder;
    /// [`Error::Config`] for an unreadable or edited `plan.toml`.
    pub fn load_plan(&self, flag: &str) -> Result<ValidationPlan> {
        let dir = &self.dir;
        let plan_path = dir.join("plan.toml");
        let marker = read_marker(dir)?;
        match &marker {
            Some(m) if m.command == SHARDED_COMMAND => {}
            other => {
                return Err(Error::invalid(
                    flag,
                    format!(
                        "{} is not a sharded validation folder ({}); it is made by `validate --plan P --out DIR \
                         --shard K/N` or `--slurm`",
                        dir.display(),
                        match other {
                            Some(m) => format!("a run folder of `{}`", m.command),
                            None => format!("no {MARKER} marker"),
                        }
                    ),
                ))
            }
        }
        let plan = ValidationPlan::load(&plan_path)?;
        plan.validate()
            .map_err(|e| crate::config::in_file(e, &plan_path))?;
        let have = digest_hex(plan.digest());
        let recorded = marker.and_then(|m| m.settings_digest);
        if recorded.as_deref() != Some(have.as_str()) {
            return Err(Error::Config {
                path: plan_path,
                message: format!(
                    "edited after the sharded run started (plan digest {have}, the run was started with {}); \
                     restore the file",
                    recorded.as_deref().unwrap_or("none")
                ),
            });
        }
        Ok(plan)
    }

    fn manifest_path(&self, shard: usize) -> PathBuf {
        self.shard_dir(shard).join("shard.json")
    }

    /// The manifests of every shard folder present, by shard number.
    ///
    /// # Errors
    /// An unreadable manifest.
    pub fn manifests(&self) -> Result<Vec<ShardManifest>> {
        let root = self.dir.join("shards");
        let Ok(entries) = std::fs::read_dir(&root) else {
            return Ok(Vec::new());
        };
        let mut shards: Vec<usize> = entries
            .filter_map(|e| e.ok()?.file_name().to_str()?.parse().ok())
            .collect();
        shards.sort_unstable();
        let mut out = Vec::new();
        for k in shards {
            let path = self.manifest_path(k);
            if path.exists() {
                let m: ShardManifest = crate::io::checkpoint::load_json(&path)?;
                out.push(m);
            }
        }
        Ok(out)
    }
}

/// What [`run_shard`] reports as it goes: a replica started (from scratch or a checkpoint) or finished.
pub type ShardReport<'a> = &'a (dyn Fn(&str) + Sync);

/// Run shard `spec` of the sharded run `folder` for `plan` (full mode): every replica of the shard, in
/// parallel, each from its checkpoint if it has one. `resume`: continue a shard that was started already (one
/// never started is started); without it a started shard is refused.
///
/// # Errors
/// A bad `--shard` for this plan, a shard started with another split, plan or binary commit (named), a shard
/// locked by a live process, and the errors of the MD and its files.
pub fn run_shard(
    folder: &ShardedFolder,
    plan: &ValidationPlan,
    spec: ShardSpec,
    resume: bool,
    report: ShardReport<'_>,
) -> Result<Vec<ReplicaResult>> {
    plan.validate()?;
    let all = units(plan)?;
    spec.check_units(all.len(), "--shard")?;
    let dir = folder.shard_dir(spec.index);
    let digest = digest_hex(plan.digest());
    let mine: Vec<&ReplicaUnit> = all
        .iter()
        .enumerate()
        .filter(|(u, _)| spec.owns(*u))
        .map(|(_, unit)| unit)
        .collect();
    let manifest = ShardManifest {
        format: MANIFEST_FORMAT.into(),
        shard: spec.index,
        shards: spec.count,
        plan_digest: digest.clone(),
        commit: crate::BUILD_COMMIT.into(),
        replicas: mine.iter().map(|u| (u.label.clone(), u.replica)).collect(),
    };
    let started_hint = format!(
        "continue it with `validate --resume {} --shard {}/{}`",
        folder.dir().display(),
        spec.index,
        spec.count
    );
    for other in folder.manifests()? {
        if other.shards != spec.count {
            return Err(Error::invalid(
                "--shard",
                format!(
                    "{}/{}: {} holds shards of a split into {} (shard {} is {}/{}); every shard of a folder uses \
                     the same N",
                    spec.index,
                    spec.count,
                    folder.dir().display(),
                    other.shards,
                    other.shard,
                    other.shard,
                    other.shards
                ),
            ));
        }
    }
    let root = folder.dir().join("shards");
    std::fs::create_dir_all(&root).map_err(|e| Error::io(&root, e))?;
    let fresh = match std::fs::create_dir(&dir) {
        Ok(()) => true,
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => false,
        Err(e) => return Err(Error::io(&dir, e)),
    };
    let _lock = RunLock::acquire(&dir)?;
    let manifest_path = folder.manifest_path(spec.index);
    if fresh || !manifest_path.exists() {
        crate::io::checkpoint::save_json(
            &dir.join(MARKER),
            &Marker {
                command: SHARD_COMMAND.into(),
                version: env!("CARGO_PKG_VERSION").into(),
                settings_digest: Some(digest.clone()),
                replaces: None,
            },
        )?;
        crate::io::checkpoint::save_json(&manifest_path, &manifest)?;
    } else {
        if !resume {
            return Err(Error::invalid(
                "--shard",
                format!(
                    "shard {} of {} was started already: {started_hint}",
                    spec.index,
                    folder.dir().display()
                ),
            ));
        }
        let old: ShardManifest = crate::io::checkpoint::load_json(&manifest_path)?;
        refuse_foreign_manifest(&manifest_path, &old, &manifest)?;
    }
    let points = plan.points()?;
    let period = Duration::try_from_secs_f64(plan.checkpoint_minutes.max(0.0) * 60.0)
        .unwrap_or(Duration::MAX);
    mine.par_iter()
        .map(|u| {
            run_replica(
                folder,
                spec.index,
                plan,
                &points[u.point_index],
                u,
                period,
                report,
            )
        })
        .collect()
}

/// Refuse to continue the shard of manifest `old` (at `path`) as `new`: another split, plan or binary.
fn refuse_foreign_manifest(path: &Path, old: &ShardManifest, new: &ShardManifest) -> Result<()> {
    let refuse = |message: String| Error::Checkpoint {
        path: path.to_path_buf(),
        message,
    };
    if old.format != MANIFEST_FORMAT {
        return Err(refuse(format!(
            "format {:?}, expected {MANIFEST_FORMAT:?}",
            old.format
        )));
    }
    if (old.shard, old.shards) != (new.shard, new.shards) {
        return Err(refuse(format!(
            "shard {}/{}, not {}/{}",
            old.shard, old.shards, new.shard, new.shards
        )));
    }
    if old.plan_digest != new.plan_digest {
        return Err(refuse(format!(
            "a shard of another plan (plan digest {}, this plan {})",
            old.plan_digest, new.plan_digest
        )));
    }
    if old.commit != new.commit {
        return Err(refuse(format!(
            "started by the binary of commit {}, this binary is commit {}: a shard continues with the binary \
             that started it (its trajectories would differ otherwise); use that binary, or remove {} to run \
             the shard again",
            old.commit,
            new.commit,
            crate::io::atomic::parent_of(path).display()
        )));
    }
    Ok(())
}

/// Run (or continue) one replica to `intervals_per_replica` intervals, checkpointing every `period`.
fn run_replica(
    folder: &ShardedFolder,
    shard: usize,
    plan: &ValidationPlan,
    point: &PlanPoint,
    unit: &ReplicaUnit,
    period: Duration,
    report: ShardReport<'_>,
) -> Result<ReplicaResult> {
    let started = Instant::now();
    let (label, i) = (&unit.label, unit.replica);
    let done_path = folder.replica_path(shard, label, i, ".done.json");
    let checkpoint = folder.replica_path(shard, label, i, ".json");
    let progress_path = folder.replica_path(shard, label, i, ".partial.json");
    let seed = plan.replica_seed(unit.point_index, i);
    let state = StatePoint::new(point.phi, plan.alpha)?;
    let settings = plan.md_settings(point.structure);
    let digest = Simulation::settings_digest_of(&state, &point.configuration, &settings, seed);
    if done_path.exists() {
        let done: ReplicaResult = crate::io::checkpoint::load_json(&done_path)?;
        check_result(&done_path, &done, label, i, seed, digest)?;
        report(&format!("{label} replica {i}: finished already"));
        return Ok(done);
    }
    let point_dir = crate::io::atomic::parent_of(&done_path).to_path_buf();
    std::fs::create_dir_all(&point_dir).map_err(|e| Error::io(&point_dir, e))?;
    let (mut sim, before) = if checkpoint.exists() {
        let sim = Simulation::load_checkpoint_expecting(&checkpoint, digest)?;
        if sim.seed() != seed {
            return Err(Error::Checkpoint {
                path: checkpoint,
                message: format!(
                    "checkpoint of seed {}, but the plan gives this replica seed {seed}",
                    sim.seed()
                ),
            });
        }
        let before = if progress_path.exists() {
            let p: ReplicaProgress = crate::io::checkpoint::load_json(&progress_path)?;
            if (0.0..=crate::md::MINUTES_PER_YEAR * 60.0).contains(&p.wall_seconds) {
                p.wall_seconds
            } else {
                0.0
            }
        } else {
            0.0
        };
        report(&format!(
            "{label} replica {i} (seed {seed}): continuing from its checkpoint at {} intervals",
            sim.records().len()
        ));
        (sim, before)
    } else {
        let mut sim = Simulation::new(&state, &point.configuration, &settings, seed)?;
        report(&format!("{label} replica {i} (seed {seed}): warming up"));
        sim.warm_up();
        (sim, 0.0)
    };
    let elapsed = || before + started.elapsed().as_secs_f64();
    let mut log = IntervalLog::create(&folder.replica_log(shard, label, i), &sim)?;
    let limit = plan.intervals_per_replica();
    let mut last_save = Instant::now();
    while sim.records().len() < limit {
        let n = 5usize.min(limit - sim.records().len());
        for _ in 0..n {
            sim.run_interval();
        }
        log.append(&sim)?;
        if sim.records().len() < limit && last_save.elapsed() >= period {
            sim.save_checkpoint(&checkpoint)?;
            crate::io::checkpoint::save_json(
                &progress_path,
                &ReplicaProgress {
                    wall_seconds: elapsed(),
                },
            )?;
            last_save = Instant::now();
        }
    }
    let result = ReplicaResult {
        label: label.clone(),
        replica: i,
        seed,
        settings_digest: digest_hex(digest),
        commit: crate::BUILD_COMMIT.into(),
        wall_seconds: elapsed(),
        results: sim.results(),
        records: sim.records().to_vec(),
    };
    crate::io::checkpoint::save_json(&done_path, &result)?;
    for stale in [&checkpoint, &progress_path] {
        if stale.exists() {
            std::fs::remove_file(stale).map_err(|e| Error::io(stale, e))?;
        }
    }
    report(&format!(
        "{label} replica {i} (seed {seed}): finished, {limit} intervals"
    ));
    Ok(result)
}

/// Check that a finished replica file is the replica the plan asks for.
fn check_result(
    path: &Path,
    r: &ReplicaResult,
    label: &str,
    replica: usize,
    seed: u64,
    digest: u64,
) -> Result<()> {
    let refuse = |message: String| Error::Checkpoint {
        path: path.to_path_buf(),
        message,
    };
    if r.label != label || r.replica != replica || r.seed != seed {
        return Err(refuse(format!(
            "holds {} replica {} (seed {}), expected {label} replica {replica} (seed {seed})",
            r.label, r.replica, r.seed
        )));
    }
    if r.settings_digest != digest_hex(digest) {
        return Err(refuse(format!(
            "run with other settings (digest {}, the plan gives {})",
            r.settings_digest,
            digest_hex(digest)
        )));
    }
    if r.records.len() != r.results.intervals
        || r.records.iter().enumerate().any(|(k, rec)| rec.index != k)
    {
        return Err(refuse("its records do not match its results".into()));
    }
    Ok(())
}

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
    let mut plans: Vec<(String, Vec<usize>)> = Vec::new();
    for m in &manifests {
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
    let all = units(&plan)?;
    ShardSpec { index: 1, count }.check_units(all.len(), "--merge")?;
    let points = plan.points()?;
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
    let shards = (1..=count)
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
        .collect();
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
            &plan,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_values_are_checked_naming_the_flag_and_the_range() {
        assert_eq!(
            ShardSpec::parse("3/4").unwrap(),
            ShardSpec { index: 3, count: 4 }
        );
        for bad in ["5/4", "0/4", "1/0", "x/4", "4", "-1/4", "1/4/2"] {
            let e = ShardSpec::parse(bad).unwrap_err().to_string();
            assert!(
                e.contains("`--shard`") && e.contains("1 <= K <= N") && e.contains(bad),
                "{bad}: {e}"
            );
        }
        let e = ShardSpec { index: 1, count: 5 }
            .check_units(4, "--shards")
            .unwrap_err()
            .to_string();
        assert!(e.contains("`--shards`") && e.contains("1 <= N <= 4"), "{e}");
    }

    #[test]
    fn every_unit_belongs_to_exactly_one_shard() {
        for count in 1..7 {
            for u in 0..20 {
                let owners: Vec<usize> = (1..=count)
                    .filter(|&index| ShardSpec { index, count }.owns(u))
                    .collect();
                assert_eq!(owners, [ShardSpec::of_unit(u, count)]);
            }
        }
    }
}
