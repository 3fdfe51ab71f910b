//! Fig. 3 at phi = 0.24: (a) the force vectors on A in the triple on the y axis against their vector sum; (b) the
//! triple on the x axis against D_AC, below F_AB; (c) the nonadditivity e against D_AC; with our recorded MD.

use super::{
    draw_lines, header, md_series, note_missing, row, Layout, ReproduceOutput, Resolution, CENTI,
    MD_PAIR_RUNS, MD_TRIPLE_RUN,
};
use crate::io::csv_out::write_table;
use crate::plot::colour::MEASURED;
use crate::plot::lines::{LegendPosition, Panel, Series};
use crate::study::model::write_csv;
use crate::theory::maps::curves::{linear_points, paper_options, triple_comparison};
use crate::validation::geometry::ForcePoint;
use crate::validation::recorded::{best_pairs, recorded_triple, RecordedPair};
use std::path::Path;

/// One row of fig3ab-triples.csv: a force on A (T_0/r).
#[derive(Debug, Clone, PartialEq)]
pub struct TripleTerm {
    /// What the force is (`triple-y pair A-B`, `triple-x full F_A,BC`, ...).
    pub term: &'static str,
    /// The force on A (T_0/r).
    pub force: [f64; 2],
}

/// One row of fig3c-sweep-c.csv: C at `d_ac` to the left of A.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepRow {
    /// D_AC = x_A - x_C (r).
    pub d_ac: f64,
    /// The force on A in the triple (T_0/r).
    pub full: [f64; 2],
    /// F_AB + F_AC (T_0/r).
    pub pair_sum: [f64; 2],
    /// F_AB (T_0/r).
    pub pair_ab: [f64; 2],
    /// e = |F_AB + F_AC - F_A,BC| / |F_AB|.
    pub deviation: f64,
}

/// One row of fig3ab-md.csv: a measured force on A (F T_0/T_s, T_0/r) with one standard error per component.
#[derive(Debug, Clone, PartialEq)]
pub struct MdVector {
    /// What was measured.
    pub term: String,
    /// The force (T_0/r).
    pub force: [f64; 2],
    /// Its standard error per component (T_0/r).
    pub error: [f64; 2],
    /// The run folder.
    pub source: String,
}

/// Fig. 3: three CSV files, the figure and three summary statements.
pub(crate) fn figure_3(
    layout: &Layout,
    res: &Resolution,
    out: &mut ReproduceOutput,
) -> anyhow::Result<()> {
    let mut ac = linear_points(30.0, 140.0, res.ac_distances);
    if !ac.iter().any(|d| (d - 70.0).abs() < 1e-9) {
        ac.push(70.0);
        ac.sort_by(f64::total_cmp);
    }
    let t = triple_comparison(0.24, 0.8, &paper_options(), &ac)?;
    let (y, x) = (&t.triple_y, &t.triple_x);
    let terms = vec![
        term("triple-y pair A-B", y.pairs[0].force),
        term("triple-y pair A-D", y.pairs[1].force),
        term("triple-y sum F_AB + F_AD", y.pair_sum),
        term("triple-y full F_A,BD", y.full),
        term("triple-x pair A-B", x.pairs[0].force),
        term("triple-x pair A-C", x.pairs[1].force),
        term("triple-x sum F_AB + F_AC", x.pair_sum),
        term("triple-x full F_A,BC", x.full),
    ];
    write_terms(layout, out, &terms, y.deviation, x.deviation)?;
    let sweep: Vec<SweepRow> = t
        .sweep
        .iter()
        .map(|(d, r)| SweepRow {
            d_ac: *d,
            full: r.full,
            pair_sum: r.pair_sum,
            pair_ab: r.pairs[0].force,
            deviation: r.deviation,
        })
        .collect();
    write_sweep(layout, out, &sweep)?;
    let md = RecordedMd::read(out)?;
    let mut md_rows = Vec::new();
    let panel_a = panel_a(y, &md, &mut md_rows);
    let panel_b = panel_b(&sweep, &md, &mut md_rows);
    let md_csv = layout.data.join("fig3ab-md.csv");
    let cells: Vec<Vec<String>> = md_rows
        .iter()
        .map(|v| {
            vec![
                v.term.clone(),
                v.force[0].to_string(),
                v.force[1].to_string(),
                v.error[0].to_string(),
                v.error[1].to_string(),
                v.source.clone(),
            ]
        })
        .collect();
    write_csv(
        Some(&md_csv),
        &header(&[
            "SSW12 Fig. 3a-b, our MD at phi = 0.24: the force on A (F T_0/T_s, T_0/r) with one standard error per component",
        ]),
        &["term", "f_x", "f_y", "f_x_error", "f_y_error", "source"],
        &cells,
    )?;
    out.files.push(md_csv);
    let panel_c = Panel::new(
        "(c) nonadditivity e against D_AC",
        "D_AC / r",
        "e = |F_AB + F_AC - F_A,BC| / |F_AB|",
    )
    .with_legend(LegendPosition::UpperLeft)
    .with_series(Series::new(
        "e",
        sweep.iter().map(|r| (r.d_ac, r.deviation)).collect(),
        3,
    ));
    draw_lines(
        layout,
        out,
        "fig3-triples",
        vec![panel_a, panel_b, panel_c],
        (1650, 520),
    )?;
    summarise(y, x, &sweep, out);
    Ok(())
}

