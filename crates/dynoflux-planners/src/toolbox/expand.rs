//! Expand and Connect with motion primitives (planners.md section 2.3).
//!
//! Applying a primitive at a forward node `(q, step)`: its first state is
//! moved onto `q`'s invariant components; the remaining gap is the
//! discontinuity (at most `delta` in `d_Q`), charged
//! `ceil(t_lb(q, first) / dt)` whole steps of time; the primitive's states
//! follow at one step each. A reverse node is reached the other way round:
//! the primitive's last state is moved onto the node, and its first state
//! becomes the new node, earlier in time. Every state of an applied primitive
//! is checked at its own time: inside the world, collision-free against
//! static and moving obstacles, within the model's state bounds (the car's
//! hitch limit included).
//!
//! Policies (paper, section IV-C): RAND tries the applicable primitives in
//! random order, BEST in order of the landing state's pseudometric distance
//! to the target, PROP like BEST but re-rolls the primitive's controls from
//! the node itself (feasible, no discontinuity). Each neighbour tries at most
//! `max_tries` primitives (a choice: RAND's "first valid" would otherwise
//! collision-check hundreds of candidates in cluttered places).

use dynoflux_collision::World;
use dynoflux_dynamics::{Dynamics, MAX_NX, Offset};
use rand_chacha::ChaCha8Rng;

use crate::library::MotionLibrary;
use crate::outcome::Stats;
use crate::toolbox::tree::{Edge, NodeId, SpaceTimeTree, TreeDirection, expand_k};

/// Primitive selection policy of an Expand (PROP, which re-rolls the
/// controls from the node, lives with the feasible forward growth in
/// `rollout`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Policy {
    /// A random applicable primitive, as a delta-bounded jump.
    Rand,
    /// The applicable primitive landing nearest the target, as a jump.
    Best,
}

/// Everything an expansion needs besides the tree.
pub(crate) struct ExpandContext<'a> {
    /// Robot model.
    pub(crate) model: &'a dyn Dynamics,
    /// The world forward nodes are checked against (all obstacles).
    pub(crate) world: &'a World,
    /// The world reverse nodes are checked against: the same world for
    /// space-time planners, the static obstacles only for the naive planner.
    pub(crate) reverse_world: &'a World,
    /// Primitives and lookups.
    pub(crate) library: &'a MotionLibrary<'a>,
    /// Discontinuity bound delta (model distance).
    pub(crate) delta: f64,
    /// Primitives tried per neighbour.
    pub(crate) max_tries: usize,
    /// Start state (reverse nodes must stay reachable from it in time).
    pub(crate) start: &'a [f64],
    /// Goal state (forward nodes must be able to improve on `best_steps`).
    pub(crate) goal: &'a [f64],
    /// Arrival step of the best solution so far, if any.
    pub(crate) best_steps: Option<i64>,
}

/// An applied primitive before it becomes a node.
struct Candidate {
    landing: Vec<f64>,
    step: i64,
    edge: Edge,
    states: Vec<f64>,
}

