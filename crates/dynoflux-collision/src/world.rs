//! The world: position bounds for the robot's reference point, plus static and
//! moving obstacles, queried for a robot footprint at a time.

use dynoflux_dynamics::{BoxPart, Dynamics, Footprint, MAX_NX};

use crate::aabb::Aabb;
use crate::broad::bvh::Bvh;
use crate::narrow::{self, Contact, RobotBox};
use crate::obstacle::{Obstacle, Placement};

/// The bounds and obstacles of one scenario. Build it with [`World::new`].
///
/// Collision convention: a footprint part collides with an obstacle when the
/// closed shapes share a point (touching counts). A query at a non-finite time
/// or state is answered conservatively: not free, and maximal penetration.
#[derive(Clone, Debug)]
pub struct World {
    min: [f64; 2],
    max: [f64; 2],
    obstacles: Vec<Obstacle>,
    /// Obstacles whose pose never changes, placed once (broad phase: `bvh`).
    fixed: Vec<Fixed>,
    bvh: Bvh,
    /// Indices (into `obstacles`) of the moving obstacles.
    moving: Vec<usize>,
}

/// What is wrong with a world's bounds. Messages name the key (`min`, `max`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum WorldError {
    /// A bound is NaN or infinite.
    #[error("{field} must be finite: {field}[{index}] = {value}")]
    NotFinite {
        /// `min` or `max`.
        field: &'static str,
        /// The axis (0 = x, 1 = y).
        index: usize,
        /// The offending value \[m\].
        value: f64,
    },
    /// A lower bound is not below the upper one.
    #[error("min must be below max: min[{index}] = {min} >= max[{index}] = {max}")]
    EmptyBounds {
        /// The axis (0 = x, 1 = y).
        index: usize,
        /// The lower bound \[m\].
        min: f64,
        /// The upper bound \[m\].
        max: f64,
    },
}

/// The result of a signed-distance query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proximity {
    /// The smallest signed distance \[m\] between a footprint part and an
    /// obstacle (negative: the penetration depth), or the cutoff when every
    /// obstacle is farther than it.
    pub distance: f64,
    /// Index (into [`World::obstacles`]) of the closest obstacle; `None` when
    /// every obstacle is farther than the cutoff.
    pub obstacle: Option<usize>,
    /// `d distance / d state` (first `nx` entries; zero when `obstacle` is
    /// `None`), units 1 for positions, m/rad for angles.
    pub gradient: [f64; MAX_NX],
    /// Unit normal in the world frame from the robot towards the closest
    /// obstacle (zero when `obstacle` is `None`).
    pub normal: [f64; 2],
    /// The witness point \[m\] on the robot part's boundary in the world frame;
    /// the obstacle's matching point is `witness + distance * normal`.
    pub witness: [f64; 2],
}

impl World {
    /// A world with reference-point bounds `[min, max]` \[m\] (finite, `min < max`
    /// on both axes) and the given obstacles (their order is the index used
    /// in answers). Builds the static broad phase.
    ///
    /// ```
    /// use dynoflux_collision::{Motion, Obstacle, Shape, World};
    /// let wall = Obstacle::new(Shape::new_box([0.2, 2.0]).unwrap(), Motion::Static { pose: [2.0, 1.0, 0.0] }).unwrap();
    /// let world = World::new([0.0, 0.0], [4.0, 2.0], vec![wall]).unwrap();
    /// assert!(world.in_bounds(&[1.0, 1.0, 0.0]));
    /// assert!(World::new([0.0, 0.0], [0.0, 2.0], vec![]).is_err());
    /// ```
    pub fn new(min: [f64; 2], max: [f64; 2], obstacles: Vec<Obstacle>) -> Result<World, WorldError> {
        for (field, v) in [("min", min), ("max", max)] {
            for (index, &value) in v.iter().enumerate() {
                if !value.is_finite() {
                    return Err(WorldError::NotFinite { field, index, value });
                }
            }
        }
        for index in 0..2 {
            if min[index] >= max[index] {
                return Err(WorldError::EmptyBounds { index, min: min[index], max: max[index] });
            }
        }
        let mut fixed = Vec::new();
        let mut moving = Vec::new();
        for (index, o) in obstacles.iter().enumerate() {
            if o.is_static() {
                let pose = o.pose_at(0.0);
                fixed.push(Fixed { index, place: Placement::new(pose), aabb: o.all_time_aabb() });
            } else {
                moving.push(index);
            }
        }
        let bvh = Bvh::build(&fixed.iter().map(|f| f.aabb).collect::<Vec<_>>());
        Ok(World { min, max, obstacles, fixed, bvh, moving })
    }

