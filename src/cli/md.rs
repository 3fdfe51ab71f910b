//! `grancasimir md`: run the event-driven MD engine, write per-interval CSV, checkpoints and a summary.
//!
//! Output folder (default `md-output`, refused if it exists unless `--force`):
//! * `run.json`: everything needed to resume (state point, geometry, settings, seeds);
//! * `intervals.csv` (or `replica-K/intervals.csv` with `--replicas`): one row per interval, flushed each
//!   interval; forces in `T_0/r`;
//! * `replica-K/checkpoint.json` (also `checkpoint.json` for one replica): the complete engine state, every
//!   `checkpoint_minutes` and at the end, always at an interval boundary, so `--resume DIR` continues with
//!   bitwise the same trajectory as an uninterrupted run;
//! * `summary.json`: mean, standard error (block averaging) and Gaussian sigma of `F_x`, `F_y` per intruder,
//!   `T_s/T_0`, collision frequency, pressure, guard firings, collisions per second;
//! * `structure.csv`: the structure factors binned by `|k|`;
//! * `force-distribution.png`: per intruder, the histograms of the per-interval `F_x` and `F_y` with their
//!   Gaussian fits (all replicas pooled; written when there are intruders and at least two intervals).

use crate::cli::print_warnings;
use crate::config::{ConfigFile, StateOverrides};
use crate::geometry::Configuration;
use crate::io::folder::RunFolderGuard;
use crate::md::statistics::SeriesStatistics;
use crate::md::{IntervalRecord, KickSchedule, MdSettings, Results, Simulation};
use crate::state_point::{Driving, StatePoint};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `grancasimir md`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Configuration file (TOML: state keys, box_side, `[[intruder]]`, `[md]`). Without it: the SSW12 reference
    /// system (L = 200, R = 10, D = 30, phi = 0.66, alpha = 0.8).
    pub config: Option<PathBuf>,
    /// Packing fraction over the free area (box minus intruders).
    #[arg(long)]
    pub phi: Option<f64>,
    /// Restitution coefficient.
    #[arg(long)]
    pub alpha: Option<f64>,
    /// Number of intervals (with --resume: the total to reach).
    #[arg(long)]
    pub intervals: Option<usize>,
    /// Interval length in collisions per disk.
    #[arg(long)]
    pub tau: Option<f64>,
    /// Warm-up in collisions per disk.
    #[arg(long)]
    pub warmup: Option<f64>,
    /// Random seed (replica k uses seed + k).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Kicks per disk per Enskog collision time.
    #[arg(long)]
    pub kick_rate: Option<f64>,
    /// Kick schedule.
    #[arg(long, value_enum)]
    pub schedule: Option<KickSchedule>,
    /// Structure-factor samples per interval (0: off).
    #[arg(long)]
    pub samples: Option<usize>,
    /// Output folder.
    #[arg(long, default_value = "md-output")]
    pub out: PathBuf,
    /// Replace an existing output folder, if it is a grancasimir run folder not in use (never anything else); the
    /// old results stay until the new run completes.
    #[arg(long)]
    pub force: bool,
    /// Minutes between checkpoints (default: the configuration's `checkpoint_minutes`, 5); the first is written
    /// right after the warm-up.
    #[arg(long)]
    pub checkpoint_minutes: Option<f64>,
    /// Continue the run in this folder from its checkpoints, with the settings it holds (only --intervals and
    /// --checkpoint-minutes may be given with it).
    #[arg(long, conflicts_with_all = ["config", "phi", "alpha", "tau", "seed", "kick_rate", "schedule", "replicas", "warmup", "samples", "out", "force"])]
    pub resume: Option<PathBuf>,
    /// Independent replicas (seeds seed, seed+1, ...) run in parallel and combined.
    #[arg(long)]
    pub replicas: Option<usize>,
    /// Write trajectory frames of replica 0 to FILE in extended XYZ (intruders and disks, positions,
    /// velocities, radii, the box; OVITO and ASE read it), one frame at the end of every --every intervals; with
    /// --resume the frames are appended. docs/md-engine.md, "Trajectories".
    #[arg(long, value_name = "FILE")]
    pub trajectory: Option<PathBuf>,
    /// With --trajectory: a frame every this many intervals (default 1).
    #[arg(long, value_name = "INTERVALS", requires = "trajectory")]
    pub every: Option<usize>,
}

/// Where `md --trajectory` writes and how often.
#[derive(Debug, Clone)]
struct TrajectorySpec {
    path: PathBuf,
    every: usize,
    append: bool,
}

