//! The step of forward kinematics: the Newton step J·δ = g by block elimination on the strut
//! Jacobian's structure, with the pivoted LU factorisation as the general fallback, and
//! Chebyshev's second-order correction solved with the same factorisation ([`chebyshev_step`]).
//!
//! Split the six struts into two groups of three, one strut of each base-joint pair in each
//! (struts 0, 2, 4 and 1, 3, 5: on a machine whose struts all lean alike, the two struts of
//! a pair are the most nearly parallel), and the step into δ = (δt, δθ):
//!
//! ```text
//! [N₁ A₁] [δt]   [g₁]        N₁, N₂: strut directions of struts 0, 2, 4 and 1, 3, 5
//! [N₂ A₂] [δθ] = [g₂]        A₁, A₂: their moment rows (R·pᵢ) × nᵢ
//! ```
//!
//! Forward kinematics hands over the rows scaled by the strut lengths (nᵢ·lᵢ = vᵢ, the
//! gradient of ½lᵢ²), which need no division to form; row scaling leaves the solution as it
//! is. N₁'s inverse is its adjugate (columns n₁×n₂, n₂×n₀, n₀×n₁) over det N₁, and for unit
//! rows |det N₁| ≤ 1 is the volume the three directions span: a direct measure of how well
//! they fix a translation (for the length-scaled rows forward kinematics compares it with
//! the threshold times L₀·L₂·L₄, the commanded lengths standing in for the iterate's). Eliminating δt leaves the 3×3 Schur complement S = A₂ − N₂N₁⁻¹A₁ for δθ,
//! solved the same way. That is about 340 flops, the conditioning tests included, with two
//! divisions and no data-dependent branching, against the pivoted LU's row searches and
//! exchanges: block LU without pivoting, which is as accurate as the pivoted one as long as
//! both blocks are well conditioned (Higham, *Accuracy and Stability of Numerical
//! Algorithms*, 2nd ed., §13.1).
//! So the blocks are accepted only when three measures are all at least
//! [`BLOCK_VOLUME_MIN`]: |det N₁| of the unit directions; for each row sⱼ of S, max|sⱼ| over
//! max|aⱼ| + Σₖ |Pⱼₖ|·max|aₖ| (how much of the magnitudes it was formed from survives the
//! subtraction, so cancellation cannot pass off rounding as a row); and S's Hadamard ratio
//! |det S| / (|s₀|·|s₁|·|s₂|) — the last two are unchanged by row scaling. Any other system
//! goes to [`Lu6`] on the unit rows, which also decides (by its pivot ratio) whether the
//! Jacobian is too close to singular to step at all.

use nalgebra::Vector3;

use super::jacobian::StrutGeometry;
use crate::linalg::{Lu6, Singular};
use crate::real::Real;

/// Smallest value of each acceptance measure of the block elimination (module docs). At
/// 0.05 no more than about 1.3 of the 16 digits are lost to either block or to the
/// subtraction forming S, far below what Newton's quadratic convergence can notice; over the
/// nominal machine's workspace the measures stay well above it
/// (`block_volumes_over_the_workspace`).
pub(crate) const BLOCK_VOLUME_MIN: f64 = 0.05;

/// What a step is judged against, prepared once per solve.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StepLimits<T> {
    /// Smallest accepted |det| of the top block of the length-scaled rows
    /// ([`BLOCK_VOLUME_MIN`] times the product of struts 0, 2 and 4's lengths).
    pub(crate) det_min: T,
    /// A second-order term c(δ) with |c| below this (mm²) already leaves the Newton step
    /// within the convergence tolerance, so Chebyshev's correction is not computed.
    pub(crate) negligible_mm2: T,
    /// Smallest accepted pivot ratio of the pivoted-LU fallback.
    pub(crate) min_pivot_ratio: T,
}

/// A step and the determinant of the Jacobian it was solved with.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ChebyshevStep<T> {
    /// δ = (δt mm, δθ rad).
    pub(crate) delta: [T; 6],
    /// det of the length-scaled rows (vᵢᵀ, ((R·pᵢ) × vᵢ)ᵀ) in strut order, mm⁹: its sign is
    /// the unit Jacobian's, which tells the side of the singular surfaces the iterate is on.
    pub(crate) determinant: T,
}