    /// Lower bounds `[x, y]` \[m\] of the reference point.
    pub fn min(&self) -> [f64; 2] {
        self.min
    }

    /// Upper bounds `[x, y]` \[m\] of the reference point.
    pub fn max(&self) -> [f64; 2] {
        self.max
    }

    /// The obstacles, in the order given to [`World::new`].
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// True when the reference point `(x[0], x[1])` \[m\] lies in `[min, max]`
    /// (closed; false for NaN or a slice shorter than 2).
    pub fn in_bounds(&self, x: &[f64]) -> bool {
        let [px, py, ..] = *x else { return false };
        px >= self.min[0] && px <= self.max[0] && py >= self.min[1] && py <= self.max[1]
    }

    /// How far \[m\] the reference point lies outside `[min, max]` (the larger
    /// axis excess), 0 inside, infinite for NaN or a slice shorter than 2.
    pub fn bounds_violation(&self, x: &[f64]) -> f64 {
        match x.get(..2) {
            Some(p) => dynoflux_dynamics::box_violation(p, &self.min, &self.max),
            None => f64::INFINITY,
        }
    }

    /// True when the state is inside the bounds and its footprint is free at
    /// time `t` \[s\]. Not free when `x` (its first `nx` entries) or `t` is not
    /// finite, or `x` is shorter than `nx`.
    pub fn is_free(&self, model: &dyn Dynamics, x: &[f64], t: f64) -> bool {
        self.in_bounds(x) && valid_state(model, x) && self.footprint_free(&model.footprint(x), t)
    }

    /// True when no footprint part touches an obstacle at time `t` \[s\]
    /// (bounds are not checked). Not free for a non-finite `t` or part pose.
    pub fn footprint_free(&self, fp: &Footprint, t: f64) -> bool {
        let Some(parts) = Parts::new(fp) else { return false };
        t.is_finite() && !self.parts_collide(&parts, t, &self.fixed_candidates_all(), &self.moving)
    }

    /// The signed distance at time `t` \[s\] between the footprint at `x` and the
    /// obstacles (not the bounds), with its gradient with respect to the state.
    ///
    /// The distance is the minimum over footprint parts and obstacles. Obstacles
    /// farther than `cutoff` \[m\] are skipped: if all are, the answer is
    /// `distance = cutoff`, `obstacle = None`, zero gradient (pass
    /// `f64::INFINITY` for the plain minimum; a NaN cutoff counts as infinite).
    ///
    /// Gradient: the envelope theorem on the separating-direction form of the
    /// signed distance gives, for the part pose `(px, py, angle)`,
    /// `d/d(px, py) = -normal` and `d/d angle = -(witness - centre) x normal`,
    /// chained with the part's `pose_jacobian`. This is analytic everywhere;
    /// it is one of several valid one-sided derivatives where the distance is
    /// not smooth (two features equally close, or parallel faces in contact),
    /// where the midpoint of the tied face is used. A non-finite state or time
    /// gives `distance = -inf`, `obstacle = None`, zero gradient.
    pub fn signed_distance(&self, model: &dyn Dynamics, x: &[f64], t: f64, cutoff: f64) -> Proximity {
        if !valid_state(model, x) {
            return Proximity::invalid();
        }
        self.footprint_signed_distance(&model.footprint(x), t, cutoff)
    }

