//! `grancasimir._grancasimir`: the Python bindings of the `grancasimir` library (pyo3 + rust-numpy).
//!
//! Every computation and every check is the library's: the bindings only convert arguments and results, build the
//! same argument structures the command line builds (so that ranges are checked by the same code and errors carry
//! the same text), and release the GIL while the library works. Library errors become `ValueError` (`OSError`,
//! or its `FileNotFoundError`, for a file that cannot be read or written) with the message the command line
//! prints after `error: `.
//!
//! Units (the library's reduced units): lengths in the small-disk radius r, temperatures in T_0, forces in T_0/r,
//! 2D pressures in T_0/r^2, wavenumbers in 1/r, MD time in r sqrt(m/T_0).

use grancasimir::config::{ConfigFile, StateOverrides};
use grancasimir::md::{IntervalRecord, KickSchedule, Simulation};
use grancasimir::study::md as md_study;
use grancasimir::study::model::{ModelOverrides, ModelSwitches, Resolved};
use grancasimir::study::parse::{self, Named};
use grancasimir::study::progress::Silent;
use grancasimir::study::structure::{self as structure_study, StructureRow};
use grancasimir::study::{field, phase};
use grancasimir::theory::casimir::{self, IntruderForce, PressureTable};
use grancasimir::theory::maps::phase::{InterfacePoint, Plane};
use grancasimir::theory::{
    DrivenFluid, EquationOfStateModel, GeometryRule, KDependence, MeanFreePath, ModelOptions,
    Normalisation, TransportModel,
};
use grancasimir::{Configuration, Error, Intruder, StatePoint};
use numpy::ndarray::{Array2, Array3};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

// ------------------------------------------------------------------------------------------------ errors

/// A library error as a Python exception: `OSError` (`FileNotFoundError` for a missing file) for a file that
/// cannot be read or written, `ValueError` for everything else, with the library's message.
fn lib_err(e: Error) -> PyErr {
    match &e {
        Error::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(e.to_string())
        }
        Error::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// An error of the command-line layer (with context) as a Python exception, with the text the binary prints after
/// `error: ` ([`grancasimir::study::error_chain`]).
fn any_err(e: anyhow::Error) -> PyErr {
    let text = grancasimir::study::error_chain(&e);
    let io_kind = e.chain().find_map(|c| match c.downcast_ref::<Error>() {
        Some(Error::Io { source, .. }) => Some(source.kind()),
        _ => c.downcast_ref::<std::io::Error>().map(|s| s.kind()),
    });
    match io_kind {
        Some(std::io::ErrorKind::NotFound) => PyFileNotFoundError::new_err(text),
        Some(_) => PyOSError::new_err(text),
        None => PyValueError::new_err(text),
    }
}

/// A value of one of the MD enums, by the name the command line uses (their `clap::ValueEnum` implementations live in
/// the command line, `cli/values.rs`).
fn parse_enum<T: clap::ValueEnum>(name: &str, value: &str) -> PyResult<T> {
    T::from_str(value, false).map_err(|_| {
        let names: Vec<String> = T::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value())
            .map(|p| p.get_name().to_string())
            .collect();
        lib_err(Error::invalid(
            name,
            format!("`{value}` is not one of {}", names.join(", ")),
        ))
    })
}

/// A value of one of the library's or the study layer's enums, by the name the command line and the TOML files
/// use ([`Named`]).
fn parse_named<T: Named>(name: &str, value: &str) -> PyResult<T> {
    T::from_name(value).ok_or_else(|| {
        lib_err(Error::invalid(
            name,
            format!("`{value}` is not one of {}", T::names()),
        ))
    })
}

/// A command-line parser's message (`--grid`, `--phi-range`, ...) as an error naming the parameter.
fn parse_err(name: &str) -> impl Fn(String) -> PyErr + '_ {
    move |message| lib_err(Error::invalid(name, message))
}

// ------------------------------------------------------------------------------------------------ StatePoint

/// A validated state point of the driven fluid (docs/theory.md section 2).
///
/// StatePoint(phi, alpha=0.8, *, xi=None, temperature=None, radius=None)
///
/// phi: packing fraction of the small disks, 0 < phi < 0.9069; alpha: restitution, 0 < alpha <= 1; the driving
/// is given either as the noise strength xi or as the mean-field temperature T_0 (default T_0 = 1, which sets the
/// temperature unit); radius: small-disk radius r (default 1, the length unit). The same checks and messages as
/// `grancasimir state` (ValueError naming the parameter, its value and the valid range).
#[pyclass(name = "StatePoint", module = "grancasimir", frozen, from_py_object)]
#[derive(Clone)]
struct PyStatePoint {
    point: StatePoint,
}

fn state_point_of(
    file: &ConfigFile,
    phi: Option<f64>,
    alpha: Option<f64>,
    xi: Option<f64>,
    temperature: Option<f64>,
    radius: Option<f64>,
    default_alpha: Option<f64>,
) -> PyResult<StatePoint> {
    file.state_point(
        StateOverrides {
            phi,
            alpha,
            radius,
            xi,
            temperature,
        },
        (None, default_alpha),
    )
    .map_err(lib_err)
}

#[pymethods]
impl PyStatePoint {
    #[new]
    #[pyo3(signature = (phi, alpha = 0.8, *, xi = None, temperature = None, radius = None))]
    fn new(
        phi: f64,
        alpha: f64,
        xi: Option<f64>,
        temperature: Option<f64>,
        radius: Option<f64>,
    ) -> PyResult<Self> {
        let point = state_point_of(
            &ConfigFile::default(),
            Some(phi),
            Some(alpha),
            xi,
            temperature,
            radius,
            None,
        )?;
        Ok(PyStatePoint { point })
    }
    /// Packing fraction phi (dimensionless).
    #[getter]
    fn phi(&self) -> f64 {
        self.point.packing_fraction()
    }
    /// Restitution coefficient alpha (dimensionless).
    #[getter]
    fn alpha(&self) -> f64 {
        self.point.restitution()
    }
    /// Small-disk radius r (length).
    #[getter]
    fn radius(&self) -> f64 {
        self.point.disk_radius()
    }
    /// Small-disk mass m.
    #[getter]
    fn mass(&self) -> f64 {
        self.point.disk_mass()
    }
    /// Mean-field steady temperature T_0 (given, or from xi by the energy balance).
    #[getter]
    fn temperature(&self) -> f64 {
        self.point.mean_field_temperature()
    }
    /// Driving strength xi (given, or the xi that holds T_0; 0 at alpha = 1).
    #[getter]
    fn xi(&self) -> f64 {
        self.point.driving_strength()
    }
    /// Number density n = phi / (pi r^2) (1/r^2).
    #[getter]
    fn number_density(&self) -> f64 {
        self.point.number_density()
    }
    /// Henderson contact value chi of the pair correlation.
    #[getter]
    fn contact_value(&self) -> f64 {
        self.point.contact_value()
    }
    /// Warnings that do not stop a computation (phi above the fluid branch).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.point.warnings()
    }
    fn __repr__(&self) -> String {
        format!(
            "StatePoint(phi={:?}, alpha={:?}, temperature={:?}, radius={:?})",
            self.point.packing_fraction(),
            self.point.restitution(),
            self.point.mean_field_temperature(),
            self.point.disk_radius()
        )
    }
}

// ------------------------------------------------------------------------------------------------ Model

/// The model switches of the theory (docs/theory.md section 9), with the command line's defaults.
///
/// Model(model="full", normalisation="physical", subtract_equilibrium=True, kick_t_noise=False,
///       mean_free_path="mean-speed", transport="elastic-enskog", sonine=False, geometry="normal",
///       eos="henderson", density_heat_flux=False)
///
/// * model: "full" (g_ex(k), default) or "small-k" (only G2/k^2);
/// * normalisation: "physical" (d^2k/(2 pi)^2, default) or "literal" (Eq. (2) as printed, pi^2 times larger);
/// * subtract_equilibrium: subtract the local-equilibrium plateau g_eq (default True; `--no-subtract-equilibrium`);
/// * kick_t_noise: kick noise in the temperature equation (default False; `--kick-t-noise`);
/// * mean_free_path: "mean-speed" (default) or "thermal-speed", in the cutoff r* = max(2r, l);
/// * transport: "elastic-enskog" (default), "garzo-montanero" (dilute, white-noise driven) or
///   "garzo-chamorro-vega-reyes" (dense, white-noise driven; docs/theory.md 3.4; `--transport`);
/// * sonine: the Sonine correction of the cooling rate (default False; `--sonine`);
/// * eos: the equation of state, "henderson" (default, SSW12's) or "luding" (docs/theory.md 2.1; `--eos`);
/// * geometry: how pressure becomes a force on several intruders (docs/theory.md 6.5): "normal" (default,
///   pressure along each surface normal), "frames" (SSW12's chords averaged over orientations) or "axis"
///   (SSW12's chords along x and y: the paper's Eq. (2) and every reference value of section 7);
/// * density_heat_flux: couple the driven transport sets' density-gradient heat flux q = -mu grad n (default
///   False; docs/theory.md 3.4; `--density-heat-flux`).
#[pyclass(name = "Model", module = "grancasimir", frozen, from_py_object)]
#[derive(Clone)]
struct PyModel {
    options: ModelOptions,
}

