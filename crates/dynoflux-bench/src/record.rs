//! The run record: one JSON object per run, schema `dynoflux-run/1`.
//!
//! docs/records.md documents every field; this module is the schema's
//! definition in code. A record is checked (`RunRecord::validate`) before it
//! is written and when it is read, so a records file never holds a record
//! that breaks the schema's rules (for example a cost of 0, or a solved run
//! without a trajectory). Times are wall-clock seconds, costs are trajectory
//! durations in seconds.

use std::collections::BTreeMap;
use std::fmt;

use serde::{Deserialize, Serialize};

/// The value of the `schema` key of every record this build writes and reads.
pub const SCHEMA: &str = "dynoflux-run/1";

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunOutcome {
    /// At least one checked solution within the limits.
    Solved,
    /// The limits ended the run without a checked solution.
    NoSolution,
    /// The planner refused the start state.
    InvalidStart,
    /// The planner refused the goal state.
    InvalidGoal,
    /// The run failed: the worker panicked, hung past its limit, reported a
    /// solution that fails the checker, or could not load its inputs.
    Error,
}

impl RunOutcome {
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
            Self::Number(x) => write!(f, "{x}"),
            Self::Text(s) => f.write_str(s),
        }
    }
}

/// The planner's counters, copied from `dynoflux_planners::Stats` (same
/// names and units).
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

impl From<&dynoflux_planners::Stats> for RunStats {
    fn from(s: &dynoflux_planners::Stats) -> Self {
        Self {
            iterations: s.iterations,
            forward_nodes: s.forward_nodes,
            reverse_nodes: s.reverse_nodes,
            collision_checks: s.collision_checks,
            primitive_applications: s.primitive_applications,
            rollouts: s.rollouts,
            ddp_calls: s.ddp_calls,
            ddp_iterations: s.ddp_iterations,
            checker_rejections: s.checker_rejections,
            search_time: s.search_time,
            optimization_time: s.optimization_time,
        }
    }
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

/// One run's record (schema [`SCHEMA`]). Field order is the order in the
/// JSON object; docs/records.md describes each field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRecord {
    /// Always [`SCHEMA`].
    pub schema: String,
    /// Experiment name (the folder under `results/`).
    pub experiment: String,
    /// Position of the run in the experiment's full (unsharded) matrix order, from 0.
    pub index: u64,
    /// `scenario|config|seed`: stable across invocations; the resume key.
    pub run_id: String,
    /// The scenario's `name` (`"unicycle1/wait"`).
    pub scenario: String,
    /// The scenario file, relative to the repository root.
    pub scenario_file: String,
    /// The scenario file's source hash (the scenario crate's FNV-1a 64, hex).
    pub scenario_hash: String,
    /// Robot name (`"unicycle1"`).
    pub robot: String,
    /// Planner name (`"st-db-rrt"`).
    pub planner: String,
    /// Configuration label (the planner name, or a label with overrides).
    pub config: String,
    /// Every parameter value the planner ran with, by name.
    pub params: BTreeMap<String, f64>,
    /// The swept values of a sweep (empty otherwise), by name.
    pub tags: BTreeMap<String, TagValue>,
    /// The primitive file, relative to the repository root.
    pub primitives: String,
    /// How many primitives of that file were used (its first ones).
    pub primitive_count: u64,
    /// Content hash of the used primitives (`fnv1a64:` and 16 hex digits).
    pub primitives_hash: String,
    /// Seed index `i`: the run's RNG is `ChaCha8Rng::seed_from_u64(i)`.
    pub seed: u64,
    /// Wall-clock limit of `solve` [s].
    pub time_limit: f64,
    /// Iteration limit of `solve`, if any.
    pub iteration_limit: Option<u64>,
    /// Whether the run ended at its first solution (then `cost_best ==
    /// cost_first`: first-solution costs, not anytime ones); false in records
    /// written before the field existed.
    #[serde(default)]
    pub stop_at_first_solution: bool,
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
    /// `git rev-parse HEAD` of the repository (`-dirty` appended for local
    /// changes), or `"unknown"`.
    pub git_rev: String,
    /// The machine.
    pub machine: Machine,
    /// Unix time [s] at which the run started.
    pub started_unix: u64,
    /// The best trajectory's file (the scenario crate's JSON trajectory
    /// format), relative to the records file's folder; null when unsolved.
    pub trajectory: Option<String>,
}

