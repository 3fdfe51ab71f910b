//! `grancasimir md`: run the event-driven MD engine, write per-interval CSV, checkpoints and a summary (the
//! study and its folder: [`crate::study::md`]).

use crate::cli::flags::TerminalProgress;
use crate::config::ConfigFile;
use crate::md::statistics::SeriesStatistics;
use crate::md::{KickSchedule, Results};
use crate::study::md::{MdOverrides, MdRun, MdStart, Summary, TrajectorySpec};
use std::path::{Path, PathBuf};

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
    /// old results stay until the new run completes. With --trajectory: also replace an existing FILE, if it is a
    /// trajectory grancasimir wrote.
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
    /// --resume the frames are appended. FILE's folder must exist (or be the run folder); an existing FILE is
    /// replaced only with --force and only if it is a trajectory grancasimir wrote. docs/md-engine.md,
    /// "Trajectories".
    #[arg(long, value_name = "FILE")]
    pub trajectory: Option<PathBuf>,
    /// Run only shard K of N of the replicas (those k with k mod N = K - 1, seeds as in a whole run) into
    /// OUT/shards/K/; continue it with `--resume OUT/shards/K`, combine the finished shards with `--merge OUT`.
    /// docs/md-engine.md, "Sharded runs".
    #[arg(long, value_name = "K/N", value_parser = parse_shard, conflicts_with = "resume")]
    pub shard: Option<crate::validation::shard::ShardSpec>,
    /// Merge the finished shards of the sharded run in this folder into its summary.json, structure.csv and
    /// figure, bitwise those of a single-process run of the same replicas (the shards are only read).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["config", "phi", "alpha", "intervals", "tau", "seed", "kick_rate", "schedule", "replicas", "warmup", "samples", "force", "checkpoint_minutes", "resume", "shard", "trajectory"])]
    pub merge: Option<PathBuf>,
    /// With --trajectory: a frame every this many intervals (default 1).
    #[arg(long, value_name = "INTERVALS", requires = "trajectory")]
    pub every: Option<usize>,
}

impl Args {
    /// The settings of a new run that the flags give over the configuration file's.
    pub fn overrides(&self) -> MdOverrides {
        MdOverrides {
            phi: self.phi,
            alpha: self.alpha,
            intervals: self.intervals,
            tau: self.tau,
            warmup: self.warmup,
            seed: self.seed,
            kick_rate: self.kick_rate,
            schedule: self.schedule,
            samples: self.samples,
            checkpoint_minutes: self.checkpoint_minutes,
            replicas: self.replicas,
            shard: self.shard,
        }
    }
}

fn parse_shard(text: &str) -> Result<crate::validation::shard::ShardSpec, String> {
    crate::validation::shard::ShardSpec::parse(text).map_err(|e| e.to_string())
}

/// The validated settings of the run the flags ask for.
fn settings(args: &Args) -> anyhow::Result<MdRun> {
    let start = match &args.resume {
        Some(dir) => MdStart::Resume(dir.clone()),
        None => {
            let file = ConfigFile::load_optional(args.config.as_deref())?;
            let description = crate::study::md::describe_from(
                &file,
                args.config.as_deref(),
                None,
                &args.overrides(),
            )?;
            MdStart::New {
                description: Box::new(description),
                config: args.config.clone(),
                out: args.out.clone(),
                force: args.force,
            }
        }
    };
    let trajectory = args.trajectory.as_ref().map(|path| TrajectorySpec {
        path: path.clone(),
        every: args.every.unwrap_or(1),
        append: args.resume.is_some(),
    });
    Ok(MdRun {
        start,
        intervals: args.intervals,
        checkpoint_minutes: args.checkpoint_minutes,
        trajectory,
    })
}

/// Run `grancasimir md`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(dir) = &args.merge {
        let outcome = crate::study::md::merge(dir, &|line: &str| eprintln!("{line}"))?;
        print_summary(&outcome.results, &outcome.summary, &outcome.out);
        return Ok(());
    }
    let run = settings(&args)?;
    let progress = TerminalProgress::new();
    let outcome = crate::study::md::run(&run, &progress, &|line: &str| eprintln!("{line}"))?;
    print_summary(&outcome.results, &outcome.summary, &outcome.out);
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
    let speed = if summary.collisions_per_cpu_second > 0.0 {
        format!(
            "{:.0} collisions per CPU-second",
            summary.collisions_per_cpu_second
        )
    } else {
        "no collisions run by this command".to_string()
    };
    println!(
        "collapse guard fired {} times in {} collisions; {speed}; wrote {}",
        results.guard_firings,
        results.collisions,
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
