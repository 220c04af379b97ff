//! KIST, the KInodynamic Space-Time planner (planners.md section 3.4):
//! ST-RRT* sampling, a feasible forward tree grown with PROP and random
//! action rollouts, a reverse tree of delta-discontinuity-bounded primitives
//! (BEST), and a greedy completion from an approximate tree connection. No
//! trajectory optimisation: every solution is a replay of forward rollouts.
//!
//! One iteration: draw a conditional space-time sample (goal roots are added
//! at the start and whenever the window grows) and grow one tree, the trees
//! alternating as in ST-Db-RRT. The expansion target is the sample, or with
//! probability `goal_bias` (0.1) the other tree's root (the goal region at a
//! random time of the window for the forward tree, the start at `t = 0` for
//! the reverse tree; Db-RRT's goal bias), or with probability `p_other` (0.3)
//! the other tree's newest node (one Expand towards it, never a repeated
//! Connect: the bias makes the trees meet within `delta` in 5-6 dimensions;
//! without it KIST solved the rotor's empty world with 3 of 6 seeds instead
//! of 6 of 6 in 10 s). Our choices where the paper is silent.
//! - forward: with probability `p_rollout` (0.1, our choice) a random action
//!   rollout from the nearest time-consistent node, otherwise Expand with PROP
//!   (the `ceil(log(|T| + 1))` nearest nodes try their best primitives rolled
//!   out from the node itself; pieces that pass through the goal region rank
//!   first). A node whose tried pieces were all invalid in
//!   `dead_end_failures` (4) such expansions is a dead end that PROP skips
//!   from then on ([`DeadEnds`]; random rollouts still start from it). On the
//!   rotor the nearest nodes of a target were mostly tilted, falling states:
//!   97.5 % of the tried pieces were invalid and the forward tree had 2 000 to
//!   3 000 nodes after 15 s; with the rule it has 6 000 to 9 000 and the double
//!   ceiling was solved within 20 s with 4 of 5 seeds instead of 2;
//! - reverse: Expand with BEST.
//!
//! No connection is attempted: the trees count as connected when a new node
//! has a time-consistent node of the other tree within `delta` (`d_Q`). Each
//! connected pair `(forward node, reverse node)` starts the completion once:
//! a greedy weighted-A* search over feasible PROP pieces from the forward
//! node, guided by the reverse branch from the connection to its goal root
//! (the waypoints). A search state's waypoint is the nearest (`d_Q`) at or
//! after its parent's; its priority is
//! `g + w * (reach + c2g(waypoint))` with
//! `reach = max(pace * d_Q(q, waypoint), t_lb(q, waypoint), t_waypoint - t)`,
//! `g` the time since the connection, `c2g` the reverse branch's remaining
//! time, `pace` the branch's duration over its `d_Q` length (so an offset
//! from the guide costs what the guide needs to cover it) and
//! `w` = `heuristic_weight` (2). With `w > 1` a state that is ahead of the
//! branch's schedule ranks better after waiting, so the search follows the
//! branch's timing (which dodged the moving obstacles). The open list holds
//! at most `queue_size` states (|Q| = 500, the paper's value; the worst are
//! dropped); an expansion checks at most `max_tries` children in priority
//! order (pieces through the goal region first) and keeps
//! `completion_branching` (4) valid ones; a search ends after
//! `completion_expansions` (500) expansions. The completion's states live in
//! a scratch tree; if one enters the goal region, the forward branch plus the
//! completion branch is the solution, otherwise sampling goes on. A forward
//! piece that enters the goal region by itself is a solution too.
//!
//! The window stops growing at `horizon` (300 s), as in ST-Db-RRT. Without
//! the cap a run that finds nothing spreads its samples ever thinner: on the
//! rotor's small ceiling the window had reached 30 000 s after 20 s.
//!
//! Anytime: after a solution the window is fixed at its arrival time, the
//! reverse tree stops below it, only forward pieces that can still beat it
//! are added and connections whose goal root arrives later are skipped.

use std::collections::{BTreeSet, HashSet};
use std::time::Instant;

