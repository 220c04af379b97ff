//! Free-time repair: the duration of each step becomes a decision variable,
//! and the result comes back as an ordinary trajectory on the model's fixed
//! `dt` grid. The formulation, the way back to the grid and an example are in
//! the crate docs ("Free-time repair").
//!
//! What goes in: a model, the planners' [`RepairCost`] (goal, world box,
//! collision field), the start state and time, and a warm start on the grid
//! (`K + 1` states, `K` controls; a feasible trajectory or a gapped guess).
//! What comes out: [`solve_free_time`] gives a [`FreeTimeSolution`] (node
//! clock times, per-step time scales, duration); [`resample_to_grid`] puts
//! such a trajectory onto the grid; [`repair_free_time`] runs solve,
//! resampling and a fixed-time polish and returns either a shorter, checked
//! grid [`Solution`](crate::Solution) or the reason to keep the input.
//!
//! Invariant: a [`FreeTimeOutcome::Shortened`] trajectory has fewer steps
//! than the input, is an exact rollout of its controls on the grid and has
//! passed every check (bounds, collision at the grid times, goal). Boundary:
//! this module only composes the fixed-time solver ([`solve`](crate::solve)),
//! which it does not change; the free-time problem reaches it as a wrapped
//! model (`scaled_model`: clock state, scale control) and a wrapped cost
//! (`scaled_cost`: duration plus the repair cost at the scaled times).

mod pipeline;
mod resample;
mod scaled_cost;
mod scaled_model;

use std::time::{Duration, Instant};

use dynoflux_dynamics::Dynamics;

pub use pipeline::{FreeTimeOutcome, FreeTimeRepair, KeepReason, Rejection, repair_free_time};
pub use resample::{GridGuess, resample_to_grid};

use crate::options::{DynamicsCurvature, SolverOptions};
use crate::repair_cost::{MAX_STATE, RepairCost};
use crate::solution::{SolveError, Termination};
use crate::solver::solve;
use scaled_cost::FreeTimeCost;
use scaled_model::TimeScaled;

/// Parameters of the free-time solve and of the pipeline
/// ([`repair_free_time`]).
#[derive(Clone, Debug, PartialEq)]
pub struct FreeTimeOptions {
    /// Smallest time scale `s_min`: a step lasts at least `s_min * dt` (0.5).
    pub scale_min: f64,
    /// Largest time scale `s_max` (2).
    pub scale_max: f64,
    /// Duration weight `w_T` [1/s]: the cost of one second of duration
    /// (10; the other terms keep their [`RepairCost`] weights).
    pub duration_weight: f64,
    /// Options of the free-time solve ([`SolverOptions::repair`]).
    pub solver: SolverOptions,
    /// Options of the fixed-time polish ([`SolverOptions::repair`]).
    pub polish: SolverOptions,
    /// Largest model distance `d_Q` (`Dynamics::distance`) between a polished
    /// trajectory's last state and the goal (0.05; set it to the checker's
    /// goal tolerance).
    pub goal_tolerance: f64,
    /// How many grid sizes a round polishes: `ceil(T / dt)`, then one step
    /// more each time, never reaching the input's `K` (3).
    pub grid_attempts: usize,
    /// Most rounds of [`repair_free_time`] (3): a round shortens by at most
    /// the factor `scale_min`, and the next one starts from its result while
    /// that bound was active.
    pub rounds: usize,
}

impl Default for FreeTimeOptions {
    fn default() -> Self {
        Self {
            scale_min: 0.5,
            scale_max: 2.0,
            duration_weight: 10.0,
            solver: SolverOptions { dynamics_curvature: DynamicsCurvature::GaussNewton, ..SolverOptions::repair() },
            polish: SolverOptions::repair(),
            goal_tolerance: 0.05,
            grid_attempts: 3,
            rounds: 3,
        }
    }
}