#[pymethods]
impl PyModel {
    #[new]
    #[pyo3(signature = (model = "full", normalisation = "physical", subtract_equilibrium = true,
        kick_t_noise = false, mean_free_path = "mean-speed", transport = "elastic-enskog", sonine = false,
        geometry = "normal", eos = "henderson", density_heat_flux = false))]
    fn new(
        model: &str,
        normalisation: &str,
        subtract_equilibrium: bool,
        kick_t_noise: bool,
        mean_free_path: &str,
        transport: &str,
        sonine: bool,
        geometry: &str,
        eos: &str,
        density_heat_flux: bool,
    ) -> PyResult<Self> {
        Ok(PyModel {
            options: ModelOptions {
                k_dependence: parse_named::<KDependence>("model", model)?,
                normalisation: parse_named::<Normalisation>("normalisation", normalisation)?,
                subtract_equilibrium,
                kick_temperature_noise: kick_t_noise,
                mean_free_path: parse_named::<MeanFreePath>("mean-free-path", mean_free_path)?,
                transport: parse_named::<TransportModel>("transport", transport)?,
                sonine_correction: sonine,
                geometry: parse_named::<GeometryRule>("geometry", geometry)?,
                equation_of_state: parse_named::<EquationOfStateModel>("eos", eos)?,
                density_heat_flux,
            },
        })
    }
    /// Equation of state: "henderson" (default) or "luding" (docs/theory.md 2.1).
    #[getter]
    fn eos(&self) -> String {
        self.options.equation_of_state.name().to_string()
    }
    /// k dependence of the integrand: "full" or "small-k".
    #[getter]
    fn model(&self) -> String {
        self.options.k_dependence.name().to_string()
    }
    /// Normalisation of Eq. (2): "physical" or "literal".
    #[getter]
    fn normalisation(&self) -> String {
        self.options.normalisation.name().to_string()
    }
    /// Whether the local-equilibrium plateau g_eq is subtracted.
    #[getter]
    fn subtract_equilibrium(&self) -> bool {
        self.options.subtract_equilibrium
    }
    /// Whether the kick noise enters the temperature equation.
    #[getter]
    fn kick_t_noise(&self) -> bool {
        self.options.kick_temperature_noise
    }
    /// Mean-free-path definition: "mean-speed" or "thermal-speed".
    #[getter]
    fn mean_free_path(&self) -> String {
        self.options.mean_free_path.name().to_string()
    }
    /// Transport-coefficient set: "elastic-enskog".
    #[getter]
    fn transport(&self) -> String {
        self.options.transport.name().to_string()
    }
    /// Whether the Sonine correction of the cooling rate is on.
    #[getter]
    fn sonine(&self) -> bool {
        self.options.sonine_correction
    }
    /// Whether the density-gradient heat flux of the transport set is coupled.
    #[getter]
    fn density_heat_flux(&self) -> bool {
        self.options.density_heat_flux
    }
    /// Geometry rule: "normal", "frames" or "axis".
    #[getter]
    fn geometry(&self) -> String {
        self.options.geometry.name().to_string()
    }
    /// The same model with another geometry rule.
    fn with_geometry(&self, geometry: &str) -> PyResult<Self> {
        let mut options = self.options;
        options.geometry = parse_named::<GeometryRule>("geometry", geometry)?;
        Ok(PyModel { options })
    }
    /// One line describing the switches, as in the `# model:` header lines of the CSV files.
    fn describe(&self) -> String {
        self.options.describe()
    }
    fn __eq__(&self, other: &Self) -> bool {
        self.options == other.options
    }
    fn __repr__(&self) -> String {
        format!(
            "Model(model={:?}, normalisation={:?}, subtract_equilibrium={}, kick_t_noise={}, \
             mean_free_path={:?}, transport={:?}, sonine={}, geometry={:?}, eos={:?}, \
             density_heat_flux={})",
            self.model(),
            self.normalisation(),
            py_bool(self.options.subtract_equilibrium),
            py_bool(self.options.kick_temperature_noise),
            self.mean_free_path(),
            self.transport(),
            py_bool(self.options.sonine_correction),
            self.geometry(),
            self.eos(),
            py_bool(self.options.density_heat_flux)
        )
    }
}

fn py_bool(b: bool) -> &'static str {
    if b {
        "True"
    } else {
        "False"
    }
}

/// The switches `model` (or `base`) with the `geometry` rule, if given, replacing its rule.
fn options_of(
    model: Option<PyModel>,
    geometry: Option<&str>,
    base: ModelOptions,
) -> PyResult<ModelOptions> {
    let mut options = model.map_or(base, |m| m.options);
    if let Some(g) = geometry {
        options.geometry = parse_named::<GeometryRule>("geometry", g)?;
    }
    Ok(options)
}

// ------------------------------------------------------------------------------------------------ state, structure

/// The state point from a `phi` that may be a StatePoint, or a number with the other keywords.
fn point_argument(
    phi: &Bound<'_, PyAny>,
    alpha: Option<f64>,
    xi: Option<f64>,
    temperature: Option<f64>,
    radius: Option<f64>,
) -> PyResult<StatePoint> {
    if let Ok(p) = phi.cast::<PyStatePoint>() {
        return Ok(p.get().point);
    }
    let value: f64 = phi.extract()?;
    state_point_of(
        &ConfigFile::default(),
        Some(value),
        alpha,
        xi,
        temperature,
        radius,
        Some(structure_default_alpha()),
    )
}

fn structure_default_alpha() -> f64 {
    grancasimir::study::state::DEFAULT_RESTITUTION
}

/// The homogeneous driven state of one state point (docs/theory.md sections 2-5, the table of
/// `grancasimir state`), as a dict of floats.
///
/// `phi` may also be a StatePoint (then alpha, xi, temperature and radius are not used). Keys (reduced units,
/// energies in the temperature unit T): packing_fraction, restitution, number_density (1/r^2), contact_value,
/// collision_density_exponent, temperature (T_0), driving_strength (xi), collision_frequency (omega,
/// (T/m)^1/2/r), cooling_rate (gamma_0 omega), mean_free_path (r), cutoff_length (r* = max(2r, l), r),
/// compressibility_factor (Z = f/n), first_derivative (f'), density_times_second_derivative (n f''),
/// shear_viscosity, bulk_viscosity ((m T)^1/2/r), thermal_conductivity ((T/m)^1/2/r), kinematic_viscosity,
/// longitudinal_viscosity, thermal_diffusivity (r (T/m)^1/2), transverse_correlation_length (r),
/// equilibrium_plateau (g_eq, T), density_amplitude (S2), integrand_amplitude (G2, T/r^2), sonine_factor.
#[pyfunction]
#[pyo3(signature = (phi, alpha = None, *, xi = None, temperature = None, radius = None, model = None))]
fn state<'py>(
    py: Python<'py>,
    phi: &Bound<'py, PyAny>,
    alpha: Option<f64>,
    xi: Option<f64>,
    temperature: Option<f64>,
    radius: Option<f64>,
    model: Option<PyModel>,
) -> PyResult<Bound<'py, PyDict>> {
    let point = point_argument(phi, alpha, xi, temperature, radius)?;
    let options = options_of(model, None, ModelOptions::default())?;
    let fluid = DrivenFluid::new(&point, &options).map_err(lib_err)?;
    let t = fluid.table();
    let d = PyDict::new(py);
    for (key, value) in [
        ("packing_fraction", t.packing_fraction),
        ("restitution", t.restitution),
        ("number_density", t.number_density),
        ("contact_value", t.contact_value),
        ("collision_density_exponent", t.collision_density_exponent),
        ("temperature", t.temperature),
        ("driving_strength", t.driving_strength),
        ("collision_frequency", t.collision_frequency),
        ("cooling_rate", t.cooling_rate),
        ("mean_free_path", t.mean_free_path),
        ("cutoff_length", t.cutoff_length),
        ("compressibility_factor", t.compressibility_factor),
        ("first_derivative", t.first_derivative),
        (
            "density_times_second_derivative",
            t.density_times_second_derivative,
        ),
        ("shear_viscosity", t.transport.shear_viscosity),
        ("bulk_viscosity", t.transport.bulk_viscosity),
        ("thermal_conductivity", t.transport.thermal_conductivity),
        ("kinematic_viscosity", t.transport.kinematic_viscosity),
        ("longitudinal_viscosity", t.transport.longitudinal_viscosity),
        ("thermal_diffusivity", t.transport.thermal_diffusivity),
        (
            "transverse_correlation_length",
            t.transverse_correlation_length,
        ),
        ("equilibrium_plateau", t.equilibrium_plateau),
        ("density_amplitude", t.density_amplitude),
        ("integrand_amplitude", t.integrand_amplitude),
        ("sonine_factor", t.sonine_factor),
    ] {
        d.set_item(key, value)?;
    }
    // docs/theory.md 3.4: mu of the inelastic transport sets (absent, as in `state --format json`, when zero).
    if t.transport.density_heat_conductivity != 0.0 {
        d.set_item(
            "density_heat_conductivity",
            t.transport.density_heat_conductivity,
        )?;
    }
    Ok(d)
}

