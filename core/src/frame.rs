//! Coordinate frames from measured points (paper §3.1, eqs. 1 and 2).
//!
//! A frame is returned as the rigid transform that maps coordinates in the new frame into the
//! frame the points were measured in: for the R gauge points measured by the tracker,
//! [`frame_from_three_points`] gives Meas T R, and `meas_t_r * p_r` is a point of R in tracker
//! coordinates. Composition and inversion are nalgebra's `*` and `inverse()` on
//! [`Isometry3`]; [`relative`] names the one composition the paper writes out (M T R).

use core::fmt;

use nalgebra::{Isometry3, IsometryMatrix3, Matrix3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::fit::Plane;
use crate::real::Real;

/// Why a frame could not be built.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum FrameError<T> {
    /// A point or direction is NaN or infinite.
    NonFinite,
    /// The three points are (nearly) collinear or coincident: the sine of the angle at r1
    /// between r2 − r1 and r3 − r1, or the length ratio that decided it.
    Collinear {
        /// The deciding ratio (dimensionless).
        ratio: T,
    },
    /// The X-axis direction is (nearly) along the plane normal, so it has no projection.
    AxisAlongNormal,
}

impl<T: fmt::Display> fmt::Display for FrameError<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite => write!(f, "frame point or direction is not finite"),
            Self::Collinear { ratio } => write!(f, "frame points are collinear (ratio {ratio})"),
            Self::AxisAlongNormal => write!(f, "X-axis direction is along the plane normal"),
        }
    }
}

impl<T: fmt::Debug + fmt::Display> core::error::Error for FrameError<T> {}

/// Smallest accepted sine of the angle between the frame's construction vectors.
pub const MIN_FRAME_SINE: f64 = 1e-6;

fn isometry<T: Real>(origin: Vector3<T>, x: Vector3<T>, y: Vector3<T>, z: Vector3<T>) -> IsometryMatrix3<T> {
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    IsometryMatrix3::from_parts(Translation3::from(origin), rot)
}

/// An [`IsometryMatrix3`] as an [`Isometry3`] (unit quaternion).
#[must_use]
pub fn to_quaternion_isometry<T: Real>(m: &IsometryMatrix3<T>) -> Isometry3<T> {
    Isometry3::from_parts(m.translation, UnitQuaternion::from_rotation_matrix(&m.rotation))
}

/// The frame of three gauge points (paper eq. 1): origin r1, x along r2 − r1, z along
/// x × (r3 − r1), y = z × x. Returns the transform from the new frame into the points' frame.
///
/// # Errors
/// [`FrameError::NonFinite`]; [`FrameError::Collinear`] when r2 = r1 (relative to the
/// points' spread) or the sine of the angle between r2 − r1 and r3 − r1 is below
/// [`MIN_FRAME_SINE`].
pub fn frame_from_three_points<T: Real>(
    r1: &Point3<T>,
    r2: &Point3<T>,
    r3: &Point3<T>,
) -> Result<Isometry3<T>, FrameError<T>> {
    frame_matrix_from_three_points(r1, r2, r3).map(|m| to_quaternion_isometry(&m))
}

/// [`frame_from_three_points`] with the rotation kept as a matrix (no conversion to a
/// quaternion; cheaper to build and to apply, for the calibration's inner loops).
///
/// # Errors
/// As [`frame_from_three_points`].
#[inline(always)]
pub fn frame_matrix_from_three_points<T: Real>(
    r1: &Point3<T>,
    r2: &Point3<T>,
    r3: &Point3<T>,
) -> Result<IsometryMatrix3<T>, FrameError<T>> {
    let a = r2 - r1;
    let b = r3 - r1;
    let (na, nb) = (a.norm(), b.norm());
    let spread = na.max(nb);
    let shortest = spread * T::lit(MIN_FRAME_SINE);
    // A NaN or infinity in any point makes a length NaN or infinite and fails this test (an
    // infinite spread admits no length above it), so the points are scanned only here.
    if !(na > shortest) || !(nb > shortest) {
        if ![r1, r2, r3].iter().all(|p| p.iter().all(|v| v.is_finite())) {
            return Err(FrameError::NonFinite);
        }
        return Err(FrameError::Collinear { ratio: na.min(nb) / spread.max(T::min_value().unwrap_or(T::zero())) });
    }
    // One division per length, then multiplications (this runs 150 times a calibration).
    let x = a * (T::one() / na);
    let zc = x.cross(&(b * (T::one() / nb)));
    let sine = zc.norm();
    if !(sine > T::lit(MIN_FRAME_SINE)) {
        return Err(FrameError::Collinear { ratio: sine });
    }
    let z = zc * (T::one() / sine);
    let y = z.cross(&x);
    Ok(isometry(r1.coords, x, y, z))
}

