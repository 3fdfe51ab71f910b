//! Checks of a state: the memory a state needs, a state read from a file (before anything touches it) and the
//! invariants of the module docs of [`crate::md::engine`].

use super::cells::Grid;
use super::{Engine, EventKind, NEVER, NO_PARTNER};
use crate::error::{Error, Result};
use crate::geometry::minimum_image;
use std::path::Path;

/// Memory per disk of a state (disk, event, queue entries, cell slots, scratch of the re-prediction and of the
/// initial placement), generously rounded up.
const BYTES_PER_DISK: f64 = 1024.0;

/// The memory this machine can give (`MemAvailable`), or 8 GiB where it cannot be read.
fn available_memory() -> f64 {
    crate::io::fs::read_to_string(Path::new("/proc/meminfo"))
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

impl Engine {
    /// Check a state read from a file before anything else touches it: every number finite and in range, every
    /// index (disk, intruder, cell, queue slot) in range, every disk listed exactly once in the cell it records,
    /// the cell list the one `cell_width` (in `r`) gives, and the queue holding every disk's event time. After
    /// this, [`Engine::validate_state`] and the event loop index nothing out of range.
    ///
    /// # Errors
    /// A message naming the first field found wrong.
    pub fn check_restored(&self, cell_width: f64) -> std::result::Result<(), String> {
        self.check_parameters()?;
        let n = self.disks.len();
        if !(2..u32::MAX as usize / 2).contains(&n) {
            return Err(format!("{n} disks"));
        }
        self.check_cells(cell_width)?;
        self.check_events()?;
        let times: Vec<f64> = self.events.iter().map(|e| e.time).collect();
        self.queue.check_restored(&times)?;
        Ok(())
    }

    /// The scalar parameters and the intruders of a restored state (part of [`Engine::check_restored`]).
    fn check_parameters(&self) -> std::result::Result<(), String> {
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
        Ok(())
    }

    /// The disks and the cell list of a restored state: the cell list the one `cell_width` gives, every disk
    /// finite, in a cell of the grid and listed exactly once in it (part of [`Engine::check_restored`]).
    fn check_cells(&self, cell_width: f64) -> std::result::Result<(), String> {
        let n = self.disks.len();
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
        Ok(())
    }

    /// The events of a restored state: one per disk, finite times, partners in range (part of
    /// [`Engine::check_restored`]).
    fn check_events(&self) -> std::result::Result<(), String> {
        let n = self.disks.len();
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
        self.check_membership()?;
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
        self.check_overlaps()
    }

    /// No two disks closer than the contact distance (relative tolerance 1e-9), all pairs (part of
    /// [`Engine::validate_state`]).
    fn check_overlaps(&self) -> Result<()> {
        let fail = |m: String| Err(Error::numerical("md validate_state", m));
        let l = self.box_side;
        let tolerance = 1e-9 * self.contact;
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

    /// Every disk listed in the cell it records, and the cell list holding one entry per disk (part of
    /// [`Engine::validate_state`]).
    fn check_membership(&self) -> Result<()> {
        let fail = |m: String| Err(Error::numerical("md validate_state", m));
        let n = self.grid.per_side;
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
        Ok(())
    }
}

/// `Ok` if `v` is finite, else a message naming `name`.
fn finite(name: &str, v: f64) -> std::result::Result<(), String> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(format!("{name} = {v} is not finite"))
    }
}

/// `Ok` if `v` is a positive finite number, else a message naming `name`.
fn positive(name: &str, v: f64) -> std::result::Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!("{name} = {v} is not a positive number"))
    }
}
