//! A certified lower bound on the arrival time of a scenario: the earliest
//! time at which any trajectory of the real robot can reach the goal.
//!
//! # The relaxation
//!
//! Every trajectory of the robot (the model's exact dynamics, its control and
//! state bounds, collision-free at every state and sub-step time, ending
//! within the goal tolerance) is also a trajectory of a simpler system:
//! - the robot is its reference point `(x, y)`, moving along the straight
//!   segments between states at most as fast as the model's bounds allow
//!   ([`SpeedLimit`]: a Euclidean speed for the unicycles and the car, a bound
//!   per axis for the rotor), anywhere in the world box (grown by the
//!   checker's bound tolerance);
//! - an obstacle blocks the point where the largest disc about the reference
//!   point that the footprint contains at every heading (radius `r_in`)
//!   would penetrate it by more than the checker's tolerance: where the
//!   point's signed distance to the obstacle is below `r_in - 0.01` m;
//! - the goal is every position within `goal_tolerance / w` of the goal's,
//!   `w` being the model distance's weight on position; the start is every
//!   position within the checker's start tolerance of the start's.
//!
//! # The reachability computation
//!
//! Time is cut into slabs of whole model steps. A grid over the world box
//! holds `R_s`, a set of cells that contains the point at the slab boundary
//! `t_s` of every relaxed trajectory. One slab: the cells within the slab's
//! reach `v tau` of `R_s` (measured between whole cells, so never too far),
//! restricted to those connected to `R_s` through cells that are not covered
//! by one grown obstacle during the whole slab, minus the cells covered at
//! `t_{s+1}`, minus the cells farther from the start than `v t_{s+1}` (the
//! exact free-space limit, which keeps the bound tight where nothing is in
//! the way). A cell counts as covered only when it lies entirely inside one
//! grown obstacle (all four corners: the grown obstacles are convex), and
//! covered during a slab only with the margin that the obstacle's fastest
//! point could travel in half a slab. Every step only drops cells that no
//! trajectory can occupy, so the sets over-approximate the reachable sets,
//! and the first time the goal region can be reached is a lower bound
//! [`ArrivalBound::t_lb`] on every arrival time. Rounded up to the model's
//! `dt` grid, it bounds the cost `c = K dt` of every solution.
//!
//! Invariant: the bound is never above the arrival time of a trajectory that
//! satisfies the model exactly and passes the checker's collision, bounds and
//! goal tests. The checker also accepts dynamics defects of up to 1e-2 per
//! step, which are not modelled (a trajectory exploiting them is not one of
//! the real robot). Boundary: [`arrival_lower_bound`], [`BoundOptions`],
//! [`ArrivalBound`], [`Relaxation`].

use dynoflux_collision::Obstacle;
use dynoflux_dynamics::SpeedLimit;

use crate::check::{BOUND_TOLERANCE, PENETRATION_TOLERANCE, START_TOLERANCE};
use crate::scenario::Scenario;

/// Resolution and horizon of the computation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundOptions {
    /// Time [s] beyond which the search stops; an instance whose goal is not
    /// reachable before it gets `t_lb = horizon` and `reached = false` (still a
    /// lower bound). Default 300 s, the planners' horizon.
    pub horizon: f64,
    /// Slabs the world's diagonal is cut into at the robot's top speed: the
    /// slab length is about `diagonal / (v slabs_per_diagonal)`, in whole
    /// model steps. Default 25.
    pub slabs_per_diagonal: usize,
    /// Grid cells per slab reach `v tau`; more cells, less slack (the grid
    /// loses up to about one cell per slab where the free-space limit does
    /// not apply). Default 10.
    pub cells_per_reach: usize,
    /// Ignore the moving obstacles (the static bound). Default false.
    pub static_only: bool,
}

impl Default for BoundOptions {
    fn default() -> Self {
        BoundOptions { horizon: 300.0, slabs_per_diagonal: 25, cells_per_reach: 10, static_only: false }
    }
}

/// The relaxed robot: what the bound assumes about the real one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Relaxation {
    /// The reference point's speed limit [m/s].
    pub speed: SpeedLimit,
    /// Radius [m] of the largest disc about the reference point inside the
    /// footprint at every heading.
    pub inner_radius: f64,
    /// Position tolerance [m] of the goal region.
    pub goal_radius: f64,
    /// Position tolerance [m] of the start.
    pub start_radius: f64,
}

