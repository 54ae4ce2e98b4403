//! Orthogonal-distance least-squares fits on the caller's points.
//!
//! Each fit builds fixed-size normal equations from the slice it is given, never an N×k
//! matrix (the crate's fixed-size rule, docs/ARCHITECTURE.md), and returns the feature with its residual statistics, or a
//! [`FitError`] for too few points, degenerate geometry judged relative to the data's own
//! scale, non-finite input, or no convergence.
//!
//! - [`plane`]: centroid and the smallest eigenvector of the 3×3 scatter matrix.
//! - [`mod@line`]: centroid and the largest eigenvector (the measured X-axis direction).
//! - [`sphere`]: one sphere, and K concentric spheres with one radius each (the two gauge
//!   points on a strut trace two spheres about the same joint, paper §3.2).
//! - [`circle`]: a plane fit, projection, then a geometric circle fit in the plane (paper
//!   §3.3).

use core::fmt;

pub mod circle;
pub mod line;
pub mod plane;
mod radial;
pub mod sphere;
mod sums;

/// Exact cap points shared by the fits' tests.
#[cfg(test)]
pub(crate) mod test_caps {
    extern crate std;
    use nalgebra::{Point3, Vector3};
    use std::vec::Vec;

    /// `n` points on a cap of half-angle `cap_deg` about `axis` of the sphere (`centre`,
    /// `radius`), on a golden-angle spiral.
    pub(crate) fn cap(
        centre: Point3<f64>,
        radius: f64,
        axis: Vector3<f64>,
        cap_deg: f64,
        n: usize,
    ) -> Vec<Point3<f64>> {
        let a = axis.normalize();
        let u = a.cross(&Vector3::new(0.3, 0.5, 0.8)).normalize();
        let v = a.cross(&u);
        (0..n)
            .map(|i| {
                let t = (i as f64 + 0.5) / n as f64;
                let polar = cap_deg.to_radians() * t.sqrt();
                let az = i as f64 * 2.399963;
                centre + (a * polar.cos() + (u * az.cos() + v * az.sin()) * polar.sin()) * radius
            })
            .collect()
    }
}

pub use circle::{Circle3, CircleStats, fit_circle};
pub use line::{Line3, fit_line};
pub use plane::{Plane, fit_plane};
pub use sphere::{ConcentricSpheres, Sphere, fit_concentric_spheres, fit_sphere};

/// Why a fit failed.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum FitError<T> {
    /// Fewer points than the feature has unknowns (or an empty point set).
    TooFewPoints {
        /// Points the fit needs.
        needed: usize,
        /// Points it was given (in the smallest set, for a concentric fit).
        got: usize,
    },
    /// A coordinate is NaN or infinite.
    NonFinite {
        /// Index of the first offending point (within its set).
        index: usize,
    },
    /// A coordinate is so large that the fit's sums of squares and cubes would overflow the
    /// scalar: larger than [`max_coordinate_mm`] (the fourth root of the largest finite value:
    /// f64 1.3e77 mm, f32 1.4e9 mm).
    OutOfRange {
        /// Index of the first offending point (within its set).
        index: usize,
        /// Its largest absolute coordinate, mm.
        magnitude_mm: T,
    },
    /// The points do not determine the feature: collinear points for a plane or circle,
    /// coplanar points for a sphere, coincident points for a line. `ratio` is the smallest
    /// over the largest eigenvalue (or pivot) that decided it.
    Degenerate {
        /// The deciding ratio (dimensionless, compare with ε of the scalar).
        ratio: T,
    },
    /// The iterative refinement reached its cap.
    NotConverged {
        /// Iterations made.
        iterations: u32,
        /// RMS orthogonal residual at the last iterate, mm.
        residual_mm: T,
    },
}

impl<T: fmt::Display> fmt::Display for FitError<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooFewPoints { needed, got } => write!(f, "fit needs {needed} points, got {got}"),
            Self::NonFinite { index } => write!(f, "point {index} is not finite"),
            Self::OutOfRange { index, magnitude_mm } => {
                write!(f, "point {index} has a coordinate of {magnitude_mm} mm, too large to fit without overflow")
            }
            Self::Degenerate { ratio } => {
                write!(f, "degenerate point geometry (eigenvalue ratio {ratio})")
            }
            Self::NotConverged { iterations, residual_mm } => {
                write!(f, "fit did not converge in {iterations} iterations (RMS residual {residual_mm} mm)")
            }
        }
    }
}

impl<T: fmt::Debug + fmt::Display> core::error::Error for FitError<T> {}

/// Orthogonal residuals of a fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitStats<T> {
    /// Points used.
    pub points: usize,
    /// Root-mean-square orthogonal distance of the points from the feature, mm.
    pub rms_mm: T,
    /// Largest orthogonal distance, mm.
    pub max_mm: T,
    /// Refinement iterations (0 for closed-form fits).
    pub iterations: u32,
}

use nalgebra::Point3;

use crate::real::Real;

/// The largest coordinate magnitude a fit accepts, mm: the fourth root of the scalar's
/// largest finite value, so that sums of squares and cubes of many points stay finite.
#[must_use]
pub fn max_coordinate_mm<T: Real>() -> T {
    T::max_value().map_or(T::one(), |m| m.sqrt().sqrt())
}

/// Checks that every point is finite and within [`max_coordinate_mm`], and there are at least
/// `needed`.
pub(crate) fn check_points<T: Real>(points: &[Point3<T>], needed: usize) -> Result<(), FitError<T>> {
    if let Some(index) = points.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
        return Err(FitError::NonFinite { index });
    }
    let limit = max_coordinate_mm::<T>();
    if let Some(index) = points.iter().position(|p| !(p.coords.amax() <= limit)) {
        let magnitude_mm = points.get(index).map_or(T::zero(), |p| p.coords.amax());
        return Err(FitError::OutOfRange { index, magnitude_mm });
    }
    if points.len() < needed {
        return Err(FitError::TooFewPoints { needed, got: points.len() });
    }
    Ok(())
}

/// Centroid and scatter matrix Σ (p − c)(p − c)ᵀ (two-pass, for accuracy far from the origin).
pub(crate) fn centroid_and_scatter<T: Real>(points: &[Point3<T>]) -> (Point3<T>, nalgebra::Matrix3<T>) {
    let n = T::lit(points.len() as f64);
    let sum = points.iter().fold(nalgebra::Vector3::zeros(), |a, p| a + p.coords);
    let c = sum / n;
    let scatter = points.iter().fold(nalgebra::Matrix3::zeros(), |a, p| {
        let d = p.coords - c;
        a + d * d.transpose()
    });
    (Point3::from(c), scatter)
}