/// The trajectory writer of one replica: frames at interval boundaries.
struct TrajectoryWriter {
    path: PathBuf,
    file: std::io::BufWriter<std::fs::File>,
    every: usize,
    intruders: Vec<([f64; 2], f64)>,
}

impl TrajectoryWriter {
    fn open(spec: &TrajectorySpec, geometry: &Configuration) -> anyhow::Result<Self> {
        let file = std::fs::OpenOptions::new()
            .create(true)
            .write(true)
            .append(spec.append)
            .truncate(!spec.append)
            .open(&spec.path)
            .map_err(|e| crate::Error::io(&spec.path, e))?;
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
    fn record(&mut self, sim: &Simulation) -> anyhow::Result<()> {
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
            .map_err(|e| crate::Error::io(&self.path, e).into())
    }
}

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
}

/// Summary written to `summary.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Summary {
    version: String,
    command: String,
    conventions: String,
    results: Results,
    state_digests: Vec<String>,
    collisions_per_cpu_second: f64,
    collisions_per_wall_second: f64,
    wall_seconds: f64,
}

fn replica_dir(out: &Path, replicas: usize, k: usize) -> PathBuf {
    if replicas == 1 {
        out.to_path_buf()
    } else {
        out.join(format!("replica-{k}"))
    }
}

/// The digest of a run's settings as `run.json` gives them (without `intervals`, `checkpoint_minutes` and the
/// labels `version` and `command`), kept in the folder's marker and compared on resume.
fn description_digest(d: &RunDescription) -> u64 {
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

/// Run `grancasimir md`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let started = Instant::now();
    let (description, fresh, run_file) = match &args.resume {
        Some(dir) => {
            let path = dir.join("run.json");
            let d: RunDescription = crate::io::checkpoint::load_json(&path).with_context(|| {
                format!(
                    "cannot resume from {}: is it an `md` run folder?",
                    dir.display()
                )
            })?;
            d.settings
                .validate()
                .map_err(|e| crate::config::in_file(e, &path))?;
            if d.replicas == 0 {
                return Err(crate::config::in_file(
                    crate::Error::out_of_range("replicas", 0.0, "replicas >= 1"),
                    &path,
                )
                .into());
            }
            (d, false, Some(path))
        }
        None => (describe(&args)?, true, None),
    };
    let in_run_file = |e: crate::Error| match &run_file {
        Some(p) => crate::config::in_file(e, p),
        None => e,
    };
    let point = description.state_point().map_err(in_run_file)?;
    let geometry = description.configuration().map_err(in_run_file)?;
    let mut description = description;
    if let Some(n) = args.intervals.filter(|_| !fresh) {
        description.settings.intervals = n;
    }
    if let Some(m) = args.checkpoint_minutes {
        description.settings.checkpoint_minutes = m;
    }
    description.settings.validate().map_err(flag_error)?;
    let replicas = description.replicas;
    let digest = description_digest(&description);
    let trajectory = match &args.trajectory {
        Some(path) => {
            let every = args.every.unwrap_or(1);
            if every == 0 {
                return Err(crate::Error::out_of_range(
                    "--every",
                    0.0,
                    "every >= 1 (intervals between trajectory frames)",
                )
                .into());
            }
            Some(TrajectorySpec {
                path: path.clone(),
                every,
                append: !fresh,
            })
        }
        None => None,
    };
    // Every check (ranges, geometry, placement, budget) before the folder is made or replaced.
    let (guard, sims) = match &args.resume {
        None => {
            let sims: Vec<Simulation> = (0..replicas)
                .into_par_iter()
                .map(|k| start_replica(&description, k, args.config.as_deref()))
                .collect::<anyhow::Result<_>>()?;
            let guard = RunFolderGuard::create(&args.out, args.force, "md", Some(digest))?;
            crate::io::checkpoint::save_json(&guard.dir().join("run.json"), &description)?;
            (guard, sims.into_iter().map(Some).collect::<Vec<_>>())
        }
        Some(dir) => {
            let guard = RunFolderGuard::resume(dir, "md", digest, &dir.join("run.json"))?;
            (guard, vec![None; replicas])
        }
    };
    print_warnings(&point.warnings());
    print_warnings(geometry.warnings());
    let out = guard.dir().to_path_buf();
    let total = (description.settings.intervals * replicas) as u64;
    let bar = ProgressBar::new(total);
    if !crate::cli::flags::progress_shown() {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} intervals, {elapsed} elapsed, ETA {eta}")
    {
        bar.set_style(style);
    }
    let outcomes: Vec<anyhow::Result<ReplicaOutcome>> = sims
        .into_par_iter()
        .enumerate()
        .map(|(k, sim)| {
            run_replica(
                &point,
                &geometry,
                &description,
                &replica_dir(&out, replicas, k),
                k,
                sim,
                &bar,
                trajectory.as_ref().filter(|_| k == 0),
            )
        })
        .collect();
    bar.finish_and_clear();
    let mut parts = Vec::new();
    let mut digests = Vec::new();
    let mut cpu = 0.0;
    let mut collisions = 0u64;
    let mut names = Vec::new();
    // Per intruder, the per-interval forces of all replicas.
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
    let text = serde_json::to_string_pretty(&summary)?;
    crate::io::folder::write_result(&out.join("summary.json"), &text)?;
    write_structure(&out.join("structure.csv"), &results)?;
    let figure = out.join("force-distribution.png");
    if !names.is_empty() && results.intervals >= 2 {
        let caption = format!(
            "phi = {}, alpha = {}, {} intervals of tau = {}",
            results.packing_fraction, results.restitution, results.intervals, results.tau
        );
        // Everything measured is written already: a figure that cannot be drawn is a warning, not a failure.
        if let Err(e) =
            crate::plot::distribution::draw_force_distribution(&figure, &names, &forces, &caption)
        {
            eprintln!("warning: {} not drawn: {e}", figure.display());
        }
    }
    let out = guard.finish()?;
    print_summary(&results, &summary, &out);
    Ok(())
}

