//! Collision rules: given the state at contact, return the velocity changes (the impulse record). No
//! bookkeeping; the engine applies the changes and the observers consume the impulses.

/// The outcome of a disk-disk collision of equal masses: `delta_v` is added to disk `i`, subtracted from
/// disk `j`; `impulse` is the magnitude `m |delta_v|` of the momentum transferred along the line of centres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairImpulse {
    /// Velocity change of disk `i` (disk `j` gets the opposite).
    pub delta_v: [f64; 2],
    /// Magnitude of the momentum exchanged (mass times speed).
    pub impulse: f64,
}

/// Smooth inelastic collision of two equal disks (mass `mass`) with normal restitution `restitution`.
/// `dr = r_j - r_i` at contact, `dv = v_j - v_i`. With `n = dr/|dr|` and `g = dv.n < 0` (approaching),
/// `delta v_i = (1 + alpha)/2 g n`, `delta v_j = -delta v_i`; the normal relative velocity becomes `-alpha g`.
/// Returns `None` for a pair that is not approaching (nothing happens).
#[inline(always)]
pub fn disk_disk(dr: [f64; 2], dv: [f64; 2], restitution: f64, mass: f64) -> Option<PairImpulse> {
    let distance2 = dr[0] * dr[0] + dr[1] * dr[1];
    let b = dr[0] * dv[0] + dr[1] * dv[1];
    if b >= 0.0 || distance2 == 0.0 {
        return None;
    }
    // (1 + alpha)/2 * (dv.n) n = (1 + alpha)/2 * b / |dr|^2 * dr
    let factor = 0.5 * (1.0 + restitution) * b / distance2;
    let delta_v = [factor * dr[0], factor * dr[1]];
    Some(PairImpulse {
        delta_v,
        impulse: mass * factor.abs() * distance2.sqrt(),
    })
}

/// Collision of a disk with an immobile (infinite-mass) intruder: `dr = center - r` at contact. With
/// `n = dr/|dr|` and `g = v.n > 0` (approaching), `delta v = -(1 + alpha) g n`. The momentum given to the
/// intruder is `-m delta v`. Returns `None` if the disk is not approaching.
#[inline(always)]
pub fn disk_intruder(dr: [f64; 2], velocity: [f64; 2], restitution: f64) -> Option<[f64; 2]> {
    let distance2 = dr[0] * dr[0] + dr[1] * dr[1];
    let b = dr[0] * velocity[0] + dr[1] * velocity[1];
    if b <= 0.0 || distance2 == 0.0 {
        return None;
    }
    let factor = -(1.0 + restitution) * b / distance2;
    Some([factor * dr[0], factor * dr[1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elastic_head_on_exchanges_velocities() {
        let out = disk_disk([2.0, 0.0], [-2.0, 0.0], 1.0, 1.0).unwrap();
        // v_i = (1,0), v_j = (-1,0): after, v_i = (-1,0).
        assert_eq!(out.delta_v, [-2.0, 0.0]);
        assert!((out.impulse - 2.0).abs() < 1e-15);
    }

    #[test]
    fn inelastic_normal_velocity_scaled() {
        let dr = [1.2, 1.6];
        let vi = [0.3, 0.7];
        let vj = [-0.5, -0.9];
        let dv = [vj[0] - vi[0], vj[1] - vi[1]];
        let out = disk_disk(dr, dv, 0.8, 1.0).unwrap();
        let vi2 = [vi[0] + out.delta_v[0], vi[1] + out.delta_v[1]];
        let vj2 = [vj[0] - out.delta_v[0], vj[1] - out.delta_v[1]];
        let n = [0.6, 0.8];
        let g_before = dv[0] * n[0] + dv[1] * n[1];
        let g_after = (vj2[0] - vi2[0]) * n[0] + (vj2[1] - vi2[1]) * n[1];
        assert!((g_after + 0.8 * g_before).abs() < 1e-14);
        // Tangential part unchanged.
        let t = [-0.8, 0.6];
        let tb = dv[0] * t[0] + dv[1] * t[1];
        let ta = (vj2[0] - vi2[0]) * t[0] + (vj2[1] - vi2[1]) * t[1];
        assert!((ta - tb).abs() < 1e-14);
    }

    #[test]
    fn wall_reflects() {
        let dv = disk_intruder([11.0, 0.0], [1.0, 0.5], 1.0).unwrap();
        assert_eq!(dv, [-2.0, 0.0]);
        assert!(disk_intruder([11.0, 0.0], [-1.0, 0.5], 1.0).is_none());
    }
}
