mod common;
use common::*;
use dynoflux_ddp::*;
#[test]
fn trace() {
    let model = if std::env::var("UNB").is_ok() { CrocoUnicycle::unbounded() } else { CrocoUnicycle::bounded(0.5) };
    let steps: usize = std::env::var("T").ok().and_then(|s| s.parse().ok()).unwrap_or(100);
    let (xs, us) = croco_warm_start(steps);
    let mut prev = f64::NAN;
    let stride: usize = std::env::var("S").ok().and_then(|s| s.parse().ok()).unwrap_or(100);
    for it in (0..3000).step_by(stride) {
        let options = SolverOptions {
            max_iter: it,
            dynamics_curvature: if std::env::var("SO").is_ok() {
                DynamicsCurvature::FiniteDifference
            } else {
                DynamicsCurvature::GaussNewton
            },
            ..SolverOptions::default()
        };
        let sol = solve(&model, &CrocoUnicycleCost, &CROCO_X0, 0.0, &xs, &us, &options).unwrap();
        let nb = sol.controls.iter().filter(|u| u.abs() == 0.5).count();
        eprintln!(
            "{it:4} {:?} cost {:.10} dcost {:.3e} trials {} reg {:.1e} at-bound {nb}",
            sol.status,
            sol.cost,
            prev - sol.cost,
            sol.line_search_trials,
            sol.regularization
        );
        prev = sol.cost;
        if sol.status != Termination::MaxIterations {
            break;
        }
    }
}
#[test]
fn trace_repair() {
    let seed: u64 = std::env::var("SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(2024);
    let model = dynoflux_dynamics::RobotKind::Unicycle1.model();
    let (field, xs, us, start, goal) = repair_problem(seed);
    let cost = RepairCost::for_model(model.as_ref(), &goal, Some([[-3.0, -3.0], [3.0, 3.0]]), Some(&field)).unwrap();
    let mut prev_trials = 0;
    for it in 0..=std::env::var("N").ok().and_then(|s| s.parse().ok()).unwrap_or(50) {
        let options = SolverOptions {
            max_iter: it,
            dynamics_curvature: if std::env::var("SO").is_ok() {
                DynamicsCurvature::FiniteDifference
            } else {
                DynamicsCurvature::GaussNewton
            },
            reg_init: std::env::var("REG").ok().and_then(|s| s.parse().ok()).unwrap_or(1e-9),
            ..SolverOptions::repair()
        };
        let sol = solve(model.as_ref(), &cost, &start, 0.0, &xs, &us, &options).unwrap();
        let mut grad = [0.0; 3];
        let min = (0..=150)
            .map(|k| field.signed_distance(&sol.states[k * 3..(k + 1) * 3], k as f64 * 0.1, 1e9, &mut grad))
            .fold(f64::MAX, f64::min);
        eprintln!(
            "{it:3} {:?} cost {:.6} gap {:.2e} trials {} reg {:.0e} minclear {min:.4}",
            sol.status,
            sol.cost,
            sol.max_gap,
            sol.line_search_trials - prev_trials,
            sol.regularization
        );
        prev_trials = sol.line_search_trials;
        if sol.status != Termination::MaxIterations {
            break;
        }
    }
}
#[test]
fn diag_repair() {
    let model = dynoflux_dynamics::RobotKind::Unicycle1.model();
    let (field, xs, us, start, goal) = repair_problem(2024);
    let cost = RepairCost::for_model(model.as_ref(), &goal, Some([[-3.0, -3.0], [3.0, 3.0]]), Some(&field)).unwrap();
    let options = SolverOptions { max_iter: 200, ..SolverOptions::repair() };
    let sol = solve(model.as_ref(), &cost, &start, 0.0, &xs, &us, &options).unwrap();
    eprintln!("{:?} {}", sol.status, sol.iterations);
    for k in 0..=150 {
        let x = &sol.states[k * 3..(k + 1) * 3];
        let t = k as f64 * 0.1;
        let ds: Vec<(usize, f64)> = field
            .discs
            .iter()
            .enumerate()
            .map(|(i, d)| {
                let c = d.centre(t);
                (i, (x[0] - c[0]).hypot(x[1] - c[1]) - d.radius - field.robot_radius)
            })
            .filter(|(_, d)| *d < 0.05)
            .collect();
        if !ds.is_empty() {
            eprintln!(
                "k {k} x {:.3} {:.3} {:.3} u {:?} near {:?}",
                x[0],
                x[1],
                x[2],
                sol.controls.get(k * 2..k * 2 + 2),
                ds
            );
        }
    }
    for (i, d) in field.discs.iter().enumerate() {
        eprintln!("disc {i}: {:?}", d);
    }
}
#[test]
fn trace_rotor() {
    let model = dynoflux_dynamics::RobotKind::PlanarRotor.model();
    let x0 = [0.0; 6];
    let goal = [0.0, 0.3, 0.0, 0.0, 0.0, 0.0];
    let cost = RepairCost::for_model(model.as_ref(), &goal, None, None).unwrap();
    let steps = 100;
    let controls = [1.0, 1.0].repeat(steps);
    let xs = vec![0.0; (steps + 1) * 6];
    let mut prev_trials = 0;
    for it in 0..60 {
        let options = SolverOptions {
            max_iter: it,
            dynamics_curvature: if std::env::var("GN").is_ok() {
                DynamicsCurvature::GaussNewton
            } else {
                DynamicsCurvature::FiniteDifference
            },
            ..SolverOptions::repair()
        };
        let sol = solve(model.as_ref(), &cost, &x0, 0.0, &xs, &controls, &options).unwrap();
        eprintln!(
            "{it:3} {:?} cost {:.6} gap {:.2e} trials {} reg {:.0e} bp {}",
            sol.status,
            sol.cost,
            sol.max_gap,
            sol.line_search_trials - prev_trials,
            sol.regularization,
            sol.backward_passes
        );
        prev_trials = sol.line_search_trials;
        if sol.status != Termination::MaxIterations {
            break;
        }
    }
}
