//! Linear fluctuating hydrodynamics around the driven homogeneous state (docs/theory.md section 4): the drift
//! and noise matrices of `(delta n, delta T, u_l)`, the closed-form static covariances (section 4.5), the
//! transverse closed form (section 4.3), and the generic Lyapunov route (section 4.4).

use crate::error::Result;
use crate::math::lyapunov::solve_lyapunov;
use faer::{c64, Mat};

/// The k-independent coefficients of the linearised equations (docs/theory.md sections 4.1, 4.2, 4.4), 2D.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearHydrodynamics {
    /// `n` (1/area).
    pub number_density: f64,
    /// `T` (energy).
    pub temperature: f64,
    /// `m` (mass).
    pub disk_mass: f64,
    /// `gamma_0 omega` (1/time), including the Sonine factor if switched on.
    pub cooling_rate: f64,
    /// `A = 2 gamma_0 omega g_n T/n` (energy area / time).
    pub density_cooling: f64,
    /// `2 mu/(d n) = mu/n` (energy area^2 / time): the density-gradient heat flux `q = -mu grad n` coupled into
    /// `M_Tn = A + (mu/n) k^2` (switch `density_heat_flux`, section 3.4); zero when it is off.
    pub density_heat_diffusivity: f64,
    /// `P = 2 T f/(d n) = T f/n` in 2D (energy).
    pub pressure_coupling: f64,
    /// `c1 = T f'/(m n)` (area / time^2).
    pub isothermal_coupling: f64,
    /// `c2 = f/(m n)` (1/mass).
    pub thermal_coupling: f64,
    /// `nu` (area / time).
    pub kinematic_viscosity: f64,
    /// `nu_l` (area / time).
    pub longitudinal_viscosity: f64,
    /// `D_T` (area / time).
    pub thermal_diffusivity: f64,
    /// `xi^2 = 2 gamma_0 omega T/m` (area / time^3).
    pub driving_variance: f64,
    /// Include the kick noise in the temperature equation, `Q_T,kick = 4 m xi^2 T/(d n)` (section 4.2).
    pub kick_temperature_noise: bool,
}

/// Static structure factors at one wavenumber (docs/theory.md section 1.3), in raw reduced units:
/// `s_nn` (1/area, **not** divided by n), `s_nt` (energy), `s_tt` (energy^2 area), `s_par`, `s_perp` (energy).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StructureFactors {
    /// Wavenumber `k` (1/length).
    pub k: f64,
    /// `S_nn(k)` (1/area).
    pub s_nn: f64,
    /// `S_nT(k)` (energy).
    pub s_nt: f64,
    /// `S_TT(k)` (energy^2 area).
    pub s_tt: f64,
    /// `S_par(k) = m n V^{-1} <|u_l|^2>` (energy).
    pub s_par: f64,
    /// `S_perp(k) = m n V^{-1} <|u_perp|^2>` (energy).
    pub s_perp: f64,
}

impl LinearHydrodynamics {
    /// `B(k) = 3 gamma_0 omega + D_T k^2` (1/time).
    fn temperature_relaxation(&self, k: f64) -> f64 {
        3.0 * self.cooling_rate + self.thermal_diffusivity * k * k
    }

    /// `M_Tn(k) = A + (mu/n) k^2` (section 4.4; the second term only with `density_heat_flux`).
    fn density_temperature_coupling(&self, k: f64) -> f64 {
        self.density_cooling + self.density_heat_diffusivity * k * k
    }

    /// Whether the density-gradient heat flux is coupled (`density_heat_flux` with a set whose mu is not zero):
    /// the structure factors then tend to [`LinearHydrodynamics::large_k_limit`] instead of local equilibrium.
    pub fn couples_density_heat_flux(&self) -> bool {
        self.density_heat_diffusivity != 0.0
    }

    /// `D_T c1 - (mu/n) c2`, the large-k limit of `W(k)/k^2` (section 3.4): the state is stable at large k only
    /// if it is positive.
    pub fn large_k_margin(&self) -> f64 {
        self.thermal_diffusivity * self.isothermal_coupling
            - self.density_heat_diffusivity * self.thermal_coupling
    }

    /// The limits `(S_nn, S_nT)` of the closed forms as `k -> infinity` (section 3.4): with `mu/n = 0` local
    /// equilibrium, `(n/f', 0)`; with the density-gradient heat flux the temperature is slaved to the density
    /// at large k, `delta T = -(mu/n)/D_T delta n`, and `S_nn = T D_T/(m (D_T c1 - (mu/n) c2))`,
    /// `S_nT = -(mu/n)/D_T S_nn`. `None` if the [`LinearHydrodynamics::large_k_margin`] is not positive (the
    /// state is then unstable at large k).
    pub fn large_k_limit(&self) -> Option<(f64, f64)> {
        let w = self.large_k_margin();
        if w.is_nan() || w <= 0.0 {
            return None;
        }
        let d = self.thermal_diffusivity;
        let s_nn = self.temperature * d / (self.disk_mass * w);
        Some((s_nn, -self.density_heat_diffusivity / d * s_nn))
    }

    /// Longitudinal momentum noise `Q_l = 2 T nu_l k^2/(m n) + xi^2/n` (section 4.2).
    pub fn longitudinal_noise(&self, k: f64) -> f64 {
        2.0 * self.temperature * self.longitudinal_viscosity * k * k
            / (self.disk_mass * self.number_density)
            + self.driving_variance / self.number_density
    }

    /// Transverse momentum noise `Q_perp = 2 T nu k^2/(m n) + xi^2/n` (section 4.2).
    pub fn transverse_noise(&self, k: f64) -> f64 {
        2.0 * self.temperature * self.kinematic_viscosity * k * k
            / (self.disk_mass * self.number_density)
            + self.driving_variance / self.number_density
    }

