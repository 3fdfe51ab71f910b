//! Structure factors from configurations, by direct sums over the allowed wavevectors
//! `k = 2 pi (m_x, m_y)/L` with `|m_x|, |m_y| <= M`, `m != 0`, binned by `|m|^2` (docs/theory.md section 1.3):
//!
//! * `rho_k = sum_i e^{-i k.r_i}`, `S_nn = <|rho_k|^2> / A`;
//! * `delta T_k = n^{-1} sum_i (m |v_i|^2/2 - T) e^{-i k.r_i}` with `T` the instantaneous kinetic temperature,
//!   `S_nT = Re <rho_k delta T_{-k}> / A`, `S_TT = <|delta T_k|^2> / A`;
//! * `j_k = sum_i v_i e^{-i k.r_i}`, `S_par = (m/N) <|khat.j_k|^2>`, `S_perp = (m/N) <|khat_perp.j_k|^2>`.
//!
//! `A` is the free area (box minus intruders) and `n = N/A`, the conventions of [`crate::md`].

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
            let acc = &mut self.sums[shell];
            acc[0] += (r[0] * r[0] + r[1] * r[1]) / area;
            acc[1] += (r[0] * h[0] + r[1] * h[1]) / area;
            acc[2] += (h[0] * h[0] + h[1] * h[1]) / area;
            acc[3] += mass / count * (par[0] * par[0] + par[1] * par[1]);
            acc[4] += mass / count * (perp[0] * perp[0] + perp[1] * perp[1]);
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
}
