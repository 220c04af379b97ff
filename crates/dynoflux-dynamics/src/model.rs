//! The dynamics-model trait that every other crate programs against.

use nalgebra::DMatrix;
use rand_core::Rng;

use crate::angle;
use crate::footprint::Footprint;

/// The offset that moves a canonical primitive to a place: values for the
/// model's invariant components (`Dynamics::offset_indices`), in that order.
///
/// For translation-invariant models these are `(dx, dy)` [m]; for the planar
/// rotor `(dx, dy, dvx, dvy)` [m, m, m/s, m/s], and applying it to the state at
/// step `k` of a primitive also adds `k * dt * (dvx, dvy)` to the position.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Offset {
    /// The offset values; only the first `len` are used.
    pub values: [f64; 4],
    /// Number of invariant components (2 or 4).
    pub len: usize,
}

/// A discrete-time robot model: state space, controls, bounds, one explicit
/// Euler step with a fixed `dt`, its Jacobians, the model distance `d_Q`, the
/// lower-bound time `t_lb`, invariance, sampling and the collision footprint.
///
/// States and controls are flat slices of length `nx()` and `nu()`; angle
/// components (`angle_indices()`) live in `[-pi, pi)` after a step. Units are
/// SI (m, s, rad) unless a model says otherwise. The trait is object safe:
/// planners hold a `&dyn Dynamics`.
pub trait Dynamics: Send + Sync {
    /// Model identifier, e.g. `"unicycle1_v0"` (Dynobench's name).
    fn id(&self) -> &str;
    /// State dimension.
    fn nx(&self) -> usize;
    /// Control dimension.
    fn nu(&self) -> usize;
    /// The fixed time step [s] of `step`.
    fn dt(&self) -> f64;
    /// Names of the state components, with units, in order.
    fn state_names(&self) -> &[&'static str];
    /// Names of the control components, with units, in order.
    fn control_names(&self) -> &[&'static str];
    /// Indices of the SO(2) components of the state.
    fn angle_indices(&self) -> &[usize];
    /// Lower control bounds.
    fn control_lower(&self) -> &[f64];
    /// Upper control bounds.
    fn control_upper(&self) -> &[f64];
    /// Lower state bounds (`-inf` where unbounded; the position is bounded by
    /// the world, not by the model).
    fn state_lower(&self) -> &[f64];
    /// Upper state bounds (`+inf` where unbounded).
    fn state_upper(&self) -> &[f64];
    /// The control used as initial guess and "do nothing" action (zero, or
    /// hover `[1, 1]` for the rotor).
    fn neutral_control(&self) -> &[f64];

    /// One explicit Euler step: `out = wrap(x + dt * f(x, u))`.
    fn step(&self, x: &[f64], u: &[f64], out: &mut [f64]);

    /// The Jacobians of `step` at `(x, u)`: `fx` (nx x nx) and `fu` (nx x nu).
    /// The wrap has derivative one, so these are the Jacobians of
    /// `x + dt * f(x, u)`. Both matrices must already have the right shape.
    fn step_jacobians(&self, x: &[f64], u: &[f64], fx: &mut DMatrix<f64>, fu: &mut DMatrix<f64>);

    /// The model's weighted distance `d_Q(a, b)` (symmetric, zero on equal
    /// states; angles on SO(2)). Units: a weighted mix of m, rad and m/s.
    fn distance(&self, a: &[f64], b: &[f64]) -> f64;

    /// Dynobench's lower-bound time [s] to go from `a` to `b`: never more than
    /// the duration of any feasible trajectory between them.
    fn lower_bound_time(&self, a: &[f64], b: &[f64]) -> f64;

    /// The collision footprint at `x`, in the world frame.
    fn footprint(&self, x: &[f64]) -> Footprint;

    /// Indices of the invariant components (position; the rotor adds its
    /// linear velocity).
    fn offset_indices(&self) -> &[usize];

    /// Draws a state uniformly: position in the given box [m] (reference
    /// point), angles in `[-pi, pi)`, velocities in their bounds (the car's
    /// trailer within the hitch limit of the car's heading).
    fn sample_state(&self, rng: &mut dyn Rng, position_lo: [f64; 2], position_hi: [f64; 2], out: &mut [f64]);

    /// Violation [rad] of model-specific state constraints beyond the boxes
    /// (the car's hitch angle `|wrap(theta0 - theta1)| <= pi/4`), zero when
    /// satisfied. Default: none.
    fn constraint_violation(&self, _x: &[f64]) -> f64 {
        0.0
    }

    /// Shifts `x`, the state at `k_dt = k * dt` [s] after the anchor of a
    /// primitive, by `offset` (see `Offset`). The default is a pure
    /// translation of the invariant components; models with velocity
    /// invariance override it.
    fn shift_state(&self, x: &mut [f64], offset: &Offset, _k_dt: f64) {
        for (i, &j) in self.offset_indices().iter().enumerate() {
            x[j] += offset.values[i];
        }
    }

    /// The offset that makes `shift_state(prim_state, offset, k_dt)` equal
    /// `anchor` on the invariant components. Forward application: `prim_state`
    /// is the primitive's first state and `k_dt = 0`; reverse application
    /// (matching the last state): `k_dt = n_steps * dt`.
    fn offset_to(&self, anchor: &[f64], prim_state: &[f64], k_dt: f64) -> Offset {
        let idx = self.offset_indices();
        let mut off = Offset { values: [0.0; 4], len: idx.len() };
        for (i, &j) in idx.iter().enumerate() {
            off.values[i] = anchor[j] - prim_state[j];
        }
        self.correct_offset(&mut off, k_dt);
        off
    }

    /// Hook for `offset_to`: adjusts a component-wise offset for the
    /// time-dependent part of `shift_state`. Default: nothing.
    fn correct_offset(&self, _offset: &mut Offset, _k_dt: f64) {}

    // ---- Provided helpers ------------------------------------------------

    /// Sets the invariant components to zero (the canonical form of a
    /// primitive's start).
    fn canonicalize(&self, x: &mut [f64]) {
        for &j in self.offset_indices() {
            x[j] = 0.0;
        }
    }

    /// `out = b - a` on the manifold: plain difference on real components,
    /// shortest signed difference on angles.
    fn state_difference(&self, a: &[f64], b: &[f64], out: &mut [f64]) {
        for i in 0..self.nx() {
            out[i] = b[i] - a[i];
        }
        for &i in self.angle_indices() {
            out[i] = angle::diff(a[i], b[i]);
        }
    }

    /// `out = x + dx` on the manifold (angles wrapped).
    fn integrate(&self, x: &[f64], dx: &[f64], out: &mut [f64]) {
        for i in 0..self.nx() {
            out[i] = x[i] + dx[i];
        }
        for &i in self.angle_indices() {
            out[i] = angle::wrap(out[i]);
        }
    }

    /// Interpolates at fraction `s` in `[0, 1]`: linear on real components,
    /// shortest arc on angles (wrapped).
    fn interpolate(&self, a: &[f64], b: &[f64], s: f64, out: &mut [f64]) {
        for i in 0..self.nx() {
            out[i] = a[i] + s * (b[i] - a[i]);
        }
        for &i in self.angle_indices() {
            out[i] = angle::wrap(a[i] + s * angle::diff(a[i], b[i]));
        }
    }

    /// Largest violation of the control box (0 when inside).
    fn control_violation(&self, u: &[f64]) -> f64 {
        box_violation(u, self.control_lower(), self.control_upper())
    }

    /// Largest violation of the state box (0 when inside), position excluded
    /// (its box is the world's), plus `constraint_violation`.
    fn state_violation(&self, x: &[f64]) -> f64 {
        box_violation(x, self.state_lower(), self.state_upper()).max(self.constraint_violation(x))
    }

    /// Clamps a control into its box.
    fn clamp_control(&self, u: &mut [f64]) {
        let (lo, hi) = (self.control_lower(), self.control_upper());
        for i in 0..self.nu() {
            u[i] = u[i].clamp(lo[i], hi[i]);
        }
    }

    /// Rolls `controls` (flat, `n * nu`) out from `x0`, returning the `n + 1`
    /// states flat (`(n + 1) * nx`).
    fn rollout(&self, x0: &[f64], controls: &[f64]) -> Vec<f64> {
        let (nx, nu) = (self.nx(), self.nu());
        let n = controls.len() / nu;
        let mut out = vec![0.0; (n + 1) * nx];
        out[..nx].copy_from_slice(&x0[..nx]);
        for k in 0..n {
            let (done, rest) = out.split_at_mut((k + 1) * nx);
            self.step(&done[k * nx..], &controls[k * nu..(k + 1) * nu], &mut rest[..nx]);
        }
        out
    }
}

/// Largest amount by which `v` leaves `[lo, hi]` component-wise (infinite for
/// a NaN component).
pub fn box_violation(v: &[f64], lo: &[f64], hi: &[f64]) -> f64 {
    v.iter()
        .zip(lo.iter().zip(hi))
        .map(|(&x, (&l, &h))| if x.is_nan() { f64::INFINITY } else { (l - x).max(x - h).max(0.0) })
        .fold(0.0, f64::max)
}
