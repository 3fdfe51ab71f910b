//! The random driving: paired per-disk kicks and global kicks of all disks (the two schedules of
//! [`crate::md::KickSchedule`]).

use super::Engine;
use rand::RngExt;
use rand_distr::StandardNormal;

impl Engine {
    /// Paired kick: `+Delta` on disk `i`, `-Delta` on a uniformly drawn other disk, `Delta` Gaussian with
    /// variance `xi^2/lambda` per component (module docs of [`crate::md`]).
    pub(super) fn kick_pair(&mut self, i: usize) {
        let n = self.disks.len();
        let mut j = self.rng.random_range(0..n - 1);
        if j >= i {
            j += 1;
        }
        let sd = self.driving_strength / self.kick_rate.sqrt();
        let a: f64 = self.rng.sample(StandardNormal);
        let b: f64 = self.rng.sample(StandardNormal);
        let delta = [sd * a, sd * b];
        if self.prefetches() {
            self.prefetch_next_kick_partner();
        }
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
        self.repredict_pair(i, j);
    }

    /// Global kick of all disks (variance `xi^2 dt_k` per component, mean removed), then re-predict all.
    pub(super) fn global_kick(&mut self) {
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
}
