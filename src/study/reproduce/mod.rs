//! `reproduce`, the main job: every theory figure and table of SSW12 (Figs. 1b, 2a-c, 3, 4a-e, 5 and the theory
//! rows of Table 1) as figures and CSV data, and a summary that sets our values beside the paper's statements
//! (written to `summary.md`).
//!
//! One file per figure or table: [`fig1`] (Fig. 1b), [`phi_c`] (the transitions of the reference pair), [`fig2`],
//! [`fig3`], [`fig4`] (the phase slices of Fig. 4a-d), [`fig4e`] (chains), [`fig5`] (force fields), [`table1`],
//! and [`summary`] (the Markdown). Each computes named rows, writes its CSV and figures, and appends its
//! statements to the summary.
//!
//! Layout: figures in `figures/` and data in `data/reproduce/` with `in_repository`; with `out = DIR`, in
//! `DIR/figures` and `DIR/data`; by default under target/grancasimir/reproduce. `quick` uses coarse sweeps
//! (seconds; for tests and a first look).

pub mod fig1;
pub mod fig2;
pub mod fig3;
pub mod fig4;
pub mod fig4e;
pub mod fig5;
pub mod phi_c;
pub mod summary;
pub mod table1;

pub use summary::summary_markdown;

use crate::plot::lines::{render, Panel, Series};
use crate::study::parse::Named;
use crate::study::progress::{Progress, Silent};
use crate::theory::maps::curves::paper_options;
use crate::validation::recorded::RecordedPair;
use std::path::{Path, PathBuf};

/// Settings of `reproduce`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReproduceSettings {
    /// Output folder: figures in DIR/figures, CSV and summary.md in DIR/data [default:
    /// target/grancasimir/reproduce].
    pub out: Option<PathBuf>,
    /// Write into the repository's committed records: figures/ and data/reproduce/ of the current folder.
    pub in_repository: bool,
    /// Reuse an existing, non-empty `out` folder that `reproduce` wrote (its marker file); without it such a
    /// folder is refused. The default folder is reused without it.
    pub force: bool,
    /// Coarse sweeps and grids (a few seconds; for tests and a first look).
    pub quick: bool,
    /// Figure formats [default: png, svg].
    pub format: Vec<FigureFormat>,
}

/// A figure file format of `reproduce`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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

