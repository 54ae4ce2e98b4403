//! Line fit: centroid and the largest eigenvector of the scatter matrix.

use nalgebra::{Point3, Unit, Vector3};

use super::{FitError, FitStats, centroid_and_scatter, check_points};
use crate::linalg::symmetric_eigen;
use crate::real::Real;

/// A line through `point` along unit `direction`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line3<T: Real> {
    /// A point on the line (the centroid), mm.
    pub point: Point3<T>,
    /// Unit direction, oriented from the first fitted point towards the last.
    pub direction: Unit<Vector3<T>>,
}

/// The orthogonal-distance least-squares line of `points` (≥ 2, not all coincident), its
/// direction oriented from the first point towards the last (the measured X axis of the
/// worktable, paper §3.1, is measured in the direction it points).
///
/// # Errors
/// [`FitError::NonFinite`], [`FitError::TooFewPoints`] (needed 2), and
/// [`FitError::Degenerate`] when the points coincide (largest eigenvalue below ε² of their
/// squared distance from the origin) or their first and last points coincide.
pub fn fit_line<T: Real>(points: &[Point3<T>]) -> Result<(Line3<T>, FitStats<T>), FitError<T>> {
    check_points(points, 2)?;
    let (centroid, scatter) = centroid_and_scatter(points);
    let ([_, _, largest], vectors) = symmetric_eigen(&scatter);
    let size = points.iter().fold(T::one(), |a, p| a.max(p.coords.norm_squared()));
    let ratio = largest / size;
    if !(ratio > T::eps() * T::eps()) {
        return Err(FitError::Degenerate { ratio });
    }
    let mut direction = vectors.column(2).into_owned();
    if let (Some(first), Some(last)) = (points.first(), points.last())
        && (last - first).dot(&direction) < T::zero()
    {
        direction = -direction;
    }
    let line = Line3 { point: centroid, direction: Unit::new_normalize(direction) };
    let (sum, max) = points.iter().fold((T::zero(), T::zero()), |(s, m), p| {
        let d = p - centroid;
        let off = (d - line.direction.into_inner() * d.dot(&line.direction)).norm();
        (s + off * off, m.max(off))
    });
    let stats = FitStats {
        points: points.len(),
        rms_mm: (sum / T::lit(points.len() as f64)).sqrt(),
        max_mm: max,
        iterations: 0,
    };
    Ok((line, stats))
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn exact_line_is_recovered_with_its_direction() {
        let d = Vector3::new(1.0, 0.02, -0.01).normalize();
        let pts: std::vec::Vec<_> = (0..6).map(|i| Point3::new(5.0, 6.0, 7.0) + d * (i as f64 * 80.0)).collect();
        let (line, st) = fit_line(&pts).unwrap();
        assert_relative_eq!(line.direction.into_inner(), d, epsilon = 1e-14);
        assert!(st.max_mm < 1e-12);
        let rev: std::vec::Vec<_> = pts.iter().rev().copied().collect();
        assert_relative_eq!(fit_line(&rev).unwrap().0.direction.into_inner(), -d, epsilon = 1e-14);
    }

    #[test]
    fn coincident_points_are_degenerate() {
        let pts = [Point3::new(1.0, 2.0, 3.0); 4];
        assert!(matches!(fit_line(&pts), Err(FitError::Degenerate { .. })));
    }
}
