//! Phase-diagram slices of the sign of the pair force `F_AB` (SSW12 Fig. 4a-d) in one plane of
//! `(phi, D_AB, alpha)`: the interface `F_AB = 0` by Brent root finding between grid nodes (docs/theory.md
//! sections 6.3 and 7.5), the interfaces at other values of the fixed parameter (dashed), the interface surface,
//! the CSV files and the heatmap figure.

use crate::io::csv_out::write_table;
use crate::plot::colour::series;
use crate::plot::heatmap::{draw_heatmap, symmetric_limit, HeatmapFigure, Overlay};
use crate::study::model::ModelSwitches;
use crate::study::parse::Named;
pub use crate::study::parse::{Fixed, GridSize};
use crate::study::progress::{Progress, Silent};
use crate::study::with_suffix;
use crate::theory::casimir::TableSettings;
use crate::theory::maps::models::ReferencePairModel;
use crate::theory::maps::phase::{phase_slice, InterfacePoint, Parameter, PhaseSlice, Plane};
use crate::theory::maps::surface::interface_surface;
use crate::Error;
use std::path::{Path, PathBuf};

/// Colour scale of the heatmap.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColourScale {
    /// Linear, the colour limit at the 98th percentile of |F| (a few extreme cells saturate).
    Percentile,
    /// Symmetric logarithm: colour by sign(F) log10(1 + |F| / F_s), F_s = 1e-3 T_0/r, so small and large |F| both
    /// show.
    Symlog,
}

/// Quadrature of the pressure tables in a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quadrature {
    /// The default `TableSettings` (about 1e-6 relative).
    Standard,
    /// Coarser nodes for sweeps (see [`sweep_settings`]; accuracy documented there).
    Sweep,
}

/// The coarser table settings used with `--quadrature sweep` (the default of `phase`): half the `ln k_x` cells and
/// fewer transverse and surface nodes, about 3.5x faster per table. Measured against [`TableSettings::default`]
/// over the default 60 x 65 phi-alpha slice at D_AB = 30: the force differs by at most 7.3e-7 T_0/r (3.4e-4 relative
/// where |F| > 1e-3) and the interface by at most 1.9e-6 in phi (tests/it/maps.rs pins 2e-6 and 1e-5).
pub fn sweep_settings() -> TableSettings {
    TableSettings {
        intervals: 24,
        nodes_per_interval: 6,
        transverse_nodes: 48,
        surface_nodes: 24,
    }
}

impl Named for ColourScale {
    const ALL: &'static [Self] = &[ColourScale::Percentile, ColourScale::Symlog];
    fn name(self) -> &'static str {
        match self {
            ColourScale::Percentile => "percentile",
            ColourScale::Symlog => "symlog",
        }
    }
}

impl Named for Quadrature {
    const ALL: &'static [Self] = &[Quadrature::Standard, Quadrature::Sweep];
    fn name(self) -> &'static str {
        match self {
            Quadrature::Standard => "standard",
            Quadrature::Sweep => "sweep",
        }
    }
}

/// Default grid: 60 x 60 nodes.
pub const DEFAULT_GRID: GridSize = GridSize { nx: 60, ny: 60 };
/// Default phi range.
pub const DEFAULT_PHI_RANGE: (f64, f64) = (0.10, 0.68);
/// Default D_AB range (r); the force vanishes at L/2 = 100.
pub const DEFAULT_D_RANGE: (f64, f64) = (25.0, 100.0);
/// Default alpha range.
pub const DEFAULT_ALPHA_RANGE: (f64, f64) = (0.55, 0.98);
/// Restitution values of the interface surface (`--surface`).
pub const DEFAULT_SURFACE_ALPHAS: [f64; 8] = [0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95];