impl ExpandContext<'_> {
    fn nx(&self) -> usize {
        self.model.nx()
    }

    /// Checks a sequence of states at steps `first_step, first_step + 1, ...`.
    /// (The naive planner's reverse world holds static obstacles only, so the
    /// meaningless times of its reverse nodes do not matter there.)
    fn states_valid(&self, world: &World, states: &[f64], first_step: i64, stats: &mut Stats) -> bool {
        let nx = self.nx();
        let dt = self.model.dt();
        let n = states.len() / nx;
        for k in 0..n {
            if self.model.state_violation(&states[k * nx..(k + 1) * nx]) > 0.0 {
                return false;
            }
        }
        let hit = world.first_collision(self.model, states, first_step as f64 * dt, dt);
        stats.collision_checks += hit.map_or(n, |i| i + 1) as u64;
        hit.is_none()
    }

    fn jump_steps(&self, from: &[f64], to: &[f64]) -> i64 {
        let t = self.model.lower_bound_time(from, to);
        let s = (t / self.model.dt() - 1e-9).ceil();
        s.max(0.0) as i64
    }

    /// The primitive `index` applied as a jump at node `(q, step)` of a tree
    /// growing in `direction`: its states, the landing state/step and the edge.
    fn apply(&self, direction: TreeDirection, q: &[f64], step: i64, index: u32) -> Candidate {
        let nx = self.nx();
        let dt = self.model.dt();
        let prim = &self.library.set.primitives[index as usize];
        let n = prim.n_steps();
        match direction {
            TreeDirection::Forward => {
                let off = self.model.offset_to(q, prim.first(), 0.0);
                let states = applied_states(self.model, self.library, index, &off);
                let jump = self.jump_steps(q, &states[..nx]);
                let landing = states[n * nx..].to_vec();
                Candidate {
                    landing,
                    step: step + jump + n as i64,
                    edge: Edge::Primitive { index, offset: off, jump_steps: jump as u32 },
                    states,
                }
            }
            TreeDirection::Reverse => {
                let off = self.model.offset_to(q, prim.last(), n as f64 * dt);
                let states = applied_states(self.model, self.library, index, &off);
                let jump = self.jump_steps(&states[n * nx..], q);
                let landing = states[..nx].to_vec();
                Candidate {
                    landing,
                    step: step - jump - n as i64,
                    edge: Edge::Primitive { index, offset: off, jump_steps: jump as u32 },
                    states,
                }
            }
        }
    }

    /// Only the landing state and step of applying primitive `index` as a
    /// jump (what BEST and PROP order by), without building the states.
    fn landing(&self, direction: TreeDirection, q: &[f64], step: i64, index: u32) -> ([f64; MAX_NX], i64) {
        let nx = self.nx();
        let dt = self.model.dt();
        let prim = &self.library.set.primitives[index as usize];
        let n = prim.n_steps();
        let mut out = [0.0; MAX_NX];
        match direction {
            TreeDirection::Forward => {
                let off = self.model.offset_to(q, prim.first(), 0.0);
                let mut first = [0.0; MAX_NX];
                first[..nx].copy_from_slice(prim.first());
                self.model.shift_state(&mut first[..nx], &off, 0.0);
                out[..nx].copy_from_slice(prim.last());
                self.model.shift_state(&mut out[..nx], &off, n as f64 * dt);
                (out, step + self.jump_steps(q, &first[..nx]) + n as i64)
            }
            TreeDirection::Reverse => {
                let n_dt = n as f64 * dt;
                let off = self.model.offset_to(q, prim.last(), n_dt);
                let mut last = [0.0; MAX_NX];
                last[..nx].copy_from_slice(prim.last());
                self.model.shift_state(&mut last[..nx], &off, n_dt);
                out[..nx].copy_from_slice(prim.first());
                self.model.shift_state(&mut out[..nx], &off, 0.0);
                (out, step - self.jump_steps(&last[..nx], q) - n as i64)
            }
        }
    }

    /// Time pruning: forward landings must still be able to beat the best
    /// solution; reverse landings must be reachable from the start in time.
    fn time_admissible(&self, direction: TreeDirection, timed: bool, landing: &[f64], step: i64) -> bool {
        if !timed {
            return true;
        }
        let dt = self.model.dt();
        match direction {
            TreeDirection::Forward => self
                .best_steps
                .is_none_or(|b| (step as f64) * dt + self.model.lower_bound_time(landing, self.goal) < b as f64 * dt),
            TreeDirection::Reverse => {
                step >= 0
                    && self.model.lower_bound_time(self.start, landing) <= step as f64 * dt + 1e-9
                    && self.best_steps.is_none_or(|b| step < b)
            }
        }
    }
}

