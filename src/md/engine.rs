//! The event loop: disks with delayed states, the cell list, intruders as obstacles, kicks, and the one-event-
//! per-disk queue with lazy invalidation.
//!
//! # Invariants (checked by [`Engine::validate_state`])
//! * Every disk carries its own time `t_i`; its position at time `t` is `r_i + v_i (t - t_i)`. A disk is
//!   streamed only when it takes part in an event or at a global synchronisation.
//! * Every disk is a member of exactly one cell, the one holding its current position (up to rounding); it
//!   leaves it by a cell-crossing event, which wraps the position at the box edge. Crossings do not change the
//!   trajectory, so they do not bump the disk's counter.
//! * Every disk has exactly one event in the queue: the earliest of its cell crossing, its own kick, an
//!   intruder collision and a collision with a disk of the 3x3 stencil of cells. A disk event remembers the
//!   partner's counter; if the partner changed velocity since, the event is stale and the disk is re-predicted
//!   when it comes up (no deletion).

use super::collision;
use super::initial;
use super::prediction::{contact_time, contact_time_branchless, contact_time_two, slab_exit_times};
use super::scheduler::{QueueKind, Scheduler};
use super::{KickSchedule, MdSettings};
use crate::error::{Error, Result};
use crate::geometry::{minimum_image, Configuration};
use crate::state_point::StatePoint;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// "Never" as a finite number (infinity does not survive JSON checkpoints).
pub const NEVER: f64 = f64::MAX;

const NO_PARTNER: u32 = u32::MAX;

/// Member slots per cell for the fast stencil gather (a cell is then `[count, 7 slots]`, 32 bytes).
const FAST_CAPACITY: usize = 7;
/// Members copied per cell by the fast gather: a square cell narrower than `2 sqrt(2) r` holds at most 4
/// non-overlapping centres; a cell found fuller (rounding) sends the prediction to the general path.
const GATHER_PER_CELL: usize = 4;
/// Gather buffer: 9 cells of `GATHER_PER_CELL` members.
const GATHER: usize = 9 * GATHER_PER_CELL;

/// One small disk with its delayed state.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[repr(align(64))]
pub struct Disk {
    /// Position x at the disk's own time (length).
    pub x: f64,
    /// Position y at the disk's own time (length).
    pub y: f64,
    /// Velocity x (length/time).
    pub vx: f64,
    /// Velocity y (length/time).
    pub vy: f64,
    /// The disk's own time (time).
    pub time: f64,
    /// Time of the disk's last collision (for the collapse guard).
    pub last_collision: f64,
    /// Time of the disk's next own kick (per-disk schedule).
    pub next_kick: f64,
    /// Number of velocity changes so far (lazy event invalidation).
    pub counter: u32,
    /// Cell column.
    pub cell_x: u16,
    /// Cell row.
    pub cell_y: u16,
}

/// Kinds of per-disk event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum EventKind {
    /// Collision with another disk (`partner`).
    Disk,
    /// Collision with intruder `partner`.
    Intruder,
    /// Leaving the cell through an x face.
    CrossX,
    /// Leaving the cell through a y face.
    CrossY,
    /// The disk's own (paired) kick.
    Kick,
    /// Nothing ever happens (a disk at rest).
    Idle,
}

/// A predicted event of one disk.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Event {
    /// Absolute time (time).
    pub time: f64,
    /// What happens.
    pub kind: EventKind,
    /// The partner disk or intruder index.
    pub partner: u32,
    /// The partner disk's counter at prediction time.
    pub partner_counter: u32,
    /// The earliest disk-disk collision found by the last stencil scan (absolute time, [`NEVER`] if none),
    /// kept when another event (a cell crossing) comes first, so that a crossing only scans the new cells.
    pub candidate_time: f64,
    /// Partner of the candidate collision.
    pub candidate_partner: u32,
    /// Counter of the candidate partner at prediction time.
    pub candidate_counter: u32,
}

/// The cell list: a square grid of cells at least one diameter wide, each with a fixed-capacity member list,
/// and the intruders registered as obstacles in every cell whose disks can reach them.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Grid {
    per_side: usize,
    /// Cell boundaries, `bounds[k] = k w`, with `bounds[per_side] = L` exactly.
    bounds: Vec<f64>,
    capacity: usize,
    /// Per cell: the member count, then `capacity` slots.
    members: Vec<u32>,
    obstacle_start: Vec<u32>,
    obstacles: Vec<u32>,
}

impl Grid {
    fn new(
        box_side: f64,
        min_width: f64,
        disk_radius: f64,
        intruders: &[Obstacle],
    ) -> Result<Self> {
        let per_side = (box_side / min_width).floor() as usize;
        if per_side < 3 {
            // Either length can be the one to change: name both.
            return Err(Error::invalid(
                "box_side / cell_width",
                format!(
                    "the box (side {}) must hold at least 3 cells of width {} per side (L >= 3 cell widths: \
                     cell_width <= {})",
                    crate::error::show_value(box_side),
                    crate::error::show_value(min_width),
                    crate::error::show_value(box_side / 3.0)
                ),
            ));
        }
        if per_side > 1 << 15 {
            return Err(Error::out_of_range(
                "box_side",
                box_side,
                "at most 32768 cells per side",
            ));
        }
        let width = box_side / per_side as f64;
        let sub = (width / (std::f64::consts::SQRT_2 * disk_radius) + 1e-9).ceil();
        let slots =
            (per_side * per_side) as f64 * ((sub * sub + 2.0).max(FAST_CAPACITY as f64) + 2.0);
        check_memory(
            "box_side",
            &format!(
                "box_side = {} gives a cell list of {per_side} x {per_side} cells, which",
                crate::error::show_value(box_side)
            ),
            slots * 4.0,
        )?;
        let mut bounds: Vec<f64> = (0..=per_side).map(|k| k as f64 * width).collect();
        bounds[per_side] = box_side;
        // Pigeonhole: sub-squares of side < sqrt(2) r hold at most one centre; margin for rounding.
        let sub = (width / (std::f64::consts::SQRT_2 * disk_radius) + 1e-9).ceil() as usize;
        // At least FAST_CAPACITY, so that cells up to 2 sqrt(2) r wide use the fixed-stride gather of
        // `predict_scan` (one cell = 8 u32 = 32 bytes).
        let capacity = (sub * sub + 2).max(FAST_CAPACITY);
        let cells = per_side * per_side;
        let mut obstacle_start = Vec::with_capacity(cells + 1);
        let mut obstacles = Vec::new();
        for c in 0..cells {
            obstacle_start.push(obstacles.len() as u32);
            let (cx, cy) = (c % per_side, c / per_side);
            for (k, o) in intruders.iter().enumerate() {
                // Distance from the intruder centre to the cell rectangle (minimum image), against R + r.
                let mid = [
                    0.5 * (bounds[cx] + bounds[cx + 1]),
                    0.5 * (bounds[cy] + bounds[cy + 1]),
                ];
                let dx =
                    (minimum_image(o.center[0] - mid[0], box_side).abs() - 0.5 * width).max(0.0);
                let dy =
                    (minimum_image(o.center[1] - mid[1], box_side).abs() - 0.5 * width).max(0.0);
                let reach = o.contact + 1e-9 * box_side;
                if dx * dx + dy * dy <= reach * reach {
                    obstacles.push(k as u32);
                }
            }
        }
        obstacle_start.push(obstacles.len() as u32);
        Ok(Grid {
            per_side,
            bounds,
            capacity,
            members: vec![0; cells * (capacity + 1)],
            obstacle_start,
            obstacles,
        })
    }

    fn cell_of(&self, x: f64, y: f64) -> usize {
        let w = self.bounds[1];
        let cx = ((x / w) as usize).min(self.per_side - 1);
        let cy = ((y / w) as usize).min(self.per_side - 1);
        cy * self.per_side + cx
    }

