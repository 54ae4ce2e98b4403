//! The shared engine of the sphere, concentric-sphere and circle fits: K point sets about one
//! centre in D dimensions, one radius per set, fitted on orthogonal distance.
//!
//! Start: the algebraic (Kåsa) fit, linear in (c, ρₖ = rₖ² − |c|²) from |q|² = 2c·q + ρₖ.
//! Refinement: Levenberg–Marquardt (Marquardt's diagonal scaling) on eᵢ = |qᵢ − c| − rₖ.
//! The radius unknowns enter each normal-equation system only through a diagonal block, so
//! they are eliminated (Schur complement) and only a D×D system is ever solved:
//! for the Gauss–Newton system JᵀJ·δ = −Jᵀe with rows (−uᵢᵀ, −1ₖ), uᵢ = (qᵢ − c)/|qᵢ − c|,
//!
//! (Σ uuᵀ − Σₖ gₖgₖᵀ/nₖ)·δc = Σ uᵢeᵢ − Σₖ gₖEₖ/nₖ,  δrₖ = (Eₖ − gₖᵀδc)/nₖ,
//!
//! with gₖ = Σ_{i∈k} uᵢ, Eₖ = Σ_{i∈k} eᵢ, nₖ the set's size (Golub & Van Loan §4.1 for the
//! block elimination; Forbes, *NPL DITC 140/89* for geometric sphere and circle fits).

use nalgebra::{Point3, SMatrix, SVector};

use super::sums::{algebraic_sums, residual_sums};
use super::{FitError, FitStats};
use crate::linalg::{lu_solve, solve_spd_adjugate};
use crate::real::Real;

/// How a fit sees the caller's points: as centred D-vectors.
pub(crate) trait PointMap<T: Real, const D: usize> {
    /// The point in the fit's coordinates.
    fn map(&self, p: &Point3<T>) -> SVector<T, D>;
    /// The map whose output is `map(p) − c`, with `c` folded into the map's own origin so that
    /// the per-point cost does not grow.
    #[must_use]
    fn shifted(&self, c: &SVector<T, D>) -> Self;
}

/// Smallest Hadamard ratio at which a step's reduced D×D system is solved by its adjugate
/// ([`solve_spd_adjugate`]) rather than the pivoted elimination (in the algebraic start too,
/// where the system is the scatter of the points themselves). The step's system is the scatter
/// of the points' unit normals about each set's mean; on caps of 48 points its ratio is
/// 1.4·10⁻² at ±5°, 5.4·10⁻² at ±10° and 0.89 at ±90° (`caps_down_to_ten_degrees_take_the_adjugate_solve`),
/// so the adjugate serves every sweep of a real plan. Below 10⁻⁸ it could lose more than
/// half the digits of the step, and the pivoted solve, which also judges degeneracy, takes over.
const ADJUGATE_MIN_RATIO: f64 = 1e-8;

/// Iteration cap of the refinement.
pub(crate) const MAX_ITERATIONS: u32 = 60;

/// A fitted centre (in the centred coordinates of the map) and radii.
pub(crate) struct Radial<T, const D: usize, const K: usize> {
    pub centre: SVector<T, D>,
    pub radii_mm: [T; K],
    pub stats: FitStats<T>,
}

/// Sums for one normal-equation system at (c, r).
struct Normal<T, const D: usize, const K: usize> {
    uu: SMatrix<T, D, D>,
    g: [SVector<T, D>; K],
    e_sum: [T; K],
    ue: SVector<T, D>,
    cost: T,
    max_abs: T,
}

fn normal_at<T: Real, const D: usize, const K: usize>(
    sets: &[&[Point3<T>]; K],
    map: &impl PointMap<T, D>,
    c: &SVector<T, D>,
    r: &[T; K],
) -> Normal<T, D, K> {
    let about_c = map.shifted(c);
    let mut n = Normal {
        uu: SMatrix::zeros(),
        g: [SVector::zeros(); K],
        e_sum: [T::zero(); K],
        ue: SVector::zeros(),
        cost: T::zero(),
        max_abs: T::zero(),
    };
    for (((set, rk), gk), ek) in sets.iter().zip(r).zip(n.g.iter_mut()).zip(n.e_sum.iter_mut()) {
        let s = residual_sums(set, &about_c, *rk);
        n.uu += s.uu;
        *gk = s.g;
        *ek = s.e_sum;
        n.ue += s.ue;
        n.cost += s.cost;
        n.max_abs = n.max_abs.max(s.max_abs);
    }
    n
}

