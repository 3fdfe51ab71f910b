//! Run folders of the project's own: a marker file that says grancasimir wrote the folder (so `--force` never
//! replaces anything else), a lock file held while a process writes into it, and replacement by a sibling
//! folder renamed over the old one when the new run is complete (a failed run leaves the old results intact).
//!
//! * `DIR/.grancasimir-run`: JSON [`Marker`]: the command that wrote the folder, the digest of its settings,
//!   and, for a folder that is to replace another, the name of the folder it replaces.
//! * `DIR/.lock`: `PID START` of the process writing into the folder (`START` the process start time from
//!   `/proc`, so that a reused PID is not taken for the writer); a lock whose process is gone is stale and taken
//!   over.

use crate::error::{Error, Result};
use crate::io::atomic::{parent_of, sync_dir, write_atomic};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Name of the marker file.
pub const MARKER: &str = ".grancasimir-run";
/// Name of the lock file.
pub const LOCK: &str = ".lock";

/// What the marker file holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    /// The command that made the folder (`md`, `validate`).
    pub command: String,
    /// Version of the program.
    pub version: String,
    /// Digest of the run's settings (hex), compared on resume.
    #[serde(default)]
    pub settings_digest: Option<String>,
    /// The sibling folder (its name) this one replaces when the run completes.
    #[serde(default)]
    pub replaces: Option<String>,
}

/// The marker of `dir`, `None` if it has none.
///
/// # Errors
/// [`Error::Checkpoint`] for a marker that cannot be read or parsed.
pub fn read_marker(dir: &Path) -> Result<Option<Marker>> {
    let path = dir.join(MARKER);
    if !path.exists() {
        return Ok(None);
    }
    crate::io::checkpoint::load_json(&path).map(Some)
}

fn write_marker(dir: &Path, marker: &Marker) -> Result<()> {
    crate::io::checkpoint::save_json(&dir.join(MARKER), marker)
}

/// The start time of process `pid` (field 22 of `/proc/PID/stat`), `None` without procfs or such a process.
fn process_start(pid: u32) -> Option<String> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may hold spaces: count fields after the last ')'.
    let rest = &stat[stat.rfind(')')? + 1..];
    rest.split_whitespace().nth(19).map(str::to_string)
}

/// Whether the process that wrote lock text `text` still runs.
fn lock_holder_alive(text: &str) -> Option<u32> {
    let mut parts = text.split_whitespace();
    let pid: u32 = parts.next()?.parse().ok()?;
    let start = parts.next().unwrap_or("-");
    if Path::new("/proc/self/stat").exists() {
        match process_start(pid) {
            Some(s) if start == "-" || s == start => Some(pid),
            _ => None,
        }
    } else {
        // No procfs: a lock is taken for live (the message says how to remove a stale one).
        Some(pid)
    }
}

/// An exclusive claim on a run folder, released (the lock file removed) when dropped.
#[derive(Debug)]
pub struct RunLock {
    path: PathBuf,
}

