//! Wavenumber grids.

use crate::error::{Error, Result};

/// `points` values spaced uniformly in `ln x` from `lower` to `upper` inclusive.
///
/// # Errors
/// [`Error::OutOfRange`] (named `k_min`, `k_max`, `points`) unless `0 < lower < upper` are finite and
/// `points >= 2` (a single point is allowed when `lower == upper`).
pub fn log_grid(lower: f64, upper: f64, points: usize) -> Result<Vec<f64>> {
    if !(lower.is_finite() && lower > 0.0) {
        return Err(Error::out_of_range("k_min", lower, "k_min > 0 (finite)"));
    }
    if !(upper.is_finite() && upper >= lower) {
        return Err(Error::out_of_range(
            "k_max",
            upper,
            format!("k_max >= k_min = {lower} (finite)"),
        ));
    }
    if points == 0 || (points == 1 && upper != lower) {
        return Err(Error::out_of_range(
            "points",
            points as f64,
            "points >= 2 (or 1 with k_min = k_max)",
        ));
    }
    if points == 1 {
        return Ok(vec![lower]);
    }
    let (a, b) = (lower.ln(), upper.ln());
    let step = (b - a) / (points - 1) as f64;
    Ok((0..points)
        .map(|i| {
            if i + 1 == points {
                upper
            } else {
                (a + step * i as f64).exp()
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_ratio() {
        let g = log_grid(1e-3, 10.0, 5).unwrap();
        assert_eq!(g.len(), 5);
        assert!((g[0] - 1e-3).abs() < 1e-18 && g[4] == 10.0);
        assert!((g[1] / g[0] - 10.0).abs() < 1e-12);
        assert!(log_grid(0.0, 1.0, 3).is_err());
        assert!(log_grid(1.0, 0.5, 3).is_err());
        assert!(log_grid(0.1, 1.0, 1).is_err());
    }
}
