//! Obstacle motions: the pose of an obstacle as a closed-form function of time.
//!
//! Poses are `[x \[m\], y \[m\], angle \[rad\]]` of the shape frame in the world
//! frame; time `t` \[s\] starts at 0 when the robot is at its start. Angles are
//! returned as the formulas give them (not wrapped into `[-pi, pi)`).
//!
//! Boundary conventions (the contract of [`Motion::pose_at`]):
//! - `Waypoints`, before the first time (including any `t < 0`): the first pose.
//!   On a segment `[times[i], times[i+1]]` the pose is the linear blend of the
//!   two poses, angles blended as given (no wrap: a turn from 0 to 6 rad turns
//!   almost a full circle). At an interior waypoint time both segments agree.
//!   With `T = times[last] - times[0]`:
//!   - `Hold`: at and after the last time, the last pose.
//!   - `Loop`: for `t >= times[0]`, the pose at `times[0] + ((t - times[0]) mod T)`.
//!     This is right-continuous: at `t = times[0] + k T` (`k >= 1`, in
//!     particular at the last time itself) the obstacle is already back at the
//!     first pose; the last pose is only the limit from the left. If the last
//!     pose differs from the first, the obstacle jumps there.
//!   - `Pingpong`: forward over `[times[0], times[last]]`, then backward over
//!     the same times mirrored, period `2 T`; continuous, so at `times[last]`
//!     it is at the last pose and at `times[0] + 2 k T` at the first pose.
//! - Closed-form kinds (`Rotate`, `Linear`, `Sine`) evaluate their formula at
//!   any `t`, negative times included (`pose` is the pose at `t = 0`).

use std::f64::consts::PI;

use crate::shape::ShapeError;

/// What a waypoint motion does after its last waypoint time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum After {
    /// Stay at the last pose (the scenario format's default).
    #[default]
    Hold,
    /// Start again from the first pose, period `times[last] - times[0]`.
    Loop,
    /// Run the waypoints backward, then forward again, period `2 (times[last] - times[0])`.
    Pingpong,
}

/// How an obstacle moves. See the module docs for the boundary conventions.
#[derive(Clone, Debug, PartialEq)]
pub enum Motion {
    /// Never moves.
    Static {
        /// The pose `[x \[m\], y \[m\], angle \[rad\]]`.
        pose: [f64; 3],
    },
    /// Piecewise-linear poses between waypoints.
    Waypoints {
        /// Waypoint times \[s\]: at least 2, strictly increasing, the first >= 0.
        times: Vec<f64>,
        /// Poses `[x \[m\], y \[m\], angle \[rad\]]` at those times (as many as `times`).
        poses: Vec<[f64; 3]>,
        /// Behaviour after the last time.
        after: After,
    },
    /// Rigid rotation about a fixed pivot: position = pivot + R(omega t) (p0 - pivot),
    /// angle = angle0 + omega t.
    Rotate {
        /// Pose at `t = 0`.
        pose: [f64; 3],
        /// Pivot `[x, y]` \[m\] in the world frame.
        pivot: [f64; 2],
        /// Angular velocity \[rad/s\], counter-clockwise positive.
        omega: f64,
    },
    /// Constant velocity: position = p0 + v t, angle = angle0 + omega t.
    Linear {
        /// Pose at `t = 0`.
        pose: [f64; 3],
        /// Velocity `[vx, vy]` \[m/s\] in the world frame.
        velocity: [f64; 2],
        /// Angular velocity \[rad/s\] about the shape origin.
        omega: f64,
    },
    /// Oscillation along an axis: position = p0 + amplitude sin(2 pi t / period + phase) axis / |axis|;
    /// the angle stays angle0.
    Sine {
        /// Centre of the swing and the constant angle (the pose at `t = 0` when `phase = 0`).
        pose: [f64; 3],
        /// Direction of the swing (any non-zero length; normalised) in the world frame.
        axis: [f64; 2],
        /// Amplitude \[m\] (may be negative: the swing starts the other way).
        amplitude: f64,
        /// Period \[s\], positive.
        period: f64,
        /// Phase \[rad\].
        phase: f64,
    },
}

