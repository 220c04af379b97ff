//! Narrow phase: one robot box against one obstacle, in the obstacle's frame.
//!
//! File names say which pair they handle (`box_box.rs`: robot box vs obstacle
//! box, `box_polygon.rs`: robot box vs convex polygon, boxes included for
//! distances, `box_circle.rs`: robot box vs disc). Each answers up to three
//! questions, from cheapest to dearest: do the closed shapes intersect
//! (`overlaps`; touching counts as collision), how deep do they penetrate
//! (`penetration`, 0 when apart), and the exact signed distance with its
//! normal and witness point (`signed_distance`).
//!
//! Working in the obstacle frame lets every obstacle keep its per-edge data
//! precomputed; only the robot box is moved into that frame.

pub(crate) mod box_box;
pub(crate) mod box_circle;
pub(crate) mod box_polygon;

use crate::obstacle::Geometry;

/// A robot box in an obstacle's frame: centre `c` \[m\], unit x-axis `u`
/// (the box's heading), half side lengths `half` \[m\] along `u` and `v = perp(u)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RobotBox {
    pub(crate) c: [f64; 2],
    pub(crate) u: [f64; 2],
    pub(crate) half: [f64; 2],
}

impl RobotBox {
    /// The y-axis of the box (its x-axis turned by +90 degrees).
    #[inline]
    pub(crate) fn v(&self) -> [f64; 2] {
        [-self.u[1], self.u[0]]
    }

    /// The corners, counter-clockwise starting at (+hx, -hy).
    #[inline]
    pub(crate) fn vertices(&self) -> [[f64; 2]; 4] {
        let (u, v, c) = (self.u, self.v(), self.c);
        let (ax, ay) = (self.half[0] * u[0], self.half[0] * u[1]);
        let (bx, by) = (self.half[1] * v[0], self.half[1] * v[1]);
        [
            [c[0] + ax - bx, c[1] + ay - by],
            [c[0] + ax + bx, c[1] + ay + by],
            [c[0] - ax + bx, c[1] - ay + by],
            [c[0] - ax - bx, c[1] - ay - by],
        ]
    }

    /// A point given in the obstacle frame, in the box's own frame.
    #[inline]
    pub(crate) fn box_coords(&self, p: [f64; 2]) -> [f64; 2] {
        let d = [p[0] - self.c[0], p[1] - self.c[1]];
        [d[0] * self.u[0] + d[1] * self.u[1], -d[0] * self.u[1] + d[1] * self.u[0]]
    }

    /// A point given in the box's own frame, in the obstacle frame.
    #[inline]
    pub(crate) fn obstacle_point(&self, q: [f64; 2]) -> [f64; 2] {
        [self.c[0] + q[0] * self.u[0] - q[1] * self.u[1], self.c[1] + q[0] * self.u[1] + q[1] * self.u[0]]
    }

    /// A direction given in the box's own frame, in the obstacle frame.
    #[inline]
    pub(crate) fn obstacle_dir(&self, q: [f64; 2]) -> [f64; 2] {
        [q[0] * self.u[0] - q[1] * self.u[1], q[0] * self.u[1] + q[1] * self.u[0]]
    }
}

/// The signed distance between a robot box and an obstacle, in the obstacle
/// frame: `distance` \[m\] (negative: penetration depth), the unit `normal`
/// pointing from the robot towards the obstacle (the direction in which
/// moving the obstacle increases the distance fastest), and the `witness`
/// point on the robot's boundary; the matching point on the obstacle is
/// `witness + distance * normal`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Contact {
    pub(crate) distance: f64,
    pub(crate) normal: [f64; 2],
    pub(crate) witness: [f64; 2],
}

/// True when the closed robot box and obstacle share a point.
#[inline]
pub(crate) fn overlaps(geometry: &Geometry, robot: &RobotBox) -> bool {
    match geometry {
        Geometry::Circle { radius } => box_circle::overlaps(*radius, robot),
        Geometry::Convex(poly) => match poly.box_half {
            Some(half) => box_box::overlaps(half, robot),
            None => box_polygon::overlaps(poly, robot),
        },
    }
}

/// Penetration depth \[m\] (the shortest translation that separates them), 0 when apart.
#[inline]
pub(crate) fn penetration(geometry: &Geometry, robot: &RobotBox) -> f64 {
    match geometry {
        Geometry::Circle { radius } => box_circle::penetration(*radius, robot),
        Geometry::Convex(poly) => match poly.box_half {
            Some(half) => box_box::penetration(half, robot),
            None => box_polygon::penetration(poly, robot),
        },
    }
}

/// The exact signed distance with normal and witness (see [`Contact`]).
#[inline]
pub(crate) fn signed_distance(geometry: &Geometry, robot: &RobotBox) -> Contact {
    match geometry {
        Geometry::Circle { radius } => box_circle::signed_distance(*radius, robot),
        Geometry::Convex(poly) => box_polygon::signed_distance(poly, robot),
    }
}

#[inline]
pub(crate) fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
