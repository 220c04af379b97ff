//! Solver parameters, with Crocoddyl's defaults where it has one.

use crate::solution::SolveError;

/// Parameters of [`solve`](crate::solve). `Default` is Crocoddyl's FDDP,
/// tuned for exactness (Gauss-Newton, `th_stop = 1e-9`, regularisation from
/// `1e-9`); [`SolverOptions::repair`] is the planners' setting (Dynoplan's
/// `th_stop = 1e-2`, full DDP).
#[derive(Clone, Debug, PartialEq)]
pub struct SolverOptions {
    /// Maximum number of iterations (backward pass + line search) (50).
    pub max_iter: usize,
    /// Stopping threshold on the expected cost reduction of a full step,
    /// checked only when the trajectory is feasible (1e-9).
    pub th_stop: f64,
    /// A trajectory is feasible when every gap is at most this (infinity norm
    /// of the tangent difference, state units) (1e-9).
    pub gap_tol: f64,
    /// Initial Levenberg-Marquardt regularisation added to the diagonal of
    /// `Q_uu` (1e-9).
    pub reg_init: f64,
    /// Lower limit of the regularisation (1e-9).
    pub reg_min: f64,
    /// Upper limit; reaching it ends the solve (1e9).
    pub reg_max: f64,
    /// Factor by which the regularisation grows or shrinks (10).
    pub reg_factor: f64,
    /// The regularisation shrinks after a step longer than this (0.5).
    pub step_reg_decrease: f64,
    /// The regularisation grows after a step of at most this, or a failed
    /// line search (0.01).
    pub step_reg_increase: f64,
    /// Smallest line-search step; steps are 1, 1/2, 1/4, ... down to it (1e-3:
    /// ten trials).
    pub alpha_min: f64,
    /// A step with a predicted decrease is accepted when the actual decrease
    /// is at least this fraction of it (0.1).
    pub accept_ratio: f64,
    /// A step whose model predicts an increase (gap closing can cost) is
    /// accepted when the actual increase is at most this multiple of the
    /// predicted one (2).
    pub accept_ratio_increase: f64,
    /// Passes of the warm-start smoother applied before solving (0 = off);
    /// see [`smooth_guess`](crate::smooth_guess).
    pub smoothing_passes: usize,
    /// Whether the backward pass uses the dynamics' second derivatives
    /// (`GaussNewton`: no, as Crocoddyl's FDDP).
    pub dynamics_curvature: DynamicsCurvature,
}

/// How the backward pass treats the second derivatives of `step`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum DynamicsCurvature {
    /// Ignore them (iLQR / Gauss-Newton, as Crocoddyl's FDDP): `Q` is built
    /// from the Jacobians only, so with convex costs `Q_uu` is positive
    /// definite and little regularisation is needed.
    #[default]
    GaussNewton,
    /// Full DDP: add `sum_i V'_x,i * Hessian(step_i)` to `Q_xx`, `Q_uu`,
    /// `Q_ux`, computed by forward differences of the analytic Jacobians
    /// (`nx + nu` extra Jacobian evaluations per knot and iteration).
    /// `Q_uu` can then be indefinite, which the regularisation handles; after
    /// a line search that needed a step shorter than 1/2 the next backward
    /// pass is Gauss-Newton (the curvature returns after a longer step).
    /// A backward pass that stays indefinite up to `reg_max` is run again
    /// with Gauss-Newton from `reg_init` rather than ending the solve (long
    /// planar-rotor guesses, thousands of steps, need this).
    /// Much faster where the optimum exploits the nonholonomic curvature
    /// (collision detours, parking-like manoeuvres under tight control
    /// limits).
    FiniteDifference,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            max_iter: 50,
            th_stop: 1e-9,
            gap_tol: 1e-9,
            reg_init: 1e-9,
            reg_min: 1e-9,
            reg_max: 1e9,
            reg_factor: 10.0,
            step_reg_decrease: 0.5,
            step_reg_increase: 0.01,
            alpha_min: 1e-3,
            accept_ratio: 0.1,
            accept_ratio_increase: 2.0,
            smoothing_passes: 0,
            dynamics_curvature: DynamicsCurvature::GaussNewton,
        }
    }
}

impl SolverOptions {
    /// The setting for repairing discontinuity-bounded paths: Dynoplan's
    /// `th_stop = 1e-2` and 50 iterations, with the dynamics' curvature
    /// ([`DynamicsCurvature::FiniteDifference`]), everything else as
    /// `Default`. On the benchmark's repair problems (unicycle1, K = 150, 15
    /// discs, six seeds) full DDP needs 5 to 9 iterations where Gauss-Newton
    /// needs 17 to 50 (9 to 23 from Dynoplan's initial regularisation 100),
    /// and is two to five times faster overall.
    pub fn repair() -> Self {
        Self { th_stop: 1e-2, dynamics_curvature: DynamicsCurvature::FiniteDifference, ..Self::default() }
    }

    /// Checks the ranges of every field.
    pub fn validate(&self) -> Result<(), SolveError> {
        let bad = |name: &'static str, value: f64| Err(SolveError::InvalidOption { name, value });
        let positive = [
            ("th_stop", self.th_stop),
            ("gap_tol", self.gap_tol),
            ("reg_min", self.reg_min),
            ("reg_max", self.reg_max),
            ("alpha_min", self.alpha_min),
            ("accept_ratio_increase", self.accept_ratio_increase),
        ];
        for (name, value) in positive {
            if !(value > 0.0 && value.is_finite()) {
                return bad(name, value);
            }
        }
        if !(self.reg_init >= 0.0 && self.reg_init.is_finite()) {
            return bad("reg_init", self.reg_init);
        }
        if !(self.reg_factor > 1.0 && self.reg_factor.is_finite()) {
            return bad("reg_factor", self.reg_factor);
        }
        if self.reg_min > self.reg_max {
            return bad("reg_min", self.reg_min);
        }
        if self.alpha_min > 1.0 {
            return bad("alpha_min", self.alpha_min);
        }
        if !(self.accept_ratio >= 0.0 && self.accept_ratio < 1.0) {
            return bad("accept_ratio", self.accept_ratio);
        }
        for (name, value) in
            [("step_reg_decrease", self.step_reg_decrease), ("step_reg_increase", self.step_reg_increase)]
        {
            if !(0.0..=1.0).contains(&value) {
                return bad(name, value);
            }
        }
        Ok(())
    }
}
