//! Structure factors from configurations, by direct sums over the allowed wavevectors
//! `k = 2 pi (m_x, m_y)/L` with `|m_x|, |m_y| <= M`, `m != 0`, binned by `|m|^2` (docs/theory.md section 1.3):
//!
//! * `rho_k = sum_i e^{-i k.r_i}`, `S_nn = <|rho_k|^2> / A`;
//! * `delta T_k = n^{-1} sum_i (m |v_i|^2/2 - T) e^{-i k.r_i}` with `T` the instantaneous kinetic temperature,
//!   `S_nT = Re <rho_k delta T_{-k}> / A`, `S_TT = <|delta T_k|^2> / A`;
//! * `j_k = sum_i v_i e^{-i k.r_i}`, `S_par = (m/N) <|khat.j_k|^2>`, `S_perp = (m/N) <|khat_perp.j_k|^2>`.
//!
//! `A` is the free area (box minus intruders) and `n = N/A`, the conventions of [`crate::md`].
//!
//! Errors: every sample's shell averages also go into an online blocking analysis ([`Blocking`], Flyvbjerg &
//! Petersen 1989, the rule of [`super::statistics::block_standard_error`]): the standard error of each shell's
//! mean is the plateau over block lengths `2^l` samples with at least 8 blocks, and the ratio of that error to
//! the naive one gives the measured decorrelation time in samples.

use serde::{Deserialize, Serialize};

/// Running sums of the five structure factors over samples, per `|m|^2` bin.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StructureAccumulator {
    max_mode: i64,
    /// Distinct `|m|^2` values, ascending.
    shells: Vec<i64>,
    /// Number of wavevectors in each shell (half plane).
    multiplicity: Vec<u32>,
    /// Sums over samples and shell members: nn, nT, TT, par, perp.
    sums: Vec<[f64; 5]>,
    samples: u64,
    /// The blocking analysis of the per-sample shell averages (absent in checkpoints written before it existed:
    /// such a run reports no errors).
    #[serde(default)]
    blocking: Blocking,
}

/// Online blocking analysis of a vector-valued series (one `[f64; 5]` per shell per sample): level `l` holds
/// the sums and sums of squares of the means of blocks of `2^l` samples, and the one block half filled.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Blocking {
    levels: Vec<BlockLevel>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct BlockLevel {
    count: u64,
    sum: Vec<[f64; 5]>,
    sum_sq: Vec<[f64; 5]>,
    /// The first block of a pair, waiting for its partner.
    pending: Option<Vec<[f64; 5]>>,
}

impl Blocking {
    /// Add one sample (`values[shell]`).
    pub fn push(&mut self, values: Vec<[f64; 5]>) {
        let mut carry = values;
        let mut l = 0;
        loop {
            if self.levels.len() == l {
                self.levels.push(BlockLevel {
                    count: 0,
                    sum: vec![[0.0; 5]; carry.len()],
                    sum_sq: vec![[0.0; 5]; carry.len()],
                    pending: None,
                });
            }
            let level = &mut self.levels[l];
            level.count += 1;
            for ((s, q), v) in level.sum.iter_mut().zip(&mut level.sum_sq).zip(&carry) {
                for c in 0..5 {
                    s[c] += v[c];
                    q[c] += v[c] * v[c];
                }
            }
            match level.pending.take() {
                None => {
                    level.pending = Some(carry);
                    return;
                }
                Some(first) => {
                    carry = first
                        .iter()
                        .zip(&carry)
                        .map(|(a, b)| std::array::from_fn(|c| 0.5 * (a[c] + b[c])))
                        .collect();
                    l += 1;
                }
            }
        }
    }

    /// Samples pushed.
    pub fn samples(&self) -> u64 {
        self.levels.first().map_or(0, |l| l.count)
    }

