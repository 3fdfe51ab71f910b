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
        }
    }
}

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

    fn usable(&self, scale: Scale, v: f64) -> bool {
        let _ = self;
        v.is_finite() && (scale == Scale::Linear || v > 0.0)
    }

    fn data_range(&self, pick: impl Fn(&(f64, f64)) -> f64, scale: Scale) -> Option<(f64, f64)> {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for s in &self.series {
            for seg in &s.segments {
                for p in seg {
                    let v = pick(p);
                    if self.usable(scale, v) {
                        lo = lo.min(v);
                        hi = hi.max(v);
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
            .caption(&panel.title, ("sans-serif", 22))
            .margin(12)
            .margin_right(30)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d($xspec, $yspec)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(panel.x_label.as_str())
            .y_desc(panel.y_label.as_str())
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .light_line_style(RGBColor(235, 235, 235))
            .x_label_formatter(&tick_label)
            .y_label_formatter(&tick_label)
            .draw()
            .map_err(|e| e.to_string())?;
        for series in &panel.series {
            let color = PALETTE[series.color % PALETTE.len()];
            let style = ShapeStyle::from(&color).stroke_width(2);
            let mut first = true;
            for segment in &series.segments {
                let points: Vec<(f64, f64)> = segment
                    .iter()
                    .copied()
                    .filter(|&(x, y)| {
                        panel.usable(panel.x_scale, x) && panel.usable(panel.y_scale, y)
                    })
                    .collect();
                if points.is_empty() {
                    continue;
                }
                let annotation = if series.markers {
                    chart
                        .draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))
                        .map_err(|e| e.to_string())?
                } else if series.dashed {
                    chart
                        .draw_series(DashedLineSeries::new(points, 8, 5, style))
                        .map_err(|e| e.to_string())?
                } else {
                    chart
                        .draw_series(LineSeries::new(points, style))
                        .map_err(|e| e.to_string())?
                };
                if first && !series.label.is_empty() {
                    let dashed = series.dashed;
                    let markers = series.markers;
                    annotation
                        .label(series.label.as_str())
                        .legend(move |(x, y)| {
                            if markers {
                                PathElement::new(
                                    vec![(x + 9, y), (x + 13, y)],
                                    color.stroke_width(8),
                                )
                            } else if dashed {
                                PathElement::new(vec![(x, y), (x + 8, y)], style)
                            } else {
                                PathElement::new(vec![(x, y), (x + 22, y)], style)
                            }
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
fn tick_label(v: &f64) -> String {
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
        .or_else(|| panel.data_range(|p| p.0, panel.x_scale))
        .ok_or_else(|| format!("panel `{}` has no plottable x values", panel.title))?;
    let y = panel
        .y_range
        .or_else(|| panel.data_range(|p| p.1, panel.y_scale))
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
        for name in ["a.png", "a.svg"] {
            let path = dir.join(name);
            render(&path, &[panel.clone(), lin.clone()], (800, 400)).unwrap();
            assert!(std::fs::metadata(&path).unwrap().len() > 1000);
        }
        assert!(render(&dir.join("a.jpg"), &[panel], (800, 400)).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
