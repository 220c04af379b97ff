//! One run, in the process that makes it (`dynoflux-bench worker`).
//!
//! The worker reads a [`WorkerRequest`] (one JSON line on stdin), loads the
//! scenario and the primitives, checks that both still have the hashes they
//! had when the experiment was planned, makes the planner with the plan's
//! parameters, seeds `ChaCha8Rng::seed_from_u64(seed)`, runs `solve` under
//! the time and iteration limits (and, with `stop_at_first_solution`, until
//! its first solution), re-checks the first and the best solution
//! with the scenario checker, saves the best trajectory, and prints a
//! [`RunResult`] as one JSON line on stdout.
//!
//! Solutions found after the time limit (a planner overshooting it) do not
//! count: the harness measures success within the limit. With
//! `stop_at_first_solution`, only the first solution counts (a planner that
//! reports more before it stops does not change the record).
//!
//! A panic in the planner is not caught here: the process exits non-zero and
//! the parent records an error with the stderr tail, exactly as for any
//! other crash.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use dynoflux_planners::{CheckedSolution, MotionLibrary, Problem, Status, Termination};
use dynoflux_scenario::{Provenance, Scenario, Trajectory};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use serde::{Deserialize, Serialize};

use crate::matrix::RunPlan;
use crate::record::{RunOutcome, RunResult, run_stats};
use crate::registry;

/// What the parent sends a worker.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorkerRequest {
    /// The run.
    pub plan: RunPlan,
    /// Repository root (absolute).
    pub root: PathBuf,
    /// Output folder (absolute): the trajectory goes to `out_dir/plan.trajectory`.
    pub out_dir: PathBuf,
    /// Offer the test planners.
    pub test_planners: bool,
}

