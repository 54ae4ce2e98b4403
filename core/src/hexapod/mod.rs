//! The 47 kinematic parameters of a 6-6 hexapod (paper section 1 and 3) and its assembly
//! mode.

mod assembly;
pub mod layout;

use core::fmt;

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

pub use assembly::AssemblyMode;
pub use layout::PARAMETER_COUNT;

use crate::real::Real;

/// Number of struts of a 6-6 Stewart platform.
pub const STRUTS: usize = 6;

/// Two joints of one body closer than this, relative to the size of the machine (the largest
/// joint distance from its frame's origin, plus 1 mm), share one centre: a pair of struts
/// meeting at one point of the base or of the platform, as the 3-6, 6-3 and 3-3 layouts
/// (and LinuxCNC's genhexkins sample) have.
pub const MIN_JOINT_SEPARATION_RATIO: f64 = 1e-6;

/// Why a set of kinematic parameters was refused by [`Hexapod::new`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum HexapodError {
    /// A parameter is NaN or infinite.
    NonFinite,
    /// Three or more joints of one body share a centre (base joints when `base`, else
    /// platform joints): pairs may share one ([`MIN_JOINT_SEPARATION_RATIO`]), no more.
    ThreeJointsAtOneCentre {
        /// `true` for base joints, `false` for platform joints.
        base: bool,
        /// The lowest-numbered joint at the centre, then the next two found there (0–5).
        joints: [usize; 3],
    },
    /// Two struts share both their base centre and their platform centre: they are one line,
    /// and the Jacobian is singular at every pose.
    DuplicateStrut {
        /// First strut (0–5).
        first: usize,
        /// Second strut (0–5).
        second: usize,
    },
    /// An initial strut length is zero, negative, or too small to be a strut.
    NonPositiveLength {
        /// Strut index (0–5).
        strut: usize,
    },
    /// The spindle axis is zero or parallel to the platform reference frame's x axis, so the
    /// spindle frame S cannot be built (docs/ARCHITECTURE.md, frames: x of S is PR's x projected normal to the axis);
    /// or, in [`Hexapod::from_parameters`], direction cosines with x² + y² ≥ 1.
    DegenerateSpindleAxis,
    /// The spindle axis has no positive component along PR's z. The parameter layout stores
    /// the axis by its direction cosines along PR's x and y ([`layout::SPINDLE_AXIS`]), the
    /// z component positive, so order the platform gauge points to make PR's z point along
    /// the axis (from the nose towards the platform joints).
    SpindleAxisAgainstPrZ,
    /// The platform joints are in the base joints' plane at the pose the assembly mode is read
    /// from, so the mode is neither ([`AssemblyMode::of_joints`]).
    AmbiguousAssembly,
}

impl fmt::Display for HexapodError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFinite => write!(f, "a kinematic parameter is not finite"),
            Self::ThreeJointsAtOneCentre { base, joints: [a, b, c] } => write!(
                f,
                "{} joints {a}, {b} and {c} share one centre (joints may share a centre in pairs, no more)",
                if base { "base" } else { "platform" }
            ),
            Self::DuplicateStrut { first, second } => write!(
                f,
                "struts {first} and {second} share both their base and their platform joint centres (one line: singular everywhere)"
            ),
            Self::NonPositiveLength { strut } => {
                write!(f, "initial length of strut {strut} is not positive")
            }
            Self::DegenerateSpindleAxis => {
                write!(f, "spindle axis is zero or parallel to the platform reference x axis")
            }
            Self::SpindleAxisAgainstPrZ => {
                write!(
                    f,
                    "spindle axis points against the platform reference z axis (reorder the platform gauge points)"
                )
            }
            Self::AmbiguousAssembly => {
                write!(f, "platform joints in the base joints' plane: neither assembly mode")
            }
        }
    }
}

impl core::error::Error for HexapodError {}

