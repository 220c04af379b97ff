//! From two tree branches to a checked trajectory: assemble the
//! discontinuity-bounded guess on the time grid, repair it with the DDP
//! (time-dependent collision costs at each node's time) and keep it only if
//! the independent checker accepts it.

use std::time::Instant;

use dynoflux_collision::World;
use dynoflux_ddp::{DistanceField, RepairCost, SolverOptions};
use dynoflux_dynamics::Dynamics;
use dynoflux_scenario::{Scenario, Trajectory};

use crate::library::MotionLibrary;
use crate::outcome::{Solution, Stats};
use crate::termination::Termination;
use crate::toolbox::expand::applied_states;
use crate::toolbox::tree::{Edge, NodeId, SpaceTimeTree};

/// The collision world as the DDP's distance field: the signed distance of
/// the robot's footprint at `(x, t)` to the obstacles, with its gradient.
struct WorldField<'a> {
    /// Obstacles (bounds are a separate cost term).
    world: &'a World,
    /// The robot.
    model: &'a dyn Dynamics,
}

impl DistanceField for WorldField<'_> {
    fn signed_distance(&self, x: &[f64], t: f64, cutoff: f64, grad: &mut [f64]) -> f64 {
        let p = self.world.signed_distance(self.model, x, t, cutoff);
        let n = grad.len();
        grad.copy_from_slice(&p.gradient[..n]);
        p.distance
    }
}

/// A guess on the time grid: `(K + 1) * nx` states and `K * nu` controls,
/// state `k` at `k * dt`; it has gaps where the path jumps.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Guess {
    /// States, flat.
    pub(crate) states: Vec<f64>,
    /// Controls, flat.
    pub(crate) controls: Vec<f64>,
}

impl Guess {
    pub(crate) fn push_interpolated(&mut self, model: &dyn Dynamics, from: &[f64], to: &[f64], steps: usize) {
        let mut buf = vec![0.0; model.nx()];
        for j in 1..=steps {
            model.interpolate(from, to, j as f64 / steps as f64, &mut buf);
            self.states.extend_from_slice(&buf);
            self.controls.extend_from_slice(model.neutral_control());
        }
    }
}

/// The motion on the edge into `child`, in forward time: its states (the
/// first included, `(n + 1) * nx`), its controls (`n * nu`) and the jump in
/// steps that joins it to the parent node (before the motion in a forward
/// tree, after it in a reverse tree; 0 for rollouts). `motion_start` is the
/// state a rollout edge starts from: the parent in a forward tree, the child
/// in a reverse tree.
fn edge_motion(
    model: &dyn Dynamics,
    library: &MotionLibrary<'_>,
    tree: &SpaceTimeTree,
    child: NodeId,
    motion_start: &[f64],
) -> (Vec<f64>, Vec<f64>, usize) {
    match tree.edge(child) {
        Edge::Primitive { index, offset, jump_steps } => {
            let states = applied_states(model, library, *index, offset);
            let controls = library.set.primitives[*index as usize].controls().to_vec();
            (states, controls, *jump_steps as usize)
        }
        Edge::Rollout { .. } => {
            let controls = tree.rollout_controls(child).unwrap_or_default().to_vec();
            (model.rollout(motion_start, &controls), controls, 0)
        }
        Edge::Root => unreachable!("only roots have no parent"),
    }
}

/// Appends the forward branch root -> `node` of `tree` to `guess` (the root's
/// state first if `guess` is empty).
pub(crate) fn push_forward_branch(
    model: &dyn Dynamics,
    library: &MotionLibrary<'_>,
    tree: &SpaceTimeTree,
    node: NodeId,
    guess: &mut Guess,
) {
    let nx = model.nx();
    let mut ids = tree.branch(node);
    ids.reverse();
    if guess.states.is_empty() {
        guess.states.extend_from_slice(tree.q(ids[0]));
    }
    for w in ids.windows(2) {
        let (p, c) = (w[0], w[1]);
        let (states, controls, jump) = edge_motion(model, library, tree, c, tree.q(p));
        guess.push_interpolated(model, tree.q(p), &states[..nx], jump);
        guess.states.extend_from_slice(&states[nx..]);
        guess.controls.extend_from_slice(&controls);
    }
}

/// Appends the reverse branch `node` -> its goal root (the states after
/// `node`) to `guess`.
pub(crate) fn push_reverse_branch(
    model: &dyn Dynamics,
    library: &MotionLibrary<'_>,
    tree: &SpaceTimeTree,
    node: NodeId,
    guess: &mut Guess,
) {
    let nx = model.nx();
    let ids = tree.branch(node);
    for w in ids.windows(2) {
        let (c, p) = (w[0], w[1]);
        let (states, controls, jump) = edge_motion(model, library, tree, c, tree.q(c));
        guess.states.extend_from_slice(&states[nx..]);
        guess.controls.extend_from_slice(&controls);
        guess.push_interpolated(model, &states[states.len() - nx..], tree.q(p), jump);
    }
}

