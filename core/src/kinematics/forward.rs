//! Forward kinematics: six strut lengths → pose, by Chebyshev's method on the rotation group.
//!
//! The iteration runs on the half squared strut lengths hᵢ(x) = (lᵢ(x)² − Lᵢ²)/2, which have
//! the same zero as the lengths but need no square root: their gradient rows
//! (vᵢᵀ, ((R·pᵢ) × vᵢ)ᵀ) are the analytic [`super::StrutJacobian`]'s rows times lᵢ, and they
//! are exactly quadratic in the translation. Each step ([`super::chebyshev_step`]) solves those
//! rows·δ = −h by block elimination on the Jacobian's structure (pivoted LU where that does
//! not apply) and adds Chebyshev's correction for the exact second-order term, with the same
//! factorisation: convergence of order three, 2 steps from 1 mm / 0.01 rad and 1 from 1 µm.
//! The pose moves by x ⊕ δ: the translation adds, the rotation is multiplied by the Cayley
//! rotation of δθ, which agrees with exp(δθ) to second order and needs no sine or cosine.
//! Because the update lives on the rotation group instead of on roll/pitch/yaw angles, the
//! Jacobian is exact at every orientation and convergence keeps its order at any yaw or pitch
//! (genhexkins, which adds the angular step to the Euler angles, is only linear away from
//! zero yaw and pitch and fails at |yaw| ≥ 60°). A backtracking line search on |h| keeps a
//! long first step from overshooting. The strut vectors of each iterate are computed once and
//! give the residual, the convergence test, the Jacobian and the assembly-mode test; the
//! converged pose's exact length residual is computed once, at the end.
//!
//! The solver also refuses what genhexkins accepts: a singular Jacobian is an error carrying
//! its pivot ratio, never a NaN pose; the mirror assembly (platform above the base joints) is
//! an error; when the solve fails, strut lengths that violate the rigid-body triangle
//! inequalities are reported as unreachable. Tolerances are relative to the longest strut, so
//! the solver behaves the same in millimetres and inches.

use core::fmt;

use nalgebra::Vector3;

use super::chebyshev_step::{BLOCK_VOLUME_MIN, StepLimits, chebyshev_step, jacobian_determinant};
use super::jacobian::StrutGeometry;
use crate::hexapod::{Hexapod, STRUTS};
use crate::pose::Pose;
use crate::real::Real;

/// Why forward kinematics failed.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum FkError<T> {
    /// A strut length or the warm start is NaN or infinite.
    NonFinite,
    /// A strut length is zero or negative.
    NonPositiveLength {
        /// The first such strut (0–5).
        strut: usize,
    },
    /// The iteration cap was reached before the residual met the tolerance.
    NotConverged {
        /// Iterations made.
        iterations: u32,
        /// Largest strut-length residual at the last iterate, mm.
        residual_mm: T,
    },
    /// The Jacobian is singular or too ill-conditioned at an iterate.
    Singular {
        /// Iterations made before the singular iterate.
        iterations: u32,
        /// Smallest over largest LU pivot (≈ 1 / condition number).
        pivot_ratio: T,
    },
    /// No pose realises these lengths: struts `strut` and `other` violate the triangle
    /// inequality |Lᵢ − Lⱼ| ≤ |bᵢ − bⱼ| + |pᵢ − pⱼ|.
    Unreachable {
        /// First strut of the violated pair (0–5).
        strut: usize,
        /// Second strut of the pair (0–5).
        other: usize,
        /// By how much the inequality is violated, mm.
        excess_mm: T,
    },
    /// No step (nor any of its halves down to 1/1024) reduced the residual: the iteration
    /// stalled away from a solution, usually because none exists near the warm start.
    Stalled {
        /// Iterations made.
        iterations: u32,
        /// Largest strut-length residual where it stalled, mm.
        residual_mm: T,
    },
    /// The solution is the machine's mirror assembly: the platform on the other side of the
    /// base joints than [`Hexapod::assembly`] says.
    MirrorAssembly,
    /// The solution lies on the other side of a singular surface than the warm start (the
    /// Jacobian's determinant has the other sign): another branch of the kinematics, which
    /// the machine cannot have reached without passing through a singularity. Never taken as
    /// the machine's pose.
    BranchChange {
        /// Iterations made.
        iterations: u32,
        /// Hadamard ratio of the Jacobian at the solution ([`Conditioning`]).
        hadamard_ratio: T,
    },
    /// The solution's Jacobian is too close to singular ([`FkOptions::min_hadamard_ratio`]):
    /// another solution may lie within reach of the warm start, and a small length error
    /// moves the pose by much more.
    IllConditioned {
        /// Hadamard ratio of the Jacobian at the solution ([`Conditioning`]).
        hadamard_ratio: T,
    },
}