/// What is wrong with a motion (or with the shape given with it to `Obstacle::new`).
/// Messages name the scenario-file key and the reason.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MotionError {
    /// A number is NaN or infinite; `at` names it, e.g. `poses[1][2]`.
    #[error("{field} must be finite: {at} = {value}")]
    NotFinite {
        /// The key (`pose`, `times`, `poses`, `pivot`, `omega`, `velocity`, `axis`,
        /// `amplitude`, `period`, `phase`).
        field: &'static str,
        /// The key with its index, e.g. `times[3]`.
        at: String,
        /// The offending value.
        value: f64,
    },
    /// Fewer than 2 waypoints.
    #[error("times must have at least 2 entries, got {count}")]
    TooFewWaypoints {
        /// How many were given.
        count: usize,
    },
    /// `times` and `poses` differ in length.
    #[error("poses must have as many entries as times: {times} times, {poses} poses")]
    LengthMismatch {
        /// Number of times.
        times: usize,
        /// Number of poses.
        poses: usize,
    },
    /// A waypoint time does not exceed its predecessor.
    #[error("times must be strictly increasing: times[{index}] = {value} <= times[{}] = {previous}", index - 1)]
    NotIncreasing {
        /// Index of the offending time (>= 1).
        index: usize,
        /// Its value \[s\].
        value: f64,
        /// The value before it \[s\].
        previous: f64,
    },
    /// The first waypoint time is negative.
    #[error("times must start at >= 0: times[0] = {value}")]
    NegativeStart {
        /// The first time \[s\].
        value: f64,
    },
    /// The sine axis is the zero vector.
    #[error("axis must be non-zero: axis = [{}, {}]", axis[0], axis[1])]
    ZeroAxis {
        /// The given axis.
        axis: [f64; 2],
    },
    /// The sine period is zero or negative.
    #[error("period must be positive: period = {value}")]
    NonPositivePeriod {
        /// The given period \[s\].
        value: f64,
    },
    /// The shape passed with the motion is invalid.
    #[error(transparent)]
    Shape(#[from] ShapeError),
}

impl Motion {
    /// Checks every number and the kind-specific rules (see [`MotionError`]).
    ///
    /// ```
    /// use dynoflux_collision::{After, Motion};
    /// let m = Motion::Waypoints { times: vec![0.0, 4.0, 3.0], poses: vec![[0.0; 3]; 3], after: After::Hold };
    /// assert_eq!(m.validate().unwrap_err().to_string(), "times must be strictly increasing: times[2] = 3 <= times[1] = 4");
    /// ```
    pub fn validate(&self) -> Result<(), MotionError> {
        match self {
            Motion::Static { pose } => finite("pose", pose),
            Motion::Waypoints { times, poses, .. } => {
                finite("times", times)?;
                for (i, p) in poses.iter().enumerate() {
                    for (j, &value) in p.iter().enumerate() {
                        if !value.is_finite() {
                            return Err(MotionError::NotFinite {
                                field: "poses",
                                at: format!("poses[{i}][{j}]"),
                                value,
                            });
                        }
                    }
                }
                if times.len() < 2 {
                    return Err(MotionError::TooFewWaypoints { count: times.len() });
                }
                if times.len() != poses.len() {
                    return Err(MotionError::LengthMismatch { times: times.len(), poses: poses.len() });
                }
                if times[0] < 0.0 {
                    return Err(MotionError::NegativeStart { value: times[0] });
                }
                for i in 1..times.len() {
                    if times[i] <= times[i - 1] {
                        return Err(MotionError::NotIncreasing { index: i, value: times[i], previous: times[i - 1] });
                    }
                }
                Ok(())
            }
            Motion::Rotate { pose, pivot, omega } => {
                finite("pose", pose)?;
                finite("pivot", pivot)?;
                finite_scalar("omega", *omega)
            }
            Motion::Linear { pose, velocity, omega } => {
                finite("pose", pose)?;
                finite("velocity", velocity)?;
                finite_scalar("omega", *omega)
            }
            Motion::Sine { pose, axis, amplitude, period, phase } => {
                finite("pose", pose)?;
                finite("axis", axis)?;
                finite_scalar("amplitude", *amplitude)?;
                finite_scalar("period", *period)?;
                finite_scalar("phase", *phase)?;
                if axis[0] == 0.0 && axis[1] == 0.0 {
                    return Err(MotionError::ZeroAxis { axis: *axis });
                }
                if *period <= 0.0 {
                    return Err(MotionError::NonPositivePeriod { value: *period });
                }
                Ok(())
            }
        }
    }

