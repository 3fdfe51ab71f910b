//! The hard-disk equation of state (Verlet–Levesque/Henderson) and its density derivatives
//! (docs/theory.md sections 2 and 5.1). The pressure is `p = T f(n)` with `f(n) = n Z(phi)`.

use crate::state_point::{contact_value, contact_value_derivative};
use std::f64::consts::PI;

/// Compressibility factor `Z(phi) = (1 + phi^2/8)/(1 - phi)^2` (docs/theory.md section 2), dimensionless.
pub fn compressibility_factor(packing_fraction: f64) -> f64 {
    let phi = packing_fraction;
    (1.0 + phi * phi / 8.0) / ((1.0 - phi) * (1.0 - phi))
}

/// `dZ/dphi = (phi/4)/(1-phi)^2 + 2 (1 + phi^2/8)/(1-phi)^3` (docs/theory.md section 5.1).
pub fn compressibility_factor_derivative(packing_fraction: f64) -> f64 {
    let phi = packing_fraction;
    let u = 1.0 - phi;
    (phi / 4.0) / (u * u) + 2.0 * (1.0 + phi * phi / 8.0) / u.powi(3)
}

/// `d^2Z/dphi^2 = (1/4)/(1-phi)^2 + phi/(1-phi)^3 + 6 (1 + phi^2/8)/(1-phi)^4` (docs/theory.md section 5.1).
pub fn compressibility_factor_second_derivative(packing_fraction: f64) -> f64 {
    let phi = packing_fraction;
    let u = 1.0 - phi;
    0.25 / (u * u) + phi / u.powi(3) + 6.0 * (1.0 + phi * phi / 8.0) / u.powi(4)
}

/// The equation of state evaluated at one density: `f`, `f' = df/dn`, `f'' = d^2f/dn^2`, and the logarithmic
/// density derivative of the collision frequency `g_n = 1 + phi chi'/chi` (docs/theory.md sections 2, 4.1, 5.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquationOfState {
    /// Packing fraction `phi` (dimensionless).
    pub packing_fraction: f64,
    /// Number density `n` (1/area).
    pub number_density: f64,
    /// `Z = f/n` (dimensionless).
    pub compressibility_factor: f64,
    /// `f = n Z = p/T` (1/area).
    pub pressure_over_temperature: f64,
    /// `f' = Z + phi Z'` (dimensionless): `(dp/dn)_T = T f'`.
    pub first_derivative: f64,
    /// `f'' = pi r^2 (2 Z' + phi Z'')` (area).
    pub second_derivative: f64,
    /// Henderson contact value `chi` (dimensionless).
    pub contact_value: f64,
    /// `g_n = 1 + phi chi'/chi` (dimensionless).
    pub collision_density_exponent: f64,
}

impl EquationOfState {
    /// Evaluate at packing fraction `phi` for disks of radius `disk_radius` (docs/theory.md section 5.1).
    pub fn new(packing_fraction: f64, disk_radius: f64) -> Self {
        let phi = packing_fraction;
        let disk_area = PI * disk_radius * disk_radius;
        let n = phi / disk_area;
        let z = compressibility_factor(phi);
        let z1 = compressibility_factor_derivative(phi);
        let z2 = compressibility_factor_second_derivative(phi);
        let chi = contact_value(phi);
        EquationOfState {
            packing_fraction: phi,
            number_density: n,
            compressibility_factor: z,
            pressure_over_temperature: n * z,
            first_derivative: z + phi * z1,
            second_derivative: disk_area * (2.0 * z1 + phi * z2),
            contact_value: chi,
            collision_density_exponent: 1.0 + phi * contact_value_derivative(phi) / chi,
        }
    }

    /// The slaved-regime bracket `(1/2) f'' - (2/3) g_n f'/n` of docs/theory.md section 5.3 (area): its sign is
    /// the sign of `G2`; it vanishes at `phi* = 0.5707`.
    pub fn slaved_bracket(&self) -> f64 {
        0.5 * self.second_derivative
            - (2.0 / 3.0) * self.collision_density_exponent * self.first_derivative
                / self.number_density
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central differences with step h = 1e-5 have truncation error ~ h^2 f''' ~ 1e-9 and rounding ~ 1e-11.
    const FINITE_DIFFERENCE_TOLERANCE: f64 = 1e-7;

    #[test]
    fn identity_z_equals_one_plus_two_phi_chi() {
        for i in 1..90 {
            let phi = i as f64 * 0.01;
            let z = compressibility_factor(phi);
            assert!((z - (1.0 + 2.0 * phi * contact_value(phi))).abs() < 1e-13 * z);
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for &radius in &[1.0, 0.7] {
            for &phi in &[0.05, 0.24, 0.4, 0.57, 0.66, 0.8] {
                let area = PI * radius * radius;
                let n = phi / area;
                let f = |n: f64| EquationOfState::new(n * area, radius).pressure_over_temperature;
                let f1 = |n: f64| EquationOfState::new(n * area, radius).first_derivative;
                let h = 1e-5 * n;
                let eos = EquationOfState::new(phi, radius);
                let fd1 = (f(n + h) - f(n - h)) / (2.0 * h);
                let fd2 = (f1(n + h) - f1(n - h)) / (2.0 * h);
                assert!(
                    (fd1 - eos.first_derivative).abs() < FINITE_DIFFERENCE_TOLERANCE * fd1.abs(),
                    "f' at phi = {phi}"
                );
                assert!(
                    (fd2 - eos.second_derivative).abs() < FINITE_DIFFERENCE_TOLERANCE * fd2.abs(),
                    "f'' at phi = {phi}"
                );
                let z = compressibility_factor;
                let fdz2 = (z(phi + 1e-4) - 2.0 * z(phi) + z(phi - 1e-4)) / 1e-8;
                assert!((fdz2 - compressibility_factor_second_derivative(phi)).abs() < 1e-5 * fdz2);
            }
        }
    }
}
