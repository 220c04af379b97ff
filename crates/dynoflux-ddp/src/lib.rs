//! Feasibility-driven, box-constrained DDP with time-dependent collision
//! costs: turns discontinuity-bounded paths into dynamically feasible
//! trajectories (the paper's repair step), solves the time-optimal
//! primitive generator's problems, and shortens trajectories by free-time
//! repair.
//!
//! What goes in: a model implementing [`dynoflux_dynamics::Dynamics`]
//! (analytic Jacobians), a [`Cost`] (usually [`RepairCost`], which queries a
//! [`DistanceField`] at each node's time), the start state, the start time
//! `t0` [s] and a warm start of `K + 1` states and `K` controls that may have
//! gaps. What comes out: a [`Solution`] with a [`Termination`] reason,
//! counters and the trajectory. This crate knows nothing about obstacle
//! geometry; the collision crate provides a field through an adapter.
//!
//! Free-time repair ([`repair_free_time`], see "Free-time repair" below)
//! takes the same inputs and shortens the trajectory: the duration of every
//! step becomes a variable, and the result comes back as an ordinary
//! trajectory on the `dt` grid ([`FreeTimeOutcome::Shortened`] with a
//! [`Solution`]) or the advice to keep the input ([`FreeTimeOutcome::Kept`]).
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
//! # Free-time repair
//!
//! **Formulation.** Each step `k` gets a time scale `s_k` in
//! `[s_min, s_max]` (dimensionless, default `[0.5, 2]`): it lasts `s_k dt`
//! seconds. The state is augmented by the clock `tau` [s] and the control by
//! `s`, and the fixed-time solver above solves the augmented problem
//! unchanged:
//!
//! - dynamics `x_{k+1} = x_k (+) s_k (step(x_k, u_k) (-) x_k)`, the explicit
//!   Euler step of length `s_k dt` (`(-)`, `(+)` are the model's
//!   `state_difference` and `integrate`, so angles never jump; the Jacobians
//!   are `I + s (F_x - I)`, `s F_u` and `step (-) x` for `s`), and
//!   `tau_{k+1} = tau_k + s_k dt` from `tau_0 = t0`;
//! - objective `sum_k [w_T s_k dt + 0.5 ||w_u (u_k - u_ref)||^2 +
//!   collision(x_k, tau_k) + bounds(x_k) + hitch(x_k)] + goal(x_K) +
//!   collision(x_K, tau_K) + bounds(x_K) + hitch(x_K)`: the duration
//!   `T = sum_k s_k dt` [s] priced at `w_T` (default 10 per second) plus the
//!   [`RepairCost`] terms with their usual weights, every collision query at
//!   the node's own scaled time. The clock's gradient (hence that of every
//!   earlier `s_j`, through the dynamics) uses
//!   [`DistanceField::distance_rate`] (Gauss-Newton: the residual's gradient
//!   is `(grad_x sd, d sd / dt)`);
//! - the box `u_lb <= u_k <= u_ub`, `s_min <= s_k <= s_max` is the solver's
//!   control box.
//!
//! The warm start is the input on its own grid (all scales 1); the number of
//! nodes stays its `K`, so a solve shortens by at most the factor `s_min`.
//! The free-time solve defaults to Gauss-Newton curvature: the product
//! `s_k * f(x_k, u_k)` makes full DDP's `Q_uu` indefinite until the
//! regularisation dominates it, which stalls the scales (on the benchmark's
//! repair problem, unicycle1, K = 150, 15 discs, from its 15 s repair: 50
//! full-DDP iterations reach 8.8 s, 50 Gauss-Newton iterations 8.4 s in two
//! thirds of the time).
//!
//! **Back to the grid.** [`repair_free_time`] resamples the free-time
//! solution onto `K' = ceil(T / dt)` steps ([`resample_to_grid`]: the
//! duration spread evenly over the grid, states interpolated on the Euler
//! segments, controls averaged over each grid step), polishes it with the
//! fixed-time [`solve`] and the same [`RepairCost`], and accepts it only if
//! the checker downstream would: an exact rollout of its controls from `x0`,
//! controls in the box, states in their bounds, no penetration at any node's
//! grid time `t0 + k dt`, the last state within
//! [`FreeTimeOptions::goal_tolerance`] of the goal. Failing that it tries
//! `K' + 1`, ... ([`FreeTimeOptions::grid_attempts`], always fewer steps than
//! the input), and then reports [`FreeTimeOutcome::Kept`]: a call never makes
//! a trajectory worse. While a round succeeds with a scale at `s_min`, the
//! next round starts from its result ([`FreeTimeOptions::rounds`]).
//!
//! ```
//! use dynoflux_ddp::{FreeTimeOptions, FreeTimeOutcome, RepairCost, repair_free_time};
//! use dynoflux_dynamics::{Dynamics, RobotKind};
//! let model = RobotKind::Unicycle1.model();
//! let (x0, goal) = ([0.0; 3], [1.0, 0.0, 0.0]);
//! // A feasible but slow input: 0.25 m/s for 4 s (the limit is 0.5 m/s).
//! let controls = [0.25, 0.0].repeat(40);
//! let states = model.rollout(&x0, &controls);
//! let cost = RepairCost::for_model(model.as_ref(), &goal, None, None).unwrap();
//! let options = FreeTimeOptions { goal_tolerance: 0.05, ..FreeTimeOptions::default() };
//! let repaired = repair_free_time(model.as_ref(), &cost, &x0, 0.0, &states, &controls, &options).unwrap();
//! let FreeTimeOutcome::Shortened(sol) = repaired.outcome else { panic!("{:?}", repaired.outcome) };
//! assert!(sol.controls.len() / 2 <= 21); // 2 s at full speed, plus rounding
//! assert_eq!(model.rollout(&x0, &sol.controls), sol.states);
//! assert!(model.distance(&sol.states[sol.states.len() - 3..], &goal) < 0.05);
//! ```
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
mod free_time;
mod options;
mod repair_cost;
mod solution;
mod solver;
mod warm_start;

pub use cost::{Cost, RunningDerivatives, TerminalDerivatives};
pub use field::{DISTANCE_RATE_CUTOFF_PAD, DISTANCE_RATE_STEP, DistanceField};
pub use free_time::{
    FreeTimeError, FreeTimeOptions, FreeTimeOutcome, FreeTimeRepair, FreeTimeSolution, GridGuess, KeepReason,
    Rejection, repair_free_time, resample_to_grid, solve_free_time,
};
pub use options::{DynamicsCurvature, SolverOptions};
pub use repair_cost::{CostWeights, HitchPenalty, MAX_STATE, RepairCost, RepairCostError};
pub use solution::{Solution, SolveError, Termination};
pub use solver::{Workspace, solve, solve_with};
pub use warm_start::smooth_guess;
