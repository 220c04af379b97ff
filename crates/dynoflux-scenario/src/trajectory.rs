//! Trajectory files: states, controls, dt and cost of one solution, with
//! where it came from (docs/trajectory-format.md).
//!
//! The file is JSON (serde_json): exact round trips of `f64`, and readable by
//! any tool. State `k` is at time `k * dt` [s] after the start; `controls[k]`
//! is held over `[k dt, (k + 1) dt)`. `save` writes atomically (a temporary
//! file in the same folder, then a rename).

use std::path::Path;

use dynoflux_dynamics::RobotKind;
use serde::{Deserialize, Serialize};

use crate::error::{ErrorKind, InputError, TrajectoryError, line_column};

/// The value of the `format` key of every trajectory file.
pub const TRAJECTORY_FORMAT: &str = "dynoflux-trajectory/1";

/// Where a trajectory came from (all fields optional in the file).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// The planner (and variant) that produced it, e.g. `"st-db-rrt"`; empty if unknown.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub planner: String,
    /// The seed of the run's `ChaCha8Rng`, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// The scenario's `name` (e.g. `"unicycle1/wait"`); empty if unknown.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub scenario: String,
    /// The scenario file's source hash (FNV-1a 64, hex), empty if unknown.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub scenario_hash: String,
    /// Free text (parameters, date, how it was made).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub notes: String,
}

/// One solution: `states.len() == controls.len() + 1`, each state of the
/// robot's `nx`, each control of its `nu`, all numbers finite.
///
/// Units are the model's (m, s, rad, m/s ...). The fields are plain data;
/// `validate` checks the invariants (loading does it too), and the checker
/// (`check`) judges the content against a scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// The robot model.
    pub robot: RobotKind,
    /// Time step [s] between consecutive states.
    pub dt: f64,
    /// States `x_0 .. x_K`; `x_k` is at time `k * dt`.
    pub states: Vec<Vec<f64>>,
    /// Controls `u_0 .. u_{K-1}`.
    pub controls: Vec<Vec<f64>>,
    /// The reported cost [s] (should equal `K * dt`).
    pub cost: f64,
    /// Where it came from.
    pub provenance: Provenance,
}

/// The file's JSON object.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrajectoryFile {
    format: String,
    robot: String,
    dt: f64,
    cost: f64,
    #[serde(default)]
    provenance: Provenance,
    states: Vec<Vec<f64>>,
    controls: Vec<Vec<f64>>,
}

impl Trajectory {
    /// A trajectory of `robot` with the model's `dt` and cost `K * dt`, empty provenance.
    pub fn new(robot: RobotKind, states: Vec<Vec<f64>>, controls: Vec<Vec<f64>>) -> Trajectory {
        let dt = robot.model().dt();
        let cost = controls.len() as f64 * dt;
        Trajectory { robot, dt, states, controls, cost, provenance: Provenance::default() }
    }

    /// Number of steps `K` (= number of controls).
    pub fn steps(&self) -> usize {
        self.controls.len()
    }

    /// Duration `K * dt` [s].
    pub fn duration(&self) -> f64 {
        self.steps() as f64 * self.dt
    }

