//! One planning run: the [`PlanningContext`] every planner works in, the
//! [`CheckedSolution`]s it accepts and the [`Outcome`] it closes with.
//!
//! Invariant: every solution in an `Outcome` has passed the independent
//! checker, `dynoflux_scenario::check`, against the run's scenario. It is a
//! type rule: a `CheckedSolution` has private fields and is made in one
//! place, [`PlanningContext::accept`], after the checker passed; an
//! `Outcome` is made only by the context, from the solutions it accepted,
//! and its status says `Solved` exactly when it holds one.
//!
//! The context owns what all planners share: the problem (model, world,
//! primitive library, start and goal), the clock and the termination
//! condition, the counters, the space-time window with its goal roots (for
//! the planners that sample in time) and the solutions with their anytime
//! trace. The planners keep only their own search state (trees, queues).

use std::time::Instant;

use dynoflux_collision::World;
use dynoflux_dynamics::Dynamics;
use dynoflux_dynamics::random::uniform;
use dynoflux_scenario::{Scenario, Trajectory};
use rand_chacha::ChaCha8Rng;

use crate::library::MotionLibrary;
use crate::params::SpaceTimeParams;
use crate::planner::Problem;
use crate::stats::Stats;
use crate::termination::Termination;
use crate::toolbox::sampler::{Sample, TimeWindow};
use crate::toolbox::tree::{Edge, NodeId, SpaceTimeTree};

/// How a run ended. Planning outcomes are values, not errors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// At least one solution passed the independent checker.
    Solved,
    /// The termination condition ended the run with no checked solution.
    NoSolution,
    /// The start state is invalid (out of bounds, in collision at t = 0, or
    /// violating the model's state bounds); nothing was searched.
    InvalidStart,
    /// The goal is outside the world or inside a static obstacle.
    InvalidGoal,
}

/// Why a problem was refused before any search.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// See [`Status::InvalidStart`].
    InvalidStart,
    /// See [`Status::InvalidGoal`].
    InvalidGoal,
}

impl From<Refusal> for Status {
    fn from(r: Refusal) -> Status {
        match r {
            Refusal::InvalidStart => Status::InvalidStart,
            Refusal::InvalidGoal => Status::InvalidGoal,
        }
    }
}

/// A trajectory that passed `dynoflux_scenario::check`: states at times
/// `k * dt` \[s\] from the start state at `t = 0` to the first state within
/// the goal tolerance. Only [`PlanningContext::accept`] makes one.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckedSolution {
    states: Vec<f64>,
    controls: Vec<f64>,
    dt: f64,
    steps: usize,
    cost: f64,
    found_at: f64,
}

impl CheckedSolution {
    /// States, flat, `(K + 1) * nx` (world frame, the model's units).
    pub fn states(&self) -> &[f64] {
        &self.states
    }

    /// Controls, flat, `K * nu`.
    pub fn controls(&self) -> &[f64] {
        &self.controls
    }

    /// Time step \[s\] (the model's).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Number of steps `K` (controls).
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Cost = duration `K * dt` \[s\].
    pub fn cost(&self) -> f64 {
        self.cost
    }

    /// Wall time \[s\] from the start of the run to when this solution was
    /// checked (so the first one's is t_1, optimisation time included).
    pub fn found_at(&self) -> f64 {
        self.found_at
    }

    /// The solution as a trajectory file's content (provenance left empty).
    pub fn to_trajectory(&self, robot: dynoflux_dynamics::RobotKind) -> Trajectory {
        let m = robot.model();
        Trajectory::new(
            robot,
            self.states.chunks(m.nx()).map(<[f64]>::to_vec).collect(),
            self.controls.chunks(m.nu()).map(<[f64]>::to_vec).collect(),
        )
    }
}

/// The result of one `Planner::solve` call.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    status: Status,
    solutions: Vec<CheckedSolution>,
    trace: Vec<(f64, f64)>,
    stats: Stats,
}

impl Outcome {
    /// How the run ended.
    pub fn status(&self) -> Status {
        self.status
    }

    /// The checked solutions in order of discovery, each cheaper than the previous.
    pub fn solutions(&self) -> &[CheckedSolution] {
        &self.solutions
    }

