//! The time-optimal generator (Dynoplan's method).
//!
//! One draw: a canonical start ([`canonical_start`]) and a goal drawn with
//! `Dynamics::sample_state` in the position box `[-goal_box, goal_box]^2`
//! (random angles and velocities; the car's trailer within the hitch limit).
//! The optimal-control problem is solved with `dynoflux-ddp` (its
//! `RepairCost` with the default weights of the model, no obstacles, no
//! position bounds) at each horizon of `horizons` in increasing order,
//! warm-started with the straight interpolation from start to goal and the
//! neutral control. The first horizon whose solution is feasible is kept:
//! the rollout of its controls (clamped into the box) from the start ends
//! within `goal_tolerance` of the goal in `d_Q` and never leaves the state
//! bounds (the hitch limit included). That trajectory is cut into
//! consecutive pieces of `min_piece..=max_piece` steps (at most
//! `max_pieces`; a tail shorter than `min_piece` is dropped), and each piece
//! is re-canonicalized (first state canonicalized, controls rolled out again,
//! so every piece is an exact rollout) and kept if it respects the bounds.
//! A draw whose problem has no feasible horizon gives no primitive.

use dynoflux_ddp::{RepairCost, SolverOptions, solve};
use dynoflux_dynamics::random::index;
use dynoflux_dynamics::{Dynamics, RobotKind};
use serde::{Deserialize, Serialize};

use crate::error::PrimitiveError;
use crate::generator::{Generator, canonical_start, draw_rng};
use crate::primitive::Primitive;
use crate::set::{Origin, PrimitiveSet};

/// Parameters of the time-optimal generator (recorded in the file header).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimeOptimalParams {
    /// Horizons [steps] tried in this order; the first feasible one is kept.
    pub horizons: Vec<u32>,
    /// Half-width [m] of the goal position box around the origin.
    pub goal_box: f64,
    /// Largest `d_Q` between the rollout's last state and the goal.
    pub goal_tolerance: f64,
    /// Shortest piece [steps].
    pub min_piece: u32,
    /// Longest piece [steps].
    pub max_piece: u32,
    /// Most pieces per trajectory.
    pub max_pieces: u32,
    /// DDP iteration limit per horizon.
    pub max_iter: u32,
    /// DDP stopping threshold on the expected cost reduction.
    pub th_stop: f64,
}

impl TimeOptimalParams {
    /// The defaults of the shipped sets. Unicycles and car: horizons 25, 50
    /// and 100 steps (2.5, 5, 10 s). Planar rotor (dt = 0.01): 50, 100 and
    /// 200 steps (0.5, 1, 2 s), the times a rotor needs for the same box.
    /// Pieces of 5 to 20 steps, at most 10 per trajectory; goal tolerance
    /// 0.05 in `d_Q`; 100 DDP iterations, `th_stop = 1e-6`.
    pub fn for_robot(robot: RobotKind) -> Self {
        let horizons = match robot {
            RobotKind::PlanarRotor => vec![50, 100, 200],
            _ => vec![25, 50, 100],
        };
        Self {
            horizons,
            goal_box: 1.0,
            goal_tolerance: 0.05,
            min_piece: 5,
            max_piece: 20,
            max_pieces: 10,
            max_iter: 100,
            th_stop: 1e-6,
        }
    }

    /// Checks the parameters.
    pub fn check(&self) -> Result<(), PrimitiveError> {
        let bad = |s: String| Err(PrimitiveError::BadParameters(s));
        if self.horizons.is_empty() || self.horizons.contains(&0) {
            return bad("horizons must be a non-empty list of positive step counts".into());
        }
        if self.min_piece == 0 || self.min_piece > self.max_piece || self.max_pieces == 0 {
            return bad(format!("need 1 <= min_piece <= max_piece and max_pieces >= 1, got {self:?}"));
        }
        let positive = |v: f64| v > 0.0 && v.is_finite();
        if !positive(self.goal_box) || !positive(self.goal_tolerance) {
            return bad("goal_box and goal_tolerance must be positive".into());
        }
        if self.max_iter == 0 || !(self.th_stop > 0.0 && self.th_stop.is_finite()) {
            return bad("max_iter must be positive and th_stop positive and finite".into());
        }
        Ok(())
    }
}

/// The outcome of one draw: the kept horizon (if any) and its pieces.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeOptimalDraw {
    /// The shortest feasible horizon [steps], `None` if none was feasible.
    pub horizon: Option<u32>,
    /// The canonical pieces, in trajectory order (piece index = position).
    pub pieces: Vec<Primitive>,
}