    /// Temperature noise `Q_T = 4 D_T k^2 T^2/(d n) [+ 4 m xi^2 T/(d n)]` in 2D (section 4.2).
    pub fn temperature_noise(&self, k: f64) -> f64 {
        let (n, t) = (self.number_density, self.temperature);
        let internal = 2.0 * self.thermal_diffusivity * k * k * t * t / n;
        if self.kick_temperature_noise {
            internal + 2.0 * self.disk_mass * self.driving_variance * t / n
        } else {
            internal
        }
    }

    /// The drift matrix `M(k)` of `d_t a = -M a + noise`, `a = (delta n, delta T, u_l)` (section 4.4).
    pub fn drift_matrix(&self, k: f64) -> Mat<c64> {
        let n = self.number_density;
        let ik = |x: f64| c64::new(0.0, k * x);
        let re = |x: f64| c64::new(x, 0.0);
        let mut m = Mat::<c64>::zeros(3, 3);
        m[(0, 2)] = ik(n);
        m[(1, 0)] = re(self.density_temperature_coupling(k));
        m[(1, 1)] = re(self.temperature_relaxation(k));
        m[(1, 2)] = ik(self.pressure_coupling);
        m[(2, 0)] = ik(self.isothermal_coupling);
        m[(2, 1)] = ik(self.thermal_coupling);
        m[(2, 2)] = re(self.longitudinal_viscosity * k * k);
        m
    }

    /// The noise matrix `Q(k) = diag(0, Q_T, Q_l)` (section 4.4).
    pub fn noise_matrix(&self, k: f64) -> Mat<c64> {
        let mut q = Mat::<c64>::zeros(3, 3);
        q[(1, 1)] = c64::new(self.temperature_noise(k), 0.0);
        q[(2, 2)] = c64::new(self.longitudinal_noise(k), 0.0);
        q
    }

    /// Transverse closed form `S_perp = T [1 + gamma_0 omega/(nu k^2)]` (section 4.3), exact for
    /// `xi^2 = 2 gamma_0 omega T/m`; written here as `m n Q_perp/(2 nu k^2)`.
    pub fn transverse_structure_factor(&self, k: f64) -> f64 {
        self.disk_mass * self.number_density * self.transverse_noise(k)
            / (2.0 * self.kinematic_viscosity * k * k)
    }

    /// The closed-form solution of section 4.5 (the fast path). Valid for `k > 0`.
    pub fn structure_factors(&self, k: f64) -> StructureFactors {
        let n = self.number_density;
        let a = self.density_temperature_coupling(k);
        let b = self.temperature_relaxation(k);
        let p = self.pressure_coupling;
        let c1 = self.isothermal_coupling;
        let c2 = self.thermal_coupling;
        let gamma = self.longitudinal_viscosity * k * k;
        let k2 = k * k;
        let ql = self.longitudinal_noise(k);
        let qt = self.temperature_noise(k);
        // Section 4.5: c_s^2 = c1 n + P c2, W = B c1 - A c2, D2.
        let sound2 = c1 * n + p * c2;
        let w = b * c1 - a * c2;
        let bg = b + gamma;
        let d2 = gamma * (b * b + b * gamma + sound2 * k2) + k2 * (b * p * c2 + a * c2 * n);
        let denominator = 2.0 * w * d2;
        let s_nn = n * (ql * (b * b * bg + n * k2 * w) + qt * c2 * c2 * k2 * bg) / denominator;
        let s_nt = n * (-a * b * bg * ql + p * k2 * w * ql - c2 * k2 * (a * c2 + gamma * c1) * qt)
            / denominator;
        let s_tt = (ql * (a * a * n * bg + p * p * k2 * w)
            + qt * (w * (gamma * bg + p * c2 * k2) + c1 * n * k2 * (a * c2 + gamma * c1)))
            / denominator;
        let s_par =
            self.disk_mass * n * (ql * (b * b + b * gamma + sound2 * k2) + qt * c2 * c2 * k2)
                / (2.0 * d2);
        StructureFactors {
            k,
            s_nn,
            s_nt,
            s_tt,
            s_par,
            s_perp: self.transverse_structure_factor(k),
        }
    }

    /// The same structure factors from the generic complex Lyapunov solver `M C + C M^dagger = Q`
    /// (section 4.4): `S_nn = C_11`, `S_nT = Re C_12`, `S_TT = C_22`, `S_par = m n C_33`; the transverse mode is
    /// the 1x1 Lyapunov equation `2 nu k^2 C = Q_perp`, also solved by the generic solver.
    ///
    /// # Errors
    /// [`crate::Error::Numerical`] if the linear system is singular (e.g. `k = 0`).
    pub fn structure_factors_lyapunov(&self, k: f64) -> Result<StructureFactors> {
        let c = solve_lyapunov(&self.drift_matrix(k), &self.noise_matrix(k))?;
        let transverse_drift =
            Mat::<c64>::from_fn(1, 1, |_, _| c64::new(self.kinematic_viscosity * k * k, 0.0));
        let transverse_noise =
            Mat::<c64>::from_fn(1, 1, |_, _| c64::new(self.transverse_noise(k), 0.0));
        let ct = solve_lyapunov(&transverse_drift, &transverse_noise)?;
        let mn = self.disk_mass * self.number_density;
        Ok(StructureFactors {
            k,
            s_nn: c[(0, 0)].re,
            s_nt: c[(0, 1)].re,
            s_tt: c[(1, 1)].re,
            s_par: mn * c[(2, 2)].re,
            s_perp: mn * ct[(0, 0)].re,
        })
    }
}
