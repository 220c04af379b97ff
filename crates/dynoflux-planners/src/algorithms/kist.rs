//! KIST, the KInodynamic Space-Time planner: ST-RRT*'s conditional
//! sampling, a feasible forward tree grown with PROP and random action
//! rollouts, a reverse tree of delta-discontinuity-bounded primitives
//! (BEST), and a greedy completion from an approximate tree connection. No
//! trajectory optimisation: every solution is a replay of forward rollouts.
//!
//! One iteration: draw a conditional space-time sample (goal roots are
//! added at the start and whenever the window grows) and grow one tree, the
//! trees alternating. The expansion target is the sample, or with
//! probability `goal_bias` the other tree's root (the goal region at a
//! random time of the window for the forward tree, the start at `t = 0` for
//! the reverse tree), or with probability `p_other` the other tree's newest
//! node (one Expand towards it, never a repeated Connect: it makes the trees
//! meet within `delta` in 5 and 6 dimensions).
//! - forward: with probability `p_rollout` a random action rollout from the
//!   nearest time-consistent node, otherwise Expand with PROP (the
//!   `ceil(log(|T| + 1))` nearest nodes try their best primitives rolled out
//!   from the node itself; pieces through the goal region rank first). A
//!   node whose tried pieces were all invalid in `dead_end_failures` such
//!   expansions is a dead end that PROP skips from then on (`DeadEnds`;
//!   random rollouts still start from it);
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
//! `w` = `heuristic_weight`. With `w > 1` a state that is ahead of the
//! branch's schedule ranks better after waiting, so the search follows the
//! branch's timing (which dodged the moving obstacles). The open list holds
//! at most `queue_size` states (|Q| = 500, the paper's value; the worst are
//! dropped); an expansion checks at most `max_tries` children in priority
//! order and keeps `completion_branching` valid ones; a search ends after
//! `completion_expansions` expansions. The completion's states live in a
//! scratch tree; if one enters the goal region, the forward branch plus the
//! completion branch is offered to the context, otherwise sampling goes on.
//! A forward piece that enters the goal region by itself is offered too.
//!
//! Anytime: after a solution the window is closed at its arrival time, the
//! reverse tree stops below it, only forward pieces that can still beat it
//! are added and connections whose goal root arrives later are skipped.
//! The window stops growing at `horizon`. The measurements behind the
//! defaults (`p_other`, `p_rollout`, dead ends, horizon) are in
//! docs/results.md.

use std::collections::{BTreeSet, HashSet};

use dynoflux_dynamics::Dynamics;
use dynoflux_dynamics::random::{uniform, unit};
use rand_chacha::ChaCha8Rng;

use crate::context::{PlanningContext, Refusal};
use crate::params::{
    GOAL_BIAS, HEURISTIC_WEIGHT, PROBABILITY, ParamSpec, PrimitiveParams, ROLLOUT_T_MAX, SpaceTimeParams,
    or_robot_default,
};
use crate::strategy::{Flow, Strategy};
use crate::toolbox::expand::{Policy, PrimitiveExpansion};
use crate::toolbox::rollout::{
    Added, DeadEnds, ForwardGrowth, Priority, Target, add_piece, check_piece, default_rollout_duration, enters_goal,
    prop_candidates,
};
use crate::toolbox::tree::{Edge, NodeId, SpaceTimeMetric, SpaceTimeTree, TreeDirection, TreePair};

crate::parameters! {
    /// The parameters of KIST.
    pub struct KistParams {
        #[group]
        /// Primitive expansion of the reverse tree and PROP of the forward tree; `delta` also bounds the
        /// approximate connection of the trees.
        primitives: PrimitiveParams = PrimitiveParams::DEFAULT,
        #[group]
        /// Space-time sampling.
        space_time: SpaceTimeParams = SpaceTimeParams::DEFAULT,
        /// Probability that an expansion targets the other tree's root (goal region / start) instead of the
        /// sample.
        goal_bias: f64 = GOAL_BIAS,
        /// Probability that an expansion targets the other tree's newest node instead of the sample.
        p_other: f64 = PROBABILITY.with_default(0.3),
        /// Probability that a forward expansion is a random action rollout.
        p_rollout: f64 = PROBABILITY.with_default(0.1),
        /// Longest random action in seconds; 0 = the robot's default (2 s, rotor 0.3 s).
        rollout_t_max: f64 = ROLLOUT_T_MAX,
        /// Failed PROP attempts (no valid piece) after which a forward node is no longer expanded by PROP
        /// (0: never).
        dead_end_failures: u16 = ParamSpec::new("attempts", 4.0, 0.0, 1e4),
        /// Bound |Q| on the completion's open list.
        queue_size: usize = ParamSpec::new("states", 500.0, 1.0, 1e6),
        /// Most expansions of one completion search.
        completion_expansions: usize = ParamSpec::new("expansions", 500.0, 1.0, 1e6),
        /// Valid children kept per completion expansion.
        completion_branching: usize = ParamSpec::new("children", 4.0, 1.0, 1e3),
        /// Weight w of the guide's cost-to-goal in the completion priority.
        heuristic_weight: f64 = HEURISTIC_WEIGHT.with_default(2.0),
    }
}

