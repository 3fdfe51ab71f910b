//! The rotation-covariant geometry rules of docs/theory.md section 6.5: `normal` and `frames`.
//!
//! With `p(l)` the tabulated `p_f` of a free length `l` (section 6.3):
//!
//! * **normal** (proximity-force rule): the pressure at the surface point `s(phi) = c_i + R_i n(phi)` is
//!   `p(l_i(phi))`, `l_i` the free length of the ray from `s` along the outward normal `n(phi)` to the first
//!   obstacle, capped at `L`:
//!   ```text
//!   F_i = -R_i int_0^{2 pi} dphi n(phi) p(l_i(phi)) = -R_i int_0^{2 pi} dphi n(phi) [p(l_i(phi)) - p(L)]
//!   ```
//!   (the constant `p(L)` integrates to zero, so only directions that meet an obstacle contribute).
//! * **frames**: SSW12's chord construction in the frame rotated by `theta` gives the force along `e_theta`,
//!   `F_theta = int_{-R}^{R} ds [p(D_back(s)) - p(D_forward(s))]` with chords along `-+e_theta` capped at `L`;
//!   `F = (1/pi) int_0^{2 pi} F_theta e_theta dtheta = (2/pi) int_0^{pi} F_theta e_theta dtheta`
//!   (`F_{theta + pi} = -F_theta`). At `theta = 0` the chords are those of the `axis` rule.
//!
//! # Quadrature
//! `l_i(phi)` jumps where a ray starts or stops meeting an obstacle (`phi = bearing +- asin(R_j / |d|)`) and has
//! kinks where it crosses `r*` or `L`; the angle is split at all of these, and each piece is integrated by
//! Gauss-Legendre after the substitution `phi = c + h sin(u)`, which makes the square-root behaviour of a ray
//! grazing an obstacle smooth. The frames rule is split in `theta` where an obstacle's strip starts to overlap
//! the intruder's (`|d x e_theta| = R_i + R_j`) or its edges cross the intruder's (`= |R_i - R_j|`), and in the
//! offset `s` where an obstacle's tangent lines fall. Only obstacles within `L` of the surface matter.
//! Doubling every node count changes the forces by less than [`TABLE_TOLERANCE`](super::TABLE_TOLERANCE)
//! relative for `normal` (tested) and by less than 1e-4 for `frames`, whose chord caps at `L` are not split.

use super::PressureTable;
use crate::geometry::rays::{obstacles_within, wrap_angle, Obstacle};
use crate::geometry::Configuration;
use std::f64::consts::{FRAC_PI_4, PI, TAU};

/// Angular width over which a segment gets the densest surface rule (radians).
const FULL_RULE_WIDTH: f64 = FRAC_PI_4;