impl Named for FigureFormat {
    const ALL: &'static [Self] = &[FigureFormat::Png, FigureFormat::Svg, FigureFormat::Pdf];
    fn name(self) -> &'static str {
        self.extension()
    }
}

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
    pub fn of(settings: &ReproduceSettings) -> Self {
        let mut layout = if settings.in_repository {
            Self::new_default(None)
        } else {
            Self::new(settings.out.as_deref())
        };
        if !settings.format.is_empty() {
            layout.formats = settings.format.clone();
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

pub(crate) fn row(statement: &str, paper: &str, ours: String) -> SummaryRow {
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
pub(crate) fn draw_lines(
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

/// Force unit of SSW12's Figs. 3-5 and Table 1.
pub(crate) const CENTI: f64 = 100.0;

/// One step of `reproduce`: a figure or table, computed, written and summarised.
type Step = fn(&Layout, &Resolution, &mut ReproduceOutput) -> anyhow::Result<()>;

/// The steps in order, with their labels.
const STEPS: [(&str, Step); 8] = [
    ("Fig. 1b: F against phi", fig1::figure_1b),
    (
        "phi_c of the reference pair and variants",
        phi_c::transitions,
    ),
    ("Fig. 2: F against D_AB, T_0, L", fig2::figure_2),
    ("Fig. 3: triples", fig3::figure_3),
    ("Fig. 4a-d: phase slices", fig4::figure_4_phase),
    ("Fig. 4e: chains", fig4e::figure_4e),
    ("Fig. 5 and Table 1: force fields", fig5::figure_5),
    ("done", |_, _, _| Ok(())),
];

/// Compute every figure and table, write them, and return the summary, silently.
///
/// # Errors
/// A failed computation or an unwritable output folder.
pub fn execute(settings: &ReproduceSettings) -> anyhow::Result<ReproduceOutput> {
    execute_with(settings, &Silent)
}

/// As [`execute`], reporting each step to `progress`.
///
/// # Errors
/// As [`execute`].
pub fn execute_with(
    settings: &ReproduceSettings,
    progress: &dyn Progress,
) -> anyhow::Result<ReproduceOutput> {
    let layout = Layout::of(settings);
    if let (Some(dir), false) = (&settings.out, settings.in_repository) {
        crate::io::folder::prepare_marked_dir(dir, settings.force, "reproduce")?;
    }
    for dir in [&layout.figures, &layout.data] {
        crate::io::fs::create_dir_all(dir)?;
    }
    let resolution = Resolution::new(settings.quick);
    let mut out = ReproduceOutput::default();
    progress.begin("reproduce", STEPS.len() as u64);
    for (label, step) in STEPS {
        progress.note(label);
        if let Err(e) = step(&layout, &resolution, &mut out) {
            progress.end();
            return Err(e);
        }
        progress.advance(1);
    }
    progress.end();
    Ok(out)
}

/// Write the summary text to `summary.md` in the data folder of `settings`; the path written.
///
/// # Errors
/// The file cannot be written.
pub fn write_summary(settings: &ReproduceSettings, text: &str) -> crate::Result<PathBuf> {
    let path = Layout::of(settings).data.join("summary.md");
    crate::io::folder::write_result(&path, text)?;
    Ok(path)
}

pub(crate) fn header(lines: &[&str]) -> Vec<String> {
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

pub(crate) fn note_missing(out: &mut ReproduceOutput, figure: &str, missing: &[String]) {
    for m in missing {
        out.missing.push(format!(
            "{figure}: the MD points of {m} (no such run here; run the validate plan that made it)"
        ));
    }
}

/// MD pair forces as measured points `(x, F T_0/T_s)` in units of 0.01 T_0/r with 1-sigma bars.
pub(crate) fn md_series(
    label: &str,
    points: impl Iterator<Item = (f64, (f64, f64))>,
    color: usize,
) -> Series {
    let (xy, errors): (Vec<(f64, f64)>, Vec<f64>) = points
        .map(|(x, (f, e))| ((x, CENTI * f), CENTI * e))
        .unzip();
    Series::measured(label, xy, errors, color)
}

/// The y extent of a panel's lines and marker centres (not of the error bars), padded by 6 %.
pub(crate) fn panel_extent(panel: &Panel) -> (f64, f64) {
    let (lo, hi) = panel.y_extent().unwrap_or((-1.0, 1.0));
    let pad = 0.06 * (hi - lo).max(1e-12);
    (lo - pad, hi + pad)
}

/// The recorded MD pair points as a CSV table.
pub(crate) fn write_md_pairs(path: &Path, what: &str, md: &[RecordedPair]) -> anyhow::Result<()> {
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
    crate::study::model::write_csv(
        Some(path),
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

pub(crate) fn zero_line(x0: f64, x1: f64) -> Series {
    Series::new("", vec![(x0, 0.0), (x1, 0.0)], 6)
}

pub(crate) fn value_at(points: &[(f64, f64)], x: f64) -> Option<f64> {
    points.iter().find(|p| (p.0 - x).abs() < 1e-9).map(|p| p.1)
}

/// `points` with every y multiplied by `factor`.
pub(crate) fn scaled(points: &[(f64, f64)], factor: f64) -> Vec<(f64, f64)> {
    points.iter().map(|&(x, y)| (x, factor * y)).collect()
}

/// Test-intruder radius of Fig. 5 and Table 1 (r): the same as the fixed intruders.
pub const TEST_RADIUS: f64 = 10.0;
/// Exclusion zone of Fig. 5 and Table 1: centre distance below `1.5 (R_fixed + R_test)` = 3R.
pub const EXCLUSION_FACTOR: f64 = 1.5;