/// A record that breaks a rule of the schema.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct RecordRuleError(pub String);

/// The run id of `(scenario, config, seed)`: `scenario|config|seed`.
pub fn run_id(scenario: &str, config: &str, seed: u64) -> String {
    format!("{scenario}|{config}|{seed}")
}

impl RunRecord {
    /// Checks the schema's rules: the schema name, the run id, finite
    /// numbers, and the metrics that go with each outcome (a solved run has
    /// t_1, both costs > 0 with best <= first (equal, with one trace entry,
    /// when it stopped at its first solution), and a trajectory; every other
    /// outcome has none of them; only an error has a message).
    pub fn validate(&self) -> Result<(), RecordRuleError> {
        let fail = |s: String| Err(RecordRuleError(s));
        if self.schema != SCHEMA {
            return fail(format!("schema must be \"{SCHEMA}\", got \"{}\"", self.schema));
        }
        if self.run_id != run_id(&self.scenario, &self.config, self.seed) {
            return fail(format!("run_id `{}` is not `scenario|config|seed`", self.run_id));
        }
        let mut numbers = vec![("time_limit", self.time_limit), ("wall_time", self.wall_time)];
        numbers.extend(self.setup_time.map(|v| ("setup_time", v)));
        numbers.extend(self.t_first.map(|v| ("t_first", v)));
        numbers.extend(self.cost_first.map(|v| ("cost_first", v)));
        numbers.extend(self.cost_best.map(|v| ("cost_best", v)));
        numbers.extend(self.params.iter().map(|(_, &v)| ("params", v)));
        numbers.extend(self.trace.iter().flat_map(|&(t, c)| [("trace", t), ("trace", c)]));
        if let Some(s) = &self.stats {
            numbers.push(("stats.search_time", s.search_time));
            numbers.push(("stats.optimization_time", s.optimization_time));
        }
        if let Some((key, v)) = numbers.iter().find(|(_, v)| !v.is_finite() || *v < 0.0) {
            return fail(format!("{key} must be finite and >= 0, got {v}"));
        }
        match self.outcome {
            RunOutcome::Solved => {
                let (Some(_), Some(first), Some(best)) = (self.t_first, self.cost_first, self.cost_best) else {
                    return fail("a solved run needs t_first, cost_first and cost_best".into());
                };
                if first <= 0.0 || best <= 0.0 {
                    return fail(format!("costs must be > 0, got first {first}, best {best}"));
                }
                if best > first + 1e-9 {
                    return fail(format!("cost_best {best} exceeds cost_first {first}"));
                }
                if self.stop_at_first_solution && (best != first || self.trace.len() > 1) {
                    return fail(
                        "a run stopped at its first solution has cost_best == cost_first and one trace entry".into(),
                    );
                }
                if self.trajectory.is_none() {
                    return fail("a solved run needs its trajectory file".into());
                }
            }
            _ => {
                if self.t_first.is_some() || self.cost_first.is_some() || self.cost_best.is_some() {
                    return fail(format!("a run with outcome {} has no t_first or costs", self.outcome));
                }
                if self.trajectory.is_some() {
                    return fail(format!("a run with outcome {} has no trajectory", self.outcome));
                }
            }
        }
        if (self.outcome == RunOutcome::Error) != self.error.is_some() {
            return fail("`error` holds a message exactly when the outcome is error".into());
        }
        Ok(())
    }

    /// Whether the run has a checked solution.
    pub fn solved(&self) -> bool {
        self.outcome == RunOutcome::Solved
    }

