//! The report's files: CSV tables, figures, `report.json` and `report.md` in one folder.

use super::figures::{crossover_figure, force_figure, structure_figure};
use super::markdown::markdown;
use super::{variants, ValidationReport};
use crate::error::Result;
use crate::validation::plan::ValidationPlan;
use crate::validation::run::ValidationOutcome;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn write_csv(
    path: &Path,
    header: &[String],
    columns: &[&str],
    rows: Vec<Vec<String>>,
) -> Result<()> {
    crate::io::csv_out::write_text_table(Some(path), header, columns, &rows)
}

/// Provenance recorded in every file.
#[derive(Debug, Clone, Serialize)]
pub struct Provenance {
    /// The command line.
    pub command: String,
    /// The commit of the binary that wrote the report (for a run, the one that ran it; for `--rebuild`, the
    /// rebuilding one; the run's own is in `command`).
    pub commit: String,
    /// UTC date and time.
    pub date: String,
}

/// Write `report.md`, `forces.csv`, `structure-phi*.csv`, `triples.csv`, `triple-intruders.csv`, `report.json`
/// and the figures into `dir`. Returns the files written.
///
/// # Errors
/// Unwritable files or failing figures.
pub fn write_report(
    dir: &Path,
    plan: &ValidationPlan,
    outcome: &ValidationOutcome,
    report: &ValidationReport,
    provenance: &Provenance,
) -> Result<Vec<PathBuf>> {
    crate::io::fs::create_dir_all(dir)?;
    let mut files = Vec::new();
    let header = vec![
        format!("validate ({:?} mode); recorded command: {}", outcome.mode, provenance.command),
        format!(
            "report written by grancasimir built at commit {}  date: {}",
            provenance.commit, provenance.date
        ),
        "forces in T_0/r (theory at_ts = theory at T_0 times T_s/T_0); F_AB > 0 is repulsion; errors are 1 standard error (block averaging)".to_string(),
    ];
    // Forces.
    let path = dir.join("forces.csv");
    let mut columns = vec![
        "phi",
        "intervals",
        "t_s_over_t_0",
        "frequency_over_enskog",
        "md_f_ab",
        "md_stderr",
        "md_sigma_x_a",
    ];
    let names: Vec<&str> = variants(plan.model_options())
        .iter()
        .map(|v| v.key)
        .collect();
    let theory_columns: Vec<String> = names
        .iter()
        .flat_map(|n| {
            [
                format!("theory_{n}_t0"),
                format!("theory_{n}_ts"),
                format!("z_{n}"),
            ]
        })
        .collect();
    columns.extend(theory_columns.iter().map(String::as_str));
    let rows = report
        .pairs
        .iter()
        .map(|p| {
            let mut r = vec![
                p.phi.to_string(),
                p.intervals.to_string(),
                p.temperature_ratio.to_string(),
                p.frequency_ratio.to_string(),
                p.md.mean.to_string(),
                p.md.standard_error.to_string(),
                p.sigma_x_a.to_string(),
            ];
            for t in &p.theory {
                r.extend([t.at_t0.to_string(), t.at_ts.to_string(), t.z.to_string()]);
            }
            r
        })
        .collect();
    write_csv(&path, &header, &columns, rows)?;
    files.push(path);
    for s in &report.structure {
        let path = dir.join(format!("structure-phi{}.csv", s.phi));
        let columns = [
            "k",
            "md_s_nn_over_n",
            "md_s_nt_over_t",
            "md_s_tt_n_over_t2",
            "md_s_par_over_t",
            "md_s_perp_over_t",
            "theory_s_nn_over_n",
            "theory_s_nt_over_t",
            "theory_s_tt_n_over_t2",
            "theory_s_par_over_t",
            "theory_s_perp_over_t",
            "md_s_nn_over_n_error",
            "md_s_nt_over_t_error",
            "md_s_tt_n_over_t2_error",
            "md_s_par_over_t_error",
            "md_s_perp_over_t_error",
        ];
        let rows =
            s.k.iter()
                .zip(s.md.iter().zip(&s.theory))
                .enumerate()
                .map(|(i, (k, (m, t)))| {
                    let mut r = vec![k.to_string()];
                    r.extend(m.iter().map(|v| v.to_string()));
                    r.extend(t.iter().map(|v| v.to_string()));
                    let errors = s.md_error.get(i).copied().unwrap_or([None; 5]);
                    r.extend(
                        errors
                            .iter()
                            .map(|e| e.map_or("NaN".to_string(), |e| e.to_string())),
                    );
                    r
                })
                .collect();
        let mut h = header.clone();
        h.push(format!(
            "T_s/T_0 = {} (normalisation uses T_s); theory is the default model",
            s.temperature_ratio
        ));
        write_csv(&path, &h, &columns, rows)?;
        files.push(path);
    }
    if !report.triples.is_empty() {
        let path = dir.join("triples.csv");
        let columns = [
            "label",
            "phi",
            "md_f_a_x",
            "md_f_a_x_stderr",
            "md_f_a_y",
            "md_f_a_y_stderr",
            "md_pair_sum_x",
            "md_pair_sum_x_stderr",
            "md_pair_sum_y",
            "md_pair_sum_y_stderr",
            "theory_f_a_x_ts",
            "theory_f_a_y_ts",
            "theory_pair_sum_x_ts",
            "theory_pair_sum_y_ts",
            "pair_source",
        ];
        let rows = report
            .triples
            .iter()
            .map(|t| {
                let mut r = vec![t.label.clone(), t.phi.to_string()];
                for m in &t.md_full {
                    r.extend([m.mean.to_string(), m.standard_error.to_string()]);
                }
                for (v, e) in t.md_pair_sum {
                    r.extend([v.to_string(), e.to_string()]);
                }
                r.extend(t.theory_full.iter().map(|v| v.to_string()));
                r.extend(t.theory_pair_sum.iter().map(|v| v.to_string()));
                // The source names a folder and a count; keep it one CSV field.
                r.push(t.pair_source.replace(',', ";"));
                r
            })
            .collect();
        let mut h = header.clone();
        h.push(
            "force on intruder A in the triple (x, y) and the vector sum of the MD pair forces on A (for the x triple \
             the A-B pair plus the A-C pair if a run at C's distance is given, else the A-B pair alone, as SSW12 \
             compare); theory at T_s, default model"
                .to_string(),
        );
        write_csv(&path, &h, &columns, rows)?;
        files.push(path);
        let path = dir.join("triple-intruders.csv");
        let columns = [
            "label",
            "phi",
            "intruder",
            "md_f_x",
            "md_f_x_stderr",
            "md_f_y",
            "md_f_y_stderr",
            "md_pair_sum_x",
            "md_pair_sum_x_stderr",
            "md_pair_sum_y",
            "md_pair_sum_y_stderr",
            "theory_f_x_ts",
            "theory_f_y_ts",
            "theory_pair_sum_x_ts",
            "theory_pair_sum_y_ts",
        ];
        let rows = report
            .triples
            .iter()
            .flat_map(|t| {
                t.intruders.iter().map(|r| {
                    let mut row = vec![t.label.clone(), t.phi.to_string(), r.name.clone()];
                    for m in &r.md {
                        row.extend([m.mean.to_string(), m.standard_error.to_string()]);
                    }
                    let sum = r.md_pair_sum.unwrap_or([(f64::NAN, f64::NAN); 2]);
                    for (v, e) in sum {
                        row.extend([v.to_string(), e.to_string()]);
                    }
                    row.extend(r.theory_full.iter().map(|v| v.to_string()));
                    row.extend(r.theory_pair_sum.iter().map(|v| v.to_string()));
                    row
                })
            })
            .collect();
        let mut h = header.clone();
        h.push(
            "force on every intruder of the triple (x, y) and the vector sum of its MD pair forces F(d_ij) e_ij (e_ij \
             from partner j to the intruder; NaN where a partner distance has no pair run); theory at T_s, default \
             model"
                .to_string(),
        );
        for t in &report.triples {
            for u in &t.pair_forces {
                h.push(format!(
                    "{}: F({}) = {} +- {} from {}",
                    t.label,
                    u.distance,
                    u.force.0,
                    u.force.1,
                    u.source.replace(',', ";")
                ));
            }
        }
        write_csv(&path, &h, &columns, rows)?;
        files.push(path);
    }
    let force_png = dir.join("force-vs-phi.png");
    if !report.pairs.is_empty() {
        force_figure(plan, report, &force_png)?;
        files.push(force_png.clone());
    }
    let structure_png = dir.join("structure.png");
    if !report.structure.is_empty() {
        structure_figure(report, &structure_png)?;
        files.push(structure_png.clone());
        let crossover_png = dir.join("crossover.png");
        if crossover_figure(report, &crossover_png)? {
            files.push(crossover_png);
        }
    }
    // Per point with intruders: the distribution of the per-interval forces, from the interval logs.
    let folder = crate::validation::run::RunFolder::new(dir, 0.0);
    let mut distributions = Vec::new();
    for p in &outcome.points {
        let (names, forces) = match folder.interval_forces(&p.label) {
            Ok(Some(logged)) => logged,
            Ok(None) => continue,
            Err(e) => {
                distributions.push((p.label.clone(), Err(e.to_string())));
                continue;
            }
        };
        if names.is_empty() || forces.iter().any(|f| f.len() < 2) {
            continue;
        }
        let file = format!("distribution-{}.png", p.label);
        let caption = format!("phi = {}, {} logged intervals", p.phi, forces[0].len());
        // A figure that cannot be drawn is noted in the report; it does not stop the report.
        match crate::plot::distribution::draw_force_distribution(
            &dir.join(&file),
            &names,
            &forces,
            &caption,
        ) {
            Ok(()) => {
                files.push(dir.join(&file));
                distributions.push((p.label.clone(), Ok(file)));
            }
            Err(e) => distributions.push((p.label.clone(), Err(e.to_string()))),
        }
    }
    let json = dir.join("report.json");
    let body = serde_json::json!({
        "provenance": provenance,
        "plan": plan,
        "outcome": outcome,
        "report": report,
    });
    crate::io::folder::write_result(
        &json,
        &serde_json::to_string_pretty(&body).unwrap_or_default(),
    )?;
    files.push(json);
    let md = dir.join("report.md");
    let mut text = markdown(plan, outcome, report, provenance);
    if !distributions.is_empty() {
        text.push_str(
            "\n## Per-interval force distributions\n\nHistograms of the per-interval F_x and F_y on each intruder \
             with their Gaussian fits, from the interval logs in `points/` (all replicas; an interrupted point's logs \
             may hold intervals past its last checkpoint).\n\n",
        );
        for (label, file) in &distributions {
            let _ = match file {
                Ok(file) => writeln!(text, "![{label}]({file})\n"),
                Err(e) => writeln!(text, "* {label}: not drawn ({e})\n"),
            };
        }
    }
    crate::io::folder::write_result(&md, &text)?;
    files.push(md);
    Ok(files)
}
