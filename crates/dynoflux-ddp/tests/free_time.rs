//! Free-time repair: the Crocoddyl unicycle with a free final time, repairs
//! past moving discs, resampling onto the grid, and the pipeline's refusals.

mod common;

use common::{CROCO_X0, CrocoUnicycle, DiscField, MovingDisc, croco_warm_start};
use dynoflux_ddp::{
    CostWeights, DistanceField, FreeTimeError, FreeTimeOptions, FreeTimeOutcome, FreeTimeSolution, KeepReason,
    Rejection, RepairCost, Solution, SolverOptions, Termination, repair_free_time, resample_to_grid, solve,
    solve_free_time,
};
use dynoflux_dynamics::{Dynamics, RobotKind};

/// Crocoddyl's unicycle with |u| <= 0.5 and the planners' repair weights
/// (goal at the origin, no obstacles).
fn croco() -> (CrocoUnicycle, RepairCost<'static>) {
    let model = CrocoUnicycle::bounded(0.5);
    let weights = CostWeights::for_model_id("unicycle1_v0").unwrap();
    let cost = RepairCost::with_weights(&model, &[0.0; 3], None, None, weights).unwrap();
    (model, cost)
}

/// The grid trajectory of a shortened outcome (panics otherwise).
fn shortened(outcome: &FreeTimeOutcome) -> &Solution {
    match outcome {
        FreeTimeOutcome::Shortened(sol) => sol,
        FreeTimeOutcome::Kept(reason) => panic!("not shortened: {reason:?}"),
    }
}

/// Largest gap `step(x_k, u_k) (-) x_{k+1}` of a grid trajectory.
fn max_gap(model: &dyn Dynamics, states: &[f64], controls: &[f64]) -> f64 {
    let (nx, nu) = (model.nx(), model.nu());
    let (mut next, mut d) = (vec![0.0; nx], vec![0.0; nx]);
    (0..controls.len() / nu)
        .map(|k| {
            model.step(&states[k * nx..(k + 1) * nx], &controls[k * nu..(k + 1) * nu], &mut next);
            model.state_difference(&states[(k + 1) * nx..(k + 2) * nx], &next, &mut d);
            d.iter().fold(0.0f64, |m, v| m.max(v.abs()))
        })
        .fold(0.0, f64::max)
}

/// The checker's view of a grid trajectory from `t0`: an exact rollout,
/// controls in the box, no penetration at any node's time, the goal reached.
fn assert_feasible(model: &dyn Dynamics, field: &dyn DistanceField, sol: &Solution, x0: &[f64], t0: f64, goal: &[f64]) {
    let (nx, nu) = (model.nx(), model.nu());
    assert_eq!(model.rollout(x0, &sol.controls), sol.states, "not a rollout of its controls");
    assert!(sol.controls.chunks(nu).all(|u| model.control_violation(u) == 0.0));
    let mut grad = vec![0.0; nx];
    for (k, x) in sol.states.chunks(nx).enumerate() {
        let d = field.signed_distance(x, t0 + k as f64 * model.dt(), 1e9, &mut grad);
        assert!(d >= 0.0, "penetration {d} at node {k}");
    }
    let last = &sol.states[sol.states.len() - nx..];
    assert!(model.distance(last, goal) < 0.05, "goal missed: {last:?}");
}

