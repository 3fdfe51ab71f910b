//! Structure factors and the pressure integrand of the driven fluid (docs/theory.md sections 4-5) on a list or
//! log grid of wavenumbers, for one or several packing fractions: one CSV table each (a file, or standard
//! output) and an optional figure with one panel per packing fraction.

use crate::config::ConfigFile;
use crate::error::Error;
use crate::io::csv_out::write_table;
use crate::math::grid::log_grid;
use crate::plot::lines::{render, split_by_sign, LegendPosition, Panel, Scale, Series};
use crate::study::state::FluidSettings;
use crate::theory::hydrodynamics::StructureFactors;
use crate::theory::{DrivenFluid, ModelOptions};
use std::path::{Path, PathBuf};

/// Default log grid when no wavenumbers are given: 1e-3 .. 10 (1/r), 200 points.
pub const DEFAULT_K_MIN: f64 = 1e-3;
/// See [`DEFAULT_K_MIN`].
pub const DEFAULT_K_MAX: f64 = 10.0;
/// See [`DEFAULT_K_MIN`].
pub const DEFAULT_POINTS: usize = 200;
/// Most points of the log grid of wavenumbers.
pub const MAX_POINTS: usize = 1_000_000;

/// The CSV columns (raw reduced units; `s_nn` is not divided by n), the fields of [`StructureRow`] in order.
pub const COLUMNS: [&str; 9] = [
    "phi", "k", "s_nn", "s_nt", "s_tt", "s_par", "s_perp", "g", "g_ex",
];

/// The file [`write()`] writes in an output folder: every packing fraction in one long-format table.
pub const CSV_FILE: &str = "structure.csv";

/// Settings of the structure study.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StructureSettings {
    /// Packing fractions: one table (and one figure panel) each; none: the file's.
    pub phi: Vec<f64>,
    /// Wavenumbers k (1/r); overrides the log grid.
    pub k: Vec<f64>,
    /// Smallest k of the log grid (1/r) [default 1e-3].
    pub k_min: Option<f64>,
    /// Largest k of the log grid (1/r) [default 10].
    pub k_max: Option<f64>,
    /// Number of log-grid points [default 200].
    pub points: Option<usize>,
    /// The CSV file (every phi in one long-format table); none: standard output.
    pub out: Option<PathBuf>,
    /// Figure files of the normalised curves (.png, .svg or .pdf each; one panel per phi).
    pub plot: Vec<PathBuf>,
    /// State-point and model settings.
    pub fluid: FluidSettings,
}

/// One row of a structure table (raw reduced units, see [`COLUMNS`]): the structure factors of the theory at one
/// wavenumber and the pressure integrand built from them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StructureRow {
    /// The structure factors at `factors.k` (1/r): s_nn in 1/r^2 (not divided by n), s_nt in T, s_tt in T^2 r^2,
    /// s_par and s_perp in T.
    pub factors: StructureFactors,
    /// Pressure integrand g = f' s_nt + (1/2) T f'' s_nn (T).
    pub g: f64,
    /// Excess integrand g - g_eq (T).
    pub g_ex: f64,
}

impl StructureRow {
    /// Whether every value of the row is a finite number.
    pub fn is_finite(&self) -> bool {
        let f = &self.factors;
        [f.s_nn, f.s_nt, f.s_tt, f.s_par, f.s_perp, self.g, self.g_ex]
            .iter()
            .all(|v| v.is_finite())
    }

    /// The row of `fluid` at wavenumber `k`.
    pub fn of(fluid: &DrivenFluid, k: f64) -> Self {
        let g = fluid.integrand(k);
        StructureRow {
            factors: fluid.structure_factors(k),
            g,
            g_ex: g - fluid.equilibrium_plateau(),
        }
    }

    /// The values in the order of [`COLUMNS`] after `phi`.
    pub fn values(&self) -> [f64; 8] {
        let s = &self.factors;
        [
            s.k, s.s_nn, s.s_nt, s.s_tt, s.s_par, s.s_perp, self.g, self.g_ex,
        ]
    }
}

/// The table of one state point.
#[derive(Debug)]
pub struct StructureTable {
    /// The fluid.
    pub fluid: DrivenFluid,
    /// One row per wavenumber.
    pub rows: Vec<StructureRow>,
}

