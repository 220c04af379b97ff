//! The box-constrained QP of the backward pass, by projected Newton.
//!
//! Minimises `0.5 x^T H x + g^T x` subject to `lo <= x <= hi` (the control
//! step of one knot; `H` is the regularised `Q_uu`, `g` is `Q_u`). The method
//! is the projected Newton iteration of Tassa, Mansard and Todorov (ICRA 2014,
//! "Control-limited differential dynamic programming"), written from the
//! paper:
//!
//! 1. Clamp the start point into the box.
//! 2. Mark a component *clamped* when it sits on a bound and the gradient
//!    pushes it outwards; the others are *free*.
//! 3. Take the Newton step on the free components with the clamped ones held
//!    fixed (Cholesky of `H_FF`), project it onto the box and backtrack
//!    (Armijo) until the objective decreases enough.
//! 4. Stop when the free gradient vanishes, when a full unprojected Newton
//!    step left the clamped set unchanged (the exact minimiser of that face),
//!    or when no step decreases the objective.
//!
//! On exit the factor of `H_FF` matches the final clamped set, so the caller
//! can form the feedback gain of the free rows (`K_F = -H_FF^{-1} Q_ux,F`;
//! clamped rows get zero feedback).

// Index loops mirror the formulas (row i, column j, control a).
#![allow(clippy::needless_range_loop)]

use crate::dense::{cholesky, cholesky_solve};

/// `H` (restricted to the free set) is not positive definite.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct NotPositiveDefinite;

/// Iteration limits of the projected Newton method.
const MAX_ITER: usize = 100;
/// Smallest backtracking step before giving up on progress.
const MIN_STEP: f64 = 1e-20;
/// Armijo fraction of the predicted decrease that a step must achieve.
const ARMIJO: f64 = 0.1;
/// Backtracking factor.
const BACKTRACK: f64 = 0.5;

/// Scratch space of the box QP for `m` variables, reused across knots.
#[derive(Clone, Debug)]
pub(crate) struct BoxQp {
    m: usize,
    grad: Vec<f64>,
    dir: Vec<f64>,
    trial: Vec<f64>,
    free: Vec<bool>,
    free_idx: Vec<usize>,
    nf: usize,
    factor: Vec<f64>,
    rhs: Vec<f64>,
}

impl BoxQp {
    /// Scratch for `m` variables.
    pub(crate) fn new(m: usize) -> Self {
        Self {
            m,
            grad: vec![0.0; m],
            dir: vec![0.0; m],
            trial: vec![0.0; m],
            free: vec![false; m],
            free_idx: Vec::with_capacity(m),
            nf: 0,
            factor: vec![0.0; m * m],
            rhs: vec![0.0; m],
        }
    }

    /// Solves the QP (see the module docs) from the start point in `x`,
    /// leaving the solution in `x`. `h` is `m x m` row-major and symmetric.
    /// Returns the number of Newton iterations.
    #[cfg(test)]
    pub(crate) fn solve(
        &mut self,
        h: &[f64],
        g: &[f64],
        lo: &[f64],
        hi: &[f64],
        x: &mut [f64],
    ) -> Result<usize, NotPositiveDefinite> {
        self.solve_dims(self.m, h, g, lo, hi, x)
    }

