//! The per-point sums of the radial fits ([`super::radial`]), two points side by side.
//!
//! Every pass of a fit over its points forms the same few sums. Here each point is added into
//! one of two lanes of partial sums, the points of a pair into lanes 0 and 1 by the same
//! operations, so that the compiler evaluates a pair with two-wide vector instructions; the
//! lanes are added once per set at the end. The symmetric matrices are summed on and above
//! the diagonal only and mirrored once. The sums are mathematically those of one point at a
//! time; only their rounding (the order of the additions) differs.
//!
//! Indices are loop counters bounded by the const dimension D or by [`LANES`], the sizes of
//! the fixed arrays they index, so no index is ever out of bounds (the `no-panic-check` link
//! check proves the optimiser sees that too, docs/NO_STD.md).
#![allow(clippy::indexing_slicing)]

use nalgebra::{Point3, SMatrix, SVector};

use super::radial::PointMap;
use crate::real::Real;

/// Points evaluated side by side.
const LANES: usize = 2;

/// The residual sums of one point set at a centre c and radius r: with dᵢ = qᵢ − c, the unit
/// normal uᵢ = dᵢ/|dᵢ| (0 where dᵢ = 0) and the residual eᵢ = |dᵢ| − r, mm.
pub(super) struct ResidualSums<T, const D: usize> {
    /// Σ uᵢuᵢᵀ (dimensionless).
    pub uu: SMatrix<T, D, D>,
    /// Σ uᵢ (dimensionless).
    pub g: SVector<T, D>,
    /// Σ uᵢeᵢ, mm.
    pub ue: SVector<T, D>,
    /// Σ eᵢ, mm.
    pub e_sum: T,
    /// Σ eᵢ², mm².
    pub cost: T,
    /// max |eᵢ|, mm.
    pub max_abs: T,
}

/// The partial sums of [`ResidualSums`], one per lane (upper triangle of `uu` only).
struct ResidualLanes<T, const D: usize> {
    uu: [[[T; LANES]; D]; D],
    g: [[T; LANES]; D],
    ue: [[T; LANES]; D],
    e_sum: [T; LANES],
    cost: [T; LANES],
    max_abs: [T; LANES],
}

impl<T: Real, const D: usize> ResidualLanes<T, D> {
    /// Adds L ≤ [`LANES`] points at `d` = q − c (mm, component i of point l at `d[i][l]`) for
    /// radius `r` (mm), point l into lane l.
    #[inline(always)]
    fn add<const L: usize>(&mut self, d: &[[T; L]; D], r: T) {
        let mut dist2 = [T::zero(); L];
        for i in 0..D {
            for l in 0..L {
                dist2[l] += d[i][l] * d[i][l];
            }
        }
        let mut inv = [T::zero(); L];
        let mut e = [T::zero(); L];
        for l in 0..L {
            let dist = dist2[l].sqrt();
            inv[l] = if dist > T::zero() { T::one() / dist } else { T::zero() };
            e[l] = dist - r;
        }
        let mut u = [[T::zero(); L]; D];
        for i in 0..D {
            for l in 0..L {
                u[i][l] = d[i][l] * inv[l];
            }
        }
        for l in 0..L {
            for i in 0..D {
                for j in i..D {
                    self.uu[i][j][l] += u[i][l] * u[j][l];
                }
                self.g[i][l] += u[i][l];
                self.ue[i][l] += u[i][l] * e[l];
            }
            self.e_sum[l] += e[l];
            self.cost[l] += e[l] * e[l];
            let abs = e[l].abs();
            self.max_abs[l] = if abs > self.max_abs[l] { abs } else { self.max_abs[l] };
        }
    }
}

/// Component i of point l of `points` (L of them) mapped by `map` at `[i][l]`.
#[inline(always)]
fn transposed<T: Real, const D: usize, const L: usize>(points: &[Point3<T>], map: &impl PointMap<T, D>) -> [[T; L]; D] {
    let mut d = [[T::zero(); L]; D];
    for (l, p) in points.iter().take(L).enumerate() {
        let q = map.map(p);
        for i in 0..D {
            d[i][l] = q[i];
        }
    }
    d
}

