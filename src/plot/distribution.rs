//! The distribution of per-interval forces on the intruders of an MD run (SSW12: "the probability distribution
//! of the data is well fitted by a Gaussian"): per intruder, the histograms of `F_x` and `F_y` as probability
//! densities beside their Gaussian fits (sample mean and standard deviation), one panel per intruder.

use super::lines::{render, LegendPosition, Panel, Series};
use crate::error::{Error, Result};
use crate::md::statistics::SeriesStatistics;
use std::path::Path;

/// Histogram of `values` over `[lower, upper)` in `bins` equal bins, as probability densities: each bin's count
/// divided by `values.len()` times the bin width, so the bars integrate to the fraction of values inside the
/// range. Returns `(bin centre, density)`; values outside the range (and non-finite ones) are not counted.
pub fn density_histogram(values: &[f64], lower: f64, upper: f64, bins: usize) -> Vec<(f64, f64)> {
    let bins = bins.max(1);
    let width = (upper - lower) / bins as f64;
    let mut counts = vec![0usize; bins];
    for &v in values {
        if v.is_finite() && v >= lower && v < upper {
            let b = (((v - lower) / width) as usize).min(bins - 1);
            counts[b] += 1;
        }
    }
    let norm = values.len().max(1) as f64 * width;
    counts
        .iter()
        .enumerate()
        .map(|(b, &c)| (lower + (b as f64 + 0.5) * width, c as f64 / norm))
        .collect()
}

/// The outline of a histogram of bin width `width` as a step polyline (starting and ending at zero).
fn steps(histogram: &[(f64, f64)], width: f64) -> Vec<(f64, f64)> {
    let mut points = Vec::with_capacity(2 * histogram.len() + 2);
    for (k, &(centre, density)) in histogram.iter().enumerate() {
        let (left, right) = (centre - 0.5 * width, centre + 0.5 * width);
        if k == 0 {
            points.push((left, 0.0));
        }
        points.push((left, density));
        points.push((right, density));
        if k + 1 == histogram.len() {
            points.push((right, 0.0));
        }
    }
    points
}

/// The largest value of a Gaussian density of standard deviation `sigma`.
fn gaussian_peak(sigma: f64) -> f64 {
    1.0 / (sigma * (2.0 * std::f64::consts::PI).sqrt())
}

/// The Gaussian density of mean `mean` and standard deviation `sigma` at `n` points over `[lower, upper]`.
fn gaussian(mean: f64, sigma: f64, lower: f64, upper: f64, n: usize) -> Vec<(f64, f64)> {
    let norm = gaussian_peak(sigma);
    (0..n)
        .map(|k| {
            let x = lower + (upper - lower) * k as f64 / (n - 1) as f64;
            (x, norm * (-0.5 * ((x - mean) / sigma).powi(2)).exp())
        })
        .collect()
}

/// Draw the force distribution of every intruder into `path` (`.png` or `.svg`): `forces[k]` is the
/// per-interval `[F_x, F_y]` series of the intruder named `names[k]` (in `T_0/r`), `caption` a short
/// description of the run for the panel titles. The window is the mean `+- 4.5` sigma of the wider component;
/// bins are `sqrt(n)` (8 to 60) over it.
///
/// # Errors
/// Fewer than two intervals (no spread to fit), a zero spread, mismatched inputs, or a drawing failure.
pub fn draw_force_distribution(
    path: &Path,
    names: &[String],
    forces: &[Vec<[f64; 2]>],
    caption: &str,
) -> Result<()> {
    if names.len() != forces.len() || names.is_empty() {
        return Err(Error::invalid(
            "forces",
            format!(
                "{} intruder names for {} force series (need one series per intruder, at least one)",
                names.len(),
                forces.len()
            ),
        ));
    }
    let mut panels = Vec::new();
    for (name, series) in names.iter().zip(forces) {
        let n = series.len();
        if n < 2 {
            return Err(Error::invalid(
                "intervals",
                format!("{n} intervals on intruder {name}: a distribution needs at least 2"),
            ));
        }
        let fx: Vec<f64> = series.iter().map(|f| f[0]).collect();
        let fy: Vec<f64> = series.iter().map(|f| f[1]).collect();
        let (sx, sy) = (SeriesStatistics::of(&fx), SeriesStatistics::of(&fy));
        let spread = sx.sigma.max(sy.sigma);
        if !(spread > 0.0 && spread.is_finite()) {
            return Err(Error::invalid(
                "forces",
                format!(
                    "intruder {name}: the per-interval forces have no spread (sigma = {spread})"
                ),
            ));
        }
        let centre = 0.5 * (sx.mean + sy.mean);
        let (lower, upper) = (centre - 4.5 * spread, centre + 4.5 * spread);
        let bins = ((n as f64).sqrt().round() as usize).clamp(8, 60);
        let width = (upper - lower) / bins as f64;
        let mut panel = Panel::new(
            format!("{name}: {caption}"),
            "per-interval force (T_0/r)",
            "probability density (r/T_0)",
        )
        .with_legend(LegendPosition::UpperRight);
        panel.x_range = Some((lower, upper));
        let mut peak = 0.0f64;
        for (component, stats, values, colour) in [("F_x", sx, &fx, 0), ("F_y", sy, &fy, 1)] {
            let histogram = density_histogram(values, lower, upper, bins);
            peak = histogram
                .iter()
                .map(|p| p.1)
                .fold(peak, f64::max)
                .max(gaussian_peak(stats.sigma));
            panel = panel
                .with_series(Series::new(
                    format!("{component}: {n} intervals"),
                    steps(&histogram, width),
                    colour,
                ))
                .with_series(
                    Series::new(
                        format!(
                            "Gaussian fit: mean {:+.3} +- {:.3}, sigma {:.3}",
                            stats.mean, stats.standard_error, stats.sigma
                        ),
                        gaussian(stats.mean, stats.sigma, lower, upper, 200),
                        colour,
                    )
                    .dashed(),
                );
        }
        // Head room for the legend above the peak.
        panels.push(panel.with_y_range(0.0, 1.5 * peak));
    }
    let width = 640 * panels.len() as u32;
    render(path, &panels, (width, 520))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_integrates_to_the_fraction_inside() {
        let values: Vec<f64> = (0..1000).map(|k| (k as f64 + 0.5) / 1000.0).collect();
        let h = density_histogram(&values, 0.0, 0.5, 10);
        let area: f64 = h.iter().map(|(_, d)| d * 0.05).sum();
        assert!((area - 0.5).abs() < 1e-12, "{area}");
        assert!(h.iter().all(|(_, d)| (d - 1.0).abs() < 1e-12));
        assert!((h[0].0 - 0.025).abs() < 1e-15);
        let outline = steps(&h, 0.05);
        assert_eq!(outline.len(), 2 * 10 + 2);
        assert_eq!(outline[0], (0.0, 0.0));
        assert!((outline.last().unwrap().0 - 0.5).abs() < 1e-12);
    }

    #[test]
    fn gaussian_is_normalised() {
        let g = gaussian(0.3, 2.0, 0.3 - 20.0, 0.3 + 20.0, 4001);
        let dx = 40.0 / 4000.0;
        let area: f64 = g.iter().map(|(_, y)| y * dx).sum();
        assert!((area - 1.0).abs() < 1e-3, "{area}");
    }

    #[test]
    fn too_few_intervals_are_refused() {
        let e = draw_force_distribution(
            Path::new("never.png"),
            &["A".to_string()],
            &[vec![[1.0, 2.0]]],
            "test",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("intervals") && e.contains("at least 2"), "{e}");
    }
}
