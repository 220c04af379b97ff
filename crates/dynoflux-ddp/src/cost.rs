//! The cost description the solver is generic over.
//!
//! A problem on `K` steps has running costs `l_k(x_k, u_k)` at nodes
//! `k = 0..K` (node `k` at time `t_k = t0 + k * dt`) and a terminal cost
//! `l_K(x_K)` at `t_K`. The solver asks for values during the line search and
//! for values with Gauss-Newton derivatives at accepted iterates.
//!
//! Derivative conventions: gradients and Hessians are with respect to the
//! tangent coordinates of the state (for SO(2) components the angle itself)
//! and the control. Matrices are flat and row-major: `lxx[i * nx + j]`,
//! `luu[a * nu + b]`, and `lux[a * nx + j]` = d^2 l / (d u_a d x_j). The
//! solver zeroes every buffer before the call, so an implementation *adds*
//! its terms. Hessians should be positive semi-definite (Gauss-Newton: drop
//! the second derivatives of the residuals); the solver regularises `Q_uu`
//! but not the state Hessians.

/// Gauss-Newton derivatives of a running cost at one node (buffers zeroed by
/// the solver; see the module docs for the layout).
#[derive(Debug)]
pub struct RunningDerivatives<'a> {
    /// Gradient w.r.t. the state (`nx`).
    pub lx: &'a mut [f64],
    /// Gradient w.r.t. the control (`nu`).
    pub lu: &'a mut [f64],
    /// State Hessian (`nx * nx`, row-major).
    pub lxx: &'a mut [f64],
    /// Control Hessian (`nu * nu`, row-major).
    pub luu: &'a mut [f64],
    /// Mixed Hessian d^2 l / (du dx) (`nu * nx`, row-major: row = control).
    pub lux: &'a mut [f64],
}

/// Gauss-Newton derivatives of the terminal cost (buffers zeroed by the
/// solver).
#[derive(Debug)]
pub struct TerminalDerivatives<'a> {
    /// Gradient w.r.t. the state (`nx`).
    pub lx: &'a mut [f64],
    /// State Hessian (`nx * nx`, row-major).
    pub lxx: &'a mut [f64],
}

/// A cost over a fixed grid: running costs at nodes `0..K` and a terminal
/// cost at node `K`. `k` is the node index and `t` its absolute time [s]
/// (`t0 + k * dt`); time-dependent terms (moving obstacles) use `t`.
///
/// Values are dimensionless cost units; they must be finite for a usable
/// state (a non-finite value rejects a line-search trial, and a non-finite
/// warm start ends the solve as diverged).
pub trait Cost {
    /// Running cost value at node `k`, time `t` [s], state `x`, control `u`.
    fn running(&self, k: usize, t: f64, x: &[f64], u: &[f64]) -> f64;

    /// Running cost value and its Gauss-Newton derivatives (added into the
    /// zeroed buffers of `d`).
    fn running_derivatives(&self, k: usize, t: f64, x: &[f64], u: &[f64], d: &mut RunningDerivatives<'_>) -> f64;

    /// Terminal cost value at node `K`, time `t` [s], state `x`.
    fn terminal(&self, t: f64, x: &[f64]) -> f64;

    /// Terminal cost value and its Gauss-Newton derivatives.
    fn terminal_derivatives(&self, t: f64, x: &[f64], d: &mut TerminalDerivatives<'_>) -> f64;
}

impl<C: Cost + ?Sized> Cost for &C {
    fn running(&self, k: usize, t: f64, x: &[f64], u: &[f64]) -> f64 {
        (**self).running(k, t, x, u)
    }
    fn running_derivatives(&self, k: usize, t: f64, x: &[f64], u: &[f64], d: &mut RunningDerivatives<'_>) -> f64 {
        (**self).running_derivatives(k, t, x, u, d)
    }
    fn terminal(&self, t: f64, x: &[f64]) -> f64 {
        (**self).terminal(t, x)
    }
    fn terminal_derivatives(&self, t: f64, x: &[f64], d: &mut TerminalDerivatives<'_>) -> f64 {
        (**self).terminal_derivatives(t, x, d)
    }
}
