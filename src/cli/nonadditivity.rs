//! The `nonadditivity` command: the force on a target intruder against the vector sum of its pair forces
//! (SSW12 Fig. 3; docs/theory.md section 6.5), optionally swept over the x position of another intruder
//! ([`crate::study::nonadditivity`]).

use crate::cli::flags::{ModelFlags, OutputFolderFlags, OutputFormat};
use crate::study::nonadditivity::{
    check_sweep, check_sweep_positions, compute, prepare, write, NonadditivityResult,
    NonadditivitySettings, Sweep, CSV_FILE,
};
use crate::theory::casimir::Nonadditivity;
use std::path::PathBuf;

/// Arguments of `grancasimir nonadditivity`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
#[command(group(clap::ArgGroup::new(crate::cli::flags::WRITTEN).args(["out"]).multiple(true)))]
pub struct Args {
    /// Configuration file (TOML; see data/configs/triple-x.toml).
    pub config: PathBuf,
    /// Name of the target intruder whose force is analysed.
    #[arg(long)]
    pub target: String,
    /// Sweep the x position of this intruder (SSW12 Fig. 3c sweeps C).
    #[arg(long, requires_all = ["from", "to"])]
    pub sweep_x: Option<String>,
    /// First x of the sweep (length, r; with --sweep-x).
    #[arg(long, requires = "sweep_x")]
    pub from: Option<f64>,
    /// Last x of the sweep (length, r; with --sweep-x).
    #[arg(long, requires = "sweep_x")]
    pub to: Option<f64>,
    /// Number of sweep points (2 to 100000; with --sweep-x).
    #[arg(long, default_value_t = 21, requires = "sweep_x")]
    pub points: usize,
    /// State-point and model flags.
    #[command(flatten)]
    pub flags: ModelFlags,
    /// The output folder: DIR/nonadditivity.csv, the comparison (or the sweep).
    #[command(flatten)]
    pub output: OutputFolderFlags,
    /// Output on standard output: a table (`text`), the CSV of --out (`csv`) or JSON (`json`).
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    pub format: OutputFormat,
}

impl Args {
    /// The settings of the study.
    pub fn settings(&self) -> NonadditivitySettings {
        NonadditivitySettings {
            config: self.config.clone(),
            target: self.target.clone(),
            sweep: self.sweep_x.as_ref().map(|name| Sweep {
                intruder: name.clone(),
                from: self.from.unwrap_or_default(),
                to: self.to.unwrap_or_default(),
                points: self.points,
            }),
            model: self.flags.overrides(),
            out: self.output.out.as_ref().map(|dir| dir.join(CSV_FILE)),
        }
    }
}

fn print_report(report: &Nonadditivity) {
    let row = |label: &str, f: [f64; 2]| {
        println!(
            "{label:>22} {:>+14.7} {:>+14.7} {:>14.7}",
            f[0],
            f[1],
            f[0].hypot(f[1])
        )
    };
    println!(
        "{:>22} {:>14} {:>14} {:>14}",
        "force on target", "f_x", "f_y", "|f|"
    );
    row(&format!("full ({})", report.target), report.full);
    for pair in &report.pairs {
        row(
            &format!("pair {}-{}", report.target, pair.partner),
            pair.force,
        );
    }
    row("sum of pairs", report.pair_sum);
    println!(
        "nonadditivity e = |sum of pairs - full| / |pair {}-{}| = {:.6}",
        report.target, report.pairs[0].partner, report.deviation
    );
}

fn print_result(result: &NonadditivityResult) {
    match result {
        NonadditivityResult::Comparison(report) => print_report(report),
        NonadditivityResult::Sweep { column, rows } => {
            println!(
                "{column:>10} {:>14} {:>14} {:>14} {:>14} {:>10}",
                "full_x", "full_y", "pair_sum_x", "pair_sum_y", "e"
            );
            for r in rows {
                println!(
                    "{:>10.4} {:>+14.7} {:>+14.7} {:>+14.7} {:>+14.7} {:>10.6}",
                    r.x, r.full[0], r.full[1], r.pair_sum[0], r.pair_sum[1], r.deviation
                );
            }
        }
    }
}

/// Run `grancasimir nonadditivity`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let settings = args.settings();
    check_sweep(&settings)?;
    let prepared = prepare(&settings)?;
    check_sweep_positions(&settings, &prepared)?;
    args.output.prepare(&[CSV_FILE.to_string()])?;
    crate::cli::print_warnings(&prepared.resolved.warnings);
    let result = compute(&settings, &prepared)?;
    match args.format {
        OutputFormat::Text => {
            for line in &prepared.resolved.header_lines(&settings.config)[1..] {
                println!("{line}");
            }
            print_result(&result);
        }
        OutputFormat::Csv => write(None, &prepared, &result)?,
        OutputFormat::Json => {
            let json = serde_json::json!({
                "conventions": crate::study::model::CONVENTIONS,
                "units": "lengths in r, forces in T_0/r",
                "result": result,
            });
            println!("{}", serde_json::to_string_pretty(&json)?);
        }
    }
    if let Some(out) = &settings.out {
        write(Some(out), &prepared, &result)?;
        if args.format == OutputFormat::Text {
            println!("wrote {}", out.display());
        } else {
            eprintln!("wrote {}", out.display());
        }
    }
    Ok(())
}
