//! Initial states: non-overlapping random placement and Maxwellian velocities.
//!
//! # Placement
//! * `phi <= 0.40`: random sequential insertion with a cell grid (uniform trial positions, rejected if they
//!   overlap a placed disk or an intruder), at most `200 N` trials.
//! * above 0.40, or if insertion runs out of trials: a triangular lattice commensurate with the periodic box,
//!   with the largest spacing `a >= 2r` that leaves at least `N` sites at distance `>= R + r` from every
//!   intruder; `N` sites are drawn at random and each is jittered uniformly within a disk of radius
//!   `(a - 2r)/2`, so no two disks overlap. The lattice melts during the warm-up (the fluid branch ends near
//!   `phi = 0.70`).
//! * `phi` above [`MAX_PLACEMENT_PACKING`] is refused, and so is a lattice that cannot hold `N` disks.

use crate::error::{Error, Result};
use crate::geometry::{minimum_image, Configuration};
use rand::RngExt;
use rand_distr::StandardNormal;

/// Largest packing fraction (over the free area) for which initial placement is attempted.
pub const MAX_PLACEMENT_PACKING: f64 = 0.80;

/// Packing fraction above which the lattice is used directly.
const INSERTION_LIMIT: f64 = 0.40;

fn clear_of_intruders(p: [f64; 2], configuration: &Configuration, radius: f64) -> bool {
    let l = configuration.box_side();
    configuration.intruders().iter().all(|k| {
        let dx = minimum_image(p[0] - k.center[0], l);
        let dy = minimum_image(p[1] - k.center[1], l);
        let contact = k.radius + radius;
        dx * dx + dy * dy >= contact * contact
    })
}

/// Whether the initial placement can reach `packing_fraction` (at most [`MAX_PLACEMENT_PACKING`]).
///
/// # Errors
/// [`Error::OutOfRange`] naming `phi`.
pub fn check_placement(packing_fraction: f64) -> Result<()> {
    if packing_fraction > MAX_PLACEMENT_PACKING {
        return Err(Error::out_of_range(
            "phi",
            packing_fraction,
            format!(
                "phi <= {MAX_PLACEMENT_PACKING} for the MD initial placement (free-area packing fraction; \
                 hard disks crystallise above about 0.70)"
            ),
        ));
    }
    Ok(())
}

/// Place `count` disks of radius `radius` without overlaps (see the module docs).
///
/// # Errors
/// [`Error::OutOfRange`] for `packing_fraction > MAX_PLACEMENT_PACKING`, [`Error::InvalidParameter`] naming
/// `phi` if the lattice cannot hold the disks.
pub fn place_disks<R: rand::Rng>(
    count: usize,
    radius: f64,
    packing_fraction: f64,
    configuration: &Configuration,
    rng: &mut R,
) -> Result<Vec<[f64; 2]>> {
    check_placement(packing_fraction)?;
    if packing_fraction <= INSERTION_LIMIT {
        if let Some(p) = random_insertion(count, radius, configuration, rng) {
            return Ok(p);
        }
    }
    lattice(count, radius, packing_fraction, configuration, rng)
}

fn random_insertion<R: rand::Rng>(
    count: usize,
    radius: f64,
    configuration: &Configuration,
    rng: &mut R,
) -> Option<Vec<[f64; 2]>> {
    let l = configuration.box_side();
    let contact = 2.0 * radius;
    let per_side = ((l / contact).floor() as usize).max(1);
    let width = l / per_side as f64;
    let mut cells: Vec<Vec<u32>> = vec![Vec::new(); per_side * per_side];
    let mut placed: Vec<[f64; 2]> = Vec::with_capacity(count);
    let reach = if per_side >= 3 { 1 } else { 0 };
    let mut trials = 0usize;
    let max_trials = 200 * count + 1000;
    while placed.len() < count {
        trials += 1;
        if trials > max_trials {
            return None;
        }
        let p = [rng.random::<f64>() * l, rng.random::<f64>() * l];
        if !clear_of_intruders(p, configuration, radius) {
            continue;
        }
        let cx = ((p[0] / width) as usize).min(per_side - 1);
        let cy = ((p[1] / width) as usize).min(per_side - 1);
        let mut free = true;
        'search: for oy in -reach..=reach {
            for ox in -reach..=reach {
                let nx = (cx as i64 + ox).rem_euclid(per_side as i64) as usize;
                let ny = (cy as i64 + oy).rem_euclid(per_side as i64) as usize;
                let candidates: &[u32] = if reach == 0 {
                    &[]
                } else {
                    &cells[ny * per_side + nx]
                };
                for &j in candidates {
                    let q = placed[j as usize];
                    let dx = minimum_image(p[0] - q[0], l);
                    let dy = minimum_image(p[1] - q[1], l);
                    if dx * dx + dy * dy < contact * contact {
                        free = false;
                        break 'search;
                    }
                }
            }
        }
        if reach == 0 {
            free = placed.iter().all(|q| {
                let dx = minimum_image(p[0] - q[0], l);
                let dy = minimum_image(p[1] - q[1], l);
                dx * dx + dy * dy >= contact * contact
            });
        }
        if free {
            cells[cy * per_side + cx].push(placed.len() as u32);
            placed.push(p);
        }
    }
    Some(placed)
}