impl FreeTimeOptions {
    /// Checks the ranges of every field (and of both solver options).
    pub fn validate(&self) -> Result<(), FreeTimeError> {
        let bad = |name: &'static str, value: f64| Err(FreeTimeError::InvalidOption { name, value });
        if !(self.scale_min > 0.0 && self.scale_min.is_finite()) {
            return bad("scale_min", self.scale_min);
        }
        if !(self.scale_max >= self.scale_min && self.scale_max.is_finite()) {
            return bad("scale_max", self.scale_max);
        }
        if !(self.duration_weight >= 0.0 && self.duration_weight.is_finite()) {
            return bad("duration_weight", self.duration_weight);
        }
        if !(self.goal_tolerance >= 0.0 && self.goal_tolerance.is_finite()) {
            return bad("goal_tolerance", self.goal_tolerance);
        }
        if self.grid_attempts == 0 {
            return bad("grid_attempts", 0.0);
        }
        if self.rounds == 0 {
            return bad("rounds", 0.0);
        }
        self.solver.validate()?;
        self.polish.validate()?;
        Ok(())
    }
}

/// Misuse of the free-time functions: inputs of the wrong shape, options out
/// of range, or a cost built for another model.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FreeTimeError {
    /// The fixed-time solver rejected the inputs.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// An option is out of range.
    #[error("free-time option `{name}` = {value} is out of range")]
    InvalidOption {
        /// Field name in `FreeTimeOptions`.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The model's dimensions are not supported (state at most
    /// [`MAX_STATE`](crate::MAX_STATE), control at most 8), or the cost was
    /// built for a model of other dimensions.
    #[error(
        "model with nx = {nx}, nu = {nu} is unsupported or does not match the cost (nx = {cost_nx}, nu = {cost_nu})"
    )]
    Dimensions {
        /// The model's `nx`.
        nx: usize,
        /// The model's `nu`.
        nu: usize,
        /// The cost's `nx`.
        cost_nx: usize,
        /// The cost's `nu`.
        cost_nu: usize,
    },
    /// A trajectory to resample does not have `K + 1` times, `(K + 1) * nx`
    /// states and `K * nu` controls with `K >= 1`.
    #[error("trajectory shape: {times} times, {states} state and {controls} control entries")]
    TrajectoryShape {
        /// `times.len()`.
        times: usize,
        /// `states.len()`.
        states: usize,
        /// `controls.len()`.
        controls: usize,
    },
    /// Node times are not finite and strictly increasing at `index`.
    #[error("node times are not finite and strictly increasing at index {index}")]
    TimesNotIncreasing {
        /// First index `i` with `times[i + 1] <= times[i]`.
        index: usize,
    },
    /// A grid of zero steps was asked for.
    #[error("a grid needs at least one step")]
    ZeroSteps,
}

/// The result of [`solve_free_time`]: a trajectory whose steps last
/// `scales[k] * dt` seconds (not on the model's grid), with counters.
#[derive(Clone, Debug, PartialEq)]
pub struct FreeTimeSolution {
    /// Why the solver stopped.
    pub status: Termination,
    /// Iterations that ran a line search.
    pub iterations: usize,
    /// Forward rollouts tried by the line search.
    pub line_search_trials: usize,
    /// Objective of the returned trajectory (duration term included).
    pub cost: f64,
    /// Objective of the warm start (all scales 1).
    pub initial_cost: f64,
    /// Duration `T = times[K] - times[0]` [s].
    pub duration: f64,
    /// Largest gap (state units) of the returned trajectory; zero after a
    /// full step.
    pub max_gap: f64,
    /// Wall time spent inside the solver.
    pub solve_time: Duration,
    /// Time scales `s_k`, `K` entries in `[scale_min, scale_max]`.
    pub scales: Vec<f64>,
    /// Node clock times [s], `K + 1` entries from `t0`:
    /// `times[k + 1] = times[k] + scales[k] * dt`.
    pub times: Vec<f64>,
    /// States, `(K + 1) * nx` flat (state `k` at `times[k]`).
    pub states: Vec<f64>,
    /// Controls, `K * nu` flat, inside the control box.
    pub controls: Vec<f64>,
}

