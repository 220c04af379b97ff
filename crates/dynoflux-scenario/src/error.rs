//! The errors of this crate: each names the file, the key and the reason.
//!
//! A key is a path into the document in the scenario format's own spelling,
//! with indices counted from 0: `obstacles[3].motion.waypoints.times`. The
//! empty key means the document as a whole (for example a file that cannot be
//! read). Where the key's place in the text is known, the line and column
//! (both counted from 1) are given too.

use std::fmt;

/// What kind of problem an [`InputError`] reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// The file could not be read or written.
    Io,
    /// The text is not well-formed TOML, JSON or YAML (or not UTF-8).
    Syntax,
    /// The document does not have the format's shape: an unknown key, a
    /// missing key or a value of the wrong type.
    Schema,
    /// The document has the right shape but a value breaks a rule (a NaN, a
    /// wrong vector length, a start in collision, ...).
    Invalid,
}

/// A bad input file: the file (`origin`), the key, the reason and, where
/// known, the line and column.
///
/// `ScenarioError`, `TrajectoryError` and `ImportError` are this type under
/// the name of the loader that returns it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError {
    kind: ErrorKind,
    origin: String,
    key: String,
    reason: String,
    line_column: Option<(usize, usize)>,
}

/// A scenario file that cannot be loaded (see [`InputError`]).
pub type ScenarioError = InputError;
/// A trajectory file that cannot be loaded or saved (see [`InputError`]).
pub type TrajectoryError = InputError;
/// A Dynobench file that cannot be imported (see [`InputError`]).
pub type ImportError = InputError;

impl InputError {
    /// A new error of `kind` about `key` in `origin`.
    pub fn new(kind: ErrorKind, origin: &str, key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self { kind, origin: origin.to_owned(), key: key.into(), reason: reason.into(), line_column: None }
    }

    /// A rule broken by a value (kind [`ErrorKind::Invalid`]).
    pub fn invalid(origin: &str, key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::new(ErrorKind::Invalid, origin, key, reason)
    }

    /// The same error with a line and column (both from 1).
    pub fn at(mut self, line_column: Option<(usize, usize)>) -> Self {
        self.line_column = line_column;
        self
    }

    /// The kind of problem.
    pub fn kind(&self) -> ErrorKind {
        self.kind
    }

    /// The file (or other origin) the error is about.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// The key path, e.g. `obstacles[3].motion.waypoints.times` (empty: the whole document).
    pub fn key(&self) -> &str {
        &self.key
    }

    /// Why the value is rejected.
    pub fn reason(&self) -> &str {
        &self.reason
    }

    /// Line and column (from 1) of the key or value in the text, when known.
    pub fn line_column(&self) -> Option<(usize, usize)> {
        self.line_column
    }
}

impl fmt::Display for InputError {
    /// `file:line:column: key: reason` (line/column and key left out when unknown).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.origin)?;
        if let Some((line, column)) = self.line_column {
            write!(f, ":{line}:{column}")?;
        }
        if !self.key.is_empty() {
            write!(f, ": {}", self.key)?;
        }
        write!(f, ": {}", self.reason)
    }
}

impl std::error::Error for InputError {}

/// 1-based line and column of byte offset `offset` in `text` (columns count characters).
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_names_file_place_key_and_reason() {
        let e = InputError::invalid("a.toml", "start", "must have 3 entries").at(Some((4, 9)));
        assert_eq!(e.to_string(), "a.toml:4:9: start: must have 3 entries");
        let e = InputError::new(ErrorKind::Io, "b.toml", "", "not found");
        assert_eq!(e.to_string(), "b.toml: not found");
    }

    #[test]
    fn line_column_counts_from_one() {
        let text = "a = 1\nbé = 2\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 6), (2, 1));
        assert_eq!(line_column(text, 9), (2, 3));
        assert_eq!(line_column(text, 1000), (3, 1));
    }
}
