//! One motion primitive: a feasible rollout of a model, stored in canonical form.

use dynoflux_dynamics::{Dynamics, angle};

use crate::error::PrimitiveError;

/// A motion primitive `m = (states, controls)`: `n` controls and the `n + 1`
/// states they produce from the first state under the model's `step`.
///
/// Stored flat: `states` holds `(n + 1) * nx` values (state `k` at
/// `k * nx..(k + 1) * nx`), `controls` holds `n * nu` values. State `k` is
/// reached at time `k * dt` [s] after the first. Shipped primitives are
/// canonical: `Dynamics::canonicalize` leaves their first state unchanged
/// (position 0; the planar rotor also has `vx = vy = 0`).
#[derive(Clone, Debug, PartialEq)]
pub struct Primitive {
    nx: usize,
    nu: usize,
    states: Vec<f64>,
    controls: Vec<f64>,
}

impl Primitive {
    /// A primitive from flat arrays; fails unless `states.len() = (n + 1) * nx`
    /// and `controls.len() = n * nu` for some `n >= 1`.
    pub fn new(nx: usize, nu: usize, states: Vec<f64>, controls: Vec<f64>) -> Result<Self, PrimitiveError> {
        let bad = || PrimitiveError::BadShape { states: states.len(), controls: controls.len(), nx, nu };
        if nx == 0 || nu == 0 || controls.is_empty() || !controls.len().is_multiple_of(nu) {
            return Err(bad());
        }
        let n = controls.len() / nu;
        if states.len() != (n + 1) * nx {
            return Err(bad());
        }
        Ok(Self { nx, nu, states, controls })
    }

    /// Rolls `controls` (flat, `n * nu`, `n >= 1`) out from `x0` with `model`.
    pub fn from_rollout(model: &dyn Dynamics, x0: &[f64], controls: Vec<f64>) -> Result<Self, PrimitiveError> {
        let states = model.rollout(x0, &controls);
        Self::new(model.nx(), model.nu(), states, controls)
    }

    /// Number of steps `n` (controls).
    pub fn n_steps(&self) -> usize {
        self.controls.len() / self.nu
    }

    /// Duration [s] `n * dt`.
    pub fn duration(&self, dt: f64) -> f64 {
        self.n_steps() as f64 * dt
    }

    /// State dimension.
    pub fn nx(&self) -> usize {
        self.nx
    }

    /// Control dimension.
    pub fn nu(&self) -> usize {
        self.nu
    }

    /// All states, flat (`(n + 1) * nx`).
    pub fn states(&self) -> &[f64] {
        &self.states
    }

    /// All controls, flat (`n * nu`).
    pub fn controls(&self) -> &[f64] {
        &self.controls
    }

    /// State `k` (`0..=n`), reached `k * dt` [s] after the first.
    pub fn state(&self, k: usize) -> &[f64] {
        &self.states[k * self.nx..(k + 1) * self.nx]
    }

    /// Control `k` (`0..n`), held from state `k` to state `k + 1`.
    pub fn control(&self, k: usize) -> &[f64] {
        &self.controls[k * self.nu..(k + 1) * self.nu]
    }

    /// The first state (canonical in a shipped set).
    pub fn first(&self) -> &[f64] {
        self.state(0)
    }

    /// The last state.
    pub fn last(&self) -> &[f64] {
        self.state(self.n_steps())
    }

    /// Largest component-wise gap between the stored states and a fresh
    /// rollout of the stored controls from the first state (angles compared
    /// on SO(2)); 0 for a primitive written by this crate's generators.
    pub fn replay_error(&self, model: &dyn Dynamics) -> f64 {
        let replay = model.rollout(self.first(), &self.controls);
        let angles = model.angle_indices();
        let mut worst: f64 = 0.0;
        for (a, b) in self.states.chunks_exact(self.nx).zip(replay.chunks_exact(self.nx)) {
            for i in 0..self.nx {
                let d = if angles.contains(&i) { angle::diff(a[i], b[i]) } else { b[i] - a[i] };
                worst = worst.max(if d.is_nan() { f64::INFINITY } else { d.abs() });
            }
        }
        worst
    }

    /// Largest absolute value of an invariant component of the first state
    /// (0 when the primitive is canonical).
    pub fn canonical_error(&self, model: &dyn Dynamics) -> f64 {
        model.offset_indices().iter().map(|&j| self.first()[j].abs()).fold(0.0, f64::max)
    }

    /// Largest violation of the model's state bounds (the car's hitch limit
    /// included) over all states, and of the control box over all controls.
    pub fn bound_violation(&self, model: &dyn Dynamics) -> f64 {
        let xs = self.states.chunks_exact(self.nx).map(|x| model.state_violation(x)).fold(0.0, f64::max);
        let us = self.controls.chunks_exact(self.nu).map(|u| model.control_violation(u)).fold(0.0, f64::max);
        xs.max(us)
    }
}
