//! The `validate` command: MD and theory side by side, with a Markdown report (docs: README "Validation").

use crate::error::Error;
use crate::validation::report::{build_report, write_report, Provenance};
use crate::validation::run::estimate_full_seconds;
use crate::validation::{run_plan, Mode, ReferencePair, RunFolder, ValidationPlan};
use std::io::IsTerminal;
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
    let mut plan = match &args.plan {
        Some(p) => {
            let plan = ValidationPlan::load(p)?;
            plan.validate()
                .map_err(|e| crate::io::config::in_file(e, p))?;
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
    let references = plan.reference_pairs()?;
    // Every point's state and placement checked before the folder is made or replaced.
    crate::validation::run::preflight(&plan).map_err(|e| match &args.plan {
        Some(p) => crate::io::config::in_file(e, p),
        None => e,
    })?;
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
    // Serialising plain numbers, strings and lists cannot fail.
    toml::to_string_pretty(plan).unwrap_or_default()
}

/// The digest of a plan (of its saved text, so that an edited `plan.toml` is told from the one the run began
/// with).
fn plan_digest(plan: &ValidationPlan) -> u64 {
    crate::io::atomic::fnv1a64(plan_text(plan).as_bytes())
}

/// Run `grancasimir validate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(dir) = &args.rebuild {
        return rebuild(dir, args.geometry);
    }
    if let Some(sources) = &args.compare_geometry {
        return compare_geometry(sources, args.out.as_deref());
    }
    let (plan, mode, guard, references, command) = match &args.resume {
        Some(dir) => {
            let (plan, mode) = saved_plan(dir)?;
            let plan_path = dir.join("plan.toml");
            plan.validate()
                .map_err(|e| crate::io::config::in_file(e, &plan_path))?;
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
    let bar = if std::io::stderr().is_terminal() {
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
