//! Solve, resample, polish, verify: [`repair_free_time`].

use std::time::{Duration, Instant};

use dynoflux_dynamics::Dynamics;

use crate::free_time::{FreeTimeError, FreeTimeOptions, FreeTimeSolution, resample_to_grid, solve_free_time};
use crate::repair_cost::RepairCost;
use crate::solution::{Solution, Termination};
use crate::solver::solve;

/// What [`repair_free_time`] produced.
#[derive(Clone, Debug, PartialEq)]
pub struct FreeTimeRepair {
    /// The shorter grid trajectory, or why the input should be kept.
    pub outcome: FreeTimeOutcome,
    /// The last round's free-time solve (the one the returned trajectory was
    /// resampled from, unless that round kept its input).
    pub free_time: FreeTimeSolution,
    /// Rounds run (free-time solves).
    pub rounds: usize,
    /// Fixed-time polishes run, over all rounds.
    pub polishes: usize,
    /// Iterations of all polishes.
    pub polish_iterations: usize,
    /// Wall time of the whole call (solve, resampling, polishes, checks).
    pub total_time: Duration,
}

/// The result of the pipeline for the caller.
#[derive(Clone, Debug, PartialEq)]
pub enum FreeTimeOutcome {
    /// A grid trajectory with fewer steps than the input that passed every
    /// test (see [`Rejection`]): the polish's [`Solution`] (its
    /// termination, counters and cost), with `states` replaced by the exact
    /// rollout of `controls` from `x0` and `max_gap` zero.
    Shortened(Solution),
    /// Nothing better was found: the caller keeps its input.
    Kept(KeepReason),
}

/// Why [`repair_free_time`] kept the input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KeepReason {
    /// The free-time solve diverged (non-finite cost of the warm start).
    FreeTimeDiverged,
    /// The free-time duration needs `grid_steps` steps, not fewer than the
    /// input's.
    NotShorter {
        /// `ceil(T / dt)`.
        grid_steps: usize,
        /// The input's `K`.
        input_steps: usize,
    },
    /// Every polished grid trajectory failed a test; this is the last one.
    PolishRejected {
        /// Steps of the last polished grid.
        steps: usize,
        /// The polish's termination.
        status: Termination,
        /// The failed test.
        rejection: Rejection,
    },
}

/// The first test a polished grid trajectory failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rejection {
    /// The polish left gaps above its `gap_tol` (state units).
    Gaps {
        /// The largest gap.
        max_gap: f64,
    },
    /// A rolled-out state is not finite or leaves its bounds (world box,
    /// model bounds or the model's extra constraints such as the hitch).
    Bounds {
        /// Node index on the grid.
        node: usize,
    },
    /// A rolled-out state penetrates an obstacle at its grid time.
    Collision {
        /// Node index on the grid.
        node: usize,
        /// Its signed distance [m] (negative).
        distance: f64,
    },
    /// The last state is farther than `goal_tolerance` from the goal.
    GoalMissed {
        /// Its model distance `d_Q`.
        distance: f64,
    },
}

/// Shortens a grid trajectory: [`solve_free_time`] from it, resampling onto
/// `ceil(T / dt)` steps ([`resample_to_grid`]), a fixed-time polish with
/// `cost` and `options.polish`, and the checker's tests (crate docs,
/// "Free-time repair"); up to
/// `options.grid_attempts` grid sizes, each smaller than the input's `K`.
/// That is one round; while a round shortens the trajectory and its
/// free-time solve had a scale at `scale_min` (so the bound, not the
/// problem, stopped it), the next round starts from the shortened grid
/// trajectory, up to `options.rounds` rounds.
///
/// `states` (`(K + 1) * nx`) and `controls` (`K * nu`) are the input on the
/// grid from `t0` [s] (usually feasible; gaps are allowed). On
/// [`FreeTimeOutcome::Kept`] the caller keeps its input; the call never
/// returns a trajectory with as many steps as the input or one that fails a
/// check.
///
/// ```
/// use dynoflux_ddp::{FreeTimeOptions, FreeTimeOutcome, RepairCost, repair_free_time};
/// use dynoflux_dynamics::{Dynamics, RobotKind};
/// let model = RobotKind::Unicycle1.model();
/// let cost = RepairCost::for_model(model.as_ref(), &[1.0, 0.0, 0.0], None, None).unwrap();
/// // Already time-optimal: 1 m at the speed limit 0.5 m/s takes 20 steps.
/// let controls = [0.5, 0.0].repeat(20);
/// let states = model.rollout(&[0.0; 3], &controls);
/// let r = repair_free_time(model.as_ref(), &cost, &[0.0; 3], 0.0, &states, &controls, &FreeTimeOptions::default())
///     .unwrap();
/// assert!(matches!(r.outcome, FreeTimeOutcome::Kept(_)));
/// ```
pub fn repair_free_time<M: Dynamics + ?Sized>(
    model: &M,
    cost: &RepairCost<'_>,
    x0: &[f64],
    t0: f64,
    states: &[f64],
    controls: &[f64],
    options: &FreeTimeOptions,
) -> Result<FreeTimeRepair, FreeTimeError> {
    let start = Instant::now();
    options.validate()?;
    let mut shortened: Option<Solution> = None;
    let mut last_reason = KeepReason::FreeTimeDiverged;
    let mut counters = (0, 0, 0);
    let mut free_time = None;
    for _ in 0..options.rounds {
        let (xs, us) = shortened.as_ref().map_or((states, controls), |s| (&s.states[..], &s.controls[..]));
        let round = one_round(model, cost, x0, t0, xs, us, options)?;
        counters.0 += 1;
        counters.1 += round.polishes;
        counters.2 += round.polish_iterations;
        let bound_active = round.free.scales.iter().any(|&s| s <= options.scale_min);
        free_time = Some(round.free);
        match round.result {
            Ok(sol) => {
                shortened = Some(sol);
                if !bound_active {
                    break;
                }
            }
            Err(reason) => {
                last_reason = reason;
                break;
            }
        }
    }
    let outcome = match shortened {
        Some(sol) => FreeTimeOutcome::Shortened(sol),
        None => FreeTimeOutcome::Kept(last_reason),
    };
    Ok(FreeTimeRepair {
        outcome,
        free_time: free_time.expect("at least one round (validated)"),
        rounds: counters.0,
        polishes: counters.1,
        polish_iterations: counters.2,
        total_time: start.elapsed(),
    })
}