#[test]
fn crocoddyl_unicycle_with_a_free_final_time_arrives_sooner() {
    let (model, cost) = croco();
    let steps = 50;
    let (xs, us) = croco_warm_start(steps);

    // Fixed final time: 50 steps, 5 s.
    let fixed = solve(&model, &cost, &CROCO_X0, 0.0, &xs, &us, &SolverOptions::repair()).unwrap();
    assert_eq!(fixed.status, Termination::Converged);
    assert_eq!(fixed.max_gap, 0.0);
    assert!(model.distance(&fixed.states[steps * 3..], &[0.0; 3]) < 0.01);
    let fixed_duration = steps as f64 * model.dt();

    // Free final time from the same guess.
    let options = FreeTimeOptions::default();
    let free = solve_free_time(&model, &cost, &CROCO_X0, 0.0, &xs, &us, &options).unwrap();
    eprintln!("free final time: {:?} after {} iterations, T = {:.3} s", free.status, free.iterations, free.duration);
    assert!(free.duration < 0.75 * fixed_duration, "T = {} s", free.duration);
    // Not faster than driving straight to the goal at full speed.
    assert!(free.duration > std::f64::consts::SQRT_2 / 0.5);
    assert_eq!(free.max_gap, 0.0);
    let end = &free.states[steps * 3..];
    assert!(model.distance(end, &[0.0; 3]) < 0.01, "goal missed: {end:?}");
    assert!(free.scales.iter().all(|s| (0.5..=2.0).contains(s)));
    assert!(free.controls.iter().all(|u| u.abs() <= 0.5));
    // The trajectory is the Euler motion with steps of s_k dt, written out.
    assert_eq!((free.times[0], free.times.len()), (0.0, steps + 1));
    for k in 0..steps {
        let (x, u, s) = (&free.states[k * 3..k * 3 + 3], &free.controls[k * 2..k * 2 + 2], free.scales[k]);
        let span = s * 0.1;
        let expected = [x[0] + span * u[0] * x[2].cos(), x[1] + span * u[0] * x[2].sin(), x[2] + span * u[1]];
        for (i, e) in expected.iter().enumerate() {
            assert!((free.states[(k + 1) * 3 + i] - e).abs() < 1e-12, "step {k}, component {i}");
        }
        assert!((free.times[k + 1] - free.times[k] - span).abs() < 1e-12);
    }
    assert!((free.duration - free.scales.iter().sum::<f64>() * 0.1).abs() < 1e-9);

    // The pipeline turns it into a shorter ordinary trajectory on the grid.
    let repaired = repair_free_time(&model, &cost, &CROCO_X0, 0.0, &xs, &us, &options).unwrap();
    let sol = shortened(&repaired.outcome);
    let grid_steps = sol.controls.len() / 2;
    eprintln!("grid: {steps} -> {grid_steps} steps ({:?}, {} rounds)", sol.status, repaired.rounds);
    assert!(grid_steps < 38, "{grid_steps} steps");
    assert_eq!(sol.states.len(), (grid_steps + 1) * 3);
    assert_eq!(model.rollout(&CROCO_X0, &sol.controls), sol.states);
    assert!(sol.controls.iter().all(|u| u.abs() <= 0.5));
    assert!(model.distance(&sol.states[grid_steps * 3..], &[0.0; 3]) < 0.05);

    // Deterministic.
    let again = repair_free_time(&model, &cost, &CROCO_X0, 0.0, &xs, &us, &options).unwrap();
    let twice = shortened(&again.outcome);
    assert_eq!(
        (twice.status, twice.iterations, twice.cost.to_bits()),
        (sol.status, sol.iterations, sol.cost.to_bits())
    );
    assert_eq!((&twice.states, &twice.controls), (&sol.states, &sol.controls));
    assert_eq!(again.free_time.scales, repaired.free_time.scales);
}

const START: [f64; 3] = [-1.0, 0.0, 0.0];
const GOAL: [f64; 3] = [1.0, 0.0, 0.0];
const WORLD: [[f64; 2]; 2] = [[-2.0, -2.0], [2.0, 2.0]];

/// 80 steps at 0.25 m/s along y = 0 from START to GOAL (8 s; the speed limit
/// allows 4 s).
fn straight_guess(model: &dyn Dynamics) -> (Vec<f64>, Vec<f64>) {
    let controls = [0.25, 0.0].repeat(80);
    (model.rollout(&START, &controls), controls)
}

/// A disc of radius 0.15 m moving up the line x = 0 at 0.4 m/s, at y = 0 at
/// time `crossing` [s]; the robot is a disc of radius 0.1 m.
fn crossing_disc(crossing: f64) -> DiscField {
    let disc = MovingDisc { start: [0.0, -0.4 * crossing], velocity: [0.0, 0.4], radius: 0.15 };
    DiscField { discs: vec![disc], robot_radius: 0.1 }
}