    /// [`BoxQp::solve`] with the dimension passed in (`m == self.m`), so that
    /// a caller with a literal size gets unrolled loops.
    #[inline(always)]
    pub(crate) fn solve_dims(
        &mut self,
        m: usize,
        h: &[f64],
        g: &[f64],
        lo: &[f64],
        hi: &[f64],
        x: &mut [f64],
    ) -> Result<usize, NotPositiveDefinite> {
        debug_assert_eq!(m, self.m);
        for i in 0..m {
            x[i] = x[i].clamp(lo[i], hi[i]);
        }
        let mut factored = false;
        let mut full_newton = false;
        for iter in 0..=MAX_ITER {
            // Gradient and clamped set at x.
            for i in 0..m {
                let row = &h[i * m..(i + 1) * m];
                self.grad[i] = g[i] + row.iter().zip(x.iter()).map(|(a, b)| a * b).sum::<f64>();
            }
            let mut changed = !factored;
            for i in 0..m {
                let clamped = (x[i] <= lo[i] && self.grad[i] > 0.0) || (x[i] >= hi[i] && self.grad[i] < 0.0);
                if self.free[i] == clamped {
                    changed = true;
                }
                self.free[i] = !clamped;
            }
            if changed {
                self.factor_free(h)?;
                factored = true;
            }
            if self.nf == 0 {
                return Ok(iter);
            }
            let g_free = self.free_idx.iter().map(|&i| self.grad[i].abs()).fold(0.0, f64::max);
            if g_free == 0.0 || (full_newton && !changed) || iter == MAX_ITER {
                return Ok(iter);
            }
            // Newton direction on the free set.
            for (r, &i) in self.free_idx.iter().enumerate() {
                self.rhs[r] = -self.grad[i];
            }
            cholesky_solve(&self.factor, self.nf, &mut self.rhs[..self.nf]);
            self.dir.fill(0.0);
            let mut slope = 0.0;
            for (r, &i) in self.free_idx.iter().enumerate() {
                self.dir[i] = self.rhs[r];
                slope += self.grad[i] * self.rhs[r];
            }
            if slope >= 0.0 {
                // Rounding only: the direction cannot decrease the objective.
                return Ok(iter);
            }
            // A full Newton step that stays in the box is the exact minimiser
            // on this face: it always passes the Armijo test.
            let mut projected = false;
            for i in 0..m {
                let v = x[i] + self.dir[i];
                projected |= v < lo[i] || v > hi[i];
                self.trial[i] = v;
            }
            if !projected {
                x.copy_from_slice(&self.trial);
                full_newton = true;
                if self.nf == m {
                    // Nothing was clamped: the unconstrained minimiser is
                    // inside the box, and the factor is already of all of H.
                    return Ok(iter + 1);
                }
                continue;
            }
            let f0 = objective(h, g, x, m);
            let mut step = 1.0;
            loop {
                let mut projected = false;
                for i in 0..m {
                    let v = x[i] + step * self.dir[i];
                    let c = v.clamp(lo[i], hi[i]);
                    projected |= c != v;
                    self.trial[i] = c;
                }
                let f = objective(h, g, &self.trial, m);
                if f - f0 <= ARMIJO * step * slope {
                    full_newton = step == 1.0 && !projected;
                    x.copy_from_slice(&self.trial);
                    break;
                }
                step *= BACKTRACK;
                if step < MIN_STEP {
                    return Ok(iter);
                }
            }
        }
        Ok(MAX_ITER)
    }

    /// Indices of the free variables at the solution, increasing.
    pub(crate) fn free_indices(&self) -> &[usize] {
        &self.free_idx
    }

    /// Overwrites `rhs` (one entry per free variable) with `H_FF^{-1} rhs`.
    pub(crate) fn solve_free(&self, rhs: &mut [f64]) {
        cholesky_solve(&self.factor, self.nf, rhs);
    }

    fn factor_free(&mut self, h: &[f64]) -> Result<(), NotPositiveDefinite> {
        let m = self.m;
        self.free_idx.clear();
        self.free_idx.extend((0..m).filter(|&i| self.free[i]));
        let nf = self.free_idx.len();
        self.nf = nf;
        for (r, &i) in self.free_idx.iter().enumerate() {
            for (c, &j) in self.free_idx.iter().enumerate() {
                self.factor[r * nf + c] = h[i * m + j];
            }
        }
        if cholesky(&mut self.factor[..nf * nf], nf) { Ok(()) } else { Err(NotPositiveDefinite) }
    }
}

