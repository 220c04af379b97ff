//! Planners on the small scenarios of the repository's `tests/scenarios`
//! (not the benchmark suite), with iteration limits and fixed seeds.

use std::path::PathBuf;

use dynoflux_planners::{MotionLibrary, Outcome, Planner, Problem, Status, Termination, make_planner};
use dynoflux_primitives::generator::random::{RandomParams, generate_random_set};
use dynoflux_scenario::{Scenario, Trajectory, check};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

fn scenario(name: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/scenarios").join(format!("{name}.toml"));
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn run(planner: &dyn Planner, sc: &Scenario, lib: &MotionLibrary<'_>, seed: u64, iterations: u64) -> Outcome {
    let problem = Problem { scenario: sc, model: sc.model(), library: lib };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    planner.solve(&problem, &Termination::iterations(iterations).or_first_solution(), &mut rng)
}

fn library(sc: &Scenario, count: usize) -> MotionLibrary<'_> {
    let robot = sc.robot();
    let set = generate_random_set(sc.model(), &RandomParams::for_robot(robot), 17, count).unwrap();
    MotionLibrary::new(set, sc.model()).unwrap()
}

/// Random primitives without waiting or slow segments: every primitive moves
/// at full speed, like time-optimal ones. Waiting then needs detours, which
/// space-time planners can take and the naive planner's state-space duplicate
/// pruning forbids (the paper's Remark 1).
fn brisk_library(sc: &Scenario, count: usize) -> MotionLibrary<'_> {
    let robot = sc.robot();
    let params = RandomParams { p_wait: 0.0, p_slow: 0.0, p_partial: 0.0, ..RandomParams::for_robot(robot) };
    let set = generate_random_set(sc.model(), &params, 17, count).unwrap();
    MotionLibrary::new(set, sc.model()).unwrap()
}

/// Every reported solution passes the checker again from the outside.
fn assert_checked(sc: &Scenario, out: &Outcome) {
    let m = sc.model();
    for s in out.solutions() {
        let traj = Trajectory::new(
            sc.robot(),
            s.states().chunks(m.nx()).map(<[f64]>::to_vec).collect(),
            s.controls().chunks(m.nu()).map(<[f64]>::to_vec).collect(),
        );
        assert!(check(sc, &traj).is_valid(), "a reported solution fails the checker");
        assert!((s.cost() - traj.duration()).abs() < 1e-9);
    }
}

#[test]
fn st_db_rrt_solves_the_empty_world() {
    let sc = scenario("empty");
    let lib = library(&sc, 300);
    let planner = make_planner("st-db-rrt").unwrap();
    let mut solved = 0;
    for seed in 0..5 {
        // More than one batch (b = 12 000): the first window, up to 1.7 times
        // t_lb, is too tight for this library on some seeds.
        let out = run(planner.as_ref(), &sc, &lib, seed, 15000);
        assert_checked(&sc, &out);
        solved += (out.status() == Status::Solved) as usize;
    }
    assert_eq!(solved, 5);
}

/// Solves the test wait room (gate closed until t = 90 s) with seeds 0..10,
/// the brisk library and 6000 iterations; returns how many seeds succeeded.
fn wait_room_successes(name: &str) -> usize {
    let sc = scenario("wait_room");
    let lib = brisk_library(&sc, 300);
    let mut planner = make_planner(name).unwrap();
    if planner.params().specs().iter().any(|s| s.name == "batch") {
        // Smaller batches than the paper's b = 1200 let the time window reach
        // the gate's opening within the test's iteration budget.
        planner.set_param("batch", 300.0).unwrap();
    }
    let mut solved = 0;
    for seed in 0..10 {
        let out = run(planner.as_ref(), &sc, &lib, seed, 6000);
        assert_checked(&sc, &out);
        if let Some(best) = out.best() {
            assert!(best.cost() > 90.0, "{name}: the gate is closed until t = 90 s, cost {}", best.cost());
        }
        solved += (out.status() == Status::Solved) as usize;
    }
    solved
}

#[test]
fn st_db_rrt_waits_in_the_wait_room() {
    assert_eq!(wait_room_successes("st-db-rrt"), 10, "ST-Db-RRT must solve the wait room with every seed");
}

