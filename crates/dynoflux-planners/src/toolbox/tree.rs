//! Space-time search trees with time-consistent nearest neighbours.
//!
//! A node is a state `q` at a clock time `step * dt` \[s\] on the model's time
//! grid (jumps are rounded up to whole steps, so every node of every tree lies
//! on the grid the final trajectory uses), named by a [`NodeId`] that is only
//! meaningful in its own tree. Invariant: nodes are only added, and the k-d
//! index always holds exactly the tree's nodes (the node list is private, so
//! nothing else can change it). Nearest-neighbour candidates come
//! from a kiddo k-d tree over an embedding of `(q, t)`: each real component
//! scaled by its `d_Q` weight, each angle as `(w cos, w sin)`, all times
//! `(1 - lambda)`, and the time as `lambda * t`. The candidates are then ranked
//! by the exact pseudometric `(1 - lambda) d_Q + lambda |dt|` and filtered for
//! time consistency. Time consistency uses the model's Dynobench lower-bound
//! time; for the planar rotor that is a heuristic rather than a true bound
//! (its divisors are below the accelerations the dynamics reach, see the
//! dynamics tests), so a few reachable pairs are treated as unreachable: we
//! keep Dynobench's definition. A tiny deterministic tie-breaker (`id * 1e-12`) on every
//! coordinate keeps kiddo's buckets splittable when many nodes share a value
//! (grid times, zero velocities).

use std::num::NonZeroUsize;

use dynoflux_dynamics::{Dynamics, MAX_NX, Offset};
use kiddo::{MutableKdTree, SquaredEuclidean};

/// Which way a tree grows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum TreeDirection {
    /// From the start, forward in time.
    Forward,
    /// From goal roots, backward in time (reversed primitives).
    Reverse,
}

/// How a node was reached from its parent.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Edge {
    /// A root (the start, or a goal root).
    Root,
    /// A delta-discontinuity-bounded primitive: `jump_steps` steps of jump,
    /// then the primitive moved by `offset` (forward: parent -> jump ->
    /// primitive -> node; reverse: node -> primitive -> jump -> parent).
    Primitive {
        /// Index into the primitive set.
        index: u32,
        /// The offset that placed the primitive.
        offset: Offset,
        /// Whole time steps charged for the jump (>= ceil(t_lb / dt)).
        jump_steps: u32,
    },
    /// A feasible rollout from the parent (PROP or a random action); the
    /// controls are `controls[start..start + len * nu]` of the tree.
    Rollout {
        /// First control value in the tree's control buffer.
        start: u32,
        /// Number of steps.
        len: u32,
    },
}

/// The id of a node in one tree: its insertion index. Ids are only
/// meaningful for the tree that returned them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct NodeId(u32);

impl NodeId {
    /// The position of the node in its tree's insertion order.
    pub(crate) fn index(self) -> usize {
        self.0 as usize
    }
}

/// One node of a tree.
#[derive(Clone, Debug, PartialEq)]
struct Node {
    /// State (first `nx` entries).
    q: [f64; MAX_NX],
    /// Clock time in steps of `dt` from the start (`t = step * dt`).
    step: i64,
    /// Parent node (towards the root).
    parent: Option<NodeId>,
    /// How this node was reached.
    edge: Edge,
    /// The root this node descends from (goal roots differ in time).
    root: NodeId,
}

/// Embedding and metric of the space-time pseudometric for one model.
#[derive(Clone, Debug)]
pub(crate) struct SpaceTimeMetric {
    parts: Vec<(usize, f64, bool)>,
    lambda: f64,
    dt: f64,
    dims: usize,
    timed: bool,
}

impl SpaceTimeMetric {
    /// The metric with weight `lambda` in `[0, 1)` on time; `timed = false`
    /// gives the plain `d_Q` of the naive planner (no time coordinate, no
    /// time consistency).
    pub(crate) fn new(model: &dyn Dynamics, lambda: f64, timed: bool) -> Self {
        let nx = model.nx();
        let zero = [0.0; MAX_NX];
        let mut parts = Vec::new();
        let mut dims = 0;
        for i in 0..nx {
            let is_angle = model.angle_indices().contains(&i);
            let mut e = zero;
            let h = 0.5;
            e[i] = h;
            let w = model.distance(&zero[..nx], &e[..nx]) / h;
            parts.push((i, w, is_angle));
            dims += if is_angle { 2 } else { 1 };
        }
        dims += 1;
        Self { parts, lambda: if timed { lambda } else { 0.0 }, dt: model.dt(), dims, timed }
    }

