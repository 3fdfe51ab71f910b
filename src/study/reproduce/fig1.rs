//! Fig. 1b: the pair force F_AB of the reference pair against phi, with its variants (D_AB, alpha, the small-k
//! model, kick-T noise, the geometry rules) and our recorded MD.

use super::{
    draw_lines, header, md_series, note_missing, panel_extent, row, scaled, value_at,
    write_md_pairs, zero_line, Layout, ReproduceOutput, Resolution, CENTI, MD_PAIR_RUNS,
};
use crate::io::csv_out::write_table;
use crate::plot::colour::MEASURED;
use crate::plot::lines::{LegendPosition, Panel, Series};
use crate::theory::maps::curves::{figure_1b_curves, linear_points, LabelledCurve};
use crate::validation::recorded::{best_pairs, RecordedPair};

/// One row of fig1b-force-vs-phi.csv: the packing fraction and the force of every curve (T_0/r), in the order of
/// the curves.
#[derive(Debug, Clone, PartialEq)]
pub struct Fig1bRow {
    /// Packing fraction.
    pub phi: f64,
    /// F_AB of each curve at `phi` (T_0/r).
    pub forces: Vec<f64>,
}

impl Fig1bRow {
    /// The CSV values: phi, then the forces.
    pub fn values(&self) -> Vec<f64> {
        let mut values = vec![self.phi];
        values.extend(&self.forces);
        values
    }
}

/// The rows of the curves sampled at `phis`.
pub fn rows_of(phis: &[f64], curves: &[LabelledCurve]) -> Vec<Fig1bRow> {
    phis.iter()
        .enumerate()
        .map(|(i, &phi)| Fig1bRow {
            phi,
            forces: curves.iter().map(|c| c.points[i].1).collect(),
        })
        .collect()
}

/// Fig. 1b: the CSV of the curves and of the MD, the figure, and two summary statements.
pub(crate) fn figure_1b(
    layout: &Layout,
    res: &Resolution,
    out: &mut ReproduceOutput,
) -> anyhow::Result<()> {
    let mut phis = linear_points(0.10, 0.70, res.packing_fractions);
    for extra in [0.24, 0.54, 0.66] {
        if !phis.iter().any(|p| (p - extra).abs() < 1e-9) {
            phis.push(extra);
        }
    }
    phis.sort_by(f64::total_cmp);
    let curves = figure_1b_curves(&phis)?;
    write_curves(layout, out, &phis, &curves)?;
    let md = recorded_md(layout, out)?;
    let mut panel = Panel::new(
        "SSW12 Fig. 1b: pair force against packing fraction (L = 200 r, R = 10 r)",
        "packing fraction phi",
        "F_AB / (0.01 T_0/r)   (> 0 repulsion)",
    )
    .with_legend(LegendPosition::LowerLeft)
    .with_series(zero_line(0.10, 0.70));
    for (i, c) in curves.iter().enumerate() {
        let s = Series::new(c.label.clone(), scaled(&c.points, CENTI), i);
        panel = panel.with_series(if c.variant { s.dashed() } else { s });
    }
    let quick = |p: &&RecordedPair| p.source.ends_with("/quick");
    for (k, (label, pick)) in [("MD, long runs", false), ("MD, quick sweep", true)]
        .into_iter()
        .enumerate()
    {
        let chosen: Vec<&RecordedPair> = md.iter().filter(|p| quick(p) == pick).collect();
        if chosen.is_empty() {
            continue;
        }
        panel = panel.with_series(md_series(
            &format!("{label}, F T_0/T_s +- 1 sigma"),
            chosen.iter().map(|p| (p.phi, p.per_temperature())),
            MEASURED[k],
        ));
    }
    // The frame holds the curves and the MD means (error bars beyond it are clipped).
    let (lo, hi) = panel_extent(&panel);
    panel = panel.with_y_range(lo, hi);
    draw_lines(layout, out, "fig1b-force-vs-phi", vec![panel], (1100, 700))?;

    summarise(&curves, out);
    Ok(())
}

