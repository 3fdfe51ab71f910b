//! Integration tests: the documentation in docs/ cannot drift from what cites it or from the types it describes.
//!
//! * Every citation of a file of docs/ in the sources, tests, benches, README.md, data/ (Markdown, TOML, CSV) and
//!   docs/ itself names a file that exists, and every section it cites ("section 6.5", "sections 2-5",
//!   "section 9, item 4", a quoted heading name) is a heading of that file.
//! * docs/configuration.md has a row for every key of the configuration-file and validation-plan types, and the
//!   documented defaults are the types' defaults.

use grancasimir::config::{ConfigFile, IntruderSpec};
use grancasimir::md::MdSettings;
use grancasimir::theory::ModelOptions;
use grancasimir::validation::ValidationPlan;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Files of `dir` and below whose name ends in one of `extensions` (`target` excluded).
fn walk(dir: &Path, extensions: &[&str], out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            if path.file_name().is_some_and(|n| n != "target") {
                walk(&path, extensions, out);
            }
        } else if path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| extensions.contains(&e))
        {
            out.push(path);
        }
    }
}

/// The files whose citations are checked.
fn cited_from() -> Vec<PathBuf> {
    let root = root();
    let mut files = Vec::new();
    for dir in ["src", "tests", "benches"] {
        walk(&root.join(dir), &["rs"], &mut files);
    }
    walk(&root.join("data"), &["md", "toml", "csv"], &mut files);
    walk(&root.join("docs"), &["md"], &mut files);
    files.push(root.join("README.md"));
    files.push(root.join("build.rs"));
    files.retain(|p| p.is_file());
    files.sort();
    files
}

/// The text of a file with comment markers removed and lines joined by spaces, so that a citation wrapped over
/// two comment lines or two lines of a continued string literal reads as one; an empty line becomes a line
/// break, which ends a citation. Returns the text and the line number at which each joined line starts.
fn joined(path: &Path, text: &str) -> (String, Vec<(usize, usize)>) {
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let mut out = String::with_capacity(text.len());
    let mut starts = Vec::new();
    for (number, line) in text.lines().enumerate() {
        let mut line = line.trim();
        match extension {
            "rs" => {
                for marker in ["//!", "///", "//"] {
                    if let Some(rest) = line.strip_prefix(marker) {
                        line = rest.trim();
                        break;
                    }
                }
                line = line.strip_suffix('\\').unwrap_or(line).trim_end();
            }
            "toml" | "csv" => line = line.trim_start_matches('#').trim(),
            _ => {}
        }
        starts.push((out.len(), number + 1));
        if line.is_empty() {
            out.push('\n');
        } else {
            out.push_str(line);
            out.push(' ');
        }
    }
    (out, starts)
}

/// One citation of a file of docs/.
#[derive(Debug, Clone, PartialEq)]
struct Citation {
    /// The file, e.g. `theory.md`.
    file: String,
    /// Section numbers it cites (ranges expanded), e.g. `["6.5"]`.
    sections: Vec<String>,
    /// A heading cited by name (`docs/md-engine.md, "Design hints"`).
    heading: Option<String>,
    /// Byte offset in the joined text.
    offset: usize,
}

fn is_name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')
}

/// A section number at the start of `s` (`6`, `6.5`, `7.1.2`) and the rest.
fn number(s: &str) -> Option<(String, &str)> {
    let mut end = 0;
    let bytes = s.as_bytes();
    loop {
        let start = end;
        while end < bytes.len() && bytes[end].is_ascii_digit() {
            end += 1;
        }
        if end == start {
            // No digits: undo a dangling dot (a full stop after the number).
            if start == 0 {
                return None;
            }
            end = start - 1;
            break;
        }
        if end < bytes.len() && bytes[end] == b'.' {
            end += 1;
        } else {
            break;
        }
    }
    let rest = &s[end..];
    if rest.starts_with(|c: char| c.is_ascii_alphanumeric()) {
        return None;
    }
    Some((s[..end].to_string(), rest))
}

