//! The crate's one typed error enum. Every variant that concerns user input names the parameter, the value it
//! had and the valid range, so that a message reaching the terminal is actionable on its own.

use std::path::PathBuf;

/// Errors raised by the library. The binary wraps them with `anyhow` at its edge.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A numeric parameter outside its valid range.
    #[error("parameter `{name}` = {} is out of range: expected {range}", show_value(*.value))]
    OutOfRange {
        /// Parameter name as the user spells it (CLI flag or config key).
        name: String,
        /// The offending value.
        value: f64,
        /// Human-readable valid range, e.g. `0 < phi < 0.9069`.
        range: String,
    },
    /// A parameter that is not numeric or not in range in a simple sense (an unknown model name, ...).
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A configuration file that cannot be read or parsed.
    #[error("configuration file {path}: {message}")]
    Config {
        /// The file.
        path: PathBuf,
        /// Parser message (includes line and column where known).
        message: String,
    },
    /// A geometrically invalid configuration (overlaps, intruders outside the box, ...).
    #[error("invalid geometry: {0}")]
    Geometry(String),
    /// A numerical routine that did not converge or met a non-finite value.
    #[error("numerical failure in {context}: {message}")]
    Numerical {
        /// Which routine.
        context: String,
        /// What happened.
        message: String,
    },
    /// A file-system error, with the path involved.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The path being read or written.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// An output folder that exists and would be overwritten.
    #[error("output folder {path} already exists; pass --force to reuse it (or, for md and validate, --resume to continue a run)")]
    OutputExists {
        /// The folder.
        path: PathBuf,
    },
    /// An output folder that `--force` must not replace: not a folder the project wrote.
    #[error(
        "output folder {path} was not written by grancasimir ({reason}); --force only replaces grancasimir's own \
         run folders and never deletes anything else: move it away yourself or choose another --out"
    )]
    ForeignFolder {
        /// The folder.
        path: PathBuf,
        /// Why it is not the project's.
        reason: String,
    },
    /// A file in an output folder that `--force` must not replace: not a file the project wrote.
    #[error(
        "{path} was not written by grancasimir ({reason}); --force only replaces grancasimir's own files: move it \
         away yourself or choose another --out"
    )]
    ForeignFile {
        /// The file.
        path: PathBuf,
        /// Why it is not the project's.
        reason: String,
    },
    /// A run folder another live process writes into.
    #[error(
        "run folder {path} is in use by process {pid} (lock file {path}/.lock); wait for it to finish, or stop \
         it; if no such process runs, remove the lock file"
    )]
    Locked {
        /// The folder.
        path: PathBuf,
        /// The process holding the lock.
        pid: u32,
    },
    /// A checkpoint that cannot be read or does not match the run.
    #[error("checkpoint {path}: {message}")]
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A figure that could not be rendered.
    #[error("plot {path}: {message}")]
    Plot {
        /// The figure file.
        path: PathBuf,
        /// Backend message.
        message: String,
    },
    /// A data file of the project's own (an interval log, say) that cannot be read back.
    #[error("data file {path}: {message}")]
    DataFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A CSV writing error.
    #[error("CSV error: {0}")]
    Csv(#[from] csv::Error),
}

/// A value as a message shows it: shortest round trip, in exponent form when very large or very small.
/// A number as messages show it: scientific notation outside `[1e-6, 1e9)`.
pub fn show_value(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-6..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Crate-wide result alias.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Shorthand for [`Error::OutOfRange`].
    pub fn out_of_range(name: impl Into<String>, value: f64, range: impl Into<String>) -> Self {
        Error::OutOfRange {
            name: name.into(),
            value,
            range: range.into(),
        }
    }

    /// Shorthand for [`Error::InvalidParameter`].
    pub fn invalid(name: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::InvalidParameter {
            name: name.into(),
            reason: reason.into(),
        }
    }

    /// Shorthand for [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// Shorthand for [`Error::Numerical`].
    pub fn numerical(context: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Numerical {
            context: context.into(),
            message: message.into(),
        }
    }
}
