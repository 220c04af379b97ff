//! Built-in test planners, for testing the harness without the real
//! planners. They exist in every build but the harness only offers them
//! when asked (`--test-planners` on the command line,
//! `ResolveOptions::test_planners` in code); their names start with
//! [`TEST_PREFIX`]. Each is a `Strategy` of the planners crate run by its
//! loop, so it uses only that crate's public API.
//!
//! - `test-forward`: waits a random 1 to 3 steps (neutral control), then
//!   drives with `speed` times the upper bound of the first control
//!   component (the other components neutral) until the goal is within
//!   tolerance, one step per iteration; offers the trajectory to the
//!   planning context and, if iterations remain, drives again without the
//!   wait for a second, cheaper solution. Solves straight-line problems
//!   (start heading at the goal).
//! - `test-none`: iterates until the termination condition holds, never
//!   solves (with a time limit only, it loops until the limit).
//! - `test-panic`: panics.
//! - `test-hang`: ignores its termination condition and sleeps forever (the
//!   harness must kill it).

use std::time::Duration;

use dynoflux_dynamics::random::index;
use dynoflux_planners::params::ParamSpec;
use dynoflux_planners::{Flow, Planner, PlanningContext, Refusal, Strategy, StrategyPlanner};
use rand_chacha::ChaCha8Rng;

/// The common prefix of the test planners' names.
pub const TEST_PREFIX: &str = "test-";

/// The test planners' names.
pub const TEST_PLANNER_NAMES: [&str; 4] = ["test-forward", "test-none", "test-panic", "test-hang"];

dynoflux_planners::parameters! {
    /// The parameter every test planner declares (used by `test-forward`).
    pub struct TestParams {
        /// Fraction of the first control component's upper bound used to drive (test-forward).
        speed: f64 = ParamSpec::new("1", 1.0, 0.1, 1.0),
    }
}

/// The test planner called `name`, if there is one.
pub fn make_test_planner(name: &str) -> Option<Box<dyn Planner>> {
    match name {
        "test-forward" => Some(Box::new(StrategyPlanner::<Forward>::default())),
        "test-none" => Some(Box::new(StrategyPlanner::<Never>::default())),
        "test-panic" => Some(Box::new(StrategyPlanner::<Panic>::default())),
        "test-hang" => Some(Box::new(StrategyPlanner::<Hang>::default())),
        _ => None,
    }
}

/// `test-forward`: one drive step per iteration (see the module docs).
struct Forward {
    speed: f64,
    /// Neutral steps left before driving.
    wait: usize,
    /// The current state.
    x: Vec<f64>,
    /// The controls of the current drive.
    controls: Vec<f64>,
    /// Steps taken over all drives (the "nodes" of this planner).
    steps: usize,
}

impl Strategy for Forward {
    const NAME: &'static str = "test-forward";
    type Params = TestParams;

    fn init(params: &TestParams, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) -> Result<Self, Refusal> {
        let wait = 1 + index(rng, 3);
        Ok(Forward { speed: params.speed, wait, x: ctx.start().to_vec(), controls: Vec::new(), steps: 0 })
    }

    fn search(&mut self, ctx: &mut PlanningContext<'_>, _rng: &mut ChaCha8Rng) -> Flow {
        let model = ctx.model();
        let mut drive = model.neutral_control().to_vec();
        drive[0] = self.speed * model.control_upper()[0];
        let u: &[f64] = if self.wait > 0 { model.neutral_control() } else { &drive };
        self.wait = self.wait.saturating_sub(1);
        let mut next = vec![0.0; model.nx()];
        model.step(&self.x, u, &mut next);
        ctx.stats_mut().collision_checks += 1;
        self.x = next;
        self.controls.extend_from_slice(u);
        self.steps += 1;
        if model.distance(&self.x, ctx.goal()) > ctx.goal_tolerance() {
            return Flow::Continue;
        }
        // At the goal: offer the drive; a second drive without the wait is cheaper.
        let first = ctx.solutions().is_empty();
        if ctx.accept(&self.controls).is_none() || !first {
            return Flow::Done;
        }
        self.x = ctx.start().to_vec();
        self.controls.clear();
        Flow::Continue
    }

    fn tree_sizes(&self) -> (usize, usize) {
        (self.steps, 0)
    }
}

/// `test-none`: iterates and never solves.
struct Never;

impl Strategy for Never {
    const NAME: &'static str = "test-none";
    type Params = TestParams;

    fn init(_: &TestParams, _: &mut PlanningContext<'_>, _: &mut ChaCha8Rng) -> Result<Self, Refusal> {
        Ok(Never)
    }

    fn search(&mut self, _: &mut PlanningContext<'_>, _: &mut ChaCha8Rng) -> Flow {
        Flow::Continue
    }
}

/// `test-panic`: panics when it starts.
struct Panic;

impl Strategy for Panic {
    const NAME: &'static str = "test-panic";
    type Params = TestParams;

    fn init(_: &TestParams, _: &mut PlanningContext<'_>, _: &mut ChaCha8Rng) -> Result<Self, Refusal> {
        panic!("test-panic: deliberate panic in solve")
    }

    fn search(&mut self, _: &mut PlanningContext<'_>, _: &mut ChaCha8Rng) -> Flow {
        Flow::Done
    }
}

/// `test-hang`: sleeps forever when it starts.
struct Hang;

impl Strategy for Hang {
    const NAME: &'static str = "test-hang";
    type Params = TestParams;

    fn init(_: &TestParams, _: &mut PlanningContext<'_>, _: &mut ChaCha8Rng) -> Result<Self, Refusal> {
        loop {
            std::thread::sleep(Duration::from_secs(1));
        }
    }

    fn search(&mut self, _: &mut PlanningContext<'_>, _: &mut ChaCha8Rng) -> Flow {
        Flow::Done
    }
}
