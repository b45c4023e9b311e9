//! Summary statistics of a metric's time series.

use serde::{Deserialize, Serialize};

use super::ReportError;
use super::summary::nan_as_null;

/// Statistics of a sample, in the unit of the sample.
///
/// NaN values are skipped and counted in `nan_count` ([`Stats::of`]) or refused ([`Stats::try_of`]);
/// infinities are ordinary values. With no value left, `count` is 0 and every statistic is NaN (written
/// as `null` in JSON).
///
/// Quantiles (`median`, `p99`) interpolate linearly between the two nearest order statistics: for the
/// sorted values `x_0 ≤ … ≤ x_{n-1}` and `h = (n - 1) p`, `q(p) = x_⌊h⌋ + (h - ⌊h⌋) (x_⌊h⌋+1 - x_⌊h⌋)`
/// (Hyndman and Fan's type 7, NumPy's default). The median of an even count is the mean of the middle two.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Number of values used (NaN excluded).
    pub count: usize,
    /// Number of NaN values skipped.
    pub nan_count: usize,
    /// Smallest value.
    #[serde(with = "nan_as_null")]
    pub min: f64,
    /// Largest value.
    #[serde(with = "nan_as_null")]
    pub max: f64,
    /// Arithmetic mean.
    #[serde(with = "nan_as_null")]
    pub mean: f64,
    /// Root mean square, `sqrt(Σ x² / n)`.
    #[serde(with = "nan_as_null")]
    pub rms: f64,
    /// 50th percentile.
    #[serde(with = "nan_as_null")]
    pub median: f64,
    /// 99th percentile.
    #[serde(with = "nan_as_null")]
    pub p99: f64,
}

impl Stats {
    /// Statistics of `values`, skipping NaN. Never fails; see the type's documentation for empty input.
    pub fn of(values: &[f64]) -> Self {
        let mut sorted: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
        let nan_count = values.len() - sorted.len();
        sorted.sort_unstable_by(f64::total_cmp);
        let n = sorted.len();
        let (Some(&min), Some(&max)) = (sorted.first(), sorted.last()) else {
            return Self {
                count: 0,
                nan_count,
                min: f64::NAN,
                max: f64::NAN,
                mean: f64::NAN,
                rms: f64::NAN,
                median: f64::NAN,
                p99: f64::NAN,
            };
        };
        let (sum, sum_sq) = sorted.iter().fold((0.0, 0.0), |(s, s2), &x| (s + x, s2 + x * x));
        Self {
            count: n,
            nan_count,
            min,
            max,
            mean: sum / n as f64,
            rms: (sum_sq / n as f64).sqrt(),
            median: quantile_sorted(&sorted, 0.5),
            p99: quantile_sorted(&sorted, 0.99),
        }
    }

    /// Statistics of `values`, refusing empty input and NaN with [`ReportError::InvalidInput`].
    pub fn try_of(values: &[f64]) -> Result<Self, ReportError> {
        if values.is_empty() {
            return Err(ReportError::invalid(
                "statistics of an empty sample",
                "log at least one value, or use Stats::of, which returns NaN statistics",
            ));
        }
        if let Some(i) = values.iter().position(|x| x.is_nan()) {
            return Err(ReportError::invalid(
                format!("value {i} of {} is NaN", values.len()),
                "find where the NaN comes from, or use Stats::of, which skips NaN",
            ));
        }
        Ok(Self::of(values))
    }
}

/// The largest change of a vector series between consecutive samples, `max_k ‖x_k − x_{k−1}‖` (Euclidean
/// norm, in the unit of the series) over the `k` with `within[k − 1]` and `within[k]` (e.g. the ticks of a
/// grasp; samples beyond `within`'s length are outside). Pairs with a NaN component are skipped; NaN when no
/// pair is left.
pub fn max_step(series: &[[f64; 3]], within: &[bool]) -> f64 {
    let mut worst = f64::NAN;
    for k in 1..series.len().min(within.len()) {
        if !(within[k - 1] && within[k]) {
            continue;
        }
        let (a, b) = (series[k - 1], series[k]);
        let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
        if !d.is_nan() {
            worst = worst.max(d);
        }
    }
    worst
}

/// The `p`-quantile (`0 ≤ p ≤ 1`, clamped) of `values`, NaN skipped, with the interpolation of [`Stats`].
/// NaN if no value is left or `p` is NaN.
pub fn quantile(values: &[f64], p: f64) -> f64 {
    let mut sorted: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
    sorted.sort_unstable_by(f64::total_cmp);
    quantile_sorted(&sorted, p)
}

/// Type-7 quantile of sorted, NaN-free values; NaN for an empty slice.
fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    if p.is_nan() {
        return f64::NAN;
    }
    let p = p.clamp(0.0, 1.0);
    let h = (n - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    let (a, b) = (sorted[lo], sorted[hi]);
    if a == b {
        // Also keeps equal infinities from producing inf - inf = NaN.
        a
    } else {
        a + (h - lo as f64) * (b - a)
    }
}
