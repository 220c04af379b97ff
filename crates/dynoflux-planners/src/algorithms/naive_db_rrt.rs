//! Naive Db-RRT (planners.md section 3.1): the baseline that treats time as
//! an afterthought.
//!
//! Bidirectional Db-RRT in the robot's state space: the start tree is chosen
//! with probability `p_forward`, samples are uniform states with a goal bias
//! (the other tree's root), nearest neighbours use `d_Q` alone. Forward nodes
//! carry their time (cost-to-come: primitive durations plus each jump's
//! lower-bound time, in whole steps) and are checked against the moving
//! obstacles at that time. Reverse nodes have no known time and are checked
//! against the static obstacles only; when the trees meet within `delta`, the
//! whole path is time-stamped and its goal-tree part checked against the
//! moving obstacles, and the connection is rejected if it collides (our
//! choice where the spec leaves it open). Duplicates are pruned in state
//! space (`d_Q < delta / 2`), which is exactly what makes the method
//! incomplete in dynamic worlds (the paper's Remark 1): a state visited at
//! the wrong time blocks the same state at the right time.

use std::collections::HashSet;
use std::time::Instant;

use dynoflux_collision::World;
use dynoflux_dynamics::random::unit;
use rand_chacha::ChaCha8Rng;

use crate::algorithms::st_db_rrt::precheck;
use crate::outcome::{Outcome, Stats, Status};
use crate::params::{CONNECT_STEPS, DDP_MAX_ITER, ParamError, ParamSpec, ParamValues};
use crate::planner::{Planner, Problem};
use crate::termination::Termination;
use crate::toolbox::expand::{ExpandContext, Policy, connect, expand};
use crate::toolbox::repair::{Guess, push_forward_branch, push_reverse_branch, repair};
use crate::toolbox::tree::{Edge, NodeId, SpaceTimeMetric, SpaceTimeTree, TreeDirection};

/// The parameters of Naive Db-RRT and their defaults.
pub const NAIVE_DB_RRT_PARAMS: &[ParamSpec] = &[
    ParamSpec {
        name: "delta",
        unit: "model distance",
        default: 0.3,
        min: 0.01,
        max: 5.0,
        integer: false,
        doc: "discontinuity bound of a primitive jump",
    },
    ParamSpec {
        name: "p_forward",
        unit: "1",
        default: 0.5,
        min: 0.0,
        max: 1.0,
        integer: false,
        doc: "probability of growing the start tree in an iteration",
    },
    ParamSpec {
        name: "goal_bias",
        unit: "1",
        default: 0.1,
        min: 0.0,
        max: 1.0,
        integer: false,
        doc: "probability of sampling the other tree's root",
    },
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
    DDP_MAX_ITER,
];

/// The Naive Db-RRT planner.
#[derive(Clone, Debug)]
pub struct NaiveDbRrt {
    params: ParamValues,
}

impl Default for NaiveDbRrt {
    fn default() -> Self {
        Self { params: ParamValues::defaults("naive-db-rrt", NAIVE_DB_RRT_PARAMS) }
    }
}

impl Planner for NaiveDbRrt {
    fn name(&self) -> &'static str {
        "naive-db-rrt"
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
        let delta = p.get("delta");
        let model = problem.model;
        let (nx, dt) = (model.nx(), model.dt());
        let world = problem.world();
        let statics: Vec<_> = world.obstacles().iter().filter(|o| o.is_static()).cloned().collect();
        let Ok(static_world) = World::new(world.min(), world.max(), statics) else {
            return Outcome::empty(Status::InvalidGoal, stats);
        };
        let metric = SpaceTimeMetric::new(model, 0.0, false);
        let mut fwd = SpaceTimeTree::new(TreeDirection::Forward, metric.clone(), model);
        let mut rev = SpaceTimeTree::new(TreeDirection::Reverse, metric, model);
        let _ = fwd.add(problem.start(), 0, None, Edge::Root);
        let _ = rev.add(problem.goal(), 0, None, Edge::Root);
        let ctx = ExpandContext {
            model,
            world,
            reverse_world: &static_world,
            library: problem.library,
            delta,
            max_tries: p.get("max_tries") as usize,
            start: problem.start(),
            goal: problem.goal(),
            best_steps: None,
        };
        let mut outcome = Outcome::empty(Status::NoSolution, Stats::default());
        let mut tried: HashSet<(NodeId, NodeId)> = HashSet::new();
        let mut iterations = 0u64;
        let mut q = vec![0.0; nx];
        while !termination.should_stop(started, iterations, outcome.solutions.len()) {
            iterations += 1;
            let forward = unit(rng) < p.get("p_forward");
            if unit(rng) < p.get("goal_bias") {
                q.copy_from_slice(if forward { problem.goal() } else { problem.start() });
            } else {
                model.sample_state(rng, world.min(), world.max(), &mut q);
            }
            let (a, b) = if forward { (&mut fwd, &mut rev) } else { (&mut rev, &mut fwd) };
            let Some(new) = expand(a, &ctx, &q, 0, Policy::Rand, rng, &mut stats) else { continue };
            let tq = a.q(new).to_vec();
            connect(b, &ctx, &tq, 0, Policy::Best, p.get("connect_steps") as usize, rng, &mut stats);
            let Some((other, _)) = b.nearest_any(model, &tq, 0) else { continue };
            if model.distance(b.q(other), &tq) > delta {
                continue;
            }
            let (fi, ri) = if forward { (new, other) } else { (other, new) };
            if !tried.insert((fi, ri)) {
                continue;
            }
            // Time-stamp the whole path: the goal-tree part starts after the
            // forward node's time plus the jump's lower-bound time.
            let mut guess = Guess::default();
            push_forward_branch(model, problem.library, &fwd, fi, &mut guess);
            let k_a = guess.controls.len() / model.nu();
            let jump = (model.lower_bound_time(fwd.q(fi), rev.q(ri)) / dt - 1e-9).ceil().max(0.0) as usize;
            guess.push_interpolated(model, fwd.q(fi), rev.q(ri), jump);
            push_reverse_branch(model, problem.library, &rev, ri, &mut guess);
            let tail = &guess.states[k_a * nx..];
            let hit = world.first_collision(model, tail, k_a as f64 * dt, dt);
            stats.collision_checks += (tail.len() / nx) as u64;
            if hit.is_some() {
                continue;
            }
            if let Some(sol) =
                repair(problem.scenario, model, &guess, p.get("ddp_max_iter") as usize, started, &mut stats)
            {
                outcome.trace.push((sol.found_at, sol.cost));
                outcome.solutions.push(sol);
                // The naive baseline is not anytime: its first solution ends the search.
                break;
            }
        }
        outcome.finish(stats, started, iterations, fwd.len(), rev.len())
    }
}