/// Settings of a phase slice (the state point and geometry are the axes, so only the model switches remain).
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseSettings {
    /// The plane: x-y parameters, the third fixed.
    pub plane: Plane,
    /// The fixed parameter (default per plane: d=30 for phi-alpha, alpha=0.8 for phi-d, phi=0.54 for d-alpha).
    pub fixed: Option<Fixed>,
    /// Grid [default 60x60]; `nx`/`ny` override one direction.
    pub grid: Option<GridSize>,
    /// Nodes along x.
    pub nx: Option<usize>,
    /// Nodes along y.
    pub ny: Option<usize>,
    /// Range of phi [default 0.10,0.68].
    pub phi_range: Option<(f64, f64)>,
    /// Range of D_AB (r) [default 25,100].
    pub d_range: Option<(f64, f64)>,
    /// Range of alpha [default 0.55,0.98].
    pub alpha_range: Option<(f64, f64)>,
    /// Extra grid rows (values of the y parameter) inserted exactly into the uniform grid, so that the interface is
    /// located at them [default: [`default_rows`]].
    pub rows: Option<Vec<f64>>,
    /// Values of the fixed parameter for the dashed interfaces [default: [`default_others`]]; empty: none.
    pub others: Option<Vec<f64>>,
    /// Also compute the interface surface (phi_c, d, alpha): the interfaces of the phi-d plane for alpha in
    /// 0.6..0.95 (written to PREFIX-surface.csv).
    pub surface: bool,
    /// Box side L (r).
    pub box_side: f64,
    /// Intruder radius R (r).
    pub radius: f64,
    /// Root tolerance of the interface (in x units).
    pub tolerance: f64,
    /// Quadrature of the pressure tables.
    pub quadrature: Quadrature,
    /// Colour scale of the figure.
    pub colour_scale: ColourScale,
    /// Model switches.
    pub model: ModelSwitches,
    /// CSV prefix: PREFIX-grid.csv, PREFIX-interface.csv (and PREFIX-surface.csv with `surface`).
    pub out: Option<PathBuf>,
    /// Heatmap figure files (.png, .svg or .pdf).
    pub plot: Vec<PathBuf>,
}

impl Default for PhaseSettings {
    fn default() -> Self {
        PhaseSettings {
            plane: Plane::PhiAlpha,
            fixed: None,
            grid: None,
            nx: None,
            ny: None,
            phi_range: None,
            d_range: None,
            alpha_range: None,
            rows: None,
            others: None,
            surface: false,
            box_side: 200.0,
            radius: 10.0,
            tolerance: 1e-6,
            quadrature: Quadrature::Sweep,
            colour_scale: ColourScale::Percentile,
            model: ModelSwitches::default(),
            out: None,
            plot: Vec::new(),
        }
    }
}

/// What `phase` computed.
#[derive(Debug, Clone)]
pub struct PhaseOutput {
    /// The slice: grid, forces and the interface (solid line).
    pub slice: PhaseSlice,
    /// Interfaces at the other values of the fixed parameter (dashed lines): (value, points).
    pub other_interfaces: Vec<(f64, Vec<InterfacePoint>)>,
    /// The force grids (T_0/r) at those values, on the slice's nodes (their interfaces are drawn as contours).
    pub other_forces: Vec<Vec<Vec<f64>>>,
    /// Files written (CSV and figure).
    pub files: Vec<PathBuf>,
    /// The interface surface (with `--surface`): for each alpha, the phi-d interface points (x = phi, y = d).
    pub surface: Vec<(f64, Vec<InterfacePoint>)>,
}

/// The default fixed value of a plane.
pub fn default_fixed(plane: Plane) -> Fixed {
    match plane {
        Plane::PhiAlpha => Fixed {
            parameter: Parameter::D,
            value: 30.0,
        },
        Plane::PhiD => Fixed {
            parameter: Parameter::Alpha,
            value: 0.8,
        },
        Plane::DAlpha => Fixed {
            parameter: Parameter::Phi,
            value: 0.54,
        },
    }
}

/// The default extra rows of a plane (the docs/theory.md 7.5 tables).
pub fn default_rows(plane: Plane) -> Vec<f64> {
    match plane {
        Plane::PhiAlpha => vec![0.6, 0.7, 0.8, 0.9, 0.95],
        Plane::PhiD => vec![30.0, 40.0, 50.0, 70.0, 90.0],
        Plane::DAlpha => Vec::new(),
    }
}

/// The default other values of the fixed parameter of a plane.
pub fn default_others(plane: Plane) -> Vec<f64> {
    match plane {
        Plane::PhiAlpha => vec![40.0, 60.0],
        Plane::PhiD => vec![0.6, 0.7],
        Plane::DAlpha => vec![0.5, 0.6],
    }
}

