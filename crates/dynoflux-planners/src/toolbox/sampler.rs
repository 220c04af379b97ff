//! Conditional space-time sampling with ST-RRT*'s progressive goal-region
//! expansion (Grothe et al., "ST-RRT*: asymptotically-optimal bidirectional
//! motion planning through space-time", section IV). The planning context
//! owns the window; planners draw through `PlanningContext::sample`.
//!
//! Time bounds start at `[t_lb(start, goal), f * max(t_lb(start, goal), 1 s)]`
//! (the 1 s floor keeps the first window useful when start and goal are
//! close; OMPL starts its factor at 2, the paper's study chose `f = 1.7`).
//! A batch of `b` samples is drawn inside the current bounds; when the batch
//! is exhausted the upper bound grows by `f`. After a solution the expansion
//! stops and the upper bound becomes the best arrival time, so only samples
//! that could improve it are drawn. An optional horizon caps the upper bound
//! (the paper's remedy for unbounded time: without it, a run that finds
//! nothing grows the window by `f` per batch to absurd times, 1.7^30 times
//! the start after 30 batches).

use dynoflux_dynamics::Dynamics;
use dynoflux_dynamics::random::uniform;
use rand_chacha::ChaCha8Rng;

/// The state of the time window and the batch counter.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TimeWindow {
    /// Lower bound \[s\]: `t_lb(start, goal)`.
    pub(crate) lower: f64,
    /// Current upper bound \[s\].
    pub(crate) upper: f64,
    /// Samples per batch `b`.
    pub(crate) batch: u64,
    /// Growth factor `f` of the upper bound per batch.
    pub(crate) factor: f64,
    /// Largest upper bound \[s\] the expansion may reach (infinite: no cap).
    pub(crate) horizon: f64,
    drawn: u64,
    /// Failed repairs since the window last grew (see [`TimeWindow::count_failure`]).
    failures: u64,
    /// Growths caused by failed repairs so far (see [`TimeWindow::count_failure`]).
    failure_growths: u32,
    solved: bool,
}

/// One conditional sample: a state and a time step.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Sample {
    /// State.
    pub(crate) q: Vec<f64>,
    /// Time \[s\].
    pub(crate) t: f64,
}

impl TimeWindow {
    /// The initial window for a start-goal pair.
    pub(crate) fn new(model: &dyn Dynamics, start: &[f64], goal: &[f64], batch: u64, factor: f64) -> Self {
        let lower = model.lower_bound_time(start, goal);
        Self {
            lower,
            upper: factor * lower.max(1.0),
            batch: batch.max(1),
            factor,
            horizon: f64::INFINITY,
            drawn: 0,
            failures: 0,
            failure_growths: 0,
            solved: false,
        }
    }

    /// The same window opened at `lower` \[s\] instead of the model's
    /// `t_lb(start, goal)` (an informed planner's certified arrival-time
    /// bound); the upper bound starts at `factor * max(lower, 1)`.
    pub(crate) fn with_lower(mut self, lower: f64) -> Self {
        self.lower = lower;
        self.upper = self.factor * lower.max(1.0);
        self
    }

    /// The same window with its expansion capped at `horizon` \[s\] (never
    /// below the lower bound, so the window is never empty).
    pub(crate) fn with_horizon(mut self, horizon: f64) -> Self {
        self.horizon = horizon.max(self.lower);
        self.upper = self.upper.min(self.horizon);
        self
    }

    /// Fixes the upper bound at the best arrival time `best` \[s\] and stops
    /// the expansion.
    pub(crate) fn tighten(&mut self, best: f64) {
        self.solved = true;
        self.upper = best;
    }

    /// Counts one sample; returns `Some((old, new))` upper bounds when the
    /// batch is exhausted and the window grew (not at the horizon).
    pub(crate) fn count_sample(&mut self) -> Option<(f64, f64)> {
        self.drawn += 1;
        if self.drawn >= self.batch { self.grow() } else { None }
    }

    /// Counts one failed repair of a connection inside the window; after
    /// `limit * backoff^g` of them since the window last grew, where `g` is
    /// the number of growths failures have caused so far (and before a
    /// solution), the window grows as if its batch were exhausted and
    /// `Some((old, new))` is returned. `limit = 0` never grows; `backoff =
    /// 1` keeps the limit constant. An informed planner's rule: a window
    /// opened at a certified lower bound may lie wholly below the arrival
    /// times the robot can really make, and there the trees meet often but
    /// every repair fails, which makes samples (and so the batch) slow. The
    /// backoff keeps failures that have another cause (hard repairs in a
    /// window that does hold feasible arrivals) from growing the window to
    /// the horizon in a few seconds.
    pub(crate) fn count_failure(&mut self, limit: u64, backoff: u64) -> Option<(f64, f64)> {
        if limit == 0 || self.solved {
            return None;
        }
        self.failures += 1;
        let needed = limit.saturating_mul(backoff.max(1).saturating_pow(self.failure_growths));
        if self.failures < needed {
            return None;
        }
        let grown = self.grow();
        if grown.is_some() {
            self.failure_growths += 1;
        }
        grown
    }

    /// Grows the upper bound by `factor` (capped at the horizon) and starts a
    /// new batch, unless solved or at the horizon.
    fn grow(&mut self) -> Option<(f64, f64)> {
        if self.solved || self.upper >= self.horizon {
            return None;
        }
        self.drawn = 0;
        self.failures = 0;
        let old = self.upper;
        self.upper = (self.upper * self.factor).min(self.horizon);
        Some((old, self.upper))
    }

