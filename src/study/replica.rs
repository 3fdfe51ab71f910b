//! The one replica runner of every command that runs MD (`md`, `validate`, `validate --shard`): a
//! [`ReplicaSet`] of simulations advanced in rounds of intervals, which owns their checkpoints, the resume from
//! them, the per-interval CSV logs ([`IntervalLog`]) and the stop rule ([`StopRule`], a fixed interval count or
//! a target error, a resolved sign or a time budget), and says why it stopped ([`StopCause`]).
//!
//! What differs between the commands (the files beside the checkpoints, progress, trajectory frames, the
//! quantity whose error or sign is watched) goes through [`ReplicaHooks`].

use crate::error::{Error, Result};
use crate::md::{IntervalRecord, SeriesStatistics, Simulation};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Why a set of replicas stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopCause {
    /// The sign of the watched quantity was resolved at the rule's number of standard errors.
    SignResolved,
    /// The target standard error was reached.
    TargetError,
    /// The time budget ran out.
    TimeBudget,
    /// The interval count was reached.
    IntervalLimit,
    /// The run was interrupted: what was measured up to its last checkpoint (a partial outcome).
    Interrupted,
}

impl std::fmt::Display for StopCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StopCause::SignResolved => "sign resolved at 3 sigma",
            StopCause::TargetError => "target error reached",
            StopCause::TimeBudget => "time budget",
            StopCause::IntervalLimit => "interval count reached",
            StopCause::Interrupted => "interrupted (partial, up to the last checkpoint)",
        })
    }
}

/// When a set of replicas stops. `max_intervals` (per replica) always applies; the other criteria are checked
/// after every round, the sign and the error once every replica has `min_intervals`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopRule {
    /// Stop at this many intervals per replica.
    pub max_intervals: usize,
    /// The sign and error criteria wait for this many intervals per replica.
    pub min_intervals: usize,
    /// Stop when the sign of every watched quantity is resolved at this many standard errors.
    pub resolve_sign_at: Option<f64>,
    /// Stop when the standard error of every watched quantity is below this.
    pub target_error: Option<f64>,
    /// Stop when this much wall time has been spent (the time before a resume included).
    pub time_budget: Option<Duration>,
}

impl StopRule {
    /// Stop at `intervals` intervals per replica, nothing else.
    pub fn intervals(intervals: usize) -> Self {
        StopRule {
            max_intervals: intervals,
            min_intervals: 0,
            resolve_sign_at: None,
            target_error: None,
            time_budget: None,
        }
    }

    /// The criterion other than the interval count that ends a run, or `None` to go on. `watched` holds the
    /// statistics of the quantities whose sign or error is judged (every one must meet the criterion; none:
    /// only the time budget applies); `elapsed` is the wall time spent.
    pub fn decide(&self, watched: &[SeriesStatistics], elapsed: Duration) -> Option<StopCause> {
        let all = |test: &dyn Fn(&SeriesStatistics) -> bool| {
            !watched.is_empty() && watched.iter().all(|s| s.standard_error > 0.0 && test(s))
        };
        if let Some(z) = self.resolve_sign_at {
            if all(&|s| s.mean.abs() > z * s.standard_error) {
                return Some(StopCause::SignResolved);
            }
        }
        if let Some(e) = self.target_error {
            if all(&|s| s.standard_error < e) {
                return Some(StopCause::TargetError);
            }
        }
        match self.time_budget {
            Some(b) if elapsed >= b => Some(StopCause::TimeBudget),
            _ => None,
        }
    }
}

/// The per-interval CSV of one replica: header lines, then one row per interval ([`IntervalRecord::csv_row`]),
/// appended and flushed as intervals are measured.
#[derive(Debug)]
pub struct IntervalLog {
    path: PathBuf,
    file: std::io::BufWriter<crate::io::fs::File>,
    written: usize,
}

impl IntervalLog {
    /// Create (or replace) the log at `path`: `header` (comment and column lines, each ending in a newline),
    /// then every record `sim` holds.
    ///
    /// # Errors
    /// The file cannot be created or written.
    pub fn create(path: &Path, header: &str, sim: &Simulation) -> Result<Self> {
        let file = crate::io::fs::create(path)?;
        let mut log = IntervalLog {
            path: path.to_path_buf(),
            file: std::io::BufWriter::new(file),
            written: 0,
        };
        log.file
            .write_all(header.as_bytes())
            .map_err(|e| Error::io(path, e))?;
        log.append(sim)?;
        Ok(log)
    }

