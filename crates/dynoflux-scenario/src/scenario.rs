//! The validated scenario: robot, start, goal, tolerance and a collision
//! `World`, built from a `ScenarioSpec` by checking every rule of
//! docs/scenario-format.md that can be checked without a planner.

use std::fmt;
use std::path::{Path, PathBuf};

use dynoflux_collision::{After, Motion, Obstacle, Shape, World};
use dynoflux_dynamics::{Dynamics, RobotKind};

use crate::error::{ErrorKind, InputError, ScenarioError};
use crate::spec::{AfterSpec, MotionSpec, ObstacleSpec, ScenarioSpec, ShapeSpec, locate_key};

/// Goal tolerance (model distance `d_Q`) when the file gives none.
pub const DEFAULT_GOAL_TOLERANCE: f64 = 0.3;

/// One benchmark instance, validated: the start is inside the world, within
/// the model's state bounds and collision-free at t = 0; the goal is inside
/// the world, within the state bounds and free of static obstacles.
///
/// Frames and units: world frame, metres, seconds, radians; time 0 is when
/// the robot is at its start. States are the model's full state vectors, with
/// angles as written in the file (not wrapped).
pub struct Scenario {
    robot: RobotKind,
    model: Box<dyn Dynamics>,
    goal_tolerance: f64,
    world: World,
    spec: ScenarioSpec,
    origin: String,
    source_hash: String,
    witness: Option<PathBuf>,
    static_witness: Option<PathBuf>,
}

