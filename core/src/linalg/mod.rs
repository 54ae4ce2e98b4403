//! Small fixed-size dense solvers for the hot paths.
//!
//! nalgebra's generic decompositions are general but slow at these sizes (docs/BENCHMARKS.md
//! compares them); the forward-kinematics step (its fallback, [`Lu6`]), the sphere fit's
//! normal equations ([`solve_spd_adjugate`], [`lu_solve`]), and the plane and line fits and
//! the identifiability test ([`symmetric_eigen`]) each need one small solve, so they get these
//! specialised ones. Indices are loop counters bounded by the const dimension
//! of the fixed-size matrix they index, so no index is ever out of bounds; the
//! `no-panic-check` link check proves the optimiser sees that too (docs/NO_STD.md).
#![allow(clippy::indexing_slicing)]

use nalgebra::{SMatrix, SVector};

mod lu6;
pub use lu6::Lu6;

use crate::real::Real;

/// A linear system whose matrix is singular or too ill-conditioned to solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Singular<T> {
    /// Smallest over largest absolute pivot of the partially pivoted LU factorisation (0 for
    /// an exactly singular matrix): a cheap lower estimate of 1 / condition number.
    pub pivot_ratio: T,
}

/// Solves `a · x = b` by Gauss–Jordan elimination with partial pivoting (Golub & Van Loan,
/// *Matrix Computations*, 4th ed., §3.4 and problem P3.2.7), refusing the system when the
/// smallest pivot is below `min_pivot_ratio` × the largest.
///
/// Gauss–Jordan rather than LU with back substitution because every inner loop then runs
/// over a whole row of fixed length N, which the compiler unrolls and vectorises: for N = 6
/// it runs about four times fewer instructions than the triangular loops, for the same
/// pivoting and so the same numerical behaviour (partial pivoting bounds the growth in both).
///
/// Returns the solution and the pivot ratio.
///
/// # Errors
/// [`Singular`] when the pivot ratio is below `min_pivot_ratio` or not finite.
pub fn lu_solve<T: Real, const N: usize>(
    a: SMatrix<T, N, N>,
    b: SVector<T, N>,
    min_pivot_ratio: T,
) -> Result<(SVector<T, N>, T), Singular<T>> {
    // Row-major working copy: nalgebra stores columns, so the transpose's columns are rows.
    let mut m = a.transpose().data.0;
    let mut x = b.data.0[0];
    let mut max_pivot = T::zero();
    let mut min_pivot = T::max_value().unwrap_or(T::one());
    for k in 0..N {
        let mut p = k;
        let mut best = m[k][k].abs();
        for i in (k + 1)..N {
            let v = m[i][k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if !(best > T::zero()) {
            return Err(Singular { pivot_ratio: T::zero() });
        }
        m.swap(k, p);
        x.swap(k, p);
        max_pivot = max_pivot.max(best);
        min_pivot = min_pivot.min(best);
        let pivot_row = m[k];
        let xk = x[k];
        let inv = T::one() / pivot_row[k];
        for i in 0..N {
            if i != k {
                let f = m[i][k] * inv;
                for j in 0..N {
                    m[i][j] -= f * pivot_row[j];
                }
                x[i] -= f * xk;
            }
        }
    }
    let ratio = min_pivot / max_pivot;
    if !(ratio >= min_pivot_ratio) || !ratio.is_finite() {
        return Err(Singular { pivot_ratio: if ratio.is_finite() { ratio } else { T::zero() } });
    }
    for i in 0..N {
        x[i] /= m[i][i];
    }
    Ok((SVector::from_data(nalgebra::ArrayStorage([x])), ratio))
}

/// Solves a·x = b for a symmetric positive definite 2×2 or 3×3 matrix by its adjugate (the
/// cofactors over the determinant: about 40 flops and one division, no pivoting), when the
/// matrix is well enough conditioned for that: its Hadamard ratio det a / (a₀₀·a₁₁·…) — 1
/// for a diagonal matrix, → 0 as it becomes singular — is at least `min_ratio`. Otherwise,
/// and for other sizes, `None`, for the caller to use [`lu_solve`]. Only the upper triangle
/// is read.
#[must_use]
pub fn solve_spd_adjugate<T: Real, const D: usize>(
    a: &SMatrix<T, D, D>,
    b: &SVector<T, D>,
    min_ratio: T,
) -> Option<SVector<T, D>> {
    let m = |i: usize, j: usize| a.get((i, j)).copied();
    let mut x = SVector::<T, D>::zeros();
    match D {
        2 => {
            let (a00, a01, a11) = (m(0, 0)?, m(0, 1)?, m(1, 1)?);
            let det = a00 * a11 - a01 * a01;
            if !(det >= min_ratio * a00 * a11) || !(det > T::zero()) {
                return None;
            }
            let inv = T::one() / det;
            let (b0, b1) = (*b.get(0)?, *b.get(1)?);
            *x.get_mut(0)? = (a11 * b0 - a01 * b1) * inv;
            *x.get_mut(1)? = (a00 * b1 - a01 * b0) * inv;
        }
        3 => {
            let (a00, a01, a02, a11, a12, a22) = (m(0, 0)?, m(0, 1)?, m(0, 2)?, m(1, 1)?, m(1, 2)?, m(2, 2)?);
            let c00 = a11 * a22 - a12 * a12;
            let c01 = a02 * a12 - a01 * a22;
            let c02 = a01 * a12 - a02 * a11;
            let det = a00 * c00 + a01 * c01 + a02 * c02;
            if !(det >= min_ratio * a00 * a11 * a22) || !(det > T::zero()) {
                return None;
            }
            let c11 = a00 * a22 - a02 * a02;
            let c12 = a01 * a02 - a00 * a12;
            let c22 = a00 * a11 - a01 * a01;
            let inv = T::one() / det;
            let (b0, b1, b2) = (*b.get(0)?, *b.get(1)?, *b.get(2)?);
            *x.get_mut(0)? = (c00 * b0 + c01 * b1 + c02 * b2) * inv;
            *x.get_mut(1)? = (c01 * b0 + c11 * b1 + c12 * b2) * inv;
            *x.get_mut(2)? = (c02 * b0 + c12 * b1 + c22 * b2) * inv;
        }
        _ => return None,
    }
    Some(x)
}

/// Most Jacobi sweeps of [`symmetric_eigen`]: a 3×3 converges in 3 to 5, a 7×7 in 6 to 10.
pub const MAX_JACOBI_SWEEPS: usize = 50;

/// Eigen-decomposition of a small symmetric matrix by cyclic Jacobi rotations (Golub & Van
/// Loan, *Matrix Computations*, 4th ed., §8.5, algorithm 8.5.3): rotations that zero each
/// off-diagonal entry in turn, sweep after sweep. Returns the eigenvalues in ascending order
/// and the matching unit eigenvectors as the columns of the returned matrix.
///
/// Only the upper triangle of `m` is read (the lower one is taken as its mirror), so a matrix
/// that is symmetric only to rounding is decomposed as exactly symmetric. Stops when the sum
/// of the squared upper off-diagonal entries is at most ε² times the squared Frobenius norm,
/// or after [`MAX_JACOBI_SWEEPS`] sweeps. Quadratically convergent, unconditionally stable,
/// and accurate in the small eigenvalues relative to the matrix's norm: what the plane and
/// line fits and the identifiability test of `identification` need.
#[must_use]
pub fn symmetric_eigen<T: Real, const N: usize>(m: &SMatrix<T, N, N>) -> ([T; N], SMatrix<T, N, N>) {
    let mut a = *m;
    for i in 0..N {
        for j in 0..i {
            a[(i, j)] = a[(j, i)];
        }
    }
    let mut v = SMatrix::<T, N, N>::identity();
    let scale = a.norm();
    let tiny = T::eps() * T::eps() * scale * scale;
    for _ in 0..MAX_JACOBI_SWEEPS {
        let mut off = T::zero();
        for p in 0..N {
            for q in (p + 1)..N {
                off += a[(p, q)] * a[(p, q)];
            }
        }
        if !(off > tiny) {
            break;
        }
        for p in 0..N {
            for q in (p + 1)..N {
                jacobi_rotate(&mut a, &mut v, p, q);
            }
        }
    }
    let mut w: [T; N] = core::array::from_fn(|i| a[(i, i)]);
    // Exchange sort: N is small, and a NaN leaves the order as it is rather than panicking.
    for i in 0..N {
        for j in (i + 1)..N {
            if w[j] < w[i] {
                w.swap(i, j);
                v.swap_columns(i, j);
            }
        }
    }
    (w, v)
}

/// One Jacobi rotation in the (p, q) plane that zeroes a[p][q], accumulated into `v`.
fn jacobi_rotate<T: Real, const N: usize>(a: &mut SMatrix<T, N, N>, v: &mut SMatrix<T, N, N>, p: usize, q: usize) {
    let apq = a[(p, q)];
    if apq == T::zero() {
        return;
    }
    let theta = (a[(q, q)] - a[(p, p)]) / (T::lit(2.0) * apq);
    let sign = if theta >= T::zero() { T::one() } else { -T::one() };
    let t = sign / (theta.abs() + (theta * theta + T::one()).sqrt());
    let c = T::one() / (t * t + T::one()).sqrt();
    let s = t * c;
    for k in 0..N {
        let (akp, akq) = (a[(k, p)], a[(k, q)]);
        a[(k, p)] = c * akp - s * akq;
        a[(k, q)] = s * akp + c * akq;
    }
    for k in 0..N {
        let (apk, aqk) = (a[(p, k)], a[(q, k)]);
        a[(p, k)] = c * apk - s * aqk;
        a[(q, k)] = s * apk + c * aqk;
    }
    for k in 0..N {
        let (vkp, vkq) = (v[(k, p)], v[(k, q)]);
        v[(k, p)] = c * vkp - s * vkq;
        v[(k, q)] = s * vkp + c * vkq;
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

    #[test]
    fn lu_solves_a_random_system_like_nalgebra() {
        let a = Matrix6::<f64>::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 + if i == j { 5.0 } else { 0.0 });
        let b = Vector6::from_fn(|i, _| i as f64 - 2.5);
        let (x, ratio) = lu_solve(a, b, 1e-12).unwrap();
        let reference = a.lu().solve(&b).unwrap();
        assert_relative_eq!(x, reference, epsilon = 1e-12);
        assert!(ratio > 0.0 && ratio <= 1.0);
    }

    #[test]
    fn adjugate_solve_matches_lu_and_refuses_ill_conditioned_systems() {
        let m = Matrix3::new(4.0, 1.0, -2.0, 1.0, 3.0, 0.5, -2.0, 0.5, 5.0_f64);
        let b = Vector3::new(1.0, -2.0, 0.5);
        let x = solve_spd_adjugate(&m, &b, 1e-6).unwrap();
        assert_relative_eq!(x, lu_solve(m, b, 1e-12).unwrap().0, epsilon = 1e-14);
        let m2 = nalgebra::Matrix2::new(2.0, 0.5, 0.5, 1.0_f64);
        let b2 = nalgebra::Vector2::new(1.0, 3.0);
        assert_relative_eq!(solve_spd_adjugate(&m2, &b2, 1e-6).unwrap(), m2.lu().solve(&b2).unwrap(), epsilon = 1e-14);
        // Nearly singular (ratio ≈ 1e-9), indefinite, NaN: all left to the pivoted LU.
        let near = Matrix3::new(1.0, 1.0, 0.0, 1.0, 1.0 + 1e-9, 0.0, 0.0, 0.0, 1.0_f64);
        assert!(solve_spd_adjugate(&near, &b, 1e-6).is_none());
        assert!(solve_spd_adjugate(&-m, &b, 1e-6).is_none());
        assert!(solve_spd_adjugate(&(m * f64::NAN), &b, 1e-6).is_none());
        assert!(solve_spd_adjugate(&Matrix6::<f64>::identity(), &Vector6::zeros(), 1e-6).is_none());
    }

    #[test]
    fn lu_refuses_a_singular_matrix() {
        let mut a = Matrix6::<f64>::identity();
        a.set_row(3, &a.row(1).clone_owned());
        let err = lu_solve(a, Vector6::zeros(), 1e-12).unwrap_err();
        assert!(err.pivot_ratio < 1e-12);
    }

    #[test]
    fn jacobi_matches_nalgebra_eigen() {
        let m = Matrix3::new(4.0, 1.0, -2.0, 1.0, 3.0, 0.5, -2.0, 0.5, 1.0_f64);
        let (w, v) = symmetric_eigen(&m);
        let reference = m.symmetric_eigen();
        let mut rw: std::vec::Vec<f64> = reference.eigenvalues.iter().copied().collect();
        rw.sort_by(f64::total_cmp);
        for i in 0..3 {
            assert_relative_eq!(w[i], rw[i], epsilon = 1e-12);
            let col = v.column(i);
            assert_relative_eq!(m * col, col * w[i], epsilon = 1e-12);
        }
    }

    #[test]
    fn eigen_pairs_of_known_matrices_of_three_and_seven_rows() {
        // Eigenvalues 1, 2, 4 with known vectors, rotated.
        let q = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
        let a: Matrix3<f64> = q * Matrix3::from_diagonal(&Vector3::new(4.0, 1.0, 2.0)) * q.transpose();
        let (values, vectors) = symmetric_eigen(&a);
        for (k, want) in [1.0, 2.0, 4.0].iter().enumerate() {
            assert!((values[k] - want).abs() < 1e-13, "{values:?}");
            let x = vectors.column(k);
            assert!((a * x - x * values[k]).norm() < 1e-13);
        }
        assert!((vectors.transpose() * vectors - Matrix3::identity()).norm() < 1e-13);
        // 7 × 7: an orthogonal Q from the QR of a fixed matrix, eigenvalues 10⁻⁶ … 10⁶ given
        // out of order, and only the upper triangle of the matrix filled in.
        let q = SMatrix::<f64, 7, 7>::from_fn(|i, j| ((i * 5 + j * 3 + 1) % 7) as f64 - 2.7 + 0.1 * (i * j) as f64)
            .qr()
            .q();
        let want = [1e3, 1e-6, 1.0, 1e6, 2.0, 1e-3, 5.0];
        let full = q * SMatrix::<f64, 7, 7>::from_diagonal(&SVector::from(want)) * q.transpose();
        let upper = SMatrix::<f64, 7, 7>::from_fn(|i, j| if i <= j { full[(i, j)] } else { f64::NAN });
        let (values, vectors) = symmetric_eigen(&upper);
        let mut sorted = want;
        sorted.sort_by(f64::total_cmp);
        for k in 0..7 {
            assert!((values[k] - sorted[k]).abs() <= 1e-9 * (1.0 + sorted[k]), "{values:?}");
            let x = vectors.column(k);
            // Residual within rounding of the largest eigenvalue, 10⁶ · ε ≈ 2e-10.
            assert!((full * x - x * values[k]).norm() < 1e-8, "{k}");
        }
        assert!(values.windows(2).all(|w| w[0] <= w[1]));
    }
}
