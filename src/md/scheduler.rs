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
            if self.position[disk as usize] as usize != slot {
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
