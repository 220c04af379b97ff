//! Pinned outcomes: each planner on the repository's test revolving door
//! (`tests/scenarios/revolving_door.toml`, 200 random primitives of seed 17)
//! with a fixed seed and iteration limit must give exactly the status, the
//! solution costs, a checksum of each solution's states and the counters
//! recorded from the code before the planners were restructured around a
//! shared planning context. A refactoring that keeps the behaviour keeps
//! these numbers; anything else (another random draw, another order of
//! candidates, another acceptance rule) changes at least one of them.
//!
//! Wall times (`found_at`, `search_time`, `optimization_time`) are the only
//! outputs not pinned.

use std::path::PathBuf;

use dynoflux_planners::{MotionLibrary, Outcome, Problem, Status, Termination, make_planner};
use dynoflux_primitives::generator::random::{RandomParams, generate_random_set};
use dynoflux_scenario::Scenario;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

/// What is pinned of one run.
#[derive(Debug, PartialEq)]
struct Pin {
    status: Status,
    /// Each solution's cost [s], in order of discovery (exact).
    costs: Vec<f64>,
    /// Each solution's sum of all state entries (to 1e-9).
    state_sums: Vec<f64>,
    /// iterations, forward nodes, reverse nodes, collision checks, primitive
    /// applications, rollouts, DDP calls, DDP iterations, checker rejections.
    counters: [u64; 9],
}

/// The only place that reads the outcome.
fn pin(out: &Outcome) -> Pin {
    let s = out.stats();
    Pin {
        status: out.status(),
        costs: out.solutions().iter().map(|s| s.cost()).collect(),
        state_sums: out.solutions().iter().map(|s| s.states().iter().sum()).collect(),
        counters: [
            s.iterations,
            s.forward_nodes,
            s.reverse_nodes,
            s.collision_checks,
            s.primitive_applications,
            s.rollouts,
            s.ddp_calls,
            s.ddp_iterations,
            s.checker_rejections,
        ],
    }
}

struct Case {
    planner: &'static str,
    params: &'static [(&'static str, f64)],
    seed: u64,
    iterations: u64,
    first_only: bool,
}

fn observe(case: &Case, sc: &Scenario, lib: &MotionLibrary<'_>) -> Pin {
    let mut planner = make_planner(case.planner).unwrap();
    for &(name, value) in case.params {
        planner.set_param(name, value).unwrap();
    }
    let mut termination = Termination::iterations(case.iterations);
    if case.first_only {
        termination = termination.or_first_solution();
    }
    let problem = Problem { scenario: sc, model: sc.model(), library: lib };
    let mut rng = ChaCha8Rng::seed_from_u64(case.seed);
    pin(&planner.solve(&problem, &termination, &mut rng))
}

fn check_all(cases: &[(Case, Pin)]) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/scenarios/revolving_door.toml");
    let sc = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let set = generate_random_set(sc.model(), &RandomParams::for_robot(sc.robot()), 17, 200).unwrap();
    let lib = MotionLibrary::new(set, sc.model()).unwrap();
    let mut wrong = Vec::new();
    for (case, expected) in cases {
        let got = observe(case, &sc, &lib);
        let sums_match = got.state_sums.len() == expected.state_sums.len()
            && got.state_sums.iter().zip(&expected.state_sums).all(|(a, b)| (a - b).abs() <= 1e-9 * b.abs().max(1.0));
        let same = got.status == expected.status
            && got.costs == expected.costs
            && sums_match
            && got.counters == expected.counters;
        if !same {
            wrong.push(format!("{} seed {}:\n  expected {expected:?}\n  got      {got:?}", case.planner, case.seed));
        }
    }
    assert!(wrong.is_empty(), "outcomes differ from the pinned ones:\n{}", wrong.join("\n"));
}

const fn case(planner: &'static str, seed: u64, iterations: u64) -> Case {
    Case { planner, params: &[], seed, iterations, first_only: false }
}

#[test]
fn naive_db_rrt_outcomes_are_pinned() {
    check_all(&[
        (
            case("naive-db-rrt", 0, 2000),
            Pin {
                status: Status::Solved,
                costs: vec![13.8],
                state_sums: vec![468.0971620802616],
                counters: [14, 25, 27, 2905, 224, 0, 1, 23, 0],
            },
        ),
        (
            case("naive-db-rrt", 1, 2000),
            Pin {
                status: Status::Solved,
                costs: vec![22.3],
                state_sums: vec![624.2296266828773],
                counters: [94, 127, 144, 28756, 1762, 0, 1, 13, 0],
            },
        ),
    ]);
}