impl<T: fmt::Display> fmt::Display for FkError<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite => write!(f, "strut length or warm start is not finite"),
            Self::NonPositiveLength { strut } => write!(f, "strut {strut} length is not positive"),
            Self::NotConverged { iterations, residual_mm } => {
                write!(f, "forward kinematics did not converge in {iterations} iterations (residual {residual_mm} mm)")
            }
            Self::Singular { iterations, pivot_ratio } => {
                write!(f, "singular strut Jacobian after {iterations} iterations (pivot ratio {pivot_ratio})")
            }
            Self::Unreachable { strut, other, excess_mm } => {
                write!(
                    f,
                    "no pose realises these strut lengths (struts {strut} and {other} differ by {excess_mm} mm more than their joints allow)"
                )
            }
            Self::Stalled { iterations, residual_mm } => {
                write!(f, "forward kinematics stalled after {iterations} iterations (residual {residual_mm} mm)")
            }
            Self::MirrorAssembly => write!(f, "solution is the machine's mirror assembly"),
            Self::BranchChange { iterations, hadamard_ratio } => write!(
                f,
                "solution after {iterations} iterations is on another branch than the warm start (Hadamard ratio {hadamard_ratio})"
            ),
            Self::IllConditioned { hadamard_ratio } => {
                write!(f, "solution is near a singular configuration (Hadamard ratio {hadamard_ratio})")
            }
        }
    }
}

impl<T: fmt::Debug + fmt::Display> core::error::Error for FkError<T> {}

/// Stopping rules for [`forward_with`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FkOptions<T> {
    /// Residual tolerance relative to the longest commanded strut: converged when every
    /// |lᵢ(x) − Lᵢ| ≤ `relative_tolerance` × max Lᵢ. Unit-free.
    pub relative_tolerance: T,
    /// Iteration cap (steps).
    pub max_iterations: u32,
    /// Smallest accepted LU pivot ratio of the Jacobian (≈ 1 / condition number). It is
    /// checked on the steps the pivoted LU takes; steps the block elimination takes pass its
    /// own fixed conditioning tests instead and are not compared with this bound. With the
    /// default the difference never shows, because the block tests accept only Jacobians far
    /// from it (over the nominal workspace the pivot ratio is at least 6.9e-4,
    /// `lu_pivot_ratios_over_the_workspace`); a bound raised above what they guarantee is
    /// enforced on LU steps only.
    pub min_pivot_ratio: T,
    /// Smallest accepted Hadamard ratio of the Jacobian at the solution ([`Conditioning`]);
    /// below it the solution is refused as [`FkError::IllConditioned`]. Unit-free.
    pub min_hadamard_ratio: T,
}

impl<T: Real> Default for FkOptions<T> {
    /// Relative tolerance 8 ε (f64: 1.8e-15, ≈ 2.7e-12 mm on a 1.5 m strut; f32: 9.5e-7,
    /// ≈ 1.4e-3 mm), 20 iterations, smallest pivot ratio √ε / 100 (f64: 1.5e-10; f32:
    /// 3.5e-6). The Jacobian's rotation columns are in mm/rad, so a well-conditioned
    /// machine has pivot ratios of the order of 1/(platform radius in mm), not 1. Smallest
    /// Hadamard ratio [`DEFAULT_MIN_HADAMARD_RATIO`].
    fn default() -> Self {
        Self {
            relative_tolerance: T::eps() * T::lit(8.0),
            max_iterations: 20,
            min_pivot_ratio: T::eps().sqrt() * T::lit(0.01),
            min_hadamard_ratio: T::lit(DEFAULT_MIN_HADAMARD_RATIO),
        }
    }
}

