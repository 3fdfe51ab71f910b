//! Which geometry rule does the simulation support? Every MD force on every intruder of every recorded run,
//! against the theory under each rule of docs/theory.md section 6.5 (at the run's measured `T_s`), as a chi^2
//! at the physical normalisation and with one fitted amplitude.
//!
//! Sources are run folders: `validate` folders (their `plan.toml` gives the configuration of each point, the
//! saved outcome its forces, finished or up to the last checkpoint) and `md` folders (`run.json` gives the
//! configuration, `intervals.csv` the per-interval forces; an interrupted run counts what it logged).
//!
//! # Statistics
//! * A component enters as `z = (F_MD - A F_theory) / sigma_MD` with `sigma_MD` the block-averaged standard
//!   error; `chi^2 = sum z^2`, over `n` components at `A = 1`, over `n - 1` with `A` fitted by weighted least
//!   squares, `A = sum(F_MD F_th / sigma^2) / sum(F_th^2 / sigma^2)` with error `1 / sqrt(sum F_th^2 / sigma^2)`.
//! * The intruders of one run are treated as independent measurements (their forces are correlated through the
//!   shared fluid, so chi^2 differences, not absolute values, carry the verdict).

use crate::error::{Error, Result};
use crate::geometry::{Configuration, Intruder};
use crate::md::statistics::SeriesStatistics;
use crate::state_point::StatePoint;
use crate::theory::casimir::PressureTable;
use crate::theory::{DrivenFluid, GeometryRule, ModelOptions};
use crate::validation::{RunFolder, ValidationPlan};
use serde::Deserialize;
use std::path::Path;

/// A chi^2 lower by more than this (amplitude fitted, MD errors scaled by the best fit's Birge factor) is a clear
/// preference for a rule.
pub const CLEAR_PREFERENCE: f64 = 4.0;

/// One MD force on one intruder.
#[derive(Debug, Clone)]
pub struct ForcePoint {
    /// The run folder it comes from.
    pub source: String,
    /// Point label within the source (validate) or `md`.
    pub label: String,
    /// The configuration simulated.
    pub configuration: Configuration,
    /// Index of the intruder in it.
    pub index: usize,
    /// Packing fraction (free area) and restitution.
    pub phi: f64,
    /// Restitution.
    pub alpha: f64,
    /// Measured `T_s / T_0`.
    pub temperature_ratio: f64,
    /// Intervals measured.
    pub intervals: usize,
    /// Mean force `(F_x, F_y)` on the intruder (T_0/r).
    pub force: [f64; 2],
    /// Standard errors (T_0/r); NaN where none could be estimated (fewer than two intervals in all).
    pub error: [f64; 2],
}

impl ForcePoint {
    /// The intruder's name.
    pub fn name(&self) -> &str {
        &self.configuration.intruders()[self.index].name
    }
}

/// The fit of one rule to every point.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleFit {
    /// The rule.
    pub rule: GeometryRule,
    /// Components compared.
    pub components: usize,
    /// chi^2 at the physical normalisation (`A = 1`).
    pub chi2_physical: f64,
    /// Fitted amplitude `A` and its standard error.
    pub amplitude: (f64, f64),
    /// chi^2 with `A` fitted.
    pub chi2_fitted: f64,
}

/// The Birge factor of a fit: its chi^2 per degree of freedom (components less the fitted amplitude), at least 1.
/// Scaling the MD errors by its square root makes the fit's chi^2 equal its degrees of freedom; differences of
/// chi^2 between rules shrink by the same factor.
pub fn birge_factor(fit: &RuleFit) -> f64 {
    let dof = fit.components.saturating_sub(1).max(1) as f64;
    (fit.chi2_fitted / dof).max(1.0)
}

