//! The independent checker: it accepts Dynobench's reference solutions on
//! their imported problems and rejects broken trajectories, each for the
//! right reason.

use std::path::PathBuf;

use dynoflux_dynamics::{Dynamics, RobotKind};
use dynoflux_scenario::{DEFAULT_IMPORT_GOAL_TOLERANCE, Scenario, ScenarioSpec, Trajectory, check, import_dynobench};

fn reference_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/dynobench"))
}

/// (problem stem, scenario, solution) for every problem with a stored solution.
fn reference_pairs() -> Vec<(String, Scenario, Trajectory)> {
    let dir = reference_dir();
    let mut out = Vec::new();
    let mut entries: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for path in entries {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let Some(stem) = name.strip_suffix("__problem.yaml") else { continue };
        let solution = dir.join(format!("{stem}__solution.yaml"));
        if !solution.exists() {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let spec = import_dynobench(&text, &name, DEFAULT_IMPORT_GOAL_TOLERANCE).unwrap();
        // The import writes TOML that loads back to the same document.
        let toml = spec.to_toml_string();
        assert_eq!(ScenarioSpec::from_toml_str(&toml, &name).unwrap(), spec);
        let scenario = Scenario::from_toml_str(&toml, &name).unwrap_or_else(|e| panic!("{e}"));
        let sol_text = std::fs::read_to_string(&solution).unwrap();
        let traj = Trajectory::from_dynobench_solution(&sol_text, &solution.display().to_string(), scenario.robot())
            .unwrap_or_else(|e| panic!("{e}"));
        out.push((stem.to_owned(), scenario, traj));
    }
    out
}

#[test]
fn reference_solutions_pass_on_their_imported_problems() {
    let pairs = reference_pairs();
    assert_eq!(pairs.len(), 9, "expected the nine shipped Dynobench problem and solution pairs");
    for (stem, scenario, traj) in &pairs {
        let report = check(scenario, traj);
        assert!(report.is_valid(), "{stem}:\n{report}");
        // Dynobench's own goal tolerance on d_Q is 3e-2; its solutions meet it in our distance too.
        assert!(report.goal_distance.value < 3e-2, "{stem}: goal distance {}", report.goal_distance.value);
        // 6-digit rounding leaves a defect far below the 1e-2 tolerance.
        assert!(report.max_defect.value < 1e-3, "{stem}: defect {}", report.max_defect.value);
    }
}

fn bugtrap() -> (Scenario, Trajectory) {
    reference_pairs().into_iter().find(|(s, _, _)| s == "unicycle1_v0__bugtrap_0").map(|(_, s, t)| (s, t)).unwrap()
}

#[test]
fn a_state_moved_by_a_tenth_breaks_the_dynamics() {
    let (scenario, mut traj) = bugtrap();
    traj.states[100][1] += 0.1;
    let report = check(&scenario, &traj);
    assert!(!report.is_valid());
    assert!(report.max_defect.value > 0.09, "{report}");
    assert!(matches!(report.max_defect.at, Some(99 | 100)), "{report}");
}

#[test]
fn a_trajectory_that_stops_short_misses_the_goal() {
    let (scenario, mut traj) = bugtrap();
    let keep = traj.controls.len() - 40;
    traj.controls.truncate(keep);
    traj.states.truncate(keep + 1);
    traj.cost = keep as f64 * traj.dt;
    let report = check(&scenario, &traj);
    assert_eq!(report.failures(), vec!["goal distance"], "{report}");
}

#[test]
fn a_wrong_cost_or_dt_is_reported() {
    let (scenario, mut traj) = bugtrap();
    traj.cost += 0.1;
    assert_eq!(check(&scenario, &traj).failures(), vec!["cost error [s]"]);
    let (scenario, mut traj) = bugtrap();
    traj.dt = 0.05;
    assert!(check(&scenario, &traj).failures().contains(&"dt error [s]"));
}

/// An empty corridor for a first-order unicycle driving straight along y = 2.
fn corridor(extra_obstacles: &str, goal_x: f64) -> Scenario {
    let text = format!(
        "name = 'test/corridor'\ndescription = 'straight drive'\nrobot = 'unicycle1'\nstart = [1.0, 2.0, 0.0]\n\
         goal = [{goal_x}, 2.0, 0.0]\n[world]\nmin = [0.0, 0.0]\nmax = [10.0, 4.0]\n{extra_obstacles}"
    );
    Scenario::from_toml_str(&text, "corridor.toml").unwrap_or_else(|e| panic!("{e}"))
}

fn straight(model: &dyn Dynamics, controls: Vec<Vec<f64>>) -> Trajectory {
    let flat: Vec<f64> = controls.iter().flatten().copied().collect();
    let states: Vec<Vec<f64>> = model.rollout(&[1.0, 2.0, 0.0], &flat).chunks(3).map(|c| c.to_vec()).collect();
    Trajectory::new(RobotKind::Unicycle1, states, controls)
}

#[test]
fn a_control_out_of_bounds_is_rejected() {
    let scenario = corridor("", 3.0);
    let mut controls = vec![vec![0.5, 0.0]; 40];
    let ok = straight(scenario.model(), controls.clone());
    assert!(check(&scenario, &ok).is_valid(), "{}", check(&scenario, &ok));
    controls[10][0] = 0.6;
    let bad = straight(scenario.model(), controls);
    let report = check(&scenario, &bad);
    assert_eq!(report.failures(), vec!["max control violation"], "{report}");
    assert_eq!(report.max_control_violation.at, Some(10));
    assert!((report.max_control_violation.value - 0.1).abs() < 1e-12);
}

#[test]
fn an_obstacle_crossing_between_two_states_is_caught_by_the_sub_steps() {
    // A thin bar sweeps up across the corridor at 20 m/s: at y = 0.5 at t = 0 and at
    // y = 2.5 at t = 0.1 (both clear of the robot, whose box spans y in [1.875, 2.125]),
    // it crosses the robot at t = 0.07 to 0.08, between states 0 and 1.
    let bar = "[[obstacles]]\nshape = { box = [3.0, 0.02] }\npose = [2.0, 0.5, 0.0]\n\
               motion = { linear = { velocity = [0.0, 20.0] } }\n";
    let scenario = corridor(bar, 3.0);
    let traj = straight(scenario.model(), vec![vec![0.5, 0.0]; 40]);
    let report = check(&scenario, &traj);
    assert_eq!(report.max_penetration.value, 0.0, "{report}");
    assert_eq!(report.failures(), vec!["max penetration at sub-steps [m]"], "{report}");
    assert_eq!(report.max_substep_penetration.at, Some(0));
}

#[test]
fn a_state_in_collision_is_rejected() {
    let post = "[[obstacles]]\nshape = { circle = 0.2 }\npose = [2.0, 2.3, 0.0]\n";
    let scenario = corridor(post, 3.0);
    let traj = straight(scenario.model(), vec![vec![0.5, 0.0]; 40]);
    let report = check(&scenario, &traj);
    assert!(report.failures().contains(&"max penetration at states [m]"), "{report}");
    assert!(report.max_penetration.value > 0.02);
}

#[test]
fn leaving_the_world_is_a_state_violation() {
    let scenario = corridor("", 9.9);
    // Drive past the goal and out of the right edge at x = 10.
    let traj = straight(scenario.model(), vec![vec![0.5, 0.0]; 200]);
    let report = check(&scenario, &traj);
    assert!(report.failures().contains(&"max state violation"), "{report}");
    assert!((report.max_state_violation.value - 1.0).abs() < 1e-9, "{report}");
}

#[test]
fn the_hitch_limit_counts_as_a_state_bound() {
    let text = "name = 'test/car'\ndescription = 'car'\nrobot = 'car_with_trailer'\nstart = [1.0, 2.0, 0.0, 0.0]\n\
                goal = [1.0, 2.0, 0.0, 0.0]\n[world]\nmin = [0.0, 0.0]\nmax = [10.0, 4.0]\n";
    let scenario = Scenario::from_toml_str(text, "car.toml").unwrap();
    let model = scenario.model();
    let x0 = vec![1.0, 2.0, 0.0, 0.0];
    let x1 = vec![1.0, 2.0, 0.0, 1.2]; // teleported trailer: hitch 1.2 rad > pi/4
    let mut x2 = vec![0.0; 4];
    model.step(&x1, &[0.0, 0.0], &mut x2);
    let traj = Trajectory::new(RobotKind::CarWithTrailer, vec![x0, x1, x2], vec![vec![0.0, 0.0]; 2]);
    let report = check(&scenario, &traj);
    assert!(report.failures().contains(&"max state violation"), "{report}");
    assert!((report.max_state_violation.value - (1.2 - std::f64::consts::FRAC_PI_4)).abs() < 1e-9);
}

#[test]
fn another_robot_cannot_be_measured() {
    let scenario = corridor("", 3.0);
    let traj = Trajectory::new(RobotKind::Unicycle2, vec![vec![1.0, 2.0, 0.0, 0.0, 0.0]], vec![]);
    let report = check(&scenario, &traj);
    assert!(!report.is_valid());
    assert!(report.problem.as_deref().unwrap().contains("unicycle2"));
    let mut broken = straight(scenario.model(), vec![vec![0.5, 0.0]; 4]);
    broken.states[2].pop();
    let report = check(&scenario, &broken);
    assert!(report.problem.as_deref().unwrap().contains("states[2]"), "{report}");
}
