//! The bidirectional Db-RRT round shared by the discontinuity-bounded
//! planners: Expand one tree towards a target with RAND, Connect the other
//! tree towards the new node with BEST, and report the pair of nodes where
//! the trees meet within `delta`.
//!
//! Invariant: each meeting pair is reported once (the pairs already
//! reported are remembered), so the expensive step after it (assembling and
//! repairing a path) never runs twice on the same connection.

use std::collections::HashSet;

use rand_chacha::ChaCha8Rng;

use crate::context::PlanningContext;
use crate::params::PrimitiveParams;
use crate::toolbox::expand::{Policy, PrimitiveExpansion};
use crate::toolbox::tree::{NodeId, SpaceTimeTree, TreeError, TreePair};

/// A start tree and a goal tree grown towards each other with primitives.
pub(crate) struct Bidirectional {
    /// How both trees are expanded.
    pub(crate) expansion: PrimitiveExpansion,
    /// The trees.
    pub(crate) trees: TreePair,
    /// Discontinuity bound delta of a meeting (model distance).
    delta: f64,
    /// Most expansions of one Connect.
    connect_steps: usize,
    /// Meeting pairs `(forward node, reverse node)` already reported.
    reported: HashSet<(NodeId, NodeId)>,
}

impl Bidirectional {
    /// The search over `trees`, expanded with `primitives` (the reverse
    /// tree possibly against another world, see [`PrimitiveExpansion`]) and
    /// Connect limited to `connect_steps` expansions.
    pub(crate) fn new(
        trees: TreePair,
        expansion: PrimitiveExpansion,
        primitives: &PrimitiveParams,
        connect_steps: usize,
    ) -> Self {
        Self { expansion, trees, delta: primitives.delta, connect_steps, reported: HashSet::new() }
    }

    /// One space-time round as ST-Db-RRT makes it: a sample of the
    /// context's time window (goal roots added first when the window grew),
    /// then a [`round`](Self::round) that grows the forward tree first on odd
    /// iterations and the reverse tree first on even ones. Once a solution
    /// exists, only meetings whose goal root arrives before it count: no other
    /// can improve on it. Returns the new meeting pair, if any.
    pub(crate) fn sampled_round(
        &mut self,
        ctx: &mut PlanningContext<'_>,
        rng: &mut ChaCha8Rng,
    ) -> Option<(NodeId, NodeId)> {
        let sample = ctx.sample(rng)?;
        if let Some((before, upper)) = sample.grown {
            ctx.add_goal_roots(&mut self.trees.reverse, before, upper, rng);
        }
        let forward_first = ctx.iterations() % 2 == 1;
        let best = ctx.best_steps();
        let improves = |trees: &TreePair, _, ri| best.is_none_or(|best| trees.reverse.root_step(ri) < best);
        self.round(ctx, forward_first, (&sample.q, sample.step), rng, improves)
    }

    /// Drops the nodes of both trees that `keep_forward` and `keep_reverse`
    /// refuse, with their subtrees (see [`SpaceTimeTree::retain`]); the
    /// remembered meeting pairs follow the new ids, and pairs with a dropped
    /// node are forgotten. A tree whose index cannot be rebuilt stays as it
    /// was (the error is returned; the search can go on).
    pub(crate) fn prune(
        &mut self,
        keep_forward: impl Fn(&SpaceTimeTree, NodeId) -> bool,
        keep_reverse: impl Fn(&SpaceTimeTree, NodeId) -> bool,
    ) -> Result<(), TreeError> {
        let forward = self.trees.forward.retain(keep_forward);
        let reverse = self.trees.reverse.retain(keep_reverse);
        let new_id = |map: &Result<Vec<Option<NodeId>>, TreeError>, i: NodeId| match map {
            Ok(map) => map[i.index()],
            Err(_) => Some(i),
        };
        self.reported =
            self.reported.iter().filter_map(|&(f, r)| Some((new_id(&forward, f)?, new_id(&reverse, r)?))).collect();
        forward.and(reverse).map(|_| ())
    }

    /// One round towards `(target, step)`: the forward tree grows if
    /// `forward_first`, else the reverse tree. Returns the new meeting pair
    /// `(forward node, reverse node)`, if the other tree's nearest
    /// time-consistent node to the new node is within `delta`, the pair was
    /// not reported before and `admissible` accepts it (a pair it refuses is
    /// not remembered).
    pub(crate) fn round(
        &mut self,
        ctx: &mut PlanningContext<'_>,
        forward_first: bool,
        (target, step): (&[f64], i64),
        rng: &mut ChaCha8Rng,
        admissible: impl Fn(&TreePair, NodeId, NodeId) -> bool,
    ) -> Option<(NodeId, NodeId)> {
        let model = ctx.model();
        let (a, b) = self.trees.ordered(forward_first);
        if a.is_empty() || b.is_empty() {
            return None;
        }
        let new = self.expansion.expand(ctx, a, target, step, Policy::Rand, rng)?;
        let (q, s) = (a.q(new).to_vec(), a.step(new));
        self.expansion.connect(ctx, b, (&q, s), self.connect_steps, rng);
        let mut near = Vec::new();
        b.nearest_consistent(model, &q, s, 1, &mut near);
        let other = *near.first()?;
        if model.distance(b.q(other), &q) > self.delta {
            return None;
        }
        let pair = if forward_first { (new, other) } else { (other, new) };
        (admissible(&self.trees, pair.0, pair.1) && self.reported.insert(pair)).then_some(pair)
    }
}
