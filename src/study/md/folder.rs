//! The run folder of `md`: what `run.json` holds ([`RunDescription`]), how a new run is described from a
//! configuration file and overrides, its replicas set up, and the folder written and read back outside a run
//! (the Python bindings' checkpoints).

use super::{sharded, MdOverrides};
use crate::config::{ConfigFile, StateOverrides};
use crate::geometry::Configuration;
use crate::io::folder::RunFolderGuard;
use crate::md::{IntervalRecord, MdSettings, Simulation};
use crate::state_point::{Driving, StatePoint};
use anyhow::Context;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What `run.json` holds: everything needed to set up a run again or resume it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunDescription {
    /// Version of the program that started the run.
    pub version: String,
    /// The command line that started it (a label).
    pub command: String,
    /// Packing fraction over the free area.
    pub phi: f64,
    /// Restitution coefficient.
    pub alpha: f64,
    /// Small-disk radius (r).
    pub radius: f64,
    /// The driving as given.
    pub driving: Driving,
    /// Box side L (r).
    pub box_side: f64,
    /// The intruders.
    pub intruders: Vec<crate::geometry::Intruder>,
    /// The MD settings (`intervals`: the total to reach).
    pub settings: MdSettings,
    /// Independent replicas (seeds `seed`, `seed + 1`, ...).
    pub replicas: usize,
    /// The shard of the replicas this folder runs (`md --shard K/N`), absent for a whole run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<MdShard>,
}

/// Shard `index` of `count` of a sharded `md` run (docs/md-engine.md, "Sharded runs"): it runs the replicas `k`
/// with `k mod count = index - 1`, with the binary of `commit` (a shard continues only with that binary).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct MdShard {
    /// `K`, from 1.
    pub index: usize,
    /// `N`.
    pub count: usize,
    /// The commit of the binary that started the shard.
    pub commit: String,
}

impl MdShard {
    /// `K/N` of this shard.
    pub fn spec(&self) -> crate::validation::shard::ShardSpec {
        crate::validation::shard::ShardSpec {
            index: self.index,
            count: self.count,
        }
    }
}

impl RunDescription {
    /// The state point of the run.
    ///
    /// # Errors
    /// A value out of range (a hand-edited `run.json`).
    pub fn state_point(&self) -> crate::Result<StatePoint> {
        StatePoint::new(self.phi, self.alpha)
            .and_then(|p| p.with_disk_radius(self.radius))
            .and_then(|p| match self.driving {
                Driving::Strength(xi) => p.with_driving_strength(xi),
                Driving::Temperature(t) => p.with_temperature(t),
            })
    }

    /// The box and intruders of the run.
    ///
    /// # Errors
    /// An invalid geometry (a hand-edited `run.json`).
    pub fn configuration(&self) -> crate::Result<Configuration> {
        Configuration::new(self.box_side, self.intruders.clone(), self.radius)
    }

    /// The seed of replica `k`.
    pub fn seed(&self, k: usize) -> u64 {
        self.settings.seed + k as u64
    }

    /// The replicas this folder runs: all of them, or its shard's.
    pub fn own_replicas(&self) -> Vec<usize> {
        (0..self.replicas)
            .filter(|&k| self.shard.as_ref().is_none_or(|s| s.spec().owns(k)))
            .collect()
    }
}

/// The folder of replica `k` in the run folder `out`: the folder itself for a whole run of one replica,
/// `replica-K` otherwise.
pub(super) fn replica_dir(out: &Path, description: &RunDescription, k: usize) -> PathBuf {
    if description.replicas == 1 && description.shard.is_none() {
        out.to_path_buf()
    } else {
        out.join(format!("replica-{k}"))
    }
}

/// The digest of a run's settings as `run.json` gives them (without `intervals`, `checkpoint_minutes` and the
/// labels `version` and `command`), kept in the folder's marker and compared on resume.
pub(super) fn description_digest(d: &RunDescription) -> u64 {
    let mut settings = d.settings.clone();
    settings.intervals = 0;
    settings.checkpoint_minutes = 0.0;
    let described = (
        d.phi,
        d.alpha,
        d.radius,
        d.driving,
        d.box_side,
        &d.intruders,
        settings,
        d.replicas,
    );
    // Plain numbers, strings and enums always serialise.
    let text = serde_json::to_string(&described).unwrap_or_default();
    crate::io::atomic::fnv1a64(text.as_bytes())
}

/// The `run.json` of the run folder `dir` (at `path`), its settings checked.
///
/// # Errors
/// Not an `md` run folder, or settings out of range (named in the file).
pub(super) fn load_description(path: &Path, dir: &Path) -> anyhow::Result<RunDescription> {
    let d: RunDescription = crate::io::checkpoint::load_json(path).with_context(|| {
        format!(
            "cannot resume from {}: is it an `md` run folder?",
            dir.display()
        )
    })?;
    d.settings
        .validate()
        .map_err(|e| crate::config::in_file(e, path))?;
    Ok(d)
}

