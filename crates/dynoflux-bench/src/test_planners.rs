//! Built-in test planners, for testing the harness without the real
//! planners. They exist in every build but the harness only offers them
//! when asked (`--test-planners` on the command line,
//! `ResolveOptions::test_planners` in code); their names start with
//! [`TEST_PREFIX`].
//!
//! - `test-forward`: waits a random 1 to 3 steps (neutral control), then
//!   drives with `speed` times the upper bound of the first control
//!   component (the other components neutral) until the goal is within
//!   tolerance; checks the trajectory with the scenario checker and, if
//!   iterations remain, reports a second, cheaper solution without the wait.
//!   Solves straight-line problems (start heading at the goal).
//! - `test-none`: iterates until the termination condition holds, never
//!   solves (with a time limit only, it loops until the limit).
//! - `test-panic`: panics.
//! - `test-hang`: ignores its termination condition and sleeps forever (the
//!   harness must kill it).

use std::time::{Duration, Instant};

use dynoflux_dynamics::random::index;
use dynoflux_planners::{
    Outcome, ParamError, ParamSpec, ParamValues, Planner, Problem, Solution, Stats, Status, Termination,
};
use dynoflux_scenario::Trajectory;
use rand_chacha::ChaCha8Rng;

/// The common prefix of the test planners' names.
pub const TEST_PREFIX: &str = "test-";

/// The test planners' names.
pub const TEST_PLANNER_NAMES: [&str; 4] = ["test-forward", "test-none", "test-panic", "test-hang"];

/// The parameter every test planner declares (used by `test-forward`).
static SPECS: [ParamSpec; 1] = [ParamSpec {
    name: "speed",
    unit: "1",
    default: 1.0,
    min: 0.1,
    max: 1.0,
    integer: false,
    doc: "Fraction of the first control component's upper bound used to drive (test-forward).",
}];

/// Which behaviour a [`TestPlanner`] has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Behaviour {
    Forward,
    Never,
    Panic,
    Hang,
}

/// One of the built-in test planners (see the module docs).
#[derive(Clone, Debug)]
pub struct TestPlanner {
    name: &'static str,
    behaviour: Behaviour,
    params: ParamValues,
}

/// The test planner called `name`, if there is one.
pub fn make_test_planner(name: &str) -> Option<Box<dyn Planner>> {
    let (name, behaviour) = match name {
        "test-forward" => ("test-forward", Behaviour::Forward),
        "test-none" => ("test-none", Behaviour::Never),
        "test-panic" => ("test-panic", Behaviour::Panic),
        "test-hang" => ("test-hang", Behaviour::Hang),
        _ => return None,
    };
    Some(Box::new(TestPlanner { name, behaviour, params: ParamValues::defaults(name, &SPECS) }))
}

impl Planner for TestPlanner {
    fn name(&self) -> &'static str {
        self.name
    }

    fn params(&self) -> &ParamValues {
        &self.params
    }

    fn set_param(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        self.params.set(name, value)
    }

    fn solve(&self, problem: &Problem<'_>, termination: &Termination, rng: &mut ChaCha8Rng) -> Outcome {
        let started = Instant::now();
        match self.behaviour {
            Behaviour::Forward => self.forward(problem, termination, rng, started),
            Behaviour::Never => {
                let mut stats = Stats::default();
                while !termination.should_stop(started, stats.iterations, 0) {
                    stats.iterations += 1;
                }
                Outcome::empty(Status::NoSolution, stats)
            }
            Behaviour::Panic => panic!("test-panic: deliberate panic in solve"),
            Behaviour::Hang => loop {
                std::thread::sleep(Duration::from_secs(1));
            },
        }
    }
}

impl TestPlanner {
    fn forward(
        &self,
        problem: &Problem<'_>,
        termination: &Termination,
        rng: &mut ChaCha8Rng,
        started: Instant,
    ) -> Outcome {
        let model = problem.model;
        let scenario = problem.scenario;
        let mut stats = Stats::default();
        let mut solutions: Vec<Solution> = Vec::new();
        let mut trace = Vec::new();
        let first_wait = 1 + index(rng, 3);
        for wait in [first_wait, 0] {
            let Some((states, controls)) = self.drive(problem, wait, termination, started, &mut stats, solutions.len())
            else {
                break;
            };
            let nx = model.nx();
            let nu = model.nu();
            let traj = Trajectory::new(
                scenario.robot(),
                states.chunks(nx).map(<[f64]>::to_vec).collect(),
                controls.chunks(nu).map(<[f64]>::to_vec).collect(),
            );
            if !dynoflux_scenario::check(scenario, &traj).is_valid() {
                stats.checker_rejections += 1;
                break;
            }
            let found_at = started.elapsed().as_secs_f64();
            let cost = traj.cost;
            if solutions.last().is_some_and(|s| s.cost <= cost) {
                break;
            }
            trace.push((found_at, cost));
            solutions.push(Solution { states, controls, dt: model.dt(), cost, found_at });
        }
        stats.forward_nodes = stats.iterations;
        stats.search_time = started.elapsed().as_secs_f64();
        let status = if solutions.is_empty() { Status::NoSolution } else { Status::Solved };
        Outcome { status, solutions, trace, stats }
    }

    /// Rolls `wait` neutral steps, then drives forward until the goal is
    /// reached; one iteration per step. `None` if the limits end it first.
    fn drive(
        &self,
        problem: &Problem<'_>,
        wait: usize,
        termination: &Termination,
        started: Instant,
        stats: &mut Stats,
        found: usize,
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        let model = problem.model;
        let scenario = problem.scenario;
        let mut drive = model.neutral_control().to_vec();
        drive[0] = self.params.get("speed") * model.control_upper()[0];
        let mut x = scenario.start().to_vec();
        let mut states = x.clone();
        let mut controls = Vec::new();
        let mut next = vec![0.0; model.nx()];
        let mut k = 0;
        while model.distance(&x, scenario.goal()) > scenario.goal_tolerance() {
            if termination.should_stop(started, stats.iterations, found) {
                return None;
            }
            stats.iterations += 1;
            let u: &[f64] = if k < wait { model.neutral_control() } else { &drive };
            model.step(&x, u, &mut next);
            stats.collision_checks += 1;
            x.copy_from_slice(&next);
            states.extend_from_slice(&x);
            controls.extend_from_slice(u);
            k += 1;
        }
        Some((states, controls))
    }
}
