//! The event queue: an indexed 4-ary min-heap holding exactly one entry (its next event time) per disk.
//! It knows no geometry: entries are `(time, disk)`; [`EventQueue::update`] moves a disk's entry after a
//! re-prediction. Ties are broken by disk index, so the order is deterministic.

use serde::{Deserialize, Serialize};

/// Children per node (4: half the depth of a binary heap, one cache line of children).
const ARITY: usize = 4;

/// Indexed 4-ary heap of `(time, disk)` with one entry per disk.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct EventQueue {
    heap: Vec<(f64, u32)>,
    position: Vec<u32>,
}

#[inline(always)]
fn less(a: (f64, u32), b: (f64, u32)) -> bool {
    a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
}

impl EventQueue {
    /// Build a heap from the event time of every disk (`times[i]` for disk `i`), in O(N).
    pub fn build(times: &[f64]) -> Self {
        let heap: Vec<(f64, u32)> = times
            .iter()
            .enumerate()
            .map(|(i, &t)| (t, i as u32))
            .collect();
        let mut queue = EventQueue {
            position: vec![0; heap.len()],
            heap,
        };
        for (slot, entry) in queue.heap.iter().enumerate() {
            queue.position[entry.1 as usize] = slot as u32;
        }
        if queue.heap.len() > 1 {
            for slot in (0..queue.heap.len().div_ceil(ARITY)).rev() {
                queue.sift_down(slot);
            }
        }
        queue
    }

    /// Number of disks.
    pub fn len(&self) -> usize {
        self.heap.len()
    }

    /// True if there are no disks.
    pub fn is_empty(&self) -> bool {
        self.heap.is_empty()
    }

    /// The earliest `(time, disk)`, if any.
    #[inline(always)]
    pub fn top(&self) -> Option<(f64, u32)> {
        self.heap.first().copied()
    }

    /// The time currently stored for `disk`.
    pub fn time_of(&self, disk: usize) -> f64 {
        self.heap[self.position[disk] as usize].0
    }

    /// Change the time of `disk`'s entry and restore the heap order.
    #[inline]
    pub fn update(&mut self, disk: usize, time: f64) {
        let slot = self.position[disk] as usize;
        let old = self.heap[slot].0;
        self.heap[slot].0 = time;
        if time < old {
            self.sift_up(slot);
        } else {
            self.sift_down(slot);
        }
    }

    #[inline(always)]
    fn sift_up(&mut self, mut slot: usize) {
        let entry = self.heap[slot];
        while slot > 0 {
            let parent = (slot - 1) / ARITY;
            let p = self.heap[parent];
            if !less(entry, p) {
                break;
            }
            self.heap[slot] = p;
            self.position[p.1 as usize] = slot as u32;
            slot = parent;
        }
        self.heap[slot] = entry;
        self.position[entry.1 as usize] = slot as u32;
    }

    #[inline(always)]
    fn sift_down(&mut self, mut slot: usize) {
        let n = self.heap.len();
        let entry = self.heap[slot];
        loop {
            let first = ARITY * slot + 1;
            if first >= n {
                break;
            }
            let last = (first + ARITY).min(n);
            let mut child = first;
            let mut c = self.heap[first];
            for k in first + 1..last {
                let h = self.heap[k];
                if less(h, c) {
                    c = h;
                    child = k;
                }
            }
            if !less(c, entry) {
                break;
            }
            self.heap[slot] = c;
            self.position[c.1 as usize] = slot as u32;
            slot = child;
        }
        self.heap[slot] = entry;
        self.position[entry.1 as usize] = slot as u32;
    }

