//! Table 1: |F| and theta of the force on a test intruder at the points A-D around the square: SSW12's rows, ours
//! under every geometry rule at phi = 0.24 and 0.54, and the MD rows where those runs exist.

use super::{header, row, Layout, ReproduceOutput, CENTI, EXCLUSION_FACTOR, TEST_RADIUS};
use crate::study::field::{centroid_and_extent, default_points, point_name};
use crate::study::model::write_csv;
use crate::theory::maps::curves::{square_configuration, test_point_forces};
use crate::theory::{GeometryRule, ModelOptions};
use std::path::Path;

/// Folder of the MD runs of the square with a test intruder at each Table 1 point (`square-A` ... `square-D`),
/// read when present (never simulated here).
pub const TABLE_1_MD: &str = "data/validation/geometry-0.24";

/// One row of Table 1 (long format): `|F|` and `theta` of the force on the test intruder at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Table1Row {
    /// Packing fraction.
    pub phi: f64,
    /// `ssw12-sim`, `ssw12-theory`, a geometry rule's name, or `md`.
    pub source: String,
    /// Point label (A-D).
    pub point: String,
    /// Position of the point (r; NaN for SSW12's rows, whose points are not given).
    pub position: [f64; 2],
    /// `|F|` (0.01 T_0/r) and its standard error (NaN where there is none).
    pub magnitude: (f64, f64),
    /// `theta = atan2(F_y, F_x)` (degrees) and its standard error.
    pub angle: (f64, f64),
    /// MD intervals (0 for the theory).
    pub intervals: usize,
}

/// SSW12's Table 1 (|F| in 0.01 T_0/r, theta in degrees, points A-D).
const SSW12_TABLE_1: [(f64, &str, [f64; 4], [f64; 4]); 4] = [
    (
        0.24,
        "ssw12-sim",
        [1.0, 2.2, 3.4, 3.7],
        [13.0, 92.0, 51.0, 44.0],
    ),
    (
        0.24,
        "ssw12-theory",
        [1.17, 2.52, 3.97, 4.32],
        [7.0, 90.0, 60.0, 45.0],
    ),
    (
        0.54,
        "ssw12-sim",
        [0.2, 0.2, 0.2, 0.0],
        [19.0, 88.0, -32.0, f64::NAN],
    ),
    (
        0.54,
        "ssw12-theory",
        [0.24, 0.26, 0.25, 0.02],
        [28.0, 90.0, -24.0, 225.0],
    ),
];

/// Table 1: SSW12's rows, ours under every geometry rule at phi = 0.24 and 0.54 at the `field` default points,
/// and the MD rows of [`TABLE_1_MD`] where those runs exist (the force on the test intruder `T`, theory at the
/// run's `T_s` is not applied to the table: MD in T_0/r as measured).
pub(crate) fn write_table_1(layout: &Layout, out: &mut ReproduceOutput) -> anyhow::Result<()> {
    let square = square_configuration()?;
    let (centre, s) = centroid_and_extent(&square);
    let points: Vec<(String, [f64; 2])> = default_points(centre, s)
        .into_iter()
        .enumerate()
        .map(|(i, p)| (point_name(i), p))
        .collect();
    let mut rows = paper_rows(&points);
    rows.extend(theory_rows(&square, &points)?);
    let (md, missing) = md_rows(&points);
    rows.extend(md);
    write(layout, out, &rows, &points)?;
    if !missing.is_empty() {
        out.summary.push(row(
            "Table 1 MD rows",
            "simulation rows S",
            format!("left out, no MD run: {}", missing.join(", ")),
        ));
    }
    summarise(&rows, out);
    Ok(())
}

/// SSW12's rows (their points are not given: positions NaN).
fn paper_rows(points: &[(String, [f64; 2])]) -> Vec<Table1Row> {
    let mut rows = Vec::new();
    for (phi, source, magnitude, angle) in SSW12_TABLE_1 {
        for (k, (label, _)) in points.iter().enumerate() {
            rows.push(Table1Row {
                phi,
                source: source.into(),
                point: label.clone(),
                position: [f64::NAN; 2],
                magnitude: (magnitude[k], f64::NAN),
                angle: (angle[k], f64::NAN),
                intervals: 0,
            });
        }
    }
    rows
}

/// Our theory under every geometry rule at phi = 0.24 and 0.54.
fn theory_rows(
    square: &crate::Configuration,
    points: &[(String, [f64; 2])],
) -> anyhow::Result<Vec<Table1Row>> {
    let mut rows = Vec::new();
    for phi in [0.24, 0.54] {
        for rule in GeometryRule::ALL {
            let options = ModelOptions {
                geometry: rule,
                ..ModelOptions::default()
            };
            let forces = test_point_forces(
                square,
                phi,
                0.8,
                &options,
                TEST_RADIUS,
                EXCLUSION_FACTOR,
                points,
            )?;
            for f in forces {
                rows.push(Table1Row {
                    phi,
                    source: rule.name().into(),
                    point: f.label.clone(),
                    position: f.position,
                    magnitude: (CENTI * f.magnitude(), f64::NAN),
                    angle: (f.angle_degrees(), f64::NAN),
                    intervals: 0,
                });
            }
        }
    }
    Ok(rows)
}

