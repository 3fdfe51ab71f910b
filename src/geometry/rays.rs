//! Obstacles around an intruder in every direction (docs/theory.md section 6.5): the geometry of the
//! rotation-covariant force rules `normal` and `frames`.
//!
//! Seen from intruder `i`, an *obstacle* is any other intruder or any periodic image of any intruder, its own
//! images included. [`obstacles_within`] lists those whose surface comes within a given reach of `i`'s surface;
//! [`Obstacle::hit`] gives the distance from `i`'s centre along a direction to the first point of an obstacle.
//!
//! # Behaviour
//! * Rays and lines tangent to an obstacle do not count as hitting it (a set of measure zero in every integral).
//! * For a validated [`Configuration`] obstacles never overlap the intruder, so every hit lies beyond its
//!   surface (`t > R_i`).

use super::{minimum_image, Configuration};

/// An obstacle of one intruder: another intruder or a periodic image, relative to the intruder's centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    /// Centre of the obstacle minus the intruder's centre (length).
    pub offset: [f64; 2],
    /// Radius (length).
    pub radius: f64,
}

impl Obstacle {
    /// Centre-to-centre distance `|d|` (length).
    pub fn distance(&self) -> f64 {
        self.offset[0].hypot(self.offset[1])
    }

    /// Direction of the obstacle's centre, `atan2(d_y, d_x)` (radians).
    pub fn bearing(&self) -> f64 {
        self.offset[1].atan2(self.offset[0])
    }

    /// Half the opening angle of the obstacle seen from the intruder's centre, `asin(R_j / |d|)` (radians).
    pub fn half_angle(&self) -> f64 {
        (self.radius / self.distance()).min(1.0).asin()
    }

    /// Distance `t` from the intruder's centre along the unit vector `direction` to the first point of the
    /// obstacle, or `None` if the ray misses it. Written as `(|d|^2 - R^2) / (d.u + sqrt(R^2 - |d x u|^2))`,
    /// which has no cancellation near the tangent.
    #[inline]
    pub fn hit(&self, direction: [f64; 2]) -> Option<f64> {
        let [dx, dy] = self.offset;
        let along = dx * direction[0] + dy * direction[1];
        if along <= 0.0 {
            return None;
        }
        let across = dx * direction[1] - dy * direction[0];
        let discriminant = self.radius * self.radius - across * across;
        if discriminant <= 0.0 {
            return None;
        }
        let distance_squared = dx * dx + dy * dy;
        Some((distance_squared - self.radius * self.radius) / (along + discriminant.sqrt()))
    }

    /// Angles (radians, in `(-pi, pi]` about [`Obstacle::bearing`]) at which the circle of radius `t` about the
    /// intruder's centre crosses the near side of the obstacle, i.e. where the first-hit distance of a ray equals
    /// `t`; empty if it never does. Used to split an angular integral where the free length crosses a threshold.
    pub fn crossing_angles(&self, t: f64) -> Option<[f64; 2]> {
        let d = self.distance();
        let near = d - self.radius;
        let tangent = (d * d - self.radius * self.radius).max(0.0).sqrt();
        if !(t > near && t < tangent) {
            return None;
        }
        let cosine = ((t * t + d * d - self.radius * self.radius) / (2.0 * t * d)).clamp(-1.0, 1.0);
        let opening = cosine.acos();
        let bearing = self.bearing();
        Some([bearing - opening, bearing + opening])
    }
}