impl Scenario {
    /// Reads and validates a scenario file. The source hash is taken over
    /// the file's bytes; a `witness` path is resolved against the file's folder.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let origin = path.display().to_string();
        let bytes = std::fs::read(path)
            .map_err(|e| InputError::new(ErrorKind::Io, &origin, "", format!("cannot read: {e}")))?;
        let text = std::str::from_utf8(&bytes).map_err(|e| {
            InputError::new(ErrorKind::Syntax, &origin, "", format!("not UTF-8 text (byte {})", e.valid_up_to()))
        })?;
        let mut scenario = Self::from_toml_str(text, &origin)?;
        let dir = path.parent().unwrap_or_else(|| Path::new("."));
        scenario.witness = scenario.spec.witness.as_ref().map(|w| dir.join(w));
        scenario.static_witness = scenario.spec.static_witness.as_ref().map(|w| dir.join(w));
        Ok(scenario)
    }

    /// Parses and validates scenario TOML text; `origin` names it in errors
    /// (a `witness` path stays relative, to the current folder).
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        let spec = ScenarioSpec::from_toml_str(text, origin)?;
        let mut scenario = Self::from_spec(spec, origin).map_err(|e| {
            let lc = locate_with_parents(text, e.key());
            e.at(lc)
        })?;
        scenario.source_hash = fnv1a64_hex(text.as_bytes());
        Ok(scenario)
    }

    /// Validates a document (e.g. one built in code or imported). The source
    /// hash is that of the document's canonical TOML text.
    pub fn from_spec(spec: ScenarioSpec, origin: &str) -> Result<Scenario, ScenarioError> {
        let bad = |key: &str, reason: String| InputError::invalid(origin, key, reason);
        if spec.name.trim().is_empty() {
            return Err(bad("name", "must not be empty".into()));
        }
        let robot = RobotKind::ALL
            .into_iter()
            .find(|k| k.name() == spec.robot)
            .ok_or_else(|| bad("robot", dynoflux_dynamics::UnknownRobot(spec.robot.clone()).to_string()))?;
        let model = robot.model();
        let nx = model.nx();
        for (key, v) in [("start", &spec.start), ("goal", &spec.goal)] {
            if v.len() != nx {
                return Err(bad(
                    key,
                    format!("must have {nx} entries for {robot} ({}), got {}", names(&*model), v.len()),
                ));
            }
            finite(origin, key, v)?;
        }
        let goal_tolerance = spec.goal_tolerance.unwrap_or(DEFAULT_GOAL_TOLERANCE);
        if !(goal_tolerance.is_finite() && goal_tolerance > 0.0) {
            return Err(bad("goal_tolerance", format!("must be positive and finite, got {goal_tolerance}")));
        }
        if let Some(c) = spec.paper_cost
            && !(c.is_finite() && c > 0.0)
        {
            return Err(bad("paper_cost", format!("must be positive and finite, got {c}")));
        }
        for (key, w) in [("witness", &spec.witness), ("static_witness", &spec.static_witness)] {
            if let Some(w) = w
                && w.trim().is_empty()
            {
                return Err(bad(key, "must not be empty (leave the key out instead)".into()));
            }
        }
        if let Some(t) = spec.earliest_arrival
            && !(t.is_finite() && t >= 0.0)
        {
            return Err(bad("earliest_arrival", format!("must be a finite time >= 0 s, got {t}")));
        }
        let min = fixed::<2>(origin, "world.min", &spec.world.min)?;
        let max = fixed::<2>(origin, "world.max", &spec.world.max)?;
        for i in 0..2 {
            if min[i] >= max[i] {
                return Err(bad(
                    "world",
                    format!("min must be below max: min[{i}] = {} >= max[{i}] = {}", min[i], max[i]),
                ));
            }
        }
        let mut obstacles = Vec::with_capacity(spec.obstacles.len());
        for (i, o) in spec.obstacles.iter().enumerate() {
            obstacles.push(build_obstacle(origin, i, o)?);
        }
        let statics: Vec<Obstacle> = obstacles.iter().filter(|o| o.is_static()).cloned().collect();
        let world = World::new(min, max, obstacles).map_err(|e| bad("world", e.to_string()))?;
        let static_world = World::new(min, max, statics).map_err(|e| bad("world", e.to_string()))?;

        check_state(origin, "start", &spec.start, &*model, &world)?;
        check_state(origin, "goal", &spec.goal, &*model, &world)?;
        if !world.is_free(&*model, &spec.start, 0.0) {
            let hit = world.signed_distance(&*model, &spec.start, 0.0, f64::INFINITY);
            let which = hit.obstacle.map_or_else(|| "an obstacle".to_owned(), |j| format!("obstacles[{j}]"));
            return Err(bad(
                "start",
                format!("in collision at t = 0 with {which} (signed distance {:.4} m)", hit.distance),
            ));
        }
        if !static_world.is_free(&*model, &spec.goal, 0.0) {
            let hit = static_world.signed_distance(&*model, &spec.goal, 0.0, f64::INFINITY);
            let which = hit.obstacle.map_or_else(
                || "a static obstacle".to_owned(),
                |j| {
                    // Map the index back from the static-only world to the file's order.
                    let idx = spec
                        .obstacles
                        .iter()
                        .enumerate()
                        .filter(|(k, _)| world.obstacles()[*k].is_static())
                        .nth(j)
                        .map_or(j, |(k, _)| k);
                    format!("static obstacles[{idx}]")
                },
            );
            return Err(bad("goal", format!("in collision with {which} (signed distance {:.4} m)", hit.distance)));
        }
        let source_hash = fnv1a64_hex(spec.to_toml_string().as_bytes());
        let witness = spec.witness.as_ref().map(PathBuf::from);
        let static_witness = spec.static_witness.as_ref().map(PathBuf::from);
        Ok(Scenario {
            robot,
            model,
            goal_tolerance,
            world,
            spec,
            origin: origin.to_owned(),
            source_hash,
            witness,
            static_witness,
        })
    }

    /// The unique id used in reports (`name`), e.g. `"unicycle1/wait"`.
    pub fn name(&self) -> &str {
        &self.spec.name
    }

    /// What makes the instance hard (`description`).
    pub fn description(&self) -> &str {
        &self.spec.description
    }

    /// The robot.
    pub fn robot(&self) -> RobotKind {
        self.robot
    }

    /// The robot's model (Dynobench v0 parameters).
    pub fn model(&self) -> &dyn Dynamics {
        &*self.model
    }

    /// Start state (at t = 0), as written in the file.
    pub fn start(&self) -> &[f64] {
        &self.spec.start
    }

    /// Goal state, as written in the file.
    pub fn goal(&self) -> &[f64] {
        &self.spec.goal
    }

    /// Goal tolerance in the model distance `d_Q` (default 0.3).
    pub fn goal_tolerance(&self) -> f64 {
        self.goal_tolerance
    }

    /// The collision world: bounds of the reference point and every obstacle
    /// in file order (`obstacles[i]` is `world().obstacles()[i]`).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Free-text notes (`notes`).
    pub fn notes(&self) -> Option<&str> {
        self.spec.notes.as_deref()
    }

    /// The paper's best cost c [s] for this row (`paper_cost`).
    pub fn paper_cost(&self) -> Option<f64> {
        self.spec.paper_cost
    }

    /// The temporal structure in words (`timing`).
    pub fn timing(&self) -> Option<&str> {
        self.spec.timing.as_deref()
    }

    /// The witness trajectory file (`witness`), resolved against the scenario
    /// file's folder when loaded with [`Scenario::load`].
    pub fn witness_path(&self) -> Option<&Path> {
        self.witness.as_deref()
    }

    /// The claimed earliest arrival time [s] (`earliest_arrival`): no
    /// trajectory reaches the goal before it; `dynoflux scenario check`
    /// verifies it with [`crate::bound::arrival_lower_bound`].
    pub fn earliest_arrival(&self) -> Option<f64> {
        self.spec.earliest_arrival
    }

    /// The best known trajectory of the instance without its moving
    /// obstacles (`static_witness`), resolved like [`Scenario::witness_path`].
    pub fn static_witness_path(&self) -> Option<&Path> {
        self.static_witness.as_deref()
    }

    /// The same instance with its moving obstacles removed (same name, robot,
    /// start, goal and static obstacles; no witnesses, no claims).
    pub fn without_moving_obstacles(&self) -> Scenario {
        let mut spec = self.spec.clone();
        let kept: Vec<_> = self
            .spec
            .obstacles
            .iter()
            .zip(self.world.obstacles())
            .filter(|(_, o)| o.is_static())
            .map(|(spec, _)| spec.clone())
            .collect();
        spec.obstacles = kept;
        spec.witness = None;
        spec.static_witness = None;
        spec.earliest_arrival = None;
        Scenario::from_spec(spec, &self.origin).expect("removing moving obstacles keeps a valid scenario valid")
    }

    /// The parsed document, for writing back.
    pub fn spec(&self) -> &ScenarioSpec {
        &self.spec
    }

    /// Where it was loaded from (the `origin` given to the loader).
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// FNV-1a 64 of the file's bytes as 16 lower-case hex digits (for run
    /// records: it changes whenever the file does).
    pub fn source_hash(&self) -> &str {
        &self.source_hash
    }
}

