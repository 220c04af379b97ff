//! KIST and ST-GBRRT, the optimisation-free planners, on the small scenarios
//! of the repository's `tests/scenarios`, with iteration limits and fixed
//! seeds (no wall clock).

use std::path::PathBuf;

use dynoflux_planners::{
    Kist, MotionLibrary, Outcome, Planner, Problem, Status, StrategyPlanner, Termination, planner_names,
};
use dynoflux_primitives::generator::random::{RandomParams, generate_random_set};
use dynoflux_scenario::{Scenario, Trajectory, check};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

fn scenario(name: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/scenarios").join(format!("{name}.toml"));
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn library(sc: &Scenario, count: usize) -> MotionLibrary<'_> {
    let set = generate_random_set(sc.model(), &RandomParams::for_robot(sc.robot()), 17, count).unwrap();
    MotionLibrary::new(set, sc.model()).unwrap()
}

/// A planner with its default parameters, by name.
fn solve(name: &str, sc: &Scenario, lib: &MotionLibrary<'_>, seed: u64, t: &Termination) -> Outcome {
    let problem = Problem { scenario: sc, model: sc.model(), library: lib };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    dynoflux_planners::make_planner(name).unwrap().solve(&problem, t, &mut rng)
}

fn first_solution(
    planner: &dyn Planner,
    sc: &Scenario,
    lib: &MotionLibrary<'_>,
    seed: u64,
    iterations: u64,
) -> Outcome {
    let problem = Problem { scenario: sc, model: sc.model(), library: lib };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    planner.solve(&problem, &Termination::iterations(iterations).or_first_solution(), &mut rng)
}

/// Every reported solution passes the checker again from the outside, and
/// the planner's own check never refused a branch (feasible by construction).
fn assert_checked(sc: &Scenario, out: &Outcome) {
    let m = sc.model();
    assert_eq!(out.stats().checker_rejections, 0, "a feasible branch was refused by the checker");
    assert_eq!(out.stats().ddp_calls, 0);
    for s in out.solutions() {
        let traj = Trajectory::new(
            sc.robot(),
            s.states().chunks(m.nx()).map(<[f64]>::to_vec).collect(),
            s.controls().chunks(m.nu()).map(<[f64]>::to_vec).collect(),
        );
        let report = check(sc, &traj);
        assert!(report.is_valid(), "a reported solution fails the checker:\n{report}");
        assert!((s.cost() - traj.duration()).abs() < 1e-9);
    }
    for w in out.solutions().windows(2) {
        assert!(w[1].cost() < w[0].cost(), "solutions must improve");
    }
}

#[test]
fn the_registry_lists_the_papers_planners_then_ours() {
    assert_eq!(planner_names(), &["naive-db-rrt", "st-db-rrt", "st-gbrrt", "kist", "ist-db-rrt"]);
    for name in ["st-gbrrt", "kist"] {
        let p = dynoflux_planners::make_planner(name).unwrap();
        assert_eq!(p.name(), name);
        assert_eq!(p.params().get("delta"), Some(0.3));
    }
    assert_eq!(dynoflux_planners::make_planner("kist").unwrap().params().get("queue_size"), Some(500.0));
    // r_max = 0 means the robot's default: the paper's 0.3, or 1.0 for the rotor.
    assert_eq!(dynoflux_planners::make_planner("st-gbrrt").unwrap().params().get("r_max"), Some(0.0));
}

#[test]
fn both_planners_make_random_action_rollouts() {
    let sc = scenario("revolving_door");
    let lib = library(&sc, 200);
    for name in ["kist", "st-gbrrt"] {
        let out = solve(name, &sc, &lib, 6, &Termination::iterations(300));
        assert!(out.stats().rollouts > 0, "{name} made no random action rollout");
    }
}

fn solves_every_seed(name: &str, scenario_name: &str, iterations: u64) {
    let sc = scenario(scenario_name);
    let lib = library(&sc, 300);
    let planner = dynoflux_planners::make_planner(name).unwrap();
    let mut failed = Vec::new();
    for seed in 0..10 {
        let out = first_solution(planner.as_ref(), &sc, &lib, seed, iterations);
        assert_checked(&sc, &out);
        if out.status() != Status::Solved {
            failed.push(seed);
        }
    }
    assert!(failed.is_empty(), "{name} failed {scenario_name} with seeds {failed:?}");
}

