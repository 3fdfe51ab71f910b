//! The `structure` command: structure factors and the pressure integrand of the driven fluid (docs/theory.md
//! sections 4-5) on a list or log grid of wavenumbers, as CSV, optionally with a figure
//! ([`crate::study::structure`]).

use crate::cli::flags::{check_plot_paths, FluidFlags, OutputFolderFlags};
use crate::study::structure::{compute, draw, write, StructureSettings, CSV_FILE};
use std::path::PathBuf;

/// Arguments of `grancasimir structure`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
#[command(group(clap::ArgGroup::new(crate::cli::flags::WRITTEN).args(["out", "plot"]).multiple(true)))]
pub struct Args {
    /// Packing fraction(s) phi, comma-separated (e.g. 0.24,0.66): one table (and one figure panel) each.
    #[arg(long, value_delimiter = ',')]
    pub phi: Vec<f64>,
    /// Wavenumbers k (1/r), comma-separated, instead of the log grid (not with --k-min, --k-max, --points).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, conflicts_with_all = ["k_min", "k_max", "points"])]
    pub k: Vec<f64>,
    /// Smallest k of the log grid (1/r) [default 1e-3].
    #[arg(long)]
    pub k_min: Option<f64>,
    /// Largest k of the log grid (1/r) [default 10].
    #[arg(long)]
    pub k_max: Option<f64>,
    /// Number of log-grid points [default 200].
    #[arg(long)]
    pub points: Option<usize>,
    /// The output folder: DIR/structure.csv (every phi in one long-format table with a `phi` column) instead of
    /// standard output.
    #[command(flatten)]
    pub output: OutputFolderFlags,
    /// Render the normalised curves (one panel per phi) to these files (.png, .svg or .pdf; comma-separated to
    /// draw several, e.g. `s.png,s.svg`).
    #[arg(long, value_delimiter = ',')]
    pub plot: Vec<PathBuf>,
    /// Shared state-point and model flags.
    #[command(flatten)]
    pub fluid: FluidFlags,
}

impl Args {
    /// The settings of the study.
    pub fn settings(&self) -> StructureSettings {
        StructureSettings {
            phi: self.phi.clone(),
            k: self.k.clone(),
            k_min: self.k_min,
            k_max: self.k_max,
            points: self.points,
            out: self.output.out.as_ref().map(|dir| dir.join(CSV_FILE)),
            plot: self.plot.clone(),
            fluid: self.fluid.settings(),
        }
    }
}

/// Run `grancasimir structure`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let settings = args.settings();
    check_plot_paths(&settings.plot, &args.output)?;
    args.output.prepare(&[CSV_FILE.to_string()])?;
    let output = compute(&settings)?;
    for table in &output.tables {
        crate::cli::print_warnings(&table.warnings());
    }
    write(settings.out.as_deref(), &output)?;
    if let Some(path) = &settings.out {
        eprintln!("wrote {}", path.display());
    }
    for path in &settings.plot {
        draw(path, &output)?;
    }
    Ok(())
}
