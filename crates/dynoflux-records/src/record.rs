//! The run record, schema `dynoflux-run/1`: one JSON object per run, one per
//! line of a records file (docs/records.md documents every field).
//!
//! A record is made of three parts and the trajectory file: [`RunSpec`],
//! everything fixed before the run (what runs, with which parameters,
//! primitives, seed and limits; the harness hands it to the worker);
//! [`RunResult`], what the worker measured; [`Provenance`], where and when it
//! ran. On disk the parts are flattened into one object, in the documented
//! field order. A record is checked ([`RunRecord::validate`]) before it is
//! written and when it is read, so a records file never holds a record that
//! breaks the schema's rules (a cost of 0, a solved run without a trajectory,
//! metrics on a failed run).
//!
//! Versioning: [`SCHEMA`] names the version. A field added with a default
//! for older records (`stop_at_first_solution`) keeps the version; a field
//! removed, renamed or re-interpreted gets a new one. Unknown fields are
//! rejected, so a reader never silently drops what a newer writer meant.
//! Times are wall-clock seconds, costs trajectory durations in seconds.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

use crate::fnv::fnv1a64_hex;

/// The value of the `schema` key of every record this build writes and reads.
pub const SCHEMA: &str = "dynoflux-run/1";

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunOutcome {
    /// At least one checked solution within the limits (`"solved"`).
    Solved,
    /// The limits ended the run without a checked solution (`"no_solution"`).
    NoSolution,
    /// The planner refused the start state (`"invalid_start"`).
    InvalidStart,
    /// The planner refused the goal state (`"invalid_goal"`).
    InvalidGoal,
    /// The run failed: the worker panicked, hung past its limit, reported a
    /// solution that fails the checker, or could not load its inputs (`"error"`).
    Error,
}

impl RunOutcome {
    /// Every outcome, in the order above.
    pub const ALL: [RunOutcome; 5] =
        [Self::Solved, Self::NoSolution, Self::InvalidStart, Self::InvalidGoal, Self::Error];

    /// The name as written in records (`"no_solution"`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Solved => "solved",
            Self::NoSolution => "no_solution",
            Self::InvalidStart => "invalid_start",
            Self::InvalidGoal => "invalid_goal",
            Self::Error => "error",
        }
    }
}

impl fmt::Display for RunOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A swept value: a number (a planner parameter, a primitive count) or a
/// text (a primitive kind).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TagValue {
    /// A number.
    Number(f64),
    /// A text.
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

/// The planner's counters (the names and units of `dynoflux_planners::Stats`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunStats {
    /// Planner iterations.
    pub iterations: u64,
    /// Nodes in the forward tree(s) at the end.
    pub forward_nodes: u64,
    /// Nodes in the reverse tree(s) at the end.
    pub reverse_nodes: u64,
    /// Single-state collision checks.
    pub collision_checks: u64,
    /// Primitive applications tried.
    pub primitive_applications: u64,
    /// Random action rollouts tried.
    pub rollouts: u64,
    /// Trajectory-optimisation calls.
    pub ddp_calls: u64,
    /// Sum of DDP iterations over those calls.
    pub ddp_iterations: u64,
    /// Candidate solutions the planner's own checker rejected.
    pub checker_rejections: u64,
    /// Wall time in search [s].
    pub search_time: f64,
    /// Wall time in trajectory optimisation [s].
    pub optimization_time: f64,
}

/// The machine a run ran on.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Machine {
    /// CPU model name (`/proc/cpuinfo`'s `model name`, or `"unknown"`).
    pub cpu: String,
    /// Logical cores available to the process.
    pub cores: u64,
}

