//! The force on a test intruder at each point of a grid around a fixed configuration (SSW12 Fig. 5;
//! docs/theory.md sections 6.5 and 9.8), with overdamped trajectories, equilibrium points and their kind, the
//! attractive subdomains, a table of |F| and angle at named points (the form of SSW12 Table 1), the CSV files and
//! the figure.

use crate::io::csv_out::write_table;
use crate::math::contour::segments_to_polyline;
use crate::math::fixed_points::EquilibriumKind;
use crate::math::ode::{OdeSettings, StopReason};
use crate::plot::heatmap::Overlay;
use crate::plot::vector_field::{
    draw_field, Arrow, Background, Disk, FieldFigure, MarkedPoint, Marker,
};
use crate::study::model::{write_csv, ModelOverrides, Resolved};
use crate::study::parse::{GridSize, Named};
use crate::study::progress::{Progress, Silent};
use crate::study::with_suffix;
use crate::theory::maps::field::{
    compute_field, grid_starts, ring_starts, FieldGrid, FieldMap, PointForce,
};
use crate::theory::maps::models::TestIntruderField;
use crate::{Configuration, Error};
use plotters::style::RGBColor;
use std::path::{Path, PathBuf};

/// Where trajectories start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrajectoryStarts {
    /// A regular `seeds` x `seeds` grid over the window, outside the excluded zones (plus any `start` points).
    Grid,
    /// A ring of `ring_count` points of radius `ring_radius` around the centroid of the fixed intruders (plus any
    /// `start` points).
    Ring,
    /// Only the `start` points (none if not given).
    None,
}

impl Named for TrajectoryStarts {
    const ALL: &'static [Self] = &[
        TrajectoryStarts::Grid,
        TrajectoryStarts::Ring,
        TrajectoryStarts::None,
    ];
    fn name(self) -> &'static str {
        match self {
            TrajectoryStarts::Grid => "grid",
            TrajectoryStarts::Ring => "ring",
            TrajectoryStarts::None => "none",
        }
    }
}

/// Default configuration file.
pub const DEFAULT_CONFIG: &str = "data/configs/square.toml";
/// Default grid.
pub const DEFAULT_FIELD_GRID: GridSize = GridSize { nx: 100, ny: 100 };
/// Number of arrows drawn along each axis (the arrow grid is every k-th node).
pub const ARROWS_PER_SIDE: usize = 25;

/// Settings of the force-field study.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldSettings {
    /// Configuration file of the fixed intruders (TOML).
    pub config: PathBuf,
    /// State-point overrides and model switches (override the file).
    pub model: ModelOverrides,
    /// Radius of the test intruder (r).
    pub test_radius: f64,
    /// Exclusion: points closer (centre to centre) than this factor times (R_fixed + R_test) to a fixed intruder
    /// are excluded (1.5 gives 3R for equal radii: the short-range zone the theory does not describe).
    pub exclusion_factor: f64,
    /// Grid [default 100x100].
    pub grid: Option<GridSize>,
    /// Window x0,x1,y0,y1 (r) [default: the bounding box of the fixed centres widened by 4 R_max on each side].
    pub range: Option<[f64; 4]>,
    /// Trajectory start points.
    pub trajectories: TrajectoryStarts,
    /// Seeds per side of the `grid` trajectory starts.
    pub seeds: usize,
    /// Ring radius (r) [default: 0.9 of the half-width of the window].
    pub ring_radius: Option<f64>,
    /// Number of ring points.
    pub ring_count: usize,
    /// Extra start points.
    pub start: Option<Vec<[f64; 2]>>,
    /// Table points, named A, B, C, ... [default: [`default_points`]].
    pub points: Option<Vec<[f64; 2]>>,
    /// Relative and absolute (in r) per-step tolerance of the Dormand-Prince trajectories.
    pub ode_tolerance: f64,
    /// CSV prefix: PREFIX-grid.csv, PREFIX-equilibria.csv, PREFIX-trajectories.csv, PREFIX-points.csv.
    pub out: Option<PathBuf>,
    /// Figure files (.png, .svg or .pdf).
    pub plot: Vec<PathBuf>,
}

