//! Statistics of Monte Carlo outputs (GUM Supplement 1, JCGM 101:2008).

use serde::{Deserialize, Serialize};

/// Coverage probability of every interval hexcal reports.
pub const COVERAGE: f64 = 0.95;

/// Summary of one output quantity over M trials.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Trials the figures come from.
    pub trials: usize,
    /// Mean.
    pub mean: f64,
    /// Standard deviation (two-pass, M − 1 in the denominator): the standard uncertainty.
    pub std: f64,
    /// Probabilistically symmetric 95 % coverage interval, low end (§7.7).
    pub symmetric_low: f64,
    /// Probabilistically symmetric 95 % coverage interval, high end.
    pub symmetric_high: f64,
    /// Shortest 95 % coverage interval, low end (§7.7).
    pub shortest_low: f64,
    /// Shortest 95 % coverage interval, high end.
    pub shortest_high: f64,
    /// Largest absolute value.
    pub max_abs: f64,
    /// 95th percentile (the value y(⌈0.95·M⌉) of the sorted sample).
    pub p95: f64,
}

/// Mean and standard deviation by two passes (not the naive sum of squares; docs/ARCHITECTURE.md, statistics).
#[must_use]
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    if values.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mean = values.iter().sum::<f64>() / n;
    if values.len() < 2 {
        return (mean, 0.0);
    }
    let ss: f64 = values.iter().map(|v| (v - mean) * (v - mean)).sum();
    (mean, (ss / (n - 1.0)).sqrt())
}

/// Indices (0-based) of the probabilistically symmetric interval in M sorted values:
/// GUM S1 §7.7: q = pM rounded to an integer, r = (M − q)/2 rounded half up (1-based
/// y(r), y(r + q)), clamped into range.
fn symmetric_indices(m: usize, p: f64) -> (usize, usize) {
    let q = ((p * m as f64).round() as usize).min(m.saturating_sub(1));
    let r = (((m - q) as f64) / 2.0 + 0.5).floor().max(1.0) as usize;
    let low = r - 1;
    (low, (low + q).min(m - 1))
}

/// The p-quantile of an ascending `sorted` sample by the nearest rank on the 0-based scale,
/// y(round(p·(M − 1))): the rule of the ball-bar envelopes (median and 2.5 % / 97.5 %
/// traces). NaN for an empty sample.
#[must_use]
pub fn quantile_nearest_rank(sorted: &[f64], p: f64) -> f64 {
    let Some(last) = sorted.len().checked_sub(1) else { return f64::NAN };
    let k = ((p * last as f64).round() as usize).min(last);
    sorted.get(k).copied().unwrap_or(f64::NAN)
}

/// Summary of `values` (sorted in place, without allocating: values equal under the total
/// order are the same bits, so an unstable sort gives the same sequence as a stable one).
#[must_use]
pub fn summarise(values: &mut [f64]) -> Summary {
    let (mean, std) = mean_std(values);
    values.sort_unstable_by(f64::total_cmp);
    let m = values.len();
    if m == 0 {
        return Summary {
            trials: 0,
            mean,
            std,
            symmetric_low: f64::NAN,
            symmetric_high: f64::NAN,
            shortest_low: f64::NAN,
            shortest_high: f64::NAN,
            max_abs: f64::NAN,
            p95: f64::NAN,
        };
    }
    let (lo, hi) = symmetric_indices(m, COVERAGE);
    let q = hi - lo;
    let (mut best, mut best_r) = (f64::INFINITY, 0);
    for r in 0..(m - q) {
        let w = values[r + q] - values[r];
        if w < best {
            best = w;
            best_r = r;
        }
    }
    let max_abs = values[0].abs().max(values[m - 1].abs());
    Summary {
        trials: m,
        mean,
        std,
        symmetric_low: values[lo],
        symmetric_high: values[hi],
        shortest_low: values[best_r],
        shortest_high: values[best_r + q],
        max_abs,
        p95: values[((0.95 * m as f64).ceil() as usize).clamp(1, m) - 1],
    }
}

/// Numerical tolerance δ of a standard uncertainty `u` written with `n_dig` significant
/// digits (GUM S1 §7.9.2): u = c × 10^l with c an n_dig-digit integer, δ = ½ × 10^l.
#[must_use]
pub fn numerical_tolerance(u: f64, n_dig: u32) -> f64 {
    if u.is_nan() || u <= 0.0 {
        return 0.0;
    }
    let l = u.log10().floor() as i32 - (n_dig as i32 - 1);
    0.5 * 10f64.powi(l)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetric_interval_of_a_known_sample() {
        // M = 1000, p = 0.95: r = (1 − p)M/2 = 25, q = pM = 950, so the interval is
        // y(25)..y(975) (1-based), which for the values 0..=999 are 24 and 974.
        let mut v: Vec<f64> = (0..1000).rev().map(f64::from).collect();
        let s = summarise(&mut v);
        assert_eq!(s.symmetric_low, 24.0);
        assert_eq!(s.symmetric_high, 974.0);
        assert_eq!(s.shortest_high - s.shortest_low, 950.0);
        assert!((s.mean - 499.5).abs() < 1e-12);
    }

    #[test]
    fn shortest_interval_hugs_a_skewed_sample() {
        let mut v: Vec<f64> = (0..10_000).map(|i| (f64::from(i) / 10_000.0).powi(4)).collect();
        let s = summarise(&mut v);
        assert!(s.shortest_low < s.symmetric_low);
        assert!(s.shortest_high - s.shortest_low < s.symmetric_high - s.symmetric_low);
    }

    #[test]
    fn two_pass_variance_survives_a_large_offset() {
        let v: Vec<f64> = (0..1000).map(|i| 1e9 + f64::from(i % 2)).collect();
        let (_, s) = mean_std(&v);
        assert!((s - 0.500_250_1).abs() < 1e-6, "{s}");
    }

    #[test]
    fn numerical_tolerance_follows_gum_s1_7_9_2() {
        // u = 0.0123 mm with two digits: c = 12, l = −3, δ = 0.0005.
        assert!((numerical_tolerance(0.0123, 2) - 0.0005).abs() < 1e-15);
        assert!((numerical_tolerance(0.0123, 1) - 0.005).abs() < 1e-15);
    }
}