/// The part of a record fixed before the run: what runs, with what, under
/// which limits. The harness plans these and sends one to each worker.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSpec {
    /// Experiment name (the folder under `results/`).
    pub experiment: String,
    /// Position of the run in the experiment's full (unsharded) matrix order, from 0.
    pub index: u64,
    /// `scenario|config|seed` ([`run_id`]): stable across invocations; the resume key.
    pub run_id: String,
    /// The scenario's `name` (`"unicycle1/wait"`).
    pub scenario: String,
    /// The scenario file, relative to the repository root.
    pub scenario_file: String,
    /// The scenario file's source hash (FNV-1a 64 of its bytes, 16 hex digits).
    pub scenario_hash: String,
    /// Robot name (`"unicycle1"`).
    pub robot: String,
    /// Planner name in the registry (`"st-db-rrt"`).
    pub planner: String,
    /// Configuration label (the planner name, or a label with overrides); never contains `|`.
    pub config: String,
    /// Every parameter value the planner runs with, by name.
    pub params: BTreeMap<String, f64>,
    /// The swept values of a sweep (empty otherwise), by name.
    pub tags: BTreeMap<String, TagValue>,
    /// The primitive file, relative to the repository root.
    pub primitives: String,
    /// How many primitives of that file are used (its first ones).
    pub primitive_count: u64,
    /// Content hash of the used primitives (as the primitive file header writes it).
    pub primitives_hash: String,
    /// Seed index `i`: the run's RNG is `ChaCha8Rng::seed_from_u64(i)`.
    pub seed: u64,
    /// Wall-clock limit of `solve` [s].
    pub time_limit: f64,
    /// Iteration limit of `solve`, if any.
    pub iteration_limit: Option<u64>,
    /// Whether the run ends at its first solution (then `cost_best ==
    /// cost_first`: first-solution costs, not anytime ones); false in records
    /// written before the field existed.
    #[serde(default)]
    pub stop_at_first_solution: bool,
}

impl RunSpec {
    /// Where the run's best trajectory goes, relative to the records file's
    /// folder: [`trajectory_file`] of its run id.
    pub fn trajectory_file(&self) -> String {
        trajectory_file(&self.run_id)
    }
}

/// What a run measured (the worker's answer).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// How the run ended.
    pub outcome: RunOutcome,
    /// The error message (`outcome == error` only, else null).
    pub error: Option<String>,
    /// Wall time [s] from the start of `solve` to the first checked solution (t_1).
    pub t_first: Option<f64>,
    /// Cost [s] of the first solution.
    pub cost_first: Option<f64>,
    /// Cost [s] of the best (last) solution: the run's c.
    pub cost_best: Option<f64>,
    /// Anytime trace `[[t [s], best cost [s]], ...]`, one entry per improvement.
    pub trace: Vec<(f64, f64)>,
    /// The planner's counters (null when the worker did not finish).
    pub stats: Option<RunStats>,
    /// Wall time [s] of `solve` in the worker; for a worker that died or was
    /// killed, the time from its start until then.
    pub wall_time: f64,
    /// Wall time [s] the worker spent loading the scenario and primitives and
    /// building the lookups (null when it did not get that far).
    pub setup_time: Option<f64>,
}

impl RunResult {
    /// The result of a failed run: outcome `error` with `message`, no metrics.
    pub fn error(message: impl Into<String>, wall_time: f64, setup_time: Option<f64>) -> RunResult {
        RunResult {
            outcome: RunOutcome::Error,
            error: Some(message.into()),
            t_first: None,
            cost_first: None,
            cost_best: None,
            trace: Vec::new(),
            stats: None,
            wall_time,
            setup_time,
        }
    }

    /// Whether the run has a checked solution.
    pub fn solved(&self) -> bool {
        self.outcome == RunOutcome::Solved
    }
}

/// Where and when a run ran.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Provenance {
    /// `git rev-parse HEAD` of the repository (`-dirty` appended for local
    /// changes), or `"unknown"`.
    pub git_rev: String,
    /// The machine.
    pub machine: Machine,
    /// Unix time [s] at which the run's worker started.
    pub started_unix: u64,
}