    /// Number of embedding coordinates (state parts plus time).
    pub(crate) fn dims(&self) -> usize {
        self.dims
    }

    /// Whether time is a dimension.
    pub(crate) fn timed(&self) -> bool {
        self.timed
    }

    /// The time weight lambda.
    #[cfg(test)]
    fn lambda(&self) -> f64 {
        self.lambda
    }

    /// `(1 - lambda) d_Q(a, b) + lambda |t_b - t_a|` (times in steps).
    pub(crate) fn distance(&self, model: &dyn Dynamics, a: &[f64], sa: i64, b: &[f64], sb: i64) -> f64 {
        (1.0 - self.lambda) * model.distance(a, b) + self.lambda * ((sb - sa) as f64 * self.dt).abs()
    }

    fn embed(&self, q: &[f64], step: i64, tie: f64, out: &mut [f64; 9]) {
        let s = 1.0 - self.lambda;
        let mut j = 0;
        for &(i, w, is_angle) in &self.parts {
            if is_angle {
                let (sn, c) = q[i].sin_cos();
                out[j] = s * w * c + tie;
                out[j + 1] = s * w * sn + tie;
                j += 2;
            } else {
                out[j] = s * w * q[i] + tie;
                j += 1;
            }
        }
        out[j] = self.lambda * step as f64 * self.dt + tie;
    }
}

macro_rules! kd {
    ($($v:ident = $k:literal),*) => {
        enum Kd { $($v(MutableKdTree<f64, $k>),)* }

        impl Kd {
            fn new(dims: usize) -> Kd {
                match dims {
                    $($k => Kd::$v(MutableKdTree::default()),)*
                    _ => panic!("unsupported embedding dimension {dims}"),
                }
            }

            fn add(&mut self, p: &[f64; 9], item: u32) -> Result<(), String> {
                match self {
                    $(Kd::$v(t) => {
                        let mut a = [0.0; $k];
                        a.copy_from_slice(&p[..$k]);
                        t.add(&a, item).map_err(|e| format!("{e:?}"))
                    })*
                }
            }

            fn nearest(&self, p: &[f64; 9], n: usize, out: &mut Vec<u32>) {
                out.clear();
                let Some(n) = NonZeroUsize::new(n) else { return };
                match self {
                    $(Kd::$v(t) => {
                        let mut a = [0.0; $k];
                        a.copy_from_slice(&p[..$k]);
                        for r in t.query(&a).nearest_n::<SquaredEuclidean<f64>>(n).execute() {
                            out.push(r.item);
                        }
                    })*
                }
            }
        }
    };
}

kd!(K3 = 3, K4 = 4, K5 = 5, K6 = 6, K7 = 7, K8 = 8, K9 = 9);

/// A space-time tree: nodes, the rollout controls of its feasible edges, and
/// the nearest-neighbour index over the nodes. Nodes are added one by one
/// and removed only all at once by [`retain`](Self::retain), which rebuilds
/// the index, so the index always holds exactly the nodes.
pub(crate) struct SpaceTimeTree {
    direction: TreeDirection,
    /// All nodes; index = node id.
    nodes: Vec<Node>,
    /// Controls of `Edge::Rollout` edges, flat.
    controls: Vec<f64>,
    metric: SpaceTimeMetric,
    kd: Kd,
    nx: usize,
    nu: usize,
    scratch: Vec<u32>,
}

/// Inserting into the k-d tree failed (kiddo's bucket could not split).
#[derive(Debug, thiserror::Error)]
#[error("nearest-neighbour index rejected node {node}: {reason}")]
pub(crate) struct TreeError {
    node: u32,
    reason: String,
}

impl SpaceTimeTree {
    /// An empty tree for `model`'s states and controls.
    pub(crate) fn new(direction: TreeDirection, metric: SpaceTimeMetric, model: &dyn Dynamics) -> Self {
        let kd = Kd::new(metric.dims());
        let (nx, nu) = (model.nx(), model.nu());
        Self { direction, nodes: Vec::new(), controls: Vec::new(), metric, kd, nx, nu, scratch: Vec::new() }
    }

    /// Which way the tree grows.
    pub(crate) fn direction(&self) -> TreeDirection {
        self.direction
    }

