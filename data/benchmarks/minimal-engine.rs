//! A minimal event-driven engine of the driven model, written only to compare instruction counts and speed with
//! grancasimir's engine (data/benchmarks/md.md, section "2026-12-16, night: a minimal engine for comparison"):
//! inelastic hard disks (alpha = 0.8), paired per-disk Gaussian kicks at one kick per disk per Enskog collision
//! time, periodic box, cells one diameter wide, one event per disk with lazy invalidation, an indexed 4-ary heap.
//! No intruders, observers, collapse guard or checkpoints. Not part of the crate; build and run with
//!   rustc --edition 2021 -C opt-level=3 -o /tmp/minimal-engine data/benchmarks/minimal-engine.rs
//!   /tmp/minimal-engine L PHI [KICK_RATE]     (defaults 200 0.24 1)
//! It prints n,phi,collisions,cpu_seconds,collisions_per_cpu_second (300 collisions per disk after 50 of
//! warm-up, thread CPU time) and the events per collision.
use std::arch::x86_64::*;

#[derive(Clone, Copy, Default)]
#[repr(C, align(64))]
struct Disk {
    x: f64,
    y: f64,
    vx: f64,
    vy: f64,
    t: f64,
    next_kick: f64,
    counter: u32,
    cx: u16,
    cy: u16,
}

#[derive(Clone, Copy, Default)]
struct Event {
    kind: u32,
    partner: u32,
    pcount: u32,
}
const EXIT_X: u32 = 0;
const EXIT_Y: u32 = 1;
const KICK: u32 = 2;
const DISK: u32 = 3;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    fn below(&mut self, n: usize) -> usize {
        (((self.next() >> 32) * n as u64) >> 32) as usize
    }
    fn gauss2(&mut self) -> [f64; 2] {
        let u = 1.0 - self.unit();
        let v = self.unit();
        let r = (-2.0 * u.ln()).sqrt();
        let a = std::f64::consts::TAU * v;
        [r * a.cos(), r * a.sin()]
    }
}

struct Heap {
    h: Vec<(f64, u32)>,
    pos: Vec<u32>,
}
impl Heap {
    #[inline(always)]
    fn update(&mut self, d: usize, t: f64) {
        let mut s = self.pos[d] as usize;
        let old = self.h[s].0;
        let n = self.h.len();
        if t < old {
            while s > 0 {
                let p = (s - 1) / 4;
                let q = self.h[p];
                if q.0 <= t {
                    break;
                }
                self.h[s] = q;
                self.pos[q.1 as usize] = s as u32;
                s = p;
            }
        } else {
            loop {
                let f = 4 * s + 1;
                if f >= n {
                    break;
                }
                let l = (f + 4).min(n);
                let mut c = f;
                let mut cv = self.h[f];
                for k in f + 1..l {
                    let v = self.h[k];
                    let b = v.0 < cv.0;
                    cv = if b { v } else { cv };
                    c = if b { k } else { c };
                }
                if cv.0 >= t {
                    break;
                }
                self.h[s] = cv;
                self.pos[cv.1 as usize] = s as u32;
                s = c;
            }
        }
        self.h[s] = (t, d as u32);
        self.pos[d] = s as u32;
    }
}

#[inline(always)]
fn two(rx: [f64; 2], ry: [f64; 2], wx: [f64; 2], wy: [f64; 2], c2: f64) -> [f64; 2] {
    unsafe {
        let rx = _mm_set_pd(rx[1], rx[0]);
        let ry = _mm_set_pd(ry[1], ry[0]);
        let wx = _mm_set_pd(wx[1], wx[0]);
        let wy = _mm_set_pd(wy[1], wy[0]);
        let z = _mm_setzero_pd();
        let b = _mm_add_pd(_mm_mul_pd(rx, wx), _mm_mul_pd(ry, wy));
        let c = _mm_sub_pd(
            _mm_add_pd(_mm_mul_pd(rx, rx), _mm_mul_pd(ry, ry)),
            _mm_set1_pd(c2),
        );
        let v2 = _mm_add_pd(_mm_mul_pd(wx, wx), _mm_mul_pd(wy, wy));
        let disc = _mm_sub_pd(_mm_mul_pd(b, b), _mm_mul_pd(v2, c));
        let t = _mm_max_pd(
            _mm_div_pd(c, _mm_sub_pd(_mm_sqrt_pd(_mm_max_pd(disc, z)), b)),
            z,
        );
        let ok = _mm_and_pd(_mm_cmplt_pd(b, z), _mm_cmpgt_pd(disc, z));
        let o = _mm_or_pd(_mm_and_pd(ok, t), _mm_andnot_pd(ok, _mm_set1_pd(f64::MAX)));
        [_mm_cvtsd_f64(o), _mm_cvtsd_f64(_mm_unpackhi_pd(o, o))]
    }
}

