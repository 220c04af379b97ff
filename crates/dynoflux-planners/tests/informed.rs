//! IST-Db-RRT (the informed ST-Db-RRT) on the repository's own rooms in
//! tests/scenarios, with iteration limits and fixed seeds; and the
//! certified arrival-time bound against the solutions planners find.

use std::path::PathBuf;

use dynoflux_planners::{MotionLibrary, Outcome, Planner, Problem, Status, Termination, make_planner};
use dynoflux_primitives::generator::random::{RandomParams, generate_random_set};
use dynoflux_scenario::bound::{BoundOptions, arrival_lower_bound};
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

fn run(planner: &dyn Planner, sc: &Scenario, lib: &MotionLibrary<'_>, seed: u64, termination: &Termination) -> Outcome {
    let problem = Problem { scenario: sc, model: sc.model(), library: lib };
    planner.solve(&problem, termination, &mut ChaCha8Rng::seed_from_u64(seed))
}

fn assert_checked(sc: &Scenario, out: &Outcome) {
    let m = sc.model();
    for s in out.solutions() {
        let traj = Trajectory::new(
            sc.robot(),
            s.states().chunks(m.nx()).map(<[f64]>::to_vec).collect(),
            s.controls().chunks(m.nu()).map(<[f64]>::to_vec).collect(),
        );
        assert!(check(sc, &traj).is_valid(), "a reported solution fails the checker");
    }
}

#[test]
fn ist_db_rrt_solves_the_rooms_and_its_anytime_phase_improves() {
    let planner = make_planner("ist-db-rrt").unwrap();
    for room in ["empty", "revolving_door"] {
        let sc = scenario(room);
        let lib = library(&sc, 300);
        let bound = arrival_lower_bound(&sc, &BoundOptions::default()).t_lb;
        let mut solved = 0;
        let mut improved = 0;
        for seed in 0..4 {
            let out = run(planner.as_ref(), &sc, &lib, seed, &Termination::iterations(15_000));
            assert_checked(&sc, &out);
            if out.status() == Status::Solved {
                solved += 1;
                for s in out.solutions() {
                    assert!(s.cost() + 1e-9 >= bound, "{room}: cost {} below the certified bound {bound}", s.cost());
                }
                if out.solutions().len() > 1 {
                    improved += 1;
                }
            }
        }
        assert!(solved >= 3, "{room}: solved {solved} of 4");
        assert!(improved >= 1, "{room}: the anytime phase never improved a first solution");
    }
}

#[test]
fn ist_db_rrt_is_deterministic() {
    let sc = scenario("revolving_door");
    let lib = library(&sc, 300);
    let planner = make_planner("ist-db-rrt").unwrap();
    let a = run(planner.as_ref(), &sc, &lib, 3, &Termination::iterations(3000));
    let b = run(planner.as_ref(), &sc, &lib, 3, &Termination::iterations(3000));
    assert_eq!(a.status(), b.status());
    let costs = |o: &Outcome| o.solutions().iter().map(|s| s.cost()).collect::<Vec<_>>();
    assert_eq!(costs(&a), costs(&b));
    assert_eq!(a.stats().forward_nodes, b.stats().forward_nodes);
}

/// A bound that is too high would prune or delay real solutions: every
/// solution of every planner, on many seeds, arrives no earlier than it.
#[test]
fn no_planner_solution_arrives_before_the_certified_bound() {
    let mut checked = 0;
    for room in ["empty", "revolving_door", "wait_room"] {
        let sc = scenario(room);
        let lib = library(&sc, 300);
        let bound = arrival_lower_bound(&sc, &BoundOptions::default());
        for name in ["st-db-rrt", "kist", "st-gbrrt", "ist-db-rrt"] {
            let planner = make_planner(name).unwrap();
            for seed in 0..6 {
                let out = run(planner.as_ref(), &sc, &lib, seed, &Termination::iterations(3000));
                for s in out.solutions() {
                    assert!(
                        s.cost() + 1e-9 >= bound.t_lb,
                        "{room}, {name}, seed {seed}: a checked solution of {} s arrives before the bound {} s",
                        s.cost(),
                        bound.t_lb
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 20, "only {checked} solutions were compared with the bound");
}