/// Structure factors and the pressure integrand of the driven fluid at the wavenumbers `k` (docs/theory.md
/// sections 4-5), the columns of `grancasimir structure`, as a dict of numpy arrays.
///
/// k: wavenumbers in 1/r (array-like, each 0 < k <= 1e6; default: 200 points log-spaced over 1e-3..10, as the
/// command line). Keys: k; s_nn (1/r^2, raw: divide by n for S_nn/n);
/// s_nt (T); s_tt (T^2 r^2); s_par, s_perp (T); g = f' s_nt + (1/2) T f'' s_nn (T); g_ex = g - g_eq (T).
#[pyfunction]
#[pyo3(signature = (phi, alpha = None, k = None, *, xi = None, temperature = None, radius = None, model = None))]
fn structure<'py>(
    py: Python<'py>,
    phi: &Bound<'py, PyAny>,
    alpha: Option<f64>,
    k: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    xi: Option<f64>,
    temperature: Option<f64>,
    radius: Option<f64>,
    model: Option<PyModel>,
) -> PyResult<Bound<'py, PyDict>> {
    let point = point_argument(phi, alpha, xi, temperature, radius)?;
    let options = options_of(model, None, ModelOptions::default())?;
    let ks: Vec<f64> = match &k {
        Some(k) => k.as_array().iter().copied().collect(),
        None => grancasimir::math::grid::log_grid(
            structure_study::DEFAULT_K_MIN,
            structure_study::DEFAULT_K_MAX,
            structure_study::DEFAULT_POINTS,
        )
        .map_err(lib_err)?,
    };
    structure_study::check_wavenumbers(&ks, "--k").map_err(lib_err)?;
    let fluid = DrivenFluid::new(&point, &options).map_err(lib_err)?;
    let rows: Vec<[f64; 8]> = py.detach(|| {
        ks.iter()
            .map(|&k| StructureRow::of(&fluid, k).values())
            .collect()
    });
    let d = PyDict::new(py);
    // The CSV's columns after its leading `phi` are the values of a row, in order.
    for (c, name) in structure_study::COLUMNS[1..].iter().enumerate() {
        let column: Vec<f64> = rows.iter().map(|r| r[c]).collect();
        d.set_item(*name, PyArray1::from_vec(py, column))?;
    }
    Ok(d)
}

// ------------------------------------------------------------------------------------------------ Configuration

/// A periodic square box of side L (in r) with immobile disk intruders, validated by the library (inside the box,
/// no overlaps, a surface gap of at least one small-disk diameter, also through the periodic images).
///
/// Configuration(box_side, intruders, *, small_disk_radius=1.0)
///
/// intruders: a sequence of (x, y, R) or (name, x, y, R) tuples (lengths in r; names A, B, ... by default).
/// Configuration.from_toml(path) reads a configuration file (data/configs/*.toml; its state keys phi, alpha,
/// temperature and its [model] and [md] sections serve as defaults of forces(), force_field(), Simulation(), as
/// on the command line).
#[pyclass(name = "Configuration", module = "grancasimir", frozen)]
struct PyConfiguration {
    configuration: Configuration,
    /// The file it was read from (state keys, [model], [md]); empty for one made in Python.
    file: ConfigFile,
}

impl PyConfiguration {
    fn from_configuration(configuration: Configuration) -> Self {
        PyConfiguration {
            configuration,
            file: ConfigFile::default(),
        }
    }
    fn source_path(&self) -> Option<&Path> {
        self.file.source.as_deref()
    }
}

#[pymethods]
impl PyConfiguration {
    #[new]
    #[pyo3(signature = (box_side, intruders, *, small_disk_radius = 1.0))]
    fn new(box_side: f64, intruders: &Bound<'_, PyAny>, small_disk_radius: f64) -> PyResult<Self> {
        let mut list = Vec::new();
        for (i, item) in intruders.try_iter()?.enumerate() {
            let item = item?;
            let intruder = if let Ok((x, y, r)) = item.extract::<(f64, f64, f64)>() {
                Intruder::new(grancasimir::geometry::default_name(i), x, y, r)
            } else if let Ok((name, x, y, r)) = item.extract::<(String, f64, f64, f64)>() {
                Intruder::new(name, x, y, r)
            } else {
                return Err(lib_err(Error::invalid(
                    "intruders",
                    format!("item {i} is not an (x, y, R) or (name, x, y, R) tuple of numbers"),
                )));
            };
            list.push(intruder);
        }
        let configuration =
            Configuration::new(box_side, list, small_disk_radius).map_err(lib_err)?;
        Ok(Self::from_configuration(configuration))
    }

    /// Read the geometry (box_side and the [[intruder]] tables) of a TOML configuration file, as the command line
    /// does (a path data/configs/NAME.toml of a shipped file works from any folder). The file's state keys,
    /// [model] and [md] are kept as defaults for the calls that take the configuration.
    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Self> {
        let file = ConfigFile::load(&path).map_err(lib_err)?;
        let radius = file.radius.unwrap_or(1.0);
        let configuration =
            grancasimir::study::model::configuration_of(&file, &path, radius).map_err(any_err)?;
        Ok(PyConfiguration {
            configuration,
            file,
        })
    }

    /// SSW12's reference geometry: two intruders of radius R on y = L/2, symmetric about the box centre, at centre
    /// distance D (all in r).
    #[staticmethod]
    #[pyo3(signature = (box_side = 200.0, radius = 10.0, distance = 30.0))]
    fn reference_pair(box_side: f64, radius: f64, distance: f64) -> PyResult<Self> {
        let configuration =
            Configuration::reference_pair(box_side, radius, distance).map_err(lib_err)?;
        Ok(Self::from_configuration(configuration))
    }

    /// Box side L (r).
    #[getter]
    fn box_side(&self) -> f64 {
        self.configuration.box_side()
    }
    /// Intruder names, in input order.
    #[getter]
    fn names(&self) -> Vec<String> {
        names_of(&self.configuration)
    }
    /// Intruder centres, an (n, 2) array (r).
    #[getter]
    fn centres<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        pairs_array(py, self.configuration.intruders().iter().map(|i| i.center))
    }
    /// Intruder radii, an (n,) array (r).
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(
            py,
            self.configuration
                .intruders()
                .iter()
                .map(|i| i.radius)
                .collect(),
        )
    }
    /// Box area minus the intruders' area (r^2).
    #[getter]
    fn free_area(&self) -> f64 {
        self.configuration.free_area()
    }
    /// Geometry warnings (centre distances below 3R: the depletion regime the theory does not describe).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.configuration.warnings().to_vec()
    }
    /// The file the configuration was read from, or None.
    #[getter]
    fn source(&self) -> Option<PathBuf> {
        self.file.source.clone()
    }
    /// The file's `phi` key (None if absent or not from a file).
    #[getter]
    fn phi(&self) -> Option<f64> {
        self.file.phi
    }
    /// The file's `alpha` key (None if absent or not from a file).
    #[getter]
    fn alpha(&self) -> Option<f64> {
        self.file.alpha
    }
    /// The file's [model] section (the defaults if none).
    #[getter]
    fn model(&self) -> PyModel {
        PyModel {
            options: self.file.model,
        }
    }
    fn __len__(&self) -> usize {
        self.configuration.intruders().len()
    }
    fn __repr__(&self) -> String {
        let intruders: Vec<String> = self
            .configuration
            .intruders()
            .iter()
            .map(|i| {
                format!(
                    "({:?}, {:?}, {:?}, {:?})",
                    i.name, i.center[0], i.center[1], i.radius
                )
            })
            .collect();
        format!(
            "Configuration(box_side={:?}, intruders=[{}])",
            self.configuration.box_side(),
            intruders.join(", ")
        )
    }
}

