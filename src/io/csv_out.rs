//! Self-describing CSV output: `#` comment lines with the parameters, model switches and version, then a header
//! row and data rows.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// The lines every output header starts with: program, version, and the command line.
pub fn provenance_lines() -> Vec<String> {
    let args: Vec<String> = std::env::args().collect();
    vec![
        format!("grancasimir {}", env!("CARGO_PKG_VERSION")),
        format!("command: {}", args.join(" ")),
    ]
}

/// Write `# line` for each header line, then the CSV header and rows, to `out` (a file path, or stdout if
/// `None`).
pub fn write_table(
    out: Option<&Path>,
    header_lines: &[String],
    columns: &[&str],
    rows: &[Vec<f64>],
) -> Result<()> {
    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|row| row.iter().map(|v| format!("{v}")).collect())
        .collect();
    write_text_table(out, header_lines, columns, &cells)
}

/// As [`write_table`] with cells already formatted (names, mixed types). The parent folder of a file is created.
///
/// # Errors
/// The file (or stdout) cannot be written.
pub fn write_text_table(
    out: Option<&Path>,
    header_lines: &[String],
    columns: &[&str],
    rows: &[Vec<String>],
) -> Result<()> {
    let mut text = String::new();
    for line in provenance_lines().iter().chain(header_lines) {
        text.push_str("# ");
        text.push_str(line);
        text.push('\n');
    }
    text.push_str(&columns.join(","));
    text.push('\n');
    for row in rows {
        text.push_str(&row.join(","));
        text.push('\n');
    }
    match out {
        Some(path) => {
            if let Some(parent) = path.parent() {
                if !parent.as_os_str().is_empty() {
                    std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
                }
            }
            crate::io::atomic::write_atomic(path, text.as_bytes())
        }
        None => std::io::stdout()
            .write_all(text.as_bytes())
            .map_err(|e| Error::io("<stdout>", e)),
    }
}
