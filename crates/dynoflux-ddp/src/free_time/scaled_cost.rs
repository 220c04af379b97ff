//! The free-time objective on the time-scaled model's state `(x, tau)` and
//! control `(u, s)` (see `scaled_model`).
//!
//! Running cost at node `k`: `w_T s_k dt` (the step's duration [s] times the
//! duration weight) plus the [`RepairCost`]'s control regularisation at `u_k`
//! and its state terms (collision, bounds, hitch) at `x_k` and the node's
//! own clock time `tau_k`. Terminal cost: the repair cost's goal and state
//! terms at `(x_K, tau_K)`. The collision term depends on `tau` through the
//! field: its Gauss-Newton derivatives use the gradient `(grad_x sd, d sd/dt)`
//! (`DistanceField::distance_rate`).

// Index loops mirror the formulas (row i, column j, control a).
#![allow(clippy::needless_range_loop)]

use crate::cost::{Cost, RunningDerivatives, TerminalDerivatives};
use crate::repair_cost::{MAX_STATE, RepairCost, TimeDerivatives};

/// Largest control dimension of the wrapped model (the control Hessian's
/// scratch lives on the stack).
const MAX_CONTROL: usize = 8;

/// The free-time cost over a [`RepairCost`] (see the module docs).
pub(crate) struct FreeTimeCost<'c, 'a> {
    base: &'c RepairCost<'a>,
    nx: usize,
    nu: usize,
    /// `w_T dt`: the cost of one step at scale 1.
    step_weight: f64,
}

impl<'c, 'a> FreeTimeCost<'c, 'a> {
    /// The cost for a model of `nx` states and `nu <= MAX_CONTROL` controls
    /// with time step `dt` [s] and duration weight `duration_weight` [1/s].
    pub(crate) fn new(base: &'c RepairCost<'a>, nx: usize, nu: usize, dt: f64, duration_weight: f64) -> Self {
        debug_assert!(nx <= MAX_STATE && nu <= MAX_CONTROL);
        Self { base, nx, nu, step_weight: duration_weight * dt }
    }

    /// The largest control dimension supported.
    pub(crate) const MAX_CONTROL: usize = MAX_CONTROL;

    /// State terms at `(x, tau)` with their derivatives written into the
    /// augmented `(nx + 1)`-sized gradient and Hessian.
    fn timed_state_terms(&self, xa: &[f64], lx: &mut [f64], lxx: &mut [f64]) -> f64 {
        let (nx, na) = (self.nx, self.nx + 1);
        let (x, tau) = (&xa[..nx], xa[nx]);
        let mut hess = [0.0; MAX_STATE * MAX_STATE];
        let mut td = TimeDerivatives::default();
        let value = self.base.state_terms(tau, x, Some((&mut lx[..nx], &mut hess[..nx * nx])), Some(&mut td));
        for i in 0..nx {
            for j in 0..nx {
                lxx[i * na + j] += hess[i * nx + j];
            }
            lxx[i * na + nx] += td.lxt[i];
            lxx[nx * na + i] += td.lxt[i];
        }
        lx[nx] += td.lt;
        lxx[nx * na + nx] += td.ltt;
        value
    }
}

impl Cost for FreeTimeCost<'_, '_> {
    fn running(&self, _k: usize, _t: f64, x: &[f64], u: &[f64]) -> f64 {
        let (nx, nu) = (self.nx, self.nu);
        self.step_weight * u[nu]
            + self.base.control_term(&u[..nu], None)
            + self.base.state_terms(x[nx], &x[..nx], None, None)
    }

    fn running_derivatives(&self, _k: usize, _t: f64, x: &[f64], u: &[f64], d: &mut RunningDerivatives<'_>) -> f64 {
        let (nu, ma) = (self.nu, self.nu + 1);
        let mut hess = [0.0; MAX_CONTROL * MAX_CONTROL];
        let control = self.base.control_term(&u[..nu], Some((&mut d.lu[..nu], &mut hess[..nu * nu])));
        for a in 0..nu {
            for b in 0..nu {
                d.luu[a * ma + b] += hess[a * nu + b];
            }
        }
        d.lu[nu] += self.step_weight;
        self.step_weight * u[nu] + control + self.timed_state_terms(x, d.lx, d.lxx)
    }

