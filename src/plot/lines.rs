//! A reusable labelled multi-series line plot, one or several panels side by side, on linear or logarithmic
//! axes, rendered to PNG or SVG by the file extension.
//!
//! ```no_run
//! use grancasimir::plot::lines::{Panel, Scale, Series, render};
//! let panel = Panel::new("S(k)", "k r", "S")
//!     .with_scales(Scale::Log, Scale::Log)
//!     .with_series(Series::new("S_nn/n", vec![(0.1, 1.0), (1.0, 0.5)], 0));
//! render(std::path::Path::new("out.png"), &[panel], (900, 600))?;
//! # Ok::<(), grancasimir::Error>(())
//! ```

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Axis scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Linear axis.
    Linear,
    /// Base-10 logarithmic axis (non-positive values are dropped from the plot).
    Log,
}

pub use super::colour::PALETTE;

/// One labelled series: one or several disjoint polylines in one colour and line style.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label (empty: no legend entry).
    pub label: String,
    /// Polylines `(x, y)`; each is drawn separately (use several for gaps).
    pub segments: Vec<Vec<(f64, f64)>>,
    /// Index into [`PALETTE`] (taken modulo its length).
    pub color: usize,
    /// Dashed instead of solid.
    pub dashed: bool,
    /// Draw each point as a filled circle instead of joining the points (for measured values).
    pub markers: bool,
    /// Error half-widths `[in x, in y]`, one per point of each segment (measured values; drawn as bars with
    /// caps; a zero half-width draws no bar).
    pub errors: Option<Vec<Vec<[f64; 2]>>>,
    /// Draw each segment as an arrow from its first to its last point (force vectors).
    pub arrow: bool,
    /// A line with a marker at each point (sparse series, e.g. over integers).
    pub dotted_line: bool,
}

/// How a series is drawn, and so how its legend entry must look.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    /// A solid line.
    Solid,
    /// A solid line with a marker at each point.
    SolidWithMarkers,
    /// A dashed line.
    Dashed,
    /// A dashed line with a marker at each point.
    DashedWithMarkers,
    /// Markers without error bars.
    Markers,
    /// Markers with error bars.
    MarkersWithErrors,
}

/// One legend entry: the label and how the series is drawn.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LegendEntry {
    /// The label.
    pub label: String,
    /// The stroke the legend shows (that of the series).
    pub stroke: Stroke,
}

impl Series {
    /// A solid series with one polyline.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, color: usize) -> Self {
        Series {
            label: label.into(),
            segments: vec![points],
            color,
            dashed: false,
            markers: false,
            errors: None,
            arrow: false,
            dotted_line: false,
        }
    }

    /// Dashed line style.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }

    /// Draw the points as markers (filled circles), not as a line.
    pub fn markers(mut self) -> Self {
        self.markers = true;
        self
    }

    /// Measured points with error half-widths `errors` in y (one per point): markers with capped error bars.
    pub fn measured(
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        errors: Vec<f64>,
        color: usize,
    ) -> Self {
        let mut s = Series::new(label, points, color).markers();
        s.errors = Some(vec![errors.into_iter().map(|e| [0.0, e]).collect()]);
        s
    }

    /// Measured points with error half-widths `[in x, in y]` (one per point): markers with capped error bars in
    /// both directions (a measured vector's tip).
    pub fn measured_xy(
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        errors: Vec<[f64; 2]>,
        color: usize,
    ) -> Self {
        let mut s = Series::new(label, points, color).markers();
        s.errors = Some(vec![errors]);
        s
    }

    /// Draw each segment as an arrow (a force vector from its first to its last point).
    pub fn arrow(mut self) -> Self {
        self.arrow = true;
        self
    }

    /// A line with a marker at each point (for sparse series).
    pub fn with_point_markers(mut self) -> Self {
        self.dotted_line = true;
        self
    }

    /// How the series is drawn.
    pub fn stroke(&self) -> Stroke {
        match (self.markers, self.errors.is_some(), self.dashed) {
            (true, true, _) => Stroke::MarkersWithErrors,
            (true, false, _) => Stroke::Markers,
            (false, _, true) if self.dotted_line => Stroke::DashedWithMarkers,
            (false, _, true) => Stroke::Dashed,
            (false, _, false) if self.dotted_line => Stroke::SolidWithMarkers,
            (false, _, false) => Stroke::Solid,
        }
    }

    /// A series from several polylines.
    pub fn from_segments(
        label: impl Into<String>,
        segments: Vec<Vec<(f64, f64)>>,
        color: usize,
    ) -> Self {
        Series {
            label: label.into(),
            segments,
            color,
            dashed: false,
            markers: false,
            errors: None,
            arrow: false,
            dotted_line: false,
        }
    }
}

