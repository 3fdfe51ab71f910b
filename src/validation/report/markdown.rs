//! The Markdown report.

use super::{
    Provenance, StructureVariantFit, TripleComparison, ValidationReport, CROSSOVER_K,
    HYDRODYNAMIC_K, SSW12_MEAN, SSW12_PHI_C, SSW12_SIGMA, STRUCTURE_NAMES,
};
use crate::md::KickSchedule;
use crate::validation::plan::ValidationPlan;
use crate::validation::run::ValidationOutcome;
use std::fmt::Write as _;

/// The Markdown table of a triple's intruders against the sums of their pair forces.
fn write_intruder_table(s: &mut String, t: &TripleComparison) {
    let vector = |v: [(f64, f64); 2]| {
        format!(
            "({:+.4} +- {:.4}, {:+.4} +- {:.4})",
            v[0].0, v[0].1, v[1].0, v[1].1
        )
    };
    let _ = writeln!(
        s,
        "\n{} at phi = {}: the force on every intruder against the vector sum of its MD pair forces (T_0/r; theory: \
         default model, `{}` geometry rule, at T_s)\n",
        t.label,
        t.phi,
        t.geometry.name()
    );
    let _ = writeln!(
        s,
        "| intruder | MD in the triple | sum of MD pair forces | difference (sigma) | theory: triple | theory: pair \
         sum |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for r in &t.intruders {
        let md = vector(r.md.map(|m| (m.mean, m.standard_error)));
        let (sum, difference) = match (r.md_pair_sum, r.difference()) {
            (Some(sum), Some(d)) => (
                vector(sum),
                format!(
                    "{} ({:.1}, {:.1})",
                    vector(d),
                    d[0].0.abs() / d[0].1,
                    d[1].0.abs() / d[1].1
                ),
            ),
            _ => {
                let missing: Vec<String> = r
                    .missing_distances
                    .iter()
                    .map(|d| format!("{d:.2}"))
                    .collect();
                (
                    format!("no pair run at distance {}", missing.join(", ")),
                    "-".to_string(),
                )
            }
        };
        let _ = writeln!(
            s,
            "| {} | {md} | {sum} | {difference} | ({:+.5}, {:+.5}) | ({:+.5}, {:+.5}) |",
            r.name, r.theory_full[0], r.theory_full[1], r.theory_pair_sum[0], r.theory_pair_sum[1]
        );
    }
    if !t.pair_forces.is_empty() {
        let used: Vec<String> = t
            .pair_forces
            .iter()
            .map(|u| {
                format!(
                    "F({:.2}) = {:+.4} +- {:.4} from {}",
                    u.distance, u.force.0, u.force.1, u.source
                )
            })
            .collect();
        let _ = writeln!(s, "\nMD pair forces used: {}.", used.join("; "));
    }
    if !t.theory_blind_pairs.is_empty() {
        let pairs: Vec<String> = t
            .theory_blind_pairs
            .iter()
            .map(|[a, b]| format!("{a}-{b}"))
            .collect();
        let _ = writeln!(
            s,
            "\nIn the theory the intruders of {} do not act on each other: its chord rule (docs/theory.md section \
             6.5) follows chords along x and y only, and no such line cuts both intruders of these pairs. The MD \
             pair sums use the pair force at their distance, whatever the direction.",
            pairs.join(", ")
        );
    }
}

