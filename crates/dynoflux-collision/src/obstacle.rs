//! An obstacle: a validated shape with a validated motion, its precomputed
//! local geometry, and conservative bounding boxes over time intervals.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use crate::aabb::Aabb;
use crate::motion::{After, Motion, MotionError, waypoint_local_time, waypoint_pose_local};
use crate::shape::Shape;

/// Relative padding of every swept box: the narrow phase evaluates poses with
/// slightly different arithmetic than the sweep, so a box is grown by
/// `SWEEP_PAD * (1 + |largest coordinate|)` to stay conservative.
const SWEEP_PAD: f64 = 1e-9;

/// A shape that moves (or not). Build it with [`Obstacle::new`].
#[derive(Clone, Debug)]
pub struct Obstacle {
    shape: Shape,
    motion: Motion,
    pub(crate) geometry: Geometry,
    bounding_radius: f64,
    all_time: Aabb,
    /// `(cos, sin)` of the pose angle at `t = 0` (of every waypoint for `Waypoints`).
    angle_trig: Vec<(f64, f64)>,
}

/// An obstacle pose with its rotation precomputed: position `p` \[m\] and the
/// cosine and sine of the angle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Placement {
    pub(crate) p: [f64; 2],
    pub(crate) cos: f64,
    pub(crate) sin: f64,
}

impl Placement {
    pub(crate) fn new(pose: [f64; 3]) -> Placement {
        let (sin, cos) = pose[2].sin_cos();
        Placement { p: [pose[0], pose[1]], cos, sin }
    }

    /// A direction from the obstacle frame into the world frame.
    pub(crate) fn dir_to_world(&self, d: [f64; 2]) -> [f64; 2] {
        [self.cos * d[0] - self.sin * d[1], self.sin * d[0] + self.cos * d[1]]
    }

    /// A point from the obstacle frame into the world frame.
    pub(crate) fn point_to_world(&self, q: [f64; 2]) -> [f64; 2] {
        let d = self.dir_to_world(q);
        [self.p[0] + d[0], self.p[1] + d[1]]
    }
}

/// The shape in its own frame, in the form the narrow phase wants.
#[derive(Clone, Debug)]
pub(crate) enum Geometry {
    /// A disc about the frame origin.
    Circle { radius: f64 },
    /// A convex polygon (boxes included).
    Convex(Convex),
}

/// A strictly convex polygon in its own frame, with per-edge data: edge `i`
/// goes from `vertices[i]` to `vertices[i + 1]`, has outward unit normal
/// `normals[i]`, and the polygon reaches `max_proj[i] = normals[i] . vertices[i]`
/// along that normal (its own edge: the polygon is convex).
#[derive(Clone, Debug)]
pub(crate) struct Convex {
    pub(crate) vertices: Vec<[f64; 2]>,
    pub(crate) normals: Vec<[f64; 2]>,
    pub(crate) max_proj: Vec<f64>,
    /// Half side lengths when the polygon is a box centred on the origin.
    pub(crate) box_half: Option<[f64; 2]>,
}

impl Convex {
    fn from_vertices(vertices: Vec<[f64; 2]>, box_half: Option<[f64; 2]>) -> Convex {
        let n = vertices.len();
        let mut normals = Vec::with_capacity(n);
        let mut max_proj = Vec::with_capacity(n);
        for i in 0..n {
            let (a, b) = (vertices[i], vertices[(i + 1) % n]);
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let len = ex.hypot(ey);
            // Counter-clockwise order: the outward normal is the edge turned clockwise.
            let nrm = [ey / len, -ex / len];
            normals.push(nrm);
            max_proj.push(nrm[0] * a[0] + nrm[1] * a[1]);
        }
        Convex { vertices, normals, max_proj, box_half }
    }
}

