//! Self-describing CSV output: `#` comment lines with the parameters, model switches and version, then a header
//! row and data rows.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// The lines every output header starts with: program, version, the commit the binary was built from and the
/// date of writing (`grancasimir 0.1.0 (commit abc1234), written 2026-12-22 13:05 UTC`), then the command line.
pub fn provenance_lines() -> Vec<String> {
    let args: Vec<String> = std::env::args().collect();
    vec![
        format!(
            "grancasimir {} (commit {}), written {}",
            env!("CARGO_PKG_VERSION"),
            crate::BUILD_COMMIT,
            utc_now()
        ),
        format!("command: {}", args.join(" ")),
    ]
}

/// UTC date and time from the system clock, to the minute: `2026-12-22 13:05 UTC`.
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    civil_time(secs)
}

/// `secs` since the Unix epoch as a UTC date and time to the minute (the proleptic Gregorian calendar, by
/// Howard Hinnant's civil_from_days).
fn civil_time(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02} UTC",
        rem / 3600,
        (rem % 3600) / 60
    )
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
        Some(path) => crate::io::fs::write(path, text.as_bytes()),
        None => std::io::stdout()
            .write_all(text.as_bytes())
            .map_err(|e| Error::io("<stdout>", e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_time_of_known_instants() {
        assert_eq!(civil_time(0), "1970-01-01 00:00 UTC");
        // 2000-02-29 12:34:56 UTC, a leap day of a century leap year.
        assert_eq!(civil_time(951_827_696), "2000-02-29 12:34 UTC");
        // 2026-12-22 13:05:00 UTC.
        assert_eq!(civil_time(1_797_944_700), "2026-12-22 13:05 UTC");
    }

    #[test]
    fn provenance_names_version_commit_and_date() {
        let first = &provenance_lines()[0];
        assert!(first.starts_with(&format!(
            "grancasimir {} (commit ",
            env!("CARGO_PKG_VERSION")
        )));
        assert!(
            first.contains(crate::BUILD_COMMIT) && first.ends_with(" UTC"),
            "{first}"
        );
    }
}
