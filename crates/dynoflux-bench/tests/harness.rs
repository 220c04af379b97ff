//! End-to-end tests of the harness: the `dynoflux-bench` binary with its
//! built-in test planners (`--test-planners`) on tiny scenarios written
//! here, with iteration limits. Each test gets its own temporary repository
//! root with two straight-line unicycle1 scenarios and a 20-primitive set.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use dynoflux_bench::store::{ReadMode, read_records};
use dynoflux_bench::{RunOutcome, RunRecord};
use dynoflux_dynamics::RobotKind;
use dynoflux_primitives::generator::{RandomParams, generate_random_set};
use dynoflux_primitives::set::{GeneratorKind, set_path};
use dynoflux_scenario::{Scenario, Trajectory, check};

const EXE: &str = env!("CARGO_BIN_EXE_dynoflux-bench");

/// A straight drive along +x of `length` metres in an empty world.
fn line_scenario(name: &str, length: f64) -> String {
    format!(
        "name = \"test/{name}\"\ndescription = \"drive straight\"\nrobot = \"unicycle1\"\n\
         start = [1.0, 1.0, 0.0]\ngoal = [{}, 1.0, 0.0]\n[world]\nmin = [0.0, 0.0]\nmax = [6.0, 2.0]\n",
        1.0 + length
    )
}

/// Two scenarios, a 20-primitive set, and the `tiny` profile.
const TINY: &str = "name = \"tiny\"\nscenarios = [\"scenarios/test/*.toml\"]\n\
                    planners = [\"test-forward\", \"test-none\"]\nruns = 2\ntime_limit = 30.0\n\
                    iteration_limit = 400\njobs = 2\n[primitives]\ncount = 20\n";

struct Fixture {
    root: PathBuf,
}

impl Fixture {
    fn new(name: &str) -> Fixture {
        let root = std::env::temp_dir().join(format!("dynoflux-bench-it-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(root.join("scenarios/test")).unwrap();
        std::fs::write(root.join("scenarios/test/line_a.toml"), line_scenario("line_a", 2.0)).unwrap();
        std::fs::write(root.join("scenarios/test/line_b.toml"), line_scenario("line_b", 1.0)).unwrap();
        let robot = RobotKind::Unicycle1;
        let model = robot.model();
        let set = generate_random_set(&*model, &RandomParams::for_robot(robot), 7, 20).unwrap();
        set.save_atomic(&set_path(&root.join("primitives"), robot, GeneratorKind::Random, 20)).unwrap();
        Fixture { root }
    }

    fn write(&self, rel: &str, text: &str) -> PathBuf {
        let p = self.root.join(rel);
        std::fs::write(&p, text).unwrap();
        p
    }

    /// Runs `dynoflux-bench <args> --root <root> --test-planners`.
    fn bench(&self, args: &[&str]) -> Output {
        Command::new(EXE)
            .args(args)
            .arg("--root")
            .arg(&self.root)
            .args(["--test-planners", "--no-progress-bar"])
            .output()
            .unwrap()
    }

    fn bench_ok(&self, args: &[&str]) -> String {
        let out = self.bench(args);
        assert!(
            out.status.success(),
            "dynoflux-bench {args:?} failed: {}\n{}",
            String::from_utf8_lossy(&out.stderr),
            String::from_utf8_lossy(&out.stdout)
        );
        String::from_utf8(out.stdout).unwrap()
    }

    fn records(&self, rel: &str) -> Vec<RunRecord> {
        read_records(&self.root.join(rel), ReadMode::Tolerant).unwrap().records
    }
}

impl Drop for Fixture {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.root);
    }
}

fn ids(records: &[RunRecord]) -> BTreeSet<String> {
    records.iter().map(|r| r.spec.run_id.clone()).collect()
}

fn costs(records: &[RunRecord]) -> BTreeMap<String, (RunOutcome, Option<f64>, Option<f64>)> {
    records
        .iter()
        .map(|r| (r.spec.run_id.clone(), (r.result.outcome, r.result.cost_first, r.result.cost_best)))
        .collect()
}

