//! From a trajectory with free node times to a guess on the model's grid.

use dynoflux_dynamics::Dynamics;

use crate::free_time::FreeTimeError;

/// A warm start on the model's fixed grid: `(steps + 1) * nx` states (node
/// `j` at `t0 + j * dt`) and `steps * nu` controls, with gaps where the
/// resampled motion is not a rollout of the grid's dynamics.
#[derive(Clone, Debug, PartialEq)]
pub struct GridGuess {
    /// States, flat, `(steps + 1) * nx`.
    pub states: Vec<f64>,
    /// Controls, flat, `steps * nu`, inside the control box.
    pub controls: Vec<f64>,
}

/// Resamples a trajectory with node times `times` [s] (`K + 1`, strictly
/// increasing: a free-time solution's clock) onto `steps` steps of the
/// model's `dt`.
///
/// The duration `T = times[K] - times[0]` is spread evenly over the grid:
/// grid node `j` takes the state at time `times[0] + j * T / steps` of the
/// piecewise-Euler motion between the nodes (interpolated with
/// `Dynamics::interpolate`, which is exact for one Euler step, angles on the
/// short arc), so the first and last states are kept exactly. Grid step `j`
/// takes the time-weighted mean of the controls active during its interval
/// (inside the box, which is convex). With `steps = ceil(T / dt)` each grid
/// step stands for at most `dt` of the motion, so the guess asks for no more
/// speed than the free-time solution used; the remaining gaps (from the
/// stretch by `steps * dt / T >= 1` and from coarser or finer Euler steps)
/// are what the fixed-time polish closes.
pub fn resample_to_grid<M: Dynamics + ?Sized>(
    model: &M,
    times: &[f64],
    states: &[f64],
    controls: &[f64],
    steps: usize,
) -> Result<GridGuess, FreeTimeError> {
    let (nx, nu) = (model.nx(), model.nu());
    let k = times.len().saturating_sub(1);
    if k == 0 || states.len() != (k + 1) * nx || controls.len() != k * nu {
        return Err(FreeTimeError::TrajectoryShape {
            times: times.len(),
            states: states.len(),
            controls: controls.len(),
        });
    }
    if steps == 0 {
        return Err(FreeTimeError::ZeroSteps);
    }
    if let Some(index) = times.windows(2).position(|w| !(w[1] > w[0] && w[1].is_finite() && w[0].is_finite())) {
        return Err(FreeTimeError::TimesNotIncreasing { index });
    }
    let (t0, duration) = (times[0], times[k] - times[0]);
    let grid_time = |j: usize| if j == steps { times[k] } else { t0 + j as f64 * duration / steps as f64 };

    let mut out_states = vec![0.0; (steps + 1) * nx];
    let mut seg = 0;
    for j in 0..=steps {
        let t = grid_time(j);
        while seg + 1 < k && times[seg + 1] <= t {
            seg += 1;
        }
        let lambda = ((t - times[seg]) / (times[seg + 1] - times[seg])).clamp(0.0, 1.0);
        let (a, b) = (&states[seg * nx..(seg + 1) * nx], &states[(seg + 1) * nx..(seg + 2) * nx]);
        model.interpolate(a, b, lambda, &mut out_states[j * nx..(j + 1) * nx]);
    }

    let mut out_controls = vec![0.0; steps * nu];
    let mut seg = 0;
    for j in 0..steps {
        let (lo, hi) = (grid_time(j), grid_time(j + 1));
        while seg + 1 < k && times[seg + 1] <= lo {
            seg += 1;
        }
        let out = &mut out_controls[j * nu..(j + 1) * nu];
        let mut covered = 0.0;
        let mut s = seg;
        while s < k && times[s] < hi {
            let overlap = times[s + 1].min(hi) - times[s].max(lo);
            if overlap > 0.0 {
                covered += overlap;
                for (o, &v) in out.iter_mut().zip(&controls[s * nu..(s + 1) * nu]) {
                    *o += overlap * v;
                }
            }
            s += 1;
        }
        if covered > 0.0 {
            for o in out.iter_mut() {
                *o /= covered;
            }
        } else {
            out.copy_from_slice(&controls[seg * nu..(seg + 1) * nu]);
        }
        model.clamp_control(out);
    }
    Ok(GridGuess { states: out_states, controls: out_controls })
}
