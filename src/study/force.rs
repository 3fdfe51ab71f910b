//! The fluctuation-induced force on every intruder of a configuration file (docs/theory.md sections 6.3 and
//! 6.5), and SSW12's pair force when there are two.

use crate::study::model::{write_csv, ModelOverrides, Resolved};
use crate::theory::casimir::{pair_force, IntruderForce};
use std::path::{Path, PathBuf};

/// Settings of the force study.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ForceSettings {
    /// Configuration file (TOML: phi, alpha, box_side, `[[intruder]]` tables with x, y, radius).
    pub config: PathBuf,
    /// State-point overrides and model switches.
    pub model: ModelOverrides,
    /// The CSV file of the forces, if any.
    pub out: Option<PathBuf>,
}

/// The CSV columns of the forces.
pub const FORCE_COLUMNS: [&str; 8] = [
    "intruder",
    "x",
    "y",
    "radius",
    "f_x",
    "f_y",
    "f_abs",
    "angle_deg",
];

/// What the force study computed.
#[derive(Debug, Clone)]
pub struct ForceReport {
    /// The force on every intruder.
    pub forces: Vec<IntruderForce>,
    /// SSW12's pair force F_AB (T_0/r, > 0 repulsion) when the configuration has two intruders.
    pub pair: Option<f64>,
}

/// The forces of the resolved configuration.
///
/// # Errors
/// A failed force computation.
pub fn compute(resolved: &Resolved) -> anyhow::Result<ForceReport> {
    let forces = resolved.table.forces(&resolved.configuration)?;
    let pair = if forces.len() == 2 {
        Some(pair_force(&resolved.table, &resolved.configuration)?)
    } else {
        None
    };
    Ok(ForceReport { forces, pair })
}

/// The sign of a pair force in words.
pub fn describe_pair(value: f64) -> &'static str {
    if value > 0.0 {
        "repulsion"
    } else if value < 0.0 {
        "attraction"
    } else {
        "zero"
    }
}

/// The line that states the pair force (printed, and a header line of the CSV).
pub fn pair_line(pair: f64) -> String {
    format!(
        "pair force F_AB = {pair:+.7} T_0/r ({}; F_AB > 0 is repulsion)",
        describe_pair(pair)
    )
}

/// Write the forces of `report` as CSV to `out`, with the header lines of `resolved` (read from `config`).
///
/// # Errors
/// The file cannot be written.
pub fn write(
    out: &Path,
    config: &Path,
    resolved: &Resolved,
    report: &ForceReport,
) -> crate::Result<()> {
    let mut header = resolved.header_lines(config);
    header.extend(report.pair.map(pair_line));
    let rows: Vec<Vec<String>> = report
        .forces
        .iter()
        .map(|f| {
            vec![
                f.name.clone(),
                f.center[0].to_string(),
                f.center[1].to_string(),
                f.radius.to_string(),
                f.force[0].to_string(),
                f.force[1].to_string(),
                f.magnitude().to_string(),
                f.angle_degrees().to_string(),
            ]
        })
        .collect();
    write_csv(out, &header, &FORCE_COLUMNS, &rows)
}
