//! What a planning run returns: a status enum, the solutions in order of
//! discovery, the anytime trace and the counters.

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

/// One checked solution: states at times `k * dt` from the start at `t = 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// States, flat, `(K + 1) * nx`.
    pub states: Vec<f64>,
    /// Controls, flat, `K * nu`.
    pub controls: Vec<f64>,
    /// Time step [s] (the model's).
    pub dt: f64,
    /// Cost = duration `K * dt` [s].
    pub cost: f64,
    /// Wall time [s] from the start of `solve` to when this solution was
    /// checked (so the first one's is t_1, DDP time included).
    pub found_at: f64,
}

impl Solution {
    /// The solution as a trajectory file's content (provenance left empty).
    pub fn to_trajectory(&self, robot: dynoflux_dynamics::RobotKind) -> dynoflux_scenario::Trajectory {
        let m = robot.model();
        dynoflux_scenario::Trajectory::new(
            robot,
            self.states.chunks(m.nx()).map(<[f64]>::to_vec).collect(),
            self.controls.chunks(m.nu()).map(<[f64]>::to_vec).collect(),
        )
    }

    /// Number of controls `K`.
    pub fn len(&self) -> usize {
        ((self.cost / self.dt).round()) as usize
    }

    /// Whether the trajectory has no controls.
    pub fn is_empty(&self) -> bool {
        self.controls.is_empty()
    }
}

/// Counters a planner fills during a run; the harness only reads them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stats {
    /// Planner iterations (sample, expand, connect rounds).
    pub iterations: u64,
    /// Nodes in the forward (start) tree(s) at the end.
    pub forward_nodes: u64,
    /// Nodes in the reverse (goal) tree(s) at the end.
    pub reverse_nodes: u64,
    /// Single-state collision checks (one footprint against the world at one time).
    pub collision_checks: u64,
    /// Primitive applications tried (including rejected ones).
    pub primitive_applications: u64,
    /// Random action rollouts tried (KIST, ST-GBRRT).
    pub rollouts: u64,
    /// Trajectory-optimisation calls.
    pub ddp_calls: u64,
    /// Sum of DDP iterations over those calls.
    pub ddp_iterations: u64,
    /// Candidate solutions rejected by the independent checker.
    pub checker_rejections: u64,
    /// Wall time in search [s] (everything but optimisation).
    pub search_time: f64,
    /// Wall time in trajectory optimisation [s].
    pub optimization_time: f64,
}

/// The result of one `Planner::solve` call.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// How the run ended.
    pub status: Status,
    /// Checked solutions in order of discovery (each cheaper than the previous).
    pub solutions: Vec<Solution>,
    /// Anytime trace: `(wall time [s], best cost so far [s])`, one entry per
    /// improvement.
    pub trace: Vec<(f64, f64)>,
    /// Counters.
    pub stats: Stats,
}

impl Outcome {
    /// An outcome with no solutions.
    pub fn empty(status: Status, stats: Stats) -> Self {
        Self { status, solutions: Vec::new(), trace: Vec::new(), stats }
    }

    /// Closes a run that searched: stores `stats` with the end-of-run
    /// counters filled in (iterations, tree sizes, search time = wall time
    /// since `started` minus the optimisation time) and sets the status from
    /// the solutions. Shared by all planners so that the counters mean the
    /// same everywhere.
    pub(crate) fn finish(
        mut self,
        mut stats: Stats,
        started: std::time::Instant,
        iterations: u64,
        forward_nodes: usize,
        reverse_nodes: usize,
    ) -> Self {
        stats.iterations = iterations;
        stats.forward_nodes = forward_nodes as u64;
        stats.reverse_nodes = reverse_nodes as u64;
        stats.search_time = started.elapsed().as_secs_f64() - stats.optimization_time;
        self.status = if self.solutions.is_empty() { Status::NoSolution } else { Status::Solved };
        self.stats = stats;
        self
    }

    /// The first solution's wall time [s] (t_1).
    pub fn time_to_first(&self) -> Option<f64> {
        self.solutions.first().map(|s| s.found_at)
    }

    /// The best (last) solution.
    pub fn best(&self) -> Option<&Solution> {
        self.solutions.last()
    }

    /// The first solution's cost [s].
    pub fn first_cost(&self) -> Option<f64> {
        self.solutions.first().map(|s| s.cost)
    }

    /// The best cost [s].
    pub fn best_cost(&self) -> Option<f64> {
        self.best().map(|s| s.cost)
    }
}
