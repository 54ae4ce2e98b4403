//! The single draws every error is made of: one component within its bound, and the sum of a
//! half strut's components.

use rand_core::RngCore;
use rand_distr::{Distribution as _, StandardNormal};

use crate::config::Distribution;

/// Draws one error within `bound` from `distribution`. Uniform draws take the top 53 bits of
/// one `u64` (x = bound·(2u − 1), u in [0, 1) on the 2⁻⁵³ grid: `uniform`). Always inlined:
/// it is the trials' innermost call, and out of line it costs a calibration trial about 15 %
/// more instructions (callgrind).
#[inline(always)]
pub fn sample(bound: f64, distribution: Distribution, rng: &mut impl RngCore) -> f64 {
    if bound <= 0.0 {
        return 0.0;
    }
    match distribution {
        Distribution::Uniform => uniform(bound, rng),
        Distribution::Normal => {
            let z: f64 = StandardNormal.sample(rng);
            z * bound / 2.0
        }
    }
}

/// One uniform draw within ± `bound` (positive), as [`sample`] makes it: bound·(2u − 1) with
/// u = k·2⁻⁵³, k the top 53 bits of one `u64`. Computed as bound·(k·2⁻⁵² − 1): 2u = k·2⁻⁵² is
/// exact (k < 2⁵³), so the value is the same bit for bit, one multiplication fewer.
#[inline(always)]
pub(super) fn uniform(bound: f64, rng: &mut impl RngCore) -> f64 {
    let two_u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 52) as f64);
    bound * (two_u - 1.0)
}

/// A half strut's error components (bound in mm, distribution), in the budget's order.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Components {
    list: Vec<(f64, Distribution)>,
    /// Every component uniform with a positive bound: each is then drawn by [`uniform`] with
    /// no per-draw test (the same draws [`sample`] makes).
    all_uniform_positive: bool,
}

impl Components {
    pub(super) fn new(list: Vec<(f64, Distribution)>) -> Self {
        let all_uniform_positive = list.iter().all(|(b, d)| *d == Distribution::Uniform && *b > 0.0);
        Self { list, all_uniform_positive }
    }

    /// The components.
    #[inline]
    pub(super) fn list(&self) -> &[(f64, Distribution)] {
        &self.list
    }

    /// The sum of one draw of each component, in order, from 0.0 (a loop the trials' hot path
    /// inlines; the iterator's `sum` was left out of line).
    #[inline(always)]
    pub(super) fn sum_of_draws(&self, rng: &mut impl RngCore) -> f64 {
        let mut total = 0.0;
        if self.all_uniform_positive {
            for (b, _) in &self.list {
                total += uniform(*b, rng);
            }
        } else {
            for (b, d) in &self.list {
                total += sample(*b, *d, rng);
            }
        }
        total
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_pcg::Pcg64;

    /// The unchecked uniform draw and the component sums equal `sample`'s, bit for bit.
    #[test]
    fn the_fast_draws_are_samples_bit_for_bit() {
        let (mut a, mut b) = (Pcg64::new(3, 7), Pcg64::new(3, 7));
        for k in 0..10_000 {
            let bound = 1e-3 * f64::from(k % 17 + 1);
            assert_eq!(uniform(bound, &mut a).to_bits(), sample(bound, Distribution::Uniform, &mut b).to_bits());
        }
        let list = vec![(0.013, Distribution::Uniform), (0.003, Distribution::Uniform), (0.007, Distribution::Uniform)];
        let fast = Components::new(list.clone());
        assert!(fast.all_uniform_positive);
        for _ in 0..1_000 {
            let want = list.iter().fold(0.0, |t, (bd, d)| t + sample(*bd, *d, &mut b));
            assert_eq!(fast.sum_of_draws(&mut a).to_bits(), want.to_bits());
        }
        // A zero bound draws nothing, so that list takes the checked path.
        let with_zero = Components::new(vec![(0.0, Distribution::Uniform), (0.005, Distribution::Uniform)]);
        assert!(!with_zero.all_uniform_positive);
        let want = sample(0.005, Distribution::Uniform, &mut b);
        assert_eq!(with_zero.sum_of_draws(&mut a).to_bits(), want.to_bits());
    }
}
