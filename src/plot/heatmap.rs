//! Heatmaps of a signed scalar on a rectangular grid (diverging colour scale with a colour bar), with line
//! overlays (interfaces; dashed for other values of a third parameter).

use super::colour::diverging;
use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// A line drawn over a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Overlay {
    /// Points in data coordinates; a NaN coordinate breaks the line.
    pub points: Vec<(f64, f64)>,
    /// Legend label (empty: no legend entry).
    pub label: String,
    /// Dashed instead of solid.
    pub dashed: bool,
    /// Line colour.
    pub colour: RGBColor,
}

/// A heatmap figure.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatmapFigure<'a> {
    /// Title above the plot.
    pub title: String,
    /// x-axis label, with units.
    pub x_label: String,
    /// y-axis label, with units.
    pub y_label: String,
    /// Colour-bar label, with units.
    pub colourbar_label: String,
    /// Grid lines along x (increasing).
    pub xs: &'a [f64],
    /// Grid lines along y (increasing).
    pub ys: &'a [f64],
    /// `values[iy][ix]` at `(xs[ix], ys[iy])`; NaN cells are grey.
    pub values: &'a [Vec<f64>],
    /// Lines drawn on top.
    pub overlays: Vec<Overlay>,
    /// Symmetric colour limit; `None` takes the 98th percentile of |value| (so that a few extreme cells do not
    /// wash out the rest).
    pub limit: Option<f64>,
}

/// Symmetric colour limit: the `quantile` of |values| (finite values only).
pub fn symmetric_limit(values: &[Vec<f64>], quantile: f64) -> f64 {
    let mut all: Vec<f64> = values
        .iter()
        .flatten()
        .filter(|v| v.is_finite())
        .map(|v| v.abs())
        .collect();
    if all.is_empty() {
        return 1.0;
    }
    all.sort_by(f64::total_cmp);
    let i = ((all.len() - 1) as f64 * quantile.clamp(0.0, 1.0)).round() as usize;
    let l = all[i];
    if l > 0.0 {
        l
    } else {
        all[all.len() - 1].max(1e-300)
    }
}

/// Cell edges around grid nodes: midpoints inside, half a spacing outside.
fn edges(nodes: &[f64]) -> Vec<f64> {
    let n = nodes.len();
    if n == 1 {
        return vec![nodes[0] - 0.5, nodes[0] + 0.5];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(nodes[0] - 0.5 * (nodes[1] - nodes[0]));
    for w in nodes.windows(2) {
        e.push(0.5 * (w[0] + w[1]));
    }
    e.push(nodes[n - 1] + 0.5 * (nodes[n - 1] - nodes[n - 2]));
    e
}

/// The legend of `overlays` as the map figures draw it: `(label, dashed)` of every labelled overlay with a
/// piece of at least two finite points (an overlay that draws nothing gets no entry), in order.
pub fn legend_entries(overlays: &[Overlay]) -> Vec<(String, bool)> {
    overlays
        .iter()
        .filter(|o| !o.label.is_empty() && drawable(o))
        .map(|o| (o.label.clone(), o.dashed))
        .collect()
}

/// Whether an overlay has a piece of at least two finite points.
fn drawable(o: &Overlay) -> bool {
    o.points
        .split(|p| !(p.0.is_finite() && p.1.is_finite()))
        .any(|piece| piece.len() >= 2)
}

/// Draw overlays (solid or dashed, NaN-separated pieces) on a chart, with the legend entries of
/// [`legend_entries`].
pub(crate) fn draw_overlays<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    overlays: &[Overlay],
) -> std::result::Result<bool, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let mut any_label = false;
    for o in overlays {
        let style = ShapeStyle::from(&o.colour).stroke_width(2);
        let mut labelled = false;
        for piece in o.points.split(|p| !(p.0.is_finite() && p.1.is_finite())) {
            if piece.len() < 2 {
                continue;
            }
            let pts = piece.to_vec();
            let anno = if o.dashed {
                chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))?
            } else {
                chart.draw_series(LineSeries::new(pts, style))?
            };
            if !labelled && !o.label.is_empty() {
                let colour = o.colour;
                // The legend draws a dashed overlay dashed, as it is drawn.
                let pieces: [Vec<(i32, i32)>; 2] = if o.dashed {
                    [vec![(0, 0), (7, 0)], vec![(12, 0), (19, 0)]]
                } else {
                    [vec![(0, 0), (20, 0)], vec![]]
                };
                anno.label(super::typeset(&o.label)).legend(move |(x, y)| {
                    let [a, b] = pieces.clone();
                    EmptyElement::at((x, y))
                        + PathElement::new(a, colour.stroke_width(2))
                        + PathElement::new(b, colour.stroke_width(2))
                });
                labelled = true;
                any_label = true;
            }
        }
    }
    Ok(any_label)
}

