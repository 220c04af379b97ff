//! Robot box against an obstacle box centred on the obstacle frame's origin
//! and aligned with it: the separating-axis test on the four face normals.

use super::RobotBox;

/// The overlap \[m\] of the two boxes' projections on each of the four axes
/// (obstacle x, obstacle y, robot u, robot v); a negative entry separates them.
#[inline]
fn axis_overlaps(half: [f64; 2], r: &RobotBox) -> [f64; 4] {
    let (u, c) = (r.u, r.c);
    let (ax, ay) = (u[0].abs(), u[1].abs());
    let [hx, hy] = r.half;
    // |v.x| = |u.y| and |v.y| = |u.x| for v = perp(u).
    [
        half[0] + hx * ax + hy * ay - c[0].abs(),
        half[1] + hx * ay + hy * ax - c[1].abs(),
        hx + half[0] * ax + half[1] * ay - (c[0] * u[0] + c[1] * u[1]).abs(),
        hy + half[0] * ay + half[1] * ax - (-c[0] * u[1] + c[1] * u[0]).abs(),
    ]
}

/// True when the closed boxes intersect.
#[inline]
pub(crate) fn overlaps(half: [f64; 2], r: &RobotBox) -> bool {
    axis_overlaps(half, r).iter().all(|&o| o >= 0.0)
}

/// Penetration depth \[m\]: the smallest axis overlap, 0 when separated.
#[inline]
pub(crate) fn penetration(half: [f64; 2], r: &RobotBox) -> f64 {
    axis_overlaps(half, r).iter().copied().fold(f64::INFINITY, f64::min).max(0.0)
}