/// The step of the half squared strut lengths h (mm²) from the rows
/// (vᵢᵀ, ((R·pᵢ) × vᵢ)ᵀ) — the strut Jacobian's ([`super::StrutJacobian`]) scaled by the
/// strut lengths, formed without a square root or a division — and g = −h.
///
/// The Newton step δ solves rows·δ = g. The half squared lengths are exactly quadratic in the
/// translation and, with the rotation's second-order term, hᵢ(x ⊕ δ) = hᵢ + rowᵢ·δ + cᵢ(δ) +
/// O(|δ|³) ([`StrutGeometry::second_order`]), so Chebyshev's method — δ − J⁻¹c(δ), one more
/// solve with the same factorisation — converges with order three: 2 steps from 1 mm /
/// 0.01 rad where Newton needs 3. The correction is applied when |c| is at most half of |g|
/// (the Taylor model holds) and above `negligible_mm2` (otherwise the Newton step already
/// lands within tolerance); the pivoted-LU fallback takes plain Newton steps on the unit
/// rows, so that its pivot ratio keeps its meaning.
///
/// # Errors
/// [`Singular`] when the block elimination does not apply and the pivoted LU finds the
/// pivot ratio below `limits.min_pivot_ratio`.
pub(crate) fn chebyshev_step<T: Real>(
    geometry: &StrutGeometry<T>,
    g: &[T; 6],
    limits: &StepLimits<T>,
) -> Result<ChebyshevStep<T>, Singular<T>> {
    let factors = Factorisation::new(geometry, limits)?;
    let determinant = factors.determinant();
    let step = factors.solve(g);
    if let Factorisation::UnitRows { .. } = factors {
        return Ok(ChebyshevStep { delta: step, determinant });
    }
    let c = geometry.second_order(&step);
    let squared = |v: &[T; 6]| v.iter().fold(T::zero(), |a, x| a + *x * *x);
    let c2 = squared(&c);
    if !(c2 <= T::lit(0.25) * squared(g)) || c2 <= limits.negligible_mm2 * limits.negligible_mm2 {
        return Ok(ChebyshevStep { delta: step, determinant });
    }
    let correction = factors.solve(&c.map(|ci| -ci));
    let mut out = step;
    for (o, d) in out.iter_mut().zip(&correction) {
        *o += *d;
    }
    Ok(ChebyshevStep { delta: out, determinant })
}

/// The determinant of the length-scaled rows at `geometry` (as [`ChebyshevStep::determinant`])
/// by the same factorisation a step would use, without solving.
///
/// # Errors
/// [`Singular`] as [`chebyshev_step`].
pub(crate) fn jacobian_determinant<T: Real>(
    geometry: &StrutGeometry<T>,
    limits: &StepLimits<T>,
) -> Result<T, Singular<T>> {
    Factorisation::new(geometry, limits).map(|f| f.determinant())
}

/// A factorised Jacobian of the length-scaled rows: the block elimination where it applies,
/// else the pivoted LU of the unit rows with the strut lengths that scale them. Kept between
/// servo ticks by [`super::PoseTracker`], which solves chord steps with it.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Factorisation<T> {
    /// The block elimination (module docs).
    Block(BlockFactors<T>),
    /// The pivoted LU of the unit rows.
    UnitRows {
        /// The factorisation.
        lu: Lu6<T>,
        /// The strut lengths the rows were divided by, mm.
        lengths_mm: [T; 6],
    },
}

impl<T: Real> Factorisation<T> {
    /// Factorises the Jacobian at `geometry`.
    ///
    /// # Errors
    /// [`Singular`] when the block elimination does not apply and the pivoted LU finds the
    /// pivot ratio below `limits.min_pivot_ratio`.
    pub(crate) fn new(geometry: &StrutGeometry<T>, limits: &StepLimits<T>) -> Result<Self, Singular<T>> {
        if let Some(blocks) =
            BlockFactors::new(&geometry.length_scaled_rows(), T::lit(BLOCK_VOLUME_MIN), limits.det_min)
        {
            return Ok(Self::Block(blocks));
        }
        let lengths_mm = geometry.lengths_mm();
        let rows = geometry.jacobian_rows_with(&lengths_mm);
        Lu6::factor(&rows, limits.min_pivot_ratio).map(|lu| Self::UnitRows { lu, lengths_mm })
    }

    /// The determinant of the length-scaled rows (vᵢᵀ, ((R·pᵢ) × vᵢ)ᵀ) in strut order, mm⁹.
    pub(crate) fn determinant(&self) -> T {
        match self {
            Self::Block(b) => b.determinant(),
            Self::UnitRows { lu, lengths_mm } => lu.determinant() * lengths_mm.iter().fold(T::one(), |a, l| a * *l),
        }
    }

