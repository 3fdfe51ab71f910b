//! The file system, for every module of the library: each call names the path in its error
//! ([`Error::Io`](crate::Error)), so that no caller has to remember to. Writes of whole files go through
//! [`write()`], which is atomic ([`crate::io::atomic::write_atomic`]).

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The open file that [`open`], [`open_append`], [`create`] and [`create_new`] return.
pub use std::fs::File;

/// The whole file as text.
///
/// # Errors
/// The file cannot be read or is not UTF-8 ([`Error::Io`] naming `path`).
pub fn read_to_string(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::io(path, e))
}

/// The file as text, or `None` where it does not exist.
///
/// # Errors
/// The file exists but cannot be read.
pub fn read_if_exists(path: &Path) -> Result<Option<String>> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(Some(text)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(Error::io(path, e)),
    }
}

/// Write the whole file atomically (a crash leaves the old file or the new one), creating its folder.
///
/// # Errors
/// The folder cannot be created or the file cannot be written.
pub fn write(path: &Path, bytes: impl AsRef<[u8]>) -> Result<()> {
    if let Some(parent) = path.parent() {
        if !parent.as_os_str().is_empty() {
            create_dir_all(parent)?;
        }
    }
    crate::io::atomic::write_atomic(path, bytes.as_ref())
}

/// Create the folder and its parents (nothing happens where it exists).
///
/// # Errors
/// A folder cannot be created.
pub fn create_dir_all(path: &Path) -> Result<()> {
    std::fs::create_dir_all(path).map_err(|e| Error::io(path, e))
}

/// Create one folder; its parent must exist and the folder must not.
///
/// # Errors
/// It exists already or cannot be created.
pub fn create_dir(path: &Path) -> Result<()> {
    std::fs::create_dir(path).map_err(|e| Error::io(path, e))
}

/// The entries of a folder, sorted by path (so that every listing is deterministic).
///
/// # Errors
/// The folder cannot be read.
pub fn read_dir(path: &Path) -> Result<Vec<PathBuf>> {
    let mut entries = Vec::new();
    for entry in std::fs::read_dir(path).map_err(|e| Error::io(path, e))? {
        entries.push(entry.map_err(|e| Error::io(path, e))?.path());
    }
    entries.sort();
    Ok(entries)
}

/// Remove one file; a file that is already gone is no error.
///
/// # Errors
/// The file exists and cannot be removed.
pub fn remove_file(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(Error::io(path, e)),
    }
}

/// Remove a folder the project made and everything in it. Callers check first that the project wrote it
/// ([`crate::io::folder`]); this function does not.
///
/// # Errors
/// The folder exists and cannot be removed.
pub fn remove_dir_all(path: &Path) -> Result<()> {
    match std::fs::remove_dir_all(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(Error::io(path, e)),
    }
}

/// The metadata of `path`, following links; `None` where nothing is there.
///
/// # Errors
/// Something is there but cannot be inspected.
pub fn metadata(path: &Path) -> Result<Option<std::fs::Metadata>> {
    match std::fs::metadata(path) {
        Ok(m) => Ok(Some(m)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(Error::io(path, e)),
    }
}

/// The metadata of `path` itself (a link is not followed); `None` where nothing is there.
///
/// # Errors
/// Something is there but cannot be inspected.
pub fn symlink_metadata(path: &Path) -> Result<Option<std::fs::Metadata>> {
    match std::fs::symlink_metadata(path) {
        Ok(m) => Ok(Some(m)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(Error::io(path, e)),
    }
}

/// The absolute path with links resolved.
///
/// # Errors
/// The path does not exist or cannot be resolved.
pub fn canonicalize(path: &Path) -> Result<PathBuf> {
    std::fs::canonicalize(path).map_err(|e| Error::io(path, e))
}

/// Open a file for reading (buffered readers, line by line).
///
/// # Errors
/// The file cannot be opened.
pub fn open(path: &Path) -> Result<std::fs::File> {
    std::fs::File::open(path).map_err(|e| Error::io(path, e))
}

/// Open a file for appending, creating it where missing (interval logs written row by row).
///
/// # Errors
/// The file cannot be opened or created.
pub fn open_append(path: &Path) -> Result<std::fs::File> {
    std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .map_err(|e| Error::io(path, e))
}

/// Create (or truncate) a file for writing in pieces (streams that are not written whole).
///
/// # Errors
/// The file cannot be created.
pub fn create(path: &Path) -> Result<std::fs::File> {
    std::fs::File::create(path).map_err(|e| Error::io(path, e))
}

/// Create a new file for writing in pieces; a file already there is an error (and is left as it is).
///
/// # Errors
/// The file exists or cannot be created.
pub fn create_new(path: &Path) -> Result<std::fs::File> {
    std::fs::File::create_new(path).map_err(|e| Error::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_path_and_missing_things_are_none() {
        let dir = std::env::temp_dir().join(format!("grancasimir-fs-{}", std::process::id()));
        let missing = dir.join("missing.txt");
        let message = read_to_string(&missing).unwrap_err().to_string();
        assert!(message.contains("missing.txt"), "{message}");
        assert_eq!(read_if_exists(&missing).unwrap(), None);
        assert!(metadata(&missing).unwrap().is_none());
        remove_file(&missing).unwrap();
        write(&dir.join("a/b.txt"), "x").unwrap();
        assert_eq!(read_to_string(&dir.join("a/b.txt")).unwrap(), "x");
        assert_eq!(read_dir(&dir).unwrap(), vec![dir.join("a")]);
        remove_dir_all(&dir).unwrap();
        assert!(metadata(&dir).unwrap().is_none());
    }
}