/// `a` to `b`: every integer between two integers, every last component between two numbers that differ only
/// there, else the two ends.
fn expand(a: &str, b: &str) -> Vec<String> {
    let split = |s: &str| -> (String, u32) {
        match s.rsplit_once('.') {
            Some((head, last)) => (head.to_string(), last.parse().unwrap_or(0)),
            None => (String::new(), s.parse().unwrap_or(0)),
        }
    };
    let ((head_a, last_a), (head_b, last_b)) = (split(a), split(b));
    if head_a == head_b && last_a <= last_b && last_b - last_a <= 50 {
        (last_a..=last_b)
            .map(|k| {
                if head_a.is_empty() {
                    k.to_string()
                } else {
                    format!("{head_a}.{k}")
                }
            })
            .collect()
    } else {
        vec![a.to_string(), b.to_string()]
    }
}

/// A list of section numbers and ranges at the start of `s`: `6.5`, `2-5`, `6.2-6.3`, `4-5, 7.3`,
/// `6.5 and 9.8`.
fn number_list(mut s: &str) -> (Vec<String>, &str) {
    let mut sections = Vec::new();
    while let Some((first, rest)) = number(s) {
        s = rest;
        let range = ["-", "–", ".."]
            .iter()
            .find_map(|dash| s.strip_prefix(dash).and_then(number));
        match range {
            Some((last, rest)) => {
                sections.extend(expand(&first, &last));
                s = rest;
            }
            None => sections.push(first),
        }
        let next = [", and ", ", ", " and ", " & "]
            .iter()
            .find_map(|sep| s.strip_prefix(sep).filter(|r| number(r).is_some()));
        match next {
            Some(rest) => s = rest,
            None => break,
        }
    }
    (sections, s)
}

/// What follows a cited file name: sections, items of a section, or a quoted heading.
fn sections_after(s: &str) -> (Vec<String>, Option<String>) {
    if let Some(quoted) = s.strip_prefix(", \"") {
        if let Some(end) = quoted.find('"') {
            let name = &quoted[..end];
            if !name.is_empty() && name.len() < 80 && name.starts_with(char::is_uppercase) {
                return (Vec::new(), Some(name.to_string()));
            }
        }
    }
    let s = s.trim_start_matches(' ');
    let (keyword, s) = match [
        "(sections ",
        "(section ",
        "sections ",
        "section ",
        "Sections ",
        "Section ",
    ]
    .iter()
    .find_map(|k| s.strip_prefix(k))
    {
        Some(rest) => (true, rest.trim_start_matches(' ')),
        None => (false, s),
    };
    if !keyword && number(s).is_none() {
        return (Vec::new(), None);
    }
    let (mut sections, rest) = number_list(s);
    // "section 9, item 4", "section 9, items 1, 2 and 4", "section 2, item 6 of 9".
    let items = [", items ", ", item "]
        .iter()
        .find_map(|k| rest.strip_prefix(k));
    if let (Some(items), Some(last)) = (items, sections.last().cloned()) {
        let (items, rest) = number_list(items);
        let parent = rest
            .strip_prefix(" of ")
            .and_then(number)
            .map(|(n, _)| n)
            .unwrap_or(last);
        sections.extend(items.iter().map(|i| format!("{parent}.{i}")));
    }
    (sections, None)
}

/// Every citation in `text` of a file of docs/: the folder name, a slash and a Markdown file name anywhere, and
/// a bare file name for the names in `bare` (the files of docs/ other than its README).
fn citations(text: &str, bare: &[String]) -> Vec<Citation> {
    let mut found = Vec::new();
    let before_ok = |offset: usize| {
        text[..offset]
            .chars()
            .next_back()
            .is_none_or(|c| !(is_name_char(c) || c == '/'))
    };
    for (offset, _) in text.match_indices("docs/") {
        if !before_ok(offset) {
            continue;
        }
        let after = &text[offset + 5..];
        let name_len = after
            .find(|c: char| !is_name_char(c))
            .unwrap_or(after.len());
        let name = after[..name_len].trim_end_matches('.');
        if !name.ends_with(".md") {
            continue;
        }
        let (sections, heading) = sections_after(&after[name.len()..]);
        found.push(Citation {
            file: name.to_string(),
            sections,
            heading,
            offset,
        });
    }
    for name in bare {
        for (offset, _) in text.match_indices(name.as_str()) {
            let rest = &text[offset + name.len()..];
            if !before_ok(offset) || rest.starts_with(|c: char| is_name_char(c) && c != '.') {
                continue;
            }
            let (sections, heading) = sections_after(rest);
            found.push(Citation {
                file: name.clone(),
                sections,
                heading,
                offset,
            });
        }
    }
    found.sort_by_key(|c| c.offset);
    found
}

