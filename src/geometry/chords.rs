//! Free chords between intruders along the box axes (docs/theory.md sections 6.1 and 6.5).
//!
//! A surface point of intruder `i` on the line at offset `s` from its centre (`|s| < R_i`, the line running along
//! `axis`) looks along `+axis` and `-axis` until the line meets the nearest obstacle: another intruder or any
//! periodic image of an intruder, its own images included. The free length along each direction is a *chord*.
//! When no other intruder cuts the line the chord runs to the point's own image, `L - 2 sqrt(R^2 - s^2)`.
//!
//! For the reference pair (A left of B, centres `D_AB` apart on a horizontal line) this gives A's chords
//! `D_in(y) = D_AB - 2 sqrt(R^2 - y^2)` towards B and `D_out(y) = L - D_AB - 2 sqrt(R^2 - y^2)` away from B
//! (section 6.1).
//!
//! # Behaviour
//! * Lines tangent to an obstacle (`|offset| = R_j`) do not count as cut (a set of measure zero in the force
//!   integral).
//! * Chords are strictly positive and strictly below `L` for a validated [`Configuration`] (intruders do not
//!   overlap, also through images, and each fits in the box).
//! * [`chords`] returns `None` for `|offset| >= R_i`: the line misses the intruder.

use super::{minimum_image, Configuration};

/// A box axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// Along `x` (horizontal chords; they give the x-force).
    X,
    /// Along `y` (vertical chords; they give the y-force).
    Y,
}

impl Axis {
    /// Index of the coordinate along the axis (0 for x, 1 for y).
    pub fn along(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
        }
    }
    /// Index of the transverse coordinate (1 for x, 0 for y).
    pub fn across(self) -> usize {
        1 - self.along()
    }
}

/// The two free chords of a surface line (length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChordPair {
    /// Free length looking along `-axis` (to the left for [`Axis::X`], downwards for [`Axis::Y`]).
    pub backward: f64,
    /// Free length looking along `+axis` (to the right for [`Axis::X`], upwards for [`Axis::Y`]).
    pub forward: f64,
}

/// Half-width `sqrt(R^2 - s^2)` of a disk of radius `radius` cut by a line at distance `s` from its centre, or
/// `None` if the line misses it (`|s| >= R`).
#[inline]
pub fn half_chord(radius: f64, offset: f64) -> Option<f64> {
    let h2 = radius * radius - offset * offset;
    (offset.abs() < radius && h2 > 0.0).then(|| h2.sqrt())
}

/// The chords of intruder `index` on the line along `axis` at transverse offset `offset` from its centre
/// (docs/theory.md section 6.5). `None` if `index` is out of range or `|offset| >= R`.
///
/// Cost: one pass over the intruders (periodic images are handled by reducing distances modulo `L`).
pub fn chords(
    configuration: &Configuration,
    index: usize,
    axis: Axis,
    offset: f64,
) -> Option<ChordPair> {
    let intruders = configuration.intruders();
    let me = intruders.get(index)?;
    let box_side = configuration.box_side();
    let (along, across) = (axis.along(), axis.across());
    let own_half = half_chord(me.radius, offset)?;
    let line = me.center[across] + offset;
    let front = me.center[along] + own_half;
    let back = me.center[along] - own_half;
    // The own image always bounds both chords.
    let mut forward = box_side - 2.0 * own_half;
    let mut backward = forward;
    for (j, other) in intruders.iter().enumerate() {
        if j == index {
            continue;
        }
        let distance_across = minimum_image(line - other.center[across], box_side);
        let Some(other_half) = half_chord(other.radius, distance_across) else {
            continue;
        };
        // Distances measured along the axis, reduced to the nearest image ahead / behind.
        let ahead = (other.center[along] - other_half - front).rem_euclid(box_side);
        let behind = (back - (other.center[along] + other_half)).rem_euclid(box_side);
        forward = forward.min(ahead);
        backward = backward.min(behind);
    }
    Some(ChordPair { backward, forward })
}

