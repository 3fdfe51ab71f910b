//! The hard-disk equation of state (Verlet–Levesque/Henderson) and its density derivatives
//! (docs/theory.md sections 2 and 5.1). The pressure is `p = T f(n)` with `f(n) = n Z(phi)`.

use crate::state_point::contact_value_derivative;
use crate::theory::options::EquationOfStateModel;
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
    /// Contact value `chi` of the equation of state (dimensionless).
    pub contact_value: f64,
    /// `g_n = 1 + phi chi'/chi` (dimensionless).
    pub collision_density_exponent: f64,
}

impl EquationOfState {
    /// Evaluate Henderson's equation of state at packing fraction `phi` for disks of radius `disk_radius`
    /// (docs/theory.md section 5.1).
    pub fn new(packing_fraction: f64, disk_radius: f64) -> Self {
        Self::of_model(
            packing_fraction,
            disk_radius,
            EquationOfStateModel::Henderson,
        )
    }

    /// Evaluate the equation of state `model` (docs/theory.md section 2.1). Luding's subtracts `c(phi)` from
    /// Henderson's `chi`, so that `Z = 1 + 2 phi chi` loses `2 phi c`, `Z'` loses `2 c + 2 phi c'` and `Z''` loses
    /// `4 c' + 2 phi c''`; Henderson's closed forms are kept as they are.
    pub fn of_model(packing_fraction: f64, disk_radius: f64, model: EquationOfStateModel) -> Self {
        let phi = packing_fraction;
        let disk_area = PI * disk_radius * disk_radius;
        let n = phi / disk_area;
        let mut z = compressibility_factor(phi);
        let mut z1 = compressibility_factor_derivative(phi);
        let mut z2 = compressibility_factor_second_derivative(phi);
        // Henderson's correction is zero, so its closed forms pass unchanged.
        let [c, c1, c2] = model.contact_correction(phi);
        z -= 2.0 * phi * c;
        z1 -= 2.0 * c + 2.0 * phi * c1;
        z2 -= 4.0 * c1 + 2.0 * phi * c2;
        let chi = model.contact_value(phi);
        let chi1 = contact_value_derivative(phi) - c1;
        EquationOfState {
            packing_fraction: phi,
            number_density: n,
            compressibility_factor: z,
            pressure_over_temperature: n * z,
            first_derivative: z + phi * z1,
            second_derivative: disk_area * (2.0 * z1 + phi * z2),
            contact_value: chi,
            collision_density_exponent: 1.0 + phi * chi1 / chi,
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
    use crate::state_point::contact_value;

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

    /// The engine's elastic pressures Z = P A/(N T) (no intruders, L = 200 r, long runs over two to four seeds;
    /// docs/theory.md section 2.1) and the 0.3 % the accurate equation of state must meet.
    const ENGINE_PRESSURES: [(f64, f64); 2] = [(0.235619, 1.72356), (0.659734, 8.86733)];
    const ENGINE_PRESSURE_TOLERANCE: f64 = 3e-3;

    #[test]
    fn luding_meets_the_engine_pressures_and_henderson_misses_at_high_density() {
        // Luding's values to the digits docs/theory.md section 2.1 quotes (closed form, 1e-5 absolute).
        for ((phi, expected), (_, md)) in [(0.235619, 1.72325), (0.659734, 8.88609)]
            .into_iter()
            .zip(ENGINE_PRESSURES)
        {
            let z = EquationOfState::of_model(phi, 1.0, EquationOfStateModel::Luding)
                .compressibility_factor;
            assert!((z - expected).abs() < 1e-5, "Z_L({phi}) = {z}");
            assert!(
                (z / md - 1.0).abs() < ENGINE_PRESSURE_TOLERANCE,
                "Z_L({phi}) = {z} against {md}"
            );
        }
        let henderson = EquationOfState::new(0.659734, 1.0).compressibility_factor;
        assert!((henderson - 9.10690).abs() < 1e-5, "{henderson}");
        assert!(
            henderson / ENGINE_PRESSURES[1].1 - 1.0 > 0.02,
            "Henderson is 2.7 % high at 0.66"
        );
    }

    #[test]
    fn luding_is_consistent_with_its_contact_value_and_its_derivatives() {
        let luding = EquationOfStateModel::Luding;
        for &phi in &[0.05, 0.24, 0.4, 0.57, 0.66, 0.7] {
            let eos = EquationOfState::of_model(phi, 1.0, luding);
            let chi = luding.contact_value(phi);
            assert!((eos.contact_value - chi).abs() < 1e-14 * chi);
            let z = eos.compressibility_factor;
            assert!(
                (z - (1.0 + 2.0 * phi * chi)).abs() < 1e-13 * z,
                "Z = 1 + 2 phi chi at {phi}"
            );
            let area = PI;
            let n = phi / area;
            let at = |n: f64| EquationOfState::of_model(n * area, 1.0, luding);
            let h = 1e-5 * n;
            let fd1 = (at(n + h).pressure_over_temperature - at(n - h).pressure_over_temperature)
                / (2.0 * h);
            let fd2 = (at(n + h).first_derivative - at(n - h).first_derivative) / (2.0 * h);
            assert!(
                (fd1 / eos.first_derivative - 1.0).abs() < FINITE_DIFFERENCE_TOLERANCE,
                "f' at {phi}"
            );
            assert!(
                (fd2 / eos.second_derivative - 1.0).abs() < FINITE_DIFFERENCE_TOLERANCE,
                "f'' at {phi}"
            );
            let dchi = (luding.contact_value(phi + 1e-6) - luding.contact_value(phi - 1e-6)) / 2e-6;
            let g_n = 1.0 + phi * dchi / chi;
            assert!(
                (g_n - eos.collision_density_exponent).abs() < 1e-7,
                "g_n at {phi}"
            );
        }
        // Henderson through of_model is bitwise the closed forms.
        assert_eq!(
            EquationOfState::of_model(0.66, 1.0, EquationOfStateModel::Henderson),
            EquationOfState::new(0.66, 1.0)
        );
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
