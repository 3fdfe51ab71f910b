//! Geometry shared by the theory and the MD engine: a periodic square box holding immobile disk intruders.
//!
//! Positions are in units of the small-disk radius `r`; the box spans `[0, L) x [0, L)` and is periodic in both
//! directions.

pub mod chords;
pub mod rays;

use crate::error::{Error, Result};

/// An immobile disk intruder.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Intruder {
    /// Label used in output (A, B, ... by default).
    pub name: String,
    /// Centre `(x, y)` (length).
    pub center: [f64; 2],
    /// Radius `R` (length).
    pub radius: f64,
}

impl Intruder {
    /// A new intruder.
    pub fn new(name: impl Into<String>, x: f64, y: f64, radius: f64) -> Self {
        Intruder {
            name: name.into(),
            center: [x, y],
            radius,
        }
    }
}

/// Default intruder label for index `i`: A, B, ..., Z, A1, B1, ...
pub fn default_name(index: usize) -> String {
    let letter = (b'A' + (index % 26) as u8) as char;
    if index < 26 {
        letter.to_string()
    } else {
        format!("{letter}{}", index / 26)
    }
}

/// Minimum-image displacement of `d` in a periodic box of side `box_side` (result in `[-L/2, L/2)`).
#[inline]
pub fn minimum_image(d: f64, box_side: f64) -> f64 {
    d - box_side * (d / box_side + 0.5).floor()
}

/// A validated periodic box with intruders. Construct with [`Configuration::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    box_side: f64,
    intruders: Vec<Intruder>,
    warnings: Vec<String>,
}

impl Configuration {
    /// Validate and build a configuration.
    ///
    /// `small_disk_radius` sets the smallest allowed surface gap: two intruders (or an intruder and its own
    /// periodic image) closer than one small-disk diameter at the surface are an error, since no fluid fits
    /// between them. A centre distance below `3 R` (the depletion regime that SSW12 excludes) is a warning,
    /// available from [`Configuration::warnings`].
    ///
    /// # Errors
    /// A non-positive or non-finite box side or radius, an empty or unprintable name (or one of more than 64
    /// characters), an intruder outside `[0, L)^2`, duplicate names,
    /// overlapping intruders (also through periodic images), or a surface gap below `2 r`.
    pub fn new(box_side: f64, intruders: Vec<Intruder>, small_disk_radius: f64) -> Result<Self> {
        if !(box_side.is_finite() && box_side > 0.0) {
            return Err(Error::out_of_range(
                "box_side",
                box_side,
                "box_side > 0 (finite)",
            ));
        }
        let min_gap = 2.0 * small_disk_radius;
        let mut warnings = Vec::new();
        for (i, a) in intruders.iter().enumerate() {
            // Names head table rows, CSV columns and figure labels: printable, on one line, at most 64 characters.
            if a.name.trim().is_empty()
                || a.name.chars().any(char::is_control)
                || a.name.chars().count() > 64
            {
                return Err(Error::invalid(
                    "name",
                    format!(
                        "intruder {} has the name {:?}: a name must be 1 to 64 printable characters on one line, \
                         not only spaces",
                        i + 1,
                        a.name
                    ),
                ));
            }
            if !(a.radius.is_finite() && a.radius > 0.0) {
                return Err(Error::out_of_range(
                    format!("intruder {} radius", a.name),
                    a.radius,
                    "radius > 0 (finite)",
                ));
            }
            for (axis, &c) in ["x", "y"].iter().zip(a.center.iter()) {
                if !(c.is_finite() && (0.0..box_side).contains(&c)) {
                    return Err(Error::out_of_range(
                        format!("intruder {} {axis}", a.name),
                        c,
                        format!("0 <= {axis} < box_side = {box_side} (inside the box)"),
                    ));
                }
            }
            if 2.0 * a.radius + min_gap >= box_side {
                return Err(Error::Geometry(format!(
                    "intruder {} (radius {}) does not fit in the periodic box of side {box_side}: it would touch \
                     its own image (need L > 2 R + 2 r)",
                    a.name, a.radius
                )));
            }
            for b in intruders.iter().skip(i + 1) {
                if a.name == b.name {
                    return Err(Error::Geometry(format!(
                        "two intruders are both named {}",
                        a.name
                    )));
                }
                let dx = minimum_image(b.center[0] - a.center[0], box_side);
                let dy = minimum_image(b.center[1] - a.center[1], box_side);
                let distance = dx.hypot(dy);
                let contact = a.radius + b.radius;
                if distance < contact {
                    return Err(Error::Geometry(format!(
                        "intruders {} and {} overlap: centre distance {distance:.6} < R_{} + R_{} = {contact} \
                         (periodic minimum image)",
                        a.name, b.name, a.name, b.name
                    )));
                }
                if distance - contact < min_gap {
                    return Err(Error::Geometry(format!(
                        "intruders {} and {} leave a surface gap of {:.6} r, below one small-disk diameter \
                         ({min_gap}); no fluid fits between them",
                        a.name,
                        b.name,
                        distance - contact
                    )));
                }
                let three_r = 1.5 * contact;
                if distance < three_r {
                    warnings.push(format!(
                        "intruders {} and {} are {distance:.3} apart (centre to centre), below 3R = {three_r}: \
                         the depletion regime, which the mode-coupling theory does not describe",
                        a.name, b.name
                    ));
                }
            }
        }
        Ok(Configuration {
            box_side,
            intruders,
            warnings,
        })
    }

