//! Import of Dynobench problem YAML (Dynobench's `envs/<model>/<env>.yaml`) into a `ScenarioSpec`.
//!
//! Dynobench reads only `name`, `environment` (`min`, `max`, `obstacles` with
//! `type`, `center`, `size`) and `robots` (`type`, `start`, `goal`) and
//! ignores every other key; the import does the same. Boxes become `box`
//! shapes (full side lengths, axis-aligned), spheres become `circle` shapes
//! (`size = [radius]`). A third coordinate (3-D bounds, centres or box
//! heights) is dropped. Only single-robot problems are imported. All
//! obstacles are static; motions can be added to the TOML afterwards.

use dynoflux_dynamics::RobotKind;
use serde::Deserialize;

use crate::error::{ErrorKind, ImportError, InputError};
use crate::spec::{ObstacleSpec, ScenarioSpec, ShapeSpec, WorldSpec};

/// The goal tolerance given to imported problems unless told otherwise
/// (docs/scenario-format.md).
pub const DEFAULT_IMPORT_GOAL_TOLERANCE: f64 = 0.3;

#[derive(Deserialize)]
struct Problem {
    name: Option<String>,
    environment: Environment,
    robots: Vec<Robot>,
}

#[derive(Deserialize)]
struct Environment {
    min: Vec<f64>,
    max: Vec<f64>,
    #[serde(default)]
    obstacles: Vec<Obstacle>,
}

#[derive(Deserialize)]
struct Obstacle {
    #[serde(rename = "type")]
    kind: String,
    center: Vec<f64>,
    size: Vec<f64>,
}

#[derive(Deserialize)]
struct Robot {
    #[serde(rename = "type")]
    kind: String,
    start: Vec<f64>,
    goal: Vec<f64>,
}

/// Converts a Dynobench problem (YAML text; `origin` names it in errors) into
/// our scenario document, with `goal_tolerance` (use
/// [`DEFAULT_IMPORT_GOAL_TOLERANCE`] when not told otherwise).
///
/// The name is `<robot>/<problem name>` (the YAML `name`, else the file stem
/// of `origin`); the description says where it came from. The result is not
/// yet validated as a scenario (`Scenario::from_spec` does that: a start in
/// collision, say, is reported there).
pub fn import_dynobench(yaml_text: &str, origin: &str, goal_tolerance: f64) -> Result<ScenarioSpec, ImportError> {
    let problem: Problem = serde_saphyr::from_str(yaml_text)
        .map_err(|e| InputError::new(ErrorKind::Syntax, origin, "", format!("YAML: {e}")))?;
    let bad = |key: String, reason: String| InputError::invalid(origin, key, reason);
    let robot = match problem.robots.as_slice() {
        [one] => one,
        [] => return Err(bad("robots".into(), "no robot given".into())),
        more => {
            return Err(bad(
                "robots".into(),
                format!("{} robots: only single-robot problems are imported", more.len()),
            ));
        }
    };
    let kind = RobotKind::from_dynobench_id(&robot.kind).map_err(|e| bad("robots[0].type".into(), e.to_string()))?;
    let corner = |key: &str, v: &[f64]| -> Result<Vec<f64>, ImportError> {
        if v.len() < 2 {
            return Err(bad(format!("environment.{key}"), format!("needs 2 (or 3) numbers, got {}", v.len())));
        }
        Ok(v[..2].to_vec())
    };
    let world =
        WorldSpec { min: corner("min", &problem.environment.min)?, max: corner("max", &problem.environment.max)? };
    let mut obstacles = Vec::with_capacity(problem.environment.obstacles.len());
    for (i, o) in problem.environment.obstacles.iter().enumerate() {
        let key = |k: &str| format!("environment.obstacles[{i}].{k}");
        if o.center.len() < 2 {
            return Err(bad(key("center"), format!("needs 2 (or 3) numbers, got {}", o.center.len())));
        }
        let shape = match o.kind.as_str() {
            "box" => {
                if o.size.len() < 2 {
                    return Err(bad(key("size"), format!("a box needs 2 (or 3) side lengths, got {}", o.size.len())));
                }
                ShapeSpec::Box(o.size[..2].to_vec())
            }
            "sphere" => {
                if o.size.is_empty() {
                    return Err(bad(key("size"), "a sphere needs [radius]".into()));
                }
                ShapeSpec::Circle(o.size[0])
            }
            other => return Err(bad(key("type"), format!("unknown obstacle type `{other}` (expected box or sphere)"))),
        };
        obstacles.push(ObstacleSpec { shape, pose: Some(vec![o.center[0], o.center[1], 0.0]), motion: None });
    }
    let problem_name = problem.name.clone().unwrap_or_else(|| {
        std::path::Path::new(origin).file_stem().map_or_else(|| "imported".to_owned(), |s| s.to_string_lossy().into())
    });
    Ok(ScenarioSpec {
        name: format!("{}/{}", kind.name(), problem_name),
        description: format!(
            "Imported from the Dynobench problem {file} (static obstacles).",
            file = file_name(origin)
        ),
        robot: kind.name().to_owned(),
        start: robot.start.clone(),
        goal: robot.goal.clone(),
        goal_tolerance: Some(goal_tolerance),
        notes: None,
        paper_cost: None,
        timing: None,
        earliest_arrival: None,
        witness: None,
        static_witness: None,
        world,
        obstacles,
    })
}

