//! The prediction of one disk's next event: its cell crossing, its own kick, the intruders registered in its
//! cell and a scan of (part of) the 3x3 stencil of cells, by a fast gather in the interior of a grid of narrow
//! cells or by the general path with the periodic shifts.

use super::cells::{near_image, FAST_CAPACITY};
use super::{Engine, Event, EventKind, NEVER, NO_PARTNER};
use crate::md::prediction::{
    contact_time, contact_time_branchless, contact_time_two, slab_exit_times,
};

/// Members copied per cell by the fast gather: a square cell narrower than `2 sqrt(2) r` holds at most 4
/// non-overlapping centres; a cell found fuller (rounding) sends the prediction to the general path.
const GATHER_PER_CELL: usize = 4;
/// Gather buffer: 9 cells of `GATHER_PER_CELL` members.
const GATHER: usize = 9 * GATHER_PER_CELL;

/// The disk being predicted: the current time, its position then, its velocity and its cell.
#[derive(Clone, Copy)]
struct Probe {
    t: f64,
    x: f64,
    y: f64,
    vx: f64,
    vy: f64,
    cx: usize,
    cy: usize,
}

/// The earliest event found so far: relative time, kind and partner.
type Found = (f64, EventKind, u32);

impl Engine {
    /// The next event of disk `i`, predicted from the current time (pure in the state): full 3x3 stencil.
    #[inline]
    pub(super) fn predict(&self, i: usize) -> Event {
        self.predict_scan(i, [0, 1, 2], [0, 1, 2], None)
    }

    /// Prediction scanning the stencil columns `columns` and rows `rows` (offsets 0, 1, 2 for -1, 0, +1) and
    /// taking the earlier of what it finds and a still-valid `candidate` `(time, partner, counter)`.
    #[inline(always)]
    pub(super) fn predict_scan<const NX: usize, const NY: usize>(
        &self,
        i: usize,
        columns: [usize; NX],
        rows: [usize; NY],
        candidate: Option<(f64, u32, u32)>,
    ) -> Event {
        let t = self.time;
        let d = &self.disks[i];
        let dt0 = t - d.time;
        let probe = Probe {
            t,
            x: d.x + d.vx * dt0,
            y: d.y + d.vy * dt0,
            vx: d.vx,
            vy: d.vy,
            cx: d.cell_x as usize,
            cy: d.cell_y as usize,
        };
        let own = self.own_events(&probe, d.next_kick);
        let grid = &self.grid;
        let n = grid.per_side;
        let interior = probe.cx >= 1 && probe.cx + 1 < n && probe.cy >= 1 && probe.cy + 1 < n;
        // Fast path: copy the first `GATHER_PER_CELL` slots of every stencil cell unconditionally into one
        // buffer and advance by the member count (no loop per cell, so no mispredicted loop exits), then test
        // the gathered disks in one loop. No periodic shifts in the interior.
        let mut gathered = [0u32; GATHER];
        let fast = interior && grid.capacity == FAST_CAPACITY;
        let (m, full) = if fast {
            self.gather(&probe, columns, rows, &mut gathered)
        } else {
            (0, false)
        };
        let nearest = if fast && !full {
            self.nearest_gathered(&probe, &gathered, m)
        } else {
            self.nearest_general(&probe, columns, rows, interior)
        };
        self.choose(&probe, own, nearest, candidate)
    }

    /// The earliest of the cell crossing, the own kick at `next_kick` and the intruders registered in the
    /// probe's cell ([`EventKind::Idle`] at [`NEVER`] if none).
    #[inline(always)]
    fn own_events(&self, probe: &Probe, next_kick: f64) -> Found {
        let &Probe {
            t,
            x,
            y,
            vx,
            vy,
            cx,
            cy,
        } = probe;
        let grid = &self.grid;
        let cell = cy * grid.per_side + cx;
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
        let s = next_kick - t;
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
        (best, kind, partner)
    }

    /// The fast gather of an interior probe in a grid of [`FAST_CAPACITY`] slots: the members of the stencil
    /// cells copied into `gathered`; returns their count and whether some cell held more than
    /// [`GATHER_PER_CELL`] (then the general path must scan).
    #[inline(always)]
    fn gather<const NX: usize, const NY: usize>(
        &self,
        probe: &Probe,
        columns: [usize; NX],
        rows: [usize; NY],
        gathered: &mut [u32; GATHER],
    ) -> (usize, bool) {
        let grid = &self.grid;
        let n = grid.per_side;
        let (cx, cy) = (probe.cx, probe.cy);
        let mut m = 0usize;
        let mut full = false;
        for oy in rows {
            let row = (cy + oy - 1) * n;
            for ox in columns {
                let base = (row + cx + ox - 1) * (FAST_CAPACITY + 1);
                let cell = &grid.members[base..base + FAST_CAPACITY + 1];
                let count = cell[0] as usize;
                full |= count > GATHER_PER_CELL;
                let at = m.min(GATHER - GATHER_PER_CELL);
                gathered[at..at + GATHER_PER_CELL].copy_from_slice(&cell[1..1 + GATHER_PER_CELL]);
                m = at + count.min(GATHER_PER_CELL);
            }
        }
        (m, full)
    }

    /// The earliest contact (relative time, partner; [`NEVER`] and [`NO_PARTNER`] if none) with the first `m`
    /// gathered disks, two at a time (vector square root and division).
    #[inline(always)]
    fn nearest_gathered(&self, probe: &Probe, gathered: &[u32; GATHER], m: usize) -> (f64, u32) {
        let &Probe {
            t, x, y, vx, vy, ..
        } = probe;
        let contact = self.contact;
        let mut best_disk = NEVER;
        let mut best_partner = NO_PARTNER;
        // A second lane past `m` holds some valid disk index of the buffer and is masked to "never". The
        // minimum is taken in buffer order.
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
        (best_disk, best_partner)
    }

    /// The earliest contact (relative time, partner) with the members of the stencil cells `columns` x `rows`,
    /// cell by cell, with the periodic shifts where the probe is not `interior`.
    #[inline(always)]
    fn nearest_general<const NX: usize, const NY: usize>(
        &self,
        probe: &Probe,
        columns: [usize; NX],
        rows: [usize; NY],
        interior: bool,
    ) -> (f64, u32) {
        let &Probe {
            t,
            x,
            y,
            vx,
            vy,
            cx,
            cy,
        } = probe;
        let grid = &self.grid;
        let n = grid.per_side;
        let l = self.box_side;
        let contact = self.contact;
        let mut best_disk = NEVER;
        let mut best_partner = NO_PARTNER;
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
        (best_disk, best_partner)
    }

    /// The event: the earlier of the own events `own` and the disk collision, the nearest found by the scan
    /// `(relative time, partner)` or the still-valid `candidate` `(time, partner, counter)`.
    #[inline(always)]
    fn choose(
        &self,
        probe: &Probe,
        own: Found,
        nearest: (f64, u32),
        candidate: Option<(f64, u32, u32)>,
    ) -> Event {
        let t = probe.t;
        let (best, kind, partner) = own;
        let (best_disk, mut best_partner) = nearest;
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
}