impl Obstacle {
    /// Validates both parts (a bad shape comes back as [`MotionError::Shape`])
    /// and precomputes the geometry.
    ///
    /// ```
    /// use dynoflux_collision::{Motion, Obstacle, Shape};
    /// let door = Obstacle::new(
    ///     Shape::new_box([1.6, 0.15]).unwrap(),
    ///     Motion::Rotate { pose: [5.0, 3.0, 0.0], pivot: [5.0, 3.0], omega: 0.4 },
    /// )
    /// .unwrap();
    /// assert!((door.pose_at(1.0)[2] - 0.4).abs() < 1e-15);
    /// ```
    pub fn new(shape: Shape, motion: Motion) -> Result<Obstacle, MotionError> {
        shape.validate()?;
        motion.validate()?;
        let geometry = match &shape {
            Shape::Box { size } => {
                let (hx, hy) = (0.5 * size[0], 0.5 * size[1]);
                Geometry::Convex(Convex::from_vertices(
                    vec![[hx, -hy], [hx, hy], [-hx, hy], [-hx, -hy]],
                    Some([hx, hy]),
                ))
            }
            Shape::Circle { radius } => Geometry::Circle { radius: *radius },
            Shape::Polygon { vertices } => Geometry::Convex(Convex::from_vertices(vertices.clone(), None)),
        };
        let bounding_radius = shape.bounding_radius();
        let trig = |a: f64| {
            let (s, c) = a.sin_cos();
            (c, s)
        };
        let angle_trig = match &motion {
            Motion::Waypoints { poses, .. } => poses.iter().map(|p| trig(p[2])).collect(),
            Motion::Static { pose }
            | Motion::Rotate { pose, .. }
            | Motion::Linear { pose, .. }
            | Motion::Sine { pose, .. } => {
                vec![trig(pose[2])]
            }
        };
        let mut obstacle =
            Obstacle { shape, motion, geometry, bounding_radius, all_time: Aabb::EVERYTHING, angle_trig };
        obstacle.all_time = obstacle.compute_all_time_aabb();
        Ok(obstacle)
    }

    /// The shape, in its own frame.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// The motion.
    pub fn motion(&self) -> &Motion {
        &self.motion
    }

    /// The pose `[x \[m\], y \[m\], angle \[rad\]]` at time `t` \[s\] (see [`Motion::pose_at`]).
    pub fn pose_at(&self, t: f64) -> [f64; 3] {
        self.motion.pose_at(t)
    }

    /// True when the pose never changes (see [`Motion::is_static`]).
    pub fn is_static(&self) -> bool {
        self.motion.is_static()
    }

    /// The pose at `t` with its rotation, using at most one trigonometric
    /// call: the angle's cosine and sine come from the angle-addition formulas
    /// or precomputed values where the motion allows. Agrees with `pose_at`
    /// up to rounding.
    #[inline]
    pub(crate) fn placement_at(&self, t: f64) -> Placement {
        let (c0, s0) = self.angle_trig[0];
        match &self.motion {
            Motion::Static { pose } => Placement { p: [pose[0], pose[1]], cos: c0, sin: s0 },
            Motion::Rotate { pose, pivot, omega } => {
                let (s, c) = (omega * t).sin_cos();
                let (dx, dy) = (pose[0] - pivot[0], pose[1] - pivot[1]);
                Placement {
                    p: [pivot[0] + c * dx - s * dy, pivot[1] + s * dx + c * dy],
                    cos: c0 * c - s0 * s,
                    sin: s0 * c + c0 * s,
                }
            }
            Motion::Linear { pose, velocity, omega } => {
                let p = [pose[0] + velocity[0] * t, pose[1] + velocity[1] * t];
                if *omega == 0.0 {
                    Placement { p, cos: c0, sin: s0 }
                } else {
                    let (sin, cos) = (pose[2] + omega * t).sin_cos();
                    Placement { p, cos, sin }
                }
            }
            Motion::Sine { pose, axis, amplitude, period, phase } => {
                let offset = amplitude * (2.0 * PI * t / period + phase).sin() / axis[0].hypot(axis[1]);
                Placement { p: [pose[0] + offset * axis[0], pose[1] + offset * axis[1]], cos: c0, sin: s0 }
            }
            Motion::Waypoints { times, poses, after } => {
                let tau = waypoint_local_time(times, *after, t);
                let pose = waypoint_pose_local(times, poses, tau);
                // On a segment of constant angle (or at a waypoint) reuse the waypoint's rotation.
                let i = times.partition_point(|&ti| ti <= tau).clamp(1, times.len() - 1);
                if pose[2] == poses[i][2] {
                    let (cos, sin) = self.angle_trig[i];
                    Placement { p: [pose[0], pose[1]], cos, sin }
                } else if pose[2] == poses[i - 1][2] {
                    let (cos, sin) = self.angle_trig[i - 1];
                    Placement { p: [pose[0], pose[1]], cos, sin }
                } else {
                    Placement::new(pose)
                }
            }
        }
    }

    /// The exact bounding box of the shape at `pose` [m, m, rad].
    pub fn aabb_at_pose(&self, pose: [f64; 3]) -> Aabb {
        let c = [pose[0], pose[1]];
        match &self.geometry {
            Geometry::Circle { radius } => Aabb::around(c, *radius),
            Geometry::Convex(poly) => {
                let (s, co) = pose[2].sin_cos();
                let mut b = Aabb::EMPTY;
                for v in &poly.vertices {
                    let p = [c[0] + co * v[0] - s * v[1], c[1] + s * v[0] + co * v[1]];
                    b = b.union(Aabb { min: p, max: p });
                }
                b
            }
        }
    }

