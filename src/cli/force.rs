//! The `force` command: the fluctuation-induced force on every intruder of a configuration file
//! (docs/theory.md sections 6.3 and 6.5).

use crate::io::config::{ConfigFile, StateOverrides};
use crate::theory::casimir::{pair_force, IntruderForce, PressureTable};
use crate::theory::{
    DrivenFluid, GeometryRule, KDependence, MeanFreePath, ModelOptions, Normalisation,
};
use crate::{Configuration, Error, StatePoint};
use anyhow::Context;
use std::path::{Path, PathBuf};

/// The sentence stating both sign conventions, printed and written into every CSV header.
pub const CONVENTIONS: &str = "f_x, f_y: Cartesian force ON each intruder along +x/+y (T_0/r); \
     F_AB = -(f_A . e_AB), e_AB the unit vector from A to B, is SSW12's pair force: F_AB > 0 repulsion, F_AB < 0 \
     attraction";

/// Model switches shared by every force-based command (`force`, `nonadditivity`, `phase`, `field`); each flag
/// overrides the configuration file's `[model]` (or the defaults).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ModelSwitchFlags {
    /// k dependence of the integrand: full g_ex(k) (default) or the leading G2/k^2 (docs/theory.md 9.4).
    #[arg(long, value_enum)]
    pub model: Option<KDependence>,
    /// Normalisation of Eq. (2): physical (default, 1/pi^2) or literal (as printed; docs/theory.md 9.1).
    #[arg(long, value_enum)]
    pub normalisation: Option<Normalisation>,
    /// Keep the local-equilibrium plateau g_eq in g (docs/theory.md 9.2; default: subtract it).
    #[arg(long)]
    pub no_subtract_equilibrium: bool,
    /// Include the kick noise in the temperature equation (docs/theory.md 9.3; default off).
    #[arg(long)]
    pub kick_t_noise: bool,
    /// Mean free path in the cutoff r* = max(2r, l): mean-speed (default) or thermal-speed.
    #[arg(long, value_enum)]
    pub mean_free_path: Option<MeanFreePath>,
    /// Geometry rule of the force: normal (default; pressure along each surface normal), frames (SSW12's chords
    /// averaged over every orientation) or axis (SSW12's chords along x and y only; docs/theory.md 6.5).
    #[arg(long, value_enum)]
    pub geometry: Option<GeometryRule>,
}

impl ModelSwitchFlags {
    /// `options` with the given flags applied.
    pub fn apply(&self, mut options: ModelOptions) -> ModelOptions {
        if let Some(model) = self.model {
            options.k_dependence = model;
        }
        if let Some(normalisation) = self.normalisation {
            options.normalisation = normalisation;
        }
        if self.no_subtract_equilibrium {
            options.subtract_equilibrium = false;
        }
        if self.kick_t_noise {
            options.kick_temperature_noise = true;
        }
        if let Some(mean_free_path) = self.mean_free_path {
            options.mean_free_path = mean_free_path;
        }
        if let Some(geometry) = self.geometry {
            options.geometry = geometry;
        }
        options
    }

    /// The defaults with the given flags applied.
    pub fn options(&self) -> ModelOptions {
        self.apply(ModelOptions::default())
    }
}

/// State-point and model flags shared by `force` and `nonadditivity`; each overrides the configuration file.
#[derive(Debug, Clone, clap::Args)]
pub struct ModelFlags {
    /// Packing fraction phi of the small disks (overrides the file's `phi`).
    #[arg(long)]
    pub phi: Option<f64>,
    /// Restitution coefficient alpha (overrides the file's `alpha`).
    #[arg(long)]
    pub alpha: Option<f64>,
    /// Mean-field temperature T_0 (default 1; forces are proportional to it).
    #[arg(long)]
    pub temperature: Option<f64>,
    /// Model switches.
    #[command(flatten)]
    pub switches: ModelSwitchFlags,
}

/// Everything a force computation needs, resolved from a file and flags.
#[derive(Debug)]
pub struct Resolved {
    /// The state point.
    pub point: StatePoint,
    /// The model switches.
    pub options: ModelOptions,
    /// The geometry.
    pub configuration: Configuration,
    /// The tabulated pressure.
    pub table: PressureTable,
    /// Warnings (state point and geometry).
    pub warnings: Vec<String>,
    /// `r*` (length).
    pub cutoff_length: f64,
}

impl ModelFlags {
    /// Load `path`, apply the flags, validate, and tabulate `p_f`.
    ///
    /// # Errors
    /// A missing or malformed file, missing keys, an invalid geometry or state point.
    pub fn resolve(&self, path: &Path) -> anyhow::Result<Resolved> {
        let file = ConfigFile::load(path)?;
        let point = file.state_point(
            StateOverrides {
                phi: self.phi,
                alpha: self.alpha,
                temperature: self.temperature,
                ..Default::default()
            },
            (None, None),
        )?;
        let options = self.switches.apply(file.model);
        let configuration = configuration_of(&file, path, point.disk_radius())?;
        Ok(Resolved::new(point, options, configuration)?)
    }
}

