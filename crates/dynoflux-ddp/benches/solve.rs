//! Solver speed: Crocoddyl's unicycle example (the anchor: Crocoddyl 3.2.1
//! FDDP needs 0.23 / 0.43 / 0.86 ms for T = 50 / 100 / 200; BoxFDDP with
//! |u| <= 0.5 needs 4.0 ms at T = 50 and does not converge at 100 and 200),
//! and a repair-sized problem: unicycle1, K = 150, a discontinuous guess,
//! 10 static and 5 moving discs (`tests/common`'s `repair_problem`); and
//! free-time repairs that shorten feasible trajectories of that problem.
//!
//! The one-solve summary lines on stderr give status, iterations and the
//! solver's own wall time; criterion gives the distribution.

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;

use common::{CROCO_X0, CrocoUnicycle, CrocoUnicycleCost, croco_warm_start, repair_problem};
use criterion::{Criterion, criterion_group, criterion_main};
use dynoflux_ddp::{
    CostWeights, DistanceField, DynamicsCurvature, FreeTimeOptions, FreeTimeOutcome, FreeTimeSolution, RepairCost,
    Solution, SolverOptions, Workspace, repair_free_time, solve, solve_free_time, solve_with,
};
use dynoflux_dynamics::RobotKind;

fn report(name: &str, sol: &Solution) {
    eprintln!(
        "{name}: {:?}, {} iterations, {} trials, cost {:.6}, max gap {:.1e}, one solve {:.3} ms",
        sol.status,
        sol.iterations,
        sol.line_search_trials,
        sol.cost,
        sol.max_gap,
        sol.solve_time.as_secs_f64() * 1e3
    );
}

fn unicycle(c: &mut Criterion) {
    let mut group = c.benchmark_group("crocoddyl_unicycle");
    let cases = [
        ("fddp", CrocoUnicycle::unbounded(), DynamicsCurvature::GaussNewton, vec![50, 100, 200]),
        ("box_gauss_newton", CrocoUnicycle::bounded(0.5), DynamicsCurvature::GaussNewton, vec![50]),
        ("box_full_ddp", CrocoUnicycle::bounded(0.5), DynamicsCurvature::FiniteDifference, vec![50, 100, 200]),
    ];
    for (name, model, curvature, horizons) in cases {
        for steps in horizons {
            let (xs, us) = croco_warm_start(steps);
            let options = SolverOptions { max_iter: 200, dynamics_curvature: curvature, ..SolverOptions::default() };
            let mut ws = Workspace::default();
            let sol = solve_with(&mut ws, &model, &CrocoUnicycleCost, &CROCO_X0, 0.0, &xs, &us, &options).unwrap();
            report(&format!("{name} T={steps}"), &sol);
            group.bench_function(format!("{name}/T={steps}"), |b| {
                b.iter(|| {
                    solve_with(&mut ws, &model, &CrocoUnicycleCost, black_box(&CROCO_X0), 0.0, &xs, &us, &options)
                        .unwrap()
                })
            });
        }
    }
    group.finish();
}

fn repair(c: &mut Criterion) {
    let model = RobotKind::Unicycle1.model();
    let (field, xs, us, start, goal) = repair_problem(2024);
    let cost = RepairCost::for_model(model.as_ref(), &goal, Some([[-3.0, -3.0], [3.0, 3.0]]), Some(&field)).unwrap();
    let mut group = c.benchmark_group("repair");
    for (name, options) in [
        ("unicycle1_K150_full_ddp", SolverOptions::repair()),
        (
            "unicycle1_K150_gauss_newton",
            SolverOptions { dynamics_curvature: DynamicsCurvature::GaussNewton, ..SolverOptions::repair() },
        ),
        (
            "unicycle1_K150_gauss_newton_reg100",
            SolverOptions {
                dynamics_curvature: DynamicsCurvature::GaussNewton,
                reg_init: 100.0,
                ..SolverOptions::repair()
            },
        ),
    ] {
        let mut ws = Workspace::default();
        let sol = solve_with(&mut ws, model.as_ref(), &cost, &start, 0.0, &xs, &us, &options).unwrap();
        report(name, &sol);
        let mut grad = [0.0; 3];
        let min = (0..=150)
            .map(|k| field.signed_distance(&sol.states[k * 3..(k + 1) * 3], k as f64 * 0.1, 1e9, &mut grad))
            .fold(f64::MAX, f64::min);
        eprintln!("{name}: min clearance {min:.4} m, goal distance {:.4}", model.distance(&sol.states[450..], &goal));
        group.bench_function(name, |b| {
            b.iter(|| solve_with(&mut ws, model.as_ref(), &cost, black_box(&start), 0.0, &xs, &us, &options).unwrap())
        });
    }
    group.finish();
}