    /// Per shell and quantity: the standard error of the mean (the largest naive error `s/sqrt(n)` over the levels
    /// with at least 8 blocks, or level 0 when there are fewer than 16 samples) and the decorrelation time in
    /// samples, `(error / naive error of level 0)^2 / 2` (1/2 for uncorrelated samples). NaN below 2 samples.
    pub fn errors(&self) -> (Vec<[f64; 5]>, Vec<[f64; 5]>) {
        let shells = self.levels.first().map_or(0, |l| l.sum.len());
        let naive = |level: &BlockLevel, shell: usize, c: usize| {
            let n = level.count as f64;
            if level.count < 2 {
                return f64::NAN;
            }
            let mean = level.sum[shell][c] / n;
            let var = ((level.sum_sq[shell][c] / n - mean * mean) * n / (n - 1.0)).max(0.0);
            (var / n).sqrt()
        };
        let mut error = vec![[f64::NAN; 5]; shells];
        let mut decorrelation = vec![[f64::NAN; 5]; shells];
        for shell in 0..shells {
            for c in 0..5 {
                let base = naive(&self.levels[0], shell, c);
                let plateau = self
                    .levels
                    .iter()
                    .enumerate()
                    .filter(|(l, level)| *l == 0 || level.count >= 8)
                    .map(|(_, level)| naive(level, shell, c))
                    .filter(|e| e.is_finite())
                    .fold(f64::NAN, f64::max);
                error[shell][c] = plateau;
                decorrelation[shell][c] = if base > 0.0 {
                    0.5 * (plateau / base).powi(2)
                } else {
                    f64::NAN
                };
            }
        }
        (error, decorrelation)
    }
}

impl StructureAccumulator {
    /// An empty accumulator for modes `|m_x|, |m_y| <= max_mode`.
    pub fn new(max_mode: usize) -> Self {
        let m = max_mode as i64;
        let mut shells: Vec<i64> = Vec::new();
        for (mx, my) in half_plane(m) {
            shells.push(mx * mx + my * my);
        }
        shells.sort_unstable();
        shells.dedup();
        let mut multiplicity = vec![0u32; shells.len()];
        for (mx, my) in half_plane(m) {
            // Invariant: `shells` was built from these very modes just above.
            let s = shells.binary_search(&(mx * mx + my * my)).unwrap();
            multiplicity[s] += 1;
        }
        StructureAccumulator {
            max_mode: m,
            sums: vec![[0.0; 5]; shells.len()],
            shells,
            multiplicity,
            samples: 0,
            blocking: Blocking::default(),
        }
    }

    /// Check an accumulator read from a file against the one `max_mode` gives (same shells and multiplicities,
    /// finite sums).
    pub fn check_restored(&self, max_mode: usize) -> bool {
        let fresh = StructureAccumulator::new(max_mode);
        self.max_mode == fresh.max_mode
            && self.shells == fresh.shells
            && self.multiplicity == fresh.multiplicity
            && self.sums.len() == fresh.sums.len()
            && self.sums.iter().flatten().all(|v| v.is_finite())
            && self
                .blocking
                .levels
                .iter()
                .all(|l| l.sum.len() == self.shells.len() && l.sum_sq.len() == self.shells.len())
    }

