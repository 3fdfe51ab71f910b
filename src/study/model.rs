//! The model of the force-based studies (`force`, `nonadditivity`, `phase`, `field`): the model switches, the
//! state-point overrides of a configuration file, and everything a force computation needs once they are
//! resolved (docs/theory.md sections 6.3 and 6.5).

use crate::config::{ConfigFile, StateOverrides};
use crate::theory::casimir::PressureTable;
use crate::theory::{
    DrivenFluid, EquationOfStateModel, GeometryRule, KDependence, MeanFreePath, ModelOptions,
    Normalisation, TransportModel,
};
use crate::{Configuration, Error, StatePoint};
use anyhow::Context;
use std::path::Path;

/// The sentence stating both sign conventions, printed and written into every CSV header.
pub const CONVENTIONS: &str = "f_x, f_y: Cartesian force ON each intruder along +x/+y (T_0/r); \
     F_AB = -(f_A . e_AB), e_AB the unit vector from A to B, is SSW12's pair force: F_AB > 0 repulsion, F_AB < 0 \
     attraction";

/// Model switches of the force-based studies; each one given overrides the configuration file's `[model]` (or
/// the defaults).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ModelSwitches {
    /// k dependence of the integrand: full g_ex(k) (default) or the leading G2/k^2 (docs/theory.md 9.4).
    pub model: Option<KDependence>,
    /// Normalisation of Eq. (2): physical (default, 1/pi^2) or literal (as printed; docs/theory.md 9.1).
    pub normalisation: Option<Normalisation>,
    /// Keep the local-equilibrium plateau g_eq in g (docs/theory.md 9.2; default: subtract it).
    pub no_subtract_equilibrium: bool,
    /// Include the kick noise in the temperature equation (docs/theory.md 9.3; default off).
    pub kick_t_noise: bool,
    /// Mean free path in the cutoff r* = max(2r, l).
    pub mean_free_path: Option<MeanFreePath>,
    /// Geometry rule of the force (docs/theory.md 6.5).
    pub geometry: Option<GeometryRule>,
    /// Equation of state (docs/theory.md 2.1).
    pub eos: Option<EquationOfStateModel>,
    /// Transport-coefficient set (docs/theory.md 3.2 and 3.4).
    pub transport: Option<TransportModel>,
    /// Couple the density-gradient heat flux of the transport set (docs/theory.md 3.4; default off).
    pub density_heat_flux: bool,
}

impl ModelSwitches {
    /// `options` with the given switches applied.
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
        if let Some(eos) = self.eos {
            options.equation_of_state = eos;
        }
        if let Some(transport) = self.transport {
            options.transport = transport;
        }
        if self.density_heat_flux {
            options.density_heat_flux = true;
        }
        options
    }

    /// The defaults with the given switches applied.
    pub fn options(&self) -> ModelOptions {
        self.apply(ModelOptions::default())
    }

    /// The switches that give `options` (whose Sonine switch is the default).
    pub fn of(options: &ModelOptions) -> Self {
        ModelSwitches {
            model: Some(options.k_dependence),
            normalisation: Some(options.normalisation),
            no_subtract_equilibrium: !options.subtract_equilibrium,
            kick_t_noise: options.kick_temperature_noise,
            mean_free_path: Some(options.mean_free_path),
            geometry: Some(options.geometry),
            eos: Some(options.equation_of_state),
            transport: Some(options.transport),
            density_heat_flux: options.density_heat_flux,
        }
    }
}

/// State-point overrides and model switches of a force-based study; each one given overrides the configuration
/// file.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ModelOverrides {
    /// Packing fraction phi of the small disks (overrides the file's `phi`).
    pub phi: Option<f64>,
    /// Restitution coefficient alpha (overrides the file's `alpha`).
    pub alpha: Option<f64>,
    /// Mean-field temperature T_0 (default 1; forces are proportional to it).
    pub temperature: Option<f64>,
    /// Model switches.
    pub switches: ModelSwitches,
}

impl ModelOverrides {
    /// Load `path`, apply the overrides, validate, and tabulate `p_f`.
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

/// The geometry of the configuration file `file` read from `path`, as the force-based studies require it: a box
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

/// Everything a force computation needs, resolved from a file and overrides.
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

impl Resolved {
    /// Build the driven fluid of `point` and `options` and tabulate `p_f` for the box of `configuration`: what
    /// [`ModelOverrides::resolve`] does once the file is read (the entry point for a configuration held in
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

    /// `#` header lines: the configuration file `source`, state point, model, box, cutoff, conventions, warnings.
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

/// Write `#` header lines (after the provenance lines), a CSV header and string rows to `out` (standard output
/// for `None`).
///
/// # Errors
/// The file cannot be written.
pub fn write_csv(
    out: Option<&Path>,
    header_lines: &[String],
    columns: &[&str],
    rows: &[Vec<String>],
) -> crate::Result<()> {
    crate::io::csv_out::write_text_table(out, header_lines, columns, rows)
}

/// The index of the intruder named `name`, given as `flag` (`--target`, `--sweep-x`).
///
/// # Errors
/// No intruder of that name (the message lists the names of the configuration).
pub fn intruder_index(
    configuration: &Configuration,
    flag: &str,
    name: &str,
) -> anyhow::Result<usize> {
    configuration.index_of(name).with_context(|| {
        let names: Vec<&str> = configuration
            .intruders()
            .iter()
            .map(|i| i.name.as_str())
            .collect();
        format!(
            "{flag} {name}: no intruder of that name (the configuration has {})",
            names.join(", ")
        )
    })
}
