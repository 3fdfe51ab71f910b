//! Figures (plotters, with an embedded DejaVu font so that no system font is needed).

use std::sync::Once;

static FONT: Once = Once::new();

/// Register the embedded DejaVu Sans font as plotters' "sans-serif" family. Call before drawing text.
pub fn register_fonts() {
    FONT.call_once(|| {
        // Registration only fails for malformed font bytes, which the embedded font is not.
        let _ = plotters::style::register_font(
            "sans-serif",
            plotters::style::FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font(
            "sans-serif",
            plotters::style::FontStyle::Bold,
            dejavu::sans::bold(),
        );
    });
}

pub mod colour;
pub mod distribution;
pub mod heatmap;
pub mod lines;
pub mod vector_field;

use crate::error::{Error, Result};
use std::path::Path;

/// Output format of a figure, from the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Raster PNG (bitmap backend).
    Png,
    /// Vector SVG.
    Svg,
}

/// The figure format named by `path`'s extension (`.png` or `.svg`).
///
/// # Errors
/// Any other extension.
pub fn format_of(path: &Path) -> Result<Format> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("png") => Ok(Format::Png),
        Some("svg") => Ok(Format::Svg),
        _ => Err(Error::invalid(
            "plot",
            format!(
                "{}: the figure file must end in .png or .svg",
                path.display()
            ),
        )),
    }
}

/// Wrap a drawing error with the figure path.
pub(crate) fn plot_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Create the parent folder of a figure file.
pub(crate) fn ensure_parent(path: &Path) -> Result<()> {
    if let Some(parent) = path.parent() {
        if !parent.as_os_str().is_empty() {
            std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        }
    }
    Ok(())
}

/// Render a figure to `path` (PNG or SVG by extension) with a drawing function generic over the backend.
/// `$draw` is a function `fn<DB: DrawingBackend>(&DrawingArea<DB, Shift>, args..) -> Result<(), Box<dyn Error>>`.
macro_rules! render_figure {
    ($path:expr, $size:expr, $draw:ident ( $($arg:expr),* $(,)? )) => {{
        let path: &std::path::Path = $path;
        $crate::plot::register_fonts();
        $crate::plot::ensure_parent(path)?;
        let result: std::result::Result<(), Box<dyn std::error::Error>> = match $crate::plot::format_of(path)? {
            $crate::plot::Format::Png => {
                let root = plotters::prelude::IntoDrawingArea::into_drawing_area(
                    plotters::prelude::BitMapBackend::new(path, $size),
                );
                $draw(&root, $($arg),*).and_then(|_| root.present().map_err(|e| e.into()))
            }
            $crate::plot::Format::Svg => {
                let root = plotters::prelude::IntoDrawingArea::into_drawing_area(
                    plotters::prelude::SVGBackend::new(path, $size),
                );
                $draw(&root, $($arg),*).and_then(|_| root.present().map_err(|e| e.into()))
            }
        };
        result.map_err(|e| $crate::plot::plot_error(path, e))
    }};
}
pub(crate) use render_figure;
