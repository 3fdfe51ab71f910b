//! Colour scales: a diverging blue-white-red scale for signed forces and a sequential scale for magnitudes.

use plotters::style::RGBColor;

fn lerp(a: (f64, f64, f64), b: (f64, f64, f64), t: f64) -> (f64, f64, f64) {
    (
        a.0 + (b.0 - a.0) * t,
        a.1 + (b.1 - a.1) * t,
        a.2 + (b.2 - a.2) * t,
    )
}

fn piecewise(stops: &[(f64, f64, f64)], t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
    let i = (t.floor() as usize).min(stops.len() - 2);
    let c = lerp(stops[i], stops[i + 1], t - i as f64);
    RGBColor(c.0.round() as u8, c.1.round() as u8, c.2.round() as u8)
}

/// Diverging scale: `value / limit` in `[-1, 1]`; negative (attraction) red, zero white, positive (repulsion)
/// blue, following the SSW12 phase diagrams.
pub fn diverging(value: f64, limit: f64) -> RGBColor {
    let t = if limit > 0.0 {
        (value / limit).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    if !t.is_finite() {
        return RGBColor(200, 200, 200);
    }
    const WHITE: (f64, f64, f64) = (247.0, 247.0, 247.0);
    if t >= 0.0 {
        piecewise(
            &[
                WHITE,
                (146.0, 197.0, 222.0),
                (67.0, 147.0, 195.0),
                (5.0, 48.0, 97.0),
            ],
            t,
        )
    } else {
        piecewise(
            &[
                WHITE,
                (244.0, 165.0, 130.0),
                (214.0, 96.0, 77.0),
                (103.0, 0.0, 31.0),
            ],
            -t,
        )
    }
}

/// Sequential scale (viridis-like) for `t` in `[0, 1]`.
pub fn sequential(t: f64) -> RGBColor {
    piecewise(
        &[
            (68.0, 1.0, 84.0),
            (59.0, 82.0, 139.0),
            (33.0, 145.0, 140.0),
            (94.0, 201.0, 98.0),
            (253.0, 231.0, 37.0),
        ],
        if t.is_finite() { t } else { 0.0 },
    )
}

/// A colour-blind-friendly palette (Okabe-Ito) and four darker colours for figures with many series (the
/// measured points use [`MEASURED`]), indexed by `plot::lines::Series::color`.
pub const PALETTE: [RGBColor; 12] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
    RGBColor(120, 120, 120),
    RGBColor(165, 0, 38),
    RGBColor(106, 61, 154),
    RGBColor(140, 81, 10),
];

/// Palette indices of measured (MD) points: crimson, purple, brown, never a theory curve's colour in the
/// reproduce figures.
pub const MEASURED: [usize; 3] = [9, 10, 11];

/// Colours for overlays on maps: black first (the main curve), then [`PALETTE`] without its black and yellow.
pub fn series(index: usize) -> RGBColor {
    const ORDER: [usize; 6] = [6, 0, 1, 2, 3, 5];
    PALETTE[ORDER[index % ORDER.len()]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diverging_is_white_at_zero_blue_positive_red_negative() {
        assert_eq!(diverging(0.0, 1.0), RGBColor(247, 247, 247));
        let blue = diverging(1.0, 1.0);
        assert!(blue.2 > blue.0);
        let red = diverging(-1.0, 1.0);
        assert!(red.0 > red.2);
    }
}
