//! `unicycle1_v0`: the first-order unicycle (Dynobench's `unicycle1_v0`).

use nalgebra::DMatrix;
use rand_core::Rng;

use crate::angle;
use crate::footprint::{Footprint, centred_box};
use crate::model::Dynamics;
use crate::random::uniform;

/// Parameters of the first-order unicycle; `Default` is Dynobench's
/// `unicycle1_v0`.
#[derive(Clone, Debug, PartialEq)]
pub struct Unicycle1 {
    /// Time step [s] (0.1).
    pub dt: f64,
    /// Control box `[v [m/s], omega [rad/s]]`: lower `[-0.5, -0.5]`.
    pub u_lb: [f64; 2],
    /// Upper control bound `[0.5, 0.5]`.
    pub u_ub: [f64; 2],
    /// Body box, full side lengths `[along heading, across]` [m] (`[0.5, 0.25]`).
    pub size: [f64; 2],
    /// Distance weights `[position, angle]` (`[1, 0.5]`).
    pub distance_weights: [f64; 2],
}

impl Default for Unicycle1 {
    fn default() -> Self {
        Self { dt: 0.1, u_lb: [-0.5, -0.5], u_ub: [0.5, 0.5], size: [0.5, 0.25], distance_weights: [1.0, 0.5] }
    }
}

const INF: f64 = f64::INFINITY;

impl Dynamics for Unicycle1 {
    fn id(&self) -> &str {
        "unicycle1_v0"
    }
    fn nx(&self) -> usize {
        3
    }
    fn nu(&self) -> usize {
        2
    }
    fn dt(&self) -> f64 {
        self.dt
    }
    fn state_names(&self) -> &[&'static str] {
        &["x [m]", "y [m]", "theta [rad]"]
    }
    fn control_names(&self) -> &[&'static str] {
        &["v [m/s]", "omega [rad/s]"]
    }
    fn angle_indices(&self) -> &[usize] {
        &[2]
    }
    fn control_lower(&self) -> &[f64] {
        &self.u_lb
    }
    fn control_upper(&self) -> &[f64] {
        &self.u_ub
    }
    fn state_lower(&self) -> &[f64] {
        &[-INF, -INF, -INF]
    }
    fn state_upper(&self) -> &[f64] {
        &[INF, INF, INF]
    }
    fn neutral_control(&self) -> &[f64] {
        &[0.0, 0.0]
    }

    #[inline]
    fn step(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        let (s, c) = x[2].sin_cos();
        out[0] = x[0] + self.dt * (u[0] * c);
        out[1] = x[1] + self.dt * (u[0] * s);
        out[2] = angle::wrap(x[2] + self.dt * u[1]);
    }

    fn step_jacobians(&self, x: &[f64], u: &[f64], fx: &mut DMatrix<f64>, fu: &mut DMatrix<f64>) {
        let (s, c) = x[2].sin_cos();
        let dt = self.dt;
        fx.fill_with_identity();
        fx[(0, 2)] = -dt * u[0] * s;
        fx[(1, 2)] = dt * u[0] * c;
        fu.fill(0.0);
        fu[(0, 0)] = dt * c;
        fu[(1, 0)] = dt * s;
        fu[(2, 1)] = dt;
    }

    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        let w = self.distance_weights;
        w[0] * (a[0] - b[0]).hypot(a[1] - b[1]) + w[1] * angle::distance(a[2], b[2])
    }

    fn lower_bound_time(&self, a: &[f64], b: &[f64]) -> f64 {
        let v = self.u_lb[0].abs().max(self.u_ub[0].abs());
        let w = self.u_lb[1].abs().max(self.u_ub[1].abs());
        ((a[0] - b[0]).hypot(a[1] - b[1]) / v).max(angle::distance(a[2], b[2]) / w)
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
    }
}
