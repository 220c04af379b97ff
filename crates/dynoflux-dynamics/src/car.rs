//! `car1_v0`: a car pulling one trailer (Dynobench's `car1_v0`).

use std::f64::consts::{FRAC_PI_4, PI};

use nalgebra::DMatrix;
use rand_core::Rng;

use crate::angle;
use crate::footprint::{BoxPart, Footprint, MAX_NX, centred_box};
use crate::model::Dynamics;
use crate::random::uniform;

/// Parameters of the car with one trailer; `Default` is Dynobench's `car1_v0`.
#[derive(Clone, Debug, PartialEq)]
pub struct CarWithTrailer {
    /// Time step [s] (0.1).
    pub dt: f64,
    /// Lower control bound `[min_vel [m/s], -max_steering_abs [rad]]` (`[-0.1, -1.047198]`).
    pub u_lb: [f64; 2],
    /// Upper control bound `[max_vel, max_steering_abs]` (`[0.5, 1.047198]`).
    pub u_ub: [f64; 2],
    /// Wheelbase `l` [m] (0.25).
    pub wheelbase: f64,
    /// Hitch length `d` [m] from the car's reference point to the trailer's box
    /// centre (0.5).
    pub hitch_length: f64,
    /// Car box, full side lengths [m] (`[0.5, 0.25]`).
    pub size: [f64; 2],
    /// Trailer box, full side lengths [m] (`[0.3, 0.25]`).
    pub size_trailer: [f64; 2],
    /// Distance weights `[position, theta0, theta1]` (`[1, 0.5, 0.5]`).
    pub distance_weights: [f64; 3],
    /// Angular speed [rad/s] used only by `lower_bound_time` (10).
    pub max_angular_vel: f64,
    /// Hitch limit `|wrap(theta0 - theta1)| <= diff_max_abs` [rad] (pi/4).
    pub diff_max_abs: f64,
}

impl Default for CarWithTrailer {
    // 1.047198 is Dynobench's rounded value of pi/3, kept digit for digit.
    #[allow(clippy::approx_constant)]
    fn default() -> Self {
        Self {
            dt: 0.1,
            u_lb: [-0.1, -1.047198],
            u_ub: [0.5, 1.047198],
            wheelbase: 0.25,
            hitch_length: 0.5,
            size: [0.5, 0.25],
            size_trailer: [0.3, 0.25],
            distance_weights: [1.0, 0.5, 0.5],
            max_angular_vel: 10.0,
            diff_max_abs: FRAC_PI_4,
        }
    }
}

const INF: f64 = f64::INFINITY;

impl CarWithTrailer {
    /// The hitch angle `wrap(theta0 - theta1)` [rad] at `x`.
    pub fn hitch_angle(x: &[f64]) -> f64 {
        angle::diff(x[3], x[2])
    }

    /// Whether the hitch angle is within the limit.
    pub fn hitch_ok(&self, x: &[f64]) -> bool {
        Self::hitch_angle(x).abs() <= self.diff_max_abs
    }
}

impl Dynamics for CarWithTrailer {
    fn id(&self) -> &str {
        "car1_v0"
    }
    fn nx(&self) -> usize {
        4
    }
    fn nu(&self) -> usize {
        2
    }
    fn dt(&self) -> f64 {
        self.dt
    }
    fn state_names(&self) -> &[&'static str] {
        &["x [m]", "y [m]", "theta0 [rad]", "theta1 [rad]"]
    }
    fn control_names(&self) -> &[&'static str] {
        &["v [m/s]", "phi [rad]"]
    }
    fn angle_indices(&self) -> &[usize] {
        &[2, 3]
    }
    fn control_lower(&self) -> &[f64] {
        &self.u_lb
    }
    fn control_upper(&self) -> &[f64] {
        &self.u_ub
    }
    fn state_lower(&self) -> &[f64] {
        &[-INF, -INF, -INF, -INF]
    }
    fn state_upper(&self) -> &[f64] {
        &[INF, INF, INF, INF]
    }
    fn neutral_control(&self) -> &[f64] {
        &[0.0, 0.0]
    }

    #[inline]
    fn step(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        let (s, c) = x[2].sin_cos();
        let dt = self.dt;
        let v = u[0];
        out[0] = x[0] + dt * (v * c);
        out[1] = x[1] + dt * (v * s);
        out[2] = angle::wrap(x[2] + dt * (v / self.wheelbase * u[1].tan()));
        out[3] = angle::wrap(x[3] + dt * (v / self.hitch_length * (x[2] - x[3]).sin()));
    }

    fn step_jacobians(&self, x: &[f64], u: &[f64], fx: &mut DMatrix<f64>, fu: &mut DMatrix<f64>) {
        let (s, c) = x[2].sin_cos();
        let dt = self.dt;
        let v = u[0];
        let (sd, cd) = (x[2] - x[3]).sin_cos();
        let (l, d) = (self.wheelbase, self.hitch_length);
        let tan = u[1].tan();
        let cos_phi = u[1].cos();
        fx.fill_with_identity();
        fx[(0, 2)] = -dt * v * s;
        fx[(1, 2)] = dt * v * c;
        fx[(3, 2)] = dt * v / d * cd;
        fx[(3, 3)] = 1.0 - dt * v / d * cd;
        fu.fill(0.0);
        fu[(0, 0)] = dt * c;
        fu[(1, 0)] = dt * s;
        fu[(2, 0)] = dt * tan / l;
        fu[(2, 1)] = dt * v / (l * cos_phi * cos_phi);
        fu[(3, 0)] = dt / d * sd;
    }

    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        let w = self.distance_weights;
        w[0] * (a[0] - b[0]).hypot(a[1] - b[1])
            + w[1] * angle::distance(a[2], b[2])
            + w[2] * angle::distance(a[3], b[3])
    }

    fn lower_bound_time(&self, a: &[f64], b: &[f64]) -> f64 {
        // Dynobench uses the positive max_vel only, not |min_vel|.
        let p = (a[0] - b[0]).hypot(a[1] - b[1]) / self.u_ub[0];
        let t0 = angle::distance(a[2], b[2]) / self.max_angular_vel;
        let t1 = angle::distance(a[3], b[3]) / self.max_angular_vel;
        p.max(t0).max(t1)
    }

    fn footprint(&self, x: &[f64]) -> Footprint {
        let car = centred_box(self.size, x, 2);
        let d = self.hitch_length;
        let (s1, c1) = x[3].sin_cos();
        let mut jac = [[0.0; MAX_NX]; 3];
        jac[0][0] = 1.0;
        jac[0][3] = d * s1;
        jac[1][1] = 1.0;
        jac[1][3] = -d * c1;
        jac[2][3] = 1.0;
        let trailer =
            BoxPart { size: self.size_trailer, pose: [x[0] - d * c1, x[1] - d * s1, x[3]], pose_jacobian: jac };
        Footprint::two(car, trailer)
    }

    fn offset_indices(&self) -> &[usize] {
        &[0, 1]
    }

    fn sample_state(&self, rng: &mut dyn Rng, lo: [f64; 2], hi: [f64; 2], out: &mut [f64]) {
        out[0] = uniform(rng, lo[0], hi[0]);
        out[1] = uniform(rng, lo[1], hi[1]);
        out[2] = uniform(rng, -PI, PI);
        out[3] = angle::wrap(out[2] + uniform(rng, -self.diff_max_abs, self.diff_max_abs));
    }

    fn constraint_violation(&self, x: &[f64]) -> f64 {
        let h = Self::hitch_angle(x);
        if h.is_nan() { INF } else { (h.abs() - self.diff_max_abs).max(0.0) }
    }
}
