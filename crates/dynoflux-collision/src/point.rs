//! Point queries against obstacles: the signed distance from a world point to
//! an obstacle at a time, and a bound on how fast any point of an obstacle
//! moves.
//!
//! These serve relaxations that replace the robot by its reference point (the
//! scenario crate's arrival-time bound): "a disc of radius `r` about the point
//! touches the obstacle" is "the point's signed distance is below `r`".
//! Invariant: distances are exact for every shape (negative inside: minus the
//! depth to the nearest boundary point); speeds are upper bounds, infinite
//! where a motion jumps. Boundary: [`Obstacle::point_signed_distance`],
//! [`Obstacle::at`] and [`PlacedObstacle`] (many queries at one time),
//! [`Obstacle::max_point_speed`].

use crate::motion::{After, Motion};
use crate::obstacle::{Geometry, Obstacle, Placement};

impl Obstacle {
    /// Signed distance [m] from the world point `p` to the obstacle at time
    /// `t` [s]: the distance to the shape when `p` is outside, minus the
    /// distance to its boundary when inside.
    ///
    /// ```
    /// use dynoflux_collision::{Motion, Obstacle, Shape};
    /// let bar = Obstacle::new(
    ///     Shape::new_box([2.0, 1.0]).unwrap(),
    ///     Motion::Linear { pose: [0.0, 0.0, 0.0], velocity: [1.0, 0.0], omega: 0.0 },
    /// )
    /// .unwrap();
    /// assert_eq!(bar.point_signed_distance([3.0, 0.0], 0.0), 2.0);
    /// assert_eq!(bar.point_signed_distance([3.0, 0.0], 2.5), -0.5);
    /// ```
    pub fn point_signed_distance(&self, p: [f64; 2], t: f64) -> f64 {
        self.at(t).point_signed_distance(p)
    }

    /// The obstacle frozen at time `t` [s], for many point queries at one
    /// time (the pose and its rotation are computed once).
    pub fn at(&self, t: f64) -> PlacedObstacle<'_> {
        PlacedObstacle { obstacle: self, place: Placement::new(self.pose_at(t)) }
    }

    /// An upper bound [m/s] on the speed of every point of the obstacle at
    /// every time: translation speed plus `|omega|` times the largest distance
    /// of a shape point from the centre of rotation. Zero for a static
    /// obstacle; infinite for a `loop` waypoint motion whose last pose differs
    /// from its first (it jumps back).
    pub fn max_point_speed(&self) -> f64 {
        let rho = self.bounding_radius();
        match self.motion() {
            Motion::Static { .. } => 0.0,
            Motion::Rotate { pose, pivot, omega } => {
                omega.abs() * ((pose[0] - pivot[0]).hypot(pose[1] - pivot[1]) + rho)
            }
            Motion::Linear { velocity, omega, .. } => velocity[0].hypot(velocity[1]) + omega.abs() * rho,
            Motion::Sine { amplitude, period, .. } => amplitude.abs() * std::f64::consts::TAU / period,
            Motion::Waypoints { times, poses, after } => {
                let n = poses.len();
                if *after == After::Loop && poses[0] != poses[n - 1] {
                    return f64::INFINITY;
                }
                (1..n)
                    .map(|i| {
                        let dt = times[i] - times[i - 1];
                        let (a, b) = (poses[i - 1], poses[i]);
                        ((b[0] - a[0]).hypot(b[1] - a[1]) + (b[2] - a[2]).abs() * rho) / dt
                    })
                    .fold(0.0, f64::max)
            }
        }
    }
}

/// An obstacle at one time: see [`Obstacle::at`].
#[derive(Clone, Copy, Debug)]
pub struct PlacedObstacle<'a> {
    obstacle: &'a Obstacle,
    place: Placement,
}

impl PlacedObstacle<'_> {
    /// Signed distance [m] from the world point `p` to the obstacle at this
    /// time (as [`Obstacle::point_signed_distance`]).
    pub fn point_signed_distance(&self, p: [f64; 2]) -> f64 {
        let place = &self.place;
        // The point in the obstacle's frame: the inverse rotation of p - position.
        let (dx, dy) = (p[0] - place.p[0], p[1] - place.p[1]);
        let q = [place.cos * dx + place.sin * dy, -place.sin * dx + place.cos * dy];
        match &self.obstacle.geometry {
            Geometry::Circle { radius } => q[0].hypot(q[1]) - radius,
            Geometry::Convex(c) => {
                if let Some(h) = c.box_half {
                    let (ex, ey) = (q[0].abs() - h[0], q[1].abs() - h[1]);
                    let outside = ex.max(0.0).hypot(ey.max(0.0));
                    return outside + ex.max(ey).min(0.0);
                }
                let n = c.vertices.len();
                let mut deepest = f64::NEG_INFINITY;
                for i in 0..n {
                    deepest = deepest.max(c.normals[i][0] * q[0] + c.normals[i][1] * q[1] - c.max_proj[i]);
                }
                if deepest <= 0.0 {
                    // Inside a convex polygon the nearest boundary point lies on
                    // the edge whose supporting line is nearest.
                    return deepest;
                }
                (0..n)
                    .map(|i| segment_distance(q, c.vertices[i], c.vertices[(i + 1) % n]))
                    .fold(f64::INFINITY, f64::min)
            }
        }
    }
}

/// Distance from `q` to the segment `a`-`b`.
fn segment_distance(q: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
    let len2 = ex * ex + ey * ey;
    let s = if len2 > 0.0 { (((q[0] - a[0]) * ex + (q[1] - a[1]) * ey) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (q[0] - a[0] - s * ex).hypot(q[1] - a[1] - s * ey)
}
