//! The tool pose: the spindle frame S in the machine frame M.
//!
//! # Angle convention
//!
//! The same as LinuxCNC's generalized hexapod kinematics (genhexkins), so that users can
//! compare figures: A is roll about X, B pitch about Y, C yaw about Z, all about the fixed
//! axes of M, and the rotation is R = Rz(C)·Ry(B)·Rx(A). A point p in S is at R·p + t in M.
//! Interfaces for people take degrees ([`Pose::from_xyz_abc_deg`]); the core computes in
//! radians.
//!
//! Worked example: A = 0°, B = 0°, C = 90° turns S's x axis onto M's y axis, so the platform
//! point (100, 0, 0) in S sits at (x, y + 100, z) in M. With A = 90° instead, S's y axis
//! turns onto M's z axis: (0, 100, 0) in S sits at (x, y, z + 100).

use core::fmt;

use nalgebra::{Isometry3, Matrix3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};

use crate::real::Real;

/// Why a pose was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum PoseError {
    /// A coordinate or angle is NaN or infinite.
    NonFinite,
}

impl fmt::Display for PoseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite => write!(f, "pose coordinate or angle is not finite"),
        }
    }
}

impl core::error::Error for PoseError {}

/// The spindle frame S in the machine frame M (mm and a unit quaternion); always finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose<T: Real> {
    iso: Isometry3<T>,
}

impl<T: Real> Pose<T> {
    /// A pose from a rigid transform of S into M.
    ///
    /// # Errors
    /// [`PoseError::NonFinite`] if any component is NaN or infinite.
    pub fn new(iso: Isometry3<T>) -> Result<Self, PoseError> {
        let finite =
            iso.translation.vector.iter().all(|v| v.is_finite()) && iso.rotation.coords.iter().all(|v| v.is_finite());
        if finite { Ok(Self { iso }) } else { Err(PoseError::NonFinite) }
    }

    /// A pose from a rigid transform without checking that it is finite: for constants
    /// known to be finite. Kinematics on a non-finite pose gives non-finite results.
    #[must_use]
    pub fn new_unchecked(iso: Isometry3<T>) -> Self {
        Self { iso }
    }

    /// A pose from the position of the spindle nose in M (mm) and the genhexkins angles
    /// A, B, C (radians): R = Rz(C)·Ry(B)·Rx(A).
    ///
    /// # Errors
    /// [`PoseError::NonFinite`] if any value is NaN or infinite.
    pub fn from_xyz_abc_rad(x_mm: T, y_mm: T, z_mm: T, a_rad: T, b_rad: T, c_rad: T) -> Result<Self, PoseError> {
        let values = [x_mm, y_mm, z_mm, a_rad, b_rad, c_rad];
        if !values.iter().all(|v| v.is_finite()) {
            return Err(PoseError::NonFinite);
        }
        let rotation = UnitQuaternion::from_euler_angles(a_rad, b_rad, c_rad);
        Ok(Self { iso: Isometry3::from_parts(Translation3::new(x_mm, y_mm, z_mm), rotation) })
    }

    /// As [`Pose::from_xyz_abc_rad`], with the angles in degrees.
    ///
    /// # Errors
    /// [`PoseError::NonFinite`] if any value is NaN or infinite.
    pub fn from_xyz_abc_deg(x_mm: T, y_mm: T, z_mm: T, a_deg: T, b_deg: T, c_deg: T) -> Result<Self, PoseError> {
        let k = T::pi() / T::lit(180.0);
        Self::from_xyz_abc_rad(x_mm, y_mm, z_mm, a_deg * k, b_deg * k, c_deg * k)
    }

    /// The rigid transform of S into M.
    #[must_use]
    pub fn isometry(&self) -> &Isometry3<T> {
        &self.iso
    }

    /// The spindle nose position in M, mm.
    #[must_use]
    pub fn position_mm(&self) -> Vector3<T> {
        self.iso.translation.vector
    }

    /// The rotation of S into M as a 3×3 matrix.
    #[must_use]
    pub fn rotation_matrix(&self) -> Matrix3<T> {
        self.iso.rotation.to_rotation_matrix().into_inner()
    }

    /// The genhexkins angles (A, B, C) in radians, with B in [−π/2, π/2].
    #[must_use]
    pub fn abc_rad(&self) -> (T, T, T) {
        self.iso.rotation.euler_angles()
    }

    /// A point given in S, expressed in M.
    #[must_use]
    pub fn transform_point(&self, p_s: &Point3<T>) -> Point3<T> {
        self.iso * p_s
    }

    /// The pose displaced by a small motion: the nose moves by `dt_mm` (in M) and the frame
    /// turns by the rotation vector `dtheta_rad` (axes of M, about the nose), R' = exp(δθ)·R:
    /// the update x ⊕ δ of a Newton step on the rotation group.
    #[must_use]
    pub fn displaced(&self, dt_mm: &Vector3<T>, dtheta_rad: &Vector3<T>) -> Self {
        let dq = UnitQuaternion::from_scaled_axis(*dtheta_rad);
        let rotation = dq * self.iso.rotation;
        let translation = self.iso.translation.vector + dt_mm;
        Self { iso: Isometry3::from_parts(Translation3::from(translation), rotation) }
    }