/// Transverse offsets in `(-R_i, R_i)` at which the set of obstacles of intruder `index` changes: the tangent
/// lines `line = c_j +- R_j` of the other intruders (and their images) that fall strictly inside the intruder's
/// projection. Sorted, without duplicates. The chords are smooth between consecutive breakpoints (and of
/// square-root type at them), so a quadrature over the offset should be split there.
pub fn breakpoints(configuration: &Configuration, index: usize, axis: Axis) -> Vec<f64> {
    let intruders = configuration.intruders();
    let Some(me) = intruders.get(index) else {
        return Vec::new();
    };
    let box_side = configuration.box_side();
    let across = axis.across();
    let mut points = Vec::new();
    for (j, other) in intruders.iter().enumerate() {
        if j == index {
            continue;
        }
        let centre_offset = minimum_image(other.center[across] - me.center[across], box_side);
        for edge in [centre_offset - other.radius, centre_offset + other.radius] {
            // Consider the images of the edge too (the box may be small compared with the radii).
            for shift in [-box_side, 0.0, box_side] {
                let s = edge + shift;
                if s.abs() < me.radius * (1.0 - 1e-12) {
                    points.push(s);
                }
            }
        }
    }
    points.sort_by(f64::total_cmp);
    points.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * me.radius);
    points
}

/// Inner chord of the symmetric pair, `D_in(y) = D_AB - 2 sqrt(R^2 - y^2)` (docs/theory.md section 6.1).
pub fn pair_inner_chord(center_distance: f64, radius: f64, offset: f64) -> f64 {
    center_distance - 2.0 * (radius * radius - offset * offset).max(0.0).sqrt()
}

