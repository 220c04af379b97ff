//! Robot box against a convex polygon (obstacle boxes included for distances).
//!
//! The robot's configuration-space obstacle is the Minkowski sum of the polygon
//! and the reflected box; its edge normals are the polygon's outward normals
//! and the box's four face normals. So the separating-axis gaps along exactly
//! those six-or-more directions decide overlap, and while the shapes overlap the
//! largest gap is the signed distance (minus the penetration depth). When they
//! are apart, the distance is the smallest vertex-to-edge distance between them.

use super::{Contact, RobotBox, dot};
use crate::obstacle::Convex;

/// Projections within this much of the extreme count as ties (a face, not a vertex).
const TIE: f64 = 1e-12;

/// The largest separating gap \[m\] and where it is: `Some(i)` for polygon edge
/// `i`, `None` for a robot face; `face` is the axis's outward unit normal in
/// the obstacle frame (the polygon's for an edge, the robot's for a face).
struct Gap {
    gap: f64,
    edge: Option<usize>,
    face: [f64; 2],
}

/// The gaps along the robot's four faces, and the largest of them.
#[inline]
fn robot_face_gap(poly: &Convex, r: &RobotBox) -> Gap {
    let (u, v) = (r.u, r.v());
    let (mut umin, mut umax, mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for p in &poly.vertices {
        let d = [p[0] - r.c[0], p[1] - r.c[1]];
        let (pu, pv) = (dot(d, u), dot(d, v));
        umin = umin.min(pu);
        umax = umax.max(pu);
        vmin = vmin.min(pv);
        vmax = vmax.max(pv);
    }
    let [hx, hy] = r.half;
    let candidates = [(umin - hx, u), (-umax - hx, [-u[0], -u[1]]), (vmin - hy, v), (-vmax - hy, [-v[0], -v[1]])];
    let mut best = Gap { gap: f64::NEG_INFINITY, edge: None, face: u };
    for (gap, face) in candidates {
        if gap > best.gap {
            best = Gap { gap, edge: None, face };
        }
    }
    best
}

/// The gap along polygon edge `i`: how far the robot's lowest point along the
/// outward normal lies beyond the edge.
#[inline]
fn edge_gap(poly: &Convex, r: &RobotBox, i: usize) -> f64 {
    let n = poly.normals[i];
    let reach = r.half[0] * dot(r.u, n).abs() + r.half[1] * dot(r.v(), n).abs();
    dot(r.c, n) - reach - poly.max_proj[i]
}

/// True when the closed shapes intersect.
#[inline]
pub(crate) fn overlaps(poly: &Convex, r: &RobotBox) -> bool {
    for i in 0..poly.normals.len() {
        if edge_gap(poly, r, i) > 0.0 {
            return false;
        }
    }
    robot_face_gap(poly, r).gap <= 0.0
}

/// Penetration depth \[m\], 0 when apart.
#[inline]
pub(crate) fn penetration(poly: &Convex, r: &RobotBox) -> f64 {
    (-largest_gap(poly, r).gap).max(0.0)
}

fn largest_gap(poly: &Convex, r: &RobotBox) -> Gap {
    let mut best = robot_face_gap(poly, r);
    for i in 0..poly.normals.len() {
        let gap = edge_gap(poly, r, i);
        if gap > best.gap {
            best = Gap { gap, edge: Some(i), face: poly.normals[i] };
        }
    }
    best
}

/// The exact signed distance, normal and witness (see [`Contact`]).
pub(crate) fn signed_distance(poly: &Convex, r: &RobotBox) -> Contact {
    let best = largest_gap(poly, r);
    if best.gap > 0.0 { separated(poly, r) } else { penetrating(poly, r, &best) }
}

fn penetrating(poly: &Convex, r: &RobotBox, best: &Gap) -> Contact {
    match best.edge {
        Some(i) => {
            // The robot's deepest point past polygon edge i: the corner with the
            // lowest projection on its normal (a face midpoint on ties).
            let n = poly.normals[i];
            let (su, sv) = (tie_sign(dot(r.u, n)), tie_sign(dot(r.v(), n)));
            let witness = r.obstacle_point([-su * r.half[0], -sv * r.half[1]]);
            Contact { distance: best.gap, normal: [-n[0], -n[1]], witness }
        }
        None => {
            // The polygon's deepest vertex past the robot face (the mean of tied ones),
            // projected back onto the face.
            let m = best.face;
            let proj = |p: &[f64; 2]| dot([p[0] - r.c[0], p[1] - r.c[1]], m);
            let lowest = poly.vertices.iter().map(proj).fold(f64::INFINITY, f64::min);
            let (mut sum, mut count) = ([0.0, 0.0], 0.0);
            for p in poly.vertices.iter().filter(|p| proj(p) <= lowest + TIE * (1.0 + lowest.abs())) {
                sum = [sum[0] + p[0], sum[1] + p[1]];
                count += 1.0;
            }
            let deepest = [sum[0] / count, sum[1] / count];
            let g = best.gap;
            Contact { distance: g, normal: m, witness: [deepest[0] - g * m[0], deepest[1] - g * m[1]] }
        }
    }
}

/// The sign of a projection, 0 within [`TIE`] of zero.
#[inline]
fn tie_sign(x: f64) -> f64 {
    if x.abs() <= TIE { 0.0 } else { x.signum() }
}

fn separated(poly: &Convex, r: &RobotBox) -> Contact {
    let mut best = Contact { distance: f64::INFINITY, normal: [1.0, 0.0], witness: r.c };
    let n = poly.vertices.len();
    // Robot corners against the polygon edges they lie outside of.
    for w in r.vertices() {
        for i in 0..n {
            let nrm = poly.normals[i];
            if dot(w, nrm) <= poly.max_proj[i] {
                continue;
            }
            let a = poly.vertices[i];
            let b = poly.vertices[(i + 1) % n];
            let e = [b[0] - a[0], b[1] - a[1]];
            let s = (dot([w[0] - a[0], w[1] - a[1]], e) / dot(e, e)).clamp(0.0, 1.0);
            let q = [a[0] + s * e[0], a[1] + s * e[1]];
            let d = [q[0] - w[0], q[1] - w[1]];
            let dist = (d[0] * d[0] + d[1] * d[1]).sqrt();
            if dist < best.distance {
                best = Contact { distance: dist, normal: [d[0] / dist, d[1] / dist], witness: w };
            }
        }
    }
    // Polygon vertices against the robot box (point-to-box in the box frame).
    for &p in &poly.vertices {
        let q = r.box_coords(p);
        let cq = [q[0].clamp(-r.half[0], r.half[0]), q[1].clamp(-r.half[1], r.half[1])];
        let d = [q[0] - cq[0], q[1] - cq[1]];
        let dist = (d[0] * d[0] + d[1] * d[1]).sqrt();
        if dist < best.distance {
            let dn = r.obstacle_dir([d[0] / dist, d[1] / dist]);
            best = Contact { distance: dist, normal: dn, witness: r.obstacle_point(cq) };
        }
    }
    best
}
