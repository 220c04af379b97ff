//! Feasible forward growth for the optimisation-free planners (KIST,
//! ST-GBRRT): random action rollouts, PROP from one node, and the check that
//! makes a rolled-out piece an exact tree edge.
//!
//! Every forward edge these planners add is an `Edge::Rollout`: its controls
//! are stored in the tree's control buffer and replaying them from the
//! parent's state with `Dynamics::rollout` gives the child's state bit for
//! bit. A piece is checked state by state at its own time (`step * dt` from
//! the start): the model's state bounds (the car's hitch limit included), the
//! world box, collisions with static and moving obstacles, and, like the
//! independent checker, the 9 interior sub-steps of every step (pose
//! interpolated, obstacles at the sub-step's time), so that a branch the tree
//! accepts also passes the checker. The first state within the goal
//! tolerance ends a piece (that node is a solution). Once a solution exists,
//! a piece also ends before the first state that can no longer beat it
//! (`t + t_lb(q, goal) >= best`).
//!
//! Random action rollout (the random propagation of kinodynamic RRT): a
//! control drawn uniformly in the model's control box, held for a duration
//! drawn uniformly in `[0, t_max]` and rounded to whole steps (at least one). The piece is
//! cut at its last valid state; it is rejected if not even its first step is
//! valid. Default `t_max` per robot ([`default_rollout_duration`]): 2 s for
//! the unicycles and the car (up to 1 m at their top speed of 0.5 m/s), 0.3 s
//! for the planar rotor (30 of its 10 ms steps: held thrusts diverge fast).

use dynoflux_dynamics::random::uniform;
use dynoflux_dynamics::{Dynamics, RobotKind};
use dynoflux_scenario::SUBSTEPS;
use rand_chacha::ChaCha8Rng;

use crate::context::PlanningContext;
use crate::params::PrimitiveParams;
use crate::toolbox::tree::{NodeId, SpaceTimeTree, expand_k};

/// The default longest random action \[s\] for a model: 2 s for the unicycles
/// and the car, 0.3 s for the planar rotor, 20 steps for an unknown model.
pub(crate) fn default_rollout_duration(model: &dyn Dynamics) -> f64 {
    match RobotKind::from_dynobench_id(model.id()) {
        Ok(RobotKind::PlanarRotor) => 0.3,
        Ok(_) => 2.0,
        Err(_) => 20.0 * model.dt(),
    }
}

/// A random action: `n` copies of one control drawn uniformly in the control
/// box, `n = max(1, round(d / dt))` with `d` uniform in `[0, t_max]` \[s\].
/// Flat, `n * nu`.
pub(crate) fn random_action(model: &dyn Dynamics, t_max: f64, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let nu = model.nu();
    let (lo, hi) = (model.control_lower(), model.control_upper());
    let u: Vec<f64> = (0..nu).map(|i| uniform(rng, lo[i], hi[i])).collect();
    let d = uniform(rng, 0.0, t_max.max(0.0));
    let n = ((d / model.dt()).round() as usize).max(1);
    u.repeat(n)
}

/// The valid part of a rolled-out piece.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Checked {
    /// Number of valid steps from the first state (0: nothing valid).
    pub(crate) steps: usize,
    /// Whether the state after `steps` steps is within the goal tolerance.
    pub(crate) goal: bool,
}

/// Whether a state after the first of `states` lies within the goal tolerance.
pub(crate) fn enters_goal(ctx: &PlanningContext<'_>, states: &[f64]) -> bool {
    let model = ctx.model();
    states.chunks(model.nx()).skip(1).any(|x| model.distance(x, ctx.goal()) <= ctx.goal_tolerance())
}