/// An error of the system's size (named `box_side`, a key of the configuration file only) names the file.
pub(super) fn box_side_in_file(e: crate::Error, config: Option<&Path>) -> crate::Error {
    match (&e, config) {
        (
            crate::Error::OutOfRange { name, .. } | crate::Error::InvalidParameter { name, .. },
            Some(path),
        ) if name == "box_side" => crate::config::in_file(e, path),
        _ => e,
    }
}

/// A range error of a merged setting, named as the flag (`tau` -> `--tau`): the configuration file's own values
/// were checked before the flags were applied.
pub(super) fn flag_error(e: crate::Error) -> crate::Error {
    match e {
        crate::Error::OutOfRange { name, value, range } => crate::Error::OutOfRange {
            name: format!("--{}", name.replace('_', "-")),
            value,
            range,
        },
        crate::Error::InvalidParameter { name, reason } => crate::Error::InvalidParameter {
            name: format!("--{}", name.replace('_', "-")),
            reason,
        },
        other => other,
    }
}

/// Replica `k` of `replicas` runs with seed `seed + k` ([`RunDescription::seed`]): the last, `seed + replicas - 1`,
/// must not pass 2^64 - 1 (it wrapped to a small seed, the trajectory of another run).
///
/// # Errors
/// [`crate::Error::InvalidParameter`] naming `seed`, with the largest seed allowed.
pub(super) fn check_seeds(seed: u64, replicas: usize) -> crate::Result<()> {
    let offset = replicas.max(1) as u64 - 1;
    if seed.checked_add(offset).is_none() {
        return Err(crate::Error::invalid(
            "seed",
            format!(
                "seed = {seed}: replica k runs with seed + k, up to seed + {offset} for {replicas} replicas, which \
                 must not pass 2^64 - 1 = {}: expected seed <= {}",
                u64::MAX,
                u64::MAX - offset
            ),
        ));
    }
    Ok(())
}

/// The description of a new run as `md` without `--resume` makes it: the state keys, geometry and `[md]` of
/// `file` (read from `path`, if any) with the overrides of `args` applied, the reference
/// pair if the file has no geometry; `geometry`, if given, replaces the file's. Every setting is checked (ranges
/// named as the flags); the placement and the time budget are checked by [`start_replica`].
///
/// # Errors
/// Out-of-range values or an invalid geometry, with the messages of `md`.
pub fn describe_from(
    file: &ConfigFile,
    path: Option<&Path>,
    geometry: Option<Configuration>,
    args: &MdOverrides,
) -> anyhow::Result<RunDescription> {
    let point = file.state_point(
        StateOverrides {
            phi: args.phi,
            alpha: args.alpha,
            ..Default::default()
        },
        (Some(0.66), Some(0.8)),
    )?;
    // The placement limit, named as the flag or the file's key that set phi (the engine's own check names `phi`).
    crate::md::initial::check_placement(point.packing_fraction()).map_err(|e| {
        match (args.phi, path) {
            (None, Some(path)) => crate::config::in_file(e, path),
            (None, None) => e,
            (Some(_), _) => flag_error(e),
        }
    })?;
    let geometry = match geometry {
        Some(g) => g,
        None => match file.configuration(point.disk_radius())? {
            Some(g) => g,
            None => Configuration::reference_pair(200.0, 10.0, 30.0)?,
        },
    };
    if let Some(path) = path {
        file.md
            .validate()
            .map_err(|e| crate::config::in_file(e, path))?;
    }
    let mut settings = file.md.clone();
    if let Some(v) = args.intervals {
        settings.intervals = v;
    }
    if let Some(v) = args.tau {
        settings.tau = v;
    }
    if let Some(v) = args.warmup {
        settings.warmup = v;
    }
    if let Some(v) = args.seed {
        settings.seed = v;
    }
    if let Some(v) = args.kick_rate {
        settings.kick_rate = v;
    }
    if let Some(v) = args.schedule {
        settings.schedule = v;
    }
    if let Some(v) = args.samples {
        settings.samples = v;
    }
    if let Some(v) = args.checkpoint_minutes {
        settings.checkpoint_minutes = v;
    }
    settings.validate().map_err(flag_error)?;
    let replicas = args.replicas.unwrap_or(1);
    if !(1..=4096).contains(&replicas) {
        return Err(crate::Error::out_of_range(
            "--replicas",
            replicas as f64,
            "1 <= replicas <= 4096",
        )
        .into());
    }
    check_seeds(settings.seed, replicas).map_err(|e| match (args.seed, path) {
        (None, Some(path)) => crate::config::in_file(e, path),
        _ => flag_error(e),
    })?;
    Ok(RunDescription {
        version: env!("CARGO_PKG_VERSION").to_string(),
        command: std::env::args().collect::<Vec<_>>().join(" "),
        phi: point.packing_fraction(),
        alpha: point.restitution(),
        radius: point.disk_radius(),
        driving: point.driving(),
        box_side: geometry.box_side(),
        intruders: geometry.intruders().to_vec(),
        settings,
        replicas,
        shard: sharded::shard_of(args.shard, replicas)?,
    })
}