fn lattice<R: rand::Rng>(
    count: usize,
    radius: f64,
    packing_fraction: f64,
    configuration: &Configuration,
    rng: &mut R,
) -> Result<Vec<[f64; 2]>> {
    let l = configuration.box_side();
    let contact = 2.0 * radius;
    let first = ((l / (2.0 * contact)).floor() as usize).max(1);
    let last = (l / contact).floor() as usize;
    for columns in first..=last {
        let ax = l / columns as f64;
        // Even row count so that the staggered rows close periodically; row spacing >= ax sqrt(3)/2.
        let mut rows = (l / (ax * 3f64.sqrt() / 2.0)).floor() as usize;
        rows -= rows % 2;
        if rows < 2 {
            continue;
        }
        let ay = l / rows as f64;
        let spacing = ax.min((0.25 * ax * ax + ay * ay).sqrt());
        if spacing < contact {
            break;
        }
        let mut sites = Vec::new();
        for row in 0..rows {
            let offset = if row % 2 == 1 { 0.5 * ax } else { 0.0 };
            for column in 0..columns {
                let p = [
                    (column as f64 * ax + offset + 0.25 * ax) % l,
                    (row as f64 + 0.5) * ay,
                ];
                if clear_of_intruders(p, configuration, radius) {
                    sites.push(p);
                }
            }
        }
        if sites.len() < count {
            continue;
        }
        // Partial Fisher-Yates: the first `count` sites, uniformly drawn.
        for k in 0..count {
            let pick = rng.random_range(k..sites.len());
            sites.swap(k, pick);
        }
        sites.truncate(count);
        let jitter = 0.5 * (spacing - contact) * 0.999;
        for p in sites.iter_mut() {
            // Uniform in a disk of radius `jitter`, and still clear of the intruders.
            for _ in 0..8 {
                let rho = jitter * rng.random::<f64>().sqrt();
                let angle = std::f64::consts::TAU * rng.random::<f64>();
                let q = [
                    (p[0] + rho * angle.cos()).rem_euclid(l),
                    (p[1] + rho * angle.sin()).rem_euclid(l),
                ];
                if clear_of_intruders(q, configuration, radius) && q[0] < l && q[1] < l {
                    *p = q;
                    break;
                }
            }
        }
        return Ok(sites);
    }
    Err(Error::invalid(
        "phi",
        format!(
            "cannot place {count} disks at phi = {packing_fraction} (free-area packing fraction) in a box of side \
             {l} with these intruders: no triangular lattice with spacing >= 2 r has enough sites"
        ),
    ))
}

/// Maxwellian velocities at temperature `temperature` (per component variance `T/m`), with the total momentum
/// removed and then rescaled so that the kinetic temperature `sum m v^2 / (2 N)` equals `temperature` exactly.
pub fn maxwellian_velocities<R: rand::Rng>(
    count: usize,
    temperature: f64,
    mass: f64,
    rng: &mut R,
) -> Vec<[f64; 2]> {
    let scale = (temperature / mass).sqrt();
    let mut v: Vec<[f64; 2]> = (0..count)
        .map(|_| {
            let a: f64 = rng.sample(StandardNormal);
            let b: f64 = rng.sample(StandardNormal);
            [scale * a, scale * b]
        })
        .collect();
    if count > 1 {
        let mean = [
            v.iter().map(|u| u[0]).sum::<f64>() / count as f64,
            v.iter().map(|u| u[1]).sum::<f64>() / count as f64,
        ];
        for u in v.iter_mut() {
            u[0] -= mean[0];
            u[1] -= mean[1];
        }
        let kinetic: f64 = v
            .iter()
            .map(|u| 0.5 * mass * (u[0] * u[0] + u[1] * u[1]))
            .sum();
        let current = kinetic / count as f64;
        if current > 0.0 {
            let f = (temperature / current).sqrt();
            for u in v.iter_mut() {
                u[0] *= f;
                u[1] *= f;
            }
        }
    }
    v
}
