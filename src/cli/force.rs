//! The `force` command: the fluctuation-induced force on every intruder of a configuration file
//! (docs/theory.md sections 6.3 and 6.5; [`crate::study::force`]).

use crate::cli::flags::{ModelFlags, OutputFolderFlags, OutputFormat};
use crate::study::force::{
    compute, compute_from_structure, pair_line, write, ForceReport, CSV_FILE,
};
use crate::study::model::Resolved;
use std::path::Path;
use std::path::PathBuf;

/// Arguments of `grancasimir force`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
#[command(group(clap::ArgGroup::new(crate::cli::flags::WRITTEN).args(["out"]).multiple(true)))]
pub struct Args {
    /// Configuration file (TOML: phi, alpha, box_side, `[[intruder]]` tables with x, y, radius; see data/configs/).
    pub config: PathBuf,
    /// State-point and model flags.
    #[command(flatten)]
    pub flags: ModelFlags,
    /// The output folder: DIR/forces.csv (columns intruder,x,y,radius,f_x,f_y,f_abs,angle_deg).
    #[command(flatten)]
    pub output: OutputFolderFlags,
    /// Put the structure factors S_nn, S_nT measured by this `md` run folder (its summary.json; same phi and
    /// alpha) into g(k) in place of the theory's, and print the forces with their errors from the MD errors
    /// (docs/md-engine.md, "Forces from measured structure factors").
    #[arg(long, value_name = "MD_RUN_DIR", conflicts_with = "out")]
    pub structure: Option<PathBuf>,
    /// Output on standard output: a table (`text`), the CSV of --out (`csv`) or JSON (`json`).
    #[arg(long, value_enum, default_value_t = OutputFormat::Text, conflicts_with = "structure")]
    pub format: OutputFormat,
}

/// Run `grancasimir force`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let resolved = args.flags.overrides().resolve(&args.config)?;
    let out = args.output.prepare(&[CSV_FILE.to_string()])?;
    crate::cli::print_warnings(&resolved.warnings);
    if let Some(run) = &args.structure {
        return print_from_structure(&resolved, &args.config, run);
    }
    let report = compute(&resolved)?;
    match args.format {
        OutputFormat::Text => print_table(&resolved, &args.config, &report),
        OutputFormat::Csv => write(None, &args.config, &resolved, &report)?,
        OutputFormat::Json => {
            let json = serde_json::json!({
                "conventions": crate::study::model::CONVENTIONS,
                "units": "lengths in r, forces in T_0/r",
                "forces": report.forces,
                "pair_force": report.pair,
            });
            println!("{}", serde_json::to_string_pretty(&json)?);
        }
    }
    // --out writes its file whatever standard output shows; the note goes to standard error when standard output
    // carries CSV or JSON, so that it stays machine-readable.
    if let Some(dir) = out {
        let path = dir.join(CSV_FILE);
        write(Some(&path), &args.config, &resolved, &report)?;
        if args.format == OutputFormat::Text {
            println!("wrote {}", path.display());
        } else {
            eprintln!("wrote {}", path.display());
        }
    }
    Ok(())
}

/// The forces as a table on standard output.
fn print_table(resolved: &Resolved, config: &Path, report: &ForceReport) {
    for line in &resolved.header_lines(config)[1..] {
        println!("{line}");
    }
    println!(
        "{:>8} {:>10} {:>10} {:>8} {:>14} {:>14} {:>14} {:>10}",
        "intruder", "x", "y", "radius", "f_x", "f_y", "|f|", "angle_deg"
    );
    for f in &report.forces {
        println!(
            "{:>8} {:>10.4} {:>10.4} {:>8.4} {:>+14.7} {:>+14.7} {:>14.7} {:>10.3}",
            f.name,
            f.center[0],
            f.center[1],
            f.radius,
            f.force[0],
            f.force[1],
            f.magnitude(),
            f.angle_degrees()
        );
    }
    if let Some(pair) = report.pair {
        println!("{}", pair_line(pair));
    }
}

/// `force --structure RUN`: the forces from the run's measured structure factors, with errors.
fn print_from_structure(resolved: &Resolved, config: &Path, run: &Path) -> anyhow::Result<()> {
    let out = compute_from_structure(resolved, run)?;
    for line in &resolved.header_lines(config)[1..] {
        println!("{line}");
    }
    println!("structure factors: {}", out.source);
    println!(
        "{:>8} {:>10} {:>10} {:>8} {:>14} {:>12} {:>14} {:>12}",
        "intruder", "x", "y", "radius", "f_x", "+-", "f_y", "+-"
    );
    for (i, f) in out.report.forces.iter().enumerate() {
        let e = out.errors.as_ref().map_or([f64::NAN; 2], |e| e[i]);
        println!(
            "{:>8} {:>10.4} {:>10.4} {:>8.4} {:>+14.7} {:>12.7} {:>+14.7} {:>12.7}",
            f.name, f.center[0], f.center[1], f.radius, f.force[0], e[0], f.force[1], e[1]
        );
    }
    if let Some(pair) = out.report.pair {
        println!(
            "{} +- {:.7} (from the MD errors)",
            pair_line(pair),
            out.pair_error.unwrap_or(f64::NAN)
        );
    }
    Ok(())
}
