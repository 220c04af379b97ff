//! Optional smoothing of a warm start before solving.

// Index loops mirror the formulas (row i, column j, control a).
#![allow(clippy::needless_range_loop)]

use dynoflux_dynamics::Dynamics;

/// Smooths a guess in place with `passes` passes of a `[1/4, 1/2, 1/4]`
/// filter: interior states (the first and last stay fixed) on the manifold
/// (angles along the short arc) and all controls (ends filtered one-sided
/// with weights `[3/4, 1/4]`), then clamps the controls into their box.
///
/// A discontinuity-bounded guess has jumps at primitive junctions; smoothing
/// spreads each jump over a few steps so that the first linearisation sees
/// smaller gaps. `states` is `(K + 1) * nx` flat, `controls` is `K * nu`.
pub fn smooth_guess<M: Dynamics + ?Sized>(model: &M, states: &mut [f64], controls: &mut [f64], passes: usize) {
    let (nx, nu) = (model.nx(), model.nu());
    let n = states.len() / nx;
    let steps = controls.len() / nu;
    let mut prev = states.to_vec();
    let mut mid = vec![0.0; nx];
    let mut prev_u = controls.to_vec();
    for _ in 0..passes {
        prev.copy_from_slice(states);
        for k in 1..n.saturating_sub(1) {
            // interpolate(x_{k-1}, x_{k+1}, 1/2), then halfway to x_k.
            model.interpolate(&prev[(k - 1) * nx..k * nx], &prev[(k + 1) * nx..(k + 2) * nx], 0.5, &mut mid);
            model.interpolate(&mid, &prev[k * nx..(k + 1) * nx], 0.5, &mut states[k * nx..(k + 1) * nx]);
        }
        if steps > 1 {
            prev_u.copy_from_slice(controls);
            for k in 0..steps {
                for a in 0..nu {
                    let here = prev_u[k * nu + a];
                    let before = if k > 0 { prev_u[(k - 1) * nu + a] } else { here };
                    let after = if k + 1 < steps { prev_u[(k + 1) * nu + a] } else { here };
                    controls[k * nu + a] = 0.25 * before + 0.5 * here + 0.25 * after;
                }
            }
        }
    }
    for k in 0..steps {
        model.clamp_control(&mut controls[k * nu..(k + 1) * nu]);
    }
}

#[cfg(test)]
mod tests {
    use dynoflux_dynamics::{RobotKind, angle};

    use super::*;

    #[test]
    fn smoothing_spreads_a_jump_and_keeps_the_ends() {
        let model = RobotKind::Unicycle1.model();
        let k = 10;
        let mut states = vec![0.0; (k + 1) * 3];
        for i in 6..=k {
            states[i * 3] = 0.3;
        }
        // An angle jump across +-pi: the short arc keeps values near pi.
        for i in 0..=k {
            states[i * 3 + 2] = if i < 5 { 3.1 } else { -3.1 };
        }
        let mut controls = vec![0.7; k * 2];
        smooth_guess(model.as_ref(), &mut states, &mut controls, 2);
        assert_eq!(states[0], 0.0);
        assert_eq!(states[k * 3], 0.3);
        for i in 1..=k {
            assert!(states[i * 3] >= states[(i - 1) * 3], "x not monotone at {i}: {states:?}");
            assert!(angle::distance(states[i * 3 + 2], std::f64::consts::PI) < 0.05, "{}", states[i * 3 + 2]);
        }
        assert!(states[5 * 3] > 0.0 && states[6 * 3] < 0.3);
        // Controls clamped into [-0.5, 0.5].
        assert!(controls.iter().all(|&u| u == 0.5));
    }
}
