//! The independent trajectory checker.
//!
//! Every solution a planner reports, and every witness, goes through
//! [`check`]. It uses only the dynamics model and the collision world, never
//! planner code, and measures each requirement separately so that a report
//! says what is wrong and where:
//! - the trajectory's robot and `dt` are the scenario's (state `k` is at time `k * dt`);
//! - start distance `d_Q(x_0, start) <= 1e-2`; goal distance `d_Q(x_K, goal) <= goal_tolerance`;
//! - dynamics defect `max_k d_Q(step(x_k, u_k), x_{k+1}) <= 1e-2`;
//! - control bounds and state bounds (velocities, the world box for the
//!   reference point, the car's hitch limit `|wrap(theta0 - theta1)| <= pi/4`), tolerance 1e-2;
//! - penetration depth at every state at its own time, and at 9 interior
//!   sub-steps of every step (pose interpolated linearly, angles on the short
//!   arc, obstacles at the sub-step's time), tolerance 1e-2 m;
//! - the reported cost equals `K * dt` to 1e-6.

use std::fmt;

use crate::scenario::Scenario;
use crate::trajectory::Trajectory;

/// Tolerance on `|dt - model dt|` [s].
pub const DT_TOLERANCE: f64 = 1e-9;
/// Tolerance on the start distance `d_Q(x_0, start)`.
pub const START_TOLERANCE: f64 = 1e-2;
/// Tolerance on the dynamics defect (model distance).
pub const DEFECT_TOLERANCE: f64 = 1e-2;
/// Tolerance on control and state bound violations (their units).
pub const BOUND_TOLERANCE: f64 = 1e-2;
/// Tolerance on penetration depth [m].
pub const PENETRATION_TOLERANCE: f64 = 1e-2;
/// Tolerance on `|cost - K dt|` [s].
pub const COST_TOLERANCE: f64 = 1e-6;
/// Interior collision sub-steps checked per step.
pub const SUBSTEPS: usize = 9;

/// One measured quantity: its worst value, the tolerance it must not exceed,
/// and where the worst value was found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measure {
    /// The worst value (NaN is never accepted; infinite when not computable).
    pub value: f64,
    /// The largest accepted value.
    pub tolerance: f64,
    /// The state or step index of the worst value, when it is per state/step.
    pub at: Option<usize>,
}

impl Measure {
    fn new(tolerance: f64) -> Self {
        Measure { value: 0.0, tolerance, at: None }
    }

    fn single(value: f64, tolerance: f64) -> Self {
        Measure { value: sanitize(value), tolerance, at: None }
    }

    /// Keeps the larger value (a NaN counts as infinite).
    fn update(&mut self, value: f64, at: usize) {
        let value = sanitize(value);
        if value > self.value || self.at.is_none() && value >= self.value {
            self.value = value;
            self.at = Some(at);
        }
    }

    /// True when `value <= tolerance`.
    pub fn ok(&self) -> bool {
        self.value <= self.tolerance
    }
}

fn sanitize(v: f64) -> f64 {
    if v.is_nan() { f64::INFINITY } else { v }
}

/// The checker's verdict with every measure.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckReport {
    /// Why the trajectory could not be measured at all (another robot, wrong
    /// vector lengths, ...); `None` when it was measured.
    pub problem: Option<String>,
    /// Number of steps `K`.
    pub steps: usize,
    /// `|dt - model dt|` [s].
    pub dt_error: Measure,
    /// `d_Q(x_0, start)`.
    pub start_distance: Measure,
    /// `d_Q(x_K, goal)`, tolerance = the scenario's goal tolerance.
    pub goal_distance: Measure,
    /// `max_k d_Q(step(x_k, u_k), x_{k+1})`, at = step `k`.
    pub max_defect: Measure,
    /// Largest control bound violation, at = step `k`.
    pub max_control_violation: Measure,
    /// Largest state violation (velocity bounds, world box of the reference
    /// point [m], hitch limit [rad]), at = state `k`.
    pub max_state_violation: Measure,
    /// Largest penetration depth [m] at the states (obstacles at `k dt`), at = state `k`.
    pub max_penetration: Measure,
    /// Largest penetration depth [m] at the 9 interior sub-steps, at = step `k`.
    pub max_substep_penetration: Measure,
    /// `|cost - K dt|` [s].
    pub cost_error: Measure,
}

impl CheckReport {
    /// True when the trajectory was measured and every measure is within its tolerance.
    pub fn is_valid(&self) -> bool {
        self.problem.is_none() && self.measures().iter().all(|(_, m)| m.ok())
    }

