//! The `validate` study: a plan run (new, resumed or rebuilt), its shards and their merge, the Slurm scripts,
//! and the geometry comparison, each from validated settings to the files of its run folder and the text the
//! command line prints. The MD runs through [`crate::validation::run`] and [`crate::validation::shard`] (both on
//! the replica runner, [`crate::study::replica`]).

use crate::error::Error;
use crate::io::csv_out::utc_now;
use crate::io::folder::RunFolderGuard;
use crate::study::progress::Progress;
use crate::validation::report::{build_report, markdown, write_report, Provenance};
use crate::validation::run::estimate_full_seconds;
use crate::validation::shard::{ShardSpec, ShardState, ShardedFolder};
use crate::validation::slurm::SlurmSettings;
use crate::validation::{run_plan, Mode, RunFolder, ValidationOutcome, ValidationPlan};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Where the lines for the user go (standard error in the command line).
pub type Say<'a> = &'a (dyn Fn(&str) + Sync);

/// A report written: its Markdown (what the command prints) and the files.
#[derive(Debug, Clone)]
pub struct Written {
    /// The report as Markdown.
    pub markdown: String,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// The commit the running binary was built from (not the checkout it runs in).
fn commit() -> String {
    crate::BUILD_COMMIT.to_string()
}

/// The command line of this process and the commit of its binary, as recorded in a run folder's `command`.
pub fn this_command() -> String {
    format!(
        "{} (grancasimir built at commit {})",
        std::env::args().collect::<Vec<_>>().join(" "),
        crate::BUILD_COMMIT
    )
}

fn mode_name(mode: Mode) -> &'static str {
    if mode == Mode::Full {
        "full"
    } else {
        "quick"
    }
}

/// The plan and mode saved in the run folder `dir`.
///
/// # Errors
/// No `plan.toml`, or one that cannot be read.
pub fn saved_plan(dir: &Path) -> anyhow::Result<(ValidationPlan, Mode)> {
    let plan_path = dir.join("plan.toml");
    if !plan_path.exists() {
        anyhow::bail!(
            "{} is not a validation run folder: it has no plan.toml",
            dir.display()
        );
    }
    let plan = ValidationPlan::load(&plan_path)?;
    let mode_text =
        crate::io::fs::read_to_string(&dir.join("mode")).unwrap_or_else(|_| "quick".into());
    let mode = if mode_text.trim() == "full" {
        Mode::Full
    } else {
        Mode::Quick
    };
    Ok((plan, mode))
}

/// The text of a run folder's `command` file (empty without one).
fn recorded_command(dir: &Path) -> String {
    crate::io::fs::read_to_string(&dir.join("command")).unwrap_or_default()
}

/// Check every point's state and placement of `plan` before anything is written; an error names the plan
/// file `plan_file` when the plan came from one.
///
/// # Errors
/// The first point that cannot run.
pub fn preflight(plan: &ValidationPlan, plan_file: Option<&Path>) -> crate::Result<()> {
    crate::validation::run::preflight(plan).map_err(|e| match plan_file {
        Some(p) => crate::config::in_file(e, p),
        None => e,
    })
}

/// Rebuild the report of `dir` from its saved points (finished, or partial for an interrupted point), under
/// the geometry rule `geometry` if given.
///
/// # Errors
/// Not a run folder, no measured points, a file that cannot be read or written.
pub fn rebuild(
    dir: &Path,
    geometry: Option<crate::theory::GeometryRule>,
    say: Say<'_>,
) -> anyhow::Result<Written> {
    let (mut plan, mode) = saved_plan(dir)?;
    if let Some(g) = geometry {
        plan.geometry = g;
    }
    let folder = RunFolder::new(dir, plan.checkpoint_minutes);
    let mut points = Vec::new();
    for p in plan.points()? {
        if let Some(outcome) = folder.load_finished(&p.label)? {
            points.push(outcome);
        } else if let Some(outcome) = folder.load_partial(&p.label)? {
            say(&format!(
                "{}: interrupted, {} intervals up to its last checkpoint",
                p.label, outcome.intervals
            ));
            points.push(outcome);
        }
    }
    if points.is_empty() {
        anyhow::bail!("{}: no measured points to rebuild from", dir.display());
    }
    let wall_seconds = points.iter().map(|p| p.wall_seconds).sum();
    let outcome = ValidationOutcome {
        mode,
        points,
        wall_seconds,
    };
    let report = build_report(&plan, &outcome, &plan.reference_pairs()?)?;
    let provenance = Provenance {
        command: recorded_command(dir).trim().to_string(),
        commit: commit(),
        date: utc_now(),
    };
    let files = write_report(dir, &plan, &outcome, &report, &provenance)?;
    Ok(Written {
        markdown: markdown(&plan, &outcome, &report, &provenance),
        files,
    })
}