impl Relaxation {
    /// The relaxation of `scenario`'s robot.
    pub fn of(scenario: &Scenario) -> Relaxation {
        let model = scenario.model();
        let speed = scenario.robot().reference_speed_limit();
        // The footprint's parts are rigid boxes at a fixed distance from the
        // reference point (true for all four robots), so the disc found at
        // the start state is inside the footprint at every heading.
        let (x, y) = (scenario.start()[0], scenario.start()[1]);
        let inner_radius = model
            .footprint(scenario.start())
            .parts()
            .iter()
            .map(|p| 0.5 * p.size[0].min(p.size[1]) - (p.pose[0] - x).hypot(p.pose[1] - y))
            .fold(0.0, f64::max);
        // d_Q = w |dp| + (other terms >= 0): the weight on position, measured.
        let goal = scenario.goal();
        let mut shifted = goal.to_vec();
        shifted[0] += 1.0;
        let w = model.distance(goal, &shifted);
        Relaxation {
            speed,
            inner_radius,
            goal_radius: scenario.goal_tolerance() / w,
            start_radius: START_TOLERANCE / w,
        }
    }
}

/// The result of [`arrival_lower_bound`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArrivalBound {
    /// The lower bound [s] on the arrival time (and on the cost `K dt`),
    /// rounded up to the model's `dt` grid; `horizon` when the goal was not
    /// reached before it, infinite when the reachable set became empty.
    pub t_lb: f64,
    /// True when the goal region was reached before the horizon.
    pub reached: bool,
    /// The free-space limit [s]: the distance from the start region to the
    /// goal region at the top speed, ignoring every obstacle.
    pub t_free: f64,
    /// Slab length [s].
    pub slab: f64,
    /// Grid cell side [m].
    pub cell: f64,
    /// Slabs computed.
    pub slabs: usize,
    /// Grid size in cells `[nx, ny]`.
    pub grid: [usize; 2],
}

/// Most parts a slab is cut into for the covered-during-the-slab test.
const MAX_PIECES: usize = 8;

/// Cell flag: in the current set.
const IN_SET: u8 = 1;
/// Cell flag: within reach and connected to the current set this slab.
const CONNECTED: u8 = 2;

/// `t` \[s\] rounded up to the model's grid of `dt` \[s\] (a time a hair
/// above a grid point, from floating-point noise, stays on it).
fn up_to_grid(t: f64, dt: f64) -> f64 {
    (t / dt - 1e-9).ceil().max(0.0) * dt
}