    /// Check the heap property and the index (used by `validate_state`).
    pub fn is_consistent(&self) -> bool {
        if self.position.len() != self.heap.len() {
            return false;
        }
        for (slot, &(_, disk)) in self.heap.iter().enumerate() {
            if disk as usize >= self.position.len() || self.position[disk as usize] as usize != slot
            {
                return false;
            }
            if slot > 0 && less(self.heap[slot], self.heap[(slot - 1) / ARITY]) {
                return false;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn pops_in_order_under_updates() {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(3);
        let times: Vec<f64> = (0..257).map(|_| rng.random::<f64>()).collect();
        let mut q = EventQueue::build(&times);
        assert!(q.is_consistent());
        for _ in 0..2000 {
            let d = rng.random_range(0..257usize);
            q.update(d, rng.random::<f64>() * 2.0);
            assert!(q.is_consistent());
        }
        let (t, _) = q.top().unwrap();
        for d in 0..257 {
            assert!(q.time_of(d) >= t);
        }
    }
}

/// A calendar queue (Brown 1988) of `(time, disk)` with one entry per disk: a ring of buckets of width `w`
/// covering a window of `buckets * w` from the current bucket, unsorted within a bucket (a bucket holds about
/// two entries), and an overflow list beyond the window. Insert, remove and pop are O(1) on average. The width
/// is set when the queue is built, from the mean delay of the events.
///
/// The buckets are intrusive doubly linked lists without branches: node `d < N` is disk `d`, node `N` is a
/// shared end marker (its `previous` slot absorbs the writes of unlinking a last element) and node `N + 1 + b`
/// is the head sentinel of bucket `b` (the last bucket is the overflow list), so linking and unlinking never
/// test for the ends of a list (those tests were coin tosses, a quarter of all mispredicted branches).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct CalendarQueue {
    width: f64,
    /// `1 / width`: bucket numbers are `floor(t * inverse_width)` everywhere (a multiplication instead of a
    /// division on the hot path; still monotonic in `t`, which is all the queue needs).
    inverse_width: f64,
    mask: u64,
    /// Absolute bucket number of the current bucket.
    current: u64,
    times: Vec<f64>,
    /// Successor of each node (disks, end marker, bucket sentinels).
    next: Vec<u32>,
    /// Predecessor of each disk node and of the end marker (a disk's predecessor is a disk or a sentinel).
    previous: Vec<u32>,
}

impl CalendarQueue {
    /// Build from the event time of every disk, at current time `now`.
    pub fn build(times: &[f64], now: f64) -> Self {
        let mut queue = CalendarQueue::default();
        queue.rebuild(times, now);
        queue
    }

    /// Rebuild in place from the event time of every disk, at current time `now` (the same queue as
    /// [`CalendarQueue::build`], keeping the allocations).
    pub fn rebuild(&mut self, times: &[f64], now: f64) {
        let n = times.len().max(1);
        let (mut sum, mut finite) = (0.0, 0usize);
        for &t in times {
            if t < f64::MAX / 2.0 {
                sum += t - now;
                finite += 1;
            }
        }
        let mean = if finite == 0 {
            1.0
        } else {
            (sum / finite as f64).max(1e-12)
        };
        // About two entries per bucket; a window of 8 N buckets (16 mean event delays).
        let width = 2.0 * mean / n as f64;
        let count = (8 * n).next_power_of_two().max(16);
        let disks = times.len();
        let end = disks as u32;
        let inverse_width = 1.0 / width;
        self.width = width;
        self.inverse_width = inverse_width;
        self.mask = count as u64 - 1;
        self.current = (now * inverse_width).floor().max(0.0) as u64;
        self.times.clear();
        self.times.extend_from_slice(times);
        self.next.clear();
        self.next.resize(disks + 1 + count + 1, end);
        self.previous.clear();
        self.previous.resize(disks + 1, end);
        for disk in 0..disks {
            self.insert(disk as u32);
        }
    }

    /// Number of disks.
    pub fn len(&self) -> usize {
        self.times.len()
    }
    /// True if empty.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
    /// The time stored for `disk`.
    pub fn time_of(&self, disk: usize) -> f64 {
        self.times[disk]
    }

    #[inline(always)]
    fn absolute_bucket(&self, time: f64) -> u64 {
        let b = time * self.inverse_width;
        // Beyond 2^62 buckets everything is overflow anyway; below it the cheap signed conversion is exact
        // (an f64 to u64 conversion costs a branch and two conversions on x86-64).
        if b >= 4.6e18 {
            u64::MAX
        } else {
            (b.max(0.0) as i64 as u64).max(self.current)
        }
    }

    /// The end marker node.
    #[inline(always)]
    fn end(&self) -> u32 {
        self.times.len() as u32
    }

    /// The sentinel node of bucket `bucket` (`buckets` = the overflow list).
    #[inline(always)]
    fn sentinel(&self, bucket: usize) -> usize {
        self.times.len() + 1 + bucket
    }

    /// The overflow list's bucket number.
    #[inline(always)]
    fn overflow(&self) -> usize {
        self.mask as usize + 1
    }

    #[inline(always)]
    fn link(&mut self, disk: u32, bucket: usize) {
        let s = self.sentinel(bucket);
        let head = self.next[s];
        self.next[disk as usize] = head;
        self.previous[disk as usize] = s as u32;
        self.previous[head as usize] = disk;
        self.next[s] = disk;
    }

    /// The list (bucket, or the overflow list beyond the window) that an entry at `time` joins.
    #[inline(always)]
    fn list_for(&self, time: f64) -> usize {
        let b = self.absolute_bucket(time);
        if b > self.current.saturating_add(self.mask) {
            self.overflow()
        } else {
            (b & self.mask) as usize
        }
    }

    #[inline(always)]
    fn insert(&mut self, disk: u32) {
        let list = self.list_for(self.times[disk as usize]);
        self.link(disk, list);
    }

    #[inline(always)]
    fn remove(&mut self, disk: u32) {
        let d = disk as usize;
        let (p, n) = (self.previous[d], self.next[d]);
        self.next[p as usize] = n;
        self.previous[n as usize] = p;
    }

    /// Change the time of `disk`'s entry.
    #[inline]
    pub fn update(&mut self, disk: usize, time: f64) {
        self.remove(disk as u32);
        self.times[disk] = time;
        self.insert(disk as u32);
    }

    /// Absolute number of the current bucket (it only grows; a change means the front has moved on).
    #[inline(always)]
    pub fn current_bucket(&self) -> u64 {
        self.current
    }

    /// References to `disk`'s time and links (for a prefetch of the entry before it is read or moved).
    #[inline(always)]
    pub fn entry(&self, disk: usize) -> Option<(&f64, &u32, &u32)> {
        Some((
            self.times.get(disk)?,
            self.next.get(disk)?,
            self.previous.get(disk)?,
        ))
    }

    /// The head link of the bucket `ahead` buckets after the current one (for a prefetch).
    #[inline(always)]
    pub fn sentinel_ahead(&self, ahead: u64) -> Option<&u32> {
        let index = (self.current.wrapping_add(ahead) & self.mask) as usize;
        self.next.get(self.sentinel(index))
    }

    /// The head link of the list an entry at `time` would join (for a prefetch before
    /// [`CalendarQueue::update`]).
    #[inline(always)]
    pub fn link_for(&self, time: f64) -> Option<&u32> {
        self.next.get(self.sentinel(self.list_for(time)))
    }

    /// The first disk of the bucket `ahead` buckets after the current one, if any (see
    /// [`CalendarQueue::peek_bucket`]).
    #[inline(always)]
    pub fn bucket_head(&self, ahead: u64) -> Option<u32> {
        let head = *self.sentinel_ahead(ahead)?;
        (head != self.end()).then_some(head)
    }

    /// The first disks (up to `out.len()`, in list order) of the bucket `ahead` buckets after the current
    /// one, written to `out`; returns how many. For a prefetch of the events to come: the list may hold
    /// entries of a later round of the ring, and it changes as disks are re-predicted.
    #[inline]
    pub fn peek_bucket(&self, ahead: u64, out: &mut [u32]) -> usize {
        let end = self.end();
        let mut d = self.bucket_head(ahead).unwrap_or(end);
        let mut m = 0;
        while d != end && m < out.len() {
            out[m] = d;
            m += 1;
            d = self.next[d as usize];
        }
        m
    }

    /// The earliest `(time, disk)`, advancing the current bucket as needed.
    #[inline]
    pub fn top(&mut self) -> Option<(f64, u32)> {
        if self.times.is_empty() {
            return None;
        }
        let end = self.end();
        let mut empty_steps = 0u64;
        loop {
            let index = (self.current & self.mask) as usize;
            let mut d = self.next[self.sentinel(index)];
            if d != end {
                let mut best = (self.times[d as usize], d);
                d = self.next[d as usize];
                while d != end {
                    let e = (self.times[d as usize], d);
                    // A select, not a branch: which of two entries is earlier is a coin toss.
                    let earlier = (e.0 < best.0) | ((e.0 == best.0) & (e.1 < best.1));
                    best = if earlier { e } else { best };
                    d = self.next[d as usize];
                }
                return Some(best);
            }
            self.current += 1;
            empty_steps += 1;
            let ring_empty = empty_steps > self.mask;
            if (self.current & self.mask) == 0 || ring_empty {
                self.refill_from_overflow(ring_empty);
                empty_steps = 0;
            }
        }
    }

    /// Move overflow entries that now fall in the window into buckets; if `jump`, first move the current
    /// bucket to the earliest overflow entry (the ring was empty).
    fn refill_from_overflow(&mut self, jump: bool) {
        let end = self.end();
        let s = self.sentinel(self.overflow());
        if self.next[s] == end {
            return;
        }
        let mut pending = Vec::new();
        let mut d = self.next[s];
        while d != end {
            pending.push(d);
            d = self.next[d as usize];
        }
        self.next[s] = end;
        if jump {
            let earliest = pending
                .iter()
                .map(|&d| self.times[d as usize])
                .fold(f64::MAX, f64::min);
            let b = (earliest * self.inverse_width).min(1.8e19) as u64;
            self.current = self.current.max(b);
        }
        for d in pending {
            self.insert(d);
        }
    }

    /// Check a queue read from a file: sizes, every link a node of the queue, a power-of-two ring, finite
    /// widths, then [`CalendarQueue::is_consistent`].
    pub fn check_restored(&self) -> bool {
        let buckets = self.mask.checked_add(1);
        let Some(buckets) = buckets.filter(|b| b.is_power_of_two() && *b <= 1 << 40) else {
            return false;
        };
        let disks = self.times.len();
        let nodes = disks + 1 + buckets as usize + 1;
        self.width.is_finite()
            && self.width > 0.0
            && self.inverse_width.is_finite()
            && self.inverse_width > 0.0
            && self.next.len() == nodes
            && self.previous.len() == disks + 1
            && self
                .next
                .iter()
                .chain(&self.previous)
                .all(|&v| (v as usize) < nodes)
            && self.previous[..disks].iter().all(|&v| v as usize != disks)
            && self.is_consistent()
    }

    /// Check the lists (used by `validate_state`): every disk reachable exactly once from a bucket sentinel,
    /// with consistent back links.
    pub fn is_consistent(&self) -> bool {
        let disks = self.times.len();
        let end = self.end();
        if self.next.len() != disks + 1 + self.overflow() + 1 || self.previous.len() != disks + 1 {
            return false;
        }
        let mut seen = vec![false; disks];
        for b in 0..=self.overflow() {
            let s = self.sentinel(b) as u32;
            let mut previous = s;
            let mut d = self.next[s as usize];
            while d != end {
                let i = d as usize;
                if i >= disks || seen[i] || self.previous[i] != previous {
                    return false;
                }
                seen[i] = true;
                previous = d;
                d = self.next[i];
            }
        }
        seen.iter().all(|&s| s)
    }
}

#[cfg(test)]
mod calendar_tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn calendar_pops_like_the_heap() {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(9);
        let n = 300;
        let times: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
        let mut heap = EventQueue::build(&times);
        let mut cal = CalendarQueue::build(&times, 0.0);
        let mut now = 0.0;
        for step in 0..20000 {
            let a = heap.top().unwrap();
            let b = cal.top().unwrap();
            assert_eq!(a, b, "step {step}");
            assert!(a.0 >= now);
            now = a.0;
            // Re-schedule the popped disk and, sometimes, another one; occasionally far away or never.
            let t = match step % 97 {
                0 => f64::MAX,
                1 => now + 1e4,
                _ => now + rng.random::<f64>() * 2.0,
            };
            heap.update(a.1 as usize, t);
            cal.update(a.1 as usize, t);
            let other = rng.random_range(0..n);
            let t2 = now + rng.random::<f64>();
            heap.update(other, t2);
            cal.update(other, t2);
        }
        assert!(cal.is_consistent());
    }
}

/// Which event queue the engine uses.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum QueueKind {
    /// Calendar queue (default: measured faster, see data/benchmarks/md.md).
    #[default]
    Calendar,
    /// Indexed 4-ary heap (the baseline).
    Heap,
}

