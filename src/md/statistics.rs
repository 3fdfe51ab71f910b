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

    /// The standard error of the mean, or `None` where it cannot be estimated: from fewer than two samples
    /// (`standard_error` then holds 0, which is no error bar).
    pub fn error(&self) -> Option<f64> {
        (self.samples >= 2).then_some(self.standard_error)
    }

    /// Combine independent replicas: samples pooled for the mean and sigma, standard errors combined as
    /// `sqrt(sum_k (n_k se_k)^2) / sum_k n_k`. A replica of a single sample has no error of its own (its
    /// `standard_error` 0 is no error bar): if any replica has one sample, the error comes from the scatter of
    /// the replica means instead, `sqrt(K / (K - 1) sum_k (w_k (m_k - m))^2)` over the `K` replicas with samples,
    /// `w_k = n_k / sum_k n_k` (for equal replicas the standard error of `K` independent means), so that the
    /// combined error is estimated whenever there are two samples in all ([`SeriesStatistics::error`]) and never
    /// a false 0.
    pub fn combine(parts: &[SeriesStatistics]) -> Self {
        let total: usize = parts.iter().map(|p| p.samples).sum();
        if total == 0 {
            return SeriesStatistics::default();
        }
        let nt = total as f64;
        let mean = parts.iter().map(|p| p.samples as f64 * p.mean).sum::<f64>() / nt;
        let se = if parts.iter().any(|p| p.samples == 1) {
            between_replica_error(parts, mean, nt)
        } else {
            parts
                .iter()
                .map(|p| (p.samples as f64 * p.standard_error).powi(2))
                .sum::<f64>()
                .sqrt()
                / nt
        };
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

/// The standard error of the sample-weighted mean `mean` of independent replicas from the scatter of their
/// means (replicas without samples left out; 0 from fewer than two replicas with samples, where the combined
/// series has a single sample).
fn between_replica_error(parts: &[SeriesStatistics], mean: f64, total: f64) -> f64 {
    let with_samples = parts.iter().filter(|p| p.samples > 0);
    let k = with_samples.clone().count() as f64;
    if k < 2.0 {
        return 0.0;
    }
    let sum: f64 = with_samples
        .map(|p| (p.samples as f64 / total * (p.mean - mean)).powi(2))
        .sum();
    (k / (k - 1.0) * sum).sqrt()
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
    fn replicas_of_one_sample_get_their_error_from_the_scatter_of_the_replicas() {
        // Two replicas of one interval each: each has no error of its own (it printed `+- 0.00000`).
        let one = |v: f64| SeriesStatistics::of(&[v]);
        assert_eq!(one(3.0).error(), None);
        let c = SeriesStatistics::combine(&[one(1.0), one(3.0)]);
        assert_eq!(c.samples, 2);
        assert_eq!(c.mean, 2.0);
        // The standard error of two independent values: s / sqrt(2) = sqrt(2) / sqrt(2) = 1.
        assert!((c.error().unwrap() - 1.0).abs() < 1e-15, "{c:?}");
        assert_eq!(
            c.standard_error,
            SeriesStatistics::of(&[1.0, 3.0]).standard_error
        );
        let four = SeriesStatistics::combine(&[one(1.0), one(2.0), one(4.0), one(5.0)]);
        let naive = SeriesStatistics::of(&[1.0, 2.0, 4.0, 5.0]).sigma / 2.0;
        assert!((four.standard_error - naive).abs() < 1e-15, "{four:?}");
        // One replica of one sample, or with an empty one: no error at all.
        let lone = SeriesStatistics::combine(&[one(1.0), SeriesStatistics::default()]);
        assert_eq!((lone.samples, lone.error()), (1, None));
        // A replica of one sample among longer ones: the scatter of the means, not the 0 of the short one.
        let mixed = SeriesStatistics::combine(&[SeriesStatistics::of(&[1.0, 1.5, 0.5]), one(5.0)]);
        assert!(mixed.error().unwrap() > 1.0, "{mixed:?}");
    }

    #[test]
    fn replicas_of_two_or_more_samples_combine_their_block_errors_as_before() {
        let a = SeriesStatistics::of(&[1.0, 2.0, 3.0, 2.5]);
        let b = SeriesStatistics::of(&[4.0, 5.0]);
        let c = SeriesStatistics::combine(&[a, b]);
        let expected =
            ((4.0 * a.standard_error).powi(2) + (2.0 * b.standard_error).powi(2)).sqrt() / 6.0;
        assert_eq!(c.standard_error.to_bits(), expected.to_bits());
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
