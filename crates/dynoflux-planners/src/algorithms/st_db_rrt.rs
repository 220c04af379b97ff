//! ST-Db-RRT (planners.md section 3.2): bidirectional space-time Db-RRT with
//! ST-RRT* sampling and goal-region expansion, RAND expansion, BEST
//! connection, DDP repair of the discontinuity-bounded path, and anytime
//! improvement with tightened time bounds.
//!
//! One iteration: draw a conditional sample `(q, t)`; Expand the current
//! tree towards it with RAND; if a node was added, Connect the other tree
//! towards it with BEST; if the other tree then has a time-consistent node
//! within `delta` of it, assemble the path (start tree branch, the gap, goal
//! tree branch), repair it with the DDP on the fixed grid and keep it if the
//! checker accepts it; unless the run stops at the first solution, the new
//! solution is then time-scaled (`repair::shorten`: the same path on a 10 %
//! shorter grid, repaired and checked, repeated while it succeeds, none
//! started after the time limit). The trees alternate every iteration. Goal
//! roots (the goal state at grid times in the current window, free at that
//! time) are added at the start, whenever the window grows, and after each
//! solution (then below its arrival time, so that cheaper solutions can be
//! found).
//!
//! A batch is `b` = 12 000 samples, ten times the paper's 1200 (the other
//! planners keep 1200). Our iterations are fast, and with 1200 the window
//! reached the 300 s horizon within a few seconds of wall time while the
//! solutions of the suite arrive within 2 to 60 s: the trees met at arrival
//! times of 100 s and more, and the DDP could not repair such long guesses
//! through traffic. Measured on the 25 instances (5 seeds, 20 s):
//! sr = 1 on 24 instead of 20 of them (the unicycle2 lane switch 2/5 to 5/5,
//! the rotor's small and double ceilings 1/5 and 2/5 to 5/5, its elevator
//! 2/5 to 3/5), with the median t_1 still below the paper's on every
//! instance; first solutions on easy instances come later (0.02 to 0.2 s
//! on the empty worlds). docs/results.md has the table.
//!
//! The window stops growing at `horizon` (300 s by default). The gap between
//! the trees is filled by interpolation over the steps between the two
//! nodes' times, so without a cap a run that finds nothing for a while
//! connects nodes millions of steps apart and hands that guess to the DDP:
//! under load such runs overran their time limit by 20 s and more.

use std::collections::HashSet;
use std::time::Instant;

use dynoflux_dynamics::random::uniform;
use rand_chacha::ChaCha8Rng;

use crate::outcome::{Outcome, Stats, Status};
use crate::params::{
    BATCH, CONNECT_STEPS, DDP_MAX_ITER, GOAL_ROOTS, HORIZON, LAMBDA, ParamError, ParamSpec, ParamValues, RANGE_FACTOR,
};
use crate::planner::{Planner, Problem};
use crate::termination::Termination;
use crate::toolbox::expand::{ExpandContext, Policy, connect, expand};
use crate::toolbox::repair::{ShortenBudget, assemble, repair, shorten};
use crate::toolbox::sampler::TimeWindow;
use crate::toolbox::tree::{Edge, NodeId, SpaceTimeMetric, SpaceTimeTree, TreeDirection};

/// The parameters of ST-Db-RRT and their defaults (the paper's study).
pub const ST_DB_RRT_PARAMS: &[ParamSpec] = &[
    ParamSpec {
        name: "delta",
        unit: "model distance",
        default: 0.3,
        min: 0.01,
        max: 5.0,
        integer: false,
        doc: "discontinuity bound of a primitive jump",
    },
    LAMBDA,
    ParamSpec {
        default: 12000.0,
        doc: "samples per goal-region batch b (10 times the paper's 1200, measured: see the module docs)",
        ..BATCH
    },
    RANGE_FACTOR,
    ParamSpec {
        name: "max_tries",
        unit: "primitives",
        default: 16.0,
        min: 1.0,
        max: 1e5,
        integer: true,
        doc: "primitives tried per neighbour in one expansion",
    },
    CONNECT_STEPS,
    GOAL_ROOTS,
    DDP_MAX_ITER,
    HORIZON,
    ParamSpec {
        name: "shorten_rounds",
        unit: "repairs",
        default: 20.0,
        min: 0.0,
        max: 100.0,
        integer: true,
        doc: "time-scaling repairs (10 % shorter each) after a new solution",
    },
];

/// The ST-Db-RRT planner.
#[derive(Clone, Debug)]
pub struct StDbRrt {
    params: ParamValues,
}

impl Default for StDbRrt {
    fn default() -> Self {
        Self { params: ParamValues::defaults("st-db-rrt", ST_DB_RRT_PARAMS) }
    }
}

/// Adds goal roots at `n` uniformly random grid times in `[lo, hi]` [s],
/// skipping times at which the goal is occupied.
pub(crate) fn add_goal_roots(
    problem: &Problem<'_>,
    tree: &mut SpaceTimeTree,
    lo: f64,
    hi: f64,
    n: usize,
    rng: &mut ChaCha8Rng,
) {
    let dt = problem.model.dt();
    for _ in 0..n {
        let t = uniform(rng, lo, hi);
        let step = (t / dt).ceil() as i64;
        if problem.world().is_free(problem.model, problem.goal(), step as f64 * dt) {
            let _ = tree.add(problem.goal(), step, None, Edge::Root);
        }
    }
}

