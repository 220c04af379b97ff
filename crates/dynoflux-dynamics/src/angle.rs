//! Angles on SO(2), stored as plain radians in `[-pi, pi)`.
//!
//! These are the three operations Dynobench applies to every angle component:
//! wrapping after a step, the shortest signed difference, and the unsigned
//! geodesic distance.

use std::f64::consts::{PI, TAU};

/// Wraps an angle [rad] into `[-pi, pi)`; `+pi` maps to `-pi`.
///
/// ```
/// use dynoflux_dynamics::angle::wrap;
/// assert_eq!(wrap(std::f64::consts::PI), -std::f64::consts::PI);
/// assert!((wrap(3.0 * std::f64::consts::PI / 2.0) + std::f64::consts::FRAC_PI_2).abs() < 1e-15);
/// ```
#[inline]
pub fn wrap(a: f64) -> f64 {
    let r = (a + PI).rem_euclid(TAU);
    // rem_euclid can round up to exactly TAU for tiny negative inputs.
    let r = if r >= TAU { 0.0 } else { r };
    r - PI
}

/// The signed shortest difference `b - a` [rad], in `[-pi, pi]`.
///
/// This is Dynobench's state difference on an angle component: the plain
/// difference, minus `2 pi` if it is above `pi`, plus `2 pi` if it is below
/// `-pi` (for inputs already in `[-pi, pi)` one correction suffices; larger
/// inputs are wrapped first).
#[inline]
pub fn diff(a: f64, b: f64) -> f64 {
    let mut d = b - a;
    if !(-PI..=PI).contains(&d) {
        d = wrap(d);
    }
    d
}

/// The unsigned geodesic distance between two angles [rad], in `[0, pi]`.
#[inline]
pub fn distance(a: f64, b: f64) -> f64 {
    diff(a, b).abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_maps_into_half_open_interval() {
        for k in -50..=50 {
            let a = k as f64 * 0.37;
            let w = wrap(a);
            assert!((-PI..PI).contains(&w), "{a} -> {w}");
            // Same point on the circle.
            assert!(((a - w) / TAU - ((a - w) / TAU).round()).abs() < 1e-12);
        }
        assert_eq!(wrap(PI), -PI);
        assert_eq!(wrap(-PI), -PI);
        assert_eq!(wrap(0.0), 0.0);
    }

    #[test]
    fn diff_crosses_pi_the_short_way() {
        let a = PI - 0.1;
        let b = -PI + 0.1;
        assert!((diff(a, b) - 0.2).abs() < 1e-12);
        assert!((diff(b, a) + 0.2).abs() < 1e-12);
        assert!((distance(a, b) - 0.2).abs() < 1e-12);
        assert!((distance(0.0, PI) - PI).abs() < 1e-15);
        assert!((diff(0.0, 7.0) - (7.0 - TAU)).abs() < 1e-12);
    }
}
