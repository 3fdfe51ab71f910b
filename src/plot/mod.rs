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

/// The figure style's typesetting of a label: Greek letter names become letters (`phi` -> φ, `alpha` -> α,
/// `sigma`, `theta`, `omega`, `lambda`, `pi`), `T_0` and `T_s` get subscripts (T₀, Tₛ), `+-` becomes ±, and `^2`,
/// `^-1`, `^-2` become superscripts. Names are replaced as whole words only (letters and digits around them
/// keep them, so `alphabet` stays); CSV headers and terminal output keep the plain spelling.
pub fn typeset(text: &str) -> String {
    const GREEK: [(&str, &str); 7] = [
        ("phi", "φ"),
        ("alpha", "α"),
        ("sigma", "σ"),
        ("theta", "θ"),
        ("omega", "ω"),
        ("lambda", "λ"),
        ("pi", "π"),
    ];
    let mut out = String::with_capacity(text.len());
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        match GREEK.iter().find(|(name, _)| *name == word.as_str()) {
            Some((_, letter)) => out.push_str(letter),
            None => out.push_str(word),
        }
        word.clear();
    };
    for c in text.chars() {
        if c.is_ascii_alphanumeric() {
            word.push(c);
        } else {
            flush(&mut word, &mut out);
            out.push(c);
        }
    }
    flush(&mut word, &mut out);
    for (plain, set) in [
        ("T_0", "T₀"),
        ("T_s", "Tₛ"),
        ("+-", "±"),
        ("^-1", "⁻¹"),
        ("^-2", "⁻²"),
        ("^2", "²"),
    ] {
        out = out.replace(plain, set);
    }
    out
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
    /// PDF, converted from the SVG with the embedded font (`svg2pdf`).
    Pdf,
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
        Some("pdf") => Ok(Format::Pdf),
        _ => Err(Error::invalid(
            "plot",
            format!(
                "{}: the figure file must end in .png, .svg or .pdf",
                path.display()
            ),
        )),
    }
}

/// Convert the SVG text `svg` (as plotters writes it) to a PDF file at `path`, with the embedded DejaVu Sans as the
/// font of its text (written atomically).
///
/// # Errors
/// An SVG that does not parse, a failed conversion, or an unwritable file.
pub(crate) fn svg_to_pdf(svg: &str, path: &Path) -> Result<()> {
    let mut options = svg2pdf::usvg::Options::default();
    options
        .fontdb_mut()
        .load_font_data(dejavu::sans::regular().to_vec());
    options
        .fontdb_mut()
        .load_font_data(dejavu::sans::bold().to_vec());
    options.fontdb_mut().set_sans_serif_family("DejaVu Sans");
    let tree = svg2pdf::usvg::Tree::from_str(svg, &options).map_err(|e| plot_error(path, e))?;
    let pdf = svg2pdf::to_pdf(
        &tree,
        svg2pdf::ConversionOptions::default(),
        svg2pdf::PageOptions::default(),
    )
    .map_err(|e| plot_error(path, format!("{e:?}")))?;
    crate::io::atomic::write_atomic(path, &pdf)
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
            $crate::plot::Format::Pdf => {
                let mut svg = String::new();
                let drawn: std::result::Result<(), Box<dyn std::error::Error>> = {
                    let root = plotters::prelude::IntoDrawingArea::into_drawing_area(
                        plotters::prelude::SVGBackend::with_string(&mut svg, $size),
                    );
                    $draw(&root, $($arg),*).and_then(|_| root.present().map_err(|e| e.into()))
                };
                drawn.and_then(|_| $crate::plot::svg_to_pdf(&svg, path).map_err(|e| e.into()))
            }
        };
        result.map_err(|e| $crate::plot::plot_error(path, e))
    }};
}
pub(crate) use render_figure;

#[cfg(test)]
mod tests {
    use super::typeset;

    #[test]
    fn greek_names_become_letters_as_whole_words_only() {
        assert_eq!(typeset("packing fraction phi"), "packing fraction φ");
        assert_eq!(typeset("alpha = 0.8, phi_c"), "α = 0.8, φ_c");
        assert_eq!(
            typeset("alphabet graphic T_0/r +- 1 sigma"),
            "alphabet graphic T₀/r ± 1 σ"
        );
        assert_eq!(typeset("G2/k^2, F T_0/T_s"), "G2/k², F T₀/Tₛ");
    }
}