impl RunLock {
    /// Take the lock of `dir`.
    ///
    /// # Errors
    /// [`Error::Locked`] naming the process if another live process holds it; [`Error::Io`] if the lock file
    /// cannot be written.
    pub fn acquire(dir: &Path) -> Result<RunLock> {
        let path = dir.join(LOCK);
        let me = std::process::id();
        let text = format!("{me} {}\n", process_start(me).unwrap_or_else(|| "-".into()));
        for _ in 0..3 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    use std::io::Write;
                    if let Err(e) = f.write_all(text.as_bytes()).and_then(|()| f.sync_all()) {
                        drop(f);
                        let _ = std::fs::remove_file(&path);
                        return Err(Error::io(&path, e));
                    }
                    return Ok(RunLock { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let held = std::fs::read_to_string(&path).unwrap_or_default();
                    if let Some(pid) = lock_holder_alive(&held) {
                        return Err(Error::Locked {
                            path: dir.to_path_buf(),
                            pid,
                        });
                    }
                    // Stale (its process is gone, or a half-written lock): take it over.
                    let _ = std::fs::remove_file(&path);
                }
                Err(e) => return Err(Error::io(&path, e)),
            }
        }
        Err(Error::io(
            &path,
            std::io::Error::other("the lock file keeps reappearing"),
        ))
    }

    /// Check that no other live process holds the lock of `dir` (without taking it).
    ///
    /// # Errors
    /// [`Error::Locked`] naming the process.
    pub fn check_free(dir: &Path) -> Result<()> {
        let held = std::fs::read_to_string(dir.join(LOCK)).unwrap_or_default();
        match lock_holder_alive(&held) {
            Some(pid) if pid != std::process::id() => Err(Error::Locked {
                path: dir.to_path_buf(),
                pid,
            }),
            _ => Ok(()),
        }
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// A run folder being written by this process: where to write, and the lock.
#[derive(Debug)]
pub struct RunFolderGuard {
    dir: PathBuf,
    lock: Option<RunLock>,
    /// The folder this one is to replace, until [`RunFolderGuard::finish`] has done so.
    replaces: Option<PathBuf>,
}

impl Drop for RunFolderGuard {
    /// A replacement that did not complete (an error) leaves the old folder as it was and keeps what it wrote
    /// (a run stopped after its first checkpoint can be continued): say where, so that nothing is left unseen.
    fn drop(&mut self) {
        if let Some(target) = &self.replaces {
            eprintln!(
                "note: {} is unchanged; the unfinished run that was to replace it stays in {} (continue it with \
                 --resume {}, or remove it)",
                target.display(),
                self.dir.display(),
                self.dir.display()
            );
        }
    }
}

fn sibling(target: &Path, tag: &str) -> Result<PathBuf> {
    let name = target
        .file_name()
        .ok_or_else(|| Error::invalid("out", format!("{} names no folder", target.display())))?;
    Ok(parent_of(target).join(format!(
        ".{}.{tag}-{}",
        name.to_string_lossy(),
        std::process::id()
    )))
}

/// Refuse to replace `target` unless it is a folder of the project's own, not in use.
fn check_replaceable(target: &Path) -> Result<()> {
    if !target.is_dir() {
        return Err(Error::ForeignFolder {
            path: target.to_path_buf(),
            reason: "it is not a folder".into(),
        });
    }
    if read_marker(target)?.is_none() {
        return Err(Error::ForeignFolder {
            path: target.to_path_buf(),
            reason: format!("it has no {MARKER} marker, so grancasimir did not write it"),
        });
    }
    RunLock::check_free(target)
}

impl RunFolderGuard {
    /// Set up the output folder of a new run of `command` at `target`, after every check on the run's inputs
    /// has passed. A missing `target` is created (atomically: of two runs, one wins, the other is refused). An
    /// existing one is refused without `force`; with it, it must be a folder of the project's own (marker) not
    /// in use (lock), and the run writes into a sibling `.NAME.replacing-PID` that [`RunFolderGuard::finish`]
    /// renames over it.
    ///
    /// # Errors
    /// [`Error::OutputExists`], [`Error::ForeignFolder`], [`Error::Locked`] or [`Error::Io`].
    pub fn create(target: &Path, force: bool, command: &str, digest: Option<u64>) -> Result<Self> {
        let mut marker = Marker {
            command: command.into(),
            version: env!("CARGO_PKG_VERSION").into(),
            settings_digest: digest.map(|d| format!("{d:016x}")),
            replaces: None,
        };
        let exists = std::fs::symlink_metadata(target).is_ok();
        let dir = if exists {
            if !force {
                return Err(Error::OutputExists {
                    path: target.to_path_buf(),
                });
            }
            check_replaceable(target)?;
            marker.replaces = target.file_name().map(|n| n.to_string_lossy().into_owned());
            sibling(target, "replacing")?
        } else {
            target.to_path_buf()
        };
        let parent = parent_of(&dir);
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        match std::fs::create_dir(&dir) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && !exists => {
                return Err(Error::OutputExists {
                    path: target.to_path_buf(),
                })
            }
            Err(e) => return Err(Error::io(&dir, e)),
        }
        // The folder is new and this process's: if it cannot be locked and marked (a full disk), it goes again.
        let lock = RunLock::acquire(&dir).and_then(|lock| {
            write_marker(&dir, &marker)?;
            Ok(lock)
        });
        let lock = match lock {
            Ok(lock) => lock,
            Err(e) => {
                let _ = std::fs::remove_dir_all(&dir);
                return Err(e);
            }
        };
        if exists {
            eprintln!(
                "writing into {}; it replaces {} when the run completes",
                dir.display(),
                target.display()
            );
        }
        Ok(RunFolderGuard {
            dir,
            lock: Some(lock),
            replaces: exists.then(|| target.to_path_buf()),
        })
    }

    /// Open the existing run folder `dir` of `command` to continue it: lock it and check its settings digest
    /// against `digest` (of the settings it holds now). A folder without a marker (an older version's) is
    /// accepted and given one.
    ///
    /// # Errors
    /// [`Error::Locked`]; [`Error::Checkpoint`] if the marker is of another command; [`Error::Config`] naming the
    /// settings file if its digest differs (the settings were edited after the run started).
    pub fn resume(dir: &Path, command: &str, digest: u64, settings_file: &Path) -> Result<Self> {
        let lock = RunLock::acquire(dir)?;
        let hex = format!("{digest:016x}");
        let mut replaces = None;
        match read_marker(dir)? {
            Some(m) => {
                replaces = m.replaces.as_ref().map(|name| parent_of(dir).join(name));
                if m.command != command {
                    return Err(Error::Checkpoint {
                        path: dir.join(MARKER),
                        message: format!("a folder of `{}`, not of `{command}`", m.command),
                    });
                }
                if let Some(d) = &m.settings_digest {
                    if *d != hex {
                        // The run's settings file (run.json, plan.toml), not a checkpoint.
                        return Err(Error::Config {
                            path: settings_file.to_path_buf(),
                            message: format!(
                                "edited after the run started (settings digest {hex}, the run was started with \
                                 {d}): a resume takes its settings from the folder, unchanged; restore the file or \
                                 start a new run"
                            ),
                        });
                    }
                }
            }
            None => write_marker(
                dir,
                &Marker {
                    command: command.into(),
                    version: env!("CARGO_PKG_VERSION").into(),
                    settings_digest: Some(hex),
                    replaces: None,
                },
            )?,
        }
        Ok(RunFolderGuard {
            dir: dir.to_path_buf(),
            lock: Some(lock),
            replaces,
        })
    }

    /// Where the run writes.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The run is complete: if this folder replaces another, rename it over that one (the old folder is moved
    /// aside, the new one renamed into place, the old one removed). Returns the final location.
    ///
    /// # Errors
    /// [`Error::Io`], or the checks of [`RunFolderGuard::create`] on the folder to replace.
    pub fn finish(mut self) -> Result<PathBuf> {
        let Some(mut marker) = read_marker(&self.dir)? else {
            return Ok(self.dir.clone());
        };
        let Some(name) = marker.replaces.take() else {
            return Ok(self.dir.clone());
        };
        let target = parent_of(&self.dir).join(&name);
        let old = if std::fs::symlink_metadata(&target).is_ok() {
            check_replaceable(&target)?;
            let old = sibling(&target, "old")?;
            std::fs::rename(&target, &old).map_err(|e| Error::io(&target, e))?;
            Some(old)
        } else {
            None
        };
        std::fs::rename(&self.dir, &target).map_err(|e| Error::io(&target, e))?;
        self.replaces = None;
        sync_dir(parent_of(&target))?;
        // The lock file moved with the folder.
        self.lock = Some(RunLock {
            path: target.join(LOCK),
        });
        self.dir = target.clone();
        write_marker(&target, &marker)?;
        if let Some(old) = old {
            std::fs::remove_dir_all(&old).map_err(|e| Error::io(&old, e))?;
        }
        Ok(target)
    }
}

