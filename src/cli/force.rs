//! The `force` command: the fluctuation-induced force on every intruder of a configuration file
//! (docs/theory.md sections 6.3 and 6.5; [`crate::study::force`]).

use crate::cli::flags::ModelFlags;
use crate::study::force::{compute, pair_line, write};
use std::path::PathBuf;

/// Arguments of `grancasimir force`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Configuration file (TOML: phi, alpha, box_side, `[[intruder]]` tables with x, y, radius; see data/configs/).
    pub config: PathBuf,
    /// State-point and model flags.
    #[command(flatten)]
    pub flags: ModelFlags,
    /// Write the forces as CSV to this file (columns intruder,x,y,radius,f_x,f_y,f_abs,angle_deg).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Run `grancasimir force`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let resolved = args.flags.overrides().resolve(&args.config)?;
    crate::cli::print_warnings(&resolved.warnings);
    let report = compute(&resolved)?;
    for line in &resolved.header_lines(&args.config)[1..] {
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
    if let Some(out) = &args.out {
        write(out, &args.config, &resolved, &report)?;
        println!("wrote {}", out.display());
    }
    Ok(())
}