#[test]
fn a_repair_through_a_moving_disc_is_shorter_with_free_time() {
    // The guess meets the disc at x = 0 at t = 4 s.
    let model = RobotKind::Unicycle1.model();
    let field = crossing_disc(4.0);
    let cost = RepairCost::for_model(model.as_ref(), &GOAL, Some(WORLD), Some(&field)).unwrap();
    let (xs, us) = straight_guess(model.as_ref());
    let mut grad = [0.0; 3];
    assert!(field.signed_distance(&xs[40 * 3..], 4.0, 1e9, &mut grad) < -0.2);

    let fixed = solve(model.as_ref(), &cost, &START, 0.0, &xs, &us, &SolverOptions::repair()).unwrap();
    assert_eq!(fixed.status, Termination::Converged);
    assert_feasible(model.as_ref(), &field, &fixed, &START, 0.0, &GOAL);

    let repaired = repair_free_time(model.as_ref(), &cost, &START, 0.0, &xs, &us, &FreeTimeOptions::default()).unwrap();
    let sol = shortened(&repaired.outcome);
    let steps = sol.controls.len() / 2;
    eprintln!(
        "moving disc: fixed-time 80 steps, free-time {steps} steps ({} rounds, {} polishes, last T = {:.3} s)",
        repaired.rounds, repaired.polishes, repaired.free_time.duration
    );
    assert!(steps <= 60, "{steps} steps");
    assert_feasible(model.as_ref(), &field, sol, &START, 0.0, &GOAL);
}

#[test]
fn the_benchmark_repair_problem_is_repaired_shorter_from_its_gapped_guess() {
    // K = 150 in 10 pieces with jumps between them, 10 static and 5 moving
    // discs: the fixed-time repair keeps 150 steps (15 s).
    let model = RobotKind::Unicycle1.model();
    let (field, xs, us, start, goal) = common::repair_problem(2024);
    let cost = RepairCost::for_model(model.as_ref(), &goal, Some([[-3.0, -3.0], [3.0, 3.0]]), Some(&field)).unwrap();
    let fixed = solve(model.as_ref(), &cost, &start, 0.0, &xs, &us, &SolverOptions::repair()).unwrap();
    assert_eq!(fixed.status, Termination::Converged);
    assert_feasible(model.as_ref(), &field, &fixed, &start, 0.0, &goal);

    let repaired = repair_free_time(model.as_ref(), &cost, &start, 0.0, &xs, &us, &FreeTimeOptions::default()).unwrap();
    let sol = shortened(&repaired.outcome);
    let steps = sol.controls.len() / 2;
    eprintln!("gapped repair problem: 150 -> {steps} steps ({} rounds)", repaired.rounds);
    assert!(steps < 120, "{steps} steps");
    assert_feasible(model.as_ref(), &field, sol, &start, 0.0, &goal);
}

