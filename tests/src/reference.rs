//! Independent reference solvers, dynamic-size and `f64`, used only to cross-check the
//! fixed-size arithmetic of `hexcal-core`.
//!
//! They share no code with the core: SVD (nalgebra's `DMatrix::svd`) where the core uses a
//! Jacobi eigen-solver on the 3×3 scatter matrix, a full N×(D+K) Jacobian and an SVD solve
//! of the damped normal equations where the core eliminates the radii by a Schur complement,
//! and a Newton solve on (x, y, z, A, B, C) with a finite-difference Jacobian where the core
//! uses the analytic Jacobian on the rotation group.

use hexcal_core::{Hexapod, Pose};
use nalgebra::{DMatrix, DVector, Point3, Vector3};

/// Centroid and unit normal of the orthogonal-distance plane, by SVD of the centred points.
#[must_use]
pub fn plane(points: &[Point3<f64>]) -> (Point3<f64>, Vector3<f64>) {
    let n = points.len();
    let c = points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n as f64;
    let a = DMatrix::from_fn(n, 3, |i, j| points[i][j] - c[j]);
    let svd = a.svd(false, true);
    let v_t = svd.v_t.unwrap_or_else(|| DMatrix::identity(3, 3));
    let k = (0..3).min_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j])).unwrap_or(2);
    (Point3::from(c), Vector3::new(v_t[(k, 0)], v_t[(k, 1)], v_t[(k, 2)]).normalize())
}

/// Least-squares solution of A x = b by SVD.
fn svd_solve(a: DMatrix<f64>, b: &DVector<f64>) -> DVector<f64> {
    a.svd(true, true).solve(b, 1e-14).unwrap_or_else(|_| DVector::zeros(b.len()))
}

