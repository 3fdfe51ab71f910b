//! Nonadditivity: the force on a target intruder against the vector sum of its pair forces, each pair computed
//! alone in the same box (SSW12 Fig. 3; docs/theory.md section 6.5), optionally swept over the x position of
//! another intruder.

use crate::geometry::chords::Axis;
use crate::study::model::{intruder_index, write_csv, ModelOverrides, Resolved};
use crate::theory::casimir::{nonadditivity, sweep_position, Nonadditivity};
use std::path::{Path, PathBuf};

/// A sweep of the x position of one intruder.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Name of the intruder moved.
    pub intruder: String,
    /// First x (length, r).
    pub from: f64,
    /// Last x (length, r).
    pub to: f64,
    /// Number of positions (at least 2).
    pub points: usize,
}

/// Settings of the nonadditivity study.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NonadditivitySettings {
    /// Configuration file (TOML).
    pub config: PathBuf,
    /// Name of the target intruder whose force is analysed.
    pub target: String,
    /// The sweep, if any (else one comparison).
    pub sweep: Option<Sweep>,
    /// State-point overrides and model switches.
    pub model: ModelOverrides,
    /// The CSV file, if any.
    pub out: Option<PathBuf>,
}

/// The resolved configuration, the target and the header lines of the CSV.
#[derive(Debug)]
pub struct Prepared {
    /// State point, model, geometry and pressure table.
    pub resolved: Resolved,
    /// Index of the target intruder.
    pub target: usize,
    /// `#` header lines of the CSV (without the result line).
    pub header: Vec<String>,
}

/// One position of a sweep: the force on the target in the full configuration and the sum of its pair forces.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SweepRow {
    /// x of the moved intruder (r).
    pub x: f64,
    /// Force on the target (T_0/r).
    pub full: [f64; 2],
    /// Sum of the pair forces on the target (T_0/r).
    pub pair_sum: [f64; 2],
    /// e = |sum of pairs - full| / |first pair|.
    pub deviation: f64,
}

/// What the nonadditivity study computed.
#[derive(Debug, Clone, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NonadditivityResult {
    /// One comparison.
    Comparison(Nonadditivity),
    /// A sweep: the CSV column of the position (`x_<name>`) and one row per position.
    Sweep {
        /// The position column, `x_<name>`.
        column: String,
        /// The rows.
        rows: Vec<SweepRow>,
    },
}

/// The most positions of a sweep (`--points`).
pub const MAX_SWEEP_POINTS: usize = 100_000;

/// Check the sweep's counts, before any work (and before an output folder is made).
///
/// # Errors
/// [`crate::Error::OutOfRange`] naming `--points` unless `2 <= points <= 100000`.
pub fn check_sweep(settings: &NonadditivitySettings) -> crate::Result<()> {
    match &settings.sweep {
        Some(sweep) if !(2..=MAX_SWEEP_POINTS).contains(&sweep.points) => {
            Err(crate::Error::out_of_range(
                "--points",
                sweep.points as f64,
                format!("2 <= points <= {MAX_SWEEP_POINTS} (positions of the sweep)"),
            ))
        }
        _ => Ok(()),
    }
}

/// The sweep's ends are coordinates of the box, as in a configuration file (which refuses x outside `[0, L)`):
/// a position outside was wrapped but printed as given.
///
/// # Errors
/// `--from` or `--to` outside `[0, L)`, named with the box side.
pub fn check_sweep_positions(
    settings: &NonadditivitySettings,
    prepared: &Prepared,
) -> crate::Result<()> {
    let Some(sweep) = &settings.sweep else {
        return Ok(());
    };
    let side = prepared.resolved.configuration.box_side();
    for (flag, x) in [("--from", sweep.from), ("--to", sweep.to)] {
        if !(x.is_finite() && (0.0..side).contains(&x)) {
            return Err(crate::Error::out_of_range(
                flag,
                x,
                format!(
                    "0 <= x < box_side = {} (a coordinate of the box, in r)",
                    crate::error::show_value(side)
                ),
            ));
        }
    }
    Ok(())
}

