//! The `validate` command: MD and theory side by side, with a Markdown report (docs: README "Validation").

use crate::error::Error;
use crate::validation::report::{build_report, write_report, Provenance};
use crate::validation::run::estimate_full_seconds;
use crate::validation::{run_plan, Mode, ReferencePair, RunFolder, ValidationPlan};
use std::path::PathBuf;

/// Arguments of `grancasimir validate`.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Quick mode (the default): a time budget of about 13 minutes of simulation, points stop early once the
    /// sign of their force is resolved at 3 sigma.
    #[arg(long, conflicts_with = "full")]
    pub quick: bool,
    /// Full mode: SSW12's statistics (12000 intervals per point); prints the estimated duration first.
    #[arg(long)]
    pub full: bool,
    /// Plan file (TOML; keys of `validation::ValidationPlan`; every key optional).
    #[arg(long)]
    pub plan: Option<PathBuf>,
    /// Quick-mode budget in minutes of simulation (overrides the plan).
    #[arg(long)]
    pub minutes: Option<f64>,
    /// Quick mode: stop a point once the standard error of its force falls below this (T_0/r; overrides the
    /// plan's `target_error`).
    #[arg(long)]
    pub target_error: Option<f64>,
    /// Replicas per point (overrides the plan; they run in parallel).
    #[arg(long)]
    pub replicas: Option<usize>,
    /// Base seed (overrides the plan).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output folder (default: a fresh target/grancasimir/validate-MODE-DATE-TIME; the committed records in
    /// data/validation are written only when named here).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace an existing output folder, if it is a grancasimir run folder not in use (never anything else); the
    /// old results stay until the new run completes.
    #[arg(long)]
    pub force: bool,
    /// Rebuild the report of an earlier (possibly interrupted) run from DIR/plan.toml and its saved points,
    /// without simulating; an interrupted point enters with what it measured up to its last checkpoint.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["full", "quick", "out", "resume"])]
    pub rebuild: Option<PathBuf>,
    /// Continue an interrupted run in DIR with its own plan and mode: finished points are kept, the
    /// interrupted one continues from its checkpoints (written every `checkpoint_minutes` of the plan).
    #[arg(
        long,
        value_name = "DIR",
        conflicts_with_all = ["full", "quick", "out", "plan", "minutes", "target_error", "replicas", "seed", "force"]
    )]
    pub resume: Option<PathBuf>,
    /// Compare the geometry rules (docs/theory.md 6.5) with the MD forces on every intruder of these run folders
    /// (`validate` or `md` folders, comma-separated) instead of running a plan: writes geometry.md,
    /// geometry.csv and geometry-fits.csv to --out and prints the report.
    #[arg(long, value_name = "DIR,...", value_delimiter = ',', conflicts_with_all = ["full", "quick", "plan", "rebuild", "resume"])]
    pub compare_geometry: Option<Vec<PathBuf>>,
    /// Geometry rule of the theory's forces in the report (docs/theory.md section 6.5; overrides the plan's
    /// `geometry`, default normal). With --rebuild, the report of the saved run is rebuilt under this rule.
    #[arg(long, value_enum, conflicts_with_all = ["resume", "compare_geometry"])]
    pub geometry: Option<crate::theory::GeometryRule>,
    /// Run only shard K of N of a full-mode plan (K from 1, as $SLURM_ARRAY_TASK_ID of `--array=1-N`): the
    /// replicas u (point by point, replica by replica) with u mod N = K - 1, seeds as in a single-process run,
    /// into DIR/shards/K of --out DIR; with --resume DIR instead of --plan/--out, continue (or start) shard K of
    /// that sharded run folder. Always full mode. docs/md-engine.md, "Sharded runs and Slurm".
    #[arg(long, value_name = "K/N", conflicts_with_all = ["quick", "rebuild", "compare_geometry", "merge", "slurm", "force"])]
    pub shard: Option<String>,
    /// Merge the finished shards of the sharded run folder DIR into DIR's report, CSV and figures (the
    /// statistics bitwise those of a single-process run of the same replicas); says which shards are missing,
    /// running or unfinished. Never writes into DIR/shards.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["quick", "full", "plan", "out", "rebuild", "resume", "compare_geometry", "minutes", "target_error", "replicas", "seed", "force", "geometry"])]
    pub merge: Option<PathBuf>,
    /// Write Slurm scripts for the plan into --out DIR: DIR/slurm/run.sbatch (a job array, one task per shard,
    /// each `validate --resume DIR --shard $SLURM_ARRAY_TASK_ID/N`, requeueable) and DIR/slurm/merge.sbatch (to
    /// submit with --dependency=afterok on the array). Prints the estimated core-hours per point first.
    #[arg(long, conflicts_with_all = ["quick", "rebuild", "resume", "compare_geometry", "force"])]
    pub slurm: bool,
    /// With --slurm: the partition of the jobs.
    #[arg(long, requires = "slurm")]
    pub partition: Option<String>,
    /// With --slurm: the time limit of each array task, HH:MM:SS or D-HH:MM:SS.
    #[arg(long, value_name = "HH:MM:SS", requires = "slurm")]
    pub time: Option<String>,
    /// With --slurm: CPUs per array task (a shard's replicas run in parallel on them; default 1).
    #[arg(long, requires = "slurm")]
    pub cpus_per_task: Option<usize>,
    /// With --slurm: the number of shards N (default: one per replica of the plan, points x replicas).
    #[arg(long, requires = "slurm")]
    pub shards: Option<usize>,
    /// With --slurm: submit both scripts with `sbatch --parsable` (the merge with --dependency=afterok on the
    /// array) and print the job ids.
    #[arg(long, requires = "slurm")]
    pub submit: bool,
}