/// [`ResidualSums`] of `set` mapped by `map` (already shifted to the centre) for radius `r`.
pub(super) fn residual_sums<T: Real, const D: usize>(
    set: &[Point3<T>],
    map: &impl PointMap<T, D>,
    r: T,
) -> ResidualSums<T, D> {
    let zero = [T::zero(); LANES];
    let mut lanes =
        ResidualLanes { uu: [[zero; D]; D], g: [zero; D], ue: [zero; D], e_sum: zero, cost: zero, max_abs: zero };
    let mut pairs = set.chunks_exact(LANES);
    for pair in &mut pairs {
        lanes.add::<LANES>(&transposed(pair, map), r);
    }
    let rest = pairs.remainder();
    if !rest.is_empty() {
        lanes.add::<1>(&transposed(rest, map), r);
    }
    let sum = |v: &[T; LANES]| v[0] + v[1];
    let mut uu = SMatrix::<T, D, D>::zeros();
    for i in 0..D {
        for j in i..D {
            let s = sum(&lanes.uu[i][j]);
            uu[(i, j)] = s;
            uu[(j, i)] = s;
        }
    }
    ResidualSums {
        uu,
        g: SVector::from_fn(|i, _| sum(&lanes.g[i])),
        ue: SVector::from_fn(|i, _| sum(&lanes.ue[i])),
        e_sum: sum(&lanes.e_sum),
        cost: sum(&lanes.cost),
        max_abs: lanes.max_abs[0].max(lanes.max_abs[1]),
    }
}

/// The algebraic (Kåsa) sums of one point set: Σ qqᵀ (mm²), Σ q|q|² (mm³), Σ q (mm) and
/// Σ |q|² (mm²) of the mapped points q.
pub(super) struct AlgebraicSums<T, const D: usize> {
    /// Σ qᵢqᵢᵀ, mm².
    pub qq: SMatrix<T, D, D>,
    /// Σ qᵢ|qᵢ|², mm³.
    pub q_q2: SVector<T, D>,
    /// Σ qᵢ, mm.
    pub q: SVector<T, D>,
    /// Σ |qᵢ|², mm².
    pub q2: T,
}

/// The partial sums of [`AlgebraicSums`], one per lane (upper triangle of `qq` only).
struct AlgebraicLanes<T, const D: usize> {
    qq: [[[T; LANES]; D]; D],
    q_q2: [[T; LANES]; D],
    q: [[T; LANES]; D],
    q2: [T; LANES],
}

impl<T: Real, const D: usize> AlgebraicLanes<T, D> {
    /// Adds L ≤ [`LANES`] mapped points `q` (mm, component i of point l at `q[i][l]`), point l
    /// into lane l.
    #[inline(always)]
    fn add<const L: usize>(&mut self, q: &[[T; L]; D]) {
        let mut q2 = [T::zero(); L];
        for i in 0..D {
            for l in 0..L {
                q2[l] += q[i][l] * q[i][l];
            }
        }
        for i in 0..D {
            for j in i..D {
                for l in 0..L {
                    self.qq[i][j][l] += q[i][l] * q[j][l];
                }
            }
            for l in 0..L {
                self.q_q2[i][l] += q[i][l] * q2[l];
                self.q[i][l] += q[i][l];
            }
        }
        for l in 0..L {
            self.q2[l] += q2[l];
        }
    }
}

/// [`AlgebraicSums`] of `set` mapped by `map`.
pub(super) fn algebraic_sums<T: Real, const D: usize>(
    set: &[Point3<T>],
    map: &impl PointMap<T, D>,
) -> AlgebraicSums<T, D> {
    let zero = [T::zero(); LANES];
    let mut lanes = AlgebraicLanes { qq: [[zero; D]; D], q_q2: [zero; D], q: [zero; D], q2: zero };
    let mut pairs = set.chunks_exact(LANES);
    for pair in &mut pairs {
        lanes.add::<LANES>(&transposed(pair, map));
    }
    let rest = pairs.remainder();
    if !rest.is_empty() {
        lanes.add::<1>(&transposed(rest, map));
    }
    let sum = |v: &[T; LANES]| v[0] + v[1];
    let mut qq = SMatrix::<T, D, D>::zeros();
    for i in 0..D {
        for j in i..D {
            let s = sum(&lanes.qq[i][j]);
            qq[(i, j)] = s;
            qq[(j, i)] = s;
        }
    }
    AlgebraicSums {
        qq,
        q_q2: SVector::from_fn(|i, _| sum(&lanes.q_q2[i])),
        q: SVector::from_fn(|i, _| sum(&lanes.q[i])),
        q2: sum(&lanes.q2),
    }
}
