//! The homogeneous randomly driven fluid and its structure factors: [`DrivenFluid`] gathers the mean-field state
//! (docs/theory.md section 2), the transport coefficients (section 3), the linear fluctuating hydrodynamics
//! (section 4) and the pressure-fluctuation integrand `g(k)` (section 5) of one state point.

use crate::error::{Error, Result};
use crate::math::roots::brent;
use crate::state_point::{Driving, StatePoint};
use crate::theory::equation_of_state::EquationOfState;
use crate::theory::hydrodynamics::LinearHydrodynamics;
pub use crate::theory::hydrodynamics::StructureFactors;
use crate::theory::options::{EquationOfStateModel, MeanFreePath, ModelOptions};
use crate::theory::transport::{Transport, TransportCoefficients, TransportState};
use std::f64::consts::PI;

/// Multiplicative factors applied to the kinematic transport coefficients, for sensitivity studies
/// (docs/theory.md section 7.6). All default to 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransportScaling {
    /// Factor on `nu`.
    pub kinematic_viscosity: f64,
    /// Factor on `nu_l`.
    pub longitudinal_viscosity: f64,
    /// Factor on `D_T`.
    pub thermal_diffusivity: f64,
}

impl Default for TransportScaling {
    fn default() -> Self {
        TransportScaling {
            kinematic_viscosity: 1.0,
            longitudinal_viscosity: 1.0,
            thermal_diffusivity: 1.0,
        }
    }
}

/// The Sonine coefficient of the heated steady state in 2D (docs/theory.md section 2):
/// `a_2 = 16 (1-alpha)(1 - 2 alpha^2) / (73 + 56 d - 24 d alpha - 105 alpha + 30 (1-alpha) alpha^2)`, `d = 2`.
pub fn sonine_coefficient(restitution: f64) -> f64 {
    let (a, d) = (restitution, 2.0);
    16.0 * (1.0 - a) * (1.0 - 2.0 * a * a)
        / (73.0 + 56.0 * d - 24.0 * d * a - 105.0 * a + 30.0 * (1.0 - a) * a * a)
}

/// All k-independent quantities of one state point (docs/theory.md section 7.2 table, plus extras).
/// Units are the reduced ones (r = m = 1, energies in the temperature unit).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StateTable {
    /// `phi` (dimensionless).
    pub packing_fraction: f64,
    /// `alpha` (dimensionless).
    pub restitution: f64,
    /// `n` (1/area).
    pub number_density: f64,
    /// `chi` (dimensionless).
    pub contact_value: f64,
    /// `g_n = 1 + phi chi'/chi` (dimensionless).
    pub collision_density_exponent: f64,
    /// `omega` at `T_0` (1/time).
    pub collision_frequency: f64,
    /// `gamma_0 omega` (1/time), with the Sonine factor if on.
    pub cooling_rate: f64,
    /// Mean free path `l*` or `l_0` per the options (length).
    pub mean_free_path: f64,
    /// `r* = max(2r, l)` (length).
    pub cutoff_length: f64,
    /// `Z = f/n` (dimensionless).
    pub compressibility_factor: f64,
    /// `f'` (dimensionless).
    pub first_derivative: f64,
    /// `n f''` (dimensionless).
    pub density_times_second_derivative: f64,
    /// `nu`, `nu_l`, `D_T` and the raw coefficients (after any scaling).
    pub transport: Transport,
    /// `xi_perp = sqrt(nu/(gamma_0 omega))` (length), section 4.3.
    pub transverse_correlation_length: f64,
    /// `g_eq = (1/2) T f'' n/f'` (energy).
    pub equilibrium_plateau: f64,
    /// `T_0` (energy).
    pub temperature: f64,
    /// `xi` (length / time^{3/2}).
    pub driving_strength: f64,
    /// `S2 = lim k^2 S_nn` (dimensionless).
    pub density_amplitude: f64,
    /// `G2 = lim k^2 g` (energy / area).
    pub integrand_amplitude: f64,
    /// The Sonine factor `1 + 3 a_2/16` applied to the cooling rate (1 if switched off).
    pub sonine_factor: f64,
}

