//! The statistics of run records that both the terminal summary and the
//! report compute: the Wilson score interval of a success rate, and sample
//! quantiles by linear interpolation between order statistics (Hyndman and
//! Fan type 7, the default of numpy and R and polars' `linear`), so that a
//! median in the summary, in the report's tables and in its curves is the
//! same number.

/// The standard normal quantile of a two-sided 95 % interval.
pub const Z_95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval `(low, high)` of `successes` out of `runs`
/// trials at the normal quantile `z` (use [`Z_95`]); `None` for no runs.
///
/// With `p = s / n`: `center = (p + z^2 / (2n)) / (1 + z^2 / n)`,
/// `half = z / (1 + z^2 / n) * sqrt(p (1 - p) / n + z^2 / (4 n^2))`. Unlike
/// the normal approximation it stays inside `[0, 1]` and is not empty at
/// `p = 0` or `p = 1`. Successes above `runs` count as `runs`.
///
/// ```
/// use dynoflux_records::stats::{Z_95, wilson_interval};
/// let (low, high) = wilson_interval(10, 10, Z_95).unwrap();
/// assert!((low - 0.7225).abs() < 1e-4 && (high - 1.0).abs() < 1e-12);
/// assert_eq!(wilson_interval(0, 0, Z_95), None);
/// ```
pub fn wilson_interval(successes: u64, runs: u64, z: f64) -> Option<(f64, f64)> {
    if runs == 0 {
        return None;
    }
    let n = runs as f64;
    let p = successes.min(runs) as f64 / n;
    let z2 = z * z;
    let denominator = 1.0 + z2 / n;
    let center = (p + z2 / (2.0 * n)) / denominator;
    let half = z / denominator * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    Some(((center - half).max(0.0), (center + half).min(1.0)))
}

/// The `p`-quantile (`p` clamped to `[0, 1]`) of values sorted ascending, by
/// linear interpolation: with `h = (n - 1) p`, `x_floor(h) + (h - floor(h))
/// (x_floor(h)+1 - x_floor(h))`. `None` for no values.
///
/// `+inf` is a valid value (a run without a solution yet has an infinite
/// best cost): the quantile is `+inf` exactly when it interpolates towards an
/// infinite order statistic, so the quantile of non-increasing sequences is
/// non-increasing. The values must not be NaN.
///
/// ```
/// use dynoflux_records::stats::quantile_sorted;
/// assert_eq!(quantile_sorted(&[1.0, 2.0, 3.0, 4.0], 0.25), Some(1.75));
/// assert_eq!(quantile_sorted(&[1.0, 2.0, f64::INFINITY], 0.5), Some(2.0));
/// assert_eq!(quantile_sorted(&[1.0, 2.0, f64::INFINITY, f64::INFINITY], 0.5), Some(f64::INFINITY));
/// ```
pub fn quantile_sorted(sorted: &[f64], p: f64) -> Option<f64> {
    let last = sorted.len().checked_sub(1)?;
    let h = last as f64 * p.clamp(0.0, 1.0);
    let below = h.floor() as usize;
    let above = (below + 1).min(last);
    let fraction = h - below as f64;
    let (lo, hi) = (sorted[below], sorted[above]);
    Some(if fraction == 0.0 || lo == hi {
        lo
    } else if hi == f64::INFINITY {
        f64::INFINITY
    } else {
        lo + fraction * (hi - lo)
    })
}

/// [`quantile_sorted`] of values in any order (they are sorted first).
///
/// ```
/// let q = dynoflux_records::stats::quantile(&[4.0, 1.0, 3.0, 2.0], 0.75).unwrap();
/// assert!((q - 3.25).abs() < 1e-12);
/// ```
pub fn quantile(values: &[f64], p: f64) -> Option<f64> {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    quantile_sorted(&sorted, p)
}

/// Mean, median and quartiles of a sample (quartiles type 7, as
/// [`quantile_sorted`]), in the sample's unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// Number of values.
    pub count: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// Median (0.5-quantile).
    pub median: f64,
    /// First quartile (0.25-quantile).
    pub q1: f64,
    /// Third quartile (0.75-quantile).
    pub q3: f64,
}

impl Spread {
    /// The statistics of `values` (finite, any order); `None` when empty.
    ///
    /// ```
    /// let s = dynoflux_records::Spread::of(&[8.0, 1.0, 4.0, 2.0]).unwrap();
    /// assert_eq!((s.count, s.mean, s.median, s.iqr()), (4, 3.75, 3.0, 3.25));
    /// ```
    pub fn of(values: &[f64]) -> Option<Spread> {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let q = |p| quantile_sorted(&sorted, p);
        Some(Spread {
            count: sorted.len(),
            mean: sorted.iter().sum::<f64>() / sorted.len() as f64,
            median: q(0.5)?,
            q1: q(0.25)?,
            q3: q(0.75)?,
        })
    }

    /// The inter-quartile range `q3 - q1`.
    pub fn iqr(&self) -> f64 {
        self.q3 - self.q1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_hand_values_and_symmetry() {
        // 14 of 20: p = 0.7, z^2 = 3.8415; center = (0.7 + 0.09604) / 1.19207 = 0.66778,
        // half = 1.95996 / 1.19207 * sqrt(0.0105 + 0.0024009) = 0.18676.
        let (low, high) = wilson_interval(14, 20, Z_95).unwrap();
        assert!((low - 0.4810).abs() < 1e-3 && (high - 0.8545).abs() < 1e-3, "{low} {high}");
        // 0 of n: the upper end is z^2 / (n + z^2).
        let (low, high) = wilson_interval(0, 10, Z_95).unwrap();
        assert_eq!(low, 0.0);
        assert!((high - Z_95 * Z_95 / (10.0 + Z_95 * Z_95)).abs() < 1e-12);
        let (a, b) = wilson_interval(3, 10, Z_95).unwrap();
        let (c, d) = wilson_interval(7, 10, Z_95).unwrap();
        assert!((a - (1.0 - d)).abs() < 1e-12 && (b - (1.0 - c)).abs() < 1e-12);
    }

    #[test]
    fn linear_quantiles_of_small_samples() {
        assert_eq!(quantile(&[], 0.5), None);
        assert_eq!(quantile(&[7.0], 0.25), Some(7.0));
        assert_eq!(quantile(&[1.0, 2.0, 4.0, 8.0], 0.5), Some(3.0));
        assert_eq!(quantile(&[1.0, 2.0, 4.0, 8.0], 0.25), Some(1.75));
        assert_eq!(quantile(&[1.0, 2.0, 4.0, 8.0], 0.75), Some(5.0));
        assert_eq!(quantile(&[5.0, 1.0, 3.0], 1.0), Some(5.0));
    }

    #[test]
    fn infinite_values_never_produce_nan() {
        let inf = f64::INFINITY;
        for values in [vec![inf], vec![inf, inf], vec![1.0, inf], vec![1.0, inf, inf], vec![1.0, 2.0, inf]] {
            for p in [0.0, 0.25, 0.5, 0.75, 1.0] {
                let q = quantile(&values, p).unwrap();
                assert!(!q.is_nan(), "{values:?} at {p}");
            }
        }
        assert_eq!(quantile(&[1.0, inf], 0.5), Some(inf));
        assert_eq!(quantile(&[1.0, inf], 0.0), Some(1.0));
    }
}
