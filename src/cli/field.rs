//! The `field` command: the force on a test intruder at each point of a grid around a fixed configuration
//! (SSW12 Fig. 5; docs/theory.md sections 6.5 and 9.8; [`crate::study::field`]), with the equilibria and the
//! point table printed.

use crate::cli::flags::{check_plot_paths, ModelFlags, OutputFolderFlags, TerminalProgress};
use crate::math::fixed_points::EquilibriumKind;
use crate::study::field::{self as study, FieldOutput, FieldSettings, DEFAULT_CONFIG};
use crate::study::parse::{parse_grid, parse_point, parse_window, GridSize};
use crate::theory::maps::field::NEAR_ZERO_OF_MEDIAN;
use std::path::PathBuf;

/// Where trajectories start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TrajectoryStarts {
    /// A regular `--seeds` x `--seeds` grid over the window, outside the excluded zones (plus any `--start`
    /// points).
    Grid,
    /// A ring of `--ring-count` points of radius `--ring-radius` around the centroid of the fixed intruders
    /// (plus any `--start` points).
    Ring,
    /// Only the `--start` points (none if not given).
    None,
}

impl From<TrajectoryStarts> for study::TrajectoryStarts {
    fn from(starts: TrajectoryStarts) -> Self {
        match starts {
            TrajectoryStarts::Grid => study::TrajectoryStarts::Grid,
            TrajectoryStarts::Ring => study::TrajectoryStarts::Ring,
            TrajectoryStarts::None => study::TrajectoryStarts::None,
        }
    }
}

/// The name the CSV files of a field start with in the output folder.
const CSV_STEM: &str = "field";

/// Arguments of `grancasimir field`.
#[derive(Debug, Clone, clap::Args)]
#[command(allow_negative_numbers = true)]
#[command(group(clap::ArgGroup::new(crate::cli::flags::WRITTEN).args(["out", "plot"]).multiple(true)))]
pub struct Args {
    /// Configuration file of the fixed intruders (TOML; see data/configs/).
    #[arg(default_value = DEFAULT_CONFIG)]
    pub config: PathBuf,
    /// State-point and model flags (override the file).
    #[command(flatten)]
    pub flags: ModelFlags,
    /// Radius of the test intruder (r).
    #[arg(long, default_value_t = 10.0, allow_hyphen_values = true)]
    pub test_radius: f64,
    /// Exclusion: points closer (centre to centre) than this factor times (R_fixed + R_test) to a fixed intruder
    /// are excluded (1.5 gives 3R for equal radii: the short-range zone the theory does not describe).
    #[arg(long, default_value_t = 1.5, allow_hyphen_values = true)]
    pub exclusion_factor: f64,
    /// Grid NXxNY [default 100x100].
    #[arg(long, value_parser = parse_grid)]
    pub grid: Option<GridSize>,
    /// Window x0,x1,y0,y1 (r) [default: the bounding box of the fixed centres widened by 4 R_max on each side].
    #[arg(long, value_parser = parse_window)]
    pub range: Option<[f64; 4]>,
    /// Trajectory start points.
    #[arg(long, value_enum, default_value = "grid")]
    pub trajectories: TrajectoryStarts,
    /// Seeds per side of the `grid` trajectory starts (1 to 100).
    #[arg(long, default_value_t = 9)]
    pub seeds: usize,
    /// Ring radius (r) [default: 0.9 of the half-width of the window].
    #[arg(long)]
    pub ring_radius: Option<f64>,
    /// Number of ring points (1 to 10000).
    #[arg(long, default_value_t = 48)]
    pub ring_count: usize,
    /// Extra start points, x,y;x,y;...
    #[arg(long, value_parser = parse_point, value_delimiter = ';', allow_hyphen_values = true)]
    pub start: Option<Vec<[f64; 2]>>,
    /// Table points, x,y;x,y;... named A, B, C, ..., each outside the excluded zones [default: four generic
    /// points around the configuration, off its symmetry lines, less any in an excluded zone (docs/commands.md,
    /// `field`)].
    #[arg(long, value_parser = parse_point, value_delimiter = ';', allow_hyphen_values = true)]
    pub points: Option<Vec<[f64; 2]>>,
    /// Relative and absolute (in r) per-step tolerance of the Dormand-Prince trajectories.
    #[arg(long, default_value_t = 1e-6)]
    pub ode_tolerance: f64,
    /// The output folder: DIR/field-grid.csv, DIR/field-equilibria.csv, DIR/field-points.csv,
    /// DIR/field-trajectories.csv.
    #[command(flatten)]
    pub output: OutputFolderFlags,
    /// Figure files (.png, .svg or .pdf; comma-separated to draw several, e.g. `f.png,f.svg`).
    #[arg(long, value_delimiter = ',')]
    pub plot: Vec<PathBuf>,
}

