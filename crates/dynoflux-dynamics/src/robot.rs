//! The four shipped robots by name.

use std::fmt;
use std::str::FromStr;

use crate::car::CarWithTrailer;
use crate::model::Dynamics;
use crate::rotor::PlanarRotor;
use crate::unicycle1::Unicycle1;
use crate::unicycle2::Unicycle2;

/// One of the four benchmark robots.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RobotKind {
    /// First-order unicycle, Dynobench `unicycle1_v0`.
    Unicycle1,
    /// Second-order unicycle, Dynobench `unicycle2_v0`.
    Unicycle2,
    /// Car with one trailer, Dynobench `car1_v0`.
    CarWithTrailer,
    /// Planar bi-rotor, Dynobench `quad2d_v0`.
    PlanarRotor,
}

/// The largest velocity of the robot's reference point `(x, y)` that the
/// model's bounds allow, in the world frame [m/s].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpeedLimit {
    /// `|(vx, vy)| <= v`: the speed in any direction.
    Euclidean(f64),
    /// `|vx| <= v` and `|vy| <= v` separately (so up to `v sqrt(2)` diagonally).
    PerAxis(f64),
}

impl SpeedLimit {
    /// The bound's value `v` [m/s].
    pub fn value(self) -> f64 {
        match self {
            SpeedLimit::Euclidean(v) | SpeedLimit::PerAxis(v) => v,
        }
    }
}

/// A robot name that is not one of the four.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown robot `{0}` (expected one of: unicycle1, unicycle2, car_with_trailer, planar_rotor)")]
pub struct UnknownRobot(pub String);

impl RobotKind {
    /// All four, in the paper's order.
    pub const ALL: [RobotKind; 4] = [Self::Unicycle1, Self::Unicycle2, Self::CarWithTrailer, Self::PlanarRotor];

    /// Our name, as used in scenario files and folder names (`"car_with_trailer"`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Unicycle1 => "unicycle1",
            Self::Unicycle2 => "unicycle2",
            Self::CarWithTrailer => "car_with_trailer",
            Self::PlanarRotor => "planar_rotor",
        }
    }

    /// Dynobench's model id (`"car1_v0"`).
    pub fn dynobench_id(self) -> &'static str {
        match self {
            Self::Unicycle1 => "unicycle1_v0",
            Self::Unicycle2 => "unicycle2_v0",
            Self::CarWithTrailer => "car1_v0",
            Self::PlanarRotor => "quad2d_v0",
        }
    }

    /// Looks a robot up by Dynobench's model id.
    pub fn from_dynobench_id(id: &str) -> Result<Self, UnknownRobot> {
        Self::ALL.into_iter().find(|k| k.dynobench_id() == id).ok_or_else(|| UnknownRobot(id.to_owned()))
    }

    /// How fast the reference point `(x, y)` can move under the model's
    /// bounds, read from the v0 model's own bounds: the unicycles' and the
    /// car's speed `v` (a control for unicycle1 and the car, a state for
    /// unicycle2) bounds `|(dx, dy) / dt|`; the rotor's velocity states bound
    /// `|dx / dt|` and `|dy / dt|` separately.
    ///
    /// ```
    /// use dynoflux_dynamics::{RobotKind, SpeedLimit};
    /// assert_eq!(RobotKind::Unicycle1.reference_speed_limit(), SpeedLimit::Euclidean(0.5));
    /// assert_eq!(RobotKind::PlanarRotor.reference_speed_limit(), SpeedLimit::PerAxis(4.0));
    /// ```
    pub fn reference_speed_limit(self) -> SpeedLimit {
        let m = self.model();
        let largest = |lo: &[f64], hi: &[f64], i: usize| lo[i].abs().max(hi[i].abs());
        match self {
            Self::Unicycle1 | Self::CarWithTrailer => {
                SpeedLimit::Euclidean(largest(m.control_lower(), m.control_upper(), 0))
            }
            Self::Unicycle2 => SpeedLimit::Euclidean(largest(m.state_lower(), m.state_upper(), 3)),
            Self::PlanarRotor => SpeedLimit::PerAxis(largest(m.state_lower(), m.state_upper(), 3).max(largest(
                m.state_lower(),
                m.state_upper(),
                4,
            ))),
        }
    }

    /// The model with Dynobench's v0 parameters.
    pub fn model(self) -> Box<dyn Dynamics> {
        match self {
            Self::Unicycle1 => Box::new(Unicycle1::default()),
            Self::Unicycle2 => Box::new(Unicycle2::default()),
            Self::CarWithTrailer => Box::new(CarWithTrailer::default()),
            Self::PlanarRotor => Box::new(PlanarRotor::default()),
        }
    }
}

impl fmt::Display for RobotKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for RobotKind {
    type Err = UnknownRobot;
    /// Accepts our names and Dynobench's ids.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL.into_iter().find(|k| k.name() == s || k.dynobench_id() == s).ok_or_else(|| UnknownRobot(s.to_owned()))
    }
}
