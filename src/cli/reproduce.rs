//! The `reproduce` command, the main job: regenerate every theory figure and table of SSW12 (Figs. 1b, 2a-c, 3,
//! 4a-e, 5 and the theory rows of Table 1) as PNG figures and CSV data, and print a summary that sets our values
//! beside the paper's statements (also written to `summary.md`).
//!
//! Layout: figures in `figures/` and data in `data/reproduce/` by default; with `--out DIR`, in `DIR/figures` and
//! `DIR/data`. `--quick` uses coarse sweeps (seconds; for tests and a first look).

use crate::cli::force::write_csv;
use crate::cli::{field, phase};
use crate::io::csv_out::write_table;
use crate::math::fixed_points::EquilibriumKind;
use crate::plot::colour::MEASURED;
use crate::plot::lines::{render, LegendPosition, Panel, Series};
use crate::theory::casimir::{sign_change_packing_fraction, ChainPoint};
use crate::theory::maps::curves::{
    chain_curve, figure_1b_curves, force_against_box_side, force_against_distance,
    force_against_temperature, linear_points, square_configuration, triple_comparison,
    LabelledCurve,
};
use crate::theory::maps::curves::{paper_options, test_point_forces};
use crate::theory::maps::models::ReferencePairModel;
use crate::theory::maps::phase::{InterfacePoint, Parameter, Plane};
use crate::theory::{GeometryRule, KDependence, ModelOptions};
use crate::validation::recorded::{best_pairs, recorded_triple, RecordedPair};
use crate::Configuration;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `grancasimir reproduce`.
#[derive(Debug, Clone, Default, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Output folder: figures in DIR/figures, CSV and summary.md in DIR/data [default:
    /// target/grancasimir/reproduce; the committed figures/ and data/reproduce/ only with --in-repository].
    #[arg(long, conflicts_with = "in_repository")]
    pub out: Option<PathBuf>,
    /// Write into the repository's committed records: figures/ and data/reproduce/ of the current folder.
    #[arg(long)]
    pub in_repository: bool,
    /// Coarse sweeps and grids (a few seconds; for tests and a first look).
    #[arg(long)]
    pub quick: bool,
    /// Figure formats, comma-separated: png, svg, pdf [default: png,svg].
    #[arg(long, value_enum, value_delimiter = ',')]
    pub format: Vec<FigureFormat>,
}

/// A figure file format of `reproduce`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FigureFormat {
    /// Raster PNG.
    Png,
    /// Vector SVG.
    Svg,
    /// PDF (converted from the SVG, fonts embedded).
    Pdf,
}

impl FigureFormat {
    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            FigureFormat::Png => "png",
            FigureFormat::Svg => "svg",
            FigureFormat::Pdf => "pdf",
        }
    }
}

/// Where the outputs go.
#[derive(Debug, Clone)]
pub struct Layout {
    /// Folder of the figures.
    pub figures: PathBuf,
    /// Folder of the CSV files and summary.md.
    pub data: PathBuf,
    /// Figure formats (each figure is drawn once per format).
    pub formats: Vec<FigureFormat>,
}

impl Layout {
    /// The layout for `--out`; without it, target/grancasimir/reproduce (a folder of its own, not the
    /// committed records).
    pub fn new(out: Option<&Path>) -> Self {
        Self::new_default(out.or(Some(Path::new("target/grancasimir/reproduce"))))
    }

    /// The layout for the arguments: `--out DIR`, `--in-repository` (the committed figures/ and
    /// data/reproduce/), or the default of [`Layout::new`].
    pub fn of(args: &Args) -> Self {
        let mut layout = if args.in_repository {
            Self::new_default(None)
        } else {
            Self::new(args.out.as_deref())
        };
        if !args.format.is_empty() {
            layout.formats = args.format.clone();
        }
        layout
    }

    /// The files of figure `stem`, one per format, in the figures folder.
    pub fn figure_files(&self, stem: &str) -> Vec<PathBuf> {
        self.formats
            .iter()
            .map(|f| self.figures.join(format!("{stem}.{}", f.extension())))
            .collect()
    }

    fn new_default(out: Option<&Path>) -> Self {
        match out {
            Some(dir) => Layout {
                figures: dir.join("figures"),
                data: dir.join("data"),
                formats: vec![FigureFormat::Png, FigureFormat::Svg],
            },
            None => Layout {
                figures: PathBuf::from("figures"),
                data: PathBuf::from("data").join("reproduce"),
                formats: vec![FigureFormat::Png, FigureFormat::Svg],
            },
        }
    }
}

/// Sweep sizes (full run and `--quick`).
#[derive(Debug, Clone, Copy)]
pub struct Resolution {
    /// Points of F against phi (Fig. 1b).
    pub packing_fractions: usize,
    /// Points of F against D_AB (Fig. 2a).
    pub distances: usize,
    /// Points of F against T_0 (Fig. 2b).
    pub temperatures: usize,
    /// Box sides of Fig. 2c.
    pub box_sides: &'static [f64],
    /// Positions of C in Fig. 3c.
    pub ac_distances: usize,
    /// Longest chain of Fig. 4e.
    pub max_chain: usize,
    /// Phase-slice grid (nodes along x, along y) for Fig. 4b-d.
    pub phase_grid: (usize, usize),
    /// Force-field grid (nodes per side) for Fig. 5.
    pub field_grid: usize,
}

impl Resolution {
    /// The default (full) or `--quick` resolution.
    pub fn new(quick: bool) -> Self {
        if quick {
            Resolution {
                packing_fractions: 9,
                distances: 5,
                temperatures: 3,
                box_sides: &[100.0, 200.0, 400.0],
                ac_distances: 4,
                max_chain: 4,
                phase_grid: (8, 6),
                field_grid: 12,
            }
        } else {
            Resolution {
                packing_fractions: 61,
                distances: 31,
                temperatures: 9,
                box_sides: &[100.0, 150.0, 200.0, 300.0, 400.0, 500.0, 600.0, 800.0],
                ac_distances: 23,
                max_chain: 8,
                phase_grid: (80, 60),
                field_grid: 100,
            }
        }
    }
}

/// One line of the summary: a statement of SSW12, what the paper gives, and what we get.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    /// The statement (figure or table and the property).
    pub statement: String,
    /// SSW12's value or claim.
    pub paper: String,
    /// Our value.
    pub ours: String,
}

fn row(statement: &str, paper: &str, ours: String) -> SummaryRow {
    SummaryRow {
        statement: statement.to_string(),
        paper: paper.to_string(),
        ours,
    }
}

/// Everything `reproduce` produced.
#[derive(Debug, Clone, Default)]
pub struct ReproduceOutput {
    /// Summary rows, in figure order.
    pub summary: Vec<SummaryRow>,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// Parts not produced, with the reason.
    pub missing: Vec<String>,
    /// The line figures as drawn (file stem and panels), for checks of their legends and error bars.
    pub line_figures: Vec<(String, Vec<Panel>)>,
}

/// Draw the line figure `stem` in every format of `layout` and record it in `out`.
fn draw_lines(
    layout: &Layout,
    out: &mut ReproduceOutput,
    stem: &str,
    panels: Vec<Panel>,
    size: (u32, u32),
) -> anyhow::Result<()> {
    for path in layout.figure_files(stem) {
        render(&path, &panels, size)?;
        out.files.push(path);
    }
    out.line_figures.push((stem.to_string(), panels));
    Ok(())
}

/// Progress on a terminal only (stderr), silent otherwise.
struct Progress {
    bar: ProgressBar,
}

impl Progress {
    fn new(steps: u64) -> Self {
        let bar = if std::io::stderr().is_terminal() {
            let bar = ProgressBar::new(steps);
            if let Ok(style) =
                ProgressStyle::with_template("{elapsed:>4} [{bar:30}] {pos}/{len} {msg}")
            {
                bar.set_style(style);
            }
            bar
        } else {
            ProgressBar::hidden()
        };
        Progress { bar }
    }
    fn start(&self, what: &str) {
        self.bar.set_message(what.to_string());
    }
    fn done(&self) {
        self.bar.inc(1);
    }
}

