//! The four Dynobench robot models, exact to Dynobench's definitions.
//!
//! Every model implements [`Dynamics`]: one explicit Euler step with a fixed
//! `dt` (angles wrapped into `[-pi, pi)`), analytic Jacobians, the weighted
//! distance `d_Q`, the lower-bound time `t_lb`, invariance (how a canonical
//! motion primitive is moved to a state), uniform sampling from a caller's RNG
//! and the collision footprint (plain boxes; this crate knows nothing about
//! obstacles). The contract is Dynobench's model definitions; the replay tests check
//! it against Dynobench's own solution files (`tests/data/dynobench/`).
//!
//! Frames and units: world frame x right, y up, angles counter-clockwise from
//! +x; metres, seconds, radians.
//!
//! ```
//! use dynoflux_dynamics::{Dynamics, RobotKind};
//! let m = RobotKind::Unicycle1.model();
//! let mut x1 = [0.0; 3];
//! m.step(&[0.0, 0.0, 0.0], &[0.5, 0.0], &mut x1);
//! assert_eq!(x1, [0.05, 0.0, 0.0]);
//! ```

pub mod angle;
mod car;
pub mod footprint;
mod model;
pub mod random;
mod robot;
mod rotor;
mod unicycle1;
mod unicycle2;

pub use car::CarWithTrailer;
pub use footprint::{BoxPart, Footprint, MAX_NX};
pub use model::{Dynamics, Offset, box_violation};
pub use robot::{RobotKind, SpeedLimit, UnknownRobot};
pub use rotor::{GRAVITY, PlanarRotor};
pub use unicycle1::Unicycle1;
pub use unicycle2::Unicycle2;