impl Clone for Scenario {
    /// A copy with a fresh model of the same robot (models are parameter-free defaults).
    fn clone(&self) -> Self {
        Scenario {
            robot: self.robot,
            model: self.robot.model(),
            goal_tolerance: self.goal_tolerance,
            world: self.world.clone(),
            spec: self.spec.clone(),
            origin: self.origin.clone(),
            source_hash: self.source_hash.clone(),
            witness: self.witness.clone(),
            static_witness: self.static_witness.clone(),
        }
    }
}

impl fmt::Debug for Scenario {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Scenario")
            .field("name", &self.spec.name)
            .field("robot", &self.robot)
            .field("origin", &self.origin)
            .field("source_hash", &self.source_hash)
            .field("obstacles", &self.world.obstacles().len())
            .finish()
    }
}

/// FNV-1a, 64 bit, of `bytes`, as 16 lower-case hex digits (the byte
/// variant of `dynoflux_records::fnv`).
///
/// ```
/// assert_eq!(dynoflux_scenario::fnv1a64_hex(b""), "cbf29ce484222325");
/// assert_eq!(dynoflux_scenario::fnv1a64_hex(b"a"), "af63dc4c8601ec8c");
/// ```
pub use dynoflux_records::fnv::fnv1a64_hex;

fn names(model: &dyn Dynamics) -> String {
    model.state_names().join(", ")
}