/// The MD rows of [`TABLE_1_MD`], and the runs missing.
fn md_rows(points: &[(String, [f64; 2])]) -> (Vec<Table1Row>, Vec<String>) {
    let mut rows = Vec::new();
    let mut missing = Vec::new();
    for (label, position) in points {
        let dir = Path::new(TABLE_1_MD).join(format!("square-{label}"));
        let Ok(md) = crate::validation::geometry::md_folder_points(&dir) else {
            missing.push(dir.display().to_string());
            continue;
        };
        let Some(t) = md.iter().find(|p| {
            let c = p.configuration.intruders()[p.index].center;
            (c[0] - position[0]).hypot(c[1] - position[1]) < 1e-9
        }) else {
            missing.push(format!("{} (no intruder at the point)", dir.display()));
            continue;
        };
        let [fx, fy] = t.force;
        let [ex, ey] = t.error;
        let m = fx.hypot(fy);
        // Linear error propagation of |F| and atan2(F_y, F_x).
        let dm = ((fx * ex).powi(2) + (fy * ey).powi(2)).sqrt() / m;
        let da = ((fy * ex).powi(2) + (fx * ey).powi(2)).sqrt() / (m * m);
        rows.push(Table1Row {
            phi: t.phi,
            source: "md".into(),
            point: label.clone(),
            position: *position,
            magnitude: (CENTI * m, CENTI * dm),
            angle: (fy.atan2(fx).to_degrees(), da.to_degrees()),
            intervals: t.intervals,
        });
    }
    (rows, missing)
}

/// Write table1.csv.
fn write(
    layout: &Layout,
    out: &mut ReproduceOutput,
    rows: &[Table1Row],
    points: &[(String, [f64; 2])],
) -> anyhow::Result<()> {
    let columns = [
        "phi",
        "source",
        "point",
        "x",
        "y",
        "f_abs",
        "f_abs_error",
        "theta_deg",
        "theta_error_deg",
        "intervals",
    ];
    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.phi.to_string(),
                r.source.clone(),
                r.point.clone(),
                r.position[0].to_string(),
                r.position[1].to_string(),
                r.magnitude.0.to_string(),
                r.magnitude.1.to_string(),
                r.angle.0.to_string(),
                r.angle.1.to_string(),
                r.intervals.to_string(),
            ]
        })
        .collect();
    let position_line = points
        .iter()
        .map(|(l, p)| format!("{l} = ({}, {})", p[0], p[1]))
        .collect::<Vec<_>>()
        .join(", ");
    let h = header(&[
        "SSW12 Table 1: |F| (f_abs, units 0.01 T_0/r) and theta = atan2(F_y, F_x) (degrees) of the force on a test intruder; one row per state point, source and point",
        "square of four fixed intruders R = 10 at (70|130, 70|130), L = 200 (data/configs/square.toml); test intruder R = 10; excluded below 3R",
        &format!("our points: {position_line} (generic positions); SSW12 do not give their square or their points (x, y NaN), so only the pattern compares"),
        "sources: ssw12-sim, ssw12-theory (the paper), normal, frames, axis (our theory under each geometry rule, docs/theory.md 6.5, at T_0), md (our MD, data/validation/geometry-0.24/square-<point>, block standard errors, in T_0/r as measured at T_s)",
    ]);
    let csv = layout.data.join("table1.csv");
    write_csv(Some(&csv), &h, &columns, &cells)?;
    out.files.push(csv);
    Ok(())
}

/// The rows of one state point and source as summary text.
fn format_rule(rows: &[Table1Row], phi: f64, source: &str) -> String {
    rows.iter()
        .filter(|r| r.phi == phi && r.source == source)
        .map(|r| {
            if r.magnitude.1.is_finite() {
                format!(
                    "{} {:.2}+-{:.2} at {:.0}+-{:.0}",
                    r.point, r.magnitude.0, r.magnitude.1, r.angle.0, r.angle.1
                )
            } else {
                format!("{} {:.2} at {:.0}", r.point, r.magnitude.0, r.angle.0)
            }
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// One summary statement per state point and source of ours, beside SSW12's.
fn summarise(rows: &[Table1Row], out: &mut ReproduceOutput) {
    for phi in [0.24, 0.54] {
        for source in ["normal", "frames", "axis", "md"] {
            let text = format_rule(rows, phi, source);
            if text.is_empty() {
                continue;
            }
            let paper = if source == "md" {
                "ssw12-sim"
            } else {
                "ssw12-theory"
            };
            out.summary.push(row(
                &format!("Table 1, phi = {phi}, {source} (|F| in 0.01 T_0/r at theta degrees)"),
                &format_rule(rows, phi, paper),
                text,
            ));
        }
    }
}
