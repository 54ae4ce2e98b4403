//! The assembly mode: on which side of its base joints a machine's platform is built.
//!
//! The six strut lengths of a 6-6 hexapod are realised by poses in pairs that mirror each
//! other through the base joints' plane (exactly so when the base joints are coplanar): one
//! with the platform below the base joints, one above. A machine is built in one of them and
//! can never reach the other without passing through a singular configuration with the
//! platform in the base plane, so forward kinematics refuses the other as the machine's
//! mirror solution ([`crate::kinematics::FkError::MirrorAssembly`]). The mode is a property
//! of the machine, read off its home pose when the machine is built.
//!
//! Which side is told by the mean height of the platform joints over the base joints along
//! M's z (the worktable normal, to which a machine's base is parallel): the mean of the strut
//! vectors' z components, Σ vᵢ·z / 6 with vᵢ = R·pᵢ + t − bᵢ.

use core::fmt;

use nalgebra::{Point3, Vector3};

use super::{HexapodError, STRUTS};
use crate::pose::Pose;
use crate::real::Real;

/// Which of the two mirror assemblies a hexapod is built in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AssemblyMode {
    /// The platform hangs below its base joints (M's z): the Tornado-class milling machines,
    /// the built-in default machine.
    PlatformBelowBase,
    /// The platform stands above its base joints: LinuxCNC's genhexkins sample machines,
    /// motion simulators, positioning hexapods.
    PlatformAboveBase,
}

impl AssemblyMode {
    /// The mode whose platform is on the side of the base joints that `height_sum_mm`, the
    /// sum over the struts of vᵢ·z (mm), says: negative is below, positive above; `None` for
    /// a sum of zero or NaN (the platform in the base plane: neither).
    #[must_use]
    pub fn from_height_sum<T: Real>(height_sum_mm: T) -> Option<Self> {
        if height_sum_mm < T::zero() {
            Some(Self::PlatformBelowBase)
        } else if height_sum_mm > T::zero() {
            Some(Self::PlatformAboveBase)
        } else {
            None
        }
    }

    /// The mode of the joints `base_m` (in M) and `platform_m` (in M, placed by some pose).
    ///
    /// # Errors
    /// [`HexapodError::AmbiguousAssembly`] when the platform joints' mean height equals the
    /// base joints' within `tolerance_mm`, or a coordinate is NaN.
    pub fn of_joints<T: Real>(
        base_m: &[Point3<T>; STRUTS],
        platform_m: &[Point3<T>; STRUTS],
        tolerance_mm: T,
    ) -> Result<Self, HexapodError> {
        let sum = base_m.iter().zip(platform_m).fold(T::zero(), |a, (b, p)| a + (p.z - b.z));
        if !(sum.abs() > tolerance_mm * T::lit(STRUTS as f64)) {
            return Err(HexapodError::AmbiguousAssembly);
        }
        Self::from_height_sum(sum).ok_or(HexapodError::AmbiguousAssembly)
    }

    /// The mode of a machine with joints `base_m` (in M) and `platform_s` (in S) at `pose`
    /// (its home pose when the machine is built).
    ///
    /// # Errors
    /// As [`AssemblyMode::of_joints`], with a tolerance of 1e-9 of the machine's size.
    pub fn at_pose<T: Real>(
        base_m: &[Point3<T>; STRUTS],
        platform_s: &[Point3<T>; STRUTS],
        pose: &Pose<T>,
    ) -> Result<Self, HexapodError> {
        let platform_m = platform_s.map(|p| pose.transform_point(&p));
        let size = base_m.iter().chain(platform_m.iter()).fold(T::one(), |a, p| a.max(p.coords.amax()));
        Self::of_joints(base_m, &platform_m, size * T::lit(1e-9))
    }

    /// `true` when strut vectors `struts_mm` (vᵢ in M, mm) put the platform on the other side
    /// of the base joints than this mode, or in the base plane: the mirror solution.
    #[must_use]
    pub fn is_mirrored_by<T: Real>(self, struts_mm: &[Vector3<T>; STRUTS]) -> bool {
        let sum = struts_mm.iter().fold(T::zero(), |a, v| a + v.z);
        Self::from_height_sum(sum) != Some(self)
    }

    /// The mode's name in machine files: `platform-below-base` or `platform-above-base`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::PlatformBelowBase => "platform-below-base",
            Self::PlatformAboveBase => "platform-above-base",
        }
    }
}

impl fmt::Display for AssemblyMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::nominal;

    #[test]
    fn default_machine_hangs_below_its_base() {
        let hex = nominal::hexapod::<f64>();
        let home = nominal::home_pose::<f64>();
        let mode = AssemblyMode::at_pose(hex.base_joints_m(), hex.platform_joints_s(), &home).unwrap();
        assert_eq!(mode, AssemblyMode::PlatformBelowBase);
        assert_eq!(hex.assembly(), AssemblyMode::PlatformBelowBase);
    }

    #[test]
    fn platform_in_the_base_plane_is_ambiguous() {
        let base = [Point3::new(1.0, 0.0, 5.0); STRUTS];
        let mut platform = [Point3::new(0.0, 1.0, 5.0); STRUTS];
        assert_eq!(AssemblyMode::of_joints(&base, &platform, 1e-9), Err(HexapodError::AmbiguousAssembly));
        platform[0].z = f64::NAN;
        assert_eq!(AssemblyMode::of_joints(&base, &platform, 1e-9), Err(HexapodError::AmbiguousAssembly));
        platform[0].z = 5.0 + 1e-3;
        assert_eq!(AssemblyMode::of_joints(&base, &platform, 1e-9), Ok(AssemblyMode::PlatformAboveBase));
    }

    #[test]
    fn the_mirror_test_follows_the_mode() {
        let down = [Vector3::new(0.0, 0.0, -1.0); STRUTS];
        let up = [Vector3::new(0.0, 0.0, 1.0); STRUTS];
        let flat = [Vector3::new(1.0, 0.0, 0.0); STRUTS];
        assert!(!AssemblyMode::PlatformBelowBase.is_mirrored_by(&down));
        assert!(AssemblyMode::PlatformBelowBase.is_mirrored_by(&up));
        assert!(!AssemblyMode::PlatformAboveBase.is_mirrored_by(&up));
        assert!(AssemblyMode::PlatformAboveBase.is_mirrored_by(&down));
        assert!(AssemblyMode::PlatformAboveBase.is_mirrored_by(&flat));
        assert!(AssemblyMode::PlatformBelowBase.is_mirrored_by(&flat));
    }
}