/// The line and column of `key`, or of its nearest enclosing key found in the text.
fn locate_with_parents(text: &str, key: &str) -> Option<(usize, usize)> {
    let mut k = key;
    loop {
        if k.is_empty() {
            return None;
        }
        if let Some(lc) = locate_key(text, k) {
            return Some(lc);
        }
        let cut = k.rfind(['.', '['])?;
        k = &k[..cut];
    }
}

fn finite(origin: &str, key: &str, v: &[f64]) -> Result<(), ScenarioError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(j) => Err(InputError::invalid(origin, format!("{key}[{j}]"), format!("must be finite, got {}", v[j]))),
        None => Ok(()),
    }
}

fn finite_scalar(origin: &str, key: &str, x: f64) -> Result<f64, ScenarioError> {
    if x.is_finite() { Ok(x) } else { Err(InputError::invalid(origin, key, format!("must be finite, got {x}"))) }
}

/// `v` as a fixed-size array: exactly `N` finite numbers.
fn fixed<const N: usize>(origin: &str, key: &str, v: &[f64]) -> Result<[f64; N], ScenarioError> {
    if v.len() != N {
        return Err(InputError::invalid(origin, key, format!("must have {N} entries, got {}", v.len())));
    }
    finite(origin, key, v)?;
    let mut out = [0.0; N];
    out.copy_from_slice(v);
    Ok(out)
}

/// Inside the world, within the model's state bounds (velocities) and model
/// constraints (the car's hitch angle).
fn check_state(origin: &str, key: &str, x: &[f64], model: &dyn Dynamics, world: &World) -> Result<(), ScenarioError> {
    if !world.in_bounds(x) {
        let (lo, hi) = (world.min(), world.max());
        return Err(InputError::invalid(
            origin,
            key,
            format!(
                "reference point ({}, {}) is outside the world [{}, {}] x [{}, {}]",
                x[0], x[1], lo[0], hi[0], lo[1], hi[1]
            ),
        ));
    }
    let (lo, hi) = (model.state_lower(), model.state_upper());
    for j in 2..model.nx() {
        if x[j] < lo[j] || x[j] > hi[j] {
            return Err(InputError::invalid(
                origin,
                format!("{key}[{j}]"),
                format!("{} = {} is outside the model's bounds [{}, {}]", model.state_names()[j], x[j], lo[j], hi[j]),
            ));
        }
    }
    let extra = model.constraint_violation(x);
    if extra > 0.0 {
        return Err(InputError::invalid(
            origin,
            key,
            format!("breaks the model's state constraint (hitch angle |theta0 - theta1| <= pi/4) by {extra:.4} rad"),
        ));
    }
    Ok(())
}

