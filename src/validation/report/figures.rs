//! The report's figures: the pair force against phi with the theory variants, the structure factors, and S_nT
//! at the crossover to its large-k limit.

use super::{
    variants, StructureComparison, ValidationReport, CROSSOVER_K, HYDRODYNAMIC_K, STRUCTURE_NAMES,
};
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

/// The theory variants drawn in `crossover.png`: the default, and the driven transport with kick-T noise without
/// and with the density-gradient heat flux (docs/theory.md section 9.13).
pub const CROSSOVER_VARIANTS: [&str; 3] = [
    "default",
    "kick-T noise + driven transport",
    "kick-T noise + driven transport + mu",
];

pub(super) fn crossover_figure(report: &ValidationReport, path: &Path) -> Result<bool> {
    let panels = crossover_panels(&report.structure);
    if panels.is_empty() {
        return Ok(false);
    }
    let width = 80 + 720 * panels.len() as u32;
    render(path, &panels, (width, 640))?;
    Ok(true)
}

/// Lower end of `crossover.png`'s k range (1/r): half the hydrodynamic limit, so that the axis resolves the
/// large-k plateau rather than the small-k rise.
pub const CROSSOVER_START: f64 = 0.5 * HYDRODYNAMIC_K;

/// The panels of `crossover.png`: per structure point with measured errors, the MD's `S_nT/T` for
/// `0.15 <= k r < 1` with
/// its error bars against the variants of [`CROSSOVER_VARIANTS`], on linear axes (the MD crosses zero), with the
/// edge of the hydrodynamic range `k r = 0.3` marked.
pub fn crossover_panels(structure: &[StructureComparison]) -> Vec<Panel> {
    let mut panels = Vec::new();
    for s in structure {
        let bins: Vec<usize> = (0..s.k.len())
            .filter(|&i| {
                (CROSSOVER_START..CROSSOVER_K).contains(&s.k[i])
                    && s.md_error.get(i).is_some_and(|e| e[1].is_some())
            })
            .collect();
        if bins.is_empty() {
            continue;
        }
        let md: Vec<(f64, f64)> = bins.iter().map(|&i| (s.k[i], s.md[i][1])).collect();
        let errors: Vec<f64> = bins
            .iter()
            .map(|&i| s.md_error[i][1].unwrap_or(0.0))
            .collect();
        let lowest = md.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let mut panel = Panel::new(
            format!(
                "phi = {}: S_nT/T, MD (+- 1 sigma) against theory variants",
                s.phi
            ),
            "k r",
            "S_nT/T",
        )
        .with_scales(Scale::Linear, Scale::Linear)
        .with_legend(LegendPosition::LowerRight);
        for (c, name) in CROSSOVER_VARIANTS.iter().enumerate() {
            if let Some(v) = s.variants.iter().find(|v| v.name == *name) {
                let curve = bins.iter().map(|&i| (s.k[i], v.s_nt[i])).collect();
                let series = Series::new(format!("theory: {name}"), curve, c);
                panel = panel.with_series(if c == 0 { series.dashed() } else { series });
            }
        }
        let edge = vec![(HYDRODYNAMIC_K, lowest.min(0.0)), (HYDRODYNAMIC_K, 0.0)];
        panel = panel
            .with_series(Series::new("k r = 0.3", edge, 8).dashed())
            .with_series(Series::measured(
                "MD",
                md,
                errors,
                crate::plot::colour::MEASURED[0],
            ));
        panels.push(panel);
    }
    panels
}
