//! Zeros of planar vector fields: Newton iteration with a finite-difference Jacobian, and classification of a
//! zero of an overdamped flow `dx/dt = F(x)` from the eigenvalues of the Jacobian of `F`.

/// Kind of an equilibrium point of the overdamped motion `dx/dt = F(x)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum EquilibriumKind {
    /// Both eigenvalues have negative real part: nearby paths converge.
    Stable,
    /// Both eigenvalues have positive real part: nearby paths leave.
    Unstable,
    /// Real eigenvalues of opposite sign.
    Saddle,
    /// An eigenvalue with (numerically) zero real part: not classified.
    Degenerate,
}

impl std::fmt::Display for EquilibriumKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = match self {
            EquilibriumKind::Stable => "stable",
            EquilibriumKind::Unstable => "unstable",
            EquilibriumKind::Saddle => "saddle",
            EquilibriumKind::Degenerate => "degenerate",
        };
        f.write_str(s)
    }
}

/// A located zero of the field with its linearisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Equilibrium {
    /// Position.
    pub position: [f64; 2],
    /// Jacobian `dF_i/dx_j` (row i, column j).
    pub jacobian: [[f64; 2]; 2],
    /// Eigenvalues as (real, imaginary) pairs.
    pub eigenvalues: [(f64, f64); 2],
    /// Classification.
    pub kind: EquilibriumKind,
    /// |F| at the position after the iteration.
    pub residual: f64,
}

/// Central-difference Jacobian of `f` at `x` with step `h`. `None` if `f` is undefined at a stencil point.
pub fn jacobian<F>(f: &F, x: [f64; 2], h: f64) -> Option<[[f64; 2]; 2]>
where
    F: Fn([f64; 2]) -> Option<[f64; 2]>,
{
    let xp = f([x[0] + h, x[1]])?;
    let xm = f([x[0] - h, x[1]])?;
    let yp = f([x[0], x[1] + h])?;
    let ym = f([x[0], x[1] - h])?;
    Some([
        [(xp[0] - xm[0]) / (2.0 * h), (yp[0] - ym[0]) / (2.0 * h)],
        [(xp[1] - xm[1]) / (2.0 * h), (yp[1] - ym[1]) / (2.0 * h)],
    ])
}

/// Eigenvalues of a real 2x2 matrix and the equilibrium kind they imply. `scale` sets what counts as a zero
/// real part (relative to the largest eigenvalue modulus).
pub fn classify(j: [[f64; 2]; 2]) -> ([(f64, f64); 2], EquilibriumKind) {
    let trace = j[0][0] + j[1][1];
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    let disc = trace * trace / 4.0 - det;
    let eig = if disc >= 0.0 {
        let s = disc.sqrt();
        [(trace / 2.0 - s, 0.0), (trace / 2.0 + s, 0.0)]
    } else {
        let s = (-disc).sqrt();
        [(trace / 2.0, -s), (trace / 2.0, s)]
    };
    let modulus = eig[0].0.hypot(eig[0].1).max(eig[1].0.hypot(eig[1].1));
    let zero = 1e-6 * modulus;
    let kind = if modulus == 0.0 || eig.iter().any(|e| e.0.abs() <= zero) {
        EquilibriumKind::Degenerate
    } else if eig[0].0 < 0.0 && eig[1].0 < 0.0 {
        EquilibriumKind::Stable
    } else if eig[0].0 > 0.0 && eig[1].0 > 0.0 {
        EquilibriumKind::Unstable
    } else {
        EquilibriumKind::Saddle
    };
    (eig, kind)
}

/// Newton iteration for `f(x) = 0` from `start`, with a finite-difference Jacobian of step `h` and a damped step
/// no longer than `max_step`. Returns the zero if `|f| <= tolerance` is reached within `max_iterations`.
pub fn newton<F>(
    f: &F,
    start: [f64; 2],
    h: f64,
    max_step: f64,
    tolerance: f64,
    max_iterations: usize,
) -> Option<[f64; 2]>
where
    F: Fn([f64; 2]) -> Option<[f64; 2]>,
{
    let mut x = start;
    for _ in 0..max_iterations {
        let fx = f(x)?;
        if fx[0].hypot(fx[1]) <= tolerance {
            return Some(x);
        }
        let j = jacobian(f, x, h)?;
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let mut dx = [
            -(j[1][1] * fx[0] - j[0][1] * fx[1]) / det,
            -(-j[1][0] * fx[0] + j[0][0] * fx[1]) / det,
        ];
        let len = dx[0].hypot(dx[1]);
        if len > max_step {
            dx = [dx[0] * max_step / len, dx[1] * max_step / len];
        }
        x = [x[0] + dx[0], x[1] + dx[1]];
    }
    let fx = f(x)?;
    (fx[0].hypot(fx[1]) <= tolerance).then_some(x)
}