/// Tick label of a linear colour bar: 0 for rounding residue, plain decimals between 0.01 and 1e4, otherwise
/// scientific notation.
fn colourbar_tick(v: f64) -> String {
    let a = v.abs();
    if a < 1e-12 {
        "0".to_string()
    } else if (0.0095..1e4).contains(&a) {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.1e}")
    }
}

/// Chart type shared by the map figures.
pub(crate) type MapChart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The legend box of the map figures (upper right, white background).
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut MapChart<'a, DB>,
    overlays: &[Overlay],
) -> std::result::Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let (x, y) = (chart.x_range(), chart.y_range());
    let position = legend_corner(overlays, (x.start, x.end), (y.start, y.end));
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    Ok(())
}

/// The corner of the frame `x` by `y` whose box (the outer 40 % in x and 25 % in y) holds the fewest overlay
/// points, so that the legend covers as little of the curves as it can; upper right on a tie.
pub(crate) fn legend_corner(
    overlays: &[Overlay],
    x: (f64, f64),
    y: (f64, f64),
) -> SeriesLabelPosition {
    let fraction = |v: f64, (lo, hi): (f64, f64)| (v - lo) / (hi - lo);
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let count = |right: bool, upper: bool| {
        overlays
            .iter()
            .flat_map(|o| o.points.iter())
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .filter(|p| {
                let (fx, fy) = (fraction(p.0, x), fraction(p.1, y));
                let in_x = if right { fx >= 0.6 } else { fx <= 0.4 };
                let in_y = if upper { fy >= 0.75 } else { fy <= 0.25 };
                in_x && in_y
            })
            .count()
    };
    corners
        .into_iter()
        .min_by_key(|&(_, right, upper)| count(right, upper))
        .map_or(SeriesLabelPosition::UpperRight, |c| c.0)
}

/// A vertical colour bar over `range` in `area`: `colour_of(value)` fills it, `labels` ticks formatted by
/// `format`, and `label` as its axis title.
pub(crate) fn draw_colourbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    range: (f64, f64),
    label: &str,
    labels: usize,
    format: &dyn Fn(&f64) -> String,
    colour_of: &dyn Fn(f64) -> RGBColor,
) -> std::result::Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let (lo, hi) = range;
    let mut cb = ChartBuilder::on(area)
        .margin_top(45)
        .margin_bottom(62)
        .margin_right(30)
        .y_label_area_size(100)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    cb.configure_mesh()
        .disable_x_axis()
        .disable_mesh()
        .y_desc(super::typeset(label))
        .y_labels(labels)
        .y_label_formatter(format)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()?;
    let steps = 200;
    cb.draw_series((0..steps).map(|i| {
        let a = lo + (hi - lo) * i as f64 / steps as f64;
        let b = lo + (hi - lo) * (i + 1) as f64 / steps as f64;
        Rectangle::new([(0.0, a), (1.0, b)], colour_of(0.5 * (a + b)).filled())
    }))?;
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &HeatmapFigure<'_>,
) -> std::result::Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (w, _h) = root.dim_in_pixel();
    let (main, bar) = root.split_horizontally(w.saturating_sub(185));
    let xe = edges(fig.xs);
    let ye = edges(fig.ys);
    let (x0, x1) = (xe[0], xe[xe.len() - 1]);
    let (y0, y1) = (ye[0], ye[ye.len() - 1]);
    let limit = fig
        .limit
        .unwrap_or_else(|| symmetric_limit(fig.values, 0.98));
    let mut chart = ChartBuilder::on(&main)
        .caption(super::typeset(&fig.title), ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(super::typeset(&fig.x_label))
        .y_desc(super::typeset(&fig.y_label))
        .x_label_formatter(&super::lines::tick_label)
        .y_label_formatter(&super::lines::tick_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()?;
    let mut cells = Vec::with_capacity(fig.xs.len() * fig.ys.len());
    for (iy, row) in fig.values.iter().enumerate() {
        for (ix, &v) in row.iter().enumerate() {
            let colour = if v.is_finite() {
                diverging(v, limit)
            } else {
                RGBColor(190, 190, 190)
            };
            cells.push(Rectangle::new(
                [(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])],
                colour.filled(),
            ));
        }
    }
    chart.draw_series(cells)?;
    if draw_overlays(&mut chart, &fig.overlays)? {
        draw_legend(&mut chart, &fig.overlays)?;
    }
    draw_colourbar(
        &bar,
        (-limit, limit),
        &fig.colourbar_label,
        7,
        &|v| colourbar_tick(*v),
        &|v| diverging(v, limit),
    )?;
    Ok(())
}

