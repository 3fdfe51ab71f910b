//! Signal per unit of work: the error of the reference-pair force `F_AB` from the per-interval logs of a recorded
//! pair run, for the estimators that need no new simulation (docs/md-engine.md, "Estimators per unit of work"):
//!
//! * the impulse on one intruder alone (`-F_x` on A, `F_x` on B);
//! * the antisymmetric combination `(F_x,B - F_x,A)/2` (the `F_AB` that `validate` reports), with the measured
//!   A-B correlation of the per-interval forces, which sets its gain: `Var = (s_A^2 + s_B^2 - 2 cov)/4`;
//! * the same with intervals merged in groups of 2, 4 and 8 (an interval length `tau` 2, 4, 8 times longer): with
//!   block errors the error must not depend on `tau`, which makes `tau` a bookkeeping choice.
//!
//! Work is counted in disk-disk collisions (machine-independent); `error_per_1e9_collisions` is the standard
//! error scaled to 10^9 collisions (`error sqrt(collisions / 1e9)`), so the ratio of two rows squared is their
//! ratio of cost to the same error.

use super::geometry::read_columns;
use crate::error::Result;
use crate::md::statistics::SeriesStatistics;
use std::path::Path;

/// One estimator of the pair force.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimatorRow {
    /// What is estimated and how.
    pub estimator: String,
    /// Samples (intervals, or merged intervals) over all replicas.
    pub samples: usize,
    /// Mean (T_0/r).
    pub mean: f64,
    /// Standard error (block averaging, replicas combined) (T_0/r).
    pub error: f64,
    /// The error scaled to 10^9 disk-disk collisions (T_0/r).
    pub error_per_1e9_collisions: f64,
}

/// The estimator table of a pair run: `logs` are the per-replica interval logs (`F_x_A`, `F_x_B` columns),
/// `collisions` the disk-disk collisions they hold in all. Returns the rows and the A-B correlation coefficient of
/// the per-interval `F_x`.
///
/// # Errors
/// An unreadable log or one without the columns of intruders A and B.
pub fn pair_estimators(logs: &[&Path], collisions: u64) -> Result<(Vec<EstimatorRow>, f64)> {
    let names = ["A".to_string(), "B".to_string()];
    let mut series: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
    for log in logs {
        let c = read_columns(log, &names)?;
        series.push((c[0].clone(), c[2].clone()));
    }
    let scale = (collisions as f64 / 1e9).sqrt();
    let row = |name: String, pick: &dyn Fn(f64, f64) -> f64, group: usize| {
        let parts: Vec<SeriesStatistics> = series
            .iter()
            .map(|(a, b)| {
                let values: Vec<f64> = a
                    .chunks_exact(group)
                    .zip(b.chunks_exact(group))
                    .map(|(ca, cb)| {
                        ca.iter().zip(cb).map(|(&x, &y)| pick(x, y)).sum::<f64>() / group as f64
                    })
                    .collect();
                SeriesStatistics::of(&values)
            })
            .collect();
        let s = SeriesStatistics::combine(&parts);
        EstimatorRow {
            estimator: name,
            samples: s.samples,
            mean: s.mean,
            error: s.standard_error,
            error_per_1e9_collisions: s.standard_error * scale,
        }
    };
    let mut rows = vec![
        row("impulse on A alone, -F_x,A".into(), &|a, _| -a, 1),
        row("impulse on B alone, F_x,B".into(), &|_, b| b, 1),
        row(
            "antisymmetric (F_x,B - F_x,A)/2 (default)".into(),
            &|a, b| 0.5 * (b - a),
            1,
        ),
    ];
    for group in [2, 4, 8] {
        rows.push(row(
            format!("antisymmetric, intervals merged by {group} (tau x {group})"),
            &|a, b| 0.5 * (b - a),
            group,
        ));
    }
    // The per-interval correlation of F_x on A and on B, pooled over replicas.
    let (mut sa, mut sb, mut saa, mut sbb, mut sab, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (a, b) in &series {
        for (&x, &y) in a.iter().zip(b) {
            sa += x;
            sb += y;
            saa += x * x;
            sbb += y * y;
            sab += x * y;
            n += 1.0;
        }
    }
    let cov = sab / n - sa * sb / (n * n);
    let correlation = cov / ((saa / n - sa * sa / (n * n)) * (sbb / n - sb * sb / (n * n))).sqrt();
    Ok((rows, correlation))
}

/// The rows as a Markdown table, each with its cost to the error of `rows[baseline]` relative to that row.
pub fn markdown(rows: &[EstimatorRow], baseline: usize) -> String {
    let reference = rows
        .get(baseline)
        .map_or(f64::NAN, |r| r.error_per_1e9_collisions);
    let mut out = String::from(
        "| estimator | samples | mean (T_0/r) | error | error per 1e9 collisions | relative cost |\n|---|---|---|---|---|---|\n",
    );
    for r in rows {
        out.push_str(&format!(
            "| {} | {} | {:+.4} | {:.4} | {:.4} | {:.2} |\n",
            r.estimator,
            r.samples,
            r.mean,
            r.error,
            r.error_per_1e9_collisions,
            (r.error_per_1e9_collisions / reference).powi(2)
        ));
    }
    out
}
