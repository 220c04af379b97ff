//! IST-Db-RRT, "informed ST-Db-RRT": ST-Db-RRT with the three extensions
//! the paper names and leaves open, and our fifth planner.
//!
//! 1. **Informed arrival times.** Once per run (its time counts towards
//!    t_1) the certified arrival-time bound `T_lb` of the instance is
//!    computed (`dynoflux_scenario::bound`, at the coarser
//!    [`BOUND_RESOLUTION`]); the goal window opens at `max(T_lb, t_lb)`
//!    instead of the model's heuristic `t_lb(start, goal)` alone. A goal
//!    root is the goal state itself, so both bound its time: `T_lb` bounds
//!    the arrival in the goal region, `t_lb` is centre to centre and is the
//!    larger on the instances where the bound sees no obstacle in the way
//!    (the revolving doors: 8.2 s against 8.8 s). Where `T_lb` is larger it
//!    lifts the window above ST-Db-RRT's: goal roots are never placed at
//!    arrival times no trajectory can reach, and a late feasible window
//!    (Wait, Elevator) is where the search starts. A lifted window can
//!    also lie well below the times the robot can really make (a
//!    second-order robot that must brake, wait and start again): then the
//!    trees meet often inside the window and every repaired connection
//!    fails (the DDP does not converge, or the checker refuses its result),
//!    each costing a DDP solve, so the batch of `b` samples that would grow
//!    the window takes minutes. So before the first solution, in a lifted
//!    window only, `grow_after_failures` failed connections also grow the
//!    window by `f` (with new goal roots in the new part), as an exhausted
//!    batch does, and each such growth multiplies the failures the next one
//!    needs by `failure_backoff`. In a window that is ST-Db-RRT's, failures
//!    have other causes (on the unicycle2 lane switch the checker refuses
//!    repairs in a window that does hold feasible arrivals) and only the
//!    batch grows it, so there the search is ST-Db-RRT's until its first
//!    solution. After a solution of cost `c*` new goal roots lie in
//!    `[max(T_lb, t_lb), c*)`.
//! 2. **Free-time repair.** Once a solution exists, every repaired
//!    connection is shortened by the DDP with per-step time scales
//!    (`toolbox::repair::free_time`), resampled onto the model's grid and
//!    polished, instead of ST-Db-RRT's loop of 10 %-shorter fixed grids.
//!    Nothing of the anytime phase runs before the first solution, so an
//!    anytime run is the first-solution run until then.
//! 3. **Informed anytime search.** After the first solution both trees keep
//!    growing, but a forward node whose time plus a lower bound on the time
//!    to the goal (the point relaxation's free-space time) reaches `c*`, and
//!    a reverse node whose goal root does not arrive before `c*`, are not
//!    added, and after every new solution the nodes already in the trees
//!    that fail the same rules are removed with their subtrees (otherwise
//!    they stay the nearest neighbours of most samples, every primitive
//!    applied to them is pruned, and the trees stop growing). Every new
//!    connection is repaired with free time. Every `shortcut_every` rounds
//!    a round goes to the best solution instead: a random stretch of it is
//!    replaced by a shorter interpolated one, repaired on the grid and
//!    shortened with free time (`IstDbRrt::shortcut`). The trees alone
//!    rarely improve a free-time-shortened solution (their nodes keep the
//!    unshortened times); the shortcuts do. Rewiring in space-time was not
//!    built, and restarting the trees after a solution was measured and
//!    dropped (docs/results.md).
//!
//! Invariant: as every planner, it hands candidates to the context, which
//! alone makes checked solutions; all randomness comes from the run's RNG.
//! The search itself (one round of Expand with RAND and Connect with BEST,
//! the fixed-grid DDP repair of the assembled path) is ST-Db-RRT's, so with
//! the same seed the two differ only where the extensions act.

use dynoflux_dynamics::random::index;
use rand_chacha::ChaCha8Rng;

use dynoflux_scenario::bound::{BoundOptions, Relaxation, arrival_lower_bound};