    /// The pose moved by `dt_mm` (added to the nose position) and turned by the Cayley
    /// rotation of `dtheta_rad` (M's axes): the unit quaternion (1, δθ/2) / √(1 + |δθ/2|²),
    /// a rotation by 2·atan(|δθ|/2) about δθ. It agrees with [`Pose::displaced`]'s exp(δθ)
    /// to second order in |δθ| and needs no sine or cosine: all a Newton step needs.
    #[must_use]
    pub(crate) fn displaced_cayley(&self, dt_mm: &Vector3<T>, dtheta_rad: &Vector3<T>) -> Self {
        let w = dtheta_rad * T::lit(0.5);
        let x = w.norm_squared();
        // 1/√(1 + x): for x < 10⁻⁴ (|δθ| < 0.02 rad, every step of a converging solve) the
        // series to x³ is exact to rounding (the next term is 35x⁴/128 < 3·10⁻¹⁷) and spares
        // the square root and the division.
        let s = if x < T::lit(1e-4) {
            T::one() - x * (T::lit(0.5) - x * (T::lit(0.375) - x * T::lit(0.3125)))
        } else {
            T::one() / (T::one() + x).sqrt()
        };
        let dq = UnitQuaternion::new_unchecked(Quaternion::new(s, w.x * s, w.y * s, w.z * s));
        let translation = self.iso.translation.vector + dt_mm;
        Self { iso: Isometry3::from_parts(Translation3::from(translation), dq * self.iso.rotation) }
    }

    /// Position (mm) and orientation (rad) differences to `other`: the distance between the
    /// two nose positions and the angle of the relative rotation.
    #[must_use]
    pub fn distance_to(&self, other: &Self) -> (T, T) {
        let dp = (self.position_mm() - other.position_mm()).norm();
        let da = self.iso.rotation.angle_to(&other.iso.rotation);
        (dp, da)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn worked_example_yaw_90_turns_x_onto_y() {
        let pose = Pose::from_xyz_abc_deg(10.0, 20.0, 30.0, 0.0, 0.0, 90.0).unwrap();
        let p = pose.transform_point(&Point3::new(100.0, 0.0, 0.0));
        assert_relative_eq!(p, Point3::new(10.0, 120.0, 30.0), epsilon = 1e-12);
    }

    #[test]
    fn worked_example_roll_90_turns_y_onto_z() {
        let pose = Pose::from_xyz_abc_deg(10.0, 20.0, 30.0, 90.0, 0.0, 0.0).unwrap();
        let p = pose.transform_point(&Point3::new(0.0, 100.0, 0.0));
        assert_relative_eq!(p, Point3::new(10.0, 20.0, 130.0), epsilon = 1e-12);
    }

    #[test]
    fn cayley_step_is_a_unit_rotation_on_both_sides_of_the_series_switch() {
        let pose = Pose::<f64>::from_xyz_abc_deg(10.0, 20.0, 30.0, 5.0, -3.0, 40.0).unwrap();
        // |δθ/2|² just below and above the switch at 1e-4, a tiny and a large step.
        for angle in [0.019_999_f64, 0.020_001, 1e-6, 0.5] {
            let axis = Vector3::new(0.3, -0.8, 0.5).normalize();
            let moved = pose.displaced_cayley(&Vector3::zeros(), &(axis * angle));
            let q = moved.isometry().rotation;
            assert!((q.coords.norm() - 1.0).abs() < 4e-16, "angle {angle}: |q| − 1 = {:e}", q.coords.norm() - 1.0);
            // The Cayley rotation turns by 2·atan(|δθ|/2) about δθ.
            let expected = 2.0 * (angle / 2.0).atan();
            assert_relative_eq!(q.angle_to(&pose.isometry().rotation), expected, epsilon = 1e-14);
        }
    }

    #[test]
    fn rotation_is_rz_ry_rx() {
        let (a, b, c) = (0.1_f64, -0.2, 0.7);
        let pose = Pose::from_xyz_abc_rad(0.0, 0.0, 0.0, a, b, c).unwrap();
        let rx = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), a);
        let ry = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), b);
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), c);
        assert_relative_eq!(pose.rotation_matrix(), (rz * ry * rx).into_inner(), epsilon = 1e-14);
        let (a2, b2, c2) = pose.abc_rad();
        assert_relative_eq!(a2, a, epsilon = 1e-14);
        assert_relative_eq!(b2, b, epsilon = 1e-14);
        assert_relative_eq!(c2, c, epsilon = 1e-14);
    }

    #[test]
    fn non_finite_pose_is_refused() {
        assert_eq!(Pose::from_xyz_abc_deg(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0), Err(PoseError::NonFinite));
        assert_eq!(Pose::from_xyz_abc_rad(0.0, 0.0, 0.0, 0.0, f32::INFINITY, 0.0), Err(PoseError::NonFinite));
        let mut iso = Isometry3::<f64>::identity();
        iso.translation.vector.x = f64::NAN;
        assert_eq!(Pose::new(iso), Err(PoseError::NonFinite));
    }
}