/// A point as drawn, `(x, y)`, with its error half-widths `[in x, in y]` if the series has errors.
type PlottablePoint = ((f64, f64), Option<[f64; 2]>);

/// Several disjoint polylines of `(x, y)` points.
pub type Polylines = Vec<Vec<(f64, f64)>>;

/// Split `points` by the sign of `y` into contiguous runs; returns `(positive runs, negative runs)` with `|y|`,
/// for drawing a sign-changing quantity on a log axis (e.g. solid where positive, dashed where negative).
pub fn split_by_sign(points: &[(f64, f64)]) -> (Polylines, Polylines) {
    let mut positive: Polylines = Vec::new();
    let mut negative: Polylines = Vec::new();
    let mut last_sign: Option<bool> = None;
    for &(x, y) in points {
        let sign = y >= 0.0;
        let target = if sign { &mut positive } else { &mut negative };
        if last_sign != Some(sign) {
            target.push(Vec::new());
        }
        if let Some(run) = target.last_mut() {
            run.push((x, y.abs()));
        }
        last_sign = Some(sign);
    }
    (positive, negative)
}

/// Where the legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegendPosition {
    /// Upper right corner.
    UpperRight,
    /// Upper left corner.
    UpperLeft,
    /// Lower left corner.
    LowerLeft,
    /// Lower right corner.
    LowerRight,
}

/// One panel: title, axis labels and scales, series, optional fixed ranges.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// x-axis label (with units).
    pub x_label: String,
    /// y-axis label (with units).
    pub y_label: String,
    /// x-axis scale.
    pub x_scale: Scale,
    /// y-axis scale.
    pub y_scale: Scale,
    /// The series.
    pub series: Vec<Series>,
    /// Fixed x range; from the data if `None`.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; from the data if `None`.
    pub y_range: Option<(f64, f64)>,
    /// Legend position.
    pub legend: LegendPosition,
}

impl Panel {
    /// An empty panel on linear axes.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series: Vec::new(),
            x_range: None,
            y_range: None,
            legend: LegendPosition::UpperRight,
        }
    }
    /// Set both axis scales.
    pub fn with_scales(mut self, x: Scale, y: Scale) -> Self {
        self.x_scale = x;
        self.y_scale = y;
        self
    }
    /// Add a series.
    pub fn with_series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }
    /// Fix the y range.
    pub fn with_y_range(mut self, lower: f64, upper: f64) -> Self {
        self.y_range = Some((lower, upper));
        self
    }
    /// Set the legend position.
    pub fn with_legend(mut self, legend: LegendPosition) -> Self {
        self.legend = legend;
        self
    }

    /// The legend of the panel: one entry per labelled series that has a plottable point, drawn as the series
    /// is. The renderer draws exactly these entries.
    pub fn legend_entries(&self) -> Vec<LegendEntry> {
        self.series
            .iter()
            .filter(|s| !s.label.is_empty() && self.visible(s))
            .map(|s| LegendEntry {
                label: s.label.clone(),
                stroke: s.stroke(),
            })
            .collect()
    }

    /// Whether `series` draws anything: a plottable marker, or a line piece of at least two plottable points.
    pub fn visible(&self, series: &Series) -> bool {
        let segments = self.plottable(series);
        if series.markers {
            !segments.is_empty()
        } else {
            segments.iter().any(|s| s.len() >= 2)
        }
    }

    /// The plottable points of each segment of `series` (finite, positive on a log axis, inside the fixed
    /// ranges), each with its error half-width if the series has errors.
    fn plottable(&self, series: &Series) -> Vec<Vec<PlottablePoint>> {
        let inside = |v: f64, range: Option<(f64, f64)>| {
            range.is_none_or(|(lo, hi)| v >= lo.min(hi) && v <= hi.max(lo))
        };
        series
            .segments
            .iter()
            .enumerate()
            .map(|(k, segment)| {
                segment
                    .iter()
                    .enumerate()
                    .filter(|(_, &(x, y))| {
                        self.usable(self.x_scale, x)
                            && self.usable(self.y_scale, y)
                            && (!series.markers
                                || (inside(x, self.x_range) && inside(y, self.y_range)))
                    })
                    .map(|(i, &p)| {
                        let e = series
                            .errors
                            .as_ref()
                            .and_then(|e| e.get(k))
                            .and_then(|e| e.get(i))
                            .copied();
                        (p, e)
                    })
                    .collect::<Vec<_>>()
            })
            .filter(|seg| !seg.is_empty())
            .collect()
    }

    fn usable(&self, scale: Scale, v: f64) -> bool {
        let _ = self;
        v.is_finite() && (scale == Scale::Linear || v > 0.0)
    }

    /// The y range of the plottable points (lines and marker centres), without the error bars; `None` if the panel
    /// has no plottable point. For a fixed frame that holds the curves and the measured means but clips long bars.
    pub fn y_extent(&self) -> Option<(f64, f64)> {
        self.data_range(|p| p.1, self.y_scale, false)
    }

    /// The range of the plottable values `pick` takes from the points, with the error bars if `errors` (the y
    /// range).
    fn data_range(
        &self,
        pick: impl Fn(&(f64, f64)) -> f64,
        scale: Scale,
        errors: bool,
    ) -> Option<(f64, f64)> {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for s in &self.series {
            for (k, seg) in s.segments.iter().enumerate() {
                for (i, p) in seg.iter().enumerate() {
                    let v = pick(p);
                    if self.usable(scale, v) {
                        lo = lo.min(v);
                        hi = hi.max(v);
                    }
                    let e = s
                        .errors
                        .as_ref()
                        .and_then(|e| e.get(k)?.get(i).map(|e| e[1]));
                    if let Some(e) = e.filter(|e| errors && e.is_finite()) {
                        for end in [v - e, v + e] {
                            if self.usable(scale, end) {
                                lo = lo.min(end);
                                hi = hi.max(end);
                            }
                        }
                    }
                }
            }
        }
        if lo > hi {
            return None;
        }
        Some(match scale {
            Scale::Log if lo == hi => (lo / 2.0, hi * 2.0),
            Scale::Log => (lo, hi),
            Scale::Linear if lo == hi => (lo - 1.0, hi + 1.0),
            Scale::Linear => (lo, hi),
        })
    }
}

