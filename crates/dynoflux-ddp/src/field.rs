//! The time-dependent collision field the repair cost queries.
//!
//! This crate does not know about obstacles; `dynoflux-collision` (through an
//! adapter) or a test's analytic field implements [`DistanceField`].

/// A time-dependent signed-distance field over the robot's state space.
///
/// `signed_distance(x, t, cutoff, grad)` returns the distance [m] between the
/// robot's shape at state `x` and the nearest obstacle at time `t` [s]
/// (negative when they overlap: minus the penetration depth), and writes its
/// gradient with respect to the state into `grad` (`grad.len() == x.len()`,
/// in the state's own units: m/m, m/rad, ...). The caller zeroes `grad`
/// before the call. Distances at or above `cutoff` [m] may be reported as
/// `cutoff` with a zero gradient: the caller ignores anything beyond it.
///
/// Times are absolute clock times of the scenario: node `k` of a solve that
/// starts at `t0` asks at `t0 + k * dt`.
pub trait DistanceField: Sync {
    /// Signed distance [m] at state `x` and time `t` [s]; gradient into `grad`.
    fn signed_distance(&self, x: &[f64], t: f64, cutoff: f64, grad: &mut [f64]) -> f64;
}

impl<F: DistanceField + ?Sized> DistanceField for &F {
    fn signed_distance(&self, x: &[f64], t: f64, cutoff: f64, grad: &mut [f64]) -> f64 {
        (**self).signed_distance(x, t, cutoff, grad)
    }
}