/// Makes the run of `request` in this process (see the module docs).
pub fn execute(request: &WorkerRequest) -> RunResult {
    let started = Instant::now();
    let plan = &request.plan;
    let since = |t: Instant| t.elapsed().as_secs_f64();
    let fail = |msg: String| RunResult::error(msg, since(started), None);

    let scenario_path = request.root.join(&plan.scenario_file);
    let scenario = match Scenario::load(&scenario_path) {
        Ok(s) => s,
        Err(e) => return fail(format!("cannot load the scenario: {e}")),
    };
    if scenario.source_hash() != plan.scenario_hash {
        return fail(format!(
            "{} changed since the experiment was planned (hash {} instead of {})",
            plan.scenario_file,
            scenario.source_hash(),
            plan.scenario_hash
        ));
    }
    let model = scenario.model();
    let library =
        match MotionLibrary::load(&request.root.join(&plan.primitives), model, Some(plan.primitive_count as usize)) {
            Ok(l) => l,
            Err(e) => return fail(format!("cannot load the primitives: {e}")),
        };
    if library.set.header.content_hash != plan.primitives_hash {
        return fail(format!(
            "{} changed since the experiment was planned (hash {} instead of {})",
            plan.primitives, library.set.header.content_hash, plan.primitives_hash
        ));
    }
    let mut planner = match registry::make(&plan.planner, request.test_planners) {
        Ok(p) => p,
        Err(e) => return fail(e.to_string()),
    };
    for (name, &value) in &plan.params {
        if let Err(e) = planner.set_param(name, value) {
            return fail(format!("parameter {name}: {e}"));
        }
    }
    let mut termination = Termination::time(Duration::from_secs_f64(plan.time_limit));
    if let Some(n) = plan.iteration_limit {
        termination = termination.or_iterations(n);
    }
    if plan.stop_at_first_solution {
        termination = termination.or_first_solution();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(plan.seed);
    let problem = Problem { scenario: &scenario, model, library: &library };
    let setup_time = Some(since(started));

    let solve_started = Instant::now();
    let outcome = planner.solve(&problem, &termination, &mut rng);
    let wall_time = since(solve_started);

    let stats = run_stats(outcome.stats());
    // With `stop_at_first_solution`, the run ends at its first solution:
    // anything a planner reports after it does not count either.
    let keep = if plan.stop_at_first_solution { 1 } else { usize::MAX };
    let within: Vec<&CheckedSolution> =
        outcome.solutions().iter().filter(|s| s.found_at() <= plan.time_limit).take(keep).collect();
    let trace: Vec<(f64, f64)> =
        outcome.trace().iter().copied().filter(|&(t, _)| t <= plan.time_limit).take(keep).collect();
    let base = RunResult {
        outcome: RunOutcome::NoSolution,
        error: None,
        t_first: None,
        cost_first: None,
        cost_best: None,
        trace: Vec::new(),
        stats: Some(stats),
        wall_time,
        setup_time,
    };
    let unsolved = match outcome.status() {
        Status::InvalidStart => Some(RunOutcome::InvalidStart),
        Status::InvalidGoal => Some(RunOutcome::InvalidGoal),
        Status::NoSolution => Some(RunOutcome::NoSolution),
        Status::Solved if within.is_empty() => Some(RunOutcome::NoSolution),
        Status::Solved => None,
    };
    if let Some(o) = unsolved {
        return RunResult { outcome: o, ..base };
    }
    // The planners report solutions cheapest last; take the cheapest anyway,
    // so that a record's best cost never exceeds its first.
    let first = within[0];
    let best = within.iter().copied().fold(first, |b, s| if s.cost() < b.cost() { s } else { b });
    let to_trajectory = |s: &CheckedSolution| trajectory_of(&scenario, s, plan);
    for (which, s) in [("first", first), ("best", best)] {
        let report = dynoflux_scenario::check(&scenario, &to_trajectory(s));
        if !report.is_valid() {
            let msg = format!(
                "the planner's {which} solution (cost {}) fails the checker: {}",
                s.cost(),
                report.failures().join(", ")
            );
            return RunResult { error: Some(msg), outcome: RunOutcome::Error, ..base };
        }
    }
    if !(first.cost() > 0.0 && best.cost() > 0.0) {
        let msg = format!("the planner reported a zero-length solution (cost {})", best.cost());
        return RunResult { error: Some(msg), outcome: RunOutcome::Error, ..base };
    }
    let file = request.out_dir.join(plan.trajectory_file());
    if let Err(e) = save(&file, &to_trajectory(best)) {
        return RunResult {
            error: Some(format!("cannot save the trajectory: {e}")),
            outcome: RunOutcome::Error,
            ..base
        };
    }
    RunResult {
        outcome: RunOutcome::Solved,
        t_first: Some(first.found_at()),
        cost_first: Some(first.cost()),
        cost_best: Some(best.cost()),
        trace,
        ..base
    }
}

fn trajectory_of(scenario: &Scenario, s: &CheckedSolution, plan: &RunPlan) -> Trajectory {
    let model = scenario.model();
    let mut t = Trajectory::new(
        scenario.robot(),
        s.states().chunks(model.nx()).map(<[f64]>::to_vec).collect(),
        s.controls().chunks(model.nu()).map(<[f64]>::to_vec).collect(),
    );
    t.dt = s.dt();
    t.cost = s.cost();
    let params: Vec<String> = plan.params.iter().map(|(n, v)| format!("{n}={v}")).collect();
    t.provenance = Provenance {
        planner: plan.config.clone(),
        seed: Some(plan.seed),
        scenario: plan.scenario.clone(),
        scenario_hash: plan.scenario_hash.clone(),
        notes: format!(
            "experiment {}, run {}, {} ({} primitives), found at {:.3} s; {}",
            plan.experiment,
            plan.run_id,
            plan.primitives,
            plan.primitive_count,
            s.found_at(),
            params.join(" ")
        ),
    };
    t
}

fn save(file: &Path, t: &Trajectory) -> Result<(), String> {
    if let Some(dir) = file.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    t.save(file).map_err(|e| e.to_string())
}
