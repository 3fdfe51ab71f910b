//! The summary of `reproduce` as Markdown: statement, SSW12, ours; what is missing; the run time.

use super::ReproduceOutput;
use crate::theory::maps::curves::paper_options;

/// The summary as Markdown: a table of statement / SSW12 / ours, then what is missing and the run time.
pub fn summary_markdown(output: &ReproduceOutput, seconds: f64, quick: bool) -> String {
    let mut text = String::from("# grancasimir reproduce: our theory beside SSW12\n\n");
    text.push_str(&format!(
        "Model: {}. Units: forces in T_0/r unless stated. Reference pair L = 200 r, R = 10 r, D_AB = 30 r, alpha = 0.8.{}\n\n",
        paper_options().describe(),
        if quick { " QUICK RUN (coarse sweeps)." } else { "" }
    ));
    text.push_str("| statement | SSW12 | ours |\n|---|---|---|\n");
    for r in &output.summary {
        let cell = |t: &str| t.replace('|', "\\|");
        text.push_str(&format!(
            "| {} | {} | {} |\n",
            cell(&r.statement),
            cell(&r.paper),
            cell(&r.ours)
        ));
    }
    text.push_str(
        "\nNotes:\n\
         * SSW12's numbers are simulation values unless marked theory; their Eq. (2) is said to overestimate |F|.\n\
         * Figures 1-4 use SSW12's own chord construction, the `axis` geometry rule (docs/theory.md section 6.5); \
         Fig. 1b adds the rotation-covariant rules `normal` (the toolkit's default) and `frames`, and Fig. 5 and \
         Table 1 are drawn under every rule. Under `axis` an intruder acts on another only when their horizontal or \
         vertical strips overlap (the triple on the y axis is then exactly the vector sum, and a test intruder feels \
         a force along x or y or none); under `normal` and `frames` forces point in every direction.\n\
         * SSW12 give neither the square of Fig. 5 nor the points A-D of Table 1: ours are data/configs/square.toml \
         and the default points of `field`, so only the pattern of Table 1 compares.\n\
         * Figs. 1b, 2a and 3a-b carry our recorded MD (read from data/validation, never simulated here; F T_0/T_s \
         with one standard error; the runs in fig1b-md.csv, fig2a-md.csv and fig3ab-md.csv, docs/figures.md), Table 1 \
         its MD rows (data/validation/geometry-0.24).\n",
    );
    if !output.missing.is_empty() {
        text.push_str("\nNot produced:\n");
        for m in &output.missing {
            text.push_str(&format!("* {m}\n"));
        }
    }
    text.push_str(&format!("\nComputed in {seconds:.1} s.\n"));
    text
}