/// The damped Schur-reduced step (δc, δr) for damping factor `lambda` (δ scaled by 1 + λ on
/// the diagonal), or `None` if the reduced system is singular.
fn step<T: Real, const D: usize, const K: usize>(
    n: &Normal<T, D, K>,
    counts: &[T; K],
    lambda: T,
) -> Option<(SVector<T, D>, [T; K])> {
    let scale = T::one() + lambda;
    let mut a = n.uu;
    for i in 0..D {
        if let Some(v) = a.get_mut((i, i)) {
            *v *= scale;
        }
    }
    let mut rhs = n.ue;
    for ((g, e), nk) in n.g.iter().zip(&n.e_sum).zip(counts) {
        let dk = *nk * scale;
        a -= g * g.transpose() / dk;
        rhs -= g * (*e / dk);
    }
    let dc = match solve_spd_adjugate(&a, &rhs, T::lit(ADJUGATE_MIN_RATIO)) {
        Some(dc) => dc,
        None => lu_solve(a, rhs, T::eps()).ok()?.0,
    };
    let mut dr = [T::zero(); K];
    for (((d, g), e), nk) in dr.iter_mut().zip(&n.g).zip(&n.e_sum).zip(counts) {
        *d = (*e - g.dot(&dc)) / (*nk * scale);
    }
    Some((dc, dr))
}

/// Algebraic start (see the module docs); `Degenerate` when the centre is undetermined.
fn algebraic_start<T: Real, const D: usize, const K: usize>(
    sets: &[&[Point3<T>]; K],
    map: &impl PointMap<T, D>,
    counts: &[T; K],
) -> Result<(SVector<T, D>, [T; K]), FitError<T>> {
    let two = T::lit(2.0);
    let mut a = SMatrix::<T, D, D>::zeros();
    let mut bc = SVector::<T, D>::zeros();
    let mut g = [SVector::<T, D>::zeros(); K];
    let mut bk = [T::zero(); K];
    // Plain sums per set; the factors 4, 2 and 2 of the normal equations applied once.
    for ((set, gk), b) in sets.iter().zip(g.iter_mut()).zip(bk.iter_mut()) {
        let s = algebraic_sums(set, map);
        a += s.qq;
        bc += s.q_q2;
        *gk = s.q * two;
        *b = s.q2;
    }
    a *= two * two;
    bc *= two;
    let mut reduced = a;
    let mut rhs = bc;
    for ((gk, b), nk) in g.iter().zip(&bk).zip(counts) {
        reduced -= gk * gk.transpose() / *nk;
        rhs -= gk * (*b / *nk);
    }
    let c = match solve_spd_adjugate(&reduced, &rhs, T::lit(ADJUGATE_MIN_RATIO)) {
        Some(c) => c,
        None => {
            lu_solve(reduced, rhs, T::eps() * T::lit(1000.0))
                .map_err(|s| FitError::Degenerate { ratio: s.pivot_ratio })?
                .0
        }
    };
    let mut radii = [T::zero(); K];
    for (((r, gk), b), nk) in radii.iter_mut().zip(&g).zip(&bk).zip(counts) {
        let rho = (*b - gk.dot(&c)) / *nk;
        let r2 = rho + c.norm_squared();
        if !(r2 > T::zero()) {
            return Err(FitError::Degenerate { ratio: T::zero() });
        }
        *r = r2.sqrt();
    }
    Ok((c, radii))
}

/// How much of a cost difference rounding can account for: the acceptance test of the
/// refinement (Levenberg–Marquardt takes a step that does not raise the cost).
///
/// Near the minimum on a small cap a step moves the centre mostly along the cap's axis, which
/// changes each residual by only |δc|·(1 − cos θ); in f32 that is below the rounding of the
/// residuals themselves, so a plain comparison of two computed costs rejects good
/// Gauss–Newton steps on noise. Each residual eᵢ = |qᵢ − c| − rₖ carries a rounding error
/// |ηᵢ| ≤ δ = 4ε·r (the norm's and the subtraction's, about a radius r), and the sum of N
/// squares a relative error of N·ε, so the computed cost differs from the exact one by at
/// most N·ε·S + 2δ·Σ|eᵢ| + N·δ² ≤ N·ε·S + 2δ·√(N·S) + N·δ² (Cauchy–Schwarz). A step is
/// taken when its cost exceeds the current one by no more than the two costs' bounds
/// together: within rounding it is no worse, and the Gauss–Newton direction, computed from
/// the normal equations, carries the information the costs cannot.
struct CostFloor<T> {
    points: T,
    delta_mm: T,
}

impl<T: Real> CostFloor<T> {
    fn new(points: usize, radius_mm: T) -> Self {
        Self { points: T::lit(points as f64), delta_mm: T::lit(4.0) * T::eps() * radius_mm }
    }

    /// The bound on the rounding error of a computed cost `cost_mm2` (type docs).
    fn bound(&self, cost_mm2: T) -> T {
        let n = self.points;
        let d = self.delta_mm;
        n * T::eps() * cost_mm2 + T::lit(2.0) * d * (n * cost_mm2.max(T::zero())).sqrt() + n * d * d
    }

