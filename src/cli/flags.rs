//! Flags shared by several commands (the model switches, the state-point overrides, the fluid flags), each
//! turned once into the settings of [`crate::study`], and the progress bar the studies report to.

use crate::study::model::{ModelOverrides, ModelSwitches};
use crate::study::progress::Progress;
use crate::study::state::FluidSettings;
use crate::theory::{
    EquationOfStateModel, GeometryRule, KDependence, MeanFreePath, Normalisation, TransportModel,
};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;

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
    /// Equation of state: henderson (default, SSW12's) or luding (accurate to 0.3 % up to phi = 0.66;
    /// docs/theory.md 2.1).
    #[arg(long, value_enum)]
    pub eos: Option<EquationOfStateModel>,
    /// Transport-coefficient set: elastic-enskog (default), garzo-montanero (dilute driven) or
    /// garzo-chamorro-vega-reyes (dense driven; docs/theory.md 3.4).
    #[arg(long, value_enum)]
    pub transport: Option<TransportModel>,
    /// Couple the driven transport sets' density-gradient heat flux q = -mu grad n into the hydrodynamics
    /// (docs/theory.md 3.4; default off; no effect with elastic-enskog, whose mu is zero).
    #[arg(long)]
    pub density_heat_flux: bool,
}

impl ModelSwitchFlags {
    /// The switches of the study layer.
    pub fn switches(&self) -> ModelSwitches {
        ModelSwitches {
            model: self.model,
            normalisation: self.normalisation,
            no_subtract_equilibrium: self.no_subtract_equilibrium,
            kick_t_noise: self.kick_t_noise,
            mean_free_path: self.mean_free_path,
            geometry: self.geometry,
            eos: self.eos,
            transport: self.transport,
            density_heat_flux: self.density_heat_flux,
        }
    }
}

/// State-point and model flags shared by `force`, `nonadditivity` and `field`; each overrides the configuration
/// file.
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

impl ModelFlags {
    /// The overrides of the study layer.
    pub fn overrides(&self) -> ModelOverrides {
        ModelOverrides {
            phi: self.phi,
            alpha: self.alpha,
            temperature: self.temperature,
            switches: self.switches.switches(),
        }
    }
}

/// State-point (except phi) and model flags shared by `state` and `structure`. Flags override `--config`.
#[derive(Debug, Clone, clap::Args)]
pub struct FluidFlags {
    /// Restitution coefficient alpha, 0 < alpha <= 1 [default 0.8].
    #[arg(long)]
    pub alpha: Option<f64>,
    /// Driving strength xi (units T^{3/4} m^{-3/4} r^{-1/2}); T_0 follows from energy balance (section 2).
    #[arg(long, conflicts_with = "temperature")]
    pub xi: Option<f64>,
    /// Mean-field temperature T_0 (sets the temperature unit) [default 1].
    #[arg(long)]
    pub temperature: Option<f64>,
    /// Small-disk radius r [default 1].
    #[arg(long)]
    pub radius: Option<f64>,
    /// TOML configuration file (keys phi, alpha, radius, xi, temperature, k, k_min, k_max, points and a `[model]` table).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Include the kick noise in the temperature equation (docs/theory.md section 4.2; default off).
    #[arg(long)]
    pub kick_t_noise: bool,
    /// Mean-free-path definition for the cutoff r* = max(2r, l).
    #[arg(long, value_enum)]
    pub mean_free_path: Option<MeanFreePath>,
    /// Transport-coefficient set: elastic-enskog (default), garzo-montanero (dilute driven) or
    /// garzo-chamorro-vega-reyes (dense driven; docs/theory.md 3.4).
    #[arg(long, value_enum)]
    pub transport: Option<TransportModel>,
    /// Couple the driven transport sets' density-gradient heat flux q = -mu grad n into the hydrodynamics
    /// (docs/theory.md 3.4; default off; no effect with elastic-enskog, whose mu is zero).
    #[arg(long)]
    pub density_heat_flux: bool,
    /// Apply the Sonine correction (1 + 3 a_2/16) to the cooling rate (default off).
    #[arg(long)]
    pub sonine: bool,
    /// Equation of state: henderson (default, SSW12's) or luding (accurate to 0.3 % up to phi = 0.66;
    /// docs/theory.md 2.1).
    #[arg(long, value_enum)]
    pub eos: Option<EquationOfStateModel>,
}

impl FluidFlags {
    /// The fluid settings of the study layer.
    pub fn settings(&self) -> FluidSettings {
        FluidSettings {
            alpha: self.alpha,
            xi: self.xi,
            temperature: self.temperature,
            radius: self.radius,
            config: self.config.clone(),
            kick_t_noise: self.kick_t_noise,
            mean_free_path: self.mean_free_path,
            transport: self.transport,
            sonine: self.sonine,
            eos: self.eos,
            density_heat_flux: self.density_heat_flux,
        }
    }
}