#[test]
fn a_tiny_matrix_runs_end_to_end() {
    let fx = Fixture::new("tiny");
    let profile = fx.write("tiny.toml", TINY);
    let stdout = fx.bench_ok(&["run", "--profile", profile.to_str().unwrap()]);
    let records = fx.records("results/tiny/records.jsonl");
    assert_eq!(records.len(), 8, "2 scenarios x 2 planners x 2 seeds");
    assert_eq!(ids(&records).len(), 8, "no duplicates");
    for r in &records {
        r.validate().unwrap();
        assert_eq!(r.spec.experiment, "tiny");
        assert_eq!(r.spec.run_id, format!("{}|{}|{}", r.spec.scenario, r.spec.config, r.spec.seed));
        assert_eq!((r.spec.primitive_count, r.spec.primitives.as_str()), (20, "primitives/unicycle1/random_20.dfp"));
        assert_eq!(r.spec.params.get("speed"), Some(&1.0));
        assert_eq!(r.spec.iteration_limit, Some(400));
        match r.spec.planner.as_str() {
            "test-forward" => {
                assert_eq!(r.result.outcome, RunOutcome::Solved, "{r:?}");
                assert!(
                    r.result.cost_best.unwrap() < r.result.cost_first.unwrap(),
                    "the second solution drops the wait"
                );
                assert_eq!(r.result.trace.len(), 2);
                let path = fx.root.join("results/tiny").join(r.trajectory.as_ref().unwrap());
                let traj = Trajectory::load(&path).unwrap();
                assert!((traj.cost - r.result.cost_best.unwrap()).abs() < 1e-12);
                let scenario = Scenario::load(&fx.root.join(&r.spec.scenario_file)).unwrap();
                assert!(check(&scenario, &traj).is_valid(), "the saved trajectory passes the checker");
                assert_eq!(traj.provenance.seed, Some(r.spec.seed));
            }
            "test-none" => {
                assert_eq!(r.result.outcome, RunOutcome::NoSolution);
                assert_eq!(
                    (r.result.t_first, r.result.cost_first, r.result.cost_best, &r.trajectory),
                    (None, None, None, &None)
                );
                assert_eq!(r.result.stats.as_ref().unwrap().iterations, 400, "stopped by the iteration limit");
            }
            other => panic!("unexpected planner {other}"),
        }
    }
    // The summary has one row per instance, the solving planner in bold.
    for name in ["test/line_a", "test/line_b"] {
        let row = stdout.lines().find(|l| l.starts_with(&format!("| {name} "))).unwrap_or_else(|| panic!("{stdout}"));
        assert!(row.contains("**2/2**"), "{row}");
        assert!(row.contains("0/2"), "{row}");
    }
    assert!(stdout.lines().next().unwrap().contains("test-forward sr"), "{stdout}");

    // Same seeds, same results: a second experiment reproduces every cost.
    fx.bench_ok(&["run", "--profile", profile.to_str().unwrap(), "--experiment", "tiny2", "--no-summary"]);
    assert_eq!(
        costs(&fx.records("results/tiny2/records.jsonl")).values().collect::<Vec<_>>(),
        costs(&records).values().collect::<Vec<_>>()
    );
}