impl Default for FieldSettings {
    fn default() -> Self {
        FieldSettings {
            config: PathBuf::from(DEFAULT_CONFIG),
            model: ModelOverrides::default(),
            test_radius: 10.0,
            exclusion_factor: 1.5,
            grid: None,
            range: None,
            trajectories: TrajectoryStarts::Grid,
            seeds: 9,
            ring_radius: None,
            ring_count: 48,
            start: None,
            points: None,
            ode_tolerance: 1e-6,
            out: None,
            plot: Vec::new(),
        }
    }
}

/// What the force-field study computed.
#[derive(Debug, Clone)]
pub struct FieldOutput {
    /// The field, equilibria, attractive subdomains and trajectories.
    pub map: FieldMap,
    /// |F| and angle at the named points.
    pub table: Vec<PointForce>,
    /// Default table points left out, each with why (the field has no value there).
    pub warnings: Vec<String>,
    /// The window (x0, x1, y0, y1; r).
    pub window: [f64; 4],
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// Centroid of the fixed centres and the characteristic half-extent `s` (half the larger side of their bounding
/// box; `3 R_max` for a single intruder).
pub fn centroid_and_extent(configuration: &Configuration) -> ([f64; 2], f64) {
    let c = configuration.intruders();
    let n = c.len().max(1) as f64;
    let centre = [
        c.iter().map(|i| i.center[0]).sum::<f64>() / n,
        c.iter().map(|i| i.center[1]).sum::<f64>() / n,
    ];
    let extent = |k: usize| {
        let lo = c.iter().map(|i| i.center[k]).fold(f64::INFINITY, f64::min);
        let hi = c
            .iter()
            .map(|i| i.center[k])
            .fold(f64::NEG_INFINITY, f64::max);
        0.5 * (hi - lo)
    };
    let r_max = c.iter().map(|i| i.radius).fold(0.0, f64::max);
    let s = extent(0).max(extent(1));
    (centre, if s > 0.0 { s } else { 3.0 * r_max })
}

/// The default table points A-D around a configuration of centroid `c` and half-extent `s` (for the default
/// square, `c = (100, 100)`, `s = 30`, these are A = (42, 57), B = (92, 158), C = (161, 112), D = (103, 88)):
/// `c + (s/30) (-58, -43)`, `(-8, 58)`, `(61, 12)`, `(3, -12)`. Generic positions, on no symmetry line of the
/// square (so no component vanishes by symmetry), outside the 3R exclusion: A beyond the lower-left corner, B
/// above the upper edge, C right of the right edge, D inside the square. SSW12 does not give its points. These are
/// the points of our Table 1 and of the MD runs in data/validation/geometry-0.24.
pub fn default_points(centre: [f64; 2], s: f64) -> Vec<[f64; 2]> {
    let k = s / 30.0;
    [(-58.0, -43.0), (-8.0, 58.0), (61.0, 12.0), (3.0, -12.0)]
        .iter()
        .map(|&(dx, dy)| [centre[0] + k * dx, centre[1] + k * dy])
        .collect()
}

/// Name of the `i`-th table point: A, B, ..., Z, P27, ...
pub fn point_name(i: usize) -> String {
    if i < 26 {
        ((b'A' + i as u8) as char).to_string()
    } else {
        format!("P{}", i + 1)
    }
}

/// Why a trajectory ended, as the `stop` column of `PREFIX-trajectories.csv` writes it: `stationary`,
/// `left-window`, `exclusion-zone`, `length-limit`, `step-limit` or `step-underflow`.
pub fn stop_text(
    stop: StopReason,
    last: [f64; 2],
    window: [f64; 4],
    field: &TestIntruderField,
) -> &'static str {
    match stop {
        StopReason::Stationary => "stationary",
        StopReason::Excluded => {
            let edge = (last[0] - window[0])
                .min(window[1] - last[0])
                .min(last[1] - window[2])
                .min(window[3] - last[1]);
            let _ = field;
            if edge < 2.0 {
                "left-window"
            } else {
                "exclusion-zone"
            }
        }
        StopReason::LengthLimit => "length-limit",
        StopReason::StepLimit => "step-limit",
        StopReason::StepUnderflow => "step-underflow",
        StopReason::Captured => "equilibrium",
    }
}

