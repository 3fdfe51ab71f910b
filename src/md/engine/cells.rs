//! The cell list: a square grid of cells at least one diameter wide with fixed-capacity member lists, the
//! intruders registered as obstacles in every cell whose disks can reach them, and the periodic re-sort of the
//! disks by cell.

use super::checks::check_memory;
use super::Engine;
use crate::error::{Error, Result};
use crate::geometry::minimum_image;
use serde::{Deserialize, Serialize};

/// Member slots per cell for the fast stencil gather (a cell is then `[count, 7 slots]`, 32 bytes).
pub(super) const FAST_CAPACITY: usize = 7;

/// The cell list: a square grid of cells at least one diameter wide, each with a fixed-capacity member list,
/// and the intruders registered as obstacles in every cell whose disks can reach them.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct Grid {
    pub(super) per_side: usize,
    /// Cell boundaries, `bounds[k] = k w`, with `bounds[per_side] = L` exactly.
    pub(super) bounds: Vec<f64>,
    pub(super) capacity: usize,
    /// Per cell: the member count, then `capacity` slots.
    pub(super) members: Vec<u32>,
    pub(super) obstacle_start: Vec<u32>,
    pub(super) obstacles: Vec<u32>,
}

impl Grid {
    pub(super) fn new(
        box_side: f64,
        min_width: f64,
        disk_radius: f64,
        intruders: &[Obstacle],
    ) -> Result<Self> {
        let per_side = (box_side / min_width).floor() as usize;
        // The narrowest cell is one diameter: a box below three of them is too small whatever the cell width.
        let least = 3.0 * 2.0 * disk_radius;
        if per_side < 3 && box_side < least {
            return Err(Error::out_of_range(
                "box_side",
                box_side,
                format!(
                    "box_side >= {} (three cells of one disk diameter, the narrowest cell width)",
                    crate::error::show_value(least)
                ),
            ));
        }
        if per_side < 3 {
            // Either length can be the one to change: name both.
            return Err(Error::invalid(
                "box_side / cell_width",
                format!(
                    "the box (side {}) must hold at least 3 cells of width {} per side (L >= 3 cell widths: \
                     cell_width <= {} r, and at least 2 r)",
                    crate::error::show_value(box_side),
                    crate::error::show_value(min_width),
                    crate::error::show_value(box_side / 3.0 / disk_radius)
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

    pub(super) fn cell_of(&self, x: f64, y: f64) -> usize {
        let w = self.bounds[1];
        let cx = ((x / w) as usize).min(self.per_side - 1);
        let cy = ((y / w) as usize).min(self.per_side - 1);
        cy * self.per_side + cx
    }

    #[inline(always)]
    pub(super) fn insert(&mut self, cell: usize, disk: u32) {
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
    pub(super) fn remove(&mut self, cell: usize, disk: u32) {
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
    pub(super) fn members(&self, cell: usize) -> &[u32] {
        let base = cell * (self.capacity + 1);
        let n = self.members[base] as usize;
        &self.members[base + 1..base + 1 + n]
    }

    pub(super) fn clear(&mut self) {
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
pub(super) fn near_image(d: f64, box_side: f64) -> f64 {
    let half = 0.5 * box_side;
    let up = (d >= half) as u8 as f64;
    let down = (d < -half) as u8 as f64;
    d - box_side * up + box_side * down
}

/// An intruder as the engine sees it.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub(super) struct Obstacle {
    pub(super) center: [f64; 2],
    /// `R + r`.
    pub(super) contact: f64,
}

impl Engine {
    /// Put every disk (streamed to the current time and wrapped into the box) into the cell of its position.
    pub(super) fn rebuild_cells(&mut self) {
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
}
