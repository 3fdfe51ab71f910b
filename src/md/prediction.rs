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

/// [`contact_time_branchless`] for two pairs at once (relative positions `(rx, ry)`, velocities `(wx, wy)`
/// per lane). On x86-64 with SSE2 vector instructions (one square root and one division for both lanes); the
/// same values as the scalar function (up to the sign of a zero time).
#[inline(always)]
pub fn contact_time_two(
    rx: [f64; 2],
    ry: [f64; 2],
    wx: [f64; 2],
    wy: [f64; 2],
    contact: f64,
) -> [f64; 2] {
    #[cfg(target_arch = "x86_64")]
    {
        simd::contact_time_two(rx, ry, wx, wy, contact)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        [
            contact_time_branchless([rx[0], ry[0]], [wx[0], wy[0]], contact),
            contact_time_branchless([rx[1], ry[1]], [wx[1], wy[1]], contact),
        ]
    }
}

/// The SSE2 version of [`contact_time_two`]: one of the crate's two `unsafe` blocks (the other is the prefetch
/// hint of `md::engine::prefetch`), which the call of a `#[target_feature]` function needs even for a feature of
/// the x86-64 baseline.
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod simd {
    use std::arch::x86_64::*;

    #[inline(always)]
    pub fn contact_time_two(
        rx: [f64; 2],
        ry: [f64; 2],
        wx: [f64; 2],
        wy: [f64; 2],
        contact: f64,
    ) -> [f64; 2] {
        // SAFETY: SSE2 is part of the x86-64 baseline (every x86-64 CPU has it, and the target enables it),
        // and the function only does arithmetic on values passed in registers.
        unsafe { sse2(rx, ry, wx, wy, contact) }
    }

    #[inline(always)]
    pub fn slab_exit_time_two(p: [f64; 2], v: [f64; 2], face: [f64; 2]) -> [f64; 2] {
        // SAFETY: as in `contact_time_two`.
        unsafe { slab_sse2(p, v, face) }
    }

    #[target_feature(enable = "sse2")]
    #[inline]
    fn slab_sse2(p: [f64; 2], v: [f64; 2], face: [f64; 2]) -> [f64; 2] {
        let p = _mm_set_pd(p[1], p[0]);
        let v = _mm_set_pd(v[1], v[0]);
        let face = _mm_set_pd(face[1], face[0]);
        let zero = _mm_setzero_pd();
        let t = _mm_max_pd(_mm_div_pd(_mm_sub_pd(face, p), v), zero);
        let moving = _mm_cmpneq_pd(v, zero);
        let out = _mm_or_pd(
            _mm_and_pd(moving, t),
            _mm_andnot_pd(moving, _mm_set1_pd(f64::MAX)),
        );
        [_mm_cvtsd_f64(out), _mm_cvtsd_f64(_mm_unpackhi_pd(out, out))]
    }

    #[target_feature(enable = "sse2")]
    #[inline]
    fn sse2(rx: [f64; 2], ry: [f64; 2], wx: [f64; 2], wy: [f64; 2], contact: f64) -> [f64; 2] {
        let rx = _mm_set_pd(rx[1], rx[0]);
        let ry = _mm_set_pd(ry[1], ry[0]);
        let wx = _mm_set_pd(wx[1], wx[0]);
        let wy = _mm_set_pd(wy[1], wy[0]);
        let zero = _mm_setzero_pd();
        let b = _mm_add_pd(_mm_mul_pd(rx, wx), _mm_mul_pd(ry, wy));
        let c = _mm_sub_pd(
            _mm_add_pd(_mm_mul_pd(rx, rx), _mm_mul_pd(ry, ry)),
            _mm_set1_pd(contact * contact),
        );
        let dv2 = _mm_add_pd(_mm_mul_pd(wx, wx), _mm_mul_pd(wy, wy));
        let disc = _mm_sub_pd(_mm_mul_pd(b, b), _mm_mul_pd(dv2, c));
        let root = _mm_sqrt_pd(_mm_max_pd(disc, zero));
        let t = _mm_max_pd(_mm_div_pd(c, _mm_sub_pd(root, b)), zero);
        let valid = _mm_and_pd(_mm_cmplt_pd(b, zero), _mm_cmpgt_pd(disc, zero));
        let out = _mm_or_pd(
            _mm_and_pd(valid, t),
            _mm_andnot_pd(valid, _mm_set1_pd(f64::MAX)),
        );
        [_mm_cvtsd_f64(out), _mm_cvtsd_f64(_mm_unpackhi_pd(out, out))]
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

/// [`slab_exit_time_branchless`] for the two coordinates of a disk at once: `position` and `velocity` per
/// axis, the slab `[lower[a], upper[a])` per axis (one vector division on x86-64; the same values).
#[inline(always)]
pub fn slab_exit_times(
    position: [f64; 2],
    velocity: [f64; 2],
    lower: [f64; 2],
    upper: [f64; 2],
) -> [f64; 2] {
    let face = [
        if velocity[0] > 0.0 {
            upper[0]
        } else {
            lower[0]
        },
        if velocity[1] > 0.0 {
            upper[1]
        } else {
            lower[1]
        },
    ];
    #[cfg(target_arch = "x86_64")]
    {
        simd::slab_exit_time_two(position, velocity, face)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = face;
        [
            slab_exit_time_branchless(position[0], velocity[0], lower[0], upper[0]),
            slab_exit_time_branchless(position[1], velocity[1], lower[1], upper[1]),
        ]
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
            let two = contact_time_two([dr[0]; 2], [dr[1]; 2], [dv[0]; 2], [dv[1]; 2], 2.0);
            assert_eq!(two, [a; 2], "{dr:?} {dv:?}");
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
            let both = slab_exit_times([x, 0.5], [v, -v], [0.0, 0.0], [2.0, 1.0]);
            assert_eq!(both[0], slab_exit_time_branchless(x, v, 0.0, 2.0));
            assert_eq!(both[1], slab_exit_time_branchless(0.5, -v, 0.0, 1.0));
        }
    }
}