    /// Number of nodes.
    pub(crate) fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the tree has no node.
    pub(crate) fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The ids of the nodes from insertion index `first` on, in insertion order.
    #[cfg(test)]
    pub(crate) fn ids_from(&self, first: usize) -> impl Iterator<Item = NodeId> + use<> {
        (first as u32..self.nodes.len() as u32).map(NodeId)
    }

    /// The metric.
    pub(crate) fn metric(&self) -> &SpaceTimeMetric {
        &self.metric
    }

    fn node(&self, i: NodeId) -> &Node {
        &self.nodes[i.index()]
    }

    /// State of node `i`.
    pub(crate) fn q(&self, i: NodeId) -> &[f64] {
        &self.node(i).q[..self.nx]
    }

    /// Clock time of node `i` in steps of `dt` from the start.
    pub(crate) fn step(&self, i: NodeId) -> i64 {
        self.node(i).step
    }

    /// Parent of node `i` (`None` for a root).
    pub(crate) fn parent(&self, i: NodeId) -> Option<NodeId> {
        self.node(i).parent
    }

    /// The root node `i` descends from.
    pub(crate) fn root(&self, i: NodeId) -> NodeId {
        self.node(i).root
    }

    /// Clock time in steps of the root node `i` descends from (for a reverse
    /// tree: the arrival time of the goal root).
    pub(crate) fn root_step(&self, i: NodeId) -> i64 {
        self.step(self.root(i))
    }

    /// How node `i` was reached from its parent.
    pub(crate) fn edge(&self, i: NodeId) -> &Edge {
        &self.node(i).edge
    }

    /// The controls of node `i`'s edge if it is an `Edge::Rollout` (flat, `len * nu`).
    pub(crate) fn rollout_controls(&self, i: NodeId) -> Option<&[f64]> {
        match *self.edge(i) {
            Edge::Rollout { start, len } => {
                Some(&self.controls[start as usize..start as usize + len as usize * self.nu])
            }
            _ => None,
        }
    }

    /// Adds a node and returns its id.
    pub(crate) fn add(
        &mut self,
        q: &[f64],
        step: i64,
        parent: Option<NodeId>,
        edge: Edge,
    ) -> Result<NodeId, TreeError> {
        let id = NodeId(self.nodes.len() as u32);
        let mut qa = [0.0; MAX_NX];
        qa[..self.nx].copy_from_slice(&q[..self.nx]);
        let root = match parent {
            Some(p) => self.root(p),
            None => id,
        };
        let mut e = [0.0; 9];
        self.metric.embed(q, step, id.0 as f64 * 1e-12, &mut e);
        self.kd.add(&e, id.0).map_err(|reason| TreeError { node: id.0, reason })?;
        self.nodes.push(Node { q: qa, step, parent, edge, root });
        Ok(id)
    }

    /// Adds a node reached from `parent` by the feasible rollout of
    /// `controls` (flat, whole steps): an `Edge::Rollout` whose controls the
    /// tree keeps.
    pub(crate) fn add_rollout(
        &mut self,
        q: &[f64],
        step: i64,
        parent: NodeId,
        controls: &[f64],
    ) -> Result<NodeId, TreeError> {
        let start = self.controls.len();
        self.controls.extend_from_slice(controls);
        let edge = Edge::Rollout { start: start as u32, len: (controls.len() / self.nu) as u32 };
        self.add(q, step, Some(parent), edge).inspect_err(|_| self.controls.truncate(start))
    }

    /// Whether this tree's node `i` can be connected with target `(q, step)`
    /// respecting time: forward trees need the target later by at least
    /// `t_lb(node, target)`, reverse trees earlier by `t_lb(target, node)`.
    pub(crate) fn consistent(&self, model: &dyn Dynamics, i: NodeId, q: &[f64], step: i64) -> bool {
        if !self.metric.timed {
            return true;
        }
        let n = self.node(i);
        let dt = model.dt();
        match self.direction {
            TreeDirection::Forward => {
                step >= n.step && model.lower_bound_time(&n.q[..self.nx], q) <= (step - n.step) as f64 * dt + 1e-9
            }
            TreeDirection::Reverse => {
                step <= n.step && model.lower_bound_time(q, &n.q[..self.nx]) <= (n.step - step) as f64 * dt + 1e-9
            }
        }
    }

