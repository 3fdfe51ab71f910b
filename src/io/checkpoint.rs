//! JSON checkpoints: exact float round trip (serde_json with `float_roundtrip`), written atomically.

use crate::error::{Error, Result};
use std::path::Path;

/// Serialise `value` to `path` as JSON, via a temporary file renamed into place (a crash never leaves a
/// half-written checkpoint).
///
/// # Errors
/// [`Error::Io`] if writing fails, [`Error::Checkpoint`] if serialisation fails.
pub fn save_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    let text = serde_json::to_string(value).map_err(|e| Error::Checkpoint {
        path: path.to_path_buf(),
        message: format!("cannot serialise: {e}"),
    })?;
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text).map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

/// Read a JSON checkpoint.
///
/// # Errors
/// [`Error::Checkpoint`] naming the file if it cannot be read or parsed.
pub fn load_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Checkpoint {
        path: path.to_path_buf(),
        message: format!("cannot read: {e}"),
    })?;
    serde_json::from_str(&text).map_err(|e| Error::Checkpoint {
        path: path.to_path_buf(),
        message: format!("not a valid checkpoint: {e}"),
    })
}
