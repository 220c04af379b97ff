//! Benchmark instances and their solutions as files, and the independent
//! checker that judges a solution against an instance.
//!
//! What goes in: scenario files (TOML, docs/scenario-format.md), trajectory
//! files (JSON, docs/trajectory-format.md), Dynobench problem and solution
//! YAML. What comes out: a validated [`Scenario`] (robot, start, goal,
//! tolerance, collision [`World`](dynoflux_collision::World)), a
//! [`Trajectory`], a [`CheckReport`], TOML text and SVG pictures.
//!
//! Module map:
//! - `spec`: [`ScenarioSpec`], the raw document (serde, unknown keys are
//!   errors), and its TOML writer ([`ScenarioSpec::to_toml_string`]).
//! - `scenario`: [`Scenario`], validation of a spec against the model and the world.
//! - `trajectory`: [`Trajectory`] files (load, atomic save, Dynobench solutions).
//! - `check`: [`check`], the independent checker (docs/trajectory-format.md).
//! - `bound`: [`bound::arrival_lower_bound`], a certified lower bound on the
//!   arrival time (and so on the cost) of every solution of an instance.
//! - `dynobench`: [`import_dynobench`], Dynobench problem YAML to a spec.
//! - `render`: [`render_svg`], one panel per time.
//! - `error`: [`InputError`] (alias [`ScenarioError`], ...): file, key, reason.
//!
//! Invariant: this crate uses only the dynamics models and the collision
//! world, never planner code, so that the checker is independent of what it checks.
//! Units: metres, seconds, radians; world frame x right, y up.
//!
//! ```
//! use dynoflux_scenario::Scenario;
//! let text = r#"
//! name = "doc/example"
//! description = "a wall in the middle"
//! robot = "unicycle1"
//! start = [1.0, 1.0, 0.0]
//! goal = [5.0, 1.0, 0.0]
//! [world]
//! min = [0.0, 0.0]
//! max = [6.0, 2.0]
//! [[obstacles]]
//! shape = { box = [0.2, 1.0] }
//! pose = [3.0, 1.5, 0.0]
//! "#;
//! let s = Scenario::from_toml_str(text, "example.toml").unwrap();
//! assert_eq!(s.goal_tolerance(), 0.3);
//! let e = Scenario::from_toml_str(&text.replace("[1.0, 1.0, 0.0]", "[1.0, 1.0]"), "example.toml").unwrap_err();
//! assert_eq!(e.key(), "start");
//! assert_eq!(e.to_string(), "example.toml:5:9: start: must have 3 entries for unicycle1 (x [m], y [m], theta [rad]), got 2");
//! ```

pub mod bound;
mod check;
mod dynobench;
mod error;
mod render;
mod scenario;
mod spec;
mod trajectory;
mod writer;

pub use bound::{ArrivalBound, BoundOptions, arrival_lower_bound};
pub use check::{
    BOUND_TOLERANCE, COST_TOLERANCE, CheckReport, DEFECT_TOLERANCE, DT_TOLERANCE, Measure, PENETRATION_TOLERANCE,
    START_TOLERANCE, SUBSTEPS, check,
};
pub use dynobench::{DEFAULT_IMPORT_GOAL_TOLERANCE, import_dynobench};
pub use error::{ErrorKind, ImportError, InputError, ScenarioError, TrajectoryError};
pub use render::{DEFAULT_RENDER_HORIZON, default_times, render_svg};
pub use scenario::{DEFAULT_GOAL_TOLERANCE, Scenario, fnv1a64_hex};
pub use spec::{
    AfterSpec, LinearSpec, MotionSpec, ObstacleSpec, RotateSpec, ScenarioSpec, ShapeSpec, SineSpec, WaypointsSpec,
    WorldSpec,
};
pub use trajectory::{Provenance, TRAJECTORY_FORMAT, Trajectory};
