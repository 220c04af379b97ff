//! The repair cost's terms and derivatives, its constructor's errors, and
//! repairs on the other three robots.

mod common;

use common::{DiscField, MovingDisc};
use dynoflux_ddp::{
    Cost, CostWeights, DistanceField, RepairCost, RepairCostError, RunningDerivatives, SolveError, SolverOptions,
    TerminalDerivatives, Termination, solve,
};
use dynoflux_dynamics::random::uniform;
use dynoflux_dynamics::{CarWithTrailer, Dynamics, RobotKind};
use nalgebra::DMatrix;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

const WORLD: [[f64; 2]; 2] = [[-1.0, -1.0], [1.0, 1.0]];

fn field() -> DiscField {
    DiscField {
        discs: vec![
            MovingDisc { start: [0.2, -0.3], velocity: [0.1, 0.2], radius: 0.3 },
            MovingDisc { start: [-0.5, 0.4], velocity: [0.0, 0.0], radius: 0.25 },
        ],
        robot_radius: 0.1,
    }
}

/// Central-difference gradient check of running and terminal costs at random
/// states near obstacles, walls, velocity limits and (car) the hitch limit,
/// plus symmetry and positive semi-definiteness of the Gauss-Newton Hessians.
#[test]
fn derivatives_match_finite_differences_for_every_robot() {
    let field = field();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for kind in RobotKind::ALL {
        let model = kind.model();
        let (nx, nu) = (model.nx(), model.nu());
        let mut goal = vec![0.0; nx];
        model.sample_state(&mut rng, [-1.0, -1.0], [1.0, 1.0], &mut goal);
        let cost = RepairCost::for_model(model.as_ref(), &goal, Some(WORLD), Some(&field)).unwrap();
        let mut active = [0usize; 2];
        for trial in 0..200 {
            let mut x = vec![0.0; nx];
            model.sample_state(&mut rng, [-1.1, -1.1], [1.1, 1.1], &mut x);
            // Push velocities past their bounds sometimes, and the trailer past
            // the hitch limit.
            for v in x.iter_mut().skip(3) {
                *v *= 1.2;
            }
            if kind == RobotKind::CarWithTrailer {
                x[3] = dynoflux_dynamics::angle::wrap(x[2] + uniform(&mut rng, -1.3, 1.3));
            }
            let u: Vec<f64> =
                (0..nu).map(|a| uniform(&mut rng, model.control_lower()[a], model.control_upper()[a])).collect();
            let t = uniform(&mut rng, 0.0, 3.0);
            let (mut lx, mut lu) = (vec![0.0; nx], vec![0.0; nu]);
            let (mut lxx, mut luu, mut lux) = (vec![0.0; nx * nx], vec![0.0; nu * nu], vec![0.0; nu * nx]);
            let mut d = RunningDerivatives { lx: &mut lx, lu: &mut lu, lxx: &mut lxx, luu: &mut luu, lux: &mut lux };
            let value = cost.running_derivatives(trial, t, &x, &u, &mut d);
            assert_eq!(value, cost.running(trial, t, &x, &u));
            let h = 1e-6;
            for i in 0..nx {
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[i] += h;
                xm[i] -= h;
                let fd = (cost.running(trial, t, &xp, &u) - cost.running(trial, t, &xm, &u)) / (2.0 * h);
                assert!((fd - lx[i]).abs() <= 1e-4 * (1.0 + fd.abs()), "{kind}: lx[{i}] {} vs fd {fd} at {x:?}", lx[i]);
            }
            for a in 0..nu {
                let (mut up, mut um) = (u.clone(), u.clone());
                up[a] += h;
                um[a] -= h;
                let fd = (cost.running(trial, t, &x, &up) - cost.running(trial, t, &x, &um)) / (2.0 * h);
                assert!((fd - lu[a]).abs() <= 1e-4 * (1.0 + fd.abs()), "{kind}: lu[{a}]");
            }
            assert!(lux.iter().all(|&v| v == 0.0));
            let hess = DMatrix::from_row_slice(nx, nx, &lxx);
            assert_eq!(hess, hess.transpose());
            assert!(hess.symmetric_eigenvalues().min() >= -1e-9);
            active[usize::from(value > cost.running(trial, t, &goal, &u) + 1e-12)] += 1;

            let (mut tx, mut txx) = (vec![0.0; nx], vec![0.0; nx * nx]);
            let tv = cost.terminal_derivatives(t, &x, &mut TerminalDerivatives { lx: &mut tx, lxx: &mut txx });
            assert_eq!(tv, cost.terminal(t, &x));
            for i in 0..nx {
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[i] += h;
                xm[i] -= h;
                let fd = (cost.terminal(t, &xp) - cost.terminal(t, &xm)) / (2.0 * h);
                assert!((fd - tx[i]).abs() <= 1e-4 * (1.0 + fd.abs()), "{kind}: terminal lx[{i}] {} vs {fd}", tx[i]);
            }
        }
        assert!(active[1] > 20, "{kind}: the state terms were rarely active: {active:?}");
    }
}

