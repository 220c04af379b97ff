//! ST-GBRRT (planners.md section 3.3): GBRRT (Nayak and Otte) moved to
//! space-time. A reverse tree of delta-discontinuity-bounded primitives
//! grows from goal roots and gives every reverse node its cost-to-goal; a
//! feasible forward tree grows from the start, guided by that heuristic, and
//! a solution is the forward branch that enters the goal region. No
//! trajectory optimisation.
//!
//! One iteration: draw a conditional space-time sample (ST-RRT* sampling
//! with goal-region expansion; goal roots are added at the start and when
//! the window grows); Expand the reverse tree towards it with BEST; then grow
//! the forward tree once, by exploitation or by exploration:
//! - Exploitation (when some forward node has a heuristic, with probability
//!   `1 - p_explore`, `p_explore` = 0.3): the forward node with the lowest
//!   `f = t + w * (t_lb(q, q_u) + c2g(u))` is taken from the open set, where
//!   `u` is its best reverse node within `r_max` (`d_Q`; 0.3 as in the paper,
//!   1.0 for the planar rotor, see [`default_r_max`]; time-consistent: `u`
//!   is at least `t_lb` later), `c2g(u)` the time from `u` to its goal root
//!   along the reverse tree and `w` = `heuristic_weight` (1, GBRRT's f = g +
//!   h). PROP from that node towards `u`'s parent (the next node "down" the
//!   reverse tree) adds the best valid rolled-out primitive; when that parent
//!   (or `u`) is a goal root the target is the goal region at any time
//!   (pieces ranked by their closest state to the goal). A node may be
//!   exploited `exploit_repeats` (3) times per heuristic value (its next
//!   child is the next-best primitive, as the first is now a duplicate); it
//!   comes back after that only with a better heuristic.
//! - Exploration: `explore_candidates` (4) random actions from the forward
//!   node nearest (time-consistent) to the sample, the one ending nearest
//!   the sample tried first ("a random action towards the sample"; with a
//!   single candidate ST-GBRRT solved fewer unicycle2 seeds in our runs and
//!   its first costs on the unicycles were higher).
//!
//! The window stops growing at `horizon` (300 s), as in the other
//! space-time planners.
//!
//! The heuristic is continuous: every new reverse node offers itself to the
//! forward nodes within `r_max` of it (and every new forward node looks for
//! reverse nodes within `r_max`), so heuristic values improve as the reverse
//! tree grows. After a solution the time window is fixed at its arrival time
//! and only pieces that can still beat it are added (anytime).

use std::collections::BTreeSet;
use std::time::Instant;

use dynoflux_dynamics::random::unit;
use dynoflux_dynamics::{Dynamics, RobotKind};
use rand_chacha::ChaCha8Rng;

use crate::algorithms::GrownTrees;
use crate::algorithms::st_db_rrt::{add_goal_roots, precheck};
use crate::outcome::{Outcome, Stats, Status};
use crate::params::{
    BATCH, GOAL_ROOTS, HORIZON, LAMBDA, ParamError, ParamSpec, ParamValues, RANGE_FACTOR, ROLLOUT_T_MAX,
};
use crate::planner::{Planner, Problem};
use crate::termination::Termination;
use crate::toolbox::expand::{ExpandContext, Policy, expand};
use crate::toolbox::repair::checked_solution;
use crate::toolbox::rollout::{
    Added, ForwardCheck, Priority, Target, default_rollout_duration, prop_from, random_rollout,
};
use crate::toolbox::sampler::TimeWindow;
use crate::toolbox::tree::{Edge, NodeId, SpaceTimeMetric, SpaceTimeTree, TreeDirection};