impl FreeTimeSolution {
    /// The smallest grid that holds the duration: `ceil(T / dt)` steps (a
    /// duration within `1e-6` steps above a whole number rounds down), at
    /// least one.
    pub fn grid_steps(&self, dt: f64) -> usize {
        ((self.duration / dt - 1e-6).ceil() as usize).max(1)
    }
}

/// Solves the free-time problem (crate docs, "Free-time repair") from the
/// warm start (`K + 1` states and `K` controls on the model's grid from `t0`
/// [s], gaps allowed; the scales start at 1).
///
/// The cost's weights, goal, bounds and field are those of the fixed-time
/// repair; `options.duration_weight` prices the duration, `options.solver`
/// drives the solve. The number of nodes stays `K`.
pub fn solve_free_time<M: Dynamics + ?Sized>(
    model: &M,
    cost: &RepairCost<'_>,
    x0: &[f64],
    t0: f64,
    warm_states: &[f64],
    warm_controls: &[f64],
    options: &FreeTimeOptions,
) -> Result<FreeTimeSolution, FreeTimeError> {
    let start = Instant::now();
    options.validate()?;
    let (nx, nu) = (model.nx(), model.nu());
    let (cost_nx, cost_nu) = cost.dimensions();
    if nx > MAX_STATE || nu > FreeTimeCost::MAX_CONTROL || (nx, nu) != (cost_nx, cost_nu) {
        return Err(FreeTimeError::Dimensions { nx, nu, cost_nx, cost_nu });
    }
    // The fixed-time solver's own checks give the shape errors in terms of
    // the caller's arrays.
    if x0.len() != nx {
        return Err(SolveError::InitialStateLength { expected: nx, got: x0.len() }.into());
    }
    if warm_controls.is_empty() || !warm_controls.len().is_multiple_of(nu) {
        return Err(SolveError::ControlLength { nu, got: warm_controls.len() }.into());
    }
    let steps = warm_controls.len() / nu;
    if warm_states.len() != (steps + 1) * nx {
        return Err(SolveError::StateLength { expected: (steps + 1) * nx, got: warm_states.len(), steps }.into());
    }
    let dt = model.dt();
    let (na, ma) = (nx + 1, nu + 1);
    let mut xa = Vec::with_capacity((steps + 1) * na);
    for k in 0..=steps {
        xa.extend_from_slice(&warm_states[k * nx..(k + 1) * nx]);
        xa.push(t0 + k as f64 * dt);
    }
    let mut ua = Vec::with_capacity(steps * ma);
    for k in 0..steps {
        ua.extend_from_slice(&warm_controls[k * nu..(k + 1) * nu]);
        ua.push(1.0);
    }
    let mut x0a = x0.to_vec();
    x0a.push(t0);

    let scaled = TimeScaled::new(model, options.scale_min, options.scale_max);
    let free_cost = FreeTimeCost::new(cost, nx, nu, dt, options.duration_weight);
    let sol = solve(&scaled, &free_cost, &x0a, t0, &xa, &ua, &options.solver)?;

    let times: Vec<f64> = (0..=steps).map(|k| sol.states[k * na + nx]).collect();
    let states = (0..=steps).flat_map(|k| sol.states[k * na..k * na + nx].iter().copied()).collect();
    let scales = (0..steps).map(|k| sol.controls[k * ma + nu]).collect();
    let controls = (0..steps).flat_map(|k| sol.controls[k * ma..k * ma + nu].iter().copied()).collect();
    Ok(FreeTimeSolution {
        status: sol.status,
        iterations: sol.iterations,
        line_search_trials: sol.line_search_trials,
        cost: sol.cost,
        initial_cost: sol.initial_cost,
        duration: times[steps] - times[0],
        max_gap: sol.max_gap,
        solve_time: start.elapsed(),
        scales,
        times,
        states,
        controls,
    })
}
