//! The measurement driver: warm-up, intervals of `tau` collisions per disk, observers, results, checkpoints.
//!
//! ```no_run
//! use grancasimir::{md::{MdSettings, Simulation}, Configuration, StatePoint};
//! let point = StatePoint::new(0.24, 0.8)?;
//! let geometry = Configuration::reference_pair(200.0, 10.0, 30.0)?;
//! let mut sim = Simulation::new(&point, &geometry, &MdSettings::default(), 1)?;
//! sim.warm_up();
//! sim.run_intervals(10, |record| println!("{:?}", record.force));
//! let results = sim.results();
//! println!("F_x on A = {} +- {}", results.forces[0].force_x.mean, results.forces[0].force_x.standard_error);
//! # Ok::<(), grancasimir::Error>(())
//! ```
//!
//! # Measured quantities (units: `T_0`, `r`, `m`; time `r sqrt(m/T_0)`)
//! * Force on intruder `k` in one interval: the momentum given to it by disk collisions during the interval
//!   divided by the interval's duration, in `T_0/r` (and in `T_s/r` with the interval's own temperature).
//! * `T_s`: kinetic temperature `sum m v^2/(2N)` averaged over the samples of the interval.
//! * Collision frequency per disk: `2 C/(N Delta t)` with `C` the disk-disk collisions of the interval.
//! * Pressure (collisional virial, 2D): `P = [N T + sum_coll |r_ij| J_ij / (2 Delta t)] / A_free`, with
//!   `J_ij` the impulse of a disk-disk collision; intruder collisions are not included. In `T_0/r^2`.
//! * Warm-up (discarded): `warmup` collisions per disk, then steps of 20 collisions per disk until two successive
//!   steps have mean temperatures within 3 % (at most 10 steps).

use super::engine::{Engine, EngineCounters};
use super::observers::StructureAccumulator;
use super::statistics::{ForceStatistics, SeriesStatistics};
use super::MdSettings;
use crate::error::{Error, Result};
use crate::geometry::Configuration;
use crate::state_point::StatePoint;
use serde::{Deserialize, Serialize};

/// One measurement interval.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IntervalRecord {
    /// Interval number, from 0.
    pub index: usize,
    /// Start time (time).
    pub start_time: f64,
    /// Duration (time).
    pub duration: f64,
    /// Disk-disk collisions in the interval.
    pub collisions: u64,
    /// Force `[F_x, F_y]` on every intruder, in `T_0/r`.
    pub force: Vec<[f64; 2]>,
    /// Mean kinetic temperature over the interval's samples, `T_s/T_0`.
    pub temperature: f64,
    /// Collision frequency per disk (1/time).
    pub collision_frequency: f64,
    /// Collisional-virial pressure, `T_0/r^2`.
    pub pressure: f64,
    /// Collapse-guard firings in the interval.
    pub guard_firings: u64,
}

impl IntervalRecord {
    /// The CSV column names of the force `[F_x, F_y]` on the intruder named `name`.
    pub fn force_columns(name: &str) -> [String; 2] {
        [format!("F_x_{name}"), format!("F_y_{name}")]
    }

    /// The CSV header of [`IntervalRecord::csv_row`] for intruders named `names`.
    pub fn csv_header(names: &[String]) -> String {
        let mut cols = vec![
            "interval".to_string(),
            "start_time".into(),
            "duration".into(),
            "collisions".into(),
        ];
        for n in names {
            cols.extend(Self::force_columns(n));
        }
        cols.extend([
            "T_s_over_T_0".into(),
            "collision_frequency".into(),
            "pressure".into(),
            "guard_firings".into(),
        ]);
        cols.join(",")
    }

    /// One CSV row (shortest round-trip formatting of every number).
    pub fn csv_row(&self) -> String {
        let mut cells = vec![
            self.index.to_string(),
            format!("{}", self.start_time),
            format!("{}", self.duration),
            self.collisions.to_string(),
        ];
        for f in &self.force {
            cells.push(format!("{}", f[0]));
            cells.push(format!("{}", f[1]));
        }
        cells.extend([
            format!("{}", self.temperature),
            format!("{}", self.collision_frequency),
            format!("{}", self.pressure),
            self.guard_firings.to_string(),
        ]);
        cells.join(",")
    }
}

