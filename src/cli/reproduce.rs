//! The `reproduce` command, the main job: every theory figure and table of SSW12 as figures and CSV data, and a
//! summary beside the paper's statements, printed and written to `summary.md` ([`crate::study::reproduce`]).

use crate::cli::flags::TerminalProgress;
use crate::study::reproduce::{
    self as study, execute_with, summary_markdown, write_summary, Layout, ReproduceSettings,
};
use std::path::PathBuf;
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
    /// Reuse an existing, non-empty --out folder that `reproduce` wrote (a folder without its marker file is
    /// refused, so a user's folder is never written into).
    #[arg(long, requires = "out")]
    pub force: bool,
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

impl From<FigureFormat> for study::FigureFormat {
    fn from(format: FigureFormat) -> Self {
        match format {
            FigureFormat::Png => study::FigureFormat::Png,
            FigureFormat::Svg => study::FigureFormat::Svg,
            FigureFormat::Pdf => study::FigureFormat::Pdf,
        }
    }
}

impl Args {
    /// The settings of the study.
    pub fn settings(&self) -> ReproduceSettings {
        ReproduceSettings {
            out: self.out.clone(),
            in_repository: self.in_repository,
            force: self.force,
            quick: self.quick,
            format: self.format.iter().map(|&f| f.into()).collect(),
        }
    }
}

/// Run `grancasimir reproduce`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let settings = args.settings();
    let started = Instant::now();
    let output = execute_with(&settings, &TerminalProgress::new())?;
    let elapsed = started.elapsed().as_secs_f64();
    let text = summary_markdown(&output, elapsed, settings.quick);
    let summary_path = write_summary(&settings, &text)?;
    let layout = Layout::of(&settings);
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