#[test]
fn the_free_time_solve_avoids_a_disc_at_the_scaled_times() {
    // Starting at t0 = 10 s, the slow guess is feasible (the disc crosses
    // y = 0 at 12 s, when the guess is still at x = -0.5), but a robot at
    // full speed would meet the disc at x = 0 exactly then: the collision
    // term must be evaluated at the nodes' scaled times.
    let t0 = 10.0;
    let model = RobotKind::Unicycle1.model();
    let field = crossing_disc(t0 + 2.0);
    let cost = RepairCost::for_model(model.as_ref(), &GOAL, Some(WORLD), Some(&field)).unwrap();
    let (xs, us) = straight_guess(model.as_ref());
    let mut grad = [0.0; 3];
    let clearance = |x: &[f64], t: f64| field.signed_distance(x, t, 1e9, &mut [0.0; 3]);
    assert!((0..=80).all(|k| clearance(&xs[k * 3..k * 3 + 3], t0 + k as f64 * 0.1) > 0.05));
    let fast = model.rollout(&START, &[0.5, 0.0].repeat(40));
    assert!(field.signed_distance(&fast[20 * 3..21 * 3], t0 + 2.0, 1e9, &mut grad) < -0.2);

    let options = FreeTimeOptions::default();
    let free = solve_free_time(model.as_ref(), &cost, &START, t0, &xs, &us, &options).unwrap();
    eprintln!("scaled-time trap: {:?}, T = {:.3} s after {} iterations", free.status, free.duration, free.iterations);
    // 4.5 s; without the rate term in the clock's gradient it stalls at 5.6 s.
    assert!(free.duration < 5.0, "T = {}", free.duration);
    let worst = (0..=80).map(|k| clearance(&free.states[k * 3..k * 3 + 3], free.times[k])).fold(f64::MAX, f64::min);
    assert!(worst > -0.005, "penetration {worst} at the scaled node times");

    let repaired = repair_free_time(model.as_ref(), &cost, &START, t0, &xs, &us, &options).unwrap();
    let sol = shortened(&repaired.outcome);
    assert!(sol.controls.len() / 2 < 60);
    assert_feasible(model.as_ref(), &field, sol, &START, t0, &GOAL);
}

#[test]
fn resampled_and_polished_trajectories_satisfy_the_grid_dynamics() {
    let (model, cost) = croco();
    let (xs, us) = croco_warm_start(50);
    let free = solve_free_time(&model, &cost, &CROCO_X0, 0.0, &xs, &us, &FreeTimeOptions::default()).unwrap();
    let steps = free.grid_steps(model.dt());
    assert!(steps as f64 * model.dt() >= free.duration - 1e-6 && (steps - 1) as f64 * model.dt() < free.duration);

    let guess = resample_to_grid(&model, &free.times, &free.states, &free.controls, steps).unwrap();
    assert_eq!(guess.states.len(), (steps + 1) * 3);
    assert_eq!(guess.controls.len(), steps * 2);
    assert_eq!(&guess.states[..3], &CROCO_X0);
    assert_eq!(&guess.states[steps * 3..], &free.states[50 * 3..]);
    assert!(guess.controls.iter().all(|u| u.abs() <= 0.5));
    // A guess, not yet a rollout: small gaps that the polish closes.
    let gap = max_gap(&model, &guess.states, &guess.controls);
    eprintln!("resampled onto {steps} steps: largest gap {gap:.2e}");
    assert!(gap > 1e-9 && gap < 0.02, "gap {gap}");

    let polished =
        solve(&model, &cost, &CROCO_X0, 0.0, &guess.states, &guess.controls, &SolverOptions::repair()).unwrap();
    assert_eq!(polished.status, Termination::Converged);
    assert_eq!(polished.max_gap, 0.0);
    assert_eq!(max_gap(&model, &polished.states, &polished.controls), 0.0);
    assert_eq!(model.rollout(&CROCO_X0, &polished.controls), polished.states);
    assert!(model.distance(&polished.states[steps * 3..], &[0.0; 3]) < 0.05);
}

#[test]
fn resampling_a_grid_trajectory_onto_its_own_grid_changes_nothing() {
    let model = RobotKind::Unicycle1.model();
    let controls: Vec<f64> = (0..30).flat_map(|k| [0.4, 0.5 * (k as f64 * 0.3).sin()]).collect();
    let states = model.rollout(&[0.0, 0.0, 3.0], &controls);
    let times: Vec<f64> = (0..=30).map(|k| 5.0 + k as f64 * 0.1).collect();
    let guess = resample_to_grid(model.as_ref(), &times, &states, &controls, 30).unwrap();
    for (a, b) in guess.states.iter().zip(&states) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    for (a, b) in guess.controls.iter().zip(&controls) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    // Onto half as many steps: every other state, controls averaged in pairs.
    let half = resample_to_grid(model.as_ref(), &times, &states, &controls, 15).unwrap();
    for j in 0..=15 {
        let mut d = [0.0; 3];
        model.state_difference(&states[2 * j * 3..2 * j * 3 + 3], &half.states[j * 3..j * 3 + 3], &mut d);
        assert!(d.iter().all(|v| v.abs() < 1e-9), "node {j}: {d:?}");
    }
    for j in 0..15 {
        let mean = 0.5 * (controls[4 * j + 1] + controls[4 * j + 3]);
        assert!((half.controls[2 * j + 1] - mean).abs() < 1e-9);
    }
}

