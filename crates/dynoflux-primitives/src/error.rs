//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong when building, saving, loading or indexing a
/// primitive set. Loading never panics on a bad file: every defect maps to one
/// of these variants, naming the file and the reason.
#[derive(Debug, thiserror::Error)]
pub enum PrimitiveError {
    /// Reading or writing the file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// The file does not start with the primitive-file magic bytes.
    #[error("{path}: not a DynoFluxBench primitive file (bad magic bytes)")]
    NotAPrimitiveFile {
        /// The file.
        path: PathBuf,
    },
    /// The file was written in a format version this build cannot read.
    #[error("{path}: unsupported format version {found} (this build reads version {supported})")]
    UnsupportedVersion {
        /// The file.
        path: PathBuf,
        /// Version stored in the file.
        found: u32,
        /// Version this build reads and writes.
        supported: u32,
    },
    /// The file ends before its declared content.
    #[error("{path}: truncated file: {what} needs {needed} bytes at offset {offset}, only {available} left")]
    Truncated {
        /// The file.
        path: PathBuf,
        /// The part that is cut off.
        what: &'static str,
        /// Byte offset where that part starts.
        offset: usize,
        /// Bytes the part needs.
        needed: usize,
        /// Bytes left in the file.
        available: usize,
    },
    /// A checksum does not match: the file was modified or damaged.
    #[error("{path}: corrupted file: {what} checksum mismatch (stored {stored:016x}, computed {computed:016x})")]
    ChecksumMismatch {
        /// The file.
        path: PathBuf,
        /// Which checksum (`"header"` or `"content"`).
        what: &'static str,
        /// The checksum stored in the file.
        stored: u64,
        /// The checksum of the bytes as read.
        computed: u64,
    },
    /// The JSON header does not parse.
    #[error("{path}: bad header: {source}")]
    Header {
        /// The file.
        path: PathBuf,
        /// The JSON error.
        source: serde_json::Error,
    },
    /// The content contradicts the header or is malformed (wrong count,
    /// non-finite numbers, trailing bytes, dimension mismatch).
    #[error("{path}: invalid content: {reason}")]
    InvalidContent {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The file's model id is not one of the four robots.
    #[error("{path}: unknown model id `{model_id}`")]
    UnknownModel {
        /// The file.
        path: PathBuf,
        /// The stored model id.
        model_id: String,
    },
    /// The file holds primitives for another model than the caller's.
    #[error("{path}: primitives are for model `{found}`, expected `{expected}`")]
    WrongModel {
        /// The file.
        path: PathBuf,
        /// The caller's model id.
        expected: String,
        /// The stored model id.
        found: String,
    },
    /// A primitive's arrays do not have the lengths `(n + 1) * nx` and `n * nu`.
    #[error("primitive shape: {states} state values and {controls} control values do not fit nx = {nx}, nu = {nu}")]
    BadShape {
        /// Number of state values.
        states: usize,
        /// Number of control values.
        controls: usize,
        /// State dimension.
        nx: usize,
        /// Control dimension.
        nu: usize,
    },
    /// A primitive in a set fails a check against its model.
    #[error("primitive {index}: {reason}")]
    InvalidPrimitive {
        /// Index in the set.
        index: usize,
        /// What check failed, with the numbers.
        reason: String,
    },
    /// The generator could not produce a feasible primitive for one draw.
    #[error("generation: draw {draw} found no feasible primitive in {attempts} attempts")]
    GenerationFailed {
        /// The draw index.
        draw: u32,
        /// Attempts made.
        attempts: u32,
    },
    /// Generator parameters are unusable (e.g. `min_steps > max_steps`).
    #[error("bad generator parameters: {0}")]
    BadParameters(String),
    /// The lookup embedding needs more k-d tree dimensions than supported.
    #[error("model `{model_id}`: lookup embedding needs {dims} dimensions, at most {max} are supported")]
    EmbeddingTooLarge {
        /// The model.
        model_id: String,
        /// Needed dimensions.
        dims: usize,
        /// Supported maximum.
        max: usize,
    },
    /// The k-d tree could not be built.
    #[error("k-d tree construction failed: {0}")]
    Tree(String),
}