#[test]
fn hinges_are_zero_inside_and_quadratic_outside() {
    let model = RobotKind::CarWithTrailer.model();
    let goal = [0.0; 4];
    let cost = RepairCost::for_model(model.as_ref(), &goal, Some(WORLD), None).unwrap();
    let u = [0.0, 0.0];
    // Inside every margin: no state cost.
    assert_eq!(cost.running(0, 0.0, &[0.9, -0.9, 0.3, 0.3 - 0.7], &u), 0.0);
    // 0.1 m beyond the wall's margin (wall at 1, margin 0.05): 0.5 * (100 * 0.1)^2.
    let c = cost.running(0, 0.0, &[1.05, 0.0, 0.0, 0.0], &u);
    assert!((c - 50.0).abs() < 1e-9, "{c}");
    // Hitch 0.1 rad beyond pi/4 - 0.05.
    let h = std::f64::consts::FRAC_PI_4 - 0.05 + 0.1;
    let c = cost.running(0, 0.0, &[0.0, 0.0, 0.2, 0.2 - h], &u);
    assert!((c - 50.0).abs() < 1e-9, "{c}");
    // Terminal on the manifold: goal angle -3.1, state angle 3.1 are 0.083 rad apart.
    let goal = [0.0, 0.0, -3.1, -3.1];
    let cost = RepairCost::for_model(model.as_ref(), &goal, None, None).unwrap();
    let e = 2.0 * std::f64::consts::PI - 6.2;
    let c = cost.terminal(0.0, &[0.0, 0.0, 3.1, 3.1]);
    assert!((c - 0.5 * 200.0f64.powi(2) * 2.0 * e * e).abs() < 1e-6, "{c}");
    // The rotor's control reference is hover.
    let rotor = RobotKind::PlanarRotor.model();
    let cost = RepairCost::for_model(rotor.as_ref(), &[0.0; 6], None, None).unwrap();
    assert_eq!(cost.running(0, 0.0, &[0.0; 6], &[1.0, 1.0]), 0.0);
    assert_eq!(cost.weights().control_reference, vec![1.0, 1.0]);
}

#[test]
fn constructor_rejects_bad_input_with_clear_errors() {
    let model = RobotKind::Unicycle1.model();
    let err = RepairCost::for_model(model.as_ref(), &[0.0; 2], None, None).unwrap_err();
    assert_eq!(err, RepairCostError::GoalLength { expected: 3, got: 2 });
    let err = RepairCost::for_model(model.as_ref(), &[0.0, f64::NAN, 0.0], None, None).unwrap_err();
    assert_eq!(err, RepairCostError::NonFiniteGoal { index: 1 });
    let err = RepairCost::for_model(model.as_ref(), &[0.0; 3], Some([[0.0, 0.0], [0.05, 1.0]]), None).unwrap_err();
    assert!(matches!(err, RepairCostError::BoundsTooNarrow { index: 0, .. }), "{err}");
    let err = RepairCost::for_model(model.as_ref(), &[0.0; 3], Some([[0.0, 0.0], [-1.0, 1.0]]), None).unwrap_err();
    assert!(matches!(err, RepairCostError::PositionBounds { .. }));
    let weights = CostWeights { collision: -1.0, ..CostWeights::for_model_id("unicycle1_v0").unwrap() };
    let err = RepairCost::with_weights(model.as_ref(), &[0.0; 3], None, None, weights).unwrap_err();
    assert_eq!(err, RepairCostError::InvalidWeight { name: "collision", value: -1.0 });
    let err = CostWeights::for_model_id("quad3d_v0").unwrap_err();
    assert!(err.to_string().contains("quad3d_v0"), "{err}");
}

#[test]
fn solve_rejects_inputs_of_the_wrong_shape() {
    let model = RobotKind::Unicycle1.model();
    let cost = RepairCost::for_model(model.as_ref(), &[0.0; 3], None, None).unwrap();
    let o = SolverOptions::default();
    let m = model.as_ref();
    assert_eq!(
        solve(m, &cost, &[0.0; 2], 0.0, &[0.0; 9], &[0.0; 4], &o).unwrap_err(),
        SolveError::InitialStateLength { expected: 3, got: 2 }
    );
    assert_eq!(
        solve(m, &cost, &[0.0; 3], 0.0, &[0.0; 9], &[0.0; 3], &o).unwrap_err(),
        SolveError::ControlLength { nu: 2, got: 3 }
    );
    assert_eq!(
        solve(m, &cost, &[0.0; 3], 0.0, &[0.0; 6], &[], &o).unwrap_err(),
        SolveError::ControlLength { nu: 2, got: 0 }
    );
    assert_eq!(
        solve(m, &cost, &[0.0; 3], 0.0, &[0.0; 8], &[0.0; 4], &o).unwrap_err(),
        SolveError::StateLength { expected: 9, got: 8, steps: 2 }
    );
    let mut xs = [0.0; 9];
    xs[4] = f64::INFINITY;
    assert_eq!(
        solve(m, &cost, &[0.0; 3], 0.0, &xs, &[0.0; 4], &o).unwrap_err(),
        SolveError::NonFinite { what: "warm_states", index: 4 }
    );
    let bad = SolverOptions { reg_factor: 1.0, ..SolverOptions::default() };
    assert!(matches!(
        solve(m, &cost, &[0.0; 3], 0.0, &[0.0; 9], &[0.0; 4], &bad).unwrap_err(),
        SolveError::InvalidOption { name: "reg_factor", .. }
    ));
}