/// Render `panels` side by side into `path` (`.png` or `.svg`), `size` = (width, height) in pixels.
///
/// # Errors
/// [`Error::Plot`] for an unknown extension, a panel without any plottable point, or a backend failure;
/// [`Error::Io`] if the parent folder cannot be created.
pub fn render(path: &Path, panels: &[Panel], size: (u32, u32)) -> Result<()> {
    if panels.is_empty() {
        return Err(Error::Plot {
            path: path.to_path_buf(),
            message: "no panels to draw".into(),
        });
    }
    super::render_figure!(path, size, draw_all_boxed(panels))
}

fn draw_all_boxed<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[Panel],
) -> std::result::Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    draw_all(root, panels).map_err(Into::into)
}

fn draw_all<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[Panel],
) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((1, panels.len()));
    for (area, panel) in areas.iter().zip(panels) {
        draw_panel(area, panel)?;
    }
    Ok(())
}

macro_rules! draw_chart {
    ($area:expr, $panel:expr, $xspec:expr, $yspec:expr) => {{
        let panel = $panel;
        let mut chart = ChartBuilder::on($area)
            .caption(super::typeset(&panel.title), ("sans-serif", 22))
            .margin(12)
            .margin_right(30)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d($xspec, $yspec)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(super::typeset(&panel.x_label))
            .y_desc(super::typeset(&panel.y_label))
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .light_line_style(RGBColor(246, 246, 246))
            .x_label_formatter(&tick_label)
            .y_label_formatter(&tick_label)
            .draw()
            .map_err(|e| e.to_string())?;
        let (y_lo, y_hi) = {
            let r = chart.y_range();
            (r.start.min(r.end), r.start.max(r.end))
        };
        for series in &panel.series {
            let color = PALETTE[series.color % PALETTE.len()];
            let style = ShapeStyle::from(&color).stroke_width(2);
            let mut first = true;
            // Exactly the entries of `Panel::legend_entries`: a series that draws nothing gets none.
            let labelled = !series.label.is_empty() && panel.visible(series);
            for segment in panel.plottable(series) {
                let points: Vec<(f64, f64)> = segment.iter().map(|(p, _)| *p).collect();
                if series.arrow && points.len() >= 2 {
                    // An arrowhead at the last point, along the last piece in pixel space.
                    let spec = chart.as_coord_spec();
                    let (a, b) = (points[points.len() - 2], points[points.len() - 1]);
                    let (pa, pb) = (spec.translate(&a), spec.translate(&b));
                    let (dx, dy) = ((pb.0 - pa.0) as f64, (pb.1 - pa.1) as f64);
                    let length = dx.hypot(dy);
                    if length > 1.0 {
                        let (ux, uy) = (dx / length, dy / length);
                        let size = 12.0_f64.min(0.6 * length);
                        let corner = |side: f64| {
                            (
                                (-size * ux + side * 0.45 * size * uy).round() as i32,
                                (-size * uy - side * 0.45 * size * ux).round() as i32,
                            )
                        };
                        chart
                            .draw_series(std::iter::once(
                                EmptyElement::at(b)
                                    + Polygon::new(vec![(0, 0), corner(1.0), corner(-1.0)], color.filled()),
                            ))
                            .map_err(|e| e.to_string())?;
                    }
                }
                let annotation = if series.markers {
                    // Error bars with caps, clipped to the frame, under the markers.
                    let bar_style = ShapeStyle::from(&color).stroke_width(1);
                    let (x_lo, x_hi) = {
                        let r = chart.x_range();
                        (r.start.min(r.end), r.start.max(r.end))
                    };
                    let finite = |e: f64| e.is_finite() && e > 0.0;
                    let mut bars = Vec::new();
                    let mut caps = Vec::new();
                    for &((x, y), e) in &segment {
                        let Some([ex, ey]) = e else { continue };
                        if finite(ey) {
                            bars.push(vec![(x, (y - ey).max(y_lo)), (x, (y + ey).min(y_hi))]);
                            for c in [y - ey, y + ey].into_iter().filter(|c| *c >= y_lo && *c <= y_hi) {
                                caps.push(((x, c), true));
                            }
                        }
                        if finite(ex) {
                            bars.push(vec![((x - ex).max(x_lo), y), ((x + ex).min(x_hi), y)]);
                            for c in [x - ex, x + ex].into_iter().filter(|c| *c >= x_lo && *c <= x_hi) {
                                caps.push(((c, y), false));
                            }
                        }
                    }
                    chart
                        .draw_series(bars.into_iter().map(|b| PathElement::new(b, bar_style)))
                        .map_err(|e| e.to_string())?;
                    chart
                        .draw_series(caps.into_iter().map(|(at, horizontal)| {
                            let cap = if horizontal {
                                vec![(-5, 0), (5, 0)]
                            } else {
                                vec![(0, -5), (0, 5)]
                            };
                            EmptyElement::at(at) + PathElement::new(cap, bar_style)
                        }))
                        .map_err(|e| e.to_string())?;
                    chart
                        .draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))
                        .map_err(|e| e.to_string())?
                } else if series.dashed {
                    if series.dotted_line {
                        chart
                            .draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))
                            .map_err(|e| e.to_string())?;
                    }
                    chart
                        .draw_series(DashedLineSeries::new(points.clone(), 8, 5, style))
                        .map_err(|e| e.to_string())?
                } else {
                    if series.dotted_line {
                        chart
                            .draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))
                            .map_err(|e| e.to_string())?;
                    }
                    chart
                        .draw_series(LineSeries::new(points.clone(), style))
                        .map_err(|e| e.to_string())?
                };
                if first && labelled && (series.markers || segment.len() >= 2) {
                    let stroke = series.stroke();
                    annotation
                        .label(super::typeset(&series.label))
                        .legend(move |(x, y)| {
                            // One element type for every stroke: a marker and up to three pieces of line.
                            let (paths, width): ([Vec<(i32, i32)>; 3], u32) = match stroke {
                                Stroke::MarkersWithErrors => (
                                    [
                                        vec![(11, -7), (11, 7)],
                                        vec![(7, -7), (15, -7)],
                                        vec![(7, 7), (15, 7)],
                                    ],
                                    1,
                                ),
                                Stroke::Markers => ([vec![], vec![], vec![]], 1),
                                Stroke::Dashed | Stroke::DashedWithMarkers => {
                                    ([vec![(0, 0), (7, 0)], vec![(15, 0), (22, 0)], vec![]], 2)
                                }
                                Stroke::Solid | Stroke::SolidWithMarkers => {
                                    ([vec![(0, 0), (22, 0)], vec![], vec![]], 2)
                                }
                            };
                            let marker = matches!(
                                stroke,
                                Stroke::Markers
                                    | Stroke::MarkersWithErrors
                                    | Stroke::SolidWithMarkers
                                    | Stroke::DashedWithMarkers
                            );
                            let line = ShapeStyle::from(&color).stroke_width(width);
                            let [p0, p1, p2] = paths;
                            EmptyElement::at((x, y))
                                + Circle::new(
                                    (11, 0),
                                    if marker { 4 } else { 0 },
                                    if marker { color.filled() } else { TRANSPARENT.filled() },
                                )
                                + PathElement::new(p0, line)
                                + PathElement::new(p1, line)
                                + PathElement::new(p2, line)
                        });
                    first = false;
                }
            }
        }
        let position = match panel.legend {
            LegendPosition::UpperRight => SeriesLabelPosition::UpperRight,
            LegendPosition::UpperLeft => SeriesLabelPosition::UpperLeft,
            LegendPosition::LowerLeft => SeriesLabelPosition::LowerLeft,
            LegendPosition::LowerRight => SeriesLabelPosition::LowerRight,
        };
        chart
            .configure_series_labels()
            .position(position)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(|e| e.to_string())?;
        Ok(())
    }};
}

