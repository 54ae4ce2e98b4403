//! A stored LU factorisation of a 6×6 matrix, for Newton steps that reuse it.

use super::Singular;
use crate::real::Real;

/// P·A = L·U of a 6×6 matrix with partial pivoting (Golub & Van Loan, *Matrix
/// Computations*, 4th ed., algorithm 3.4.1), kept so that several right-hand sides can be
/// solved against one factorisation.
///
/// Storage is row-major: the multipliers of L (unit diagonal) below the diagonal, U on and
/// above it, and U's diagonal also as reciprocals so that a solve has no division.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lu6<T> {
    factors: [[T; 6]; 6],
    inverse_pivots: [T; 6],
    /// Row exchanged with row k at elimination step k (always in k..6).
    swaps: [usize; 6],
    pivot_ratio: T,
}

/// Elimination step `K` (a constant, so that every loop has a fixed trip count and
/// unrolls): chooses the largest pivot in column K at or below the diagonal, swaps it up,
/// stores the multipliers and updates the trailing block. Returns the pivot's magnitude and
/// the row swapped in.
#[inline(always)]
fn eliminate<T: Real, const K: usize>(a: &mut [[T; 6]; 6]) -> (T, usize) {
    let mut p = K;
    let mut best = a[K][K].abs();
    for i in (K + 1)..6 {
        let v = a[i][K].abs();
        if v > best {
            best = v;
            p = i;
        }
    }
    if !(best > T::zero()) {
        return (T::zero(), K);
    }
    a.swap(K, p);
    let pivot_row = a[K];
    let inv = T::one() / pivot_row[K];
    for i in (K + 1)..6 {
        let f = a[i][K] * inv;
        a[i][K] = f;
        for j in (K + 1)..6 {
            a[i][j] -= f * pivot_row[j];
        }
    }
    (best, p)
}

impl<T: Real> Lu6<T> {
    /// Factorises the matrix given by its rows, refusing it when the smallest pivot is below
    /// `min_pivot_ratio` × the largest (or a pivot is zero or not finite).
    ///
    /// # Errors
    /// [`Singular`] with the pivot ratio (0 for an exactly singular matrix).
    pub fn factor(rows: &[[T; 6]; 6], min_pivot_ratio: T) -> Result<Self, Singular<T>> {
        let mut a = *rows;
        let steps = [
            eliminate::<T, 0>(&mut a),
            eliminate::<T, 1>(&mut a),
            eliminate::<T, 2>(&mut a),
            eliminate::<T, 3>(&mut a),
            eliminate::<T, 4>(&mut a),
            eliminate::<T, 5>(&mut a),
        ];
        let pivots = steps.map(|(pivot, _)| pivot);
        let max = pivots.iter().fold(T::zero(), |m, p| m.max(*p));
        let min = pivots.iter().fold(max, |m, p| m.min(*p));
        let ratio = if max > T::zero() { min / max } else { T::zero() };
        if !(ratio >= min_pivot_ratio) || !ratio.is_finite() || !(min > T::zero()) {
            return Err(Singular { pivot_ratio: if ratio.is_finite() { ratio } else { T::zero() } });
        }
        let inverse_pivots = [0, 1, 2, 3, 4, 5].map(|k| T::one() / a[k][k]);
        Ok(Self { factors: a, inverse_pivots, swaps: steps.map(|(_, p)| p), pivot_ratio: ratio })
    }

    /// Smallest over largest absolute pivot: a cheap lower estimate of 1 / condition number.
    #[must_use]
    pub fn pivot_ratio(&self) -> T {
        self.pivot_ratio
    }

    /// The determinant of the factorised matrix: the product of U's diagonal, negated for
    /// each row exchange.
    #[must_use]
    pub fn determinant(&self) -> T {
        let mut det = T::one();
        for (k, (row, &p)) in self.factors.iter().zip(&self.swaps).enumerate() {
            det *= row.get(k).copied().unwrap_or(T::zero());
            if p != k {
                det = -det;
            }
        }
        det
    }

    /// The solution x of A·x = b.
    #[must_use]
    pub fn solve(&self, b: &[T; 6]) -> [T; 6] {
        let a = &self.factors;
        let mut x = *b;
        for (k, &p) in self.swaps.iter().enumerate() {
            x.swap(k, p.min(5));
        }
        for i in 1..6 {
            let mut s = x[i];
            for j in 0..i {
                s -= a[i][j] * x[j];
            }
            x[i] = s;
        }
        for i in (0..6).rev() {
            let mut s = x[i];
            for j in (i + 1)..6 {
                s -= a[i][j] * x[j];
            }
            x[i] = s * self.inverse_pivots[i];
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{Matrix6, Vector6};

    fn rows_of(m: &Matrix6<f64>) -> [[f64; 6]; 6] {
        m.transpose().data.0
    }

    #[test]
    fn solves_like_nalgebra_for_several_right_hand_sides() {
        let a = Matrix6::<f64>::from_fn(|i, j| ((i * 5 + j * 7) % 13) as f64 - 6.0 + if i == j { 9.0 } else { 0.0 });
        let lu = Lu6::factor(&rows_of(&a), 1e-12).unwrap();
        for shift in [0.0, 3.5, -20.0] {
            let b = Vector6::from_fn(|i, _| 1.5 - i as f64 + shift * (i as f64).sin());
            let x = Vector6::from(lu.solve(&b.data.0[0]));
            assert_relative_eq!(x, a.lu().solve(&b).unwrap(), epsilon = 1e-12);
        }
        assert!(lu.pivot_ratio() > 0.0 && lu.pivot_ratio() <= 1.0);
        assert_relative_eq!(lu.determinant(), a.determinant(), max_relative = 1e-12);
    }

    #[test]
    fn pivots_a_zero_leading_entry() {
        // Leading entry zero: without row exchanges the first step would divide by zero.
        let a = Matrix6::<f64>::from_fn(|i, j| if i == j { 0.0 } else { 1.0 + (i + 2 * j) as f64 });
        let b = Vector6::from_fn(|i, _| i as f64);
        let lu = Lu6::factor(&rows_of(&a), 1e-12).unwrap();
        let x = Vector6::from(lu.solve(&b.data.0[0]));
        assert_relative_eq!(a * x, b, epsilon = 1e-11);
        // Row exchanges flip the sign: both signs occur among these.
        assert_relative_eq!(lu.determinant(), a.determinant(), max_relative = 1e-12);
        let mut swapped = a;
        swapped.swap_rows(0, 1);
        let lu = Lu6::factor(&rows_of(&swapped), 1e-12).unwrap();
        assert_relative_eq!(lu.determinant(), -a.determinant(), max_relative = 1e-12);
    }

    #[test]
    fn refuses_singular_and_non_finite_matrices() {
        let mut a = Matrix6::<f64>::identity();
        a.set_row(4, &a.row(2).clone_owned());
        assert_eq!(Lu6::factor(&rows_of(&a), 1e-12).unwrap_err().pivot_ratio, 0.0);
        let mut n = rows_of(&Matrix6::identity());
        n[3][3] = f64::NAN;
        assert!(Lu6::factor(&n, 1e-12).is_err());
        let scaled = rows_of(&Matrix6::from_diagonal(&Vector6::new(1.0, 1.0, 1.0, 1.0, 1.0, 1e-13)));
        let err = Lu6::factor(&scaled, 1e-12).unwrap_err();
        assert_relative_eq!(err.pivot_ratio, 1e-13);
    }
}
