//! Model switches of the theory (docs/theory.md section 9), with their defaults. They serialise in kebab-case so
//! that the TOML `[model]` section and the CLI flags spell values alike (the command line's parsers of them are
//! in `cli::values`, their names for the bindings in `study::parse`).

use serde::{Deserialize, Serialize};

/// k dependence of the integrand used in the force (docs/theory.md section 9, item 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KDependence {
    /// Level 1: the full `g_ex(k)` from the closed forms of section 4.5 (default).
    #[default]
    Full,
    /// Level 0: only the leading `G2 / k^2` term (section 6.4); `phi_c = 0.5707` always.
    SmallK,
}

/// Normalisation of SSW12 Eq. (1)/(2) (docs/theory.md section 9, item 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Normalisation {
    /// `d^2k/(2 pi)^2` over all four quadrants (default; section 6.3).
    #[default]
    Physical,
    /// Eq. (2) exactly as printed: positive quadrant, no `(2 pi)^-2` (section 6.2); `pi^2` times physical.
    Literal,
}

/// Mean-free-path definition entering the cutoff `r* = max(2r, l)` (docs/theory.md section 2, item 6 of 9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MeanFreePath {
    /// `l* = <|v|>/omega` (default).
    #[default]
    MeanSpeed,
    /// `l_0 = v_0/omega` with `v_0 = sqrt(2T/m)` (vNETP99 style, 12.8 % larger).
    ThermalSpeed,
}

/// The hard-disk fluid equation of state behind `Z`, `f'`, `f''`, the collision frequency and the transport
/// coefficients (docs/theory.md section 2.1): every one of them follows from the contact value `chi`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EquationOfStateModel {
    /// Henderson's `chi = (1 - 7 phi/16)/(1 - phi)^2`, `Z = (1 + phi^2/8)/(1 - phi)^2` (default; SSW12's).
    #[default]
    Henderson,
    /// Luding's fluid branch (PRE 63, 042201, 2001): Henderson's `chi` less `phi^3/(128 (1 - phi)^4)`; within
    /// 0.3 % of the engine's elastic pressures up to phi = 0.66 (docs/theory.md section 2.1).
    Luding,
}

impl EquationOfStateModel {
    /// The name used in TOML and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            EquationOfStateModel::Henderson => "henderson",
            EquationOfStateModel::Luding => "luding",
        }
    }

    /// Luding's correction `c(phi) = phi^3/(128 (1 - phi)^4)` to Henderson's contact value and its first two
    /// derivatives (zero for Henderson): `chi = chi_H - c`.
    pub fn contact_correction(self, packing_fraction: f64) -> [f64; 3] {
        match self {
            EquationOfStateModel::Henderson => [0.0; 3],
            EquationOfStateModel::Luding => {
                let phi = packing_fraction;
                let u = 1.0 - phi;
                let c = phi.powi(3) / (128.0 * u.powi(4));
                let c1 = (3.0 * phi * phi / u.powi(4) + 4.0 * phi.powi(3) / u.powi(5)) / 128.0;
                let c2 = (6.0 * phi / u.powi(4)
                    + 24.0 * phi * phi / u.powi(5)
                    + 20.0 * phi.powi(3) / u.powi(6))
                    / 128.0;
                [c, c1, c2]
            }
        }
    }

    /// The contact value `chi(phi)` of this equation of state (dimensionless).
    pub fn contact_value(self, packing_fraction: f64) -> f64 {
        let henderson = crate::state_point::contact_value(packing_fraction);
        match self {
            EquationOfStateModel::Henderson => henderson,
            EquationOfStateModel::Luding => {
                henderson - self.contact_correction(packing_fraction)[0]
            }
        }
    }
}

/// Transport-coefficient set (docs/theory.md section 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TransportModel {
    /// Elastic 2D Enskog, first Sonine approximation (default; section 3.2).
    #[default]
    ElasticEnskog,
    /// Dilute (Boltzmann) inelastic set of the white-noise-driven gas, after Garzó & Montanero, Physica A 313,
    /// 336 (2002): `chi = 1`, no collisional transfer, `mu != 0` (section 3.4).
    GarzoMontanero,
    /// Dense (Enskog) inelastic set of the driven fluid after Garzó, Chamorro & Vega Reyes, PRE 87, 032201 (2013),
    /// in the limit of a bath without friction (pure white noise) at its steady state; `mu != 0` (section 3.4).
    GarzoChamorroVegaReyes,
}

