//! Plane fit: centroid and the smallest eigenvector of the scatter matrix.

use nalgebra::{Point3, Unit, Vector3};

use super::{FitError, FitStats, centroid_and_scatter, check_points};
use crate::linalg::symmetric_eigen;
use crate::real::Real;

/// A plane through `point` with unit `normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane<T: Real> {
    /// A point on the plane (the centroid of the fitted points), mm.
    pub point: Point3<T>,
    /// Unit normal. Its sign is arbitrary from the fit; see [`Plane::oriented`].
    pub normal: Unit<Vector3<T>>,
}

impl<T: Real> Plane<T> {
    /// Signed distance of `p` from the plane along the normal, mm.
    #[must_use]
    pub fn signed_distance(&self, p: &Point3<T>) -> T {
        (p - self.point).dot(&self.normal)
    }

    /// `p` projected onto the plane.
    #[must_use]
    pub fn project(&self, p: &Point3<T>) -> Point3<T> {
        p - self.normal.into_inner() * self.signed_distance(p)
    }

    /// The same plane with its normal flipped, if needed, to have a non-negative component
    /// along `towards`.
    #[must_use]
    pub fn oriented(self, towards: &Vector3<T>) -> Self {
        if self.normal.dot(towards) < T::zero() { Self { normal: -self.normal, ..self } } else { self }
    }
}

/// The orthogonal-distance least-squares plane of `points` (≥ 3, not collinear).
///
/// The centroid lies on the best plane and the normal is the eigenvector of the smallest
/// eigenvalue of the scatter matrix (Shakarji, *J. Res. NIST* 103 (1998) 633, §3.1).
///
/// # Errors
/// [`FitError::NonFinite`], [`FitError::TooFewPoints`] (needed 3), and
/// [`FitError::Degenerate`] when the middle eigenvalue is below 100 ε of the largest
/// (collinear points).
pub fn fit_plane<T: Real>(points: &[Point3<T>]) -> Result<(Plane<T>, FitStats<T>), FitError<T>> {
    check_points(points, 3)?;
    let (centroid, scatter) = centroid_and_scatter(points);
    let ([_, middle, largest], vectors) = symmetric_eigen(&scatter);
    let ratio = if largest > T::zero() { middle / largest } else { T::zero() };
    if !(ratio > T::eps() * T::lit(100.0)) {
        return Err(FitError::Degenerate { ratio });
    }
    let normal = Unit::new_normalize(vectors.column(0).into_owned());
    let plane = Plane { point: centroid, normal };
    Ok((plane, stats(&plane, points)))
}

fn stats<T: Real>(plane: &Plane<T>, points: &[Point3<T>]) -> FitStats<T> {
    let (sum, max) = points.iter().fold((T::zero(), T::zero()), |(s, m), p| {
        let d = plane.signed_distance(p);
        (s + d * d, m.max(d.abs()))
    });
    FitStats { points: points.len(), rms_mm: (sum / T::lit(points.len() as f64)).sqrt(), max_mm: max, iterations: 0 }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn exact_tilted_plane_is_recovered() {
        let n = Vector3::new(0.1, -0.2, 1.0).normalize();
        let u = n.cross(&Vector3::x()).normalize();
        let v = n.cross(&u);
        let o = Point3::new(100.0, 200.0, -50.0);
        let pts: std::vec::Vec<_> =
            (0..20).map(|i| o + u * (i as f64 * 13.0 - 100.0) + v * ((i * i % 7) as f64 * 30.0)).collect();
        let (plane, st) = fit_plane(&pts).unwrap();
        let plane = plane.oriented(&Vector3::z());
        assert_relative_eq!(plane.normal.into_inner(), n, epsilon = 1e-13);
        assert!(plane.signed_distance(&o).abs() < 1e-10);
        assert!(st.max_mm < 1e-10);
    }

    #[test]
    fn f32_plane() {
        let pts: std::vec::Vec<Point3<f32>> = (0..20)
            .map(|i| Point3::new(i as f32 * 20.0, ((i * 7) % 5) as f32 * 30.0, 100.0 + i as f32 * 2.0))
            .collect();
        let (plane, st) = fit_plane(&pts).unwrap();
        let n = Vector3::new(0.0, 0.0, 1.0) - Vector3::new(0.1, 0.0, 0.0);
        let n = n.normalize();
        assert!((plane.oriented(&Vector3::z()).normal.into_inner() - n).norm() < 1e-5);
        assert!(st.max_mm < 1e-3);
    }

    #[test]
    fn errors() {
        let line: std::vec::Vec<Point3<f64>> = (0..5).map(|i| Point3::new(i as f64, 2.0 * i as f64, 0.0)).collect();
        assert!(matches!(fit_plane(&line), Err(FitError::Degenerate { .. })));
        assert_eq!(fit_plane(&line[..2]), Err(FitError::TooFewPoints { needed: 3, got: 2 }));
        let mut bad = line.clone();
        bad[3].z = f64::NAN;
        assert_eq!(fit_plane(&bad), Err(FitError::NonFinite { index: 3 }));
    }
}
