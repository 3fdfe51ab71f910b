//! Transport coefficients of the fluid (docs/theory.md section 3), behind the [`TransportCoefficients`] trait:
//! the elastic 2D Enskog set (section 3.2, the default) and the inelastic sets of the white-noise-driven fluid
//! (section 3.4), dilute (Garzó–Montanero) and dense (Garzó–Chamorro–Vega Reyes, in the no-friction limit).

use crate::theory::options::TransportModel;
use std::f64::consts::PI;

/// Transport coefficients at one `(n, T)`. All scale as `sqrt(T)` (docs/theory.md section 3.2), except `mu`,
/// which scales as `T^{3/2}` (section 3.4).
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
    /// Coefficient `mu` of the heat flux from density gradients, `q = -lambda grad T - mu grad n`
    /// (energy area / time in 2D; section 3.4). Zero for the elastic set, and then left out of serialised
    /// output so that the default outputs are unchanged.
    #[serde(skip_serializing_if = "is_zero")]
    pub density_heat_conductivity: f64,
    /// `2 mu/(d n) = mu/n` in 2D (energy area^2 / time), what `M_Tn` gains per `k^2` when mu is coupled into
    /// the hydrodynamics, which only the switch `density_heat_flux` does (docs/theory.md section 3.4: with the
    /// noise of section 4.2 the structure factors then miss local equilibrium at large k). Zero for the
    /// elastic set, and then not serialised.
    #[serde(skip_serializing_if = "is_zero")]
    pub density_heat_diffusivity: f64,
}

impl Transport {
    /// The set from `eta`, `kappa`, `lambda` and `mu` of disks of mass `m` at number density `n`, with the
    /// kinematic coefficients `nu = eta/(m n)`, `nu_l = (eta + kappa)/(m n)`, `D_T = lambda/n` and `mu/n`.
    fn of(eta: f64, kappa: f64, lambda: f64, mu: f64, m: f64, n: f64) -> Self {
        Transport {
            shear_viscosity: eta,
            bulk_viscosity: kappa,
            thermal_conductivity: lambda,
            kinematic_viscosity: eta / (m * n),
            longitudinal_viscosity: (eta + kappa) / (m * n),
            thermal_diffusivity: lambda / n,
            density_heat_conductivity: mu,
            density_heat_diffusivity: mu / n,
        }
    }
}

fn is_zero(value: &f64) -> bool {
    *value == 0.0
}

/// Everything a transport set may depend on at one state point: the density, the restitution, the contact value
/// and its logarithmic density derivative of the chosen equation of state, the temperature and the disk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransportState {
    /// Packing fraction `phi` (dimensionless).
    pub packing_fraction: f64,
    /// Restitution coefficient `alpha` (dimensionless, `0 < alpha <= 1`).
    pub restitution: f64,
    /// Contact value `chi` of the pair correlation (dimensionless; section 2.1).
    pub contact_value: f64,
    /// `g_n = 1 + phi chi'/chi = d ln(n chi)/d ln n` (dimensionless; section 4.1).
    pub collision_density_exponent: f64,
    /// Temperature `T` (energy).
    pub temperature: f64,
    /// Disk radius `r` (length).
    pub disk_radius: f64,
    /// Disk mass `m` (mass).
    pub disk_mass: f64,
}

/// A transport-coefficient model: `eta, kappa, lambda, mu, nu, nu_l, D_T` at a state point.
pub trait TransportCoefficients {
    /// The coefficients at `state`.
    fn coefficients(&self, state: &TransportState) -> Transport;
}

/// Elastic 2D Enskog, first Sonine approximation (docs/theory.md section 3.2):
/// * `eta_0 = sqrt(mT/pi)/(2 sigma)`, `eta = eta_0 [1/chi + 2 phi + (1 + 8/pi) phi^2 chi]`;
/// * `kappa = eta_0 (16/pi) phi^2 chi`;
/// * `lambda_0 = (2/sigma) sqrt(T/(pi m))`, `lambda = lambda_0 [1/chi + 3 phi + (9/4 + 4/pi) phi^2 chi]`;
/// * `mu = 0`. The restitution and `g_n` of the state are not used.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ElasticEnskog;

impl TransportCoefficients for ElasticEnskog {
    fn coefficients(&self, s: &TransportState) -> Transport {
        self.with_contact_value(
            s.packing_fraction,
            s.contact_value,
            s.temperature,
            s.disk_radius,
            s.disk_mass,
        )
    }
}