/// Tick labels: plain decimals between 0.01 and 1e4, otherwise `1e-5` style.
pub(crate) fn tick_label(v: &f64) -> String {
    let a = v.abs();
    // Rounding residue of a tick at zero (e.g. 5.6e-16) is printed as 0.
    if a < 1e-12 {
        return "0".to_string();
    }
    if (0.0095..1e4).contains(&a) {
        let s = format!("{v:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:e}")
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    let x = panel
        .x_range
        .or_else(|| panel.data_range(|p| p.0, panel.x_scale, false))
        .ok_or_else(|| format!("panel `{}` has no plottable x values", panel.title))?;
    let y = panel
        .y_range
        .or_else(|| panel.data_range(|p| p.1, panel.y_scale, true))
        .ok_or_else(|| format!("panel `{}` has no plottable y values", panel.title))?;
    let pad = |(lo, hi): (f64, f64), scale: Scale| match scale {
        Scale::Log => (lo, hi),
        Scale::Linear => {
            let d = 0.04 * (hi - lo);
            (lo - d, hi + d)
        }
    };
    let (x0, x1) = pad(x, panel.x_scale);
    let (y0, y1) = if panel.y_range.is_some() {
        y
    } else {
        pad(y, panel.y_scale)
    };
    match (panel.x_scale, panel.y_scale) {
        (Scale::Linear, Scale::Linear) => draw_chart!(area, panel, x0..x1, y0..y1),
        (Scale::Log, Scale::Linear) => draw_chart!(area, panel, (x0..x1).log_scale(), y0..y1),
        (Scale::Linear, Scale::Log) => draw_chart!(area, panel, x0..x1, (y0..y1).log_scale()),
        (Scale::Log, Scale::Log) => {
            draw_chart!(area, panel, (x0..x1).log_scale(), (y0..y1).log_scale())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_by_sign_runs() {
        let (p, n) = split_by_sign(&[(1.0, 1.0), (2.0, -1.0), (3.0, -2.0), (4.0, 3.0)]);
        assert_eq!(p, vec![vec![(1.0, 1.0)], vec![(4.0, 3.0)]]);
        assert_eq!(n, vec![vec![(2.0, 1.0), (3.0, 2.0)]]);
    }

    #[test]
    fn renders_png_and_svg_and_rejects_unknown_extension() {
        let dir = std::env::temp_dir().join(format!("grancasimir-lines-{}", std::process::id()));
        let panel = Panel::new("test", "x", "y")
            .with_scales(Scale::Log, Scale::Log)
            .with_series(Series::new(
                "a",
                vec![(0.1, 1.0), (1.0, 0.1), (10.0, 0.5)],
                0,
            ))
            .with_series(Series::new("b", vec![(0.1, 2.0), (10.0, 0.01)], 1).dashed());
        let lin = Panel::new("lin", "x", "y").with_series(Series::new(
            "c",
            vec![(0.0, -1.0), (1.0, 1.0)],
            2,
        ));
        for name in ["a.png", "a.svg", "a.pdf"] {
            let path = dir.join(name);
            render(&path, &[panel.clone(), lin.clone()], (800, 400)).unwrap();
            assert!(std::fs::metadata(&path).unwrap().len() > 1000);
        }
        // The PDF is a PDF with the embedded font for its text.
        let pdf = std::fs::read(dir.join("a.pdf")).unwrap();
        assert!(pdf.starts_with(b"%PDF-"));
        assert!(pdf.windows(10).any(|w| w == b"DejaVuSans"));
        assert!(render(&dir.join("a.jpg"), &[panel], (800, 400)).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
