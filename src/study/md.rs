//! The `md` study: an event-driven MD run of one configuration, its replicas through the replica runner
//! ([`crate::study::replica`]), and its run folder.
//!
//! Output folder (refused if it exists unless `force`):
//! * `run.json`: everything needed to resume (state point, geometry, settings, seeds);
//! * `intervals.csv` (or `replica-K/intervals.csv` with several replicas): one row per interval, flushed each
//!   interval; forces in `T_0/r`;
//! * `replica-K/checkpoint.json` (also `checkpoint.json` for one replica): the complete engine state, every
//!   `checkpoint_minutes` and at the end, always at an interval boundary, so a resume continues with bitwise the
//!   same trajectory as an uninterrupted run;
//! * `summary.json`: mean, standard error (block averaging) and Gaussian sigma of `F_x`, `F_y` per intruder,
//!   `T_s/T_0`, collision frequency, pressure, guard firings, collisions per second;
//! * `structure.csv`: the structure factors binned by `|k|`;
//! * `force-distribution.png`: per intruder, the histograms of the per-interval `F_x` and `F_y` with their
//!   Gaussian fits (all replicas pooled; written when there are intruders and at least two intervals).

use crate::geometry::Configuration;
use crate::io::folder::RunFolderGuard;
use crate::md::{KickSchedule, Results, Simulation};
use crate::state_point::StatePoint;
use crate::study::progress::Progress;
use crate::study::replica::{thread_cpu_seconds, ReplicaHooks, ReplicaSet, StopRule};
use folder::{description_digest, flag_error, intervals_header, load_description, replica_dir};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

mod folder;
mod sharded;

pub use folder::{
    describe_from, load_run_folder, save_run_folder, start_replica, MdShard, RunDescription,
};
pub use sharded::{merge, SHARDED_MD_COMMAND};

/// The settings a new run takes over the configuration file's (`None`: the file's, or the default).
#[derive(Debug, Clone, Default)]
pub struct MdOverrides {
    /// Packing fraction over the free area.
    pub phi: Option<f64>,
    /// Restitution coefficient.
    pub alpha: Option<f64>,
    /// Number of intervals.
    pub intervals: Option<usize>,
    /// Interval length in collisions per disk.
    pub tau: Option<f64>,
    /// Warm-up in collisions per disk.
    pub warmup: Option<f64>,
    /// Random seed (replica k uses seed + k).
    pub seed: Option<u64>,
    /// Kicks per disk per Enskog collision time.
    pub kick_rate: Option<f64>,
    /// Kick schedule.
    pub schedule: Option<KickSchedule>,
    /// Structure-factor samples per interval.
    pub samples: Option<usize>,
    /// Minutes between checkpoints.
    pub checkpoint_minutes: Option<f64>,
    /// Independent replicas.
    pub replicas: Option<usize>,
    /// Run only this shard of the replicas (`--shard K/N`).
    pub shard: Option<crate::validation::shard::ShardSpec>,
}

/// Where the trajectory frames of replica 0 go and how often.
///
/// [`run`] checks the file before it makes or opens the run folder: its folder must exist (or be the run folder);
/// an existing file is replaced only with `force` and only if it is a trajectory grancasimir wrote
/// ([`crate::io::xyz::TRAJECTORY`]); a resumed run appends only to such a file (or an empty one). A file named in
/// the run folder (`--out DIR --trajectory DIR/run.xyz`) goes into the folder the run writes, so that it replaces
/// the old folder with it.
#[derive(Debug, Clone)]
pub struct TrajectorySpec {
    /// The extended-XYZ file.
    pub path: PathBuf,
    /// A frame every this many intervals (at least 1, checked by [`run`]).
    pub every: usize,
    /// Append to the file (a resumed run) instead of replacing it.
    pub append: bool,
}

/// How the checked trajectory file is opened.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TrajectoryOpen {
    /// A new file (there was none at the check; one that appears since is not overwritten).
    New,
    /// Replace a trajectory grancasimir wrote (`--force`).
    Replace,
    /// Append (a resumed run).
    Append,
}

/// The trajectory of a run, checked: the file, how often and how it is opened.
#[derive(Debug, Clone)]
struct Trajectory {
    path: PathBuf,
    every: usize,
    open: TrajectoryOpen,
}

