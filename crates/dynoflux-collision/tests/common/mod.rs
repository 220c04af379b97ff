//! An independent, deliberately simple reference for the collision tests, and
//! random scene generators. Everything here works in the world frame on
//! explicit vertex lists: two-sided separating-axis overlaps over every edge
//! normal of both polygons, and brute-force point-to-segment distances. It
//! shares no code with the library beyond reading an obstacle's public
//! description (shape, motion pose).

#![allow(dead_code)]

use std::f64::consts::PI;

use dynoflux_collision::{After, Motion, Obstacle, Shape};
use dynoflux_dynamics::random::{index, uniform};
use dynoflux_dynamics::{BoxPart, Footprint};
use rand_chacha::ChaCha8Rng;

/// A shape placed in the world.
#[derive(Clone, Debug)]
pub enum Placed {
    /// Counter-clockwise vertices.
    Poly(Vec<[f64; 2]>),
    /// Centre and radius.
    Disc([f64; 2], f64),
}

fn place(pose: [f64; 3], v: [f64; 2]) -> [f64; 2] {
    let (c, s) = (pose[2].cos(), pose[2].sin());
    [pose[0] + c * v[0] - s * v[1], pose[1] + s * v[0] + c * v[1]]
}

fn rect(size: [f64; 2], pose: [f64; 3]) -> Vec<[f64; 2]> {
    let (hx, hy) = (size[0] / 2.0, size[1] / 2.0);
    vec![place(pose, [-hx, -hy]), place(pose, [hx, -hy]), place(pose, [hx, hy]), place(pose, [-hx, hy])]
}

/// The obstacle at time `t`.
pub fn placed_obstacle(o: &Obstacle, t: f64) -> Placed {
    let pose = o.pose_at(t);
    match o.shape() {
        Shape::Box { size } => Placed::Poly(rect(*size, pose)),
        Shape::Circle { radius } => Placed::Disc([pose[0], pose[1]], *radius),
        Shape::Polygon { vertices } => Placed::Poly(vertices.iter().map(|&v| place(pose, v)).collect()),
    }
}

/// A footprint part as a polygon.
pub fn part_polygon(p: &BoxPart) -> Vec<[f64; 2]> {
    rect(p.size, p.pose)
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Distance from `p` to the segment `[a, b]`.
pub fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let e = sub(b, a);
    let s = (dot(sub(p, a), e) / dot(e, e)).clamp(0.0, 1.0);
    let q = [a[0] + s * e[0], a[1] + s * e[1]];
    (p[0] - q[0]).hypot(p[1] - q[1])
}

fn edges(poly: &[[f64; 2]]) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
    (0..poly.len()).map(move |i| (poly[i], poly[(i + 1) % poly.len()]))
}

fn interval(poly: &[[f64; 2]], axis: [f64; 2]) -> (f64, f64) {
    poly.iter().map(|&v| dot(v, axis)).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)))
}

/// Two-sided SAT: the smallest overlap of the projections over every edge
/// normal of both polygons (negative when some axis separates them).
fn min_overlap(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    let mut best = f64::INFINITY;
    for (p, q) in edges(a).chain(edges(b)) {
        let e = sub(q, p);
        let len = e[0].hypot(e[1]);
        let axis = [-e[1] / len, e[0] / len];
        let (a0, a1) = interval(a, axis);
        let (b0, b1) = interval(b, axis);
        best = best.min((a1 - b0).min(b1 - a0));
    }
    best
}

fn inside(p: [f64; 2], poly: &[[f64; 2]]) -> bool {
    edges(poly).all(|(a, b)| {
        let e = sub(b, a);
        let d = sub(p, a);
        e[0] * d[1] - e[1] * d[0] >= 0.0
    })
}

fn boundary_distance(p: [f64; 2], poly: &[[f64; 2]]) -> f64 {
    edges(poly).map(|(a, b)| point_segment(p, a, b)).fold(f64::INFINITY, f64::min)
}

/// Reference signed distance between a robot polygon and a placed obstacle.
pub fn signed_distance(robot: &[[f64; 2]], obstacle: &Placed) -> f64 {
    match obstacle {
        Placed::Poly(poly) => {
            let overlap = min_overlap(robot, poly);
            if overlap >= 0.0 {
                return -overlap;
            }
            let mut d = f64::INFINITY;
            for &v in robot {
                d = d.min(boundary_distance(v, poly));
            }
            for &v in poly {
                d = d.min(boundary_distance(v, robot));
            }
            d
        }
        Placed::Disc(c, r) => {
            let d = boundary_distance(*c, robot);
            if inside(*c, robot) { -d - r } else { d - r }
        }
    }
}

/// Reference overlap test (closed shapes; touching counts).
pub fn overlaps(robot: &[[f64; 2]], obstacle: &Placed) -> bool {
    match obstacle {
        Placed::Poly(poly) => min_overlap(robot, poly) >= 0.0,
        Placed::Disc(c, r) => inside(*c, robot) || boundary_distance(*c, robot) <= *r,
    }
}