/// One run's record (schema [`SCHEMA`]): the parts flattened into one JSON
/// object, in the order schema, [`RunSpec`], [`RunResult`], [`Provenance`],
/// trajectory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Always [`SCHEMA`].
    pub schema: String,
    /// What ran.
    #[serde(flatten)]
    pub spec: RunSpec,
    /// What it measured.
    #[serde(flatten)]
    pub result: RunResult,
    /// Where and when.
    #[serde(flatten)]
    pub provenance: Provenance,
    /// The best trajectory's file (the scenario crate's JSON trajectory
    /// format), relative to the records file's folder (absolute after a merge
    /// into a folder it does not lie below); null unless solved.
    pub trajectory: Option<String>,
}

/// A record (or a line) that breaks a rule of the schema.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{reason}")]
pub struct RecordRuleError {
    /// The offending field (`"cost_best"`, `"tags.delta"`), empty for the record as a whole.
    pub key: String,
    /// What is wrong.
    pub reason: String,
}

impl RecordRuleError {
    /// An error about `key` (empty: the whole record).
    pub fn new(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self { key: key.into(), reason: reason.into() }
    }
}

/// The run id of `(scenario, config, seed)`: `scenario|config|seed`.
pub fn run_id(scenario: &str, config: &str, seed: u64) -> String {
    format!("{scenario}|{config}|{seed}")
}

/// `trajectories/<run id, file-safe>-<hash>.json`: the characters outside
/// `[A-Za-z0-9._=-]` become `_`, and 8 hex digits of the run id's FNV-1a
/// hash keep distinct ids distinct.
///
/// ```
/// let f = dynoflux_records::trajectory_file("unicycle1/wait|kist|3");
/// assert!(f.starts_with("trajectories/unicycle1_wait_kist_3-") && f.ends_with(".json"), "{f}");
/// ```
pub fn trajectory_file(run_id: &str) -> String {
    let safe: String =
        run_id.chars().map(|c| if c.is_ascii_alphanumeric() || "._=-".contains(c) { c } else { '_' }).collect();
    let hash = &fnv1a64_hex(run_id.as_bytes())[..8];
    format!("trajectories/{safe}-{hash}.json")
}

impl RunRecord {
    /// The record of a planned run and its result. The trajectory is the
    /// spec's [`RunSpec::trajectory_file`] when the run is solved (the worker
    /// saved it there). A result that breaks the record rules (a worker bug)
    /// becomes an error result that says so, so the record is always valid
    /// when the spec is.
    pub fn assemble(spec: RunSpec, result: RunResult, provenance: Provenance) -> RunRecord {
        let wall_time = if result.wall_time.is_finite() { result.wall_time } else { 0.0 };
        let trajectory = result.solved().then(|| spec.trajectory_file());
        let record = RunRecord {
            schema: SCHEMA.to_owned(),
            spec,
            result: RunResult { wall_time, ..result },
            provenance,
            trajectory,
        };
        match record.validate() {
            Ok(()) => record,
            Err(e) => RunRecord {
                result: RunResult::error(format!("the worker's result breaks the record rules: {e}"), wall_time, None),
                trajectory: None,
                ..record
            },
        }
    }