    /// Checks the invariants: at least one state, `K + 1` states for `K`
    /// controls, lengths `nx` / `nu`, `dt > 0`, every number finite.
    /// `origin` names the file in the error.
    pub fn validate(&self, origin: &str) -> Result<(), TrajectoryError> {
        let model = self.robot.model();
        let bad = |key: String, reason: String| InputError::invalid(origin, key, reason);
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(bad("dt".into(), format!("must be positive and finite, got {}", self.dt)));
        }
        if !self.cost.is_finite() {
            return Err(bad("cost".into(), format!("must be finite, got {}", self.cost)));
        }
        if self.states.is_empty() {
            return Err(bad("states".into(), "must have at least one state".into()));
        }
        if self.states.len() != self.controls.len() + 1 {
            return Err(bad(
                "states".into(),
                format!(
                    "must have one more entry than controls: {} states, {} controls",
                    self.states.len(),
                    self.controls.len()
                ),
            ));
        }
        for (name, rows, n) in [("states", &self.states, model.nx()), ("controls", &self.controls, model.nu())] {
            for (k, row) in rows.iter().enumerate() {
                if row.len() != n {
                    return Err(bad(
                        format!("{name}[{k}]"),
                        format!("must have {n} entries for {}, got {}", self.robot, row.len()),
                    ));
                }
                if let Some(j) = row.iter().position(|v| !v.is_finite()) {
                    return Err(bad(format!("{name}[{k}][{j}]"), format!("must be finite, got {}", row[j])));
                }
            }
        }
        Ok(())
    }

    /// Parses a trajectory file's JSON text and validates it.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Trajectory, TrajectoryError> {
        let file: TrajectoryFile = serde_json::from_str(text).map_err(|e| {
            let kind = match e.classify() {
                serde_json::error::Category::Data => ErrorKind::Schema,
                _ => ErrorKind::Syntax,
            };
            let lc = (e.line() > 0).then_some((e.line(), e.column()));
            // serde_json's message ends with " at line L column C"; the place is kept separately.
            let msg = e.to_string();
            let msg = msg.rsplit_once(" at line ").map_or(msg.as_str(), |(m, _)| m).to_owned();
            InputError::new(kind, origin, "", msg).at(lc)
        })?;
        if file.format != TRAJECTORY_FORMAT {
            return Err(InputError::invalid(
                origin,
                "format",
                format!("must be \"{TRAJECTORY_FORMAT}\", got \"{}\"", file.format),
            )
            .at(find_key(text, "format")));
        }
        let robot: RobotKind = file
            .robot
            .parse()
            .map_err(|e: dynoflux_dynamics::UnknownRobot| InputError::invalid(origin, "robot", e.to_string()))?;
        let traj = Trajectory {
            robot,
            dt: file.dt,
            states: file.states,
            controls: file.controls,
            cost: file.cost,
            provenance: file.provenance,
        };
        traj.validate(origin)?;
        Ok(traj)
    }

    /// Reads and validates a trajectory file (JSON).
    pub fn load(path: &Path) -> Result<Trajectory, TrajectoryError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::new(ErrorKind::Io, &origin, "", format!("cannot read: {e}")))?;
        Self::from_json_str(&text, &origin)
    }

    /// The JSON text of the file (pretty-printed, one state per line).
    pub fn to_json_string(&self) -> String {
        // Pretty JSON puts every number on its own line; a row per line reads better.
        let row = |r: &Vec<f64>| serde_json::to_string(r).unwrap_or_default();
        let rows = |rs: &[Vec<f64>]| {
            if rs.is_empty() {
                "[]".to_owned()
            } else {
                let lines: Vec<String> = rs.iter().map(|r| format!("    {}", row(r))).collect();
                format!("[\n{}\n  ]", lines.join(",\n"))
            }
        };
        let provenance = serde_json::to_string(&self.provenance).unwrap_or_else(|_| "{}".into());
        let string = |s: &str| serde_json::to_string(s).unwrap_or_default();
        format!(
            "{{\n  \"format\": {},\n  \"robot\": {},\n  \"dt\": {},\n  \"cost\": {},\n  \"provenance\": {},\n  \"states\": {},\n  \"controls\": {}\n}}\n",
            string(TRAJECTORY_FORMAT),
            string(self.robot.name()),
            json_number(self.dt),
            json_number(self.cost),
            provenance,
            rows(&self.states),
            rows(&self.controls),
        )
    }

    /// Validates and writes the file atomically: the text goes to a
    /// temporary file beside `path`, which is then renamed over it.
    pub fn save(&self, path: &Path) -> Result<(), TrajectoryError> {
        let origin = path.display().to_string();
        self.validate(&origin)?;
        write_atomically(path, self.to_json_string().as_bytes())
    }

    /// Reads a Dynobench solution YAML (keys `states`, `actions`, optional
    /// `cost`; every other key is ignored) as a trajectory of `robot` with the
    /// model's `dt`. Without `cost`, the cost is `K * dt`.
    pub fn from_dynobench_solution(text: &str, origin: &str, robot: RobotKind) -> Result<Trajectory, TrajectoryError> {
        #[derive(Deserialize)]
        struct Solution {
            states: Vec<Vec<f64>>,
            actions: Vec<Vec<f64>>,
            cost: Option<f64>,
        }
        let sol: Solution = serde_saphyr::from_str(text)
            .map_err(|e| InputError::new(ErrorKind::Syntax, origin, "", format!("YAML: {e}")))?;
        let mut traj = Trajectory::new(robot, sol.states, sol.actions);
        if let Some(cost) = sol.cost {
            traj.cost = cost;
        }
        traj.validate(origin)?;
        Ok(traj)
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder and
/// a rename (`dynoflux_records::write_atomic`).
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), InputError> {
    dynoflux_records::write_atomic(path, bytes)
        .map_err(|e| InputError::new(ErrorKind::Io, &path.display().to_string(), "", format!("cannot write: {e}")))
}