/// The machine frame M (paper eq. 2): z = the worktable plane's unit normal, x = the measured
/// X-axis direction projected into the plane, origin = the measured origin projected into the
/// plane. Returns the transform from M into the frame the inputs are expressed in.
///
/// # Errors
/// [`FrameError::NonFinite`]; [`FrameError::AxisAlongNormal`] when the X direction's
/// component in the plane is below [`MIN_FRAME_SINE`] of its length.
pub fn machine_frame<T: Real>(
    plane: &Plane<T>,
    x_direction: &Vector3<T>,
    origin: &Point3<T>,
) -> Result<Isometry3<T>, FrameError<T>> {
    machine_frame_matrix(plane, x_direction, origin).map(|m| to_quaternion_isometry(&m))
}

/// [`machine_frame`] with the rotation kept as a matrix.
///
/// # Errors
/// As [`machine_frame`].
pub fn machine_frame_matrix<T: Real>(
    plane: &Plane<T>,
    x_direction: &Vector3<T>,
    origin: &Point3<T>,
) -> Result<IsometryMatrix3<T>, FrameError<T>> {
    let finite = x_direction
        .iter()
        .chain(origin.iter())
        .chain(plane.point.iter())
        .chain(plane.normal.iter())
        .all(|v| v.is_finite());
    if !finite {
        return Err(FrameError::NonFinite);
    }
    let z = plane.normal.into_inner();
    let along = x_direction - z * x_direction.dot(&z);
    let x = Unit::try_new(along, x_direction.norm() * T::lit(MIN_FRAME_SINE)).ok_or(FrameError::AxisAlongNormal)?;
    let y = z.cross(&x);
    Ok(isometry(plane.project(origin).coords, x.into_inner(), y, z))
}

/// M T R = (Meas T M)⁻¹ · Meas T R (paper eq. 2): R expressed in M, from both frames as
/// measured by one tracker station.
#[must_use]
pub fn relative<T: Real>(meas_t_m: &Isometry3<T>, meas_t_r: &Isometry3<T>) -> Isometry3<T> {
    meas_t_m.inverse() * meas_t_r
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn three_point_frame_follows_eq1() {
        let truth = Isometry3::new(Vector3::new(100.0, -40.0, 3.0), Vector3::new(0.1, -0.3, 1.2));
        let local = [Point3::new(0.0, 0.0, 0.0), Point3::new(500.0, 0.0, 0.0), Point3::new(120.0, 300.0, 0.0)];
        let [a, b, c] = local.map(|p| truth * p);
        let f = frame_from_three_points(&a, &b, &c).unwrap();
        assert_relative_eq!(f.to_homogeneous(), truth.to_homogeneous(), epsilon = 1e-12);
    }

    #[test]
    fn machine_frame_projects_axis_and_origin() {
        let plane = Plane { point: Point3::new(0.0, 0.0, 5.0), normal: Vector3::z_axis() };
        let f = machine_frame(&plane, &Vector3::new(2.0, 0.0, 0.3), &Point3::new(1.0, 2.0, 9.0)).unwrap();
        assert_relative_eq!(f.translation.vector, Vector3::new(1.0, 2.0, 5.0), epsilon = 1e-14);
        assert_relative_eq!(f.rotation.to_rotation_matrix().into_inner(), Matrix3::identity(), epsilon = 1e-14);
    }

    #[test]
    fn relative_composes() {
        let m = Isometry3::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(0.0, 0.0, 0.5));
        let r = Isometry3::new(Vector3::new(-4.0, 0.0, 1.0), Vector3::new(0.2, 0.0, 0.0));
        let m_t_r = relative(&m, &r);
        let p = Point3::new(7.0, 8.0, 9.0);
        assert_relative_eq!(m * (m_t_r * p), r * p, epsilon = 1e-12);
    }

    #[test]
    fn f32_three_point_frame() {
        let truth = Isometry3::new(Vector3::new(100.0_f32, -40.0, 3.0), Vector3::new(0.1, -0.3, 1.2));
        let local = [Point3::new(0.0, 0.0, 0.0), Point3::new(500.0, 0.0, 0.0), Point3::new(120.0, 300.0, 0.0)];
        let [a, b, c] = local.map(|p| truth * p);
        let f = frame_from_three_points(&a, &b, &c).unwrap();
        assert_relative_eq!(f.to_homogeneous(), truth.to_homogeneous(), epsilon = 1e-4);
    }

    #[test]
    fn errors() {
        let p = Point3::new(0.0, 0.0, 0.0);
        let q = Point3::new(1.0, 0.0, 0.0);
        assert!(matches!(
            frame_from_three_points(&p, &q, &Point3::new(2.0, 0.0, 0.0)),
            Err(FrameError::Collinear { .. })
        ));
        assert!(matches!(frame_from_three_points(&p, &p, &q), Err(FrameError::Collinear { .. })));
        assert_eq!(frame_from_three_points(&p, &q, &Point3::new(f64::NAN, 0.0, 0.0)), Err(FrameError::NonFinite));
        let plane = Plane { point: p, normal: Vector3::z_axis() };
        assert_eq!(machine_frame(&plane, &Vector3::new(0.0, 0.0, 1.0), &p), Err(FrameError::AxisAlongNormal));
    }
}