/// How the pressure of the free fluid around an intruder becomes a force when several intruders (and the periodic
/// images) shape the free space (docs/theory.md section 6.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GeometryRule {
    /// Proximity-force rule (default): the pressure at each surface point is `p(l)` of the free length `l` of the
    /// ray along the outward normal to the first obstacle; rotation covariant.
    #[default]
    Normal,
    /// SSW12's chord construction averaged over every orientation of the frame; rotation covariant.
    Frames,
    /// SSW12's chord construction along the box axes only, taken literally (the paper's Eq. (2); depends on the
    /// orientation of the frame: a diagonal pair feels nothing).
    Axis,
}

impl GeometryRule {
    /// Every rule, default first.
    pub const ALL: [GeometryRule; 3] = [
        GeometryRule::Normal,
        GeometryRule::Frames,
        GeometryRule::Axis,
    ];

    /// The name used in configuration files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            GeometryRule::Normal => "normal",
            GeometryRule::Frames => "frames",
            GeometryRule::Axis => "axis",
        }
    }
}

/// All model switches, with the defaults of docs/theory.md section 9.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default, rename_all = "snake_case")]
pub struct ModelOptions {
    /// k dependence of the integrand (`model` in TOML): `full` or `small-k`.
    #[serde(rename = "model")]
    pub k_dependence: KDependence,
    /// Normalisation of Eq. (2): `physical` or `literal`.
    pub normalisation: Normalisation,
    /// Subtract the local-equilibrium plateau `g_eq` (default true).
    pub subtract_equilibrium: bool,
    /// Kick noise in the temperature equation (default false; section 4.2).
    #[serde(rename = "kick_t_noise")]
    pub kick_temperature_noise: bool,
    /// Mean-free-path definition for the cutoff.
    pub mean_free_path: MeanFreePath,
    /// Transport coefficients.
    pub transport: TransportModel,
    /// Sonine correction `(1 + 3 a_2/16)` of the cooling rate (default false; section 2).
    pub sonine_correction: bool,
    /// Geometry rule of the force on several intruders: `normal` (default), `frames` or `axis` (section 6.5).
    pub geometry: GeometryRule,
    /// Equation of state (`eos` in TOML): `henderson` (default) or `luding` (section 2.1).
    #[serde(rename = "eos")]
    pub equation_of_state: EquationOfStateModel,
    /// Couple the transport set's density-gradient heat flux `q = -mu grad n` into the hydrodynamics, with the
    /// plateau `g_eq` taken as the model's own large-k limit (default false; section 3.4). Changes nothing with
    /// the elastic set, whose `mu` is zero.
    pub density_heat_flux: bool,
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions {
            k_dependence: KDependence::Full,
            normalisation: Normalisation::Physical,
            subtract_equilibrium: true,
            kick_temperature_noise: false,
            mean_free_path: MeanFreePath::MeanSpeed,
            transport: TransportModel::ElasticEnskog,
            sonine_correction: false,
            geometry: GeometryRule::Normal,
            equation_of_state: EquationOfStateModel::Henderson,
            density_heat_flux: false,
        }
    }
}

impl ModelOptions {
    /// One line describing the switches, for `#` header lines of output files.
    pub fn describe(&self) -> String {
        // The density-gradient heat flux is named only when it is on, so that the model lines of every output
        // written before the switch existed still read as what they are.
        let density_heat_flux = if self.density_heat_flux {
            " density_heat_flux=true"
        } else {
            ""
        };
        format!(
            "model={:?} normalisation={:?} subtract_equilibrium={} kick_t_noise={} mean_free_path={:?} \
             transport={:?} sonine_correction={} geometry={} eos={}{}",
            self.k_dependence,
            self.normalisation,
            self.subtract_equilibrium,
            self.kick_temperature_noise,
            self.mean_free_path,
            self.transport,
            self.sonine_correction,
            self.geometry.name(),
            self.equation_of_state.name(),
            density_heat_flux
        )
    }
}
