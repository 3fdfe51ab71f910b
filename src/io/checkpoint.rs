//! JSON files of the project's own: exact float round trip (serde_json with `float_roundtrip`), written
//! atomically ([`crate::io::atomic::write_atomic`]).
//!
//! A simulation checkpoint ([`save_verified`]) is one header line and the state:
//! `{"format":"grancasimir-checkpoint-1","bytes":N,"checksum":"<FNV-1a 64 of the state>","settings_digest":"<digest
//! of the run's settings>"}` then a newline and the state's JSON. [`load_verified`] refuses a file whose header,
//! length or checksum does not match before it parses the state.

use crate::error::{Error, Result};
use crate::io::atomic::{fnv1a64, write_atomic};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The format tag of the header line.
pub const CHECKPOINT_FORMAT: &str = "grancasimir-checkpoint-1";

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    format: String,
    bytes: usize,
    checksum: String,
    settings_digest: String,
}

fn checkpoint_error(path: &Path, message: impl Into<String>) -> Error {
    Error::Checkpoint {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Serialise `value` to `path` as JSON, atomically.
///
/// # Errors
/// [`Error::Io`] if writing fails, [`Error::Checkpoint`] if serialisation fails.
pub fn save_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    let text = serde_json::to_string(value)
        .map_err(|e| checkpoint_error(path, format!("cannot serialise: {e}")))?;
    write_atomic(path, text.as_bytes())
}

/// Read a JSON file of the project's own.
///
/// # Errors
/// [`Error::Checkpoint`] naming the file if it cannot be read or parsed.
pub fn load_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| checkpoint_error(path, format!("cannot read: {e}")))?;
    serde_json::from_str(&text)
        .map_err(|e| checkpoint_error(path, format!("not a valid checkpoint: {e}")))
}

/// Write `value` as a verified checkpoint (module docs) carrying `settings_digest`, atomically.
///
/// # Errors
/// As [`save_json`].
pub fn save_verified<T: serde::Serialize>(
    path: &Path,
    value: &T,
    settings_digest: u64,
) -> Result<()> {
    let body = serde_json::to_string(value)
        .map_err(|e| checkpoint_error(path, format!("cannot serialise: {e}")))?;
    let header = Header {
        format: CHECKPOINT_FORMAT.into(),
        bytes: body.len(),
        checksum: format!("{:016x}", fnv1a64(body.as_bytes())),
        settings_digest: format!("{settings_digest:016x}"),
    };
    let mut text = serde_json::to_string(&header)
        .map_err(|e| checkpoint_error(path, format!("cannot serialise: {e}")))?;
    text.push('\n');
    text.push_str(&body);
    write_atomic(path, text.as_bytes())
}

/// Read a checkpoint written by [`save_verified`]: the value and the settings digest it carries.
///
/// # Errors
/// [`Error::Checkpoint`] naming the file and what failed: unreadable, no or a bad header, a length or checksum
/// mismatch (a damaged or edited file), or a state that does not parse.
pub fn load_verified<T: serde::de::DeserializeOwned>(path: &Path) -> Result<(T, u64)> {
    let bytes =
        std::fs::read(path).map_err(|e| checkpoint_error(path, format!("cannot read: {e}")))?;
    let split = bytes
        .iter()
        .position(|&b| b == b'\n')
        .ok_or_else(|| checkpoint_error(path, "not a valid checkpoint: no header line"))?;
    let (head, body) = (&bytes[..split], &bytes[split + 1..]);
    let header: Header = serde_json::from_slice(head).map_err(|e| {
        checkpoint_error(
            path,
            format!("not a valid checkpoint: bad header line: {e}"),
        )
    })?;
    if header.format != CHECKPOINT_FORMAT {
        return Err(checkpoint_error(
            path,
            format!(
                "not a valid checkpoint: format {:?}, expected {CHECKPOINT_FORMAT:?}",
                header.format
            ),
        ));
    }
    if header.bytes != body.len() {
        return Err(checkpoint_error(
            path,
            format!(
                "damaged: the header announces {} bytes of state, the file holds {} (truncated or edited)",
                header.bytes,
                body.len()
            ),
        ));
    }
    let checksum = format!("{:016x}", fnv1a64(body));
    if header.checksum != checksum {
        return Err(checkpoint_error(
            path,
            format!(
                "damaged: checksum {checksum} of the state differs from the recorded {} (the file was altered)",
                header.checksum
            ),
        ));
    }
    let digest = u64::from_str_radix(&header.settings_digest, 16)
        .ok()
        .filter(|d| format!("{d:016x}") == header.settings_digest)
        .ok_or_else(|| {
            checkpoint_error(
                path,
                format!(
                    "not a valid checkpoint: settings digest {:?}",
                    header.settings_digest
                ),
            )
        })?;
    let value = serde_json::from_slice(body)
        .map_err(|e| checkpoint_error(path, format!("not a valid checkpoint: {e}")))?;
    Ok((value, digest))
}