/// A 6-6 hexapod's kinematic parameters (docs/ARCHITECTURE.md, frames and parameters), validated.
///
/// - base joint centres in the machine frame M, mm;
/// - platform joint centres in the spindle frame S, mm;
/// - initial (home) strut lengths, mm: strut length = initial length + sensor displacement;
/// - spindle nose position and spindle axis direction in the platform reference frame PR.
///
/// Strut `i` joins base joint `i` to platform joint `i`. The machine's [`AssemblyMode`] is
/// carried beside the parameters: forward kinematics refuses the other mode's solutions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hexapod<T: Real> {
    base_joints_m: [Point3<T>; STRUTS],
    platform_joints_s: [Point3<T>; STRUTS],
    initial_lengths_mm: [T; STRUTS],
    spindle_nose_pr: Point3<T>,
    spindle_axis_pr: Unit<Vector3<T>>,
    assembly: AssemblyMode,
}

impl<T: Real> Hexapod<T> {
    /// Builds a hexapod from its parameters, checking them.
    ///
    /// `spindle_axis_pr` need not be unit length; it is normalised. `assembly` is the side of
    /// the base joints the machine's platform is built on; [`AssemblyMode::at_pose`] reads it
    /// off the home pose.
    ///
    /// # Errors
    /// [`HexapodError::NonFinite`] for a NaN or infinite value,
    /// [`HexapodError::ThreeJointsAtOneCentre`] for three joints of one body at one centre
    /// (closer than [`MIN_JOINT_SEPARATION_RATIO`] of the machine's size; two may share one),
    /// [`HexapodError::DuplicateStrut`] for two struts sharing both centres,
    /// [`HexapodError::NonPositiveLength`] for an initial length ≤ that same separation,
    /// [`HexapodError::DegenerateSpindleAxis`] for an axis that is zero or along PR's x, and
    /// [`HexapodError::SpindleAxisAgainstPrZ`] for an axis with no positive PR z component.
    pub fn new(
        base_joints_m: [Point3<T>; STRUTS],
        platform_joints_s: [Point3<T>; STRUTS],
        initial_lengths_mm: [T; STRUTS],
        spindle_nose_pr: Point3<T>,
        spindle_axis_pr: Vector3<T>,
        assembly: AssemblyMode,
    ) -> Result<Self, HexapodError> {
        let finite = base_joints_m.iter().chain(platform_joints_s.iter()).all(point_finite)
            && initial_lengths_mm.iter().all(|l| l.is_finite())
            && point_finite(&spindle_nose_pr)
            && spindle_axis_pr.iter().all(|v| v.is_finite());
        if !finite {
            return Err(HexapodError::NonFinite);
        }
        let min_sep = min_separation(&base_joints_m, &platform_joints_s);
        check_shared_centres(&base_joints_m, min_sep, true)?;
        check_shared_centres(&platform_joints_s, min_sep, false)?;
        check_no_duplicate_strut(&base_joints_m, &platform_joints_s, min_sep)?;
        if let Some(strut) = initial_lengths_mm.iter().position(|&l| l <= min_sep) {
            return Err(HexapodError::NonPositiveLength { strut });
        }
        let axis = Unit::try_new(spindle_axis_pr, T::lit(1e-12)).ok_or(HexapodError::DegenerateSpindleAxis)?;
        if spindle_x_pr(&axis).is_none() {
            return Err(HexapodError::DegenerateSpindleAxis);
        }
        if !(axis.z > T::zero()) {
            return Err(HexapodError::SpindleAxisAgainstPrZ);
        }
        Ok(Self {
            base_joints_m,
            platform_joints_s,
            initial_lengths_mm,
            spindle_nose_pr,
            spindle_axis_pr: axis,
            assembly,
        })
    }

