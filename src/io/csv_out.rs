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

/// As [`write_table`] with cells already formatted (names, mixed types), quoted where needed (`csv::Writer`).
/// The parent folder of a file is created.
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
    // Through csv::Writer, so that a cell holding a comma or a quote is quoted and every row keeps its fields.
    let mut writer = csv::WriterBuilder::new().from_writer(Vec::new());
    let csv_error = |e: csv::Error| Error::invalid("csv", e.to_string());
    writer.write_record(columns).map_err(csv_error)?;
    for row in rows {
        writer.write_record(row).map_err(csv_error)?;
    }
    let body = writer
        .into_inner()
        .map_err(|e| Error::invalid("csv", e.to_string()))?;
    text.push_str(&String::from_utf8_lossy(&body));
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