/// The parameters of ST-GBRRT and their defaults.
pub const ST_GBRRT_PARAMS: &[ParamSpec] = &[
    ParamSpec {
        name: "delta",
        unit: "model distance",
        default: 0.3,
        min: 0.01,
        max: 5.0,
        integer: false,
        doc: "discontinuity bound of a reverse-tree primitive jump",
    },
    LAMBDA,
    BATCH,
    RANGE_FACTOR,
    ParamSpec {
        name: "max_tries",
        unit: "primitives",
        default: 16.0,
        min: 1.0,
        max: 1e5,
        integer: true,
        doc: "primitives tried per node in one expansion",
    },
    GOAL_ROOTS,
    HORIZON,
    ParamSpec {
        name: "r_max",
        unit: "model distance",
        default: 0.0,
        min: 0.0,
        max: 10.0,
        integer: false,
        doc: "a forward node takes its heuristic from reverse nodes within this d_Q; 0 = the robot's default \
              (0.3, rotor 1.0)",
    },
    ParamSpec {
        name: "p_explore",
        unit: "1",
        default: 0.3,
        min: 0.0,
        max: 1.0,
        integer: false,
        doc: "probability of a random action rollout although a node could be exploited",
    },
    ParamSpec {
        name: "explore_candidates",
        unit: "actions",
        default: 4.0,
        min: 1.0,
        max: 1e4,
        integer: true,
        doc: "random actions drawn per exploration; the one ending nearest the sample is tried first",
    },
    ParamSpec {
        name: "exploit_repeats",
        unit: "expansions",
        default: 3.0,
        min: 1.0,
        max: 1e3,
        integer: true,
        doc: "how often one forward node may be exploited with one heuristic value",
    },
    ParamSpec {
        name: "heuristic_weight",
        unit: "1",
        default: 1.0,
        min: 0.0,
        max: 100.0,
        integer: false,
        doc: "weight w of the cost-to-goal in f = t + w h",
    },
    ROLLOUT_T_MAX,
];

/// How many nearby nodes of the other tree a new node looks at for the heuristic.
const HEURISTIC_NEIGHBOURS: usize = 8;

/// The default heuristic radius `r_max` (`d_Q`) for a model: the paper's
/// 0.3 for the unicycles and the car, 1.0 for the planar rotor. The rotor's
/// `d_Q` adds up six components (position, angle, two velocities, angular
/// rate): within 0.3 of a reverse node a forward node practically never
/// comes, so no forward node got a heuristic (0 of 5851 in a 10 s run on the
/// empty world) and the forward tree only explored. With 1.0 ST-GBRRT solved
/// the rotor's empty world 5 of 5 and its moving ceiling 4 of 5 in 20 s,
/// against 0 of 5 each with 0.3.
pub(crate) fn default_r_max(model: &dyn Dynamics) -> f64 {
    match RobotKind::from_dynobench_id(model.id()) {
        Ok(RobotKind::PlanarRotor) => 1.0,
        _ => 0.3,
    }
}

/// The ST-GBRRT planner.
#[derive(Clone, Debug)]
pub struct StGbrrt {
    params: ParamValues,
}

impl Default for StGbrrt {
    fn default() -> Self {
        Self { params: ParamValues::defaults("st-gbrrt", ST_GBRRT_PARAMS) }
    }
}

/// A forward node's heuristic: its priority `f` and the reverse node it comes from.
#[derive(Clone, Copy, Debug)]
struct Heuristic {
    key: f64,
    reverse: NodeId,
    uses: u32,
}

/// The continuous reverse-tree heuristic over the forward nodes and the
/// open set of nodes to exploit.
struct Guidance {
    heuristic: Vec<Option<Heuristic>>,
    open: BTreeSet<(Priority, NodeId)>,
    r_max: f64,
    weight: f64,
}

impl Guidance {
    /// `f = t_v + w * (t_lb(v, u) + c2g(u))` [s].
    fn key(&self, problem: &Problem<'_>, fwd: &SpaceTimeTree, v: NodeId, rev: &SpaceTimeTree, u: NodeId) -> f64 {
        let dt = problem.model.dt();
        let c2g = (rev.root_step(u) - rev.step(u)) as f64 * dt;
        let t_v = fwd.step(v) as f64 * dt;
        t_v + self.weight * (problem.model.lower_bound_time(fwd.q(v), rev.q(u)) + c2g)
    }