/// The files and folders a run folder holds (a trajectory named in the run folder may not take their names).
const RUN_FOLDER_NAMES: [&str; 9] = [
    "run.json",
    "summary.json",
    "structure.csv",
    "intervals.csv",
    "checkpoint.json",
    "force-distribution.png",
    "shards",
    crate::io::folder::MARKER,
    crate::io::folder::LOCK,
];

/// Where a checked trajectory goes: a file of its own, or the file of this name in the folder the new run writes.
enum TrajectoryPlace {
    File(Trajectory),
    InRunFolder(std::ffi::OsString, usize),
}

/// Check the trajectory file of `spec` for a run that starts as `start` (`shard`: the number of the shard a new
/// run runs), before any folder is made or opened. A new run makes its folder with its parents: FILE's folder may
/// be one of them.
///
/// # Errors
/// [`crate::Error::InvalidParameter`] naming `--trajectory` and the path.
fn check_trajectory(
    spec: &TrajectorySpec,
    start: &MdStart,
    shard: Option<usize>,
) -> crate::Result<TrajectoryPlace> {
    use crate::io::folder::{check_output_file, same_folder, Existing};
    const FLAG: &str = "--trajectory";
    let refuse =
        |reason: &str| crate::Error::invalid(FLAG, format!("{}: {reason}", spec.path.display()));
    // The run folder (and the folder a resumed replacement is to replace); `made`: the folder `--out` of a new
    // run (the root of a sharded one), made with its parents.
    let (folders, made, force) = match start {
        MdStart::New { out, force, .. } => (
            vec![match shard {
                Some(index) => out.join("shards").join(index.to_string()),
                None => out.clone(),
            }],
            Some(out.as_path()),
            *force,
        ),
        MdStart::Resume(dir) => {
            let mut folders = vec![dir.clone()];
            if let Some(name) = crate::io::folder::read_marker(dir)
                .ok()
                .flatten()
                .and_then(|m| m.replaces)
            {
                folders.push(crate::io::atomic::parent_of(dir).join(name));
            }
            (folders, None, false)
        }
    };
    if folders
        .iter()
        .map(PathBuf::as_path)
        .chain(made)
        .any(|f| same_folder(&spec.path, f))
    {
        return Err(refuse(
            "it is the run folder; expected a file beside it or in it",
        ));
    }
    let parent = crate::io::atomic::parent_of(&spec.path);
    let in_run_folder = folders.iter().any(|f| same_folder(parent, f));
    if in_run_folder || made.is_some_and(|m| same_folder(parent, m)) {
        let name = spec
            .path
            .file_name()
            .ok_or_else(|| refuse("it names no file"))?;
        let text = name.to_string_lossy();
        if RUN_FOLDER_NAMES.contains(&text.as_ref()) || text.starts_with("replica-") {
            return Err(refuse(
                "it names a file of the run folder itself; choose another name",
            ));
        }
    }
    if in_run_folder {
        let name = spec.path.file_name().unwrap_or_default();
        return Ok(match start {
            MdStart::New { .. } => TrajectoryPlace::InRunFolder(name.to_owned(), spec.every),
            MdStart::Resume(dir) => {
                let path = dir.join(name);
                check_output_file(
                    FLAG,
                    &path,
                    None,
                    Existing::Append(crate::io::xyz::TRAJECTORY),
                )?;
                TrajectoryPlace::File(Trajectory {
                    path,
                    every: spec.every,
                    open: TrajectoryOpen::Append,
                })
            }
        });
    }
    let existing = if spec.append {
        Existing::Append(crate::io::xyz::TRAJECTORY)
    } else {
        Existing::Replace {
            force,
            own: Some(crate::io::xyz::TRAJECTORY),
        }
    };
    let exists = check_output_file(FLAG, &spec.path, made, existing)?;
    let open = match (spec.append, exists) {
        (true, _) => TrajectoryOpen::Append,
        (false, true) => TrajectoryOpen::Replace,
        (false, false) => TrajectoryOpen::New,
    };
    Ok(TrajectoryPlace::File(Trajectory {
        path: spec.path.clone(),
        every: spec.every,
        open,
    }))
}

