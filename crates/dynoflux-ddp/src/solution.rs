//! What a solve returns: the outcome enum, counters and the trajectory.

use std::time::Duration;

/// Why the solver stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Termination {
    /// The trajectory is feasible (gaps at most `gap_tol`), a full step is
    /// expected to reduce the cost by less than `th_stop`, and the
    /// regularisation is at most the largest diagonal entry of `Q_uu`.
    Converged,
    /// `max_iter` iterations without meeting the stopping rule.
    MaxIterations,
    /// The line search kept failing: either until the regularisation reached
    /// its maximum, or until the regularisation dominated `Q_uu` (larger than
    /// its largest diagonal entry) and shrank the expected improvement below
    /// `th_stop` (a stall, not a stationary point).
    LineSearchFailed,
    /// The cost of the warm start is not finite, or the backward pass found
    /// no positive-definite `Q_uu` even at the maximum regularisation.
    Diverged,
}

/// The result of [`solve`](crate::solve): the best iterate found (the warm
/// start itself if no step was accepted), with counters.
///
/// `states` is `(K + 1) * nx` flat (state `k` at time `t0 + k * dt`), `controls`
/// is `K * nu` flat and always inside the control box. The trajectory is a
/// rollout of `controls` only when `max_gap` is zero (after a full step);
/// otherwise it still has gaps `step(x_k, u_k) - x_{k+1}`.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// Why the solver stopped.
    pub status: Termination,
    /// Iterations that ran a line search (accepted or not).
    pub iterations: usize,
    /// Total cost of the returned trajectory.
    pub cost: f64,
    /// Cost of the (clamped, smoothed) warm start.
    pub initial_cost: f64,
    /// Largest gap of the returned trajectory: infinity norm of the tangent
    /// difference `step(x_k, u_k) - x_{k+1}`, in state units.
    pub max_gap: f64,
    /// Wall time spent inside the solver.
    pub solve_time: Duration,
    /// Forward rollouts tried by the line search (each costs `K` steps and
    /// cost evaluations).
    pub line_search_trials: usize,
    /// Backward passes run, including those repeated after a non-positive-
    /// definite `Q_uu`.
    pub backward_passes: usize,
    /// Regularisation at the end.
    pub regularization: f64,
    /// States, `(K + 1) * nx` flat.
    pub states: Vec<f64>,
    /// Controls, `K * nu` flat.
    pub controls: Vec<f64>,
}

/// Misuse of [`solve`](crate::solve): inputs of the wrong shape, non-finite
/// inputs or options out of range. Outcomes of a well-posed solve are
/// [`Termination`] values, not errors.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// `x0` does not have `nx` entries.
    #[error("x0 has {got} entries, the model's state has {expected}")]
    InitialStateLength {
        /// The model's `nx`.
        expected: usize,
        /// `x0.len()`.
        got: usize,
    },
    /// The warm-start controls are empty or not a multiple of `nu`.
    #[error("warm_controls has {got} entries: expected a positive multiple of nu = {nu}")]
    ControlLength {
        /// The model's `nu`.
        nu: usize,
        /// `warm_controls.len()`.
        got: usize,
    },
    /// The warm-start states do not number `K + 1`.
    #[error("warm_states has {got} entries, expected (K + 1) * nx = {expected} for K = {steps} controls")]
    StateLength {
        /// `(K + 1) * nx`.
        expected: usize,
        /// `warm_states.len()`.
        got: usize,
        /// `K`.
        steps: usize,
    },
    /// A non-finite number in `x0`, the warm start or `t0`.
    #[error("non-finite value in {what} at index {index}")]
    NonFinite {
        /// Which input (`"x0"`, `"warm_states"`, `"warm_controls"`, `"t0"`).
        what: &'static str,
        /// Flat index of the value.
        index: usize,
    },
    /// The model's control box is empty or not a box (`lower > upper` or NaN).
    #[error("the model's control bounds are invalid at component {index}: [{lower}, {upper}]")]
    ControlBounds {
        /// Control component.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// The model's time step is not positive and finite.
    #[error("the model's dt = {0} is not a positive finite number of seconds")]
    TimeStep(f64),
    /// An option is out of range.
    #[error("solver option `{name}` = {value} is out of range")]
    InvalidOption {
        /// Field name in `SolverOptions`.
        name: &'static str,
        /// Its value.
        value: f64,
    },
}