fn names_of(configuration: &Configuration) -> Vec<String> {
    configuration
        .intruders()
        .iter()
        .map(|i| i.name.clone())
        .collect()
}

/// An (n, 2) array of pairs.
fn pairs_array<'py>(
    py: Python<'py>,
    pairs: impl Iterator<Item = [f64; 2]>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = pairs.flat_map(|p| p.into_iter()).collect();
    let n = flat.len() / 2;
    let array = Array2::from_shape_vec((n, 2), flat)
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))?;
    Ok(array.into_pyarray(py))
}

/// The configuration that the functions default to when given None (as the command line's defaults).
fn configuration_or(
    py: Python<'_>,
    config: Option<Py<PyConfiguration>>,
    default_file: Option<&str>,
) -> PyResult<Py<PyConfiguration>> {
    match (config, default_file) {
        (Some(c), _) => Ok(c),
        (None, Some(path)) => Py::new(py, PyConfiguration::from_toml(PathBuf::from(path))?),
        (None, None) => Py::new(
            py,
            PyConfiguration::from_configuration(
                Configuration::reference_pair(200.0, 10.0, 30.0).map_err(lib_err)?,
            ),
        ),
    }
}

// ------------------------------------------------------------------------------------------------ forces

/// The state point, switches and tabulated p_f for `config`, as `grancasimir force FILE` resolves them: `phi`,
/// `alpha` and `temperature` override the file's keys (both required if the configuration has none); `model`
/// replaces the file's [model] (default switches if neither), `geometry` replaces its rule.
fn resolve(
    config: &PyConfiguration,
    phi: Option<f64>,
    alpha: Option<f64>,
    temperature: Option<f64>,
    model: Option<PyModel>,
    geometry: Option<&str>,
) -> PyResult<Resolved> {
    let point = config
        .file
        .state_point(
            StateOverrides {
                phi,
                alpha,
                temperature,
                ..Default::default()
            },
            (None, None),
        )
        .map_err(lib_err)?;
    let options = options_of(model, geometry, config.file.model)?;
    Resolved::new(point, options, config.configuration.clone()).map_err(lib_err)
}

/// The fluctuation-induced force on every intruder of a configuration (SSW12 Eq. (2), docs/theory.md 6.3-6.5).
///
/// Attributes: names (list of str), centres ((n, 2), r), radii ((n,), r), forces ((n, 2): the Cartesian force ON
/// each intruder along +x and +y, in T_0/r), magnitudes ((n,), T_0/r), angles_deg ((n,), atan2(f_y, f_x) in
/// degrees), pair_force (for two intruders: SSW12's F_AB = -(f_A . e_AB), e_AB the unit vector from A to B;
/// F_AB > 0 repulsion, < 0 attraction; None otherwise), phi, alpha, temperature (T_0), cutoff_length (r*, r),
/// model (the switches), warnings.
#[pyclass(name = "Forces", module = "grancasimir", frozen)]
struct PyForces {
    forces: Vec<IntruderForce>,
    /// For two intruders: what F_AB is computed from, when first asked for.
    pair: Option<PairSource>,
    point: StatePoint,
    options: ModelOptions,
    cutoff_length: f64,
    warnings: Vec<String>,
}

#[pymethods]
impl PyForces {
    /// Intruder names, in input order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.forces.iter().map(|f| f.name.clone()).collect()
    }
    /// Intruder centres, (n, 2) (r).
    #[getter]
    fn centres<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        pairs_array(py, self.forces.iter().map(|f| f.center))
    }
    /// Intruder radii, (n,) (r).
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.forces.iter().map(|f| f.radius).collect())
    }
    /// Force ON each intruder along +x/+y, (n, 2) (T_0/r).
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        pairs_array(py, self.forces.iter().map(|f| f.force))
    }
    /// |f| of each intruder, (n,) (T_0/r).
    #[getter]
    fn magnitudes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.forces.iter().map(|f| f.magnitude()).collect())
    }
    /// Direction of each force, atan2(f_y, f_x) in degrees (0 for a zero force), (n,).
    #[getter]
    fn angles_deg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.forces.iter().map(|f| f.angle_degrees()).collect())
    }
    /// SSW12's scalar pair force F_AB (T_0/r; > 0 repulsion) for two intruders, else None.
    #[getter]
    fn pair_force(&self, py: Python<'_>) -> PyResult<Option<f64>> {
        self.pair
            .as_ref()
            .map(|p| py.detach(|| p.value()).map_err(lib_err))
            .transpose()
    }
    /// Packing fraction phi.
    #[getter]
    fn phi(&self) -> f64 {
        self.point.packing_fraction()
    }
    /// Restitution alpha.
    #[getter]
    fn alpha(&self) -> f64 {
        self.point.restitution()
    }
    /// Mean-field temperature T_0 (forces are proportional to it).
    #[getter]
    fn temperature(&self) -> f64 {
        self.point.mean_field_temperature()
    }
    /// The cutoff r* = max(2r, l) (r).
    #[getter]
    fn cutoff_length(&self) -> f64 {
        self.cutoff_length
    }
    /// The model switches used.
    #[getter]
    fn model(&self) -> PyModel {
        PyModel {
            options: self.options,
        }
    }
    /// Warnings (state point and geometry).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }
    fn __len__(&self) -> usize {
        self.forces.len()
    }
    fn __repr__(&self) -> String {
        let rows: Vec<String> = self
            .forces
            .iter()
            .map(|f| format!("{}: ({:+.7}, {:+.7})", f.name, f.force[0], f.force[1]))
            .collect();
        let pair = match self.pair.as_ref().map(PairSource::value) {
            Some(Ok(p)) => format!(", F_AB = {p:+.7}"),
            _ => String::new(),
        };
        format!(
            "Forces(phi={:?}, alpha={:?}, geometry={:?}, [{}]{pair} T_0/r)",
            self.point.packing_fraction(),
            self.point.restitution(),
            self.options.geometry.name(),
            rows.join(", ")
        )
    }
}

/// The table and pair of a two-intruder result: F_AB ([`casimir::pair_force`]) is computed on first access only,
/// so that `forces()` costs what the library's forces cost.
struct PairSource {
    table: Arc<PressureTable>,
    configuration: Configuration,
    value: OnceLock<f64>,
}

impl PairSource {
    fn value(&self) -> grancasimir::Result<f64> {
        if let Some(v) = self.value.get() {
            return Ok(*v);
        }
        let v = casimir::pair_force(&self.table, &self.configuration)?;
        Ok(*self.value.get_or_init(|| v))
    }
}

/// The forces on every intruder of `configuration` from a table, with the pair source for two intruders.
fn forces_from(
    table: &Arc<PressureTable>,
    configuration: &Configuration,
) -> grancasimir::Result<(Vec<IntruderForce>, Option<PairSource>)> {
    let forces = table.forces(configuration)?;
    let pair = (forces.len() == 2).then(|| PairSource {
        table: Arc::clone(table),
        configuration: configuration.clone(),
        value: OnceLock::new(),
    });
    Ok((forces, pair))
}

/// The force on every intruder of `config` (as `grancasimir force FILE`).
///
/// phi, alpha, temperature (T_0, default 1) override the keys of a configuration read from a file (both phi and
/// alpha are required otherwise); model replaces the file's [model] (the defaults if neither); geometry ("normal",
/// "frames" or "axis") replaces the rule. Forces in T_0/r, on each intruder along +x/+y; Forces.pair_force is
/// SSW12's F_AB (> 0 repulsion). Tabulates p_f for the state point (a few ms); to reuse the table over many
/// configurations, use PressureTable.
#[pyfunction]
#[pyo3(signature = (config, phi = None, alpha = None, *, temperature = None, model = None, geometry = None))]
fn forces(
    py: Python<'_>,
    config: &PyConfiguration,
    phi: Option<f64>,
    alpha: Option<f64>,
    temperature: Option<f64>,
    model: Option<PyModel>,
    geometry: Option<&str>,
) -> PyResult<PyForces> {
    py.detach(|| {
        let Resolved {
            point,
            options,
            configuration,
            table,
            warnings,
            cutoff_length,
        } = resolve(config, phi, alpha, temperature, model, geometry)?;
        let (forces, pair) = forces_from(&Arc::new(table), &configuration).map_err(lib_err)?;
        Ok(PyForces {
            forces,
            pair,
            point,
            options,
            cutoff_length,
            warnings,
        })
    })
}

