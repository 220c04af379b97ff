//! Speed of the record pipeline: parsing records (what resuming, merging and
//! the summary read) and aggregating them into the summary table, on a
//! synthetic experiment of 25 instances x 4 planners x 20 runs (the paper's
//! 2000 runs) plus a sweep-sized 10 000.

use std::collections::BTreeMap;

use criterion::{Criterion, criterion_group, criterion_main};
use dynoflux_bench::record::{Machine, Provenance, RunOutcome, RunRecord, RunResult, RunSpec, RunStats, run_id};
use dynoflux_bench::summary::summarize;

fn records(scenarios: usize, planners: usize, seeds: u64) -> Vec<RunRecord> {
    let mut out = Vec::new();
    for seed in 0..seeds {
        for s in 0..scenarios {
            for p in 0..planners {
                let (scenario, config) = (format!("robot/env{s}"), format!("planner{p}"));
                let solved = !(seed + s as u64 + p as u64).is_multiple_of(3);
                let c = 10.0 + (seed as f64 * 0.37 + s as f64) % 5.0;
                let spec = RunSpec {
                    experiment: "bench".into(),
                    index: out.len() as u64,
                    run_id: run_id(&scenario, &config, seed),
                    scenario_file: format!("scenarios/{scenario}.toml"),
                    scenario,
                    scenario_hash: "0123456789abcdef".into(),
                    robot: "unicycle1".into(),
                    planner: config.clone(),
                    config,
                    params: BTreeMap::from([("delta".to_owned(), 0.3), ("lambda".to_owned(), 0.2)]),
                    tags: BTreeMap::new(),
                    primitives: "primitives/unicycle1/random_1000.dfp".into(),
                    primitive_count: 1000,
                    primitives_hash: "fnv1a64:0000000000000000".into(),
                    seed,
                    time_limit: 180.0,
                    iteration_limit: None,
                    stop_at_first_solution: false,
                };
                let result = RunResult {
                    outcome: if solved { RunOutcome::Solved } else { RunOutcome::NoSolution },
                    error: None,
                    t_first: solved.then_some(1.0 + seed as f64 * 0.1),
                    cost_first: solved.then_some(c + 1.0),
                    cost_best: solved.then_some(c),
                    trace: if solved { vec![(1.0, c + 1.0), (5.0, c)] } else { Vec::new() },
                    stats: Some(RunStats::default()),
                    wall_time: 180.0,
                    setup_time: Some(0.3),
                };
                let provenance = Provenance {
                    git_rev: "abc".into(),
                    machine: Machine { cpu: "cpu".into(), cores: 2 },
                    started_unix: 1_700_000_000,
                };
                out.push(RunRecord::assemble(spec, result, provenance));
            }
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    let paper = records(25, 4, 20);
    let lines: Vec<String> = paper.iter().map(RunRecord::to_json_line).collect();
    c.bench_function("parse 2000 records", |b| {
        b.iter(|| lines.iter().map(|l| RunRecord::from_json_line(l).unwrap().spec.seed).sum::<u64>())
    });
    c.bench_function("summarize 2000 records", |b| b.iter(|| summarize(&paper).markdown().len()));
    let sweep = records(25, 20, 20);
    c.bench_function("summarize 10000 records", |b| b.iter(|| summarize(&sweep).long_markdown().len()));
}

criterion_group!(benches, bench);
criterion_main!(benches);
