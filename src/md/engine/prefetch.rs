//! Software prefetch for large systems: the events to come are read from the calendar queue's buckets ahead of
//! the current one, and what each will load is requested from memory a few events before it is processed.
//!
//! Past the last-level cache (a few MB, about 30 000 disks at phi = 0.24) every event starts at a random place
//! of the box, and its loads form a chain of dependent misses: the disk and its event record, then its stencil's
//! cell lists (found from the disk's cell), then the neighbours' disks (found from the lists). Each link costs a
//! full memory latency. The queue already knows which disks come next, so the chain can be walked ahead of
//! time, one link per bucket the front moves on:
//!
//! * five and four buckets ahead: the disks' records, their event records and their queue links (five ahead
//!   only the bucket's first disk, since walking the list needs that disk's link);
//! * three buckets ahead: the cell lists of their stencils (and obstacle offsets) and their event partners;
//! * two buckets ahead: the disks listed in those cells, and the cell lists of a collision partner's stencil;
//! * one bucket ahead: the disks listed in the partner's cells.
//!
//! The kicks' random partner is the generator's next draw, so the partner of the next kick is known as soon as
//! the current kick has drawn its increments; its chain is walked one link per event.
//!
//! A prefetch is a hint: it changes no value, so the trajectories are those without it (bitwise).

use super::cells::FAST_CAPACITY;
use super::{Disk, Engine, EventKind};
use rand::RngExt;

/// Systems from this many disks on prefetch: a margin below the size where the working set (about 270 bytes per
/// disk at phi = 0.24, 200 at 0.66) outgrows the part of the last-level cache the measured machines serve fast
/// (about 8 MB, i.e. 30 000 disks at phi = 0.24; data/benchmarks/md.md). Smaller systems take no look-ahead.
pub(super) const PREFETCH_FROM_DISKS: usize = 20_000;

/// Disks taken from each bucket ahead (the buckets at the front hold about two).
const PER_BUCKET: usize = 4;

/// How far ahead (buckets) the bucket heads are fetched.
const SENTINELS_AHEAD: u64 = 64;

/// Bucket steps of the front handled at one event (the front skips empty buckets).
const MAX_STEPS: u64 = 4;

/// The crate's second `unsafe` (beside the SSE2 times of impact of `md::prediction`): the prefetch intrinsic is a
/// `#[target_feature]` function.
#[allow(unsafe_code)]
mod hint {
    /// Ask for the cache line holding `value` (no effect on any value).
    #[inline(always)]
    pub(super) fn prefetch<T>(value: &T) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: a prefetch never faults and writes nothing; the address is that of a live reference.
        unsafe {
            std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
                value as *const T as *const i8,
            )
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = value;
    }
}
use hint::prefetch;

/// Where the walk of the next kick partner's chain stands.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct KickAhead {
    /// The generator's next partner draw (the partner is this disk or the next one).
    disk: u32,
    /// Links still to walk: 2 = the cell lists, 1 = the neighbours, 0 = done.
    stage: u8,
}

impl Engine {
    /// Whether this system prefetches (the calendar queue, from [`PREFETCH_FROM_DISKS`] disks on).
    pub(super) fn prefetches(&self) -> bool {
        self.disks.len() >= PREFETCH_FROM_DISKS && self.queue.calendar().is_some()
    }

    /// One step of the prefetch, before the event at the front is processed: the next link of the kick
    /// partner's chain, and for each bucket the front has moved on by (up to [`MAX_STEPS`]), one link of each
    /// bucket ahead of it. Not inlined, so that the event loop of a small system stays as it was.
    #[inline(never)]
    pub(super) fn prefetch_ahead(&mut self) {
        match self.kick_ahead.stage {
            2 => self.prefetch_cells(self.kick_ahead.disk as usize),
            1 => self.prefetch_neighbours(self.kick_ahead.disk as usize),
            _ => {}
        }
        self.kick_ahead.stage = self.kick_ahead.stage.saturating_sub(1);
        let Some(queue) = self.queue.calendar() else {
            return;
        };
        let current = queue.current_bucket();
        if current == self.prefetched_bucket {
            return;
        }
        // Each bucket step of the front since the last look (after a jump only the last few matter; after a
        // rebuild, which may move the front back, one).
        let steps = if current > self.prefetched_bucket {
            (current - self.prefetched_bucket).min(MAX_STEPS)
        } else {
            1
        };
        let mut ahead = [0u32; PER_BUCKET];
        for back in (0..steps).rev() {
            // Buckets ahead of the front as it stood `back` steps ago (wrapping: the queue adds it to the
            // current bucket number).
            let offset = 0u64.wrapping_sub(back);
            let m = queue.peek_bucket(offset.wrapping_add(1), &mut ahead);
            for &d in &ahead[..m] {
                if let Some(p) = self.disk_partner(d as usize) {
                    self.prefetch_neighbours(p);
                }
            }
            let m = queue.peek_bucket(offset.wrapping_add(2), &mut ahead);
            for &d in &ahead[..m] {
                self.prefetch_neighbours(d as usize);
                if let Some(p) = self.disk_partner(d as usize) {
                    self.prefetch_cells(p);
                }
            }
            let m = queue.peek_bucket(offset.wrapping_add(3), &mut ahead);
            for &d in &ahead[..m] {
                self.prefetch_cells(d as usize);
            }
            let m = queue.peek_bucket(offset.wrapping_add(4), &mut ahead);
            for &d in &ahead[..m] {
                self.prefetch_disk(d as usize);
            }
            // Only the head five buckets ahead: walking its list would wait for the head's link.
            if let Some(d) = queue.bucket_head(offset.wrapping_add(5)) {
                self.prefetch_disk(d as usize);
            }
            // The bucket heads themselves, a line of sixteen at a time, well ahead.
            if let Some(head) = queue.sentinel_ahead(offset.wrapping_add(SENTINELS_AHEAD)) {
                prefetch(head);
            }
        }
        self.prefetched_bucket = current;
    }