#[test]
fn resampling_rejects_malformed_trajectories() {
    let model = RobotKind::Unicycle1.model();
    let (states, controls) = (vec![0.0; 9], vec![0.0; 4]);
    let resample =
        |times: &[f64], states: &[f64], steps| resample_to_grid(model.as_ref(), times, states, &controls, steps);
    assert_eq!(resample(&[0.0, 0.1, 0.2], &states, 0), Err(FreeTimeError::ZeroSteps));
    assert_eq!(resample(&[0.0, 0.1, 0.1], &states, 2), Err(FreeTimeError::TimesNotIncreasing { index: 1 }));
    assert_eq!(resample(&[0.0, f64::NAN, 0.2], &states, 2), Err(FreeTimeError::TimesNotIncreasing { index: 0 }));
    assert_eq!(
        resample(&[0.0, 0.1, 0.2], &states[..6], 2),
        Err(FreeTimeError::TrajectoryShape { times: 3, states: 6, controls: 4 })
    );
    assert!(resample(&[0.0, 0.1, 0.2], &states, 2).is_ok());
}

#[test]
fn a_time_optimal_input_is_kept() {
    // Two metres at the speed limit: nothing to shorten.
    let model = RobotKind::Unicycle1.model();
    let cost = RepairCost::for_model(model.as_ref(), &GOAL, Some(WORLD), None).unwrap();
    let controls = [0.5, 0.0].repeat(40);
    let states = model.rollout(&START, &controls);
    let r =
        repair_free_time(model.as_ref(), &cost, &START, 0.0, &states, &controls, &FreeTimeOptions::default()).unwrap();
    assert_eq!(r.outcome, FreeTimeOutcome::Kept(KeepReason::NotShorter { grid_steps: 40, input_steps: 40 }));
    assert_eq!((r.rounds, r.polishes), (1, 0));
    assert!((r.free_time.duration - 4.0).abs() < 1e-3, "T = {}", r.free_time.duration);
}

#[test]
fn a_polished_trajectory_that_fails_a_check_is_not_returned() {
    // No trajectory ends exactly on the goal: a zero tolerance rejects all.
    let model = RobotKind::Unicycle1.model();
    let cost = RepairCost::for_model(model.as_ref(), &GOAL, Some(WORLD), None).unwrap();
    let (xs, us) = straight_guess(model.as_ref());
    let options = FreeTimeOptions { goal_tolerance: 0.0, grid_attempts: 2, ..FreeTimeOptions::default() };
    let r = repair_free_time(model.as_ref(), &cost, &START, 0.0, &xs, &us, &options).unwrap();
    let FreeTimeOutcome::Kept(KeepReason::PolishRejected {
        steps, rejection: Rejection::GoalMissed { distance }, ..
    }) = r.outcome
    else {
        panic!("{:?}", r.outcome)
    };
    assert_eq!(steps, r.free_time.grid_steps(0.1) + 1, "the last grid size tried");
    assert!(distance > 0.0 && distance < 0.05);
    assert_eq!(r.polishes, 2);
}