/// The dilute elastic scales of section 3.2 at temperature `t` for disks of radius `r` and mass `m`:
/// `eta_0 = sqrt(mT/pi)/(2 sigma)` and `lambda_0 = (2/sigma) sqrt(T/(pi m))` (= d (d+2)/(2 (d-1)) eta_0/m =
/// 4 eta_0/m in 2D), `sigma = 2r`.
fn dilute_scales(t: f64, r: f64, m: f64) -> (f64, f64) {
    let sigma = 2.0 * r;
    (
        (m * t / PI).sqrt() / (2.0 * sigma),
        (2.0 / sigma) * (t / (PI * m)).sqrt(),
    )
}

impl ElasticEnskog {
    /// The coefficients with the contact value `chi` of a chosen equation of state (docs/theory.md section 2.1)
    /// in place of Henderson's.
    pub fn with_contact_value(&self, phi: f64, chi: f64, t: f64, r: f64, m: f64) -> Transport {
        let n = phi / (PI * r * r);
        let (eta0, lambda0) = dilute_scales(t, r, m);
        let eta = eta0 * (1.0 / chi + 2.0 * phi + (1.0 + 8.0 / PI) * phi * phi * chi);
        let kappa = eta0 * (16.0 / PI) * phi * phi * chi;
        let lambda = lambda0 * (1.0 / chi + 3.0 * phi + (2.25 + 4.0 / PI) * phi * phi * chi);
        Transport::of(eta, kappa, lambda, 0.0, m, n)
    }
}

/// How the fluid's temperature is kept up, which decides the zeroth-order time derivative in the first-order
/// Chapman–Enskog equations (docs/theory.md section 3.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Thermostat {
    /// White-noise driving without friction at its steady state (`m xi^2 = zeta T`, `xi` independent of `n`, `T`):
    /// the denominators are `nu_eta`, `nu_kappa - (3/2) zeta` and `nu_kappa`.
    WhiteNoise,
    /// The undriven homogeneous cooling state (GD99), kept only to check the d-dimensional forms against an
    /// independent 3D implementation: `nu_eta - zeta/2`, `nu_kappa - 2 zeta`, `nu_kappa - (3/2) zeta`.
    #[cfg_attr(not(test), allow(dead_code))]
    Cooling,
}

/// Reduced inelastic Enskog coefficients (first Sonine approximation, Maxwellian reference: `a_2 = 0` inside the
/// coefficients), in units of the dilute elastic ones: `eta/eta_0`, `kappa/eta_0`, `lambda/lambda_0` and
/// `mu/(T lambda_0/n)` (docs/theory.md section 3.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ReducedCoefficients {
    /// Cooling rate over `nu_0 = n T/eta_0`: `zeta* = (d+2)/(4d) chi (1 - alpha^2)`.
    pub cooling_rate: f64,
    /// `eta*`.
    pub shear_viscosity: f64,
    /// `kappa*` (bulk viscosity).
    pub bulk_viscosity: f64,
    /// `lambda*`.
    pub thermal_conductivity: f64,
    /// `mu*`.
    pub density_heat_conductivity: f64,
}