/// The lower bound on the arrival time of `scenario` (see the module docs).
///
/// ```
/// use dynoflux_scenario::{Scenario, bound::{BoundOptions, arrival_lower_bound}};
/// let s = Scenario::from_toml_str(
///     r#"
///     name = "demo"
///     description = "an empty room"
///     robot = "unicycle1"
///     start = [1.0, 1.0, 0.0]
///     goal = [5.0, 1.0, 0.0]
///     [world]
///     min = [0.0, 0.0]
///     max = [6.0, 2.0]
///     "#,
///     "demo.toml",
/// )
/// .unwrap();
/// let b = arrival_lower_bound(&s, &BoundOptions::default());
/// // 4 m at 0.5 m/s, less the goal tolerance of 0.3 m.
/// assert!(b.reached && (b.t_lb - 7.4).abs() < 0.1 + 1e-9);
/// ```
pub fn arrival_lower_bound(scenario: &Scenario, options: &BoundOptions) -> ArrivalBound {
    let relax = Relaxation::of(scenario);
    let dt = scenario.model().dt();
    let world = scenario.world();
    let margin = BOUND_TOLERANCE;
    let lo = [world.min()[0] - margin, world.min()[1] - margin];
    let hi = [world.max()[0] + margin, world.max()[1] + margin];
    let v = relax.speed.value();
    let metric = Metric::of(relax.speed);
    let start = [scenario.start()[0], scenario.start()[1]];
    let goal = [scenario.goal()[0], scenario.goal()[1]];

    // The free-space limit, exact.
    let gap = (metric.point_distance(start, goal) - relax.goal_radius - relax.start_radius).max(0.0);
    let t_free = gap / v;

    // Without obstacles there is nothing for the grid to add to the
    // free-space limit (a straight line inside the world's rectangle, which
    // is convex), so it is the bound, and costs nothing to compute.
    // As in the grid search, a goal at or beyond the horizon is not reached.
    let has_obstacles = world.obstacles().iter().any(|o| !options.static_only || o.is_static());
    if !has_obstacles {
        let (t_lb, reached) = (up_to_grid(t_free, dt), t_free < options.horizon);
        return ArrivalBound { t_lb, reached, t_free, slab: 0.0, cell: 0.0, slabs: 0, grid: [0, 0] };
    }

    // Slab and cell sizes.
    let diagonal = (hi[0] - lo[0]).hypot(hi[1] - lo[1]);
    let steps = ((diagonal / (v * options.slabs_per_diagonal.max(1) as f64)) / dt).round().max(1.0) as usize;
    let tau = steps as f64 * dt;
    let reach = v * tau;
    let mut h = reach / options.cells_per_reach.max(1) as f64;
    // Keep the grid to a few hundred thousand cells; a coarser grid is as sound.
    const MAX_CELLS: f64 = 600_000.0;
    let cells = (hi[0] - lo[0]) * (hi[1] - lo[1]) / (h * h);
    if cells > MAX_CELLS {
        h *= (cells / MAX_CELLS).sqrt();
    }
    let grid = Grid::new(lo, hi, h);

    let blocking = relax.inner_radius - PENETRATION_TOLERANCE;
    let obstacles: Vec<&Obstacle> =
        world.obstacles().iter().filter(|o| !options.static_only || o.is_static()).collect();
    let (statics, moving): (Vec<&Obstacle>, Vec<&Obstacle>) = obstacles.into_iter().partition(|o| o.is_static());
    let speeds: Vec<f64> = moving.iter().map(|o| o.max_point_speed()).collect();

    // Static cover, once.
    let mut static_cover = vec![false; grid.len()];
    for o in &statics {
        grid.for_each_covered(o, 0.0, blocking, |c| static_cover[c] = true);
    }
    // Distance from the start region to every cell, for the free-space limit.
    let from_start: Vec<f64> =
        (0..grid.len()).map(|c| (metric.point_cell_distance(start, &grid, c) - relax.start_radius).max(0.0)).collect();
    let goal_cells: Vec<usize> = (0..grid.len())
        .filter(|&c| Metric::Euclidean.point_cell_distance(goal, &grid, c) <= relax.goal_radius)
        .collect();
    let stencil = Stencil::new(metric, reach, h);

    // Per-cell state: membership of the current set, and "connected this slab".
    let mut flags = vec![0u8; grid.len()];
    let mut dist = vec![f64::INFINITY; grid.len()];
    let mut wall_count = vec![0u8; grid.len()];
    let mut stamp = vec![0u32; grid.len()];
    let mut stamp_id = 0u32;
    let mut next_cover = vec![false; grid.len()];
    for o in &moving {
        grid.for_each_covered(o, 0.0, blocking, |c| next_cover[c] = true);
    }
    let mut current: Vec<usize> =
        (0..grid.len()).filter(|&c| from_start[c] <= 0.0 && !static_cover[c] && !next_cover[c]).collect();
    // A valid start is free, so its cell is never entirely covered; the
    // fallback only keeps the set non-empty for a start the loader let through.
    if current.is_empty() {
        current.push(grid.cell_of(start));
    }
    let mut connected: Vec<usize> = Vec::new();
    let mut touched: Vec<usize> = Vec::new();
    let mut slabs = 0;
    let finish = |t: f64, reached: bool, slabs: usize| ArrivalBound {
        t_lb: if t.is_finite() { up_to_grid(t.max(t_free), dt) } else { t },
        reached,
        t_free,
        slab: tau,
        cell: h,
        slabs,
        grid: [grid.nx, grid.ny],
    };
    loop {
        let t0 = slabs as f64 * tau;
        if t0 >= options.horizon {
            return finish(options.horizon, false, slabs);
        }
        if current.is_empty() {
            return finish(f64::INFINITY, false, slabs);
        }
        let t1 = t0 + tau;
        slabs += 1;
        // 1. Distances to the current set within the reach: stamp the stencil
        //    from its boundary cells (a segment from an interior cell leaves
        //    the set through a boundary cell, which is at least as close).
        for &c in &current {
            flags[c] |= IN_SET;
            dist[c] = 0.0;
            touched.push(c);
        }
        for &c in &current {
            if !grid.is_boundary(c, &flags) {
                continue;
            }
            let (ci, cj) = grid.ij(c);
            for &(di, dj, d) in &stencil.offsets {
                if let Some(n) = grid.index(ci as isize + di, cj as isize + dj)
                    && d < dist[n]
                {
                    if dist[n].is_infinite() {
                        touched.push(n);
                    }
                    dist[n] = d;
                }
            }
        }
        // 2. Cells covered during the whole slab, and at its end. The slab is
        //    cut into `pieces` parts; a cell is covered during a part when its
        //    corners are deeper inside a grown obstacle at the part's middle
        //    than the obstacle's fastest point travels in half a part, and
        //    during the slab when it is covered (by any obstacle) in every part.
        wall_count.fill(0);
        next_cover.fill(false);
        let fastest = speeds.iter().copied().filter(|s| s.is_finite()).fold(0.0, f64::max);
        let pieces = if blocking > 0.0 { ((fastest * tau / blocking).ceil() as usize).clamp(1, MAX_PIECES) } else { 1 };
        let part = tau / pieces as f64;
        for k in 0..pieces {
            stamp_id += 1;
            let mid = t0 + (k as f64 + 0.5) * part;
            for (o, &speed) in moving.iter().zip(&speeds) {
                if speed.is_finite() {
                    grid.for_each_covered(o, mid, blocking - speed * 0.5 * part, |c| {
                        if stamp[c] != stamp_id {
                            stamp[c] = stamp_id;
                            wall_count[c] += 1;
                        }
                    });
                }
            }
        }
        for o in &moving {
            grid.for_each_covered(o, t1, blocking, |c| next_cover[c] = true);
        }
        // 3. Within the reach and connected to the set through cells that are
        //    not covered during the whole slab (8-neighbours: consecutive
        //    checked points of a trajectory are closer than a cell).
        let blocked = |c: usize| wall_count[c] as usize == pieces || static_cover[c];
        connected.clear();
        for &c in &current {
            if !blocked(c) {
                flags[c] |= CONNECTED;
                connected.push(c);
            }
        }
        let mut head = 0;
        while head < connected.len() {
            let c = connected[head];
            head += 1;
            let (ci, cj) = grid.ij(c);
            for (di, dj) in NEIGHBOURS {
                if let Some(n) = grid.index(ci as isize + di, cj as isize + dj)
                    && flags[n] & CONNECTED == 0
                    && dist[n] <= reach
                    && !blocked(n)
                {
                    flags[n] |= CONNECTED;
                    connected.push(n);
                }
            }
        }
        // 4. The goal: the earliest time within the slab at which a connected
        //    goal cell can be entered.
        let arrival = goal_cells
            .iter()
            .filter(|&&g| flags[g] & CONNECTED != 0)
            .map(|&g| (t0 + dist[g] / v).max(from_start[g] / v))
            .fold(f64::INFINITY, f64::min);
        if arrival.is_finite() {
            return finish(arrival, true, slabs);
        }
        // 5. The next set: connected, not covered at t1, within the
        //    free-space limit. Then reset the per-slab state.
        let next: Vec<usize> =
            connected.iter().copied().filter(|&c| !next_cover[c] && from_start[c] <= v * t1).collect();
        for &c in touched.iter().chain(&connected) {
            dist[c] = f64::INFINITY;
            flags[c] = 0;
        }
        touched.clear();
        current = next;
    }
}