/// Force unit of SSW12's Figs. 3-5 and Table 1.
const CENTI: f64 = 100.0;

/// Run `grancasimir reproduce`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let started = Instant::now();
    let output = execute(&args)?;
    let elapsed = started.elapsed().as_secs_f64();
    let text = summary_markdown(&output, elapsed, args.quick);
    let layout = Layout::of(&args);
    let summary_path = layout.data.join("summary.md");
    crate::io::folder::write_result(&summary_path, &text)?;
    print!("{text}");
    println!(
        "wrote {} files under {} and {} (and {})",
        output.files.len(),
        layout.figures.display(),
        layout.data.display(),
        summary_path.display()
    );
    Ok(())
}

/// Compute every figure and table, write them, and return the summary (without printing).
///
/// # Errors
/// A failed computation or an unwritable output folder.
pub fn execute(args: &Args) -> anyhow::Result<ReproduceOutput> {
    let layout = Layout::of(args);
    for dir in [&layout.figures, &layout.data] {
        std::fs::create_dir_all(dir).map_err(|e| crate::Error::io(dir, e))?;
    }
    let resolution = Resolution::new(args.quick);
    let mut out = ReproduceOutput::default();
    let progress = Progress::new(8);
    type Step = fn(&Layout, &Resolution, &mut ReproduceOutput) -> anyhow::Result<()>;
    let steps: [(&str, Step); 8] = [
        ("Fig. 1b: F against phi", figure_1b),
        ("phi_c of the reference pair and variants", transitions),
        ("Fig. 2: F against D_AB, T_0, L", figure_2),
        ("Fig. 3: triples", figure_3),
        ("Fig. 4a-d: phase slices", figure_4_phase),
        ("Fig. 4e: chains", figure_4e),
        ("Fig. 5 and Table 1: force fields", figure_5),
        ("done", |_, _, _| Ok(())),
    ];
    for (label, step) in steps {
        progress.start(label);
        step(&layout, &resolution, &mut out)?;
        progress.done();
    }
    progress.bar.finish_and_clear();
    Ok(out)
}

fn header(lines: &[&str]) -> Vec<String> {
    let mut h: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    h.push(format!("model: {}", paper_options().describe()));
    h.push("units: lengths in r, temperatures in T_0, forces in T_0/r; F_AB > 0 repulsion".into());
    h
}

/// The `validate` folders whose finished pair points are drawn beside the theory (Figs. 1b and 2a), read from
/// the folder `reproduce` runs in; a missing one leaves its points out, with a note in the summary.
pub const MD_PAIR_RUNS: [&str; 5] = [
    "data/validation/long-pair-0.24",
    "data/validation/long-pair-0.66",
    "data/validation/long-pair-0.24-d42",
    "data/validation/long-pair-0.24-d70",
    "data/validation/quick",
];

/// The `validate` folder of the long triple runs drawn on Fig. 3a-b.
pub const MD_TRIPLE_RUN: &str = "data/validation/long-triples-0.24";

fn note_missing(out: &mut ReproduceOutput, figure: &str, missing: &[String]) {
    for m in missing {
        out.missing.push(format!(
            "{figure}: the MD points of {m} (no such run here; run the validate plan that made it)"
        ));
    }
}

/// MD pair forces as measured points `(x, F T_0/T_s)` in units of 0.01 T_0/r with 1-sigma bars.
fn md_series(label: &str, points: impl Iterator<Item = (f64, (f64, f64))>, color: usize) -> Series {
    let (xy, errors): (Vec<(f64, f64)>, Vec<f64>) = points
        .map(|(x, (f, e))| ((x, CENTI * f), CENTI * e))
        .unzip();
    Series::measured(label, xy, errors, color)
}

/// The y extent of a panel's lines and marker centres (not of the error bars), padded by 6 %.
fn panel_extent(panel: &Panel) -> (f64, f64) {
    let (lo, hi) = panel.y_extent().unwrap_or((-1.0, 1.0));
    let pad = 0.06 * (hi - lo).max(1e-12);
    (lo - pad, hi + pad)
}

/// The recorded MD pair points as a CSV table.
fn write_md_pairs(path: &Path, what: &str, md: &[RecordedPair]) -> anyhow::Result<()> {
    let rows: Vec<Vec<String>> = md
        .iter()
        .map(|p| {
            let (f, e) = p.per_temperature();
            vec![
                p.phi.to_string(),
                p.distance.to_string(),
                p.force.0.to_string(),
                p.force.1.to_string(),
                p.temperature_ratio.to_string(),
                f.to_string(),
                e.to_string(),
                p.intervals.to_string(),
                p.source.clone(),
            ]
        })
        .collect();
    write_csv(
        path,
        &header(&[
            what,
            "f_md, f_md_error: measured F_AB (T_0/r, one standard error, block averaging); f_per_t, f_per_t_error: F_AB T_0/T_s, beside the theory at T = T_0",
        ]),
        &[
            "phi",
            "d",
            "f_md",
            "f_md_error",
            "t_s_over_t_0",
            "f_per_t",
            "f_per_t_error",
            "intervals",
            "source",
        ],
        &rows,
    )?;
    Ok(())
}

fn zero_line(x0: f64, x1: f64) -> Series {
    Series::new("", vec![(x0, 0.0), (x1, 0.0)], 6)
}

fn value_at(points: &[(f64, f64)], x: f64) -> Option<f64> {
    points.iter().find(|p| (p.0 - x).abs() < 1e-9).map(|p| p.1)
}

// ------------------------------------------------------------------------------------------------- Fig. 1b

fn figure_1b(layout: &Layout, res: &Resolution, out: &mut ReproduceOutput) -> anyhow::Result<()> {
    let mut phis = linear_points(0.10, 0.70, res.packing_fractions);
    for extra in [0.24, 0.54, 0.66] {
        if !phis.iter().any(|p| (p - extra).abs() < 1e-9) {
            phis.push(extra);
        }
    }
    phis.sort_by(f64::total_cmp);
    let curves = figure_1b_curves(&phis)?;
    let mut columns = vec!["phi".to_string()];
    columns.extend(curves.iter().map(|c| csv_name(&c.label)));
    let rows: Vec<Vec<f64>> = phis
        .iter()
        .enumerate()
        .map(|(i, &phi)| {
            let mut r = vec![phi];
            r.extend(curves.iter().map(|c| c.points[i].1));
            r
        })
        .collect();
    let csv = layout.data.join("fig1b-force-vs-phi.csv");
    let cols: Vec<&str> = columns.iter().map(String::as_str).collect();
    write_table(
        Some(&csv),
        &header(&[
            "SSW12 Fig. 1b: F_AB against phi; reference pair L = 200, R = 10, D_AB = 30, alpha = 0.8 unless the column says otherwise",
            "columns: f_<variant> in T_0/r",
        ]),
        &cols,
        &rows,
    )?;
    out.files.push(csv);
    let mut panel = Panel::new(
        "SSW12 Fig. 1b: pair force against packing fraction (L = 200 r, R = 10 r)",
        "packing fraction phi",
        "F_AB / (0.01 T_0/r)   (> 0 repulsion)",
    )
    .with_legend(LegendPosition::LowerLeft)
    .with_series(zero_line(0.10, 0.70));
    for (i, c) in curves.iter().enumerate() {
        let s = Series::new(c.label.clone(), scaled(&c.points, CENTI), i);
        panel = panel.with_series(if c.variant { s.dashed() } else { s });
    }
    // Our MD of the reference pair: the long runs and the quick sweep.
    let (md, missing) = best_pairs(&MD_PAIR_RUNS, |p| {
        (p.distance - 30.0).abs() < 1e-9
            && (p.alpha - 0.8).abs() < 1e-12
            && p.box_side == 200.0
            && p.radius == 10.0
    })?;
    note_missing(out, "Fig. 1b", &missing);
    let md_csv = layout.data.join("fig1b-md.csv");
    write_md_pairs(
        &md_csv,
        "SSW12 Fig. 1b, our MD: the reference pair (L = 200, R = 10, D_AB = 30, alpha = 0.8), finished points of the validate folders named in `source`",
        &md,
    )?;
    out.files.push(md_csv);
    let quick = |p: &&RecordedPair| p.source.ends_with("/quick");
    for (k, (label, pick)) in [("MD, long runs", false), ("MD, quick sweep", true)]
        .into_iter()
        .enumerate()
    {
        let chosen: Vec<&RecordedPair> = md.iter().filter(|p| quick(p) == pick).collect();
        if chosen.is_empty() {
            continue;
        }
        panel = panel.with_series(md_series(
            &format!("{label}, F T_0/T_s +- 1 sigma"),
            chosen.iter().map(|p| (p.phi, p.per_temperature())),
            MEASURED[k],
        ));
    }
    // The frame holds the curves and the MD means (error bars beyond it are clipped).
    let (lo, hi) = panel_extent(&panel);
    panel = panel.with_y_range(lo, hi);
    draw_lines(layout, out, "fig1b-force-vs-phi", vec![panel], (1100, 700))?;

    let reference = &curves[0].points;
    let f = |phi| value_at(reference, phi).unwrap_or(f64::NAN);
    let positive_below = reference.iter().filter(|p| p.0 < 0.50).all(|p| p.1 > 0.0);
    let negative_above = reference.iter().filter(|p| p.0 > 0.56).all(|p| p.1 < 0.0);
    out.summary.push(row(
        "Fig. 1b: sign pattern of F_AB (reference pair)",
        "repulsive below phi_c, attractive above",
        format!(
            "{} for phi <= 0.50, {} for phi >= 0.57 (F(0.24) = {:+.4}, F(0.54) = {:+.4})",
            if positive_below {
                "repulsive at every phi"
            } else {
                "NOT repulsive everywhere"
            },
            if negative_above {
                "attractive at every phi"
            } else {
                "NOT attractive everywhere"
            },
            f(0.24),
            f(0.54)
        ),
    ));
    out.summary.push(row(
        "Fig. 1b / text: F_0 at phi = 0.66 (reference pair)",
        "-0.023 T_0/r (simulation; Eq. (2) overestimates the magnitude)",
        format!(
            "{:+.4} T_0/r (full model), {:+.4} (small-k model)",
            f(0.66),
            curve_value(&curves, "small-k", 0.66)
        ),
    ));
    Ok(())
}