/// Uniform nodes on `[a, b]` plus `extra` values inside it, sorted, duplicates (within 1e-12 of the span)
/// removed.
pub fn grid_with_rows(range: (f64, f64), n: usize, extra: &[f64]) -> Vec<f64> {
    let (a, b) = range;
    let mut v: Vec<f64> = (0..n)
        .map(|i| {
            if i + 1 == n {
                b
            } else {
                a + (b - a) * i as f64 / (n - 1).max(1) as f64
            }
        })
        .collect();
    v.extend(extra.iter().copied().filter(|&e| e >= a && e <= b));
    v.sort_by(f64::total_cmp);
    let eps = 1e-12 * (b - a).abs().max(1.0);
    v.dedup_by(|x, y| (*x - *y).abs() <= eps);
    v
}

impl PhaseSettings {
    fn fixed_value(&self) -> anyhow::Result<f64> {
        let (_, _, fixed) = self.plane.parameters();
        match self.fixed {
            None => Ok(default_fixed(self.plane).value),
            Some(f) if f.parameter == fixed => Ok(f.value),
            Some(f) => Err(Error::invalid(
                "fixed",
                format!(
                    "plane {} fixes `{}`, not `{}` (use --fixed {}=VALUE)",
                    self.plane.name(),
                    fixed.key(),
                    f.parameter.key(),
                    fixed.key()
                ),
            )
            .into()),
        }
    }

    /// A warning when the slice reaches past the fluid branch of hard disks (phi above about 0.70, where the
    /// equation of state and Enskog theory are doubtful), as the state point of `force` or `field` warns.
    pub fn fluid_branch_warning(&self) -> Option<String> {
        let (px, py, pf) = self.plane.parameters();
        let limit = crate::state_point::FLUID_BRANCH_LIMIT;
        let largest = if px == Parameter::Phi || py == Parameter::Phi {
            self.range(Parameter::Phi).1
        } else if pf == Parameter::Phi {
            let fixed = self.fixed_value().unwrap_or(f64::NAN);
            self.others.iter().flatten().fold(fixed, |a, &b| a.max(b))
        } else {
            return None;
        };
        (largest > limit).then(|| {
            format!(
                "the slice reaches phi = {largest}, above the fluid branch of hard disks (about {limit}); the \
                 fluid equation of state and Enskog theory are doubtful there"
            )
        })
    }

    fn range(&self, p: Parameter) -> (f64, f64) {
        match p {
            Parameter::Phi => self.phi_range.unwrap_or(DEFAULT_PHI_RANGE),
            Parameter::D => self.d_range.unwrap_or(DEFAULT_D_RANGE),
            Parameter::Alpha => self.alpha_range.unwrap_or(DEFAULT_ALPHA_RANGE),
        }
    }

    fn grid_size(&self) -> anyhow::Result<GridSize> {
        let g = self.grid.unwrap_or(DEFAULT_GRID);
        let size = GridSize {
            nx: self.nx.unwrap_or(g.nx),
            ny: self.ny.unwrap_or(g.ny),
        };
        for (name, n) in [("nx", size.nx), ("ny", size.ny)] {
            if !(2..=2000).contains(&n) {
                return Err(Error::out_of_range(name, n as f64, "2..=2000").into());
            }
        }
        Ok(size)
    }

    /// The extra rows: given, else the plane's default.
    pub fn listed_rows(&self) -> Vec<f64> {
        self.rows
            .clone()
            .unwrap_or_else(|| default_rows(self.plane))
    }

    /// The pair model of these settings.
    pub fn pair_model(&self) -> ReferencePairModel {
        let mut model = ReferencePairModel::reference(self.model.options());
        model.box_side = self.box_side;
        model.radius = self.radius;
        model.settings = match self.quadrature {
            Quadrature::Standard => TableSettings::default(),
            Quadrature::Sweep => sweep_settings(),
        };
        model
    }
}

/// Whether `value` of parameter `p` is one the pair model takes: phi below close packing, alpha in (0, 1], a
/// centre distance that leaves a gap of at least one disk diameter between the intruders and their images.
fn admissible(p: Parameter, value: f64, box_side: f64, radius: f64) -> bool {
    match p {
        Parameter::Phi => value > 0.0 && value < 0.9069,
        Parameter::Alpha => value > 0.0 && value <= 1.0,
        Parameter::D => value >= 2.0 * radius + 2.0 && value <= box_side - 2.0 * radius - 2.0,
    }
}

