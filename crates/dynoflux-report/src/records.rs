//! Reading run records: JSON Lines files of schema `dynoflux-run/1`, one
//! record per line, in the shared definition of `dynoflux-records` (the
//! harness writes the same types, docs/records.md documents them).
//!
//! Every line is checked as the harness checks it (`RunRecord::from_json_line`:
//! the schema version, every field known and well-formed, the rules of the
//! outcome); a violation is an error naming the file, the line and the field.
//!
//! Several files (shards, experiments) are merged in the order given. Records
//! with the same `run_id` are duplicates: the last one wins and a warning
//! says so. A last line that was cut off (no final newline, or JSON that ends
//! early) is what an interrupted harness leaves behind: it is skipped with a
//! warning. Any other bad line is an error naming the file and the line.

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

pub use dynoflux_records::{RunOutcome, RunRecord, RunResult, RunSpec, SCHEMA, TagValue};

use crate::error::ReportError;

/// Where a record came from: its file and line (from 1).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Origin {
    /// The record file as given.
    pub file: PathBuf,
    /// The line number, counted from 1.
    pub line: usize,
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.file.display(), self.line)
    }
}

/// One run as the report sees it: the record, where it was read, and its
/// trajectory file resolved against the record file's folder. Times are
/// seconds of wall clock since the run's start; costs are trajectory
/// durations in seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// The record as read.
    pub record: RunRecord,
    /// Where it was read.
    pub origin: Origin,
    /// The best trajectory's file (`trajectory` joined to the record file's folder).
    pub trajectory: Option<PathBuf>,
}

impl Run {
    /// What ran: scenario, config, planner, seed, limits.
    pub fn spec(&self) -> &RunSpec {
        &self.record.spec
    }

    /// What the run measured: outcome, t_1, costs, trace.
    pub fn result(&self) -> &RunResult {
        &self.record.result
    }

    /// Whether the run found a checked solution.
    pub fn solved(&self) -> bool {
        self.record.solved()
    }
}

/// Something the reader skipped or resolved on its own.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Warning {
    /// The last line of a file was cut off and skipped.
    TruncatedLastLine {
        /// The record file.
        file: PathBuf,
        /// The skipped line's number (from 1).
        line: usize,
    },
    /// A `run_id` was seen before; the later record replaced the earlier one.
    Duplicate {
        /// The duplicated run id.
        run_id: String,
        /// Where the replaced record was.
        replaced: String,
        /// Where the kept record is.
        kept: String,
    },
    /// Anything else worth telling (a trajectory picture that could not be drawn ...).
    Note(String),
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TruncatedLastLine { file, line } => {
                write!(f, "{}:{line}: the last line is cut off (interrupted run?); skipped", file.display())
            }
            Self::Duplicate { run_id, replaced, kept } => {
                write!(f, "duplicate run_id {run_id:?}: {kept} replaces {replaced}")
            }
            Self::Note(text) => f.write_str(text),
        }
    }
}

/// The merged records of several files, duplicates removed, in reading order.
#[derive(Clone, Debug, Default)]
pub struct RecordSet {
    /// The runs.
    pub records: Vec<Run>,
    /// What was skipped or replaced.
    pub warnings: Vec<Warning>,
}

/// Reads and merges record files in the given order.
///
/// Errors: a file that cannot be read, a bad line (not the cut-off last one),
/// or no record in any file.
pub fn load_records(paths: &[PathBuf]) -> Result<RecordSet, ReportError> {
    let mut parsed = Vec::new();
    let mut warnings = Vec::new();
    for path in paths {
        let text = std::fs::read_to_string(path).map_err(|e| ReportError::io(path, e))?;
        let folder = path.parent().unwrap_or(Path::new(""));
        let (records, file_warnings) = parse_records(&text, path, folder)?;
        parsed.extend(records);
        warnings.extend(file_warnings);
    }
    let mut set = dedup(parsed);
    warnings.append(&mut set.warnings);
    set.warnings = warnings;
    if set.records.is_empty() {
        let files = paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ");
        return Err(ReportError::NoRecords { files });
    }
    Ok(set)
}

/// Parses the text of one record file; `file` names it in errors and
/// `folder` resolves the relative `trajectory` paths. Duplicates are kept
/// (see [`load_records`] for merging).
pub fn parse_records(text: &str, file: &Path, folder: &Path) -> Result<(Vec<Run>, Vec<Warning>), ReportError> {
    let lines: Vec<&str> = text.lines().collect();
    let last_content = lines.iter().rposition(|l| !l.trim().is_empty());
    let ends_with_newline = text.ends_with('\n');
    let mut records = Vec::new();
    let mut warnings = Vec::new();
    for (index, line) in lines.iter().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let number = index + 1;
        let value: serde_json::Value = match serde_json::from_str(line) {
            Ok(value) => value,
            Err(e) => {
                let cut_off = !ends_with_newline || e.classify() == serde_json::error::Category::Eof;
                if Some(index) == last_content && cut_off {
                    warnings.push(Warning::TruncatedLastLine { file: file.to_path_buf(), line: number });
                    continue;
                }
                return Err(record_error(file, number, "", format!("not a valid run record: {e}")));
            }
        };
        let record = RunRecord::from_value(&value).map_err(|e| record_error(file, number, &e.key, e.reason.clone()))?;
        let trajectory = record.trajectory.as_ref().filter(|t| !t.is_empty()).map(|t| folder.join(t));
        records.push(Run { record, origin: Origin { file: file.to_path_buf(), line: number }, trajectory });
    }
    Ok((records, warnings))
}

/// Keeps the last record of every `run_id`, at the position of its first
/// occurrence (so that the reading order of distinct runs is kept).
fn dedup(records: Vec<Run>) -> RecordSet {
    let mut slot_of: HashMap<String, usize> = HashMap::new();
    let mut kept: Vec<Run> = Vec::with_capacity(records.len());
    let mut warnings = Vec::new();
    for record in records {
        let run_id = record.spec().run_id.clone();
        match slot_of.get(&run_id) {
            Some(&slot) => {
                warnings.push(Warning::Duplicate {
                    run_id,
                    replaced: kept[slot].origin.to_string(),
                    kept: record.origin.to_string(),
                });
                kept[slot] = record;
            }
            None => {
                slot_of.insert(run_id, kept.len());
                kept.push(record);
            }
        }
    }
    RecordSet { records: kept, warnings }
}

fn record_error(file: &Path, line: usize, key: &str, reason: impl Into<String>) -> ReportError {
    ReportError::Record { file: file.to_path_buf(), line, key: key.to_owned(), reason: reason.into() }
}
