//! The homogeneous driven state of one state point (docs/theory.md section 7.2): the fluid settings shared with
//! the structure study, and the state table as text.

use crate::config::{ConfigFile, StateOverrides};
use crate::state_point::StatePoint;
use crate::theory::{
    DrivenFluid, EquationOfStateModel, MeanFreePath, ModelOptions, TransportModel,
};
use anyhow::Context;
use std::path::PathBuf;

/// Default restitution when neither the settings nor the file give one (the SSW12 reference system).
pub const DEFAULT_RESTITUTION: f64 = 0.8;

/// State-point (except phi) and model settings shared by the state and structure studies; each one given
/// overrides the configuration file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FluidSettings {
    /// Restitution coefficient alpha, 0 < alpha <= 1 [default 0.8].
    pub alpha: Option<f64>,
    /// Driving strength xi (units T^{3/4} m^{-3/4} r^{-1/2}); T_0 follows from energy balance (section 2).
    pub xi: Option<f64>,
    /// Mean-field temperature T_0 (sets the temperature unit) [default 1].
    pub temperature: Option<f64>,
    /// Small-disk radius r [default 1].
    pub radius: Option<f64>,
    /// TOML configuration file (keys phi, alpha, radius, xi, temperature, k, k_min, k_max, points, `[model]`).
    pub config: Option<PathBuf>,
    /// Include the kick noise in the temperature equation (docs/theory.md section 4.2; default off).
    pub kick_t_noise: bool,
    /// Mean-free-path definition for the cutoff r* = max(2r, l).
    pub mean_free_path: Option<MeanFreePath>,
    /// Transport-coefficient set.
    pub transport: Option<TransportModel>,
    /// Apply the Sonine correction (1 + 3 a_2/16) to the cooling rate (default off).
    pub sonine: bool,
    /// Equation of state (docs/theory.md section 2.1).
    pub eos: Option<EquationOfStateModel>,
    /// Couple the density-gradient heat flux of the transport set (docs/theory.md section 3.4; default off).
    pub density_heat_flux: bool,
}

impl FluidSettings {
    /// Load the configuration file (if any).
    ///
    /// # Errors
    /// A missing or malformed file.
    pub fn load_config(&self) -> anyhow::Result<ConfigFile> {
        Ok(ConfigFile::load_optional(self.config.as_deref())?)
    }

    /// The model options: the file's `[model]` section overridden by the settings.
    pub fn model_options(&self, config: &ConfigFile) -> ModelOptions {
        let mut options = config.model;
        if self.kick_t_noise {
            options.kick_temperature_noise = true;
        }
        if let Some(m) = self.mean_free_path {
            options.mean_free_path = m;
        }
        if let Some(t) = self.transport {
            options.transport = t;
        }
        if self.sonine {
            options.sonine_correction = true;
        }
        if let Some(eos) = self.eos {
            options.equation_of_state = eos;
        }
        if self.density_heat_flux {
            options.density_heat_flux = true;
        }
        options
    }

    /// The state point at packing fraction `phi` (given, else the file's).
    ///
    /// # Errors
    /// A missing or invalid parameter.
    pub fn state_point(&self, phi: Option<f64>, config: &ConfigFile) -> anyhow::Result<StatePoint> {
        let flags = StateOverrides {
            phi,
            alpha: self.alpha,
            radius: self.radius,
            xi: self.xi,
            temperature: self.temperature,
        };
        Ok(config.state_point(flags, (None, Some(DEFAULT_RESTITUTION)))?)
    }
}

/// The driven fluid at packing fraction `phi` (else the file's) with the settings `fluid`.
///
/// # Errors
/// A bad configuration file, an invalid or unstable state point.
pub fn homogeneous_state(phi: Option<f64>, fluid: &FluidSettings) -> anyhow::Result<DrivenFluid> {
    let config = fluid.load_config()?;
    let point = fluid.state_point(phi, &config)?;
    let options = fluid.model_options(&config);
    let fluid = DrivenFluid::new(&point, &options).context("building the driven fluid")?;
    check_finite_table(&fluid)?;
    Ok(fluid)
}

/// Extreme units (a radius or temperature far from 1) can take a quantity of the table past double precision:
/// an error naming the units and the first such quantity, rather than a table with inf in it. The transverse
/// length of an undriven (elastic) fluid is infinite by definition and passes.
fn check_finite_table(fluid: &DrivenFluid) -> anyhow::Result<()> {
    fn first_null(value: &serde_json::Value, path: &str) -> Option<String> {
        match value {
            serde_json::Value::Null => Some(path.to_string()),
            serde_json::Value::Object(map) => map.iter().find_map(|(k, v)| {
                let key = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                first_null(v, &key)
            }),
            _ => None,
        }
    }
    // Non-finite numbers serialise as null.
    let mut table = serde_json::to_value(fluid.table())?;
    let p = fluid.state_point();
    if p.restitution() == 1.0 {
        if let Some(map) = table.as_object_mut() {
            map.remove("transverse_correlation_length");
        }
    }
    match first_null(&table, "") {
        None => Ok(()),
        Some(quantity) => Err(crate::Error::invalid(
            "radius / xi / temperature",
            format!(
                "`{quantity}` of the state table leaves double precision in these units (radius {}, T_0 = {}, \
                 phi = {}): give lengths and the temperature in units nearer 1",
                crate::error::show_value(p.disk_radius()),
                crate::error::show_value(fluid.temperature()),
                p.packing_fraction()
            ),
        )
        .into()),
    }
}

