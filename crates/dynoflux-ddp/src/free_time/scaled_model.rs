//! The time-scaled model: the free-time problem as an ordinary
//! [`Dynamics`] for the fixed-time solver.
//!
//! State `(x, tau)`: the model's state and the node's clock time [s].
//! Control `(u, s)`: the model's control and the step's time scale `s`
//! (dimensionless, in `[s_min, s_max]`). One step lasts `s * dt`:
//!
//! `x' = x (+) s * (step(x, u) (-) x)`, `tau' = tau + s * dt`,
//!
//! where `(-)` is `Dynamics::state_difference` and `(+)` is
//! `Dynamics::integrate`. Since `step(x, u) = wrap(x + dt f(x, u))`, the
//! difference is `dt f(x, u)` (exactly the tangent step, angles included, as
//! long as one step turns by less than pi), so `x'` is the explicit Euler
//! step of length `s dt`. Its Jacobians follow from the model's:
//! `d x'/d x = I + s (F_x - I)`, `d x'/d u = s F_u`,
//! `d x'/d s = step(x, u) (-) x`, `d tau'/d s = dt`.

// Index loops mirror the formulas (row i, column j, control a).
#![allow(clippy::needless_range_loop)]

use std::cell::RefCell;

use dynoflux_dynamics::{Dynamics, Footprint};
use nalgebra::DMatrix;
use rand_core::Rng;

use crate::repair_cost::MAX_STATE;

thread_local! {
    /// The wrapped model's Jacobians, reused across calls (the trait hands
    /// out `&self` only, and a step must not allocate).
    static INNER_JACOBIANS: RefCell<(DMatrix<f64>, DMatrix<f64>)> =
        RefCell::new((DMatrix::zeros(0, 0), DMatrix::zeros(0, 0)));
}

/// `model` with the clock as an extra state and the time scale as an extra
/// control (see the module docs). The model's state may have at most
/// [`MAX_STATE`] components.
pub(crate) struct TimeScaled<'m, M: ?Sized> {
    model: &'m M,
    nx: usize,
    nu: usize,
    control_lower: Vec<f64>,
    control_upper: Vec<f64>,
    state_lower: Vec<f64>,
    state_upper: Vec<f64>,
    neutral: Vec<f64>,
}

impl<'m, M: Dynamics + ?Sized> TimeScaled<'m, M> {
    /// Wraps `model` with time scales in `[scale_min, scale_max]`.
    pub(crate) fn new(model: &'m M, scale_min: f64, scale_max: f64) -> Self {
        let with = |v: &[f64], extra: f64| v.iter().copied().chain([extra]).collect::<Vec<_>>();
        Self {
            model,
            nx: model.nx(),
            nu: model.nu(),
            control_lower: with(model.control_lower(), scale_min),
            control_upper: with(model.control_upper(), scale_max),
            state_lower: with(model.state_lower(), f64::NEG_INFINITY),
            state_upper: with(model.state_upper(), f64::INFINITY),
            neutral: with(model.neutral_control(), 1.0),
        }
    }
}