/// The geometry comparison of `sources` as Markdown, written with its CSVs to `out` if given (the files are
/// returned); `say` hears of each force component left out of the fits for want of a standard error.
///
/// # Errors
/// A source that cannot be read, sources without a single component with a standard error, a file that cannot
/// be written.
pub fn compare_geometry(
    sources: &[PathBuf],
    out: Option<&Path>,
    say: &dyn Fn(&str),
) -> anyhow::Result<Written> {
    use crate::validation::geometry::GeometryComparison;
    let comparison = GeometryComparison::new(sources)?;
    for line in &comparison.skipped {
        say(&format!("warning: {line}"));
    }
    let markdown = format!(
        "# Geometry rules against the MD\n\nCommand `{}`, {}.\n\n{}",
        this_command(),
        utc_now(),
        comparison.markdown()
    );
    let mut files = Vec::new();
    if let Some(dir) = out {
        crate::io::fs::create_dir_all(dir)?;
        let path = dir.join("geometry.md");
        crate::io::folder::write_result(&path, &markdown)?;
        let header = vec![
            "geometry rules against the MD: per intruder, MD force (T_0/r, block standard errors) and the theory at T_s under each rule (docs/theory.md 6.5)".to_string(),
        ];
        let columns = GeometryComparison::columns();
        let columns: Vec<&str> = columns.iter().map(String::as_str).collect();
        crate::io::csv_out::write_text_table(
            Some(&dir.join("geometry.csv")),
            &header,
            &columns,
            &comparison.rows(),
        )?;
        crate::io::csv_out::write_text_table(
            Some(&dir.join("geometry-fits.csv")),
            &["chi^2 of each geometry rule against every MD force component: at A = 1 and with one fitted amplitude A".to_string()],
            &GeometryComparison::FIT_COLUMNS,
            &comparison.fit_rows(),
        )?;
        files = vec![
            path,
            dir.join("geometry.csv"),
            dir.join("geometry-fits.csv"),
        ];
    }
    Ok(Written { markdown, files })
}

/// How a plan run starts.
#[derive(Debug, Clone)]
pub enum ValidateStart {
    /// A new run of `plan` (from the file `plan_file`, if any) in `mode`, into `out` (default: a fresh folder
    /// under `target/grancasimir`), replacing a run folder not in use with `force`.
    New {
        /// The plan, its overrides applied and checked.
        plan: Box<ValidationPlan>,
        /// Where it came from (named in errors).
        plan_file: Option<PathBuf>,
        /// Quick or full.
        mode: Mode,
        /// The output folder.
        out: Option<PathBuf>,
        /// Replace an existing run folder.
        force: bool,
    },
    /// Continue the interrupted run in this folder with its own plan and mode.
    Resume(PathBuf),
}

/// The default output folder of a new run: `target/grancasimir/validate-MODE-DATE-TIME`.
fn default_out(mode: Mode) -> PathBuf {
    let stamp: String = utc_now()
        .chars()
        .filter_map(|c| match c {
            '0'..='9' => Some(c),
            ' ' => Some('-'),
            _ => None,
        })
        .collect();
    PathBuf::from("target").join("grancasimir").join(format!(
        "validate-{}-{}",
        mode_name(mode),
        stamp.trim_end_matches("-")
    ))
}

/// A run folder ready: the plan, mode, folder and the command line recorded.
struct Opened {
    plan: ValidationPlan,
    mode: Mode,
    guard: RunFolderGuard,
    references: Vec<crate::validation::ReferencePair>,
    command: String,
}