use dynoflux_dynamics::random::{uniform, unit};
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
    Added, DeadEnds, ForwardCheck, Priority, Target, add_piece, default_rollout_duration, expand_prop, prop_candidates,
    random_rollout,
};
use crate::toolbox::sampler::TimeWindow;
use crate::toolbox::tree::{Edge, NodeId, SpaceTimeMetric, SpaceTimeTree, TreeDirection};

/// The parameters of KIST and their defaults.
pub const KIST_PARAMS: &[ParamSpec] = &[
    ParamSpec {
        name: "delta",
        unit: "model distance",
        default: 0.3,
        min: 0.01,
        max: 5.0,
        integer: false,
        doc: "discontinuity bound of a reverse-tree jump and of the tree connection",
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
        name: "goal_bias",
        unit: "1",
        default: 0.1,
        min: 0.0,
        max: 1.0,
        integer: false,
        doc: "probability that an expansion targets the other tree's root (goal region / start) instead of the sample",
    },
    ParamSpec {
        name: "p_other",
        unit: "1",
        default: 0.3,
        min: 0.0,
        max: 1.0,
        integer: false,
        doc: "probability that an expansion targets the other tree's newest node instead of the sample",
    },
    ParamSpec {
        name: "p_rollout",
        unit: "1",
        default: 0.1,
        min: 0.0,
        max: 1.0,
        integer: false,
        doc: "probability that a forward expansion is a random action rollout",
    },
    ROLLOUT_T_MAX,
    ParamSpec {
        name: "dead_end_failures",
        unit: "attempts",
        default: 4.0,
        min: 0.0,
        max: 1e4,
        integer: true,
        doc: "failed PROP attempts (no valid piece) after which a forward node is no longer expanded by PROP (0: never)",
    },
    ParamSpec {
        name: "queue_size",
        unit: "states",
        default: 500.0,
        min: 1.0,
        max: 1e6,
        integer: true,
        doc: "bound |Q| on the completion's open list",
    },
    ParamSpec {
        name: "completion_expansions",
        unit: "expansions",
        default: 500.0,
        min: 1.0,
        max: 1e6,
        integer: true,
        doc: "most expansions of one completion search",
    },
    ParamSpec {
        name: "completion_branching",
        unit: "children",
        default: 4.0,
        min: 1.0,
        max: 1e3,
        integer: true,
        doc: "valid children kept per completion expansion",
    },
    ParamSpec {
        name: "heuristic_weight",
        unit: "1",
        default: 2.0,
        min: 0.0,
        max: 100.0,
        integer: false,
        doc: "weight w of the guide's cost-to-goal in the completion priority",
    },
];

/// How many nearby nodes of the other tree a connection test looks at.
const CONNECT_NEIGHBOURS: usize = 4;

/// The KIST planner.
#[derive(Clone, Debug)]
pub struct Kist {
    params: ParamValues,
}

impl Default for Kist {
    fn default() -> Self {
        Self { params: ParamValues::defaults("kist", KIST_PARAMS) }
    }
}

/// One waypoint of the guiding reverse branch.
struct Waypoint {
    q: Vec<f64>,
    step: i64,
    /// Time [s] from here to the branch's goal root.
    to_goal: f64,
}

/// The completion's settings for one run.
struct Completion<'a> {
    problem: &'a Problem<'a>,
    delta: f64,
    max_tries: usize,
    queue_size: usize,
    expansions: usize,
    branching: usize,
    weight: f64,
}