#[test]
fn resuming_completes_the_matrix_without_duplicates() {
    let fx = Fixture::new("resume");
    let profile = fx.write("tiny.toml", TINY);
    let p = profile.to_str().unwrap();
    // A first invocation with one seed, then the full matrix: only the rest runs.
    fx.bench_ok(&["run", "--profile", p, "--runs", "1", "--no-summary"]);
    let first = fx.records("results/tiny/records.jsonl");
    assert_eq!(first.len(), 4);
    let out = fx.bench(&["run", "--profile", p, "--no-summary"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("4 already recorded"));
    let all = fx.records("results/tiny/records.jsonl");
    assert_eq!((all.len(), ids(&all).len()), (8, 8));
    assert_eq!(&all[..4], &first[..], "recorded runs are kept as they were");

    // An interrupted write: the last line is cut. The next run repairs the
    // file (keeping a backup), makes the lost run again and nothing else.
    let path = fx.root.join("results/tiny/records.jsonl");
    let text = std::fs::read_to_string(&path).unwrap();
    let cut = text.len() - text.lines().last().unwrap().len() / 2 - 1;
    std::fs::write(&path, &text[..cut]).unwrap();
    let out = fx.bench(&["run", "--profile", p, "--no-summary"]);
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("dropped an incomplete last line") && stderr.contains("repaired"), "{stderr}");
    assert!(stderr.contains("1 to run"), "{stderr}");
    assert!(fx.root.join("results/tiny/records.jsonl.bak").exists());
    let repaired = fx.records("results/tiny/records.jsonl");
    assert_eq!((repaired.len(), ids(&repaired)), (8, ids(&all)));
    assert_eq!(costs(&repaired), costs(&all));

    // A bad line in the middle is not an interruption: it is rejected, naming the line.
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines[2] = "{\"schema\": \"dynoflux-run/1\", \"broken\": true}";
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let out = fx.bench(&["run", "--profile", p, "--no-summary"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("records.jsonl:3:"), "{out:?}");

    // Other settings in the same records file are refused, not mixed.
    std::fs::write(&path, text).unwrap();
    let out = fx.bench(&["run", "--profile", p, "--time-limit", "5", "--no-summary"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("time limit"), "{out:?}");
    let changed = fx.write("changed.toml", &format!("{TINY}[params]\nspeed = 0.5\n"));
    let out = fx.bench(&["run", "--profile", changed.to_str().unwrap(), "--no-summary"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("other parameter values"), "{out:?}");
}

#[test]
fn stopping_at_the_first_solution_ends_each_run_there() {
    let fx = Fixture::new("first");
    let profile = fx.write("tiny.toml", TINY);
    let p = profile.to_str().unwrap();
    // The same matrix twice: anytime, then stopped at the first solution.
    fx.bench_ok(&["run", "--profile", p, "--experiment", "anytime", "--no-summary"]);
    let stdout = fx.bench_ok(&["run", "--profile", p, "--stop-at-first-solution"]);
    let anytime: BTreeMap<String, RunRecord> =
        fx.records("results/anytime/records.jsonl").into_iter().map(|r| (r.spec.run_id.clone(), r)).collect();
    let first = fx.records("results/tiny/records.jsonl");
    assert_eq!((first.len(), anytime.len()), (8, 8));
    for r in &first {
        let a = &anytime[&r.spec.run_id];
        assert!(r.spec.stop_at_first_solution && !a.spec.stop_at_first_solution, "{r:?}");
        let (iters, anytime_iters) =
            (r.result.stats.as_ref().unwrap().iterations, a.result.stats.as_ref().unwrap().iterations);
        match r.spec.planner.as_str() {
            "test-forward" => {
                assert_eq!(r.result.outcome, RunOutcome::Solved);
                assert_eq!((a.result.trace.len(), r.result.trace.len()), (2, 1), "no second solution: {r:?}");
                assert_eq!(r.result.cost_best, r.result.cost_first);
                assert_eq!(r.result.cost_first, a.result.cost_first, "the same first solution");
                assert!(iters < anytime_iters && iters < 400, "{iters} vs {anytime_iters}");
            }
            "test-none" => {
                assert_eq!(r.result.outcome, RunOutcome::NoSolution);
                assert_eq!((iters, anytime_iters), (400, 400), "no solution: the limits end the run");
            }
            other => panic!("unexpected planner {other}"),
        }
    }
    assert!(stdout.contains("all runs stopped at their first solution"), "{stdout}");

    // The profile key does the same (the records match the flag's) ...
    let keyed = fx.write("keyed.toml", &TINY.replace("jobs = 2\n", "jobs = 2\nstop_at_first_solution = true\n"));
    fx.bench_ok(&["run", "--profile", keyed.to_str().unwrap(), "--experiment", "keyed", "--no-summary"]);
    assert_eq!(costs(&fx.records("results/keyed/records.jsonl")), costs(&first));
    assert!(fx.records("results/keyed/records.jsonl").iter().all(|r| r.spec.stop_at_first_solution));

    // ... and resuming in the other mode is refused like another time limit, not mixed.
    let out = fx.bench(&["run", "--profile", p, "--no-summary"]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("stop_at_first_solution = true, this invocation asks for false"), "{stderr}");
    let out = fx.bench(&["run", "--profile", p, "--experiment", "anytime", "--stop-at-first-solution"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("stop_at_first_solution = false"), "{out:?}");
    assert_eq!(fx.records("results/tiny/records.jsonl").len(), 8, "nothing was appended");
}

#[test]
fn a_killed_experiment_resumes_without_duplicates() {
    let fx = Fixture::new("kill");
    // test-none with only a time limit runs for the whole 0.4 s: 8 runs on one
    // worker take about 3 s, so the kill lands mid-experiment.
    let profile = fx.write("slow.toml", &TINY.replace("iteration_limit = 400\n", "").replace("30.0", "0.4"));
    let p = profile.to_str().unwrap();
    let records = fx.root.join("results/tiny/records.jsonl");
    let mut parent = Command::new(EXE)
        .args(["run", "--profile", p, "--jobs", "1", "--no-summary", "--quiet", "--test-planners", "--root"])
        .arg(&fx.root)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait (bounded) for the first record, then kill -9 the parent.
    for _ in 0..3000 {
        if std::fs::read_to_string(&records).is_ok_and(|t| !t.is_empty()) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    parent.kill().unwrap();
    parent.wait().unwrap();
    let partial = fx.records("results/tiny/records.jsonl");
    assert!(!partial.is_empty());
    fx.bench_ok(&["run", "--profile", p, "--no-summary"]);
    let all = fx.records("results/tiny/records.jsonl");
    assert_eq!((all.len(), ids(&all).len()), (8, 8), "complete and without duplicates");
    assert_eq!(&all[..partial.len()], &partial[..]);
}

#[test]
fn a_panicking_or_hanging_planner_is_an_error_and_the_rest_complete() {
    let fx = Fixture::new("panic");
    let profile = fx.write(
        "panic.toml",
        &TINY
            .replace("[\"test-forward\", \"test-none\"]", "[\"test-forward\", \"test-panic\", \"test-hang\"]")
            .replace("time_limit = 30.0", "time_limit = 0.3")
            .replace("runs = 2", "runs = 1"),
    );
    // The grace must cover a debug worker's start-up on a loaded machine, or
    // the panicking run is killed before it panics (seen with 0.5 s).
    let stdout = fx.bench_ok(&["run", "--profile", profile.to_str().unwrap(), "--grace", "5", "--long"]);
    let records = fx.records("results/tiny/records.jsonl");
    assert_eq!(records.len(), 6);
    for r in &records {
        match r.spec.planner.as_str() {
            "test-forward" => assert_eq!(r.result.outcome, RunOutcome::Solved),
            "test-panic" => {
                assert_eq!(r.result.outcome, RunOutcome::Error);
                let e = r.result.error.as_deref().unwrap();
                assert!(e.contains("worker exited") && e.contains("deliberate panic"), "{e}");
                assert_eq!((r.result.stats.as_ref(), r.result.cost_best), (None, None));
            }
            "test-hang" => {
                assert_eq!(r.result.outcome, RunOutcome::Error);
                assert!(r.result.error.as_deref().unwrap().contains("killed after"), "{r:?}");
            }
            other => panic!("unexpected planner {other}"),
        }
    }
    // The long summary counts the errors as failed runs.
    let row = stdout.lines().find(|l| l.starts_with("| test/line_a ") && l.contains("test-panic")).unwrap();
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    assert_eq!(&cells[3..6], &["1", "0", "1"], "{row}");
}

#[test]
fn the_union_of_shards_equals_the_unsharded_matrix() {
    let fx = Fixture::new("shard");
    let profile = fx.write("tiny.toml", TINY);
    let p = profile.to_str().unwrap();
    fx.bench_ok(&["run", "--profile", p, "--experiment", "whole", "--no-summary"]);
    let whole = fx.records("results/whole/records.jsonl");
    let mut shard_files = Vec::new();
    let mut seen = BTreeSet::new();
    for k in 1..=3 {
        let shard = format!("{k}/3");
        fx.bench_ok(&["run", "--profile", p, "--shard", &shard, "--no-summary"]);
        let file = format!("results/tiny/records-shard{k}of3.jsonl");
        let part = fx.records(&file);
        for r in &part {
            assert_eq!(r.spec.index % 3, k - 1, "shard {k} runs every third run");
            assert!(seen.insert(r.spec.run_id.clone()), "shards are disjoint");
        }
        shard_files.push(fx.root.join(file));
    }
    let merged = fx.root.join("results/tiny/records.jsonl");
    let out = Command::new(EXE).arg("merge").args(&shard_files).arg("-o").arg(&merged).output().unwrap();
    assert!(out.status.success(), "{out:?}");
    let merged = fx.records("results/tiny/records.jsonl");
    assert_eq!(merged.iter().map(|r| r.spec.index).collect::<Vec<_>>(), (0..8).collect::<Vec<_>>(), "matrix order");
    assert_eq!(costs(&merged), costs(&whole));
    for r in merged.iter().filter(|r| r.solved()) {
        assert!(fx.root.join("results/tiny").join(r.trajectory.as_ref().unwrap()).is_file());
    }
}

#[test]
fn a_sweep_tags_every_record_with_its_grid_point() {
    let fx = Fixture::new("sweep");
    let sweep = fx.write(
        "sweep.toml",
        "name = \"sw\"\nscenarios = [\"test/line_a\"]\nplanners = [\"test-forward\"]\nruns = 1\n\
         time_limit = 30.0\niteration_limit = 400\n[grid]\nspeed = [0.5, 1.0]\nprimitive_count = [10, 20]\n",
    );
    let stdout = fx.bench_ok(&["sweep", sweep.to_str().unwrap()]);
    let records = fx.records("results/sw/records.jsonl");
    assert_eq!(records.len(), 4);
    let labels: BTreeSet<&str> = records.iter().map(|r| r.spec.config.as_str()).collect();
    assert!(labels.contains("test-forward[primitive_count=10,speed=0.5]"), "{labels:?}");
    for r in &records {
        let speed = r.spec.tags["speed"].to_string().parse::<f64>().unwrap();
        assert_eq!(r.spec.params["speed"], speed);
        assert_eq!(r.spec.tags["primitive_count"].to_string(), r.spec.primitive_count.to_string());
        assert_eq!(r.result.outcome, RunOutcome::Solved);
    }
    let hashes: BTreeSet<&str> = records.iter().map(|r| r.spec.primitives_hash.as_str()).collect();
    assert_eq!(hashes.len(), 2, "10 and 20 primitives are different sets");
    // Driving at half speed takes about twice as long.
    let cost = |label: &str| records.iter().find(|r| r.spec.config == label).unwrap().result.cost_best.unwrap();
    assert!(
        cost("test-forward[primitive_count=20,speed=0.5]") > 1.8 * cost("test-forward[primitive_count=20,speed=1]")
    );
    assert!(stdout.contains("| test/line_a "), "{stdout}");

    // A sweep over a parameter a planner does not have is refused up front.
    let bad = fx.write("bad.toml", &std::fs::read_to_string(&sweep).unwrap().replace("speed =", "sped ="));
    let out = fx.bench(&["sweep", bad.to_str().unwrap()]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("grid.sped") && stderr.contains("no parameter `sped`"), "{stderr}");
}

#[test]
fn witnesses_keep_the_cheapest_checked_solution() {
    let fx = Fixture::new("witness");
    // A slow experiment first, then a fast one: the witness improves once.
    let slow = fx.write(
        "slow.toml",
        &(TINY
            .replace("name = \"tiny\"", "name = \"slow\"")
            .replace("planners = [\"test-forward\", \"test-none\"]\n", "")
            + "[[configs]]\nplanner = \"test-forward\"\nparams = { speed = 0.5 }\n"),
    );
    fx.bench_ok(&["run", "--profile", slow.to_str().unwrap(), "--no-summary"]);
    let slow_records = fx.root.join("results/slow/records.jsonl");
    let witnesses = |files: &[&Path]| {
        let out = Command::new(EXE).arg("witnesses").args(files).arg("--root").arg(&fx.root).output().unwrap();
        assert!(out.status.success(), "{out:?}");
        String::from_utf8(out.stdout).unwrap()
    };
    let out = witnesses(&[&slow_records]);
    assert!(out.contains("wrote"), "{out}");
    let witness = fx.root.join("scenarios/test/line_a.witness.json");
    let slow_cost = Trajectory::load(&witness).unwrap().cost;

    let tiny = fx.write("tiny.toml", TINY);
    fx.bench_ok(&["run", "--profile", tiny.to_str().unwrap(), "--no-summary"]);
    let fast_records = fx.root.join("results/tiny/records.jsonl");
    let best_fast = fx
        .records("results/tiny/records.jsonl")
        .iter()
        .filter(|r| r.spec.scenario == "test/line_a")
        .filter_map(|r| r.result.cost_best)
        .fold(f64::INFINITY, f64::min);
    assert!(best_fast < slow_cost);

    // Calibration: line_a's paper cost near ours, line_b's far off.
    let a = fx.root.join("scenarios/test/line_a.toml");
    let text =
        std::fs::read_to_string(&a).unwrap().replace("[world]", &format!("paper_cost = {}\n[world]", best_fast * 1.1));
    std::fs::write(&a, text).unwrap();
    let b = fx.root.join("scenarios/test/line_b.toml");
    let text = std::fs::read_to_string(&b).unwrap().replace("[world]", "paper_cost = 100.0\n[world]");
    std::fs::write(&b, text).unwrap();

    let out = witnesses(&[&slow_records, &fast_records]);
    let scenario = Scenario::load(&a).unwrap();
    let w = Trajectory::load(&witness).unwrap();
    assert_eq!(w.cost, best_fast, "replaced by the cheaper solution");
    assert!(check(&scenario, &w).is_valid());
    let row_a = out.lines().find(|l| l.starts_with("| test/line_a ")).unwrap();
    let row_b = out.lines().find(|l| l.starts_with("| test/line_b ")).unwrap();
    assert!(row_a.contains("| 0.91 |") && row_a.contains("updated"), "{row_a}");
    assert!(row_b.contains("OUTSIDE"), "{row_b}");

    // Nothing cheaper: the witness is kept.
    let out = witnesses(&[&fast_records]);
    assert!(!out.contains("wrote"), "{out}");
    assert!(out.lines().find(|l| l.starts_with("| test/line_a ")).unwrap().contains("kept"));
}