/// The d-dimensional Enskog coefficients of docs/theory.md section 3.4 (Eqs. T1-T9 there) at packing fraction
/// `phi`, contact value `chi`, `g_n = 1 + phi chi'/chi`, restitution `alpha`, in dimension `d`, for `thermostat`.
pub(crate) fn reduced_enskog(
    d: f64,
    phi: f64,
    chi: f64,
    g_n: f64,
    alpha: f64,
    thermostat: Thermostat,
) -> ReducedCoefficients {
    let a = alpha;
    let pc = phi * chi;
    // T1: the cooling rate and the two collision frequencies.
    let zeta = (d + 2.0) / (4.0 * d) * chi * (1.0 - a * a);
    let nu_eta = 3.0 / (4.0 * d) * chi * (1.0 - a + 2.0 * d / 3.0) * (1.0 + a);
    let nu_kappa = (1.0 + a) / d * chi * ((d - 1.0) / 2.0 + 3.0 * (d + 8.0) * (1.0 - a) / 16.0);
    // T2: the zeroth-order time derivative (section 3.4): white noise at its steady state keeps only the
    // gradient of the local cooling, the cooling state also the temperature dependence of the coefficients.
    let (c_eta, c_kappa, c_mu) = match thermostat {
        Thermostat::WhiteNoise => (0.0, 1.5, 0.0),
        Thermostat::Cooling => (0.5, 2.0, 1.5),
    };
    let two = |p: f64| 2f64.powf(p);
    // T3, T4: kinetic parts.
    let eta_k = (1.0 - two(d - 2.0) / (d + 2.0) * (1.0 + a) * (1.0 - 3.0 * a) * pc)
        / (nu_eta - c_eta * zeta);
    let kappa_k = (d - 1.0) / d
        * (1.0 + 3.0 * two(d - 3.0) / (d + 2.0) * pc * (1.0 + a) * (1.0 + a) * (2.0 * a - 1.0))
        / (nu_kappa - c_kappa * zeta);
    // T5: mu_k, from the density gradient of the local cooling (zeta g_n kappa_k) and the collisional transfer
    // of the density gradient, which vanishes at alpha = 1.
    let mu_k = (zeta * g_n * kappa_k
        + (d - 1.0) / d * 3.0 * two(d - 2.0) / (d + 2.0)
            * pc
            * (1.0 + 0.5 * (g_n - 1.0))
            * (1.0 + a)
            * a
            * (a - 1.0))
        / (nu_kappa - c_mu * zeta);
    // T6-T9: bulk viscosity and the collisional transfer.
    let bulk = two(2.0 * d + 1.0) / (PI * (d + 2.0)) * phi * pc * (1.0 + a);
    let eta = eta_k * (1.0 + two(d - 1.0) / (d + 2.0) * pc * (1.0 + a)) + d / (d + 2.0) * bulk;
    let heat_transfer = 1.0 + 3.0 * two(d - 2.0) / (d + 2.0) * pc * (1.0 + a);
    let lambda = kappa_k * heat_transfer
        + two(2.0 * d + 1.0) * (d - 1.0) / (PI * (d + 2.0) * (d + 2.0)) * phi * pc * (1.0 + a);
    let mu = mu_k * heat_transfer;
    ReducedCoefficients {
        cooling_rate: zeta,
        shear_viscosity: eta,
        bulk_viscosity: bulk,
        thermal_conductivity: lambda,
        density_heat_conductivity: mu,
    }
}

/// Inelastic transport of the white-noise-driven hard-disk fluid, first Sonine approximation with a Maxwellian
/// reference (docs/theory.md section 3.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DrivenInelastic {
    /// `true`: the dense Enskog set (Garzó, Chamorro & Vega Reyes 2013, friction -> 0); `false`: the dilute
    /// Boltzmann set (Garzó & Montanero 2002, stochastic thermostat), `chi = 1` and no collisional transfer.
    pub dense: bool,
}

impl TransportCoefficients for DrivenInelastic {
    fn coefficients(&self, s: &TransportState) -> Transport {
        let (phi, chi, g_n) = if self.dense {
            (
                s.packing_fraction,
                s.contact_value,
                s.collision_density_exponent,
            )
        } else {
            (0.0, 1.0, 1.0)
        };
        let reduced = reduced_enskog(2.0, phi, chi, g_n, s.restitution, Thermostat::WhiteNoise);
        let (t, r, m) = (s.temperature, s.disk_radius, s.disk_mass);
        let n = s.packing_fraction / (PI * r * r);
        let (eta0, lambda0) = dilute_scales(t, r, m);
        let eta = eta0 * reduced.shear_viscosity;
        let kappa = eta0 * reduced.bulk_viscosity;
        let lambda = lambda0 * reduced.thermal_conductivity;
        let mu = t * lambda0 / n * reduced.density_heat_conductivity;
        Transport::of(eta, kappa, lambda, mu, m, n)
    }
}

