//! The `Planner` trait, the object-safe boundary the harness and the
//! command line use, and the problem it solves.

use rand_chacha::ChaCha8Rng;

use dynoflux_dynamics::Dynamics;
use dynoflux_scenario::Scenario;

use crate::context::Outcome;
use crate::library::MotionLibrary;
use crate::params::{ParamError, ParamValues};
use crate::termination::Termination;

/// One planning problem: a validated scenario (robot, world, start, goal,
/// goal tolerance) and the motion primitives to expand with. A planner sees
/// it through its [`PlanningContext`](crate::PlanningContext).
pub struct Problem<'a> {
    /// The scenario; the independent checker judges solutions against it.
    pub scenario: &'a Scenario,
    /// The robot model (the scenario's robot, Dynobench parameters).
    pub model: &'a dyn Dynamics,
    /// The primitives with their forward and reverse lookups.
    pub library: &'a MotionLibrary<'a>,
}

/// A kinodynamic planner for known dynamic environments.
///
/// Implemented by [`StrategyPlanner`](crate::StrategyPlanner) for every
/// [`Strategy`](crate::Strategy). `solve` is deterministic given the RNG's
/// seed, the parameters and an iteration-limited termination; every
/// solution in the outcome has passed `dynoflux_scenario::check` against
/// `problem.scenario` (an [`Outcome`] can only be made by a planning
/// context, from solutions it checked).
pub trait Planner: Send + Sync {
    /// Short name, as on the command line (`"st-db-rrt"`).
    fn name(&self) -> &'static str;

    /// The parameter values in use (declared specs, units and ranges included).
    fn params(&self) -> ParamValues;

    /// Changes one parameter by name (profiles, sweeps, the command line):
    /// an unknown name or a value outside the declared range is an error.
    fn set_param(&mut self, name: &str, value: f64) -> Result<(), ParamError>;

    /// Plans until `termination` holds; all randomness from `rng`.
    fn solve(&self, problem: &Problem<'_>, termination: &Termination, rng: &mut ChaCha8Rng) -> Outcome;
}