/// One round of [`repair_free_time`].
struct Round {
    free: FreeTimeSolution,
    result: Result<Solution, KeepReason>,
    polishes: usize,
    polish_iterations: usize,
}

fn one_round<M: Dynamics + ?Sized>(
    model: &M,
    cost: &RepairCost<'_>,
    x0: &[f64],
    t0: f64,
    states: &[f64],
    controls: &[f64],
    options: &FreeTimeOptions,
) -> Result<Round, FreeTimeError> {
    let free = solve_free_time(model, cost, x0, t0, states, controls, options)?;
    let mut round = Round { free, result: Err(KeepReason::FreeTimeDiverged), polishes: 0, polish_iterations: 0 };
    if round.free.status == Termination::Diverged {
        return Ok(round);
    }
    let input_steps = controls.len() / model.nu();
    let grid_steps = round.free.grid_steps(model.dt());
    round.result = Err(KeepReason::NotShorter { grid_steps, input_steps });
    let last = (grid_steps + options.grid_attempts).min(input_steps);
    for steps in grid_steps..last {
        let free = &round.free;
        let guess = resample_to_grid(model, &free.times, &free.states, &free.controls, steps)?;
        let mut sol = solve(model, cost, x0, t0, &guess.states, &guess.controls, &options.polish)?;
        round.polishes += 1;
        round.polish_iterations += sol.iterations;
        match verify(model, cost, x0, t0, &mut sol, options) {
            Ok(()) => {
                round.result = Ok(sol);
                break;
            }
            Err(rejection) => {
                round.result = Err(KeepReason::PolishRejected { steps, status: sol.status, rejection });
            }
        }
    }
    Ok(round)
}

/// The checks of a polished trajectory; on success `sol.states` becomes the
/// exact rollout of `sol.controls` and `sol.max_gap` zero.
fn verify<M: Dynamics + ?Sized>(
    model: &M,
    cost: &RepairCost<'_>,
    x0: &[f64],
    t0: f64,
    sol: &mut Solution,
    options: &FreeTimeOptions,
) -> Result<(), Rejection> {
    let (nx, nu, dt) = (model.nx(), model.nu(), model.dt());
    if sol.max_gap > options.polish.gap_tol {
        return Err(Rejection::Gaps { max_gap: sol.max_gap });
    }
    let rolled = model.rollout(x0, &sol.controls);
    let steps = sol.controls.len() / nu;
    for (node, x) in rolled.chunks_exact(nx).enumerate() {
        let inside = x.iter().all(|v| v.is_finite())
            && model.state_violation(x) == 0.0
            && cost.bound_violation(x) == 0.0
            && (node == steps || model.control_violation(&sol.controls[node * nu..(node + 1) * nu]) == 0.0);
        if !inside {
            return Err(Rejection::Bounds { node });
        }
    }
    if let Some(field) = cost.field() {
        let mut grad = vec![0.0; nx];
        for (node, x) in rolled.chunks_exact(nx).enumerate() {
            grad.fill(0.0);
            let distance = field.signed_distance(x, t0 + node as f64 * dt, cost.weights().collision_margin, &mut grad);
            // NaN counts as a collision.
            if distance.is_nan() || distance < 0.0 {
                return Err(Rejection::Collision { node, distance });
            }
        }
    }
    let distance = model.distance(&rolled[steps * nx..], cost.goal());
    if distance.is_nan() || distance > options.goal_tolerance {
        return Err(Rejection::GoalMissed { distance });
    }
    sol.states = rolled;
    sol.max_gap = 0.0;
    Ok(())
}
