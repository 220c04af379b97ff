//! Test models, costs and analytic distance fields shared by the integration
//! tests. Not every test file uses every item.
#![allow(dead_code, clippy::needless_range_loop)]

use dynoflux_ddp::{Cost, DistanceField, RunningDerivatives, TerminalDerivatives};
use dynoflux_dynamics::random::{index, uniform};
use dynoflux_dynamics::{BoxPart, Dynamics, Footprint, MAX_NX};
use dynoflux_dynamics::{RobotKind, angle};
use nalgebra::DMatrix;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

const INF: f64 = f64::INFINITY;

fn point_footprint(x: &[f64]) -> Footprint {
    let mut jac = [[0.0; MAX_NX]; 3];
    jac[0][0] = 1.0;
    jac[1][1] = 1.0;
    Footprint::one(BoxPart { size: [0.1, 0.1], pose: [x[0], x[1], 0.0], pose_jacobian: jac })
}

/// Crocoddyl's `ActionModelUnicycle`: state (x, y, theta) with theta NOT
/// wrapped (no angle indices), dt = 0.1, `x' = x + dt (v cos theta, v sin
/// theta, omega)`. Control bounds are configurable (infinite by default).
pub struct CrocoUnicycle {
    pub lo: [f64; 2],
    pub hi: [f64; 2],
}

impl CrocoUnicycle {
    pub fn unbounded() -> Self {
        Self { lo: [-INF; 2], hi: [INF; 2] }
    }
    pub fn bounded(limit: f64) -> Self {
        Self { lo: [-limit; 2], hi: [limit; 2] }
    }
}

impl Dynamics for CrocoUnicycle {
    fn id(&self) -> &str {
        "crocoddyl_unicycle"
    }
    fn nx(&self) -> usize {
        3
    }
    fn nu(&self) -> usize {
        2
    }
    fn dt(&self) -> f64 {
        0.1
    }
    fn state_names(&self) -> &[&'static str] {
        &["x [m]", "y [m]", "theta [rad]"]
    }
    fn control_names(&self) -> &[&'static str] {
        &["v [m/s]", "omega [rad/s]"]
    }
    fn angle_indices(&self) -> &[usize] {
        &[]
    }
    fn control_lower(&self) -> &[f64] {
        &self.lo
    }
    fn control_upper(&self) -> &[f64] {
        &self.hi
    }
    fn state_lower(&self) -> &[f64] {
        &[-INF; 3]
    }
    fn state_upper(&self) -> &[f64] {
        &[INF; 3]
    }
    fn neutral_control(&self) -> &[f64] {
        &[0.0, 0.0]
    }
    fn step(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        let (s, c) = x[2].sin_cos();
        out[0] = x[0] + c * u[0] * 0.1;
        out[1] = x[1] + s * u[0] * 0.1;
        out[2] = x[2] + u[1] * 0.1;
    }
    fn step_jacobians(&self, x: &[f64], u: &[f64], fx: &mut DMatrix<f64>, fu: &mut DMatrix<f64>) {
        let (s, c) = x[2].sin_cos();
        fx.fill_with_identity();
        fx[(0, 2)] = -s * u[0] * 0.1;
        fx[(1, 2)] = c * u[0] * 0.1;
        fu.fill(0.0);
        fu[(0, 0)] = c * 0.1;
        fu[(1, 0)] = s * 0.1;
        fu[(2, 1)] = 0.1;
    }
    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(p, q)| (p - q).abs()).sum()
    }
    fn lower_bound_time(&self, _a: &[f64], _b: &[f64]) -> f64 {
        0.0
    }
    fn footprint(&self, x: &[f64]) -> Footprint {
        point_footprint(x)
    }
    fn offset_indices(&self) -> &[usize] {
        &[0, 1]
    }
    fn sample_state(&self, _rng: &mut dyn Rng, _lo: [f64; 2], _hi: [f64; 2], out: &mut [f64]) {
        out.fill(0.0);
    }
}

/// Crocoddyl's unicycle cost: running `0.5 (100 |x|^2 + |u|^2)` (no dt
/// factor), terminal `0.5 * 100 |x|^2`, target the origin.
pub struct CrocoUnicycleCost;

