//! The embedded event-driven MD engine: inelastic hard disks, random driving, immobile intruders, periodic box
//! (docs/md-engine.md). Knows nothing of the theory.
//!
//! # Model and conventions
//! * `N` small disks of radius `r` and mass `m` (reduced units `r = m = 1`), restitution `alpha` for disk-disk
//!   collisions and `wall_restitution` (default `alpha`) for disk-intruder collisions; intruders are immobile
//!   disks of infinite mass ([`crate::geometry::Configuration`]).
//! * **Packing fraction over the free area**: `phi` counts the small disks over the box area minus the intruder
//!   areas, `N = round(phi * A_free / (pi r^2))`, `A_free = L^2 - sum_k pi R_k^2`
//!   ([`crate::geometry::Configuration::free_area`]). The number density used everywhere is `n = N / A_free`,
//!   the same `n = phi/(pi r^2)` as [`crate::state_point::StatePoint::number_density`].
//! * Driving (docs/theory.md section 1.1): Gaussian white noise of strength `xi^2` per component, `xi` from
//!   [`crate::state_point::StatePoint::driving_strength`] (by default the `xi` that holds the Enskog mean-field
//!   temperature at `T_0 = 1`). Two schedules ([`KickSchedule`]):
//!   - `per-disk`: paired kick events. Every disk owns a kick event every `2/lambda`; at it the disk gets a
//!     Gaussian increment `Delta` (variance `xi^2/lambda` per component) and a uniformly drawn other disk gets
//!     `-Delta`. So each disk receives kicks at total rate `lambda`, each of variance `xi^2/lambda`, the noise
//!     has variance rate `xi^2` per component, and the total momentum is conserved exactly (the pairing only
//!     removes the `k = 0` component of the noise). A kick re-predicts the two kicked disks only.
//!   - `global`: every `dt_k = 1/lambda` all disks get independent increments of variance `xi^2 dt_k`, minus
//!     their mean (scaled by `sqrt(N/(N-1))` to keep the variance), so the total momentum is again conserved.
//!
//!   `lambda = kick_rate * omega_E(T_0)`, with `omega_E` the Enskog collision frequency of docs/theory.md
//!   section 2; `kick_rate` is therefore "kicks per disk per Enskog collision time" (default 1).
//! * Inelastic collapse guard (TC model): a collision less than `t_c` after the previous collision of either
//!   disk is elastic. `t_c = collapse_time / omega_E(T_0)`; the firings are counted and reported.
//! * Time unit `r sqrt(m/T_0)`, forces in `T_0/r`, pressures in `T_0/r^2` (docs/theory.md section 1.2).
//!
//! # Design (docs/md-engine.md, "Design hints")
//! * [`prediction`]: pure time-of-impact functions returning `Option<f64>`; [`collision`]: collision rules
//!   returning velocity changes (impulse records); [`scheduler`]: a calendar queue (intrusive bucket lists; a 4-ary heap is the selectable baseline) holding exactly one
//!   event per disk; [`engine`]: delayed states, cell list with crossing events, intruders as obstacles
//!   registered in the cells they reach, lazy invalidation by per-disk counters, periodic re-sort by cell.
//! * [`simulation`]: the measurement driver (warm-up, intervals, observers, checkpoints) and its results;
//!   [`statistics`]: block averaging and the Gaussian fit; [`observers`]: structure factors.

pub mod collision;
pub mod engine;
pub mod initial;
pub mod observers;
pub mod prediction;
pub mod scheduler;
pub mod simulation;
pub mod statistics;

pub use engine::{Engine, EngineCounters};
pub use simulation::{IntervalRecord, Results, Simulation, StructureFactors};
pub use statistics::{block_standard_error, ForceStatistics, SeriesStatistics};

use crate::error::{Error, Result};

/// How the white-noise driving is realised (see the module docs).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KickSchedule {
    /// Paired per-disk kick events at rate `lambda` per disk.
    #[default]
    PerDisk,
    /// All disks kicked together every `dt_k = 1/lambda`.
    Global,
}

/// MD run parameters as read from the `[md]` section of a configuration file. Every key has a default.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MdSettings {
    /// Number of measurement intervals (default 200).
    pub intervals: usize,
    /// Interval length `tau` in disk-disk collisions per disk (default 250, as SSW12). An interval ends after
    /// `tau * N / 2` disk-disk collisions.
    pub tau: f64,
    /// Warm-up length in collisions per disk, discarded (default 100); the warm-up is then extended in steps of
    /// 20 collisions per disk until two successive steps have temperatures within 3 % (at most 10 steps).
    pub warmup: f64,
    /// Kick rate `lambda / omega_E(T_0)`: kicks received per disk per Enskog collision time (default 1).
    pub kick_rate: f64,
    /// Kick schedule (default `per-disk`).
    pub schedule: KickSchedule,
    /// Restitution of disk-intruder collisions (default: the disk-disk `alpha`).
    pub wall_restitution: Option<f64>,
    /// Collapse-guard time `t_c` in units of the Enskog collision time `1/omega_E(T_0)` (default 1e-5).
    pub collapse_time: f64,
    /// Structure-factor samples per interval (default 4; 0 switches the structure factors off).
    pub samples: usize,
    /// Largest wavevector index: `k = 2 pi (m_x, m_y)/L` with `|m_x|, |m_y| <= max_mode` (default 6).
    pub max_mode: usize,
    /// Smallest cell width of the cell list, in `r` (default 2, one diameter; must be at least 2).
    pub cell_width: f64,
    /// Event queue implementation (default `calendar`; `heap` is the baseline).
    pub queue: scheduler::QueueKind,
    /// Random seed (default 1).
    pub seed: u64,
    /// Minutes between checkpoints in the `md` command (default 5).
    pub checkpoint_minutes: f64,
}

