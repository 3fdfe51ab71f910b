//! phi_c, the packing fraction where the pair force of the reference pair changes sign, for the default model,
//! the small-k model and kick-T noise, and its move with D_AB and alpha (SSW12's text and Fig. 4).

use super::{row, Layout, ReproduceOutput, Resolution};
use crate::theory::casimir::sign_change_packing_fraction;
use crate::theory::maps::curves::{paper_options, MODEL_VARIANTS};
use crate::theory::ModelOptions;
use crate::Configuration;

/// The transitions: two summary statements (no files).
pub(crate) fn transitions(
    _layout: &Layout,
    _res: &Resolution,
    out: &mut ReproduceOutput,
) -> anyhow::Result<()> {
    let (lower, upper, tolerance) = (0.30, 0.70, 1e-4);
    let phi_c = |distance: f64, alpha: f64, options: ModelOptions| -> String {
        Configuration::reference_pair(200.0, 10.0, distance)
            .and_then(|c| {
                sign_change_packing_fraction(&c, alpha, &options, lower, upper, tolerance)
            })
            .map_or_else(
                |_| format!("none in [{lower}, {upper}]"),
                |v| format!("{v:.4}"),
            )
    };
    let [full, small_k, kick] = MODEL_VARIANTS.map(|v| v.apply(paper_options()));
    out.summary.push(row(
        "phi_c of the reference pair (D_AB = 30, alpha = 0.8)",
        "~0.57 (simulation)",
        format!(
            "{} (full g_ex, default), {} (small-k G2/k^2), {} (full with kick-T noise)",
            phi_c(30.0, 0.8, full),
            phi_c(30.0, 0.8, small_k),
            phi_c(30.0, 0.8, kick)
        ),
    ));
    out.summary.push(row(
        "phi_c moves with D_AB and alpha (theory)",
        "yes (Fig. 4; no numbers given)",
        format!(
            "D_AB = 40: {}, 50: {}; alpha = 0.7: {}, 0.9: {} (full model; the small-k model has phi_c = 0.5707 for all)",
            phi_c(40.0, 0.8, full),
            phi_c(50.0, 0.8, full),
            phi_c(30.0, 0.7, full),
            phi_c(30.0, 0.9, full)
        ),
    ));
    Ok(())
}
