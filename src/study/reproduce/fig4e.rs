//! Fig. 4e: the force on the end intruder of a chain of n against the sum of its pair forces, for L = 400 and
//! L = 500 (the inset box of SSW12).

use super::{draw_lines, header, row, Layout, ReproduceOutput, Resolution, CENTI};
use crate::io::csv_out::write_table;
use crate::plot::lines::{LegendPosition, Panel, Series};
use crate::theory::casimir::ChainPoint;
use crate::theory::maps::curves::{chain_curve, paper_options};

/// One row of fig4e-chain.csv: the force on the end intruder A of a chain of `count` intruders.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainRow {
    /// Box side L (r).
    pub box_side: f64,
    /// Number of intruders n.
    pub count: usize,
    /// Force ON A (T_0/r).
    pub force: [f64; 2],
    /// Sum of A's pair forces (T_0/r).
    pub pair_sum: [f64; 2],
}

impl ChainRow {
    /// The CSV values: l, n, force_x, force_y, pair_sum_x, pair_sum_y.
    pub fn values(&self) -> Vec<f64> {
        vec![
            self.box_side,
            self.count as f64,
            self.force[0],
            self.force[1],
            self.pair_sum[0],
            self.pair_sum[1],
        ]
    }
}

/// Fig. 4e: the CSV, the figure and one summary statement.
pub(crate) fn figure_4e(
    layout: &Layout,
    res: &Resolution,
    out: &mut ReproduceOutput,
) -> anyhow::Result<()> {
    let options = paper_options();
    let mut panels = Vec::new();
    let mut rows: Vec<ChainRow> = Vec::new();
    let mut note = String::new();
    for box_side in [400.0, 500.0] {
        let chain: Vec<ChainPoint> = chain_curve(0.24, 0.8, &options, box_side, res.max_chain)?;
        let full: Vec<(f64, f64)> = chain
            .iter()
            .map(|p| (p.count as f64, -CENTI * p.force[0]))
            .collect();
        let sum: Vec<(f64, f64)> = chain
            .iter()
            .map(|p| (p.count as f64, -CENTI * p.pair_sum[0]))
            .collect();
        rows.extend(chain.iter().map(|p| ChainRow {
            box_side,
            count: p.count,
            force: p.force,
            pair_sum: p.pair_sum,
        }));
        if let (Some(first), Some(last)) = (chain.first(), chain.last()) {
            note.push_str(&format!(
                "L = {box_side}: F_A = {:.3} (n = {}) .. {:.3} (n = {}), pairwise sum {:.3} .. {:.3}, |F - sum| {:.3} .. {:.3}; ",
                -CENTI * first.force[0],
                first.count,
                -CENTI * last.force[0],
                last.count,
                -CENTI * first.pair_sum[0],
                -CENTI * last.pair_sum[0],
                CENTI * (first.force[0] - first.pair_sum[0]).abs(),
                CENTI * (last.force[0] - last.pair_sum[0]).abs(),
            ));
        }
        panels.push(
            Panel::new(
                format!(
                    "(e{}) force on the end of a chain of n, L = {box_side} r",
                    if panels.is_empty() { "" } else { ", inset" }
                ),
                "number of intruders n",
                "-f_x on end intruder A / (0.01 T_0/r)",
            )
            .with_legend(LegendPosition::UpperLeft)
            .with_series(Series::new("Eq. (2), full chain", full, 0).with_point_markers())
            .with_series(
                Series::new("pairwise sum", sum, 1)
                    .dashed()
                    .with_point_markers(),
            ),
        );
    }
    let csv = layout.data.join("fig4e-chain.csv");
    write_table(
        Some(&csv),
        &header(&[
            "SSW12 Fig. 4e: chains of n intruders (R = 10, spacing 30) on y = L/2 at phi = 0.24, alpha = 0.8",
            "force ON the end intruder A (leftmost) and the sum of its pair forces (T_0/r)",
        ]),
        &["l", "n", "force_x", "force_y", "pair_sum_x", "pair_sum_y"],
        &rows.iter().map(ChainRow::values).collect::<Vec<_>>(),
    )?;
    out.files.push(csv);
    draw_lines(layout, out, "fig4e-chain", panels.to_vec(), (1300, 520))?;
    out.summary.push(row(
        "Fig. 4e: chain force against n, deviation from the pairwise sum grows with n",
        "deviation grows with n",
        format!("{} [0.01 T_0/r]", note.trim_end_matches("; ")),
    ));
    Ok(())
}