    /// δ solving rows·δ = g for the length-scaled rows.
    pub(crate) fn solve(&self, g: &[T; 6]) -> [T; 6] {
        match self {
            Self::Block(b) => b.solve(g),
            Self::UnitRows { lu, lengths_mm } => {
                let mut unit_g = *g;
                for (gi, l) in unit_g.iter_mut().zip(lengths_mm) {
                    *gi /= *l;
                }
                lu.solve(&unit_g)
            }
        }
    }
}

fn split<T: Real>(row: &[T; 6]) -> (Vector3<T>, Vector3<T>) {
    let [a, b, c, d, e, f] = *row;
    (Vector3::new(a, b, c), Vector3::new(d, e, f))
}

/// max(|v.x|, |v.y|, |v.z|); a NaN component may be passed over, which the determinant
/// tests that follow catch.
#[inline(always)]
fn largest_abs<T: Real>(v: &Vector3<T>) -> T {
    let larger = |a: T, b: T| if a > b { a } else { b };
    larger(larger(v.x.abs(), v.y.abs()), v.z.abs())
}

/// The block elimination of one Jacobian (module docs): what a solve needs of N₁⁻¹, P and S⁻¹.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BlockFactors<T> {
    /// Columns of det N₁ · N₁⁻¹.
    adj_n: [Vector3<T>; 3],
    inv_det_n: T,
    /// Rows of P = N₂·N₁⁻¹.
    p: [Vector3<T>; 3],
    /// Columns of det S · S⁻¹.
    adj_s: [Vector3<T>; 3],
    inv_det_s: T,
    /// A₁'s rows (moment rows of struts 0, 2, 4).
    a_top: [Vector3<T>; 3],
    /// −det N₁ · det S: the determinant of the rows in strut order.
    determinant: T,
}

impl<T: Real> BlockFactors<T> {
    /// The block elimination, or `None` when an acceptance measure is below `volume_min` (or
    /// not finite); |det N₁| is compared with `det_min`, which is `volume_min` for unit
    /// directions and `volume_min`·l₀·l₂·l₄ for length-scaled rows.
    fn new(rows: &[[T; 6]; 6], volume_min: T, det_min: T) -> Option<Self> {
        // Struts 0, 2, 4 (one of each base pair) first: their directions span the most volume.
        let [r0, r3, r1, r4, r2, r5] = rows;
        let ((n0, m0), (n1, m1), (n2, m2)) = (split(r0), split(r1), split(r2));
        let ((n3, m3), (n4, m4), (n5, m5)) = (split(r3), split(r4), split(r5));

        // N₁⁻¹ = [c₀ c₁ c₂] / det N₁.
        let (c0, c1, c2) = (n1.cross(&n2), n2.cross(&n0), n0.cross(&n1));
        let det_n = n0.dot(&c0);
        if !(det_n.abs() >= det_min) {
            return None;
        }
        let inv_det_n = T::one() / det_n;
        // Row j of P = N₂·N₁⁻¹, then S = A₂ − P·A₁.
        let p_row = |n: &Vector3<T>| Vector3::new(n.dot(&c0), n.dot(&c1), n.dot(&c2)) * inv_det_n;
        let (p3, p4, p5) = (p_row(&n3), p_row(&n4), p_row(&n5));
        let s_row = |m: &Vector3<T>, p: &Vector3<T>| m - m0 * p.x - m1 * p.y - m2 * p.z;
        let (s0, s1, s2) = (s_row(&m3, &p3), s_row(&m4, &p4), s_row(&m5, &p5));
        // Cancellation: each row of S must keep a fraction of the magnitudes it was formed from.
        let (a0, a1, a2) = (largest_abs(&m0), largest_abs(&m1), largest_abs(&m2));
        let kept = |s: &Vector3<T>, m: &Vector3<T>, p: &Vector3<T>| {
            largest_abs(s) >= volume_min * (largest_abs(m) + p.x.abs() * a0 + p.y.abs() * a1 + p.z.abs() * a2)
        };
        if !(kept(&s0, &m3, &p3) && kept(&s1, &m4, &p4) && kept(&s2, &m5, &p5)) {
            return None;
        }
        let (d0, d1, d2) = (s1.cross(&s2), s2.cross(&s0), s0.cross(&s1));
        let det_s = s0.dot(&d0);
        let rows_s = s0.norm_squared() * s1.norm_squared() * s2.norm_squared();
        if !(det_s * det_s >= volume_min * volume_min * rows_s) {
            return None;
        }
        Some(Self {
            adj_n: [c0, c1, c2],
            inv_det_n,
            p: [p3, p4, p5],
            adj_s: [d0, d1, d2],
            inv_det_s: T::one() / det_s,
            a_top: [m0, m1, m2],
            determinant: -(det_n * det_s),
        })
    }