impl<M: Dynamics + ?Sized> Dynamics for TimeScaled<'_, M> {
    fn id(&self) -> &str {
        self.model.id()
    }
    fn nx(&self) -> usize {
        self.nx + 1
    }
    fn nu(&self) -> usize {
        self.nu + 1
    }
    fn dt(&self) -> f64 {
        self.model.dt()
    }
    /// The wrapped model's names; the solver never reads them (the clock and
    /// the scale have no `'static` name in a generic list).
    fn state_names(&self) -> &[&'static str] {
        self.model.state_names()
    }
    fn control_names(&self) -> &[&'static str] {
        self.model.control_names()
    }
    fn angle_indices(&self) -> &[usize] {
        self.model.angle_indices()
    }
    fn control_lower(&self) -> &[f64] {
        &self.control_lower
    }
    fn control_upper(&self) -> &[f64] {
        &self.control_upper
    }
    fn state_lower(&self) -> &[f64] {
        &self.state_lower
    }
    fn state_upper(&self) -> &[f64] {
        &self.state_upper
    }
    fn neutral_control(&self) -> &[f64] {
        &self.neutral
    }

    fn step(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        let (nx, nu) = (self.nx, self.nu);
        let s = u[nu];
        let mut next = [0.0; MAX_STATE];
        let mut dx = [0.0; MAX_STATE];
        self.model.step(&x[..nx], &u[..nu], &mut next[..nx]);
        self.model.state_difference(&x[..nx], &next[..nx], &mut dx[..nx]);
        for v in &mut dx[..nx] {
            *v *= s;
        }
        self.model.integrate(&x[..nx], &dx[..nx], &mut out[..nx]);
        out[nx] = x[nx] + s * self.model.dt();
    }

    fn step_jacobians(&self, x: &[f64], u: &[f64], fx: &mut DMatrix<f64>, fu: &mut DMatrix<f64>) {
        let (nx, nu) = (self.nx, self.nu);
        let s = u[nu];
        let mut next = [0.0; MAX_STATE];
        let mut dx = [0.0; MAX_STATE];
        self.model.step(&x[..nx], &u[..nu], &mut next[..nx]);
        self.model.state_difference(&x[..nx], &next[..nx], &mut dx[..nx]);
        fx.fill(0.0);
        fu.fill(0.0);
        INNER_JACOBIANS.with_borrow_mut(|(jx, ju)| {
            if jx.shape() != (nx, nx) || ju.shape() != (nx, nu) {
                *jx = DMatrix::zeros(nx, nx);
                *ju = DMatrix::zeros(nx, nu);
            }
            self.model.step_jacobians(&x[..nx], &u[..nu], jx, ju);
            for i in 0..nx {
                for j in 0..nx {
                    let identity = if i == j { 1.0 } else { 0.0 };
                    fx[(i, j)] = identity + s * (jx[(i, j)] - identity);
                }
                for a in 0..nu {
                    fu[(i, a)] = s * ju[(i, a)];
                }
            }
        });
        for i in 0..nx {
            fu[(i, nu)] = dx[i];
        }
        fx[(nx, nx)] = 1.0;
        fu[(nx, nu)] = self.model.dt();
    }

    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        self.model.distance(&a[..self.nx], &b[..self.nx])
    }
    fn lower_bound_time(&self, a: &[f64], b: &[f64]) -> f64 {
        self.model.lower_bound_time(&a[..self.nx], &b[..self.nx])
    }
    fn footprint(&self, x: &[f64]) -> Footprint {
        self.model.footprint(&x[..self.nx])
    }
    fn offset_indices(&self) -> &[usize] {
        self.model.offset_indices()
    }
    fn sample_state(&self, rng: &mut dyn Rng, lo: [f64; 2], hi: [f64; 2], out: &mut [f64]) {
        self.model.sample_state(rng, lo, hi, &mut out[..self.nx]);
        out[self.nx] = 0.0;
    }
    fn constraint_violation(&self, x: &[f64]) -> f64 {
        self.model.constraint_violation(&x[..self.nx])
    }
}

#[cfg(test)]
mod tests {
    use dynoflux_dynamics::random::uniform;
    use dynoflux_dynamics::{RobotKind, angle};
    use rand_chacha::ChaCha8Rng;
    use rand_chacha::rand_core::SeedableRng;

    use super::*;

    /// A random augmented state and control: angles anywhere in `[-pi, pi)`
    /// (near the wrap too), controls inside the box, scale in `[0.5, 2]`.
    fn draw(model: &dyn Dynamics, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        let (nx, nu) = (model.nx(), model.nu());
        let mut x = vec![0.0; nx + 1];
        model.sample_state(rng, [-2.0, -2.0], [2.0, 2.0], &mut x[..nx]);
        x[nx] = uniform(rng, 0.0, 30.0);
        let mut u = vec![0.0; nu + 1];
        for a in 0..nu {
            u[a] = uniform(rng, model.control_lower()[a], model.control_upper()[a]);
        }
        u[nu] = uniform(rng, 0.5, 2.0);
        (x, u)
    }