/// Checks `states` (flat, `n + 1` states; the first, already valid, at
/// step `first_step`) and returns the longest valid prefix, cut at the
/// first goal state that improves on the best solution. Counts footprint
/// checks in `collision_checks`.
pub(crate) fn check_piece(ctx: &mut PlanningContext<'_>, states: &[f64], first_step: i64) -> Checked {
    let (model, world, goal) = (ctx.model(), ctx.world(), ctx.goal());
    let (tolerance, best) = (ctx.goal_tolerance(), ctx.best_steps());
    let (nx, dt) = (model.nx(), model.dt());
    let n = states.len() / nx - 1;
    // Bounds, goal and improvement potential: cheap, no collision query.
    let mut limit = n;
    let mut goal_at = None;
    for k in 1..=n {
        let x = &states[k * nx..(k + 1) * nx];
        if model.state_violation(x) > 0.0 {
            limit = k - 1;
            break;
        }
        let step = first_step + k as i64;
        if model.distance(x, goal) <= tolerance && best.is_none_or(|b| step < b) {
            limit = k;
            goal_at = Some(k);
            break;
        }
        let hopeless = best.is_some_and(|b| step as f64 * dt + model.lower_bound_time(x, goal) >= b as f64 * dt);
        if hopeless {
            limit = k - 1;
            break;
        }
    }
    if limit == 0 {
        return Checked { steps: 0, goal: false };
    }
    // The states and, as the independent checker does, the interior
    // sub-steps of every step (interpolated, obstacles at the sub-step's
    // time), as one sequence at `dt / (SUBSTEPS + 1)`: one broad phase for
    // the whole piece, early exit at the first contact (touching counts,
    // stricter than the checker's penetration tolerance).
    let per = SUBSTEPS + 1;
    let mut fine = vec![0.0; limit * per * nx];
    for k in 0..limit {
        let (a, b) = (&states[k * nx..(k + 1) * nx], &states[(k + 1) * nx..(k + 2) * nx]);
        for i in 1..per {
            let at = (k * per + i - 1) * nx;
            model.interpolate(a, b, i as f64 / per as f64, &mut fine[at..at + nx]);
        }
        let at = (k * per + per - 1) * nx;
        fine[at..at + nx].copy_from_slice(b);
    }
    let h = dt / per as f64;
    let hit = world.first_collision(model, &fine, first_step as f64 * dt + h, h);
    ctx.stats_mut().collision_checks += hit.map_or(limit * per, |i| i + 1) as u64;
    // A contact at fine index `i` lies in step `i / per`: the steps before it are clean.
    let valid = hit.map_or(limit, |i| i / per);
    Checked { steps: valid, goal: goal_at == Some(valid) && valid > 0 }
}

/// A feasible piece added to a tree.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Added {
    /// The new node.
    pub(crate) node: NodeId,
    /// Whether it lies in the goal region.
    pub(crate) goal: bool,
}

/// Adds the first `checked.steps` steps of `controls` rolled out from
/// `parent` as one `Edge::Rollout` node, unless it is a duplicate (closer
/// than `delta / 2` in the tree's pseudometric to an existing node; goal
/// nodes are never duplicates). `states` is the rollout of `controls` from
/// the parent's state.
pub(crate) fn add_piece(
    tree: &mut SpaceTimeTree,
    model: &dyn Dynamics,
    parent: NodeId,
    controls: &[f64],
    states: &[f64],
    checked: Checked,
    delta: f64,
) -> Option<Added> {
    let (nx, nu) = (model.nx(), model.nu());
    let m = checked.steps;
    if m == 0 {
        return None;
    }
    let landing = &states[m * nx..(m + 1) * nx];
    let step = tree.step(parent) + m as i64;
    if !checked.goal
        && let Some((_, d)) = tree.nearest_any(model, landing, step)
        && d < 0.5 * delta
    {
        return None;
    }
    let node = tree.add_rollout(landing, step, parent, &controls[..m * nu]).ok()?;
    Some(Added { node, goal: checked.goal })
}

