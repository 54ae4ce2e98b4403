//! The GUM S1 §8 validation of the linearised (GUM framework) result against the Monte
//! Carlo's, done as §8.2 prescribes: the numerical tolerance δ comes from `n_dig`
//! significant digits of u (default [`DEFAULT_DIGITS`]), and the comparison is only made when
//! the Monte Carlo's own numerical tolerance of the interval ends is at most δ/5. A run that
//! does not reach it says "not assessed", never "validated".
//!
//! The Monte Carlo's numerical tolerance of an interval end is 2·s, s its numerical standard
//! uncertainty by batch means (GUM S1 §7.9.4 applied to one run): the trials, in index order,
//! are cut into [`BATCHES`] contiguous batches, the end is estimated in each, and
//! s = (standard deviation of the batch estimates)/√h.

use serde::{Deserialize, Serialize};

use crate::propagation::stats::{Summary, mean_std, numerical_tolerance, summarise};

/// Significant digits of u that set δ, unless the run asks for others.
pub const DEFAULT_DIGITS: u32 = 2;
/// Batches of the batch-means estimate of an interval end's numerical uncertainty.
pub const BATCHES: usize = 10;
/// The Monte Carlo's numerical tolerance must be at most δ/`TOLERANCE_RATIO` (§8.2).
pub const TOLERANCE_RATIO: f64 = 5.0;

/// The numerical standard uncertainties of the probabilistically symmetric interval's ends
/// of one output, by batch means over `values` in trial-index order; `None` for fewer than
/// 10 trials a batch.
#[must_use]
pub fn end_uncertainties(values: &[f64]) -> Option<[f64; 2]> {
    let size = values.len() / BATCHES;
    if size < 10 {
        return None;
    }
    let mut lows = [0.0; BATCHES];
    let mut highs = [0.0; BATCHES];
    let mut batch = Vec::with_capacity(size);
    for (b, chunk) in values.chunks_exact(size).take(BATCHES).enumerate() {
        batch.clear();
        batch.extend_from_slice(chunk);
        let s = summarise(&mut batch);
        lows[b] = s.symmetric_low;
        highs[b] = s.symmetric_high;
    }
    let root_h = (BATCHES as f64).sqrt();
    Some([mean_std(&lows).1 / root_h, mean_std(&highs).1 / root_h])
}

/// What the §8 comparison found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// Both differences within δ, with the Monte Carlo's tolerance within δ/5.
    Validated,
    /// A difference exceeds δ by more than the Monte Carlo's own tolerance: decided whatever
    /// the run's length.
    Differs,
    /// The Monte Carlo's tolerance exceeds δ/5 and the differences do not decide it.
    NotAssessed,
}

impl Verdict {
    /// The word the tables print.
    #[must_use]
    pub fn text(self) -> &'static str {
        match self {
            Self::Validated => "validated",
            Self::Differs => "differs",
            Self::NotAssessed => "not assessed",
        }
    }
}

/// The §8 validation of one output: y ± U (U = 1.96·u of the linearised propagation) against
/// the Monte Carlo's symmetric 95 % interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Validation {
    /// |y − U − y_low|.
    pub d_low: f64,
    /// |y + U − y_high|.
    pub d_high: f64,
    /// The numerical tolerance δ from `digits` significant digits of the linearised u.
    pub tolerance: f64,
    /// Significant digits behind δ.
    pub digits: u32,
    /// The Monte Carlo's numerical tolerance of the interval ends, 2·max(s_low, s_high);
    /// infinite when the run is too short to estimate it (JSON has no infinity: written as
    /// null, and null read back as infinite).
    #[serde(deserialize_with = "infinite_when_null")]
    pub monte_carlo_tolerance: f64,
    /// The verdict.
    pub verdict: Verdict,
}

/// A tolerance as `summary.json` holds it: a number, or null for the infinite tolerance of a
/// run too short to estimate it (serde_json writes infinity as null).
fn infinite_when_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
}

