//! Eigenvalues and eigenvectors of a small symmetric matrix by the cyclic Jacobi method
//! (Golub and Van Loan, *Matrix Computations*, 4th ed., §8.5): rotations that zero each
//! off-diagonal entry in turn, sweep after sweep, until the off-diagonal part is negligible.
//! Quadratically convergent, unconditionally stable, and accurate in the small eigenvalues
//! relative to the matrix's norm, which is what an identifiability test needs.
#![allow(clippy::indexing_slicing)] // indices are loop counters bounded by the const dimension

use nalgebra::SMatrix;

use crate::real::Real;

/// Most sweeps: a 7×7 matrix converges in 6 to 10.
const MAX_SWEEPS: usize = 50;

/// The eigenvalues of the symmetric `a` (only its values are used; it is symmetrised by its
/// upper triangle) in ascending order, and the eigenvectors as the columns of the matrix
/// returned, in the same order.
#[must_use]
pub fn symmetric_eigen<T: Real, const N: usize>(a: &SMatrix<T, N, N>) -> ([T; N], SMatrix<T, N, N>) {
    let mut m = *a;
    for i in 0..N {
        for j in 0..i {
            m[(i, j)] = m[(j, i)];
        }
    }
    let mut v = SMatrix::<T, N, N>::identity();
    let scale = m.iter().fold(T::zero(), |s, x| s + *x * *x).sqrt();
    for _ in 0..MAX_SWEEPS {
        let off = (0..N)
            .flat_map(|i| ((i + 1)..N).map(move |j| (i, j)))
            .fold(T::zero(), |s, (i, j)| s + m[(i, j)] * m[(i, j)]);
        if !(off.sqrt() > T::eps() * scale) {
            break;
        }
        for p in 0..N {
            for q in (p + 1)..N {
                rotate(&mut m, &mut v, p, q);
            }
        }
    }
    let mut order: [usize; N] = core::array::from_fn(|i| i);
    order.sort_unstable_by(|&i, &j| m[(i, i)].partial_cmp(&m[(j, j)]).unwrap_or(core::cmp::Ordering::Equal));
    let values = order.map(|i| m[(i, i)]);
    let vectors = SMatrix::<T, N, N>::from_fn(|r, c| v[(r, order[c])]);
    (values, vectors)
}

/// One Jacobi rotation in the (p, q) plane that zeroes m[p][q].
fn rotate<T: Real, const N: usize>(m: &mut SMatrix<T, N, N>, v: &mut SMatrix<T, N, N>, p: usize, q: usize) {
    let apq = m[(p, q)];
    if apq == T::zero() {
        return;
    }
    let theta = (m[(q, q)] - m[(p, p)]) / (T::lit(2.0) * apq);
    let sign = if theta >= T::zero() { T::one() } else { -T::one() };
    let t = sign / (theta.abs() + (theta * theta + T::one()).sqrt());
    let c = T::one() / (t * t + T::one()).sqrt();
    let s = t * c;
    for k in 0..N {
        let (mkp, mkq) = (m[(k, p)], m[(k, q)]);
        m[(k, p)] = c * mkp - s * mkq;
        m[(k, q)] = s * mkp + c * mkq;
    }
    for k in 0..N {
        let (mpk, mqk) = (m[(p, k)], m[(q, k)]);
        m[(p, k)] = c * mpk - s * mqk;
        m[(q, k)] = s * mpk + c * mqk;
    }
    for k in 0..N {
        let (vkp, vkq) = (v[(k, p)], v[(k, q)]);
        v[(k, p)] = c * vkp - s * vkq;
        v[(k, q)] = s * vkp + c * vkq;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    #[test]
    fn eigen_pairs_of_a_known_matrix() {
        // Eigenvalues 1, 2, 4 with known vectors, rotated.
        let q = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
        let a: Matrix3<f64> = q * Matrix3::from_diagonal(&nalgebra::Vector3::new(4.0, 1.0, 2.0)) * q.transpose();
        let (values, vectors) = symmetric_eigen(&a);
        for (k, want) in [1.0, 2.0, 4.0].iter().enumerate() {
            assert!((values[k] - want).abs() < 1e-13, "{values:?}");
            let x = vectors.column(k);
            assert!((a * x - x * values[k]).norm() < 1e-13);
        }
        assert!((vectors.transpose() * vectors - Matrix3::identity()).norm() < 1e-13);
    }
}