impl Completion<'_> {
    /// The waypoint at or after `j` nearest to `q` in `d_Q` (the later one on ties).
    fn advance(&self, guide: &[Waypoint], j: usize, q: &[f64]) -> usize {
        let model = self.problem.model;
        let mut best = (f64::INFINITY, j);
        for (i, w) in guide.iter().enumerate().skip(j) {
            let d = model.distance(q, &w.q);
            if d <= best.0 {
                best = (d, i);
            }
        }
        best.1
    }

    /// The priority of a state at `(q, step)` targeting waypoint `j`, for a
    /// search that started at `step0`.
    fn priority(&self, guide: &[Waypoint], pace: f64, j: usize, q: &[f64], step: i64, step0: i64) -> f64 {
        let model = self.problem.model;
        let dt = model.dt();
        let w = &guide[j];
        let reach =
            (pace * model.distance(q, &w.q)).max(model.lower_bound_time(q, &w.q)).max((w.step - step) as f64 * dt);
        (step - step0) as f64 * dt + self.weight * (reach + w.to_goal)
    }

    /// The greedy search from forward node `f` guided by the reverse branch
    /// from `r` to its root. Returns the scratch tree and its goal node.
    #[allow(clippy::too_many_arguments)]
    fn run(
        &self,
        fwd: &SpaceTimeTree,
        f: NodeId,
        rev: &SpaceTimeTree,
        r: NodeId,
        check: &ForwardCheck<'_>,
        stats: &mut Stats,
    ) -> Option<(SpaceTimeTree, NodeId)> {
        let model = self.problem.model;
        let (dt, nx) = (model.dt(), model.nx());
        let guide: Vec<Waypoint> = {
            let ids = rev.branch(r);
            let root_step = rev.step(*ids.last()?);
            ids.iter()
                .map(|&i| {
                    let step = rev.step(i);
                    Waypoint { q: rev.q(i).to_vec(), step, to_goal: (root_step - step) as f64 * dt }
                })
                .collect()
        };
        // The guide's own pace [s per d_Q unit]: its duration over its length.
        let length: f64 = guide.windows(2).map(|w| model.distance(&w[0].q, &w[1].q)).sum();
        let pace = if length > 1e-9 && guide[0].to_goal > 0.0 {
            guide[0].to_goal / length
        } else {
            let d = model.distance(fwd.q(f), self.problem.goal());
            if d > 1e-9 { model.lower_bound_time(fwd.q(f), self.problem.goal()) / d } else { 1.0 }
        };
        let step0 = fwd.step(f);
        let mut local = SpaceTimeTree::new(TreeDirection::Forward, fwd.metric().clone(), model);
        let local_root = local.add(fwd.q(f), step0, None, Edge::Root).ok()?;
        let j0 = self.advance(&guide, 0, fwd.q(f));
        let mut target = vec![j0];
        let mut open = BTreeSet::new();
        open.insert((Priority(self.priority(&guide, pace, j0, fwd.q(f), step0, step0)), local_root));
        for _ in 0..self.expansions {
            let Some((_, s)) = open.pop_first() else { break };
            let q = local.q(s).to_vec();
            let (step, j) = (local.step(s), target[s.index()]);
            let mut children: Vec<(f64, u32, usize, Vec<f64>)> =
                prop_candidates(model, self.problem.library, &q, self.delta)
                    .into_iter()
                    .map(|(i, states)| {
                        let n = states.len() / nx - 1;
                        let landing = &states[n * nx..];
                        let jc = self.advance(&guide, j, landing);
                        let key = match check.enters_goal(&states) {
                            true => f64::NEG_INFINITY,
                            false => self.priority(&guide, pace, jc, landing, step + n as i64, step0),
                        };
                        (key, i, jc, states)
                    })
                    .collect();
            children.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let mut kept = 0;
            for (key, i, jc, states) in children.into_iter().take(self.max_tries) {
                stats.primitive_applications += 1;
                let checked = check.check(&states, step, stats);
                if checked.steps < states.len() / nx - 1 && !checked.goal {
                    continue;
                }
                let controls = self.problem.library.set.primitives[i as usize].controls();
                let Some(added) = add_piece(&mut local, model, s, controls, &states, checked, self.delta) else {
                    continue;
                };
                if added.goal {
                    return Some((local, added.node));
                }
                target.push(jc);
                open.insert((Priority(key), added.node));
                if open.len() > self.queue_size {
                    open.pop_last();
                }
                kept += 1;
                if kept == self.branching {
                    break;
                }
            }
        }
        None
    }
}