fn curve_value(curves: &[LabelledCurve], label_part: &str, x: f64) -> f64 {
    curves
        .iter()
        .find(|c| c.label.contains(label_part))
        .and_then(|c| value_at(&c.points, x))
        .unwrap_or(f64::NAN)
}

fn csv_name(label: &str) -> String {
    let lower = label.to_ascii_lowercase();
    if lower.starts_with("reference") {
        return "f_reference".into();
    }
    let mut name = String::from("f_");
    for ch in lower.chars() {
        if ch.is_ascii_alphanumeric() || ch == '.' {
            name.push(ch);
        } else if !name.ends_with('_') {
            name.push('_');
        }
    }
    name.trim_end_matches('_')
        .replace("_r", "")
        .replace("__", "_")
}

// ------------------------------------------------------------------------------------------------- phi_c

fn transitions(
    _layout: &Layout,
    _res: &Resolution,
    out: &mut ReproduceOutput,
) -> anyhow::Result<()> {
    let (lower, upper, tolerance) = (0.30, 0.70, 1e-4);
    let phi_c = |distance: f64, alpha: f64, options: ModelOptions| -> String {
        Configuration::reference_pair(200.0, 10.0, distance)
            .and_then(|c| {
                sign_change_packing_fraction(&c, alpha, &options, lower, upper, tolerance)
            })
            .map_or_else(
                |_| format!("none in [{lower}, {upper}]"),
                |v| format!("{v:.4}"),
            )
    };
    let full = paper_options();
    let small_k = ModelOptions {
        k_dependence: KDependence::SmallK,
        ..full
    };
    let kick = ModelOptions {
        kick_temperature_noise: true,
        ..full
    };
    out.summary.push(row(
        "phi_c of the reference pair (D_AB = 30, alpha = 0.8)",
        "~0.57 (simulation)",
        format!(
            "{} (full g_ex, default), {} (small-k G2/k^2), {} (full with kick-T noise)",
            phi_c(30.0, 0.8, full),
            phi_c(30.0, 0.8, small_k),
            phi_c(30.0, 0.8, kick)
        ),
    ));
    out.summary.push(row(
        "phi_c moves with D_AB and alpha (theory)",
        "yes (Fig. 4; no numbers given)",
        format!(
            "D_AB = 40: {}, 50: {}; alpha = 0.7: {}, 0.9: {} (full model; the small-k model has phi_c = 0.5707 for all)",
            phi_c(40.0, 0.8, full),
            phi_c(50.0, 0.8, full),
            phi_c(30.0, 0.7, full),
            phi_c(30.0, 0.9, full)
        ),
    ));
    Ok(())
}

// ------------------------------------------------------------------------------------------------- Fig. 2

