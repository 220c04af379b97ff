//! The feasibility-driven, box-constrained DDP (see the crate docs for the
//! algorithm).

// Index loops mirror the formulas (row i, column j, control a).
#![allow(clippy::needless_range_loop)]

use std::time::Instant;

use dynoflux_dynamics::Dynamics;
use nalgebra::DMatrix;

use crate::box_qp::{BoxQp, NotPositiveDefinite};
use crate::cost::{Cost, RunningDerivatives, TerminalDerivatives};
use crate::dense::{bilinear, dot, gemm, gemm_tn_add, gemv_add, gemv_t_add};
use crate::options::{DynamicsCurvature, SolverOptions};
use crate::solution::{Solution, SolveError, Termination};
use crate::warm_start::smooth_guess;

/// A model reduction this small (relative to the cost) is rounding noise: it
/// counts as no predicted decrease in the line search's acceptance test.
const ROUNDING_REDUCTION: f64 = 1e-12;

/// With [`DynamicsCurvature::FiniteDifference`], the backward pass uses the
/// curvature only if the previous line search accepted a step of at least
/// this; after a shorter step (the full-DDP model was not trusted, typically
/// because the curvature made `V_xx` strongly indefinite) one Gauss-Newton
/// pass follows.
const CURVATURE_TRUST_STEP: f64 = 0.5;

/// Runs `$body` with `$n`, `$m` bound to the state and control dimensions,
/// as literals for the shipped models' sizes (3 to 6 states, 2 controls) and
/// for their time-scaled versions in the free-time solve (one more state and
/// control each: 4, 5 or 7 states, 3 controls).
macro_rules! with_dims {
    ($nx:expr, $nu:expr, |$n:ident, $m:ident| $body:expr) => {
        match ($nx, $nu) {
            (4, 3) => {
                let ($n, $m) = (4usize, 3usize);
                $body
            }
            (5, 3) => {
                let ($n, $m) = (5usize, 3usize);
                $body
            }
            (7, 3) => {
                let ($n, $m) = (7usize, 3usize);
                $body
            }
            (3, 2) => {
                let ($n, $m) = (3usize, 2usize);
                $body
            }
            (4, 2) => {
                let ($n, $m) = (4usize, 2usize);
                $body
            }
            (5, 2) => {
                let ($n, $m) = (5usize, 2usize);
                $body
            }
            (6, 2) => {
                let ($n, $m) = (6usize, 2usize);
                $body
            }
            ($n, $m) => $body,
        }
    };
}

/// Solves the optimal control problem of `cost` on the grid given by the warm
/// start (`K = warm_controls.len() / nu` steps of the model's `dt`, node `k` at
/// time `t0 + k * dt` [s]) from the fixed start state `x0`.
///
/// `warm_states` is `(K + 1) * nx` flat and may have gaps (its first state is
/// replaced by `x0`); `warm_controls` is `K * nu` flat and is clamped into the
/// control box. Allocates a fresh [`Workspace`]; use [`solve_with`] to reuse
/// one across many solves.
///
/// ```
/// use dynoflux_ddp::{RepairCost, SolverOptions, Termination, solve};
/// use dynoflux_dynamics::{Dynamics, RobotKind};
/// let model = RobotKind::Unicycle1.model();
/// let goal = [0.5, 0.0, 0.0];
/// let cost = RepairCost::for_model(model.as_ref(), &goal, None, None).unwrap();
/// let k = 20;
/// let states = vec![0.0; (k + 1) * 3];
/// let controls = vec![0.0; k * 2];
/// let sol = solve(model.as_ref(), &cost, &[0.0; 3], 0.0, &states, &controls, &SolverOptions::repair()).unwrap();
/// assert_eq!(sol.status, Termination::Converged);
/// assert!((sol.states[k * 3] - 0.5).abs() < 0.02);
/// ```
pub fn solve<M: Dynamics + ?Sized, C: Cost + ?Sized>(
    model: &M,
    cost: &C,
    x0: &[f64],
    t0: f64,
    warm_states: &[f64],
    warm_controls: &[f64],
    options: &SolverOptions,
) -> Result<Solution, SolveError> {
    solve_with(&mut Workspace::default(), model, cost, x0, t0, warm_states, warm_controls, options)
}

/// [`solve`] with a caller-owned [`Workspace`]: after the first call with a
/// given `(nx, nu, K)` the solver allocates nothing but the returned
/// trajectory.
#[allow(clippy::too_many_arguments)]
pub fn solve_with<M: Dynamics + ?Sized, C: Cost + ?Sized>(
    workspace: &mut Workspace,
    model: &M,
    cost: &C,
    x0: &[f64],
    t0: f64,
    warm_states: &[f64],
    warm_controls: &[f64],
    options: &SolverOptions,
) -> Result<Solution, SolveError> {
    let start = Instant::now();
    let steps = validate(model, x0, t0, warm_states, warm_controls, options)?;
    workspace.resize(model.nx(), model.nu(), steps);
    let mut run = Run { model, cost, ws: workspace, options, t0, dt: model.dt() };
    let mut solution = run.solve(x0, warm_states, warm_controls);
    solution.solve_time = start.elapsed();
    Ok(solution)
}