    /// Builds a hexapod from the 47 values in the [`layout`] order (the inverse of
    /// [`Hexapod::to_parameters`]) and its assembly mode; the spindle axis's PR z component
    /// is the positive √(1 − x² − y²).
    ///
    /// # Errors
    /// [`HexapodError::DegenerateSpindleAxis`] when the direction cosines have x² + y² ≥ 1,
    /// and every error of [`Hexapod::new`].
    pub fn from_parameters(values: &[T; PARAMETER_COUNT], assembly: AssemblyMode) -> Result<Self, HexapodError> {
        let at = |i: usize| values.get(i).copied().unwrap_or(T::zero());
        let point = |start: usize| Point3::new(at(start), at(start + 1), at(start + 2));
        let base = core::array::from_fn(|i| point(layout::BASE_JOINTS + 3 * i));
        let platform = core::array::from_fn(|i| point(layout::PLATFORM_JOINTS + 3 * i));
        let lengths = core::array::from_fn(|i| at(layout::INITIAL_LENGTHS + i));
        let (ax, ay) = (at(layout::SPINDLE_AXIS), at(layout::SPINDLE_AXIS + 1));
        if !values.iter().all(|v| v.is_finite()) {
            return Err(HexapodError::NonFinite);
        }
        let az2 = T::one() - ax * ax - ay * ay;
        if !(az2 > T::zero()) {
            return Err(HexapodError::DegenerateSpindleAxis);
        }
        let axis = Vector3::new(ax, ay, az2.sqrt());
        Self::new(base, platform, lengths, point(layout::SPINDLE_NOSE), axis, assembly)
    }

    /// Builds a hexapod without checking its parameters: for constants known to be valid
    /// (the built-in nominal machine, whose validity a test asserts). The axis is normalised.
    #[must_use]
    pub fn new_unchecked(
        base_joints_m: [Point3<T>; STRUTS],
        platform_joints_s: [Point3<T>; STRUTS],
        initial_lengths_mm: [T; STRUTS],
        spindle_nose_pr: Point3<T>,
        spindle_axis_pr: Vector3<T>,
        assembly: AssemblyMode,
    ) -> Self {
        Self {
            base_joints_m,
            platform_joints_s,
            initial_lengths_mm,
            spindle_nose_pr,
            spindle_axis_pr: Unit::new_normalize(spindle_axis_pr),
            assembly,
        }
    }

    /// The side of the base joints the platform is built on.
    #[must_use]
    pub fn assembly(&self) -> AssemblyMode {
        self.assembly
    }

    /// Base joint centres in the machine frame M, mm.
    #[must_use]
    pub fn base_joints_m(&self) -> &[Point3<T>; STRUTS] {
        &self.base_joints_m
    }

    /// Platform joint centres in the spindle frame S, mm.
    #[must_use]
    pub fn platform_joints_s(&self) -> &[Point3<T>; STRUTS] {
        &self.platform_joints_s
    }

    /// Initial (home) strut lengths, mm.
    #[must_use]
    pub fn initial_lengths_mm(&self) -> &[T; STRUTS] {
        &self.initial_lengths_mm
    }

    /// Spindle nose position in the platform reference frame PR, mm.
    #[must_use]
    pub fn spindle_nose_pr(&self) -> Point3<T> {
        self.spindle_nose_pr
    }

    /// Spindle axis direction (unit) in the platform reference frame PR.
    #[must_use]
    pub fn spindle_axis_pr(&self) -> Unit<Vector3<T>> {
        self.spindle_axis_pr
    }

    /// The spindle frame S expressed in PR (docs/ARCHITECTURE.md, frames): origin at the spindle nose, z along
    /// the spindle axis, x = PR's x axis projected normal to the spindle axis.
    #[must_use]
    pub fn spindle_in_pr(&self) -> Isometry3<T> {
        // Checked non-degenerate in `new`; the fallback is never taken for a valid hexapod.
        spindle_frame_in_pr(&self.spindle_nose_pr, &self.spindle_axis_pr).unwrap_or_else(|| {
            Isometry3::translation(self.spindle_nose_pr.x, self.spindle_nose_pr.y, self.spindle_nose_pr.z)
        })
    }

    /// The parameters as one vector in the [`layout`] order: base joints (x, y, z) × 6,
    /// platform joints (x, y, z) × 6, initial lengths × 6, spindle nose (x, y, z), spindle
    /// axis direction cosines along PR's x and y. Lengths in mm; the direction cosines are
    /// dimensionless (for a small tilt, the tilt in radians). The assembly mode is not a
    /// parameter: [`Hexapod::from_parameters`] takes it beside the vector.
    #[must_use]
    pub fn to_parameters(&self) -> [T; PARAMETER_COUNT] {
        let mut out = [T::zero(); PARAMETER_COUNT];
        let mut put = |start: usize, values: &[T]| {
            for (slot, v) in out.iter_mut().skip(start).zip(values) {
                *slot = *v;
            }
        };
        for (i, (b, p)) in self.base_joints_m.iter().zip(&self.platform_joints_s).enumerate() {
            put(layout::BASE_JOINTS + 3 * i, b.coords.as_slice());
            put(layout::PLATFORM_JOINTS + 3 * i, p.coords.as_slice());
        }
        put(layout::INITIAL_LENGTHS, &self.initial_lengths_mm);
        put(layout::SPINDLE_NOSE, self.spindle_nose_pr.coords.as_slice());
        put(layout::SPINDLE_AXIS, &[self.spindle_axis_pr.x, self.spindle_axis_pr.y]);
        out
    }
}

