//! The repair cost against analytic distance fields: a static box pushes the
//! path out; a moving disc is avoided at the time it crosses the path and
//! ignored when it crosses at another time. And the fields' time derivative.

mod common;

use common::{BoxField, DiscField, MovingDisc};
use dynoflux_ddp::{DistanceField, RepairCost, Solution, SolverOptions, Termination, solve};
use dynoflux_dynamics::{Dynamics, RobotKind};

const STEPS: usize = 80;
const START: [f64; 3] = [-1.0, 0.0, 0.0];
const GOAL: [f64; 3] = [1.0, 0.0, 0.0];
const WORLD: [[f64; 2]; 2] = [[-2.0, -2.0], [2.0, 2.0]];

/// The straight-line guess: 80 steps at 0.25 m/s from START reach GOAL at
/// t = 8 s, passing x = 0 at t = 4 s.
fn straight_guess(model: &dyn Dynamics) -> (Vec<f64>, Vec<f64>) {
    let controls = [0.25, 0.0].repeat(STEPS);
    (model.rollout(&START, &controls), controls)
}

fn repair(field: &dyn DistanceField, t0: f64) -> Solution {
    let model = RobotKind::Unicycle1.model();
    let cost = RepairCost::for_model(model.as_ref(), &GOAL, Some(WORLD), Some(field)).unwrap();
    let (xs, us) = straight_guess(model.as_ref());
    let options = SolverOptions { max_iter: 100, ..SolverOptions::repair() };
    let sol = solve(model.as_ref(), &cost, &START, t0, &xs, &us, &options).unwrap();
    assert_eq!(sol.status, Termination::Converged, "{:?} after {} iterations", sol.status, sol.iterations);
    assert!(sol.max_gap < 1e-6);
    assert!(sol.controls.chunks(2).all(|u| model.control_violation(u) == 0.0));
    let last = &sol.states[STEPS * 3..];
    assert!(model.distance(last, &GOAL) < 0.05, "goal missed: {last:?}");
    sol
}

/// Signed distance at every node's own time.
fn clearances(field: &dyn DistanceField, sol: &Solution, t0: f64) -> Vec<f64> {
    let mut grad = [0.0; 3];
    (0..=STEPS)
        .map(|k| field.signed_distance(&sol.states[k * 3..(k + 1) * 3], t0 + k as f64 * 0.1, 1e9, &mut grad))
        .collect()
}

#[test]
fn a_path_through_a_static_box_is_pushed_out() {
    let field = BoxField { centre: [0.0, 0.05], half: [0.15, 0.15], radius: 0.1 };
    let model = RobotKind::Unicycle1.model();
    let (xs, _) = straight_guess(model.as_ref());
    let mut grad = [0.0; 3];
    let guess_min =
        (0..=STEPS).map(|k| field.signed_distance(&xs[k * 3..], 0.0, 1e9, &mut grad)).fold(f64::MAX, f64::min);
    assert!(guess_min < -0.15, "the guess must go through the box");

    let sol = repair(&field, 0.0);
    let min = clearances(&field, &sol, 0.0).into_iter().fold(f64::MAX, f64::min);
    assert!(min >= 0.0, "still in collision: {min}");
    // The box is closer to the upper side of the path: the detour goes below.
    let lowest = (0..=STEPS).map(|k| sol.states[k * 3 + 1]).fold(f64::MAX, f64::min);
    assert!(lowest < -0.2, "{lowest}");
    eprintln!("static box: {} iterations, min clearance {min:.4} m", sol.iterations);
}

/// A disc of radius 0.15 m moving up the line x = 0 at 0.4 m/s, at y = 0 at
/// time `crossing` [s]; the robot is a disc of radius 0.1 m.
fn crossing_disc(crossing: f64) -> DiscField {
    let disc = MovingDisc { start: [0.0, -0.4 * crossing], velocity: [0.0, 0.4], radius: 0.15 };
    DiscField { discs: vec![disc], robot_radius: 0.1 }
}

#[test]
fn a_disc_crossing_when_the_robot_is_there_is_avoided_at_that_time() {
    // The guess is at x = 0 at t = 4 s, exactly when the disc crosses.
    let field = crossing_disc(4.0);
    let model = RobotKind::Unicycle1.model();
    let (xs, _) = straight_guess(model.as_ref());
    let mut grad = [0.0; 3];
    assert!(field.signed_distance(&xs[40 * 3..], 4.0, 1e9, &mut grad) < -0.2);

    let sol = repair(&field, 0.0);
    let c = clearances(&field, &sol, 0.0);
    let min = c.iter().copied().fold(f64::MAX, f64::min);
    assert!(min >= 0.0, "collides with the moving disc: {min}");
    // The solution changed where the disc was: around t = 4 s the robot is no
    // longer on the straight line at the disc's position.
    let moved = (30..=50).map(|k| (sol.states[k * 3] - xs[k * 3]).hypot(sol.states[k * 3 + 1])).fold(0.0, f64::max);
    assert!(moved > 0.1, "{moved}");
    eprintln!("moving disc at 4 s: {} iterations, min clearance {min:.4} m", sol.iterations);
}

