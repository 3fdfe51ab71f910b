//! Bracketed root finding (Brent's method), used for the sign-change density `phi*` (docs/theory.md
//! section 5.3).

use crate::error::{Error, Result};

/// Why [`brent`] stopped successfully.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root {
    /// The root estimate.
    pub value: f64,
    /// Number of function evaluations used.
    pub evaluations: usize,
}

/// Find a root of `f` in `[lower, upper]` by Brent's method (inverse quadratic interpolation, secant and
/// bisection), to absolute tolerance `tolerance` in `x`.
///
/// # Errors
/// [`Error::Numerical`] if `f(lower)` and `f(upper)` have the same sign (not bracketed), if `f` is not finite at
/// an evaluated point, or if 200 iterations do not converge.
pub fn brent(
    mut f: impl FnMut(f64) -> f64,
    lower: f64,
    upper: f64,
    tolerance: f64,
) -> Result<Root> {
    let (mut a, mut b) = (lower, upper);
    let (mut fa, mut fb) = (f(a), f(b));
    let mut evaluations = 2;
    if !(fa.is_finite() && fb.is_finite()) {
        return Err(Error::numerical(
            "root finding",
            format!("function not finite at the bracket ends [{a}, {b}]"),
        ));
    }
    if fa == 0.0 {
        return Ok(Root {
            value: a,
            evaluations,
        });
    }
    if fb == 0.0 {
        return Ok(Root {
            value: b,
            evaluations,
        });
    }
    if fa.signum() == fb.signum() {
        return Err(Error::numerical(
            "root finding",
            format!("root not bracketed: f({a}) = {fa} and f({b}) = {fb} have the same sign"),
        ));
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for iteration in 0..200 {
        evaluations = 2 + iteration;
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * tolerance;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Ok(Root {
                value: b,
                evaluations,
            });
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
        if !fb.is_finite() {
            return Err(Error::numerical(
                "root finding",
                format!("function not finite at x = {b}"),
            ));
        }
    }
    Err(Error::numerical(
        "root finding",
        "Brent's method did not converge in 200 iterations",
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_sqrt_two() {
        let root = brent(|x| x * x - 2.0, 0.0, 2.0, 1e-14).unwrap();
        assert!((root.value - 2f64.sqrt()).abs() < 1e-13);
        assert!(root.evaluations < 20);
    }

    #[test]
    fn unbracketed_is_a_typed_error() {
        let e = brent(|x| x * x + 1.0, -1.0, 1.0, 1e-12).unwrap_err();
        assert!(e.to_string().contains("not bracketed"), "{e}");
    }
}