fn kind_marker(kind: EquilibriumKind) -> (Marker, RGBColor) {
    match kind {
        EquilibriumKind::Stable => (Marker::FilledCircle, RGBColor(0, 140, 60)),
        EquilibriumKind::Unstable => (Marker::OpenCircle, RGBColor(200, 0, 0)),
        EquilibriumKind::Saddle => (Marker::Cross, RGBColor(0, 0, 0)),
        EquilibriumKind::Degenerate => (Marker::Square, RGBColor(120, 60, 160)),
    }
}

/// A ring radius must be a positive finite length (the default, from the window, is one too).
fn check_ring_radius(radius: f64) -> crate::Result<()> {
    if radius.is_finite() && radius > 0.0 {
        Ok(())
    } else {
        Err(Error::out_of_range(
            "--ring-radius",
            radius,
            "ring-radius > 0 (finite, r)",
        ))
    }
}

/// Compute the field, equilibria, subdomains, trajectories and the point table; write CSV and figures if asked;
/// silently.
///
/// # Errors
/// A bad configuration file or settings, an unwritable file.
pub fn execute(settings: &FieldSettings) -> anyhow::Result<FieldOutput> {
    let resolved = settings.model.resolve(&settings.config)?;
    execute_with(settings, &resolved, &Silent)
}

/// As [`execute`] with the state point, model and fixed intruders already resolved (`settings.config` and
/// `settings.model` then serve only the header lines of the CSV files), reporting the grid rows to `progress`:
/// the entry point for a configuration held in memory, as in the Python bindings.
///
/// # Errors
/// As [`execute`]; a configuration without intruders (which a configuration file cannot give).
pub fn execute_with(
    settings: &FieldSettings,
    resolved: &Resolved,
    progress: &dyn Progress,
) -> anyhow::Result<FieldOutput> {
    check_settings(settings, resolved)?;
    let configuration = &resolved.configuration;
    let (centre, s) = centroid_and_extent(configuration);
    let window = settings
        .range
        .unwrap_or_else(|| default_window(configuration));
    let size = settings.grid.unwrap_or(DEFAULT_FIELD_GRID);
    if size.nx > 2000 || size.ny > 2000 {
        return Err(
            Error::out_of_range("grid", size.nx.max(size.ny) as f64, "2..=2000 per side").into(),
        );
    }
    let grid = FieldGrid::uniform(
        (window[0], window[1]),
        (window[2], window[3]),
        size.nx,
        size.ny,
    );
    let field = TestIntruderField::new(
        &resolved.table,
        configuration,
        settings.test_radius,
        settings.exclusion_factor,
    );
    // The table before the grid, so that a bad `points` point stops the work before it starts.
    let (table, warnings) = table_points(settings, &field, centre, s)?;
    let inside = |p: [f64; 2]| {
        p[0] >= window[0] && p[0] <= window[1] && p[1] >= window[2] && p[1] <= window[3]
    };
    // Trajectories stop at the window edge as well as at the exclusion zones.
    let force = |p: [f64; 2]| if inside(p) { field.force(p) } else { None };
    let starts = trajectory_starts(settings, &field, window, centre)?;
    let width = (window[1] - window[0]).max(window[3] - window[2]);
    let ode = OdeSettings {
        relative_tolerance: settings.ode_tolerance,
        absolute_tolerance: settings.ode_tolerance,
        max_length: 4.0 * width,
        max_step_length: width / 200.0,
        ..OdeSettings::default()
    };
    let centres: Vec<[f64; 2]> = configuration.intruders().iter().map(|i| i.center).collect();
    progress.begin("force field rows", grid.ys.len() as u64);
    let map = compute_field(
        &force,
        &centres,
        configuration.box_side(),
        grid,
        &starts,
        &ode,
        EQUILIBRIUM_TOLERANCE,
        &|n| progress.advance(n),
    );
    progress.end();
    let mut output = FieldOutput {
        map,
        table,
        warnings,
        window,
        files: Vec::new(),
    };
    if let Some(prefix) = &settings.out {
        let header = field_header(settings, resolved, window, s);
        output.files = write_csv_files(settings, &output, &field, &header, prefix)?;
    }
    for path in &settings.plot {
        draw(
            path,
            settings,
            resolved,
            &field,
            &output.map,
            &output.table,
            window,
        )?;
        output.files.push(path.clone());
    }
    Ok(output)
}

