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

/// Opens a subscript in a typeset label (a zero-width joiner, which no label contains otherwise); the SVG
/// writer turns it into a lowered, smaller `<tspan>`.
pub const SUB_OPEN: char = '\u{200D}';
/// Closes a subscript opened by [`SUB_OPEN`] (a zero-width non-joiner).
pub const SUB_CLOSE: char = '\u{200C}';

/// The figure style's typesetting of a label: Greek letter names become letters (`phi` -> φ, `alpha` -> α,
/// `sigma`, `theta`, `omega`, `lambda`, `pi`), `_x` makes a subscript (`F_AB`, `T_0`, `S_nT`, `F_A,BC`,
/// `x_{name}`: a run of letters and digits, with commas inside it, or a braced group), `+-` becomes ±, and `^2`,
/// `^-1`, `^-2` become superscripts. Names are replaced as whole words only (letters and digits around them
/// keep them, so `alphabet` stays); CSV headers and terminal output keep the plain spelling. Subscripts are
/// marked with [`SUB_OPEN`] and [`SUB_CLOSE`], which every figure format renders as true subscripts.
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
    let mut greek = String::with_capacity(text.len());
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
            flush(&mut word, &mut greek);
            greek.push(c);
        }
    }
    flush(&mut word, &mut greek);
    for (plain, set) in [("+-", "±"), ("^-1", "⁻¹"), ("^-2", "⁻²"), ("^2", "²")] {
        greek = greek.replace(plain, set);
    }
    subscripts(&greek)
}

/// Mark the subscripts of `text` (see [`typeset`]): `_` after a letter or digit opens one, which holds a braced
/// group or a run of letters and digits (a comma inside the run, followed by a letter or digit, belongs to it).
fn subscripts(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len() + 8);
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let after_word = i > 0 && chars[i - 1].is_alphanumeric();
        if c == '_' && after_word && i + 1 < chars.len() {
            if chars[i + 1] == '{' {
                if let Some(close) = chars[i + 2..].iter().position(|&c| c == '}') {
                    out.push(SUB_OPEN);
                    out.extend(&chars[i + 2..i + 2 + close]);
                    out.push(SUB_CLOSE);
                    i += close + 3;
                    continue;
                }
            } else if chars[i + 1].is_alphanumeric() {
                let mut j = i + 1;
                while j < chars.len()
                    && (chars[j].is_alphanumeric()
                        || (chars[j] == ','
                            && chars.get(j + 1).is_some_and(|c| c.is_alphanumeric())))
                {
                    j += 1;
                }
                out.push(SUB_OPEN);
                out.extend(&chars[i + 1..j]);
                out.push(SUB_CLOSE);
                i = j;
                continue;
            }
        }
        out.push(c);
        i += 1;
    }
    out
}

/// The SVG text `svg` as plotters writes it, with every subscript of a typeset label ([`SUB_OPEN`] ...
/// [`SUB_CLOSE`]) as a `<tspan>` lowered by a third of the font size and drawn at 70 % of it.
pub(crate) fn rich_svg(svg: &str) -> String {
    if !svg.contains(SUB_OPEN) {
        return svg.to_string();
    }
    svg.replace(
        SUB_OPEN,
        r#"<tspan baseline-shift="-0.3em" font-size="70%">"#,
    )
    .replace(SUB_CLOSE, "</tspan>")
}

/// The `usvg` options of every conversion: the embedded DejaVu Sans is the only font and the sans-serif family.
fn usvg_options() -> svg2pdf::usvg::Options<'static> {
    let mut options = svg2pdf::usvg::Options::default();
    options
        .fontdb_mut()
        .load_font_data(dejavu::sans::regular().to_vec());
    options
        .fontdb_mut()
        .load_font_data(dejavu::sans::bold().to_vec());
    options.fontdb_mut().set_sans_serif_family("DejaVu Sans");
    options
}

/// Write the SVG text `svg` (as plotters writes it) to `path` as SVG, PNG (rendered by `resvg`, so that the
/// raster figures are typeset exactly as the vector ones) or PDF (`svg2pdf`), by `format`, atomically.
///
/// # Errors
/// An SVG that does not parse, a failed conversion, or an unwritable file.
pub(crate) fn write_svg_as(svg: &str, format: Format, path: &Path) -> Result<()> {
    let svg = rich_svg(svg);
    match format {
        Format::Svg => crate::io::atomic::write_atomic(path, svg.as_bytes()),
        Format::Png => svg_to_png(&svg, path),
        Format::Pdf => svg_to_pdf(&svg, path),
    }
}