/// Structure factors, binned by `|k|` (docs/theory.md section 1.3; estimators in [`super::observers`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StructureFactors {
    /// Wavenumbers `|k|` (1/r).
    pub k: Vec<f64>,
    /// `S_nn` (1/area).
    pub density_density: Vec<f64>,
    /// `S_nT` (temperature).
    pub density_temperature: Vec<f64>,
    /// `S_TT` (temperature^2 area).
    pub temperature_temperature: Vec<f64>,
    /// `S_par` (temperature).
    pub longitudinal: Vec<f64>,
    /// `S_perp` (temperature).
    pub transverse: Vec<f64>,
    /// Number of configurations averaged.
    pub samples: u64,
    /// Wavevectors per shell (half plane: `k` and `-k` counted once).
    #[serde(default)]
    pub wavevectors: Vec<u32>,
    /// Standard errors of `[S_nn, S_nT, S_TT, S_par, S_perp]` per shell, by blocking over the samples of a run
    /// and combined over replicas (`None`: not measured, e.g. fewer than two samples, or a run continued from a
    /// checkpoint written before errors were measured).
    #[serde(default)]
    pub errors: Vec<[Option<f64>; 5]>,
    /// The largest decorrelation time of the five, in samples, per shell (1/2 for independent samples).
    #[serde(default)]
    pub decorrelation_samples: Vec<Option<f64>>,
}

/// Everything a run measured, with error bars.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// Number of disks `N`.
    pub disks: usize,
    /// Packing fraction over the free area.
    pub packing_fraction: f64,
    /// Disk-disk restitution.
    pub restitution: f64,
    /// Box side `L` (r).
    pub box_side: f64,
    /// Mean-field temperature `T_0` (energy).
    pub mean_field_temperature: f64,
    /// Enskog collision frequency at `T_0` (1/time).
    pub enskog_collision_frequency: f64,
    /// Number of intervals.
    pub intervals: usize,
    /// Interval length in collisions per disk.
    pub tau: f64,
    /// Warm-up discarded, in collisions per disk.
    pub warmup_collisions_per_disk: f64,
    /// Per-intruder force statistics in `T_0/r`.
    pub forces: Vec<ForceStatistics>,
    /// Per-intruder force statistics in `T_s/r` (each interval scaled by its own temperature).
    pub forces_thermal: Vec<ForceStatistics>,
    /// `T_s/T_0`.
    pub temperature_ratio: SeriesStatistics,
    /// Collision frequency per disk (1/time).
    pub collision_frequency: SeriesStatistics,
    /// Collisional-virial pressure (`T_0/r^2`).
    pub pressure: SeriesStatistics,
    /// Collapse-guard firings in the intervals.
    pub guard_firings: u64,
    /// Disk-disk collisions in the intervals.
    pub collisions: u64,
    /// Structure factors.
    pub structure: StructureFactors,
    /// Seeds of the runs combined.
    pub seeds: Vec<u64>,
}

/// A complete, checkpointable MD run: engine state, RNG state, and everything measured so far.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Simulation {
    engine: Engine,
    settings: MdSettings,
    seed: u64,
    packing_fraction: f64,
    restitution: f64,
    mean_field_temperature: f64,
    enskog_collision_frequency: f64,
    free_area: f64,
    intruder_names: Vec<String>,
    warmup_collisions_per_disk: Option<f64>,
    /// Whether the warm-up ended settled, and the relative change of the mean temperature between its last two
    /// steps (absent in checkpoints written before it was recorded).
    #[serde(default)]
    warmup_end: Option<(bool, f64)>,
    records: Vec<IntervalRecord>,
    structure: StructureAccumulator,
    /// [`Simulation::settings_digest_of`] of what the run was set up with.
    settings_digest: u64,
}

/// The warm-up has settled when the mean temperature of two successive steps (20 collisions per disk each) agrees
/// within this relative change.
pub const WARMUP_TOLERANCE: f64 = 0.03;

impl Simulation {
    /// A new run (see [`Engine::new`] for the initial state).
    ///
    /// # Errors
    /// Invalid settings or an impossible initial placement.
    pub fn new(
        point: &StatePoint,
        configuration: &Configuration,
        settings: &MdSettings,
        seed: u64,
    ) -> Result<Self> {
        let engine = Engine::new(point, configuration, settings, seed)?;
        let t0 = point.mean_field_temperature();
        Ok(Simulation {
            engine,
            settings: settings.clone(),
            seed,
            packing_fraction: point.packing_fraction(),
            restitution: point.restitution(),
            mean_field_temperature: t0,
            enskog_collision_frequency: point.enskog_collision_frequency(t0),
            free_area: configuration.free_area(),
            intruder_names: configuration
                .intruders()
                .iter()
                .map(|k| k.name.clone())
                .collect(),
            warmup_collisions_per_disk: None,
            warmup_end: None,
            records: Vec::new(),
            structure: StructureAccumulator::new(settings.max_mode),
            settings_digest: Self::settings_digest_of(point, configuration, settings, seed),
        })
    }