/// The admissible values of `p`, as a message names them.
fn admissible_text(p: Parameter, box_side: f64, radius: f64) -> String {
    match p {
        Parameter::Phi => "(0, 0.9069)".to_string(),
        Parameter::Alpha => "(0, 1]".to_string(),
        Parameter::D => format!(
            "[2R + 2, L - 2R - 2] = [{}, {}] (R = {}, L = {})",
            crate::error::show_value(2.0 * radius + 2.0),
            crate::error::show_value(box_side - 2.0 * radius - 2.0),
            crate::error::show_value(radius),
            crate::error::show_value(box_side)
        ),
    }
}

/// The values of the fixed parameter (`--fixed`, then each of `--others`) checked against its admissible range.
fn check_fixed_values(settings: &PhaseSettings, fixed: f64) -> crate::Result<()> {
    let (_, _, p) = settings.plane.parameters();
    let others = settings.others.iter().flatten().map(|&v| ("--others", v));
    for (flag, v) in std::iter::once(("--fixed", fixed)).chain(others) {
        if !admissible(p, v, settings.box_side, settings.radius) {
            return Err(Error::out_of_range(
                flag,
                v,
                format!(
                    "{} in {}",
                    p.key(),
                    admissible_text(p, settings.box_side, settings.radius)
                ),
            ));
        }
    }
    Ok(())
}

fn check_range(p: Parameter, range: (f64, f64), box_side: f64, radius: f64) -> anyhow::Result<()> {
    let ok = admissible(p, range.0, box_side, radius) && admissible(p, range.1, box_side, radius);
    if ok {
        Ok(())
    } else {
        let allowed = admissible_text(p, box_side, radius);
        Err(Error::out_of_range(
            match p {
                Parameter::Phi => "--phi-range",
                Parameter::D => "--d-range",
                Parameter::Alpha => "--alpha-range",
            },
            if admissible(p, range.0, box_side, radius) {
                range.1
            } else {
                range.0
            },
            allowed,
        )
        .into())
    }
}

/// Symmetric-log scale of the figure: F_s (T_0/r).
pub const SYMLOG_SCALE: f64 = 1e-3;

/// The numeric settings that no later check names: finite values, a tolerance in (0, 1].
fn check_flags(settings: &PhaseSettings) -> crate::Result<()> {
    if !(settings.tolerance.is_finite() && settings.tolerance > 0.0 && settings.tolerance <= 1.0) {
        return Err(Error::out_of_range(
            "--tolerance",
            settings.tolerance,
            "0 < tolerance <= 1",
        ));
    }
    if !(settings.radius.is_finite() && settings.radius > 0.0) {
        return Err(Error::out_of_range(
            "--radius",
            settings.radius,
            "radius > 0 (finite, in r)",
        ));
    }
    // The pair at its smallest distance (2R + 2) must fit with one disk diameter to the images: L >= 4R + 4.
    if !(settings.box_side.is_finite() && settings.box_side > 0.0) {
        return Err(Error::out_of_range(
            "--box-side",
            settings.box_side,
            "box_side > 0 (finite, in r)",
        ));
    }
    // Either length can be the one to change: name both.
    let least = 4.0 * settings.radius + 4.0;
    if settings.box_side < least {
        return Err(Error::invalid(
            "--box-side / --radius",
            format!(
                "the box (side {}) must hold the pair of radius {} at its smallest distance with a disk diameter \
                 to the images: box_side >= 4 radius + 4 = {} (in r)",
                crate::error::show_value(settings.box_side),
                crate::error::show_value(settings.radius),
                crate::error::show_value(least)
            ),
        ));
    }
    for (flag, values) in [("--rows", &settings.rows), ("--others", &settings.others)] {
        if let Some(v) = values.iter().flatten().find(|v| !v.is_finite()) {
            return Err(Error::out_of_range(flag, *v, "finite values"));
        }
    }
    Ok(())
}