/// K concentric hyperspheres in D = `points[0][0].len()` dimensions, by a plain
/// Levenberg–Marquardt on the full Jacobian, from an SVD Kåsa start. Returns the centre and
/// radii.
#[must_use]
pub fn concentric(sets: &[Vec<Vec<f64>>]) -> (Vec<f64>, Vec<f64>) {
    let d = sets[0][0].len();
    let k = sets.len();
    let rows: Vec<(usize, &Vec<f64>)> =
        sets.iter().enumerate().flat_map(|(s, set)| set.iter().map(move |p| (s, p))).collect();
    let n = rows.len();
    // Kåsa: |p|² = 2 c·p + ρ_s.
    let a = DMatrix::from_fn(n, d + k, |i, j| {
        let (s, p) = rows[i];
        if j < d {
            2.0 * p[j]
        } else if j - d == s {
            1.0
        } else {
            0.0
        }
    });
    let b = DVector::from_fn(n, |i, _| rows[i].1.iter().map(|x| x * x).sum());
    let x = svd_solve(a, &b);
    let mut c: Vec<f64> = (0..d).map(|j| x[j]).collect();
    let c2: f64 = c.iter().map(|v| v * v).sum();
    let mut r: Vec<f64> = (0..k).map(|s| (x[d + s] + c2).max(0.0).sqrt()).collect();
    let residuals = |c: &[f64], r: &[f64]| -> DVector<f64> {
        DVector::from_fn(n, |i, _| {
            let (s, p) = rows[i];
            p.iter().zip(c).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt() - r[s]
        })
    };
    let jacobian = |c: &[f64]| {
        DMatrix::from_fn(n, d + k, |i, j| {
            let (s, p) = rows[i];
            let dist = p.iter().zip(c).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
            if j < d {
                -(p[j] - c[j]) / dist
            } else if j - d == s {
                -1.0
            } else {
                0.0
            }
        })
    };
    let mut e = residuals(&c, &r);
    let mut lambda = 1e-6;
    for _ in 0..200 {
        let jac = jacobian(&c);
        let jtj = jac.transpose() * &jac;
        let g = jac.transpose() * &e;
        let mut damped = jtj.clone();
        for i in 0..d + k {
            damped[(i, i)] *= 1.0 + lambda;
        }
        let step = svd_solve(damped, &(-g));
        let c_new: Vec<f64> = (0..d).map(|j| c[j] + step[j]).collect();
        let r_new: Vec<f64> = (0..k).map(|s| r[s] + step[d + s]).collect();
        let e_new = residuals(&c_new, &r_new);
        if e_new.norm_squared() <= e.norm_squared() {
            c = c_new;
            r = r_new;
            e = e_new;
            lambda *= 0.1;
            if step.norm() < 1e-13 * (1.0 + r.iter().fold(0.0_f64, |a, b| a.max(*b))) {
                break;
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e12 {
                break;
            }
        }
    }
    // Near the minimum the cost is known only to rounding, so the cost test above can stall a
    // few 1e-8 mm short on a flat (small-cap) valley. Finish with undamped Gauss–Newton steps,
    // which drive the gradient Jᵀe itself to zero.
    for _ in 0..20 {
        let jac = jacobian(&c);
        let step = svd_solve(jac, &(-&e));
        for j in 0..d {
            c[j] += step[j];
        }
        for s in 0..k {
            r[s] += step[d + s];
        }
        e = residuals(&c, &r);
        if step.norm() < 1e-15 * (1.0 + r.iter().fold(0.0_f64, |a, b| a.max(*b))) {
            break;
        }
    }
    (c, r)
}

/// The sphere through `points`: centre and radius.
#[must_use]
pub fn sphere(points: &[Point3<f64>]) -> (Point3<f64>, f64) {
    let (c, r) = concentric(&[points.iter().map(|p| vec![p.x, p.y, p.z]).collect()]);
    (Point3::new(c[0], c[1], c[2]), r[0])
}

/// The circle through `points`: centre, radius and plane normal (SVD plane, then the 2-D
/// fit of the projected points).
#[must_use]
pub fn circle(points: &[Point3<f64>]) -> (Point3<f64>, f64, Vector3<f64>) {
    let (origin, n) = plane(points);
    let u = n.cross(&if n.x.abs() < 0.5 { Vector3::x() } else { Vector3::y() }).normalize();
    let v = n.cross(&u);
    let flat: Vec<Vec<f64>> = points.iter().map(|p| vec![(p - origin).dot(&u), (p - origin).dot(&v)]).collect();
    let (c, r) = concentric(&[flat]);
    (origin + u * c[0] + v * c[1], r[0], n)
}

/// Forward kinematics by Newton on (x, y, z, A, B, C) with a central-difference Jacobian and
/// an SVD solve, from `start`.
#[must_use]
pub fn forward(hex: &Hexapod<f64>, lengths: &[f64; 6], start: &Pose<f64>) -> Option<Pose<f64>> {
    let p = start.position_mm();
    let (a, b, c) = start.abc_rad();
    let mut x = DVector::from_vec(vec![p.x, p.y, p.z, a, b, c]);
    let eval = |x: &DVector<f64>| -> Option<DVector<f64>> {
        let pose = Pose::from_xyz_abc_rad(x[0], x[1], x[2], x[3], x[4], x[5]).ok()?;
        let l = hexcal_core::kinematics::strut_lengths_mm(hex, &pose);
        Some(DVector::from_fn(6, |i, _| l[i] - lengths[i]))
    };
    for _ in 0..50 {
        let f = eval(&x)?;
        if f.amax() < 1e-11 {
            break;
        }
        let mut jac = DMatrix::zeros(6, 6);
        for j in 0..6 {
            let h = if j < 3 { 1e-4 } else { 1e-7 };
            let mut xp = x.clone();
            let mut xm = x.clone();
            xp[j] += h;
            xm[j] -= h;
            let col = (eval(&xp)? - eval(&xm)?) / (2.0 * h);
            jac.set_column(j, &col);
        }
        x -= svd_solve(jac, &f);
    }
    Pose::from_xyz_abc_rad(x[0], x[1], x[2], x[3], x[4], x[5]).ok()
}

/// One strut's inverse-kinematic least squares by Gauss–Newton with a complex-step Jacobian
/// (each column Im r(x + i·h·eₖ)/h, h = 1e-30: the derivative to rounding, with no
/// subtraction) and an SVD solve of each step (dynamic size, nalgebra), independent of the
/// core's Levenberg–Marquardt with its hand-derived Jacobian and 7 × 7 normal equations: the
/// unknowns (bₓ, b_y, b_z, pₓ, p_y, p_z, L0) minimising Σⱼ (|Rⱼ·p + tⱼ − b| − L0 − dⱼ)² over
/// the poses `m_t_pr` with readings `d`.
#[must_use]
pub fn strut_identification(m_t_pr: &[nalgebra::IsometryMatrix3<f64>], d: &[f64], start: &[f64; 7]) -> [f64; 7] {
    use nalgebra::Complex;
    let residuals = |x: &[Complex<f64>; 7]| -> Vec<Complex<f64>> {
        m_t_pr
            .iter()
            .zip(d)
            .map(|(t, dj)| {
                let r = t.rotation.matrix();
                let v: [Complex<f64>; 3] = core::array::from_fn(|row| {
                    (0..3).fold(Complex::new(t.translation.vector[row], 0.0), |a, c| a + x[3 + c] * r[(row, c)])
                        - x[row]
                });
                (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() - x[6] - *dj
            })
            .collect()
    };
    let mut x: [f64; 7] = *start;
    let h = 1e-30;
    for _ in 0..50 {
        let real: [Complex<f64>; 7] = x.map(|v| Complex::new(v, 0.0));
        let r = DVector::from_iterator(d.len(), residuals(&real).iter().map(|c| c.re));
        let mut j = DMatrix::zeros(d.len(), 7);
        for k in 0..7 {
            let mut probe = real;
            probe[k].im = h;
            for (row, c) in residuals(&probe).iter().enumerate() {
                j[(row, k)] = c.im / h;
            }
        }
        let step = svd_solve(j, &(-&r));
        for (xk, sk) in x.iter_mut().zip(step.iter()) {
            *xk += sk;
        }
        if step.amax() < 1e-13 {
            break;
        }
    }
    x
}

/// max |Jᵀr| of [`strut_identification`]'s problem at `x` (for diagnosing convergence).
#[must_use]
pub fn strut_gradient(m_t_pr: &[nalgebra::IsometryMatrix3<f64>], d: &[f64], x: &[f64; 7]) -> f64 {
    let b = Vector3::new(x[0], x[1], x[2]);
    let p = Point3::new(x[3], x[4], x[5]);
    let mut g = [0.0; 7];
    for (t, dj) in m_t_pr.iter().zip(d) {
        let v = (t * p).coords - b;
        let l = v.norm();
        let u = v / l;
        let r = l - x[6] - dj;
        let up = t.rotation.inverse_transform_vector(&u);
        let row = [-u.x, -u.y, -u.z, up.x, up.y, up.z, -1.0];
        for (gk, jk) in g.iter_mut().zip(row) {
            *gk += jk * r;
        }
    }
    g.iter().fold(0.0, |a: f64, v| a.max(v.abs()))
}