    /// Write the records of `sim` not yet written, and flush.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn append(&mut self, sim: &Simulation) -> Result<()> {
        for r in &sim.records()[self.written..] {
            writeln!(self.file, "{}", r.csv_row()).map_err(|e| Error::io(&self.path, e))?;
        }
        self.written = sim.records().len();
        self.file.flush().map_err(|e| Error::io(&self.path, e))
    }

    /// Flush and sync the file to the disk.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn sync(&mut self) -> Result<()> {
        self.file.flush().map_err(|e| Error::io(&self.path, e))?;
        self.file
            .get_ref()
            .sync_all()
            .map_err(|e| Error::io(&self.path, e))
    }
}

/// The column line of an interval log for `sim` (after the caller's comment lines).
pub fn log_columns(sim: &Simulation) -> String {
    IntervalRecord::csv_header(sim.intruder_names())
}

/// What a command adds to the runner: called from the thread that runs the set.
pub trait ReplicaHooks {
    /// Every replica advanced by a round; `ran` intervals were run in it, all replicas.
    ///
    /// # Errors
    /// A file of the hook's own that cannot be written.
    fn round(&mut self, set: &ReplicaSet, ran: u64) -> Result<()> {
        let _ = (set, ran);
        Ok(())
    }
    /// Every replica was checkpointed (the hook writes what goes with the checkpoints).
    ///
    /// # Errors
    /// A file of the hook's own that cannot be written.
    fn checkpointed(&mut self, set: &ReplicaSet) -> Result<()> {
        let _ = set;
        Ok(())
    }
    /// The quantities whose sign or error the stop rule judges (none by default).
    fn watched(&self, set: &ReplicaSet) -> Vec<SeriesStatistics> {
        let _ = set;
        Vec::new()
    }
}

/// No hooks.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoHooks;

impl ReplicaHooks for NoHooks {}

/// Replicas run together in rounds of `chunk` intervals each, with their checkpoints and interval logs.
#[derive(Debug)]
pub struct ReplicaSet {
    sims: Vec<Simulation>,
    logs: Vec<IntervalLog>,
    checkpoints: Vec<PathBuf>,
    period: Duration,
    chunk: usize,
    before: Duration,
    started: Instant,
}

impl ReplicaSet {
    /// The replicas `sims`, in rounds of one interval, no checkpoints, no logs.
    pub fn new(sims: Vec<Simulation>) -> Self {
        ReplicaSet {
            sims,
            logs: Vec::new(),
            checkpoints: Vec::new(),
            period: Duration::MAX,
            chunk: 1,
            before: Duration::ZERO,
            started: Instant::now(),
        }
    }

    /// Rounds of `chunk` intervals per replica (at least one).
    #[must_use]
    pub fn with_chunk(mut self, chunk: usize) -> Self {
        self.chunk = chunk.max(1);
        self
    }

    /// Checkpoint replica `k` to `paths[k]` whenever `period` has passed since the last checkpoint, at the end
    /// of a round.
    #[must_use]
    pub fn with_checkpoints(mut self, paths: Vec<PathBuf>, period: Duration) -> Self {
        self.checkpoints = paths;
        self.period = period;
        self
    }

    /// `seconds` of wall time already spent before this process (a resumed run), counted by [`Self::elapsed`].
    #[must_use]
    pub fn with_time_before(mut self, seconds: f64) -> Self {
        self.before = Duration::try_from_secs_f64(seconds).unwrap_or_default();
        self
    }

    /// Log replica `k` to `paths[k]`, each file rewritten from the records the replica holds (rows written
    /// after its last checkpoint are simulated again), under the header `header(sim)`.
    ///
    /// # Errors
    /// A log that cannot be created.
    pub fn with_logs(
        mut self,
        paths: &[PathBuf],
        header: impl Fn(&Simulation) -> String,
    ) -> Result<Self> {
        self.logs = paths
            .iter()
            .zip(&self.sims)
            .map(|(p, sim)| IntervalLog::create(p, &header(sim), sim))
            .collect::<Result<_>>()?;
        Ok(self)
    }

    /// The replicas.
    pub fn sims(&self) -> &[Simulation] {
        &self.sims
    }

    /// The replicas, taken out.
    pub fn into_sims(self) -> Vec<Simulation> {
        self.sims
    }

    /// Wall time spent: before this process and since the set was made.
    pub fn elapsed(&self) -> Duration {
        self.before + self.started.elapsed()
    }

    /// The intervals every replica has (replicas resumed from checkpoints written one after another may hold
    /// different counts).
    pub fn done(&self) -> usize {
        self.sims
            .iter()
            .map(|s| s.records().len())
            .min()
            .unwrap_or(0)
    }