/// The output folder of a command that writes result files (`force`, `nonadditivity`, `structure`, `phase`,
/// `field`): docs/configuration.md, "Output folders". A command that flattens these flags defines the group
/// [`WRITTEN`] of the flags that name what it writes (`--out`, and `--plot` where it draws figures), one of which
/// `--force` needs.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct OutputFolderFlags {
    /// Output folder for the CSV files (created if missing; an existing non-empty folder is used only with
    /// --force).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write into an existing non-empty --out folder: only files that grancasimir wrote (first line `# grancasimir`)
    /// are replaced; any other file of the same name stops the command before it computes. Where the command
    /// draws figures, also replace existing --plot files.
    #[arg(long, requires = WRITTEN)]
    pub force: bool,
}

/// The group of the flags that name what a command writes (`--out`, `--plot`), one of which `--force` needs.
pub const WRITTEN: &str = "written";

impl OutputFolderFlags {
    /// Check the folder and create it, before any work, for the files `names` that the command will write in it;
    /// `None` without `--out`.
    ///
    /// # Errors
    /// The folder may not be used ([`crate::io::folder::prepare_output_dir`]).
    pub fn prepare(&self, names: &[String]) -> crate::Result<Option<PathBuf>> {
        let Some(dir) = &self.out else {
            return Ok(None);
        };
        crate::io::folder::prepare_output_dir(dir, self.force, names)?;
        Ok(Some(dir.clone()))
    }
}

/// Check every figure path, before any work (and before the `--out` folder of `output` is made): it names a
/// format that can be drawn (.png, .svg, .pdf), its folder exists (or is the `--out` folder) and it is not a
/// folder, and a file already there is replaced only with `--force`.
///
/// # Errors
/// The first path that fails, naming `--plot` ([`crate::io::folder::check_output_file`]).
pub fn check_plot_paths<'a>(
    paths: impl IntoIterator<Item = &'a PathBuf>,
    output: &OutputFolderFlags,
) -> crate::Result<()> {
    for path in paths {
        crate::plot::format_of(path)?;
        crate::io::folder::check_output_file(
            "--plot",
            path,
            output.out.as_deref(),
            crate::io::folder::Existing::Replace {
                force: output.force,
                own: None,
            },
        )?;
    }
    Ok(())
}

/// How a command prints its result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum OutputFormat {
    /// A table for reading (default).
    #[default]
    Text,
    /// CSV on standard output (`#` provenance lines, then one header and the rows).
    Csv,
    /// JSON on standard output.
    Json,
}

/// The flat `(name, value)` pairs of a JSON object of numbers (nested objects joined with `.`), for the
/// long-format CSV of `--format csv`.
pub fn flatten_numbers(prefix: &str, value: &serde_json::Value, out: &mut Vec<(String, f64)>) {
    match value {
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                let name = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten_numbers(&name, v, out);
            }
        }
        serde_json::Value::Number(n) => {
            out.push((prefix.to_string(), n.as_f64().unwrap_or(f64::NAN)))
        }
        serde_json::Value::Null => out.push((prefix.to_string(), f64::NAN)),
        _ => {}
    }
}

/// Set by `--quiet`: no progress bars.
pub static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether progress bars may be drawn: standard error is a terminal and `--quiet` was not given.
pub fn progress_shown() -> bool {
    std::io::stderr().is_terminal() && !QUIET.load(std::sync::atomic::Ordering::Relaxed)
}

/// A progress bar on standard error when it is a terminal (and `--quiet` was not given), nothing otherwise.
#[derive(Debug)]
pub struct TerminalProgress {
    bar: Mutex<Option<ProgressBar>>,
    shown: bool,
}

impl TerminalProgress {
    /// A bar if standard error is a terminal.
    pub fn new() -> Self {
        TerminalProgress {
            bar: Mutex::new(None),
            shown: progress_shown(),
        }
    }

    fn with(&self, f: impl FnOnce(&ProgressBar)) {
        if let Ok(bar) = self.bar.lock() {
            if let Some(bar) = bar.as_ref() {
                f(bar);
            }
        }
    }
}

impl Default for TerminalProgress {
    fn default() -> Self {
        Self::new()
    }
}

impl Progress for TerminalProgress {
    fn begin(&self, what: &str, total: u64) {
        if !self.shown {
            return;
        }
        let bar = ProgressBar::new(total);
        if let Ok(style) =
            ProgressStyle::with_template("{elapsed:>4} [{bar:30}] {pos}/{len} {msg} (eta {eta})")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(what.to_string());
        if let Ok(mut slot) = self.bar.lock() {
            *slot = Some(bar);
        }
    }
    fn note(&self, what: &str) {
        self.with(|bar| bar.set_message(what.to_string()));
    }
    fn advance(&self, steps: u64) {
        self.with(|bar| bar.inc(steps));
    }
    fn end(&self) {
        if let Ok(mut slot) = self.bar.lock() {
            if let Some(bar) = slot.take() {
                bar.finish_and_clear();
            }
        }
    }
}