use crate::context::{PlanningContext, Refusal};
use crate::params::{CONNECT_STEPS, DDP_MAX_ITER, ParamSpec, PrimitiveParams, SpaceTimeParams};
use crate::strategy::{Flow, Strategy};
use crate::toolbox::bidirectional::Bidirectional;
use crate::toolbox::expand::{Informed, PrimitiveExpansion};
use crate::toolbox::repair::{assemble, free_time, repair, shortcut_guess};
use crate::toolbox::tree::{SpaceTimeMetric, SpaceTimeTree, TreePair};

crate::parameters! {
    /// The parameters of IST-Db-RRT: ST-Db-RRT's, and the free-time repair's rounds.
    pub struct IstDbRrtParams {
        #[group]
        /// Primitive expansion of both trees; `delta` also bounds the gap where the trees meet.
        primitives: PrimitiveParams = PrimitiveParams::DEFAULT,
        #[group]
        /// Space-time sampling, with ST-Db-RRT's b = 12 000 samples per batch; the window opens at
        /// `max(T_lb, t_lb(start, goal))` (`bound_window`).
        space_time: SpaceTimeParams = SpaceTimeParams { batch: 12000, ..SpaceTimeParams::DEFAULT },
        /// Most expansions of one Connect.
        connect_steps: usize = CONNECT_STEPS,
        /// DDP iterations per fixed-grid repair.
        ddp_max_iter: usize = DDP_MAX_ITER,
        /// Rounds of each free-time repair (each shortens by at most half); 0 turns free time off.
        free_time_rounds: usize = ParamSpec::new("rounds", 3.0, 0.0, 10.0),
        /// Failed connections (the repair failed, or the checker refused its result) before the first
        /// solution after which a window lifted by `T_lb` grows by `f`; 0: only exhausted batches grow
        /// it, as in ST-Db-RRT (and as in any window `T_lb` did not lift).
        grow_after_failures: usize = ParamSpec::new("connections", 3.0, 0.0, 1000.0),
        /// After each growth by failed connections the number of failures the next one needs is
        /// multiplied by this; 1 keeps it at `grow_after_failures`.
        failure_backoff: usize = ParamSpec::new("factor", 4.0, 1.0, 100.0),
        /// 1: the window opens at `max(T_lb, t_lb(start, goal))` with the certified bound `T_lb`; 0: at
        /// the model's `t_lb(start, goal)`, as in ST-Db-RRT, and `T_lb` bounds no goal root, before or
        /// after a solution (an ablation of the first extension).
        bound_window: usize = ParamSpec::new("on/off", 1.0, 0.0, 1.0),
        /// 1: after each new solution the nodes that can no longer improve on it are removed from both
        /// trees (with their subtrees); 0: they stay and only new nodes are pruned (an ablation).
        prune_trees: usize = ParamSpec::new("on/off", 1.0, 0.0, 1.0),
        /// After the first solution of an anytime run, one shortcut of the best solution every this many
        /// rounds (a random stretch of it replaced by a shorter one, repaired and shortened with free
        /// time); 0 turns shortcuts off.
        shortcut_every: usize = ParamSpec::new("rounds", 300.0, 0.0, 1e9),
    }
}

/// The resolution of the bound IST-Db-RRT computes in every run (its time
/// counts in t_1): 16 slabs per world diagonal and 8 cells per slab reach
/// instead of the defaults' 25 and 10. On the suite it is 3 to 10 times
/// faster (1 to 8 ms per instance, the rotor elevator 41 ms, on this
/// machine class) and within 1 % of the default bound on the Wait rooms and
/// the elevators; it is looser where thin walls fall between its cells (the
/// bugtrap 6.6 s against 16.0 s, the shortcut 7.5 s against 10.8 s). Any
/// resolution is sound, so every bound it gives is still certified.
const BOUND_RESOLUTION: BoundOptions =
    BoundOptions { horizon: 300.0, slabs_per_diagonal: 16, cells_per_reach: 8, static_only: false };