/// Refuse `--resume` of a sharded run folder (its shards continue one by one).
fn refuse_sharded(dir: &Path) -> anyhow::Result<()> {
    let sharded = crate::io::folder::read_marker(dir)?
        .is_some_and(|m| m.command == crate::validation::shard::SHARDED_COMMAND);
    if sharded {
        return Err(Error::invalid(
            "--resume",
            format!(
                "{} is a sharded run folder: continue shard K of N with `validate --resume {} --shard K/N`, \
                 merge the finished shards with `validate --merge {}`",
                dir.display(),
                dir.display(),
                dir.display()
            ),
        )
        .into());
    }
    Ok(())
}

/// Open the run folder of `start`: every check (the plan's reference pairs, every point's state and
/// placement) before a new folder is made or replaced.
fn open(start: &ValidateStart, say: Say<'_>) -> anyhow::Result<Opened> {
    match start {
        ValidateStart::Resume(dir) => {
            refuse_sharded(dir)?;
            let (plan, mode) = saved_plan(dir)?;
            let plan_path = dir.join("plan.toml");
            plan.validate()
                .map_err(|e| crate::config::in_file(e, &plan_path))?;
            let guard = RunFolderGuard::resume(dir, "validate", plan.digest(), &plan_path)?;
            let references = plan.reference_pairs()?;
            say(&format!(
                "validate: continuing the run in {}",
                dir.display()
            ));
            let before = recorded_command(dir);
            let command = format!("{} (continued with: {})", before.trim(), this_command());
            Ok(Opened {
                plan,
                mode,
                guard,
                references,
                command,
            })
        }
        ValidateStart::New {
            plan,
            plan_file,
            mode,
            out,
            force,
        } => {
            let plan = (**plan).clone();
            let references = plan.reference_pairs()?;
            preflight(&plan, plan_file.as_deref())?;
            let dir = out.clone().unwrap_or_else(|| default_out(*mode));
            let guard = RunFolderGuard::create(&dir, *force, "validate", Some(plan.digest()))?;
            let dir = guard.dir().to_path_buf();
            crate::io::fs::create_dir_all(&dir.join("points"))?;
            crate::io::folder::write_result(&dir.join("plan.toml"), &plan.to_toml())?;
            crate::io::folder::write_result(&dir.join("mode"), &format!("{}\n", mode_name(*mode)))?;
            Ok(Opened {
                plan,
                mode: *mode,
                guard,
                references,
                command: this_command(),
            })
        }
    }
}

/// Say what the run will do (and, in full mode, calibrate the engine for the estimated duration).
fn announce(plan: &ValidationPlan, mode: Mode, dir: &Path, say: Say<'_>) -> anyhow::Result<()> {
    let points = plan.points()?;
    match mode {
        Mode::Quick => say(&format!(
            "validate (quick): {} points, about {:.1} minutes of simulation on {} replicas each; results in {}",
            points.len(),
            plan.quick_minutes,
            plan.replicas,
            dir.display()
        )),
        Mode::Full => {
            say("validate (full): calibrating the engine speed ...");
            let seconds = estimate_full_seconds(plan)?;
            say(&format!(
                "validate (full): {} points x {} intervals: estimated {:.1} hours on this machine; results in {}",
                points.len(),
                plan.full_intervals,
                seconds / 3600.0,
                dir.display()
            ));
        }
    }
    Ok(())
}