impl Cost for CrocoUnicycleCost {
    fn running(&self, _k: usize, _t: f64, x: &[f64], u: &[f64]) -> f64 {
        0.5 * (100.0 * x.iter().map(|v| v * v).sum::<f64>() + u.iter().map(|v| v * v).sum::<f64>())
    }
    fn running_derivatives(&self, k: usize, t: f64, x: &[f64], u: &[f64], d: &mut RunningDerivatives<'_>) -> f64 {
        for i in 0..3 {
            d.lx[i] += 100.0 * x[i];
            d.lxx[i * 3 + i] += 100.0;
        }
        for a in 0..2 {
            d.lu[a] += u[a];
            d.luu[a * 2 + a] += 1.0;
        }
        self.running(k, t, x, u)
    }
    fn terminal(&self, _t: f64, x: &[f64]) -> f64 {
        0.5 * 100.0 * x.iter().map(|v| v * v).sum::<f64>()
    }
    fn terminal_derivatives(&self, t: f64, x: &[f64], d: &mut TerminalDerivatives<'_>) -> f64 {
        for i in 0..3 {
            d.lx[i] += 100.0 * x[i];
            d.lxx[i * 3 + i] += 100.0;
        }
        self.terminal(t, x)
    }
}

/// Crocoddyl's start state and the constant warm start of its example.
pub const CROCO_X0: [f64; 3] = [-1.0, -1.0, 1.0];

pub fn croco_warm_start(steps: usize) -> (Vec<f64>, Vec<f64>) {
    (CROCO_X0.repeat(steps + 1), vec![0.0; steps * 2])
}

/// A linear time-invariant model `x' = A x + B u` with unbounded controls.
pub struct LinearModel {
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    pub nx: usize,
    pub nu: usize,
    lo: Vec<f64>,
    hi: Vec<f64>,
    xb: Vec<f64>,
    xb_hi: Vec<f64>,
    zeros: Vec<f64>,
}

impl LinearModel {
    pub fn new(a: Vec<f64>, b: Vec<f64>, nx: usize, nu: usize) -> Self {
        Self {
            a,
            b,
            nx,
            nu,
            lo: vec![-INF; nu],
            hi: vec![INF; nu],
            xb: vec![-INF; nx],
            xb_hi: vec![INF; nx],
            zeros: vec![0.0; nu],
        }
    }
}

impl Dynamics for LinearModel {
    fn id(&self) -> &str {
        "linear"
    }
    fn nx(&self) -> usize {
        self.nx
    }
    fn nu(&self) -> usize {
        self.nu
    }
    fn dt(&self) -> f64 {
        0.1
    }
    fn state_names(&self) -> &[&'static str] {
        &[]
    }
    fn control_names(&self) -> &[&'static str] {
        &[]
    }
    fn angle_indices(&self) -> &[usize] {
        &[]
    }
    fn control_lower(&self) -> &[f64] {
        &self.lo
    }
    fn control_upper(&self) -> &[f64] {
        &self.hi
    }
    fn state_lower(&self) -> &[f64] {
        &self.xb
    }
    fn state_upper(&self) -> &[f64] {
        &self.xb_hi
    }
    fn neutral_control(&self) -> &[f64] {
        &self.zeros
    }
    fn step(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        let (n, m) = (self.nx, self.nu);
        for i in 0..n {
            out[i] = (0..n).map(|j| self.a[i * n + j] * x[j]).sum::<f64>()
                + (0..m).map(|j| self.b[i * m + j] * u[j]).sum::<f64>();
        }
    }
    fn step_jacobians(&self, _x: &[f64], _u: &[f64], fx: &mut DMatrix<f64>, fu: &mut DMatrix<f64>) {
        let (n, m) = (self.nx, self.nu);
        for i in 0..n {
            for j in 0..n {
                fx[(i, j)] = self.a[i * n + j];
            }
            for j in 0..m {
                fu[(i, j)] = self.b[i * m + j];
            }
        }
    }
    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(p, q)| (p - q).abs()).sum()
    }
    fn lower_bound_time(&self, _a: &[f64], _b: &[f64]) -> f64 {
        0.0
    }
    fn footprint(&self, x: &[f64]) -> Footprint {
        point_footprint(x)
    }
    fn offset_indices(&self) -> &[usize] {
        &[]
    }
    fn sample_state(&self, _rng: &mut dyn Rng, _lo: [f64; 2], _hi: [f64; 2], out: &mut [f64]) {
        out.fill(0.0);
    }
}

/// A general quadratic cost: running `0.5 x'Qx + 0.5 u'Ru + u'Nx + q'x + r'u`,
/// terminal `0.5 x'Qf x + qf'x` (all matrices row-major).
pub struct QuadraticCost {
    pub nx: usize,
    pub nu: usize,
    pub q: Vec<f64>,
    pub r: Vec<f64>,
    pub n: Vec<f64>,
    pub qv: Vec<f64>,
    pub rv: Vec<f64>,
    pub qf: Vec<f64>,
    pub qfv: Vec<f64>,
}

