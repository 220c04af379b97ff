//! Feasibility-driven, box-constrained DDP with time-dependent collision
//! costs: turns discontinuity-bounded paths into dynamically feasible
//! trajectories (the paper's repair step), and solves the time-optimal
//! primitive generator's problems.
//!
//! What goes in: a model implementing [`dynoflux_dynamics::Dynamics`]
//! (analytic Jacobians), a [`Cost`] (usually [`RepairCost`], which queries a
//! [`DistanceField`] at each node's time), the start state, the start time
//! `t0` [s] and a warm start of `K + 1` states and `K` controls that may have
//! gaps. What comes out: a [`Solution`] with a [`Termination`] reason,
//! counters and the trajectory. This crate knows nothing about obstacle
//! geometry; the collision crate provides a field through an adapter.
//!
//! # Problem
//!
//! On a fixed grid of `K` steps of the model's `dt` (node `k` at
//! `t_k = t0 + k dt`), minimise `sum_k l_k(x_k, u_k) + l_K(x_K)` subject to
//! `x_{k+1} = step(x_k, u_k)`, `x_0` fixed, and `u_lb <= u_k <= u_ub`.
//! Angle components live on SO(2): every state difference goes through
//! `Dynamics::state_difference` and every update through
//! `Dynamics::integrate`, so wrapping at +-pi never produces a jump.
//!
//! # Algorithm (FDDP with a box-QP backward pass)
//!
//! Each iteration, at the current iterate `(x, u)` with gaps
//! `f_k = step(x_k, u_k) - x_{k+1}` (tangent difference):
//!
//! 1. **Derivatives.** Jacobians `F_x, F_u` of `step` and Gauss-Newton cost
//!    derivatives at every node.
//! 2. **Backward pass with gaps** (multiple shooting, Mastalli et al. 2020).
//!    The value gradient is taken at the far end of each gap,
//!    `V'_x + V'_xx f_k`, so the quadratic model is that of the affine
//!    dynamics `dx_{k+1} = F_x dx + F_u du + f_k`. Per knot the feed-forward
//!    step `k_k` solves the box QP `min 0.5 du^T (Q_uu + mu I) du + Q_u^T du`
//!    with `u_lb - u_k <= du <= u_ub - u_k` by projected Newton (Tassa,
//!    Mansard, Todorov 2014; warm-started from the previous iteration's
//!    step). The feedback `K_k` acts on the free controls only
//!    (`K_F = -(Q_uu + mu I)_FF^{-1} Q_ux,F`, clamped rows zero). The value
//!    function uses the general form `V = Q + K^T Q_u + Q_ux^T k + ...` with
//!    the unregularised `Q_uu`, so it is the model's exact cost-to-go of the
//!    clamped policy.
//! 3. **Expected improvement.** Deviations of the linearised dynamics under
//!    the policy `du = alpha k + K dx`, with the gaps closed by the fraction
//!    `alpha`, are linear in `alpha`; one rollout of the linear model gives
//!    the quadratic model `Delta J(alpha) = alpha g + 0.5 alpha^2 h`.
//! 4. **Stopping rule.** Converged when the trajectory is feasible (every gap
//!    at most `gap_tol`) and a full step is expected to change the cost by
//!    less than `th_stop` (`|g + h / 2| < th_stop`), checked before the line
//!    search; otherwise stop after `max_iter` iterations. If the expected
//!    change is that small only because the regularisation dominates `Q_uu`
//!    (it exceeds the largest diagonal entry), the solver has stalled, not
//!    converged: [`Termination::LineSearchFailed`].
//! 5. **Forward pass** (nonlinear, step lengths `1, 1/2, ...` down to
//!    `alpha_min`): `u'_k = clamp(u_k + alpha k_k + K_k (x'_k - x_k))`, and
//!    `x'_{k+1} = step(x'_k, u'_k) - (1 - alpha) f_k`: the step length also
//!    closes that fraction of every gap (a full step gives a rollout, and a
//!    feasible iterate stays feasible). A trial is accepted if the actual
//!    reduction is at least `accept_ratio` (0.1) times the predicted one. When
//!    the model predicts no decrease, an infeasible iterate (closing gaps can
//!    cost) accepts an increase of at most `accept_ratio_increase` (2) times
//!    the predicted one, and a feasible iterate any true decrease.
//! 6. **Regularisation schedule** (Levenberg-Marquardt on `Q_uu`): start at
//!    `reg_init`; divide by `reg_factor` (10) after a step longer than 0.5,
//!    multiply after a step of at most 0.01 or a failed line search, and also
//!    while `Q_uu + mu I` is not positive definite in the backward pass
//!    (repeat it). A failed line search at `reg_max` ends the solve
//!    ([`Termination::LineSearchFailed`]); a backward pass that fails at
//!    `reg_max` ends it as [`Termination::Diverged`].
//!
//! **Curvature.** By default (Crocoddyl's FDDP) `Q` is Gauss-Newton: built
//! from the Jacobians of `step` only. With
//! [`DynamicsCurvature::FiniteDifference`] (the default of
//! [`SolverOptions::repair`]) the backward pass adds
//! `sum_i (V'_x + V'_xx f)_i * Hessian(step_i)` by forward differences of the
//! analytic Jacobians (full DDP). That costs `nx + nu` Jacobian
//! evaluations per knot and iteration, and pays off where the optimum uses
//! the nonholonomic curvature: parking-like manoeuvres under tight control
//! limits and collision detours. Where the curvature makes the model
//! untrustworthy (a line search needed a step shorter than 1/2), the next
//! pass is Gauss-Newton.
//!
//! The returned trajectory is the last accepted iterate: controls are always
//! inside the box; states are a rollout when `max_gap` is zero.
//!
//! # Performance
//!
//! All per-knot buffers live in a [`Workspace`] (reusable across solves with
//! [`solve_with`]); the inner loops allocate nothing and use small row-major
//! kernels instead of a general matrix library. The solver prints nothing.
//!
//! # Example
//!
//! ```
//! use dynoflux_ddp::{RepairCost, SolverOptions, Termination, solve};
//! use dynoflux_dynamics::{Dynamics, RobotKind};
//! let model = RobotKind::Unicycle1.model();
//! let cost = RepairCost::for_model(model.as_ref(), &[0.3, 0.1, 0.0], None, None).unwrap();
//! let (k, x0) = (30, [0.0; 3]);
//! let sol = solve(model.as_ref(), &cost, &x0, 0.0, &vec![0.0; (k + 1) * 3], &vec![0.0; k * 2], &SolverOptions::repair())
//!     .unwrap();
//! assert_eq!(sol.status, Termination::Converged);
//! assert_eq!(sol.max_gap, 0.0);
//! assert!(sol.controls.iter().all(|u| u.abs() <= 0.5));
//! ```

mod box_qp;
mod cost;
mod dense;
mod field;
mod options;
mod repair_cost;
mod solution;
mod solver;
mod warm_start;

pub use cost::{Cost, RunningDerivatives, TerminalDerivatives};
pub use field::{DISTANCE_RATE_CUTOFF_PAD, DISTANCE_RATE_STEP, DistanceField};
pub use options::{DynamicsCurvature, SolverOptions};
pub use repair_cost::{CostWeights, HitchPenalty, MAX_STATE, RepairCost, RepairCostError};
pub use solution::{Solution, SolveError, Termination};
pub use solver::{Workspace, solve, solve_with};
pub use warm_start::smooth_guess;