/// The first bytes of every text file the project writes (CSV provenance, Markdown reports).
pub const OWN_FILE_START: &str = "# grancasimir";

/// Make `dir` ready to receive `files` (names inside it) of a command that writes results into an output folder
/// (`force`, `nonadditivity`, `structure`, `phase`, `field`), before any work is done:
///
/// * a missing folder is created (with its parents); an empty one is used as it is;
/// * an existing, non-empty folder is used only with `force`, and even then every one of `files` that exists
///   must be the project's own (its first line starts with [`OWN_FILE_START`]): a user's file is never replaced.
///   Other files in the folder are left alone.
///
/// # Errors
/// [`Error::OutputExists`] without `force`; [`Error::ForeignFolder`] for a path that is not a folder;
/// [`Error::ForeignFile`] for a file the project did not write; [`Error::Io`].
pub fn prepare_output_dir(dir: &Path, force: bool, files: &[String]) -> Result<()> {
    match crate::io::fs::symlink_metadata(dir)? {
        None => return crate::io::fs::create_dir_all(dir),
        Some(m) if !m.is_dir() => {
            return Err(Error::ForeignFolder {
                path: dir.to_path_buf(),
                reason: "it is not a folder".into(),
            })
        }
        Some(_) => {}
    }
    if crate::io::fs::read_dir(dir)?.is_empty() {
        return Ok(());
    }
    if !force {
        return Err(Error::OutputExists {
            path: dir.to_path_buf(),
        });
    }
    for name in files {
        let path = dir.join(name);
        if crate::io::fs::symlink_metadata(&path)?.is_none() {
            continue;
        }
        let mut start = [0u8; OWN_FILE_START.len()];
        let own = crate::io::fs::open(&path).is_ok_and(|mut f| {
            std::io::Read::read_exact(&mut f, &mut start).is_ok()
                && start == OWN_FILE_START.as_bytes()
        });
        if !own {
            return Err(Error::ForeignFile {
                path,
                reason: format!("its first line does not start with `{OWN_FILE_START}`"),
            });
        }
    }
    Ok(())
}