/// The guess forward branch `a` -> gap -> reverse branch `b`, where the gap
/// (`b.step - a.step` steps) is filled by interpolation.
pub(crate) fn assemble(
    model: &dyn Dynamics,
    library: &MotionLibrary<'_>,
    forward: &SpaceTimeTree,
    a: NodeId,
    reverse: &SpaceTimeTree,
    b: NodeId,
) -> Guess {
    let mut g = Guess::default();
    push_forward_branch(model, library, forward, a, &mut g);
    let gap = reverse.step(b) - forward.step(a);
    g.push_interpolated(model, forward.q(a), reverse.q(b), gap.max(0) as usize);
    push_reverse_branch(model, library, reverse, b, &mut g);
    g
}

/// Turns flat states/controls into a checked solution: the controls are
/// rolled out exactly from the start, the trajectory is cut at the first
/// state within the goal tolerance, and the independent checker must accept
/// it. `None` if it does not.
pub(crate) fn checked_solution(
    scenario: &Scenario,
    model: &dyn Dynamics,
    controls: &[f64],
    found_at: f64,
    stats: &mut Stats,
) -> Option<Solution> {
    let (nx, nu) = (model.nx(), model.nu());
    let states = model.rollout(scenario.start(), controls);
    let k_total = controls.len() / nu;
    let k_goal = (1..=k_total)
        .find(|&k| model.distance(&states[k * nx..(k + 1) * nx], scenario.goal()) <= scenario.goal_tolerance())?;
    let states = states[..(k_goal + 1) * nx].to_vec();
    let controls = controls[..k_goal * nu].to_vec();
    let traj = Trajectory::new(
        scenario.robot(),
        states.chunks(nx).map(<[f64]>::to_vec).collect(),
        controls.chunks(nu).map(<[f64]>::to_vec).collect(),
    );
    let report = dynoflux_scenario::check(scenario, &traj);
    if !report.is_valid() {
        stats.checker_rejections += 1;
        return None;
    }
    Some(Solution { cost: k_goal as f64 * model.dt(), dt: model.dt(), states, controls, found_at })
}

/// Repairs `guess` with the DDP and checks the result. Counts the call, its
/// iterations and its time in `stats`.
pub(crate) fn repair(
    scenario: &Scenario,
    model: &dyn Dynamics,
    guess: &Guess,
    max_iter: usize,
    started: Instant,
    stats: &mut Stats,
) -> Option<Solution> {
    let t = Instant::now();
    let field = WorldField { world: scenario.world(), model };
    let bounds = [scenario.world().min(), scenario.world().max()];
    let cost = RepairCost::for_model(model, scenario.goal(), Some(bounds), Some(&field)).ok()?;
    let options = SolverOptions { max_iter, ..SolverOptions::repair() };
    let result = dynoflux_ddp::solve(model, &cost, scenario.start(), 0.0, &guess.states, &guess.controls, &options);
    stats.ddp_calls += 1;
    stats.optimization_time += t.elapsed().as_secs_f64();
    let sol = result.ok()?;
    stats.ddp_iterations += sol.iterations as u64;
    checked_solution(scenario, model, &sol.controls, started.elapsed().as_secs_f64(), stats)
}

/// How much work the time-scaling of one solution may do.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ShortenBudget<'a> {
    /// DDP iterations per repair.
    pub(crate) ddp_max_iter: usize,
    /// Most repairs (rounds).
    pub(crate) max_rounds: usize,
    /// The run's termination: no round starts after its wall-clock limit.
    pub(crate) termination: &'a Termination,
}

/// Time-scaling of a checked solution: resamples its states onto a grid of
/// `floor(f * K)` steps (the same path, traversed faster), repairs that guess
/// with the DDP and keeps it if the checker accepts it. Tries `f = 0.9` and
/// continues from each success (at most `budget.max_rounds` repairs, none
/// started after the run's time limit), stopping at the first failure.
/// Returns the improved solutions, cheapest last.
///
/// This is a cheap stand-in for the free-time trajectory optimisation of
/// planners.md section 5: the DDP's grid stays fixed within a solve, only
/// the number of steps changes between solves.
pub(crate) fn shorten(
    scenario: &Scenario,
    model: &dyn Dynamics,
    solution: &Solution,
    budget: &ShortenBudget<'_>,
    started: Instant,
    stats: &mut Stats,
) -> Vec<Solution> {
    let (nx, nu) = (model.nx(), model.nu());
    let mut out: Vec<Solution> = Vec::new();
    for _ in 0..budget.max_rounds {
        if budget.termination.time_is_up(started) {
            break;
        }
        let current = out.last().unwrap_or(solution);
        let k = current.controls.len() / nu;
        let k_new = (0.9 * k as f64).floor() as usize;
        if k_new < 2 || k_new >= k {
            break;
        }
        let mut guess = Guess::default();
        let mut buf = vec![0.0; nx];
        for j in 0..=k_new {
            let s = j as f64 * k as f64 / k_new as f64;
            let i = (s.floor() as usize).min(k - 1);
            let frac = s - i as f64;
            model.interpolate(
                &current.states[i * nx..(i + 1) * nx],
                &current.states[(i + 1) * nx..(i + 2) * nx],
                frac,
                &mut buf,
            );
            guess.states.extend_from_slice(&buf);
            if j < k_new {
                guess.controls.extend_from_slice(&current.controls[i * nu..(i + 1) * nu]);
            }
        }
        match repair(scenario, model, &guess, budget.ddp_max_iter, started, stats) {
            Some(s) if s.cost < current.cost - 1e-9 => out.push(s),
            _ => break,
        }
    }
    out
}