/// The default smallest Hadamard ratio of the Jacobian at an accepted solution
/// ([`FkOptions::min_hadamard_ratio`]), chosen from measurements (`docs/ACCURACY.md`): over
/// the built-in machine's documented workspace the ratio is at least 0.142, over the
/// genhexkins-style test machine's at least 0.662, and every other exact solution that forward
/// kinematics found near the genhexkins-style machine's yaw-90° singular surface from a start
/// 1 mm / 0.01 rad away had a ratio below 0.005. It refuses poses within about 0.8° of that
/// surface, and the built-in machine at yaw 90° (ratio 6e-4).
pub const DEFAULT_MIN_HADAMARD_RATIO: f64 = 0.01;

/// How well the solution's strut lengths determine the pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conditioning<T> {
    /// Hadamard ratio |det J'| / Π |rowᵢ'| ∈ [0, 1] of the unit-free Jacobian J' (rotation
    /// about the platform joints' centroid, rotation columns scaled by the joints' RMS
    /// radius about it): 0 at a singular configuration, 1 for orthogonal rows. Bounds the
    /// condition number: κ(J') ≤ 216 / ratio.
    pub hadamard_ratio: T,
    /// `true` when the Jacobian's determinant is positive: which side of the singular
    /// surfaces the solution is on.
    pub determinant_positive: bool,
}

/// A converged forward-kinematics solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FkSolution<T: Real> {
    /// The pose of S in M.
    pub pose: Pose<T>,
    /// Steps taken (0 when the warm start already met the tolerance).
    pub iterations: u32,
    /// Largest strut-length residual |lᵢ(pose) − Lᵢ| at the solution, mm.
    pub residual_mm: T,
    /// The Jacobian's conditioning at the solution (its determinant from the last step's
    /// factorisation, one converging step away: see `finish` in the source).
    pub conditioning: Conditioning<T>,
}

/// Forward kinematics with the default [`FkOptions`].
///
/// # Errors
/// As [`forward_with`].
pub fn forward<T: Real>(
    hex: &Hexapod<T>,
    lengths_mm: &[T; STRUTS],
    warm_start: &Pose<T>,
) -> Result<FkSolution<T>, FkError<T>> {
    forward_with(hex, lengths_mm, warm_start, &FkOptions::default())
}

/// Forward kinematics: the pose whose strut lengths are `lengths_mm`, by Chebyshev steps
/// (Newton steps with the second-order correction) from `warm_start` (on a controller, the
/// previous servo tick's pose).
///
/// A converged pose is returned only when it is on the same branch as the warm start (the
/// Jacobian's determinant has the same sign at both), its Jacobian's Hadamard ratio is at
/// least `options.min_hadamard_ratio`, and it is the machine's own assembly mode; its
/// [`Conditioning`] comes with it.
///
/// # Errors
/// [`FkError::NonFinite`], [`FkError::NonPositiveLength`], [`FkError::Unreachable`],
/// [`FkError::Singular`], [`FkError::Stalled`], [`FkError::NotConverged`],
/// [`FkError::MirrorAssembly`], [`FkError::BranchChange`] and [`FkError::IllConditioned`],
/// as documented on each variant.
pub fn forward_with<T: Real>(
    hex: &Hexapod<T>,
    lengths_mm: &[T; STRUTS],
    warm_start: &Pose<T>,
    options: &FkOptions<T>,
) -> Result<FkSolution<T>, FkError<T>> {
    let longest = check_lengths(lengths_mm)?;
    let tolerance_mm = options.relative_tolerance * longest;
    let target = Target::new(lengths_mm, tolerance_mm, options.min_pivot_ratio);

    let mut iterate = Iterate { pose: *warm_start, geometry: StrutGeometry::zeros(), residuals: [T::zero(); STRUTS] };
    iterate.geometry.update(hex, warm_start);
    iterate.update_residuals(&target);
    // The Jacobian's determinant at the warm start (the first step's) and at the last iterate
    // (the last step's).
    let mut determinants: Option<(T, T)> = None;
    for iterations in 0..options.max_iterations {
        // The squared norm carries any NaN or infinity in the residuals.
        let norm = iterate.squared_norm();
        if !norm.is_finite() {
            return Err(FkError::NonFinite);
        }
        if iterate.converged(&target) {
            return finish(hex, &iterate, lengths_mm, iterations, determinants, &target, options);
        }
        let g = iterate.residuals.map(|r| -r);
        let step = match chebyshev_step(&iterate.geometry, &g, &target.limits) {
            Ok(step) => step,
            Err(s) => {
                let error = FkError::Singular { iterations, pivot_ratio: s.pivot_ratio };
                return Err(diagnose(hex, lengths_mm, error));
            }
        };
        determinants = Some((determinants.map_or(step.determinant, |(warm, _)| warm), step.determinant));
        if !iterate.line_search(hex, &step.delta, &target, norm) {
            let residual_mm = iterate.largest_residual_mm(lengths_mm);
            return Err(diagnose(hex, lengths_mm, FkError::Stalled { iterations: iterations + 1, residual_mm }));
        }
    }
    if iterate.converged(&target) {
        return finish(hex, &iterate, lengths_mm, options.max_iterations, determinants, &target, options);
    }
    let residual_mm = iterate.largest_residual_mm(lengths_mm);
    Err(diagnose(hex, lengths_mm, FkError::NotConverged { iterations: options.max_iterations, residual_mm }))
}