/// The plan and mode saved in the run folder `dir`.
fn saved_plan(dir: &std::path::Path) -> anyhow::Result<(ValidationPlan, Mode)> {
    let plan_path = dir.join("plan.toml");
    if !plan_path.exists() {
        anyhow::bail!(
            "{} is not a validation run folder: it has no plan.toml",
            dir.display()
        );
    }
    let plan = ValidationPlan::load(&plan_path)?;
    let mode_text = std::fs::read_to_string(dir.join("mode")).unwrap_or_else(|_| "quick".into());
    let mode = if mode_text.trim() == "full" {
        Mode::Full
    } else {
        Mode::Quick
    };
    Ok((plan, mode))
}

/// Rebuild the report of `dir` from its saved points (finished, or partial for an interrupted point).
fn rebuild(
    dir: &std::path::Path,
    geometry: Option<crate::theory::GeometryRule>,
) -> anyhow::Result<()> {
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
            eprintln!(
                "{}: interrupted, {} intervals up to its last checkpoint",
                p.label, outcome.intervals
            );
            points.push(outcome);
        }
    }
    if points.is_empty() {
        anyhow::bail!("{}: no measured points to rebuild from", dir.display());
    }
    let wall_seconds = points.iter().map(|p| p.wall_seconds).sum();
    let outcome = crate::validation::ValidationOutcome {
        mode,
        points,
        wall_seconds,
    };
    let report = build_report(&plan, &outcome, &plan.reference_pairs()?)?;
    let provenance = Provenance {
        command: std::fs::read_to_string(dir.join("command"))
            .unwrap_or_default()
            .trim()
            .to_string(),
        commit: commit(),
        date: utc_now(),
    };
    let files = write_report(dir, &plan, &outcome, &report, &provenance)?;
    println!(
        "{}",
        crate::validation::report::markdown(&plan, &outcome, &report, &provenance)
    );
    eprintln!("rebuilt {} files in {}", files.len(), dir.display());
    Ok(())
}