/// How many nearby nodes of the other tree a connection test looks at.
const CONNECT_NEIGHBOURS: usize = 4;

/// One waypoint of the guiding reverse branch.
struct Waypoint {
    q: Vec<f64>,
    step: i64,
    /// Time \[s\] from here to the branch's goal root.
    to_goal: f64,
}

/// The completion's settings for one run.
struct Completion {
    delta: f64,
    max_tries: usize,
    queue_size: usize,
    expansions: usize,
    branching: usize,
    weight: f64,
}

impl Completion {
    /// The waypoint at or after `j` nearest to `q` in `d_Q` (the later one on ties).
    fn advance(model: &dyn Dynamics, guide: &[Waypoint], j: usize, q: &[f64]) -> usize {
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
    #[allow(clippy::too_many_arguments)]
    fn priority(
        &self,
        model: &dyn Dynamics,
        guide: &[Waypoint],
        pace: f64,
        j: usize,
        q: &[f64],
        step: i64,
        step0: i64,
    ) -> f64 {
        let dt = model.dt();
        let w = &guide[j];
        let reach =
            (pace * model.distance(q, &w.q)).max(model.lower_bound_time(q, &w.q)).max((w.step - step) as f64 * dt);
        (step - step0) as f64 * dt + self.weight * (reach + w.to_goal)
    }

    /// The greedy search from forward node `f` guided by the reverse branch
    /// from `r` to its root. Returns the scratch tree and its goal node.
    fn run(
        &self,
        ctx: &mut PlanningContext<'_>,
        fwd: &SpaceTimeTree,
        f: NodeId,
        rev: &SpaceTimeTree,
        r: NodeId,
    ) -> Option<(SpaceTimeTree, NodeId)> {
        let (model, library) = (ctx.model(), ctx.library());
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
            let d = model.distance(fwd.q(f), ctx.goal());
            if d > 1e-9 { model.lower_bound_time(fwd.q(f), ctx.goal()) / d } else { 1.0 }
        };
        let step0 = fwd.step(f);
        let mut local = SpaceTimeTree::new(TreeDirection::Forward, fwd.metric().clone(), model);
        let local_root = local.add(fwd.q(f), step0, None, Edge::Root).ok()?;
        let j0 = Self::advance(model, &guide, 0, fwd.q(f));
        let mut target = vec![j0];
        let mut open = BTreeSet::new();
        open.insert((Priority(self.priority(model, &guide, pace, j0, fwd.q(f), step0, step0)), local_root));
        for _ in 0..self.expansions {
            let Some((_, s)) = open.pop_first() else { break };
            let q = local.q(s).to_vec();
            let (step, j) = (local.step(s), target[s.index()]);
            let mut children: Vec<(f64, u32, usize, Vec<f64>)> = prop_candidates(ctx, &q, self.delta)
                .into_iter()
                .map(|(i, states)| {
                    let n = states.len() / nx - 1;
                    let landing = &states[n * nx..];
                    let jc = Self::advance(model, &guide, j, landing);
                    let key = match enters_goal(ctx, &states) {
                        true => f64::NEG_INFINITY,
                        false => self.priority(model, &guide, pace, jc, landing, step + n as i64, step0),
                    };
                    (key, i, jc, states)
                })
                .collect();
            children.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let mut kept = 0;
            for (key, i, jc, states) in children.into_iter().take(self.max_tries) {
                ctx.stats_mut().primitive_applications += 1;
                let checked = check_piece(ctx, &states, step);
                if checked.steps < states.len() / nx - 1 && !checked.goal {
                    continue;
                }
                let controls = library.set.primitives[i as usize].controls();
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

/// The search state of KIST: the feasible forward tree, the reverse tree of
/// primitives from goal roots, and the completion's bookkeeping.
pub struct Kist {
    params: KistParams,
    expansion: PrimitiveExpansion,
    growth: ForwardGrowth,
    completion: Completion,
    dead: DeadEnds,
    pub(super) trees: TreePair,
    /// Connected pairs whose completion already ran.
    tried: HashSet<(NodeId, NodeId)>,
    last_forward: Option<NodeId>,
    last_reverse: Option<NodeId>,
}

impl Strategy for Kist {
    const NAME: &'static str = "kist";
    type Params = KistParams;

    fn init(p: &KistParams, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) -> Result<Self, Refusal> {
        let model = ctx.model();
        let t_max = or_robot_default(p.rollout_t_max, || default_rollout_duration(model));
        let completion = Completion {
            delta: p.primitives.delta,
            max_tries: p.primitives.max_tries,
            queue_size: p.queue_size,
            expansions: p.completion_expansions,
            branching: p.completion_branching,
            weight: p.heuristic_weight,
        };
        let mut trees = TreePair::new(SpaceTimeMetric::new(model, p.space_time.lambda, true), model, ctx.start());
        ctx.open_window(&p.space_time, &mut trees.reverse, rng);
        Ok(Self {
            params: *p,
            expansion: PrimitiveExpansion::new(&p.primitives),
            growth: ForwardGrowth::new(&p.primitives, t_max),
            completion,
            dead: DeadEnds::new(p.dead_end_failures),
            trees,
            tried: HashSet::new(),
            last_forward: None,
            last_reverse: None,
        })
    }

    fn search(&mut self, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) -> Flow {
        let p = &self.params;
        let model = ctx.model();
        let dt = model.dt();
        let Some(sample) = ctx.sample(rng) else { return Flow::Continue };
        if let Some((before, upper)) = sample.grown {
            ctx.add_goal_roots(&mut self.trees.reverse, before, upper, rng);
        }
        let step = sample.step;
        let (fwd, rev) = (&mut self.trees.forward, &mut self.trees.reverse);
        // The connected pair, if this iteration's new node has one.
        let mut pair = None;
        let mut goal_node = None;
        let choice = unit(rng);
        let biased = choice < p.goal_bias;
        let towards_other = !biased && choice < p.goal_bias + p.p_other;
        if ctx.iterations() % 2 == 1 {
            let other = self.last_reverse.filter(|_| towards_other).map(|r| (rev.q(r).to_vec(), rev.step(r)));
            let target = if biased {
                let (lower, upper) = ctx.window_bounds();
                let t = uniform(rng, lower, upper);
                Target::Goal { q: ctx.goal(), step: (t / dt).round() as i64 }
            } else if let Some((q, s)) = &other {
                Target::State { q, step: *s }
            } else {
                Target::State { q: &sample.q, step }
            };
            let added: Option<Added> = if unit(rng) < p.p_rollout {
                let (tq, ts) = target.anchor();
                let mut near = Vec::new();
                fwd.nearest_consistent(model, tq, ts, 1, &mut near);
                near.first().and_then(|&v| self.growth.random_rollout(ctx, fwd, v, &target, 1, rng))
            } else {
                self.growth.expand_prop(ctx, fwd, &target, &mut self.dead)
            };
            let Some(added) = added else { return Flow::Continue };
            self.last_forward = Some(added.node);
            if added.goal {
                goal_node = Some(fwd.branch_controls(added.node));
            } else {
                let f = added.node;
                let (q, s) = (fwd.q(f).to_vec(), fwd.step(f));
                let mut near = Vec::new();
                rev.nearest_consistent(model, &q, s, CONNECT_NEIGHBOURS, &mut near);
                pair = near.into_iter().find(|&r| model.distance(rev.q(r), &q) <= p.primitives.delta).map(|r| (f, r));
            }
        } else {
            if rev.is_empty() {
                return Flow::Continue;
            }
            let other = self.last_forward.filter(|_| towards_other).map(|f| (fwd.q(f).to_vec(), fwd.step(f)));
            let (tq, ts) = match &other {
                _ if biased => (ctx.start(), 0),
                Some((q, s)) => (&q[..], *s),
                None => (&sample.q[..], step),
            };
            let Some(r) = self.expansion.expand(ctx, rev, tq, ts, Policy::Best, rng) else {
                return Flow::Continue;
            };
            self.last_reverse = Some(r);
            let (q, s) = (rev.q(r).to_vec(), rev.step(r));
            let mut near = Vec::new();
            fwd.nearest_consistent(model, &q, s, CONNECT_NEIGHBOURS, &mut near);
            pair = near.into_iter().find(|&f| model.distance(fwd.q(f), &q) <= p.primitives.delta).map(|f| (f, r));
        }
        let controls = match (goal_node, pair) {
            (Some(controls), _) => controls,
            (None, Some((f, r))) => {
                if ctx.best_steps().is_some_and(|b| rev.root_step(r) >= b) || !self.tried.insert((f, r)) {
                    return Flow::Continue;
                }
                let Some((local, g)) = self.completion.run(ctx, fwd, f, rev, r) else { return Flow::Continue };
                fwd.branch_controls(f).and_then(|mut c| {
                    c.extend(local.branch_controls(g)?);
                    Some(c)
                })
            }
            (None, None) => return Flow::Continue,
        };
        if let Some(controls) = controls {
            ctx.accept(&controls);
        }
        Flow::Continue
    }

    fn tree_sizes(&self) -> (usize, usize) {
        self.trees.sizes()
    }
}
