//! A general small dense complex Lyapunov solver, `M C + C M^dagger = Q` (docs/theory.md section 4.4).
//!
//! The equation is vectorised column-major with Kronecker products,
//! `(I (x) M + conj(M) (x) I) vec(C) = vec(Q)`, and the `n^2 x n^2` complex system is solved by partial-pivot LU
//! (faer) followed by one step of iterative refinement. Meant for the 3x3 longitudinal system (a 9x9 solve); the
//! cost grows as `n^6`.

use crate::error::{Error, Result};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

/// Solve `M C + C M^dagger = Q` for `C` (all `n x n`, complex, row-major `Vec<Vec<c64>>`-free: faer matrices).
///
/// # Behavior
/// * A unique solution exists when no two eigenvalues of `M` satisfy `lambda_i + conj(lambda_j) = 0`, in
///   particular when `M` is stable (all eigenvalues with positive real part, the sign convention of
///   `d_t a = -M a + noise`).
/// * For Hermitian `Q` the solution is Hermitian up to rounding.
///
/// # Errors
/// [`Error::Numerical`] if the shapes disagree or the solution is not finite (singular or near-singular system).
pub fn solve_lyapunov(drift: &Mat<c64>, noise: &Mat<c64>) -> Result<Mat<c64>> {
    let n = drift.nrows();
    if drift.ncols() != n || noise.nrows() != n || noise.ncols() != n {
        return Err(Error::numerical(
            "Lyapunov solver",
            format!(
                "shape mismatch: M is {}x{}, Q is {}x{}",
                drift.nrows(),
                drift.ncols(),
                noise.nrows(),
                noise.ncols()
            ),
        ));
    }
    let size = n * n;
    // vec index of C_{ij} (column-major): i + n j.
    let system = Mat::<c64>::from_fn(size, size, |row, col| {
        let (i, j) = (row % n, row / n);
        let (p, q) = (col % n, col / n);
        let mut value = c64::new(0.0, 0.0);
        // (M C)_{ij} = sum_p M_{ip} C_{pj}
        if q == j {
            value += drift[(i, p)];
        }
        // (C M^dagger)_{ij} = sum_q C_{iq} conj(M_{jq})
        if p == i {
            value += drift[(j, q)].conj();
        }
        value
    });
    let rhs = Mat::<c64>::from_fn(size, 1, |row, _| noise[(row % n, row / n)]);
    let lu = system.partial_piv_lu();
    let mut x = lu.solve(&rhs);
    // One step of iterative refinement: x += A^{-1} (b - A x).
    let residual = &rhs - &system * &x;
    let correction = lu.solve(&residual);
    x += &correction;
    let solution = Mat::<c64>::from_fn(n, n, |i, j| x[(i + n * j, 0)]);
    for j in 0..n {
        for i in 0..n {
            let v = solution[(i, j)];
            if !(v.re.is_finite() && v.im.is_finite()) {
                return Err(Error::numerical(
                    "Lyapunov solver",
                    "non-finite solution (the system M C + C M^dagger = Q is singular)",
                ));
            }
        }
    }
    Ok(solution)
}

/// The residual `max |M C + C M^dagger - Q|` (entrywise), for tests and diagnostics.
pub fn lyapunov_residual(drift: &Mat<c64>, noise: &Mat<c64>, solution: &Mat<c64>) -> f64 {
    let lhs = drift * solution + solution * drift.adjoint() - noise;
    let mut worst = 0.0_f64;
    for j in 0..lhs.ncols() {
        for i in 0..lhs.nrows() {
            worst = worst.max(lhs[(i, j)].norm());
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Residual tolerance relative to |M| |C| + |Q|: a modest multiple of machine epsilon times the system size.
    const RELATIVE_RESIDUAL: f64 = 1e-12;

    fn max_abs(m: &Mat<c64>) -> f64 {
        let mut w = 0.0_f64;
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                w = w.max(m[(i, j)].norm());
            }
        }
        w
    }

    #[test]
    fn scalar_case() {
        let m = Mat::<c64>::from_fn(1, 1, |_, _| c64::new(2.0, 3.0));
        let q = Mat::<c64>::from_fn(1, 1, |_, _| c64::new(8.0, 0.0));
        let c = solve_lyapunov(&m, &q).unwrap();
        // (2 + 3i) c + c (2 - 3i) = 4 c = 8
        assert!((c[(0, 0)] - c64::new(2.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn shape_mismatch_is_an_error() {
        let m = Mat::<c64>::zeros(2, 2);
        let q = Mat::<c64>::zeros(3, 3);
        assert!(solve_lyapunov(&m, &q).is_err());
    }

    proptest! {
        #[test]
        fn residual_is_small_on_random_stable_matrices(
            entries in prop::collection::vec(-1.0f64..1.0, 18),
            noise in prop::collection::vec(-1.0f64..1.0, 9),
            shift in 0.1f64..3.0,
        ) {
            let n = 3;
            // Stable: a random matrix shifted by more than its spectral radius bound.
            let bound: f64 = entries.iter().map(|x| x.abs()).sum::<f64>();
            let m = Mat::<c64>::from_fn(n, n, |i, j| {
                let base = c64::new(entries[i * n + j], entries[9 + i * n + j]);
                if i == j { base + c64::new(bound + shift, 0.0) } else { base }
            });
            // Hermitian positive semidefinite noise Q = B B^dagger.
            let b = Mat::<c64>::from_fn(n, n, |i, j| c64::new(noise[i * n + j], 0.5 * noise[j * n + i]));
            let q = &b * b.adjoint();
            let c = solve_lyapunov(&m, &q).unwrap();
            let scale = 2.0 * max_abs(&m) * max_abs(&c) + max_abs(&q);
            prop_assert!(lyapunov_residual(&m, &q, &c) <= RELATIVE_RESIDUAL * scale);
        }
    }
}