/// The engine's event queue: either implementation behind one interface.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum Scheduler {
    /// Indexed heap.
    Heap(EventQueue),
    /// Calendar queue.
    Calendar(CalendarQueue),
}

impl Default for Scheduler {
    fn default() -> Self {
        Scheduler::Heap(EventQueue::default())
    }
}

impl Scheduler {
    /// Build a queue of the given kind from every disk's event time.
    pub fn build(kind: QueueKind, times: &[f64], now: f64) -> Self {
        match kind {
            QueueKind::Heap => Scheduler::Heap(EventQueue::build(times)),
            QueueKind::Calendar => Scheduler::Calendar(CalendarQueue::build(times, now)),
        }
    }

    /// Rebuild as [`Scheduler::build`], in place when the kind is unchanged (keeps the allocations).
    pub fn rebuild(&mut self, kind: QueueKind, times: &[f64], now: f64) {
        match (kind, &mut *self) {
            (QueueKind::Calendar, Scheduler::Calendar(q)) => q.rebuild(times, now),
            _ => *self = Scheduler::build(kind, times, now),
        }
    }

    /// The earliest entry.
    #[inline(always)]
    pub fn top(&mut self) -> Option<(f64, u32)> {
        match self {
            Scheduler::Heap(q) => q.top(),
            Scheduler::Calendar(q) => q.top(),
        }
    }
    /// Move `disk`'s entry to `time`.
    #[inline(always)]
    pub fn update(&mut self, disk: usize, time: f64) {
        match self {
            Scheduler::Heap(q) => q.update(disk, time),
            Scheduler::Calendar(q) => q.update(disk, time),
        }
    }
    /// The calendar queue, if that is the kind (the prefetch of large systems reads its buckets ahead).
    #[inline(always)]
    pub fn calendar(&self) -> Option<&CalendarQueue> {
        match self {
            Scheduler::Heap(_) => None,
            Scheduler::Calendar(q) => Some(q),
        }
    }
    /// Number of entries.
    pub fn len(&self) -> usize {
        match self {
            Scheduler::Heap(q) => q.len(),
            Scheduler::Calendar(q) => q.len(),
        }
    }
    /// True if empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Stored time of `disk`.
    pub fn time_of(&self, disk: usize) -> f64 {
        match self {
            Scheduler::Heap(q) => q.time_of(disk),
            Scheduler::Calendar(q) => q.time_of(disk),
        }
    }
    /// Earliest stored time by a full scan (for validation).
    pub fn earliest_time(&self) -> f64 {
        (0..self.len())
            .map(|d| self.time_of(d))
            .fold(f64::MAX, f64::min)
    }
    /// Check a queue read from a file against the event time of every disk (`times`): consistent, one entry
    /// per disk, every link in range, each disk's stored time its event's.
    ///
    /// # Errors
    /// A message saying what is wrong.
    pub fn check_restored(&self, times: &[f64]) -> std::result::Result<(), String> {
        let ok = match self {
            Scheduler::Heap(q) => q.len() == times.len() && q.is_consistent(),
            Scheduler::Calendar(q) => q.len() == times.len() && q.check_restored(),
        };
        if !ok {
            return Err("the event queue is inconsistent".into());
        }
        if (0..times.len()).any(|d| self.time_of(d).to_bits() != times[d].to_bits()) {
            return Err("the event queue disagrees with the disks' events".into());
        }
        Ok(())
    }

    /// Internal consistency.
    pub fn is_consistent(&self) -> bool {
        match self {
            Scheduler::Heap(q) => q.is_consistent(),
            Scheduler::Calendar(q) => q.is_consistent(),
        }
    }
}