/// Run (or continue) a plan into its run folder and write the report. `progress` gets a stage of 1000 steps
/// (the fraction of the plan done) and the label of the point under way.
///
/// # Errors
/// A plan or point that cannot run, a folder that may not be used, a file that cannot be read or written.
pub fn run(
    start: &ValidateStart,
    progress: &dyn Progress,
    say: Say<'_>,
) -> anyhow::Result<Written> {
    let o = open(start, say)?;
    let dir = o.guard.dir().to_path_buf();
    crate::io::folder::write_result(&dir.join("command"), &format!("{}\n", o.command))?;
    announce(&o.plan, o.mode, &dir, say)?;
    progress.begin("validate", 1000);
    let shown = AtomicU64::new(0);
    let report_progress = |fraction: f64, label: &str| {
        let at = (fraction * 1000.0).round() as u64;
        let before = shown.fetch_max(at, Ordering::Relaxed);
        progress.advance(at.saturating_sub(before));
        progress.note(label);
    };
    let folder = RunFolder::new(&dir, o.plan.checkpoint_minutes);
    let outcome = run_plan(&o.plan, o.mode, &report_progress, Some(&folder))?;
    progress.end();
    let report = build_report(&o.plan, &outcome, &o.references)?;
    let provenance = Provenance {
        command: o.command,
        commit: commit(),
        date: utc_now(),
    };
    let files = write_report(&dir, &o.plan, &outcome, &report, &provenance)?;
    let final_dir = o.guard.finish()?;
    let files = files
        .iter()
        .map(|f| final_dir.join(f.strip_prefix(&dir).unwrap_or(f)))
        .collect();
    Ok(Written {
        markdown: markdown(&o.plan, &outcome, &report, &provenance),
        files,
    })
}

/// How a shard starts: a new sharded run folder for `plan` (checked, from `plan_file`) at `out`, or the shard of
/// an existing one.
#[derive(Debug, Clone)]
pub enum ShardStart {
    /// Start the shard in a new (or shared) sharded run folder.
    New {
        /// The plan.
        plan: Box<ValidationPlan>,
        /// Where it came from (named in errors).
        plan_file: Option<PathBuf>,
        /// The sharded run folder.
        out: PathBuf,
    },
    /// Continue (or start) the shard of this sharded run folder.
    Resume(PathBuf),
}

/// Run (or continue) shard `spec`; returns the folder and the number of replicas it finished.
///
/// # Errors
/// As [`crate::validation::shard::run_shard`], and a plan that cannot run.
pub fn shard(
    start: &ShardStart,
    spec: ShardSpec,
    say: Say<'_>,
) -> anyhow::Result<(ShardedFolder, usize)> {
    let (folder, plan, resume) = match start {
        ShardStart::Resume(dir) => {
            let folder = ShardedFolder::new(dir);
            let plan = folder.load_plan("--resume")?;
            (folder, plan, true)
        }
        ShardStart::New {
            plan,
            plan_file,
            out,
        } => {
            let plan = (**plan).clone();
            preflight(&plan, plan_file.as_deref())?;
            spec.check_units(crate::validation::shard::units(&plan)?.len(), "--shard")?;
            let folder = ShardedFolder::new(out);
            folder.prepare(&plan)?;
            (folder, plan, false)
        }
    };
    let tag = format!("shard {}/{}", spec.index, spec.count);
    say(&format!(
        "validate ({tag}, full mode): {} intervals per replica; results in {}",
        plan.intervals_per_replica(),
        folder.shard_dir(spec.index).display()
    ));
    let done = crate::validation::shard::run_shard(&folder, &plan, spec, resume, &|m: &str| {
        say(&format!("{tag}: {m}"))
    })?;
    Ok((folder, done.len()))
}

/// A merge written: the report, the shards' states, and the replicas merged.
#[derive(Debug, Clone)]
pub struct MergeWritten {
    /// The report and its files.
    pub written: Written,
    /// Every shard, `1..=N`.
    pub shards: Vec<crate::validation::shard::ShardStatus>,
    /// Replicas merged.
    pub replicas: usize,
}

impl MergeWritten {
    /// The shards that have not finished.
    pub fn pending(&self) -> Vec<usize> {
        self.shards
            .iter()
            .filter(|s| s.state != ShardState::Finished)
            .map(|s| s.shard)
            .collect()
    }
}

