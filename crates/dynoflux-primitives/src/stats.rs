//! Distribution summaries of a set: lengths, durations, displacements.

use std::fmt;

use crate::set::PrimitiveSet;

/// Order statistics of one quantity over a set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Smallest value.
    pub min: f64,
    /// 10th percentile (nearest rank).
    pub p10: f64,
    /// Median (nearest rank).
    pub median: f64,
    /// 90th percentile (nearest rank).
    pub p90: f64,
    /// Largest value.
    pub max: f64,
    /// Arithmetic mean.
    pub mean: f64,
}

impl Summary {
    /// Summarises `values` (all zero for an empty slice).
    pub fn of(values: &[f64]) -> Self {
        if values.is_empty() {
            return Self { min: 0.0, p10: 0.0, median: 0.0, p90: 0.0, max: 0.0, mean: 0.0 };
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let rank = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
        Self {
            min: v[0],
            p10: rank(0.1),
            median: rank(0.5),
            p90: rank(0.9),
            max: v[v.len() - 1],
            mean: v.iter().sum::<f64>() / v.len() as f64,
        }
    }
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "min {:.3}  p10 {:.3}  median {:.3}  p90 {:.3}  max {:.3}  mean {:.3}",
            self.min, self.p10, self.median, self.p90, self.max, self.mean
        )
    }
}

/// The distribution of a set's primitives.
#[derive(Clone, Debug, PartialEq)]
pub struct SetStats {
    /// Number of primitives.
    pub count: usize,
    /// Steps per primitive.
    pub steps: Summary,
    /// Duration [s] per primitive.
    pub duration: Summary,
    /// Distance [m] from the first to the last position.
    pub displacement: Summary,
    /// Share of primitives whose last position is within 1 cm of the first
    /// (waiting or turning in place).
    pub stationary_share: f64,
    /// Histogram of step counts: `(steps, number of primitives)`, ascending.
    pub steps_histogram: Vec<(usize, usize)>,
}

impl SetStats {
    /// Computes the statistics of `set` (positions are state components 0 and 1).
    pub fn of(set: &PrimitiveSet) -> Self {
        let dt = set.header.dt;
        let steps: Vec<f64> = set.primitives.iter().map(|p| p.n_steps() as f64).collect();
        let durations: Vec<f64> = set.primitives.iter().map(|p| p.duration(dt)).collect();
        let disp: Vec<f64> =
            set.primitives.iter().map(|p| (p.last()[0] - p.first()[0]).hypot(p.last()[1] - p.first()[1])).collect();
        let stationary = disp.iter().filter(|&&d| d < 0.01).count();
        let mut hist = std::collections::BTreeMap::new();
        for p in &set.primitives {
            *hist.entry(p.n_steps()).or_insert(0usize) += 1;
        }
        Self {
            count: set.len(),
            steps: Summary::of(&steps),
            duration: Summary::of(&durations),
            displacement: Summary::of(&disp),
            stationary_share: if set.is_empty() { 0.0 } else { stationary as f64 / set.len() as f64 },
            steps_histogram: hist.into_iter().collect(),
        }
    }
}

impl fmt::Display for SetStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "primitives     {}", self.count)?;
        writeln!(f, "steps          {}", self.steps)?;
        writeln!(f, "duration [s]   {}", self.duration)?;
        writeln!(f, "displacement   {}", self.displacement)?;
        writeln!(f, "stationary     {:.1} %", 100.0 * self.stationary_share)?;
        let hist: Vec<String> = self.steps_histogram.iter().map(|(s, n)| format!("{s}:{n}")).collect();
        write!(f, "steps:count    {}", hist.join(" "))
    }
}