    /// Number of configurations sampled.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Add one configuration: `(position, velocity)` of every disk, box side, free area, disk mass.
    pub fn sample(&mut self, disks: &[([f64; 2], [f64; 2])], box_side: f64, area: f64, mass: f64) {
        if self.shells.is_empty() || disks.is_empty() {
            return;
        }
        let m = self.max_mode;
        let width = (2 * m + 1) as usize;
        let count = disks.len() as f64;
        let temperature = disks
            .iter()
            .map(|(_, v)| 0.5 * mass * (v[0] * v[0] + v[1] * v[1]))
            .sum::<f64>()
            / count;
        let density = count / area;
        // Fourier sums over the (2M+1)^2 grid of modes, half plane used; e^{-i k.r} built by recurrence.
        let mut rho = vec![[0.0f64; 2]; width * width];
        let mut heat = vec![[0.0f64; 2]; width * width];
        let mut jx = vec![[0.0f64; 2]; width * width];
        let mut jy = vec![[0.0f64; 2]; width * width];
        let base = std::f64::consts::TAU / box_side;
        let mut px = vec![[0.0f64; 2]; width];
        let mut py = vec![[0.0f64; 2]; width];
        for (r, v) in disks {
            powers(-base * r[0], m, &mut px);
            powers(-base * r[1], m, &mut py);
            let dt = (0.5 * mass * (v[0] * v[0] + v[1] * v[1]) - temperature) / density;
            for (iy, qy) in py.iter().enumerate() {
                // Only rows my >= 0 are needed (half plane).
                if (iy as i64) < m {
                    continue;
                }
                let row = iy * width;
                for (ix, qx) in px.iter().enumerate() {
                    let e = [qx[0] * qy[0] - qx[1] * qy[1], qx[0] * qy[1] + qx[1] * qy[0]];
                    let s = row + ix;
                    rho[s][0] += e[0];
                    rho[s][1] += e[1];
                    heat[s][0] += dt * e[0];
                    heat[s][1] += dt * e[1];
                    jx[s][0] += v[0] * e[0];
                    jx[s][1] += v[0] * e[1];
                    jy[s][0] += v[1] * e[0];
                    jy[s][1] += v[1] * e[1];
                }
            }
        }
        let mut this_sample = vec![[0.0f64; 5]; self.shells.len()];
        for (mx, my) in half_plane(m) {
            let s = ((my + m) as usize) * width + (mx + m) as usize;
            // Invariant: `shells` holds every |m|^2 of the half plane of `max_mode` (built by `new`; a restored
            // accumulator is refused by `check_restored` unless its shells are those of its `max_mode`).
            let shell = self.shells.binary_search(&(mx * mx + my * my)).unwrap();
            let (r, h) = (rho[s], heat[s]);
            let k = ((mx * mx + my * my) as f64).sqrt();
            let (kx, ky) = (mx as f64 / k, my as f64 / k);
            let par = [kx * jx[s][0] + ky * jy[s][0], kx * jx[s][1] + ky * jy[s][1]];
            let perp = [
                -ky * jx[s][0] + kx * jy[s][0],
                -ky * jx[s][1] + kx * jy[s][1],
            ];
            let acc = &mut this_sample[shell];
            acc[0] += (r[0] * r[0] + r[1] * r[1]) / area;
            acc[1] += (r[0] * h[0] + r[1] * h[1]) / area;
            acc[2] += (h[0] * h[0] + h[1] * h[1]) / area;
            acc[3] += mass / count * (par[0] * par[0] + par[1] * par[1]);
            acc[4] += mass / count * (perp[0] * perp[0] + perp[1] * perp[1]);
        }
        for ((sum, v), &m) in self
            .sums
            .iter_mut()
            .zip(&mut this_sample)
            .zip(&self.multiplicity)
        {
            for c in 0..5 {
                sum[c] += v[c];
                v[c] /= f64::from(m);
            }
        }
        // A run restored from a checkpoint without the blocking analysis keeps it empty (it reports no errors).
        if self.blocking.samples() == self.samples {
            self.blocking.push(this_sample);
        }
        self.samples += 1;
    }

    /// The averages: wavenumbers `|k|` (1/length) and, per shell, `[S_nn, S_nT, S_TT, S_par, S_perp]`.
    pub fn averages(&self, box_side: f64) -> (Vec<f64>, Vec<[f64; 5]>) {
        let k: Vec<f64> = self
            .shells
            .iter()
            .map(|&s| std::f64::consts::TAU * (s as f64).sqrt() / box_side)
            .collect();
        let values = self
            .sums
            .iter()
            .zip(&self.multiplicity)
            .map(|(s, &m)| {
                let norm = (self.samples.max(1) * m as u64) as f64;
                [
                    s[0] / norm,
                    s[1] / norm,
                    s[2] / norm,
                    s[3] / norm,
                    s[4] / norm,
                ]
            })
            .collect();
        (k, values)
    }
}

