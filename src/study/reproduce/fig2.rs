//! Fig. 2 at phi = 0.24: the pair force of the reference pair against (a) D_AB, under the axis and normal rules,
//! with our recorded MD; (b) the temperature T_0, with the linear relation; (c) the box side L, with the fit
//! h(L) = a ln L + b and its residual.

use super::{
    draw_lines, header, md_series, note_missing, row, scaled, value_at, write_md_pairs, zero_line,
    Layout, ReproduceOutput, Resolution, CENTI, MD_PAIR_RUNS,
};
use crate::io::csv_out::write_table;
use crate::plot::colour::MEASURED;
use crate::plot::lines::{LegendPosition, Panel, Series};
use crate::theory::maps::curves::{
    force_against_box_side, force_against_distance, force_against_temperature, linear_points,
    paper_options, LogarithmicFit,
};
use crate::theory::maps::models::ReferencePairModel;
use crate::theory::ModelOptions;
use crate::validation::recorded::{best_pairs, RecordedPair};

/// The state point of Fig. 2.
const PHI: f64 = 0.24;
/// The restitution of Fig. 2.
const ALPHA: f64 = 0.8;

/// One row of fig2a-force-vs-distance.csv.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistanceRow {
    /// Centre distance D_AB (r).
    pub d: f64,
    /// F_AB under the axis rule (SSW12's construction; T_0/r).
    pub f: f64,
    /// F_AB under the default normal rule (T_0/r).
    pub f_normal: f64,
}

/// One row of fig2b-force-vs-temperature.csv.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TemperatureRow {
    /// Temperature T_0 (units of the reference T_0).
    pub t: f64,
    /// F_AB (T_0,ref/r).
    pub f: f64,
    /// The linear relation F(T_0 = 1) T_0.
    pub f_linear: f64,
}

/// One row of fig2c-force-vs-box-side.csv.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxSideRow {
    /// Box side L (r).
    pub l: f64,
    /// F_AB (T_0/r).
    pub f: f64,
    /// The fit h(L) = a ln L + b.
    pub h: f64,
    /// F_AB - h(L).
    pub residual: f64,
}

/// The curves of Fig. 2.
struct Curves {
    by_distance: Vec<DistanceRow>,
    by_temperature: Vec<TemperatureRow>,
    by_box_side: Vec<BoxSideRow>,
    fit: LogarithmicFit,
    /// F(T_0 = 1) (T_0/r).
    f1: f64,
    md: Vec<RecordedPair>,
}

fn compute(res: &Resolution, out: &mut ReproduceOutput) -> anyhow::Result<Curves> {
    let model = ReferencePairModel::reference(paper_options());
    let distances = linear_points(25.0, 100.0, res.distances);
    let axis = force_against_distance(&model, PHI, ALPHA, &distances)?;
    let normal_model = ReferencePairModel::reference(ModelOptions::default());
    let normal = force_against_distance(&normal_model, PHI, ALPHA, &distances)?;
    let temperatures = linear_points(0.25, 2.0, res.temperatures.max(2));
    let by_temperature = force_against_temperature(&model, PHI, ALPHA, 30.0, &temperatures)?;
    let fit = force_against_box_side(&model, PHI, ALPHA, 30.0, res.box_sides)?;
    let (md, missing) = best_pairs(&MD_PAIR_RUNS, |p| {
        (p.phi - PHI).abs() < 1e-9
            && (p.alpha - ALPHA).abs() < 1e-12
            && p.box_side == 200.0
            && p.radius == 10.0
    })?;
    note_missing(out, "Fig. 2a", &missing);
    let f1 = force_against_temperature(&model, PHI, ALPHA, 30.0, &[1.0])?[0].1;
    Ok(Curves {
        by_distance: axis
            .iter()
            .zip(&normal)
            .map(|(a, n)| DistanceRow {
                d: a.0,
                f: a.1,
                f_normal: n.1,
            })
            .collect(),
        by_temperature: by_temperature
            .iter()
            .map(|&(t, f)| TemperatureRow {
                t,
                f,
                f_linear: f1 * t,
            })
            .collect(),
        by_box_side: fit
            .points
            .iter()
            .map(|&(l, f)| BoxSideRow {
                l,
                f,
                h: fit.value(l),
                residual: f - fit.value(l),
            })
            .collect(),
        fit,
        f1,
        md,
    })
}

