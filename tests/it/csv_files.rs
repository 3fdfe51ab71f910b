//! Every CSV the project commits under `data/` (and, from the tests of each command, every CSV a fresh `reproduce`,
//! `force`, `nonadditivity`, `structure`, `phase`, `field`, `md` and `validate` writes)
//! loads as `pandas.read_csv(path, comment='#')` would: one header, every row with as many fields, and every
//! column either numeric throughout (NaN or empty for a missing value) or text throughout.

use std::path::{Path, PathBuf};

/// Check one CSV file; the error says which file, row or column breaks the rule.
pub(crate) fn check_csv(path: &Path) -> Result<(), String> {
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .flexible(true)
        .from_path(path)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let header = reader
        .headers()
        .map_err(|e| format!("{}: {e}", path.display()))?
        .clone();
    if header.is_empty() {
        return Err(format!("{}: no header", path.display()));
    }
    let mut numeric: Vec<Option<bool>> = vec![None; header.len()];
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|e| format!("{}: row {}: {e}", path.display(), i + 1))?;
        if record.len() != header.len() {
            return Err(format!(
                "{}: row {} has {} fields under a {}-column header",
                path.display(),
                i + 1,
                record.len(),
                header.len()
            ));
        }
        for (c, cell) in record.iter().enumerate() {
            if cell.is_empty() {
                continue;
            }
            let is_number = cell.parse::<f64>().is_ok();
            match numeric[c] {
                None => numeric[c] = Some(is_number),
                Some(kind) if kind != is_number => {
                    return Err(format!(
                        "{}: column `{}` mixes numbers and text (row {}: `{cell}`)",
                        path.display(),
                        &header[c],
                        i + 1
                    ));
                }
                Some(_) => {}
            }
        }
    }
    Ok(())
}

/// Check every CSV under `dir` (a fresh output folder of a command), panicking with the first broken rule; the
/// number of files checked.
pub(crate) fn check_every_csv_in(dir: &Path) -> usize {
    let mut files = Vec::new();
    csv_files(dir, &mut files);
    for path in &files {
        if let Err(e) = check_csv(path) {
            panic!("{e}");
        }
    }
    files.len()
}

fn csv_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            csv_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "csv") {
            out.push(path);
        }
    }
}

#[test]
fn every_committed_csv_loads_with_one_field_count_and_typed_columns() {
    let mut files = Vec::new();
    csv_files(Path::new("data"), &mut files);
    assert!(
        files.len() >= 50,
        "only {} CSV files under data/",
        files.len()
    );
    let failures: Vec<String> = files.iter().filter_map(|f| check_csv(f).err()).collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_check_catches_ragged_rows_and_mixed_columns() {
    let dir = std::env::temp_dir().join(format!("grancasimir-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ragged = dir.join("ragged.csv");
    std::fs::write(&ragged, "# note\na,b\n1,2\n3,4,5\n").unwrap();
    assert!(check_csv(&ragged).unwrap_err().contains("3 fields"));
    let mixed = dir.join("mixed.csv");
    std::fs::write(&mixed, "a,b\n1,2\n-,4\n").unwrap();
    assert!(check_csv(&mixed).unwrap_err().contains("column `a`"));
    let good = dir.join("good.csv");
    std::fs::write(&good, "label,x\n\"phi = 0.24, sim\",NaN\nother,1e-3\n").unwrap();
    assert!(check_csv(&good).is_ok());
    let _ = std::fs::remove_dir_all(dir);
}