    /// Draws a state uniformly in the world (angles uniform, velocities in
    /// their bounds) and a time uniformly in
    /// `[t_lb(start, q), upper - t_lb(q, goal)]`, redrawing when that interval
    /// is empty (at most `tries` times; `None` if all were empty).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn sample(
        &mut self,
        model: &dyn Dynamics,
        rng: &mut ChaCha8Rng,
        lo: [f64; 2],
        hi: [f64; 2],
        start: &[f64],
        goal: &[f64],
        tries: usize,
    ) -> Option<Sample> {
        let mut q = vec![0.0; model.nx()];
        for _ in 0..tries {
            model.sample_state(rng, lo, hi, &mut q);
            let a = model.lower_bound_time(start, &q);
            let b = self.upper - model.lower_bound_time(&q, goal);
            if a <= b {
                let t = uniform(rng, a, b);
                self.count_sample();
                return Some(Sample { q, t });
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dynoflux_dynamics::RobotKind;
    use rand_chacha::rand_core::SeedableRng;

    #[test]
    fn samples_lie_in_their_window_and_the_window_grows_after_a_batch() {
        let m = RobotKind::Unicycle1.model();
        let (start, goal) = ([0.0, 0.0, 0.0], [4.0, 0.0, 0.0]);
        let mut w = TimeWindow::new(m.as_ref(), &start, &goal, 50, 1.7);
        assert!((w.lower - 8.0).abs() < 1e-12);
        assert!((w.upper - 13.6).abs() < 1e-12);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut grew = 0;
        for i in 0..500 {
            let upper = w.upper;
            let Some(s) = w.sample(m.as_ref(), &mut rng, [-2.0, -2.0], [6.0, 2.0], &start, &goal, 1000) else {
                continue;
            };
            let (a, b) = (m.lower_bound_time(&start, &s.q), upper - m.lower_bound_time(&s.q, &goal));
            assert!(s.t >= a && s.t <= b, "sample {i}: t = {} outside [{a}, {b}]", s.t);
            if w.upper > upper {
                grew += 1;
                assert!((w.upper - upper * 1.7).abs() < 1e-9);
            }
        }
        assert_eq!(grew, 10, "500 samples in batches of 50 grow the window 10 times");
        w.tighten(12.0);
        assert_eq!(w.upper, 12.0);
        for _ in 0..200 {
            assert_eq!(w.count_sample(), None, "no growth after a solution");
        }
    }

    #[test]
    fn failed_repairs_grow_the_window_before_a_solution_only() {
        let m = RobotKind::Unicycle1.model();
        let (start, goal) = ([0.0, 0.0, 0.0], [4.0, 0.0, 0.0]);
        let mut w = TimeWindow::new(m.as_ref(), &start, &goal, 1000, 2.0);
        assert_eq!(w.upper, 16.0);
        assert_eq!(w.count_failure(0, 1), None, "a limit of 0 never grows");
        assert_eq!(w.count_failure(3, 1), None);
        assert_eq!(w.count_failure(3, 1), None);
        assert_eq!(w.count_failure(3, 1), Some((16.0, 32.0)), "the third failure grows the window");
        // A growth by the batch starts the failure count again.
        w.count_failure(3, 1);
        w.count_failure(3, 1);
        for _ in 0..999 {
            assert_eq!(w.count_sample(), None);
        }
        assert_eq!(w.count_sample(), Some((32.0, 64.0)));
        assert_eq!(w.count_failure(3, 1), None, "the count restarted at the batch's growth");
        w.tighten(20.0);
        for _ in 0..10 {
            assert_eq!(w.count_failure(1, 1), None, "no growth after a solution");
        }
        assert_eq!(w.upper, 20.0);
    }

    #[test]
    fn each_growth_by_failures_multiplies_the_next_limit_by_the_backoff() {
        let m = RobotKind::Unicycle1.model();
        let (start, goal) = ([0.0, 0.0, 0.0], [4.0, 0.0, 0.0]);
        let mut w = TimeWindow::new(m.as_ref(), &start, &goal, 1_000_000, 2.0);
        // Limit 2, backoff 3: growths after 2, then 6, then 18 more failures.
        let mut at = Vec::new();
        for i in 1..=40 {
            if w.count_failure(2, 3).is_some() {
                at.push(i);
            }
        }
        assert_eq!(at, vec![2, 8, 26]);
        assert_eq!(w.upper, 16.0 * 8.0);
        // Backoff 1 is the constant limit.
        let mut w = TimeWindow::new(m.as_ref(), &start, &goal, 1_000_000, 2.0);
        let grown = (0..12).filter(|_| w.count_failure(3, 1).is_some()).count();
        assert_eq!(grown, 4);
    }

    #[test]
    fn the_horizon_caps_the_expansion() {
        let m = RobotKind::Unicycle1.model();
        let (start, goal) = ([0.0, 0.0, 0.0], [4.0, 0.0, 0.0]);
        let mut w = TimeWindow::new(m.as_ref(), &start, &goal, 1, 1.7).with_horizon(30.0);
        let mut growths = Vec::new();
        for _ in 0..100 {
            growths.extend(w.count_sample());
        }
        // 13.6 -> 23.12 -> 30 (capped), then no more growth.
        assert_eq!(growths.len(), 2, "{growths:?}");
        assert!((growths[0].1 - 23.12).abs() < 1e-9);
        assert_eq!(growths[1], (growths[0].1, 30.0));
        assert_eq!(w.upper, 30.0);
        // A horizon below t_lb(start, goal) = 8 s leaves the window [8, 8].
        let w = TimeWindow::new(m.as_ref(), &start, &goal, 1, 1.7).with_horizon(5.0);
        assert_eq!((w.lower, w.upper), (8.0, 8.0));
    }
}
