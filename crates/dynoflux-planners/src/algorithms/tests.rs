//! Checks of the algorithms' internals (their trees) on the small scenarios
//! of the repository's `tests/scenarios`, with iteration limits.

use std::path::PathBuf;

use dynoflux_dynamics::RobotKind;
use dynoflux_primitives::generator::random::{RandomParams, generate_random_set};
use dynoflux_scenario::Scenario;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

use super::ist_db_rrt::IstDbRrt;
use super::kist::Kist;
use super::st_db_rrt::StDbRrt;
use super::st_gbrrt::{StGbrrt, default_r_max};
use crate::context::Outcome;
use crate::library::MotionLibrary;
use crate::planner::{Planner, Problem};
use crate::strategy::StrategyPlanner;
use crate::termination::Termination;
use crate::toolbox::tree::{Edge, TreePair};

fn scenario(name: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/scenarios").join(format!("{name}.toml"));
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn library(sc: &Scenario, count: usize) -> MotionLibrary<'_> {
    let set = generate_random_set(sc.model(), &RandomParams::for_robot(sc.robot()), 17, count).unwrap();
    MotionLibrary::new(set, sc.model()).unwrap()
}

/// KIST or ST-GBRRT with its trees.
fn solve(name: &str, sc: &Scenario, lib: &MotionLibrary<'_>, seed: u64, t: &Termination) -> (Outcome, TreePair) {
    let problem = Problem { scenario: sc, model: sc.model(), library: lib };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let searched = "a valid problem is searched";
    match name {
        "kist" => {
            let (out, kist) = StrategyPlanner::<Kist>::default().run(&problem, t, &mut rng);
            let kist = kist.expect(searched);
            (out, kist.trees)
        }
        "st-gbrrt" => {
            let (out, gbrrt) = StrategyPlanner::<StGbrrt>::default().run(&problem, t, &mut rng);
            let gbrrt = gbrrt.expect(searched);
            (out, gbrrt.trees)
        }
        _ => unreachable!(),
    }
}

#[test]
fn forward_tree_edges_are_exact_rollouts() {
    let sc = scenario("revolving_door");
    let lib = library(&sc, 200);
    let m = sc.model();
    let (nx, nu, dt) = (m.nx(), m.nu(), m.dt());
    for name in ["kist", "st-gbrrt"] {
        let (out, trees) = solve(name, &sc, &lib, 5, &Termination::iterations(400));
        let fwd = &trees.forward;
        assert!(fwd.len() > 30, "{name}: only {} forward nodes", fwd.len());
        assert_eq!(out.stats().forward_nodes, fwd.len() as u64);
        for i in fwd.ids_from(1) {
            assert!(
                matches!(fwd.edge(i), Edge::Rollout { .. }),
                "{name}: forward node {i:?} has edge {:?}",
                fwd.edge(i)
            );
            let parent = fwd.parent(i).expect("non-root");
            let controls = fwd.rollout_controls(i).unwrap();
            let len = controls.len() / nu;
            let states = m.rollout(fwd.q(parent), controls);
            assert_eq!(&states[len * nx..], fwd.q(i), "{name}: node {i:?} does not replay exactly");
            assert_eq!(fwd.step(i), fwd.step(parent) + len as i64, "{name}: node {i:?} time");
            assert!(controls.chunks(nu).all(|u| m.control_violation(u) == 0.0));
            for (k, x) in states.chunks(nx).enumerate() {
                assert_eq!(m.state_violation(x), 0.0);
                let t = (fwd.step(parent) + k as i64) as f64 * dt;
                assert!(sc.world().is_free(m, x, t), "{name}: node {i:?} collides");
            }
        }
        assert!(out.stats().collision_checks > 0);
        assert!(trees.reverse.len() > 4, "{name}: the reverse tree did not grow");
    }
}

#[test]
fn the_heuristic_radius_defaults_per_robot() {
    assert_eq!(default_r_max(RobotKind::Unicycle1.model().as_ref()), 0.3);
    assert_eq!(default_r_max(RobotKind::PlanarRotor.model().as_ref()), 1.0);
    let planner = StrategyPlanner::<StGbrrt>::default();
    assert_eq!(planner.params().get("r_max"), Some(0.0), "0 stands for the robot's default");
}

/// After IST-Db-RRT's anytime phase, no node left in its trees is one that
/// can no longer improve on the best solution (forward: time plus the lower
/// bound to the goal reaches its arrival; reverse: a goal root after it,
/// since the goal roots added below a new solution may sit on its own
/// arrival step); without the pruning of existing nodes (`prune_trees = 0`)
/// many are.
#[test]
fn ist_db_rrt_trees_hold_only_nodes_that_can_improve() {
    let sc = scenario("empty");
    let lib = library(&sc, 300);
    let problem = Problem { scenario: &sc, model: sc.model(), library: &lib };
    let dt = sc.model().dt();
    let (mut hopeless_without, mut solved) = (0, 0);
    for prune in [1.0, 0.0] {
        let mut planner = StrategyPlanner::<IstDbRrt>::default();
        planner.set_param("prune_trees", prune).unwrap();
        for seed in 0..4 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let (out, ist) = planner.run(&problem, &Termination::iterations(15_000), &mut rng);
            let ist = ist.expect("a valid problem is searched");
            let Some(best) = out.best().map(|b| b.steps() as i64) else { continue };
            solved += 1;
            let (forward, reverse) = (&ist.search.trees.forward, &ist.search.trees.reverse);
            let hopeless = forward
                .ids_from(0)
                .filter(|&i| !ist.informed.can_improve(forward.q(i), forward.step(i), dt, best))
                .count()
                + reverse.ids_from(0).filter(|&i| reverse.root_step(i) > best).count();
            if prune == 1.0 {
                assert_eq!(hopeless, 0, "seed {seed}: {hopeless} nodes that cannot improve on {best} steps");
                assert!(!forward.is_empty() && !reverse.is_empty(), "seed {seed}: the trees are empty");
            } else {
                hopeless_without += hopeless;
            }
        }
    }
    assert!(solved >= 6, "solved {solved} of 8 runs");
    assert!(hopeless_without > 0, "without pruning the trees keep hopeless nodes (the check can fail)");
}

