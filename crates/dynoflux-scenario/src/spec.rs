//! The raw scenario document: the TOML file's keys as plain data, before
//! validation (docs/scenario-format.md describes every key).
//!
//! `ScenarioSpec` is what the parser produces and what the TOML writer writes
//! back; `Scenario` (the validated form) keeps one. Unknown keys are errors.
//! Vectors are `Vec<f64>` here (not fixed arrays) so that a wrong length is
//! reported by validation with its key instead of being silently cut.

use serde::{Deserialize, Serialize};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::error::{ErrorKind, InputError, ScenarioError, line_column};

/// The whole scenario file. Units: metres, seconds, radians.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Unique id used in reports, e.g. `"unicycle1/wait"`.
    pub name: String,
    /// One or two sentences on what makes the instance hard.
    pub description: String,
    /// Robot name: `unicycle1`, `unicycle2`, `car_with_trailer` or `planar_rotor`.
    pub robot: String,
    /// Full start state of the model (plain radians, not wrapped).
    pub start: Vec<f64>,
    /// Full goal state of the model (plain radians, not wrapped).
    pub goal: Vec<f64>,
    /// Goal tolerance in the model distance `d_Q`; `None` means the default 0.3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_tolerance: Option<f64>,
    /// Free text: why a layout differs from the paper, sources, ...
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<String>,
    /// The paper's best cost c [s] for this row (Table II), for comparison.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper_cost: Option<f64>,
    /// The temporal structure in words, e.g. "the exit is blocked until t = 30 s".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timing: Option<String>,
    /// What the temporal structure guarantees, as a number the loader reads
    /// and the arrival-time bound certifies: no trajectory reaches the goal
    /// before this time [s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub earliest_arrival: Option<f64>,
    /// Path of the witness trajectory file, relative to the scenario file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub witness: Option<String>,
    /// Path of the best known trajectory of this instance with its moving
    /// obstacles removed (relative to the scenario file): it must fail the
    /// checker on the real instance, which shows the moving obstacles matter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub static_witness: Option<String>,
    /// The bounds of the robot reference point.
    pub world: WorldSpec,
    /// Static and moving obstacles (may be empty or left out).
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
}

/// `[world]`: bounds of the robot reference point (x, y) [m], world frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    /// Lower corner `[x, y]` [m].
    pub min: Vec<f64>,
    /// Upper corner `[x, y]` [m].
    pub max: Vec<f64>,
}

/// One `[[obstacles]]` entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// The shape in its own frame.
    pub shape: ShapeSpec,
    /// Pose `[x [m], y [m], angle [rad]]` at t = 0; required except for
    /// `waypoints` motions, which must not have one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pose: Option<Vec<f64>>,
    /// The motion; `None` means static.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<MotionSpec>,
}

/// `shape = { box = [sx, sy] }`, `{ circle = r }` or `{ polygon = [[x, y], ...] }`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShapeSpec {
    /// Full side lengths `[sx, sy]` [m], centred on the pose.
    Box(Vec<f64>),
    /// Radius [m], centred on the pose.
    Circle(f64),
    /// Convex polygon, counter-clockwise vertices `[x, y]` [m] in the shape frame.
    Polygon(Vec<Vec<f64>>),
}

/// `motion = { kind = { ... } }`: one of the four moving kinds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MotionSpec {
    /// Piecewise-linear poses.
    Waypoints(WaypointsSpec),
    /// Rigid rotation about a pivot.
    Rotate(RotateSpec),
    /// Constant velocity.
    Linear(LinearSpec),
    /// Oscillation along an axis.
    Sine(SineSpec),
}

/// `waypoints = { times, poses, after }`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointsSpec {
    /// Strictly increasing times [s], at least 2, the first >= 0.
    pub times: Vec<f64>,
    /// Poses `[x [m], y [m], angle [rad]]`, one per time.
    pub poses: Vec<Vec<f64>>,
    /// After the last time; `None` means `hold`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub after: Option<AfterSpec>,
}

/// What a waypoint motion does after its last time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AfterSpec {
    /// Stay at the last pose.
    Hold,
    /// Start again from the first pose.
    Loop,
    /// Run back and forth.
    Pingpong,
}