/// The paper's Remark 1: with duplicates pruned in state space, a state
/// visited early blocks the same state later, so the forward tree saturates
/// the room (about 1400 nodes here) before its branches are 90 s long.
#[test]
fn naive_db_rrt_fails_the_wait_room_on_most_seeds() {
    let solved = wait_room_successes("naive-db-rrt");
    assert!(solved <= 3, "Naive Db-RRT solved the wait room with {solved} of 10 seeds; Remark 1 predicts failure");
}

#[test]
fn same_seed_same_outcome() {
    let sc = scenario("revolving_door");
    let lib = library(&sc, 200);
    for name in ["st-db-rrt", "naive-db-rrt"] {
        let planner = make_planner(name).unwrap();
        let a = run(planner.as_ref(), &sc, &lib, 3, 400);
        let b = run(planner.as_ref(), &sc, &lib, 3, 400);
        assert_eq!(a.status(), b.status(), "{name}");
        assert_eq!(a.stats().iterations, b.stats().iterations, "{name}");
        assert_eq!(a.stats().forward_nodes, b.stats().forward_nodes, "{name}");
        assert_eq!(a.stats().reverse_nodes, b.stats().reverse_nodes, "{name}");
        assert_eq!(a.stats().collision_checks, b.stats().collision_checks, "{name}");
        let sa: Vec<_> = a.solutions().iter().map(|s| (s.states(), s.controls(), s.cost())).collect();
        let sb: Vec<_> = b.solutions().iter().map(|s| (s.states(), s.controls(), s.cost())).collect();
        assert_eq!(sa, sb, "{name}");
    }
}

#[test]
fn anytime_solutions_get_cheaper_and_all_pass_the_checker() {
    let sc = scenario("empty");
    let lib = library(&sc, 300);
    let planner = make_planner("st-db-rrt").unwrap();
    let problem = Problem { scenario: &sc, model: sc.model(), library: &lib };
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    // More than one batch (b = 12 000), as in `st_db_rrt_solves_the_empty_world`.
    let out = planner.solve(&problem, &Termination::iterations(15000), &mut rng);
    assert_eq!(out.status(), Status::Solved);
    assert_checked(&sc, &out);
    assert!(out.solutions().len() >= 2, "time-scaling should improve the first solution");
    for w in out.solutions().windows(2) {
        assert!(w[1].cost() < w[0].cost(), "costs must decrease: {} then {}", w[0].cost(), w[1].cost());
    }
    assert_eq!(out.trace().len(), out.solutions().len());
    // No solution beats the lower-bound time to the edge of the goal region
    // (tolerance 0.3 in d_Q is at most 0.6 s of driving at 0.5 m/s).
    assert!(out.best_cost().unwrap() >= sc.model().lower_bound_time(sc.start(), sc.goal()) - 0.6);
}

/// The horizon caps the goal window of every planner that has one: with the
/// wait room's gate closed until 90 s, a 60 s horizon leaves no reachable
/// arrival time (every goal root and sample lies before 60 s), while the
/// default 300 s solves the same seeds within the same iterations.
#[test]
fn the_space_time_planners_search_no_later_than_their_horizon() {
    let sc = scenario("wait_room");
    let lib = brisk_library(&sc, 300);
    for name in ["st-db-rrt", "kist", "st-gbrrt"] {
        let mut planner = make_planner(name).unwrap();
        planner.set_param("batch", 300.0).unwrap();
        let mut solved_with_default = 0;
        for seed in 0..3 {
            let out = run(planner.as_ref(), &sc, &lib, seed, 6000);
            solved_with_default += usize::from(out.status() == Status::Solved);
        }
        assert!(solved_with_default > 0, "{name}: no seed solved with the default horizon");
        planner.set_param("horizon", 60.0).unwrap();
        for seed in 0..3 {
            let out = run(planner.as_ref(), &sc, &lib, seed, 6000);
            assert_eq!(
                out.status(),
                Status::NoSolution,
                "{name}, seed {seed}: a solution arrived before the gate opened?"
            );
            assert_eq!(out.stats().iterations, 6000);
        }
    }
}
