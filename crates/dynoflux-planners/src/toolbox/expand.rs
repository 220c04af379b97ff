//! Expand and Connect with delta-discontinuity-bounded motion primitives.
//!
//! Applying a primitive at a forward node `(q, step)`: its first state is
//! moved onto `q`'s invariant components; the remaining gap is the
//! discontinuity (at most `delta` in `d_Q`), charged
//! `ceil(t_lb(q, first) / dt)` whole steps of time; the primitive's states
//! follow at one step each. A reverse node is reached the other way round:
//! the primitive's last state is moved onto the node, and its first state
//! becomes the new node, earlier in time.
//!
//! Invariant: a node is added only if every state of its applied primitive
//! was checked at its own time (inside the world, collision-free against
//! static and moving obstacles, within the model's state bounds, the car's
//! hitch limit included), is not a duplicate (closer than `delta / 2` in the
//! tree's pseudometric to a node of the tree) and can still matter in time
//! (forward: can beat the best solution; reverse: reachable from the start).
//!
//! Policies (the paper's section IV-C): RAND tries the applicable
//! primitives in random order, BEST in order of the landing state's
//! pseudometric distance to the target (PROP, which re-rolls a primitive's
//! controls from the node, is feasible forward growth: `rollout`). Each
//! neighbour tries at most `max_tries` primitives, so that RAND's "first
//! valid" does not collision-check hundreds of candidates in cluttered places.

use dynoflux_collision::World;
use dynoflux_dynamics::{Dynamics, MAX_NX, Offset, SpeedLimit};
use rand_chacha::ChaCha8Rng;

use crate::context::PlanningContext;
use crate::library::MotionLibrary;
use crate::params::PrimitiveParams;
use crate::toolbox::tree::{Edge, NodeId, SpaceTimeTree, TreeDirection, expand_k};

/// Primitive selection policy of an Expand.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Policy {
    /// A random applicable primitive, as a delta-bounded jump.
    Rand,
    /// The applicable primitive landing nearest the target, as a jump.
    Best,
}

/// How a planner expands its trees with primitives: set once per run.
pub(crate) struct PrimitiveExpansion {
    /// Discontinuity bound delta (model distance).
    delta: f64,
    /// Primitives tried per neighbour.
    max_tries: usize,
    /// The world reverse nodes are checked against when it is not the
    /// problem's (the naive planner's static obstacles: its reverse nodes
    /// have no meaningful time).
    reverse_world: Option<World>,
    /// An informed planner's pruning once a solution exists (none for the
    /// paper's planners).
    informed: Option<Informed>,
}

/// Pruning of an informed anytime phase: once a solution of `K*` steps
/// exists, a forward node at step `k` is not added when `k` plus a lower
/// bound on the steps from it to the goal region reaches `K*`, and a reverse
/// node is not added when its goal root does not arrive before `K*`. The
/// bound is the point relaxation's free-space time (the reference point at
/// the model's top speed to the goal region), which never exceeds the real
/// time to the goal.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Informed {
    /// The goal position `[x, y]` \[m\].
    pub(crate) goal: [f64; 2],
    /// Position radius \[m\] of the goal region.
    pub(crate) goal_radius: f64,
    /// The reference point's speed limit.
    pub(crate) speed: SpeedLimit,
}

impl Informed {
    /// A lower bound \[s\] on the time from state `q` to the goal region.
    pub(crate) fn time_to_goal(&self, q: &[f64]) -> f64 {
        let (dx, dy) = (q[0] - self.goal[0], q[1] - self.goal[1]);
        let d = match self.speed {
            SpeedLimit::Euclidean(_) => dx.hypot(dy),
            SpeedLimit::PerAxis(_) => dx.abs().max(dy.abs()),
        };
        (d - self.goal_radius).max(0.0) / self.speed.value()
    }

    /// Whether a forward node at `step` (steps of `dt` \[s\]) in state `q`
    /// can still arrive before `best` steps, by [`time_to_goal`](Self::time_to_goal).
    pub(crate) fn can_improve(&self, q: &[f64], step: i64, dt: f64, best: i64) -> bool {
        let to_go = (self.time_to_goal(q) / dt - 1e-9).ceil() as i64;
        step + to_go < best
    }
}

/// An applied primitive before it becomes a node.
struct Candidate {
    landing: Vec<f64>,
    step: i64,
    edge: Edge,
    states: Vec<f64>,
}

impl PrimitiveExpansion {
    /// Expansion with `primitives`' discontinuity bound and tries per
    /// neighbour, both trees checked against the problem's world.
    pub(crate) fn new(primitives: &PrimitiveParams) -> Self {
        Self { delta: primitives.delta, max_tries: primitives.max_tries, reverse_world: None, informed: None }
    }