/// SSW12's pair force F_AB = -(f_A . e_AB) of a two-intruder configuration (T_0/r; F_AB > 0 repulsion, < 0
/// attraction).
///
/// Arguments as forces(). The paper's reference value: pair_force(Configuration.reference_pair(), 0.66, 0.8,
/// geometry="axis") = -0.0385.
#[pyfunction]
#[pyo3(signature = (config, phi = None, alpha = None, *, temperature = None, model = None, geometry = None))]
fn pair_force(
    py: Python<'_>,
    config: &PyConfiguration,
    phi: Option<f64>,
    alpha: Option<f64>,
    temperature: Option<f64>,
    model: Option<PyModel>,
    geometry: Option<&str>,
) -> PyResult<f64> {
    py.detach(|| {
        let resolved = resolve(config, phi, alpha, temperature, model, geometry)?;
        casimir::pair_force(&resolved.table, &resolved.configuration).map_err(lib_err)
    })
}

/// The force on a target intruder against the vector sum of its pair forces, each pair computed alone in the same
/// box (SSW12 Fig. 3; as `grancasimir nonadditivity FILE --target NAME`).
///
/// Keys: target (name), full ((2,) force on the target in the full configuration, T_0/r), pairs (dict partner ->
/// (2,) force with that partner alone), pair_sum ((2,)), deviation (e = |pair_sum - full| / |first pair force|).
#[pyfunction]
#[pyo3(signature = (config, target, phi = None, alpha = None, *, temperature = None, model = None, geometry = None))]
fn nonadditivity<'py>(
    py: Python<'py>,
    config: &PyConfiguration,
    target: &str,
    phi: Option<f64>,
    alpha: Option<f64>,
    temperature: Option<f64>,
    model: Option<PyModel>,
    geometry: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let report = py.detach(|| {
        let resolved = resolve(config, phi, alpha, temperature, model, geometry)?;
        let index =
            grancasimir::study::model::intruder_index(&resolved.configuration, "--target", target)
                .map_err(any_err)?;
        casimir::nonadditivity(&resolved.table, &resolved.configuration, index).map_err(lib_err)
    })?;
    let d = PyDict::new(py);
    d.set_item("target", &report.target)?;
    d.set_item("full", PyArray1::from_slice(py, &report.full))?;
    let pairs = PyDict::new(py);
    for p in &report.pairs {
        pairs.set_item(&p.partner, PyArray1::from_slice(py, &p.force))?;
    }
    d.set_item("pairs", pairs)?;
    d.set_item("pair_sum", PyArray1::from_slice(py, &report.pair_sum))?;
    d.set_item("deviation", report.deviation)?;
    Ok(d)
}

/// The packing fraction phi_c in [lower, upper] where the pair force F_AB of a two-intruder configuration changes
/// sign (docs/theory.md 7.4-7.5; Brent's method to `tolerance` in phi; T_0 = 1).
///
/// ValueError if F_AB has no sign change in the bracket (e.g. alpha = 0.9 for the reference pair). The reference
/// pair under the paper's rule: sign_change_packing_fraction(Configuration.reference_pair(), 0.8,
/// geometry="axis") = 0.551.
#[pyfunction]
#[pyo3(signature = (config, alpha, *, model = None, geometry = None, lower = 0.3, upper = 0.7, tolerance = 1e-5))]
fn sign_change_packing_fraction(
    py: Python<'_>,
    config: &PyConfiguration,
    alpha: f64,
    model: Option<PyModel>,
    geometry: Option<&str>,
    lower: f64,
    upper: f64,
    tolerance: f64,
) -> PyResult<f64> {
    let options = options_of(model, geometry, config.file.model)?;
    py.detach(|| {
        casimir::sign_change_packing_fraction(
            &config.configuration,
            alpha,
            &options,
            lower,
            upper,
            tolerance,
        )
        .map_err(lib_err)
    })
}

/// p_f(D), the pressure-fluctuation function of a free chord, tabulated once for a state point, model and box
/// side (docs/theory.md 6.3); the forces on any configuration in that box follow from it in microseconds.
///
/// PressureTable(phi, alpha=0.8, box_side=200.0, *, xi=None, temperature=None, radius=None, model=None,
///               geometry=None)
#[pyclass(name = "PressureTable", module = "grancasimir", frozen)]
struct PyPressureTable {
    table: Arc<PressureTable>,
    point: StatePoint,
    options: ModelOptions,
    cutoff_length: f64,
}

#[pymethods]
impl PyPressureTable {
    #[new]
    #[pyo3(signature = (phi, alpha = 0.8, box_side = 200.0, *, xi = None, temperature = None, radius = None,
        model = None, geometry = None))]
    fn new(
        py: Python<'_>,
        phi: f64,
        alpha: f64,
        box_side: f64,
        xi: Option<f64>,
        temperature: Option<f64>,
        radius: Option<f64>,
        model: Option<PyModel>,
        geometry: Option<&str>,
    ) -> PyResult<Self> {
        let point = state_point_of(
            &ConfigFile::default(),
            Some(phi),
            Some(alpha),
            xi,
            temperature,
            radius,
            None,
        )?;
        let options = options_of(model, geometry, ModelOptions::default())?;
        let (table, cutoff_length) = py
            .detach(|| {
                let fluid = DrivenFluid::new(&point, &options)?;
                PressureTable::new(&fluid, box_side).map(|t| (t, fluid.cutoff_length()))
            })
            .map_err(lib_err)?;
        Ok(PyPressureTable {
            table: Arc::new(table),
            point,
            options,
            cutoff_length,
        })
    }
    /// The force on every intruder of `config` (whose box side must be the table's), as forces().
    fn forces(&self, py: Python<'_>, config: &PyConfiguration) -> PyResult<PyForces> {
        let (forces, pair) = py
            .detach(|| forces_from(&self.table, &config.configuration))
            .map_err(lib_err)?;
        let mut warnings = self.point.warnings();
        warnings.extend(config.configuration.warnings().iter().cloned());
        Ok(PyForces {
            forces,
            pair,
            point: self.point,
            options: self.options,
            cutoff_length: self.cutoff_length,
            warnings,
        })
    }
    /// SSW12's F_AB of a two-intruder configuration (T_0/r; > 0 repulsion).
    fn pair_force(&self, py: Python<'_>, config: &PyConfiguration) -> PyResult<f64> {
        py.detach(|| casimir::pair_force(&self.table, &config.configuration))
            .map_err(lib_err)
    }
    /// p_f(D) for a free chord of length D (r): a 2D pressure in T_0/r^2, 0 for D <= r*.
    fn pressure(&self, chord: f64) -> f64 {
        self.table.pressure(chord)
    }
    /// Box side L (r).
    #[getter]
    fn box_side(&self) -> f64 {
        self.table.box_side()
    }
    /// The cutoff r* (r).
    #[getter]
    fn cutoff_length(&self) -> f64 {
        self.cutoff_length
    }
    /// The state point.
    #[getter]
    fn state_point(&self) -> PyStatePoint {
        PyStatePoint { point: self.point }
    }
    /// The model switches.
    #[getter]
    fn model(&self) -> PyModel {
        PyModel {
            options: self.options,
        }
    }
    fn __repr__(&self) -> String {
        format!(
            "PressureTable(phi={:?}, alpha={:?}, box_side={:?}, geometry={:?})",
            self.point.packing_fraction(),
            self.point.restitution(),
            self.table.box_side(),
            self.options.geometry.name()
        )
    }
}

// ------------------------------------------------------------------------------------------------ phase slice

fn interface_dict<'py>(
    py: Python<'py>,
    plane: Plane,
    points: &[InterfacePoint],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let composed: Vec<(f64, f64, f64)> = points
        .iter()
        .map(|p| plane.compose(p.x, p.y, p.fixed))
        .collect();
    d.set_item(
        "x",
        PyArray1::from_vec(py, points.iter().map(|p| p.x).collect()),
    )?;
    d.set_item(
        "y",
        PyArray1::from_vec(py, points.iter().map(|p| p.y).collect()),
    )?;
    d.set_item(
        "phi",
        PyArray1::from_vec(py, composed.iter().map(|c| c.0).collect()),
    )?;
    d.set_item(
        "d",
        PyArray1::from_vec(py, composed.iter().map(|c| c.1).collect()),
    )?;
    d.set_item(
        "alpha",
        PyArray1::from_vec(py, composed.iter().map(|c| c.2).collect()),
    )?;
    d.set_item(
        "branch",
        PyArray1::from_vec(py, points.iter().map(|p| p.branch as i64).collect()),
    )?;
    Ok(d)
}