/// The eight neighbours of a cell.
const NEIGHBOURS: [(isize, isize); 8] = [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)];

/// How distances are measured: Euclidean, or Chebyshev for a per-axis limit.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Metric {
    Euclidean,
    Chebyshev,
}

impl Metric {
    fn of(speed: SpeedLimit) -> Metric {
        match speed {
            SpeedLimit::Euclidean(_) => Metric::Euclidean,
            SpeedLimit::PerAxis(_) => Metric::Chebyshev,
        }
    }

    fn norm(self, dx: f64, dy: f64) -> f64 {
        match self {
            Metric::Euclidean => dx.hypot(dy),
            Metric::Chebyshev => dx.abs().max(dy.abs()),
        }
    }

    fn point_distance(self, a: [f64; 2], b: [f64; 2]) -> f64 {
        self.norm(a[0] - b[0], a[1] - b[1])
    }

    /// Distance from `p` to the nearest point of cell `c`.
    fn point_cell_distance(self, p: [f64; 2], grid: &Grid, c: usize) -> f64 {
        let (i, j) = grid.ij(c);
        let x0 = grid.lo[0] + i as f64 * grid.h;
        let y0 = grid.lo[1] + j as f64 * grid.h;
        let dx = (x0 - p[0]).max(0.0).max(p[0] - (x0 + grid.h));
        let dy = (y0 - p[1]).max(0.0).max(p[1] - (y0 + grid.h));
        self.norm(dx, dy)
    }
}

/// Cell offsets within a reach, with the smallest distance between the two
/// cells' points (so a move of length `reach` never leaves the stencil).
struct Stencil {
    offsets: Vec<(isize, isize, f64)>,
}

