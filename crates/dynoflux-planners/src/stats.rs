//! The counters of a planning run.

/// Counters a planner fills during a run (in its
/// [`PlanningContext`](crate::PlanningContext)); the harness only reads them.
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
    /// Wall time in search \[s\] (everything but optimisation).
    pub search_time: f64,
    /// Wall time in trajectory optimisation \[s\].
    pub optimization_time: f64,
}