    /// A box \[m\] that contains the obstacle at every time in `[t0, t1]` \[s\]
    /// (`t0 <= t1`; the order is fixed if swapped). Conservative: it never
    /// misses a point the shape covers in the interval; padded by a relative
    /// 1e-9 for rounding. A non-finite end gives [`Obstacle::all_time_aabb`].
    pub fn swept_aabb(&self, t0: f64, t1: f64) -> Aabb {
        if !(t0.is_finite() && t1.is_finite()) {
            return self.all_time;
        }
        let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
        if self.motion.is_static() {
            return pad(self.aabb_at_pose(self.motion.pose_at(0.0)));
        }
        let r = self.bounding_radius;
        let swept = match &self.motion {
            Motion::Static { pose } => self.aabb_at_pose(*pose),
            Motion::Linear { omega, .. } => {
                let (a, b) = (self.motion.pose_at(t0), self.motion.pose_at(t1));
                if *omega == 0.0 {
                    // A translated rigid shape: the union of the end boxes covers the sweep.
                    self.aabb_at_pose(a).union(self.aabb_at_pose(b))
                } else {
                    Aabb::around([a[0], a[1]], r).union(Aabb::around([b[0], b[1]], r))
                }
            }
            Motion::Sine { pose, axis, amplitude, period, phase } => {
                let (lo, hi) = sine_range(2.0 * PI * t0 / period + phase, 2.0 * PI * t1 / period + phase);
                let scale = amplitude / axis[0].hypot(axis[1]);
                let at = |s: f64| [pose[0] + scale * s * axis[0], pose[1] + scale * s * axis[1], pose[2]];
                self.aabb_at_pose(at(lo)).union(self.aabb_at_pose(at(hi)))
            }
            Motion::Rotate { pose, pivot, omega } => {
                let (dx, dy) = (pose[0] - pivot[0], pose[1] - pivot[1]);
                let rho = dx.hypot(dy);
                let a0 = dy.atan2(dx);
                let (lo, hi) = {
                    let (x, y) = (a0 + omega * t0, a0 + omega * t1);
                    if x <= y { (x, y) } else { (y, x) }
                };
                arc_aabb(*pivot, rho, lo, hi).inflated(r)
            }
            Motion::Waypoints { times, poses, after } => self.waypoint_sweep(times, poses, *after, t0, t1),
        };
        pad(swept)
    }

    /// A box \[m\] that contains the obstacle at every time, negative times
    /// included ([`Aabb::EVERYTHING`] for linear traffic that moves).
    pub fn all_time_aabb(&self) -> Aabb {
        self.all_time
    }

    pub(crate) fn bounding_radius(&self) -> f64 {
        self.bounding_radius
    }

    fn compute_all_time_aabb(&self) -> Aabb {
        if self.motion.is_static() {
            return pad(self.aabb_at_pose(self.motion.pose_at(0.0)));
        }
        let r = self.bounding_radius;
        let b = match &self.motion {
            Motion::Linear { pose, velocity, .. } => {
                if velocity[0] == 0.0 && velocity[1] == 0.0 {
                    Aabb::around([pose[0], pose[1]], r)
                } else {
                    return Aabb::EVERYTHING;
                }
            }
            Motion::Sine { pose, axis, amplitude, .. } => {
                let scale = amplitude / axis[0].hypot(axis[1]);
                let at = |s: f64| [pose[0] + scale * s * axis[0], pose[1] + scale * s * axis[1], pose[2]];
                self.aabb_at_pose(at(-1.0)).union(self.aabb_at_pose(at(1.0)))
            }
            Motion::Rotate { pose, pivot, .. } => {
                let rho = (pose[0] - pivot[0]).hypot(pose[1] - pivot[1]);
                Aabb::around(*pivot, rho + r)
            }
            Motion::Waypoints { times, poses, .. } => {
                self.waypoint_sweep(times, poses, After::Hold, times[0], times[times.len() - 1])
            }
            Motion::Static { pose } => self.aabb_at_pose(*pose),
        };
        pad(b)
    }