/// Preallocated per-knot buffers of the solver (states, controls, gaps,
/// Jacobians, cost derivatives, value function, gains). Create one with
/// `Workspace::default()`; it resizes itself to each problem.
#[derive(Clone, Debug, Default)]
pub struct Workspace {
    nx: usize,
    nu: usize,
    steps: usize,
    xs: Vec<f64>,
    us: Vec<f64>,
    xnext: Vec<f64>,
    xs_try: Vec<f64>,
    us_try: Vec<f64>,
    xnext_try: Vec<f64>,
    gaps: Vec<f64>,
    fx: Vec<f64>,
    fu: Vec<f64>,
    lx: Vec<f64>,
    lu: Vec<f64>,
    lxx: Vec<f64>,
    luu: Vec<f64>,
    lux: Vec<f64>,
    vx: Vec<f64>,
    vxx: Vec<f64>,
    kff: Vec<f64>,
    kfb: Vec<f64>,
    /// Largest diagonal entry of the unregularised `Q_uu` in the last
    /// backward pass (the scale the regularisation is compared with).
    quu_scale: f64,
    /// Per-knot dynamics curvature of the last backward pass (`(nx + nu)^2`
    /// each), allocated on the first full-DDP solve; valid when
    /// `curvature_used`.
    hz: Vec<f64>,
    curvature_used: bool,
    scratch: Scratch,
}

/// Per-knot temporaries of the backward pass and the rollouts.
#[derive(Clone, Debug, Default)]
struct Scratch {
    jac_x: DMatrix<f64>,
    jac_u: DMatrix<f64>,
    vplus: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    qx: Vec<f64>,
    qu: Vec<f64>,
    qxx: Vec<f64>,
    quu: Vec<f64>,
    qux: Vec<f64>,
    h: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    w: Vec<f64>,
    c: Vec<f64>,
    rhs: Vec<f64>,
    dx: Vec<f64>,
    dx_next: Vec<f64>,
    du: Vec<f64>,
    z: Vec<f64>,
    qp: Option<BoxQp>,
    curv: Curvature,
}

/// Scratch of [`dynamics_curvature`].
#[derive(Clone, Debug, Default)]
struct Curvature {
    x: Vec<f64>,
    u: Vec<f64>,
    jx: DMatrix<f64>,
    ju: DMatrix<f64>,
    base: Vec<f64>,
    hz: Vec<f64>,
}

/// `hz = sum_i lambda_i * Hessian of step_i` w.r.t. `z = (x, u)`
/// (`(nx + nu)^2`, row-major), by forward differences of the analytic
/// Jacobians (`fx`, `fu`: the row-major Jacobians at `(x, u)`), symmetrised.
/// The step `h = sqrt(eps) (1 + |z_j|)` balances truncation and rounding
/// (relative error about 1e-8); the Hessian only shapes the step, never the
/// stationary point.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn dynamics_curvature<M: Dynamics + ?Sized>(
    model: &M,
    (nx, nu): (usize, usize),
    x: &[f64],
    u: &[f64],
    fx: &[f64],
    fu: &[f64],
    lambda: &[f64],
    c: &mut Curvature,
) {
    let nz = nx + nu;
    // lambda^T J at the base point, one entry per z component.
    for l in 0..nz {
        let mut s = 0.0;
        for i in 0..nx {
            s += lambda[i] * if l < nx { fx[i * nx + l] } else { fu[i * nu + l - nx] };
        }
        c.base[l] = s;
    }
    c.x.copy_from_slice(x);
    c.u.copy_from_slice(u);
    for j in 0..nz {
        let v = if j < nx { x[j] } else { u[j - nx] };
        let h = 1.5e-8 * (1.0 + v.abs());
        if j < nx {
            c.x[j] = v + h;
        } else {
            c.u[j - nx] = v + h;
        }
        model.step_jacobians(&c.x, &c.u, &mut c.jx, &mut c.ju);
        if j < nx {
            c.x[j] = v;
        } else {
            c.u[j - nx] = v;
        }
        // nalgebra is column-major.
        let (jx, ju) = (c.jx.as_slice(), c.ju.as_slice());
        for l in 0..nz {
            let col = if l < nx { &jx[l * nx..(l + 1) * nx] } else { &ju[(l - nx) * nx..(l - nx + 1) * nx] };
            let s: f64 = col.iter().zip(lambda).map(|(a, b)| a * b).sum();
            c.hz[j * nz + l] = (s - c.base[l]) / h;
        }
    }
    for i in 0..nz {
        for j in i + 1..nz {
            let s = 0.5 * (c.hz[i * nz + j] + c.hz[j * nz + i]);
            c.hz[i * nz + j] = s;
            c.hz[j * nz + i] = s;
        }
    }
}