/// Solves draw `draw` under master seed `seed` and cuts it into pieces.
/// Deterministic in `(model, params, seed, draw)`.
pub fn time_optimal_draw(
    model: &dyn Dynamics,
    params: &TimeOptimalParams,
    seed: u64,
    draw: u32,
) -> Result<TimeOptimalDraw, PrimitiveError> {
    params.check()?;
    let (nx, nu) = (model.nx(), model.nu());
    let mut rng = draw_rng(seed, draw);
    let mut start = vec![0.0; nx];
    canonical_start(model, &mut rng, &mut start);
    let mut goal = vec![0.0; nx];
    let h = params.goal_box;
    model.sample_state(&mut rng, [-h, -h], [h, h], &mut goal);

    let cost = RepairCost::for_model(model, &goal, None, None)
        .map_err(|e| PrimitiveError::BadParameters(format!("ddp cost: {e}")))?;
    let options =
        SolverOptions { max_iter: params.max_iter as usize, th_stop: params.th_stop, ..SolverOptions::default() };
    let mut found = None;
    for &horizon in &params.horizons {
        let k = horizon as usize;
        let mut warm_states = vec![0.0; (k + 1) * nx];
        for i in 0..=k {
            model.interpolate(&start, &goal, i as f64 / k as f64, &mut warm_states[i * nx..(i + 1) * nx]);
        }
        let warm_controls: Vec<f64> = model.neutral_control().iter().copied().cycle().take(k * nu).collect();
        let sol = solve(model, &cost, &start, 0.0, &warm_states, &warm_controls, &options)
            .map_err(|e| PrimitiveError::BadParameters(format!("ddp: {e}")))?;
        let mut controls = sol.controls;
        for u in controls.chunks_exact_mut(nu) {
            model.clamp_control(u);
        }
        let states = model.rollout(&start, &controls);
        let end = &states[k * nx..];
        let feasible = model.distance(end, &goal) <= params.goal_tolerance
            && states.chunks_exact(nx).all(|x| model.state_violation(x) == 0.0);
        if feasible {
            found = Some((horizon, states, controls));
            break;
        }
    }
    let Some((horizon, states, controls)) = found else {
        return Ok(TimeOptimalDraw { horizon: None, pieces: Vec::new() });
    };

    let k = horizon as usize;
    let mut pieces = Vec::new();
    let mut at = 0;
    let (lo, hi) = (params.min_piece as usize, params.max_piece as usize);
    while pieces.len() < params.max_pieces as usize {
        let len = (lo + index(&mut rng, hi - lo + 1)).min(k - at);
        if len < lo {
            break;
        }
        let mut x0 = states[at * nx..(at + 1) * nx].to_vec();
        model.canonicalize(&mut x0);
        let piece = Primitive::from_rollout(model, &x0, controls[at * nu..(at + len) * nu].to_vec())?;
        if piece.bound_violation(model) == 0.0 {
            pieces.push(piece);
        }
        at += len;
    }
    Ok(TimeOptimalDraw { horizon: Some(horizon), pieces })
}

/// Collects the first `count` pieces of draws `0, 1, 2, ...` (in draw and
/// piece order) from `draws` (the outcomes of consecutive draws starting at
/// `first_draw`); returns whether `count` is reached.
pub fn collect_pieces(
    out: &mut Vec<(Origin, Primitive)>,
    first_draw: u32,
    draws: Vec<TimeOptimalDraw>,
    count: usize,
) -> bool {
    for (i, d) in draws.into_iter().enumerate() {
        for (piece, p) in d.pieces.into_iter().enumerate() {
            if out.len() == count {
                return true;
            }
            out.push((Origin { draw: first_draw + i as u32, piece: piece as u32 }, p));
        }
    }
    out.len() == count
}

/// The most draws tried for a set of `count` primitives before giving up.
pub fn draw_budget(count: usize) -> u32 {
    (100 * count + 100).min(u32::MAX as usize) as u32
}

/// Generates a whole time-optimal set on the calling thread: draws
/// `0, 1, 2, ...` until `count` pieces exist (taken in draw and piece order),
/// then spread ordering. `cargo xtask gen-primitives` computes the same draws
/// in parallel batches and gives the same file.
pub fn generate_time_optimal_set(
    model: &dyn Dynamics,
    params: &TimeOptimalParams,
    seed: u64,
    count: usize,
) -> Result<PrimitiveSet, PrimitiveError> {
    let mut drawn = Vec::with_capacity(count);
    let budget = draw_budget(count);
    let mut draw = 0;
    while drawn.len() < count {
        if draw >= budget {
            return Err(PrimitiveError::GenerationFailed { draw, attempts: budget });
        }
        let d = time_optimal_draw(model, params, seed, draw)?;
        collect_pieces(&mut drawn, draw, vec![d], count);
        draw += 1;
    }
    PrimitiveSet::assemble(model, Generator::TimeOptimal(params.clone()), seed, drawn)
}