/// The last component of a path-like origin (the whole origin if it has none).
fn file_name(origin: &str) -> String {
    std::path::Path::new(origin).file_name().map_or_else(|| origin.to_owned(), |f| f.to_string_lossy().into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn example_room_imports() {
        let yaml = "name: example-room\nenvironment:\n  min: [0, 0]\n  max: [4, 2]\n  obstacles:\n    \
                    - {type: box, center: [2.0, 0.6], size: [0.2, 1.2]}\n    \
                    - {type: sphere, center: [3.0, 1.5], size: [0.25]}\nrobots:\n  - type: unicycle1_v0\n    \
                    start: [0.5, 1.0, 0.0]\n    goal: [3.5, 0.5, 1.5708]\n";
        let spec = import_dynobench(yaml, "room.yaml", 0.3).unwrap();
        assert_eq!(spec.name, "unicycle1/example-room");
        assert_eq!(spec.robot, "unicycle1");
        assert_eq!(spec.world.max, vec![4.0, 2.0]);
        assert_eq!(spec.obstacles[0].shape, ShapeSpec::Box(vec![0.2, 1.2]));
        assert_eq!(spec.obstacles[1].shape, ShapeSpec::Circle(0.25));
        assert_eq!(spec.obstacles[1].pose, Some(vec![3.0, 1.5, 0.0]));
        assert_eq!(spec.goal_tolerance, Some(0.3));
    }

    #[test]
    fn bad_problems_are_errors() {
        let e = import_dynobench("environment: {min: [0,0], max: [1,1]}\nrobots: []\n", "p.yaml", 0.3).unwrap_err();
        assert_eq!(e.key(), "robots");
        let e = import_dynobench(
            "environment: {min: [0,0], max: [1,1]}\nrobots: [{type: boat, start: [0], goal: [0]}]\n",
            "p.yaml",
            0.3,
        )
        .unwrap_err();
        assert_eq!(e.key(), "robots[0].type");
        let e = import_dynobench(
            "environment: {min: [0,0], max: [1,1], obstacles: [{type: cone, center: [0,0], size: [1]}]}\n\
             robots: [{type: unicycle1_v0, start: [0,0,0], goal: [0,0,0]}]\n",
            "p.yaml",
            0.3,
        )
        .unwrap_err();
        assert_eq!(e.key(), "environment.obstacles[0].type");
        assert_eq!(import_dynobench("{{{", "p.yaml", 0.3).unwrap_err().kind(), ErrorKind::Syntax);
    }
}