impl Workspace {
    fn resize(&mut self, nx: usize, nu: usize, steps: usize) {
        if (self.nx, self.nu, self.steps) == (nx, nu, steps) && self.scratch.qp.is_some() {
            return;
        }
        let n = steps + 1;
        *self = Self {
            nx,
            nu,
            steps,
            xs: vec![0.0; n * nx],
            us: vec![0.0; steps * nu],
            xnext: vec![0.0; steps * nx],
            xs_try: vec![0.0; n * nx],
            us_try: vec![0.0; steps * nu],
            xnext_try: vec![0.0; steps * nx],
            gaps: vec![0.0; steps * nx],
            fx: vec![0.0; steps * nx * nx],
            fu: vec![0.0; steps * nx * nu],
            lx: vec![0.0; n * nx],
            lu: vec![0.0; steps * nu],
            lxx: vec![0.0; n * nx * nx],
            luu: vec![0.0; steps * nu * nu],
            lux: vec![0.0; steps * nu * nx],
            vx: vec![0.0; n * nx],
            vxx: vec![0.0; n * nx * nx],
            kff: vec![0.0; steps * nu],
            kfb: vec![0.0; steps * nu * nx],
            quu_scale: 0.0,
            hz: Vec::new(),
            curvature_used: false,
            scratch: Scratch {
                jac_x: DMatrix::zeros(nx, nx),
                jac_u: DMatrix::zeros(nx, nu),
                vplus: vec![0.0; nx],
                a: vec![0.0; nx * nx],
                b: vec![0.0; nx * nu],
                qx: vec![0.0; nx],
                qu: vec![0.0; nu],
                qxx: vec![0.0; nx * nx],
                quu: vec![0.0; nu * nu],
                qux: vec![0.0; nu * nx],
                h: vec![0.0; nu * nu],
                lo: vec![0.0; nu],
                hi: vec![0.0; nu],
                w: vec![0.0; nu],
                c: vec![0.0; nu * nx],
                rhs: vec![0.0; nu],
                dx: vec![0.0; nx],
                dx_next: vec![0.0; nx],
                du: vec![0.0; nu],
                z: vec![0.0; nx + nu],
                qp: Some(BoxQp::new(nu)),
                curv: Curvature {
                    x: vec![0.0; nx],
                    u: vec![0.0; nu],
                    jx: DMatrix::zeros(nx, nx),
                    ju: DMatrix::zeros(nx, nu),
                    base: vec![0.0; nx + nu],
                    hz: vec![0.0; (nx + nu) * (nx + nu)],
                },
            },
        };
    }
}

fn validate<M: Dynamics + ?Sized>(
    model: &M,
    x0: &[f64],
    t0: f64,
    warm_states: &[f64],
    warm_controls: &[f64],
    options: &SolverOptions,
) -> Result<usize, SolveError> {
    options.validate()?;
    let (nx, nu) = (model.nx(), model.nu());
    if x0.len() != nx {
        return Err(SolveError::InitialStateLength { expected: nx, got: x0.len() });
    }
    if nu == 0 || warm_controls.is_empty() || !warm_controls.len().is_multiple_of(nu) {
        return Err(SolveError::ControlLength { nu, got: warm_controls.len() });
    }
    let steps = warm_controls.len() / nu;
    if warm_states.len() != (steps + 1) * nx {
        return Err(SolveError::StateLength { expected: (steps + 1) * nx, got: warm_states.len(), steps });
    }
    let finite = |what: &'static str, v: &[f64]| match v.iter().position(|a| !a.is_finite()) {
        Some(index) => Err(SolveError::NonFinite { what, index }),
        None => Ok(()),
    };
    finite("x0", x0)?;
    finite("warm_states", warm_states)?;
    finite("warm_controls", warm_controls)?;
    finite("t0", &[t0])?;
    let dt = model.dt();
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(SolveError::TimeStep(dt));
    }
    let (lo, hi) = (model.control_lower(), model.control_upper());
    for index in 0..nu {
        let (lower, upper) = (lo[index], hi[index]);
        if lower.partial_cmp(&upper).is_none_or(|o| o.is_gt()) || lower == f64::INFINITY || upper == f64::NEG_INFINITY {
            return Err(SolveError::ControlBounds { index, lower, upper });
        }
    }
    Ok(steps)
}

