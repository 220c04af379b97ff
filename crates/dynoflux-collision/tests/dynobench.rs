//! Dynobench's reference solutions are collision-free in their own problems
//! (penetration at most 1 cm), with our footprints and the problems' boxes.

use dynoflux_collision::{Motion, Obstacle, Shape, World};
use dynoflux_dynamics::RobotKind;
use serde::Deserialize;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/dynobench");

#[derive(Deserialize)]
struct Problem {
    environment: Environment,
    robots: Vec<Robot>,
}

#[derive(Deserialize)]
struct Environment {
    min: Vec<f64>,
    max: Vec<f64>,
    obstacles: Vec<YamlObstacle>,
}

#[derive(Deserialize)]
struct YamlObstacle {
    #[serde(rename = "type")]
    kind: String,
    center: Vec<f64>,
    size: Vec<f64>,
}

#[derive(Deserialize)]
struct Robot {
    #[serde(rename = "type")]
    kind: String,
}

#[derive(Deserialize)]
struct Solution {
    states: Vec<Vec<f64>>,
}

fn world_of(env: &Environment) -> World {
    let obstacles = env
        .obstacles
        .iter()
        .map(|o| {
            let shape = match o.kind.as_str() {
                "box" => Shape::new_box([o.size[0], o.size[1]]).unwrap(),
                "sphere" => Shape::circle(o.size[0]).unwrap(),
                other => panic!("unknown obstacle type {other}"),
            };
            Obstacle::new(shape, Motion::Static { pose: [o.center[0], o.center[1], 0.0] }).unwrap()
        })
        .collect();
    World::new([env.min[0], env.min[1]], [env.max[0], env.max[1]], obstacles).unwrap()
}

#[test]
fn reference_solutions_are_collision_free() {
    let mut checked = 0;
    let mut entries: Vec<_> = std::fs::read_dir(DIR).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for path in entries {
        let name = path.file_name().unwrap().to_str().unwrap().to_owned();
        let Some(stem) = name.strip_suffix("__problem.yaml") else { continue };
        let problem: Problem = serde_saphyr::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let solution_path = path.with_file_name(format!("{stem}__solution.yaml"));
        let solution: Solution = serde_saphyr::from_str(&std::fs::read_to_string(&solution_path).unwrap()).unwrap();
        let model = RobotKind::from_dynobench_id(&problem.robots[0].kind).unwrap().model();
        let world = world_of(&problem.environment);
        let dt = model.dt();
        let mut worst: f64 = 0.0;
        let mut worst_between: f64 = 0.0;
        let mut clearance = f64::INFINITY;
        for (k, x) in solution.states.iter().enumerate() {
            assert_eq!(x.len(), model.nx(), "{stem}: state {k}");
            worst = worst.max(world.penetration(model.as_ref(), x, k as f64 * dt));
            clearance = clearance.min(world.signed_distance(model.as_ref(), x, k as f64 * dt, f64::INFINITY).distance);
            if k > 0 {
                let a = &solution.states[k - 1];
                let between = world.max_penetration_on_segment(model.as_ref(), a, x, (k - 1) as f64 * dt, dt, 4);
                worst_between = worst_between.max(between);
            }
        }
        println!(
            "{stem}: {} states, worst penetration {worst:.4} m at states, {worst_between:.4} m between, clearance {clearance:.4} m",
            solution.states.len()
        );
        assert!(worst <= 0.01, "{stem}: penetration {worst} m");
        assert!(worst_between <= 0.01, "{stem}: penetration between states {worst_between} m");
        // The solutions keep Dynobench's optimiser margin of about 3 cm to the
        // nearest obstacle: seeing that margin shows the obstacles really are in play.
        if !world.obstacles().is_empty() {
            assert!(clearance > 0.0 && clearance < 0.05, "{stem}: clearance {clearance} m");
        }
        let flat: Vec<f64> = solution.states.concat();
        assert_eq!(world.first_collision(model.as_ref(), &flat, 0.0, dt), None, "{stem}: the sequence check disagrees");
        checked += 1;
    }
    assert_eq!(checked, 9);
}
