//! The six struts' operating errors at one commanded pose in one call: the acceptance tests'
//! and the map's innermost draw ([`ErrorModel::six_struts_mm`]).

use rand_core::RngCore;

use super::ErrorModel;

/// A 32-bit draw as the uniform fraction 2u − 1 on the 2⁻³¹ grid in [−1, 1): exactly
/// `2.0 * f64::from(bits) / 2³² − 1.0` (both are exact), in one conversion and one product.
#[inline(always)]
fn signed_unit(bits: u32) -> f64 {
    f64::from((bits ^ 0x8000_0000).cast_signed()) * (1.0 / 2_147_483_648.0)
}

/// One strut's error from `bounds` (every component uniform, two components from each `u64`,
/// low half first), summed in order from 0.0: [`ErrorModel::strut_mm`]'s arithmetic.
#[inline(always)]
fn uniform_strut_mm<const K: usize>(bounds: &[f64; K], rng: &mut impl RngCore) -> f64 {
    let mut total = 0.0;
    for pair in bounds.chunks(2) {
        let x = rng.next_u64();
        let halves = [x as u32, (x >> 32) as u32];
        for (bound, bits) in pair.iter().zip(halves) {
            total += bound * signed_unit(bits);
        }
    }
    total
}

impl ErrorModel {
    /// Six whole struts' errors (every component of both halves), mm: six calls of
    /// [`ErrorModel::strut_mm`], bit for bit, with the same draws in the same order; the
    /// default budget's eight components unrolled.
    #[inline(always)]
    pub fn six_struts_mm(&self, rng: &mut impl RngCore) -> [f64; 6] {
        let mut out = [0.0; 6];
        let eight: Option<&[f64; 8]> = self.strut_bounds.as_slice().try_into().ok();
        match eight {
            Some(bounds) if self.strut_all_uniform => {
                for e in &mut out {
                    *e = uniform_strut_mm(bounds, rng);
                }
            }
            _ => {
                for e in &mut out {
                    *e = self.strut_mm(rng);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Budget;
    use crate::procedure::budget::Sources;

    #[test]
    fn the_signed_unit_is_the_scaled_draw_bit_for_bit() {
        let scale = 1.0 / 4_294_967_296.0;
        for bits in [0, 1, 0x7fff_ffff, 0x8000_0000, 0x8000_0001, u32::MAX, 0x1234_5678, 0xdead_beef] {
            assert_eq!(signed_unit(bits).to_bits(), (2.0 * f64::from(bits) * scale - 1.0).to_bits(), "{bits:#x}");
        }
    }

    #[test]
    fn six_struts_are_six_single_struts_bit_for_bit() {
        let mut odd = Budget::default();
        odd.base_half.truncate(4);
        for budget in [Budget::default(), odd] {
            let model = ErrorModel::new(&budget, Sources::All);
            let mut a = rand_pcg::Pcg64::new(3, 5);
            let mut b = a.clone();
            for _ in 0..100 {
                let six = model.six_struts_mm(&mut a);
                let one: [f64; 6] = core::array::from_fn(|_| model.strut_mm(&mut b));
                assert_eq!(six.map(f64::to_bits), one.map(f64::to_bits));
            }
            assert_eq!(a.next_u64(), b.next_u64());
        }
    }
}
