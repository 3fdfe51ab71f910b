//! Force-field figures: a continuous map of `log10 |F|` under arrows of equal length that show the direction,
//! fixed intruders, excluded zones, trajectories, equilibrium points and outlined subdomains. Both axes are
//! lengths, so the plot keeps equal scales (circles are circles).

use super::colour::sequential;
use super::heatmap::{draw_colourbar, draw_legend, draw_overlays, Overlay};
use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One arrow: a base point and the vector there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrow {
    /// Base point (data coordinates).
    pub base: (f64, f64),
    /// The vector (only its direction sets the drawn arrow; its magnitude sets the colour).
    pub vector: (f64, f64),
}

/// Marker shape of a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// Filled circle.
    FilledCircle,
    /// Open circle.
    OpenCircle,
    /// A cross (x).
    Cross,
    /// Filled triangle-like square.
    Square,
}

/// A labelled point.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkedPoint {
    /// Position.
    pub position: (f64, f64),
    /// Text drawn next to it (may be empty).
    pub text: String,
    /// Marker.
    pub marker: Marker,
    /// Colour.
    pub colour: RGBColor,
}

/// A disk drawn on the figure (an intruder or an excluded ring).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disk {
    /// Centre.
    pub center: (f64, f64),
    /// Radius.
    pub radius: f64,
    /// Filled grey (an intruder) or a dashed outline (an excluded zone).
    pub filled: bool,
}

/// A force-field figure.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldFigure<'a> {
    /// Title.
    pub title: String,
    /// x-axis label with units.
    pub x_label: String,
    /// y-axis label with units.
    pub y_label: String,
    /// Colour-bar label with units.
    pub colourbar_label: String,
    /// Plot range along x.
    pub x_range: (f64, f64),
    /// Plot range along y.
    pub y_range: (f64, f64),
    /// Arrows.
    pub arrows: &'a [Arrow],
    /// Drawn arrow length in data units.
    pub arrow_length: f64,
    /// Disks (intruders, exclusion zones).
    pub disks: Vec<Disk>,
    /// Lines (trajectories in one colour, outlines of subdomains in another), with legend labels.
    pub lines: Vec<Overlay>,
    /// Marked points (equilibria, named points).
    pub points: Vec<MarkedPoint>,
    /// Magnitude map drawn under the arrows: node coordinates and `|F|` at `magnitude[iy][ix]` (`None` where
    /// excluded). Empty: the arrows carry the colour instead.
    pub background: Background,
}

/// A magnitude map on grid nodes (cells centred on the nodes).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Background {
    /// Node x coordinates (increasing).
    pub xs: Vec<f64>,
    /// Node y coordinates (increasing).
    pub ys: Vec<f64>,
    /// `magnitude[iy][ix]` (`None` or a non-positive value: not drawn).
    pub magnitude: Vec<Vec<Option<f64>>>,
}

impl Background {
    fn values(&self) -> impl Iterator<Item = f64> + '_ {
        self.magnitude
            .iter()
            .flatten()
            .flatten()
            .copied()
            .filter(|m| m.is_finite() && *m > 0.0)
    }

    /// Cell edges around node `i` of `line` (half-way to the neighbours, the outer edges at the end nodes).
    fn cell(line: &[f64], i: usize) -> (f64, f64) {
        let lo = if i == 0 {
            line[0]
        } else {
            0.5 * (line[i - 1] + line[i])
        };
        let hi = if i + 1 == line.len() {
            line[i]
        } else {
            0.5 * (line[i] + line[i + 1])
        };
        (lo, hi)
    }
}