/// One solve: the problem, the options and the workspace.
struct Run<'a, M: ?Sized, C: ?Sized> {
    model: &'a M,
    cost: &'a C,
    ws: &'a mut Workspace,
    options: &'a SolverOptions,
    t0: f64,
    dt: f64,
}

impl<M: Dynamics + ?Sized, C: Cost + ?Sized> Run<'_, M, C> {
    fn solve(&mut self, x0: &[f64], warm_states: &[f64], warm_controls: &[f64]) -> Solution {
        let (nx, nu, steps) = (self.ws.nx, self.ws.nu, self.ws.steps);
        let opt = self.options;
        self.ws.xs.copy_from_slice(warm_states);
        self.ws.xs[..nx].copy_from_slice(x0);
        self.ws.us.copy_from_slice(warm_controls);
        for k in 0..steps {
            self.model.clamp_control(&mut self.ws.us[k * nu..(k + 1) * nu]);
        }
        if opt.smoothing_passes > 0 {
            smooth_guess(self.model, &mut self.ws.xs, &mut self.ws.us, opt.smoothing_passes);
        }
        self.ws.kff.fill(0.0);
        for k in 0..steps {
            let (x, rest) = (&self.ws.xs[k * nx..(k + 1) * nx], &mut self.ws.xnext[k * nx..(k + 1) * nx]);
            self.model.step(x, &self.ws.us[k * nu..(k + 1) * nu], rest);
        }

        let (mut cost, mut max_gap) = self.evaluate();
        let initial_cost = cost;
        let mut reg = opt.reg_init.min(opt.reg_max);
        let mut counters = Counters::default();
        let mut last_alpha = 1.0f64;
        let status = if !cost.is_finite() {
            Termination::Diverged
        } else {
            loop {
                // Full DDP only while its model earns trust: after a step
                // shorter than 1/2 the next pass is Gauss-Newton. The backward
                // pass is repeated with more regularisation while Q_uu is not
                // positive definite.
                let mut curvature =
                    opt.dynamics_curvature == DynamicsCurvature::FiniteDifference && last_alpha >= CURVATURE_TRUST_STEP;
                let backward = loop {
                    counters.backward_passes += 1;
                    if self.backward(reg, curvature).is_ok() {
                        break Ok(());
                    }
                    if reg >= opt.reg_max {
                        if curvature {
                            // The curvature made Q_uu hopelessly indefinite:
                            // fall back on Gauss-Newton for this pass.
                            curvature = false;
                            reg = opt.reg_init.min(opt.reg_max);
                            continue;
                        }
                        break Err(Termination::Diverged);
                    }
                    reg = (reg * opt.reg_factor).max(opt.reg_min).min(opt.reg_max);
                };
                if let Err(status) = backward {
                    break status;
                }
                let (g, h) = self.model_terms();
                let feasible = max_gap <= opt.gap_tol;
                if feasible && (g + 0.5 * h).abs() < opt.th_stop {
                    // A tiny expected improvement means convergence only if the
                    // step is not just shrunk by a dominating regularisation.
                    break if reg <= self.ws.quu_scale {
                        Termination::Converged
                    } else {
                        Termination::LineSearchFailed
                    };
                }
                if counters.iterations == opt.max_iter {
                    break Termination::MaxIterations;
                }
                counters.iterations += 1;

                let mut accepted = None;
                let mut alpha = 1.0;
                while alpha >= opt.alpha_min {
                    counters.line_search_trials += 1;
                    let trial = self.forward(alpha, feasible);
                    if trial.is_finite() {
                        let predicted = -(alpha * g + 0.5 * alpha * alpha * h);
                        let actual = cost - trial;
                        let tol = ROUNDING_REDUCTION * (1.0 + cost.abs());
                        let ok = if predicted > tol {
                            actual >= opt.accept_ratio * predicted
                        } else if feasible {
                            // No decrease predicted (an indefinite model): only
                            // a true decrease is progress.
                            actual > 0.0
                        } else {
                            // Closing gaps may cost: allow a bounded increase.
                            actual >= opt.accept_ratio_increase * predicted.min(0.0) - tol
                        };
                        if ok {
                            accepted = Some((alpha, trial));
                            break;
                        }
                    }
                    alpha *= 0.5;
                }
                last_alpha = accepted.map_or(0.0, |(a, _)| a);
                match accepted {
                    Some((alpha, _)) => {
                        let ws = &mut *self.ws;
                        std::mem::swap(&mut ws.xs, &mut ws.xs_try);
                        std::mem::swap(&mut ws.us, &mut ws.us_try);
                        std::mem::swap(&mut ws.xnext, &mut ws.xnext_try);
                        (cost, max_gap) = self.evaluate();
                        if alpha > opt.step_reg_decrease {
                            reg = (reg / opt.reg_factor).max(opt.reg_min);
                        } else if alpha <= opt.step_reg_increase {
                            reg = (reg * opt.reg_factor).max(opt.reg_min).min(opt.reg_max);
                        }
                    }
                    None => {
                        if reg >= opt.reg_max {
                            break Termination::LineSearchFailed;
                        }
                        reg = (reg * opt.reg_factor).max(opt.reg_min).min(opt.reg_max);
                    }
                }
            }
        };
        Solution {
            status,
            iterations: counters.iterations,
            cost,
            initial_cost,
            max_gap,
            solve_time: Default::default(),
            line_search_trials: counters.line_search_trials,
            backward_passes: counters.backward_passes,
            regularization: reg,
            states: self.ws.xs.clone(),
            controls: self.ws.us.clone(),
        }
    }

    // Dispatchers: each arm inlines the `*_dims` body with constant
    // dimensions, so the small dense loops are unrolled for the shipped
    // models' sizes; other sizes run the same code with runtime dimensions.

    fn evaluate(&mut self) -> (f64, f64) {
        with_dims!(self.ws.nx, self.ws.nu, |nx, nu| self.evaluate_dims(nx, nu))
    }

    fn backward(&mut self, reg: f64, curvature: bool) -> Result<(), NotPositiveDefinite> {
        with_dims!(self.ws.nx, self.ws.nu, |nx, nu| self.backward_dims(nx, nu, reg, curvature))
    }

    fn model_terms(&mut self) -> (f64, f64) {
        with_dims!(self.ws.nx, self.ws.nu, |nx, nu| self.model_terms_dims(nx, nu))
    }

    fn forward(&mut self, alpha: f64, feasible: bool) -> f64 {
        with_dims!(self.ws.nx, self.ws.nu, |nx, nu| self.forward_dims(nx, nu, alpha, feasible))
    }

    /// Evaluates the cost with its derivatives, the Jacobians and the gaps at
    /// the current iterate (`xnext` must hold the steps of `xs`, `us`).
    /// Returns the cost and the largest gap; gaps at most `gap_tol` are set to
    /// zero (the trajectory counts as feasible).
    #[inline(always)]
    fn evaluate_dims(&mut self, nx: usize, nu: usize) -> (f64, f64) {
        let ws = &mut *self.ws;
        let steps = ws.steps;
        let mut total = 0.0;
        let mut max_gap = 0.0f64;
        for k in 0..steps {
            let t = self.t0 + k as f64 * self.dt;
            let x = &ws.xs[k * nx..(k + 1) * nx];
            let u = &ws.us[k * nu..(k + 1) * nu];
            let gap = &mut ws.gaps[k * nx..(k + 1) * nx];
            self.model.state_difference(&ws.xs[(k + 1) * nx..(k + 2) * nx], &ws.xnext[k * nx..(k + 1) * nx], gap);
            max_gap = gap.iter().fold(max_gap, |m, g| if g.is_nan() { f64::INFINITY } else { m.max(g.abs()) });

            let sc = &mut ws.scratch;
            self.model.step_jacobians(x, u, &mut sc.jac_x, &mut sc.jac_u);
            let fx = &mut ws.fx[k * nx * nx..(k + 1) * nx * nx];
            let fu = &mut ws.fu[k * nx * nu..(k + 1) * nx * nu];
            // nalgebra is column-major; our buffers are row-major.
            let (jx, ju) = (sc.jac_x.as_slice(), sc.jac_u.as_slice());
            for i in 0..nx {
                for j in 0..nx {
                    fx[i * nx + j] = jx[j * nx + i];
                }
                for j in 0..nu {
                    fu[i * nu + j] = ju[j * nx + i];
                }
            }

            let mut d = RunningDerivatives {
                lx: &mut ws.lx[k * nx..(k + 1) * nx],
                lu: &mut ws.lu[k * nu..(k + 1) * nu],
                lxx: &mut ws.lxx[k * nx * nx..(k + 1) * nx * nx],
                luu: &mut ws.luu[k * nu * nu..(k + 1) * nu * nu],
                lux: &mut ws.lux[k * nu * nx..(k + 1) * nu * nx],
            };
            d.lx.fill(0.0);
            d.lu.fill(0.0);
            d.lxx.fill(0.0);
            d.luu.fill(0.0);
            d.lux.fill(0.0);
            total += self.cost.running_derivatives(k, t, x, u, &mut d);
        }
        let t = self.t0 + steps as f64 * self.dt;
        let mut d = TerminalDerivatives {
            lx: &mut ws.lx[steps * nx..(steps + 1) * nx],
            lxx: &mut ws.lxx[steps * nx * nx..(steps + 1) * nx * nx],
        };
        d.lx.fill(0.0);
        d.lxx.fill(0.0);
        total += self.cost.terminal_derivatives(t, &ws.xs[steps * nx..(steps + 1) * nx], &mut d);
        if max_gap <= self.options.gap_tol {
            ws.gaps.fill(0.0);
        }
        (total, max_gap)
    }

    /// The Riccati-like backward sweep with gaps and the box QP per knot.
    #[inline(always)]
    fn backward_dims(&mut self, nx: usize, nu: usize, reg: f64, curvature: bool) -> Result<(), NotPositiveDefinite> {
        let ws = &mut *self.ws;
        let steps = ws.steps;
        let (n2, nm) = (nx * nx, nx * nu);
        ws.vx[steps * nx..].copy_from_slice(&ws.lx[steps * nx..]);
        ws.vxx[steps * n2..].copy_from_slice(&ws.lxx[steps * n2..]);
        let (u_lb, u_ub) = (self.model.control_lower(), self.model.control_upper());
        ws.curvature_used = curvature;
        if curvature && ws.hz.is_empty() {
            ws.hz = vec![0.0; steps * (nx + nu) * (nx + nu)];
        }
        let sc = &mut ws.scratch;
        let qp = sc.qp.as_mut().expect("workspace sized");
        let mut quu_scale = 0.0f64;
        for k in (0..steps).rev() {
            let (vx_now, vx_next) = ws.vx.split_at_mut((k + 1) * nx);
            let (vxx_now, vxx_next) = ws.vxx.split_at_mut((k + 1) * n2);
            let (vx1, vxx1) = (&vx_next[..nx], &vxx_next[..n2]);
            let fx = &ws.fx[k * n2..(k + 1) * n2];
            let fu = &ws.fu[k * nm..(k + 1) * nm];
            let gap = &ws.gaps[k * nx..(k + 1) * nx];

            // V'_x at the end of the gap: V_x + V_xx f.
            sc.vplus.copy_from_slice(vx1);
            gemv_add(vxx1, nx, nx, gap, &mut sc.vplus);
            gemm(vxx1, fx, nx, nx, nx, &mut sc.a);
            gemm(vxx1, fu, nx, nx, nu, &mut sc.b);
            sc.qx.copy_from_slice(&ws.lx[k * nx..(k + 1) * nx]);
            gemv_t_add(fx, nx, nx, &sc.vplus, &mut sc.qx);
            sc.qu.copy_from_slice(&ws.lu[k * nu..(k + 1) * nu]);
            gemv_t_add(fu, nx, nu, &sc.vplus, &mut sc.qu);
            sc.qxx.copy_from_slice(&ws.lxx[k * n2..(k + 1) * n2]);
            gemm_tn_add(fx, &sc.a, nx, nx, nx, &mut sc.qxx);
            sc.quu.copy_from_slice(&ws.luu[k * nu * nu..(k + 1) * nu * nu]);
            gemm_tn_add(fu, &sc.b, nx, nu, nu, &mut sc.quu);
            sc.qux.copy_from_slice(&ws.lux[k * nm..(k + 1) * nm]);
            gemm_tn_add(fu, &sc.a, nx, nu, nx, &mut sc.qux);
            if curvature {
                let x = &ws.xs[k * nx..(k + 1) * nx];
                let u = &ws.us[k * nu..(k + 1) * nu];
                dynamics_curvature(self.model, (nx, nu), x, u, fx, fu, &sc.vplus, &mut sc.curv);
                let nz = nx + nu;
                ws.hz[k * nz * nz..(k + 1) * nz * nz].copy_from_slice(&sc.curv.hz);
                for i in 0..nx {
                    for j in 0..nx {
                        sc.qxx[i * nx + j] += sc.curv.hz[i * nz + j];
                    }
                }
                for a in 0..nu {
                    for b in 0..nu {
                        sc.quu[a * nu + b] += sc.curv.hz[(nx + a) * nz + nx + b];
                    }
                    for j in 0..nx {
                        sc.qux[a * nx + j] += sc.curv.hz[(nx + a) * nz + j];
                    }
                }
            }

            // Feed-forward step: the box QP on the regularised Q_uu.
            sc.h.copy_from_slice(&sc.quu);
            for a in 0..nu {
                quu_scale = quu_scale.max(sc.quu[a * nu + a]);
                sc.h[a * nu + a] += reg;
            }
            let u = &ws.us[k * nu..(k + 1) * nu];
            for a in 0..nu {
                sc.lo[a] = u_lb[a] - u[a];
                sc.hi[a] = u_ub[a] - u[a];
            }
            let kff = &mut ws.kff[k * nu..(k + 1) * nu];
            if !kff.iter().all(|v| v.is_finite()) {
                kff.fill(0.0);
            }
            qp.solve_dims(nu, &sc.h, &sc.qu, &sc.lo, &sc.hi, kff)?;

            // Feedback on the free rows: K_F = -H_FF^{-1} Q_ux,F.
            let kfb = &mut ws.kfb[k * nm..(k + 1) * nm];
            kfb.fill(0.0);
            let free = qp.free_indices();
            let nf = free.len();
            for col in 0..nx {
                for (r, &a) in free.iter().enumerate() {
                    sc.rhs[r] = -sc.qux[a * nx + col];
                }
                qp.solve_free(&mut sc.rhs[..nf]);
                for (r, &a) in free.iter().enumerate() {
                    kfb[a * nx + col] = sc.rhs[r];
                }
            }

            // Value function of the policy on the quadratic model (the general
            // form, valid for clamped rows too):
            // V_x = Q_x + K^T (Q_u + Q_uu k) + Q_ux^T k,
            // V_xx = Q_xx + K^T Q_ux + Q_ux^T K + K^T Q_uu K.
            sc.w.copy_from_slice(&sc.qu);
            gemv_add(&sc.quu, nu, nu, kff, &mut sc.w);
            let vx = &mut vx_now[k * nx..];
            vx.copy_from_slice(&sc.qx);
            gemv_t_add(kfb, nu, nx, &sc.w, vx);
            gemv_t_add(&sc.qux, nu, nx, kff, vx);
            // c = Q_ux + Q_uu K; V_xx = Q_xx + K^T c + (K^T Q_ux)^T, symmetrised.
            sc.c.copy_from_slice(&sc.qux);
            for a in 0..nu {
                for b in 0..nu {
                    let q = sc.quu[a * nu + b];
                    if q != 0.0 {
                        for j in 0..nx {
                            sc.c[a * nx + j] += q * kfb[b * nx + j];
                        }
                    }
                }
            }
            let vxx = &mut vxx_now[k * n2..];
            vxx.copy_from_slice(&sc.qxx);
            gemm_tn_add(kfb, &sc.c, nu, nx, nx, vxx);
            for a in 0..nu {
                for i in 0..nx {
                    let kai = kfb[a * nx + i];
                    if kai != 0.0 {
                        for j in 0..nx {
                            vxx[j * nx + i] += sc.qux[a * nx + j] * kai;
                        }
                    }
                }
            }
            for i in 0..nx {
                for j in i + 1..nx {
                    let s = 0.5 * (vxx[i * nx + j] + vxx[j * nx + i]);
                    vxx[i * nx + j] = s;
                    vxx[j * nx + i] = s;
                }
            }
        }
        ws.quu_scale = quu_scale;
        Ok(())
    }

    /// The quadratic model of the cost change along the step direction:
    /// `Delta J(alpha) = alpha g + 0.5 alpha^2 h`, from a rollout of the
    /// linearised dynamics with the gains (the deviations are linear in
    /// `alpha` because the gaps enter scaled by `alpha`).
    #[inline(always)]
    fn model_terms_dims(&mut self, nx: usize, nu: usize) -> (f64, f64) {
        let ws = &mut *self.ws;
        let steps = ws.steps;
        let (n2, nm) = (nx * nx, nx * nu);
        let sc = &mut ws.scratch;
        sc.dx.fill(0.0);
        let (mut g, mut h) = (0.0, 0.0);
        for k in 0..steps {
            sc.du.copy_from_slice(&ws.kff[k * nu..(k + 1) * nu]);
            gemv_add(&ws.kfb[k * nm..(k + 1) * nm], nu, nx, &sc.dx, &mut sc.du);
            g += dot(&ws.lx[k * nx..(k + 1) * nx], &sc.dx) + dot(&ws.lu[k * nu..(k + 1) * nu], &sc.du);
            h += bilinear(&sc.dx, &ws.lxx[k * n2..(k + 1) * n2], nx, nx, &sc.dx)
                + 2.0 * bilinear(&sc.du, &ws.lux[k * nm..(k + 1) * nm], nu, nx, &sc.dx)
                + bilinear(&sc.du, &ws.luu[k * nu * nu..(k + 1) * nu * nu], nu, nu, &sc.du);
            if ws.curvature_used {
                // The dynamics' curvature term of the full-DDP model.
                let nz = nx + nu;
                sc.z[..nx].copy_from_slice(&sc.dx);
                sc.z[nx..].copy_from_slice(&sc.du);
                h += bilinear(&sc.z, &ws.hz[k * nz * nz..(k + 1) * nz * nz], nz, nz, &sc.z);
            }
            sc.dx_next.copy_from_slice(&ws.gaps[k * nx..(k + 1) * nx]);
            gemv_add(&ws.fx[k * n2..(k + 1) * n2], nx, nx, &sc.dx, &mut sc.dx_next);
            gemv_add(&ws.fu[k * nm..(k + 1) * nm], nx, nu, &sc.du, &mut sc.dx_next);
            std::mem::swap(&mut sc.dx, &mut sc.dx_next);
        }
        g += dot(&ws.lx[steps * nx..], &sc.dx);
        h += bilinear(&sc.dx, &ws.lxx[steps * n2..], nx, nx, &sc.dx);
        (g, h)
    }

    /// The nonlinear forward pass with step `alpha` into the `*_try` buffers:
    /// controls `clamp(u + alpha k + K dx)`, states rolled out with the gaps
    /// scaled by `1 - alpha` (exact rollout when feasible). Returns the cost
    /// (infinite as soon as it is not finite).
    #[inline(always)]
    fn forward_dims(&mut self, nx: usize, nu: usize, alpha: f64, feasible: bool) -> f64 {
        let ws = &mut *self.ws;
        let steps = ws.steps;
        let nm = nx * nu;
        let sc = &mut ws.scratch;
        ws.xs_try[..nx].copy_from_slice(&ws.xs[..nx]);
        let mut total = 0.0;
        for k in 0..steps {
            let t = self.t0 + k as f64 * self.dt;
            let (done, rest) = ws.xs_try.split_at_mut((k + 1) * nx);
            let x_try = &done[k * nx..];
            self.model.state_difference(&ws.xs[k * nx..(k + 1) * nx], x_try, &mut sc.dx);
            let u_try = &mut ws.us_try[k * nu..(k + 1) * nu];
            for a in 0..nu {
                u_try[a] = ws.us[k * nu + a] + alpha * ws.kff[k * nu + a];
            }
            gemv_add(&ws.kfb[k * nm..(k + 1) * nm], nu, nx, &sc.dx, u_try);
            self.model.clamp_control(u_try);
            let xnext = &mut ws.xnext_try[k * nx..(k + 1) * nx];
            self.model.step(x_try, u_try, xnext);
            total += self.cost.running(k, t, x_try, u_try);
            if !total.is_finite() {
                return f64::INFINITY;
            }
            let x_next = &mut rest[..nx];
            if feasible || alpha == 1.0 {
                x_next.copy_from_slice(xnext);
            } else {
                for (d, g) in sc.dx_next.iter_mut().zip(&ws.gaps[k * nx..(k + 1) * nx]) {
                    *d = (alpha - 1.0) * g;
                }
                self.model.integrate(xnext, &sc.dx_next, x_next);
            }
        }
        let t = self.t0 + steps as f64 * self.dt;
        total += self.cost.terminal(t, &ws.xs_try[steps * nx..]);
        if total.is_finite() { total } else { f64::INFINITY }
    }
}

