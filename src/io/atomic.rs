//! Atomic file writes and the checksum of the project's own files.
//!
//! [`write_atomic`] writes to a temporary file with a unique name in the target's folder, fsyncs it, renames it
//! over the target and fsyncs the folder: a crash, a kill or a full disk leaves either the old file or the new
//! one, never a half-written one, and a failed write removes its temporary file.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// FNV-1a, 64 bits. Any change of one byte changes the value (each step is a bijection of the state).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A fresh temporary path next to `path`: `.NAME.tmp-PID-N`.
fn temporary_for(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "file".into());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{name}.tmp-{}-{n}", std::process::id()))
}

/// The folder holding `path` (`.` for a bare file name).
pub fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Fsync a folder (so that a rename in it is durable). Errors are reported: a folder that cannot be synced is a
/// disk that cannot be trusted.
pub fn sync_dir(dir: &Path) -> Result<()> {
    let f = std::fs::File::open(dir).map_err(|e| Error::io(dir, e))?;
    f.sync_all().map_err(|e| Error::io(dir, e))
}

/// Write `bytes` to `path` atomically (module docs).
///
/// # Errors
/// [`Error::Io`] naming `path` if the temporary file cannot be created, written, synced or renamed; the
/// temporary file is removed and an existing `path` is left as it was.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_using(path, bytes, &mut |f, b| f.write_all(b))
}

/// As [`write_atomic`] with the write itself done by `write` (a test injects a failing writer, e.g. a full disk).
///
/// # Errors
/// As [`write_atomic`].
pub fn write_atomic_using(
    path: &Path,
    bytes: &[u8],
    write: &mut dyn FnMut(&mut std::fs::File, &[u8]) -> std::io::Result<()>,
) -> Result<()> {
    let tmp = temporary_for(path);
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        write(&mut f, bytes)?;
        f.flush()?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    match result {
        Ok(()) => sync_dir(parent_of(path)),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(Error::io(path, e))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_disk_leaves_the_old_file_and_no_temporary() {
        let dir = std::env::temp_dir().join(format!("gc-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("checkpoint.json");
        write_atomic(&path, b"old").unwrap();
        let e = write_atomic_using(&path, b"new contents", &mut |f, b| {
            f.write_all(&b[..3])?;
            Err(std::io::Error::from_raw_os_error(28))
        })
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("checkpoint.json") && e.contains("No space left"),
            "{e}"
        );
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        write_atomic(&path, b"new").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn temporaries_are_unique() {
        let p = Path::new("x/checkpoint.json");
        assert_ne!(temporary_for(p), temporary_for(p));
    }
}
