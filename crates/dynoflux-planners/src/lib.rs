//! Kinodynamic planners for known dynamic environments, and the space-time
//! toolbox they share.
//!
//! The toolbox (planners.md section 2): space-time trees on the model's time
//! grid with time-consistent nearest neighbours (`tree`), the
//! pseudometric `(1 - lambda) d_Q + lambda |dt|`, conditional sampling with
//! progressive goal-region expansion (`sampler`), Expand / Connect with the
//! RAND, BEST and PROP policies (`expand`), and the DDP repair of
//! discontinuity-bounded paths followed by the independent checker
//! (`repair`), random action rollouts (`rollout`). Planners, behind the
//! [`Planner`] trait: Naive Db-RRT and ST-Db-RRT (discontinuity-bounded
//! search plus DDP repair), ST-GBRRT and KIST (feasible forward trees, no
//! optimisation); [`make_planner`] builds one by name.
//!
//! Units: seconds for times, the model's distance `d_Q` for `delta`;
//! node times are whole steps of the model's `dt` from the start at `t = 0`.
//! All randomness comes from the `ChaCha8Rng` passed to `solve`.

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