/// A field that is NaN everywhere: the warm start's cost is not finite.
struct NanField;
impl DistanceField for NanField {
    fn signed_distance(&self, _x: &[f64], _t: f64, _cutoff: f64, _grad: &mut [f64]) -> f64 {
        f64::NAN
    }
}

#[test]
fn a_non_finite_warm_start_cost_is_reported_as_diverged() {
    let model = RobotKind::Unicycle1.model();
    let cost = RepairCost::for_model(model.as_ref(), &[0.0; 3], None, Some(&NanField)).unwrap();
    let sol =
        solve(model.as_ref(), &cost, &[0.0; 3], 0.0, &[0.0; 9], &[0.9, 0.0, 0.0, -0.9], &SolverOptions::default())
            .unwrap();
    assert_eq!(sol.status, Termination::Diverged);
    assert_eq!(sol.iterations, 0);
    // The controls were clamped into the box even so.
    assert_eq!(sol.controls, vec![0.5, 0.0, 0.0, -0.5]);
}

#[test]
fn unicycle2_stays_within_its_speed_bounds() {
    // 1.4 m in 5 s with |a| <= 0.25 m/s^2 needs nearly the top speed 0.5 m/s.
    let model = RobotKind::Unicycle2.model();
    let (x0, goal) = ([0.0; 5], [1.4, 0.0, 0.0, 0.0, 0.0]);
    let cost = RepairCost::for_model(model.as_ref(), &goal, None, None).unwrap();
    let steps = 50;
    let sol = solve(
        model.as_ref(),
        &cost,
        &x0,
        0.0,
        &vec![0.0; (steps + 1) * 5],
        &vec![0.0; steps * 2],
        &SolverOptions::repair(),
    )
    .unwrap();
    assert_eq!(sol.status, Termination::Converged);
    let vmax = (0..=steps).map(|k| sol.states[k * 5 + 3]).fold(0.0, f64::max);
    assert!(vmax > 0.4 && vmax <= 0.5 + 1e-2, "{vmax}");
    assert!(model.distance(&sol.states[steps * 5..], &goal) < 0.1);
}

#[test]
fn car_repair_respects_the_hitch_limit() {
    // The goal is the end of a wide, feasible turn (radius 1 m, steady hitch
    // angle asin(0.5) < pi/4); the guess turns sharply (radius 0.36 m), which
    // jackknifes the trailer past the limit.
    let model = CarWithTrailer::default();
    let x0 = [0.0; 4];
    let steps = 60;
    let wide: Vec<f64> = (0..steps).flat_map(|k| [0.3, if k < 40 { 0.245 } else { 0.0 }]).collect();
    let reference = model.rollout(&x0, &wide);
    assert!((0..=steps).all(|k| model.hitch_ok(&reference[k * 4..])));
    let goal = reference[steps * 4..].to_vec();
    let sharp: Vec<f64> = (0..steps).flat_map(|k| [0.3, if k < 20 { 0.6 } else { 0.0 }]).collect();
    let xs = model.rollout(&x0, &sharp);
    assert!((0..=steps).any(|k| model.constraint_violation(&xs[k * 4..]) > 0.05), "the guess should jackknife");

    let cost = RepairCost::for_model(&model, &goal, None, None).unwrap();
    let options = SolverOptions { max_iter: 100, ..SolverOptions::repair() };
    let sol = solve(&model, &cost, &x0, 0.0, &xs, &sharp, &options).unwrap();
    assert_eq!(sol.status, Termination::Converged, "{:?}", sol.status);
    for k in 0..=steps {
        assert!(model.constraint_violation(&sol.states[k * 4..]) <= 1e-2, "hitch violated at {k}");
    }
    assert!(model.distance(&sol.states[steps * 4..], &goal) < 0.1);
    eprintln!("car hitch repair: {} iterations", sol.iterations);
}

#[test]
fn rotor_climbs_from_a_hover_guess() {
    let model = RobotKind::PlanarRotor.model();
    let x0 = [0.0; 6];
    let goal = [0.0, 0.3, 0.0, 0.0, 0.0, 0.0];
    let cost = RepairCost::for_model(model.as_ref(), &goal, None, None).unwrap();
    let steps = 100;
    let controls = [1.0, 1.0].repeat(steps);
    let xs = vec![0.0; (steps + 1) * 6];
    let sol = solve(model.as_ref(), &cost, &x0, 0.0, &xs, &controls, &SolverOptions::repair()).unwrap();
    assert_eq!(sol.status, Termination::Converged);
    assert!(sol.controls.iter().all(|u| (0.0..=1.3).contains(u)));
    assert!(model.distance(&sol.states[steps * 6..], &goal) < 0.05, "{:?}", &sol.states[steps * 6..]);
}