/// The state table as text: one `quantity  symbol  value  unit` line each (docs/theory.md section 7.2).
pub fn format_table(fluid: &DrivenFluid) -> String {
    let t = fluid.table();
    let p = fluid.state_point();
    let mut out = String::new();
    out.push_str(&format!(
        "# grancasimir {}: homogeneous driven state (docs/theory.md sections 2-5)\n",
        env!("CARGO_PKG_VERSION")
    ));
    let driving = match p.driving() {
        crate::state_point::Driving::Strength(xi) => {
            format!("T_0 = {} from xi = {xi}", t.temperature)
        }
        crate::state_point::Driving::Temperature(t0) => format!("T_0 = {t0} given"),
    };
    out.push_str(&format!(
        "# units: r = {} (length), m = {} (mass), energies in the temperature unit; {driving}\n",
        p.disk_radius(),
        p.disk_mass(),
    ));
    out.push_str(&format!("# model: {}\n", fluid.options().describe()));
    let mfp_symbol = match fluid.options().mean_free_path {
        MeanFreePath::MeanSpeed => "l*",
        MeanFreePath::ThermalSpeed => "l_0",
    };
    let rows: Vec<(&str, &str, f64, &str)> = vec![
        ("packing fraction", "phi", t.packing_fraction, "-"),
        ("restitution", "alpha", t.restitution, "-"),
        ("number density", "n", t.number_density, "1/r^2"),
        ("contact value (of the EOS)", "chi", t.contact_value, "-"),
        (
            "density exponent of omega",
            "g_n",
            t.collision_density_exponent,
            "-",
        ),
        ("mean-field temperature", "T_0", t.temperature, "T"),
        (
            "driving strength",
            "xi",
            t.driving_strength,
            "T^3/4 m^-3/4 r^-1/2",
        ),
        (
            "Enskog collision frequency",
            "omega",
            t.collision_frequency,
            "(T/m)^1/2 / r",
        ),
        (
            "cooling rate",
            "gamma_0 omega",
            t.cooling_rate,
            "(T/m)^1/2 / r",
        ),
        ("mean free path", mfp_symbol, t.mean_free_path, "r"),
        ("cutoff max(2r, l)", "r*", t.cutoff_length, "r"),
        (
            "compressibility factor",
            "Z = f/n",
            t.compressibility_factor,
            "-",
        ),
        ("EOS slope", "f'", t.first_derivative, "-"),
        (
            "EOS curvature",
            "n f''",
            t.density_times_second_derivative,
            "-",
        ),
        (
            "shear viscosity",
            "eta",
            t.transport.shear_viscosity,
            "(m T)^1/2 / r",
        ),
        (
            "bulk viscosity",
            "kappa",
            t.transport.bulk_viscosity,
            "(m T)^1/2 / r",
        ),
        (
            "thermal conductivity",
            "lambda",
            t.transport.thermal_conductivity,
            "(T/m)^1/2 / r",
        ),
        (
            "kinematic viscosity",
            "nu",
            t.transport.kinematic_viscosity,
            "r (T/m)^1/2",
        ),
        (
            "longitudinal viscosity",
            "nu_l",
            t.transport.longitudinal_viscosity,
            "r (T/m)^1/2",
        ),
        (
            "thermal diffusivity",
            "D_T",
            t.transport.thermal_diffusivity,
            "r (T/m)^1/2",
        ),
        (
            "transverse length",
            "xi_perp",
            t.transverse_correlation_length,
            "r",
        ),
        (
            // docs/theory.md 3.4: with the density-gradient heat flux the plateau is the model's large-k limit.
            if fluid.hydrodynamics().couples_density_heat_flux() {
                "plateau (large-k limit)"
            } else {
                "equilibrium plateau"
            },
            "g_eq",
            t.equilibrium_plateau,
            "T",
        ),
        ("density amplitude", "S2", t.density_amplitude, "-"),
        ("integrand amplitude", "G2", t.integrand_amplitude, "T/r^2"),
        ("Sonine factor", "1+3a_2/16", t.sonine_factor, "-"),
    ];
    let mut rows = rows;
    // docs/theory.md 3.4: mu of the inelastic transport sets (not listed when zero, as for the elastic set).
    if t.transport.density_heat_conductivity != 0.0 {
        rows.insert(
            rows.len() - 5,
            (
                "density heat conductivity",
                "mu",
                t.transport.density_heat_conductivity,
                "T^3/2 m^-1/2 r",
            ),
        );
    }
    out.push_str(&format!(
        "{:<28} {:<14} {:>14}  {}\n",
        "quantity", "symbol", "value", "unit"
    ));
    for (name, symbol, value, unit) in rows {
        out.push_str(&format!(
            "{name:<28} {symbol:<14} {:>14}  {unit}\n",
            format_value(value)
        ));
    }
    out
}

fn format_value(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-2 || v.abs() >= 1e5) {
        format!("{v:.5e}")
    } else {
        format!("{v:.6}")
    }
}