/// The search state of IST-Db-RRT: ST-Db-RRT's trees with an informed
/// window and pruning.
pub struct IstDbRrt {
    params: IstDbRrtParams,
    pub(crate) search: Bidirectional,
    /// The window's lower end \[s\]: `max(T_lb, t_lb(start, goal))` with the
    /// certified bound `T_lb` (capped at the horizon), `t_lb` without.
    pub(crate) window_lower: f64,
    /// Whether `T_lb` lifted the window above ST-Db-RRT's (`T_lb > t_lb`);
    /// only then do failed connections grow it.
    pub(crate) lifted: bool,
    /// The lower bound on the time to the goal that prunes the trees.
    pub(crate) informed: Informed,
    /// Shortcuts repaired (a DDP call made) and accepted as a new best solution.
    pub(crate) shortcuts: (u64, u64),
}

impl Strategy for IstDbRrt {
    const NAME: &'static str = "ist-db-rrt";
    type Params = IstDbRrtParams;

    fn init(params: &IstDbRrtParams, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) -> Result<Self, Refusal> {
        let (model, scenario) = (ctx.model(), ctx.scenario());
        let horizon = params.space_time.horizon;
        let bound = arrival_lower_bound(scenario, &BoundOptions { horizon, ..BOUND_RESOLUTION });
        // An unreachable goal leaves nothing to search but the horizon itself.
        let certified = bound.t_lb.min(horizon);
        // A goal root is the goal state itself, so the model's centre-to-centre
        // `t_lb` bounds its time as well as `T_lb` (a bound to the goal region)
        // does, and the larger of the two is the window's lower end.
        let heuristic = model.lower_bound_time(ctx.start(), ctx.goal());
        let informed_window = params.bound_window == 1;
        let lifted = informed_window && certified > heuristic;
        let lower = if informed_window { certified.max(heuristic) } else { heuristic };
        let mut trees = TreePair::new(SpaceTimeMetric::new(model, params.space_time.lambda, true), model, ctx.start());
        ctx.open_window_at(&params.space_time, &mut trees.reverse, rng, informed_window.then_some(lower));
        let relax = Relaxation::of(scenario);
        let informed =
            Informed { goal: [ctx.goal()[0], ctx.goal()[1]], goal_radius: relax.goal_radius, speed: relax.speed };
        let expansion = PrimitiveExpansion::new(&params.primitives).with_pruning(informed);
        let search = Bidirectional::new(trees, expansion, &params.primitives, params.connect_steps);
        Ok(Self { params: *params, search, window_lower: lower, lifted, informed, shortcuts: (0, 0) })
    }

    fn search(&mut self, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) -> Flow {
        self.iteration(ctx, rng);
        Flow::Continue
    }

    fn tree_sizes(&self) -> (usize, usize) {
        self.search.trees.sizes()
    }
}

impl IstDbRrt {
    /// One round: every `shortcut_every`-th round of an anytime run with a
    /// solution is a shortcut; any other is a sampled round whose connection
    /// is repaired on the fixed grid, offered to the context, and (in an
    /// anytime run with a solution) shortened with free time.
    fn iteration(&mut self, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) {
        let p = self.params;
        let before = ctx.best_steps();
        if p.shortcut_every > 0
            && ctx.anytime()
            && before.is_some()
            && ctx.iterations().is_multiple_of(p.shortcut_every as u64)
        {
            self.shortcut(ctx, rng);
            if ctx.best_steps() != before {
                self.improved(ctx, rng);
            }
            return;
        }
        let Some((fi, ri)) = self.search.sampled_round(ctx, rng) else { return };
        let trees = &self.search.trees;
        let guess = assemble(ctx.model(), ctx.library(), &trees.forward, fi, &trees.reverse, ri);
        let repaired = repair(ctx, &guess, p.ddp_max_iter);
        // A connection fails when its repair fails or the checker refuses the result.
        if repaired.as_deref().and_then(|controls| ctx.accept(controls)).is_none() {
            let limit = if self.lifted { p.grow_after_failures as u64 } else { 0 };
            ctx.count_window_failure((limit, p.failure_backoff as u64), &mut self.search.trees.reverse, rng);
        }
        let Some(controls) = repaired else { return };
        // Free time from the repaired connection, whether or not it improved
        // on its own: its shortened form may. Only once a solution exists, so
        // that an anytime run is the first-solution run until its first
        // solution (free time from a refused connection costs DDP rounds the
        // search needs: on the unicycle2 lane switch a repair takes ~1 s).
        if ctx.anytime() && ctx.best().is_some() {
            let start = ctx.best().filter(|_| ctx.best_steps() != before).map(|b| b.controls().to_vec());
            self.offer_free_time(ctx, &start.unwrap_or(controls));
        }
        if ctx.best_steps() != before {
            self.improved(ctx, rng);
        }
    }