/// Make `dir` ready for a command that writes a whole tree of results into it (`reproduce --out DIR`: figures
/// and data of many kinds, not only text files), before any work:
///
/// * a missing or empty folder is created and given the marker ([`MARKER`]) of `command`;
/// * an existing, non-empty folder is used only with `force`, and only if its marker says `command` wrote it;
///   files of the folder that the command does not write are left alone.
///
/// # Errors
/// [`Error::OutputExists`] without `force`; [`Error::ForeignFolder`] for a path that is not a folder, a folder
/// without the marker or one of another command; [`Error::Io`].
pub fn prepare_marked_dir(dir: &Path, force: bool, command: &str) -> Result<()> {
    prepare_output_dir(dir, force, &[])?;
    if let Some(marker) = read_marker(dir)? {
        if marker.command != command {
            return Err(Error::ForeignFolder {
                path: dir.to_path_buf(),
                reason: format!("it is a folder of `{}`, not of `{command}`", marker.command),
            });
        }
        return Ok(());
    }
    if !crate::io::fs::read_dir(dir)?.is_empty() {
        return Err(Error::ForeignFolder {
            path: dir.to_path_buf(),
            reason: format!("it has no {MARKER} marker, so grancasimir did not write it"),
        });
    }
    write_marker(
        dir,
        &Marker {
            command: command.into(),
            version: env!("CARGO_PKG_VERSION").into(),
            settings_digest: None,
            replaces: None,
        },
    )
}