/// Validates `y ± 1.96·u` against `summary`'s symmetric interval, whose ends carry the
/// numerical standard uncertainties `ends` ([`end_uncertainties`]), with δ from `digits`
/// significant digits of `u`.
#[must_use]
pub fn validate(y: f64, u: f64, summary: &Summary, ends: Option<[f64; 2]>, digits: u32) -> Validation {
    let big_u = 1.959_963_984_540_054 * u;
    let d_low = (y - big_u - summary.symmetric_low).abs();
    let d_high = (y + big_u - summary.symmetric_high).abs();
    let tolerance = numerical_tolerance(u, digits);
    let monte_carlo_tolerance = ends.map_or(f64::INFINITY, |[a, b]| 2.0 * a.max(b));
    let verdict = if d_low.max(d_high) > tolerance + monte_carlo_tolerance {
        Verdict::Differs
    } else if monte_carlo_tolerance > tolerance / TOLERANCE_RATIO {
        Verdict::NotAssessed
    } else if d_low <= tolerance && d_high <= tolerance {
        Verdict::Validated
    } else {
        Verdict::Differs
    };
    Validation { d_low, d_high, tolerance, digits, monte_carlo_tolerance, verdict }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_runs_infinite_tolerance_reads_back_from_its_json() {
        let v = Validation {
            d_low: 0.01,
            d_high: 0.02,
            tolerance: 0.005,
            digits: 2,
            monte_carlo_tolerance: f64::INFINITY,
            verdict: Verdict::NotAssessed,
        };
        let text = serde_json::to_string(&v).unwrap();
        assert!(text.contains("\"monte_carlo_tolerance\":null"), "{text}");
        assert_eq!(serde_json::from_str::<Validation>(&text).unwrap(), v);
    }
    use rand_distr::{Distribution, StandardNormal};

    fn normal(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = rand_pcg::Pcg64::new(u128::from(seed), 5);
        (0..n).map(|_| StandardNormal.sample(&mut rng)).collect()
    }

    #[test]
    fn batch_means_track_the_spread_of_independent_runs() {
        // The numerical standard uncertainty of the 2.5 % point of N(0, 1) from M values is
        // √(p(1 − p)/M)/φ(z) ≈ 0.0085 at M = 10⁵ (p = 0.025, z = −1.96, φ(z) = 0.0584); a
        // standard deviation from 10 batches is itself uncertain by about a quarter.
        let ends = end_uncertainties(&normal(100_000, 1)).unwrap();
        for s in ends {
            assert!((0.0045..0.014).contains(&s), "{s}");
        }
    }

    #[test]
    fn a_short_run_is_not_assessed_and_a_long_one_validates() {
        let mut short = normal(10_000, 2);
        let ends = end_uncertainties(&short);
        let s = summarise(&mut short);
        // δ for u = 1 with two digits is 0.05, and 10⁴ trials give the ends a numerical
        // tolerance of about 0.054, far above δ/5.
        let v = validate(0.0, 1.0, &s, ends, 2);
        assert_eq!(v.verdict, Verdict::NotAssessed, "{v:?}");
        // One digit: δ = 0.5, δ/5 = 0.1, within reach of 10⁴ trials.
        assert_eq!(validate(0.0, 1.0, &s, ends, 1).verdict, Verdict::Validated);
        // 2·10⁶ trials: a tolerance of about 0.004, within δ/5 = 0.01 for two digits, not
        // within 0.001 for three.
        let mut long = normal(2_000_000, 3);
        let ends = end_uncertainties(&long);
        let s = summarise(&mut long);
        let v = validate(0.0, 1.0, &s, ends, 2);
        assert_eq!(v.verdict, Verdict::Validated, "{v:?}");
        assert_eq!(validate(0.0, 1.0, &s, ends, 3).verdict, Verdict::NotAssessed);
    }

    #[test]
    fn a_wrong_linear_u_differs_even_on_a_short_run() {
        let mut v = normal(10_000, 4);
        let ends = end_uncertainties(&v);
        let s = summarise(&mut v);
        let check = validate(0.0, 0.5, &s, ends, 2);
        assert_eq!(check.verdict, Verdict::Differs);
        assert!(check.d_low > 0.9 && check.d_high > 0.9, "{check:?}");
    }

    #[test]
    fn too_few_trials_have_no_estimate() {
        assert_eq!(end_uncertainties(&normal(99, 5)), None);
        let mut v = normal(99, 5);
        let s = summarise(&mut v);
        let check = validate(0.0, 1.0, &s, None, 2);
        assert!(check.monte_carlo_tolerance.is_infinite());
        assert_eq!(check.verdict, Verdict::NotAssessed);
    }
}