/// The numbered headings (`## 6.`, `### 6.5 ...` give `6` and `6.5`) and all heading texts of a Markdown file,
/// outside fenced code blocks.
fn headings(text: &str) -> (BTreeSet<String>, Vec<String>) {
    let mut numbers = BTreeSet::new();
    let mut texts = Vec::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced || !line.starts_with('#') {
            continue;
        }
        let title = line.trim_start_matches('#');
        if !title.starts_with(' ') {
            continue;
        }
        let title = title.trim();
        texts.push(title.to_string());
        let token = title.split(' ').next().unwrap_or("").trim_end_matches('.');
        if token.starts_with(|c: char| c.is_ascii_digit())
            && token.chars().all(|c| c.is_ascii_digit() || c == '.')
        {
            numbers.insert(token.to_string());
        }
    }
    (numbers, texts)
}

fn docs_files() -> BTreeMap<String, String> {
    let mut files = BTreeMap::new();
    for entry in std::fs::read_dir(root().join("docs")).expect("docs/ exists") {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            files.insert(name, std::fs::read_to_string(&path).unwrap());
        }
    }
    files
}

#[test]
fn every_cited_docs_file_and_section_exists() {
    let docs = docs_files();
    let parsed: BTreeMap<&str, (BTreeSet<String>, Vec<String>)> = docs
        .iter()
        .map(|(name, text)| (name.as_str(), headings(text)))
        .collect();
    let bare: Vec<String> = docs.keys().filter(|n| *n != "README.md").cloned().collect();
    // Spelled in two parts so that this file does not contain it.
    let outside = ["..", "shared"].join("/");
    let mut problems = Vec::new();
    let mut count = 0;
    for path in cited_from() {
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let shown = path
            .strip_prefix(root())
            .unwrap_or(&path)
            .display()
            .to_string();
        if text.contains(&outside) {
            problems.push(format!(
                "{shown}: cites {outside}, a folder outside the repository"
            ));
        }
        let (text, starts) = joined(&path, &text);
        for citation in citations(&text, &bare) {
            count += 1;
            let line = starts
                .iter()
                .take_while(|(offset, _)| *offset <= citation.offset)
                .last()
                .map_or(0, |(_, line)| *line);
            let at = format!("{shown}:{line}");
            let Some((numbers, titles)) = parsed.get(citation.file.as_str()) else {
                problems.push(format!("{at}: docs/{} does not exist", citation.file));
                continue;
            };
            for section in &citation.sections {
                if !numbers.contains(section) {
                    problems.push(format!(
                        "{at}: docs/{} has no section {section}",
                        citation.file
                    ));
                }
            }
            if let Some(name) = &citation.heading {
                let lower = name.to_lowercase();
                if !titles.iter().any(|t| t.to_lowercase().contains(&lower)) {
                    problems.push(format!(
                        "{at}: docs/{} has no heading \"{name}\"",
                        citation.file
                    ));
                }
            }
        }
    }
    assert!(
        count > 100,
        "only {count} citations found: is the scan broken?"
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn citation_forms_are_read() {
    let bare = vec!["theory.md".to_string()];
    let read = |text: &str| -> Vec<(String, Vec<String>, Option<String>)> {
        citations(text, &bare)
            .into_iter()
            .map(|c| (c.file, c.sections, c.heading))
            .collect()
    };
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let cite = |rest: &str| format!("see {}{rest}", ["docs", "theory.md"].join("/"));
    assert_eq!(
        read(&cite(" section 6.5.")),
        [("theory.md".into(), s(&["6.5"]), None)]
    );
    assert_eq!(
        read(&cite(" sections 2-5 and 7.1-7.3)"))[0].1,
        s(&["2", "3", "4", "5", "7.1", "7.2", "7.3"])
    );
    assert_eq!(read(&cite(" 6.5, 8: Fig. 5"))[0].1, s(&["6.5", "8"]));
    assert_eq!(
        read(&cite(" sections 4-5, 7.3)"))[0].1,
        s(&["4", "5", "7.3"])
    );
    assert_eq!(
        read(&cite(" section 9, items 1, 2 and 4)"))[0].1,
        s(&["9", "9.1", "9.2", "9.4"])
    );
    assert_eq!(
        read(&cite(" section 2, item 6 of 9)"))[0].1,
        s(&["2", "9.6"])
    );
    assert_eq!(read(&cite(" section 7, and `reproduce`"))[0].1, s(&["7"]));
    assert_eq!(read(&cite(" 7.5: 0.479, 0.497"))[0].1, s(&["7.5"]));
    assert!(read(&cite(" (3 million per second)"))[0].1.is_empty());
    let named = format!("{}, \"Design hints\")", ["docs", "md-engine.md"].join("/"));
    assert_eq!(
        read(&named),
        [("md-engine.md".into(), vec![], Some("Design hints".into()))]
    );
    // A bare name, and a path that is not this repository's docs/ folder.
    assert_eq!(read("(theory.md 6.4)")[0].1, s(&["6.4"]));
    assert!(read(&format!("other{}", cite(" section 1")).replace("see ", "")).is_empty());
    assert!(read("x/docs/theory.md section 1").is_empty());
    // A citation wrapped over two comment lines reads as one.
    let source = format!(
        "//! ({}\n//! section 5.3).\n",
        ["docs", "theory.md"].join("/")
    );
    let (text, _) = joined(Path::new("a.rs"), &source);
    assert_eq!(read(&text)[0].1, s(&["5.3"]));
    let (numbers, _) = headings("# T\n## 6. F\n### 6.5 Several\n```\n# 7. not a heading\n```\n");
    assert_eq!(numbers.into_iter().collect::<Vec<_>>(), s(&["6", "6.5"]));
}

/// The rows of the table under the `## ` heading of docs/configuration.md that contains `marker`: key (first
/// column, without backticks) and the `default` cell.
fn documented_keys(configuration: &str, marker: &str) -> BTreeMap<String, String> {
    let mut in_section = false;
    let mut default_column = None;
    let mut rows = BTreeMap::new();
    for line in configuration.lines() {
        if line.starts_with("## ") {
            in_section = line.contains(marker);
            default_column = None;
            continue;
        }
        if !in_section || !line.starts_with('|') {
            continue;
        }
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        if cells.first() == Some(&"key") {
            default_column = cells.iter().position(|c| *c == "default");
            continue;
        }
        let Some(column) = default_column else {
            continue;
        };
        if let Some(key) = cells[0].strip_prefix('`').and_then(|k| k.strip_suffix('`')) {
            rows.insert(
                key.to_string(),
                cells.get(column).unwrap_or(&"").to_string(),
            );
        }
    }
    assert!(
        !rows.is_empty(),
        "no table of keys under a heading with {marker}"
    );
    rows
}

/// The same value, numbers compared as floating-point values (TOML `2` and JSON `2.0` agree).
fn same(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => x.as_f64() == y.as_f64(),
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same(p, q))
        }
        _ => a == b,
    }
}