/// Resolve the configuration and the target.
///
/// # Errors
/// A bad configuration file, state point, or an unknown target.
pub fn prepare(settings: &NonadditivitySettings) -> anyhow::Result<Prepared> {
    let resolved = settings.model.resolve(&settings.config)?;
    let target = intruder_index(&resolved.configuration, "--target", &settings.target)?;
    let mut header = resolved.header_lines(&settings.config);
    header.push(format!(
        "target: {}; e = |sum of pair forces - full force| / |first pair force|, pairs computed alone in the same box",
        settings.target
    ));
    Ok(Prepared {
        resolved,
        target,
        header,
    })
}

/// Compute the comparison or the sweep.
///
/// # Errors
/// An unknown intruder to sweep, fewer than 2 or more than 100000 points, a failed force computation.
pub fn compute(
    settings: &NonadditivitySettings,
    prepared: &Prepared,
) -> anyhow::Result<NonadditivityResult> {
    let resolved = &prepared.resolved;
    let configuration = &resolved.configuration;
    let Some(sweep) = &settings.sweep else {
        let report = nonadditivity(&resolved.table, configuration, prepared.target)?;
        return Ok(NonadditivityResult::Comparison(report));
    };
    let moved = intruder_index(configuration, "--sweep-x", &sweep.intruder)?;
    let (from, to) = (sweep.from, sweep.to);
    check_sweep(settings)?;
    check_sweep_positions(settings, prepared)?;
    let positions: Vec<f64> = (0..sweep.points)
        .map(|i| from + (to - from) * i as f64 / (sweep.points - 1) as f64)
        .collect();
    let reports = sweep_position(
        &resolved.table,
        configuration,
        prepared.target,
        moved,
        Axis::X,
        &positions,
        resolved.point.disk_radius(),
    )?;
    let rows = reports
        .iter()
        .map(|(x, r)| SweepRow {
            x: *x,
            full: r.full,
            pair_sum: r.pair_sum,
            deviation: r.deviation,
        })
        .collect();
    Ok(NonadditivityResult::Sweep {
        column: format!("x_{}", sweep.intruder),
        rows,
    })
}

fn term_row(term: &str, f: [f64; 2]) -> Vec<String> {
    vec![
        term.to_string(),
        f[0].to_string(),
        f[1].to_string(),
        f[0].hypot(f[1]).to_string(),
    ]
}

/// The file [`write()`] writes in an output folder.
pub const CSV_FILE: &str = "nonadditivity.csv";

/// Write `result` as CSV to `out` (standard output for `None`): the terms of the comparison, or one row per sweep
/// position.
///
/// # Errors
/// The file cannot be written.
pub fn write(
    out: Option<&Path>,
    prepared: &Prepared,
    result: &NonadditivityResult,
) -> crate::Result<()> {
    let mut header = prepared.header.clone();
    match result {
        NonadditivityResult::Comparison(report) => {
            let mut rows = vec![term_row("full", report.full)];
            for pair in &report.pairs {
                rows.push(term_row(&format!("pair-{}", pair.partner), pair.force));
            }
            rows.push(term_row("pair-sum", report.pair_sum));
            header.push(format!("nonadditivity e = {}", report.deviation));
            write_csv(out, &header, &["term", "f_x", "f_y", "f_abs"], &rows)
        }
        NonadditivityResult::Sweep { column, rows } => {
            let cells: Vec<Vec<String>> = rows
                .iter()
                .map(|r| {
                    [
                        r.x,
                        r.full[0],
                        r.full[1],
                        r.pair_sum[0],
                        r.pair_sum[1],
                        r.deviation,
                    ]
                    .iter()
                    .map(|v| v.to_string())
                    .collect()
                })
                .collect();
            write_csv(
                out,
                &header,
                &[column, "full_x", "full_y", "pair_sum_x", "pair_sum_y", "e"],
                &cells,
            )
        }
    }
}
