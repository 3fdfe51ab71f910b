//! Transport coefficients of the fluid (docs/theory.md section 3), behind the [`TransportCoefficients`] trait
//! so that inelastic sets (Garzó–Dufty, driven variants; section 3.3) can be plugged in later.

use crate::state_point::contact_value;
use crate::theory::options::TransportModel;
use std::f64::consts::PI;

/// Transport coefficients at one `(n, T)`. All scale as `sqrt(T)` (docs/theory.md section 3.2).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Transport {
    /// Shear viscosity `eta` (mass / time in 2D).
    pub shear_viscosity: f64,
    /// Bulk viscosity `kappa` (mass / time in 2D).
    pub bulk_viscosity: f64,
    /// Thermal conductivity `lambda` (1/time in 2D, k_B = 1).
    pub thermal_conductivity: f64,
    /// Kinematic shear viscosity `nu = eta/(m n)` (area / time).
    pub kinematic_viscosity: f64,
    /// Longitudinal kinematic viscosity `nu_l = (eta + kappa)/(m n)` in 2D (area / time).
    pub longitudinal_viscosity: f64,
    /// Thermal diffusivity `D_T = 2 lambda/(d n) = lambda/n` in 2D (area / time).
    pub thermal_diffusivity: f64,
}

/// A transport-coefficient model: `eta, kappa, lambda, nu, nu_l, D_T` at a density and temperature.
pub trait TransportCoefficients {
    /// The coefficients at packing fraction `phi`, temperature `T`, for disks of radius `disk_radius` and mass
    /// `disk_mass`.
    fn coefficients(
        &self,
        packing_fraction: f64,
        temperature: f64,
        disk_radius: f64,
        disk_mass: f64,
    ) -> Transport;
}

/// Elastic 2D Enskog, first Sonine approximation (docs/theory.md section 3.2):
/// * `eta_0 = sqrt(mT/pi)/(2 sigma)`, `eta = eta_0 [1/chi + 2 phi + (1 + 8/pi) phi^2 chi]`;
/// * `kappa = eta_0 (16/pi) phi^2 chi`;
/// * `lambda_0 = (2/sigma) sqrt(T/(pi m))`, `lambda = lambda_0 [1/chi + 3 phi + (9/4 + 4/pi) phi^2 chi]`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ElasticEnskog;

impl TransportCoefficients for ElasticEnskog {
    fn coefficients(&self, phi: f64, t: f64, r: f64, m: f64) -> Transport {
        self.with_contact_value(phi, contact_value(phi), t, r, m)
    }
}

impl ElasticEnskog {
    /// The coefficients with the contact value `chi` of a chosen equation of state (docs/theory.md section 2.1)
    /// in place of Henderson's.
    pub fn with_contact_value(&self, phi: f64, chi: f64, t: f64, r: f64, m: f64) -> Transport {
        let sigma = 2.0 * r;
        let n = phi / (PI * r * r);
        let eta0 = (m * t / PI).sqrt() / (2.0 * sigma);
        let eta = eta0 * (1.0 / chi + 2.0 * phi + (1.0 + 8.0 / PI) * phi * phi * chi);
        let kappa = eta0 * (16.0 / PI) * phi * phi * chi;
        let lambda0 = (2.0 / sigma) * (t / (PI * m)).sqrt();
        let lambda = lambda0 * (1.0 / chi + 3.0 * phi + (2.25 + 4.0 / PI) * phi * phi * chi);
        Transport {
            shear_viscosity: eta,
            bulk_viscosity: kappa,
            thermal_conductivity: lambda,
            kinematic_viscosity: eta / (m * n),
            longitudinal_viscosity: (eta + kappa) / (m * n),
            thermal_diffusivity: lambda / n,
        }
    }
}

impl TransportModel {
    /// The coefficients of this set with the contact value `chi` of the chosen equation of state.
    pub fn with_contact_value(&self, phi: f64, chi: f64, t: f64, r: f64, m: f64) -> Transport {
        match self {
            TransportModel::ElasticEnskog => ElasticEnskog.with_contact_value(phi, chi, t, r, m),
        }
    }
}

impl TransportCoefficients for TransportModel {
    fn coefficients(&self, phi: f64, t: f64, r: f64, m: f64) -> Transport {
        match self {
            TransportModel::ElasticEnskog => ElasticEnskog.coefficients(phi, t, r, m),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kappa_closed_form_and_sqrt_t_scaling() {
        // docs/theory.md section 3.2: kappa = (sqrt(pi)/2) n^2 sigma^3 chi sqrt(mT).
        let (phi, r, m, t) = (0.4, 1.3, 2.0, 1.7);
        let c = ElasticEnskog.coefficients(phi, t, r, m);
        let n = phi / (PI * r * r);
        let expected =
            PI.sqrt() / 2.0 * n * n * (2.0 * r).powi(3) * contact_value(phi) * (m * t).sqrt();
        assert!((c.bulk_viscosity - expected).abs() < 1e-13 * expected);
        let c4 = ElasticEnskog.coefficients(phi, 4.0 * t, r, m);
        assert!((c4.thermal_diffusivity / c.thermal_diffusivity - 2.0).abs() < 1e-13);
    }
}