#[test]
fn a_disc_crossing_at_another_time_is_not_avoided() {
    // The disc crosses the path at t = 6 s, two seconds after the robot; a
    // time-blind cost would push the path away from the disc's track.
    let field = crossing_disc(6.0);
    let sol = repair(&field, 0.0);
    let max_y = (0..=STEPS).map(|k| sol.states[k * 3 + 1].abs()).fold(0.0, f64::max);
    assert!(max_y < 1e-9, "the path left the straight line: {max_y}");
    // It goes straight through where the disc is at t = 6 s.
    let mut grad = [0.0; 3];
    let k_mid = (0..=STEPS).min_by(|&a, &b| sol.states[a * 3].abs().total_cmp(&sol.states[b * 3].abs())).unwrap();
    assert!(field.signed_distance(&sol.states[k_mid * 3..], 6.0, 1e9, &mut grad) < -0.2);
    // Never within the collision margin, so the hinge never acted.
    assert!(clearances(&field, &sol, 0.0).iter().all(|&d| d > 0.03));
}

#[test]
fn node_times_start_at_t0() {
    // Starting at t0 = 10 s against a disc crossing at 14 s is the same
    // problem as t0 = 0 against a crossing at 4 s.
    let a = repair(&crossing_disc(4.0), 0.0);
    let b = repair(&crossing_disc(14.0), 10.0);
    assert_eq!(a.iterations, b.iterations);
    for (p, q) in a.states.iter().zip(&b.states) {
        assert!((p - q).abs() < 1e-6, "{p} vs {q}");
    }
    let c = clearances(&crossing_disc(14.0), &b, 10.0);
    assert!(c.iter().all(|&d| d >= 0.0));
}

#[test]
fn repairs_are_deterministic() {
    let field = DiscField {
        discs: vec![
            MovingDisc { start: [0.0, -1.6], velocity: [0.0, 0.4], radius: 0.15 },
            MovingDisc { start: [0.5, 0.1], velocity: [0.0, 0.0], radius: 0.1 },
        ],
        robot_radius: 0.1,
    };
    let a = repair(&field, 0.0);
    let b = repair(&field, 0.0);
    assert_eq!((a.status, a.iterations, a.cost.to_bits()), (b.status, b.iterations, b.cost.to_bits()));
    assert_eq!(a.states, b.states);
    assert_eq!(a.controls, b.controls);
}

#[test]
fn repairs_discontinuous_guesses_among_fifteen_discs() {
    // The benchmark's repair-sized problem: K = 150, jumps of 0.1 to 0.2 m and
    // up to 0.3 rad between 10 pieces, 10 static and 5 moving discs.
    let model = RobotKind::Unicycle1.model();
    for seed in [2024, 1, 2] {
        let (field, xs, us, start, goal) = common::repair_problem(seed);
        let steps = us.len() / 2;
        let cost =
            RepairCost::for_model(model.as_ref(), &goal, Some([[-3.0, -3.0], [3.0, 3.0]]), Some(&field)).unwrap();
        let sol = solve(model.as_ref(), &cost, &start, 0.0, &xs, &us, &SolverOptions::repair()).unwrap();
        assert_eq!(sol.status, Termination::Converged, "seed {seed}");
        assert_eq!(sol.max_gap, 0.0);
        let mut grad = [0.0; 3];
        for k in 0..=steps {
            let d = field.signed_distance(&sol.states[k * 3..(k + 1) * 3], k as f64 * 0.1, 1e9, &mut grad);
            assert!(d >= 0.0, "seed {seed}: collision at node {k}: {d}");
        }
        assert!(model.distance(&sol.states[steps * 3..], &goal) < 0.05);
        eprintln!("repair seed {seed}: {} iterations", sol.iterations);
    }
}

/// A field whose rate is a constant, to see that references forward it.
struct ConstantRate;

impl DistanceField for ConstantRate {
    fn signed_distance(&self, _x: &[f64], _t: f64, _cutoff: f64, _grad: &mut [f64]) -> f64 {
        0.0
    }
    fn distance_rate(&self, _x: &[f64], _t: f64, _cutoff: f64) -> f64 {
        -7.0
    }
}

fn rate_of<F: DistanceField>(field: F, x: &[f64], t: f64) -> f64 {
    field.distance_rate(x, t, 0.03)
}

#[test]
fn the_default_distance_rate_matches_a_moving_disc_in_closed_form() {
    let disc = MovingDisc { start: [0.3, -0.8], velocity: [0.25, 0.4], radius: 0.2 };
    let field = DiscField { discs: vec![disc], robot_radius: 0.1 };
    for (x, t) in [([0.5, 0.2, 0.0], 1.5), ([1.0, 0.0, 2.0], 2.0), ([0.2, -0.3, -1.0], 0.7)] {
        let c = disc.centre(t);
        let (dx, dy) = (x[0] - c[0], x[1] - c[1]);
        let analytic = -(dx * disc.velocity[0] + dy * disc.velocity[1]) / dx.hypot(dy);
        // Asked only where the distance is below the cutoff (here 10 m).
        let numeric = field.distance_rate(&x, t, 10.0);
        assert!((numeric - analytic).abs() < 1e-8, "at {x:?}, {t}: {numeric} vs {analytic}");
        assert!(analytic.abs() > 0.05);
    }
    // A reference (`impl DistanceField for &F`) forwards an override instead
    // of using the default.
    assert_eq!(rate_of(&ConstantRate, &[0.0; 3], 1.0), -7.0);
}