    fn terminal(&self, _t: f64, x: &[f64]) -> f64 {
        let nx = self.nx;
        self.base.goal_term(&x[..nx], None) + self.base.state_terms(x[nx], &x[..nx], None, None)
    }

    fn terminal_derivatives(&self, _t: f64, x: &[f64], d: &mut TerminalDerivatives<'_>) -> f64 {
        let (nx, na) = (self.nx, self.nx + 1);
        let mut hess = [0.0; MAX_STATE * MAX_STATE];
        let goal = self.base.goal_term(&x[..nx], Some((&mut d.lx[..nx], &mut hess[..nx * nx])));
        for i in 0..nx {
            for j in 0..nx {
                d.lxx[i * na + j] += hess[i * nx + j];
            }
        }
        goal + self.timed_state_terms(x, d.lx, d.lxx)
    }
}

#[cfg(test)]
mod tests {
    use dynoflux_dynamics::RobotKind;
    use dynoflux_dynamics::random::uniform;
    use rand_chacha::ChaCha8Rng;
    use rand_chacha::rand_core::SeedableRng;

    use super::*;
    use crate::field::DistanceField;

    /// A disc robot of radius 0.1 m at the state's (x, y) against a disc of
    /// radius 0.3 m whose centre moves as `(0.4 t, 0.2 sin t)`; the rate is
    /// in closed form.
    struct Swinging;

    impl Swinging {
        fn centre(t: f64) -> [f64; 2] {
            [0.4 * t, 0.2 * t.sin()]
        }
    }

    impl DistanceField for Swinging {
        fn signed_distance(&self, x: &[f64], t: f64, _cutoff: f64, grad: &mut [f64]) -> f64 {
            let c = Self::centre(t);
            let (dx, dy) = (x[0] - c[0], x[1] - c[1]);
            let r = dx.hypot(dy);
            grad[0] = dx / r;
            grad[1] = dy / r;
            r - 0.4
        }
        fn distance_rate(&self, x: &[f64], t: f64, _cutoff: f64) -> f64 {
            let c = Self::centre(t);
            let (dx, dy) = (x[0] - c[0], x[1] - c[1]);
            // d/dt |p - c(t)| = -(p - c) . c'(t) / |p - c|.
            -(dx * 0.4 + dy * 0.2 * t.cos()) / dx.hypot(dy)
        }
    }

    /// A point of the augmented problem with the robot inside the collision
    /// margin of the disc at its own clock time.
    fn draw(rng: &mut ChaCha8Rng) -> ([f64; 4], [f64; 3]) {
        let tau = uniform(rng, 0.0, 5.0);
        let c = Swinging::centre(tau);
        let (dir, gap) = (uniform(rng, -3.1, 3.1), uniform(rng, -0.15, 0.025));
        let d = 0.4 + gap;
        let x = [c[0] + d * dir.cos(), c[1] + d * dir.sin(), uniform(rng, -3.1, 3.1), tau];
        let u = [uniform(rng, -0.5, 0.5), uniform(rng, -0.5, 0.5), uniform(rng, 0.5, 2.0)];
        (x, u)
    }

    /// Central difference of `f` along component `j` of `z = (x, u)`.
    fn partial(f: &dyn Fn(&[f64], &[f64]) -> f64, x: &[f64], u: &[f64], j: usize) -> f64 {
        let h = 1e-6;
        let (mut xp, mut up, mut xm, mut um) = (x.to_vec(), u.to_vec(), x.to_vec(), u.to_vec());
        if j < x.len() {
            xp[j] += h;
            xm[j] -= h;
        } else {
            up[j - x.len()] += h;
            um[j - x.len()] -= h;
        }
        (f(&xp, &up) - f(&xm, &um)) / (2.0 * h)
    }