impl StructureAccumulator {
    /// Per shell: the number of wavevectors (half plane), the standard errors of
    /// `[S_nn, S_nT, S_TT, S_par, S_perp]` and their decorrelation times in samples ([`Blocking::errors`]). The
    /// errors are NaN for a run continued from a checkpoint written before errors were measured.
    pub fn errors(&self) -> (Vec<u32>, Vec<[f64; 5]>, Vec<[f64; 5]>) {
        let (mut error, mut decorrelation) = self.blocking.errors();
        if self.blocking.samples() != self.samples || error.len() != self.shells.len() {
            error = vec![[f64::NAN; 5]; self.shells.len()];
            decorrelation = error.clone();
        }
        (self.multiplicity.clone(), error, decorrelation)
    }
}

/// `e^{i a m}` for `m = -M..=M`, by recurrence.
fn powers(angle: f64, m: i64, out: &mut [[f64; 2]]) {
    let w = [angle.cos(), angle.sin()];
    let mid = m as usize;
    out[mid] = [1.0, 0.0];
    for k in 1..=mid {
        let p = out[mid + k - 1];
        out[mid + k] = [p[0] * w[0] - p[1] * w[1], p[0] * w[1] + p[1] * w[0]];
        out[mid - k] = [out[mid + k][0], -out[mid + k][1]];
    }
}

/// Half plane of modes: `my > 0`, or `my = 0` and `mx > 0`, with `|mx|, |my| <= m`.
fn half_plane(m: i64) -> impl Iterator<Item = (i64, i64)> {
    (0..=m).flat_map(move |my| {
        (-m..=m).filter_map(move |mx| {
            if my > 0 || mx > 0 {
                Some((mx, my))
            } else {
                None
            }
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_disk_gives_unit_density_factor() {
        // One disk: |rho_k|^2 = 1 for every k, so S_nn = 1/A.
        let mut acc = StructureAccumulator::new(2);
        acc.sample(&[([3.0, 4.0], [1.0, 0.0])], 10.0, 100.0, 1.0);
        let (k, s) = acc.averages(10.0);
        assert_eq!(k.len(), s.len());
        for v in s {
            assert!((v[0] - 0.01).abs() < 1e-12);
        }
    }

    #[test]
    fn blocking_gives_the_error_of_independent_samples_and_sees_correlation() {
        // Independent uniform samples (variance 1/12): the error is about sqrt(1/12/n), decorrelation about 1/2.
        let mut rng = 12345u64;
        let mut uniform = || {
            rng = rng
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 4096;
        let mut independent = Blocking::default();
        let mut correlated = Blocking::default();
        let mut held = 0.0;
        for i in 0..n {
            let u = uniform();
            independent.push(vec![[u; 5]]);
            // Each value repeated 16 times: decorrelation time about 16 samples.
            if i % 16 == 0 {
                held = uniform();
            }
            correlated.push(vec![[held; 5]]);
        }
        let (e, d) = independent.errors();
        let expected = (1.0 / 12.0 / n as f64).sqrt();
        assert!(
            (e[0][0] / expected - 1.0).abs() < 0.3,
            "{} vs {expected}",
            e[0][0]
        );
        assert!(d[0][0] > 0.3 && d[0][0] < 1.5, "{}", d[0][0]);
        let (e, d) = correlated.errors();
        let expected = (1.0 / 12.0 / (n / 16) as f64).sqrt();
        assert!(
            (e[0][0] / expected - 1.0).abs() < 0.35,
            "{} vs {expected}",
            e[0][0]
        );
        assert!(d[0][0] > 5.0 && d[0][0] < 25.0, "{}", d[0][0]);
        assert_eq!(independent.samples(), n as u64);
    }
}