    /// The determinant of the rows in strut order: det N₁ · det S, negated because the
    /// blocks take the rows in the order 0, 2, 4, 1, 3, 5 (an odd permutation: three
    /// inversions).
    fn determinant(&self) -> T {
        self.determinant
    }

    /// δ = (δt, δθ) with h = g₂ − P·g₁, δθ = S⁻¹h, δt = N₁⁻¹(g₁ − A₁·δθ).
    fn solve(&self, g: &[T; 6]) -> [T; 6] {
        let [g0, g3, g1, g4, g2, g5] = *g;
        let [c0, c1, c2] = &self.adj_n;
        let [p3, p4, p5] = &self.p;
        let [d0, d1, d2] = &self.adj_s;
        let [m0, m1, m2] = &self.a_top;
        let g_top = Vector3::new(g0, g1, g2);
        let h = Vector3::new(g3 - p3.dot(&g_top), g4 - p4.dot(&g_top), g5 - p5.dot(&g_top));
        let dtheta = (d0 * h.x + d1 * h.y + d2 * h.z) * self.inv_det_s;
        let w = Vector3::new(g0 - m0.dot(&dtheta), g1 - m1.dot(&dtheta), g2 - m2.dot(&dtheta));
        let dt = (c0 * w.x + c1 * w.y + c2 * w.z) * self.inv_det_n;
        [dt.x, dt.y, dt.z, dtheta.x, dtheta.y, dtheta.z]
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::kinematics::jacobian::StrutGeometry;
    use crate::nominal::{self, WORKSPACE};
    use crate::pose::Pose;
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    fn rows_at(pose: &Pose<f64>) -> [[f64; 6]; 6] {
        let hex = nominal::hexapod::<f64>();
        StrutGeometry::new(&hex, pose).jacobian_rows()
    }

    /// The smallest acceptance measure: the largest `volume_min` the block elimination still
    /// accepts, found by bisection.
    fn block_volume(rows: &[[f64; 6]; 6]) -> f64 {
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if BlockFactors::new(rows, mid, mid).is_some() { lo = mid } else { hi = mid }
        }
        lo
    }

    #[test]
    fn block_volumes_over_the_workspace() {
        let mut rng = Pcg64::seed_from_u64(21);
        let worst =
            (0..5_000).map(|_| block_volume(&rows_at(&WORKSPACE.random_pose::<f64>(&mut rng)))).fold(1.0, f64::min);
        std::println!("smallest block volume over the workspace: {worst:.3}");
        assert!(worst > 0.3, "{worst}");
    }

    #[test]
    fn lu_pivot_ratios_over_the_workspace() {
        let mut rng = Pcg64::seed_from_u64(24);
        let worst = (0..5_000)
            .map(|_| Lu6::factor(&rows_at(&WORKSPACE.random_pose::<f64>(&mut rng)), 0.0).unwrap().pivot_ratio())
            .fold(1.0, f64::min);
        std::println!("smallest pivot ratio of the unit-row Jacobian over the workspace: {worst:.2e}");
        assert!(worst > 1e-4, "{worst}");
    }

    #[test]
    fn block_elimination_agrees_with_pivoted_lu() {
        let mut rng = Pcg64::seed_from_u64(22);
        let mut worst = 0.0_f64;
        for _ in 0..2_000 {
            let rows = rows_at(&WORKSPACE.random_pose::<f64>(&mut rng));
            let g = [0.3, -1.2, 0.7, 2.0, -0.4, 0.9];
            let block = BlockFactors::new(&rows, BLOCK_VOLUME_MIN, BLOCK_VOLUME_MIN).unwrap().solve(&g);
            let lu = Lu6::factor(&rows, 1e-12).unwrap().solve(&g);
            let scale = lu.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            worst = worst.max(block.iter().zip(&lu).fold(0.0_f64, |a, (b, l)| a.max((b - l).abs())) / scale);
        }
        std::println!("block elimination vs pivoted LU: {worst:e} relative");
        assert!(worst < 1e-13, "{worst}");
    }

