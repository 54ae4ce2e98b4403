//! Inverse kinematics: pose → strut lengths and sensor displacements.

use core::fmt;

use nalgebra::{Matrix3, Vector3};

use crate::hexapod::{Hexapod, STRUTS};
use crate::pose::Pose;
use crate::real::Real;

/// Why inverse kinematics failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum IkError {
    /// The pose puts a platform joint on its base joint (zero strut length).
    ZeroLength {
        /// Strut index (0–5).
        strut: usize,
    },
}

impl fmt::Display for IkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::ZeroLength { strut } => write!(f, "strut {strut} would have zero length"),
        }
    }
}

impl core::error::Error for IkError {}

/// The six strut lengths of a pose and the sensor displacements that realise them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrutLengths<T> {
    /// Joint-centre to joint-centre distance of each strut, mm.
    pub lengths_mm: [T; STRUTS],
    /// Length minus initial (home) length of each strut: what the strut sensors read, mm.
    pub displacements_mm: [T; STRUTS],
}

/// The six strut lengths of `pose` (mm), without checks: lᵢ = |R·pᵢ + t − bᵢ|.
///
/// The rotation matrix is formed once per pose (≈ 30 flops), then each strut costs a
/// matrix-vector product, a subtraction and a norm.
#[must_use]
pub fn strut_lengths_mm<T: Real>(hex: &Hexapod<T>, pose: &Pose<T>) -> [T; STRUTS] {
    let turned = rotated_platform_mm(hex, &pose.rotation_matrix());
    strut_lengths_turned_mm(hex, &turned, &pose.position_mm())
}

/// The platform joints of `hex` turned by `rotation` into M's axes, R·pᵢ (mm): the part of
/// inverse kinematics that every pose of one orientation shares, so that a caller running
/// many poses of one orientation (a test path) forms it once.
#[must_use]
pub fn rotated_platform_mm<T: Real>(hex: &Hexapod<T>, rotation: &Matrix3<T>) -> [Vector3<T>; STRUTS] {
    let mut out = [Vector3::zeros(); STRUTS];
    for (q, p) in out.iter_mut().zip(hex.platform_joints_s()) {
        *q = rotation * p.coords;
    }
    out
}

/// The six strut lengths (mm), without checks, of the pose at `position_mm` whose turned
/// platform joints are `turned` ([`rotated_platform_mm`]): lᵢ = |R·pᵢ + t − bᵢ|, bit for bit
/// what [`strut_lengths_mm`] gives for that pose.
#[must_use]
#[inline]
pub fn strut_lengths_turned_mm<T: Real>(
    hex: &Hexapod<T>,
    turned: &[Vector3<T>; STRUTS],
    position_mm: &Vector3<T>,
) -> [T; STRUTS] {
    let mut out = [T::zero(); STRUTS];
    for ((l, b), q) in out.iter_mut().zip(hex.base_joints_m()).zip(turned) {
        *l = (q + position_mm - b.coords).norm();
    }
    out
}

/// Inverse kinematics (paper section 1): the strut lengths and sensor displacements that
/// put the spindle frame at `pose`.
///
/// # Errors
/// [`IkError::ZeroLength`] if a platform joint would coincide with its base joint.
pub fn inverse<T: Real>(hex: &Hexapod<T>, pose: &Pose<T>) -> Result<StrutLengths<T>, IkError> {
    inverse_from_lengths(hex, strut_lengths_mm(hex, pose))
}

/// [`inverse`] from the pose's six strut lengths (mm, as [`strut_lengths_mm`] or
/// [`strut_lengths_turned_mm`] gives them): the checks and the sensor displacements.
///
/// # Errors
/// [`IkError::ZeroLength`] if a length is not positive.
#[inline]
pub fn inverse_from_lengths<T: Real>(hex: &Hexapod<T>, lengths_mm: [T; STRUTS]) -> Result<StrutLengths<T>, IkError> {
    let mut displacements_mm = [T::zero(); STRUTS];
    for (strut, ((d, l), l0)) in displacements_mm.iter_mut().zip(&lengths_mm).zip(hex.initial_lengths_mm()).enumerate()
    {
        if !(*l > T::zero()) {
            return Err(IkError::ZeroLength { strut });
        }
        *d = *l - *l0;
    }
    Ok(StrutLengths { lengths_mm, displacements_mm })
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::Hexapod;
    use approx::assert_relative_eq;
    use nalgebra::{Point3, Vector3};

    /// A hand-computable hexapod: base joints on a circle of radius 100 mm at z = 0, platform
    /// joints on a circle of radius 50 mm in S, at the same angles; pose straight up 100 mm.
    fn hand_machine() -> Hexapod<f64> {
        let angles = [0.0_f64, 60.0, 120.0, 180.0, 240.0, 300.0];
        let base = angles.map(|a| Point3::new(100.0 * a.to_radians().cos(), 100.0 * a.to_radians().sin(), 0.0));
        let plat = angles.map(|a| Point3::new(50.0 * a.to_radians().cos(), 50.0 * a.to_radians().sin(), 0.0));
        Hexapod::new(base, plat, [100.0; 6], Point3::origin(), Vector3::z(), crate::AssemblyMode::PlatformBelowBase)
            .unwrap()
    }

    #[test]
    fn hand_computed_lengths() {
        let hex = hand_machine();
        // Straight up by 100 mm: each strut spans 50 mm radially and 100 mm vertically.
        let pose = Pose::from_xyz_abc_deg(0.0, 0.0, 100.0, 0.0, 0.0, 0.0).unwrap();
        let ik = inverse(&hex, &pose).unwrap();
        for (l, d) in ik.lengths_mm.iter().zip(&ik.displacements_mm) {
            assert_relative_eq!(*l, 12500.0_f64.sqrt(), epsilon = 1e-12);
            assert_relative_eq!(*d, 12500.0_f64.sqrt() - 100.0, epsilon = 1e-12);
        }
        // Shift +50 mm in x: strut 0 (angle 0°) becomes vertical; strut 3 (180°) runs from
        // (−100, 0, 0) to (0, 0, 100).
        let pose = Pose::from_xyz_abc_deg(50.0, 0.0, 100.0, 0.0, 0.0, 0.0).unwrap();
        let ik = inverse(&hex, &pose).unwrap();
        assert_relative_eq!(ik.lengths_mm[0], 100.0, epsilon = 1e-12);
        assert_relative_eq!(ik.lengths_mm[3], (100.0_f64 * 100.0 + 100.0 * 100.0).sqrt(), epsilon = 1e-12);
        // Yaw 60°: platform joint i lands above base angle i + 60°; strut 0 from (100,0,0)
        // to (25, 43.30, 100): length² = 75² + 43.30² + 100² = 17500.
        let pose = Pose::from_xyz_abc_deg(0.0, 0.0, 100.0, 0.0, 0.0, 60.0).unwrap();
        let ik = inverse(&hex, &pose).unwrap();
        for l in ik.lengths_mm {
            assert_relative_eq!(l, 17500.0_f64.sqrt(), epsilon = 1e-12);
        }
    }

    #[test]
    fn zero_length_is_an_error() {
        let hex = hand_machine();
        // Pose with the platform in the base plane, radius 50 vs 100: no zero length; put the
        // platform circle onto the base circle by translating strut 0's joint onto its base.
        let pose = Pose::from_xyz_abc_deg(50.0, 0.0, 0.0, 0.0, 0.0, 0.0).unwrap();
        assert_eq!(inverse(&hex, &pose), Err(IkError::ZeroLength { strut: 0 }));
    }
}