#[inline(always)]
fn img(d: f64, l: f64) -> f64 {
    let h = 0.5 * l;
    d - l * ((d >= h) as u8 as f64) + l * ((d < -h) as u8 as f64)
}

struct Sys {
    n: usize,
    l: f64,
    w: f64,
    disks: Vec<Disk>,
    events: Vec<Event>,
    cells: Vec<[u32; 8]>,
    heap: Heap,
    now: f64,
    alpha: f64,
    kick_sd: f64,
    kick_period: f64,
    rng: Rng,
    collisions: u64,
    crossings: u64,
    kicks: u64,
    stale: u64,
}

impl Sys {
    #[inline(always)]
    fn stream(&mut self, i: usize) {
        let now = self.now;
        let d = &mut self.disks[i];
        let dt = now - d.t;
        d.x += d.vx * dt;
        d.y += d.vy * dt;
        d.t = now;
    }

    #[inline(always)]
    fn repredict(&mut self, i: usize) {
        let now = self.now;
        let d = self.disks[i];
        let (x, y) = (d.x + d.vx * (now - d.t), d.y + d.vy * (now - d.t));
        let (cx, cy) = (d.cx as usize, d.cy as usize);
        let (n, w, l) = (self.n, self.w, self.l);
        let fx = if d.vx > 0.0 {
            (cx + 1) as f64 * w
        } else {
            cx as f64 * w
        };
        let fy = if d.vy > 0.0 {
            (cy + 1) as f64 * w
        } else {
            cy as f64 * w
        };
        let ex = ((fx - x) / d.vx).max(0.0);
        let ey = ((fy - y) / d.vy).max(0.0);
        let mut best = ex.min(ey);
        let mut kind = if ey < ex { EXIT_Y } else { EXIT_X };
        let sk = (d.next_kick - now).max(0.0);
        let kf = sk < best;
        best = best.min(sk);
        kind = if kf { KICK } else { kind };
        let mut g = [0u32; 40];
        let mut m = 0usize;
        let interior = cx >= 1 && cy >= 1 && cx + 1 < n && cy + 1 < n;
        for oy in 0..3 {
            let ry = if interior {
                cy + oy - 1
            } else {
                (cy + n + oy - 1) % n
            };
            for ox in 0..3 {
                let rx = if interior {
                    cx + ox - 1
                } else {
                    (cx + n + ox - 1) % n
                };
                let c = &self.cells[ry * n + rx];
                g[m..m + 4].copy_from_slice(&c[1..5]);
                m += (c[0] as usize).min(4);
            }
        }
        g[m] = i as u32;
        let mut bd = f64::MAX;
        let mut bp = i as u32;
        for p in 0..m.div_ceil(2) {
            let (j0, j1) = (g[2 * p], g[2 * p + 1]);
            let (a, b) = (&self.disks[j0 as usize], &self.disks[j1 as usize]);
            let (t0, t1) = (now - a.t, now - b.t);
            let s = two(
                [img(a.x + a.vx * t0 - x, l), img(b.x + b.vx * t1 - x, l)],
                [img(a.y + a.vy * t0 - y, l), img(b.y + b.vy * t1 - y, l)],
                [a.vx - d.vx, b.vx - d.vx],
                [a.vy - d.vy, b.vy - d.vy],
                4.0,
            );
            let better = s[0] < bd;
            bp = if better { j0 } else { bp };
            bd = if better { s[0] } else { bd };
            let better = s[1] < bd;
            bp = if better { j1 } else { bp };
            bd = if better { s[1] } else { bd };
        }
        let df = bd < best;
        best = best.min(bd);
        kind = if df { DISK } else { kind };
        self.events[i] = Event {
            kind,
            partner: bp,
            pcount: self.disks[bp as usize].counter,
        };
        self.heap.update(i, now + best);
    }