    /// [`World::signed_distance`] for a footprint (the gradient is chained with
    /// the parts' `pose_jacobian`, so it is with respect to the state that
    /// produced `fp`).
    pub fn footprint_signed_distance(&self, fp: &Footprint, t: f64, cutoff: f64) -> Proximity {
        let Some(parts) = Parts::new(fp) else { return Proximity::invalid() };
        if !t.is_finite() {
            return Proximity::invalid();
        }
        let cutoff = if cutoff.is_nan() { f64::INFINITY } else { cutoff };
        let query = if cutoff.is_finite() { parts.aabb.inflated(cutoff.max(0.0)) } else { Aabb::EVERYTHING };
        // Gather (part, obstacle) pairs with a lower bound of their signed
        // distance, then refine them lazily in increasing order of the bound
        // until the smallest bound is no better than the best distance found:
        // a moving obstacle is first bounded by its all-time box and only
        // placed at `t` (trigonometry) when that bound is competitive.
        let mut pairs: Vec<Pair> = Vec::with_capacity(24);
        self.bvh.any(&query, |k| {
            let f = &self.fixed[k];
            let radius = self.obstacles[f.index].bounding_radius();
            for (j, part) in parts.iter().enumerate() {
                let lower = (dist2(part.center, f.place.p).sqrt() - part.radius - radius)
                    .max(aabb_lower_bound(&part.aabb, &f.aabb));
                if lower < cutoff {
                    pairs.push(Pair { lower, index: f.index, part: j, place: Some(f.place) });
                }
            }
            false
        });
        for &i in &self.moving {
            let all_time = self.obstacles[i].all_time_aabb();
            if all_time.overlaps(&query) {
                for (j, part) in parts.iter().enumerate() {
                    let lower = aabb_lower_bound(&part.aabb, &all_time);
                    if lower < cutoff {
                        pairs.push(Pair { lower, index: i, part: j, place: None });
                    }
                }
            }
        }
        let mut best = Closest { distance: cutoff, obstacle: None, part: 0, contact: None, place: None };
        while let Some(k) = (0..pairs.len()).min_by(|&a, &b| pairs[a].lower.total_cmp(&pairs[b].lower)) {
            if pairs[k].lower >= best.distance {
                break;
            }
            let pair = &mut pairs[k];
            let part = &parts.parts[pair.part];
            let o = &self.obstacles[pair.index];
            match pair.place {
                None => {
                    let place = o.placement_at(t);
                    let disc = dist2(part.center, place.p).sqrt() - part.radius - o.bounding_radius();
                    pair.lower = pair.lower.max(disc);
                    pair.place = Some(place);
                }
                Some(place) => {
                    let contact = narrow::signed_distance(&o.geometry, &part.in_frame(&place));
                    if contact.distance < best.distance {
                        best = Closest {
                            distance: contact.distance,
                            obstacle: Some(pair.index),
                            part: pair.part,
                            contact: Some(contact),
                            place: Some(place),
                        };
                    }
                    // Done with this pair.
                    pairs.swap_remove(k);
                }
            }
        }
        best.into_proximity(fp.parts())
    }

    /// The largest penetration depth \[m\] (>= 0, 0 when free) over footprint
    /// parts and obstacles at time `t` \[s\], bounds not included. Infinite for a
    /// non-finite state or time.
    pub fn penetration(&self, model: &dyn Dynamics, x: &[f64], t: f64) -> f64 {
        if !valid_state(model, x) {
            return f64::INFINITY;
        }
        self.footprint_penetration(&model.footprint(x), t)
    }

    /// [`World::penetration`] for a footprint.
    pub fn footprint_penetration(&self, fp: &Footprint, t: f64) -> f64 {
        let Some(parts) = Parts::new(fp) else { return f64::INFINITY };
        if !t.is_finite() {
            return f64::INFINITY;
        }
        self.parts_penetration(&parts, t, &self.fixed_candidates_all(), &self.moving)
    }

