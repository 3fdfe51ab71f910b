//! Adaptive integration of autonomous planar ODEs `dx/dt = v(x)` (Dormand-Prince 5(4) with PI step control),
//! used for overdamped trajectories of a test intruder in a force field.

/// Why an integration stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// The speed fell below the stationarity threshold: the path ended at (or very near) an equilibrium point.
    Stationary,
    /// The path entered a region the caller excluded (`v` returned `None`).
    Excluded,
    /// The path length reached its limit.
    LengthLimit,
    /// The number of accepted steps reached its limit.
    StepLimit,
    /// The step size underflowed (stiffness or a discontinuity in `v`).
    StepUnderflow,
    /// The path reached a point the caller's capture test accepted (e.g. close to a known stable equilibrium).
    Captured,
}

/// Settings of [`integrate_planar`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdeSettings {
    /// Relative tolerance per step (default 1e-6).
    pub relative_tolerance: f64,
    /// Absolute tolerance per step, in units of x (default 1e-6).
    pub absolute_tolerance: f64,
    /// Stop when |v| falls below this absolute speed (default 1e-12) ...
    pub stationary_speed: f64,
    /// ... or below this fraction of the starting speed (default 1e-6): near a stable point an explicit scheme
    /// ends up stability-limited and creeps, so "stationary" must be judged relative to the motion's scale.
    pub stationary_fraction: f64,
    /// Stop after this path length (default 1e3).
    pub max_length: f64,
    /// Stop after this many accepted steps (default 20000).
    pub max_steps: usize,
    /// Largest step in path length per step (default 1.0), so that the path is resolved for drawing.
    pub max_step_length: f64,
}

impl Default for OdeSettings {
    fn default() -> Self {
        OdeSettings {
            relative_tolerance: 1e-6,
            absolute_tolerance: 1e-6,
            stationary_speed: 1e-12,
            stationary_fraction: 1e-6,
            max_length: 1e3,
            max_steps: 20_000,
            max_step_length: 1.0,
        }
    }
}

/// An integrated path: the accepted points (starting point first) and why it stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// Accepted points `(x, y)`.
    pub points: Vec<[f64; 2]>,
    /// Elapsed time at each point.
    pub times: Vec<f64>,
    /// Why the integration ended.
    pub stop: StopReason,
}

// Dormand-Prince 5(4) tableau (the nodes c_i are not needed for an autonomous system).
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
const B5: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
const B4: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// Integrate `dx/dt = v(x)` from `start` with an adaptive Dormand-Prince 5(4) scheme.
///
/// `v` returns `None` where the path must stop (an excluded zone); the path then ends at its last accepted point.
/// Error control is per step, `|err_i| <= atol + rtol |x_i|` in each component.
///
/// # Behavior
/// * A start point where `v` is `None` gives a one-point path with [`StopReason::Excluded`].
/// * The step is capped so that one step moves at most `max_step_length`.
pub fn integrate_planar<F>(v: F, start: [f64; 2], settings: &OdeSettings) -> Path
where
    F: Fn([f64; 2]) -> Option<[f64; 2]>,
{
    integrate_planar_until(v, start, settings, |_| false)
}

