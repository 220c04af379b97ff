//! Reading run records: JSON Lines files of schema `dynoflux-run/1`, one
//! object per line, as the benchmark harness writes them (docs/report.md).
//!
//! Only the fields the report needs are read; other fields are allowed and
//! ignored, so that the harness may add counters within the same schema
//! version. Loading checks each record's consistency: a solved run carries a
//! finite `t_first` and `cost_best`, an unsolved run carries neither.
//!
//! Several files (shards, experiments) are merged in the order given. Records
//! with the same `run_id` are duplicates: the last one wins and a warning
//! says so. A last line that was cut off (no final newline, or JSON that ends
//! early) is what an interrupted harness leaves behind: it is skipped with a
//! warning. Any other bad line is an error naming the file and the line.

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::ReportError;

/// The value of the `schema` key of every run record.
pub const RUN_SCHEMA: &str = "dynoflux-run/1";

/// How a run ended (`outcome` in the record).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Outcome {
    /// A checked solution was found within the limit (`"solved"`).
    Solved,
    /// The limit was reached without a solution (`"no_solution"`).
    NoSolution,
    /// The start state is invalid (`"invalid_start"`).
    InvalidStart,
    /// The goal state is invalid (`"invalid_goal"`).
    InvalidGoal,
    /// The run failed (panic, far over its limit, I/O; `"error"`).
    Error,
}

impl Outcome {
    /// Parses the record's spelling.
    pub fn parse(text: &str) -> Option<Outcome> {
        match text {
            "solved" => Some(Self::Solved),
            "no_solution" => Some(Self::NoSolution),
            "invalid_start" => Some(Self::InvalidStart),
            "invalid_goal" => Some(Self::InvalidGoal),
            "error" => Some(Self::Error),
            _ => None,
        }
    }
}

/// The value of a swept parameter in a record's `tags`.
#[derive(Clone, Debug, PartialEq)]
pub enum TagValue {
    /// A numeric value (primitive count, delta, lambda ...).
    Number(f64),
    /// A categorical value (primitive kind ...).
    Text(String),
}

impl fmt::Display for TagValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            // `{}` on f64 prints the shortest exact form: 500, 0.25.
            Self::Number(x) => write!(f, "{x}"),
            Self::Text(s) => f.write_str(s),
        }
    }
}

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

/// One run as the report sees it. Times are seconds of wall clock since the
/// run's start; costs are trajectory durations in seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRecord {
    /// The experiment id (empty if the record has none).
    pub experiment: String,
    /// The run's unique id; equal ids are duplicates.
    pub run_id: String,
    /// The scenario id, e.g. `"unicycle1/wait"` (one table row per scenario).
    pub scenario: String,
    /// The scenario file as written in the record (may be empty).
    pub scenario_file: String,
    /// The robot model name, e.g. `"unicycle1"`.
    pub robot: String,
    /// The planner name, e.g. `"st-db-rrt"`.
    pub planner: String,
    /// The planner configuration label (one table column group per config).
    pub config: String,
    /// The swept parameters and their values.
    pub tags: BTreeMap<String, TagValue>,
    /// The run's seed.
    pub seed: Option<u64>,
    /// The wall-clock limit [s].
    pub time_limit: f64,
    /// How the run ended.
    pub outcome: Outcome,
    /// The error message of an `error` run.
    pub error: Option<String>,
    /// Time to the first solution [s]; `Some` exactly when solved.
    pub t_first: Option<f64>,
    /// Cost of the first solution [s].
    pub cost_first: Option<f64>,
    /// Cost of the best solution at the end of the run [s]; `Some` exactly when solved.
    pub cost_best: Option<f64>,
    /// The anytime improvements `(t [s], cost [s])` in the order found.
    pub trace: Vec<(f64, f64)>,
    /// The best trajectory file, resolved against the record file's folder.
    pub trajectory: Option<PathBuf>,
    /// Where the record was read.
    pub origin: Origin,
}