/// Render the SVG text `svg` to a PNG file at `path` with `resvg` on a white background.
fn svg_to_png(svg: &str, path: &Path) -> Result<()> {
    use resvg::tiny_skia;
    let tree =
        resvg::usvg::Tree::from_str(svg, &usvg_options()).map_err(|e| plot_error(path, e))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| plot_error(path, "the figure has no pixels"))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    let png = pixmap.encode_png().map_err(|e| plot_error(path, e))?;
    crate::io::atomic::write_atomic(path, &png)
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
    /// Raster PNG (rendered from the SVG by resvg).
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

/// Convert the SVG text `svg` to a PDF file at `path`, with the embedded DejaVu Sans as the font of its text
/// (written atomically).
fn svg_to_pdf(svg: &str, path: &Path) -> Result<()> {
    let options = usvg_options();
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

/// Render a figure to `path` (PNG, SVG or PDF by extension) with a drawing function generic over the backend.
/// Every format is drawn as SVG first and converted ([`write_svg_as`]), so all three are typeset alike.
/// `$draw` is a function `fn<DB: DrawingBackend>(&DrawingArea<DB, Shift>, args..) -> Result<(), Box<dyn Error>>`.
macro_rules! render_figure {
    ($path:expr, $size:expr, $draw:ident ( $($arg:expr),* $(,)? )) => {{
        let path: &std::path::Path = $path;
        $crate::plot::register_fonts();
        $crate::plot::ensure_parent(path)?;
        let format = $crate::plot::format_of(path)?;
        let mut svg = String::new();
        let drawn: std::result::Result<(), Box<dyn std::error::Error>> = {
            let root = plotters::prelude::IntoDrawingArea::into_drawing_area(
                plotters::prelude::SVGBackend::with_string(&mut svg, $size),
            );
            $draw(&root, $($arg),*).and_then(|_| root.present().map_err(|e| e.into()))
        };
        drawn.map_err(|e| $crate::plot::plot_error(path, e))?;
        $crate::plot::write_svg_as(&svg, format, path)
    }};
}
pub(crate) use render_figure;

#[cfg(test)]
mod tests {
    use super::{rich_svg, typeset, SUB_CLOSE, SUB_OPEN};

    #[test]
    fn greek_names_become_letters_as_whole_words_only() {
        let plain = |s: &str| typeset(s).replace([SUB_OPEN, SUB_CLOSE], "");
        assert_eq!(typeset("packing fraction phi"), "packing fraction φ");
        assert_eq!(plain("alpha = 0.8, phi_c"), "α = 0.8, φc");
        assert_eq!(
            plain("alphabet graphic T_0/r +- 1 sigma"),
            "alphabet graphic T0/r ± 1 σ"
        );
        assert_eq!(plain("G2/k^2, F T_0/T_s"), "G2/k², F T0/Ts");
    }

    #[test]
    fn subscripts_take_a_run_of_letters_and_digits_or_a_braced_group() {
        let shown = |s: &str| typeset(s).replace(SUB_OPEN, "<").replace(SUB_CLOSE, ">");
        assert_eq!(shown("F_AB / (0.01 T_0/r)"), "F<AB> / (0.01 T<0>/r)");
        assert_eq!(
            shown("e = |F_AB + F_AC - F_A,BC|"),
            "e = |F<AB> + F<AC> - F<A,BC>|"
        );
        assert_eq!(shown("F_AB, D_AB = 30"), "F<AB>, D<AB> = 30");
        assert_eq!(
            shown("S_TT n/T^2, x_{test name}"),
            "S<TT> n/T², x<test name>"
        );
        assert_eq!(shown("T_0,ref"), "T<0,ref>");
        // No subscript without a letter before and after the underscore.
        assert_eq!(shown("a _b, c_ d"), "a _b, c_ d");
    }

    #[test]
    fn subscripts_become_lowered_tspans_in_the_svg() {
        let svg = format!("<text>{}</text>", typeset("F_AB"));
        assert_eq!(
            rich_svg(&svg),
            r#"<text>F<tspan baseline-shift="-0.3em" font-size="70%">AB</tspan></text>"#
        );
        assert_eq!(rich_svg("<text>x</text>"), "<text>x</text>");
    }
}