fn figure_2(layout: &Layout, res: &Resolution, out: &mut ReproduceOutput) -> anyhow::Result<()> {
    let model = ReferencePairModel::reference(paper_options());
    let (phi, alpha) = (0.24, 0.8);
    let distances = linear_points(25.0, 100.0, res.distances);
    let by_distance = force_against_distance(&model, phi, alpha, &distances)?;
    let normal_model = ReferencePairModel::reference(ModelOptions::default());
    let by_distance_normal = force_against_distance(&normal_model, phi, alpha, &distances)?;
    let temperatures = linear_points(0.25, 2.0, res.temperatures.max(2));
    let by_temperature = force_against_temperature(&model, phi, alpha, 30.0, &temperatures)?;
    let fit = force_against_box_side(&model, phi, alpha, 30.0, res.box_sides)?;

    let base = header(&["SSW12 Fig. 2: reference pair (R = 10, alpha = 0.8) at phi = 0.24"]);
    let mut h = base.clone();
    h.push("Fig. 2a: L = 200, D_AB varied; f under the axis rule (SSW12's construction), f_normal under the default normal rule (T_0/r)".into());
    let csv_a = layout.data.join("fig2a-force-vs-distance.csv");
    let rows_a: Vec<Vec<f64>> = by_distance
        .iter()
        .zip(&by_distance_normal)
        .map(|(a, n)| vec![a.0, a.1, n.1])
        .collect();
    write_table(Some(&csv_a), &h, &["d", "f", "f_normal"], &rows_a)?;
    let (md, missing) = best_pairs(&MD_PAIR_RUNS, |p| {
        (p.phi - phi).abs() < 1e-9
            && (p.alpha - alpha).abs() < 1e-12
            && p.box_side == 200.0
            && p.radius == 10.0
    })?;
    note_missing(out, "Fig. 2a", &missing);
    let md_csv = layout.data.join("fig2a-md.csv");
    write_md_pairs(
        &md_csv,
        "SSW12 Fig. 2a, our MD: pairs at phi = 0.24 (L = 200, R = 10, alpha = 0.8) along x, finished points of the validate folders named in `source`",
        &md,
    )?;
    out.files.push(md_csv);
    let mut h = base.clone();
    h.push("Fig. 2b: L = 200, D_AB = 30, T_0 varied (units of the reference T_0); f_linear = F(T_0 = 1) T_0".into());
    let f1 = force_against_temperature(&model, phi, alpha, 30.0, &[1.0])?[0].1;
    let csv_b = layout.data.join("fig2b-force-vs-temperature.csv");
    let rows_b: Vec<Vec<f64>> = by_temperature
        .iter()
        .map(|&(t, f)| vec![t, f, f1 * t])
        .collect();
    write_table(Some(&csv_b), &h, &["t", "f", "f_linear"], &rows_b)?;
    let mut h = base;
    h.push(format!(
        "Fig. 2c: D_AB = 30, L varied; fit h(L) = a ln L + b with a = {}, b = {}, rms residual {}",
        fit.slope, fit.intercept, fit.rms_residual
    ));
    let csv_c = layout.data.join("fig2c-force-vs-box-side.csv");
    let rows_c: Vec<Vec<f64>> = fit
        .points
        .iter()
        .map(|&(l, f)| vec![l, f, fit.value(l), f - fit.value(l)])
        .collect();
    write_table(Some(&csv_c), &h, &["l", "f", "h", "residual"], &rows_c)?;
    out.files.extend([csv_a, csv_b, csv_c]);

    let (l_min, l_max) = (res.box_sides[0], res.box_sides[res.box_sides.len() - 1]);
    let fit_line: Vec<(f64, f64)> = linear_points(l_min, l_max, 50)
        .into_iter()
        .map(|l| (l, fit.value(l)))
        .collect();
    let panels = [
        Panel::new(
            "(a) F_AB against D_AB (L = 200 r)",
            "centre distance D_AB / r",
            "F_AB / (0.01 T_0/r)",
        )
        .with_series(zero_line(25.0, 100.0))
        .with_series(Series::new(
            "Eq. (2), axis rule (SSW12)",
            scaled(&by_distance, CENTI),
            0,
        ))
        .with_series(
            Series::new(
                "normal rule (default)",
                scaled(&by_distance_normal, CENTI),
                1,
            )
            .dashed(),
        )
        .with_series(md_series(
            "MD, F T_0/T_s +- 1 sigma",
            md.iter().map(|p| (p.distance, p.per_temperature())),
            MEASURED[0],
        )),
        Panel::new(
            "(b) F_AB against T_0 (D_AB = 30 r)",
            "temperature T_0 / T_0,ref",
            "F_AB / (0.01 T_0,ref/r)",
        )
        .with_legend(LegendPosition::UpperLeft)
        .with_series(Series::new("Eq. (2)", scaled(&by_temperature, CENTI), 0))
        .with_series(
            Series::new(
                "linear F(1) T_0",
                rows_b.iter().map(|r| (r[0], CENTI * r[2])).collect(),
                1,
            )
            .dashed(),
        ),
        Panel::new(
            "(c) F_AB against L (D_AB = 30 r)",
            "box side L / r",
            "F_AB / (0.01 T_0/r)",
        )
        .with_legend(LegendPosition::LowerRight)
        .with_series(Series::new("Eq. (2)", scaled(&fit.points, CENTI), 0))
        .with_series(
            Series::new(
                format!("h(L) = {:.4} ln L {:+.4}", fit.slope, fit.intercept),
                scaled(&fit_line, CENTI),
                1,
            )
            .dashed(),
        ),
        Panel::new(
            "(c, inset) deviation from h(L)",
            "box side L / r",
            "F_AB - h(L) / (1e-4 T_0/r)",
        )
        .with_series(zero_line(l_min, l_max))
        .with_series(
            Series::new(
                "F - h",
                rows_c.iter().map(|r| (r[0], 1e4 * r[3])).collect(),
                2,
            )
            .with_point_markers(),
        ),
    ];
    draw_lines(
        layout,
        out,
        "fig2-control-parameters",
        panels.to_vec(),
        (1800, 520),
    )?;

    let monotonic = by_distance
        .windows(2)
        .all(|w| w[1].1.abs() <= w[0].1.abs() + 1e-12);
    let first = by_distance.first().copied().unwrap_or((f64::NAN, f64::NAN));
    out.summary.push(row(
        "Fig. 2a: |F| falls with D_AB and vanishes at L/2 (phi = 0.24)",
        "yes",
        format!(
            "{}; F({}) = {:+.4}, |F(100)| = {:.0e}",
            if monotonic {
                "|F| falls monotonically"
            } else {
                "|F| NOT monotonic"
            },
            first.0,
            first.1,
            value_at(&by_distance, 100.0).unwrap_or(f64::NAN).abs()
        ),
    ));
    let worst = by_temperature
        .iter()
        .map(|&(t, f)| (f / (f1 * t) - 1.0).abs())
        .fold(0.0, f64::max);
    out.summary.push(row(
        "Fig. 2b: F proportional to T (phi = 0.24)",
        "linear",
        format!("F/T_0 constant to {worst:.1e} relative (F(T_0 = 1) = {f1:+.4})"),
    ));
    out.summary.push(row(
        "Fig. 2c: F = a ln L + b (phi = 0.24)",
        "good fit, a and b not given; the inset shows no systematic dependence",
        {
            let residuals: Vec<f64> = rows_c.iter().map(|r| r[3]).collect();
            let changes = residuals
                .windows(2)
                .filter(|w| (w[0] > 0.0) != (w[1] > 0.0))
                .count();
            let (lo, hi) = residuals
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| {
                    (a.min(r), b.max(r))
                });
            format!(
                "a = {:.4}, b = {:+.4} T_0/r, rms residual {:.1e} over L = {l_min}..{l_max}; the residual runs from \
                 {lo:+.1e} to {hi:+.1e} and changes sign {changes} times over {} box sides: {}",
                fit.slope,
                fit.intercept,
                fit.rms_residual,
                residuals.len(),
                if changes <= 2 && residuals.len() >= 5 {
                    "a smooth, systematic deviation from a ln L + b (not scatter), small against F"
                } else {
                    "no systematic trend"
                }
            )
        },
    ));
    Ok(())
}

fn scaled(points: &[(f64, f64)], factor: f64) -> Vec<(f64, f64)> {
    points.iter().map(|&(x, y)| (x, factor * y)).collect()
}

// ------------------------------------------------------------------------------------------------- Fig. 3