/// Outer chord of the symmetric pair, through the periodic image,
/// `D_out(y) = L - D_AB - 2 sqrt(R^2 - y^2)` (docs/theory.md section 6.1).
pub fn pair_outer_chord(box_side: f64, center_distance: f64, radius: f64, offset: f64) -> f64 {
    box_side - center_distance - 2.0 * (radius * radius - offset * offset).max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Intruder;

    /// Chords are sums of a few lengths of order L: a few ulps of L.
    const LENGTH_TOLERANCE: f64 = 1e-10;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < LENGTH_TOLERANCE
    }

    #[test]
    fn reference_pair_matches_the_pair_formula() {
        let c = Configuration::reference_pair(200.0, 10.0, 30.0).unwrap();
        for y in [-9.99, -7.0, -3.0, 0.0, 2.5, 9.0] {
            let a = chords(&c, 0, Axis::X, y).unwrap();
            let b = chords(&c, 1, Axis::X, y).unwrap();
            assert!(close(a.forward, pair_inner_chord(30.0, 10.0, y)), "{y}");
            assert!(close(a.backward, pair_outer_chord(200.0, 30.0, 10.0, y)));
            assert!(close(b.backward, pair_inner_chord(30.0, 10.0, y)));
            assert!(close(b.forward, pair_outer_chord(200.0, 30.0, 10.0, y)));
            // Nothing else on the vertical lines: own image.
            let v = chords(&c, 0, Axis::Y, y).unwrap();
            let own = 200.0 - 2.0 * (100.0 - y * y).sqrt();
            assert!(close(v.forward, own) && close(v.backward, own));
        }
        assert!(chords(&c, 0, Axis::X, 10.0).is_none());
        assert!(chords(&c, 2, Axis::X, 0.0).is_none());
    }

    proptest::proptest! {
        /// Any aligned pair, anywhere in the box (wrapping through the boundary), obeys the pair formula.
        #[test]
        fn aligned_pairs_obey_the_pair_formula(
            distance in 22.0f64..178.0,
            x in 0.0f64..200.0,
            y in 0.0f64..200.0,
            fraction in -0.999f64..0.999,
        ) {
            let (box_side, radius) = (200.0, 10.0);
            let c = Configuration::new(
                box_side,
                vec![
                    Intruder::new("A", x, y, radius),
                    Intruder::new("B", (x + distance).rem_euclid(box_side), y, radius),
                ],
                1.0,
            )
            .unwrap();
            let offset = fraction * radius;
            let a = chords(&c, 0, Axis::X, offset).unwrap();
            proptest::prop_assert!((a.forward - pair_inner_chord(distance, radius, offset)).abs() < 1e-9);
            proptest::prop_assert!(
                (a.backward - pair_outer_chord(box_side, distance, radius, offset)).abs() < 1e-9
            );
        }
    }

    #[test]
    fn single_intruder_sees_its_own_image() {
        let c = Configuration::new(100.0, vec![Intruder::new("A", 3.0, 97.0, 5.0)], 1.0).unwrap();
        let p = chords(&c, 0, Axis::X, 4.0).unwrap();
        assert!(close(p.forward, 100.0 - 6.0) && close(p.backward, 100.0 - 6.0));
    }

    #[test]
    fn pair_across_the_periodic_boundary() {
        // A near the right edge, B across it: the gap runs through the boundary.
        let c = Configuration::new(
            200.0,
            vec![
                Intruder::new("A", 190.0, 50.0, 10.0),
                Intruder::new("B", 20.0, 50.0, 10.0),
            ],
            1.0,
        )
        .unwrap();
        let a = chords(&c, 0, Axis::X, 3.0).unwrap();
        assert!(close(a.forward, pair_inner_chord(30.0, 10.0, 3.0)));
        assert!(close(a.backward, pair_outer_chord(200.0, 30.0, 10.0, 3.0)));
    }

    #[test]
    fn partial_cut_and_breakpoints() {
        // B is offset by 15 in y: it cuts A's lines only for y > 5.
        let c = Configuration::new(
            200.0,
            vec![
                Intruder::new("A", 100.0, 100.0, 10.0),
                Intruder::new("B", 140.0, 115.0, 10.0),
            ],
            1.0,
        )
        .unwrap();
        assert_eq!(breakpoints(&c, 0, Axis::X), vec![5.0]);
        let low = chords(&c, 0, Axis::X, 0.0).unwrap();
        assert!(close(low.forward, 180.0));
        let y: f64 = 8.0;
        let high = chords(&c, 0, Axis::X, y).unwrap();
        let expected = 40.0 - (100.0 - (y - 15.0).powi(2)).sqrt() - (100.0 - y * y).sqrt();
        assert!(close(high.forward, expected));
        // Looking back, the line meets B's periodic image at x = 140 - 200.
        let back = 160.0 - (100.0 - (y - 15.0).powi(2)).sqrt() - (100.0 - y * y).sqrt();
        assert!(close(high.backward, back));
        // Vertical: B's x-range [130, 150] misses A's [90, 110].
        assert!(breakpoints(&c, 0, Axis::Y).is_empty());
    }

    #[test]
    fn nearest_of_several_obstacles() {
        let c = Configuration::new(
            200.0,
            vec![
                Intruder::new("A", 100.0, 100.0, 10.0),
                Intruder::new("B", 130.0, 100.0, 10.0),
                Intruder::new("C", 160.0, 100.0, 10.0),
                Intruder::new("D", 30.0, 100.0, 10.0),
            ],
            1.0,
        )
        .unwrap();
        let b = chords(&c, 1, Axis::X, 0.0).unwrap();
        assert!(close(b.forward, 10.0) && close(b.backward, 10.0));
        let a = chords(&c, 0, Axis::X, 0.0).unwrap();
        assert!(close(a.backward, 50.0));
        // D looks left through the boundary to C's image at 160 - 200 = -40: 30 - 10 - (-40 + 10) = 50.
        let d = chords(&c, 3, Axis::X, 0.0).unwrap();
        assert!(close(d.backward, 50.0) && close(d.forward, 50.0));
    }
}