/// [`integrate_planar`] that also stops, with [`StopReason::Captured`], at the first point (the start included)
/// where `captured` is true. Near a weak stable node the speed decays as `exp(-|lambda| t)` and a path creeps for
/// thousands of steps before it counts as stationary; capturing it within a small radius of the node ends it
/// there.
pub fn integrate_planar_until<F, C>(
    v: F,
    start: [f64; 2],
    settings: &OdeSettings,
    captured: C,
) -> Path
where
    F: Fn([f64; 2]) -> Option<[f64; 2]>,
    C: Fn([f64; 2]) -> bool,
{
    let mut points = vec![start];
    let mut times = vec![0.0];
    let Some(mut k_first) = v(start) else {
        return Path {
            points,
            times,
            stop: StopReason::Excluded,
        };
    };
    if captured(start) {
        return Path {
            points,
            times,
            stop: StopReason::Captured,
        };
    }
    let mut x = start;
    let mut t = 0.0;
    let mut length = 0.0;
    let speed0 = k_first[0].hypot(k_first[1]);
    if speed0 < settings.stationary_speed {
        return Path {
            points,
            times,
            stop: StopReason::Stationary,
        };
    }
    let stationary = settings
        .stationary_speed
        .max(settings.stationary_fraction * speed0);
    let mut h = (0.1 * settings.max_step_length / speed0).max(1e-300);
    let mut steps = 0;
    loop {
        let speed = k_first[0].hypot(k_first[1]);
        if speed < stationary {
            return Path {
                points,
                times,
                stop: StopReason::Stationary,
            };
        }
        h = h.min(settings.max_step_length / speed);
        let mut k = [[0.0; 2]; 7];
        k[0] = k_first;
        let mut excluded = false;
        for s in 1..7 {
            let mut xs = x;
            for (j, kj) in k.iter().enumerate().take(s) {
                xs[0] += h * A[s][j] * kj[0];
                xs[1] += h * A[s][j] * kj[1];
            }
            match v(xs) {
                Some(val) => k[s] = val,
                None => {
                    excluded = true;
                    break;
                }
            }
        }
        if excluded {
            // Shrink the step; if it is already tiny the path has reached the excluded zone.
            h *= 0.25;
            if h * speed < 1e-6 * settings.max_step_length {
                return Path {
                    points,
                    times,
                    stop: StopReason::Excluded,
                };
            }
            continue;
        }
        let mut x5 = x;
        let mut err = 0.0_f64;
        for c in 0..2 {
            let mut d5 = 0.0;
            let mut d4 = 0.0;
            for s in 0..7 {
                d5 += B5[s] * k[s][c];
                d4 += B4[s] * k[s][c];
            }
            x5[c] += h * d5;
            let scale = settings.absolute_tolerance
                + settings.relative_tolerance * x[c].abs().max(x5[c].abs());
            err = err.max((h * (d5 - d4)).abs() / scale);
        }
        if err <= 1.0 {
            length += (x5[0] - x[0]).hypot(x5[1] - x[1]);
            t += h;
            x = x5;
            points.push(x);
            times.push(t);
            k_first = k[6];
            steps += 1;
            if captured(x) {
                return Path {
                    points,
                    times,
                    stop: StopReason::Captured,
                };
            }
            if length >= settings.max_length {
                return Path {
                    points,
                    times,
                    stop: StopReason::LengthLimit,
                };
            }
            if steps >= settings.max_steps {
                return Path {
                    points,
                    times,
                    stop: StopReason::StepLimit,
                };
            }
        }
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        h *= factor;
        if !h.is_finite() || h * speed < 1e-14 * (1.0 + x[0].abs() + x[1].abs()) {
            return Path {
                points,
                times,
                stop: StopReason::StepUnderflow,
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slow_node_is_captured_within_the_radius_instead_of_creeping() {
        // dx/dt = -1e-4 x: stationary (speed below 1e-6 of the start) only after t = 1.4e5.
        let slow = |x: [f64; 2]| Some([-1e-4 * x[0], -1e-4 * x[1]]);
        let radius = 1e-3;
        let path = integrate_planar_until(slow, [1.0, 0.5], &OdeSettings::default(), |x| {
            x[0].hypot(x[1]) < radius
        });
        assert_eq!(path.stop, StopReason::Captured);
        let last = path.points.last().unwrap();
        assert!(last[0].hypot(last[1]) < radius, "{last:?}");
        let before = path.points[path.points.len() - 2];
        assert!(
            before[0].hypot(before[1]) >= radius,
            "stops at the first captured point"
        );
        let at_start = integrate_planar_until(slow, [0.0, 0.0], &OdeSettings::default(), |_| true);
        assert_eq!(
            (at_start.points.len(), at_start.stop),
            (1, StopReason::Captured)
        );
    }

    #[test]
    fn linear_decay_matches_exponential() {
        // dx/dt = -x: x(t) = x0 exp(-t). Compare at every accepted point.
        let path = integrate_planar(
            |x| Some([-x[0], -2.0 * x[1]]),
            [1.0, 1.0],
            &OdeSettings::default(),
        );
        assert_eq!(path.stop, StopReason::Stationary);
        for (p, &t) in path.points.iter().zip(&path.times) {
            assert!((p[0] - (-t).exp()).abs() < 1e-6, "{p:?} at {t}");
            assert!((p[1] - (-2.0 * t).exp()).abs() < 1e-6);
        }
    }

    #[test]
    fn rotation_conserves_radius() {
        let settings = OdeSettings {
            max_length: 20.0 * std::f64::consts::PI,
            ..Default::default()
        };
        let path = integrate_planar(|x| Some([-x[1], x[0]]), [1.0, 0.0], &settings);
        assert_eq!(path.stop, StopReason::LengthLimit);
        let last = path.points.last().unwrap();
        assert!((last[0].hypot(last[1]) - 1.0).abs() < 1e-4);
    }

    #[test]
    fn stops_at_excluded_zone() {
        // Move right at unit speed; x > 3 is excluded.
        let path = integrate_planar(
            |x| if x[0] > 3.0 { None } else { Some([1.0, 0.0]) },
            [0.0, 0.0],
            &OdeSettings::default(),
        );
        assert_eq!(path.stop, StopReason::Excluded);
        let last = path.points.last().unwrap();
        assert!(last[0] <= 3.0 && last[0] > 2.99, "{last:?}");
    }
}