/// How a run starts.
#[derive(Debug, Clone)]
pub enum MdStart {
    /// A new run of `description` into the folder `out` (replaced with `force` if it is a run folder not in use);
    /// `config`: the configuration file it came from (named in errors of the system's size).
    New {
        /// The run.
        description: Box<RunDescription>,
        /// Its configuration file.
        config: Option<PathBuf>,
        /// The output folder.
        out: PathBuf,
        /// Replace an existing run folder.
        force: bool,
    },
    /// Continue the run in this folder from its checkpoints.
    Resume(PathBuf),
}

/// The validated settings of one `md` run.
#[derive(Debug, Clone)]
pub struct MdRun {
    /// New or resumed.
    pub start: MdStart,
    /// With a resume: the total of intervals to reach (the run's own otherwise).
    pub intervals: Option<usize>,
    /// Minutes between checkpoints (the run's own otherwise).
    pub checkpoint_minutes: Option<f64>,
    /// Trajectory frames of replica 0, if any.
    pub trajectory: Option<TrajectorySpec>,
}

/// What a finished run gives: its combined results, its summary and its folder.
#[derive(Debug, Clone)]
pub struct MdOutcome {
    /// The replicas' results combined.
    pub results: Results,
    /// What `summary.json` holds.
    pub summary: Summary,
    /// The run folder.
    pub out: PathBuf,
}

/// The trajectory writer of one replica: frames at interval boundaries.
struct TrajectoryWriter {
    path: PathBuf,
    file: std::io::BufWriter<crate::io::fs::File>,
    every: usize,
    intruders: Vec<([f64; 2], f64)>,
}

impl TrajectoryWriter {
    fn open(spec: &Trajectory, geometry: &Configuration) -> crate::Result<Self> {
        let file = match spec.open {
            TrajectoryOpen::Append => crate::io::fs::open_append(&spec.path)?,
            TrajectoryOpen::Replace => crate::io::fs::create(&spec.path)?,
            TrajectoryOpen::New => crate::io::fs::create_new(&spec.path)?,
        };
        Ok(TrajectoryWriter {
            path: spec.path.clone(),
            file: std::io::BufWriter::new(file),
            every: spec.every,
            intruders: geometry
                .intruders()
                .iter()
                .map(|i| (i.center, i.radius))
                .collect(),
        })
    }

    /// A frame if the interval count is a multiple of `every`.
    fn record(&mut self, sim: &Simulation) -> crate::Result<()> {
        let interval = sim.records().len();
        if !interval.is_multiple_of(self.every) {
            return Ok(());
        }
        let engine = sim.engine();
        let disks = engine.positions_and_velocities();
        let frame = crate::io::xyz::Frame {
            box_side: engine.box_side(),
            time: engine.time(),
            interval,
            intruders: &self.intruders,
            disks: &disks,
            disk_radius: engine.disk_radius(),
        };
        crate::io::xyz::write_frame(&mut self.file, &frame)
            .and_then(|()| self.file.flush())
            .map_err(|e| crate::Error::io(&self.path, e))
    }
}

/// Summary written to `summary.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Summary {
    /// Version of the program.
    pub version: String,
    /// The command line (a label).
    pub command: String,
    /// Units and sign conventions.
    pub conventions: String,
    /// The replicas' results combined.
    pub results: Results,
    /// The engine state digest of each replica at the end (hex).
    pub state_digests: Vec<String>,
    /// Disk-disk collisions per CPU-second, all replicas.
    pub collisions_per_cpu_second: f64,
    /// Disk-disk collisions per wall-second, all replicas.
    pub collisions_per_wall_second: f64,
    /// Wall time of the run (s).
    pub wall_seconds: f64,
}

/// A run ready to go: its description, folder, replicas (`None`: from its checkpoint), state and geometry.
struct Prepared {
    description: RunDescription,
    guard: RunFolderGuard,
    /// The replicas the folder runs, by number.
    sims: Vec<(usize, Option<Simulation>)>,
    point: StatePoint,
    geometry: Configuration,
    /// The trajectory file, checked.
    trajectory: Option<Trajectory>,
}

