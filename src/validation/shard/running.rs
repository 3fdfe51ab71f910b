//! Running one shard: its folder, lock and manifest, and every replica of it through the replica runner
//! ([`crate::study::replica`]), each from its checkpoint if it has one.

use super::{
    check_result, digest_hex, units, ReplicaProgress, ReplicaResult, ReplicaUnit, ShardManifest,
    ShardSpec, ShardedFolder, MANIFEST_FORMAT, SHARD_COMMAND,
};
use crate::error::{Error, Result};
use crate::io::folder::{Marker, RunLock, MARKER};
use crate::md::Simulation;
use crate::state_point::StatePoint;
use crate::study::replica::{load_checkpoint, ReplicaHooks, ReplicaSet, StopRule};
use crate::validation::plan::{PlanPoint, ValidationPlan};
use rayon::prelude::*;
use std::path::Path;
use std::time::{Duration, Instant};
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
        plan_digest: digest_hex(plan.digest()),
        commit: crate::BUILD_COMMIT.into(),
        replicas: mine.iter().map(|u| (u.label.clone(), u.replica)).collect(),
    };
    let _lock = open_shard(folder, spec, &manifest, resume)?;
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

/// Make or reopen the folder of shard `spec`, locked, with its marker and manifest: a new shard gets them, a
/// started one is continued only with `resume` and only as the same split, plan and binary.
fn open_shard(
    folder: &ShardedFolder,
    spec: ShardSpec,
    manifest: &ShardManifest,
    resume: bool,
) -> Result<RunLock> {
    let dir = folder.shard_dir(spec.index);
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
    crate::io::fs::create_dir_all(&root)?;
    let fresh = match crate::io::fs::create_dir(&dir) {
        Ok(()) => true,
        Err(Error::Io { source, .. }) if source.kind() == std::io::ErrorKind::AlreadyExists => {
            false
        }
        Err(e) => return Err(e),
    };
    let lock = RunLock::acquire(&dir)?;
    let manifest_path = folder.manifest_path(spec.index);
    if fresh || !manifest_path.exists() {
        crate::io::checkpoint::save_json(
            &dir.join(MARKER),
            &Marker {
                command: SHARD_COMMAND.into(),
                version: env!("CARGO_PKG_VERSION").into(),
                settings_digest: Some(manifest.plan_digest.clone()),
                replaces: None,
            },
        )?;
        crate::io::checkpoint::save_json(&manifest_path, manifest)?;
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
        refuse_foreign_manifest(&manifest_path, &old, manifest)?;
    }
    Ok(lock)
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
    crate::io::fs::create_dir_all(crate::io::atomic::parent_of(&done_path))?;
    let (mut set, before) = if checkpoint.exists() {
        let sim = load_checkpoint(&checkpoint, seed, digest)?;
        report(&format!(
            "{label} replica {i} (seed {seed}): continuing from its checkpoint at {} intervals",
            sim.records().len()
        ));
        (ReplicaSet::new(vec![sim]), time_before(&progress_path)?)
    } else {
        let sim = Simulation::new(&state, &point.configuration, &settings, seed)?;
        report(&format!("{label} replica {i} (seed {seed}): warming up"));
        let mut set = ReplicaSet::new(vec![sim]);
        set.warm_up(false)?;
        (set, 0.0)
    };
    let limit = plan.intervals_per_replica();
    set = set
        .with_chunk(5)
        .with_checkpoints(vec![checkpoint.clone()], period)
        .with_logs(
            &[folder.replica_log(shard, label, i)],
            crate::validation::run::validate_log_header,
        )?;
    let elapsed = || before + started.elapsed().as_secs_f64();
    let mut hooks = ProgressFile {
        path: &progress_path,
        elapsed: &elapsed,
    };
    set.run(&StopRule::intervals(limit), &mut hooks)?;
    let sim = &set.sims()[0];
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
        crate::io::fs::remove_file(stale)?;
    }
    report(&format!(
        "{label} replica {i} (seed {seed}): finished, {limit} intervals"
    ));
    Ok(result)
}

/// The wall time a replica had run at its last checkpoint (s), from its progress file (0 without one, or for
/// a value outside a year).
fn time_before(path: &Path) -> Result<f64> {
    if !path.exists() {
        return Ok(0.0);
    }
    let p: ReplicaProgress = crate::io::checkpoint::load_json(path)?;
    Ok(
        if (0.0..=crate::md::MINUTES_PER_YEAR * 60.0).contains(&p.wall_seconds) {
            p.wall_seconds
        } else {
            0.0
        },
    )
}

/// A shard replica's progress file beside its checkpoint: the wall time it has run.
struct ProgressFile<'a> {
    path: &'a Path,
    elapsed: &'a dyn Fn() -> f64,
}

impl ReplicaHooks for ProgressFile<'_> {
    fn checkpointed(&mut self, _set: &ReplicaSet) -> Result<()> {
        crate::io::checkpoint::save_json(
            self.path,
            &ReplicaProgress {
                wall_seconds: (self.elapsed)(),
            },
        )
    }
}