/// Compute the slice (and the other interfaces and the surface), write the CSVs and the figures if asked,
/// silently.
///
/// # Errors
/// Invalid settings, a failed computation, an unwritable file.
pub fn execute(settings: &PhaseSettings) -> anyhow::Result<PhaseOutput> {
    execute_with(settings, &Silent)
}

/// As [`execute`], reporting the nodes of the slice to `progress`.
///
/// # Errors
/// As [`execute`].
pub fn execute_with(
    settings: &PhaseSettings,
    progress: &dyn Progress,
) -> anyhow::Result<PhaseOutput> {
    let mut output = compute(settings, progress)?;
    output.files = write(settings, &output)?;
    Ok(output)
}

/// The grid nodes of the slice (x and y), after checking the settings.
fn grid_nodes(settings: &PhaseSettings) -> anyhow::Result<(Vec<f64>, Vec<f64>)> {
    let (px, py, _) = settings.plane.parameters();
    let size = settings.grid_size()?;
    let (rx, ry) = (settings.range(px), settings.range(py));
    check_range(px, rx, settings.box_side, settings.radius)?;
    check_range(py, ry, settings.box_side, settings.radius)?;
    // A row outside the slice would be left out of the grid and reported as having no interface.
    if let Some(&v) = settings
        .rows
        .iter()
        .flatten()
        .find(|&&v| !(v >= ry.0 && v <= ry.1))
    {
        return Err(Error::out_of_range(
            "--rows",
            v,
            format!(
                "values of {} within the slice's range [{}, {}]",
                py.key(),
                ry.0,
                ry.1
            ),
        )
        .into());
    }
    let rows = settings.listed_rows();
    Ok((
        grid_with_rows(rx, size.nx, &[]),
        grid_with_rows(ry, size.ny, &rows),
    ))
}

/// Compute the slice, the other interfaces and (if asked) the surface; no files (`files` is empty).
///
/// # Errors
/// Invalid settings, a failed computation.
pub fn compute(settings: &PhaseSettings, progress: &dyn Progress) -> anyhow::Result<PhaseOutput> {
    let plane = settings.plane;
    check_flags(settings)?;
    let fixed = settings.fixed_value()?;
    check_fixed_values(settings, fixed)?;
    let size = settings.grid_size()?;
    let (xs, ys) = grid_nodes(settings)?;
    let model = settings.pair_model();
    progress.begin("phase slice", (xs.len() * ys.len()) as u64);
    let slice = phase_slice(
        &model,
        plane,
        fixed,
        xs.clone(),
        ys.clone(),
        settings.tolerance,
        &|n| progress.advance(n),
    );
    progress.end();
    let slice = slice?;
    let others = settings
        .others
        .clone()
        .unwrap_or_else(|| default_others(plane));
    let mut other_interfaces = Vec::new();
    let mut other_forces = Vec::new();
    for &value in &others {
        let other = phase_slice(
            &model,
            plane,
            value,
            xs.clone(),
            ys.clone(),
            settings.tolerance,
            &|_| {},
        )
        .map_err(|e| Error::invalid("--others", format!("value {value}: {e}")))?;
        other_interfaces.push((value, other.interface));
        other_forces.push(other.forces);
    }
    let surface = if settings.surface {
        let phis = grid_with_rows(settings.range(Parameter::Phi), size.nx, &[]);
        let ds = grid_with_rows(settings.range(Parameter::D), 16, &[]);
        interface_surface(
            &model,
            &DEFAULT_SURFACE_ALPHAS,
            &phis,
            &ds,
            settings.tolerance,
        )?
    } else {
        Vec::new()
    };
    Ok(PhaseOutput {
        slice,
        other_interfaces,
        other_forces,
        files: Vec::new(),
        surface,
    })
}

/// The interface rows `phi, d, alpha, branch` of `points` in `plane`.
fn interface_rows<'a>(
    plane: Plane,
    points: impl Iterator<Item = &'a InterfacePoint>,
) -> Vec<Vec<f64>> {
    points
        .map(|p| {
            let (phi, d, alpha) = plane.compose(p.x, p.y, p.fixed);
            vec![phi, d, alpha, p.branch as f64]
        })
        .collect()
}