/// The theory force on every point under one rule, at the point's `T_s` (T_0/r), in point order.
///
/// # Errors
/// An invalid state point or a box the table cannot be built for.
pub fn theory_forces(points: &[ForcePoint], rule: GeometryRule) -> Result<Vec<[f64; 2]>> {
    let options = ModelOptions {
        geometry: rule,
        ..ModelOptions::default()
    };
    let mut out = Vec::with_capacity(points.len());
    let mut cache: Vec<((f64, f64, f64), PressureTable)> = Vec::new();
    for p in points {
        let key = (p.phi, p.alpha, p.configuration.box_side());
        let table = match cache.iter().position(|(k, _)| *k == key) {
            Some(i) => &cache[i].1,
            None => {
                let fluid = DrivenFluid::new(&StatePoint::new(p.phi, p.alpha)?, &options)?;
                cache.push((key, PressureTable::new(&fluid, key.2)?));
                &cache[cache.len() - 1].1
            }
        };
        let f = table.force_on(&p.configuration, p.index)?;
        out.push([f[0] * p.temperature_ratio, f[1] * p.temperature_ratio]);
    }
    Ok(out)
}

/// chi^2 of `theory` against `points`, at `A = 1` and with `A` fitted (module docs).
pub fn fit(rule: GeometryRule, points: &[ForcePoint], theory: &[[f64; 2]]) -> RuleFit {
    let mut pairs = Vec::with_capacity(2 * points.len());
    for (p, t) in points.iter().zip(theory) {
        for axis in 0..2 {
            if has_error(p.error[axis]) {
                pairs.push((p.force[axis], t[axis], p.error[axis]));
            }
        }
    }
    let chi2 = |a: f64| {
        pairs
            .iter()
            .map(|&(m, t, e)| ((m - a * t) / e).powi(2))
            .sum::<f64>()
    };
    let (mt, tt) = pairs.iter().fold((0.0, 0.0), |(mt, tt), &(m, t, e)| {
        (mt + m * t / (e * e), tt + t * t / (e * e))
    });
    let (amplitude, error) = if tt > 0.0 {
        (mt / tt, 1.0 / tt.sqrt())
    } else {
        (f64::NAN, f64::NAN)
    };
    RuleFit {
        rule,
        components: pairs.len(),
        chi2_physical: chi2(1.0),
        amplitude: (amplitude, error),
        chi2_fitted: if amplitude.is_finite() {
            chi2(amplitude)
        } else {
            f64::NAN
        },
    }
}

/// Every intruder's force of every finished (or checkpointed) point of the `validate` folder `dir`; bulk points
/// (no intruders) add nothing.
///
/// # Errors
/// A folder without `plan.toml`, an unreadable plan or outcome.
pub fn validate_folder_points(dir: &Path) -> Result<Vec<ForcePoint>> {
    let plan = ValidationPlan::load(&dir.join("plan.toml"))?;
    let folder = RunFolder::new(dir, plan.checkpoint_minutes);
    let mut points = Vec::new();
    for p in plan.points()? {
        let outcome = match folder.load_finished(&p.label)? {
            Some(o) => o,
            None => match folder.load_partial(&p.label)? {
                Some(o) => o,
                None => continue,
            },
        };
        for (index, f) in outcome.forces.iter().enumerate() {
            if index >= p.configuration.intruders().len() {
                break;
            }
            points.push(ForcePoint {
                source: dir.display().to_string(),
                label: p.label.clone(),
                configuration: p.configuration.clone(),
                index,
                phi: outcome.phi,
                alpha: outcome.alpha,
                temperature_ratio: outcome.temperature_ratio.mean,
                intervals: outcome.intervals,
                force: [f.force_x.mean, f.force_y.mean],
                error: [estimated(&f.force_x), estimated(&f.force_y)],
            });
        }
    }
    Ok(points)
}

/// The standard error of a force component, NaN where it cannot be estimated (one interval in all).
fn estimated(s: &SeriesStatistics) -> f64 {
    s.error().unwrap_or(f64::NAN)
}

/// Whether a component has an error to weigh it by in the fits (positive and finite).
fn has_error(error: f64) -> bool {
    error.is_finite() && error > 0.0
}

