//! The `structure` command: structure factors and the pressure integrand of the driven fluid
//! (docs/theory.md sections 4-5) on a list or log grid of wavenumbers, as CSV, optionally with a figure.

use crate::cli::state::FluidFlags;
use crate::error::Error;
use crate::io::config::ConfigFile;
use crate::io::csv_out::write_table;
use crate::math::grid::log_grid;
use crate::plot::lines::{render, split_by_sign, LegendPosition, Panel, Scale, Series};
use crate::theory::DrivenFluid;
use std::path::{Path, PathBuf};

/// Default log grid when no wavenumbers are given: 1e-3 .. 10 (1/r), 200 points.
pub const DEFAULT_K_MIN: f64 = 1e-3;
/// See [`DEFAULT_K_MIN`].
pub const DEFAULT_K_MAX: f64 = 10.0;
/// See [`DEFAULT_K_MIN`].
pub const DEFAULT_POINTS: usize = 200;

/// The CSV columns (raw reduced units; `s_nn` is not divided by n).
pub const COLUMNS: [&str; 8] = ["k", "s_nn", "s_nt", "s_tt", "s_par", "s_perp", "g", "g_ex"];

/// Arguments of `grancasimir structure`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Packing fraction(s) phi, comma-separated (e.g. 0.24,0.66): one table (and one figure panel) each.
    #[arg(long, value_delimiter = ',')]
    pub phi: Vec<f64>,
    /// Wavenumbers k (1/r), comma-separated; overrides the log grid.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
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
    /// Write the CSV here instead of stdout (with several phi: `<stem>_phi<value>.<ext>` each).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Render the normalised curves to this .png, .svg or .pdf file (one panel per phi).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Shared state-point and model flags.
    #[command(flatten)]
    pub fluid: FluidFlags,
}

/// Most points of the log grid of wavenumbers.
pub const MAX_POINTS: usize = 1_000_000;