/// The longest commanded length, after refusing NaN, infinite and non-positive lengths.
pub(super) fn check_lengths<T: Real>(lengths_mm: &[T; STRUTS]) -> Result<T, FkError<T>> {
    if !lengths_mm.iter().all(|l| l.is_finite()) {
        return Err(FkError::NonFinite);
    }
    if let Some(strut) = lengths_mm.iter().position(|l| !(*l > T::zero())) {
        return Err(FkError::NonPositiveLength { strut });
    }
    Ok(lengths_mm.iter().fold(T::zero(), |a, &b| a.max(b)))
}

/// What the iteration aims at, prepared once per solve.
///
/// The iteration runs on the half squared lengths, hᵢ(x) = (lᵢ(x)² − Lᵢ²)/2, whose
/// gradient is the strut Jacobian's row times lᵢ: the same zero and no square root or
/// division in the loop. Since |lᵢ − Lᵢ| = 2|hᵢ|/(lᵢ + Lᵢ) ≤ 2|hᵢ|/Lᵢ, the test
/// |hᵢ| ≤ tol·Lᵢ/2 guarantees |lᵢ − Lᵢ| ≤ tol; the reported residual is the exact one.
pub(super) struct Target<T> {
    /// Lᵢ²/2, mm².
    pub(super) half_squared_mm2: [T; STRUTS],
    /// tol·Lᵢ/2, mm².
    pub(super) accept_mm2: [T; STRUTS],
    /// What a step is judged against (its block threshold uses the commanded
    /// lengths L₀·L₂·L₄ for the iterate's).
    pub(super) limits: StepLimits<T>,
}

impl<T: Real> Target<T> {
    pub(super) fn new(lengths_mm: &[T; STRUTS], tolerance_mm: T, min_pivot_ratio: T) -> Self {
        let half = T::lit(0.5);
        let [l0, _, l2, _, l4, _] = *lengths_mm;
        let shortest = lengths_mm.iter().fold(l0, |a, l| a.min(*l));
        let limits = StepLimits {
            det_min: T::lit(BLOCK_VOLUME_MIN) * l0 * l2 * l4,
            // A quarter of the smallest acceptance tol·Lᵢ/2.
            negligible_mm2: tolerance_mm * shortest * T::lit(0.125),
            min_pivot_ratio,
        };
        Self {
            half_squared_mm2: lengths_mm.map(|l| l * l * half),
            accept_mm2: lengths_mm.map(|l| l * tolerance_mm * half),
            limits,
        }
    }
}

/// An iterate: the pose, its strut vectors and its residuals hᵢ = (lᵢ² − Lᵢ²)/2 (mm²).
struct Iterate<T: Real> {
    pose: Pose<T>,
    geometry: StrutGeometry<T>,
    residuals: [T; STRUTS],
}

impl<T: Real> Iterate<T> {
    fn update_residuals(&mut self, target: &Target<T>) {
        let squares = self.geometry.squared_lengths_mm2.iter().zip(&target.half_squared_mm2);
        for (r, (l2, half_target)) in self.residuals.iter_mut().zip(squares) {
            *r = *l2 * T::lit(0.5) - *half_target;
        }
    }

