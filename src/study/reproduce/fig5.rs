//! Fig. 5: the force field on a test intruder around the square at phi = 0.24 and 0.54 under every geometry rule
//! (through the field study), then Table 1.

use super::{
    row, table1, Layout, ReproduceOutput, Resolution, CENTI, EXCLUSION_FACTOR, TEST_RADIUS,
};
use crate::math::fixed_points::EquilibriumKind;
use crate::study::field::{self, FieldSettings};
use crate::study::parse::GridSize;
use crate::theory::maps::curves::square_configuration;
use crate::theory::GeometryRule;
use std::path::PathBuf;

/// The square configuration file for `field`: data/configs/square.toml when run from the repository, else a copy
/// written into the data folder (same intruders, [`square_configuration`]).
fn square_config_path(layout: &Layout) -> anyhow::Result<PathBuf> {
    let repository = PathBuf::from(field::DEFAULT_CONFIG);
    if repository.is_file() {
        return Ok(repository);
    }
    let square = square_configuration()?;
    let mut text = format!(
        "# The square of data/configs/square.toml (written by grancasimir reproduce).\nphi = 0.24\nalpha = 0.8\nbox_side = {}\n",
        square.box_side()
    );
    for i in square.intruders() {
        text.push_str(&format!(
            "\n[[intruder]]\nname = \"{}\"\nx = {}\ny = {}\nradius = {}\n",
            i.name, i.center[0], i.center[1], i.radius
        ));
    }
    let path = layout.data.join("square.toml");
    crate::io::folder::write_result(&path, &text)?;
    Ok(path)
}

/// Fig. 5 and Table 1 through [`crate::study::field::execute`]: the square at phi = 0.24 and 0.54 (default window, ring of
/// trajectory starts and the default points A-D of `field`).
pub(crate) fn figure_5(
    layout: &Layout,
    res: &Resolution,
    out: &mut ReproduceOutput,
) -> anyhow::Result<()> {
    let config = square_config_path(layout)?;
    for rule in GeometryRule::ALL {
        for phi in [0.24, 0.54] {
            let name = format!("fig5-field-phi{phi}-{}", rule.name());
            // The frames rule costs about 100 times the normal rule per force (an angular average of chord
            // constructions): a coarser grid keeps `reproduce` within its time.
            let nodes = if rule == GeometryRule::Frames {
                (res.field_grid / 4).max(8)
            } else {
                res.field_grid
            };
            let mut args = FieldSettings {
                config: config.clone(),
                test_radius: TEST_RADIUS,
                exclusion_factor: EXCLUSION_FACTOR,
                grid: Some(GridSize {
                    nx: nodes,
                    ny: nodes,
                }),
                out: Some(layout.data.join(&name)),
                plot: layout.figure_files(&name),
                ..Default::default()
            };
            args.model.phi = Some(phi);
            args.model.switches.geometry = Some(rule);
            if res.field_grid < 40 {
                args.seeds = 3;
            } else if rule == GeometryRule::Frames {
                args.seeds = 5;
            }
            let f = field::execute(&args)?;
            out.files.extend(f.files.iter().cloned());
            let count =
                |kind: EquilibriumKind| f.map.equilibria.iter().filter(|e| e.kind == kind).count();
            let largest = f
                .map
                .forces
                .iter()
                .flatten()
                .flatten()
                .map(|v| v[0].hypot(v[1]))
                .fold(0.0, f64::max);
            out.summary.push(row(
                &format!(
                    "Fig. 5 ({}, {} rule): force field of the square at phi = {phi}",
                    if phi < 0.3 { "left" } else { "right" },
                    rule.name()
                ),
                if phi < 0.3 {
                    "entirely repulsive; fewer equilibrium points"
                } else {
                    "attractive subdomains around the fixed intruders; more equilibrium points"
                },
                format!(
                    "attractive fraction {:.3}, near-zero fraction {:.3} (|F| < 1e-3 median); equilibria: {} stable, {} unstable, {} saddle, {} degenerate; max |F| = {:.2} [0.01 T_0/r]",
                    f.map.attractive_fraction,
                    f.map.near_zero_fraction(),
                    count(EquilibriumKind::Stable),
                    count(EquilibriumKind::Unstable),
                    count(EquilibriumKind::Saddle),
                    count(EquilibriumKind::Degenerate),
                    CENTI * largest
                ),
            ));
        }
    }
    table1::write_table_1(layout, out)
}
