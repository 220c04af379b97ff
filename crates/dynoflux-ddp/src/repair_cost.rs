//! The repair cost of the planners' DDP repair: control regularisation,
//! time-dependent collision hinge, state-bound hinge, the car's hitch hinge
//! and the terminal goal cost.

// Index loops mirror the formulas (row i, column j, control a).
#![allow(clippy::needless_range_loop)]

use std::f64::consts::FRAC_PI_4;

use dynoflux_dynamics::{Dynamics, angle};

use crate::cost::{Cost, RunningDerivatives, TerminalDerivatives};
use crate::field::DistanceField;

/// Largest state dimension [`RepairCost`] supports (its collision gradient
/// lives on the stack).
pub const MAX_STATE: usize = 16;

/// Derivatives of the state terms with respect to the node's time `t` [s]
/// (only the collision term depends on it), added by
/// [`RepairCost::state_terms`]: gradient `lt`, Gauss-Newton Hessian `ltt` and
/// the mixed block `lxt[i] = d^2 l / (dx_i dt)` (`nx` used entries).
#[derive(Clone, Debug)]
pub(crate) struct TimeDerivatives {
    pub(crate) lt: f64,
    pub(crate) ltt: f64,
    pub(crate) lxt: [f64; MAX_STATE],
}

impl Default for TimeDerivatives {
    fn default() -> Self {
        Self { lt: 0.0, ltt: 0.0, lxt: [0.0; MAX_STATE] }
    }
}

/// The hinge on the angle between two SO(2) state components, e.g. the car's
/// hitch angle `wrap(theta0 - theta1)`.
#[derive(Clone, Debug, PartialEq)]
pub struct HitchPenalty {
    /// Index of the front angle (the car's heading `theta0`, index 2).
    pub front: usize,
    /// Index of the rear angle (the trailer's heading `theta1`, index 3).
    pub rear: usize,
    /// Limit [rad] on `|wrap(front - rear)|` (pi/4).
    pub limit: f64,
    /// The hinge starts this far [rad] inside the limit (0.05).
    pub margin: f64,
    /// Weight `w_h` of `0.5 * (w_h * excess)^2`, excess in rad (100).
    pub weight: f64,
}

/// Weights of [`RepairCost`]; [`CostWeights::for_model_id`] gives the per-robot
/// defaults of the planners' repair.
#[derive(Clone, Debug, PartialEq)]
pub struct CostWeights {
    /// `w_u` of `0.5 * ||w_u (u - u_ref)||^2` per node: 0.2 (unicycle1), 0.5
    /// (unicycle2, car, rotor).
    pub control: f64,
    /// `u_ref`, one entry per control: zero, or hover `[1, 1]` (normalised
    /// thrust) for the planar rotor.
    pub control_reference: Vec<f64>,
    /// `w_c` of `0.5 * (w_c * min(0, sd - margin))^2`, sd in m (100).
    pub collision: f64,
    /// Collision margin [m] (0.03): the hinge is active below this distance.
    pub collision_margin: f64,
    /// `w_b` of the state-bound hinge `0.5 * (w_b * violation)^2` (100).
    pub bounds: f64,
    /// The bound hinge starts this far inside each bound (0.05, in the
    /// component's units: m, m/s, rad/s).
    pub bounds_margin: f64,
    /// `w_g` of the terminal cost `0.5 * ||w_g (x_K - goal)||^2` on the
    /// manifold difference (200).
    pub goal: f64,
    /// The hitch hinge (the car with trailer only).
    pub hitch: Option<HitchPenalty>,
}

impl CostWeights {
    /// The defaults for a Dynobench model id (`"unicycle1_v0"`,
    /// `"unicycle2_v0"`, `"car1_v0"`, `"quad2d_v0"`).
    pub fn for_model_id(id: &str) -> Result<Self, RepairCostError> {
        let base = |control: f64, control_reference: Vec<f64>| Self {
            control,
            control_reference,
            collision: 100.0,
            collision_margin: 0.03,
            bounds: 100.0,
            bounds_margin: 0.05,
            goal: 200.0,
            hitch: None,
        };
        match id {
            "unicycle1_v0" => Ok(base(0.2, vec![0.0, 0.0])),
            "unicycle2_v0" => Ok(base(0.5, vec![0.0, 0.0])),
            "car1_v0" => Ok(Self {
                hitch: Some(HitchPenalty { front: 2, rear: 3, limit: FRAC_PI_4, margin: 0.05, weight: 100.0 }),
                ..base(0.5, vec![0.0, 0.0])
            }),
            "quad2d_v0" => Ok(base(0.5, vec![1.0, 1.0])),
            other => Err(RepairCostError::UnknownModel(other.to_owned())),
        }
    }
}

