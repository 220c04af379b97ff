//! The `Planner` trait and the problem it solves.

use rand_chacha::ChaCha8Rng;

use dynoflux_collision::World;
use dynoflux_dynamics::Dynamics;
use dynoflux_scenario::Scenario;

use crate::library::MotionLibrary;
use crate::outcome::Outcome;
use crate::params::{ParamError, ParamValues};
use crate::termination::Termination;

/// One planning problem: a validated scenario (robot, world, start, goal,
/// goal tolerance) and the motion primitives to expand with.
pub struct Problem<'a> {
    /// The scenario; the independent checker judges solutions against it.
    pub scenario: &'a Scenario,
    /// The robot model (the scenario's robot, Dynobench parameters).
    pub model: &'a dyn Dynamics,
    /// The primitives with their forward and reverse lookups.
    pub library: &'a MotionLibrary<'a>,
}

impl<'a> Problem<'a> {
    /// The collision world.
    pub fn world(&self) -> &'a World {
        self.scenario.world()
    }

    /// The start state (at `t = 0`).
    pub fn start(&self) -> &'a [f64] {
        self.scenario.start()
    }

    /// The goal state.
    pub fn goal(&self) -> &'a [f64] {
        self.scenario.goal()
    }

    /// Goal tolerance in the model distance `d_Q`.
    pub fn goal_tolerance(&self) -> f64 {
        self.scenario.goal_tolerance()
    }
}

/// A kinodynamic planner for known dynamic environments.
///
/// `solve` must be deterministic given the RNG's seed, the parameters and an
/// iteration-limited termination; every solution in the outcome has passed
/// `dynoflux_scenario::check` against `problem.scenario`.
pub trait Planner: Send + Sync {
    /// Short name, as on the command line (`"st-db-rrt"`).
    fn name(&self) -> &'static str;

    /// The parameter values in use (declared specs, units and ranges included).
    fn params(&self) -> &ParamValues;

    /// Changes one parameter.
    fn set_param(&mut self, name: &str, value: f64) -> Result<(), ParamError>;

    /// Plans until `termination` holds; all randomness from `rng`.
    fn solve(&self, problem: &Problem<'_>, termination: &Termination, rng: &mut ChaCha8Rng) -> Outcome;
}
