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

pub mod lines;