/// Invalid input to [`RepairCost`]'s constructors.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RepairCostError {
    /// No default weights for this model id.
    #[error(
        "no default repair weights for model `{0}` (known: unicycle1_v0, unicycle2_v0, car1_v0, quad2d_v0); use RepairCost::with_weights"
    )]
    UnknownModel(String),
    /// The goal does not have `nx` entries.
    #[error("goal has {got} entries, the model's state has {expected}")]
    GoalLength {
        /// The model's `nx`.
        expected: usize,
        /// `goal.len()`.
        got: usize,
    },
    /// A goal entry is not finite.
    #[error("goal entry {index} is not finite")]
    NonFiniteGoal {
        /// Component.
        index: usize,
    },
    /// The control reference does not have `nu` entries or is not finite.
    #[error("control_reference must have {expected} finite entries, got {got:?}")]
    ControlReference {
        /// The model's `nu`.
        expected: usize,
        /// The given reference.
        got: Vec<f64>,
    },
    /// A weight or margin is negative or not finite.
    #[error("weight `{name}` = {value} must be finite and non-negative")]
    InvalidWeight {
        /// Field name in `CostWeights`.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The position box is empty or not finite.
    #[error("position bounds [{min:?}, {max:?}] are not a finite, non-empty box")]
    PositionBounds {
        /// `[x_min, y_min]` [m].
        min: [f64; 2],
        /// `[x_max, y_max]` [m].
        max: [f64; 2],
    },
    /// A bounded state component's interval is narrower than twice the margin.
    #[error("state component {index}: bounds [{lower}, {upper}] are narrower than twice the margin {margin}")]
    BoundsTooNarrow {
        /// Component.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
        /// `bounds_margin`.
        margin: f64,
    },
    /// A hitch index is not a state component.
    #[error("hitch index {index} is out of range for nx = {nx}")]
    HitchIndex {
        /// The offending index.
        index: usize,
        /// The model's `nx`.
        nx: usize,
    },
    /// The model's state is larger than [`MAX_STATE`] (or position bounds
    /// were given for a state without two position components).
    #[error("state dimension {nx} is not supported (1..={max}, and >= 2 with position bounds)")]
    StateDimension {
        /// The model's `nx`.
        nx: usize,
        /// [`MAX_STATE`].
        max: usize,
    },
}

/// The repair cost of the planners' DDP repair, for one model, goal, world box
/// and (optional) collision field.
///
/// Running cost at node `k` (time `t_k`):
/// `0.5 ||w_u (u - u_ref)||^2 + collision(x_k, t_k) + bounds(x_k) + hitch(x_k)`;
/// terminal cost: `0.5 ||w_g (x_K - goal)||^2 + collision(x_K, t_K) + bounds(x_K)
/// + hitch(x_K)`, where
/// - `collision = 0.5 (w_c min(0, sd(x, t) - margin))^2` with the field's
///   signed distance `sd` [m] and its state gradient (Gauss-Newton Hessian
///   `w_c^2 grad grad^T`);
/// - `bounds = sum_i 0.5 (w_b v_i)^2` with `v_i` the amount [component units]
///   by which `x_i` leaves `[lower_i + margin, upper_i - margin]`; position
///   (components 0 and 1, the reference point) to the world box, the others
///   to the model's finite state bounds (unicycle2 and rotor velocities);
/// - `hitch = 0.5 (w_h e)^2` with `e` the excess [rad] of
///   `|wrap(theta0 - theta1)|` over `limit - margin` (car only).
#[derive(Clone)]
pub struct RepairCost<'a> {
    nx: usize,
    nu: usize,
    goal: Vec<f64>,
    angles: Vec<usize>,
    weights: CostWeights,
    field: Option<&'a dyn DistanceField>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl std::fmt::Debug for RepairCost<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RepairCost")
            .field("goal", &self.goal)
            .field("weights", &self.weights)
            .field("has_field", &self.field.is_some())
            .field("lower", &self.lower)
            .field("upper", &self.upper)
            .finish()
    }
}

impl<'a> RepairCost<'a> {
    /// The cost with the default weights for `model.id()`.
    ///
    /// `position_bounds` is the world box `[[x_min, y_min], [x_max, y_max]]`
    /// [m] for the reference point (`None`: unbounded); `field` gives the
    /// signed distance to the obstacles at each node's time (`None`: no
    /// obstacles). The node times come from the solver (`t0 + k * dt`).
    pub fn for_model(
        model: &dyn Dynamics,
        goal: &[f64],
        position_bounds: Option<[[f64; 2]; 2]>,
        field: Option<&'a dyn DistanceField>,
    ) -> Result<Self, RepairCostError> {
        Self::with_weights(model, goal, position_bounds, field, CostWeights::for_model_id(model.id())?)
    }