    #[inline(always)]
    fn insert(&mut self, cell: usize, disk: u32) {
        let base = cell * (self.capacity + 1);
        let n = self.members[base] as usize;
        assert!(
            n < self.capacity,
            "cell list overflow (capacity {}): disks overlap, an engine bug",
            self.capacity
        );
        self.members[base + 1 + n] = disk;
        self.members[base] += 1;
    }

    #[inline(always)]
    fn remove(&mut self, cell: usize, disk: u32) {
        let base = cell * (self.capacity + 1);
        let n = self.members[base] as usize;
        let list = &mut self.members[base + 1..base + 1 + n];
        // Invariant: a disk is listed in the cell it records (kept by every move; checked for a restored state
        // by `check_restored`, which refuses a cell list that does not list every disk in its own cell).
        let at = list
            .iter()
            .position(|&m| m == disk)
            .expect("disk is a member of its cell");
        list[at] = list[n - 1];
        self.members[base] -= 1;
    }

    #[inline(always)]
    fn members(&self, cell: usize) -> &[u32] {
        let base = cell * (self.capacity + 1);
        let n = self.members[base] as usize;
        &self.members[base + 1..base + 1 + n]
    }

    fn clear(&mut self) {
        let stride = self.capacity + 1;
        for c in self.members.chunks_exact_mut(stride) {
            c[0] = 0;
        }
    }
}

/// [`minimum_image`] for a difference of two coordinates of the box (`|d| < 3L/2`, which holds for disks and
/// intruders, whose coordinates stay within rounding of `[0, L)`), without the `floor` call: one shift by
/// `-L`, `0` or `+L` chosen by comparisons (selects, no branches). The same value as [`minimum_image`] except
/// when `d` is within rounding of `+-L/2`, where either image is as near.
#[inline(always)]
fn near_image(d: f64, box_side: f64) -> f64 {
    let half = 0.5 * box_side;
    let up = (d >= half) as u8 as f64;
    let down = (d < -half) as u8 as f64;
    d - box_side * up + box_side * down
}

/// Scratch space of [`Engine::rebuild_events`]: the disks copied cell by cell (row-major), the stencil pairs
/// to test, and the earliest collision found so far for each copy. Kept between rebuilds for its allocations.
#[derive(Debug, Clone, Default)]
struct RebuildBuffer {
    /// `start[c]..start[c + 1]`: the copies of the members of cell `c`.
    start: Vec<u32>,
    /// Disk index of each copy.
    id: Vec<u32>,
    /// Cell of each copy.
    cell: Vec<u32>,
    /// Whether that cell is at the edge (its forward stencil wraps around the box).
    edge: Vec<bool>,
    /// Position and velocity of each copy, `[x, y, vx, vy]`, plus one padding copy at rest at the origin.
    state: Vec<[f64; 4]>,
    /// Counter of each copy's disk.
    counter: Vec<u32>,
    /// Earliest contact found for each copy: relative time ([`NEVER`] if none) and partner copy
    /// ([`NO_PARTNER`] if none); one more for the padding copy.
    best: Vec<(f64, u32)>,
    /// Pairs of copies to test, filled ahead in fixed-length strides.
    pairs: Vec<[u32; 2]>,
    /// Contact time of each listed pair.
    contact_times: Vec<f64>,
    /// The new event time of every disk, in disk order (input of the queue rebuild).
    times: Vec<f64>,
}

/// Longest run of partners listed at once by [`Engine::rebuild_events`] for the rest of a disk's own cell
/// and the next cell of its row (at most 3 + 4 disks in cells narrower than `2 sqrt(2) r`).
const RUN_SAME_ROW: usize = 8;
/// Longest run listed at once for the three cells above (at most 3 x 4 disks).
const RUN_ABOVE: usize = 12;

impl RebuildBuffer {
    /// Copy the (synchronised) disks in cell order.
    fn fill(&mut self, grid: &Grid, disks: &[Disk]) {
        let n = grid.per_side;
        let count = disks.len();
        self.start.resize(n * n + 1, 0);
        // Written by index into sized slices (pushes keep reloading and storing the lengths).
        self.id.resize(count, 0);
        self.cell.resize(count, 0);
        self.edge.resize(count, false);
        self.state.resize(count + 1, [0.0; 4]);
        self.counter.resize(count, 0);
        let (id, cell, edge) = (&mut self.id[..], &mut self.cell[..], &mut self.edge[..]);
        let (state, counter) = (&mut self.state[..count], &mut self.counter[..]);
        let start = &mut self.start[..];
        let mut k = 0usize;
        for cy in 0..n {
            for cx in 0..n {
                let c = cy * n + cx;
                let at_edge = cx == 0 || cx + 1 == n || cy + 1 == n;
                start[c] = k as u32;
                for &i in grid.members(c) {
                    let d = &disks[i as usize];
                    id[k] = i;
                    cell[k] = c as u32;
                    edge[k] = at_edge;
                    state[k] = [d.x, d.y, d.vx, d.vy];
                    counter[k] = d.counter;
                    k += 1;
                }
            }
        }
        start[n * n] = k as u32;
        debug_assert_eq!(k, count);
        self.state[count] = [0.0; 4];
        self.best.clear();
        self.best.resize(count + 1, (NEVER, NO_PARTNER));
    }

    /// Test copy `p` against the copies `a..b` (shifted by `(sx, sy)`) directly, keeping the earliest contact
    /// of `p` and of each partner (ties keep the earlier find).
    fn test_run(&mut self, p: usize, a: usize, b: usize, sx: f64, sy: f64, contact: f64) {
        let [x, y, vx, vy] = self.state[p];
        let (x, y) = (x - sx, y - sy);
        for q in a..b {
            let [qx, qy, qvx, qvy] = self.state[q];
            let s = contact_time_branchless([qx - x, qy - y], [qvx - vx, qvy - vy], contact);
            offer(&mut self.best, p, q, s);
        }
    }

    /// Test the listed pairs `0..m` (unshifted): first all contact times, two at a time in one long loop
    /// (the square roots and divisions of successive pairs overlap), then the earliest per copy in list
    /// order. A padding pair of the padding copy with itself, never in contact, evens the count.
    fn test_pairs(&mut self, m: usize, contact: f64) {
        let pad = self.id.len() as u32;
        self.pairs[m] = [pad, pad];
        if self.contact_times.len() < m + 2 {
            self.contact_times.resize(m + 2, NEVER);
        }
        let state = &self.state;
        for (two, out) in self.pairs[..m + 1]
            .chunks_exact(2)
            .zip(self.contact_times.chunks_exact_mut(2))
        {
            let ([p0, q0], [p1, q1]) = (two[0], two[1]);
            let (a0, b0) = (state[p0 as usize], state[q0 as usize]);
            let (a1, b1) = (state[p1 as usize], state[q1 as usize]);
            let s = contact_time_two(
                [b0[0] - a0[0], b1[0] - a1[0]],
                [b0[1] - a0[1], b1[1] - a1[1]],
                [b0[2] - a0[2], b1[2] - a1[2]],
                [b0[3] - a0[3], b1[3] - a1[3]],
                contact,
            );
            out.copy_from_slice(&s);
        }
        for (&[p, q], &s) in self.pairs[..m].iter().zip(&self.contact_times) {
            offer(&mut self.best, p as usize, q as usize, s);
        }
    }
}

/// Record contact time `s` of copies `p` and `q` as the earliest of each where it is strictly earlier than
/// what they hold (selects, not branches: whether a pair is the earliest is a coin toss).
#[inline(always)]
fn offer(best: &mut [(f64, u32)], p: usize, q: usize, s: f64) {
    let better = s < best[p].0;
    best[p] = if better { (s, q as u32) } else { best[p] };
    let better = s < best[q].0;
    best[q] = if better { (s, p as u32) } else { best[q] };
}

/// An intruder as the engine sees it.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct Obstacle {
    center: [f64; 2],
    /// `R + r`.
    contact: f64,
}

