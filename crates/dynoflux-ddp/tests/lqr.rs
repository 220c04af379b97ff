//! Linear-quadratic problems: one FDDP iteration reaches the optimum that an
//! independent Riccati recursion (written here with nalgebra) computes.

mod common;

use common::{LinearModel, QuadraticCost};
use dynoflux_ddp::{Cost, SolverOptions, Termination, solve};
use dynoflux_dynamics::Dynamics;
use nalgebra::{DMatrix, DVector};

const NX: usize = 4;
const NU: usize = 2;

/// A coupled, slightly unstable 4-state, 2-control system and a cost with
/// cross and linear terms.
fn problem() -> (LinearModel, QuadraticCost) {
    let dt = 0.1;
    #[rustfmt::skip]
    let a = vec![
        1.0, 0.02, dt, 0.0,
        -0.01, 1.0, 0.0, dt,
        0.05, 0.0, 1.01, 0.03,
        0.0, -0.04, 0.02, 0.99,
    ];
    #[rustfmt::skip]
    let b = vec![
        0.5 * dt * dt, 0.0,
        0.0, 0.5 * dt * dt,
        dt, 0.01,
        -0.02, dt,
    ];
    #[rustfmt::skip]
    let q = vec![
        2.0, 0.3, 0.0, 0.1,
        0.3, 1.5, 0.0, 0.0,
        0.0, 0.0, 0.5, 0.05,
        0.1, 0.0, 0.05, 0.4,
    ];
    let r = vec![0.3, 0.05, 0.05, 0.2];
    #[rustfmt::skip]
    let n = vec![
        0.05, 0.0, 0.02, 0.0,
        0.0, -0.03, 0.0, 0.01,
    ];
    let mut qf = vec![0.0; 16];
    for i in 0..4 {
        qf[i * 4 + i] = 50.0;
    }
    qf[1] = 5.0;
    qf[4] = 5.0;
    let cost = QuadraticCost {
        nx: NX,
        nu: NU,
        q,
        r,
        n,
        qv: vec![0.1, -0.2, 0.05, 0.0],
        rv: vec![0.02, -0.01],
        qf,
        qfv: vec![-1.0, 0.5, 0.0, 0.2],
    };
    (LinearModel::new(a, b, NX, NU), cost)
}

/// The optimal controls and states by the textbook Riccati recursion with
/// affine terms: value `0.5 x'P x + p'x`.
fn riccati(model: &LinearModel, cost: &QuadraticCost, x0: &[f64], steps: usize) -> (Vec<f64>, Vec<f64>) {
    let a = DMatrix::from_row_slice(NX, NX, &model.a);
    let b = DMatrix::from_row_slice(NX, NU, &model.b);
    let q = DMatrix::from_row_slice(NX, NX, &cost.q);
    let r = DMatrix::from_row_slice(NU, NU, &cost.r);
    let n = DMatrix::from_row_slice(NU, NX, &cost.n);
    let qv = DVector::from_column_slice(&cost.qv);
    let rv = DVector::from_column_slice(&cost.rv);
    let mut p = DMatrix::from_row_slice(NX, NX, &cost.qf);
    let mut pv = DVector::from_column_slice(&cost.qfv);
    let mut gains = Vec::new();
    for _ in 0..steps {
        let quu = &r + b.transpose() * &p * &b;
        let qux = &n + b.transpose() * &p * &a;
        let qxx = &q + a.transpose() * &p * &a;
        let qu = &rv + b.transpose() * &pv;
        let qx = &qv + a.transpose() * &pv;
        let inv = quu.clone().try_inverse().unwrap();
        let k_fb = -&inv * &qux;
        let k_ff = -&inv * &qu;
        p = &qxx + qux.transpose() * &k_fb;
        p = 0.5 * (&p + p.transpose());
        pv = &qx + qux.transpose() * &k_ff;
        gains.push((k_fb, k_ff));
    }
    gains.reverse();
    let mut x = DVector::from_column_slice(x0);
    let mut states = x0.to_vec();
    let mut controls = Vec::new();
    for (k_fb, k_ff) in &gains {
        let u = k_fb * &x + k_ff;
        x = &a * &x + &b * &u;
        controls.extend(u.iter());
        states.extend(x.iter());
    }
    (states, controls)
}

fn total_cost(cost: &QuadraticCost, states: &[f64], controls: &[f64]) -> f64 {
    let steps = controls.len() / NU;
    let mut c = 0.0;
    for k in 0..steps {
        c += cost.running(k, 0.0, &states[k * NX..(k + 1) * NX], &controls[k * NU..(k + 1) * NU]);
    }
    c + cost.terminal(0.0, &states[steps * NX..])
}

fn check_one_iteration(warm_states: &[f64], warm_controls: &[f64]) {
    let (model, cost) = problem();
    let steps = warm_controls.len() / NU;
    let x0 = [1.0, -0.5, 0.3, 0.2];
    let (ref_states, ref_controls) = riccati(&model, &cost, &x0, steps);
    let ref_cost = total_cost(&cost, &ref_states, &ref_controls);

    let sol = solve(&model, &cost, &x0, 0.0, warm_states, warm_controls, &SolverOptions::default()).unwrap();
    assert_eq!(sol.status, Termination::Converged);
    assert_eq!(sol.iterations, 1, "LQ must take exactly one iteration");
    assert_eq!(sol.max_gap, 0.0);
    assert!((sol.cost - ref_cost).abs() <= 1e-9 * ref_cost.abs().max(1.0), "{} vs {}", sol.cost, ref_cost);
    for (a, b) in sol.controls.iter().zip(&ref_controls) {
        assert!((a - b).abs() < 1e-7, "control {a} vs Riccati {b}");
    }
    for (a, b) in sol.states.iter().zip(&ref_states) {
        assert!((a - b).abs() < 1e-7, "state {a} vs Riccati {b}");
    }
    // The returned trajectory is a rollout of its controls.
    let replay = model.rollout(&x0, &sol.controls);
    for (a, b) in sol.states.iter().zip(&replay) {
        assert!((a - b).abs() < 1e-12);
    }
}

#[test]
fn one_iteration_from_a_feasible_warm_start() {
    let (model, _) = problem();
    let steps = 40;
    let controls: Vec<f64> = (0..steps * NU).map(|i| 0.1 * ((i as f64) * 0.7).sin()).collect();
    let states = model.rollout(&[1.0, -0.5, 0.3, 0.2], &controls);
    check_one_iteration(&states, &controls);
}

#[test]
fn one_iteration_from_an_infeasible_warm_start() {
    // All-zero states: the first gap is A x0 and the others are zero; random
    // states make gaps everywhere.
    let steps = 40;
    check_one_iteration(&vec![0.0; (steps + 1) * NX], &vec![0.0; steps * NU]);
    let states: Vec<f64> = (0..(steps + 1) * NX).map(|i| 0.5 * ((i as f64) * 1.3).cos()).collect();
    check_one_iteration(&states, &vec![0.3; steps * NU]);
}