    /// A digest of everything that defines a run's trajectory and labels: the state point, the box and
    /// intruders, the settings (without `intervals` and `checkpoint_minutes`, which a resume may change) and the
    /// seed. A checkpoint carries it; a resume compares it with the digest of the run folder's settings.
    pub fn settings_digest_of(
        point: &StatePoint,
        configuration: &Configuration,
        settings: &MdSettings,
        seed: u64,
    ) -> u64 {
        let mut settings = settings.clone();
        settings.intervals = 0;
        settings.checkpoint_minutes = 0.0;
        let described = (
            point.packing_fraction(),
            point.restitution(),
            point.disk_radius(),
            point.driving(),
            configuration.box_side(),
            configuration.intruders(),
            settings,
            seed,
        );
        // Serialising plain numbers, strings and enums cannot fail; an empty text would still give a digest.
        let text = serde_json::to_string(&described).unwrap_or_default();
        crate::io::atomic::fnv1a64(text.as_bytes())
    }

    /// The digest of the settings this run was set up with ([`Simulation::settings_digest_of`]).
    pub fn settings_digest(&self) -> u64 {
        self.settings_digest
    }

    /// The engine (read-only).
    pub fn engine(&self) -> &Engine {
        &self.engine
    }
    /// The engine (mutable; e.g. [`Engine::disable_driving`]).
    pub fn engine_mut(&mut self) -> &mut Engine {
        &mut self.engine
    }
    /// The settings.
    pub fn settings(&self) -> &MdSettings {
        &self.settings
    }
    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }
    /// Intruder names in input order.
    pub fn intruder_names(&self) -> &[String] {
        &self.intruder_names
    }
    /// The intervals measured so far.
    pub fn records(&self) -> &[IntervalRecord] {
        &self.records
    }
    /// Whether the warm-up ended with the temperature settled ([`WARMUP_TOLERANCE`] between its last two steps),
    /// and that relative change; `None` before the warm-up or for a checkpoint that did not record it.
    pub fn warm_up_settled(&self) -> Option<(bool, f64)> {
        self.warmup_end
    }

    /// The collisions per disk the warm-up took; `None` before it.
    pub fn warm_up_collisions_per_disk(&self) -> Option<f64> {
        self.warmup_collisions_per_disk
    }

    /// True once the warm-up is done.
    pub fn is_warmed_up(&self) -> bool {
        self.warmup_collisions_per_disk.is_some()
    }

    fn collisions_for(&self, per_disk: f64) -> u64 {
        (per_disk * self.engine.disk_count() as f64 / 2.0).round() as u64
    }

    /// Run the warm-up (module docs) unless done; returns the collisions per disk it took.
    pub fn warm_up(&mut self) -> f64 {
        if let Some(w) = self.warmup_collisions_per_disk {
            return w;
        }
        let start = self.engine.counters().disk_collisions;
        let target = start + self.collisions_for(self.settings.warmup);
        self.engine.run_until(target, f64::MAX);
        let step = self.collisions_for(20.0).max(1);
        let mut previous = self.mean_temperature_over(step);
        let mut end = (false, f64::MAX);
        for _ in 0..10 {
            let current = self.mean_temperature_over(step);
            // The test as it always was (the same steps, so the same trajectories); the change is recorded.
            let settled = (current - previous).abs() <= WARMUP_TOLERANCE * current.abs();
            let change = (current - previous).abs() / current.abs();
            // A change without a number (a temperature of 0, or one that overflowed) is recorded as f64::MAX.
            end = (settled, if change.is_finite() { change } else { f64::MAX });
            previous = current;
            if settled {
                break;
            }
        }
        self.warmup_end = Some(end);
        self.engine.resort_by_cell();
        let done = 2.0 * (self.engine.counters().disk_collisions - start) as f64
            / self.engine.disk_count() as f64;
        self.warmup_collisions_per_disk = Some(done);
        done
    }

    fn mean_temperature_over(&mut self, collisions: u64) -> f64 {
        let start = self.engine.counters().disk_collisions;
        let mut sum = 0.0;
        for s in 1..=4u64 {
            self.engine.run_until(start + collisions * s / 4, f64::MAX);
            sum += self.engine.temperature();
        }
        sum / 4.0
    }

    /// Run one interval of `tau` collisions per disk, with the structure-factor samples, and record it.
    pub fn run_interval(&mut self) -> &IntervalRecord {
        if !self.is_warmed_up() {
            self.warm_up();
        }
        let n = self.engine.disk_count();
        let t0 = self.engine.time();
        let impulse0: Vec<[f64; 2]> = self.engine.intruder_impulses().to_vec();
        let virial0 = self.engine.virial();
        let counters0: EngineCounters = self.engine.counters();
        let total = self.collisions_for(self.settings.tau).max(1);
        let samples = self.settings.samples.max(1) as u64;
        let mut temperature = 0.0;
        for s in 1..=samples {
            self.engine
                .run_until(counters0.disk_collisions + total * s / samples, f64::MAX);
            temperature += self.engine.temperature();
            if self.settings.samples > 0 {
                let config = self.engine.positions_and_velocities();
                self.structure.sample(
                    &config,
                    self.engine.box_side(),
                    self.free_area,
                    self.engine.disk_mass(),
                );
            }
        }
        temperature /= samples as f64;
        let duration = self.engine.time() - t0;
        let counters = self.engine.counters();
        let unit_force = self.mean_field_temperature / self.engine.disk_radius();
        let force: Vec<[f64; 2]> = self
            .engine
            .intruder_impulses()
            .iter()
            .zip(&impulse0)
            .map(|(a, b)| {
                [
                    (a[0] - b[0]) / duration / unit_force,
                    (a[1] - b[1]) / duration / unit_force,
                ]
            })
            .collect();
        let collisions = counters.disk_collisions - counters0.disk_collisions;
        let r = self.engine.disk_radius();
        let pressure = (n as f64 * temperature
            + (self.engine.virial() - virial0) / (2.0 * duration))
            / self.free_area
            / (self.mean_field_temperature / (r * r));
        let record = IntervalRecord {
            index: self.records.len(),
            start_time: t0,
            duration,
            collisions,
            force,
            temperature: temperature / self.mean_field_temperature,
            collision_frequency: 2.0 * collisions as f64 / (n as f64 * duration),
            pressure,
            guard_firings: counters.guard_firings - counters0.guard_firings,
        };
        self.engine.resort_by_cell();
        self.records.push(record);
        // Invariant: the vector is not empty, a record was pushed on the line above.
        self.records.last().expect("just pushed")
    }

    /// Run `count` intervals, calling `each` after every one (e.g. to write a CSV row or a checkpoint).
    pub fn run_intervals(&mut self, count: usize, mut each: impl FnMut(&IntervalRecord)) {
        for _ in 0..count {
            let r = self.run_interval();
            each(r);
        }
    }

    /// Statistics of everything measured so far.
    pub fn results(&self) -> Results {
        let records = &self.records;
        let stats = |f: &dyn Fn(&IntervalRecord) -> f64| {
            SeriesStatistics::of(&records.iter().map(f).collect::<Vec<f64>>())
        };
        let forces = self
            .intruder_names
            .iter()
            .enumerate()
            .map(|(k, name)| ForceStatistics {
                name: name.clone(),
                force_x: stats(&|r| r.force[k][0]),
                force_y: stats(&|r| r.force[k][1]),
            })
            .collect();
        let forces_thermal = self
            .intruder_names
            .iter()
            .enumerate()
            .map(|(k, name)| ForceStatistics {
                name: name.clone(),
                force_x: stats(&|r| r.force[k][0] / r.temperature),
                force_y: stats(&|r| r.force[k][1] / r.temperature),
            })
            .collect();
        let (k, values) = self.structure.averages(self.engine.box_side());
        let column = |c: usize| values.iter().map(|v| v[c]).collect::<Vec<f64>>();
        let (wavevectors, errors, decorrelation) = self.structure.errors();
        let finite = |v: f64| v.is_finite().then_some(v);
        Results {
            disks: self.engine.disk_count(),
            packing_fraction: self.packing_fraction,
            restitution: self.restitution,
            box_side: self.engine.box_side(),
            mean_field_temperature: self.mean_field_temperature,
            enskog_collision_frequency: self.enskog_collision_frequency,
            intervals: records.len(),
            tau: self.settings.tau,
            warmup_collisions_per_disk: self.warmup_collisions_per_disk.unwrap_or(0.0),
            forces,
            forces_thermal,
            temperature_ratio: stats(&|r| r.temperature),
            collision_frequency: stats(&|r| r.collision_frequency),
            pressure: stats(&|r| r.pressure),
            guard_firings: records.iter().map(|r| r.guard_firings).sum(),
            collisions: records.iter().map(|r| r.collisions).sum(),
            structure: StructureFactors {
                k,
                density_density: column(0),
                density_temperature: column(1),
                temperature_temperature: column(2),
                longitudinal: column(3),
                transverse: column(4),
                samples: self.structure.samples(),
                wavevectors,
                errors: errors.iter().map(|e| e.map(finite)).collect(),
                decorrelation_samples: decorrelation
                    .iter()
                    .map(|d| finite(d.iter().copied().fold(f64::NAN, f64::max)))
                    .collect(),
            },
            seeds: vec![self.seed],
        }
    }

    /// Write the complete state as a verified checkpoint ([`crate::io::checkpoint::save_verified`]: a header
    /// with the checksum of the state and the settings digest, exact float round trip), atomically.
    ///
    /// # Errors
    /// [`Error::Io`] if the file cannot be written.
    pub fn save_checkpoint(&self, path: &std::path::Path) -> Result<()> {
        crate::io::checkpoint::save_verified(path, self, self.settings_digest)
    }

    /// Read a checkpoint written by [`Simulation::save_checkpoint`] and check it: header, length and checksum,
    /// the settings digest of the header against the state's, every number and index of the state in range
    /// ([`Engine::check_restored`]), then [`Engine::validate_state`].
    ///
    /// # Errors
    /// [`Error::Checkpoint`] naming the file and what failed; never a panic.
    pub fn load_checkpoint(path: &std::path::Path) -> Result<Self> {
        let (sim, digest): (Simulation, u64) = crate::io::checkpoint::load_verified(path)?;
        let refuse = |message: String| Error::Checkpoint {
            path: path.to_path_buf(),
            message,
        };
        if digest != sim.settings_digest {
            return Err(refuse(format!(
                "settings digest {digest:016x} of the header differs from the state's {:016x}",
                sim.settings_digest
            )));
        }
        sim.check_restored()
            .map_err(|m| refuse(format!("state in the checkpoint is invalid: {m}")))?;
        sim.engine
            .validate_state()
            .map_err(|e| refuse(format!("state in the checkpoint is invalid: {e}")))?;
        Ok(sim)
    }

    /// [`Simulation::load_checkpoint`], and the checkpoint must belong to a run with settings digest `expected`
    /// (the run folder's settings, [`Simulation::settings_digest_of`]).
    ///
    /// # Errors
    /// As [`Simulation::load_checkpoint`]; [`Error::Checkpoint`] if the digests differ (settings edited after
    /// the run started, or a checkpoint of another run).
    pub fn load_checkpoint_expecting(path: &std::path::Path, expected: u64) -> Result<Self> {
        let sim = Self::load_checkpoint(path)?;
        if sim.settings_digest != expected {
            return Err(Error::Checkpoint {
                path: path.to_path_buf(),
                message: format!(
                    "written for other settings than the run folder holds now (settings digest {:016x}, the \
                     folder's {expected:016x}): the settings were edited after the run started; restore them or \
                     start a new run",
                    sim.settings_digest
                ),
            });
        }
        Ok(sim)
    }

    fn check_restored(&self) -> std::result::Result<(), String> {
        self.settings.validate().map_err(|e| e.to_string())?;
        self.engine.check_restored(self.settings.cell_width)?;
        let intruders = self.engine.intruder_impulses().len();
        if self.intruder_names.len() != intruders {
            return Err(format!(
                "{} intruder names for {intruders} intruders",
                self.intruder_names.len()
            ));
        }
        for (name, v) in [
            ("packing_fraction", self.packing_fraction),
            ("restitution", self.restitution),
            ("mean_field_temperature", self.mean_field_temperature),
            (
                "enskog_collision_frequency",
                self.enskog_collision_frequency,
            ),
            ("free_area", self.free_area),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} = {v} is not a positive number"));
            }
        }
        if let Some(w) = self.warmup_collisions_per_disk {
            if !(w.is_finite() && w >= 0.0) {
                return Err(format!("warmup_collisions_per_disk = {w}"));
            }
        }
        if let Some((_, d)) = self.warmup_end {
            if !(d.is_finite() && d >= 0.0) {
                return Err(format!("warmup_end change = {d}"));
            }
        }
        for (k, r) in self.records.iter().enumerate() {
            if r.index != k || r.force.len() != intruders {
                return Err(format!(
                    "interval record {k} is numbered {} or has {} forces",
                    r.index,
                    r.force.len()
                ));
            }
        }
        if !self.structure.check_restored(self.settings.max_mode) {
            return Err("the structure-factor sums do not match max_mode".into());
        }
        Ok(())
    }
}