/// `(a, b)` through the command line's parser of `--NAME-range a,b`.
fn range_argument(name: &str, range: Option<(f64, f64)>) -> PyResult<Option<(f64, f64)>> {
    range
        .map(|(a, b)| parse::parse_range(&format!("{a},{b}")).map_err(parse_err(name)))
        .transpose()
}

/// `(nx, ny)` through the command line's parser of `--grid NXxNY`.
fn grid_argument(grid: (i64, i64)) -> PyResult<parse::GridSize> {
    parse::parse_grid(&format!("{}x{}", grid.0, grid.1)).map_err(parse_err("grid"))
}

/// A phase-diagram slice of the sign of the pair force F_AB of the reference geometry (SSW12 Fig. 4; as
/// `grancasimir phase`): F_AB on a grid of one plane of (phi, D_AB, alpha) with the third fixed, and the interface
/// F_AB = 0 located by Brent's method between grid nodes.
///
/// plane: "phi-alpha" (x = phi, y = alpha, D_AB fixed, default 30), "phi-d" (alpha fixed, default 0.8) or
/// "d-alpha" (phi fixed, default 0.54); fixed: the value of the fixed parameter, or "NAME=VALUE"; ranges (a, b)
/// default to phi 0.10..0.68, D_AB 25..100 r, alpha 0.55..0.98; rows: extra y values inserted exactly into the
/// grid; others: values of the fixed parameter for further interfaces ([] for none); surface: also the interface
/// surface (phi-d interfaces for alpha 0.6..0.95); quadrature: "sweep" (coarser tables, default) or "standard".
/// model: the switches (geometry replaces its rule; the Sonine switch is not available here, as on the command
/// line). T_0 = 1.
///
/// Keys: plane, x_name, y_name, fixed_name, fixed; x (nx,), y (ny,); f (ny, nx): F_AB at (x[j], y[i]) in T_0/r
/// (> 0 repulsion); interface: dict of arrays x, y, phi, d, alpha, branch (the root's index in its row);
/// others: list of (value, interface); surface: list of (alpha, interface); model: the Model used.
#[pyfunction]
#[pyo3(signature = (plane = "phi-alpha", fixed = None, *, grid = (60, 60), phi_range = None, d_range = None,
    alpha_range = None, rows = None, others = None, surface = false, box_side = 200.0, radius = 10.0,
    tolerance = 1e-6, quadrature = "sweep", model = None, geometry = None))]
fn phase_slice<'py>(
    py: Python<'py>,
    plane: &str,
    fixed: Option<&Bound<'py, PyAny>>,
    grid: (i64, i64),
    phi_range: Option<(f64, f64)>,
    d_range: Option<(f64, f64)>,
    alpha_range: Option<(f64, f64)>,
    rows: Option<Vec<f64>>,
    others: Option<Vec<f64>>,
    surface: bool,
    box_side: f64,
    radius: f64,
    tolerance: f64,
    quadrature: &str,
    model: Option<PyModel>,
    geometry: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let plane: Plane = parse_named("plane", plane)?;
    let (px, py_param, pf) = plane.parameters();
    let fixed = match fixed {
        None => None,
        Some(f) => {
            let text = match f.extract::<String>() {
                Ok(text) => text,
                Err(_) => format!("{}={}", pf.key(), f.extract::<f64>()?),
            };
            Some(parse::parse_fixed(&text).map_err(parse_err("fixed"))?)
        }
    };
    let options = options_of(model, geometry, ModelOptions::default())?;
    if options.sonine_correction {
        return Err(lib_err(Error::invalid(
            "sonine",
            "the phase slice has no Sonine switch (as `grancasimir phase`); use Model(sonine=False)",
        )));
    }
    let args = phase::PhaseSettings {
        plane,
        fixed,
        grid: Some(grid_argument(grid)?),
        phi_range: range_argument("phi-range", phi_range)?,
        d_range: range_argument("d-range", d_range)?,
        alpha_range: range_argument("alpha-range", alpha_range)?,
        rows,
        others,
        surface,
        box_side,
        radius,
        tolerance,
        quadrature: parse_named("quadrature", quadrature)?,
        model: ModelSwitches::of(&options),
        ..phase::PhaseSettings::default()
    };
    let output = py.detach(|| phase::execute(&args)).map_err(any_err)?;
    let slice = &output.slice;
    let d = PyDict::new(py);
    d.set_item("plane", plane.name())?;
    d.set_item("x_name", px.key())?;
    d.set_item("y_name", py_param.key())?;
    d.set_item("fixed_name", pf.key())?;
    d.set_item("fixed", slice.fixed)?;
    d.set_item("x", PyArray1::from_slice(py, &slice.xs))?;
    d.set_item("y", PyArray1::from_slice(py, &slice.ys))?;
    let flat: Vec<f64> = slice.forces.iter().flatten().copied().collect();
    let f = Array2::from_shape_vec((slice.ys.len(), slice.xs.len()), flat)
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))?;
    d.set_item("f", f.into_pyarray(py))?;
    d.set_item("interface", interface_dict(py, plane, &slice.interface)?)?;
    let others = PyList::empty(py);
    for (value, points) in &output.other_interfaces {
        others.append((value, interface_dict(py, plane, points)?))?;
    }
    d.set_item("others", others)?;
    let surface = PyList::empty(py);
    for (alpha, points) in &output.surface {
        surface.append((alpha, interface_dict(py, Plane::PhiD, points)?))?;
    }
    d.set_item("surface", surface)?;
    d.set_item("model", PyModel { options })?;
    Ok(d)
}

// ------------------------------------------------------------------------------------------------ force field

/// The force on a test intruder at each node of a grid around the fixed intruders of `config` (SSW12 Fig. 5; as
/// `grancasimir field`), with overdamped trajectories, equilibrium points and their kind, the attractive
/// subdomains and the force at named points (the form of SSW12 Table 1).
///
/// config defaults to data/configs/square.toml; phi, alpha, temperature, model, geometry as forces(). Points closer
/// (centre to centre) than exclusion_factor (R_fixed + R_test) to a fixed intruder are excluded. window: (x0, x1,
/// y0, y1) in r (default: the bounding box of the fixed centres widened by 4 R_max); trajectories: "grid" (seeds x
/// seeds starts), "ring" (ring_count starts on a circle of ring_radius about the centroid) or "none", plus any
/// starts [(x, y), ...]; points: [(x, y), ...] named A, B, ... (default: four characteristic points).
///
/// Keys: x (nx,), y (ny,) (r); f_x, f_y (ny, nx): the force ON the test intruder along +x/+y at (x[j], y[i]), in
/// T_0/r, NaN where excluded; excluded (ny, nx) bool; attraction (ny, nx): the component towards the nearest fixed
/// intruder (> 0 attracted; NaN where excluded or zero force); attractive_outline (m, 2, 2): segments of its zero
/// contour; attractive_fraction, force_free_fraction, near_zero_fraction; angle_histogram (12 counts of the
/// direction of F per 30 degrees from -180); equilibria: list of dicts (x, y, kind: stable / unstable / saddle /
/// degenerate, eigenvalues (2, 2) as (re, im) rows in 1/time, jacobian (2, 2)); trajectories: list of dicts (start,
/// points (m, 2), times (m,), stop: as the CSV's stop column); points: list of dicts (name, x, y, f_x, f_y, f_abs,
/// angle_deg; NaN if excluded); window; model; warnings.
#[pyfunction]
#[pyo3(signature = (config = None, phi = None, alpha = None, *, temperature = None, model = None, geometry = None,
    test_radius = 10.0, exclusion_factor = 1.5, grid = (100, 100), window = None, trajectories = "grid", seeds = 9,
    ring_radius = None, ring_count = 48, starts = None, points = None, ode_tolerance = 1e-6))]