    /// The same with an informed planner's pruning (see [`Informed`]).
    pub(crate) fn with_pruning(self, informed: Informed) -> Self {
        Self { informed: Some(informed), ..self }
    }

    /// The same with reverse nodes checked against `world` instead.
    pub(crate) fn with_reverse_world(self, world: World) -> Self {
        Self { reverse_world: Some(world), ..self }
    }

    /// Expand(T, target): from the `ceil(log(|T| + 1))` nearest
    /// time-consistent nodes, the first valid new node by `policy` is added
    /// (see the module docs). Returns its id.
    pub(crate) fn expand(
        &self,
        ctx: &mut PlanningContext<'_>,
        tree: &mut SpaceTimeTree,
        target: &[f64],
        target_step: i64,
        policy: Policy,
        rng: &mut ChaCha8Rng,
    ) -> Option<NodeId> {
        let (model, library) = (ctx.model(), ctx.library());
        let nx = model.nx();
        let timed = tree.metric().timed();
        let direction = tree.direction();
        let k = expand_k(tree.len());
        let mut neighbours = Vec::new();
        tree.nearest_consistent(model, target, target_step, k, &mut neighbours);
        let (index, world) = match direction {
            TreeDirection::Forward => (&library.forward, ctx.world()),
            TreeDirection::Reverse => (&library.reverse, self.reverse_world.as_ref().unwrap_or(ctx.world())),
        };
        let mut applicable = Vec::new();
        for nb in neighbours {
            let (q, step) = (tree.q(nb).to_vec(), tree.step(nb));
            index.query(&q, self.delta, &mut applicable);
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
                    v.truncate(self.max_tries);
                    v
                }
                Policy::Best => {
                    let mut scored: Vec<(f64, u32)> = applicable
                        .iter()
                        .map(|&i| {
                            let (landing, s) = landing((model, library), direction, (&q, step), i);
                            (tree.metric().distance(model, &landing[..nx], s, target, target_step), i)
                        })
                        .collect();
                    scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                    scored.into_iter().take(self.max_tries).map(|(_, i)| i).collect()
                }
            };
            for i in order {
                ctx.stats_mut().primitive_applications += 1;
                let c = apply((model, library), direction, (&q, step), i);
                if timed && !time_admissible(ctx, direction, &c.landing, c.step) {
                    continue;
                }
                if let (Some(informed), Some(best)) = (&self.informed, ctx.best_steps()) {
                    let hopeless = match direction {
                        TreeDirection::Forward => !informed.can_improve(&c.landing, c.step, model.dt(), best),
                        TreeDirection::Reverse => tree.root_step(nb) >= best,
                    };
                    if hopeless {
                        continue;
                    }
                }
                // Every state of the applied primitive at its own time.
                let first_step = match direction {
                    TreeDirection::Forward => c.step - (c.states.len() / nx - 1) as i64,
                    TreeDirection::Reverse => c.step,
                };
                if !states_valid(ctx, world, &c.states, first_step) {
                    continue;
                }
                if let Some((_, d)) = tree.nearest_any(model, &c.landing, c.step)
                    && d < 0.5 * self.delta
                {
                    continue;
                }
                return tree.add(&c.landing, c.step, Some(nb), c.edge).ok();
            }
        }
        None
    }

    /// Connect(T, target) with BEST: repeats Expand towards `(target,
    /// target_step)` while the distance to it decreases (at most `max_steps`
    /// times, stopping within `delta`). Returns the last node added.
    pub(crate) fn connect(
        &self,
        ctx: &mut PlanningContext<'_>,
        tree: &mut SpaceTimeTree,
        (target, target_step): (&[f64], i64),
        max_steps: usize,
        rng: &mut ChaCha8Rng,
    ) -> Option<NodeId> {
        let mut best = f64::INFINITY;
        let mut last = None;
        for _ in 0..max_steps {
            let Some(id) = self.expand(ctx, tree, target, target_step, Policy::Best, rng) else { break };
            let d = tree.metric().distance(ctx.model(), tree.q(id), tree.step(id), target, target_step);
            last = Some(id);
            if d >= best || d <= self.delta {
                break;
            }
            best = d;
        }
        last
    }
}