/// The standard errors of the sample-weighted replica average: `sqrt(sum_i (w_i e_i)^2)` with `w_i` the
/// replica's share of the samples; `None` where any replica has none.
fn combine_errors(parts: &[Results], total_samples: u64) -> Vec<[Option<f64>; 5]> {
    let shells = parts.first().map_or(0, |p| p.structure.errors.len());
    (0..shells)
        .map(|i| {
            std::array::from_fn(|c| {
                parts
                    .iter()
                    .map(|p| {
                        let w = p.structure.samples as f64 / total_samples.max(1) as f64;
                        p.structure
                            .errors
                            .get(i)
                            .and_then(|e| e[c])
                            .map(|e| (w * e).powi(2))
                    })
                    .sum::<Option<f64>>()
                    .map(f64::sqrt)
            })
        })
        .collect()
}

impl Results {
    /// Combine independent replicas (same state point, different seeds): series statistics combined with
    /// [`SeriesStatistics::combine`], structure factors averaged with equal weights per sample.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an empty list or replicas with different intruders.
    pub fn combine(parts: &[Results]) -> Result<Results> {
        let first = parts
            .first()
            .ok_or_else(|| Error::invalid("replicas", "no results to combine"))?;
        if parts.iter().any(|p| p.forces.len() != first.forces.len()) {
            return Err(Error::invalid(
                "replicas",
                "replicas have different intruders",
            ));
        }
        let combine_forces = |get: &dyn Fn(&Results) -> &Vec<ForceStatistics>| {
            (0..first.forces.len())
                .map(|k| ForceStatistics {
                    name: get(first)[k].name.clone(),
                    force_x: SeriesStatistics::combine(
                        &parts.iter().map(|p| get(p)[k].force_x).collect::<Vec<_>>(),
                    ),
                    force_y: SeriesStatistics::combine(
                        &parts.iter().map(|p| get(p)[k].force_y).collect::<Vec<_>>(),
                    ),
                })
                .collect::<Vec<_>>()
        };
        let series = |get: &dyn Fn(&Results) -> SeriesStatistics| {
            SeriesStatistics::combine(&parts.iter().map(get).collect::<Vec<_>>())
        };
        let total_samples: u64 = parts.iter().map(|p| p.structure.samples).sum();
        let average = |get: &dyn Fn(&StructureFactors) -> &Vec<f64>| {
            let mut out = vec![0.0; get(&first.structure).len()];
            for p in parts {
                for (o, v) in out.iter_mut().zip(get(&p.structure)) {
                    *o += v * p.structure.samples as f64 / total_samples.max(1) as f64;
                }
            }
            out
        };
        Ok(Results {
            intervals: parts.iter().map(|p| p.intervals).sum(),
            forces: combine_forces(&|p| &p.forces),
            forces_thermal: combine_forces(&|p| &p.forces_thermal),
            temperature_ratio: series(&|p| p.temperature_ratio),
            collision_frequency: series(&|p| p.collision_frequency),
            pressure: series(&|p| p.pressure),
            guard_firings: parts.iter().map(|p| p.guard_firings).sum(),
            collisions: parts.iter().map(|p| p.collisions).sum(),
            structure: StructureFactors {
                k: first.structure.k.clone(),
                density_density: average(&|s| &s.density_density),
                density_temperature: average(&|s| &s.density_temperature),
                temperature_temperature: average(&|s| &s.temperature_temperature),
                longitudinal: average(&|s| &s.longitudinal),
                transverse: average(&|s| &s.transverse),
                samples: total_samples,
                wavevectors: first.structure.wavevectors.clone(),
                errors: combine_errors(parts, total_samples),
                decorrelation_samples: (0..first.structure.decorrelation_samples.len())
                    .map(|i| {
                        parts
                            .iter()
                            .map(|p| p.structure.decorrelation_samples.get(i).copied().flatten())
                            .try_fold(f64::NAN, |m, d| d.map(|d| m.max(d)))
                    })
                    .collect(),
            },
            seeds: parts.iter().flat_map(|p| p.seeds.clone()).collect(),
            ..first.clone()
        })
    }
}