impl PressureTable {
    /// The sin-substituted rule for a piece of width `width` out of a reference width `full`, from `rules` (of
    /// increasing order).
    fn rule_for<'a>(
        &self,
        rules: &'a [Vec<(f64, f64)>],
        width: f64,
        full: f64,
    ) -> &'a [(f64, f64)] {
        let needed = self.settings().surface_nodes as f64 * width / full;
        rules
            .iter()
            .find(|r| r.len() as f64 >= needed)
            .unwrap_or(&rules[rules.len() - 1])
    }

    /// The force on intruder `index` under the `normal` rule (T_0/r).
    pub(super) fn normal_force(&self, configuration: &Configuration, index: usize) -> [f64; 2] {
        let box_side = configuration.box_side();
        let radius = configuration.intruders()[index].radius;
        let obstacles = obstacles_within(configuration, index, box_side);
        let capped = self.pressure(box_side);
        let mut edges: Vec<f64> = Vec::with_capacity(6 * obstacles.len());
        for o in &obstacles {
            let (bearing, half) = (o.bearing(), o.half_angle());
            edges.push(wrap_angle(bearing - half, TAU));
            edges.push(wrap_angle(bearing + half, TAU));
            for length in [self.cutoff_length(), box_side] {
                if let Some(pair) = o.crossing_angles(radius + length) {
                    edges.extend(pair.map(|a| wrap_angle(a, TAU)));
                }
            }
        }
        let segments = circular_segments(edges, TAU);
        // Each obstacle's shadow as an interval of [0, 2 pi), split in two where it wraps through 0.
        let mut shadows: Vec<(f64, f64, usize)> = Vec::with_capacity(2 * obstacles.len());
        for (j, o) in obstacles.iter().enumerate() {
            let (bearing, half) = (o.bearing(), o.half_angle());
            let lo = wrap_angle(bearing - half, TAU);
            let hi = lo + 2.0 * half;
            shadows.push((lo, hi.min(TAU), j));
            if hi > TAU {
                shadows.push((0.0, hi - TAU, j));
            }
        }
        let mut covering: Vec<&Obstacle> = Vec::with_capacity(obstacles.len());
        let mut total = [0.0, 0.0];
        for (start, end) in segments {
            let (centre, half) = (0.5 * (start + end), 0.5 * (end - start));
            let wrapped = wrap_angle(centre, TAU);
            covering.clear();
            covering.extend(
                shadows
                    .iter()
                    .filter(|&&(lo, hi, _)| lo <= wrapped && wrapped < hi)
                    .map(|&(_, _, j)| &obstacles[j]),
            );
            if covering.is_empty() {
                continue;
            }
            // The segments are split where the free length crosses r* and L, so one ray tells which side the
            // whole segment is on: beyond L the excess vanishes, below r* it is the constant -p(L).
            let n = [centre.cos(), centre.sin()];
            let free = first_hit(&covering, n) - radius;
            if free >= box_side {
                continue;
            }
            if free <= self.cutoff_length() {
                total[0] -= capped * (end.sin() - start.sin());
                total[1] -= capped * (start.cos() - end.cos());
                continue;
            }
            let mut sum = [0.0, 0.0];
            for &(sine, weight) in
                self.rule_for(&self.covariant_rules, end - start, FULL_RULE_WIDTH)
            {
                let phi = centre + half * sine;
                let n = [phi.cos(), phi.sin()];
                let free = first_hit(&covering, n) - radius;
                let excess = self.pressure(free.min(box_side)) - capped;
                sum[0] += weight * excess * n[0];
                sum[1] += weight * excess * n[1];
            }
            total[0] += half * sum[0];
            total[1] += half * sum[1];
        }
        [-radius * total[0], -radius * total[1]]
    }

    /// The force on intruder `index` under the `frames` rule (T_0/r).
    pub(super) fn frames_force(&self, configuration: &Configuration, index: usize) -> [f64; 2] {
        let box_side = configuration.box_side();
        let radius = configuration.intruders()[index].radius;
        let obstacles = obstacles_within(configuration, index, box_side);
        let mut edges: Vec<f64> = Vec::with_capacity(5 * obstacles.len());
        for o in &obstacles {
            let (bearing, distance) = (o.bearing(), o.distance());
            edges.push(wrap_angle(bearing, PI));
            for reach in [radius + o.radius, (radius - o.radius).abs()] {
                if reach > 0.0 && reach < distance {
                    let a = (reach / distance).asin();
                    edges.push(wrap_angle(bearing - a, PI));
                    edges.push(wrap_angle(bearing + a, PI));
                }
            }
        }
        let mut total = [0.0, 0.0];
        for (start, end) in circular_segments(edges, PI) {
            let (centre, half) = (0.5 * (start + end), 0.5 * (end - start));
            let mut sum = [0.0, 0.0];
            for &(sine, weight) in self.rule_for(&self.surface_rules, end - start, FULL_RULE_WIDTH)
            {
                let theta = centre + half * sine;
                let e = [theta.cos(), theta.sin()];
                let along = self.strip_force(&obstacles, radius, box_side, e);
                sum[0] += weight * along * e[0];
                sum[1] += weight * along * e[1];
            }
            total[0] += half * sum[0];
            total[1] += half * sum[1];
        }
        [2.0 / PI * total[0], 2.0 / PI * total[1]]
    }

    /// `F_theta = int_{-R}^{R} ds [p(D_back(s)) - p(D_forward(s))]` with chords along the unit vector `e`, capped
    /// at `L`: SSW12's construction in the frame whose first axis is `e`.
    fn strip_force(&self, obstacles: &[Obstacle], radius: f64, box_side: f64, e: [f64; 2]) -> f64 {
        // (offset across, distance along, radius) of the obstacles whose strip overlaps the intruder's.
        let mut strips: Vec<(f64, f64, f64)> = Vec::with_capacity(obstacles.len());
        let mut edges = vec![-radius, radius];
        for o in obstacles {
            let across = o.offset[1] * e[0] - o.offset[0] * e[1];
            if across.abs() < radius + o.radius {
                let along = o.offset[0] * e[0] + o.offset[1] * e[1];
                strips.push((across, along, o.radius));
                for edge in [across - o.radius, across + o.radius] {
                    if edge.abs() < radius {
                        edges.push(edge);
                    }
                }
            }
        }
        if strips.is_empty() {
            return 0.0;
        }
        edges.sort_by(f64::total_cmp);
        let mut total = 0.0;
        let mut cutting: Vec<(f64, f64, f64)> = Vec::with_capacity(strips.len());
        for piece in edges.windows(2) {
            let (centre, half) = (0.5 * (piece[0] + piece[1]), 0.5 * (piece[1] - piece[0]));
            if half <= 0.0 {
                continue;
            }
            cutting.clear();
            cutting.extend(strips.iter().filter(|s| (centre - s.0).abs() < s.2));
            if cutting.is_empty() {
                continue;
            }
            let mut sum = 0.0;
            for &(sine, weight) in self.rule_for(&self.surface_rules, 2.0 * half, 2.0 * radius) {
                let s = centre + half * sine;
                let own = (radius * radius - s * s).max(0.0).sqrt();
                let (mut forward, mut backward) = (box_side, box_side);
                for &(across, along, r) in &cutting {
                    let d = s - across;
                    let other = (r * r - d * d).max(0.0).sqrt();
                    if along > 0.0 {
                        forward = forward.min(along - other - own);
                    } else {
                        backward = backward.min(-along - other - own);
                    }
                }
                sum += weight * (self.pressure(backward) - self.pressure(forward));
            }
            total += half * sum;
        }
        total
    }
}

/// The pieces `[a, b]` into which the points `edges` (each in `[0, period)`) cut the circle of length `period`:
/// between consecutive points, the last piece running on past `period` to the first point (so no artificial cut
/// at 0); the whole circle when there are no points. Pieces shorter than `1e-13 period` are dropped.
fn circular_segments(mut edges: Vec<f64>, period: f64) -> Vec<(f64, f64)> {
    edges.sort_by(f64::total_cmp);
    edges.dedup_by(|a, b| (*a - *b).abs() <= 1e-13 * period);
    let Some(&first) = edges.first() else {
        return vec![(0.0, period)];
    };
    edges.push(first + period);
    edges
        .windows(2)
        .filter(|w| w[1] - w[0] > 1e-13 * period)
        .map(|w| (w[0], w[1]))
        .collect()
}

/// Distance from the intruder's centre along `direction` to the first of `obstacles` it meets (infinite if none).
#[inline]
fn first_hit(obstacles: &[&Obstacle], direction: [f64; 2]) -> f64 {
    obstacles
        .iter()
        .filter_map(|o| o.hit(direction))
        .fold(f64::INFINITY, f64::min)
}