    /// Gives forward node `v` the heuristic of reverse node `u` if it is better.
    fn offer(&mut self, v: NodeId, key: f64, u: NodeId) {
        if self.heuristic.len() <= v.index() {
            self.heuristic.resize(v.index() + 1, None);
        }
        let slot = &mut self.heuristic[v.index()];
        if slot.is_some_and(|h| key >= h.key) {
            return;
        }
        if let Some(old) = slot.take() {
            self.open.remove(&(Priority(old.key), v));
        }
        *slot = Some(Heuristic { key, reverse: u, uses: 0 });
        self.open.insert((Priority(key), v));
    }

    /// A new forward node looks for reverse nodes within `r_max`.
    fn forward_added(&mut self, problem: &Problem<'_>, fwd: &SpaceTimeTree, rev: &mut SpaceTimeTree, v: NodeId) {
        let model = problem.model;
        let (q, step) = (fwd.q(v).to_vec(), fwd.step(v));
        let mut near = Vec::new();
        rev.nearest_consistent(model, &q, step, HEURISTIC_NEIGHBOURS, &mut near);
        for u in near {
            if model.distance(&q, rev.q(u)) <= self.r_max {
                let key = self.key(problem, fwd, v, rev, u);
                self.offer(v, key, u);
            }
        }
    }

    /// A new reverse node offers itself to the forward nodes within `r_max`.
    fn reverse_added(&mut self, problem: &Problem<'_>, fwd: &mut SpaceTimeTree, rev: &SpaceTimeTree, u: NodeId) {
        let model = problem.model;
        let (q, step) = (rev.q(u).to_vec(), rev.step(u));
        let mut near = Vec::new();
        fwd.nearest_consistent(model, &q, step, HEURISTIC_NEIGHBOURS, &mut near);
        for v in near {
            if model.distance(fwd.q(v), &q) <= self.r_max {
                let key = self.key(problem, fwd, v, rev, u);
                self.offer(v, key, u);
            }
        }
    }

    /// Takes the most promising forward node and its reverse node out of the open set.
    fn pop(&mut self) -> Option<(NodeId, NodeId)> {
        let (_, v) = self.open.pop_first()?;
        let h = self.heuristic[v.index()].as_mut()?;
        h.uses += 1;
        Some((v, h.reverse))
    }

    /// Puts an exploited node back if it may be exploited again.
    fn reuse(&mut self, v: NodeId, repeats: u32) {
        if let Some(h) = self.heuristic[v.index()]
            && h.uses < repeats
        {
            self.open.insert((Priority(h.key), v));
        }
    }
}