/// Every obstacle of intruder `index` whose surface comes closer than `reach` to the intruder's surface
/// (`|d| - R_i - R_j < reach`): the other intruders and every periodic image of every intruder, its own images
/// included (but not itself). Ordered by intruder, then by image; empty for an index out of range.
pub fn obstacles_within(configuration: &Configuration, index: usize, reach: f64) -> Vec<Obstacle> {
    let intruders = configuration.intruders();
    let Some(me) = intruders.get(index) else {
        return Vec::new();
    };
    let box_side = configuration.box_side();
    let mut obstacles = Vec::new();
    for (j, other) in intruders.iter().enumerate() {
        let limit = reach + me.radius + other.radius;
        let base = [
            minimum_image(other.center[0] - me.center[0], box_side),
            minimum_image(other.center[1] - me.center[1], box_side),
        ];
        // Images up to `limit` away: |shift| <= |base| + limit with |base| <= L / sqrt(2).
        let images = ((limit + box_side) / box_side).ceil() as i64;
        for a in -images..=images {
            for b in -images..=images {
                if j == index && a == 0 && b == 0 {
                    continue;
                }
                let offset = [base[0] + a as f64 * box_side, base[1] + b as f64 * box_side];
                if offset[0].hypot(offset[1]) < limit {
                    obstacles.push(Obstacle {
                        offset,
                        radius: other.radius,
                    });
                }
            }
        }
    }
    obstacles
}

/// `x` reduced to `[0, period)`.
#[inline]
pub fn wrap_angle(x: f64, period: f64) -> f64 {
    let r = x.rem_euclid(period);
    if r >= period {
        0.0
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Intruder;

    /// Lengths of order L computed by a few flops: a few ulps of L.
    const LENGTH_TOLERANCE: f64 = 1e-10;

    #[test]
    fn lone_intruder_sees_its_own_images_only() {
        let c =
            Configuration::new(200.0, vec![Intruder::new("A", 30.0, 170.0, 10.0)], 1.0).unwrap();
        let o = obstacles_within(&c, 0, 200.0);
        // Images at (+-L, 0), (0, +-L) are 180 from the surface; the diagonal ones 263: four within reach.
        assert_eq!(o.len(), 4, "{o:?}");
        assert!(o
            .iter()
            .all(|o| (o.distance() - 200.0).abs() < LENGTH_TOLERANCE));
        let right = o.iter().find(|o| o.offset[0] > 0.0).unwrap();
        assert!((right.hit([1.0, 0.0]).unwrap() - 190.0).abs() < LENGTH_TOLERANCE);
        assert!(right.hit([0.0, 1.0]).is_none() && right.hit([-1.0, 0.0]).is_none());
    }

    #[test]
    fn hit_distance_matches_the_circle_and_crossings_bracket_it() {
        let o = Obstacle {
            offset: [30.0, 0.0],
            radius: 10.0,
        };
        assert!((o.hit([1.0, 0.0]).unwrap() - 20.0).abs() < LENGTH_TOLERANCE);
        let angle: f64 = 0.2;
        let u = [angle.cos(), angle.sin()];
        let t = o.hit(u).unwrap();
        let p = [t * u[0] - 30.0, t * u[1]];
        assert!((p[0].hypot(p[1]) - 10.0).abs() < LENGTH_TOLERANCE);
        let [lo, hi] = o.crossing_angles(t).unwrap();
        assert!(
            (hi - angle).abs() < 1e-9 && (lo + angle).abs() < 1e-9,
            "{lo} {hi}"
        );
        assert!(o.crossing_angles(19.0).is_none() && o.crossing_angles(29.0).is_none());
        assert!((o.half_angle() - (1.0f64 / 3.0).asin()).abs() < 1e-15);
    }

    #[test]
    fn pair_sees_the_partner_and_its_images_by_minimum_image() {
        let c = Configuration::reference_pair(200.0, 10.0, 30.0).unwrap();
        let o = obstacles_within(&c, 0, 200.0);
        let partner: Vec<_> = o
            .iter()
            .filter(|o| (o.distance() - 30.0).abs() < 1e-9)
            .collect();
        assert_eq!(partner.len(), 1);
        assert!(o
            .iter()
            .any(|o| (o.offset[0] + 170.0).abs() < 1e-9 && o.offset[1] == 0.0));
        assert!(obstacles_within(&c, 5, 200.0).is_empty());
    }
}