fn term(term: &'static str, force: [f64; 2]) -> TripleTerm {
    TripleTerm { term, force }
}

fn write_terms(
    layout: &Layout,
    out: &mut ReproduceOutput,
    terms: &[TripleTerm],
    e_y: f64,
    e_x: f64,
) -> anyhow::Result<()> {
    let rows: Vec<Vec<String>> = terms
        .iter()
        .map(|t| {
            let f = t.force;
            vec![
                t.term.to_string(),
                f[0].to_string(),
                f[1].to_string(),
                f[0].hypot(f[1]).to_string(),
            ]
        })
        .collect();
    let mut h = header(&[
        "SSW12 Fig. 3a-b: forces on A at phi = 0.24, alpha = 0.8, L = 200, R = 10 (data/configs/triple-y.toml, triple-x.toml)",
        "f_x, f_y: Cartesian force ON A (T_0/r); pairs computed alone in the same box",
    ]);
    h.push(format!("triple-y e = {e_y}; triple-x e = {e_x}"));
    let csv = layout.data.join("fig3ab-triples.csv");
    write_csv(Some(&csv), &h, &["term", "f_x", "f_y", "f_abs"], &rows)?;
    out.files.push(csv);
    Ok(())
}

fn write_sweep(
    layout: &Layout,
    out: &mut ReproduceOutput,
    sweep: &[SweepRow],
) -> anyhow::Result<()> {
    let rows: Vec<Vec<f64>> = sweep
        .iter()
        .map(|r| {
            vec![
                r.d_ac,
                r.full[0],
                r.full[1],
                r.pair_sum[0],
                r.pair_sum[1],
                r.pair_ab[0],
                r.deviation,
            ]
        })
        .collect();
    let csv = layout.data.join("fig3c-sweep-c.csv");
    write_table(
        Some(&csv),
        &header(&[
            "SSW12 Fig. 3c: C moved along x to the left of A, x_C = x_A - d_ac; force ON A (T_0/r)",
            "e = |F_AB + F_AC - F_A,BC| / |F_AB|",
        ]),
        &[
            "d_ac",
            "full_x",
            "full_y",
            "pair_sum_x",
            "pair_sum_y",
            "pair_ab_x",
            "e",
        ],
        &rows,
    )?;
    out.files.push(csv);
    Ok(())
}

/// Our recorded MD of Fig. 3: the long triple runs and the pair runs at phi = 0.24.
struct RecordedMd {
    triple_y: Vec<ForcePoint>,
    triple_x: Vec<ForcePoint>,
    pairs: Vec<RecordedPair>,
}

