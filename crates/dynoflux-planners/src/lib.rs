//! Kinodynamic planners for known dynamic environments: Naive Db-RRT,
//! ST-Db-RRT, ST-GBRRT and KIST, behind the [`Planner`] trait
//! ([`make_planner`] builds one by name).
//!
//! The crate has three layers, one folder each:
//! - the API (this folder): the [`Problem`] and its [`Termination`], the
//!   [`PlanningContext`] a run works in, the [`Strategy`] trait and the one
//!   loop that drives every strategy ([`StrategyPlanner`]), the
//!   [`Outcome`] with its [`CheckedSolution`]s, [`Stats`] and [`Status`],
//!   typed parameters ([`params`], [`parameters!`]) and the registry;
//! - the toolbox (`toolbox/`, crate-internal): space-time trees with
//!   time-consistent nearest neighbours, conditional sampling in a growing
//!   time window, Expand / Connect with RAND and BEST, PROP and random
//!   action rollouts, the bidirectional Db-RRT round, DDP repair and
//!   time-scaling;
//! - the algorithms (`algorithms/`): one file per planner, its typed
//!   parameters and its strategy.
//!
//! Invariants: every solution in an [`Outcome`] has passed
//! `dynoflux_scenario::check` (a [`CheckedSolution`] can only be made by
//! [`PlanningContext::accept`], after the checker); all randomness comes
//! from the `ChaCha8Rng` passed to `solve`, so a run is determined by the
//! seed, the parameters and an iteration limit.
//!
//! Units: seconds for times, the model's distance `d_Q` for `delta`; node
//! times are whole steps of the model's `dt` from the start at `t = 0`;
//! states in the world frame (x right, y up, angles counter-clockwise).

mod algorithms;
mod context;
mod library;
pub mod params;
mod planner;
mod registry;
mod stats;
mod strategy;
mod termination;
mod toolbox;

pub use algorithms::kist::{Kist, KistParams};
pub use algorithms::naive_db_rrt::{NaiveDbRrt, NaiveDbRrtParams};
pub use algorithms::st_db_rrt::{StDbRrt, StDbRrtParams};
pub use algorithms::st_gbrrt::{StGbrrt, StGbrrtParams};
pub use context::{CheckedSolution, Outcome, PlanningContext, Refusal, Status};
pub use library::MotionLibrary;
pub use params::{ParamError, ParamSpec, ParamValues, Parameters};
pub use planner::{Planner, Problem};
pub use registry::{UnknownPlanner, make_planner, planner_names};
pub use stats::Stats;
pub use strategy::{Flow, Strategy, StrategyPlanner};
pub use termination::Termination;
