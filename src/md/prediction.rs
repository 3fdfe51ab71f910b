//! Pure event prediction: times of impact and cell exits. No state, no bookkeeping.
//!
//! # Behavior
//! * Times are relative to the instant at which the relative position and velocity are given.
//! * `None` means "never" (separating, grazing or missing).
//! * A pair found overlapping (within rounding) while approaching collides now: `Some(0.0)`.

/// Time until two disks at contact distance `contact` (sum of radii) touch, given the relative position
/// `dr = r_j - r_i` and relative velocity `dv = v_j - v_i` (free flight, straight lines).
///
/// Solves `|dr + dv t| = contact` for the smaller root in the cancellation-free form
/// `t = c / (-b + sqrt(b^2 - |dv|^2 c))` with `b = dr.dv`, `c = |dr|^2 - contact^2` (for `b < 0`, `c > 0`).
#[inline(always)]
pub fn contact_time(dr: [f64; 2], dv: [f64; 2], contact: f64) -> Option<f64> {
    let b = dr[0] * dv[0] + dr[1] * dv[1];
    if b >= 0.0 {
        return None;
    }
    let c = dr[0] * dr[0] + dr[1] * dr[1] - contact * contact;
    if c <= 0.0 {
        return Some(0.0);
    }
    let dv2 = dv[0] * dv[0] + dv[1] * dv[1];
    let discriminant = b * b - dv2 * c;
    if discriminant <= 0.0 {
        return None;
    }
    Some(c / (discriminant.sqrt() - b))
}

/// [`contact_time`] without branches, for the inner loop: returns [`f64::MAX`] for "never". Same roots (the
/// `c <= 0` case gives `c / (sqrt(disc) - b) <= 0`, clamped to 0).
#[inline(always)]
pub fn contact_time_branchless(dr: [f64; 2], dv: [f64; 2], contact: f64) -> f64 {
    let b = dr[0] * dv[0] + dr[1] * dv[1];
    let c = dr[0] * dr[0] + dr[1] * dr[1] - contact * contact;
    let dv2 = dv[0] * dv[0] + dv[1] * dv[1];
    let discriminant = b * b - dv2 * c;
    let t = (c / (discriminant.max(0.0).sqrt() - b)).max(0.0);
    if b < 0.0 && discriminant > 0.0 {
        t
    } else {
        f64::MAX
    }
}

/// Time until a disk of radius `r` at `position` with `velocity` touches an immobile intruder of radius `R`
/// centred at `center` (the minimum image is the caller's job): [`contact_time`] with `dr = center - position`,
/// `dv = -velocity`, contact `R + r`.
#[inline(always)]
pub fn disk_intruder_time(
    position: [f64; 2],
    velocity: [f64; 2],
    center: [f64; 2],
    contact: f64,
) -> Option<f64> {
    contact_time(
        [center[0] - position[0], center[1] - position[1]],
        [-velocity[0], -velocity[1]],
        contact,
    )
}

/// Time until a coordinate `x` moving at speed `v` leaves the slab `[lower, upper)`; `None` if `v = 0`.
/// A coordinate already (by rounding) beyond the face it moves towards gives `Some(0.0)`.
#[inline(always)]
pub fn slab_exit_time(x: f64, v: f64, lower: f64, upper: f64) -> Option<f64> {
    if v > 0.0 {
        Some(((upper - x) / v).max(0.0))
    } else if v < 0.0 {
        Some(((lower - x) / v).max(0.0))
    } else {
        None
    }
}

/// [`slab_exit_time`] without branches on the sign of `v` (which is a coin toss, so a branch mispredicts
/// half the time): returns [`f64::MAX`] for `v = 0`, otherwise the same value.
#[inline(always)]
pub fn slab_exit_time_branchless(x: f64, v: f64, lower: f64, upper: f64) -> f64 {
    let face = if v > 0.0 { upper } else { lower };
    let t = ((face - x) / v).max(0.0);
    if v != 0.0 {
        t
    } else {
        f64::MAX
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_on_and_miss() {
        // Disks 10 apart approaching at relative speed 2 touch (distance 2) after 4.
        let t = contact_time([10.0, 0.0], [-2.0, 0.0], 2.0).unwrap();
        assert!((t - 4.0).abs() < 1e-15);
        assert!(contact_time([10.0, 0.0], [2.0, 0.0], 2.0).is_none());
        assert!(contact_time([10.0, 3.0], [-2.0, 0.0], 2.0).is_none());
        // Grazing at impact parameter 1: |(10 - 2t, 1)| = 2 at 2t = 10 - sqrt 3.
        let t = contact_time([10.0, 1.0], [-2.0, 0.0], 2.0).unwrap();
        assert!((t - (10.0 - 3f64.sqrt()) / 2.0).abs() < 1e-14);
        assert_eq!(contact_time([1.9, 0.0], [-1.0, 0.0], 2.0), Some(0.0));
    }

    #[test]
    fn branchless_agrees() {
        let cases = [
            ([10.0, 0.0], [-2.0, 0.0]),
            ([10.0, 0.0], [2.0, 0.0]),
            ([10.0, 3.0], [-2.0, 0.0]),
            ([10.0, 1.0], [-2.0, 0.0]),
            ([1.9, 0.0], [-1.0, 0.0]),
            ([1.9, 0.0], [1.0, 0.0]),
            ([3.0, 0.0], [0.0, 0.0]),
        ];
        for (dr, dv) in cases {
            let a = contact_time(dr, dv, 2.0).unwrap_or(f64::MAX);
            assert_eq!(a, contact_time_branchless(dr, dv, 2.0), "{dr:?} {dv:?}");
        }
    }

    #[test]
    fn stable_for_tiny_gaps() {
        // Gap 1e-12 at speed 1: the root keeps the accuracy of c.
        let t = contact_time([2.0 + 1e-12, 0.0], [-1.0, 0.0], 2.0).unwrap();
        // c = |dr|^2 - 4 carries a rounding error of ~1e-15 (absolute); the root keeps that accuracy.
        assert!((t - 1e-12).abs() < 1e-14, "{t}");
    }

    #[test]
    fn intruder_and_slab() {
        let t = disk_intruder_time([0.0, 0.0], [1.0, 0.0], [20.0, 0.0], 11.0).unwrap();
        assert!((t - 9.0).abs() < 1e-14);
        assert_eq!(slab_exit_time(0.5, 0.5, 0.0, 2.0), Some(3.0));
        assert_eq!(slab_exit_time(0.5, -0.5, 0.0, 2.0), Some(1.0));
        assert_eq!(slab_exit_time(0.5, 0.0, 0.0, 2.0), None);
        for (x, v) in [
            (0.5, 0.5),
            (0.5, -0.5),
            (0.5, 0.0),
            (2.0, 1.0),
            (0.0, -1.0),
            (-1e-12, -1.0),
        ] {
            assert_eq!(
                slab_exit_time(x, v, 0.0, 2.0).unwrap_or(f64::MAX),
                slab_exit_time_branchless(x, v, 0.0, 2.0)
            );
        }
    }
}