/// Make or reopen `dir`, a folder that several processes share (the root of a sharded run, whose shards may
/// start at the same moment on different nodes), as one of `command`'s with settings digest `digest`:
///
/// * a folder that does not exist is created by exactly one process, which runs `fill` in it (writing the
///   run's description) and then writes the marker, last, so that a folder with a marker is complete;
/// * an existing folder must carry that marker (another process gets a few seconds to finish setting it up).
///
/// Returns `None` for a folder this call created, else the marker found, for the caller to compare its
/// `command` and `settings_digest` with its own (and to name its own flags in the error).
///
/// # Errors
/// [`Error::ForeignFolder`] for a folder without a marker; [`Error::Io`]; what `fill` returns.
pub fn prepare_shared_dir(
    dir: &Path,
    command: &str,
    digest: &str,
    fill: impl FnOnce(&Path) -> Result<()>,
) -> Result<Option<Marker>> {
    crate::io::fs::create_dir_all(parent_of(dir))?;
    match crate::io::fs::create_dir(dir) {
        Ok(()) => {
            fill(dir)?;
            write_marker(
                dir,
                &Marker {
                    command: command.into(),
                    version: env!("CARGO_PKG_VERSION").into(),
                    settings_digest: Some(digest.into()),
                    replaces: None,
                },
            )?;
            return Ok(None);
        }
        Err(Error::Io { source, .. }) if source.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(e) => return Err(e),
    }
    let mut marker = read_marker(dir)?;
    for _ in 0..50 {
        if marker.is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
        marker = read_marker(dir)?;
    }
    match marker {
        Some(m) => Ok(Some(m)),
        None => Err(Error::ForeignFolder {
            path: dir.to_path_buf(),
            reason: format!("it has no {MARKER} marker, so grancasimir did not write it"),
        }),
    }
}

/// A kind of file the project writes, recognised by its first bytes (a file named by a flag, such as the
/// trajectory of `md --trajectory FILE`, carries no marker beside it).
#[derive(Debug, Clone, Copy)]
pub struct FileKind {
    /// Whether the first bytes of a file (up to [`FileKind::HEAD`] of them) are those of such a file.
    pub starts: fn(&[u8]) -> bool,
    /// How such a file starts, for the messages (`it does not start ...`).
    pub start: &'static str,
}

impl FileKind {
    /// How many bytes of a file [`FileKind::starts`] sees.
    pub const HEAD: usize = 4096;

    /// Whether the file at `path` is of this kind (a file that cannot be read is not).
    pub fn holds(&self, path: &Path) -> bool {
        let Ok(file) = std::fs::File::open(path) else {
            return false;
        };
        let mut head = Vec::with_capacity(Self::HEAD);
        std::io::Read::read_to_end(&mut std::io::Read::take(file, Self::HEAD as u64), &mut head)
            .is_ok()
            && (self.starts)(&head)
    }
}

/// What may become of a file already at the path of an output file named by a flag.
#[derive(Debug, Clone, Copy)]
pub enum Existing {
    /// It is replaced only with `--force` (`force`), and then, with `own`, only if it is a file of that kind.
    Replace {
        /// `--force` was given.
        force: bool,
        /// The kind of file that may be replaced (`None`: any file).
        own: Option<FileKind>,
    },
    /// The command appends to it (a resumed run), only if it is empty or a file of this kind.
    Append(FileKind),
}

/// Whether `a` and `b` name the same folder: the same file where both exist, else the same path once `.`
/// components are dropped.
pub fn same_folder(a: &Path, b: &Path) -> bool {
    let lexical = |p: &Path| {
        p.components()
            .filter(|c| !matches!(c, std::path::Component::CurDir))
            .collect::<PathBuf>()
    };
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => lexical(a) == lexical(b),
    }
}