#[inline(always)]
fn objective(h: &[f64], g: &[f64], x: &[f64], m: usize) -> f64 {
    let mut f = 0.0;
    for i in 0..m {
        let row = &h[i * m..(i + 1) * m];
        let hx: f64 = row.iter().zip(x).map(|(a, b)| a * b).sum();
        f += x[i] * (0.5 * hx + g[i]);
    }
    f
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    /// KKT conditions of the box QP at `x`: inside the box, and the gradient
    /// is zero on interior components, non-negative on lower-active ones and
    /// non-positive on upper-active ones.
    fn kkt_residual(h: &[f64], g: &[f64], lo: &[f64], hi: &[f64], x: &[f64]) -> f64 {
        let m = g.len();
        let mut worst = 0.0f64;
        for i in 0..m {
            assert!(x[i] >= lo[i] && x[i] <= hi[i], "x[{i}] = {} outside [{}, {}]", x[i], lo[i], hi[i]);
            let gi = g[i] + (0..m).map(|j| h[i * m + j] * x[j]).sum::<f64>();
            let r = if x[i] <= lo[i] {
                (-gi).max(0.0)
            } else if x[i] >= hi[i] {
                gi.max(0.0)
            } else {
                gi.abs()
            };
            worst = worst.max(r);
        }
        worst
    }

    #[test]
    fn unbounded_problem_is_one_newton_step() {
        let h = [2.0, 0.5, 0.5, 1.0];
        let g = [1.0, -1.0];
        let inf = f64::INFINITY;
        let mut qp = BoxQp::new(2);
        let mut x = [0.0; 2];
        let iters = qp.solve(&h, &g, &[-inf, -inf], &[inf, inf], &mut x).unwrap();
        // Solution of H x = -g = [-1, 1] (det H = 1.75): x = [-1.5, 2.5] / 1.75.
        assert!((x[0] + 1.5 / 1.75).abs() < 1e-14 && (x[1] - 2.5 / 1.75).abs() < 1e-14, "{x:?}");
        assert_eq!(iters, 1);
        assert_eq!(qp.free_indices(), &[0, 1]);
    }

    #[test]
    fn active_bound_is_clamped_and_other_component_reoptimised() {
        // Unconstrained optimum x = (2, 0); with x0 <= 1 the optimum moves along
        // the coupling: minimise over x1 with x0 = 1: x1 = -(g1 + h10 * 1) / h11.
        let h = [1.0, 0.3, 0.3, 1.0];
        let g = [-2.0 + 0.0, -0.6];
        let (lo, hi) = ([-1.0, -5.0], [1.0, 5.0]);
        let mut qp = BoxQp::new(2);
        let mut x = [0.0; 2];
        qp.solve(&h, &g, &lo, &hi, &mut x).unwrap();
        assert_eq!(x[0], 1.0);
        assert!((x[1] - (0.6 - 0.3)).abs() < 1e-14, "{x:?}");
        assert_eq!(qp.free_indices(), &[1]);
        assert!(kkt_residual(&h, &g, &lo, &hi, &x) < 1e-14);
    }

    #[test]
    fn indefinite_free_block_is_reported() {
        let h = [1.0, 2.0, 2.0, 1.0];
        let inf = f64::INFINITY;
        let mut x = [0.0; 2];
        assert_eq!(BoxQp::new(2).solve(&h, &[1.0, 1.0], &[-inf; 2], &[inf; 2], &mut x), Err(NotPositiveDefinite));
    }

    proptest! {
        /// Random SPD problems with random boxes: the result satisfies KKT and
        /// is no worse than any of a grid of feasible points.
        #[test]
        fn random_problems_satisfy_kkt(
            a in prop::collection::vec(-2.0f64..2.0, 9),
            g in prop::collection::vec(-5.0f64..5.0, 3),
            lo in prop::collection::vec(-2.0f64..0.0, 3),
            width in prop::collection::vec(0.0f64..3.0, 3),
            start in prop::collection::vec(-3.0f64..3.0, 3),
        ) {
            // H = A A^T + 0.1 I.
            let mut h = [0.0; 9];
            for i in 0..3 {
                for j in 0..3 {
                    h[i * 3 + j] = (0..3).map(|p| a[i * 3 + p] * a[j * 3 + p]).sum::<f64>()
                        + if i == j { 0.1 } else { 0.0 };
                }
            }
            let hi: Vec<f64> = lo.iter().zip(&width).map(|(l, w)| l + w).collect();
            let mut x = start.clone();
            let mut qp = BoxQp::new(3);
            qp.solve(&h, &g, &lo, &hi, &mut x).unwrap();
            let scale = 1.0 + g.iter().map(|v| v.abs()).fold(0.0, f64::max);
            prop_assert!(kkt_residual(&h, &g, &lo, &hi, &x) < 1e-9 * scale);
            let fx = objective(&h, &g, &x, 3);
            for s in 0..125 {
                let y: Vec<f64> = (0..3).map(|i| {
                    let q = [s % 5, (s / 5) % 5, s / 25][i] as f64 / 4.0;
                    lo[i] + q * (hi[i] - lo[i])
                }).collect();
                prop_assert!(fx <= objective(&h, &g, &y, 3) + 1e-12);
            }
        }
    }
}
