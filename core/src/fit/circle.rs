//! Circle in 3-D (paper §3.3: the spindle axis and nose from a gauge point turned by hand).

use nalgebra::{Point3, SVector, Unit, Vector2, Vector3};

use super::radial::{PointMap, fit_radial};
use super::{FitError, FitStats, fit_plane};
use crate::real::Real;

/// A circle in space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle3<T: Real> {
    /// Centre, mm.
    pub centre: Point3<T>,
    /// Radius, mm.
    pub radius_mm: T,
    /// Unit normal of the circle's plane (sign arbitrary from the fit; orient it as needed).
    pub normal: Unit<Vector3<T>>,
}

/// Residuals of a circle fit: in the plane (radial) and out of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CircleStats<T> {
    /// Radial residuals of the projected points about the circle, mm.
    pub in_plane: FitStats<T>,
    /// Distances of the points from the fitted plane, mm.
    pub out_of_plane: FitStats<T>,
}

/// The circle through `points` (≥ 3, not collinear): the orthogonal-distance plane, the
/// points projected into it, then a geometric circle fit in the plane (algebraic start and
/// Levenberg–Marquardt, as the sphere fit) — the paper's plane-then-circle procedure.
///
/// # Errors
/// [`FitError::NonFinite`], [`FitError::TooFewPoints`] (needed 3), [`FitError::Degenerate`]
/// for collinear points, [`FitError::NotConverged`].
pub fn fit_circle<T: Real>(points: &[Point3<T>]) -> Result<(Circle3<T>, CircleStats<T>), FitError<T>> {
    let (plane, out_of_plane) = fit_plane(points)?;
    let n = plane.normal;
    let helper = if n.x.abs() < T::lit(0.9) { Vector3::x() } else { Vector3::y() };
    let u = n.cross(&helper).normalize();
    let v = n.cross(&u);
    let origin = plane.point;
    let fit = fit_radial(&[points], &InPlane { origin: origin.coords, u, v })?;
    let [radius_mm] = fit.radii_mm;
    let centre = origin + u * fit.centre.x + v * fit.centre.y;
    Ok((Circle3 { centre, radius_mm, normal: n }, CircleStats { in_plane: fit.stats, out_of_plane }))
}

/// Points projected into the plane spanned by the orthonormal `u`, `v` through `origin`.
struct InPlane<T: Real> {
    origin: Vector3<T>,
    u: Vector3<T>,
    v: Vector3<T>,
}

impl<T: Real> PointMap<T, 2> for InPlane<T> {
    fn map(&self, p: &Point3<T>) -> SVector<T, 2> {
        let d = p.coords - self.origin;
        Vector2::new(d.dot(&self.u), d.dot(&self.v))
    }
    fn shifted(&self, c: &SVector<T, 2>) -> Self {
        Self { origin: self.origin + self.u * c.x + self.v * c.y, u: self.u, v: self.v }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use approx::assert_relative_eq;
    use std::vec::Vec;

    fn ring(c: Point3<f64>, r: f64, n: Vector3<f64>, arc_deg: f64, count: usize) -> Vec<Point3<f64>> {
        let n = n.normalize();
        let u = n.cross(&Vector3::new(1.0, 0.2, 0.1)).normalize();
        let v = n.cross(&u);
        (0..count)
            .map(|i| {
                let a = (arc_deg * i as f64 / count as f64).to_radians();
                c + (u * a.cos() + v * a.sin()) * r
            })
            .collect()
    }

    #[test]
    fn exact_circle_is_recovered() {
        let c = Point3::new(10.0, -20.0, -180.0);
        let n = Vector3::new(0.01, -0.02, 1.0);
        let pts = ring(c, 75.0, n, 360.0, 12);
        let (circle, st) = fit_circle(&pts).unwrap();
        assert!((circle.centre - c).norm() < 1e-10);
        assert_relative_eq!(circle.radius_mm, 75.0, epsilon = 1e-10);
        assert_relative_eq!(circle.normal.dot(&n.normalize()).abs(), 1.0, epsilon = 1e-14);
        assert!(st.in_plane.max_mm < 1e-10 && st.out_of_plane.max_mm < 1e-10);
    }

    #[test]
    fn exact_partial_arc_is_recovered() {
        let c = Point3::new(0.0, 0.0, 0.0);
        let pts = ring(c, 50.0, Vector3::z(), 60.0, 8);
        let (circle, _) = fit_circle(&pts).unwrap();
        assert!((circle.centre - c).norm() < 1e-9);
    }

    #[test]
    fn f32_circle() {
        let c = Point3::new(10.0, -20.0, -180.0);
        let pts: Vec<Point3<f32>> =
            ring(c, 75.0, Vector3::new(0.01, -0.02, 1.0), 360.0, 12).iter().map(|p| p.cast()).collect();
        let (circle, _) = fit_circle(&pts).unwrap();
        assert!((circle.centre.cast::<f64>() - c).norm() < 1e-3);
        assert!((f64::from(circle.radius_mm) - 75.0).abs() < 1e-3);
    }

    #[test]
    fn collinear_points_are_degenerate() {
        let pts: Vec<_> = (0..5).map(|i| Point3::new(i as f64, 0.0, 1.0)).collect();
        assert!(matches!(fit_circle(&pts), Err(FitError::Degenerate { .. })));
        assert_eq!(fit_circle(&pts[..2]), Err(FitError::TooFewPoints { needed: 3, got: 2 }));
    }
}