impl Default for MdSettings {
    fn default() -> Self {
        MdSettings {
            intervals: 200,
            tau: 250.0,
            warmup: 100.0,
            kick_rate: 1.0,
            schedule: KickSchedule::PerDisk,
            wall_restitution: None,
            collapse_time: 1e-5,
            samples: 4,
            max_mode: 6,
            cell_width: 2.0,
            queue: scheduler::QueueKind::Calendar,
            seed: 1,
            checkpoint_minutes: 5.0,
        }
    }
}

impl MdSettings {
    /// Check every parameter; errors name the key, its value and the valid range.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] for a non-positive `tau` or `kick_rate`, a negative `warmup` or `collapse_time`,
    /// a `wall_restitution` outside `(0, 1]`, a `cell_width` below 2, `max_mode` above 64 or zero intervals.
    pub fn validate(&self) -> Result<()> {
        if !(self.tau.is_finite() && self.tau > 0.0 && self.tau <= MAX_COLLISIONS_PER_DISK) {
            return Err(Error::out_of_range(
                "tau",
                self.tau,
                "0 < tau <= 1e7 (collisions per disk per interval)",
            ));
        }
        if self.intervals == 0 || self.intervals > MAX_INTERVALS {
            return Err(Error::out_of_range(
                "intervals",
                self.intervals as f64,
                "1 <= intervals <= 1e8",
            ));
        }
        if !(self.warmup.is_finite()
            && self.warmup >= 0.0
            && self.warmup <= MAX_COLLISIONS_PER_DISK)
        {
            return Err(Error::out_of_range(
                "warmup",
                self.warmup,
                "0 <= warmup <= 1e7 (collisions per disk)",
            ));
        }
        if !(self.kick_rate.is_finite() && self.kick_rate > 0.0 && self.kick_rate <= MAX_KICK_RATE)
        {
            return Err(Error::out_of_range(
                "kick_rate",
                self.kick_rate,
                "0 < kick_rate <= 1000 (kicks per disk per Enskog collision time)",
            ));
        }
        if self.samples > MAX_SAMPLES {
            return Err(Error::out_of_range(
                "samples",
                self.samples as f64,
                "0 <= samples <= 10000 (per interval)",
            ));
        }
        if let Some(a) = self.wall_restitution {
            if !(a.is_finite() && a > 0.0 && a <= 1.0) {
                return Err(Error::out_of_range(
                    "wall_restitution",
                    a,
                    "0 < wall_restitution <= 1",
                ));
            }
        }
        if !(self.collapse_time.is_finite() && self.collapse_time >= 0.0) {
            return Err(Error::out_of_range(
                "collapse_time",
                self.collapse_time,
                "collapse_time >= 0 (Enskog collision times)",
            ));
        }
        if self.max_mode > 64 {
            return Err(Error::out_of_range(
                "max_mode",
                self.max_mode as f64,
                "0 <= max_mode <= 64",
            ));
        }
        if !(self.cell_width.is_finite() && self.cell_width >= 2.0) {
            return Err(Error::out_of_range(
                "cell_width",
                self.cell_width,
                "cell_width >= 2 (one disk diameter, in r)",
            ));
        }
        if !(self.checkpoint_minutes.is_finite()
            && self.checkpoint_minutes > 0.0
            && self.checkpoint_minutes <= MINUTES_PER_YEAR)
        {
            return Err(Error::out_of_range(
                "checkpoint_minutes",
                self.checkpoint_minutes,
                "0 < checkpoint_minutes <= 525600 (a year)",
            ));
        }
        Ok(())
    }

    /// Check that a run of `disks` disks with these settings ends within a year at an optimistic
    /// [`FAST_EVENTS_PER_SECOND`]: warm-up (with its up to 200 settling collisions per disk) and intervals, each
    /// collision with its share of kicks.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `intervals`, saying how many events and how long the run would need.
    pub fn check_budget(&self, disks: usize) -> Result<()> {
        let per_disk = self.warmup + 200.0 + self.intervals as f64 * self.tau;
        let events = per_disk * disks as f64 / 2.0 * (1.0 + self.kick_rate);
        let seconds = events / FAST_EVENTS_PER_SECOND;
        if seconds > MINUTES_PER_YEAR * 60.0 {
            return Err(Error::invalid(
                "intervals",
                format!(
                    "intervals = {} of tau = {} collisions per disk (warm-up {}, kick_rate {}) on {disks} disks \
                     would need about {events:.3e} events, {:.1} years at {FAST_EVENTS_PER_SECOND:.0e} events per \
                     second; the limit is a year: reduce intervals, tau, warmup or kick_rate",
                    self.intervals,
                    self.tau,
                    self.warmup,
                    self.kick_rate,
                    seconds / (MINUTES_PER_YEAR * 60.0)
                ),
            ));
        }
        Ok(())
    }
}

/// Upper bound of `tau` and `warmup` (collisions per disk).
pub const MAX_COLLISIONS_PER_DISK: f64 = 1e7;
/// Upper bound of `intervals`.
pub const MAX_INTERVALS: usize = 100_000_000;
/// Upper bound of `kick_rate`.
pub const MAX_KICK_RATE: f64 = 1000.0;
/// Upper bound of `samples`.
pub const MAX_SAMPLES: usize = 10_000;
/// Minutes in a year: the longest budget or checkpoint period accepted.
pub const MINUTES_PER_YEAR: f64 = 525_600.0;
/// An optimistic event rate (events per second) for [`MdSettings::check_budget`].
pub const FAST_EVENTS_PER_SECOND: f64 = 1e8;