    /// Box side `L` (length).
    pub fn box_side(&self) -> f64 {
        self.box_side
    }
    /// The intruders, in input order.
    pub fn intruders(&self) -> &[Intruder] {
        &self.intruders
    }
    /// Non-fatal warnings found during validation.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
    /// Index of the intruder with this name.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.intruders.iter().position(|i| i.name == name)
    }
    /// Box area minus the area of the intruders (area).
    pub fn free_area(&self) -> f64 {
        self.box_side * self.box_side
            - self
                .intruders
                .iter()
                .map(|i| std::f64::consts::PI * i.radius * i.radius)
                .sum::<f64>()
    }

    /// The reference pair of SSW12: `L = 200`, `R = 10`, A and B on the line `y = L/2`, a centre distance
    /// `D_AB` apart, symmetric about the box centre (A on the left).
    pub fn reference_pair(box_side: f64, radius: f64, distance: f64) -> Result<Self> {
        let c = box_side / 2.0;
        Configuration::new(
            box_side,
            vec![
                Intruder::new("A", c - distance / 2.0, c, radius),
                Intruder::new("B", c + distance / 2.0, c, radius),
            ],
            1.0,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_image_range() {
        assert_eq!(minimum_image(150.0, 200.0), -50.0);
        assert_eq!(minimum_image(-150.0, 200.0), 50.0);
        assert_eq!(minimum_image(30.0, 200.0), 30.0);
    }

    #[test]
    fn empty_control_and_long_names_are_refused() {
        for name in ["", "  ", "A\nB", "tab\there", &"x".repeat(65)] {
            let e = Configuration::new(200.0, vec![Intruder::new(name, 50.0, 100.0, 10.0)], 1.0)
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("`name`") && e.contains("intruder 1"),
                "{name:?}: {e}"
            );
        }
        assert!(Configuration::new(
            200.0,
            vec![Intruder::new("A 1 (left)", 50.0, 100.0, 10.0)],
            1.0
        )
        .is_ok());
    }

    #[test]
    fn rejects_overlap_through_periodic_image() {
        let e = Configuration::new(
            200.0,
            vec![
                Intruder::new("A", 5.0, 100.0, 10.0),
                Intruder::new("B", 195.0, 100.0, 10.0),
            ],
            1.0,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("overlap") && e.contains("A") && e.contains("B"),
            "{e}"
        );
    }

    #[test]
    fn warns_in_depletion_regime_and_rejects_narrow_gap() {
        let c = Configuration::reference_pair(200.0, 10.0, 25.0).unwrap();
        assert_eq!(c.warnings().len(), 1);
        assert!(Configuration::reference_pair(200.0, 10.0, 21.0).is_err());
        assert!(Configuration::reference_pair(200.0, 10.0, 30.0)
            .unwrap()
            .warnings()
            .is_empty());
    }

    #[test]
    fn rejects_outside_and_bad_radius() {
        let e = Configuration::new(200.0, vec![Intruder::new("A", 250.0, 10.0, 10.0)], 1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("intruder A x") && e.contains("250"), "{e}");
        let e = Configuration::new(200.0, vec![Intruder::new("A", 50.0, 10.0, -1.0)], 1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("radius") && e.contains("-1"), "{e}");
    }
}