/// The text of `intervals.csv` for the intervals `sim` (seed `seed`) has measured: header lines and one row each.
fn intervals_csv(description: &RunDescription, sim: &Simulation, seed: u64) -> String {
    let mut text = intervals_header(description, sim, seed);
    for r in sim.records() {
        text.push_str(&r.csv_row());
        text.push('\n');
    }
    text
}

/// The header lines of `intervals.csv` (comments and columns).
pub(super) fn intervals_header(
    description: &RunDescription,
    sim: &Simulation,
    seed: u64,
) -> String {
    format!(
        "# grancasimir {} md, seed {seed}\n# phi = {} (free area), alpha = {}, L = {}, N = {}, tau = {} collisions \
         per disk; forces on the intruders in T_0/r, pressure in T_0/r^2, time in r sqrt(m/T_0)\n{}\n",
        env!("CARGO_PKG_VERSION"),
        description.phi,
        description.alpha,
        description.box_side,
        sim.engine().disk_count(),
        description.settings.tau,
        IntervalRecord::csv_header(sim.intruder_names())
    )
}

/// Replica `k` of a new run of `description`, set up as `md` sets it up (the same seed gives the same
/// trajectory), after the checks of the placement and the time budget.
///
/// # Errors
/// An invalid state point or geometry, an impossible placement, a run over the budget.
pub fn start_replica(
    description: &RunDescription,
    k: usize,
    config: Option<&Path>,
) -> anyhow::Result<Simulation> {
    let point = description.state_point()?;
    let geometry = description.configuration()?;
    let sim = Simulation::new(
        &point,
        &geometry,
        &description.settings,
        description.seed(k),
    )
    .map_err(|e| box_side_in_file(e, config))?;
    description
        .settings
        .check_budget(sim.engine().disk_count())
        .map_err(flag_error)?;
    Ok(sim)
}

/// Write `sim`, the single replica of the run `description`, as the run folder `dir` that `md --resume DIR`
/// continues: `run.json`, the folder's marker, `intervals.csv` and `checkpoint.json` (verified, at an interval
/// boundary). A missing `dir` is created; an existing one must be a run folder of the same run (same settings
/// digest), whose checkpoint is then replaced. Returns the folder.
///
/// # Errors
/// A run of several replicas, a foreign folder or one of another run, or a file that cannot be written.
pub fn save_run_folder(
    dir: &Path,
    description: &RunDescription,
    sim: &Simulation,
) -> anyhow::Result<PathBuf> {
    if description.replicas != 1 {
        return Err(crate::Error::out_of_range(
            "replicas",
            description.replicas as f64,
            "replicas = 1 (one simulation per run folder)",
        )
        .into());
    }
    let digest = description_digest(description);
    let guard = if crate::io::fs::symlink_metadata(dir)?.is_some() {
        if crate::io::folder::read_marker(dir)?.is_none() {
            return Err(crate::Error::ForeignFolder {
                path: dir.to_path_buf(),
                reason: format!(
                    "it has no {} marker, so grancasimir did not write it",
                    crate::io::folder::MARKER
                ),
            }
            .into());
        }
        RunFolderGuard::resume(dir, "md", digest, &dir.join("run.json"))?
    } else {
        RunFolderGuard::create(dir, false, "md", Some(digest))?
    };
    let mut description = description.clone();
    description.settings.intervals = description.settings.intervals.max(sim.records().len());
    crate::io::checkpoint::save_json(&guard.dir().join("run.json"), &description)?;
    let text = intervals_csv(&description, sim, description.seed(0));
    crate::io::folder::write_result(&guard.dir().join("intervals.csv"), &text)?;
    sim.save_checkpoint(&guard.dir().join("checkpoint.json"))?;
    Ok(guard.finish()?)
}

/// Read the run folder `dir` as `md --resume DIR` does: its `run.json` and the checkpoint of replica `k`,
/// checked against the folder's settings.
///
/// # Errors
/// Not a run folder, an invalid `run.json`, a missing, damaged or foreign checkpoint.
pub fn load_run_folder(dir: &Path, k: usize) -> anyhow::Result<(RunDescription, Simulation)> {
    let path = dir.join("run.json");
    let description = load_description(&path, dir)?;
    let in_run_file = |e: crate::Error| crate::config::in_file(e, &path);
    description.settings.validate().map_err(in_run_file)?;
    if k >= description.replicas {
        return Err(crate::Error::out_of_range(
            "replica",
            k as f64,
            format!(
                "0 <= replica < {} (the run's replicas)",
                description.replicas
            ),
        )
        .into());
    }
    let point = description.state_point().map_err(in_run_file)?;
    let geometry = description.configuration().map_err(in_run_file)?;
    let checkpoint = replica_dir(dir, &description, k).join("checkpoint.json");
    let sim = Simulation::load_checkpoint_expecting(
        &checkpoint,
        Simulation::settings_digest_of(
            &point,
            &geometry,
            &description.settings,
            description.seed(k),
        ),
    )?;
    Ok((description, sim))
}