/// The applicable primitives at `q` (forward lookup within `delta`), each
/// rolled out from `q` itself: `(primitive index, states)`.
pub(crate) fn prop_candidates(ctx: &PlanningContext<'_>, q: &[f64], delta: f64) -> Vec<(u32, Vec<f64>)> {
    let (model, library) = (ctx.model(), ctx.library());
    let mut applicable = Vec::new();
    library.forward.query(q, delta, &mut applicable);
    applicable.into_iter().map(|i| (i, model.rollout(q, library.set.primitives[i as usize].controls()))).collect()
}

/// What PROP steers towards.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Target<'a> {
    /// A space-time state `(q, step)`: candidates are ranked by the
    /// pseudometric distance of their end state to it.
    State {
        /// The state.
        q: &'a [f64],
        /// Its time in steps of `dt`.
        step: i64,
    },
    /// The goal region, arriving at any time: candidates are ranked by the
    /// smallest `d_Q` of any of their states to the goal. `step` (a goal
    /// root's time) only chooses the neighbours of an Expand.
    Goal {
        /// The goal state.
        q: &'a [f64],
        /// A goal arrival time in steps of `dt`.
        step: i64,
    },
}

impl Target<'_> {
    /// The target's state and step (for nearest neighbours).
    pub(crate) fn anchor(&self) -> (&[f64], i64) {
        match *self {
            Target::State { q, step } | Target::Goal { q, step } => (q, step),
        }
    }

    /// How far a rolled-out piece (`states`, the first at `first_step`) ends from the target.
    fn score(&self, tree: &SpaceTimeTree, model: &dyn Dynamics, states: &[f64], first_step: i64) -> f64 {
        let nx = model.nx();
        match *self {
            Target::State { q, step } => {
                let n = states.len() / nx - 1;
                tree.metric().distance(model, &states[n * nx..], first_step + n as i64, q, step)
            }
            Target::Goal { q, .. } => states.chunks(nx).map(|x| model.distance(x, q)).fold(f64::INFINITY, f64::min),
        }
    }
}

/// What one PROP attempt from a node gave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct PropAttempt {
    /// The added node, if any.
    pub(crate) added: Option<Added>,
    /// Whether any tried piece was valid: a node whose tried pieces were all
    /// invalid failed the attempt; one whose valid pieces were all
    /// duplicates did not.
    pub(crate) any_valid: bool,
}

/// The forward nodes that PROP no longer expands. A node becomes a dead end
/// after `limit` PROP attempts in which none of its tried pieces was valid:
/// typically a state from which every primitive crashes (a tilted, falling
/// rotor; a car nose to a wall). Without the rule the nearest nodes of a
/// target are often such states and every expansion spends its
/// `k * max_tries` rollouts on them (docs/results.md has the rotor's
/// numbers). Random action rollouts ignore
/// the rule, so every node can still be expanded (the planners'
/// probabilistic completeness rests on them). `limit = 0` turns it off.
#[derive(Clone, Debug, Default)]
pub(crate) struct DeadEnds {
    failures: Vec<u16>,
    limit: u16,
}

impl DeadEnds {
    /// Dead ends after `limit` failed attempts (0: never).
    pub(crate) fn new(limit: u16) -> Self {
        Self { failures: Vec::new(), limit }
    }

    /// Whether PROP skips `node`.
    pub(crate) fn is_dead(&self, node: NodeId) -> bool {
        self.limit > 0 && self.failures.get(node.index()).is_some_and(|&f| f >= self.limit)
    }

    /// The number of dead-end nodes.
    #[cfg(test)]
    fn count(&self) -> usize {
        if self.limit == 0 { 0 } else { self.failures.iter().filter(|&&f| f >= self.limit).count() }
    }

    fn record_failure(&mut self, node: NodeId) {
        let i = node.index();
        if self.failures.len() <= i {
            self.failures.resize(i + 1, 0);
        }
        self.failures[i] = self.failures[i].saturating_add(1);
    }
}