    /// Anytime trace: `(wall time \[s\], best cost so far \[s\])`, one entry per
    /// solution.
    pub fn trace(&self) -> &[(f64, f64)] {
        &self.trace
    }

    /// The counters.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// The first solution's wall time \[s\] (t_1).
    pub fn time_to_first(&self) -> Option<f64> {
        self.solutions.first().map(|s| s.found_at)
    }

    /// The best (last) solution.
    pub fn best(&self) -> Option<&CheckedSolution> {
        self.solutions.last()
    }

    /// The first solution's cost \[s\].
    pub fn first_cost(&self) -> Option<f64> {
        self.solutions.first().map(|s| s.cost)
    }

    /// The best cost \[s\].
    pub fn best_cost(&self) -> Option<f64> {
        self.best().map(|s| s.cost)
    }
}

/// A conditional space-time sample drawn by [`PlanningContext::sample`].
pub(crate) struct SpaceTimeSample {
    /// The state.
    pub(crate) q: Vec<f64>,
    /// Its time rounded to the grid, in steps of `dt`.
    pub(crate) step: i64,
    /// `(old, new)` upper bounds \[s\] when drawing it completed a batch and
    /// the window grew.
    pub(crate) grown: Option<(f64, f64)>,
}

/// Everything a planner shares with the others during one run (see the
/// module docs). The loop that drives a [`Strategy`](crate::Strategy) makes
/// it; a strategy reads the problem from it, counts in its [`Stats`] and
/// hands it candidate trajectories with [`PlanningContext::accept`].
pub struct PlanningContext<'p> {
    scenario: &'p Scenario,
    model: &'p dyn Dynamics,
    library: &'p MotionLibrary<'p>,
    termination: Termination,
    started: Instant,
    iterations: u64,
    stats: Stats,
    solutions: Vec<CheckedSolution>,
    trace: Vec<(f64, f64)>,
    window: Option<TimeWindow>,
    goal_roots: usize,
}

impl<'p> PlanningContext<'p> {
    /// A run of `problem` under `termination`; its clock starts now.
    pub(crate) fn new(problem: &Problem<'p>, termination: &Termination) -> Self {
        Self {
            scenario: problem.scenario,
            model: problem.model,
            library: problem.library,
            termination: *termination,
            started: Instant::now(),
            iterations: 0,
            stats: Stats::default(),
            solutions: Vec::new(),
            trace: Vec::new(),
            window: None,
            goal_roots: 0,
        }
    }

