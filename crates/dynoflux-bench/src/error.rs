//! The harness's one error type: every variant names the file (or other
//! origin) and the reason, so a user can fix the input without reading code.

use std::path::PathBuf;

use dynoflux_primitives::PrimitiveError;
use dynoflux_scenario::InputError;

/// Everything that can stop an experiment before or between runs. A failing
/// *run* is not an error: it becomes a record with outcome `error`.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// Reading, writing, creating or renaming a file failed.
    #[error("{path}: {what}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What was being done (`"cannot read"`, ...).
        what: &'static str,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A profile, sweep or command-line value is wrong: `origin` is the file
    /// (or `command line`), `key` the key path (`planners[2]`, `grid.delta`).
    #[error("{origin}: {key}: {reason}")]
    Config {
        /// The profile or sweep file, or `command line`.
        origin: String,
        /// The key path inside it (empty: the document as a whole).
        key: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A records file has a line that is not a valid record (lines from 1).
    #[error("{path}:{line}: {reason}")]
    Records {
        /// The records file.
        path: PathBuf,
        /// The line (from 1).
        line: usize,
        /// Why it is rejected.
        reason: String,
    },
    /// A records file already holds runs that were made with other settings
    /// than the current invocation (resuming would mix them).
    #[error("{path}: {reason}")]
    Mismatch {
        /// The records file.
        path: PathBuf,
        /// Which setting differs, and how to proceed.
        reason: String,
    },
    /// Another process holds the records file's lock (an experiment is
    /// already running into it).
    #[error("{path}: locked by another running experiment")]
    Locked {
        /// The records file.
        path: PathBuf,
    },
    /// A scenario or trajectory file is invalid (the scenario crate's error
    /// names file, key and reason).
    #[error(transparent)]
    Input(#[from] InputError),
    /// A primitive file is missing or invalid.
    #[error(transparent)]
    Primitives(#[from] PrimitiveError),
}

impl BenchError {
    /// A [`BenchError::Config`] error.
    pub fn config(origin: impl Into<String>, key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::Config { origin: origin.into(), key: key.into(), reason: reason.into() }
    }

    /// A [`BenchError::Io`] error about `path`.
    pub fn io(path: impl Into<PathBuf>, what: &'static str, source: std::io::Error) -> Self {
        Self::Io { path: path.into(), what, source }
    }
}