    #[test]
    fn jacobians_match_central_differences_for_every_robot() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for kind in RobotKind::ALL {
            let model = kind.model();
            let scaled = TimeScaled::new(model.as_ref(), 0.5, 2.0);
            let (na, ma) = (scaled.nx(), scaled.nu());
            let (mut fx, mut fu) = (DMatrix::zeros(na, na), DMatrix::zeros(na, ma));
            let (mut plus, mut minus, mut diff) = (vec![0.0; na], vec![0.0; na], vec![0.0; na]);
            for trial in 0..50 {
                let (x, u) = draw(model.as_ref(), &mut rng);
                scaled.step_jacobians(&x, &u, &mut fx, &mut fu);
                let h = 1e-6;
                for j in 0..na + ma {
                    let (mut xp, mut up, mut xm, mut um) = (x.clone(), u.clone(), x.clone(), u.clone());
                    if j < na {
                        xp[j] += h;
                        xm[j] -= h;
                    } else {
                        up[j - na] += h;
                        um[j - na] -= h;
                    }
                    scaled.step(&xp, &up, &mut plus);
                    scaled.step(&xm, &um, &mut minus);
                    // The tangent difference: a wrap between the two outputs
                    // is no jump.
                    scaled.state_difference(&minus, &plus, &mut diff);
                    for i in 0..na {
                        let numeric = diff[i] / (2.0 * h);
                        let analytic = if j < na { fx[(i, j)] } else { fu[(i, j - na)] };
                        assert!(
                            (numeric - analytic).abs() <= 1e-6 * (1.0 + analytic.abs()),
                            "{kind:?} trial {trial}: d out_{i} / d z_{j}: analytic {analytic}, numeric {numeric}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn a_unit_scale_is_the_model_step_and_the_clock_advances_by_the_step_length() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        for kind in RobotKind::ALL {
            let model = kind.model();
            let (nx, nu) = (model.nx(), model.nu());
            let scaled = TimeScaled::new(model.as_ref(), 0.5, 2.0);
            let mut out = vec![0.0; nx + 1];
            let mut step = vec![0.0; nx];
            for _ in 0..20 {
                let (x, mut u) = draw(model.as_ref(), &mut rng);
                u[nu] = 1.0;
                scaled.step(&x, &u, &mut out);
                model.step(&x[..nx], &u[..nu], &mut step);
                let mut d = vec![0.0; nx];
                model.state_difference(&step, &out[..nx], &mut d);
                assert!(d.iter().all(|v| v.abs() < 1e-12), "{kind:?}: {d:?}");
                assert_eq!(out[nx], x[nx] + model.dt());
            }
        }
    }

    #[test]
    fn the_unicycle_moves_along_its_heading_for_the_scaled_time() {
        // x' = x + s dt (v cos theta, v sin theta, omega), theta wrapped: the
        // formula written out, across the +-pi seam.
        let model = RobotKind::Unicycle1.model();
        let scaled = TimeScaled::new(model.as_ref(), 0.5, 2.0);
        let (x, u) = ([0.3, -0.2, 3.1, 4.0], [0.4, 0.5, 1.7]);
        let mut out = [0.0; 4];
        scaled.step(&x, &u, &mut out);
        let span = 1.7 * 0.1;
        assert!((out[0] - (0.3 + span * 0.4 * 3.1f64.cos())).abs() < 1e-15);
        assert!((out[1] - (-0.2 + span * 0.4 * 3.1f64.sin())).abs() < 1e-15);
        assert!((out[2] - angle::wrap(3.1 + span * 0.5)).abs() < 1e-14);
        assert!(out[2] < 0.0, "wrapped past pi: {}", out[2]);
        assert!((out[3] - (4.0 + span)).abs() < 1e-15);
        assert_eq!(scaled.control_lower(), &[-0.5, -0.5, 0.5]);
        assert_eq!(scaled.control_upper(), &[0.5, 0.5, 2.0]);
        assert_eq!(scaled.neutral_control(), &[0.0, 0.0, 1.0]);
    }
}