fn point_finite<T: Real>(p: &Point3<T>) -> bool {
    p.iter().all(|v| v.is_finite())
}

/// The spindle frame S in PR from the nose position and axis (docs/ARCHITECTURE.md, frames): origin at the nose,
/// z along the axis, x = PR's x projected normal to the axis; `None` when the axis is along
/// PR's x.
#[must_use]
pub fn spindle_frame_in_pr<T: Real>(nose_pr: &Point3<T>, axis_pr: &Unit<Vector3<T>>) -> Option<Isometry3<T>> {
    let x = spindle_x_pr(axis_pr)?;
    let y = axis_pr.cross(&x);
    let m = nalgebra::Matrix3::from_columns(&[x.into_inner(), y, axis_pr.into_inner()]);
    let rot = nalgebra::Rotation3::from_matrix_unchecked(m);
    Some(Isometry3::from_parts(Translation3::from(nose_pr.coords), UnitQuaternion::from_rotation_matrix(&rot)))
}

/// PR's x axis projected normal to `axis` and normalised, or `None` when they are parallel.
pub(crate) fn spindle_x_pr<T: Real>(axis: &Unit<Vector3<T>>) -> Option<Unit<Vector3<T>>> {
    let ex = Vector3::x();
    let projected = ex - axis.into_inner() * axis.dot(&ex);
    Unit::try_new(projected, T::lit(1e-6))
}

fn min_separation<T: Real>(base: &[Point3<T>], platform: &[Point3<T>]) -> T {
    let size = base.iter().chain(platform.iter()).map(|p| p.coords.norm()).fold(T::zero(), |a, b| a.max(b));
    (size + T::one()) * T::lit(MIN_JOINT_SEPARATION_RATIO)
}

/// Each joint shares its centre with at most one other joint of its body.
fn check_shared_centres<T: Real>(joints: &[Point3<T>; STRUTS], min_sep: T, base: bool) -> Result<(), HexapodError> {
    for (first, a) in joints.iter().enumerate() {
        let mut at_centre = [first; 3];
        let mut count = 1;
        for (other, b) in joints.iter().enumerate() {
            if other != first && (a - b).norm() <= min_sep {
                if let Some(slot) = at_centre.get_mut(count) {
                    *slot = other;
                }
                count += 1;
            }
        }
        if count >= 3 {
            return Err(HexapodError::ThreeJointsAtOneCentre { base, joints: at_centre });
        }
    }
    Ok(())
}

/// No two struts share both their base and their platform centre.
fn check_no_duplicate_strut<T: Real>(
    base: &[Point3<T>; STRUTS],
    platform: &[Point3<T>; STRUTS],
    min_sep: T,
) -> Result<(), HexapodError> {
    let struts = base.iter().zip(platform);
    for (first, (b1, p1)) in struts.clone().enumerate() {
        for (second, (b2, p2)) in struts.clone().enumerate().skip(first + 1) {
            if (b1 - b2).norm() <= min_sep && (p1 - p2).norm() <= min_sep {
                return Err(HexapodError::DuplicateStrut { first, second });
            }
        }
    }
    Ok(())
}