/// Every check of the settings against the resolved configuration, before any work (and before an output folder
/// is made): the ranges, and a force at every `points` table point. Returns the warnings of default table points
/// that will be left out (the field has no value there).
///
/// # Errors
/// A value out of range, naming the flag; a `points` point in an excluded zone or where the test intruder does
/// not fit, naming `--points`, the point and why.
pub fn check(settings: &FieldSettings, resolved: &Resolved) -> crate::Result<Vec<String>> {
    check_settings(settings, resolved)?;
    let field = TestIntruderField::new(
        &resolved.table,
        &resolved.configuration,
        settings.test_radius,
        settings.exclusion_factor,
    );
    let (centre, s) = centroid_and_extent(&resolved.configuration);
    Ok(table_points(settings, &field, centre, s)?.1)
}

/// The table: |F| and angle at each `points` point (one where the field has no value is an error naming
/// `--points`), or at the [`default_points`] (one where the field has no value, such as a point inside the
/// exclusion zone of a single intruder, is left out with a warning; the others keep their names).
fn table_points(
    settings: &FieldSettings,
    field: &TestIntruderField,
    centre: [f64; 2],
    s: f64,
) -> crate::Result<(Vec<PointForce>, Vec<String>)> {
    let why = |p: [f64; 2]| {
        field
            .undefined_at(p)
            .unwrap_or_else(|| "the field has no value there".into())
    };
    let mut table = Vec::new();
    let mut warnings = Vec::new();
    match &settings.points {
        Some(points) => {
            for (i, &p) in points.iter().enumerate() {
                let name = point_name(i);
                let Some(force) = field.force(p) else {
                    return Err(Error::invalid(
                        "--points",
                        format!("point {name} = ({}, {}): {}", p[0], p[1], why(p)),
                    ));
                };
                table.push(PointForce::new(name, p, Some(force)));
            }
        }
        None => {
            for (i, p) in default_points(centre, s).into_iter().enumerate() {
                let name = point_name(i);
                match field.force(p) {
                    Some(force) => table.push(PointForce::new(name, p, Some(force))),
                    None => warnings.push(format!(
                        "default table point {name} = ({:.2}, {:.2}) left out (--points chooses the table \
                         points): {}",
                        p[0],
                        p[1],
                        why(p)
                    )),
                }
            }
        }
    }
    Ok((table, warnings))
}

/// The checks of the ranges of the settings against the resolved configuration.
fn check_settings(settings: &FieldSettings, resolved: &Resolved) -> crate::Result<()> {
    if resolved.configuration.intruders().is_empty() {
        return Err(Error::invalid(
            "intruder",
            "the configuration has no intruders: the field needs at least one fixed intruder",
        ));
    }
    // The test intruder must fit the box with its own images (L > 2 R_t + 2 r, r = 1).
    let fits = 0.5 * resolved.configuration.box_side() - 1.0;
    if !(settings.test_radius > 0.0 && settings.test_radius < fits) {
        return Err(Error::out_of_range(
            "--test-radius",
            settings.test_radius,
            format!("0 < test-radius < L/2 - r = {fits} (the test intruder fits the box with its images)"),
        ));
    }
    if !(settings.exclusion_factor >= 0.5 && settings.exclusion_factor <= 1e3) {
        return Err(Error::out_of_range(
            "--exclusion-factor",
            settings.exclusion_factor,
            "0.5 <= exclusion-factor <= 1000",
        ));
    }
    let tolerance = settings.ode_tolerance;
    if tolerance <= 0.0 || tolerance > 1e-2 || tolerance.is_nan() {
        return Err(Error::out_of_range(
            "--ode-tolerance",
            tolerance,
            "0 < ode-tolerance <= 1e-2",
        ));
    }
    // Checked whenever given, before the field is computed (also when the trajectories do not start on a ring).
    if let Some(radius) = settings.ring_radius {
        check_ring_radius(radius)?;
    }
    // Checked whatever the trajectory starts, like the ring radius.
    if !(1..=MAX_SEEDS).contains(&settings.seeds) {
        return Err(Error::out_of_range(
            "--seeds",
            settings.seeds as f64,
            format!("1 <= seeds <= {MAX_SEEDS} (trajectory starts per side of the grid)"),
        ));
    }
    if !(1..=MAX_RING_COUNT).contains(&settings.ring_count) {
        return Err(Error::out_of_range(
            "--ring-count",
            settings.ring_count as f64,
            format!("1 <= ring-count <= {MAX_RING_COUNT} (trajectory starts on the ring)"),
        ));
    }
    if let Some(starts) = &settings.start {
        if starts.len() > MAX_RING_COUNT {
            return Err(Error::out_of_range(
                "--start",
                starts.len() as f64,
                format!("at most {MAX_RING_COUNT} extra start points"),
            ));
        }
    }
    Ok(())
}