#[derive(Clone, Copy, Debug, Default)]
struct Counters {
    iterations: usize,
    line_search_trials: usize,
    backward_passes: usize,
}

#[cfg(test)]
mod tests {
    use dynoflux_dynamics::RobotKind;

    use super::*;

    #[test]
    fn finite_difference_curvature_matches_the_unicycle_hessian() {
        let model = RobotKind::Unicycle1.model();
        let (x, u, lambda) = ([0.3, -0.2, 0.7], [0.4, -0.1], [2.0, -3.0, 0.5]);
        let mut c = Curvature {
            x: vec![0.0; 3],
            u: vec![0.0; 2],
            jx: DMatrix::zeros(3, 3),
            ju: DMatrix::zeros(3, 2),
            base: vec![0.0; 5],
            hz: vec![0.0; 25],
        };
        let (mut jx, mut ju) = (DMatrix::zeros(3, 3), DMatrix::zeros(3, 2));
        model.step_jacobians(&x, &u, &mut jx, &mut ju);
        let fx: Vec<f64> = (0..9).map(|r| jx[(r / 3, r % 3)]).collect();
        let fu: Vec<f64> = (0..6).map(|r| ju[(r / 2, r % 2)]).collect();
        dynamics_curvature(model.as_ref(), (3, 2), &x, &u, &fx, &fu, &lambda, &mut c);
        // step_0 = x + dt v cos(theta), step_1 = y + dt v sin(theta); z = (x, y, theta, v, omega).
        let (s, co, dt) = (x[2].sin(), x[2].cos(), 0.1);
        let mut expected = [0.0; 25];
        expected[2 * 5 + 2] = lambda[0] * (-dt * u[0] * co) + lambda[1] * (-dt * u[0] * s);
        expected[2 * 5 + 3] = lambda[0] * (-dt * s) + lambda[1] * (dt * co);
        expected[3 * 5 + 2] = expected[2 * 5 + 3];
        for (i, (a, b)) in c.hz.iter().zip(&expected).enumerate() {
            assert!((a - b).abs() < 1e-6, "entry {i}: {a} vs {b}");
        }
    }
}