/// How a planner grows a feasible forward tree: set once per run.
pub(crate) struct ForwardGrowth {
    /// Discontinuity bound delta of the primitive lookup, and the duplicate
    /// radius `delta / 2` (model distance).
    delta: f64,
    /// Primitives tried per node in one PROP attempt.
    max_tries: usize,
    /// Longest random action [s].
    t_max: f64,
}

impl ForwardGrowth {
    /// Growth with `primitives`' lookup radius and tries per PROP attempt,
    /// and random actions of at most `t_max` \[s\].
    pub(crate) fn new(primitives: &PrimitiveParams, t_max: f64) -> Self {
        Self { delta: primitives.delta, max_tries: primitives.max_tries, t_max }
    }

    /// A random action rollout from `node`, cut at its last valid state.
    /// With `candidates > 1`, that many random actions are drawn and tried
    /// in the order of their distance to `target` (the first valid,
    /// non-duplicate one is added): "a random action towards a sample".
    /// Counts `rollouts` (one per action drawn).
    pub(crate) fn random_rollout(
        &self,
        ctx: &mut PlanningContext<'_>,
        tree: &mut SpaceTimeTree,
        node: NodeId,
        target: &Target<'_>,
        candidates: usize,
        rng: &mut ChaCha8Rng,
    ) -> Option<Added> {
        let model = ctx.model();
        let q = tree.q(node).to_vec();
        let step = tree.step(node);
        let mut drawn: Vec<(f64, usize, Vec<f64>, Vec<f64>)> = (0..candidates.max(1))
            .map(|c| {
                let controls = random_action(model, self.t_max, rng);
                let states = model.rollout(&q, &controls);
                let score = if candidates > 1 { target.score(tree, model, &states, step) } else { 0.0 };
                (score, c, controls, states)
            })
            .collect();
        ctx.stats_mut().rollouts += drawn.len() as u64;
        drawn.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        drawn.into_iter().find_map(|(_, _, controls, states)| {
            let checked = check_piece(ctx, &states, step);
            add_piece(tree, model, node, &controls, &states, checked, self.delta)
        })
    }

    /// PROP from one node: the applicable primitives' controls are rolled
    /// out from `node`, ranked by their distance to `target`, and the first
    /// (of at most `max_tries`) whose whole rollout is valid (or that
    /// enters the goal region on the way) and is no duplicate is added. The
    /// [`PropAttempt`] tells the added node and whether any tried piece was
    /// valid.
    pub(crate) fn prop_from(
        &self,
        ctx: &mut PlanningContext<'_>,
        tree: &mut SpaceTimeTree,
        node: NodeId,
        target: &Target<'_>,
    ) -> PropAttempt {
        let (model, library) = (ctx.model(), ctx.library());
        let nx = model.nx();
        let q = tree.q(node).to_vec();
        let step = tree.step(node);
        // Pieces that pass through the goal region come first, whatever the target.
        let mut scored: Vec<(f64, u32, Vec<f64>)> = prop_candidates(ctx, &q, self.delta)
            .into_iter()
            .map(|(i, states)| {
                let score = if enters_goal(ctx, &states) {
                    f64::NEG_INFINITY
                } else {
                    target.score(tree, model, &states, step)
                };
                (score, i, states)
            })
            .collect();
        scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut valid = false;
        for (_, i, states) in scored.into_iter().take(self.max_tries) {
            ctx.stats_mut().primitive_applications += 1;
            let checked = check_piece(ctx, &states, step);
            let n = states.len() / nx - 1;
            if checked.steps < n && !checked.goal {
                continue;
            }
            valid = true;
            let controls = library.set.primitives[i as usize].controls();
            if let Some(added) = add_piece(tree, model, node, controls, &states, checked, self.delta) {
                return PropAttempt { added: Some(added), any_valid: true };
            }
        }
        PropAttempt { added: None, any_valid: valid }
    }

