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
mod library;
mod outcome;
mod params;
mod planner;
mod registry;
mod termination;
mod toolbox;

pub use algorithms::kist::Kist;
pub use algorithms::naive_db_rrt::NaiveDbRrt;
pub use algorithms::st_db_rrt::StDbRrt;
pub use algorithms::st_gbrrt::StGbrrt;
pub use library::MotionLibrary;
pub use outcome::{Outcome, Solution, Stats, Status};
pub use params::{ParamError, ParamSpec, ParamValues};
pub use planner::{Planner, Problem};
pub use registry::{UnknownPlanner, make_planner, planner_names};
pub use termination::Termination;
