//! ST-GBRRT: GBRRT (Nayak and Otte) moved to space-time. A reverse tree of
//! delta-discontinuity-bounded primitives grows from goal roots and gives
//! every reverse node its cost-to-goal; a feasible forward tree grows from
//! the start, guided by that heuristic, and a solution is a forward branch
//! that enters the goal region. No trajectory optimisation.
//!
//! One iteration: draw a conditional space-time sample (goal roots are added
//! at the start and when the window grows); Expand the reverse tree towards
//! it with BEST; then grow the forward tree once, by exploitation or by
//! exploration:
//! - exploitation (when some forward node has a heuristic, with probability
//!   `1 - p_explore`): the forward node with the lowest
//!   `f = t + w * (t_lb(q, q_u) + c2g(u))` is taken from the open set, where
//!   `u` is its best reverse node within `r_max` (`d_Q`, time-consistent:
//!   `u` is at least `t_lb` later), `c2g(u)` the time from `u` to its goal
//!   root along the reverse tree and `w` = `heuristic_weight` (1: GBRRT's
//!   `f = g + h`). PROP from that node towards `u`'s parent (the next node
//!   "down" the reverse tree) adds the best valid rolled-out primitive; when
//!   that parent (or `u`) is a goal root the target is the goal region at
//!   any time. A node may be exploited `exploit_repeats` times per heuristic
//!   value (its next child is the next-best primitive, as the first is now a
//!   duplicate); it comes back after that only with a better heuristic;
//! - exploration: `explore_candidates` random actions from the forward node
//!   nearest (time-consistent) to the sample, the one ending nearest the
//!   sample tried first ("a random action towards the sample").
//!
//! The heuristic is continuous: every new reverse node offers itself to the
//! forward nodes within `r_max` of it (and every new forward node looks for
//! reverse nodes within `r_max`), so heuristic values improve as the reverse
//! tree grows. Anytime: after a solution the time window is closed at its
//! arrival time and only pieces that can still beat it are added. The
//! window stops growing at `horizon`.

use std::collections::BTreeSet;

use dynoflux_dynamics::random::unit;
use dynoflux_dynamics::{Dynamics, RobotKind};
use rand_chacha::ChaCha8Rng;

use crate::context::{PlanningContext, Refusal};
use crate::params::{
    HEURISTIC_WEIGHT, PROBABILITY, ParamSpec, PrimitiveParams, ROLLOUT_T_MAX, SpaceTimeParams, or_robot_default,
};
use crate::strategy::{Flow, Strategy};
use crate::toolbox::expand::{Policy, PrimitiveExpansion};
use crate::toolbox::rollout::{Added, ForwardGrowth, Priority, Target, default_rollout_duration};
use crate::toolbox::tree::{NodeId, SpaceTimeMetric, SpaceTimeTree, TreePair};

crate::parameters! {
    /// The parameters of ST-GBRRT.
    pub struct StGbrrtParams {
        #[group]
        /// Primitive expansion of the reverse tree and PROP of the forward tree.
        primitives: PrimitiveParams = PrimitiveParams::DEFAULT,
        #[group]
        /// Space-time sampling.
        space_time: SpaceTimeParams = SpaceTimeParams::DEFAULT,
        /// A forward node takes its heuristic from reverse nodes within this d_Q; 0 = the robot's default
        /// (0.3, rotor 1.0).
        r_max: f64 = ParamSpec::new("model distance", 0.0, 0.0, 10.0),
        /// Probability of a random action rollout although a node could be exploited.
        p_explore: f64 = PROBABILITY.with_default(0.3),
        /// Random actions drawn per exploration; the one ending nearest the sample is tried first.
        explore_candidates: usize = ParamSpec::new("actions", 4.0, 1.0, 1e4),
        /// How often one forward node may be exploited with one heuristic value.
        exploit_repeats: u32 = ParamSpec::new("expansions", 3.0, 1.0, 1e3),
        /// Weight w of the cost-to-goal in f = t + w h.
        heuristic_weight: f64 = HEURISTIC_WEIGHT,
        /// Longest random action in seconds; 0 = the robot's default (2 s, rotor 0.3 s).
        rollout_t_max: f64 = ROLLOUT_T_MAX,
    }
}

/// How many nearby nodes of the other tree a new node looks at for the heuristic.
const HEURISTIC_NEIGHBOURS: usize = 8;