/// Fig. 2: the four CSV files, the figure and three summary statements.
pub(crate) fn figure_2(
    layout: &Layout,
    res: &Resolution,
    out: &mut ReproduceOutput,
) -> anyhow::Result<()> {
    let curves = compute(res, out)?;
    write_files(layout, &curves, out)?;
    draw_lines(
        layout,
        out,
        "fig2-control-parameters",
        panels(res, &curves),
        (1800, 520),
    )?;
    summarise(res, &curves, out);
    Ok(())
}

fn write_files(layout: &Layout, c: &Curves, out: &mut ReproduceOutput) -> anyhow::Result<()> {
    let base = header(&["SSW12 Fig. 2: reference pair (R = 10, alpha = 0.8) at phi = 0.24"]);
    let mut h = base.clone();
    h.push("Fig. 2a: L = 200, D_AB varied; f under the axis rule (SSW12's construction), f_normal under the default normal rule (T_0/r)".into());
    let csv_a = layout.data.join("fig2a-force-vs-distance.csv");
    let rows_a: Vec<Vec<f64>> = c
        .by_distance
        .iter()
        .map(|r| vec![r.d, r.f, r.f_normal])
        .collect();
    write_table(Some(&csv_a), &h, &["d", "f", "f_normal"], &rows_a)?;
    let md_csv = layout.data.join("fig2a-md.csv");
    write_md_pairs(
        &md_csv,
        "SSW12 Fig. 2a, our MD: pairs at phi = 0.24 (L = 200, R = 10, alpha = 0.8) along x, finished points of the validate folders named in `source`",
        &c.md,
    )?;
    out.files.push(md_csv);
    let mut h = base.clone();
    h.push("Fig. 2b: L = 200, D_AB = 30, T_0 varied (units of the reference T_0); f_linear = F(T_0 = 1) T_0".into());
    let csv_b = layout.data.join("fig2b-force-vs-temperature.csv");
    let rows_b: Vec<Vec<f64>> = c
        .by_temperature
        .iter()
        .map(|r| vec![r.t, r.f, r.f_linear])
        .collect();
    write_table(Some(&csv_b), &h, &["t", "f", "f_linear"], &rows_b)?;
    let mut h = base;
    h.push(format!(
        "Fig. 2c: D_AB = 30, L varied; fit h(L) = a ln L + b with a = {}, b = {}, rms residual {}",
        c.fit.slope, c.fit.intercept, c.fit.rms_residual
    ));
    let csv_c = layout.data.join("fig2c-force-vs-box-side.csv");
    let rows_c: Vec<Vec<f64>> = c
        .by_box_side
        .iter()
        .map(|r| vec![r.l, r.f, r.h, r.residual])
        .collect();
    write_table(Some(&csv_c), &h, &["l", "f", "h", "residual"], &rows_c)?;
    out.files.extend([csv_a, csv_b, csv_c]);
    Ok(())
}