    /// The cost with explicit weights (see [`RepairCost::for_model`]).
    pub fn with_weights(
        model: &dyn Dynamics,
        goal: &[f64],
        position_bounds: Option<[[f64; 2]; 2]>,
        field: Option<&'a dyn DistanceField>,
        weights: CostWeights,
    ) -> Result<Self, RepairCostError> {
        let (nx, nu) = (model.nx(), model.nu());
        if nx == 0 || nx > MAX_STATE || (position_bounds.is_some() && nx < 2) {
            return Err(RepairCostError::StateDimension { nx, max: MAX_STATE });
        }
        if goal.len() != nx {
            return Err(RepairCostError::GoalLength { expected: nx, got: goal.len() });
        }
        if let Some(index) = goal.iter().position(|g| !g.is_finite()) {
            return Err(RepairCostError::NonFiniteGoal { index });
        }
        if weights.control_reference.len() != nu || weights.control_reference.iter().any(|v| !v.is_finite()) {
            return Err(RepairCostError::ControlReference { expected: nu, got: weights.control_reference.clone() });
        }
        let mut checks = vec![
            ("control", weights.control),
            ("collision", weights.collision),
            ("collision_margin", weights.collision_margin),
            ("bounds", weights.bounds),
            ("bounds_margin", weights.bounds_margin),
            ("goal", weights.goal),
        ];
        if let Some(h) = &weights.hitch {
            checks.extend([("hitch.limit", h.limit), ("hitch.margin", h.margin), ("hitch.weight", h.weight)]);
            for index in [h.front, h.rear] {
                if index >= nx {
                    return Err(RepairCostError::HitchIndex { index, nx });
                }
            }
        }
        for (name, value) in checks {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(RepairCostError::InvalidWeight { name, value });
            }
        }