fn quad(m: &[f64], x: &[f64], y: &[f64]) -> f64 {
    let c = y.len();
    x.iter().enumerate().map(|(i, xi)| xi * (0..c).map(|j| m[i * c + j] * y[j]).sum::<f64>()).sum()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

impl Cost for QuadraticCost {
    fn running(&self, _k: usize, _t: f64, x: &[f64], u: &[f64]) -> f64 {
        0.5 * quad(&self.q, x, x)
            + 0.5 * quad(&self.r, u, u)
            + quad(&self.n, u, x)
            + dot(&self.qv, x)
            + dot(&self.rv, u)
    }
    fn running_derivatives(&self, k: usize, t: f64, x: &[f64], u: &[f64], d: &mut RunningDerivatives<'_>) -> f64 {
        let (n, m) = (self.nx, self.nu);
        for i in 0..n {
            d.lx[i] += self.qv[i]
                + (0..n).map(|j| self.q[i * n + j] * x[j]).sum::<f64>()
                + (0..m).map(|a| self.n[a * n + i] * u[a]).sum::<f64>();
        }
        for a in 0..m {
            d.lu[a] += self.rv[a]
                + (0..m).map(|b| self.r[a * m + b] * u[b]).sum::<f64>()
                + (0..n).map(|j| self.n[a * n + j] * x[j]).sum::<f64>();
        }
        for (o, v) in d.lxx.iter_mut().zip(&self.q) {
            *o += v;
        }
        for (o, v) in d.luu.iter_mut().zip(&self.r) {
            *o += v;
        }
        for (o, v) in d.lux.iter_mut().zip(&self.n) {
            *o += v;
        }
        self.running(k, t, x, u)
    }
    fn terminal(&self, _t: f64, x: &[f64]) -> f64 {
        0.5 * quad(&self.qf, x, x) + dot(&self.qfv, x)
    }
    fn terminal_derivatives(&self, t: f64, x: &[f64], d: &mut TerminalDerivatives<'_>) -> f64 {
        let n = self.nx;
        for i in 0..n {
            d.lx[i] += self.qfv[i] + (0..n).map(|j| self.qf[i * n + j] * x[j]).sum::<f64>();
        }
        for (o, v) in d.lxx.iter_mut().zip(&self.qf) {
            *o += v;
        }
        self.terminal(t, x)
    }
}

/// Signed distance [m] from a point to an axis-aligned box (negative inside),
/// with its gradient.
pub fn point_box_distance(p: [f64; 2], centre: [f64; 2], half: [f64; 2]) -> (f64, [f64; 2]) {
    let d = [(p[0] - centre[0]).abs() - half[0], (p[1] - centre[1]).abs() - half[1]];
    let sign = [(p[0] - centre[0]).signum(), (p[1] - centre[1]).signum()];
    if d[0] > 0.0 || d[1] > 0.0 {
        let o = [d[0].max(0.0), d[1].max(0.0)];
        let n = o[0].hypot(o[1]);
        (n, [sign[0] * o[0] / n, sign[1] * o[1] / n])
    } else if d[0] > d[1] {
        (d[0], [sign[0], 0.0])
    } else {
        (d[1], [0.0, sign[1]])
    }
}

/// A disc robot of `radius` [m] at the state's (x, y) against one static box.
pub struct BoxField {
    pub centre: [f64; 2],
    pub half: [f64; 2],
    pub radius: f64,
}

impl DistanceField for BoxField {
    fn signed_distance(&self, x: &[f64], _t: f64, _cutoff: f64, grad: &mut [f64]) -> f64 {
        let (d, g) = point_box_distance([x[0], x[1]], self.centre, self.half);
        grad[0] = g[0];
        grad[1] = g[1];
        d - self.radius
    }
}

/// A disc obstacle moving on a line: centre `start + velocity * t` [m].
#[derive(Clone, Copy, Debug)]
pub struct MovingDisc {
    pub start: [f64; 2],
    pub velocity: [f64; 2],
    pub radius: f64,
}

impl MovingDisc {
    pub fn centre(&self, t: f64) -> [f64; 2] {
        [self.start[0] + self.velocity[0] * t, self.start[1] + self.velocity[1] * t]
    }
}

/// A disc robot of `robot_radius` [m] at the state's (x, y) against moving
/// discs (a static disc has zero velocity): the minimum over the discs.
pub struct DiscField {
    pub discs: Vec<MovingDisc>,
    pub robot_radius: f64,
}

impl DistanceField for DiscField {
    fn signed_distance(&self, x: &[f64], t: f64, cutoff: f64, grad: &mut [f64]) -> f64 {
        let mut best = cutoff;
        for disc in &self.discs {
            let c = disc.centre(t);
            let (dx, dy) = (x[0] - c[0], x[1] - c[1]);
            let r = dx.hypot(dy);
            let d = r - disc.radius - self.robot_radius;
            if d < best {
                best = d;
                let (gx, gy) = if r > 0.0 { (dx / r, dy / r) } else { (1.0, 0.0) };
                grad.fill(0.0);
                grad[0] = gx;
                grad[1] = gy;
            }
        }
        if best >= cutoff {
            grad.fill(0.0);
        }
        best
    }
}

/// Rolls out controls from x0 with the model (flat states).
pub fn rollout<M: Dynamics + ?Sized>(model: &M, x0: &[f64], controls: &[f64]) -> Vec<f64> {
    model.rollout(x0, controls)
}

/// The repair-sized problem of the benchmark: unicycle1 from (-2, 0, 0) to
/// (2, 0, 0) in K = 150 steps (15 s). The guess is 10 pieces of 15 steps with
/// jumps (0.1 to 0.2 m, up to 0.3 rad) between them, like a
/// discontinuity-bounded planner path; 10 static and 5 moving discs are placed
/// near it, each at least 0.02 m from every guess state at its time (so some
/// are inside the 0.03 m collision margin). Returns (field, states, controls,
/// start, goal).
pub fn repair_problem(seed: u64) -> (DiscField, Vec<f64>, Vec<f64>, [f64; 3], [f64; 3]) {
    let model = RobotKind::Unicycle1.model();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (start, goal) = ([-2.0, 0.0, 0.0], [2.0, 0.0, 0.0]);
    let (pieces, len) = (10, 15);
    let steps = pieces * len;
    let mut states = Vec::new();
    let mut controls = Vec::new();
    let mut x = start;
    for p in 0..pieces {
        if p > 0 {
            let jump = uniform(&mut rng, 0.1, 0.2);
            let dir = uniform(&mut rng, -3.1, 3.1);
            x[0] += jump * dir.cos();
            x[1] += jump * dir.sin();
            x[2] = angle::wrap(x[2] + uniform(&mut rng, -0.3, 0.3));
        }
        let heading = (goal[1] - x[1]).atan2(goal[0] - x[0]);
        let omega = (angle::diff(x[2], heading) / (len as f64 * 0.1)).clamp(-0.5, 0.5);
        let v = ((goal[0] - x[0]).hypot(goal[1] - x[1]) / ((pieces - p) * len) as f64 / 0.1).clamp(0.0, 0.5);
        let us = [v, omega].repeat(len);
        let piece = model.rollout(&x, &us);
        let keep = if p + 1 == pieces { len + 1 } else { len };
        states.extend_from_slice(&piece[..keep * 3]);
        controls.extend_from_slice(&us);
        x = [piece[len * 3], piece[len * 3 + 1], piece[len * 3 + 2]];
    }

    let robot_radius = 0.15;
    let clear = |disc: &MovingDisc| {
        (0..=steps).all(|k| {
            let c = disc.centre(k as f64 * 0.1);
            (states[k * 3] - c[0]).hypot(states[k * 3 + 1] - c[1]) - disc.radius - robot_radius >= 0.02
        })
    };
    let mut discs = Vec::new();
    while discs.len() < 10 {
        let k = 10 + index(&mut rng, steps - 20);
        let r = uniform(&mut rng, 0.15, 0.3);
        let side = if uniform(&mut rng, 0.0, 1.0) < 0.5 { 1.0 } else { -1.0 };
        let normal = states[k * 3 + 2] + side * std::f64::consts::FRAC_PI_2;
        let d = r + robot_radius + uniform(&mut rng, 0.0, 0.15);
        let disc = MovingDisc {
            start: [states[k * 3] + d * normal.cos(), states[k * 3 + 1] + d * normal.sin()],
            velocity: [0.0, 0.0],
            radius: r,
        };
        if clear(&disc) {
            discs.push(disc);
        }
    }
    while discs.len() < 15 {
        let k = 10 + index(&mut rng, steps - 20);
        let dir = uniform(&mut rng, -3.1, 3.1);
        let speed = uniform(&mut rng, 0.2, 0.4);
        let v = [speed * dir.cos(), speed * dir.sin()];
        let offset = uniform(&mut rng, 1.0, 2.5) * if uniform(&mut rng, 0.0, 1.0) < 0.5 { 1.0 } else { -1.0 };
        let crossing = k as f64 * 0.1 + offset;
        let disc = MovingDisc {
            start: [states[k * 3] - v[0] * crossing, states[k * 3 + 1] - v[1] * crossing],
            velocity: v,
            radius: 0.2,
        };
        if clear(&disc) {
            discs.push(disc);
        }
    }
    (DiscField { discs, robot_radius }, states, controls, start, goal)
}