    /// The index of the first state `k` of `states` (flat, `nx` each, at time
    /// `t0 + k * dt` \[s\]) that is out of bounds, not finite, or in collision;
    /// `None` when all are free. This is how a motion primitive is checked:
    /// the broad phase runs once for the whole sequence (the states' union box
    /// against the static tree and against each moving obstacle's box swept
    /// over the sequence's time span), then the states are tested in order
    /// with an early exit. A trailing partial state is ignored.
    pub fn first_collision(&self, model: &dyn Dynamics, states: &[f64], t0: f64, dt: f64) -> Option<usize> {
        let nx = model.nx();
        let n = states.len() / nx;
        if n == 0 {
            return None;
        }
        if !(t0.is_finite() && dt.is_finite()) {
            return Some(0);
        }
        let mut all = Vec::with_capacity(n);
        let mut union = Aabb::EMPTY;
        for (k, x) in states.chunks_exact(nx).enumerate() {
            if !(self.in_bounds(x) && valid_state(model, x)) {
                // States after the first bad one cannot matter; stop collecting there.
                return self.first_colliding(&all, union, t0, dt).or(Some(k));
            }
            match Parts::new(&model.footprint(x)) {
                Some(p) => {
                    union = union.union(p.aabb);
                    all.push(p);
                }
                None => return self.first_colliding(&all, union, t0, dt).or(Some(k)),
            }
        }
        self.first_colliding(&all, union, t0, dt)
    }

    /// The largest penetration depth \[m\] between two consecutive states `a`
    /// (at `t_a`) and `b` (at `t_a + dt`): `substeps` intermediate states
    /// `model.interpolate(a, b, s)` at `s = i / (substeps + 1)`, `i = 1..=substeps`,
    /// checked against the obstacles at `t_a + s * dt` (the end states
    /// themselves are not included; bounds are not checked). 0 when free or
    /// `substeps = 0`; infinite for non-finite input.
    pub fn max_penetration_on_segment(
        &self,
        model: &dyn Dynamics,
        a: &[f64],
        b: &[f64],
        t_a: f64,
        dt: f64,
        substeps: usize,
    ) -> f64 {
        let nx = model.nx();
        if !(valid_state(model, a) && valid_state(model, b) && t_a.is_finite() && dt.is_finite()) {
            return f64::INFINITY;
        }
        let mut x = [0.0; MAX_NX];
        let mut all = Vec::with_capacity(substeps.min(1024));
        let mut union = Aabb::EMPTY;
        for i in 1..=substeps {
            let s = i as f64 / (substeps + 1) as f64;
            model.interpolate(a, b, s, &mut x[..nx]);
            let Some(p) = Parts::new(&model.footprint(&x[..nx])) else { return f64::INFINITY };
            union = union.union(p.aabb);
            all.push((s, p));
        }
        if all.is_empty() {
            return 0.0;
        }
        let fixed = self.fixed_candidates(&union);
        let moving = self.moving_candidates(&union, t_a, t_a + dt);
        all.iter().map(|(s, p)| self.parts_penetration(p, t_a + s * dt, &fixed, &moving)).fold(0.0, f64::max)
    }

    // ---- Internals ---------------------------------------------------------

    fn first_colliding(&self, all: &[Parts], union: Aabb, t0: f64, dt: f64) -> Option<usize> {
        if all.is_empty() {
            return None;
        }
        // t0 + k * dt is monotone in k, so every state time lies in [t0, t_end].
        let t_end = t0 + (all.len() - 1) as f64 * dt;
        let fixed = self.fixed_candidates(&union);
        let moving = self.moving_candidates(&union, t0.min(t_end), t0.max(t_end));
        all.iter().enumerate().position(|(k, p)| self.parts_collide(p, t0 + k as f64 * dt, &fixed, &moving))
    }

    /// All static obstacles, as candidate list (indices into `fixed`).
    fn fixed_candidates_all(&self) -> Candidates {
        Candidates::All
    }

    fn fixed_candidates(&self, query: &Aabb) -> Candidates {
        let mut list = Vec::new();
        self.bvh.any(query, |k| {
            list.push(k);
            false
        });
        Candidates::List(list)
    }

    fn moving_candidates(&self, query: &Aabb, t0: f64, t1: f64) -> Vec<usize> {
        self.moving.iter().copied().filter(|&i| self.obstacles[i].swept_aabb(t0, t1).overlaps(query)).collect()
    }

