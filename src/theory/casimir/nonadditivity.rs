//! Nonadditivity of the fluctuation-induced forces (SSW12 Fig. 3; docs/theory.md sections 6.5 and 8).
//!
//! The force on a target intruder in the full configuration is compared with the vector sum of its pair forces,
//! each pair (target plus one partner) computed alone in the same box, as SSW12 does. The deviation is
//! ```text
//! e = | sum_j F_{target,j} - F_{target,all} | / | F_{target,first} |
//! ```
//! with `first` the first partner in input order; for the triple on the x axis this is SSW12's
//! `e = |F_AB + F_AC - F_A,BC| / |F_AB|` (Fig. 3c).

use super::PressureTable;
use crate::error::{Error, Result};
use crate::geometry::chords::Axis;
use crate::geometry::{Configuration, Intruder};

/// The pair force of the target with one partner alone (T_0/r, Cartesian, on the target).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PairContribution {
    /// The partner's name.
    pub partner: String,
    /// `(F_x, F_y)` on the target with only this partner present.
    pub force: [f64; 2],
}

/// Full force against the sum of the pair forces, for one target intruder.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Nonadditivity {
    /// The target's name.
    pub target: String,
    /// `(F_x, F_y)` on the target in the full configuration (T_0/r).
    pub full: [f64; 2],
    /// The pair forces, partners in input order.
    pub pairs: Vec<PairContribution>,
    /// Vector sum of the pair forces (T_0/r).
    pub pair_sum: [f64; 2],
    /// `e = |pair_sum - full| / |first pair force|` (dimensionless); NaN if the first pair force is exactly zero.
    pub deviation: f64,
}

/// The configuration holding only the intruders `keep` of `configuration` (same box, same positions).
///
/// # Errors
/// An index out of range (a subset of a validated configuration is otherwise valid).
pub fn sub_configuration(configuration: &Configuration, keep: &[usize]) -> Result<Configuration> {
    let intruders = configuration.intruders();
    let mut chosen = Vec::with_capacity(keep.len());
    for &i in keep {
        let intruder = intruders.get(i).ok_or_else(|| {
            Error::out_of_range(
                "intruder index",
                i as f64,
                format!("0 <= index < {}", intruders.len()),
            )
        })?;
        chosen.push(intruder.clone());
    }
    // The full configuration already passed the surface-gap check; repeat only the overlap checks.
    Configuration::new(configuration.box_side(), chosen, 0.0)
}

/// Compare the force on `target` (an index) with the sum of its pair forces.
///
/// # Errors
/// `target` out of range, a configuration with fewer than two intruders, or a box the table was not built for.
pub fn nonadditivity(
    table: &PressureTable,
    configuration: &Configuration,
    target: usize,
) -> Result<Nonadditivity> {
    let intruders = configuration.intruders();
    if intruders.len() < 2 {
        return Err(Error::invalid(
            "configuration",
            "nonadditivity needs at least two intruders",
        ));
    }
    let full = table.force_on(configuration, target)?;
    let mut pairs = Vec::with_capacity(intruders.len() - 1);
    let mut pair_sum = [0.0; 2];
    for (j, partner) in intruders.iter().enumerate() {
        if j == target {
            continue;
        }
        let pair = sub_configuration(configuration, &[target, j])?;
        let force = table.force_on(&pair, 0)?;
        pair_sum[0] += force[0];
        pair_sum[1] += force[1];
        pairs.push(PairContribution {
            partner: partner.name.clone(),
            force,
        });
    }
    let first = pairs[0].force[0].hypot(pairs[0].force[1]);
    let difference = (pair_sum[0] - full[0]).hypot(pair_sum[1] - full[1]);
    let deviation = if first > 0.0 {
        difference / first
    } else {
        f64::NAN
    };
    Ok(Nonadditivity {
        target: intruders[target].name.clone(),
        full,
        pairs,
        pair_sum,
        deviation,
    })
}

/// Move intruder `moved` to each coordinate of `positions` along `axis` (wrapped into the box) and compute the
/// [`nonadditivity`] of `target` at each: SSW12 Fig. 3c sweeps `x_C`.
///
/// # Errors
/// A position that makes the configuration invalid (overlap, narrow gap; the message names the position), or as
/// [`nonadditivity`].
pub fn sweep_position(
    table: &PressureTable,
    configuration: &Configuration,
    target: usize,
    moved: usize,
    axis: Axis,
    positions: &[f64],
    small_disk_radius: f64,
) -> Result<Vec<(f64, Nonadditivity)>> {
    if moved >= configuration.intruders().len() || moved == target {
        return Err(Error::invalid(
            "sweep",
            "the swept intruder must exist and differ from the target",
        ));
    }
    let box_side = configuration.box_side();
    positions
        .iter()
        .map(|&position| {
            let mut intruders: Vec<Intruder> = configuration.intruders().to_vec();
            intruders[moved].center[axis.along()] = position.rem_euclid(box_side);
            let moved_config =
                Configuration::new(box_side, intruders, small_disk_radius).map_err(|e| {
                    Error::Geometry(format!(
                        "sweep position {position} of intruder {}: {e}",
                        configuration.intruders()[moved].name
                    ))
                })?;
            Ok((position, nonadditivity(table, &moved_config, target)?))
        })
        .collect()
}

/// One point of the chain sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainPoint {
    /// Number of intruders in the chain.
    pub count: usize,
    /// Force on the end intruder (the leftmost, index 0) in the full chain (T_0/r).
    pub force: [f64; 2],
    /// Sum of its pair forces with each other chain member alone (T_0/r).
    pub pair_sum: [f64; 2],
}

/// A chain of `count` intruders of radius `radius` along x at centre spacing `spacing`, centred in the box of side
/// `box_side`, on the line `y = L/2`, named A, B, ... from the left.
///
/// # Errors
/// As [`Configuration::new`] (e.g. a chain longer than the box).
pub fn chain(
    count: usize,
    spacing: f64,
    radius: f64,
    box_side: f64,
    small_disk_radius: f64,
) -> Result<Configuration> {
    let centre = box_side / 2.0;
    let intruders = (0..count)
        .map(|i| {
            Intruder::new(
                crate::geometry::default_name(i),
                centre + (i as f64 - (count as f64 - 1.0) / 2.0) * spacing,
                centre,
                radius,
            )
        })
        .collect();
    Configuration::new(box_side, intruders, small_disk_radius)
}

/// The force on the end intruder of chains of `2..=max_count` intruders against its pairwise sum (SSW12's chain
/// of Fig. 4 style; docs/theory.md section 6.5).
///
/// # Errors
/// As [`chain`] and [`nonadditivity`].
pub fn chain_forces(
    table: &PressureTable,
    max_count: usize,
    spacing: f64,
    radius: f64,
    small_disk_radius: f64,
) -> Result<Vec<ChainPoint>> {
    (2..=max_count)
        .map(|count| {
            let configuration = chain(count, spacing, radius, table.box_side(), small_disk_radius)?;
            let report = nonadditivity(table, &configuration, 0)?;
            Ok(ChainPoint {
                count,
                force: report.full,
                pair_sum: report.pair_sum,
            })
        })
        .collect()
}