    #[test]
    fn length_scaled_rows_give_the_unit_rows_step() {
        let hex = nominal::hexapod::<f64>();
        let mut rng = Pcg64::seed_from_u64(23);
        for _ in 0..200 {
            let geometry = StrutGeometry::new(&hex, &WORKSPACE.random_pose::<f64>(&mut rng));
            let g = [0.3, -1.2, 0.7, 2.0, -0.4, 0.9];
            let l = geometry.lengths_mm();
            let scaled_g: [f64; 6] = core::array::from_fn(|i| g[i] * l[i]);
            let det_min = BLOCK_VOLUME_MIN * l[0] * l[2] * l[4];
            let blocks = BlockFactors::new(&geometry.length_scaled_rows(), BLOCK_VOLUME_MIN, det_min).unwrap();
            let scaled = blocks.solve(&scaled_g);
            let unit = Lu6::factor(&geometry.jacobian_rows(), 1e-12).unwrap().solve(&g);
            for (a, b) in scaled.iter().zip(&unit) {
                assert!((a - b).abs() <= 1e-13 * (1.0 + b.abs()), "{a} vs {b}");
            }
        }
    }

    #[test]
    fn second_order_term_leaves_a_third_order_remainder() {
        let hex = nominal::hexapod::<f64>();
        let pose = WORKSPACE.random_pose::<f64>(&mut Pcg64::seed_from_u64(25));
        let geometry = StrutGeometry::new(&hex, &pose);
        for scale in [1.0, 0.1] {
            let step = [0.8 * scale, -0.5 * scale, 0.6 * scale, 0.006 * scale, 0.005 * scale, -0.004 * scale];
            let moved = pose
                .displaced_cayley(&Vector3::new(step[0], step[1], step[2]), &Vector3::new(step[3], step[4], step[5]));
            let after = StrutGeometry::new(&hex, &moved);
            let c = geometry.second_order(&step);
            for (i, row) in geometry.length_scaled_rows().iter().enumerate() {
                let linear: f64 = row.iter().zip(&step).map(|(a, d)| a * d).sum();
                let exact = 0.5 * (after.squared_lengths_mm2[i] - geometry.squared_lengths_mm2[i]);
                let remainder = (exact - linear - c[i]).abs();
                // Third order: |δ|³·(arm ≈ 350 mm) at most, against c itself of order |δ|².
                assert!(
                    remainder < 1.0 * scale.powi(3),
                    "scale {scale}, strut {i}: remainder {remainder:e}, c {:e}",
                    c[i]
                );
                assert!(c[i].abs() > 100.0 * remainder, "strut {i}: c {:e} vs remainder {remainder:e}", c[i]);
            }
        }
    }

    #[test]
    fn poorly_conditioned_blocks_fall_back_to_the_pivoted_lu() {
        // Struts 0–2 nearly parallel: N₁ has almost no volume, but the whole system is fine
        // because struts 3–5 fix the remaining directions.
        let rows = [
            [1.0, 0.0, 0.0, 0.0, 1.0, 0.0],
            [0.999, 0.0447, 0.0, 0.0, 0.0, 1.0],
            [0.999, 0.0, 0.0447, 1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, 0.0, 2.0],
            [0.0, 0.0, 1.0, 3.0, 0.0, 0.0],
            [0.0, 0.6, 0.8, 0.0, 1.0, 1.0],
        ];
        let g = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        assert!(BlockFactors::new(&rows, BLOCK_VOLUME_MIN, BLOCK_VOLUME_MIN).is_none());
        // What `chebyshev_step` then does: the pivoted LU of the rows.
        let step = Lu6::factor(&rows, 1e-12).unwrap().solve(&g);
        for (row, gi) in rows.iter().zip(g) {
            let lhs: f64 = row.iter().zip(&step).map(|(a, x)| a * x).sum();
            assert!((lhs - gi).abs() < 1e-10, "{lhs} vs {gi}");
        }
    }

    #[test]
    fn singular_jacobian_is_refused_by_either_path() {
        let mut rows = rows_at(&nominal::home_pose());
        rows[4] = rows[3];
        assert!(BlockFactors::new(&rows, BLOCK_VOLUME_MIN, BLOCK_VOLUME_MIN).is_none());
        let err = Lu6::factor(&rows, 1e-10).unwrap_err();
        assert!(err.pivot_ratio < 1e-10, "{err:?}");
        rows[4] = [f64::NAN; 6];
        assert!(BlockFactors::new(&rows, BLOCK_VOLUME_MIN, BLOCK_VOLUME_MIN).is_none());
        assert!(Lu6::factor(&rows, 1e-10).is_err());
    }
}