fn panels(res: &Resolution, c: &Curves) -> Vec<Panel> {
    let (l_min, l_max) = (res.box_sides[0], res.box_sides[res.box_sides.len() - 1]);
    let fit_line: Vec<(f64, f64)> = linear_points(l_min, l_max, 50)
        .into_iter()
        .map(|l| (l, c.fit.value(l)))
        .collect();
    let axis: Vec<(f64, f64)> = c.by_distance.iter().map(|r| (r.d, r.f)).collect();
    let normal: Vec<(f64, f64)> = c.by_distance.iter().map(|r| (r.d, r.f_normal)).collect();
    let by_temperature: Vec<(f64, f64)> = c.by_temperature.iter().map(|r| (r.t, r.f)).collect();
    vec![
        Panel::new(
            "(a) F_AB against D_AB (L = 200 r)",
            "centre distance D_AB / r",
            "F_AB / (0.01 T_0/r)",
        )
        .with_series(zero_line(25.0, 100.0))
        .with_series(Series::new(
            "Eq. (2), axis rule (SSW12)",
            scaled(&axis, CENTI),
            0,
        ))
        .with_series(Series::new("normal rule (default)", scaled(&normal, CENTI), 1).dashed())
        .with_series(md_series(
            "MD, F T_0/T_s +- 1 sigma",
            c.md.iter().map(|p| (p.distance, p.per_temperature())),
            MEASURED[0],
        )),
        Panel::new(
            "(b) F_AB against T_0 (D_AB = 30 r)",
            "temperature T_0 / T_0,ref",
            "F_AB / (0.01 T_0,ref/r)",
        )
        .with_legend(LegendPosition::UpperLeft)
        .with_series(Series::new("Eq. (2)", scaled(&by_temperature, CENTI), 0))
        .with_series(
            Series::new(
                "linear F(1) T_0",
                c.by_temperature
                    .iter()
                    .map(|r| (r.t, CENTI * r.f_linear))
                    .collect(),
                1,
            )
            .dashed(),
        ),
        Panel::new(
            "(c) F_AB against L (D_AB = 30 r)",
            "box side L / r",
            "F_AB / (0.01 T_0/r)",
        )
        .with_legend(LegendPosition::LowerRight)
        .with_series(Series::new("Eq. (2)", scaled(&c.fit.points, CENTI), 0))
        .with_series(
            Series::new(
                format!("h(L) = {:.4} ln L {:+.4}", c.fit.slope, c.fit.intercept),
                scaled(&fit_line, CENTI),
                1,
            )
            .dashed(),
        ),
        Panel::new(
            "(c, inset) deviation from h(L)",
            "box side L / r",
            "F_AB - h(L) / (1e-4 T_0/r)",
        )
        .with_series(zero_line(l_min, l_max))
        .with_series(
            Series::new(
                "F - h",
                c.by_box_side
                    .iter()
                    .map(|r| (r.l, 1e4 * r.residual))
                    .collect(),
                2,
            )
            .with_point_markers(),
        ),
    ]
}

fn summarise(res: &Resolution, c: &Curves, out: &mut ReproduceOutput) {
    let monotonic = c
        .by_distance
        .windows(2)
        .all(|w| w[1].f.abs() <= w[0].f.abs() + 1e-12);
    let first = c
        .by_distance
        .first()
        .map_or((f64::NAN, f64::NAN), |r| (r.d, r.f));
    let axis: Vec<(f64, f64)> = c.by_distance.iter().map(|r| (r.d, r.f)).collect();
    out.summary.push(row(
        "Fig. 2a: |F| falls with D_AB and vanishes at L/2 (phi = 0.24)",
        "yes",
        format!(
            "{}; F({}) = {:+.4}, |F(100)| = {:.0e}",
            if monotonic {
                "|F| falls monotonically"
            } else {
                "|F| NOT monotonic"
            },
            first.0,
            first.1,
            value_at(&axis, 100.0).unwrap_or(f64::NAN).abs()
        ),
    ));
    let f1 = c.f1;
    let worst = c
        .by_temperature
        .iter()
        .map(|r| (r.f / (f1 * r.t) - 1.0).abs())
        .fold(0.0, f64::max);
    out.summary.push(row(
        "Fig. 2b: F proportional to T (phi = 0.24)",
        "linear",
        format!("F/T_0 constant to {worst:.1e} relative (F(T_0 = 1) = {f1:+.4})"),
    ));
    out.summary.push(row(
        "Fig. 2c: F = a ln L + b (phi = 0.24)",
        "good fit, a and b not given; the inset shows no systematic dependence",
        box_side_statement(res, c),
    ));
}

fn box_side_statement(res: &Resolution, c: &Curves) -> String {
    let (l_min, l_max) = (res.box_sides[0], res.box_sides[res.box_sides.len() - 1]);
    let residuals: Vec<f64> = c.by_box_side.iter().map(|r| r.residual).collect();
    let changes = residuals
        .windows(2)
        .filter(|w| (w[0] > 0.0) != (w[1] > 0.0))
        .count();
    let (lo, hi) = residuals
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| {
            (a.min(r), b.max(r))
        });
    format!(
        "a = {:.4}, b = {:+.4} T_0/r, rms residual {:.1e} over L = {l_min}..{l_max}; the residual runs from \
         {lo:+.1e} to {hi:+.1e} and changes sign {changes} times over {} box sides: {}",
        c.fit.slope,
        c.fit.intercept,
        c.fit.rms_residual,
        residuals.len(),
        if changes <= 2 && residuals.len() >= 5 {
            "a smooth, systematic deviation from a ln L + b (not scatter), small against F"
        } else {
            "no systematic trend"
        }
    )
}
