//! The `nonadditivity` command: the force on a target intruder against the vector sum of its pair forces, each
//! pair computed alone in the same box (SSW12 Fig. 3; docs/theory.md section 6.5), optionally swept over the x
//! position of another intruder.

use crate::cli::force::{write_csv, ModelFlags};
use crate::geometry::chords::Axis;
use crate::theory::casimir::{nonadditivity, sweep_position, Nonadditivity};
use anyhow::Context;
use std::path::PathBuf;

/// Arguments of `grancasimir nonadditivity`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Configuration file (TOML; see data/configs/triple-x.toml).
    pub config: PathBuf,
    /// Name of the target intruder whose force is analysed.
    #[arg(long)]
    pub target: String,
    /// Sweep the x position of this intruder (SSW12 Fig. 3c sweeps C).
    #[arg(long, requires_all = ["from", "to"])]
    pub sweep_x: Option<String>,
    /// First x of the sweep (length, r).
    #[arg(long)]
    pub from: Option<f64>,
    /// Last x of the sweep (length, r).
    #[arg(long)]
    pub to: Option<f64>,
    /// Number of sweep points (at least 2).
    #[arg(long, default_value_t = 21)]
    pub points: usize,
    /// State-point and model flags.
    #[command(flatten)]
    pub flags: ModelFlags,
    /// Write the comparison (or the sweep) as CSV to this file.
    #[arg(long)]
    pub out: Option<PathBuf>,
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

/// Run `grancasimir nonadditivity`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let resolved = args.flags.resolve(&args.config)?;
    crate::cli::print_warnings(&resolved.warnings);
    let configuration = &resolved.configuration;
    let target = intruder_index(configuration, "--target", &args.target)?;
    let mut header = resolved.header_lines(&args.config);
    for line in &header[1..] {
        println!("{line}");
    }
    header.push(format!(
        "target: {}; e = |sum of pair forces - full force| / |first pair force|, pairs computed alone in the same box",
        args.target
    ));
    match &args.sweep_x {
        None => {
            let report = nonadditivity(&resolved.table, configuration, target)?;
            print_report(&report);
            if let Some(out) = &args.out {
                let mut rows = vec![term_row("full", report.full)];
                for pair in &report.pairs {
                    rows.push(term_row(&format!("pair-{}", pair.partner), pair.force));
                }
                rows.push(term_row("pair-sum", report.pair_sum));
                header.push(format!("nonadditivity e = {}", report.deviation));
                write_csv(out, &header, &["term", "f_x", "f_y", "f_abs"], &rows)?;
                println!("wrote {}", out.display());
            }
        }
        Some(name) => {
            let moved = intruder_index(configuration, "--sweep-x", name)?;
            let (from, to) = (args.from.unwrap_or_default(), args.to.unwrap_or_default());
            if args.points < 2 {
                anyhow::bail!(
                    "--points {} is out of range: expected at least 2",
                    args.points
                );
            }
            let positions: Vec<f64> = (0..args.points)
                .map(|i| from + (to - from) * i as f64 / (args.points - 1) as f64)
                .collect();
            let sweep = sweep_position(
                &resolved.table,
                configuration,
                target,
                moved,
                Axis::X,
                &positions,
                resolved.point.disk_radius(),
            )?;
            let column = format!("x_{name}");
            println!(
                "{column:>10} {:>14} {:>14} {:>14} {:>14} {:>10}",
                "full_x", "full_y", "pair_sum_x", "pair_sum_y", "e"
            );
            let mut rows = Vec::with_capacity(sweep.len());
            for (x, report) in &sweep {
                println!(
                    "{x:>10.4} {:>+14.7} {:>+14.7} {:>+14.7} {:>+14.7} {:>10.6}",
                    report.full[0],
                    report.full[1],
                    report.pair_sum[0],
                    report.pair_sum[1],
                    report.deviation
                );
                rows.push(
                    [
                        *x,
                        report.full[0],
                        report.full[1],
                        report.pair_sum[0],
                        report.pair_sum[1],
                        report.deviation,
                    ]
                    .iter()
                    .map(|v| v.to_string())
                    .collect(),
                );
            }
            if let Some(out) = &args.out {
                write_csv(
                    out,
                    &header,
                    &[&column, "full_x", "full_y", "pair_sum_x", "pair_sum_y", "e"],
                    &rows,
                )?;
                println!("wrote {}", out.display());
            }
        }
    }
    Ok(())
}

fn term_row(term: &str, f: [f64; 2]) -> Vec<String> {
    vec![
        term.to_string(),
        f[0].to_string(),
        f[1].to_string(),
        f[0].hypot(f[1]).to_string(),
    ]
}

/// The index of the intruder named `name`, given as `flag` (`--target`, `--sweep-x`).
///
/// # Errors
/// No intruder of that name (the message lists the names of the configuration).
pub fn intruder_index(
    configuration: &crate::Configuration,
    flag: &str,
    name: &str,
) -> anyhow::Result<usize> {
    configuration.index_of(name).with_context(|| {
        format!(
            "{flag} {name}: no intruder of that name (the configuration has {})",
            names(configuration)
        )
    })
}

fn names(configuration: &crate::Configuration) -> String {
    configuration
        .intruders()
        .iter()
        .map(|i| i.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}