impl Kist {
    /// Plans like [`Planner::solve`] and also returns both trees (for tests
    /// that replay the forward tree's edges, and for pictures). The trees are
    /// `None` when the problem was refused before searching.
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
        let p_rollout = p.get("p_rollout");
        let goal_bias = p.get("goal_bias");
        let p_other = p.get("p_other");
        let t_max = p.get_or_robot_default("rollout_t_max", || default_rollout_duration(problem.model));
        let mut dead = DeadEnds::new(p.get("dead_end_failures").min(f64::from(u16::MAX)) as u16);
        let completion = Completion {
            problem,
            delta,
            max_tries,
            queue_size: p.get("queue_size") as usize,
            expansions: p.get("completion_expansions") as usize,
            branching: p.get("completion_branching") as usize,
            weight: p.get("heuristic_weight"),
        };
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
        let (mut last_forward, mut last_reverse) = (None, None);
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
            let check = ForwardCheck {
                model,
                world,
                goal: problem.goal(),
                goal_tolerance: problem.goal_tolerance(),
                best_steps,
            };
            // The connected pair, if this iteration's new node has one.
            let mut pair = None;
            let mut goal_node = None;
            let choice = unit(rng);
            let biased = choice < goal_bias;
            let towards_other = !biased && choice < goal_bias + p_other;
            if iterations % 2 == 1 {
                let other = last_reverse.filter(|_| towards_other).map(|r| (rev.q(r).to_vec(), rev.step(r)));
                let target = if biased {
                    let t = uniform(rng, window.lower, window.upper);
                    Target::Goal { q: problem.goal(), step: (t / dt).round() as i64 }
                } else if let Some((q, s)) = &other {
                    Target::State { q, step: *s }
                } else {
                    Target::State { q: &sample.q, step }
                };
                let added: Option<Added> = if unit(rng) < p_rollout {
                    let (tq, ts) = target.anchor();
                    let mut near = Vec::new();
                    fwd.nearest_consistent(model, tq, ts, 1, &mut near);
                    near.first()
                        .and_then(|&v| random_rollout(&mut fwd, &check, v, &target, 1, t_max, delta, rng, &mut stats))
                } else {
                    expand_prop(&mut fwd, &check, problem.library, &target, delta, max_tries, &mut dead, &mut stats)
                };
                let Some(added) = added else { continue };
                last_forward = Some(added.node);
                if added.goal {
                    goal_node = Some(fwd.branch_controls(added.node));
                } else {
                    let f = added.node;
                    let (q, s) = (fwd.q(f).to_vec(), fwd.step(f));
                    let mut near = Vec::new();
                    rev.nearest_consistent(model, &q, s, CONNECT_NEIGHBOURS, &mut near);
                    pair = near.into_iter().find(|&r| model.distance(rev.q(r), &q) <= delta).map(|r| (f, r));
                }
            } else {
                if rev.is_empty() {
                    continue;
                }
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
                let other = last_forward.filter(|_| towards_other).map(|f| (fwd.q(f).to_vec(), fwd.step(f)));
                let (tq, ts) = match &other {
                    _ if biased => (problem.start(), 0),
                    Some((q, s)) => (&q[..], *s),
                    None => (&sample.q[..], step),
                };
                let Some(r) = expand(&mut rev, &ctx, tq, ts, Policy::Best, rng, &mut stats) else {
                    continue;
                };
                last_reverse = Some(r);
                let (q, s) = (rev.q(r).to_vec(), rev.step(r));
                let mut near = Vec::new();
                fwd.nearest_consistent(model, &q, s, CONNECT_NEIGHBOURS, &mut near);
                pair = near.into_iter().find(|&f| model.distance(fwd.q(f), &q) <= delta).map(|f| (f, r));
            }
            let controls = match (goal_node, pair) {
                (Some(controls), _) => controls,
                (None, Some((f, r))) => {
                    if best_steps.is_some_and(|b| rev.root_step(r) >= b) || !tried.insert((f, r)) {
                        continue;
                    }
                    let Some((local, g)) = completion.run(&fwd, f, &rev, r, &check, &mut stats) else { continue };
                    fwd.branch_controls(f).and_then(|mut c| {
                        c.extend(local.branch_controls(g)?);
                        Some(c)
                    })
                }
                (None, None) => continue,
            };
            let Some(controls) = controls else { continue };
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

impl Planner for Kist {
    fn name(&self) -> &'static str {
        "kist"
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