impl RunRecord {
    /// Whether the run found a checked solution.
    pub fn solved(&self) -> bool {
        self.outcome == Outcome::Solved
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
    /// The records.
    pub records: Vec<RunRecord>,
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
pub fn parse_records(text: &str, file: &Path, folder: &Path) -> Result<(Vec<RunRecord>, Vec<Warning>), ReportError> {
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
        let raw: RawRecord = match serde_json::from_str(line) {
            Ok(raw) => raw,
            Err(e) => {
                let cut_off = !ends_with_newline || e.classify() == serde_json::error::Category::Eof;
                if Some(index) == last_content && cut_off && e.classify() != serde_json::error::Category::Data {
                    warnings.push(Warning::TruncatedLastLine { file: file.to_path_buf(), line: number });
                    continue;
                }
                return Err(record_error(file, number, "", format!("not a valid run record: {e}")));
            }
        };
        let origin = Origin { file: file.to_path_buf(), line: number };
        records.push(raw.validate(origin, folder)?);
    }
    Ok((records, warnings))
}

/// Keeps the last record of every `run_id`, at the position of its first
/// occurrence (so that the reading order of distinct runs is kept).
fn dedup(records: Vec<RunRecord>) -> RecordSet {
    let mut slot_of: HashMap<String, usize> = HashMap::new();
    let mut kept: Vec<RunRecord> = Vec::with_capacity(records.len());
    let mut warnings = Vec::new();
    for record in records {
        match slot_of.get(&record.run_id) {
            Some(&slot) => {
                warnings.push(Warning::Duplicate {
                    run_id: record.run_id.clone(),
                    replaced: kept[slot].origin.to_string(),
                    kept: record.origin.to_string(),
                });
                kept[slot] = record;
            }
            None => {
                slot_of.insert(record.run_id.clone(), kept.len());
                kept.push(record);
            }
        }
    }
    RecordSet { records: kept, warnings }
}

fn record_error(file: &Path, line: usize, key: &str, reason: impl Into<String>) -> ReportError {
    ReportError::Record { file: file.to_path_buf(), line, key: key.to_owned(), reason: reason.into() }
}

/// The part of a record line the report reads; unknown keys are ignored.
#[derive(Deserialize)]
struct RawRecord {
    schema: String,
    #[serde(default)]
    experiment: Option<String>,
    run_id: String,
    scenario: String,
    #[serde(default)]
    scenario_file: Option<String>,
    robot: String,
    planner: String,
    #[serde(default)]
    config: Option<String>,
    #[serde(default)]
    tags: Option<BTreeMap<String, serde_json::Value>>,
    #[serde(default)]
    seed: Option<u64>,
    time_limit: f64,
    outcome: String,
    #[serde(default)]
    error: Option<String>,
    #[serde(default)]
    t_first: Option<f64>,
    #[serde(default)]
    cost_first: Option<f64>,
    #[serde(default)]
    cost_best: Option<f64>,
    #[serde(default)]
    trace: Option<Vec<(f64, f64)>>,
    #[serde(default)]
    trajectory: Option<String>,
}

impl RawRecord {
    fn validate(self, origin: Origin, folder: &Path) -> Result<RunRecord, ReportError> {
        let fail = |key: &str, reason: String| record_error(&origin.file, origin.line, key, reason);
        if self.schema != RUN_SCHEMA {
            return Err(fail("schema", format!("is {:?}, expected {RUN_SCHEMA:?}", self.schema)));
        }
        for (key, value) in [("run_id", &self.run_id), ("scenario", &self.scenario), ("planner", &self.planner)] {
            if value.is_empty() {
                return Err(fail(key, "is empty".to_owned()));
            }
        }
        let outcome = Outcome::parse(&self.outcome).ok_or_else(|| {
            fail(
                "outcome",
                format!(
                    "is {:?}, expected one of solved, no_solution, invalid_start, invalid_goal, error",
                    self.outcome
                ),
            )
        })?;
        if !(self.time_limit.is_finite() && self.time_limit > 0.0) {
            return Err(fail("time_limit", format!("is {}, expected a positive number of seconds", self.time_limit)));
        }
        let solved = outcome == Outcome::Solved;
        for (key, value) in [("t_first", self.t_first), ("cost_first", self.cost_first), ("cost_best", self.cost_best)]
        {
            match value {
                Some(x) if !(x.is_finite() && x >= 0.0) => {
                    return Err(fail(key, format!("is {x}, expected a finite number >= 0")));
                }
                Some(_) if !solved => {
                    return Err(fail(
                        key,
                        format!("is set but the outcome is {:?} (unsolved runs keep it null)", self.outcome),
                    ));
                }
                None if solved && key != "cost_first" => {
                    return Err(fail(key, "is null but the outcome is \"solved\"".to_owned()));
                }
                _ => {}
            }
        }
        let trace = self.trace.unwrap_or_default();
        for (i, &(t, c)) in trace.iter().enumerate() {
            if !(t.is_finite() && t >= 0.0 && c.is_finite() && c >= 0.0) {
                return Err(fail(&format!("trace[{i}]"), format!("is [{t}, {c}], expected finite numbers >= 0")));
            }
        }
        let mut tags = BTreeMap::new();
        for (name, value) in self.tags.unwrap_or_default() {
            let value = match value {
                serde_json::Value::Number(n) => match n.as_f64() {
                    Some(x) if x.is_finite() => TagValue::Number(x),
                    _ => return Err(fail(&format!("tags.{name}"), format!("{n} is not a finite number"))),
                },
                serde_json::Value::String(s) => TagValue::Text(s),
                other => {
                    return Err(fail(&format!("tags.{name}"), format!("is {other}, expected a number or a string")));
                }
            };
            tags.insert(name, value);
        }
        let config = self.config.filter(|c| !c.is_empty()).unwrap_or_else(|| self.planner.clone());
        let trajectory = self.trajectory.filter(|t| !t.is_empty()).map(|t| folder.join(t));
        Ok(RunRecord {
            experiment: self.experiment.unwrap_or_default(),
            run_id: self.run_id,
            scenario: self.scenario,
            scenario_file: self.scenario_file.unwrap_or_default(),
            robot: self.robot,
            planner: self.planner,
            config,
            tags,
            seed: self.seed,
            time_limit: self.time_limit,
            outcome,
            error: self.error,
            t_first: self.t_first,
            cost_first: self.cost_first,
            cost_best: self.cost_best,
            trace,
            trajectory,
            origin,
        })
    }
}