impl Stencil {
    fn new(metric: Metric, reach: f64, h: f64) -> Stencil {
        let k = (reach / h).ceil() as isize + 1;
        let mut offsets = Vec::new();
        for dj in -k..=k {
            for di in -k..=k {
                let gap = |d: isize| (d.abs() - 1).max(0) as f64 * h;
                let d = metric.norm(gap(di), gap(dj));
                if d <= reach {
                    offsets.push((di, dj, d));
                }
            }
        }
        Stencil { offsets }
    }
}

/// A uniform grid over a box: cell `(i, j)` spans
/// `[lo + i h, lo + (i + 1) h] x [lo + j h, lo + (j + 1) h]`.
struct Grid {
    lo: [f64; 2],
    h: f64,
    nx: usize,
    ny: usize,
}

impl Grid {
    fn new(lo: [f64; 2], hi: [f64; 2], h: f64) -> Grid {
        let nx = ((hi[0] - lo[0]) / h).ceil().max(1.0) as usize;
        let ny = ((hi[1] - lo[1]) / h).ceil().max(1.0) as usize;
        Grid { lo, h, nx, ny }
    }

    fn len(&self) -> usize {
        self.nx * self.ny
    }

    fn ij(&self, c: usize) -> (usize, usize) {
        (c % self.nx, c / self.nx)
    }

    fn index(&self, i: isize, j: isize) -> Option<usize> {
        (i >= 0 && j >= 0 && (i as usize) < self.nx && (j as usize) < self.ny)
            .then(|| j as usize * self.nx + i as usize)
    }

    fn cell_of(&self, p: [f64; 2]) -> usize {
        let i = (((p[0] - self.lo[0]) / self.h).floor().max(0.0) as usize).min(self.nx - 1);
        let j = (((p[1] - self.lo[1]) / self.h).floor().max(0.0) as usize).min(self.ny - 1);
        j * self.nx + i
    }

    /// A cell of the set with a neighbour outside it (or at the grid's edge).
    fn is_boundary(&self, c: usize, flags: &[u8]) -> bool {
        let (ci, cj) = self.ij(c);
        NEIGHBOURS.iter().any(|&(di, dj)| match self.index(ci as isize + di, cj as isize + dj) {
            Some(n) => flags[n] & IN_SET == 0,
            None => true,
        })
    }

    /// The index ranges of the cells that can meet the obstacle's grown shape
    /// at time `t` (its bounding box grown by `grow`).
    fn cell_range(&self, o: &Obstacle, t: f64, grow: f64) -> Option<(usize, usize, usize, usize)> {
        let b = o.aabb_at_pose(o.pose_at(t)).inflated(grow.max(0.0));
        let i0 = ((b.min[0] - self.lo[0]) / self.h).floor();
        let i1 = ((b.max[0] - self.lo[0]) / self.h).ceil();
        let j0 = ((b.min[1] - self.lo[1]) / self.h).floor();
        let j1 = ((b.max[1] - self.lo[1]) / self.h).ceil();
        if i1 < 0.0 || j1 < 0.0 || i0 >= self.nx as f64 || j0 >= self.ny as f64 {
            return None;
        }
        let clamp = |v: f64, n: usize| (v.max(0.0) as usize).min(n);
        Some((clamp(i0, self.nx), clamp(i1, self.nx), clamp(j0, self.ny), clamp(j1, self.ny)))
    }

    /// Calls `mark` with every cell whose four corners are closer to `o` at
    /// time `t` than `threshold` (the grown obstacle is convex, so the whole
    /// cell is).
    fn for_each_covered(&self, o: &Obstacle, t: f64, threshold: f64, mut mark: impl FnMut(usize)) {
        let Some((i0, i1, j0, j1)) = self.cell_range(o, t, threshold) else { return };
        if i1 <= i0 || j1 <= j0 {
            return;
        }
        // Corner values on the (i1 - i0 + 1) x (j1 - j0 + 1) vertices.
        let w = i1 - i0 + 1;
        let mut inside = vec![false; w * (j1 - j0 + 1)];
        let placed = o.at(t);
        for j in j0..=j1 {
            for i in i0..=i1 {
                let p = [self.lo[0] + i as f64 * self.h, self.lo[1] + j as f64 * self.h];
                inside[(j - j0) * w + (i - i0)] = placed.point_signed_distance(p) < threshold;
            }
        }
        for j in j0..j1 {
            for i in i0..i1 {
                let v = |a: usize, b: usize| inside[(j - j0 + b) * w + (i - i0 + a)];
                if v(0, 0) && v(1, 0) && v(0, 1) && v(1, 1) {
                    mark(j * self.nx + i);
                }
            }
        }
    }
}
