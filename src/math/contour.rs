//! Zero-level contours of a scalar field on a rectangular grid (marching squares), as line segments.

/// Segments of the zero contour of `values[iy][ix]` sampled at `(xs[ix], ys[iy])`. Cells with a missing corner
/// (`None`) are skipped. Each segment joins two points where linear interpolation along a cell edge gives zero.
///
/// # Behavior
/// * Saddle cells (alternating corner signs) are resolved with the cell-centre average.
/// * An exact zero at a corner counts as positive, so that a contour through a node is drawn once.
pub fn zero_contour(xs: &[f64], ys: &[f64], values: &[Vec<Option<f64>>]) -> Vec<[(f64, f64); 2]> {
    let mut segments = Vec::new();
    for iy in 0..ys.len().saturating_sub(1) {
        for ix in 0..xs.len().saturating_sub(1) {
            // Corners counter-clockwise from bottom-left.
            let c = [
                (xs[ix], ys[iy], values[iy][ix]),
                (xs[ix + 1], ys[iy], values[iy][ix + 1]),
                (xs[ix + 1], ys[iy + 1], values[iy + 1][ix + 1]),
                (xs[ix], ys[iy + 1], values[iy + 1][ix]),
            ];
            // A cell with a missing or non-finite corner value has no segment.
            let Some(v) = c
                .iter()
                .map(|p| p.2.filter(|v| v.is_finite()))
                .collect::<Option<Vec<f64>>>()
            else {
                continue;
            };
            let crossing = |a: usize, b: usize| -> Option<(f64, f64)> {
                let (va, vb) = (v[a], v[b]);
                if (va >= 0.0) == (vb >= 0.0) {
                    return None;
                }
                let t = va / (va - vb);
                Some((
                    c[a].0 + t * (c[b].0 - c[a].0),
                    c[a].1 + t * (c[b].1 - c[a].1),
                ))
            };
            let points: Vec<(f64, f64)> = [(0, 1), (1, 2), (2, 3), (3, 0)]
                .iter()
                .filter_map(|&(a, b)| crossing(a, b))
                .collect();
            match points.len() {
                2 => segments.push([points[0], points[1]]),
                4 => {
                    // Saddle: edges in order (bottom, right, top, left). Pair by the centre's sign.
                    let centre = v.iter().sum::<f64>() / 4.0;
                    if (centre >= 0.0) == (v[0] >= 0.0) {
                        segments.push([points[0], points[1]]);
                        segments.push([points[2], points[3]]);
                    } else {
                        segments.push([points[3], points[0]]);
                        segments.push([points[1], points[2]]);
                    }
                }
                _ => {}
            }
        }
    }
    segments
}

/// Join segments into polylines, breaking with a `(NaN, NaN)` point between pieces (for drawing).
pub fn segments_to_polyline(segments: &[[(f64, f64); 2]]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(segments.len() * 3);
    for s in segments {
        out.push(s[0]);
        out.push(s[1]);
        out.push((f64::NAN, f64::NAN));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_contour_lies_on_the_circle() {
        let xs: Vec<f64> = (0..=50).map(|i| -2.0 + 0.08 * i as f64).collect();
        let ys = xs.clone();
        let values: Vec<Vec<Option<f64>>> = ys
            .iter()
            .map(|&y| xs.iter().map(|&x| Some(x * x + y * y - 1.0)).collect())
            .collect();
        let segs = zero_contour(&xs, &ys, &values);
        assert!(segs.len() > 40);
        for s in &segs {
            for p in s {
                assert!((p.0.hypot(p.1) - 1.0).abs() < 0.01, "{p:?}");
            }
        }
    }
}
