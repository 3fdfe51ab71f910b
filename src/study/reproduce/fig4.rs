//! Fig. 4a-d: the phase slices of the sign of the pair force (through the phase study): the phi-d slice at
//! alpha = 0.8 with the interface surface, the phi-alpha slice at D_AB = 30, the d-alpha slice at phi = 0.54, and
//! the surface drawn as phi_c against D_AB for several alpha.

use super::{draw_lines, row, Layout, ReproduceOutput, Resolution};
use crate::plot::lines::{LegendPosition, Panel, Series};
use crate::study::model::ModelSwitches;
use crate::study::parse::{Fixed, GridSize};
use crate::study::phase::{self, PhaseOutput, PhaseSettings};
use crate::theory::maps::phase::{InterfacePoint, Parameter, Plane};
use crate::theory::GeometryRule;

/// The settings of one slice of Fig. 4, its files named `name`.
fn phase_args(
    plane: Plane,
    fixed: (Parameter, f64),
    others: Vec<f64>,
    grid: (usize, usize),
    name: &str,
    layout: &Layout,
) -> PhaseSettings {
    PhaseSettings {
        plane,
        fixed: Some(Fixed {
            parameter: fixed.0,
            value: fixed.1,
        }),
        grid: Some(GridSize {
            nx: grid.0,
            ny: grid.1,
        }),
        others: Some(others),
        out: Some(layout.data.join(name)),
        plot: layout.figure_files(name),
        model: ModelSwitches {
            geometry: Some(GeometryRule::Axis),
            ..Default::default()
        },
        ..Default::default()
    }
}

fn first_branch_at(points: &[InterfacePoint], y: f64) -> String {
    points
        .iter()
        .find(|p| p.branch == 0 && (p.y - y).abs() < 1e-9)
        .map_or_else(|| "none".to_string(), |p| format!("{:.4}", p.x))
}

/// Fig. 4a-d through [`crate::study::phase::execute`]: the phi-d slice at alpha = 0.8 (dashed alpha = 0.7, 0.9) with the
/// interface surface, the phi-alpha slice at D_AB = 30 (dashed D_AB = 40, 50), the d-alpha slice at phi = 0.54
/// (dashed phi = 0.50, 0.60), and the surface drawn as phi_c against D_AB for several alpha.
pub(crate) fn figure_4_phase(
    layout: &Layout,
    res: &Resolution,
    out: &mut ReproduceOutput,
) -> anyhow::Result<()> {
    let grid = res.phase_grid;
    let mut b_args = phase_args(
        Plane::PhiD,
        (Parameter::Alpha, 0.8),
        vec![0.7, 0.9],
        grid,
        "fig4b-phi-d",
        layout,
    );
    b_args.surface = true;
    let b = phase::execute(&b_args)?;
    let c = phase::execute(&phase_args(
        Plane::PhiAlpha,
        (Parameter::D, 30.0),
        vec![40.0, 50.0],
        grid,
        "fig4c-phi-alpha",
        layout,
    ))?;
    let d = phase::execute(&phase_args(
        Plane::DAlpha,
        (Parameter::Phi, 0.54),
        vec![0.50, 0.60],
        grid,
        "fig4d-d-alpha",
        layout,
    ))?;
    for o in [&b, &c, &d] {
        out.files.extend(o.files.iter().cloned());
    }
    figure_4a(layout, out, &b.surface)?;
    summarise(&b, &c, &d, out);
    Ok(())
}

/// Fig. 4a: the interface surface as a family of curves phi_c(D_AB), one per alpha.
fn figure_4a(
    layout: &Layout,
    out: &mut ReproduceOutput,
    surface: &[(f64, Vec<InterfacePoint>)],
) -> anyhow::Result<()> {
    let mut panel = Panel::new(
        "(a) interface surface F_AB = 0: phi_c against D_AB for several alpha",
        "centre distance D_AB / r",
        "packing fraction phi_c",
    )
    .with_legend(LegendPosition::LowerRight);
    for (i, (alpha, points)) in surface.iter().enumerate() {
        let mut curve: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.branch == 0)
            .map(|p| (p.y, p.x))
            .collect();
        curve.sort_by(|a, b| a.0.total_cmp(&b.0));
        // A curve of one node (the interface only just enters the slice) is drawn as a marker.
        match curve.len() {
            0 => {}
            1 => {
                panel = panel.with_series(
                    Series::new(format!("alpha = {alpha} (one node)"), curve, i).markers(),
                )
            }
            _ => panel = panel.with_series(Series::new(format!("alpha = {alpha}"), curve, i)),
        }
    }
    if !panel.series.is_empty() {
        draw_lines(
            layout,
            out,
            "fig4a-interface-surface",
            vec![panel],
            (1000, 650),
        )?;
    } else {
        out.missing
            .push("Fig. 4a: the interface surface has no points on this grid".into());
    }
    Ok(())
}

/// The interfaces of Fig. 4b-d against docs/theory.md 7.5: three summary statements.
fn summarise(b: &PhaseOutput, c: &PhaseOutput, d: &PhaseOutput, out: &mut ReproduceOutput) {
    let i = &c.slice.interface;
    out.summary.push(row(
        "Fig. 4c: interface phi_c(alpha) at D_AB = 30 (phase slice)",
        "the transition moves with alpha",
        format!(
            "alpha = 0.6: {}, 0.7: {}, 0.8: {}, 0.9: {} (theory.md 7.5: 0.479, 0.497, 0.551, none)",
            first_branch_at(i, 0.6),
            first_branch_at(i, 0.7),
            first_branch_at(i, 0.8),
            first_branch_at(i, 0.9)
        ),
    ));
    let i = &b.slice.interface;
    out.summary.push(row(
        "Fig. 4b: interface phi_c(D_AB) at alpha = 0.8 (phase slice)",
        "the transition moves with D_AB",
        format!(
            "D_AB = 30: {}, 40: {}, 50: {}, 70: {}, 90: {} (theory.md 7.5: 0.551, 0.616, 0.631, 0.634, 0.632)",
            first_branch_at(i, 30.0),
            first_branch_at(i, 40.0),
            first_branch_at(i, 50.0),
            first_branch_at(i, 70.0),
            first_branch_at(i, 90.0)
        ),
    ));
    let attractive = |s: &crate::theory::maps::phase::PhaseSlice| {
        let all: Vec<f64> = s.forces.iter().flatten().copied().collect();
        all.iter().filter(|f| **f < 0.0).count() as f64 / all.len().max(1) as f64
    };
    out.summary.push(row(
        "Fig. 4d: d-alpha slice at phi = 0.54",
        "near the transition zone",
        format!(
            "attractive fraction of the grid {:.2}; interface points {}",
            attractive(&d.slice),
            d.slice.interface.len()
        ),
    ));
}