    #[test]
    fn gradients_and_gauss_newton_hessians_match_finite_differences() {
        let model = RobotKind::Unicycle1.model();
        let field = Swinging;
        let base = RepairCost::for_model(model.as_ref(), &[1.0, 0.5, 0.2], None, Some(&field)).unwrap();
        let (w_c, margin, w_u) = (100.0, 0.03, 0.2);
        let cost = FreeTimeCost::new(&base, 3, 2, 0.1, 7.0);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut active = 0;
        for trial in 0..200 {
            let (x, u) = draw(&mut rng);
            let (mut lx, mut lu, mut lxx, mut luu, mut lux) = ([0.0; 4], [0.0; 3], [0.0; 16], [0.0; 9], [0.0; 12]);
            let mut d = RunningDerivatives { lx: &mut lx, lu: &mut lu, lxx: &mut lxx, luu: &mut luu, lux: &mut lux };
            let value = cost.running_derivatives(3, 0.0, &x, &u, &mut d);
            assert_eq!(value, cost.running(3, 0.0, &x, &u));
            let running = |x: &[f64], u: &[f64]| cost.running(3, 0.0, x, u);
            for j in 0..7 {
                let numeric = partial(&running, &x, &u, j);
                let analytic = if j < 4 { lx[j] } else { lu[j - 4] };
                assert!(
                    (numeric - analytic).abs() <= 1e-5 * (1.0 + analytic.abs()),
                    "trial {trial}, z_{j}: {analytic} vs {numeric}"
                );
            }
            // The duration term: w_T dt per unit of scale, no curvature.
            assert!((lu[2] - 0.7).abs() < 1e-12);
            assert_eq!(luu, [w_u * w_u, 0.0, 0.0, 0.0, w_u * w_u, 0.0, 0.0, 0.0, 0.0]);
            assert_eq!(lux, [0.0; 12]);

            // Gauss-Newton: w_c^2 J^T J with J the numeric gradient of the
            // residual sd(x, tau) - margin w.r.t. (x, y, theta, tau).
            let mut grad = [0.0; 3];
            let sd = |x: &[f64], _u: &[f64]| field.signed_distance(x, x[3], 1.0, &mut [0.0; 3]);
            let r = field.signed_distance(&x, x[3], 1.0, &mut grad) - margin;
            let j: Vec<f64> = (0..4).map(|i| partial(&sd, &x, &u, i)).collect();
            for a in 0..4 {
                for b in 0..4 {
                    let expected = if r < 0.0 { w_c * w_c * j[a] * j[b] } else { 0.0 };
                    assert!(
                        (lxx[a * 4 + b] - expected).abs() <= 1e-4 * (1.0 + expected.abs()),
                        "trial {trial}: lxx[{a}][{b}] = {} vs {expected}",
                        lxx[a * 4 + b]
                    );
                }
            }
            if r < 0.0 {
                active += 1;
                assert!(lx[3].abs() > 0.0, "the clock gradient is missing");
            }

            let (mut tx, mut txx) = ([0.0; 4], [0.0; 16]);
            let mut t = TerminalDerivatives { lx: &mut tx, lxx: &mut txx };
            let value = cost.terminal_derivatives(0.0, &x, &mut t);
            assert_eq!(value, cost.terminal(0.0, &x));
            let terminal = |x: &[f64], _u: &[f64]| cost.terminal(0.0, x);
            for j in 0..4 {
                let numeric = partial(&terminal, &x, &u, j);
                assert!(
                    (numeric - tx[j]).abs() <= 1e-5 * (1.0 + tx[j].abs()),
                    "trial {trial}, terminal x_{j}: {} vs {numeric}",
                    tx[j]
                );
            }
        }
        assert!(active > 100, "only {active} of 200 points inside the margin");
    }

    #[test]
    fn the_duration_term_is_the_scaled_step_length_times_the_weight() {
        let model = RobotKind::Unicycle1.model();
        let base = RepairCost::for_model(model.as_ref(), &[0.0; 3], None, None).unwrap();
        let cost = FreeTimeCost::new(&base, 3, 2, 0.1, 10.0);
        let x = [0.0, 0.0, 0.0, 2.0];
        // No obstacles, zero controls: only the duration, 10 * 0.1 * s.
        for s in [0.5, 1.0, 2.0] {
            assert!((cost.running(0, 0.0, &x, &[0.0, 0.0, s]) - s).abs() < 1e-15);
        }
        assert_eq!(cost.terminal(0.0, &x), 0.0);
    }
}