/// The default heuristic radius `r_max` (`d_Q`) for a model: the paper's
/// 0.3 for the unicycles and the car, 1.0 for the planar rotor, whose `d_Q`
/// adds up six components, so that forward nodes come within the radius of
/// reverse nodes at all (docs/results.md).
pub(crate) fn default_r_max(model: &dyn Dynamics) -> f64 {
    match RobotKind::from_dynobench_id(model.id()) {
        Ok(RobotKind::PlanarRotor) => 1.0,
        _ => 0.3,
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
    /// `f = t_v + w * (t_lb(v, u) + c2g(u))` \[s\].
    fn key(&self, model: &dyn Dynamics, fwd: &SpaceTimeTree, v: NodeId, rev: &SpaceTimeTree, u: NodeId) -> f64 {
        let dt = model.dt();
        let c2g = (rev.root_step(u) - rev.step(u)) as f64 * dt;
        let t_v = fwd.step(v) as f64 * dt;
        t_v + self.weight * (model.lower_bound_time(fwd.q(v), rev.q(u)) + c2g)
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
    fn forward_added(&mut self, model: &dyn Dynamics, fwd: &SpaceTimeTree, rev: &mut SpaceTimeTree, v: NodeId) {
        let (q, step) = (fwd.q(v).to_vec(), fwd.step(v));
        let mut near = Vec::new();
        rev.nearest_consistent(model, &q, step, HEURISTIC_NEIGHBOURS, &mut near);
        for u in near {
            if model.distance(&q, rev.q(u)) <= self.r_max {
                let key = self.key(model, fwd, v, rev, u);
                self.offer(v, key, u);
            }
        }
    }

    /// A new reverse node offers itself to the forward nodes within `r_max`.
    fn reverse_added(&mut self, model: &dyn Dynamics, fwd: &mut SpaceTimeTree, rev: &SpaceTimeTree, u: NodeId) {
        let (q, step) = (rev.q(u).to_vec(), rev.step(u));
        let mut near = Vec::new();
        fwd.nearest_consistent(model, &q, step, HEURISTIC_NEIGHBOURS, &mut near);
        for v in near {
            if model.distance(fwd.q(v), &q) <= self.r_max {
                let key = self.key(model, fwd, v, rev, u);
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

/// The search state of ST-GBRRT: the feasible forward tree, the reverse
/// tree of primitives from goal roots and the heuristic over the forward
/// nodes.
pub struct StGbrrt {
    params: StGbrrtParams,
    expansion: PrimitiveExpansion,
    growth: ForwardGrowth,
    guidance: Guidance,
    pub(super) trees: TreePair,
}

impl Strategy for StGbrrt {
    const NAME: &'static str = "st-gbrrt";
    type Params = StGbrrtParams;

    fn init(p: &StGbrrtParams, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) -> Result<Self, Refusal> {
        let model = ctx.model();
        let t_max = or_robot_default(p.rollout_t_max, || default_rollout_duration(model));
        let mut trees = TreePair::new(SpaceTimeMetric::new(model, p.space_time.lambda, true), model, ctx.start());
        let mut guidance = Guidance {
            heuristic: vec![None],
            open: BTreeSet::new(),
            r_max: or_robot_default(p.r_max, || default_r_max(model)),
            weight: p.heuristic_weight,
        };
        for u in ctx.open_window(&p.space_time, &mut trees.reverse, rng) {
            guidance.reverse_added(model, &mut trees.forward, &trees.reverse, u);
        }
        Ok(Self {
            params: *p,
            expansion: PrimitiveExpansion::new(&p.primitives),
            growth: ForwardGrowth::new(&p.primitives, t_max),
            guidance,
            trees,
        })
    }

    fn search(&mut self, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) -> Flow {
        let p = &self.params;
        let model = ctx.model();
        let (fwd, rev, guidance) = (&mut self.trees.forward, &mut self.trees.reverse, &mut self.guidance);
        let Some(sample) = ctx.sample(rng) else { return Flow::Continue };
        if let Some((before, upper)) = sample.grown {
            for u in ctx.add_goal_roots(rev, before, upper, rng) {
                guidance.reverse_added(model, fwd, rev, u);
            }
        }
        let step = sample.step;
        if !rev.is_empty()
            && let Some(u) = self.expansion.expand(ctx, rev, &sample.q, step, Policy::Best, rng)
        {
            guidance.reverse_added(model, fwd, rev, u);
        }
        let explore = guidance.open.is_empty() || unit(rng) < p.p_explore;
        let added: Option<Added> = if explore {
            let mut near = Vec::new();
            fwd.nearest_consistent(model, &sample.q, step, 1, &mut near);
            let target = Target::State { q: &sample.q, step };
            match near.first() {
                Some(&v) => self.growth.random_rollout(ctx, fwd, v, &target, p.explore_candidates, rng),
                None => None,
            }
        } else {
            match guidance.pop() {
                Some((v, u)) => {
                    let target = rev.parent(u).unwrap_or(u);
                    let (tq, ts) = (rev.q(target).to_vec(), rev.step(target));
                    // The last step down the reverse tree aims at the goal region, at any time.
                    let target = match rev.parent(target) {
                        None => Target::Goal { q: ctx.goal(), step: ts },
                        Some(_) => Target::State { q: &tq, step: ts },
                    };
                    let added = self.growth.prop_from(ctx, fwd, v, &target).added;
                    if added.is_some() {
                        guidance.reuse(v, p.exploit_repeats);
                    }
                    added
                }
                None => None,
            }
        };
        let Some(added) = added else { return Flow::Continue };
        if !added.goal {
            guidance.forward_added(model, fwd, rev, added.node);
            return Flow::Continue;
        }
        if let Some(controls) = fwd.branch_controls(added.node) {
            ctx.accept(&controls);
        }
        Flow::Continue
    }

    fn tree_sizes(&self) -> (usize, usize) {
        self.trees.sizes()
    }
}