impl StructureTable {
    /// The warnings of the state point.
    pub fn warnings(&self) -> Vec<String> {
        self.fluid.state_point().warnings()
    }
}

/// What the structure study computed.
#[derive(Debug)]
pub struct StructureOutput {
    /// The model options.
    pub options: ModelOptions,
    /// The wavenumbers (1/r).
    pub wavenumbers: Vec<f64>,
    /// One table per packing fraction, in the order given.
    pub tables: Vec<StructureTable>,
}

/// The wavenumbers: the `k` list, else a grid from the settings, else the file's `k` list, else the file's grid,
/// else the default grid. Every k (every end of a grid) must be finite and in `[1e-9, 1e6]`.
///
/// # Errors
/// Too many grid points, a bad grid, a k out of range (naming the flag or the file's key).
pub fn wavenumbers(settings: &StructureSettings, config: &ConfigFile) -> crate::Result<Vec<f64>> {
    let flag_grid =
        settings.k_min.is_some() || settings.k_max.is_some() || settings.points.is_some();
    // Where the values come from, so that an error names the flag or the file's key.
    let (ks, name, from_file) = if !settings.k.is_empty() {
        (settings.k.clone(), "--k", false)
    } else if !flag_grid && config.k.is_some() {
        (config.k.clone().unwrap_or_default(), "k", true)
    } else {
        let points = settings.points.or(config.points).unwrap_or(DEFAULT_POINTS);
        if points > MAX_POINTS {
            let name = if settings.points.is_some() {
                "--points"
            } else {
                "points"
            };
            return Err(Error::out_of_range(
                name,
                points as f64,
                format!("points <= {MAX_POINTS}"),
            ));
        }
        // The ends first, each named as the flag or the file's key that gave it (a grid point out of range
        // named neither end and showed a value no one typed); the grid between them is then in range too.
        let source = |flag: Option<f64>,
                      key: Option<f64>,
                      names: [&'static str; 2],
                      default: f64| match (flag, key) {
            (Some(k), _) => (k, names[0], false),
            (None, Some(k)) => (k, names[1], true),
            (None, None) => (default, names[1], false),
        };
        let in_file = |e: Error, from_file: bool| match (&config.source, from_file) {
            (Some(path), true) => crate::config::in_file(e, path),
            _ => e,
        };
        let (k_min, min_name, min_file) = source(
            settings.k_min,
            config.k_min,
            ["--k-min", "k_min"],
            DEFAULT_K_MIN,
        );
        let (k_max, max_name, max_file) = source(
            settings.k_max,
            config.k_max,
            ["--k-max", "k_max"],
            DEFAULT_K_MAX,
        );
        check_wavenumbers(&[k_min], min_name).map_err(|e| in_file(e, min_file))?;
        check_wavenumbers(&[k_max], max_name).map_err(|e| in_file(e, max_file))?;
        let points_name = if settings.points.is_some() {
            "--points"
        } else {
            "points"
        };
        // log_grid's own errors (k_max below k_min, too few points) with the names of the flags or keys.
        return log_grid(k_min, k_max, points).map_err(|e| match e {
            Error::OutOfRange { name, value, range } => {
                let (name, from_file) = match name.as_str() {
                    "k_min" => (min_name, min_file),
                    "k_max" => (max_name, max_file),
                    _ => (
                        points_name,
                        settings.points.is_none() && config.points.is_some(),
                    ),
                };
                in_file(Error::out_of_range(name, value, range), from_file)
            }
            other => other,
        });
    };
    let in_file = |e: Error| match (&config.source, from_file) {
        (Some(path), true) => crate::config::in_file(e, path),
        _ => e,
    };
    check_wavenumbers(&ks, name).map_err(in_file)?;
    Ok(ks)
}

/// The smallest wavenumber taken (1/r). The structure factors of the driven fluid grow as `1/k^2` at small k
/// (those of the elastic fluid tend to constants): at phi = 0.3, alpha = 0.8 they leave the range of a double below
/// about 1e-155, and the elastic ones turn NaN below about 1e-55. The range stops far above, at 1e-9, where they are
/// 1e12 times their values at k = 1e-3 and still finite; a box of the theory's largest side, 1e6 r, has its
/// smallest mode at 6.3e-6.
pub const MIN_WAVENUMBER: f64 = 1e-9;

/// The largest wavenumber taken (1/r).
pub const MAX_WAVENUMBER: f64 = 1e6;

/// Check a list of wavenumbers: at least one, each finite and in `[1e-9, 1e6]` (1/r); errors name the list
/// as `name` (`--k`, or the file's key `k`).
///
/// # Errors
/// [`Error::InvalidParameter`] for an empty list, [`Error::OutOfRange`] naming the first bad `k`.
pub fn check_wavenumbers(ks: &[f64], name: &str) -> crate::Result<()> {
    if ks.is_empty() {
        return Err(Error::invalid(name, "no wavenumbers given"));
    }
    for &k in ks {
        if !(k.is_finite() && (MIN_WAVENUMBER..=MAX_WAVENUMBER).contains(&k)) {
            return Err(Error::out_of_range(
                name,
                k,
                format!("{MIN_WAVENUMBER:e} <= k <= {MAX_WAVENUMBER:e} (in 1/r)"),
            ));
        }
    }
    Ok(())
}

/// Compute the tables of every packing fraction (all state points are checked before any table is written).
///
/// # Errors
/// A bad configuration file, wavenumbers or state point.
pub fn compute(settings: &StructureSettings) -> anyhow::Result<StructureOutput> {
    let config = settings.fluid.load_config()?;
    let options = settings.fluid.model_options(&config);
    let wavenumbers = wavenumbers(settings, &config)?;
    let phis: Vec<Option<f64>> = if settings.phi.is_empty() {
        vec![None]
    } else {
        settings.phi.iter().map(|&p| Some(p)).collect()
    };
    let mut tables = Vec::new();
    for phi in phis {
        let point = settings.fluid.state_point(phi, &config)?;
        let fluid = DrivenFluid::new(&point, &options)?;
        let rows: Vec<StructureRow> = wavenumbers
            .iter()
            .map(|&k| StructureRow::of(&fluid, k))
            .collect();
        // Extreme units (a radius or temperature far from 1) can take a value past double precision: an error
        // naming the units rather than a table with inf or NaN in it.
        if let Some(r) = rows.iter().find(|r| !r.is_finite()) {
            let p = fluid.state_point();
            return Err(crate::Error::invalid(
                "radius / xi / temperature",
                format!(
                    "at k = {} the structure factors leave double precision in these units (radius {}, T_0 = {}, \
                     phi = {}): give lengths and the temperature in units nearer 1 (the results scale: s_nn as \
                     1/r^2, s_nt and g as T, s_tt as T^2 r^2)",
                    crate::error::show_value(r.factors.k),
                    crate::error::show_value(p.disk_radius()),
                    crate::error::show_value(fluid.temperature()),
                    p.packing_fraction()
                ),
            )
            .into());
        }
        tables.push(StructureTable { fluid, rows });
    }
    Ok(StructureOutput {
        options,
        wavenumbers,
        tables,
    })
}

/// Up to this many wavenumbers, the header also lists the normalised values (as `#` lines, so the CSV stays
/// raw), for reading at a glance.
const NORMALISED_ROWS_MAX: usize = 20;

/// `#` lines with the normalised curves S_nn/n, S_nT/T, S_TT n/T^2, S_par/T, S_perp/T, g/T, g_ex/T of `rows`.
fn normalised_lines(fluid: &DrivenFluid, rows: &[StructureRow]) -> Vec<String> {
    let n = fluid.state_point().number_density();
    let t = fluid.temperature();
    let mut lines = vec![
        "normalised: k, s_nn/n, s_nt/T, s_tt n/T^2, s_par/T, s_perp/T, g/T, g_ex/T".to_string(),
    ];
    for r in rows {
        lines.push(format!(
            "normalised: {}, {:.6}, {:.6}, {:.6}, {:.6}, {:.6}, {:.6}, {:.6e}",
            r.factors.k,
            r.factors.s_nn / n,
            r.factors.s_nt / t,
            r.factors.s_tt * n / (t * t),
            r.factors.s_par / t,
            r.factors.s_perp / t,
            r.g / t,
            r.g_ex / t
        ));
    }
    lines
}

/// The `#` header lines of one table.
fn header_lines(table: &StructureTable, options: &ModelOptions) -> Vec<String> {
    let fluid = &table.fluid;
    let point = fluid.state_point();
    let t = fluid.table();
    let mut header = vec![
        format!(
            "structure factors of the driven fluid (docs/theory.md sections 4-5): phi = {}, alpha = {}, r = {}, m = {}",
            point.packing_fraction(),
            point.restitution(),
            point.disk_radius(),
            point.disk_mass()
        ),
        format!(
            "T_0 = {}, xi = {}, n = {}, omega = {}, gamma_0 omega = {}, r* = {}, g_eq = {}, S2 = {}, G2 = {}",
            t.temperature,
            t.driving_strength,
            t.number_density,
            t.collision_frequency,
            t.cooling_rate,
            t.cutoff_length,
            t.equilibrium_plateau,
            t.density_amplitude,
            t.integrand_amplitude
        ),
        format!("model: {}", options.describe()),
        "units: k in 1/r; s_nn in 1/r^2 (raw, not divided by n); s_nt in T; s_tt in T^2 r^2; s_par, s_perp, g, g_ex in T"
            .to_string(),
        "g = f' s_nt + (1/2) T f'' s_nn; g_ex = g - g_eq".to_string(),
    ];
    header.extend(table.warnings().iter().map(|w| format!("warning: {w}")));
    if table.rows.len() <= NORMALISED_ROWS_MAX {
        header.extend(normalised_lines(fluid, &table.rows));
    }
    header
}

/// Write every table of `output` as one long-format CSV (a `phi` column, then the rows of each packing fraction
/// in turn) to `out`, or to standard output for `None`. The `#` lines hold each state point's header lines in turn.
///
/// # Errors
/// The file cannot be written.
pub fn write(out: Option<&Path>, output: &StructureOutput) -> crate::Result<()> {
    let mut header = Vec::new();
    let mut rows = Vec::new();
    for table in &output.tables {
        header.extend(header_lines(table, &output.options));
        let phi = table.fluid.state_point().packing_fraction();
        rows.extend(table.rows.iter().map(|r| {
            let mut row = vec![phi];
            row.extend(r.values());
            row
        }));
    }
    write_table(out, &header, &COLUMNS, &rows)
}

/// Draw the figure of `output` to `path`: one panel per state point.
///
/// # Errors
/// The figure cannot be drawn or written.
pub fn draw(path: &Path, output: &StructureOutput) -> crate::Result<()> {
    let panels: Vec<Panel> = output
        .tables
        .iter()
        .map(|t| panel(&t.fluid, &output.wavenumbers))
        .collect();
    let width = 80 + 720 * panels.len() as u32;
    render(path, &panels, (width, 620))
}

/// The figure panel of one state point: the normalised curves on log-log axes. Negative values are drawn as
/// their magnitude, dashed, and the legend says so.
pub fn panel(fluid: &DrivenFluid, ks: &[f64]) -> Panel {
    let point = fluid.state_point();
    let t = fluid.temperature();
    let n = fluid.table().number_density;
    let mut panel = Panel::new(
        format!(
            "phi = {}, alpha = {}",
            point.packing_fraction(),
            point.restitution()
        ),
        "k r",
        "normalised structure factor",
    )
    .with_scales(Scale::Log, Scale::Log)
    .with_legend(LegendPosition::LowerLeft);
    let curve =
        |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> { ks.iter().map(|&k| (k, f(k))).collect() };
    let sf = |k: f64| fluid.structure_factors(k);
    let signed: Vec<(&str, Vec<(f64, f64)>)> = vec![
        ("S_nn/n", curve(&|k| sf(k).s_nn / n)),
        ("S_nT/T", curve(&|k| sf(k).s_nt / t)),
        ("S_TT n/T^2", curve(&|k| sf(k).s_tt * n / (t * t))),
        ("S_par/T", curve(&|k| sf(k).s_par / t)),
        ("S_perp/T", curve(&|k| sf(k).s_perp / t)),
        ("g_ex/T", curve(&|k| fluid.excess_integrand(k) / t)),
    ];
    for (color, (name, points)) in signed.into_iter().enumerate() {
        let (positive, negative) = split_by_sign(&points);
        if !positive.is_empty() {
            panel = panel.with_series(Series::from_segments(name, positive, color));
        }
        if !negative.is_empty() {
            let label = format!("-{name} (dashed: < 0)");
            panel = panel.with_series(Series::from_segments(label, negative, color).dashed());
        }
    }
    panel
}