impl TransportCoefficients for TransportModel {
    fn coefficients(&self, s: &TransportState) -> Transport {
        match self {
            TransportModel::ElasticEnskog => ElasticEnskog.coefficients(s),
            TransportModel::GarzoMontanero => DrivenInelastic { dense: false }.coefficients(s),
            TransportModel::GarzoChamorroVegaReyes => {
                DrivenInelastic { dense: true }.coefficients(s)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::state_point::contact_value;
    use crate::theory::equation_of_state::EquationOfState;

    /// The state at `phi`, `alpha` with Henderson's equation of state (chi and g_n), T = 1.7, r = 1.3, m = 2.
    fn state(phi: f64, alpha: f64) -> TransportState {
        let eos = EquationOfState::new(phi, 1.3);
        TransportState {
            packing_fraction: phi,
            restitution: alpha,
            contact_value: eos.contact_value,
            collision_density_exponent: eos.collision_density_exponent,
            temperature: 1.7,
            disk_radius: 1.3,
            disk_mass: 2.0,
        }
    }

    /// The elastic set with Henderson's contact value at `phi` (docs/theory.md section 3.2).
    fn henderson(phi: f64, t: f64, r: f64, m: f64) -> Transport {
        ElasticEnskog.with_contact_value(phi, contact_value(phi), t, r, m)
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1e-300)
    }

    #[test]
    fn kappa_closed_form_and_sqrt_t_scaling() {
        // docs/theory.md section 3.2: kappa = (sqrt(pi)/2) n^2 sigma^3 chi sqrt(mT).
        let (phi, r, m, t) = (0.4, 1.3, 2.0, 1.7);
        let c = henderson(phi, t, r, m);
        let n = phi / (PI * r * r);
        let expected =
            PI.sqrt() / 2.0 * n * n * (2.0 * r).powi(3) * contact_value(phi) * (m * t).sqrt();
        assert!((c.bulk_viscosity - expected).abs() < 1e-13 * expected);
        let c4 = henderson(phi, 4.0 * t, r, m);
        assert!((c4.thermal_diffusivity / c.thermal_diffusivity - 2.0).abs() < 1e-13);
        // The trait route with Henderson's state is the same set.
        assert_eq!(
            ElasticEnskog.coefficients(&state(phi, 0.8)),
            henderson(phi, t, r, m)
        );
    }

    /// Section 3.4, check 1: at alpha = 1 the dense driven set is the elastic set of section 3.2 (rounding
    /// only: the two are different groupings of the same polynomials in phi chi), with mu = 0 exactly.
    #[test]
    fn dense_driven_set_is_elastic_enskog_at_alpha_one() {
        for phi in [1e-4, 0.05, 0.24, 0.4, 0.57, 0.66, 0.72] {
            let s = state(phi, 1.0);
            let e = ElasticEnskog.coefficients(&s);
            let g = TransportModel::GarzoChamorroVegaReyes.coefficients(&s);
            let tol = 8.0 * f64::EPSILON;
            assert!(
                close(g.shear_viscosity, e.shear_viscosity, tol),
                "phi {phi}"
            );
            assert!(close(g.bulk_viscosity, e.bulk_viscosity, tol), "phi {phi}");
            assert!(
                close(g.thermal_conductivity, e.thermal_conductivity, tol),
                "phi {phi}"
            );
            assert!(close(
                g.longitudinal_viscosity,
                e.longitudinal_viscosity,
                tol
            ));
            assert!(close(g.thermal_diffusivity, e.thermal_diffusivity, tol));
            assert_eq!(g.density_heat_conductivity, 0.0);
            assert_eq!(g.density_heat_diffusivity, 0.0);
        }
    }

    /// Section 3.4, check 2: the dilute white-noise set in closed form (d = 2, a_2 = 0):
    /// eta* = 8/((7 - 3 alpha)(1 + alpha)), lambda* = 8/((1 + alpha)(19 - 3 alpha)... ) written out below, and the
    /// dense set tends to it as phi -> 0.
    #[test]
    fn dilute_set_closed_forms_and_the_dense_sets_low_density_limit() {
        for alpha in [0.5f64, 0.7, 0.8, 0.9, 0.99] {
            let a = alpha;
            let r = reduced_enskog(2.0, 0.0, 1.0, 1.0, a, Thermostat::WhiteNoise);
            // zeta* = (1 - a^2)/2, nu_eta* = (7 - 3a)(1 + a)/8, nu_kappa* = (1 + a)(19 - 15 a)/16.
            let zeta = (1.0 - a * a) / 2.0;
            let nu_kappa = (1.0 + a) * (19.0 - 15.0 * a) / 16.0;
            assert!(close(r.cooling_rate, zeta, 1e-15));
            assert!(close(
                r.shear_viscosity,
                8.0 / ((7.0 - 3.0 * a) * (1.0 + a)),
                1e-14
            ));
            let lambda = 0.5 / (nu_kappa - 1.5 * zeta);
            assert!(close(r.thermal_conductivity, lambda, 1e-14));
            assert!(close(
                r.density_heat_conductivity,
                zeta * lambda / nu_kappa,
                1e-14
            ));
            assert_eq!(r.bulk_viscosity, 0.0);
            // The dense set at phi = 1e-7 is the dilute one to O(phi).
            let s = state(1e-7, a);
            let dilute = TransportModel::GarzoMontanero.coefficients(&s);
            let dense = TransportModel::GarzoChamorroVegaReyes.coefficients(&s);
            assert!(close(dense.shear_viscosity, dilute.shear_viscosity, 1e-6));
            assert!(close(
                dense.thermal_conductivity,
                dilute.thermal_conductivity,
                1e-6
            ));
            assert!(close(
                dense.density_heat_conductivity,
                dilute.density_heat_conductivity,
                1e-6
            ));
        }
    }

    /// Section 3.4, check 3: the same d-dimensional forms with the cooling-state denominators at d = 3 are the
    /// Garzó–Dufty (1999) set as the MFIX code implements it (CurtinIDS/mfix, model/calc_mu_s.f, routine
    /// GT_PDE_GD, with c* = 0 and, for mu, 1 + phi chi'/chi as the GT_PDE_GTSH routine there writes it).
    #[test]
    fn three_dimensional_cooling_forms_match_garzo_dufty_1999() {
        let (phi, a): (f64, f64) = (0.3, 0.75);
        let chi = (1.0 - phi / 2.0) / (1.0 - phi).powi(3); // Carnahan–Starling
        let dchi = (2.5 - phi) / (1.0 - phi).powi(4);
        let g_n = 1.0 + phi * dchi / chi;
        let r = reduced_enskog(3.0, phi, chi, g_n, a, Thermostat::Cooling);
        let pc = phi * chi;
        let zeta = 5.0 / 12.0 * chi * (1.0 - a * a);
        let nu_eta = chi * (1.0 - 0.25 * (1.0 - a) * (1.0 - a));
        let bulk = 0.8 * 32.0 / PI * phi * pc * (1.0 + a);
        let eta_k = (1.0 - 0.4 * (1.0 + a) * (1.0 - 3.0 * a) * pc) / (nu_eta - 0.5 * zeta);
        let eta = eta_k * (1.0 + 0.8 * pc * (1.0 + a)) + 0.6 * bulk;
        let nu_kappa = chi / 3.0 * (1.0 + a) * (1.0 + 33.0 / 16.0 * (1.0 - a));
        let kappa_k = 2.0 / 3.0 * (1.0 + 0.6 * pc * (1.0 + a) * (1.0 + a) * (2.0 * a - 1.0))
            / (nu_kappa - 2.0 * zeta);
        let lambda =
            kappa_k * (1.0 + 1.2 * pc * (1.0 + a)) + 256.0 / 25.0 * phi * pc / PI * (1.0 + a);
        let mu_k = 2.0
            * (g_n * zeta * kappa_k
                - 0.8 * pc * (1.0 + 0.5 * phi * dchi / chi) * (1.0 + a) * a * (1.0 - a))
            / (2.0 * nu_kappa - 3.0 * zeta);
        let mu = mu_k * (1.0 + 1.2 * pc * (1.0 + a));
        assert!(close(r.cooling_rate, zeta, 1e-14));
        assert!(close(r.bulk_viscosity, bulk, 1e-14));
        assert!(close(r.shear_viscosity, eta, 1e-14));
        assert!(close(r.thermal_conductivity, lambda, 1e-14));
        assert!(close(r.density_heat_conductivity, mu, 1e-14));
    }

    /// The driven set's eta, lambda scale as sqrt(T) (section 3.2), mu as T^{3/2}, and the reported mu/n is mu
    /// per number density.
    #[test]
    fn driven_set_scales_with_sqrt_t() {
        let s = state(0.5, 0.8);
        let c = TransportModel::GarzoChamorroVegaReyes.coefficients(&s);
        let c4 = TransportModel::GarzoChamorroVegaReyes.coefficients(&TransportState {
            temperature: 4.0 * s.temperature,
            ..s
        });
        assert!(close(c4.shear_viscosity / c.shear_viscosity, 2.0, 1e-14));
        // mu carries the temperature of q = -mu grad n: T^{3/2}.
        assert!(close(
            c4.density_heat_conductivity / c.density_heat_conductivity,
            8.0,
            1e-14
        ));
        let n = s.packing_fraction / (PI * s.disk_radius * s.disk_radius);
        assert!(close(
            c.density_heat_diffusivity,
            c.density_heat_conductivity / n,
            1e-15
        ));
        assert!(c.density_heat_conductivity > 0.0);
    }
}