impl Args {
    /// The settings of the study.
    pub fn settings(&self) -> FieldSettings {
        FieldSettings {
            config: self.config.clone(),
            model: self.flags.overrides(),
            test_radius: self.test_radius,
            exclusion_factor: self.exclusion_factor,
            grid: self.grid,
            range: self.range,
            trajectories: self.trajectories.into(),
            seeds: self.seeds,
            ring_radius: self.ring_radius,
            ring_count: self.ring_count,
            start: self.start.clone(),
            points: self.points.clone(),
            ode_tolerance: self.ode_tolerance,
            out: self.output.out.as_ref().map(|dir| dir.join(CSV_STEM)),
            plot: self.plot.clone(),
        }
    }
}

/// At most this many equilibria are printed.
const MAX_PRINTED: usize = 12;

/// Run `grancasimir field`: compute and write, then print the equilibria and the point table.
pub fn run(args: Args) -> anyhow::Result<()> {
    let settings = args.settings();
    check_plot_paths(&settings.plot, &args.output)?;
    let resolved = settings.model.resolve(&settings.config)?;
    // Every check before the output folder is made (execute_with checks again, for its other callers).
    study::check(&settings, &resolved)?;
    // The state point's and the fixed configuration's warnings (phi past the fluid branch, intruders closer
    // than 3R), as `force` prints them.
    crate::cli::print_warnings(&resolved.warnings);
    args.output.prepare(&crate::study::suffixed_names(
        CSV_STEM,
        &study::CSV_SUFFIXES,
    ))?;
    let output = study::execute_with(&settings, &resolved, &TerminalProgress::new())?;
    crate::cli::print_warnings(&output.warnings);
    print_summary(&output);
    println!("points (|F| in T_0/r, angle from +x in degrees):");
    for p in &output.table {
        println!(
            "  {} ({:.2}, {:.2}): |F| = {:.5}, angle = {:.1}",
            p.name, p.x, p.y, p.f_abs, p.angle_deg
        );
    }
    for f in &output.files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

/// Print the fractions of the field and its equilibria.
fn print_summary(output: &FieldOutput) {
    let map = &output.map;
    let total = map.forces.iter().flatten().filter(|f| f.is_some()).count();
    println!(
        "field: {} x {} nodes ({} not excluded); attractive fraction {:.4} (component towards the nearest fixed intruder > 0), force-free fraction {:.4}",
        map.grid.xs.len(),
        map.grid.ys.len(),
        total,
        map.attractive_fraction,
        map.force_free_fraction
    );
    println!(
        "near-zero fraction {:.4} (|F| below {NEAR_ZERO_OF_MEDIAN:e} of the median |F|); directions of F (counts \
         per 30 degrees from -180): {:?}",
        map.near_zero_fraction(),
        map.angle_histogram()
    );
    let count = |k: EquilibriumKind| map.equilibria.iter().filter(|e| e.kind == k).count();
    println!(
        "equilibria: {} (stable {}, unstable {}, saddle {}, degenerate {}; degenerate = one zero eigenvalue, \
         i.e. a segment of equilibria, its other eigenvalue giving the transverse stability)",
        map.equilibria.len(),
        count(EquilibriumKind::Stable),
        count(EquilibriumKind::Unstable),
        count(EquilibriumKind::Saddle),
        count(EquilibriumKind::Degenerate)
    );
    for e in map.equilibria.iter().take(MAX_PRINTED) {
        println!(
            "  ({:.3}, {:.3}) {} eigenvalues {:.3e}{:+.3e}i, {:.3e}{:+.3e}i",
            e.position[0],
            e.position[1],
            e.kind,
            e.eigenvalues[0].0,
            e.eigenvalues[0].1,
            e.eigenvalues[1].0,
            e.eigenvalues[1].1
        );
    }
    if map.equilibria.len() > MAX_PRINTED {
        println!("  ... (all in PREFIX-equilibria.csv)");
    }
}