/// The homogeneous driven fluid at one state point and set of model options. Built once; every per-k quantity
/// is a few dozen flops (everything k-independent is precomputed in [`DrivenFluid::new`]).
#[derive(Debug, Clone)]
pub struct DrivenFluid {
    point: StatePoint,
    options: ModelOptions,
    scaling: TransportScaling,
    eos: EquationOfState,
    transport: Transport,
    hydrodynamics: LinearHydrodynamics,
    temperature: f64,
    collision_frequency: f64,
    sonine_factor: f64,
    mean_free_path: f64,
    cutoff_length: f64,
    equilibrium_plateau: f64,
    density_amplitude: f64,
    integrand_amplitude: f64,
    // g(k) = f' S_nT + (1/2) T f'' S_nn
    integrand_nt: f64,
    integrand_nn: f64,
}

impl DrivenFluid {
    /// Build the fluid at `point` with `options` (docs/theory.md sections 2-5).
    ///
    /// # Errors
    /// [`Error::Numerical`] if the homogeneous state is not linearly stable (`3 f' - 2 g_n f/n <= 0`,
    /// section 4.5), which does not happen for `0 < phi < 0.75`.
    pub fn new(point: &StatePoint, options: &ModelOptions) -> Result<Self> {
        Self::build(point, options, TransportScaling::default())
    }

