//! Statistics of per-interval series: mean, standard error by block averaging (autocorrelation), and the
//! Gaussian fit (maximum-likelihood mean and standard deviation) that SSW12 use for the force distribution.

use serde::{Deserialize, Serialize};

/// Mean, standard error and Gaussian fit of one series.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SeriesStatistics {
    /// Number of samples.
    pub samples: usize,
    /// Sample mean (= the Gaussian-fit mean).
    pub mean: f64,
    /// Standard error of the mean from block averaging.
    pub standard_error: f64,
    /// Gaussian-fit standard deviation of the per-sample distribution (sample standard deviation, `n - 1`).
    pub sigma: f64,
}

impl SeriesStatistics {
    /// Statistics of `values` (empty: all zero; one value: error and sigma zero).
    pub fn of(values: &[f64]) -> Self {
        let n = values.len();
        if n == 0 {
            return SeriesStatistics::default();
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let sigma = if n > 1 {
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0)).sqrt()
        } else {
            0.0
        };
        SeriesStatistics {
            samples: n,
            mean,
            standard_error: block_standard_error(values),
            sigma,
        }
    }

    /// Combine independent replicas: samples pooled for the mean and sigma, standard errors combined as
    /// `sqrt(sum_k (n_k se_k)^2) / sum_k n_k`.
    pub fn combine(parts: &[SeriesStatistics]) -> Self {
        let total: usize = parts.iter().map(|p| p.samples).sum();
        if total == 0 {
            return SeriesStatistics::default();
        }
        let nt = total as f64;
        let mean = parts.iter().map(|p| p.samples as f64 * p.mean).sum::<f64>() / nt;
        let se = parts
            .iter()
            .map(|p| (p.samples as f64 * p.standard_error).powi(2))
            .sum::<f64>()
            .sqrt()
            / nt;
        let ss: f64 = parts
            .iter()
            .map(|p| {
                (p.samples as f64 - 1.0).max(0.0) * p.sigma * p.sigma
                    + p.samples as f64 * (p.mean - mean).powi(2)
            })
            .sum();
        SeriesStatistics {
            samples: total,
            mean,
            standard_error: se,
            sigma: if total > 1 {
                (ss / (nt - 1.0)).sqrt()
            } else {
                0.0
            },
        }
    }
}

/// Standard error of the mean of a correlated series by block averaging (Flyvbjerg & Petersen 1989): the
/// series is halved repeatedly by averaging neighbours; at each level the naive error `s/sqrt(n_blocks)` is
/// computed, and the largest value over the levels with at least 8 blocks is returned (the plateau estimate,
/// conservative). Fewer than 2 values give 0.
pub fn block_standard_error(values: &[f64]) -> f64 {
    let mut level: Vec<f64> = values.to_vec();
    let mut best = 0.0f64;
    while level.len() >= 2 {
        let n = level.len() as f64;
        let mean = level.iter().sum::<f64>() / n;
        let var = level.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        let se = (var / n).sqrt();
        if level.len() >= 8 || best == 0.0 {
            best = best.max(se);
        }
        level = level.chunks_exact(2).map(|c| 0.5 * (c[0] + c[1])).collect();
        if level.len() < 8 {
            break;
        }
    }
    best
}

/// Statistics of the force on one intruder (force in units of `T_0/r`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForceStatistics {
    /// Intruder name.
    pub name: String,
    /// Per-interval `F_x` (force along +x on the intruder, `T_0/r`).
    pub force_x: SeriesStatistics,
    /// Per-interval `F_y` (`T_0/r`).
    pub force_y: SeriesStatistics,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_noise_error_is_naive() {
        // Alternating +-1: mean 0, sigma ~1, block error small (anticorrelated), never negative.
        let v: Vec<f64> = (0..1024)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let s = SeriesStatistics::of(&v);
        assert!(s.mean.abs() < 1e-15);
        assert!((s.sigma - 1.0).abs() < 1e-3);
        assert!(s.standard_error <= 1.01 / (1024f64).sqrt());
    }

    #[test]
    fn correlated_series_error_grows() {
        // Blocks of 16 equal values: the naive error underestimates by ~4x; block averaging recovers it.
        let v: Vec<f64> = (0..1024)
            .map(|i| if (i / 16) % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let naive = 1.0 / (1024f64).sqrt();
        assert!(block_standard_error(&v) > 3.0 * naive);
    }

    #[test]
    fn combine_matches_pooled_mean() {
        let a = SeriesStatistics::of(&[1.0, 2.0, 3.0]);
        let b = SeriesStatistics::of(&[4.0, 5.0]);
        let c = SeriesStatistics::combine(&[a, b]);
        let all = SeriesStatistics::of(&[1.0, 2.0, 3.0, 4.0, 5.0]);
        assert!((c.mean - all.mean).abs() < 1e-14);
        assert!((c.sigma - all.sigma).abs() < 1e-14);
    }
}