    /// `true` when `new_mm2` is no larger than `old_mm2` within the rounding of both; false
    /// for NaN.
    fn no_worse(&self, new_mm2: T, old_mm2: T) -> bool {
        new_mm2 <= old_mm2 + self.bound(old_mm2) + self.bound(new_mm2)
    }
}

/// Fits K concentric D-spheres to `sets`, each point mapped to centred D coordinates by `map`.
pub(crate) fn fit_radial<T: Real, const D: usize, const K: usize>(
    sets: &[&[Point3<T>]; K],
    map: &impl PointMap<T, D>,
) -> Result<Radial<T, D, K>, FitError<T>> {
    let counts = sets.map(|s| T::lit(s.len() as f64));
    let total: usize = sets.iter().map(|s| s.len()).sum();
    let (mut c, mut r) = algebraic_start(sets, map, &counts)?;
    let scale = r.iter().fold(T::one(), |a, b| a.max(*b));
    let tol = T::eps().sqrt() * T::eps().sqrt().sqrt() * scale;
    let floor = CostFloor::new(total, scale);
    let mut n = normal_at(sets, map, &c, &r);
    let mut lambda = T::zero();
    let mut iterations = 0;
    let mut last_norm: Option<T> = None;
    while iterations < MAX_ITERATIONS {
        iterations += 1;
        let Some((dc, dr)) = step(&n, &counts, lambda) else {
            return Err(FitError::Degenerate { ratio: T::zero() });
        };
        let norm = (dc.norm_squared() + dr.iter().fold(T::zero(), |a, d| a + *d * *d)).sqrt();
        let c_new = c + dc;
        let mut r_new = r;
        for (rn, d) in r_new.iter_mut().zip(&dr) {
            *rn += *d;
        }
        // In the contracting phase (ρ = |δₖ|/|δₖ₋₁| < ½, undamped) the rest of the geometric
        // series this step starts, |δₖ|·ρ/(1 − ρ), bounds the distance to the minimum: when it
        // is within tolerance the step is taken without another pass over the points, and the
        // residual statistics are those of the last evaluated iterate (they differ by O(|δₖ|)).
        let predicted =
            last_norm.map(|last| norm / last).filter(|rho| *rho < T::lit(0.5)).map(|rho| norm * rho / (T::one() - rho));
        if lambda == T::zero() && predicted.is_some_and(|rest| rest <= tol) {
            c = c_new;
            r = r_new;
            break;
        }
        let n_new = normal_at(sets, map, &c_new, &r_new);
        if floor.no_worse(n_new.cost, n.cost) {
            c = c_new;
            r = r_new;
            n = n_new;
            lambda *= T::lit(0.1);
            if norm <= tol {
                break;
            }
            last_norm = Some(norm);
        } else if norm <= tol {
            // A rejected step within tolerance: the minimum is as close as the tolerance.
            break;
        } else {
            lambda = if lambda > T::zero() { lambda * T::lit(10.0) } else { T::lit(1e-3) };
        }
        if !n.cost.is_finite() {
            let rms_mm = (n.cost / T::lit(total as f64)).sqrt();
            return Err(FitError::NotConverged { iterations, residual_mm: rms_mm });
        }
    }
    let rms = (n.cost / T::lit(total as f64)).sqrt();
    if iterations >= MAX_ITERATIONS {
        return Err(FitError::NotConverged { iterations, residual_mm: rms });
    }
    let stats = FitStats { points: total, rms_mm: rms, max_mm: n.max_abs, iterations };
    Ok(Radial { centre: c, radii_mm: r, stats })
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::fit::test_caps::cap;
    use nalgebra::{Matrix3, Vector3};

    /// The Hadamard ratio of the undamped reduced system at the centre of a ±`cap_deg` cap of
    /// 48 points (the scatter of their unit normals), as `step` forms it.
    fn reduced_ratio(cap_deg: f64) -> f64 {
        let points = cap(Point3::origin(), 1.0, Vector3::new(0.2, 0.1, -1.0), cap_deg, 48);
        let (mut uu, mut g) = (Matrix3::<f64>::zeros(), Vector3::zeros());
        for u in points.iter().map(|p| p.coords) {
            uu += u * u.transpose();
            g += u;
        }
        let a = uu - g * g.transpose() / points.len() as f64;
        a.determinant() / (a[(0, 0)] * a[(1, 1)] * a[(2, 2)])
    }

    #[test]
    fn caps_down_to_ten_degrees_take_the_adjugate_solve() {
        for cap_deg in [5.0, 10.0, 20.0, 90.0] {
            std::println!("±{cap_deg}° cap: Hadamard ratio {:.1e}", reduced_ratio(cap_deg));
        }
        assert!(reduced_ratio(5.0) > 1e4 * ADJUGATE_MIN_RATIO);
    }
}