    /// The measures with their names, in the order the report prints them.
    pub fn measures(&self) -> [(&'static str, &Measure); 9] {
        [
            ("dt error [s]", &self.dt_error),
            ("start distance", &self.start_distance),
            ("goal distance", &self.goal_distance),
            ("max dynamics defect", &self.max_defect),
            ("max control violation", &self.max_control_violation),
            ("max state violation", &self.max_state_violation),
            ("max penetration at states [m]", &self.max_penetration),
            ("max penetration at sub-steps [m]", &self.max_substep_penetration),
            ("cost error [s]", &self.cost_error),
        ]
    }

    /// Names of the measures that fail.
    pub fn failures(&self) -> Vec<&'static str> {
        self.measures().iter().filter(|(_, m)| !m.ok()).map(|(n, _)| *n).collect()
    }

    fn unmeasurable(problem: String, steps: usize, goal_tolerance: f64) -> CheckReport {
        let inf = |tol| Measure { value: f64::INFINITY, tolerance: tol, at: None };
        CheckReport {
            problem: Some(problem),
            steps,
            dt_error: inf(DT_TOLERANCE),
            start_distance: inf(START_TOLERANCE),
            goal_distance: inf(goal_tolerance),
            max_defect: inf(DEFECT_TOLERANCE),
            max_control_violation: inf(BOUND_TOLERANCE),
            max_state_violation: inf(BOUND_TOLERANCE),
            max_penetration: inf(PENETRATION_TOLERANCE),
            max_substep_penetration: inf(PENETRATION_TOLERANCE),
            cost_error: inf(COST_TOLERANCE),
        }
    }
}

impl fmt::Display for CheckReport {
    /// One line per measure (`name  value <= tolerance  ok|FAIL  at k`), then the verdict.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(p) = &self.problem {
            writeln!(f, "cannot check: {p}")?;
        }
        writeln!(f, "steps: {}", self.steps)?;
        for (name, m) in self.measures() {
            let verdict = if m.ok() { "ok" } else { "FAIL" };
            // The place of the worst value is worth printing only when there is something there.
            let at = m.at.filter(|_| m.value > 0.0).map(|k| format!("  (at {k})")).unwrap_or_default();
            writeln!(f, "{name:<34} {:>11.4e} <= {:<8.1e} {verdict}{at}", m.value, m.tolerance)?;
        }
        write!(f, "{}", if self.is_valid() { "VALID" } else { "INVALID" })
    }
}

/// Checks `trajectory` against `scenario` (see the module docs). Never panics
/// on bad input: a trajectory that cannot be measured (another robot, wrong
/// lengths) gets a report with `problem` set and infinite measures.
pub fn check(scenario: &Scenario, trajectory: &Trajectory) -> CheckReport {
    let goal_tolerance = scenario.goal_tolerance();
    let steps = trajectory.controls.len();
    if trajectory.robot != scenario.robot() {
        return CheckReport::unmeasurable(
            format!("the trajectory is for {}, the scenario for {}", trajectory.robot, scenario.robot()),
            steps,
            goal_tolerance,
        );
    }
    if let Err(e) = trajectory.validate("trajectory") {
        return CheckReport::unmeasurable(format!("{}: {}", e.key(), e.reason()), steps, goal_tolerance);
    }
    let model = scenario.model();
    let world = scenario.world();
    let dt = model.dt();
    let states = &trajectory.states;
    let last = states.len() - 1;

    let mut report = CheckReport {
        problem: None,
        steps,
        dt_error: Measure::single((trajectory.dt - dt).abs(), DT_TOLERANCE),
        start_distance: Measure::single(model.distance(&states[0], scenario.start()), START_TOLERANCE),
        goal_distance: Measure::single(model.distance(&states[last], scenario.goal()), goal_tolerance),
        max_defect: Measure::new(DEFECT_TOLERANCE),
        max_control_violation: Measure::new(BOUND_TOLERANCE),
        max_state_violation: Measure::new(BOUND_TOLERANCE),
        max_penetration: Measure::new(PENETRATION_TOLERANCE),
        max_substep_penetration: Measure::new(PENETRATION_TOLERANCE),
        cost_error: Measure::single((trajectory.cost - steps as f64 * dt).abs(), COST_TOLERANCE),
    };
    let mut next = vec![0.0; model.nx()];
    let mut between = vec![0.0; model.nx()];
    for (k, x) in states.iter().enumerate() {
        let t = k as f64 * dt;
        report.max_state_violation.update(model.state_violation(x).max(world.bounds_violation(x)), k);
        report.max_penetration.update(world.penetration(model, x, t), k);
        if k == last {
            break;
        }
        let u = &trajectory.controls[k];
        let y = &states[k + 1];
        report.max_control_violation.update(model.control_violation(u), k);
        model.step(x, u, &mut next);
        report.max_defect.update(model.distance(&next, y), k);
        let mut deepest = 0.0f64;
        for i in 1..=SUBSTEPS {
            let s = i as f64 / (SUBSTEPS + 1) as f64;
            model.interpolate(x, y, s, &mut between);
            deepest = deepest.max(sanitize(world.penetration(model, &between, t + s * dt)));
        }
        report.max_substep_penetration.update(deepest, k);
    }
    report
}