#[test]
fn a_long_rotor_flight_is_shortened() {
    // The planner's long case: a feasible planar-rotor flight of 1000 steps
    // (10 s) from hover to hover, one metre to the right.
    let model = RobotKind::PlanarRotor.model();
    let (x0, goal) = ([1.0, 1.0, 0.0, 0.0, 0.0, 0.0], [2.0, 1.5, 0.0, 0.0, 0.0, 0.0]);
    let world = [[0.0, 0.0], [4.0, 3.0]];
    let cost = RepairCost::for_model(model.as_ref(), &goal, Some(world), None).unwrap();
    let steps = 1000;
    let mut xs = vec![0.0; (steps + 1) * 6];
    for k in 0..=steps {
        model.interpolate(&x0, &goal, k as f64 / steps as f64, &mut xs[k * 6..(k + 1) * 6]);
    }
    let us = model.neutral_control().repeat(steps);
    let flight = solve(model.as_ref(), &cost, &x0, 0.0, &xs, &us, &SolverOptions::repair()).unwrap();
    assert_eq!(flight.max_gap, 0.0);
    assert!(model.distance(&flight.states[steps * 6..], &goal) < 0.05);

    let options = FreeTimeOptions { rounds: 1, ..FreeTimeOptions::default() };
    let r = repair_free_time(model.as_ref(), &cost, &x0, 0.0, &flight.states, &flight.controls, &options).unwrap();
    let sol = shortened(&r.outcome);
    let short = sol.controls.len() / 2;
    eprintln!("rotor: {steps} -> {short} steps in one round, {:?}", r.total_time);
    assert!(short <= 600, "{short} steps");
    assert_eq!(model.rollout(&x0, &sol.controls), sol.states);
    assert!(sol.states.chunks(6).all(|x| model.state_violation(x) == 0.0));
    assert!(model.distance(&sol.states[short * 6..], &goal) < 0.05);
}

#[test]
fn options_and_dimensions_are_validated() {
    let model = RobotKind::Unicycle1.model();
    let cost = RepairCost::for_model(model.as_ref(), &GOAL, None, None).unwrap();
    let (xs, us) = straight_guess(model.as_ref());
    let run = |options: &FreeTimeOptions| solve_free_time(model.as_ref(), &cost, &START, 0.0, &xs, &us, options);
    for (name, options) in [
        ("scale_min", FreeTimeOptions { scale_min: 0.0, ..FreeTimeOptions::default() }),
        ("scale_max", FreeTimeOptions { scale_min: 1.5, scale_max: 1.0, ..FreeTimeOptions::default() }),
        ("duration_weight", FreeTimeOptions { duration_weight: -1.0, ..FreeTimeOptions::default() }),
        ("goal_tolerance", FreeTimeOptions { goal_tolerance: f64::NAN, ..FreeTimeOptions::default() }),
        ("rounds", FreeTimeOptions { rounds: 0, ..FreeTimeOptions::default() }),
    ] {
        assert!(matches!(run(&options), Err(FreeTimeError::InvalidOption { name: n, .. }) if n == name), "{name}");
    }
    let no_rounds = FreeTimeOptions { rounds: 0, ..FreeTimeOptions::default() };
    let err = repair_free_time(model.as_ref(), &cost, &START, 0.0, &xs, &us, &no_rounds);
    assert!(matches!(err, Err(FreeTimeError::InvalidOption { name: "rounds", .. })));
    let bad_solver = FreeTimeOptions {
        solver: SolverOptions { th_stop: 0.0, ..SolverOptions::repair() },
        ..FreeTimeOptions::default()
    };
    assert!(matches!(run(&bad_solver), Err(FreeTimeError::Solve(_))));
    // A cost built for another robot.
    let other = RobotKind::Unicycle2.model();
    let wrong = RepairCost::for_model(other.as_ref(), &[0.0; 5], None, None).unwrap();
    let err = solve_free_time(model.as_ref(), &wrong, &START, 0.0, &xs, &us, &FreeTimeOptions::default());
    assert_eq!(err, Err(FreeTimeError::Dimensions { nx: 3, nu: 2, cost_nx: 5, cost_nu: 2 }));
    // Shapes are reported in terms of the caller's arrays.
    let err = solve_free_time(model.as_ref(), &cost, &START, 0.0, &xs[..9], &us, &FreeTimeOptions::default());
    assert!(matches!(err, Err(FreeTimeError::Solve(dynoflux_ddp::SolveError::StateLength { .. }))));
    let _: fn(&FreeTimeSolution, f64) -> usize = FreeTimeSolution::grid_steps;
}