#[derive(Debug, Deserialize)]
struct RunIntruder {
    name: String,
    center: [f64; 2],
    radius: f64,
}

#[derive(Debug, Deserialize)]
struct RunSettings {
    phi: f64,
    alpha: f64,
    radius: f64,
    box_side: f64,
    intruders: Vec<RunIntruder>,
}

/// Every intruder's force in the `md` folder `dir` (one replica: `intervals.csv`; several: each
/// `replica-K/intervals.csv`, combined), from the intervals logged so far.
///
/// # Errors
/// A folder without `run.json` or interval log, or a log whose columns do not match the intruders.
pub fn md_folder_points(dir: &Path) -> Result<Vec<ForcePoint>> {
    let run_path = dir.join("run.json");
    let text = crate::io::fs::read_to_string(&run_path)?;
    let run: RunSettings = serde_json::from_str(&text).map_err(|e| Error::Config {
        path: run_path.clone(),
        message: e.to_string(),
    })?;
    let intruders: Vec<Intruder> = run
        .intruders
        .iter()
        .map(|i| Intruder::new(i.name.clone(), i.center[0], i.center[1], i.radius))
        .collect();
    let configuration = Configuration::new(run.box_side, intruders, run.radius)?;
    let mut logs = vec![dir.join("intervals.csv")];
    if !logs[0].exists() {
        logs = (0..)
            .map(|k| dir.join(format!("replica-{k}")).join("intervals.csv"))
            .take_while(|p| p.exists())
            .collect();
    }
    let names: Vec<String> = configuration
        .intruders()
        .iter()
        .map(|i| i.name.clone())
        .collect();
    let mut columns: Vec<Vec<Vec<f64>>> = Vec::new();
    for log in &logs {
        columns.push(read_columns(log, &names)?);
    }
    if columns.is_empty() {
        return Err(Error::invalid(
            "md folder",
            format!("{} has no intervals.csv", dir.display()),
        ));
    }
    let stats = |col: usize| {
        SeriesStatistics::combine(
            &columns
                .iter()
                .map(|c| SeriesStatistics::of(&c[col]))
                .collect::<Vec<_>>(),
        )
    };
    let temperature = stats(2 * names.len());
    let mut points = Vec::new();
    for index in 0..names.len() {
        let (fx, fy) = (stats(2 * index), stats(2 * index + 1));
        points.push(ForcePoint {
            source: dir.display().to_string(),
            label: "md".into(),
            configuration: configuration.clone(),
            index,
            phi: run.phi,
            alpha: run.alpha,
            temperature_ratio: temperature.mean,
            intervals: fx.samples,
            force: [fx.mean, fy.mean],
            error: [estimated(&fx), estimated(&fy)],
        });
    }
    Ok(points)
}

/// The columns `F_x_<name>, F_y_<name>` for every name, then `T_s_over_T_0`, of an interval log (rows that
/// do not parse, such as a line cut by an interruption, end the log).
pub(crate) fn read_columns(path: &Path, names: &[String]) -> Result<Vec<Vec<f64>>> {
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_path(path)
        .map_err(|e| Error::invalid("interval log", format!("{}: {e}", path.display())))?;
    let header = reader
        .headers()
        .map_err(|e| Error::invalid("interval log", format!("{}: {e}", path.display())))?
        .clone();
    let mut wanted: Vec<String> = Vec::new();
    for name in names {
        wanted.push(format!("F_x_{name}"));
        wanted.push(format!("F_y_{name}"));
    }
    wanted.push("T_s_over_T_0".into());
    let indices: Vec<usize> = wanted
        .iter()
        .map(|w| {
            header.iter().position(|h| h == w).ok_or_else(|| {
                Error::invalid(
                    "interval log",
                    format!("{} has no column {w}", path.display()),
                )
            })
        })
        .collect::<Result<_>>()?;
    let mut columns = vec![Vec::new(); wanted.len()];
    for record in reader.records() {
        let Ok(record) = record else { break };
        let values: Option<Vec<f64>> = indices
            .iter()
            .map(|&i| record.get(i).and_then(|v| v.parse().ok()))
            .collect();
        let Some(values) = values else { break };
        for (c, v) in columns.iter_mut().zip(values) {
            c.push(v);
        }
    }
    Ok(columns)
}