fn figure_3(layout: &Layout, res: &Resolution, out: &mut ReproduceOutput) -> anyhow::Result<()> {
    let ac = linear_points(30.0, 140.0, res.ac_distances);
    let mut ac = ac;
    if !ac.iter().any(|d| (d - 70.0).abs() < 1e-9) {
        ac.push(70.0);
        ac.sort_by(f64::total_cmp);
    }
    let t = triple_comparison(0.24, 0.8, &paper_options(), &ac)?;
    let y = &t.triple_y;
    let x = &t.triple_x;
    let f_ab = x.pairs[0].force;
    let terms: Vec<(&str, [f64; 2])> = vec![
        ("triple-y pair A-B", y.pairs[0].force),
        ("triple-y pair A-D", y.pairs[1].force),
        ("triple-y sum F_AB + F_AD", y.pair_sum),
        ("triple-y full F_A,BD", y.full),
        ("triple-x pair A-B", x.pairs[0].force),
        ("triple-x pair A-C", x.pairs[1].force),
        ("triple-x sum F_AB + F_AC", x.pair_sum),
        ("triple-x full F_A,BC", x.full),
    ];
    let rows: Vec<Vec<String>> = terms
        .iter()
        .map(|(name, f)| {
            vec![
                name.to_string(),
                f[0].to_string(),
                f[1].to_string(),
                f[0].hypot(f[1]).to_string(),
            ]
        })
        .collect();
    let mut h = header(&[
        "SSW12 Fig. 3a-b: forces on A at phi = 0.24, alpha = 0.8, L = 200, R = 10 (data/configs/triple-y.toml, triple-x.toml)",
        "f_x, f_y: Cartesian force ON A (T_0/r); pairs computed alone in the same box",
    ]);
    h.push(format!(
        "triple-y e = {}; triple-x e = {}",
        y.deviation, x.deviation
    ));
    let csv = layout.data.join("fig3ab-triples.csv");
    write_csv(&csv, &h, &["term", "f_x", "f_y", "f_abs"], &rows)?;
    out.files.push(csv);
    let sweep_rows: Vec<Vec<f64>> = t
        .sweep
        .iter()
        .map(|(d, r)| {
            vec![
                *d,
                r.full[0],
                r.full[1],
                r.pair_sum[0],
                r.pair_sum[1],
                r.pairs[0].force[0],
                r.deviation,
            ]
        })
        .collect();
    let csv = layout.data.join("fig3c-sweep-c.csv");
    write_table(
        Some(&csv),
        &header(&[
            "SSW12 Fig. 3c: C moved along x to the left of A, x_C = x_A - d_ac; force ON A (T_0/r)",
            "e = |F_AB + F_AC - F_A,BC| / |F_AB|",
        ]),
        &[
            "d_ac",
            "full_x",
            "full_y",
            "pair_sum_x",
            "pair_sum_y",
            "pair_ab_x",
            "e",
        ],
        &sweep_rows,
    )?;
    out.files.push(csv);

    // (a) the vectors on A, in units of 0.01 T_0/r.
    let arrow = |label: &str, f: [f64; 2], color: usize| {
        Series::new(
            label.to_string(),
            vec![(0.0, 0.0), (CENTI * f[0], CENTI * f[1])],
            color,
        )
        .arrow()
    };
    let panel_a = Panel::new(
        "(a) triple-y: force vectors on A",
        "f_x on A / (0.01 T_0/r)",
        "f_y on A / (0.01 T_0/r)",
    )
    .with_legend(LegendPosition::UpperRight)
    .with_series(arrow("F_AB (B alone)", y.pairs[0].force, 0))
    .with_series(arrow("F_AD (D alone)", y.pairs[1].force, 1))
    .with_series(arrow("F_A,BD (triple)", y.full, 6))
    .with_series(arrow("F_AB + F_AD", y.pair_sum, 2).dashed());
    // Our MD: the force on A in the long triple run and the vector sum of the long pair runs, as vectors with
    // 1-sigma bars at the tips (F T_0/T_s).
    let md_y = recorded_triple(Path::new(MD_TRIPLE_RUN), "triple-y-0.24")?;
    let md_x = recorded_triple(Path::new(MD_TRIPLE_RUN), "triple-x-0.24")?;
    if md_y.is_empty() || md_x.is_empty() {
        note_missing(out, "Fig. 3a-b", &[MD_TRIPLE_RUN.to_string()]);
    }
    let (md_pairs, missing_pairs) = best_pairs(&MD_PAIR_RUNS, |p| {
        (p.phi - 0.24).abs() < 1e-9 && (p.alpha - 0.8).abs() < 1e-12 && p.box_side == 200.0
    })?;
    note_missing(out, "Fig. 3a-b", &missing_pairs);
    let pair_at = |d: f64| {
        md_pairs
            .iter()
            .find(|p| (p.distance - d).abs() < 1e-6)
            .map(RecordedPair::per_temperature)
    };
    fn on_a(
        points: &[crate::validation::geometry::ForcePoint],
    ) -> Option<([f64; 2], [f64; 2], &crate::validation::geometry::ForcePoint)> {
        points.iter().find(|p| p.name() == "A").map(|p| {
            let t = p.temperature_ratio;
            (
                [p.force[0] / t, p.force[1] / t],
                [p.error[0] / t, p.error[1] / t],
                p,
            )
        })
    }
    let mut md_rows: Vec<Vec<String>> = Vec::new();
    let mut md_vector =
        |panel: Panel, label: &str, f: [f64; 2], e: [f64; 2], color: usize, source: &str| {
            md_rows.push(vec![
                label.to_string(),
                f[0].to_string(),
                f[1].to_string(),
                e[0].to_string(),
                e[1].to_string(),
                source.to_string(),
            ]);
            panel
                .with_series(arrow("", f, color))
                .with_series(Series::measured_xy(
                    label,
                    vec![(CENTI * f[0], CENTI * f[1])],
                    vec![[CENTI * e[0], CENTI * e[1]]],
                    color,
                ))
        };
    let mut panel_a = panel_a;
    if let Some((f, e, p)) = on_a(&md_y) {
        panel_a = md_vector(
            panel_a,
            "MD F_A,BD +- 1 sigma",
            f,
            e,
            MEASURED[0],
            &p.source,
        );
    }
    if let Some((f, e)) = pair_at(30.0) {
        // B at +x and D at +y of A, both at 30: the pair sum on A is (-F_AB, -F_AD).
        panel_a = md_vector(
            panel_a,
            "MD F_AB + F_AD",
            [-f, -f],
            [e, e],
            MEASURED[1],
            MD_PAIR_RUNS[0],
        );
    }
    // Round axis limits (half units) with a margin, so that the zero tick is exact and the legend has room.
    let extent = panel_a
        .series
        .iter()
        .flat_map(|s| s.segments.iter().flatten())
        .flat_map(|p| [p.0, p.1])
        .fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let limits = (
        (2.0 * extent.0).floor() / 2.0 - 0.5,
        (2.0 * extent.1).ceil() / 2.0 + 2.5,
    );
    panel_a.x_range = Some(limits);
    panel_a.y_range = Some(limits);
    // (b) repulsion along AB: -f_x on A.
    let neg = |i: usize| -> Vec<(f64, f64)> {
        sweep_rows.iter().map(|r| (r[0], -CENTI * r[i])).collect()
    };
    let panel_b = Panel::new(
        "(b) triple-x: force on A along -x against D_AC",
        "D_AC = x_A - x_C / r",
        "-f_x on A / (0.01 T_0/r)",
    )
    .with_legend(LegendPosition::LowerRight)
    .with_series(Series::new("F_A,BC (triple)", neg(1), 6))
    .with_series(Series::new("F_AB (B alone)", neg(5), 0).dashed())
    .with_series(Series::new("F_AB + F_AC", neg(3), 2).dashed());
    let mut panel_b = panel_b;
    if let Some((f, e, p)) = on_a(&md_x) {
        // C on the far side of A: its distance from A.
        let c = p.configuration.intruders().iter().find(|i| i.name == "C");
        let a = &p.configuration.intruders()[p.index];
        if let Some(c) = c {
            let d = (c.center[0] - a.center[0]).hypot(c.center[1] - a.center[1]);
            md_rows.push(vec![
                format!("MD F_A,BC at D_AC = {d}"),
                f[0].to_string(),
                f[1].to_string(),
                e[0].to_string(),
                e[1].to_string(),
                p.source.clone(),
            ]);
            panel_b = panel_b.with_series(md_series(
                "MD F_A,BC +- 1 sigma",
                std::iter::once((d, (-f[0], e[0]))),
                MEASURED[0],
            ));
            if let (Some(ab), Some(ac)) = (pair_at(30.0), pair_at(d)) {
                panel_b = panel_b.with_series(md_series(
                    "MD F_AB - F_AC",
                    std::iter::once((d, (ab.0 - ac.0, ab.1.hypot(ac.1)))),
                    MEASURED[1],
                ));
            }
        }
    }
    let md_csv = layout.data.join("fig3ab-md.csv");
    write_csv(
        &md_csv,
        &header(&[
            "SSW12 Fig. 3a-b, our MD at phi = 0.24: the force on A (F T_0/T_s, T_0/r) with one standard error per component",
        ]),
        &["term", "f_x", "f_y", "f_x_error", "f_y_error", "source"],
        &md_rows,
    )?;
    out.files.push(md_csv);
    let panel_c = Panel::new(
        "(c) nonadditivity e against D_AC",
        "D_AC / r",
        "e = |F_AB + F_AC - F_A,BC| / |F_AB|",
    )
    .with_legend(LegendPosition::UpperLeft)
    .with_series(Series::new(
        "e",
        sweep_rows.iter().map(|r| (r[0], r[6])).collect(),
        3,
    ));
    draw_lines(
        layout,
        out,
        "fig3-triples",
        vec![panel_a, panel_b, panel_c],
        (1650, 520),
    )?;

    let mismatch = (y.full[0] - y.pair_sum[0]).hypot(y.full[1] - y.pair_sum[1])
        / y.pair_sum[0].hypot(y.pair_sum[1]);
    out.summary.push(row(
        "Fig. 3a: triple-y F_A,BD ~ vector sum F_AB + F_AD (phi = 0.24)",
        "close to the vector sum",
        format!(
            "F_A,BD = ({:+.3}, {:+.3}), sum = ({:+.3}, {:+.3}) [0.01 T_0/r]; |difference|/|sum| = {:.3}",
            CENTI * y.full[0],
            CENTI * y.full[1],
            CENTI * y.pair_sum[0],
            CENTI * y.pair_sum[1],
            mismatch
        ),
    ));
    out.summary.push(row(
        "Fig. 3b: triple-x F_A,BC below F_AB (D_AC = 70, phi = 0.24)",
        "below: not additive",
        format!(
            "|F_A,BC| = {:.3} {} |F_AB| = {:.3} [0.01 T_0/r]; e = {:.3}",
            CENTI * x.full[0].hypot(x.full[1]),
            if x.full[0].abs() < f_ab[0].abs() {
                "<"
            } else {
                ">="
            },
            CENTI * f_ab[0].hypot(f_ab[1]),
            x.deviation
        ),
    ));
    let (e_min, e_max) = sweep_rows
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(r[6]), b.max(r[6]))
        });
    out.summary.push(row(
        "Fig. 3c: e against D_AC",
        "shown (mode coupling), no numbers in the text",
        format!("e from {e_min:.3} to {e_max:.3} over D_AC = 30..140"),
    ));
    Ok(())
}