/// Checks a sequence of states at steps `first_step, first_step + 1, ...`
/// and counts the footprint checks. (The naive planner's reverse world holds
/// static obstacles only, so the meaningless times of its reverse nodes do
/// not matter there.)
fn states_valid(ctx: &mut PlanningContext<'_>, world: &World, states: &[f64], first_step: i64) -> bool {
    let model = ctx.model();
    let (nx, dt) = (model.nx(), model.dt());
    let n = states.len() / nx;
    if states.chunks(nx).any(|x| model.state_violation(x) > 0.0) {
        return false;
    }
    let hit = world.first_collision(model, states, first_step as f64 * dt, dt);
    ctx.stats_mut().collision_checks += hit.map_or(n, |i| i + 1) as u64;
    hit.is_none()
}

/// Whole steps charged for a jump from `from` to `to`: `ceil(t_lb / dt)`.
pub(crate) fn jump_steps(model: &dyn Dynamics, from: &[f64], to: &[f64]) -> i64 {
    let t = model.lower_bound_time(from, to);
    let s = (t / model.dt() - 1e-9).ceil();
    s.max(0.0) as i64
}

/// The primitive `index` applied as a jump at node `(q, step)` of a tree
/// growing in `direction`: its states, the landing state/step and the edge.
fn apply(
    (model, library): (&dyn Dynamics, &MotionLibrary<'_>),
    direction: TreeDirection,
    (q, step): (&[f64], i64),
    index: u32,
) -> Candidate {
    let nx = model.nx();
    let prim = &library.set.primitives[index as usize];
    let n = prim.n_steps();
    match direction {
        TreeDirection::Forward => {
            let offset = model.offset_to(q, prim.first(), 0.0);
            let states = applied_states(model, library, index, &offset);
            let jump = jump_steps(model, q, &states[..nx]);
            Candidate {
                landing: states[n * nx..].to_vec(),
                step: step + jump + n as i64,
                edge: Edge::Primitive { index, offset, jump_steps: jump as u32 },
                states,
            }
        }
        TreeDirection::Reverse => {
            let offset = model.offset_to(q, prim.last(), n as f64 * model.dt());
            let states = applied_states(model, library, index, &offset);
            let jump = jump_steps(model, &states[n * nx..], q);
            Candidate {
                landing: states[..nx].to_vec(),
                step: step - jump - n as i64,
                edge: Edge::Primitive { index, offset, jump_steps: jump as u32 },
                states,
            }
        }
    }
}

/// Only the landing state and step of applying primitive `index` as a
/// jump at node `(q, step)` (what BEST orders by), without building the
/// states.
fn landing(
    (model, library): (&dyn Dynamics, &MotionLibrary<'_>),
    direction: TreeDirection,
    (q, step): (&[f64], i64),
    index: u32,
) -> ([f64; MAX_NX], i64) {
    let nx = model.nx();
    let dt = model.dt();
    let prim = &library.set.primitives[index as usize];
    let n = prim.n_steps();
    let mut out = [0.0; MAX_NX];
    match direction {
        TreeDirection::Forward => {
            let off = model.offset_to(q, prim.first(), 0.0);
            let mut first = [0.0; MAX_NX];
            first[..nx].copy_from_slice(prim.first());
            model.shift_state(&mut first[..nx], &off, 0.0);
            out[..nx].copy_from_slice(prim.last());
            model.shift_state(&mut out[..nx], &off, n as f64 * dt);
            (out, step + jump_steps(model, q, &first[..nx]) + n as i64)
        }
        TreeDirection::Reverse => {
            let n_dt = n as f64 * dt;
            let off = model.offset_to(q, prim.last(), n_dt);
            let mut last = [0.0; MAX_NX];
            last[..nx].copy_from_slice(prim.last());
            model.shift_state(&mut last[..nx], &off, n_dt);
            out[..nx].copy_from_slice(prim.first());
            model.shift_state(&mut out[..nx], &off, 0.0);
            (out, step - jump_steps(model, &last[..nx], q) - n as i64)
        }
    }
}

/// Time pruning: forward landings must still be able to beat the best
/// solution; reverse landings must be reachable from the start in time.
fn time_admissible(ctx: &PlanningContext<'_>, direction: TreeDirection, landing: &[f64], step: i64) -> bool {
    let model = ctx.model();
    let dt = model.dt();
    let best = ctx.best_steps();
    match direction {
        TreeDirection::Forward => {
            best.is_none_or(|b| (step as f64) * dt + model.lower_bound_time(landing, ctx.goal()) < b as f64 * dt)
        }
        TreeDirection::Reverse => {
            step >= 0
                && model.lower_bound_time(ctx.start(), landing) <= step as f64 * dt + 1e-9
                && best.is_none_or(|b| step < b)
        }
    }
}

/// The states of primitive `index` moved by `offset` (for extraction).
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