/// The points of every source folder (a `validate` folder if it has `plan.toml`, else an `md` folder).
///
/// # Errors
/// As [`validate_folder_points`] and [`md_folder_points`].
pub fn load_sources(sources: &[std::path::PathBuf]) -> Result<Vec<ForcePoint>> {
    let mut points = Vec::new();
    for dir in sources {
        if dir.join("plan.toml").exists() {
            points.extend(validate_folder_points(dir)?);
        } else {
            points.extend(md_folder_points(dir)?);
        }
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn birge_factor_is_the_fits_chi2_per_degree_of_freedom_and_never_below_one() {
        let fit = |chi2_fitted: f64| RuleFit {
            rule: GeometryRule::Normal,
            components: 68,
            chi2_physical: 2.0 * chi2_fitted,
            amplitude: (1.0, 0.1),
            chi2_fitted,
        };
        assert!((birge_factor(&fit(242.3)) - 242.3 / 67.0).abs() < 1e-12);
        assert_eq!(
            birge_factor(&fit(30.0)),
            1.0,
            "a fit better than its errors is not scaled up"
        );
    }

    fn point(force: [f64; 2], error: [f64; 2]) -> ForcePoint {
        ForcePoint {
            source: "test".into(),
            label: "p".into(),
            configuration: Configuration::reference_pair(200.0, 10.0, 30.0).unwrap(),
            index: 0,
            phi: 0.24,
            alpha: 0.8,
            temperature_ratio: 1.0,
            intervals: 10,
            force,
            error,
        }
    }

    #[test]
    fn fitted_amplitude_is_weighted_least_squares() {
        // MD = 2 x theory exactly: A = 2, chi^2 fitted 0; at A = 1 chi^2 = sum (t/e)^2.
        let points = [
            point([2.0, 0.0], [0.5, 1.0]),
            point([-4.0, 1.0], [1.0, 1.0]),
        ];
        let theory = [[1.0, 0.0], [-2.0, 0.5]];
        let f = fit(GeometryRule::Normal, &points, &theory);
        assert_eq!(f.components, 4);
        assert!((f.amplitude.0 - 2.0).abs() < 1e-12 && f.chi2_fitted < 1e-20);
        assert!((f.chi2_physical - (4.0 + 0.0 + 4.0 + 0.25)).abs() < 1e-12);
        // sum t^2/e^2 = 4 + 0 + 4 + 0.25: error 1/sqrt(8.25).
        assert!((f.amplitude.1 - 1.0 / 8.25f64.sqrt()).abs() < 1e-12);
    }
}

/// The comparison of every rule with every point: the per-point table and one fit per rule.
#[derive(Debug, Clone)]
pub struct GeometryComparison {
    /// The MD points.
    pub points: Vec<ForcePoint>,
    /// Theory at `T_s` per rule ([`GeometryRule::ALL`] order), per point.
    pub theory: Vec<Vec<[f64; 2]>>,
    /// The fits, in [`GeometryRule::ALL`] order.
    pub fits: Vec<RuleFit>,
    /// The components left out of the fits for want of a standard error, each named.
    pub skipped: Vec<String>,
}

impl GeometryComparison {
    /// Compare every rule with the points of `sources`.
    ///
    /// # Errors
    /// As [`load_sources`] and [`theory_forces`]; no points at all.
    pub fn new(sources: &[std::path::PathBuf]) -> Result<Self> {
        let points = load_sources(sources)?;
        if points.is_empty() {
            return Err(Error::invalid(
                "geometry sources",
                "the folders hold no measured intruder forces",
            ));
        }
        // A component without a standard error (one interval in all) cannot enter a chi^2: it is left out and
        // named; with none left there is nothing to fit.
        let mut skipped = Vec::new();
        for p in &points {
            for (axis, component) in ["F_x", "F_y"].iter().enumerate() {
                if !has_error(p.error[axis]) {
                    skipped.push(format!(
                        "{component} on intruder {} of {} ({}): {} interval(s), no standard error; left out of the fits",
                        p.name(),
                        p.label,
                        p.source,
                        p.intervals
                    ));
                }
            }
        }
        if skipped.len() == 2 * points.len() {
            return Err(Error::invalid(
                "geometry sources",
                format!(
                    "none of the {} force components of the folders has a standard error (each needs at least two \
                     measured intervals, over all replicas), so no rule can be fitted: run longer",
                    2 * points.len()
                ),
            ));
        }
        let theory: Vec<Vec<[f64; 2]>> = GeometryRule::ALL
            .iter()
            .map(|&rule| theory_forces(&points, rule))
            .collect::<Result<_>>()?;
        let fits = GeometryRule::ALL
            .iter()
            .zip(&theory)
            .map(|(&rule, t)| fit(rule, &points, t))
            .collect();
        Ok(GeometryComparison {
            points,
            theory,
            fits,
            skipped,
        })
    }

    /// The rule with the lowest chi^2 with the amplitude fitted.
    pub fn preferred(&self) -> &RuleFit {
        self.fits
            .iter()
            .min_by(|a, b| a.chi2_fitted.total_cmp(&b.chi2_fitted))
            .unwrap_or(&self.fits[0])
    }

    /// Column names of [`GeometryComparison::rows`].
    pub fn columns() -> Vec<String> {
        let mut c: Vec<String> = [
            "source",
            "label",
            "intruder",
            "x",
            "y",
            "phi",
            "alpha",
            "t_s_over_t_0",
            "intervals",
            "f_x",
            "f_x_error",
            "f_y",
            "f_y_error",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for rule in GeometryRule::ALL {
            c.push(format!("{}_f_x", rule.name()));
            c.push(format!("{}_f_y", rule.name()));
        }
        c
    }

    /// Column names of [`GeometryComparison::fit_rows`].
    pub const FIT_COLUMNS: [&'static str; 6] = [
        "rule",
        "components",
        "chi2_physical",
        "amplitude",
        "amplitude_error",
        "chi2_fitted",
    ];

    /// One row per rule: components, chi^2 at `A = 1`, the fitted `A` with its error, chi^2 with `A` fitted.
    pub fn fit_rows(&self) -> Vec<Vec<String>> {
        self.fits
            .iter()
            .map(|f| {
                vec![
                    f.rule.name().to_string(),
                    f.components.to_string(),
                    f.chi2_physical.to_string(),
                    f.amplitude.0.to_string(),
                    f.amplitude.1.to_string(),
                    f.chi2_fitted.to_string(),
                ]
            })
            .collect()
    }

    /// One row per point: the MD force with errors and the theory at `T_s` under each rule (T_0/r).
    pub fn rows(&self) -> Vec<Vec<String>> {
        self.points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let centre = p.configuration.intruders()[p.index].center;
                let mut r = vec![
                    p.source.clone(),
                    p.label.clone(),
                    p.name().to_string(),
                    centre[0].to_string(),
                    centre[1].to_string(),
                    p.phi.to_string(),
                    p.alpha.to_string(),
                    p.temperature_ratio.to_string(),
                    p.intervals.to_string(),
                    p.force[0].to_string(),
                    p.error[0].to_string(),
                    p.force[1].to_string(),
                    p.error[1].to_string(),
                ];
                for t in &self.theory {
                    r.push(t[i][0].to_string());
                    r.push(t[i][1].to_string());
                }
                r
            })
            .collect()
    }

    /// The Markdown report: the fits, the verdict, and the per-point table.
    pub fn markdown(&self) -> String {
        let mut m = String::from(
            "## Which geometry rule does the MD support?\n\nEvery MD force component on every intruder of the \
             runs below, against the theory under each geometry rule (docs/theory.md section 6.5) at the run's \
             measured T_s; chi^2 = sum ((F_MD - A F_theory) / sigma_MD)^2 at A = 1 (physical normalisation) and \
             with A fitted. Forces in T_0/r. The intruders of one run are counted as independent.\n\n\
             | rule | components | chi^2 (A = 1) | fitted A | chi^2 (A fitted) |\n|---|---|---|---|---|\n",
        );
        for f in &self.fits {
            m.push_str(&format!(
                "| {} | {} | {:.1} | {:.2} +- {:.2} | {:.1} |\n",
                f.rule.name(),
                f.components,
                f.chi2_physical,
                f.amplitude.0,
                f.amplitude.1,
                f.chi2_fitted
            ));
        }
        let best = self.preferred();
        let mut others: Vec<&RuleFit> = self.fits.iter().filter(|f| f.rule != best.rule).collect();
        others.sort_by(|a, b| a.chi2_fitted.total_cmp(&b.chi2_fitted));
        let margin = others
            .first()
            .map(|o| o.chi2_fitted - best.chi2_fitted)
            .unwrap_or(0.0);
        let next = others.first().map(|o| o.rule.name()).unwrap_or("none");
        let birge = birge_factor(best);
        let scaled = margin / birge;
        m.push_str(&format!(
            "\nWith the amplitude fitted, {} has the lowest chi^2, {margin:.1} below the next rule ({next}). The best \
             fit has chi^2 = {:.1} for {} degrees of freedom ({birge:.2} per degree): the MD errors do not cover the \
             scatter about any rule, so they are scaled by sqrt({birge:.2}) (the Birge factor), and the margin \
             becomes {scaled:.1}. ",
            best.rule.name(),
            best.chi2_fitted,
            best.components.saturating_sub(1),
        ));
        m.push_str(&if scaled > CLEAR_PREFERENCE {
            format!(
                "Above {CLEAR_PREFERENCE}: the MD clearly prefers **{}**.\n\n",
                best.rule.name()
            )
        } else {
            format!(
                "At most {CLEAR_PREFERENCE}: the MD does not clearly prefer {} over {next}.\n\n",
                best.rule.name()
            )
        });
        m.push_str("| source | intruder | centre | intervals | MD F_x | MD F_y |");
        for rule in GeometryRule::ALL {
            m.push_str(&format!(" {} (F_x, F_y) |", rule.name()));
        }
        m.push_str("\n|---|---|---|---|---|---|---|---|---|\n");
        for (i, p) in self.points.iter().enumerate() {
            let c = p.configuration.intruders()[p.index].center;
            m.push_str(&format!(
                "| {} {} | {} | ({}, {}) | {} | {:+.4} +- {} | {:+.4} +- {} |",
                p.source,
                if p.label == "md" { "" } else { &p.label },
                p.name(),
                c[0],
                c[1],
                p.intervals,
                p.force[0],
                shown_error(p.error[0]),
                p.force[1],
                shown_error(p.error[1])
            ));
            for t in &self.theory {
                m.push_str(&format!(" ({:+.4}, {:+.4}) |", t[i][0], t[i][1]));
            }
            m.push('\n');
        }
        if !self.skipped.is_empty() {
            m.push_str("\nLeft out of the fits (no standard error):\n\n");
            for line in &self.skipped {
                m.push_str(&format!("* {line}\n"));
            }
        }
        m
    }
}

/// An error as the Markdown table shows it: `n/a` where none was estimated.
fn shown_error(error: f64) -> String {
    if has_error(error) {
        format!("{error:.4}")
    } else if error == 0.0 {
        "0.0000".into()
    } else {
        "n/a".into()
    }
}
