//! The report's figures: the pair force against phi with the theory variants, and the structure factors.

use super::{variants, StructureComparison, ValidationReport, STRUCTURE_NAMES};
use crate::error::Result;
use crate::plot::lines::{render, LegendPosition, Panel, Scale, Series};
use crate::theory::casimir::pair_force_at;
use crate::validation::plan::ValidationPlan;
use std::path::Path;

pub(super) fn force_figure(
    plan: &ValidationPlan,
    report: &ValidationReport,
    path: &Path,
) -> Result<()> {
    let configuration = plan.pair()?;
    let phis: Vec<f64> = (0..=58).map(|i| 0.10 + 0.01 * i as f64).collect();
    let curves: Vec<(String, Vec<(f64, f64)>)> = variants(plan.model_options())
        .into_iter()
        .map(|v| {
            let curve = phis
                .iter()
                .filter_map(|&phi| {
                    pair_force_at(&configuration, phi, plan.alpha, &v.options)
                        .ok()
                        .map(|f| (phi, f))
                })
                .collect();
            (format!("theory: {}", v.label), curve)
        })
        .collect();
    // MD in units of T_s/r (the theory curves are at T = 1), with 2-sigma bars.
    let points: Vec<(f64, f64)> = report
        .pairs
        .iter()
        .map(|p| (p.phi, p.md.mean / p.temperature_ratio))
        .collect();
    let errors: Vec<f64> = report
        .pairs
        .iter()
        .map(|p| 2.0 * p.md.standard_error / p.temperature_ratio)
        .collect();
    let theory_limit = curves
        .iter()
        .flat_map(|(_, c)| c.iter().map(|p| p.1.abs()))
        .fold(0.0, f64::max)
        .max(1e-6);
    let panel = |title: String, zoom: bool| {
        let mut panel = Panel::new(
            title,
            "packing fraction phi",
            "F_AB (T_s/r)   (> 0 repulsion)",
        )
        .with_legend(LegendPosition::LowerLeft);
        for (i, (name, curve)) in curves.iter().enumerate() {
            let series = Series::new(name.clone(), curve.clone(), i);
            panel = panel.with_series(if i == 0 { series } else { series.dashed() });
        }
        panel = panel
            .with_series(Series::new("", vec![(0.10, 0.0), (0.68, 0.0)], 6).dashed())
            .with_series(Series::measured(
                "MD mean +- 2 sigma",
                points.clone(),
                errors.clone(),
                crate::plot::colour::MEASURED[0],
            ));
        if zoom {
            panel = panel.with_y_range(-1.6 * theory_limit, 1.6 * theory_limit);
        }
        panel
    };
    let geometry = format!(
        "L = {}, R = {}, D_AB = {}, alpha = {}",
        plan.box_side, plan.radius, plan.distance, plan.alpha
    );
    render(
        path,
        &[
            panel(format!("pair force: {geometry}"), false),
            panel("zoom on the theory range".into(), true),
        ],
        (1600, 680),
    )
}

pub(super) fn structure_figure(report: &ValidationReport, path: &Path) -> Result<()> {
    let panels = structure_panels(&report.structure);
    if panels.is_empty() {
        return Ok(());
    }
    let width = 80 + 720 * panels.len() as u32;
    render(path, &panels, (width, 640))
}

/// The panels of `structure.png`: per structure point, each normalised factor as a theory line and MD markers
/// (with error bars where the run measured them).
pub fn structure_panels(structure: &[StructureComparison]) -> Vec<Panel> {
    let mut panels = Vec::new();
    for s in structure {
        let mut panel = Panel::new(
            if s.md_error.iter().flatten().any(Option::is_some) {
                format!("phi = {}: MD (+- 1 sigma) against theory (lines)", s.phi)
            } else {
                format!(
                    "phi = {}: MD (dots; recorded without errors) against theory (lines)",
                    s.phi
                )
            },
            "k r",
            "normalised structure factor",
        )
        .with_scales(Scale::Log, Scale::Log)
        .with_legend(LegendPosition::UpperRight);
        for (q, name) in STRUCTURE_NAMES.iter().enumerate() {
            let sign = if q == 1 { -1.0 } else { 1.0 };
            let label = if q == 1 {
                "-S_nT/T".to_string()
            } else {
                (*name).to_string()
            };
            let dense: Vec<(f64, f64)> =
                s.k.iter()
                    .zip(&s.theory)
                    .map(|(&k, t)| (k, sign * t[q]))
                    .collect();
            let md: Vec<(f64, f64)> =
                s.k.iter()
                    .zip(&s.md)
                    .map(|(&k, m)| (k, sign * m[q]))
                    .collect();
            let errors: Vec<Option<f64>> = (0..md.len())
                .map(|i| s.md_error.get(i).and_then(|e| e[q]))
                .collect();
            let md_series = if errors.iter().all(Option::is_some) && !errors.is_empty() {
                Series::measured(
                    format!("{label} MD"),
                    md.clone(),
                    errors.iter().map(|e| e.unwrap_or(0.0)).collect(),
                    q,
                )
            } else {
                Series::new(format!("{label} MD"), md, q).markers()
            };
            panel = panel
                .with_series(Series::new(format!("{label} theory"), dense, q))
                .with_series(md_series);
        }
        panels.push(panel);
    }
    panels
}