    /// The record as one JSON line (no newline).
    pub fn to_json_line(&self) -> String {
        // Serialising plain data with string keys cannot fail.
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Parses one JSON line: the schema key is checked first (a record of
    /// another schema version gets its own message), then the fields, then
    /// the rules (`validate`).
    pub fn from_json_line(line: &str) -> Result<RunRecord, RecordRuleError> {
        let value: serde_json::Value =
            serde_json::from_str(line).map_err(|e| RecordRuleError(format!("not a JSON object: {e}")))?;
        match value.get("schema").and_then(|s| s.as_str()) {
            Some(SCHEMA) => {}
            Some(other) => {
                return Err(RecordRuleError(format!(
                    "record schema \"{other}\" is not supported (this build reads \"{SCHEMA}\")"
                )));
            }
            None => return Err(RecordRuleError("no \"schema\" key: not a run record".into())),
        }
        let record: RunRecord = serde_json::from_value(value).map_err(|e| RecordRuleError(e.to_string()))?;
        record.validate()?;
        Ok(record)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A solved record with plausible values.
    pub(crate) fn solved_record() -> RunRecord {
        RunRecord {
            schema: SCHEMA.into(),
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
            primitives_hash: "fnv1a64:0000000000000000".into(),
            seed: 0,
            time_limit: 10.0,
            iteration_limit: None,
            stop_at_first_solution: false,
            outcome: RunOutcome::Solved,
            error: None,
            t_first: Some(1.5),
            cost_first: Some(12.0),
            cost_best: Some(11.0),
            trace: vec![(1.5, 12.0), (3.0, 11.0)],
            stats: Some(RunStats::default()),
            wall_time: 10.0,
            setup_time: Some(0.2),
            git_rev: "abc".into(),
            machine: Machine { cpu: "cpu".into(), cores: 2 },
            started_unix: 1_700_000_000,
            trajectory: Some("trajectories/x.json".into()),
        }
    }

    #[test]
    fn json_line_round_trips() {
        let r = solved_record();
        let line = r.to_json_line();
        assert!(!line.contains('\n'));
        assert!(line.starts_with("{\"schema\":\"dynoflux-run/1\""), "{line}");
        assert!(line.contains("\"trace\":[[1.5,12.0],[3.0,11.0]]"), "{line}");
        assert_eq!(RunRecord::from_json_line(&line).unwrap(), r);
    }

    #[test]
    fn records_without_the_stop_mode_load_as_anytime_runs() {
        let mut r = solved_record();
        r.stop_at_first_solution = true;
        assert!(r.validate().unwrap_err().0.contains("first solution"), "two solutions break the stop rule");
        (r.cost_best, r.trace) = (r.cost_first, vec![(1.5, 12.0)]);
        let line = r.to_json_line();
        assert!(line.contains("\"iteration_limit\":null,\"stop_at_first_solution\":true,"), "{line}");
        assert_eq!(RunRecord::from_json_line(&line).unwrap(), r);
        let old = solved_record().to_json_line().replace("\"stop_at_first_solution\":false,", "");
        assert!(!old.contains("stop_at_first_solution"), "{old}");
        let loaded = RunRecord::from_json_line(&old).unwrap();
        assert!(!loaded.stop_at_first_solution);
        assert_eq!(loaded, solved_record());
    }

    #[test]
    fn rules_reject_zero_costs_and_metrics_on_failures() {
        let mut r = solved_record();
        r.cost_best = Some(0.0);
        assert!(r.validate().unwrap_err().0.contains("> 0"));

        let mut r = solved_record();
        r.outcome = RunOutcome::NoSolution;
        assert!(r.validate().is_err(), "an unsolved run keeps empty metrics");

        let mut r = solved_record();
        r.outcome = RunOutcome::Error;
        (r.t_first, r.cost_first, r.cost_best, r.trajectory) = (None, None, None, None);
        assert!(r.validate().is_err(), "an error needs a message");
        r.error = Some("boom".into());
        r.validate().unwrap();

        let mut r = solved_record();
        r.run_id = "x".into();
        assert!(r.validate().is_err());
    }

    #[test]
    fn other_schema_versions_are_named() {
        let line = solved_record().to_json_line().replace("dynoflux-run/1", "dynoflux-run/9");
        let e = RunRecord::from_json_line(&line).unwrap_err();
        assert!(e.0.contains("\"dynoflux-run/9\" is not supported"), "{e}");
        let e = RunRecord::from_json_line("{\"a\": 1}").unwrap_err();
        assert!(e.0.contains("no \"schema\""), "{e}");
    }
}