#[test]
fn kist_solves_the_empty_world_with_every_seed() {
    solves_every_seed("kist", "empty", 3000);
}

#[test]
fn kist_solves_the_revolving_door_with_every_seed() {
    solves_every_seed("kist", "revolving_door", 3000);
}

#[test]
fn st_gbrrt_solves_the_empty_world_with_every_seed() {
    solves_every_seed("st-gbrrt", "empty", 3000);
}

#[test]
fn st_gbrrt_solves_the_revolving_door_with_every_seed() {
    solves_every_seed("st-gbrrt", "revolving_door", 3000);
}

#[test]
fn kist_waits_in_the_wait_room_on_most_seeds() {
    let sc = scenario("wait_room");
    let lib = library(&sc, 300);
    let mut planner = StrategyPlanner::<Kist>::default();
    // Smaller batches than the paper's b = 1200 let the time window reach the
    // gate's opening at 90 s within the test's iteration budget.
    planner.set_param("batch", 300.0).unwrap();
    let mut solved = 0;
    for seed in 0..10 {
        let out = first_solution(&planner, &sc, &lib, seed, 6000);
        assert_checked(&sc, &out);
        if let Some(best) = out.best() {
            assert!(best.cost() > 90.0, "the gate is closed until t = 90 s");
            solved += 1;
        }
    }
    assert!(solved >= 6, "KIST solved the wait room with only {solved} of 10 seeds");
}

#[test]
fn same_seed_same_outcome() {
    let sc = scenario("revolving_door");
    let lib = library(&sc, 200);
    for name in ["kist", "st-gbrrt"] {
        let t = Termination::iterations(600);
        let a = solve(name, &sc, &lib, 3, &t);
        let b = solve(name, &sc, &lib, 3, &t);
        assert_eq!(a.status(), b.status(), "{name}");
        assert_eq!(a.stats().iterations, b.stats().iterations, "{name}");
        assert_eq!(a.stats().forward_nodes, b.stats().forward_nodes, "{name}");
        assert_eq!(a.stats().reverse_nodes, b.stats().reverse_nodes, "{name}");
        assert_eq!(a.stats().collision_checks, b.stats().collision_checks, "{name}");
        assert_eq!(a.stats().rollouts, b.stats().rollouts, "{name}");
        let sa: Vec<_> = a.solutions().iter().map(|s| (s.states(), s.controls(), s.cost())).collect();
        let sb: Vec<_> = b.solutions().iter().map(|s| (s.states(), s.controls(), s.cost())).collect();
        assert_eq!(sa, sb, "{name}");
    }
}

/// The planar rotor from hover to hover 4 m to the right in an empty world.
/// ST-GBRRT's rotor radius `r_max` = 1.0 gives forward nodes a heuristic
/// (with the paper's 0.3 none ever got one and no seed solved this within
/// the same iterations).
#[test]
fn st_gbrrt_solves_the_rotor_empty_world_on_most_seeds() {
    let text = "name = \"test/rotor_empty\"\ndescription = \"An empty 7 m x 3 m world.\"\nrobot = \"planar_rotor\"\n\
                start = [1.0, 1.5, 0.0, 0.0, 0.0, 0.0]\ngoal = [5.0, 1.5, 0.0, 0.0, 0.0, 0.0]\n\n\
                [world]\nmin = [0.0, 0.0]\nmax = [7.0, 3.0]\n";
    let sc = Scenario::from_toml_str(text, "rotor_empty.toml").unwrap();
    let lib = library(&sc, 1000);
    let planner = dynoflux_planners::make_planner("st-gbrrt").unwrap();
    let mut solved = 0;
    for seed in 0..5 {
        let out = first_solution(planner.as_ref(), &sc, &lib, seed, 4000);
        assert_checked(&sc, &out);
        solved += usize::from(out.status() == Status::Solved);
    }
    assert!(solved >= 4, "ST-GBRRT solved the rotor's empty world with only {solved} of 5 seeds");
}