    /// Up to `k` nearest nodes to `(q, step)` by the pseudometric among the
    /// time-consistent ones, nearest first. Looks at `2k + 6` embedding
    /// candidates; if none is consistent it widens once to 4 times as many,
    /// then gives up (the sample is then unreachable from near nodes, and a
    /// new sample is cheaper than a wider search).
    pub(crate) fn nearest_consistent(
        &mut self,
        model: &dyn Dynamics,
        q: &[f64],
        step: i64,
        k: usize,
        out: &mut Vec<NodeId>,
    ) {
        out.clear();
        let mut e = [0.0; 9];
        self.metric.embed(q, step, 0.0, &mut e);
        let mut n = 2 * k + 6;
        for _widen in 0..2 {
            let mut cands = std::mem::take(&mut self.scratch);
            self.kd.nearest(&e, n.min(self.nodes.len()), &mut cands);
            let mut scored: Vec<(f64, NodeId)> = cands
                .iter()
                .map(|&i| NodeId(i))
                .filter(|&i| self.consistent(model, i, q, step))
                .map(|i| {
                    let nd = self.node(i);
                    (self.metric.distance(model, &nd.q[..self.nx], nd.step, q, step), i)
                })
                .collect();
            self.scratch = cands;
            if !scored.is_empty() {
                scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                out.extend(scored.iter().take(k).map(|&(_, i)| i));
                return;
            }
            if n >= self.nodes.len() {
                return;
            }
            n *= 4;
        }
    }