    /// Every |hᵢ| ≤ tol·Lᵢ/2 (see [`Target`]); false for NaN.
    fn converged(&self, target: &Target<T>) -> bool {
        self.residuals.iter().zip(&target.accept_mm2).all(|(r, a)| r.abs() <= *a)
    }

    /// max |lᵢ − Lᵢ|, mm, from the strut vectors (six square roots: once per solve).
    fn largest_residual_mm(&self, lengths_mm: &[T; STRUTS]) -> T {
        self.geometry.lengths_mm().iter().zip(lengths_mm).fold(T::zero(), |a, (l, target)| {
            let v = (*l - *target).abs();
            if v > a { v } else { a }
        })
    }

    fn squared_norm(&self) -> T {
        self.residuals.iter().fold(T::zero(), |a, r| a + *r * *r)
    }

    /// Backtracking on the 2-norm of the residual: moves to the full step, or to the first of
    /// its halves (down to 1/1024) that reduces the residual. Returns `false`, with the
    /// iterate left at its pose but its residuals no longer valid, when none does.
    fn line_search(&mut self, hex: &Hexapod<T>, step: &[T; 6], target: &Target<T>, norm_now: T) -> bool {
        let start = self.pose;
        let [tx, ty, tz, rx, ry, rz] = *step;
        let mut fraction = T::one();
        for _ in 0..11 {
            let dt = Vector3::new(tx, ty, tz) * fraction;
            let dr = Vector3::new(rx, ry, rz) * fraction;
            self.pose = start.displaced_cayley(&dt, &dr);
            self.geometry.update(hex, &self.pose);
            self.update_residuals(target);
            if self.squared_norm() < norm_now {
                return true;
            }
            fraction *= T::lit(0.5);
        }
        self.pose = start;
        false
    }
}

/// The converged iterate as a solution, after the assembly-mode, branch and conditioning
/// tests. `determinants` are the Jacobian's at the warm start and at the last iterate, from
/// the first and the last step's factorisations (`None` when the warm start already met the
/// tolerance: the solution is then the warm start, and its Jacobian is factorised here).
///
/// The last iterate is one converging step from the solution (at most about 1e-3 mm and
/// 1e-5 rad from a start 1 mm / 0.01 rad away, with the order-three convergence), so its
/// determinant stands for the solution's: the relative difference is of the order of that
/// step over the platform radius. The two could differ in sign only with the singular
/// surface within that step of the solution, where the Hadamard ratio is of the same small
/// order and the ratio test refuses the solution anyway. Using it spares a factorisation per
/// solve; the ratio itself is formed from the solution's own strut vectors.
fn finish<T: Real>(
    hex: &Hexapod<T>,
    iterate: &Iterate<T>,
    lengths_mm: &[T; STRUTS],
    iterations: u32,
    determinants: Option<(T, T)>,
    target: &Target<T>,
    options: &FkOptions<T>,
) -> Result<FkSolution<T>, FkError<T>> {
    if iterate.geometry.is_mirror_assembly(hex) {
        return Err(FkError::MirrorAssembly);
    }
    let (warm, determinant) = match determinants {
        Some(pair) => pair,
        None => {
            let at_warm = jacobian_determinant(&iterate.geometry, &target.limits)
                .map_err(|s| FkError::Singular { iterations, pivot_ratio: s.pivot_ratio })?;
            (at_warm, at_warm)
        }
    };
    let hadamard_ratio = iterate.geometry.hadamard_ratio(determinant);
    let determinant_positive = determinant > T::zero();
    if (warm > T::zero()) != determinant_positive {
        return Err(FkError::BranchChange { iterations, hadamard_ratio });
    }
    if !(hadamard_ratio >= options.min_hadamard_ratio) {
        return Err(FkError::IllConditioned { hadamard_ratio });
    }
    Ok(FkSolution {
        pose: iterate.pose,
        iterations,
        residual_mm: iterate.largest_residual_mm(lengths_mm),
        conditioning: Conditioning { hadamard_ratio, determinant_positive },
    })
}

/// On failure, lengths that violate a triangle inequality are reported as unreachable
/// (checked only here, off the converging path).
fn diagnose<T: Real>(hex: &Hexapod<T>, lengths_mm: &[T; STRUTS], error: FkError<T>) -> FkError<T> {
    check_triangle_inequalities(hex, lengths_mm).err().unwrap_or(error)
}