    fn parts_collide(&self, parts: &Parts, t: f64, fixed: &Candidates, moving: &[usize]) -> bool {
        let hit_fixed = |k: usize| {
            let f = &self.fixed[k];
            let geometry = &self.obstacles[f.index].geometry;
            parts.iter().any(|p| p.aabb.overlaps(&f.aabb) && narrow::overlaps(geometry, &p.in_frame(&f.place)))
        };
        let fixed_hit = match fixed {
            Candidates::All => self.bvh.any(&parts.aabb, hit_fixed),
            Candidates::List(list) => list.iter().any(|&k| hit_fixed(k)),
        };
        if fixed_hit {
            return true;
        }
        moving.iter().any(|&i| {
            let o = &self.obstacles[i];
            if !o.all_time_aabb().overlaps(&parts.aabb) {
                return false;
            }
            let place = o.placement_at(t);
            parts.iter().any(|p| {
                let reach = p.radius + o.bounding_radius();
                dist2(p.center, place.p) <= reach * reach && narrow::overlaps(&o.geometry, &p.in_frame(&place))
            })
        })
    }

    fn parts_penetration(&self, parts: &Parts, t: f64, fixed: &Candidates, moving: &[usize]) -> f64 {
        let mut deepest = 0.0f64;
        let mut visit_fixed = |k: usize| {
            let f = &self.fixed[k];
            let geometry = &self.obstacles[f.index].geometry;
            for p in parts.iter() {
                if p.aabb.overlaps(&f.aabb) {
                    deepest = deepest.max(narrow::penetration(geometry, &p.in_frame(&f.place)));
                }
            }
            false
        };
        match fixed {
            Candidates::All => {
                self.bvh.any(&parts.aabb, &mut visit_fixed);
            }
            Candidates::List(list) => {
                for &k in list {
                    visit_fixed(k);
                }
            }
        }
        for &i in moving {
            let o = &self.obstacles[i];
            if !o.all_time_aabb().overlaps(&parts.aabb) {
                continue;
            }
            let place = o.placement_at(t);
            for p in parts.iter() {
                let reach = p.radius + o.bounding_radius();
                if dist2(p.center, place.p) <= reach * reach {
                    deepest = deepest.max(narrow::penetration(&o.geometry, &p.in_frame(&place)));
                }
            }
        }
        deepest
    }
}

/// A static obstacle placed once.
#[derive(Clone, Debug)]
struct Fixed {
    index: usize,
    place: Placement,
    aabb: Aabb,
}

/// Which static obstacles a query considers.
enum Candidates {
    /// Ask the tree per query.
    All,
    /// A precomputed list (indices into `fixed`).
    List(Vec<usize>),
}

/// A footprint part in the world frame, with its rotation, box and disc bound.
#[derive(Clone, Copy, Debug)]
struct Part {
    center: [f64; 2],
    cos: f64,
    sin: f64,
    half: [f64; 2],
    aabb: Aabb,
    radius: f64,
}

impl Part {
    fn new(b: &BoxPart) -> Part {
        let (sin, cos) = b.pose[2].sin_cos();
        let half = [0.5 * b.size[0], 0.5 * b.size[1]];
        let ex = half[0] * cos.abs() + half[1] * sin.abs();
        let ey = half[0] * sin.abs() + half[1] * cos.abs();
        let center = [b.pose[0], b.pose[1]];
        Part {
            center,
            cos,
            sin,
            half,
            aabb: Aabb { min: [center[0] - ex, center[1] - ey], max: [center[0] + ex, center[1] + ey] },
            radius: (half[0] * half[0] + half[1] * half[1]).sqrt(),
        }
    }

    /// This box in the frame of an obstacle placed at `place`.
    #[inline]
    fn in_frame(&self, place: &Placement) -> RobotBox {
        let d = [self.center[0] - place.p[0], self.center[1] - place.p[1]];
        RobotBox {
            c: [place.cos * d[0] + place.sin * d[1], -place.sin * d[0] + place.cos * d[1]],
            u: [self.cos * place.cos + self.sin * place.sin, self.sin * place.cos - self.cos * place.sin],
            half: self.half,
        }
    }
}