impl RecordedMd {
    /// Read the runs; a missing one is noted in `out`.
    fn read(out: &mut ReproduceOutput) -> anyhow::Result<Self> {
        let triple_y = recorded_triple(Path::new(MD_TRIPLE_RUN), "triple-y-0.24")?;
        let triple_x = recorded_triple(Path::new(MD_TRIPLE_RUN), "triple-x-0.24")?;
        if triple_y.is_empty() || triple_x.is_empty() {
            note_missing(out, "Fig. 3a-b", &[MD_TRIPLE_RUN.to_string()]);
        }
        let (pairs, missing) = best_pairs(&MD_PAIR_RUNS, |p| {
            (p.phi - 0.24).abs() < 1e-9 && (p.alpha - 0.8).abs() < 1e-12 && p.box_side == 200.0
        })?;
        note_missing(out, "Fig. 3a-b", &missing);
        Ok(RecordedMd {
            triple_y,
            triple_x,
            pairs,
        })
    }

    /// The MD pair force F T_0/T_s and its error at centre distance `d`.
    fn pair_at(&self, d: f64) -> Option<(f64, f64)> {
        self.pairs
            .iter()
            .find(|p| (p.distance - d).abs() < 1e-6)
            .map(RecordedPair::per_temperature)
    }
}

/// The measured force on A (F T_0/T_s) and its error, with the point it comes from.
fn on_a(points: &[ForcePoint]) -> Option<([f64; 2], [f64; 2], &ForcePoint)> {
    points.iter().find(|p| p.name() == "A").map(|p| {
        let t = p.temperature_ratio;
        (
            [p.force[0] / t, p.force[1] / t],
            [p.error[0] / t, p.error[1] / t],
            p,
        )
    })
}

/// A force vector on A from the origin, in units of 0.01 T_0/r.
fn arrow(label: &str, f: [f64; 2], color: usize) -> Series {
    Series::new(
        label.to_string(),
        vec![(0.0, 0.0), (CENTI * f[0], CENTI * f[1])],
        color,
    )
    .arrow()
}

/// A measured vector: its arrow and its tip with 1-sigma bars.
fn with_md_vector(panel: Panel, v: &MdVector, color: usize) -> Panel {
    panel
        .with_series(arrow("", v.force, color))
        .with_series(Series::measured_xy(
            v.term.clone(),
            vec![(CENTI * v.force[0], CENTI * v.force[1])],
            vec![[CENTI * v.error[0], CENTI * v.error[1]]],
            color,
        ))
}

/// Panel (a): the vectors on A in the triple on the y axis; the MD vectors are appended to `md_rows`.
fn panel_a(
    y: &crate::theory::casimir::Nonadditivity,
    md: &RecordedMd,
    md_rows: &mut Vec<MdVector>,
) -> Panel {
    let mut panel = Panel::new(
        "(a) triple-y: force vectors on A",
        "f_x on A / (0.01 T_0/r)",
        "f_y on A / (0.01 T_0/r)",
    )
    .with_legend(LegendPosition::UpperRight)
    .with_series(arrow("F_AB (B alone)", y.pairs[0].force, 0))
    .with_series(arrow("F_AD (D alone)", y.pairs[1].force, 1))
    .with_series(arrow("F_A,BD (triple)", y.full, 6))
    .with_series(arrow("F_AB + F_AD", y.pair_sum, 2).dashed());
    // Our MD: the force on A in the long triple run and the vector sum of the long pair runs, as vectors with
    // 1-sigma bars at the tips (F T_0/T_s).
    if let Some((f, e, p)) = on_a(&md.triple_y) {
        let v = MdVector {
            term: "MD F_A,BD +- 1 sigma".into(),
            force: f,
            error: e,
            source: p.source.clone(),
        };
        panel = with_md_vector(panel, &v, MEASURED[0]);
        md_rows.push(v);
    }
    if let Some((f, e)) = md.pair_at(30.0) {
        // B at +x and D at +y of A, both at 30: the pair sum on A is (-F_AB, -F_AD).
        let v = MdVector {
            term: "MD F_AB + F_AD".into(),
            force: [-f, -f],
            error: [e, e],
            source: MD_PAIR_RUNS[0].into(),
        };
        panel = with_md_vector(panel, &v, MEASURED[1]);
        md_rows.push(v);
    }
    // Round axis limits (half units) with a margin, so that the zero tick is exact and the legend has room.
    let extent = panel
        .series
        .iter()
        .flat_map(|s| s.segments.iter().flatten())
        .flat_map(|p| [p.0, p.1])
        .fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let limits = (
        (2.0 * extent.0).floor() / 2.0 - 0.5,
        (2.0 * extent.1).ceil() / 2.0 + 2.5,
    );
    panel.x_range = Some(limits);
    panel.y_range = Some(limits);
    panel
}

