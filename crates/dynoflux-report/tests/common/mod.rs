//! Records made in code for the tests: valid `dynoflux-run/1` records of the
//! shared schema, read back through the report's reader.

#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use dynoflux_records::{Machine, Provenance, RunOutcome, RunRecord, RunResult, RunSpec, RunStats, run_id};
use dynoflux_report::{Run, parse_records};

/// A solution of a run: t_1 [s], then the best cost after each improvement `(t [s], cost [s])`.
pub struct Solution {
    /// Time of the first solution [s].
    pub t_first: f64,
    /// `(t, best cost so far)`, the first entry at `t_first`.
    pub trace: Vec<(f64, f64)>,
}

/// A solved run's result: first solution at `t_first` with cost `trace[0].1`.
pub fn solved(trace: &[(f64, f64)]) -> Option<Solution> {
    Some(Solution { t_first: trace[0].0, trace: trace.to_vec() })
}

/// The record of one run of `planner` (config = planner) on `scenario` with `seed`.
pub fn record(scenario: &str, planner: &str, seed: u64, solution: Option<Solution>) -> RunRecord {
    let robot = scenario.split('/').next().unwrap_or("unicycle1");
    let spec = RunSpec {
        experiment: "made-in-test".into(),
        index: seed,
        run_id: run_id(scenario, planner, seed),
        scenario: scenario.into(),
        scenario_file: format!("scenarios/{scenario}.toml"),
        scenario_hash: "0000000000000000".into(),
        robot: robot.into(),
        planner: planner.into(),
        config: planner.into(),
        params: BTreeMap::from([("delta".to_owned(), 0.3)]),
        tags: BTreeMap::new(),
        primitives: format!("primitives/{robot}/random_1000.dfp"),
        primitive_count: 1000,
        primitives_hash: "fnv1a64w:0000000000000000".into(),
        seed,
        time_limit: 10.0,
        iteration_limit: None,
        stop_at_first_solution: false,
    };
    let stats = RunStats { iterations: 100 + seed, forward_nodes: 40, reverse_nodes: 2, ..Default::default() };
    let result = match solution {
        Some(s) => RunResult {
            outcome: RunOutcome::Solved,
            error: None,
            t_first: Some(s.t_first),
            cost_first: Some(s.trace[0].1),
            cost_best: Some(s.trace.last().unwrap().1),
            trace: s.trace,
            stats: Some(stats),
            wall_time: 10.0,
            setup_time: Some(0.5),
        },
        None => RunResult {
            outcome: RunOutcome::NoSolution,
            error: None,
            t_first: None,
            cost_first: None,
            cost_best: None,
            trace: Vec::new(),
            stats: Some(stats),
            wall_time: 10.0,
            setup_time: Some(0.5),
        },
    };
    let provenance = Provenance {
        git_rev: "abc1234".into(),
        machine: Machine { cpu: "test cpu".into(), cores: 2 },
        started_unix: 1_700_000_000,
    };
    let record = RunRecord::assemble(spec, result, provenance);
    record.validate().unwrap();
    record
}

/// The records as the report reads them (through its reader, from JSON lines).
pub fn runs(records: &[RunRecord]) -> Vec<Run> {
    let text: String = records.iter().map(|r| r.to_json_line() + "\n").collect();
    parse_records(&text, Path::new("made-in-test.jsonl"), Path::new("")).unwrap().0
}

/// A fresh folder `name` under the tests' temporary directory holding each
/// `(file name, records)` as a JSON Lines records file.
pub fn records_dir(name: &str, files: &[(&str, &[RunRecord])]) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (file, records) in files {
        let lines: String = records.iter().map(|r| r.to_json_line() + "\n").collect();
        std::fs::write(dir.join(file), lines).unwrap();
    }
    dir
}
