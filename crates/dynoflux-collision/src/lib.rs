//! Exact 2-D collision queries for robot footprints against static and moving
//! obstacles: "is the robot free at this state at this time?" and "how far,
//! and in which direction?" (the signed distance and its gradient with respect
//! to the state, for the DDP collision cost).
//!
//! Frames and units: world frame x right, y up, angles counter-clockwise from
//! +x; metres, seconds, radians. Everything is `f64`.
//!
//! Module grammar (parry's style: a folder per phase, a file per shape pair):
//! - `shape.rs`: [`Shape`] (box, circle, convex polygon) and its validation.
//! - `motion.rs`: [`Motion`] and [`After`], closed-form poses at any time,
//!   with the boundary conventions (hold / loop / pingpong, `t < 0`).
//! - `obstacle.rs`: [`Obstacle`] = shape + motion + precomputed local
//!   geometry + conservative swept boxes over time intervals.
//! - `aabb.rs`: [`Aabb`], the broad phase's box.
//! - `broad/`: `bvh.rs`, the static bounding-volume hierarchy.
//! - `narrow/`: one robot box against one obstacle in the obstacle's frame:
//!   `box_box.rs`, `box_polygon.rs`, `box_circle.rs`.
//! - `world.rs`: [`World`] (bounds + obstacles) and its queries, returning
//!   [`Proximity`] for distances.
//! - `point.rs`: point queries for point relaxations of the robot
//!   ([`Obstacle::point_signed_distance`], [`Obstacle::max_point_speed`]).
//!
//! The narrow phase is written here rather than called through parry2d-f64's
//! shape queries, for measured reasons (`benches/parry.rs`, numbers in
//! docs/results.md). Boolean test: a query's cost is mostly placing the
//! footprint and the broad phase, which any implementation needs; the exact
//! test itself costs about 75 ns per robot-obstacle pair here against about
//! 95 ns for parry's `intersection_test` on the same pair, so routing it
//! through parry would not make `World::is_free` faster, and for convex
//! polygons parry answers with GJK's tolerance where ours is exact. Signed
//! distance: ours (2.0 M/s) is within 15 % of parry's `contact` (2.3 M/s)
//! and also returns the gradient with respect to the state, which parry does
//! not. parry is therefore only a dev-dependency: the second, independent
//! reference in the tests, and the other side of the bench.
//!
//! ```
//! use dynoflux_collision::{Motion, Obstacle, Shape, World};
//! use dynoflux_dynamics::RobotKind;
//! let door = Obstacle::new(
//!     Shape::new_box([1.6, 0.15]).unwrap(),
//!     Motion::Rotate { pose: [5.0, 3.0, 0.0], pivot: [5.0, 3.0], omega: 0.4 },
//! )
//! .unwrap();
//! let world = World::new([0.0, 0.0], [10.0, 6.0], vec![door]).unwrap();
//! let robot = RobotKind::Unicycle1.model();
//! // Right where the door turns: blocked at t = 0, and a robot 0.5 m beside the pivot
//! // (clear of the bar when it lies flat) is hit once the door has turned a quarter.
//! assert!(!world.is_free(robot.as_ref(), &[5.0, 3.0, 0.0], 0.0));
//! assert!(world.is_free(robot.as_ref(), &[5.0, 3.5, 0.0], 0.0));
//! assert!(!world.is_free(robot.as_ref(), &[5.0, 3.5, 0.0], std::f64::consts::FRAC_PI_2 / 0.4));
//! ```

mod aabb;
mod broad;
mod motion;
mod narrow;
mod obstacle;
mod point;
mod shape;
mod world;

pub use aabb::Aabb;
pub use motion::{After, Motion, MotionError};
pub use obstacle::Obstacle;
pub use point::PlacedObstacle;
pub use shape::{CIRCLE_DRAW_POINTS, Shape, ShapeError};
pub use world::{Proximity, World, WorldError};