    /// The same fluid with `nu`, `nu_l` and `D_T` multiplied by the given factors (section 7.6 sensitivity).
    ///
    /// # Errors
    /// [`Error::OutOfRange`] unless every factor is positive and finite.
    pub fn with_transport_scaling(
        &self,
        kinematic_viscosity: f64,
        longitudinal_viscosity: f64,
        thermal_diffusivity: f64,
    ) -> Result<Self> {
        for (name, value) in [
            ("nu scale", kinematic_viscosity),
            ("nu_l scale", longitudinal_viscosity),
            ("D_T scale", thermal_diffusivity),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::out_of_range(name, value, "> 0 (finite)"));
            }
        }
        Self::build(
            &self.point,
            &self.options,
            TransportScaling {
                kinematic_viscosity,
                longitudinal_viscosity,
                thermal_diffusivity,
            },
        )
    }

    fn build(
        point: &StatePoint,
        options: &ModelOptions,
        scaling: TransportScaling,
    ) -> Result<Self> {
        let phi = point.packing_fraction();
        let r = point.disk_radius();
        let m = point.disk_mass();
        let eos = EquationOfState::of_model(phi, r, options.equation_of_state);
        // Section 2.1: the collision frequency is proportional to chi, so with another equation of state than
        // Henderson's (the state point's) omega scales by chi/chi_H and, at given xi, T_0 by (chi_H/chi)^(2/3);
        // for Henderson's the ratio is exactly 1.
        let chi_ratio = eos.contact_value / point.contact_value();
        let n = eos.number_density;
        // Section 2: the Sonine factor multiplies the cooling rate; with xi given, T_0 scales as factor^{-2/3}.
        let sonine_factor = if options.sonine_correction {
            1.0 + 3.0 * sonine_coefficient(point.restitution()) / 16.0
        } else {
            1.0
        };
        let temperature = match point.driving() {
            Driving::Strength(_) => {
                point.mean_field_temperature() * (sonine_factor * chi_ratio).powf(-2.0 / 3.0)
            }
            Driving::Temperature(t) => t,
        };
        let omega = point.enskog_collision_frequency(temperature) * chi_ratio;
        let cooling_rate = point.cooling_prefactor() * omega * sonine_factor;
        // Section 2: mean free path and cutoff r* = max(2r, l).
        let mean_free_path = match options.mean_free_path {
            MeanFreePath::MeanSpeed => (PI * temperature / (2.0 * m)).sqrt() / omega,
            MeanFreePath::ThermalSpeed => (2.0 * temperature / m).sqrt() / omega,
        };
        let cutoff_length = mean_free_path.max(2.0 * r);
        // Sections 3.2 and 3.4, with the sensitivity factors. The hydrodynamics takes eta, kappa and lambda of
        // the set; its mu enters M_Tn only with the switch `density_heat_flux` (section 3.4: with the noise of
        // section 4.2 the structure factors then do not tend to local equilibrium at large k).
        let mut transport = options.transport.coefficients(&TransportState {
            packing_fraction: phi,
            restitution: point.restitution(),
            contact_value: eos.contact_value,
            collision_density_exponent: eos.collision_density_exponent,
            temperature,
            disk_radius: r,
            disk_mass: m,
        });
        for (name, value) in [
            ("shear viscosity eta", transport.shear_viscosity),
            (
                "longitudinal viscosity nu_l",
                transport.longitudinal_viscosity,
            ),
            (
                "thermal conductivity lambda",
                transport.thermal_conductivity,
            ),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::numerical(
                    "transport coefficients",
                    format!(
                        "the transport set {:?} gives {name} = {value} at phi = {phi}, alpha = {} (it must be \
                         positive; docs/theory.md section 3.4)",
                        options.transport,
                        point.restitution()
                    ),
                ));
            }
        }
        transport.kinematic_viscosity *= scaling.kinematic_viscosity;
        transport.longitudinal_viscosity *= scaling.longitudinal_viscosity;
        transport.thermal_diffusivity *= scaling.thermal_diffusivity;
        let f = eos.pressure_over_temperature;
        let f1 = eos.first_derivative;
        let g_n = eos.collision_density_exponent;
        let t = temperature;
        // Section 4.4 coefficients; xi^2 = 2 gamma_0 omega T/m (section 2).
        let hydrodynamics = LinearHydrodynamics {
            number_density: n,
            temperature: t,
            disk_mass: m,
            cooling_rate,
            density_cooling: 2.0 * cooling_rate * g_n * t / n,
            density_heat_diffusivity: if options.density_heat_flux {
                transport.density_heat_diffusivity
            } else {
                0.0
            },
            pressure_coupling: t * f / n,
            isothermal_coupling: t * f1 / (m * n),
            thermal_coupling: f / (m * n),
            kinematic_viscosity: transport.kinematic_viscosity,
            longitudinal_viscosity: transport.longitudinal_viscosity,
            thermal_diffusivity: transport.thermal_diffusivity,
            driving_variance: 2.0 * cooling_rate * t / m,
            kick_temperature_noise: options.kick_temperature_noise,
        };
        // Section 4.5 stability: W(0) proportional to 3 f' - 2 g_n f/n.
        let stability = 3.0 * f1 - 2.0 * g_n * f / n;
        if stability.is_nan() || stability <= 0.0 {
            return Err(Error::numerical(
                "driven fluid",
                format!("homogeneous state not linearly stable at phi = {phi}: 3 f' - 2 g_n f/n = {stability}"),
            ));
        }
        // Section 4.6: S2 = lim k^2 S_nn = n Q_l(0) B(0)^3 / (2 W(0) E), E = nu_l B0^2 + B0 P c2 + A c2 n.
        let h = &hydrodynamics;
        let b0 = 3.0 * cooling_rate;
        let w0 = b0 * h.isothermal_coupling - h.density_cooling * h.thermal_coupling;
        let e0 = h.longitudinal_viscosity * b0 * b0
            + b0 * h.pressure_coupling * h.thermal_coupling
            + h.density_cooling * h.thermal_coupling * n;
        let density_amplitude = if cooling_rate > 0.0 {
            n * (h.driving_variance / n) * b0.powi(3) / (2.0 * w0 * e0)
        } else {
            0.0
        };
        let f2 = eos.second_derivative;
        // Section 5.2: the plateau g_eq that g tends to at large k, (1/2) T f'' n/f' at local equilibrium; with
        // the density-gradient heat flux the large-k limit of section 3.4, f' S_nT + (1/2) T f'' S_nn there.
        // (Without the coupling the closed form, so that the default plateau stays what it always was.)
        let equilibrium_plateau = if hydrodynamics.couples_density_heat_flux() {
            let Some((s_nn, s_nt)) = hydrodynamics.large_k_limit() else {
                return Err(Error::numerical(
                    "driven fluid",
                    format!(
                        "with density_heat_flux the state at phi = {phi}, alpha = {} is unstable at large k: \
                         D_T c1 - (mu/n) c2 = {} must be positive (docs/theory.md section 3.4)",
                        point.restitution(),
                        hydrodynamics.large_k_margin()
                    ),
                ));
            };
            f1 * s_nt + 0.5 * t * f2 * s_nn
        } else {
            0.5 * t * f2 * n / f1
        };
        // Section 5.3: G2 = T S2 [ (1/2) f'' - (2/3) g_n f'/n ].
        let integrand_amplitude = t * density_amplitude * eos.slaved_bracket();
        Ok(DrivenFluid {
            point: *point,
            options: *options,
            scaling,
            eos,
            transport,
            hydrodynamics,
            temperature,
            collision_frequency: omega,
            sonine_factor,
            mean_free_path,
            cutoff_length,
            equilibrium_plateau,
            density_amplitude,
            integrand_amplitude,
            integrand_nt: f1,
            integrand_nn: 0.5 * t * f2,
        })
    }

    /// The state point.
    pub fn state_point(&self) -> &StatePoint {
        &self.point
    }
    /// The model options.
    pub fn options(&self) -> &ModelOptions {
        &self.options
    }
    /// The transport scaling factors (all 1 unless set by [`DrivenFluid::with_transport_scaling`]).
    pub fn transport_scaling(&self) -> TransportScaling {
        self.scaling
    }
    /// The equation of state at this density.
    pub fn equation_of_state(&self) -> &EquationOfState {
        &self.eos
    }
    /// The transport coefficients at `T_0` (after scaling).
    pub fn transport(&self) -> &Transport {
        &self.transport
    }
    /// The linearised hydrodynamic coefficients (section 4).
    pub fn hydrodynamics(&self) -> &LinearHydrodynamics {
        &self.hydrodynamics
    }
    /// `T_0`, the mean-field temperature used in the structure factors (energy; section 2).
    pub fn temperature(&self) -> f64 {
        self.temperature
    }
    /// Enskog collision frequency `omega` at `T_0` (1/time; section 2).
    pub fn collision_frequency(&self) -> f64 {
        self.collision_frequency
    }
    /// `gamma_0 omega` (1/time), including the Sonine factor if switched on (section 2).
    pub fn cooling_rate(&self) -> f64 {
        self.hydrodynamics.cooling_rate
    }
    /// Mean free path `l* = <|v|>/omega` or `l_0 = v_0/omega` per `options.mean_free_path` (length; section 2).
    pub fn mean_free_path(&self) -> f64 {
        self.mean_free_path
    }
    /// Cutoff `r* = max(2r, l)` (length; section 6.1).
    pub fn cutoff_length(&self) -> f64 {
        self.cutoff_length
    }

    /// Closed-form structure factors at wavenumber `k > 0` (sections 4.3 and 4.5), raw reduced units.
    pub fn structure_factors(&self, k: f64) -> StructureFactors {
        self.hydrodynamics.structure_factors(k)
    }

    /// Structure factors from the generic Lyapunov solver (section 4.4); agrees with
    /// [`DrivenFluid::structure_factors`] to about 1e-10 relative.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] for `k <= 0` or non-finite; [`Error::Numerical`] if the solve fails.
    pub fn structure_factors_lyapunov(&self, k: f64) -> Result<StructureFactors> {
        if !(k.is_finite() && k > 0.0) {
            return Err(Error::out_of_range("k", k, "k > 0 (finite)"));
        }
        self.hydrodynamics.structure_factors_lyapunov(k)
    }

    /// The integrand `g(k) = f' S_nT + (1/2) T f'' S_nn` (energy; section 5.2).
    pub fn integrand(&self, k: f64) -> f64 {
        let s = self.hydrodynamics.structure_factors(k);
        self.integrand_nt * s.s_nt + self.integrand_nn * s.s_nn
    }

    /// The plateau `g_eq` that `g` tends to at large k and the force subtracts (energy; section 5.2): the
    /// local-equilibrium `(1/2) T f'' n/f'`, or with `density_heat_flux` the large-k limit of section 3.4.
    pub fn equilibrium_plateau(&self) -> f64 {
        self.equilibrium_plateau
    }

    /// `g_ex(k) = g(k) - g_eq` (energy; section 5.2). Fast: a few dozen flops per call.
    pub fn excess_integrand(&self, k: f64) -> f64 {
        self.integrand(k) - self.equilibrium_plateau
    }

    /// `S2 = lim_{k->0} k^2 S_nn` (dimensionless; section 4.6). Zero in the elastic limit.
    pub fn density_amplitude(&self) -> f64 {
        self.density_amplitude
    }

    /// `G2 = lim_{k->0} k^2 g = T S2 [(1/2) f'' - (2/3) g_n f'/n]` (energy/area; section 5.3).
    pub fn integrand_amplitude(&self) -> f64 {
        self.integrand_amplitude
    }

    /// All quantities of the section 7.2 state table.
    pub fn table(&self) -> StateTable {
        let cooling_rate = self.cooling_rate();
        StateTable {
            packing_fraction: self.point.packing_fraction(),
            restitution: self.point.restitution(),
            number_density: self.eos.number_density,
            contact_value: self.eos.contact_value,
            collision_density_exponent: self.eos.collision_density_exponent,
            collision_frequency: self.collision_frequency,
            cooling_rate,
            mean_free_path: self.mean_free_path,
            cutoff_length: self.cutoff_length,
            compressibility_factor: self.eos.compressibility_factor,
            first_derivative: self.eos.first_derivative,
            density_times_second_derivative: self.eos.number_density * self.eos.second_derivative,
            transport: self.transport,
            transverse_correlation_length: if cooling_rate > 0.0 {
                (self.transport.kinematic_viscosity / cooling_rate).sqrt()
            } else {
                f64::INFINITY
            },
            equilibrium_plateau: self.equilibrium_plateau,
            temperature: self.temperature,
            driving_strength: (self.hydrodynamics.driving_variance).sqrt(),
            density_amplitude: self.density_amplitude,
            integrand_amplitude: self.integrand_amplitude,
            sonine_factor: self.sonine_factor,
        }
    }
}

/// The sign-change density `phi*` where the slaved bracket `(1/2) f'' - (2/3) g_n f'/n` (and so `G2`) changes
/// sign (docs/theory.md section 5.3): 0.5707 for the Verlet–Levesque EOS with Henderson chi. Independent of
/// alpha, T, the geometry and the transport coefficients.
///
/// # Errors
/// [`Error::Numerical`] if the root is not bracketed in `[0.3, 0.7]` (cannot happen for this EOS).
pub fn critical_packing_fraction() -> Result<f64> {
    critical_packing_fraction_of(EquationOfStateModel::Henderson)
}

/// As [`critical_packing_fraction`] for the equation of state `model`: 0.5707 (Henderson), 0.5958 (Luding).
///
/// # Errors
/// [`Error::Numerical`] if the root is not bracketed in `[0.3, 0.7]`.
pub fn critical_packing_fraction_of(model: EquationOfStateModel) -> Result<f64> {
    brent(
        |phi| EquationOfState::of_model(phi, 1.0, model).slaved_bracket(),
        0.3,
        0.7,
        1e-13,
    )
    .map(|root| root.value)
}