/// An error of the system's size (named `box_side`, a key of the configuration file only) names the file.
fn box_side_in_file(e: crate::Error, config: Option<&Path>) -> crate::Error {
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
fn flag_error(e: crate::Error) -> crate::Error {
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

fn describe(args: &Args) -> anyhow::Result<RunDescription> {
    let file = ConfigFile::load_optional(args.config.as_deref())?;
    describe_from(&file, args.config.as_deref(), None, args)
}

/// The description of a new run as `md` without `--resume` makes it: the state keys, geometry and `[md]` of
/// `file` (read from `path`, if any) with the flags of `args` applied (its `config` is not read), the reference
/// pair if the file has no geometry; `geometry`, if given, replaces the file's. Every setting is checked (ranges
/// named as the flags); the placement and the time budget are checked by [`start_replica`].
///
/// # Errors
/// Out-of-range values or an invalid geometry, with the messages of `md`.
pub fn describe_from(
    file: &ConfigFile,
    path: Option<&Path>,
    geometry: Option<Configuration>,
    args: &Args,
) -> anyhow::Result<RunDescription> {
    let point = file.state_point(
        StateOverrides {
            phi: args.phi,
            alpha: args.alpha,
            ..Default::default()
        },
        (Some(0.66), Some(0.8)),
    )?;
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
    })
}

fn run_replica(
    point: &StatePoint,
    geometry: &Configuration,
    description: &RunDescription,
    dir: &Path,
    k: usize,
    sim: Option<Simulation>,
    bar: &ProgressBar,
    trajectory: Option<&TrajectorySpec>,
) -> anyhow::Result<ReplicaOutcome> {
    std::fs::create_dir_all(dir).map_err(|e| crate::Error::io(dir, e))?;
    let checkpoint = dir.join("checkpoint.json");
    let seed = description.seed(k);
    let mut sim = match sim {
        Some(s) => s,
        None if checkpoint.exists() => Simulation::load_checkpoint_expecting(
            &checkpoint,
            Simulation::settings_digest_of(point, geometry, &description.settings, seed),
        )?,
        None => {
            // Killed before its first checkpoint (during the warm-up): nothing was measured; the replica starts
            // again from its seed, which gives the same trajectory.
            eprintln!(
                "{}: no checkpoint yet (the run was stopped during its warm-up); starting the replica again",
                checkpoint.display()
            );
            Simulation::new(point, geometry, &description.settings, seed)?
        }
    };
    let csv_path = dir.join("intervals.csv");
    let csv_error = |e: std::io::Error| crate::Error::io(&csv_path, e);
    // Rewrite the CSV from the records in the state (rows written after the last checkpoint are re-run).
    crate::io::folder::write_result(&csv_path, &intervals_csv(description, &sim, seed))?;
    let mut csv = std::io::BufWriter::new(
        std::fs::OpenOptions::new()
            .append(true)
            .open(&csv_path)
            .map_err(csv_error)?,
    );
    bar.inc(sim.records().len() as u64);
    let cpu0 = crate::cli::bench::thread_cpu_seconds();
    let collisions0 = sim.engine().counters().disk_collisions;
    // Validated: 0 < checkpoint_minutes <= a year.
    let period = std::time::Duration::from_secs_f64(description.settings.checkpoint_minutes * 60.0);
    if !sim.is_warmed_up() {
        sim.warm_up();
        // The first checkpoint right after the warm-up: a run stopped at any time later resumes.
        sim.save_checkpoint(&checkpoint)?;
    }
    let mut frames = match trajectory {
        Some(spec) => Some(TrajectoryWriter::open(spec, geometry)?),
        None => None,
    };
    if let Some(f) = frames.as_mut().filter(|_| sim.records().is_empty()) {
        f.record(&sim)?;
    }
    let mut last_checkpoint = Instant::now();
    while sim.records().len() < description.settings.intervals {
        let record = sim.run_interval().clone();
        if let Some(f) = frames.as_mut() {
            f.record(&sim)?;
        }
        writeln!(csv, "{}", record.csv_row()).map_err(csv_error)?;
        csv.flush().map_err(csv_error)?;
        bar.inc(1);
        if last_checkpoint.elapsed() >= period {
            sim.save_checkpoint(&checkpoint)?;
            last_checkpoint = Instant::now();
        }
    }
    csv.get_ref().sync_all().map_err(csv_error)?;
    sim.save_checkpoint(&checkpoint)?;
    sim.engine().validate_state()?;
    let cpu = match (cpu0, crate::cli::bench::thread_cpu_seconds()) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    };
    let collisions = sim.engine().counters().disk_collisions - collisions0;
    Ok(ReplicaOutcome {
        results: sim.results(),
        digest: sim.engine().state_digest(),
        cpu_seconds: cpu,
        collisions,
        forces: sim.records().iter().map(|r| r.force.clone()).collect(),
        names: sim.intruder_names().to_vec(),
    })
}

