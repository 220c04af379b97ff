//! Composable termination conditions, shared by the planners and the harness.
//!
//! A condition is a combination (logical OR) of a wall-clock limit, an
//! iteration limit and "stop at the first solution". Tests use iteration
//! limits only, so their results do not depend on the machine's speed.

use std::time::{Duration, Instant};

/// When a planner must stop: as soon as any of the set conditions holds.
///
/// ```
/// use dynoflux_planners::Termination;
/// let t = Termination::iterations(500).or_first_solution();
/// assert_eq!(t.iteration_limit(), Some(500));
/// assert!(t.stops_at_first_solution());
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Termination {
    time_limit: Option<Duration>,
    iteration_limit: Option<u64>,
    first_solution: bool,
}

impl Termination {
    /// Stop after `limit` of wall-clock time.
    pub fn time(limit: Duration) -> Self {
        Self { time_limit: Some(limit), ..Self::default() }
    }

    /// Stop after `n` planner iterations (one sample-expand-connect round each).
    pub fn iterations(n: u64) -> Self {
        Self { iteration_limit: Some(n), ..Self::default() }
    }

    /// Also stop after `limit` of wall-clock time (the earlier limit wins).
    pub fn or_time(mut self, limit: Duration) -> Self {
        self.time_limit = Some(self.time_limit.map_or(limit, |l| l.min(limit)));
        self
    }

    /// Also stop after `n` iterations (the smaller limit wins).
    pub fn or_iterations(mut self, n: u64) -> Self {
        self.iteration_limit = Some(self.iteration_limit.map_or(n, |l| l.min(n)));
        self
    }

    /// Also stop as soon as a first checked solution exists.
    pub fn or_first_solution(mut self) -> Self {
        self.first_solution = true;
        self
    }

    /// The wall-clock limit, if any.
    pub fn time_limit(&self) -> Option<Duration> {
        self.time_limit
    }

    /// The iteration limit, if any.
    pub fn iteration_limit(&self) -> Option<u64> {
        self.iteration_limit
    }

    /// Whether the first solution ends the run.
    pub fn stops_at_first_solution(&self) -> bool {
        self.first_solution
    }

    /// Whether a run that started at `started`, has done `iterations` and found
    /// `solutions` checked solutions must stop now.
    pub fn should_stop(&self, started: Instant, iterations: u64, solutions: usize) -> bool {
        (self.first_solution && solutions > 0)
            || self.iteration_limit.is_some_and(|n| iterations >= n)
            || self.time_is_up(started)
    }

    /// Whether the wall-clock limit of a run that started at `started` has passed.
    pub fn time_is_up(&self, started: Instant) -> bool {
        self.time_limit.is_some_and(|l| started.elapsed() >= l)
    }

    /// Time left before the wall-clock limit (`None`: unlimited).
    pub fn remaining(&self, started: Instant) -> Option<Duration> {
        self.time_limit.map(|l| l.saturating_sub(started.elapsed()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combinations_stop_on_any_condition() {
        let now = Instant::now();
        let t = Termination::iterations(10).or_first_solution();
        assert!(!t.should_stop(now, 9, 0));
        assert!(t.should_stop(now, 10, 0));
        assert!(t.should_stop(now, 0, 1));
        let t = Termination::time(Duration::ZERO);
        assert!(t.should_stop(now, 0, 0));
        let t = Termination::iterations(10).or_iterations(5).or_iterations(7);
        assert_eq!(t.iteration_limit(), Some(5));
        assert!(!Termination::default().should_stop(now, u64::MAX - 1, 100));
    }
}