    fn step(&mut self) {
        let (t, i) = self.heap.h[0];
        self.now = t;
        let i = i as usize;
        let e = self.events[i];
        match e.kind {
            DISK => {
                let j = e.partner as usize;
                if self.disks[j].counter != e.pcount {
                    self.stale += 1;
                    self.repredict(i);
                    return;
                }
                self.stream(i);
                self.stream(j);
                let (a, b) = (self.disks[i], self.disks[j]);
                let dr = [img(b.x - a.x, self.l), img(b.y - a.y, self.l)];
                let dv = [b.vx - a.vx, b.vy - a.vy];
                let r2 = dr[0] * dr[0] + dr[1] * dr[1];
                let bn = dr[0] * dv[0] + dr[1] * dv[1];
                if bn < 0.0 {
                    let f = 0.5 * (1.0 + self.alpha) * bn / r2;
                    let d = &mut self.disks[i];
                    d.vx += f * dr[0];
                    d.vy += f * dr[1];
                    let d = &mut self.disks[j];
                    d.vx -= f * dr[0];
                    d.vy -= f * dr[1];
                }
                self.disks[i].counter += 1;
                self.disks[j].counter += 1;
                self.collisions += 1;
                self.repredict(i);
                self.repredict(j);
            }
            KICK => {
                let nn = self.disks.len();
                let mut j = self.rng.below(nn - 1);
                if j >= i {
                    j += 1;
                }
                let g = self.rng.gauss2();
                let dv = [self.kick_sd * g[0], self.kick_sd * g[1]];
                self.stream(i);
                self.stream(j);
                let d = &mut self.disks[i];
                d.vx += dv[0];
                d.vy += dv[1];
                d.counter += 1;
                d.next_kick += self.kick_period;
                let d = &mut self.disks[j];
                d.vx -= dv[0];
                d.vy -= dv[1];
                d.counter += 1;
                self.kicks += 1;
                self.repredict(i);
                self.repredict(j);
            }
            _ => {
                self.stream(i);
                let n = self.n as i64;
                let l = self.l;
                let d = &mut self.disks[i];
                let a = e.kind as usize;
                let mut c = [d.cx as i64, d.cy as i64];
                let mut p = [d.x, d.y];
                let fwd = [d.vx, d.vy][a] > 0.0;
                let s = c[a] + if fwd { 1 } else { -1 };
                let up = (s == n) as i64;
                let dn = (s < 0) as i64;
                c[a] = s - up * n + dn * n;
                p[a] = p[a] - l * up as f64 + l * dn as f64;
                let old = d.cy as usize * self.n + d.cx as usize;
                d.x = p[0];
                d.y = p[1];
                d.cx = c[0] as u16;
                d.cy = c[1] as u16;
                let new = c[1] as usize * self.n + c[0] as usize;
                let cell = &mut self.cells[old];
                let k = cell[0] as usize;
                let at = (1..=k).find(|&q| cell[q] == i as u32).unwrap();
                cell[at] = cell[k];
                cell[0] -= 1;
                let cell = &mut self.cells[new];
                assert!(cell[0] < 7);
                cell[0] += 1;
                cell[cell[0] as usize] = i as u32;
                self.crossings += 1;
                self.repredict(i);
            }
        }
    }
}