    /// The scenario the checker judges solutions against.
    pub fn scenario(&self) -> &'p Scenario {
        self.scenario
    }

    /// The robot model.
    pub fn model(&self) -> &'p dyn Dynamics {
        self.model
    }

    /// The collision world (bounds, static and moving obstacles).
    pub fn world(&self) -> &'p World {
        self.scenario.world()
    }

    /// The motion primitives with their lookups.
    pub fn library(&self) -> &'p MotionLibrary<'p> {
        self.library
    }

    /// The start state (at `t = 0`).
    pub fn start(&self) -> &'p [f64] {
        self.scenario.start()
    }

    /// The goal state.
    pub fn goal(&self) -> &'p [f64] {
        self.scenario.goal()
    }

    /// The goal tolerance in the model distance `d_Q`.
    pub fn goal_tolerance(&self) -> f64 {
        self.scenario.goal_tolerance()
    }

    /// The run's termination condition.
    pub fn termination(&self) -> &Termination {
        &self.termination
    }

    /// Whether the run goes on after its first solution (the termination
    /// does not stop at it): planners do their anytime work only then.
    pub fn anytime(&self) -> bool {
        !self.termination.stops_at_first_solution()
    }

    /// Wall time \[s\] since the run started.
    pub fn elapsed(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Whether the run's wall-clock limit has passed.
    pub fn time_is_up(&self) -> bool {
        self.termination.time_is_up(self.started)
    }

    /// Iterations begun so far (the current one included).
    pub fn iterations(&self) -> u64 {
        self.iterations
    }

    /// The counters so far.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// The counters, for a planner to count its work in.
    pub fn stats_mut(&mut self) -> &mut Stats {
        &mut self.stats
    }

    /// The accepted solutions so far, cheapest last.
    pub fn solutions(&self) -> &[CheckedSolution] {
        &self.solutions
    }

    /// The best solution so far.
    pub fn best(&self) -> Option<&CheckedSolution> {
        self.solutions.last()
    }

    /// The arrival time of the best solution so far, in steps of `dt`.
    pub fn best_steps(&self) -> Option<i64> {
        self.best().map(|s| s.steps() as i64)
    }

    /// Offers a candidate: `controls` (flat, `K * nu`) are rolled out
    /// exactly from the start, the trajectory is cut at its first state
    /// within the goal tolerance and handed to `dynoflux_scenario::check`.
    /// If the checker accepts it and it arrives strictly earlier than the
    /// best solution so far, it becomes the new best: it joins the
    /// solutions and the trace, and the time window (if any) closes at its
    /// arrival time. Returns the accepted solution.
    ///
    /// A candidate that never reaches the goal region is dropped silently;
    /// one the checker refuses counts in `Stats::checker_rejections`.
    pub fn accept(&mut self, controls: &[f64]) -> Option<CheckedSolution> {
        let found_at = self.elapsed();
        let solution = self.check(controls, found_at)?;
        if self.best_steps().is_some_and(|best| solution.steps() as i64 >= best) {
            return None;
        }
        if let Some(window) = &mut self.window {
            window.tighten(solution.cost);
        }
        self.trace.push((solution.found_at, solution.cost));
        self.solutions.push(solution.clone());
        Some(solution)
    }

    /// The only constructor of [`CheckedSolution`]: after the checker passed.
    fn check(&mut self, controls: &[f64], found_at: f64) -> Option<CheckedSolution> {
        let model = self.model;
        let (nx, nu) = (model.nx(), model.nu());
        let states = model.rollout(self.start(), controls);
        let k_total = controls.len() / nu;
        let goal = self.goal();
        let k_goal =
            (1..=k_total).find(|&k| model.distance(&states[k * nx..(k + 1) * nx], goal) <= self.goal_tolerance())?;
        let states = states[..(k_goal + 1) * nx].to_vec();
        let controls = controls[..k_goal * nu].to_vec();
        let trajectory = Trajectory::new(
            self.scenario.robot(),
            states.chunks(nx).map(<[f64]>::to_vec).collect(),
            controls.chunks(nu).map(<[f64]>::to_vec).collect(),
        );
        if !dynoflux_scenario::check(self.scenario, &trajectory).is_valid() {
            self.stats.checker_rejections += 1;
            return None;
        }
        let (dt, steps) = (model.dt(), k_goal);
        Some(CheckedSolution { cost: steps as f64 * dt, dt, steps, states, controls, found_at })
    }

    // ---- The loop's side (crate-internal) ----

    /// Why the problem cannot be planned, if it cannot.
    pub(crate) fn precheck(&self) -> Option<Refusal> {
        let (m, world) = (self.model, self.world());
        if !world.is_free(m, self.start(), 0.0) || m.state_violation(self.start()) > 0.0 {
            return Some(Refusal::InvalidStart);
        }
        if !world.in_bounds(self.goal()) || m.state_violation(self.goal()) > 0.0 {
            return Some(Refusal::InvalidGoal);
        }
        None
    }

    /// Whether the termination condition holds now.
    pub(crate) fn should_stop(&self) -> bool {
        self.termination.should_stop(self.started, self.iterations, self.solutions.len())
    }

    /// Counts the start of one iteration.
    pub(crate) fn begin_iteration(&mut self) {
        self.iterations += 1;
    }

    /// The outcome of a refused problem.
    pub(crate) fn refuse(self, refusal: Refusal) -> Outcome {
        Outcome { status: refusal.into(), solutions: Vec::new(), trace: Vec::new(), stats: self.stats }
    }

    /// The outcome of a run that searched: the counters get their end-of-run
    /// values (iterations, the tree sizes, search time = wall time minus
    /// optimisation time) and the status follows from the solutions.
    pub(crate) fn finish(self, forward_nodes: usize, reverse_nodes: usize) -> Outcome {
        let mut stats = self.stats;
        stats.iterations = self.iterations;
        stats.forward_nodes = forward_nodes as u64;
        stats.reverse_nodes = reverse_nodes as u64;
        stats.search_time = self.started.elapsed().as_secs_f64() - stats.optimization_time;
        let status = if self.solutions.is_empty() { Status::NoSolution } else { Status::Solved };
        Outcome { status, solutions: self.solutions, trace: self.trace, stats }
    }

    // ---- Space-time sampling (crate-internal) ----

    /// Opens the time window `[t_lb(start, goal), f * max(t_lb, 1 s)]`
    /// (capped at the horizon) for conditional space-time sampling, and
    /// adds its first goal roots to `reverse`. Returns them.
    pub(crate) fn open_window(
        &mut self,
        params: &SpaceTimeParams,
        reverse: &mut SpaceTimeTree,
        rng: &mut ChaCha8Rng,
    ) -> Vec<NodeId> {
        self.open_window_at(params, reverse, rng, None)
    }

    /// [`PlanningContext::open_window`] with the window's lower bound at
    /// `lower` \[s\] when given (an informed planner's certified arrival-time
    /// bound) instead of the model's `t_lb(start, goal)`.
    pub(crate) fn open_window_at(
        &mut self,
        params: &SpaceTimeParams,
        reverse: &mut SpaceTimeTree,
        rng: &mut ChaCha8Rng,
        lower: Option<f64>,
    ) -> Vec<NodeId> {
        let mut window = TimeWindow::new(self.model, self.start(), self.goal(), params.batch, params.range_factor);
        if let Some(lower) = lower {
            window = window.with_lower(lower);
        }
        let window = window.with_horizon(params.horizon);
        let (lower, upper) = (window.lower, window.upper);
        self.window = Some(window);
        self.goal_roots = params.goal_roots;
        self.add_goal_roots(reverse, lower, upper, rng)
    }

    /// The window's bounds `(lower, upper)` \[s\].
    ///
    /// # Panics
    /// If no window was opened: a programming error in the planner.
    pub(crate) fn window_bounds(&self) -> (f64, f64) {
        let w = self.window.as_ref().expect("the planner opened a time window");
        (w.lower, w.upper)
    }

    /// A conditional sample `(q, t)`: `q` uniform in the world, `t` uniform
    /// in the times from which the goal can still be reached within the
    /// window (100 tries; `None` if all failed). Counts towards the batch.
    pub(crate) fn sample(&mut self, rng: &mut ChaCha8Rng) -> Option<SpaceTimeSample> {
        let (model, world) = (self.model, self.world());
        let (start, goal) = (self.start(), self.goal());
        let window = self.window.as_mut().expect("the planner opened a time window");
        let before = window.upper;
        let Sample { q, t } = window.sample(model, rng, world.min(), world.max(), start, goal, 100)?;
        let grown = (window.upper > before).then_some((before, window.upper));
        Some(SpaceTimeSample { q, step: (t / model.dt()).round() as i64, grown })
    }

    /// Counts a failed repair of a connection in the window
    /// ([`TimeWindow::count_failure`] with `limit` and `backoff`); when that
    /// grows the window, adds goal roots in the new part of it to `reverse`.
    pub(crate) fn count_window_failure(
        &mut self,
        (limit, backoff): (u64, u64),
        reverse: &mut SpaceTimeTree,
        rng: &mut ChaCha8Rng,
    ) {
        let window = self.window.as_mut().expect("the planner opened a time window");
        if let Some((before, upper)) = window.count_failure(limit, backoff) {
            self.add_goal_roots(reverse, before, upper, rng);
        }
    }

    /// Adds goal roots (the goal state as a root at a grid time) to `tree`
    /// at the window's number of uniformly random times in `[lo, hi]` \[s\],
    /// skipping times at which the goal is occupied. Returns the new roots.
    pub(crate) fn add_goal_roots(
        &self,
        tree: &mut SpaceTimeTree,
        lo: f64,
        hi: f64,
        rng: &mut ChaCha8Rng,
    ) -> Vec<NodeId> {
        let (model, dt) = (self.model, self.model.dt());
        let mut added = Vec::new();
        for _ in 0..self.goal_roots {
            let t = uniform(rng, lo, hi);
            let step = (t / dt).ceil() as i64;
            if self.world().is_free(model, self.goal(), step as f64 * dt) {
                added.extend(tree.add(self.goal(), step, None, Edge::Root).ok());
            }
        }
        added
    }
}