/// Check everything (ranges, geometry, placement, budget, the trajectory file) and then make or reopen the run
/// folder.
fn prepare(run: &MdRun) -> anyhow::Result<Prepared> {
    let (mut description, run_file) = match &run.start {
        MdStart::Resume(dir) => {
            let path = dir.join("run.json");
            let d = load_description(&path, dir)?;
            if d.replicas == 0 {
                return Err(crate::config::in_file(
                    crate::Error::out_of_range("replicas", 0.0, "replicas >= 1"),
                    &path,
                )
                .into());
            }
            (d, Some(path))
        }
        MdStart::New { description, .. } => ((**description).clone(), None),
    };
    let in_run_file = |e: crate::Error| match &run_file {
        Some(p) => crate::config::in_file(e, p),
        None => e,
    };
    let point = description.state_point().map_err(in_run_file)?;
    let geometry = description.configuration().map_err(in_run_file)?;
    if let Some(n) = run.intervals.filter(|_| run_file.is_some()) {
        description.settings.intervals = n;
    }
    if let Some(m) = run.checkpoint_minutes {
        description.settings.checkpoint_minutes = m;
    }
    description.settings.validate().map_err(flag_error)?;
    // A hand-edited run.json of a resume (a new run's description is checked when it is made).
    folder::check_seeds(description.settings.seed, description.replicas).map_err(in_run_file)?;
    if run.trajectory.as_ref().is_some_and(|t| t.every == 0) {
        return Err(crate::Error::out_of_range(
            "--every",
            0.0,
            "every >= 1 (intervals between trajectory frames)",
        )
        .into());
    }
    let trajectory = match &run.trajectory {
        Some(spec) => Some(check_trajectory(
            spec,
            &run.start,
            description.shard.as_ref().map(|s| s.index),
        )?),
        None => None,
    };
    let own = description.own_replicas();
    let digest = description_digest(&description);
    let (guard, sims) = match &run.start {
        MdStart::New {
            config, out, force, ..
        } => {
            let sims: Vec<Simulation> = own
                .par_iter()
                .map(|&k| start_replica(&description, k, config.as_deref()))
                .collect::<anyhow::Result<_>>()?;
            let folder = match &description.shard {
                Some(s) => sharded::prepare_root(out, &description, digest)?
                    .join("shards")
                    .join(s.index.to_string()),
                None => out.clone(),
            };
            let guard = RunFolderGuard::create(&folder, *force, "md", Some(digest))?;
            crate::io::checkpoint::save_json(&guard.dir().join("run.json"), &description)?;
            (guard, sims.into_iter().map(Some).collect::<Vec<_>>())
        }
        MdStart::Resume(dir) => {
            sharded::check_commit(&description, &dir.join("run.json"))?;
            let guard = RunFolderGuard::resume(dir, "md", digest, &dir.join("run.json"))?;
            (guard, vec![None; own.len()])
        }
    };
    let trajectory = trajectory.map(|place| match place {
        TrajectoryPlace::File(t) => t,
        TrajectoryPlace::InRunFolder(name, every) => Trajectory {
            path: guard.dir().join(name),
            every,
            open: TrajectoryOpen::New,
        },
    });
    Ok(Prepared {
        description,
        guard,
        sims: own.into_iter().zip(sims).collect(),
        point,
        geometry,
        trajectory,
    })
}