/// Reference minimum signed distance of a footprint to obstacles at `t`.
pub fn footprint_distance(fp: &Footprint, obstacles: &[Obstacle], t: f64) -> f64 {
    let mut d = f64::INFINITY;
    for part in fp.parts() {
        let poly = part_polygon(part);
        for o in obstacles {
            d = d.min(signed_distance(&poly, &placed_obstacle(o, t)));
        }
    }
    d
}

/// Reference: does any footprint part touch any obstacle at `t`?
pub fn footprint_hits(fp: &Footprint, obstacles: &[Obstacle], t: f64) -> bool {
    fp.parts().iter().any(|part| {
        let poly = part_polygon(part);
        obstacles.iter().any(|o| overlaps(&poly, &placed_obstacle(o, t)))
    })
}

/// A random box part around `centre` within `spread` [m].
pub fn random_part(rng: &mut ChaCha8Rng, centre: [f64; 2], spread: f64) -> BoxPart {
    BoxPart {
        size: [uniform(rng, 0.1, 1.5), uniform(rng, 0.1, 1.0)],
        pose: [
            centre[0] + uniform(rng, -spread, spread),
            centre[1] + uniform(rng, -spread, spread),
            uniform(rng, -PI, PI),
        ],
        pose_jacobian: [[0.0; 6]; 3],
    }
}

/// A random convex polygon: sorted random angles on a jittered circle.
pub fn random_polygon(rng: &mut ChaCha8Rng) -> Shape {
    loop {
        let n = 3 + index(rng, 6);
        let mut angles: Vec<f64> = (0..n).map(|_| uniform(rng, 0.0, 2.0 * PI)).collect();
        angles.sort_by(f64::total_cmp);
        let r = uniform(rng, 0.2, 1.0);
        let off = [uniform(rng, -0.3, 0.3), uniform(rng, -0.3, 0.3)];
        let vertices = angles.iter().map(|a| [off[0] + r * a.cos(), off[1] + r * a.sin()]).collect();
        // Points on a circle in angle order are convex; near-duplicates are rejected and redrawn.
        if let Ok(s) = Shape::polygon(vertices) {
            return s;
        }
    }
}

/// A random shape of any kind.
pub fn random_shape(rng: &mut ChaCha8Rng) -> Shape {
    match index(rng, 3) {
        0 => Shape::new_box([uniform(rng, 0.1, 2.0), uniform(rng, 0.1, 2.0)]).unwrap(),
        1 => Shape::circle(uniform(rng, 0.1, 1.0)).unwrap(),
        _ => random_polygon(rng),
    }
}

/// A random pose in `[lo, hi]`.
pub fn random_pose(rng: &mut ChaCha8Rng, lo: [f64; 2], hi: [f64; 2]) -> [f64; 3] {
    [uniform(rng, lo[0], hi[0]), uniform(rng, lo[1], hi[1]), uniform(rng, -PI, PI)]
}

/// A random motion of the given kind (0 static, 1 waypoints, 2 rotate, 3 linear, 4 sine).
pub fn random_motion(rng: &mut ChaCha8Rng, kind: usize, lo: [f64; 2], hi: [f64; 2]) -> Motion {
    let pose = random_pose(rng, lo, hi);
    match kind {
        0 => Motion::Static { pose },
        1 => {
            let n = 2 + index(rng, 4);
            let mut t = uniform(rng, 0.0, 2.0);
            let mut times = Vec::new();
            let mut poses = Vec::new();
            let same_angle = index(rng, 2) == 0;
            for _ in 0..n {
                times.push(t);
                let mut p = random_pose(rng, lo, hi);
                if same_angle {
                    p[2] = pose[2];
                }
                poses.push(p);
                t += uniform(rng, 0.5, 4.0);
            }
            let after = [After::Hold, After::Loop, After::Pingpong][index(rng, 3)];
            Motion::Waypoints { times, poses, after }
        }
        2 => Motion::Rotate {
            pose,
            pivot: [pose[0] + uniform(rng, -1.0, 1.0), pose[1] + uniform(rng, -1.0, 1.0)],
            omega: uniform(rng, -1.5, 1.5),
        },
        3 => Motion::Linear {
            pose,
            velocity: [uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0)],
            omega: if index(rng, 2) == 0 { 0.0 } else { uniform(rng, -1.0, 1.0) },
        },
        _ => Motion::Sine {
            pose,
            axis: [uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0)],
            amplitude: uniform(rng, -2.0, 2.0),
            period: uniform(rng, 0.5, 6.0),
            phase: uniform(rng, -PI, PI),
        },
    }
}

/// A random obstacle of the given motion kind.
pub fn random_obstacle(rng: &mut ChaCha8Rng, kind: usize, lo: [f64; 2], hi: [f64; 2]) -> Obstacle {
    let shape = random_shape(rng);
    Obstacle::new(shape, random_motion(rng, kind, lo, hi)).unwrap()
}
