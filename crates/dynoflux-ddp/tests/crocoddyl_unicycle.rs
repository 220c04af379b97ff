//! Crocoddyl's unicycle example reproduced: same dynamics, cost, start and
//! warm start; our converged cost matches Crocoddyl 3.2.1 FDDP's.

mod common;

use common::{CROCO_X0, CrocoUnicycle, CrocoUnicycleCost, croco_warm_start};
use dynoflux_ddp::{DynamicsCurvature, SolverOptions, Termination, Workspace, solve, solve_with};
use dynoflux_dynamics::Dynamics;

/// (T, Crocoddyl FDDP's converged cost).
const REFERENCE: [(usize, f64); 3] = [(50, 249.912618), (100, 250.039320), (200, 250.104608)];

#[test]
fn unbounded_costs_match_crocoddyl() {
    let model = CrocoUnicycle::unbounded();
    for (steps, reference) in REFERENCE {
        let (xs, us) = croco_warm_start(steps);
        let sol = solve(&model, &CrocoUnicycleCost, &CROCO_X0, 0.0, &xs, &us, &SolverOptions::default()).unwrap();
        assert_eq!(sol.status, Termination::Converged, "T = {steps}: {sol:?}");
        assert!((sol.cost - reference).abs() < 1e-5, "T = {steps}: cost {} vs Crocoddyl {reference}", sol.cost);
        assert_eq!(sol.max_gap, 0.0);
        assert!(sol.iterations <= 20, "T = {steps}: {} iterations", sol.iterations);
        eprintln!("T = {steps}: cost {:.9}, {} iterations", sol.cost, sol.iterations);
    }
}

/// Solves the |u| <= 0.5 problem and checks the box at the solution.
fn solve_boxed(steps: usize, options: &SolverOptions) -> dynoflux_ddp::Solution {
    let model = CrocoUnicycle::bounded(0.5);
    let (xs, us) = croco_warm_start(steps);
    let sol = solve(&model, &CrocoUnicycleCost, &CROCO_X0, 0.0, &xs, &us, options).unwrap();
    assert_eq!(sol.status, Termination::Converged, "T = {steps}: {:?} after {}", sol.status, sol.iterations);
    assert!(sol.controls.iter().all(|u| (-0.5..=0.5).contains(u)), "a control leaves the box");
    assert!(sol.controls.iter().any(|u| u.abs() == 0.5), "no control is on its bound");
    let reference = REFERENCE.iter().find(|(t, _)| *t == steps).unwrap().1;
    assert!(sol.cost > reference, "the box cannot make the problem cheaper");
    assert_eq!(model.rollout(&CROCO_X0, &sol.controls), sol.states);
    sol
}

#[test]
fn box_limits_hold_exactly_and_gauss_newton_converges() {
    // Crocoddyl's BoxFDDP needs 75 iterations here.
    let sol = solve_boxed(50, &SolverOptions { max_iter: 200, ..SolverOptions::default() });
    eprintln!("|u| <= 0.5, T = 50, Gauss-Newton: cost {:.9}, {} iterations", sol.cost, sol.iterations);
}

#[test]
fn box_limits_hold_exactly_and_full_ddp_converges_on_every_horizon() {
    // Crocoddyl's BoxFDDP does not converge in 100 iterations at T = 100, 200.
    let options = SolverOptions {
        max_iter: 150,
        dynamics_curvature: DynamicsCurvature::FiniteDifference,
        ..SolverOptions::default()
    };
    for (steps, _) in REFERENCE {
        let sol = solve_boxed(steps, &options);
        eprintln!("|u| <= 0.5, T = {steps}, full DDP: cost {:.9}, {} iterations", sol.cost, sol.iterations);
    }
}

#[test]
fn warm_start_with_a_gap_converges_and_closes_it() {
    let model = CrocoUnicycle::unbounded();
    let steps = 100;
    let (mut xs, us) = croco_warm_start(steps);
    // A jump of 0.3 in x in the middle of the guess.
    for k in steps / 2..=steps {
        xs[k * 3] += 0.3;
    }
    let sol = solve(&model, &CrocoUnicycleCost, &CROCO_X0, 0.0, &xs, &us, &SolverOptions::default()).unwrap();
    assert_eq!(sol.status, Termination::Converged, "{sol:?}");
    assert!(sol.max_gap < 1e-6);
    assert!((sol.cost - 250.039320).abs() < 1e-5, "cost {}", sol.cost);
    eprintln!("gap warm start: {} iterations", sol.iterations);
    // Smoothing the guess first reaches the same optimum.
    let options = SolverOptions { smoothing_passes: 3, ..SolverOptions::default() };
    let smoothed = solve(&model, &CrocoUnicycleCost, &CROCO_X0, 0.0, &xs, &us, &options).unwrap();
    assert_eq!(smoothed.status, Termination::Converged);
    assert!((smoothed.cost - 250.039320).abs() < 1e-5);
}

#[test]
fn a_reused_workspace_gives_the_same_results() {
    let mut ws = Workspace::default();
    let options = SolverOptions::default();
    for steps in [50, 20, 50] {
        for limit in [f64::INFINITY, 0.5] {
            let model = CrocoUnicycle { lo: [-limit; 2], hi: [limit; 2] };
            let (xs, us) = croco_warm_start(steps);
            let fresh = solve(&model, &CrocoUnicycleCost, &CROCO_X0, 0.0, &xs, &us, &options).unwrap();
            let reused = solve_with(&mut ws, &model, &CrocoUnicycleCost, &CROCO_X0, 0.0, &xs, &us, &options).unwrap();
            assert_eq!((fresh.status, fresh.iterations), (reused.status, reused.iterations));
            assert_eq!(fresh.states, reused.states);
            assert_eq!(fresh.controls, reused.controls);
        }
    }
}

#[test]
fn same_input_same_output() {
    let model = CrocoUnicycle::bounded(0.5);
    let (mut xs, us) = croco_warm_start(60);
    xs[90] += 0.3;
    let options = SolverOptions { max_iter: 30, ..SolverOptions::default() };
    let a = solve(&model, &CrocoUnicycleCost, &CROCO_X0, 0.0, &xs, &us, &options).unwrap();
    let b = solve(&model, &CrocoUnicycleCost, &CROCO_X0, 0.0, &xs, &us, &options).unwrap();
    assert_eq!(a.status, b.status);
    assert_eq!(a.iterations, b.iterations);
    assert_eq!(a.cost.to_bits(), b.cost.to_bits());
    assert_eq!(a.states, b.states);
    assert_eq!(a.controls, b.controls);
}