fn force_field<'py>(
    py: Python<'py>,
    config: Option<Py<PyConfiguration>>,
    phi: Option<f64>,
    alpha: Option<f64>,
    temperature: Option<f64>,
    model: Option<PyModel>,
    geometry: Option<&str>,
    test_radius: f64,
    exclusion_factor: f64,
    grid: (i64, i64),
    window: Option<(f64, f64, f64, f64)>,
    trajectories: &str,
    seeds: usize,
    ring_radius: Option<f64>,
    ring_count: usize,
    starts: Option<Vec<(f64, f64)>>,
    points: Option<Vec<(f64, f64)>>,
    ode_tolerance: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let config_object = configuration_or(py, config, Some(field::DEFAULT_CONFIG))?;
    let config = config_object.get();
    let window = window
        .map(|(x0, x1, y0, y1)| {
            parse::parse_window(&format!("{x0},{x1},{y0},{y1}")).map_err(parse_err("range"))
        })
        .transpose()?;
    let args = field::FieldSettings {
        config: config
            .source_path()
            .map_or_else(|| PathBuf::from("<python>"), Path::to_path_buf),
        model: ModelOverrides {
            phi,
            alpha,
            temperature,
            switches: ModelSwitches::default(),
        },
        test_radius,
        exclusion_factor,
        grid: Some(grid_argument(grid)?),
        range: window,
        trajectories: parse_named("trajectories", trajectories)?,
        seeds,
        ring_radius,
        ring_count,
        start: starts.map(|s| s.into_iter().map(|(x, y)| [x, y]).collect()),
        points: points.map(|s| s.into_iter().map(|(x, y)| [x, y]).collect()),
        ode_tolerance,
        out: None,
        plot: Vec::new(),
    };
    let (output, resolved) = py.detach(|| -> PyResult<_> {
        let resolved = resolve(config, phi, alpha, temperature, model, geometry)?;
        let output = field::execute_with(&args, &resolved, &Silent).map_err(any_err)?;
        Ok((output, resolved))
    })?;
    let map = &output.map;
    let (nx, ny) = (map.grid.xs.len(), map.grid.ys.len());
    let grid_array = |values: Vec<f64>| {
        Array2::from_shape_vec((ny, nx), values)
            .map(|a| a.into_pyarray(py))
            .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))
    };
    let component = |k: usize| -> Vec<f64> {
        map.forces
            .iter()
            .flatten()
            .map(|f| f.map_or(f64::NAN, |f| f[k]))
            .collect()
    };
    let d = PyDict::new(py);
    d.set_item("x", PyArray1::from_slice(py, &map.grid.xs))?;
    d.set_item("y", PyArray1::from_slice(py, &map.grid.ys))?;
    d.set_item("f_x", grid_array(component(0))?)?;
    d.set_item("f_y", grid_array(component(1))?)?;
    let excluded: Vec<bool> = map.forces.iter().flatten().map(|f| f.is_none()).collect();
    let excluded = Array2::from_shape_vec((ny, nx), excluded)
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))?;
    d.set_item("excluded", excluded.into_pyarray(py))?;
    d.set_item(
        "attraction",
        grid_array(
            map.attraction
                .iter()
                .flatten()
                .map(|a| a.unwrap_or(f64::NAN))
                .collect(),
        )?,
    )?;
    let outline: Vec<f64> = map
        .attractive_outline
        .iter()
        .flat_map(|s| [s[0].0, s[0].1, s[1].0, s[1].1])
        .collect();
    let outline = Array3::from_shape_vec((map.attractive_outline.len(), 2, 2), outline)
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))?;
    d.set_item("attractive_outline", outline.into_pyarray(py))?;
    d.set_item("attractive_fraction", map.attractive_fraction)?;
    d.set_item("force_free_fraction", map.force_free_fraction)?;
    d.set_item("near_zero_fraction", map.near_zero_fraction())?;
    d.set_item("angle_histogram", map.angle_histogram().to_vec())?;
    let equilibria = PyList::empty(py);
    for e in &map.equilibria {
        let item = PyDict::new(py);
        item.set_item("x", e.position[0])?;
        item.set_item("y", e.position[1])?;
        item.set_item("kind", e.kind.to_string())?;
        item.set_item(
            "eigenvalues",
            pairs_array(py, e.eigenvalues.iter().map(|&(re, im)| [re, im]))?,
        )?;
        item.set_item("jacobian", pairs_array(py, e.jacobian.iter().copied())?)?;
        item.set_item("residual", e.residual)?;
        equilibria.append(item)?;
    }
    d.set_item("equilibria", equilibria)?;
    let window_used = output_window(&args, &output);
    let field_model = grancasimir::theory::maps::models::TestIntruderField::new(
        &resolved.table,
        &resolved.configuration,
        test_radius,
        exclusion_factor,
    );
    let trajectories = PyList::empty(py);
    for t in &map.trajectories {
        let item = PyDict::new(py);
        item.set_item("start", PyTuple::new(py, t.start)?)?;
        item.set_item("points", pairs_array(py, t.path.points.iter().copied())?)?;
        item.set_item("times", PyArray1::from_slice(py, &t.path.times))?;
        let last = *t.path.points.last().unwrap_or(&t.start);
        item.set_item(
            "stop",
            field::stop_text(t.path.stop, last, window_used, &field_model),
        )?;
        trajectories.append(item)?;
    }
    d.set_item("trajectories", trajectories)?;
    let table = PyList::empty(py);
    for p in &output.table {
        let item = PyDict::new(py);
        item.set_item("name", &p.name)?;
        for (key, value) in [
            ("x", p.x),
            ("y", p.y),
            ("f_x", p.f_x),
            ("f_y", p.f_y),
            ("f_abs", p.f_abs),
            ("angle_deg", p.angle_deg),
        ] {
            item.set_item(key, value)?;
        }
        table.append(item)?;
    }
    d.set_item("points", table)?;
    d.set_item("window", PyTuple::new(py, window_used)?)?;
    d.set_item(
        "model",
        PyModel {
            options: resolved.options,
        },
    )?;
    d.set_item("warnings", resolved.warnings.clone())?;
    Ok(d)
}

/// The window of a computed field: the grid's extent (the window given or the default one).
fn output_window(args: &field::FieldSettings, output: &field::FieldOutput) -> [f64; 4] {
    args.range.unwrap_or_else(|| {
        let g = &output.map.grid;
        [
            g.xs.first().copied().unwrap_or(f64::NAN),
            g.xs.last().copied().unwrap_or(f64::NAN),
            g.ys.first().copied().unwrap_or(f64::NAN),
            g.ys.last().copied().unwrap_or(f64::NAN),
        ]
    })
}

// ------------------------------------------------------------------------------------------------ MD

/// An event-driven MD run of the driven fluid of inelastic hard disks with immobile intruders
/// (docs/md-engine.md), set up as `grancasimir md` sets it up: the same seed gives bitwise the same trajectory.
///
/// Simulation(config=None, phi=None, alpha=None, *, intervals=None, tau=None, warmup=None, seed=None,
///            kick_rate=None, schedule=None, samples=None, checkpoint_minutes=None)
///
/// config: the intruders (default: SSW12's reference pair, L = 200, R = 10, D = 30); a configuration read from a
/// file also gives its state keys and [md] settings, which the keywords override. phi: packing fraction over the
/// free area (box minus intruders; default 0.66), alpha: restitution (default 0.8). intervals: the number of
/// intervals a run resumed by `grancasimir md --resume` goes to (default 200); tau: interval length in collisions per
/// disk (250); warmup: collisions per disk discarded (100); seed (1); kick_rate: kicks per disk per Enskog
/// collision time (1); schedule: "per-disk" or "global"; samples: structure-factor samples per interval (4).
///
/// Measured per interval: the force on each intruder along +x/+y in T_0/r (momentum received from the disks over
/// the interval's duration), T_s/T_0, the collision frequency per disk (1/time), the collisional-virial pressure
/// (T_0/r^2). Time unit r sqrt(m/T_0). warm_up(), run_intervals() release the GIL; run_intervals() checks for
/// KeyboardInterrupt between intervals (the intervals finished are kept).
#[pyclass(name = "Simulation", module = "grancasimir")]
struct PySimulation {
    description: md_study::RunDescription,
    sim: Simulation,
}

fn records_dict<'py>(
    py: Python<'py>,
    records: &[IntervalRecord],
    intruders: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let column =
        |f: &dyn Fn(&IntervalRecord) -> f64| -> Vec<f64> { records.iter().map(f).collect() };
    d.set_item(
        "index",
        PyArray1::from_vec(py, records.iter().map(|r| r.index as i64).collect()),
    )?;
    d.set_item(
        "start_time",
        PyArray1::from_vec(py, column(&|r| r.start_time)),
    )?;
    d.set_item("duration", PyArray1::from_vec(py, column(&|r| r.duration)))?;
    d.set_item(
        "collisions",
        PyArray1::from_vec(py, records.iter().map(|r| r.collisions).collect()),
    )?;
    let flat: Vec<f64> = records
        .iter()
        .flat_map(|r| r.force.iter().flat_map(|f| f.iter().copied()))
        .collect();
    let force = Array3::from_shape_vec((records.len(), intruders, 2), flat)
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))?;
    d.set_item("force", force.into_pyarray(py))?;
    d.set_item(
        "temperature",
        PyArray1::from_vec(py, column(&|r| r.temperature)),
    )?;
    d.set_item(
        "collision_frequency",
        PyArray1::from_vec(py, column(&|r| r.collision_frequency)),
    )?;
    d.set_item("pressure", PyArray1::from_vec(py, column(&|r| r.pressure)))?;
    d.set_item(
        "guard_firings",
        PyArray1::from_vec(py, records.iter().map(|r| r.guard_firings).collect()),
    )?;
    Ok(d)
}

