//! The `validate` command: MD and theory side by side, with a Markdown report (docs: README "Validation").

use crate::cli::flags::TerminalProgress;
use crate::error::Error;
use crate::study::validate::{MergeWritten, ShardStart, ValidateStart, Written};
use crate::validation::{Mode, ValidationPlan};
use std::path::{Path, PathBuf};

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
    /// Replicas per point, 1 to 1000 (overrides the plan; they run in parallel).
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

/// The plan of a new run from the arguments: the plan file (or the default plan) with the flags' overrides,
/// checked (errors name the flag).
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
        // A seed whose replica seeds overflow: the flag if it set the seed, else the plan file's key.
        Error::InvalidParameter { name, reason } if name == "seed" => {
            match (args.seed, &args.plan) {
                (Some(_), _) => Error::invalid("--seed", reason),
                (None, Some(p)) => crate::config::in_file(Error::invalid(name, reason), p),
                (None, None) => Error::invalid(name, reason),
            }
        }
        other => other,
    })?;
    Ok(plan)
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

/// Print a written report: its Markdown on standard output.
fn print_report(written: &Written) {
    println!("{}", written.markdown);
}

fn say(line: &str) {
    eprintln!("{line}");
}

/// Run `grancasimir validate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(dir) = &args.rebuild {
        let written = crate::study::validate::rebuild(dir, args.geometry, &say)?;
        print_report(&written);
        eprintln!("rebuilt {} files in {}", written.files.len(), dir.display());
        return Ok(());
    }
    if let Some(sources) = &args.compare_geometry {
        let written = crate::study::validate::compare_geometry(sources, args.out.as_deref(), &say)?;
        print_report(&written);
        if let Some(dir) = &args.out {
            eprintln!(
                "wrote geometry.md, geometry.csv, geometry-fits.csv in {}",
                dir.display()
            );
        }
        return Ok(());
    }
    if let Some(dir) = &args.merge {
        let merged = crate::study::validate::merge(dir, &say)?;
        print_merge(dir, &merged);
        return Ok(());
    }
    if args.slurm {
        return slurm(&args);
    }
    if let Some(spec) = &args.shard {
        return shard(&args, spec);
    }
    let start = match &args.resume {
        Some(dir) => ValidateStart::Resume(dir.clone()),
        None => ValidateStart::New {
            mode: if args.full { Mode::Full } else { Mode::Quick },
            plan: Box::new(plan_of(&args)?),
            plan_file: args.plan.clone(),
            out: args.out.clone(),
            force: args.force,
        },
    };
    let written = crate::study::validate::run(&start, &TerminalProgress::new(), &say)?;
    print_report(&written);
    eprintln!(
        "wrote {}",
        written
            .files
            .iter()
            .map(|f| f.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

/// What `validate --merge DIR` prints after the report: whether every shard was merged.
fn print_merge(dir: &Path, merged: &MergeWritten) {
    print_report(&merged.written);
    let pending = merged.pending();
    if pending.is_empty() {
        eprintln!(
            "merged all {} shards into {} ({} files)",
            merged.shards.len(),
            dir.display(),
            merged.written.files.len()
        );
    } else {
        let pending: Vec<String> = pending.iter().map(usize::to_string).collect();
        eprintln!(
            "merge incomplete: shards {} have not finished (see above); the report holds the {} finished \
             replicas only (points with missing replicas marked interrupted); merge again when they finish",
            pending.join(", "),
            merged.replicas
        );
    }
}

/// `validate --shard K/N`: run (or, with `--resume DIR`, continue) one shard of a sharded full-mode run.
fn shard(args: &Args, text: &str) -> anyhow::Result<()> {
    let spec = crate::validation::shard::ShardSpec::parse(text)?;
    let start = match (&args.resume, &args.out) {
        (Some(dir), _) => ShardStart::Resume(dir.clone()),
        (None, Some(out)) => ShardStart::New {
            plan: Box::new(plan_of(args)?),
            plan_file: args.plan.clone(),
            out: out.clone(),
        },
        (None, None) => {
            return Err(Error::invalid(
                "--shard",
                "needs --out DIR (the sharded run folder; shard K writes into DIR/shards/K), or --resume DIR \
                 to continue a shard of an existing sharded run folder",
            )
            .into())
        }
    };
    let (folder, done) = crate::study::validate::shard(&start, spec, &say)?;
    eprintln!(
        "shard {}/{}: finished, {done} replicas; once every shard finished: grancasimir validate --merge {}",
        spec.index,
        spec.count,
        folder.dir().display()
    );
    Ok(())
}

/// `validate --slurm`: the cost estimate, then the job-array and merge scripts (and, with --submit, the jobs).
fn slurm(args: &Args) -> anyhow::Result<()> {
    use crate::validation::slurm::{shell_quote, SlurmSettings};
    let Some(out) = &args.out else {
        return Err(Error::invalid(
            "--slurm",
            "needs --out DIR: the sharded run folder that the array's tasks write into (DIR/shards/K) and the \
             merge job reads; give an absolute or relative path, e.g. --out runs/sweep",
        )
        .into());
    };
    let plan = plan_of(args)?;
    crate::study::validate::preflight(&plan, args.plan.as_deref())?;
    let shards = crate::study::validate::slurm_shards(&plan, args.shards)?;
    let settings = SlurmSettings {
        shards,
        partition: args.partition.clone(),
        time: args.time.clone(),
        cpus_per_task: args.cpus_per_task.unwrap_or(1),
    };
    let s = crate::study::validate::slurm(&plan, &settings, out, &|table| println!("{table}"))?;
    println!(
        "wrote {} (a job array of {shards} tasks, one per shard) and {}",
        s.run.display(),
        s.merge.display()
    );
    let by_hand = format!(
        "jid=$(sbatch --parsable {}) && sbatch --dependency=afterok:$jid {}",
        shell_quote(&s.run),
        shell_quote(&s.merge)
    );
    if !args.submit {
        println!("submit with: {by_hand}");
        if !crate::validation::slurm::sbatch_installed() {
            println!(
                "(sbatch is not installed here: copy the folder to a Slurm cluster, or run the shards by hand: \
                 for k in $(seq 1 {shards}); do {} validate --resume {} --shard $k/{shards} & done; wait; {} \
                 validate --merge {})",
                shell_quote(&s.binary),
                shell_quote(&s.dir),
                shell_quote(&s.binary),
                shell_quote(&s.dir)
            );
        }
        return Ok(());
    }
    let array = crate::validation::slurm::submit(&[], &s.run, &by_hand)?;
    let merge = crate::validation::slurm::submit(
        &[format!("--dependency=afterok:{array}")],
        &s.merge,
        &by_hand,
    )?;
    println!(
        "submitted: array job {array} (tasks {array}_1 .. {array}_{shards}), merge job {merge} \
         (--dependency=afterok:{array})"
    );
    println!("array_job_id={array}\nmerge_job_id={merge}");
    Ok(())
}
