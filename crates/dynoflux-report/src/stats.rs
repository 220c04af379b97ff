//! The two statistics the report computes outside polars: the Wilson score
//! interval of a success rate, and sample quantiles by linear interpolation
//! (the method the polars aggregation uses too, so that tables and curves agree).

/// The standard normal quantile for a two-sided 95 % interval.
pub const Z_95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval `(low, high)` of a success rate with
/// `successes` out of `runs` trials at the normal quantile `z` (use [`Z_95`]).
///
/// `p = s / n`, `center = (p + z^2 / (2n)) / (1 + z^2 / n)`,
/// `half = z / (1 + z^2 / n) * sqrt(p (1 - p) / n + z^2 / (4 n^2))`.
/// Unlike the normal approximation it stays inside `[0, 1]` and is not empty
/// at `p = 0` or `p = 1`. Returns `None` when `runs` is 0.
///
/// ```
/// let (low, high) = dynoflux_report::stats::wilson_interval(10, 10, dynoflux_report::stats::Z_95).unwrap();
/// assert!((low - 0.7225).abs() < 1e-4 && (high - 1.0).abs() < 1e-12);
/// ```
pub fn wilson_interval(successes: u32, runs: u32, z: f64) -> Option<(f64, f64)> {
    if runs == 0 {
        return None;
    }
    let n = f64::from(runs);
    let p = f64::from(successes.min(runs)) / n;
    let z2 = z * z;
    let denominator = 1.0 + z2 / n;
    let center = (p + z2 / (2.0 * n)) / denominator;
    let half = z / denominator * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    Some(((center - half).max(0.0), (center + half).min(1.0)))
}

/// The `p`-quantile (`0 <= p <= 1`) of `values` by linear interpolation
/// between order statistics (Hyndman and Fan type 7, numpy's and polars'
/// `linear`): with the sorted values `x_0 <= ... <= x_{n-1}` and
/// `h = (n - 1) p`, the result is `x_floor(h) + (h - floor(h)) (x_floor(h)+1 - x_floor(h))`.
/// The median is the 0.5-quantile. Returns `None` for no values.
///
/// ```
/// let q = dynoflux_report::stats::quantile_linear(&[4.0, 1.0, 3.0, 2.0], 0.25).unwrap();
/// assert!((q - 1.75).abs() < 1e-12);
/// ```
pub fn quantile_linear(values: &[f64], p: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    Some(quantile_sorted(&sorted, p))
}

/// [`quantile_linear`] on values already sorted ascending (not empty).
pub(crate) fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p.clamp(0.0, 1.0);
    let below = h.floor() as usize;
    let above = (below + 1).min(sorted.len() - 1);
    sorted[below] + (h - below as f64) * (sorted[above] - sorted[below])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_hand_values() {
        // 14 of 20: p = 0.7, z^2 = 3.8415; center = (0.7 + 0.09604) / 1.19207 = 0.66778,
        // half = 1.95996 / 1.19207 * sqrt(0.0105 + 0.0024009) = 0.18676.
        let (low, high) = wilson_interval(14, 20, Z_95).unwrap();
        assert!((low - 0.4810).abs() < 1e-3, "{low}");
        assert!((high - 0.8545).abs() < 1e-3, "{high}");
        let (low, high) = wilson_interval(0, 5, Z_95).unwrap();
        assert!(low.abs() < 1e-12, "{low}");
        assert!((high - 0.4345).abs() < 1e-3, "{high}");
        assert_eq!(wilson_interval(0, 0, Z_95), None);
    }

    #[test]
    fn linear_quantiles_of_small_samples() {
        assert_eq!(quantile_linear(&[], 0.5), None);
        assert_eq!(quantile_linear(&[7.0], 0.25), Some(7.0));
        assert_eq!(quantile_linear(&[1.0, 2.0, 3.0, 4.0], 0.5), Some(2.5));
        assert_eq!(quantile_linear(&[1.0, 2.0, 3.0, 4.0], 0.75), Some(3.25));
        assert_eq!(quantile_linear(&[5.0, 1.0, 3.0], 1.0), Some(5.0));
    }
}