/// Write the CSV files under the prefix `settings.out` and the figures `settings.plot`; the files written.
///
/// # Errors
/// An unwritable file.
pub fn write(settings: &PhaseSettings, output: &PhaseOutput) -> anyhow::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let slice = &output.slice;
    if let Some(prefix) = &settings.out {
        files.extend(write_csv_files(settings, output, prefix)?);
    }
    for path in &settings.plot {
        draw(
            path,
            settings,
            slice,
            &output.other_interfaces,
            &output.other_forces,
        )?;
        files.push(path.clone());
    }
    Ok(files)
}

/// The CSV files of a slice under a prefix: `PREFIX-grid.csv`, `-interface.csv` and, with `--surface`,
/// `-surface.csv`.
pub const CSV_SUFFIXES: [&str; 3] = ["-grid.csv", "-interface.csv", "-surface.csv"];

fn write_csv_files(
    settings: &PhaseSettings,
    output: &PhaseOutput,
    prefix: &Path,
) -> crate::Result<Vec<PathBuf>> {
    let plane = settings.plane;
    let (px, py, pf) = plane.parameters();
    let slice = &output.slice;
    let header = header_lines(settings, slice.fixed, pf);
    let grid_path = with_suffix(prefix, CSV_SUFFIXES[0]);
    let mut rows_out = Vec::with_capacity(slice.xs.len() * slice.ys.len());
    for (iy, y) in slice.ys.iter().enumerate() {
        for (ix, x) in slice.xs.iter().enumerate() {
            rows_out.push(vec![*x, *y, slice.forces[iy][ix]]);
        }
    }
    write_table(
        Some(&grid_path),
        &header,
        &[px.key(), py.key(), "f"],
        &rows_out,
    )?;
    let mut files = vec![grid_path];
    let interface_path = with_suffix(prefix, CSV_SUFFIXES[1]);
    let points = slice
        .interface
        .iter()
        .chain(output.other_interfaces.iter().flat_map(|(_, v)| v.iter()));
    let rows_out = interface_rows(plane, points);
    let others: Vec<f64> = output.other_interfaces.iter().map(|(v, _)| *v).collect();
    let mut interface_header = header.clone();
    interface_header.push(format!(
        "interface F_AB = 0 located by Brent's method along {} in each grid row (tolerance {}); rows for {} = {} \
         and the other values {:?} stacked",
        px.key(),
        settings.tolerance,
        pf.key(),
        slice.fixed,
        others
    ));
    let columns = ["phi", "d", "alpha", "branch"];
    write_table(
        Some(&interface_path),
        &interface_header,
        &columns,
        &rows_out,
    )?;
    files.push(interface_path);
    if settings.surface {
        let surface_path = with_suffix(prefix, CSV_SUFFIXES[2]);
        let points = output.surface.iter().flat_map(|(_, points)| points.iter());
        let rows_out = interface_rows(Plane::PhiD, points);
        let mut surface_header = header;
        surface_header.push(format!(
            "interface surface: phi_c(d) rows of the phi-d plane for alpha in {DEFAULT_SURFACE_ALPHAS:?}"
        ));
        write_table(Some(&surface_path), &surface_header, &columns, &rows_out)?;
        files.push(surface_path);
    }
    Ok(files)
}

fn header_lines(args: &PhaseSettings, fixed: f64, pf: Parameter) -> Vec<String> {
    let model = args.pair_model();
    vec![
        format!(
            "phase slice: plane {}, fixed {} = {}; F_AB in T_0/r (F_AB > 0 repulsion, < 0 attraction)",
            args.plane.name(),
            pf.key(),
            fixed
        ),
        format!(
            "geometry: reference pair, box side L = {} r, intruder radius R = {} r, d = centre distance D_AB (r)",
            args.box_side, args.radius
        ),
        format!("model: {}", model.options.describe()),
        format!("quadrature: {:?} {:?}", args.quadrature, model.settings),
    ]
}

fn fixed_text(p: Parameter, value: f64) -> String {
    match p {
        Parameter::Phi => format!("phi = {value}"),
        Parameter::D => format!("D_AB = {value} r"),
        Parameter::Alpha => format!("alpha = {value}"),
    }
}