/// `rotate = { pivot, omega }`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotateSpec {
    /// Pivot `[x, y]` [m], world frame.
    pub pivot: Vec<f64>,
    /// Angular velocity [rad/s], counter-clockwise positive.
    pub omega: f64,
}

/// `linear = { velocity, omega }`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearSpec {
    /// Velocity `[vx, vy]` [m/s], world frame.
    pub velocity: Vec<f64>,
    /// Angular velocity [rad/s]; `None` means 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
}

/// `sine = { axis, amplitude, period, phase }`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineSpec {
    /// Direction `[ax, ay]` of the swing (non-zero; normalised), world frame.
    pub axis: Vec<f64>,
    /// Amplitude [m].
    pub amplitude: f64,
    /// Period [s], positive.
    pub period: f64,
    /// Phase [rad]; `None` means 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<f64>,
}

impl ScenarioSpec {
    /// Parses the TOML text of a scenario file; `origin` (a file name) goes
    /// into errors. Syntax errors carry toml's line and column; schema errors
    /// (unknown key, missing key, wrong type) carry the key path found from
    /// the error's place in the text. No validation beyond the shape.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<ScenarioSpec, ScenarioError> {
        // Parse the syntax first, so that a syntax error is never mistaken for
        // a schema error, and so that the spanned tree is there for locating keys.
        let tree = match DeTable::parse(text) {
            Ok(tree) => tree,
            Err(e) => {
                let lc = e.span().map(|s| line_column(text, s.start));
                return Err(
                    InputError::new(ErrorKind::Syntax, origin, "", format!("TOML syntax: {}", e.message())).at(lc)
                );
            }
        };
        toml::from_str::<ScenarioSpec>(text).map_err(|e| {
            // An empty span is toml's way of pointing at the whole document (a
            // missing top-level key): no key, no place.
            let span = e.span().filter(|s| !s.is_empty());
            let key = span.as_ref().map(|s| key_at_span(&tree, s.clone())).unwrap_or_default();
            let lc = span.map(|s| line_column(text, s.start));
            InputError::new(ErrorKind::Schema, origin, key, e.message().to_owned()).at(lc)
        })
    }

    /// The canonical TOML text of this document (the layout of
    /// docs/scenario-format.md: top-level keys, `[world]`, then one
    /// `[[obstacles]]` table each with inline `shape` and `motion`).
    /// Parsing the result gives back an equal `ScenarioSpec`.
    pub fn to_toml_string(&self) -> String {
        crate::writer::write_spec(self)
    }

    /// Writes [`ScenarioSpec::to_toml_string`] to `path` atomically (a
    /// temporary file beside it, then a rename). Does not validate.
    pub fn save_toml(&self, path: &std::path::Path) -> Result<(), ScenarioError> {
        crate::trajectory::write_atomically(path, self.to_toml_string().as_bytes())
    }
}

/// Line and column (from 1) of the value at `key` (a path as in errors), if
/// the text parses and has that key.
pub(crate) fn locate_key(text: &str, key: &str) -> Option<(usize, usize)> {
    let tree = DeTable::parse(text).ok()?;
    let mut segments = split_path(key)?.into_iter();
    let first = segments.next()?;
    let mut node: &Spanned<DeValue> = match first {
        Segment::Key(k) => tree.get_ref().iter().find(|(name, _)| name.get_ref() == k).map(|(_, v)| v)?,
        Segment::Index(_) => return None,
    };
    for seg in segments {
        node = match (seg, node.get_ref()) {
            (Segment::Key(k), DeValue::Table(t)) => t.iter().find(|(name, _)| name.get_ref() == k).map(|(_, v)| v)?,
            (Segment::Index(i), DeValue::Array(a)) => a.get(i)?,
            _ => return None,
        };
    }
    Some(line_column(text, node.span().start))
}

enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

/// Splits `a.b[3].c` into segments (None for a malformed path).
fn split_path(path: &str) -> Option<Vec<Segment<'_>>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() {
            return None;
        }
        out.push(Segment::Key(name));
        while let Some(stripped) = rest.strip_prefix('[') {
            let end = stripped.find(']')?;
            out.push(Segment::Index(stripped[..end].parse().ok()?));
            rest = &stripped[end + 1..];
        }
    }
    Some(out)
}