    /// Checks the schema's rules: the schema name, the run id, finite
    /// numbers `>= 0`, and the metrics that go with each outcome (a solved
    /// run has t_1, both costs > 0 with best <= first (equal, with one trace
    /// entry at most, when it stopped at its first solution), and a
    /// trajectory; every other outcome has none of them; only an error has a
    /// message). The error names the offending field.
    pub fn validate(&self) -> Result<(), RecordRuleError> {
        let fail = |key: &str, reason: String| Err(RecordRuleError::new(key, reason));
        let (spec, result) = (&self.spec, &self.result);
        if self.schema != SCHEMA {
            return fail("schema", format!("schema must be \"{SCHEMA}\", got \"{}\"", self.schema));
        }
        if spec.run_id != run_id(&spec.scenario, &spec.config, spec.seed) {
            return fail("run_id", format!("run_id `{}` is not `scenario|config|seed`", spec.run_id));
        }
        let mut numbers = vec![("time_limit", spec.time_limit), ("wall_time", result.wall_time)];
        numbers.extend(result.setup_time.map(|v| ("setup_time", v)));
        numbers.extend(result.t_first.map(|v| ("t_first", v)));
        numbers.extend(result.cost_first.map(|v| ("cost_first", v)));
        numbers.extend(result.cost_best.map(|v| ("cost_best", v)));
        numbers.extend(spec.params.values().map(|&v| ("params", v)));
        numbers.extend(result.trace.iter().flat_map(|&(t, c)| [("trace", t), ("trace", c)]));
        if let Some(s) = &result.stats {
            numbers.push(("stats.search_time", s.search_time));
            numbers.push(("stats.optimization_time", s.optimization_time));
        }
        if let Some((key, v)) = numbers.iter().find(|(_, v)| !v.is_finite() || *v < 0.0) {
            return fail(key, format!("{key} must be finite and >= 0, got {v}"));
        }
        if result.solved() {
            let Some(_) = result.t_first else {
                return fail("t_first", "a solved run needs t_first, cost_first and cost_best".into());
            };
            let (Some(first), Some(best)) = (result.cost_first, result.cost_best) else {
                let key = if result.cost_first.is_none() { "cost_first" } else { "cost_best" };
                return fail(key, "a solved run needs t_first, cost_first and cost_best".into());
            };
            if first <= 0.0 || best <= 0.0 {
                let key = if first <= 0.0 { "cost_first" } else { "cost_best" };
                return fail(key, format!("costs must be > 0, got first {first}, best {best}"));
            }
            if best > first + 1e-9 {
                return fail("cost_best", format!("cost_best {best} exceeds cost_first {first}"));
            }
            if spec.stop_at_first_solution && (best != first || result.trace.len() > 1) {
                return fail(
                    "stop_at_first_solution",
                    "a run stopped at its first solution has cost_best == cost_first and one trace entry".into(),
                );
            }
            if self.trajectory.is_none() {
                return fail("trajectory", "a solved run needs its trajectory file".into());
            }
        } else {
            let metric =
                [("t_first", result.t_first), ("cost_first", result.cost_first), ("cost_best", result.cost_best)]
                    .into_iter()
                    .find(|(_, v)| v.is_some());
            if let Some((key, _)) = metric {
                return fail(key, format!("a run with outcome {} has no t_first or costs", result.outcome));
            }
            if self.trajectory.is_some() {
                return fail("trajectory", format!("a run with outcome {} has no trajectory", result.outcome));
            }
        }
        if (result.outcome == RunOutcome::Error) != result.error.is_some() {
            return fail("error", "`error` holds a message exactly when the outcome is error".into());
        }
        Ok(())
    }

    /// Whether the run has a checked solution.
    pub fn solved(&self) -> bool {
        self.result.solved()
    }