// ------------------------------------------------------------------------------------------------- Fig. 4e

fn figure_4e(layout: &Layout, res: &Resolution, out: &mut ReproduceOutput) -> anyhow::Result<()> {
    let options = paper_options();
    let mut panels = Vec::new();
    let mut rows = Vec::new();
    let mut note = String::new();
    for box_side in [400.0, 500.0] {
        let chain: Vec<ChainPoint> = chain_curve(0.24, 0.8, &options, box_side, res.max_chain)?;
        let full: Vec<(f64, f64)> = chain
            .iter()
            .map(|p| (p.count as f64, -CENTI * p.force[0]))
            .collect();
        let sum: Vec<(f64, f64)> = chain
            .iter()
            .map(|p| (p.count as f64, -CENTI * p.pair_sum[0]))
            .collect();
        for p in &chain {
            rows.push(vec![
                box_side,
                p.count as f64,
                p.force[0],
                p.force[1],
                p.pair_sum[0],
                p.pair_sum[1],
            ]);
        }
        if let (Some(first), Some(last)) = (chain.first(), chain.last()) {
            note.push_str(&format!(
                "L = {box_side}: F_A = {:.3} (n = {}) .. {:.3} (n = {}), pairwise sum {:.3} .. {:.3}, |F - sum| {:.3} .. {:.3}; ",
                -CENTI * first.force[0],
                first.count,
                -CENTI * last.force[0],
                last.count,
                -CENTI * first.pair_sum[0],
                -CENTI * last.pair_sum[0],
                CENTI * (first.force[0] - first.pair_sum[0]).abs(),
                CENTI * (last.force[0] - last.pair_sum[0]).abs(),
            ));
        }
        panels.push(
            Panel::new(
                format!(
                    "(e{}) force on the end of a chain of n, L = {box_side} r",
                    if panels.is_empty() { "" } else { ", inset" }
                ),
                "number of intruders n",
                "-f_x on end intruder A / (0.01 T_0/r)",
            )
            .with_legend(LegendPosition::UpperLeft)
            .with_series(Series::new("Eq. (2), full chain", full, 0).with_point_markers())
            .with_series(
                Series::new("pairwise sum", sum, 1)
                    .dashed()
                    .with_point_markers(),
            ),
        );
    }
    let csv = layout.data.join("fig4e-chain.csv");
    write_table(
        Some(&csv),
        &header(&[
            "SSW12 Fig. 4e: chains of n intruders (R = 10, spacing 30) on y = L/2 at phi = 0.24, alpha = 0.8",
            "force ON the end intruder A (leftmost) and the sum of its pair forces (T_0/r)",
        ]),
        &["l", "n", "force_x", "force_y", "pair_sum_x", "pair_sum_y"],
        &rows,
    )?;
    out.files.push(csv);
    draw_lines(layout, out, "fig4e-chain", panels.to_vec(), (1300, 520))?;
    out.summary.push(row(
        "Fig. 4e: chain force against n, deviation from the pairwise sum grows with n",
        "deviation grows with n",
        format!("{} [0.01 T_0/r]", note.trim_end_matches("; ")),
    ));
    Ok(())
}

// ------------------------------------------------------------------------------------------------- Fig. 4a-d

fn phase_args(
    plane: Plane,
    fixed: (Parameter, f64),
    others: Vec<f64>,
    grid: (usize, usize),
    name: &str,
    layout: &Layout,
) -> phase::Args {
    phase::Args {
        plane,
        fixed: Some(phase::Fixed {
            parameter: fixed.0,
            value: fixed.1,
        }),
        grid: Some(phase::GridSize {
            nx: grid.0,
            ny: grid.1,
        }),
        others: Some(others),
        out: Some(layout.data.join(name)),
        plot: layout.figure_files(name),
        model: phase::PhaseModelFlags {
            geometry: Some(GeometryRule::Axis),
            ..Default::default()
        },
        ..Default::default()
    }
}

fn first_branch_at(points: &[InterfacePoint], y: f64) -> String {
    points
        .iter()
        .find(|p| p.branch == 0 && (p.y - y).abs() < 1e-9)
        .map_or_else(|| "none".to_string(), |p| format!("{:.4}", p.x))
}

/// Fig. 4a-d through `cli::phase::execute`: the phi-d slice at alpha = 0.8 (dashed alpha = 0.7, 0.9) with the
/// interface surface, the phi-alpha slice at D_AB = 30 (dashed D_AB = 40, 50), the d-alpha slice at phi = 0.54
/// (dashed phi = 0.50, 0.60), and the surface drawn as phi_c against D_AB for several alpha.
fn figure_4_phase(
    layout: &Layout,
    res: &Resolution,
    out: &mut ReproduceOutput,
) -> anyhow::Result<()> {
    let grid = res.phase_grid;
    let mut b_args = phase_args(
        Plane::PhiD,
        (Parameter::Alpha, 0.8),
        vec![0.7, 0.9],
        grid,
        "fig4b-phi-d",
        layout,
    );
    b_args.surface = true;
    let b = phase::execute(&b_args)?;
    let c = phase::execute(&phase_args(
        Plane::PhiAlpha,
        (Parameter::D, 30.0),
        vec![40.0, 50.0],
        grid,
        "fig4c-phi-alpha",
        layout,
    ))?;
    let d = phase::execute(&phase_args(
        Plane::DAlpha,
        (Parameter::Phi, 0.54),
        vec![0.50, 0.60],
        grid,
        "fig4d-d-alpha",
        layout,
    ))?;
    for o in [&b, &c, &d] {
        out.files.extend(o.files.iter().cloned());
    }
    // Fig. 4a: the interface surface as a family of curves phi_c(D_AB), one per alpha.
    let mut panel = Panel::new(
        "(a) interface surface F_AB = 0: phi_c against D_AB for several alpha",
        "centre distance D_AB / r",
        "packing fraction phi_c",
    )
    .with_legend(LegendPosition::LowerRight);
    for (i, (alpha, points)) in b.surface.iter().enumerate() {
        let mut curve: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.branch == 0)
            .map(|p| (p.y, p.x))
            .collect();
        curve.sort_by(|a, b| a.0.total_cmp(&b.0));
        // A curve of one node (the interface only just enters the slice) is drawn as a marker.
        match curve.len() {
            0 => {}
            1 => {
                panel = panel.with_series(
                    Series::new(format!("alpha = {alpha} (one node)"), curve, i).markers(),
                )
            }
            _ => panel = panel.with_series(Series::new(format!("alpha = {alpha}"), curve, i)),
        }
    }
    if !panel.series.is_empty() {
        draw_lines(
            layout,
            out,
            "fig4a-interface-surface",
            vec![panel],
            (1000, 650),
        )?;
    } else {
        out.missing
            .push("Fig. 4a: the interface surface has no points on this grid".into());
    }
    let i = &c.slice.interface;
    out.summary.push(row(
        "Fig. 4c: interface phi_c(alpha) at D_AB = 30 (phase slice)",
        "the transition moves with alpha",
        format!(
            "alpha = 0.6: {}, 0.7: {}, 0.8: {}, 0.9: {} (theory.md 7.5: 0.479, 0.497, 0.551, none)",
            first_branch_at(i, 0.6),
            first_branch_at(i, 0.7),
            first_branch_at(i, 0.8),
            first_branch_at(i, 0.9)
        ),
    ));
    let i = &b.slice.interface;
    out.summary.push(row(
        "Fig. 4b: interface phi_c(D_AB) at alpha = 0.8 (phase slice)",
        "the transition moves with D_AB",
        format!(
            "D_AB = 30: {}, 40: {}, 50: {}, 70: {}, 90: {} (theory.md 7.5: 0.551, 0.616, 0.631, 0.634, 0.632)",
            first_branch_at(i, 30.0),
            first_branch_at(i, 40.0),
            first_branch_at(i, 50.0),
            first_branch_at(i, 70.0),
            first_branch_at(i, 90.0)
        ),
    ));
    let attractive = |s: &crate::theory::maps::phase::PhaseSlice| {
        let all: Vec<f64> = s.forces.iter().flatten().copied().collect();
        all.iter().filter(|f| **f < 0.0).count() as f64 / all.len().max(1) as f64
    };
    out.summary.push(row(
        "Fig. 4d: d-alpha slice at phi = 0.54",
        "near the transition zone",
        format!(
            "attractive fraction of the grid {:.2}; interface points {}",
            attractive(&d.slice),
            d.slice.interface.len()
        ),
    ));
    Ok(())
}