/// The geometry of the configuration file `file` read from `path`, as the force-based commands require it: a box
/// and at least one intruder, validated for small disks of radius `small_disk_radius`.
///
/// # Errors
/// No `box_side` and no intruders, no intruders, or an invalid geometry (the message names the file).
pub fn configuration_of(
    file: &ConfigFile,
    path: &Path,
    small_disk_radius: f64,
) -> anyhow::Result<Configuration> {
    let configuration = file
        .configuration(small_disk_radius)?
        .ok_or_else(|| {
            Error::invalid(
                "box_side",
                "the configuration file has no `box_side` and no `[[intruder]]` tables",
            )
        })
        .with_context(|| format!("configuration file {}", path.display()))?;
    if configuration.intruders().is_empty() {
        return Err(Error::invalid(
            "intruder",
            "the configuration has no `[[intruder]]` tables (each needs x, y and radius)",
        ))
        .with_context(|| format!("configuration file {}", path.display()));
    }
    Ok(configuration)
}

impl Resolved {
    /// Build the driven fluid of `point` and `options` and tabulate `p_f` for the box of `configuration`: what
    /// [`ModelFlags::resolve`] does once the file and flags are read (the entry point for a configuration held in
    /// memory, as in the Python bindings).
    ///
    /// # Errors
    /// An unstable state point, or a cutoff `r*` that does not fit the box.
    pub fn new(
        point: StatePoint,
        options: ModelOptions,
        configuration: Configuration,
    ) -> crate::Result<Self> {
        let fluid = DrivenFluid::new(&point, &options)?;
        let table = PressureTable::new(&fluid, configuration.box_side())?;
        let mut warnings = point.warnings();
        warnings.extend(configuration.warnings().iter().cloned());
        Ok(Resolved {
            point,
            options,
            cutoff_length: fluid.cutoff_length(),
            configuration,
            table,
            warnings,
        })
    }

    /// `#` header lines: state point, model, box, cutoff, conventions, warnings.
    pub fn header_lines(&self, source: &Path) -> Vec<String> {
        let mut lines = vec![
            format!("configuration: {}", source.display()),
            format!(
                "state point: phi = {}, alpha = {}, T_0 = {}, small-disk radius r = {}",
                self.point.packing_fraction(),
                self.point.restitution(),
                self.point.mean_field_temperature(),
                self.point.disk_radius()
            ),
            format!("model: {}", self.options.describe()),
            format!(
                "box side L = {} r, cutoff r* = {} r; units: lengths in r, forces in T_0/r",
                self.configuration.box_side(),
                self.cutoff_length
            ),
            format!("conventions: {CONVENTIONS}"),
        ];
        lines.extend(self.warnings.iter().map(|w| format!("warning: {w}")));
        lines
    }
}

/// Write `#` header lines (after the provenance lines), a CSV header and string rows to `out`.
///
/// # Errors
/// The file cannot be written.
pub fn write_csv(
    out: &Path,
    header_lines: &[String],
    columns: &[&str],
    rows: &[Vec<String>],
) -> crate::Result<()> {
    crate::io::csv_out::write_text_table(Some(out), header_lines, columns, rows)
}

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

/// The CSV columns of `force --out`.
pub const FORCE_COLUMNS: [&str; 8] = [
    "intruder",
    "x",
    "y",
    "radius",
    "f_x",
    "f_y",
    "f_abs",
    "angle_deg",
];

fn describe_pair(value: f64) -> &'static str {
    if value > 0.0 {
        "repulsion"
    } else if value < 0.0 {
        "attraction"
    } else {
        "zero"
    }
}

/// Run `grancasimir force`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let resolved = args.flags.resolve(&args.config)?;
    crate::cli::print_warnings(&resolved.warnings);
    let forces: Vec<IntruderForce> = resolved.table.forces(&resolved.configuration)?;
    let mut header = resolved.header_lines(&args.config);
    for line in &header[1..] {
        println!("{line}");
    }
    println!(
        "{:>8} {:>10} {:>10} {:>8} {:>14} {:>14} {:>14} {:>10}",
        "intruder", "x", "y", "radius", "f_x", "f_y", "|f|", "angle_deg"
    );
    for f in &forces {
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
    if forces.len() == 2 {
        let pair = pair_force(&resolved.table, &resolved.configuration)?;
        let line = format!(
            "pair force F_AB = {pair:+.7} T_0/r ({}; F_AB > 0 is repulsion)",
            describe_pair(pair)
        );
        println!("{line}");
        header.push(line);
    }
    if let Some(out) = &args.out {
        let rows: Vec<Vec<String>> = forces
            .iter()
            .map(|f| {
                vec![
                    f.name.clone(),
                    f.center[0].to_string(),
                    f.center[1].to_string(),
                    f.radius.to_string(),
                    f.force[0].to_string(),
                    f.force[1].to_string(),
                    f.magnitude().to_string(),
                    f.angle_degrees().to_string(),
                ]
            })
            .collect();
        write_csv(out, &header, &FORCE_COLUMNS, &rows)?;
        println!("wrote {}", out.display());
    }
    Ok(())
}