/// |Lᵢ − Lⱼ| ≤ |bᵢ − bⱼ| + |pᵢ − pⱼ| for every pair, a necessary condition for any pose.
fn check_triangle_inequalities<T: Real>(hex: &Hexapod<T>, lengths_mm: &[T; STRUTS]) -> Result<(), FkError<T>> {
    let joints = hex.base_joints_m().iter().zip(hex.platform_joints_s()).zip(lengths_mm);
    for (i, ((bi, pi), li)) in joints.clone().enumerate() {
        for (j, ((bj, pj), lj)) in joints.clone().enumerate().skip(i + 1) {
            let excess = (*li - *lj).abs() - (bi - bj).norm() - (pi - pj).norm();
            if excess > T::zero() {
                return Err(FkError::Unreachable { strut: i, other: j, excess_mm: excess });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::kinematics::strut_lengths_mm;
    use crate::nominal::{self, WORKSPACE};
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    /// Largest position (mm) and orientation (rad) error of IK → FK over `n` random
    /// workspace poses, each solved from a warm start 1 mm / 0.01 rad away.
    fn round_trip<T: Real>(n: usize, seed: u64) -> (f64, f64, u32) {
        let hex = nominal::hexapod::<T>();
        let mut rng = Pcg64::seed_from_u64(seed);
        let (mut worst_p, mut worst_a, mut worst_it) = (0.0_f64, 0.0_f64, 0);
        for _ in 0..n {
            let pose = WORKSPACE.random_pose::<T>(&mut rng);
            let lengths = strut_lengths_mm(&hex, &pose);
            let warm = pose.displaced(
                &Vector3::new(T::lit(0.6), T::lit(-0.5), T::lit(0.6)),
                &Vector3::new(T::lit(0.006), T::lit(0.005), T::lit(-0.006)),
            );
            let sol = forward(&hex, &lengths, &warm).unwrap();
            // The test on the half squared lengths guarantees the length tolerance, and the
            // reported residual is the pose's own.
            let tolerance =
                FkOptions::<T>::default().relative_tolerance * lengths.iter().fold(T::zero(), |a, l| a.max(*l));
            assert!(sol.residual_mm <= tolerance, "residual {} > tolerance {}", sol.residual_mm, tolerance);
            let recomputed = strut_lengths_mm(&hex, &sol.pose);
            let actual = recomputed.iter().zip(&lengths).fold(T::zero(), |a, (r, l)| a.max((*r - *l).abs()));
            assert!(actual <= tolerance * T::lit(2.0), "recomputed residual {actual}");
            let (dp, da) = sol.pose.distance_to(&pose);
            worst_p = worst_p.max(dp.to_f64());
            worst_a = worst_a.max(da.to_f64());
            worst_it = worst_it.max(sol.iterations);
        }
        (worst_p, worst_a, worst_it)
    }

    #[test]
    fn round_trip_f64_over_ten_thousand_poses() {
        let (p, a, it) = round_trip::<f64>(10_000, 7);
        std::println!("f64 round trip: position {p:e} mm, orientation {a:e} rad, ≤ {it} iterations");
        assert!(p <= 1e-9, "position error {p} mm");
        assert!(a <= 1e-12, "orientation error {a} rad");
        // Chebyshev steps converge with order three: 2 steps from 1 mm / 0.01 rad (≤ 4 asked).
        assert!(it <= 2, "{it} iterations");
    }

    #[test]
    fn round_trip_f32_over_ten_thousand_poses() {
        let (p, a, _) = round_trip::<f32>(10_000, 8);
        std::println!("f32 round trip: position {p:e} mm, orientation {a:e} rad");
        // Measured: 5.6e-4 mm and 1.8e-6 rad (docs/ACCURACY.md); the bound keeps ≥ 3.3× margin.
        assert!(p <= 2e-3, "position error {p} mm");
        assert!(a <= 6e-6, "orientation error {a} rad");
    }

    #[test]
    fn cold_start_from_home_converges_across_workspace() {
        let hex = nominal::hexapod::<f64>();
        let home = nominal::home_pose::<f64>();
        let mut rng = Pcg64::seed_from_u64(11);
        let mut failures = 0;
        for _ in 0..2_000 {
            let pose = WORKSPACE.random_pose::<f64>(&mut rng);
            match forward(&hex, &strut_lengths_mm(&hex, &pose), &home) {
                Ok(sol) => assert!(sol.pose.distance_to(&pose).0 < 1e-9),
                Err(_) => failures += 1,
            }
        }
        std::println!("cold start failures: {failures} of 2000");
        assert_eq!(failures, 0);
    }

    #[test]
    fn large_yaw_converges_in_few_steps() {
        let hex = nominal::hexapod::<f64>();
        // Far outside the ±30° workspace, but the update on the rotation group keeps the
        // convergence fast: ≤ 4 steps from 1 mm / 0.01 rad away at yaw ±60° and 120°.
        for yaw in [60.0, -60.0, 120.0] {
            let pose = Pose::from_xyz_abc_deg(30.0, -20.0, 420.0, 5.0, -4.0, yaw).unwrap();
            let warm = pose.displaced(&Vector3::new(1.0, 0.0, 0.0), &Vector3::new(0.0, 0.0, 0.01));
            let sol = forward(&hex, &strut_lengths_mm(&hex, &pose), &warm).unwrap();
            std::println!("yaw {yaw}: {} iterations, {:?}", sol.iterations, sol.conditioning);
            assert!(sol.iterations <= 4, "yaw {yaw}: {} iterations", sol.iterations);
            assert!(sol.pose.distance_to(&pose).0 < 1e-9);
        }
    }

    #[test]
    fn near_the_rotational_singularity_the_solution_is_refused() {
        // Near yaw 90° this geometry approaches its rotational singularity: the iteration still
        // converges to rounding, but the Hadamard ratio there (about 6e-4, condition number
        // ≈ 940) is below the default threshold, so the pose is refused rather than trusted.
        let hex = nominal::hexapod::<f64>();
        let pose = Pose::from_xyz_abc_deg(30.0, -20.0, 420.0, 5.0, -4.0, 90.0).unwrap();
        let warm = pose.displaced(&Vector3::new(1.0, 0.0, 0.0), &Vector3::new(0.0, 0.0, 0.01));
        let lengths = strut_lengths_mm(&hex, &pose);
        match forward(&hex, &lengths, &warm) {
            Err(FkError::IllConditioned { hadamard_ratio }) => assert!(hadamard_ratio < 1e-3, "{hadamard_ratio}"),
            other => panic!("{other:?}"),
        }
        // With the threshold lowered the same solve is accepted and reports its conditioning.
        let opts = FkOptions { min_hadamard_ratio: 1e-4, ..FkOptions::default() };
        let sol = forward_with(&hex, &lengths, &warm, &opts).unwrap();
        assert!(sol.pose.distance_to(&pose).0 < 1e-9);
        assert!(sol.conditioning.hadamard_ratio > 1e-4 && sol.conditioning.hadamard_ratio < 1e-3);
    }

    #[test]
    fn workspace_solutions_report_a_well_conditioned_jacobian() {
        let hex = nominal::hexapod::<f64>();
        let mut rng = Pcg64::seed_from_u64(12);
        let mut smallest = 1.0_f64;
        let home = nominal::home_pose::<f64>();
        let home_sign = forward(&hex, &strut_lengths_mm(&hex, &home), &home).unwrap().conditioning.determinant_positive;
        for _ in 0..2_000 {
            let pose = WORKSPACE.random_pose::<f64>(&mut rng);
            let sol = forward(&hex, &strut_lengths_mm(&hex, &pose), &pose).unwrap();
            assert_eq!(sol.iterations, 0);
            // The workspace is one branch: the Jacobian keeps the home pose's sign.
            assert_eq!(sol.conditioning.determinant_positive, home_sign);
            smallest = smallest.min(sol.conditioning.hadamard_ratio);
        }
        std::println!("smallest Hadamard ratio over the workspace: {smallest:.3}");
        assert!(smallest > 10.0 * DEFAULT_MIN_HADAMARD_RATIO, "{smallest}");
    }

    #[test]
    fn non_finite_lengths_are_refused() {
        let hex = nominal::hexapod::<f64>();
        let home = nominal::home_pose::<f64>();
        let mut l = *hex.initial_lengths_mm();
        l[2] = f64::NAN;
        assert_eq!(forward(&hex, &l, &home), Err(FkError::NonFinite));
        l[2] = -5.0;
        assert_eq!(forward(&hex, &l, &home), Err(FkError::NonPositiveLength { strut: 2 }));
        l[2] = 0.0;
        assert_eq!(forward(&hex, &l, &home), Err(FkError::NonPositiveLength { strut: 2 }));
        l[2] = f64::INFINITY;
        assert_eq!(forward(&hex, &l, &home), Err(FkError::NonFinite));
        l[2] = 1000.0;
        let warm = Pose::new_unchecked(nalgebra::Isometry3::translation(0.0, f64::NAN, 400.0));
        assert_eq!(forward(&hex, &l, &warm), Err(FkError::NonFinite));
    }

    #[test]
    fn unreachable_lengths_are_reported() {
        let hex = nominal::hexapod::<f64>();
        let home = nominal::home_pose::<f64>();
        // Strut 0 and 1 differ by far more than their joints' separations allow.
        let mut l = *hex.initial_lengths_mm();
        l[0] = 3000.0;
        assert!(matches!(forward(&hex, &l, &home), Err(FkError::Unreachable { strut: 0, other: 1, .. })));
        // All struts 50 mm: no triangle violated, but the platform cannot get that close.
        let l = [50.0; 6];
        let err = forward(&hex, &l, &home).unwrap_err();
        assert!(matches!(err, FkError::Stalled { .. } | FkError::Singular { .. }), "{err:?}");
    }

    #[test]
    fn mirror_assembly_is_refused() {
        let hex = nominal::hexapod::<f64>();
        // The platform joints are coplanar, so the mirror of the home pose about the base plane
        // z = 1560 mm is the same orientation with the joints at 2·1560 − 650 = 2470 mm, i.e.
        // the nose at 2220 mm. Solve from a warm start near it.
        let home = nominal::home_pose::<f64>();
        let lengths = strut_lengths_mm(&hex, &home);
        let mirror_guess = Pose::from_xyz_abc_deg(0.5, -0.5, 2220.5, 0.2, 0.0, 0.0).unwrap();
        assert_eq!(forward(&hex, &lengths, &mirror_guess).map(|s| s.iterations), Err(FkError::MirrorAssembly));
    }

    #[test]
    fn singular_configuration_is_an_error_not_nan() {
        // A degenerate machine: all platform joints at one radius and the same angles as the
        // base joints, pose translated straight up: every strut vertical, so the Jacobian has
        // no rotation about z — singular.
        let angles = [0.0_f64, 60.0, 120.0, 180.0, 240.0, 300.0];
        let pts =
            angles.map(|a| nalgebra::Point3::new(100.0 * a.to_radians().cos(), 100.0 * a.to_radians().sin(), 0.0));
        let hex = Hexapod::new(
            pts,
            pts,
            [100.0; 6],
            nalgebra::Point3::origin(),
            Vector3::z(),
            crate::AssemblyMode::PlatformBelowBase,
        )
        .unwrap();
        let pose = Pose::from_xyz_abc_deg(0.0, 0.0, -100.0, 0.0, 0.0, 0.0).unwrap();
        let warm = pose.displaced(&Vector3::new(0.5, 0.5, 0.5), &Vector3::zeros());
        let err = forward(&hex, &[100.0; 6], &warm).unwrap_err();
        assert!(matches!(err, FkError::Singular { .. }), "{err:?}");
    }

    #[test]
    fn iteration_cap_gives_not_converged_with_diagnostics() {
        let hex = nominal::hexapod::<f64>();
        let pose = Pose::from_xyz_abc_deg(100.0, 50.0, 300.0, 10.0, 0.0, 0.0).unwrap();
        let opts = FkOptions { max_iterations: 1, ..FkOptions::default() };
        let err = forward_with(&hex, &strut_lengths_mm(&hex, &pose), &nominal::home_pose(), &opts).unwrap_err();
        match err {
            FkError::NotConverged { iterations, residual_mm } => {
                assert_eq!(iterations, 1);
                assert!(residual_mm > 0.0 && residual_mm.is_finite());
            }
            other => panic!("unexpected {other:?}"),
        }
    }
}
