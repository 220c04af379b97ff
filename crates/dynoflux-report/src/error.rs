//! The errors of the report crate: each names the file (and line, for run
//! records) and the reason.

use std::path::PathBuf;

/// Why a report could not be built or written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file or folder could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// A line of a run-record file is not a valid `dynoflux-run/1` record.
    #[error("{}:{line}: {key}{}{reason}", file.display(), if key.is_empty() { "" } else { ": " })]
    Record {
        /// The record file.
        file: PathBuf,
        /// The line number, counted from 1.
        line: usize,
        /// The offending key (`"outcome"`, `"tags.delta"`), empty for the line as a whole.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// The record files hold no record at all.
    #[error("no run records in {files}")]
    NoRecords {
        /// The files given, comma separated.
        files: String,
    },
    /// The compiled-in transcription of the paper's Table II is malformed
    /// (a bug in `data/paper_table2.csv`).
    #[error("data/paper_table2.csv:{line}: {reason}")]
    Paper {
        /// The line, counted from 1.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// Writing the OMPL benchmark database failed.
    #[error("{}: SQLite: {source}", path.display())]
    Sqlite {
        /// The database file being written.
        path: PathBuf,
        /// SQLite's reason.
        #[source]
        source: rusqlite::Error,
    },
    /// A generated block of a documentation file is malformed (the message
    /// names the file and line).
    #[error("{0}")]
    Docs(String),
    /// The polars aggregation failed (a bug in this crate, not bad input).
    #[error("aggregation failed: {0}")]
    Polars(#[from] polars::error::PolarsError),
}

impl ReportError {
    /// An I/O error about `path`.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io { path: path.into(), source }
    }
}