    /// The record as one JSON line (no newline).
    pub fn to_json_line(&self) -> String {
        // Serialising plain data with string keys cannot fail.
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Parses one JSON line: the schema key first (a record of another
    /// schema version gets its own message), then the fields (an unknown or
    /// malformed field is named), then the rules ([`RunRecord::validate`]).
    pub fn from_json_line(line: &str) -> Result<RunRecord, RecordRuleError> {
        let value: serde_json::Value =
            serde_json::from_str(line).map_err(|e| RecordRuleError::new("", format!("not a JSON object: {e}")))?;
        Self::from_value(&value)
    }

    /// [`RunRecord::from_json_line`] on a parsed JSON value.
    pub fn from_value(value: &serde_json::Value) -> Result<RunRecord, RecordRuleError> {
        let Some(object) = value.as_object() else {
            return Err(RecordRuleError::new("", "not a JSON object"));
        };
        match object.get("schema") {
            Some(serde_json::Value::String(s)) if s == SCHEMA => {}
            Some(serde_json::Value::String(other)) => {
                return Err(RecordRuleError::new(
                    "schema",
                    format!("record schema \"{other}\" is not supported (this build reads \"{SCHEMA}\")"),
                ));
            }
            Some(other) => return Err(RecordRuleError::new("schema", format!("is {other}, expected \"{SCHEMA}\""))),
            None => return Err(RecordRuleError::new("schema", "no \"schema\" key: not a run record")),
        }
        let known = field_names();
        if let Some(key) = object.keys().find(|k| !known.contains(k.as_str())) {
            return Err(RecordRuleError::new(key.clone(), format!("unknown field `{key}` (not in {SCHEMA})")));
        }
        // The parts one by one, each straight from the value, so that a
        // malformed field is named (a flattened struct loses the path).
        let record = RunRecord {
            schema: SCHEMA.to_owned(),
            spec: part(value)?,
            result: part(value)?,
            provenance: part(value)?,
            trajectory: match object.get("trajectory") {
                None | Some(serde_json::Value::Null) => None,
                Some(serde_json::Value::String(s)) => Some(s.clone()),
                Some(other) => {
                    return Err(RecordRuleError::new(
                        "trajectory",
                        format!("is {other}, expected a file name or null"),
                    ));
                }
            },
        };
        record.validate()?;
        Ok(record)
    }
}

/// One part of a record from the whole object, naming the field that fails.
fn part<'a, T: Deserialize<'a>>(value: &'a serde_json::Value) -> Result<T, RecordRuleError> {
    T::deserialize(value).map_err(|e| {
        let reason = e.to_string();
        let missing = reason.strip_prefix("missing field `").and_then(|rest| rest.split('`').next());
        let key = missing.map(missing_key).or_else(|| failing_key::<T>(value)).unwrap_or_default();
        RecordRuleError::new(key, reason)
    })
}

/// The field (`tags.delta` for one inside an object) that makes `T` fail to
/// load from `value`: each field of `value` is tried alone in a copy of a
/// valid record, and inside objects each entry alone. Only on errors.
fn failing_key<'a, T: Deserialize<'a>>(value: &serde_json::Value) -> Option<String> {
    let template = template_value();
    let fails = |candidate: serde_json::Value| T::deserialize(candidate).is_err();
    let object = value.as_object()?;
    if fails(template.clone()) {
        return None;
    }
    for (key, field) in object {
        let mut candidate = template.clone();
        candidate[key.as_str()] = field.clone();
        if !fails(candidate) {
            continue;
        }
        if let Some(entries) = field.as_object() {
            for (inner, entry) in entries {
                let mut candidate = template.clone();
                match candidate.get_mut(key.as_str()) {
                    Some(serde_json::Value::Object(base)) => {
                        base.insert(inner.clone(), entry.clone());
                    }
                    _ => candidate[key.as_str()] = serde_json::json!({ inner.as_str(): entry }),
                }
                if fails(candidate) {
                    return Some(format!("{key}.{inner}"));
                }
            }
        }
        return Some(key.clone());
    }
    // Every field alone is fine: one is missing.
    None
}

/// The path of a missing field: a top-level name as is, a name inside an
/// object (`machine`, `stats`) with its parent (`machine.cpu`).
fn missing_key(name: &str) -> String {
    if field_names().contains(name) {
        return name.to_owned();
    }
    let template = template_value();
    let parent = template.as_object().and_then(|o| o.iter().find(|(_, v)| v.get(name).is_some()).map(|(k, _)| k));
    parent.map_or_else(|| name.to_owned(), |parent| format!("{parent}.{name}"))
}

/// A valid solved record as JSON (every field present).
fn template_value() -> serde_json::Value {
    let spec = RunSpec {
        experiment: "e".into(),
        index: 0,
        run_id: run_id("s", "c", 0),
        scenario: "s".into(),
        scenario_file: "s.toml".into(),
        scenario_hash: fnv1a64_hex(b""),
        robot: "r".into(),
        planner: "c".into(),
        config: "c".into(),
        params: BTreeMap::new(),
        tags: BTreeMap::new(),
        primitives: "p.dfp".into(),
        primitive_count: 1,
        primitives_hash: String::new(),
        seed: 0,
        time_limit: 1.0,
        iteration_limit: None,
        stop_at_first_solution: false,
    };
    let result = RunResult {
        outcome: RunOutcome::Solved,
        error: None,
        t_first: Some(0.5),
        cost_first: Some(1.0),
        cost_best: Some(1.0),
        trace: vec![(0.5, 1.0)],
        stats: Some(RunStats::default()),
        wall_time: 1.0,
        setup_time: Some(0.1),
    };
    let record = RunRecord::assemble(spec, result, Provenance::default());
    serde_json::to_value(&record).unwrap_or_default()
}

/// The top-level field names of the schema, from the types themselves.
fn field_names() -> &'static BTreeSet<String> {
    static NAMES: OnceLock<BTreeSet<String>> = OnceLock::new();
    NAMES.get_or_init(|| template_value().as_object().map(|o| o.keys().cloned().collect()).unwrap_or_default())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A solved record with plausible values.
    fn solved_record() -> RunRecord {
        let spec = RunSpec {
            experiment: "e".into(),
            index: 0,
            run_id: run_id("u/a", "p", 0),
            scenario: "u/a".into(),
            scenario_file: "scenarios/u/a.toml".into(),
            scenario_hash: "0123456789abcdef".into(),
            robot: "unicycle1".into(),
            planner: "p".into(),
            config: "p".into(),
            params: BTreeMap::from([("delta".to_owned(), 0.3)]),
            tags: BTreeMap::new(),
            primitives: "primitives/unicycle1/random_1000.dfp".into(),
            primitive_count: 1000,
            primitives_hash: "fnv1a64w:0000000000000000".into(),
            seed: 0,
            time_limit: 10.0,
            iteration_limit: None,
            stop_at_first_solution: false,
        };
        let result = RunResult {
            outcome: RunOutcome::Solved,
            error: None,
            t_first: Some(1.5),
            cost_first: Some(12.0),
            cost_best: Some(11.0),
            trace: vec![(1.5, 12.0), (3.0, 11.0)],
            stats: Some(RunStats::default()),
            wall_time: 10.0,
            setup_time: Some(0.2),
        };
        let provenance =
            Provenance { git_rev: "abc".into(), machine: Machine { cpu: "cpu".into(), cores: 2 }, started_unix: 1 };
        RunRecord::assemble(spec, result, provenance)
    }

    #[test]
    fn the_json_line_keeps_the_documented_field_order() {
        let line = solved_record().to_json_line();
        let keys: Vec<String> = serde_json::from_str::<serde_json::Map<String, serde_json::Value>>(&line)
            .unwrap()
            .keys()
            .cloned()
            .collect();
        // serde_json's map is sorted unless preserve_order is on: read the order from the text.
        let mut positions: Vec<(usize, &str)> =
            keys.iter().map(|k| (line.find(&format!("\"{k}\":")).unwrap(), k.as_str())).collect();
        positions.sort();
        let order: Vec<&str> = positions.into_iter().map(|(_, k)| k).collect();
        assert_eq!(
            order,
            [
                "schema",
                "experiment",
                "index",
                "run_id",
                "scenario",
                "scenario_file",
                "scenario_hash",
                "robot",
                "planner",
                "config",
                "params",
                "tags",
                "primitives",
                "primitive_count",
                "primitives_hash",
                "seed",
                "time_limit",
                "iteration_limit",
                "stop_at_first_solution",
                "outcome",
                "error",
                "t_first",
                "cost_first",
                "cost_best",
                "trace",
                "stats",
                "wall_time",
                "setup_time",
                "git_rev",
                "machine",
                "started_unix",
                "trajectory",
            ]
        );
        assert!(line.contains("\"trace\":[[1.5,12.0],[3.0,11.0]]"), "{line}");
    }

    #[test]
    fn json_lines_round_trip_and_old_records_load() {
        let r = solved_record();
        let line = r.to_json_line();
        assert!(!line.contains('\n'));
        assert_eq!(RunRecord::from_json_line(&line).unwrap(), r);
        let old = line.replace("\"stop_at_first_solution\":false,", "");
        assert!(!old.contains("stop_at_first_solution"), "{old}");
        assert_eq!(RunRecord::from_json_line(&old).unwrap(), r, "records from before the field read as false");
        let derived: RunRecord = serde_json::from_str(&line).unwrap();
        assert_eq!(derived, r, "the derived Deserialize agrees with from_json_line");
    }

    #[test]
    fn the_stop_mode_allows_one_solution_only() {
        let mut r = solved_record();
        r.spec.stop_at_first_solution = true;
        assert_eq!(r.validate().unwrap_err().key, "stop_at_first_solution", "two solutions break the stop rule");
        (r.result.cost_best, r.result.trace) = (r.result.cost_first, vec![(1.5, 12.0)]);
        r.validate().unwrap();
    }

    #[test]
    fn rules_name_the_field_they_reject() {
        let mut r = solved_record();
        r.result.cost_best = Some(0.0);
        let e = r.validate().unwrap_err();
        assert_eq!(e.key, "cost_best");
        assert!(e.reason.contains("> 0"), "{e}");

        let mut r = solved_record();
        r.result.outcome = RunOutcome::NoSolution;
        assert_eq!(r.validate().unwrap_err().key, "t_first", "an unsolved run keeps empty metrics");

        let mut r = solved_record();
        r.result = RunResult { error: None, ..RunResult::error("x", 1.0, None) };
        r.trajectory = None;
        assert_eq!(r.validate().unwrap_err().key, "error", "an error needs a message");
        r.result.error = Some("boom".into());
        r.validate().unwrap();

        let mut r = solved_record();
        r.spec.run_id = "x".into();
        assert_eq!(r.validate().unwrap_err().key, "run_id");
        let mut r = solved_record();
        r.trajectory = None;
        assert_eq!(r.validate().unwrap_err().key, "trajectory");
    }

    #[test]
    fn parse_errors_name_the_field() {
        let line = solved_record().to_json_line();
        let cases = [
            (line.replace("\"outcome\":\"solved\"", "\"outcome\":\"timeout\""), "outcome"),
            (line.replace("\"tags\":{}", "\"tags\":{\"delta\":[1]}"), "tags.delta"),
            (line.replace("\"seed\":0", "\"seed\":\"zero\""), "seed"),
            (line.replace("\"machine\":{", "\"machine\":{\"gpu\":1,"), "machine.gpu"),
            (line.replace("\"index\":0,", "\"index\":0,\"colour\":1,"), "colour"),
            (line.replace("dynoflux-run/1", "dynoflux-run/9"), "schema"),
            (line.replace("\"index\":0,", ""), "index"),
            (line.replace("\"machine\":{\"cpu\":\"cpu\",", "\"machine\":{"), "machine.cpu"),
        ];
        for (text, key) in cases {
            assert_ne!(text, line, "the replacement for {key:?} must apply");
            let e = RunRecord::from_json_line(&text).unwrap_err();
            assert_eq!(e.key, key, "{e}");
        }
        let e = RunRecord::from_json_line(&line.replace("\"index\":0,", "")).unwrap_err();
        assert!(e.reason.contains("index"), "a missing field is named in the reason: {e}");
        let e = RunRecord::from_json_line(&line.replace("dynoflux-run/1", "dynoflux-run/9")).unwrap_err();
        assert!(e.reason.contains("\"dynoflux-run/9\" is not supported"), "{e}");
        let e = RunRecord::from_json_line("{\"a\": 1}").unwrap_err();
        assert!(e.reason.contains("no \"schema\""), "{e}");
    }

    #[test]
    fn assembling_a_broken_result_gives_an_error_record() {
        let r = solved_record();
        let broken = RunResult { cost_best: Some(20.0), ..r.result.clone() };
        let record = RunRecord::assemble(r.spec.clone(), broken, r.provenance.clone());
        assert_eq!(record.result.outcome, RunOutcome::Error);
        assert!(record.result.error.as_deref().unwrap().contains("exceeds cost_first"), "{:?}", record.result.error);
        assert_eq!(record.trajectory, None);
        record.validate().unwrap();
        assert_eq!(r.trajectory.as_deref(), Some(r.spec.trajectory_file().as_str()));
    }
}
