//! Replays Dynobench's optimised solutions one step at a time.
//!
//! The files are unchanged copies in `tests/data/dynobench/` at the
//! repository root (provenance in its README). They print 6 significant digits, so each one-step prediction is
//! compared per component within 2.5e-5 (angles on SO(2)); a wrong integrator
//! misses by factors of 100 or more.

use std::path::PathBuf;

use dynoflux_dynamics::{Dynamics, RobotKind, angle};
use serde::Deserialize;

#[derive(Deserialize)]
struct Solution {
    cost: f64,
    states: Vec<Vec<f64>>,
    actions: Vec<Vec<f64>>,
}

fn reference_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/dynobench")
}

fn solution_files() -> Vec<(RobotKind, PathBuf)> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(reference_dir()).expect("tests/data/dynobench is part of the repository") {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if let Some(stem) = name.strip_suffix("__solution.yaml") {
            let model = stem.split("__").next().unwrap();
            out.push((RobotKind::from_dynobench_id(model).unwrap(), path));
        }
    }
    out.sort_by(|a, b| a.1.cmp(&b.1));
    out
}

/// Largest one-step error of `model` over the file, per component, angles on SO(2).
fn max_one_step_error(model: &dyn Dynamics, sol: &Solution) -> f64 {
    let mut worst: f64 = 0.0;
    let mut next = vec![0.0; model.nx()];
    for (k, u) in sol.actions.iter().enumerate() {
        model.step(&sol.states[k], u, &mut next);
        for (i, (&p, &s)) in next.iter().zip(&sol.states[k + 1]).enumerate() {
            let e = if model.angle_indices().contains(&i) { angle::distance(p, s) } else { (p - s).abs() };
            worst = worst.max(e);
        }
    }
    worst
}

#[test]
fn every_reference_solution_replays_step_by_step() {
    let files = solution_files();
    assert_eq!(files.len(), 9, "expected the nine shipped Dynobench solutions");
    for robot in RobotKind::ALL {
        assert!(files.iter().any(|(k, _)| *k == robot), "no reference solution for {robot}");
    }
    for (robot, path) in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let sol: Solution = serde_saphyr::from_str(&text).unwrap();
        let model = robot.model();
        assert_eq!(sol.states.len(), sol.actions.len() + 1, "{}", path.display());
        assert!(sol.states.iter().all(|s| s.len() == model.nx()));
        assert!(sol.actions.iter().all(|u| u.len() == model.nu()));
        // The stored cost is the duration.
        assert!((sol.cost - sol.actions.len() as f64 * model.dt()).abs() < 1e-6, "{}", path.display());
        let err = max_one_step_error(model.as_ref(), &sol);
        assert!(err <= 2.5e-5, "{}: max one-step error {err:e}", path.display());
    }
}

/// The test must be able to tell integrators apart: a semi-implicit Euler
/// step (new velocities first) misses the second-order models' data by far.
#[test]
fn semi_implicit_euler_does_not_fit_the_data() {
    struct SemiImplicit(dynoflux_dynamics::Unicycle2);
    let path = reference_dir().join("unicycle2_v0__bugtrap_0__solution.yaml");
    let sol: Solution = serde_saphyr::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let m = SemiImplicit(Default::default());
    let mut worst: f64 = 0.0;
    for (k, u) in sol.actions.iter().enumerate() {
        let x = &sol.states[k];
        let dt = m.0.dt();
        let v = x[3] + dt * u[0];
        let w = x[4] + dt * u[1];
        let pred = [x[0] + dt * v * x[2].cos(), x[1] + dt * v * x[2].sin(), angle::wrap(x[2] + dt * w)];
        for (p, s) in pred.iter().zip(&sol.states[k + 1]) {
            worst = worst.max((p - s).abs());
        }
    }
    assert!(worst > 1e-3, "semi-implicit error {worst:e} should be far above the 2.5e-5 tolerance");
}

/// The parameters hard-coded in the models are those of Dynobench's model files.
#[test]
fn parameters_match_the_dynobench_model_files() {
    #[derive(Deserialize, Default)]
    #[serde(default)]
    struct ModelFile {
        dt: f64,
        distance_weights: Vec<f64>,
        size: Vec<f64>,
        max_vel: Option<f64>,
        min_vel: Option<f64>,
        max_angular_vel: Option<f64>,
        min_angular_vel: Option<f64>,
        max_acc_abs: Option<f64>,
        max_f: Option<f64>,
        size_trailer: Option<Vec<f64>>,
        hitch_lengths: Option<Vec<f64>>,
        l: Option<f64>,
        max_steering_abs: Option<f64>,
    }
    for robot in RobotKind::ALL {
        let path = reference_dir().join(format!("model__{}.yaml", robot.dynobench_id()));
        let f: ModelFile = serde_saphyr::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let m = robot.model();
        assert_eq!(m.dt(), f.dt, "{robot}");
        let fp = m.footprint(&[0.0; 6][..m.nx()]);
        assert_eq!(fp.parts()[0].size.to_vec(), f.size, "{robot}");
        // Distance weights: distance of unit offsets along each group.
        let mut b = vec![0.0; m.nx()];
        b[0] = 1.0;
        assert!((m.distance(&vec![0.0; m.nx()], &b) - f.distance_weights[0]).abs() < 1e-12, "{robot}");
        let mut b = vec![0.0; m.nx()];
        b[2] = 0.5;
        assert!((m.distance(&vec![0.0; m.nx()], &b) - 0.5 * f.distance_weights[1]).abs() < 1e-12, "{robot}");
        match robot {
            RobotKind::Unicycle1 => {
                assert_eq!(m.control_upper(), &[f.max_vel.unwrap(), f.max_angular_vel.unwrap()]);
                assert_eq!(m.control_lower(), &[f.min_vel.unwrap(), f.min_angular_vel.unwrap()]);
            }
            RobotKind::Unicycle2 => {
                assert_eq!(m.control_upper()[0], f.max_acc_abs.unwrap());
                assert_eq!(m.state_upper()[3], f.max_vel.unwrap());
                assert_eq!(m.state_lower()[4], f.min_angular_vel.unwrap());
            }
            RobotKind::CarWithTrailer => {
                assert_eq!(m.control_upper(), &[f.max_vel.unwrap(), f.max_steering_abs.unwrap()]);
                assert_eq!(m.control_lower()[0], f.min_vel.unwrap());
                assert_eq!(fp.parts()[1].size.to_vec(), f.size_trailer.unwrap());
                let d = f.hitch_lengths.unwrap()[0];
                assert!((fp.parts()[1].pose[0] + d).abs() < 1e-12, "trailer centre d behind the car");
                assert_eq!(f.l, Some(0.25));
            }
            RobotKind::PlanarRotor => {
                assert_eq!(m.control_upper(), &[f.max_f.unwrap(), f.max_f.unwrap()]);
                assert_eq!(m.state_upper()[3], f.max_vel.unwrap());
                assert_eq!(m.state_upper()[5], f.max_angular_vel.unwrap());
            }
        }
    }
}
