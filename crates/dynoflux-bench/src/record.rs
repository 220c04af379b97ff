//! The run record, schema `dynoflux-run/1`: the shared definition of
//! `dynoflux-records` (the report reads the same types), re-exported here,
//! and the conversion of the planners' counters into the record's.
//!
//! docs/records.md documents every field. A record is checked
//! ([`RunRecord::validate`]) before it is written and when it is read, so a
//! records file never holds a record that breaks the schema's rules.

pub use dynoflux_records::{
    Machine, Provenance, RecordRuleError, RunOutcome, RunRecord, RunResult, RunSpec, RunStats, SCHEMA, TagValue,
    run_id, trajectory_file,
};

/// The record's counters of a planner's `dynoflux_planners::Stats` (same
/// names and units).
pub fn run_stats(s: &dynoflux_planners::Stats) -> RunStats {
    RunStats {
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

#[cfg(test)]
pub(crate) mod tests {
    use std::collections::BTreeMap;

    use super::*;

    /// A solved record with plausible values.
    pub(crate) fn solved_record() -> RunRecord {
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
            primitives_hash: "fnv1a64:0000000000000000".into(),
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
        let provenance = Provenance {
            git_rev: "abc".into(),
            machine: Machine { cpu: "cpu".into(), cores: 2 },
            started_unix: 1_700_000_000,
        };
        RunRecord { trajectory: Some("trajectories/x.json".into()), ..RunRecord::assemble(spec, result, provenance) }
    }

    #[test]
    fn the_counters_keep_their_names() {
        let stats = dynoflux_planners::Stats { iterations: 7, ddp_calls: 2, search_time: 1.5, ..Default::default() };
        let line = serde_json::to_string(&run_stats(&stats)).unwrap();
        assert!(line.contains("\"iterations\":7") && line.contains("\"ddp_calls\":2"), "{line}");
        assert!(line.contains("\"search_time\":1.5"), "{line}");
        assert!(solved_record().validate().is_ok());
    }
}