/// The wavenumbers: `--k` list, else a grid from the flags, else the file's `k` list, else the file's grid,
/// else the default grid. Every k must be positive and finite.
pub fn wavenumbers(args: &Args, config: &ConfigFile) -> crate::Result<Vec<f64>> {
    let flag_grid = args.k_min.is_some() || args.k_max.is_some() || args.points.is_some();
    // Where the values come from, so that an error names the flag or the file's key.
    let (ks, name, from_file) = if !args.k.is_empty() {
        (args.k.clone(), "--k", false)
    } else if !flag_grid && config.k.is_some() {
        (config.k.clone().unwrap_or_default(), "k", true)
    } else {
        let points = args.points.or(config.points).unwrap_or(DEFAULT_POINTS);
        if points > MAX_POINTS {
            let name = if args.points.is_some() {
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
        let grid = log_grid(
            args.k_min.or(config.k_min).unwrap_or(DEFAULT_K_MIN),
            args.k_max.or(config.k_max).unwrap_or(DEFAULT_K_MAX),
            points,
        )?;
        // A grid point out of range comes from its ends: name them, as flags or as the file's keys.
        if args.k_min.is_some() || args.k_max.is_some() {
            (grid, "--k-min / --k-max", false)
        } else if config.k_min.is_some() || config.k_max.is_some() {
            (grid, "k_min / k_max", true)
        } else {
            (grid, "k", false)
        }
    };
    let in_file = |e: Error| match (&config.source, from_file) {
        (Some(path), true) => crate::io::config::in_file(e, path),
        _ => e,
    };
    check_wavenumbers(&ks, name).map_err(in_file)?;
    Ok(ks)
}

/// Check a list of wavenumbers as `structure` does: at least one, each positive, finite and at most 1e6 (1/r);
/// errors name the list as `name` (`--k`, or the file's key `k`).
///
/// # Errors
/// [`Error::InvalidParameter`] for an empty list, [`Error::OutOfRange`] naming the first bad `k`.
pub fn check_wavenumbers(ks: &[f64], name: &str) -> crate::Result<()> {
    if ks.is_empty() {
        return Err(Error::invalid(name, "no wavenumbers given"));
    }
    for &k in ks {
        if !(k.is_finite() && k > 0.0 && k <= 1e6) {
            return Err(Error::out_of_range(name, k, "k > 0 and k <= 1e6 (in 1/r)"));
        }
    }
    Ok(())
}

/// One CSV row: `k, s_nn, s_nt, s_tt, s_par, s_perp, g, g_ex`.
pub fn row(fluid: &DrivenFluid, k: f64) -> Vec<f64> {
    let s = fluid.structure_factors(k);
    let g = fluid.integrand(k);
    vec![
        k,
        s.s_nn,
        s.s_nt,
        s.s_tt,
        s.s_par,
        s.s_perp,
        g,
        g - fluid.equilibrium_plateau(),
    ]
}

fn output_path(out: &Path, phi: f64, several: bool) -> PathBuf {
    if !several {
        return out.to_path_buf();
    }
    let stem = out
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("structure");
    let name = match out.extension().and_then(|e| e.to_str()) {
        Some(ext) => format!("{stem}_phi{phi}.{ext}"),
        None => format!("{stem}_phi{phi}"),
    };
    out.with_file_name(name)
}

/// Up to this many wavenumbers, the header also lists the normalised values (as `#` lines, so the CSV stays
/// raw), for reading at a glance.
const NORMALISED_ROWS_MAX: usize = 20;

/// `#` lines with the normalised curves S_nn/n, S_nT/T, S_TT n/T^2, S_par/T, S_perp/T, g/T, g_ex/T of `rows`
/// (laid out as [`COLUMNS`]).
fn normalised_lines(fluid: &DrivenFluid, rows: &[Vec<f64>]) -> Vec<String> {
    let n = fluid.state_point().number_density();
    let t = fluid.temperature();
    let mut lines = vec![
        "normalised: k, s_nn/n, s_nt/T, s_tt n/T^2, s_par/T, s_perp/T, g/T, g_ex/T".to_string(),
    ];
    for r in rows {
        lines.push(format!(
            "normalised: {}, {:.6}, {:.6}, {:.6}, {:.6}, {:.6}, {:.6}, {:.6e}",
            r[0],
            r[1] / n,
            r[2] / t,
            r[3] * n / (t * t),
            r[4] / t,
            r[5] / t,
            r[6] / t,
            r[7] / t
        ));
    }
    lines
}

/// Run `grancasimir structure`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let config = args.fluid.load_config()?;
    let options = args.fluid.model_options(&config);
    let ks = wavenumbers(&args, &config)?;
    let phis: Vec<Option<f64>> = if args.phi.is_empty() {
        vec![None]
    } else {
        args.phi.iter().map(|&p| Some(p)).collect()
    };
    let several = phis.len() > 1;
    let mut fluids = Vec::new();
    for phi in phis {
        let point = args.fluid.state_point(phi, &config)?;
        fluids.push(DrivenFluid::new(&point, &options)?);
    }
    for fluid in &fluids {
        let point = fluid.state_point();
        let warnings = point.warnings();
        crate::cli::print_warnings(&warnings);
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
        header.extend(warnings.iter().map(|w| format!("warning: {w}")));
        let rows: Vec<Vec<f64>> = ks.iter().map(|&k| row(fluid, k)).collect();
        if rows.len() <= NORMALISED_ROWS_MAX {
            header.extend(normalised_lines(fluid, &rows));
        }
        let out = args
            .out
            .as_deref()
            .map(|o| output_path(o, point.packing_fraction(), several));
        write_table(out.as_deref(), &header, &COLUMNS, &rows)?;
    }
    if let Some(path) = &args.plot {
        let panels: Vec<Panel> = fluids.iter().map(|f| panel(f, &ks)).collect();
        let width = 80 + 720 * panels.len() as u32;
        render(path, &panels, (width, 620))?;
    }
    Ok(())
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