/// Run `md`: every replica in parallel through the replica runner, then `summary.json`, `structure.csv` and
/// the force-distribution figure. `progress` counts intervals (all replicas); `say` receives the lines for the
/// user (warnings of the state point and geometry, a replica restarted, a figure not drawn).
///
/// # Errors
/// Out-of-range settings, a folder that may not be used, a damaged checkpoint, a file that cannot be written.
pub fn run(
    run: &MdRun,
    progress: &dyn Progress,
    say: &(dyn Fn(&str) + Sync),
) -> anyhow::Result<MdOutcome> {
    let started = Instant::now();
    let p = prepare(run)?;
    for w in p.point.warnings().iter().chain(p.geometry.warnings()) {
        say(&format!("warning: {w}"));
    }
    let out = p.guard.dir().to_path_buf();
    progress.begin(
        "intervals",
        (p.description.settings.intervals * p.sims.len()) as u64,
    );
    let trajectory = p.trajectory.as_ref();
    let outcomes: Vec<anyhow::Result<ReplicaOutcome>> = p
        .sims
        .into_par_iter()
        .map(|(k, sim)| {
            let replica = Replica {
                point: &p.point,
                geometry: &p.geometry,
                description: &p.description,
                dir: replica_dir(&out, &p.description, k),
                k,
                trajectory: trajectory.filter(|_| k == 0),
            };
            run_replica(&replica, sim, progress, say)
        })
        .collect();
    progress.end();
    let (results, summary) = write_outputs(&out, outcomes, started, say)?;
    let out = p.guard.finish()?;
    if let Some(s) = &p.description.shard {
        say(&format!(
            "shard {}/{} finished; when every shard has, merge them with `grancasimir md --merge {}`",
            s.index,
            s.count,
            sharded::root_of_shard(&out).display()
        ));
    }
    Ok(MdOutcome {
        results,
        summary,
        out,
    })
}

/// The replicas' outcomes combined and written into the run folder `out`: `summary.json`, `structure.csv` and the
/// force-distribution figure (`say` hears of a figure not drawn). Returns the combined results and summary.
fn write_outputs(
    out: &Path,
    outcomes: Vec<anyhow::Result<ReplicaOutcome>>,
    started: Instant,
    say: &(dyn Fn(&str) + Sync),
) -> anyhow::Result<(Results, Summary)> {
    let (results, summary, names, forces) = combine(outcomes, started)?;
    crate::io::folder::write_result(
        &out.join("summary.json"),
        &serde_json::to_string_pretty(&summary)?,
    )?;
    write_structure(&out.join("structure.csv"), &results)?;
    draw_figure(
        &out.join("force-distribution.png"),
        &results,
        &names,
        &forces,
        say,
    );
    Ok((results, summary))
}

/// The replicas' outcomes combined: results, summary, intruder names and per intruder the per-interval forces
/// of all replicas.
#[allow(clippy::type_complexity)]
fn combine(
    outcomes: Vec<anyhow::Result<ReplicaOutcome>>,
    started: Instant,
) -> anyhow::Result<(Results, Summary, Vec<String>, Vec<Vec<[f64; 2]>>)> {
    let mut parts = Vec::new();
    let mut digests = Vec::new();
    let mut cpu = 0.0;
    let mut collisions = 0u64;
    let mut names = Vec::new();
    let mut forces: Vec<Vec<[f64; 2]>> = Vec::new();
    for o in outcomes {
        let o = o?;
        parts.push(o.results);
        digests.push(format!("{:016x}", o.digest));
        cpu += o.cpu_seconds;
        collisions += o.collisions;
        forces.resize(o.names.len(), Vec::new());
        for record in &o.forces {
            for (k, f) in record.iter().enumerate() {
                forces[k].push(*f);
            }
        }
        names = o.names;
    }
    let results = Results::combine(&parts)?;
    let wall = started.elapsed().as_secs_f64();
    let summary = Summary {
        version: env!("CARGO_PKG_VERSION").to_string(),
        command: std::env::args().collect::<Vec<_>>().join(" "),
        conventions: "phi over the free area (box minus intruders); forces on the intruders along +x/+y in T_0/r \
                      (forces_thermal: T_s/r); pressure = collisional virial in T_0/r^2; time in r sqrt(m/T_0); \
                      standard errors by block averaging; sigma = Gaussian-fit width of the per-interval values"
            .into(),
        results: results.clone(),
        state_digests: digests,
        collisions_per_cpu_second: if cpu > 0.0 { collisions as f64 / cpu } else { 0.0 },
        collisions_per_wall_second: collisions as f64 / wall,
        wall_seconds: wall,
    };
    Ok((results, summary, names, forces))
}