/// IST-Db-RRT's shortcuts act only after the first solution (which is the
/// same with and without them, so first-solution runs are unchanged), are
/// accepted on the rooms, and leave cheaper solutions on the same seeds and
/// iteration budget than the trees alone.
#[test]
fn ist_db_rrt_shortcuts_shorten_the_incumbent() {
    let (mut accepted, mut compared) = (0, 0);
    let (mut with, mut without) = (0.0, 0.0);
    for room in ["empty", "revolving_door"] {
        let sc = scenario(room);
        let lib = library(&sc, 300);
        let problem = Problem { scenario: &sc, model: sc.model(), library: &lib };
        for seed in 0..4 {
            let mut runs = Vec::new();
            for every in [0.0, 200.0] {
                let mut planner = StrategyPlanner::<IstDbRrt>::default();
                planner.set_param("shortcut_every", every).unwrap();
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let (out, ist) = planner.run(&problem, &Termination::iterations(15_000), &mut rng);
                let shortcuts = ist.expect("a valid problem is searched").shortcuts;
                if every == 0.0 {
                    assert_eq!(shortcuts, (0, 0), "{room}, seed {seed}: shortcuts made while turned off");
                }
                runs.push((out, shortcuts));
            }
            let [(off, _), (on, (_, ok))] = &runs[..] else { unreachable!() };
            let first = |o: &Outcome| o.solutions().first().map(|s| (s.steps(), s.controls().to_vec()));
            assert_eq!(first(off), first(on), "{room}, seed {seed}: the first solution depends on shortcuts");
            if let (Some(a), Some(b)) = (off.best(), on.best()) {
                compared += 1;
                (without, with) = (without + a.cost(), with + b.cost());
            }
            accepted += ok;
        }
    }
    assert!(compared >= 6, "only {compared} of 8 pairs solved");
    assert!(accepted > 0, "no shortcut was ever accepted");
    assert!(with < without, "shortcuts left a total best cost of {with} s against {without} s without them");
}

/// Where the certified bound does not lift the goal window above
/// ST-Db-RRT's (`T_lb <= t_lb(start, goal)`: the empty and revolving-door
/// rooms, whose bound sees no obstacle in the way), IST-Db-RRT's search is
/// ST-Db-RRT's until its first solution: the same solution after the same
/// number of iterations. In the wait room the bound (the gate opens at
/// 90 s) lifts the window far above the model's `t_lb`.
#[test]
fn ist_db_rrt_is_st_db_rrt_until_its_first_solution_where_the_bound_does_not_lift_the_window() {
    let first_solution = Termination::iterations(20_000).or_first_solution();
    let mut same = 0;
    for room in ["empty", "revolving_door"] {
        let sc = scenario(room);
        let lib = library(&sc, 300);
        let problem = Problem { scenario: &sc, model: sc.model(), library: &lib };
        for seed in 0..3 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let (ist_out, ist) = StrategyPlanner::<IstDbRrt>::default().run(&problem, &first_solution, &mut rng);
            let ist = ist.expect("a valid problem is searched");
            assert!(!ist.lifted, "{room}: the window was lifted (lower end {} s)", ist.window_lower);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let (st_out, _) = StrategyPlanner::<StDbRrt>::default().run(&problem, &first_solution, &mut rng);
            let first = |o: &Outcome| o.solutions().first().map(|s| (s.steps(), s.controls().to_vec()));
            assert_eq!(first(&ist_out), first(&st_out), "{room}, seed {seed}: the first solutions differ");
            assert_eq!(ist_out.stats().iterations, st_out.stats().iterations, "{room}, seed {seed}: iterations");
            same += usize::from(first(&ist_out).is_some());
        }
    }
    assert!(same >= 4, "only {same} of 6 runs solved, so the comparison says little");
    let sc = scenario("wait_room");
    let lib = library(&sc, 300);
    let problem = Problem { scenario: &sc, model: sc.model(), library: &lib };
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let (_, ist) = StrategyPlanner::<IstDbRrt>::default().run(&problem, &Termination::iterations(1), &mut rng);
    let ist = ist.expect("a valid problem is searched");
    let heuristic = sc.model().lower_bound_time(sc.start(), sc.goal());
    assert!(
        ist.lifted && ist.window_lower > heuristic + 50.0,
        "wait room: window at {} s, t_lb {heuristic} s",
        ist.window_lower
    );
}