    /// The waypoint sweep: the poses at the ends of every stretch of local
    /// time the interval visits and at every waypoint inside; positions are
    /// piecewise linear between them. If all those angles are equal the angle
    /// is constant over the interval and exact boxes are unioned, otherwise
    /// discs of the bounding radius.
    fn waypoint_sweep(&self, times: &[f64], poses: &[[f64; 3]], after: After, t0: f64, t1: f64) -> Aabb {
        let (first, last) = (times[0], times[times.len() - 1]);
        let span = last - first;
        let mut stretches: Vec<(f64, f64)> = Vec::with_capacity(4);
        let mut push = |a: f64, b: f64| stretches.push(if a <= b { (a, b) } else { (b, a) });
        if t1 <= first {
            push(first, first);
        } else {
            let ta = t0.max(first);
            match after {
                After::Hold => push(ta.min(last), t1.min(last)),
                After::Loop => {
                    if t1 - ta >= span {
                        push(first, last);
                    } else {
                        let a = waypoint_local_time(times, after, ta);
                        let b = a + (t1 - ta);
                        if b <= last {
                            push(a, b);
                        } else {
                            push(a, last);
                            push(first, (b - span).min(last));
                        }
                    }
                }
                After::Pingpong => {
                    if t1 - ta >= 2.0 * span {
                        push(first, last);
                    } else {
                        // Phase in [0, 4 span): fold at multiples of span.
                        let pa = (ta - first).rem_euclid(2.0 * span);
                        let pb = pa + (t1 - ta);
                        let fold = |p: f64| {
                            let q = p.rem_euclid(2.0 * span);
                            first + if q <= span { q } else { 2.0 * span - q }
                        };
                        let mut p = pa;
                        let mut k = (pa / span).floor() + 1.0;
                        // The phase interval is shorter than 2 span: at most two folds.
                        while k * span < pb {
                            push(fold(p), fold(k * span).clamp(first, last));
                            p = k * span;
                            k += 1.0;
                        }
                        push(fold(p), fold(pb));
                    }
                }
            }
        }
        let mut samples: Vec<[f64; 3]> = Vec::with_capacity(8);
        for &(a, b) in &stretches {
            samples.push(waypoint_pose_local(times, poses, a));
            for (i, &ti) in times.iter().enumerate() {
                if ti > a && ti < b {
                    samples.push(poses[i]);
                }
            }
            samples.push(waypoint_pose_local(times, poses, b));
        }
        let constant_angle = samples.iter().all(|p| p[2] == samples[0][2]);
        let mut out = Aabb::EMPTY;
        for p in &samples {
            out = out.union(if constant_angle {
                self.aabb_at_pose(*p)
            } else {
                Aabb::around([p[0], p[1]], self.bounding_radius)
            });
        }
        out
    }
}

/// Grows a box by the relative rounding pad.
fn pad(b: Aabb) -> Aabb {
    let m = b.min[0].abs().max(b.min[1].abs()).max(b.max[0].abs()).max(b.max[1].abs());
    b.inflated(SWEEP_PAD * (1.0 + m))
}

/// The range `[min, max]` of `sin` over the angle interval `[a, b]` \[rad\].
fn sine_range(a: f64, b: f64) -> (f64, f64) {
    let (a, b) = if a <= b { (a, b) } else { (b, a) };
    if b - a >= TAU {
        return (-1.0, 1.0);
    }
    let (sa, sb) = (a.sin(), b.sin());
    let (mut lo, mut hi) = (sa.min(sb), sa.max(sb));
    if contains_angle(a, b, FRAC_PI_2) {
        hi = 1.0;
    }
    if contains_angle(a, b, -FRAC_PI_2) {
        lo = -1.0;
    }
    (lo, hi)
}

/// True when `target + 2 k pi` lies in `[a, b]` for some integer `k`.
fn contains_angle(a: f64, b: f64, target: f64) -> bool {
    let k = ((a - target) / TAU).ceil();
    target + k * TAU <= b
}

/// The box around the arc of radius `rho` about `c` between angles `lo <= hi` \[rad\].
fn arc_aabb(c: [f64; 2], rho: f64, lo: f64, hi: f64) -> Aabb {
    if hi - lo >= TAU {
        return Aabb::around(c, rho);
    }
    let at = |a: f64| {
        let (s, co) = a.sin_cos();
        let p = [c[0] + rho * co, c[1] + rho * s];
        Aabb { min: p, max: p }
    };
    let mut b = at(lo).union(at(hi));
    for (k, target) in [0.0, FRAC_PI_2, PI, -FRAC_PI_2].into_iter().enumerate() {
        if contains_angle(lo, hi, target) {
            let d = [[rho, 0.0], [0.0, rho], [-rho, 0.0], [0.0, -rho]][k];
            let p = [c[0] + d[0], c[1] + d[1]];
            b = b.union(Aabb { min: p, max: p });
        }
    }
    b
}