/// The parts of one footprint with their union box.
#[derive(Clone, Copy, Debug)]
struct Parts {
    parts: [Part; 2],
    len: usize,
    aabb: Aabb,
}

impl Parts {
    /// `None` when a part pose or size is not finite.
    fn new(fp: &Footprint) -> Option<Parts> {
        let src = fp.parts();
        if src.iter().any(|b| !(finite(&b.pose) && finite(&b.size))) || src.is_empty() {
            return None;
        }
        let first = Part::new(&src[0]);
        let mut parts = [first, first];
        let mut aabb = first.aabb;
        for (k, b) in src.iter().enumerate().skip(1).take(1) {
            parts[k] = Part::new(b);
            aabb = aabb.union(parts[k].aabb);
        }
        Some(Parts { parts, len: src.len().min(2), aabb })
    }

    fn iter(&self) -> std::slice::Iter<'_, Part> {
        self.parts[..self.len].iter()
    }
}

/// A (footprint part, obstacle) pair of a signed-distance query with a lower
/// bound \[m\] of its signed distance.
struct Pair {
    lower: f64,
    index: usize,
    part: usize,
    /// The obstacle's placement at the query time, once computed.
    place: Option<Placement>,
}

/// A lower bound \[m\] of the signed distance between shapes inside two boxes:
/// the gap between the boxes when apart; when they overlap, minus the smaller
/// overlap along x or y (separating the boxes separates the shapes, so the
/// penetration depth is at most that).
fn aabb_lower_bound(a: &Aabb, b: &Aabb) -> f64 {
    let gx = (b.min[0] - a.max[0]).max(a.min[0] - b.max[0]);
    let gy = (b.min[1] - a.max[1]).max(a.min[1] - b.max[1]);
    if gx > 0.0 || gy > 0.0 {
        let (x, y) = (gx.max(0.0), gy.max(0.0));
        (x * x + y * y).sqrt()
    } else {
        gx.max(gy)
    }
}

/// The best candidate so far of a signed-distance query.
struct Closest {
    distance: f64,
    obstacle: Option<usize>,
    part: usize,
    contact: Option<Contact>,
    place: Option<Placement>,
}

impl Closest {
    fn into_proximity(self, parts: &[BoxPart]) -> Proximity {
        let mut out = Proximity {
            distance: self.distance,
            obstacle: None,
            gradient: [0.0; MAX_NX],
            normal: [0.0; 2],
            witness: [0.0; 2],
        };
        let (Some(index), Some(contact), Some(place)) = (self.obstacle, self.contact, self.place) else { return out };
        let part = &parts[self.part];
        let n = place.dir_to_world(contact.normal);
        let w = place.point_to_world(contact.witness);
        let r = [w[0] - part.pose[0], w[1] - part.pose[1]];
        let d_pose = [-n[0], -n[1], -(r[0] * n[1] - r[1] * n[0])];
        for (j, g) in out.gradient.iter_mut().enumerate() {
            *g = (0..3).map(|row| d_pose[row] * part.pose_jacobian[row][j]).sum();
        }
        out.obstacle = Some(index);
        out.normal = n;
        out.witness = w;
        out
    }
}

impl Proximity {
    fn invalid() -> Proximity {
        Proximity {
            distance: f64::NEG_INFINITY,
            obstacle: None,
            gradient: [0.0; MAX_NX],
            normal: [0.0; 2],
            witness: [0.0; 2],
        }
    }
}

/// Squared distance \[m^2\] (plain arithmetic: `hypot` is slow and its overflow care is not needed here).
#[inline]
fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1]];
    d[0] * d[0] + d[1] * d[1]
}

/// True when `x` has at least `nx` entries and those are finite.
#[inline]
fn valid_state(model: &dyn Dynamics, x: &[f64]) -> bool {
    x.get(..model.nx()).is_some_and(finite)
}

#[inline]
fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}
