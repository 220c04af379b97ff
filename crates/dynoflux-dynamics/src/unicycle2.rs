//! `unicycle2_v0`: the second-order unicycle (Dynobench's `unicycle2_v0`).

use nalgebra::DMatrix;
use rand_core::Rng;

use crate::angle;
use crate::footprint::{Footprint, centred_box};
use crate::model::Dynamics;
use crate::random::uniform;

/// Parameters of the second-order unicycle; `Default` is Dynobench's
/// `unicycle2_v0`.
#[derive(Clone, Debug, PartialEq)]
pub struct Unicycle2 {
    /// Time step [s] (0.1).
    pub dt: f64,
    /// Acceleration bound `max_acc_abs` [m/s^2] (0.25).
    max_acc_abs: f64,
    /// Angular acceleration bound `max_angular_acc_abs` [rad/s^2] (0.25).
    max_angular_acc_abs: f64,
    /// Speed bounds `[min_vel, max_vel]` [m/s] (`[-0.5, 0.5]`).
    vel_bounds: [f64; 2],
    /// Turn-rate bounds `[min_angular_vel, max_angular_vel]` [rad/s] (`[-0.5, 0.5]`).
    angular_vel_bounds: [f64; 2],
    /// Body box, full side lengths [m] (`[0.5, 0.25]`).
    pub size: [f64; 2],
    /// Distance weights `[position, angle, v, omega]` (`[1, 0.5, 0.25, 0.25]`).
    pub distance_weights: [f64; 4],
    bounds: Bounds,
}

#[derive(Clone, Debug, PartialEq)]
struct Bounds {
    u_lb: [f64; 2],
    u_ub: [f64; 2],
    x_lb: [f64; 5],
    x_ub: [f64; 5],
}

const INF: f64 = f64::INFINITY;

impl Unicycle2 {
    /// A model with the given bounds; the other parameters as `unicycle2_v0`.
    pub fn new(max_acc_abs: f64, max_angular_acc_abs: f64, vel_bounds: [f64; 2], angular_vel_bounds: [f64; 2]) -> Self {
        Self {
            dt: 0.1,
            max_acc_abs,
            max_angular_acc_abs,
            vel_bounds,
            angular_vel_bounds,
            size: [0.5, 0.25],
            distance_weights: [1.0, 0.5, 0.25, 0.25],
            bounds: Bounds {
                u_lb: [-max_acc_abs, -max_angular_acc_abs],
                u_ub: [max_acc_abs, max_angular_acc_abs],
                x_lb: [-INF, -INF, -INF, vel_bounds[0], angular_vel_bounds[0]],
                x_ub: [INF, INF, INF, vel_bounds[1], angular_vel_bounds[1]],
            },
        }
    }
}

impl Default for Unicycle2 {
    fn default() -> Self {
        Self::new(0.25, 0.25, [-0.5, 0.5], [-0.5, 0.5])
    }
}

impl Dynamics for Unicycle2 {
    fn id(&self) -> &str {
        "unicycle2_v0"
    }
    fn nx(&self) -> usize {
        5
    }
    fn nu(&self) -> usize {
        2
    }
    fn dt(&self) -> f64 {
        self.dt
    }
    fn state_names(&self) -> &[&'static str] {
        &["x [m]", "y [m]", "theta [rad]", "v [m/s]", "omega [rad/s]"]
    }
    fn control_names(&self) -> &[&'static str] {
        &["a [m/s^2]", "alpha [rad/s^2]"]
    }
    fn angle_indices(&self) -> &[usize] {
        &[2]
    }
    fn control_lower(&self) -> &[f64] {
        &self.bounds.u_lb
    }
    fn control_upper(&self) -> &[f64] {
        &self.bounds.u_ub
    }
    fn state_lower(&self) -> &[f64] {
        &self.bounds.x_lb
    }
    fn state_upper(&self) -> &[f64] {
        &self.bounds.x_ub
    }
    fn neutral_control(&self) -> &[f64] {
        &[0.0, 0.0]
    }

    #[inline]
    fn step(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        let (s, c) = x[2].sin_cos();
        let dt = self.dt;
        out[0] = x[0] + dt * (x[3] * c);
        out[1] = x[1] + dt * (x[3] * s);
        out[2] = angle::wrap(x[2] + dt * x[4]);
        out[3] = x[3] + dt * u[0];
        out[4] = x[4] + dt * u[1];
    }

    fn step_jacobians(&self, x: &[f64], _u: &[f64], fx: &mut DMatrix<f64>, fu: &mut DMatrix<f64>) {
        let (s, c) = x[2].sin_cos();
        let dt = self.dt;
        fx.fill_with_identity();
        fx[(0, 2)] = -dt * x[3] * s;
        fx[(0, 3)] = dt * c;
        fx[(1, 2)] = dt * x[3] * c;
        fx[(1, 3)] = dt * s;
        fx[(2, 4)] = dt;
        fu.fill(0.0);
        fu[(3, 0)] = dt;
        fu[(4, 1)] = dt;
    }

    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        let w = self.distance_weights;
        w[0] * (a[0] - b[0]).hypot(a[1] - b[1])
            + w[1] * angle::distance(a[2], b[2])
            + w[2] * (a[3] - b[3]).abs()
            + w[3] * (a[4] - b[4]).abs()
    }

    fn lower_bound_time(&self, a: &[f64], b: &[f64]) -> f64 {
        // Dynobench divides by the positive upper bounds as given.
        let p = (a[0] - b[0]).hypot(a[1] - b[1]) / self.vel_bounds[1];
        let th = angle::distance(a[2], b[2]) / self.angular_vel_bounds[1];
        let v = (a[3] - b[3]).abs() / self.max_acc_abs;
        let w = (a[4] - b[4]).abs() / self.max_angular_acc_abs;
        p.max(th).max(v).max(w)
    }

    fn footprint(&self, x: &[f64]) -> Footprint {
        Footprint::one(centred_box(self.size, x, 2))
    }

    fn offset_indices(&self) -> &[usize] {
        &[0, 1]
    }

    fn sample_state(&self, rng: &mut dyn Rng, lo: [f64; 2], hi: [f64; 2], out: &mut [f64]) {
        out[0] = uniform(rng, lo[0], hi[0]);
        out[1] = uniform(rng, lo[1], hi[1]);
        out[2] = uniform(rng, -std::f64::consts::PI, std::f64::consts::PI);
        out[3] = uniform(rng, self.vel_bounds[0], self.vel_bounds[1]);
        out[4] = uniform(rng, self.angular_vel_bounds[0], self.angular_vel_bounds[1]);
    }
}
