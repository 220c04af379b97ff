//! From tree branches to a repaired trajectory: assemble the
//! discontinuity-bounded guess on the time grid, repair it with the DDP
//! (time-dependent collision costs at each node's time), and time-scale
//! accepted solutions. The repaired controls are candidates: only
//! `PlanningContext::accept` (the independent checker) makes them solutions.

use std::time::Instant;

use dynoflux_collision::World;
use dynoflux_ddp::{DistanceField, RepairCost, SolverOptions};
use dynoflux_dynamics::Dynamics;

use crate::context::{CheckedSolution, PlanningContext};
use crate::library::MotionLibrary;
use crate::toolbox::expand::applied_states;
use crate::toolbox::tree::{Edge, NodeId, SpaceTimeTree, TreeDirection};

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

/// Appends the branch of `node` to `guess`, in forward time: for a forward
/// tree root -> `node` (the root's state first if `guess` is empty), for a
/// reverse tree the states after `node` down to its goal root. A primitive
/// edge's jump is interpolated between the parent and the motion: before
/// the motion in a forward tree, after it in a reverse tree.
pub(crate) fn push_branch(
    model: &dyn Dynamics,
    library: &MotionLibrary<'_>,
    tree: &SpaceTimeTree,
    node: NodeId,
    guess: &mut Guess,
) {
    let nx = model.nx();
    let forward = tree.direction() == TreeDirection::Forward;
    let mut ids = tree.branch(node);
    if forward {
        ids.reverse();
        if guess.states.is_empty() {
            guess.states.extend_from_slice(tree.q(ids[0]));
        }
    }
    for w in ids.windows(2) {
        let (earlier, later) = (w[0], w[1]);
        // The edge belongs to the child; a rollout starts at the earlier node.
        let child = if forward { later } else { earlier };
        let (states, controls, jump) = edge_motion(model, library, tree, child, tree.q(earlier));
        let (jump_before, jump_after) = if forward { (jump, 0) } else { (0, jump) };
        guess.push_interpolated(model, tree.q(earlier), &states[..nx], jump_before);
        guess.states.extend_from_slice(&states[nx..]);
        guess.controls.extend_from_slice(&controls);
        guess.push_interpolated(model, &states[states.len() - nx..], tree.q(later), jump_after);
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
    push_branch(model, library, forward, a, &mut g);
    let gap = reverse.step(b) - forward.step(a);
    g.push_interpolated(model, forward.q(a), reverse.q(b), gap.max(0) as usize);
    push_branch(model, library, reverse, b, &mut g);
    g
}

/// A shortcut of a grid trajectory (`states`, `(K + 1) * nx`; `controls`,
/// `K * nu`): its steps `i..j` are replaced by `m < j - i` steps
/// interpolated from state `i` to state `j` (neutral controls), and the rest
/// follows unchanged, `j - i - m` steps earlier. The guess is gapped where
/// the stretch and the shifted tail do not fit the dynamics or the moving
/// obstacles; [`repair`] closes the gaps.
pub(crate) fn shortcut_guess(
    model: &dyn Dynamics,
    states: &[f64],
    controls: &[f64],
    (i, j): (usize, usize),
    m: usize,
) -> Guess {
    let (nx, nu) = (model.nx(), model.nu());
    debug_assert!(i < j && m < j - i && (j + 1) * nx <= states.len());
    let mut g = Guess { states: states[..(i + 1) * nx].to_vec(), controls: controls[..i * nu].to_vec() };
    g.push_interpolated(model, &states[i * nx..(i + 1) * nx], &states[j * nx..(j + 1) * nx], m);
    g.states.extend_from_slice(&states[(j + 1) * nx..]);
    g.controls.extend_from_slice(&controls[j * nu..]);
    g
}

/// Repairs `guess` with the DDP (collision costs with the obstacles at each
/// node's time, at most `max_iter` iterations) and returns its controls,
/// not yet checked: hand them to [`PlanningContext::accept`]. Counts the
/// call, its iterations and its time.
pub(crate) fn repair(ctx: &mut PlanningContext<'_>, guess: &Guess, max_iter: usize) -> Option<Vec<f64>> {
    let t = Instant::now();
    let (model, scenario) = (ctx.model(), ctx.scenario());
    let field = WorldField { world: scenario.world(), model };
    let bounds = [scenario.world().min(), scenario.world().max()];
    let cost = RepairCost::for_model(model, scenario.goal(), Some(bounds), Some(&field)).ok()?;
    let options = SolverOptions { max_iter, ..SolverOptions::repair() };
    let result = dynoflux_ddp::solve(model, &cost, scenario.start(), 0.0, &guess.states, &guess.controls, &options);
    let stats = ctx.stats_mut();
    stats.ddp_calls += 1;
    stats.optimization_time += t.elapsed().as_secs_f64();
    let sol = result.ok()?;
    stats.ddp_iterations += sol.iterations as u64;
    Some(sol.controls)
}

/// Time-scaling of the best solution: resamples its states onto a grid of
/// `floor(0.9 K)` steps (the same path, traversed faster), repairs that
/// guess with the DDP (`ddp_max_iter` iterations) and offers the result to
/// the context; repeats from each accepted solution (at most `max_rounds`
/// repairs, none started after the run's time limit) and stops at the
/// first one that is not accepted. Returns the accepted solutions,
/// cheapest last.
///
/// A cheap stand-in for free-time trajectory optimisation (the per-step
/// time scaling of iDb-A*): the DDP's grid stays fixed within a solve, only
/// the number of steps changes between solves.
pub(crate) fn shorten(ctx: &mut PlanningContext<'_>, ddp_max_iter: usize, max_rounds: usize) -> Vec<CheckedSolution> {
    let model = ctx.model();
    let (nx, nu) = (model.nx(), model.nu());
    let mut out: Vec<CheckedSolution> = Vec::new();
    for _ in 0..max_rounds {
        if ctx.time_is_up() {
            break;
        }
        let Some(current) = ctx.best() else { break };
        let k = current.steps();
        let k_new = (0.9 * k as f64).floor() as usize;
        if k_new < 2 || k_new >= k {
            break;
        }
        let (states, controls) = (current.states(), current.controls());
        let mut guess = Guess::default();
        let mut buf = vec![0.0; nx];
        for j in 0..=k_new {
            let s = j as f64 * k as f64 / k_new as f64;
            let i = (s.floor() as usize).min(k - 1);
            let frac = s - i as f64;
            model.interpolate(&states[i * nx..(i + 1) * nx], &states[(i + 1) * nx..(i + 2) * nx], frac, &mut buf);
            guess.states.extend_from_slice(&buf);
            if j < k_new {
                guess.controls.extend_from_slice(&controls[i * nu..(i + 1) * nu]);
            }
        }
        match repair(ctx, &guess, ddp_max_iter).and_then(|c| ctx.accept(&c)) {
            Some(s) => out.push(s),
            None => break,
        }
    }
    out
}

/// Free-time repair of a feasible candidate (`controls` from the start, not
/// necessarily checked): per-step time scales as decision variables, the
/// collision cost at the scaled times, resampled onto the model's grid and
/// polished by the fixed-time DDP (`dynoflux_ddp::repair_free_time`, at most
/// `rounds` rounds). Returns the shorter grid trajectory's controls, not yet
/// checked (hand them to [`PlanningContext::accept`]); `None` when nothing
/// shorter was found. Counts one DDP call per round, the polish iterations
/// and the time.
pub(crate) fn free_time(ctx: &mut PlanningContext<'_>, controls: &[f64], rounds: usize) -> Option<Vec<f64>> {
    let t = Instant::now();
    let (model, scenario) = (ctx.model(), ctx.scenario());
    let field = WorldField { world: scenario.world(), model };
    let bounds = [scenario.world().min(), scenario.world().max()];
    let cost = RepairCost::for_model(model, scenario.goal(), Some(bounds), Some(&field)).ok()?;
    let options = dynoflux_ddp::FreeTimeOptions { goal_tolerance: ctx.goal_tolerance(), rounds, ..Default::default() };
    let states = model.rollout(scenario.start(), controls);
    let result = dynoflux_ddp::repair_free_time(model, &cost, scenario.start(), 0.0, &states, controls, &options);
    let stats = ctx.stats_mut();
    stats.optimization_time += t.elapsed().as_secs_f64();
    let result = result.ok()?;
    stats.ddp_calls += result.rounds as u64;
    stats.ddp_iterations += (result.free_time.iterations + result.polish_iterations) as u64;
    match result.outcome {
        dynoflux_ddp::FreeTimeOutcome::Shortened(s) => Some(s.controls),
        dynoflux_ddp::FreeTimeOutcome::Kept(_) => None,
    }
}

#[cfg(test)]
mod tests {
    use dynoflux_dynamics::RobotKind;

    use super::shortcut_guess;

    /// The shortcut keeps the prefix up to `i` and the tail from `j`, puts
    /// `m` steps between them that end exactly on state `j`, and has
    /// `j - i - m` fewer steps and controls.
    #[test]
    fn a_shortcut_guess_keeps_both_ends_and_drops_the_steps() {
        let model = RobotKind::Unicycle1.model();
        let (nx, nu) = (model.nx(), model.nu());
        let controls: Vec<f64> = (0..20).flat_map(|k| [0.3, 0.1 * (k as f64).sin()]).collect();
        let states = model.rollout(&[0.0, 0.0, 0.0], &controls);
        let (i, j, m) = (4, 15, 6);
        let g = shortcut_guess(model.as_ref(), &states, &controls, (i, j), m);
        assert_eq!(g.states.len(), states.len() - (j - i - m) * nx);
        assert_eq!(g.controls.len(), controls.len() - (j - i - m) * nu);
        assert_eq!(g.states[..(i + 1) * nx], states[..(i + 1) * nx]);
        let end = model.distance(&g.states[(i + m) * nx..(i + m + 1) * nx], &states[j * nx..(j + 1) * nx]);
        assert!(end < 1e-12, "the stretch ends {end} from state j");
        assert_eq!(g.states[(i + m + 1) * nx..], states[(j + 1) * nx..]);
        assert_eq!(g.controls[(i + m) * nu..], controls[j * nu..]);
        assert_eq!(g.controls[..i * nu], controls[..i * nu]);
    }
}
