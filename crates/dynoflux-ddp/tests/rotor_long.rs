//! Long rotor repairs. On a planar-rotor guess a thousand steps long with
//! gaps everywhere, full DDP's curvature terms make `Q_uu` indefinite beyond
//! any regularisation in the very first backward pass. The solver then runs
//! that pass with Gauss-Newton instead of giving up (before this fallback,
//! both cases below ended `Diverged` after 0 iterations).

use dynoflux_ddp::{RepairCost, SolverOptions, Termination, solve};
use dynoflux_dynamics::{Dynamics, RobotKind};

const START: [f64; 6] = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0];
const GOAL: [f64; 6] = [6.0, 1.0, 0.0, 0.0, 0.0, 0.0];
const WORLD: [[f64; 2]; 2] = [[0.0, 0.0], [7.0, 3.0]];
const STEPS: usize = 1000;

/// Hover controls, and states interpolated from START to GOAL over 10 s with
/// a wiggle of `amplitude` in y (twice that in theta), so that every step has
/// a gap.
fn guess(model: &dyn Dynamics, amplitude: f64) -> (Vec<f64>, Vec<f64>) {
    let mut xs = Vec::with_capacity((STEPS + 1) * 6);
    for k in 0..=STEPS {
        let s = k as f64 / STEPS as f64;
        let w = (k as f64 * 0.37).sin() * amplitude;
        xs.extend_from_slice(&[1.0 + 5.0 * s, 1.0 + w, 2.0 * w, 0.0, 0.0, 0.0]);
    }
    (xs, model.neutral_control().repeat(STEPS))
}

#[test]
fn a_long_gapped_rotor_guess_is_repaired_with_full_ddp() {
    let model = RobotKind::PlanarRotor.model();
    let cost = RepairCost::for_model(model.as_ref(), &GOAL, Some(WORLD), None).unwrap();
    for amplitude in [0.05, 0.2] {
        let (xs, us) = guess(model.as_ref(), amplitude);
        let sol = solve(model.as_ref(), &cost, &START, 0.0, &xs, &us, &SolverOptions::repair()).unwrap();
        assert_eq!(sol.status, Termination::Converged, "amplitude {amplitude}: after {} iterations", sol.iterations);
        assert_eq!(sol.max_gap, 0.0, "amplitude {amplitude}");
        let rolled = model.rollout(&START, &sol.controls);
        let last = &rolled[STEPS * 6..];
        assert!(model.distance(last, &GOAL) < 0.05, "amplitude {amplitude}: goal missed, {last:?}");
    }
}