/// Check, before any work, the file `path` that flag `flag` names for the command to write (a figure, a
/// trajectory): its folder exists and is a folder, or is `made` or one of its parents (a folder the command makes,
/// with its parents, before it writes the file: its `--out`); it is not a folder; and a file already there is left
/// alone unless `existing` allows it. Returns whether a file is there.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `flag` and `path`: a folder, a missing folder or one that is a file, a
/// file that may not be replaced or appended to; [`Error::Io`] for a path that cannot be inspected.
pub fn check_output_file(
    flag: &str,
    path: &Path,
    made: Option<&Path>,
    existing: Existing,
) -> Result<bool> {
    let refuse = |reason: String| {
        Err(Error::invalid(
            flag,
            format!("{}: {reason}", path.display()),
        ))
    };
    let parent = parent_of(path);
    match std::fs::metadata(parent) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => return refuse(format!("{} is not a folder", parent.display())),
        Err(e) if e.kind() == std::io::ErrorKind::NotADirectory => {
            return refuse(format!(
                "{} is not a folder (a part of its path is a file)",
                parent.display()
            ))
        }
        // The folder the command makes first (its --out, with its parents): nothing is in it yet.
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            if made.is_some_and(|m| m.ancestors().any(|a| same_folder(parent, a))) {
                return Ok(false);
            }
            return refuse(format!(
                "its folder {} does not exist; create it first",
                parent.display()
            ));
        }
        Err(e) => return Err(Error::io(parent, e)),
    }
    if crate::io::fs::metadata(path)?.is_some_and(|m| m.is_dir()) {
        return refuse("it is a folder; expected the name of a file".into());
    }
    if crate::io::fs::symlink_metadata(path)?.is_none() {
        return Ok(false);
    }
    let foreign = |kind: &FileKind, then: &str| {
        refuse(format!(
            "the file exists and was not written by grancasimir (it does not start {}); {then}: move it away \
             yourself or choose another file",
            kind.start
        ))
    };
    match existing {
        Existing::Replace { force: false, .. } => {
            refuse("the file exists; pass --force to replace it".into())
        }
        Existing::Replace {
            force: true,
            own: Some(kind),
        } if !kind.holds(path) => foreign(&kind, "--force only replaces grancasimir's own files"),
        Existing::Append(kind)
            if crate::io::fs::metadata(path)?.is_none_or(|m| m.len() > 0) && !kind.holds(path) =>
        {
            foreign(&kind, "grancasimir appends only to its own files")
        }
        _ => Ok(true),
    }
}

