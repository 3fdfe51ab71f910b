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

/// The file the forces are written to in an output folder.
pub const CSV_FILE: &str = "forces.csv";

/// The columns of the forces CSV.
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

/// Write the forces of `report` as CSV to `out` (standard output for `None`), with the header lines of
/// `resolved` (read from `config`).
///
/// # Errors
/// The file cannot be written.
pub fn write(
    out: Option<&Path>,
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

/// The forces with the MD's measured structure factors in the integrand ([`crate::validation::from_structure`]).
#[derive(Debug, Clone)]
pub struct StructureForces {
    /// The forces (T_0/r at the configuration's T_0) and the pair force.
    pub report: ForceReport,
    /// Standard errors of `(F_x, F_y)` per intruder from the MD errors (`None`: the run recorded none).
    pub errors: Option<Vec<[f64; 2]>>,
    /// Standard error of the pair force.
    pub pair_error: Option<f64>,
    /// What the structure factors are: the run folder, its phi, alpha, samples and T_s/T_0.
    pub source: String,
}

/// The forces on the resolved configuration with `S_nn`, `S_nT` measured by the `md` run in `run` (its
/// `summary.json`), which must be at the configuration's `phi` and `alpha`.
///
/// # Errors
/// A folder without a readable summary or structure factors, a run at another state point, or a failed force
/// computation.
pub fn compute_from_structure(resolved: &Resolved, run: &Path) -> anyhow::Result<StructureForces> {
    use crate::validation::from_structure::{forces_from_structure, structure_of_run};
    let (structure, alpha) = structure_of_run(run)?;
    let (phi, own_alpha) = (
        resolved.point.packing_fraction(),
        resolved.point.restitution(),
    );
    if (structure.phi - phi).abs() > 1e-9 || (alpha - own_alpha).abs() > 1e-9 {
        return Err(crate::Error::invalid(
            "--structure",
            format!(
                "{}: the run is at phi = {}, alpha = {}, the configuration at phi = {phi}, alpha = {own_alpha}; \
                 give --phi/--alpha of the run or another run",
                run.display(),
                structure.phi,
                alpha
            ),
        )
        .into());
    }
    // The structure-factor forces are computed at T_0 = 1; forces are proportional to T_0.
    let scale = resolved.point.mean_field_temperature();
    let measured = forces_from_structure(
        &structure,
        &resolved.configuration,
        alpha,
        &resolved.options,
    )?;
    let report = ForceReport {
        forces: resolved
            .configuration
            .intruders()
            .iter()
            .zip(&measured.forces)
            .map(|(k, f)| IntruderForce {
                name: k.name.clone(),
                center: k.center,
                radius: k.radius,
                force: [f[0] * scale, f[1] * scale],
            })
            .collect(),
        pair: measured.pair.map(|(p, _)| p * scale),
    };
    let pair_error = measured.pair.and_then(|(_, e)| e).map(|e| e * scale);
    Ok(StructureForces {
        report,
        errors: measured
            .errors
            .map(|e| e.iter().map(|v| [v[0] * scale, v[1] * scale]).collect()),
        pair_error,
        source: format!(
            "S_nn, S_nT measured by the md run {} (phi = {}, alpha = {alpha}, T_s/T_0 = {:.4}), in g(k) for \
             k r <= 0.25, the theory's from 0.35 (docs/md-engine.md, \"Forces from measured structure factors\")",
            run.display(),
            structure.phi,
            structure.temperature_ratio
        ),
    })
}
