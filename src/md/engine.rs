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

mod cells;
mod checks;
mod driving;
mod prefetch;
mod rebuild;
mod scan;

pub use checks::{check_memory, memory_for_disks};

use super::collision;
use super::initial;
use super::scheduler::{QueueKind, Scheduler};
use super::{KickSchedule, MdSettings};
use crate::error::{Error, Result};
use crate::geometry::Configuration;
use crate::state_point::StatePoint;
use cells::{near_image, Grid, Obstacle};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use rebuild::RebuildBuffer;
use serde::{Deserialize, Serialize};

/// "Never" as a finite number (infinity does not survive JSON checkpoints).
pub const NEVER: f64 = f64::MAX;

const NO_PARTNER: u32 = u32::MAX;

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
    /// The calendar bucket at which the prefetch last looked ahead (not part of the state).
    #[serde(skip)]
    prefetched_bucket: u64,
    /// Where the prefetch of the next kick partner stands (not part of the state).
    #[serde(skip)]
    kick_ahead: prefetch::KickAhead,
}
/// Re-sort the disks by cell every this many disk-disk collisions per disk (keeps the stencil in cache; the
/// cost, one re-prediction of every disk, is below 1 % of the run).
const RESORT_COLLISIONS_PER_DISK: u64 = 20;

/// `N = round(phi A_free / (pi r^2))` for the state point and configuration.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `box_side` for a count beyond the engine's index range or the memory,
/// naming `phi` for fewer than 2 disks.
fn disk_count(point: &StatePoint, configuration: &Configuration) -> Result<usize> {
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
    Ok(count)
}

/// The disks at the given positions and velocities at time 0: no collision yet, no kick scheduled, cell
/// unassigned (set by [`Engine::rebuild_cells`]).
fn fresh_disks(positions: &[[f64; 2]], velocities: &[[f64; 2]]) -> Vec<Disk> {
    positions
        .iter()
        .zip(velocities)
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
        .collect()
}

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
        let count = disk_count(point, configuration)?;
        let radius = point.disk_radius();
        let phi = point.packing_fraction();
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
        let mut disks = fresh_disks(&positions, &velocities);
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
            prefetched_bucket: 0,
            kick_ahead: prefetch::KickAhead::default(),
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
    #[inline(always)]
    fn repredict(&mut self, i: usize) {
        let e = self.predict(i);
        self.set_event(i, e);
    }

    /// Make `e` disk `i`'s event, in its record and in the queue.
    #[inline(always)]
    fn set_event(&mut self, i: usize, e: Event) {
        self.events[i] = e;
        self.queue.update(i, e.time);
    }

    /// [`Engine::repredict`] of `i` and then `j`. In a large system both predictions come first (a prediction
    /// reads neither the events nor the queue, so the result is the same), and the queue list `i` joins is
    /// fetched while `j` is predicted.
    #[inline]
    fn repredict_pair(&mut self, i: usize, j: usize) {
        if !self.prefetches() {
            // Small systems: one after the other (measured faster there; the queue is in cache).
            self.repredict(i);
            self.repredict(j);
            return;
        }
        let ei = self.predict(i);
        self.prefetch_queue_link(ei.time);
        let ej = self.predict(j);
        self.set_event(i, ei);
        self.set_event(j, ej);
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
        self.run_events(target_disk_collisions, time_limit, self.prefetches());
    }

    /// [`Engine::run_until`], with the prefetch of the events ahead on or off (it changes no value).
    fn run_events(&mut self, target_disk_collisions: u64, time_limit: f64, prefetch: bool) {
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
            if prefetch {
                self.prefetch_ahead();
            }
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
        self.repredict_pair(i, j);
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
        self.set_event(i, e);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prefetch of a large system changes no value: from one state, the same events with and without it
    /// give bitwise the same disks, events and queue, under both kick schedules.
    #[test]
    fn prefetch_changes_nothing() {
        for schedule in [KickSchedule::PerDisk, KickSchedule::Global] {
            let point = StatePoint::new(0.24, 0.8).unwrap();
            let geometry = Configuration::reference_pair(520.0, 10.0, 30.0).unwrap();
            let settings = MdSettings {
                samples: 0,
                schedule,
                ..MdSettings::default()
            };
            let mut with = Engine::new(&point, &geometry, &settings, 11).unwrap();
            let n = with.disk_count();
            assert!(n >= prefetch::PREFETCH_FROM_DISKS && with.prefetches());
            let mut without = with.clone();
            with.run_events(3 * n as u64, f64::MAX, true);
            without.run_events(3 * n as u64, f64::MAX, false);
            assert_eq!(with.counters, without.counters);
            assert_eq!(with.time.to_bits(), without.time.to_bits());
            for (a, b) in with.disks.iter().zip(&without.disks) {
                let bits = |d: &Disk| [d.x, d.y, d.vx, d.vy, d.time].map(f64::to_bits);
                assert_eq!((bits(a), a.counter), (bits(b), b.counter));
            }
            assert_eq!(
                serde_json::to_string(&with.queue).unwrap(),
                serde_json::to_string(&without.queue).unwrap()
            );
            assert_eq!(
                serde_json::to_string(&with.events).unwrap(),
                serde_json::to_string(&without.events).unwrap()
            );
            with.validate_state().unwrap();
        }
    }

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