/// Panel (b): repulsion along AB (-f_x on A) against D_AC; the MD vector is appended to `md_rows`.
fn panel_b(sweep: &[SweepRow], md: &RecordedMd, md_rows: &mut Vec<MdVector>) -> Panel {
    let neg = |f: fn(&SweepRow) -> f64| -> Vec<(f64, f64)> {
        sweep.iter().map(|r| (r.d_ac, -CENTI * f(r))).collect()
    };
    let mut panel = Panel::new(
        "(b) triple-x: force on A along -x against D_AC",
        "D_AC = x_A - x_C / r",
        "-f_x on A / (0.01 T_0/r)",
    )
    .with_legend(LegendPosition::LowerRight)
    .with_series(Series::new("F_A,BC (triple)", neg(|r| r.full[0]), 6))
    .with_series(Series::new("F_AB (B alone)", neg(|r| r.pair_ab[0]), 0).dashed())
    .with_series(Series::new("F_AB + F_AC", neg(|r| r.pair_sum[0]), 2).dashed());
    let Some((f, e, p)) = on_a(&md.triple_x) else {
        return panel;
    };
    // C on the far side of A: its distance from A.
    let a = &p.configuration.intruders()[p.index];
    let Some(c) = p.configuration.intruders().iter().find(|i| i.name == "C") else {
        return panel;
    };
    let d = (c.center[0] - a.center[0]).hypot(c.center[1] - a.center[1]);
    md_rows.push(MdVector {
        term: format!("MD F_A,BC at D_AC = {d}"),
        force: f,
        error: e,
        source: p.source.clone(),
    });
    panel = panel.with_series(md_series(
        "MD F_A,BC +- 1 sigma",
        std::iter::once((d, (-f[0], e[0]))),
        MEASURED[0],
    ));
    if let (Some(ab), Some(ac)) = (md.pair_at(30.0), md.pair_at(d)) {
        panel = panel.with_series(md_series(
            "MD F_AB - F_AC",
            std::iter::once((d, (ab.0 - ac.0, ab.1.hypot(ac.1)))),
            MEASURED[1],
        ));
    }
    panel
}

fn summarise(
    y: &crate::theory::casimir::Nonadditivity,
    x: &crate::theory::casimir::Nonadditivity,
    sweep: &[SweepRow],
    out: &mut ReproduceOutput,
) {
    let f_ab = x.pairs[0].force;
    let mismatch = (y.full[0] - y.pair_sum[0]).hypot(y.full[1] - y.pair_sum[1])
        / y.pair_sum[0].hypot(y.pair_sum[1]);
    out.summary.push(row(
        "Fig. 3a: triple-y F_A,BD ~ vector sum F_AB + F_AD (phi = 0.24)",
        "close to the vector sum",
        format!(
            "F_A,BD = ({:+.3}, {:+.3}), sum = ({:+.3}, {:+.3}) [0.01 T_0/r]; |difference|/|sum| = {:.3}",
            CENTI * y.full[0],
            CENTI * y.full[1],
            CENTI * y.pair_sum[0],
            CENTI * y.pair_sum[1],
            mismatch
        ),
    ));
    out.summary.push(row(
        "Fig. 3b: triple-x F_A,BC below F_AB (D_AC = 70, phi = 0.24)",
        "below: not additive",
        format!(
            "|F_A,BC| = {:.3} {} |F_AB| = {:.3} [0.01 T_0/r]; e = {:.3}",
            CENTI * x.full[0].hypot(x.full[1]),
            if x.full[0].abs() < f_ab[0].abs() {
                "<"
            } else {
                ">="
            },
            CENTI * f_ab[0].hypot(f_ab[1]),
            x.deviation
        ),
    ));
    let (e_min, e_max) = sweep
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(r.deviation), b.max(r.deviation))
        });
    out.summary.push(row(
        "Fig. 3c: e against D_AC",
        "shown (mode coupling), no numbers in the text",
        format!("e from {e_min:.3} to {e_max:.3} over D_AC = 30..140"),
    ));
}