/// fig1b-force-vs-phi.csv: one row per packing fraction, one column per curve.
fn write_curves(
    layout: &Layout,
    out: &mut ReproduceOutput,
    phis: &[f64],
    curves: &[LabelledCurve],
) -> anyhow::Result<()> {
    let mut columns = vec!["phi".to_string()];
    columns.extend(curves.iter().map(|c| csv_name(&c.label)));
    let rows: Vec<Vec<f64>> = rows_of(phis, curves).iter().map(Fig1bRow::values).collect();
    let csv = layout.data.join("fig1b-force-vs-phi.csv");
    let cols: Vec<&str> = columns.iter().map(String::as_str).collect();
    write_table(
        Some(&csv),
        &header(&[
            "SSW12 Fig. 1b: F_AB against phi; reference pair L = 200, R = 10, D_AB = 30, alpha = 0.8 unless the column says otherwise",
            "columns: f_<variant> in T_0/r",
        ]),
        &cols,
        &rows,
    )?;
    out.files.push(csv);
    Ok(())
}

/// Our MD of the reference pair (the long runs and the quick sweep), written to fig1b-md.csv.
fn recorded_md(layout: &Layout, out: &mut ReproduceOutput) -> anyhow::Result<Vec<RecordedPair>> {
    let (md, missing) = best_pairs(&MD_PAIR_RUNS, |p| {
        (p.distance - 30.0).abs() < 1e-9
            && (p.alpha - 0.8).abs() < 1e-12
            && p.box_side == 200.0
            && p.radius == 10.0
    })?;
    note_missing(out, "Fig. 1b", &missing);
    let md_csv = layout.data.join("fig1b-md.csv");
    write_md_pairs(
        &md_csv,
        "SSW12 Fig. 1b, our MD: the reference pair (L = 200, R = 10, D_AB = 30, alpha = 0.8), finished points of the validate folders named in `source`",
        &md,
    )?;
    out.files.push(md_csv);
    Ok(md)
}

/// Two summary statements: the sign pattern of the reference curve and F_0 at phi = 0.66.
fn summarise(curves: &[LabelledCurve], out: &mut ReproduceOutput) {
    let reference = &curves[0].points;
    let f = |phi| value_at(reference, phi).unwrap_or(f64::NAN);
    let positive_below = reference.iter().filter(|p| p.0 < 0.50).all(|p| p.1 > 0.0);
    let negative_above = reference.iter().filter(|p| p.0 > 0.56).all(|p| p.1 < 0.0);
    out.summary.push(row(
        "Fig. 1b: sign pattern of F_AB (reference pair)",
        "repulsive below phi_c, attractive above",
        format!(
            "{} for phi <= 0.50, {} for phi >= 0.57 (F(0.24) = {:+.4}, F(0.54) = {:+.4})",
            if positive_below {
                "repulsive at every phi"
            } else {
                "NOT repulsive everywhere"
            },
            if negative_above {
                "attractive at every phi"
            } else {
                "NOT attractive everywhere"
            },
            f(0.24),
            f(0.54)
        ),
    ));
    out.summary.push(row(
        "Fig. 1b / text: F_0 at phi = 0.66 (reference pair)",
        "-0.023 T_0/r (simulation; Eq. (2) overestimates the magnitude)",
        format!(
            "{:+.4} T_0/r (full model), {:+.4} (small-k model)",
            f(0.66),
            curve_value(curves, "small-k", 0.66)
        ),
    ));
}

fn curve_value(curves: &[LabelledCurve], label_part: &str, x: f64) -> f64 {
    curves
        .iter()
        .find(|c| c.label.contains(label_part))
        .and_then(|c| value_at(&c.points, x))
        .unwrap_or(f64::NAN)
}

fn csv_name(label: &str) -> String {
    let lower = label.to_ascii_lowercase();
    if lower.starts_with("reference") {
        return "f_reference".into();
    }
    let mut name = String::from("f_");
    for ch in lower.chars() {
        if ch.is_ascii_alphanumeric() || ch == '.' {
            name.push(ch);
        } else if !name.ends_with('_') {
            name.push('_');
        }
    }
    name.trim_end_matches('_')
        .replace("_r", "")
        .replace("__", "_")
}