/// The text of `intervals.csv` for the intervals `sim` (seed `seed`) has measured: header lines and one row each.
fn intervals_csv(description: &RunDescription, sim: &Simulation, seed: u64) -> String {
    let mut text = format!(
        "# grancasimir {} md, seed {seed}\n# phi = {} (free area), alpha = {}, L = {}, N = {}, tau = {} collisions \
         per disk; forces on the intruders in T_0/r, pressure in T_0/r^2, time in r sqrt(m/T_0)\n{}\n",
        env!("CARGO_PKG_VERSION"),
        description.phi,
        description.alpha,
        description.box_side,
        sim.engine().disk_count(),
        description.settings.tau,
        IntervalRecord::csv_header(sim.intruder_names())
    );
    for r in sim.records() {
        text.push_str(&r.csv_row());
        text.push('\n');
    }
    text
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
    let guard = if std::fs::symlink_metadata(dir).is_ok() {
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
    let description: RunDescription =
        crate::io::checkpoint::load_json(&path).with_context(|| {
            format!(
                "cannot resume from {}: is it an `md` run folder?",
                dir.display()
            )
        })?;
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
    let checkpoint = replica_dir(dir, description.replicas, k).join("checkpoint.json");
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

fn print_summary(results: &Results, summary: &Summary, out: &Path) {
    println!(
        "N = {}, phi = {} (free area), alpha = {}, {} intervals of tau = {} collisions per disk",
        results.disks,
        results.packing_fraction,
        results.restitution,
        results.intervals,
        results.tau
    );
    for f in &results.forces {
        println!(
            "intruder {}: F_x = {} (sigma {}), F_y = {} (sigma {})  [T_0/r]",
            f.name,
            mean_and_error(&f.force_x, 5),
            spread(&f.force_x, 4),
            mean_and_error(&f.force_y, 5),
            spread(&f.force_y, 4)
        );
    }
    println!(
        "T_s/T_0 = {}; collision frequency {} (Enskog at T_0: {:.5}); pressure {} T_0/r^2",
        mean_and_error(&results.temperature_ratio, 5),
        mean_and_error(&results.collision_frequency, 5),
        results.enskog_collision_frequency,
        mean_and_error(&results.pressure, 5)
    );
    println!(
        "collapse guard fired {} times in {} collisions; {:.0} collisions per CPU-second; wrote {}",
        results.guard_firings,
        results.collisions,
        summary.collisions_per_cpu_second,
        out.display()
    );
}

/// `mean +- error`, or `mean +- n/a` when one sample cannot give an error.
fn mean_and_error(s: &SeriesStatistics, digits: usize) -> String {
    if s.samples < 2 {
        format!("{:.digits$} +- n/a", s.mean)
    } else {
        format!("{:.digits$} +- {:.digits$}", s.mean, s.standard_error)
    }
}

/// The Gaussian sigma, or `n/a` from one sample.
fn spread(s: &SeriesStatistics, digits: usize) -> String {
    if s.samples < 2 {
        "n/a".to_string()
    } else {
        format!("{:.digits$}", s.sigma)
    }
}