fn build_obstacle(origin: &str, i: usize, o: &ObstacleSpec) -> Result<Obstacle, ScenarioError> {
    let key = |k: &str| format!("obstacles[{i}].{k}");
    let bad = |k: String, reason: String| InputError::invalid(origin, k, reason);
    let shape = match &o.shape {
        ShapeSpec::Box(size) => {
            let size = fixed::<2>(origin, &key("shape.box"), size)?;
            Shape::new_box(size).map_err(|e| bad(key("shape.box"), e.to_string()))?
        }
        ShapeSpec::Circle(r) => Shape::circle(*r).map_err(|e| bad(key("shape.circle"), e.to_string()))?,
        ShapeSpec::Polygon(vertices) => {
            let mut vs = Vec::with_capacity(vertices.len());
            for (j, v) in vertices.iter().enumerate() {
                vs.push(fixed::<2>(origin, &key(&format!("shape.polygon[{j}]")), v)?);
            }
            Shape::polygon(vs).map_err(|e| bad(key("shape.polygon"), e.to_string()))?
        }
    };
    let pose = |required_by: &str| -> Result<[f64; 3], ScenarioError> {
        match &o.pose {
            Some(p) => fixed::<3>(origin, &key("pose"), p),
            None => Err(bad(key("pose"), format!("is required for {required_by} obstacles (the pose at t = 0)"))),
        }
    };
    let motion = match &o.motion {
        None => Motion::Static { pose: pose("static")? },
        Some(MotionSpec::Waypoints(w)) => {
            let k = |f: &str| key(&format!("motion.waypoints.{f}"));
            if o.pose.is_some() {
                return Err(bad(key("pose"), "must be left out for a waypoints motion (its poses give it)".into()));
            }
            finite(origin, &k("times"), &w.times)?;
            let mut poses = Vec::with_capacity(w.poses.len());
            for (j, p) in w.poses.iter().enumerate() {
                poses.push(fixed::<3>(origin, &k(&format!("poses[{j}]")), p)?);
            }
            if w.times.len() < 2 {
                return Err(bad(k("times"), format!("must have at least 2 entries, got {}", w.times.len())));
            }
            if w.times.len() != poses.len() {
                return Err(bad(
                    k("poses"),
                    format!("must have as many entries as times: {} times, {} poses", w.times.len(), poses.len()),
                ));
            }
            if w.times[0] < 0.0 {
                return Err(bad(k("times"), format!("must start at >= 0, got times[0] = {}", w.times[0])));
            }
            if let Some(j) = (1..w.times.len()).find(|&j| w.times[j] <= w.times[j - 1]) {
                return Err(bad(
                    k("times"),
                    format!(
                        "must be strictly increasing: times[{j}] = {} <= times[{}] = {}",
                        w.times[j],
                        j - 1,
                        w.times[j - 1]
                    ),
                ));
            }
            let after = match w.after.unwrap_or(AfterSpec::Hold) {
                AfterSpec::Hold => After::Hold,
                AfterSpec::Loop => After::Loop,
                AfterSpec::Pingpong => After::Pingpong,
            };
            Motion::Waypoints { times: w.times.clone(), poses, after }
        }
        Some(MotionSpec::Rotate(r)) => {
            let pose = pose("rotate")?;
            let pivot = fixed::<2>(origin, &key("motion.rotate.pivot"), &r.pivot)?;
            let omega = finite_scalar(origin, &key("motion.rotate.omega"), r.omega)?;
            Motion::Rotate { pose, pivot, omega }
        }
        Some(MotionSpec::Linear(l)) => {
            let pose = pose("linear")?;
            let velocity = fixed::<2>(origin, &key("motion.linear.velocity"), &l.velocity)?;
            let omega = finite_scalar(origin, &key("motion.linear.omega"), l.omega.unwrap_or(0.0))?;
            Motion::Linear { pose, velocity, omega }
        }
        Some(MotionSpec::Sine(s)) => {
            let k = |f: &str| key(&format!("motion.sine.{f}"));
            let pose = pose("sine")?;
            let axis = fixed::<2>(origin, &k("axis"), &s.axis)?;
            if axis == [0.0, 0.0] {
                return Err(bad(k("axis"), "must be non-zero".into()));
            }
            let amplitude = finite_scalar(origin, &k("amplitude"), s.amplitude)?;
            let period = finite_scalar(origin, &k("period"), s.period)?;
            if period <= 0.0 {
                return Err(bad(k("period"), format!("must be positive, got {period}")));
            }
            let phase = finite_scalar(origin, &k("phase"), s.phase.unwrap_or(0.0))?;
            Motion::Sine { pose, axis, amplitude, period, phase }
        }
    };
    // The collision crate validates again; its messages name the field.
    Obstacle::new(shape, motion).map_err(|e| bad(format!("obstacles[{i}]"), e.to_string()))
}