/// Write `text` to `path` atomically (a result file: CSV, JSON, Markdown).
///
/// # Errors
/// [`Error::Io`] naming the file.
pub fn write_result(path: &Path, text: &str) -> Result<()> {
    write_atomic(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_folders_are_created_reused_with_force_and_never_replace_a_users_file() {
        let base = scratch("prepare");
        let dir = base.join("new/out");
        let files = vec!["grid.csv".to_string(), "notes.csv".to_string()];
        prepare_output_dir(&dir, false, &files).unwrap();
        assert!(dir.is_dir());
        prepare_output_dir(&dir, false, &files).unwrap(); // still empty
        std::fs::write(dir.join("grid.csv"), "# grancasimir 0.1.0\nx\n1\n").unwrap();
        let e = prepare_output_dir(&dir, false, &files).unwrap_err();
        assert!(matches!(e, Error::OutputExists { .. }), "{e}");
        prepare_output_dir(&dir, true, &files).unwrap();
        std::fs::write(dir.join("notes.csv"), "my own notes\n").unwrap();
        let e = prepare_output_dir(&dir, true, &files).unwrap_err();
        assert!(matches!(e, Error::ForeignFile { .. }), "{e}");
        assert!(e.to_string().contains("notes.csv"), "{e}");
        assert_eq!(
            std::fs::read_to_string(dir.join("notes.csv")).unwrap(),
            "my own notes\n"
        );
        std::fs::write(base.join("file"), "x").unwrap();
        let e = prepare_output_dir(&base.join("file"), true, &files).unwrap_err();
        assert!(matches!(e, Error::ForeignFolder { .. }), "{e}");
        std::fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn marked_folders_are_reused_only_by_their_command_and_with_force() {
        let base = scratch("marked");
        let dir = base.join("out");
        prepare_marked_dir(&dir, false, "reproduce").unwrap();
        assert_eq!(read_marker(&dir).unwrap().unwrap().command, "reproduce");
        let e = prepare_marked_dir(&dir, false, "reproduce").unwrap_err();
        assert!(matches!(e, Error::OutputExists { .. }), "{e}");
        prepare_marked_dir(&dir, true, "reproduce").unwrap();
        let e = prepare_marked_dir(&dir, true, "md").unwrap_err();
        assert!(matches!(e, Error::ForeignFolder { .. }), "{e}");
        let users = base.join("users");
        std::fs::create_dir_all(&users).unwrap();
        std::fs::write(users.join("thesis.tex"), "mine").unwrap();
        let e = prepare_marked_dir(&users, true, "reproduce").unwrap_err();
        assert!(matches!(e, Error::ForeignFolder { .. }), "{e}");
        assert_eq!(
            std::fs::read_to_string(users.join("thesis.tex")).unwrap(),
            "mine"
        );
        std::fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn output_files_named_by_a_flag_are_checked_and_a_users_file_is_never_replaced() {
        let base = scratch("output-file");
        let kind = crate::io::xyz::TRAJECTORY;
        let replace = |force| Existing::Replace {
            force,
            own: Some(kind),
        };
        let message = |r: Result<bool>| r.unwrap_err().to_string();
        // Missing: fine where its folder exists or is the folder the command makes; else refused by name.
        let new = base.join("t.xyz");
        assert!(!check_output_file("--trajectory", &new, None, replace(false)).unwrap());
        let out = base.join("out");
        assert!(
            !check_output_file("--plot", &out.join("f.png"), Some(&out), replace(false)).unwrap()
        );
        // ... or one of its parents (made with it).
        let deep = base.join("new/out");
        assert!(!check_output_file(
            "--plot",
            &base.join("new/f.png"),
            Some(&deep),
            replace(true)
        )
        .unwrap());
        assert!(!out.exists() && !deep.exists());
        let e = message(check_output_file(
            "--plot",
            &base.join("no/f.png"),
            None,
            replace(true),
        ));
        assert!(
            e.contains("`--plot`") && e.contains("no/f.png") && e.contains("does not exist"),
            "{e}"
        );
        let e = message(check_output_file(
            "--plot",
            &out.join("sub/f.png"),
            Some(&out),
            replace(true),
        ));
        assert!(e.contains("does not exist"), "{e}");
        // A folder, a folder that is a file.
        let e = message(check_output_file(
            "--trajectory",
            &base,
            None,
            replace(true),
        ));
        assert!(e.contains("is a folder"), "{e}");
        let users = base.join("precious.txt");
        std::fs::write(&users, "mine").unwrap();
        for path in [users.join("t.xyz"), users.join("a/t.xyz")] {
            let e = message(check_output_file(
                "--trajectory",
                &path,
                None,
                replace(true),
            ));
            assert!(e.contains("is not a folder"), "{e}");
        }
        // A user's file: refused without --force, and with it unless it is of the kind; any file with `own: None`.
        let e = message(check_output_file(
            "--trajectory",
            &users,
            None,
            replace(false),
        ));
        assert!(e.contains("pass --force"), "{e}");
        let e = message(check_output_file(
            "--trajectory",
            &users,
            None,
            replace(true),
        ));
        assert!(
            e.contains("not written by grancasimir") && e.contains("Lattice="),
            "{e}"
        );
        let e = message(check_output_file(
            "--trajectory",
            &users,
            None,
            Existing::Append(kind),
        ));
        assert!(e.contains("appends only to its own files"), "{e}");
        let any = Existing::Replace {
            force: true,
            own: None,
        };
        assert!(check_output_file("--plot", &users, None, any).unwrap());
        assert_eq!(std::fs::read_to_string(&users).unwrap(), "mine");
        // One of the project's own: replaced with --force, appended to; an empty file is appended to.
        let own = base.join("own.xyz");
        let mut text = Vec::new();
        crate::io::xyz::write_frame(
            &mut text,
            &crate::io::xyz::Frame {
                box_side: 40.0,
                time: 0.0,
                interval: 0,
                intruders: &[],
                disks: &[([1.0, 2.0], [0.0, 0.0])],
                disk_radius: 1.0,
            },
        )
        .unwrap();
        std::fs::write(&own, &text).unwrap();
        assert!(check_output_file("--trajectory", &own, None, replace(true)).unwrap());
        assert!(check_output_file("--trajectory", &own, None, Existing::Append(kind)).unwrap());
        let empty = base.join("empty.xyz");
        std::fs::write(&empty, "").unwrap();
        assert!(check_output_file("--trajectory", &empty, None, Existing::Append(kind)).unwrap());
        let e = message(check_output_file(
            "--trajectory",
            &empty,
            None,
            replace(true),
        ));
        assert!(e.contains("not written by grancasimir"), "{e}");
        std::fs::remove_dir_all(&base).unwrap();
    }

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("gc-folder-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn force_never_replaces_a_foreign_folder() {
        let base = scratch("foreign");
        let target = base.join("thesis");
        std::fs::create_dir_all(&target).unwrap();
        std::fs::write(target.join("thesis.tex"), "chapter 1").unwrap();
        let e = RunFolderGuard::create(&target, true, "md", None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("not written by grancasimir") && e.contains("thesis"),
            "{e}"
        );
        assert_eq!(
            std::fs::read_to_string(target.join("thesis.tex")).unwrap(),
            "chapter 1"
        );
        let _ = std::fs::remove_dir_all(&base);
    }

    #[test]
    fn replacement_happens_only_when_the_new_run_completes() {
        let base = scratch("replace");
        let target = base.join("run");
        let first = RunFolderGuard::create(&target, false, "md", Some(1)).unwrap();
        std::fs::write(first.dir().join("summary.json"), "old").unwrap();
        assert_eq!(first.finish().unwrap(), target);
        assert!(!target.join(LOCK).exists());
        let second = RunFolderGuard::create(&target, true, "md", Some(2)).unwrap();
        assert_ne!(second.dir(), target);
        std::fs::write(second.dir().join("summary.json"), "new").unwrap();
        // Until it finishes (or if it fails and is dropped), the old results stay.
        assert_eq!(
            std::fs::read_to_string(target.join("summary.json")).unwrap(),
            "old"
        );
        assert_eq!(second.finish().unwrap(), target);
        assert_eq!(
            std::fs::read_to_string(target.join("summary.json")).unwrap(),
            "new"
        );
        let names: Vec<_> = std::fs::read_dir(&base)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        assert_eq!(read_marker(&target).unwrap().unwrap().replaces, None);
        let _ = std::fs::remove_dir_all(&base);
    }

    #[test]
    fn a_second_writer_is_refused_and_a_stale_lock_taken_over() {
        let base = scratch("lock");
        let held = RunLock::acquire(&base).unwrap();
        // The same process counts as live: a second claim is refused and names the process.
        let e = RunLock::acquire(&base).unwrap_err().to_string();
        assert!(e.contains(&std::process::id().to_string()), "{e}");
        drop(held);
        std::fs::write(base.join(LOCK), "4294967 12345\n").unwrap();
        let taken = RunLock::acquire(&base).unwrap();
        drop(taken);
        assert!(!base.join(LOCK).exists());
        let _ = std::fs::remove_dir_all(&base);
    }
}