    /// After a kick has drawn its increments: the generator's next partner draw, and the first link of its
    /// chain (the disk records of the two possible partners).
    #[inline(never)]
    pub(super) fn prefetch_next_kick_partner(&mut self) {
        let n = self.disks.len();
        let j = self.rng.clone().random_range(0..n - 1);
        self.prefetch_disk(j);
        self.prefetch_disk(j + 1);
        self.kick_ahead = KickAhead {
            disk: j as u32,
            stage: 2,
        };
    }

    /// The disk that `d`'s event collides with, if it is a disk collision (its stencil is scanned too).
    #[inline(always)]
    fn disk_partner(&self, d: usize) -> Option<usize> {
        let event = self.events.get(d)?;
        (event.kind == EventKind::Disk).then_some(event.partner as usize)
    }

    /// The queue list that an event at `time` joins.
    #[inline(always)]
    pub(super) fn prefetch_queue_link(&self, time: f64) {
        if let Some(link) = self.queue.calendar().and_then(|q| q.link_for(time)) {
            prefetch(link);
        }
    }

    /// First link: the disk's record, its event record and its queue entry.
    #[inline(always)]
    fn prefetch_disk(&self, d: usize) {
        if let (Some(disk), Some(event)) = (self.disks.get(d), self.events.get(d)) {
            prefetch(disk);
            prefetch(event);
            prefetch(&event.candidate_counter);
        }
        if let Some((time, next, previous)) = self.queue.calendar().and_then(|q| q.entry(d)) {
            prefetch(time);
            prefetch(next);
            prefetch(previous);
        }
    }

    /// The member-list offsets of the three rows (three cells each) of the stencil that `d`'s event will scan,
    /// and the index of its centre cell; `None` off the interior or for cells wider than the fast gather's.
    #[inline(always)]
    fn stencil_rows(&self, d: usize) -> Option<([usize; 3], usize)> {
        let (disk, event) = (self.disks.get(d)?, self.events.get(d)?);
        let grid = &self.grid;
        let n = grid.per_side;
        let (cx, cy) = stencil_centre(disk, event.kind);
        if grid.capacity != FAST_CAPACITY || !interior(cx, cy, n) {
            return None;
        }
        let base = |row: usize| (row * n + cx - 1) * (FAST_CAPACITY + 1);
        Some(([base(cy - 1), base(cy), base(cy + 1)], cy * n + cx))
    }

    /// Second link: the cell lists of the disk's stencil (interior cells; three rows of three cells), the
    /// obstacle offsets of its cell and the disks its event names.
    #[inline(always)]
    fn prefetch_cells(&self, d: usize) {
        let grid = &self.grid;
        if let Some((rows, centre)) = self.stencil_rows(d) {
            for base in rows {
                // Three cells of 32 bytes: at most three lines.
                for at in [base, base + 12, base + 3 * (FAST_CAPACITY + 1) - 1] {
                    if let Some(slot) = grid.members.get(at) {
                        prefetch(slot);
                    }
                }
            }
            if let Some(start) = grid.obstacle_start.get(centre) {
                prefetch(start);
            }
        }
        if let Some(event) = self.events.get(d) {
            for partner in [event.partner, event.candidate_partner] {
                if let Some(p) = self.disks.get(partner as usize) {
                    prefetch(p);
                }
            }
        }
    }

    /// Third link: the disks listed in the stencil's cells (interior cells, the first slots of each).
    #[inline(always)]
    fn prefetch_neighbours(&self, d: usize) {
        let Some((rows, _)) = self.stencil_rows(d) else {
            return;
        };
        let stride = FAST_CAPACITY + 1;
        for base in rows {
            let Some(cells) = self.grid.members.get(base..base + 3 * stride) else {
                return;
            };
            for cell in cells.chunks_exact(stride) {
                let count = (cell[0] as usize).min(FAST_CAPACITY);
                for &m in &cell[1..1 + count] {
                    if let Some(neighbour) = self.disks.get(m as usize) {
                        prefetch(neighbour);
                    }
                }
            }
        }
    }
}

/// The centre of the stencil the disk's event will scan: its cell, or for a crossing the cell it enters (whose
/// stencil holds the cell it leaves). Off the grid (a wrap at the box edge) it is out of range and the caller
/// skips it.
#[inline(always)]
fn stencil_centre(disk: &Disk, kind: EventKind) -> (usize, usize) {
    let (cx, cy) = (disk.cell_x as usize, disk.cell_y as usize);
    let step = |c: usize, v: f64| if v > 0.0 { c + 1 } else { c.wrapping_sub(1) };
    match kind {
        EventKind::CrossX => (step(cx, disk.vx), cy),
        EventKind::CrossY => (cx, step(cy, disk.vy)),
        _ => (cx, cy),
    }
}

/// Whether the stencil of cell `(cx, cy)` lies inside a grid of `n` cells per side (no periodic shifts).
#[inline(always)]
fn interior(cx: usize, cy: usize, n: usize) -> bool {
    (1..n.saturating_sub(1)).contains(&cx) && (1..n.saturating_sub(1)).contains(&cy)
}