fn cpu() -> f64 {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap();
    s.split_whitespace().next().unwrap().parse::<f64>().unwrap() * 1e-9
}

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (l, phi, rate) = (
        args.first().copied().unwrap_or(200.0),
        args.get(1).copied().unwrap_or(0.24),
        args.get(2).copied().unwrap_or(1.0),
    );
    let count = (phi * l * l / std::f64::consts::PI).round() as usize;
    let n = (l / 2.0).floor() as usize;
    let w = l / n as f64;
    let mut rng = Rng(0x9e3779b97f4a7c15);
    // triangular lattice, shrunk disks grow into place: just use a lattice spacing a with count sites
    let rows = (count as f64 / (3f64.sqrt() / 2.0)).sqrt().ceil() as usize;
    let cols = count.div_ceil(rows);
    assert!(cols * rows >= count, "lattice {cols}x{rows} < {count}");
    let (ax, ay) = (l / cols as f64, l / rows as f64);
    assert!(
        ax.min((ay * ay + ax * ax / 4.0).sqrt()) > 2.0,
        "lattice too tight"
    );
    let mut sites: Vec<(f64, f64)> = (0..rows)
        .flat_map(|r| {
            (0..cols).map(move |c| {
                (
                    (c as f64 + 0.5 * (r % 2) as f64 + 0.25) * ax,
                    (r as f64 + 0.5) * ay,
                )
            })
        })
        .collect();
    for k in (1..sites.len()).rev() {
        let j = rng.below(k + 1);
        sites.swap(k, j);
    }
    sites.truncate(count);
    sites.sort_by_key(|&(x, y)| (((y / w) as usize).min(n - 1), ((x / w) as usize).min(n - 1)));
    let alpha = 0.8;
    let t0 = 1.0;
    let nd = count as f64 / (l * l);
    let chi = (1.0 - 7.0 * phi / 16.0) / (1.0 - phi).powi(2);
    let omega = 2.0 * nd * 2.0 * chi * (std::f64::consts::PI * t0).sqrt();
    let xi2 = 2.0 * (1.0 - alpha * alpha) / 4.0 * omega * t0;
    let lambda = rate * omega;
    let mut cells = vec![[0u32; 8]; n * n];
    let mut disks = Vec::with_capacity(count);
    for (k, &(x, y)) in sites.iter().enumerate() {
        let (cx, cy) = (((x / w) as usize).min(n - 1), ((y / w) as usize).min(n - 1));
        let g = rng.gauss2();
        disks.push(Disk {
            x,
            y,
            vx: g[0] * t0.sqrt(),
            vy: g[1] * t0.sqrt(),
            t: 0.0,
            next_kick: 2.0 / lambda * rng.unit(),
            counter: 0,
            cx: cx as u16,
            cy: cy as u16,
        });
        let c = &mut cells[cy * n + cx];
        assert!(c[0] < 7);
        c[0] += 1;
        c[c[0] as usize] = k as u32;
    }
    let heap = Heap {
        h: (0..count).map(|i| (0.0, i as u32)).collect(),
        pos: (0..count as u32).collect(),
    };
    let mut s = Sys {
        n,
        l,
        w,
        disks,
        events: vec![Event::default(); count],
        cells,
        heap,
        now: 0.0,
        alpha,
        kick_sd: (xi2 / lambda).sqrt(),
        kick_period: 2.0 / lambda,
        rng,
        collisions: 0,
        crossings: 0,
        kicks: 0,
        stale: 0,
    };
    for i in 0..count {
        s.repredict(i);
    }
    let warm = 50 * count as u64 / 2;
    while s.collisions < warm {
        s.step();
    }
    let (c0, k0, x0, st0) = (s.collisions, s.kicks, s.crossings, s.stale);
    let target = c0 + 300 * count as u64 / 2;
    let t = cpu();
    while s.collisions < target {
        s.step();
    }
    let dt = cpu() - t;
    let c = (s.collisions - c0) as f64;
    let temp: f64 = s
        .disks
        .iter()
        .map(|d| 0.5 * (d.vx * d.vx + d.vy * d.vy))
        .sum::<f64>()
        / count as f64;
    println!("{count},{phi},{},{dt:.4},{:.0}  kicks/coll {:.2} cross/coll {:.2} stale/coll {:.2} T {temp:.3}", c, c / dt,
        (s.kicks - k0) as f64 / c, (s.crossings - x0) as f64 / c, (s.stale - st0) as f64 / c);
}