    /// Expand(T, target) with PROP on a feasible tree: the
    /// `ceil(log(|T| + 1))` nearest time-consistent nodes to the target's
    /// anchor that are not dead ends try [`ForwardGrowth::prop_from`] in
    /// turn; the first added node is returned. A node whose tried pieces
    /// were all invalid counts one failure in `dead`.
    pub(crate) fn expand_prop(
        &self,
        ctx: &mut PlanningContext<'_>,
        tree: &mut SpaceTimeTree,
        target: &Target<'_>,
        dead: &mut DeadEnds,
    ) -> Option<Added> {
        let k = expand_k(tree.len());
        let (q, step) = target.anchor();
        let mut neighbours = Vec::new();
        // Look further when dead ends may have to be skipped; the first `k` live
        // ones are then the same as without the rule while none is dead.
        let query = if dead.limit > 0 { 4 * k } else { k };
        tree.nearest_consistent(ctx.model(), q, step, query, &mut neighbours);
        neighbours.retain(|&nb| !dead.is_dead(nb));
        neighbours.truncate(k);
        for nb in neighbours {
            let attempt = self.prop_from(ctx, tree, nb, target);
            if attempt.added.is_some() {
                return attempt.added;
            }
            if !attempt.any_valid {
                dead.record_failure(nb);
            }
        }
        None
    }
}

/// A totally ordered `f64` for priority queues (`BTreeSet`); NaN sorts last.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Priority(pub(crate) f64);

impl Eq for Priority {}

impl PartialOrd for Priority {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Priority {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::library::MotionLibrary;
    use crate::planner::Problem;
    use crate::termination::Termination;
    use crate::toolbox::tree::{Edge, SpaceTimeMetric, TreeDirection};
    use dynoflux_primitives::generator::random::{RandomParams, generate_random_set};
    use dynoflux_scenario::Scenario;
    use rand_chacha::rand_core::SeedableRng;

    #[test]
    fn random_actions_are_constant_controls_within_bounds_and_duration() {
        let m = RobotKind::Unicycle1.model();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let t_max = default_rollout_duration(m.as_ref());
        assert_eq!(t_max, 2.0);
        assert_eq!(default_rollout_duration(RobotKind::PlanarRotor.model().as_ref()), 0.3);
        let mut longest = 0;
        for _ in 0..200 {
            let c = random_action(m.as_ref(), t_max, &mut rng);
            let n = c.len() / 2;
            assert!((1..=20).contains(&n), "{n} steps");
            longest = longest.max(n);
            assert!(c.chunks(2).all(|u| u == &c[..2]));
            assert_eq!(m.control_violation(&c[..2]), 0.0);
        }
        assert!(longest >= 18, "durations should spread up to t_max");
    }

