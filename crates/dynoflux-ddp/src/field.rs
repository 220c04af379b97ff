//! The time-dependent collision field the repair cost queries.
//!
//! This crate does not know about obstacles; `dynoflux-collision` (through an
//! adapter) or a test's analytic field implements [`DistanceField`].

/// Step [s] of the central difference in [`DistanceField::distance_rate`]'s
/// default. Small enough that the truncation error is far below the rounding
/// error (about `1e-16 * |sd| / 1e-6`, i.e. 1e-10 m/s for distances of a
/// metre) for any obstacle motion that is smooth at that time.
pub const DISTANCE_RATE_STEP: f64 = 1e-6;

/// How far [m] the default [`DistanceField::distance_rate`] raises the cutoff
/// of its two queries: a distance just below the cutoff at `t` stays below the
/// raised one at `t +- DISTANCE_RATE_STEP` for obstacles slower than
/// `1e4` m/s, so neither query is clipped.
pub const DISTANCE_RATE_CUTOFF_PAD: f64 = 0.01;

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

    /// The time derivative [m/s] of the signed distance at the fixed state
    /// `x` and time `t` [s]: how fast the nearest obstacle approaches
    /// (negative) or recedes. The free-time solve needs it because a node's
    /// time there depends on the time scales of the steps before it. Only
    /// asked where `signed_distance(x, t, cutoff, ..)` is below `cutoff` [m].
    ///
    /// Provided: a central difference in time with step
    /// [`DISTANCE_RATE_STEP`] (two `signed_distance` queries, their cutoff
    /// raised by [`DISTANCE_RATE_CUTOFF_PAD`]); at a time where an obstacle's
    /// motion has a kink (a waypoint) it is the mean of the one-sided rates.
    /// Fields with closed-form motions may override it; other crates need no
    /// change.
    fn distance_rate(&self, x: &[f64], t: f64, cutoff: f64) -> f64 {
        const STACK: usize = 16;
        let h = DISTANCE_RATE_STEP;
        let cutoff = cutoff + DISTANCE_RATE_CUTOFF_PAD;
        let mut stack = [0.0; STACK];
        let mut heap = Vec::new();
        let grad = if x.len() <= STACK {
            &mut stack[..x.len()]
        } else {
            heap.resize(x.len(), 0.0);
            &mut heap[..]
        };
        let ahead = self.signed_distance(x, t + h, cutoff, grad);
        grad.fill(0.0);
        let behind = self.signed_distance(x, t - h, cutoff, grad);
        (ahead - behind) / (2.0 * h)
    }
}

impl<F: DistanceField + ?Sized> DistanceField for &F {
    fn signed_distance(&self, x: &[f64], t: f64, cutoff: f64, grad: &mut [f64]) -> f64 {
        (**self).signed_distance(x, t, cutoff, grad)
    }
    fn distance_rate(&self, x: &[f64], t: f64, cutoff: f64) -> f64 {
        (**self).distance_rate(x, t, cutoff)
    }
}