/// The Markdown report.
pub fn markdown(
    plan: &ValidationPlan,
    outcome: &ValidationOutcome,
    report: &ValidationReport,
    provenance: &Provenance,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Validation: theory against MD ({:?} mode)\n",
        outcome.mode
    );
    let _ = writeln!(
        s,
        "Command `{}`; report written by grancasimir built at commit `{}`, {}. Wall time {:.0} s. Reference pair L = {}, R = {}, D_AB = {}, alpha = {}, \
         tau = {} collisions per disk, {} replicas per point, {} kicks at {} per disk per Enskog collision time. \
         Forces in T_0/r, F_AB > 0 repulsion, errors are one standard error (block averaging); the theory is \
         multiplied by the measured T_s/T_0 before comparing (F is proportional to T). phi is the packing \
         fraction of the free area (box minus intruders). The theory's forces on several intruders follow the \
         `{}` geometry rule (docs/theory.md section 6.5).\n",
        provenance.command,
        provenance.commit,
        provenance.date,
        outcome.wall_seconds,
        plan.box_side,
        plan.radius,
        plan.distance,
        plan.alpha,
        plan.tau,
        plan.replicas,
        match plan.schedule {
            KickSchedule::PerDisk => "paired per-disk",
            KickSchedule::Global => "global",
        },
        plan.kick_rate,
        plan.geometry.name()
    );
    // A plan of triples or structure runs only has no pair section (its triples may use reference pairs).
    if !report.pairs.is_empty() {
        let _ = writeln!(s, "## Pair force against phi\n");
        let _ = writeln!(
            s,
            "| phi | intervals | T_s/T_0 | omega/omega_E(T_s) | MD F_AB | MD sigma(F_x, A) | {} | verdict |",
            report
                .pairs
                .first()
                .map(|p| p
                    .theory
                    .iter()
                    .map(|t| t.variant.as_str())
                    .collect::<Vec<_>>()
                    .join(" | "))
                .unwrap_or_default()
        );
        let columns = 7 + report.pairs.first().map_or(0, |p| p.theory.len());
        let _ = writeln!(s, "|{}", "---|".repeat(columns));
        for p in &report.pairs {
            let theory: Vec<String> = p
                .theory
                .iter()
                .map(|t| format!("{:+.4} ({:+.1})", t.at_ts, t.z))
                .collect();
            let _ = writeln!(
                s,
                "| {} | {} | {:.4} | {:.4} | {:+.4} +- {:.4} | {:.3} | {} | {} ({}) |",
                p.phi,
                p.intervals,
                p.temperature_ratio,
                p.frequency_ratio,
                p.md.mean,
                p.md.standard_error,
                p.sigma_x_a,
                theory.join(" | "),
                p.verdict,
                p.stop
            );
        }
        let _ = writeln!(
            s,
            "\nTheory columns: value at T_s (z = (MD - theory)/stderr).\n"
        );
        let _ = writeln!(s, "![force against phi](force-vs-phi.png)\n");
        let _ = writeln!(s, "## Headline numbers against SSW12\n");
        match report.md_phi_c {
            Some(c) => {
                let _ = writeln!(
                    s,
                    "* MD phi_c estimate (sign change of the MD means, linear interpolation): {c:.3}; SSW12's simulation: \
                     ~{SSW12_PHI_C}; default theory: {}. The MD estimate is only as good as the significance of the two \
                     bracketing means (table above).",
                    report.theory_phi_c.map_or("none".into(), |v| format!("{v:.3}"))
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "* MD phi_c: the MD means do not change sign across the points; SSW12's simulation: ~{SSW12_PHI_C}; \
                     default theory: {}.",
                    report.theory_phi_c.map_or("none".into(), |v| format!("{v:.3}"))
                );
            }
        }
        if let Some(p) = report.pairs.iter().find(|p| (p.phi - 0.66).abs() < 1e-9) {
            let _ = writeln!(
                s,
                "* phi = 0.66: per-interval sigma of F_x on A = {:.3} T_0/r (SSW12: {SSW12_SIGMA}); mean F_AB = {:+.4} +- \
                 {:.4} T_0/r (SSW12: {SSW12_MEAN}; default theory at T_s {:+.4}).",
                p.sigma_x_a, p.md.mean, p.md.standard_error, p.theory[0].at_ts
            );
        }
        for p in &report.pairs {
            let _ = writeln!(
                s,
                "* phi = {}: T_s/T_0 = {:.4}, collision frequency / Enskog(T_s) = {:.4}.",
                p.phi, p.temperature_ratio, p.frequency_ratio
            );
        }
    }
    if !report.structure.is_empty() {
        let _ = writeln!(s, "\n## Structure factors\n");
        let _ = writeln!(
            s,
            "Largest relative deviation of MD from the default theory for k r < 1 (S_nT: relative to its largest \
             theory value), on the MD wavevector shells k = 2 pi |m| / L averaged in logarithmic bins (width 0.1 in ln k), normalised with the measured T_s. Above k r ~ 0.3 the hydrodynamic theory's S_nn tends to n/f' while the hard-disk S(k) already rises towards its first peak, so the k r < 0.3 row is the fair test. MD \
             values carry sampling noise (their errors, where the run measured them, are in the CSV and the figure); \
             the smallest shells are the noisiest. They come from intruder-free runs (the homogeneous driven fluid).\n"
        );
        let _ = writeln!(
            s,
            "| phi | k range | bins | {} |",
            STRUCTURE_NAMES.join(" | ")
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
        for c in &report.structure {
            for (range, k_max, dev) in [
                ("k r < 1", 1.0, &c.max_relative_deviation),
                (
                    "k r < 0.3",
                    HYDRODYNAMIC_K,
                    &c.max_relative_deviation_hydrodynamic,
                ),
            ] {
                let n = c.k.iter().filter(|&&k| k < k_max).count();
                let cells: Vec<String> = dev.iter().map(|v| format!("{v:.3}")).collect();
                let _ = writeln!(s, "| {} | {range} | {n} | {} |", c.phi, cells.join(" | "));
            }
        }
        if report
            .structure
            .iter()
            .any(|c| c.variants.iter().any(|v| v.bins > 0))
        {
            let _ = writeln!(
                s,
                "\nchi^2 of each theory variant against the MD over the bins with k r < 0.3, with the MD's \
                 standard errors (blocking over samples, docs/md-engine.md, \"Structure-factor errors\"); each \
                 chi^2 has as many degrees of freedom as bins. \"supported\" names the variant with the lowest \
                 sum. The last two columns check the crossover to the large-k limit: the chi^2 of S_nT/T over the \
                 bins with {HYDRODYNAMIC_K} <= k r < {CROSSOVER_K}, where S_nT tends to 0 at local equilibrium or to \
                 the plateau -(mu/n)/D_T S_nn that the density-gradient heat flux gives (docs/theory.md section \
                 3.4).\n"
            );
            let _ = writeln!(
                s,
                "| phi | variant | bins | {} | sum | supported | bins {HYDRODYNAMIC_K}-{CROSSOVER_K} | S_nT/T \
                 {HYDRODYNAMIC_K}-{CROSSOVER_K} |",
                STRUCTURE_NAMES.join(" | ")
            );
            let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|");
            for c in &report.structure {
                let total = |v: &StructureVariantFit| v.chi2.iter().sum::<f64>();
                let best = c
                    .variants
                    .iter()
                    .filter(|v| v.bins > 0)
                    .min_by(|a, b| total(a).total_cmp(&total(b)))
                    .map(|v| v.name.clone());
                for v in c.variants.iter().filter(|v| v.bins > 0) {
                    let cells: Vec<String> = v.chi2.iter().map(|x| format!("{x:.1}")).collect();
                    let _ = writeln!(
                        s,
                        "| {} | {} | {} | {} | {:.1} | {} | {} | {:.1} |",
                        c.phi,
                        v.name,
                        v.bins,
                        cells.join(" | "),
                        total(v),
                        if best.as_deref() == Some(v.name.as_str()) {
                            "yes"
                        } else {
                            ""
                        },
                        v.crossover_bins,
                        v.crossover_nt_chi2
                    );
                }
            }
        }
        if !super::crossover_panels(&report.structure).is_empty() {
            let _ = writeln!(
                s,
                "\n![S_nT/T at the crossover: the MD against the default, the driven transport with kick-T noise, \
                 and the same with mu](crossover.png)\n"
            );
        }
        if report.structure.iter().any(|c| c.pair_force.is_some()) {
            let _ = writeln!(
                s,
                "\nThe reference pair (D = {} r, L = {} r, R = {} r) from these structure factors: g(k) with the \
                 MD's S_nn and S_nT for k r <= 0.25, the theory's from 0.35, blended between (docs/md-engine.md, \
                 \"Forces from measured structure factors\"); its error from 32 draws within the MD errors. \
                 Forces in T_0/r at the measured T_s.\n",
                plan.distance, plan.box_side, plan.radius
            );
            let _ = writeln!(
                s,
                "| phi | F_AB from MD S(k) | F_AB theory | MD F_AB (this run) |\n|---|---|---|---|"
            );
            for c in &report.structure {
                if let Some(f) = &c.pair_force {
                    let _ = writeln!(
                        s,
                        "| {} | {:+.4}{} | {:+.4} | {} |",
                        c.phi,
                        f.from_md_structure,
                        f.from_md_structure_error
                            .map_or(String::new(), |e| format!(" +- {e:.4}")),
                        f.theory,
                        f.md.map_or("none".to_string(), |(m, e)| format!("{m:+.4} +- {e:.4}"))
                    );
                }
            }
        }
        let _ = writeln!(s, "\nAt the smallest shells:\n");
        let _ = writeln!(
            s,
            "| phi | k r | MD S_nn/n | theory | MD S_par/T | theory | MD S_perp/T | theory |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
        for c in &report.structure {
            for i in 0..c.k.len().min(3) {
                let _ = writeln!(
                    s,
                    "| {} | {:.4} | {:.4} | {:.4} | {:.3} | {:.3} | {:.3} | {:.3} |",
                    c.phi,
                    c.k[i],
                    c.md[i][0],
                    c.theory[i][0],
                    c.md[i][3],
                    c.theory[i][3],
                    c.md[i][4],
                    c.theory[i][4]
                );
            }
        }
        let _ = writeln!(s, "\n![structure factors](structure.png)\n");
    }
    if !report.triples.is_empty() {
        let _ = writeln!(s, "\n## Triples (SSW12 Fig. 3)\n");
        for t in &report.triples {
            let _ = writeln!(
                s,
                "* {} at phi = {}: MD f_A = ({:+.4} +- {:.4}, {:+.4} +- {:.4}); {}. MD {}.",
                t.label,
                t.phi,
                t.md_full[0].mean,
                t.md_full[0].standard_error,
                t.md_full[1].mean,
                t.md_full[1].standard_error,
                t.reading,
                t.pair_source
            );
        }
        for t in &report.triples {
            write_intruder_table(&mut s, t);
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "\n## Runs\n");
    let _ = writeln!(
        s,
        "| point | disks | intervals | collisions | wall s | stop | guard firings |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for p in &outcome.points {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.0} | {} | {} |",
            p.label, p.disks, p.intervals, p.collisions, p.wall_seconds, p.stop, p.guard_firings
        );
    }
    s
}