/// `InvalidStart` / `InvalidGoal` if the problem is not plannable.
pub(crate) fn precheck(problem: &Problem<'_>) -> Option<Status> {
    let m = problem.model;
    if !problem.world().is_free(m, problem.start(), 0.0) || m.state_violation(problem.start()) > 0.0 {
        return Some(Status::InvalidStart);
    }
    if !problem.world().in_bounds(problem.goal()) || m.state_violation(problem.goal()) > 0.0 {
        return Some(Status::InvalidGoal);
    }
    None
}

impl Planner for StDbRrt {
    fn name(&self) -> &'static str {
        "st-db-rrt"
    }

    fn params(&self) -> &ParamValues {
        &self.params
    }

    fn set_param(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        self.params.set(name, value)
    }

    fn solve(&self, problem: &Problem<'_>, termination: &Termination, rng: &mut ChaCha8Rng) -> Outcome {
        let started = Instant::now();
        let mut stats = Stats::default();
        if let Some(status) = precheck(problem) {
            return Outcome::empty(status, stats);
        }
        let p = &self.params;
        let (delta, lambda) = (p.get("delta"), p.get("lambda"));
        let model = problem.model;
        let dt = model.dt();
        let world = problem.world();
        let (lo, hi) = (world.min(), world.max());
        let metric = SpaceTimeMetric::new(model, lambda, true);
        let mut fwd = SpaceTimeTree::new(TreeDirection::Forward, metric.clone(), model);
        let mut rev = SpaceTimeTree::new(TreeDirection::Reverse, metric, model);
        let _ = fwd.add(problem.start(), 0, None, Edge::Root);
        let mut window =
            TimeWindow::new(model, problem.start(), problem.goal(), p.get("batch") as u64, p.get("range_factor"))
                .with_horizon(p.get("horizon"));
        let n_roots = p.get("goal_roots") as usize;
        add_goal_roots(problem, &mut rev, window.lower, window.upper, n_roots, rng);

        let mut outcome = Outcome::empty(Status::NoSolution, Stats::default());
        let mut best_steps: Option<i64> = None;
        let mut tried: HashSet<(NodeId, NodeId)> = HashSet::new();
        let mut iterations = 0u64;
        while !termination.should_stop(started, iterations, outcome.solutions.len()) {
            iterations += 1;
            let before = window.upper;
            let Some(sample) = window.sample(model, rng, lo, hi, problem.start(), problem.goal(), 100) else {
                continue;
            };
            if window.upper > before {
                add_goal_roots(problem, &mut rev, before, window.upper, n_roots, rng);
            }
            let step = (sample.t / dt).round() as i64;
            let ctx = ExpandContext {
                model,
                world,
                reverse_world: world,
                library: problem.library,
                delta,
                max_tries: p.get("max_tries") as usize,
                start: problem.start(),
                goal: problem.goal(),
                best_steps,
            };
            let forward_first = iterations % 2 == 1;
            let (a, b) = if forward_first { (&mut fwd, &mut rev) } else { (&mut rev, &mut fwd) };
            if a.is_empty() || b.is_empty() {
                continue;
            }
            let Some(new) = expand(a, &ctx, &sample.q, step, Policy::Rand, rng, &mut stats) else { continue };
            let (tq, ts) = (a.q(new).to_vec(), a.step(new));
            connect(b, &ctx, &tq, ts, Policy::Best, p.get("connect_steps") as usize, rng, &mut stats);
            let mut near = Vec::new();
            b.nearest_consistent(model, &tq, ts, 1, &mut near);
            let Some(&other) = near.first() else { continue };
            if model.distance(b.q(other), &tq) > delta {
                continue;
            }
            let (fi, ri) = if forward_first { (new, other) } else { (other, new) };
            let arrival = rev.root_step(ri);
            if best_steps.is_some_and(|bs| arrival >= bs) || !tried.insert((fi, ri)) {
                continue;
            }
            let guess = assemble(model, problem.library, &fwd, fi, &rev, ri);
            let max_iter = p.get("ddp_max_iter") as usize;
            if let Some(sol) = repair(problem.scenario, model, &guess, max_iter, started, &mut stats)
                && best_steps.is_none_or(|bs| ((sol.cost / dt).round() as i64) < bs)
            {
                let mut found = vec![sol];
                if !termination.stops_at_first_solution() {
                    let budget = ShortenBudget {
                        ddp_max_iter: max_iter,
                        max_rounds: p.get("shorten_rounds") as usize,
                        termination,
                    };
                    found.extend(shorten(problem.scenario, model, &found[0], &budget, started, &mut stats));
                }
                for sol in found {
                    best_steps = Some((sol.cost / dt).round() as i64);
                    window.tighten(sol.cost);
                    // Goal roots that could improve on the new best arrival time.
                    add_goal_roots(problem, &mut rev, window.lower, sol.cost, n_roots, rng);
                    outcome.trace.push((sol.found_at, sol.cost));
                    outcome.solutions.push(sol);
                }
            }
        }
        outcome.finish(stats, started, iterations, fwd.len(), rev.len())
    }
}