/// Shortest round-trip decimal form of a finite `f64` (valid JSON).
fn json_number(x: f64) -> String {
    serde_json::to_string(&x).unwrap_or_else(|_| "null".into())
}

/// Place of the first `"key"` in a JSON text (for errors about top-level keys).
fn find_key(text: &str, key: &str) -> Option<(usize, usize)> {
    text.find(&format!("\"{key}\"")).map(|i| line_column(text, i))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Trajectory {
        let mut t = Trajectory::new(
            RobotKind::Unicycle1,
            vec![vec![0.0, 0.0, 0.0], vec![0.05, 0.0, 0.1], vec![0.1, 0.1 / 3.0, 0.2]],
            vec![vec![0.5, 1.0], vec![0.5, 1.0]],
        );
        t.provenance = Provenance { planner: "test".into(), seed: Some(7), ..Provenance::default() };
        t
    }

    #[test]
    fn json_round_trip_is_exact() {
        let t = sample();
        let back = Trajectory::from_json_str(&t.to_json_string(), "t.json").unwrap();
        assert_eq!(back, t);
        assert!((t.cost - 0.2).abs() < 1e-15);
        assert!((t.duration() - 0.2).abs() < 1e-15);
    }

    #[test]
    fn errors_name_key_and_reason() {
        let mut t = sample();
        t.states[1].push(1.0);
        let e = t.validate("t.json").unwrap_err();
        assert_eq!(e.key(), "states[1]");
        assert!(e.reason().contains("must have 3 entries"));

        let mut t = sample();
        t.controls.pop();
        assert_eq!(t.validate("t.json").unwrap_err().key(), "states");

        let text = sample().to_json_string().replace("unicycle1", "bicycle");
        let e = Trajectory::from_json_str(&text, "t.json").unwrap_err();
        assert_eq!(e.key(), "robot");

        let text = sample().to_json_string().replace("\"cost\"", "\"costs\"");
        let e = Trajectory::from_json_str(&text, "t.json").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Schema);
        assert!(e.reason().contains("unknown field `costs`"), "{e}");
        assert!(e.line_column().is_some());

        let e = Trajectory::from_json_str("{ \"format\": ", "t.json").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Syntax);
    }

    #[test]
    fn save_is_atomic_and_loads_back() {
        let dir = std::env::temp_dir().join(format!("dynoflux-traj-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.json");
        let t = sample();
        t.save(&path).unwrap();
        t.save(&path).unwrap();
        assert_eq!(Trajectory::load(&path).unwrap(), t);
        let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(leftovers.len(), 1, "no temporary file is left behind");
        let mut bad = t.clone();
        bad.states[0][0] = f64::NAN;
        assert_eq!(bad.save(&path).unwrap_err().key(), "states[0][0]");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