/// The most grid trajectory starts per side (`--seeds`): 100 x 100 trajectories.
pub const MAX_SEEDS: usize = 100;

/// The most ring trajectory starts (`--ring-count`), and of extra `--start` points: as many as the largest grid
/// of starts.
pub const MAX_RING_COUNT: usize = 10_000;

/// The default window: the bounding box of the fixed centres widened by 4 R_max on each side.
pub fn default_window(configuration: &Configuration) -> [f64; 4] {
    let c = configuration.intruders();
    let r_max = c.iter().map(|i| i.radius).fold(0.0, f64::max);
    let lo = |k: usize| c.iter().map(|i| i.center[k]).fold(f64::INFINITY, f64::min);
    let hi = |k: usize| {
        c.iter()
            .map(|i| i.center[k])
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let m = 4.0 * r_max;
    [lo(0) - m, hi(0) + m, lo(1) - m, hi(1) + m]
}

/// The trajectory starts of the settings in `window` around `centre`.
fn trajectory_starts(
    settings: &FieldSettings,
    field: &TestIntruderField,
    window: [f64; 4],
    centre: [f64; 2],
) -> crate::Result<Vec<[f64; 2]>> {
    let mut starts = Vec::new();
    if settings.trajectories == TrajectoryStarts::Grid {
        starts.extend(grid_starts(window, settings.seeds, |p| {
            field.force(p).is_some()
        }));
    }
    if settings.trajectories == TrajectoryStarts::Ring {
        let half = 0.5 * (window[1] - window[0]).min(window[3] - window[2]);
        let radius = settings.ring_radius.unwrap_or(0.9 * half);
        check_ring_radius(radius)?;
        starts.extend(ring_starts(centre, radius, settings.ring_count));
    }
    starts.extend(settings.start.iter().flatten().copied());
    Ok(starts)
}

/// Write PREFIX-grid.csv, PREFIX-equilibria.csv, PREFIX-trajectories.csv and PREFIX-points.csv.
/// The CSV files of a field under a prefix: `PREFIX-grid.csv`, `-equilibria.csv`, `-points.csv`,
/// `-trajectories.csv`.
pub const CSV_SUFFIXES: [&str; 4] = [
    "-grid.csv",
    "-equilibria.csv",
    "-points.csv",
    "-trajectories.csv",
];

fn write_csv_files(
    settings: &FieldSettings,
    output: &FieldOutput,
    field: &TestIntruderField,
    header: &[String],
    prefix: &Path,
) -> crate::Result<Vec<PathBuf>> {
    let map = &output.map;
    let path = with_suffix(prefix, CSV_SUFFIXES[0]);
    let mut rows = Vec::new();
    for (iy, &y) in map.grid.ys.iter().enumerate() {
        for (ix, &x) in map.grid.xs.iter().enumerate() {
            let f = map.forces[iy][ix].unwrap_or([f64::NAN, f64::NAN]);
            let a = map.attraction[iy][ix].unwrap_or(f64::NAN);
            rows.push(vec![
                x,
                y,
                f[0],
                f[1],
                f[0].hypot(f[1]),
                f[1].atan2(f[0]).to_degrees(),
                a,
            ]);
        }
    }
    let mut h = header.to_vec();
    h.push("attraction: force component towards the nearest fixed intruder (> 0 attracted); NaN rows are excluded nodes".into());
    write_table(
        Some(&path),
        &h,
        &["x", "y", "f_x", "f_y", "f_abs", "angle_deg", "attraction"],
        &rows,
    )?;
    let mut files = vec![path];
    let path = with_suffix(prefix, CSV_SUFFIXES[1]);
    let text_rows: Vec<Vec<String>> = map
        .equilibria
        .iter()
        .map(|e| {
            vec![
                e.position[0].to_string(),
                e.position[1].to_string(),
                e.kind.to_string(),
                e.eigenvalues[0].0.to_string(),
                e.eigenvalues[0].1.to_string(),
                e.eigenvalues[1].0.to_string(),
                e.eigenvalues[1].1.to_string(),
            ]
        })
        .collect();
    let mut h = header.to_vec();
    h.push(format!("equilibria: Newton from grid cells where both components change sign, |F| <= {EQUILIBRIUM_TOLERANCE:e}; eigenvalues of dF/dx (1/time)"));
    write_csv(
        Some(&path),
        &h,
        &["x", "y", "kind", "eig1_re", "eig1_im", "eig2_re", "eig2_im"],
        &text_rows,
    )?;
    files.push(path);
    files.push(write_trajectories(settings, output, field, header, prefix)?);
    let path = with_suffix(prefix, CSV_SUFFIXES[2]);
    let text_rows: Vec<Vec<String>> = output
        .table
        .iter()
        .map(|p| {
            vec![
                p.name.clone(),
                p.x.to_string(),
                p.y.to_string(),
                p.f_abs.to_string(),
                p.angle_deg.to_string(),
            ]
        })
        .collect();
    let mut h = header.to_vec();
    h.push("points: |F| (T_0/r) and angle of F from +x (degrees, counter-clockwise) on the test intruder".into());
    write_csv(
        Some(&path),
        &h,
        &["name", "x", "y", "f_abs", "angle_deg"],
        &text_rows,
    )?;
    files.push(path);
    Ok(files)
}

fn write_trajectories(
    settings: &FieldSettings,
    output: &FieldOutput,
    field: &TestIntruderField,
    header: &[String],
    prefix: &Path,
) -> crate::Result<PathBuf> {
    let path = with_suffix(prefix, CSV_SUFFIXES[3]);
    let mut text_rows = Vec::new();
    for (i, t) in output.map.trajectories.iter().enumerate() {
        let last = *t.path.points.last().unwrap_or(&t.start);
        let stop = stop_text(t.path.stop, last, output.window, field);
        for (step, p) in t.path.points.iter().enumerate() {
            text_rows.push(vec![
                i.to_string(),
                step.to_string(),
                p[0].to_string(),
                p[1].to_string(),
                stop.to_string(),
            ]);
        }
    }
    let mut h = header.to_vec();
    h.push(format!(
        "trajectories: overdamped dx/dt = F (unit mobility), Dormand-Prince 5(4), rtol = atol = {:e}; stop: why the path ended (equilibrium: within {} grid spacings of a stable equilibrium)",
        settings.ode_tolerance,
        crate::theory::maps::field::CAPTURE_OF_SPACING
    ));
    write_csv(
        Some(&path),
        &h,
        &["trajectory", "step", "x", "y", "stop"],
        &text_rows,
    )?;
    Ok(path)
}

/// Newton acceptance: |F| at an equilibrium (T_0/r).
pub const EQUILIBRIUM_TOLERANCE: f64 = 1e-11;

fn field_header(
    settings: &FieldSettings,
    resolved: &Resolved,
    window: [f64; 4],
    s: f64,
) -> Vec<String> {
    let mut h = resolved.header_lines(&settings.config);
    h.push(format!(
        "test intruder radius {} r; excluded where the centre distance to a fixed intruder < {} (R_fixed + R_test); window x in [{}, {}], y in [{}, {}] r; half-extent s = {s} r",
        settings.test_radius, settings.exclusion_factor, window[0], window[1], window[2], window[3]
    ));
    h.push(format!(
        "force on the test intruder (f_x, f_y along +x/+y, T_0/r), geometry rule {} of docs/theory.md 6.5 with the fixed intruders as obstacles",
        resolved.options.geometry.name()
    ));
    h
}

fn draw(
    path: &Path,
    settings: &FieldSettings,
    resolved: &Resolved,
    field: &TestIntruderField,
    map: &FieldMap,
    table: &[PointForce],
    window: [f64; 4],
) -> anyhow::Result<()> {
    let nx = map.grid.xs.len();
    let ny = map.grid.ys.len();
    let stride = nx.max(ny).div_ceil(ARROWS_PER_SIDE).max(1);
    let mut arrows = Vec::new();
    for iy in (0..ny).step_by(stride) {
        for ix in (0..nx).step_by(stride) {
            if let Some(f) = map.forces[iy][ix] {
                arrows.push(Arrow {
                    base: (map.grid.xs[ix], map.grid.ys[iy]),
                    vector: (f[0], f[1]),
                });
            }
        }
    }
    let spacing = if nx > 1 {
        map.grid.xs[1] - map.grid.xs[0]
    } else {
        1.0
    };
    let disks = disks(resolved, field);
    let lines = overlay_lines(map);
    let points = marked_points(map, table);
    let point = &resolved.point;
    let figure = FieldFigure {
        title: format!(
            "Test intruder R_t = {} r: phi = {}, alpha = {}, L = {} r, {} rule ({:.0}% attractive)",
            settings.test_radius,
            point.packing_fraction(),
            point.restitution(),
            resolved.configuration.box_side(),
            resolved.options.geometry.name(),
            100.0 * map.attractive_fraction
        ),
        x_label: "x / r".into(),
        y_label: "y / r".into(),
        colourbar_label: "|F| on the test intruder (T_0/r), log scale".into(),
        x_range: (window[0], window[1]),
        y_range: (window[2], window[3]),
        arrows: &arrows,
        arrow_length: 0.8 * stride as f64 * spacing,
        disks,
        lines,
        points,
        background: Background {
            xs: map.grid.xs.clone(),
            ys: map.grid.ys.clone(),
            magnitude: map
                .forces
                .iter()
                .map(|row| row.iter().map(|f| f.map(|f| f[0].hypot(f[1]))).collect())
                .collect(),
        },
    };
    draw_field(path, &figure)?;
    Ok(())
}

/// The fixed intruders (filled) and their exclusion zones (open).
fn disks(resolved: &Resolved, field: &TestIntruderField) -> Vec<Disk> {
    let mut disks = Vec::new();
    for (i, c) in resolved.configuration.intruders().iter().enumerate() {
        disks.push(Disk {
            center: (c.center[0], c.center[1]),
            radius: c.radius,
            filled: true,
        });
        disks.push(Disk {
            center: (c.center[0], c.center[1]),
            radius: field.exclusion_radius(i),
            filled: false,
        });
    }
    disks
}

/// The trajectories and the outline of the attractive subdomains.
pub fn overlay_lines(map: &FieldMap) -> Vec<Overlay> {
    let mut lines = Vec::new();
    let mut first = true;
    for t in map.trajectories.iter().filter(|t| t.path.points.len() > 1) {
        lines.push(Overlay {
            points: t.path.points.iter().map(|p| (p[0], p[1])).collect(),
            label: if std::mem::take(&mut first) {
                "trajectories (overdamped)".into()
            } else {
                String::new()
            },
            dashed: false,
            colour: RGBColor(70, 110, 200),
        });
    }
    if !map.attractive_outline.is_empty() {
        lines.push(Overlay {
            points: segments_to_polyline(&map.attractive_outline),
            label: "attractive subdomain boundary".into(),
            dashed: false,
            colour: RGBColor(220, 30, 30),
        });
    }
    lines
}

/// The equilibria (a marker per kind, the first of each kind labelled) and the table points.
pub fn marked_points(map: &FieldMap, table: &[PointForce]) -> Vec<MarkedPoint> {
    let mut points = Vec::new();
    let mut labelled = Vec::new();
    for e in &map.equilibria {
        let (marker, colour) = kind_marker(e.kind);
        // Label only the first point of each kind (a legend by example); the rest carry the marker alone.
        let text = if labelled.contains(&e.kind) {
            String::new()
        } else {
            labelled.push(e.kind);
            format!(" {} equilibrium", e.kind)
        };
        points.push(MarkedPoint {
            position: (e.position[0], e.position[1]),
            text,
            marker,
            colour,
        });
    }
    for p in table {
        points.push(MarkedPoint {
            position: (p.x, p.y),
            text: format!(" {}", p.name),
            marker: Marker::Square,
            colour: RGBColor(90, 90, 90),
        });
    }
    points
}