        let mut lower = model.state_lower().to_vec();
        let mut upper = model.state_upper().to_vec();
        if let Some([min, max]) = position_bounds {
            let ok = (0..2).all(|i| min[i].is_finite() && max[i].is_finite() && min[i] < max[i]);
            if !ok {
                return Err(RepairCostError::PositionBounds { min, max });
            }
            lower[..2].copy_from_slice(&min);
            upper[..2].copy_from_slice(&max);
        }
        let margin = weights.bounds_margin;
        for index in 0..nx {
            let (lo, hi) = (lower[index], upper[index]);
            if lo.is_finite() && hi.is_finite() && hi - lo < 2.0 * margin {
                return Err(RepairCostError::BoundsTooNarrow { index, lower: lo, upper: hi, margin });
            }
            // Shrink the finite sides by the margin; infinite sides stay.
            lower[index] = lo + margin;
            upper[index] = hi - margin;
        }
        Ok(Self { nx, nu, goal: goal.to_vec(), angles: model.angle_indices().to_vec(), weights, field, lower, upper })
    }

    /// The weights in use.
    pub fn weights(&self) -> &CostWeights {
        &self.weights
    }

    /// The goal state.
    pub fn goal(&self) -> &[f64] {
        &self.goal
    }

    /// `(nx, nu)` of the model the cost was built for.
    pub(crate) fn dimensions(&self) -> (usize, usize) {
        (self.nx, self.nu)
    }

    /// The collision field, if any.
    pub(crate) fn field(&self) -> Option<&'a dyn DistanceField> {
        self.field
    }

    /// The largest amount [component units] by which `x` leaves the bounds
    /// the hinge protects (world box for the position, the model's finite
    /// state bounds), measured at the bounds themselves, not at the hinge's
    /// margin; zero when inside.
    pub(crate) fn bound_violation(&self, x: &[f64]) -> f64 {
        let m = self.weights.bounds_margin;
        (0..self.nx).map(|i| ((self.lower[i] - m) - x[i]).max(x[i] - (self.upper[i] + m)).max(0.0)).fold(0.0, f64::max)
    }

    /// The state terms shared by running and terminal nodes: collision at time
    /// `t`, state bounds and hitch. Adds state derivatives when `d` is given,
    /// and the collision term's derivatives with respect to `t` when `time`
    /// is given (the free-time solve, where a node's time is a variable).
    pub(crate) fn state_terms(
        &self,
        t: f64,
        x: &[f64],
        mut d: Option<(&mut [f64], &mut [f64])>,
        time: Option<&mut TimeDerivatives>,
    ) -> f64 {
        let nx = self.nx;
        let w = &self.weights;
        let mut cost = 0.0;

        if let Some(field) = self.field {
            let mut grad = [0.0; MAX_STATE];
            let grad = &mut grad[..nx];
            let sd = field.signed_distance(x, t, w.collision_margin, grad);
            if sd.is_nan() {
                return f64::NAN;
            }
            let r = sd - w.collision_margin;
            if r < 0.0 {
                let w2 = w.collision * w.collision;
                cost += 0.5 * w2 * r * r;
                if let Some((lx, lxx)) = d.as_mut() {
                    for i in 0..nx {
                        lx[i] += w2 * r * grad[i];
                        // Exactly symmetric: one product per pair.
                        for j in i..nx {
                            let v = w2 * grad[i] * grad[j];
                            lxx[i * nx + j] += v;
                            if j != i {
                                lxx[j * nx + i] += v;
                            }
                        }
                    }
                }
                if let Some(td) = time {
                    // The residual w_c r depends on t through sd(x, t):
                    // Gauss-Newton with the gradient (grad, rate).
                    let rate = field.distance_rate(x, t, w.collision_margin);
                    td.lt += w2 * r * rate;
                    td.ltt += w2 * rate * rate;
                    for i in 0..nx {
                        td.lxt[i] += w2 * grad[i] * rate;
                    }
                }
            }
        }

        let wb2 = w.bounds * w.bounds;
        for i in 0..nx {
            let v = (x[i] - self.lower[i]).min(0.0) + (x[i] - self.upper[i]).max(0.0);
            if v != 0.0 {
                cost += 0.5 * wb2 * v * v;
                if let Some((lx, lxx)) = d.as_mut() {
                    lx[i] += wb2 * v;
                    lxx[i * nx + i] += wb2;
                }
            }
        }

        if let Some(h) = &w.hitch {
            let a = angle::diff(x[h.rear], x[h.front]);
            let excess = a.abs() - (h.limit - h.margin);
            if excess > 0.0 {
                // r = sign(a) * excess has dr/da = 1; a = front - rear.
                let r = excess.copysign(a);
                let w2 = h.weight * h.weight;
                cost += 0.5 * w2 * r * r;
                if let Some((lx, lxx)) = d.as_mut() {
                    let (f, b) = (h.front, h.rear);
                    lx[f] += w2 * r;
                    lx[b] -= w2 * r;
                    lxx[f * nx + f] += w2;
                    lxx[b * nx + b] += w2;
                    lxx[f * nx + b] -= w2;
                    lxx[b * nx + f] -= w2;
                }
            }
        }
        cost
    }

    pub(crate) fn control_term(&self, u: &[f64], d: Option<(&mut [f64], &mut [f64])>) -> f64 {
        let w2 = self.weights.control * self.weights.control;
        let cost: f64 =
            u.iter().zip(&self.weights.control_reference).map(|(&ua, &ra)| 0.5 * w2 * (ua - ra) * (ua - ra)).sum();
        if let Some((lu, luu)) = d {
            for a in 0..self.nu {
                lu[a] += w2 * (u[a] - self.weights.control_reference[a]);
                luu[a * self.nu + a] += w2;
            }
        }
        cost
    }

    pub(crate) fn goal_term(&self, x: &[f64], d: Option<(&mut [f64], &mut [f64])>) -> f64 {
        let nx = self.nx;
        let w2 = self.weights.goal * self.weights.goal;
        let mut e = [0.0; MAX_STATE];
        for i in 0..nx {
            e[i] = x[i] - self.goal[i];
        }
        for &i in &self.angles {
            e[i] = angle::diff(self.goal[i], x[i]);
        }
        let cost = 0.5 * w2 * e[..nx].iter().map(|v| v * v).sum::<f64>();
        if let Some((lx, lxx)) = d {
            for i in 0..nx {
                lx[i] += w2 * e[i];
                lxx[i * nx + i] += w2;
            }
        }
        cost
    }
}

impl Cost for RepairCost<'_> {
    fn running(&self, _k: usize, t: f64, x: &[f64], u: &[f64]) -> f64 {
        self.control_term(u, None) + self.state_terms(t, x, None, None)
    }

    fn running_derivatives(&self, _k: usize, t: f64, x: &[f64], u: &[f64], d: &mut RunningDerivatives<'_>) -> f64 {
        self.control_term(u, Some((&mut *d.lu, &mut *d.luu)))
            + self.state_terms(t, x, Some((&mut *d.lx, &mut *d.lxx)), None)
    }

    fn terminal(&self, t: f64, x: &[f64]) -> f64 {
        self.goal_term(x, None) + self.state_terms(t, x, None, None)
    }

    fn terminal_derivatives(&self, t: f64, x: &[f64], d: &mut TerminalDerivatives<'_>) -> f64 {
        self.goal_term(x, Some((&mut *d.lx, &mut *d.lxx)))
            + self.state_terms(t, x, Some((&mut *d.lx, &mut *d.lxx)), None)
    }
}