/// Event counts since the start.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct EngineCounters {
    /// Disk-disk collisions.
    pub disk_collisions: u64,
    /// Disk-intruder collisions.
    pub intruder_collisions: u64,
    /// Cell crossings.
    pub cell_crossings: u64,
    /// Kick events (per-disk: one per kicked pair; global: one per kicked disk).
    pub kicks: u64,
    /// Stale events met and re-predicted.
    pub stale_events: u64,
    /// Collisions made elastic by the collapse guard.
    pub guard_firings: u64,
}

/// The event-driven engine. See the module docs for the invariants and [`crate::md`] for the model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Engine {
    box_side: f64,
    disk_radius: f64,
    disk_mass: f64,
    contact: f64,
    restitution: f64,
    wall_restitution: f64,
    collapse_time: f64,
    schedule: KickSchedule,
    /// Driving strength `xi`; zero switches the driving off.
    driving_strength: f64,
    /// Kicks received per disk per unit time, `lambda`.
    kick_rate: f64,
    next_global_kick: f64,
    intruders: Vec<Obstacle>,
    time: f64,
    disks: Vec<Disk>,
    events: Vec<Event>,
    queue: Scheduler,
    queue_kind: QueueKind,
    grid: Grid,
    rng: Xoshiro256PlusPlus,
    counters: EngineCounters,
    /// Cumulative momentum given to each intruder by disk collisions (mass length/time).
    intruder_impulse: Vec<[f64; 2]>,
    /// Cumulative `sum |r_ij| J_ij` over disk-disk collisions (virial, mass length^2/time).
    virial: f64,
    /// Disk-disk collision count at which the disks are next re-sorted by cell.
    next_resort: u64,
    /// Scratch space of the full re-prediction (not part of the state).
    #[serde(skip)]
    rebuild_buffer: RebuildBuffer,
    /// Scratch space of the global kick (not part of the state).
    #[serde(skip)]
    kick_buffer: Vec<[f64; 2]>,
}

/// Memory per disk of a state (disk, event, queue entries, cell slots, scratch of the re-prediction and of the
/// initial placement), generously rounded up.
const BYTES_PER_DISK: f64 = 1024.0;

