//! Order statistics of colour differences: median, 99th percentile and maximum.
//!
//! Percentiles interpolate linearly between order statistics, the definition of
//! `numpy.percentile(x, p)` (method `"linear"`), so that a Python check of a bundle's report
//! computes the same numbers from the same differences.

use crate::report::ErrorStats;

/// The `p`-th percentile (0..=100) of already sorted, finite values, linear between order
/// statistics (numpy's default). Returns `None` for an empty slice.
pub fn percentile_sorted(sorted: &[f64], p: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let rank = (p.clamp(0.0, 100.0) / 100.0) * (n - 1) as f64;
    let lo = rank.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    let frac = rank - lo as f64;
    Some(sorted[lo] + (sorted[hi] - sorted[lo]) * frac)
}

/// Median, p99, max and count of `values`. Returns `None` when `values` is empty or holds a
/// non-finite number (a NaN difference means a broken basis and must not reach a report).
pub fn error_stats(values: &[f64]) -> Option<ErrorStats> {
    if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_unstable_by(|a, b| a.total_cmp(b));
    Some(ErrorStats {
        median: percentile_sorted(&sorted, 50.0)?,
        p99: percentile_sorted(&sorted, 99.0)?,
        max: *sorted.last()?,
        count: sorted.len(),
    })
}

/// [`error_stats`] of the values that are present (for example the per-pixel differences of
/// an image, where emitter pixels have none). `None` when no value is present.
pub fn error_stats_of_present(values: &[Option<f64>]) -> Option<ErrorStats> {
    let present: Vec<f64> = values.iter().flatten().copied().collect();
    error_stats(&present)
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference values from numpy 2.x: np.percentile(x, [50, 99]) for x = [3, 1, 4, 1, 5, 9, 2, 6]
    // gives [3.5, 8.79] (sorted 1 1 2 3 4 5 6 9; rank 0.99 * 7 = 6.93 -> 6 + 0.93 * 3).
    #[test]
    fn matches_numpy_linear_percentile() {
        let s = error_stats(&[3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0]).unwrap();
        assert_eq!(s.median, 3.5);
        assert!((s.p99 - 8.79).abs() < 1e-12, "p99 = {}", s.p99);
        assert_eq!(s.max, 9.0);
        assert_eq!(s.count, 8);
    }

    #[test]
    fn single_value_and_rejections() {
        let s = error_stats(&[0.25]).unwrap();
        assert_eq!((s.median, s.p99, s.max), (0.25, 0.25, 0.25));
        assert!(error_stats(&[]).is_none());
        assert!(error_stats(&[1.0, f64::NAN]).is_none());
        assert!(error_stats(&[1.0, f64::INFINITY]).is_none());
    }
}