/// The geometry comparison of `sources`, printed and written to `out` if given.
fn compare_geometry(sources: &[PathBuf], out: Option<&std::path::Path>) -> anyhow::Result<()> {
    use crate::validation::geometry::GeometryComparison;
    let comparison = GeometryComparison::new(sources)?;
    let markdown = format!(
        "# Geometry rules against the MD\n\nCommand `{}`, {}.\n\n{}",
        this_command(),
        utc_now(),
        comparison.markdown()
    );
    println!("{markdown}");
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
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
        eprintln!(
            "wrote geometry.md, geometry.csv, geometry-fits.csv in {}",
            dir.display()
        );
    }
    Ok(())
}

/// The commit the running binary was built from (not the checkout it runs in).
fn commit() -> String {
    crate::BUILD_COMMIT.to_string()
}

/// The command line of this process and the commit of its binary, as recorded in a run folder's `command`.
fn this_command() -> String {
    format!(
        "{} (grancasimir built at commit {})",
        std::env::args().collect::<Vec<_>>().join(" "),
        crate::BUILD_COMMIT
    )
}

/// UTC date and time from the system clock (civil calendar from days since the epoch).
fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    // Howard Hinnant's civil_from_days.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02} UTC",
        rem / 3600,
        (rem % 3600) / 60
    )
}

/// The plan of a new run from the arguments: the plan file (or the default plan) with the flags' overrides,
/// checked (errors name the flag).
/// Check every point's state and placement of `plan` before anything is written; an error names the plan
/// file when the plan came from one.
fn preflight(args: &Args, plan: &ValidationPlan) -> crate::Result<()> {
    crate::validation::run::preflight(plan).map_err(|e| match &args.plan {
        Some(p) => crate::config::in_file(e, p),
        None => e,
    })
}

fn plan_of(args: &Args) -> anyhow::Result<ValidationPlan> {
    let mut plan = match &args.plan {
        Some(p) => {
            let plan = ValidationPlan::load(p)?;
            plan.validate().map_err(|e| crate::config::in_file(e, p))?;
            plan
        }
        None => ValidationPlan::default(),
    };
    if let Some(m) = args.minutes {
        plan.quick_minutes = m;
    }
    if let Some(e) = args.target_error {
        if !(e.is_finite() && e >= 0.0) {
            return Err(Error::out_of_range(
                "--target-error",
                e,
                "target-error >= 0 (finite, T_0/r)",
            )
            .into());
        }
        plan.target_error = e;
    }
    if let Some(r) = args.replicas {
        plan.replicas = r;
    }
    if let Some(s) = args.seed {
        plan.seed = s;
    }
    if let Some(g) = args.geometry {
        plan.geometry = g;
    }
    plan.validate().map_err(|e| match e {
        Error::OutOfRange { name, value, range } => Error::OutOfRange {
            name: flag_of(&name),
            value,
            range,
        },
        other => other,
    })?;
    Ok(plan)
}

/// Set up a new run folder from the arguments: the plan (with overrides), the mode, and the folder holding
/// what a rebuild or a resume needs (the plan and the mode).
/// The plan, mode and folder of a new run, with the plan's reference pairs (loaded before the folder is made, so
/// that a bad `pair_references` is refused before anything runs).
fn new_run(
    args: &Args,
) -> anyhow::Result<(
    ValidationPlan,
    Mode,
    crate::io::folder::RunFolderGuard,
    Vec<ReferencePair>,
)> {
    let mode = if args.full { Mode::Full } else { Mode::Quick };
    let plan = plan_of(args)?;
    let references = plan.reference_pairs()?;
    // Every point's state and placement checked before the folder is made or replaced.
    preflight(args, &plan)?;
    let dir = args.out.clone().unwrap_or_else(|| {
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
            if mode == Mode::Full { "full" } else { "quick" },
            stamp.trim_end_matches("-")
        ))
    });
    let guard = crate::io::folder::RunFolderGuard::create(
        &dir,
        args.force,
        "validate",
        Some(plan_digest(&plan)),
    )?;
    let dir = guard.dir().to_path_buf();
    std::fs::create_dir_all(dir.join("points")).map_err(|e| Error::io(&dir, e))?;
    let saved = [
        ("plan.toml", plan_text(&plan)),
        (
            "mode",
            format!("{}\n", if mode == Mode::Full { "full" } else { "quick" }),
        ),
    ];
    for (name, text) in saved {
        crate::io::folder::write_result(&dir.join(name), &text)?;
    }
    Ok((plan, mode, guard, references))
}

