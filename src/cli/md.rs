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
use crate::geometry::Configuration;
use crate::io::config::{ConfigFile, StateOverrides};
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
    /// Overwrite an existing output folder.
    #[arg(long)]
    pub force: bool,
    /// Continue the run in this folder from its checkpoints.
    #[arg(long, conflicts_with_all = ["config", "phi", "alpha", "tau", "seed", "kick_rate", "schedule", "replicas", "warmup", "samples"])]
    pub resume: Option<PathBuf>,
    /// Independent replicas (seeds seed, seed+1, ...) run in parallel and combined.
    #[arg(long)]
    pub replicas: Option<usize>,
}

/// What `run.json` holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct RunDescription {
    version: String,
    command: String,
    phi: f64,
    alpha: f64,
    radius: f64,
    driving: Driving,
    box_side: f64,
    intruders: Vec<crate::geometry::Intruder>,
    settings: MdSettings,
    replicas: usize,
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

/// Run `grancasimir md`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let started = Instant::now();
    let (description, out, fresh) = match &args.resume {
        Some(dir) => {
            let path = dir.join("run.json");
            let mut d: RunDescription = crate::io::checkpoint::load_json(&path)
                .with_context(|| format!("cannot resume from {}", dir.display()))?;
            if let Some(n) = args.intervals {
                d.settings.intervals = n;
            }
            (d, dir.clone(), false)
        }
        None => (describe(&args)?, args.out.clone(), true),
    };
    let point = StatePoint::new(description.phi, description.alpha)?
        .with_disk_radius(description.radius)?;
    let point = match description.driving {
        Driving::Strength(xi) => point.with_driving_strength(xi)?,
        Driving::Temperature(t) => point.with_temperature(t)?,
    };
    let geometry = Configuration::new(
        description.box_side,
        description.intruders.clone(),
        description.radius,
    )?;
    print_warnings(&point.warnings());
    print_warnings(geometry.warnings());
    let replicas = description.replicas;
    if fresh {
        if out.exists() {
            if !args.force {
                return Err(crate::Error::OutputExists { path: out.clone() }.into());
            }
            std::fs::remove_dir_all(&out)
                .with_context(|| format!("cannot remove {}", out.display()))?;
        }
        std::fs::create_dir_all(&out)
            .with_context(|| format!("cannot create {}", out.display()))?;
        crate::io::checkpoint::save_json(&out.join("run.json"), &description)?;
    }
    let total = (description.settings.intervals * replicas) as u64;
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} intervals, {elapsed} elapsed, ETA {eta}",
        )
        .expect("valid template"),
    );
    let outcomes: Vec<anyhow::Result<ReplicaOutcome>> = (0..replicas)
        .into_par_iter()
        .map(|k| {
            run_replica(
                &point,
                &geometry,
                &description,
                &replica_dir(&out, replicas, k),
                k,
                fresh,
                &bar,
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
    std::fs::write(out.join("summary.json"), text)
        .with_context(|| format!("cannot write {}", out.join("summary.json").display()))?;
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
    print_summary(&results, &summary, &out);
    Ok(())
}

fn describe(args: &Args) -> anyhow::Result<RunDescription> {
    let file = ConfigFile::load_optional(args.config.as_deref())?;
    let point = file.state_point(
        StateOverrides {
            phi: args.phi,
            alpha: args.alpha,
            ..Default::default()
        },
        (Some(0.66), Some(0.8)),
    )?;
    let geometry = match file.configuration(point.disk_radius())? {
        Some(g) => g,
        None => Configuration::reference_pair(200.0, 10.0, 30.0)?,
    };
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
    settings.validate()?;
    let replicas = args.replicas.unwrap_or(1);
    if replicas == 0 {
        return Err(crate::Error::out_of_range("replicas", 0.0, "replicas >= 1").into());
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
    fresh: bool,
    bar: &ProgressBar,
) -> anyhow::Result<ReplicaOutcome> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let checkpoint = dir.join("checkpoint.json");
    let seed = description.settings.seed + k as u64;
    let mut sim = if fresh {
        Simulation::new(point, geometry, &description.settings, seed)?
    } else {
        Simulation::load_checkpoint(&checkpoint)?
    };
    let csv_path = dir.join("intervals.csv");
    // Rewrite the CSV from the records in the state (rows written after the last checkpoint are re-run).
    let mut csv = std::io::BufWriter::new(
        std::fs::File::create(&csv_path)
            .with_context(|| format!("cannot write {}", csv_path.display()))?,
    );
    writeln!(
        csv,
        "# grancasimir {} md, seed {seed}",
        env!("CARGO_PKG_VERSION")
    )?;
    writeln!(
        csv,
        "# phi = {} (free area), alpha = {}, L = {}, N = {}, tau = {} collisions per disk; forces on the \
         intruders in T_0/r, pressure in T_0/r^2, time in r sqrt(m/T_0)",
        description.phi,
        description.alpha,
        description.box_side,
        sim.engine().disk_count(),
        description.settings.tau
    )?;
    writeln!(csv, "{}", IntervalRecord::csv_header(sim.intruder_names()))?;
    for r in sim.records() {
        writeln!(csv, "{}", r.csv_row())?;
    }
    csv.flush()?;
    bar.inc(sim.records().len() as u64);
    let cpu0 = crate::cli::bench::thread_cpu_seconds();
    let collisions0 = sim.engine().counters().disk_collisions;
    let period = std::time::Duration::from_secs_f64(description.settings.checkpoint_minutes * 60.0);
    let mut last_checkpoint = Instant::now();
    sim.warm_up();
    while sim.records().len() < description.settings.intervals {
        let record = sim.run_interval().clone();
        writeln!(csv, "{}", record.csv_row())?;
        csv.flush()?;
        bar.inc(1);
        if last_checkpoint.elapsed() >= period {
            sim.save_checkpoint(&checkpoint)?;
            last_checkpoint = Instant::now();
        }
    }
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
    let rows: Vec<Vec<f64>> = (0..s.k.len())
        .map(|i| {
            vec![
                s.k[i],
                s.density_density[i],
                s.density_temperature[i],
                s.temperature_temperature[i],
                s.longitudinal[i],
                s.transverse[i],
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
        ],
        &["k", "S_nn", "S_nT", "S_TT", "S_par", "S_perp"],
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
