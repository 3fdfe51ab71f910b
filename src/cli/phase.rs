//! The `phase` command: a phase-diagram slice of the sign of the pair force `F_AB` (SSW12 Fig. 4a-d) in one plane
//! of `(phi, D_AB, alpha)` ([`crate::study::phase`]), and a printed summary of its interfaces.

use crate::cli::flags::{check_plot_paths, ModelSwitchFlags, OutputFolderFlags, TerminalProgress};
use crate::study::parse::{parse_fixed, parse_grid, parse_range, Fixed, GridSize};
use crate::study::phase::{self as study, PhaseOutput, PhaseSettings};
use crate::theory::maps::phase::{InterfacePoint, Plane};
use std::path::PathBuf;

/// Colour scale of the heatmap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ColourScale {
    /// Linear, the colour limit at the 98th percentile of |F| (a few extreme cells saturate).
    Percentile,
    /// Symmetric logarithm: colour by sign(F) log10(1 + |F| / F_s), F_s = 1e-3 T_0/r, so small and large |F| both
    /// show.
    Symlog,
}

impl From<ColourScale> for study::ColourScale {
    fn from(scale: ColourScale) -> Self {
        match scale {
            ColourScale::Percentile => study::ColourScale::Percentile,
            ColourScale::Symlog => study::ColourScale::Symlog,
        }
    }
}

/// Quadrature of the pressure tables in a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Quadrature {
    /// The pressure tables' full quadrature (about 1e-6 relative; the one `force` uses).
    Standard,
    /// Coarser nodes for sweeps (the default; its accuracy against `standard` is in docs/commands.md,
    /// `phase`).
    Sweep,
}

impl From<Quadrature> for study::Quadrature {
    fn from(quadrature: Quadrature) -> Self {
        match quadrature {
            Quadrature::Standard => study::Quadrature::Standard,
            Quadrature::Sweep => study::Quadrature::Sweep,
        }
    }
}

/// The name the CSV files of a slice start with in the output folder.
const CSV_STEM: &str = "phase";

/// Arguments of `grancasimir phase`.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true)]
#[command(group(clap::ArgGroup::new(crate::cli::flags::WRITTEN).args(["out", "plot"]).multiple(true)))]
pub struct Args {
    /// The plane: x-y parameters, the third fixed.
    #[arg(long, value_enum, default_value = "phi-alpha")]
    pub plane: Plane,
    /// The fixed parameter, NAME=VALUE (default per plane: d=30 for phi-alpha, alpha=0.8 for phi-d, phi=0.54 for
    /// d-alpha).
    #[arg(long, value_parser = parse_fixed)]
    pub fixed: Option<Fixed>,
    /// Grid NXxNY [default 60x60]; --nx/--ny override one direction.
    #[arg(long, value_parser = parse_grid)]
    pub grid: Option<GridSize>,
    /// Nodes along x.
    #[arg(long)]
    pub nx: Option<usize>,
    /// Nodes along y.
    #[arg(long)]
    pub ny: Option<usize>,
    /// Range of phi, a,b [default 0.10,0.68].
    #[arg(long, value_parser = parse_range, allow_hyphen_values = true)]
    pub phi_range: Option<(f64, f64)>,
    /// Range of D_AB (r), a,b [default 25,100].
    #[arg(long, value_parser = parse_range, allow_hyphen_values = true)]
    pub d_range: Option<(f64, f64)>,
    /// Range of alpha, a,b [default 0.55,0.98].
    #[arg(long, value_parser = parse_range, allow_hyphen_values = true)]
    pub alpha_range: Option<(f64, f64)>,
    /// Extra grid rows (values of the y parameter) inserted exactly into the uniform grid, so that the interface is
    /// located at them [default: alpha = 0.6,0.7,0.8,0.9,0.95 for phi-alpha; d = 30,40,50,70,90 for phi-d (the
    /// docs/theory.md 7.5 tables); none for d-alpha].
    #[arg(long, value_delimiter = ',')]
    pub rows: Option<Vec<f64>>,
    /// Values of the fixed parameter for the dashed interfaces [default: d = 40,60 for phi-alpha; alpha = 0.6,0.7
    /// for phi-d; phi = 0.5,0.6 for d-alpha]. `--others` without values: none.
    #[arg(long, value_delimiter = ',', num_args = 0..)]
    pub others: Option<Vec<f64>>,
    /// Also compute the interface surface (phi_c, d, alpha): the interfaces of the phi-d plane for alpha in
    /// 0.6..0.95 (written to DIR/phase-surface.csv with --out).
    #[arg(long)]
    pub surface: bool,
    /// Box side L (r).
    #[arg(long, default_value_t = 200.0)]
    pub box_side: f64,
    /// Intruder radius R (r).
    #[arg(long, default_value_t = 10.0)]
    pub radius: f64,
    /// Root tolerance of the interface (in x units).
    #[arg(long, default_value_t = 1e-6)]
    pub tolerance: f64,
    /// Quadrature of the pressure tables: sweep (default; coarser, documented accuracy) or standard.
    #[arg(long, value_enum, default_value = "sweep")]
    pub quadrature: Quadrature,
    /// Colour scale of the figure.
    #[arg(long, value_enum, default_value = "percentile")]
    pub colour_scale: ColourScale,
    /// Model switches.
    #[command(flatten)]
    pub model: ModelSwitchFlags,
    /// The output folder: DIR/phase-grid.csv, DIR/phase-interface.csv (and DIR/phase-surface.csv with
    /// --surface).
    #[command(flatten)]
    pub output: OutputFolderFlags,
    /// Heatmap figure files (.png, .svg or .pdf; comma-separated to draw several, e.g. `f.png,f.svg`).
    #[arg(long, value_delimiter = ',')]
    pub plot: Vec<PathBuf>,
}