/// Every key of `value` (a serialised type) has a row under `marker`; where the type's default is a plain value
/// (not absent, not a table), the first backticked TOML literal of the row's default cell equals it.
fn check_keys(
    configuration: &str,
    marker: &str,
    value: &Value,
    check_defaults: bool,
    problems: &mut Vec<String>,
) {
    let rows = documented_keys(configuration, marker);
    let Value::Object(fields) = value else {
        panic!("{marker}: not a table");
    };
    for (key, default) in fields {
        let Some(cell) = rows.get(key) else {
            problems.push(format!("{marker}: key `{key}` is not documented"));
            continue;
        };
        if !check_defaults || default.is_null() || default.is_object() {
            continue;
        }
        let literal = cell.split('`').nth(1).unwrap_or("");
        let parsed = toml::from_str::<Value>(&format!("v = {literal}"))
            .ok()
            .and_then(|v| v.get("v").cloned());
        match parsed {
            Some(documented) if same(&documented, default) => {}
            _ => problems.push(format!(
                "{marker}: `{key}` is documented with default {cell:?}, the type's default is {default}"
            )),
        }
    }
}

#[test]
fn configuration_tables_match_the_types() {
    let configuration = std::fs::read_to_string(root().join("docs/configuration.md")).unwrap();
    let json = |v: serde_json::Result<Value>| v.expect("the type serialises");
    let intruder = IntruderSpec {
        name: None,
        x: 0.0,
        y: 0.0,
        radius: 1.0,
    };
    let mut problems = Vec::new();
    let checks = [
        (
            "Top-level keys",
            json(serde_json::to_value(ConfigFile::default())),
            true,
        ),
        (
            "`[[intruder]]`",
            json(serde_json::to_value(intruder)),
            false,
        ),
        (
            "`[model]`",
            json(serde_json::to_value(ModelOptions::default())),
            true,
        ),
        (
            "`[md]`",
            json(serde_json::to_value(MdSettings::default())),
            true,
        ),
        (
            "Validation plan",
            json(serde_json::to_value(ValidationPlan::default())),
            true,
        ),
    ];
    for (marker, value, check_defaults) in &checks {
        check_keys(
            &configuration,
            marker,
            value,
            *check_defaults,
            &mut problems,
        );
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The backticked names in the last column of a Markdown table row (`\|` is a pipe inside a cell).
fn last_cell_names(row: &str) -> Vec<String> {
    let row = row.trim().replace("\\|", " ");
    let cells: Vec<&str> = row.trim_matches('|').split('|').collect();
    let last = cells.last().copied().unwrap_or("");
    last.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// Whether the test `module::name` (a module of tests/it) or `path::tests::name` (a unit test under src/)
/// exists: a function of that name in that file.
fn test_exists(cited: &str) -> bool {
    let parts: Vec<&str> = cited.split("::").collect();
    let Some((name, path)) = parts.split_last() else {
        return false;
    };
    let file = if path.len() == 1 && root().join(format!("tests/it/{}.rs", path[0])).is_file() {
        root().join(format!("tests/it/{}.rs", path[0]))
    } else {
        let modules: Vec<&str> = path.iter().copied().filter(|m| *m != "tests").collect();
        let base = root().join("src").join(modules.join("/"));
        let file = base.with_extension("rs");
        if file.is_file() {
            file
        } else {
            base.join("mod.rs")
        }
    };
    std::fs::read_to_string(file).is_ok_and(|text| text.contains(&format!("fn {name}(")))
}

#[test]
fn safety_cases_cite_existing_tests() {
    let text = std::fs::read_to_string(root().join("docs/safety.md")).unwrap();
    let mut cited = 0;
    let mut missing = Vec::new();
    for row in text
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| case"))
    {
        for name in last_cell_names(row) {
            cited += 1;
            if !test_exists(&name) {
                missing.push(name);
            }
        }
    }
    assert!(
        missing.is_empty(),
        "docs/safety.md cites tests that do not exist: {missing:?}"
    );
    assert!(cited >= 40, "only {cited} tests cited");
    // The check itself: a name that is not a test is caught.
    assert!(!test_exists("safety::no_such_test"));
    assert!(test_exists("io::atomic::tests::temporaries_are_unique"));
}

/// `grancasimir completions SHELL` prints a completion script naming every command, `grancasimir man` writes a
/// page per command, and `--version` names the commit.
#[test]
fn completions_man_pages_and_version() {
    let bash = crate::common::run_cli(&["completions", "bash"]);
    assert!(bash.status.success());
    let script = String::from_utf8_lossy(&bash.stdout);
    for command in ["reproduce", "validate", "field", "md"] {
        assert!(script.contains(command), "{command}");
    }
    let dir = std::env::temp_dir().join(format!("grancasimir-man-{}", std::process::id()));
    let man = crate::common::run_cli(&["man", "--out", dir.to_str().unwrap()]);
    assert!(
        man.status.success(),
        "{}",
        String::from_utf8_lossy(&man.stderr)
    );
    for page in [
        "grancasimir.1",
        "grancasimir-force.1",
        "grancasimir-validate.1",
    ] {
        let text = std::fs::read_to_string(dir.join(page)).unwrap();
        assert!(text.contains(".TH"), "{page}");
    }
    let _ = std::fs::remove_dir_all(dir);
    let version = crate::common::run_cli(&["--version"]);
    assert!(String::from_utf8_lossy(&version.stdout).contains("(commit "));
}