#[pymethods]
impl PySimulation {
    #[new]
    #[pyo3(signature = (config = None, phi = None, alpha = None, *, intervals = None, tau = None, warmup = None,
        seed = None, kick_rate = None, schedule = None, samples = None, checkpoint_minutes = None))]
    fn new(
        py: Python<'_>,
        config: Option<Py<PyConfiguration>>,
        phi: Option<f64>,
        alpha: Option<f64>,
        intervals: Option<usize>,
        tau: Option<f64>,
        warmup: Option<f64>,
        seed: Option<u64>,
        kick_rate: Option<f64>,
        schedule: Option<&str>,
        samples: Option<usize>,
        checkpoint_minutes: Option<f64>,
    ) -> PyResult<Self> {
        let schedule: Option<KickSchedule> =
            schedule.map(|s| parse_enum("schedule", s)).transpose()?;
        let args = md_study::MdOverrides {
            phi,
            alpha,
            intervals,
            tau,
            warmup,
            seed,
            kick_rate,
            schedule,
            samples,
            checkpoint_minutes,
            replicas: None,
            shard: None,
        };
        let config = config.map(|c| c.get().clone_parts());
        py.detach(|| {
            let (file, geometry) = match &config {
                Some((file, geometry)) => (file.clone(), Some(geometry.clone())),
                None => (ConfigFile::default(), None),
            };
            let description =
                md_study::describe_from(&file, file.source.as_deref(), geometry, &args)?;
            let sim = md_study::start_replica(&description, 0, None)?;
            Ok(PySimulation { description, sim })
        })
        .map_err(any_err)
    }

    /// Run the warm-up (discarded) unless done: `warmup` collisions per disk, then steps of 20 until the
    /// temperature settles; returns the collisions per disk it took. Releases the GIL.
    fn warm_up(&mut self, py: Python<'_>) -> f64 {
        let sim = &mut self.sim;
        py.detach(|| sim.warm_up())
    }

    /// Run `count` intervals of tau collisions per disk (warming up first if needed) and return them as
    /// records() does. Releases the GIL during each interval and checks for KeyboardInterrupt between intervals
    /// (the intervals finished before it stay in the run).
    fn run_intervals<'py>(
        &mut self,
        py: Python<'py>,
        count: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let first = self.sim.records().len();
        for _ in 0..count {
            py.check_signals()?;
            let sim = &mut self.sim;
            py.detach(|| {
                sim.run_interval();
            });
        }
        py.check_signals()?;
        records_dict(
            py,
            &self.sim.records()[first..],
            self.sim.intruder_names().len(),
        )
    }

    /// Every interval measured so far, as a dict of numpy arrays: index, start_time, duration (time), collisions
    /// (disk-disk), force ((n_intervals, n_intruders, 2): the force on each intruder along +x/+y, T_0/r),
    /// temperature (T_s/T_0), collision_frequency (per disk, 1/time), pressure (collisional virial, T_0/r^2),
    /// guard_firings (of the inelastic-collapse guard).
    fn records<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        records_dict(py, self.sim.records(), self.sim.intruder_names().len())
    }

    /// Statistics of everything measured so far (what summary.json's `results` holds): per intruder the mean,
    /// block-averaged standard error and Gaussian sigma of F_x and F_y (T_0/r, and in T_s/r), T_s/T_0, the
    /// collision frequency, the pressure, the structure factors binned by |k|, the seeds.
    fn results<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.sim.results())
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Write the run as the run folder `path` that `grancasimir md --resume PATH` continues (to `intervals`
    /// intervals): run.json, intervals.csv and a verified checkpoint.json, at an interval boundary. A missing
    /// folder is created; an existing one must be this run's folder (its checkpoint is replaced). Returns the
    /// folder.
    fn save_checkpoint(&self, py: Python<'_>, path: PathBuf) -> PyResult<PathBuf> {
        py.detach(|| md_study::save_run_folder(&path, &self.description, &self.sim))
            .map_err(any_err)
    }

    /// Read a run folder written by save_checkpoint() or by `grancasimir md` (its checkpoint.json, verified
    /// against run.json; `replica` for a run of several replicas); the run continues bitwise as it would have.
    #[staticmethod]
    #[pyo3(signature = (path, replica = 0))]
    fn load_checkpoint(py: Python<'_>, path: PathBuf, replica: usize) -> PyResult<Self> {
        py.detach(|| {
            let (description, sim) = md_study::load_run_folder(&path, replica)?;
            Ok(PySimulation { description, sim })
        })
        .map_err(any_err)
    }

    /// The engine state's digest (FNV-1a of positions, velocities, times) as 16 hex digits, as summary.json's
    /// state_digests: equal digests mean bitwise-equal trajectories.
    #[getter]
    fn state_digest(&self) -> String {
        format!("{:016x}", self.sim.engine().state_digest())
    }
    /// Number of small disks N.
    #[getter]
    fn disk_count(&self) -> usize {
        self.sim.engine().disk_count()
    }
    /// Intervals measured so far.
    #[getter]
    fn intervals_done(&self) -> usize {
        self.sim.records().len()
    }
    /// Whether the warm-up is done.
    #[getter]
    fn is_warmed_up(&self) -> bool {
        self.sim.is_warmed_up()
    }
    /// The seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.sim.seed()
    }
    /// Intruder names, in input order.
    #[getter]
    fn intruder_names(&self) -> Vec<String> {
        self.sim.intruder_names().to_vec()
    }
    /// Packing fraction over the free area.
    #[getter]
    fn phi(&self) -> f64 {
        self.description.phi
    }
    /// Restitution.
    #[getter]
    fn alpha(&self) -> f64 {
        self.description.alpha
    }
    /// The MD settings (the [md] keys) as a dict.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.description.settings)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }
    fn __repr__(&self) -> String {
        format!(
            "Simulation(phi={:?}, alpha={:?}, N={}, intruders={:?}, seed={}, intervals_done={})",
            self.description.phi,
            self.description.alpha,
            self.sim.engine().disk_count(),
            self.sim.intruder_names(),
            self.sim.seed(),
            self.sim.records().len()
        )
    }
}

impl PyConfiguration {
    fn clone_parts(&self) -> (ConfigFile, Configuration) {
        (self.file.clone(), self.configuration.clone())
    }
}

// ------------------------------------------------------------------------------------------------ module

/// grancasimir: fluctuation-induced (Casimir-like) forces between intruders in a randomly driven granular fluid
/// (Shaebani, Sarabadani & Wolf, PRL 108, 198001 (2012)) - the Rust library, from Python.
///
/// Reduced units: small-disk radius r = 1, mass m = 1, temperatures in units of the mean-field steady temperature
/// T_0; forces in T_0/r, 2D pressures in T_0/r^2, wavenumbers in 1/r. A Cartesian force component is the force ON
/// an intruder along +x or +y; SSW12's pair force F_AB = -(f_A . e_AB) is > 0 for repulsion.
#[pymodule]
fn _grancasimir(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("BUILD_COMMIT", grancasimir::BUILD_COMMIT)?;
    m.add("CONVENTIONS", grancasimir::study::model::CONVENTIONS)?;
    m.add_class::<PyStatePoint>()?;
    m.add_class::<PyModel>()?;
    m.add_class::<PyConfiguration>()?;
    m.add_class::<PyForces>()?;
    m.add_class::<PyPressureTable>()?;
    m.add_class::<PySimulation>()?;
    m.add_function(wrap_pyfunction!(state, m)?)?;
    m.add_function(wrap_pyfunction!(structure, m)?)?;
    m.add_function(wrap_pyfunction!(forces, m)?)?;
    m.add_function(wrap_pyfunction!(pair_force, m)?)?;
    m.add_function(wrap_pyfunction!(nonadditivity, m)?)?;
    m.add_function(wrap_pyfunction!(sign_change_packing_fraction, m)?)?;
    m.add_function(wrap_pyfunction!(phase_slice, m)?)?;
    m.add_function(wrap_pyfunction!(force_field, m)?)?;
    Ok(())
}