impl Args {
    /// The settings of the study.
    pub fn settings(&self) -> PhaseSettings {
        PhaseSettings {
            plane: self.plane,
            fixed: self.fixed,
            grid: self.grid,
            nx: self.nx,
            ny: self.ny,
            phi_range: self.phi_range,
            d_range: self.d_range,
            alpha_range: self.alpha_range,
            rows: self.rows.clone(),
            others: self.others.clone(),
            surface: self.surface,
            box_side: self.box_side,
            radius: self.radius,
            tolerance: self.tolerance,
            quadrature: self.quadrature.into(),
            colour_scale: self.colour_scale.into(),
            model: self.model.switches(),
            out: self.output.out.as_ref().map(|dir| dir.join(CSV_STEM)),
            plot: self.plot.clone(),
        }
    }
}

/// Run `grancasimir phase`: compute and write, then print a summary (the interface at the grid rows given by
/// `--rows`).
pub fn run(args: Args) -> anyhow::Result<()> {
    let settings = args.settings();
    check_plot_paths(&settings.plot, &args.output)?;
    if let Some(w) = settings.fluid_branch_warning() {
        crate::cli::print_warnings(&[w]);
    }
    args.output.prepare(&crate::study::suffixed_names(
        CSV_STEM,
        &study::CSV_SUFFIXES,
    ))?;
    let output = study::execute_with(&settings, &TerminalProgress::new())?;
    let (px, py, pf) = settings.plane.parameters();
    let slice = &output.slice;
    let (x0, x1) = (slice.xs[0], slice.xs[slice.xs.len() - 1]);
    println!(
        "phase slice {}: {} x {} nodes, {} in [{x0}, {x1}], {} in [{}, {}], {} = {}",
        settings.plane.name(),
        slice.xs.len(),
        slice.ys.len(),
        px.key(),
        py.key(),
        slice.ys[0],
        slice.ys[slice.ys.len() - 1],
        pf.key(),
        slice.fixed
    );
    println!(
        "model: {}; F_AB in T_0/r, > 0 repulsion",
        settings.model.options().describe()
    );
    let attractive = slice.forces.iter().flatten().filter(|f| **f < 0.0).count();
    println!(
        "attractive nodes: {attractive} of {}",
        slice.xs.len() * slice.ys.len()
    );
    print_interface(&settings, &output, slice.fixed, &slice.interface);
    for (value, points) in &output.other_interfaces {
        print_interface(&settings, &output, *value, points);
    }
    if !output.surface.is_empty() {
        println!("interface surface: {} alpha values", output.surface.len());
    }
    for f in &output.files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

/// Print the interface at fixed value `value`: its roots in each listed row, or a sample when no rows are listed.
fn print_interface(
    settings: &PhaseSettings,
    output: &PhaseOutput,
    value: f64,
    points: &[InterfacePoint],
) {
    let (px, py, pf) = settings.plane.parameters();
    let xs = &output.slice.xs;
    let rows = settings.listed_rows();
    println!("interface F_AB = 0 ({} = {value}):", pf.key());
    if rows.is_empty() {
        // No listed rows: a sample of up to eight interface points.
        let step = points.len().div_ceil(8).max(1);
        for p in points.iter().step_by(step) {
            println!("  {} = {:.4}: {}_c = {:.4}", py.key(), p.y, px.key(), p.x);
        }
        if points.is_empty() {
            println!("  none in the slice");
        }
    }
    for &r in &rows {
        let roots: Vec<String> = points
            .iter()
            .filter(|p| (p.y - r).abs() <= 1e-9 * r.abs().max(1.0))
            .map(|p| format!("{:.4}", p.x))
            .collect();
        let text = if roots.is_empty() {
            format!("none in [{}, {}]", xs[0], xs[xs.len() - 1])
        } else {
            roots.join(", ")
        };
        println!("  {} = {r}: {}_c = {text}", py.key(), px.key());
    }
}
