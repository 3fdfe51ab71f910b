//! `grancasimir man`: the manual pages (`grancasimir.1` and one `grancasimir-COMMAND.1` per command, roff) in a
//! folder of the command's own (docs/commands.md, "The shell: `completions` and `man`").

use crate::io::folder::FileKind;
use std::path::Path;

/// The marker's command name of a folder of manual pages.
const COMMAND: &str = "man";

/// Whether `head` starts as the pages of [`pages`] do: a `.TH grancasimir...` title line among the first lines.
fn starts_like_a_page(head: &[u8]) -> bool {
    String::from_utf8_lossy(head)
        .lines()
        .take(5)
        .any(|l| l.starts_with(".TH grancasimir"))
}

/// The manual pages grancasimir writes.
const PAGE: FileKind = FileKind {
    starts: starts_like_a_page,
    start: "as grancasimir's manual pages do: a `.TH grancasimir` title line",
};

/// Every page of `command` and its (visible) subcommands, named and rendered as `clap_mangen::generate_to`
/// names and writes them.
fn pages(command: clap::Command) -> std::io::Result<Vec<(String, Vec<u8>)>> {
    fn collect(command: clap::Command, pages: &mut Vec<(String, Vec<u8>)>) -> std::io::Result<()> {
        for sub in command.get_subcommands().filter(|s| !s.is_hide_set()) {
            collect(sub.clone(), pages)?;
        }
        let man = clap_mangen::Man::new(command);
        let mut text = Vec::new();
        man.render(&mut text)?;
        pages.push((man.get_filename(), text));
        Ok(())
    }
    let mut command = command.disable_help_subcommand(true);
    command.build();
    let mut all = Vec::new();
    collect(command, &mut all)?;
    Ok(all)
}

/// Write the manual pages of `command` into `out`: a missing or empty folder is made and marked as the folder
/// of `man`; an existing, non-empty one is used only with `force`, only if `man` marked it, and only where each
/// page already there is one of grancasimir's (files of other names are left alone). Every check runs before a
/// page is written; each page is written atomically. Returns the number of pages.
///
/// # Errors
/// [`crate::Error::OutputExists`], [`crate::Error::ForeignFolder`] or [`crate::Error::ForeignFile`] (exit 2), or
/// a page that cannot be written.
pub fn run(command: clap::Command, out: &Path, force: bool) -> crate::Result<usize> {
    let pages = pages(command).map_err(|e| crate::Error::io(out, e))?;
    crate::io::folder::prepare_marked_dir(out, force, COMMAND)?;
    for (name, _) in &pages {
        let path = out.join(name);
        if crate::io::fs::symlink_metadata(&path)?.is_some() && !PAGE.holds(&path) {
            return Err(crate::Error::ForeignFile {
                path,
                reason: format!("it does not start {}", PAGE.start),
            });
        }
    }
    for (name, text) in &pages {
        crate::io::atomic::write_atomic(&out.join(name), text)?;
    }
    Ok(pages.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_page_starts_like_a_page_of_grancasimir() {
        let all = pages(<crate::cli::Cli as clap::CommandFactory>::command()).unwrap();
        assert!(all.iter().any(|(name, _)| name == "grancasimir.1"));
        assert!(all.iter().any(|(name, _)| name == "grancasimir-force.1"));
        for (name, text) in &all {
            assert!(starts_like_a_page(text), "{name}");
        }
        assert!(!starts_like_a_page(b"my own notes on grancasimir\n"));
        assert!(!starts_like_a_page(b".TH ls 1\n"));
    }
}