/// The force-distribution figure, when there are intruders and at least two intervals. Everything measured is
/// written already: a figure that cannot be drawn is a warning, not a failure.
fn draw_figure(
    figure: &Path,
    results: &Results,
    names: &[String],
    forces: &[Vec<[f64; 2]>],
    say: &(dyn Fn(&str) + Sync),
) {
    if names.is_empty() || results.intervals < 2 {
        return;
    }
    let caption = format!(
        "phi = {}, alpha = {}, {} intervals of tau = {}",
        results.packing_fraction, results.restitution, results.intervals, results.tau
    );
    if let Err(e) =
        crate::plot::distribution::draw_force_distribution(figure, names, forces, &caption)
    {
        say(&format!("warning: {} not drawn: {e}", figure.display()));
    }
}

/// One replica of a run: where it writes and what it runs.
struct Replica<'a> {
    point: &'a StatePoint,
    geometry: &'a Configuration,
    description: &'a RunDescription,
    dir: PathBuf,
    k: usize,
    trajectory: Option<&'a Trajectory>,
}

/// What one replica hands back.
struct ReplicaOutcome {
    results: Results,
    digest: u64,
    cpu_seconds: f64,
    collisions: u64,
    /// Per interval, `[F_x, F_y]` on every intruder (T_0/r).
    forces: Vec<Vec<[f64; 2]>>,
    names: Vec<String>,
}

impl ReplicaOutcome {
    /// The outcome of the finished replica `sim`, which spent `cpu_seconds` on `collisions` collisions.
    fn of(sim: &Simulation, cpu_seconds: f64, collisions: u64) -> Self {
        ReplicaOutcome {
            results: sim.results(),
            digest: sim.engine().state_digest(),
            cpu_seconds,
            collisions,
            forces: sim.records().iter().map(|r| r.force.clone()).collect(),
            names: sim.intruder_names().to_vec(),
        }
    }
}

/// What `md` adds to the replica runner: the progress count and the trajectory frames.
struct MdHooks<'a> {
    progress: &'a dyn Progress,
    frames: Option<TrajectoryWriter>,
}

impl ReplicaHooks for MdHooks<'_> {
    fn round(&mut self, set: &ReplicaSet, ran: u64) -> crate::Result<()> {
        if let Some(f) = self.frames.as_mut() {
            f.record(&set.sims()[0])?;
        }
        self.progress.advance(ran);
        Ok(())
    }
}

/// The simulation of a replica: `sim` for a new run, else from its checkpoint (or from its seed again if the run
/// was stopped before its first checkpoint).
fn replica_simulation(
    r: &Replica<'_>,
    sim: Option<Simulation>,
    checkpoint: &Path,
    say: &(dyn Fn(&str) + Sync),
) -> anyhow::Result<Simulation> {
    let seed = r.description.seed(r.k);
    Ok(match sim {
        Some(s) => s,
        None if checkpoint.exists() => Simulation::load_checkpoint_expecting(
            checkpoint,
            Simulation::settings_digest_of(r.point, r.geometry, &r.description.settings, seed),
        )?,
        None => {
            // Killed before its first checkpoint (during the warm-up): nothing was measured; the replica starts
            // again from its seed, which gives the same trajectory.
            say(&format!(
                "{}: no checkpoint yet (the run was stopped during its warm-up); starting the replica again",
                checkpoint.display()
            ));
            Simulation::new(r.point, r.geometry, &r.description.settings, seed)?
        }
    })
}