/// The memory this machine can give (`MemAvailable`), or 8 GiB where it cannot be read.
fn available_memory() -> f64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|m| {
            m.lines()
                .find_map(|l| l.strip_prefix("MemAvailable:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        })
        .map(|kb| kb * 1024.0)
        .unwrap_or(8.0 * (1u64 << 30) as f64)
}

/// The memory (bytes) a state of `disks` disks needs, generously rounded up.
pub fn memory_for_disks(disks: f64) -> f64 {
    disks * BYTES_PER_DISK
}

/// Refuse a state needing `bytes` beyond the available memory, naming the parameter `name` that sets the size;
/// `what` says what it sets (`"box_side = 1e5 with phi = 0.3 and r = 1 gives 3e9 disks, which"`).
///
/// # Errors
/// [`Error::InvalidParameter`] naming `name`, with the memory needed and available.
pub fn check_memory(name: &str, what: &str, bytes: f64) -> Result<()> {
    let available = available_memory();
    if bytes.is_nan() || bytes > available {
        return Err(Error::invalid(
            name,
            format!(
                "{what} would need about {:.3} GiB of memory, more than the {:.2} GiB available",
                bytes / (1u64 << 30) as f64,
                available / (1u64 << 30) as f64
            ),
        ));
    }
    Ok(())
}

/// Re-sort the disks by cell every this many disk-disk collisions per disk (keeps the stencil in cache; the
/// cost, one re-prediction of every disk, is below 1 % of the run).
const RESORT_COLLISIONS_PER_DISK: u64 = 20;

impl Engine {
    /// Set up a state: `N = round(phi A_free / (pi r^2))` disks placed without overlap, Maxwellian velocities
    /// at `T_0`, zero total momentum, all events predicted.
    ///
    /// # Errors
    /// Invalid settings, a state point giving no disks, a box too small for three cells, or a packing fraction
    /// too high to place the disks.
    pub fn new(
        point: &StatePoint,
        configuration: &Configuration,
        settings: &MdSettings,
        seed: u64,
    ) -> Result<Self> {
        settings.validate()?;
        let radius = point.disk_radius();
        let phi = point.packing_fraction();
        let area_per_disk = std::f64::consts::PI * radius * radius;
        let exact = (phi * configuration.free_area() / area_per_disk).round();
        // The system's size is set by the box (with phi and r): a count beyond the engine's index range or the
        // memory is refused naming box_side, with the count and the memory it would need.
        let sized = format!(
            "box_side = {} with phi = {phi} and r = {radius} gives {} disks",
            crate::error::show_value(configuration.box_side()),
            if exact.is_finite() {
                crate::error::show_value(exact)
            } else {
                "more than 1e308".into()
            }
        );
        if exact.is_nan() || exact >= (u32::MAX / 2) as f64 {
            let memory = if exact.is_finite() {
                format!(
                    ", which would need about {:.3e} GiB of memory",
                    memory_for_disks(exact) / (1u64 << 30) as f64
                )
            } else {
                String::new()
            };
            return Err(Error::invalid(
                "box_side",
                format!("{sized}{memory}; the engine holds fewer than 2^31 disks"),
            ));
        }
        let count = exact as usize;
        if count < 2 {
            return Err(Error::invalid(
                "phi",
                format!(
                    "phi = {phi} gives {count} disks in the free area {:.3}; at least 2 are needed",
                    configuration.free_area()
                ),
            ));
        }
        check_memory(
            "box_side",
            &format!("{sized}, which"),
            memory_for_disks(count as f64),
        )?;
        let temperature = point.mean_field_temperature();
        let omega = point.enskog_collision_frequency(temperature);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let positions = initial::place_disks(count, radius, phi, configuration, &mut rng)?;
        let velocities =
            initial::maxwellian_velocities(count, temperature, point.disk_mass(), &mut rng);
        let intruders: Vec<Obstacle> = configuration
            .intruders()
            .iter()
            .map(|k| Obstacle {
                center: k.center,
                contact: k.radius + radius,
            })
            .collect();
        let grid = Grid::new(
            configuration.box_side(),
            settings.cell_width * radius,
            radius,
            &intruders,
        )?;
        let xi = point.driving_strength();
        let kick_rate = settings.kick_rate * omega;
        let mut disks: Vec<Disk> = positions
            .iter()
            .zip(&velocities)
            .map(|(p, v)| Disk {
                x: p[0],
                y: p[1],
                vx: v[0],
                vy: v[1],
                time: 0.0,
                last_collision: -NEVER,
                next_kick: NEVER,
                counter: 0,
                cell_x: 0,
                cell_y: 0,
            })
            .collect();
        let driven = xi > 0.0;
        if driven && settings.schedule == KickSchedule::PerDisk {
            // Own kick events every 2/lambda, random phases.
            let period = 2.0 / kick_rate;
            for d in disks.iter_mut() {
                d.next_kick = period * rng.random::<f64>();
            }
        }
        let next_global_kick = if driven && settings.schedule == KickSchedule::Global {
            1.0 / kick_rate
        } else {
            NEVER
        };
        let mut engine = Engine {
            box_side: configuration.box_side(),
            disk_radius: radius,
            disk_mass: point.disk_mass(),
            contact: 2.0 * radius,
            restitution: point.restitution(),
            wall_restitution: settings.wall_restitution.unwrap_or(point.restitution()),
            collapse_time: settings.collapse_time / omega,
            schedule: settings.schedule,
            driving_strength: xi,
            kick_rate,
            next_global_kick,
            intruder_impulse: vec![[0.0; 2]; intruders.len()],
            intruders,
            time: 0.0,
            disks,
            events: Vec::new(),
            queue: Scheduler::default(),
            queue_kind: settings.queue,
            grid,
            rng,
            counters: EngineCounters::default(),
            virial: 0.0,
            next_resort: 0,
            rebuild_buffer: RebuildBuffer::default(),
            kick_buffer: Vec::new(),
        };
        engine.next_resort = RESORT_COLLISIONS_PER_DISK * engine.disks.len() as u64 / 2;
        engine.rebuild_cells();
        engine.rebuild_events();
        Ok(engine)
    }

    /// Switch the driving off (an undriven, e.g. elastic, run).
    pub fn disable_driving(&mut self) {
        self.driving_strength = 0.0;
        self.next_global_kick = NEVER;
        for d in self.disks.iter_mut() {
            d.next_kick = NEVER;
        }
        self.rebuild_events();
    }

    /// Number of disks `N`.
    pub fn disk_count(&self) -> usize {
        self.disks.len()
    }
    /// Current time (time unit `r sqrt(m/T_0)`).
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Event counts.
    pub fn counters(&self) -> EngineCounters {
        self.counters
    }
    /// Box side `L`.
    pub fn box_side(&self) -> f64 {
        self.box_side
    }
    /// Disk mass.
    pub fn disk_mass(&self) -> f64 {
        self.disk_mass
    }
    /// Disk radius.
    pub fn disk_radius(&self) -> f64 {
        self.disk_radius
    }
    /// Kicks received per disk per unit time, `lambda` (1/time).
    pub fn kick_rate(&self) -> f64 {
        self.kick_rate
    }
    /// Number of cells per side of the cell list.
    pub fn cells_per_side(&self) -> usize {
        self.grid.per_side
    }
    /// Cumulative momentum given to each intruder (mass length/time), in input order.
    pub fn intruder_impulses(&self) -> &[[f64; 2]] {
        &self.intruder_impulse
    }
    /// Cumulative disk-disk virial `sum_collisions |r_ij| J_ij` (mass length^2/time).
    pub fn virial(&self) -> f64 {
        self.virial
    }

    #[inline(always)]
    fn cell_index(&self, i: usize) -> usize {
        self.disks[i].cell_y as usize * self.grid.per_side + self.disks[i].cell_x as usize
    }

    /// Position of disk `i` at the current time.
    #[inline(always)]
    fn position_now(&self, i: usize) -> [f64; 2] {
        let d = &self.disks[i];
        let dt = self.time - d.time;
        [d.x + d.vx * dt, d.y + d.vy * dt]
    }

    /// Positions (in `[0, L)` up to rounding) and velocities of all disks at the current time.
    pub fn positions_and_velocities(&self) -> Vec<([f64; 2], [f64; 2])> {
        (0..self.disks.len())
            .map(|i| {
                let p = self.position_now(i);
                (
                    [
                        p[0].rem_euclid(self.box_side),
                        p[1].rem_euclid(self.box_side),
                    ],
                    [self.disks[i].vx, self.disks[i].vy],
                )
            })
            .collect()
    }

    /// Total kinetic energy `sum m v^2 / 2`.
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.disk_mass
            * self
                .disks
                .iter()
                .map(|d| d.vx * d.vx + d.vy * d.vy)
                .sum::<f64>()
    }

    /// Kinetic temperature `sum m v^2 / (2 N)` (energy; 2D, `k_B = 1`).
    pub fn temperature(&self) -> f64 {
        self.kinetic_energy() / self.disks.len() as f64
    }

    /// Total momentum of the disks.
    pub fn total_momentum(&self) -> [f64; 2] {
        let mut p = [0.0; 2];
        for d in &self.disks {
            p[0] += self.disk_mass * d.vx;
            p[1] += self.disk_mass * d.vy;
        }
        p
    }

    /// A 64-bit digest (FNV-1a over the bit patterns) of all positions, velocities and disk times and the
    /// current time: equal digests mean bitwise-equal trajectories.
    pub fn state_digest(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut feed = |v: f64| {
            for b in v.to_bits().to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        feed(self.time);
        for d in &self.disks {
            feed(d.x);
            feed(d.y);
            feed(d.vx);
            feed(d.vy);
            feed(d.time);
        }
        h
    }

    fn rebuild_cells(&mut self) {
        self.grid.clear();
        for i in 0..self.disks.len() {
            let p = self.position_now(i);
            let (x, y) = (
                p[0].rem_euclid(self.box_side),
                p[1].rem_euclid(self.box_side),
            );
            let (x, y) = (
                if x >= self.box_side { 0.0 } else { x },
                if y >= self.box_side { 0.0 } else { y },
            );
            let d = &mut self.disks[i];
            d.x = x;
            d.y = y;
            d.time = self.time;
            let cell = self.grid.cell_of(x, y);
            d.cell_x = (cell % self.grid.per_side) as u16;
            d.cell_y = (cell / self.grid.per_side) as u16;
            self.grid.insert(cell, i as u32);
        }
    }

    /// Re-predict every disk and rebuild the queue (after a global change of velocities).
    ///
    /// All disks are first streamed to the current time and copied, cell by cell in row-major order, into a
    /// scratch buffer. Every pair of the stencil is then evaluated once (same cell, and the four forward
    /// neighbour cells), which halves the cost of a full re-prediction. Away from the periodic edges the
    /// forward partners of a copy are two contiguous runs of the buffer (the rest of its own cell and the
    /// next cell of the row; the three cells above), listed by fixed-length writes and tested in one long
    /// loop; at the edges they are tested directly with the periodic shifts.
    fn rebuild_events(&mut self) {
        self.synchronise();
        let count = self.disks.len();
        let n = self.grid.per_side;
        let mut soa = std::mem::take(&mut self.rebuild_buffer);
        soa.fill(&self.grid, &self.disks);
        let l = self.box_side;
        let contact = self.contact;
        // Room for about six forward pairs per disk (3.8 at phi = 0.66) and the strides written ahead of the
        // pair count; a copy past it is tested directly.
        let room = 6 * count + RUN_SAME_ROW + RUN_ABOVE + 2;
        if soa.pairs.len() < room {
            soa.pairs.resize(room, [0, 0]);
        }
        let mut m = 0usize;
        for p in 0..count {
            let c = soa.cell[p] as usize;
            if !soa.edge[p] {
                let own_end = soa.start[c + 2] as usize;
                let (b0, b1) = (soa.start[c + n - 1] as usize, soa.start[c + n + 2] as usize);
                let (la, lb) = (own_end - p - 1, b1 - b0);
                if la <= RUN_SAME_ROW && lb <= RUN_ABOVE && m + RUN_SAME_ROW + RUN_ABOVE + 2 <= room
                {
                    let p32 = p as u32;
                    for (k, pair) in soa.pairs[m..m + RUN_SAME_ROW].iter_mut().enumerate() {
                        *pair = [p32, p32 + 1 + k as u32];
                    }
                    m += la;
                    for (k, pair) in soa.pairs[m..m + RUN_ABOVE].iter_mut().enumerate() {
                        *pair = [p32, (b0 + k) as u32];
                    }
                    m += lb;
                } else {
                    soa.test_run(p, p + 1, own_end, 0.0, 0.0, contact);
                    soa.test_run(p, b0, b1, 0.0, 0.0, contact);
                }
            } else {
                let (cx, cy) = (c % n, c / n);
                soa.test_run(p, p + 1, soa.start[c + 1] as usize, 0.0, 0.0, contact);
                for (ox, oy) in [(1i64, 0i64), (1, 1), (0, 1), (-1, 1)] {
                    let (mut nx, mut ny) = (cx as i64 + ox, cy as i64 + oy);
                    let (mut sx, mut sy) = (0.0, 0.0);
                    if nx < 0 {
                        nx += n as i64;
                        sx = -l;
                    } else if nx >= n as i64 {
                        nx -= n as i64;
                        sx = l;
                    }
                    if ny >= n as i64 {
                        ny -= n as i64;
                        sy = l;
                    }
                    let other = ny as usize * n + nx as usize;
                    let (o0, o1) = (soa.start[other] as usize, soa.start[other + 1] as usize);
                    soa.test_run(p, o0, o1, sx, sy, contact);
                }
            }
        }
        soa.test_pairs(m, contact);
        let t = self.time;
        let mut events = std::mem::take(&mut self.events);
        events.resize(
            count,
            Event {
                time: NEVER,
                kind: EventKind::Idle,
                partner: NO_PARTNER,
                partner_counter: 0,
                candidate_time: NEVER,
                candidate_partner: NO_PARTNER,
                candidate_counter: 0,
            },
        );
        for q in 0..count {
            let i = soa.id[q] as usize;
            let (dt, copy) = soa.best[q];
            let candidate = if copy == NO_PARTNER {
                None
            } else {
                let copy = copy as usize;
                Some((t + dt, soa.id[copy], soa.counter[copy]))
            };
            events[i] = self.predict_scan::<0, 0>(i, [], [], candidate);
        }
        soa.times.clear();
        soa.times.extend(events.iter().map(|e| e.time));
        self.queue.rebuild(self.queue_kind, &soa.times, self.time);
        self.events = events;
        self.rebuild_buffer = soa;
    }

    /// Stream every disk to the current time (no change of trajectories, so events stay valid).
    pub fn synchronise(&mut self) {
        let t = self.time;
        for d in self.disks.iter_mut() {
            let dt = t - d.time;
            d.x += d.vx * dt;
            d.y += d.vy * dt;
            d.time = t;
        }
    }

    /// Renumber the disks in cell order (keeps the stencil in cache) and re-predict everything.
    pub fn resort_by_cell(&mut self) {
        self.synchronise();
        // Cells in row-major order, the members of a cell by index: a counting sort through the cell list
        // (the order of a sort by `(cell_y, cell_x, i)`, without its unpredictable comparisons).
        let mut order: Vec<u32> = Vec::with_capacity(self.disks.len());
        let mut members: Vec<u32> = Vec::with_capacity(self.grid.capacity);
        for c in 0..self.grid.per_side * self.grid.per_side {
            members.clear();
            members.extend_from_slice(self.grid.members(c));
            members.sort_unstable();
            order.extend_from_slice(&members);
        }
        self.disks = order.iter().map(|&i| self.disks[i as usize]).collect();
        self.grid.clear();
        for i in 0..self.disks.len() {
            let cell = self.cell_index(i);
            self.grid.insert(cell, i as u32);
        }
        self.rebuild_events();
    }

    /// The next event of disk `i`, predicted from the current time (pure in the state): full 3x3 stencil.
    #[inline]
    fn predict(&self, i: usize) -> Event {
        self.predict_scan(i, [0, 1, 2], [0, 1, 2], None)
    }

    /// Prediction scanning the stencil columns `columns` and rows `rows` (offsets 0, 1, 2 for -1, 0, +1) and
    /// taking the earlier of what it finds and a still-valid `candidate` `(time, partner, counter)`.
    #[inline(always)]
    fn predict_scan<const NX: usize, const NY: usize>(
        &self,
        i: usize,
        columns: [usize; NX],
        rows: [usize; NY],
        candidate: Option<(f64, u32, u32)>,
    ) -> Event {
        let t = self.time;
        let d = &self.disks[i];
        let dt0 = t - d.time;
        let x = d.x + d.vx * dt0;
        let y = d.y + d.vy * dt0;
        let (vx, vy) = (d.vx, d.vy);
        let grid = &self.grid;
        let n = grid.per_side;
        let (cx, cy) = (d.cell_x as usize, d.cell_y as usize);
        let cell = cy * n + cx;
        let mut best = NEVER;
        let mut kind = EventKind::Idle;
        let mut partner = NO_PARTNER;
        let [exit_x, exit_y] = slab_exit_times(
            [x, y],
            [vx, vy],
            [grid.bounds[cx], grid.bounds[cy]],
            [grid.bounds[cx + 1], grid.bounds[cy + 1]],
        );
        // Same choice as testing x first and taking y only if strictly earlier; a table and a minimum, not
        // branches (which face comes first is a coin toss).
        let exit = exit_x.min(exit_y);
        let crossing = [EventKind::CrossX, EventKind::CrossY][(exit_y < exit_x) as usize];
        if exit < NEVER {
            best = exit;
            kind = crossing;
        }
        // Whether the kick comes first is a coin toss: a table and a minimum again (`next_kick = NEVER`
        // gives `s = NEVER`, which never wins).
        let s = d.next_kick - t;
        let kick_first = s < best;
        best = best.min(s.max(0.0));
        kind = [kind, EventKind::Kick][kick_first as usize];
        let start = grid.obstacle_start[cell] as usize;
        let end = grid.obstacle_start[cell + 1] as usize;
        for &k in &grid.obstacles[start..end] {
            let o = &self.intruders[k as usize];
            let dx = near_image(o.center[0] - x, self.box_side);
            let dy = near_image(o.center[1] - y, self.box_side);
            if let Some(s) = contact_time([dx, dy], [-vx, -vy], o.contact) {
                if s < best {
                    best = s;
                    kind = EventKind::Intruder;
                    partner = k;
                }
            }
        }
        let l = self.box_side;
        let contact = self.contact;
        let mut best_disk = NEVER;
        let mut best_partner = NO_PARTNER;
        let interior = cx >= 1 && cx + 1 < n && cy >= 1 && cy + 1 < n;
        // Fast path: copy the first `GATHER_PER_CELL` slots of every stencil cell unconditionally into one
        // buffer and advance by the member count (no loop per cell, so no mispredicted loop exits), then test
        // the gathered disks in one loop. No periodic shifts in the interior.
        let mut gathered = [0u32; GATHER];
        let mut m = 0usize;
        let mut full = false;
        if interior && grid.capacity == FAST_CAPACITY {
            for oy in rows {
                let row = (cy + oy - 1) * n;
                for ox in columns {
                    let base = (row + cx + ox - 1) * (FAST_CAPACITY + 1);
                    let cell = &grid.members[base..base + FAST_CAPACITY + 1];
                    let count = cell[0] as usize;
                    full |= count > GATHER_PER_CELL;
                    let at = m.min(GATHER - GATHER_PER_CELL);
                    gathered[at..at + GATHER_PER_CELL]
                        .copy_from_slice(&cell[1..1 + GATHER_PER_CELL]);
                    m = at + count.min(GATHER_PER_CELL);
                }
            }
        }
        if interior && grid.capacity == FAST_CAPACITY && !full {
            // Two neighbours at a time (vector square root and division); a second lane past `m` holds some
            // valid disk index of the buffer and is masked to "never". The minimum is taken in buffer order.
            for pair in 0..m.div_ceil(2) {
                let (j0, j1) = (gathered[2 * pair], gathered[2 * pair + 1]);
                let (e0, e1) = (&self.disks[j0 as usize], &self.disks[j1 as usize]);
                let (dt0, dt1) = (t - e0.time, t - e1.time);
                let s = contact_time_two(
                    [e0.x + e0.vx * dt0 - x, e1.x + e1.vx * dt1 - x],
                    [e0.y + e0.vy * dt0 - y, e1.y + e1.vy * dt1 - y],
                    [e0.vx - vx, e1.vx - vx],
                    [e0.vy - vy, e1.vy - vy],
                    contact,
                );
                let s1 = if 2 * pair + 1 < m { s[1] } else { NEVER };
                // Selects rather than a branch (whether a neighbour is approaching is a coin toss).
                let better = s[0] < best_disk;
                best_partner = if better { j0 } else { best_partner };
                best_disk = if better { s[0] } else { best_disk };
                let better = s1 < best_disk;
                best_partner = if better { j1 } else { best_partner };
                best_disk = if better { s1 } else { best_disk };
            }
        } else {
            for oy in rows {
                let (ny, sy) = if interior {
                    (cy + oy - 1, 0.0)
                } else {
                    match (cy + oy).checked_sub(1) {
                        None => (n - 1, -l),
                        Some(v) if v == n => (0, l),
                        Some(v) => (v, 0.0),
                    }
                };
                let row = ny * n;
                for ox in columns {
                    let (nx, sx) = if interior {
                        (cx + ox - 1, 0.0)
                    } else {
                        match (cx + ox).checked_sub(1) {
                            None => (n - 1, -l),
                            Some(v) if v == n => (0, l),
                            Some(v) => (v, 0.0),
                        }
                    };
                    // Disk i itself gives dr = dv = 0, hence b = 0 and "never": no test needed.
                    let (xs, ys) = (x - sx, y - sy);
                    for &j in grid.members(row + nx) {
                        let e = &self.disks[j as usize];
                        let dtj = t - e.time;
                        let dr = [e.x + e.vx * dtj - xs, e.y + e.vy * dtj - ys];
                        let dv = [e.vx - vx, e.vy - vy];
                        let s = contact_time_branchless(dr, dv, contact);
                        if s < best_disk {
                            best_disk = s;
                            best_partner = j;
                        }
                    }
                }
            }
        }
        // Selects and minima below, not branches (each choice is a coin toss). `t + NEVER` is `NEVER` for
        // every reachable `t`.
        let mut candidate_time = t + best_disk;
        let counter = self.disks[(best_partner as usize).min(self.disks.len() - 1)].counter;
        let mut candidate_counter = if best_partner == NO_PARTNER {
            0
        } else {
            counter
        };
        if let Some((ct, cp, cc)) = candidate {
            let earlier = ct < candidate_time;
            candidate_time = candidate_time.min(ct);
            best_partner = [best_partner, cp][earlier as usize];
            candidate_counter = [candidate_counter, cc][earlier as usize];
        }
        let other_time = t + best;
        let disk_first = candidate_time < other_time;
        let time = other_time.min(candidate_time);
        let kind = [kind, EventKind::Disk][disk_first as usize];
        let partner = [partner, best_partner][disk_first as usize];
        Event {
            time,
            kind,
            partner,
            // Only read for disk events.
            partner_counter: candidate_counter,
            candidate_time,
            candidate_partner: best_partner,
            candidate_counter,
        }
    }

    #[inline(always)]
    fn repredict(&mut self, i: usize) {
        let e = self.predict(i);
        self.events[i] = e;
        self.queue.update(i, e.time);
    }

    #[inline(always)]
    fn stream(&mut self, i: usize) {
        let t = self.time;
        let d = &mut self.disks[i];
        let dt = t - d.time;
        d.x += d.vx * dt;
        d.y += d.vy * dt;
        d.time = t;
    }

    /// Time of the next event (per-disk or global), by a full scan (for checks, not for the loop).
    pub fn next_event_time(&self) -> f64 {
        self.queue.earliest_time().min(self.next_global_kick)
    }

    /// Process events until `disk_collisions` reaches `target` or the time would pass `time_limit`
    /// (whichever first; the state is then at the time of the last event processed, or at `time_limit`).
    pub fn run_until(&mut self, target_disk_collisions: u64, time_limit: f64) {
        while self.counters.disk_collisions < target_disk_collisions {
            let (t, i) = match self.queue.top() {
                Some(e) => e,
                None => return,
            };
            if self.next_global_kick <= t {
                if self.next_global_kick > time_limit {
                    self.time = time_limit;
                    return;
                }
                self.time = self.next_global_kick;
                self.global_kick();
                continue;
            }
            if t > time_limit {
                self.time = time_limit;
                return;
            }
            self.time = t;
            self.process(i as usize);
            if self.counters.disk_collisions >= self.next_resort {
                self.next_resort += RESORT_COLLISIONS_PER_DISK * self.disks.len() as u64 / 2;
                self.resort_by_cell();
            }
        }
    }

    #[inline]
    fn process(&mut self, i: usize) {
        let event = self.events[i];
        match event.kind {
            EventKind::Disk => {
                let j = event.partner as usize;
                if self.disks[j].counter != event.partner_counter {
                    self.counters.stale_events += 1;
                    self.repredict(i);
                } else {
                    self.collide_disks(i, j);
                }
            }
            EventKind::Intruder => self.collide_intruder(i, event.partner as usize),
            EventKind::CrossX | EventKind::CrossY => self.cross(i, event.kind),
            EventKind::Kick => self.kick_pair(i),
            EventKind::Idle => self.repredict(i),
        }
    }

    fn collide_disks(&mut self, i: usize, j: usize) {
        self.stream(i);
        self.stream(j);
        let t = self.time;
        let (a, b) = (self.disks[i], self.disks[j]);
        let dr = [
            near_image(b.x - a.x, self.box_side),
            near_image(b.y - a.y, self.box_side),
        ];
        let dv = [b.vx - a.vx, b.vy - a.vy];
        let restitution = if t - a.last_collision < self.collapse_time
            || t - b.last_collision < self.collapse_time
        {
            if self.restitution < 1.0 {
                self.counters.guard_firings += 1;
            }
            1.0
        } else {
            self.restitution
        };
        if let Some(out) = collision::disk_disk(dr, dv, restitution, self.disk_mass) {
            let di = &mut self.disks[i];
            di.vx += out.delta_v[0];
            di.vy += out.delta_v[1];
            let dj = &mut self.disks[j];
            dj.vx -= out.delta_v[0];
            dj.vy -= out.delta_v[1];
            self.virial += out.impulse * (dr[0] * dr[0] + dr[1] * dr[1]).sqrt();
        }
        self.counters.disk_collisions += 1;
        for k in [i, j] {
            let d = &mut self.disks[k];
            d.counter = d.counter.wrapping_add(1);
            d.last_collision = t;
        }
        self.repredict(i);
        self.repredict(j);
    }

    fn collide_intruder(&mut self, i: usize, k: usize) {
        self.stream(i);
        let t = self.time;
        let d = self.disks[i];
        let o = self.intruders[k];
        let dr = [
            near_image(o.center[0] - d.x, self.box_side),
            near_image(o.center[1] - d.y, self.box_side),
        ];
        let restitution = if t - d.last_collision < self.collapse_time {
            if self.wall_restitution < 1.0 {
                self.counters.guard_firings += 1;
            }
            1.0
        } else {
            self.wall_restitution
        };
        if let Some(dv) = collision::disk_intruder(dr, [d.vx, d.vy], restitution) {
            let m = self.disk_mass;
            self.intruder_impulse[k][0] -= m * dv[0];
            self.intruder_impulse[k][1] -= m * dv[1];
            let d = &mut self.disks[i];
            d.vx += dv[0];
            d.vy += dv[1];
        }
        self.counters.intruder_collisions += 1;
        let d = &mut self.disks[i];
        d.counter = d.counter.wrapping_add(1);
        d.last_collision = t;
        self.repredict(i);
    }

    fn cross(&mut self, i: usize, kind: EventKind) {
        self.stream(i);
        let n = self.grid.per_side;
        let l = self.box_side;
        let d = &mut self.disks[i];
        let old = d.cell_y as usize * n + d.cell_x as usize;
        // Axis `a` (0 = x, 1 = y) and direction, then one step with the periodic wrap, by selects and
        // arithmetic rather than branches (axis and direction are coin tosses).
        let a = (kind != EventKind::CrossX) as usize;
        let mut cell = [d.cell_x as i64, d.cell_y as i64];
        let mut position = [d.x, d.y];
        let forward = [d.vx, d.vy][a] > 0.0;
        let step = cell[a] + [-1, 1][forward as usize];
        let wrap_up = (step == n as i64) as i64;
        let wrap_down = (step < 0) as i64;
        cell[a] = step - wrap_up * n as i64 + wrap_down * n as i64;
        position[a] = position[a] - l * wrap_up as f64 + l * wrap_down as f64;
        d.x = position[0];
        d.y = position[1];
        let (cx, cy) = (cell[0] as usize, cell[1] as usize);
        let new = cy * n + cx;
        d.cell_x = cx as u16;
        d.cell_y = cy as u16;
        self.grid.remove(old, i as u32);
        self.grid.insert(new, i as u32);
        self.counters.cell_crossings += 1;
        let event = self.events[i];
        let valid = event.candidate_time < NEVER
            && self.disks[event.candidate_partner as usize].counter == event.candidate_counter;
        let e = if valid {
            let candidate = Some((
                event.candidate_time,
                event.candidate_partner,
                event.candidate_counter,
            ));
            // Only the three cells that entered the stencil.
            match (kind, forward) {
                (EventKind::CrossX, true) => self.predict_scan(i, [2], [0, 1, 2], candidate),
                (EventKind::CrossX, false) => self.predict_scan(i, [0], [0, 1, 2], candidate),
                (_, true) => self.predict_scan(i, [0, 1, 2], [2], candidate),
                (_, false) => self.predict_scan(i, [0, 1, 2], [0], candidate),
            }
        } else {
            self.predict(i)
        };
        self.events[i] = e;
        self.queue.update(i, e.time);
    }

    /// Paired kick: `+Delta` on disk `i`, `-Delta` on a uniformly drawn other disk, `Delta` Gaussian with
    /// variance `xi^2/lambda` per component (module docs of [`crate::md`]).
    fn kick_pair(&mut self, i: usize) {
        let n = self.disks.len();
        let mut j = self.rng.random_range(0..n - 1);
        if j >= i {
            j += 1;
        }
        let sd = self.driving_strength / self.kick_rate.sqrt();
        let a: f64 = self.rng.sample(StandardNormal);
        let b: f64 = self.rng.sample(StandardNormal);
        let delta = [sd * a, sd * b];
        self.stream(i);
        self.stream(j);
        let period = 2.0 / self.kick_rate;
        {
            let d = &mut self.disks[i];
            d.vx += delta[0];
            d.vy += delta[1];
            d.counter = d.counter.wrapping_add(1);
            d.next_kick += period;
        }
        {
            let d = &mut self.disks[j];
            d.vx -= delta[0];
            d.vy -= delta[1];
            d.counter = d.counter.wrapping_add(1);
        }
        self.counters.kicks += 1;
        self.repredict(i);
        self.repredict(j);
    }

    /// Global kick of all disks (variance `xi^2 dt_k` per component, mean removed), then re-predict all.
    fn global_kick(&mut self) {
        self.synchronise();
        let n = self.disks.len();
        let dt = 1.0 / self.kick_rate;
        let sd = self.driving_strength * dt.sqrt() * (n as f64 / (n as f64 - 1.0)).sqrt();
        // The generator in a local (kept in registers), the increments in a kept buffer.
        let mut rng = self.rng.clone();
        let mut deltas = std::mem::take(&mut self.kick_buffer);
        deltas.clear();
        let mut mean = [0.0; 2];
        for _ in 0..n {
            let a: f64 = rng.sample(StandardNormal);
            let b: f64 = rng.sample(StandardNormal);
            mean[0] += sd * a;
            mean[1] += sd * b;
            deltas.push([sd * a, sd * b]);
        }
        self.rng = rng;
        mean[0] /= n as f64;
        mean[1] /= n as f64;
        for (d, delta) in self.disks.iter_mut().zip(&deltas) {
            d.vx += delta[0] - mean[0];
            d.vy += delta[1] - mean[1];
            d.counter = d.counter.wrapping_add(1);
        }
        self.kick_buffer = deltas;
        self.counters.kicks += n as u64;
        self.next_global_kick += dt;
        self.rebuild_events();
    }

    /// Check a state read from a file before anything else touches it: every number finite and in range, every
    /// index (disk, intruder, cell, queue slot) in range, every disk listed exactly once in the cell it records,
    /// the cell list the one `cell_width` (in `r`) gives, and the queue holding every disk's event time. After
    /// this, [`Engine::validate_state`] and the event loop index nothing out of range.
    ///
    /// # Errors
    /// A message naming the first field found wrong.
    pub fn check_restored(&self, cell_width: f64) -> std::result::Result<(), String> {
        let finite = |name: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(format!("{name} = {v} is not finite"))
            }
        };
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} = {v} is not a positive number"))
            }
        };
        positive("box_side", self.box_side)?;
        positive("disk_radius", self.disk_radius)?;
        positive("disk_mass", self.disk_mass)?;
        if self.contact != 2.0 * self.disk_radius {
            return Err(format!(
                "contact = {} is not twice the disk radius",
                self.contact
            ));
        }
        for (name, a) in [
            ("restitution", self.restitution),
            ("wall_restitution", self.wall_restitution),
        ] {
            if !(a.is_finite() && a > 0.0 && a <= 1.0) {
                return Err(format!("{name} = {a} is outside (0, 1]"));
            }
        }
        if !(self.collapse_time.is_finite() && self.collapse_time >= 0.0) {
            return Err(format!(
                "collapse_time = {} is not >= 0",
                self.collapse_time
            ));
        }
        if !(self.driving_strength.is_finite() && self.driving_strength >= 0.0) {
            return Err(format!(
                "driving_strength = {} is not >= 0",
                self.driving_strength
            ));
        }
        positive("kick_rate", self.kick_rate)?;
        finite("next_global_kick", self.next_global_kick)?;
        if !(self.time.is_finite() && self.time >= 0.0) {
            return Err(format!("time = {} is not >= 0", self.time));
        }
        finite("virial", self.virial)?;
        for (k, o) in self.intruders.iter().enumerate() {
            finite(&format!("intruder {k} x"), o.center[0])?;
            finite(&format!("intruder {k} y"), o.center[1])?;
            positive(&format!("intruder {k} contact"), o.contact)?;
        }
        if self.intruder_impulse.len() != self.intruders.len() {
            return Err(format!(
                "{} intruder impulses for {} intruders",
                self.intruder_impulse.len(),
                self.intruders.len()
            ));
        }
        for (k, p) in self.intruder_impulse.iter().enumerate() {
            finite(&format!("intruder {k} impulse"), p[0])?;
            finite(&format!("intruder {k} impulse"), p[1])?;
        }
        let n = self.disks.len();
        if !(2..u32::MAX as usize / 2).contains(&n) {
            return Err(format!("{n} disks"));
        }
        let grid = Grid::new(
            self.box_side,
            cell_width * self.disk_radius,
            self.disk_radius,
            &self.intruders,
        )
        .map_err(|e| format!("the cell list cannot be rebuilt: {e}"))?;
        let g = &self.grid;
        if g.per_side != grid.per_side
            || g.bounds != grid.bounds
            || g.capacity != grid.capacity
            || g.obstacle_start != grid.obstacle_start
            || g.obstacles != grid.obstacles
        {
            return Err(
                "the cell list differs from the one the box, the cell width and the intruders give"
                    .into(),
            );
        }
        let per_side = g.per_side;
        for (i, d) in self.disks.iter().enumerate() {
            for (name, v) in [
                ("x", d.x),
                ("y", d.y),
                ("vx", d.vx),
                ("vy", d.vy),
                ("time", d.time),
                ("last_collision", d.last_collision),
                ("next_kick", d.next_kick),
            ] {
                finite(&format!("disk {i} {name}"), v)?;
            }
            if d.cell_x as usize >= per_side || d.cell_y as usize >= per_side {
                return Err(format!(
                    "disk {i} records cell ({}, {}) of a {per_side} x {per_side} grid",
                    d.cell_x, d.cell_y
                ));
            }
        }
        let cells = per_side * per_side;
        if g.members.len() != cells * (g.capacity + 1) {
            return Err(format!("cell list holds {} slots", g.members.len()));
        }
        let mut seen = vec![false; n];
        for c in 0..cells {
            let base = c * (g.capacity + 1);
            let count = g.members[base] as usize;
            if count > g.capacity {
                return Err(format!(
                    "cell {c} lists {count} disks (capacity {})",
                    g.capacity
                ));
            }
            // Every slot, counted or not: the fast gather reads unused slots (and discards them).
            for (slot, &m) in g.members[base + 1..base + 1 + g.capacity]
                .iter()
                .enumerate()
            {
                let m = m as usize;
                if m >= n {
                    return Err(format!("cell {c} slot {slot} holds disk {m} of {n}"));
                }
                if slot < count {
                    if seen[m] {
                        return Err(format!("disk {m} is listed twice in the cell list"));
                    }
                    seen[m] = true;
                    if self.cell_index(m) != c {
                        return Err(format!("disk {m} listed in cell {c} but records another"));
                    }
                }
            }
        }
        if let Some(m) = seen.iter().position(|&s| !s) {
            return Err(format!("disk {m} is in no cell"));
        }
        if self.events.len() != n {
            return Err(format!("{} events for {n} disks", self.events.len()));
        }
        for (i, e) in self.events.iter().enumerate() {
            finite(&format!("event {i} time"), e.time)?;
            finite(&format!("event {i} candidate_time"), e.candidate_time)?;
            let partner_ok = match e.kind {
                EventKind::Disk => (e.partner as usize) < n,
                EventKind::Intruder => (e.partner as usize) < self.intruders.len(),
                _ => true,
            };
            let candidate_ok = (e.candidate_partner as usize) < n
                || (e.candidate_partner == NO_PARTNER && e.candidate_time >= NEVER);
            if !partner_ok || !candidate_ok {
                return Err(format!(
                    "event {i} names partner {} or candidate {} out of range",
                    e.partner, e.candidate_partner
                ));
            }
        }
        let times: Vec<f64> = self.events.iter().map(|e| e.time).collect();
        self.queue.check_restored(&times)?;
        Ok(())
    }

    /// Check the invariants: every disk inside the box and inside its cell, no disk-disk or disk-intruder
    /// overlap (relative tolerance 1e-9 of the contact distance), the queue a consistent heap holding one entry
    /// per disk equal to its stored event, no event in the past, and no collision missed: a fresh prediction of
    /// every disk is not earlier than the queue's next event.
    ///
    /// # Errors
    /// [`Error::Numerical`] describing the first violation found.
    pub fn validate_state(&self) -> Result<()> {
        let fail = |m: String| Err(Error::numerical("md validate_state", m));
        let l = self.box_side;
        let tolerance = 1e-9 * self.contact;
        let n = self.grid.per_side;
        if self.queue.len() != self.disks.len() || self.events.len() != self.disks.len() {
            return fail("queue does not hold one entry per disk".into());
        }
        if !self.queue.is_consistent() {
            return fail("event queue is not a consistent heap".into());
        }
        let mut members = 0usize;
        for c in 0..n * n {
            for &m in self.grid.members(c) {
                members += 1;
                if self.cell_index(m as usize) != c {
                    return fail(format!("disk {m} listed in cell {c} but records another"));
                }
            }
        }
        if members != self.disks.len() {
            return fail(format!(
                "cell list holds {members} entries for {} disks",
                self.disks.len()
            ));
        }
        let top = self.next_event_time();
        for i in 0..self.disks.len() {
            let p = self.position_now(i);
            let c = self.cell_index(i);
            let (cx, cy) = (c % n, c / n);
            let slack = 1e-9 * l;
            if p[0] < self.grid.bounds[cx] - slack
                || p[0] > self.grid.bounds[cx + 1] + slack
                || p[1] < self.grid.bounds[cy] - slack
                || p[1] > self.grid.bounds[cy + 1] + slack
            {
                return fail(format!(
                    "disk {i} at ({}, {}) is outside its cell {c} or the box",
                    p[0], p[1]
                ));
            }
            for (k, o) in self.intruders.iter().enumerate() {
                let dx = minimum_image(o.center[0] - p[0], l);
                let dy = minimum_image(o.center[1] - p[1], l);
                let dist = dx.hypot(dy);
                if dist < o.contact - tolerance {
                    return fail(format!(
                        "disk {i} overlaps intruder {k}: distance {dist} < {}",
                        o.contact
                    ));
                }
            }
            let e = self.events[i];
            if self.queue.time_of(i) != e.time {
                return fail(format!("queue time of disk {i} differs from its event"));
            }
            if e.time < self.time - 1e-9 * (1.0 + self.time.abs()) {
                return fail(format!(
                    "disk {i} has an event in the past ({} < {})",
                    e.time, self.time
                ));
            }
            let fresh = self.predict(i);
            if fresh.time < top - 1e-9 * (1.0 + top.abs()) {
                return fail(format!(
                    "disk {i} has a missed event at {} before the next queued event {top}",
                    fresh.time
                ));
            }
        }
        // Overlaps: all pairs through the cell stencil (complete, since cells are >= one diameter wide).
        for i in 0..self.disks.len() {
            let p = self.position_now(i);
            for j in (i + 1)..self.disks.len() {
                let q = self.position_now(j);
                let dx = minimum_image(q[0] - p[0], l);
                if dx.abs() >= self.contact {
                    continue;
                }
                let dy = minimum_image(q[1] - p[1], l);
                let dist = dx.hypot(dy);
                if dist < self.contact - tolerance {
                    return fail(format!(
                        "disks {i} and {j} overlap: distance {dist} < {}",
                        self.contact
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The full re-prediction (pairs evaluated once, from the cell-ordered copy) gives every disk the event a
    /// one-disk prediction over its full stencil gives, in small and wrapped-around boxes and at both
    /// densities.
    #[test]
    fn full_reprediction_matches_one_disk_predictions() {
        // Wider cells hold more disks than the listed runs take (the direct fallback); 7 cells per side.
        for (phi, box_side, cell_width) in [
            (0.24, 60.0, 2.0),
            (0.66, 60.0, 2.0),
            (0.66, 31.0, 2.0),
            (0.5, 200.0, 2.0),
            (0.7, 28.0, 4.0),
        ] {
            let point = StatePoint::new(phi, 0.8).unwrap();
            let geometry = Configuration::reference_pair(box_side, 5.0, 15.0).unwrap();
            let settings = MdSettings {
                samples: 0,
                cell_width,
                ..MdSettings::default()
            };
            let mut engine = Engine::new(&point, &geometry, &settings, 5).unwrap();
            let n = engine.disk_count() as u64;
            engine.run_until(5 * n, f64::MAX);
            for round in 0..3 {
                if round == 1 {
                    engine.resort_by_cell();
                } else {
                    engine.rebuild_events();
                }
                let mut disk_events = 0;
                for i in 0..engine.disk_count() {
                    let (full, one) = (engine.events[i], engine.predict(i));
                    let tolerance = 1e-9 * (1.0 + one.time.abs());
                    assert!(
                        (full.time - one.time).abs() <= tolerance,
                        "phi {phi}, L {box_side}, disk {i}: {full:?} vs {one:?}"
                    );
                    assert!(
                        (full.candidate_time - one.candidate_time).abs() <= tolerance,
                        "phi {phi}, L {box_side}, disk {i}: {full:?} vs {one:?}"
                    );
                    if one.kind == EventKind::Disk {
                        disk_events += 1;
                        assert_eq!(full.kind, EventKind::Disk, "disk {i}");
                        assert_eq!(full.partner, one.partner, "disk {i}");
                        assert_eq!(full.partner_counter, one.partner_counter, "disk {i}");
                    }
                }
                assert!(disk_events > engine.disk_count() / 10, "{disk_events}");
                engine.validate_state().unwrap();
                engine.run_until(engine.counters().disk_collisions + n, f64::MAX);
            }
        }
    }
}