/// For each joint, the other joint of its body that shares its centre (closer than
/// [`MIN_JOINT_SEPARATION_RATIO`] of the machine's size), if any: `(base, platform)`.
#[must_use]
pub fn shared_centres<T: Real>(hexapod: &Hexapod<T>) -> ([Option<usize>; STRUTS], [Option<usize>; STRUTS]) {
    let min_sep = min_separation(&hexapod.base_joints_m, &hexapod.platform_joints_s);
    let partners = |joints: &[Point3<T>; STRUTS]| {
        core::array::from_fn(|i| {
            let a = joints.get(i)?;
            joints.iter().enumerate().position(|(j, b)| j != i && (a - b).norm() <= min_sep)
        })
    };
    (partners(&hexapod.base_joints_m), partners(&hexapod.platform_joints_s))
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::nominal;

    const BELOW: AssemblyMode = AssemblyMode::PlatformBelowBase;

    #[test]
    fn nominal_machine_is_valid_and_round_trips_parameters() {
        let hex = nominal::hexapod::<f64>();
        let checked = Hexapod::new(
            *hex.base_joints_m(),
            *hex.platform_joints_s(),
            *hex.initial_lengths_mm(),
            hex.spindle_nose_pr(),
            hex.spindle_axis_pr().into_inner(),
            hex.assembly(),
        )
        .unwrap();
        assert_eq!(checked, hex);
        let params = hex.to_parameters();
        assert_eq!(params[0], hex.base_joints_m()[0].x);
        assert_eq!(params[36], hex.initial_lengths_mm()[0]);
        assert_eq!(params[44], hex.spindle_nose_pr().z);
    }

    #[test]
    fn all_47_parameters_round_trip_through_the_layout() {
        // Every value distinct, so a swapped or shifted slot cannot pass.
        let hex = nominal::hexapod::<f64>();
        let mut values = hex.to_parameters();
        for (i, v) in values.iter_mut().enumerate().take(layout::SPINDLE_AXIS) {
            *v += 1e-3 * (i + 1) as f64;
        }
        values[layout::SPINDLE_AXIS] = 0.0123;
        values[layout::SPINDLE_AXIS + 1] = -0.0456;
        for mode in [BELOW, AssemblyMode::PlatformAboveBase] {
            let back = Hexapod::from_parameters(&values, mode).unwrap();
            assert_eq!(back.assembly(), mode);
            let again = back.to_parameters();
            for (i, (a, b)) in again.iter().zip(&values).enumerate() {
                assert!((a - b).abs() <= 1e-15 * b.abs().max(1.0), "{}: {a} vs {b}", layout::PARAMETERS[i].name);
            }
        }
        let from_nominal = Hexapod::from_parameters(&hex.to_parameters(), BELOW).unwrap();
        for (a, b) in from_nominal.to_parameters().iter().zip(&hex.to_parameters()) {
            assert!((a - b).abs() <= 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn from_parameters_refuses_what_it_cannot_build() {
        let good = nominal::hexapod::<f64>().to_parameters();
        let mut v = good;
        v[layout::SPINDLE_AXIS] = 0.8;
        v[layout::SPINDLE_AXIS + 1] = 0.6;
        assert_eq!(Hexapod::from_parameters(&v, BELOW), Err(HexapodError::DegenerateSpindleAxis));
        let mut v = good;
        v[layout::SPINDLE_AXIS + 1] = f64::NAN;
        assert_eq!(Hexapod::from_parameters(&v, BELOW), Err(HexapodError::NonFinite));
        let mut v = good;
        v[layout::initial_length(3).unwrap()] = -1.0;
        assert_eq!(Hexapod::from_parameters(&v, BELOW), Err(HexapodError::NonPositiveLength { strut: 3 }));
    }

    #[test]
    fn an_axis_against_pr_z_is_refused() {
        let (b, p, l, n, _) = parts();
        let axis = Vector3::new(0.1, 0.0, -1.0);
        assert_eq!(Hexapod::new(b, p, l, n, axis, BELOW), Err(HexapodError::SpindleAxisAgainstPrZ));
    }

    type Parts = ([Point3<f64>; 6], [Point3<f64>; 6], [f64; 6], Point3<f64>, Vector3<f64>);

    fn parts() -> Parts {
        let hex = nominal::hexapod::<f64>();
        (
            *hex.base_joints_m(),
            *hex.platform_joints_s(),
            *hex.initial_lengths_mm(),
            hex.spindle_nose_pr(),
            hex.spindle_axis_pr().into_inner(),
        )
    }

    #[test]
    fn non_finite_parameter_is_refused() {
        let (mut b, p, l, n, a) = parts();
        b[3].y = f64::NAN;
        assert_eq!(Hexapod::new(b, p, l, n, a, BELOW), Err(HexapodError::NonFinite));
        let (b, p, mut l, n, a) = parts();
        l[5] = f64::INFINITY;
        assert_eq!(Hexapod::new(b, p, l, n, a, BELOW), Err(HexapodError::NonFinite));
    }

    #[test]
    fn joints_may_share_a_centre_in_pairs_on_either_body() {
        // A 3-6 pairing of the base, a 6-3 pairing of the platform, and both (3-3).
        let (b, p, l, n, a) = parts();
        let base_pairs = [b[1], b[1], b[3], b[3], b[5], b[5]];
        let platform_pairs = [p[0], p[2], p[2], p[4], p[4], p[0]];
        for (base, platform) in [(base_pairs, p), (b, platform_pairs), (base_pairs, platform_pairs)] {
            let hex = Hexapod::new(base, platform, l, n, a, BELOW).unwrap();
            assert_eq!(hex.base_joints_m(), &base);
        }
        let hex = Hexapod::new(base_pairs, platform_pairs, l, n, a, BELOW).unwrap();
        let (on_base, on_platform) = shared_centres(&hex);
        assert_eq!(on_base, [Some(1), Some(0), Some(3), Some(2), Some(5), Some(4)]);
        assert_eq!(on_platform, [Some(5), Some(2), Some(1), Some(4), Some(3), Some(0)]);
        assert_eq!(shared_centres(&nominal::hexapod::<f64>()), ([None; 6], [None; 6]));
    }

    #[test]
    fn three_joints_at_one_centre_are_refused() {
        let (mut b, p, l, n, a) = parts();
        b[4] = b[1];
        b[5] = b[1];
        assert_eq!(
            Hexapod::new(b, p, l, n, a, BELOW),
            Err(HexapodError::ThreeJointsAtOneCentre { base: true, joints: [1, 4, 5] })
        );
        let (b, mut p, l, n, a) = parts();
        p[2] = p[0];
        p[3] = p[0] + Vector3::new(1e-9, 0.0, 0.0);
        assert_eq!(
            Hexapod::new(b, p, l, n, a, BELOW),
            Err(HexapodError::ThreeJointsAtOneCentre { base: false, joints: [0, 2, 3] })
        );
    }

    #[test]
    fn a_strut_sharing_both_centres_with_another_is_refused() {
        let (mut b, mut p, l, n, a) = parts();
        b[4] = b[1];
        p[4] = p[1];
        let err = Hexapod::new(b, p, l, n, a, BELOW).unwrap_err();
        assert_eq!(err, HexapodError::DuplicateStrut { first: 1, second: 4 });
        assert!(std::format!("{err}").contains("struts 1 and 4 share both"));
    }

    #[test]
    fn zero_length_strut_is_refused() {
        let (b, p, mut l, n, a) = parts();
        l[2] = 0.0;
        assert_eq!(Hexapod::new(b, p, l, n, a, BELOW), Err(HexapodError::NonPositiveLength { strut: 2 }));
    }

    #[test]
    fn degenerate_spindle_axis_is_refused() {
        let (b, p, l, n, _) = parts();
        assert_eq!(Hexapod::new(b, p, l, n, Vector3::zeros(), BELOW), Err(HexapodError::DegenerateSpindleAxis));
        assert_eq!(
            Hexapod::new(b, p, l, n, Vector3::new(-2.0, 0.0, 0.0), BELOW),
            Err(HexapodError::DegenerateSpindleAxis)
        );
    }

    #[test]
    fn spindle_frame_follows_axis_and_pr_x() {
        let (b, p, l, n, _) = parts();
        let hex = Hexapod::new(b, p, l, n, Vector3::new(0.0, 0.0, 1.0), BELOW).unwrap();
        let s = hex.spindle_in_pr();
        approx::assert_relative_eq!(s.translation.vector, n.coords, epsilon = 1e-12);
        approx::assert_relative_eq!(
            s.rotation.to_rotation_matrix().matrix(),
            &nalgebra::Matrix3::identity(),
            epsilon = 1e-12
        );
    }
}