    /// The pose `[x \[m\], y \[m\], angle \[rad\]]` at time `t` \[s\] (module docs:
    /// boundaries and `t < 0`). Angles are not wrapped. Assumes a validated motion.
    ///
    /// ```
    /// use dynoflux_collision::Motion;
    /// let m = Motion::Linear { pose: [1.0, 0.0, 0.0], velocity: [0.5, 0.0], omega: 0.0 };
    /// assert_eq!(m.pose_at(2.0), [2.0, 0.0, 0.0]);
    /// ```
    pub fn pose_at(&self, t: f64) -> [f64; 3] {
        match self {
            Motion::Static { pose } => *pose,
            Motion::Waypoints { times, poses, after } => waypoint_pose(times, poses, *after, t),
            Motion::Rotate { pose, pivot, omega } => {
                let turn = omega * t;
                let (s, c) = turn.sin_cos();
                let (dx, dy) = (pose[0] - pivot[0], pose[1] - pivot[1]);
                [pivot[0] + c * dx - s * dy, pivot[1] + s * dx + c * dy, pose[2] + turn]
            }
            Motion::Linear { pose, velocity, omega } => {
                [pose[0] + velocity[0] * t, pose[1] + velocity[1] * t, pose[2] + omega * t]
            }
            Motion::Sine { pose, axis, amplitude, period, phase } => {
                let offset = amplitude * (2.0 * PI * t / period + phase).sin() / axis[0].hypot(axis[1]);
                [pose[0] + offset * axis[0], pose[1] + offset * axis[1], pose[2]]
            }
        }
    }

    /// True when the pose is the same at every time: `Static`, and also the
    /// degenerate cases (`Rotate` and `Linear` with zero velocities, `Sine`
    /// with zero amplitude, `Waypoints` whose poses are all equal). The world
    /// puts such obstacles into its static broad phase.
    pub fn is_static(&self) -> bool {
        match self {
            Motion::Static { .. } => true,
            Motion::Waypoints { poses, .. } => poses.windows(2).all(|w| w[0] == w[1]),
            Motion::Rotate { omega, .. } => *omega == 0.0,
            Motion::Linear { velocity, omega, .. } => velocity[0] == 0.0 && velocity[1] == 0.0 && *omega == 0.0,
            Motion::Sine { amplitude, .. } => *amplitude == 0.0,
        }
    }
}

fn finite(field: &'static str, values: &[f64]) -> Result<(), MotionError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(MotionError::NotFinite { field, at: format!("{field}[{i}]"), value: values[i] }),
        None => Ok(()),
    }
}

fn finite_scalar(field: &'static str, value: f64) -> Result<(), MotionError> {
    if value.is_finite() { Ok(()) } else { Err(MotionError::NotFinite { field, at: field.to_owned(), value }) }
}

/// Maps `t` to the time inside one pass over `[times[0], times[last]]` that
/// gives the same pose (the `After` conventions of the module docs).
pub(crate) fn waypoint_local_time(times: &[f64], after: After, t: f64) -> f64 {
    let (first, last) = (times[0], times[times.len() - 1]);
    if t <= first {
        return first;
    }
    let span = last - first;
    match after {
        After::Hold => t.min(last),
        After::Loop => first + (t - first).rem_euclid(span),
        After::Pingpong => {
            let phase = (t - first).rem_euclid(2.0 * span);
            if phase <= span { first + phase } else { first + (2.0 * span - phase) }
        }
    }
}

/// The pose at a time inside `[times[0], times[last]]` (clamped), blending the
/// two waypoints of its segment linearly.
pub(crate) fn waypoint_pose_local(times: &[f64], poses: &[[f64; 3]], tau: f64) -> [f64; 3] {
    let n = times.len();
    // First index whose time is > tau, so tau lies in segment [i - 1, i].
    let i = times.partition_point(|&ti| ti <= tau).clamp(1, n - 1);
    let (t0, t1) = (times[i - 1], times[i]);
    let s = ((tau - t0) / (t1 - t0)).clamp(0.0, 1.0);
    let (a, b) = (poses[i - 1], poses[i]);
    // Exact at both ends (a + 1 * (b - a) can miss b by an ulp) and for equal poses.
    if s >= 1.0 {
        return b;
    }
    [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])]
}

fn waypoint_pose(times: &[f64], poses: &[[f64; 3]], after: After, t: f64) -> [f64; 3] {
    waypoint_pose_local(times, poses, waypoint_local_time(times, after, t))
}