fn circle_points(c: (f64, f64), r: f64) -> Vec<(f64, f64)> {
    (0..=96)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / 96.0;
            (c.0 + r * a.cos(), c.1 + r * a.sin())
        })
        .collect()
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &FieldFigure<'_>,
) -> std::result::Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(&super::typeset(&fig.title), ("sans-serif", 22))?;
    let (w, _) = root.dim_in_pixel();
    let (main, bar) = root.split_horizontally(w.saturating_sub(185));
    // Equal scales: measure the plotting area, then shrink the longer side to the aspect of the data ranges.
    let build = |area: &DrawingArea<DB, Shift>| {
        ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(fig.x_range.0..fig.x_range.1, fig.y_range.0..fig.y_range.1)
    };
    let (pw, ph) = build(&main)?.plotting_area().dim_in_pixel();
    let aspect = (fig.x_range.1 - fig.x_range.0) / (fig.y_range.1 - fig.y_range.0);
    let (pw, ph) = (pw as f64, ph as f64);
    let main = if pw / ph > aspect {
        let extra = (pw - ph * aspect).max(0.0);
        main.margin(0, 0, (extra / 2.0) as u32, (extra / 2.0) as u32)
    } else {
        let extra = (ph - pw / aspect).max(0.0);
        main.margin((extra / 2.0) as u32, (extra / 2.0) as u32, 0, 0)
    };
    let mut chart = build(&main)?;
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
    // Magnitude range on a log scale: of the background if there is one, else of the arrows.
    let mags: Vec<f64> = if fig.background.magnitude.is_empty() {
        fig.arrows
            .iter()
            .map(|a| a.vector.0.hypot(a.vector.1))
            .filter(|m| m.is_finite() && *m > 0.0)
            .collect()
    } else {
        fig.background.values().collect()
    };
    let lo = mags.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = mags.iter().cloned().fold(0.0, f64::max);
    let (llo, lhi) = if mags.is_empty() {
        (-1.0, 0.0)
    } else {
        (lo.log10(), hi.log10().max(lo.log10() + 1e-9))
    };
    let shade = |m: f64| sequential((m.log10() - llo) / (lhi - llo));
    let b = &fig.background;
    for (iy, row) in b.magnitude.iter().enumerate() {
        let (y0, y1) = Background::cell(&b.ys, iy);
        for (ix, m) in row.iter().enumerate() {
            let Some(m) = m.filter(|m| m.is_finite() && *m > 0.0) else {
                continue;
            };
            let (x0, x1) = Background::cell(&b.xs, ix);
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x0, y0), (x1, y1)],
                shade(m).filled(),
            )))?;
        }
    }
    for d in &fig.disks {
        let pts = circle_points(d.center, d.radius);
        if d.filled {
            chart.draw_series(std::iter::once(Polygon::new(
                pts,
                RGBColor(150, 150, 150).filled(),
            )))?;
        } else {
            chart.draw_series(DashedLineSeries::new(
                pts,
                5,
                4,
                RGBColor(60, 60, 60).stroke_width(1),
            ))?;
        }
    }
    for a in fig.arrows {
        let m = a.vector.0.hypot(a.vector.1);
        if !(m.is_finite() && m > 0.0) {
            continue;
        }
        let c = if b.magnitude.is_empty() {
            shade(m)
        } else {
            RGBColor(20, 20, 20)
        };
        let (ux, uy) = (a.vector.0 / m, a.vector.1 / m);
        let l = fig.arrow_length;
        let tail = (a.base.0 - 0.5 * l * ux, a.base.1 - 0.5 * l * uy);
        let tip = (a.base.0 + 0.5 * l * ux, a.base.1 + 0.5 * l * uy);
        let head = 0.35 * l;
        let (c30, s30) = (0.866_025_403_784_438_6, 0.5);
        let left = (
            tip.0 - head * (ux * c30 - uy * s30),
            tip.1 - head * (uy * c30 + ux * s30),
        );
        let right = (
            tip.0 - head * (ux * c30 + uy * s30),
            tip.1 - head * (uy * c30 - ux * s30),
        );
        chart.draw_series(std::iter::once(PathElement::new(
            vec![tail, tip],
            c.stroke_width(2),
        )))?;
        chart.draw_series(std::iter::once(Polygon::new(
            vec![tip, left, right],
            c.filled(),
        )))?;
    }
    let labelled = draw_overlays(&mut chart, &fig.lines)?;
    for p in &fig.points {
        let c = p.colour;
        let pos = p.position;
        match p.marker {
            Marker::FilledCircle => {
                chart.draw_series(std::iter::once(Circle::new(pos, 6, c.filled())))?
            }
            Marker::OpenCircle => {
                chart.draw_series(std::iter::once(Circle::new(pos, 6, c.stroke_width(2))))?
            }
            Marker::Cross => {
                chart.draw_series(std::iter::once(Cross::new(pos, 6, c.stroke_width(3))))?
            }
            Marker::Square => {
                chart.draw_series(std::iter::once(TriangleMarker::new(pos, 7, c.filled())))?
            }
        };
        if !p.text.is_empty() {
            chart.draw_series(std::iter::once(
                Text::new(
                    p.text.clone(),
                    pos,
                    ("sans-serif", 15).into_font().color(&BLACK),
                )
                .into_dyn(),
            ))?;
        }
    }
    if labelled {
        draw_legend(&mut chart, &fig.lines)?;
    }
    // Colour bar for log10 |F|.
    draw_colourbar(
        &bar,
        (llo, lhi),
        &fig.colourbar_label,
        6,
        &|v| format!("{:.1e}", 10f64.powf(*v)),
        &|v| sequential((v - llo) / (lhi - llo)),
    )?;
    Ok(())
}

/// Render a force-field figure to `path` (`.png` or `.svg`), 1000 x 860 pixels.
///
/// # Errors
/// An unsupported extension, an unwritable path, or a backend failure.
pub fn draw_field(path: &Path, fig: &FieldFigure<'_>) -> Result<()> {
    super::render_figure!(path, (1000, 860), draw(fig))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_a_field() {
        let arrows: Vec<Arrow> = (0..100)
            .map(|i| {
                let (x, y) = ((i % 10) as f64 * 10.0 + 5.0, (i / 10) as f64 * 10.0 + 5.0);
                Arrow {
                    base: (x, y),
                    vector: (-(y - 50.0) * 1e-3, (x - 50.0) * 1e-4),
                }
            })
            .collect();
        let fig = FieldFigure {
            title: "field".into(),
            x_label: "x / r".into(),
            y_label: "y / r".into(),
            colourbar_label: "|F| (T_0/r)".into(),
            x_range: (0.0, 100.0),
            y_range: (0.0, 100.0),
            arrows: &arrows,
            arrow_length: 6.0,
            disks: vec![
                Disk {
                    center: (50.0, 50.0),
                    radius: 10.0,
                    filled: true,
                },
                Disk {
                    center: (50.0, 50.0),
                    radius: 25.0,
                    filled: false,
                },
            ],
            lines: vec![Overlay {
                points: vec![(10.0, 10.0), (40.0, 60.0)],
                label: "trajectory".into(),
                dashed: false,
                colour: RGBColor(200, 0, 0),
            }],
            points: vec![MarkedPoint {
                position: (70.0, 70.0),
                text: " saddle".into(),
                marker: Marker::Cross,
                colour: BLACK,
            }],
            background: Background {
                xs: vec![5.0, 15.0, 25.0],
                ys: vec![5.0, 15.0],
                magnitude: vec![vec![Some(1e-3), None, Some(2e-3)], vec![Some(5e-4); 3]],
            },
        };
        let path =
            std::env::temp_dir().join(format!("grancasimir-field-{}.png", std::process::id()));
        draw_field(&path, &fig).unwrap();
        assert!(std::fs::metadata(&path).unwrap().len() > 1000);
        let _ = std::fs::remove_file(path);
    }
}
