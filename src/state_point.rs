//! A validated state point of the driven fluid: packing fraction, restitution, disk radius and mass, and the
//! driving, given either as the noise strength `xi` or as the target mean-field temperature `T_0`
//! (docs/theory.md section 2: one derives the other).
//!
//! The contact value of the pair correlation (Henderson) and the mean-field energy balance live here because the
//! state point needs them to convert between `xi` and `T_0`, and both the theory and the MD engine use that
//! conversion.

use crate::error::{Error, Result};
use std::f64::consts::PI;

/// Close packing of equal disks, pi / (2 sqrt 3) = 0.9069 (hexagonal packing).
pub const CLOSE_PACKING: f64 = 0.906_899_682_117_108_9;

/// Upper end of the fluid branch of hard disks (about 0.70); above it a warning is issued.
pub const FLUID_BRANCH_LIMIT: f64 = 0.70;

/// How the driving is specified.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Driving {
    /// The white-noise strength `xi` (dimension: length / time^{3/2}); `T_0` follows from energy balance.
    Strength(f64),
    /// The mean-field steady temperature `T_0` (energy); `xi` follows from energy balance.
    Temperature(f64),
}

/// A validated state point. Construct it with [`StatePoint::new`] and the `with_*` builders.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StatePoint {
    packing_fraction: f64,
    restitution: f64,
    disk_radius: f64,
    disk_mass: f64,
    driving: Driving,
}

/// Henderson's contact value of the pair correlation of hard disks,
/// `chi(phi) = (1 - 7 phi/16) / (1 - phi)^2` (docs/theory.md section 2).
pub fn contact_value(packing_fraction: f64) -> f64 {
    let phi = packing_fraction;
    (1.0 - 7.0 * phi / 16.0) / ((1.0 - phi) * (1.0 - phi))
}

/// Derivative `d chi / d phi` of [`contact_value`] (docs/theory.md section 2).
pub fn contact_value_derivative(packing_fraction: f64) -> f64 {
    let phi = packing_fraction;
    let one_minus = 1.0 - phi;
    -(7.0 / 16.0) / (one_minus * one_minus) + 2.0 * (1.0 - 7.0 * phi / 16.0) / (one_minus.powi(3))
}

impl StatePoint {
    /// A state point with disk radius 1, mass 1 and target temperature `T_0 = 1` (the reduced units).
    ///
    /// # Errors
    /// `phi` outside `(0, 0.9069)` or `alpha` outside `(0, 1]`.
    pub fn new(packing_fraction: f64, restitution: f64) -> Result<Self> {
        let point = StatePoint {
            packing_fraction,
            restitution,
            disk_radius: 1.0,
            disk_mass: 1.0,
            driving: Driving::Temperature(1.0),
        };
        point.validate()?;
        Ok(point)
    }

    /// Replace the disk radius (must be positive and finite).
    pub fn with_disk_radius(mut self, radius: f64) -> Result<Self> {
        self.disk_radius = radius;
        self.validate()?;
        Ok(self)
    }

    /// Replace the disk mass (must be positive and finite).
    pub fn with_disk_mass(mut self, mass: f64) -> Result<Self> {
        self.disk_mass = mass;
        self.validate()?;
        Ok(self)
    }

    /// Specify the driving by its noise strength `xi` (must be positive; at `alpha = 1` only `xi = 0` is
    /// consistent, so use [`StatePoint::with_temperature`] there).
    pub fn with_driving_strength(mut self, xi: f64) -> Result<Self> {
        self.driving = Driving::Strength(xi);
        self.validate()?;
        Ok(self)
    }

    /// Specify the driving by the target mean-field temperature `T_0` (must be positive).
    pub fn with_temperature(mut self, temperature: f64) -> Result<Self> {
        self.driving = Driving::Temperature(temperature);
        self.validate()?;
        Ok(self)
    }

    fn validate(&self) -> Result<()> {
        let phi = self.packing_fraction;
        if !(phi.is_finite() && phi > 0.0 && phi < CLOSE_PACKING) {
            return Err(Error::out_of_range(
                "phi",
                phi,
                format!("0 < phi < {CLOSE_PACKING:.4} (close packing of disks)"),
            ));
        }
        let alpha = self.restitution;
        if !(alpha.is_finite() && alpha > 0.0 && alpha <= 1.0) {
            return Err(Error::out_of_range("alpha", alpha, "0 < alpha <= 1"));
        }
        // Bounded like xi and the temperature: r^2 and n = phi / (pi r^2) must stay finite and non-zero.
        if !(1e-50..=1e50).contains(&self.disk_radius) {
            return Err(Error::out_of_range(
                "radius",
                self.disk_radius,
                "1e-50 <= radius <= 1e50",
            ));
        }
        if !(1e-50..=1e50).contains(&self.disk_mass) {
            return Err(Error::out_of_range(
                "mass",
                self.disk_mass,
                "1e-50 <= mass <= 1e50",
            ));
        }
        match self.driving {
            Driving::Strength(xi) => {
                if !(xi.is_finite() && xi > 0.0 && (1e-50..=1e50).contains(&xi)) {
                    return Err(Error::out_of_range("xi", xi, "1e-50 <= xi <= 1e50"));
                }
                if alpha == 1.0 {
                    return Err(Error::invalid(
                        "xi",
                        "an elastic fluid (alpha = 1) has no steady state under driving; give the temperature instead",
                    ));
                }
            }
            Driving::Temperature(t) => {
                if !(t.is_finite() && (1e-50..=1e50).contains(&t)) {
                    return Err(Error::out_of_range(
                        "temperature",
                        t,
                        "1e-50 <= temperature <= 1e50",
                    ));
                }
            }
        }
        Ok(())
    }

