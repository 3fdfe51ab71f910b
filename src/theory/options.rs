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

/// Transport-coefficient set (docs/theory.md section 3); more sets can be added behind this enum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TransportModel {
    /// Elastic 2D Enskog, first Sonine approximation (default).
    #[default]
    ElasticEnskog,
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
        }
    }
}

impl ModelOptions {
    /// One line describing the switches, for `#` header lines of output files.
    pub fn describe(&self) -> String {
        format!(
            "model={:?} normalisation={:?} subtract_equilibrium={} kick_t_noise={} mean_free_path={:?} \
             transport={:?} sonine_correction={} geometry={}",
            self.k_dependence,
            self.normalisation,
            self.subtract_equilibrium,
            self.kick_temperature_noise,
            self.mean_free_path,
            self.transport,
            self.sonine_correction,
            self.geometry.name()
        )
    }
}