/// The flag that sets plan key `key` (`quick_minutes` -> `--minutes`), or the key itself.
fn flag_of(key: &str) -> String {
    match key {
        "quick_minutes" => "--minutes (plan key quick_minutes)".into(),
        "target_error" => "--target-error".into(),
        "replicas" => "--replicas".into(),
        other => other.into(),
    }
}

/// The plan as saved in a run folder.
fn plan_text(plan: &ValidationPlan) -> String {
    plan.to_toml()
}

/// The digest of a plan (of its saved text, so that an edited `plan.toml` is told from the one the run began
/// with).
fn plan_digest(plan: &ValidationPlan) -> u64 {
    plan.digest()
}

/// Run `grancasimir validate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(dir) = &args.rebuild {
        return rebuild(dir, args.geometry);
    }
    if let Some(sources) = &args.compare_geometry {
        return compare_geometry(sources, args.out.as_deref());
    }
    if let Some(dir) = &args.merge {
        return merge(dir);
    }
    if args.slurm {
        return slurm(&args);
    }
    if let Some(spec) = &args.shard {
        return shard(&args, spec);
    }
    if let Some(dir) = &args.resume {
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
    }
    let (plan, mode, guard, references, command) = match &args.resume {
        Some(dir) => {
            let (plan, mode) = saved_plan(dir)?;
            let plan_path = dir.join("plan.toml");
            plan.validate()
                .map_err(|e| crate::config::in_file(e, &plan_path))?;
            let guard = crate::io::folder::RunFolderGuard::resume(
                dir,
                "validate",
                plan_digest(&plan),
                &plan_path,
            )?;
            let references = plan.reference_pairs()?;
            eprintln!("validate: continuing the run in {}", dir.display());
            let before = std::fs::read_to_string(dir.join("command")).unwrap_or_default();
            let command = format!("{} (continued with: {})", before.trim(), this_command());
            (plan, mode, guard, references, command)
        }
        None => {
            let (plan, mode, guard, references) = new_run(&args)?;
            (plan, mode, guard, references, this_command())
        }
    };
    let dir = guard.dir().to_path_buf();
    crate::io::folder::write_result(&dir.join("command"), &format!("{command}\n"))?;
    let points = plan.points()?;
    match mode {
        Mode::Quick => eprintln!(
            "validate (quick): {} points, about {:.1} minutes of simulation on {} replicas each; results in {}",
            points.len(),
            plan.quick_minutes,
            plan.replicas,
            dir.display()
        ),
        Mode::Full => {
            eprintln!("validate (full): calibrating the engine speed ...");
            let seconds = estimate_full_seconds(&plan)?;
            eprintln!(
                "validate (full): {} points x {} intervals: estimated {:.1} hours on this machine; results in {}",
                points.len(),
                plan.full_intervals,
                seconds / 3600.0,
                dir.display()
            );
        }
    }
    let bar = if crate::cli::flags::progress_shown() {
        let bar = indicatif::ProgressBar::new(1000);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {percent:>3}% {elapsed_precise} ETA {eta} {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(bar)
    } else {
        None
    };
    let progress = |fraction: f64, label: &str| {
        if let Some(b) = &bar {
            b.set_position((fraction * 1000.0).round() as u64);
            b.set_message(label.to_string());
        }
    };
    let folder = RunFolder::new(&dir, plan.checkpoint_minutes);
    let outcome = run_plan(&plan, mode, &progress, Some(&folder))?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let report = build_report(&plan, &outcome, &references)?;
    let provenance = Provenance {
        command,
        commit: commit(),
        date: utc_now(),
    };
    let files = write_report(&dir, &plan, &outcome, &report, &provenance)?;
    let final_dir = guard.finish()?;
    let files: Vec<PathBuf> = files
        .iter()
        .map(|f| final_dir.join(f.strip_prefix(&dir).unwrap_or(f)))
        .collect();
    let md = crate::validation::report::markdown(&plan, &outcome, &report, &provenance);
    println!("{md}");
    eprintln!(
        "wrote {}",
        files
            .iter()
            .map(|f| f.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

/// `validate --shard K/N`: run (or, with `--resume DIR`, continue) one shard of a sharded full-mode run.
fn shard(args: &Args, text: &str) -> anyhow::Result<()> {
    use crate::validation::shard::{run_shard, ShardSpec, ShardedFolder};
    let spec = ShardSpec::parse(text)?;
    let (folder, plan, resume) = match &args.resume {
        Some(dir) => {
            let folder = ShardedFolder::new(dir);
            let plan = folder.load_plan("--resume")?;
            (folder, plan, true)
        }
        None => {
            let Some(out) = &args.out else {
                return Err(Error::invalid(
                    "--shard",
                    "needs --out DIR (the sharded run folder; shard K writes into DIR/shards/K), or --resume DIR \
                     to continue a shard of an existing sharded run folder",
                )
                .into());
            };
            let plan = plan_of(args)?;
            preflight(args, &plan)?;
            spec.check_units(crate::validation::shard::units(&plan)?.len(), "--shard")?;
            let folder = ShardedFolder::new(out);
            folder.prepare(&plan)?;
            (folder, plan, false)
        }
    };
    let tag = format!("shard {}/{}", spec.index, spec.count);
    eprintln!(
        "validate ({tag}, full mode): {} intervals per replica; results in {}",
        plan.intervals_per_replica(),
        folder.shard_dir(spec.index).display()
    );
    let done = run_shard(&folder, &plan, spec, resume, &|m: &str| {
        eprintln!("{tag}: {m}")
    })?;
    eprintln!(
        "{tag}: finished, {} replicas; once every shard finished: grancasimir validate --merge {}",
        done.len(),
        folder.dir().display()
    );
    Ok(())
}

/// `validate --merge DIR`: combine the finished shards into DIR's report.
fn merge(dir: &std::path::Path) -> anyhow::Result<()> {
    use crate::validation::shard::{merge, ShardState, ShardedFolder};
    let folder = ShardedFolder::new(dir);
    let merged = merge(&folder)?;
    for s in &merged.shards {
        eprintln!("{s}");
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
    std::fs::create_dir_all(&points).map_err(|e| Error::io(&points, e))?;
    for p in &merged.outcome.points {
        crate::io::checkpoint::save_json(&points.join(format!("{}.json", p.label)), p)?;
    }
    for (label, replica, log) in &merged.logs {
        let to = points.join(label).join(format!("replica-{replica}.csv"));
        std::fs::create_dir_all(points.join(label)).map_err(|e| Error::io(&points, e))?;
        let text = std::fs::read_to_string(log).map_err(|e| Error::io(log, e))?;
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
    println!(
        "{}",
        crate::validation::report::markdown(plan, &merged.outcome, &report, &provenance)
    );
    let pending: Vec<String> = merged
        .shards
        .iter()
        .filter(|s| s.state != ShardState::Finished)
        .map(|s| s.shard.to_string())
        .collect();
    if pending.is_empty() {
        eprintln!(
            "merged all {} shards into {} ({} files)",
            merged.shards.len(),
            dir.display(),
            files.len()
        );
    } else {
        eprintln!(
            "merge incomplete: shards {} have not finished (see above); the report holds the {} finished \
             replicas only (points with missing replicas marked interrupted); merge again when they finish",
            pending.join(", "),
            merged.logs.len()
        );
    }
    Ok(())
}

/// `validate --slurm`: the cost estimate, then the job-array and merge scripts (and, with --submit, the jobs).
fn slurm(args: &Args) -> anyhow::Result<()> {
    use crate::validation::estimate::{cost_table, estimate_costs};
    use crate::validation::shard::{units, ShardSpec, ShardedFolder};
    use crate::validation::slurm::{
        array_script, merge_script, parsable_job_id, shell_quote, SlurmSettings,
    };
    let Some(out) = &args.out else {
        return Err(Error::invalid(
            "--slurm",
            "needs --out DIR: the sharded run folder that the array's tasks write into (DIR/shards/K) and the \
             merge job reads; give an absolute or relative path, e.g. --out runs/sweep",
        )
        .into());
    };
    let plan = plan_of(args)?;
    preflight(args, &plan)?;
    let replicas = units(&plan)?.len();
    let shards = args.shards.unwrap_or(replicas);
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
    let settings = SlurmSettings {
        shards,
        partition: args.partition.clone(),
        time: args.time.clone(),
        cpus_per_task: args.cpus_per_task.unwrap_or(1),
    };
    settings.validate()?;
    let recorded = std::path::Path::new("data/validation");
    let costs = estimate_costs(&plan, recorded)?;
    println!("{}", cost_table(&plan, &costs));
    let folder = ShardedFolder::new(out);
    folder.prepare(&plan)?;
    let dir = std::fs::canonicalize(out).map_err(|e| Error::io(out, e))?;
    let binary = std::env::current_exe()
        .and_then(std::fs::canonicalize)
        .map_err(|e| Error::io("the running grancasimir binary", e))?;
    let scripts = dir.join("slurm");
    std::fs::create_dir_all(&scripts).map_err(|e| Error::io(&scripts, e))?;
    let run_path = scripts.join("run.sbatch");
    let merge_path = scripts.join("merge.sbatch");
    crate::io::folder::write_result(&run_path, &array_script(&binary, &dir, &settings))?;
    crate::io::folder::write_result(&merge_path, &merge_script(&binary, &dir, &settings))?;
    println!(
        "wrote {} (a job array of {shards} tasks, one per shard) and {}",
        run_path.display(),
        merge_path.display()
    );
    let by_hand = format!(
        "jid=$(sbatch --parsable {}) && sbatch --dependency=afterok:$jid {}",
        shell_quote(&run_path),
        shell_quote(&merge_path)
    );
    if !args.submit {
        let installed = std::process::Command::new("sbatch")
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success());
        println!("submit with: {by_hand}");
        if !installed {
            println!(
                "(sbatch is not installed here: copy the folder to a Slurm cluster, or run the shards by hand: \
                 for k in $(seq 1 {shards}); do {} validate --resume {} --shard $k/{shards} & done; wait; {} \
                 validate --merge {})",
                shell_quote(&binary),
                shell_quote(&dir),
                shell_quote(&binary),
                shell_quote(&dir)
            );
        }
        return Ok(());
    }
    let submit = |extra: &[String], script: &std::path::Path| -> anyhow::Result<u64> {
        let out = std::process::Command::new("sbatch")
            .arg("--parsable")
            .args(extra)
            .arg(script)
            .output()
            .map_err(|e| {
                Error::invalid(
                    "--submit",
                    format!(
                        "cannot run sbatch ({e}); is Slurm installed? The scripts are written: {by_hand}"
                    ),
                )
            })?;
        let text = String::from_utf8_lossy(&out.stdout);
        match parsable_job_id(&text) {
            Some(id) if out.status.success() => Ok(id),
            _ => Err(Error::invalid(
                "--submit",
                format!(
                    "sbatch {} failed ({}): {}{}",
                    script.display(),
                    out.status,
                    text.trim(),
                    String::from_utf8_lossy(&out.stderr).trim()
                ),
            )
            .into()),
        }
    };
    let array = submit(&[], &run_path)?;
    let merge = submit(&[format!("--dependency=afterok:{array}")], &merge_path)?;
    println!(
        "submitted: array job {array} (tasks {array}_1 .. {array}_{shards}), merge job {merge} \
         (--dependency=afterok:{array})"
    );
    println!("array_job_id={array}\nmerge_job_id={merge}");
    Ok(())
}