/// Expand(T, target): from the `ceil(log(|T| + 1))` nearest time-consistent
/// nodes, the first valid new node by `policy` is added (duplicates closer
/// than `delta / 2` in the tree's metric are rejected). Returns its id.
pub(crate) fn expand(
    tree: &mut SpaceTimeTree,
    ctx: &ExpandContext<'_>,
    target: &[f64],
    target_step: i64,
    policy: Policy,
    rng: &mut ChaCha8Rng,
    stats: &mut Stats,
) -> Option<NodeId> {
    let model = ctx.model;
    let nx = model.nx();
    let timed = tree.metric().timed();
    let direction = tree.direction();
    let k = expand_k(tree.len());
    let mut neighbours = Vec::new();
    tree.nearest_consistent(model, target, target_step, k, &mut neighbours);
    let index = match direction {
        TreeDirection::Forward => &ctx.library.forward,
        TreeDirection::Reverse => &ctx.library.reverse,
    };
    let world = match direction {
        TreeDirection::Forward => ctx.world,
        TreeDirection::Reverse => ctx.reverse_world,
    };
    let mut applicable = Vec::new();
    for nb in neighbours {
        let (q, step) = (tree.q(nb).to_vec(), tree.step(nb));
        index.query(&q, ctx.delta, &mut applicable);
        if applicable.is_empty() {
            continue;
        }
        let order: Vec<u32> = match policy {
            Policy::Rand => {
                let mut v = applicable.clone();
                // Fisher-Yates with the run's RNG.
                for i in (1..v.len()).rev() {
                    let j = dynoflux_dynamics::random::index(rng, i + 1);
                    v.swap(i, j);
                }
                v.truncate(ctx.max_tries);
                v
            }
            Policy::Best => {
                let mut scored: Vec<(f64, u32)> = applicable
                    .iter()
                    .map(|&i| {
                        let (landing, s) = ctx.landing(direction, &q, step, i);
                        (tree.metric().distance(model, &landing[..nx], s, target, target_step), i)
                    })
                    .collect();
                scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                scored.into_iter().take(ctx.max_tries).map(|(_, i)| i).collect()
            }
        };
        for i in order {
            stats.primitive_applications += 1;
            let c = ctx.apply(direction, &q, step, i);
            if !ctx.time_admissible(direction, timed, &c.landing, c.step) {
                continue;
            }
            // Every state of the applied primitive at its own time.
            let first_step = match direction {
                TreeDirection::Forward => c.step - (c.states.len() / nx - 1) as i64,
                TreeDirection::Reverse => c.step,
            };
            if !ctx.states_valid(world, &c.states, first_step, stats) {
                continue;
            }
            if let Some((_, d)) = tree.nearest_any(model, &c.landing, c.step)
                && d < 0.5 * ctx.delta
            {
                continue;
            }
            return tree.add(&c.landing, c.step, Some(nb), c.edge).ok();
        }
    }
    None
}

/// Connect(T, target): repeats Expand towards `target` while the distance
/// to it decreases (at most `max_steps` times, stopping within `delta`).
/// Returns the last node added.
#[allow(clippy::too_many_arguments)]
pub(crate) fn connect(
    tree: &mut SpaceTimeTree,
    ctx: &ExpandContext<'_>,
    target: &[f64],
    target_step: i64,
    policy: Policy,
    max_steps: usize,
    rng: &mut ChaCha8Rng,
    stats: &mut Stats,
) -> Option<NodeId> {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..max_steps {
        let Some(id) = expand(tree, ctx, target, target_step, policy, rng, stats) else { break };
        let d = tree.metric().distance(ctx.model, tree.q(id), tree.step(id), target, target_step);
        last = Some(id);
        if d >= best || d <= ctx.delta {
            break;
        }
        best = d;
    }
    last
}

/// The states of the applied primitive of a primitive edge (for extraction).
pub(crate) fn applied_states(
    model: &dyn Dynamics,
    library: &MotionLibrary<'_>,
    index: u32,
    offset: &Offset,
) -> Vec<f64> {
    let nx = model.nx();
    let dt = model.dt();
    let prim = &library.set.primitives[index as usize];
    let mut states = prim.states().to_vec();
    for k in 0..=prim.n_steps() {
        model.shift_state(&mut states[k * nx..(k + 1) * nx], offset, k as f64 * dt);
    }
    states
}