    /// The nearest node by the pseudometric (ignoring time consistency) and
    /// its distance, or `None` for an empty tree.
    pub(crate) fn nearest_any(&mut self, model: &dyn Dynamics, q: &[f64], step: i64) -> Option<(NodeId, f64)> {
        let mut e = [0.0; 9];
        self.metric.embed(q, step, 0.0, &mut e);
        let mut cands = std::mem::take(&mut self.scratch);
        self.kd.nearest(&e, 8.min(self.nodes.len()), &mut cands);
        let best = cands
            .iter()
            .map(|&i| {
                let nd = self.node(NodeId(i));
                (self.metric.distance(model, &nd.q[..self.nx], nd.step, q, step), NodeId(i))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        self.scratch = cands;
        best.map(|(d, i)| (i, d))
    }

    /// Keeps the nodes that `keep` accepts and whose parent is kept (a root
    /// needs only `keep`), drops the others, renumbers the kept ones in
    /// their insertion order and rebuilds the nearest-neighbour index.
    /// Returns the new id of every old node (`None`: dropped), indexed by the
    /// old id. The rollout controls of dropped edges stay in the buffer
    /// (kept edges still point into it); the tree only shrinks in nodes.
    pub(crate) fn retain(&mut self, keep: impl Fn(&Self, NodeId) -> bool) -> Result<Vec<Option<NodeId>>, TreeError> {
        let mut map: Vec<Option<NodeId>> = Vec::with_capacity(self.nodes.len());
        let mut kept: Vec<Node> = Vec::new();
        for (i, node) in self.nodes.iter().enumerate() {
            // Parents come before their children, so `map` already knows them.
            let parent_dropped = node.parent.is_some_and(|p| map[p.index()].is_none());
            if parent_dropped || !keep(self, NodeId(i as u32)) {
                map.push(None);
                continue;
            }
            let id = NodeId(kept.len() as u32);
            let parent = node.parent.and_then(|p| map[p.index()]);
            let root = if parent.is_some() { map[node.root.index()].expect("a kept node's root is kept") } else { id };
            kept.push(Node { parent, root, ..node.clone() });
            map.push(Some(id));
        }
        let mut kd = Kd::new(self.metric.dims());
        let mut e = [0.0; 9];
        for (i, node) in kept.iter().enumerate() {
            self.metric.embed(&node.q[..self.nx], node.step, i as f64 * 1e-12, &mut e);
            kd.add(&e, i as u32).map_err(|reason| TreeError { node: i as u32, reason })?;
        }
        self.nodes = kept;
        self.kd = kd;
        Ok(map)
    }

    /// Node ids from `i` up to its root, `i` first.
    pub(crate) fn branch(&self, mut i: NodeId) -> Vec<NodeId> {
        let mut out = vec![i];
        while let Some(p) = self.parent(i) {
            out.push(p);
            i = p;
        }
        out
    }

    /// The controls from the root to `node` (flat), or `None` if an edge on
    /// the branch is not an `Edge::Rollout` (then the branch does not replay).
    pub(crate) fn branch_controls(&self, node: NodeId) -> Option<Vec<f64>> {
        let mut ids = self.branch(node);
        ids.reverse();
        let mut out = Vec::new();
        for &c in &ids[1..] {
            out.extend_from_slice(self.rollout_controls(c)?);
        }
        Some(out)
    }
}

/// A planner's two trees: the forward tree rooted at the start at `t = 0`
/// and the reverse tree (goal roots are added by the planner).
pub(crate) struct TreePair {
    /// Grows from the start, forward in time.
    pub(crate) forward: SpaceTimeTree,
    /// Grows from goal roots, backward in time.
    pub(crate) reverse: SpaceTimeTree,
}

impl TreePair {
    /// Both trees with `metric`, the start as the forward tree's root.
    pub(crate) fn new(metric: SpaceTimeMetric, model: &dyn Dynamics, start: &[f64]) -> Self {
        let mut forward = SpaceTimeTree::new(TreeDirection::Forward, metric.clone(), model);
        let _ = forward.add(start, 0, None, Edge::Root);
        Self { forward, reverse: SpaceTimeTree::new(TreeDirection::Reverse, metric, model) }
    }

    /// `(the tree to grow, the other)`: forward first or reverse first.
    pub(crate) fn ordered(&mut self, forward_first: bool) -> (&mut SpaceTimeTree, &mut SpaceTimeTree) {
        match forward_first {
            true => (&mut self.forward, &mut self.reverse),
            false => (&mut self.reverse, &mut self.forward),
        }
    }

    /// The numbers of nodes `(forward, reverse)`.
    pub(crate) fn sizes(&self) -> (usize, usize) {
        (self.forward.len(), self.reverse.len())
    }
}

/// `ceil(log(n + 1))`, at least 1: how many neighbours Expand tries.
pub(crate) fn expand_k(n: usize) -> usize {
    ((n as f64 + 1.0).ln().ceil() as usize).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use dynoflux_dynamics::RobotKind;

    #[test]
    fn a_node_in_the_future_is_never_a_forward_parent() {
        let m = RobotKind::Unicycle1.model();
        let mut t = SpaceTimeTree::new(TreeDirection::Forward, SpaceTimeMetric::new(m.as_ref(), 0.2, true), m.as_ref());
        // Nodes at the same place at steps 0, 10, ..., 190; and some elsewhere.
        for k in 0..20 {
            t.add(&[1.0, 1.0, 0.0], k * 10, None, Edge::Root).unwrap();
            t.add(&[1.0 + 0.05 * k as f64, 2.0, 0.3], k * 10, None, Edge::Root).unwrap();
        }
        let mut out = Vec::new();
        for target_step in [0, 5, 55, 100, 250] {
            t.nearest_consistent(m.as_ref(), &[1.2, 1.0, 0.0], target_step, 5, &mut out);
            // At step 0 nothing is consistent: the nearest node is 0.4 s away.
            assert_eq!(out.is_empty(), target_step == 0, "target step {target_step}");
            for &i in &out {
                let step = t.step(i);
                assert!(step <= target_step, "node at step {step} offered for a target at {target_step}");
                let dt_avail = (target_step - step) as f64 * m.dt();
                assert!(m.lower_bound_time(t.q(i), &[1.2, 1.0, 0.0]) <= dt_avail + 1e-9);
            }
        }
        // Reverse trees: only nodes later than the target.
        let mut r = SpaceTimeTree::new(TreeDirection::Reverse, SpaceTimeMetric::new(m.as_ref(), 0.2, true), m.as_ref());
        for k in 0..20 {
            r.add(&[1.0, 1.0, 0.0], k * 10, None, Edge::Root).unwrap();
        }
        r.nearest_consistent(m.as_ref(), &[1.0, 1.0, 0.0], 55, 20, &mut out);
        assert!(out.iter().all(|&i| r.step(i) >= 55));
        assert_eq!(out.len(), 14);
    }

    #[test]
    fn the_same_state_at_another_time_is_not_a_duplicate_in_space_time() {
        let m = RobotKind::Unicycle1.model();
        let delta = 0.3;
        let q = [1.0, 1.0, 0.0];
        let mut st =
            SpaceTimeTree::new(TreeDirection::Forward, SpaceTimeMetric::new(m.as_ref(), 0.2, true), m.as_ref());
        st.add(&q, 0, None, Edge::Root).unwrap();
        // 5 s later: pseudometric 0.2 * 5 = 1.0 > delta / 2.
        let (_, d) = st.nearest_any(m.as_ref(), &q, 50).unwrap();
        assert!(d > 0.5 * delta);
        // In state space (the naive planner) it is a duplicate: this is Remark 1.
        let mut naive =
            SpaceTimeTree::new(TreeDirection::Forward, SpaceTimeMetric::new(m.as_ref(), 0.2, false), m.as_ref());
        naive.add(&q, 0, None, Edge::Root).unwrap();
        let (_, d) = naive.nearest_any(m.as_ref(), &q, 50).unwrap();
        assert!(d < 0.5 * delta);
        assert_eq!(naive.metric().lambda(), 0.0);
    }

    #[test]
    fn retain_drops_subtrees_renumbers_and_reindexes() {
        let m = RobotKind::Unicycle1.model();
        let mut t = SpaceTimeTree::new(TreeDirection::Forward, SpaceTimeMetric::new(m.as_ref(), 0.2, true), m.as_ref());
        let u = |v: f64| [v, 0.0].repeat(10);
        let a = t.add(&[0.0, 0.0, 0.0], 0, None, Edge::Root).unwrap();
        let b = t.add_rollout(&[1.0, 0.0, 0.0], 10, a, &u(0.1)).unwrap();
        let d = t.add_rollout(&[0.0, 1.0, 0.0], 10, a, &u(0.2)).unwrap();
        let _c = t.add_rollout(&[2.0, 0.0, 0.0], 20, b, &u(0.3)).unwrap();
        let _e = t.add_rollout(&[0.0, 2.0, 0.0], 20, d, &u(0.4)).unwrap();
        let f = t.add(&[5.0, 5.0, 0.0], 0, None, Edge::Root).unwrap();
        let _g = t.add_rollout(&[5.0, 6.0, 0.0], 10, f, &u(0.5)).unwrap();
        // Drop d and f: e and g go with them although `keep` accepts them.
        let map = t.retain(|_, i| i != d && i != f).unwrap();
        let kept: Vec<Option<u32>> = map.iter().map(|n| n.map(|n| n.0)).collect();
        assert_eq!(kept, vec![Some(0), Some(1), None, Some(2), None, None, None]);
        assert_eq!(t.len(), 3);
        let (na, nb, nc) = (NodeId(0), NodeId(1), NodeId(2));
        assert_eq!(t.parent(nc), Some(nb));
        assert_eq!(t.parent(nb), Some(na));
        assert_eq!((t.root(nc), t.root(na)), (na, na));
        assert_eq!((t.q(nc), t.step(nc)), (&[2.0, 0.0, 0.0][..], 20));
        // The kept edges still find their controls.
        assert_eq!(t.rollout_controls(nc), Some(&u(0.3)[..]));
        assert_eq!(t.branch_controls(nc), Some([u(0.1), u(0.3)].concat()));
        // The index holds exactly the kept nodes: near e's place, the nearest is a kept node.
        let (near, _) = t.nearest_any(m.as_ref(), &[0.0, 2.0, 0.0], 20).unwrap();
        assert!(near.index() < 3);
        let mut out = Vec::new();
        t.nearest_consistent(m.as_ref(), &[5.0, 6.5, 0.0], 200, 5, &mut out);
        assert!(out.iter().all(|i| i.index() < 3), "{out:?}");
        // New nodes continue the numbering.
        let h = t.add_rollout(&[3.0, 0.0, 0.0], 30, nc, &u(0.6)).unwrap();
        assert_eq!((h.0, t.root(h)), (3, na));
    }

    #[test]
    fn many_nodes_on_grid_times_and_equal_values_insert_fine() {
        let m = RobotKind::Unicycle2.model();
        let mut t = SpaceTimeTree::new(TreeDirection::Forward, SpaceTimeMetric::new(m.as_ref(), 0.2, true), m.as_ref());
        for i in 0..2000 {
            // Constant velocities and only 4 distinct times: kiddo needs the tie-breaker.
            t.add(&[(i % 7) as f64, (i % 5) as f64, 0.0, 0.0, 0.0], (i % 4) as i64, None, Edge::Root).unwrap();
        }
        assert_eq!(t.len(), 2000);
        assert_eq!(expand_k(0), 1);
        assert_eq!(expand_k(2000), 8);
    }
}
