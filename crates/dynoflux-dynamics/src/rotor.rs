//! `quad2d_v0`: the planar bi-rotor (Dynobench's `quad2d_v0`).

use std::f64::consts::PI;

use nalgebra::DMatrix;
use rand_core::Rng;

use crate::angle;
use crate::footprint::{Footprint, centred_box};
use crate::model::{Dynamics, Offset};
use crate::random::uniform;

/// Gravity [m/s^2], a constant in Dynobench's code.
pub const GRAVITY: f64 = 9.81;

/// Parameters of the planar rotor; `Default` is Dynobench's `quad2d_v0`
/// (a Crazyflie-like body). Controls are rotor thrusts normalised by the hover
/// thrust: `u = 1` means `m g / 2` per rotor.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanarRotor {
    dt: f64,
    mass: f64,
    inertia: f64,
    arm: f64,
    max_f: f64,
    max_vel: f64,
    max_angular_vel: f64,
    max_acc: f64,
    max_angular_acc: f64,
    size: [f64; 2],
    distance_weights: [f64; 4],
    bounds: Bounds,
}

#[derive(Clone, Debug, PartialEq)]
struct Bounds {
    u_lb: [f64; 2],
    u_ub: [f64; 2],
    x_lb: [f64; 6],
    x_ub: [f64; 6],
}

const INF: f64 = f64::INFINITY;

impl Default for PlanarRotor {
    fn default() -> Self {
        let (max_f, max_vel, max_angular_vel) = (1.3, 4.0, 8.0);
        Self {
            dt: 0.01,
            mass: 0.034,
            inertia: 1e-4,
            arm: 0.1,
            max_f,
            max_vel,
            max_angular_vel,
            max_acc: 20.0,
            max_angular_acc: 20.0,
            size: [0.6, 0.2],
            distance_weights: [1.0, 0.5, 0.2, 0.2],
            bounds: Bounds {
                u_lb: [0.0, 0.0],
                u_ub: [max_f, max_f],
                x_lb: [-INF, -INF, -INF, -max_vel, -max_vel, -max_angular_vel],
                x_ub: [INF, INF, INF, max_vel, max_vel, max_angular_vel],
            },
        }
    }
}

impl PlanarRotor {
    /// Hover force per rotor [N]: `m g / 2`.
    pub fn u_nominal(&self) -> f64 {
        self.mass * GRAVITY / 2.0
    }

    /// Body mass [kg].
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Body box, full side lengths [m] (`[0.6, 0.2]`).
    pub fn size(&self) -> [f64; 2] {
        self.size
    }
}

impl Dynamics for PlanarRotor {
    fn id(&self) -> &str {
        "quad2d_v0"
    }
    fn nx(&self) -> usize {
        6
    }
    fn nu(&self) -> usize {
        2
    }
    fn dt(&self) -> f64 {
        self.dt
    }
    fn state_names(&self) -> &[&'static str] {
        &["x [m]", "y [m]", "theta [rad]", "vx [m/s]", "vy [m/s]", "omega [rad/s]"]
    }
    fn control_names(&self) -> &[&'static str] {
        &["u1 [hover thrust]", "u2 [hover thrust]"]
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
        &[1.0, 1.0]
    }

    #[inline]
    fn step(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        let un = self.u_nominal();
        let (f1, f2) = (un * u[0], un * u[1]);
        let (s, c) = x[2].sin_cos();
        let xdd = -(f1 + f2) * s / self.mass;
        let ydd = (f1 + f2) * c / self.mass - GRAVITY;
        let wd = self.arm * (f1 - f2) / self.inertia;
        let dt = self.dt;
        out[0] = x[0] + dt * x[3];
        out[1] = x[1] + dt * x[4];
        out[2] = angle::wrap(x[2] + dt * x[5]);
        out[3] = x[3] + dt * xdd;
        out[4] = x[4] + dt * ydd;
        out[5] = x[5] + dt * wd;
    }

    fn step_jacobians(&self, x: &[f64], u: &[f64], fx: &mut DMatrix<f64>, fu: &mut DMatrix<f64>) {
        let un = self.u_nominal();
        let f = un * (u[0] + u[1]);
        let (s, c) = x[2].sin_cos();
        let dt = self.dt;
        let m = self.mass;
        fx.fill_with_identity();
        fx[(0, 3)] = dt;
        fx[(1, 4)] = dt;
        fx[(2, 5)] = dt;
        fx[(3, 2)] = -dt * f * c / m;
        fx[(4, 2)] = -dt * f * s / m;
        fu.fill(0.0);
        fu[(3, 0)] = -dt * un * s / m;
        fu[(3, 1)] = -dt * un * s / m;
        fu[(4, 0)] = dt * un * c / m;
        fu[(4, 1)] = dt * un * c / m;
        fu[(5, 0)] = dt * self.arm * un / self.inertia;
        fu[(5, 1)] = -dt * self.arm * un / self.inertia;
    }

    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        let w = self.distance_weights;
        w[0] * (a[0] - b[0]).hypot(a[1] - b[1])
            + w[1] * angle::distance(a[2], b[2])
            + w[2] * (a[3] - b[3]).hypot(a[4] - b[4])
            + w[3] * (a[5] - b[5]).abs()
    }

    fn lower_bound_time(&self, a: &[f64], b: &[f64]) -> f64 {
        let p = (a[0] - b[0]).hypot(a[1] - b[1]) / self.max_vel;
        let th = angle::distance(a[2], b[2]) / self.max_angular_vel;
        let vx = (a[3] - b[3]).abs() / self.max_acc;
        let vy = (a[4] - b[4]).abs() / self.max_acc;
        let w = (a[5] - b[5]).abs() / self.max_angular_acc;
        p.max(th).max(vx).max(vy).max(w)
    }

    fn footprint(&self, x: &[f64]) -> Footprint {
        Footprint::one(centred_box(self.size, x, 2))
    }

    fn offset_indices(&self) -> &[usize] {
        &[0, 1, 3, 4]
    }

    /// Position and velocity shift: the state `k` steps after the anchor gets
    /// position `+= (dx, dy) + k dt (dvx, dvy)` and velocity `+= (dvx, dvy)`.
    /// This is exact for explicit Euler because the accelerations depend only
    /// on `theta` and `u`.
    fn shift_state(&self, x: &mut [f64], off: &Offset, k_dt: f64) {
        let v = &off.values;
        x[0] += v[0] + k_dt * v[2];
        x[1] += v[1] + k_dt * v[3];
        x[3] += v[2];
        x[4] += v[3];
    }

    fn correct_offset(&self, off: &mut Offset, k_dt: f64) {
        off.values[0] -= k_dt * off.values[2];
        off.values[1] -= k_dt * off.values[3];
    }

    fn sample_state(&self, rng: &mut dyn Rng, lo: [f64; 2], hi: [f64; 2], out: &mut [f64]) {
        out[0] = uniform(rng, lo[0], hi[0]);
        out[1] = uniform(rng, lo[1], hi[1]);
        out[2] = uniform(rng, -PI, PI);
        out[3] = uniform(rng, -self.max_vel, self.max_vel);
        out[4] = uniform(rng, -self.max_vel, self.max_vel);
        out[5] = uniform(rng, -self.max_angular_vel, self.max_angular_vel);
    }
}