/// Merge the finished shards of `dir` into its points, interval logs and report (never writing into
/// `DIR/shards`); `say` gets the state of every shard first.
///
/// # Errors
/// As [`crate::validation::shard::merge`], no finished replica yet, a file that cannot be written.
pub fn merge(dir: &Path, say: Say<'_>) -> anyhow::Result<MergeWritten> {
    let merged = crate::validation::shard::merge(&ShardedFolder::new(dir))?;
    for s in &merged.shards {
        say(&s.to_string());
    }
    if merged.outcome.points.is_empty() {
        return Err(Error::invalid(
            "--merge",
            format!(
                "{}: no shard has finished a replica yet; nothing to merge",
                dir.display()
            ),
        )
        .into());
    }
    let _lock = crate::io::folder::RunLock::acquire(dir)?;
    let plan = &merged.plan;
    let points = dir.join("points");
    crate::io::fs::create_dir_all(&points)?;
    for p in &merged.outcome.points {
        crate::io::checkpoint::save_json(&points.join(format!("{}.json", p.label)), p)?;
    }
    for (label, replica, log) in &merged.logs {
        let to = points.join(label).join(format!("replica-{replica}.csv"));
        crate::io::fs::create_dir_all(&points.join(label))?;
        let text = crate::io::fs::read_to_string(log)?;
        crate::io::folder::write_result(&to, &text)?;
    }
    let command = this_command();
    crate::io::folder::write_result(&dir.join("command"), &format!("{command}\n"))?;
    let report = build_report(plan, &merged.outcome, &plan.reference_pairs()?)?;
    let provenance = Provenance {
        command,
        commit: commit(),
        date: utc_now(),
    };
    let files = write_report(dir, plan, &merged.outcome, &report, &provenance)?;
    Ok(MergeWritten {
        written: Written {
            markdown: markdown(plan, &merged.outcome, &report, &provenance),
            files,
        },
        shards: merged.shards,
        replicas: merged.logs.len(),
    })
}

/// The Slurm scripts of a sharded run, written.
#[derive(Debug, Clone)]
pub struct SlurmScripts {
    /// The cost table of the plan (printed first).
    pub costs: String,
    /// The sharded run folder (absolute).
    pub dir: PathBuf,
    /// The running binary (absolute).
    pub binary: PathBuf,
    /// The job-array script.
    pub run: PathBuf,
    /// The merge script.
    pub merge: PathBuf,
}

/// The number of shards of a Slurm run of `plan`: `shards`, or one per replica of the plan, checked.
///
/// # Errors
/// Zero shards or more than the plan's replicas (named `--shards`).
pub fn slurm_shards(plan: &ValidationPlan, shards: Option<usize>) -> anyhow::Result<usize> {
    let replicas = crate::validation::shard::units(plan)?.len();
    let shards = shards.unwrap_or(replicas);
    if shards == 0 {
        return Err(Error::out_of_range(
            "--shards",
            0.0,
            format!("1 <= shards <= {replicas} (the replicas of the plan in all)"),
        )
        .into());
    }
    ShardSpec {
        index: 1,
        count: shards,
    }
    .check_units(replicas, "--shards")?;
    Ok(shards)
}

/// Set up the sharded run folder `out` for `plan` and write its Slurm scripts (`DIR/slurm/run.sbatch`,
/// `DIR/slurm/merge.sbatch`); `costs` is called with the cost table before anything is written.
///
/// # Errors
/// Invalid settings, a folder that may not be used, a file that cannot be written.
pub fn slurm(
    plan: &ValidationPlan,
    settings: &SlurmSettings,
    out: &Path,
    costs: &dyn Fn(&str),
) -> anyhow::Result<SlurmScripts> {
    use crate::validation::estimate::{cost_table, estimate_costs};
    use crate::validation::slurm::{array_script, merge_script};
    settings.validate()?;
    let recorded = Path::new("data/validation");
    let table = cost_table(plan, &estimate_costs(plan, recorded)?);
    costs(&table);
    ShardedFolder::new(out).prepare(plan)?;
    let dir = crate::io::fs::canonicalize(out)?;
    let binary = std::env::current_exe()
        .map_err(|e| Error::io("the running grancasimir binary", e))
        .and_then(|p| crate::io::fs::canonicalize(&p))?;
    let scripts = dir.join("slurm");
    crate::io::fs::create_dir_all(&scripts)?;
    let run = scripts.join("run.sbatch");
    let merge = scripts.join("merge.sbatch");
    crate::io::folder::write_result(&run, &array_script(&binary, &dir, settings))?;
    crate::io::folder::write_result(&merge, &merge_script(&binary, &dir, settings))?;
    Ok(SlurmScripts {
        costs: table,
        dir,
        binary,
        run,
        merge,
    })
}