// ------------------------------------------------------------------------------------------------- Fig. 5

/// The square configuration file for `field`: data/configs/square.toml when run from the repository, else a copy
/// written into the data folder (same intruders, [`square_configuration`]).
fn square_config_path(layout: &Layout) -> anyhow::Result<PathBuf> {
    let repository = PathBuf::from(field::DEFAULT_CONFIG);
    if repository.is_file() {
        return Ok(repository);
    }
    let square = square_configuration()?;
    let mut text = format!(
        "# The square of data/configs/square.toml (written by grancasimir reproduce).\nphi = 0.24\nalpha = 0.8\nbox_side = {}\n",
        square.box_side()
    );
    for i in square.intruders() {
        text.push_str(&format!(
            "\n[[intruder]]\nname = \"{}\"\nx = {}\ny = {}\nradius = {}\n",
            i.name, i.center[0], i.center[1], i.radius
        ));
    }
    let path = layout.data.join("square.toml");
    crate::io::folder::write_result(&path, &text)?;
    Ok(path)
}

/// Fig. 5 and Table 1 through `cli::field::execute`: the square at phi = 0.24 and 0.54 (default window, ring of
/// trajectory starts and the default points A-D of `field`).
fn figure_5(layout: &Layout, res: &Resolution, out: &mut ReproduceOutput) -> anyhow::Result<()> {
    let config = square_config_path(layout)?;
    for rule in GeometryRule::ALL {
        for phi in [0.24, 0.54] {
            let name = format!("fig5-field-phi{phi}-{}", rule.name());
            // The frames rule costs about 100 times the normal rule per force (an angular average of chord
            // constructions): a coarser grid keeps `reproduce` within its time.
            let nodes = if rule == GeometryRule::Frames {
                (res.field_grid / 4).max(8)
            } else {
                res.field_grid
            };
            let mut args = field::Args {
                config: config.clone(),
                test_radius: TEST_RADIUS,
                exclusion_factor: EXCLUSION_FACTOR,
                grid: Some(phase::GridSize {
                    nx: nodes,
                    ny: nodes,
                }),
                out: Some(layout.data.join(&name)),
                plot: layout.figure_files(&name),
                ..Default::default()
            };
            args.flags.phi = Some(phi);
            args.flags.switches.geometry = Some(rule);
            if res.field_grid < 40 {
                args.seeds = 3;
            } else if rule == GeometryRule::Frames {
                args.seeds = 5;
            }
            let f = field::execute(&args)?;
            out.files.extend(f.files.iter().cloned());
            let count =
                |kind: EquilibriumKind| f.map.equilibria.iter().filter(|e| e.kind == kind).count();
            let largest = f
                .map
                .forces
                .iter()
                .flatten()
                .flatten()
                .map(|v| v[0].hypot(v[1]))
                .fold(0.0, f64::max);
            out.summary.push(row(
                &format!(
                    "Fig. 5 ({}, {} rule): force field of the square at phi = {phi}",
                    if phi < 0.3 { "left" } else { "right" },
                    rule.name()
                ),
                if phi < 0.3 {
                    "entirely repulsive; fewer equilibrium points"
                } else {
                    "attractive subdomains around the fixed intruders; more equilibrium points"
                },
                format!(
                    "attractive fraction {:.3}, near-zero fraction {:.3} (|F| < 1e-3 median); equilibria: {} stable, {} unstable, {} saddle, {} degenerate; max |F| = {:.2} [0.01 T_0/r]",
                    f.map.attractive_fraction,
                    f.map.near_zero_fraction(),
                    count(EquilibriumKind::Stable),
                    count(EquilibriumKind::Unstable),
                    count(EquilibriumKind::Saddle),
                    count(EquilibriumKind::Degenerate),
                    CENTI * largest
                ),
            ));
        }
    }
    write_table_1(layout, out)
}

// ------------------------------------------------------------------------------------------------- Table 1

/// Test-intruder radius of Fig. 5 and Table 1 (r): the same as the fixed intruders.
pub const TEST_RADIUS: f64 = 10.0;
/// Exclusion zone of Fig. 5 and Table 1: centre distance below `1.5 (R_fixed + R_test)` = 3R.
pub const EXCLUSION_FACTOR: f64 = 1.5;

/// Folder of the MD runs of the square with a test intruder at each Table 1 point (`square-A` ... `square-D`),
/// read when present (never simulated here).
pub const TABLE_1_MD: &str = "data/validation/geometry-0.24";

/// One row of Table 1 (long format): `|F|` and `theta` of the force on the test intruder at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Table1Row {
    /// Packing fraction.
    pub phi: f64,
    /// `ssw12-sim`, `ssw12-theory`, a geometry rule's name, or `md`.
    pub source: String,
    /// Point label (A-D).
    pub point: String,
    /// Position of the point (r; NaN for SSW12's rows, whose points are not given).
    pub position: [f64; 2],
    /// `|F|` (0.01 T_0/r) and its standard error (NaN where there is none).
    pub magnitude: (f64, f64),
    /// `theta = atan2(F_y, F_x)` (degrees) and its standard error.
    pub angle: (f64, f64),
    /// MD intervals (0 for the theory).
    pub intervals: usize,
}

/// SSW12's Table 1 (|F| in 0.01 T_0/r, theta in degrees, points A-D).
const SSW12_TABLE_1: [(f64, &str, [f64; 4], [f64; 4]); 4] = [
    (
        0.24,
        "ssw12-sim",
        [1.0, 2.2, 3.4, 3.7],
        [13.0, 92.0, 51.0, 44.0],
    ),
    (
        0.24,
        "ssw12-theory",
        [1.17, 2.52, 3.97, 4.32],
        [7.0, 90.0, 60.0, 45.0],
    ),
    (
        0.54,
        "ssw12-sim",
        [0.2, 0.2, 0.2, 0.0],
        [19.0, 88.0, -32.0, f64::NAN],
    ),
    (
        0.54,
        "ssw12-theory",
        [0.24, 0.26, 0.25, 0.02],
        [28.0, 90.0, -24.0, 225.0],
    ),
];

