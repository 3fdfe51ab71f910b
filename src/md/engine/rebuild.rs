//! The full re-prediction: every disk streamed and copied cell by cell into a scratch buffer, every stencil pair
//! evaluated once, the queue rebuilt.

use super::cells::Grid;
use super::{Disk, Engine, Event, EventKind, NEVER, NO_PARTNER};
use crate::md::prediction::{contact_time_branchless, contact_time_two};

/// Scratch space of [`Engine::rebuild_events`]: the disks copied cell by cell (row-major), the stencil pairs
/// to test, and the earliest collision found so far for each copy. Kept between rebuilds for its allocations.
#[derive(Debug, Clone, Default)]
pub(super) struct RebuildBuffer {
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

    /// Find the earliest contact of every copy with its forward stencil partners (same cell, and the four
    /// forward neighbour cells; `n` cells per side, box side `l`): away from the periodic edges the partners
    /// are listed as two contiguous runs and tested in one long loop, at the edges tested directly with the
    /// periodic shifts.
    fn test_stencil_pairs(&mut self, n: usize, l: f64, contact: f64) {
        let count = self.id.len();
        // Room for about six forward pairs per disk (3.8 at phi = 0.66) and the strides written ahead of the
        // pair count; a copy past it is tested directly.
        let room = 6 * count + RUN_SAME_ROW + RUN_ABOVE + 2;
        if self.pairs.len() < room {
            self.pairs.resize(room, [0, 0]);
        }
        let mut m = 0usize;
        for p in 0..count {
            let c = self.cell[p] as usize;
            if !self.edge[p] {
                let own_end = self.start[c + 2] as usize;
                let (b0, b1) = (
                    self.start[c + n - 1] as usize,
                    self.start[c + n + 2] as usize,
                );
                let (la, lb) = (own_end - p - 1, b1 - b0);
                if la <= RUN_SAME_ROW && lb <= RUN_ABOVE && m + RUN_SAME_ROW + RUN_ABOVE + 2 <= room
                {
                    let p32 = p as u32;
                    for (k, pair) in self.pairs[m..m + RUN_SAME_ROW].iter_mut().enumerate() {
                        *pair = [p32, p32 + 1 + k as u32];
                    }
                    m += la;
                    for (k, pair) in self.pairs[m..m + RUN_ABOVE].iter_mut().enumerate() {
                        *pair = [p32, (b0 + k) as u32];
                    }
                    m += lb;
                } else {
                    self.test_run(p, p + 1, own_end, 0.0, 0.0, contact);
                    self.test_run(p, b0, b1, 0.0, 0.0, contact);
                }
            } else {
                let (cx, cy) = (c % n, c / n);
                self.test_run(p, p + 1, self.start[c + 1] as usize, 0.0, 0.0, contact);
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
                    let (o0, o1) = (self.start[other] as usize, self.start[other + 1] as usize);
                    self.test_run(p, o0, o1, sx, sy, contact);
                }
            }
        }
        self.test_pairs(m, contact);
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

impl Engine {
    /// Re-predict every disk and rebuild the queue (after a global change of velocities).
    ///
    /// All disks are first streamed to the current time and copied, cell by cell in row-major order, into a
    /// scratch buffer. Every pair of the stencil is then evaluated once (same cell, and the four forward
    /// neighbour cells), which halves the cost of a full re-prediction. Away from the periodic edges the
    /// forward partners of a copy are two contiguous runs of the buffer (the rest of its own cell and the
    /// next cell of the row; the three cells above), listed by fixed-length writes and tested in one long
    /// loop; at the edges they are tested directly with the periodic shifts.
    pub(super) fn rebuild_events(&mut self) {
        self.synchronise();
        let count = self.disks.len();
        let n = self.grid.per_side;
        let mut soa = std::mem::take(&mut self.rebuild_buffer);
        soa.fill(&self.grid, &self.disks);
        soa.test_stencil_pairs(n, self.box_side, self.contact);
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
}
