mod common;
use common::*;
use dynoflux_ddp::*;
fn cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat").unwrap().split_whitespace().next().unwrap().parse().unwrap()
}
#[test]
fn time() {
    for (name, model, curv, hs) in [
        ("fddp", CrocoUnicycle::unbounded(), DynamicsCurvature::GaussNewton, vec![50, 100, 200]),
        ("box_gn", CrocoUnicycle::bounded(0.5), DynamicsCurvature::GaussNewton, vec![50]),
        ("box_full", CrocoUnicycle::bounded(0.5), DynamicsCurvature::FiniteDifference, vec![50, 100, 200]),
    ] {
        for steps in hs {
            let (xs, us) = croco_warm_start(steps);
            let options = SolverOptions { max_iter: 200, dynamics_curvature: curv, ..SolverOptions::default() };
            let mut ws = Workspace::default();
            let n = 2000 / steps.max(1) * if name == "fddp" { 10 } else { 1 };
            let mut sol = None;
            let t = cpu_ns();
            for _ in 0..n {
                sol =
                    Some(solve_with(&mut ws, &model, &CrocoUnicycleCost, &CROCO_X0, 0.0, &xs, &us, &options).unwrap());
            }
            let dt = (cpu_ns() - t) as f64 / n as f64;
            let s = sol.unwrap();
            eprintln!(
                "{name} T={steps}: {:.3} ms cpu per solve, {} it, {:.3} us per knot-iteration",
                dt * 1e-6,
                s.iterations,
                dt * 1e-3 / (steps * s.iterations.max(1)) as f64
            );
        }
    }
}
#[test]
fn time_repair() {
    let model = dynoflux_dynamics::RobotKind::Unicycle1.model();
    for curv in [DynamicsCurvature::GaussNewton, DynamicsCurvature::FiniteDifference] {
        for reg in [1e-9, 100.0] {
            let mut tot = 0.0;
            let mut its = 0;
            for seed in [2024u64, 1, 2, 3, 4, 5] {
                let (field, xs, us, start, goal) = repair_problem(seed);
                let cost = RepairCost::for_model(model.as_ref(), &goal, Some([[-3.0, -3.0], [3.0, 3.0]]), Some(&field))
                    .unwrap();
                let options = SolverOptions { dynamics_curvature: curv, reg_init: reg, ..SolverOptions::repair() };
                let mut ws = Workspace::default();
                let n = 20;
                let t = cpu_ns();
                let mut sol = None;
                for _ in 0..n {
                    sol = Some(solve_with(&mut ws, model.as_ref(), &cost, &start, 0.0, &xs, &us, &options).unwrap());
                }
                let dt = (cpu_ns() - t) as f64 / n as f64;
                let s = sol.unwrap();
                tot += dt;
                its += s.iterations;
                eprintln!(
                    "{curv:?} reg {reg} seed {seed}: {:?} {} it {} trials {:.3} ms",
                    s.status,
                    s.iterations,
                    s.line_search_trials,
                    dt * 1e-6
                );
            }
            eprintln!("{curv:?} reg {reg}: mean {:.3} ms, {} iterations total", tot / 6.0 * 1e-6, its);
        }
    }
}