    /// Area fraction `phi = n pi r^2` (dimensionless).
    pub fn packing_fraction(&self) -> f64 {
        self.packing_fraction
    }
    /// Normal restitution coefficient `alpha` (dimensionless).
    pub fn restitution(&self) -> f64 {
        self.restitution
    }
    /// Disk radius `r` (length).
    pub fn disk_radius(&self) -> f64 {
        self.disk_radius
    }
    /// Disk diameter `sigma = 2 r` (length).
    pub fn disk_diameter(&self) -> f64 {
        2.0 * self.disk_radius
    }
    /// Disk mass `m`.
    pub fn disk_mass(&self) -> f64 {
        self.disk_mass
    }
    /// The driving as given.
    pub fn driving(&self) -> Driving {
        self.driving
    }
    /// Number density `n = phi / (pi r^2)` (1/area).
    pub fn number_density(&self) -> f64 {
        self.packing_fraction / (PI * self.disk_radius * self.disk_radius)
    }
    /// Henderson contact value at this packing fraction.
    pub fn contact_value(&self) -> f64 {
        contact_value(self.packing_fraction)
    }
    /// `gamma_0 = (1 - alpha^2)/4`, the 2D cooling-rate prefactor (docs/theory.md section 2).
    pub fn cooling_prefactor(&self) -> f64 {
        (1.0 - self.restitution * self.restitution) / 4.0
    }

    /// Enskog collision frequency per particle at temperature `t`,
    /// `omega = 2 n sigma chi sqrt(pi T/m)` (docs/theory.md section 2), in 1/time.
    pub fn enskog_collision_frequency(&self, temperature: f64) -> f64 {
        2.0 * self.number_density()
            * self.disk_diameter()
            * self.contact_value()
            * (PI * temperature / self.disk_mass).sqrt()
    }

    /// The mean-field steady temperature `T_0` (docs/theory.md section 2):
    /// `T_0 = [ m^{3/2} xi^2 / ((1 - alpha^2) n sigma chi sqrt(pi)) ]^{2/3}`.
    pub fn mean_field_temperature(&self) -> f64 {
        match self.driving {
            Driving::Temperature(t) => t,
            Driving::Strength(xi) => {
                let denominator = (1.0 - self.restitution * self.restitution)
                    * self.number_density()
                    * self.disk_diameter()
                    * self.contact_value()
                    * PI.sqrt();
                (self.disk_mass.powf(1.5) * xi * xi / denominator).powf(2.0 / 3.0)
            }
        }
    }

    /// The driving strength `xi` that holds the mean-field temperature at `T_0`:
    /// `m xi^2 = 2 gamma_0 omega(T_0) T_0` (docs/theory.md section 2). Zero at `alpha = 1`.
    pub fn driving_strength(&self) -> f64 {
        match self.driving {
            Driving::Strength(xi) => xi,
            Driving::Temperature(t) => {
                let xi2 = 2.0 * self.cooling_prefactor() * self.enskog_collision_frequency(t) * t
                    / self.disk_mass;
                xi2.sqrt()
            }
        }
    }

    /// Warnings that do not stop a computation (recorded in output headers): a packing fraction above the fluid
    /// branch.
    pub fn warnings(&self) -> Vec<String> {
        let mut warnings = Vec::new();
        if self.packing_fraction > FLUID_BRANCH_LIMIT {
            warnings.push(format!(
                "phi = {} is above the fluid branch of hard disks (about {FLUID_BRANCH_LIMIT}); \
                 the fluid equation of state and Enskog theory are doubtful there",
                self.packing_fraction
            ));
        }
        warnings
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_field_temperature_reference_value() {
        // docs/theory.md section 2: m = r = xi = 1, phi = 0.66, alpha = 0.8 gives T_0 = 0.71629.
        let point = StatePoint::new(0.66, 0.8)
            .unwrap()
            .with_driving_strength(1.0)
            .unwrap();
        assert!((point.mean_field_temperature() - 0.71629).abs() < 1e-5);
    }

    #[test]
    fn temperature_and_strength_round_trip() {
        let by_t = StatePoint::new(0.4, 0.7)
            .unwrap()
            .with_temperature(2.5)
            .unwrap();
        let xi = by_t.driving_strength();
        let by_xi = StatePoint::new(0.4, 0.7)
            .unwrap()
            .with_driving_strength(xi)
            .unwrap();
        assert!((by_xi.mean_field_temperature() - 2.5).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_input_with_names() {
        let e = StatePoint::new(1.2, 0.8).unwrap_err().to_string();
        assert!(
            e.contains("phi") && e.contains("1.2") && e.contains("0.9069"),
            "{e}"
        );
        let e = StatePoint::new(0.5, 0.0).unwrap_err().to_string();
        assert!(e.contains("alpha") && e.contains("0 < alpha <= 1"), "{e}");
        assert!(StatePoint::new(0.5, 1.0).is_ok());
        assert!(StatePoint::new(0.5, 1.0)
            .unwrap()
            .with_driving_strength(1.0)
            .is_err());
    }

    #[test]
    fn contact_value_derivative_matches_finite_difference() {
        for &phi in &[0.1, 0.3, 0.5, 0.7] {
            let h = 1e-6;
            let fd = (contact_value(phi + h) - contact_value(phi - h)) / (2.0 * h);
            assert!((fd - contact_value_derivative(phi)).abs() < 1e-7 * fd.abs());
        }
    }
}