/// The key path of the innermost key or value whose text span contains `span`.
///
/// Array-of-tables elements (`[[obstacles]]`) have the header as their span
/// while their keys lie after it, so the search visits every node rather than
/// only those whose parent span contains the error.
fn key_at_span(tree: &Spanned<DeTable<'_>>, span: std::ops::Range<usize>) -> String {
    let mut best: Option<(usize, usize, String)> = None; // (span length, depth, path)
    let mut consider = |node_span: std::ops::Range<usize>, depth: usize, path: &str| {
        let contains = node_span.start <= span.start && span.end <= node_span.end;
        if !contains {
            return;
        }
        let len = node_span.end - node_span.start;
        let better = match &best {
            None => true,
            Some((best_len, best_depth, _)) => len < *best_len || (len == *best_len && depth > *best_depth),
        };
        if better {
            best = Some((len, depth, path.to_owned()));
        }
    };
    fn visit(
        value: &Spanned<DeValue<'_>>,
        path: &str,
        depth: usize,
        consider: &mut dyn FnMut(std::ops::Range<usize>, usize, &str),
    ) {
        consider(value.span(), depth, path);
        match value.get_ref() {
            DeValue::Table(t) => visit_table(t, path, depth, consider),
            DeValue::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    visit(v, &format!("{path}[{i}]"), depth + 1, consider);
                }
            }
            _ => {}
        }
    }
    fn visit_table(
        table: &DeTable<'_>,
        path: &str,
        depth: usize,
        consider: &mut dyn FnMut(std::ops::Range<usize>, usize, &str),
    ) {
        for (k, v) in table.iter() {
            let child = if path.is_empty() { k.get_ref().to_string() } else { format!("{path}.{}", k.get_ref()) };
            consider(k.span(), depth + 1, &child);
            visit(v, &child, depth + 1, consider);
        }
    }
    visit_table(tree.get_ref(), "", 0, &mut consider);
    best.map(|(_, _, p)| p).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = "name = 'a'\ndescription = 'd'\nrobot = 'unicycle1'\nstart = [1, 1, 0]\ngoal = [2, 2, 0]\n\
                        [world]\nmin = [0, 0]\nmax = [3, 3]\n";

    #[test]
    fn integers_read_as_floats_and_optional_keys_default() {
        let s = ScenarioSpec::from_toml_str(BASE, "t.toml").unwrap();
        assert_eq!(s.start, vec![1.0, 1.0, 0.0]);
        assert_eq!(s.goal_tolerance, None);
        assert!(s.obstacles.is_empty());
    }

    #[test]
    fn schema_errors_name_the_key_path() {
        let text = format!(
            "{BASE}[[obstacles]]\nshape = {{ box = [1, 1] }}\npose = [1, 1, 0]\n\n[[obstacles]]\nshape = {{ circle = 1 }}\n\
             motion = {{ rotate = {{ pivot = [1, 2], omega = 'fast' }} }}\n"
        );
        let e = ScenarioSpec::from_toml_str(&text, "t.toml").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Schema);
        assert_eq!(e.key(), "obstacles[1].motion.rotate.omega");
        assert!(e.reason().contains("invalid type"), "{e}");
        assert_eq!(e.line_column(), Some((15, 47)));
    }

    #[test]
    fn missing_key_in_an_array_of_tables_names_the_element() {
        let text = format!("{BASE}[[obstacles]]\nshape = {{ box = [1, 1] }}\n[[obstacles]]\npose = [1, 1, 0]\n");
        let e = ScenarioSpec::from_toml_str(&text, "t.toml").unwrap_err();
        assert_eq!(e.key(), "obstacles[1]");
        assert!(e.reason().contains("missing field `shape`"), "{e}");
    }

    #[test]
    fn locate_key_finds_values() {
        let text = format!("{BASE}[[obstacles]]\nshape = {{ box = [1, 1] }}\npose = [1, 1, 0]\n");
        assert_eq!(locate_key(&text, "start"), Some((4, 9)));
        assert_eq!(locate_key(&text, "obstacles[0].pose[2]"), Some((11, 15)));
        assert_eq!(locate_key(&text, "obstacles[1]"), None);
        assert_eq!(locate_key(&text, "nonsense[["), None);
    }
}