    /// After a new best solution: the trees are pruned to what can still
    /// improve on it, and new goal roots go only where an arrival can
    /// improve, in `[max(T_lb, t_lb), c*)`.
    fn improved(&mut self, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) {
        let Some(cost) = ctx.best().map(|b| b.cost()) else { return };
        if self.params.prune_trees == 1 {
            self.prune(ctx);
        }
        // The window's lower end never moves, so it is the one opened in `init`.
        let lower = self.window_lower.min(cost);
        ctx.add_goal_roots(&mut self.search.trees.reverse, lower, cost, rng);
    }

    /// One shortcut of the best solution (`K` steps): a stretch from step
    /// `i` to step `j` (uniform, `j >= i + 2`) is replaced by `m` steps,
    /// uniform between the model's lower-bound time from state `i` to state
    /// `j` and `j - i - 1` (no DDP call when that range is empty), the guess
    /// is repaired on the fixed grid, offered to the context and, when
    /// accepted, shortened with free time. The trees cannot shorten a
    /// solution whose parts free time has already tightened (their nodes
    /// keep the unshortened times); a shortcut works on the solution itself.
    fn shortcut(&mut self, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) {
        let p = &self.params;
        let Some(best) = ctx.best() else { return };
        let (model, k) = (ctx.model(), best.steps());
        if k < 3 {
            return;
        }
        let nx = model.nx();
        let i = index(rng, k - 1);
        let j = i + 2 + index(rng, k - i - 1);
        let (a, b) = (&best.states()[i * nx..(i + 1) * nx], &best.states()[j * nx..(j + 1) * nx]);
        let m_min = ((model.lower_bound_time(a, b) / model.dt()).ceil() as usize).max(1);
        if m_min >= j - i {
            return;
        }
        let m = m_min + index(rng, j - i - m_min);
        let guess = shortcut_guess(model, best.states(), best.controls(), (i, j), m);
        self.shortcuts.0 += 1;
        let Some(controls) = repair(ctx, &guess, p.ddp_max_iter) else { return };
        let Some(accepted) = ctx.accept(&controls) else { return };
        self.shortcuts.1 += 1;
        self.offer_free_time(ctx, accepted.controls());
    }

    /// Shortens `controls` with free time (`free_time_rounds` rounds, none
    /// after the time limit) and offers the result to the context.
    fn offer_free_time(&self, ctx: &mut PlanningContext<'_>, controls: &[f64]) {
        if self.params.free_time_rounds == 0 || ctx.time_is_up() {
            return;
        }
        if let Some(shorter) = free_time(ctx, controls, self.params.free_time_rounds) {
            ctx.accept(&shorter);
        }
    }

    /// Removes from both trees what can no longer improve on the best
    /// solution: forward nodes whose time plus the lower bound to the goal
    /// reaches its arrival, reverse nodes whose goal root does not arrive
    /// before it (the rules new nodes already follow, [`Informed`]). Without
    /// it the nearest neighbours of most samples are such nodes, every
    /// primitive applied to them is pruned, and the trees stop growing.
    fn prune(&mut self, ctx: &PlanningContext<'_>) {
        let Some(best) = ctx.best_steps() else { return };
        let (informed, dt) = (self.informed, ctx.model().dt());
        let promising = |tree: &SpaceTimeTree, i| informed.can_improve(tree.q(i), tree.step(i), dt, best);
        let arrives_earlier = |tree: &SpaceTimeTree, i| tree.root_step(i) < best;
        // An index that cannot be rebuilt leaves that tree unpruned, as before.
        let _ = self.search.prune(promising, arrives_earlier);
    }
}