/// The zero contour of a force grid (marching squares) as NaN-separated segments, for drawing an interface that
/// runs in any direction (the row-wise roots of the interface points miss a piece that runs along the rows).
/// Values within the rounding floor (F_AB = 0 by symmetry at D_AB = L/2) are left out.
fn contour_overlay(xs: &[f64], ys: &[f64], forces: &[Vec<f64>]) -> Vec<(f64, f64)> {
    let floor = crate::theory::maps::phase::rounding_floor(forces);
    let values: Vec<Vec<Option<f64>>> = forces
        .iter()
        .map(|row| {
            row.iter()
                .map(|&f| (f.is_finite() && f.abs() > floor).then_some(f))
                .collect()
        })
        .collect();
    crate::math::contour::zero_contour(xs, ys, &values)
        .into_iter()
        .flat_map(|[a, b]| [a, b, (f64::NAN, f64::NAN)])
        .collect()
}

/// The interfaces drawn on the map of `output`: the slice's (solid, black) and those at the other values of the
/// fixed parameter (dashed), each as the zero contour of its grid.
pub fn overlays(plane: Plane, output: &PhaseOutput) -> Vec<Overlay> {
    overlays_of(
        plane,
        &output.slice,
        &output.other_interfaces,
        &output.other_forces,
    )
}

fn overlays_of(
    plane: Plane,
    slice: &PhaseSlice,
    others: &[(f64, Vec<InterfacePoint>)],
    other_forces: &[Vec<Vec<f64>>],
) -> Vec<Overlay> {
    let (_, _, pf) = plane.parameters();
    let mut overlays = vec![Overlay {
        points: contour_overlay(&slice.xs, &slice.ys, &slice.forces),
        label: format!("F_AB = 0, {}", fixed_text(pf, slice.fixed)),
        dashed: false,
        colour: plotters::style::BLACK,
    }];
    for (i, ((value, _), forces)) in others.iter().zip(other_forces).enumerate() {
        overlays.push(Overlay {
            points: contour_overlay(&slice.xs, &slice.ys, forces),
            label: format!("F_AB = 0, {}", fixed_text(pf, *value)),
            dashed: true,
            colour: series(i + 1),
        });
    }
    overlays
}

fn draw(
    path: &Path,
    args: &PhaseSettings,
    slice: &PhaseSlice,
    others: &[(f64, Vec<InterfacePoint>)],
    other_forces: &[Vec<Vec<f64>>],
) -> anyhow::Result<()> {
    let (px, py, pf) = args.plane.parameters();
    let overlays = overlays_of(args.plane, slice, others, other_forces);
    let (values, limit, scale_text, bar_label) = match args.colour_scale {
        ColourScale::Percentile => {
            // In 0.01 T_0/r, the force unit of the line figures.
            let values: Vec<Vec<f64>> = slice
                .forces
                .iter()
                .map(|row| row.iter().map(|f| 100.0 * f).collect())
                .collect();
            let limit = symmetric_limit(&values, 0.98);
            (
                values,
                limit,
                "linear".to_string(),
                format!("F_AB / (0.01 T_0/r); linear, clipped at the 98th percentile {limit:.2}"),
            )
        }
        ColourScale::Symlog => {
            let values: Vec<Vec<f64>> = slice
                .forces
                .iter()
                .map(|row| {
                    row.iter()
                        .map(|&f| f.signum() * (1.0 + f.abs() / SYMLOG_SCALE).log10())
                        .collect()
                })
                .collect();
            let limit = symmetric_limit(&values, 1.0);
            (
                values,
                limit,
                "symmetric log".to_string(),
                format!("sign(F_AB) log10(1 + |F_AB|/F_s), F_s = {SYMLOG_SCALE:.0e} T_0/r"),
            )
        }
    };
    let figure = HeatmapFigure {
        title: format!(
            "F_AB at {}, L = {} r, R = {} r ({scale_text}; blue > 0 repulsion)",
            fixed_text(pf, slice.fixed),
            args.box_side,
            args.radius
        ),
        x_label: px.label().to_string(),
        y_label: py.label().to_string(),
        colourbar_label: bar_label,
        xs: &slice.xs,
        ys: &slice.ys,
        values: &values,
        overlays,
        limit: Some(limit),
    };
    draw_heatmap(path, &figure)?;
    Ok(())
}