impl StGbrrt {
    /// Plans like [`Planner::solve`] and also returns both trees (for tests
    /// that replay the forward tree's edges, and for pictures).
    pub(crate) fn solve_with_trees(
        &self,
        problem: &Problem<'_>,
        termination: &Termination,
        rng: &mut ChaCha8Rng,
    ) -> (Outcome, Option<GrownTrees>) {
        let started = Instant::now();
        let mut stats = Stats::default();
        if let Some(status) = precheck(problem) {
            return (Outcome::empty(status, stats), None);
        }
        let p = &self.params;
        let (delta, lambda) = (p.get("delta"), p.get("lambda"));
        let max_tries = p.get("max_tries") as usize;
        let p_explore = p.get("p_explore");
        let explore_candidates = p.get("explore_candidates") as usize;
        let repeats = p.get("exploit_repeats") as u32;
        let t_max = p.get_or_robot_default("rollout_t_max", || default_rollout_duration(problem.model));
        let model = problem.model;
        let dt = model.dt();
        let world = problem.world();
        let (lo, hi) = (world.min(), world.max());
        let metric = SpaceTimeMetric::new(model, lambda, true);
        let mut fwd = SpaceTimeTree::new(TreeDirection::Forward, metric.clone(), model);
        let mut rev = SpaceTimeTree::new(TreeDirection::Reverse, metric, model);
        let _ = fwd.add(problem.start(), 0, None, Edge::Root);
        let mut guidance = Guidance {
            heuristic: vec![None],
            open: BTreeSet::new(),
            r_max: p.get_or_robot_default("r_max", || default_r_max(model)),
            weight: p.get("heuristic_weight"),
        };
        let mut window =
            TimeWindow::new(model, problem.start(), problem.goal(), p.get("batch") as u64, p.get("range_factor"))
                .with_horizon(p.get("horizon"));
        let n_roots = p.get("goal_roots") as usize;
        add_goal_roots(problem, &mut rev, window.lower, window.upper, n_roots, rng);
        for u in rev.ids_from(0) {
            guidance.reverse_added(problem, &mut fwd, &rev, u);
        }

        let mut outcome = Outcome::empty(Status::NoSolution, Stats::default());
        let mut best_steps: Option<i64> = None;
        let mut iterations = 0u64;
        while !termination.should_stop(started, iterations, outcome.solutions.len()) {
            iterations += 1;
            let before = window.upper;
            let Some(sample) = window.sample(model, rng, lo, hi, problem.start(), problem.goal(), 100) else {
                continue;
            };
            if window.upper > before {
                let first_new = rev.len();
                add_goal_roots(problem, &mut rev, before, window.upper, n_roots, rng);
                for u in rev.ids_from(first_new) {
                    guidance.reverse_added(problem, &mut fwd, &rev, u);
                }
            }
            let step = (sample.t / dt).round() as i64;
            let ctx = ExpandContext {
                model,
                world,
                reverse_world: world,
                library: problem.library,
                delta,
                max_tries,
                start: problem.start(),
                goal: problem.goal(),
                best_steps,
            };
            if !rev.is_empty()
                && let Some(u) = expand(&mut rev, &ctx, &sample.q, step, Policy::Best, rng, &mut stats)
            {
                guidance.reverse_added(problem, &mut fwd, &rev, u);
            }

            let check = ForwardCheck {
                model,
                world,
                goal: problem.goal(),
                goal_tolerance: problem.goal_tolerance(),
                best_steps,
            };
            let explore = guidance.open.is_empty() || unit(rng) < p_explore;
            let added: Option<Added> = if explore {
                let mut near = Vec::new();
                fwd.nearest_consistent(model, &sample.q, step, 1, &mut near);
                let target = Target::State { q: &sample.q, step };
                near.first().and_then(|&v| {
                    random_rollout(&mut fwd, &check, v, &target, explore_candidates, t_max, delta, rng, &mut stats)
                })
            } else {
                guidance.pop().and_then(|(v, u)| {
                    let target = rev.parent(u).unwrap_or(u);
                    let (tq, ts) = (rev.q(target).to_vec(), rev.step(target));
                    // The last step down the reverse tree aims at the goal region, at any time.
                    let target = match rev.parent(target) {
                        None => Target::Goal { q: problem.goal(), step: ts },
                        Some(_) => Target::State { q: &tq, step: ts },
                    };
                    let added =
                        prop_from(&mut fwd, &check, problem.library, v, &target, delta, max_tries, &mut stats).added;
                    if added.is_some() {
                        guidance.reuse(v, repeats);
                    }
                    added
                })
            };
            let Some(added) = added else { continue };
            if !added.goal {
                guidance.forward_added(problem, &fwd, &mut rev, added.node);
                continue;
            }
            let Some(controls) = fwd.branch_controls(added.node) else { continue };
            let found_at = started.elapsed().as_secs_f64();
            if let Some(sol) = checked_solution(problem.scenario, model, &controls, found_at, &mut stats) {
                let k = (sol.cost / dt).round() as i64;
                if best_steps.is_none_or(|b| k < b) {
                    best_steps = Some(k);
                    window.tighten(sol.cost);
                    outcome.trace.push((sol.found_at, sol.cost));
                    outcome.solutions.push(sol);
                }
            }
        }
        let outcome = outcome.finish(stats, started, iterations, fwd.len(), rev.len());
        (outcome, Some(GrownTrees { forward: fwd, reverse: rev }))
    }
}

impl Planner for StGbrrt {
    fn name(&self) -> &'static str {
        "st-gbrrt"
    }

    fn params(&self) -> &ParamValues {
        &self.params
    }

    fn set_param(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        self.params.set(name, value)
    }

    fn solve(&self, problem: &Problem<'_>, termination: &Termination, rng: &mut ChaCha8Rng) -> Outcome {
        self.solve_with_trees(problem, termination, rng).0
    }
}
