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
fn the_registry_lists_the_paper_order() {
    assert_eq!(planner_names(), &["naive-db-rrt", "st-db-rrt", "st-gbrrt", "kist"]);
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

// ---- Measurements for the report (ignored; not checks) ------------------
//
// `cargo test --release -p dynoflux-planners --test optimization_free -- --ignored --nocapture`
// Environment: `DYNOFLUX_PLANNERS` (default `kist,st-gbrrt`), `DYNOFLUX_SEEDS`,
// `DYNOFLUX_LIMIT` [s per run], `DYNOFLUX_PARAMS` (`name=value,...`; names a
// planner does not declare are skipped). Wall-clock limits appear only here.

fn env_or<T: std::str::FromStr>(key: &str, default: T) -> T {
    std::env::var(key).ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn env_planners() -> Vec<Box<dyn Planner>> {
    let names: String = env_or("DYNOFLUX_PLANNERS", "kist,st-gbrrt".to_owned());
    names
        .split(',')
        .map(|name| {
            let mut planner = dynoflux_planners::make_planner(name).unwrap();
            for kv in std::env::var("DYNOFLUX_PARAMS").unwrap_or_default().split(',').filter(|s| !s.is_empty()) {
                let (k, v) = kv.split_once('=').expect("name=value");
                if planner.params().specs().iter().any(|s| s.name == k) {
                    planner.set_param(k, v.parse().expect("a number")).unwrap();
                }
            }
            planner
        })
        .collect()
}

/// Runs `planner` on `sc` with seeds `0..seeds`, prints one line per run
/// and the summary (success rate, mean t_1, mean first cost).
fn measure(planner: &dyn Planner, label: &str, sc: &Scenario, lib: &MotionLibrary<'_>, seeds: u64, t: &Termination) {
    let name = planner.name();
    let (mut solved, mut t1, mut cost) = (0, 0.0, 0.0);
    for seed in 0..seeds {
        let problem = Problem { scenario: sc, model: sc.model(), library: lib };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let out = planner.solve(&problem, t, &mut rng);
        if name == "kist" || name == "st-gbrrt" {
            assert_checked(sc, &out);
        }
        let s = out.stats();
        println!(
            "  {name} {label} seed {seed}: {:?} it {} fwd {} rev {} checks {} rollouts {} t {:.2} s cost {:?}",
            out.status(),
            s.iterations,
            s.forward_nodes,
            s.reverse_nodes,
            s.collision_checks,
            s.rollouts,
            s.search_time + s.optimization_time,
            out.first_cost()
        );
        if let (Some(c), Some(t)) = (out.first_cost(), out.time_to_first()) {
            solved += 1;
            t1 += t;
            cost += c;
        }
    }
    let n = f64::from(solved.max(1));
    println!("{name} {label}: sr {solved}/{seeds}, mean t_1 {:.3} s, mean first cost {:.2} s", t1 / n, cost / n);
}

/// The small test scenarios with 300 generated primitives and iteration
/// limits (as in the checks above); `DYNOFLUX_MEASURE` =
/// `scenario:iterations:batch`, comma-separated.
#[test]
#[ignore]
fn measure_on_test_scenarios() {
    let spec: String =
        env_or("DYNOFLUX_MEASURE", "empty:3000:1200,revolving_door:3000:1200,wait_room:6000:300".to_owned());
    for item in spec.split(',') {
        let f: Vec<&str> = item.split(':').collect();
        let sc = scenario(f[0]);
        let lib = library(&sc, 300);
        let t = Termination::iterations(f[1].parse().unwrap()).or_first_solution();
        for mut planner in env_planners() {
            planner.set_param("batch", f[2].parse().unwrap()).unwrap();
            measure(planner.as_ref(), f[0], &sc, &lib, env_or("DYNOFLUX_SEEDS", 10), &t);
        }
    }
}

/// Empty 8 m x 6 m worlds for all four robots with the shipped primitive
/// files (`DYNOFLUX_ROBOTS` selects), up to `DYNOFLUX_LIMIT` s per run.
#[test]
#[ignore]
fn measure_empty_worlds_all_robots() {
    use dynoflux_dynamics::RobotKind;
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../primitives");
    let cases = [
        ("unicycle1", "[1.0, 1.0, 0.0]", "[7.0, 4.0, 1.57]"),
        ("unicycle2", "[1.0, 1.0, 0.0, 0.0, 0.0]", "[7.0, 4.0, 1.57, 0.0, 0.0]"),
        ("car_with_trailer", "[1.0, 1.0, 0.0, 0.0]", "[7.0, 4.0, 0.0, 0.0]"),
        ("planar_rotor", "[1.0, 3.0, 0.0, 0.0, 0.0, 0.0]", "[5.0, 3.0, 0.0, 0.0, 0.0, 0.0]"),
    ];
    let robots: String = env_or("DYNOFLUX_ROBOTS", "unicycle1,unicycle2,car_with_trailer,planar_rotor".to_owned());
    let t = Termination::time(std::time::Duration::from_secs(env_or("DYNOFLUX_LIMIT", 20))).or_first_solution();
    for (robot, start, goal) in cases.into_iter().filter(|c| robots.split(',').any(|r| r == c.0)) {
        let text = format!(
            "name = \"measure/{robot}_empty\"\ndescription = \"An empty 8 m x 6 m world.\"\nrobot = \"{robot}\"\n\
             start = {start}\ngoal = {goal}\n\n[world]\nmin = [0.0, 0.0]\nmax = [8.0, 6.0]\n"
        );
        let sc = Scenario::from_toml_str(&text, "measure.toml").unwrap();
        let kind: RobotKind = robot.parse().unwrap();
        let lib = MotionLibrary::load(&MotionLibrary::default_path(&root, kind), sc.model(), None).unwrap();
        for planner in env_planners() {
            measure(planner.as_ref(), &format!("{robot}/empty8x6"), &sc, &lib, env_or("DYNOFLUX_SEEDS", 5), &t);
        }
    }
}

/// Instances of the benchmark suite (`scenarios/<robot>/<name>.toml`,
/// `DYNOFLUX_SUITE` = `robot/name`, comma-separated) with the shipped
/// primitive files, up to `DYNOFLUX_LIMIT` s per run.
#[test]
#[ignore]
fn measure_on_suite() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let suite: String = env_or("DYNOFLUX_SUITE", "unicycle1/empty".to_owned());
    let t = Termination::time(std::time::Duration::from_secs(env_or("DYNOFLUX_LIMIT", 20))).or_first_solution();
    for instance in suite.split(',') {
        let path = root.join("scenarios").join(format!("{instance}.toml"));
        let sc = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let lib_path = MotionLibrary::default_path(&root.join("primitives"), sc.robot());
        let lib = MotionLibrary::load(&lib_path, sc.model(), None).unwrap();
        for planner in env_planners() {
            measure(planner.as_ref(), instance, &sc, &lib, env_or("DYNOFLUX_SEEDS", 3), &t);
        }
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