fn run_replica(
    r: &Replica<'_>,
    sim: Option<Simulation>,
    progress: &dyn Progress,
    say: &(dyn Fn(&str) + Sync),
) -> anyhow::Result<ReplicaOutcome> {
    crate::io::fs::create_dir_all(&r.dir)?;
    let checkpoint = r.dir.join("checkpoint.json");
    let seed = r.description.seed(r.k);
    let sim = replica_simulation(r, sim, &checkpoint, say)?;
    progress.advance(sim.records().len() as u64);
    let wanted = r.description.settings.intervals;
    if sim.records().len() > wanted {
        say(&format!(
            "note: {} already has {} intervals, more than the {wanted} asked for: nothing to run, and the results \
             are those of all {} (a run never drops what it measured)",
            r.dir.display(),
            sim.records().len(),
            sim.records().len()
        ));
    }
    // Validated: 0 < checkpoint_minutes <= a year.
    let period = Duration::from_secs_f64(r.description.settings.checkpoint_minutes * 60.0);
    let description = r.description;
    let mut set = ReplicaSet::new(vec![sim])
        .with_checkpoints(vec![checkpoint], period)
        .with_logs(&[r.dir.join("intervals.csv")], |sim| {
            intervals_header(description, sim, seed)
        })?;
    let cpu0 = thread_cpu_seconds();
    let collisions0 = set.sims()[0].engine().counters().disk_collisions;
    // The first checkpoint right after the warm-up: a run stopped at any time later resumes.
    let cold = !set.sims()[0].is_warmed_up();
    set.warm_up(true)?;
    if let (true, Some((false, change))) = (cold, set.sims()[0].warm_up_settled()) {
        say(&unsettled_warning(&r.dir, &set.sims()[0], change));
    }
    let mut frames = match r.trajectory {
        Some(spec) => Some(TrajectoryWriter::open(spec, r.geometry)?),
        None => None,
    };
    if let Some(f) = frames
        .as_mut()
        .filter(|_| set.sims()[0].records().is_empty())
    {
        f.record(&set.sims()[0])?;
    }
    let mut hooks = MdHooks { progress, frames };
    set.run(
        &StopRule::intervals(description.settings.intervals),
        &mut hooks,
    )?;
    set.sync_logs()?;
    set.save_checkpoints()?;
    let sim = &set.sims()[0];
    sim.engine().validate_state()?;
    let cpu = match (cpu0, thread_cpu_seconds()) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    };
    Ok(ReplicaOutcome::of(
        sim,
        cpu,
        sim.engine().counters().disk_collisions - collisions0,
    ))
}

/// The warning for a warm-up that ended without the temperature settling.
fn unsettled_warning(dir: &Path, sim: &Simulation, change: f64) -> String {
    let change = if change == f64::MAX {
        "a temperature of 0 or beyond range".to_string()
    } else {
        format!("{:.1} %", 100.0 * change)
    };
    format!(
        "warning: {}: the warm-up ended after {:.0} collisions per disk without the temperature settling (its last \
         two steps differ by {change}, more than {} %): the intervals may hold the transient; raise `warmup` \
         (or check `kick_rate` and `collapse_time`)",
        dir.display(),
        sim.warm_up_collisions_per_disk().unwrap_or(0.0),
        100.0 * crate::md::simulation::WARMUP_TOLERANCE
    )
}

fn write_structure(path: &Path, results: &Results) -> anyhow::Result<()> {
    let s = &results.structure;
    let error = |i: usize, c: usize| s.errors.get(i).and_then(|e| e[c]).unwrap_or(f64::NAN);
    let rows: Vec<Vec<f64>> = (0..s.k.len())
        .map(|i| {
            vec![
                s.k[i],
                s.density_density[i],
                s.density_temperature[i],
                s.temperature_temperature[i],
                s.longitudinal[i],
                s.transverse[i],
                s.wavevectors.get(i).map_or(f64::NAN, |&m| f64::from(m)),
                error(i, 0),
                error(i, 1),
                error(i, 2),
                error(i, 3),
                error(i, 4),
                s.decorrelation_samples
                    .get(i)
                    .copied()
                    .flatten()
                    .unwrap_or(f64::NAN),
            ]
        })
        .collect();
    crate::io::csv_out::write_table(
        Some(path),
        &[
            format!(
                "MD structure factors, {} samples; phi = {} (free area), alpha = {}, N = {}; units T_0, r",
                s.samples, results.packing_fraction, results.restitution, results.disks
            ),
            "estimators of docs/theory.md section 1.3 with V = free area; binned by |m|^2".into(),
            "*_error: standard error by blocking over samples (docs/md-engine.md, \"Structure-factor errors\"), combined \
             over replicas; wavevectors per shell (half plane); decorrelation_samples: the largest of the five, \
             in samples; NaN: not measured"
                .into(),
        ],
        &[
            "k",
            "S_nn",
            "S_nT",
            "S_TT",
            "S_par",
            "S_perp",
            "wavevectors",
            "S_nn_error",
            "S_nT_error",
            "S_TT_error",
            "S_par_error",
            "S_perp_error",
            "decorrelation_samples",
        ],
        &rows,
    )?;
    Ok(())
}