    /// Warm up every replica not warmed up yet, in parallel; with `checkpoint`, checkpoint every replica right
    /// after (a run stopped at any time later resumes).
    ///
    /// # Errors
    /// A checkpoint that cannot be written.
    pub fn warm_up(&mut self, checkpoint: bool) -> Result<()> {
        let cold = self.sims.iter().any(|s| !s.is_warmed_up());
        self.each(|s| {
            if !s.is_warmed_up() {
                s.warm_up();
            }
        });
        if cold && checkpoint {
            self.save_checkpoints()?;
        }
        Ok(())
    }

    /// Checkpoint every replica that has a checkpoint path.
    ///
    /// # Errors
    /// A checkpoint that cannot be written.
    pub fn save_checkpoints(&self) -> Result<()> {
        for (sim, path) in self.sims.iter().zip(&self.checkpoints) {
            sim.save_checkpoint(path)?;
        }
        Ok(())
    }

    /// Flush and sync every interval log.
    ///
    /// # Errors
    /// A log that cannot be written.
    pub fn sync_logs(&mut self) -> Result<()> {
        self.logs.iter_mut().try_for_each(IntervalLog::sync)
    }

    /// Run rounds until `rule` stops the set: each round advances every replica by the chunk (at most to
    /// `max_intervals`), appends the logs, calls [`ReplicaHooks::round`], checkpoints if the period has passed
    /// (then [`ReplicaHooks::checkpointed`]) and asks the rule.
    ///
    /// # Errors
    /// A log or checkpoint that cannot be written, or a hook's error.
    pub fn run(&mut self, rule: &StopRule, hooks: &mut dyn ReplicaHooks) -> Result<StopCause> {
        let mut last_save = Instant::now();
        loop {
            let limit = rule.max_intervals;
            if self.done() >= limit {
                return Ok(StopCause::IntervalLimit);
            }
            let before: usize = self.sims.iter().map(|s| s.records().len()).sum();
            let chunk = self.chunk;
            self.each(|s| {
                let n = chunk.min(limit.saturating_sub(s.records().len()));
                for _ in 0..n {
                    s.run_interval();
                }
            });
            for (log, sim) in self.logs.iter_mut().zip(&self.sims) {
                log.append(sim)?;
            }
            let after: usize = self.sims.iter().map(|s| s.records().len()).sum();
            hooks.round(self, (after - before) as u64)?;
            if !self.checkpoints.is_empty() && last_save.elapsed() >= self.period {
                self.save_checkpoints()?;
                hooks.checkpointed(self)?;
                last_save = Instant::now();
            }
            let judged = rule.resolve_sign_at.is_some() || rule.target_error.is_some();
            let watched = if judged && self.done() >= rule.min_intervals {
                hooks.watched(self)
            } else {
                Vec::new()
            };
            if let Some(cause) = rule.decide(&watched, self.elapsed()) {
                return Ok(cause);
            }
        }
    }

    /// `f` on every replica: in parallel, or on this thread for one replica (its CPU time stays this thread's).
    fn each(&mut self, f: impl Fn(&mut Simulation) + Sync + Send) {
        if self.sims.len() == 1 {
            self.sims.iter_mut().for_each(f);
        } else {
            self.sims.par_iter_mut().for_each(f);
        }
    }
}

/// The checkpoint at `path` of the replica of seed `seed` whose settings digest is `digest`.
///
/// # Errors
/// [`Error::Checkpoint`] for an unreadable or invalid checkpoint, one of other settings or of another seed.
pub fn load_checkpoint(path: &Path, seed: u64, digest: u64) -> Result<Simulation> {
    let sim = Simulation::load_checkpoint_expecting(path, digest)?;
    if sim.seed() != seed {
        return Err(Error::Checkpoint {
            path: path.to_path_buf(),
            message: format!(
                "checkpoint of seed {}, but the plan gives this replica seed {seed}",
                sim.seed()
            ),
        });
    }
    Ok(sim)
}

/// CPU seconds used by this thread so far: the scheduler's run time in nanoseconds from
/// /proc/thread-self/schedstat, else utime + stime from /proc/thread-self/stat (clock ticks of 1/100 s);
/// `None` where neither can be read.
pub fn thread_cpu_seconds() -> Option<f64> {
    if let Ok(s) = crate::io::fs::read_to_string(Path::new("/proc/thread-self/schedstat")) {
        if let Some(ns) = s
            .split_whitespace()
            .next()
            .and_then(|v| v.parse::<u64>().ok())
        {
            return Some(ns as f64 * 1e-9);
        }
    }
    let stat = crate::io::fs::read_to_string(Path::new("/proc/thread-self/stat")).ok()?;
    // Fields after the command name (which is in parentheses and may contain spaces).
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the full line, i.e. 11 and 12 after the state field (index 0).
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}