#[test]
fn st_db_rrt_outcomes_are_pinned() {
    const SMALL_BATCH: &[(&str, f64)] = &[("batch", 1200.0)];
    check_all(&[
        (
            Case { params: SMALL_BATCH, ..case("st-db-rrt", 0, 3000) },
            Pin {
                status: Status::Solved,
                costs: vec![14.200000000000001, 12.100000000000001, 10.3, 8.8, 7.5, 6.300000000000001],
                state_sums: vec![
                    491.1579378091831,
                    418.5886270787578,
                    342.87413079595666,
                    281.2567140344938,
                    235.9339777270699,
                    198.68057876838725,
                ],
                counters: [3000, 370, 295, 63223, 59377, 0, 7, 78, 1],
            },
        ),
        (
            Case { params: SMALL_BATCH, ..case("st-db-rrt", 3, 3000) },
            Pin {
                status: Status::Solved,
                costs: vec![12.4, 10.600000000000001, 9.1, 7.7, 6.5],
                state_sums: vec![
                    414.81591999067115,
                    354.47370066327693,
                    292.2235867172918,
                    242.15287233984384,
                    204.28851405620742,
                ],
                counters: [3000, 372, 381, 84170, 41172, 0, 6, 74, 1],
            },
        ),
        (
            Case { params: SMALL_BATCH, first_only: true, ..case("st-db-rrt", 0, 3000) },
            Pin {
                status: Status::Solved,
                costs: vec![14.200000000000001],
                state_sums: vec![491.1579378091831],
                counters: [1348, 370, 200, 43299, 5935, 0, 1, 8, 0],
            },
        ),
        (
            case("st-db-rrt", 1, 1000),
            Pin {
                status: Status::NoSolution,
                costs: vec![],
                state_sums: vec![],
                counters: [1000, 245, 97, 29119, 3762, 0, 0, 0, 0],
            },
        ),
    ]);
}

#[test]
fn kist_outcomes_are_pinned() {
    check_all(&[
        (
            case("kist", 0, 3000),
            Pin {
                status: Status::Solved,
                costs: vec![7.2, 6.4],
                state_sums: vec![231.87801799003174, 206.4567298209551],
                counters: [3000, 177, 156, 3978240, 110912, 28, 0, 0, 0],
            },
        ),
        (
            case("kist", 2, 3000),
            Pin {
                status: Status::Solved,
                costs: vec![7.2, 6.7],
                state_sums: vec![231.87801799003174, 210.5963200010831],
                counters: [3000, 131, 152, 3083644, 110241, 60, 0, 0, 0],
            },
        ),
        (
            Case { first_only: true, ..case("kist", 3, 3000) },
            Pin {
                status: Status::Solved,
                costs: vec![6.800000000000001],
                state_sums: vec![214.53410025611936],
                counters: [549, 202, 64, 319401, 6376, 16, 0, 0, 0],
            },
        ),
    ]);
}

#[test]
fn st_gbrrt_outcomes_are_pinned() {
    check_all(&[
        (
            case("st-gbrrt", 0, 3000),
            Pin {
                status: Status::Solved,
                costs: vec![9.5, 8.700000000000001],
                state_sums: vec![303.9536135576317, 267.21704518661636],
                counters: [3000, 734, 615, 275222, 38260, 3648, 0, 0, 0],
            },
        ),
        (
            case("st-gbrrt", 2, 3000),
            Pin {
                status: Status::Solved,
                costs: vec![9.5, 7.7, 7.1000000000000005],
                state_sums: vec![329.2321435199152, 264.0549536797726, 226.92140285050814],
                counters: [3000, 562, 427, 281455, 78037, 3288, 0, 0, 0],
            },
        ),
        (
            Case { first_only: true, ..case("st-gbrrt", 3, 3000) },
            Pin {
                status: Status::Solved,
                costs: vec![6.5],
                state_sums: vec![212.80000742969557],
                counters: [531, 231, 84, 45553, 1240, 1052, 0, 0, 0],
            },
        ),
    ]);
}
