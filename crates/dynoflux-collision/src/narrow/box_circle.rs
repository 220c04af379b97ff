//! Robot box against a disc centred on the obstacle frame's origin: the
//! distance from the disc centre to the box, minus the radius.

use super::{Contact, RobotBox};

/// The disc centre in the box frame, its clamp onto the box, and their offset.
#[inline]
fn centre_in_box(r: &RobotBox) -> ([f64; 2], [f64; 2], [f64; 2]) {
    let q = r.box_coords([0.0, 0.0]);
    let cq = [q[0].clamp(-r.half[0], r.half[0]), q[1].clamp(-r.half[1], r.half[1])];
    (q, cq, [q[0] - cq[0], q[1] - cq[1]])
}

/// True when the closed shapes intersect.
#[inline]
pub(crate) fn overlaps(radius: f64, r: &RobotBox) -> bool {
    let (_, _, d) = centre_in_box(r);
    d[0] * d[0] + d[1] * d[1] <= radius * radius
}

/// Penetration depth \[m\], 0 when apart.
#[inline]
pub(crate) fn penetration(radius: f64, r: &RobotBox) -> f64 {
    (-signed_distance(radius, r).distance).max(0.0)
}

/// The exact signed distance, normal and witness (see [`Contact`]).
pub(crate) fn signed_distance(radius: f64, r: &RobotBox) -> Contact {
    let (q, cq, d) = centre_in_box(r);
    let dist = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if dist > 0.0 {
        let normal = r.obstacle_dir([d[0] / dist, d[1] / dist]);
        return Contact { distance: dist - radius, normal, witness: r.obstacle_point(cq) };
    }
    // The centre is inside the box (or on its boundary): push it out through
    // the nearest face.
    let (fx, fy) = (r.half[0] - q[0].abs(), r.half[1] - q[1].abs());
    let sign = |x: f64| if x < 0.0 { -1.0 } else { 1.0 };
    let (local_normal, face_point, depth) = if fx <= fy {
        ([sign(q[0]), 0.0], [sign(q[0]) * r.half[0], q[1]], fx)
    } else {
        ([0.0, sign(q[1])], [q[0], sign(q[1]) * r.half[1]], fy)
    };
    Contact { distance: -(depth + radius), normal: r.obstacle_dir(local_normal), witness: r.obstacle_point(face_point) }
}