    /// A planning run of `toml` (a unicycle1 scenario) with `library`.
    fn with_context<R>(toml: &str, library_seed: u64, f: impl FnOnce(&mut PlanningContext<'_>) -> R) -> R {
        let sc = Scenario::from_toml_str(toml, "test.toml").unwrap_or_else(|e| panic!("{e}"));
        let params = RandomParams::for_robot(RobotKind::Unicycle1);
        let set = generate_random_set(sc.model(), &params, library_seed, 200).unwrap();
        let library = MotionLibrary::new(set, sc.model()).unwrap();
        let problem = Problem { scenario: &sc, model: sc.model(), library: &library };
        f(&mut PlanningContext::new(&problem, &Termination::iterations(1)))
    }

    /// A unicycle boxed in by four walls 1 mm from its 0.5 m x 0.25 m body
    /// (the goal is outside, out of reach): every piece towards a target
    /// ahead hits a wall, so each PROP attempt from the root fails.
    #[test]
    fn a_node_whose_pieces_all_fail_becomes_a_dead_end_that_prop_skips() {
        let (gx, gy) = (0.25 + 0.001 + 0.05, 0.125 + 0.001 + 0.05);
        let wall = |size: [f64; 2], x: f64, y: f64| {
            format!("[[obstacles]]\nshape = {{ box = [{}, {}] }}\npose = [{x}, {y}, 0.0]\n", size[0], size[1])
        };
        let toml = format!(
            "name = \"t/boxed\"\ndescription = \"boxed in\"\nrobot = \"unicycle1\"\nstart = [1.0, 1.0, 0.0]\n\
             goal = [1.8, 1.8, 0.0]\ngoal_tolerance = 0.01\n[world]\nmin = [0.0, 0.0]\nmax = [2.0, 2.0]\n{}{}{}{}",
            wall([0.1, 1.0], 1.0 - gx, 1.0),
            wall([0.1, 1.0], 1.0 + gx, 1.0),
            wall([1.0, 0.1], 1.0, 1.0 - gy),
            wall([1.0, 0.1], 1.0, 1.0 + gy),
        );
        let ahead = [1.8, 1.0, 0.0];
        let target = Target::State { q: &ahead, step: 40 };
        let grow = |limit: u16| {
            with_context(&toml, 3, |ctx| {
                let m = ctx.model();
                let mut tree = SpaceTimeTree::new(TreeDirection::Forward, SpaceTimeMetric::new(m, 0.2, true), m);
                let root = tree.add(&[1.0, 1.0, 0.0], 0, None, Edge::Root).unwrap();
                let mut dead = DeadEnds::new(limit);
                let growth = ForwardGrowth::new(&PrimitiveParams::DEFAULT, 2.0);
                let mut tried = Vec::new();
                for _ in 0..5 {
                    let before = ctx.stats().primitive_applications;
                    let added = growth.expand_prop(ctx, &mut tree, &target, &mut dead);
                    assert!(added.is_none(), "a piece from the boxed-in root was valid");
                    tried.push(ctx.stats().primitive_applications - before);
                }
                (tried, dead, root)
            })
        };
        // With the rule, the root is tried 3 times, then skipped.
        let (tried, dead, root) = grow(3);
        assert!(tried[..3].iter().all(|&n| n > 0), "{tried:?}");
        assert_eq!(tried[3..], [0, 0]);
        assert!(dead.is_dead(root));
        assert_eq!(dead.count(), 1);
        // Without it, every expansion tries the root again.
        let (tried, dead, root) = grow(0);
        assert!(tried.iter().all(|&n| n > 0), "{tried:?}");
        assert!(!dead.is_dead(root));
        assert_eq!(dead.count(), 0);
    }

    #[test]
    fn the_check_cuts_at_the_world_box_and_at_the_goal() {
        let toml = "name = \"t/box\"\ndescription = \"a 1 m box\"\nrobot = \"unicycle1\"\n\
                    start = [0.12, 0.5, 0.0]\ngoal = [0.5, 0.5, 0.0]\ngoal_tolerance = 0.1\n\
                    [world]\nmin = [0.0, 0.0]\nmax = [1.0, 1.0]\n";
        with_context(toml, 3, |ctx| {
            let m = ctx.model();
            // Straight right at 0.5 m/s from x = 0.72: x = 0.97 after 5 steps, outside after 6.
            let states = m.rollout(&[0.72, 0.2, 0.0], &[0.5, 0.0].repeat(10));
            assert_eq!(check_piece(ctx, &states, 0), Checked { steps: 5, goal: false });
            // From the start towards the goal: x = 0.12 + 0.05 k is first within 0.1 of x = 0.5 at k = 6 (0.42).
            let controls = [0.5, 0.0].repeat(10);
            let states = m.rollout(ctx.start(), &controls);
            assert_eq!(check_piece(ctx, &states, 0), Checked { steps: 6, goal: true });
            assert!(ctx.stats().collision_checks > 0);
            // Once that is the best solution, the same goal is no improvement and every state is hopeless.
            assert_eq!(ctx.accept(&controls).map(|s| s.steps()), Some(6));
            let c = check_piece(ctx, &states, 0);
            assert!(!c.goal && c.steps < 6, "{c:?}");
        });
    }
}