/// Table 1: SSW12's rows, ours under every geometry rule at phi = 0.24 and 0.54 at the `field` default points,
/// and the MD rows of [`TABLE_1_MD`] where those runs exist (the force on the test intruder `T`, theory at the
/// run's `T_s` is not applied to the table: MD in T_0/r as measured).
fn write_table_1(layout: &Layout, out: &mut ReproduceOutput) -> anyhow::Result<()> {
    let square = square_configuration()?;
    let (centre, s) = field::centroid_and_extent(&square);
    let points: Vec<(String, [f64; 2])> = field::default_points(centre, s)
        .into_iter()
        .enumerate()
        .map(|(i, p)| (field::point_name(i), p))
        .collect();
    let mut rows: Vec<Table1Row> = Vec::new();
    for (phi, source, magnitude, angle) in SSW12_TABLE_1 {
        for (k, (label, _)) in points.iter().enumerate() {
            rows.push(Table1Row {
                phi,
                source: source.into(),
                point: label.clone(),
                position: [f64::NAN; 2],
                magnitude: (magnitude[k], f64::NAN),
                angle: (angle[k], f64::NAN),
                intervals: 0,
            });
        }
    }
    for phi in [0.24, 0.54] {
        for rule in GeometryRule::ALL {
            let options = ModelOptions {
                geometry: rule,
                ..ModelOptions::default()
            };
            let forces = test_point_forces(
                &square,
                phi,
                0.8,
                &options,
                TEST_RADIUS,
                EXCLUSION_FACTOR,
                &points,
            )?;
            for f in forces {
                rows.push(Table1Row {
                    phi,
                    source: rule.name().into(),
                    point: f.label.clone(),
                    position: f.position,
                    magnitude: (CENTI * f.magnitude(), f64::NAN),
                    angle: (f.angle_degrees(), f64::NAN),
                    intervals: 0,
                });
            }
        }
    }
    let mut missing = Vec::new();
    for (label, position) in &points {
        let dir = Path::new(TABLE_1_MD).join(format!("square-{label}"));
        match crate::validation::geometry::md_folder_points(&dir) {
            Ok(md) => {
                let Some(t) = md.iter().find(|p| {
                    let c = p.configuration.intruders()[p.index].center;
                    (c[0] - position[0]).hypot(c[1] - position[1]) < 1e-9
                }) else {
                    missing.push(format!("{} (no intruder at the point)", dir.display()));
                    continue;
                };
                let [fx, fy] = t.force;
                let [ex, ey] = t.error;
                let m = fx.hypot(fy);
                // Linear error propagation of |F| and atan2(F_y, F_x).
                let dm = ((fx * ex).powi(2) + (fy * ey).powi(2)).sqrt() / m;
                let da = ((fy * ex).powi(2) + (fx * ey).powi(2)).sqrt() / (m * m);
                rows.push(Table1Row {
                    phi: t.phi,
                    source: "md".into(),
                    point: label.clone(),
                    position: *position,
                    magnitude: (CENTI * m, CENTI * dm),
                    angle: (fy.atan2(fx).to_degrees(), da.to_degrees()),
                    intervals: t.intervals,
                });
            }
            Err(_) => missing.push(dir.display().to_string()),
        }
    }
    let columns = [
        "phi",
        "source",
        "point",
        "x",
        "y",
        "f_abs",
        "f_abs_error",
        "theta_deg",
        "theta_error_deg",
        "intervals",
    ];
    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.phi.to_string(),
                r.source.clone(),
                r.point.clone(),
                r.position[0].to_string(),
                r.position[1].to_string(),
                r.magnitude.0.to_string(),
                r.magnitude.1.to_string(),
                r.angle.0.to_string(),
                r.angle.1.to_string(),
                r.intervals.to_string(),
            ]
        })
        .collect();
    let position_line = points
        .iter()
        .map(|(l, p)| format!("{l} = ({}, {})", p[0], p[1]))
        .collect::<Vec<_>>()
        .join(", ");
    let h = header(&[
        "SSW12 Table 1: |F| (f_abs, units 0.01 T_0/r) and theta = atan2(F_y, F_x) (degrees) of the force on a test intruder; one row per state point, source and point",
        "square of four fixed intruders R = 10 at (70|130, 70|130), L = 200 (data/configs/square.toml); test intruder R = 10; excluded below 3R",
        &format!("our points: {position_line} (generic positions); SSW12 do not give their square or their points (x, y NaN), so only the pattern compares"),
        "sources: ssw12-sim, ssw12-theory (the paper), normal, frames, axis (our theory under each geometry rule, docs/theory.md 6.5, at T_0), md (our MD, data/validation/geometry-0.24/square-<point>, block standard errors, in T_0/r as measured at T_s)",
    ]);
    let csv = layout.data.join("table1.csv");
    write_csv(&csv, &h, &columns, &cells)?;
    out.files.push(csv);
    if !missing.is_empty() {
        out.summary.push(row(
            "Table 1 MD rows",
            "simulation rows S",
            format!("left out, no MD run: {}", missing.join(", ")),
        ));
    }
    let format_rule = |phi: f64, source: &str| -> String {
        rows.iter()
            .filter(|r| r.phi == phi && r.source == source)
            .map(|r| {
                if r.magnitude.1.is_finite() {
                    format!(
                        "{} {:.2}+-{:.2} at {:.0}+-{:.0}",
                        r.point, r.magnitude.0, r.magnitude.1, r.angle.0, r.angle.1
                    )
                } else {
                    format!("{} {:.2} at {:.0}", r.point, r.magnitude.0, r.angle.0)
                }
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    for phi in [0.24, 0.54] {
        for source in ["normal", "frames", "axis", "md"] {
            let text = format_rule(phi, source);
            if text.is_empty() {
                continue;
            }
            out.summary.push(row(
                &format!("Table 1, phi = {phi}, {source} (|F| in 0.01 T_0/r at theta degrees)"),
                &format_rule(
                    phi,
                    if source == "md" {
                        "ssw12-sim"
                    } else {
                        "ssw12-theory"
                    },
                ),
                text,
            ));
        }
    }
    Ok(())
}

// ------------------------------------------------------------------------------------------------- summary

/// The summary as Markdown: a table of statement / SSW12 / ours, then what is missing and the run time.
pub fn summary_markdown(output: &ReproduceOutput, seconds: f64, quick: bool) -> String {
    let mut text = String::from("# grancasimir reproduce: our theory beside SSW12\n\n");
    text.push_str(&format!(
        "Model: {}. Units: forces in T_0/r unless stated. Reference pair L = 200 r, R = 10 r, D_AB = 30 r, alpha = 0.8.{}\n\n",
        paper_options().describe(),
        if quick { " QUICK RUN (coarse sweeps)." } else { "" }
    ));
    text.push_str("| statement | SSW12 | ours |\n|---|---|---|\n");
    for r in &output.summary {
        let cell = |t: &str| t.replace('|', "\\|");
        text.push_str(&format!(
            "| {} | {} | {} |\n",
            cell(&r.statement),
            cell(&r.paper),
            cell(&r.ours)
        ));
    }
    text.push_str(
        "\nNotes:\n\
         * SSW12's numbers are simulation values unless marked theory; their Eq. (2) is said to overestimate |F|.\n\
         * Figures 1-4 use SSW12's own chord construction, the `axis` geometry rule (docs/theory.md section 6.5); \
         Fig. 1b adds the rotation-covariant rules `normal` (the toolkit's default) and `frames`, and Fig. 5 and \
         Table 1 are drawn under every rule. Under `axis` an intruder acts on another only when their horizontal or \
         vertical strips overlap (the triple on the y axis is then exactly the vector sum, and a test intruder feels \
         a force along x or y or none); under `normal` and `frames` forces point in every direction.\n\
         * SSW12 give neither the square of Fig. 5 nor the points A-D of Table 1: ours are data/configs/square.toml \
         and the default points of `field`, so only the pattern of Table 1 compares.\n\
         * Figs. 1b, 2a and 3a-b carry our recorded MD (read from data/validation, never simulated here; F T_0/T_s \
         with one standard error; the runs in fig1b-md.csv, fig2a-md.csv and fig3ab-md.csv, docs/figures.md), Table 1 \
         its MD rows (data/validation/geometry-0.24).\n",
    );
    if !output.missing.is_empty() {
        text.push_str("\nNot produced:\n");
        for m in &output.missing {
            text.push_str(&format!("* {m}\n"));
        }
    }
    text.push_str(&format!("\nComputed in {seconds:.1} s.\n"));
    text
}