fn report_free(name: &str, sol: &FreeTimeSolution) {
    eprintln!(
        "{name}: {:?}, {} iterations, cost {:.6}, duration {:.3} s, max gap {:.1e}, one solve {:.3} ms",
        sol.status,
        sol.iterations,
        sol.cost,
        sol.duration,
        sol.max_gap,
        sol.solve_time.as_secs_f64() * 1e3
    );
}

/// Free-time solves and whole free-time repairs (solve, resampling, polish,
/// checks; up to three rounds) from feasible warm starts, as the planner
/// calls them to shorten a first solution: the repair problem's repaired
/// trajectory (unicycle1, K = 150, 15 s, 15 discs), the same path driven at
/// half the speed and repaired again (K = 300, 30 s), and Crocoddyl's
/// unicycle with |u| <= 0.5 solved at K = 300 (no obstacles).
fn free_time(c: &mut Criterion) {
    let mut group = c.benchmark_group("free_time");
    let model = RobotKind::Unicycle1.model();
    let (field, xs, us, start, goal) = repair_problem(2024);
    let cost = RepairCost::for_model(model.as_ref(), &goal, Some([[-3.0, -3.0], [3.0, 3.0]]), Some(&field)).unwrap();
    let options = FreeTimeOptions::default();
    let k150 = solve(model.as_ref(), &cost, &start, 0.0, &xs, &us, &SolverOptions::repair()).unwrap();
    // Half the speed on twice the steps, repaired against the discs at the
    // new times.
    let slow_controls: Vec<f64> = k150.controls.chunks(2).flat_map(|u| [0.5 * u[0], 0.5 * u[1]].repeat(2)).collect();
    let slow_states = model.rollout(&start, &slow_controls);
    let k300 =
        solve(model.as_ref(), &cost, &start, 0.0, &slow_states, &slow_controls, &SolverOptions::repair()).unwrap();
    for (name, input) in [("unicycle1_repair_K150", &k150), ("unicycle1_repair_K300", &k300)] {
        let steps = input.controls.len() / 2;
        eprintln!("{name}: input {:?}, max gap {:.1e}", input.status, input.max_gap);
        let free =
            solve_free_time(model.as_ref(), &cost, &start, 0.0, &input.states, &input.controls, &options).unwrap();
        report_free(&format!("free_time {name}"), &free);
        group.bench_function(format!("{name}_solve"), |b| {
            b.iter(|| {
                solve_free_time(model.as_ref(), &cost, black_box(&start), 0.0, &input.states, &input.controls, &options)
                    .unwrap()
            })
        });
        let pipeline =
            repair_free_time(model.as_ref(), &cost, &start, 0.0, &input.states, &input.controls, &options).unwrap();
        let outcome = match &pipeline.outcome {
            FreeTimeOutcome::Shortened(sol) => format!("{} steps", sol.controls.len() / 2),
            FreeTimeOutcome::Kept(reason) => format!("kept: {reason:?}"),
        };
        eprintln!(
            "free_time {name} pipeline: {steps} -> {outcome}, {} rounds, {} polishes, {:.3} ms",
            pipeline.rounds,
            pipeline.polishes,
            pipeline.total_time.as_secs_f64() * 1e3
        );
        group.bench_function(format!("{name}_pipeline"), |b| {
            b.iter(|| {
                repair_free_time(
                    model.as_ref(),
                    &cost,
                    black_box(&start),
                    0.0,
                    &input.states,
                    &input.controls,
                    &options,
                )
                .unwrap()
            })
        });
    }

    let croco = CrocoUnicycle::bounded(0.5);
    let weights = CostWeights::for_model_id("unicycle1_v0").unwrap();
    let croco_cost = RepairCost::with_weights(&croco, &[0.0; 3], None, None, weights).unwrap();
    let (xs, us) = croco_warm_start(300);
    let fixed = solve(&croco, &croco_cost, &CROCO_X0, 0.0, &xs, &us, &SolverOptions::repair()).unwrap();
    let free = solve_free_time(&croco, &croco_cost, &CROCO_X0, 0.0, &fixed.states, &fixed.controls, &options).unwrap();
    report_free("free_time crocoddyl_unicycle_K300", &free);
    group.bench_function("crocoddyl_unicycle_K300_solve", |b| {
        b.iter(|| {
            solve_free_time(&croco, &croco_cost, black_box(&CROCO_X0), 0.0, &fixed.states, &fixed.controls, &options)
                .unwrap()
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = unicycle, repair, free_time
}
criterion_main!(benches);