/// Locate and classify the zeros of `f` inside a rectangular grid: every grid cell whose corner values change
/// sign in both components seeds a Newton iteration; converged zeros closer than `merge_distance` are merged.
///
/// `xs`, `ys` are the grid lines; `values[iy][ix]` holds `f` at `(xs[ix], ys[iy])` (`None` where excluded).
pub fn find_equilibria<F>(
    f: &F,
    xs: &[f64],
    ys: &[f64],
    values: &[Vec<Option<[f64; 2]>>],
    tolerance: f64,
    merge_distance: f64,
) -> Vec<Equilibrium>
where
    F: Fn([f64; 2]) -> Option<[f64; 2]>,
{
    let mut found: Vec<Equilibrium> = Vec::new();
    let dx = if xs.len() > 1 {
        (xs[1] - xs[0]).abs()
    } else {
        1.0
    };
    let dy = if ys.len() > 1 {
        (ys[1] - ys[0]).abs()
    } else {
        1.0
    };
    let h = 1e-3 * dx.min(dy);
    for iy in 0..ys.len().saturating_sub(1) {
        for ix in 0..xs.len().saturating_sub(1) {
            let corners = [
                values[iy][ix],
                values[iy][ix + 1],
                values[iy + 1][ix],
                values[iy + 1][ix + 1],
            ];
            // A cell with a missing corner value is skipped.
            let Some(c) = corners.iter().copied().collect::<Option<Vec<[f64; 2]>>>() else {
                continue;
            };
            let changes = |k: usize| {
                let min = c.iter().map(|v| v[k]).fold(f64::INFINITY, f64::min);
                let max = c.iter().map(|v| v[k]).fold(f64::NEG_INFINITY, f64::max);
                min <= 0.0 && max >= 0.0
            };
            if !(changes(0) && changes(1)) {
                continue;
            }
            let start = [0.5 * (xs[ix] + xs[ix + 1]), 0.5 * (ys[iy] + ys[iy + 1])];
            let Some(x) = newton(f, start, h, 0.5 * dx.min(dy), tolerance, 50) else {
                continue;
            };
            // Accept only zeros within one cell of the seeding cell, so that each zero is found where it is.
            if (x[0] - start[0]).abs() > 1.5 * dx || (x[1] - start[1]).abs() > 1.5 * dy {
                continue;
            }
            if found
                .iter()
                .any(|e| (e.position[0] - x[0]).hypot(e.position[1] - x[1]) < merge_distance)
            {
                continue;
            }
            let Some(j) = jacobian(f, x, h) else { continue };
            let (eigenvalues, kind) = classify(j);
            let fx = f(x).unwrap_or([f64::NAN; 2]);
            found.push(Equilibrium {
                position: x,
                jacobian: j,
                eigenvalues,
                kind,
                residual: fx[0].hypot(fx[1]),
            });
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classifies_linear_fields() {
        assert_eq!(
            classify([[-1.0, 0.0], [0.0, -2.0]]).1,
            EquilibriumKind::Stable
        );
        assert_eq!(
            classify([[1.0, 0.0], [0.0, 2.0]]).1,
            EquilibriumKind::Unstable
        );
        assert_eq!(
            classify([[1.0, 0.0], [0.0, -2.0]]).1,
            EquilibriumKind::Saddle
        );
        assert_eq!(
            classify([[-0.1, -1.0], [1.0, -0.1]]).1,
            EquilibriumKind::Stable
        );
    }

    #[test]
    fn finds_the_zeros_of_a_gradient_field() {
        // F = -grad U with U = (x^2 - 1)^2 + y^2: stable at (+-1, 0), saddle at (0, 0).
        let f = |p: [f64; 2]| Some([-4.0 * p[0] * (p[0] * p[0] - 1.0), -2.0 * p[1]]);
        let xs: Vec<f64> = (0..=40).map(|i| -2.0 + 0.1 * i as f64 + 0.013).collect();
        let ys: Vec<f64> = (0..=40).map(|i| -2.0 + 0.1 * i as f64 + 0.017).collect();
        let values: Vec<Vec<_>> = ys
            .iter()
            .map(|&y| xs.iter().map(|&x| f([x, y])).collect())
            .collect();
        let mut eq = find_equilibria(&f, &xs, &ys, &values, 1e-12, 0.05);
        eq.sort_by(|a, b| a.position[0].total_cmp(&b.position[0]));
        assert_eq!(eq.len(), 3, "{eq:?}");
        assert_eq!(eq[0].kind, EquilibriumKind::Stable);
        assert_eq!(eq[1].kind, EquilibriumKind::Saddle);
        assert_eq!(eq[2].kind, EquilibriumKind::Stable);
        assert!((eq[0].position[0] + 1.0).abs() < 1e-9 && eq[1].position[0].abs() < 1e-9);
    }
}