/// Render a heatmap to `path` (`.png` or `.svg`), 1000 x 720 pixels.
///
/// # Errors
/// An unsupported extension, an unwritable path, or a backend failure.
pub fn draw_heatmap(path: &Path, fig: &HeatmapFigure<'_>) -> Result<()> {
    super::render_figure!(path, (1000, 720), draw(fig))
}

#[cfg(test)]
mod tests {

    #[test]
    fn the_legend_lists_the_overlays_that_draw_something() {
        let overlay = |label: &str, points: Vec<(f64, f64)>, dashed| Overlay {
            points,
            label: label.into(),
            dashed,
            colour: BLACK,
        };
        let nan = (f64::NAN, f64::NAN);
        let overlays = [
            overlay("solid", vec![(0.0, 0.0), (1.0, 1.0)], false),
            // Single points between breaks draw nothing: no entry (SSW12 Fig. 4a listed such a curve).
            overlay("nothing", vec![(0.0, 0.0), nan, (1.0, 1.0)], true),
            overlay("dashed", vec![nan, (0.0, 1.0), (1.0, 0.0)], true),
            overlay("", vec![(0.0, 0.5), (1.0, 0.5)], false),
        ];
        assert_eq!(
            legend_entries(&overlays),
            vec![("solid".to_string(), false), ("dashed".to_string(), true)]
        );
    }

    #[test]
    fn the_legend_goes_to_the_emptiest_corner() {
        let line = |points: Vec<(f64, f64)>| Overlay {
            points,
            label: "interface".into(),
            dashed: false,
            colour: BLACK,
        };
        // A curve through the upper right corner only: the legend moves to the upper left.
        let upper_right = [line(vec![(0.9, 0.95), (0.95, 0.9), (0.99, 0.99)])];
        assert_eq!(
            legend_corner(&upper_right, (0.0, 1.0), (0.0, 1.0)),
            SeriesLabelPosition::UpperLeft
        );
        // Nothing anywhere: upper right.
        assert_eq!(
            legend_corner(&[], (0.0, 1.0), (0.0, 1.0)),
            SeriesLabelPosition::UpperRight
        );
    }

    use super::*;

    #[test]
    fn renders_png_and_svg() {
        let xs: Vec<f64> = (0..20).map(|i| i as f64).collect();
        let ys: Vec<f64> = (0..10).map(|i| 0.1 * i as f64).collect();
        let values: Vec<Vec<f64>> = ys
            .iter()
            .map(|y| xs.iter().map(|x| x * y - 5.0).collect())
            .collect();
        let dir = std::env::temp_dir().join(format!("grancasimir-heatmap-{}", std::process::id()));
        for ext in ["png", "svg"] {
            let path = dir.join(format!("h.{ext}"));
            let fig = HeatmapFigure {
                title: "test".into(),
                x_label: "x".into(),
                y_label: "y".into(),
                colourbar_label: "F".into(),
                xs: &xs,
                ys: &ys,
                values: &values,
                overlays: vec![Overlay {
                    points: vec![
                        (1.0, 0.1),
                        (10.0, 0.5),
                        (f64::NAN, f64::NAN),
                        (12.0, 0.6),
                        (15.0, 0.8),
                    ],
                    label: "interface".into(),
                    dashed: true,
                    colour: BLACK,
                }],
                limit: None,
            };
            draw_heatmap(&path, &fig).unwrap();
            assert!(std::fs::metadata(&path).unwrap().len() > 1000);
        }
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn rejects_unknown_extension() {
        let fig = HeatmapFigure {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            colourbar_label: String::new(),
            xs: &[0.0, 1.0],
            ys: &[0.0, 1.0],
            values: &[vec![0.0, 1.0], vec![1.0, 0.0]],
            overlays: vec![],
            limit: None,
        };
        let e = draw_heatmap(Path::new("/tmp/x.jpg"), &fig)
            .unwrap_err()
            .to_string();
        assert!(e.contains(".png, .svg or .pdf"), "{e}");
    }
}
